//! The best-first view search and the coordinated planner: against value
//! iteration and against every joint plan of tiny worlds.

use glam::DVec2;
use vp4d::coverage::{CoverageEngine, CoverageOptions};
use vp4d::objective::{Bonuses, CoverageLedger};
use vp4d::plan::drone::{self, Context, LowLevel, SearchParams};
use vp4d::plan::fleet;
use vp4d::plan::{BreachKind, CoordinatedParams, FreeSpace, Lattice, PlannerKind, State, ViewCache, first_breach};
use vp4d::world::{
    ActorShape, ActorSpec, BoxFaces, Camera, Drone, DronePose, HeightMap, LatticeSpec, MotionLimits, MotionModel,
    Pose2, StartHeading, TimeGrid, TrajectoryExtend, World,
};

/// A 5 x 4 world: a 6 m wall along y = 0 for x 1..4, one actor walking
/// along the wall, `drones` drones in the south-west corner area.
fn world(horizon: usize, drones: usize) -> World {
    let mut h = vec![0.0; 20];
    for i in 1..4 {
        h[i * 4 + 3] = 6.0;
    }
    let map = HeightMap::new(5, 4, 1.0, DVec2::ZERO, h).unwrap();
    let mut b = World::builder(map, TimeGrid { horizon, step: 1.0 })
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
            trajectory: (0..horizon).map(|t| Pose2::new(1.5 + 0.7 * t as f64, 2.5, 0.0)).collect(),
            extend: TrajectoryExtend::Exact,
            safety_radius: 0.0,
            placements: None,
        });
    for d in 0..drones {
        b = b.drone(Drone {
            name: String::new(),
            start: DronePose::new(0.5 + d as f64, 0.5, 5.0, 1.57),
            camera: Camera::new(500.0, 640, 480, 0.6),
            limits: MotionLimits::new(1.5, 1.6),
            safety_radius: 0.0,
        });
    }
    b.build().unwrap()
}

/// Every feasible state sequence of drone `d` (obstacles only).
fn all_paths(w: &World, d: usize) -> Vec<Vec<State>> {
    let lattice = Lattice::new(w, d);
    let free = FreeSpace::new(w, d);
    let mut done = Vec::new();
    let mut stack = vec![vec![lattice.start()]];
    while let Some(p) = stack.pop() {
        if p.len() == w.time().horizon {
            done.push(p);
            continue;
        }
        for &a in lattice.actions() {
            if let Some(n) = lattice.apply(*p.last().unwrap(), a).filter(|n| free.allows(*n)) {
                let mut q = p.clone();
                q.push(n);
                stack.push(q);
            }
        }
    }
    done
}

fn joint_reward(w: &World, cache: &ViewCache, paths: &[Vec<State>]) -> f64 {
    let mut ledger = CoverageLedger::new(w.time().horizon, w.face_count());
    for (d, p) in paths.iter().enumerate() {
        for (t, &s) in p.iter().enumerate() {
            ledger.add(t, &cache.get(d, s).unwrap());
        }
    }
    (0..w.time().horizon).map(|t| ledger.view_reward(t)).sum()
}

#[test]
fn view_search_equals_value_iteration_with_a_full_allowance() {
    for horizon in [3, 5] {
        let w = world(horizon, 1);
        let engine = CoverageEngine::new(&w, CoverageOptions::default()).unwrap();
        let cache = ViewCache::new(&w, &engine);
        let ledger = CoverageLedger::new(horizon, w.face_count());
        for bonuses in [Bonuses::NONE, Bonuses::for_world(&w)] {
            let ctx = Context { world: &w, cache: &cache, ledger: &ledger, occupancy: None, bonuses };
            let vi = drone::value_iteration(&ctx, 0).unwrap();
            assert!(vi.gain > 0.0, "the drone sees the actor");
            // An allowance no smaller than any step's reward: the largest
            // view reward of any state, plus the largest bonus.
            let lattice = Lattice::new(&w, 0);
            let max_view = all_paths(&w, 0)
                .iter()
                .flatten()
                .map(|&s| ledger.gain(s.t as usize, &cache.get(0, s).unwrap()))
                .fold(0.0, f64::max);
            let max_bonus = lattice.actions().iter().map(|&a| bonuses.of(a)).fold(0.0, f64::max);
            let exact = SearchParams {
                discount: 1.0,
                allowance: max_view + max_bonus,
                budget: None,
                lookahead: 0.0,
                deadline: None,
            };
            let vs = drone::view_search(&ctx, 0, &exact).unwrap();
            assert!(
                (vs.value - vi.value).abs() <= 1e-9 * vi.value.max(1.0),
                "h {horizon}: {} vs {}",
                vs.value,
                vi.value
            );
            assert_eq!(vs.states.len(), horizon);
            // The thesis's discounted search: a full plan, never better.
            let fast = drone::view_search(&ctx, 0, &SearchParams::default()).unwrap();
            assert_eq!(fast.states.len(), horizon);
            assert!(fast.value <= vi.value + 1e-9);
            // Bounded effort: still a whole trajectory from the start.
            let bounded =
                drone::view_search(&ctx, 0, &SearchParams { budget: Some(1), ..SearchParams::default() }).unwrap();
            assert_eq!(bounded.states.len(), horizon);
            assert_eq!(bounded.states[0], lattice.start());
            assert!(bounded.value <= vi.value + 1e-9);
            for pair in bounded.states.windows(2) {
                assert!(lattice.actions().iter().any(|&a| lattice.apply(pair[0], a) == Some(pair[1])));
            }
        }
        let bad = SearchParams { discount: 0.0, ..SearchParams::default() };
        let ctx = Context { world: &w, cache: &cache, ledger: &ledger, occupancy: None, bonuses: Bonuses::NONE };
        assert_eq!(drone::view_search(&ctx, 0, &bad).unwrap_err().field(), "search.discount");
    }
}

