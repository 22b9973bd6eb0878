//! Planning against set meshes: cells blocked by the triangles within the
//! drone's clearance at its altitude (against a brute-force point–triangle
//! oracle written here), a bridge deck that a height map blocks and a mesh
//! lets the drone fly under, thin walls that no straight move crosses, and
//! height-map worlds planning exactly as before.

mod common;

use glam::{DVec2, DVec3};
use vp4d::plan::{FreeSpace, MESH_MIN_CLEARANCE};
use vp4d::plan::{Lattice, PlanSettings, PlannerKind, State};
use vp4d::world::{
    ActorShape, ActorSpec, BoxFaces, Camera, Drone, DronePose, HeightMap, LatticeSpec, MotionLimits, MotionModel,
    Pose2, SetMesh, StartHeading, TimeGrid, TrajectoryExtend, World,
};

// ---------------------------------------------------------------- oracle

/// Distance from `p` to the segment `ab`.
fn point_segment(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let u = if len2 > 0.0 { ((p - a).dot(ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
    p.distance(a + ab * u)
}

/// Distance from `p` to the (two-sided, closed) triangle `abc`: the plane
/// distance when `p` projects inside it, else the nearest edge.
fn point_triangle(p: DVec3, [a, b, c]: [DVec3; 3]) -> f64 {
    let n = (b - a).cross(c - a);
    let n2 = n.length_squared();
    let edges = point_segment(p, a, b).min(point_segment(p, b, c)).min(point_segment(p, c, a));
    if n2 == 0.0 {
        return edges;
    }
    let h = (p - a).dot(n) / n2;
    let q = p - n * h;
    let inside = [(a, b), (b, c), (c, a)].iter().all(|&(u, v)| (v - u).cross(q - u).dot(n) >= 0.0);
    if inside { (h * n2.sqrt()).abs() } else { edges }
}

fn oracle(tris: &[[DVec3; 3]], p: DVec3) -> f64 {
    tris.iter().map(|&t| point_triangle(p, t)).fold(f64::INFINITY, f64::min)
}

/// The smallest oracle distance over `n` evenly spaced points of the
/// segment `ab` (ends included): never below the segment's true distance,
/// and at most half the spacing above it.
fn sampled_segment(tris: &[[DVec3; 3]], a: DVec3, b: DVec3, n: usize) -> f64 {
    (0..n).map(|k| oracle(tris, a.lerp(b, k as f64 / (n - 1) as f64))).fold(f64::INFINITY, f64::min)
}

#[test]
fn the_oracle_is_a_distance() {
    let t = [DVec3::ZERO, DVec3::X, DVec3::Y];
    assert!((point_triangle(DVec3::new(0.2, 0.2, 3.0), t) - 3.0).abs() < 1e-12);
    assert!((point_triangle(DVec3::new(0.2, 0.2, -3.0), t) - 3.0).abs() < 1e-12);
    assert!((point_triangle(DVec3::new(-1.0, 0.5, 0.0), t) - 1.0).abs() < 1e-12);
    assert!((point_triangle(DVec3::new(1.0, 1.0, 0.0), t) - 0.5f64.sqrt()).abs() < 1e-12);
    assert!((point_triangle(DVec3::new(2.0, -1.0, 1.0), t) - 3f64.sqrt()).abs() < 1e-12);
}

// ---------------------------------------------------------------- worlds

/// The 12 triangles of the axis-aligned box from `lo` to `hi`.
fn slab(lo: DVec3, hi: DVec3) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let v: Vec<DVec3> = (0..8)
        .map(|k| {
            DVec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            )
        })
        .collect();
    let quads = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]];
    let t = quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
    (v, t)
}

/// The vertical rectangle at `x` from `y0` to `y1`, up to `z1`: two triangles.
fn wall(x: f64, y0: f64, y1: f64, z1: f64) -> SetMesh {
    let v = vec![DVec3::new(x, y0, 0.0), DVec3::new(x, y1, 0.0), DVec3::new(x, y1, z1), DVec3::new(x, y0, z1)];
    SetMesh::new("wall", v, vec![[0, 1, 2], [0, 2, 3]])
}

struct Spec {
    nx: usize,
    ny: usize,
    heights: Vec<f64>,
    meshes: Vec<SetMesh>,
    horizon: usize,
    motion: MotionModel,
    start: DronePose,
    radius: f64,
    actor: DVec2,
}

