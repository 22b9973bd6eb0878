//! The header-only C++17 wrapper (bindings/cpp/vp4d.hpp): tests/cpp/include_test.cpp
//! includes vp4d.h and vp4d.hpp, builds warning-free under -Wall -Wextra
//! -Wpedantic -Werror, links against libvp4d.so and passes on the corpus.

mod common;

use std::path::Path;
use std::process::Command;

#[test]
fn the_cpp_wrapper_compiles_and_passes() {
    if !common::have_corpus() {
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let libs = common::lib_dir();
    let dir = tempfile::tempdir().unwrap();
    let exe = dir.path().join("include_test");
    let mut cc = Command::new("c++");
    cc.args(["-std=c++17", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-O1", "-g"])
        .arg("-I")
        .arg(root.join("include"))
        .arg("-I")
        .arg(root.join("bindings/cpp"))
        .arg(root.join("tests/cpp/include_test.cpp"))
        .arg("-o")
        .arg(&exe)
        .arg("-L")
        .arg(&libs)
        .arg("-lvp4d")
        .arg(format!("-Wl,-rpath,{}", libs.display()))
        .args(["-lpthread", "-ldl", "-lm"]);
    let status = cc.status().expect("c++ runs");
    assert!(status.success(), "compiling the C++ wrapper test failed: {cc:?}");

    let scenario = common::corpus_dir().join("split/seq.yaml");
    // cargo's LD_LIBRARY_PATH may list an older uplifted libvp4d.so first.
    let out = Command::new(&exe).env("LD_LIBRARY_PATH", &libs).arg(&scenario).output().expect("include_test runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "include_test failed ({}):\n{stdout}\n{stderr}", out.status);
    assert!(stdout.contains("C++ wrapper checks passed"), "{stdout}\n{stderr}");
}
