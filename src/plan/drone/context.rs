//! What the single-drone planners share: the context a drone is planned
//! against (the world, the views, the drones fixed before it), the plan
//! they return, the tie order of the actions, the one step rule (lattice,
//! free space, other drones) and the forward pass over the reachable
//! layers.

use crate::error::{Error, Result};
use crate::objective::{Bonuses, CoverageLedger};
use crate::plan::space::cache::ViewCache;
use crate::plan::space::constraints::{FreeSpace, Occupancy};
use crate::plan::space::lattice::{Action, Lattice, State};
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

/// The state action `a` (one of [`Lattice::actions_at`]`(s)`) leads to
/// from `s`, if the lattice, the free space and the other drones (or the
/// drone's constraints) allow it: on the dynamic lattice along the whole
/// primitive.
pub(crate) fn allowed_step(ctx: &Context, lattice: &Lattice, free: &FreeSpace, s: State, a: Action) -> Option<State> {
    let n = lattice.successor(s, a)?;
    if !free.allows(n) {
        return None;
    }
    if lattice.is_dynamic() {
        // A hover too: an actor can walk into it between the step times.
        if !free.allows_segment(&lattice.segment(s, n), s.t) {
            return None;
        }
    } else if free.checks_moves() && !free.allows_move(s, n) {
        return None;
    }
    if let Some(o) = ctx.occupancy
        && o.conflicts(s, n, lattice)
    {
        return None;
    }
    Some(n)
}

/// A cell and a velocity: `(i, j, vi, vj)`.
type CellVelocity = (u16, u16, i8, i8);

/// Where the allowed moves from the states of one step are looked up: on
/// the dynamic lattice a primitive's checks (free space along the path,
/// other drones) do not depend on the heading, so they are made once per
/// cell and velocity and shared by every heading at it (value iteration
/// and the forward pass ask every action of every state). Elsewhere every
/// step is checked as it comes.
pub(crate) struct StepMoves<'l> {
    lattice: &'l Lattice<'l>,
    /// Per (cell, velocity) of this step: each allowed primitive and its end
    /// state at heading 0.
    memo: std::collections::HashMap<CellVelocity, Vec<(Action, State)>>,
}

impl<'l> StepMoves<'l> {
    /// A memo for one step's states (make one per step).
    pub(crate) fn new(lattice: &'l Lattice<'l>) -> StepMoves<'l> {
        StepMoves { lattice, memo: std::collections::HashMap::new() }
    }

    /// Calls `f(action, successor)` for every action of `s` that
    /// [`allowed_step`] allows, in the order of [`Lattice::actions_at`].
    pub(crate) fn for_each(&mut self, ctx: &Context, free: &FreeSpace, s: State, mut f: impl FnMut(Action, State)) {
        let lattice = self.lattice;
        let Some((_, turns)) = lattice.moves_at(s) else {
            for &a in lattice.actions_at(s) {
                if let Some(n) = allowed_step(ctx, lattice, free, s, a) {
                    f(a, n);
                }
            }
            return;
        };
        let moves = self.memo.entry((s.i, s.j, s.vi, s.vj)).or_insert_with(|| {
            let base = State { k: 0, ..s };
            let (moves, _) = lattice.moves_at(base).expect("dynamic");
            moves.iter().filter_map(|&m| allowed_step(ctx, lattice, free, base, m).map(|n| (m, n))).collect()
        });
        let h = ctx.world.lattice().headings as i64;
        for &(m, n) in moves.iter() {
            for &dk in turns {
                let k = (s.k as i64 + dk as i64).rem_euclid(h) as u16;
                f(Action { dk, ..m }, State { k, ..n });
            }
        }
    }
}

/// The states drone `d` can reach, layer by layer from its start (what the
/// single-drone planners share), and per layer a dense index from
/// [`Lattice::slot`] to the state's place in its layer (`u32::MAX`: unreachable).
/// A step with no reachable state is `Infeasible`.
#[allow(clippy::type_complexity)]
pub(crate) fn forward_layers(
    ctx: &Context,
    d: usize,
    lattice: &Lattice,
    free: &FreeSpace,
) -> Result<(Vec<Vec<State>>, Vec<Vec<u32>>)> {
    let world = ctx.world;
    let horizon = world.time().horizon;
    let cells = lattice.slots();
    let start = lattice.start();
    let mut layers: Vec<Vec<State>> = vec![vec![start]];
    let mut index: Vec<Vec<u32>> = Vec::with_capacity(horizon);
    let mut first = vec![u32::MAX; cells];
    first[lattice.slot(&start)] = 0;
    index.push(first);
    for t in 1..horizon {
        let mut idx = vec![u32::MAX; cells];
        let mut layer = Vec::new();
        let mut moves = StepMoves::new(lattice);
        for &s in &layers[t - 1] {
            moves.for_each(ctx, free, s, |_, n| {
                let k = lattice.slot(&n);
                if idx[k] == u32::MAX {
                    idx[k] = layer.len() as u32;
                    layer.push(n);
                }
            });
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