fn build(s: Spec) -> World {
    try_build(s).unwrap()
}

fn try_build(s: Spec) -> vp4d::Result<World> {
    let map = HeightMap::new(s.nx, s.ny, 1.0, DVec2::ZERO, s.heights).unwrap();
    let b = World::builder(map, TimeGrid { horizon: s.horizon, step: 1.0 })
        .lattice(LatticeSpec {
            headings: 4,
            heading_zero_yaw: 0.0,
            start_heading: StartHeading::Nearest,
            motion: s.motion,
        })
        .render_scale(0.05)
        .actor(ActorSpec {
            name: None,
            shape: ActorShape::Box { length: 0.5, width: 0.6, height: 1.8, faces: BoxFaces::Sides },
            trajectory: vec![Pose2::new(s.actor.x, s.actor.y, 0.0); s.horizon],
            extend: TrajectoryExtend::Exact,
            safety_radius: 0.0,
            placements: None,
        })
        .drone(Drone {
            name: String::new(),
            start: s.start,
            camera: Camera::new(500.0, 640, 480, 1.2),
            limits: MotionLimits::new(2.3, 1.6),
            safety_radius: s.radius,
        });
    s.meshes.into_iter().fold(b, |b, m| b.mesh(m)).build()
}

fn triangles(w: &World) -> Vec<[DVec3; 3]> {
    w.set().world_triangles().collect()
}

fn plan_states(w: &World, kind: PlannerKind) -> Vec<State> {
    let settings = PlanSettings::new(w, kind);
    let p = vp4d::plan::run(w, &settings, &mut |_| true).unwrap().unwrap();
    p.states.unwrap().remove(0)
}

fn position(w: &World, s: State) -> DVec3 {
    Lattice::new(w, 0).position(s)
}

/// Every state and every move of `states` keeps `r` from every set
/// triangle, by the oracle (moves by dense sampling).
fn assert_clear(w: &World, states: &[State], r: f64) {
    let tris = triangles(w);
    for s in states {
        let d = oracle(&tris, position(w, *s));
        assert!(d >= r, "state {s:?} is {d} m from a triangle (clearance {r})");
    }
    for m in states.windows(2) {
        let (a, b) = (position(w, m[0]), position(w, m[1]));
        let d = sampled_segment(&tris, a, b, 400);
        assert!(d >= r, "move {:?} -> {:?} passes {d} m from a triangle (clearance {r})", m[0], m[1]);
    }
}

const PLANNERS: [PlannerKind; 3] = [PlannerKind::Sequential, PlannerKind::ViewSearch, PlannerKind::Myopic];

// ---------------------------------------------------------------- bridge

/// A 12 x 3 corridor with a bridge deck over cells x in [4, 8) from z = 4
/// to 4.5, the drone at z = 3 on the near side, the actor on the far side:
/// the only way to the actor is under the deck. `height_map`: the deck as
/// height-map cells (boxes from the ground to 4.5) instead of a mesh.
fn bridge(height_map: bool) -> World {
    let (nx, ny) = (12, 3);
    let mut heights = vec![0.0; nx * ny];
    let mut meshes = Vec::new();
    if height_map {
        for i in 4..8 {
            for j in 0..ny {
                heights[i * ny + j] = 4.5;
            }
        }
    } else {
        let (v, t) = slab(DVec3::new(4.0, -0.5, 4.0), DVec3::new(8.0, 3.5, 4.5));
        meshes.push(SetMesh::new("deck", v, t));
    }
    build(Spec {
        nx,
        ny,
        heights,
        meshes,
        horizon: 12,
        motion: MotionModel::OneCell,
        start: DronePose::new(0.5, 1.5, 3.0, 0.0),
        radius: 0.4,
        actor: DVec2::new(10.5, 1.5),
    })
}

