using System;
using System.Linq;
using System.Runtime.ExceptionServices;
using System.Runtime.InteropServices;

namespace Vp4d
{
    /// <summary>Planners (<c>VP4D_PLANNER_*</c>; the thesis's names in brackets).</summary>
    public enum PlannerKind
    {
        /// <summary>Sequential greedy planning with inter-drone collision constraints.</summary>
        Sequential = 0,
        /// <summary>Sequential greedy planning without collision constraints ("nocol").</summary>
        SequentialUnconstrained = 1,
        /// <summary>The formation baseline: drones on rings around the actors ("form").</summary>
        Formation = 2,
        /// <summary>What the scenario file names.</summary>
        FromFile = 3,
        /// <summary>Coordinated (CBS-style) planning over the sequential plan.</summary>
        Coordinated = 4,
        /// <summary>Coordinated planning with view search per drone.</summary>
        CoordinatedSearch = 5,
        /// <summary>Best-first search over views per drone.</summary>
        ViewSearch = 6,
        /// <summary>One-step greedy, the replanner's fallback.</summary>
        Myopic = 7,
        /// <summary>The formation baseline tracked within each drone's limits: what it flies.</summary>
        FormationFlyable = 8,
    }

    /// <summary>Motion models (<c>VP4D_MOTION_*</c>): the lattice a plan is made on.</summary>
    public enum MotionModel
    {
        /// <summary>The scenario's own (<c>lattice.motion</c>).</summary>
        FromFile = 0,
        /// <summary>Velocity in the state; every step a flight within the drone's limits (planned = flown).</summary>
        Dynamic = 1,
        /// <summary>Hops at full speed within the speed and yaw-rate limits (the smoothing re-times them).</summary>
        Limits = 2,
        /// <summary>One cell and one heading a step (the GreedyPerspectives reference).</summary>
        OneCell = 3,
    }

    /// <summary>
    /// Called during planning with the fraction done, in [0, 1], on the
    /// planning thread. Return false to cancel: planning then throws
    /// <see cref="Vp4dException"/> with <see cref="Status.Cancelled"/>.
    /// </summary>
    public delegate bool ProgressCallback(double fraction);

    /// <summary>Options of <see cref="Planner.Plan"/> (<c>vp4d_plan_desc</c>).</summary>
    public sealed class PlanOptions
    {
        /// <summary>The planner; the default is the one the scenario file names (sequential when it names none).</summary>
        public PlannerKind Planner = PlannerKind.FromFile;
        /// <summary>Planning rounds (over 1: round robin); 0 (the default): the file's.</summary>
        public int Iterations;
        /// <summary>Worker threads for rendering; 0: only the calling thread.</summary>
        public int Threads;
        /// <summary>The renderer of the views (default: auto).</summary>
        public Backend Backend = Backend.Auto;
        /// <summary>Render scale in (0, 1]; 0: the world's default.</summary>
        public double RenderScale;
        /// <summary>The only bonus per drone and step without motion; null: the world's defaults.</summary>
        public double? StationaryBonus;
        /// <summary>Coordinated planners: most seconds in the constraint tree; 0: no limit.</summary>
        public double TimeBudgetSeconds;
        /// <summary>Coordinated planners: the focal factor (at least 1); 0: the default (1.01).</summary>
        public double FocalWeight;
        /// <summary>Coordinated planners: most constraint-tree nodes expanded; 0: the default (200).</summary>
        public int CoordinatedNodes;
        /// <summary>The lattice to plan on (default: the scenario's).</summary>
        public MotionModel Motion = MotionModel.FromFile;
        /// <summary>
        /// Optional progress and cancel callback, called on the planning
        /// thread during <see cref="Planner.Plan"/> (or <see cref="Simulation.Run"/>)
        /// only. The binding keeps it alive for the call (a pinned handle,
        /// freed when the call returns), so a lambda is fine. An exception it
        /// throws cancels planning and is rethrown from the call.
        /// </summary>
        public ProgressCallback Progress;
    }

