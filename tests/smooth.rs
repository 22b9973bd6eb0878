//! Smoothing (`flight::smooth`): limits on the sampled output, pass-through,
//! clearance checks and their fallback, on every bundled and corpus plan.

mod common;

use std::f64::consts::TAU;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use glam::DVec2;
use vp4d::coverage::CoverageEngine;
use vp4d::flight::smooth::{self, LimitOverrides, OnViolation, Sample, SmoothSettings, Smoothed, ViolationKind};
use vp4d::plan::{Plan, Trajectory};
use vp4d::world::{
    ActorShape, ActorSpec, BoxFaces, Camera, Drone, DronePose, HeightMap, MotionLimits, Pose2, TimeGrid,
    TrajectoryExtend, World,
};
use vp4d::{ErrorKind, Scenario};

const RATE: f64 = 20.0;

struct Planned {
    label: String,
    world: World,
    plan: Plan,
}

/// Every bundled scenario and corpus file, planned once for the whole
/// binary with the planner each file asks for.
fn plans() -> &'static [Planned] {
    static PLANS: OnceLock<Vec<Planned>> = OnceLock::new();
    PLANS.get_or_init(|| {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut files: Vec<(String, PathBuf)> = std::fs::read_dir(root.join("examples/scenarios"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "yaml" || e == "json" || e == "toml"))
            .map(|p| (format!("examples/{}", p.file_name().unwrap().to_string_lossy()), p))
            .collect();
        files.push(("street.glb".into(), root.join("examples/scenes/street.glb")));
        let corpus = common::corpus_dir();
        for e in common::EXPERIMENTS {
            for f in common::FILES {
                files.push((format!("{e}/{f}"), corpus.join(e).join(format!("{f}.yaml"))));
            }
        }
        files.sort();
        files
            .into_iter()
            .map(|(label, path)| {
                let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{label}: {e}"));
                let mut settings = vp4d::setup::plan_settings(&s).unwrap();
                // The smoothing reads the poses only: a coarse render plans as well for it.
                settings.coverage.render_scale = Some(0.05);
                let plan = vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap().unwrap();
                Planned { label, world: s.world, plan }
            })
            .collect()
    })
}

/// Limits the lattice's own moves fit: the longest hop and the largest turn
/// of the plan per step (for plans whose files state limits the reference
/// ignores, and for formation drones, which have none).
fn lattice_limits(world: &World, trs: &[Trajectory]) -> LimitOverrides {
    let step = world.time().step;
    let mut speed: f64 = 1e-3;
    let mut turn: f64 = 1e-3;
    for tr in trs {
        for w in tr.poses.windows(2) {
            speed = speed.max((w[1].x - w[0].x).hypot(w[1].y - w[0].y) / step);
            turn = turn.max(
                ((w[1].yaw - w[0].yaw + std::f64::consts::PI).rem_euclid(TAU) - std::f64::consts::PI).abs() / step,
            );
        }
    }
    LimitOverrides { max_speed: Some(speed), max_yaw_rate: Some(turn), max_acceleration: None }
}

fn flagged(limits: LimitOverrides) -> SmoothSettings {
    SmoothSettings { limits, on_violation: OnViolation::Flag, ..SmoothSettings::default() }
}

