//! Load a scenario and print what the world holds.
//!
//!     cargo run --release --example load -- [SCENARIO]
//!
//! SCENARIO is any file `vp4d` reads: a native scenario (YAML, JSON, TOML),
//! a glTF scene (`.gltf`, `.glb`) or a GreedyPerspectives experiment file;
//! without it, the bundled `examples/scenarios/split.yaml`. Every load
//! validates the whole world: a bad file is an error naming the file, the
//! field and the value, printed here with exit status 1.

mod common;

use std::process::ExitCode;

use vp4d::Scenario;

fn run() -> vp4d::Result<()> {
    let path = common::scenario_path();
    // `Scenario` is the world plus what the file says besides it (a planner
    // block, a geo origin, the glTF scene it came from).
    let scenario = Scenario::load(&path)?;
    let world = &scenario.world;
    let map = world.map();
    let time = world.time();
    println!("scenario: {} ({})", world.name(), path.display());
    println!("drones: {}", world.drones().len());
    println!("actors: {}", world.actors().len());
    println!("horizon: {} steps of {} s", time.horizon, time.step);
    println!("map: {} x {} cells of {} m", map.nx(), map.ny(), map.cell_size());
    println!("faces: {}", world.face_count());
    for (i, actor) in world.actors().iter().enumerate() {
        println!("  actor {i} ({}): {} faces", actor.name(), actor.faces().len());
    }
    for (i, drone) in world.drones().iter().enumerate() {
        let p = drone.start;
        println!("  drone {i} ({}): starts at ({:.1}, {:.1}, {:.1})", drone.name, p.x, p.y, p.z);
    }
    // The planner a file's `planner:` block asks for (sequential without one).
    println!("planner: {}", vp4d::setup::planner_kind(&scenario)?.name());
    Ok(())
}

fn main() -> ExitCode {
    common::main(run)
}
