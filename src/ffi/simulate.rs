//! The simulator behind a handle (`vp4d_simulate`, `vp4d_simulation_*`):
//! a scenario flown with actors that stray from their script, planned once
//! or replanned every step, scored on the true actors (`live::simulate`),
//! the run `vp4d simulate` makes.

use std::ffi::c_char;
use std::time::Duration;

use super::plan::{moved_world, plan_settings_of, progress_of, vp4d_plan_desc};
use super::replanner::{VP4D_PREDICTOR_OBSERVED, VP4D_PREDICTOR_SCRIPT};
use super::status::*;
use super::world::vp4d_world;
use crate::live::simulate::{Mode, Predictor, Simulation, SimulationSettings, simulate};
use crate::plan::PlannerKind;

/// A finished simulation. Opaque and immutable: any number of threads may
/// read one at once.
pub struct vp4d_simulation {
    sim: Simulation,
    json: String,
}

/// `vp4d_simulate_desc.mode`: replan every step from the observed actors
/// (the default).
pub const VP4D_SIMULATE_RECEDING: u32 = 0;
/// `vp4d_simulate_desc.mode`: plan once on the script and fly it unchanged.
pub const VP4D_SIMULATE_OFFLINE: u32 = 1;

/// `vp4d_simulate_desc.predictor` (beside `VP4D_PREDICTOR_SCRIPT` and
/// `VP4D_PREDICTOR_OBSERVED`): the true future itself. No host has it; a
/// simulation with it bounds what any predictor could give.
pub const VP4D_PREDICTOR_ORACLE: u32 = 2;

/// What `vp4d_simulate` runs; fill with `vp4d_simulate_desc_init`. The
/// planner and its settings come separately, in a `vp4d_plan_desc`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct vp4d_simulate_desc {
    /// `sizeof(vp4d_simulate_desc)`.
    pub struct_size: u32,
    /// `VP4D_SIMULATE_RECEDING` (default) or `VP4D_SIMULATE_OFFLINE`.
    pub mode: u32,
    /// Receding: where the replanner gets the actors' future from:
    /// `VP4D_PREDICTOR_SCRIPT` (default), `VP4D_PREDICTOR_OBSERVED` or
    /// `VP4D_PREDICTOR_ORACLE`.
    pub predictor: u32,
    /// Receding: steps per tick's plan, at least 2 (default 10).
    pub horizon: u32,
    /// Receding: 1 (default) to end every tick with the safety filter, 0
    /// to skip it.
    pub safety_filter: u32,
    /// Reserved, 0.
    pub reserved: u32,
    /// Seeds the actors' deviation: runs with the same seed and deviation
    /// see the same true actors (default 0).
    pub seed: u64,
    /// How far the true actors stray from the script, metres (the RMS of a
    /// smooth offset per axis, and the scale of a time warp), >= 0
    /// (default 0: the script).
    pub deviation: f64,
    /// Receding: most milliseconds per tick; 0 or infinity = no limit, and
    /// then the run is the same on any machine (default 100).
    pub budget_ms: f64,
    /// Receding: how many sigmas of the prediction's uncertainty each
    /// actor's keep-out grows by at each look-ahead step, >= 0 (default 3).
    pub keep_out_sigmas: f64,
    /// Receding: the most metres an actor's keep-out grows by, >= 0
    /// (default 3).
    pub keep_out_cap: f64,
}

