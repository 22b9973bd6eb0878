//! Sequential greedy multi-drone planning (thesis Algorithm 2, eq. 3.6):
//! drones in order, each maximising its marginal reward given the ones
//! before; optional round-robin re-planning of each drone given all others.

use crate::error::Result;
use crate::objective::{Bonuses, CoverageLedger};
use crate::plan::drone::LowLevel;
use crate::plan::drone::context::Context;
use crate::plan::space::cache::ViewCache;
use crate::plan::space::constraints::Occupancy;
use crate::plan::space::lattice::{Lattice, State};
use crate::world::{Profile, World};

/// Plans every drone of `world`; `progress(fraction)` returning false cancels.
pub fn plan(
    world: &World,
    cache: &ViewCache,
    constraints: bool,
    iterations: u32,
    bonuses: Bonuses,
    low_level: &LowLevel,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Option<Vec<Vec<State>>>> {
    let n = world.drones().len();
    let horizon = world.time().horizon;
    let mut ledger = CoverageLedger::new(horizon, world.face_count());
    let mut plans: Vec<Option<Vec<State>>> = vec![None; n];
    let rounds = iterations.max(1) as usize;
    for round in 0..rounds {
        for d in 0..n {
            if !progress((round * n + d) as f64 / (rounds * n) as f64) {
                return Ok(None);
            }
            // Re-planning: take the drone's own views out of the ledger first.
            if let Some(old) = plans[d].take() {
                for (t, &s) in old.iter().enumerate() {
                    ledger.remove(t, &*cache.get(d, s)?);
                }
            }
            let occupancy = constraints.then(|| occupancy_of(world, &plans, d));
            let ctx = Context { world, cache, ledger: &ledger, occupancy: occupancy.as_ref(), bonuses };
            let p = low_level.plan(&ctx, d)?;
            for (t, &s) in p.states.iter().enumerate() {
                ledger.add(t, &*cache.get(d, s)?);
            }
            plans[d] = Some(p.states);
        }
    }
    progress(1.0);
    Ok(Some(plans.into_iter().map(|p| p.expect("every drone planned")).collect()))
}

/// The cells drone `d` must avoid: the other planned drones' paths, and on
/// GreedyPerspectives worlds (as the reference does) every other drone's
/// start cell for the whole horizon.
pub(crate) fn occupancy_of(world: &World, plans: &[Option<Vec<State>>], d: usize) -> Occupancy {
    let mut o = Occupancy::for_drone(world, d);
    for (e, p) in plans.iter().enumerate() {
        if e == d {
            continue;
        }
        if let Some(p) = p {
            o.add(world, e, p);
        }
        if world.profile() == Profile::GreedyPerspectives {
            let s = Lattice::new(world, e).start();
            o.block_always((s.i, s.j));
        }
    }
    o
}
