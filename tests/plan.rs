//! The objective and the planners: submodularity, the single-drone optimum
//! against brute force, the myopic baseline against a brute-force one-step
//! look-ahead, constraints, determinism, formation, evaluation, cancelling,
//! worlds without drones.

mod common;

use std::sync::Arc;

use glam::DVec2;
use proptest::prelude::*;
use vp4d::coverage::{CoverageEngine, CoverageImage, CoverageOptions, FaceLayout};
use vp4d::objective::{Bonuses, CoverageLedger};
use vp4d::plan::drone::{self, Context};
use vp4d::plan::{Action, Lattice, PlanSettings, PlannerKind, State, ViewCache};
use vp4d::world::{
    ActorShape, ActorSpec, BoxFaces, HeightMap, LatticeSpec, MotionLimits, MotionModel, Pose2, StartHeading, TimeGrid,
    TrajectoryExtend, World,
};
use vp4d::world::{Camera, Drone, DronePose};

/// Face areas (m²) and full-resolution pixels per render pixel of the
/// synthetic views: not 1, so that the ledger has to use both.
const AREAS: [f64; 6] = [0.5, 1.0, 2.0, 0.25, 3.0, 1.5];
const WEIGHT: f64 = 4.0;

fn image(counts: &[u32]) -> CoverageImage {
    let l = Arc::new(FaceLayout { offsets: vec![0, AREAS.len()], areas: AREAS.to_vec() });
    CoverageImage::from_counts(counts.to_vec(), WEIGHT, l).unwrap()
}

/// The view reward of a set of views straight from its definition (eq.
/// 3.2), computed here and not by the ledger: per face, the square root of
/// the summed PPA (pixels x weight / area), summed over the faces.
fn oracle(views: &[&[u32]]) -> f64 {
    (0..AREAS.len()).map(|f| views.iter().map(|v| v[f] as f64 * WEIGHT / AREAS[f]).sum::<f64>().sqrt()).sum()
}

fn ledger_of(views: &[&[u32]]) -> CoverageLedger {
    let mut ledger = CoverageLedger::new(1, AREAS.len());
    for v in views {
        ledger.add(0, &image(v));
    }
    ledger
}

proptest! {
    /// R(A) <= R(B) for A within B, and the gain of C shrinks as the set
    /// grows, on the definition; the ledger's rewards and gains are the
    /// definition's (so they have both properties).
    #[test]
    fn view_reward_is_monotone_and_submodular(views in prop::collection::vec(prop::collection::vec(0u32..500, 6), 1..6), c in prop::collection::vec(0u32..500, 6), split in 0usize..6) {
        let b: Vec<&[u32]> = views.iter().map(Vec::as_slice).collect();
        let a: Vec<&[u32]> = b[..split.min(b.len())].to_vec();
        let with = |s: &[&[u32]]| { let mut s = s.to_vec(); s.push(&c); oracle(&s) };
        let (ra, rb) = (oracle(&a), oracle(&b));
        prop_assert!(ra <= rb + 1e-9, "monotone: {ra} > {rb}");
        prop_assert!(with(&a) - ra >= with(&b) - rb - 1e-9, "submodular");
        // The ledger against the definition: rewards, exact gains, removal.
        let tol = 1e-9 * rb.max(1.0);
        let (la, mut lb) = (ledger_of(&a), ledger_of(&b));
        prop_assert!((la.view_reward(0) - ra).abs() < tol, "ledger {} vs {ra}", la.view_reward(0));
        prop_assert!((lb.view_reward(0) - rb).abs() < tol, "ledger {} vs {rb}", lb.view_reward(0));
        let img = image(&c);
        prop_assert!((la.gain(0, &img) - (with(&a) - ra)).abs() < tol);
        prop_assert!((lb.gain(0, &img) - (with(&b) - rb)).abs() < tol);
        for (f, &area) in AREAS.iter().enumerate() {
            let summed: f64 = b.iter().map(|v| v[f] as f64 * WEIGHT / area).sum();
            prop_assert!((lb.ppa(0, f) - summed).abs() < 1e-9 * summed.max(1.0));
        }
        lb.remove(0, &image(b[0]));
        prop_assert!((lb.view_reward(0) - oracle(&b[1..])).abs() < 1e-6);
    }
}