/// What a simulation measured (`vp4d_simulation_get_info`): the figures of
/// `vp4d simulate --json` (its field names are these).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct vp4d_simulation_info {
    /// `sizeof(vp4d_simulation_info)`, set by the caller.
    pub struct_size: u32,
    /// `VP4D_SIMULATE_*`.
    pub mode: u32,
    /// `VP4D_PREDICTOR_*` (receding; the desc's value offline).
    pub predictor: u32,
    /// Flown trajectories (the world's drones).
    pub drones: u32,
    /// Steps of the world.
    pub steps: u32,
    /// Receding ticks (0 offline).
    pub ticks: u32,
    /// Drones in at least one inter-drone conflict, on the true actors.
    pub collisions: u32,
    /// Conflicting (drone pair, step) events.
    pub conflict_events: u32,
    /// (drone, instant) pairs at 20 Hz along the flown segments closer to a
    /// true actor than the two safety radii.
    pub actor_safety_violations: u32,
    /// The same at the steps only.
    pub actor_safety_violations_at_steps: u32,
    /// (drone pair, instant) pairs at 20 Hz closer than their safety radii.
    pub drone_separation_violations: u32,
    /// Ticks whose budget ran out before every drone was planned.
    pub budget_exhausted_ticks: u32,
    /// Ticks that found no feasible plan (every drone held its pose).
    pub failed_ticks: u32,
    /// Next segments the safety filter replaced, summed over the ticks.
    pub safety_filtered_segments: u32,
    /// Drone plans that came from a fallback, summed over the ticks.
    pub fallback_plans: u32,
    /// 1 offline: `planned_mean_view_reward` is the plan's score on the
    /// script; 0 receding.
    pub has_planned: u32,
    /// The seed.
    pub seed: u64,
    /// The deviation, metres.
    pub deviation: f64,
    /// Mean over steps of the view reward on the true actors.
    pub realized_mean_view_reward: f64,
    /// The same divided by the number of drones.
    pub realized_mean_view_reward_per_drone: f64,
    /// Offline: the plan's mean view reward on the script (0 receding).
    pub planned_mean_view_reward: f64,
    /// Nearest-rank median of the ticks' wall times, milliseconds (0 offline).
    pub tick_ms_p50: f64,
    /// Nearest-rank 99th percentile of the same.
    pub tick_ms_p99: f64,
    /// The longest tick.
    pub tick_ms_max: f64,
    /// Views rendered, summed over the ticks.
    pub views_rendered: u64,
    /// Wall time of the whole run, seconds.
    pub wall_seconds: f64,
}

// SAFETY: #[repr(C)], and its first field is `struct_size: u32` (asserted below).
unsafe impl StructSize for vp4d_simulate_desc {
    const NAME: &'static str = "vp4d_simulate_desc";
}
// SAFETY: #[repr(C)], and its first field is `struct_size: u32` (asserted below).
unsafe impl StructSize for vp4d_simulation_info {
    const NAME: &'static str = "vp4d_simulation_info";
}
const _: () = {
    assert!(std::mem::offset_of!(vp4d_simulate_desc, struct_size) == 0);
    assert!(std::mem::offset_of!(vp4d_simulation_info, struct_size) == 0);
    assert!(std::mem::size_of::<vp4d_simulate_desc>() == 64);
    assert!(std::mem::size_of::<vp4d_simulation_info>() == 144);
    let _: fn(&vp4d_simulate_desc) -> u32 = |d| d.struct_size;
    let _: fn(&vp4d_simulation_info) -> u32 = |d| d.struct_size;
};

fn default_desc() -> vp4d_simulate_desc {
    vp4d_simulate_desc {
        struct_size: std::mem::size_of::<vp4d_simulate_desc>() as u32,
        mode: VP4D_SIMULATE_RECEDING,
        predictor: VP4D_PREDICTOR_SCRIPT,
        horizon: 10,
        safety_filter: 1,
        reserved: 0,
        seed: 0,
        deviation: 0.0,
        budget_ms: 100.0,
        keep_out_sigmas: crate::live::KEEP_OUT_SIGMAS,
        keep_out_cap: crate::live::KEEP_OUT_CAP,
    }
}

/// Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
/// rest is written, up to that many bytes) with the defaults of `vp4d
/// simulate`: receding, the script predictor, a 10-step horizon, 100 ms
/// per tick, the safety filter, keep-outs of 3 sigmas up to 3 m, no
/// deviation, seed 0. Thread-safe.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_simulate_desc_init(desc: *mut vp4d_simulate_desc) -> vp4d_status {
    guard(|| {
        // SAFETY: `desc` is NULL or a caller-owned vp4d_simulate_desc of its
        // struct_size bytes (header rules "out" and "struct_size").
        unsafe { write_out(desc, "desc", default_desc()) }
    })
}

