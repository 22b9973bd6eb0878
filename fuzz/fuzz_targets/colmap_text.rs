//! COLMAP text models: the input is `cameras.txt`, `images.txt` and
//! `points3D.txt` joined by the line `=====` (no second separator: no
//! `points3D.txt`), read by `colmap::load_text`; a model that loads is
//! clustered (a small one, by a method and target the input picks).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    vp4d_fuzz::init();
    let dir = vp4d_fuzz::subdir("colmap_text");
    let mut parts = vp4d_fuzz::split_parts(data, vp4d_fuzz::TEXT_SEPARATOR);
    vp4d_fuzz::write(&dir, "cameras.txt", parts.next().unwrap_or_default());
    vp4d_fuzz::write(&dir, "images.txt", parts.next().unwrap_or_default());
    match parts.next() {
        Some(p) => drop(vp4d_fuzz::write(&dir, "points3D.txt", p)),
        None => vp4d_fuzz::remove(&dir, "points3D.txt"),
    }
    if let Ok(model) = vp4d::cluster::colmap::load_text(&dir) {
        vp4d_fuzz::cluster_small(&model, data);
    }
});
