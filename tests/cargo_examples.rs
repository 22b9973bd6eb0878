//! The cargo examples (`examples/load.rs`, `query.rs`, `plan.rs`,
//! `evaluate.rs`, `smooth.rs`, `replan.rs`: what a host does with the
//! library, issue 28) build, run on the bundled split scenario, and print
//! what the library gives in this process for the same inputs: the world's
//! counts, pixels per actor, the plan's score, the score of given
//! trajectories, the smoothed sample counts, the replanner's next poses.
//!
//! The examples are run as the binaries cargo built beside this test
//! (`target/<profile>/examples/`). A plain `cargo test` builds them; a
//! filtered one (`cargo test --test cargo_examples`) does not, so the first
//! test to need them runs `cargo build --examples` once, with this test's
//! profile and features, into the same target folder (a no-op when they
//! are up to date; it also keeps stale binaries from being tested).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use vp4d::Scenario;
use vp4d::coverage::{Backend, CoverageEngine, CoverageOptions, Query};
use vp4d::flight::smooth::{DEFAULT_SAMPLE_RATE, SmoothSettings, smooth};
use vp4d::live::{ActorInput, Observation, OnlineSettings, Replanner};
use vp4d::plan::{Plan, PlanSettings, Trajectory};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn split() -> PathBuf {
    root().join("examples/scenarios/split.yaml")
}

/// `target/<profile>`: the test binary is in its `deps` folder.
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test binary path");
    exe.parent().and_then(Path::parent).expect("target/<profile>/deps/<test>").to_path_buf()
}

/// Builds the examples once per test process (see the module docs) and
/// returns their folder.
fn examples_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let profile_dir = profile_dir();
        let profile = match profile_dir.file_name().and_then(|n| n.to_str()) {
            Some("debug") => "dev".to_string(),
            Some(name) => name.to_string(),
            None => panic!("no profile folder above {}", profile_dir.display()),
        };
        let target = profile_dir.parent().expect("target folder");
        let mut cmd = Command::new(env!("CARGO"));
        cmd.args(["build", "--examples", "--profile", &profile]).current_dir(root()).env("CARGO_TARGET_DIR", target);
        // The features this test was built with, so that the build is the
        // one `cargo test` made (and a no-op after it).
        if !cfg!(feature = "cli") {
            cmd.arg("--no-default-features");
        }
        if cfg!(feature = "gpu") {
            cmd.args(["--features", "gpu"]);
        }
        let out = cmd.output().unwrap_or_else(|e| panic!("cannot run cargo ({}): {e}", env!("CARGO")));
        let dir = profile_dir.join("examples");
        assert!(
            out.status.success(),
            "`cargo build --examples --profile {profile}` failed; run the whole `cargo test`, which builds \
             the examples itself:\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        dir
    })
}

/// Runs example `name` with `args`.
fn run(name: &str, args: &[&Path]) -> Output {
    let exe = examples_dir().join(format!("{name}{}", std::env::consts::EXE_SUFFIX));
    assert!(
        exe.is_file(),
        "example binary {} is missing: run the whole `cargo test` (it builds the examples), \
         or `cargo build --examples` with the same profile",
        exe.display()
    );
    // From elsewhere than the crate root: the examples find their default
    // scenario through CARGO_MANIFEST_DIR.
    Command::new(&exe)
        .args(args)
        .current_dir(std::env::temp_dir())
        .env("VP4D_GPU", "off")
        .output()
        .unwrap_or_else(|e| panic!("{}: {e}", exe.display()))
}

/// The standard output of a successful run.
fn stdout(name: &str, args: &[&Path]) -> String {
    let out = run(name, args);
    let text = String::from_utf8(out.stdout).expect("UTF-8 output");
    assert!(
        out.status.success(),
        "example {name} failed ({}):\n{text}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    text
}

/// The text after `prefix` on the line that starts with it (after any
/// indentation), up to `end` (or the end of the line).
fn field<'a>(text: &'a str, prefix: &str, end: Option<&str>) -> &'a str {
    let line = text
        .lines()
        .map(str::trim_start)
        .find(|l| l.starts_with(prefix))
        .unwrap_or_else(|| panic!("no line starting with {prefix:?} in:\n{text}"));
    let rest = &line[prefix.len()..];
    end.and_then(|e| rest.find(e)).map_or(rest, |i| &rest[..i]).trim()
}

