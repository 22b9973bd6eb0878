//! Planning and evaluation.

use std::ffi::{c_char, c_void};

use super::status::*;
use super::world::{vp4d_camera, vp4d_pose, vp4d_world, world_ref};
use crate::coverage::CoverageEngine;
use crate::plan::{Flown, Intrinsics};
use crate::plan::{Plan, PlannerKind, Trajectory, check_focal_weight, check_time_budget};
use crate::world::{DronePose, MotionModel};

/// A finished plan. Opaque; immutable, safe to read from many threads.
pub struct vp4d_plan {
    pub(crate) plan: Plan,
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
/// The formation baseline tracked within each drone's limits (what it flies).
pub const VP4D_PLANNER_FORMATION_FLYABLE: u32 = 8;

/// Motion models for `vp4d_plan_desc.motion`: the scenario's own
/// (`lattice.motion`; the default).
pub const VP4D_MOTION_FROM_FILE: u32 = 0;
/// The dynamic lattice: velocity in the state, every step a primitive
/// within the drone's speed, acceleration and yaw limits (what is planned
/// is what is flown).
pub const VP4D_MOTION_DYNAMIC: u32 = 1;
/// Hops at full speed within the speed and yaw-rate limits (the smoothing
/// re-times them to fly).
pub const VP4D_MOTION_LIMITS: u32 = 2;
/// One cell and one heading a step, whatever the limits (the
/// GreedyPerspectives reference's lattice).
pub const VP4D_MOTION_ONE_CELL: u32 = 3;

/// The motion model a `vp4d_plan_desc.motion` code asks for (`None`: the
/// file's).
fn motion_of(code: u32, arg: &str) -> Result<Option<MotionModel>, Failure> {
    Ok(match code {
        VP4D_MOTION_FROM_FILE => None,
        VP4D_MOTION_DYNAMIC => Some(MotionModel::Dynamic),
        VP4D_MOTION_LIMITS => Some(MotionModel::Limits),
        VP4D_MOTION_ONE_CELL => Some(MotionModel::OneCell),
        other => return Err(invalid(format!("{arg}.motion = {other}: expected a VP4D_MOTION_* value"))),
    })
}

/// The planner of a `VP4D_PLANNER_*` code other than
/// `VP4D_PLANNER_FROM_FILE` (which needs the scenario): the one mapping of
/// the codes, for plans and replanners alike (which planners a replanner
/// takes is `OnlineSettings::validate`'s to say).
pub(super) fn planner_of(code: u32, arg: &str) -> Result<PlannerKind, Failure> {
    Ok(match code {
        VP4D_PLANNER_SEQUENTIAL => PlannerKind::Sequential,
        VP4D_PLANNER_SEQUENTIAL_UNCONSTRAINED => PlannerKind::SequentialUnconstrained,
        VP4D_PLANNER_FORMATION => PlannerKind::Formation,
        VP4D_PLANNER_COORDINATED => PlannerKind::Coordinated,
        VP4D_PLANNER_COORDINATED_SEARCH => PlannerKind::CoordinatedSearch,
        VP4D_PLANNER_VIEW_SEARCH => PlannerKind::ViewSearch,
        VP4D_PLANNER_MYOPIC => PlannerKind::Myopic,
        VP4D_PLANNER_FORMATION_FLYABLE => PlannerKind::FormationFlyable,
        VP4D_PLANNER_FROM_FILE => {
            return Err(invalid(format!(
                "{arg}.planner = {code} (VP4D_PLANNER_FROM_FILE): not taken here; name the planner"
            )));
        }
        other => return Err(invalid(format!("{arg}.planner = {other}: expected a VP4D_PLANNER_* value"))),
    })
}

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
    pub has_stationary_bonus: u32,
    /// `VP4D_BACKEND_*` for rendering views (0 = auto).
    pub backend: u32,
    /// Bonus per drone and step without motion (with `has_stationary_bonus`).
    pub stationary_bonus: f64,
    /// Render scale in (0, 1]; 0 = the world's default.
    pub render_scale: f64,
    /// Optional progress / cancel callback.
    pub progress: vp4d_progress_fn,
    /// Passed to `progress` unchanged.
    pub user: *mut c_void,
    // Fields below were added in 0.2; a caller built against 0.1 passes
    // the shorter struct_size and gets their defaults.
    /// Coordinated planners: most seconds in the constraint tree (the
    /// sequential plan they start from is always made); when it runs out the
    /// best breach-free plan found is returned. 0 = no limit.
    pub time_budget_seconds: f64,
    /// Coordinated planners: the focal factor w >= 1 (among open nodes
    /// within a factor w of the best objective, the one with the fewest
    /// breaches is expanded; 1 = best-first). 0 = the default (1.01).
    pub focal_weight: f64,
    /// Coordinated planners: most constraint-tree nodes expanded; 0 = the
    /// default (200).
    pub coordinated_nodes: u32,
    /// `VP4D_MOTION_*`: the lattice to plan on; 0 = the file's
    /// (`VP4D_MOTION_FROM_FILE`). Was `reserved` (always 0) before 0.3.0.
    pub motion: u32,
}

