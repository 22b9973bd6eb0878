//! Planning on the time-expanded lattice of drone states (thesis 3.4–3.6,
//! 3.9): the lattice, the view cache, single-drone value iteration,
//! sequential greedy planning with and without inter-robot constraints, the
//! coordinated (CBS-style) planner and the best-first view search (3.5.3,
//! 3.7), the myopic and formation baselines, and the evaluation of any
//! trajectories.
//!
//! The planners know worlds, views and the objective, not file formats:
//! [`crate::setup`] turns a scenario file's planner block into
//! [`PlanSettings`].

pub mod cache;
pub mod conflict;
pub mod constraints;
pub mod coordinated;
pub mod evaluate;
pub mod export;
pub mod formation;
pub mod json;
pub mod lattice;
pub mod memory;
pub mod myopic;
pub mod online;
pub mod search;
pub mod sequential;
pub mod simulate;
pub mod single;
pub mod smooth;

pub use cache::ViewCache;
pub use coordinated::{CoordinatedParams, CoordinatedStats, first_breach};
pub use evaluate::{Evaluation, Trajectory, evaluate};
pub use formation::Formation;
pub use lattice::{Action, Lattice, State, distinct_views};
pub use online::{ActorInput, Observation, OnlineSettings, PlanSource, Replanner, TickPlan, TickStats};
pub use search::SearchParams;
pub use single::LowLevel;

use std::time::Instant;

use crate::coverage::{CoverageEngine, CoverageOptions};
use crate::error::{Error, Result};
use crate::objective::Bonuses;
use crate::world::World;

/// Which planner runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlannerKind {
    /// Sequential greedy with inter-robot collision constraints.
    Sequential,
    /// Sequential greedy ignoring other drones (collisions counted).
    SequentialUnconstrained,
    /// The actor-formation baseline.
    Formation,
    /// Coordinated (CBS-style) planning, value iteration per drone.
    Coordinated,
    /// Coordinated planning with the best-first view search per drone.
    CoordinatedSearch,
    /// Sequential greedy with inter-robot constraints, view search per drone.
    ViewSearch,
    /// The myopic baseline: each drone takes the best next step only (greedy
    /// in time), drones in order with inter-robot constraints.
    Myopic,
}

impl PlannerKind {
    /// Every planner.
    pub const ALL: [PlannerKind; 7] = [
        PlannerKind::Sequential,
        PlannerKind::SequentialUnconstrained,
        PlannerKind::Formation,
        PlannerKind::Coordinated,
        PlannerKind::CoordinatedSearch,
        PlannerKind::ViewSearch,
        PlannerKind::Myopic,
    ];

    /// The CLI / JSON name.
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Sequential => "sequential",
            PlannerKind::SequentialUnconstrained => "sequential-unconstrained",
            PlannerKind::Formation => "formation",
            PlannerKind::Coordinated => "coordinated",
            PlannerKind::CoordinatedSearch => "coordinated-search",
            PlannerKind::ViewSearch => "view-search",
            PlannerKind::Myopic => "myopic",
        }
    }

    /// What a bad planner name is told.
    pub const EXPECTED: &'static str = "expected sequential, sequential-unconstrained, formation, coordinated, \
                                        coordinated-search, view-search or myopic";

    /// The kind of a CLI / JSON name.
    pub fn from_name(name: &str) -> Option<PlannerKind> {
        PlannerKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// Whether it plans the world's drones (every planner but formation,
    /// which makes its own).
    pub fn plans_world_drones(self) -> bool {
        self != PlannerKind::Formation
    }
}

/// Everything a planning run needs besides the world.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanSettings {
    /// The planner.
    pub planner: PlannerKind,
    /// Rounds of sequential planning (> 1: round robin).
    pub iterations: u32,
    /// Decision bonuses (never in the reported reward).
    pub bonuses: Bonuses,
    /// Rendering options.
    pub coverage: CoverageOptions,
    /// The formation baseline's parameters.
    pub formation: Formation,
    /// Reproduce the reference code's view cache keyed by state only (drones
    /// plan with other drones' images); plans are still scored with each
    /// drone's own camera. For measuring that behaviour, not for use.
    pub reference_shared_cache: bool,
    /// The view search's parameters (planners `view-search`, `coordinated-search`).
    pub search: SearchParams,
    /// Most constraint-tree nodes the coordinated planners expand.
    pub coordinated_nodes: usize,
    /// The coordinated planners' focal factor `w >= 1` (1: best-first).
    pub focal_weight: f64,
    /// Most seconds the coordinated planners spend in their constraint tree
    /// (the sequential incumbent and the root are always made); `None`: no
    /// limit. When it runs out the best breach-free plan found is returned.
    pub time_budget: Option<f64>,
}

