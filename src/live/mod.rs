//! Live use: the receding-horizon replanner that a host feeds with
//! observations and asks for commands each tick ([`replanner`]), the
//! predictors that tell it where the actors will be and how sure that is
//! ([`predict`]), and the simulator that flies a scenario whose actors
//! stray from their script, planned once or replanned every step, scored
//! on the true actors ([`simulate`]).

pub mod predict;
pub mod replanner;
pub mod simulate;

pub use predict::{KEEP_OUT_CAP, KEEP_OUT_SIGMAS, Prediction, PredictorKind};
pub use replanner::{
    ActorInput, Command, LIVE_RENDER_SCALE, Observation, OnlineSettings, PlanSource, Replanner, TickPlan, TickStats,
};
