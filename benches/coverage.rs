//! Pixel-density queries per second over the distinct reachable lattice views
//! of the Split and Forest corpus scenarios (400 x 300, one thread and all),
//! and at full resolution on Split. `cargo bench --bench coverage`.
//! The corpus comes from `$VP4D_CORPUS` or `../shared/corpus/greedy-perspectives`.

use std::path::PathBuf;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use vp4d::coverage::{Backend, CoverageEngine, CoverageOptions, Query};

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

criterion_group!(benches, bench);
criterion_main!(benches);
