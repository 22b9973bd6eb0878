//! The receding-horizon replanner behind a handle (`vp4d_replanner_*`), in
//! the manner of Detour's sliced queries: observe, then bounded work per
//! call until the plan is ready, or all of it in one call.

use std::time::Duration;

use super::coverage::apply_backend;
use super::status::*;
use super::world::world_ref;
use super::{vp4d_pose, vp4d_pose2, vp4d_world};
use crate::coverage::CoverageOptions;
use crate::live::{ActorInput, Observation, OnlineSettings, PlanSource, Replanner};
use crate::world::{DronePose, Pose2};

/// A receding-horizon replanner on one world. Opaque; needs exclusive
/// access (one call at a time; it may move between threads).
pub struct vp4d_replanner {
    inner: Replanner,
}

/// Options of `vp4d_replanner_new`; fill with `vp4d_replanner_desc_init`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct vp4d_replanner_desc {
    /// `sizeof(vp4d_replanner_desc)`.
    pub struct_size: u32,
    /// Steps per plan, at least 2 (default 10).
    pub horizon: u32,
    /// `VP4D_PLANNER_VIEW_SEARCH` (default), `VP4D_PLANNER_SEQUENTIAL`
    /// (value iteration per drone), `VP4D_PLANNER_COORDINATED` or
    /// `VP4D_PLANNER_COORDINATED_SEARCH`.
    pub planner: u32,
    /// `VP4D_BACKEND_*` for rendering views (default `VP4D_BACKEND_CPU`:
    /// each tick makes an engine on its window, which a GPU's setup would
    /// cost more than the tick).
    pub backend: u32,
    /// Worker threads for rendering; 0 = only the calling thread.
    pub threads: u32,
    /// The built-in predictor of observed actors: `VP4D_PREDICTOR_SCRIPT`
    /// (0, the default: the script ahead plus the observed offset and its
    /// trend, fading) or `VP4D_PREDICTOR_OBSERVED` (a constant turn-rate
    /// and velocity Kalman filter on the observations alone). This field
    /// was `reserved` (0) before 0.4.0.
    pub predictor: u32,
    /// Most milliseconds one tick may take (counted from its first
    /// `vp4d_replanner_step`, or from `vp4d_replanner_tick`); 0 = no limit
    /// (default 100).
    pub budget_ms: f64,
    /// Render scale in (0, 1]; 0 = the default (0.1, or the world's when
    /// smaller).
    pub render_scale: f64,
    /// Largest change of an actor pose (metres; radians of heading) under
    /// which a view rendered last tick is still used; 0 = exact (default).
    pub reuse_tolerance: f64,
    /// Since 0.4.0: how many sigmas of the prediction's uncertainty each
    /// actor's keep-out grows by at each look-ahead step (default 3, at most
    /// 3 m more; 0 = the safety radius alone).
    pub keep_out_sigmas: f64,
    /// Since 0.4.0: 1 (default) to end every tick with the safety filter
    /// (the next segment of each drone checked against the latest
    /// observation and replaced by a braking or evading one when it comes
    /// inside a keep-out), 0 to skip it.
    pub safety_filter: u32,
    /// Reserved, 0.
    pub reserved: u32,
}

/// `struct_size` of a `vp4d_replanner_desc` from a header before 0.4.0
/// (without `keep_out_sigmas`, `safety_filter` and `reserved`).
pub const VP4D_REPLANNER_DESC_SIZE_V1: u32 = 48;

/// `vp4d_replanner_desc.predictor`: the script ahead plus the observed
/// offset and its trend, fading (the default).
pub const VP4D_PREDICTOR_SCRIPT: u32 = 0;
/// `vp4d_replanner_desc.predictor`: a CTRV Kalman filter on the observed
/// poses alone, its noise estimated from its own errors.
pub const VP4D_PREDICTOR_OBSERVED: u32 = 1;

/// A horizontal vector: metres or m/s.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct vp4d_vec2 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
}

