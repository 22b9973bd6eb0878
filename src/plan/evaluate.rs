//! Scoring trajectories with the objective: per-step view reward, its means,
//! and inter-robot conflicts (thesis 3.9.3's collision rate r_c) by the one
//! conflict rule of [`super::conflict`].

use super::conflict::{Fleet, Grid, position};
use crate::coverage::{CoverageEngine, Query};
use crate::error::{Error, Result};
use crate::objective::CoverageLedger;
use crate::world::{Camera, DronePose, World};

/// One drone's trajectory: a pose per step, and the camera it films with.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Index of the drone (in the world, or in the formation).
    pub drone: usize,
    /// The camera.
    pub camera: Camera,
    /// Safety radius used for conflicts, metres.
    pub safety_radius: f64,
    /// One pose per step.
    pub poses: Vec<DronePose>,
    /// The camera's pitch per pose (angle below the horizon, radians, within
    /// [-pi/2, pi/2]; the mount's tilt is pi/2 - pitch), for a gimbal that
    /// moved; `None`: the camera's own tilt throughout.
    pub pitch: Option<Vec<f64>>,
}

impl Trajectory {
    /// The camera that filmed step `t`: [`Trajectory::camera`] with the
    /// pose's pitch, when there is one.
    pub fn camera_at(&self, t: usize) -> Camera {
        match self.pitch.as_ref().and_then(|p| p.get(t)) {
            Some(&pitch) => Camera { tilt: std::f64::consts::FRAC_PI_2 - pitch, ..self.camera },
            None => self.camera,
        }
    }

    /// Checks the trajectory against a horizon: one pose (and pitch) per
    /// step, finite values, pitches within [-pi/2, pi/2], a valid camera.
    pub fn validate(&self, k: usize, horizon: usize) -> Result<()> {
        if self.poses.len() != horizon {
            return Err(Error::invalid(
                format!("trajectories[{k}].poses"),
                format!("{} poses", self.poses.len()),
                format!("expected one per step ({horizon})"),
            ));
        }
        for (t, p) in self.poses.iter().enumerate() {
            for (name, v) in [("x", p.x), ("y", p.y), ("z", p.z), ("yaw", p.yaw)] {
                if !v.is_finite() {
                    return Err(Error::invalid(format!("trajectories[{k}].poses[{t}].{name}"), v, "must be finite"));
                }
            }
        }
        if let Some(pitch) = &self.pitch {
            if pitch.len() != horizon {
                return Err(Error::invalid(
                    format!("trajectories[{k}].pitch"),
                    format!("{} values", pitch.len()),
                    format!("expected one per step ({horizon})"),
                ));
            }
            let half = std::f64::consts::FRAC_PI_2;
            for (t, &v) in pitch.iter().enumerate() {
                if !(v.is_finite() && (-half..=half).contains(&v)) {
                    return Err(Error::invalid(
                        format!("trajectories[{k}].poses[{t}].pitch"),
                        v,
                        "must be within [-pi/2, pi/2] radians (the camera's angle below the horizon)",
                    ));
                }
            }
        }
        if !(self.safety_radius.is_finite() && self.safety_radius >= 0.0) {
            return Err(Error::invalid(
                format!("trajectories[{k}].safety_radius"),
                self.safety_radius,
                "must be finite and >= 0",
            ));
        }
        self.camera.validate().map_err(|e| e.at(&format!("trajectories[{k}].camera")))
    }
}

/// The score of a set of trajectories.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// View reward (sum over faces of sqrt of summed PPA) at every step.
    pub view_reward_per_step: Vec<f64>,
    /// Mean over steps.
    pub mean_view_reward: f64,
    /// Mean over steps divided by the number of drones (Table 3.2's figure).
    pub mean_view_reward_per_drone: f64,
    /// Drones in at least one conflict (the thesis's robots collided per trial).
    pub collisions: usize,
    /// Conflicting (pair, step) events.
    pub conflict_events: usize,
}

/// Scores trajectories on `world`, rendering with `engine`.
pub fn evaluate(world: &World, engine: &CoverageEngine, trajectories: &[Trajectory]) -> Result<Evaluation> {
    let horizon = world.time().horizon;
    for (k, tr) in trajectories.iter().enumerate() {
        tr.validate(k, horizon)?;
    }
    let queries: Vec<Query> = trajectories
        .iter()
        .flat_map(|tr| tr.poses.iter().enumerate().map(move |(t, p)| Query { camera: tr.camera_at(t), pose: *p, t }))
        .collect();
    let images = engine.query_many(&queries)?;
    let mut ledger = CoverageLedger::new(horizon, world.face_count());
    for (n, img) in images.iter().enumerate() {
        ledger.add(n % horizon, img);
    }
    let per_step: Vec<f64> = (0..horizon).map(|t| ledger.view_reward(t)).collect();
    let mean = per_step.iter().sum::<f64>() / horizon as f64;
    let positions: Vec<Vec<_>> = trajectories.iter().map(|tr| tr.poses.iter().map(position).collect()).collect();
    let radii: Vec<f64> = trajectories.iter().map(|tr| tr.safety_radius).collect();
    let fleet = Fleet { grid: Grid::of(world.map()), positions: &positions, radii: &radii };
    let mut collided = vec![false; trajectories.len()];
    // One event per drone pair and step: a breach at the step or on the move
    // that starts there.
    let mut events = std::collections::BTreeSet::new();
    for b in fleet.all(false) {
        events.insert((b.a, b.b, b.t));
        collided[b.a] = true;
        collided[b.b] = true;
    }
    let events = events.len();
    Ok(Evaluation {
        mean_view_reward: mean,
        mean_view_reward_per_drone: mean / trajectories.len().max(1) as f64,
        view_reward_per_step: per_step,
        collisions: collided.iter().filter(|&&c| c).count(),
        conflict_events: events,
    })
}
