//! Set-mesh occluders in the CPU coverage renderers: against the same set as
//! a height map, against an independent per-pixel ray cast, and the fast
//! renderer against the reference on arches, overhangs and triangle soups.

mod common;

use common::pinhole::{EDGE, Pinhole, ray_triangle as hit};

use common::lcg;
use glam::{DVec2, DVec3};
use vp4d::coverage::{BACKGROUND, CoverageEngine, CoverageImage, CoverageOptions, OCCLUDER, Query, Renderer};
use vp4d::world::{
    ActorShape, ActorSpec, BoxFaces, Camera, Drone, DronePose, HeightMap, MotionLimits, Pose2, SetMesh, TimeGrid,
    TrajectoryExtend, World,
};

// ---------------------------------------------------------------- worlds

const SIDE: usize = 40;

/// A 40 x 40 m set of 1 m cells centred on the origin.
fn map(cells: &[(usize, usize, f64)]) -> HeightMap {
    let mut h = vec![0.0; SIDE * SIDE];
    for &(i, j, z) in cells {
        h[i * SIDE + j] = z;
    }
    HeightMap::new(SIDE, SIDE, 1.0, DVec2::new(-20.0, -20.0), h).unwrap()
}

/// The box of cell (i, j) of [`map`].
fn cell_box(i: usize, j: usize, h: f64) -> (DVec3, DVec3) {
    let lo = DVec3::new(-20.0 + i as f64, -20.0 + j as f64, 0.0);
    (lo, DVec3::new(lo.x + 1.0, lo.y + 1.0, h))
}

fn camera(tilt: f64) -> Camera {
    Camera::new(500.0, 800, 600, tilt)
}

fn actor(path: &[(f64, f64, f64)], shape: ActorShape) -> ActorSpec {
    ActorSpec {
        name: None,
        shape,
        trajectory: path.iter().map(|&(x, y, yaw)| Pose2::new(x, y, yaw)).collect(),
        extend: TrajectoryExtend::Exact,
        safety_radius: 0.0,
        placements: None,
    }
}

fn slab() -> ActorShape {
    ActorShape::Box { length: 0.5, width: 1.0, height: 1.8, faces: BoxFaces::Sides }
}

fn column() -> ActorShape {
    ActorShape::Cylinder { sides: 8, radius: 0.4, height: 1.7 }
}

fn world(map: HeightMap, meshes: Vec<SetMesh>, actors: Vec<ActorSpec>) -> World {
    let horizon = actors.first().map_or(1, |a| a.trajectory.len());
    let mut b = World::builder(map, TimeGrid { horizon, step: 1.0 });
    for a in actors {
        b = b.actor(a);
    }
    for m in meshes {
        b = b.mesh(m);
    }
    b.drone(Drone {
        name: String::new(),
        start: DronePose::new(-19.5, -19.5, 30.0, 0.0),
        camera: camera(1.2),
        limits: MotionLimits::new(1.0, 1.0),
        safety_radius: 0.0,
    })
    .build()
    .unwrap()
}

fn engine(w: &World, scale: f64, renderer: Renderer) -> CoverageEngine {
    CoverageEngine::new(
        w,
        CoverageOptions { render_scale: Some(scale), renderer, threads: Some(1), ..Default::default() },
    )
    .unwrap()
}

/// A mesh builder: quads and triangles with per-triangle winding chosen by
/// `seed` (occluders are two-sided, so winding must not matter).
struct Mesh {
    vertices: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    seed: u64,
}

impl Mesh {
    fn new(seed: u64) -> Mesh {
        Mesh { vertices: Vec::new(), triangles: Vec::new(), seed }
    }

    fn tri(&mut self, a: DVec3, b: DVec3, c: DVec3) {
        let n = self.vertices.len() as u32;
        self.vertices.extend([a, b, c]);
        self.triangles.push(if lcg(&mut self.seed) < 0.5 { [n, n + 1, n + 2] } else { [n, n + 2, n + 1] });
    }

