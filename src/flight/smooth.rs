//! Smooth, time-parameterised trajectories within the drones' limits, checked
//! densely for clearance.
//!
//! A plan is a lattice path: one pose per step, one-cell hops and heading
//! jumps. [`smooth`] turns the plans of a fleet into trajectories a flight
//! controller or a DCC timeline can follow:
//!
//! - **Shape.** Per drone and per axis (x, y, z, the unwrapped yaw and the
//!   camera pitch), a piecewise quintic through the step poses that minimises
//!   the integral of squared jerk (a minimum-jerk spline). The interior knots'
//!   velocities and accelerations are the optimum (one block-tridiagonal
//!   solve per axis with nalgebra's 2x2 blocks), so the curve is C4 at free
//!   knots and C2 at pinned ones; every trajectory starts and ends at rest.
//!   Where the plan stays in its cell, the position stops at both knots of
//!   that step instead of overshooting, so a hold is a hover; yaw and pitch
//!   stay free through their holds (a turn between two holds spreads over
//!   the steps around it instead of a stop-and-go pan at twice the rate,
//!   at the price of a little anticipation).
//! - **Passing through.** Each step pose is a knot: the smooth path passes
//!   through every step pose exactly (to rounding), at its knot time.
//! - **Limits.** Speed (3D), acceleration (3D) and yaw rate, measured at
//!   [`LIMIT_SAMPLES`] + 1 points per segment, stay within [`LIMIT_MARGIN`]
//!   of each drone's limits. Per segment the speed is a quartic and the
//!   acceleration a cubic in time, so between measuring points h = 1/48
//!   apart they can exceed the measured peak by at most h^2/8 times their
//!   second derivative, which Markov's inequality bounds by 1.74 % (speed,
//!   yaw rate) and 0.52 % (acceleration) of the peak: under the 2 % margin.
//!   Finite differences of any sampling are averages of the derivatives,
//!   so they stay within the limits themselves. Where a limit would be broken, the segment is
//!   stretched in time: velocity scales with 1 / duration and acceleration
//!   with its square. Re-timing is **fleet-wide**: all drones share the knot
//!   times, so they keep reaching step k together, as their plans (and the
//!   conflict rule between them) assume. After stretching, segments with
//!   slack are shortened again where knots lag, to catch up with the plan's
//!   clock (no knot ever runs ahead of its step time). The lag of each knot behind its step time is
//!   reported ([`Smoothed::lag`]).
//! - **Clearance.** Every drone is sampled every `check_interval` (0.05 s)
//!   against the map's edge, the height-map boxes and set meshes (with the
//!   drone's safety radius, by the planner's rules), the actors at the same
//!   instant (linearly interpolated between their step poses; horizontal
//!   distance against the two radii) and the other drones (3D distance
//!   against the summed radii). Where a segment breaks clearance, the
//!   smoothing falls back locally: the drone stops at both of that segment's
//!   knots, which makes the segment the straight move between the two cell
//!   centres, the move the planner checked against the set
//!   ([`SmoothTrajectory::fallback_segments`]). Lag is not undone by it:
//!   the actors keep their script's clock, so a lagging drone can come too
//!   close to one even on a straight move, and that fails.
//!   What still fails then is returned as an error
//!   ([`OnViolation::Refuse`], the default) or listed in
//!   [`Smoothed::violations`] ([`OnViolation::Flag`]); never silently.

use std::f64::consts::{FRAC_PI_2, TAU};
use std::fmt;
use std::sync::OnceLock;
use std::time::Instant;

use glam::DVec3;
use nalgebra::{Matrix2, Matrix6, Vector2, Vector6};

use crate::error::{Error, Result};
use crate::plan::fleet::evaluate::Trajectory;
use crate::plan::space::constraints::{PointBreach, PointRules, point_breaches};
use crate::plan::space::primitive::Segment;
use crate::world::{Camera, DronePose, MotionLimits, World, unwrap_towards};

/// The default spacing of the clearance checks, seconds.
pub const DEFAULT_CHECK_INTERVAL: f64 = crate::plan::space::primitive::CHECK_SPACING;
/// The default sample rate of exports, Hz.
pub const DEFAULT_SAMPLE_RATE: f64 = 20.0;
/// The share of each limit the smoothed trajectory may use, as measured at
/// [`LIMIT_SAMPLES`] points per segment; the rest covers what lies between
/// the measuring points.
pub const LIMIT_MARGIN: f64 = 0.98;
/// Intervals per segment for measuring the limits (so `LIMIT_SAMPLES + 1`
/// points, the knots included).
pub const LIMIT_SAMPLES: usize = 48;
/// Most clearance samples one call may check (drones times samples): a
/// request beyond it is refused before allocating.
pub const MAX_CHECK_SAMPLES: f64 = 5.0e7;
/// The longest smoothed trajectory accepted, seconds (about 115 days):
/// limits so small that meeting them takes longer are an error.
pub const MAX_DURATION: f64 = 1e7;
/// Most rounds of clearance fallbacks (each pins every violating segment).
const MAX_FALLBACK_ROUNDS: usize = 16;
/// Most samples one call to [`SmoothTrajectory::samples`] may return.
pub const MAX_SAMPLES: usize = 50_000_000;
/// Most re-timing rounds before the fleet's timing is scaled as a whole
/// (which meets the limits exactly, see [`smooth`]).
const MAX_RETIME_ROUNDS: usize = 60;
/// A knot later than its step time by more than this counts as lagging.
pub const LAG_TOLERANCE: f64 = 1e-3;
/// Two knot values closer than this are a hold.
const HOLD_EPSILON: f64 = 1e-9;

/// What to do with a trajectory that fails its clearance check after the
/// fallbacks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OnViolation {
    /// Return an error naming the first violation (the default).
    #[default]
    Refuse,
    /// Return the trajectories, with every violation in
    /// [`Smoothed::violations`] and [`Smoothed::is_clear`] false.
    Flag,
}

/// Limits that replace the drones' own (each `None`: the drone's).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LimitOverrides {
    /// m/s.
    pub max_speed: Option<f64>,
    /// m/s^2.
    pub max_acceleration: Option<f64>,
    /// rad/s.
    pub max_yaw_rate: Option<f64>,
}

/// Settings of [`smooth`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothSettings {
    /// Limits replacing the drones' own.
    pub limits: LimitOverrides,
    /// Spacing of the clearance checks, seconds (default 0.05).
    pub check_interval: f64,
    /// Error or flag on a failed clearance check.
    pub on_violation: OnViolation,
    /// Shorten segments with slack after stretching, to catch up with the
    /// plan's clock (default true).
    pub catch_up: bool,
}

