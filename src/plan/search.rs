//! Single-drone best-first view search (thesis Algorithm 1, 3.5.3): a
//! max-heap of partial trajectories keyed by their discounted cumulative
//! reward, a processed-state set, dominance pruning (a state is kept only
//! with the best key that reached it) and backtracking from the first state
//! popped at the last step. Views are rendered only for the states the
//! search touches, which is what makes it fast.
//!
//! The key of a partial trajectory is `sum_k gamma^k (r_k - allowance)`.
//! With `allowance = 0` and `gamma < 1` it is the thesis's search: it dives
//! towards early reward and returns a good, not always optimal, plan. With
//! `gamma = 1` and an `allowance` no smaller than any step's reward, every
//! edge cost `allowance - r_k` is non-negative and all complete trajectories
//! have the same length, so the search is Dijkstra's algorithm on the
//! time-expanded DAG and returns value iteration's optimum.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

use super::lattice::{Action, Lattice, State};
use super::single::{Context, SinglePlan, allowed_step, ordered_actions};
use crate::error::{Error, Result};

/// Parameters of [`plan`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchParams {
    /// Discount per step, in (0, 1].
    pub discount: f64,
    /// Reward allowance per step subtracted in the key (see the module docs).
    pub allowance: f64,
    /// Most states expanded; when reached the best partial trajectory is
    /// completed greedily (bounded effort for online use). `None`: no limit.
    pub budget: Option<usize>,
}

impl Default for SearchParams {
    fn default() -> Self {
        SearchParams { discount: 0.9, allowance: 0.0, budget: None }
    }
}

/// A heap entry ordered by `key`, largest first, ties to the earlier
/// `order` (so heaps pop deterministically). Shared with the coordinated
/// planner's constraint tree.
#[derive(Debug, Clone)]
pub(crate) struct Ranked<T> {
    pub key: f64,
    pub order: u64,
    pub item: T,
}

impl<T> PartialEq for Ranked<T> {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl<T> Eq for Ranked<T> {}
impl<T> PartialOrd for Ranked<T> {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl<T> Ord for Ranked<T> {
    fn cmp(&self, other: &Self) -> Ordering {
        self.key.total_cmp(&other.key).then_with(|| other.order.cmp(&self.order))
    }
}

/// What the search knows of a state: its best key, the reward (without
/// bonuses) along that path, and where it came from.
#[derive(Debug, Clone, Copy)]
struct Label {
    key: f64,
    gain: f64,
    value: f64,
    parent: Option<State>,
    processed: bool,
}

/// Plans drone `d` by best-first view search.
pub fn plan(ctx: &Context, d: usize, params: &SearchParams) -> Result<SinglePlan> {
    if !(params.discount > 0.0 && params.discount <= 1.0) {
        return Err(Error::invalid("search.discount", params.discount, "must be within (0, 1]"));
    }
    if !(params.allowance.is_finite() && params.allowance >= 0.0) {
        return Err(Error::invalid("search.allowance", params.allowance, "must be finite and >= 0"));
    }
    let world = ctx.world;
    let lattice = Lattice::new(world, d);
    let free = super::constraints::FreeSpace::new(world, d);
    let actions: Vec<Action> = ordered_actions(&lattice);
    let horizon = world.time().horizon;
    let gain_of = |s: State| -> Result<f64> { Ok(ctx.ledger.gain(s.t as usize, &*ctx.cache.get(d, s)?)) };

    let start = lattice.start();
    let g0 = gain_of(start)?;
    let mut labels: HashMap<State, Label> = HashMap::new();
    labels.insert(start, Label { key: g0 - params.allowance, gain: g0, value: g0, parent: None, processed: false });
    let mut heap = BinaryHeap::new();
    let mut order = 0u64;
    heap.push(Ranked { key: g0 - params.allowance, order, item: start });
    let mut expanded = 0usize;
    let mut best_partial = start;
    let goal = loop {
        let Some(node) = heap.pop() else {
            return Err(Error::infeasible(format!("drones[{d}]"), "no feasible trajectory over the whole horizon"));
        };
        let label = labels[&node.item];
        if label.processed || node.key < label.key {
            continue; // a stale heap entry
        }
        if node.item.t as usize + 1 == horizon {
            break node.item;
        }
        labels.get_mut(&node.item).expect("labelled").processed = true;
        if (node.item.t, label.key) > (best_partial.t, labels[&best_partial].key) {
            best_partial = node.item;
        }
        expanded += 1;
        if params.budget.is_some_and(|b| expanded > b) {
            return complete_greedily(ctx, d, &lattice, &free, &actions, &labels, best_partial, &gain_of);
        }
        let t = node.item.t as i32;
        let weight = params.discount.powi(t + 1);
        let mut next: Vec<(State, Action)> = Vec::new();
        for &a in &actions {
            if let Some(n) = allowed_step(ctx, &lattice, &free, node.item, a) {
                next.push((n, a));
            }
        }
        ctx.cache.prefetch(d, &next.iter().map(|x| x.0).collect::<Vec<_>>())?;
        for (n, a) in next {
            let g = gain_of(n)?;
            let bonus = ctx.bonuses.of(a);
            let key = label.key + weight * (g + bonus - params.allowance);
            match labels.get(&n) {
                Some(l) if l.processed || l.key >= key => continue,
                _ => {}
            }
            labels.insert(
                n,
                Label {
                    key,
                    gain: label.gain + g,
                    value: label.value + g + bonus,
                    parent: Some(node.item),
                    processed: false,
                },
            );
            order += 1;
            heap.push(Ranked { key, order, item: n });
        }
    };
    Ok(backtrack(&labels, goal))
}

fn backtrack(labels: &HashMap<State, Label>, goal: State) -> SinglePlan {
    let mut states = vec![goal];
    let mut s = goal;
    while let Some(p) = labels[&s].parent {
        states.push(p);
        s = p;
    }
    states.reverse();
    let l = labels[&goal];
    SinglePlan { states, gain: l.gain, value: l.value }
}

/// Finishes the best partial trajectory step by step, taking the action
/// with the largest immediate reward.
#[allow(clippy::too_many_arguments)]
fn complete_greedily(
    ctx: &Context,
    d: usize,
    lattice: &Lattice,
    free: &super::constraints::FreeSpace,
    actions: &[Action],
    labels: &HashMap<State, Label>,
    from: State,
    gain_of: &dyn Fn(State) -> Result<f64>,
) -> Result<SinglePlan> {
    let mut plan = backtrack(labels, from);
    let horizon = ctx.world.time().horizon;
    let mut s = from;
    while (s.t as usize) + 1 < horizon {
        let mut best: Option<(f64, State, f64)> = None;
        for &a in actions {
            let Some(n) = allowed_step(ctx, lattice, free, s, a) else { continue };
            let g = gain_of(n)?;
            let v = g + ctx.bonuses.of(a);
            if best.is_none_or(|b| v > b.0) {
                best = Some((v, n, g));
            }
        }
        let Some((v, n, g)) = best else {
            return Err(Error::infeasible(
                format!("drones[{d}]"),
                format!("the search budget ran out and step {} has no feasible move", s.t + 1),
            ));
        };
        plan.states.push(n);
        plan.gain += g;
        plan.value += v;
        s = n;
    }
    Ok(plan)
}
