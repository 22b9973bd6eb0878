//! Receding-horizon replanning for live use (the thesis's "online" setting):
//! every tick the caller reports where the drones are (and how fast they
//! move) and where the actors are (or will be), and the [`Replanner`]
//! returns each drone's plan over the next `horizon` steps and the command
//! to fly until the next tick ([`TickPlan::command`]: position, velocity,
//! acceleration, yaw and yaw rate), within a time budget.
//!
//! **Each tick** plans a *window* of the world ([`World::window`]): the
//! same set, lattice, cameras and limits, `horizon` steps from the tick's
//! time, actors at their predicted poses, drones starting where they are
//! at the velocity they have ([`Observation::velocities`]; without it, the
//! last plan's velocity where the drone is where that plan has it, else
//! rest), so that consecutive ticks' commands join into one flight within
//! the limits.
//!
//! **Predictions** are the caller's ([`ActorInput::Predicted`]) or the
//! built-in predictor's from the observed poses
//! ([`OnlineSettings::predictor`]: by default the script plus the observed
//! offset; or a CTRV Kalman filter on the observations alone;
//! [`crate::live::predict`]). Either way every prediction is scored
//! against the observations that follow, which gives each actor an
//! uncertainty per look-ahead step, and the actor's keep-out at step `k`
//! is its safety radius plus [`OnlineSettings::keep_out_sigmas`] sigmas
//! there (at most [`OnlineSettings::keep_out_cap`] more).
//!
//! **The safety filter** ends every tick ([`OnlineSettings::safety_filter`]):
//! each drone's next segment is checked against the latest observation,
//! under the prediction and under the actor's observed velocity held, with
//! a keep-out that grows from the safety radius at the observation to the
//! step-1 keep-out; a segment that comes inside is replaced by the best
//! braking or evading primitive from the same state within the limits
//! ([`TickStats::filtered`]).
//!
//! **Planning** is the sequential planner (drones in order, each against
//! the ledger and the paths of the drones before it; low level the view
//! search or value iteration) or, as one piece of work, the coordinated
//! planner. The sequential planner works in slices, one drone per unit of
//! work ([`Replanner::step`]), so a host can spread a tick over frames.
//!
//! **Anytime.** Planning stops a tenth of the budget before its end (the
//! rest is for the fallbacks, the filter and the answer); the view search
//! answers by then itself, completing its best partial plan on its
//! estimates. Past that point the drones not planned yet fly
//! the previous tick's plan shifted to now (the warm start) if it is still
//! feasible, else the myopic planner's (one step at a time, a few views per
//! step). A drone that the drones planned before it box in goes first and
//! the tick's drones start over (once per drone); one boxed in even so
//! takes the same fallbacks, and last of all brakes to a stop within its
//! limits ([`PlanSource::Hold`]). A tick therefore always answers.
//!
//! **Reuse.** Rendered views depend on the actor poses at their step; a
//! view of the previous window is carried over (moved to its step in the
//! new window) when every actor's pose at that world step is unchanged
//! (within [`OnlineSettings::reuse_tolerance`]). Everything else renders
//! lazily: only the states the search expands.

use std::time::{Duration, Instant};

use glam::DVec2;

use crate::coverage::{CoverageEngine, CoverageOptions};
use crate::error::{Error, ErrorKind, Result};
use crate::live::predict::{KEEP_OUT_CAP, KEEP_OUT_SIGMAS, PredictorKind, Predictors};
use crate::objective::{Bonuses, CoverageLedger};
use crate::plan::PlannerKind;
use crate::plan::drone::LowLevel;
use crate::plan::drone::context::{Context, allowed_step};
use crate::plan::drone::search::SearchParams;
use crate::plan::fleet::coordinated::{self, CoordinatedParams};
use crate::plan::fleet::sequential::occupancy_of;
use crate::plan::space::cache::{CacheParts, ViewCache};
use crate::plan::space::constraints::{FreeSpace, Occupancy, actor_at};
use crate::plan::space::lattice::{Lattice, State, state_velocity};
use crate::plan::space::primitive::Segment;
use crate::world::{DronePose, Pose2, WindowSpec, World, wrap_angle};

/// The time per drone a tick keeps after planning for its fallbacks and
/// the safety filter (measured: about 1 ms a drone on bundled `large`).
const FALLBACK_ALLOWANCE: Duration = Duration::from_micros(1500);

/// The render scale live use plans (and the simulator scores) at by
/// default: 400 x 300 of a 4000 x 3000 camera, what a tick can afford.
pub const LIVE_RENDER_SCALE: f64 = 0.1;

/// How a [`Replanner`] plans.
#[derive(Debug, Clone, PartialEq)]
pub struct OnlineSettings {
    /// Steps per plan (the window), at least 2.
    pub horizon: usize,
    /// `Sequential` (value iteration per drone), `ViewSearch` (the view
    /// search per drone), `Coordinated` or `CoordinatedSearch`.
    pub planner: PlannerKind,
    /// Most time one tick may take; `None`: no limit.
    pub budget: Option<Duration>,
    /// The view search's parameters.
    pub search: SearchParams,
    /// Rendering options.
    pub coverage: CoverageOptions,
    /// Decision bonuses.
    pub bonuses: Bonuses,
    /// Largest change of an actor pose (metres, and radians of heading)
    /// under which a view rendered last tick is still used; 0: exact.
    pub reuse_tolerance: f64,
    /// The built-in predictor of [`ActorInput::Observed`] ticks.
    pub predictor: PredictorKind,
    /// The keep-out confidence: each actor is kept this many of its
    /// prediction's sigmas further away at each step ([`KEEP_OUT_SIGMAS`]);
    /// 0: the safety radius alone.
    pub keep_out_sigmas: f64,
    /// The most metres the keep-out grows by ([`KEEP_OUT_CAP`]): far
    /// ahead a prediction's uncertainty can exceed any distance a drone
    /// films from, and a keep-out that large would push the drones off
    /// their subjects for steps that the next ticks replan anyway (the
    /// safety filter judges the step flown next).
    pub keep_out_cap: f64,
    /// Whether each tick ends with the safety filter (module docs).
    pub safety_filter: bool,
}

