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
