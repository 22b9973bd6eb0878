//! Smoothing a plan into flyable trajectories (`flight::smooth`), and copying
//! out its samples.

use super::plan::{plan_ref, vp4d_plan};
use super::status::*;
use super::world::{vp4d_world, world_ref};
use crate::flight::smooth::{self, LimitOverrides, OnViolation, SmoothSettings, Smoothed, ViolationKind};

/// A smoothed plan. Opaque; immutable, safe to read from many threads.
pub struct vp4d_smooth {
    smoothed: Smoothed,
    sample_rate: f64,
}

impl vp4d_smooth {
    /// The smoothing, for the calls that write it out.
    pub(super) fn smoothed(&self) -> &Smoothed {
        &self.smoothed
    }
}

/// Options of `vp4d_plan_smooth`; fill with `vp4d_smooth_desc_init`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct vp4d_smooth_desc {
    /// `sizeof(vp4d_smooth_desc)`.
    pub struct_size: u32,
    /// 0 (default): a smoothing that fails its clearance check after the
    /// fallbacks returns VP4D_STATUS_INFEASIBLE and no handle; 1: it
    /// returns OK, `vp4d_smooth_info.clear` is 0 and `violations` counts
    /// the failed checks (`vp4d_smooth_get_violation` lists the first 10,000).
    pub allow_violations: u32,
    /// 1 (default): shorten segments with slack after stretching, to catch
    /// up with the plan's clock; 0: stretch only.
    pub catch_up: u32,
    /// Reserved, 0.
    pub reserved: u32,
    /// Speed limit for every drone, m/s; 0 (default): each drone's own.
    pub max_speed: f64,
    /// Acceleration limit for every drone, m/s^2; 0: each drone's own.
    pub max_acceleration: f64,
    /// Yaw-rate limit for every drone, rad/s; 0: each drone's own.
    pub max_yaw_rate: f64,
    /// Spacing of the clearance checks, seconds, within [1e-4, 1]
    /// (default 0.05).
    pub check_interval: f64,
    /// Rate of `vp4d_smooth_get_samples`, Hz, within (0, 1000] (default 20); a
    /// rate that would give a drone more than 50,000,000 samples is refused
    /// by `vp4d_plan_smooth`.
    pub sample_rate: f64,
}

/// What a smoothing did, from `vp4d_smooth_get_info`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct vp4d_smooth_info {
    /// `sizeof(vp4d_smooth_info)`, set by the caller.
    pub struct_size: u32,
    /// Trajectories (one per plan drone).
    pub drones: u32,
    /// Segments (plan steps - 1).
    pub segments: u32,
    /// Segments whose duration differs from the plan's step.
    pub retimed_segments: u32,
    /// Segments flown straight because the smooth curve broke clearance.
    pub fallback_segments: u32,
    /// 1: every clearance check passed.
    pub clear: u32,
    /// Failed clearance checks (0 unless `allow_violations`; one sample can
    /// fail several, e.g. two actors).
    pub violations: u64,
    /// End of the smoothed trajectories, seconds.
    pub duration: f64,
    /// End of the plan, seconds ((steps - 1) x step).
    pub plan_duration: f64,
    /// Largest lag of a step pose behind its step time, seconds.
    pub max_lag: f64,
    /// Smoothing time, seconds (ABI 1 had milliseconds in `millis`).
    pub wall_seconds: f64,
    /// The sample rate of `vp4d_smooth_get_samples`, Hz.
    pub sample_rate: f64,
}

/// One sample of a smoothed trajectory (native frame: metres, radians,
/// yaw 0 along +x counter-clockwise and unwrapped, pitch below the horizon).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct vp4d_sample {
    /// Seconds since the start.
    pub t: f64,
    /// Metres.
    pub x: f64,
    /// Metres.
    pub y: f64,
    /// Metres.
    pub z: f64,
    /// Radians.
    pub yaw: f64,
    /// Radians below the horizon.
    pub pitch: f64,
    /// m/s.
    pub vx: f64,
    /// m/s.
    pub vy: f64,
    /// m/s.
    pub vz: f64,
    /// m/s^2.
    pub ax: f64,
    /// m/s^2.
    pub ay: f64,
    /// m/s^2.
    pub az: f64,
    /// rad/s.
    pub yaw_rate: f64,
}