#[test]
fn breaches_are_found_in_step_order() {
    let w = world(3, 2);
    let s = |i, j, t| State { i, j, k: 0, t, ..Default::default() };
    let a = vec![s(0, 0, 0), s(1, 0, 1), s(2, 0, 2)];
    let b = vec![s(1, 0, 0), s(1, 0, 1), s(1, 0, 2)];
    let hit = first_breach(&w, &[a.clone(), b]).unwrap();
    assert_eq!((hit.a, hit.b, hit.t, hit.kind), (0, 1, 1, BreachKind::AtStep));
    let swap = vec![s(1, 0, 0), s(0, 0, 1), s(0, 1, 2)];
    let hit = first_breach(&w, &[a.clone(), swap]).unwrap();
    assert_eq!((hit.t, hit.kind), (0, BreachKind::Move));
    let apart = vec![s(2, 1, 0), s(3, 1, 1), s(4, 1, 2)];
    assert_eq!(first_breach(&w, &[a, apart]), None);
}

#[test]
fn coordinated_plans_are_breach_free_and_no_worse_than_sequential_on_tiny_worlds() {
    let mut branched = false;
    for horizon in [3, 4] {
        let w = world(horizon, 2);
        let engine = CoverageEngine::new(&w, CoverageOptions::default()).unwrap();
        let cache = ViewCache::new(&w, &engine);
        let never = &mut |_| true;
        let seq =
            fleet::sequential(&w, &cache, true, 1, Bonuses::NONE, &LowLevel::ValueIteration, never).unwrap().unwrap();
        for low_level in [LowLevel::ValueIteration, LowLevel::ViewSearch(SearchParams::default())] {
            let params = CoordinatedParams { low_level, ..CoordinatedParams::default() };
            let (coord, stats) = fleet::coordinated(&w, &cache, Bonuses::NONE, &params, never).unwrap().unwrap();
            assert_eq!(first_breach(&w, &coord), None, "h {horizon} {low_level:?}");
            branched |= stats.created > 1;
            if low_level == LowLevel::ValueIteration {
                let (g_seq, g_coord) = (joint_reward(&w, &cache, &seq), joint_reward(&w, &cache, &coord));
                assert!(g_seq > 0.0, "the drones see the actor");
                assert!(g_coord >= g_seq - 1e-9, "h {horizon}: coordinated {g_coord} < sequential {g_seq}");
                // No breach-free joint plan beats the optimum, found by enumeration.
                let (p0, p1) = (all_paths(&w, 0), all_paths(&w, 1));
                let mut best = f64::NEG_INFINITY;
                for a in &p0 {
                    for b in &p1 {
                        let pair = [a.clone(), b.clone()];
                        if first_breach(&w, &pair).is_none() {
                            best = best.max(joint_reward(&w, &cache, &pair));
                        }
                    }
                }
                assert!(g_coord <= best + 1e-9);
                eprintln!(
                    "h {horizon}: sequential {g_seq:.1}, coordinated {g_coord:.1} ({} nodes), joint optimum {best:.1}",
                    stats.created
                );
            }
        }
    }
    assert!(branched, "some greedy root had a breach to resolve");
}

#[test]
fn the_new_planners_run_end_to_end_without_breaches() {
    let s = vp4d::Scenario::load(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenarios/bottleneck.yaml")).unwrap();
    let mut settings = vp4d::setup::plan_settings(&s).unwrap();
    settings.coverage.render_scale = Some(0.05);
    let mut rewards = Vec::new();
    for kind in [
        PlannerKind::Sequential,
        PlannerKind::Coordinated,
        PlannerKind::CoordinatedSearch,
        PlannerKind::ViewSearch,
        PlannerKind::SequentialUnconstrained,
    ] {
        settings.planner = kind;
        let p = vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap().unwrap();
        assert_eq!(p.planner, kind);
        if kind != PlannerKind::SequentialUnconstrained {
            assert_eq!(p.evaluation.conflict_events, 0, "{kind:?}");
        }
        assert_eq!(PlannerKind::from_name(kind.name()), Some(kind));
        rewards.push(p.evaluation.mean_view_reward);
    }
    // Coordinated is no worse than sequential here; the view search keeps
    // most of value iteration's reward.
    assert!(rewards[1] >= rewards[0] - 1e-9, "{rewards:?}");
    assert!(rewards[2] >= 0.8 * rewards[1], "{rewards:?}");
}
