//! Coordinated multi-drone planning in the manner of Conflict-Based Search
//! (thesis Algorithm 3, 3.7.2-3.7.3). The root is the greedy sequential
//! plan without inter-robot constraints; the node with the highest
//! objective is expanded by finding its first breach (two drones in one
//! cell, closer than their safety radii, or swapping cells) and branching in
//! two: each child forbids one of the two drones that place at that step
//! (or that move) and re-plans it against the others' pixels. The first
//! conflict-free node popped is the plan.

use std::collections::BinaryHeap;

use super::cache::ViewCache;
use super::constraints::Occupancy;
use super::lattice::State;
use super::search::Ranked;
use super::single::{Context, LowLevel};
use crate::error::{Error, Result};
use crate::objective::{Bonuses, CoverageLedger};
use crate::world::World;

/// Limits of the high-level search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoordinatedParams {
    /// The single-drone planner the children re-plan with.
    pub low_level: LowLevel,
    /// Most constraint-tree nodes expanded before giving up.
    pub max_nodes: usize,
}

impl Default for CoordinatedParams {
    fn default() -> Self {
        CoordinatedParams { low_level: LowLevel::ValueIteration, max_nodes: 200 }
    }
}

/// A breach between drones `a` and `b`: at step `t` (a vertex breach), or
/// while moving from `t` to `t + 1` (a swap).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Breach {
    /// The two drones, `a < b`.
    pub a: usize,
    /// The other drone.
    pub b: usize,
    /// Step.
    pub t: usize,
    /// Whether they swap cells between `t` and `t + 1`.
    pub swap: bool,
}

/// The first breach of a joint plan in (step, drone pair) order, if any:
/// two drones in one cell or closer than the sum of their safety radii
/// (cell centres), or exchanging cells in one step.
pub fn first_breach(world: &World, paths: &[Vec<State>]) -> Option<Breach> {
    let horizon = world.time().horizon;
    let m = world.map();
    for t in 0..horizon {
        for a in 0..paths.len() {
            for b in a + 1..paths.len() {
                let (sa, sb) = (paths[a][t], paths[b][t]);
                let clearance = world.drones()[a].safety_radius + world.drones()[b].safety_radius;
                let (ca, cb) =
                    (m.cell_center(sa.i as usize, sa.j as usize), m.cell_center(sb.i as usize, sb.j as usize));
                if (sa.i, sa.j) == (sb.i, sb.j) || (clearance > 0.0 && ca.distance(cb) < clearance) {
                    return Some(Breach { a, b, t, swap: false });
                }
                if t + 1 < horizon {
                    let (na, nb) = (paths[a][t + 1], paths[b][t + 1]);
                    if (sa.i, sa.j) != (sb.i, sb.j) && (na.i, na.j) == (sb.i, sb.j) && (nb.i, nb.j) == (sa.i, sa.j) {
                        return Some(Breach { a, b, t, swap: true });
                    }
                }
            }
        }
    }
    None
}

/// A constraint-tree node; its rank is the objective.
#[derive(Debug, Clone)]
struct Node {
    paths: Vec<Vec<State>>,
    constraints: Vec<Occupancy>,
    ledger: CoverageLedger,
}

fn objective(ledger: &CoverageLedger) -> f64 {
    (0..ledger.horizon()).map(|t| ledger.view_reward(t)).sum()
}

/// What a coordinated run did besides its plan.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CoordinatedStats {
    /// Constraint-tree nodes expanded.
    pub expanded: usize,
    /// Nodes created (the root included).
    pub created: usize,
}

