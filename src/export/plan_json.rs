//! The plan as JSON (schema `vp4d-plan/1`), shared by the CLI and the C ABI.
//! Poses are in native conventions; `pitch` is the camera's angle below the
//! horizon (the mount's tilt is pi/2 - pitch), and each trajectory carries
//! the camera it was flown with, so that `evaluate` replays it exactly.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::plan::fleet::evaluate::{Flown, Intrinsics};
use crate::plan::{Plan, Trajectory};
use crate::world::{Camera, DronePose, World};

/// The schema tag written in every plan file.
pub const PLAN_SCHEMA: &str = "vp4d-plan/1";

/// One pose of a trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseJson {
    /// Step index.
    pub t: usize,
    /// Seconds since the start.
    #[serde(default)]
    pub time: f64,
    /// Metres.
    pub x: f64,
    /// Metres.
    pub y: f64,
    /// Metres.
    pub z: f64,
    /// Radians, 0 along +x.
    pub yaw: f64,
    /// Camera angle below the horizon, radians (the mount's tilt is
    /// pi/2 - pitch). Absent: the drone's mount.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch: Option<f64>,
    /// Horizontal velocity along x, m/s, of a plan on the dynamic lattice
    /// (with `vy`): the drone flies the lattice's primitives between poses.
    /// Absent: a lattice of hops.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vx: Option<f64>,
    /// Horizontal velocity along y, m/s (with `vx`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vy: Option<f64>,
}

/// A trajectory's own camera, in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraJson {
    /// Focal length, pixels.
    pub focal: f64,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Principal point `[x, y]` in pixels from the top-left corner; absent:
    /// the image centre.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub principal_point: Option<[f64; 2]>,
}

impl CameraJson {
    /// The JSON form of a camera (its tilt travels as the poses' pitch).
    pub fn of(c: &Camera) -> CameraJson {
        let centred = c.principal_point == glam::DVec2::new(c.width as f64 / 2.0, c.height as f64 / 2.0);
        CameraJson {
            focal: c.focal_px,
            width: c.width,
            height: c.height,
            principal_point: (!centred).then_some([c.principal_point.x, c.principal_point.y]),
        }
    }
}

/// One drone's trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrajectoryJson {
    /// Drone index.
    pub drone: usize,
    /// The camera it was flown with; absent: the world drone's camera (on a
    /// world without drones, the caller's default, e.g. the formation's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera: Option<CameraJson>,
    /// Safety radius for conflicts, metres; absent: the world drone's (0
    /// without one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safety_radius: Option<f64>,
    /// One pose per step.
    pub poses: Vec<PoseJson>,
}

/// A trajectories file: a plan as `vp4d plan --json` writes it, or just its
/// `trajectories` array.
#[derive(Deserialize)]
#[serde(untagged)]
enum TrajectoriesFile {
    Object { trajectories: Vec<TrajectoryJson> },
    Array(Vec<TrajectoryJson>),
}

/// Reads the trajectories of a plan file's text (a plan object with
/// `trajectories`, or just that array).
pub fn parse_trajectories(text: &str) -> Result<Vec<TrajectoryJson>> {
    let file: TrajectoriesFile = serde_json::from_str(text).map_err(|e| {
        Error::parse(
            "trajectories",
            format!("{e} (expected a plan object with `trajectories`, or an array of {{drone, poses}})"),
        )
    })?;
    Ok(match file {
        TrajectoriesFile::Object { trajectories } | TrajectoriesFile::Array(trajectories) => trajectories,
    })
}

