//! Receding-horizon replanning (`vp4d::live::replanner`): every tick answers
//! with a feasible plan (within its budget, or by its fallbacks), a tick on
//! unchanged observations is never worse than the shifted previous plan,
//! sliced work gives the one-call plan, views carry over exactly where the
//! actors' predictions did not change, the script predictor predicts the
//! script exactly and its uncertainty grows the keep-out, the safety filter
//! replaces a segment into an actor by one that keeps clear, commands
//! follow the plan and join from tick to tick, and bad observations are
//! refused with the field named, leaving the replanner usable.

mod common;

use std::path::Path;
use std::time::Duration;

use glam::DVec2;
use vp4d::Scenario;
use vp4d::coverage::CoverageEngine;
use vp4d::live::{ActorInput, Observation, OnlineSettings, PlanSource, Replanner, TickPlan};
use vp4d::plan::FreeSpace;
use vp4d::plan::{Lattice, PlannerKind, State, Trajectory, evaluate, state_velocity};
use vp4d::world::{DronePose, MotionModel, Pose2, WindowSpec, World};

/// The bundled worlds plan on the dynamic lattice; the corpus's on hops.
fn world(name: &str) -> World {
    match name {
        "split" | "merge" => common::bundled(&format!("{name}.yaml")).world,
        other => Scenario::load(common::corpus_dir().join(other)).unwrap().world,
    }
}

/// The script's poses over the window starting at world step `k`, held at
/// the script's end.
fn script(w: &World, k: usize, h: usize) -> Vec<Vec<Pose2>> {
    let last = w.time().horizon - 1;
    w.actors().iter().map(|a| (0..h).map(|i| a.pose((k + i).min(last))).collect()).collect()
}

fn obs(w: &World, k: usize, drones: &[DronePose], actors: ActorInput) -> Observation {
    Observation { time: k as f64 * w.time().step, drones: drones.to_vec(), velocities: Vec::new(), actors }
}

/// Checks `p` against the window it was planned on: every step of every
/// drone a lattice move allowed by the free space, and no inter-drone
/// conflict over the window.
fn assert_feasible(w: &World, k: usize, drones: &[DronePose], actors: &[Vec<Pose2>], p: &TickPlan) {
    let h = p.states[0].len();
    // The velocity each drone started the window with is its plan's first.
    let velocities: Vec<DVec2> = p.states.iter().enumerate().map(|(d, s)| state_velocity(w, d, s[0])).collect();
    let window = w
        .window(&WindowSpec { first_step: k, horizon: h, actors, drones, velocities: &velocities, margins: &[] })
        .unwrap();
    for (d, states) in p.states.iter().enumerate() {
        let lattice = Lattice::new(&window, d);
        let free = FreeSpace::new(&window, d);
        assert_eq!(states[0], lattice.start(), "drone {d} starts where it is");
        for (t, pair) in states.windows(2).enumerate() {
            let moved = lattice.actions().iter().any(|&a| lattice.apply(pair[0], a) == Some(pair[1]));
            assert!(moved, "drone {d} step {t}: {:?} -> {:?} is no lattice move", pair[0], pair[1]);
            assert!(free.allows(pair[1]), "drone {d} step {}: {:?} is not free", t + 1, pair[1]);
            assert!(!free.checks_moves() || free.allows_move(pair[0], pair[1]));
            if lattice.is_dynamic() {
                let seg = lattice.segment(pair[0], pair[1]);
                assert!(seg.within(&window.drones()[d].limits), "drone {d} step {t}: {seg:?} is beyond the limits");
                assert!(free.allows_segment(&seg, pair[0].t), "drone {d} step {t}: the segment is not clear");
            }
        }
        assert_eq!(p.poses[d].len(), h);
        assert_eq!(p.next[d], p.poses[d][1]);
    }
    let engine = CoverageEngine::new(&window, Default::default()).unwrap();
    let trs: Vec<Trajectory> = p
        .poses
        .iter()
        .enumerate()
        .map(|(d, poses)| Trajectory {
            drone: d,
            camera: window.drones()[d].camera,
            safety_radius: window.drones()[d].safety_radius,
            poses: poses.clone(),
            pitch: None,
            velocities: Some(p.states[d].iter().map(|&s| state_velocity(&window, d, s)).collect()),
        })
        .collect();
    let e = evaluate(&window, &engine, &trs).unwrap();
    assert_eq!(e.collisions, 0, "tick at step {k}: drones in conflict");
}

