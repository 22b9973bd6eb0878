using System;

namespace Vp4d
{
    /// <summary>Options of <see cref="Plan.Smooth"/> (<c>vp4d_smooth_desc</c>); 0 keeps a default.</summary>
    public sealed class SmoothOptions
    {
        /// <summary>false: a smoothing that breaks clearance throws INFEASIBLE; true: it is returned with its violations.</summary>
        public bool AllowViolations;
        /// <summary>Shorten segments with slack after stretching, to catch up with the plan's clock.</summary>
        public bool CatchUp = true;
        /// <summary>Speed limit for every drone, m/s; 0: each drone's own.</summary>
        public double MaxSpeed;
        /// <summary>Acceleration limit for every drone, m/s^2; 0: each drone's own.</summary>
        public double MaxAcceleration;
        /// <summary>Yaw-rate limit for every drone, rad/s; 0: each drone's own.</summary>
        public double MaxYawRate;
        /// <summary>Spacing of the clearance checks, seconds; 0: 0.05.</summary>
        public double CheckInterval;
        /// <summary>Rate of <see cref="Smoothing.Samples"/>, Hz; 0: 20.</summary>
        public double SampleRate;
    }

    /// <summary>One sample of a smoothed trajectory (<c>vp4d_sample</c>): time, pose, rates.</summary>
    public struct Sample
    {
        /// <summary>Seconds since the start.</summary>
        public double T;
        /// <summary>Position x, metres.</summary>
        public double X;
        /// <summary>Position y, metres.</summary>
        public double Y;
        /// <summary>Altitude, metres.</summary>
        public double Z;
        /// <summary>Heading, radians, unwrapped.</summary>
        public double Yaw;
        /// <summary>Camera pitch below the horizon, radians.</summary>
        public double Pitch;
        /// <summary>Velocity x, m/s.</summary>
        public double Vx;
        /// <summary>Velocity y, m/s.</summary>
        public double Vy;
        /// <summary>Velocity z, m/s.</summary>
        public double Vz;
        /// <summary>Acceleration x, m/s^2.</summary>
        public double Ax;
        /// <summary>Acceleration y, m/s^2.</summary>
        public double Ay;
        /// <summary>Acceleration z, m/s^2.</summary>
        public double Az;
        /// <summary>rad/s.</summary>
        public double YawRate;

        /// <summary>The sample's pose (with its pitch).</summary>
        public Pose Pose
        {
            get { return new Pose(X, Y, Z, Yaw, Pitch); }
        }
    }

    /// <summary>What a clearance violation hit (<c>VP4D_VIOLATION_*</c>).</summary>
    public enum ViolationKind
    {
        /// <summary>The height map.</summary>
        Map = 0,
        /// <summary>A set mesh.</summary>
        Set = 1,
        /// <summary>An actor (Other is its index).</summary>
        Actor = 2,
        /// <summary>Another drone (Other is its index).</summary>
        Drone = 3,
    }

    /// <summary>A failed clearance check (<c>vp4d_violation</c>).</summary>
    public struct Violation
    {
        /// <summary>The drone that failed.</summary>
        public int Drone;
        /// <summary>What it came too close to.</summary>
        public ViolationKind Kind;
        /// <summary>The actor or other drone; 0 for the map and the set.</summary>
        public int Other;
        /// <summary>Seconds since the start.</summary>
        public double Time;
        /// <summary>Distance, metres (negative: inside a height-map box).</summary>
        public double Distance;
        /// <summary>The distance needed, metres.</summary>
        public double Required;
        /// <summary>Where the drone was: x, metres.</summary>
        public double X;
        /// <summary>y, metres.</summary>
        public double Y;
        /// <summary>z, metres.</summary>
        public double Z;
    }

    /// <summary>A smoothing's figures (<c>vp4d_smooth_info</c>).</summary>
    public sealed class SmoothingInfo
    {
        /// <summary>Trajectories (one per plan drone).</summary>
        public int Drones { get; internal set; }
        /// <summary>Segments (plan steps - 1).</summary>
        public int Segments { get; internal set; }
        /// <summary>Segments whose duration differs from the plan's step.</summary>
        public int RetimedSegments { get; internal set; }
        /// <summary>Segments flown straight because the smooth curve broke clearance.</summary>
        public int FallbackSegments { get; internal set; }
        /// <summary>Every clearance check passed.</summary>
        public bool Clear { get; internal set; }
        /// <summary>Failed clearance checks (0 unless AllowViolations).</summary>
        public long Violations { get; internal set; }
        /// <summary>End of the smoothed trajectories, seconds.</summary>
        public double Duration { get; internal set; }
        /// <summary>End of the plan, seconds ((steps - 1) x step).</summary>
        public double PlanDuration { get; internal set; }
        /// <summary>Largest lag of a step pose behind its step time, seconds.</summary>
        public double MaxLag { get; internal set; }
        /// <summary>Smoothing time, milliseconds.</summary>
        public double Millis { get; internal set; }
        /// <summary>The rate of <see cref="Smoothing.Samples"/>, Hz.</summary>
        public double SampleRate { get; internal set; }
    }