fn mode_of(code: u32) -> Result<Mode, Failure> {
    match code {
        VP4D_SIMULATE_RECEDING => Ok(Mode::Receding),
        VP4D_SIMULATE_OFFLINE => Ok(Mode::Offline),
        other => Err(invalid(format!("desc.mode = {other}: expected a VP4D_SIMULATE_* value"))),
    }
}

fn predictor_of(code: u32) -> Result<Predictor, Failure> {
    match code {
        VP4D_PREDICTOR_SCRIPT => Ok(Predictor::Script),
        VP4D_PREDICTOR_OBSERVED => Ok(Predictor::Observed),
        VP4D_PREDICTOR_ORACLE => Ok(Predictor::Oracle),
        other => Err(invalid(format!("desc.predictor = {other}: expected a VP4D_PREDICTOR_* value"))),
    }
}

fn predictor_code(p: Predictor) -> u32 {
    match p {
        Predictor::Script => VP4D_PREDICTOR_SCRIPT,
        Predictor::Observed => VP4D_PREDICTOR_OBSERVED,
        Predictor::Oracle => VP4D_PREDICTOR_ORACLE,
    }
}

/// The simulation settings the two descs ask for on `w` (the plan desc's
/// fields as `vp4d_plan_run` reads them, except that a render scale of 0
/// is 0.1, the simulator's).
fn settings_of(
    w: &vp4d_world,
    d: &vp4d_simulate_desc,
    plan: Option<&vp4d_plan_desc>,
) -> Result<SimulationSettings, Failure> {
    if d.reserved != 0 {
        return Err(invalid(format!("desc.reserved = {}: must be 0", d.reserved)));
    }
    let mode = mode_of(d.mode)?;
    let budget = match d.budget_ms {
        ms if ms == 0.0 || ms == f64::INFINITY => None,
        ms if ms.is_finite() && ms > 0.0 => Some(Duration::from_secs_f64(ms / 1e3)),
        ms => {
            return Err(invalid(format!(
                "desc.budget_ms = {ms}: must be a number of milliseconds > 0, or 0 or infinity for no limit"
            )));
        }
    };
    let safety_filter = match d.safety_filter {
        0 => false,
        1 => true,
        other => return Err(invalid(format!("desc.safety_filter = {other}: expected 0 or 1"))),
    };
    let mut st = SimulationSettings::new(&w.scenario.world, mode);
    if let Some(p) = plan {
        st.plan = plan_settings_of(w, p, "plan")?;
        if p.render_scale == 0.0 {
            st.plan.coverage.render_scale = Some(crate::live::LIVE_RENDER_SCALE);
        }
    } else {
        st.plan = crate::setup::plan_settings_with(&w.scenario, PlannerKind::ViewSearch);
        st.plan.coverage.render_scale = Some(crate::live::LIVE_RENDER_SCALE);
    }
    st.deviation = d.deviation;
    st.seed = d.seed;
    st.horizon = d.horizon as usize;
    st.budget = budget;
    st.predictor = predictor_of(d.predictor)?;
    st.keep_out_sigmas = d.keep_out_sigmas;
    st.keep_out_cap = d.keep_out_cap;
    st.safety_filter = safety_filter;
    Ok(st)
}