    fn quad(&mut self, a: DVec3, b: DVec3, c: DVec3, d: DVec3) {
        self.tri(a, b, c);
        self.tri(a, c, d);
    }

    /// An axis-aligned box as 12 triangles (10 without its bottom).
    fn cuboid(&mut self, lo: DVec3, hi: DVec3, bottom: bool) {
        let p = |x: f64, y: f64, z: f64| DVec3::new(x, y, z);
        let (x0, y0, z0, x1, y1, z1) = (lo.x, lo.y, lo.z, hi.x, hi.y, hi.z);
        self.quad(p(x0, y0, z1), p(x1, y0, z1), p(x1, y1, z1), p(x0, y1, z1));
        if bottom {
            self.quad(p(x0, y0, z0), p(x1, y0, z0), p(x1, y1, z0), p(x0, y1, z0));
        }
        self.quad(p(x0, y0, z0), p(x1, y0, z0), p(x1, y0, z1), p(x0, y0, z1));
        self.quad(p(x0, y1, z0), p(x1, y1, z0), p(x1, y1, z1), p(x0, y1, z1));
        self.quad(p(x0, y0, z0), p(x0, y1, z0), p(x0, y1, z1), p(x0, y0, z1));
        self.quad(p(x1, y0, z0), p(x1, y1, z0), p(x1, y1, z1), p(x1, y0, z1));
    }

    /// A round arch across x = `x`, spanning y in [y0, y1], `depth` thick
    /// along x, on two pillars; the ring's inner radius is half the span.
    fn arch(&mut self, x: f64, (y0, y1): (f64, f64), spring: f64, depth: f64, thick: f64, segments: usize) {
        let (xa, xb) = (x - depth / 2.0, x + depth / 2.0);
        let r_in = (y1 - y0) / 2.0;
        let r_out = r_in + thick;
        let yc = (y0 + y1) / 2.0;
        self.cuboid(DVec3::new(xa, y0 - thick, 0.0), DVec3::new(xb, y0, spring), true);
        self.cuboid(DVec3::new(xa, y1, 0.0), DVec3::new(xb, y1 + thick, spring), true);
        let at = |r: f64, a: f64, x: f64| DVec3::new(x, yc - r * a.cos(), spring + r * a.sin());
        for s in 0..segments {
            let (a0, a1) = (
                std::f64::consts::PI * s as f64 / segments as f64,
                std::f64::consts::PI * (s + 1) as f64 / segments as f64,
            );
            self.quad(at(r_in, a0, xa), at(r_in, a1, xa), at(r_in, a1, xb), at(r_in, a0, xb));
            self.quad(at(r_out, a0, xa), at(r_out, a1, xa), at(r_out, a1, xb), at(r_out, a0, xb));
            for x in [xa, xb] {
                self.quad(at(r_in, a0, x), at(r_in, a1, x), at(r_out, a1, x), at(r_out, a0, x));
            }
        }
    }

    fn build(self, name: &str) -> SetMesh {
        SetMesh::new(name, self.vertices, self.triangles)
    }
}

/// A random pose looking roughly at one of `targets` (so that most views
/// see an actor), its eye more than `clear` from every box of `boxes`.
fn random_query(seed: &mut u64, targets: &[DVec2], boxes: &[(DVec3, DVec3)], clear: f64, horizon: usize) -> Query {
    loop {
        let eye = DVec3::new(lcg(seed) * 36.0 - 18.0, lcg(seed) * 36.0 - 18.0, 0.3 + lcg(seed) * 12.0);
        let near_box = boxes.iter().any(|(lo, hi)| {
            let d = (*lo - eye).max(eye - *hi).max(DVec3::ZERO);
            d.length() <= clear
        });
        if near_box {
            continue;
        }
        let target = targets[(lcg(seed) * targets.len() as f64) as usize];
        let to = target - eye.truncate();
        let yaw = to.y.atan2(to.x) + (lcg(seed) - 0.5) * 1.2;
        // Tilt from the optical axis pointing at the target's middle.
        let tilt = (to.length().atan2(eye.z - 0.9) + (lcg(seed) - 0.5) * 0.6).clamp(0.0, 2.0);
        let t = (lcg(seed) * horizon as f64) as usize;
        return Query { camera: camera(tilt), pose: DronePose::new(eye.x, eye.y, eye.z, yaw), t };
    }
}