fn settings(w: &World, planner: PlannerKind, budget: Option<Duration>) -> OnlineSettings {
    OnlineSettings { planner, budget, ..OnlineSettings::new(w) }
}

#[test]
fn every_tick_returns_a_feasible_plan_with_or_without_budget() {
    if !common::have_corpus() {
        return;
    }
    for (name, planner) in [
        ("split", PlannerKind::ViewSearch),
        ("merge", PlannerKind::ViewSearch),
        ("split/seq.yaml", PlannerKind::Sequential),
        ("corridor/seq.yaml", PlannerKind::CoordinatedSearch),
    ] {
        let w = world(name);
        let h = 8;
        // A budget of zero forces the fallbacks from the second tick on.
        for budget in [None, Some(Duration::ZERO)] {
            let mut r = Replanner::new(&w, OnlineSettings { horizon: h, ..settings(&w, planner, budget) }).unwrap();
            let mut drones: Vec<DronePose> = w.drones().iter().map(|d| d.start).collect();
            let mut sources = Vec::new();
            for k in 0..w.time().horizon - 1 {
                let actors = script(&w, k, h);
                let p = r.tick(obs(&w, k, &drones, ActorInput::Predicted(actors.clone())), None).unwrap().clone();
                assert_feasible(&w, k, &drones, &actors, &p);
                if budget.is_none() {
                    // Planned, or the shifted plan where it scored more.
                    assert!(!p.stats.budget_exhausted && !p.stats.sources.contains(&PlanSource::Myopic));
                }
                sources.extend(p.stats.sources.iter().copied());
                drones = p.next.clone();
            }
            if budget.is_some() && planner != PlannerKind::CoordinatedSearch {
                assert!(sources.iter().all(|&s| s != PlanSource::Planned), "{name}: nothing planned without budget");
                assert!(sources.contains(&PlanSource::Shifted), "{name}: the warm start is used");
            }
        }
    }
}

#[test]
fn consecutive_ticks_join_into_one_flight_within_the_limits() {
    // On the dynamic lattice each tick starts at the velocity the last
    // tick planned for the state the drone flew to: flying every tick's
    // first step is one chain of primitives, continuous in velocity and
    // within the limits. A replanner that planned each window from rest
    // would break the chain wherever a drone was moving.
    let w = world("split");
    assert_eq!(w.lattice().motion, MotionModel::Dynamic);
    let h = 8;
    let mut r =
        Replanner::new(&w, OnlineSettings { horizon: h, ..settings(&w, PlannerKind::ViewSearch, None) }).unwrap();
    let mut drones: Vec<DronePose> = w.drones().iter().map(|d| d.start).collect();
    let mut last: Option<TickPlan> = None;
    let mut moving = 0;
    for k in 0..w.time().horizon - 1 {
        let p = r.tick(obs(&w, k, &drones, ActorInput::Predicted(script(&w, k, h))), None).unwrap().clone();
        for (d, states) in p.states.iter().enumerate() {
            if let Some(q) = &last {
                assert_eq!(states[0], State { t: 0, ..q.states[d][1] }, "tick {k}, drone {d}: the flight breaks");
            }
            let seg = Lattice::new(&w, d).segment(states[0], states[1]);
            assert!(seg.within(&w.drones()[d].limits), "tick {k}, drone {d}: {seg:?}");
            moving += usize::from((states[1].vi, states[1].vj) != (0, 0));
        }
        drones = p.next.clone();
        last = Some(p);
    }
    assert!(moving > 0, "the drones fly on at speed between ticks");
}

