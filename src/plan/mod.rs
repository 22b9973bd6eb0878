//! Planning on the time-expanded lattice of drone states (thesis 3.4.1,
//! 3.5.2). This module holds the lattice; the planners build on it.

pub mod lattice;

pub use lattice::{Action, Lattice, State};