impl Default for SmoothSettings {
    fn default() -> Self {
        SmoothSettings {
            limits: LimitOverrides::default(),
            check_interval: DEFAULT_CHECK_INTERVAL,
            on_violation: OnViolation::Refuse,
            catch_up: true,
        }
    }
}

/// One sample of a smoothed trajectory, in the world's frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Seconds since the plan's start.
    pub t: f64,
    /// Metres.
    pub x: f64,
    /// Metres.
    pub y: f64,
    /// Metres (altitude above the ground plane z = 0).
    pub z: f64,
    /// Heading, radians, 0 along +x, counter-clockwise; unwrapped (continuous, not reduced to [0, 2 pi)).
    pub yaw: f64,
    /// Camera angle below the horizon, radians.
    pub pitch: f64,
    /// Velocity, m/s.
    pub vx: f64,
    /// Velocity, m/s.
    pub vy: f64,
    /// Velocity, m/s.
    pub vz: f64,
    /// Acceleration, m/s^2.
    pub ax: f64,
    /// Acceleration, m/s^2.
    pub ay: f64,
    /// Acceleration, m/s^2.
    pub az: f64,
    /// Yaw rate, rad/s.
    pub yaw_rate: f64,
}

impl Sample {
    /// The position, metres.
    pub fn position(&self) -> DVec3 {
        DVec3::new(self.x, self.y, self.z)
    }

    /// The speed (3D), m/s.
    pub fn speed(&self) -> f64 {
        DVec3::new(self.vx, self.vy, self.vz).length()
    }

    /// The acceleration's magnitude (3D), m/s^2.
    pub fn acceleration(&self) -> f64 {
        DVec3::new(self.ax, self.ay, self.az).length()
    }
}

/// What a sample came too close to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViolationKind {
    /// It left the map.
    Map,
    /// A height-map box or a set mesh.
    Set,
    /// Actor `index`.
    Actor(usize),
    /// The drone of trajectory `index`.
    Drone(usize),
}

/// One failed clearance check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Violation {
    /// The trajectory (index into [`Smoothed::trajectories`]).
    pub trajectory: usize,
    /// Seconds since the start.
    pub time: f64,
    /// What it came too close to.
    pub kind: ViolationKind,
    /// The distance, metres (negative: inside a height-map box).
    pub distance: f64,
    /// The distance it needs, metres.
    pub required: f64,
    /// Where the drone was.
    pub position: DVec3,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        let p = self.position;
        let what = match self.kind {
            ViolationKind::Map => {
                return write!(
                    f,
                    "trajectory {} leaves the map at t = {:.2} s at ({:.2}, {:.2}, {:.2})",
                    self.trajectory, self.time, p.x, p.y, p.z
                );
            }
            ViolationKind::Set => "the set".to_string(),
            ViolationKind::Actor(a) => format!("actor {a}"),
            ViolationKind::Drone(d) => format!("trajectory {d}'s drone"),
        };
        write!(
            f,
            "trajectory {} at t = {:.2} s at ({:.2}, {:.2}, {:.2}) is {:.3} m from {what} (needs {:.3} m)",
            self.trajectory, self.time, p.x, p.y, p.z, self.distance, self.required
        )
    }
}

/// One drone's smoothed trajectory: per axis, a quintic per segment.
#[derive(Debug, Clone, PartialEq)]
pub struct SmoothTrajectory {
    /// The drone (as in the plan's trajectory).
    pub drone: usize,
    /// Its camera (the tilt is the samples' pitch).
    pub camera: Camera,
    /// Its safety radius, metres.
    pub safety_radius: f64,
    /// The limits it was smoothed to.
    pub limits: MotionLimits,
    /// Segments (step k to k + 1) where the clearance check made it stop at
    /// both knots and fly the straight move.
    pub fallback_segments: Vec<usize>,
    /// The knot times (one per step), shared by the fleet.
    knots: Vec<f64>,
    /// The knot values per axis: x, y, z, unwrapped yaw, pitch.
    values: [Vec<f64>; AXES],
    /// Which knots stop each axis (velocity and acceleration 0).
    pinned: [Vec<bool>; AXES],
    /// Per axis and segment, the quintic's coefficients in s = (t - t_k) / T_k.
    coefficients: [Vec<[f64; 6]>; AXES],
    /// A plan on the dynamic lattice: its own primitives, flown as planned
    /// (then `coefficients` is empty and the knots are the step times).
    primitives: Vec<Segment>,
}

const AXES: usize = 5;
const YAW: usize = 3;
const PITCH: usize = 4;

impl SmoothTrajectory {
    /// The knot times, seconds: when the trajectory passes step k's pose.
    pub fn knot_times(&self) -> &[f64] {
        &self.knots
    }

    /// The end, seconds (it hovers at the last pose afterwards).
    pub fn duration(&self) -> f64 {
        *self.knots.last().unwrap_or(&0.0)
    }

    /// The sample at time `t` (clamped to the trajectory: at rest before 0
    /// and after the end).
    pub fn sample(&self, t: f64) -> Sample {
        let n = self.knots.len();
        if !self.primitives.is_empty() {
            return self.sample_primitive(t);
        }
        let mut out = [[0.0; 3]; AXES];
        if n < 2 || t <= 0.0 || t >= self.duration() {
            let k = if n < 2 || t <= 0.0 { 0 } else { n - 1 };
            for (a, o) in out.iter_mut().enumerate() {
                o[0] = self.values[a][k];
            }
        } else {
            let s = self.knots.partition_point(|&k| k <= t).clamp(1, n - 1) - 1;
            let dur = self.knots[s + 1] - self.knots[s];
            let u = ((t - self.knots[s]) / dur).clamp(0.0, 1.0);
            for (a, o) in out.iter_mut().enumerate() {
                *o = eval(&self.coefficients[a][s], u, dur);
            }
        }
        Sample {
            t,
            x: out[0][0],
            y: out[1][0],
            z: out[2][0],
            yaw: out[YAW][0],
            pitch: out[PITCH][0].clamp(-FRAC_PI_2, FRAC_PI_2),
            vx: out[0][1],
            vy: out[1][1],
            vz: out[2][1],
            ax: out[0][2],
            ay: out[1][2],
            az: out[2][2],
            yaw_rate: out[YAW][1],
        }
    }

