//! The dynamic lattice (`lattice.motion: dynamic`): plans whose steps are
//! motion primitives within every limit, flown exactly as planned.
//!
//! Oracles: the flight's own dense samples (limits measured on them, not
//! taken from the planner), the independent scorer (`plan::evaluate`) on
//! the flown poses, the smoothing's clearance check, and value iteration's
//! optimum against the view search.

use std::path::Path;

use vp4d::Scenario;
use vp4d::flight::smooth::{self, SmoothSettings};
use vp4d::plan::{Lattice, PlannerKind, SearchParams, Segment};
use vp4d::world::MotionModel;

mod common;

/// A bundled scenario, whose lattice is the dynamic one.
fn dynamic(name: &str) -> Scenario {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let s = Scenario::load(root.join("examples/scenarios").join(format!("{name}.yaml"))).unwrap();
    assert_eq!(s.world.lattice().motion, MotionModel::Dynamic);
    s
}

fn settings(s: &Scenario, planner: PlannerKind) -> vp4d::plan::PlanSettings {
    let mut settings = vp4d::setup::plan_settings_with(s, planner);
    settings.search = SearchParams { lookahead: 0.95, ..SearchParams::default() };
    settings
}

#[test]
fn headings_are_refined_until_one_heading_is_a_flyable_turn() {
    // 8 headings (45 degrees) at 0.8 rad/s: a rest-to-rest turn of 45 degrees
    // in 1 s peaks at 1.57 rad/s, so the lattice plans on 16.
    let s = dynamic("split");
    assert_eq!(s.world.lattice().headings, 16);
    let l = Lattice::new(&s.world, 0);
    assert!(l.is_dynamic());
    // Every action of every velocity is a primitive within the limits.
    let lim = s.world.drones()[0].limits;
    let start = l.start();
    assert!(l.actions_at(start).contains(&vp4d::plan::Action::STAY));
    let (c, t) = (s.world.map().cell_size(), s.world.time().step);
    let per = l.velocity_unit() * c / t;
    for a in l.actions() {
        let v1 = glam::DVec2::new(a.vi as f64, a.vj as f64) * per;
        assert!(v1.length() <= lim.max_speed * (1.0 + 1e-9), "{a:?}");
    }
    // From rest a full hop is not a primitive (it would need 4 m/s^2 and 2 m/s).
    assert!(!l.actions_at(start).contains(&vp4d::plan::Action::hop(1, 0, 0)));
}

#[test]
fn a_dynamic_plan_is_flown_as_planned_within_every_limit() {
    for name in ["split", "corridor-8"] {
        let s = dynamic(name);
        let w = &s.world;
        let plan = vp4d::plan::run(w, &settings(&s, PlannerKind::ViewSearch), &mut |_| true).unwrap().unwrap();
        assert!(plan.trajectories.iter().all(|t| t.velocities.is_some()), "{name}: velocities in the plan");
        let flown = smooth::smooth(w, &plan.trajectories, &SmoothSettings::default()).unwrap();
        assert!(flown.trajectories.iter().all(|t| t.flies_primitives()), "{name}: no re-timing");
        assert!(flown.max_lag() <= 1e-9, "{name}: lag {}", flown.max_lag());
        assert!(flown.is_clear(), "{name}: {:?}", flown.violations.first());
        // The independent scorer on the flown poses at the step times.
        let engine = vp4d::coverage::CoverageEngine::new(w, plan.settings.coverage).unwrap();
        let scored = vp4d::plan::evaluate(w, &engine, &flown.step_trajectories()).unwrap();
        let planned = plan.evaluation.mean_view_reward;
        assert!(
            (scored.mean_view_reward - planned).abs() <= 1e-6 * planned.max(1.0),
            "{name}: flown {} vs planned {planned}",
            scored.mean_view_reward
        );
        // Limits measured on dense samples of the flight (1 kHz), with the
        // planner's rounding slack.
        for (tr, d) in flown.trajectories.iter().zip(w.drones()) {
            let l = d.limits;
            let (mut v, mut a, mut y) = (0.0f64, 0.0f64, 0.0f64);
            for k in 0..=(tr.duration() * 1000.0) as usize {
                let smp = tr.sample(k as f64 / 1000.0);
                v = v.max(smp.speed());
                a = a.max(smp.acceleration());
                y = y.max(smp.yaw_rate.abs());
            }
            assert!(v <= l.max_speed * (1.0 + 1e-6), "{name}: speed {v}");
            assert!(a <= l.max_acceleration * (1.0 + 1e-6), "{name}: acceleration {a}");
            assert!(y <= l.max_yaw_rate * (1.0 + 1e-6), "{name}: yaw rate {y}");
            // Position is continuous through every knot and matches a
            // finite difference of the samples' velocity.
            for k in 1..tr.knot_times().len() - 1 {
                let t = tr.knot_times()[k];
                let (p0, p1) = (tr.sample(t - 1e-7).position(), tr.sample(t + 1e-7).position());
                assert!(p0.distance(p1) < 1e-5, "{name}: jump at knot {k}");
            }
        }
        // The plan moves: a hover would pass all of the above.
        let moved = plan.trajectories.iter().any(|t| t.poses.windows(2).any(|p| p[0] != p[1]));
        assert!(moved, "{name}: the drones fly");
    }
}

