//! The native scenario schema, version 1 (`format: vp4d-scenario`): the
//! serde types a native file's text is made of, the `planner:` block
//! included.
//!
//! The same structure is read from YAML, JSON and TOML;
//! `examples/scenarios/FORMAT.md` documents every field. Unknown keys are
//! errors, so typos never pass silently.
//!
//! Apart from `native.rs` (the conversion to and from a [`super::Scenario`])
//! because the scenario type holds two of these types (the planner block
//! and, in it, the formation camera) while the conversion needs the
//! scenario type: in one file, the two were an import circle. Nothing here
//! uses another scenario file but `gltf.rs` (for [`FacesMode`]). The planner
//! block lives here rather than beside the scenario because a
//! [`ScenarioFile`] holds one too and its camera is a [`CameraFile`].

use glam::DVec2;
use serde::{Deserialize, Serialize};

use super::gltf::FacesMode;
use crate::error::{Error, Result};
use crate::world::{Camera, GeoOrigin, LatticeSpec, MotionModel, StartHeading, check};

/// The value of the `format` key that marks a native scenario file.
pub const FORMAT_TAG: &str = "vp4d-scenario";
/// The schema version this build writes and reads.
pub const SCHEMA_VERSION: u32 = 1;

/// Top level of a native scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Always `vp4d-scenario`.
    pub format: String,
    /// Schema version, currently 1.
    pub version: u32,
    /// Display name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Conventions profile.
    #[serde(default)]
    pub profile: ProfileFile,
    /// Horizon and step (required without a scene file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<TimeFile>,
    /// The static set as a height map (required without a scene file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height_map: Option<HeightMapFile>,
    /// Set meshes: a glTF scene file and/or inline meshes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub set: Option<SetFile>,
    /// LatticeSpec conventions.
    #[serde(default)]
    pub lattice: LatticeFile,
    /// Default render scale in (0, 1]; 1 when absent (0.1 with a scene file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub render_scale: Option<f64>,
    /// The actors (required without a scene file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actors: Option<Vec<ActorFile>>,
    /// The drones (required without a scene file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drones: Option<Vec<DroneFile>>,
    /// Planner settings carried with the scenario.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planner: Option<PlannerSpec>,
    /// Where the local frame lies on the Earth (for geo-referenced exports).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geo: Option<GeoFile>,
}

/// `geo`: the WGS84 position of the local origin and the compass bearing
/// of +y ([`GeoOrigin`] states the conventions).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeoFile {
    /// Degrees north, within [-90, 90].
    pub latitude: f64,
    /// Degrees east, within [-180, 180].
    pub longitude: f64,
    /// Height of the ground plane z = 0 above the WGS84 ellipsoid, metres
    /// (default 0).
    #[serde(default)]
    pub altitude: f64,
    /// Compass bearing of +y, degrees clockwise from true north (default 0:
    /// x = east, y = north).
    #[serde(default)]
    pub heading: f64,
}

impl From<GeoFile> for GeoOrigin {
    fn from(g: GeoFile) -> Self {
        GeoOrigin { latitude: g.latitude, longitude: g.longitude, altitude: g.altitude, heading: g.heading }
    }
}

impl From<GeoOrigin> for GeoFile {
    fn from(g: GeoOrigin) -> Self {
        GeoFile { latitude: g.latitude, longitude: g.longitude, altitude: g.altitude, heading: g.heading }
    }
}

/// `set`: a glTF scene and/or inline static meshes.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SetFile {
    /// A `.gltf` or `.glb` file, relative to the scenario file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// Cell side of the generated planning grid (no `height_map`), metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cell_size: Option<f64>,
    /// Margin of the generated planning grid around the scene, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin: Option<f64>,
    /// Static meshes given inline, world frame.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub meshes: Vec<MeshFile>,
}

/// `set.meshes[i]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshFile {
    /// Display name (default `mesh<i>`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// `[x, y, z]` per vertex, world frame.
    #[serde(serialize_with = "flow_rows")]
    pub vertices: Vec<[f64; 3]>,
    /// Vertex indices per triangle (two-sided).
    #[serde(serialize_with = "flow_rows")]
    pub triangles: Vec<[u32; 3]>,
}

/// `profile`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ProfileFile {
    /// vp4d conventions.
    #[default]
    Native,
    /// Reproduce the GreedyPerspectives reference code.
    GreedyPerspectives,
}

/// `time`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeFile {
    /// Number of steps (with a scene file: default from its animations).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub horizon: Option<usize>,
    /// Seconds per step (with a scene file: default 0.5 or its extras).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<f64>,
    /// Scene time of step 0, seconds (scene files only; default the first keyframe).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<f64>,
}

