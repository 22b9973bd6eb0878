//! Live use: the receding-horizon replanner that a host feeds with
//! observations and asks for a plan each tick ([`replanner`]), and the
//! simulator that flies a scenario whose actors stray from their script,
//! planned once or replanned every step, scored on the true actors
//! ([`simulate`]).

pub mod replanner;
pub mod simulate;

pub use replanner::{ActorInput, Observation, OnlineSettings, PlanSource, Replanner, TickPlan, TickStats};
