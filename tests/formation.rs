//! The formation baseline: the reference's geometry, and cancelling.

mod common;

use std::f64::consts::{FRAC_PI_2, TAU};

use vp4d::Scenario;
use vp4d::plan::PlannerKind;

fn form(exp: &str) -> Scenario {
    Scenario::load(common::corpus_dir().join(exp).join("form.yaml")).unwrap()
}

fn angle_diff(a: f64, b: f64) -> f64 {
    (a - b + std::f64::consts::PI).rem_euclid(TAU) - std::f64::consts::PI
}

#[test]
fn the_reference_formation_turns_with_the_actor() {
    if !common::have_corpus() {
        return;
    }
    // Split: two drones per actor a quarter turn apart, radius 5, actors'
    // theta 0 .. 0.3; K = 8 orientations for the first actor only.
    let s = form("split");
    let mut settings = vp4d::setup::plan_settings(&s).unwrap();
    settings.formation.first_actor_only = true;
    let plan = vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap().unwrap();
    assert_eq!(plan.trajectories.len(), 4);
    let mut turned = 0;
    for (d, tr) in plan.trajectories.iter().enumerate() {
        let (actor, j) = (d / 2, d % 2);
        // The reference's fixed camera, with the YAML's tilt.
        assert_eq!((tr.camera.focal_px, tr.camera.width, tr.camera.height, tr.camera.tilt), (2500.0, 4000, 3000, 1.4));
        for (t, pose) in tr.poses.iter().enumerate() {
            let a = s.world.actors()[actor].pose(t);
            let (dx, dy) = (pose.x - a.x, pose.y - a.y);
            assert!((dx.hypot(dy) - 5.0).abs() < 1e-9);
            assert_eq!(pose.z, 5.0);
            // Drone j sits at theta + phi_k + j pi/2 and looks at the actor.
            let phi = angle_diff(dy.atan2(dx), a.yaw + j as f64 * FRAC_PI_2);
            let k = phi / (TAU / 8.0);
            assert!((k - k.round()).abs() < 1e-9, "drone {d} t {t}: phi {phi}");
            if actor == 1 {
                assert!(k.round() == 0.0, "the second actor keeps k = 0 (drone {d} t {t}: k {k})");
            }
            assert!(angle_diff(pose.yaw, (-dy).atan2(-dx)).abs() < 1e-9, "looking at the actor");
            turned += usize::from(a.yaw != 0.0);
        }
    }
    assert!(turned > 40, "the actors turn ({turned} poses)");
    // Both drones of a formation share its k.
    for t in 0..s.world.time().horizon {
        let a = s.world.actors()[0].pose(t);
        let k = |d: usize| {
            let p = plan.trajectories[d].poses[t];
            angle_diff((p.y - a.y).atan2(p.x - a.x), a.yaw + (d % 2) as f64 * FRAC_PI_2)
        };
        assert!(angle_diff(k(0), k(1)).abs() < 1e-9, "t {t}");
    }
}

#[test]
fn cancelling_stops_the_formation_where_asked() {
    if !common::have_corpus() {
        return;
    }
    let s = form("merge");
    let horizon = s.world.time().horizon;
    for reference in [false, true] {
        let mut settings = vp4d::setup::plan_settings(&s).unwrap();
        assert_eq!(settings.planner, PlannerKind::Formation);
        settings.formation.first_actor_only = reference;
        // Uncancelled: one report per step, ending at 1.
        let mut fractions = Vec::new();
        let plan = vp4d::plan::run(&s.world, &settings, &mut |f| {
            fractions.push(f);
            true
        })
        .unwrap();
        assert!(plan.is_some());
        assert_eq!(fractions.len(), horizon);
        assert!(fractions.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(fractions.last(), Some(&1.0));
        for stop in [1, 5, horizon] {
            let (mut calls, mut after) = (0, 0);
            let r = vp4d::plan::run(&s.world, &settings, &mut |_| {
                calls += 1;
                if calls > stop {
                    after += 1;
                }
                calls < stop
            })
            .unwrap();
            assert!(r.is_none(), "cancelled at call {stop}: no plan");
            assert_eq!((calls, after), (stop, 0), "cancelled at call {stop}: nothing after the false");
        }
    }
}

#[test]
fn the_flyable_formation_flies_as_planned_where_the_ideal_one_cannot() {
    use vp4d::flight::smooth::{self, OnViolation, SmoothSettings};
    // Bundled split: the thesis's formation places its drones on their
    // rings at every step, jumping between orientations at any speed;
    // flown within the drones' limits it lags and films far less than it
    // claims. The flyable variant tracks the rings within the limits:
    // every step a primitive within them, flown as planned.
    let s = common::bundled("split.yaml");
    let w = &s.world;
    let run = |kind| {
        let mut set = vp4d::setup::plan_settings_with(&s, kind);
        set.coverage.render_scale = Some(0.25);
        vp4d::plan::run(w, &set, &mut |_| true).unwrap().unwrap()
    };
    let (ideal, flyable) = (run(PlannerKind::Formation), run(PlannerKind::FormationFlyable));
    assert_eq!(ideal.trajectories.len(), flyable.trajectories.len());
    let limits = w.drones()[0].limits;
    let step = w.time().step;
    for (a, b) in ideal.trajectories.iter().zip(&flyable.trajectories) {
        assert!(a.velocities.is_none());
        assert!(b.velocities.is_some(), "the flyable formation states its velocities");
        assert_eq!(b.poses[0], a.poses[0], "it starts on its ring");
        for k in 1..b.poses.len() {
            let seg = b.segment(k - 1, step).expect("pose k follows pose k - 1");
            assert!(seg.within(&limits), "drone {} step {k}: {seg:?}", b.drone);
        }
        // It follows its ring: within the ring's radius of it on average.
        let off: f64 = a.poses.iter().zip(&b.poses).map(|(x, y)| (x.x - y.x).hypot(x.y - y.y)).sum::<f64>();
        assert!(
            off / (a.poses.len() as f64) < 5.0,
            "drone {}: {} m from its ring",
            b.drone,
            off / a.poses.len() as f64
        );
    }
    let engine = vp4d::coverage::CoverageEngine::new(w, flyable.settings.coverage).unwrap();
    let flag = SmoothSettings { on_violation: OnViolation::Flag, ..SmoothSettings::default() };
    let flown = smooth::smooth(w, &flyable.trajectories, &flag).unwrap();
    assert!(flown.trajectories.iter().all(|t| t.flies_primitives()) && flown.max_lag() <= 1e-9);
    let scored = vp4d::plan::evaluate(w, &engine, &flown.step_trajectories()).unwrap().mean_view_reward;
    let planned = flyable.evaluation.mean_view_reward;
    assert!((scored - planned).abs() <= 1e-6 * planned, "flyable: flown {scored} vs planned {planned}");
    let flown = smooth::smooth(w, &ideal.trajectories, &flag).unwrap();
    assert!(flown.max_lag() > 1.0, "the ideal formation lags only {} s", flown.max_lag());
    let scored = vp4d::plan::evaluate(w, &engine, &flown.step_trajectories()).unwrap().mean_view_reward;
    let claimed = ideal.evaluation.mean_view_reward;
    assert!(scored < 0.9 * claimed, "ideal: flown {scored} vs claimed {claimed}");
    // What it claims is more than the flyable one's; what it flies, less.
    assert!(claimed > planned && scored < planned, "ideal {claimed} / {scored}, flyable {planned}");
}