/// `struct_size` of a `vp4d_plan_desc` from a 0.1 header (without the
/// coordinated planners' budgets).
pub const VP4D_PLAN_DESC_SIZE_V1: u32 = 56;

/// Summary of a plan.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct vp4d_plan_summary {
    /// Set to `sizeof(vp4d_plan_summary)` by the caller; vp4d writes the
    /// number of bytes it filled (the caller's size or, when that is larger,
    /// its own).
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
    // Fields below were added in 0.2; a caller built against 0.1 passes
    // the shorter struct_size and gets only the fields above.
    /// Conflicting (drone pair, step) events.
    pub conflict_events: u32,
    /// Coordinated planners: constraint-tree nodes expanded (0 otherwise).
    pub coordinated_nodes_expanded: u32,
    /// Coordinated planners: 1 when the node or time budget ran out, so the
    /// plan is the best breach-free plan found by then (0 otherwise).
    pub coordinated_budget_exhausted: u32,
    /// Coordinated planners: 1 when the plan is the sequential plan the
    /// tree started from and could not beat (0 otherwise).
    pub coordinated_from_incumbent: u32,
}

/// `struct_size` of a `vp4d_plan_summary` from a 0.1 header.
pub const VP4D_PLAN_SUMMARY_SIZE_V1: u32 = 40;

// The 0.1 layouts end where these constants say.
const _: () = {
    assert!(std::mem::offset_of!(vp4d_plan_desc, time_budget_seconds) == VP4D_PLAN_DESC_SIZE_V1 as usize);
    assert!(std::mem::offset_of!(vp4d_plan_summary, conflict_events) == VP4D_PLAN_SUMMARY_SIZE_V1 as usize);
};

/// The defaults of `vp4d_plan_desc_init`.
pub(super) fn default_plan_desc() -> vp4d_plan_desc {
    vp4d_plan_desc {
        struct_size: std::mem::size_of::<vp4d_plan_desc>() as u32,
        planner: VP4D_PLANNER_FROM_FILE,
        iterations: 0,
        threads: 0,
        has_stationary_bonus: 0,
        backend: super::coverage::VP4D_BACKEND_AUTO,
        stationary_bonus: 0.0,
        render_scale: 0.0,
        progress: None,
        user: std::ptr::null_mut(),
        time_budget_seconds: 0.0,
        focal_weight: 0.0,
        coordinated_nodes: 0,
        motion: VP4D_MOTION_FROM_FILE,
    }
}