impl From<smooth::Sample> for vp4d_sample {
    fn from(q: smooth::Sample) -> Self {
        vp4d_sample {
            t: q.t,
            x: q.x,
            y: q.y,
            z: q.z,
            yaw: q.yaw,
            pitch: q.pitch,
            vx: q.vx,
            vy: q.vy,
            vz: q.vz,
            ax: q.ax,
            ay: q.ay,
            az: q.az,
            yaw_rate: q.yaw_rate,
        }
    }
}

/// What a failed clearance check came too close to (`vp4d_violation.kind`).
pub const VP4D_VIOLATION_MAP: u32 = 0;
/// A height-map box or a set mesh.
pub const VP4D_VIOLATION_SET: u32 = 1;
/// An actor (`other` is its index).
pub const VP4D_VIOLATION_ACTOR: u32 = 2;
/// Another drone (`other` is its trajectory).
pub const VP4D_VIOLATION_DRONE: u32 = 3;

/// One failed clearance check, from `vp4d_smooth_get_violation`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct vp4d_violation {
    /// `sizeof(vp4d_violation)`, set by the caller.
    pub struct_size: u32,
    /// The trajectory (drone) that failed.
    pub drone: u32,
    /// `VP4D_VIOLATION_*`.
    pub kind: u32,
    /// The actor or other drone; 0 for the map and the set.
    pub other: u32,
    /// Seconds since the start.
    pub time: f64,
    /// Distance, metres (negative: inside a height-map box).
    pub distance: f64,
    /// The distance needed, metres.
    pub required: f64,
    /// Where the drone was, metres.
    pub x: f64,
    /// Metres.
    pub y: f64,
    /// Metres.
    pub z: f64,
}

// SAFETY: #[repr(C)], and its first field is `struct_size: u32` (asserted below).
unsafe impl StructSize for vp4d_smooth_desc {
    const NAME: &'static str = "vp4d_smooth_desc";
}
// SAFETY: #[repr(C)], and its first field is `struct_size: u32` (asserted below).
unsafe impl StructSize for vp4d_smooth_info {
    const NAME: &'static str = "vp4d_smooth_info";
}
// SAFETY: #[repr(C)], and its first field is `struct_size: u32` (asserted below).
unsafe impl StructSize for vp4d_violation {
    const NAME: &'static str = "vp4d_violation";
}
const _: () = {
    assert!(std::mem::offset_of!(vp4d_smooth_desc, struct_size) == 0);
    assert!(std::mem::offset_of!(vp4d_smooth_info, struct_size) == 0);
    assert!(std::mem::offset_of!(vp4d_violation, struct_size) == 0);
    assert!(std::mem::size_of::<vp4d_smooth_desc>() == 56);
    assert!(std::mem::size_of::<vp4d_smooth_info>() == 72);
    assert!(std::mem::size_of::<vp4d_sample>() == 104);
    assert!(std::mem::size_of::<vp4d_violation>() == 64);
};

fn default_desc() -> vp4d_smooth_desc {
    vp4d_smooth_desc {
        struct_size: std::mem::size_of::<vp4d_smooth_desc>() as u32,
        allow_violations: 0,
        catch_up: 1,
        reserved: 0,
        max_speed: 0.0,
        max_acceleration: 0.0,
        max_yaw_rate: 0.0,
        check_interval: smooth::DEFAULT_CHECK_INTERVAL,
        sample_rate: smooth::DEFAULT_SAMPLE_RATE,
    }
}

/// Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
/// rest is written, up to that many bytes) with the defaults: each drone's own limits, clearance checks every 0.05 s,
/// samples at 20 Hz, catch-up on, violations refused. Thread-safe.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_smooth_desc_init(desc: *mut vp4d_smooth_desc) -> vp4d_status {
    guard(|| {
        // SAFETY: `desc` is NULL or a caller-owned vp4d_smooth_desc of its struct_size
        // bytes (header rules "out" and "struct_size").
        unsafe { write_out(desc, "desc", default_desc()) }
    })
}

/// A limit override: 0 is "the drone's own"; otherwise finite and > 0.
fn limit(name: &str, v: f64) -> Result<Option<f64>, Failure> {
    if v == 0.0 {
        return Ok(None);
    }
    if !(v.is_finite() && v > 0.0) {
        return Err(invalid(format!("desc.{name} = {v}: must be 0 (the drone's own) or finite and > 0")));
    }
    Ok(Some(v))
}

/// Smooths `plan` (made on `world`: a plan of another world with as many
/// steps is not detected, and is checked against this world's set and
/// actors) into `*out` (owned by the caller, free
/// with `vp4d_smooth_free`): per drone a minimum-jerk trajectory through
/// the step poses within the drones' limits, re-timed fleet-wide where a
/// limit would be broken, checked for clearance every
/// `desc->check_interval` seconds (see the Rust docs of `flight::smooth`).
/// `desc` may be NULL for the defaults; it is read during the call only.
/// Returns INFEASIBLE, with the first violation in the error message, when
/// the clearance check fails after the fallbacks and
/// `desc->allow_violations` is 0; INVALID_ARGUMENT for a bad option or a
/// limit that is not positive (a drone the world does not have, such as a
/// formation's, needs `max_speed` and `max_yaw_rate`). Blocks the calling
/// thread (milliseconds for a 4-drone, 20-step plan); thread-safe on a
/// shared world and plan, which the result does not depend on afterwards.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_plan_smooth(
    world: *const vp4d_world,
    plan: *const vp4d_plan,
    desc: *const vp4d_smooth_desc,
    out: *mut *mut vp4d_smooth,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `world` is NULL or a live world handle (header rule "handle").
        let w = unsafe { world_ref(world) }?;
        // SAFETY: `plan` is NULL or a live plan handle (header rule "handle").
        let p = unsafe { plan_ref(plan) }?;
        // SAFETY: `out` is NULL or writable for a pointer (header rule "out").
        let out = unsafe { out_arg(out, "out") }?;
        // SAFETY: `desc` is NULL or a vp4d_smooth_desc with struct_size
        // set, whole when that is its size, unchanged during the call
        // (header rules "in" and "struct_size").
        let d = unsafe { opt_read_desc(desc, "desc", default_desc()) }?;
        if d.allow_violations > 1 {
            return Err(invalid(format!("desc.allow_violations = {}: expected 0 or 1", d.allow_violations)));
        }
        if d.catch_up > 1 {
            return Err(invalid(format!("desc.catch_up = {}: expected 0 or 1", d.catch_up)));
        }
        if !(d.check_interval.is_finite() && (1e-4..=1.0).contains(&d.check_interval)) {
            return Err(invalid(format!(
                "desc.check_interval = {}: must be within [1e-4, 1] seconds",
                d.check_interval
            )));
        }
        if !(d.sample_rate.is_finite() && d.sample_rate > 0.0 && d.sample_rate <= 1000.0) {
            return Err(invalid(format!("desc.sample_rate = {}: must be within (0, 1000] Hz", d.sample_rate)));
        }
        let settings = SmoothSettings {
            limits: LimitOverrides {
                max_speed: limit("max_speed", d.max_speed)?,
                max_acceleration: limit("max_acceleration", d.max_acceleration)?,
                max_yaw_rate: limit("max_yaw_rate", d.max_yaw_rate)?,
            },
            check_interval: d.check_interval,
            on_violation: if d.allow_violations == 1 { OnViolation::Flag } else { OnViolation::Refuse },
            catch_up: d.catch_up == 1,
        };
        if p.plan.trajectories.first().is_some_and(|t| t.poses.len() != w.time().horizon) {
            return Err(invalid(format!(
                "plan: its trajectories have {} steps, the world {}: smooth a plan on the world it was made on",
                p.plan.trajectories[0].poses.len(),
                w.time().horizon
            )));
        }
        let smoothed = smooth::smooth(w, &p.plan.trajectories, &settings)?;
        for tr in &smoothed.trajectories {
            tr.sample_count(d.sample_rate)
                .map_err(|e| invalid(format!("desc.sample_rate = {}: {}", d.sample_rate, e.message())))?;
        }
        new_handle(out, vp4d_smooth { smoothed, sample_rate: d.sample_rate });
        Ok(())
    })
}

