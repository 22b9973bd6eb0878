//! `vp4d export --format usd` read by Pixar's own library (PyPI `usd-core`,
//! `tests/usd/check_stage.py`): the stage opens with its axis, unit and
//! time codes declared, one camera per drone whose position at the step
//! times and at samples between them equals the flyable trajectory (the
//! `json` export of the same smoothing) within 1 mm, looking along the
//! sample's yaw and pitch, with the drone's field of view within 0.01
//! degree; with `--with-scene`, a mesh per actor sampled at every step and
//! the set.
//!
//! The Python with `pxr` is `VP4D_PYTHON`, else the Blender one, else the
//! environment `.ci/run` makes. Without one the test says so and passes,
//! unless `VP4D_REQUIRE_USD=1` (CI).

mod common;

use std::path::Path;
use std::process::Command;

use common::python::{run_ok, usd_python_or_skip};
use serde_json::Value;

fn vp4d(args: &[&str], dir: &Path) {
    run_ok(Command::new(env!("CARGO_BIN_EXE_vp4d")).args(args).current_dir(dir));
}

#[test]
fn usd_core_reads_the_cameras_on_their_trajectories_and_the_scene() {
    let Some(python) = usd_python_or_skip() else { return };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = root.join("examples/scenarios/split.yaml");
    let sc = scenario.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    vp4d(&["plan", sc, "--json", "plan.json"], d);
    vp4d(&["export", sc, "--plan", "plan.json", "--format", "json", "--out", "flight.json", "--no-score"], d);
    let usd = ["export", sc, "--plan", "plan.json", "--format", "usd", "--out", "plan.usda", "--no-score"];
    vp4d(&[&usd[..], &["--with-scene"]].concat(), d);

    let flight: Value = serde_json::from_str(&std::fs::read_to_string(d.join("flight.json")).unwrap()).unwrap();
    let drones = flight["drones"].as_array().unwrap();
    let world = vp4d::Scenario::load(&scenario).unwrap().world;
    let step = world.time().step;
    // The step times, and every 7th sample between them.
    let samples = |k: usize| drones[k]["samples"].as_array().unwrap();
    let mut times: Vec<f64> = (0..world.time().horizon).map(|k| k as f64 * step).collect();
    times.extend(samples(0).iter().step_by(7).map(|s| s[0].as_f64().unwrap()));
    let times_file = d.join("times.json");
    std::fs::write(&times_file, serde_json::json!({ "times": times }).to_string()).unwrap();
    let script = root.join("tests/usd/check_stage.py");
    run_ok(Command::new(&python).arg(&script).arg(d.join("plan.usda")).arg(&times_file).arg(d.join("seen.json")));
    let seen: Value = serde_json::from_str(&std::fs::read_to_string(d.join("seen.json")).unwrap()).unwrap();

    assert_eq!(seen["up_axis"], "Z");
    assert_eq!(seen["meters_per_unit"], 1.0);
    assert_eq!(seen["time_codes_per_second"], 20.0, "the default sample rate");
    let cameras = seen["cameras"].as_array().unwrap();
    assert_eq!(cameras.len(), drones.len(), "one camera per drone");
    let mut checked = 0;
    for (cam, flown) in cameras.iter().zip(drones) {
        let k = flown["drone"].as_u64().unwrap() as usize;
        assert_eq!(cam["drone"].as_u64(), Some(k as u64), "{}: cameras in the drones' order", cam["path"]);
        let c = world.drones()[k].camera;
        let hfov = 2.0 * (c.width as f64 / (2.0 * c.focal_px)).atan().to_degrees();
        let vfov = 2.0 * (c.height as f64 / (2.0 * c.focal_px)).atan().to_degrees();
        assert!((cam["hfov"].as_f64().unwrap() - hfov).abs() < 0.01, "{}: horizontal field of view", cam["path"]);
        assert!((cam["vfov"].as_f64().unwrap() - vfov).abs() < 0.01, "{}: vertical field of view", cam["path"]);
        for got in cam["samples"].as_array().unwrap() {
            let t = got["t"].as_f64().unwrap();
            let s = flown["samples"]
                .as_array()
                .unwrap()
                .iter()
                .find(|s| (s[0].as_f64().unwrap() - t).abs() < 1e-9)
                .unwrap_or_else(|| panic!("no sample at {t} s"));
            let v = |i: usize| s[i].as_f64().unwrap();
            let p: Vec<f64> = got["position"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
            let off = ((p[0] - v(1)).powi(2) + (p[1] - v(2)).powi(2) + (p[2] - v(3)).powi(2)).sqrt();
            assert!(off < 1e-3, "{} at {t} s: {off} m from the trajectory", cam["path"]);
            let (yaw, pitch) = (v(4), v(5));
            let want = [pitch.cos() * yaw.cos(), pitch.cos() * yaw.sin(), -pitch.sin()];
            let dir: Vec<f64> = got["direction"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
            let err = (0..3).map(|i| (dir[i] - want[i]).abs()).fold(0.0, f64::max);
            assert!(err < 1e-6, "{} at {t} s: looks along {dir:?}, not {want:?}", cam["path"]);
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked} camera instants checked");

    // The scene: a mesh per actor, its points at every step, and the set.
    let meshes = seen["meshes"].as_array().unwrap();
    assert_eq!(meshes.len(), world.actors().len() + 1, "the actors and the set: {meshes:?}");
    for (a, actor) in world.actors().iter().enumerate() {
        let m = &meshes[a];
        let tris: Vec<[glam::DVec3; 3]> = (0..actor.faces().len()).flat_map(|f| actor.world_triangles(f, 0)).collect();
        assert_eq!(m["faces"].as_u64(), Some(tris.len() as u64), "{}", m["path"]);
        assert_eq!(m["samples"].as_u64(), Some(world.time().horizon as u64), "{}: one sample per step", m["path"]);
        let p: Vec<f64> = m["first_point"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        let q = tris[0][0];
        assert!((p[0] - q.x).abs() + (p[1] - q.y).abs() + (p[2] - q.z).abs() < 1e-5, "{}: {p:?} vs {q}", m["path"]);
    }
    assert!(meshes.last().unwrap()["path"].as_str().unwrap().ends_with("/Set"));
}

#[test]
fn with_scene_is_refused_for_formats_that_cannot_carry_it() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let sc = root.join("examples/scenarios/split.yaml");
    let dir = tempfile::tempdir().unwrap();
    vp4d(&["plan", sc.to_str().unwrap(), "--json", "plan.json"], dir.path());
    let out = Command::new(env!("CARGO_BIN_EXE_vp4d"))
        .args(["export", sc.to_str().unwrap(), "--plan", "plan.json", "--format", "csv", "--out", "x.csv"])
        .arg("--with-scene")
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--with-scene") && err.contains("usd"), "{err}");
}
