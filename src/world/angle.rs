//! The one angle rule: differences of yaws taken the short way round.

use std::f64::consts::{PI, TAU};

/// `a` wrapped into [-pi, pi): the signed short way of a yaw difference.
pub fn wrap_angle(a: f64) -> f64 {
    (a + PI).rem_euclid(TAU) - PI
}

/// The angle equal to `a` modulo 2 pi nearest to `prev`: unwraps a
/// sequence of yaws into a continuous one.
pub fn unwrap_towards(prev: f64, a: f64) -> f64 {
    // `prev + wrap_angle(a - prev)`, summed in this order so that the
    // smoothed yaws keep their bits (every flight written before is the same).
    prev + (a - prev + PI).rem_euclid(TAU) - PI
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_into_the_half_open_interval() {
        assert_eq!(wrap_angle(0.0), 0.0);
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
        assert!((wrap_angle(-3.0 * PI / 2.0) - PI / 2.0).abs() < 1e-12);
        assert!((wrap_angle(PI) + PI).abs() < 1e-12, "pi maps to -pi");
        assert!((unwrap_towards(6.2, 0.1) - (TAU + 0.1)).abs() < 1e-12);
    }
}
