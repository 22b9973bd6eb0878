//! The pixel-density engine against analytic oracles and against its own
//! reference renderer.

mod common;

use common::pinhole::Pinhole;

use std::f64::consts::{FRAC_PI_2, PI};

use glam::{DVec2, DVec3};
use vp4d::coverage::{CoverageEngine, CoverageOptions, Query, Renderer};
use vp4d::world::{
    ActorShape, ActorSpec, BoxFaces, Camera, Drone, DronePose, HeightMap, MotionLimits, Pose2, TimeGrid,
    TrajectoryExtend, World,
};

// ---------------------------------------------------------------- helpers

/// A 40 x 40 m flat set centred on the origin with optional occluding cells.
fn set(walls: &[(usize, usize, f64)]) -> HeightMap {
    let mut h = vec![0.0; 40 * 40];
    for &(i, j, z) in walls {
        h[i * 40 + j] = z;
    }
    HeightMap::new(40, 40, 1.0, DVec2::new(-20.0, -20.0), h).unwrap()
}

fn actor(x: f64, y: f64, yaw: f64, shape: ActorShape) -> ActorSpec {
    ActorSpec {
        name: None,
        shape,
        trajectory: vec![Pose2::new(x, y, yaw)],
        extend: TrajectoryExtend::Exact,
        safety_radius: 0.0,
        placements: None,
    }
}

fn slab() -> ActorShape {
    ActorShape::Box { length: 0.5, width: 1.0, height: 2.0, faces: BoxFaces::Sides }
}

fn camera(tilt: f64) -> Camera {
    Camera::new(500.0, 800, 600, tilt)
}

fn world(map: HeightMap, actors: Vec<ActorSpec>) -> World {
    let mut b = World::builder(map, TimeGrid { horizon: 1, step: 1.0 });
    for a in actors {
        b = b.actor(a);
    }
    b.drone(Drone {
        name: String::new(),
        start: DronePose::new(-15.5, -15.5, 5.0, 0.0),
        camera: camera(1.4),
        limits: MotionLimits::new(1.0, 1.0),
        safety_radius: 0.0,
    })
    .build()
    .unwrap()
}

fn engine(w: &World, scale: f64, renderer: Renderer) -> CoverageEngine {
    CoverageEngine::new(w, CoverageOptions { render_scale: Some(scale), renderer, ..Default::default() }).unwrap()
}

impl Pinhole {
    fn area(&self, poly: &[DVec3]) -> (f64, f64) {
        let mut pts: Vec<DVec2> = poly.iter().map(|&p| self.project(p)).collect();
        for (axis, bound, keep_above) in
            [(0, 0.0, true), (0, self.w as f64, false), (1, 0.0, true), (1, self.h as f64, false)]
        {
            let inside = |p: &DVec2| if keep_above { p[axis] >= bound } else { p[axis] <= bound };
            let mut out = Vec::new();
            for k in 0..pts.len() {
                let (p, q) = (pts[k], pts[(k + 1) % pts.len()]);
                let cut = || p + (q - p) * ((bound - p[axis]) / (q[axis] - p[axis]));
                match (inside(&p), inside(&q)) {
                    (true, true) => out.push(q),
                    (true, false) => out.push(cut()),
                    (false, true) => {
                        out.push(cut());
                        out.push(q);
                    }
                    (false, false) => {}
                }
            }
            pts = out;
            if pts.is_empty() {
                return (0.0, 0.0);
            }
        }
        let n = pts.len();
        let area = 0.5 * (0..n).map(|k| pts[k].perp_dot(pts[(k + 1) % n])).sum::<f64>().abs();
        let perimeter = (0..n).map(|k| (pts[(k + 1) % n] - pts[k]).length()).sum();
        (area, perimeter)
    }
}