    /// [`SmoothTrajectory::sample`] of a plan flown by its primitives.
    fn sample_primitive(&self, t: f64) -> Sample {
        let n = self.knots.len();
        let t_in = t.clamp(0.0, self.duration());
        let s = self.knots.partition_point(|&k| k <= t_in).clamp(1, n - 1) - 1;
        let g = &self.primitives[s];
        // Before the start and after the end the drone holds (at rest: a
        // plan's first and last states may move, the flight ends there).
        let tau = t_in - self.knots[s];
        let held = t <= 0.0 || t >= self.duration();
        let p = g.position(tau);
        let (v, a, w) = if held {
            (glam::DVec2::ZERO, glam::DVec2::ZERO, 0.0)
        } else {
            (g.velocity(tau), g.acceleration(tau), g.yaw_rate(tau))
        };
        let u = (tau / g.duration).clamp(0.0, 1.0);
        let pitch = self.values[PITCH][s] + u * (self.values[PITCH][s + 1] - self.values[PITCH][s]);
        Sample {
            t,
            x: p.x,
            y: p.y,
            z: p.z,
            yaw: g.yaw(tau),
            pitch: pitch.clamp(-FRAC_PI_2, FRAC_PI_2),
            vx: v.x,
            vy: v.y,
            vz: 0.0,
            ax: a.x,
            ay: a.y,
            az: 0.0,
            yaw_rate: w,
        }
    }

    /// Whether this trajectory flies its plan's own primitives (a plan on
    /// the dynamic lattice): no shaping, no re-timing.
    pub fn flies_primitives(&self) -> bool {
        !self.primitives.is_empty()
    }

    /// How many samples [`SmoothTrajectory::samples`] returns at `rate` Hz
    /// (an error for a rate that is not finite and > 0, or past
    /// [`MAX_SAMPLES`]), without making them.
    pub fn sample_count(&self, rate: f64) -> Result<usize> {
        if !(rate.is_finite() && rate > 0.0) {
            return Err(Error::invalid("rate", rate, "must be a finite number of Hz > 0"));
        }
        let n = (self.duration() * rate).floor() + 2.0;
        if n.is_nan() || n > MAX_SAMPLES as f64 {
            return Err(Error::invalid(
                "rate",
                rate,
                format!("{:.1} s at this rate is more than {MAX_SAMPLES} samples", self.duration()),
            ));
        }
        let bytes = n * std::mem::size_of::<Sample>() as f64;
        crate::budget::check_one("sampling the smoothed trajectory", "rate", rate, &format!("for {n} samples"), bytes)?;
        Ok(sample_time_iter(self.duration(), rate).count())
    }

    /// Samples at `rate` Hz from 0 to the end, the end included (so the
    /// last interval may be shorter); errors as [`SmoothTrajectory::sample_count`].
    pub fn samples(&self, rate: f64) -> Result<Vec<Sample>> {
        Ok(self.sample_iter(rate)?.collect())
    }

    /// [`SmoothTrajectory::samples`] one at a time, for a caller that
    /// writes them into its own buffer.
    pub fn sample_iter(&self, rate: f64) -> Result<impl Iterator<Item = Sample> + '_> {
        self.sample_count(rate)?;
        Ok(sample_time_iter(self.duration(), rate).map(|t| self.sample(t)))
    }

    /// The samples at the knots (one per step).
    pub fn knot_samples(&self) -> Vec<Sample> {
        let n = self.knots.len();
        (0..n)
            .map(|k| {
                // At the knot itself: the segment's value at s = 0 (or 1 at the end) is the step pose exactly.
                let mut s = self.sample(self.knots[k]);
                s.x = self.values[0][k];
                s.y = self.values[1][k];
                s.z = self.values[2][k];
                s.yaw = self.values[YAW][k];
                s.pitch = self.values[PITCH][k];
                s
            })
            .collect()
    }
}

/// The times `0, 1/rate, ...` up to `duration`, and `duration` itself
/// (unless the last is within 1e-9 s of it). The caller bounds
/// `duration * rate`.
pub fn sample_times(duration: f64, rate: f64) -> Vec<f64> {
    sample_time_iter(duration, rate).collect()
}

/// [`sample_times`] without the vector.
fn sample_time_iter(duration: f64, rate: f64) -> impl Iterator<Item = f64> {
    let n = (duration * rate).floor().max(0.0) as usize;
    let last = n as f64 / rate;
    (0..=n).map(move |i| i as f64 / rate).chain((duration - last > 1e-9).then_some(duration))
}

/// The smoothed trajectories of a fleet.
#[derive(Debug, Clone, PartialEq)]
pub struct Smoothed {
    /// One per plan trajectory, in its order.
    pub trajectories: Vec<SmoothTrajectory>,
    /// The plan's step, seconds.
    pub step: f64,
    /// The knot times, shared by every trajectory.
    pub knot_times: Vec<f64>,
    /// The failed clearance checks left after the fallbacks, in time order
    /// (empty when clear; only with [`OnViolation::Flag`]); the first
    /// [`MAX_VIOLATIONS_KEPT`] of them.
    pub violations: Vec<Violation>,
    /// How many failed clearance checks there are (one sample can fail
    /// several: a box and a mesh, two actors).
    pub violation_count: usize,
    /// Re-timing rounds taken.
    pub rounds: usize,
    /// Whether the timing had to be scaled as a whole to meet the limits.
    pub scaled: bool,
    /// Smoothing time, seconds.
    pub wall_seconds: f64,
}

impl Smoothed {
    /// Whether every clearance check passed.
    pub fn is_clear(&self) -> bool {
        self.violation_count == 0
    }

    /// The plan's own duration, seconds ((steps - 1) x step).
    pub fn plan_duration(&self) -> f64 {
        self.knot_times.len().saturating_sub(1) as f64 * self.step
    }

    /// Per knot, how far it lags its step time, seconds (>= 0).
    pub fn lag(&self) -> Vec<f64> {
        self.knot_times.iter().enumerate().map(|(k, &t)| (t - k as f64 * self.step).max(0.0)).collect()
    }

    /// The largest lag, seconds.
    pub fn max_lag(&self) -> f64 {
        self.lag().into_iter().fold(0.0, f64::max)
    }

    /// Per segment, its duration over the plan's step (1: not re-timed).
    pub fn stretch(&self) -> Vec<f64> {
        self.knot_times.windows(2).map(|w| (w[1] - w[0]) / self.step).collect()
    }

    /// Segments whose duration differs from the plan's step.
    pub fn retimed_segments(&self) -> usize {
        self.stretch().iter().filter(|&&s| (s - 1.0).abs() > 1e-9).count()
    }

    /// The end of the trajectories, seconds.
    pub fn duration(&self) -> f64 {
        *self.knot_times.last().unwrap_or(&0.0)
    }

