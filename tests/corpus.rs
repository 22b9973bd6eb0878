//! Every GreedyPerspectives corpus file imports with the reference's conventions.

mod common;

use std::f64::consts::FRAC_PI_2;

use common::{EXPERIMENTS, FILES, corpus_dir};
use vp4d::Scenario;
use vp4d::scenario::PlannerMethod;
use vp4d::world::{ActorShape, BoxFaces, MotionModel, Profile, StartHeading};

/// Expected counts per experiment, read independently of vp4d (the `.npy`
/// parsed by hand, the YAML counted by eye): actors, drones in the planner
/// files, steps, cells at or above the 5 m drone altitude, occluding cells.
struct Expect {
    name: &'static str,
    actors: usize,
    drones: usize,
    steps: usize,
    obstacles_at_5m: usize,
    occluders: usize,
}

const EXPECT: [Expect; 5] = [
    Expect { name: "split", actors: 2, drones: 4, steps: 15, obstacles_at_5m: 71, occluders: 71 },
    Expect { name: "large", actors: 6, drones: 18, steps: 10, obstacles_at_5m: 0, occluders: 93 },
    Expect { name: "merge", actors: 2, drones: 4, steps: 17, obstacles_at_5m: 217, occluders: 236 },
    Expect { name: "corridor", actors: 2, drones: 2, steps: 17, obstacles_at_5m: 281, occluders: 281 },
    Expect { name: "forest", actors: 3, drones: 2, steps: 20, obstacles_at_5m: 142, occluders: 142 },
];

