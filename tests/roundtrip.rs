//! GreedyPerspectives file -> native file -> load gives the identical scenario,
//! in every text format.

mod common;

use common::{EXPERIMENTS, FILES, corpus_dir};
use vp4d::Scenario;
use vp4d::scenario::Format;

#[test]
fn gp_to_native_round_trip_is_exact_in_every_format() {
    if !common::have_corpus() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for exp in EXPERIMENTS {
        for file in FILES {
            let original = Scenario::load(corpus_dir().join(exp).join(format!("{file}.yaml"))).unwrap();
            for format in [Format::Yaml, Format::Json, Format::Toml] {
                let text = original.to_native(format).unwrap();
                let back = Scenario::from_text(&text, format, dir.path())
                    .unwrap_or_else(|e| panic!("{exp}/{file} as {}: {e}", format.name()));
                assert!(back == original, "{exp}/{file} as {}: the world changed", format.name());
                // Writing it again gives the same text: the schema is a fixed point.
                assert_eq!(back.to_native(format).unwrap(), text, "{exp}/{file} as {}", format.name());
            }
            // Through a file, as `vp4d convert` does.
            let out = dir.path().join(format!("{exp}-{file}.yaml"));
            original.save_native(&out).unwrap();
            let reloaded = Scenario::load(&out).unwrap();
            assert!(reloaded == original, "{exp}/{file} through {}", out.display());
        }
    }
}

#[test]
fn start_configurations_survive_conversion() {
    if !common::have_corpus() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let base = Scenario::load(corpus_dir().join("merge/seq.yaml")).unwrap();
    let s = base.with_gp_starts(&corpus_dir().join("merge/starts.csv"), 7).unwrap();
    assert_ne!(s.world, base.world);
    let back = Scenario::from_text(&s.to_native(Format::Yaml).unwrap(), Format::Yaml, dir.path()).unwrap();
    assert_eq!(back, s);
    // The lattice start state is the reference's: cell floor(x), truncated heading.
    for d in 0..s.world.drones().len() {
        assert_eq!(back.world.start_state(d), s.world.start_state(d));
    }
}
