//! Coordinated multi-drone planning in the manner of Conflict-Based Search
//! (thesis Algorithm 3, 3.7.2-3.7.3), seeded with the sequential plan.
//!
//! The constrained sequential plan (Algorithm 2, the same single-drone
//! planner) is the incumbent: whatever happens, it is what the planner
//! returns unless the tree finds a better breach-free plan, so coordinated
//! is never worse than sequential and never fails where it succeeds. The
//! root of the constraint tree is the greedy plan without inter-robot
//! constraints; a node is expanded by finding its first breach (by the one
//! rule of [`crate::plan::space::conflict`], moves between steps included) and branching
//! in two: each child forbids one of the two drones its cell at that step
//! (or its move, for a breach on the way) and re-plans it against the
//! others' pixels. Adding constraints only lowers the objective, so a node
//! that cannot beat the incumbent is pruned.
//!
//! Which open node is expanded: the focal rule of ECBS. Among the open
//! nodes whose objective is within a factor `focal_weight` of the best
//! (`g * w >= g_best`), the one with the fewest breaches (then the higher
//! objective, then the older). `w = 1` is plain best-first, where the first
//! breach-free node popped is the tree's best; with `w > 1` it is within a
//! factor `w` of it, and found after fewer expansions. A node budget and a
//! time budget bound the search; when either runs out the best breach-free
//! plan known (the incumbent) is returned and the stats say so.

use std::time::{Duration, Instant};

use crate::error::{Error, ErrorKind, Result};
use crate::objective::{Bonuses, CoverageLedger};
use crate::plan::drone::LowLevel;
use crate::plan::drone::context::Context;
use crate::plan::space::cache::ViewCache;
use crate::plan::space::conflict::{Breach, BreachKind, Fleet};
use crate::plan::space::constraints::Occupancy;
use crate::plan::space::lattice::{State, state_position, state_velocity};
use crate::world::{MotionModel, World};

/// Limits of the high-level search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoordinatedParams {
    /// The single-drone planner the children re-plan with (and the
    /// sequential incumbent is planned with).
    pub low_level: LowLevel,
    /// Most constraint-tree nodes expanded.
    pub max_nodes: usize,
    /// The focal factor `w >= 1` (1: best-first).
    pub focal_weight: f64,
    /// Most time spent in the tree (after the incumbent and the root), or
    /// `None` for no limit.
    pub time_budget: Option<Duration>,
    /// Re-plan a node's two children on rayon's global pool at once (for
    /// callers that let vp4d use its threads; the result is the same).
    pub parallel: bool,
}

/// The default focal factor: nodes within 1 % of the best objective are
/// taken by fewest breaches.
pub const DEFAULT_FOCAL_WEIGHT: f64 = 1.01;

impl Default for CoordinatedParams {
    fn default() -> Self {
        CoordinatedParams {
            low_level: LowLevel::ValueIteration,
            max_nodes: 200,
            focal_weight: DEFAULT_FOCAL_WEIGHT,
            time_budget: None,
            parallel: true,
        }
    }
}

impl CoordinatedParams {
    fn validate(&self) -> Result<()> {
        check_focal_weight("focal_weight", self.focal_weight)?;
        Ok(())
    }
}

/// The focal factor's rule, for every place one is given (`field` as the
/// caller names it: `focal_weight`, `desc.focal_weight`, `--focal-weight`).
pub fn check_focal_weight(field: &str, w: f64) -> Result<f64> {
    if w.is_finite() && w >= 1.0 { Ok(w) } else { Err(Error::invalid(field, w, "must be finite and >= 1")) }
}

/// The lattice positions of a joint plan, the drones' radii and (on the
/// dynamic lattice) their velocities.
#[allow(clippy::type_complexity)]
fn positions(world: &World, paths: &[Vec<State>]) -> (Vec<Vec<glam::DVec3>>, Vec<f64>, Vec<Option<Vec<glam::DVec2>>>) {
    let pos = paths.iter().enumerate().map(|(d, p)| p.iter().map(|&s| state_position(world, d, s)).collect()).collect();
    let dynamic = world.lattice().motion == MotionModel::Dynamic;
    let vel = paths
        .iter()
        .enumerate()
        .map(|(d, p)| dynamic.then(|| p.iter().map(|&s| state_velocity(world, d, s)).collect()))
        .collect();
    (pos, world.drones().iter().map(|d| d.safety_radius).collect(), vel)
}