/// The summary record of an evaluation (and a coordinated run's stats).
fn summary_of(
    e: &crate::plan::Evaluation,
    drones: usize,
    wall_seconds: f64,
    tree: Option<&crate::plan::CoordinatedStats>,
) -> vp4d_plan_summary {
    vp4d_plan_summary {
        struct_size: std::mem::size_of::<vp4d_plan_summary>() as u32,
        drones: drones as u32,
        steps: e.view_reward_per_step.len() as u32,
        collisions: e.collisions as u32,
        mean_view_reward: e.mean_view_reward,
        mean_view_reward_per_drone: e.mean_view_reward_per_drone,
        wall_seconds,
        conflict_events: e.conflict_events as u32,
        coordinated_nodes_expanded: tree.map_or(0, |t| t.expanded as u32),
        coordinated_budget_exhausted: tree.is_some_and(|t| t.budget_exhausted) as u32,
        coordinated_from_incumbent: tree.is_some_and(|t| t.from_incumbent) as u32,
    }
}

// SAFETY: #[repr(C)], and its first field is `struct_size: u32` (asserted below).
unsafe impl StructSize for vp4d_plan_desc {
    const NAME: &'static str = "vp4d_plan_desc";
    const FIRST_SIZE: usize = VP4D_PLAN_DESC_SIZE_V1 as usize;
}
// SAFETY: #[repr(C)], and its first field is `struct_size: u32` (asserted below).
unsafe impl StructSize for vp4d_plan_summary {
    const NAME: &'static str = "vp4d_plan_summary";
    const FIRST_SIZE: usize = VP4D_PLAN_SUMMARY_SIZE_V1 as usize;
}
// What the two impls above rest on: `struct_size` is a u32 at offset 0.
const _: () = {
    assert!(std::mem::offset_of!(vp4d_plan_desc, struct_size) == 0);
    assert!(std::mem::offset_of!(vp4d_plan_summary, struct_size) == 0);
    let _: fn(&vp4d_plan_desc) -> u32 = |d| d.struct_size;
    let _: fn(&vp4d_plan_summary) -> u32 = |s| s.struct_size;
};

/// Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
/// rest is written, up to that many bytes) with the defaults: the file's planner and rounds, the world's bonuses and render
/// scale, the caller's thread only, no callback. Thread-safe.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_plan_desc_init(desc: *mut vp4d_plan_desc) -> vp4d_status {
    guard(|| {
        // SAFETY: `desc` is NULL or a caller-owned vp4d_plan_desc of its struct_size
        // bytes (header rules "out" and "struct_size").
        unsafe { write_out(desc, "desc", default_plan_desc()) }
    })
}

/// The plan behind a handle argument named `plan`.
///
/// # Safety
///
/// `p` is NULL or a live plan handle (header rule "handle").
pub(crate) unsafe fn plan_ref<'a>(p: *const vp4d_plan) -> Result<&'a vp4d_plan, Failure> {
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
        // SAFETY: `desc` is NULL or a vp4d_plan_desc of its struct_size
        // bytes, unchanged during the call (header rules "in" and
        // "struct_size"; its callback: rule "callback").
        let d = unsafe { opt_read_desc(desc, "desc", default_plan_desc()) }?;
        let settings = plan_settings_of(w, &d, "desc")?;
        let mut progress = progress_of(&d);
        let moved = moved_world(w, &d, "desc")?;
        let world = moved.as_ref().unwrap_or(&w.scenario.world);
        let plan = crate::plan::run(world, &settings, &mut progress)?
            .ok_or_else(|| Failure(VP4D_STATUS_CANCELLED, "planning was cancelled by the progress callback".into()))?;
        let json = crate::export::plan_json::plan_json(world, &plan);
        new_handle(out, vp4d_plan { plan, json });
        Ok(())
    })
}