#[test]
fn a_drone_flies_under_a_bridge_deck_that_a_height_map_blocks() {
    let (hm, mesh) = (bridge(true), bridge(false));
    let (free_hm, free_mesh) = (FreeSpace::new(&hm, 0), FreeSpace::new(&mesh, 0));
    for i in 4..8u16 {
        for j in 0..3u16 {
            let s = State { i, j, k: 0, t: 0, ..Default::default() };
            assert!(!free_hm.allows(s), "the height-map deck blocks {s:?}");
            assert!(free_mesh.allows(s), "1 m under the mesh deck is free: {s:?}");
        }
    }
    // The rule looks at the drone's altitude: 0.2 m under the deck is within
    // the 0.4 m radius.
    let mut high = bridge(false);
    high = high.with_drone_starts(&[DronePose::new(0.5, 1.5, 3.8, 0.0)]).unwrap();
    let free_high = FreeSpace::new(&high, 0);
    assert!((4..8).all(|i| !free_high.allows(State { i, j: 1, k: 0, t: 0, ..Default::default() })));
    assert!(free_high.allows(State { i: 2, j: 1, k: 0, t: 0, ..Default::default() }));

    for kind in PLANNERS {
        let blocked = plan_states(&hm, kind);
        assert!(blocked.iter().all(|s| s.i < 4), "{kind:?}: the height-map deck walls the drone in: {blocked:?}");
        let under = plan_states(&mesh, kind);
        assert!(under.iter().any(|s| (4..8).contains(&s.i)), "{kind:?}: {under:?}");
        // The myopic baseline is greedy in time and may stop under the deck.
        if kind != PlannerKind::Myopic {
            assert!(under.iter().any(|s| s.i >= 8), "{kind:?}: the drone reaches the actor's side: {under:?}");
        }
        assert_clear(&mesh, &under, 0.4);
    }
}

// ---------------------------------------------------------------- walls

/// A 6 x 3 world cut at x = 3 (between the cell centres 2.5 and 3.5) by a
/// thin wall across its whole width, or, with `door`, with a gap for
/// y in [1, 2]; the drone on the near side, the actor on the far side.
fn walled(door: bool, radius: f64) -> World {
    let meshes = if door {
        vec![wall(3.0, -0.5, 1.0, 10.0), wall(3.0, 2.0, 3.5, 10.0)]
    } else {
        vec![wall(3.0, -0.5, 3.5, 10.0)]
    };
    build(Spec {
        nx: 6,
        ny: 3,
        heights: vec![0.0; 18],
        meshes,
        horizon: 8,
        motion: MotionModel::OneCell,
        start: DronePose::new(0.5, 1.5, 3.0, 0.0),
        radius,
        actor: DVec2::new(5.5, 1.5),
    })
}

#[test]
fn no_move_crosses_a_thin_wall_between_free_cells() {
    for radius in [0.3, 0.0] {
        let w = walled(false, radius);
        let free = FreeSpace::new(&w, 0);
        for j in 0..3 {
            // Both sides are free: only the move check stops the drone.
            assert!(
                free.allows(State { i: 2, j, k: 0, t: 0, ..Default::default() })
                    && free.allows(State { i: 3, j, k: 0, t: 0, ..Default::default() })
            );
            for dj in (-1..=1).filter(|dj| (0..3).contains(&(j as i32 + dj))) {
                assert!(!free.allows_offset(2, j as usize, 1, dj), "radius {radius}: (2, {j}) by (1, {dj})");
                assert!(!free.allows_offset(3, j as usize, -1, dj), "radius {radius}: (3, {j}) by (-1, {dj})");
            }
            assert!(free.allows_offset(1, j as usize, 1, 0) && free.allows_offset(4, j as usize, 1, 0));
        }
        for kind in PLANNERS {
            let states = plan_states(&w, kind);
            assert!(states.iter().all(|s| s.i <= 2), "radius {radius}, {kind:?}: {states:?}");
            assert_clear(&w, &states, radius.max(MESH_MIN_CLEARANCE));
        }
    }
}

#[test]
fn a_drone_passes_a_doorway_that_clears_its_radius() {
    let w = walled(true, 0.3);
    let free = FreeSpace::new(&w, 0);
    // Straight through the middle of the 1 m gap: 0.5 m from its edges.
    assert!(free.allows_offset(2, 1, 1, 0));
    // Diagonally through its edge, or straight into the wall beside it.
    assert!(!free.allows_offset(2, 0, 1, 1) && !free.allows_offset(2, 2, 1, -1));
    assert!(!free.allows_offset(2, 0, 1, 0) && !free.allows_offset(2, 2, 1, 0));
    for kind in PLANNERS {
        let states = plan_states(&w, kind);
        // The myopic baseline is greedy in time: the door is not on its way.
        if kind != PlannerKind::Myopic {
            assert!(states.iter().any(|s| s.i >= 3), "{kind:?}: through the door: {states:?}");
        }
        assert_clear(&w, &states, 0.3);
    }
}