/// What a drone is to fly at one instant (`vp4d_replanner_get_command`):
/// the reference a flight controller tracks. Metres, seconds, radians, z up.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct vp4d_command {
    /// `sizeof(vp4d_command)`, set by the caller.
    pub struct_size: u32,
    /// The drone.
    pub drone: u32,
    /// Seconds on the world's clock.
    pub time: f64,
    /// Position, metres.
    pub x: f64,
    /// Position, metres.
    pub y: f64,
    /// Position (altitude), metres.
    pub z: f64,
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
    /// Yaw, radians (0 along +x, counter-clockwise).
    pub yaw: f64,
    /// Yaw rate, rad/s.
    pub yaw_rate: f64,
}

// SAFETY: #[repr(C)], and its first field is `struct_size: u32` (asserted below).
unsafe impl StructSize for vp4d_command {
    const NAME: &'static str = "vp4d_command";
}
const _: () = assert!(std::mem::offset_of!(vp4d_command, struct_size) == 0);

// SAFETY: #[repr(C)], and its first field is `struct_size: u32` (asserted below).
unsafe impl StructSize for vp4d_replanner_desc {
    const NAME: &'static str = "vp4d_replanner_desc";
    const FIRST_SIZE: usize = VP4D_REPLANNER_DESC_SIZE_V1 as usize;
}
// The first layout ends where the constant says.
const _: () =
    assert!(std::mem::offset_of!(vp4d_replanner_desc, keep_out_sigmas) == VP4D_REPLANNER_DESC_SIZE_V1 as usize);

/// What the last finished tick did (`vp4d_replanner_get_info`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct vp4d_replanner_info {
    /// `sizeof(vp4d_replanner_info)`, set by the caller.
    pub struct_size: u32,
    /// 1 when a tick has finished (the fields below describe it), else 0.
    pub has_plan: u32,
    /// 1 while a tick is observed and not finished.
    pub in_progress: u32,
    /// Drones (plans to copy out).
    pub drones: u32,
    /// Steps per plan.
    pub horizon: u32,
    /// 1 when the budget ran out before every drone was planned (they fly
    /// their fallbacks: the previous plan shifted, else a myopic plan).
    pub budget_exhausted: u32,
    /// Drones whose plan is the previous tick's, shifted to now.
    pub shifted_drones: u32,
    /// Drones whose plan is the myopic fallback, or staying put (boxed in
    /// over the window by the drones before them or the actors).
    pub myopic_drones: u32,
    /// The tick's time, seconds (the plans' step 0).
    pub time: f64,
    /// Seconds per step.
    pub step_seconds: f64,
    /// Wall time of the tick's work, seconds (summed over its calls; ABI 1
    /// had milliseconds in `millis`).
    pub wall_seconds: f64,
    /// Views rendered by the tick.
    pub views_rendered: u64,
    /// Views carried over from the previous tick.
    pub views_reused: u64,
    /// Sum over the plan's steps of the view reward on the predicted actors.
    pub view_reward: f64,
}

// SAFETY: #[repr(C)], and its first field is `struct_size: u32` (asserted below).
unsafe impl StructSize for vp4d_replanner_info {
    const NAME: &'static str = "vp4d_replanner_info";
}
const _: () = {
    assert!(std::mem::offset_of!(vp4d_replanner_desc, struct_size) == 0);
    assert!(std::mem::offset_of!(vp4d_replanner_info, struct_size) == 0);
    let _: fn(&vp4d_replanner_desc) -> u32 = |d| d.struct_size;
    let _: fn(&vp4d_replanner_info) -> u32 = |d| d.struct_size;
};

fn default_desc() -> vp4d_replanner_desc {
    vp4d_replanner_desc {
        struct_size: std::mem::size_of::<vp4d_replanner_desc>() as u32,
        horizon: 10,
        planner: super::VP4D_PLANNER_VIEW_SEARCH,
        backend: super::VP4D_BACKEND_CPU,
        threads: 0,
        predictor: VP4D_PREDICTOR_SCRIPT,
        budget_ms: 100.0,
        render_scale: 0.0,
        reuse_tolerance: 0.0,
        keep_out_sigmas: crate::live::KEEP_OUT_SIGMAS,
        safety_filter: 1,
        reserved: 0,
    }
}

/// Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
/// rest is written, up to that many bytes) with the defaults: 10 steps, the view search, 100 ms, the CPU at render scale
/// 0.1, the calling thread only, exact reuse, the script predictor, keep-out
/// at 3 sigmas, the safety filter on. Thread-safe.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_replanner_desc_init(desc: *mut vp4d_replanner_desc) -> vp4d_status {
    guard(|| {
        // SAFETY: `desc` is NULL or a caller-owned vp4d_replanner_desc of its struct_size
        // bytes (header rules "out" and "struct_size").
        unsafe { write_out(desc, "desc", default_desc()) }
    })
}

/// A replanner for `world`'s set, drones and actors into `*out` (owned by
/// the caller, free with `vp4d_replanner_free`). `desc` may be NULL for
/// the defaults; it is read during the call only. The replanner keeps its
/// own copy of the world: the world may be freed first. Thread-safe on a
/// shared world; the replanner then needs exclusive access.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_replanner_new(
    world: *const vp4d_world,
    desc: *const vp4d_replanner_desc,
    out: *mut *mut vp4d_replanner,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `world` is NULL or a live world handle (header rule "handle").
        let w = unsafe { world_ref(world) }?;
        // SAFETY: `out` is NULL or writable for a pointer (header rule "out").
        let out = unsafe { out_arg(out, "out") }?;
        // SAFETY: `desc` is NULL or a vp4d_replanner_desc with struct_size
        // set, whole when that is its size, unchanged during the call
        // (header rules "in" and "struct_size").
        let d = unsafe { opt_read_desc(desc, "desc", default_desc()) }?;
        // Planners the replanner does not take (formation, myopic, ...) are
        // refused by Replanner::new, as `desc.planner`.
        let planner = super::plan::planner_of(d.planner, "desc")?;
        if !(d.budget_ms.is_finite() && d.budget_ms >= 0.0) {
            return Err(invalid(format!("desc.budget_ms = {}: must be a finite number >= 0", d.budget_ms)));
        }
        let mut settings = OnlineSettings::new(w);
        settings.horizon = d.horizon as usize;
        settings.planner = planner;
        settings.budget = (d.budget_ms > 0.0).then(|| Duration::from_secs_f64(d.budget_ms / 1e3));
        settings.reuse_tolerance = d.reuse_tolerance;
        settings.predictor = match d.predictor {
            VP4D_PREDICTOR_SCRIPT => crate::live::PredictorKind::Script,
            VP4D_PREDICTOR_OBSERVED => crate::live::PredictorKind::Observed,
            other => {
                return Err(invalid(format!(
                    "desc.predictor = {other}: expected VP4D_PREDICTOR_SCRIPT (0) or VP4D_PREDICTOR_OBSERVED (1)"
                )));
            }
        };
        settings.keep_out_sigmas = d.keep_out_sigmas;
        settings.safety_filter = match d.safety_filter {
            0 => false,
            1 => true,
            other => return Err(invalid(format!("desc.safety_filter = {other}: expected 0 or 1"))),
        };
        if d.reserved != 0 {
            return Err(invalid(format!("desc.reserved = {}: must be 0", d.reserved)));
        }
        let mut coverage = CoverageOptions { threads: Some(d.threads as usize), ..settings.coverage };
        if d.render_scale != 0.0 {
            coverage.render_scale = Some(d.render_scale);
        }
        apply_backend(d.backend, "desc", &mut coverage)?;
        settings.coverage = coverage;
        let r = Replanner::new(w, settings).map_err(|e| Failure::from(e.at("desc")))?;
        new_handle(out, vp4d_replanner { inner: r });
        Ok(())
    })
}

/// The replanner behind a handle argument named `replanner`.
///
/// # Safety
///
/// `r` is NULL or a live replanner handle this call has to itself (header
/// rule "handle").
unsafe fn replanner_mut<'a>(r: *mut vp4d_replanner) -> Result<&'a mut Replanner, Failure> {
    // SAFETY: a non-NULL `r` is a live handle from vp4d_replanner_new to
    // which this call has exclusive access (this function's contract).
    unsafe { mut_arg(r, "replanner") }.map(|r| &mut r.inner)
}