/// The planning settings `d` asks for on `w` (its planner, rounds, bonuses,
/// render scale, threads, backend and the coordinated planners' budgets),
/// each field checked and named after the argument `arg` (`desc.planner`).
pub(super) fn plan_settings_of(
    w: &vp4d_world,
    d: &vp4d_plan_desc,
    arg: &str,
) -> Result<crate::plan::PlanSettings, Failure> {
    let planner = match d.planner {
        VP4D_PLANNER_FROM_FILE => crate::setup::planner_kind(&w.scenario)?,
        code => planner_of(code, arg)?,
    };
    let mut settings = crate::setup::plan_settings_with(&w.scenario, planner);
    if d.iterations > 0 {
        settings.iterations = d.iterations;
    }
    if d.has_stationary_bonus != 0 {
        if !(d.stationary_bonus.is_finite() && d.stationary_bonus >= 0.0) {
            return Err(invalid(format!("{arg}.stationary_bonus = {}: must be finite and >= 0", d.stationary_bonus)));
        }
        settings.bonuses =
            crate::objective::Bonuses { stationary: d.stationary_bonus, ..crate::objective::Bonuses::NONE };
    }
    if d.render_scale != 0.0 {
        settings.coverage.render_scale = Some(d.render_scale);
    }
    settings.coverage.threads = Some(d.threads as usize);
    super::coverage::apply_backend(d.backend, arg, &mut settings.coverage)?;
    check_time_budget(&format!("{arg}.time_budget_seconds"), d.time_budget_seconds)?;
    if d.time_budget_seconds > 0.0 {
        settings.time_budget = Some(d.time_budget_seconds);
    }
    if d.focal_weight != 0.0 {
        settings.focal_weight = check_focal_weight(&format!("{arg}.focal_weight"), d.focal_weight)?;
    }
    if d.coordinated_nodes > 0 {
        settings.coordinated_nodes = d.coordinated_nodes as usize;
    }
    Ok(settings)
}

/// `w`'s world on the lattice `d.motion` names, when that is not the
/// world's own (`None`: plan on `w` as it is); a bad code names
/// `arg.motion`.
pub(super) fn moved_world(
    w: &vp4d_world,
    d: &vp4d_plan_desc,
    arg: &str,
) -> Result<Option<crate::world::World>, Failure> {
    Ok(match motion_of(d.motion, arg)? {
        Some(m) if m != w.scenario.world.requested_lattice().motion => Some(w.scenario.world.with_motion(m)),
        _ => None,
    })
}

/// `d`'s progress callback as the planners take it: true goes on.
///
/// The closure holds `d.user`, a raw pointer, so it is neither Send nor
/// Sync: a planner can only call it on the calling thread, during the call
/// that read `d`.
pub(super) fn progress_of(d: &vp4d_plan_desc) -> impl FnMut(f64) -> bool {
    let (callback, user) = (d.progress, d.user);
    move |f: f64| match callback {
        // SAFETY: `cb` is a function of vp4d_progress_fn's signature, and
        // the host asked for it to be called with `user`, on the calling
        // thread during the call that passed the desc, which is when and
        // where this runs (header rule "callback"). An unwinding callback
        // would abort (extern "C"), never unwind through Rust.
        Some(cb) => (unsafe { cb(user, f) }) != 0,
        None => true,
    }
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

/// The plan's trajectory `drone`, or OUT_OF_RANGE naming it.
fn trajectory_of(p: &vp4d_plan, drone: u32) -> Result<&crate::plan::Trajectory, Failure> {
    p.plan.trajectories.get(drone as usize).ok_or_else(|| {
        out_of_range(format!("drone = {drone}: the plan has {} trajectories", p.plan.trajectories.len()))
    })
}

/// Trajectory `drone` as one pose per step (native conventions) into `out`
/// (caller-owned, capacity `cap`; NULL when `cap` is 0); `*len` = number of
/// steps; BUFFER_TOO_SMALL if `cap` is less. Thread-safe on a shared plan.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_plan_get_trajectory(
    plan: *const vp4d_plan,
    drone: u32,
    out: *mut vp4d_pose,
    cap: usize,
    len: *mut usize,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `plan` is NULL or a live plan handle (header rule "handle").
        let p = unsafe { plan_ref(plan) }?;
        let tr = trajectory_of(p, drone)?;
        let poses: Vec<vp4d_pose> = tr.poses.iter().map(|&q| q.into()).collect();
        // SAFETY: `out` is NULL or has `cap` writable poses and `len` is NULL
        // or a writable size_t, neither overlapping the other (header rule "out").
        unsafe { copy_out(&poses, out, cap, len, "poses") }
    })
}