    /// <summary>A plan's figures (<c>vp4d_plan_summary</c>).</summary>
    public sealed class PlanSummary
    {
        /// <summary>Trajectories (the world's drones, or the formation's).</summary>
        public int Drones { get; internal set; }
        /// <summary>Steps per trajectory.</summary>
        public int Steps { get; internal set; }
        /// <summary>Drones in at least one inter-drone conflict.</summary>
        public int Collisions { get; internal set; }
        /// <summary>Conflicting (drone pair, step) events.</summary>
        public int ConflictEvents { get; internal set; }
        /// <summary>Mean over steps of the view reward.</summary>
        public double MeanViewReward { get; internal set; }
        /// <summary>The same divided by the number of drones (the thesis's Table 3.2 figure).</summary>
        public double MeanViewRewardPerDrone { get; internal set; }
        /// <summary>Planning time, seconds (0 for evaluations).</summary>
        public double WallSeconds { get; internal set; }
        /// <summary>Coordinated planners: constraint-tree nodes expanded.</summary>
        public int CoordinatedNodesExpanded { get; internal set; }
        /// <summary>Coordinated planners: the node or time budget ran out.</summary>
        public bool CoordinatedBudgetExhausted { get; internal set; }
        /// <summary>Coordinated planners: the plan is the sequential plan the tree could not beat.</summary>
        public bool CoordinatedFromIncumbent { get; internal set; }

        internal static Native.vp4d_plan_summary Empty()
        {
            return new Native.vp4d_plan_summary
            {
                struct_size = Sizes.Of<Native.vp4d_plan_summary>(),
            };
        }

        internal static PlanSummary From(Native.vp4d_plan_summary s)
        {
            return new PlanSummary
            {
                Drones = (int)s.drones,
                Steps = (int)s.steps,
                Collisions = (int)s.collisions,
                ConflictEvents = (int)s.conflict_events,
                MeanViewReward = s.mean_view_reward,
                MeanViewRewardPerDrone = s.mean_view_reward_per_drone,
                WallSeconds = s.wall_seconds,
                CoordinatedNodesExpanded = (int)s.coordinated_nodes_expanded,
                CoordinatedBudgetExhausted = s.coordinated_budget_exhausted != 0,
                CoordinatedFromIncumbent = s.coordinated_from_incumbent != 0,
            };
        }
    }

    /// <summary>The score of given trajectories (<see cref="Planner.Evaluate(World, Pose[][])"/>).</summary>
    public sealed class Evaluation
    {
        /// <summary>The figures, as for a plan (WallSeconds is 0).</summary>
        public PlanSummary Summary { get; internal set; }
        /// <summary>The view reward at every step.</summary>
        public double[] ViewRewards { get; internal set; }

        /// <summary>Mean over steps of the view reward.</summary>
        public double MeanViewReward
        {
            get { return Summary.MeanViewReward; }
        }
    }

    /// <summary>
    /// A trajectory to score with its own camera (<c>vp4d_trajectory_desc</c>):
    /// a drone index, one pose per step and, optionally, the gimbal pitch of
    /// each pose and another camera.
    /// </summary>
    public sealed class TrajectorySpec
    {
        /// <summary>The world drone whose camera films it, unless <see cref="Camera"/> is set.</summary>
        public int Drone;
        /// <summary>One pose per step.</summary>
        public Pose[] Poses;
        /// <summary>true: film each pose at its <see cref="Pose.Pitch"/>; false: at the camera's mount.</summary>
        public bool UsePitch;
        /// <summary>null: the drone's camera and safety radius.</summary>
        public CameraDesc Camera;
    }

    /// <summary>
    /// A pinhole camera for <see cref="TrajectorySpec"/> (<c>vp4d_camera</c>,
    /// with the trajectory's safety radius).
    /// </summary>
    public sealed class CameraDesc
    {
        /// <summary>Image width, pixels (at least 1).</summary>
        public int Width;
        /// <summary>Image height, pixels.</summary>
        public int Height;
        /// <summary>Focal length, pixels.</summary>
        public double Focal;
        /// <summary>Principal point x, pixels from the left edge; PrincipalX = PrincipalY = 0 (the default): the image centre.</summary>
        public double PrincipalX;
        /// <summary>Principal point y, pixels from the top edge.</summary>
        public double PrincipalY;
        /// <summary>Safety radius for conflicts, metres (used in place of the drone's).</summary>
        public double SafetyRadius;
    }