#[test]
fn the_oracle_is_the_definition() {
    // Two views of face 0 (area 0.5) with 2 and 7 render pixels at weight 4:
    // PPA 16 + 56 = 72; one of face 4 (area 3) with 12: PPA 16.
    let (v1, v2) = ([2, 0, 0, 0, 12, 0], [7, 0, 0, 0, 0, 0]);
    assert!((oracle(&[&v1, &v2]) - (72f64.sqrt() + 4.0)).abs() < 1e-12);
    assert!((ledger_of(&[&v1, &v2]).view_reward(0) - (72f64.sqrt() + 4.0)).abs() < 1e-12);
}

/// A tiny world: 5 x 5 cells, a wall, one actor walking, one drone.
fn tiny(horizon: usize) -> World {
    tiny_with(horizon, &[(DronePose::new(0.5, 0.5, 5.0, 0.0), 1.2)])
}

/// The tiny world with drones at these starts, with these camera tilts.
fn tiny_with(horizon: usize, drones: &[(DronePose, f64)]) -> World {
    let mut h = vec![0.0; 25];
    h[2 * 5 + 1] = 6.0;
    h[2 * 5 + 2] = 6.0;
    let map = HeightMap::new(5, 5, 1.0, DVec2::ZERO, h).unwrap();
    let builder = World::builder(map, TimeGrid { horizon, step: 1.0 })
        .lattice(LatticeSpec {
            headings: 4,
            heading_zero_yaw: 0.0,
            start_heading: StartHeading::Nearest,
            motion: MotionModel::OneCell,
        })
        .render_scale(0.05)
        .actor(ActorSpec {
            name: None,
            shape: ActorShape::Box { length: 0.5, width: 0.6, height: 1.8, faces: BoxFaces::Sides },
            trajectory: (0..horizon).map(|t| Pose2::new(3.5, 0.6 + 0.9 * t as f64, 1.57)).collect(),
            extend: TrajectoryExtend::Exact,
            safety_radius: 0.0,
            placements: None,
        });
    drones
        .iter()
        .fold(builder, |b, &(start, tilt)| {
            b.drone(Drone {
                name: String::new(),
                start,
                camera: Camera::new(500.0, 640, 480, tilt),
                limits: MotionLimits::new(1.5, 1.6),
                safety_radius: 0.0,
            })
        })
        .build()
        .unwrap()
}

#[test]
fn value_iteration_finds_the_brute_force_optimum() {
    for horizon in [3, 4] {
        let w = tiny(horizon);
        let engine = CoverageEngine::new(&w, CoverageOptions::default()).unwrap();
        let cache = ViewCache::new(&w, &engine);
        let ledger = CoverageLedger::new(horizon, w.face_count());
        for bonuses in [
            Bonuses::NONE,
            Bonuses::for_world(&w),
            Bonuses { stay: 50.0, keep_heading: 20.0, stationary: 5.0, rule: vp4d::objective::BonusRule::Intended },
        ] {
            let ctx = Context { world: &w, cache: &cache, ledger: &ledger, occupancy: None, bonuses };
            let vi = drone::value_iteration(&ctx, 0).unwrap();
            // Enumerate every action sequence.
            let lattice = Lattice::new(&w, 0);
            let actions: Vec<Action> = lattice.actions().to_vec();
            let mut best = f64::NEG_INFINITY;
            let mut stack: Vec<(State, f64)> =
                vec![(lattice.start(), ledger.gain(0, &cache.get(0, lattice.start()).unwrap()))];
            while let Some((s, v)) = stack.pop() {
                if s.t as usize == horizon - 1 {
                    best = best.max(v);
                    continue;
                }
                for &a in &actions {
                    if let Some(n) = lattice.apply(s, a) {
                        stack.push((n, v + bonuses.of(a) + ledger.gain(n.t as usize, &cache.get(0, n).unwrap())));
                    }
                }
            }
            assert!(
                (vi.value - best).abs() < 1e-9 * best.abs().max(1.0),
                "horizon {horizon}: VI {} vs brute force {best}",
                vi.value
            );
            assert!(vi.gain > 0.0);
            assert_eq!(vi.states.len(), horizon);
        }
    }
}