/// The quad of a face of the slab actor at `(x, y, yaw)`, from its triangles.
fn face_polygon(w: &World, a: usize, f: usize) -> Vec<DVec3> {
    let tris: Vec<[DVec3; 3]> = w.actors()[a].world_triangles(f, 0).collect();
    assert_eq!(tris.len(), 2, "a side or top of a box is a quad");
    // Triangles (a, b, c) and (a, c, d) of the quad a b c d.
    vec![tris[0][0], tris[0][1], tris[0][2], tris[1][2]]
}

// ---------------------------------------------------------------- oracles

#[test]
fn unoccluded_faces_match_their_projected_area() {
    let mut checked = 0;
    for (yaw_actor, pose, tilt) in [
        (0.0, DronePose::new(-6.0, 0.0, 2.0, 0.0), 1.45),
        (0.7, DronePose::new(-5.0, -3.0, 5.0, 0.55), 1.2),
        (2.0, DronePose::new(3.0, 4.0, 3.0, -2.2), 1.3),
        (-1.1, DronePose::new(0.5, -7.0, 6.0, FRAC_PI_2), 1.0),
        (PI, DronePose::new(2.0, 1.0, 8.0, PI), 0.35),
    ] {
        let w = world(set(&[]), vec![actor(0.0, 0.0, yaw_actor, slab())]);
        for scale in [1.0, 0.5, 0.25, 0.1] {
            let img = engine(&w, scale, Renderer::Fast).query(&camera(tilt), &pose, 0).unwrap();
            let oracle = Pinhole::new(&camera(tilt), &pose, scale);
            for (f, face) in w.actors()[0].faces().iter().enumerate() {
                let normal = face.normal();
                let rotated = DVec3::new(
                    normal.x * yaw_actor.cos() - normal.y * yaw_actor.sin(),
                    normal.x * yaw_actor.sin() + normal.y * yaw_actor.cos(),
                    normal.z,
                );
                let poly = face_polygon(&w, 0, f);
                let facing = rotated.dot(oracle.eye - poly[0]) > 0.0;
                let (area, perimeter) = if facing { oracle.area(&poly) } else { (0.0, 0.0) };
                let counted = img.face_pixels(0, f) * scale * scale;
                let bound = perimeter + 4.0;
                assert!(
                    (counted - area).abs() <= bound,
                    "face {f} from {pose:?} tilt {tilt} at scale {scale}: {counted} px vs analytic {area:.1} (bound {bound:.1})"
                );
                if area > 50.0 {
                    checked += 1;
                }
            }
        }
    }
    assert!(checked >= 20, "the poses see enough faces ({checked})");
}

#[test]
fn a_wall_hides_the_actor_fully_and_a_low_wall_its_lower_part() {
    // Camera at 1.5 m looking along +x at a 0.5 x 1 x 2 m slab 7.75 m ahead.
    let pose = DronePose::new(-8.0, 0.0, 1.5, 0.0);
    let cam = camera(FRAC_PI_2);
    let wall = |h: f64| (17..23).map(move |j| (16, j, h)).collect::<Vec<_>>(); // x in [-4, -3], y in [-3, 3]
    let open = world(set(&[]), vec![actor(0.0, 0.0, 0.0, slab())]);
    let front = 2; // the -x side faces the camera
    let seen = engine(&open, 1.0, Renderer::Fast).query(&cam, &pose, 0).unwrap();
    assert!(seen.face_pixels(0, front) > 5000.0);
    assert_eq!(seen.total_pixels(), seen.face_pixels(0, front), "only the front side faces the camera");

    let tall = world(set(&wall(10.0)), vec![actor(0.0, 0.0, 0.0, slab())]);
    for r in [Renderer::Fast, Renderer::Reference] {
        assert_eq!(engine(&tall, 1.0, r).query(&cam, &pose, 0).unwrap().total_pixels(), 0.0, "{r:?}");
    }

    // A 1 m wall: sight lines graze its far top edge (x = -3, z = 1), so the
    // face (x = -0.25) is hidden below z = 1.5 - 0.5 * 7.75 / 5 = 0.725 m.
    let low = world(set(&wall(1.0)), vec![actor(0.0, 0.0, 0.0, slab())]);
    let cut = 1.5 - 0.5 * 7.75 / 5.0;
    let oracle = Pinhole::new(&cam, &pose, 1.0);
    let visible = [
        DVec3::new(-0.25, 0.5, cut),
        DVec3::new(-0.25, -0.5, cut),
        DVec3::new(-0.25, -0.5, 2.0),
        DVec3::new(-0.25, 0.5, 2.0),
    ];
    let (area, perimeter) = oracle.area(&visible);
    for r in [Renderer::Fast, Renderer::Reference] {
        let px = engine(&low, 1.0, r).query(&cam, &pose, 0).unwrap().face_pixels(0, front);
        assert!((px - area).abs() <= perimeter + 4.0, "{r:?}: {px} px vs predicted {area:.1}");
        assert!(px < seen.face_pixels(0, front) * 0.7);
    }
}