fn load(exp: &str, file: &str) -> Scenario {
    let path = corpus_dir().join(exp).join(format!("{file}.yaml"));
    Scenario::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn all_corpus_files_import_with_the_expected_counts() {
    if !common::have_corpus() {
        return;
    }
    let mut checked = 0;
    for e in &EXPECT {
        for file in FILES {
            let s = load(e.name, file);
            let w = &s.world;
            let what = format!("{}/{file}", e.name);
            assert_eq!(w.name(), what);
            assert_eq!(w.profile(), Profile::GreedyPerspectives, "{what}");
            assert_eq!((w.map().nx(), w.map().ny(), w.map().cell_size()), (30, 30, 1.0), "{what}");
            assert_eq!(w.map().obstacle_count(5.0), e.obstacles_at_5m, "{what}");
            assert_eq!(w.map().occluder_count(), e.occluders, "{what}");
            assert_eq!(w.actors().len(), e.actors, "{what}");
            assert_eq!(w.face_count(), 12 * e.actors, "{what}: 12 triangle faces per box actor");
            assert_eq!(w.time().horizon, e.steps, "{what}");
            assert_eq!(w.time().step, 0.3, "{what}");
            assert!(w.actors().iter().all(|a| a.trajectory().len() == e.steps), "{what}");
            let planner = s.planner.as_ref().expect("GP files carry planner settings");
            if file == "form" {
                assert_eq!(planner.method, PlannerMethod::Formation, "{what}");
                let f = planner.formation.expect("form.yaml has a formation block");
                assert_eq!(f.altitude, 5.0);
                assert_eq!(f.camera.tilt, 1.4);
                // Split's form.yaml lists its agents; the others leave the
                // drones to the formation planner.
                assert_eq!(w.drones().len(), if e.name == "split" { 4 } else { 0 }, "{what}");
            } else {
                assert_eq!(planner.method, PlannerMethod::Sequential, "{what}");
                assert_eq!(planner.inter_robot_constraints, file != "nocol", "{what}");
                assert_eq!(planner.iterations, if file == "rr" { 5 } else { 1 }, "{what}");
                assert_eq!(w.drones().len(), e.drones, "{what}");
            }
            for (d, drone) in w.drones().iter().enumerate() {
                let (i, j, _) = w.start_state(d);
                assert!(!w.map().is_obstacle(i, j, drone.start.z), "{what}: drone {d} starts in a free cell");
                assert_eq!(drone.start.z, 5.0);
                assert_eq!((drone.camera.focal_px, drone.camera.width, drone.camera.height), (2500.0, 4000, 3000));
            }
            checked += 1;
        }
    }
    // seq, nocol and rr (the 15 planner files) and the 5 formation files.
    assert_eq!(checked, 20);
}

#[test]
fn reference_conventions_are_reproduced() {
    if !common::have_corpus() {
        return;
    }
    let s = load("split", "seq");
    let w = &s.world;
    // Actors: 1 x 1 x 2.5 m boxes whatever the YAML geometry says (1 x 1 x 1).
    for a in w.actors() {
        assert_eq!(
            *a.shape(),
            ActorShape::Box { length: 1.0, width: 1.0, height: 2.5, faces: BoxFaces::GreedyPerspectives }
        );
        let area: f64 = a.faces().iter().map(|f| f.area()).sum();
        assert!((area - (4.0 * 2.5 + 2.0)).abs() < 1e-12);
        assert!(a.faces().iter().all(|f| f.triangles().len() == 1));
    }
    // Trajectory rows are [x, y, theta].
    let p = w.actors()[0].pose(3);
    assert_eq!((p.x, p.y, p.yaw), (18.0, 9.0, 0.3));
    // Yaw 0 looks along +y in the reference: native yaw = theta + pi/2.
    assert_eq!(w.drones()[0].start.yaw, FRAC_PI_2);
    assert_eq!(w.drones()[1].start.yaw, -1.0 + FRAC_PI_2);
    // Start cell = floor(x / g); heading truncated: trunc(-1 / (pi/4)) = -1 -> 7.
    assert_eq!(w.start_state(0), (15, 1, 0));
    assert_eq!(w.start_state(1), (12, 3, 7));
    assert_eq!(w.start_state(2), (19, 3, 2)); // theta 2: 2.546 -> 2
    assert_eq!(w.start_state(3), (16, 6, 3)); // theta 3.1415: 3.9998 -> 3, not 4
    // Lattice heading 0 sits at yaw pi/2 and the state's yaw is 2 pi k / K in the reference frame.
    let l = w.lattice();
    assert_eq!((l.headings, l.start_heading, l.motion), (8, StartHeading::Truncate, MotionModel::OneCell));
    assert!((l.yaw_of(2) - (FRAC_PI_2 + FRAC_PI_2)).abs() < 1e-12);
    assert_eq!(w.render_scale(), 0.1);
    // Cameras differ per drone (tilt 1.2 vs 1.4): they must not be shared.
    assert_eq!(w.drones()[0].camera.tilt, 1.2);
    assert_eq!(w.drones()[1].camera.tilt, 1.4);
}

#[test]
fn height_map_orientation_is_npy_i_j_for_cell_x_y() {
    if !common::have_corpus() {
        return;
    }
    // Corridor: walls span y in [10, 20) at every x except the gap x in [14, 16).
    let w = load("corridor", "seq").world;
    let m = w.map();
    for j in 10..20 {
        for i in 0..30 {
            assert_eq!(m.is_obstacle(i, j, 5.0), !(14..16).contains(&i), "cell ({i}, {j})");
        }
    }
    assert!(!m.is_obstacle(5, 5, 5.0));
    // Forest heights are fractional cells (times gridSize 1).
    let f = load("forest", "seq").world;
    assert!((f.map().max_height() - 9.90956222219497).abs() < 1e-12);
}

/// Whether a point lies strictly inside a cell that blocks the altitude `z`
/// (a point on a cell edge touches, but is not inside, the wall).
fn strictly_inside_obstacle(w: &vp4d::World, x: f64, y: f64, z: f64) -> bool {
    let m = w.map();
    let (fx, fy) = (x / m.cell_size(), y / m.cell_size());
    if fx.fract() == 0.0 || fy.fract() == 0.0 {
        return false;
    }
    m.cell_at(x, y).is_some_and(|(i, j)| m.is_obstacle(i, j, z))
}

#[test]
fn corridor_actors_walk_through_the_gap() {
    if !common::have_corpus() {
        return;
    }
    let w = load("corridor", "seq").world;
    for (a, actor) in w.actors().iter().enumerate() {
        let mut crossed = false;
        for (t, p) in actor.trajectory().iter().enumerate() {
            assert!(
                !strictly_inside_obstacle(&w, p.x, p.y, 5.0),
                "actor {a} at t={t} is inside a wall: ({}, {})",
                p.x,
                p.y
            );
            assert!(w.map().cell_at(p.x, p.y).is_some(), "actor {a} on the map");
            if (10.0..20.0).contains(&p.y) {
                assert!((14.0..=16.0).contains(&p.x), "actor {a} at t={t} is in the gap x in [14, 16]: {}", p.x);
                crossed = true;
            }
        }
        assert!(crossed, "actor {a} passes the walls");
        let (first, last) = (actor.pose(0), actor.pose(w.time().horizon - 1));
        assert!(first.y < 10.0 && last.y >= 20.0, "actor {a} goes from below the walls to above them");
    }
    for d in 0..w.drones().len() {
        let (i, j, _) = w.start_state(d);
        assert_eq!(w.map().height(i, j), 0.0, "drone {d} starts in a free cell");
    }
}

#[test]
fn every_start_configuration_loads() {
    if !common::have_corpus() {
        return;
    }
    for exp in EXPERIMENTS {
        let s = load(exp, "seq");
        let csv = corpus_dir().join(exp).join("starts.csv");
        let sets = vp4d::scenario::gp::start_configurations(&csv, s.world.drones().len()).unwrap();
        assert_eq!(sets.len(), 10, "{exp}: 10 start configurations");
        for (k, set) in sets.iter().enumerate() {
            let w = s.with_gp_starts(&csv, k).unwrap_or_else(|e| panic!("{exp} set {k}: {e}")).world;
            for (drone, start) in w.drones().iter().zip(set) {
                assert_eq!(drone.start, *start);
            }
        }
        assert!(s.with_gp_starts(&csv, 10).is_err());
    }
    // The stray space in `8,8 ,5,-1.5` (corridor) parses; theta -> native yaw.
    let corridor = vp4d::scenario::gp::start_configurations(&corpus_dir().join("corridor/starts.csv"), 2).unwrap();
    assert!(corridor.iter().flatten().any(|p| p.x == 8.0 && p.y == 8.0 && p.yaw == -1.5 + FRAC_PI_2));
}
