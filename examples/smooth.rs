//! Turn a plan (one lattice pose per step) into trajectories a drone can
//! fly: minimum-jerk splines through every step pose, re-timed to the
//! drones' speed, acceleration and yaw-rate limits, checked for clearance
//! every 0.05 s, and sampled at 20 Hz as a flight controller or a DCC
//! timeline takes them.
//!
//!     cargo run --release --example smooth -- [SCENARIO]

mod common;

use std::process::ExitCode;

use vp4d::Scenario;
use vp4d::coverage::CoverageEngine;
use vp4d::flight::smooth::{DEFAULT_SAMPLE_RATE, SmoothSettings, smooth};

fn run() -> vp4d::Result<()> {
    let scenario = Scenario::load(common::scenario_path())?;
    let world = &scenario.world;
    let settings = common::settings(&scenario)?;
    let plan = vp4d::plan::run(world, &settings, &mut |_| true)?.expect("never cancelled");

    // The defaults: each drone's own limits, and an error when a trajectory
    // still fails its clearance check after the local fallbacks
    // (`OnViolation::Flag` returns it with the violations listed instead).
    let smoothed = smooth(world, &plan.trajectories, &SmoothSettings::default())?;
    println!(
        "smoothed {} drones: {:.2} s (plan {:.2} s), {} segments re-timed, max lag {:.2} s, clear: {}",
        smoothed.trajectories.len(),
        smoothed.duration(),
        smoothed.plan_duration(),
        smoothed.retimed_segments(),
        smoothed.max_lag(),
        smoothed.is_clear()
    );
    for tr in &smoothed.trajectories {
        let samples = tr.samples(DEFAULT_SAMPLE_RATE)?;
        let top = samples.iter().map(|s| s.speed()).fold(0.0, f64::max);
        let last = samples.last().expect("at least one sample");
        println!(
            "drone {}: {} samples at {DEFAULT_SAMPLE_RATE} Hz, top speed {top:.2} m/s (limit {}), ends at ({:.2}, {:.2})",
            tr.drone,
            samples.len(),
            tr.limits.max_speed,
            last.x,
            last.y
        );
    }

    // Where the drones are at the plan's step times, scored like any
    // trajectories: what the smoothing costs in view reward.
    let engine = CoverageEngine::new(world, settings.coverage)?;
    let flown = vp4d::plan::evaluate(world, &engine, &smoothed.step_trajectories())?;
    println!(
        "mean view reward: lattice {:.1}, smoothed {:.1}",
        plan.evaluation.mean_view_reward, flown.mean_view_reward
    );
    Ok(())
}

fn main() -> ExitCode {
    common::main(run)
}