// ---------------------------------------------------------------- oracle

#[test]
fn blocked_cells_and_moves_match_a_brute_force_oracle() {
    let mut seed = 7u64;
    let mut rnd = |lo: f64, hi: f64| lo + (hi - lo) * common::lcg(&mut seed);
    let (nx, ny, z, r) = (9, 8, 3.0, 0.6);
    let meshes: Vec<SetMesh> = (0..6)
        .map(|m| {
            let v: Vec<DVec3> = (0..6).map(|_| DVec3::new(rnd(1.5, 9.0), rnd(0.0, 8.0), rnd(0.0, 6.0))).collect();
            SetMesh::new(format!("m{m}"), v, vec![[0, 1, 2], [3, 4, 5], [0, 2, 4]])
        })
        .collect();
    let tris: Vec<[DVec3; 3]> = meshes.iter().flat_map(|m| m.world_triangles().collect::<Vec<_>>()).collect();
    let start = DronePose::new(0.5, 4.5, z, 0.0);
    assert!(oracle(&tris, DVec3::new(start.x, start.y, start.z)) > r, "the start must be clear");
    let w = build(Spec {
        nx,
        ny,
        heights: vec![0.0; nx * ny],
        meshes,
        horizon: 3,
        motion: MotionModel::Limits,
        start,
        radius: r,
        actor: DVec2::new(0.5, 0.5),
    });
    let free = FreeSpace::new(&w, 0);
    let cell = |i: usize, j: usize| State { i: i as u16, j: j as u16, k: 0, t: 0, ..Default::default() };
    let at = |i: usize, j: usize| DVec3::new(i as f64 + 0.5, j as f64 + 0.5, z);
    let (mut blocked, mut open, mut near) = (0, 0, 0);
    for i in 0..nx {
        for j in 0..ny {
            if (i, j) == (0, 0) {
                continue; // the actor's cell, blocked by its radius
            }
            let d = oracle(&tris, at(i, j));
            if (d - r).abs() < 1e-4 {
                near += 1; // f32 rounding may decide
                continue;
            }
            assert_eq!(free.allows(cell(i, j)), d >= r, "cell ({i}, {j}) is {d} m from the set");
            if d >= r { open += 1 } else { blocked += 1 }
        }
    }
    assert!(blocked >= 5 && open >= 20 && near <= 2, "blocked {blocked}, open {open}, near {near}");

    // Moves between free cells: never allowed within the radius (the
    // sampled distance is never below the true one); refused ones come
    // within the radius plus the split bound (half a per cent of a cell)
    // plus the sampling's half spacing.
    let lattice = Lattice::new(&w, 0);
    let mut offsets: Vec<(i32, i32)> =
        lattice.actions().iter().map(|a| (a.di, a.dj)).filter(|&o| o != (0, 0)).collect();
    offsets.sort();
    offsets.dedup();
    assert!(offsets.contains(&(2, 1)), "{offsets:?}");
    let (mut allowed, mut refused) = (0, 0);
    let n = 800;
    for i in 0..nx {
        for j in 0..ny {
            if !free.allows(cell(i, j)) {
                continue;
            }
            for &(di, dj) in &offsets {
                let (ti, tj) = (i as i64 + di as i64, j as i64 + dj as i64);
                if ti < 0
                    || tj < 0
                    || ti >= nx as i64
                    || tj >= ny as i64
                    || !free.allows(cell(ti as usize, tj as usize))
                {
                    continue;
                }
                let (a, b) = (at(i, j), at(ti as usize, tj as usize));
                let d = sampled_segment(&tris, a, b, n);
                if free.allows_offset(i, j, di, dj) {
                    assert!(d >= r - 1e-5, "({i}, {j}) by ({di}, {dj}) allowed at {d} m");
                    allowed += 1;
                } else {
                    let slack = 0.005 + a.distance(b) / (2 * (n - 1)) as f64 + 1e-5;
                    assert!(d < r + slack, "({i}, {j}) by ({di}, {dj}) refused at {d} m");
                    refused += 1;
                }
            }
        }
    }
    assert!(allowed >= 50 && refused >= 10, "allowed {allowed}, refused {refused}");
}

