//! The live-shoot simulator: how plans fare when the actors do not follow
//! their script, flown once from the script (`offline`) or replanned every
//! step from observations ([`Mode::Receding`], the [`crate::live::replanner`]
//! replanner), both scored on where the actors really were.
//!
//! **Deviation model** (seeded, deterministic). The scenario's actor
//! trajectories are the *script*: pose `p_k` at world step `k`, at time
//! `k * step`. The true actor `a` at time `t` is the script at a warped
//! time, moved by a smooth offset:
//!
//! - *Time warp*: `w(t) = t + A (sin(2 pi t / P + phi) - sin phi)`, with
//!   `P = max(T, 4 step)` (`T = (N - 1) step`, the script's duration),
//!   `phi` drawn per actor, and `A = sigma / v` (`v`: the actor's mean
//!   script speed, so that the warp moves it along its path by an RMS of
//!   0.7 to 1.2 `sigma`), capped at `P / (4 pi)` so that `2 pi A / P <=
//!   0.5` and `w` is strictly increasing (the actor never walks backwards
//!   in its script); a standing actor (`v` under 1 mm/s) takes the cap,
//!   which moves it nowhere. The script is read at `w(t)` between its
//!   steps: positions linearly, yaw the shortest way round, held at its
//!   first and last pose outside `[0, T]`.
//! - *Offset*: per actor and per axis (x and y independently), a sum of
//!   three sinusoids `sum_i (sin(2 pi t / P_i + phi_i) - sin phi_i)` with
//!   periods `P_i` drawn uniformly in `[4 step, max(8 step, T)]` and phases
//!   uniformly in `[0, 2 pi)`, scaled so that its root mean square over the
//!   world's steps is exactly `sigma` metres *per axis* (the radial RMS is
//!   then `sigma sqrt 2`). The offset is the deviation from the (warped)
//!   script, so its RMS about zero is what "standard deviation" means here.
//! - *On their marks*: both vanish at `t = 0` (the `- sin` terms), so every
//!   actor starts at its scripted first pose, where the drones' starts were
//!   checked against it, and deviates from there.
//! - *Yaw*: the script's yaw at the warped time (the offset does not turn
//!   the actor).
//! - *Staying on the ground*: a true position is clamped into the height
//!   map's extent, and when it lands in a cell with a height above 0 (a
//!   building, a pillar, a boulder) the offset is shrunk (3/4, 1/2, 1/4 of
//!   it, then none) until it does not; set meshes are not checked.
//! - The random numbers come from splitmix64 seeded by the seed and the
//!   actor index, so a run depends on nothing but its inputs; `sigma = 0`
//!   gives the script exactly.
//!
//! **Modes.** [`Mode::Offline`] plans once on the script with the chosen
//! planner ([`crate::plan::run`]) and flies that plan unchanged.
//! [`Mode::Receding`] ticks a [`Replanner`] at every world step `k` but the
//! last: it observes the true actor poses at `k` and the drones' flown
//! poses, plans within the budget and flies the plan's next pose (step
//! `k + 1`). The actors' future is [`Predictor::Observed`] (by default:
//! [`ActorInput::Observed`], the replanner's built-in constant speed and
//! turn-rate predictor), [`Predictor::Script`] (the script ahead, moved
//! by the actor's present deviation from it, fading over a few seconds: a
//! host that knows the blocking) or, to bound what prediction could give, [`Predictor::Oracle`]
//! (the true future). Step 0 of a flown trajectory is the drone's lattice start, as
//! a plan's is. The tick's wall time is measured around
//! [`Replanner::tick`]; the process's first coverage engine (which opens
//! the backend, probing for a GPU) is made before the first tick.
//!
//! **Scoring** (both modes): the true world ([`World::window`] over the
//! world's whole horizon with the true actor poses) scores the flown
//! trajectories with [`evaluate`] at the settings' render scale (view
//! reward per step, its mean, drones in inter-drone conflicts), and
//! [`actor_safety_violations`] counts the (drone, step) pairs where a drone
//! is closer to a true actor than the two safety radii, by the free space's
//! rule (horizontal distance, strictly less; at the steps).

use std::f64::consts::TAU;
use std::time::{Duration, Instant};

use glam::DVec2;
use serde::Serialize;

use crate::coverage::{CoverageEngine, CoverageOptions};
use crate::error::{Error, ErrorKind, Result};
use crate::export::plan_json::{TrajectoryJson, trajectories_json};
pub use crate::live::predict::SCRIPT_FADE_SECONDS;
use crate::live::predict::{KEEP_OUT_SIGMAS, PredictorKind, script_at};
use crate::live::replanner::{ActorInput, Observation, OnlineSettings, PlanSource, Replanner};
use crate::plan::fleet::evaluate::{Evaluation, Trajectory, evaluate};
use crate::plan::{PlanSettings, PlannerKind, state_velocity};
use crate::world::{DronePose, MotionModel, Pose2, WindowSpec, World};

/// The schema tag of a simulation's JSON.
pub const SIMULATION_SCHEMA: &str = "vp4d-simulation/1";

/// The rate of the flown samples and of the safety count, per second.
pub const SAMPLE_RATE: f64 = 20.0;