impl PlanSettings {
    /// The settings of `planner` on `world` with the world's defaults: its
    /// profile's bonuses, its render scale, one round, and a formation of as
    /// many drones per actor as the world's drones make, at the first
    /// drone's altitude with its camera. (A scenario file's planner block:
    /// [`crate::setup::plan_settings`].)
    pub fn new(world: &World, planner: PlannerKind) -> PlanSettings {
        let first = world.drones().first();
        PlanSettings {
            planner,
            iterations: 1,
            bonuses: Bonuses::for_world(world),
            coverage: CoverageOptions::default(),
            formation: Formation {
                per_actor: (world.drones().len() / world.actors().len().max(1)).max(1),
                radius: 5.0,
                altitude: first.map_or(5.0, |d| d.start.z),
                camera: first.map_or(crate::world::Camera::new(2500.0, 4000, 3000, 1.4), |d| d.camera),
                orientations: 8,
                first_actor_only: false,
            },
            reference_shared_cache: false,
            search: SearchParams::default(),
            coordinated_nodes: CoordinatedParams::default().max_nodes,
            focal_weight: CoordinatedParams::default().focal_weight,
            time_budget: None,
        }
    }
}

/// A finished plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The planner that made it.
    pub planner: PlannerKind,
    /// One trajectory per drone (world drones, or formation drones).
    pub trajectories: Vec<Trajectory>,
    /// The lattice states behind the trajectories (sequential planners).
    pub states: Option<Vec<Vec<State>>>,
    /// The plan's score.
    pub evaluation: Evaluation,
    /// Planning time, seconds (rendering included).
    pub wall_seconds: f64,
    /// Distinct views rendered.
    pub views_rendered: u64,
    /// The settings it was made with.
    pub settings: PlanSettings,
    /// What the coordinated planners' constraint tree did (`None` for the
    /// other planners).
    pub coordinated: Option<CoordinatedStats>,
}

/// Plans `world`. `progress(fraction)` is called along the way; returning
/// false cancels (the result is then `Ok(None)`). A world without drones is
/// an error for every planner that plans the world's drones.
pub fn run(world: &World, settings: &PlanSettings, progress: &mut dyn FnMut(f64) -> bool) -> Result<Option<Plan>> {
    if settings.planner.plans_world_drones() && world.drones().is_empty() {
        return Err(Error::invalid(
            "drones",
            "[]",
            format!(
                "the world has no drones, so the {} planner has nothing to plan; add drones \
                 (in a GreedyPerspectives file: planner.world.agents), or use the formation planner, \
                 which makes its own",
                settings.planner.name()
            ),
        ));
    }
    let start = Instant::now();
    if let Some(b) = settings.time_budget
        && !(b.is_finite() && b >= 0.0)
    {
        return Err(crate::error::Error::invalid("time_budget", b, "must be a finite number of seconds >= 0"));
    }
    memory::check(world, settings)?;
    let engine = CoverageEngine::new(world, settings.coverage)?;
    let mut tree = None;
    let (trajectories, states, rendered) = match settings.planner {
        PlannerKind::Formation => {
            let Some(t) = formation::plan(world, &engine, &settings.formation, progress)? else {
                return Ok(None);
            };
            (t, None, 0)
        }
        kind => {
            let cache = if settings.reference_shared_cache {
                ViewCache::shared_like_reference(world, &engine)
            } else {
                ViewCache::new(world, &engine)
            };
            let search = LowLevel::ViewSearch(settings.search);
            let states = match kind {
                PlannerKind::Myopic => sequential::plan(
                    world,
                    &cache,
                    true,
                    settings.iterations,
                    settings.bonuses,
                    &LowLevel::Myopic,
                    progress,
                )?,
                PlannerKind::Coordinated | PlannerKind::CoordinatedSearch => {
                    let low_level = if kind == PlannerKind::Coordinated { LowLevel::ValueIteration } else { search };
                    let params = CoordinatedParams {
                        low_level,
                        max_nodes: settings.coordinated_nodes,
                        focal_weight: settings.focal_weight,
                        time_budget: settings.time_budget.map(std::time::Duration::from_secs_f64),
                        // Only rayon's global pool; a caller that gave a
                        // thread count keeps vp4d to it.
                        parallel: settings.coverage.threads.is_none(),
                    };
                    coordinated::plan(world, &cache, settings.bonuses, &params, progress)?.map(|(s, st)| {
                        tree = Some(st);
                        s
                    })
                }
                _ => {
                    let constraints = kind != PlannerKind::SequentialUnconstrained;
                    let low_level = if kind == PlannerKind::ViewSearch { search } else { LowLevel::ValueIteration };
                    sequential::plan(
                        world,
                        &cache,
                        constraints,
                        settings.iterations,
                        settings.bonuses,
                        &low_level,
                        progress,
                    )?
                }
            };
            let Some(states) = states else {
                return Ok(None);
            };
            let trajectories = states
                .iter()
                .enumerate()
                .map(|(d, path)| {
                    let lattice = Lattice::new(world, d);
                    Trajectory {
                        drone: d,
                        camera: world.drones()[d].camera,
                        safety_radius: world.drones()[d].safety_radius,
                        poses: path.iter().map(|&s| lattice.pose(s)).collect(),
                        pitch: None,
                    }
                })
                .collect();
            (trajectories, Some(states), cache.stats().1)
        }
    };
    let evaluation = evaluate(world, &engine, &trajectories)?;
    Ok(Some(Plan {
        planner: settings.planner,
        trajectories,
        states,
        evaluation,
        wall_seconds: start.elapsed().as_secs_f64(),
        views_rendered: rendered,
        settings: settings.clone(),
        coordinated: tree,
    }))
}