/// The smoothing behind a handle argument named `smooth`.
///
/// # Safety
///
/// `s` is NULL or a live smoothing handle (header rule "handle").
pub(super) unsafe fn smooth_ref<'a>(s: *const vp4d_smooth) -> Result<&'a vp4d_smooth, Failure> {
    // SAFETY: a non-NULL `s` is a live handle from vp4d_plan_smooth, never
    // written after it was made (this function's contract).
    unsafe { ref_arg(s, "smooth") }
}

/// Fills `*info` (caller-owned; the caller sets `info->struct_size`, the
/// rest is written on success) with what the smoothing did. Thread-safe on
/// a shared smoothing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_smooth_get_info(smooth: *const vp4d_smooth, info: *mut vp4d_smooth_info) -> vp4d_status {
    guard(|| {
        // SAFETY: `smooth` is NULL or a live smoothing handle (header rule "handle").
        let s = unsafe { smooth_ref(smooth) }?;
        // SAFETY: `info` is NULL or a caller-owned vp4d_smooth_info of its
        // struct_size (header rules "out" and "struct_size").
        unsafe { check_out(info, "info") }?;
        let sm = &s.smoothed;
        // SAFETY: `info` passed check_out above (header rules "out" and
        // "struct_size").
        unsafe {
            write_out(
                info,
                "info",
                vp4d_smooth_info {
                    struct_size: std::mem::size_of::<vp4d_smooth_info>() as u32,
                    drones: sm.trajectories.len() as u32,
                    segments: sm.knot_times.len().saturating_sub(1) as u32,
                    retimed_segments: sm.retimed_segments() as u32,
                    fallback_segments: sm.trajectories.iter().map(|t| t.fallback_segments.len() as u32).sum(),
                    clear: sm.is_clear() as u32,
                    violations: sm.violation_count as u64,
                    duration: sm.duration(),
                    plan_duration: sm.plan_duration(),
                    max_lag: sm.max_lag(),
                    wall_seconds: sm.wall_seconds,
                    sample_rate: s.sample_rate,
                },
            )
        }
    })
}

/// Trajectory `drone`'s samples at `desc->sample_rate` from 0 to the end
/// (the end included, so the last interval may be shorter) into `out`
/// (caller-owned, capacity `cap`; NULL when `cap` is 0); `*len` = number
/// of samples; BUFFER_TOO_SMALL if `cap` is less (call with `cap` 0 to ask
/// for the length). OUT_OF_RANGE for a drone the plan does not have.
/// Thread-safe on a shared smoothing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_smooth_get_samples(
    smooth: *const vp4d_smooth,
    drone: u32,
    out: *mut vp4d_sample,
    cap: usize,
    len: *mut usize,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `smooth` is NULL or a live smoothing handle (header rule "handle").
        let s = unsafe { smooth_ref(smooth) }?;
        let tr = s.smoothed.trajectories.get(drone as usize).ok_or_else(|| {
            out_of_range(format!("drone = {drone}: the plan has {} trajectories", s.smoothed.trajectories.len()))
        })?;
        // The count first, so that a length query or a short buffer makes
        // no samples, and the samples go straight into the caller's buffer.
        let need = tr.sample_count(s.sample_rate)?;
        // SAFETY: `len` is NULL or a writable size_t that no other argument
        // aliases (header rule "out").
        let len = unsafe { out_arg(len, "len") }?;
        len.write(need);
        // SAFETY: `out` is NULL or has `cap` writable samples, apart from
        // `len` (header rule "out").
        let dst = unsafe { out_buf_arg(out, cap, need, "out", "samples") }?;
        for (d, q) in dst.iter_mut().zip(tr.sample_iter(s.sample_rate)?) {
            d.write(q.into());
        }
        Ok(())
    })
}