fn counts(images: &[CoverageImage]) -> Vec<Vec<u32>> {
    images.iter().map(|i| i.raw_counts().to_vec()).collect()
}

// ---------------------------------------------------------------- boxes as meshes

#[test]
fn boxes_given_as_meshes_count_like_the_same_height_map() {
    let mut seed = 0xb0c5;
    // Random buildings (some adjacent, some tall) away from the actors.
    let spots = [(-6.0, 2.0), (4.0, -5.0), (9.0, 8.0), (-12.0, -9.0)];
    let mut cells = Vec::new();
    while cells.len() < 70 {
        let (i, j) = ((lcg(&mut seed) * SIDE as f64) as usize, (lcg(&mut seed) * SIDE as f64) as usize);
        let (lo, hi) = cell_box(i, j, 0.0);
        let near_actor =
            spots.iter().any(|&(x, y)| x > lo.x - 1.5 && x < hi.x + 1.5 && y > lo.y - 1.5 && y < hi.y + 1.5);
        if near_actor || cells.iter().any(|&(a, b, _)| (a, b) == (i, j)) {
            continue;
        }
        // Quarter metres: exactly representable, like the map's heights.
        cells.push((i, j, 0.25 * (2.0 + (lcg(&mut seed) * 30.0).floor())));
    }
    let actors = || {
        spots
            .iter()
            .enumerate()
            .map(|(k, &(x, y))| actor(&[(x, y, 0.3 * k as f64)], if k % 2 == 0 { slab() } else { column() }))
            .collect::<Vec<_>>()
    };
    let mut mesh = Mesh::new(5);
    let boxes: Vec<(DVec3, DVec3)> = cells.iter().map(|&(i, j, h)| cell_box(i, j, h)).collect();
    for (k, &(lo, hi)) in boxes.iter().enumerate() {
        mesh.cuboid(lo, hi, k % 2 == 0);
    }
    let as_map = world(map(&cells), vec![], actors());
    let as_mesh = world(map(&[]), vec![mesh.build("blocks")], actors());
    let open = world(map(&[]), vec![], actors());
    assert_eq!(as_mesh.set().triangle_count(), 35 * 12 + 35 * 10);

    let targets: Vec<DVec2> = spots.iter().map(|&(x, y)| DVec2::new(x, y)).collect();
    // Eyes clear of the boxes by more than the near plane can reach within
    // the field of view, where a height-map box would be drawn from inside.
    let queries: Vec<Query> = (0..500).map(|_| random_query(&mut seed, &targets, &boxes, 0.5, 1)).collect();
    let by_map = counts(&engine(&as_map, 0.5, Renderer::Fast).query_many(&queries).unwrap());
    let by_mesh = counts(&engine(&as_mesh, 0.5, Renderer::Fast).query_many(&queries).unwrap());
    let by_mesh_ref = counts(&engine(&as_mesh, 0.5, Renderer::Reference).query_many(&queries).unwrap());
    let unoccluded = counts(&engine(&open, 0.5, Renderer::Fast).query_many(&queries).unwrap());
    let (mut seen, mut occluded) = (0, 0);
    for (k, q) in queries.iter().enumerate() {
        assert_eq!(by_mesh[k], by_map[k], "view {k} {q:?}: meshes vs height map, per face");
        assert_eq!(by_mesh_ref[k], by_mesh[k], "view {k} {q:?}: reference vs fast on meshes");
        let total = |c: &[u32]| c.iter().map(|&n| n as u64).sum::<u64>();
        seen += (total(&by_map[k]) > 0) as usize;
        occluded += (total(&by_map[k]) < total(&unoccluded[k])) as usize;
    }
    assert!(seen > 300, "most views see an actor ({seen} of 500)");
    assert!(occluded > 50, "many views have an actor partly hidden ({occluded} of 500)");
}

