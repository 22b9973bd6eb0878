//! GreedyPerspectives experiment files (`seq.yaml`, `form.yaml`, ...):
//! `Scenario::from_text` with `map.file` resolved in a folder holding the
//! corpus's `split/map.npy` as `map.npy`, then the native file written
//! back must load again to the same scenario.
#![no_main]

use libfuzzer_sys::fuzz_target;
use vp4d::scenario::Format;

fuzz_target!(|data: &[u8]| {
    vp4d_fuzz::init();
    let Ok(text) = std::str::from_utf8(data) else { return };
    let dir = vp4d_fuzz::gp_dir();
    let Ok(s) = vp4d::Scenario::from_text(text, Format::Yaml, dir) else { return };
    let back = s.to_native(Format::Yaml).unwrap_or_else(|e| panic!("an imported scenario cannot be written back: {e}"));
    match vp4d::Scenario::from_text(&back, Format::Yaml, dir) {
        Ok(again) => assert!(again == s, "the written-back scenario loads differently:\n{back}"),
        Err(e) => panic!("the written-back scenario does not load: {e}\n{back}"),
    }
});