/// Axis order of a height grid in a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Layout {
    /// `grid[i][j]` is cell (x = i, y = j) (the GreedyPerspectives `.npy` layout).
    #[default]
    Xy,
    /// `grid[r][c]` is cell (x = c, y = r): rows run along y, as in an image.
    Yx,
}

/// `height_map`: exactly one of `heights`, `npy`, `csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeightMapFile {
    /// Cell side in metres.
    pub cell_size: f64,
    /// World position of the corner of cell (0, 0).
    #[serde(default, serialize_with = "flow")]
    pub origin: [f64; 2],
    /// Axis order of the grid.
    #[serde(default)]
    pub layout: Layout,
    /// Factor from the stored values to metres (e.g. `cell_size` for grids
    /// stored in cells, like the GreedyPerspectives maps).
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub height_scale: f64,
    /// Inline grid.
    #[serde(default, skip_serializing_if = "Option::is_none", serialize_with = "flow_rows_opt")]
    pub heights: Option<Vec<Vec<f64>>>,
    /// Path of a 2-D `.npy` file, relative to the scenario file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub npy: Option<String>,
    /// Path of a CSV file of numbers, relative to the scenario file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub csv: Option<String>,
}

// Short rows are written in YAML flow style (`[1.0, 2.0]`) to keep files
// readable; the wrapper is transparent to JSON and TOML.
fn flow<T: Serialize, S: serde::Serializer>(v: &T, s: S) -> std::result::Result<S::Ok, S::Error> {
    serde_saphyr::FlowSeq(v).serialize(s)
}

fn flow_opt<T: Serialize, S: serde::Serializer>(v: &Option<T>, s: S) -> std::result::Result<S::Ok, S::Error> {
    match v {
        Some(v) => serde_saphyr::FlowSeq(v).serialize(s),
        None => s.serialize_none(),
    }
}

fn flow_rows<T: Serialize, S: serde::Serializer>(rows: &[T], s: S) -> std::result::Result<S::Ok, S::Error> {
    s.collect_seq(rows.iter().map(serde_saphyr::FlowSeq))
}

fn flow_rows_opt<T: Serialize, S: serde::Serializer>(
    rows: &Option<Vec<T>>,
    s: S,
) -> std::result::Result<S::Ok, S::Error> {
    match rows {
        Some(rows) => flow_rows(rows, s),
        None => s.serialize_none(),
    }
}

fn one() -> f64 {
    1.0
}

fn is_one(v: &f64) -> bool {
    *v == 1.0
}

/// `lattice`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LatticeFile {
    /// Number of headings.
    pub headings: u32,
    /// Yaw of heading 0, radians.
    pub heading_zero_yaw: f64,
    /// `nearest` or `truncate`.
    pub start_heading: StartHeadingFile,
    /// `dynamic` (the default), `limits` or `one_cell`.
    pub motion: MotionFile,
}

impl Default for LatticeFile {
    fn default() -> Self {
        Self::from(LatticeSpec::default())
    }
}

/// `lattice.start_heading`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StartHeadingFile {
    /// Nearest heading.
    #[default]
    Nearest,
    /// Truncate towards zero.
    Truncate,
}

/// `lattice.motion`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MotionFile {
    /// Motion primitives within every limit (velocity in the state).
    #[default]
    Dynamic,
    /// From the drones' speed and yaw-rate limits.
    Limits,
    /// One cell and one heading step per time step.
    OneCell,
}

/// `actors[i]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActorFile {
    /// Display name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// A `.gltf` or `.glb` file the actor comes from (its own, not the
    /// set's), relative to the scenario file: a character placed in the
    /// scenario by `trajectory`, its clip played from `time_offset`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// The scene node this actor is (in `file`, else in `set.file`; in
    /// `file` it may be left out when the file has one skinned mesh node,
    /// or one mesh node).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub node: Option<String>,
    /// With `file`: the clip's time at step 0, seconds (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_offset: Option<f64>,
    /// With `file`: play the clip over and over (its first to last keyframe).
    #[serde(default, rename = "loop", skip_serializing_if = "is_default")]
    pub looped: bool,
    /// How a scene node's mesh becomes faces (with `node`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub faces: Option<FacesMode>,
    /// Geometry (without `node`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<ShapeFile>,
    /// `[x, y, yaw]` per step (without `node`; derived from `placements` when absent).
    #[serde(default, skip_serializing_if = "Option::is_none", serialize_with = "flow_rows_opt")]
    pub trajectory: Option<Vec<[f64; 3]>>,
    /// Rigid placements per step: `[x, y, z, qx, qy, qz, qw]` or the 3 x 4
    /// matrix row by row `[r00, r01, r02, x, r10, r11, r12, y, r20, r21, r22, z]`.
    #[serde(default, skip_serializing_if = "Option::is_none", serialize_with = "flow_rows_opt")]
    pub placements: Option<Vec<Vec<f64>>>,
    /// What to do when the trajectory is shorter than the horizon.
    #[serde(default, skip_serializing_if = "is_default")]
    pub extend: ExtendFile,
    /// Radius drones keep clear of, metres.
    #[serde(default, skip_serializing_if = "is_default")]
    pub safety_radius: f64,
}

fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
}

/// `actors[i].extend`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ExtendFile {
    /// The trajectory must have one pose per step.
    #[default]
    Exact,
    /// Hold the last pose.
    HoldLast,
}

/// `actors[i].shape`, tagged by `type`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeFile {
    /// Rectangular box.
    Box {
        /// Along local x (forward), metres.
        length: f64,
        /// Along local y (left), metres.
        width: f64,
        /// Metres.
        height: f64,
        /// `sides` (6 faces), `triangles` (12) or `greedy_perspectives` (the
        /// reference's 12 triangles).
        #[serde(default)]
        faces: BoxFacesFile,
    },
    /// Regular polygonal cylinder.
    Cylinder {
        /// Number of sides.
        sides: u32,
        /// Circumradius, metres.
        radius: f64,
        /// Metres.
        height: f64,
    },
    /// Triangle mesh, local frame.
    Mesh {
        /// `[x, y, z]` per vertex.
        #[serde(serialize_with = "flow_rows")]
        vertices: Vec<[f64; 3]>,
        /// Vertex indices per triangle.
        #[serde(serialize_with = "flow_rows")]
        triangles: Vec<[u32; 3]>,
        /// Triangle indices per face; one face per triangle when absent.
        #[serde(default, skip_serializing_if = "Option::is_none", serialize_with = "flow_rows_opt")]
        faces: Option<Vec<Vec<u32>>>,
    },
    /// Triangle mesh deformed per step (a skinned or morphing character as
    /// loaded, written out whole): one vertex list per trajectory pose,
    /// local frame.
    DeformingMesh {
        /// Per step, `[x, y, z]` per vertex.
        frames: Vec<Vec<[f64; 3]>>,
        /// Vertex indices per triangle.
        #[serde(serialize_with = "flow_rows")]
        triangles: Vec<[u32; 3]>,
        /// Triangle indices per face.
        #[serde(serialize_with = "flow_rows")]
        faces: Vec<Vec<u32>>,
        /// One name per face (body parts), or none.
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        face_names: Vec<String>,
    },
}

/// `shape.faces` of a box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoxFacesFile {
    /// One face per side.
    #[default]
    Sides,
    /// One face per triangle.
    Triangles,
    /// The GreedyPerspectives reference's 12 triangles, one face each.
    GreedyPerspectives,
}

/// `drones[i]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DroneFile {
    /// Display name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// `[x, y, z, yaw]` at t = 0 (from the camera node with a scene file).
    #[serde(default, skip_serializing_if = "Option::is_none", serialize_with = "flow_opt")]
    pub start: Option<[f64; 4]>,
    /// The camera: its intrinsics, or the name of a scene camera node.
    pub camera: CameraRef,
    /// Image `[width, height]` of a scene camera, pixels.
    #[serde(default, skip_serializing_if = "Option::is_none", serialize_with = "flow_opt")]
    pub image: Option<[u32; 2]>,
    /// Motion limits (defaults with a scene camera).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<LimitsFile>,
    /// Metres (default 0; 0.5 with a scene camera).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safety_radius: Option<f64>,
}

/// `drones[i].camera`: a block of intrinsics, or a scene camera node's name.
#[derive(Debug, Clone, PartialEq)]
pub enum CameraRef {
    /// The camera node of that name in the scene file.
    Node(String),
    /// Intrinsics and mount tilt.
    Intrinsics(CameraFile),
}

impl Serialize for CameraRef {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            CameraRef::Node(n) => s.serialize_str(n),
            CameraRef::Intrinsics(c) => c.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for CameraRef {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = CameraRef;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a camera block (focal_px, width, height, tilt) or the name of a scene camera node")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> std::result::Result<CameraRef, E> {
                Ok(CameraRef::Node(v.to_string()))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> std::result::Result<CameraRef, A::Error> {
                CameraFile::deserialize(serde::de::value::MapAccessDeserializer::new(map)).map(CameraRef::Intrinsics)
            }
        }
        d.deserialize_any(V)
    }
}

/// `drones[i].camera`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraFile {
    /// Focal length, pixels.
    pub focal_px: f64,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// `[cx, cy]` pixels; the image centre when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub principal_point: Option<[f64; 2]>,
    /// Mount tilt from straight down, radians.
    pub tilt: f64,
}

