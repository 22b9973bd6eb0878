//! `vp4d_simulate` against `vp4d simulate`: a simulation run through the C
//! ABI writes the JSON the program writes for the same settings (without
//! its wall-clock times), and its info record and view rewards are that
//! JSON's figures; bad requests get errors naming the desc field, with the
//! output untouched; the progress callback cancels.

mod common;

use std::ffi::{CStr, CString, c_void};
use std::path::Path;
use std::process::Command;
use std::ptr::{null, null_mut};

use serde_json::Value;
use vp4d::ffi::*;

fn last_error() -> String {
    // SAFETY: vp4d_last_error_message returns a NUL-terminated string that
    // stays valid until the next vp4d call on this thread.
    unsafe { CStr::from_ptr(vp4d_last_error_message()) }.to_string_lossy().into_owned()
}

fn scenario(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios").join(name).to_str().unwrap().to_string()
}

/// A world loaded through the C ABI, freed on drop.
struct WorldHandle(*mut vp4d_world);

impl WorldHandle {
    fn load(name: &str) -> WorldHandle {
        let path = CString::new(scenario(name)).unwrap();
        let mut w = null_mut();
        // SAFETY: a valid C string and out-pointer, as a C caller passes them.
        assert_eq!(unsafe { vp4d_world_load(path.as_ptr(), &mut w) }, VP4D_STATUS_OK, "{}", last_error());
        WorldHandle(w)
    }
}

impl Drop for WorldHandle {
    fn drop(&mut self) {
        // SAFETY: a live world this test made, freed once.
        unsafe { vp4d_world_free(self.0) }
    }
}

/// A finished simulation, freed on drop.
struct Sim(*mut vp4d_simulation);

impl Drop for Sim {
    fn drop(&mut self) {
        // SAFETY: NULL or a live simulation this test made, freed once.
        unsafe { vp4d_simulation_free(self.0) }
    }
}

impl Sim {
    fn info(&self) -> vp4d_simulation_info {
        let mut info = vp4d_simulation_info {
            struct_size: std::mem::size_of::<vp4d_simulation_info>() as u32,
            ..Default::default()
        };
        // SAFETY: a live simulation and a caller-owned info of its struct_size.
        assert_eq!(unsafe { vp4d_simulation_get_info(self.0, &mut info) }, VP4D_STATUS_OK, "{}", last_error());
        info
    }

    fn json(&self) -> Value {
        let mut len = 0usize;
        // SAFETY: a live simulation; the length query, then a buffer of that length.
        unsafe {
            assert_eq!(vp4d_simulation_to_json(self.0, null_mut(), 0, &mut len), VP4D_STATUS_BUFFER_TOO_SMALL);
            let mut short = vec![0u8; len - 1];
            assert_eq!(
                vp4d_simulation_to_json(self.0, short.as_mut_ptr().cast(), short.len(), &mut len),
                VP4D_STATUS_BUFFER_TOO_SMALL
            );
            let mut buf = vec![0u8; len];
            assert_eq!(vp4d_simulation_to_json(self.0, buf.as_mut_ptr().cast(), len, &mut len), VP4D_STATUS_OK);
            serde_json::from_str(CStr::from_bytes_with_nul(&buf).unwrap().to_str().unwrap()).unwrap()
        }
    }

    fn view_rewards(&self) -> Vec<f64> {
        let mut len = 0usize;
        // SAFETY: a live simulation; the length query, then a buffer of that length.
        unsafe {
            assert_eq!(vp4d_simulation_get_view_rewards(self.0, null_mut(), 0, &mut len), VP4D_STATUS_BUFFER_TOO_SMALL);
            let mut out = vec![f64::NAN; len];
            assert_eq!(vp4d_simulation_get_view_rewards(self.0, out.as_mut_ptr(), len, &mut len), VP4D_STATUS_OK);
            out
        }
    }
}

