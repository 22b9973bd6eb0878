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
//! - [`plan`]: the search space (the drone lattice), the single-drone and
//!   fleet planners, and the scoring of trajectories.
//! - [`flight`]: plans smoothed into trajectories a drone can fly.
//! - [`live`]: the receding-horizon replanner and the deviation simulator.
//! - [`export`]: plans and flights written as JSON, CSV, QGroundControl
//!   missions and KML.
//! - [`setup`]: a scenario file's planner block as plan settings (above
//!   both `scenario` and `plan`; shared by the CLI and the C ABI).
//! - [`error`]: the one error type; every message names file, field and value.
//! - [`budget`]: the memory budget that work is checked against before it allocates.
//!
//! # Quick start
//!
//! Load a scenario file, plan every drone with the planner it asks for, and
//! read the plan's score and trajectories:
//!
//! ```rust
//! use vp4d::Scenario;
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenarios/tiny.json");
//! let scenario = Scenario::load(path)?;
//! let mut settings = vp4d::setup::plan_settings(&scenario)?;
//! settings.coverage.render_scale = Some(0.1); // render at 400 x 300, count at 4000 x 3000
//! // The callback gets the fraction done; returning false cancels (Ok(None)).
//! let plan = vp4d::plan::run(&scenario.world, &settings, &mut |_| true)?.expect("not cancelled");
//! assert!(plan.evaluation.mean_view_reward > 0.0);
//! assert_eq!(plan.trajectories.len(), scenario.world.drones().len());
//! assert_eq!(plan.trajectories[0].poses.len(), scenario.world.time().horizon);
//! # Ok::<(), vp4d::Error>(())
//! ```
//!
//! A host that has its own scene builds the world in code instead (every
//! field is validated by [`world::WorldBuilder::build`]): here a 10 x 10 m
//! flat set, one box actor walking along x and one drone, scored hovering
//! at its start with [`plan::evaluate`]:
//!
//! ```rust
//! use vp4d::coverage::{CoverageEngine, CoverageOptions};
//! use vp4d::plan::{Trajectory, evaluate};
//! use vp4d::world::{
//!     ActorShape, ActorSpec, BoxFaces, Camera, Drone, DronePose, HeightMap, MotionLimits, Pose2, TimeGrid,
//!     TrajectoryExtend, World,
//! };
//!
//! let horizon = 4;
//! let world = World::builder(HeightMap::flat(10, 10, 1.0)?, TimeGrid { horizon, step: 1.0 })
//!     .render_scale(0.1)
//!     .actor(ActorSpec {
//!         name: Some("walker".into()),
//!         shape: ActorShape::Box { length: 0.5, width: 0.6, height: 1.8, faces: BoxFaces::Sides },
//!         trajectory: (0..horizon).map(|t| Pose2::new(4.5 + t as f64, 5.0, 0.0)).collect(),
//!         extend: TrajectoryExtend::Exact,
//!         safety_radius: 0.5,
//!         placements: None,
//!     })
//!     .drone(Drone {
//!         name: "cam".into(),
//!         // 4 m south of the walker at 3 m, looking north (+y).
//!         start: DronePose::new(5.5, 1.5, 3.0, std::f64::consts::FRAC_PI_2),
//!         camera: Camera::new(2500.0, 4000, 3000, 1.4),
//!         limits: MotionLimits::new(1.5, 0.8),
//!         safety_radius: 0.4,
//!     })
//!     .build()?;
//! let engine = CoverageEngine::new(&world, CoverageOptions::default())?;
//! let d = &world.drones()[0];
//! let hover = Trajectory {
//!     drone: 0,
//!     camera: d.camera,
//!     safety_radius: d.safety_radius,
//!     poses: vec![d.start; horizon],
//!     pitch: None,
//!     velocities: None,
//! };
//! let score = evaluate(&world, &engine, &[hover])?;
//! assert!(score.mean_view_reward > 0.0);
//! # Ok::<(), vp4d::Error>(())
//! ```
//!
//! The programs in `examples/` (`cargo run --release --example plan`, and
//! `load`, `query`, `evaluate`, `smooth`, `replan`) do each of a host's
//! jobs on a bundled scenario; `examples/README.md` lists them.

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
/// <!--
/// cbindgen:ignore
/// -->
pub mod export;
pub mod ffi;
/// <!--
/// cbindgen:ignore
/// -->
pub mod flight;
/// <!--
/// cbindgen:ignore
/// -->
pub mod live;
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
