//! What a planning run is asked for and what it returns: the planner
//! ([`PlannerKind`]), its settings ([`PlanSettings`], with the world's
//! defaults and the one check of every field) and the finished [`Plan`].

use crate::coverage::CoverageOptions;
use crate::error::{Error, Result};
use crate::objective::Bonuses;
use crate::plan::drone::{LowLevel, SearchParams};
use crate::plan::fleet::coordinated::{CoordinatedParams, CoordinatedStats, check_focal_weight};
use crate::plan::fleet::evaluate::{Evaluation, Trajectory};
use crate::plan::fleet::formation::Formation;
use crate::plan::space::lattice::State;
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
    /// The formation baseline tracked within the drones' limits
    /// ([`Formation::limits`]): what the baseline flies.
    FormationFlyable,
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
    pub const ALL: [PlannerKind; 8] = [
        PlannerKind::Sequential,
        PlannerKind::SequentialUnconstrained,
        PlannerKind::Formation,
        PlannerKind::FormationFlyable,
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
            PlannerKind::FormationFlyable => "formation-flyable",
            PlannerKind::Coordinated => "coordinated",
            PlannerKind::CoordinatedSearch => "coordinated-search",
            PlannerKind::ViewSearch => "view-search",
            PlannerKind::Myopic => "myopic",
        }
    }

    /// What a bad planner name is told.
    pub const EXPECTED: &'static str = "expected sequential, sequential-unconstrained, formation, \
                                        formation-flyable, coordinated, coordinated-search, view-search or myopic";

    /// The kind of a CLI / JSON name.
    pub fn from_name(name: &str) -> Option<PlannerKind> {
        PlannerKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The single-drone planner it plans each drone with (`search`: the
    /// view search's parameters): the view search for `view-search` and
    /// `coordinated-search`, one step at a time for `myopic`, value
    /// iteration for the others (formation plans no lattice; value
    /// iteration stands for it in the memory estimate).
    pub fn low_level(self, search: SearchParams) -> LowLevel {
        match self {
            PlannerKind::ViewSearch | PlannerKind::CoordinatedSearch => LowLevel::ViewSearch(search),
            PlannerKind::Myopic => LowLevel::Myopic,
            PlannerKind::Sequential
            | PlannerKind::SequentialUnconstrained
            | PlannerKind::Coordinated
            | PlannerKind::Formation
            | PlannerKind::FormationFlyable => LowLevel::ValueIteration,
        }
    }

    /// Whether it is one of the coordinated (constraint-tree) planners.
    pub fn is_coordinated(self) -> bool {
        matches!(self, PlannerKind::Coordinated | PlannerKind::CoordinatedSearch)
    }

    /// Whether it plans the world's drones (every planner but the
    /// formations, which make their own).
    pub fn plans_world_drones(self) -> bool {
        !self.is_formation()
    }

    /// Whether it is one of the formation baselines.
    pub fn is_formation(self) -> bool {
        matches!(self, PlannerKind::Formation | PlannerKind::FormationFlyable)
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

/// A time budget's rule, for every place one is given (`field` as the
/// caller names it).
pub fn check_time_budget(field: &str, seconds: f64) -> Result<f64> {
    if seconds.is_finite() && seconds >= 0.0 {
        Ok(seconds)
    } else {
        Err(Error::invalid(field, seconds, "must be a finite number of seconds >= 0"))
    }
}

impl PlanSettings {
    /// The one check of the settings' planner fields, before anything is
    /// built ([`crate::plan::run`] calls it; the simulator and the C ABI
    /// call it or its parts with their own field names): rounds, the
    /// coordinated planners' budgets and the view search's parameters.
    /// Rendering options are the coverage engine's to check.
    pub fn validate(&self) -> Result<()> {
        if self.iterations == 0 {
            return Err(Error::invalid("iterations", 0, "must be >= 1"));
        }
        if let Some(b) = self.time_budget {
            check_time_budget("time_budget", b)?;
        }
        check_focal_weight("focal_weight", self.focal_weight)?;
        self.search.validate()
    }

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
                limits: first.map_or(crate::world::DEFAULT_LIMITS, |d| d.limits),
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