/// The myopic baseline by brute force: drones in order, each at every step
/// trying every action (standing still first, then the lattice's order; the
/// first best wins) for the one with the largest next-step gain plus bonus,
/// never onto another planned drone's cell or across its move.
fn brute_force_myopic(w: &World, cache: &ViewCache, bonuses: Bonuses) -> (Vec<Vec<State>>, f64) {
    let horizon = w.time().horizon;
    let mut ledger = CoverageLedger::new(horizon, w.face_count());
    let mut plans: Vec<Vec<State>> = Vec::new();
    for d in 0..w.drones().len() {
        let lattice = Lattice::new(w, d);
        let mut actions = lattice.actions().to_vec();
        actions.sort_by_key(|&a| (a != Action::STAY, a));
        let cell = |s: State| (s.i, s.j);
        let mut path = vec![lattice.start()];
        for t in 0..horizon - 1 {
            let s = path[t];
            let mut best: Option<(f64, State)> = None;
            for &a in &actions {
                let Some(n) = lattice.apply(s, a) else { continue };
                let meets =
                    |p: &Vec<State>| cell(p[t + 1]) == cell(n) || (cell(p[t]) == cell(n) && cell(p[t + 1]) == cell(s));
                if plans.iter().any(meets) {
                    continue;
                }
                let v = ledger.gain(t + 1, &cache.get(d, n).unwrap()) + bonuses.of(a);
                if best.is_none_or(|(b, _)| v > b) {
                    best = Some((v, n));
                }
            }
            path.push(best.expect("the tiny world has no dead ends").1);
        }
        for (t, &s) in path.iter().enumerate() {
            ledger.add(t, &cache.get(d, s).unwrap());
        }
        plans.push(path);
    }
    let mean = (0..horizon).map(|t| ledger.view_reward(t)).sum::<f64>() / horizon as f64;
    (plans, mean)
}

#[test]
fn myopic_planning_is_the_brute_force_one_step_look_ahead() {
    // Two drones a cell apart (they compete for cells), the actor walking
    // past the wall; bonuses that decide some steps, and none.
    let starts = [(DronePose::new(0.5, 0.5, 5.0, 0.0), 1.2), (DronePose::new(1.5, 0.5, 5.0, 1.5), 1.0)];
    for horizon in [4, 5] {
        let w = tiny_with(horizon, &starts);
        let engine = CoverageEngine::new(&w, CoverageOptions::default()).unwrap();
        let cache = ViewCache::new(&w, &engine);
        for bonuses in [
            Bonuses::for_world(&w),
            Bonuses::NONE,
            Bonuses { stay: 30.0, keep_heading: 10.0, stationary: 5.0, rule: vp4d::objective::BonusRule::Intended },
        ] {
            let (expected, mean) = brute_force_myopic(&w, &cache, bonuses);
            let mut settings = PlanSettings::new(&w, PlannerKind::Myopic);
            settings.bonuses = bonuses;
            let p = vp4d::plan::run(&w, &settings, &mut |_| true).unwrap().unwrap();
            assert_eq!(p.planner, PlannerKind::Myopic);
            assert_eq!(p.states.as_ref(), Some(&expected), "horizon {horizon}, {bonuses:?}");
            assert!((p.evaluation.mean_view_reward - mean).abs() < 1e-9 * mean.max(1.0));
            assert_eq!(p.evaluation.collisions, 0);
        }
        // One drone: value iteration's optimum is never below the myopic
        // plan's value (both with bonuses, against the same ledger).
        let ledger = CoverageLedger::new(horizon, w.face_count());
        let ctx =
            Context { world: &w, cache: &cache, ledger: &ledger, occupancy: None, bonuses: Bonuses::for_world(&w) };
        let (vi, my) = (drone::value_iteration(&ctx, 0).unwrap(), drone::myopic(&ctx, 0).unwrap());
        assert!(vi.value >= my.value - 1e-9, "VI {} < myopic {}", vi.value, my.value);
        assert_eq!(my.states, brute_force_myopic(&tiny_with(horizon, &starts[..1]), &cache, ctx.bonuses).0[0]);
    }
}

