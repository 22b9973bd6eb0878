//! The Blender add-on (`bindings/blender`) in a real, headless Blender
//! (PyPI's `bpy` 5.0.1): `tests/blender/addon_test.py` builds the extension
//! zip around the vp4d wheel, installs it as a user does (Blender itself
//! installs the bundled wheels), builds a scene with bpy, runs the operator
//! "Plan drone cameras" and checks the keyframed cameras against the plan
//! and against vp4d's own renderer, and the flyable keys at 10 instants
//! between every two steps against an independent smoothing within 0.1 mm.
//! Its docstring lists the checks.
//!
//! The Python with `bpy` is `VP4D_BLENDER_PYTHON`, else the virtual
//! environment `.ci/run` makes (`~/.cache/vp4d/py311`). Without one (or
//! without maturin to build the wheel) the test says so and passes, unless
//! `VP4D_REQUIRE_BLENDER=1` (CI), which makes it fail instead. The
//! extension's dependency wheels (cffi, pycparser) are fetched with pip,
//! through its cache; `VP4D_BLENDER_DEPS=DIR` takes them from a folder.

mod common;

use std::io::Write;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

use common::python::{blender_python_or_skip, run_ok, wheel};

/// Writes straight to the process's stderr, past the test harness's
/// capture, so that CI's log shows the steps and their timing.
fn show(text: &str) {
    let mut err = std::io::stderr().lock();
    let _ = err.write_all(text.as_bytes());
    let _ = err.flush();
}

#[test]
fn the_blender_add_on_keys_cameras_that_fly_the_trajectory_and_see_the_actor() {
    let Some(python) = blender_python_or_skip() else { return };
    let started = Instant::now();
    let Some(wheel) = wheel() else { return };
    show(&format!(
        "[blender_addon] vp4d wheel {} ready in {:.1} s\n",
        wheel.display(),
        started.elapsed().as_secs_f64()
    ));

    let work = tempfile::tempdir().unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/blender/addon_test.py");
    let ran = Instant::now();
    let out = run_ok(Command::new(&python).arg(&script).arg(&wheel).arg(work.path()));
    show(&out);
    show(&format!("[blender_addon] the add-on test ran in {:.1} s\n", ran.elapsed().as_secs_f64()));
    assert!(out.contains("[addon test] all checks passed"), "{out}");
}