impl OnlineSettings {
    /// The defaults on `world`: 10 steps, the view search, 100 ms, the CPU
    /// at render scale 0.1 (or the world's, when smaller: 400 x 300 of a
    /// 4000 x 3000 camera is what a tick can afford), the world's bonuses,
    /// exact reuse.
    pub fn new(world: &World) -> OnlineSettings {
        OnlineSettings {
            horizon: 10,
            planner: PlannerKind::ViewSearch,
            budget: Some(Duration::from_millis(100)),
            search: SearchParams::default(),
            // The CPU: each tick makes an engine on its window, and a GPU
            // engine's setup and upload would cost more than the tick.
            coverage: CoverageOptions {
                render_scale: Some(world.render_scale().min(LIVE_RENDER_SCALE)),
                backend: crate::coverage::Backend::Cpu,
                ..Default::default()
            },
            bonuses: Bonuses::for_world(world),
            reuse_tolerance: 0.0,
            predictor: PredictorKind::Script,
            keep_out_sigmas: KEEP_OUT_SIGMAS,
            keep_out_cap: KEEP_OUT_CAP,
            safety_filter: true,
        }
    }

    fn validate(&self) -> Result<()> {
        if self.horizon < 2 {
            return Err(Error::invalid("horizon", self.horizon, "must be at least 2 steps"));
        }
        match self.planner {
            PlannerKind::Sequential
            | PlannerKind::ViewSearch
            | PlannerKind::Coordinated
            | PlannerKind::CoordinatedSearch => {}
            other => {
                return Err(Error::invalid(
                    "planner",
                    other.name(),
                    "online planning takes sequential, view-search, coordinated or coordinated-search",
                ));
            }
        }
        if !(self.reuse_tolerance.is_finite() && self.reuse_tolerance >= 0.0) {
            return Err(Error::invalid("reuse_tolerance", self.reuse_tolerance, "must be a finite number >= 0"));
        }
        if !(self.keep_out_cap.is_finite() && self.keep_out_cap >= 0.0) {
            return Err(Error::invalid("keep_out_cap", self.keep_out_cap, "must be a finite number of metres >= 0"));
        }
        if !(self.keep_out_sigmas.is_finite() && self.keep_out_sigmas >= 0.0) {
            return Err(Error::invalid("keep_out_sigmas", self.keep_out_sigmas, "must be a finite number >= 0"));
        }
        self.search.validate()
    }
}

/// What the caller knows of the actors at a tick.
#[derive(Debug, Clone, PartialEq)]
pub enum ActorInput {
    /// Each actor's pose now; the built-in predictor
    /// ([`OnlineSettings::predictor`]) predicts.
    Observed(Vec<Pose2>),
    /// Each actor's poses at the tick's time and the `horizon - 1` steps
    /// after it (the caller's own predictor).
    Predicted(Vec<Vec<Pose2>>),
}

/// One tick's input.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    /// Seconds on the world's clock (step `k` of the world is at `k * step`);
    /// strictly increasing from tick to tick.
    pub time: f64,
    /// Each drone's actual pose (it may differ from the last plan).
    pub drones: Vec<DronePose>,
    /// Each drone's horizontal velocity, m/s; empty: as the last plan flies
    /// it where the drone is where that plan has it, else at rest.
    pub velocities: Vec<DVec2>,
    /// The actors.
    pub actors: ActorInput,
}

/// Where a drone's plan of a tick came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanSource {
    /// Planned this tick.
    Planned,
    /// The previous tick's plan, shifted to now (the budget was spent).
    Shifted,
    /// The myopic planner's (the budget was spent, or the planner found
    /// the drone boxed in, and the shifted plan was not feasible, or there
    /// was none).
    Myopic,
    /// Braking to a stop within the limits, clear of the set, the last
    /// resort when no planner finds a feasible move (the drones before it,
    /// or actors, box it in over the window): the only answer left, which
    /// may come too close to what boxed it in (the safety filter then
    /// judges its first segment). Rare; counted in [`TickStats::sources`].
    Hold,
}

impl PlanSource {
    /// The JSON name.
    pub fn name(self) -> &'static str {
        match self {
            PlanSource::Planned => "planned",
            PlanSource::Shifted => "shifted",
            PlanSource::Myopic => "myopic",
            PlanSource::Hold => "hold",
        }
    }
}

/// What one tick did.
#[derive(Debug, Clone, PartialEq)]
pub struct TickStats {
    /// Views rendered this tick.
    pub views_rendered: u64,
    /// Views carried over from the previous tick.
    pub views_reused: u64,
    /// Wall time of the tick's work, milliseconds (summed over its slices).
    pub millis: f64,
    /// Per drone, where its plan came from.
    pub sources: Vec<PlanSource>,
    /// Whether the budget ran out before every drone was planned.
    pub budget_exhausted: bool,
    /// Per drone, whether the safety filter replaced its next segment.
    pub filtered: Vec<bool>,
}