/// `drones[i].limits`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsFile {
    /// m/s.
    pub max_speed: f64,
    /// rad/s.
    pub max_yaw_rate: f64,
    /// m/s^2; absent: [`crate::world::DEFAULT_MAX_ACCELERATION`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_acceleration: Option<f64>,
    /// rad/s^2; absent: [`crate::world::DEFAULT_MAX_YAW_ACCELERATION`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_yaw_acceleration: Option<f64>,
}

impl From<LatticeSpec> for LatticeFile {
    fn from(l: LatticeSpec) -> Self {
        LatticeFile {
            headings: l.headings,
            heading_zero_yaw: l.heading_zero_yaw,
            start_heading: match l.start_heading {
                StartHeading::Nearest => StartHeadingFile::Nearest,
                StartHeading::Truncate => StartHeadingFile::Truncate,
            },
            motion: match l.motion {
                MotionModel::Dynamic => MotionFile::Dynamic,
                MotionModel::Limits => MotionFile::Limits,
                MotionModel::OneCell => MotionFile::OneCell,
            },
        }
    }
}

impl From<LatticeFile> for LatticeSpec {
    fn from(l: LatticeFile) -> Self {
        LatticeSpec {
            headings: l.headings,
            heading_zero_yaw: l.heading_zero_yaw,
            start_heading: match l.start_heading {
                StartHeadingFile::Nearest => StartHeading::Nearest,
                StartHeadingFile::Truncate => StartHeading::Truncate,
            },
            motion: match l.motion {
                MotionFile::Dynamic => MotionModel::Dynamic,
                MotionFile::Limits => MotionModel::Limits,
                MotionFile::OneCell => MotionModel::OneCell,
            },
        }
    }
}

impl CameraFile {
    /// The camera this block describes (not yet validated).
    pub fn to_camera(&self) -> Camera {
        let mut c = Camera::new(self.focal_px, self.width, self.height, self.tilt);
        if let Some([x, y]) = self.principal_point {
            c.principal_point = DVec2::new(x, y);
        }
        c
    }

    /// The block for a camera; the principal point is written only when off-centre.
    pub fn from_camera(c: &Camera) -> Self {
        let centred = Camera::new(c.focal_px, c.width, c.height, c.tilt).principal_point == c.principal_point;
        CameraFile {
            focal_px: c.focal_px,
            width: c.width,
            height: c.height,
            principal_point: (!centred).then_some([c.principal_point.x, c.principal_point.y]),
            tilt: c.tilt,
        }
    }
}

/// Planner settings carried by a scenario file (`planner:` block).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerSpec {
    /// Which planner the file asks for.
    pub method: PlannerMethod,
    /// Planning rounds; more than 1 is round-robin re-planning.
    #[serde(default = "default_iterations")]
    pub iterations: u32,
    /// Whether drones avoid each other.
    #[serde(default = "default_true")]
    pub inter_robot_constraints: bool,
    /// Orientations tried by the formation planner.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation_resolution: Option<u32>,
    /// Formation baseline settings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub formation: Option<FormationSpec>,
}

fn default_iterations() -> u32 {
    1
}

fn default_true() -> bool {
    true
}

/// Planner kinds named in scenario files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlannerMethod {
    /// Sequential greedy planning (thesis Algorithm 2).
    Sequential,
    /// Actor-formation baseline (thesis 3.9.1).
    Formation,
    /// The joint optimum. Read and written, but not planned: planning it
    /// is an `Unsupported` error (`vp4d::setup::planner_kind`).
    Optimal,
    /// The myopic baseline: each drone takes the best next step only
    /// (planner `myopic`).
    Myopic,
}

/// The formation baseline's settings (thesis 3.9.1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FormationSpec {
    /// Flight altitude, metres.
    pub altitude: f64,
    /// Drones assigned to each actor.
    pub drones_per_actor: u32,
    /// Formation radius around the actor, metres.
    pub radius: f64,
    /// Camera of the formation drones.
    pub camera: CameraFile,
}

impl PlannerSpec {
    pub(super) fn validate(&self) -> Result<()> {
        if self.iterations == 0 {
            return Err(Error::invalid("iterations", 0, "must be >= 1"));
        }
        if self.orientation_resolution == Some(0) {
            return Err(Error::invalid("orientation_resolution", 0, "must be >= 1"));
        }
        if let Some(f) = &self.formation {
            check::positive("formation.altitude", f.altitude)?;
            check::positive("formation.radius", f.radius)?;
            if f.drones_per_actor == 0 {
                return Err(Error::invalid("formation.drones_per_actor", 0, "must be >= 1"));
            }
            f.camera.to_camera().validate().map_err(|e| e.at("formation.camera"))?;
        }
        Ok(())
    }
}
