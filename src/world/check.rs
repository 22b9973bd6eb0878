//! Small value checks shared by the world builder and the file loaders; each
//! returns an [`Error`] naming the field and the value.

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
