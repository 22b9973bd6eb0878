//! The single-drone planners (thesis 3.5): value iteration over the
//! time-expanded lattice ([`value_iteration`], the optimum), the best-first
//! view search ([`view_search`], fast, 3.5.3) and the myopic baseline
//! ([`myopic()`]), each planning one drone against the drones fixed before
//! it (a [`Context`]); what they share is in `context.rs`. [`LowLevel`] is
//! how a fleet planner picks one.

pub(crate) mod context;
pub(crate) mod myopic;
pub(crate) mod search;
pub(crate) mod value;

pub use context::{Context, SinglePlan};
pub use myopic::plan as myopic;
pub use search::{SearchParams, plan as view_search};
pub use value::plan as value_iteration;

use crate::error::Result;

/// Which single-drone planner a multi-drone planner calls.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum LowLevel {
    /// Value iteration: the optimum, every reachable state rendered.
    #[default]
    ValueIteration,
    /// Best-first view search: fast, renders only what it visits.
    ViewSearch(SearchParams),
    /// One step at a time, the best next step only (the myopic baseline).
    Myopic,
}

impl LowLevel {
    /// Plans drone `d` against `ctx`.
    pub fn plan(&self, ctx: &Context, d: usize) -> Result<SinglePlan> {
        match self {
            LowLevel::ValueIteration => value::plan(ctx, d),
            LowLevel::ViewSearch(p) => search::plan(ctx, d, p),
            LowLevel::Myopic => myopic::plan(ctx, d),
        }
    }
}
