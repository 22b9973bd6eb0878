//! Plan every drone's trajectory and print the plan's score.
//!
//!     cargo run --release --example plan -- [SCENARIO]
//!
//! The planner and its settings are what the scenario's `planner:` block
//! asks for (sequential greedy planning with inter-robot constraints when
//! it has none), rendered at scale 0.1 on the CPU.

mod common;

use std::process::ExitCode;

use vp4d::Scenario;

fn run() -> vp4d::Result<()> {
    let scenario = Scenario::load(common::scenario_path())?;
    let world = &scenario.world;
    let settings = common::settings(&scenario)?;
    // The callback gets the fraction done; returning false cancels the run,
    // which then returns Ok(None).
    let mut progress = |_fraction: f64| true;
    let plan = vp4d::plan::run(world, &settings, &mut progress)?.expect("never cancelled");
    let e = &plan.evaluation;
    println!("{}: {} planner, {} drones", world.name(), plan.planner.name(), plan.trajectories.len());
    // Printed in full (Rust's shortest exact form): tests/cargo_examples.rs
    // compares it with its own run.
    println!("mean view reward: {}", e.mean_view_reward);
    println!("per drone: {:.1}, drones in collisions: {}", e.mean_view_reward_per_drone, e.collisions);
    println!("{} views rendered in {:.2} s", plan.views_rendered, plan.wall_seconds);
    for tr in &plan.trajectories {
        let (first, last) = (tr.poses[0], tr.poses[tr.poses.len() - 1]);
        println!(
            "  drone {}: ({:.1}, {:.1}) -> ({:.1}, {:.1}) over {} steps",
            tr.drone,
            first.x,
            first.y,
            last.x,
            last.y,
            tr.poses.len()
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    common::main(run)
}