    /// The poses at the plan's step times (not the knots: where the drones
    /// are when the plan meant them to film), with the camera pitch of each,
    /// to score with [`crate::plan::evaluate`].
    pub fn step_trajectories(&self) -> Vec<Trajectory> {
        let horizon = self.knot_times.len();
        self.trajectories
            .iter()
            .map(|tr| {
                let samples: Vec<Sample> = (0..horizon).map(|k| tr.sample(k as f64 * self.step)).collect();
                Trajectory {
                    drone: tr.drone,
                    camera: tr.camera,
                    safety_radius: tr.safety_radius,
                    poses: samples.iter().map(|s| DronePose::new(s.x, s.y, s.z, s.yaw.rem_euclid(TAU))).collect(),
                    pitch: Some(samples.iter().map(|s| s.pitch).collect()),
                    velocities: None,
                }
            })
            .collect()
    }

    /// The report as JSON: timing, lag, fallbacks, violations.
    pub fn report_json(&self) -> serde_json::Value {
        let lag = self.lag();
        let lagging: Vec<serde_json::Value> = lag
            .iter()
            .enumerate()
            .filter(|&(_, &l)| l > LAG_TOLERANCE)
            .map(|(k, &l)| serde_json::json!({"step": k, "lag": l}))
            .collect();
        serde_json::json!({
            "clear": self.is_clear(),
            "duration": self.duration(),
            "plan_duration": self.plan_duration(),
            "violation_count": self.violation_count,
            "max_lag": self.max_lag(),
            "retimed_segments": self.retimed_segments(),
            "segments": self.knot_times.len().saturating_sub(1),
            "scaled": self.scaled,
            "rounds": self.rounds,
            "wall_seconds": self.wall_seconds,
            "knot_times": self.knot_times,
            "lagging_steps": lagging,
            "drones": self.trajectories.iter().map(|t| serde_json::json!({
                "drone": t.drone,
                "max_speed": t.limits.max_speed,
                "max_acceleration": t.limits.max_acceleration,
                "max_yaw_rate": t.limits.max_yaw_rate,
                "fallback_segments": t.fallback_segments,
            })).collect::<Vec<_>>(),
            "violations": self.violations.iter().map(|v| serde_json::json!({
                "trajectory": v.trajectory,
                "time": v.time,
                "kind": match v.kind {
                    ViolationKind::Map => "map".to_string(),
                    ViolationKind::Set => "set".to_string(),
                    ViolationKind::Actor(_) => "actor".to_string(),
                    ViolationKind::Drone(_) => "drone".to_string(),
                },
                "other": match v.kind {
                    ViolationKind::Actor(i) | ViolationKind::Drone(i) => Some(i),
                    _ => None,
                },
                "distance": v.distance,
                "required": v.required,
                "position": [v.position.x, v.position.y, v.position.z],
            })).collect::<Vec<_>>(),
        })
    }
}

/// Value, first and second time derivative of a quintic segment at `u` in
/// [0, 1] of a segment `dur` seconds long.
fn eval(c: &[f64; 6], u: f64, dur: f64) -> [f64; 3] {
    let p = c[0] + u * (c[1] + u * (c[2] + u * (c[3] + u * (c[4] + u * c[5]))));
    let d = c[1] + u * (2.0 * c[2] + u * (3.0 * c[3] + u * (4.0 * c[4] + u * 5.0 * c[5])));
    let dd = 2.0 * c[2] + u * (6.0 * c[3] + u * (12.0 * c[4] + u * 20.0 * c[5]));
    [p, d / dur, dd / (dur * dur)]
}

/// The unit-interval quintic: `A` maps the boundary vector
/// `[p0, p0', p0'', p1, p1', p1'']` (derivatives in s) to the coefficients,
/// and `K` is the jerk cost `integral of p'''(s)^2 ds` as a quadratic form of
/// that vector.
fn unit_quintic() -> &'static (Matrix6<f64>, Matrix6<f64>) {
    static UNIT: OnceLock<(Matrix6<f64>, Matrix6<f64>)> = OnceLock::new();
    UNIT.get_or_init(|| {
        #[rustfmt::skip]
        let m = Matrix6::new(
            1.0, 0.0, 0.0, 0.0, 0.0, 0.0,
            0.0, 1.0, 0.0, 0.0, 0.0, 0.0,
            0.0, 0.0, 2.0, 0.0, 0.0, 0.0,
            1.0, 1.0, 1.0, 1.0, 1.0, 1.0,
            0.0, 1.0, 2.0, 3.0, 4.0, 5.0,
            0.0, 0.0, 2.0, 6.0, 12.0, 20.0,
        );
        let a = m.try_inverse().expect("the unit quintic's boundary matrix is invertible");
        // integral over [0, 1] of (d3 s^i)(d3 s^j) = i!/(i-3)! j!/(j-3)! / (i + j - 5).
        let falling = |i: usize| (i * (i - 1) * (i - 2)) as f64;
        let q =
            Matrix6::from_fn(|i, j| if i < 3 || j < 3 { 0.0 } else { falling(i) * falling(j) / (i + j - 5) as f64 });
        (a, a.transpose() * q * a)
    })
}

/// One axis through `values` at knots `durations` apart: the minimum-jerk
/// quintic spline, at rest at the ends and at every pinned knot. Returns
/// the coefficients per segment.
fn solve_axis(values: &[f64], durations: &[f64], h: &[Matrix6<f64>], pinned: &[bool]) -> Vec<[f64; 6]> {
    let n = values.len();
    if n < 2 {
        return Vec::new();
    }
    let (a_unit, _) = unit_quintic();
    let free = |k: usize| k != 0 && k != n - 1 && !pinned[k];
    // Block-tridiagonal system over the knots' (v, a): diagonal blocks,
    // upper blocks (k to k + 1), right-hand sides; pinned knots read x = 0.
    let mut diag = vec![Matrix2::identity(); n];
    let mut upper = vec![Matrix2::zeros(); n];
    let mut rhs = vec![Vector2::zeros(); n];
    for k in 0..n {
        if !free(k) {
            continue;
        }
        let mut dk = Matrix2::zeros();
        let mut rk = Vector2::zeros();
        if k > 0 {
            let hs = &h[k - 1];
            dk += hs.fixed_view::<2, 2>(4, 4);
            rk -= hs.fixed_view::<2, 1>(4, 0) * values[k - 1] + hs.fixed_view::<2, 1>(4, 3) * values[k];
        }
        if k + 1 < n {
            let hs = &h[k];
            dk += hs.fixed_view::<2, 2>(1, 1);
            rk -= hs.fixed_view::<2, 1>(1, 0) * values[k] + hs.fixed_view::<2, 1>(1, 3) * values[k + 1];
            if free(k + 1) {
                upper[k] = hs.fixed_view::<2, 2>(1, 4).into_owned();
            }
        }
        diag[k] = dk;
        rhs[k] = rk;
    }
    // Block Thomas: the system is symmetric positive definite, so no pivoting.
    let mut c_prime = vec![Matrix2::zeros(); n];
    let mut d_prime = vec![Vector2::zeros(); n];
    for k in 0..n {
        let (m, r) = if k == 0 {
            (diag[0], rhs[0])
        } else {
            let lower = upper[k - 1].transpose();
            (diag[k] - lower * c_prime[k - 1], rhs[k] - lower * d_prime[k - 1])
        };
        let inv = m.try_inverse().unwrap_or_else(Matrix2::identity);
        c_prime[k] = inv * upper[k];
        d_prime[k] = inv * r;
    }
    let mut x = vec![Vector2::zeros(); n];
    x[n - 1] = d_prime[n - 1];
    for k in (0..n - 1).rev() {
        x[k] = d_prime[k] - c_prime[k] * x[k + 1];
    }
    for (k, xk) in x.iter_mut().enumerate() {
        if !free(k) {
            *xk = Vector2::zeros();
        }
    }
    (0..n - 1)
        .map(|s| {
            let t = durations[s];
            let beta = Vector6::new(
                values[s],
                t * x[s][0],
                t * t * x[s][1],
                values[s + 1],
                t * x[s + 1][0],
                t * t * x[s + 1][1],
            );
            let c = a_unit * beta;
            [c[0], c[1], c[2], c[3], c[4], c[5]]
        })
        .collect()
}

