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

    /// <summary>
    /// A box or cylinder actor (<c>vp4d_actor_desc</c>); values are checked
    /// when the world is built. Its poses are <see cref="WorldBuilder.AddActor"/>'s
    /// trajectory.
    /// </summary>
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
        /// <summary>Display name; null: <c>actor&lt;index&gt;</c>.</summary>
        public string Name;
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
        /// <summary>
        /// Principal point x, pixels from the left edge; null: the image centre
        /// (give both or neither; 0 and 0 is the image centre too, as in
        /// <c>vp4d_camera</c>). <see cref="World.Drone"/> fills in the centre.
        /// </summary>
        public double? Cx;
        /// <summary>Principal point y, pixels from the top edge; null: the image centre.</summary>
        public double? Cy;
        /// <summary>Mount tilt from straight down, radians (pi/2 - pitch).</summary>
        public double Tilt = 1.2;
        /// <summary>Speed limit, m/s.</summary>
        public double MaxSpeed = 2.0;
        /// <summary>Acceleration limit, m/s^2 (above 0): the dynamic lattice's and the smoothing's.</summary>
        public double MaxAcceleration = 3.0;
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
        /// <summary>Yaw-rate limit, rad/s.</summary>
        public double MaxYawRate = 0.8;
        /// <summary>Yaw-acceleration limit, rad/s^2 (above 0).</summary>
        public double MaxYawAcceleration = 2.0;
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
        /// Starts a world (<c>vp4d_world_builder_desc</c>): <paramref name="heights"/>
        /// holds nx * ny cells, x-major (<c>heights[i * ny + j]</c> is cell
        /// x = i, y = j, metres), or is null for a flat map (every height 0);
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
            if (heights != null && (nx < 0 || ny < 0 || (long)nx * ny != heights.LongLength))
                throw new Vp4dException(Status.InvalidArgument,
                    "heights: " + heights.LongLength + " values for nx = " + nx + " by ny = " + ny);
            var d = new Native.vp4d_world_builder_desc();
            d.struct_size = Sizes.Of<Native.vp4d_world_builder_desc>(); // the init fills up to the caller's size
            Vp4dException.Check(Native.vp4d_world_builder_desc_init(ref d));
            d.map_nx = Sizes.Index(nx, "nx");
            d.map_ny = Sizes.Index(ny, "ny");
            d.steps = Sizes.Index(horizon, "horizon");
            d.cell_size = cellSize;
            d.origin_x = originX;
            d.origin_y = originY;
            d.step_seconds = step;
            WorldBuilderHandle h;
            using (var pins = new Pins())
            {
                d.heights = pins.Add(heights);
                Vp4dException.Check(Native.vp4d_world_builder_new(ref d, out h));
            }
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
            var d = new Native.vp4d_actor_desc();
            d.struct_size = Sizes.Of<Native.vp4d_actor_desc>(); // the init fills up to the caller's size
            Vp4dException.Check(Native.vp4d_actor_desc_init(ref d));
            d.shape = (uint)desc.Shape;
            if (desc.Shape == ActorShape.Box)
                d.box_faces = desc.FacePerTriangle ? 1u : 0u; // VP4D_BOX_FACES_TRIANGLES : VP4D_BOX_FACES_SIDES
            else
                d.sides = Sizes.Index(desc.Sides, "desc.Sides");
            d.length = desc.Length;
            d.width = desc.Width;
            d.radius = desc.Radius;
            d.height = desc.Height;
            d.safety_radius = desc.SafetyRadius;
            var poses = Pose2.ToNative(trajectory);
            var name = desc.Name == null ? null : Utf8.ToNulTerminated(desc.Name, "desc.Name");
            using (var pins = new Pins())
            {
                d.poses = pins.Add(poses);
                d.steps = Sizes.Of(poses.Length);
                d.name = pins.Add(name);
                lock (_gate)
                    Vp4dException.Check(Native.vp4d_world_builder_add_actor(H, ref d));
            }
        }

        /// <summary>Adds a drone.</summary>
        public void AddDrone(DroneDesc desc)
        {
            if (desc == null)
                throw new ArgumentNullException("desc");
            if (desc.Cx.HasValue != desc.Cy.HasValue)
                throw new Vp4dException(Status.InvalidArgument, "desc.Cx, desc.Cy: give both or neither");
            var d = new Native.vp4d_drone_desc();
            d.struct_size = Sizes.Of<Native.vp4d_drone_desc>(); // the init fills up to the caller's size
            Vp4dException.Check(Native.vp4d_drone_desc_init(ref d));
            d.start = desc.Start.ToNative();
            d.camera = new Native.vp4d_camera
            {
                width = Sizes.Index(desc.Width, "desc.Width"),
                height = Sizes.Index(desc.Height, "desc.Height"),
                focal_px = desc.FocalPx,
                // (0, 0): the image centre.
                cx = desc.Cx.GetValueOrDefault(),
                cy = desc.Cy.GetValueOrDefault(),
            };
            d.tilt = desc.Tilt;
            d.max_speed = desc.MaxSpeed;
            d.max_yaw_rate = desc.MaxYawRate;
            d.max_acceleration = desc.MaxAcceleration;
            d.max_yaw_acceleration = desc.MaxYawAcceleration;
            d.safety_radius = desc.SafetyRadius;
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
            d.struct_size = Sizes.Of<Native.vp4d_mesh_actor_desc>(); // the init fills up to the caller's size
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