// ---------------------------------------------------------------- height maps

#[test]
fn height_map_worlds_plan_as_before() {
    if !common::have_corpus() {
        return;
    }
    // Figures of corpus split/seq, made by the planners before set meshes
    // (main at e1adfec, `vp4d plan ... --json`).
    let s = vp4d::Scenario::load(common::corpus_dir().join("split/seq.yaml")).unwrap();
    assert!(s.world.set().is_empty());
    let free = FreeSpace::new(&s.world, 0);
    let m = s.world.map();
    for i in 0..m.nx() {
        for j in 0..m.ny() {
            for di in -3..=3 {
                for dj in -3..=3 {
                    assert!(free.allows_offset(i, j, di, dj), "no move check without meshes");
                }
            }
        }
    }
    for (kind, mean) in [
        (PlannerKind::Sequential, 5669.432546040083),
        (PlannerKind::ViewSearch, 5636.80066438939),
        (PlannerKind::Myopic, 3414.173803653989),
    ] {
        let mut settings = vp4d::setup::plan_settings(&s).unwrap();
        settings.planner = kind;
        let p = vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap().unwrap();
        assert_eq!(p.evaluation.mean_view_reward, mean, "{kind:?}");
    }
}

/// A drone that starts inside a closed building (issue 13's known gap: the
/// free space knows the set by distance only, so a building's inside looks
/// free) is refused; the same box wound inwards is a room to fly in.
#[test]
fn a_drone_starting_inside_a_closed_building_is_refused_but_a_room_is_not() {
    let (v, t) = slab(DVec3::new(2.0, 2.0, 0.0), DVec3::new(8.0, 8.0, 6.0));
    let volume: f64 =
        t.iter().map(|&[a, b, c]| v[a as usize].dot(v[b as usize].cross(v[c as usize]))).sum::<f64>() / 6.0;
    assert!((volume.abs() - 216.0).abs() < 1e-9, "{volume}");
    let flip = |t: &[[u32; 3]]| t.iter().map(|&[a, b, c]| [a, c, b]).collect::<Vec<_>>();
    let (outwards, inwards) = if volume > 0.0 { (t.clone(), flip(&t)) } else { (flip(&t), t.clone()) };
    // The actor stands 4 m east of the room, where a drone films it best
    // from about x = 8.5, just past the room's east wall (x = 8): a wall that
    // did not hold would let the drone out within its six steps.
    let world = |meshes: Vec<SetMesh>, start: DronePose| {
        try_build(Spec {
            nx: 14,
            ny: 10,
            heights: vec![0.0; 140],
            meshes,
            horizon: 6,
            motion: MotionModel::Limits,
            start,
            radius: 0.2,
            actor: DVec2::new(12.0, 5.5),
        })
    };
    let house = |tris: Vec<[u32; 3]>| vec![SetMesh::new("house", v.clone(), tris)];
    let inside = DronePose::new(6.5, 5.5, 3.0, 0.0);
    let e = world(house(outwards.clone()), inside).unwrap_err();
    assert_eq!(e.field(), "drones[0].start", "{e}");
    assert!(e.message().contains("inside the set mesh 'house' (meshes[0])"), "{e}");
    // Outside the same building, and inside the room, the start is fine.
    world(house(outwards), DronePose::new(9.5, 9.5, 3.0, 0.0)).unwrap();
    let room = world(house(inwards), inside).unwrap();
    // In the room the drone plans, and stays within its walls, clear of them.
    let states = plan_states(&room, PlannerKind::Sequential);
    for s in &states {
        let p = position(&room, *s);
        assert!(p.x > 2.0 && p.x < 8.0 && p.y > 2.0 && p.y < 8.0, "{p}");
    }
    assert_clear(&room, &states, 0.2);
    // Without the room the same drone leaves that square for the actor.
    let open = world(Vec::new(), inside).unwrap();
    let out = plan_states(&open, PlannerKind::Sequential).iter().map(|s| position(&open, *s)).any(|p| p.x > 8.0);
    assert!(out, "without walls the drone should fly past x = 8 towards the actor");
}
