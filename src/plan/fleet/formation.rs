//! The actor-formation baseline (thesis 3.9.1): a fixed number of drones per
//! actor on a circle of constant radius, separated by 2 pi / N (pi / 2 for
//! N = 2), looking at the actor, the formation's orientation chosen per step
//! from K candidates. Ignores dynamics and collisions.
//!
//! Two behaviours share the geometry:
//! - the thesis's method (the default): the K candidates are the world
//!   orientations 2 pi k / K, and each actor's orientation, one actor after
//!   the other, maximises the joint view reward of all drones placed so far
//!   at that step (all actors' faces, square root per face);
//! - the GreedyPerspectives reference's code ([`Formation::first_actor_only`]),
//!   as the corpus README describes it: the formation turns with the actor's
//!   theta (candidates theta + 2 pi k / K), only the first actor's
//!   orientation is chosen (by the plain sum of face PPA, all actors' faces,
//!   over its own drones' images: no square root, no sharing; the first k
//!   wins ties), the other actors keep k = 0, and the camera is the
//!   reference's fixed focal 2500 px, 4000 x 3000, with the given tilt.

use std::f64::consts::{FRAC_PI_2, TAU};

use crate::coverage::{CoverageEngine, CoverageImage, Query};
use crate::error::{Error, Result};
use crate::objective::CoverageLedger;
use crate::plan::fleet::evaluate::Trajectory;
use crate::world::{Camera, DronePose, Pose2, World};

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
    /// Reproduce the reference code's formation in full (for comparing with
    /// its figures, not for use): only the first actor's orientation is
    /// optimised (its loop over later actors is empty; the others keep 0),
    /// by the plain PPA sum of that formation's own images; the camera is
    /// the reference's focal 2500 px, 4000 x 3000, with `camera.tilt`.
    pub first_actor_only: bool,
}

/// The angle between neighbours of a formation of `n`.
pub fn separation(n: usize) -> f64 {
    match n {
        0 | 1 => 0.0,
        2 => FRAC_PI_2,
        n => TAU / n as f64,
    }
}

/// The formation drones' poses around an actor at `pose` for orientation
/// `theta` (world angle, radians): drone m at angle `theta + m * separation`
/// on the circle, looking at the actor.
///
/// The reference composes actor pose * rotation(phi) * offset(m), the offset
/// a translation (r cos a_m, r sin a_m, altitude) then a turn of pi/2 + a_m
/// in its yaw convention (yaw 0 looks along +y): that is this ring with
/// `theta = actor yaw + phi`, drone yaws pi + a_m natively.
fn ring(f: &Formation, pose: Pose2, theta: f64) -> Vec<DronePose> {
    (0..f.per_actor)
        .map(|m| {
            let a = theta + m as f64 * separation(f.per_actor);
            let (s, c) = a.sin_cos();
            let (px, py) = (pose.x + f.radius * c, pose.y + f.radius * s);
            // a + pi, in (-pi, pi]: towards the actor.
            DronePose::new(px, py, f.altitude, (pose.y - py).atan2(pose.x - px))
        })
        .collect()
}

/// The reference's fixed formation camera, with the given tilt.
fn reference_camera(tilt: f64) -> Camera {
    Camera::new(2500.0, 4000, 3000, tilt)
}

/// The plain sum of face PPA over a formation's images (the reference's
/// orientation score).
fn plain_ppa_sum(images: &[CoverageImage]) -> f64 {
    images.iter().flat_map(|img| img.faces()).map(|f| f.ppa).sum()
}

/// Plans the formation baseline: one trajectory per formation drone (actor
/// 0's first). `progress(fraction)` is called after every step; when it
/// returns false planning stops and the result is `Ok(None)`.
pub fn plan(
    world: &World,
    engine: &CoverageEngine,
    f: &Formation,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Option<Vec<Trajectory>>> {
    if f.per_actor == 0 || f.orientations == 0 {
        return Err(Error::invalid(
            "formation",
            format!("{} per actor, {} orientations", f.per_actor, f.orientations),
            "both must be >= 1",
        ));
    }
    let camera = if f.first_actor_only { reference_camera(f.camera.tilt) } else { f.camera };
    let horizon = world.time().horizon;
    let actors = world.actors();
    let mut ledger = CoverageLedger::new(horizon, world.face_count());
    let mut poses = vec![Vec::with_capacity(horizon); actors.len() * f.per_actor];
    for t in 0..horizon {
        for (a, actor) in actors.iter().enumerate() {
            let p = actor.pose(t);
            let candidates = if f.first_actor_only && a > 0 { 1 } else { f.orientations };
            let mut best: Option<(f64, Vec<DronePose>, Vec<CoverageImage>)> = None;
            for k in 0..candidates {
                let phi = TAU * k as f64 / f.orientations as f64;
                // The reference's formation turns with the actor; the
                // thesis's tries the same K world orientations at every step.
                let ring = ring(f, p, if f.first_actor_only { p.yaw + phi } else { phi });
                let queries: Vec<Query> = ring.iter().map(|pose| Query { camera, pose: *pose, t }).collect();
                let images = engine.query_many(&queries)?;
                let score = if f.first_actor_only {
                    plain_ppa_sum(&images)
                } else {
                    // The joint gain of the ring given the formations chosen so far.
                    let mut trial = ledger.clone();
                    for img in &images {
                        trial.add(t, img);
                    }
                    trial.view_reward(t) - ledger.view_reward(t)
                };
                // The first candidate wins ties.
                if best.as_ref().is_none_or(|b| score > b.0) {
                    best = Some((score, ring, images));
                }
            }
            let (_, ring, images) = best.expect("at least one orientation");
            for (m, (pose, img)) in ring.into_iter().zip(&images).enumerate() {
                ledger.add(t, img);
                poses[a * f.per_actor + m].push(pose);
            }
        }
        if !progress((t + 1) as f64 / horizon as f64) {
            return Ok(None);
        }
    }
    Ok(Some(
        poses
            .into_iter()
            .enumerate()
            .map(|(d, poses)| Trajectory { drone: d, camera, safety_radius: 0.0, poses, pitch: None, velocities: None })
            .collect(),
    ))
}