/// Speed, acceleration and yaw rate by finite differences of the samples
/// (uniform spacing only), against each trajectory's limits: up to the
/// rounding of the differences (1e-9 relative), since a dynamic plan flies
/// its primitives, which may touch a limit exactly (a smoothed hop plan
/// keeps 2 % below).
fn assert_within_limits(label: &str, sm: &Smoothed) {
    for (k, tr) in sm.trajectories.iter().enumerate() {
        let s: Vec<Sample> = tr.samples(RATE).unwrap();
        let h = 1.0 / RATE;
        let l = tr.limits;
        let l = vp4d::world::MotionLimits {
            max_speed: l.max_speed * (1.0 + 1e-9),
            max_yaw_rate: l.max_yaw_rate * (1.0 + 1e-9),
            max_acceleration: l.max_acceleration * (1.0 + 1e-9),
            ..l
        };
        let uniform = |i: usize| (s[i + 1].t - s[i].t - h).abs() < 1e-9;
        for i in 0..s.len() - 1 {
            if !uniform(i) {
                continue;
            }
            let v = s[i + 1].position().distance(s[i].position()) / h;
            assert!(v <= l.max_speed, "{label} drone {k} t = {:.2}: speed {v} > {}", s[i].t, l.max_speed);
            let w = (s[i + 1].yaw - s[i].yaw).abs() / h;
            assert!(w <= l.max_yaw_rate, "{label} drone {k} t = {:.2}: yaw rate {w} > {}", s[i].t, l.max_yaw_rate);
            if i > 0 && uniform(i - 1) {
                let a = (s[i + 1].position() - 2.0 * s[i].position() + s[i - 1].position()).length() / (h * h);
                assert!(
                    a <= l.max_acceleration,
                    "{label} drone {k} t = {:.2}: acceleration {a} > {}",
                    s[i].t,
                    l.max_acceleration
                );
            }
        }
    }
}

/// The smooth path passes through every step pose at its knot time.
fn assert_passes_through(label: &str, sm: &Smoothed, trs: &[Trajectory]) {
    for (tr, plan) in sm.trajectories.iter().zip(trs) {
        for (k, (&t, p)) in tr.knot_times().iter().zip(&plan.poses).enumerate() {
            let s = tr.sample(t);
            let d = s.position().distance(glam::DVec3::new(p.x, p.y, p.z));
            let dyaw = ((s.yaw - p.yaw + std::f64::consts::PI).rem_euclid(TAU) - std::f64::consts::PI).abs();
            assert!(
                d < 1e-9 && dyaw < 1e-9,
                "{label} drone {} step {k}: {d} m, {dyaw} rad from the step pose",
                tr.drone
            );
            let pitch = std::f64::consts::FRAC_PI_2 - plan.camera_at(k).tilt;
            assert!((s.pitch - pitch).abs() < 1e-9, "{label} step {k}: pitch {} vs {pitch}", s.pitch);
        }
    }
}

#[test]
fn limits_hold_and_steps_are_passed_on_every_bundled_and_corpus_plan() {
    if !common::have_corpus() {
        return;
    }
    let mut summary = Vec::new();
    let started = std::time::Instant::now();
    let plans = plans();
    println!("planned in {:.1} s", started.elapsed().as_secs_f64());
    for p in plans {
        let trs = &p.plan.trajectories;
        let own = (!p.world.drones().is_empty()).then(|| flagged(LimitOverrides::default()));
        for (which, settings) in [("own", own), ("lattice", Some(flagged(lattice_limits(&p.world, trs))))] {
            let Some(settings) = settings else { continue };
            let sm = smooth::smooth(&p.world, trs, &settings).unwrap_or_else(|e| panic!("{} ({which}): {e}", p.label));
            assert_within_limits(&p.label, &sm);
            assert_passes_through(&p.label, &sm, trs);
            summary.push(format!(
                "{:<24} {which:<8} retimed {:>3}/{:<3} max lag {:>7.2} s  duration {:>7.2} s (plan {:>6.2})  fallbacks {:>2}  violations {:>3}  {:.2} ms",
                p.label,
                sm.retimed_segments(),
                sm.knot_times.len() - 1,
                sm.max_lag(),
                sm.duration(),
                (sm.knot_times.len() - 1) as f64 * sm.step,
                sm.trajectories.iter().map(|t| t.fallback_segments.len()).sum::<usize>(),
                sm.violations.len(),
                sm.wall_seconds * 1e3
            ));
        }
    }
    println!("{}", summary.join("\n"));
}

