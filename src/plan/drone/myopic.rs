//! The myopic baseline (the reference implementation's `method: myopic`):
//! greedy in time. At every step a drone takes the action whose next step
//! alone earns the most: the marginal view gain of the view it lands on
//! plus the action's bonus, against the drones fixed before it. Drones are
//! planned in order, each against the ones before it, with the inter-robot
//! constraints and free space of sequential planning: [`plan`] is a
//! single-drone planner ([`crate::plan::LowLevel::Myopic`]) that
//! [`crate::plan::fleet::sequential::plan`] calls, so it shares sequential planning's
//! ledger, occupancy and round robin.
//!
//! A greedy step must not lead into a dead end (a state from which no
//! feasible trajectory reaches the horizon: a drone walled in by an actor's
//! safety radius or by another drone's path). The states the drone can
//! reach are therefore first marked by whether the horizon can still be
//! reached from them, and only those are candidates; that look-ahead is
//! about feasibility only, never reward. Only the candidates of the steps
//! taken are rendered.

use crate::error::{Error, Result};
use crate::plan::drone::context::{Context, SinglePlan, allowed_step, forward_layers};
use crate::plan::space::constraints::FreeSpace;
use crate::plan::space::lattice::{Lattice, State};

/// Plans drone `d` one step at a time; ties go to the first action in the
/// order of the shared tie rule (standing still first, then the lattice's order).
pub fn plan(ctx: &Context, d: usize) -> Result<SinglePlan> {
    let world = ctx.world;
    let lattice = Lattice::new(world, d);
    let free = FreeSpace::new(world, d);
    let horizon = world.time().horizon;
    let cells = lattice.slots();
    let slot = |s: &State| lattice.slot(s);
    let step = |s: State, a| allowed_step(ctx, &lattice, &free, s, a);

    // Forward: the reachable layers.
    let (layers, _) = forward_layers(ctx, d, &lattice, &free)?;
    let start = layers[0][0];

    // Backward: which reachable states still reach the horizon.
    let mut viable: Vec<Vec<bool>> = vec![Vec::new(); horizon];
    let mut last = vec![false; cells];
    for s in &layers[horizon - 1] {
        last[slot(s)] = true;
    }
    viable[horizon - 1] = last;
    for t in (0..horizon - 1).rev() {
        let mut v = vec![false; cells];
        for &s in &layers[t] {
            v[slot(&s)] = lattice.actions_at(s).iter().any(|&a| step(s, a).is_some_and(|n| viable[t + 1][slot(&n)]));
        }
        viable[t] = v;
    }
    if !viable[0][slot(&start)] {
        return Err(Error::infeasible(format!("drones[{d}]"), "no feasible trajectory over the whole horizon"));
    }

    // Greedy in time: the best next step among those that stay viable.
    let mut states = vec![start];
    let mut gain = ctx.ledger.gain(0, &*ctx.cache.get(d, start)?);
    let mut value = gain;
    let mut s = start;
    for t in 0..horizon - 1 {
        let candidates: Vec<_> = lattice
            .actions_at(s)
            .iter()
            .filter_map(|&a| step(s, a).filter(|n| viable[t + 1][slot(n)]).map(|n| (a, n)))
            .collect();
        let next: Vec<State> = candidates.iter().map(|&(_, n)| n).collect();
        ctx.cache.prefetch(d, &next)?;
        let mut best: Option<(f64, f64, State)> = None;
        for &(a, n) in &candidates {
            let g = ctx.ledger.gain(t + 1, &*ctx.cache.get(d, n)?);
            let v = g + ctx.bonuses.of(a);
            if best.is_none_or(|(bv, _, _)| v > bv) {
                best = Some((v, g, n));
            }
        }
        let (v, g, n) = best.expect("a viable state has a viable successor");
        value += v;
        gain += g;
        s = n;
        states.push(s);
    }
    Ok(SinglePlan { states, gain, value })
}
