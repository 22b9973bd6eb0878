using System;

namespace Vp4d
{
    /// <summary>Where an image model came from (<c>VP4D_MODEL_SOURCE_*</c>).</summary>
    public enum ModelSource
    {
        /// <summary>A COLMAP sparse model in text form (<c>cameras.txt</c>, <c>images.txt</c>, <c>points3D.txt</c>).</summary>
        ColmapText = 0,
        /// <summary>A COLMAP sparse model in binary form (<c>.bin</c> files).</summary>
        ColmapBinary = 1,
        /// <summary>A CSV of camera poses (no tie points).</summary>
        Csv = 2,
    }

    /// <summary>Image clustering methods (<c>VP4D_CLUSTER_*</c>, thesis chapter 2).</summary>
    public enum ClusterMethod
    {
        /// <summary>Consecutive images in capture order.</summary>
        Sequence = 0,
        /// <summary>Cells of a grid on the ground plane.</summary>
        Grid = 1,
        /// <summary>K-medoids on where the images' centre rays meet the ground.</summary>
        RayGround = 2,
        /// <summary>K-medoids on shared tie points.</summary>
        SharedPoints = 3,
    }

    /// <summary>An image model's counts (<c>vp4d_image_model_info</c>).</summary>
    public sealed class ImageModelInfo
    {
        /// <summary>The format it was read from.</summary>
        public ModelSource Source { get; internal set; }
        /// <summary>Registered images.</summary>
        public int Images { get; internal set; }
        /// <summary>Cameras (intrinsics shared by images).</summary>
        public int Cameras { get; internal set; }
        /// <summary>SfM tie points (0 for a CSV).</summary>
        public long Points { get; internal set; }
    }

    /// <summary>Options of <see cref="ImageModel.Cluster"/> (<c>vp4d_cluster_desc</c>).</summary>
    public sealed class ClusterOptions
    {
        /// <summary>The method (default shared points).</summary>
        public ClusterMethod Method = ClusterMethod.SharedPoints;
        /// <summary>Groups of exactly this many images; 0 when <see cref="Clusters"/> is set.</summary>
        public int Size;
        /// <summary>This many clusters partitioning the images; 0 when <see cref="Size"/> is set.</summary>
        public int Clusters;
        /// <summary>Seed of the initialisation and the ground fit: the same seed, the same grouping.</summary>
        public long Seed;
        /// <summary>The ground plane {a, b, c, d} (a x + b y + c z + d = 0); null: fitted to the tie points.</summary>
        public double[] Ground;
    }

    /// <summary>A grouping's figures (<c>vp4d_grouping_info</c>).</summary>
    public sealed class GroupingInfo
    {
        /// <summary>The method that made it.</summary>
        public ClusterMethod Method { get; internal set; }
        /// <summary>Number of groups (indices of <see cref="Grouping.Group"/>).</summary>
        public int Groups { get; internal set; }
        /// <summary>True when <see cref="Grouping.Medoids"/> gives one medoid per group (ray-ground, shared points).</summary>
        public bool HasMedoids { get; internal set; }
        /// <summary>Images in no group.</summary>
        public int ImagesInNoGroup { get; internal set; }
        /// <summary>Images in more than one group.</summary>
        public int ImagesInSeveralGroups { get; internal set; }
        /// <summary>Mean tie points two images of a group share; null without tie points.</summary>
        public double? MeanSharedPoints { get; internal set; }
        /// <summary>Mean angle between two images' viewing directions in a group, degrees.</summary>
        public double MeanViewAngleDeg { get; internal set; }
        /// <summary>Mean IoU of two images' ground footprints in a group; null without a ground plane.</summary>
        public double? MeanFootprintOverlap { get; internal set; }
        /// <summary>The ground plane used {a, b, c, d}; null when there was none.</summary>
        public double[] Ground { get; internal set; }
    }

    /// <summary>A COLMAP (text or binary) or CSV image model: registered images, cameras, tie points.</summary>
    public sealed class ImageModel : NativeObject
    {
        private ImageModel(ImageModelHandle h) : base(h) { }

        /// <summary>Loads a COLMAP model folder (text or binary) or a CSV of camera poses.</summary>
        public static ImageModel Load(string path)
        {
            Library.CheckAbi();
            var bytes = Utf8.ToNulTerminated(path, "path");
            ImageModelHandle h;
            Vp4dException.Check(Native.vp4d_image_model_load(bytes, out h));
            return new ImageModel(h);
        }

