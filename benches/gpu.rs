//! GPU backend views per second for batches of 1, 64 and 1024 distinct
//! lattice views of the Split corpus scenario at 400 x 300, both paths, the
//! device and upload set up outside the timing; then the same views of the
//! same set with every height-map box as a set mesh instead (`split-meshes`:
//! 12 two-sided triangles a box, walked through the compute path's
//! hierarchy or drawn by the raster path). `cargo bench --features gpu
//! --bench gpu`; on a machine without a GPU it measures the software adapter
//! (lavapipe). `vp4d bench gpu` prints the same figures as a table.

use std::path::PathBuf;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::DVec3;
use vp4d::coverage::{Backend, CoverageEngine, CoverageOptions, GpuPath};
use vp4d::world::{ActorSpec, Drone, HeightMap, SetMesh, TrajectoryExtend, World};

fn bench(c: &mut Criterion) {
    let dir = std::env::var_os("VP4D_CORPUS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/corpus/greedy-perspectives")));
    let world = vp4d::Scenario::load(dir.join("split/seq.yaml")).expect("corpus scenario").world;
    let views = vp4d::plan::distinct_views(&world);
    let meshes = as_meshes(&world);
    for (name, world, path) in [
        ("split", &world, GpuPath::Compute),
        ("split", &world, GpuPath::Raster),
        ("split-meshes", &meshes, GpuPath::Compute),
        ("split-meshes", &meshes, GpuPath::Raster),
    ] {
        let opts = CoverageOptions { backend: Backend::Gpu, gpu_path: path, ..Default::default() };
        let engine = match CoverageEngine::new(world, opts) {
            Ok(e) => e,
            Err(e) => {
                eprintln!("no GPU: {e}");
                return;
            }
        };
        let mut group = c.benchmark_group(format!("{name}/{path:?}/{}", engine.backend()));
        group.sample_size(10);
        for batch in [1usize, 64, 1024] {
            let step = views.len() / batch;
            let sample: Vec<_> = views.iter().step_by(step.max(1)).take(batch).copied().collect();
            group.throughput(Throughput::Elements(sample.len() as u64));
            group.bench_function(format!("batch {batch}"), |b| b.iter(|| engine.query_many(&sample).unwrap()));
        }
        group.finish();
    }
}

/// `world` with its height-map boxes as one set mesh over open ground.
fn as_meshes(world: &World) -> World {
    let m = world.map();
    let (mut vertices, mut triangles) = (Vec::new(), Vec::new());
    for i in 0..m.nx() {
        for j in 0..m.ny() {
            let h = m.height(i, j);
            if h <= 0.0 {
                continue;
            }
            let g = m.cell_size();
            let lo = DVec3::new(m.origin().x + i as f64 * g, m.origin().y + j as f64 * g, 0.0);
            let base = vertices.len() as u32;
            for k in 0..8 {
                let bit = |b: usize| ((k >> b) & 1) as f64;
                vertices.push(lo + DVec3::new(bit(0) * g, bit(1) * g, bit(2) * h));
            }
            for q in [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]] {
                triangles.push([base + q[0], base + q[1], base + q[2]]);
                triangles.push([base + q[0], base + q[2], base + q[3]]);
            }
        }
    }
    let flat = HeightMap::new(m.nx(), m.ny(), m.cell_size(), m.origin(), vec![0.0; m.nx() * m.ny()]).expect("valid");
    let mut b = World::builder(flat, world.time())
        .profile(world.profile())
        .lattice(world.lattice())
        .render_scale(world.render_scale())
        .mesh(SetMesh::new("boxes", vertices, triangles));
    for a in world.actors() {
        b = b.actor(ActorSpec {
            name: Some(a.name().to_string()),
            shape: a.shape().clone(),
            trajectory: a.trajectory().to_vec(),
            extend: TrajectoryExtend::Exact,
            safety_radius: a.safety_radius(),
            placements: a.placements().map(<[_]>::to_vec),
        });
    }
    for d in world.drones() {
        // Lattice views only: the starts need not keep clear of the boxes.
        b = b.drone(Drone { safety_radius: 0.0, ..d.clone() });
    }
    b.build().expect("the same set as meshes")
}

criterion_group!(benches, bench);
criterion_main!(benches);