#[test]
fn unchanged_observations_give_the_shifted_plan_or_better() {
    if !common::have_corpus() {
        return;
    }
    // A twin replanner fed the same ticks has the same previous plan
    // (planning is deterministic); given no time for the last tick it
    // answers with that plan shifted, which the planned tick must match or
    // beat on the same window.
    let w = world("split");
    let h = 10;
    let new = || Replanner::new(&w, settings(&w, PlannerKind::ViewSearch, None)).unwrap();
    let mut planned = new();
    let mut history: Vec<Observation> = Vec::new();
    let mut drones: Vec<DronePose> = w.drones().iter().map(|d| d.start).collect();
    let mut better = 0;
    for k in 0..w.time().horizon - 1 {
        let o = obs(&w, k, &drones, ActorInput::Predicted(script(&w, k, h)));
        let a = planned.tick(o.clone(), None).unwrap().clone();
        if k > 0 {
            let mut twin = new();
            for before in &history {
                twin.tick(before.clone(), None).unwrap();
            }
            let b = twin.tick(o.clone(), Some(Duration::ZERO)).unwrap().clone();
            assert!(b.stats.sources.iter().all(|&s| s == PlanSource::Shifted), "step {k}: {:?}", b.stats.sources);
            let (ra, rb): (f64, f64) = (a.view_rewards.iter().sum(), b.view_rewards.iter().sum());
            assert!(ra >= rb, "step {k}: replanned {ra} < shifted {rb}");
            better += (ra > rb) as usize;
        }
        history.push(o);
        drones = a.next.clone();
    }
    assert!(better > 0, "replanning finds something better at least once");
}

#[test]
fn sliced_steps_give_the_same_plan_as_one_tick() {
    if !common::have_corpus() {
        return;
    }
    let w = world("merge");
    let mut whole = Replanner::new(&w, settings(&w, PlannerKind::ViewSearch, None)).unwrap();
    let mut sliced = Replanner::new(&w, settings(&w, PlannerKind::ViewSearch, None)).unwrap();
    let mut drones: Vec<DronePose> = w.drones().iter().map(|d| d.start).collect();
    for k in 0..6 {
        let o = obs(&w, k, &drones, ActorInput::Observed(script(&w, k, 1).into_iter().map(|p| p[0]).collect()));
        let a = whole.tick(o.clone(), None).unwrap().clone();
        sliced.observe(o).unwrap();
        let mut calls = 0;
        loop {
            calls += 1;
            assert!(sliced.in_progress());
            if sliced.step(1).unwrap() {
                break;
            }
            assert!(calls < 100);
        }
        assert_eq!(calls, w.drones().len(), "one drone per unit of work");
        let b = sliced.plan().unwrap();
        assert_eq!((&a.states, &a.poses, &a.view_rewards), (&b.states, &b.poses, &b.view_rewards), "step {k}");
        drones = a.next.clone();
    }
}

#[test]
fn views_carry_over_exactly_where_predictions_did_not_change() {
    if !common::have_corpus() {
        return;
    }
    let w = world("split");
    let h = 10;
    let mut r = Replanner::new(&w, settings(&w, PlannerKind::ViewSearch, None)).unwrap();
    let drones: Vec<DronePose> = w.drones().iter().map(|d| d.start).collect();
    let first = r.tick(obs(&w, 0, &drones, ActorInput::Predicted(script(&w, 0, h))), None).unwrap().clone();
    assert_eq!(first.stats.views_reused, 0);
    let next = first.next.clone();
    let second = r.tick(obs(&w, 1, &next, ActorInput::Predicted(script(&w, 1, h))), None).unwrap().clone();
    assert!(second.stats.views_reused > 0, "the script did not change: views carry over");
    // Moving every actor 1 m invalidates every carried view.
    let moved: Vec<Vec<Pose2>> = script(&w, 2, h)
        .into_iter()
        .map(|a| a.into_iter().map(|p| Pose2::new(p.x + 1.0, p.y, p.yaw)).collect())
        .collect();
    let third = r.tick(obs(&w, 2, &second.next, ActorInput::Predicted(moved)), None).unwrap().clone();
    assert_eq!(third.stats.views_reused, 0);
    assert!(third.stats.views_rendered > 0);
    // A tolerance of 1.5 m takes them as unchanged.
    let mut lax =
        Replanner::new(&w, OnlineSettings { reuse_tolerance: 1.5, ..settings(&w, PlannerKind::ViewSearch, None) })
            .unwrap();
    lax.tick(obs(&w, 0, &drones, ActorInput::Predicted(script(&w, 0, h))), None).unwrap();
    let shifted: Vec<Vec<Pose2>> = script(&w, 1, h)
        .into_iter()
        .map(|a| a.into_iter().map(|p| Pose2::new(p.x + 1.0, p.y, p.yaw)).collect())
        .collect();
    assert!(lax.tick(obs(&w, 1, &next, ActorInput::Predicted(shifted)), None).unwrap().stats.views_reused > 0);
}