/// The breaches of a joint plan that a planner can resolve (all but those
/// between the given starts), in time order.
pub fn breaches(world: &World, paths: &[Vec<State>]) -> Vec<Breach> {
    let (pos, radii, vel) = positions(world, paths);
    let step = world.time().step;
    Fleet { grid: world.map().grid(), positions: &pos, radii: &radii, velocities: &vel, step }.all(true).collect()
}

/// The first breach of a joint plan in time order (see [`breaches`]).
pub fn first_breach(world: &World, paths: &[Vec<State>]) -> Option<Breach> {
    let (pos, radii, vel) = positions(world, paths);
    let step = world.time().step;
    Fleet { grid: world.map().grid(), positions: &pos, radii: &radii, velocities: &vel, step }.all(true).next()
}

/// A constraint-tree node.
#[derive(Debug, Clone)]
struct Node {
    paths: Vec<Vec<State>>,
    constraints: Vec<Occupancy>,
    ledger: CoverageLedger,
    /// Sum of the view reward over the horizon.
    objective: f64,
    /// Its breaches, first first.
    breaches: Vec<Breach>,
    /// Creation order (ties go to the older node).
    order: u64,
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
    /// Nodes dropped because they could not beat the incumbent.
    pub pruned: usize,
    /// A node or time budget ran out before the tree was done: the plan is
    /// the best breach-free one found by then.
    pub budget_exhausted: bool,
    /// The plan is the sequential incumbent (the tree found nothing better).
    pub from_incumbent: bool,
    /// The incumbent's objective (view reward summed over the horizon), if
    /// the sequential planner found one.
    pub incumbent_objective: Option<f64>,
    /// The returned plan's objective.
    pub objective: f64,
    /// Seconds spent on the sequential incumbent.
    pub incumbent_seconds: f64,
    /// Seconds spent in the constraint tree (the root included).
    pub tree_seconds: f64,
}

fn ledger_of(world: &World, cache: &ViewCache, paths: &[Vec<State>]) -> Result<CoverageLedger> {
    let mut ledger = CoverageLedger::new(world.time().horizon, world.face_count());
    for (d, p) in paths.iter().enumerate() {
        for (t, &s) in p.iter().enumerate() {
            ledger.add(t, &*cache.get(d, s)?);
        }
    }
    Ok(ledger)
}

/// The index of the open node the focal rule expands next.
fn pick(open: &[Node], w: f64) -> usize {
    let best = open.iter().map(|n| n.objective).fold(f64::NEG_INFINITY, f64::max);
    let key = |n: &Node| (std::cmp::Reverse(n.breaches.len()), n.objective, std::cmp::Reverse(n.order));
    let mut pick: Option<usize> = None;
    for (k, n) in open.iter().enumerate() {
        if n.objective * w >= best
            && pick.is_none_or(|p| key(n).partial_cmp(&key(&open[p])) == Some(std::cmp::Ordering::Greater))
        {
            pick = Some(k);
        }
    }
    pick.expect("the best node is in the focal list")
}

/// The child of `node` in which drone `who` must avoid its part of
/// `breach`, re-planned against the others' pixels; `None` when it has no
/// feasible plan (or the breach is at the fixed start).
fn child(
    world: &World,
    cache: &ViewCache,
    bonuses: Bonuses,
    params: &CoordinatedParams,
    node: &Node,
    breach: Breach,
    who: usize,
) -> Result<Option<Node>> {
    let mut constraints = node.constraints.clone();
    let (from, to) = (node.paths[who][breach.t], node.paths[who].get(breach.t + 1).copied());
    match (breach.kind, to) {
        (BreachKind::Move, Some(to)) => constraints[who].forbid_move(breach.t as u32, (from.i, from.j), (to.i, to.j)),
        _ if breach.t == 0 => return Ok(None), // starts are fixed
        _ => constraints[who].forbid_cell(breach.t as u32, (from.i, from.j)),
    }
    let mut ledger = node.ledger.clone();
    for (t, &s) in node.paths[who].iter().enumerate() {
        ledger.remove(t, &*cache.get(who, s)?);
    }
    let ctx = Context { world, cache, ledger: &ledger, occupancy: Some(&constraints[who]), bonuses };
    let p = match params.low_level.plan(&ctx, who) {
        Ok(p) => p,
        Err(e) if e.kind() == ErrorKind::Infeasible => return Ok(None),
        Err(e) => return Err(e),
    };
    for (t, &s) in p.states.iter().enumerate() {
        ledger.add(t, &*cache.get(who, s)?);
    }
    let mut paths = node.paths.clone();
    paths[who] = p.states;
    let objective = objective(&ledger);
    let breaches = breaches(world, &paths);
    Ok(Some(Node { paths, constraints, ledger, objective, breaches, order: 0 }))
}