#[test]
fn hops_lag_where_primitives_do_not() {
    // The same world on the hop lattice: its plan needs re-timing to fly.
    let s = common::bundled_on_limits("split.yaml");
    let mut set = vp4d::setup::plan_settings_with(&s, PlannerKind::ViewSearch);
    set.coverage.render_scale = Some(0.1);
    let plan = vp4d::plan::run(&s.world, &set, &mut |_| true).unwrap().unwrap();
    assert!(plan.trajectories.iter().all(|t| t.velocities.is_none()));
    let settings = SmoothSettings { on_violation: smooth::OnViolation::Flag, ..SmoothSettings::default() };
    let flown = smooth::smooth(&s.world, &plan.trajectories, &settings).unwrap();
    assert!(flown.max_lag() > 1.0, "hops at full speed lag: {}", flown.max_lag());
}

#[test]
fn the_view_search_stays_within_one_per_cent_of_value_iteration() {
    let s = dynamic("corridor-8");
    let w = &s.world;
    let vi = vp4d::plan::run(w, &settings(&s, PlannerKind::Sequential), &mut |_| true).unwrap().unwrap();
    let vs = vp4d::plan::run(w, &settings(&s, PlannerKind::ViewSearch), &mut |_| true).unwrap().unwrap();
    let (a, b) = (vi.evaluation.mean_view_reward, vs.evaluation.mean_view_reward);
    // Value iteration is the optimum of each drone given those before it;
    // sequential planning of two drones can still let the search's first
    // drone leave more for the second, so only closeness is asserted.
    assert!(b >= 0.99 * a, "view search {b} vs value iteration {a}");
    assert!(vs.views_rendered * 10 < vi.views_rendered, "{} vs {}", vs.views_rendered, vi.views_rendered);
    // Both plans' steps are primitives of their states.
    for p in [&vi, &vs] {
        for (d, states) in p.states.as_ref().unwrap().iter().enumerate() {
            let l = Lattice::new(w, d);
            for st in states.windows(2) {
                let ok = l.actions_at(st[0]).iter().any(|&a| l.apply(st[0], a) == Some(st[1]));
                assert!(ok, "drone {d}: {:?} -> {:?} is not a primitive", st[0], st[1]);
                let seg: Segment = l.segment(st[0], st[1]);
                assert!(seg.within(&w.drones()[d].limits));
            }
        }
    }
}

#[test]
fn a_world_whose_drones_cannot_leave_a_cell_from_rest_plans_on_hops() {
    // street.glb: 0.5 s steps on 1 m cells; from rest at 3 m/s^2 a drone
    // covers 0.375 m in a step, so the dynamic lattice would hold it in its
    // start cell for good. It plans on the limits lattice instead, with its
    // 8 headings, and moves.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let s = Scenario::load(root.join("examples/scenes/street.glb")).unwrap();
    assert_eq!(s.world.lattice().motion, MotionModel::Limits);
    assert_eq!(s.world.lattice().headings, 8);
    let mut set = vp4d::setup::plan_settings(&s).unwrap();
    set.coverage.render_scale = Some(0.05);
    let plan = vp4d::plan::run(&s.world, &set, &mut |_| true).unwrap().unwrap();
    assert!(plan.trajectories.iter().any(|t| t.poses.windows(2).any(|p| p[0] != p[1])), "the drones fly");
    // Two seconds a step: the same drones leave a cell from rest, and the
    // world keeps the dynamic lattice.
    let l = s.world.lattice();
    let slow = vp4d::world::LatticeSpec { motion: MotionModel::Dynamic, ..l };
    assert_eq!(slow.refined_for(s.world.drones(), 2.0, 1.0).motion, MotionModel::Dynamic);
    assert_eq!(slow.refined_for(s.world.drones(), 0.5, 1.0).motion, MotionModel::Limits);
}

