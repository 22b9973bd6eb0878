using System;

namespace Vp4d
{
    /// <summary>Actor shapes (<c>VP4D_SHAPE_*</c>).</summary>
    public enum ActorShape
    {
        /// <summary>A box.</summary>
        Box = 0,
        /// <summary>A prism of Sides sides.</summary>
        Cylinder = 1,
    }

    /// <summary>A box or cylinder actor (<c>vp4d_actor_desc</c>); values are checked when the world is built.</summary>
    public sealed class ActorDesc
    {
        /// <summary>Box (default) or cylinder.</summary>
        public ActorShape Shape = ActorShape.Box;
        /// <summary>Box: true for one face per triangle (12), false for one per side (6).</summary>
        public bool FacePerTriangle;
        /// <summary>Cylinder: number of sides.</summary>
        public int Sides = 8;
        /// <summary>Box length along the heading, metres.</summary>
        public double Length = 1.0;
        /// <summary>Box width, metres.</summary>
        public double Width = 1.0;
        /// <summary>Cylinder circumradius, metres.</summary>
        public double Radius = 0.5;
        /// <summary>Height, metres.</summary>
        public double Height = 2.0;
        /// <summary>Radius drones keep clear of, metres.</summary>
        public double SafetyRadius;
    }

    /// <summary>
    /// A drone and its camera (<c>vp4d_drone_desc</c>); values are checked
    /// when the world is built. The defaults are the Python binding's.
    /// </summary>
    public sealed class DroneDesc
    {
        /// <summary>Pose at t = 0 (its pitch is not read: the mount is <see cref="Tilt"/>).</summary>
        public Pose Start;
        /// <summary>Image width, pixels (required: 0 is refused when the world is built).</summary>
        public int Width;
        /// <summary>Image height, pixels (required).</summary>
        public int Height;
        /// <summary>Focal length, pixels (required).</summary>
        public double FocalPx;
        /// <summary>Principal point x, pixels; null: the image centre (give both or neither).</summary>
        public double? Cx;
        /// <summary>Principal point y, pixels; null: the image centre.</summary>
        public double? Cy;
        /// <summary>Mount tilt from straight down, radians (pi/2 - pitch).</summary>
        public double Tilt = 1.2;
        /// <summary>m/s.</summary>
        public double MaxSpeed = 2.0;
        /// <summary>The camera's pitch below the horizon, radians (pi/2 - <see cref="Tilt"/>).</summary>
        public double Pitch
        {
            get { return Math.PI / 2 - Tilt; }
        }

        /// <summary>The vertical field of view, degrees, as Unity's <c>Camera.fieldOfView</c> takes it.</summary>
        public double VerticalFieldOfViewDeg
        {
            get { return 2.0 * Math.Atan(0.5 * Height / FocalPx) * 180.0 / Math.PI; }
        }
        /// <summary>rad/s.</summary>
        public double MaxYawRate = 0.8;
        /// <summary>Metres.</summary>
        public double SafetyRadius = 0.5;
    }

    /// <summary>
    /// A mesh actor (<c>vp4d_mesh_actor_desc</c>): triangles in its local
    /// frame (x forward, y left, z up, base on z = 0) and per step either a
    /// ground pose (<see cref="Poses"/>) or a rigid placement
    /// (<see cref="Placements"/>, 7 doubles a step: x, y, z, qx, qy, qz, qw).
    /// </summary>
    public sealed class MeshActorDesc
    {
        /// <summary>x, y, z of each vertex.</summary>
        public double[] Vertices;
        /// <summary>Three vertex indices per triangle, counter-clockwise seen from outside.</summary>
        public int[] Indices;
        /// <summary>null: every triangle is its own face; else one face id per triangle, 0 .. F-1 all used.</summary>
        public int[] FaceIds;
        /// <summary>One ground pose per step, or null when <see cref="Placements"/> is given.</summary>
        public Pose2[] Poses;
        /// <summary>7 doubles per step, or null when <see cref="Poses"/> is given.</summary>
        public double[] Placements;
        /// <summary>Radius drones keep clear of, metres.</summary>
        public double SafetyRadius;
        /// <summary>Display name; null: <c>actor&lt;index&gt;</c>.</summary>
        public string Name;
    }

