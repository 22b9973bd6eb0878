//! Planning and evaluation.

use std::ffi::{c_char, c_void};

use super::status::*;
use super::world::{vp4d_pose, vp4d_world, world_ref};
use crate::coverage::CoverageEngine;
use crate::plan::{Plan, PlannerKind, Trajectory};
use crate::world::DronePose;

/// A finished plan. Opaque; immutable, safe to read from many threads.
pub struct vp4d_plan {
    plan: Plan,
    json: String,
}

/// Planners for `vp4d_plan_desc.planner`.
pub const VP4D_PLANNER_SEQUENTIAL: u32 = 0;
/// Sequential greedy ignoring other drones (collisions counted).
pub const VP4D_PLANNER_SEQUENTIAL_UNCONSTRAINED: u32 = 1;
/// The actor-formation baseline.
pub const VP4D_PLANNER_FORMATION: u32 = 2;
/// What the scenario file asks for.
pub const VP4D_PLANNER_FROM_FILE: u32 = 3;
/// Coordinated (CBS-style) planning, value iteration per drone: no breaches.
pub const VP4D_PLANNER_COORDINATED: u32 = 4;
/// Coordinated planning with the best-first view search per drone (fast).
pub const VP4D_PLANNER_COORDINATED_SEARCH: u32 = 5;
/// Sequential greedy with inter-robot constraints, view search per drone.
pub const VP4D_PLANNER_VIEW_SEARCH: u32 = 6;
/// The myopic baseline: each drone takes the best next step only, drones in order.
pub const VP4D_PLANNER_MYOPIC: u32 = 7;

/// Progress callback: `fraction` in [0, 1]; return 0 to cancel, non-zero to
/// go on. Called only during `vp4d_plan_run`, on the thread that called it,
/// with `vp4d_plan_desc.user`; it must return normally (no longjmp, no C++
/// exception) and may call vp4d functions other than `_free` on the world
/// being planned.
pub type vp4d_progress_fn = Option<unsafe extern "C" fn(user: *mut c_void, fraction: f64) -> i32>;

/// Options of `vp4d_plan_run`; fill with `vp4d_plan_desc_init`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct vp4d_plan_desc {
    /// `sizeof(vp4d_plan_desc)`.
    pub struct_size: u32,
    /// `VP4D_PLANNER_*`.
    pub planner: u32,
    /// Planning rounds (> 1: round robin); 0 = the file's.
    pub iterations: u32,
    /// Worker threads for rendering; 0 = only the caller's thread.
    pub threads: u32,
    /// 1: use `stationary_bonus` as the only bonus; 0: the world's defaults.
    pub override_bonus: u32,
    /// `VP4D_BACKEND_*` for rendering views (0 = auto).
    pub backend: u32,
    /// Bonus per drone and step without motion (see `override_bonus`).
    pub stationary_bonus: f64,
    /// Render scale in (0, 1]; 0 = the world's default.
    pub render_scale: f64,
    /// Optional progress / cancel callback.
    pub progress: vp4d_progress_fn,
    /// Passed to `progress` unchanged.
    pub user: *mut c_void,
}

/// Summary of a plan.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct vp4d_plan_summary_t {
    /// `sizeof(vp4d_plan_summary_t)`, set by the caller.
    pub struct_size: u32,
    /// Trajectories (world drones, or formation drones).
    pub drones: u32,
    /// Steps per trajectory.
    pub steps: u32,
    /// Drones in at least one inter-robot conflict.
    pub collisions: u32,
    /// Mean over steps of the view reward.
    pub mean_view_reward: f64,
    /// The same divided by the number of drones (the thesis's Table 3.2 figure).
    pub mean_view_reward_per_drone: f64,
    /// Planning time, seconds.
    pub wall_seconds: f64,
}

fn default_desc() -> vp4d_plan_desc {
    vp4d_plan_desc {
        struct_size: std::mem::size_of::<vp4d_plan_desc>() as u32,
        planner: VP4D_PLANNER_FROM_FILE,
        iterations: 0,
        threads: 0,
        override_bonus: 0,
        backend: super::coverage::VP4D_BACKEND_AUTO,
        stationary_bonus: 0.0,
        render_scale: 0.0,
        progress: None,
        user: std::ptr::null_mut(),
    }
}

