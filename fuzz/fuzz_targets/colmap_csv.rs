//! CSV files of camera poses for the clustering (`colmap::load_csv`); a
//! model that loads is clustered (a small one).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    vp4d_fuzz::init();
    let dir = vp4d_fuzz::subdir("colmap_csv");
    let path = vp4d_fuzz::write(&dir, "poses.csv", data);
    if let Ok(model) = vp4d::cluster::colmap::load_csv(&path) {
        vp4d_fuzz::cluster_small(&model, data);
    }
});