    /// <summary>Planning and scoring.</summary>
    public static class Planner
    {
        /// <summary>
        /// Plans camera trajectories for the world's drones. Blocks the calling
        /// thread (in Unity, run it on a worker thread or use a
        /// <see cref="Replanner"/>). INFEASIBLE when a drone has no valid
        /// trajectory, CANCELLED when <see cref="PlanOptions.Progress"/>
        /// returned false, TOO_LARGE (<see cref="Status.TooLarge"/>) when the plan is over the memory budget.
        /// </summary>
        public static Plan Plan(World world, PlanOptions options)
        {
            if (world == null)
                throw new ArgumentNullException("world");
            if (options == null)
                options = new PlanOptions();
            var h = ProgressCall.Run(options.Progress, Desc(options),
                (Native.vp4d_plan_desc d, out PlanHandle p) => Native.vp4d_plan_run(world.H, ref d, out p));
            return new Plan(h);
        }

        /// <summary>The <c>vp4d_plan_desc</c> of <paramref name="options"/>, without its callback.</summary>
        internal static Native.vp4d_plan_desc Desc(PlanOptions options)
        {
            var d = new Native.vp4d_plan_desc();
            d.struct_size = Sizes.Of<Native.vp4d_plan_desc>(); // the init fills up to the caller's size
            Vp4dException.Check(Native.vp4d_plan_desc_init(ref d));
            d.planner = (uint)options.Planner;
            d.iterations = Sizes.Index(options.Iterations, "options.Iterations");
            d.threads = Sizes.Index(options.Threads, "options.Threads");
            d.backend = (uint)options.Backend;
            d.render_scale = options.RenderScale;
            d.has_stationary_bonus = options.StationaryBonus.HasValue ? 1u : 0u;
            d.stationary_bonus = options.StationaryBonus.GetValueOrDefault();
            d.time_budget_seconds = options.TimeBudgetSeconds;
            d.focal_weight = options.FocalWeight;
            d.coordinated_nodes = Sizes.Index(options.CoordinatedNodes, "options.CoordinatedNodes");
            d.motion = (uint)options.Motion;
            return d;
        }

        /// <summary>
        /// Scores trajectories of every world drone (one array per drone, one
        /// pose per step), filmed with the world's cameras (Pitch is not read).
        /// </summary>
        public static Evaluation Evaluate(World world, Pose[][] trajectories)
        {
            if (world == null)
                throw new ArgumentNullException("world");
            if (trajectories == null)
                throw new ArgumentNullException("trajectories");
            var info = world.Info;
            if (trajectories.Length != info.Drones)
                throw new Vp4dException(Status.InvalidArgument,
                    "trajectories: " + trajectories.Length + " for a world of " + info.Drones + " drones");
            var poses = new Native.vp4d_pose[(long)info.Drones * info.Horizon];
            for (int k = 0; k < trajectories.Length; k++)
            {
                var tr = trajectories[k];
                if (tr == null)
                    throw new ArgumentNullException("trajectories[" + k + "]");
                if (tr.Length != info.Horizon)
                    throw new Vp4dException(Status.InvalidArgument,
                        "trajectories[" + k + "]: " + tr.Length + " poses for a horizon of " + info.Horizon);
                for (int t = 0; t < tr.Length; t++)
                    poses[k * info.Horizon + t] = tr[t].ToNative();
            }
            var rewards = new double[info.Horizon];
            var s = PlanSummary.Empty();
            Vp4dException.Check(Native.vp4d_evaluate(world.H, poses, Sizes.Of(poses.Length), rewards,
                Sizes.Of(rewards.Length), ref s));
            return new Evaluation { Summary = PlanSummary.From(s), ViewRewards = rewards };
        }

