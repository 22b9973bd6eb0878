using System;

namespace Vp4d
{
    /// <summary>Text formats of <see cref="World.FromText"/> (<c>VP4D_FORMAT_*</c>).</summary>
    public enum ScenarioFormat
    {
        /// <summary>YAML.</summary>
        Yaml = 0,
        /// <summary>JSON.</summary>
        Json = 1,
        /// <summary>TOML.</summary>
        Toml = 2,
    }

    /// <summary>
    /// A camera pose: position (metres, z up), heading <see cref="Yaw"/>
    /// (radians, 0 along +x, counter-clockwise) and the camera's
    /// <see cref="Pitch"/> (radians below the horizon; pi/2 looks straight
    /// down). Plans fill all five; <see cref="Coverage.Query"/> and
    /// <see cref="Planner.Evaluate(World, Pose[][])"/> film with each drone's
    /// own camera mount, reading X, Y, Z and Yaw only. Yaw is not wrapped
    /// (plans keep it continuous). The four-value constructor sets Pitch to
    /// NaN ("not given"); <c>default(Pose)</c> and object initialisers leave
    /// it 0 (level).
    /// </summary>
    public struct Pose
    {
        /// <summary>x, metres.</summary>
        public double X;
        /// <summary>y, metres.</summary>
        public double Y;
        /// <summary>Altitude, metres.</summary>
        public double Z;
        /// <summary>Heading, radians (0 along +x, counter-clockwise).</summary>
        public double Yaw;
        /// <summary>Camera angle below the horizon, radians; NaN: not given.</summary>
        public double Pitch;

        /// <summary>A pose without a pitch (NaN).</summary>
        public Pose(double x, double y, double z, double yaw) : this(x, y, z, yaw, double.NaN) { }

        /// <summary>A pose with the camera's pitch.</summary>
        public Pose(double x, double y, double z, double yaw, double pitch)
        {
            X = x;
            Y = y;
            Z = z;
            Yaw = yaw;
            Pitch = pitch;
        }

        internal Native.vp4d_pose ToNative()
        {
            return new Native.vp4d_pose { x = X, y = Y, z = Z, yaw = Yaw };
        }

        internal static Native.vp4d_pose[] ToNative(Pose[] poses)
        {
            var n = new Native.vp4d_pose[poses.Length];
            for (int i = 0; i < n.Length; i++)
                n[i] = poses[i].ToNative();
            return n;
        }

        internal static Pose FromNative(Native.vp4d_pose p, double pitch)
        {
            return new Pose(p.x, p.y, p.z, p.yaw, pitch);
        }

        /// <summary>
        /// The pose in Unity's frame (y up, left-handed, degrees): position
        /// (X, Z, Y), and Euler angles for <c>Quaternion.Euler(EulerX,
        /// EulerY, 0)</c> whose forward axis is the camera's optical axis
        /// (EulerX = pitch, EulerY = 90 - yaw). A NaN pitch counts as level.
        /// </summary>
        public UnityTransform ToUnity()
        {
            return UnityTransform.From(X, Y, Z, Yaw, Pitch);
        }

        /// <summary>The pose as text, for logs.</summary>
        public override string ToString()
        {
            return string.Format("({0}, {1}, {2}, yaw {3}, pitch {4})", X, Y, Z, Yaw, Pitch);
        }
    }

    /// <summary>
    /// A position and Euler angles in Unity's convention (y up, left-handed,
    /// degrees; rotation order Z, X, Y as <c>Quaternion.Euler</c> applies it).
    /// Plain doubles, so that this assembly needs no UnityEngine.
    /// </summary>
    public struct UnityTransform
    {
        /// <summary>Unity x: vp4d's x.</summary>
        public double X;
        /// <summary>Unity y (up): vp4d's z.</summary>
        public double Y;
        /// <summary>Unity z: vp4d's y.</summary>
        public double Z;
        /// <summary>Rotation about x, degrees: the pitch (positive looks down).</summary>
        public double EulerX;
        /// <summary>Rotation about y, degrees: 90 - yaw.</summary>
        public double EulerY;
        /// <summary>Rotation about z, degrees: 0 (no roll).</summary>
        public double EulerZ;