fn simulate(w: &WorldHandle, desc: Option<&vp4d_simulate_desc>, plan: Option<&vp4d_plan_desc>) -> Result<Sim, String> {
    let mut out = null_mut();
    let desc = desc.map_or(null(), |d| d as *const _);
    let plan = plan.map_or(null(), |p| p as *const _);
    // SAFETY: a live world, descs that live through the call (or NULL), an out-pointer.
    let s = unsafe { vp4d_simulate(w.0, desc, plan, &mut out) };
    if s == VP4D_STATUS_OK {
        Ok(Sim(out))
    } else {
        assert!(out.is_null(), "a failed call left an output");
        Err(format!("{} {}", vp4d_status_name(s), last_error()))
    }
}

fn vp4d_status_name(s: vp4d_status) -> String {
    // SAFETY: vp4d_status_str returns a static NUL-terminated string.
    unsafe { CStr::from_ptr(vp4d_status_str(s)) }.to_string_lossy().into_owned()
}

/// `vp4d simulate` with `args`, its JSON.
fn cli(file: &str, args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_vp4d"))
        .arg("simulate")
        .arg(scenario(file))
        .args(args)
        .args(["--json", "-"])
        .env("VP4D_GPU", "off")
        .output()
        .expect("run vp4d");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

/// A simulation's JSON without the wall-clock figures, which no two runs share.
fn timeless(mut v: Value) -> Value {
    let m = v.as_object_mut().unwrap();
    for k in ["wall_seconds", "tick_ms", "tick_ms_p50", "tick_ms_p99", "tick_ms_max"] {
        assert!(m.remove(k).is_some(), "the JSON has {k}");
    }
    v
}

fn unbudgeted() -> vp4d_simulate_desc {
    let mut d = common::abi::desc_init(vp4d_simulate_desc_init);
    d.budget_ms = 0.0;
    d
}

/// The info record states what the JSON states.
fn info_matches_json(info: &vp4d_simulation_info, v: &Value, rewards: &[f64]) {
    let u = |k: &str| v[k].as_u64().unwrap_or_else(|| panic!("{k}: {}", v[k]));
    let f = |k: &str| v[k].as_f64().unwrap_or_else(|| panic!("{k}: {}", v[k]));
    assert_eq!(info.realized_mean_view_reward.to_bits(), f("realized_mean_view_reward").to_bits());
    assert_eq!(info.realized_mean_view_reward_per_drone.to_bits(), f("realized_mean_view_reward_per_drone").to_bits());
    assert_eq!(info.deviation, f("deviation"));
    assert_eq!(info.seed, u("seed"));
    assert_eq!(info.drones as u64, u("drones"));
    assert_eq!(info.steps as u64, u("steps"));
    assert_eq!(info.collisions as u64, u("collisions"));
    assert_eq!(info.conflict_events as u64, u("conflict_events"));
    assert_eq!(info.actor_safety_violations as u64, u("actor_safety_violations"));
    assert_eq!(info.actor_safety_violations_at_steps as u64, u("actor_safety_violations_at_steps"));
    assert_eq!(info.drone_separation_violations as u64, u("drone_separation_violations"));
    assert_eq!(info.budget_exhausted_ticks as u64, u("budget_exhausted_ticks"));
    assert_eq!(info.failed_ticks as usize, v["failed_ticks"].as_array().unwrap().len());
    assert_eq!(info.safety_filtered_segments as u64, u("safety_filtered_segments"));
    assert_eq!(info.fallback_plans as u64, u("fallback_plans"));
    assert_eq!(info.ticks as usize, v["views_rendered_per_tick"].as_array().unwrap().len());
    let rendered: u64 = v["views_rendered_per_tick"].as_array().unwrap().iter().map(|x| x.as_u64().unwrap()).sum();
    assert_eq!(info.views_rendered, rendered);
    assert_eq!(info.tick_ms_p50, f("tick_ms_p50"));
    assert_eq!(info.tick_ms_p99, f("tick_ms_p99"));
    assert_eq!(info.wall_seconds, f("wall_seconds"));
    match v["planned_mean_view_reward"].as_f64() {
        Some(p) => assert_eq!((info.has_planned, info.planned_mean_view_reward), (1, p)),
        None => assert_eq!((info.has_planned, info.planned_mean_view_reward), (0, 0.0)),
    }
    let per_step: Vec<f64> =
        v["realized_view_reward_per_step"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert_eq!(rewards, per_step.as_slice());
    assert_eq!(rewards.len(), info.steps as usize);
}

#[test]
fn a_simulation_through_the_c_abi_is_the_cli_s() {
    let w = WorldHandle::load("split.yaml");
    // Receding with each predictor, and offline, at 1 m, unbudgeted (the
    // same on any machine), through the defaults' plan (NULL).
    for (mode, predictor, flags) in [
        (VP4D_SIMULATE_RECEDING, VP4D_PREDICTOR_SCRIPT, &["--predictor", "script"][..]),
        (VP4D_SIMULATE_RECEDING, VP4D_PREDICTOR_OBSERVED, &["--predictor", "observed"][..]),
        (VP4D_SIMULATE_RECEDING, VP4D_PREDICTOR_ORACLE, &["--predictor", "oracle"][..]),
        (VP4D_SIMULATE_OFFLINE, VP4D_PREDICTOR_SCRIPT, &["--mode", "offline"][..]),
    ] {
        let mut d = unbudgeted();
        (d.mode, d.predictor, d.deviation, d.seed) = (mode, predictor, 1.0, 3);
        let sim = simulate(&w, Some(&d), None).unwrap();
        let json = sim.json();
        let info = sim.info();
        info_matches_json(&info, &json, &sim.view_rewards());
        assert_eq!((info.mode, info.predictor), (mode, predictor));
        let mut args = vec!["--deviation", "1", "--seed", "3", "--budget-ms", "inf"];
        args.extend_from_slice(flags);
        assert_eq!(timeless(json), timeless(cli("split.yaml", &args)), "{args:?}");
    }
}

#[test]
fn the_plan_desc_sets_the_planner_and_the_receding_settings_are_the_cli_flags() {
    let w = WorldHandle::load("split.yaml");
    let mut plan = common::abi::desc_init(vp4d_plan_desc_init);
    plan.planner = VP4D_PLANNER_SEQUENTIAL;
    plan.render_scale = 0.05;
    plan.threads = 2;
    let mut d = unbudgeted();
    (d.deviation, d.seed, d.horizon, d.keep_out_sigmas, d.keep_out_cap, d.safety_filter) = (2.0, 1, 6, 1.5, 2.0, 0);
    let sim = simulate(&w, Some(&d), Some(&plan)).unwrap();
    let json = sim.json();
    assert_eq!(json["planner"], "sequential");
    assert_eq!(json["render_scale"], 0.05);
    let args = [
        "--deviation",
        "2",
        "--seed",
        "1",
        "--horizon",
        "6",
        "--keep-out-sigmas",
        "1.5",
        "--keep-out-cap",
        "2",
        "--no-safety-filter",
        "--planner",
        "sequential",
        "--render-scale",
        "0.05",
        "--budget-ms",
        "inf",
    ];
    assert_eq!(timeless(json), timeless(cli("split.yaml", &args)));

    // A plan desc left at its render scale of 0 plans at the simulator's 0.1.
    let mut plan = common::abi::desc_init(vp4d_plan_desc_init);
    plan.planner = VP4D_PLANNER_VIEW_SEARCH;
    d.mode = VP4D_SIMULATE_OFFLINE;
    let sim = simulate(&w, Some(&d), Some(&plan)).unwrap();
    let json = sim.json();
    assert_eq!(json["render_scale"], 0.1);
    let args = ["--mode", "offline", "--deviation", "2", "--seed", "1"];
    assert_eq!(timeless(json), timeless(cli("split.yaml", &args)));
}

#[test]
fn a_null_desc_is_the_cli_s_defaults() {
    let w = WorldHandle::load("split.yaml");
    // The defaults carry a 100 ms tick budget, so only what does not hang on
    // the machine's speed is compared: at deviation 0 on the script the
    // settings the JSON states.
    let sim = simulate(&w, None, None).unwrap();
    let json = sim.json();
    for (k, want) in [
        ("mode", Value::from("receding")),
        ("deviation", Value::from(0.0)),
        ("seed", Value::from(0)),
        ("planner", Value::from("view-search")),
        ("horizon", Value::from(10)),
        ("budget_ms", Value::from(100.0)),
        ("predictor", Value::from("script")),
        ("render_scale", Value::from(0.1)),
        ("keep_out_sigmas", Value::from(3.0)),
        ("safety_filter", Value::from(true)),
    ] {
        assert_eq!(json[k], want, "{k}");
    }
    let info = sim.info();
    assert_eq!(info.ticks as usize, json["tick_ms"].as_array().unwrap().len());
    assert!(info.ticks > 0 && info.tick_ms_max >= info.tick_ms_p99 && info.tick_ms_p99 >= info.tick_ms_p50);
}

extern "C" fn cancel_at_half(user: *mut c_void, fraction: f64) -> i32 {
    // SAFETY: `user` is the test's u32 counter, alive through the call.
    let calls = unsafe { &mut *user.cast::<u32>() };
    *calls += 1;
    (fraction < 0.5) as i32
}

#[test]
fn the_plan_desc_s_progress_callback_cancels() {
    let w = WorldHandle::load("split.yaml");
    let mut calls = 0u32;
    let mut plan = common::abi::desc_init(vp4d_plan_desc_init);
    plan.planner = VP4D_PLANNER_VIEW_SEARCH;
    plan.progress = Some(cancel_at_half);
    plan.user = (&mut calls as *mut u32).cast();
    let d = unbudgeted();
    let err = simulate(&w, Some(&d), Some(&plan)).err().unwrap();
    assert!(err.starts_with("VP4D_STATUS_CANCELLED") && err.contains("cancelled"), "{err}");
    assert!(calls >= 2, "the callback ran {calls} times");
}

/// A change to a good desc that makes it bad.
type Edit<D> = Box<dyn Fn(&mut D)>;

#[test]
fn bad_requests_name_the_field_and_leave_the_output() {
    let w = WorldHandle::load("split.yaml");
    let ok = unbudgeted();
    let desc_cases: Vec<(Edit<vp4d_simulate_desc>, &str)> = vec![
        (Box::new(|d| d.mode = 7), "desc.mode = 7"),
        (Box::new(|d| d.predictor = 9), "desc.predictor = 9"),
        (Box::new(|d| d.horizon = 1), "desc.horizon = 1"),
        (Box::new(|d| d.deviation = f64::NAN), "desc.deviation = NaN"),
        (Box::new(|d| d.deviation = -1.0), "desc.deviation = -1"),
        (Box::new(|d| d.budget_ms = -5.0), "desc.budget_ms = -5"),
        (Box::new(|d| d.budget_ms = f64::NAN), "desc.budget_ms = NaN"),
        (Box::new(|d| d.keep_out_sigmas = f64::INFINITY), "desc.keep_out_sigmas = inf"),
        (Box::new(|d| d.keep_out_cap = -1.0), "desc.keep_out_cap = -1"),
        (Box::new(|d| d.safety_filter = 2), "desc.safety_filter = 2"),
        (Box::new(|d| d.reserved = 1), "desc.reserved = 1"),
        (Box::new(|d| d.struct_size = 8), "desc.struct_size"),
    ];
    for (edit, want) in &desc_cases {
        let mut d = ok;
        edit(&mut d);
        let err = simulate(&w, Some(&d), None).err().unwrap_or_else(|| panic!("{want}: accepted"));
        assert!(err.starts_with("VP4D_STATUS_INVALID_ARGUMENT") && err.contains(want), "{want}: {err}");
    }
    let plan_cases: Vec<(Edit<vp4d_plan_desc>, &str)> = vec![
        (Box::new(|p| p.planner = VP4D_PLANNER_FORMATION), "plan.planner"),
        (Box::new(|p| p.planner = 99), "plan.planner = 99"),
        (Box::new(|p| p.render_scale = 2.0), "plan.render_scale = 2"),
        (Box::new(|p| p.motion = 9), "plan.motion = 9"),
        (Box::new(|p| p.backend = 77), "plan.backend = 77"),
        (Box::new(|p| p.time_budget_seconds = -1.0), "plan.time_budget_seconds"),
        (Box::new(|p| (p.has_stationary_bonus, p.stationary_bonus) = (1, f64::NAN)), "plan.stationary_bonus = NaN"),
        (Box::new(|p| p.struct_size = 4), "plan.struct_size"),
    ];
    for (edit, want) in &plan_cases {
        let mut p = common::abi::desc_init(vp4d_plan_desc_init);
        p.planner = VP4D_PLANNER_VIEW_SEARCH;
        edit(&mut p);
        let err = simulate(&w, Some(&ok), Some(&p)).err().unwrap_or_else(|| panic!("{want}: accepted"));
        assert!(err.starts_with("VP4D_STATUS_INVALID_ARGUMENT") && err.contains(want), "{want}: {err}");
    }
    // NULL world and out.
    let mut out = null_mut();
    // SAFETY: NULL handles and out-pointers are what is under test; the desc lives.
    unsafe {
        assert_eq!(vp4d_simulate(null(), &ok, null(), &mut out), VP4D_STATUS_NULL_ARGUMENT);
        assert!(last_error().contains("world"), "{}", last_error());
        assert_eq!(vp4d_simulate(w.0, &ok, null(), null_mut()), VP4D_STATUS_NULL_ARGUMENT);
        assert!(last_error().contains("out"), "{}", last_error());
        let mut info = vp4d_simulation_info {
            struct_size: std::mem::size_of::<vp4d_simulation_info>() as u32,
            ..Default::default()
        };
        assert_eq!(vp4d_simulation_get_info(null(), &mut info), VP4D_STATUS_NULL_ARGUMENT);
        assert!(last_error().contains("simulation"), "{}", last_error());
        vp4d_simulation_free(null_mut());
    }
    assert!(out.is_null());
}

#[test]
fn a_world_without_drones_is_refused() {
    // A built world of one standing actor and no drone.
    let poses = [vp4d_pose2 { x: 2.0, y: 2.0, yaw: 0.0 }; 3];
    let mut actor = common::abi::desc_init(vp4d_actor_desc_init);
    actor.poses = poses.as_ptr();
    actor.steps = poses.len();
    let mut b = null_mut();
    let heights = [0.0f64; 16];
    let mut bd = common::abi::desc_init(vp4d_world_builder_desc_init);
    bd.map_nx = 4;
    bd.map_ny = 4;
    bd.heights = heights.as_ptr();
    bd.steps = 3;
    // SAFETY: a filled builder desc whose heights outlive the call, and out-pointers.
    unsafe {
        assert_eq!(vp4d_world_builder_new(&bd, &mut b), VP4D_STATUS_OK, "{}", last_error());
        assert_eq!(vp4d_world_builder_add_actor(b, &actor), VP4D_STATUS_OK, "{}", last_error());
        let mut built = null_mut();
        assert_eq!(vp4d_world_builder_build(b, &mut built), VP4D_STATUS_OK, "{}", last_error());
        vp4d_world_builder_free(b);
        let empty = WorldHandle(built);
        let err = simulate(&empty, Some(&unbudgeted()), None).err().unwrap();
        assert!(err.starts_with("VP4D_STATUS_INVALID_ARGUMENT") && err.contains("drones"), "{err}");
    }
}
