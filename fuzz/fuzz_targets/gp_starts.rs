//! GreedyPerspectives `starts.csv` files: `gp::start_configurations` for a
//! few fleet sizes, and each configuration applied to the corpus's `split`
//! experiment (four drones) with `Scenario::with_gp_starts`.
#![no_main]

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use vp4d::Scenario;
use vp4d::scenario::{Format, gp};

/// The `split` experiment, or `None` without the corpus (the CSV reader
/// alone is fuzzed then).
fn split() -> Option<&'static Scenario> {
    static S: OnceLock<Option<Scenario>> = OnceLock::new();
    S.get_or_init(|| {
        let text = std::fs::read_to_string(vp4d_fuzz::corpus_dir().join("split/seq.yaml")).ok()?;
        Scenario::from_text(&text, Format::Yaml, vp4d_fuzz::gp_dir()).ok()
    })
    .as_ref()
}

fuzz_target!(|data: &[u8]| {
    vp4d_fuzz::init();
    let dir = vp4d_fuzz::subdir("starts");
    let path = vp4d_fuzz::write(&dir, "starts.csv", data);
    for drones in [1, 3] {
        let _ = gp::start_configurations(&path, drones);
    }
    let Ok(sets) = gp::start_configurations(&path, 4) else { return };
    if let Some(s) = split() {
        // A few configurations, and one past the last (an error, not a panic).
        for k in (0..sets.len().min(3)).chain([sets.len()]) {
            let _ = s.with_gp_starts(&path, k);
        }
    }
});