        /// <summary>
        /// Scores trajectories each flown with its own camera and gimbal pitch,
        /// any number of them, in any order of drones.
        /// </summary>
        public static Evaluation Evaluate(World world, TrajectorySpec[] trajectories)
        {
            if (world == null)
                throw new ArgumentNullException("world");
            if (trajectories == null)
                throw new ArgumentNullException("trajectories");
            var descs = new Native.vp4d_trajectory_desc[trajectories.Length];
            using (var pins = new Pins())
            {
                for (int k = 0; k < trajectories.Length; k++)
                {
                    var spec = trajectories[k];
                    if (spec == null || spec.Poses == null)
                        throw new ArgumentNullException("trajectories[" + k + "]");
                    descs[k].struct_size = Sizes.Of<Native.vp4d_trajectory_desc>();
                    Vp4dException.Check(Native.vp4d_trajectory_desc_init(ref descs[k]));
                    descs[k].drone = Sizes.Index(spec.Drone, "trajectories[" + k + "].Drone");
                    descs[k].poses = pins.Add(Pose.ToNative(spec.Poses));
                    descs[k].poses_len = Sizes.Of(spec.Poses.Length);
                    if (spec.UsePitch)
                        descs[k].pitch = pins.Add(spec.Poses.Select(q => q.Pitch).ToArray());
                    if (spec.Camera != null)
                    {
                        // camera.width 0 would mean "the drone's camera".
                        if (spec.Camera.Width == 0)
                            throw new Vp4dException(Status.InvalidArgument,
                                "trajectories[" + k + "].Camera.Width = 0: must be at least 1");
                        descs[k].camera = new Native.vp4d_camera
                        {
                            width = Sizes.Index(spec.Camera.Width, "trajectories[" + k + "].Camera.Width"),
                            height = Sizes.Index(spec.Camera.Height, "trajectories[" + k + "].Camera.Height"),
                            focal_px = spec.Camera.Focal,
                            cx = spec.Camera.PrincipalX,
                            cy = spec.Camera.PrincipalY,
                        };
                        descs[k].has_safety_radius = 1;
                        descs[k].safety_radius = spec.Camera.SafetyRadius;
                    }
                }
                var horizon = world.Info.Horizon;
                var rewards = new double[horizon];
                var s = PlanSummary.Empty();
                Vp4dException.Check(Native.vp4d_evaluate_trajectories(world.H, descs, Sizes.Of(descs.Length), rewards,
                    Sizes.Of(rewards.Length), ref s));
                return new Evaluation { Summary = PlanSummary.From(s), ViewRewards = rewards };
            }
        }
    }

    /// <summary>
    /// The state of one planning call with a progress callback. Native code
    /// gets one static function pointer (kept alive for the process) and a
    /// GCHandle to this object as its user pointer, which is what IL2CPP
    /// needs: it can call back only into static methods marked
    /// MonoPInvokeCallback.
    /// </summary>
    internal sealed class ProgressCall
    {
        private static readonly Native.vp4d_progress_fn s_trampoline = Trampoline;
        internal static readonly IntPtr Pointer = Marshal.GetFunctionPointerForDelegate(s_trampoline);

        private readonly ProgressCallback _callback;
        internal ExceptionDispatchInfo Error;

        internal ProgressCall(ProgressCallback callback)
        {
            _callback = callback;
        }

        /// <summary>A native call that reads a plan desc and makes a handle.</summary>
        internal delegate int DescCall<H>(Native.vp4d_plan_desc desc, out H handle) where H : SafeHandle;

        /// <summary>
        /// Makes <paramref name="call"/> with <paramref name="d"/>, its
        /// callback set to <paramref name="progress"/> when there is one,
        /// kept alive for the call. An exception the callback threw is
        /// rethrown (the handle, if any, freed), else a failure's status.
        /// </summary>
        internal static H Run<H>(ProgressCallback progress, Native.vp4d_plan_desc d, DescCall<H> call) where H : SafeHandle
        {
            H h;
            if (progress == null)
            {
                Vp4dException.Check(call(d, out h));
                return h;
            }
            var state = new ProgressCall(progress);
            var gc = GCHandle.Alloc(state);
            int status;
            try
            {
                d.progress = Pointer;
                d.user = GCHandle.ToIntPtr(gc);
                status = call(d, out h);
            }
            finally
            {
                gc.Free();
            }
            if (state.Error != null)
            {
                if (h != null)
                    h.Dispose();
                state.Error.Throw();
            }
            Vp4dException.Check(status);
            return h;
        }

