//! The motion primitives of the dynamic lattice ([`MotionModel::Dynamic`]):
//! how a drone flies from one lattice state to the next within its limits.
//!
//! A state of the dynamic lattice is a cell centre, a heading, a time step
//! and a velocity on a grid (the yaw rate is zero at every step time, see
//! below). A primitive joins two such states in one step of duration `T`:
//!
//! - **Position**: per horizontal axis, two phases of constant
//!   acceleration, `a1` over the first half of the step and `a2` over the
//!   second, the unique such input that starts at `(p0, v0)` and ends at
//!   `(p1, v1)`:
//!   `a1 = (4 (dp - v0 T) - (v1 - v0) T) / T^2`,
//!   `a2 = 2 (v1 - v0) / T - a1`.
//!   The velocity is piecewise linear (its largest norm is at `v0`, at the
//!   middle or at `v1`) and the acceleration piecewise constant, so the
//!   speed and acceleration limits are checked exactly, not sampled. The
//!   path is C1 (position and velocity continuous), like the piecewise
//!   constant-input primitives of Liu et al. (2017), but with both ends on
//!   the lattice, so that a step's view is the lattice state's view and the
//!   search can key, cache and prune on states.
//! - **Yaw**: rest to rest within the step, constant yaw acceleration
//!   `4 dpsi / T^2` over the first half and its opposite over the second
//!   (peak rate `2 dpsi / T`). The yaw rate is zero at every step time, so
//!   the next turn depends on the heading alone and the state needs no yaw
//!   rate; the price is that a drone turns at most half its yaw rate on
//!   average. [`crate::world::LatticeSpec::refined_for`] refines the
//!   headings until one heading step is such a turn.
//! - **Altitude** is the drone's start altitude throughout.
//!
//! Clearance along a primitive is checked at [`SAMPLES_PER_SECOND`]
//! points a second (the smoothing's clearance check samples at the same
//! instants), with the control points' convex hull proving most
//! primitives clear without sampling at all.

use glam::{DVec2, DVec3};

use crate::world::MotionLimits;

/// Relative slack on the limits, so that a primitive exactly at a limit
/// (a velocity grid point at full speed) is within it despite rounding.
pub const LIMIT_SLACK: f64 = 1e-9;

/// The spacing of the clearance checks along a primitive, seconds: the
/// smoothing's default clearance spacing, so that the planner checks the
/// instants an exported flight is checked at.
pub const CHECK_SPACING: f64 = 0.05;

/// Clearance checks a second along a primitive (1 / [`CHECK_SPACING`]).
pub const SAMPLES_PER_SECOND: f64 = 1.0 / CHECK_SPACING;

/// One step of a drone's flight: the primitive from one dynamic-lattice
/// state to the next, in metres, seconds and radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Duration `T`, seconds (the time step).
    pub duration: f64,
    /// Start position (horizontal), metres.
    pub p0: DVec2,
    /// Start velocity, m/s.
    pub v0: DVec2,
    /// Acceleration over the first half, m/s^2.
    pub a1: DVec2,
    /// Acceleration over the second half, m/s^2.
    pub a2: DVec2,
    /// Altitude, metres.
    pub z: f64,
    /// Start yaw, radians.
    pub yaw0: f64,
    /// Yaw change over the step (the short way round), radians.
    pub dyaw: f64,
}

impl Segment {
    /// The primitive from `(p0, v0, yaw0)` to `(p1, v1, yaw1)` in `duration`
    /// seconds at altitude `z` (`yaw1` is reached the short way round).
    // The two ends' position, velocity and yaw, the altitude and the
    // duration are what defines the primitive; a struct for the ends would
    // only rename them.
    #[allow(clippy::too_many_arguments)]
    pub fn new(p0: DVec2, v0: DVec2, p1: DVec2, v1: DVec2, yaw0: f64, yaw1: f64, z: f64, duration: f64) -> Segment {
        let t = duration;
        let (d, w) = (p1 - p0 - v0 * t, v1 - v0);
        let a1 = (4.0 * d - w * t) / (t * t);
        let a2 = 2.0 * w / t - a1;
        let dyaw = crate::world::wrap_angle(yaw1 - yaw0);
        Segment { duration, p0, v0, a1, a2, z, yaw0, dyaw }
    }