/// What a drone is to fly at one instant: the reference a flight
/// controller tracks (position, velocity and acceleration; yaw and yaw
/// rate), in metres, seconds and radians, z up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Seconds on the world's clock.
    pub time: f64,
    /// Position, metres.
    pub position: glam::DVec3,
    /// Velocity, m/s.
    pub velocity: glam::DVec3,
    /// Acceleration, m/s^2.
    pub acceleration: glam::DVec3,
    /// Yaw, radians (0 = +x, counter-clockwise).
    pub yaw: f64,
    /// Yaw rate, rad/s.
    pub yaw_rate: f64,
}

/// A tick's answer.
#[derive(Debug, Clone, PartialEq)]
pub struct TickPlan {
    /// The tick's time (the plans' step 0).
    pub time: f64,
    /// Seconds per step.
    pub step: f64,
    /// Per drone, its poses at `time + k * step`, `k = 0 .. horizon`: step 0
    /// is the lattice state the drone is in now.
    pub poses: Vec<Vec<DronePose>>,
    /// Per drone, the pose to fly to next (`poses[d][1]`).
    pub next: Vec<DronePose>,
    /// The lattice states behind `poses`.
    pub states: Vec<Vec<State>>,
    /// The view reward of each window step (the objective on the predicted
    /// actors, of the plans as planned: a drone that fell back past the
    /// deadline is not counted, and a segment the safety filter replaced
    /// counts as planned).
    pub view_rewards: Vec<f64>,
    /// Per drone, the flight between consecutive poses (`horizon - 1`
    /// segments; the first is the one to fly until the next tick). On the
    /// dynamic lattice the primitives, within the drone's limits; on the
    /// hop lattices the straight move from rest to rest, the lattice's
    /// abstraction.
    pub flights: Vec<Vec<Segment>>,
    /// Per actor, the poses the tick planned against, one per step.
    pub predicted: Vec<Vec<Pose2>>,
    /// Per actor, their uncertainty per step, metres per axis (the keep-out
    /// grew by [`OnlineSettings::keep_out_sigmas`] of them).
    pub sigmas: Vec<Vec<f64>>,
    /// What the tick did.
    pub stats: TickStats,
}

impl TickPlan {
    /// Drone `d`'s command `tau` seconds after the tick (`0 ..= (horizon -
    /// 1) * step`; the planned flight, whose first segment is what to fly
    /// until the next tick), or `None` for a drone or time outside the plan.
    pub fn command(&self, d: usize, tau: f64) -> Option<Command> {
        let flight = self.flights.get(d)?;
        let end = flight.len() as f64 * self.step;
        if !(tau.is_finite() && tau >= 0.0 && tau <= end + 1e-9) {
            return None;
        }
        let k = ((tau / self.step).floor() as usize).min(flight.len() - 1);
        let (seg, u) = (&flight[k], (tau - k as f64 * self.step).clamp(0.0, self.step));
        let v = seg.velocity(u);
        let a = seg.acceleration(u);
        Some(Command {
            time: self.time + tau,
            position: seg.position(u),
            velocity: glam::DVec3::new(v.x, v.y, 0.0),
            acceleration: glam::DVec3::new(a.x, a.y, 0.0),
            yaw: wrap_angle(seg.yaw(u)),
            yaw_rate: seg.yaw_rate(u),
        })
    }
}

/// The tick being worked on.
struct Work {
    time: f64,
    /// The world step the window starts at, when the tick falls on one.
    first_step: Option<i64>,
    window: World,
    engine: CoverageEngine,
    parts: CacheParts,
    actor_poses: Vec<Vec<Pose2>>,
    /// Per actor, the prediction's uncertainty per step.
    sigmas: Vec<Vec<f64>>,
    /// Per actor, its velocity at the last observation (the safety
    /// filter's second hypothesis).
    actor_velocities: Vec<DVec2>,
    plans: Vec<Option<Vec<State>>>,
    sources: Vec<PlanSource>,
    ledger: CoverageLedger,
    next_drone: usize,
    /// The order drones are planned in (`next_drone` indexes it).
    order: Vec<usize>,
    /// Drones moved to the front once already (each at most once).
    promoted: Vec<bool>,
    deadline: Option<Instant>,
    /// When planning stops (a tenth of the budget before the deadline, left
    /// for the fallbacks, the safety filter and the answer).
    plan_deadline: Option<Instant>,
    rendered: u64,
    reused: u64,
    millis: f64,
    exhausted: bool,
}

/// What the last finished tick leaves for the next.
struct Previous {
    time: f64,
    first_step: Option<i64>,
    actor_poses: Vec<Vec<Pose2>>,
    parts: CacheParts,
    plan: TickPlan,
}

impl Previous {
    /// Whole steps (at least one) from this tick to `time`; `None` when
    /// `time` is not a whole number of steps later.
    fn steps_since(&self, time: f64) -> Option<usize> {
        let shift = (time - self.time) / self.plan.step;
        ((shift - shift.round()).abs() <= 1e-9 && shift.round() >= 1.0).then(|| shift.round() as usize)
    }
}

/// Receding-horizon replanning on one world (see the module docs).
///
/// Use: [`Replanner::observe`] then [`Replanner::step`] until it returns
/// `true` (bounded work per call), or [`Replanner::tick`] for both; the
/// answer is [`Replanner::plan`]. A failed call leaves the replanner as it
/// was before it (the last plan stays available).
pub struct Replanner {
    world: World,
    settings: OnlineSettings,
    predictors: Predictors,
    work: Option<Work>,
    previous: Option<Previous>,
    last_time: Option<f64>,
}

impl std::fmt::Debug for Replanner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Replanner")
            .field("world", &self.world.name())
            .field("settings", &self.settings)
            .field("in_progress", &self.work.is_some())
            .finish()
    }
}