#[test]
fn myopic_planning_steers_clear_of_dead_ends() {
    // The actor jumps onto the drone's corner at step 2, its 1.5 m safety
    // radius closing the 2 x 2 cells there. A huge bonus for standing still
    // makes staying the best next step at step 1, and from there every
    // step-2 state is closed: greedy without looking ahead would be stuck.
    // The myopic planner looks ahead for feasibility only and moves out.
    let horizon = 4;
    let map = HeightMap::new(5, 5, 1.0, DVec2::ZERO, vec![0.0; 25]).unwrap();
    let w = World::builder(map, TimeGrid { horizon, step: 1.0 })
        .lattice(LatticeSpec {
            headings: 4,
            heading_zero_yaw: 0.0,
            start_heading: StartHeading::Nearest,
            motion: MotionModel::OneCell,
        })
        .render_scale(0.05)
        .actor(ActorSpec {
            name: None,
            shape: ActorShape::Box { length: 0.5, width: 0.6, height: 1.8, faces: BoxFaces::Sides },
            trajectory: [(4.5, 4.5), (4.5, 4.5), (0.5, 0.5), (0.5, 0.5)].map(|(x, y)| Pose2::new(x, y, 0.0)).to_vec(),
            extend: TrajectoryExtend::Exact,
            safety_radius: 1.5,
            placements: None,
        })
        .drone(Drone {
            name: String::new(),
            start: DronePose::new(0.5, 0.5, 5.0, std::f64::consts::FRAC_PI_4),
            camera: Camera::new(500.0, 640, 480, 1.2),
            limits: MotionLimits::new(1.5, 1.6),
            safety_radius: 0.0,
        })
        .build()
        .unwrap();
    let free = vp4d::plan::FreeSpace::new(&w, 0);
    let lattice = Lattice::new(&w, 0);
    let stayed = lattice.apply(lattice.start(), Action::STAY).unwrap();
    assert!(free.allows(stayed));
    let out =
        |s: State| lattice.actions().iter().filter_map(|&a| lattice.apply(s, a)).filter(|&n| free.allows(n)).count();
    assert_eq!(out(stayed), 0, "standing still at step 1 leads into a dead end");
    let mut settings = PlanSettings::new(&w, PlannerKind::Myopic);
    settings.bonuses =
        Bonuses { stay: 1e6, keep_heading: 1e6, stationary: 1e6, rule: vp4d::objective::BonusRule::Intended };
    let p = vp4d::plan::run(&w, &settings, &mut |_| true).unwrap().unwrap();
    let states = &p.states.unwrap()[0];
    assert_eq!(states.len(), horizon);
    assert_ne!(states[1], stayed, "{states:?}");
    assert!(states[1..].iter().all(|&s| free.allows(s)), "{states:?}");
    // Once out, it stands still (the bonus) as long as the cell stays free.
    assert_eq!((states[2].i, states[2].j, states[2].k), (states[3].i, states[3].j, states[3].k));
}

#[test]
fn myopic_planning_scores_at_most_sequential_on_the_corpus() {
    if !common::have_corpus() {
        return;
    }
    // Value iteration is optimal per drone; greedy in time is not.
    let s = corpus("split", "seq");
    let seq = run(&s, PlannerKind::Sequential, None);
    let my = run(&s, PlannerKind::Myopic, None);
    assert_eq!(my.planner, PlannerKind::Myopic);
    assert_eq!(my.trajectories.len(), 4);
    assert_eq!(my.evaluation.collisions, 0);
    let (m, q) = (my.evaluation.mean_view_reward, seq.evaluation.mean_view_reward);
    assert!(m <= q, "myopic {m} > sequential {q}");
    assert!(m > 0.5 * q, "myopic {m} vs sequential {q}: it still films the actors");
    // It renders only the next step's candidates, not every reachable state.
    assert!(my.views_rendered * 5 < seq.views_rendered, "{} vs {} views", my.views_rendered, seq.views_rendered);
    // Every move is one the motion model allows, with no two drones in one cell.
    let states = my.states.as_ref().unwrap();
    for (d, path) in states.iter().enumerate() {
        let l = Lattice::new(&s.world, d);
        assert_eq!(path[0], l.start());
        for w in path.windows(2) {
            assert!(l.actions().iter().any(|&a| l.apply(w[0], a) == Some(w[1])), "drone {d} jumps");
        }
    }
    for t in 0..s.world.time().horizon {
        for (i, p) in states.iter().enumerate() {
            for q in &states[i + 1..] {
                assert!((p[t].i, p[t].j) != (q[t].i, q[t].j), "same cell at t={t}");
            }
        }
    }
}