/// Per segment, the jerk cost of its boundary vector b = [p0, v0, a0, p1,
/// v1, a1] is b' H b with H = D K D / T^5, D = diag(1, T, T^2, 1, T, T^2);
/// the same for every axis and drone of one timing.
fn segment_costs(durations: &[f64]) -> Vec<Matrix6<f64>> {
    let (_, k_unit) = unit_quintic();
    durations
        .iter()
        .map(|&t| {
            let d = [1.0, t, t * t, 1.0, t, t * t];
            let scale = t.powi(5);
            Matrix6::from_fn(|i, j| k_unit[(i, j)] * d[i] * d[j] / scale)
        })
        .collect()
}

/// The drone's limits with the overrides, checked (positive and finite).
fn effective_limits(world: &World, k: usize, tr: &Trajectory, o: &LimitOverrides) -> Result<MotionLimits> {
    let own = world.drones().get(tr.drone).map(|d| d.limits);
    let pick = |name: &str, over: Option<f64>, own: Option<f64>| -> Result<f64> {
        let v = over.or(own).ok_or_else(|| {
            Error::invalid(
                format!("limits.{name}"),
                "missing",
                format!(
                    "trajectories[{k}] flies drone {} and the world has no such drone to take limits from: give {name}",
                    tr.drone
                ),
            )
        })?;
        if !(v.is_finite() && v > 0.0) {
            let field =
                if over.is_some() { format!("limits.{name}") } else { format!("drones[{}].limits.{name}", tr.drone) };
            return Err(Error::invalid(field, v, "smoothing needs a finite limit > 0"));
        }
        Ok(v)
    };
    Ok(MotionLimits {
        max_speed: pick("max_speed", o.max_speed, own.map(|l| l.max_speed))?,
        max_yaw_rate: pick("max_yaw_rate", o.max_yaw_rate, own.map(|l| l.max_yaw_rate))?,
        // A drone the world does not have (a formation's) states no
        // acceleration either: the drone model's default is a fair guess.
        max_acceleration: pick(
            "max_acceleration",
            o.max_acceleration,
            Some(own.map_or(crate::world::DEFAULT_MAX_ACCELERATION, |l| l.max_acceleration)),
        )?,
        max_yaw_acceleration: own.map_or(crate::world::DEFAULT_MAX_YAW_ACCELERATION, |l| l.max_yaw_acceleration),
    })
}

impl SmoothSettings {
    /// Checks the settings.
    pub fn validate(&self) -> Result<()> {
        if !(self.check_interval.is_finite() && (1e-4..=1.0).contains(&self.check_interval)) {
            return Err(Error::invalid(
                "check_interval",
                self.check_interval,
                "must be within [1e-4, 1] seconds (longer would hardly check)",
            ));
        }
        for (name, v) in [
            ("limits.max_speed", self.limits.max_speed),
            ("limits.max_acceleration", self.limits.max_acceleration),
            ("limits.max_yaw_rate", self.limits.max_yaw_rate),
        ] {
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.0) {
                    return Err(Error::invalid(name, v, "must be finite and > 0"));
                }
            }
        }
        Ok(())
    }
}

/// Per segment, how far the fleet exceeds its limits there: the factor by
/// which the segment's duration must grow (<= 1: within the limits, and by
/// how much it could shrink).
fn segment_ratios(trs: &[SmoothTrajectory], durations: &[f64]) -> Vec<f64> {
    let mut ratio = vec![0.0f64; durations.len()];
    for tr in trs {
        let l = tr.limits;
        let (vmax, amax, wmax) =
            (l.max_speed * LIMIT_MARGIN, l.max_acceleration * LIMIT_MARGIN, l.max_yaw_rate * LIMIT_MARGIN);
        for (s, (&dur, r)) in durations.iter().zip(ratio.iter_mut()).enumerate() {
            for i in 0..=LIMIT_SAMPLES {
                let u = i as f64 / LIMIT_SAMPLES as f64;
                let [x, y, z, yaw] = [0, 1, 2, YAW].map(|a| eval(&tr.coefficients[a][s], u, dur));
                let v = DVec3::new(x[1], y[1], z[1]).length();
                let a = DVec3::new(x[2], y[2], z[2]).length();
                // NaN (from coefficients that overflowed) must read as over
                // the limits, not be dropped by f64::max.
                for x in [v / vmax, (a / amax).sqrt(), yaw[1].abs() / wmax] {
                    if x.is_nan() {
                        *r = f64::INFINITY;
                    } else if x > *r {
                        *r = x;
                    }
                }
            }
        }
    }
    ratio
}

fn knots_of(durations: &[f64]) -> Vec<f64> {
    let mut knots = Vec::with_capacity(durations.len() + 1);
    let mut t = 0.0;
    knots.push(t);
    for d in durations {
        t += d;
        knots.push(t);
    }
    knots
}

fn solve_all(trs: &mut [SmoothTrajectory], durations: &[f64]) {
    let knots = knots_of(durations);
    let h = segment_costs(durations);
    for tr in trs {
        for a in 0..AXES {
            tr.coefficients[a] = solve_axis(&tr.values[a], durations, &h, &tr.pinned[a]);
        }
        tr.knots.clone_from(&knots);
    }
}

