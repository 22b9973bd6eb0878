//! Native scenario files in YAML: `Scenario::from_text` (detection, the
//! schema, the world build, and the npy/CSV/glTF side files an input may
//! name), then the written-back native file must load again to the same
//! scenario.
#![no_main]

use libfuzzer_sys::fuzz_target;
use vp4d::scenario::Format;

fuzz_target!(|data: &[u8]| {
    vp4d_fuzz::init();
    if let Ok(text) = std::str::from_utf8(data) {
        vp4d_fuzz::scenario_text(text, Format::Yaml);
    }
});
