//! Installing for C/C++ hosts: bindings/install.sh lays out the libraries,
//! headers, pkg-config file and CMake package; a C program builds with
//! pkg-config and the C++ example with find_package(vp4d CONFIG).

mod common;

use std::path::Path;
use std::process::Command;

fn ok(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap_or_else(|e| panic!("{cmd:?}: {e}"));
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{cmd:?} failed:\n{text}");
    text
}

fn have(tool: &str) -> bool {
    let found = Command::new(tool).arg("--version").output().is_ok_and(|o| o.status.success());
    assert!(found || std::env::var_os("CI").is_none(), "CI must have {tool} (.ci/run installs it)");
    found
}

#[test]
fn install_then_build_with_pkg_config_and_cmake() {
    if !common::have_corpus() {
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let prefix = dir.path().join("prefix");
    ok(Command::new("bash")
        .arg(root.join("bindings/install.sh"))
        .arg("--prefix")
        .arg(&prefix)
        .arg("--lib-dir")
        .arg(common::lib_dir()));
    for f in [
        "lib/libvp4d.a",
        "lib/libvp4d.so",
        "include/vp4d.h",
        "include/vp4d.hpp",
        "lib/pkgconfig/vp4d.pc",
        "lib/cmake/vp4d/vp4dConfig.cmake",
        "lib/cmake/vp4d/vp4dConfigVersion.cmake",
    ] {
        assert!(prefix.join(f).is_file(), "{f} installed");
    }
    let pc = std::fs::read_to_string(prefix.join("lib/pkgconfig/vp4d.pc")).unwrap();
    assert!(pc.contains(&format!("Version: {}", env!("CARGO_PKG_VERSION"))));
    let scenario = common::corpus_dir().join("split/seq.yaml");

    if have("pkg-config") {
        let flags = ok(Command::new("pkg-config")
            .args(["--cflags", "--libs", "vp4d"])
            .env("PKG_CONFIG_PATH", prefix.join("lib/pkgconfig")));
        let exe = dir.path().join("plan_c");
        let mut cc = Command::new("cc");
        cc.args(["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror"])
            .arg(root.join("examples/c/plan.c"))
            .arg("-o")
            .arg(&exe)
            .args(flags.split_whitespace())
            .arg(format!("-Wl,-rpath,{}", prefix.join("lib").display()))
            .args(["-lpthread", "-ldl", "-lm"]);
        ok(&mut cc);
        let installed = prefix.join("lib");
        assert!(ok(Command::new(&exe).env("LD_LIBRARY_PATH", &installed).arg(&scenario)).contains("mean view reward"));
    }
    if have("cmake") {
        let build = dir.path().join("build");
        ok(Command::new("cmake")
            .arg("-S")
            .arg(root.join("examples/cpp"))
            .arg("-B")
            .arg(&build)
            .arg(format!("-DCMAKE_PREFIX_PATH={}", prefix.display())));
        ok(Command::new("cmake").arg("--build").arg(&build));
        let out = ok(Command::new(build.join("vp4d_plan")).env("LD_LIBRARY_PATH", prefix.join("lib")).arg(&scenario));
        assert!(out.contains("drone 3:") && out.contains("mean view reward per drone"), "{out}");
    }
}

/// The GPU backend is opt-in: without the `gpu` feature wgpu is not even in
/// the dependency graph (so a CPU-only build never compiles it).
#[test]
fn wgpu_is_only_in_the_gpu_build() {
    let tree = |features: &[&str]| {
        Command::new(env!("CARGO"))
            .args(["tree", "--offline", "-e", "normal", "-i", "wgpu"])
            .args(features)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .expect("cargo tree runs")
    };
    let without = tree(&[]);
    assert!(!without.status.success(), "wgpu in the default build:\n{}", String::from_utf8_lossy(&without.stdout));
    let with = tree(&["--features", "gpu"]);
    assert!(with.status.success(), "{}", String::from_utf8_lossy(&with.stderr));
    assert!(String::from_utf8_lossy(&with.stdout).starts_with("wgpu v30."), "wgpu 30 is pinned");
}
