//! From a scenario file to a planning run: the planner and settings that a
//! file's `planner:` block asks for. This sits above both [`crate::scenario`]
//! (file formats, which know only the world) and [`crate::plan`] (the
//! planners, which know no file format); the CLI and the C ABI share it.

use crate::error::{Error, Result};
use crate::plan::{Formation, PlanSettings, PlannerKind};
use crate::scenario::{PlannerMethod, Scenario};
use crate::world::Profile;

/// The planner a scenario asks for: `planner.method` with
/// `planner.inter_robot_constraints`; sequential when the file has no
/// planner block. Sequential planning plans each drone by the view search
/// ([`PlannerKind::ViewSearch`]: within 1 % of value iteration's reward
/// on every bundled scenario, at a tenth to a hundredth of its time) on
/// native and glTF worlds, and by value iteration
/// ([`PlannerKind::Sequential`], the reference's planner) on
/// GreedyPerspectives worlds, whose tables and replays it reproduces. `optimal` (the joint optimum) is not implemented, and the
/// myopic baseline always keeps drones apart: both are `Unsupported` errors
/// naming the field.
pub fn planner_kind(s: &Scenario) -> Result<PlannerKind> {
    let sequential = match s.world.profile() {
        Profile::GreedyPerspectives => PlannerKind::Sequential,
        Profile::Native => PlannerKind::ViewSearch,
    };
    let Some(p) = &s.planner else {
        return Ok(sequential);
    };
    match p.method {
        PlannerMethod::Formation => Ok(PlannerKind::Formation),
        PlannerMethod::Sequential if p.inter_robot_constraints => Ok(sequential),
        PlannerMethod::Sequential => Ok(PlannerKind::SequentialUnconstrained),
        PlannerMethod::Myopic if p.inter_robot_constraints => Ok(PlannerKind::Myopic),
        PlannerMethod::Myopic => Err(Error::unsupported(
            "planner.inter_robot_constraints",
            "the myopic planner always keeps drones apart; set it to true (in a GreedyPerspectives file: \
             inter_robot_collision_constraints), or plan with sequential-unconstrained",
        )
        .with_value(false)),
        PlannerMethod::Optimal => Err(Error::unsupported(
            "planner.method",
            format!(
                "the joint optimum is not implemented (it is exponential in the number of drones); \
                 plan with another planner: {}",
                PlannerKind::ALL.map(PlannerKind::name).join(", ")
            ),
        )
        .with_value("optimal")),
    }
}

/// The settings a scenario asks for, with `planner` as the planner: the
/// file's rounds and formation block, the world's defaults where it says
/// nothing (bonuses, render scale).
pub fn plan_settings_with(s: &Scenario, planner: PlannerKind) -> PlanSettings {
    let mut settings = PlanSettings::new(&s.world, planner);
    let Some(spec) = &s.planner else {
        return settings;
    };
    settings.iterations = spec.iterations;
    if let Some(f) = &spec.formation {
        settings.formation = Formation {
            per_actor: f.drones_per_actor as usize,
            radius: f.radius,
            altitude: f.altitude,
            camera: f.camera.to_camera(),
            orientations: spec.orientation_resolution.unwrap_or(8) as usize,
            ..settings.formation
        };
    }
    settings
}

/// The settings a scenario asks for: [`plan_settings_with`] its
/// [`planner_kind`].
pub fn plan_settings(s: &Scenario) -> Result<PlanSettings> {
    Ok(plan_settings_with(s, planner_kind(s)?))
}
