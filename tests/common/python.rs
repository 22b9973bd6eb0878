//! Pythons for the tests of the Python package and the Blender add-on: the
//! one with `bpy` (and maturin, cffi, numpy, pytest: `.ci/run` installs
//! them), the vp4d wheel maturin builds from `bindings/python`, and fresh
//! virtual environments to install it in.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// `VP4D_BLENDER_PYTHON`, else the virtual environment `.ci/run` makes
/// (`~/.cache/vp4d/py311`), when it imports `bpy`.
pub fn blender_python() -> Option<PathBuf> {
    let candidates = std::env::var_os("VP4D_BLENDER_PYTHON")
        .map(PathBuf::from)
        .into_iter()
        .chain(std::env::var_os("HOME").map(|h| Path::new(&h).join(".cache/vp4d/py311/bin/python")));
    candidates.into_iter().find(|p| imports(p, "bpy"))
}

/// A Python with Pixar's USD (PyPI `usd-core`: `pxr`): `VP4D_PYTHON`, else
/// the Blender one's environment (`.ci/run` installs it there).
pub fn usd_python() -> Option<PathBuf> {
    let candidates = std::env::var_os("VP4D_PYTHON")
        .map(PathBuf::from)
        .into_iter()
        .chain(std::env::var_os("VP4D_BLENDER_PYTHON").map(PathBuf::from))
        .chain(std::env::var_os("HOME").map(|h| Path::new(&h).join(".cache/vp4d/py311/bin/python")));
    candidates.into_iter().find(|p| imports(p, "pxr.Usd"))
}

/// CI sets `VP4D_REQUIRE_USD=1`: a missing `pxr` then fails the USD tests.
pub fn usd_required() -> bool {
    std::env::var("VP4D_REQUIRE_USD").is_ok_and(|v| v == "1")
}

/// The Python with `bpy` for a test, or `None` after the line saying the
/// test is skipped; a failure instead when `VP4D_REQUIRE_BLENDER=1`.
pub fn blender_python_or_skip() -> Option<PathBuf> {
    let python = blender_python();
    if python.is_none() {
        assert!(!blender_required(), "VP4D_REQUIRE_BLENDER=1 but no Python with bpy (set VP4D_BLENDER_PYTHON)");
        eprintln!("skipped: no Python with bpy (set VP4D_BLENDER_PYTHON, or run .ci/run once)");
    }
    python
}

/// The Python with Pixar's USD for a test, or `None` after the line saying
/// the test is skipped; a failure instead when `VP4D_REQUIRE_USD=1`.
pub fn usd_python_or_skip() -> Option<PathBuf> {
    let python = usd_python();
    if python.is_none() {
        assert!(!usd_required(), "VP4D_REQUIRE_USD=1 but no Python with pxr (pip install usd-core)");
        eprintln!("skipped: no Python with Pixar's USD (pip install usd-core, or run .ci/run once)");
    }
    python
}

/// Whether `python` runs and can import `module`.
pub fn imports(python: &Path, module: &str) -> bool {
    Command::new(python).args(["-c", &format!("import {module}")]).output().is_ok_and(|o| o.status.success())
}

/// CI sets `VP4D_REQUIRE_BLENDER=1`: a missing Python then fails the test.
pub fn blender_required() -> bool {
    std::env::var("VP4D_REQUIRE_BLENDER").is_ok_and(|v| v == "1")
}

/// CI sets `VP4D_REQUIRE_PYTHON=1`: a missing Python or maturin then fails
/// the Python package's tests instead of skipping them.
pub fn python_required() -> bool {
    std::env::var("VP4D_REQUIRE_PYTHON").is_ok_and(|v| v == "1") || blender_required()
}

/// A Python 3 with maturin to build the wheel: `VP4D_PYTHON`, else the
/// Blender one.
pub fn build_python() -> Option<PathBuf> {
    let python = std::env::var_os("VP4D_PYTHON").map(PathBuf::from).or_else(blender_python)?;
    imports(&python, "maturin").then_some(python)
}

/// The build folder beside the test's own (`<target>/python`): maturin's
/// cargo cannot share the running `cargo test`'s folder (cargo holds its
/// lock), and a folder of its own keeps later builds incremental.
pub fn python_target_dir() -> PathBuf {
    super::lib_dir().parent().expect("target folder").join("python")
}

/// Runs `cmd`, panicking with its output when it fails; returns stdout and
/// stderr together.
pub fn run_ok(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap_or_else(|e| panic!("{cmd:?}: {e}"));
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{cmd:?} failed:\n{text}");
    text
}

/// The vp4d wheel, built once per test process by `maturin build --release`
/// in `bindings/python` (None without a Python that has maturin; a failure
/// when one is required).
pub fn wheel() -> Option<PathBuf> {
    static WHEEL: OnceLock<Option<PathBuf>> = OnceLock::new();
    WHEEL
        .get_or_init(|| {
            let Some(python) = build_python() else {
                assert!(
                    !python_required(),
                    "VP4D_REQUIRE_PYTHON/VP4D_REQUIRE_BLENDER=1 but no Python with maturin (set VP4D_PYTHON)"
                );
                eprintln!("skipped: no Python with maturin (set VP4D_PYTHON, or run .ci/run once)");
                return None;
            };
            let target = python_target_dir();
            // Not `wheels`: maturin's default output folder there is where
            // pip's own build (tests/python.rs) puts its wheel meanwhile.
            let out = target.join("test-wheel");
            let _ = std::fs::remove_dir_all(&out);
            let root = Path::new(env!("CARGO_MANIFEST_DIR"));
            run_ok(
                Command::new(&python)
                    .args(["-m", "maturin", "build", "--release", "--out"])
                    .arg(&out)
                    // cffi's declarations are generated by this Python (it has cffi).
                    .arg("--interpreter")
                    .arg(&python)
                    .current_dir(root.join("bindings/python"))
                    .env("CARGO_TARGET_DIR", &target),
            );
            let wheels: Vec<PathBuf> = std::fs::read_dir(&out)
                .expect("wheel folder")
                .map(|e| e.unwrap().path())
                .filter(|p| p.extension().is_some_and(|e| e == "whl"))
                .collect();
            assert_eq!(wheels.len(), 1, "one wheel in {}: {wheels:?}", out.display());
            Some(wheels[0].clone())
        })
        .clone()
}

/// A fresh virtual environment at `dir` (from the base interpreter of
/// `python`) with `packages` pip-installed (from PyPI, through pip's
/// cache); returns its Python.
pub fn venv(python: &Path, dir: &Path, packages: &[&str]) -> PathBuf {
    run_ok(Command::new(python).args(["-m", "venv"]).arg(dir));
    let py = dir.join("bin/python");
    if !packages.is_empty() {
        run_ok(Command::new(&py).args(["-m", "pip", "install", "-q", "--disable-pip-version-check"]).args(packages));
    }
    py
}
