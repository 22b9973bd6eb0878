//! The one entry of offline planning: checks the settings and the memory
//! budget, builds the coverage engine and the view cache, runs the chosen
//! planner and scores its trajectories.

use std::time::Instant;

use crate::coverage::CoverageEngine;
use crate::error::{Error, Result};
use crate::plan::fleet::coordinated::{self, CoordinatedParams};
use crate::plan::fleet::evaluate::{Trajectory, evaluate};
use crate::plan::fleet::{formation, sequential};
use crate::plan::memory;
use crate::plan::settings::{Plan, PlanSettings, PlannerKind};
use crate::plan::space::cache::ViewCache;
use crate::plan::space::lattice::Lattice;
use crate::world::World;

/// Plans `world`. `progress(fraction)` is called along the way; returning
/// false cancels (the result is then `Ok(None)`). A world without drones is
/// an error for every planner that plans the world's drones.
pub fn run(world: &World, settings: &PlanSettings, progress: &mut dyn FnMut(f64) -> bool) -> Result<Option<Plan>> {
    if settings.planner.plans_world_drones() && world.drones().is_empty() {
        return Err(Error::invalid(
            "drones",
            "[]",
            format!(
                "the world has no drones, so the {} planner has nothing to plan; add drones \
                 (in a GreedyPerspectives file: planner.world.agents), or use the formation planner, \
                 which makes its own",
                settings.planner.name()
            ),
        ));
    }
    let start = Instant::now();
    settings.validate()?;
    memory::check(world, settings)?;
    let engine = CoverageEngine::new(world, settings.coverage)?;
    let mut tree = None;
    let (trajectories, states, rendered) = match settings.planner {
        PlannerKind::Formation | PlannerKind::FormationFlyable => {
            let flyable = settings.planner == PlannerKind::FormationFlyable;
            let Some(t) = formation::plan(world, &engine, &settings.formation, flyable, progress)? else {
                return Ok(None);
            };
            (t, None, 0)
        }
        kind => {
            let cache = if settings.reference_shared_cache {
                ViewCache::shared_like_reference(world, &engine)
            } else {
                ViewCache::new(world, &engine)
            };
            let low_level = kind.low_level(settings.search);
            let states = if kind.is_coordinated() {
                let params = CoordinatedParams {
                    low_level,
                    max_nodes: settings.coordinated_nodes,
                    focal_weight: settings.focal_weight,
                    time_budget: settings.time_budget.map(std::time::Duration::from_secs_f64),
                    // Only rayon's global pool; a caller that gave a
                    // thread count keeps vp4d to it.
                    parallel: settings.coverage.threads.is_none(),
                };
                coordinated::plan(world, &cache, settings.bonuses, &params, progress)?.map(|(s, st)| {
                    tree = Some(st);
                    s
                })
            } else {
                // The myopic baseline keeps the inter-robot constraints.
                let constraints = kind != PlannerKind::SequentialUnconstrained;
                sequential::plan(
                    world,
                    &cache,
                    constraints,
                    settings.iterations,
                    settings.bonuses,
                    &low_level,
                    progress,
                )?
            };
            let Some(states) = states else {
                return Ok(None);
            };
            let trajectories = states
                .iter()
                .enumerate()
                .map(|(d, path)| {
                    let lattice = Lattice::new(world, d);
                    Trajectory {
                        drone: d,
                        camera: world.drones()[d].camera,
                        safety_radius: world.drones()[d].safety_radius,
                        poses: path.iter().map(|&s| lattice.pose(s)).collect(),
                        pitch: None,
                        velocities: lattice.is_dynamic().then(|| path.iter().map(|&s| lattice.velocity(s)).collect()),
                    }
                })
                .collect();
            // Distinct views, not renders: two coordinated children running
            // in parallel can render one view twice, and the count must not
            // depend on that race.
            (trajectories, Some(states), cache.len() as u64)
        }
    };
    let evaluation = evaluate(world, &engine, &trajectories)?;
    Ok(Some(Plan {
        planner: settings.planner,
        trajectories,
        states,
        evaluation,
        wall_seconds: start.elapsed().as_secs_f64(),
        views_rendered: rendered,
        settings: settings.clone(),
        coordinated: tree,
    }))
}