#[test]
fn scenario_files_ask_for_myopic_and_optimal_is_an_error() {
    if !common::have_corpus() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let method = |m: &'static str| move |t: &str| t.replacen("method: sequential", &format!("method: {m}"), 1);
    let myopic = common::corpus_variant(dir.path(), "split", "seq", "myopic.yaml", method("myopic"));
    let s = vp4d::Scenario::load(&myopic).unwrap();
    assert_eq!(vp4d::setup::planner_kind(&s).unwrap(), PlannerKind::Myopic);
    assert_eq!(vp4d::setup::plan_settings(&s).unwrap().planner, PlannerKind::Myopic);
    let optimal = common::corpus_variant(dir.path(), "split", "seq", "optimal.yaml", method("optimal"));
    let s = vp4d::Scenario::load(&optimal).unwrap();
    let e = vp4d::setup::plan_settings(&s).unwrap_err();
    assert_eq!(e.kind(), vp4d::ErrorKind::Unsupported);
    assert_eq!((e.field(), e.value()), ("planner.method", Some("optimal")));
    assert!(e.to_string().starts_with("planner.method = optimal: "), "{e}");
    // Another planner may still be asked for explicitly.
    assert_eq!(vp4d::setup::plan_settings_with(&s, PlannerKind::Sequential).planner, PlannerKind::Sequential);
    // Myopic planning always keeps drones apart.
    let loose = common::corpus_variant(dir.path(), "split", "nocol", "loose.yaml", method("myopic"));
    let e = vp4d::setup::plan_settings(&vp4d::Scenario::load(&loose).unwrap()).unwrap_err();
    assert_eq!(e.kind(), vp4d::ErrorKind::Unsupported);
    assert_eq!(e.field(), "planner.inter_robot_constraints", "{e}");
    // Every planner has a name the CLI and JSON read back.
    for k in PlannerKind::ALL {
        assert_eq!(PlannerKind::from_name(k.name()), Some(k));
        assert!(PlannerKind::EXPECTED.contains(k.name()), "{}", k.name());
    }
}

fn corpus(exp: &str, file: &str) -> vp4d::Scenario {
    vp4d::Scenario::load(common::corpus_dir().join(exp).join(format!("{file}.yaml"))).unwrap()
}

fn run(s: &vp4d::Scenario, kind: PlannerKind, threads: Option<usize>) -> vp4d::plan::Plan {
    let mut settings = vp4d::setup::plan_settings(s).unwrap();
    settings.planner = kind;
    settings.coverage.threads = threads;
    vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap().unwrap()
}

#[test]
fn constrained_plans_never_share_cells_and_plans_are_deterministic() {
    if !common::have_corpus() {
        return;
    }
    for exp in ["split", "corridor"] {
        let s = corpus(exp, "seq");
        let a = run(&s, PlannerKind::Sequential, Some(1));
        let b = run(&s, PlannerKind::Sequential, None);
        assert_eq!(a.trajectories, b.trajectories, "{exp}: the same plan with 1 and all threads");
        assert_eq!(a.evaluation, b.evaluation);
        assert_eq!(a.evaluation.collisions, 0, "{exp}");
        let states = a.states.as_ref().unwrap();
        for t in 0..s.world.time().horizon {
            for (i, p) in states.iter().enumerate() {
                for q in &states[i + 1..] {
                    assert!((p[t].i, p[t].j) != (q[t].i, q[t].j), "{exp}: same cell at t={t}");
                }
            }
        }
        // Every move is one the motion model allows, into free cells.
        for (d, path) in states.iter().enumerate() {
            let l = Lattice::new(&s.world, d);
            assert_eq!(path[0], l.start());
            for w in path.windows(2) {
                assert!(l.actions().iter().any(|&a| l.apply(w[0], a) == Some(w[1])), "{exp}: drone {d} jumps");
            }
        }
        // The reported reward is the evaluation of the trajectories.
        let engine = CoverageEngine::new(&s.world, CoverageOptions::default()).unwrap();
        assert_eq!(vp4d::plan::evaluate(&s.world, &engine, &a.trajectories).unwrap(), a.evaluation);
        assert!(a.evaluation.mean_view_reward_per_drone > 500.0);
    }
}

