//! Pixel-density queries per second over the distinct reachable lattice views
//! of the Split and Forest corpus scenarios (400 x 300, one thread and all),
//! and at full resolution on Split; and on a generated city of about 50,000
//! set-mesh triangles (`mesh city`), views aimed at its walking actors; and
//! on the skinned CesiumMan (4,672 triangles) walking a path,
//! `examples/characters/walk.yaml` (which reads `../shared/assets/khronos`).
//! `cargo bench --bench coverage`.
//! The corpus comes from `$VP4D_CORPUS` or `../shared/corpus/greedy-perspectives`.

use std::path::PathBuf;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{DVec2, DVec3};
use vp4d::coverage::{Backend, CoverageEngine, CoverageOptions, Query};
use vp4d::world::{
    ActorShape, ActorSpec, BoxFaces, Camera, Drone, DronePose, HeightMap, MotionLimits, Pose2, SetMesh, TimeGrid,
    TrajectoryExtend, World,
};

fn corpus(exp: &str) -> vp4d::World {
    let dir = std::env::var_os("VP4D_CORPUS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/corpus/greedy-perspectives")));
    vp4d::Scenario::load(dir.join(exp).join("seq.yaml")).expect("corpus scenario").world
}

/// An evenly spread sample of the distinct views, the same every run.
fn sample(views: &[Query], n: usize) -> Vec<Query> {
    let step = (views.len() / n).max(1);
    views.iter().step_by(step).take(n).copied().collect()
}

fn bench(c: &mut Criterion) {
    for (exp, scale, n) in [("split", None, 4000), ("forest", None, 4000), ("split", Some(1.0), 200)] {
        let world = corpus(exp);
        let views = sample(&vp4d::plan::distinct_views(&world), n);
        let label = format!("{exp}/scale {}", scale.map_or("0.1".into(), |s: f64| s.to_string()));
        let mut group = c.benchmark_group(label);
        group.throughput(Throughput::Elements(views.len() as u64));
        group.sample_size(10);
        if scale.is_some() {
            group.measurement_time(std::time::Duration::from_secs(8));
        }
        for (name, threads) in [("1 thread", Some(1)), ("all threads", None)] {
            let engine = CoverageEngine::new(
                &world,
                CoverageOptions { render_scale: scale, threads, backend: Backend::Cpu, ..Default::default() },
            )
            .unwrap();
            group.bench_function(name, |b| b.iter(|| engine.query_many(&views).unwrap()));
        }
        group.finish();
    }
}

// ---------------------------------------------------------------- mesh city

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

/// Triangles of a set being generated.
#[derive(Default)]
struct Soup {
    vertices: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
}

impl Soup {
    fn quad(&mut self, a: DVec3, b: DVec3, c: DVec3, d: DVec3) {
        let n = self.vertices.len() as u32;
        self.vertices.extend([a, b, c, d]);
        self.triangles.extend([[n, n + 1, n + 2], [n, n + 2, n + 3]]);
    }

    /// A box spanned from `o` by the (orthogonal) edges `u`, `v`, `w`.
    fn cuboid(&mut self, o: DVec3, u: DVec3, v: DVec3, w: DVec3) {
        self.quad(o, o + u, o + u + v, o + v);
        self.quad(o + w, o + u + w, o + u + v + w, o + v + w);
        self.quad(o, o + u, o + u + w, o + w);
        self.quad(o + v, o + u + v, o + u + v + w, o + v + w);
        self.quad(o, o + v, o + v + w, o + w);
        self.quad(o + u, o + u + v, o + u + v + w, o + u + w);
    }

    /// A facade from `o` along `u` (unit, `width` long) facing `out`: per
    /// floor a sill and a lintel band, pillars between `cols` recessed
    /// windows (pane and four reveals) and a ledge.
    fn facade(&mut self, o: DVec3, u: DVec3, out: DVec3, width: f64, floors: usize, cols: usize) {
        const FLOOR: f64 = 3.0;
        let z = DVec3::Z;
        let bay = width / cols as f64;
        let (win_w, sill, lintel) = (0.5 * bay, 0.9, 2.4);
        let recess = -out * 0.25;
        for f in 0..floors {
            let base = o + z * (f as f64 * FLOOR);
            let at = |x: f64, h: f64| base + u * x + z * h;
            self.quad(at(0.0, 0.0), at(width, 0.0), at(width, sill), at(0.0, sill));
            self.quad(at(0.0, lintel), at(width, lintel), at(width, FLOOR), at(0.0, FLOOR));
            let mut x = 0.0;
            for c in 0..cols {
                let (w0, w1) = (c as f64 * bay + 0.25 * bay, c as f64 * bay + 0.75 * bay);
                self.quad(at(x, sill), at(w0, sill), at(w0, lintel), at(x, lintel));
                let (a, b, cc, d) = (at(w0, sill), at(w1, sill), at(w1, lintel), at(w0, lintel));
                self.quad(a + recess, b + recess, cc + recess, d + recess);
                self.quad(a, b, b + recess, a + recess);
                self.quad(b, cc, cc + recess, b + recess);
                self.quad(cc, d, d + recess, cc + recess);
                self.quad(d, a, a + recess, d + recess);
                x = w1;
                debug_assert!((w1 - w0 - win_w).abs() < 1e-9);
            }
            self.quad(at(x, sill), at(width, sill), at(width, lintel), at(x, lintel));
            self.cuboid(at(0.0, FLOOR - 0.15), u * width, out * 0.35, z * 0.15);
        }
    }