    /// <summary>The hand-off formats of <see cref="Smoothing.Export"/> (<c>VP4D_EXPORT_*</c>; the CLI's <c>--format</c>).</summary>
    public enum ExportFormat
    {
        /// <summary><c>drone,t,x,y,z,yaw,pitch,vx,vy,vz</c> CSV (geo columns appended with a geo origin).</summary>
        Csv = 1,
        /// <summary>JSON samples (<c>vp4d-samples/1</c>) with the smoothing report.</summary>
        Json = 2,
        /// <summary>A QGroundControl <c>.plan</c> mission (one drone; needs a geo origin).</summary>
        QgcPlan = 3,
        /// <summary>A KML path per drone (needs a geo origin).</summary>
        Kml = 4,
        /// <summary>A USD stage (<c>.usda</c>): a camera per drone, optionally the scene.</summary>
        Usd = 5,
        /// <summary>glTF 2.0 (<c>.gltf</c>, or <c>.glb</c> with <see cref="ExportOptions.Binary"/>).</summary>
        Gltf = 6,
        /// <summary>A Litchi mission CSV (one drone; needs a geo origin).</summary>
        Litchi = 7,
        /// <summary>A DJI WPML mission <c>.kmz</c> (one drone; needs a geo origin).</summary>
        Wpml = 8,
    }

    /// <summary>What written altitudes are measured from (<c>VP4D_ALTITUDE_*</c>; the CLI's <c>--altitude</c>).</summary>
    public enum AltitudeReference
    {
        /// <summary>The format's default: ellipsoid for CSV, JSON and KML, take-off for the missions.</summary>
        Default = 0,
        /// <summary>Above the take-off point (the ground below the first waypoint).</summary>
        Takeoff = 1,
        /// <summary>Geodetic: above the WGS84 ellipsoid.</summary>
        Ellipsoid = 2,
        /// <summary>Above the height map under the drone.</summary>
        Ground = 3,
    }

    /// <summary>A WGS84 origin of the local frame: degrees, metres, compass degrees of +y.</summary>
    public sealed class GeoOrigin
    {
        /// <summary>Degrees north.</summary>
        public double Latitude;
        /// <summary>Degrees east.</summary>
        public double Longitude;
        /// <summary>Geodetic altitude of the ground plane z = 0 at the origin, metres.</summary>
        public double Altitude;
        /// <summary>Compass heading of the local +y axis, degrees.</summary>
        public double Heading;
    }

    /// <summary>Options of <see cref="Smoothing.Export"/> (<c>vp4d_export_desc</c>).</summary>
    public sealed class ExportOptions
    {
        /// <summary>The format (default CSV).</summary>
        public ExportFormat Format = ExportFormat.Csv;
        /// <summary>What altitudes are measured from.</summary>
        public AltitudeReference Altitude = AltitudeReference.Default;
        /// <summary>USD and glTF: the actors and the set too.</summary>
        public bool WithScene;
        /// <summary>glTF as binary <c>.glb</c>.</summary>
        public bool Binary;
        /// <summary>Only this trajectory; -1 (default): every one (the one-drone formats need one then).</summary>
        public int Drone = -1;
        /// <summary>Sample rate, Hz, within (0, 1000]; 0: 20 Hz, and for the missions a waypoint per plan step.</summary>
        public double Rate;
        /// <summary>The geo origin; null: the world's (its scenario file's).</summary>
        public GeoOrigin Geo;
    }

    /// <summary>
    /// Smooth, time-parameterised trajectories through a plan's poses
    /// (minimum-jerk, within the limits, checked for clearance): what a
    /// timeline or a flight controller plays. Immutable; thread-safe.
    /// </summary>
    public sealed class Smoothing : NativeObject
    {
        private Smoothing(SmoothHandle h) : base(h) { }

        internal static Smoothing Make(World world, Plan plan, SmoothOptions options)
        {
            if (world == null)
                throw new ArgumentNullException("world");
            if (options == null)
                options = new SmoothOptions();
            var d = new Native.vp4d_smooth_desc();
            d.struct_size = Sizes.Of<Native.vp4d_smooth_desc>(); // the init fills up to the caller's size
            Vp4dException.Check(Native.vp4d_smooth_desc_init(ref d));
            d.allow_violations = options.AllowViolations ? 1u : 0u;
            d.catch_up = options.CatchUp ? 1u : 0u;
            if (options.MaxSpeed != 0) d.max_speed = options.MaxSpeed;
            if (options.MaxAcceleration != 0) d.max_acceleration = options.MaxAcceleration;
            if (options.MaxYawRate != 0) d.max_yaw_rate = options.MaxYawRate;
            if (options.CheckInterval != 0) d.check_interval = options.CheckInterval;
            if (options.SampleRate != 0) d.sample_rate = options.SampleRate;
            SmoothHandle h;
            Vp4dException.Check(Native.vp4d_plan_smooth(world.H, plan.H, ref d, out h));
            return new Smoothing(h);
        }