#[test]
fn unconstrained_planning_counts_its_collisions() {
    if !common::have_corpus() {
        return;
    }
    // Corridor at its YAML starts: both drones want the gap.
    let s = corpus("corridor", "nocol");
    let free = run(&s, PlannerKind::SequentialUnconstrained, None);
    let constrained = run(&s, PlannerKind::Sequential, None);
    assert!(free.evaluation.mean_view_reward >= constrained.evaluation.mean_view_reward - 1e-9);
    assert_eq!(constrained.evaluation.collisions, 0);
    // Round robin never loses reward against a single pass (each re-plan is optimal given the others).
    let mut settings = vp4d::setup::plan_settings(&corpus("split", "rr")).unwrap();
    assert_eq!(settings.iterations, 5);
    settings.planner = PlannerKind::SequentialUnconstrained;
    let s = corpus("split", "rr");
    let rr = vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap().unwrap();
    settings.iterations = 1;
    let once = vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap().unwrap();
    assert!(rr.evaluation.mean_view_reward >= once.evaluation.mean_view_reward * 0.999);
}

#[test]
fn formation_places_drones_around_each_actor() {
    if !common::have_corpus() {
        return;
    }
    let s = corpus("forest", "form");
    let p = run(&s, PlannerKind::Formation, None);
    // One drone per actor in Forest: three, one more than the sequential planner gets.
    assert_eq!(p.trajectories.len(), 3);
    for (d, tr) in p.trajectories.iter().enumerate() {
        for (t, pose) in tr.poses.iter().enumerate() {
            let a = s.world.actors()[d].pose(t);
            assert!(((pose.x - a.x).hypot(pose.y - a.y) - 4.0).abs() < 1e-9, "radius 4");
            assert_eq!(pose.z, 5.0);
            // Looking at the actor.
            let dir = (a.y - pose.y).atan2(a.x - pose.x);
            assert!((dir - pose.yaw).abs() < 1e-9);
        }
    }
    let split = run(&corpus("split", "form"), PlannerKind::Formation, None);
    assert_eq!(split.trajectories.len(), 4);
    // Two per actor, a quarter turn apart.
    let (a, b) = (&split.trajectories[0].poses[0], &split.trajectories[1].poses[0]);
    let c = corpus("split", "form").world.actors()[0].pose(0);
    let (ua, ub) = ((a.x - c.x, a.y - c.y), (b.x - c.x, b.y - c.y));
    assert!((ua.0 * ub.0 + ua.1 * ub.1).abs() < 1e-9, "separated by pi/2");
    // Optimising every actor's orientation is at least as good as only the first's.
    let mut settings = vp4d::setup::plan_settings(&corpus("split", "form")).unwrap();
    settings.formation.first_actor_only = true;
    let reference = vp4d::plan::run(&corpus("split", "form").world, &settings, &mut |_| true).unwrap().unwrap();
    assert!(split.evaluation.mean_view_reward >= reference.evaluation.mean_view_reward - 1e-9);
}

#[test]
fn cancelling_stops_the_plan_at_the_callback() {
    if !common::have_corpus() {
        return;
    }
    let s = corpus("split", "seq");
    // (planner, the call that returns false): the first, or one after a drone is planned.
    for (kind, stop_at) in [
        (PlannerKind::Sequential, 1),
        (PlannerKind::Sequential, 2),
        (PlannerKind::SequentialUnconstrained, 3),
        (PlannerKind::Myopic, 2),
        (PlannerKind::ViewSearch, 3),
        (PlannerKind::Coordinated, 1),
        (PlannerKind::CoordinatedSearch, 2),
    ] {
        let mut settings = vp4d::setup::plan_settings(&s).unwrap();
        settings.planner = kind;
        let mut calls: Vec<f64> = Vec::new();
        let r = vp4d::plan::run(&s.world, &settings, &mut |f| {
            calls.push(f);
            calls.len() < stop_at
        })
        .unwrap();
        assert!(r.is_none(), "{kind:?}: a cancelled run returns no plan");
        assert_eq!(calls.len(), stop_at, "{kind:?}: progress was called again after it returned false: {calls:?}");
        assert!(calls.iter().all(|&f| f < 1.0), "{kind:?}: it did not finish: {calls:?}");
    }
}

