//! The one conflict rule and the coordinated planner's guarantees: on every
//! bundled and corpus scenario the coordinated planners return a plan with
//! no breach a planner can resolve and at least the sequential plan's
//! reward; every constrained planner's plan passes an independent check of
//! the motion between steps (sampled, not the closed form); budgets return
//! the incumbent and say so.

mod common;

use glam::{DVec2, DVec3};
use vp4d::Scenario;
use vp4d::plan::{Plan, PlanSettings, PlannerKind, Trajectory};
use vp4d::world::{
    ActorShape, ActorSpec, BoxFaces, Camera, Drone, DronePose, HeightMap, LatticeSpec, MotionLimits, MotionModel,
    Pose2, StartHeading, TimeGrid, TrajectoryExtend, World,
};

fn scenarios() -> Vec<(String, Scenario)> {
    let mut out = Vec::new();
    let corpus = common::corpus_dir();
    for e in common::EXPERIMENTS {
        let path = corpus.join(e).join("seq.yaml");
        out.push((format!("corpus {e}"), Scenario::load(&path).unwrap()));
    }
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenarios");
    for f in
        ["bottleneck.yaml", "corridor-8.yaml", "corridor.yaml", "forest.yaml", "large.yaml", "merge.yaml", "split.yaml"]
    {
        out.push((f.to_string(), Scenario::load(format!("{dir}/{f}")).unwrap()));
    }
    out.push(("tiny.json".into(), Scenario::load(format!("{dir}/tiny.json")).unwrap()));
    out
}

fn settings(s: &Scenario, planner: PlannerKind) -> PlanSettings {
    let mut st = vp4d::setup::plan_settings_with(s, planner);
    // Small renders keep the suite short; the guarantees do not depend on it.
    st.coverage.render_scale = Some(0.04);
    st
}

fn run(w: &World, st: &PlanSettings) -> Plan {
    vp4d::plan::run(w, st, &mut |_| true).unwrap().unwrap()
}

/// Closest distance of two drones over each step's straight moves, by
/// sampling 200 instants per step: an oracle independent of the closed
/// form in `plan::space::conflict`.
fn sampled_min_distance(a: &Trajectory, b: &Trajectory, t: usize) -> f64 {
    let p = |q: &DronePose| DVec3::new(q.x, q.y, q.z);
    let (a0, a1, b0, b1) = (p(&a.poses[t]), p(&a.poses[t + 1]), p(&b.poses[t]), p(&b.poses[t + 1]));
    (0..=200).map(|k| k as f64 / 200.0).map(|s| a0.lerp(a1, s).distance(b0.lerp(b1, s))).fold(f64::INFINITY, f64::min)
}

/// Pairs of drones whose straight moves come closer than their radii at
/// some step after the start (where both ends of the move are clear).
fn motion_breaches(p: &Plan) -> Vec<(usize, usize, usize, f64)> {
    let mut out = Vec::new();
    let trs = &p.trajectories;
    for i in 0..trs.len() {
        for j in i + 1..trs.len() {
            let clearance = trs[i].safety_radius + trs[j].safety_radius;
            if clearance <= 0.0 {
                continue;
            }
            for t in 0..trs[i].poses.len() - 1 {
                let d = |k: usize| {
                    let (a, b) = (&trs[i].poses[k], &trs[j].poses[k]);
                    DVec3::new(a.x - b.x, a.y - b.y, a.z - b.z).length()
                };
                if d(t) < clearance || d(t + 1) < clearance {
                    continue; // the ends are the step's own breaches
                }
                // 0.5 % slack for the sampling: it can only miss the minimum.
                let m = sampled_min_distance(&trs[i], &trs[j], t);
                if m < clearance * 0.995 {
                    out.push((i, j, t, m));
                }
            }
        }
    }
    out
}