#[test]
fn the_script_predictor_predicts_the_script_and_errors_grow_the_keep_out() {
    let w = world("split");
    let h = 6;
    let mut st = settings(&w, PlannerKind::ViewSearch, None);
    st.horizon = h;
    let mut r = Replanner::new(&w, st.clone()).unwrap();
    let mut drones: Vec<DronePose> = w.drones().iter().map(|d| d.start).collect();
    // On their marks: the script itself, with no uncertainty.
    for k in 0..4 {
        let now: Vec<Pose2> = w.actors().iter().map(|a| a.pose(k)).collect();
        let p = r.tick(obs(&w, k, &drones, ActorInput::Observed(now)), None).unwrap().clone();
        assert_eq!(p.predicted, script(&w, k, h), "tick {k}: the script ahead");
        assert!(p.sigmas.iter().flatten().all(|&s| s == 0.0), "tick {k}: {:?}", p.sigmas);
        drones.clone_from(&p.next);
    }
    // Off them by an offset that changes: the errors are scored and the
    // uncertainty grows with the look-ahead (never less further ahead).
    let mut r = Replanner::new(&w, st).unwrap();
    let mut drones: Vec<DronePose> = w.drones().iter().map(|d| d.start).collect();
    let mut last = None;
    for k in 0..6 {
        let off = 0.6 * (k as f64 * 1.3).sin();
        let now: Vec<Pose2> = w.actors().iter().map(|a| a.pose(k)).map(|p| Pose2 { x: p.x + off, ..p }).collect();
        let p = r.tick(obs(&w, k, &drones, ActorInput::Observed(now)), None).unwrap().clone();
        for s in &p.sigmas {
            assert_eq!(s[0], 0.0);
            assert!(s.windows(2).all(|x| x[1] >= x[0]), "{s:?}");
        }
        drones.clone_from(&p.next);
        last = Some(p);
    }
    let p = last.unwrap();
    assert!(p.sigmas.iter().all(|s| s[1] > 0.05), "scored errors: {:?}", p.sigmas);
    // The keep-out the tick planned with is the safety radius plus 3
    // sigmas (at most 3 m more): no drone state inside it.
    for (d, states) in p.states.iter().enumerate() {
        for (t, s) in states.iter().enumerate().skip(1) {
            let q = p.poses[d][t];
            for (a, actor) in w.actors().iter().enumerate() {
                let c = p.predicted[a][t];
                let need = actor.safety_radius() + (3.0 * p.sigmas[a][t]).min(3.0) + w.drones()[d].safety_radius;
                let c0 = (q.x - c.x).hypot(q.y - c.y);
                let cell = w.map().cell_size();
                // The free space judges cell centres (the pose is one).
                assert!(
                    c0 >= need - 1e-9 || p.stats.sources[d] != PlanSource::Planned,
                    "drone {d} step {t} {s:?}: {c0} < {need} ({cell})"
                );
            }
        }
    }
}

