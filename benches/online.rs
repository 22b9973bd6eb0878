//! Receding-horizon tick time (issue 15's goal: p50 <= 50 ms and p99 <=
//! 100 ms for 4 drones, a 10-step horizon and 400 x 300 views on 2 cores):
//! one tick of the view-search replanner on the bundled split and on the
//! corpus split, with the actors observed off their script by a changing
//! offset, so that the predictions (and the views) change every tick.
//! Percentiles over a whole run: `vp4d bench online`. `cargo bench --bench online`.

use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use vp4d::live::{ActorInput, Observation, OnlineSettings, Replanner};
use vp4d::world::{DronePose, Pose2};

fn bench(c: &mut Criterion) {
    let corpus = std::env::var_os("VP4D_CORPUS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/corpus/greedy-perspectives")));
    let mut group = c.benchmark_group("online tick");
    group.sample_size(20);
    for (name, file) in [
        ("bundled split", PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenarios/split.yaml"))),
        ("corpus split", corpus.join("split/seq.yaml")),
    ] {
        let w = vp4d::Scenario::load(&file).expect("scenario").world;
        let steps = w.time().horizon;
        group.bench_function(name, |b| {
            // A fresh replanner flies the scenario; each iteration is one tick.
            let mut r = Replanner::new(&w, OnlineSettings { budget: None, ..OnlineSettings::new(&w) }).unwrap();
            let mut drones: Vec<DronePose> = w.drones().iter().map(|d| d.start).collect();
            let mut k = 0usize;
            b.iter(|| {
                let seen: Vec<Pose2> = w
                    .actors()
                    .iter()
                    .map(|a| {
                        let p = a.pose(k % steps);
                        Pose2::new(p.x + 0.3 * (k as f64 * 1.7).sin(), p.y, p.yaw)
                    })
                    .collect();
                let obs = Observation {
                    time: k as f64 * w.time().step,
                    drones: drones.clone(),
                    velocities: Vec::new(),
                    actors: ActorInput::Observed(seen),
                };
                let p = r.tick(obs, None).unwrap();
                drones = p.next.clone();
                k += 1;
                if k.is_multiple_of(steps) {
                    // Back to the start: a new replanner (time restarts).
                    r = Replanner::new(&w, OnlineSettings { budget: None, ..OnlineSettings::new(&w) }).unwrap();
                    drones = w.drones().iter().map(|d| d.start).collect();
                }
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
