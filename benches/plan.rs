//! Sequential planning time on the corpus scenarios at their YAML start
//! poses (the goals: <= 1 s Split and Corridor, <= 2 s Large), with
//! value iteration and with the view search per drone, and
//! the coordinated planner and the view search on the bundled corridor-8 and
//! bottleneck scenarios (goals: coordinated <= 10 s, view search <= 50 ms on
//! the corridor). `cargo bench --bench plan`.

use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use vp4d::plan::PlannerKind;

fn bench(c: &mut Criterion) {
    let dir = std::env::var_os("VP4D_CORPUS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/corpus/greedy-perspectives")));
    let mut group = c.benchmark_group("sequential plan");
    group.sample_size(10);
    group.measurement_time(std::time::Duration::from_secs(10));
    for exp in ["split", "corridor", "merge", "forest", "large"] {
        let s = vp4d::Scenario::load(dir.join(exp).join("seq.yaml")).expect("corpus scenario");
        let settings = vp4d::setup::plan_settings(&s).unwrap();
        group.bench_function(exp, |b| b.iter(|| vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap()));
    }
    group.finish();
    // The same with the view search per drone (issue 12's goal: >= 5x less
    // time than the group above, >= 80 % of its reward; the rewards and the
    // whole table: `cargo test --release --test search -- --ignored table`).
    let mut group = c.benchmark_group("view search plan");
    group.sample_size(10);
    for exp in ["split", "corridor", "merge", "forest", "large"] {
        let s = vp4d::Scenario::load(dir.join(exp).join("seq.yaml")).expect("corpus scenario");
        let settings = vp4d::setup::plan_settings_with(&s, PlannerKind::ViewSearch);
        group.bench_function(exp, |b| b.iter(|| vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap()));
    }
    group.finish();
    let mut group = c.benchmark_group("coordinated plan");
    group.sample_size(10);
    for name in ["corridor-8", "bottleneck"] {
        let file = format!("{}/examples/scenarios/{name}.yaml", env!("CARGO_MANIFEST_DIR"));
        let s = vp4d::Scenario::load(file).expect("bundled scenario");
        for kind in [PlannerKind::Coordinated, PlannerKind::CoordinatedSearch, PlannerKind::ViewSearch] {
            let mut settings = vp4d::setup::plan_settings(&s).unwrap();
            settings.planner = kind;
            settings.coverage.backend = vp4d::coverage::Backend::Cpu;
            group.bench_function(format!("{name}/{}", kind.name()), |b| {
                b.iter(|| vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
