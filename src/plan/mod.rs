//! Planning on the time-expanded lattice of drone states (thesis 3.4.1,
//! 3.5.2): the lattice itself and the view cache the planners render through.

pub mod cache;
pub mod lattice;

pub use cache::ViewCache;
pub use lattice::{Action, Lattice, State, distinct_views};