#[test]
fn the_safety_filter_replaces_a_segment_into_an_actor_by_one_that_keeps_clear() {
    let w = world("split");
    let h = 5;
    let st = settings(&w, PlannerKind::ViewSearch, None);
    let step = w.time().step;
    let drones: Vec<DronePose> = w.drones().iter().map(|d| d.start).collect();
    let d0 = drones[0];
    // Two ticks: the caller's own predictions hold every actor still, but
    // the observations show actor 0 walking at the first drone (1 m/s,
    // 2.5 m away at the second tick): its observed velocity says it comes
    // inside the keep-out within the step.
    let far: Vec<Pose2> = w.actors().iter().map(|a| a.pose(0)).collect();
    let toward = |t: f64| Pose2::new(d0.x + 3.5 - t, d0.y, std::f64::consts::PI);
    for filter in [false, true] {
        let mut r = Replanner::new(&w, OnlineSettings { horizon: h, safety_filter: filter, ..st.clone() }).unwrap();
        let mut plan = None;
        for k in 0..2 {
            let mut p: Vec<Vec<Pose2>> = far.iter().map(|&q| vec![q; h]).collect();
            p[0] = vec![toward(k as f64 * step); h];
            // Held still in the prediction: the planner does not expect it.
            let o = Observation {
                time: k as f64 * step,
                drones: drones.clone(),
                velocities: Vec::new(),
                actors: ActorInput::Predicted(p),
            };
            plan = Some(r.tick(o, None).unwrap().clone());
        }
        let p = plan.unwrap();
        // Where actor 0 runs over the next step, against the drone's flight.
        let lattice_r = w.actors()[0].safety_radius() + w.drones()[0].safety_radius;
        let min_clear = (1..=20)
            .map(|i| {
                let tau = step * i as f64 / 20.0;
                let c = p.command(0, tau).unwrap();
                let a = toward(step + tau);
                (c.position.x - a.x).hypot(c.position.y - a.y) - lattice_r
            })
            .fold(f64::INFINITY, f64::min);
        if filter {
            assert!(p.stats.filtered[0], "the filter replaced drone 0's segment");
            assert!(min_clear >= 0.0, "the replacement keeps clear of the running actor: {min_clear}");
        } else {
            assert!(!p.stats.filtered.iter().any(|&f| f));
        }
    }
}

#[test]
fn commands_follow_the_plan_and_join_from_tick_to_tick() {
    let w = world("split");
    let mut r = Replanner::new(&w, settings(&w, PlannerKind::ViewSearch, None)).unwrap();
    let step = w.time().step;
    let mut drones: Vec<DronePose> = w.drones().iter().map(|d| d.start).collect();
    let mut velocities = vec![DVec2::ZERO; drones.len()];
    let mut before: Option<Vec<vp4d::live::Command>> = None;
    for k in 0..5 {
        let now: Vec<Pose2> = w.actors().iter().map(|a| a.pose(k)).collect();
        let o = Observation {
            time: k as f64 * step,
            drones: drones.clone(),
            velocities: velocities.clone(),
            actors: ActorInput::Observed(now),
        };
        let p = r.tick(o, None).unwrap().clone();
        for d in 0..drones.len() {
            let c0 = p.command(d, 0.0).unwrap();
            let pose = p.poses[d][0];
            assert!((c0.position.x - pose.x).abs() < 1e-9 && (c0.position.y - pose.y).abs() < 1e-9);
            if let Some(b) = &before {
                // Where the last tick's command ended, at its velocity.
                assert!((b[d].position - c0.position).length() < 1e-9, "tick {k} drone {d}: position jumps");
                assert!((b[d].velocity - c0.velocity).length() < 1e-9, "tick {k} drone {d}: velocity jumps");
            }
            let lim = w.drones()[d].limits;
            for i in 0..=20 {
                let c = p.command(d, step * i as f64 / 20.0).unwrap();
                assert!(c.velocity.length() <= lim.max_speed * (1.0 + 1e-6), "speed {}", c.velocity.length());
                assert!(c.acceleration.length() <= lim.max_acceleration * (1.0 + 1e-6));
                assert!(c.yaw_rate.abs() <= lim.max_yaw_rate * (1.0 + 1e-6));
            }
            assert!(p.command(d, -0.1).is_none() && p.command(d, 100.0).is_none());
        }
        let ends: Vec<_> = (0..drones.len()).map(|d| p.command(d, step).unwrap()).collect();
        drones = ends.iter().map(|c| DronePose::new(c.position.x, c.position.y, c.position.z, c.yaw)).collect();
        velocities = ends.iter().map(|c| c.velocity.truncate()).collect();
        before = Some(ends);
    }
}