        internal static UnityTransform From(double x, double y, double z, double yaw, double pitch)
        {
            const double deg = 180.0 / Math.PI;
            // vp4d's (x, y, z) is right-handed z up; swapping y and z gives
            // Unity's left-handed y up. The heading (cos yaw, sin yaw) then
            // lies along Unity's (x, z), which Euler Y = 90 deg - yaw points
            // Unity's forward (+z) along; positive Euler X looks down.
            return new UnityTransform
            {
                X = x,
                Y = z,
                Z = y,
                EulerX = double.IsNaN(pitch) ? 0.0 : pitch * deg,
                EulerY = 90.0 - yaw * deg,
                EulerZ = 0.0,
            };
        }
    }

    /// <summary>A ground pose of an actor: x, y (metres) and heading (radians).</summary>
    public struct Pose2
    {
        /// <summary>x, metres.</summary>
        public double X;
        /// <summary>y, metres.</summary>
        public double Y;
        /// <summary>Heading, radians.</summary>
        public double Yaw;

        /// <summary>A ground pose.</summary>
        public Pose2(double x, double y, double yaw)
        {
            X = x;
            Y = y;
            Yaw = yaw;
        }

        internal Native.vp4d_pose2 ToNative()
        {
            return new Native.vp4d_pose2 { x = X, y = Y, yaw = Yaw };
        }

        internal static Native.vp4d_pose2[] ToNative(Pose2[] poses)
        {
            var n = new Native.vp4d_pose2[poses.Length];
            for (int i = 0; i < n.Length; i++)
                n[i] = poses[i].ToNative();
            return n;
        }
    }

    /// <summary>A world's counts (<c>vp4d_world_info</c>).</summary>
    public sealed class WorldInfo
    {
        /// <summary>Drones to plan for.</summary>
        public int Drones { get; internal set; }
        /// <summary>Actors to film.</summary>
        public int Actors { get; internal set; }
        /// <summary>Coverage faces over all actors.</summary>
        public int Faces { get; internal set; }
        /// <summary>Steps of the plan (the horizon).</summary>
        public int Horizon { get; internal set; }
        /// <summary>Height-map cells along x.</summary>
        public int MapNx { get; internal set; }
        /// <summary>Height-map cells along y.</summary>
        public int MapNy { get; internal set; }
        /// <summary>Triangles of the set's meshes.</summary>
        public int SetTriangles { get; internal set; }
        /// <summary>Height-map cell size, metres.</summary>
        public double CellSize { get; internal set; }
        /// <summary>Seconds per step.</summary>
        public double StepSeconds { get; internal set; }
    }

    /// <summary>
    /// A world: the set (height map and meshes), the actors' motion and the
    /// drones. Immutable, so it may be used from many threads at once.
    /// Dispose it when done; engines, plans and replanners made from it stay
    /// valid after it is disposed.
    /// </summary>
    public sealed class World : NativeObject
    {
        internal World(WorldHandle handle) : base(handle) { }

        internal WorldHandle H
        {
            get { CheckAlive(); return (WorldHandle)Handle; }
        }

        /// <summary>
        /// Loads a scenario file (vp4d YAML, JSON or TOML, a GreedyPerspectives
        /// YAML, or a glTF scene). Throws <see cref="Vp4dException"/> with
        /// <see cref="Status.Io"/> for a missing file, <see cref="Status.Parse"/>
        /// for bad syntax, <see cref="Status.InvalidArgument"/> for bad values.
        /// </summary>
        public static World Load(string path)
        {
            Library.CheckAbi();
            var bytes = Utf8.ToNulTerminated(path, "path");
            WorldHandle h;
            Vp4dException.Check(Native.vp4d_world_load(bytes, out h));
            return new World(h);
        }

