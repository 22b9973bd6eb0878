//! A scene made in a real Blender (PyPI's `bpy` 5.0.1, headless) and
//! written by Blender's own glTF exporter loads with the roles a user
//! expects, lands where Blender has it, and is seen as Blender's own ray
//! cast sees it.
//!
//! `tests/blender/export_scene.py` builds the scene (a building and a deck
//! as the set, an animated "Runner", a camera "Cam"; keys at frames 1 and 49
//! at 24 fps, baked by the exporter), exports `scene.glb`, and writes the
//! oracle: the runner's world bounds at every sample time and, at each,
//! what `Scene.ray_cast` (Blender's BVH) hits through every pixel centre of
//! the camera's frame at 200 x 150. This test loads the `.glb` with no other
//! file and compares.
//!
//! The Python with `bpy` is `VP4D_BLENDER_PYTHON`, else the virtual
//! environment `.ci/run` makes (`~/.cache/vp4d/py311`). Without one the test
//! says so and passes, unless `VP4D_REQUIRE_BLENDER=1` (CI), which makes it
//! fail instead.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::python::blender_python_or_skip;

use vp4d::Scenario;
use vp4d::coverage::{BACKGROUND, CoverageEngine, CoverageOptions, OCCLUDER};

struct Exported {
    _dir: tempfile::TempDir,
    glb: PathBuf,
    oracle: serde_json::Value,
}

fn export() -> Option<Exported> {
    let python = blender_python_or_skip()?;
    let dir = tempfile::tempdir().unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/blender/export_scene.py");
    let out = Command::new(&python).arg(&script).arg(dir.path()).output().unwrap();
    assert!(
        out.status.success(),
        "{} failed:\n{}\n{}",
        script.display(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let oracle = serde_json::from_str(&std::fs::read_to_string(dir.path().join("oracle.json")).unwrap()).unwrap();
    Some(Exported { glb: dir.path().join("scene.glb"), oracle, _dir: dir })
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap()
}

#[test]
fn a_blender_export_loads_with_the_expected_roles_poses_and_visibility() {
    let Some(e) = export() else { return };
    let o = &e.oracle;
    let s = Scenario::load(&e.glb).unwrap_or_else(|err| panic!("{err}"));
    let w = &s.world;

    // Roles: the animated node is the actor, the camera node the drone,
    // the static meshes the set.
    let actors: Vec<&str> = w.actors().iter().map(|a| a.name()).collect();
    assert_eq!(actors, ["Runner"]);
    let drones: Vec<&str> = w.drones().iter().map(|d| d.name.as_str()).collect();
    assert_eq!(drones, ["Cam"]);
    let mut set: Vec<&str> = w.set().meshes().iter().map(|m| m.name.as_str()).collect();
    set.sort();
    assert_eq!(set, ["Building", "Deck"]);

    // Time: the animation's whole range (first key at frame 1 = 1/24 s, last
    // at frame 49) every 0.5 s.
    let first = f(&o["first_key_time"]);
    assert!((first - 1.0 / 24.0).abs() < 1e-6, "first key at {first} s");
    let steps = o["steps"].as_array().unwrap();
    assert_eq!(w.time().horizon, steps.len());
    assert_eq!(w.time().step, 0.5);

    // The runner's world bounds at every step, as Blender places it.
    for (t, step) in steps.iter().enumerate() {
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for face in 0..w.actors()[0].faces().len() {
            for tri in w.actors()[0].world_triangles(face, t) {
                for v in tri {
                    for k in 0..3 {
                        lo[k] = lo[k].min(v[k]);
                        hi[k] = hi[k].max(v[k]);
                    }
                }
            }
        }
        for k in 0..3 {
            let (bl, bh) = (f(&step["runner_bounds"][0][k]), f(&step["runner_bounds"][1][k]));
            assert!((lo[k] - bl).abs() < 1e-4 && (hi[k] - bh).abs() < 1e-4, "step {t} axis {k}: {lo:?}..{hi:?}");
        }
        let p = w.actors()[0].pose(t);
        let r = &step["runner"];
        assert!((p.x - f(&r[0])).abs() < 1e-4 && (p.y - f(&r[1])).abs() < 1e-4, "step {t}: {p:?} vs {r}");
    }

    // The camera as the drone's start pose, mount tilt and focal length.
    let c = &o["camera"];
    let d = &w.drones()[0];
    assert!((d.start.x - f(&c["position"][0])).abs() < 1e-4);
    assert!((d.start.y - f(&c["position"][1])).abs() < 1e-4);
    assert!((d.start.z - f(&c["position"][2])).abs() < 1e-4);
    let dyaw = (d.start.yaw - f(&c["heading"])).rem_euclid(std::f64::consts::TAU);
    assert!(dyaw.min(std::f64::consts::TAU - dyaw) < 1e-5, "yaw {} vs {}", d.start.yaw, c["heading"]);
    assert!((d.camera.tilt - f(&c["tilt"])).abs() < 1e-5, "tilt {} vs {}", d.camera.tilt, c["tilt"]);
    assert_eq!((d.camera.width, d.camera.height), (4000, 3000));
    assert!((d.camera.focal_px / f(&c["focal_px"]) - 1.0).abs() < 1e-6, "focal {}", d.camera.focal_px);

    // What the camera sees, pixel by pixel, against Blender's ray cast.
    let size = &o["oracle_size"];
    let (ow, oh) = (size[0].as_u64().unwrap() as u32, size[1].as_u64().unwrap() as u32);
    let scale = ow as f64 / d.camera.width as f64;
    let engine = CoverageEngine::new(w, CoverageOptions { render_scale: Some(scale), ..Default::default() }).unwrap();
    let mut runner_total = 0;
    let mut partly_hidden = false;
    for (t, step) in steps.iter().enumerate() {
        let img = engine.id_image(&d.camera, &d.start, t).unwrap();
        assert_eq!((img.width, img.height), (ow, oh));
        let labels: Vec<u8> =
            step["labels"].as_array().unwrap().iter().flat_map(|r| r.as_str().unwrap().bytes()).collect();
        let (mut mismatched, mut runner, mut blender_runner) = (0, 0, 0);
        for (&owner, &label) in img.owners.iter().zip(&labels) {
            let ours = match owner {
                BACKGROUND => b'.',
                OCCLUDER => b'S',
                _ => b'R',
            };
            runner += usize::from(ours == b'R');
            blender_runner += usize::from(label == b'R');
            mismatched += usize::from(ours != label);
        }
        // Pixel centres within rounding of an edge may go either way
        // (Blender casts in f32): a handful of 30,000.
        assert!(mismatched <= 12, "step {t}: {mismatched} pixels differ from Blender's ray cast");
        assert!(runner.abs_diff(blender_runner) <= 3, "step {t}: runner {runner} px, Blender {blender_runner}");
        // The engine's counts are the id image's, at full resolution.
        let counts = engine.query(&d.camera, &d.start, t).unwrap();
        assert!((counts.actor_pixels(0) - runner as f64 * counts.pixel_weight()).abs() < 1e-6);
        runner_total += runner;
        partly_hidden |= blender_runner > 0 && blender_runner < 100;
    }
    assert!(runner_total > 200, "the runner must be in view: {runner_total} px");
    assert!(partly_hidden, "one step must see the runner partly behind the building");
}