/// Plans every drone without breaches; `progress` returning false cancels.
pub fn plan(
    world: &World,
    cache: &ViewCache,
    bonuses: Bonuses,
    params: &CoordinatedParams,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Option<(Vec<Vec<State>>, CoordinatedStats)>> {
    params.validate()?;
    let n = world.drones().len();
    let mut stats = CoordinatedStats::default();
    // The incumbent: the constrained sequential plan, breach-free by the
    // same rule the tree resolves.
    let mut cancelled = false;
    let clock = Instant::now();
    let seeded = crate::plan::fleet::sequential::plan(world, cache, true, 1, bonuses, &params.low_level, &mut |f| {
        let go = progress(0.3 * f);
        cancelled |= !go;
        go
    });
    let mut incumbent = match seeded {
        Ok(Some(paths)) => {
            let g = objective(&ledger_of(world, cache, &paths)?);
            stats.incumbent_objective = Some(g);
            Some((paths, g))
        }
        Ok(None) if cancelled => return Ok(None),
        Ok(None) => None,
        Err(e) if e.kind() == ErrorKind::Infeasible => None,
        Err(e) => return Err(e),
    };
    stats.incumbent_seconds = clock.elapsed().as_secs_f64();
    let clock = Instant::now();
    let incumbent_g = |inc: &Option<(Vec<Vec<State>>, f64)>| inc.as_ref().map_or(f64::NEG_INFINITY, |i| i.1);

    // Root: greedy, each drone against the ones before it, no constraints.
    let mut ledger = CoverageLedger::new(world.time().horizon, world.face_count());
    let mut paths = Vec::with_capacity(n);
    for d in 0..n {
        if !progress(0.3 + 0.2 * d as f64 / n as f64) {
            return Ok(None);
        }
        let ctx = Context { world, cache, ledger: &ledger, occupancy: None, bonuses };
        let p = params.low_level.plan(&ctx, d)?;
        for (t, &s) in p.states.iter().enumerate() {
            ledger.add(t, &*cache.get(d, s)?);
        }
        paths.push(p.states);
    }
    let started = Instant::now();
    let mut order = 0u64;
    let mut open: Vec<Node> = Vec::new();
    let g = objective(&ledger);
    stats.created = 1;
    if g > incumbent_g(&incumbent) {
        let breaches = breaches(world, &paths);
        open.push(Node { paths, constraints: vec![Occupancy::new(); n], ledger, objective: g, breaches, order });
    } else {
        stats.pruned += 1;
    }
    while !open.is_empty() {
        let node = open.swap_remove(pick(&open, params.focal_weight));
        if node.objective <= incumbent_g(&incumbent) {
            stats.pruned += 1;
            continue;
        }
        let Some(&breach) = node.breaches.first() else {
            // Breach-free and better than the incumbent (or the pick rule's
            // best within its factor): the plan.
            stats.objective = node.objective;
            stats.tree_seconds = clock.elapsed().as_secs_f64();
            progress(1.0);
            return Ok(Some((node.paths, stats)));
        };
        if stats.expanded >= params.max_nodes || params.time_budget.is_some_and(|b| started.elapsed() >= b) {
            stats.budget_exhausted = true;
            break;
        }
        stats.expanded += 1;
        if !progress(0.5 + 0.5 * stats.expanded as f64 / params.max_nodes.max(1) as f64) {
            return Ok(None);
        }
        // The two children are independent: re-plan them side by side when
        // the caller lets vp4d use rayon's pool (the order of the results,
        // and so the run, does not depend on it).
        let child = |who: usize| child(world, cache, bonuses, params, &node, breach, who);
        let (ca, cb) = if params.parallel {
            rayon::join(|| child(breach.a), || child(breach.b))
        } else {
            (child(breach.a), child(breach.b))
        };
        for c in [ca?, cb?].into_iter().flatten() {
            order += 1;
            stats.created += 1;
            if c.objective <= incumbent_g(&incumbent) {
                stats.pruned += 1;
                continue;
            }
            open.push(Node { order, ..c });
        }
    }
    stats.tree_seconds = clock.elapsed().as_secs_f64();
    progress(1.0);
    match incumbent.take() {
        Some((paths, g)) => {
            stats.from_incumbent = true;
            stats.objective = g;
            Ok(Some((paths, stats)))
        }
        None => Err(Error::infeasible(
            "planner",
            format!(
                "the coordinated planner found no breach-free plan ({} constraint-tree nodes expanded, {} created{}) and the sequential planner none either",
                stats.expanded,
                stats.created,
                if stats.budget_exhausted { "; a budget ran out" } else { "" }
            ),
        )),
    }
}