#[test]
fn coordinated_is_breach_free_and_never_below_sequential_on_every_scenario() {
    if !common::have_corpus() {
        return;
    }
    for (name, s) in scenarios() {
        let w = &s.world;
        let seq = run(w, &settings(&s, PlannerKind::Sequential));
        let seq_breaches = vp4d::plan::breaches(w, seq.states.as_ref().unwrap());
        assert!(seq_breaches.is_empty(), "{name}: sequential breaches {seq_breaches:?}");
        for kind in [PlannerKind::Coordinated, PlannerKind::CoordinatedSearch] {
            let p = run(w, &settings(&s, kind));
            let states = p.states.as_ref().unwrap();
            let left = vp4d::plan::breaches(w, states);
            assert!(left.is_empty(), "{name} {kind:?}: {left:?}");
            assert!(motion_breaches(&p).is_empty(), "{name} {kind:?}: {:?}", motion_breaches(&p));
            let stats = p.coordinated.expect("coordinated stats");
            if kind == PlannerKind::Coordinated {
                let g: f64 = p.evaluation.view_reward_per_step.iter().sum();
                let g_seq: f64 = seq.evaluation.view_reward_per_step.iter().sum();
                assert!(g >= g_seq - 1e-6 * g_seq.abs(), "{name}: coordinated {g} < sequential {g_seq}");
                if stats.from_incumbent {
                    assert_eq!(p.trajectories, seq.trajectories, "{name}: the incumbent is the sequential plan");
                }
            }
            eprintln!(
                "{name:16} {:18} reward {:9.1} (sequential {:9.1}) expanded {:3} created {:3} pruned {:3} incumbent {} exhausted {}",
                kind.name(),
                p.evaluation.mean_view_reward,
                seq.evaluation.mean_view_reward,
                stats.expanded,
                stats.created,
                stats.pruned,
                stats.from_incumbent,
                stats.budget_exhausted
            );
        }
    }
}

/// An open 8 x 8 m square, one actor in the east, two drones of radius
/// 1 m starting 2 m apart in the west: both want the views near the actor,
/// so the unconstrained plans come too close; the constrained and
/// coordinated ones must not, also between steps.
fn crossing_world() -> World {
    let map = HeightMap::new(8, 8, 1.0, DVec2::ZERO, vec![0.0; 64]).unwrap();
    let horizon = 6;
    let mut b = World::builder(map, TimeGrid { horizon, step: 1.0 })
        .lattice(LatticeSpec {
            headings: 8,
            heading_zero_yaw: 0.0,
            start_heading: StartHeading::Nearest,
            motion: MotionModel::OneCell,
        })
        .render_scale(0.05)
        .actor(ActorSpec {
            name: None,
            shape: ActorShape::Box { length: 0.6, width: 0.6, height: 1.8, faces: BoxFaces::Sides },
            trajectory: (0..horizon).map(|t| Pose2::new(5.5, 4.0 + 0.2 * t as f64, 0.0)).collect(),
            extend: TrajectoryExtend::Exact,
            safety_radius: 0.0,
            placements: None,
        });
    for y in [3.5, 5.5] {
        b = b.drone(Drone {
            name: String::new(),
            start: DronePose::new(1.5, y, 4.0, 0.0),
            camera: Camera::new(300.0, 640, 480, 0.9),
            limits: MotionLimits::new(1.5, 1.6),
            safety_radius: 1.0,
        });
    }
    b.build().unwrap()
}

#[test]
fn constrained_planners_keep_clear_between_steps_where_unconstrained_ones_do_not() {
    let w = crossing_world();
    let mut unconstrained = PlanSettings::new(&w, PlannerKind::SequentialUnconstrained);
    unconstrained.bonuses = vp4d::objective::Bonuses::NONE;
    let free = run(&w, &unconstrained);
    assert!(free.evaluation.conflict_events > 0, "the drones want to pass each other");
    for kind in [
        PlannerKind::Sequential,
        PlannerKind::ViewSearch,
        PlannerKind::Myopic,
        PlannerKind::Coordinated,
        PlannerKind::CoordinatedSearch,
    ] {
        let p = run(&w, &PlanSettings { planner: kind, ..unconstrained.clone() });
        assert_eq!(p.evaluation.conflict_events, 0, "{kind:?}");
        assert!(motion_breaches(&p).is_empty(), "{kind:?}: {:?}", motion_breaches(&p));
    }
}

