//! The C harness (tests/c/harness.c) and the C cluster program
//! (tests/c/cluster.c) built with AddressSanitizer (LeakSanitizer
//! included) and UndefinedBehaviorSanitizer against the static library,
//! beside the valgrind runs of tests/c_abi.rs and tests/c_cluster.rs. The
//! C code is instrumented, the library is not, but every allocation either
//! side makes goes through ASan's malloc: a handle or a string that vp4d
//! leaks, frees twice or frees wrongly is reported, as are the library's
//! copies through memcpy and memmove (which ASan checks) past a caller's
//! buffer, and the C side's own bad accesses and undefined behaviour. Each
//! run must exit 0, leave no report on stderr and print what the same
//! program prints unsanitized, byte for byte (the unsanitized output is
//! what c_abi.rs and c_cluster.rs compare with Rust's). Negative controls
//! prove the sanitizers are live.

mod common;

use std::path::Path;
use std::process::Command;
use std::time::Instant;

/// Control programs, compiled and linked exactly as the harness is, and
/// what each must print: each must be stopped by its sanitizer, or a build
/// or an environment that silently dropped one would let every run below
/// pass.
const CONTROLS: [(&str, &str, &[&str]); 5] = [
    (
        "heap_overflow",
        // One byte past an 8-byte block, of a size and at an index the
        // compiler cannot see (argc is 1: UBSan's object-size check would
        // report a size it knew before ASan could), read back so that the
        // store is not dropped.
        "#include <stdlib.h>\n\
         #include <string.h>\n\
         int main(int argc, char **argv) {\n\
             char *p = malloc((size_t)(7 + argc));\n\
             int r;\n\
             (void)argv;\n\
             if (p == NULL) return 2;\n\
             memset(p, 0, 8);\n\
             p[7 + argc] = 1;\n\
             r = p[7 + argc];\n\
             free(p);\n\
             return r - 1;\n\
         }\n",
        &["ERROR: AddressSanitizer: heap-buffer-overflow"],
    ),
    (
        "leak",
        // Blocks whose last pointer is overwritten; only the final one may
        // still sit in a register or a stack slot that LSan scans.
        "#include <stdlib.h>\n\
         void *volatile sink;\n\
         int main(void) {\n\
             int i;\n\
             for (i = 0; i < 16; i++) sink = malloc(1000 + (size_t)i);\n\
             sink = NULL;\n\
             return 0;\n\
         }\n",
        &["ERROR: LeakSanitizer: detected memory leaks"],
    ),
    (
        // The library is not instrumented, but its allocations go through
        // the sanitizer's malloc: a handle the host never frees is a leak
        // with the library's frames in its stack.
        "leaked_vp4d_builder",
        "#include <stddef.h>\n\
         #include \"vp4d.h\"\n\
         void *volatile sink;\n\
         int main(void) {\n\
             vp4d_world_builder_desc d;\n\
             vp4d_world_builder *b = NULL;\n\
             int i;\n\
             d.struct_size = sizeof d;\n\
             vp4d_world_builder_desc_init(&d);\n\
             d.map_nx = 2; d.map_ny = 2; d.steps = 2;\n\
             for (i = 0; i < 4; i++) {\n\
                 if (vp4d_world_builder_new(&d, &b) != VP4D_STATUS_OK) return 2;\n\
                 sink = b;\n\
                 b = NULL;\n\
             }\n\
             sink = NULL;\n\
             return 0;\n\
         }\n",
        &["ERROR: LeakSanitizer: detected memory leaks", "Direct leak of", "vp4d::ffi"],
    ),
    (
        // The library writes into a 4-byte buffer whose capacity the
        // caller gives as 256 (breaking the "out" rule on purpose): its
        // copy goes through memcpy, which ASan checks.
        "library_copy_past_a_buffer",
        "#include <stdlib.h>\n\
         #include \"vp4d.h\"\n\
         vp4d_status vp4d_test_panic(void);\n\
         int main(int argc, char **argv) {\n\
             char *buf = malloc((size_t)(3 + argc));\n\
             size_t len = 0;\n\
             vp4d_status s;\n\
             (void)argv;\n\
             if (buf == NULL) return 2;\n\
             vp4d_test_panic(); /* a last error longer than 4 bytes */\n\
             s = vp4d_last_error_copy(buf, 256, &len);\n\
             free(buf);\n\
             return s == VP4D_STATUS_OK ? 0 : 3;\n\
         }\n",
        &["ERROR: AddressSanitizer: heap-buffer-overflow", "WRITE of size"],
    ),
    (
        "signed_overflow",
        "#include <limits.h>\n\
         int main(int argc, char **argv) {\n\
             int x = INT_MAX - 1 + argc;\n\
             (void)argv;\n\
             x += argc;\n\
             return x == 0;\n\
         }\n",
        &["runtime error: signed integer overflow"],
    ),
];

