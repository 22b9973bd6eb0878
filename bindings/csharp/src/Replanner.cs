using System;

namespace Vp4d
{
    /// <summary>The built-in predictor of observed actors of a replanner or a simulation (<c>VP4D_PREDICTOR_*</c>).</summary>
    public enum Predictor
    {
        /// <summary>The script ahead plus the observed offset and its trend, fading (the default).</summary>
        Script = 0,
        /// <summary>A constant turn-rate and velocity Kalman filter on the observations alone.</summary>
        Observed = 1,
        /// <summary>
        /// The true future itself, for a <see cref="Simulation"/> only (a
        /// <see cref="Replanner"/> refuses it: no host has it): it bounds
        /// what any predictor could give.
        /// </summary>
        Oracle = 2,
    }

    /// <summary>A horizontal vector (<c>vp4d_vec2</c>): metres or m/s.</summary>
    public struct Vec2
    {
        /// <summary>x.</summary>
        public double X;
        /// <summary>y.</summary>
        public double Y;

        /// <summary>A horizontal vector.</summary>
        public Vec2(double x, double y)
        {
            X = x;
            Y = y;
        }

        internal static Native.vp4d_vec2[] ToNative(Vec2[] v)
        {
            var n = new Native.vp4d_vec2[v.Length];
            for (int i = 0; i < n.Length; i++)
                n[i] = new Native.vp4d_vec2 { x = v[i].X, y = v[i].Y };
            return n;
        }
    }

    /// <summary>
    /// What a drone is to fly at one instant (<c>vp4d_command</c>): the
    /// reference a flight controller tracks. Metres, seconds, radians, z up.
    /// </summary>
    public struct DroneCommand
    {
        /// <summary>The drone.</summary>
        public int Drone;
        /// <summary>Seconds on the world's clock.</summary>
        public double Time;
        /// <summary>Position x, metres.</summary>
        public double X;
        /// <summary>Position y, metres.</summary>
        public double Y;
        /// <summary>Position z, metres.</summary>
        public double Z;
        /// <summary>Velocity along x, m/s.</summary>
        public double Vx;
        /// <summary>Velocity along y, m/s.</summary>
        public double Vy;
        /// <summary>Velocity along z, m/s.</summary>
        public double Vz;
        /// <summary>Acceleration along x, m/s^2.</summary>
        public double Ax;
        /// <summary>Acceleration along y, m/s^2.</summary>
        public double Ay;
        /// <summary>Acceleration along z, m/s^2.</summary>
        public double Az;
        /// <summary>Yaw, radians (0 along +x, counter-clockwise).</summary>
        public double Yaw;
        /// <summary>Yaw rate, rad/s.</summary>
        public double YawRate;
    }

    /// <summary>Options of a <see cref="Replanner"/> (<c>vp4d_replanner_desc</c>); 0 keeps a default.</summary>
    public sealed class ReplannerOptions
    {
        /// <summary>Steps per plan, at least 2; 0: 10.</summary>
        public int Horizon;
        /// <summary>ViewSearch (the default), Sequential, Coordinated or CoordinatedSearch.</summary>
        public PlannerKind Planner = PlannerKind.ViewSearch;
        /// <summary>The default, CPU, costs less per tick than a GPU's setup.</summary>
        public Backend Backend = Backend.Cpu;
        /// <summary>Worker threads for rendering; 0: only the calling thread.</summary>
        public int Threads;
        /// <summary>Most milliseconds one tick may take; 0: the default (100). Use <see cref="NoBudget"/> for none.</summary>
        public double BudgetMs;
        /// <summary>true: ticks have no time limit.</summary>
        public bool NoBudget;
        /// <summary>Render scale in (0, 1]; 0: the default.</summary>
        public double RenderScale;
        /// <summary>Largest actor pose change (metres; radians) under which last tick's views are reused; 0: exact.</summary>
        public double ReuseTolerance;
        /// <summary>The built-in predictor of observed actors (default Script; Oracle is refused).</summary>
        public Predictor Predictor = Predictor.Script;
        /// <summary>Sigmas of the prediction's uncertainty each actor's keep-out grows by per look-ahead step; null: the default (3); 0: the safety radius alone.</summary>
        public double? KeepOutSigmas;
        /// <summary>true (default): end every tick with the safety filter; false: skip it.</summary>
        public bool SafetyFilter = true;
    }

