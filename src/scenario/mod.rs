//! Scenario files: a [`World`](crate::world::World) plus the planner settings that travel with it.
//!
//! Two families are read, detected from the content:
//! - **native** files (`format: vp4d-scenario`, schema [`native`], in YAML,
//!   JSON or TOML), documented in `examples/scenarios/FORMAT.md`;
//! - **GreedyPerspectives** files (`planner:` at the top, the reference
//!   implementation's `seq.yaml`/`nocol.yaml`/`rr.yaml`/`form.yaml`), imported
//!   by [`gp`] with every convention of the reference reproduced.
//!
//! - **glTF 2.0 scenes** (`.gltf`, `.glb`, by extension), read by [`gltf`]
//!   alone (default roles) or named by a native file (`set: {file: ...}`).
//!
//! Any of them can be written back as a native file ([`Scenario::to_native`]);
//! a scenario from a scene file names the file and its roles.
//!
//! This file is the façade and the dispatch: the types live in `loaded.rs`
//! (the scenario) and `schema.rs` (the native file and its planner block),
//! so that the format modules, which build and read those types, never
//! import the file that imports them.

pub mod gltf;
pub mod gp;
pub(crate) mod grid;
mod loaded;
pub mod native;
mod schema;
mod text;

pub use loaded::{Scenario, SourceKind};
pub use schema::{FormationSpec, PlannerMethod, PlannerSpec};
pub use text::Format;

use std::path::Path;

use serde::Deserialize;

use crate::error::{Error, Result};

#[derive(Deserialize)]
struct Probe {
    format: Option<serde::de::IgnoredAny>,
    planner: Option<serde::de::IgnoredAny>,
}

impl Scenario {
    /// Loads a native or GreedyPerspectives file, or a glTF scene (`.gltf`,
    /// `.glb`) with the default roles; the format comes from the extension
    /// (`.yaml`, `.yml`, `.json`, `.toml`; anything else is read as YAML, of
    /// which JSON is a subset). Errors name the file.
    pub fn load(path: impl AsRef<Path>) -> Result<Scenario> {
        let path = path.as_ref();
        if gltf::is_scene_path(path) {
            return Self::from_scene(path);
        }
        let text = crate::budget::read_text(path)?;
        let format = Format::from_path(path).unwrap_or(Format::Yaml);
        let base = path.parent().unwrap_or(Path::new("."));
        Self::from_text_named(&text, format, base, name_of(path)).map_err(|e| e.in_file(path))
    }

    /// A glTF scene alone as a scenario: the default roles, time, grid and
    /// drone limits of `examples/scenarios/FORMAT.md`.
    pub fn from_scene(path: &Path) -> Result<Scenario> {
        let file_name = path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default();
        let file = native::ScenarioFile {
            format: native::FORMAT_TAG.into(),
            version: native::SCHEMA_VERSION,
            name: Some(name_of(path)),
            profile: native::ProfileFile::Native,
            time: None,
            height_map: None,
            set: Some(native::SetFile { file: Some(file_name), ..native::SetFile::default() }),
            lattice: native::LatticeFile::default(),
            render_scale: None,
            actors: None,
            drones: None,
            planner: None,
            geo: None,
        };
        file.into_scenario(path.parent().unwrap_or(Path::new("."))).map_err(|e| e.in_file(path))
    }

    /// Loads a scenario from text; relative file references (height maps)
    /// resolve against `base_dir`.
    pub fn from_text(text: &str, format: Format, base_dir: &Path) -> Result<Scenario> {
        Self::from_text_named(text, format, base_dir, String::from("scenario"))
    }

    fn from_text_named(text: &str, format: Format, base_dir: &Path, name: String) -> Result<Scenario> {
        match detect(text, format)? {
            SourceKind::Native => {
                let file: native::ScenarioFile = text::from_text(text, format)?;
                let named = file.name.is_some();
                let mut s = file.into_scenario(base_dir)?;
                if !named {
                    s.world = s.world.renamed(name);
                }
                Ok(s)
            }
            SourceKind::GreedyPerspectives => gp::from_text(text, format, base_dir, name),
        }
    }

    /// The scenario as a native file in `format`, height map inline.
    /// A scenario from a scene file names it as it was loaded (relative to
    /// the working folder or absolute); [`Scenario::save_native`] writes it
    /// relative to the written file.
    pub fn to_native(&self, format: Format) -> Result<String> {
        text::to_text(&native::ScenarioFile::from_scenario(self), format)
    }

    /// Writes the scenario as a native file, format from the extension.
    pub fn save_native(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let format = Format::from_path(path).ok_or_else(|| {
            Error::unsupported("", "cannot tell the output format: use a .yaml, .yml, .json or .toml extension")
                .in_file(path)
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let text = text::to_text(&native::ScenarioFile::from_scenario_at(self, Some(dir)), format)?;
        std::fs::write(path, text).map_err(|e| Error::io(path, e))
    }
}

/// Which family a text belongs to, without building anything.
pub fn detect(text: &str, format: Format) -> Result<SourceKind> {
    // The probe's type name must not leak into messages: say what a user wrote wrong.
    let probe: Probe = text::from_text(text, format).map_err(|e| {
        let m = e.message().replace("struct Probe", "a mapping of scenario keys");
        e.with_message(m)
    })?;
    match (probe.format.is_some(), probe.planner.is_some()) {
        (true, _) => Ok(SourceKind::Native),
        (false, true) => Ok(SourceKind::GreedyPerspectives),
        (false, false) => Err(Error::parse(
            "",
            format!(
                "not a scenario: a native file starts with `format: {}`, a GreedyPerspectives file with `planner:`",
                native::FORMAT_TAG
            ),
        )),
    }
}

/// `split/seq` for `.../split/seq.yaml`: the folder tells GreedyPerspectives
/// experiments apart, whose files all share four names.
fn name_of(path: &Path) -> String {
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "scenario".into());
    match path.parent().and_then(Path::file_name) {
        Some(dir) => format!("{}/{stem}", dir.to_string_lossy()),
        None => stem,
    }
}

/// Convenience for [`Scenario::load`].
pub fn load(path: impl AsRef<Path>) -> Result<Scenario> {
    Scenario::load(path)
}
