//! The bundled glTF street (`examples/scenes/street.glb`): its generator
//! writes exactly the checked-in bytes, it loads standalone with the roles
//! its nodes give, the drones may fly under its footbridge and nowhere
//! through it, and the CLI plans and queries it with no other file.

use std::path::{Path, PathBuf};
use std::process::Command;

use glam::DVec3;
use vp4d::Scenario;
use vp4d::plan::FreeSpace;
use vp4d::plan::State;

fn scenes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes")
}

fn street() -> Scenario {
    Scenario::load(scenes().join("street.glb")).unwrap_or_else(|e| panic!("{e}"))
}

fn vp4d(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_vp4d")).args(args).env("VP4D_GPU", "off").output().expect("run vp4d")
}

#[test]
fn the_generator_writes_the_checked_in_street() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("street.glb");
    let status = Command::new("python3").arg(scenes().join("make_street.py")).arg(&out).status().expect("python3");
    assert!(status.success());
    let fresh = std::fs::read(&out).unwrap();
    let bundled = std::fs::read(scenes().join("street.glb")).unwrap();
    assert!(fresh == bundled, "examples/scenes/street.glb is not what make_street.py writes: regenerate it");
}

#[test]
fn the_street_loads_standalone_with_its_roles() {
    let s = street();
    let w = &s.world;
    let names = |it: Vec<&str>| it.into_iter().map(String::from).collect::<Vec<_>>();
    assert_eq!(names(w.actors().iter().map(|a| a.name()).collect()), ["Walker.A", "Walker.B"]);
    assert_eq!(names(w.drones().iter().map(|d| d.name.as_str()).collect()), ["Cam.A", "Cam.B"]);
    assert_eq!(
        names(w.set().meshes().iter().map(|m| m.name.as_str()).collect()),
        ["Buildings.South.0", "Buildings.North.0", "Arch.0", "Footbridge.0", "Tree.0"]
    );
    // The file's 368 triangles less the walkers' shared mesh (4 boxes of 10).
    assert_eq!(w.set().triangle_count(), 368 - 40, "the walkers' triangles are actors, not set");
    // 10 s of animation every 0.5 s (the scene's extras say 0.5).
    assert_eq!((w.time().horizon, w.time().step), (21, 0.5));
    // The walkers are where make_street.py keys them: Walker.A at (-14, -2)
    // at t = 0 and (6, 1.5) at 10 s.
    let a = &w.actors()[0];
    let (p0, p1) = (a.pose(0), a.pose(20));
    assert!((p0.x + 14.0).abs() < 1e-4 && (p0.y + 2.0).abs() < 1e-4, "{p0:?}");
    assert!((p1.x - 6.0).abs() < 1e-4 && (p1.y - 1.5).abs() < 1e-4, "{p1:?}");
    // The cameras: 4 m up, 70 degrees from straight down, 2000 px focal.
    for (d, x, yaw) in [(0, -22.0, 0.0), (1, 22.0, std::f64::consts::PI)] {
        let dr = &w.drones()[d];
        assert!((dr.start.x - x).abs() < 1e-4 && (dr.start.z - 4.0).abs() < 1e-4, "{:?}", dr.start);
        let dyaw = (dr.start.yaw - yaw).rem_euclid(std::f64::consts::TAU);
        assert!(dyaw.min(std::f64::consts::TAU - dyaw) < 1e-5, "{:?}", dr.start);
        assert!((dr.camera.tilt - 70f64.to_radians()).abs() < 1e-5);
        assert!((dr.camera.focal_px - 2000.0).abs() < 1e-3);
    }
}

#[test]
fn drones_fly_under_the_footbridge_but_not_through_its_pillars_or_into_the_buildings() {
    let s = street();
    let w = &s.world;
    let m = w.map();
    let d = &w.drones()[0];
    let free = FreeSpace::new(w, 0);
    assert!(free.checks_moves(), "a mesh world checks moves against thin walls");
    let cell = |x: f64, y: f64| m.cell_at(x, y).unwrap();
    let state = |(i, j): (usize, usize)| State { i: i as u16, j: j as u16, k: 0, t: 0, ..Default::default() };
    // The cells drone 0 can reach from its start with one-cell moves (its
    // lattice's: 2 m/s over 0.5 s steps is one 1 m cell), through the free
    // space's own cell and move checks.
    let start = cell(d.start.x, d.start.y);
    let mut reached = vec![false; m.nx() * m.ny()];
    let mut queue = std::collections::VecDeque::from([start]);
    reached[start.0 * m.ny() + start.1] = true;
    while let Some((i, j)) = queue.pop_front() {
        for (di, dj) in [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)] {
            let (ni, nj) = (i as i64 + di, j as i64 + dj);
            if ni < 0 || nj < 0 || ni >= m.nx() as i64 || nj >= m.ny() as i64 {
                continue;
            }
            let n = (ni as usize, nj as usize);
            if !reached[n.0 * m.ny() + n.1] && free.allows(state(n)) && free.allows_offset(i, j, di as i32, dj as i32) {
                reached[n.0 * m.ny() + n.1] = true;
                queue.push_back(n);
            }
        }
    }
    let reachable = |x: f64, y: f64| {
        let (i, j) = cell(x, y);
        reached[i * m.ny() + j]
    };
    // Under the deck (6 m up; the drone at 4 m with its 0.5 m radius clears
    // it), on both sides of it, and on to Cam.B's side of the street.
    assert!(reachable(0.5, 3.5) && reachable(0.5, -3.5), "under the footbridge");
    assert!(reachable(20.5, 5.5), "along the street past the bridge");
    // A pillar's cell is blocked; a building's inside is out of reach (a
    // closed mesh's inside is far from its walls, so only the move check
    // keeps drones out: no move crosses a wall).
    assert!(!free.allows(state(cell(0.5, 7.5))), "the pillar");
    assert!(!reachable(0.5, -12.5) && !reachable(12.5, 14.5), "inside a building");
    // Every reachable cell keeps the safety radius from every set triangle
    // (parry's distance, independently of how the free space decided).
    for i in 0..m.nx() {
        for j in 0..m.ny() {
            let c = m.cell_center(i, j);
            if reached[i * m.ny() + j] {
                assert!(w.set().distance(DVec3::new(c.x, c.y, d.start.z)) >= d.safety_radius, "cell ({i}, {j})");
            }
        }
    }
}

#[test]
fn the_cli_validates_plans_and_queries_the_street_alone() {
    let glb = scenes().join("street.glb");
    let glb = glb.to_str().unwrap();
    let out = vp4d(&["validate", glb]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("Walker.A") && text.contains("Cam.B"), "{text}");

    let out =
        vp4d(&["query", glb, "--drone", "0", "--t", "0", "--pose", "-22,-2,4,0", "--render-scale", "0.1", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let q: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let faces = q["faces"].as_array().unwrap_or_else(|| panic!("{q}"));
    let pixels: f64 = faces.iter().map(|f| f["pixels"].as_f64().unwrap()).sum();
    assert!(pixels > 0.0, "Walker.A is in front of Cam.A at t = 0: {q}");

    let dir = tempfile::tempdir().unwrap();
    let out = vp4d(&["plan", glb, "--out", dir.path().to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("plan.json")).unwrap()).unwrap();
    let rewards = plan["view_reward_per_step"].as_array().unwrap_or_else(|| panic!("{plan}"));
    assert_eq!(rewards.len(), 21);
    assert!(rewards.iter().any(|r| r.as_f64().unwrap() > 0.0));
    for png in ["topdown.png", "views.png", "reward.png"] {
        assert!(dir.path().join(png).is_file(), "{png}");
    }
}
