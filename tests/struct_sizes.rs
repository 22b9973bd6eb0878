//! Every struct with a `struct_size` at each of its sizes (tests/c/struct_sizes.c),
//! in a heap block of exactly that size with a guard region after it, built
//! and run plainly and under AddressSanitizer and UBSan (the guard poisoned):
//! outputs filled three times in a row, reusing the struct, never write past
//! the caller's size and report the bytes they wrote; inputs larger than the
//! library's struct are accepted only with zeros past it.

mod common;

use std::path::Path;
use std::process::Command;

const SUCCESS: &str = "all struct size checks passed";

/// The lines the program prints for outputs must show the struct_size each
/// call wrote back: the caller's size when smaller, the library's otherwise.
fn check_report(stdout: &str) {
    let outs: Vec<&str> = stdout.lines().filter(|l| l.starts_with("out ")).collect();
    // 10 outputs and the 12 _desc_init calls at their own size and 16 bytes
    // more; the 2 summaries, the plan descriptor's init, the drone
    // descriptor (out and init), the replanner descriptor's init and the
    // mesh actor descriptor's init at their first size too.
    assert_eq!(outs.len(), 22 * 2 + 7, "{stdout}");
    for line in &outs {
        assert!(line.ends_with("past the caller's struct 0, past vp4d's own 0"), "{line}");
    }
    let count = |name: &str, sizes: &str| {
        outs.iter().filter(|l| l.starts_with(&format!("out {name} ")) && l.contains(sizes)).count()
    };
    let v1 = count("vp4d_plan_summary", "caller  40 bytes, vp4d  56: struct_size after 3 calls 40 40 40");
    assert_eq!(v1, 2, "the 0.1-sized summary keeps its 40 bytes when reused:\n{stdout}");
    let newer = count("vp4d_plan_summary", "caller  72 bytes, vp4d  56: struct_size after 3 calls 56 56 56");
    assert_eq!(newer, 2, "a newer caller's larger summary is told vp4d's size:\n{stdout}");
    let init = count("vp4d_plan_desc (init)", "caller  56 bytes, vp4d  80: struct_size after 3 calls 56 56 56");
    assert_eq!(init, 1, "a 0.1 caller's vp4d_plan_desc_init fills its 56 bytes:\n{stdout}");
    let drone = count("vp4d_drone_desc", "caller 112 bytes, vp4d 120: struct_size after 3 calls 112 112 112");
    assert_eq!(drone, 2, "a caller from before max_yaw_acceleration gets its 112 bytes:\n{stdout}");
    let replanner =
        count("vp4d_replanner_desc (init)", "caller  48 bytes, vp4d  64: struct_size after 3 calls 48 48 48");
    assert_eq!(replanner, 1, "a 0.3 caller's vp4d_replanner_desc_init fills its 48 bytes:\n{stdout}");
    let mesh_actor =
        count("vp4d_mesh_actor_desc (init)", "caller  88 bytes, vp4d 112: struct_size after 3 calls 88 88 88");
    assert_eq!(mesh_actor, 1, "a 0.4 caller's vp4d_mesh_actor_desc_init fills its 88 bytes:\n{stdout}");
    assert_eq!(stdout.lines().filter(|l| l.starts_with("in  ")).count(), 12, "{stdout}");
}

#[test]
fn every_struct_at_every_size_reused_three_times_stays_inside_the_callers_memory() {
    let dir = tempfile::tempdir().unwrap();
    let lib = common::lib_dir().join("libvp4d.a");
    let link = [lib.to_str().unwrap()];
    let plain = dir.path().join("struct_sizes");
    common::cc::compile("struct_sizes.c", &plain, &link);
    let stdout = common::cc::run(Command::new(&plain).env("VP4D_GPU", "off").arg(dir.path()), SUCCESS);
    check_report(&stdout);
    print!("{stdout}");
    if !common::cc::sanitizers_available("the struct size checks", dir.path()) {
        return;
    }
    let sanitized = dir.path().join("struct_sizes_sanitized");
    common::cc::compile_sanitized(Path::new("struct_sizes.c"), &sanitized, &link);
    let out = common::cc::run_sanitized(Command::new(&sanitized).env("VP4D_GPU", "off").arg(dir.path()), SUCCESS);
    assert_eq!(out, stdout, "the sanitized run printed something else");
}

/// The guard is live: a program that writes one byte past a struct's
/// `struct_size` into the poisoned guard is reported by ASan (so a clean
/// run above means vp4d wrote nothing there).
#[test]
fn asan_reports_a_write_into_the_guard() {
    let dir = tempfile::tempdir().unwrap();
    if !common::cc::sanitizers_available("the struct size guard", dir.path()) {
        return;
    }
    let source = dir.path().join("guard.c");
    std::fs::write(
        &source,
        "#include <stdlib.h>\n#include <string.h>\n#include <sanitizer/asan_interface.h>\n\
         int main(void) {\n\
             unsigned char *volatile p = malloc(40 + 64);\n\
             ASAN_POISON_MEMORY_REGION(p + 40, 64);\n\
             memset(p, 0, 41);\n\
             return 0;\n\
         }\n",
    )
    .unwrap();
    let exe = dir.path().join("guard");
    let lib = common::lib_dir().join("libvp4d.a");
    common::cc::compile_sanitized(&source, &exe, &[lib.to_str().unwrap()]);
    let out = common::cc::sanitizer_env(&mut Command::new(&exe)).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && stderr.contains("ERROR: AddressSanitizer"), "{stderr}");
}