/// The camera's pitch at every step of trajectory `drone` (radians below
/// the horizon, in [-pi/2, pi/2]; the mount's tilt is pi/2 - pitch), the
/// companion of `vp4d_plan_get_trajectory`'s poses, into `out` (caller-owned,
/// capacity `cap` doubles; NULL when `cap` is 0); `*len` = number of steps;
/// BUFFER_TOO_SMALL if `cap` is less. These are the `pitch` values that
/// `vp4d_plan_to_json` writes, so a host need not parse the JSON for them.
/// Thread-safe on a shared plan.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_plan_get_trajectory_pitch(
    plan: *const vp4d_plan,
    drone: u32,
    out: *mut f64,
    cap: usize,
    len: *mut usize,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `plan` is NULL or a live plan handle (header rule "handle").
        let p = unsafe { plan_ref(plan) }?;
        let tr = trajectory_of(p, drone)?;
        let pitch: Vec<f64> = (0..tr.poses.len()).map(|t| tr.pitch_at(t)).collect();
        // SAFETY: `out` is NULL or has `cap` writable doubles and `len` is
        // NULL or a writable size_t, neither overlapping the other (header
        // rule "out").
        unsafe { copy_out(&pitch, out, cap, len, "values") }
    })
}

/// The view reward at every step into `out` (caller-owned, capacity `cap`
/// doubles; NULL when `cap` is 0); `*len` = number of steps;
/// BUFFER_TOO_SMALL if `cap` is less. Thread-safe on a shared plan.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_plan_get_view_rewards(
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
pub unsafe extern "C" fn vp4d_plan_get_summary(plan: *const vp4d_plan, summary: *mut vp4d_plan_summary) -> vp4d_status {
    guard(|| {
        // SAFETY: `plan` is NULL or a live plan handle (header rule "handle").
        let p = unsafe { plan_ref(plan) }?;
        let value =
            summary_of(&p.plan.evaluation, p.plan.trajectories.len(), p.plan.wall_seconds, p.plan.coordinated.as_ref());
        // SAFETY: `summary` is NULL or a caller-owned vp4d_plan_summary of
        // at least its struct_size bytes (header rules "out" and "struct_size").
        unsafe { write_out(summary, "summary", value) }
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

/// The optional per-step rewards buffer of the evaluation calls: NULL when
/// the caller wants none, else `steps` doubles must fit in `cap`.
///
/// # Safety
///
/// `rewards` is NULL or has `cap` writable doubles, apart from the other
/// arguments (header rule "out").
unsafe fn rewards_out<'a>(
    rewards: *mut f64,
    cap: usize,
    steps: usize,
) -> Result<Option<&'a mut [std::mem::MaybeUninit<f64>]>, Failure> {
    if rewards.is_null() {
        return Ok(None);
    }
    // SAFETY: the caller's promise for `rewards` is out_buf_arg's contract.
    Ok(Some(unsafe { out_buf_arg(rewards, cap, steps, "rewards", "values") }?))
}

/// Scores `trs` on `w` into the caller's rewards buffer (when given) and
/// summary: the shared end of both evaluation calls.
///
/// # Safety
///
/// `summary` passed `check_out` in this call (header rules "out" and
/// "struct_size").
unsafe fn score(
    w: &crate::world::World,
    trs: &[Trajectory],
    rewards: Option<&mut [std::mem::MaybeUninit<f64>]>,
    summary: *mut vp4d_plan_summary,
) -> FfiResult {
    let engine = CoverageEngine::new(w, Default::default())?;
    let e = crate::plan::evaluate(w, &engine, trs)?;
    if let Some(dst) = rewards {
        for (d, &r) in dst.iter_mut().zip(&e.view_reward_per_step) {
            d.write(r);
        }
    }
    // SAFETY: the caller's promise for `summary` is write_out's contract.
    unsafe { write_out(summary, "summary", summary_of(&e, trs.len(), 0.0, None)) }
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
    summary: *mut vp4d_plan_summary,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `world` is NULL or a live world handle (header rule "handle").
        let w = unsafe { world_ref(world) }?;
        // Checked before the work; written after it.
        // SAFETY: `summary` is NULL or a caller-owned vp4d_plan_summary of
        // at least its struct_size bytes (header rules "out" and "struct_size").
        unsafe { check_out(summary, "summary") }?;
        let (drones, steps) = (w.drones().len(), w.time().horizon);
        if count != drones * steps {
            return Err(invalid(format!("count = {count}: expected drones * steps = {drones} * {steps}")));
        }
        // SAFETY: `poses` is NULL or points to `count` poses the host does
        // not change during the call (header rule "in").
        let all = unsafe { slice_arg(poses, count, "poses") }?;
        // SAFETY: `rewards` is NULL or has `rewards_cap` writable doubles,
        // apart from the other arguments (header rule "out").
        let rewards = unsafe { rewards_out(rewards, rewards_cap, steps) }?;
        let trs: Vec<Trajectory> = (0..drones)
            .map(|d| Trajectory {
                drone: d,
                camera: w.drones()[d].camera,
                safety_radius: w.drones()[d].safety_radius,
                poses: all[d * steps..(d + 1) * steps].iter().map(|p| DronePose::new(p.x, p.y, p.z, p.yaw)).collect(),
                pitch: None,
                velocities: None,
            })
            .collect();
        // SAFETY: `summary` was checked above (header rules "out" and "struct_size").
        unsafe { score(w, &trs, rewards, summary) }
    })
}