/// Starts a tick at `time` (seconds on the world's clock, after the last
/// observation's): `drone_count` drone poses at `drones` (every drone, in
/// order, where it actually is) and `actor_count` actor ground poses at
/// `actors`, which are either every actor's pose now (`actor_count` = the
/// world's actors; the replanner's predictor predicts, `desc.predictor`) or
/// every actor's predicted poses at `time` and
/// the `horizon - 1` steps after it, actor-major (`actors[a * horizon +
/// k]`; `actor_count` = actors x horizon). Each drone's velocity is taken
/// to be the last plan's where the drone is where that plan has it, else
/// rest (`vp4d_replanner_observe_with_velocities` gives it). Everything is copied. A tick
/// in progress is abandoned. On failure (NaN, wrong counts, time not after
/// the last observation, a drone off the map or in an obstacle, an actor
/// off the map) the message names the field, and the replanner is as it
/// was (its last plan stays). Needs exclusive access.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_replanner_observe(
    replanner: *mut vp4d_replanner,
    time: f64,
    drones: *const vp4d_pose,
    drone_count: usize,
    actors: *const vp4d_pose2,
    actor_count: usize,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `replanner` is NULL or a live replanner handle this call
        // has to itself (header rule "handle").
        let r = unsafe { replanner_mut(replanner) }?;
        // SAFETY: `drones` and `actors` are NULL or point to that many
        // elements the host does not change during the call (header rule "in").
        let (ds, xs) =
            unsafe { (slice_arg(drones, drone_count, "drones")?, slice_arg(actors, actor_count, "actors")?) };
        observe(r, time, ds, &[], xs)
    })
}

/// `vp4d_replanner_observe` with each drone's horizontal velocity now
/// (m/s): `velocity_count` = the drones, in order (0: as
/// `vp4d_replanner_observe`). The replanner plans from position and
/// velocity, so consecutive commands join into one flight within the
/// limits. Same rules otherwise.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_replanner_observe_with_velocities(
    replanner: *mut vp4d_replanner,
    time: f64,
    drones: *const vp4d_pose,
    drone_count: usize,
    velocities: *const vp4d_vec2,
    velocity_count: usize,
    actors: *const vp4d_pose2,
    actor_count: usize,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `replanner` is NULL or a live replanner handle this call
        // has to itself (header rule "handle").
        let r = unsafe { replanner_mut(replanner) }?;
        // SAFETY: `drones`, `velocities` and `actors` are NULL or point to
        // that many elements the host does not change during the call
        // (header rule "in").
        let (ds, vs, xs) = unsafe {
            (
                slice_arg(drones, drone_count, "drones")?,
                slice_arg(velocities, velocity_count, "velocities")?,
                slice_arg(actors, actor_count, "actors")?,
            )
        };
        if !vs.is_empty() && vs.len() != ds.len() {
            return Err(invalid(format!("velocity_count = {}: expected 0 or one per drone ({})", vs.len(), ds.len())));
        }
        observe(r, time, ds, vs, xs)
    })
}

/// The observation of the two observe calls, converted and handed over.
fn observe(r: &mut Replanner, time: f64, ds: &[vp4d_pose], vs: &[vp4d_vec2], xs: &[vp4d_pose2]) -> Result<(), Failure> {
    let n_actors = r.world().actors().len();
    let h = r.settings().horizon;
    let actor_count = xs.len();
    let poses: Vec<Pose2> = xs.iter().map(|p| Pose2::new(p.x, p.y, p.yaw)).collect();
    let input = if actor_count == n_actors {
        ActorInput::Observed(poses)
    } else if actor_count == n_actors * h {
        ActorInput::Predicted(poses.chunks(h).map(<[Pose2]>::to_vec).collect())
    } else {
        return Err(invalid(format!(
            "actor_count = {actor_count}: expected the actors' poses now ({n_actors}) or their predictions \
             over the horizon ({n_actors} x {h} = {})",
            n_actors * h
        )));
    };
    let obs = Observation {
        time,
        drones: ds.iter().map(|p| DronePose::new(p.x, p.y, p.z, p.yaw)).collect(),
        velocities: vs.iter().map(|v| glam::DVec2::new(v.x, v.y)).collect(),
        actors: input,
    };
    r.observe(obs)?;
    Ok(())
}