impl Replanner {
    /// A replanner for `world`'s set, drones and actors (their scripted
    /// trajectories are not used, but mesh actors' scripted placements give
    /// their tilt and height).
    pub fn new(world: &World, settings: OnlineSettings) -> Result<Replanner> {
        settings.validate()?;
        if world.drones().is_empty() {
            return Err(Error::invalid("drones", "[]", "the world has no drones to plan"));
        }
        // Each tick plans a window of `settings.horizon` steps of this
        // world: refuse now what every tick would refuse.
        let mut plan = crate::plan::PlanSettings::new(world, settings.planner);
        plan.coverage = settings.coverage;
        plan.search = settings.search;
        let mut e = crate::plan::memory::estimate(world, &plan, settings.horizon);
        e.extend(&CoverageEngine::memory_estimate_over(world, &settings.coverage, settings.horizon));
        e.check("the replanner")?;
        Ok(Replanner {
            world: world.clone(),
            predictors: Predictors::new(settings.predictor),
            settings,
            work: None,
            previous: None,
            last_time: None,
        })
    }

    /// The world it plans on (as given; ticks plan windows of it).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The settings.
    pub fn settings(&self) -> &OnlineSettings {
        &self.settings
    }

    /// Starts a tick from `obs`: checks it, predicts the actors, builds the
    /// window and carries the still-valid views over. A tick already in
    /// progress is abandoned. On error nothing changes.
    pub fn observe(&mut self, obs: Observation) -> Result<()> {
        let started = Instant::now();
        let (n_drones, n_actors, h) = (self.world.drones().len(), self.world.actors().len(), self.settings.horizon);
        if !obs.time.is_finite() || obs.time < 0.0 {
            return Err(Error::invalid("time", obs.time, "must be a finite number of seconds >= 0"));
        }
        if let Some(last) = self.last_time
            && obs.time <= last
        {
            return Err(Error::invalid("time", obs.time, format!("must be after the last observation's ({last})")));
        }
        if obs.drones.len() != n_drones {
            return Err(Error::invalid(
                "drones",
                format!("{} poses", obs.drones.len()),
                format!("expected one per drone ({n_drones})"),
            ));
        }
        let mut predictors = self.predictors.clone();
        let prediction = match &obs.actors {
            ActorInput::Observed(now) => {
                if now.len() != n_actors {
                    return Err(Error::invalid(
                        "actors",
                        format!("{} poses", now.len()),
                        format!("expected one per actor ({n_actors})"),
                    ));
                }
                for (a, p) in now.iter().enumerate() {
                    for (c, v) in [p.x, p.y, p.yaw].into_iter().enumerate() {
                        crate::world::check::finite(&format!("actors[{a}][{c}]"), v)?;
                    }
                }
                predictors.observe(&self.world, obs.time, now);
                predictors.predict(&self.world, h)
            }
            ActorInput::Predicted(p) => {
                // Checked in full by the window below; step 0 is the
                // observation the past predictions are scored on.
                if p.len() == n_actors && p.iter().all(|q| !q.is_empty()) {
                    let now: Vec<Pose2> = p.iter().map(|q| q[0]).collect();
                    predictors.observe(&self.world, obs.time, &now);
                }
                crate::live::predict::Prediction { poses: p.clone(), sigmas: predictors.sigmas_only(n_actors, h) }
            }
        };
        let margins = prediction.margins(self.settings.keep_out_sigmas, self.settings.keep_out_cap);
        let (actor_poses, sigmas) = (prediction.poses, prediction.sigmas);
        let step = self.world.time().step;
        let k = obs.time / step;
        let first_step = ((k - k.round()).abs() < 1e-9).then(|| k.round() as i64);
        let velocities = if obs.velocities.is_empty() {
            carried_velocities(&self.world, self.previous.as_ref(), obs.time, &obs.drones)
        } else {
            obs.velocities.clone()
        };
        let window = self.world.window(&WindowSpec {
            first_step: first_step.unwrap_or(k.floor() as i64).max(0) as usize,
            horizon: h,
            actors: &actor_poses,
            drones: &obs.drones,
            velocities: &velocities,
            margins: &margins,
        })?;
        let engine = CoverageEngine::new(&window, self.settings.coverage)?;
        let (parts, reused) = match &self.previous {
            Some(prev) => carry_views(prev, first_step, &actor_poses, self.settings.reuse_tolerance),
            None => (CacheParts::default(), 0),
        };
        let faces = window.face_count();
        self.work = Some(Work {
            time: obs.time,
            first_step,
            engine,
            parts,
            actor_velocities: predictors.observed_velocities(),
            actor_poses,
            sigmas,
            plans: vec![None; n_drones],
            sources: vec![PlanSource::Planned; n_drones],
            ledger: CoverageLedger::new(h, faces),
            next_drone: 0,
            order: (0..n_drones).collect(),
            promoted: vec![false; n_drones],
            deadline: None,
            plan_deadline: None,
            rendered: 0,
            reused: reused as u64,
            millis: started.elapsed().as_secs_f64() * 1e3,
            exhausted: false,
            window,
        });
        predictors.keep(obs.time, &self.work.as_ref().expect("just made").actor_poses);
        self.predictors = predictors;
        self.last_time = Some(obs.time);
        Ok(())
    }

