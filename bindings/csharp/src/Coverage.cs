using System;

namespace Vp4d
{
    /// <summary>Rendering backends (<c>VP4D_BACKEND_*</c>).</summary>
    public enum Backend
    {
        /// <summary>The GPU when the library has one, else the CPU.</summary>
        Auto = 0,
        /// <summary>The CPU rasteriser.</summary>
        Cpu = 1,
        /// <summary>The GPU (wgpu) compute path; UNSUPPORTED in a library built without it.</summary>
        Gpu = 2,
        /// <summary>The CPU reference renderer (slow; the oracle of the tests).</summary>
        CpuReference = 3,
        /// <summary>The GPU raster path.</summary>
        GpuRaster = 4,
    }

    /// <summary>What one face of one actor got from one view (<c>vp4d_face_coverage</c>).</summary>
    public struct FaceCoverage
    {
        /// <summary>Actor index.</summary>
        public int Actor;
        /// <summary>Face index within the actor.</summary>
        public int Face;
        /// <summary>Pixels at full camera resolution.</summary>
        public double Pixels;
        /// <summary>Pixels per square metre of the face.</summary>
        public double Ppa;
    }

    /// <summary>Options of a <see cref="Coverage"/> engine (<c>vp4d_coverage_desc</c>).</summary>
    public sealed class CoverageOptions
    {
        /// <summary>The renderer (default: auto).</summary>
        public Backend Backend = Backend.Auto;
        /// <summary>Worker threads for batches; 0: only the caller's thread.</summary>
        public int Threads;
        /// <summary>Render scale in (0, 1]; 0: the world's default.</summary>
        public double RenderScale;
    }

    /// <summary>
    /// An occlusion-aware pixel-density engine for one world: what each
    /// drone's camera sees of every actor face from any pose. Immutable and
    /// safe to query from many threads; it keeps its own copy of the world.
    /// </summary>
    public sealed class Coverage : NativeObject
    {
        private readonly int _faces;

        /// <summary>An engine on the default backend at <paramref name="renderScale"/> (0: the world's default).</summary>
        public Coverage(World world, double renderScale) : this(world, new CoverageOptions { RenderScale = renderScale }) { }

        /// <summary>An engine with the given backend, threads and render scale.</summary>
        public Coverage(World world, CoverageOptions options) : this(world, options, FacesOf(world)) { }

        // The face count is read before the engine is made, so that no failure
        // can leave a made engine to the finaliser.
        private Coverage(World world, CoverageOptions options, int faces) : base(Make(world, options))
        {
            _faces = faces;
        }

        private static int FacesOf(World world)
        {
            if (world == null)
                throw new ArgumentNullException("world");
            return world.Info.Faces;
        }

        private static CoverageHandle Make(World world, CoverageOptions options)
        {
            if (options == null)
                throw new ArgumentNullException("options");
            var d = new Native.vp4d_coverage_desc();
            d.struct_size = Sizes.Of<Native.vp4d_coverage_desc>(); // the init fills up to the caller's size
            Vp4dException.Check(Native.vp4d_coverage_desc_init(ref d));
            d.backend = (uint)options.Backend;
            d.threads = Sizes.Index(options.Threads, "options.Threads");
            d.render_scale = options.RenderScale;
            CoverageHandle h;
            Vp4dException.Check(Native.vp4d_coverage_new(world.H, ref d, out h));
            return h;
        }

        private CoverageHandle H
        {
            get { CheckAlive(); return (CoverageHandle)Handle; }
        }

        /// <summary>Faces of all actors: the length of each view in <see cref="QueryBatch"/>.</summary>
        public int Faces
        {
            get { return _faces; }
        }

        /// <summary>The backend that renders ("cpu", "gpu (llvmpipe, Vulkan)", ...).</summary>
        public string BackendName
        {
            get
            {
                var h = H;
                return Utf8.FromNulTerminated(
                    Sizes.Fetch((byte[] b, UIntPtr c, out UIntPtr l) => Native.vp4d_coverage_get_backend_name(h, b, c, out l)));
            }
        }

        /// <summary>
        /// The faces drone <paramref name="drone"/>'s camera sees from
        /// <paramref name="pose"/> (X, Y, Z, Yaw; the drone's own mount) at step
        /// <paramref name="t"/>: one record per face with pixels over 0, in
        /// (actor, face) order. A drone or step the world lacks is
        /// <see cref="Status.OutOfRange"/>; a NaN pose <see cref="Status.InvalidArgument"/>.
        /// </summary>
        public FaceCoverage[] Query(int drone, int t, Pose pose)
        {
            var p = pose.ToNative();
            // One call: no view has more records than the world has faces.
            var buf = new Native.vp4d_face_coverage[Math.Max(_faces, 1)];
            UIntPtr len;
            Vp4dException.Check(Native.vp4d_coverage_query(H, Sizes.Index(drone, "drone"), Sizes.Index(t, "t"), ref p, buf,
                Sizes.Of(buf.Length), out len));
            var n = Sizes.ToInt(len, "len");
            var result = new FaceCoverage[n];
            for (int i = 0; i < n; i++)
                result[i] = new FaceCoverage
                {
                    Actor = (int)buf[i].actor,
                    Face = (int)buf[i].face,
                    Pixels = buf[i].pixels,
                    Ppa = buf[i].ppa,
                };
            return result;
        }

        /// <summary>
        /// Many views of one drone at once, in parallel on the engine's
        /// threads: <paramref name="poses"/>[i] at step <paramref name="steps"/>[i]
        /// (steps before poses, as in <see cref="Query"/>).
        /// Returns the pixels of every face for every view, view-major:
        /// element <c>i * Faces + g</c> is global face g (actor 0's faces first).
        /// </summary>
        public double[] QueryBatch(int drone, int[] steps, Pose[] poses)
        {
            if (poses == null)
                throw new ArgumentNullException("poses");
            if (steps == null)
                throw new ArgumentNullException("steps");
            if (steps.Length != poses.Length)
                throw new Vp4dException(Status.InvalidArgument,
                    "steps: " + steps.Length + " steps for " + poses.Length + " poses");
            var p = Pose.ToNative(poses);
            var s = new uint[steps.Length];
            for (int i = 0; i < s.Length; i++)
                s[i] = Sizes.Index(steps[i], "steps[" + i + "]");
            long total = (long)poses.Length * _faces;
            if (total > int.MaxValue)
                throw new Vp4dException(Status.TooLarge,
                    "poses: " + poses.Length + " views x " + _faces + " faces is more than a .NET array holds");
            var pixels = new double[total];
            UIntPtr len;
            Vp4dException.Check(Native.vp4d_coverage_query_batch(H, Sizes.Index(drone, "drone"), p, s, Sizes.Of(p.Length),
                pixels, Sizes.Of(pixels.Length), out len));
            return pixels;
        }
    }
}
