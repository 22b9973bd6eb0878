//! The Python package (`bindings/python`): maturin builds the wheel from the
//! crate's cdylib and header, it installs into a fresh virtual environment
//! with only its declared dependencies, and its pytest suite passes there,
//! comparing against this build's `vp4d` program bit for bit, and
//! `mypy --strict` passes on its sources. A second test installs it the way
//! a user does, `pip install ./bindings/python`.
//!
//! The Python with maturin is `VP4D_PYTHON`, else the one with `bpy` that
//! `.ci/run` makes. Without one the tests say so and pass, unless
//! `VP4D_REQUIRE_PYTHON=1` or `VP4D_REQUIRE_BLENDER=1` (CI), which makes
//! them fail instead. They need PyPI (cffi, numpy, pytest, mypy; maturin for
//! the source install), through pip's cache.

mod common;

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use common::python::{build_python, python_required, python_target_dir, run_ok, venv, wheel};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The wheel's file list and metadata, read with the venv's own zipfile.
fn wheel_contents(python: &Path, wheel: &Path) -> String {
    let script = "import sys, zipfile\n\
                  z = zipfile.ZipFile(sys.argv[1])\n\
                  print('\\n'.join(z.namelist()))\n\
                  meta = [n for n in z.namelist() if n.endswith('.dist-info/METADATA')][0]\n\
                  print(z.read(meta).decode())\n";
    run_ok(Command::new(python).args(["-c", script]).arg(wheel))
}

/// A `file://` URL of `path`, for a pip requirement (`name[extra] @ URL`).
fn url_of(path: &Path) -> String {
    format!("file://{}", path.canonicalize().expect("the wheel exists").display())
}

#[test]
fn the_wheel_installs_in_a_fresh_venv_and_its_tests_pass() {
    if !common::have_corpus() {
        return;
    }
    let Some(wheel) = wheel() else { return };
    let python = build_python().expect("the wheel was built with it");
    let listing = wheel_contents(&python, &wheel);
    for part in ["vp4d/__init__.py", "vp4d/py.typed", "vp4d/_native/__init__.py", "vp4d/_native/lib_native.so"] {
        assert!(listing.lines().any(|l| l == part), "the wheel holds {part}:\n{listing}");
    }
    let requires: Vec<&str> = listing.lines().filter(|l| l.starts_with("Requires-Dist:")).collect();
    // The sweep's YAML and Parquet readers are an extra (`vp4d[sweep]`), not a need.
    let (extra, needed): (Vec<&str>, Vec<&str>) = requires.iter().partition(|r| r.contains("extra =="));
    assert_eq!(needed.len(), 2, "cffi and numpy only: {requires:?}");
    assert!(needed.iter().any(|r| r.contains("cffi")) && needed.iter().any(|r| r.contains("numpy")));
    assert!(extra.iter().any(|r| r.contains("pyyaml")) && extra.iter().any(|r| r.contains("pyarrow")), "{requires:?}");
    assert!(listing.contains("Requires-Python: >=3.9"), "{listing}");

    let dir = tempfile::tempdir().unwrap();
    let started = Instant::now();
    // The wheel with its `sweep` and `ray` extras, as `pip install vp4d[sweep,ray]` installs it.
    let with_sweep = format!("vp4d[sweep,ray] @ {}", url_of(&wheel));
    let py = venv(&python, &dir.path().join("venv"), &[&with_sweep, "pytest", "vermin", "mypy", "types-PyYAML"]);
    let installed = started.elapsed();
    // The tests import the installed package, never the source tree.
    let where_from =
        run_ok(Command::new(&py).args(["-c", "import vp4d; print(vp4d.__file__)"]).current_dir(dir.path()));
    assert!(where_from.contains("site-packages"), "{where_from}");

    // The package says Python 3.9+ and CI has 3.11 only: vermin reads the
    // sources for anything newer than 3.9 (the suite also passed on 3.9.18
    // by hand; see the README).
    let package = root().join("bindings/python/python");
    let vermin = py.parent().expect("the venv's bin folder").join("vermin");
    run_ok(Command::new(vermin).args(["--target=3.9-", "--violations", "--no-tips"]).arg(&package));

    // The package is typed (`py.typed`): `mypy --strict` passes on its
    // sources, with pyproject.toml's `[tool.mypy]` (run in its folder); it
    // reads the generated `vp4d._native` from the installed wheel.
    let mypy = py.parent().expect("the venv's bin folder").join("mypy");
    run_ok(
        Command::new(mypy)
            .arg("--strict")
            .arg("--cache-dir")
            .arg(dir.path().join("mypy-cache"))
            .arg(package.join("vp4d"))
            .current_dir(root().join("bindings/python")),
    );

    let started = Instant::now();
    let out = Command::new(&py)
        .args(["-m", "pytest", "-q", "-rs", "-p", "no:cacheprovider"])
        .arg(root().join("bindings/python/tests"))
        .current_dir(dir.path())
        .env("VP4D_CLI", env!("CARGO_BIN_EXE_vp4d"))
        .env("VP4D_CORPUS", common::corpus_dir())
        .output()
        .unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "pytest failed:\n{text}");
    let summary = text.lines().rev().find(|l| l.contains(" passed")).unwrap_or_default().to_string();
    assert!(!summary.contains("skipped") && !summary.contains("failed"), "nothing may skip: {summary}\n{text}");
    let passed: usize =
        summary.trim_start_matches('=').split_whitespace().next().and_then(|n| n.parse().ok()).unwrap_or(0);
    assert!(passed >= 134, "the whole suite ran: {summary}");
    eprintln!("venv + install {installed:.1?}; pytest: {summary} ({:.1?})", started.elapsed());
}

#[test]
fn pip_install_of_the_source_folder_builds_and_works() {
    if build_python().is_none() {
        assert!(!python_required(), "VP4D_REQUIRE_PYTHON=1 but no Python with maturin (set VP4D_PYTHON)");
        eprintln!("skipped: no Python with maturin (set VP4D_PYTHON, or run .ci/run once)");
        return;
    }
    let python = build_python().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let py = venv(&python, &dir.path().join("venv"), &[]);
    // pip builds in an isolated environment with the maturin that
    // pyproject.toml asks for, as on a user's machine; the cargo build goes
    // to the tests' Python build folder so that it stays incremental.
    let started = Instant::now();
    run_ok(
        Command::new(&py)
            .args(["-m", "pip", "install", "-q", "--disable-pip-version-check"])
            .arg(root().join("bindings/python"))
            .env("CARGO_TARGET_DIR", python_target_dir()),
    );
    let built = started.elapsed();
    let script = format!(
        "import vp4d\n\
         w = vp4d.World.load({street:?})\n\
         p = vp4d.plan(w)\n\
         print(vp4d.__version__, w.info.drones, len(p.trajectories), p.trajectories[0].shape, p.summary.mean_view_reward > 0)\n",
        street = root().join("examples/scenes/street.glb").to_str().unwrap()
    );
    let out = run_ok(Command::new(&py).args(["-c", &script]).current_dir(dir.path()));
    assert_eq!(out.trim(), format!("{} 2 2 (21, 6) True", env!("CARGO_PKG_VERSION")), "{out}");
    eprintln!("pip install ./bindings/python: {built:.1?}");
}