/// The knot times (when each drone passes each step pose; shared by the
/// fleet), one per plan step, into `out` (caller-owned, capacity `cap`
/// doubles; NULL when `cap` is 0); `*len` = number of steps;
/// BUFFER_TOO_SMALL if `cap` is less. Thread-safe on a shared smoothing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_smooth_get_knot_times(
    smooth: *const vp4d_smooth,
    out: *mut f64,
    cap: usize,
    len: *mut usize,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `smooth` is NULL or a live smoothing handle (header rule "handle").
        let s = unsafe { smooth_ref(smooth) }?;
        // SAFETY: `out` is NULL or has `cap` writable doubles and `len` is
        // NULL or a writable size_t, neither overlapping the other (header
        // rule "out").
        unsafe { copy_out(&s.smoothed.knot_times, out, cap, len, "knot times") }
    })
}

/// Fills `*violation` (caller-owned; the caller sets its `struct_size`)
/// with failed clearance check `index` (in time order; 0 <= index <
/// min(`vp4d_smooth_info.violations`, 10000): only the first 10,000 are
/// kept); OUT_OF_RANGE past the end. Thread-safe on a shared smoothing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_smooth_get_violation(
    smooth: *const vp4d_smooth,
    index: u64,
    violation: *mut vp4d_violation,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `smooth` is NULL or a live smoothing handle (header rule "handle").
        let s = unsafe { smooth_ref(smooth) }?;
        // SAFETY: `violation` is NULL or a caller-owned vp4d_violation of
        // its struct_size (header rules "out" and "struct_size").
        unsafe { check_out(violation, "violation") }?;
        let list = &s.smoothed.violations;
        let v = usize::try_from(index)
            .ok()
            .and_then(|i| list.get(i))
            .ok_or_else(|| out_of_range(format!("index = {index}: the smoothing has {} violations", list.len())))?;
        let (kind, other) = match v.kind {
            ViolationKind::Map => (VP4D_VIOLATION_MAP, 0),
            ViolationKind::Set => (VP4D_VIOLATION_SET, 0),
            ViolationKind::Actor(a) => (VP4D_VIOLATION_ACTOR, a as u32),
            ViolationKind::Drone(d) => (VP4D_VIOLATION_DRONE, d as u32),
        };
        // SAFETY: `violation` passed check_out above (header rules "out" and
        // "struct_size").
        unsafe {
            write_out(
                violation,
                "violation",
                vp4d_violation {
                    struct_size: std::mem::size_of::<vp4d_violation>() as u32,
                    drone: v.trajectory as u32,
                    kind,
                    other,
                    time: v.time,
                    distance: v.distance,
                    required: v.required,
                    x: v.position.x,
                    y: v.position.y,
                    z: v.position.z,
                },
            )
        }
    })
}

/// Frees a smoothing. NULL is a no-op. No other call may use it during or
/// after this call.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_smooth_free(smooth: *mut vp4d_smooth) {
    // SAFETY: `smooth` is NULL or a handle from vp4d_plan_smooth that the
    // host frees once and no other call uses during or after this one
    // (header rule "handle").
    unsafe { free_handle(smooth) }
}