/// Re-times `durations` (stretching only) until the fleet meets its limits;
/// returns the rounds taken and whether it had to scale the whole timing.
///
/// With every trajectory at rest at its ends and pins, scaling all
/// durations by `s` scales velocities by `1/s` and accelerations by `1/s^2`
/// exactly, so the worst ratio `R` of the timing given meets the limits
/// when applied to every segment. Each segment is stretched by its own
/// ratio instead (a lattice path breaks its limits in a few places), but
/// never past `R` times its given duration: the knots a segment shares with
/// its neighbours may keep its ratio up while the neighbours are the cause,
/// and a segment at its cap is where the uniform timing would put it.
fn retime(trs: &mut [SmoothTrajectory], durations: &mut [f64]) -> Result<(usize, bool)> {
    solve_all(trs, durations);
    let first = segment_ratios(trs, durations);
    let worst = first.iter().copied().fold(0.0, f64::max);
    if !worst.is_finite() {
        return Err(Error::infeasible(
            "limits",
            "the smoothed trajectory's limits could not be met (a non-finite speed)",
        ));
    }
    if worst <= 1.0 {
        return Ok((0, false));
    }
    let cap: Vec<f64> = durations.iter().map(|d| d * worst * (1.0 + 1e-9)).collect();
    let mut ratio = first;
    for round in 1..=MAX_RETIME_ROUNDS {
        let before = durations.to_vec();
        for s in 0..durations.len() {
            let r = ratio[s];
            if r <= 1.0 {
                continue;
            }
            if before[s] < cap[s] {
                // A little past the ratio, so that the neighbours' share
                // of the excess does not take one round per 1e-3.
                durations[s] = (before[s] * r * 1.01).min(cap[s]).max(durations[s]);
            } else {
                // At its cap and still over: the excess is at a knot it
                // shares with a shorter neighbour, which stretches instead.
                for n in [s.wrapping_sub(1), s + 1] {
                    if n < durations.len() && durations[n] < cap[n] {
                        durations[n] = (before[n] * r * 1.01).min(cap[n]).max(durations[n]);
                    }
                }
            }
        }
        if *durations == before[..] {
            break;
        }
        solve_all(trs, durations);
        ratio = segment_ratios(trs, durations);
        if ratio.iter().all(|&r| r <= 1.0) {
            return Ok((round, false));
        }
    }
    durations.copy_from_slice(&cap);
    solve_all(trs, durations);
    Ok((MAX_RETIME_ROUNDS, true))
}

/// Re-timing with catch-up: stretch to the limits, then shorten segments
/// with slack (never below the plan's step timing) where knots lag, and
/// stretch again; keeps the timing with the least total lag.
fn retime_with_catch_up(
    trs: &mut [SmoothTrajectory],
    durations: &mut Vec<f64>,
    step: f64,
    catch_up: bool,
) -> Result<(usize, bool)> {
    let (mut rounds, mut scaled) = retime(trs, durations)?;
    if !catch_up {
        return Ok((rounds, scaled));
    }
    let total_lag =
        |d: &[f64]| -> f64 { knots_of(d).iter().enumerate().map(|(k, &t)| (t - k as f64 * step).max(0.0)).sum() };
    let mut best = (durations.clone(), total_lag(durations));
    for _ in 0..4 {
        if best.1 <= LAG_TOLERANCE {
            break;
        }
        let ratio = segment_ratios(trs, durations);
        let mut knots = knots_of(durations);
        let mut changed = false;
        for s in 0..durations.len() {
            let lag = knots[s + 1] - (s + 1) as f64 * step;
            if lag <= LAG_TOLERANCE || ratio[s] >= 0.99 {
                continue;
            }
            // Velocity scales with 1/T and acceleration with 1/T^2, so the
            // segment alone can shrink to max(ratio, sqrt-ratio) of itself;
            // leave a little for its neighbours.
            let floor = durations[s] * (ratio[s] / 0.97).max(0.25 * step / durations[s]);
            let shorter = (durations[s] - lag).max(floor);
            if shorter < durations[s] - 1e-12 {
                let cut = durations[s] - shorter;
                durations[s] = shorter;
                for k in knots.iter_mut().skip(s + 1) {
                    *k -= cut;
                }
                changed = true;
            }
        }
        if !changed {
            break;
        }
        let (r, sc) = retime(trs, durations)?;
        rounds += r;
        let lag = total_lag(durations);
        if lag < best.1 - 1e-9 {
            best = (durations.clone(), lag);
            scaled = sc;
        } else {
            break;
        }
    }
    if *durations != best.0 {
        *durations = best.0;
        solve_all(trs, durations);
    }
    Ok((rounds, scaled))
}

/// Violations kept in [`Smoothed::violations`]; the rest are counted
/// ([`Smoothed::violation_count`]), so that a fleet parked in one spot
/// cannot fill the memory with them.
pub const MAX_VIOLATIONS_KEPT: usize = 10_000;

/// The failed clearance checks of the fleet, sampled every `interval`, in
/// time order (at most [`MAX_VIOLATIONS_KEPT`]), and how many there are.
/// Time-major, so that it holds one position per drone at a time.
fn check(world: &World, trs: &[SmoothTrajectory], interval: f64) -> (Vec<Violation>, usize) {
    let duration = trs.iter().map(SmoothTrajectory::duration).fold(0.0, f64::max);
    let actors: Vec<usize> = (0..world.actors().len()).collect();
    let rules = PointRules { set: true, actors: &actors };
    let mut out = Vec::new();
    let mut total = 0usize;
    let mut at = vec![DVec3::ZERO; trs.len()];
    for t in sample_time_iter(duration, 1.0 / interval) {
        for (p, tr) in at.iter_mut().zip(trs) {
            *p = tr.sample(t).position();
        }
        for (d, tr) in trs.iter().enumerate() {
            let (p, r) = (at[d], tr.safety_radius);
            let mut push = |kind, distance, required| {
                total += 1;
                if out.len() < MAX_VIOLATIONS_KEPT {
                    out.push(Violation { trajectory: d, time: t, kind, distance, required, position: p });
                }
            };
            point_breaches(world, p, r, t, &rules, |b| match b {
                PointBreach::Map => push(ViolationKind::Map, 0.0, 0.0),
                PointBreach::Set { distance, required } => push(ViolationKind::Set, distance, required),
                PointBreach::Actor { actor, distance, required } => {
                    push(ViolationKind::Actor(actor), distance, required)
                }
            });
            for (e, other) in trs.iter().enumerate().skip(d + 1) {
                let need = (r + other.safety_radius).max(crate::plan::space::conflict::MEETING_DISTANCE);
                let c = p.distance(at[e]);
                if c < need {
                    push(ViolationKind::Drone(e), c, need);
                }
            }
        }
    }
    (out, total)
}