    /// <summary>The last tick's figures (<c>vp4d_replanner_info</c>).</summary>
    public sealed class ReplannerInfo
    {
        /// <summary>A tick has finished (the figures below describe it).</summary>
        public bool HasPlan { get; internal set; }
        /// <summary>A tick is observed and not finished.</summary>
        public bool InProgress { get; internal set; }
        /// <summary>Drones (plans to read).</summary>
        public int Drones { get; internal set; }
        /// <summary>Steps per plan.</summary>
        public int Horizon { get; internal set; }
        /// <summary>The budget ran out before every drone was planned (they fly their fallbacks).</summary>
        public bool BudgetExhausted { get; internal set; }
        /// <summary>Drones flying the previous tick's plan, shifted to now.</summary>
        public int ShiftedDrones { get; internal set; }
        /// <summary>Drones flying the myopic fallback, or staying put.</summary>
        public int MyopicDrones { get; internal set; }
        /// <summary>The tick's time, seconds (the plans' step 0).</summary>
        public double Time { get; internal set; }
        /// <summary>Seconds per step.</summary>
        public double StepSeconds { get; internal set; }
        /// <summary>Wall time of the tick's work, milliseconds.</summary>
        public double Millis { get; internal set; }
        /// <summary>Views the tick rendered.</summary>
        public long ViewsRendered { get; internal set; }
        /// <summary>Views carried over from the previous tick.</summary>
        public long ViewsReused { get; internal set; }
        /// <summary>Sum over the plan's steps of the view reward on the predicted actors.</summary>
        public double ViewReward { get; internal set; }
    }

    /// <summary>
    /// Receding-horizon replanning for live use: each frame (or tick),
    /// <see cref="Observe(double, Pose[], Pose2[])"/> where the drones and actors are, then either
    /// <see cref="Tick"/> within a time budget or <see cref="Step"/> a little
    /// work per frame until it returns true, and read <see cref="PlanFor"/>.
    /// Calls are serialised by the binding (the native replanner needs one
    /// call at a time); it keeps its own copy of the world.
    /// </summary>
    public sealed class Replanner : NativeObject
    {
        private readonly object _gate = new object();

        private readonly double[] _pitch;

        /// <summary>A replanner for the world's set, drones and actors.</summary>
        public Replanner(World world, ReplannerOptions options) : this(world, options, MountPitches(world)) { }

        private Replanner(World world, ReplannerOptions options, double[] pitch) : base(Make(world, options))
        {
            _pitch = pitch;
        }

        private static double[] MountPitches(World world)
        {
            if (world == null)
                throw new ArgumentNullException("world");
            var n = world.Info.Drones;
            var p = new double[n];
            for (int d = 0; d < n; d++)
                p[d] = world.Drone(d).Pitch;
            return p;
        }

        private static ReplannerHandle Make(World world, ReplannerOptions options)
        {
            if (options == null)
                options = new ReplannerOptions();
            var d = new Native.vp4d_replanner_desc();
            d.struct_size = Sizes.Of<Native.vp4d_replanner_desc>(); // the init fills up to the caller's size
            Vp4dException.Check(Native.vp4d_replanner_desc_init(ref d));
            if (options.Horizon != 0) d.horizon = Sizes.Index(options.Horizon, "options.Horizon");
            d.planner = (uint)options.Planner;
            d.backend = (uint)options.Backend;
            d.threads = Sizes.Index(options.Threads, "options.Threads");
            if (options.NoBudget) d.budget_ms = 0;
            else if (options.BudgetMs != 0) d.budget_ms = options.BudgetMs;
            if (options.RenderScale != 0) d.render_scale = options.RenderScale;
            d.reuse_tolerance = options.ReuseTolerance;
            d.predictor = (uint)options.Predictor;
            if (options.KeepOutSigmas.HasValue) d.keep_out_sigmas = options.KeepOutSigmas.Value;
            d.safety_filter = options.SafetyFilter ? 1u : 0u;
            ReplannerHandle h;
            Vp4dException.Check(Native.vp4d_replanner_new(world.H, ref d, out h));
            return h;
        }

        private ReplannerHandle H
        {
            get { CheckAlive(); return (ReplannerHandle)Handle; }
        }

        /// <summary>
        /// Starts a tick at <paramref name="time"/> (seconds, after the last
        /// observation): every drone's pose now, in order, and either every
        /// actor's pose now (vp4d predicts the rest) or every actor's predicted
        /// poses over the horizon, actor-major. A tick in progress is
        /// abandoned; on failure the replanner is as it was.
        /// </summary>
        public void Observe(double time, Pose[] drones, Pose2[] actors)
        {
            if (drones == null)
                throw new ArgumentNullException("drones");
            if (actors == null)
                throw new ArgumentNullException("actors");
            var d = Pose.ToNative(drones);
            var a = Pose2.ToNative(actors);
            lock (_gate)
                Vp4dException.Check(Native.vp4d_replanner_observe(H, time, d, Sizes.Of(d.Length), a, Sizes.Of(a.Length)));
        }