        private ImageModelHandle H
        {
            get { CheckAlive(); return (ImageModelHandle)Handle; }
        }

        /// <summary>The model's counts.</summary>
        public ImageModelInfo Info
        {
            get
            {
                var i = new Native.vp4d_image_model_info
                {
                    struct_size = Sizes.Of<Native.vp4d_image_model_info>(),
                };
                Vp4dException.Check(Native.vp4d_image_model_get_info(H, ref i));
                return new ImageModelInfo
                {
                    Source = (ModelSource)i.source,
                    Images = (int)i.images,
                    Cameras = (int)i.cameras,
                    Points = (long)i.points,
                };
            }
        }

        /// <summary>Groups the images for reconstruction.</summary>
        public Grouping Cluster(ClusterOptions options)
        {
            if (options == null)
                options = new ClusterOptions();
            var d = new Native.vp4d_cluster_desc();
            d.struct_size = Sizes.Of<Native.vp4d_cluster_desc>(); // the init fills up to the caller's size
            Vp4dException.Check(Native.vp4d_cluster_desc_init(ref d));
            d.method = (uint)options.Method;
            d.size = Sizes.Index(options.Size, "options.Size");
            d.clusters = Sizes.Index(options.Clusters, "options.Clusters");
            d.seed = unchecked((ulong)options.Seed);
            if (options.Ground != null)
            {
                if (options.Ground.Length != 4)
                    throw new Vp4dException(Status.InvalidArgument,
                        "options.Ground: " + options.Ground.Length + " values, not {a, b, c, d}");
                d.has_ground = 1;
                d.ground0 = options.Ground[0];
                d.ground1 = options.Ground[1];
                d.ground2 = options.Ground[2];
                d.ground3 = options.Ground[3];
            }
            GroupingHandle h;
            Vp4dException.Check(Native.vp4d_cluster_run(H, ref d, out h));
            return new Grouping(h);
        }
    }

    /// <summary>Groups of image ids: COLMAP's own image ids, or for a CSV the 0-based row.</summary>
    public sealed class Grouping : NativeObject
    {
        internal Grouping(GroupingHandle h) : base(h) { }

        private GroupingHandle H
        {
            get { CheckAlive(); return (GroupingHandle)Handle; }
        }

        /// <summary>The grouping's figures.</summary>
        public GroupingInfo Info
        {
            get
            {
                var i = new Native.vp4d_grouping_info
                {
                    struct_size = Sizes.Of<Native.vp4d_grouping_info>(),
                };
                Vp4dException.Check(Native.vp4d_grouping_get_info(H, ref i));
                return new GroupingInfo
                {
                    Method = (ClusterMethod)i.method,
                    Groups = (int)i.groups,
                    HasMedoids = i.has_medoids != 0,
                    ImagesInNoGroup = (int)i.images_in_no_group,
                    ImagesInSeveralGroups = (int)i.images_in_several_groups,
                    MeanSharedPoints = i.has_shared_points != 0 ? (double?)i.mean_shared_points : null,
                    MeanViewAngleDeg = i.mean_view_angle_deg,
                    MeanFootprintOverlap = i.has_footprint_overlap != 0 ? (double?)i.mean_footprint_overlap : null,
                    Ground = i.has_ground != 0 ? new[] { i.ground0, i.ground1, i.ground2, i.ground3 } : null,
                };
            }
        }

        /// <summary>The image ids of group <paramref name="index"/>.</summary>
        public int[] Group(int index)
        {
            var h = H;
            var k = Sizes.Index(index, "index");
            return Signed(Sizes.Fetch((uint[] b, UIntPtr c, out UIntPtr l) => Native.vp4d_grouping_get_group(h, k, b, c, out l)));
        }

        /// <summary>One medoid image id per group (ray-ground, shared-points), else empty.</summary>
        public int[] Medoids
        {
            get
            {
                var h = H;
                return Signed(Sizes.Fetch((uint[] b, UIntPtr c, out UIntPtr l) => Native.vp4d_grouping_get_medoids(h, b, c, out l)));
            }
        }

        private static int[] Signed(uint[] ids)
        {
            var r = new int[ids.Length];
            for (int i = 0; i < ids.Length; i++)
                r[i] = (int)ids[i];
            return r;
        }
    }
}
