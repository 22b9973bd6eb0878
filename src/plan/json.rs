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

#[derive(Serialize)]
struct PlanJson<'a> {
    schema: &'static str,
    scenario: &'a str,
    planner: &'static str,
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