    /// Does up to `max_work` units of the tick's work (a unit: one drone's
    /// plan; the coordinated planners: the whole plan) and returns whether
    /// the plan is ready. `deadline`, when given, is when the budget ends:
    /// drones not planned by then take their fallback (module docs).
    pub fn step_until(&mut self, max_work: usize, deadline: Option<Instant>) -> Result<bool> {
        let Some(work) = self.work.as_mut() else {
            return Err(Error::invalid("observe", "none", "no tick in progress: call observe first"));
        };
        let started = Instant::now();
        if work.deadline.is_none() {
            work.deadline = deadline;
            // A tenth of the budget, and at least a little per drone, stays
            // for the fallbacks, the safety filter and the answer, so that
            // the tick ends by its deadline.
            let per_drone = FALLBACK_ALLOWANCE * work.plans.len() as u32;
            work.plan_deadline = deadline.map(|t| {
                let left = t.saturating_duration_since(started);
                t - (left / 10).max(per_drone).min(left)
            });
        }
        let n = work.plans.len();
        let mut done_units = 0;
        let result = (|| -> Result<()> {
            while work.next_drone < n && done_units < max_work.max(1) {
                if self.settings.planner.is_coordinated() {
                    plan_coordinated(work, &self.settings)?;
                    work.next_drone = n;
                } else {
                    let d = work.order[work.next_drone];
                    let first = work.next_drone == 0;
                    if plan_drone(work, &self.settings, self.previous.as_ref(), d, first)? {
                        work.next_drone += 1;
                    } else {
                        // Boxed in by the drones before it: it goes
                        // first and the tick's drones start over.
                        work.promoted[d] = true;
                        work.order.retain(|&e| e != d);
                        work.order.insert(0, d);
                        work.next_drone = 0;
                        work.plans = vec![None; n];
                        work.sources = vec![PlanSource::Planned; n];
                        work.ledger = CoverageLedger::new(work.window.time().horizon, work.window.face_count());
                    }
                }
                done_units += 1;
            }
            Ok(())
        })();
        work.millis += started.elapsed().as_secs_f64() * 1e3;
        result?;
        if work.next_drone < n {
            return Ok(false);
        }
        let mut work = self.work.take().expect("checked above");
        if let Some(prev) = &self.previous {
            keep_the_better(&mut work, &self.settings, prev);
        }
        let filtered = if self.settings.safety_filter { safety_filter(&mut work) } else { vec![false; n] };
        let plan = finish(&work, filtered);
        self.previous = Some(Previous {
            time: work.time,
            first_step: work.first_step,
            actor_poses: work.actor_poses,
            parts: work.parts,
            plan,
        });
        Ok(true)
    }

    /// [`Replanner::step_until`] with the settings' budget counted from now
    /// (the first call of a tick).
    pub fn step(&mut self, max_work: usize) -> Result<bool> {
        let deadline = self.settings.budget.map(|b| Instant::now() + b);
        self.step_until(max_work, deadline)
    }

    /// One tick in one call: [`Replanner::observe`], then all the work
    /// within `budget` (or the settings' budget), counted from the call.
    pub fn tick(&mut self, obs: Observation, budget: Option<Duration>) -> Result<&TickPlan> {
        let deadline = budget.or(self.settings.budget).map(|b| Instant::now() + b);
        self.observe(obs)?;
        self.finish_by(deadline)
    }

    /// The rest of the observed tick's work in one call, within `budget`
    /// (or the settings' budget) counted from now.
    pub fn finish(&mut self, budget: Option<Duration>) -> Result<&TickPlan> {
        let deadline = budget.or(self.settings.budget).map(|b| Instant::now() + b);
        self.finish_by(deadline)
    }

    fn finish_by(&mut self, deadline: Option<Instant>) -> Result<&TickPlan> {
        while !self.step_until(usize::MAX, deadline)? {}
        Ok(self.plan().expect("a finished tick has a plan"))
    }

    /// The last finished tick's plan.
    pub fn plan(&self) -> Option<&TickPlan> {
        self.previous.as_ref().map(|p| &p.plan)
    }

    /// Whether a tick is in progress (observed, not finished).
    pub fn in_progress(&self) -> bool {
        self.work.is_some()
    }
}

/// Each drone's velocity now, as the last plan flies it: a drone in the
/// cell that plan has it in at `time` moves at that state's velocity (the
/// dynamic lattice's segments join there); any other (no plan, off a step,
/// displaced) is taken to be at rest.
fn carried_velocities(world: &World, prev: Option<&Previous>, time: f64, drones: &[DronePose]) -> Vec<DVec2> {
    let at = prev.and_then(|p| p.steps_since(time).map(|shift| (p, shift)));
    drones
        .iter()
        .enumerate()
        .map(|(d, pose)| {
            let Some((p, shift)) = at else { return DVec2::ZERO };
            match p.plan.states[d].get(shift) {
                Some(&s) if world.map().cell_at(pose.x, pose.y) == Some((s.i as usize, s.j as usize)) => {
                    state_velocity(world, d, s)
                }
                _ => DVec2::ZERO,
            }
        })
        .collect()
}

/// The previous tick's views that are still valid in the new window.
fn carry_views(prev: &Previous, first_step: Option<i64>, actors: &[Vec<Pose2>], tolerance: f64) -> (CacheParts, usize) {
    let (Some(old), Some(new)) = (prev.first_step, first_step) else {
        return (CacheParts::default(), 0);
    };
    let shift = new - old;
    if shift <= 0 || shift as usize >= prev.actor_poses.first().map_or(0, Vec::len) {
        return (CacheParts::default(), 0);
    }
    let same = |a: &Pose2, b: &Pose2| {
        (a.x - b.x).abs() <= tolerance && (a.y - b.y).abs() <= tolerance && wrap_angle(a.yaw - b.yaw).abs() <= tolerance
    };
    let keep = |t_old: u32| {
        let t_new = t_old as usize - shift as usize;
        prev.actor_poses.iter().zip(actors).all(|(o, n)| t_new < n.len() && same(&o[t_old as usize], &n[t_new]))
    };
    // A copy of the views (shared images): the previous tick's stay whole.
    prev.parts.clone_views().carry(shift as u32, keep)
}