/// A 10 x 10 m map of 1 m cells with boxes 8 m tall at `blocks`, one drone
/// of `radius` at (1.5, 4.5), an actor standing at (8.5, 8.5) or walking
/// `actor`, 8 steps of 1 s.
fn tiny(blocks: &[(usize, usize)], radius: f64, actor: Option<Vec<Pose2>>) -> World {
    let mut h = vec![0.0; 100];
    for &(i, j) in blocks {
        h[i * 10 + j] = 8.0;
    }
    let horizon = 8;
    World::builder(HeightMap::new(10, 10, 1.0, DVec2::ZERO, h).unwrap(), TimeGrid { horizon, step: 1.0 })
        .render_scale(0.05)
        .actor(ActorSpec {
            name: None,
            shape: ActorShape::Box { length: 0.5, width: 0.5, height: 1.8, faces: BoxFaces::Sides },
            trajectory: actor.unwrap_or_else(|| vec![Pose2::new(8.5, 8.5, 0.0); horizon]),
            extend: TrajectoryExtend::Exact,
            safety_radius: 0.2,
            placements: None,
        })
        .drone(Drone {
            name: "d".into(),
            start: DronePose::new(1.5, 4.5, 5.0, 0.0),
            camera: Camera::new(500.0, 640, 480, 1.2),
            limits: MotionLimits::new(2.0, 2.0),
            safety_radius: radius,
        })
        .build()
        .unwrap()
}

fn trajectory(world: &World, drone: usize, xy: &[(f64, f64)]) -> Trajectory {
    let d = &world.drones()[drone.min(world.drones().len() - 1)];
    Trajectory {
        drone,
        camera: d.camera,
        safety_radius: d.safety_radius,
        poses: xy.iter().map(|&(x, y)| DronePose::new(x, y, 5.0, 0.0)).collect(),
        pitch: None,
        velocities: None,
    }
}

/// A U-turn east along y = 4.5 and back west along y = 5.5, with its turn
/// 0.5 m short of a wall (cells x = 5, y = 4 and 5): the cell centres keep
/// the 0.45 m radius, the smooth curve overshoots the turn.
const U_TURN: [(f64, f64); 8] =
    [(1.5, 4.5), (2.5, 4.5), (3.5, 4.5), (4.5, 4.5), (4.5, 5.5), (3.5, 5.5), (2.5, 5.5), (1.5, 5.5)];

#[test]
fn a_curve_that_breaks_clearance_falls_back_to_the_straight_moves() {
    let open = tiny(&[], 0.45, None);
    let tr = [trajectory(&open, 0, &U_TURN)];
    // Without the wall the smooth turn overshoots past x = 4.55, into the
    // 0.45 m the wall at x = 5 needs.
    let free = smooth::smooth(&open, &tr, &SmoothSettings::default()).unwrap();
    let reach = free.trajectories[0].samples(RATE).unwrap().iter().map(|s| s.x).fold(f64::MIN, f64::max);
    assert!(reach > 4.55, "the open-world turn reaches x = {reach}");
    assert!(free.trajectories[0].fallback_segments.is_empty());

    let walled = tiny(&[(5, 4), (5, 5)], 0.45, None);
    let sm = smooth::smooth(&walled, &tr, &SmoothSettings::default()).unwrap();
    assert!(sm.is_clear());
    let fallback = &sm.trajectories[0].fallback_segments;
    assert!(fallback.contains(&3), "the turn's segment flies straight: {fallback:?}");
    // An independent check of the clearance: the wall's face is the plane
    // x = 5 over y in [4, 6]; every sample keeps 0.45 m from it.
    for s in sm.trajectories[0].samples(100.0).unwrap() {
        let dy = (4.0 - s.y).max(s.y - 6.0).max(0.0);
        let d = (5.0 - s.x).max(0.0).hypot(dy);
        assert!(d >= 0.45 - 1e-9, "t = {:.2}: {d} m from the wall", s.t);
    }
    assert_within_limits("u-turn", &sm);
    assert_passes_through("u-turn", &sm, &tr);
}

