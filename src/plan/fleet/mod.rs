//! Planning a fleet, and scoring it: sequential greedy planning with and
//! without inter-robot constraints and its round robin ([`sequential()`],
//! thesis 3.6), the coordinated CBS-style planner ([`coordinated()`], 3.7),
//! the actor-formation baseline (`formation.rs`), and the evaluation of any
//! trajectories with the objective ([`crate::plan::evaluate`]).

pub(crate) mod coordinated;
pub(crate) mod evaluate;
pub(crate) mod formation;
pub(crate) mod sequential;

pub use coordinated::plan as coordinated;
pub use sequential::plan as sequential;
