//! Receding-horizon replanning for live use (the thesis's "online" setting):
//! every tick the caller reports where the drones are and where the actors
//! are (or will be), and the [`Replanner`] returns each drone's plan over
//! the next `horizon` steps and the pose to fly next, within a time budget.
//!
//! **Each tick** plans a *window* of the world ([`World::window`]): the
//! same set, lattice, cameras and limits, `horizon` steps from the tick's
//! time, actors at their predicted poses, drones starting where they are.
//! On the dynamic lattice a drone where the last plan put it starts at that
//! plan's velocity there, so consecutive ticks' first steps join into one
//! flight within the limits (a displaced drone starts at rest).
//! The caller gives the predictions (its own predictor), or only the
//! actors' observed poses, and then the built-in predictor extrapolates
//! each actor at constant speed and turn rate from its last two
//! observations (a constant turn-rate-and-velocity model: the heading turns
//! at the observed rate and the velocity turns with it; one observation
//! holds the pose; a prediction that would leave the map stops at its
//! edge).
//!
//! **Planning** is the sequential planner (drones in order, each against
//! the ledger and the paths of the drones before it; low level the view
//! search or value iteration) or, as one piece of work, the coordinated
//! planner. The sequential planner works in slices, one drone per unit of
//! work ([`Replanner::step`]), so a host can spread a tick over frames.
//!
//! **Anytime.** When the budget is spent, the drones not planned yet fly
//! the previous tick's plan shifted to now (the warm start) if it is still
//! feasible, else the myopic planner's (one step at a time, a few views per
//! step). A drone that the drones planned before it box in goes first and
//! the tick's drones start over (once per drone); one boxed in even so
//! takes the same fallbacks, and last of all stays where it is
//! ([`PlanSource::Hold`]). A tick therefore always answers.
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
use crate::objective::{Bonuses, CoverageLedger};
use crate::plan::PlannerKind;
use crate::plan::drone::LowLevel;
use crate::plan::drone::context::{Context, allowed_step};
use crate::plan::drone::search::SearchParams;
use crate::plan::fleet::coordinated::{self, CoordinatedParams};
use crate::plan::fleet::sequential::occupancy_of;
use crate::plan::space::cache::{CacheParts, ViewCache};
use crate::plan::space::constraints::FreeSpace;
use crate::plan::space::lattice::{Lattice, State, state_velocity};
use crate::world::{DronePose, Pose2, WindowSpec, World, wrap_angle};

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
                render_scale: Some(world.render_scale().min(0.1)),
                backend: crate::coverage::Backend::Cpu,
                ..Default::default()
            },
            bonuses: Bonuses::for_world(world),
            reuse_tolerance: 0.0,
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
        self.search.validate()
    }
}

