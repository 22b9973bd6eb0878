//! Smoothing time per plan (issue 16's goal: <= 20 ms for a 4-drone,
//! 20-step plan): the bundled split stretched to 20 steps (its actors hold
//! their last pose) with the drones' own limits, the corpus merge (4
//! drones, 17 steps of 0.3 s, whose own limits stretch every segment), and
//! the glTF street (2 drones over meshes). Planning is outside the timing.
//! `cargo bench --bench smooth`.

use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use vp4d::flight::smooth::{self, OnViolation, SmoothSettings};
use vp4d::world::{DronePose, Pose2, WindowSpec, World};

fn planned(world: &World) -> Vec<vp4d::plan::Trajectory> {
    let mut settings = vp4d::plan::PlanSettings::new(world, vp4d::plan::PlannerKind::Sequential);
    settings.coverage.render_scale = Some(0.05);
    vp4d::plan::run(world, &settings, &mut |_| true).expect("plan").expect("not cancelled").trajectories
}

fn bench(c: &mut Criterion) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let corpus = std::env::var_os("VP4D_CORPUS")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("../shared/corpus/greedy-perspectives"));
    let split = vp4d::Scenario::load(root.join("examples/scenarios/split.yaml")).expect("split").world;
    let actors: Vec<Vec<Pose2>> =
        split.actors().iter().map(|a| (0..20).map(|t| a.pose(t.min(a.trajectory().len() - 1))).collect()).collect();
    let starts: Vec<DronePose> = split.drones().iter().map(|d| d.start).collect();
    let split20 = split
        .window(&WindowSpec {
            first_step: 0,
            horizon: 20,
            actors: &actors,
            drones: &starts,
            velocities: &[],
            margins: &[],
        })
        .expect("window");
    let merge = vp4d::Scenario::load(corpus.join("merge/seq.yaml")).expect("merge").world;
    let street = vp4d::Scenario::load(root.join("examples/scenes/street.glb")).expect("street").world;
    let mut group = c.benchmark_group("smooth");
    group.sample_size(20);
    for (name, world) in
        [("split 4 drones x 20 steps", &split20), ("corpus merge 4 x 17", &merge), ("street 2 x 21", &street)]
    {
        let trs = planned(world);
        let settings = SmoothSettings { on_violation: OnViolation::Flag, ..SmoothSettings::default() };
        group.bench_function(name, |b| b.iter(|| smooth::smooth(world, &trs, &settings).expect("smooth")));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