        [MonoPInvokeCallback(typeof(Native.vp4d_progress_fn))]
        private static int Trampoline(IntPtr user, double fraction)
        {
            // No exception may unwind into native frames: catch it, cancel,
            // and rethrow once the C call has returned.
            ProgressCall call = null;
            try
            {
                call = (ProgressCall)GCHandle.FromIntPtr(user).Target;
                return call._callback(fraction) ? 1 : 0;
            }
            catch (Exception e)
            {
                if (call != null)
                    call.Error = ExceptionDispatchInfo.Capture(e);
                return 0;
            }
        }
    }

    /// <summary>
    /// Marks the static methods that native code calls back, for Unity's
    /// IL2CPP ahead-of-time compiler, which recognises the attribute by name.
    /// </summary>
    [AttributeUsage(AttributeTargets.Method)]
    internal sealed class MonoPInvokeCallbackAttribute : Attribute
    {
        public MonoPInvokeCallbackAttribute(Type type)
        {
            Type = type;
        }

        public Type Type { get; private set; }
    }

    /// <summary>
    /// A plan: one trajectory per drone and its view rewards. Immutable, safe
    /// to read from many threads; independent of the world it came from.
    /// </summary>
    public sealed class Plan : NativeObject
    {
        private PlanSummary _summary;

        internal Plan(PlanHandle h) : base(h) { }

        internal PlanHandle H
        {
            get { CheckAlive(); return (PlanHandle)Handle; }
        }

        /// <summary>The plan's figures.</summary>
        public PlanSummary Summary
        {
            get
            {
                CheckAlive();
                if (_summary == null)
                {
                    var s = PlanSummary.Empty();
                    Vp4dException.Check(Native.vp4d_plan_get_summary(H, ref s));
                    _summary = PlanSummary.From(s);
                }
                return _summary;
            }
        }

        /// <summary>Mean over steps of the view reward.</summary>
        public double MeanViewReward
        {
            get { return Summary.MeanViewReward; }
        }

        /// <summary>Trajectories (the world's drones, or the formation's).</summary>
        public int DroneCount
        {
            get { return Summary.Drones; }
        }

        /// <summary>Steps per trajectory.</summary>
        public int Steps
        {
            get { return Summary.Steps; }
        }

        /// <summary>The view reward at every step (a new array each call).</summary>
        public double[] ViewRewards
        {
            get
            {
                var h = H;
                return Sizes.Fetch((double[] b, UIntPtr c, out UIntPtr l) => Native.vp4d_plan_get_view_rewards(h, b, c, out l));
            }
        }

        /// <summary>
        /// Drone <paramref name="drone"/>'s trajectory, one pose per step of
        /// <see cref="World.Info"/>'s StepSeconds, with the camera's pitch.
        /// </summary>
        public Pose[] Trajectory(int drone)
        {
            var h = H;
            var d = Sizes.Index(drone, "drone");
            var poses = Sizes.Fetch((Native.vp4d_pose[] b, UIntPtr c, out UIntPtr l) => Native.vp4d_plan_get_trajectory(h, d, b, c, out l));
            var pitch = new double[poses.Length];
            UIntPtr len;
            Vp4dException.Check(Native.vp4d_plan_get_trajectory_pitch(h, d, pitch, Sizes.Of(pitch.Length), out len));
            var result = new Pose[poses.Length];
            for (int t = 0; t < poses.Length; t++)
                result[t] = Pose.FromNative(poses[t], pitch[t]);
            return result;
        }

        /// <summary>The plan as JSON (schema <c>vp4d-plan/1</c>, as <c>vp4d plan --json</c> writes it).</summary>
        public string ToJson()
        {
            var h = H;
            return Utf8.FromNulTerminated(Sizes.Fetch((byte[] b, UIntPtr c, out UIntPtr l) => Native.vp4d_plan_to_json(h, b, c, out l)));
        }

        /// <summary>
        /// Smooth, time-parameterised flight paths through the plan's poses,
        /// within the drones' limits, checked for clearance (<see cref="Smoothing"/>).
        /// </summary>
        public Smoothing Smooth(World world, SmoothOptions options)
        {
            return Smoothing.Make(world, this, options);
        }
    }
}