/// Sinusoids per offset axis.
const OFFSET_TERMS: usize = 3;

/// How the drones are flown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Planned once on the script, flown unchanged.
    Offline,
    /// Replanned at every step from the true actor poses observed so far.
    Receding,
}

impl Mode {
    /// The CLI / JSON name.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Offline => "offline",
            Mode::Receding => "receding",
        }
    }

    /// The mode of a CLI / JSON name.
    pub fn from_name(name: &str) -> Option<Mode> {
        [Mode::Offline, Mode::Receding].into_iter().find(|m| m.name() == name)
    }
}

/// Where a receding run's replanner gets the actors' future from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Predictor {
    /// The replanner's observation-only predictor
    /// ([`PredictorKind::Observed`]: a constant turn-rate-and-velocity
    /// Kalman filter).
    Observed,
    /// The replanner's default, script predictor
    /// ([`PredictorKind::Script`]: the script ahead plus the observed
    /// offset and its trend, fading): what a host that knows the blocking
    /// predicts.
    Script,
    /// The true future itself (held at the world's end): no host has it;
    /// it bounds what any predictor could give, so that a run can tell the
    /// predictor's share of a loss from the replanning's.
    Oracle,
}

impl Predictor {
    /// The CLI / JSON name.
    pub fn name(self) -> &'static str {
        match self {
            Predictor::Observed => "observed",
            Predictor::Script => "script",
            Predictor::Oracle => "oracle",
        }
    }

    /// The predictor of a CLI / JSON name.
    pub fn from_name(name: &str) -> Option<Predictor> {
        [Predictor::Observed, Predictor::Script, Predictor::Oracle].into_iter().find(|m| m.name() == name)
    }
}

/// What a simulation runs.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationSettings {
    /// Offline or receding.
    pub mode: Mode,
    /// `sigma`, metres: the RMS of the actors' offset from their script per
    /// axis, and the scale of the time warp (module docs); 0: the script.
    pub deviation: f64,
    /// Seeds the deviation.
    pub seed: u64,
    /// The planner and its settings. Offline runs exactly these; receding
    /// takes their planner (sequential, view-search, coordinated or
    /// coordinated-search), coverage options, bonuses and view-search
    /// parameters. Their coverage options also score both modes.
    pub plan: PlanSettings,
    /// Receding: steps per tick's plan (at least 2).
    pub horizon: usize,
    /// Receding: most time per tick; `None`: no limit (then the run is
    /// deterministic whatever the machine's speed).
    pub budget: Option<Duration>,
    /// Receding: the actors' predictions.
    pub predictor: Predictor,
    /// Receding: the keep-out confidence in sigmas
    /// ([`OnlineSettings::keep_out_sigmas`]).
    pub keep_out_sigmas: f64,
    /// Receding: the most metres the keep-out grows by
    /// ([`OnlineSettings::keep_out_cap`]).
    pub keep_out_cap: f64,
    /// Receding: whether each tick ends with the safety filter.
    pub safety_filter: bool,
}

impl SimulationSettings {
    /// The defaults on `world`: the view search, render scale 0.1 (or the
    /// world's, when smaller), a 10-step horizon and 100 ms per tick, no
    /// deviation, seed 0.
    pub fn new(world: &World, mode: Mode) -> SimulationSettings {
        let online = OnlineSettings::new(world);
        let mut plan = PlanSettings::new(world, PlannerKind::ViewSearch);
        plan.coverage = online.coverage;
        SimulationSettings {
            mode,
            deviation: 0.0,
            seed: 0,
            plan,
            horizon: online.horizon,
            budget: online.budget,
            predictor: Predictor::Script,
            keep_out_sigmas: KEEP_OUT_SIGMAS,
            keep_out_cap: crate::live::predict::KEEP_OUT_CAP,
            safety_filter: true,
        }
    }

    /// The replanner's settings of a receding run.
    pub fn online(&self) -> OnlineSettings {
        OnlineSettings {
            horizon: self.horizon,
            planner: self.plan.planner,
            budget: self.budget,
            search: self.plan.search,
            coverage: self.plan.coverage,
            bonuses: self.plan.bonuses,
            reuse_tolerance: 0.0,
            predictor: match self.predictor {
                Predictor::Observed => PredictorKind::Observed,
                Predictor::Script | Predictor::Oracle => PredictorKind::Script,
            },
            keep_out_sigmas: self.keep_out_sigmas,
            keep_out_cap: self.keep_out_cap,
            safety_filter: self.safety_filter,
        }
    }

    /// Checks every setting, naming the field (`deviation`, `planner`,
    /// `horizon`, `render_scale`, `keep_out_sigmas`, `keep_out_cap`, the
    /// plan's fields).
    pub fn validate(&self) -> Result<()> {
        if !(self.deviation.is_finite() && self.deviation >= 0.0) {
            return Err(Error::invalid("deviation", self.deviation, "must be a finite number of metres >= 0"));
        }
        if !self.plan.planner.plans_world_drones() {
            return Err(Error::invalid(
                "planner",
                self.plan.planner.name(),
                "the simulator flies the world's drones; the formation baseline makes its own",
            ));
        }
        if self.horizon < 2 {
            return Err(Error::invalid("horizon", self.horizon, "must be at least 2 steps"));
        }
        if let Some(scale) = self.plan.coverage.render_scale {
            crate::coverage::check_render_scale(scale)?;
        }
        for (name, v) in [("keep_out_sigmas", self.keep_out_sigmas), ("keep_out_cap", self.keep_out_cap)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(name, v, "must be a finite number >= 0"));
            }
        }
        self.plan.validate()
    }
}

