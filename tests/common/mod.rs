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

/// Where cargo left `libvp4d.a` and `libvp4d.so` for this test run: the
/// test binary's own `deps` folder (a plain `cargo test` builds every crate
/// type there; only `cargo build` copies them one level up).
pub fn lib_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test binary path");
    let deps = exe.parent().expect("deps folder").to_path_buf();
    for dir in [deps.clone(), deps.parent().expect("profile folder").to_path_buf()] {
        if dir.join("libvp4d.a").is_file() && dir.join("libvp4d.so").is_file() {
            return dir;
        }
    }
    panic!("libvp4d.a / libvp4d.so not found next to {}", exe.display());
}