#[test]
fn actors_occlude_each_other() {
    let pose = DronePose::new(-8.0, 0.0, 1.5, 0.0);
    let cam = camera(FRAC_PI_2);
    let behind = world(set(&[]), vec![actor(3.0, 0.0, 0.0, slab())]);
    let alone = engine(&behind, 1.0, Renderer::Fast).query(&cam, &pose, 0).unwrap().actor_pixels(0);
    assert!(alone > 1000.0);
    // The same actor straight behind another: the nearer one's silhouette covers it.
    let hidden = world(set(&[]), vec![actor(0.0, 0.0, 0.0, slab()), actor(3.0, 0.0, 0.0, slab())]);
    // Offset sideways: partly hidden.
    let partly = world(set(&[]), vec![actor(0.0, 0.0, 0.0, slab()), actor(3.0, 0.7, 0.0, slab())]);
    for r in [Renderer::Fast, Renderer::Reference] {
        let h = engine(&hidden, 1.0, r).query(&cam, &pose, 0).unwrap();
        assert_eq!(h.actor_pixels(1), 0.0, "{r:?}");
        assert!(h.actor_pixels(0) > alone, "{r:?}: the nearer actor looks bigger");
        let p = engine(&partly, 1.0, r).query(&cam, &pose, 0).unwrap();
        assert!(p.actor_pixels(1) > 0.0 && p.actor_pixels(1) < 0.8 * alone, "{r:?}: {}", p.actor_pixels(1));
    }
}

#[test]
fn nothing_behind_the_camera_or_outside_the_image_counts() {
    let w = world(set(&[]), vec![actor(0.0, 0.0, 0.0, slab())]);
    let e = engine(&w, 1.0, Renderer::Fast);
    // Looking away.
    assert_eq!(e.query(&camera(1.4), &DronePose::new(-6.0, 0.0, 2.0, PI), 0).unwrap().total_pixels(), 0.0);
    // Looking sideways, the actor outside the field of view.
    assert_eq!(e.query(&camera(1.4), &DronePose::new(-6.0, 0.0, 2.0, FRAC_PI_2), 0).unwrap().total_pixels(), 0.0);
    // Just above the actor looking down: its top fills the frame, clipped to the image.
    let over = e.query(&camera(0.0), &DronePose::new(0.0, 0.0, 2.3, 0.0), 0).unwrap();
    assert!(over.face_pixels(0, 4) > 100_000.0 && over.face_pixels(0, 4) <= 800.0 * 600.0);
    // Closer than the near plane: clipped away, not mirrored.
    let inside = e.query(&camera(0.0), &DronePose::new(0.0, 0.0, 2.02, 0.0), 0).unwrap();
    assert_eq!(inside.face_pixels(0, 4), 0.0);
}

// ---------------------------------------------------------------- reference == fast

fn corpus_world(exp: &str) -> World {
    vp4d::Scenario::load(common::corpus_dir().join(exp).join("seq.yaml")).unwrap().world
}