    /// A tree: an 8-sided trunk and a `rings` x `segments` sphere canopy.
    fn tree(&mut self, foot: DVec3, trunk: f64, canopy: f64, rings: usize, segments: usize) {
        let ring = |r: f64, a: f64, h: f64| foot + DVec3::new(r * a.cos(), r * a.sin(), h);
        let tau = std::f64::consts::TAU;
        for s in 0..8 {
            let (a0, a1) = (tau * s as f64 / 8.0, tau * (s + 1) as f64 / 8.0);
            self.quad(ring(0.2, a0, 0.0), ring(0.2, a1, 0.0), ring(0.2, a1, trunk), ring(0.2, a0, trunk));
        }
        let centre = foot + DVec3::Z * (trunk + canopy * 0.8);
        let p = |i: usize, s: usize| {
            let (th, ph) = (std::f64::consts::PI * i as f64 / rings as f64, tau * s as f64 / segments as f64);
            centre + DVec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()) * canopy
        };
        for i in 0..rings {
            for s in 0..segments {
                self.quad(p(i, s), p(i + 1, s), p(i + 1, s + 1), p(i, s + 1));
            }
        }
    }
}

/// Street pitch and building footprint of the city, metres.
const PITCH: f64 = 20.0;
const BLOCK: f64 = 12.0;
const BLOCKS: usize = 7;

/// Lower corner of building (i, j).
fn block_corner(i: usize, j: usize) -> DVec2 {
    let half = BLOCKS as f64 * PITCH / 2.0;
    DVec2::new(-half + PITCH * i as f64 + (PITCH - BLOCK) / 2.0, -half + PITCH * j as f64 + (PITCH - BLOCK) / 2.0)
}

/// A generated city of about 50,000 set triangles: 7 x 7 buildings of 3 to 5
/// floors with recessed windows and ledges on every facade, trees in the
/// streets, four actors walking along the streets for 20 steps.
fn mesh_city() -> World {
    let mut soup = Soup::default();
    let mut seed = 0xc17e;
    for i in 0..BLOCKS {
        for j in 0..BLOCKS {
            let lo = block_corner(i, j).extend(0.0);
            let floors = 3 + (lcg(&mut seed) * 3.0) as usize;
            let (x, y) = (DVec3::X * BLOCK, DVec3::Y * BLOCK);
            soup.facade(lo, DVec3::X, -DVec3::Y, BLOCK, floors, 4);
            soup.facade(lo + x, DVec3::Y, DVec3::X, BLOCK, floors, 4);
            soup.facade(lo + x + y, -DVec3::X, DVec3::Y, BLOCK, floors, 4);
            soup.facade(lo + y, -DVec3::Y, -DVec3::X, BLOCK, floors, 4);
            let h = DVec3::Z * (3.0 * floors as f64);
            soup.quad(lo + h, lo + x + h, lo + x + y + h, lo + y + h);
        }
    }
    for k in 0..8 {
        let c = block_corner(1 + (k % 4), 1 + k / 4 * 3) - DVec2::splat((PITCH - BLOCK) / 2.0);
        soup.tree(c.extend(0.0) + DVec3::new(1.5, -1.0, 0.0), 2.5, 2.0 + 0.2 * k as f64, 8, 12);
    }
    let side = (BLOCKS as f64 * PITCH) as usize;
    let half = side as f64 / 2.0;
    let map = HeightMap::new(side, side, 1.0, DVec2::splat(-half), vec![0.0; side * side]).unwrap();
    let horizon = 20;
    let mut b =
        World::builder(map, TimeGrid { horizon, step: 1.0 }).mesh(SetMesh::new("city", soup.vertices, soup.triangles));
    // Along streets: x = -50 going +y, y = 10 going +x, x = 30 going -y, y = -30 going -x.
    let walks = [
        ((-50.0, -40.0), (0.0, 1.3)),
        ((-40.0, 10.0), (1.1, 0.0)),
        ((30.0, 40.0), (0.0, -1.2)),
        ((45.0, -30.0), (-1.0, 0.0)),
    ];
    for (k, ((x, y), (dx, dy))) in walks.into_iter().enumerate() {
        let yaw = f64::atan2(dy, dx);
        let shape = if k % 2 == 0 {
            ActorShape::Box { length: 0.5, width: 0.6, height: 1.8, faces: BoxFaces::Sides }
        } else {
            ActorShape::Cylinder { sides: 8, radius: 0.35, height: 1.75 }
        };
        b = b.actor(ActorSpec {
            name: None,
            shape,
            trajectory: (0..horizon).map(|t| Pose2::new(x + dx * t as f64, y + dy * t as f64, yaw)).collect(),
            extend: TrajectoryExtend::Exact,
            safety_radius: 0.0,
            placements: None,
        });
    }
    b.drone(Drone {
        name: String::new(),
        start: DronePose::new(-half + 1.0, -half + 1.0, 25.0, 0.0),
        camera: Camera::new(2500.0, 4000, 3000, 1.2),
        limits: MotionLimits::new(1.0, 1.0),
        safety_radius: 0.0,
    })
    .build()
    .expect("the generated city is a valid world")
}