        /// <summary>
        /// How many start configurations a GreedyPerspectives <c>starts.csv</c>
        /// (rows <c>x,y,z,theta</c>, one per drone) holds for this world's drones.
        /// </summary>
        public int StartConfigurations(string startsCsv)
        {
            var bytes = Utf8.ToNulTerminated(startsCsv, "startsCsv");
            uint n;
            Vp4dException.Check(Native.vp4d_world_start_configurations(H, bytes, out n));
            return (int)n;
        }

        /// <summary>
        /// A new world: this one with its drones at start configuration
        /// <paramref name="k"/> (from 0) of <paramref name="startsCsv"/>, as
        /// <c>vp4d reproduce table-3.2</c> plans it; this world is unchanged.
        /// </summary>
        public World WithStarts(string startsCsv, int k)
        {
            var bytes = Utf8.ToNulTerminated(startsCsv, "startsCsv");
            var index = Sizes.Index(k, "k");
            WorldHandle h;
            Vp4dException.Check(Native.vp4d_world_with_starts(H, bytes, index, out h));
            return new World(h);
        }

        /// <summary>
        /// Builds a world from scenario text; relative files it names are
        /// resolved from the current directory.
        /// </summary>
        public static World FromText(string text, ScenarioFormat format)
        {
            Library.CheckAbi();
            // NUL-terminated although the length is passed: an empty text
            // must still be a non-NULL pointer.
            var bytes = Utf8.ToNulTerminated(text, "text");
            WorldHandle h;
            Vp4dException.Check(
                Native.vp4d_world_load_from_memory(bytes, Sizes.Of(bytes.Length - 1), (uint)format, out h));
            return new World(h);
        }

        /// <summary>
        /// Drone <paramref name="drone"/> as the world holds it: start, camera
        /// (image size, focal length, principal point, mount tilt), limits
        /// (speed, yaw rate, acceleration) and safety radius. <see cref="DroneDesc.VerticalFieldOfViewDeg"/> is what
        /// a Unity camera's fieldOfView should be.
        /// </summary>
        public DroneDesc Drone(int drone)
        {
            var d = new Native.vp4d_drone_desc
            {
                struct_size = Sizes.Of<Native.vp4d_drone_desc>(),
            };
            Vp4dException.Check(Native.vp4d_world_get_drone(H, Sizes.Index(drone, "drone"), ref d));
            return new DroneDesc
            {
                Start = new Pose(d.start.x, d.start.y, d.start.z, d.start.yaw, Math.PI / 2 - d.tilt),
                Width = (int)d.camera.width,
                Height = (int)d.camera.height,
                FocalPx = d.camera.focal_px,
                Cx = d.camera.cx,
                Cy = d.camera.cy,
                Tilt = d.tilt,
                MaxSpeed = d.max_speed,
                MaxYawRate = d.max_yaw_rate,
                MaxAcceleration = d.max_acceleration,
                MaxYawAcceleration = d.max_yaw_acceleration,
                SafetyRadius = d.safety_radius,
            };
        }

        /// <summary>The world's counts.</summary>
        public WorldInfo Info
        {
            get
            {
                var i = new Native.vp4d_world_info();
                i.struct_size = Sizes.Of<Native.vp4d_world_info>();
                Vp4dException.Check(Native.vp4d_world_get_info(H, ref i));
                return new WorldInfo
                {
                    Drones = (int)i.drones,
                    Actors = (int)i.actors,
                    Faces = (int)i.faces,
                    Horizon = (int)i.steps,
                    MapNx = (int)i.map_nx,
                    MapNy = (int)i.map_ny,
                    SetTriangles = (int)i.set_triangles,
                    CellSize = i.cell_size,
                    StepSeconds = i.step_seconds,
                };
            }
        }
    }
}