#[test]
fn fast_path_equals_the_reference_on_every_corpus_scenario() {
    if !common::have_corpus() {
        return;
    }
    for exp in common::EXPERIMENTS {
        let w = corpus_world(exp);
        let queries = common::random_queries(&w, 1000, 0x5eed ^ exp.len() as u64);
        let fast = engine(&w, 0.1, Renderer::Fast).query_many(&queries).unwrap();
        let reference = engine(&w, 0.1, Renderer::Reference).query_many(&queries).unwrap();
        let mut seen = 0;
        for (k, (a, b)) in fast.iter().zip(&reference).enumerate() {
            assert_eq!(a.raw_counts(), b.raw_counts(), "{exp}: query {k} {:?} differs", queries[k]);
            seen += (a.total_pixels() > 0.0) as usize;
        }
        assert!(seen > 100, "{exp}: enough of the random views see an actor ({seen})");
    }
}

#[test]
fn batches_do_not_depend_on_the_thread_count() {
    if !common::have_corpus() {
        return;
    }
    let w = corpus_world("forest");
    let queries = common::random_queries(&w, 300, 99);
    let run = |threads| {
        CoverageEngine::new(&w, CoverageOptions { threads, ..Default::default() })
            .unwrap()
            .query_many(&queries)
            .unwrap()
    };
    let one = run(Some(1));
    assert_eq!(one, run(Some(3)));
    assert_eq!(one, run(None));
    let e = CoverageEngine::new(&w, CoverageOptions::default()).unwrap();
    for (q, img) in queries.iter().zip(&one).take(20) {
        assert_eq!(&e.query(&q.camera, &q.pose, q.t).unwrap(), img);
    }
}

#[test]
fn gp_worlds_render_at_a_tenth_and_look_along_plus_y() {
    if !common::have_corpus() {
        return;
    }
    let w = corpus_world("split");
    let e = CoverageEngine::new(&w, CoverageOptions::default()).unwrap();
    assert_eq!(e.render_scale(), 0.1);
    let view = e.view(&w.drones()[0].camera, &w.drones()[0].start);
    assert_eq!((view.width, view.height), (400, 300));
    // Drone 0 starts at (15.5, 1) with the reference's theta 0: it looks along
    // +y at both actors, which start at (17, 4) and (15, 4).
    let img = e.query(&w.drones()[0].camera, &w.drones()[0].start, 0).unwrap();
    assert!(img.actor_pixels(0) > 0.0 && img.actor_pixels(1) > 0.0);
    // Each render pixel counts 100 full-resolution pixels.
    assert_eq!(img.pixel_weight(), 100.0);
    let mut back = w.drones()[0].start;
    back.yaw += PI;
    assert_eq!(e.query(&w.drones()[0].camera, &back, 0).unwrap().total_pixels(), 0.0);
}

#[test]
fn render_scale_accuracy_report() {
    if !common::have_corpus() {
        return;
    }
    // Total |PPA(0.1) - PPA(1.0)| over a sample of corpus states, relative to
    // the total PPA: the price of the reference's 1/10 render.
    let mut report = String::new();
    for exp in ["split", "forest"] {
        let w = corpus_world(exp);
        let queries: Vec<Query> = common::random_queries(&w, 400, 7).into_iter().take(60).collect();
        let coarse = engine(&w, 0.1, Renderer::Fast).query_many(&queries).unwrap();
        let fine = engine(&w, 1.0, Renderer::Fast).query_many(&queries).unwrap();
        let (mut diff, mut total) = (0.0, 0.0);
        for (a, b) in coarse.iter().zip(&fine) {
            for g in 0..a.raw_counts().len() {
                diff += (a.ppa(g) - b.ppa(g)).abs();
                total += b.ppa(g);
            }
        }
        assert!(total > 0.0);
        let rel = diff / total;
        report += &format!(
            "{exp}: sum |dPPA| = {diff:.0} px/m2 over {} states, {:.2}% of sum PPA {total:.0}\n",
            queries.len(),
            100.0 * rel
        );
        assert!(rel < 0.1, "{exp}: scale 0.1 within 10% of full resolution in total ({rel})");
    }
    println!("{report}");
}

