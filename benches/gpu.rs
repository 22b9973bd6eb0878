//! GPU backend views per second for batches of 1, 64 and 1024 distinct
//! lattice views of the Split corpus scenario at 400 x 300, both paths, the
//! device and upload set up outside the timing. `cargo bench --features gpu
//! --bench gpu`; on a machine without a GPU it measures the software adapter
//! (lavapipe). `vp4d bench gpu` prints the same figures as a table.

use std::path::PathBuf;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use vp4d::coverage::{Backend, CoverageEngine, CoverageOptions, GpuPath};

fn bench(c: &mut Criterion) {
    let dir = std::env::var_os("VP4D_CORPUS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/corpus/greedy-perspectives")));
    let world = vp4d::Scenario::load(dir.join("split/seq.yaml")).expect("corpus scenario").world;
    let views = vp4d::plan::distinct_views(&world);
    for path in [GpuPath::Compute, GpuPath::Raster] {
        let opts = CoverageOptions { backend: Backend::Gpu, gpu_path: path, ..Default::default() };
        let engine = match CoverageEngine::new(&world, opts) {
            Ok(e) => e,
            Err(e) => {
                eprintln!("no GPU: {e}");
                return;
            }
        };
        let mut group = c.benchmark_group(format!("split/{path:?}/{}", engine.backend()));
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

criterion_group!(benches, bench);
criterion_main!(benches);