#[test]
fn a_move_through_a_wall_is_refused_or_flagged() {
    // Cells (4, 4) and (6, 4) are free, the box between them is not: a
    // two-cell hop through it cannot be flown clear, straight or smooth.
    let w = tiny(&[(5, 4)], 0.3, None);
    let xy = [(1.5, 4.5), (2.5, 4.5), (3.5, 4.5), (4.5, 4.5), (6.5, 4.5), (7.5, 4.5), (7.5, 4.5), (7.5, 4.5)];
    let tr = [trajectory(&w, 0, &xy)];
    let e = smooth::smooth(&w, &tr, &SmoothSettings::default()).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Infeasible, "{e}");
    assert!(e.to_string().contains("from the set"), "{e}");
    assert!(e.to_string().contains("--allow-unsafe"), "{e}");
    let sm = smooth::smooth(&w, &tr, &flagged(LimitOverrides::default())).unwrap();
    assert!(!sm.is_clear());
    assert!(sm.violations.iter().all(|v| v.kind == ViolationKind::Set && v.trajectory == 0));
    // Inside the box: the samples between x = 5 and 6 (negative distance).
    assert!(sm.violations.iter().any(|v| v.distance < 0.0 && (5.0..6.0).contains(&v.position.x)));
    assert!(sm.trajectories[0].fallback_segments.contains(&3));
}

#[test]
fn actors_are_checked_between_the_steps_and_drones_against_each_other() {
    // The actor walks west along y = 4.5 through the drone's eastward path:
    // at every step they are apart (the planner's rule), but they meet
    // between steps 3 and 4.
    let walk: Vec<Pose2> = (0..8).map(|t| Pose2::new(8.0 - t as f64, 4.5, std::f64::consts::PI)).collect();
    let w = tiny(&[], 0.1, Some(walk));
    let xy: Vec<(f64, f64)> = (0..8).map(|t| (1.5 + 0.75 * t as f64, 4.5)).collect();
    let tr = [trajectory(&w, 0, &xy)];
    let limits = LimitOverrides { max_speed: Some(10.0), max_acceleration: Some(100.0), max_yaw_rate: None };
    let sm = smooth::smooth(&w, &tr, &flagged(limits)).unwrap();
    let actor: Vec<_> = sm.violations.iter().filter(|v| v.kind == ViolationKind::Actor(0)).collect();
    assert!(!actor.is_empty(), "{:?}", sm.violations);
    assert!(actor.iter().all(|v| v.time > 3.0 && v.time < 5.0 && (v.required - 0.3).abs() < 1e-12), "{actor:?}");
    assert!(smooth::smooth(&w, &tr, &SmoothSettings { limits, ..Default::default() }).is_err());

    // Two drones swapping ends of a corridor meet half-way.
    let w = tiny(&[], 0.2, None);
    let a: Vec<(f64, f64)> = (0..8).map(|t| (1.5 + t as f64, 2.5)).collect();
    let b: Vec<(f64, f64)> = (0..8).map(|t| (8.5 - t as f64, 2.5)).collect();
    let mut tb = trajectory(&w, 0, &b);
    tb.drone = 1;
    let trs = [trajectory(&w, 0, &a), tb];
    let limits = LimitOverrides { max_speed: Some(10.0), max_acceleration: Some(100.0), max_yaw_rate: Some(10.0) };
    let sm = smooth::smooth(&w, &trs, &flagged(limits)).unwrap();
    assert!(sm.violations.iter().any(|v| v.kind == ViolationKind::Drone(1) && v.trajectory == 0 && v.distance < 0.4));
}

