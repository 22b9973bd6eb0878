//! `.npy` height maps: the input is `map.npy`, named by a small native
//! scenario (both layouts), read as `Scenario::from_text` reads it.
#![no_main]

use libfuzzer_sys::fuzz_target;
use vp4d::scenario::Format;

fuzz_target!(|data: &[u8]| {
    vp4d_fuzz::init();
    let dir = vp4d_fuzz::subdir("npy");
    vp4d_fuzz::write(&dir, "map.npy", data);
    // The layout from the input's length, so that both are reached without
    // spending input bytes on it.
    let layout = if data.len().is_multiple_of(2) { "xy" } else { "yx" };
    let text = vp4d_fuzz::map_scenario(r#""npy": "map.npy""#, layout);
    let _ = vp4d::Scenario::from_text(&text, Format::Json, &dir);
});
