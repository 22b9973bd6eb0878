//! The native scenario schema, version 1 (`format: vp4d-scenario`).
//!
//! The same structure is read from YAML, JSON and TOML; `docs/scenario-format.md`
//! documents every field. Unknown keys are errors, so typos never pass silently.

use std::path::Path;

use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};

use super::grid::{self, Grid};
use super::{PlannerSpec, Scenario};
use crate::error::{Error, ErrorKind, Result};
use crate::world::{
    ActorShape, ActorSpec, BoxFaces, Camera, Drone, DronePose, HeightMap, Lattice, MotionLimits, MotionModel, Pose2,
    Profile, StartHeading, TimeGrid, TrajectoryExtend, World,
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
    /// Horizon and step.
    pub time: TimeFile,
    /// The static set.
    pub height_map: HeightMapFile,
    /// Lattice conventions.
    #[serde(default)]
    pub lattice: LatticeFile,
    /// Default render scale in (0, 1]; 1 when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub render_scale: Option<f64>,
    /// The actors.
    pub actors: Vec<ActorFile>,
    /// The drones.
    pub drones: Vec<DroneFile>,
    /// Planner settings carried with the scenario.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planner: Option<PlannerSpec>,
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeFile {
    /// Number of steps.
    pub horizon: usize,
    /// Seconds per step.
    pub step: f64,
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActorFile {
    /// Display name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Geometry.
    pub shape: ShapeFile,
    /// `[x, y, yaw]` per step.
    #[serde(serialize_with = "flow_rows")]
    pub trajectory: Vec<[f64; 3]>,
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
    /// `[x, y, z, yaw]` at t = 0.
    #[serde(serialize_with = "flow")]
    pub start: [f64; 4],
    /// The camera.
    pub camera: CameraFile,
    /// Motion limits.
    pub limits: LimitsFile,
    /// Metres.
    #[serde(default, skip_serializing_if = "is_default")]
    pub safety_radius: f64,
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

impl ScenarioFile {
    /// Builds the scenario; relative grid paths resolve against `base_dir`.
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
        let map = self.height_map.load(base_dir)?;
        let mut b = World::builder(map, TimeGrid { horizon: self.time.horizon, step: self.time.step })
            .name(self.name.unwrap_or_else(|| "scenario".into()))
            .profile(match self.profile {
                ProfileFile::Native => Profile::Native,
                ProfileFile::GreedyPerspectives => Profile::GreedyPerspectives,
            })
            .lattice(self.lattice.into())
            .render_scale(self.render_scale.unwrap_or(1.0));
        for a in self.actors {
            b = b.actor(ActorSpec {
                name: a.name,
                shape: a.shape.into_shape(),
                trajectory: a.trajectory.iter().map(|&[x, y, yaw]| Pose2::new(x, y, yaw)).collect(),
                extend: match a.extend {
                    ExtendFile::Exact => TrajectoryExtend::Exact,
                    ExtendFile::HoldLast => TrajectoryExtend::HoldLast,
                },
                safety_radius: a.safety_radius,
                placements: None,
            });
        }
        for d in self.drones {
            let [x, y, z, yaw] = d.start;
            b = b.drone(Drone {
                name: d.name.unwrap_or_default(),
                start: DronePose::new(x, y, z, yaw),
                camera: d.camera.to_camera(),
                limits: MotionLimits { max_speed: d.limits.max_speed, max_yaw_rate: d.limits.max_yaw_rate },
                safety_radius: d.safety_radius,
            });
        }
        let world = b.build()?;
        if let Some(p) = &self.planner {
            p.validate().map_err(|e| e.at("planner"))?;
        }
        Ok(Scenario { world, planner: self.planner })
    }

    /// The file for a scenario, with the height map inline (self-contained).
    pub fn from_scenario(s: &Scenario) -> Self {
        let w = &s.world;
        let m = w.map();
        let heights = (0..m.nx()).map(|i| (0..m.ny()).map(|j| m.height(i, j)).collect()).collect();
        ScenarioFile {
            format: FORMAT_TAG.into(),
            version: SCHEMA_VERSION,
            name: Some(w.name().to_string()),
            profile: match w.profile() {
                Profile::Native => ProfileFile::Native,
                Profile::GreedyPerspectives => ProfileFile::GreedyPerspectives,
            },
            time: TimeFile { horizon: w.time().horizon, step: w.time().step },
            height_map: HeightMapFile {
                cell_size: m.cell_size(),
                origin: m.origin().to_array(),
                layout: Layout::Xy,
                height_scale: 1.0,
                heights: Some(heights),
                npy: None,
                csv: None,
            },
            lattice: w.lattice().into(),
            render_scale: Some(w.render_scale()),
            actors: w
                .actors()
                .iter()
                .map(|a| ActorFile {
                    name: Some(a.name().to_string()),
                    shape: ShapeFile::from_shape(a.shape()),
                    trajectory: a.trajectory().iter().map(|p| [p.x, p.y, p.yaw]).collect(),
                    extend: ExtendFile::Exact,
                    safety_radius: a.safety_radius(),
                })
                .collect(),
            drones: w
                .drones()
                .iter()
                .map(|d| DroneFile {
                    name: Some(d.name.clone()),
                    start: [d.start.x, d.start.y, d.start.z, d.start.yaw],
                    camera: CameraFile::from_camera(&d.camera),
                    limits: LimitsFile { max_speed: d.limits.max_speed, max_yaw_rate: d.limits.max_yaw_rate },
                    safety_radius: d.safety_radius,
                })
                .collect(),
            planner: s.planner.clone(),
        }
    }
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