/// The summary record of an evaluation.
fn summary_of(e: &crate::plan::Evaluation, drones: usize, wall_seconds: f64) -> vp4d_plan_summary_t {
    vp4d_plan_summary_t {
        struct_size: std::mem::size_of::<vp4d_plan_summary_t>() as u32,
        drones: drones as u32,
        steps: e.view_reward_per_step.len() as u32,
        collisions: e.collisions as u32,
        mean_view_reward: e.mean_view_reward,
        mean_view_reward_per_drone: e.mean_view_reward_per_drone,
        wall_seconds,
    }
}

// SAFETY: #[repr(C)], and its first field is `struct_size: u32` (asserted below).
unsafe impl StructSize for vp4d_plan_desc {
    const NAME: &'static str = "vp4d_plan_desc";
}
// SAFETY: #[repr(C)], and its first field is `struct_size: u32` (asserted below).
unsafe impl StructSize for vp4d_plan_summary_t {
    const NAME: &'static str = "vp4d_plan_summary_t";
}
// What the two impls above rest on: `struct_size` is a u32 at offset 0.
const _: () = {
    assert!(std::mem::offset_of!(vp4d_plan_desc, struct_size) == 0);
    assert!(std::mem::offset_of!(vp4d_plan_summary_t, struct_size) == 0);
    let _: fn(&vp4d_plan_desc) -> u32 = |d| d.struct_size;
    let _: fn(&vp4d_plan_summary_t) -> u32 = |s| s.struct_size;
};

/// Fills `*desc` (caller-owned; its old contents are ignored) with
/// defaults: the file's planner and rounds, the world's bonuses and render
/// scale, the caller's thread only, no callback. Thread-safe.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_plan_desc_init(desc: *mut vp4d_plan_desc) -> vp4d_status {
    guard(|| {
        // SAFETY: `desc` is NULL or valid for writing a vp4d_plan_desc
        // (header rule "out").
        let d = unsafe { out_arg(desc, "desc") }?;
        d.write(default_desc());
        Ok(())
    })
}

/// The plan behind a handle argument named `plan`.
///
/// # Safety
///
/// `p` is NULL or a live plan handle (header rule "handle").
unsafe fn plan_ref<'a>(p: *const vp4d_plan) -> Result<&'a vp4d_plan, Failure> {
    // SAFETY: a non-NULL `p` is a live handle from vp4d_plan_run, never
    // written after it was made (this function's contract).
    unsafe { ref_arg(p, "plan") }
}