/// What one receding tick did.
#[derive(Debug, Clone, PartialEq)]
pub struct TickRecord {
    /// World step of the tick.
    pub step: usize,
    /// Wall time of the `tick` call, milliseconds.
    pub millis: f64,
    /// Views it rendered.
    pub views_rendered: u64,
    /// Views it carried over from the tick before.
    pub views_reused: u64,
    /// Whether its budget ran out before every drone was planned.
    pub budget_exhausted: bool,
    /// Per drone, where its plan came from (empty when the tick failed).
    pub sources: Vec<PlanSource>,
    /// Why the tick found no feasible plan (an infeasible error: then every
    /// drone held its pose for the step); `None`: it planned.
    pub failure: Option<String>,
    /// Drones whose next segment the safety filter replaced.
    pub filtered: usize,
}

/// One flown instant of a drone.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FlownSample {
    /// Seconds on the world's clock.
    pub time: f64,
    /// Position, metres.
    pub x: f64,
    /// Position, metres.
    pub y: f64,
    /// Altitude, metres.
    pub z: f64,
    /// Yaw, radians.
    pub yaw: f64,
    /// Velocity, m/s.
    pub vx: f64,
    /// Velocity, m/s.
    pub vy: f64,
    /// Velocity, m/s.
    pub vz: f64,
}

/// A trajectory's flight at [`SAMPLE_RATE`] from its first pose to its
/// last: each step the segment it flies ([`Trajectory::segment`]).
pub fn flown_samples(tr: &Trajectory, step: f64) -> Vec<FlownSample> {
    let per = (SAMPLE_RATE * step).round().max(1.0) as usize;
    let mut out = Vec::with_capacity(tr.poses.len().saturating_sub(1) * per + 1);
    for k in 0..tr.poses.len().saturating_sub(1) {
        let seg = tr.segment(k, step).expect("k + 1 is a pose");
        for i in 0..per {
            let tau = step * i as f64 / per as f64;
            let (p, v) = (seg.position(tau), seg.velocity(tau));
            out.push(FlownSample {
                time: k as f64 * step + tau,
                x: p.x,
                y: p.y,
                z: p.z,
                yaw: seg.yaw(tau),
                vx: v.x,
                vy: v.y,
                vz: 0.0,
            });
        }
    }
    if let Some(last) = tr.poses.last() {
        let v = tr.velocities.as_ref().and_then(|v| v.last()).copied().unwrap_or(DVec2::ZERO);
        out.push(FlownSample {
            time: (tr.poses.len() - 1) as f64 * step,
            x: last.x,
            y: last.y,
            z: last.z,
            yaw: last.yaw,
            vx: v.x,
            vy: v.y,
            vz: 0.0,
        });
    }
    out
}

/// Totals over a simulation's receding ticks ([`Simulation::tick_totals`];
/// all 0 offline).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TickTotals {
    /// Ticks.
    pub ticks: usize,
    /// Ticks whose budget ran out before every drone was planned.
    pub budget_exhausted: usize,
    /// Ticks that found no feasible plan.
    pub failed: usize,
    /// Next segments the safety filter replaced.
    pub filtered: usize,
    /// Drone plans that came from a fallback (shifted, myopic or holding).
    pub fallback_plans: usize,
    /// Views rendered.
    pub views_rendered: u64,
    /// Nearest-rank median of the ticks' wall times, milliseconds.
    pub ms_p50: f64,
    /// Nearest-rank 99th percentile of the same.
    pub ms_p99: f64,
    /// The longest tick, milliseconds.
    pub ms_max: f64,
}

/// A finished simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// The settings it ran with.
    pub settings: SimulationSettings,
    /// Per actor, its true pose at every world step.
    pub true_actors: Vec<Vec<Pose2>>,
    /// The flown trajectories, one per world drone.
    pub trajectories: Vec<Trajectory>,
    /// Their score on the true actors.
    pub realized: Evaluation,
    /// (drone, instant) pairs, at [`SAMPLE_RATE`], closer to a true actor
    /// than the two safety radii ([`actor_safety_violations`]).
    pub actor_safety_violations: usize,
    /// The same at the steps only (the count before the samples).
    pub actor_safety_violations_at_steps: usize,
    /// (drone pair, instant) pairs, at [`SAMPLE_RATE`], closer than the
    /// two drones' safety radii.
    pub drone_separation_violations: usize,
    /// Receding: one record per tick (empty offline).
    pub ticks: Vec<TickRecord>,
    /// Offline: the plan's own score on the script.
    pub planned: Option<Evaluation>,
    /// Wall time of the whole run, seconds.
    pub wall_seconds: f64,
}

impl Simulation {
    /// The ticks' wall times, milliseconds.
    pub fn tick_ms(&self) -> Vec<f64> {
        self.ticks.iter().map(|t| t.millis).collect()
    }

