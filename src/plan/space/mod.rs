//! The search space every planner shares (thesis 3.4): the time-expanded
//! lattice of drone states and its moves ([`lattice`]; the dynamic
//! lattice's motion primitives in [`primitive`]), the free space and
//! the inter-robot constraints ([`constraints`]), the one rule of when two
//! drones conflict ([`conflict`]), and the cache of rendered views
//! ([`cache`]).

pub(crate) mod cache;
pub(crate) mod conflict;
pub(crate) mod constraints;
pub(crate) mod lattice;
pub(crate) mod primitive;