/// The same scenario with no drones: nothing to plan, for every planner
/// but formation (which makes its own drones).
#[test]
fn a_world_without_drones_is_an_error_for_planners_of_its_drones() {
    if !common::have_corpus() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let empty = common::corpus_variant(dir.path(), "split", "seq", "empty.yaml", common::without_agents);
    let s = vp4d::Scenario::load(&empty).unwrap();
    assert!(s.world.drones().is_empty());
    for kind in PlannerKind::ALL {
        let settings = vp4d::setup::plan_settings_with(&s, kind);
        let r = vp4d::plan::run(&s.world, &settings, &mut |_| true);
        if kind.plans_world_drones() {
            let e = r.unwrap_err();
            assert_eq!(e.kind(), vp4d::ErrorKind::Invalid, "{kind:?}");
            assert_eq!(e.field(), "drones");
            assert!(e.to_string().contains("no drones") && e.to_string().contains(kind.name()), "{e}");
        } else {
            assert!(kind.is_formation(), "{kind:?}");
            assert_eq!(r.unwrap().unwrap().trajectories.len(), 2, "{kind:?}: one formation drone per actor");
        }
    }
}

/// The C ABI: INVALID_ARGUMENT on a world without drones, UNSUPPORTED for a
/// file that asks for `optimal`, and VP4D_PLANNER_MYOPIC plans.
#[test]
fn the_c_abi_refuses_what_it_cannot_plan_and_plans_myopic() {
    if !common::have_corpus() {
        return;
    }
    use std::ffi::{CStr, CString};
    use vp4d::ffi::*;
    let dir = tempfile::tempdir().unwrap();
    let load = |path: &std::path::Path| {
        let c = CString::new(path.to_str().unwrap()).unwrap();
        let mut w = std::ptr::null_mut();
        // SAFETY: a NUL-terminated path that outlives the call, and a valid out pointer.
        assert_eq!(unsafe { vp4d_world_load(c.as_ptr(), &mut w) }, VP4D_STATUS_OK);
        w
    };
    // SAFETY: the message is a NUL-terminated string valid until this thread's next vp4d call.
    let last_error = || unsafe { CStr::from_ptr(vp4d_last_error_message()) }.to_string_lossy().into_owned();
    let mut desc = common::abi::desc_init(vp4d_plan_desc_init);
    let plan = |w, desc: &vp4d_plan_desc| {
        let mut p = std::ptr::null_mut();
        // SAFETY: a live world handle, a filled descriptor and a valid out pointer.
        let status = unsafe { vp4d_plan_run(w, desc, &mut p) };
        (status, p)
    };

    let empty = load(&common::corpus_variant(dir.path(), "split", "seq", "empty.yaml", common::without_agents));
    for planner in [
        VP4D_PLANNER_FROM_FILE,
        VP4D_PLANNER_SEQUENTIAL,
        VP4D_PLANNER_SEQUENTIAL_UNCONSTRAINED,
        VP4D_PLANNER_COORDINATED,
        VP4D_PLANNER_COORDINATED_SEARCH,
        VP4D_PLANNER_VIEW_SEARCH,
        VP4D_PLANNER_MYOPIC,
    ] {
        desc.planner = planner;
        let (status, p) = plan(empty, &desc);
        assert_eq!(status, VP4D_STATUS_INVALID_ARGUMENT, "planner {planner}");
        assert!(p.is_null());
        assert!(last_error().contains("drones = []: the world has no drones"), "{}", last_error());
    }
    desc.planner = VP4D_PLANNER_FORMATION;
    let (status, p) = plan(empty, &desc);
    assert_eq!(status, VP4D_STATUS_OK, "{}", last_error());
    // SAFETY: handles from vp4d_plan_run and vp4d_world_load, each freed once.
    unsafe { vp4d_plan_free(p) };
    // SAFETY: as above; the plan does not borrow the world.
    unsafe { vp4d_world_free(empty) };

    let optimal = load(&common::corpus_variant(dir.path(), "split", "seq", "optimal.yaml", |t| {
        t.replacen("method: sequential", "method: optimal", 1)
    }));
    desc.planner = VP4D_PLANNER_FROM_FILE;
    let (status, p) = plan(optimal, &desc);
    assert_eq!(status, VP4D_STATUS_UNSUPPORTED);
    assert!(p.is_null());
    assert!(last_error().contains("planner.method = optimal: "), "{}", last_error());
    desc.planner = VP4D_PLANNER_MYOPIC;
    let (status, p) = plan(optimal, &desc);
    assert_eq!(status, VP4D_STATUS_OK, "{}", last_error());
    let mut summary =
        vp4d_plan_summary { struct_size: std::mem::size_of::<vp4d_plan_summary>() as u32, ..Default::default() };
    // SAFETY: a live plan handle and a summary record with its struct_size set.
    assert_eq!(unsafe { vp4d_plan_get_summary(p, &mut summary) }, VP4D_STATUS_OK);
    assert_eq!(summary.drones, 4);
    assert_eq!(summary.collisions, 0);
    let rust = run(&corpus("split", "seq"), PlannerKind::Myopic, None);
    assert!((summary.mean_view_reward - rust.evaluation.mean_view_reward).abs() < 1e-9);
    // SAFETY: handles from vp4d_plan_run and vp4d_world_load, each freed once.
    unsafe { vp4d_plan_free(p) };
    // SAFETY: as above.
    unsafe { vp4d_world_free(optimal) };
}