/// One trajectory for `vp4d_evaluate_trajectories`; fill with
/// `vp4d_trajectory_desc_init`, then set `poses` (and what else applies).
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct vp4d_trajectory_desc {
    /// `sizeof(vp4d_trajectory_desc)`.
    pub struct_size: u32,
    /// World drone it was flown by (its camera and safety radius are the
    /// defaults); on a world without drones only an index.
    pub drone: u32,
    /// 1: `safety_radius` below; 0 (default): the world drone's (0 without one).
    pub has_safety_radius: u32,
    /// Reserved, 0.
    pub reserved: u32,
    /// The camera it filmed with; `camera.width` 0 (default): the world
    /// drone's camera, or on a world without drones (formation files) the
    /// formation block's.
    pub camera: vp4d_camera,
    /// Safety radius for conflicts, metres (with `has_safety_radius`).
    pub safety_radius: f64,
    /// One pose per step (`poses_len` = the world's horizon); read during
    /// the call only.
    pub poses: *const vp4d_pose,
    /// Number of poses.
    pub poses_len: usize,
    /// NULL: the camera's mount tilt at every step; else `poses_len` gimbal
    /// pitches (camera angle below the horizon, radians, in [-pi/2, pi/2];
    /// tilt = pi/2 - pitch), as `vp4d_plan_to_json` writes them.
    pub pitch: *const f64,
}

// SAFETY: #[repr(C)], its first field is `struct_size: u32` (asserted
// below), and its fields are integers, floats and nullable pointers.
unsafe impl StructSize for vp4d_trajectory_desc {
    const NAME: &'static str = "vp4d_trajectory_desc";
}
const _: () = assert!(std::mem::offset_of!(vp4d_trajectory_desc, struct_size) == 0);

fn default_trajectory() -> vp4d_trajectory_desc {
    vp4d_trajectory_desc {
        struct_size: std::mem::size_of::<vp4d_trajectory_desc>() as u32,
        drone: 0,
        has_safety_radius: 0,
        reserved: 0,
        camera: vp4d_camera::default(),
        safety_radius: 0.0,
        poses: std::ptr::null(),
        poses_len: 0,
        pitch: std::ptr::null(),
    }
}

/// Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
/// rest is written, up to that many bytes) with the defaults: drone 0, the drone's camera and radius, no poses, no pitch.
/// Thread-safe.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_trajectory_desc_init(desc: *mut vp4d_trajectory_desc) -> vp4d_status {
    guard(|| {
        // SAFETY: `desc` is NULL or a caller-owned vp4d_trajectory_desc of its struct_size
        // bytes (header rules "out" and "struct_size").
        unsafe { write_out(desc, "desc", default_trajectory()) }
    })
}

