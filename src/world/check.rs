//! Small value checks shared by the world builder and the file loaders; each
//! returns an [`Error`] naming the field and the value.

use glam::DQuat;

use crate::error::{Error, Result};

/// `v` must be finite (not NaN, not infinite).
pub(crate) fn finite(field: &str, v: f64) -> Result<f64> {
    if v.is_finite() { Ok(v) } else { Err(Error::invalid(field, v, "must be a finite number")) }
}

/// `v` must be finite and > 0.
pub(crate) fn positive(field: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 { Ok(v) } else { Err(Error::invalid(field, v, "must be a finite number > 0")) }
}

/// `v` must be finite and >= 0.
pub(crate) fn non_negative(field: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v >= 0.0 { Ok(v) } else { Err(Error::invalid(field, v, "must be a finite number >= 0")) }
}

/// `v` must lie in `[lo, hi]` (and be finite).
pub(crate) fn in_range(field: &str, v: f64, lo: f64, hi: f64) -> Result<f64> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(v)
    } else {
        Err(Error::invalid(field, v, format!("must be within [{lo}, {hi}]")))
    }
}

/// How far from 1 the norm of a rotation quaternion may be: files and hosts
/// write quaternions rounded to 6 or 7 digits (glTF exporters, COLMAP, a C
/// host's floats), so an honest one is unit to about 1e-6; one 1e-3 off is
/// not a rotation someone meant.
pub(crate) const QUATERNION_TOLERANCE: f64 = 1e-3;

/// `q` normalised when its norm is within [`QUATERNION_TOLERANCE`] of 1, so
/// that every placement is an exact rotation; otherwise its norm, for the
/// caller's message (which names the field the way its input does).
pub(crate) fn unit_quaternion(q: DQuat) -> std::result::Result<DQuat, f64> {
    let norm = q.length();
    if (norm - 1.0).abs() <= QUATERNION_TOLERANCE { Ok(q / norm) } else { Err(norm) }
}
