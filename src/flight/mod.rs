//! From a plan to flight: the step poses smoothed into trajectories a
//! drone can fly within its speed, acceleration and yaw-rate limits,
//! re-timed fleet-wide and checked densely for clearance ([`smooth`](mod@smooth)).

pub mod smooth;

pub use smooth::{LimitOverrides, OnViolation, Sample, SmoothSettings, Smoothed, smooth};