    /// Totals over the ticks: what the JSON, the C ABI's info record and
    /// the CLI's summary line report of them.
    pub fn tick_totals(&self) -> TickTotals {
        let ms = self.tick_ms();
        TickTotals {
            ticks: self.ticks.len(),
            budget_exhausted: self.ticks.iter().filter(|t| t.budget_exhausted).count(),
            failed: self.ticks.iter().filter(|t| t.failure.is_some()).count(),
            filtered: self.ticks.iter().map(|t| t.filtered).sum(),
            fallback_plans: self
                .ticks
                .iter()
                .map(|t| t.sources.iter().filter(|&&s| s != PlanSource::Planned).count())
                .sum(),
            views_rendered: self.ticks.iter().map(|t| t.views_rendered).sum(),
            ms_p50: percentile(&ms, 0.5),
            ms_p99: percentile(&ms, 0.99),
            ms_max: ms.iter().copied().fold(0.0, f64::max),
        }
    }

    /// The simulation as a pretty-printed JSON object (schema
    /// [`SIMULATION_SCHEMA`]; `trajectories` as a plan file has them).
    /// `world` is the scenario's world.
    pub fn to_json(&self, world: &World) -> String {
        let ms = self.tick_ms();
        let totals = self.tick_totals();
        let st = &self.settings;
        let json = SimulationJson {
            schema: SIMULATION_SCHEMA,
            scenario: world.name(),
            mode: st.mode.name(),
            deviation: st.deviation,
            seed: st.seed,
            planner: st.plan.planner.name(),
            horizon: match st.mode {
                Mode::Receding => Some(st.horizon),
                Mode::Offline => None,
            },
            predictor: match st.mode {
                Mode::Receding => Some(st.predictor.name()),
                Mode::Offline => None,
            },
            budget_ms: match st.mode {
                Mode::Receding => st.budget.map(|b| b.as_secs_f64() * 1e3),
                Mode::Offline => None,
            },
            render_scale: st.plan.coverage.render_scale,
            steps: world.time().horizon,
            step: world.time().step,
            drones: self.trajectories.len(),
            realized_view_reward_per_step: &self.realized.view_reward_per_step,
            realized_mean_view_reward: self.realized.mean_view_reward,
            realized_mean_view_reward_per_drone: self.realized.mean_view_reward_per_drone,
            planned_mean_view_reward: self.planned.as_ref().map(|e| e.mean_view_reward),
            collisions: self.realized.collisions,
            conflict_events: self.realized.conflict_events,
            actor_safety_violations: self.actor_safety_violations,
            actor_safety_violations_at_steps: self.actor_safety_violations_at_steps,
            drone_separation_violations: self.drone_separation_violations,
            sample_rate: SAMPLE_RATE,
            keep_out_sigmas: match st.mode {
                Mode::Receding => Some(st.keep_out_sigmas),
                Mode::Offline => None,
            },
            safety_filter: match st.mode {
                Mode::Receding => Some(st.safety_filter),
                Mode::Offline => None,
            },
            safety_filtered_segments: totals.filtered,
            tick_ms_p50: totals.ms_p50,
            tick_ms_p99: totals.ms_p99,
            tick_ms_max: totals.ms_max,
            tick_ms: &ms,
            views_rendered_per_tick: self.ticks.iter().map(|t| t.views_rendered).collect(),
            views_reused_per_tick: self.ticks.iter().map(|t| t.views_reused).collect(),
            budget_exhausted_ticks: totals.budget_exhausted,
            failed_ticks: self.ticks.iter().filter_map(|t| t.failure.clone()).collect(),
            fallback_plans: totals.fallback_plans,
            sources_per_tick: self.ticks.iter().map(|t| t.sources.iter().map(|s| s.name()).collect()).collect(),
            filtered_per_tick: self.ticks.iter().map(|t| t.filtered).collect(),
            wall_seconds: self.wall_seconds,
            true_actors: self
                .true_actors
                .iter()
                .map(|poses| poses.iter().map(|p| [p.x, p.y, p.yaw]).collect())
                .collect(),
            trajectories: trajectories_json(world, &self.trajectories)
                .into_iter()
                .zip(&self.trajectories)
                .map(|(base, tr)| SimTrajectoryJson { base, samples: flown_samples(tr, world.time().step) })
                .collect(),
        };
        serde_json::to_string_pretty(&json).expect("plain data serialises")
    }
}

