//! Scoring trajectories with the objective: per-step view reward, its means,
//! and inter-robot conflicts (thesis 3.9.3's collision rate r_c).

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

/// Whether two drones conflict between steps t and t + 1 (or at t alone when
/// `next` is `None`): the same cell, a swap of cells, or closer than their
/// safety radii.
fn conflict(world: &World, a: &Trajectory, b: &Trajectory, t: usize) -> bool {
    let m = world.map();
    let cell = |p: &DronePose| m.cell_at(p.x, p.y);
    let (pa, pb) = (&a.poses[t], &b.poses[t]);
    let clearance = a.safety_radius + b.safety_radius;
    if clearance > 0.0 && ((pa.x - pb.x).hypot(pa.y - pb.y) < clearance && (pa.z - pb.z).abs() < clearance) {
        return true;
    }
    let (ca, cb) = (cell(pa), cell(pb));
    if ca.is_some() && ca == cb && (pa.z - pb.z).abs() < m.cell_size().max(clearance) {
        return true;
    }
    if t + 1 < a.poses.len() {
        let (na, nb) = (cell(&a.poses[t + 1]), cell(&b.poses[t + 1]));
        if ca.is_some() && cb.is_some() && ca != cb && na == cb && nb == ca {
            return true;
        }
    }
    false
}

/// Scores trajectories on `world`, rendering with `engine`.
pub fn evaluate(world: &World, engine: &CoverageEngine, trajectories: &[Trajectory]) -> Result<Evaluation> {
    let horizon = world.time().horizon;
    for (k, tr) in trajectories.iter().enumerate() {
        if tr.poses.len() != horizon {
            return Err(Error::invalid(
                format!("trajectories[{k}].poses"),
                format!("{} poses", tr.poses.len()),
                format!("expected one per step ({horizon})"),
            ));
        }
    }
    let queries: Vec<Query> = trajectories
        .iter()
        .flat_map(|tr| tr.poses.iter().enumerate().map(move |(t, p)| Query { camera: tr.camera, pose: *p, t }))
        .collect();
    let images = engine.query_many(&queries)?;
    let mut ledger = CoverageLedger::new(horizon, world.face_count());
    for (n, img) in images.iter().enumerate() {
        ledger.add(n % horizon, img);
    }
    let per_step: Vec<f64> = (0..horizon).map(|t| ledger.view_reward(t)).collect();
    let mean = per_step.iter().sum::<f64>() / horizon as f64;
    let mut collided = vec![false; trajectories.len()];
    let mut events = 0;
    for (i, a) in trajectories.iter().enumerate() {
        for (j, b) in trajectories.iter().enumerate().skip(i + 1) {
            for t in 0..horizon {
                if conflict(world, a, b, t) {
                    events += 1;
                    collided[i] = true;
                    collided[j] = true;
                }
            }
        }
    }
    Ok(Evaluation {
        mean_view_reward: mean,
        mean_view_reward_per_drone: mean / trajectories.len().max(1) as f64,
        view_reward_per_step: per_step,
        collisions: collided.iter().filter(|&&c| c).count(),
        conflict_events: events,
    })
}