fn number<T: std::str::FromStr>(text: &str, prefix: &str, end: Option<&str>) -> T {
    let s = field(text, prefix, end);
    s.parse().unwrap_or_else(|_| panic!("{prefix:?} is followed by {s:?}, not a number"))
}

/// The examples' plan settings: the file's, at render scale 0.1 on the CPU.
fn settings(s: &Scenario) -> PlanSettings {
    let mut settings = vp4d::setup::plan_settings(s).unwrap();
    settings.coverage.render_scale = Some(0.1);
    settings.coverage.backend = Backend::Cpu;
    settings
}

fn plan(s: &Scenario) -> Plan {
    vp4d::plan::run(&s.world, &settings(s), &mut |_| true).unwrap().unwrap()
}

#[test]
fn load_prints_the_worlds_counts() {
    let tiny = root().join("examples/scenarios/tiny.json");
    for (path, args) in [(split(), vec![]), (tiny.clone(), vec![tiny.as_path()])] {
        let out = stdout("load", &args);
        let w = Scenario::load(&path).unwrap().world;
        assert_eq!(field(&out, "scenario:", Some(" (")), w.name(), "{out}");
        assert_eq!(number::<usize>(&out, "drones:", None), w.drones().len(), "{out}");
        assert_eq!(number::<usize>(&out, "actors:", None), w.actors().len(), "{out}");
        assert_eq!(number::<usize>(&out, "horizon:", Some(" steps")), w.time().horizon, "{out}");
        assert_eq!(number::<usize>(&out, "faces:", None), w.face_count(), "{out}");
        assert_eq!(out.lines().filter(|l| l.trim_start().starts_with("drone ")).count(), w.drones().len(), "{out}");
    }
}

