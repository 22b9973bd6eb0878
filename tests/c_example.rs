//! examples/c/plan.c: builds warning-free as C99 against libvp4d.a, plans a
//! corpus scenario, and reports a missing file with its status and exit 1.

mod common;

use std::path::Path;
use std::process::{Command, Output};

fn build(out: &Path) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut cc = Command::new("cc");
    cc.args(["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-O1", "-g"])
        .arg("-I")
        .arg(root.join("include"))
        .arg(root.join("examples/c/plan.c"))
        .arg("-o")
        .arg(out)
        .arg(common::lib_dir().join("libvp4d.a"))
        .args(["-lpthread", "-ldl", "-lm"]);
    let status = cc.status().expect("cc runs");
    assert!(status.success(), "compiling examples/c/plan.c failed: {cc:?}");
}

fn text(out: &Output) -> (String, String) {
    (String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn the_c_example_plans_and_reports_errors() {
    if !common::have_corpus() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let exe = dir.path().join("plan");
    build(&exe);

    let scenario = common::corpus_dir().join("split/seq.yaml");
    let out = Command::new(&exe).arg(&scenario).output().expect("plan runs");
    let (stdout, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(0), "plan {} failed:\n{stdout}\n{stderr}", scenario.display());
    assert!(stdout.contains("mean view reward per drone"), "{stdout}");
    // 4 drones x 15 steps of "t x y z yaw".
    let pose_lines = stdout.lines().filter(|l| l.split_whitespace().count() == 5).count();
    assert_eq!(pose_lines, 4 * 15, "{stdout}");

    let missing = dir.path().join("missing.yaml");
    let out = Command::new(&exe).arg(&missing).output().expect("plan runs");
    let (stdout, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(1), "{stdout}\n{stderr}");
    assert!(stderr.contains("VP4D_STATUS_IO"), "{stderr}");
    assert!(stderr.contains("missing.yaml"), "{stderr}");
}