#[test]
fn limits_that_never_bind_keep_the_plan_timing_and_its_score() {
    if !common::have_corpus() {
        return;
    }
    // With limits far beyond what the plan needs, nothing is re-timed: the
    // knots are the step times, so the poses at the step times are the
    // plan's and score exactly like it.
    let p = plans().iter().find(|p| p.label == "split/seq").unwrap();
    let big = LimitOverrides { max_speed: Some(1e6), max_acceleration: Some(1e9), max_yaw_rate: Some(1e6) };
    let sm =
        smooth::smooth(&p.world, &p.plan.trajectories, &SmoothSettings { limits: big, ..Default::default() }).unwrap();
    assert_eq!(sm.retimed_segments(), 0);
    assert!(sm.max_lag() < 1e-9, "{}", sm.max_lag());
    let engine = CoverageEngine::new(&p.world, Default::default()).unwrap();
    let lattice = vp4d::plan::evaluate(&p.world, &engine, &p.plan.trajectories).unwrap();
    let smoothed = vp4d::plan::evaluate(&p.world, &engine, &sm.step_trajectories()).unwrap();
    for (a, b) in lattice.view_reward_per_step.iter().zip(&smoothed.view_reward_per_step) {
        assert!((a - b).abs() <= 1e-9 * a.abs().max(1.0), "{a} vs {b}");
    }
    // The drones' own limits (0.8 m/s against the corpus's 3.3 m/s hops)
    // stretch every segment and cost reward.
    let own = smooth::smooth(&p.world, &p.plan.trajectories, &flagged(LimitOverrides::default())).unwrap();
    assert_eq!(own.retimed_segments(), own.knot_times.len() - 1);
    assert!(own.max_lag() > 10.0);
}

#[test]
fn bad_settings_and_missing_limits_are_named() {
    let w = tiny(&[], 0.0, None);
    let tr = [trajectory(&w, 0, &U_TURN)];
    let bad = |settings: SmoothSettings, field: &str| {
        let e = smooth::smooth(&w, &tr, &settings).unwrap_err();
        assert!(e.to_string().contains(field), "{e}");
    };
    bad(SmoothSettings { check_interval: f64::NAN, ..Default::default() }, "check_interval");
    bad(SmoothSettings { check_interval: 0.0, ..Default::default() }, "check_interval");
    let neg = LimitOverrides { max_speed: Some(-1.0), ..Default::default() };
    bad(SmoothSettings { limits: neg, ..Default::default() }, "limits.max_speed");
    // A drone the world does not have (a formation's) needs its limits given.
    let mut other = trajectory(&w, 0, &U_TURN);
    other.drone = 3;
    let e = smooth::smooth(&w, &[other], &SmoothSettings::default()).unwrap_err();
    assert!(e.to_string().contains("max_speed") && e.to_string().contains("drone 3"), "{e}");
    let short = trajectory(&w, 0, &U_TURN[..5]);
    let e = smooth::smooth(&w, &[short], &SmoothSettings::default()).unwrap_err();
    assert!(e.to_string().contains("trajectories[0].poses"), "{e}");
    bad(SmoothSettings { check_interval: 2.0, ..Default::default() }, "check_interval");
    // Limits so small that meeting them would take ages are refused, not
    // sampled (nor left to overflow into NaN).
    let crawl = LimitOverrides { max_acceleration: Some(1e-200), ..Default::default() };
    let e = smooth::smooth(&w, &tr, &SmoothSettings { limits: crawl, ..Default::default() }).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Infeasible, "{e}");
    assert!(e.to_string().contains("limits"), "{e}");
    // More samples than the cap are refused before any is made.
    let sm = smooth::smooth(&w, &tr, &SmoothSettings::default()).unwrap();
    let e = sm.trajectories[0].samples(1e12).unwrap_err();
    assert!(e.to_string().contains("rate") && e.to_string().contains("samples"), "{e}");
    assert!(sm.trajectories[0].samples(f64::NAN).is_err());
    // The finest interval allowed is checked in full (80,000 samples, under the cap).
    let e = smooth::smooth(&w, &tr, &SmoothSettings { check_interval: 1e-4, ..Default::default() });
    assert!(e.is_ok(), "8 s at 1e-4 s is 80,000 samples: {e:?}");
}
