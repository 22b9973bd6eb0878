//! Scoring trajectories with the objective: per-step view reward, its means,
//! and inter-robot conflicts (thesis 3.9.3's collision rate r_c) by the one
//! conflict rule of [`crate::plan::space::conflict`].

use crate::coverage::{CoverageEngine, Query};
use crate::error::{Error, Result};
use crate::objective::CoverageLedger;
use crate::plan::space::conflict::{Fleet, position};
use glam::DVec2;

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
    /// The horizontal velocity per pose (m/s) of a plan on the dynamic
    /// lattice: between its poses the drone flies the lattice's primitives
    /// (two phases of constant acceleration; a rest-to-rest turn), and
    /// `flight::smooth` flies exactly those. `None`: a lattice of hops,
    /// which the smoothing shapes and re-times.
    pub velocities: Option<Vec<DVec2>>,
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

    /// The flight from pose `k` to pose `k + 1`, `step` seconds: the
    /// dynamic lattice's primitive between the two poses and their
    /// velocities, or from rest to rest on a lattice of hops (the straight
    /// move; `flight::smooth` shapes those plans). `None` past the last pose.
    pub fn segment(&self, k: usize, step: f64) -> Option<crate::plan::space::primitive::Segment> {
        let (a, b) = (self.poses.get(k)?, self.poses.get(k + 1)?);
        let v = |t: usize| self.velocities.as_ref().and_then(|v| v.get(t)).copied().unwrap_or(DVec2::ZERO);
        Some(crate::plan::space::primitive::Segment::new(
            DVec2::new(a.x, a.y),
            v(k),
            DVec2::new(b.x, b.y),
            v(k + 1),
            a.yaw,
            b.yaw,
            a.z,
            step,
        ))
    }

    /// The camera's pitch at step `t` (radians below the horizon): the
    /// pose's own pitch when there is one, else pi/2 less the mount's tilt.
    pub fn pitch_at(&self, t: usize) -> f64 {
        match self.pitch.as_ref().and_then(|p| p.get(t)) {
            Some(&pitch) => pitch,
            None => std::f64::consts::FRAC_PI_2 - self.camera.tilt,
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

/// A camera's intrinsics as a host states them; the tilt comes from the
/// drone's mount or from the poses' pitch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsics {
    /// Focal length, pixels.
    pub focal_px: f64,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Principal point from the top-left corner, pixels; `None`: the centre.
    pub principal_point: Option<DVec2>,
}

/// A trajectory as a host (a plan file, a C caller) gives it: what it says
/// of its camera and radius, the rest taken from the world on
/// [`Trajectory::flown`].
#[derive(Debug, Clone, PartialEq)]
pub struct Flown {
    /// The world drone that flew it (its camera and radius are the defaults).
    pub drone: usize,
    /// Its own intrinsics, if it states them.
    pub intrinsics: Option<Intrinsics>,
    /// Its own safety radius, metres, if it states one.
    pub safety_radius: Option<f64>,
    /// One pose per step.
    pub poses: Vec<DronePose>,
    /// One gimbal pitch per pose, if it states them.
    pub pitch: Option<Vec<f64>>,
    /// One horizontal velocity per pose (m/s), for a plan on the dynamic
    /// lattice ([`Trajectory::velocities`]).
    pub velocities: Option<Vec<DVec2>>,
}

impl Trajectory {
    /// The trajectory `f` (number `k`, for error paths) on `world`: its
    /// intrinsics, else the world drone's camera, else `default_camera`
    /// (e.g. a formation file's); the mount's tilt unless every pose has a
    /// pitch; its radius, else the world drone's (0 without one). Validated
    /// against the world's horizon.
    pub fn flown(world: &World, k: usize, f: Flown, default_camera: Option<Camera>) -> Result<Trajectory> {
        let drone = world.drones().get(f.drone);
        let mount = drone.map(|d| d.camera).or(default_camera);
        let camera = match (f.intrinsics, mount) {
            // Without a mount, every pose's pitch sets the tilt.
            (Some(c), m) if m.is_some() || f.pitch.is_some() => {
                let mut cam = Camera::new(c.focal_px, c.width, c.height, m.map_or(0.0, |m| m.tilt));
                if let Some(p) = c.principal_point {
                    cam.principal_point = p;
                }
                cam
            }
            (None, Some(m)) => m,
            _ => {
                return Err(Error::invalid(
                    format!("trajectories[{k}].drone"),
                    f.drone,
                    format!(
                        "the world has {} drones: give the trajectory a camera (focal, width, height) and a pitch per pose",
                        world.drones().len()
                    ),
                ));
            }
        };
        let tr = Trajectory {
            drone: f.drone,
            camera,
            safety_radius: f.safety_radius.unwrap_or(drone.map_or(0.0, |d| d.safety_radius)),
            poses: f.poses,
            pitch: f.pitch,
            velocities: f.velocities,
        };
        tr.validate(k, world.time().horizon)?;
        Ok(tr)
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
    /// Per global face, its term of the view reward (sqrt of its summed
    /// PPA) averaged over the steps: they sum to `mean_view_reward`. A
    /// skinned character's faces are its body parts, so this says which
    /// part the plan films how well.
    pub face_reward: Vec<f64>,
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
    let face_reward: Vec<f64> = (0..world.face_count())
        .map(|g| (0..horizon).map(|t| ledger.ppa(t, g).sqrt()).sum::<f64>() / horizon as f64)
        .collect();
    let mean = per_step.iter().sum::<f64>() / horizon as f64;
    let positions: Vec<Vec<_>> = trajectories.iter().map(|tr| tr.poses.iter().map(position).collect()).collect();
    let radii: Vec<f64> = trajectories.iter().map(|tr| tr.safety_radius).collect();
    let velocities: Vec<Option<Vec<DVec2>>> = trajectories.iter().map(|tr| tr.velocities.clone()).collect();
    let step = world.time().step;
    let fleet = Fleet { grid: world.map().grid(), positions: &positions, radii: &radii, velocities: &velocities, step };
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
        face_reward,
    })
}
