//! COLMAP binary models: the input is two little-endian u32 lengths, then
//! `cameras.bin` and `images.bin` of those lengths (cut to what the input
//! has), then `points3D.bin` (none when nothing is left), read by
//! `colmap::load_binary`; a model that loads is clustered (a small one).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    vp4d_fuzz::init();
    let dir = vp4d_fuzz::subdir("colmap_binary");
    let (cameras, images, points) = vp4d_fuzz::length_prefixed(data);
    vp4d_fuzz::write(&dir, "cameras.bin", cameras);
    vp4d_fuzz::write(&dir, "images.bin", images);
    match points {
        Some(p) => drop(vp4d_fuzz::write(&dir, "points3D.bin", p)),
        None => vp4d_fuzz::remove(&dir, "points3D.bin"),
    }
    if let Ok(model) = vp4d::cluster::colmap::load_binary(&dir) {
        vp4d_fuzz::cluster_small(&model, data);
    }
});