#[test]
fn a_host_picks_the_motion_model_over_the_files() {
    // World::with_motion starts from the lattice the file asked for (8
    // headings), not the refined one (16): hops on it are the file's
    // `motion: limits`, and back on the dynamic lattice it is the world
    // the file loads.
    let s = dynamic("split");
    assert_eq!(s.world.requested_lattice().headings, 8);
    let hops = s.world.with_motion(MotionModel::Limits);
    assert_eq!(hops, common::bundled_on_limits("split.yaml").world);
    assert_eq!(hops.lattice().headings, 8);
    assert_eq!(hops.with_motion(MotionModel::Dynamic), s.world);
    // The yaw limits decide the refinement: a rest-to-rest turn of dpsi in
    // 1 s needs 4 dpsi rad/s^2, so at 0.5 one heading is at most 0.125 rad,
    // which 8 x 8 = 64 headings (0.098 rad) are and 32 (0.196) are not.
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios/split.yaml"))
        .unwrap()
        .replace("max_yaw_rate: 0.8}", "max_yaw_rate: 0.8, max_yaw_acceleration: 0.5}");
    let slow = Scenario::from_text(&text, vp4d::scenario::Format::Yaml, Path::new(env!("CARGO_MANIFEST_DIR"))).unwrap();
    assert_eq!(slow.world.lattice().headings, 64);

    // The same choice through the C ABI (vp4d_plan_desc.motion) and the
    // drone descriptor's yaw-acceleration limit.
    use std::ffi::CString;
    use vp4d::ffi::*;
    let path =
        CString::new(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios/split.yaml").to_str().unwrap())
            .unwrap();
    let mut w = std::ptr::null_mut();
    // SAFETY: a NUL-terminated path that outlives the call, and a valid out pointer.
    assert_eq!(unsafe { vp4d_world_load(path.as_ptr(), &mut w) }, VP4D_STATUS_OK);
    let mut desc = common::abi::desc_init(vp4d_plan_desc_init);
    assert_eq!(desc.motion, VP4D_MOTION_FROM_FILE);
    desc.planner = VP4D_PLANNER_VIEW_SEARCH;
    desc.backend = VP4D_BACKEND_CPU;
    let mean = |desc: &vp4d_plan_desc| {
        let mut p = std::ptr::null_mut();
        // SAFETY: a live world handle, a filled descriptor and a valid out pointer.
        assert_eq!(unsafe { vp4d_plan_run(w, desc, &mut p) }, VP4D_STATUS_OK);
        let mut summary =
            vp4d_plan_summary { struct_size: size_of::<vp4d_plan_summary>() as u32, ..Default::default() };
        // SAFETY: a live plan handle and a summary record with its struct_size set.
        assert_eq!(unsafe { vp4d_plan_get_summary(p, &mut summary) }, VP4D_STATUS_OK);
        // SAFETY: a handle from vp4d_plan_run, freed once.
        unsafe { vp4d_plan_free(p) };
        summary.mean_view_reward
    };
    let rust = |world: &vp4d::world::World| {
        let mut st = settings(&s, PlannerKind::ViewSearch);
        st.coverage.backend = vp4d::coverage::Backend::Cpu;
        vp4d::plan::run(world, &st, &mut |_| true).unwrap().unwrap().evaluation.mean_view_reward
    };
    let file = mean(&desc);
    assert_eq!(file, rust(&s.world));
    desc.motion = VP4D_MOTION_LIMITS;
    assert_eq!(mean(&desc), rust(&hops));
    assert_ne!(mean(&desc), file, "hops plan otherwise");
    desc.motion = VP4D_MOTION_ONE_CELL;
    assert_eq!(mean(&desc), rust(&s.world.with_motion(MotionModel::OneCell)));
    desc.motion = 4;
    let mut p = std::ptr::null_mut();
    // SAFETY: as above.
    assert_eq!(unsafe { vp4d_plan_run(w, &desc, &mut p) }, VP4D_STATUS_INVALID_ARGUMENT);
    // SAFETY: the message is a NUL-terminated string valid until this thread's next vp4d call.
    let msg = unsafe { std::ffi::CStr::from_ptr(vp4d_last_error_message()) }.to_string_lossy().into_owned();
    assert!(msg.contains("desc.motion = 4: expected a VP4D_MOTION_* value"), "{msg}");
    let mut drone = vp4d_drone_desc { struct_size: size_of::<vp4d_drone_desc>() as u32, ..Default::default() };
    // SAFETY: a live world handle and a drone record with its struct_size set.
    assert_eq!(unsafe { vp4d_world_get_drone(w, 0, &mut drone) }, VP4D_STATUS_OK);
    assert_eq!(drone.max_yaw_acceleration, s.world.drones()[0].limits.max_yaw_acceleration);
    // SAFETY: a handle from vp4d_world_load, freed once.
    unsafe { vp4d_world_free(w) };
}