        /// <summary>
        /// <see cref="Observe(double, Pose[], Pose2[])"/> with each drone's
        /// horizontal velocity now (m/s), one per drone in order (empty: as
        /// without velocities); consecutive commands then join into one flight.
        /// </summary>
        public void Observe(double time, Pose[] drones, Vec2[] velocities, Pose2[] actors)
        {
            if (drones == null)
                throw new ArgumentNullException("drones");
            if (velocities == null)
                throw new ArgumentNullException("velocities");
            if (actors == null)
                throw new ArgumentNullException("actors");
            var d = Pose.ToNative(drones);
            var v = Vec2.ToNative(velocities);
            var a = Pose2.ToNative(actors);
            lock (_gate)
                Vp4dException.Check(Native.vp4d_replanner_observe_with_velocities(H, time, d, Sizes.Of(d.Length), v, Sizes.Of(v.Length), a, Sizes.Of(a.Length)));
        }

        /// <summary>
        /// Does up to <paramref name="maxWork"/> units of the observed tick (a
        /// unit is one drone's plan) and returns true when the plan is ready.
        /// </summary>
        public bool Step(int maxWork)
        {
            uint done;
            int status;
            lock (_gate)
                status = Native.vp4d_replanner_step(H, Sizes.Index(maxWork, "maxWork"), out done);
            if (status == (int)Status.InProgress)
                return false;
            Vp4dException.Check(status);
            return done != 0;
        }

        /// <summary>Finishes the observed tick within <paramref name="budgetMs"/> (0: the replanner's budget).</summary>
        public void Tick(double budgetMs)
        {
            lock (_gate)
                Vp4dException.Check(Native.vp4d_replanner_tick(H, budgetMs));
        }

        /// <summary>
        /// Drone <paramref name="drone"/>'s plan of the last finished tick: one
        /// pose per step from the tick's time (pose 1 is the next to fly).
        /// Pitch is the drone's mount (the replanner moves no gimbal).
        /// </summary>
        public Pose[] PlanFor(int drone)
        {
            lock (_gate)
            {
                var h = H;
                var d = Sizes.Index(drone, "drone");
                var raw = Sizes.Fetch((Native.vp4d_pose[] b, UIntPtr c, out UIntPtr l) => Native.vp4d_replanner_get_plan(h, d, b, c, out l));
                var result = new Pose[raw.Length];
                for (int i = 0; i < raw.Length; i++)
                    result[i] = Pose.FromNative(raw[i], _pitch[drone]);
                return result;
            }
        }

        /// <summary>
        /// Drone <paramref name="drone"/>'s command <paramref name="tau"/>
        /// seconds after the last finished tick's time (0 to (horizon - 1) x
        /// step; up to one step is what to fly until the next tick).
        /// </summary>
        public DroneCommand Command(int drone, double tau)
        {
            var c = new Native.vp4d_command { struct_size = Sizes.Of<Native.vp4d_command>() };
            lock (_gate)
                Vp4dException.Check(Native.vp4d_replanner_get_command(H, Sizes.Index(drone, "drone"), tau, ref c));
            return new DroneCommand
            {
                Drone = (int)c.drone,
                Time = c.time,
                X = c.x, Y = c.y, Z = c.z,
                Vx = c.vx, Vy = c.vy, Vz = c.vz,
                Ax = c.ax, Ay = c.ay, Az = c.az,
                Yaw = c.yaw,
                YawRate = c.yaw_rate,
            };
        }

        /// <summary>The last tick's figures.</summary>
        public ReplannerInfo Info
        {
            get
            {
                var i = new Native.vp4d_replanner_info
                {
                    struct_size = Sizes.Of<Native.vp4d_replanner_info>(),
                };
                lock (_gate)
                    Vp4dException.Check(Native.vp4d_replanner_get_info(H, ref i));
                return new ReplannerInfo
                {
                    HasPlan = i.has_plan != 0,
                    InProgress = i.in_progress != 0,
                    Drones = (int)i.drones,
                    Horizon = (int)i.horizon,
                    BudgetExhausted = i.budget_exhausted != 0,
                    ShiftedDrones = (int)i.shifted_drones,
                    MyopicDrones = (int)i.myopic_drones,
                    Time = i.time,
                    StepSeconds = i.step_seconds,
                    Millis = i.wall_seconds * 1e3,
                    ViewsRendered = (long)i.views_rendered,
                    ViewsReused = (long)i.views_reused,
                    ViewReward = i.view_reward,
                };
            }
        }
    }
}