/// Does up to `max_work` units of the observed tick's work (a unit is one
/// drone's plan; the coordinated planners do all in one) and sets `*done`
/// (1 when the plan is ready, else 0). Returns `VP4D_STATUS_IN_PROGRESS`
/// (not an error) while work remains, OK when the plan is ready. The
/// tick's budget counts from its first call. INVALID_ARGUMENT without an
/// observed tick. Needs exclusive access.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_replanner_step(
    replanner: *mut vp4d_replanner,
    max_work: u32,
    done: *mut u32,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `replanner` is NULL or a live replanner handle this call
        // has to itself (header rule "handle").
        let r = unsafe { replanner_mut(replanner) }?;
        // SAFETY: `done` is NULL or a writable uint32_t apart from the
        // replanner (header rule "out").
        let done = unsafe { out_arg(done, "done") }?;
        let finished = r.step(max_work as usize)?;
        done.write(finished as u32);
        if finished { Ok(()) } else { Err(Failure(VP4D_STATUS_IN_PROGRESS, String::new())) }
    })
}

/// Finishes the observed tick in one call, within `budget_ms`
/// milliseconds counted from this call (0: the replanner's budget).
/// INVALID_ARGUMENT without an observed tick. Needs exclusive access.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_replanner_tick(replanner: *mut vp4d_replanner, budget_ms: f64) -> vp4d_status {
    guard(|| {
        // SAFETY: `replanner` is NULL or a live replanner handle this call
        // has to itself (header rule "handle").
        let r = unsafe { replanner_mut(replanner) }?;
        if !(budget_ms.is_finite() && budget_ms >= 0.0) {
            return Err(invalid(format!("budget_ms = {budget_ms}: must be a finite number >= 0")));
        }
        r.finish((budget_ms > 0.0).then(|| Duration::from_secs_f64(budget_ms / 1e3)))?;
        Ok(())
    })
}

/// Copies drone `drone`'s plan of the last finished tick, one pose per
/// step (`horizon` poses at `time + k * step`; pose 1 is the next pose to
/// fly), into `out` (caller-owned, capacity `cap`; NULL when `cap` is 0);
/// `*len` = the horizon; BUFFER_TOO_SMALL when `cap` is less,
/// OUT_OF_RANGE for a drone the world lacks, INVALID_ARGUMENT before any
/// tick has finished. Needs exclusive access (like every replanner call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_replanner_get_plan(
    replanner: *mut vp4d_replanner,
    drone: u32,
    out: *mut vp4d_pose,
    cap: usize,
    len: *mut usize,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `replanner` is NULL or a live replanner handle this call
        // has to itself (header rule "handle").
        let r = unsafe { replanner_mut(replanner) }?;
        let plan = r.plan().ok_or_else(|| invalid("replanner: no tick has finished yet".into()))?;
        let poses = plan
            .poses
            .get(drone as usize)
            .ok_or_else(|| out_of_range(format!("drone = {drone}: the world has {} drones", plan.poses.len())))?;
        let c: Vec<vp4d_pose> = poses.iter().map(|&p| p.into()).collect();
        // SAFETY: `out` is NULL or has `cap` writable poses and `len` is a
        // writable size_t, neither overlapping the other (header rule "out").
        unsafe { copy_out(&c, out, cap, len, "poses") }
    })
}