    fn half(&self) -> f64 {
        self.duration / 2.0
    }

    /// Velocity at the middle of the step.
    pub fn mid_velocity(&self) -> DVec2 {
        self.v0 + self.a1 * self.half()
    }

    fn mid_position(&self) -> DVec2 {
        let h = self.half();
        self.p0 + self.v0 * h + self.a1 * (h * h / 2.0)
    }

    /// Position at `tau` seconds into the step (clamped to it).
    pub fn position(&self, tau: f64) -> DVec3 {
        let (tau, h) = (tau.clamp(0.0, self.duration), self.half());
        let p = if tau <= h {
            self.p0 + self.v0 * tau + self.a1 * (tau * tau / 2.0)
        } else {
            let u = tau - h;
            self.mid_position() + self.mid_velocity() * u + self.a2 * (u * u / 2.0)
        };
        p.extend(self.z)
    }

    /// Velocity at `tau` (clamped to the step).
    pub fn velocity(&self, tau: f64) -> DVec2 {
        let (tau, h) = (tau.clamp(0.0, self.duration), self.half());
        if tau <= h { self.v0 + self.a1 * tau } else { self.mid_velocity() + self.a2 * (tau - h) }
    }

    /// Acceleration at `tau` (the first half's up to the middle).
    pub fn acceleration(&self, tau: f64) -> DVec2 {
        if tau <= self.half() { self.a1 } else { self.a2 }
    }

    /// Yaw at `tau` (unwrapped from `yaw0`).
    pub fn yaw(&self, tau: f64) -> f64 {
        let s = (tau / self.duration).clamp(0.0, 1.0);
        let f = if s <= 0.5 { 2.0 * s * s } else { 1.0 - 2.0 * (1.0 - s) * (1.0 - s) };
        self.yaw0 + self.dyaw * f
    }

    /// Yaw rate at `tau`.
    pub fn yaw_rate(&self, tau: f64) -> f64 {
        let s = (tau / self.duration).clamp(0.0, 1.0);
        let df = if s <= 0.5 { 4.0 * s } else { 4.0 * (1.0 - s) };
        self.dyaw * df / self.duration
    }

    /// The largest speed over the step (exact: the velocity is piecewise
    /// linear).
    pub fn peak_speed(&self) -> f64 {
        self.v0.length().max(self.mid_velocity().length()).max(self.velocity(self.duration).length())
    }

    /// The largest acceleration over the step (exact).
    pub fn peak_acceleration(&self) -> f64 {
        self.a1.length().max(self.a2.length())
    }

    /// The largest yaw rate over the step (at the middle).
    pub fn peak_yaw_rate(&self) -> f64 {
        2.0 * self.dyaw.abs() / self.duration
    }

    /// The yaw acceleration (constant in size over the step).
    pub fn peak_yaw_acceleration(&self) -> f64 {
        4.0 * self.dyaw.abs() / (self.duration * self.duration)
    }

    /// Whether the step stays within `limits` (up to [`LIMIT_SLACK`]).
    pub fn within(&self, limits: &MotionLimits) -> bool {
        let ok = |v: f64, max: f64| v <= max * (1.0 + LIMIT_SLACK) + LIMIT_SLACK;
        ok(self.peak_speed(), limits.max_speed)
            && ok(self.peak_acceleration(), limits.max_acceleration)
            && ok(self.peak_yaw_rate(), limits.max_yaw_rate)
            && ok(self.peak_yaw_acceleration(), limits.max_yaw_acceleration)
    }

    /// The control points of the path's two quadratic pieces: the path lies
    /// in their convex hull, so no point of it is farther from any point
    /// than the farthest of them.
    pub fn hull(&self) -> [DVec2; 5] {
        let q = self.duration / 4.0;
        let (pm, vm) = (self.mid_position(), self.mid_velocity());
        let p1 = self.position(self.duration).truncate();
        [self.p0, self.p0 + self.v0 * q, pm, pm + vm * q, p1]
    }