#[test]
fn the_sanitizers_report_overflows_leaks_and_undefined_behaviour() {
    let dir = tempfile::tempdir().unwrap();
    if !common::cc::sanitizers_available("the negative controls", dir.path()) {
        return;
    }
    let lib = common::lib_dir().join("libvp4d.a");
    for (name, source, reports) in CONTROLS {
        let (c, exe) = (dir.path().join(format!("{name}.c")), dir.path().join(name));
        std::fs::write(&c, source).unwrap();
        common::cc::compile_sanitized(&c, &exe, &[lib.to_str().unwrap()]);
        let out = common::cc::sanitizer_env(&mut Command::new(&exe)).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{name}: the sanitized control exited 0; stderr:\n{stderr}");
        for report in reports {
            assert!(stderr.contains(report), "{name}: no {report:?} on stderr:\n{stderr}");
        }
        println!("control {name}: {}, reported {reports:?}", out.status);
    }
}

/// What the harness prints when every check passed.
const HARNESS_SUCCESS: &str = "all C ABI checks passed";

#[test]
fn the_c_harness_runs_clean_under_asan_lsan_and_ubsan() {
    if !common::have_corpus() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    if !common::cc::sanitizers_available("the C harness", dir.path()) {
        return;
    }
    let lib = common::lib_dir().join("libvp4d.a");
    let link = [lib.to_str().unwrap()];
    let scenario = common::corpus_dir().join("split/seq.yaml");
    let (plain, sanitized) = (dir.path().join("harness"), dir.path().join("harness_sanitized"));
    common::cc::compile("harness.c", &plain, &link);
    common::cc::compile_sanitized(Path::new("harness.c"), &sanitized, &link);
    // Its own copy of the glTF street: the harness writes a truncated copy
    // beside it.
    let scene = dir.path().join("street.glb");
    std::fs::copy(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/street.glb"), &scene).unwrap();
    let run = |exe: &Path, out: &Path, sanitize: bool| {
        let mut cmd = Command::new(exe);
        // Off the GPU, as under valgrind: Mesa's Vulkan drivers and loader
        // would report their own leaks; VP4D_HARNESS_GPU unset skips the
        // harness's GPU section.
        cmd.env("VP4D_GPU", "off").env_remove("VP4D_HARNESS_GPU").env("VP4D_HARNESS_SCENE", &scene);
        cmd.arg(&scenario).arg(out);
        let start = Instant::now();
        let stdout = if sanitize {
            common::cc::run_sanitized(&mut cmd, HARNESS_SUCCESS)
        } else {
            common::cc::run(&mut cmd, HARNESS_SUCCESS)
        };
        (stdout, std::fs::read(out).unwrap(), start.elapsed())
    };
    let (want_stdout, want_file, plain_time) = run(&plain, &dir.path().join("plan.txt"), false);
    let (stdout, file, sanitized_time) = run(&sanitized, &dir.path().join("plan-sanitized.txt"), true);
    assert!(!want_file.is_empty(), "the harness wrote no plan");
    assert_eq!(stdout, want_stdout, "the sanitized harness printed something else");
    assert!(file == want_file, "the sanitized harness's plan and smoothing differ from the unsanitized run's");
    println!(
        "harness: clean under ASan, LSan and UBSan, {} bytes of plan output as unsanitized; {:.1} s (unsanitized \
         {:.1} s)",
        file.len(),
        sanitized_time.as_secs_f64(),
        plain_time.as_secs_f64()
    );
}

/// What the cluster program prints when every check passed.
const CLUSTER_SUCCESS: &str = "all C cluster checks passed";

#[test]
fn the_c_cluster_program_runs_clean_under_asan_lsan_and_ubsan() {
    let dir = tempfile::tempdir().unwrap();
    if !common::cc::sanitizers_available("the C cluster program", dir.path()) {
        return;
    }
    let lib = common::lib_dir().join("libvp4d.a");
    let link = [lib.to_str().unwrap()];
    // Two buildings with 12 cameras each and shared tie points: every
    // method groups it, with and without medoids and a fitted ground.
    let model = dir.path().join("model");
    vp4d::cluster::colmap::write_text(&common::synth::two_buildings().model, &model).unwrap();
    let (plain, sanitized) = (dir.path().join("cluster"), dir.path().join("cluster_sanitized"));
    common::cc::compile("cluster.c", &plain, &link);
    common::cc::compile_sanitized(Path::new("cluster.c"), &sanitized, &link);
    let want = common::cc::run(Command::new(&plain).arg(&model), CLUSTER_SUCCESS);
    let start = Instant::now();
    let got = common::cc::run_sanitized(Command::new(&sanitized).arg(&model), CLUSTER_SUCCESS);
    assert!(want.contains("medoids shared-points size=4 "), "the model did not exercise every method:\n{want}");
    assert_eq!(got, want, "the sanitized cluster program printed something else");
    println!(
        "cluster: clean under ASan, LSan and UBSan, {} lines as unsanitized; {:.1} s",
        got.lines().count(),
        start.elapsed().as_secs_f64()
    );
}
