//! Planning on the time-expanded lattice of drone states (thesis 3.4–3.6,
//! 3.9): the lattice, the view cache, single-drone value iteration,
//! sequential greedy planning with and without inter-robot constraints, the
//! coordinated (CBS-style) planner and the best-first view search (3.5.3,
//! 3.7), the myopic and formation baselines, and the evaluation of any
//! trajectories.
//!
//! Three layers, each using only those before it: the search space
//! (`space`: the lattice of drone states, the free space and inter-robot
//! constraints, the one conflict rule, the view cache), the single-drone
//! planners ([`drone`]), and the fleet planners with the scoring of any
//! trajectories ([`fleet`]). On top, what a run is asked for
//! ([`PlanSettings`], [`PlannerKind`]), the one entry that runs it
//! ([`run()`]), and what a run will allocate ([`memory`]). Smoothing into flyable trajectories is [`crate::flight`],
//! live replanning [`crate::live`], file formats [`crate::export`].
//!
//! The planners know worlds, views and the objective, not file formats:
//! [`crate::setup`] turns a scenario file's planner block into
//! [`PlanSettings`].

pub mod drone;
pub mod fleet;
pub mod memory;
mod run;
mod settings;
pub(crate) mod space;

pub use drone::{LowLevel, SearchParams};
pub use fleet::coordinated::{
    CoordinatedParams, CoordinatedStats, DEFAULT_FOCAL_WEIGHT, breaches, check_focal_weight, first_breach,
};
pub use fleet::evaluate::{Evaluation, Flown, Intrinsics, Trajectory, evaluate};
pub use fleet::formation::Formation;
pub use run::run;
pub use settings::{Plan, PlanSettings, PlannerKind, check_time_budget};
pub use space::cache::ViewCache;
pub use space::conflict::BreachKind;
pub use space::constraints::{FreeSpace, MESH_MIN_CLEARANCE};
pub use space::lattice::{
    Action, Lattice, MAX_VELOCITY_LEVELS, State, VELOCITY_DIVISIONS, distinct_views, state_position, state_velocity,
};
pub use space::primitive::{CHECK_SPACING, Segment};
