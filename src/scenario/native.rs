//! The native scenario schema, version 1 (`format: vp4d-scenario`).
//!
//! The same structure is read from YAML, JSON and TOML; `docs/scenario-format.md`
//! documents every field. Unknown keys are errors, so typos never pass silently.

use std::path::{Path, PathBuf};

use glam::{DAffine3, DMat3, DQuat, DVec2, DVec3};
use serde::{Deserialize, Serialize};

use super::gltf;
pub use super::gltf::FacesMode;
use super::grid::{self, Grid};
use super::{PlannerSpec, Scenario};
use crate::error::{Error, ErrorKind, Result};
use crate::world::{
    ActorShape, ActorSpec, BoxFaces, Camera, Drone, DronePose, GeoOrigin, HeightMap, Lattice, MotionLimits,
    MotionModel, Pose2, Profile, SetMesh, StartHeading, TimeGrid, TrajectoryExtend, World, check, placement_pose,
};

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
    /// Lattice conventions.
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
    /// `limits` or `one_cell`.
    pub motion: MotionFile,
}

impl Default for LatticeFile {
    fn default() -> Self {
        Self::from(Lattice::default())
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
    /// From the drones' limits.
    #[default]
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
    /// The scene node this actor is (with `set.file`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub node: Option<String>,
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
}

impl LimitsFile {
    fn to_limits(self) -> MotionLimits {
        let l = MotionLimits::new(self.max_speed, self.max_yaw_rate);
        self.max_acceleration.map_or(l, |a| l.with_acceleration(a))
    }
}

impl From<Lattice> for LatticeFile {
    fn from(l: Lattice) -> Self {
        LatticeFile {
            headings: l.headings,
            heading_zero_yaw: l.heading_zero_yaw,
            start_heading: match l.start_heading {
                StartHeading::Nearest => StartHeadingFile::Nearest,
                StartHeading::Truncate => StartHeadingFile::Truncate,
            },
            motion: match l.motion {
                MotionModel::Limits => MotionFile::Limits,
                MotionModel::OneCell => MotionFile::OneCell,
            },
        }
    }
}

impl From<LatticeFile> for Lattice {
    fn from(l: LatticeFile) -> Self {
        Lattice {
            headings: l.headings,
            heading_zero_yaw: l.heading_zero_yaw,
            start_heading: match l.start_heading {
                StartHeadingFile::Nearest => StartHeading::Nearest,
                StartHeadingFile::Truncate => StartHeading::Truncate,
            },
            motion: match l.motion {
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

fn missing(field: &str, key: &str) -> Error {
    Error::parse(field, format!("missing field `{key}`"))
}

fn placement_of(field: &str, v: &[f64]) -> Result<DAffine3> {
    for (c, x) in v.iter().enumerate() {
        check::finite(&format!("{field}[{c}]"), *x)?;
    }
    match v.len() {
        7 => {
            let q = DQuat::from_xyzw(v[3], v[4], v[5], v[6]);
            if (q.length() - 1.0).abs() > 1e-6 {
                return Err(Error::invalid(field, format!("{v:?}"), "the quaternion must have unit length"));
            }
            Ok(DAffine3::from_rotation_translation(q, DVec3::new(v[0], v[1], v[2])))
        }
        12 => Ok(DAffine3::from_mat3_translation(
            DMat3::from_cols(DVec3::new(v[0], v[4], v[8]), DVec3::new(v[1], v[5], v[9]), DVec3::new(v[2], v[6], v[10])),
            DVec3::new(v[3], v[7], v[11]),
        )),
        n => Err(Error::invalid(
            field,
            format!("{n} numbers"),
            "expected [x, y, z, qx, qy, qz, qw] or a 3 x 4 matrix row by row (12 numbers)",
        )),
    }
}

fn placement_row(m: &DAffine3) -> Vec<f64> {
    let r = m.matrix3;
    let t = m.translation;
    vec![
        r.x_axis.x, r.y_axis.x, r.z_axis.x, t.x, r.x_axis.y, r.y_axis.y, r.z_axis.y, t.y, r.x_axis.z, r.y_axis.z,
        r.z_axis.z, t.z,
    ]
}

impl ScenarioFile {
    /// Builds the scenario; relative grid and scene paths resolve against `base_dir`.
    pub fn into_scenario(self, base_dir: &Path) -> Result<Scenario> {
        if self.format != FORMAT_TAG {
            return Err(Error::invalid("format", &self.format, format!("must be `{FORMAT_TAG}`")));
        }
        if self.version != SCHEMA_VERSION {
            return Err(Error::unsupported(
                "version",
                format!(
                    "schema version {} is not supported by vp4d {} (it reads version {SCHEMA_VERSION})",
                    self.version,
                    crate::VERSION
                ),
            ));
        }
        // Nothing below depends on the origin, so its error comes first
        // rather than after a long world build.
        let geo = self.geo.map(GeoOrigin::from);
        if let Some(g) = &geo {
            g.validate()?;
        }
        let set = self.set.clone().unwrap_or_default();
        let inline: Vec<SetMesh> = set
            .meshes
            .iter()
            .enumerate()
            .map(|(m, f)| {
                SetMesh::new(
                    f.name.clone().unwrap_or_else(|| format!("mesh{m}")),
                    f.vertices.iter().map(|&v| DVec3::from_array(v)).collect(),
                    f.triangles.clone(),
                )
            })
            .collect();
        if let Some(file) = &set.file {
            return self.into_scene_scenario(base_dir, file, &set, inline, geo);
        }
        if let Some(k) = ["cell_size", "margin"]
            .into_iter()
            .zip([set.cell_size, set.margin])
            .find_map(|(k, v)| v.is_some().then_some(k))
        {
            return Err(Error::invalid(format!("set.{k}"), "given", "only applies with `set.file` (a scene file)"));
        }
        let time = self.time.ok_or_else(|| missing("", "time"))?;
        let horizon = time.horizon.ok_or_else(|| missing("time", "horizon"))?;
        let step = time.step.ok_or_else(|| missing("time", "step"))?;
        if time.start.is_some() {
            return Err(Error::invalid("time.start", "given", "only applies with `set.file` (a scene file)"));
        }
        let map = self.height_map.as_ref().ok_or_else(|| missing("", "height_map"))?.load(base_dir)?;
        let actors = self.actors.ok_or_else(|| missing("", "actors"))?;
        let drones = self.drones.ok_or_else(|| missing("", "drones"))?;
        let mut b = World::builder(map, TimeGrid { horizon, step })
            .name(self.name.unwrap_or_else(|| "scenario".into()))
            .profile(match self.profile {
                ProfileFile::Native => Profile::Native,
                ProfileFile::GreedyPerspectives => Profile::GreedyPerspectives,
            })
            .lattice(self.lattice.into())
            .render_scale(self.render_scale.unwrap_or(1.0));
        for m in inline {
            b = b.mesh(m);
        }
        for (i, a) in actors.into_iter().enumerate() {
            let field = format!("actors[{i}]");
            for (key, given) in [("node", a.node.is_some()), ("faces", a.faces.is_some())] {
                if given {
                    return Err(Error::invalid(
                        format!("{field}.{key}"),
                        "given",
                        "names a scene node: needs `set.file`",
                    ));
                }
            }
            let shape = a.shape.ok_or_else(|| missing(&field, "shape"))?;
            let placements = match &a.placements {
                None => None,
                Some(rows) => Some(
                    rows.iter()
                        .enumerate()
                        .map(|(k, r)| placement_of(&format!("{field}.placements[{k}]"), r))
                        .collect::<Result<Vec<_>>>()?,
                ),
            };
            let trajectory = match (a.trajectory, &placements) {
                (Some(t), _) => t.iter().map(|&[x, y, yaw]| Pose2::new(x, y, yaw)).collect(),
                (None, Some(p)) => p.iter().map(placement_pose).collect(),
                (None, None) => return Err(missing(&field, "trajectory")),
            };
            b = b.actor(ActorSpec {
                name: a.name,
                shape: shape.into_shape(),
                trajectory,
                extend: match a.extend {
                    ExtendFile::Exact => TrajectoryExtend::Exact,
                    ExtendFile::HoldLast => TrajectoryExtend::HoldLast,
                },
                safety_radius: a.safety_radius,
                placements,
            });
        }
        for (i, d) in drones.into_iter().enumerate() {
            let field = format!("drones[{i}]");
            let CameraRef::Intrinsics(camera) = d.camera else {
                return Err(Error::invalid(
                    format!("{field}.camera"),
                    "a node name",
                    "names a scene camera: needs `set.file`",
                ));
            };
            if d.image.is_some() {
                return Err(Error::invalid(format!("{field}.image"), "given", "only applies to a scene camera"));
            }
            let [x, y, z, yaw] = d.start.ok_or_else(|| missing(&field, "start"))?;
            let limits = d.limits.ok_or_else(|| missing(&field, "limits"))?;
            b = b.drone(Drone {
                name: d.name.unwrap_or_default(),
                start: DronePose::new(x, y, z, yaw),
                camera: camera.to_camera(),
                limits: limits.to_limits(),
                safety_radius: d.safety_radius.unwrap_or(0.0),
            });
        }
        let world = b.build()?;
        if let Some(p) = &self.planner {
            p.validate().map_err(|e| e.at("planner"))?;
        }
        Ok(Scenario { world, planner: self.planner, source: None, geo })
    }

    fn into_scene_scenario(
        self,
        base_dir: &Path,
        file: &str,
        set: &SetFile,
        inline: Vec<SetMesh>,
        geo: Option<GeoOrigin>,
    ) -> Result<Scenario> {
        let path = base_dir.join(file);
        let scene = gltf::Scene::load(&path)?;
        let time = self.time.unwrap_or_default();
        let actors = match &self.actors {
            None => None,
            Some(list) => Some(
                list.iter()
                    .enumerate()
                    .map(|(i, a)| {
                        let field = format!("actors[{i}]");
                        for (key, given) in [
                            ("shape", a.shape.is_some()),
                            ("trajectory", a.trajectory.is_some()),
                            ("placements", a.placements.is_some()),
                            ("extend", a.extend != ExtendFile::Exact),
                        ] {
                            if given {
                                return Err(Error::invalid(
                                    format!("{field}.{key}"),
                                    "given",
                                    "a scene actor's geometry and motion come from its node",
                                ));
                            }
                        }
                        let node = a.node.clone().ok_or_else(|| missing(&field, "node"))?;
                        check::non_negative(&format!("{field}.safety_radius"), a.safety_radius)?;
                        Ok(gltf::ActorRole {
                            name: a.name.clone(),
                            node,
                            faces: a.faces,
                            safety_radius: a.safety_radius,
                        })
                    })
                    .collect::<Result<Vec<_>>>()?,
            ),
        };
        let drones = match &self.drones {
            None => None,
            Some(list) => Some(
                list.iter()
                    .enumerate()
                    .map(|(i, d)| {
                        let field = format!("drones[{i}]");
                        let CameraRef::Node(camera) = &d.camera else {
                            return Err(Error::invalid(
                                format!("{field}.camera"),
                                "a camera block",
                                "with `set.file`, a drone names a scene camera node",
                            ));
                        };
                        if d.start.is_some() {
                            return Err(Error::invalid(
                                format!("{field}.start"),
                                "given",
                                "comes from the camera node",
                            ));
                        }
                        Ok(gltf::DroneRole {
                            name: d.name.clone(),
                            camera: camera.clone(),
                            image: d.image,
                            limits: d.limits.map(LimitsFile::to_limits).unwrap_or(gltf::DEFAULT_LIMITS),
                            safety_radius: d.safety_radius.unwrap_or(gltf::DEFAULT_DRONE_SAFETY_RADIUS),
                        })
                    })
                    .collect::<Result<Vec<_>>>()?,
            ),
        };
        let opts = gltf::SceneOptions { step: time.step, horizon: time.horizon, start: time.start, actors, drones };
        let sw = scene.build(&opts).map_err(|e| if e.file().is_some() { e } else { e.in_file(&path) })?;
        let map = match &self.height_map {
            Some(h) => h.load(base_dir)?,
            None => {
                let cell = match set.cell_size.or(sw.extras_cell_size) {
                    Some(c) => check::positive("set.cell_size", c)?,
                    None => gltf::DEFAULT_CELL_SIZE,
                };
                let margin = check::non_negative("set.margin", set.margin.unwrap_or(gltf::DEFAULT_MARGIN))?;
                let (lo, hi) = sw.ground;
                let lo = lo - DVec2::splat(margin);
                let hi = hi + DVec2::splat(margin);
                let side = |a: f64, b: f64| (((b - a) / cell).ceil().max(1.0)) as usize;
                let (nx, ny) = (side(lo.x, hi.x), side(lo.y, hi.y));
                if nx > crate::world::MAX_MAP_SIDE || ny > crate::world::MAX_MAP_SIDE {
                    return Err(Error::invalid(
                        "set.cell_size",
                        cell,
                        format!(
                            "the scene's ground bounds need {nx} x {ny} cells, more than {} a side: raise it",
                            crate::world::MAX_MAP_SIDE
                        ),
                    ));
                }
                // The flat grid (up to 2^28 cells) against the budget before it is made.
                crate::budget::check_one(
                    "making the scene's planning grid",
                    "set.cell_size",
                    format!("{cell} ({nx} x {ny} cells)"),
                    "of heights",
                    (nx * ny) as f64 * 8.0,
                )?;
                HeightMap::new(nx, ny, cell, lo, vec![0.0; nx * ny]).map_err(|e| e.at("set"))?
            }
        };
        if sw.actors.is_empty() {
            return Err(Error::invalid(
                "actors",
                "[]",
                "the scene has no moving mesh node: animate one, give it the extras {\"vp4d\": {\"role\": \"actor\"}}, or name it in a scenario's `actors`",
            )
            .in_file(&path));
        }
        let scene_meshes = sw.meshes.len();
        let mut b = World::builder(map, sw.time)
            .name(self.name.unwrap_or_else(|| "scenario".into()))
            .profile(match self.profile {
                ProfileFile::Native => Profile::Native,
                ProfileFile::GreedyPerspectives => Profile::GreedyPerspectives,
            })
            .lattice(self.lattice.into())
            .render_scale(self.render_scale.unwrap_or(gltf::DEFAULT_RENDER_SCALE));
        for m in sw.meshes.into_iter().chain(inline) {
            b = b.mesh(m);
        }
        for a in sw.actors {
            b = b.actor(a);
        }
        for d in sw.drones {
            b = b.drone(d);
        }
        let world = b.build()?;
        if let Some(p) = &self.planner {
            p.validate().map_err(|e| e.at("planner"))?;
        }
        let source = SceneSource {
            file: path,
            cell_size: set.cell_size,
            margin: set.margin,
            start: sw.start,
            actors: sw.actor_roles,
            drones: sw.drone_roles,
            height_map: self.height_map.is_some(),
            scene_meshes,
        };
        Ok(Scenario { world, planner: self.planner, source: Some(source), geo })
    }

    /// The file for a scenario, with the height map inline (self-contained);
    /// a scenario from a scene file names it (`set.file`, relative to
    /// `out_dir` when given) and its roles, no geometry copied.
    pub fn from_scenario(s: &Scenario) -> Self {
        Self::from_scenario_at(s, None)
    }

    /// [`ScenarioFile::from_scenario`] for a file to be written in `out_dir`.
    pub fn from_scenario_at(s: &Scenario, out_dir: Option<&Path>) -> Self {
        let w = &s.world;
        let m = w.map();
        let heights = (0..m.nx()).map(|i| (0..m.ny()).map(|j| m.height(i, j)).collect()).collect();
        let height_map = HeightMapFile {
            cell_size: m.cell_size(),
            origin: m.origin().to_array(),
            layout: Layout::Xy,
            height_scale: 1.0,
            heights: Some(heights),
            npy: None,
            csv: None,
        };
        let mesh_file = |mesh: &SetMesh| MeshFile {
            name: Some(mesh.name.clone()),
            vertices: mesh.vertices.iter().map(|v| v.to_array()).collect(),
            triangles: mesh.triangles.clone(),
        };
        let profile = match w.profile() {
            Profile::Native => ProfileFile::Native,
            Profile::GreedyPerspectives => ProfileFile::GreedyPerspectives,
        };
        let limits = |l: &MotionLimits| LimitsFile {
            max_speed: l.max_speed,
            max_yaw_rate: l.max_yaw_rate,
            max_acceleration: (l.max_acceleration != crate::world::DEFAULT_MAX_ACCELERATION)
                .then_some(l.max_acceleration),
        };
        if let Some(src) = &s.source {
            let inline: Vec<MeshFile> = w.set().meshes()[src.scene_meshes..].iter().map(mesh_file).collect();
            return ScenarioFile {
                format: FORMAT_TAG.into(),
                version: SCHEMA_VERSION,
                name: Some(w.name().to_string()),
                profile,
                time: Some(TimeFile {
                    horizon: Some(w.time().horizon),
                    step: Some(w.time().step),
                    start: Some(src.start),
                }),
                height_map: src.height_map.then_some(height_map),
                set: Some(SetFile {
                    file: Some(relative_path(&src.file, out_dir)),
                    cell_size: src.cell_size,
                    margin: src.margin,
                    meshes: inline,
                }),
                lattice: w.lattice().into(),
                render_scale: Some(w.render_scale()),
                actors: Some(
                    src.actors
                        .iter()
                        .map(|r| ActorFile {
                            name: r.name.clone(),
                            node: Some(r.node.clone()),
                            faces: r.faces,
                            safety_radius: r.safety_radius,
                            ..ActorFile::default()
                        })
                        .collect(),
                ),
                drones: Some(
                    src.drones
                        .iter()
                        .map(|r| DroneFile {
                            name: r.name.clone(),
                            start: None,
                            camera: CameraRef::Node(r.camera.clone()),
                            image: r.image,
                            limits: Some(limits(&r.limits)),
                            safety_radius: Some(r.safety_radius),
                        })
                        .collect(),
                ),
                planner: s.planner.clone(),
                geo: s.geo.map(GeoFile::from),
            };
        }
        let meshes: Vec<MeshFile> = w.set().meshes().iter().map(mesh_file).collect();
        ScenarioFile {
            format: FORMAT_TAG.into(),
            version: SCHEMA_VERSION,
            name: Some(w.name().to_string()),
            profile,
            time: Some(TimeFile { horizon: Some(w.time().horizon), step: Some(w.time().step), start: None }),
            height_map: Some(height_map),
            set: (!meshes.is_empty()).then(|| SetFile { meshes, ..SetFile::default() }),
            lattice: w.lattice().into(),
            render_scale: Some(w.render_scale()),
            actors: Some(
                w.actors()
                    .iter()
                    .map(|a| ActorFile {
                        name: Some(a.name().to_string()),
                        shape: Some(ShapeFile::from_shape(a.shape())),
                        trajectory: Some(a.trajectory().iter().map(|p| [p.x, p.y, p.yaw]).collect()),
                        placements: a.placements().map(|p| p.iter().map(placement_row).collect()),
                        safety_radius: a.safety_radius(),
                        ..ActorFile::default()
                    })
                    .collect(),
            ),
            drones: Some(
                w.drones()
                    .iter()
                    .map(|d| DroneFile {
                        name: Some(d.name.clone()),
                        start: Some([d.start.x, d.start.y, d.start.z, d.start.yaw]),
                        camera: CameraRef::Intrinsics(CameraFile::from_camera(&d.camera)),
                        image: None,
                        limits: Some(limits(&d.limits)),
                        safety_radius: (d.safety_radius != 0.0).then_some(d.safety_radius),
                    })
                    .collect(),
            ),
            planner: s.planner.clone(),
            geo: s.geo.map(GeoFile::from),
        }
    }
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
}

/// `target` as a path relative to `dir` (both made absolute), with `/`
/// separators; as given when `dir` is `None` or no relative path exists.
fn relative_path(target: &Path, dir: Option<&Path>) -> String {
    let plain = || target.to_string_lossy().replace('\\', "/");
    let Some(dir) = dir else { return plain() };
    let (Ok(t), Ok(d)) = (
        std::path::absolute(target),
        std::path::absolute(if dir.as_os_str().is_empty() { Path::new(".") } else { dir }),
    ) else {
        return plain();
    };
    fn norm(p: &Path) -> Vec<std::path::Component<'_>> {
        let mut out: Vec<std::path::Component<'_>> = Vec::new();
        for c in p.components() {
            match c {
                std::path::Component::CurDir => {}
                std::path::Component::ParentDir if matches!(out.last(), Some(std::path::Component::Normal(_))) => {
                    out.pop();
                }
                other => out.push(other),
            }
        }
        out
    }
    let (t, d) = (norm(&t), norm(&d));
    let common = t.iter().zip(&d).take_while(|(a, b)| a == b).count();
    if common == 0 {
        return plain();
    }
    let mut rel = PathBuf::new();
    for _ in common..d.len() {
        rel.push("..");
    }
    for c in &t[common..] {
        rel.push(c.as_os_str());
    }
    rel.to_string_lossy().replace('\\', "/")
}

impl ShapeFile {
    fn into_shape(self) -> ActorShape {
        match self {
            ShapeFile::Box { length, width, height, faces } => ActorShape::Box {
                length,
                width,
                height,
                faces: match faces {
                    BoxFacesFile::Sides => BoxFaces::Sides,
                    BoxFacesFile::Triangles => BoxFaces::Triangles,
                    BoxFacesFile::GreedyPerspectives => BoxFaces::GreedyPerspectives,
                },
            },
            ShapeFile::Cylinder { sides, radius, height } => ActorShape::Cylinder { sides, radius, height },
            ShapeFile::Mesh { vertices, triangles, faces } => {
                ActorShape::Mesh { vertices: vertices.into_iter().map(DVec3::from_array).collect(), triangles, faces }
            }
        }
    }

    fn from_shape(s: &ActorShape) -> Self {
        match s {
            ActorShape::Box { length, width, height, faces } => ShapeFile::Box {
                length: *length,
                width: *width,
                height: *height,
                faces: match faces {
                    BoxFaces::Sides => BoxFacesFile::Sides,
                    BoxFaces::Triangles => BoxFacesFile::Triangles,
                    BoxFaces::GreedyPerspectives => BoxFacesFile::GreedyPerspectives,
                },
            },
            ActorShape::Cylinder { sides, radius, height } => {
                ShapeFile::Cylinder { sides: *sides, radius: *radius, height: *height }
            }
            ActorShape::Mesh { vertices, triangles, faces } => ShapeFile::Mesh {
                vertices: vertices.iter().map(|v| v.to_array()).collect(),
                triangles: triangles.clone(),
                faces: faces.clone(),
            },
        }
    }
}

impl HeightMapFile {
    /// The height map. Errors about this block name `height_map.*` fields;
    /// errors inside a referenced `.npy` or CSV file name that file and the
    /// cell as the file shows it.
    fn load(&self, base_dir: &Path) -> Result<HeightMap> {
        let here = |e: Error| e.at("height_map");
        let sources = [self.heights.is_some(), self.npy.is_some(), self.csv.is_some()];
        let count = sources.iter().filter(|&&s| s).count();
        if count != 1 {
            return Err(here(Error::invalid(
                "",
                format!("{count} sources"),
                "give exactly one of `heights`, `npy` or `csv`",
            )));
        }
        crate::world::check::positive("height_scale", self.height_scale).map_err(here)?;
        // Missing files are the YAML's fault (the key names them); bad
        // content is the grid file's.
        let from_file = |key: &str, path: &Path, grid: Result<Grid>, csv: bool| -> Result<Grid> {
            let grid = grid.map_err(|e| if e.kind() == ErrorKind::Io { here(e.at(key)) } else { e })?;
            grid.check_heights(csv).map_err(|e| e.in_file(path))?;
            Ok(grid)
        };
        let grid = if let Some(rows) = &self.heights {
            let cols = rows.first().map_or(0, Vec::len);
            if rows.is_empty() || cols == 0 {
                return Err(here(Error::invalid("heights", "[]", "needs at least one row with one value")));
            }
            if let Some((r, row)) = rows.iter().enumerate().find(|(_, row)| row.len() != cols) {
                return Err(here(Error::invalid(
                    format!("heights[{r}]"),
                    format!("{} values", row.len()),
                    format!("expected {cols} like heights[0]"),
                )));
            }
            let grid = Grid { rows: rows.len(), cols, values: rows.concat(), lines: None };
            grid.check_heights(false).map_err(|e| here(e.at("heights")))?;
            grid
        } else if let Some(p) = &self.npy {
            let path = base_dir.join(p);
            from_file("npy", &path, grid::read_npy(&path), false)?
        } else {
            let path = base_dir.join(self.csv.as_ref().expect("one source"));
            from_file("csv", &path, grid::read_csv(&path, false), true)?
        };
        grid_to_map(&grid, self.layout, self.cell_size, DVec2::from_array(self.origin), self.height_scale).map_err(here)
    }
}

/// A grid as a height map: axis order, then scale to metres.
pub(crate) fn grid_to_map(grid: &Grid, layout: Layout, cell_size: f64, origin: DVec2, scale: f64) -> Result<HeightMap> {
    let (nx, ny) = match layout {
        Layout::Xy => (grid.rows, grid.cols),
        Layout::Yx => (grid.cols, grid.rows),
    };
    let mut heights = Vec::with_capacity(nx * ny);
    for i in 0..nx {
        for j in 0..ny {
            let v = match layout {
                Layout::Xy => grid.get(i, j),
                Layout::Yx => grid.get(j, i),
            };
            heights.push(v * scale);
        }
    }
    HeightMap::new(nx, ny, cell_size, origin, heights)
}