#[test]
fn bad_observations_are_refused_and_the_replanner_goes_on() {
    if !common::have_corpus() {
        return;
    }
    let w = world("split");
    let h = 10;
    let mut r = Replanner::new(&w, settings(&w, PlannerKind::ViewSearch, None)).unwrap();
    let drones: Vec<DronePose> = w.drones().iter().map(|d| d.start).collect();
    let good = r.tick(obs(&w, 0, &drones, ActorInput::Predicted(script(&w, 0, h))), None).unwrap().clone();
    let now: Vec<Pose2> = script(&w, 1, 1).into_iter().map(|a| a[0]).collect();
    let cases: Vec<(Observation, &str)> = vec![
        (
            Observation {
                time: f64::NAN,
                drones: good.next.clone(),
                velocities: Vec::new(),
                actors: ActorInput::Observed(now.clone()),
            },
            "time = NaN",
        ),
        (
            Observation {
                time: 0.0,
                drones: good.next.clone(),
                velocities: Vec::new(),
                actors: ActorInput::Observed(now.clone()),
            },
            "after the last",
        ),
        (
            Observation {
                time: 1.0,
                drones: good.next[..2].to_vec(),
                velocities: Vec::new(),
                actors: ActorInput::Observed(now.clone()),
            },
            "drones = 2 poses",
        ),
        (
            Observation {
                time: 1.0,
                drones: {
                    let mut d = good.next.clone();
                    d[1].x = f64::NAN;
                    d
                },
                velocities: Vec::new(),
                actors: ActorInput::Observed(now.clone()),
            },
            "drones[1].start[0] = NaN",
        ),
        (
            Observation {
                time: 1.0,
                drones: good.next.clone(),
                velocities: Vec::new(),
                actors: ActorInput::Observed(now[..1].to_vec()),
            },
            "actors = 1 poses",
        ),
        (
            Observation {
                time: 1.0,
                drones: good.next.clone(),
                velocities: Vec::new(),
                actors: ActorInput::Observed(vec![Pose2::new(f64::INFINITY, 1.0, 0.0), now[1]]),
            },
            "actors[0][0] = inf",
        ),
        (
            Observation {
                time: 1.0,
                drones: good.next.clone(),
                velocities: Vec::new(),
                actors: ActorInput::Predicted(script(&w, 1, h - 1)),
            },
            "actors[0].poses = 9 poses",
        ),
        (
            Observation {
                time: 1.0,
                drones: good.next.clone(),
                velocities: Vec::new(),
                actors: ActorInput::Predicted({
                    let mut s = script(&w, 1, h);
                    s[1][4] = Pose2::new(-50.0, 3.0, 0.0);
                    s
                }),
            },
            "actors[1].poses[4] = (-50, 3): outside the map",
        ),
    ];
    for (o, want) in cases {
        let e = r.tick(o, None).unwrap_err();
        assert!(e.to_string().contains(want), "{e} should say {want:?}");
        assert_eq!(r.plan().unwrap(), &good, "a refused tick leaves the last plan");
        assert!(!r.in_progress());
    }
    // Still usable.
    let p = r.tick(obs(&w, 1, &good.next, ActorInput::Observed(now)), None).unwrap();
    assert_eq!(p.time, w.time().step);
    assert!(matches!(r.step(1).unwrap_err().to_string(), s if s.contains("observe first")));
    // Settings are checked.
    for (s, want) in [
        (OnlineSettings { horizon: 1, ..OnlineSettings::new(&w) }, "horizon = 1"),
        (OnlineSettings { planner: PlannerKind::Formation, ..OnlineSettings::new(&w) }, "planner = formation"),
        (OnlineSettings { reuse_tolerance: -1.0, ..OnlineSettings::new(&w) }, "reuse_tolerance = -1"),
    ] {
        assert!(Replanner::new(&w, s).unwrap_err().to_string().contains(want), "{want}");
    }
}

#[test]
fn a_drone_boxed_in_by_the_drones_before_it_goes_first_instead_of_failing() {
    // Found by the simulator: on the bottleneck at 1 m deviation, seed 13,
    // drone 1 had no feasible trajectory behind drone 0's plan at ticks 6
    // and 7 and the tick failed. Now it is planned first and nobody falls
    // back, holds or collides.
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios/bottleneck.yaml");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_vp4d"))
        .args([
            "simulate",
            file.to_str().unwrap(),
            "--deviation",
            "1",
            "--seed",
            "13",
            "--budget-ms",
            "inf",
            "--json",
            "-",
        ])
        .env("VP4D_GPU", "off")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["failed_ticks"].as_array().map(Vec::len), Some(0), "{}", v["failed_ticks"]);
    assert_eq!(v["fallback_plans"], 0);
    assert_eq!(v["collisions"], 0);
}