        private SmoothHandle H
        {
            get { CheckAlive(); return (SmoothHandle)Handle; }
        }

        /// <summary>
        /// The smoothing as <c>vp4d export</c> writes it (<c>vp4d_smooth_export</c>): the file's bytes,
        /// UTF-8 text or binary (<c>.glb</c>, <c>.kmz</c>). <paramref name="world"/> is the world the plan
        /// was made on. A request the format cannot take throws <see cref="Vp4dException"/> with
        /// <see cref="Status.InvalidArgument"/>, naming the desc field.
        /// </summary>
        public byte[] Export(World world, ExportOptions options)
        {
            if (world == null)
                throw new ArgumentNullException("world");
            if (options == null)
                options = new ExportOptions();
            var d = new Native.vp4d_export_desc();
            d.struct_size = Sizes.Of<Native.vp4d_export_desc>();
            Vp4dException.Check(Native.vp4d_export_desc_init(ref d));
            d.format = (uint)options.Format;
            d.altitude = (uint)options.Altitude;
            d.with_scene = options.WithScene ? 1u : 0u;
            d.binary = options.Binary ? 1u : 0u;
            if (options.Drone != -1)
                d.drone = Sizes.Index(options.Drone, "drone");
            d.rate = options.Rate;
            if (options.Geo != null)
            {
                d.use_geo = 1;
                d.geo_latitude = options.Geo.Latitude;
                d.geo_longitude = options.Geo.Longitude;
                d.geo_altitude = options.Geo.Altitude;
                d.geo_heading = options.Geo.Heading;
            }
            var h = H;
            var w = world.H;
            return Sizes.Fetch((byte[] b, UIntPtr c, out UIntPtr l) => Native.vp4d_smooth_export(w, h, ref d, b, c, out l));
        }

        /// <summary>The smoothing's figures.</summary>
        public SmoothingInfo Info
        {
            get
            {
                var i = new Native.vp4d_smooth_info
                {
                    struct_size = Sizes.Of<Native.vp4d_smooth_info>(),
                };
                Vp4dException.Check(Native.vp4d_smooth_get_info(H, ref i));
                return new SmoothingInfo
                {
                    Drones = (int)i.drones,
                    Segments = (int)i.segments,
                    RetimedSegments = (int)i.retimed_segments,
                    FallbackSegments = (int)i.fallback_segments,
                    Clear = i.clear != 0,
                    Violations = (long)i.violations,
                    Duration = i.duration,
                    PlanDuration = i.plan_duration,
                    MaxLag = i.max_lag,
                    Millis = i.wall_seconds * 1e3,
                    SampleRate = i.sample_rate,
                };
            }
        }

        /// <summary>Drone <paramref name="drone"/>'s samples at the sample rate, from 0 to the duration.</summary>
        public Sample[] Samples(int drone)
        {
            var h = H;
            var d = Sizes.Index(drone, "drone");
            var raw = Sizes.Fetch((Native.vp4d_sample[] b, UIntPtr c, out UIntPtr l) => Native.vp4d_smooth_get_samples(h, d, b, c, out l));
            var result = new Sample[raw.Length];
            for (int i = 0; i < raw.Length; i++)
            {
                var q = raw[i];
                result[i] = new Sample
                {
                    T = q.t, X = q.x, Y = q.y, Z = q.z, Yaw = q.yaw, Pitch = q.pitch,
                    Vx = q.vx, Vy = q.vy, Vz = q.vz, Ax = q.ax, Ay = q.ay, Az = q.az, YawRate = q.yaw_rate,
                };
            }
            return result;
        }

        /// <summary>When the fleet passes each plan step, seconds.</summary>
        public double[] KnotTimes
        {
            get
            {
                var h = H;
                return Sizes.Fetch((double[] b, UIntPtr c, out UIntPtr l) => Native.vp4d_smooth_get_knot_times(h, b, c, out l));
            }
        }

        /// <summary>Failed clearance check <paramref name="index"/> (time order; the first 10,000 are kept).</summary>
        public Violation GetViolation(long index)
        {
            if (index < 0)
                throw new Vp4dException(Status.OutOfRange, "index = " + index + ": must not be negative");
            var v = new Native.vp4d_violation
            {
                struct_size = Sizes.Of<Native.vp4d_violation>(),
            };
            Vp4dException.Check(Native.vp4d_smooth_get_violation(H, (ulong)index, ref v));
            return new Violation
            {
                Drone = (int)v.drone,
                Kind = (ViolationKind)v.kind,
                Other = (int)v.other,
                Time = v.time,
                Distance = v.distance,
                Required = v.required,
                X = v.x,
                Y = v.y,
                Z = v.z,
            };
        }
    }
}
