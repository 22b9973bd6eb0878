//! Score trajectories, planned by vp4d or from anywhere else (a DCC
//! timeline, a flight log): the view reward per step and its mean, and the
//! drones that come too close to each other.
//!
//!     cargo run --release --example evaluate -- [SCENARIO]
//!
//! Scores the drones hovering at their start poses, then the plan vp4d
//! makes; the plan's score is the one `plan::run` reported.

mod common;

use std::process::ExitCode;

use vp4d::Scenario;
use vp4d::coverage::CoverageEngine;
use vp4d::plan::{Evaluation, Trajectory, evaluate};

fn show(what: &str, e: &Evaluation) {
    // In full: tests/cargo_examples.rs compares the numbers.
    println!("{what}: mean view reward {} ({} drones in collisions)", e.mean_view_reward, e.collisions);
}

fn run() -> vp4d::Result<()> {
    let scenario = Scenario::load(common::scenario_path())?;
    let world = &scenario.world;
    let settings = common::settings(&scenario)?;
    // Scores depend on the rendering: score with the options planned with.
    let engine = CoverageEngine::new(world, settings.coverage)?;

    // A trajectory is one pose per step with the camera that films it.
    let horizon = world.time().horizon;
    let hover: Vec<Trajectory> = world
        .drones()
        .iter()
        .enumerate()
        .map(|(d, drone)| Trajectory {
            drone: d,
            camera: drone.camera,
            safety_radius: drone.safety_radius,
            poses: vec![drone.start; horizon],
            pitch: None,      // the camera mount's own tilt throughout
            velocities: None, // a hover: no primitives to fly
        })
        .collect();
    show("hover", &evaluate(world, &engine, &hover)?);

    let plan = vp4d::plan::run(world, &settings, &mut |_| true)?.expect("never cancelled");
    let scored = evaluate(world, &engine, &plan.trajectories)?;
    show("plan", &scored);
    let best = scored.view_reward_per_step.iter().copied().fold(0.0, f64::max);
    println!("best step: {best:.1}, same as the planner's score: {}", scored == plan.evaluation);
    Ok(())
}

fn main() -> ExitCode {
    common::main(run)
}