#[test]
fn load_reports_a_bad_file_and_fails() {
    let missing = std::env::temp_dir().join("vp4d-no-such-scenario.yaml");
    let out = run("load", &[missing.as_path()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.starts_with("error: ") && err.contains("vp4d-no-such-scenario.yaml"), "{err}");
    assert!(out.stdout.is_empty(), "{}", String::from_utf8_lossy(&out.stdout));
}

#[test]
fn query_prints_the_librarys_pixel_counts() {
    let out = stdout("query", &[]);
    let w = Scenario::load(split()).unwrap().world;
    let options = CoverageOptions { render_scale: Some(0.1), backend: Backend::Cpu, ..Default::default() };
    let engine = CoverageEngine::new(&w, options).unwrap();
    let d0 = &w.drones()[0];
    let img = engine.query(&d0.camera, &d0.start, 0).unwrap();
    for (a, actor) in w.actors().iter().enumerate() {
        let shown: f64 = number(&out, &format!("actor {a} ({}):", actor.name()), Some(" pixels"));
        assert_eq!(shown, img.actor_pixels(a), "actor {a}:\n{out}");
    }
    let faces_seen = img.faces().filter(|f| f.pixels > 0.0).count();
    assert_eq!(out.lines().filter(|l| l.contains(" px/m2")).count(), faces_seen, "{out}");
    let queries: Vec<Query> = w.drones().iter().map(|d| Query { camera: d.camera, pose: d.start, t: 0 }).collect();
    let images = engine.query_many(&queries).unwrap();
    for (d, img) in images.iter().enumerate() {
        let shown: f64 = number(&out, &format!("drone {d}:"), Some(" pixels"));
        assert_eq!(shown, img.total_pixels(), "drone {d}:\n{out}");
    }
    // Something is in view: a renderer that sees nothing would pass the rest.
    assert!(images.iter().any(|i| i.total_pixels() > 0.0), "no drone sees an actor at its start:\n{out}");
}

#[test]
fn plan_prints_the_planners_score() {
    let out = stdout("plan", &[]);
    let s = Scenario::load(split()).unwrap();
    let p = plan(&s);
    let shown: f64 = number(&out, "mean view reward:", None);
    assert!(shown > 0.0, "{out}");
    assert_eq!(shown, p.evaluation.mean_view_reward, "{out}");
    assert!(out.contains(&format!("{} planner, {} drones", p.planner.name(), s.world.drones().len())), "{out}");
    let drones = out.lines().filter(|l| l.trim_start().starts_with("drone ")).count();
    assert_eq!(drones, s.world.drones().len(), "{out}");
}

#[test]
fn evaluate_scores_hovering_and_the_plan() {
    let out = stdout("evaluate", &[]);
    let s = Scenario::load(split()).unwrap();
    let w = &s.world;
    let p = plan(&s);
    let plan_score: f64 = number(&out, "plan: mean view reward", Some(" ("));
    assert_eq!(plan_score, p.evaluation.mean_view_reward, "{out}");
    let hover: Vec<Trajectory> = w
        .drones()
        .iter()
        .enumerate()
        .map(|(d, drone)| Trajectory {
            drone: d,
            camera: drone.camera,
            safety_radius: drone.safety_radius,
            poses: vec![drone.start; w.time().horizon],
            pitch: None,
            velocities: None,
        })
        .collect();
    let engine = CoverageEngine::new(w, settings(&s).coverage).unwrap();
    let hover_score: f64 = number(&out, "hover: mean view reward", Some(" ("));
    assert_eq!(hover_score, vp4d::plan::evaluate(w, &engine, &hover).unwrap().mean_view_reward, "{out}");
    assert!(out.contains("same as the planner's score: true"), "{out}");
}

#[test]
fn smooth_prints_the_librarys_sample_counts() {
    let out = stdout("smooth", &[]);
    let s = Scenario::load(split()).unwrap();
    let sm = smooth(&s.world, &plan(&s).trajectories, &SmoothSettings::default()).unwrap();
    assert_eq!(number::<usize>(&out, "smoothed", Some(" drones")), s.world.drones().len(), "{out}");
    assert!(out.contains("clear: true"), "{out}");
    for tr in &sm.trajectories {
        let shown: usize = number(&out, &format!("drone {}:", tr.drone), Some(" samples"));
        assert_eq!(shown, tr.sample_count(DEFAULT_SAMPLE_RATE).unwrap(), "drone {}:\n{out}", tr.drone);
        // At least one sample per plan step: the smoothing takes no less than the plan.
        assert!(shown as f64 >= sm.plan_duration() * DEFAULT_SAMPLE_RATE, "{out}");
    }
}

#[test]
fn replan_gives_one_next_pose_per_drone_and_tick() {
    let out = stdout("replan", &[]);
    let w = Scenario::load(split()).unwrap().world;
    // The example's loop: 4 ticks, horizon 5, no budget.
    let settings = OnlineSettings { horizon: 5, budget: None, ..OnlineSettings::new(&w) };
    let mut replanner = Replanner::new(&w, settings).unwrap();
    let mut drones: Vec<_> = w.drones().iter().map(|d| d.start).collect();
    let ticks = out.lines().filter(|l| l.starts_with("tick ")).count();
    assert_eq!(ticks, 4, "{out}");
    for k in 0..ticks {
        let obs = Observation {
            time: k as f64 * w.time().step,
            drones: drones.clone(),
            velocities: Vec::new(),
            actors: ActorInput::Observed(w.actors().iter().map(|a| a.pose(k)).collect()),
        };
        let next = replanner.tick(obs, None).unwrap().next.clone();
        let lines: Vec<&str> = out.lines().filter(|l| l.trim_start().starts_with(&format!("next {k} "))).collect();
        assert_eq!(lines.len(), w.drones().len(), "tick {k}: one pose per drone:\n{out}");
        assert_eq!(next.len(), w.drones().len());
        for (d, p) in next.iter().enumerate() {
            let shown: Vec<f64> = field(&out, &format!("next {k} {d}:"), None)
                .split_whitespace()
                .map(|v| v.parse().expect("a number"))
                .collect();
            assert_eq!(shown, [p.x, p.y, p.z, p.yaw], "tick {k}, drone {d}:\n{out}");
        }
        drones = next;
    }
}
