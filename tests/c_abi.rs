//! The C harness (tests/c/harness.c) against the checked-in header, linked
//! statically and dynamically, under valgrind when it is installed (CI
//! installs it); its plan must equal the Rust plan of the same scenario.

mod common;

use std::path::Path;
use std::process::Command;

fn compile(out: &Path, link: &[&str]) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut cmd = Command::new("cc");
    cmd.args(["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-O1", "-g", "-pthread"])
        .arg("-I")
        .arg(root.join("include"))
        .arg(root.join("tests/c/harness.c"))
        .arg("-o")
        .arg(out)
        .args(link)
        .args(["-lm", "-ldl", "-lpthread"]);
    let status = cmd.status().expect("cc runs");
    assert!(status.success(), "compiling the C harness failed: {cmd:?}");
}

fn run(cmd: &mut Command) -> String {
    let out = cmd.output().expect("the harness runs");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{cmd:?} failed:\n{stdout}\n{stderr}");
    assert!(stdout.contains("all C ABI checks passed"), "{stdout}\n{stderr}");
    stdout
}

/// The harness's plan output, as the Rust API computes it.
fn rust_plan_lines(scenario: &Path) -> String {
    use vp4d::plan::PlannerKind;
    let s = vp4d::Scenario::load(scenario).unwrap();
    let mut settings = vp4d::setup::plan_settings(&s).unwrap();
    settings.planner = PlannerKind::Sequential;
    let p = vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap().unwrap();
    let mut out = String::new();
    for (t, r) in p.evaluation.view_reward_per_step.iter().enumerate() {
        out += &format!("reward {t} {}\n", c_float(*r));
    }
    for tr in &p.trajectories {
        for (t, q) in tr.poses.iter().enumerate() {
            out += &format!(
                "pose {} {t} {} {} {} {}\n",
                tr.drone,
                c_float(q.x),
                c_float(q.y),
                c_float(q.z),
                c_float(q.yaw)
            );
        }
    }
    out
}

/// What the harness should expect of the GPU backend (what the Rust API
/// does), and the counts it should print: the same queries through Rust.
fn rust_gpu_lines(scenario: &Path) -> (&'static str, String) {
    use vp4d::coverage::{Backend, CoverageEngine, CoverageOptions};
    let w = vp4d::Scenario::load(scenario).unwrap().world;
    let engine = match CoverageEngine::new(&w, CoverageOptions { backend: Backend::Gpu, ..Default::default() }) {
        Ok(e) => e,
        Err(e) => {
            assert_eq!(e.kind(), vp4d::ErrorKind::Unsupported, "{e}");
            return ("unsupported", String::new());
        }
    };
    let pose = vp4d::world::DronePose::new(15.5, 1.5, 5.0, std::f64::consts::FRAC_PI_2);
    let mut out = String::new();
    for t in 0..3 {
        let img = engine.query(&w.drones()[0].camera, &pose, t).unwrap();
        for f in img.faces().filter(|f| f.pixels > 0.0) {
            out += &format!("gpu {t} {} {} {}\n", f.actor, f.face, c_float(f.pixels));
        }
    }
    ("ok", out)
}

/// C's `%.17g`, which round-trips a double: compare the values, not the text.
fn c_float(v: f64) -> String {
    format!("{v:e}")
}

fn normalise(text: &str) -> String {
    text.lines()
        .map(|l| {
            l.split(' ')
                .map(|w| w.parse::<f64>().map(c_float).unwrap_or_else(|_| w.to_string()))
                .collect::<Vec<_>>()
                .join(" ")
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

#[test]
fn the_c_harness_passes_linked_both_ways_and_matches_rust() {
    let libs = common::lib_dir();
    let dir = tempfile::tempdir().unwrap();
    let scenario = common::corpus_dir().join("split/seq.yaml");
    let expected = normalise(&rust_plan_lines(&scenario));
    let (stat, dynamic) = (dir.path().join("harness_static"), dir.path().join("harness_dynamic"));
    compile(&stat, &[libs.join("libvp4d.a").to_str().unwrap()]);
    let rpath = format!("-Wl,-rpath,{}", libs.display());
    compile(&dynamic, &["-L", libs.to_str().unwrap(), "-lvp4d", &rpath]);
    let (gpu_mode, gpu_expected) = rust_gpu_lines(&scenario);
    for exe in [&stat, &dynamic] {
        let out = dir.path().join("plan.txt");
        let stdout = run(Command::new(exe)
            .env("LD_LIBRARY_PATH", &libs)
            .env("VP4D_HARNESS_GPU", gpu_mode)
            .arg(&scenario)
            .arg(&out));
        let got = normalise(&std::fs::read_to_string(&out).unwrap());
        assert!(got == expected, "{}: the C plan differs from the Rust plan", exe.display());
        let gpu_got: String = stdout.lines().filter(|l| l.starts_with("gpu ")).map(|l| format!("{l}\n")).collect();
        assert_eq!(normalise(&gpu_got), normalise(&gpu_expected), "{}: C GPU counts differ from Rust's", exe.display());
    }
    // Memory errors and leaks: valgrind, when present (CI installs it).
    if Command::new("valgrind").arg("--version").output().is_ok_and(|o| o.status.success()) {
        let out = dir.path().join("plan-valgrind.txt");
        // Off the GPU: loading a Vulkan driver under valgrind reports the
        // driver's and the loader's own errors.
        run(Command::new("valgrind")
            .env("LD_LIBRARY_PATH", &libs)
            .env("VP4D_GPU", "off")
            .args(["--error-exitcode=1", "--leak-check=full", "--errors-for-leak-kinds=definite", "--quiet"])
            .arg(&dynamic)
            .arg(&scenario)
            .arg(&out));
    } else {
        assert!(std::env::var_os("CI").is_none(), "CI must run the harness under valgrind");
    }
}