    /// <summary>
    /// Builds a world from a height map, actors, drones and set meshes, as an
    /// engine holds its scene. Calls are serialised (a builder needs one call
    /// at a time). <see cref="Build"/> uses it up.
    /// </summary>
    public sealed class WorldBuilder : NativeObject
    {
        private readonly object _gate = new object();

        /// <summary>
        /// Starts a world: <paramref name="heights"/> holds nx * ny cells,
        /// x-major (<c>heights[i * ny + j]</c> is cell x = i, y = j, metres),
        /// <paramref name="cellSize"/> metres, the corner of cell (0, 0) at
        /// (originX, originY); <paramref name="horizon"/> steps of
        /// <paramref name="step"/> seconds.
        /// </summary>
        public WorldBuilder(double[] heights, int nx, int ny, double cellSize, double originX, double originY,
            int horizon, double step) : base(New(heights, nx, ny, cellSize, originX, originY, horizon, step)) { }

        private static WorldBuilderHandle New(double[] heights, int nx, int ny, double cellSize, double originX,
            double originY, int horizon, double step)
        {
            Library.CheckAbi();
            if (heights == null)
                throw new ArgumentNullException("heights");
            if (nx < 0 || ny < 0 || (long)nx * ny != heights.LongLength)
                throw new Vp4dException(Status.InvalidArgument,
                    "heights: " + heights.LongLength + " values for nx = " + nx + " by ny = " + ny);
            WorldBuilderHandle h;
            Vp4dException.Check(Native.vp4d_world_builder_new(heights, Sizes.Of(nx), Sizes.Of(ny), cellSize, originX,
                originY, Sizes.Index(horizon, "horizon"), step, out h));
            return h;
        }

        private WorldBuilderHandle H
        {
            get { CheckAlive(); return (WorldBuilderHandle)Handle; }
        }

        /// <summary>Adds a box or cylinder actor with one ground pose per step.</summary>
        public void AddActor(ActorDesc desc, Pose2[] trajectory)
        {
            if (desc == null)
                throw new ArgumentNullException("desc");
            if (trajectory == null)
                throw new ArgumentNullException("trajectory");
            var d = new Native.vp4d_actor_desc
            {
                struct_size = Sizes.Of<Native.vp4d_actor_desc>(),
                shape = (uint)desc.Shape,
                faces_or_sides = desc.Shape == ActorShape.Box ? (desc.FacePerTriangle ? 1u : 0u)
                    : Sizes.Index(desc.Sides, "desc.Sides"),
                length = desc.Length,
                width = desc.Width,
                radius = desc.Radius,
                height = desc.Height,
                safety_radius = desc.SafetyRadius,
            };
            var poses = Pose2.ToNative(trajectory);
            lock (_gate)
                Vp4dException.Check(Native.vp4d_world_builder_add_actor(H, ref d, poses, Sizes.Of(poses.Length)));
        }

        /// <summary>Adds a drone.</summary>
        public void AddDrone(DroneDesc desc)
        {
            if (desc == null)
                throw new ArgumentNullException("desc");
            if (desc.Cx.HasValue != desc.Cy.HasValue)
                throw new Vp4dException(Status.InvalidArgument, "desc.Cx, desc.Cy: give both or neither");
            var d = new Native.vp4d_drone_desc
            {
                struct_size = Sizes.Of<Native.vp4d_drone_desc>(),
                width = Sizes.Index(desc.Width, "desc.Width"),
                height = Sizes.Index(desc.Height, "desc.Height"),
                has_principal_point = desc.Cx.HasValue ? 1u : 0u,
                start = desc.Start.ToNative(),
                focal_px = desc.FocalPx,
                cx = desc.Cx.GetValueOrDefault(),
                cy = desc.Cy.GetValueOrDefault(),
                tilt = desc.Tilt,
                max_speed = desc.MaxSpeed,
                max_yaw_rate = desc.MaxYawRate,
                safety_radius = desc.SafetyRadius,
            };
            lock (_gate)
                Vp4dException.Check(Native.vp4d_world_builder_add_drone(H, ref d));
        }