/// The trajectories to score on `world`. Each trajectory's camera is its own
/// `camera`, else the world drone's, else (a world without drones, such as a
/// formation file) `default_camera`; each pose's `pitch`, when given, sets
/// that pose's tilt (pi/2 - pitch), else the camera's mount tilt is used
/// (the world drone's, or `default_camera`'s).
pub fn trajectories_from_json(
    world: &World,
    list: &[TrajectoryJson],
    default_camera: Option<Camera>,
) -> Result<Vec<Trajectory>> {
    let mut out = Vec::with_capacity(list.len());
    for (k, tr) in list.iter().enumerate() {
        let mut poses: Vec<&PoseJson> = tr.poses.iter().collect();
        poses.sort_by_key(|p| p.t);
        if poses.iter().enumerate().any(|(i, p)| p.t != i) {
            return Err(Error::invalid(
                format!("trajectories[{k}].poses"),
                "t values",
                "need one pose per step t = 0, 1, ...",
            ));
        }
        let given = poses.iter().filter(|p| p.pitch.is_some()).count();
        if given != 0 && given != poses.len() {
            return Err(Error::invalid(
                format!("trajectories[{k}].poses"),
                format!("pitch on {given} of {} poses", poses.len()),
                "give every pose a pitch or none",
            ));
        }
        let moving = poses.iter().filter(|p| p.vx.is_some() && p.vy.is_some()).count();
        if poses.iter().any(|p| p.vx.is_some() != p.vy.is_some()) || (moving != 0 && moving != poses.len()) {
            return Err(Error::invalid(
                format!("trajectories[{k}].poses"),
                format!("vx and vy on {moving} of {} poses", poses.len()),
                "give every pose a velocity (vx and vy) or none",
            ));
        }
        let flown = Flown {
            drone: tr.drone,
            intrinsics: tr.camera.map(|c| Intrinsics {
                focal_px: c.focal,
                width: c.width,
                height: c.height,
                principal_point: c.principal_point.map(|[x, y]| glam::DVec2::new(x, y)),
            }),
            safety_radius: tr.safety_radius,
            poses: poses.iter().map(|p| DronePose::new(p.x, p.y, p.z, p.yaw)).collect(),
            pitch: (given > 0).then(|| poses.iter().map(|p| p.pitch.unwrap_or_default()).collect()),
            velocities: (moving > 0).then(|| {
                poses.iter().map(|p| glam::DVec2::new(p.vx.unwrap_or_default(), p.vy.unwrap_or_default())).collect()
            }),
        };
        out.push(Trajectory::flown(world, k, flown, default_camera)?);
    }
    Ok(out)
}

/// The world a plan was made on, in brief.
#[derive(Serialize)]
struct WorldJson<'a> {
    name: &'a str,
    profile: &'static str,
    /// Cells along x and y, cell size (m), origin (m).
    map: MapJson,
    horizon: usize,
    /// Seconds per step.
    step: f64,
    actors: usize,
    drones: usize,
}

#[derive(Serialize)]
struct MapJson {
    nx: usize,
    ny: usize,
    cell_size: f64,
    origin: [f64; 2],
}

/// The settings a plan was made with.
#[derive(Serialize)]
struct SettingsJson {
    planner: &'static str,
    iterations: u32,
    /// `null`: the world's default.
    render_scale: Option<f64>,
    backend: &'static str,
    bonuses: BonusesJson,
    search: SearchJson,
    coordinated_nodes: usize,
    focal_weight: f64,
    /// Seconds; `null`: none.
    time_budget: Option<f64>,
}

#[derive(Serialize)]
struct BonusesJson {
    stay: f64,
    keep_heading: f64,
    stationary: f64,
}

#[derive(Serialize)]
struct SearchJson {
    discount: f64,
    allowance: f64,
    budget: Option<usize>,
}

#[derive(Serialize)]
struct PlanJson<'a> {
    schema: &'static str,
    scenario: &'a str,
    planner: &'static str,
    world: WorldJson<'a>,
    settings: SettingsJson,
    view_reward_per_step: &'a [f64],
    mean_view_reward: f64,
    mean_view_reward_per_drone: f64,
    collisions: usize,
    conflict_events: usize,
    wall_seconds: f64,
    views_rendered: u64,
    drones: usize,
    /// Planner statistics (the coordinated planners' tree).
    stats: StatsJson,
    trajectories: Vec<TrajectoryJson>,
}