/// Fills `*out` (caller-owned; the caller sets `out->struct_size`, the
/// rest is written on success) with drone `drone`'s command `tau` seconds
/// after the last finished tick's time: position, velocity, acceleration,
/// yaw and yaw rate along the planned flight (`0 <= tau <= (horizon - 1) *
/// step`; up to one step is what to fly until the next tick; on the
/// dynamic lattice within the drone's limits). OUT_OF_RANGE for a drone
/// the world lacks or a `tau` outside the plan, INVALID_ARGUMENT before any
/// tick has finished. Needs exclusive access (like every replanner call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_replanner_get_command(
    replanner: *mut vp4d_replanner,
    drone: u32,
    tau: f64,
    out: *mut vp4d_command,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `replanner` is NULL or a live replanner handle this call
        // has to itself (header rule "handle").
        let r = unsafe { replanner_mut(replanner) }?;
        // SAFETY: `out` is NULL or a caller-owned vp4d_command of its
        // struct_size (header rules "out" and "struct_size").
        unsafe { check_out(out, "out") }?;
        let plan = r.plan().ok_or_else(|| invalid("replanner: no tick has finished yet".into()))?;
        if drone as usize >= plan.flights.len() {
            return Err(out_of_range(format!("drone = {drone}: the world has {} drones", plan.flights.len())));
        }
        let end = plan.flights[drone as usize].len() as f64 * plan.step;
        let c = plan
            .command(drone as usize, tau)
            .ok_or_else(|| out_of_range(format!("tau = {tau}: must be within [0, {end}] seconds of the plan")))?;
        let v = vp4d_command {
            struct_size: std::mem::size_of::<vp4d_command>() as u32,
            drone,
            time: c.time,
            x: c.position.x,
            y: c.position.y,
            z: c.position.z,
            vx: c.velocity.x,
            vy: c.velocity.y,
            vz: c.velocity.z,
            ax: c.acceleration.x,
            ay: c.acceleration.y,
            az: c.acceleration.z,
            yaw: c.yaw,
            yaw_rate: c.yaw_rate,
        };
        // SAFETY: `out` passed check_out above (header rules "out" and
        // "struct_size").
        unsafe { write_out(out, "out", v) }
    })
}

/// Fills `*info` (caller-owned; the caller sets `info->struct_size`, the
/// rest is written on success) with what the last finished tick did.
/// Needs exclusive access (like every replanner call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_replanner_get_info(
    replanner: *mut vp4d_replanner,
    info: *mut vp4d_replanner_info,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `replanner` is NULL or a live replanner handle this call
        // has to itself (header rule "handle").
        let r = unsafe { replanner_mut(replanner) }?;
        // SAFETY: `info` is NULL or a caller-owned vp4d_replanner_info of
        // its struct_size (header rules "out" and "struct_size").
        unsafe { check_out(info, "info") }?;
        let mut v = vp4d_replanner_info {
            struct_size: std::mem::size_of::<vp4d_replanner_info>() as u32,
            has_plan: 0,
            in_progress: r.in_progress() as u32,
            drones: r.world().drones().len() as u32,
            horizon: r.settings().horizon as u32,
            budget_exhausted: 0,
            shifted_drones: 0,
            myopic_drones: 0,
            time: 0.0,
            step_seconds: r.world().time().step,
            wall_seconds: 0.0,
            views_rendered: 0,
            views_reused: 0,
            view_reward: 0.0,
        };
        if let Some(p) = r.plan() {
            let count = |s: PlanSource| p.stats.sources.iter().filter(|&&x| x == s).count() as u32;
            v.has_plan = 1;
            v.budget_exhausted = p.stats.budget_exhausted as u32;
            v.shifted_drones = count(PlanSource::Shifted);
            v.myopic_drones = count(PlanSource::Myopic) + count(PlanSource::Hold);
            v.time = p.time;
            v.wall_seconds = p.stats.millis / 1e3;
            v.views_rendered = p.stats.views_rendered;
            v.views_reused = p.stats.views_reused;
            v.view_reward = p.view_rewards.iter().sum();
        }
        // SAFETY: `info` passed check_out above (header rules "out" and
        // "struct_size").
        unsafe { write_out(info, "info", v) }
    })
}

/// Frees a replanner. NULL is a no-op. No other call may use the
/// replanner during or after this call.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_replanner_free(replanner: *mut vp4d_replanner) {
    // SAFETY: `replanner` is NULL or a handle from vp4d_replanner_new that
    // the host frees once and no other call uses during or after this one
    // (header rule "handle").
    unsafe { free_handle(replanner) }
}
