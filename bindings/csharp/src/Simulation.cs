using System;

namespace Vp4d
{
    /// <summary>How a <see cref="Simulation"/> flies the drones (<c>VP4D_SIMULATE_*</c>).</summary>
    public enum SimulationMode
    {
        /// <summary>Replan every step from the observed actors (the default).</summary>
        Receding = 0,
        /// <summary>Plan once on the script and fly the plan unchanged.</summary>
        Offline = 1,
    }

    /// <summary>Options of <see cref="Simulation.Run"/> (<c>vp4d_simulate_desc</c>); 0 keeps a default.</summary>
    public sealed class SimulateOptions
    {
        /// <summary>Receding (the default) or offline.</summary>
        public SimulationMode Mode = SimulationMode.Receding;
        /// <summary>Receding: where the replanner gets the actors' future from (default Script; Oracle: the true future).</summary>
        public Predictor Predictor = Predictor.Script;
        /// <summary>Receding: steps per tick's plan, at least 2; 0: 10.</summary>
        public int Horizon;
        /// <summary>Receding: true (default) to end every tick with the safety filter; false to skip it.</summary>
        public bool SafetyFilter = true;
        /// <summary>Seeds the actors' deviation: runs with the same seed and deviation see the same true actors.</summary>
        public long Seed;
        /// <summary>How far the true actors stray from their script, metres (at least 0; 0: the script).</summary>
        public double Deviation;
        /// <summary>Receding: most milliseconds per tick; 0: the default (100). Use <see cref="NoBudget"/> for none.</summary>
        public double BudgetMs;
        /// <summary>Receding: true: ticks have no time limit, and the run is the same on any machine.</summary>
        public bool NoBudget;
        /// <summary>Receding: sigmas of the prediction's uncertainty each actor's keep-out grows by per look-ahead step; null: the default (3).</summary>
        public double? KeepOutSigmas;
        /// <summary>Receding: the most metres an actor's keep-out grows by; null: the default (3).</summary>
        public double? KeepOutCap;
    }

    /// <summary>What a simulation measured (<c>vp4d_simulation_info</c>: the figures of <c>vp4d simulate --json</c>).</summary>
    public sealed class SimulationInfo
    {
        /// <summary>How the drones were flown.</summary>
        public SimulationMode Mode { get; internal set; }
        /// <summary>The predictor (receding; the options' value offline).</summary>
        public Predictor Predictor { get; internal set; }
        /// <summary>Flown trajectories (the world's drones).</summary>
        public int Drones { get; internal set; }
        /// <summary>Steps of the world.</summary>
        public int Steps { get; internal set; }
        /// <summary>Receding ticks (0 offline).</summary>
        public int Ticks { get; internal set; }
        /// <summary>Drones in at least one inter-drone conflict, on the true actors.</summary>
        public int Collisions { get; internal set; }
        /// <summary>Conflicting (drone pair, step) events.</summary>
        public int ConflictEvents { get; internal set; }
        /// <summary>(drone, instant) pairs at 20 Hz along the flown segments closer to a true actor than the two safety radii.</summary>
        public int ActorSafetyViolations { get; internal set; }
        /// <summary>The same at the steps only.</summary>
        public int ActorSafetyViolationsAtSteps { get; internal set; }
        /// <summary>(drone pair, instant) pairs at 20 Hz closer than their safety radii.</summary>
        public int DroneSeparationViolations { get; internal set; }
        /// <summary>Ticks whose budget ran out before every drone was planned.</summary>
        public int BudgetExhaustedTicks { get; internal set; }
        /// <summary>Ticks that found no feasible plan (every drone held its pose).</summary>
        public int FailedTicks { get; internal set; }
        /// <summary>Next segments the safety filter replaced, summed over the ticks.</summary>
        public int SafetyFilteredSegments { get; internal set; }
        /// <summary>Drone plans that came from a fallback, summed over the ticks.</summary>
        public int FallbackPlans { get; internal set; }
        /// <summary>The seed.</summary>
        public long Seed { get; internal set; }
        /// <summary>The deviation, metres.</summary>
        public double Deviation { get; internal set; }
        /// <summary>Mean over steps of the view reward on the true actors.</summary>
        public double RealizedMeanViewReward { get; internal set; }
        /// <summary>The same divided by the number of drones.</summary>
        public double RealizedMeanViewRewardPerDrone { get; internal set; }
        /// <summary>Offline: the plan's mean view reward on the script; null receding.</summary>
        public double? PlannedMeanViewReward { get; internal set; }
        /// <summary>Nearest-rank median of the ticks' wall times, milliseconds (0 offline).</summary>
        public double TickMsP50 { get; internal set; }
        /// <summary>Nearest-rank 99th percentile of the same.</summary>
        public double TickMsP99 { get; internal set; }
        /// <summary>The longest tick, milliseconds.</summary>
        public double TickMsMax { get; internal set; }
        /// <summary>Views rendered, summed over the ticks.</summary>
        public long ViewsRendered { get; internal set; }
        /// <summary>Wall time of the whole run, seconds.</summary>
        public double WallSeconds { get; internal set; }
    }

    /// <summary>
    /// A finished simulation (<c>vp4d simulate</c>): the world's actors
    /// stray from their script as the options say, and the drones fly the
    /// plan made once on the script (offline) or replan every step
    /// (receding); both are scored on the true actors. Immutable, safe to
    /// read from many threads; independent of the world it came from.
    /// </summary>
    public sealed class Simulation : NativeObject
    {
        private SimulationInfo _info;