        /// <summary>
        /// Adds a static mesh of the set (occluder and obstacle): x, y, z per
        /// vertex (world frame, z up) and three indices per triangle.
        /// </summary>
        public void AddMesh(string name, double[] vertices, int[] indices)
        {
            if (vertices == null)
                throw new ArgumentNullException("vertices");
            if (indices == null)
                throw new ArgumentNullException("indices");
            if (vertices.Length % 3 != 0)
                throw new Vp4dException(Status.InvalidArgument, "vertices: " + vertices.Length + " values, not x, y, z triples");
            if (indices.Length % 3 != 0)
                throw new Vp4dException(Status.InvalidArgument, "indices: " + indices.Length + " values, not triangles");
            var n = name == null ? null : Utf8.ToNulTerminated(name, "name");
            var ix = Unsigned(indices, "indices");
            lock (_gate)
                Vp4dException.Check(Native.vp4d_world_builder_add_mesh(H, n, vertices, Sizes.Of(vertices.Length / 3), ix,
                    Sizes.Of(ix.Length / 3)));
        }

        /// <summary>Adds a mesh actor.</summary>
        public void AddMeshActor(MeshActorDesc desc)
        {
            if (desc == null)
                throw new ArgumentNullException("desc");
            if (desc.Vertices == null)
                throw new ArgumentNullException("desc.Vertices");
            if (desc.Indices == null)
                throw new ArgumentNullException("desc.Indices");
            if (desc.Vertices.Length % 3 != 0)
                throw new Vp4dException(Status.InvalidArgument, "desc.Vertices: " + desc.Vertices.Length + " values, not x, y, z triples");
            if (desc.Indices.Length % 3 != 0)
                throw new Vp4dException(Status.InvalidArgument, "desc.Indices: " + desc.Indices.Length + " values, not triangles");
            if (desc.Placements != null && desc.Placements.Length % 7 != 0)
                throw new Vp4dException(Status.InvalidArgument, "desc.Placements: " + desc.Placements.Length + " values, not 7 per step");
            var d = new Native.vp4d_mesh_actor_desc();
            Vp4dException.Check(Native.vp4d_mesh_actor_desc_init(ref d));
            var indices = Unsigned(desc.Indices, "desc.Indices");
            var faceIds = desc.FaceIds == null ? null : Unsigned(desc.FaceIds, "desc.FaceIds");
            var poses = desc.Poses == null ? null : Pose2.ToNative(desc.Poses);
            var name = desc.Name == null ? null : Utf8.ToNulTerminated(desc.Name, "desc.Name");
            using (var pins = new Pins())
            {
                d.vertices = pins.Add(desc.Vertices);
                d.vertex_count = Sizes.Of(desc.Vertices.Length / 3);
                d.indices = pins.Add(indices);
                d.triangle_count = Sizes.Of(indices.Length / 3);
                d.face_ids = pins.Add(faceIds);
                d.poses = pins.Add(poses);
                d.placements = pins.Add(desc.Placements);
                d.steps = Sizes.Of(poses != null ? poses.Length : desc.Placements != null ? desc.Placements.Length / 7 : 0);
                d.safety_radius = desc.SafetyRadius;
                d.name = pins.Add(name);
                lock (_gate)
                    Vp4dException.Check(Native.vp4d_world_builder_add_mesh_actor(H, ref d));
            }
        }

        /// <summary>
        /// Validates everything and builds the world; the message of a failure
        /// names the bad field. The builder is used up either way.
        /// </summary>
        public World Build()
        {
            WorldHandle h;
            lock (_gate)
                Vp4dException.Check(Native.vp4d_world_builder_build(H, out h));
            return new World(h);
        }

        private static uint[] Unsigned(int[] values, string name)
        {
            var u = new uint[values.Length];
            for (int i = 0; i < values.Length; i++)
            {
                if (values[i] < 0)
                    throw new Vp4dException(Status.OutOfRange, name + "[" + i + "] = " + values[i] + ": must not be negative");
                u[i] = (uint)values[i];
            }
            return u;
        }
    }
}
