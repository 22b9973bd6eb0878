//! Live use: replan every tick from where the drones and actors really are
//! (receding horizon), and fly each drone to the next pose of its plan.
//!
//!     cargo run --release --example replan -- [SCENARIO]
//!
//! Here the "observed" actors are the scenario's own script; a host reports
//! what its tracking sees, and the drones' measured poses.

mod common;

use std::process::ExitCode;

use vp4d::Scenario;
use vp4d::live::{ActorInput, Observation, OnlineSettings, Replanner};

/// Ticks to run, one per world step.
const TICKS: usize = 4;
/// Steps each tick plans ahead.
const HORIZON: usize = 5;

fn run() -> vp4d::Result<()> {
    let world = Scenario::load(common::scenario_path())?.world;
    // The defaults: the view search per drone, the CPU at render scale 0.1,
    // and a 100 ms budget per tick, after which drones not planned yet fly
    // the last tick's plan. Without a budget every tick plans every drone,
    // so that the output does not depend on the machine's speed.
    let settings = OnlineSettings { horizon: HORIZON, budget: None, ..OnlineSettings::new(&world) };
    let mut replanner = Replanner::new(&world, settings)?;
    let step = world.time().step;
    let mut drones: Vec<_> = world.drones().iter().map(|d| d.start).collect();
    for k in 0..TICKS.min(world.time().horizon - 1) {
        let obs = Observation {
            time: k as f64 * step,
            drones: drones.clone(),
            velocities: Vec::new(),
            // The actors' poses now; the replanner's built-in predictor
            // extrapolates them (`ActorInput::Predicted` gives your own).
            actors: ActorInput::Observed(world.actors().iter().map(|a| a.pose(k)).collect()),
        };
        let plan = replanner.tick(obs, None)?;
        let reward: f64 = plan.view_rewards.iter().sum();
        println!(
            "tick {k} at {:.1} s: {} views rendered, {} reused, window reward {reward:.1}, {:.1} ms",
            plan.time, plan.stats.views_rendered, plan.stats.views_reused, plan.stats.millis
        );
        for (d, p) in plan.next.iter().enumerate() {
            // In full: tests/cargo_examples.rs compares them with its own run.
            println!("  next {k} {d}: {} {} {} {}", p.x, p.y, p.z, p.yaw);
        }
        // The drones fly there (a host sends `plan.next` to the autopilot).
        drones.clone_from(&plan.next);
    }
    Ok(())
}

fn main() -> ExitCode {
    common::main(run)
}
