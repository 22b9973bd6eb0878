//! Import of GreedyPerspectives scenario files (the thesis's reference code).
//!
//! The reference's conventions, as the corpus README documents them, become
//! explicit world settings here so that numbers computed on imported worlds
//! compare with the paper's:
//! - actors are 1 x 1 x 2.5 m boxes whatever their `geometry` block says, made
//!   of the reference's own 12 triangles (its diagonals, its face order 0..11;
//!   [`BoxFaces::GreedyPerspectives`]), each one coverage face; the box turns by
//!   the trajectory's theta about z exactly as the reference turns it (the
//!   actor's native yaw is theta itself: the +pi/2 below is the drones'
//!   camera convention, not the actors');
//! - `map.npy[i][j]` is the height of cell (x = i, y = j), in cells (times
//!   `map.gridSize` for metres), for any shape;
//! - drone yaw 0 looks along +y in the reference: native yaw = theta + pi/2,
//!   and lattice heading 0 sits at yaw pi/2;
//! - the start heading is truncated, not rounded;
//! - the executed motion model is one cell and one heading step per step;
//! - pixels are counted on a 1/10-scale render.
//!
//! `starts.csv` files (groups of N rows `x,y,z,theta`) load with
//! [`start_configurations`].

use std::f64::consts::FRAC_PI_2;
use std::path::{Path, PathBuf};

use glam::DVec2;
use serde::Deserialize;

use super::grid;
use super::loaded::Scenario;
use super::native::grid_to_map;
use super::schema::{CameraFile, FormationSpec, Layout, PlannerMethod, PlannerSpec};
use super::text::{self, Format};
use crate::error::{Error, Result};
use crate::world::{
    ActorShape, ActorSpec, BoxFaces, Camera, Drone, DronePose, LatticeSpec, MotionLimits, MotionModel, Pose2, Profile,
    StartHeading, TimeGrid, TrajectoryExtend, World,
};