/// The flight of a plan on the dynamic lattice: where every trajectory
/// states its velocities and every primitive between its poses is within
/// the limits it is flown to, the drones fly those primitives at the
/// plan's own step times (no shaping, no re-timing, no lag), checked for
/// clearance like any smoothing. `None` where that does not hold (then the
/// poses are smoothed and re-timed as a lattice of hops).
fn fly_primitives(
    world: &World,
    trajectories: &[Trajectory],
    shaped: &[SmoothTrajectory],
    settings: &SmoothSettings,
) -> Result<Option<Smoothed>> {
    let step = world.time().step;
    let mut trs = Vec::with_capacity(trajectories.len());
    for (tr, base) in trajectories.iter().zip(shaped) {
        let Some(v) = &tr.velocities else { return Ok(None) };
        if v.len() != tr.poses.len() || v.iter().any(|x| !x.is_finite()) {
            return Ok(None);
        }
        let p = &tr.poses;
        let primitives: Vec<Segment> = (0..p.len().saturating_sub(1))
            .map(|k| {
                let (a, b) = (&p[k], &p[k + 1]);
                let yaw0 = base.values[YAW][k];
                Segment::new(
                    glam::DVec2::new(a.x, a.y),
                    v[k],
                    glam::DVec2::new(b.x, b.y),
                    v[k + 1],
                    yaw0,
                    base.values[YAW][k + 1],
                    a.z,
                    step,
                )
            })
            .collect();
        let flat = p.windows(2).all(|w| (w[0].z - w[1].z).abs() < HOLD_EPSILON);
        if primitives.is_empty() || !flat || primitives.iter().any(|g| !g.within(&base.limits)) {
            return Ok(None);
        }
        let knots = (0..p.len()).map(|k| k as f64 * step).collect();
        trs.push(SmoothTrajectory { knots, primitives, ..base.clone() });
    }
    let (violations, violation_count) = check(world, &trs, settings.check_interval);
    if !violations.is_empty() && settings.on_violation == OnViolation::Refuse {
        let more = violation_count - 1;
        return Err(Error::infeasible(
            "clearance",
            format!(
                "the plan's primitives fail the clearance check: {}{}; flag the violations instead to get the \
                 trajectories (CLI: --allow-unsafe)",
                violations[0],
                if more > 0 { format!(" (and {more} more violations)") } else { String::new() },
            ),
        ));
    }
    let knot_times = trs[0].knots.clone();
    Ok(Some(Smoothed {
        trajectories: trs,
        step,
        knot_times,
        violations,
        violation_count,
        rounds: 0,
        scaled: false,
        wall_seconds: 0.0,
    }))
}