#[test]
fn safety_radii_keep_drones_off_walls_and_actors() {
    use vp4d::plan::FreeSpace;
    let mut w = tiny(3);
    // The wall cells (2, 1) and (2, 2) are 6 m tall; cells next to them are
    // 0.5 m from their faces.
    let free = FreeSpace::new(&w, 0);
    let at = |i, j, t| State { i, j, k: 0, t, ..Default::default() };
    assert!(!free.allows(at(2, 1, 0)), "inside the wall");
    assert!(free.allows(at(1, 1, 0)), "no radius: the neighbour is free");
    // The same world with a 0.6 m drone safety radius and a 0.8 m actor one.
    let mut drone = w.drones()[0].clone();
    drone.safety_radius = 0.6;
    w = World::builder(w.map().clone(), w.time())
        .lattice(w.lattice())
        .actor(ActorSpec {
            name: None,
            shape: w.actors()[0].shape().clone(),
            trajectory: w.actors()[0].trajectory().to_vec(),
            extend: TrajectoryExtend::Exact,
            safety_radius: 0.8,
            placements: None,
        })
        .drone(drone)
        .build()
        .unwrap();
    let free = FreeSpace::new(&w, 0);
    assert!(!free.allows(at(1, 1, 0)), "0.5 m from the wall < 0.6 m radius");
    assert!(free.allows(at(0, 1, 0)), "1.5 m away");
    // The actor walks up x = 3.5 from y = 0.6: its 0.8 m plus the drone's
    // 0.6 m keep the drone out of cell (3, 0) at t = 0 but not at t = 2.
    assert!(!free.allows(at(3, 0, 0)));
    assert!(free.allows(at(3, 0, 2)));
    // A plan never enters a blocked state.
    let engine = CoverageEngine::new(&w, CoverageOptions::default()).unwrap();
    let cache = ViewCache::new(&w, &engine);
    let ledger = CoverageLedger::new(3, w.face_count());
    let ctx = Context { world: &w, cache: &cache, ledger: &ledger, occupancy: None, bonuses: Bonuses::NONE };
    let p = drone::value_iteration(&ctx, 0).unwrap();
    assert!(p.states[1..].iter().all(|&s| free.allows(s)));
}

#[test]
fn the_reference_cache_renders_what_the_reference_renders() {
    if !common::have_corpus() {
        return;
    }
    // The corpus README's render counts of the reference program (its cache
    // keyed by state only): Corridor 29,758 and Forest 49,099 exactly, Split
    // 28,038-28,042. Keyed by camera as well, vp4d renders more: drones with
    // tilt 1.2 and 1.4 each get their own views.
    for (exp, reference) in [("corridor", 29_758u64), ("forest", 49_099)] {
        let s = corpus(exp, "seq");
        let mut settings = vp4d::setup::plan_settings(&s).unwrap();
        settings.reference_shared_cache = true;
        let shared = vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap().unwrap();
        assert_eq!(shared.views_rendered, reference, "{exp}");
        settings.reference_shared_cache = false;
        let own = vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap().unwrap();
        assert!(own.views_rendered > reference, "{exp}: {} views", own.views_rendered);
    }
}
