//! Single-drone planning by value iteration on the time-expanded DAG
//! (thesis 3.5.2): every state's value is computed once, in one backward
//! pass over the layers, so the result is the exact optimum of the drone's
//! marginal reward given the drones fixed before it.

use super::context::{Context, SinglePlan, StepMoves, allowed_step, forward_layers};
use crate::error::{Error, Result};
use crate::plan::space::constraints::FreeSpace;
use crate::plan::space::lattice::{Action, Lattice, State};

/// Plans drone `d` by one backward pass of value iteration.
pub fn plan(ctx: &Context, d: usize) -> Result<SinglePlan> {
    let world = ctx.world;
    let lattice = Lattice::new(world, d);
    let free = FreeSpace::new(world, d);
    let horizon = world.time().horizon;
    let slot = |s: &State| lattice.slot(s);
    let step = |s: State, a: Action| allowed_step(ctx, &lattice, &free, s, a);

    // Forward: the reachable layers, with a dense index per layer.
    let (layers, index) = forward_layers(ctx, d, &lattice, &free)?;
    let start = layers[0][0];

    // Views and marginal gains of every reachable state, rendered in batches
    // (once per view: on the dynamic lattice states at other velocities
    // share it).
    let mut gains: Vec<Vec<f64>> = Vec::with_capacity(horizon);
    for (t, layer) in layers.iter().enumerate() {
        ctx.cache.prefetch(d, layer)?;
        let mut g = Vec::with_capacity(layer.len());
        let mut seen: std::collections::HashMap<State, f64> = std::collections::HashMap::new();
        for &s in layer {
            let v = s.view();
            let gain = match seen.get(&v) {
                Some(&x) => x,
                None => {
                    let x = ctx.ledger.gain(t, &*ctx.cache.get(d, s)?);
                    seen.insert(v, x);
                    x
                }
            };
            g.push(gain);
        }
        gains.push(g);
    }

    // Backward: one pass, best action per state (first best in tie order).
    let mut value = vec![vec![0.0f64; 0]; horizon];
    value[horizon - 1] = vec![0.0; layers[horizon - 1].len()];
    let mut choice: Vec<Vec<Action>> = vec![Vec::new(); horizon];
    for t in (0..horizon - 1).rev() {
        let (next_value, next_gain, next_index) = (&value[t + 1], &gains[t + 1], &index[t + 1]);
        let mut v = Vec::with_capacity(layers[t].len());
        let mut c = Vec::with_capacity(layers[t].len());
        let mut moves = StepMoves::new(&lattice);
        for &s in &layers[t] {
            let mut best = (f64::NEG_INFINITY, Action::STAY);
            moves.for_each(ctx, &free, s, |a, n| {
                let k = next_index[slot(&n)] as usize;
                let val = next_gain[k] + ctx.bonuses.of(a) + next_value[k];
                if val > best.0 {
                    best = (val, a);
                }
            });
            v.push(best.0);
            c.push(best.1);
        }
        value[t] = v;
        choice[t] = c;
    }
    if !value[0][0].is_finite() {
        return Err(Error::infeasible(format!("drones[{d}]"), "no feasible trajectory over the whole horizon"));
    }

    // Follow the policy from the start.
    let mut states = vec![start];
    let mut gain = gains[0][0];
    let mut s = start;
    for t in 0..horizon - 1 {
        let n_idx = index[t][slot(&s)] as usize;
        let a = choice[t][n_idx];
        s = step(s, a).expect("the chosen action is feasible");
        gain += gains[t + 1][index[t + 1][slot(&s)] as usize];
        states.push(s);
    }
    Ok(SinglePlan { states, gain, value: gains[0][0] + value[0][0] })
}