#[test]
fn evaluation_counts_a_pass_closer_than_the_radii_between_legal_end_points() {
    // Issue 12's held-out case: (2.5, 13.5) -> (2.5, 11.5) and
    // (2.5, 10.5) -> (3.5, 11.5) pass 0.949 m apart, radii 0.5 m each.
    let map = HeightMap::new(8, 16, 1.0, DVec2::ZERO, vec![0.0; 128]).unwrap();
    let tr = |poses: Vec<DronePose>| Trajectory {
        drone: 0,
        camera: Camera::new(300.0, 64, 48, 0.9),
        safety_radius: 0.5,
        poses,
        pitch: None,
        velocities: None,
    };
    let a = tr(vec![DronePose::new(2.5, 13.5, 4.0, 0.0), DronePose::new(2.5, 11.5, 4.0, 0.0)]);
    let b = tr(vec![DronePose::new(2.5, 10.5, 4.0, 0.0), DronePose::new(3.5, 11.5, 4.0, 0.0)]);
    let w = World::builder(map, TimeGrid { horizon: 2, step: 1.0 })
        .actor(ActorSpec {
            name: None,
            shape: ActorShape::Box { length: 0.6, width: 0.6, height: 1.8, faces: BoxFaces::Sides },
            trajectory: vec![Pose2::new(6.5, 3.0, 0.0); 2],
            extend: TrajectoryExtend::Exact,
            safety_radius: 0.0,
            placements: None,
        })
        .build()
        .unwrap();
    let engine = vp4d::coverage::CoverageEngine::new(&w, Default::default()).unwrap();
    let e = vp4d::plan::evaluate(&w, &engine, &[a.clone(), b.clone()]).unwrap();
    assert_eq!((e.collisions, e.conflict_events), (2, 1));
    assert!((sampled_min_distance(&a, &b, 0) - 0.9f64.sqrt()).abs() < 1e-3);
    // 0.45 m radii clear it.
    let (a, b) = (Trajectory { safety_radius: 0.45, ..a }, Trajectory { safety_radius: 0.45, ..b });
    assert_eq!(vp4d::plan::evaluate(&w, &engine, &[a, b]).unwrap().conflict_events, 0);
}

#[test]
fn budgets_return_the_incumbent_and_say_so() {
    if !common::have_corpus() {
        return;
    }
    let s = Scenario::load(common::corpus_dir().join("corridor/seq.yaml")).unwrap();
    let w = &s.world;
    let seq = run(w, &settings(&s, PlannerKind::Sequential));
    // The root of corridor breaches: a zero time budget or one node cannot
    // resolve it, so the plan is the sequential one.
    for (time, nodes) in [(Some(0.0), 200), (None, 0)] {
        let mut st = settings(&s, PlannerKind::Coordinated);
        st.time_budget = time;
        st.coordinated_nodes = nodes;
        let p = run(w, &st);
        let stats = p.coordinated.unwrap();
        assert!(stats.budget_exhausted && stats.from_incumbent, "{time:?} {nodes}: {stats:?}");
        assert_eq!(p.trajectories, seq.trajectories);
        assert_eq!(stats.expanded, 0);
        let json = vp4d::export::plan_json::plan_json(w, &p);
        assert!(json.contains("\"coordinated_budget_exhausted\": true"), "{json}");
    }
    // Unbounded, best-first (w = 1) and focal (default) both beat it here
    // or keep it; focal needs no more expansions than best-first.
    let mut best_first = settings(&s, PlannerKind::Coordinated);
    best_first.focal_weight = 1.0;
    best_first.coordinated_nodes = 400;
    let bf = run(w, &best_first);
    let focal = run(w, &settings(&s, PlannerKind::Coordinated));
    let (sb, sf) = (bf.coordinated.unwrap(), focal.coordinated.unwrap());
    assert!(!sb.budget_exhausted && !sf.budget_exhausted, "{sb:?} {sf:?}");
    assert!(sf.expanded <= sb.expanded, "focal {sf:?} vs best-first {sb:?}");
    assert!(sf.objective >= sb.objective / st_weight() - 1e-9, "{sb:?} {sf:?}");
    let mut bad = settings(&s, PlannerKind::Coordinated);
    bad.focal_weight = 0.5;
    let err = vp4d::plan::run(w, &bad, &mut |_| true).unwrap_err();
    assert_eq!(err.field(), "focal_weight");
    bad.focal_weight = 1.0;
    bad.time_budget = Some(f64::NAN);
    assert_eq!(vp4d::plan::run(w, &bad, &mut |_| true).unwrap_err().field(), "time_budget");
}

fn st_weight() -> f64 {
    vp4d::plan::DEFAULT_FOCAL_WEIGHT
}