/// Simulates `world` into `*out` (owned by the caller, free with
/// `vp4d_simulation_free`): its actors' trajectories are the script, the
/// true actors deviate from it as `desc` says, and the drones fly the plan
/// made once on the script (offline) or replan every step (receding); both
/// are scored on the true actors. This is `vp4d simulate`: with the same
/// settings and no tick budget its figures and JSON are the CLI's.
///
/// `desc` may be NULL for the defaults (`vp4d_simulate_desc_init`).
/// `plan` may be NULL for the simulator's planner, the view search at
/// render scale 0.1; else it is read as `vp4d_plan_run` reads it (offline
/// runs exactly it; receding takes its planner, which must be sequential,
/// view search or a coordinated one, its coverage options, bonuses and
/// search settings), except that its render scale 0 means 0.1. Its
/// `progress` callback is called during the call only, on the calling
/// thread, with `plan->user`; returning 0 cancels (CANCELLED). Errors
/// name the field (`desc.*`, `plan.*`); a world without drones is
/// INVALID_ARGUMENT. Blocks the calling thread; the world may be shared
/// with other threads meanwhile, and the simulation does not depend on it
/// afterwards. Both descs are read during the call only.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_simulate(
    world: *const vp4d_world,
    desc: *const vp4d_simulate_desc,
    plan: *const vp4d_plan_desc,
    out: *mut *mut vp4d_simulation,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `world` is NULL or a live world handle (header rule "handle").
        let w = unsafe { ref_arg(world, "world") }?;
        // SAFETY: `out` is NULL or valid for writing one pointer, apart from
        // the other arguments (header rule "out").
        let out = unsafe { out_arg(out, "out") }?;
        // SAFETY: `desc` is NULL or a vp4d_simulate_desc of its struct_size
        // bytes, unchanged during the call (header rules "in" and "struct_size").
        let d = unsafe { opt_read_desc(desc, "desc", default_desc()) }?;
        let p = if plan.is_null() {
            None
        } else {
            // SAFETY: `plan` is a vp4d_plan_desc of its struct_size bytes,
            // unchanged during the call (header rules "in" and
            // "struct_size"; its callback: rule "callback").
            Some(unsafe { opt_read_desc(plan, "plan", super::plan::default_plan_desc()) }?)
        };
        let settings = settings_of(w, &d, p.as_ref())?;
        let moved = match &p {
            Some(p) => moved_world(w, p, "plan")?,
            None => None,
        };
        let world = moved.as_ref().unwrap_or(&w.scenario.world);
        let mut progress = match &p {
            Some(p) => Box::new(progress_of(p)) as Box<dyn FnMut(f64) -> bool>,
            None => Box::new(|_| true),
        };
        // The simulator checks its settings (numbers, and the planner
        // against the mode); its errors are renamed to the desc fields
        // they came from.
        let sim = simulate(world, &settings, &mut progress)
            .map_err(|e| {
                let field = match e.field() {
                    f @ ("planner" | "render_scale") => format!("plan.{f}"),
                    f @ ("deviation" | "horizon" | "keep_out_sigmas" | "keep_out_cap") => format!("desc.{f}"),
                    _ => return Failure::from(e),
                };
                Failure::from(e.with_field(field))
            })?
            .ok_or_else(|| {
                Failure(VP4D_STATUS_CANCELLED, "the simulation was cancelled by the progress callback".into())
            })?;
        let json = sim.to_json(world);
        new_handle(out, vp4d_simulation { sim, json });
        Ok(())
    })
}

/// Frees a simulation. NULL is a no-op. No other call may use it during or
/// after this call.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_simulation_free(simulation: *mut vp4d_simulation) {
    // SAFETY: `simulation` is NULL or a handle from vp4d_simulate that the
    // host frees once and no other call uses during or after this one
    // (header rule "handle").
    unsafe { free_handle(simulation) }
}

/// The simulation behind a handle argument named `simulation`.
///
/// # Safety
///
/// `s` is NULL or a live simulation handle (header rule "handle").
unsafe fn simulation_ref<'a>(s: *const vp4d_simulation) -> Result<&'a vp4d_simulation, Failure> {
    // SAFETY: a non-NULL `s` is a live handle from vp4d_simulate, never
    // written after it was made (this function's contract).
    unsafe { ref_arg(s, "simulation") }
}