// ---------------------------------------------------------------- fast == reference

fn arch_and_overhang_world(horizon: usize) -> World {
    let mut m = Mesh::new(11);
    m.arch(0.0, (-1.5, 1.5), 2.0, 1.0, 0.6, 12);
    m.arch(-6.0, (2.0, 5.0), 1.0, 0.5, 0.3, 7);
    // A floating overhang, an open tilted roof (one quad) and a bridge deck.
    m.cuboid(DVec3::new(3.0, -4.0, 2.4), DVec3::new(7.0, 0.0, 2.7), true);
    m.quad(
        DVec3::new(-4.0, -6.0, 3.0),
        DVec3::new(-1.0, -6.0, 3.0),
        DVec3::new(-1.0, -3.0, 4.5),
        DVec3::new(-4.0, -3.0, 4.5),
    );
    m.cuboid(DVec3::new(-10.0, 6.0, 3.0), DVec3::new(10.0, 8.0, 3.3), false);
    let walk = |x0: f64, y0: f64, dx: f64, dy: f64| {
        (0..horizon).map(|t| (x0 + dx * t as f64, y0 + dy * t as f64, 0.4)).collect::<Vec<_>>()
    };
    world(
        map(&[(25, 25, 3.0), (25, 26, 5.0), (12, 30, 2.0)]),
        vec![m.build("arches")],
        vec![
            actor(&walk(-1.5, 0.0, 1.0, 0.0), slab()),
            actor(&walk(5.0, -2.0, 0.0, -0.5), column()),
            actor(&walk(-5.0, 7.0, 1.5, 0.0), slab()),
            actor(&walk(-6.0, 3.5, 0.0, 0.2), column()),
        ],
    )
}

fn soup_world(seed: u64, n: usize) -> World {
    let mut seed = seed;
    let mut m = Mesh::new(seed);
    let mut r = |lo: f64, hi: f64| lo + (hi - lo) * lcg(&mut seed);
    let mut tris = Vec::new();
    while tris.len() < n {
        let c = DVec3::new(r(-15.0, 15.0), r(-15.0, 15.0), r(0.0, 6.0));
        let a = c + DVec3::new(r(-2.0, 2.0), r(-2.0, 2.0), r(-1.5, 1.5));
        let b = c + DVec3::new(r(-2.0, 2.0), r(-2.0, 2.0), r(-1.5, 1.5));
        tris.push((c, a, b));
    }
    for (a, b, c) in tris {
        m.tri(a, b, c);
    }
    world(
        map(&[(20, 20, 1.5), (30, 10, 4.0)]),
        vec![m.build("soup")],
        vec![
            actor(&[(0.0, 0.0, 0.2), (0.5, 0.2, 0.3)], slab()),
            actor(&[(6.0, -3.0, 1.0), (6.0, -2.0, 1.0)], column()),
            actor(&[(-7.0, 5.0, 2.0), (-7.5, 5.0, 2.0)], slab()),
        ],
    )
}

fn assert_fast_equals_reference(name: &str, w: &World, queries: &[Query], scale: f64) {
    let fast = engine(w, scale, Renderer::Fast).query_many(queries).unwrap();
    let reference = engine(w, scale, Renderer::Reference).query_many(queries).unwrap();
    let mut seen = 0;
    for (k, (a, b)) in fast.iter().zip(&reference).enumerate() {
        assert_eq!(a.raw_counts(), b.raw_counts(), "{name}: view {k} {:?}", queries[k]);
        seen += (a.total_pixels() > 0.0) as usize;
    }
    assert!(seen * 3 > queries.len(), "{name}: a third of the views see an actor ({seen} of {})", queries.len());
}

fn actor_targets(w: &World) -> Vec<DVec2> {
    w.actors().iter().map(|a| DVec2::new(a.pose(0).x, a.pose(0).y)).collect()
}