/// Plans `world` into `*out` (owned by the caller, free with
/// `vp4d_plan_free`). `desc` may be NULL for the defaults; it is read
/// during the call only, and its `progress` callback is called only during
/// the call, on the calling thread, with `desc->user`. Returns CANCELLED
/// when the callback asked to stop, INFEASIBLE when a drone has no valid
/// trajectory. Blocks the calling thread; the world may be shared with
/// other threads meanwhile, and the plan does not depend on it afterwards.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_plan_run(
    world: *const vp4d_world,
    desc: *const vp4d_plan_desc,
    out: *mut *mut vp4d_plan,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `world` is NULL or a live world handle (header rule "handle").
        let w = unsafe { ref_arg(world, "world") }?;
        // SAFETY: `out` is NULL or valid for writing one pointer, apart from
        // the other arguments (header rule "out").
        let out = unsafe { out_arg(out, "out") }?;
        // SAFETY: `desc` is NULL or a vp4d_plan_desc with struct_size set,
        // whole when that is large enough, unchanged during the call (header
        // rules "in" and "struct_size"; its callback: rule "callback").
        let d = unsafe { opt_sized_ref_arg(desc, "desc") }?.copied().unwrap_or_else(default_desc);
        let planner = match d.planner {
            VP4D_PLANNER_SEQUENTIAL => PlannerKind::Sequential,
            VP4D_PLANNER_SEQUENTIAL_UNCONSTRAINED => PlannerKind::SequentialUnconstrained,
            VP4D_PLANNER_FORMATION => PlannerKind::Formation,
            VP4D_PLANNER_FROM_FILE => crate::setup::planner_kind(&w.scenario)?,
            VP4D_PLANNER_COORDINATED => PlannerKind::Coordinated,
            VP4D_PLANNER_COORDINATED_SEARCH => PlannerKind::CoordinatedSearch,
            VP4D_PLANNER_VIEW_SEARCH => PlannerKind::ViewSearch,
            VP4D_PLANNER_MYOPIC => PlannerKind::Myopic,
            other => return Err(invalid(format!("desc.planner = {other}: expected a VP4D_PLANNER_* value"))),
        };
        let mut settings = crate::setup::plan_settings_with(&w.scenario, planner);
        if d.iterations > 0 {
            settings.iterations = d.iterations;
        }
        if d.override_bonus != 0 {
            if !(d.stationary_bonus.is_finite() && d.stationary_bonus >= 0.0) {
                return Err(invalid(format!(
                    "desc.stationary_bonus = {}: must be finite and >= 0",
                    d.stationary_bonus
                )));
            }
            settings.bonuses =
                crate::objective::Bonuses { stationary: d.stationary_bonus, ..crate::objective::Bonuses::NONE };
        }
        if d.render_scale != 0.0 {
            settings.coverage.render_scale = Some(d.render_scale);
        }
        settings.coverage.threads = Some(d.threads as usize);
        super::coverage::apply_backend(d.backend, &mut settings.coverage)?;
        let (callback, user) = (d.progress, d.user);
        // The closure holds `user`, a raw pointer, so it is neither Send nor
        // Sync: plan::run can only call it on this thread, during this call.
        let mut progress = |f: f64| match callback {
            // SAFETY: `cb` is a function of vp4d_progress_fn's signature, and
            // the host asked for it to be called with `user`, on the calling
            // thread during vp4d_plan_run, which is when and where this runs
            // (header rule "callback"). An unwinding callback would abort
            // (extern "C"), never unwind through Rust.
            Some(cb) => (unsafe { cb(user, f) }) != 0,
            None => true,
        };
        let plan = crate::plan::run(&w.scenario.world, &settings, &mut progress)?
            .ok_or_else(|| Failure(VP4D_STATUS_CANCELLED, "planning was cancelled by the progress callback".into()))?;
        let json = crate::plan::json::plan_json(&w.scenario.world, &plan);
        new_handle(out, vp4d_plan { plan, json });
        Ok(())
    })
}

/// Frees a plan. NULL is a no-op. No other call may use the plan during or
/// after this call.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_plan_free(plan: *mut vp4d_plan) {
    // SAFETY: `plan` is NULL or a handle from vp4d_plan_run that the host
    // frees once and no other call uses during or after this one (header
    // rule "handle").
    unsafe { free_handle(plan) }
}

/// Trajectory `drone` as one pose per step (native conventions) into `out`
/// (caller-owned, capacity `cap`; NULL when `cap` is 0); `*len` = number of
/// steps; BUFFER_TOO_SMALL if `cap` is less. Thread-safe on a shared plan.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_plan_trajectory(
    plan: *const vp4d_plan,
    drone: u32,
    out: *mut vp4d_pose,
    cap: usize,
    len: *mut usize,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `plan` is NULL or a live plan handle (header rule "handle").
        let p = unsafe { plan_ref(plan) }?;
        let tr = p.plan.trajectories.get(drone as usize).ok_or_else(|| {
            out_of_range(format!("drone = {drone}: the plan has {} trajectories", p.plan.trajectories.len()))
        })?;
        let poses: Vec<vp4d_pose> = tr.poses.iter().map(|q| vp4d_pose { x: q.x, y: q.y, z: q.z, yaw: q.yaw }).collect();
        // SAFETY: `out` is NULL or has `cap` writable poses and `len` is NULL
        // or a writable size_t, neither overlapping the other (header rule "out").
        unsafe { copy_out(&poses, out, cap, len, "poses") }
    })
}

/// The view reward at every step into `out` (caller-owned, capacity `cap`
/// doubles; NULL when `cap` is 0); `*len` = number of steps;
/// BUFFER_TOO_SMALL if `cap` is less. Thread-safe on a shared plan.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_plan_view_rewards(
    plan: *const vp4d_plan,
    out: *mut f64,
    cap: usize,
    len: *mut usize,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `plan` is NULL or a live plan handle (header rule "handle").
        let p = unsafe { plan_ref(plan) }?;
        // SAFETY: `out` is NULL or has `cap` writable doubles and `len` is
        // NULL or a writable size_t, neither overlapping the other (header
        // rule "out").
        unsafe { copy_out(&p.plan.evaluation.view_reward_per_step, out, cap, len, "values") }
    })
}

