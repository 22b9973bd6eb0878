//! The actor-formation baseline (thesis 3.9.1): a fixed number of drones per
//! actor on a circle of constant radius, separated by 2 pi / N (pi / 2 for
//! N = 2), the formation's orientation chosen per step from K candidates to
//! maximise the view reward of all actors. Ignores dynamics and collisions.

use std::f64::consts::{FRAC_PI_2, TAU};

use super::evaluate::Trajectory;
use crate::coverage::{CoverageEngine, Query};
use crate::error::{Error, Result};
use crate::objective::CoverageLedger;
use crate::world::{Camera, DronePose, World};

/// The formation's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Formation {
    /// Drones per actor.
    pub per_actor: usize,
    /// Radius around the actor, metres.
    pub radius: f64,
    /// Altitude, metres.
    pub altitude: f64,
    /// Their camera.
    pub camera: Camera,
    /// Candidate orientations per step.
    pub orientations: usize,
    /// Reproduce the reference code: only the first actor's orientation is
    /// optimised (its loop over later actors is empty); the others keep 0.
    pub first_actor_only: bool,
}

fn separation(n: usize) -> f64 {
    match n {
        0 | 1 => 0.0,
        2 => FRAC_PI_2,
        n => TAU / n as f64,
    }
}

/// The formation drones' poses around an actor at `(x, y)` for orientation `theta`.
fn ring(f: &Formation, x: f64, y: f64, theta: f64) -> Vec<DronePose> {
    (0..f.per_actor)
        .map(|m| {
            let a = theta + m as f64 * separation(f.per_actor);
            let (px, py) = (x + f.radius * a.cos(), y + f.radius * a.sin());
            DronePose::new(px, py, f.altitude, (y - py).atan2(x - px))
        })
        .collect()
}

/// Plans the formation baseline: one trajectory per formation drone (actor 0's first).
pub fn plan(world: &World, engine: &CoverageEngine, f: &Formation) -> Result<Vec<Trajectory>> {
    if f.per_actor == 0 || f.orientations == 0 {
        return Err(Error::invalid(
            "formation",
            format!("{} per actor, {} orientations", f.per_actor, f.orientations),
            "both must be >= 1",
        ));
    }
    let horizon = world.time().horizon;
    let actors = world.actors();
    let mut ledger = CoverageLedger::new(horizon, world.face_count());
    let mut poses = vec![Vec::with_capacity(horizon); actors.len() * f.per_actor];
    for t in 0..horizon {
        for (a, actor) in actors.iter().enumerate() {
            let p = actor.pose(t);
            let candidates = if f.first_actor_only && a > 0 { 1 } else { f.orientations };
            let mut best: Option<(f64, Vec<DronePose>, Vec<crate::coverage::CoverageImage>)> = None;
            for k in 0..candidates {
                let theta = TAU * k as f64 / f.orientations as f64;
                let ring = ring(f, p.x, p.y, theta);
                let queries: Vec<Query> = ring.iter().map(|pose| Query { camera: f.camera, pose: *pose, t }).collect();
                let images = engine.query_many(&queries)?;
                // The joint gain of the ring given the formations chosen so far.
                let mut trial = ledger.clone();
                let before: f64 = trial.view_reward(t);
                for img in &images {
                    trial.add(t, img);
                }
                let gain = trial.view_reward(t) - before;
                if best.as_ref().is_none_or(|b| gain > b.0) {
                    best = Some((gain, ring, images));
                }
            }
            let (_, ring, images) = best.expect("at least one orientation");
            for (m, (pose, img)) in ring.into_iter().zip(&images).enumerate() {
                ledger.add(t, img);
                poses[a * f.per_actor + m].push(pose);
            }
        }
    }
    Ok(poses
        .into_iter()
        .enumerate()
        .map(|(d, poses)| Trajectory { drone: d, camera: f.camera, safety_radius: 0.0, poses, pitch: None })
        .collect())
}