#[test]
fn fast_equals_the_reference_under_arches_and_overhangs() {
    let w = arch_and_overhang_world(3);
    let mut seed = 0xa2c4;
    // Eyes anywhere, inside the arches' masonry and under the decks included:
    // meshes need no inside test.
    let queries: Vec<Query> = (0..400).map(|_| random_query(&mut seed, &actor_targets(&w), &[], 0.0, 3)).collect();
    assert_fast_equals_reference("arches", &w, &queries, 0.5);
    let queries: Vec<Query> = (0..60).map(|_| random_query(&mut seed, &actor_targets(&w), &[], 0.0, 3)).collect();
    assert_fast_equals_reference("arches at full scale", &w, &queries, 1.0);
}

#[test]
fn fast_equals_the_reference_in_triangle_soups() {
    for (k, n) in [(1u64, 60), (2, 300), (3, 1500)] {
        let w = soup_world(k, n);
        let mut seed = 0x50 + k;
        let queries: Vec<Query> = (0..300).map(|_| random_query(&mut seed, &actor_targets(&w), &[], 0.0, 2)).collect();
        assert_fast_equals_reference(&format!("soup of {n}"), &w, &queries, 0.5);
    }
}

#[test]
fn a_camera_inside_a_closed_mesh_sees_its_inner_faces() {
    let mut m = Mesh::new(3);
    m.cuboid(DVec3::new(-3.0, -3.0, 0.0), DVec3::new(3.0, 3.0, 4.0), true);
    let w = world(map(&[]), vec![m.build("room")], vec![actor(&[(1.0, 0.0, 0.0)], slab())]);
    let seen_in_room = DronePose::new(-2.0, 0.0, 1.5, 0.0);
    let outside = DronePose::new(-6.0, 0.0, 1.5, 0.0);
    for r in [Renderer::Fast, Renderer::Reference] {
        let e = engine(&w, 0.5, r);
        // Inside the room the actor is in plain view; the walls hide it from outside.
        assert!(e.query(&camera(1.5), &seen_in_room, 0).unwrap().total_pixels() > 1000.0, "{r:?}");
        assert_eq!(e.query(&camera(1.5), &outside, 0).unwrap().total_pixels(), 0.0, "{r:?}");
    }
    // The walls fill the rest of the frame: every pixel is the actor or a wall.
    let img = engine(&w, 0.5, Renderer::Fast).id_image(&camera(1.5), &seen_in_room, 0).unwrap();
    assert!(img.owners.iter().all(|&o| o != BACKGROUND));
}

// ---------------------------------------------------------------- ray-cast oracle

const NEAR: f64 = vp4d::coverage::DEFAULT_NEAR;

/// Per pixel: the owner the ray cast finds (a global face, `OCCLUDER` or
/// `BACKGROUND`) and whether the pixel is too close to call (its centre
/// within `EDGE` of a triangle's edge in front of the winner, or two owners
/// tied within f32 depth precision).
fn ray_cast(w: &World, occluders: &[[DVec3; 3]], rays: &Pinhole, t: usize) -> (Vec<u32>, Vec<bool>) {
    // Actor triangles facing the eye (outward winding: the renderers cull
    // back faces of actors), with their global face index.
    let mut actor_tris = Vec::new();
    let mut face = 0u32;
    for a in w.actors() {
        for f in 0..a.faces().len() {
            for v in a.world_triangles(f, t) {
                if (v[1] - v[0]).cross(v[2] - v[0]).dot(rays.eye - v[0]) > 0.0 {
                    actor_tris.push((v, face));
                }
            }
            face += 1;
        }
    }
    let mut owners = vec![BACKGROUND; rays.w * rays.h];
    let mut unsure = vec![false; rays.w * rays.h];
    for j in 0..rays.h {
        for i in 0..rays.w {
            let d = rays.dir(i, j);
            // (depth, owner, edge margin) of every hit beyond the near plane.
            let hits = occluders
                .iter()
                .filter_map(|v| hit(rays.eye, d, v).map(|(z, m)| (z, OCCLUDER, m)))
                .chain(actor_tris.iter().filter_map(|(v, f)| hit(rays.eye, d, v).map(|(z, m)| (z, *f, m))))
                .filter(|h| h.0 >= NEAR);
            let mut best: Option<(f64, u32)> = None;
            let mut all = Vec::new();
            for (z, owner, margin) in hits {
                all.push((z, owner, margin));
                if margin < EDGE {
                    continue; // decided below
                }
                // Nearest wins; ties go to occluders (the largest code), then lower faces.
                let better = match best {
                    None => true,
                    Some((bz, bo)) => z < bz || (z == bz && (owner == OCCLUDER || (bo != OCCLUDER && owner < bo))),
                };
                if better {
                    best = Some((z, owner));
                }
            }
            let k = j * rays.w + i;
            if let Some((_, o)) = best {
                owners[k] = o;
            }
            let bz = best.map_or(f64::INFINITY, |b| b.0);
            unsure[k] = all.iter().any(|&(z, owner, margin)| {
                (margin < EDGE && z <= bz * (1.0 + 1e-6)) || (owner != owners[k] && (z - bz).abs() <= 1e-6 * bz)
            });
            if unsure[k] && std::env::var_os("DEBUG_UNSURE").is_some() {
                eprintln!("{i} {j}: best {best:?} hits {all:?}");
            }
        }
    }
    (owners, unsure)
}