/// Plans every drone without breaches; `progress` returning false cancels.
pub fn plan(
    world: &World,
    cache: &ViewCache,
    bonuses: Bonuses,
    params: &CoordinatedParams,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Option<(Vec<Vec<State>>, CoordinatedStats)>> {
    let n = world.drones().len();
    let horizon = world.time().horizon;
    let mut stats = CoordinatedStats::default();
    // Root: greedy, each drone against the ones before it, no constraints.
    let mut ledger = CoverageLedger::new(horizon, world.face_count());
    let mut paths = Vec::with_capacity(n);
    for d in 0..n {
        if !progress(0.5 * d as f64 / n as f64) {
            return Ok(None);
        }
        let ctx = Context { world, cache, ledger: &ledger, occupancy: None, bonuses };
        let p = params.low_level.plan(&ctx, d)?;
        for (t, &s) in p.states.iter().enumerate() {
            ledger.add(t, &*cache.get(d, s)?);
        }
        paths.push(p.states);
    }
    let mut order = 0u64;
    let mut open = BinaryHeap::new();
    let g = objective(&ledger);
    open.push(Ranked { key: g, order, item: Node { paths, constraints: vec![Occupancy::new(); n], ledger } });
    stats.created = 1;
    while let Some(Ranked { item: node, .. }) = open.pop() {
        let Some(breach) = first_breach(world, &node.paths) else {
            progress(1.0);
            return Ok(Some((node.paths, stats)));
        };
        stats.expanded += 1;
        if stats.expanded > params.max_nodes {
            break;
        }
        if !progress(0.5 + 0.5 * stats.expanded as f64 / params.max_nodes as f64) {
            return Ok(None);
        }
        for (who, other) in [(breach.a, breach.b), (breach.b, breach.a)] {
            let mut constraints = node.constraints.clone();
            let them = &node.paths[other];
            if breach.swap {
                let (from, to) = (node.paths[who][breach.t], node.paths[who][breach.t + 1]);
                constraints[who].forbid_move(breach.t as u32, (from.i, from.j), (to.i, to.j));
            } else {
                // Every cell within the clearance of the other drone's cell.
                for c in cells_near(world, who, other, them[breach.t]) {
                    constraints[who].forbid_cell(breach.t as u32, c);
                }
            }
            if breach.t == 0 && !breach.swap {
                continue; // starts are fixed: this child has no plan
            }
            // Re-plan `who` against everyone else's pixels.
            let mut ledger = node.ledger.clone();
            for (t, &s) in node.paths[who].iter().enumerate() {
                ledger.remove(t, &*cache.get(who, s)?);
            }
            let ctx = Context { world, cache, ledger: &ledger, occupancy: Some(&constraints[who]), bonuses };
            let p = match params.low_level.plan(&ctx, who) {
                Ok(p) => p,
                Err(e) if e.kind() == crate::error::ErrorKind::Infeasible => continue,
                Err(e) => return Err(e),
            };
            for (t, &s) in p.states.iter().enumerate() {
                ledger.add(t, &*cache.get(who, s)?);
            }
            let mut paths = node.paths.clone();
            paths[who] = p.states;
            order += 1;
            stats.created += 1;
            open.push(Ranked { key: objective(&ledger), order, item: Node { paths, constraints, ledger } });
        }
    }
    Err(Error::infeasible(
        "planner",
        format!(
            "the coordinated planner found no breach-free plan within {} constraint-tree nodes ({} created)",
            params.max_nodes, stats.created
        ),
    ))
}

/// Cells drone `who` may not take at a step where drone `other` is at `s`:
/// that cell and any whose centre is within their summed safety radii.
fn cells_near(world: &World, who: usize, other: usize, s: State) -> Vec<(u16, u16)> {
    let m = world.map();
    let clearance = world.drones()[who].safety_radius + world.drones()[other].safety_radius;
    let centre = m.cell_center(s.i as usize, s.j as usize);
    let reach = (clearance / m.cell_size()).ceil() as i64;
    let mut out = vec![(s.i, s.j)];
    for di in -reach..=reach {
        for dj in -reach..=reach {
            let (i, j) = (s.i as i64 + di, s.j as i64 + dj);
            if (di, dj) == (0, 0) || i < 0 || j < 0 || i >= m.nx() as i64 || j >= m.ny() as i64 {
                continue;
            }
            if m.cell_center(i as usize, j as usize).distance(centre) < clearance {
                out.push((i as u16, j as u16));
            }
        }
    }
    out
}
