//! Ask what one camera sees: pixels and pixel density (PPA, pixels per
//! square metre) of every actor face, through the set's obstacles and the
//! other actors.
//!
//!     cargo run --release --example query -- [SCENARIO]
//!
//! Looks through drone 0's camera from its start pose at step 0, then asks
//! for every drone at once (a batch, rendered in parallel).

mod common;

use std::process::ExitCode;

use vp4d::Scenario;
use vp4d::coverage::{Backend, CoverageEngine, CoverageOptions, Query};

/// Render at a tenth of the camera's resolution; counts are still reported
/// at full resolution (each render pixel stands for 100 camera pixels).
const RENDER_SCALE: f64 = 0.1;

fn run() -> vp4d::Result<()> {
    let world = Scenario::load(common::scenario_path())?.world;
    // One engine per world: it holds the prepared geometry and is `Sync`,
    // so share it between threads. `Backend::Auto` would take a GPU when the
    // build has the `gpu` feature; the CPU gives the same counts everywhere.
    let options = CoverageOptions { render_scale: Some(RENDER_SCALE), backend: Backend::Cpu, ..Default::default() };
    let engine = CoverageEngine::new(&world, options)?;

    let drone = world.drones().first().expect("the scenario has a drone");
    let (pose, t) = (drone.start, 0);
    let image = engine.query(&drone.camera, &pose, t)?;
    println!("drone 0 at ({:.2}, {:.2}, {:.2}) yaw {:.3} rad, step {t}", pose.x, pose.y, pose.z, pose.yaw);
    for f in image.faces().filter(|f| f.pixels > 0.0) {
        println!("  actor {} face {}: {:.0} pixels, {:.1} px/m2", f.actor, f.face, f.pixels, f.ppa);
    }
    for (a, actor) in world.actors().iter().enumerate() {
        println!("actor {a} ({}): {} pixels", actor.name(), image.actor_pixels(a));
    }

    // A batch: every drone's start view at step 0, answered in order.
    let queries: Vec<Query> = world.drones().iter().map(|d| Query { camera: d.camera, pose: d.start, t: 0 }).collect();
    for (d, image) in engine.query_many(&queries)?.iter().enumerate() {
        println!("drone {d}: {} pixels of actors in view", image.total_pixels());
    }
    Ok(())
}

fn main() -> ExitCode {
    common::main(run)
}