        private Simulation(SimulationHandle h) : base(h) { }

        /// <summary>
        /// Simulates <paramref name="world"/>. <paramref name="options"/>
        /// null: the defaults (receding, 100 ms per tick). <paramref name="plan"/>
        /// null: the simulator's planner, the view search at render scale
        /// 0.1; else offline runs exactly it and receding takes its planner
        /// (sequential, view search or a coordinated one), coverage options
        /// and bonuses, its render scale 0 meaning 0.1. Blocks the calling
        /// thread; its <see cref="PlanOptions.Progress"/> is called on it and
        /// may cancel (<see cref="Status.Cancelled"/>). Errors name the field
        /// (<c>desc.*</c>, <c>plan.*</c>).
        /// </summary>
        public static Simulation Run(World world, SimulateOptions options = null, PlanOptions plan = null)
        {
            if (world == null)
                throw new ArgumentNullException("world");
            if (options == null)
                options = new SimulateOptions();
            var sd = new Native.vp4d_simulate_desc();
            sd.struct_size = Sizes.Of<Native.vp4d_simulate_desc>(); // the init fills up to the caller's size
            Vp4dException.Check(Native.vp4d_simulate_desc_init(ref sd));
            sd.mode = (uint)options.Mode;
            sd.predictor = (uint)options.Predictor;
            if (options.Horizon != 0) sd.horizon = Sizes.Index(options.Horizon, "options.Horizon");
            sd.safety_filter = options.SafetyFilter ? 1u : 0u;
            sd.seed = unchecked((ulong)options.Seed);
            sd.deviation = options.Deviation;
            if (options.NoBudget) sd.budget_ms = 0;
            else if (options.BudgetMs != 0) sd.budget_ms = options.BudgetMs;
            if (options.KeepOutSigmas.HasValue) sd.keep_out_sigmas = options.KeepOutSigmas.Value;
            if (options.KeepOutCap.HasValue) sd.keep_out_cap = options.KeepOutCap.Value;
            SimulationHandle h;
            if (plan == null)
            {
                Vp4dException.Check(Native.vp4d_simulate(world.H, ref sd, null, out h));
                return new Simulation(h);
            }
            h = ProgressCall.Run(plan.Progress, Planner.Desc(plan),
                (Native.vp4d_plan_desc d, out SimulationHandle s) => Native.vp4d_simulate(world.H, ref sd, new[] { d }, out s));
            return new Simulation(h);
        }

        private SimulationHandle H
        {
            get { CheckAlive(); return (SimulationHandle)Handle; }
        }

        /// <summary>What the simulation measured.</summary>
        public SimulationInfo Info
        {
            get
            {
                CheckAlive();
                if (_info == null)
                {
                    var i = new Native.vp4d_simulation_info { struct_size = Sizes.Of<Native.vp4d_simulation_info>() };
                    Vp4dException.Check(Native.vp4d_simulation_get_info(H, ref i));
                    _info = new SimulationInfo
                    {
                        Mode = (SimulationMode)i.mode,
                        Predictor = (Predictor)i.predictor,
                        Drones = (int)i.drones,
                        Steps = (int)i.steps,
                        Ticks = (int)i.ticks,
                        Collisions = (int)i.collisions,
                        ConflictEvents = (int)i.conflict_events,
                        ActorSafetyViolations = (int)i.actor_safety_violations,
                        ActorSafetyViolationsAtSteps = (int)i.actor_safety_violations_at_steps,
                        DroneSeparationViolations = (int)i.drone_separation_violations,
                        BudgetExhaustedTicks = (int)i.budget_exhausted_ticks,
                        FailedTicks = (int)i.failed_ticks,
                        SafetyFilteredSegments = (int)i.safety_filtered_segments,
                        FallbackPlans = (int)i.fallback_plans,
                        Seed = unchecked((long)i.seed),
                        Deviation = i.deviation,
                        RealizedMeanViewReward = i.realized_mean_view_reward,
                        RealizedMeanViewRewardPerDrone = i.realized_mean_view_reward_per_drone,
                        PlannedMeanViewReward = i.has_planned != 0 ? i.planned_mean_view_reward : (double?)null,
                        TickMsP50 = i.tick_ms_p50,
                        TickMsP99 = i.tick_ms_p99,
                        TickMsMax = i.tick_ms_max,
                        ViewsRendered = (long)i.views_rendered,
                        WallSeconds = i.wall_seconds,
                    };
                }
                return _info;
            }
        }

        /// <summary>The view reward on the true actors at every step (a new array each call).</summary>
        public double[] ViewRewards
        {
            get
            {
                var h = H;
                return Sizes.Fetch((double[] b, UIntPtr c, out UIntPtr l) => Native.vp4d_simulation_get_view_rewards(h, b, c, out l));
            }
        }

        /// <summary>
        /// The simulation as JSON (schema <c>vp4d-simulation/1</c>, as
        /// <c>vp4d simulate --json</c> writes it: the figures, every tick's
        /// record, the flown trajectories and the true actors).
        /// </summary>
        public string ToJson()
        {
            var h = H;
            return Utf8.FromNulTerminated(Sizes.Fetch((byte[] b, UIntPtr c, out UIntPtr l) => Native.vp4d_simulation_to_json(h, b, c, out l)));
        }
    }
}
