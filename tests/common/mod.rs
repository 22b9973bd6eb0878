//! Shared by the integration tests: where the GreedyPerspectives corpus is.
#![allow(dead_code)]

use std::path::PathBuf;

/// The corpus folder: `$VP4D_CORPUS`, else `../shared/corpus/greedy-perspectives`
/// beside the repository (where CI has it). A missing corpus fails the test:
/// it must not pass by skipping.
pub fn corpus_dir() -> PathBuf {
    let dir = std::env::var_os("VP4D_CORPUS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/corpus/greedy-perspectives")));
    assert!(
        dir.join("split/seq.yaml").is_file(),
        "GreedyPerspectives corpus not found at {} (set VP4D_CORPUS)",
        dir.display()
    );
    dir
}

/// The five experiments.
pub const EXPERIMENTS: [&str; 5] = ["split", "large", "merge", "corridor", "forest"];
/// Planner files per experiment.
pub const FILES: [&str; 4] = ["seq", "nocol", "rr", "form"];