/// Plans drone `d` of the tick (sequential planners): planned, or past the
/// deadline its fallback. Returns false, planning nothing, when the
/// planner finds `d` boxed in by the drones planned before it (`first`:
/// none were) and it has not gone first yet: the caller plans it first.
fn plan_drone(
    work: &mut Work,
    settings: &OnlineSettings,
    prev: Option<&Previous>,
    d: usize,
    first: bool,
) -> Result<bool> {
    let occupancy = occupancy_of(&work.window, &work.plans, d);
    let parts = std::mem::take(&mut work.parts);
    let cache = ViewCache::from_parts(&work.window, &work.engine, parts);
    let late = work.plan_deadline.is_some_and(|t| Instant::now() >= t);
    let outcome = (|| -> Result<Option<(Vec<State>, PlanSource)>> {
        let ctx = Context {
            world: &work.window,
            cache: &cache,
            ledger: &work.ledger,
            occupancy: Some(&occupancy),
            bonuses: settings.bonuses,
        };
        if !late {
            // The view search answers by the tick's deadline itself.
            let search = SearchParams { deadline: work.plan_deadline, ..settings.search };
            match settings.planner.low_level(search).plan(&ctx, d) {
                Ok(p) => return Ok(Some((p.states, PlanSource::Planned))),
                // Boxed in by the drones planned before it (or the
                // predicted actors): the fallbacks below, not an error.
                Err(e) if e.kind() == ErrorKind::Infeasible => {
                    if !first && !work.promoted[d] {
                        return Ok(None);
                    }
                }
                Err(e) => return Err(e),
            }
        }
        if let Some(states) = prev.and_then(|p| shifted(&ctx, p, work.time, d)) {
            return Ok(Some((states, PlanSource::Shifted)));
        }
        // With a budget nothing renders past the search: the myopic planner
        // renders a few views per step, more than a tick can afford.
        let myopic = if work.deadline.is_some() {
            Err(Error::infeasible(format!("drones[{d}]"), "past the deadline"))
        } else {
            LowLevel::Myopic.plan(&ctx, d)
        };
        match myopic {
            Ok(p) => Ok(Some((p.states, PlanSource::Myopic))),
            Err(e) if e.kind() == ErrorKind::Infeasible => {
                // Braking to a stop within the limits, clear of the set
                // (the safety filter then judges the actors).
                let lattice = Lattice::new(&work.window, d);
                let h = work.window.time().horizon;
                // The last plan's next step was clear of everything when
                // it was made: taken first, where it is apart from the
                // drones before this one.
                let start = lattice.start();
                let prefer = prev.and_then(|p| previous_next(p, work.time, d, start));
                let free = FreeSpace::without_actors(&work.window, d);
                let states = brake(&lattice, &free, Some(&occupancy), prefer, vec![start], h);
                Ok(Some((states, PlanSource::Hold)))
            }
            Err(e) => Err(e),
        }
    })();
    let (states, source) = match outcome {
        Ok(Some(x)) => x,
        Ok(None) => {
            work.rendered += cache.stats().1;
            work.parts = cache.into_parts();
            return Ok(false);
        }
        Err(e) => {
            work.parts = cache.into_parts();
            return Err(e);
        }
    };
    // Past the deadline the fallback's views are not rendered for the
    // ledger (the drones after it fall back too).
    if !late {
        for (t, &s) in states.iter().enumerate() {
            work.ledger.add(t, &*cache.get(d, s)?);
        }
    }
    let (_, renders) = cache.stats();
    work.rendered += renders;
    work.exhausted |= late;
    work.sources[d] = source;
    work.plans[d] = Some(states);
    work.parts = cache.into_parts();
    Ok(true)
}

/// The coordinated planners, as one unit of work (their own time budget is
/// what is left of the tick's).
fn plan_coordinated(work: &mut Work, settings: &OnlineSettings) -> Result<()> {
    let parts = std::mem::take(&mut work.parts);
    let cache = ViewCache::from_parts(&work.window, &work.engine, parts);
    let low = settings.planner.low_level(settings.search);
    let left = work.deadline.map(|t| t.saturating_duration_since(Instant::now()));
    let params = CoordinatedParams { low_level: low, time_budget: left, ..CoordinatedParams::default() };
    let result = coordinated::plan(&work.window, &cache, settings.bonuses, &params, &mut |_| true);
    let (_, renders) = cache.stats();
    work.rendered += renders;
    let (states, stats) = match result {
        Ok(Some(x)) => x,
        Ok(None) => unreachable!("the progress callback never cancels"),
        Err(e) => {
            work.parts = cache.into_parts();
            return Err(e);
        }
    };
    for (d, path) in states.iter().enumerate() {
        for (t, &s) in path.iter().enumerate() {
            work.ledger.add(t, &*cache.get(d, s)?);
        }
        work.plans[d] = Some(path.clone());
    }
    work.exhausted |= stats.budget_exhausted;
    work.parts = cache.into_parts();
    Ok(())
}

