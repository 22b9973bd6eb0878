//! The plan as JSON (schema `vp4d-plan/1`), shared by the CLI and the C ABI.
//! Poses are in native conventions; `pitch` is the camera's angle below the
//! horizon (informational).

use serde::{Deserialize, Serialize};

use super::{Plan, Trajectory};
use crate::world::World;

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
    /// Camera angle below the horizon, radians.
    #[serde(default)]
    pub pitch: f64,
}

/// One drone's trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrajectoryJson {
    /// Drone index.
    pub drone: usize,
    /// One pose per step.
    pub poses: Vec<PoseJson>,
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
    trajectories: Vec<TrajectoryJson>,
}

/// The trajectories as JSON records.
pub fn trajectories_json(world: &World, trs: &[Trajectory]) -> Vec<TrajectoryJson> {
    let step = world.time().step;
    trs.iter()
        .map(|tr| TrajectoryJson {
            drone: tr.drone,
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
                    pitch: std::f64::consts::FRAC_PI_2 - tr.camera.tilt,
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
        trajectories: trajectories_json(world, &p.trajectories),
    };
    serde_json::to_string_pretty(&json).expect("plain data serialises")
}
