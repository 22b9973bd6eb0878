//! Single-drone planning by value iteration on the time-expanded DAG
//! (thesis 3.5.2): every state's value is computed once, in one backward
//! pass over the layers, so the result is the exact optimum of the drone's
//! marginal reward given the drones fixed before it.

use super::cache::ViewCache;
use super::constraints::{FreeSpace, Occupancy};
use super::lattice::{Action, Lattice, State};
use crate::error::{Error, Result};
use crate::objective::{Bonuses, CoverageLedger};
use crate::world::World;

/// What the single-drone planner optimises against.
pub struct Context<'a> {
    /// The world.
    pub world: &'a World,
    /// Rendered views.
    pub cache: &'a ViewCache<'a>,
    /// Summed PPA of the drones fixed so far.
    pub ledger: &'a CoverageLedger,
    /// Their cells, when inter-robot constraints are on.
    pub occupancy: Option<&'a Occupancy>,
    /// Bonuses added to decisions (never to the reported reward).
    pub bonuses: Bonuses,
}

/// A single drone's optimal plan.
#[derive(Debug, Clone, PartialEq)]
pub struct SinglePlan {
    /// One state per step, from the start.
    pub states: Vec<State>,
    /// Its marginal view reward (without bonuses), summed over steps.
    pub gain: f64,
    /// The optimised value (marginal view reward plus bonuses).
    pub value: f64,
}

/// The actions in the order ties are broken: standing still first, then
/// the lattice's sorted order.
pub(crate) fn ordered_actions(lattice: &Lattice) -> Vec<Action> {
    let mut a: Vec<Action> = lattice.actions().to_vec();
    a.sort_by_key(|x| (!x.is_stationary(), *x));
    a
}

/// The state action `a` leads to from `s`, if the lattice, the free space
/// and the other drones (or the drone's constraints) allow it.
pub(crate) fn allowed_step(ctx: &Context, lattice: &Lattice, free: &FreeSpace, s: State, a: Action) -> Option<State> {
    let n = lattice.apply(s, a)?;
    if !free.allows(n) || (free.checks_moves() && !free.allows_move(s, n)) {
        return None;
    }
    if let Some(o) = ctx.occupancy
        && o.conflicts(s, n, &|x| lattice.position(x))
    {
        return None;
    }
    Some(n)
}

/// Which single-drone planner a multi-drone planner calls.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum LowLevel {
    /// Value iteration: the optimum, every reachable state rendered.
    #[default]
    ValueIteration,
    /// Best-first view search: fast, renders only what it visits.
    ViewSearch(super::search::SearchParams),
    /// One step at a time, the best next step only (the myopic baseline).
    Myopic,
}

impl LowLevel {
    /// Plans drone `d` against `ctx`.
    pub fn plan(&self, ctx: &Context, d: usize) -> Result<SinglePlan> {
        match self {
            LowLevel::ValueIteration => plan(ctx, d),
            LowLevel::ViewSearch(p) => super::search::plan(ctx, d, p),
            LowLevel::Myopic => super::myopic::plan(ctx, d),
        }
    }
}

/// The dense slot of a state's (cell, heading) in per-layer arrays.
pub(crate) fn state_slot(world: &World, s: &State) -> usize {
    let headings = world.lattice().headings as usize;
    (s.i as usize * world.map().ny() + s.j as usize) * headings + s.k as usize
}

/// The states drone `d` can reach, layer by layer from its start (what the
/// single-drone planners share), and per layer a dense index from
/// [`state_slot`] to the state's place in its layer (`u32::MAX`: unreachable).
/// A step with no reachable state is `Infeasible`.
#[allow(clippy::type_complexity)]
pub(crate) fn forward_layers(
    ctx: &Context,
    d: usize,
    lattice: &Lattice,
    free: &FreeSpace,
    actions: &[Action],
) -> Result<(Vec<Vec<State>>, Vec<Vec<u32>>)> {
    let world = ctx.world;
    let horizon = world.time().horizon;
    let cells = world.map().nx() * world.map().ny() * world.lattice().headings as usize;
    let start = lattice.start();
    let mut layers: Vec<Vec<State>> = vec![vec![start]];
    let mut index: Vec<Vec<u32>> = Vec::with_capacity(horizon);
    let mut first = vec![u32::MAX; cells];
    first[state_slot(world, &start)] = 0;
    index.push(first);
    for t in 1..horizon {
        let mut idx = vec![u32::MAX; cells];
        let mut layer = Vec::new();
        for &s in &layers[t - 1] {
            for &a in actions {
                if let Some(n) = allowed_step(ctx, lattice, free, s, a) {
                    let k = state_slot(world, &n);
                    if idx[k] == u32::MAX {
                        idx[k] = layer.len() as u32;
                        layer.push(n);
                    }
                }
            }
        }
        if layer.is_empty() {
            return Err(Error::infeasible(
                format!("drones[{d}]"),
                format!("no feasible state at step {t}: the drone is boxed in by obstacles, actors or other drones"),
            ));
        }
        layers.push(layer);
        index.push(idx);
    }
    Ok((layers, index))
}

/// Plans drone `d` by one backward pass of value iteration.
pub fn plan(ctx: &Context, d: usize) -> Result<SinglePlan> {
    let world = ctx.world;
    let lattice = Lattice::new(world, d);
    let free = FreeSpace::new(world, d);
    let actions = ordered_actions(&lattice);
    let horizon = world.time().horizon;
    let slot = |s: &State| state_slot(world, s);
    let step = |s: State, a: Action| allowed_step(ctx, &lattice, &free, s, a);

    // Forward: the reachable layers, with a dense index per layer.
    let (layers, index) = forward_layers(ctx, d, &lattice, &free, &actions)?;
    let start = layers[0][0];

    // Views and marginal gains of every reachable state, rendered in batches.
    let mut gains: Vec<Vec<f64>> = Vec::with_capacity(horizon);
    for (t, layer) in layers.iter().enumerate() {
        ctx.cache.prefetch(d, layer)?;
        let mut g = Vec::with_capacity(layer.len());
        for &s in layer {
            g.push(ctx.ledger.gain(t, &*ctx.cache.get(d, s)?));
        }
        gains.push(g);
    }

    // Backward: one pass, best action per state (first best in tie order).
    let mut value = vec![vec![0.0f64; 0]; horizon];
    value[horizon - 1] = vec![0.0; layers[horizon - 1].len()];
    let mut choice: Vec<Vec<u32>> = vec![Vec::new(); horizon];
    for t in (0..horizon - 1).rev() {
        let (next_value, next_gain, next_index) = (&value[t + 1], &gains[t + 1], &index[t + 1]);
        let mut v = Vec::with_capacity(layers[t].len());
        let mut c = Vec::with_capacity(layers[t].len());
        for &s in &layers[t] {
            let mut best = (f64::NEG_INFINITY, u32::MAX);
            for (ai, &a) in actions.iter().enumerate() {
                let Some(n) = step(s, a) else { continue };
                let k = next_index[slot(&n)] as usize;
                let val = next_gain[k] + ctx.bonuses.of(a) + next_value[k];
                if val > best.0 {
                    best = (val, ai as u32);
                }
            }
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
        let a = actions[choice[t][n_idx] as usize];
        s = step(s, a).expect("the chosen action is feasible");
        gain += gains[t + 1][index[t + 1][slot(&s)] as usize];
        states.push(s);
    }
    Ok(SinglePlan { states, gain, value: gains[0][0] + value[0][0] })
}