/// Every set triangle of the world plus its height-map boxes as triangles:
/// the oracle's occluders.
fn oracle_occluders(w: &World) -> Vec<[DVec3; 3]> {
    let mut tris: Vec<[DVec3; 3]> = w.set().world_triangles().collect();
    let m = w.map();
    let mut boxes = Mesh::new(0);
    for i in 0..m.nx() {
        for j in 0..m.ny() {
            if m.height(i, j) > 0.0 {
                let (lo, hi) = cell_box(i, j, m.height(i, j));
                boxes.cuboid(lo, hi, false);
            }
        }
    }
    tris.extend(boxes.build("map").world_triangles());
    tris
}

/// Compares both renderers with the ray cast on one view; returns the
/// pixels the actors show.
fn agree_with_ray_cast(name: &str, w: &World, cam: &Camera, pose: &DronePose, scale: f64) -> u32 {
    let rays = Pinhole::new(cam, pose, scale);
    let (owners, unsure) = ray_cast(w, &oracle_occluders(w), &rays, 0);
    let faces = w.face_count();
    let mut oracle = vec![0u32; faces];
    for &o in &owners {
        if (o as usize) < faces {
            oracle[o as usize] += 1;
        }
    }
    let unsure_px = unsure.iter().filter(|&&u| u).count();
    assert!(unsure_px <= 20, "{name}: {unsure_px} pixel centres within {EDGE} of an edge");
    let e = engine(w, scale, Renderer::Fast);
    let img = e.id_image(cam, pose, 0).unwrap();
    assert_eq!((img.width as usize, img.height as usize), (rays.w, rays.h));
    let mut mismatched = 0;
    for (k, (&a, &b)) in img.owners.iter().zip(&owners).enumerate() {
        if a != b {
            assert!(
                unsure[k],
                "{name}: pixel ({}, {}) is {a} by the renderer, {b} by the ray cast",
                k % rays.w,
                k / rays.w
            );
            mismatched += 1;
        }
    }
    for r in [Renderer::Fast, Renderer::Reference] {
        let got = engine(w, scale, r).query(cam, pose, 0).unwrap();
        for (f, (&g, &o)) in got.raw_counts().iter().zip(&oracle).enumerate() {
            assert!(g.abs_diff(o) as usize <= mismatched, "{name} {r:?}: face {f}: {g} px vs {o} by the ray cast");
        }
    }
    oracle.iter().sum()
}