/// The previous plan of drone `d` shifted to `time` and continued to the
/// horizon (each added step the allowed one that ends slowest, in tie
/// order: held where standing still is allowed, braking on the dynamic
/// lattice), if it starts where the drone now is and every step of it is
/// allowed in the new window (obstacles, actors, the drones planned before
/// it).
fn shifted(ctx: &Context, prev: &Previous, time: f64, d: usize) -> Option<Vec<State>> {
    let shift = prev.steps_since(time)?;
    let old = &prev.plan.states[d];
    if shift >= old.len() {
        return None;
    }
    let h = ctx.world.time().horizon;
    let lattice = Lattice::new(ctx.world, d);
    let free = FreeSpace::new(ctx.world, d);
    let mut states: Vec<State> = old[shift..].iter().map(|s| State { t: s.t - shift as u32, ..*s }).take(h).collect();
    if states[0] != lattice.start() {
        return None;
    }
    for w in states.windows(2) {
        let ok = lattice.actions_at(w[0]).iter().any(|&a| allowed_step(ctx, &lattice, &free, w[0], a) == Some(w[1]));
        if !ok {
            return None;
        }
    }
    while states.len() < h {
        let last = *states.last().expect("non-empty");
        // Standing still comes first among a resting state's actions; a
        // moving one brakes as hard as the limits and the window allow.
        let next = lattice
            .actions_at(last)
            .iter()
            .filter_map(|&a| allowed_step(ctx, &lattice, &free, last, a))
            .min_by_key(|n| (n.vi as i32).pow(2) + (n.vj as i32).pow(2))?;
        states.push(next);
    }
    Some(states)
}

/// The warm start as a floor: when every drone's previous plan, shifted to
/// now, is still feasible (each against the set, the actors and the drones
/// before it) and scores more on this window than what the tick planned,
/// the tick answers with it.
fn keep_the_better(work: &mut Work, settings: &OnlineSettings, prev: &Previous) {
    let n = work.plans.len();
    let parts = std::mem::take(&mut work.parts);
    let cache = ViewCache::from_parts(&work.window, &work.engine, parts);
    let faces = work.window.face_count();
    let h = work.window.time().horizon;
    let mut alt: Vec<Option<Vec<State>>> = vec![None; n];
    let mut ledger = CoverageLedger::new(h, faces);
    let mut ok = true;
    for d in 0..n {
        // Only while the budget lasts: the shifted plans' views may need
        // rendering.
        if work.plan_deadline.is_some_and(|t| Instant::now() >= t) {
            ok = false;
            break;
        }
        let occupancy = occupancy_of(&work.window, &alt, d);
        let ctx = Context {
            world: &work.window,
            cache: &cache,
            ledger: &ledger,
            occupancy: Some(&occupancy),
            bonuses: settings.bonuses,
        };
        let Some(states) = shifted(&ctx, prev, work.time, d) else {
            ok = false;
            break;
        };
        for (t, &s) in states.iter().enumerate() {
            match cache.get(d, s) {
                Ok(img) => ledger.add(t, &img),
                Err(_) => ok = false,
            }
        }
        alt[d] = Some(states);
    }
    let total = |l: &CoverageLedger| (0..h).map(|t| l.view_reward(t)).sum::<f64>();
    if ok && total(&ledger) > total(&work.ledger) {
        work.plans = alt;
        work.ledger = ledger;
        work.sources = vec![PlanSource::Shifted; n];
    }
    work.rendered += cache.stats().1;
    work.parts = cache.into_parts();
}

/// The finished tick's answer.
fn finish(work: &Work, filtered: Vec<bool>) -> TickPlan {
    let window = &work.window;
    let mut poses = Vec::new();
    let mut states = Vec::new();
    let mut flights = Vec::new();
    for (d, p) in work.plans.iter().enumerate() {
        let p = p.clone().expect("every drone planned");
        let lattice = Lattice::new(window, d);
        poses.push(p.iter().map(|&s| lattice.pose(s)).collect::<Vec<_>>());
        flights.push(p.windows(2).map(|w| lattice.segment(w[0], w[1])).collect());
        states.push(p);
    }
    let next = poses.iter().map(|p| p[1]).collect();
    let view_rewards = (0..window.time().horizon).map(|t| work.ledger.view_reward(t)).collect();
    debug_assert!(poses.iter().all(|p| p.len() == window.time().horizon), "plans cover the window");
    TickPlan {
        time: work.time,
        step: window.time().step,
        poses,
        next,
        states,
        view_rewards,
        flights,
        predicted: work.actor_poses.clone(),
        sigmas: work.sigmas.clone(),
        stats: TickStats {
            views_rendered: work.rendered,
            views_reused: work.reused,
            millis: work.millis,
            sources: work.sources.clone(),
            budget_exhausted: work.exhausted,
            filtered,
        },
    }
}

/// The previous plan's state one step after `time` for drone `d`, when at
/// `time` that plan has the drone at `start`.
fn previous_next(prev: &Previous, time: f64, d: usize, start: State) -> Option<State> {
    let k = prev.steps_since(time)?;
    let old = &prev.plan.states[d];
    let (at, next) = (old.get(k)?, old.get(k + 1)?);
    (State { t: 0, ..*at } == start).then_some(State { t: 1, ..*next })
}

