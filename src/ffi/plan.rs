//! Planning and evaluation.

use std::ffi::{c_char, c_void};

use super::status::*;
use super::world::{vp4d_pose, vp4d_world};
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
/// go on. Called on the thread that called `vp4d_plan_run`.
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

/// Checks the caller-set `struct_size` of a summary record.
fn check_summary(s: &vp4d_plan_summary_t) -> FfiResult {
    if (s.struct_size as usize) < std::mem::size_of::<vp4d_plan_summary_t>() {
        return Err(invalid(format!("summary.struct_size = {}: set it to sizeof(vp4d_plan_summary_t)", s.struct_size)));
    }
    Ok(())
}

/// Fills `*desc` with defaults: the file's planner and rounds, the world's
/// bonuses and render scale, the caller's thread only, no callback.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_plan_desc_init(desc: *mut vp4d_plan_desc) -> vp4d_status {
    guard(|| {
        let d = unsafe { desc.as_mut() }.ok_or_else(|| null("desc"))?;
        *d = default_desc();
        Ok(())
    })
}

unsafe fn plan_ref<'a>(p: *const vp4d_plan) -> Result<&'a vp4d_plan, Failure> {
    unsafe { p.as_ref() }.ok_or_else(|| null("plan"))
}

/// Plans `world` into `*out` (free with `vp4d_plan_free`). `desc` may be
/// NULL for the defaults. Returns CANCELLED when the callback asked to stop,
/// INFEASIBLE when a drone has no valid trajectory. Blocks the calling
/// thread; the world may be shared with other threads meanwhile.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_plan_run(
    world: *const vp4d_world,
    desc: *const vp4d_plan_desc,
    out: *mut *mut vp4d_plan,
) -> vp4d_status {
    guard(|| {
        let w = unsafe { world.as_ref() }.ok_or_else(|| null("world"))?;
        if out.is_null() {
            return Err(null("out"));
        }
        let mut d = default_desc();
        if let Some(given) = unsafe { desc.as_ref() } {
            if (given.struct_size as usize) < std::mem::size_of::<vp4d_plan_desc>() {
                return Err(invalid(format!(
                    "desc.struct_size = {}: set it to sizeof(vp4d_plan_desc)",
                    given.struct_size
                )));
            }
            d = *given;
        }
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
        let mut progress = |f: f64| match callback {
            // SAFETY: the host's callback, called with its own user pointer.
            Some(cb) => (unsafe { cb(user, f) }) != 0,
            None => true,
        };
        let plan = crate::plan::run(&w.scenario.world, &settings, &mut progress)?
            .ok_or_else(|| Failure(VP4D_STATUS_CANCELLED, "planning was cancelled by the progress callback".into()))?;
        let json = crate::plan::json::plan_json(&w.scenario.world, &plan);
        unsafe { *out = Box::into_raw(Box::new(vp4d_plan { plan, json })) };
        Ok(())
    })
}

/// Frees a plan. NULL is a no-op.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_plan_free(plan: *mut vp4d_plan) {
    if !plan.is_null() {
        let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| drop(unsafe { Box::from_raw(plan) })));
    }
}

/// Trajectory `drone` as one pose per step (native conventions) into `out`
/// (capacity `cap`); `*len` = number of steps; BUFFER_TOO_SMALL if `cap` is less.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_plan_trajectory(
    plan: *const vp4d_plan,
    drone: u32,
    out: *mut vp4d_pose,
    cap: usize,
    len: *mut usize,
) -> vp4d_status {
    guard(|| {
        let p = unsafe { plan_ref(plan) }?;
        let tr = p.plan.trajectories.get(drone as usize).ok_or_else(|| {
            out_of_range(format!("drone = {drone}: the plan has {} trajectories", p.plan.trajectories.len()))
        })?;
        let poses: Vec<vp4d_pose> = tr.poses.iter().map(|q| vp4d_pose { x: q.x, y: q.y, z: q.z, yaw: q.yaw }).collect();
        unsafe { copy_out(&poses, out, cap, len) }
    })
}

/// The view reward at every step into `out`; `*len` = number of steps.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_plan_view_rewards(
    plan: *const vp4d_plan,
    out: *mut f64,
    cap: usize,
    len: *mut usize,
) -> vp4d_status {
    guard(|| {
        let p = unsafe { plan_ref(plan) }?;
        unsafe { copy_out(&p.plan.evaluation.view_reward_per_step, out, cap, len) }
    })
}

/// Fills `*summary` (whose `struct_size` the caller set).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_plan_summary(plan: *const vp4d_plan, summary: *mut vp4d_plan_summary_t) -> vp4d_status {
    guard(|| {
        let p = unsafe { plan_ref(plan) }?;
        let s = unsafe { summary.as_mut() }.ok_or_else(|| null("summary"))?;
        check_summary(s)?;
        *s = summary_of(&p.plan.evaluation, p.plan.trajectories.len(), p.plan.wall_seconds);
        Ok(())
    })
}

/// The plan as JSON (schema `vp4d-plan/1`, as `vp4d plan --json` writes),
/// NUL-terminated, into `buf`; `*len` = bytes needed including the NUL.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_plan_to_json(
    plan: *const vp4d_plan,
    buf: *mut c_char,
    cap: usize,
    len: *mut usize,
) -> vp4d_status {
    guard(|| {
        let p = unsafe { plan_ref(plan) }?;
        unsafe { copy_out_str(p.json.as_bytes(), buf, cap, len) }
    })
}

/// Scores given trajectories: `poses` holds `drones * steps` poses,
/// drone-major (`poses[d * steps + t]`, every world drone, every step),
/// filmed with the world's cameras. Fills `*summary` (its `wall_seconds`
/// is 0) and, when `rewards` is not NULL, the per-step view reward
/// (`steps` doubles).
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
        let w = &unsafe { world.as_ref() }.ok_or_else(|| null("world"))?.scenario.world;
        let s = unsafe { summary.as_mut() }.ok_or_else(|| null("summary"))?;
        check_summary(s)?;
        let (drones, steps) = (w.drones().len(), w.time().horizon);
        if count != drones * steps {
            return Err(invalid(format!("count = {count}: expected drones * steps = {drones} * {steps}")));
        }
        if poses.is_null() && count > 0 {
            return Err(null("poses"));
        }
        if !rewards.is_null() && rewards_cap < steps {
            return Err(Failure(
                VP4D_STATUS_BUFFER_TOO_SMALL,
                format!("rewards holds {rewards_cap} values, {steps} are needed"),
            ));
        }
        let all = if count == 0 { &[][..] } else { unsafe { std::slice::from_raw_parts(poses, count) } };
        let trs: Vec<Trajectory> = (0..drones)
            .map(|d| Trajectory {
                drone: d,
                camera: w.drones()[d].camera,
                safety_radius: w.drones()[d].safety_radius,
                poses: all[d * steps..(d + 1) * steps].iter().map(|p| DronePose::new(p.x, p.y, p.z, p.yaw)).collect(),
            })
            .collect();
        let engine = CoverageEngine::new(w, Default::default())?;
        let e = crate::plan::evaluate(w, &engine, &trs)?;
        if !rewards.is_null() {
            unsafe { std::ptr::copy_nonoverlapping(e.view_reward_per_step.as_ptr(), rewards, steps) };
        }
        *s = summary_of(&e, drones, 0.0);
        Ok(())
    })
}