#[derive(Serialize)]
struct SimulationJson<'a> {
    schema: &'static str,
    scenario: &'a str,
    mode: &'static str,
    deviation: f64,
    seed: u64,
    planner: &'static str,
    /// Receding: steps per tick's plan.
    horizon: Option<usize>,
    /// Receding: budget per tick; `null`: none (or offline).
    budget_ms: Option<f64>,
    /// Receding: `observed` (the built-in predictor) or `script`.
    predictor: Option<&'static str>,
    /// `null`: the world's.
    render_scale: Option<f64>,
    /// World steps flown.
    steps: usize,
    /// Seconds per step.
    step: f64,
    drones: usize,
    realized_view_reward_per_step: &'a [f64],
    realized_mean_view_reward: f64,
    realized_mean_view_reward_per_drone: f64,
    /// Offline: the plan's own mean view reward on the script.
    planned_mean_view_reward: Option<f64>,
    collisions: usize,
    conflict_events: usize,
    /// (drone, instant) pairs at `sample_rate` inside a true actor's radius
    /// plus the drone's.
    actor_safety_violations: usize,
    /// The same at the steps only.
    actor_safety_violations_at_steps: usize,
    /// (drone pair, instant) pairs at `sample_rate` closer than their radii.
    drone_separation_violations: usize,
    /// Samples per second of `trajectories[k].samples` and of the counts.
    sample_rate: f64,
    /// Receding: the keep-out confidence, sigmas.
    keep_out_sigmas: Option<f64>,
    /// Receding: whether the safety filter ran.
    safety_filter: Option<bool>,
    /// Receding: the next segments the safety filter replaced, over all ticks.
    safety_filtered_segments: usize,
    tick_ms: &'a [f64],
    tick_ms_p50: f64,
    tick_ms_p99: f64,
    tick_ms_max: f64,
    views_rendered_per_tick: Vec<u64>,
    views_reused_per_tick: Vec<u64>,
    budget_exhausted_ticks: usize,
    /// Ticks that found no feasible plan (the drones held their poses), as
    /// their errors.
    failed_ticks: Vec<String>,
    /// Drone plans of all ticks that were a fallback (shifted or myopic).
    fallback_plans: usize,
    /// Per tick, per drone, where its plan came from (`planned`, `shifted`,
    /// `myopic`, `hold`).
    sources_per_tick: Vec<Vec<&'static str>>,
    /// Per tick, the next segments the safety filter replaced.
    filtered_per_tick: Vec<usize>,
    wall_seconds: f64,
    /// Per actor, `[x, y, yaw]` per world step.
    true_actors: Vec<Vec<[f64; 3]>>,
    trajectories: Vec<SimTrajectoryJson>,
}

/// A flown trajectory as a plan file has it, and its samples.
#[derive(Serialize)]
struct SimTrajectoryJson {
    #[serde(flatten)]
    base: TrajectoryJson,
    /// `{time, x, y, z, yaw, vx, vy, vz}` at `sample_rate`.
    samples: Vec<FlownSample>,
}

/// The `q` quantile (0 ..= 1) of `values` by the nearest-rank rule (the
/// smallest value with at least `q` of them at or below it); 0 for none.
pub fn percentile(values: &[f64], q: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let rank = (q.clamp(0.0, 1.0) * v.len() as f64).ceil() as usize;
    v[rank.clamp(1, v.len()) - 1]
}

/// splitmix64 (Steele, Lea and Flood 2014): a tiny, well-mixed generator.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// One actor's deviation from its script (the module docs' model).
#[derive(Debug, Clone, PartialEq)]
struct ActorDeviation {
    /// The time warp's amplitude `A` (seconds), period `P` and phase.
    amp: f64,
    period: f64,
    phase: f64,
    /// Per axis, `(period, phase)` of each sinusoid.
    terms: [[(f64, f64); OFFSET_TERMS]; 2],
    /// Per axis, the scale that makes the RMS over the steps `sigma`.
    scale: [f64; 2],
}

impl ActorDeviation {
    /// Draws the deviation of `script` (one pose per step of `step`
    /// seconds) from `rng`.
    fn new(script: &[Pose2], step: f64, sigma: f64, rng: &mut SplitMix64) -> ActorDeviation {
        let n = script.len();
        let duration = n.saturating_sub(1) as f64 * step;
        let period = duration.max(4.0 * step);
        let length: f64 = script.windows(2).map(|w| (w[1].x - w[0].x).hypot(w[1].y - w[0].y)).sum();
        let speed = if duration > 0.0 { length / duration } else { 0.0 };
        // 2 pi A / P <= 1/2: w' = 1 + (2 pi A / P) cos(..) >= 1/2.
        let cap = period / (2.0 * TAU);
        let amp = if speed > 1e-3 { (sigma / speed).min(cap) } else { cap };
        let phase = rng.range(0.0, TAU);
        let (p_lo, p_hi) = (4.0 * step, (8.0 * step).max(duration));
        let terms: [[(f64, f64); OFFSET_TERMS]; 2] =
            std::array::from_fn(|_| std::array::from_fn(|_| (rng.range(p_lo, p_hi), rng.range(0.0, TAU))));
        let mut dev = ActorDeviation { amp, period, phase, terms, scale: [1.0; 2] };
        dev.scale = std::array::from_fn(|axis| {
            let ms = (0..n).map(|k| dev.raw(axis, k as f64 * step).powi(2)).sum::<f64>() / n.max(1) as f64;
            if ms > 0.0 { sigma / ms.sqrt() } else { 0.0 }
        });
        dev
    }

    /// The unscaled sum of sinusoids of `axis` at `t`, less its value at 0.
    fn raw(&self, axis: usize, t: f64) -> f64 {
        self.terms[axis].iter().map(|&(p, ph)| (TAU * t / p + ph).sin() - ph.sin()).sum()
    }