#[test]
fn bad_queries_are_errors() {
    if !common::have_corpus() {
        return;
    }
    let w = corpus_world("split");
    let e = CoverageEngine::new(&w, CoverageOptions::default()).unwrap();
    let cam = w.drones()[0].camera;
    let err = e.query(&cam, &w.drones()[0].start, 15).unwrap_err();
    assert_eq!((err.kind(), err.field()), (vp4d::ErrorKind::Invalid, "t"));
    let err = e.query(&cam, &DronePose::new(f64::NAN, 0.0, 5.0, 0.0), 0).unwrap_err();
    assert_eq!(err.field(), "pose[0]");
    let mut bad = cam;
    bad.focal_px = -1.0;
    assert_eq!(e.query(&bad, &w.drones()[0].start, 0).unwrap_err().field(), "camera.focal_px");
    let q = Query { camera: cam, pose: w.drones()[0].start, t: 99 };
    assert_eq!(e.query_many(&[q, q]).unwrap_err().field(), "queries[0].t");
    for scale in [0.0, 1.5, f64::NAN] {
        let r = CoverageEngine::new(&w, CoverageOptions { render_scale: Some(scale), ..Default::default() });
        assert_eq!(r.unwrap_err().field(), "render_scale");
    }
    let r = CoverageEngine::new(&w, CoverageOptions { near: 2.0, far: 1.0, ..Default::default() });
    assert_eq!(r.unwrap_err().field(), "far");
}

#[test]
fn fast_path_equals_the_reference_on_the_bundled_scenarios() {
    // Boxes, 8-sided cylinders and a triangle mesh; inline, CSV and .npy maps.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios");
    for name in ["split", "large", "merge", "corridor", "forest", "bottleneck"] {
        let w = vp4d::Scenario::load(dir.join(format!("{name}.yaml"))).unwrap().world;
        for (scale, n) in [(0.1, 300), (0.25, 40)] {
            let queries = common::random_queries(&w, n, 11 + name.len() as u64);
            let fast = engine(&w, scale, Renderer::Fast).query_many(&queries).unwrap();
            let reference = engine(&w, scale, Renderer::Reference).query_many(&queries).unwrap();
            for (k, (a, b)) in fast.iter().zip(&reference).enumerate() {
                assert_eq!(a.raw_counts(), b.raw_counts(), "{name} at scale {scale}: query {k} {:?}", queries[k]);
            }
            assert!(fast.iter().any(|i| i.total_pixels() > 0.0), "{name}: some view sees an actor");
        }
    }
}

#[test]
fn a_camera_inside_a_wall_sees_nothing() {
    let w = world(set(&[(16, 20, 10.0)]), vec![actor(0.0, 0.0, 0.0, slab())]);
    // Cell (16, 20) spans x in [-4, -3], y in [0, 1]; the eye inside it, looking at the actor.
    let inside = DronePose::new(-3.5, 0.5, 1.5, 0.0);
    for r in [Renderer::Fast, Renderer::Reference] {
        assert_eq!(engine(&w, 0.5, r).query(&camera(FRAC_PI_2), &inside, 0).unwrap().total_pixels(), 0.0, "{r:?}");
    }
    let e = engine(&w, 0.5, Renderer::Fast);
    let img = e.id_image(&camera(FRAC_PI_2), &inside, 0).unwrap();
    assert!(img.owners.iter().all(|&o| o == vp4d::coverage::OCCLUDER));
    // Just outside its face, the actor is in view again.
    let outside = DronePose::new(-3.0, 0.5, 1.5, 0.0);
    assert!(e.query(&camera(FRAC_PI_2), &outside, 0).unwrap().total_pixels() > 0.0);
}