/// Side of the reference's box actors, metres.
pub const ACTOR_SIDE: f64 = 1.0;
/// Height of the reference's box actors, metres.
pub const ACTOR_HEIGHT: f64 = 2.5;
/// The reference renders at 1/10 of the camera resolution.
pub const RENDER_SCALE: f64 = 0.1;
/// Native yaw of the reference's yaw 0 (it looks along +y).
pub const YAW_OFFSET: f64 = FRAC_PI_2;
/// Headings when a file has no `state_resolution` (the formation files).
pub const DEFAULT_HEADINGS: u32 = 8;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GpFile {
    planner: GpPlanner,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GpPlanner {
    method: String,
    #[serde(default)]
    iterations: Option<u32>,
    #[serde(default)]
    inter_robot_collision_constraints: Option<bool>,
    #[serde(default)]
    orientation_resolution: Option<u32>,
    world: GpWorld,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GpWorld {
    time: GpTime,
    #[serde(default)]
    state_resolution: Option<GpStateResolution>,
    #[serde(default)]
    action_space: Option<GpActionSpace>,
    map: GpMap,
    actors: Vec<GpActorEntry>,
    // The formation files of four experiments have none: the formation
    // planner brings its own drones (`formation.agents_per_actor` each).
    #[serde(default)]
    agents: Vec<GpAgentEntry>,
    #[serde(default)]
    formation: Option<GpFormation>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GpTime {
    horizon: usize,
    #[serde(rename = "stepSize")]
    step_size: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GpStateResolution {
    heading: u32,
    #[serde(rename = "gridSize")]
    grid_size: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GpActionSpace {
    max_translation_velocity: f64,
    max_rotation_speed: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GpMap {
    file: String,
    #[serde(rename = "gridSize")]
    grid_size: f64,
    #[serde(default)]
    #[allow(dead_code)]
    pose: Option<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GpActorEntry {
    actor: GpActor,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GpActor {
    // Parsed so that typos are caught, but ignored: the reference always
    // draws 1 x 1 x 2.5 m boxes.
    #[allow(dead_code)]
    geometry: GpGeometry,
    trajectory: Vec<[f64; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
struct GpGeometry {
    width: f64,
    length: f64,
    height: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GpAgentEntry {
    agent: GpAgent,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GpAgent {
    #[serde(rename = "startPose")]
    start_pose: [f64; 4],
    camera: GpCamera,
    #[serde(default)]
    #[allow(dead_code)]
    geometry: Option<GpGeometry>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GpCamera {
    intrinsics: [f64; 3],
    tilt: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GpFormation {
    height: f64,
    agents_per_actor: u32,
    radius: f64,
    camera: GpCamera,
}

impl GpCamera {
    fn to_camera(&self, field: &str) -> Result<Camera> {
        let [focal, w, h] = self.intrinsics;
        let side = |k: usize, v: f64| -> Result<u32> {
            if v.is_finite() && v >= 1.0 && v.fract() == 0.0 && v <= crate::world::MAX_IMAGE_SIDE as f64 {
                Ok(v as u32)
            } else {
                Err(Error::invalid(
                    format!("{field}.intrinsics[{k}]"),
                    v,
                    "image size must be a whole number of pixels >= 1",
                ))
            }
        };
        Ok(Camera::new(focal, side(1, w)?, side(2, h)?, self.tilt))
    }
}

/// Imports a GreedyPerspectives file's text; `map.file` resolves against
/// `base_dir` (then by file name alone, as the corpus README prescribes).
pub fn from_text(text: &str, format: Format, base_dir: &Path, name: String) -> Result<Scenario> {
    let file: GpFile = text::from_text(text, format)?;
    let p = file.planner;
    let w = p.world;
    let g = crate::world::check::positive("planner.world.map.gridSize", w.map.grid_size)?;
    let headings = match &w.state_resolution {
        Some(sr) => {
            if sr.grid_size != g {
                return Err(Error::unsupported(
                    "planner.world.state_resolution.gridSize",
                    format!("{} differs from map.gridSize ({g}); the lattice must use the map's cells", sr.grid_size),
                ));
            }
            sr.heading
        }
        None => DEFAULT_HEADINGS,
    };
    let method = match p.method.as_str() {
        "sequential" => PlannerMethod::Sequential,
        "formation" => PlannerMethod::Formation,
        "optimal" => PlannerMethod::Optimal,
        "myopic" => PlannerMethod::Myopic,
        other => {
            return Err(Error::invalid(
                "planner.method",
                other,
                "expected one of sequential, formation, optimal, myopic",
            ));
        }
    };

    let map_path = resolve_map(&w.map.file, base_dir)?;
    let grid = grid::read_npy(&map_path)?;
    grid.check_heights(false).map_err(|e| e.in_file(&map_path))?;
    // Heights are stored in cells; cell (i, j) = npy[i][j] for any shape.
    let map =
        grid_to_map(&grid, Layout::Xy, g, DVec2::ZERO, g).map_err(|e| e.at("planner.world.map").in_file(&map_path))?;

    let step = w.time.step_size;
    let limits = match &w.action_space {
        Some(a) => MotionLimits::new(a.max_translation_velocity, a.max_rotation_speed),
        // The formation files have none: state the one-cell model's reach.
        None => MotionLimits::new(
            std::f64::consts::SQRT_2 * g / step,
            std::f64::consts::TAU / headings.max(1) as f64 / step,
        ),
    };

    let lattice = LatticeSpec {
        headings,
        heading_zero_yaw: YAW_OFFSET,
        start_heading: StartHeading::Truncate,
        motion: MotionModel::OneCell,
    };
    let mut b = World::builder(map, TimeGrid { horizon: w.time.horizon, step })
        .name(name)
        .profile(Profile::GreedyPerspectives)
        .lattice(lattice)
        .render_scale(RENDER_SCALE);
    for a in &w.actors {
        b = b.actor(ActorSpec {
            name: None,
            shape: reference_actor_shape(),
            // The reference turns its box's local frame by theta about z, as
            // native yaw does: no offset here (the corpus README's triangles,
            // rotated by theta and moved to (x, y), are the world's).
            trajectory: a.actor.trajectory.iter().map(|&[x, y, theta]| Pose2::new(x, y, theta)).collect(),
            extend: TrajectoryExtend::Exact,
            safety_radius: 0.0,
            placements: None,
        });
    }
    for (i, a) in w.agents.iter().enumerate() {
        let [x, y, z, theta] = a.agent.start_pose;
        b = b.drone(Drone {
            name: String::new(),
            start: DronePose::new(x, y, z, theta + YAW_OFFSET),
            camera: a.agent.camera.to_camera(&format!("planner.world.agents[{i}].agent.camera"))?,
            limits,
            safety_radius: 0.0,
        });
    }
    let world = b.build().map_err(|e| {
        let field = gp_field(e.field());
        e.with_field(field)
    })?;

    let formation = match &w.formation {
        Some(f) => Some(FormationSpec {
            altitude: f.height,
            drones_per_actor: f.agents_per_actor,
            radius: f.radius,
            camera: CameraFile::from_camera(&f.camera.to_camera("planner.world.formation.camera")?),
        }),
        None => None,
    };
    let planner = PlannerSpec {
        method,
        iterations: p.iterations.unwrap_or(1),
        inter_robot_constraints: p.inter_robot_collision_constraints.unwrap_or(method != PlannerMethod::Formation),
        orientation_resolution: p.orientation_resolution,
        formation,
    };
    planner.validate().map_err(|e| {
        let field = gp_field(&crate::error::join_path("planner", e.field()));
        e.with_field(field)
    })?;
    Ok(Scenario { world, planner: Some(planner), source: None, geo: None, warnings: Vec::new() })
}

/// The reference's actor: a 1 x 1 x 2.5 m box of the reference's 12
/// triangles, one face per triangle.
pub fn reference_actor_shape() -> ActorShape {
    ActorShape::Box { length: ACTOR_SIDE, width: ACTOR_SIDE, height: ACTOR_HEIGHT, faces: BoxFaces::GreedyPerspectives }
}

fn resolve_map(file: &str, base_dir: &Path) -> Result<PathBuf> {
    let given = Path::new(file);
    let mut tried = vec![base_dir.join(given)];
    if let Some(name) = given.file_name() {
        tried.push(base_dir.join(name));
    }
    if let Some(found) = tried.iter().find(|p| p.is_file()) {
        return Ok(found.clone());
    }
    let list = tried.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ");
    Err(Error::invalid("planner.world.map.file", file, format!("no such file (looked for {list})")))
}

/// Translates a native field path into the GreedyPerspectives file's names,
/// so that a message points at what the user wrote.
fn gp_field(native: &str) -> String {
    let w = "planner.world";
    if let Some(rest) = native.strip_prefix("drones[") {
        let (idx, tail) = rest.split_once(']').unwrap_or((rest, ""));
        let tail = match tail {
            t if t.starts_with(".start") => t.replacen(".start", ".startPose", 1),
            ".camera.focal_px" => ".camera.intrinsics[0]".into(),
            ".camera.width" => ".camera.intrinsics[1]".into(),
            ".camera.height" => ".camera.intrinsics[2]".into(),
            ".limits.max_speed" => return format!("{w}.action_space.max_translation_velocity"),
            ".limits.max_yaw_rate" => return format!("{w}.action_space.max_rotation_speed"),
            t => t.to_string(),
        };
        return format!("{w}.agents[{idx}].agent{tail}");
    }
    if let Some(rest) = native.strip_prefix("actors[") {
        let (idx, tail) = rest.split_once(']').unwrap_or((rest, ""));
        return format!("{w}.actors[{idx}].actor{tail}");
    }
    if let Some(rest) = native.strip_prefix("planner.formation.") {
        let rest = match rest {
            "altitude" => "height",
            "drones_per_actor" => "agents_per_actor",
            "camera.focal_px" => "camera.intrinsics[0]",
            "camera.width" => "camera.intrinsics[1]",
            "camera.height" => "camera.intrinsics[2]",
            other => other,
        };
        return format!("{w}.formation.{rest}");
    }
    match native {
        "drones" => format!("{w}.agents"),
        "actors" => format!("{w}.actors"),
        "time.horizon" => format!("{w}.time.horizon"),
        "time.step" => format!("{w}.time.stepSize"),
        "lattice.headings" => format!("{w}.state_resolution.heading"),
        other => other.to_string(),
    }
}

/// Reads a `starts.csv`: rows `x,y,z,theta` (header optional, whitespace
/// around numbers allowed), consecutive groups of `drones` rows forming one
/// start configuration. Poses come back in native conventions (yaw = theta + pi/2).
pub fn start_configurations(path: &Path, drones: usize) -> Result<Vec<Vec<DronePose>>> {
    let g = grid::read_csv(path, true)?;
    if g.cols != 4 {
        return Err(Error::invalid("row 1", format!("{} columns", g.cols), "expected 4: x, y, z, theta").in_file(path));
    }
    if drones == 0 {
        return Err(Error::invalid("drones", 0, "a start configuration needs at least one drone").in_file(path));
    }
    if g.rows % drones != 0 {
        return Err(Error::invalid(
            "",
            format!("{} rows", g.rows),
            format!("not a whole number of configurations of {drones} drones"),
        )
        .in_file(path));
    }
    let mut sets = Vec::with_capacity(g.rows / drones);
    for r0 in (0..g.rows).step_by(drones) {
        let set = (r0..r0 + drones)
            .map(|r| DronePose::new(g.get(r, 0), g.get(r, 1), g.get(r, 2), g.get(r, 3) + YAW_OFFSET))
            .collect();
        sets.push(set);
    }
    Ok(sets)
}

impl Scenario {
    /// The scenario with start configuration `k` of a `starts.csv` applied.
    pub fn with_gp_starts(&self, starts_csv: &Path, k: usize) -> Result<Scenario> {
        let sets = start_configurations(starts_csv, self.world.drones().len())?;
        self.with_start_configuration(&sets, k, starts_csv)
    }

    /// The scenario with configuration `k` of `sets` (read from
    /// `starts_csv` by [`start_configurations`], which errors name) applied.
    pub fn with_start_configuration(&self, sets: &[Vec<DronePose>], k: usize, starts_csv: &Path) -> Result<Scenario> {
        let set = sets.get(k).ok_or_else(|| {
            Error::invalid(
                "start set",
                k,
                format!("the file has {} configurations (0 to {})", sets.len(), sets.len().saturating_sub(1)),
            )
            .in_file(starts_csv)
        })?;
        // Name the CSV's set and row rather than the world's drone field.
        let n = self.world.drones().len();
        let world = self.world.with_drone_starts(set).map_err(|e| {
            let field = match e.field().strip_prefix("drones[").and_then(|r| r.split_once(']')) {
                Some((d, tail)) => {
                    let d: usize = d.parse().unwrap_or(0);
                    let column = match tail {
                        ".start[0]" => ", x",
                        ".start[1]" => ", y",
                        ".start[2]" => ", z",
                        ".start[3]" => ", theta",
                        _ => "",
                    };
                    format!("set {k}, drone {d} (data row {}){column}", k * n + d + 1)
                }
                None => e.field().to_string(),
            };
            e.with_field(field).in_file(starts_csv)
        })?;
        // New starts no longer come from the scene's cameras: written back, the
        // world is spelled out in full rather than by roles.
        Ok(Scenario { world, planner: self.planner.clone(), source: None, geo: self.geo, warnings: Vec::new() })
    }
}

#[cfg(test)]
mod tests {
    use super::gp_field;

    #[test]
    fn field_paths_use_the_reference_names() {
        assert_eq!(gp_field("drones[2].camera.focal_px"), "planner.world.agents[2].agent.camera.intrinsics[0]");
        assert_eq!(gp_field("drones[1].start"), "planner.world.agents[1].agent.startPose");
        assert_eq!(gp_field("drones[1].start[2]"), "planner.world.agents[1].agent.startPose[2]");
        assert_eq!(gp_field("actors[0].trajectory[3][1]"), "planner.world.actors[0].actor.trajectory[3][1]");
        assert_eq!(gp_field("time.step"), "planner.world.time.stepSize");
        assert_eq!(gp_field("drones[0].limits.max_speed"), "planner.world.action_space.max_translation_velocity");
    }
}