#[test]
fn an_actor_under_an_arch_and_through_a_gap_agrees_with_a_ray_cast() {
    let mut m = Mesh::new(21);
    // An arch across x = 0 and, 3 m in front of it, two walls with a 0.6 m gap.
    m.arch(0.0, (-1.6, 1.6), 1.9, 0.8, 0.5, 10);
    let mut walls = Mesh::new(22);
    walls.cuboid(DVec3::new(-3.3, -5.0, 0.0), DVec3::new(-3.0, -0.2, 3.5), true);
    walls.cuboid(DVec3::new(-3.25, 0.4, 0.0), DVec3::new(-2.95, 5.0, 3.2), false);
    let w = world(
        map(&[]),
        vec![m.build("arch"), walls.build("walls")],
        vec![actor(&[(0.05, 0.1, 0.35)], slab()), actor(&[(2.7, -0.6, 1.0)], column())],
    );
    let open = world(map(&[]), vec![], vec![actor(&[(0.05, 0.1, 0.35)], slab()), actor(&[(2.7, -0.6, 1.0)], column())]);
    let mut partly_hidden = 0;
    for (pose, tilt) in [
        // Level, through the gap and the arch.
        (DronePose::new(-9.0, 0.3, 1.4, 0.02), 1.55),
        // From above the walls, looking down through the arch.
        (DronePose::new(-7.5, -0.9, 5.2, 0.1), 1.05),
        // Obliquely from the side: the arch's pillar and ring hide parts.
        (DronePose::new(-2.0, -7.0, 2.1, 1.25), 1.45),
        // From the other side, under the arch only.
        (DronePose::new(7.5, 1.1, 2.6, 3.05), 1.35),
    ] {
        let seen = agree_with_ray_cast("arch and gap", &w, &camera(tilt), &pose, 0.5);
        let unhidden = agree_with_ray_cast("open", &open, &camera(tilt), &pose, 0.5);
        println!("{pose:?}: {seen} of {unhidden} actor pixels show");
        assert!(seen > 200, "{pose:?}: the actors show through ({seen} px)");
        partly_hidden += (seen < unhidden) as usize;
    }
    assert!(partly_hidden >= 3, "the meshes hide part of the actors in most views ({partly_hidden} of 4)");
}

// ---------------------------------------------------------------- height map and meshes

#[test]
fn a_height_map_and_meshes_both_occlude() {
    // A level view along +x at a slab 8 m ahead: a height-map wall hides its
    // lower left, a mesh beam its upper right.
    let cells: Vec<(usize, usize, f64)> = (19..20).map(|j| (16, j, 1.0)).collect(); // x in [-4, -3], y in [-1, 0]
    let mut beam = Mesh::new(9);
    beam.cuboid(DVec3::new(-3.0, 0.1, 1.3), DVec3::new(-2.7, 2.0, 1.6), true);
    let actors = || vec![actor(&[(0.0, 0.0, 0.0)], slab())];
    let both = world(map(&cells), vec![beam.build("beam")], actors());
    let mut beam = Mesh::new(9);
    beam.cuboid(DVec3::new(-3.0, 0.1, 1.3), DVec3::new(-2.7, 2.0, 1.6), true);
    let mesh_only = world(map(&[]), vec![beam.build("beam")], actors());
    let map_only = world(map(&cells), vec![], actors());
    let pose = DronePose::new(-8.0137, 0.1337, 1.2291, 0.0);
    let cam = camera(std::f64::consts::FRAC_PI_2);
    let px = |w: &World| agree_with_ray_cast("height map and mesh", w, &cam, &pose, 0.5);
    let (b, m, h) = (px(&both), px(&mesh_only), px(&map_only));
    let open = px(&world(map(&[]), vec![], actors()));
    assert!(b < m && b < h && m < open && h < open, "both {b}, mesh {m}, map {h}, open {open}");
    // Both kinds of occluder together in random views, fast against reference.
    let w = arch_and_overhang_world(2);
    let mut seed = 77;
    let boxes = [cell_box(25, 25, 3.0), cell_box(25, 26, 5.0), cell_box(12, 30, 2.0)];
    let queries: Vec<Query> = (0..300).map(|_| random_query(&mut seed, &actor_targets(&w), &boxes, 0.3, 2)).collect();
    assert_fast_equals_reference("height map and arches", &w, &queries, 0.5);
}