/// Fills `*summary` (caller-owned; the caller sets `summary->struct_size`,
/// the rest is written on success). Thread-safe on a shared plan.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_plan_summary(plan: *const vp4d_plan, summary: *mut vp4d_plan_summary_t) -> vp4d_status {
    guard(|| {
        // SAFETY: `plan` is NULL or a live plan handle (header rule "handle").
        let p = unsafe { plan_ref(plan) }?;
        // SAFETY: `summary` is NULL or a caller-owned vp4d_plan_summary_t of
        // at least its struct_size bytes (header rules "out" and "struct_size").
        let s = unsafe { sized_out_arg(summary, "summary") }?;
        s.write(summary_of(&p.plan.evaluation, p.plan.trajectories.len(), p.plan.wall_seconds));
        Ok(())
    })
}

/// The plan as JSON (schema `vp4d-plan/1`, as `vp4d plan --json` writes),
/// NUL-terminated, into `buf` (caller-owned, `cap` bytes; NULL when `cap`
/// is 0); `*len` = bytes needed including the NUL; BUFFER_TOO_SMALL if
/// `cap` is less. Thread-safe on a shared plan.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_plan_to_json(
    plan: *const vp4d_plan,
    buf: *mut c_char,
    cap: usize,
    len: *mut usize,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `plan` is NULL or a live plan handle (header rule "handle").
        let p = unsafe { plan_ref(plan) }?;
        // SAFETY: `buf` is NULL or has `cap` writable bytes and `len` is NULL
        // or a writable size_t, neither overlapping the other (header rule "out").
        unsafe { copy_out_str(p.json.as_bytes(), buf, cap, len) }
    })
}

/// Scores given trajectories: `poses` holds `drones * steps` poses,
/// drone-major (`poses[d * steps + t]`, every world drone, every step),
/// filmed with the world's cameras; read during the call only. Fills
/// `*summary` (caller-owned, `struct_size` set by the caller; its
/// `wall_seconds` is 0) and, when `rewards` is not NULL, the per-step view
/// reward (`steps` doubles into the caller's `rewards_cap`;
/// BUFFER_TOO_SMALL when that is less). Thread-safe on a shared world.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_evaluate(
    world: *const vp4d_world,
    poses: *const vp4d_pose,
    count: usize,
    rewards: *mut f64,
    rewards_cap: usize,
    summary: *mut vp4d_plan_summary_t,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `world` is NULL or a live world handle (header rule "handle").
        let w = unsafe { world_ref(world) }?;
        // SAFETY: `summary` is NULL or a caller-owned vp4d_plan_summary_t of
        // at least its struct_size bytes, apart from the other arguments
        // (header rules "out" and "struct_size").
        let s = unsafe { sized_out_arg(summary, "summary") }?;
        let (drones, steps) = (w.drones().len(), w.time().horizon);
        if count != drones * steps {
            return Err(invalid(format!("count = {count}: expected drones * steps = {drones} * {steps}")));
        }
        // SAFETY: `poses` is NULL or points to `count` poses the host does
        // not change during the call (header rule "in").
        let all = unsafe { slice_arg(poses, count, "poses") }?;
        let rewards = if rewards.is_null() {
            None
        } else {
            // SAFETY: a non-NULL `rewards` has `rewards_cap` writable
            // doubles, apart from the other arguments (header rule "out").
            Some(unsafe { out_buf_arg(rewards, rewards_cap, steps, "rewards", "values") }?)
        };
        let trs: Vec<Trajectory> = (0..drones)
            .map(|d| Trajectory {
                drone: d,
                camera: w.drones()[d].camera,
                safety_radius: w.drones()[d].safety_radius,
                poses: all[d * steps..(d + 1) * steps].iter().map(|p| DronePose::new(p.x, p.y, p.z, p.yaw)).collect(),
                pitch: None,
            })
            .collect();
        let engine = CoverageEngine::new(w, Default::default())?;
        let e = crate::plan::evaluate(w, &engine, &trs)?;
        if let Some(dst) = rewards {
            for (d, &r) in dst.iter_mut().zip(&e.view_reward_per_step) {
                d.write(r);
            }
        }
        s.write(summary_of(&e, drones, 0.0));
        Ok(())
    })
}