    /// The warped time `w(t)`.
    fn warp(&self, t: f64) -> f64 {
        t + self.amp * ((TAU * t / self.period + self.phase).sin() - self.phase.sin())
    }

    /// The offset `(x, y)` at `t`, metres.
    fn offset(&self, t: f64) -> (f64, f64) {
        (self.scale[0] * self.raw(0, t), self.scale[1] * self.raw(1, t))
    }
}

/// Per actor, its true pose at every world step under deviation `sigma`
/// metres and `seed` (the module docs' model). `sigma = 0` returns the
/// script exactly.
pub fn true_actor_poses(world: &World, sigma: f64, seed: u64) -> Result<Vec<Vec<Pose2>>> {
    if !(sigma.is_finite() && sigma >= 0.0) {
        return Err(Error::invalid("deviation", sigma, "must be a finite number of metres >= 0"));
    }
    let time = world.time();
    let (n, step) = (time.horizon, time.step);
    let map = world.map();
    let (lo, hi) = map.extent();
    // Inside [lo, hi): cell_at takes the upper edge as outside.
    let margin = 1e-6 * map.cell_size();
    let on_map = |x: f64, y: f64| (x.clamp(lo.x, hi.x - margin), y.clamp(lo.y, hi.y - margin));
    let free = |x: f64, y: f64| map.cell_at(x, y).is_some_and(|(i, j)| map.height(i, j) <= 0.0);
    let mut out = Vec::with_capacity(world.actors().len());
    for (a, actor) in world.actors().iter().enumerate() {
        let script = actor.trajectory();
        if sigma == 0.0 || script.is_empty() {
            out.push(script.to_vec());
            continue;
        }
        let mut rng = SplitMix64(seed ^ (a as u64 + 1).wrapping_mul(0xd1b5_4a32_d192_ed03) ^ 0x5650_3444_5349_4d00);
        let dev = ActorDeviation::new(script, step, sigma, &mut rng);
        let poses = (0..n)
            .map(|k| {
                let t = k as f64 * step;
                let base = script_at(script, step, dev.warp(t));
                let (ox, oy) = dev.offset(t);
                let mut at = on_map(base.x, base.y);
                for shrink in [1.0, 0.75, 0.5, 0.25, 0.0] {
                    at = on_map(base.x + shrink * ox, base.y + shrink * oy);
                    if free(at.0, at.1) {
                        break;
                    }
                }
                Pose2::new(at.0, at.1, base.yaw)
            })
            .collect();
        out.push(poses);
    }
    Ok(out)
}

/// The world with the actors at `actors` (one pose per world step) and the
/// drones at their starts: what the flown trajectories are scored on.
pub fn true_world(world: &World, actors: &[Vec<Pose2>]) -> Result<World> {
    let starts: Vec<DronePose> = world.drones().iter().map(|d| d.start).collect();
    world.window(&WindowSpec {
        first_step: 0,
        horizon: world.time().horizon,
        actors,
        drones: &starts,
        velocities: &[],
        margins: &[],
    })
}

/// The (drone, step) pairs of `trajectories` where the drone is closer to
/// an actor of `world` than the actor's safety radius plus the
/// trajectory's (horizontal distance, strictly less: the free space's rule
/// for actors), checked at the steps only.
pub fn actor_safety_violations_at_steps(world: &World, trajectories: &[Trajectory]) -> usize {
    trajectories
        .iter()
        .map(|tr| {
            tr.poses
                .iter()
                .enumerate()
                .filter(|&(t, p)| {
                    world.actors().iter().any(|a| {
                        let q = a.pose(t.min(a.trajectory().len() - 1));
                        (p.x - q.x).hypot(p.y - q.y) < a.safety_radius() + tr.safety_radius
                    })
                })
                .count()
        })
        .sum()
}

/// The (drone, instant) pairs, at [`SAMPLE_RATE`] along the flown
/// segments ([`flown_samples`]), where the drone is closer to an actor of
/// `world` than the two safety radii (horizontal distance, strictly less),
/// the actor between its step poses linear (the planner's rule,
/// `actor_at`).
pub fn actor_safety_violations(world: &World, trajectories: &[Trajectory]) -> usize {
    let step = world.time().step;
    trajectories
        .iter()
        .map(|tr| {
            flown_samples(tr, step)
                .iter()
                .filter(|s| {
                    world.actors().iter().enumerate().any(|(a, actor)| {
                        let q = crate::plan::space::constraints::actor_at(world, a, s.time);
                        (s.x - q.x).hypot(s.y - q.y) < actor.safety_radius() + tr.safety_radius
                    })
                })
                .count()
        })
        .sum()
}

/// The (drone pair, instant) pairs, at [`SAMPLE_RATE`], where two drones
/// are closer (in 3D) than their two safety radii.
pub fn drone_separation_violations(world: &World, trajectories: &[Trajectory]) -> usize {
    let step = world.time().step;
    let samples: Vec<Vec<FlownSample>> = trajectories.iter().map(|t| flown_samples(t, step)).collect();
    let mut count = 0;
    for a in 0..trajectories.len() {
        for b in a + 1..trajectories.len() {
            let need = trajectories[a].safety_radius + trajectories[b].safety_radius;
            count += samples[a]
                .iter()
                .zip(&samples[b])
                .filter(|(p, q)| {
                    let d = ((p.x - q.x).powi(2) + (p.y - q.y).powi(2) + (p.z - q.z).powi(2)).sqrt();
                    d < need
                })
                .count();
        }
    }
    count
}

