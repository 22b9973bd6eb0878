//! `vp4d evaluate` scores trajectories with the camera they were flown
//! with: a pose's `pitch` sets its tilt, a trajectory's `camera` its
//! intrinsics, and worlds without drones (formation files) use the
//! formation block's camera. Checked against the Rust API rendering the
//! same views with explicitly built cameras.

mod common;

use std::path::Path;
use std::process::Command;

use serde_json::Value;
use vp4d::Scenario;
use vp4d::coverage::CoverageEngine;
use vp4d::plan::Trajectory;
use vp4d::world::Camera;

fn vp4d(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_vp4d")).args(args).env("VP4D_GPU", "off").output().expect("run vp4d")
}

fn ok(args: &[&str]) -> String {
    let out = vp4d(args);
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

fn read(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn rewards(v: &Value) -> Vec<f64> {
    v["view_reward_per_step"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn formation_trajectories_replay_on_their_drone_less_world() {
    if !common::have_corpus() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    // Merge's formation file has no agents: the formation makes the drones.
    let form = common::corpus_dir().join("merge/form.yaml");
    let form = form.to_str().unwrap();
    let plan = dir.path().join("plan.json");
    ok(&["plan", form, "--planner", "formation", "--reference-formation", "--json", plan.to_str().unwrap()]);
    let planned = read(&plan);
    let scored = dir.path().join("scores.json");
    ok(&["evaluate", form, "--trajectories", plan.to_str().unwrap(), "--json", scored.to_str().unwrap()]);
    assert_eq!(rewards(&read(&scored)), rewards(&planned), "replay equals the plan, step by step");
    assert!(Scenario::load(form).unwrap().world.drones().is_empty());
    // Without the recorded camera and pitch the formation block's camera is
    // used: the same numbers.
    let mut bare = planned.clone();
    for tr in bare["trajectories"].as_array_mut().unwrap() {
        tr.as_object_mut().unwrap().remove("camera");
        for p in tr["poses"].as_array_mut().unwrap() {
            p.as_object_mut().unwrap().remove("pitch");
        }
    }
    let bare_path = dir.path().join("bare.json");
    std::fs::write(&bare_path, bare["trajectories"].to_string()).unwrap();
    ok(&["evaluate", form, "--trajectories", bare_path.to_str().unwrap(), "--json", scored.to_str().unwrap()]);
    assert_eq!(rewards(&read(&scored)), rewards(&planned));
}

#[test]
fn pitch_and_camera_of_a_trajectory_set_the_views() {
    if !common::have_corpus() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let seq = common::corpus_dir().join("split/seq.yaml");
    let seq_s = seq.to_str().unwrap();
    let plan = dir.path().join("plan.json");
    ok(&["plan", seq_s, "--planner", "myopic", "--json", plan.to_str().unwrap()]);
    let planned = read(&plan);
    let s = Scenario::load(&seq).unwrap();
    let w = &s.world;
    let engine = CoverageEngine::new(w, Default::default()).unwrap();
    let lists = vp4d::export::plan_json::parse_trajectories(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    let base = vp4d::export::plan_json::trajectories_from_json(w, &lists, None).unwrap();

    // A gimbal pitched 0.3 rad below the horizon on drone 1 from step 2 on
    // (and the mount's pitch before), a 1000 px focal length on drone 2.
    let mut edited = planned.clone();
    let mount = std::f64::consts::FRAC_PI_2 - w.drones()[1].camera.tilt;
    for (t, p) in edited["trajectories"][1]["poses"].as_array_mut().unwrap().iter_mut().enumerate() {
        p["pitch"] = Value::from(if t >= 2 { 0.3 } else { mount });
    }
    edited["trajectories"][2]["camera"] = serde_json::json!({"focal": 1000.0, "width": 4000, "height": 3000});
    let path = dir.path().join("edited.json");
    std::fs::write(&path, edited.to_string()).unwrap();
    let scored = dir.path().join("scores.json");
    ok(&["evaluate", seq_s, "--trajectories", path.to_str().unwrap(), "--json", scored.to_str().unwrap()]);
    let got = rewards(&read(&scored));

    // The oracle: the same trajectories with per-step cameras built here.
    let tilt_of = |t: usize| if t >= 2 { std::f64::consts::FRAC_PI_2 - 0.3 } else { w.drones()[1].camera.tilt };
    let mut ledger = vp4d::objective::CoverageLedger::new(w.time().horizon, w.face_count());
    for (d, tr) in base.iter().enumerate() {
        for (t, pose) in tr.poses.iter().enumerate() {
            let camera = match d {
                1 => Camera { tilt: tilt_of(t), ..w.drones()[1].camera },
                2 => Camera::new(1000.0, 4000, 3000, w.drones()[2].camera.tilt),
                _ => w.drones()[d].camera,
            };
            ledger.add(t, &engine.query(&camera, pose, t).unwrap());
        }
    }
    let want: Vec<f64> = (0..w.time().horizon).map(|t| ledger.view_reward(t)).collect();
    for (t, (g, e)) in got.iter().zip(&want).enumerate() {
        assert!((g - e).abs() <= 1e-9 * e.abs().max(1.0), "step {t}: {g} vs {e}");
    }
    assert!(got != rewards(&planned), "the edits change what is seen");

    // Through the Rust API: pitch as a per-pose tilt.
    let mut rust = base.clone();
    rust[1].pitch = Some((0..w.time().horizon).map(|t| std::f64::consts::FRAC_PI_2 - tilt_of(t)).collect());
    rust[2].camera = Camera::new(1000.0, 4000, 3000, w.drones()[2].camera.tilt);
    let e = vp4d::plan::evaluate(w, &engine, &rust).unwrap();
    assert_eq!(e.view_reward_per_step, got);

    // Bad values name the trajectory, the pose and the field.
    let mut bad = planned.clone();
    bad["trajectories"][0]["poses"][3]["pitch"] = Value::from(2.0);
    std::fs::write(&path, bad.to_string()).unwrap();
    let out = vp4d(&["evaluate", seq_s, "--trajectories", path.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(err.contains("trajectories[0].poses[3].pitch = 2"), "{err}");
    let mut bad = planned.clone();
    bad["trajectories"][0]["camera"]["focal"] = Value::from(-5.0);
    std::fs::write(&path, bad.to_string()).unwrap();
    let err = String::from_utf8_lossy(&vp4d(&["evaluate", seq_s, "--trajectories", path.to_str().unwrap()]).stderr)
        .to_string();
    assert!(err.contains("trajectories[0].camera.focal"), "{err}");
    let mut one = Trajectory { pitch: Some(vec![0.0; 3]), ..base[0].clone() };
    let err = vp4d::plan::evaluate(w, &engine, std::slice::from_ref(&one)).unwrap_err();
    assert_eq!(err.field(), "trajectories[0].pitch");
    one.pitch = None;
    one.poses[4].x = f64::NAN;
    assert_eq!(vp4d::plan::evaluate(w, &engine, &[one]).unwrap_err().field(), "trajectories[0].poses[4].x");
}
