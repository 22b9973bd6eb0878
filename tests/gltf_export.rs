//! `vp4d export --format gltf`: read back by vp4d's own scene loader (as
//! many drones, at their start poses with their fields of view, and with
//! `--with-scene` the actors at every step and the set), and by Blender's
//! glTF importer (bpy 5.0.1), whose keyed cameras are where the flyable
//! trajectory is at its samples.
//!
//! The Blender part needs a Python with `bpy` (`VP4D_BLENDER_PYTHON`, or the
//! environment `.ci/run` makes); without one it says so and passes, unless
//! `VP4D_REQUIRE_BLENDER=1` (CI).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::python::{blender_python_or_skip, run_ok};
use serde_json::Value;

struct Export {
    dir: tempfile::TempDir,
    flight: Value,
    world: vp4d::World,
}

/// Plans split.yaml (with its step replaced by `step`), then exports its
/// flight as JSON and as `out` (gltf).
fn export(out: &str, extra: &[&str], step: &str) -> Export {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("examples/scenarios/split.yaml")).unwrap();
    assert!(text.contains("\n  step: 1.0\n"));
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("split.yaml");
    std::fs::write(&scenario, text.replace("\n  step: 1.0\n", &format!("\n  step: {step}\n"))).unwrap();
    let sc = scenario.to_str().unwrap();
    let run = |args: &[&str]| run_ok(Command::new(env!("CARGO_BIN_EXE_vp4d")).args(args).current_dir(dir.path()));
    run(&["plan", sc, "--json", "plan.json"]);
    run(&["export", sc, "--plan", "plan.json", "--format", "json", "--out", "flight.json", "--no-score"]);
    let gltf = ["export", sc, "--plan", "plan.json", "--format", "gltf", "--out", out, "--no-score"];
    run(&[&gltf[..], extra].concat());
    let flight = serde_json::from_str(&std::fs::read_to_string(dir.path().join("flight.json")).unwrap()).unwrap();
    Export { dir, flight, world: vp4d::Scenario::load(&scenario).unwrap().world }
}

fn sample(s: &Value) -> [f64; 6] {
    std::array::from_fn(|i| s[i].as_f64().unwrap())
}

#[test]
fn vp4d_reads_its_gltf_export_back_as_the_same_drones_actors_and_set() {
    // A step of 0.3 s is not a float's: the keys, stored as f32, still
    // reach every step's time.
    for (out, step) in [("plan.gltf", "1.0"), ("plan.glb", "1.0"), ("plan.glb", "0.3")] {
        let e = export(out, &["--with-scene"], step);
        let back = vp4d::Scenario::load(e.dir.path().join(out)).unwrap_or_else(|err| panic!("{out}: {err}")).world;
        let drones = e.flight["drones"].as_array().unwrap();
        assert_eq!(back.drones().len(), drones.len(), "{out}: as many drones");
        assert_eq!(back.time().horizon, e.world.time().horizon, "{out}: the plan's steps");
        assert_eq!(back.time().step, e.world.time().step, "{out}: the plan's step");
        assert!(back.time().horizon > 10, "{out}: a plan of many steps");
        for (d, flown) in back.drones().iter().zip(drones) {
            let first = sample(&flown["samples"][0]);
            let k = flown["drone"].as_u64().unwrap() as usize;
            let p = d.start;
            let off = ((p.x - first[1]).powi(2) + (p.y - first[2]).powi(2) + (p.z - first[3]).powi(2)).sqrt();
            assert!(off < 1e-4, "{out} {}: starts {off} m from the trajectory", d.name);
            assert!((vp4d::world::wrap_angle(p.yaw - first[4])).abs() < 1e-5, "{out} {}: heading", d.name);
            let (a, b) = (d.camera, e.world.drones()[k].camera);
            assert!((a.vertical_fov() - b.vertical_fov()).abs().to_degrees() < 0.01, "{out} {}: field of view", d.name);
            assert_eq!((a.width, a.height), (b.width, b.height), "{out} {}: image size", d.name);
            assert!((a.tilt - b.tilt).abs() < 1e-5, "{out} {}: camera tilt", d.name);
        }
        assert_eq!(back.actors().len(), e.world.actors().len(), "{out}: as many actors");
        for (a, b) in back.actors().iter().zip(e.world.actors()) {
            for t in 0..e.world.time().horizon {
                let ours: Vec<_> = (0..a.faces().len()).flat_map(|f| a.world_triangles(f, t)).flatten().collect();
                let theirs: Vec<_> = (0..b.faces().len()).flat_map(|f| b.world_triangles(f, t)).flatten().collect();
                assert_eq!(ours.len(), theirs.len(), "{out} {}: triangles", b.name());
                let worst = ours.iter().zip(&theirs).map(|(p, q)| p.distance(*q)).fold(0.0, f64::max);
                assert!(worst < 1e-4, "{out} {} step {t}: a corner is {worst} m off", b.name());
            }
        }
        let set = vp4d::export::usd::set_triangles(&e.world).len();
        assert_eq!(back.set().triangle_count(), set, "{out}: the height map's boxes as the set mesh");
    }
}

#[test]
fn blenders_gltf_importer_keys_the_cameras_on_the_trajectory() {
    let Some(python) = blender_python_or_skip() else { return };
    let e = export("plan.gltf", &[], "1.0");
    let drones = e.flight["drones"].as_array().unwrap();
    // Ten sample instants between the steps (every 19th sample is off the
    // whole seconds), and the step times.
    let samples0 = drones[0]["samples"].as_array().unwrap();
    let mut times: Vec<f64> = samples0.iter().skip(3).step_by(19).take(10).map(|s| s[0].as_f64().unwrap()).collect();
    times.extend((0..e.world.time().horizon).map(|k| k as f64 * e.world.time().step));
    let d = e.dir.path();
    std::fs::write(d.join("times.json"), serde_json::json!({ "times": times }).to_string()).unwrap();
    let script: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/blender/import_gltf_cameras.py");
    run_ok(
        Command::new(&python).arg(&script).arg(d.join("plan.gltf")).arg(d.join("times.json")).arg(d.join("seen.json")),
    );
    let seen: Value = serde_json::from_str(&std::fs::read_to_string(d.join("seen.json")).unwrap()).unwrap();
    let cameras = seen["cameras"].as_object().unwrap();
    assert_eq!(cameras.len(), drones.len(), "one camera object per drone: {:?}", cameras.keys());
    let mut checked = 0;
    for flown in drones {
        let name = flown["name"].as_str().unwrap();
        let keyed = cameras.get(name).unwrap_or_else(|| panic!("no camera {name} in {:?}", cameras.keys()));
        let k = flown["drone"].as_u64().unwrap() as usize;
        let c = e.world.drones()[k].camera;
        let angle_y = seen["lens"][name]["angle_y"].as_f64().unwrap();
        assert!((angle_y - c.vertical_fov()).abs().to_degrees() < 0.01, "{name}: Blender's vertical angle");
        for got in keyed.as_array().unwrap() {
            let [t, x, y, z] = std::array::from_fn(|i| got[i].as_f64().unwrap());
            let s = flown["samples"].as_array().unwrap().iter().map(sample).find(|s| (s[0] - t).abs() < 1e-9).unwrap();
            let off = ((x - s[1]).powi(2) + (y - s[2]).powi(2) + (z - s[3]).powi(2)).sqrt();
            assert!(off < 1e-3, "{name} at {t} s: Blender has it {off} m from the trajectory");
            checked += 1;
        }
    }
    assert!(checked >= 4 * 20, "{checked} instants checked");
}