/// Runs a simulation of `world` (its actors' trajectories are the script).
/// `progress(fraction)` is called along the way; returning false cancels
/// (the result is then `Ok(None)`).
pub fn simulate(
    world: &World,
    settings: &SimulationSettings,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Option<Simulation>> {
    settings.validate()?;
    if world.drones().is_empty() {
        return Err(Error::invalid("drones", "[]", "the world has no drones to fly"));
    }
    let started = Instant::now();
    let true_actors = true_actor_poses(world, settings.deviation, settings.seed)?;
    let truth = true_world(world, &true_actors)?;
    // Made before flying: the first engine of a process opens the coverage
    // backend (probing for a GPU), a cost no tick should be charged.
    let engine = CoverageEngine::new(&truth, scoring(settings))?;
    let (trajectories, ticks, planned) = match settings.mode {
        Mode::Offline => {
            let Some(plan) = crate::plan::run(world, &settings.plan, progress)? else {
                return Ok(None);
            };
            (plan.trajectories, Vec::new(), Some(plan.evaluation))
        }
        Mode::Receding => {
            let n = world.time().horizon;
            let Some(f) = fly_receding(world, settings, &true_actors, n, progress)? else {
                return Ok(None);
            };
            (f.trajectories, f.ticks, None)
        }
    };
    let realized = evaluate(&truth, &engine, &trajectories)?;
    let violations = actor_safety_violations(&truth, &trajectories);
    let at_steps = actor_safety_violations_at_steps(&truth, &trajectories);
    let separation = drone_separation_violations(&truth, &trajectories);
    Ok(Some(Simulation {
        settings: settings.clone(),
        true_actors,
        trajectories,
        realized,
        actor_safety_violations: violations,
        actor_safety_violations_at_steps: at_steps,
        drone_separation_violations: separation,
        ticks,
        planned,
        wall_seconds: started.elapsed().as_secs_f64(),
    }))
}

/// The coverage options that score a run: the planner's.
fn scoring(settings: &SimulationSettings) -> CoverageOptions {
    settings.plan.coverage
}

/// A receding flight: the trajectories flown and the ticks that flew them.
#[derive(Debug, Clone, PartialEq)]
pub struct Flight {
    /// One per world drone, `ticks.len() + 1` poses each.
    pub trajectories: Vec<Trajectory>,
    /// One record per tick.
    pub ticks: Vec<TickRecord>,
}

/// The receding loop of [`simulate`]: ticks at world steps `0 .. ticks`
/// (at most every step but the last) with the actors at `true_actors` (one
/// pose per world step), each flying the plan's next pose. `progress` as
/// in [`simulate`].
pub fn fly_receding(
    world: &World,
    settings: &SimulationSettings,
    true_actors: &[Vec<Pose2>],
    ticks: usize,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Option<Flight>> {
    let step = world.time().step;
    let n = ticks.min(world.time().horizon.saturating_sub(1)) + 1;
    if n < 2 {
        return Err(Error::invalid("ticks", ticks, "must be at least 1, on a world of at least 2 steps"));
    }
    if true_actors.len() != world.actors().len() || true_actors.iter().any(|p| p.len() < n) {
        return Err(Error::invalid(
            "true_actors",
            format!("{} pose lists", true_actors.len()),
            format!("expected one per actor ({}) with a pose per step flown ({n})", world.actors().len()),
        ));
    }
    let mut replanner = Replanner::new(world, settings.online())?;
    let mut drones: Vec<DronePose> = world.drones().iter().map(|d| d.start).collect();
    let mut velocities: Vec<DVec2> = vec![DVec2::ZERO; drones.len()];
    let mut flown: Vec<Vec<DronePose>> = vec![Vec::with_capacity(n); drones.len()];
    // The velocity at each flown pose (zero where a drone held).
    let mut speeds: Vec<Vec<DVec2>> = vec![Vec::with_capacity(n); drones.len()];
    let mut records = Vec::with_capacity(n - 1);
    for k in 0..n - 1 {
        let obs = Observation {
            time: k as f64 * step,
            drones: drones.clone(),
            velocities: velocities.clone(),
            actors: match settings.predictor {
                Predictor::Observed | Predictor::Script => {
                    ActorInput::Observed(true_actors.iter().map(|p| p[k]).collect())
                }
                Predictor::Oracle => ActorInput::Predicted(
                    true_actors
                        .iter()
                        .map(|p| (0..settings.horizon).map(|i| p[(k + i).min(p.len() - 1)]).collect())
                        .collect(),
                ),
            },
        };
        let t0 = Instant::now();
        let result = replanner.tick(obs, None);
        let millis = t0.elapsed().as_secs_f64() * 1e3;
        let plan = match result {
            Ok(plan) => plan,
            // No feasible plan this tick: every drone holds its pose (what
            // a drone does when its planner has no answer), recorded.
            Err(e) if e.kind() == ErrorKind::Infeasible => {
                if k == 0 {
                    for (d, f) in flown.iter_mut().enumerate() {
                        let lattice = crate::plan::Lattice::new(world, d);
                        let start = lattice.pose(lattice.start());
                        f.push(start);
                        speeds[d].push(DVec2::ZERO);
                        drones[d] = start;
                    }
                }
                for ((f, v), &p) in flown.iter_mut().zip(&mut speeds).zip(&drones) {
                    f.push(p);
                    v.push(DVec2::ZERO);
                }
                velocities.iter_mut().for_each(|v| *v = DVec2::ZERO);
                records.push(TickRecord {
                    step: k,
                    millis,
                    views_rendered: 0,
                    views_reused: 0,
                    budget_exhausted: false,
                    sources: Vec::new(),
                    failure: Some(e.at(&format!("ticks[{k}]")).to_string()),
                    filtered: 0,
                });
                if !progress((k + 1) as f64 / (n - 1) as f64) {
                    return Ok(None);
                }
                continue;
            }
            Err(e) => return Err(e.at(&format!("ticks[{k}]"))),
        };
        for d in 0..drones.len() {
            if k == 0 {
                flown[d].push(plan.poses[d][0]);
                speeds[d].push(state_velocity(world, d, plan.states[d][0]));
            }
            // Flying the command until the next tick: where it ends is
            // where the drone is, at the velocity it ends with.
            let c = plan.command(d, step).expect("a plan covers its first step");
            drones[d] = DronePose::new(c.position.x, c.position.y, c.position.z, c.yaw);
            velocities[d] = c.velocity.truncate();
            flown[d].push(drones[d]);
            speeds[d].push(velocities[d]);
        }
        records.push(TickRecord {
            step: k,
            millis,
            views_rendered: plan.stats.views_rendered,
            views_reused: plan.stats.views_reused,
            budget_exhausted: plan.stats.budget_exhausted,
            sources: plan.stats.sources.clone(),
            failure: None,
            filtered: plan.stats.filtered.iter().filter(|&&f| f).count(),
        });
        if !progress((k + 1) as f64 / (n - 1) as f64) {
            return Ok(None);
        }
    }
    let dynamic = world.lattice().motion == MotionModel::Dynamic;
    let trajectories = flown
        .into_iter()
        .zip(speeds)
        .enumerate()
        .map(|(d, (poses, speeds))| Trajectory {
            drone: d,
            camera: world.drones()[d].camera,
            safety_radius: world.drones()[d].safety_radius,
            poses,
            pitch: None,
            velocities: dynamic.then_some(speeds),
        })
        .collect();
    Ok(Some(Flight { trajectories, ticks: records }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_matches_its_reference_values() {
        // From the reference implementation, seed 1234567.
        let mut r = SplitMix64(1234567);
        assert_eq!(r.next_u64(), 6457827717110365317);
        assert_eq!(r.next_u64(), 3203168211198807973);
    }

    fn walk(n: usize, speed: f64) -> Vec<Pose2> {
        (0..n).map(|k| Pose2::new(speed * k as f64, 0.5 * k as f64, 0.1 * k as f64)).collect()
    }

    #[test]
    fn offset_rms_is_sigma_per_axis_and_the_warp_never_turns_back() {
        for (seed, sigma) in [(0u64, 0.5), (7, 1.0), (42, 2.0), (3, 30.0)] {
            let script = walk(15, 1.2);
            let dev = ActorDeviation::new(&script, 1.0, sigma, &mut SplitMix64(seed));
            for axis in 0..2 {
                let sq = (0..15).map(|k| dev.offset(k as f64)).map(|(x, y)| [x, y][axis].powi(2));
                let rms = (sq.sum::<f64>() / 15.0).sqrt();
                assert!((rms - sigma).abs() < 1e-9 * sigma, "seed {seed} axis {axis}: rms {rms} != {sigma}");
            }
            // w' >= 1/2 (capped amplitude), sampled finely.
            let mut last = dev.warp(-1.0);
            for i in 1..4000 {
                let t = -1.0 + i as f64 * 0.005;
                let w = dev.warp(t);
                assert!(w - last >= 0.5 * 0.005 - 1e-12, "seed {seed} sigma {sigma}: warp slows below 1/2 at {t}");
                last = w;
            }
            assert!(TAU * dev.amp / dev.period <= 0.5 + 1e-12);
            // On the marks at the start.
            assert_eq!(dev.warp(0.0), 0.0);
            assert_eq!(dev.offset(0.0), (0.0, 0.0));
            let speed = script.windows(2).map(|w| (w[1].x - w[0].x).hypot(w[1].y - w[0].y)).sum::<f64>() / 14.0;
            assert!((dev.amp - (sigma / speed).min(dev.period / (2.0 * TAU))).abs() < 1e-12);
        }
    }

    #[test]
    fn percentile_is_nearest_rank() {
        let v = [5.0, 1.0, 4.0, 2.0, 3.0];
        assert_eq!(percentile(&v, 0.5), 3.0);
        assert_eq!(percentile(&v, 0.99), 5.0);
        assert_eq!(percentile(&v, 0.0), 1.0);
        assert_eq!(percentile(&[], 0.5), 0.0);
    }
}
