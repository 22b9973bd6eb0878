//! # vp4d — occlusion-aware view planning for 4D capture
//!
//! Plans trajectories for camera drones filming moving actors in a known set
//! so that the views give the best material for 4D reconstruction (the VP4D
//! thesis, chapter 3). Read `ARCHITECTURE.md` for the map of the
//! modules and the conventions.
//!
//! - [`world`]: the immutable world model (height map, actors, drones, time).
//! - [`scenario`]: loading and saving scenario files (native YAML/JSON/TOML,
//!   GreedyPerspectives import).
//! - [`coverage`]: occlusion-aware pixel counts per actor face (PPA).
//! - [`objective`]: view reward (sqrt of summed PPA per face), bonuses, the coverage ledger.
//! - [`plan`]: the drone lattice and the planners.
//! - [`setup`]: a scenario file's planner block as plan settings (above
//!   both `scenario` and `plan`; shared by the CLI and the C ABI).
//! - [`error`]: the one error type; every message names file, field and value.
//! - [`budget`]: the memory budget that work is checked against before it allocates.

#![warn(missing_docs)]

// The C header is src/ffi alone. tests/header.rs generates it from there,
// but maturin's cffi build (bindings/python) runs cbindgen over the whole
// crate, and cffi rejects the float constants of the other modules: each
// of them carries cbindgen's skip marker, inside an HTML comment so that
// rustdoc shows nothing of it.
/// <!--
/// cbindgen:ignore
/// -->
pub mod budget;
/// <!--
/// cbindgen:ignore
/// -->
pub mod cluster;
/// <!--
/// cbindgen:ignore
/// -->
pub mod coverage;
/// <!--
/// cbindgen:ignore
/// -->
pub mod error;
pub mod ffi;
/// <!--
/// cbindgen:ignore
/// -->
pub mod objective;
/// <!--
/// cbindgen:ignore
/// -->
pub mod plan;
/// <!--
/// cbindgen:ignore
/// -->
pub mod scenario;
/// <!--
/// cbindgen:ignore
/// -->
pub mod setup;
/// <!--
/// cbindgen:ignore
/// -->
pub mod world;

pub use error::{Error, ErrorKind, Result};
pub use scenario::Scenario;
pub use world::World;

/// The crate version (`CARGO_PKG_VERSION`).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
