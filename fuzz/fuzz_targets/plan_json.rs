//! Plan and trajectory JSON as `vp4d evaluate` and `vp4d_evaluate_trajectories`
//! read it: `export::plan_json::parse_trajectories`, then `trajectories_from_json`
//! on the bundled `tiny` world, then `plan::evaluate` (views rendered at a
//! small scale so that one input stays in milliseconds).
#![no_main]

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use vp4d::coverage::{CoverageEngine, CoverageOptions};
use vp4d::scenario::Format;
use vp4d::{Scenario, World};

fn setup() -> &'static (World, CoverageEngine) {
    static S: OnceLock<(World, CoverageEngine)> = OnceLock::new();
    S.get_or_init(|| {
        let text = include_str!("../../examples/scenarios/tiny.json");
        let world = Scenario::from_text(text, Format::Json, vp4d_fuzz::scenario_dir()).expect("tiny.json loads").world;
        let options = CoverageOptions { render_scale: Some(0.02), threads: Some(0), ..Default::default() };
        let engine = CoverageEngine::new(&world, options).expect("the engine of tiny.json");
        (world, engine)
    })
}

fuzz_target!(|data: &[u8]| {
    vp4d_fuzz::init();
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(list) = vp4d::export::plan_json::parse_trajectories(text) else { return };
    let (world, engine) = setup();
    let camera = world.drones().first().map(|d| d.camera);
    for default in [None, camera] {
        if let Ok(trs) = vp4d::export::plan_json::trajectories_from_json(world, &list, default) {
            let _ = vp4d::plan::evaluate(world, engine, &trs);
        }
    }
});