/// Scores trajectories each flown with its own camera and gimbal pitch
/// (`count` descriptors at `trajectories`, read during the call only; any
/// number of them, in any order of drones; their stride is the first one's
/// `struct_size`, which every one must repeat). Fills `*summary` (caller-owned,
/// `struct_size` set by the caller; its `wall_seconds` is 0) and, when
/// `rewards` is not NULL, the per-step view reward (`steps` doubles into
/// the caller's `rewards_cap`; BUFFER_TOO_SMALL when that is less).
/// INVALID_ARGUMENT names the trajectory and field of a bad value (NaN,
/// wrong length, a pitch outside [-pi/2, pi/2], a drone index without a
/// camera). Thread-safe on a shared world.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_evaluate_trajectories(
    world: *const vp4d_world,
    trajectories: *const vp4d_trajectory_desc,
    count: usize,
    rewards: *mut f64,
    rewards_cap: usize,
    summary: *mut vp4d_plan_summary,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `world` is NULL or a live world handle (header rule "handle").
        let handle = unsafe { ref_arg(world, "world") }?;
        let w = &handle.scenario.world;
        // SAFETY: `summary` is NULL or a caller-owned vp4d_plan_summary of
        // at least its struct_size bytes (header rules "out" and "struct_size").
        unsafe { check_out(summary, "summary") }?;
        // SAFETY: `trajectories` is NULL or points to `count` descriptors of
        // the caller's struct_size the host does not change during the call
        // (header rules "in" and "struct_size").
        let descs = unsafe { read_desc_array(trajectories, count, "trajectories", default_trajectory()) }?;
        let steps = w.time().horizon;
        // SAFETY: `rewards` is NULL or has `rewards_cap` writable doubles,
        // apart from the other arguments (header rule "out").
        let rewards = unsafe { rewards_out(rewards, rewards_cap, steps) }?;
        let formation = crate::setup::plan_settings_with(&handle.scenario, PlannerKind::Formation).formation.camera;
        let mut trs = Vec::with_capacity(descs.len());
        for (k, d) in descs.iter().enumerate() {
            let field = |f: &str| format!("trajectories[{k}].{f}");
            // SAFETY: `poses` is NULL or points to `poses_len` poses, and
            // `pitch` NULL or to `poses_len` doubles, unchanged during the
            // call (header rule "in").
            let poses = unsafe { slice_arg(d.poses, d.poses_len, &field("poses")) }?;
            let pitch = if d.pitch.is_null() {
                None
            } else {
                // SAFETY: as above.
                Some(unsafe { slice_arg(d.pitch, d.poses_len, &field("pitch")) }?.to_vec())
            };
            // An index past the world's drones has no camera to fall back on.
            let has_camera = d.camera.width != 0;
            if d.drone as usize >= w.drones().len() && !w.drones().is_empty() && !has_camera {
                return Err(out_of_range(format!(
                    "{} = {}: the world has {} drones (give the trajectory a camera)",
                    field("drone"),
                    d.drone,
                    w.drones().len()
                )));
            }
            let flown = Flown {
                drone: d.drone as usize,
                intrinsics: has_camera.then(|| Intrinsics {
                    focal_px: d.camera.focal_px,
                    width: d.camera.width,
                    height: d.camera.height,
                    principal_point: d.camera.principal_point(),
                }),
                safety_radius: (d.has_safety_radius != 0).then_some(d.safety_radius),
                poses: poses.iter().map(|p| DronePose::new(p.x, p.y, p.z, p.yaw)).collect(),
                pitch,
                velocities: None,
            };
            trs.push(Trajectory::flown(w, k, flown, Some(formation))?);
        }
        // SAFETY: `summary` was checked above (header rules "out" and "struct_size").
        unsafe { score(w, &trs, rewards, summary) }
    })
}