/// Views of the city aimed at a random actor (within a few degrees) from
/// 4 to 30 m away in the streets, 1.5 to 12 m up: some in plain sight, some
/// behind buildings, ledges or trees.
fn city_views(world: &World, n: usize) -> Vec<Query> {
    let mut seed = 0x51de;
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let a = (lcg(&mut seed) * world.actors().len() as f64) as usize;
        let t = (lcg(&mut seed) * world.time().horizon as f64) as usize;
        let p = world.actors()[a].pose(t);
        let (r, ang) = (4.0 + 26.0 * lcg(&mut seed), std::f64::consts::TAU * lcg(&mut seed));
        let eye = DVec3::new(p.x + r * ang.cos(), p.y + r * ang.sin(), 1.5 + 10.5 * lcg(&mut seed));
        let in_building = (0..BLOCKS * BLOCKS).any(|k| {
            let lo = block_corner(k / BLOCKS, k % BLOCKS) - DVec2::splat(0.5);
            let hi = lo + DVec2::splat(BLOCK + 1.0);
            eye.x > lo.x && eye.x < hi.x && eye.y > lo.y && eye.y < hi.y
        });
        if in_building {
            continue;
        }
        let to = DVec2::new(p.x - eye.x, p.y - eye.y);
        let yaw = to.y.atan2(to.x) + (lcg(&mut seed) - 0.5) * 0.4;
        let tilt = to.length().atan2(eye.z - 0.9) + (lcg(&mut seed) - 0.5) * 0.2;
        out.push(Query {
            camera: Camera::new(2500.0, 4000, 3000, tilt),
            pose: DronePose::new(eye.x, eye.y, eye.z, yaw),
            t,
        });
    }
    out
}

fn bench_mesh_city(c: &mut Criterion) {
    let world = mesh_city();
    let views = city_views(&world, 4000);
    let mut group = c.benchmark_group(format!("mesh city {} triangles/scale 0.1", world.set().triangle_count()));
    group.throughput(Throughput::Elements(views.len() as u64));
    group.sample_size(10);
    for (name, threads) in [("1 thread", Some(1)), ("all threads", None)] {
        let engine = CoverageEngine::new(
            &world,
            CoverageOptions { render_scale: Some(0.1), threads, backend: Backend::Cpu, ..Default::default() },
        )
        .unwrap();
        group.bench_function(name, |b| b.iter(|| engine.query_many(&views).unwrap()));
    }
    group.finish();
}

/// Every distinct reachable view of the skinned-character example, at
/// 400 x 300 on one thread: the figure is 20,000 queries/s/core.
fn bench_skinned(c: &mut Criterion) {
    let file = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/characters/walk.yaml"));
    let world = match vp4d::Scenario::load(&file) {
        Ok(s) => s.world,
        Err(e) => {
            println!("skipping skinned character: {e} (needs ../shared/assets/khronos)");
            return;
        }
    };
    let views = sample(&vp4d::plan::distinct_views(&world), 6000);
    let mut group = c.benchmark_group("skinned CesiumMan/scale 0.1");
    group.throughput(Throughput::Elements(views.len() as u64));
    group.sample_size(10);
    let options =
        CoverageOptions { render_scale: Some(0.1), threads: Some(1), backend: Backend::Cpu, ..Default::default() };
    let engine = CoverageEngine::new(&world, options).unwrap();
    group.bench_function("1 thread", |b| b.iter(|| engine.query_many(&views).unwrap()));
    group.finish();
}

criterion_group!(benches, bench, bench_mesh_city, bench_skinned);
criterion_main!(benches);