#[derive(Serialize)]
struct StatsJson {
    /// A coordinated planner's node or time budget ran out: the plan is the
    /// best breach-free plan found by then (false for other planners).
    coordinated_budget_exhausted: bool,
    coordinated_nodes_expanded: usize,
    coordinated_nodes_created: usize,
    coordinated_nodes_pruned: usize,
    /// The plan is the sequential incumbent the tree could not beat.
    coordinated_from_incumbent: bool,
    /// The incumbent's view reward summed over the horizon.
    coordinated_incumbent_objective: Option<f64>,
    /// Seconds on the sequential incumbent, and in the tree.
    coordinated_incumbent_seconds: f64,
    coordinated_tree_seconds: f64,
}

/// The trajectories as JSON records.
pub fn trajectories_json(world: &World, trs: &[Trajectory]) -> Vec<TrajectoryJson> {
    let step = world.time().step;
    trs.iter()
        .map(|tr| TrajectoryJson {
            drone: tr.drone,
            camera: Some(CameraJson::of(&tr.camera)),
            safety_radius: Some(tr.safety_radius),
            poses: tr
                .poses
                .iter()
                .enumerate()
                .map(|(t, p)| PoseJson {
                    t,
                    time: t as f64 * step,
                    x: p.x,
                    y: p.y,
                    z: p.z,
                    yaw: p.yaw,
                    pitch: Some(tr.pitch_at(t)),
                    vx: tr.velocities.as_ref().map(|v| v[t].x),
                    vy: tr.velocities.as_ref().map(|v| v[t].y),
                })
                .collect(),
        })
        .collect()
}

/// The plan as a pretty-printed JSON object.
pub fn plan_json(world: &World, p: &Plan) -> String {
    let e = &p.evaluation;
    let json = PlanJson {
        schema: PLAN_SCHEMA,
        scenario: world.name(),
        planner: p.planner.name(),
        world: WorldJson {
            name: world.name(),
            profile: match world.profile() {
                crate::world::Profile::Native => "native",
                crate::world::Profile::GreedyPerspectives => "greedy-perspectives",
            },
            map: MapJson {
                nx: world.map().nx(),
                ny: world.map().ny(),
                cell_size: world.map().cell_size(),
                origin: [world.map().origin().x, world.map().origin().y],
            },
            horizon: world.time().horizon,
            step: world.time().step,
            actors: world.actors().len(),
            drones: world.drones().len(),
        },
        settings: {
            let st = &p.settings;
            SettingsJson {
                planner: st.planner.name(),
                iterations: st.iterations,
                render_scale: st.coverage.render_scale,
                backend: match st.coverage.backend {
                    crate::coverage::Backend::Auto => "auto",
                    crate::coverage::Backend::Cpu => "cpu",
                    crate::coverage::Backend::Gpu => "gpu",
                },
                bonuses: BonusesJson {
                    stay: st.bonuses.stay,
                    keep_heading: st.bonuses.keep_heading,
                    stationary: st.bonuses.stationary,
                },
                search: SearchJson {
                    discount: st.search.discount,
                    allowance: st.search.allowance,
                    budget: st.search.budget,
                },
                coordinated_nodes: st.coordinated_nodes,
                focal_weight: st.focal_weight,
                time_budget: st.time_budget,
            }
        },
        view_reward_per_step: &e.view_reward_per_step,
        mean_view_reward: e.mean_view_reward,
        mean_view_reward_per_drone: e.mean_view_reward_per_drone,
        collisions: e.collisions,
        conflict_events: e.conflict_events,
        wall_seconds: p.wall_seconds,
        views_rendered: p.views_rendered,
        drones: p.trajectories.len(),
        stats: {
            let c = p.coordinated.unwrap_or_default();
            StatsJson {
                coordinated_budget_exhausted: c.budget_exhausted,
                coordinated_nodes_expanded: c.expanded,
                coordinated_nodes_created: c.created,
                coordinated_nodes_pruned: c.pruned,
                coordinated_from_incumbent: c.from_incumbent,
                coordinated_incumbent_objective: c.incumbent_objective,
                coordinated_incumbent_seconds: c.incumbent_seconds,
                coordinated_tree_seconds: c.tree_seconds,
            }
        },
        trajectories: trajectories_json(world, &p.trajectories),
    };
    serde_json::to_string_pretty(&json).expect("plain data serialises")
}