/// What the caller knows of the actors at a tick.
#[derive(Debug, Clone, PartialEq)]
pub enum ActorInput {
    /// Each actor's pose now; the built-in predictor extrapolates.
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
    /// Staying where it is, the last resort when no planner finds a
    /// feasible move (the drones before it, or actors, box it in over the
    /// window): the only answer left, which may come too close to what
    /// boxed it in. Rare; counted in [`TickStats::sources`].
    Hold,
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
    /// actors).
    pub view_rewards: Vec<f64>,
    /// What the tick did.
    pub stats: TickStats,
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
    plans: Vec<Option<Vec<State>>>,
    sources: Vec<PlanSource>,
    ledger: CoverageLedger,
    next_drone: usize,
    /// The order drones are planned in (`next_drone` indexes it).
    order: Vec<usize>,
    /// Drones moved to the front once already (each at most once).
    promoted: Vec<bool>,
    deadline: Option<Instant>,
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

/// Receding-horizon replanning on one world (see the module docs).
///
/// Use: [`Replanner::observe`] then [`Replanner::step`] until it returns
/// `true` (bounded work per call), or [`Replanner::tick`] for both; the
/// answer is [`Replanner::plan`]. A failed call leaves the replanner as it
/// was before it (the last plan stays available).
pub struct Replanner {
    world: World,
    settings: OnlineSettings,
    observed: Vec<(f64, Vec<Pose2>)>,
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
            settings,
            observed: Vec::new(),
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
        let mut observed = self.observed.clone();
        let actor_poses = match &obs.actors {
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
                observed.push((obs.time, now.clone()));
                if observed.len() > 2 {
                    observed.remove(0);
                }
                predict(&self.world, &observed, h)
            }
            ActorInput::Predicted(p) => p.clone(),
        };
        let step = self.world.time().step;
        let k = obs.time / step;
        let first_step = ((k - k.round()).abs() < 1e-9).then(|| k.round() as i64);
        let velocities = carried_velocities(&self.world, self.previous.as_ref(), obs.time, &obs.drones);
        let window = self.world.window(&WindowSpec {
            first_step: first_step.unwrap_or(k.floor() as i64).max(0) as usize,
            horizon: h,
            actors: &actor_poses,
            drones: &obs.drones,
            velocities: &velocities,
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
            actor_poses,
            plans: vec![None; n_drones],
            sources: vec![PlanSource::Planned; n_drones],
            ledger: CoverageLedger::new(h, faces),
            next_drone: 0,
            order: (0..n_drones).collect(),
            promoted: vec![false; n_drones],
            deadline: None,
            rendered: 0,
            reused: reused as u64,
            millis: started.elapsed().as_secs_f64() * 1e3,
            exhausted: false,
            window,
        });
        self.observed = observed;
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
        let plan = finish(&work);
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

/// The built-in predictor: from the last (up to) two observations `(time,
/// pose of every actor)`, each actor at constant speed and turn rate, `h`
/// poses at the last observation's time and every step after it (module
/// docs). `observed` must not be empty.
pub fn predict(world: &World, observed: &[(f64, Vec<Pose2>)], h: usize) -> Vec<Vec<Pose2>> {
    let step = world.time().step;
    let (t1, now) = observed.last().expect("just pushed");
    let (lo, hi) = world.map().extent();
    let inside = |x: f64, y: f64| world.map().cell_at(x, y).is_some();
    now.iter()
        .enumerate()
        .map(|(a, p1)| {
            let Some((t0, before)) = observed.len().checked_sub(2).map(|i| &observed[i]) else {
                return vec![*p1; h];
            };
            let p0 = before[a];
            let dt = t1 - t0;
            let omega = wrap_angle(p1.yaw - p0.yaw) / dt;
            // On an arc of constant speed and turn rate the chord from p0
            // to p1 points half the turn past the course at p0 and is
            // shorter than the arc: undo both, so that a circle continues
            // exactly.
            let half = 0.5 * omega * dt;
            let chord = (p1.y - p0.y).atan2(p1.x - p0.x);
            let course = chord + half;
            let arc = if half.abs() < 1e-9 { 1.0 } else { half / half.sin() };
            let speed = (p1.x - p0.x).hypot(p1.y - p0.y) / dt * arc;
            let (vx, vy) = (speed * course.cos(), speed * course.sin());
            let mut out = Vec::with_capacity(h);
            let mut last = *p1;
            for k in 0..h {
                let tau = k as f64 * step;
                let (x, y) = if omega.abs() < 1e-9 {
                    (p1.x + vx * tau, p1.y + vy * tau)
                } else {
                    let r = speed / omega;
                    (
                        p1.x + r * ((course + omega * tau).sin() - course.sin()),
                        p1.y - r * ((course + omega * tau).cos() - course.cos()),
                    )
                };
                let next = Pose2::new(x, y, p1.yaw + omega * tau);
                // Past the map's edge the actor stops where it left it.
                if inside(x, y) && x > lo.x && y > lo.y && x < hi.x && y < hi.y {
                    last = next;
                }
                out.push(last);
            }
            out
        })
        .collect()
}

/// Each drone's velocity now, as the last plan flies it: a drone in the
/// cell that plan has it in at `time` moves at that state's velocity (the
/// dynamic lattice's segments join there); any other (no plan, off a step,
/// displaced) is taken to be at rest.
fn carried_velocities(world: &World, prev: Option<&Previous>, time: f64, drones: &[DronePose]) -> Vec<DVec2> {
    let step = world.time().step;
    let at = prev.and_then(|p| {
        let shift = (time - p.time) / step;
        ((shift - shift.round()).abs() < 1e-9 && shift >= 0.5).then(|| (p, shift.round() as usize))
    });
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
    let late = work.deadline.is_some_and(|t| Instant::now() >= t);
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
            let search = SearchParams { deadline: work.deadline, ..settings.search };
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
        match LowLevel::Myopic.plan(&ctx, d) {
            Ok(p) => Ok(Some((p.states, PlanSource::Myopic))),
            Err(e) if e.kind() == ErrorKind::Infeasible => {
                // Stopping dead where it is, even from a velocity: the
                // last resort, not a flight within the limits.
                let start = Lattice::new(&work.window, d).start();
                let h = work.window.time().horizon as u32;
                let hold = (0..h).map(|t| if t == 0 { start } else { State { t, vi: 0, vj: 0, ..start } });
                Ok(Some((hold.collect(), PlanSource::Hold)))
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
    for (t, &s) in states.iter().enumerate() {
        work.ledger.add(t, &*cache.get(d, s)?);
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
    let step = ctx.world.time().step;
    let shift = (time - prev.time) / step;
    if (shift - shift.round()).abs() > 1e-9 || shift.round() < 1.0 {
        return None;
    }
    let shift = shift.round() as usize;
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
fn finish(work: &Work) -> TickPlan {
    let window = &work.window;
    let mut poses = Vec::new();
    let mut states = Vec::new();
    for (d, p) in work.plans.iter().enumerate() {
        let p = p.clone().expect("every drone planned");
        let lattice = Lattice::new(window, d);
        poses.push(p.iter().map(|&s| lattice.pose(s)).collect::<Vec<_>>());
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
        stats: TickStats {
            views_rendered: work.rendered,
            views_reused: work.reused,
            millis: work.millis,
            sources: work.sources.clone(),
            budget_exhausted: work.exhausted,
        },
    }
}
