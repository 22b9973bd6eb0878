//! The `vp4d` program: exit codes, one-line errors, summaries, conversion.

mod common;

use std::process::{Command, Output};

use common::corpus_dir;

fn vp4d(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vp4d")).args(args).output().expect("run vp4d")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn validate_prints_a_summary() {
    let file = corpus_dir().join("corridor/seq.yaml");
    let out = vp4d(&["validate", file.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let s = text(&out.stdout);
    for needle in [
        "30 x 30 cells of 1 m",
        "281 cells at or above 5 m",
        "17 steps of 0.3 s",
        "actors    2 with 24 faces",
        "drones    2",
        "cell (18, 7) heading 0",
        "render scale 0.1",
    ] {
        assert!(s.contains(needle), "summary lacks `{needle}`:\n{s}");
    }
    assert!(s.lines().count() < 40, "one screen");
}

#[test]
fn validate_with_a_start_configuration() {
    let dir = corpus_dir().join("split");
    let (seq, csv) = (dir.join("seq.yaml"), dir.join("starts.csv"));
    let out = vp4d(&["validate", seq.to_str().unwrap(), "--starts", csv.to_str().unwrap(), "--start-set", "1"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    // Set 1 starts drone 0 at (14, 1).
    assert!(text(&out.stdout).contains("start (14, 1, 5)"), "{}", text(&out.stdout));
    let out = vp4d(&["validate", seq.to_str().unwrap(), "--starts", csv.to_str().unwrap(), "--start-set", "12"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("10 configurations"), "{}", text(&out.stderr));
}

#[test]
fn errors_are_one_line_with_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.yaml");
    std::fs::write(&bad, "format: vp4d-scenario\nversion: 1\ntime: {horizon: 0, step: 1}\n").unwrap();
    let missing = dir.path().join("missing.yaml");
    for (args, needle) in [
        (vec!["validate", missing.to_str().unwrap()], "missing.yaml"),
        (vec!["validate", bad.to_str().unwrap()], "missing field"),
    ] {
        let out = vp4d(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = text(&out.stderr);
        assert!(err.starts_with("error: ") && err.contains(needle), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: one line: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // Unknown subcommands and flags are usage errors (clap), also exit 2.
    assert_eq!(vp4d(&["frobnicate"]).status.code(), Some(2));
}

#[test]
fn convert_writes_a_native_file_that_validates() {
    let dir = tempfile::tempdir().unwrap();
    let src = corpus_dir().join("forest/seq.yaml");
    for ext in ["yaml", "json", "toml"] {
        let out_path = dir.path().join(format!("forest.{ext}"));
        let out = vp4d(&["convert", src.to_str().unwrap(), "--to", out_path.to_str().unwrap()]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        let written = std::fs::read_to_string(&out_path).unwrap();
        assert!(written.contains("vp4d-scenario"));
        let a = vp4d(&["validate", src.to_str().unwrap()]);
        let b = vp4d(&["validate", out_path.to_str().unwrap()]);
        assert!(b.status.success(), "{}", text(&b.stderr));
        // Same world, same summary (the name travels inside the file).
        assert_eq!(text(&a.stdout), text(&b.stdout));
    }
    let out = vp4d(&["convert", src.to_str().unwrap(), "--to", dir.path().join("x.txt").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("output format"));
}
