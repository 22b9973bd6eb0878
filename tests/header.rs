//! include/vp4d.h is what the pinned cbindgen generates from src/ffi, and
//! the version macros agree with Cargo.toml.

use std::path::Path;

fn generate() -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(root.join("cbindgen.toml")).expect("cbindgen.toml");
    let mut out = Vec::new();
    // Only the C layer: src/ffi/mod.rs pulls in its own files, nothing else of the crate.
    cbindgen::Builder::new()
        .with_config(config)
        .with_src(root.join("src/ffi/mod.rs"))
        .generate()
        .expect("cbindgen runs")
        .write(&mut out);
    String::from_utf8(out).unwrap()
}

#[test]
fn the_checked_in_header_is_fresh() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("include/vp4d.h");
    let fresh = generate();
    if std::env::var_os("VP4D_BLESS").is_some() {
        std::fs::write(&path, &fresh).unwrap();
    }
    let checked_in = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(checked_in == fresh, "include/vp4d.h is stale: regenerate with VP4D_BLESS=1 cargo test --test header");
    assert_eq!(fresh.matches("vp4d_status vp4d_plan_run(").count(), 1, "each function declared once");
    // A test hook, not API: tests/c/harness.c declares it itself.
    assert!(!fresh.contains("vp4d_test_panic"), "vp4d_test_panic must stay out of the header");
}

#[test]
fn version_macros_match_cargo_toml() {
    use vp4d::ffi::*;
    assert_eq!(VP4D_VERSION_MAJOR.to_string(), env!("CARGO_PKG_VERSION_MAJOR"));
    assert_eq!(VP4D_VERSION_MINOR.to_string(), env!("CARGO_PKG_VERSION_MINOR"));
    assert_eq!(VP4D_VERSION_PATCH.to_string(), env!("CARGO_PKG_VERSION_PATCH"));
    let header = include_str!("../include/vp4d.h");
    assert!(header.contains(&format!("#define VP4D_VERSION_MAJOR {VP4D_VERSION_MAJOR}")));
    assert!(header.contains(&format!("#define VP4D_ABI_VERSION {VP4D_ABI_VERSION}")));
    assert_eq!(vp4d_abi_version(), VP4D_ABI_VERSION);
}
