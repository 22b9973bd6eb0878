//! The loaded scenario: [`Scenario`], the family its file belonged to, and
//! where a scene-file scenario's geometry came from.
//!
//! Apart from `mod.rs`, which loads and saves scenarios by dispatching to
//! the format modules, so that those modules (which build a [`Scenario`])
//! can name the type without depending on the dispatch that depends on
//! them. [`SceneSource`] is no file type (nothing reads it from text): it
//! is part of the scenario, so it sits here rather than in `schema.rs`.

use std::path::PathBuf;

use super::gltf;
use super::schema::PlannerSpec;
use crate::world::{GeoOrigin, World};

/// A loaded scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The validated world.
    pub world: World,
    /// Planner settings from the file, when it has any.
    pub planner: Option<PlannerSpec>,
    /// The glTF scene the world came from and its roles, when it came from one.
    pub source: Option<SceneSource>,
    /// Where the world's frame lies on the Earth (a native file's `geo`),
    /// validated; `None` for files without it, GreedyPerspectives files and
    /// glTF scenes alone.
    pub geo: Option<GeoOrigin>,
    /// What loading left out or changed, one line each (a scene's cameras
    /// that are not drones, camera roll, skin weights normalised): the CLI
    /// prints them as warnings and `validate` lists them.
    pub warnings: Vec<String>,
}

/// Which family a scenario file belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SourceKind {
    /// `format: vp4d-scenario`.
    Native,
    /// A GreedyPerspectives experiment file.
    GreedyPerspectives,
}

/// Where a scenario's scene file came from and the roles it resolved, so
/// that [`Scenario::to_native`] can name the file instead of copying geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneSource {
    /// The scene file, as resolved on load (the scenario's folder joined with `set.file`).
    pub file: PathBuf,
    /// `set.cell_size` as the file gave it.
    pub cell_size: Option<f64>,
    /// `set.margin` as the file gave it.
    pub margin: Option<f64>,
    /// Scene time of step 0, seconds.
    pub start: f64,
    /// Actor roles, every field resolved.
    pub actors: Vec<gltf::ActorRole>,
    /// Drone roles, every field resolved.
    pub drones: Vec<gltf::DroneRole>,
    /// Whether a `height_map` was given (written inline) or generated.
    pub height_map: bool,
    /// How many of the world's set meshes come from the scene (the rest were inline).
    pub scene_meshes: usize,
    /// Per world actor, whether it is one of the scene's roles (`actors`
    /// in order; the others came from their own files or inline blocks).
    pub scene_actors: Vec<bool>,
    /// Per world drone, whether it is a scene camera (`drones` in order;
    /// the others are native blocks).
    pub scene_drones: Vec<bool>,
}