fn info_of(s: &Simulation) -> vp4d_simulation_info {
    let st = &s.settings;
    let t = s.tick_totals();
    vp4d_simulation_info {
        struct_size: std::mem::size_of::<vp4d_simulation_info>() as u32,
        mode: match st.mode {
            Mode::Receding => VP4D_SIMULATE_RECEDING,
            Mode::Offline => VP4D_SIMULATE_OFFLINE,
        },
        predictor: predictor_code(st.predictor),
        drones: s.trajectories.len() as u32,
        steps: s.realized.view_reward_per_step.len() as u32,
        ticks: t.ticks as u32,
        collisions: s.realized.collisions as u32,
        conflict_events: s.realized.conflict_events as u32,
        actor_safety_violations: s.actor_safety_violations as u32,
        actor_safety_violations_at_steps: s.actor_safety_violations_at_steps as u32,
        drone_separation_violations: s.drone_separation_violations as u32,
        budget_exhausted_ticks: t.budget_exhausted as u32,
        failed_ticks: t.failed as u32,
        safety_filtered_segments: t.filtered as u32,
        fallback_plans: t.fallback_plans as u32,
        has_planned: s.planned.is_some() as u32,
        seed: st.seed,
        deviation: st.deviation,
        realized_mean_view_reward: s.realized.mean_view_reward,
        realized_mean_view_reward_per_drone: s.realized.mean_view_reward_per_drone,
        planned_mean_view_reward: s.planned.as_ref().map_or(0.0, |e| e.mean_view_reward),
        tick_ms_p50: t.ms_p50,
        tick_ms_p99: t.ms_p99,
        tick_ms_max: t.ms_max,
        views_rendered: t.views_rendered,
        wall_seconds: s.wall_seconds,
    }
}

/// What the simulation measured into `*info` (caller-owned; the caller
/// sets `info->struct_size`; vp4d writes that many bytes at most).
/// Thread-safe on a shared simulation.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_simulation_get_info(
    simulation: *const vp4d_simulation,
    info: *mut vp4d_simulation_info,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `simulation` is NULL or a live simulation handle (header rule "handle").
        let s = unsafe { simulation_ref(simulation) }?;
        // SAFETY: `info` is NULL or a caller-owned vp4d_simulation_info of
        // at least its struct_size bytes (header rules "out" and "struct_size").
        unsafe { write_out(info, "info", info_of(&s.sim)) }
    })
}

/// The view reward on the true actors at every step (the JSON's
/// `realized_view_reward_per_step`) into `out` (caller-owned, capacity
/// `cap` doubles; NULL when `cap` is 0); `*len` = number of steps;
/// BUFFER_TOO_SMALL if `cap` is less. Thread-safe on a shared simulation.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_simulation_get_view_rewards(
    simulation: *const vp4d_simulation,
    out: *mut f64,
    cap: usize,
    len: *mut usize,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `simulation` is NULL or a live simulation handle (header rule "handle").
        let s = unsafe { simulation_ref(simulation) }?;
        // SAFETY: `out` is NULL or has `cap` writable doubles and `len` is
        // NULL or a writable size_t, neither overlapping the other (header
        // rule "out").
        unsafe { copy_out(&s.sim.realized.view_reward_per_step, out, cap, len, "values") }
    })
}

/// The simulation as JSON (schema `vp4d-simulation/1`, as `vp4d simulate
/// --json` writes it: the figures, every tick's record, the flown
/// trajectories and the true actors), NUL-terminated, into `buf`
/// (caller-owned, `cap` bytes; NULL when `cap` is 0); `*len` = bytes needed
/// including the NUL; BUFFER_TOO_SMALL if `cap` is less. Thread-safe on a
/// shared simulation.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_simulation_to_json(
    simulation: *const vp4d_simulation,
    buf: *mut c_char,
    cap: usize,
    len: *mut usize,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `simulation` is NULL or a live simulation handle (header rule "handle").
        let s = unsafe { simulation_ref(simulation) }?;
        // SAFETY: `buf` is NULL or has `cap` writable bytes and `len` is NULL
        // or a writable size_t, neither overlapping the other (header rule "out").
        unsafe { copy_out_str(s.json.as_bytes(), buf, cap, len) }
    })
}