/// A finely meshed sphere that breathes and sways from step to step, as a
/// deforming actor: about 2,000 triangles, most of them smaller than a pixel
/// from a few metres at a tenth of the resolution.
fn breathing_sphere(steps: usize) -> ActorShape {
    let (rings, segments) = (26u32, 40u32);
    let (mut triangles, mut faces) = (Vec::new(), vec![Vec::new(), Vec::new()]);
    let at = |r: u32, s: u32| r * segments + s % segments;
    for r in 0..rings - 1 {
        for s in 0..segments {
            let (a, b, c, d) = (at(r, s), at(r, s + 1), at(r + 1, s + 1), at(r + 1, s));
            for tri in [[a, c, b], [a, d, c]] {
                // Two faces: the upper and the lower half.
                faces[(r >= rings / 2) as usize].push(triangles.len() as u32);
                triangles.push(tri);
            }
        }
    }
    let frames = (0..steps)
        .map(|k| {
            let (breath, sway) = (1.0 + 0.1 * (k as f64).sin(), 0.15 * (k as f64 * 0.7).cos());
            (0..rings)
                .flat_map(|r| {
                    let polar = PI * (r as f64 + 0.5) / rings as f64;
                    (0..segments).map(move |s| {
                        let azimuth = 2.0 * PI * s as f64 / segments as f64;
                        let z = 0.9 + 0.8 * breath * polar.cos();
                        let x = 0.4 * polar.sin() * azimuth.cos() + sway * (z - 0.1);
                        DVec3::new(x, 0.4 * polar.sin() * azimuth.sin(), z)
                    })
                })
                .collect()
        })
        .collect();
    let mesh = vp4d::world::DeformingMesh { frames, triangles, faces, face_names: vec!["top".into(), "bottom".into()] };
    ActorShape::Deforming(std::sync::Arc::new(mesh))
}

#[test]
fn fast_path_equals_the_reference_on_a_finely_meshed_deforming_actor() {
    // The fast renderer sets up a deforming actor's triangles from shared
    // projected vertices and draws those of few pixel centres pixel by
    // pixel; the reference sets up every one from its corners. Views from
    // 0.5 m (triangles cut by the near plane) to 30 m (most smaller than a
    // pixel), partly behind walls.
    let steps = 5;
    let mut b =
        World::builder(set(&[(14, 20, 1.1), (15, 21, 2.0), (22, 17, 1.4)]), TimeGrid { horizon: steps, step: 1.0 });
    let trajectory = (0..steps).map(|k| Pose2::new(0.5 + 0.3 * k as f64, 0.5, 0.4 * k as f64)).collect();
    let spec = ActorSpec { trajectory, ..actor(0.0, 0.0, 0.0, breathing_sphere(steps)) };
    b = b.actor(spec);
    let start = DronePose::new(-15.5, -15.5, 5.0, 0.0);
    let drone = Drone {
        name: String::new(),
        start,
        camera: camera(FRAC_PI_2),
        limits: MotionLimits::new(1.0, 1.0),
        safety_radius: 0.0,
    };
    let w = b.drone(drone).build().unwrap();
    let mut seed = 0x5eedu64;
    let mut next = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let queries: Vec<Query> = (0..400)
        .map(|n| {
            let t = n % steps;
            let centre = w.actors()[0].pose(t);
            let distance = 0.5 + 29.5 * next().powi(2);
            let bearing = 2.0 * PI * next();
            let (x, y) = (centre.x + distance * bearing.cos(), centre.y + distance * bearing.sin());
            let yaw = bearing + PI + 0.3 * (next() - 0.5);
            let tilt = FRAC_PI_2 + 0.4 * (next() - 0.5);
            Query { camera: camera(tilt), pose: DronePose::new(x, y, 0.3 + 2.5 * next(), yaw), t }
        })
        .collect();
    for scale in [0.1, 0.25] {
        let fast = engine(&w, scale, Renderer::Fast).query_many(&queries).unwrap();
        let reference = engine(&w, scale, Renderer::Reference).query_many(&queries).unwrap();
        let mut seen = 0;
        for (k, (a, b)) in fast.iter().zip(&reference).enumerate() {
            assert_eq!(a.raw_counts(), b.raw_counts(), "scale {scale}: query {k} {:?}", queries[k]);
            seen += (a.total_pixels() > 0.0) as usize;
        }
        assert!(seen > 200, "scale {scale}: most views see the sphere ({seen} of {})", queries.len());
    }
}