/// `states` continued to `h` states, each step braking as hard as the
/// limits allow and clear of the set: the successor apart from the other
/// drones (`others`, when given), then `prefer` for the first step added,
/// then the one that ends slowest, then the one nearest where it was, in
/// tie order; a drone with no such step stops dead (the last resort: no
/// flight within the limits is left).
fn brake(
    lattice: &Lattice,
    free: &FreeSpace,
    others: Option<&Occupancy>,
    prefer: Option<State>,
    mut states: Vec<State>,
    h: usize,
) -> Vec<State> {
    let first = states.len();
    while states.len() < h {
        let preferred = if states.len() == first { prefer } else { None };
        let last = *states.last().expect("non-empty");
        let next = lattice
            .actions_at(last)
            .iter()
            .filter_map(|&a| lattice.successor(last, a))
            .filter(|&n| free.allows_segment_static(&lattice.segment(last, n), last.t))
            .min_by_key(|&n| {
                (
                    others.is_some_and(|o| o.conflicts(last, n, lattice)),
                    Some(n) != preferred,
                    (n.vi as i32).pow(2) + (n.vj as i32).pow(2),
                    (n.i as i32 - last.i as i32).abs() + (n.j as i32 - last.j as i32).abs(),
                )
            });
        states.push(next.unwrap_or(State { t: last.t + 1, vi: 0, vj: 0, ..last }));
    }
    states
}

/// How segment `seg` from the window's step 0 keeps clear of the actors,
/// judged on the latest observation under two hypotheses: the tick's
/// prediction (positions linear between steps 0 and 1) and the actor's
/// observed velocity held. Checked at the primitive's clearance instants
/// after the start (where the drone is, it is). Returns the least
/// clearance from the safety radii (metres; negative: inside) and the
/// least share of the keep-out margin kept beyond them (the margin grows
/// from 0 at the observation to the window's step-1 margin; 1 or more: the
/// whole keep-out is clear).
fn actor_clearance(work: &Work, seg: &Segment, r: f64) -> (f64, f64) {
    let window = &work.window;
    let step = window.time().step;
    let (mut bare, mut share) = (f64::INFINITY, f64::INFINITY);
    for tau in seg.check_times().skip(1) {
        let p = seg.position(tau).truncate();
        for (a, actor) in window.actors().iter().enumerate() {
            let q0 = actor.pose(0);
            let need = actor.safety_radius() + r;
            let margin = actor.keep_out_at(tau, step) - actor.safety_radius();
            let predicted = actor_at(window, a, tau);
            let held = DVec2::new(q0.x, q0.y) + work.actor_velocities.get(a).copied().unwrap_or(DVec2::ZERO) * tau;
            for c in [predicted, held] {
                let beyond = p.distance(c) - need;
                bare = bare.min(beyond);
                share = share.min(if margin > 0.0 {
                    beyond / margin
                } else if beyond >= 0.0 {
                    f64::INFINITY
                } else {
                    f64::NEG_INFINITY
                });
            }
        }
    }
    (bare, share)
}

/// The safety filter at the end of a tick (module docs): each drone's next
/// segment, checked against the latest observation ([`actor_clearance`]);
/// one that comes inside a keep-out is replaced by the best primitive from
/// the same state within the limits and clear of the set: apart from the
/// other drones' segments, then least inside the bare safety radii, then
/// keeping the most of the keep-out margin, then ending nearest the
/// planned state, then slowest; the plan goes on braking from there.
/// Returns, per drone, whether it was replaced.
// `d` indexes the plans, the drones and the answer alike.
#[allow(clippy::needless_range_loop)]
fn safety_filter(work: &mut Work) -> Vec<bool> {
    let n = work.plans.len();
    let h = work.window.time().horizon;
    let mut filtered = vec![false; n];
    for d in 0..n {
        let window = &work.window;
        let lattice = Lattice::new(window, d);
        let plan = work.plans[d].as_ref().expect("every drone planned");
        let (s0, s1) = (plan[0], plan[1]);
        let r = window.drones()[d].safety_radius;
        let clear = |(bare, share): (f64, f64)| bare >= 0.0 && share >= 1.0;
        let occupancy: Occupancy = occupancy_of(window, &work.plans, d);
        // The other drones' plans may have changed since this one was made
        // (fallbacks, this filter): their segments are checked again too.
        if clear(actor_clearance(work, &lattice.segment(s0, s1), r)) && !occupancy.conflicts(s0, s1, &lattice) {
            continue;
        }
        let free = FreeSpace::without_actors(window, d);
        let target = lattice.position(s1);
        // Larger is better, in this order: apart from the other drones'
        // segments; with a next step apart from them too (a drone whose
        // momentum carries it into another next tick is no escape); least
        // inside the bare safety radii (what a breach is); the most of the
        // keep-out margin kept; nearest the plan; slowest.
        type Key = (bool, bool, f64, f64, f64, i32);
        let mut best: Option<(Key, State)> = None;
        for &a in lattice.actions_at(s0) {
            let Some(c) = lattice.successor(s0, a) else { continue };
            let seg = lattice.segment(s0, c);
            if !free.allows_segment_static(&seg, s0.t) {
                continue;
            }
            let (bare, share) = actor_clearance(work, &seg, r);
            let apart = !occupancy.conflicts(s0, c, &lattice);
            let onward = lattice.actions_at(c).iter().filter_map(|&b| lattice.successor(c, b)).any(|n| {
                free.allows_segment_static(&lattice.segment(c, n), c.t) && !occupancy.conflicts(c, n, &lattice)
            });
            let speed = (c.vi as i32).pow(2) + (c.vj as i32).pow(2);
            let key: Key =
                (apart, onward, bare.min(0.0), share.min(1.0), -lattice.position(c).distance(target), -speed);
            let better = best.as_ref().is_none_or(|(k, _)| key.partial_cmp(k) == Some(std::cmp::Ordering::Greater));
            if better {
                best = Some((key, c));
            }
        }
        let Some((_, c)) = best else { continue };
        if c == s1 {
            continue;
        }
        work.plans[d] = Some(brake(&lattice, &free, Some(&occupancy), None, vec![s0, c], h));
        filtered[d] = true;
    }
    filtered
}