    /// How far the path strays from `c` at most (by [`Segment::hull`]).
    pub fn reach_from(&self, c: DVec2) -> f64 {
        self.hull().iter().map(|p| p.distance(c)).fold(0.0, f64::max)
    }

    /// The clearance check instants within the step, seconds from its
    /// start: `n + 1` evenly spaced from 0 to the duration, `n` the
    /// smallest count at least [`SAMPLES_PER_SECOND`] a second.
    pub fn check_times(&self) -> impl Iterator<Item = f64> + '_ {
        let n = check_count(self.duration);
        (0..=n).map(move |k| self.duration * k as f64 / n as f64)
    }
}

/// Clearance checks per step of `duration` seconds (at least one).
pub fn check_count(duration: f64) -> usize {
    ((duration * SAMPLES_PER_SECOND - 1e-9).ceil() as usize).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg(p1: DVec2, v0: DVec2, v1: DVec2) -> Segment {
        Segment::new(DVec2::ZERO, v0, p1, v1, 0.0, 0.0, 5.0, 1.0)
    }

    #[test]
    fn ends_where_it_should_with_continuous_velocity() {
        let s = seg(DVec2::new(1.0, -0.5), DVec2::new(0.5, 0.0), DVec2::new(1.0, 0.5));
        assert!((s.position(1.0).truncate() - DVec2::new(1.0, -0.5)).length() < 1e-12);
        assert!((s.velocity(1.0) - DVec2::new(1.0, 0.5)).length() < 1e-12);
        // Continuous at the middle.
        let (a, b) = (s.position(0.5 - 1e-9), s.position(0.5 + 1e-9));
        assert!(a.distance(b) < 1e-8);
        assert!((s.velocity(0.5 - 1e-9) - s.velocity(0.5 + 1e-9)).length() < 1e-8);
    }

    #[test]
    fn peaks_match_dense_sampling_and_the_hull_holds_the_path() {
        let s = seg(DVec2::new(1.0, 1.0), DVec2::new(1.0, -0.5), DVec2::new(0.0, 1.0));
        let (mut speed, mut acc) = (0.0f64, 0.0f64);
        for k in 0..=10_000 {
            let t = k as f64 / 10_000.0;
            speed = speed.max(s.velocity(t).length());
            acc = acc.max(s.acceleration(t).length());
            assert!(s.position(t).truncate().length() <= s.reach_from(DVec2::ZERO) + 1e-12);
            // The finite difference agrees with the velocity.
            let h = 1e-6;
            let fd = (s.position((t + h).min(1.0)) - s.position((t - h).max(0.0))).truncate()
                / ((t + h).min(1.0) - (t - h).max(0.0));
            assert!((fd - s.velocity(t)).length() < 1e-4, "t {t}: {fd} vs {}", s.velocity(t));
        }
        assert!((speed - s.peak_speed()).abs() < 1e-9 && speed > 0.0);
        assert!((acc - s.peak_acceleration()).abs() < 1e-12);
    }

    #[test]
    fn yaw_is_rest_to_rest_the_short_way() {
        let s = Segment::new(DVec2::ZERO, DVec2::ZERO, DVec2::ZERO, DVec2::ZERO, 3.0, -3.0, 1.0, 2.0);
        assert!((s.dyaw - (std::f64::consts::TAU - 6.0)).abs() < 1e-12);
        assert!(s.yaw_rate(0.0).abs() < 1e-12 && s.yaw_rate(2.0).abs() < 1e-12);
        assert!((s.yaw(2.0) - (3.0 + s.dyaw)).abs() < 1e-12);
        assert!((s.yaw_rate(1.0) - s.peak_yaw_rate()).abs() < 1e-12);
    }

    #[test]
    fn limits_refuse_a_hop_from_standstill() {
        // One metre in one second from rest and back to rest needs 4 m/s^2
        // and a peak of 2 m/s.
        let l = MotionLimits::new(1.5, 0.8);
        assert!(!seg(DVec2::X, DVec2::ZERO, DVec2::ZERO).within(&l));
        // Rest to one metre at 1 m/s: 3 m/s^2 and a peak of 1.5 m/s, at the limits.
        assert!(seg(DVec2::X, DVec2::ZERO, DVec2::X).within(&l));
    }
}
