//! The actor-formation baseline (thesis 3.9.1): a fixed number of drones per
//! actor on a circle of constant radius, separated by 2 pi / N (pi / 2 for
//! N = 2), looking at the actor, the formation's orientation chosen per step
//! from K candidates. Ignores dynamics and collisions.
//!
//! Its **flyable** variant (planner `formation-flyable`) tracks each ring drone's poses within the
//! formation's [`Formation::limits`]: from rest at its first pose, every
//! step the dynamic lattice's primitive ([`crate::plan::Segment`]) that
//! goes furthest from coasting towards the ring's next pose and velocity
//! within speed and acceleration, and the largest rest-to-rest turn
//! towards the ring's heading within the yaw limits. Its plans carry their
//! velocities, so `flight::smooth` flies them as planned and the baseline
//! is compared with the planners on what it flies. Still no collisions.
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
use glam::DVec2;

use crate::plan::fleet::evaluate::Trajectory;
use crate::plan::space::primitive::Segment;
use crate::world::{Camera, DronePose, MotionLimits, Pose2, World, wrap_angle};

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
    /// The formation drones' limits, which the flyable variant tracks its
    /// rings within (module docs).
    pub limits: MotionLimits,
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
/// 0's first), on its rings, or with `flyable` tracking them (module
/// docs). `progress(fraction)` is called after every step; when it returns
/// false planning stops and the result is `Ok(None)`.
pub fn plan(
    world: &World,
    engine: &CoverageEngine,
    f: &Formation,
    flyable: bool,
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
    let step = world.time().step;
    Ok(Some(
        poses
            .into_iter()
            .enumerate()
            .map(|(d, poses)| {
                let (poses, velocities) = if flyable {
                    let (p, v) = track(&poses, &f.limits, step);
                    (p, Some(v))
                } else {
                    (poses, None)
                };
                Trajectory { drone: d, camera, safety_radius: 0.0, poses, pitch: None, velocities }
            })
            .collect(),
    ))
}

/// One ring drone's poses `ring` (one a step of `step` seconds) tracked
/// within `limits` (module docs): the poses flown and their velocities.
fn track(ring: &[DronePose], limits: &MotionLimits, step: f64) -> (Vec<DronePose>, Vec<DVec2>) {
    let xy = |p: &DronePose| DVec2::new(p.x, p.y);
    let n = ring.len();
    // A millionth inside every limit: the flight recomputes each primitive
    // from the poses and velocities, a rounding away from these.
    let inside = 1.0 - 1e-6;
    let limits = &MotionLimits {
        max_speed: limits.max_speed * inside,
        max_yaw_rate: limits.max_yaw_rate * inside,
        max_acceleration: limits.max_acceleration * inside,
        max_yaw_acceleration: limits.max_yaw_acceleration * inside,
    };
    // The ring's own velocity at each step (central differences), as fast
    // as the limits allow.
    let ring_velocity = |k: usize| {
        let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
        let v = if b > a { (xy(&ring[b]) - xy(&ring[a])) / ((b - a) as f64 * step) } else { DVec2::ZERO };
        v.clamp_length_max(limits.max_speed)
    };
    // The largest rest-to-rest turn in a step: peak rate 2 dpsi / T,
    // acceleration 4 dpsi / T^2.
    let turn = (limits.max_yaw_rate * step / 2.0).min(limits.max_yaw_acceleration * step * step / 4.0);
    let mut poses = vec![ring[0]];
    let mut velocities = vec![DVec2::ZERO];
    for k in 1..n {
        let (here, v0) = (poses[k - 1], velocities[k - 1]);
        let p0 = xy(&here);
        let yaw = here.yaw + wrap_angle(ring[k].yaw - here.yaw).clamp(-turn, turn);
        // From coasting (no acceleration: within the limits) towards the
        // ring: the limits hold on an interval of the blend from 0, so its
        // largest is found by bisection.
        let (coast, target, v_target) = (p0 + v0 * step, xy(&ring[k]), ring_velocity(k));
        let segment = |l: f64| {
            let v1 = v0 + (v_target - v0) * l;
            (Segment::new(p0, v0, coast + (target - coast) * l, v1, here.yaw, yaw, here.z, step), v1)
        };
        let within = |l: f64| segment(l).0.within(limits);
        let blend = if within(1.0) {
            1.0
        } else {
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..50 {
                let mid = 0.5 * (lo + hi);
                if within(mid) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            lo
        };
        let (seg, v1) = segment(blend);
        let p = seg.position(step);
        poses.push(DronePose::new(p.x, p.y, here.z, yaw));
        velocities.push(v1);
    }
    (poses, velocities)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tracking_reaches_a_ring_that_jumps_within_the_limits_and_stays() {
        // The ring jumps 4 m and half a turn after the first step: the
        // tracked drone gets there within the limits (no overshoot past a
        // rounding), then holds still on it.
        let limits = MotionLimits::new(1.5, 0.8);
        let mut ring = vec![DronePose::new(0.0, 0.0, 5.0, 0.0)];
        ring.extend(std::iter::repeat_n(DronePose::new(4.0, 0.0, 5.0, std::f64::consts::PI), 19));
        let (poses, velocities) = track(&ring, &limits, 1.0);
        assert_eq!((poses.len(), velocities.len()), (20, 20));
        assert_eq!((poses[0], velocities[0]), (ring[0], DVec2::ZERO));
        for k in 1..20 {
            let (a, b) = (poses[k - 1], poses[k]);
            let seg = Segment::new(
                DVec2::new(a.x, a.y),
                velocities[k - 1],
                DVec2::new(b.x, b.y),
                velocities[k],
                a.yaw,
                b.yaw,
                5.0,
                1.0,
            );
            assert!(seg.within(&limits), "step {k}: {seg:?}");
            assert!(b.x <= 4.0 + 1e-6, "step {k}: past the ring at x = {}", b.x);
        }
        let (last, v) = (poses[19], velocities[19]);
        assert!((last.x - 4.0).abs() < 1e-6 && last.y.abs() < 1e-9 && v.length() < 1e-6, "{last:?} {v}");
        assert!(wrap_angle(last.yaw - std::f64::consts::PI).abs() < 1e-9, "turned to the ring's heading");
        // Not in one step: 4 m from rest is beyond 3 m/s^2 and 1.5 m/s.
        assert!(poses[1].x < 2.0);
    }
}
