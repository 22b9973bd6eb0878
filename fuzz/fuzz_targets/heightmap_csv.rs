//! CSV height maps: the input is `map.csv`, named by a small native
//! scenario (both layouts), read as `Scenario::from_text` reads it.
#![no_main]

use libfuzzer_sys::fuzz_target;
use vp4d::scenario::Format;

fuzz_target!(|data: &[u8]| {
    vp4d_fuzz::init();
    let dir = vp4d_fuzz::subdir("csv");
    vp4d_fuzz::write(&dir, "map.csv", data);
    let layout = if data.len().is_multiple_of(2) { "xy" } else { "yx" };
    let text = vp4d_fuzz::map_scenario(r#""csv": "map.csv""#, layout);
    let _ = vp4d::Scenario::from_text(&text, Format::Json, &dir);
});