/// Smooths the plan's `trajectories` on `world` (see the module docs).
/// Errors: invalid trajectories or settings, limits that are missing or not
/// positive, a request past [`MAX_CHECK_SAMPLES`], and (with
/// [`OnViolation::Refuse`]) a clearance check that fails after the
/// fallbacks.
pub fn smooth(world: &World, trajectories: &[Trajectory], settings: &SmoothSettings) -> Result<Smoothed> {
    let started = Instant::now();
    settings.validate()?;
    let time = world.time();
    if trajectories.is_empty() {
        return Err(Error::invalid("trajectories", "[]", "nothing to smooth"));
    }
    let mut trs = Vec::with_capacity(trajectories.len());
    for (k, tr) in trajectories.iter().enumerate() {
        tr.validate(k, time.horizon)?;
        let limits = effective_limits(world, k, tr, &settings.limits)?;
        let n = tr.poses.len();
        let mut values: [Vec<f64>; AXES] = std::array::from_fn(|_| Vec::with_capacity(n));
        for (t, p) in tr.poses.iter().enumerate() {
            values[0].push(p.x);
            values[1].push(p.y);
            values[2].push(p.z);
            let yaw = match values[YAW].last() {
                // Unwrapped: the turn to each heading is the short way round.
                Some(&prev) => unwrap_towards(prev, p.yaw),
                None => p.yaw,
            };
            values[YAW].push(yaw);
            values[PITCH].push(tr.pitch_at(t));
        }
        let mut pinned: [Vec<bool>; AXES] = std::array::from_fn(|_| vec![false; n]);
        for s in 0..n.saturating_sub(1) {
            let hold_pos = (0..3).all(|a| (values[a][s + 1] - values[a][s]).abs() < HOLD_EPSILON);
            // A hold in place is a hover; the camera's yaw and pitch are
            // left free through their holds, so that a turn between two
            // holds spreads over the neighbouring steps instead of a
            // stop-and-go pan at twice the rate.
            if hold_pos {
                for pins in &mut pinned[..3] {
                    pins[s] = true;
                    pins[s + 1] = true;
                }
            }
        }
        trs.push(SmoothTrajectory {
            drone: tr.drone,
            camera: tr.camera,
            safety_radius: tr.safety_radius,
            limits,
            fallback_segments: Vec::new(),
            knots: Vec::new(),
            values,
            pinned,
            coefficients: std::array::from_fn(|_| Vec::new()),
            primitives: Vec::new(),
        });
    }
    if let Some(exact) = fly_primitives(world, trajectories, &trs, settings)? {
        return Ok(Smoothed { wall_seconds: started.elapsed().as_secs_f64(), ..exact });
    }
    let segments = time.horizon.saturating_sub(1);
    let mut durations = vec![time.step; segments];
    let (mut rounds, mut scaled) = retime_with_catch_up(&mut trs, &mut durations, time.step, settings.catch_up)?;
    let (mut violations, mut violation_count);
    let mut fallback_rounds = 0;
    loop {
        let duration = trs[0].duration();
        if !(duration.is_finite() && duration <= MAX_DURATION) {
            return Err(Error::infeasible(
                "limits",
                format!(
                    "meeting the limits would make the trajectories {duration:.3e} s long (more than {MAX_DURATION:.0e} s): \
                     the limits are far too small for the plan"
                ),
            ));
        }
        let checks = (duration / settings.check_interval + 2.0) * trs.len() as f64;
        if checks > MAX_CHECK_SAMPLES {
            return Err(Error::invalid(
                "check_interval",
                settings.check_interval,
                format!(
                    "{} trajectories of {duration:.1} s need {checks:.0} clearance samples, more than {MAX_CHECK_SAMPLES:.0}: use a longer interval",
                    trs.len()
                ),
            ));
        }
        (violations, violation_count) = check(world, &trs, settings.check_interval);
        fallback_rounds += 1;
        if fallback_rounds > MAX_FALLBACK_ROUNDS {
            break;
        }
        // Fall back on every segment with a violation whose knots still move.
        let mut pinned_any = false;
        for v in &violations {
            let mut culprits = vec![v.trajectory];
            if let ViolationKind::Drone(e) = v.kind {
                culprits.push(e);
            }
            for d in culprits {
                let tr = &mut trs[d];
                let n = tr.knots.len();
                if n < 2 {
                    continue;
                }
                let s = tr.knots.partition_point(|&k| k <= v.time).clamp(1, n - 1) - 1;
                // A sample on a knot belongs to both segments around it.
                let on_knot = (tr.knots[s] - v.time).abs() < 1e-9 && s > 0;
                for seg in if on_knot { vec![s - 1, s] } else { vec![s] } {
                    if (0..3).all(|a| tr.pinned[a][seg] && tr.pinned[a][seg + 1]) {
                        continue;
                    }
                    for a in 0..3 {
                        tr.pinned[a][seg] = true;
                        tr.pinned[a][seg + 1] = true;
                    }
                    tr.fallback_segments.push(seg);
                    pinned_any = true;
                }
            }
        }
        if !pinned_any {
            break;
        }
        let (r, sc) = retime_with_catch_up(&mut trs, &mut durations, time.step, settings.catch_up)?;
        rounds += r;
        scaled |= sc;
    }
    for tr in &mut trs {
        tr.fallback_segments.sort_unstable();
        tr.fallback_segments.dedup();
    }
    if !violations.is_empty() && settings.on_violation == OnViolation::Refuse {
        let more = violation_count - 1;
        let actors = violations.iter().any(|v| matches!(v.kind, ViolationKind::Actor(_)));
        return Err(Error::infeasible(
            "clearance",
            format!(
                "the smoothed trajectories fail the clearance check after the fallbacks (straight moves between the \
                 cell centres where the smooth curve broke it): {}{}{}; flag the violations instead to get the \
                 trajectories (CLI: --allow-unsafe)",
                violations[0],
                if more > 0 { format!(" (and {more} more violations)") } else { String::new() },
                if actors {
                    "; near an actor, the cause can be the timing: the smoothed drones lag the plan, and the actors \
                     keep their script's clock"
                } else {
                    ""
                }
            ),
        ));
    }
    Ok(Smoothed {
        trajectories: trs,
        step: time.step,
        knot_times: knots_of(&durations),
        violations,
        violation_count,
        rounds,
        scaled,
        wall_seconds: started.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_jerk_cost_matches_the_rest_to_rest_blend() {
        // From rest to rest over [0, 1] by 1, the minimum-jerk blend
        // 10 s^3 - 15 s^4 + 6 s^5 has jerk 60 - 360 s + 360 s^2, whose
        // squared integral is 720.
        let (a, k) = unit_quintic();
        let beta = Vector6::new(0.0, 0.0, 0.0, 1.0, 0.0, 0.0);
        let c = a * beta;
        let want = [0.0, 0.0, 0.0, 10.0, -15.0, 6.0];
        for i in 0..6 {
            assert!((c[i] - want[i]).abs() < 1e-9, "coefficient {i}: {}", c[i]);
        }
        assert!(((beta.transpose() * k * beta)[0] - 720.0).abs() < 1e-6);
    }

    #[test]
    fn a_straight_line_at_constant_speed_is_reproduced_inside() {
        // Knots on a line, equally spaced: the minimum-jerk spline with free
        // interior derivatives passes them at (nearly) the line's speed, and
        // exactly through every value.
        let values: Vec<f64> = (0..12).map(|k| k as f64).collect();
        let durations = vec![1.0; 11];
        let pinned = vec![false; 12];
        let c = solve_axis(&values, &durations, &segment_costs(&durations), &pinned);
        for (s, cs) in c.iter().enumerate() {
            assert!((eval(cs, 0.0, 1.0)[0] - values[s]).abs() < 1e-12);
            assert!((eval(cs, 1.0, 1.0)[0] - values[s + 1]).abs() < 1e-12);
        }
        let mid = eval(&c[5], 0.5, 1.0);
        assert!((mid[1] - 1.0).abs() < 0.01, "speed mid-way {}", mid[1]);
        // C2 at every interior knot.
        for s in 0..10 {
            let (l, r) = (eval(&c[s], 1.0, 1.0), eval(&c[s + 1], 0.0, 1.0));
            assert!((l[1] - r[1]).abs() < 1e-9 && (l[2] - r[2]).abs() < 1e-9, "knot {}", s + 1);
        }
    }

    #[test]
    fn the_solve_is_the_minimum_of_the_jerk_cost() {
        // Splines through the same knots, C2, with other interior
        // derivatives: every one costs more jerk than the solve's.
        let values = [0.0, 1.0, 1.5, 3.0, 2.0];
        let durations = [1.0, 0.5, 2.0, 1.0];
        let (a_unit, _) = unit_quintic();
        let spline = |v: &[f64], a: &[f64]| -> Vec<[f64; 6]> {
            (0..4)
                .map(|s| {
                    let t = durations[s];
                    let beta =
                        Vector6::new(values[s], t * v[s], t * t * a[s], values[s + 1], t * v[s + 1], t * t * a[s + 1]);
                    let c = a_unit * beta;
                    [c[0], c[1], c[2], c[3], c[4], c[5]]
                })
                .collect()
        };
        let cost = |c: &[[f64; 6]]| -> f64 {
            c.iter()
                .zip(&durations)
                .map(|(cs, &t)| {
                    // integral of jerk^2 dt by 3-point Gauss-Legendre (exact to degree 5).
                    let j = |u: f64| (6.0 * cs[3] + 24.0 * cs[4] * u + 60.0 * cs[5] * u * u) / t.powi(3);
                    let h = 0.5 * (0.6f64).sqrt();
                    (5.0 * j(0.5 - h).powi(2) + 8.0 * j(0.5).powi(2) + 5.0 * j(0.5 + h).powi(2)) / 18.0 * t
                })
                .sum()
        };
        let c = solve_axis(&values, &durations, &segment_costs(&durations), &[false; 5]);
        let v: Vec<f64> = (0..5).map(|k| if k < 4 { eval(&c[k], 0.0, durations[k])[1] } else { 0.0 }).collect();
        let a: Vec<f64> = (0..5).map(|k| if k < 4 { eval(&c[k], 0.0, durations[k])[2] } else { 0.0 }).collect();
        let best = cost(&spline(&v, &a));
        assert!((best - cost(&c)).abs() < 1e-9 * best.max(1.0));
        for k in 1..4 {
            for (dv, da) in [(0.01, 0.0), (-0.01, 0.0), (0.0, 0.01), (0.0, -0.01)] {
                let (mut v2, mut a2) = (v.clone(), a.clone());
                v2[k] += dv;
                a2[k] += da;
                assert!(cost(&spline(&v2, &a2)) > best, "knot {k} ({dv}, {da})");
            }
        }
    }
}
