//! Single-drone best-first view search (thesis Algorithm 1, 3.5.3): a
//! max-heap of partial trajectories, a processed-state set, dominance
//! pruning (a state is kept only with the best key that reached it) and
//! backtracking from the first state popped at the last step. Views are
//! rendered only for the states the search reaches, which is what makes it
//! fast.
//!
//! The key of a partial trajectory ending in state `s` at step `t` is
//!
//! ```text
//! sum_{k <= t} gamma^k (r_k - allowance)  +  lookahead * h(s)
//! ```
//!
//! where `r_k` is step `k`'s marginal view reward plus its decision bonus
//! and `h(s)` is the heuristic's estimate of the best that the rest of the
//! horizon adds to the first sum from `s` (below).
//!
//! **Without lookahead** (`lookahead = 0`; [`SearchParams::THESIS`] is the
//! thesis's discount 0.9) it is the search as published, and that is a
//! greedy one: with `allowance = 0` every step adds a non-negative reward,
//! so the best child of the state just popped has the largest key in the
//! heap and is popped next. The search follows the largest immediate reward
//! to the last step, whatever the discount (all children of a state share
//! its weight), and dominance pruning never fires (each step's states have
//! one parent). It cannot plan a turn or a move that pays off later; where
//! it sees nothing, every neighbour scores zero and the stationarity bonus
//! keeps it in place (on corpus Split the drones lose the actors for their
//! last steps: 60 % of value iteration's reward). It also renders every
//! child of every state it expands. With `gamma = 1` and an `allowance` no
//! smaller than any step's reward, every edge cost `allowance - r_k` is
//! non-negative and all complete trajectories have the same length, so the
//! search is Dijkstra's algorithm on the time-expanded DAG and returns value
//! iteration's optimum, rendering most of the lattice to prove it.
//!
//! **With lookahead** (the default) it is A* on the same DAG. The heuristic
//! is one backward pass of value iteration over the drone's reachable
//! states (obstacles and actors' safety radii; other drones left out, a
//! relaxation) on an *estimated* marginal gain that needs no rendering:
//! each face's pixels are its triangles' areas projected into the
//! full-resolution image (back faces culled, clipped to the near plane and
//! the image borders), times the fraction of four rays from the camera to
//! its actor that neither a height-map cell, a set mesh (a ray cast through
//! the set's BVH) nor another actor (a vertical cylinder) blocks; the
//! faces' PPA then enter the ledger's marginal gain as rendered ones would.
//! On a view nothing cuts into, the estimate is the rendered gain to
//! sampling error; partial occlusion between the rays makes it err either
//! way. The pass moves as the search does (mesh walls included). The
//! estimated views do not depend on the ledger, so the view cache keeps
//! them per camera for every drone that carries it and every re-plan
//! (`ViewCache::memo`); only the ledger's square roots and the backward
//! pass are per drone.
//!
//! Children are not rendered when generated: a child enters the heap with
//! its estimated gain and is rendered when it reaches the top, then goes
//! back with its true gain (lazy evaluation), so the views rendered are the
//! states popped. While one renders, the states the search is likely to pop
//! next (the best children by estimated key from it on) render beside it
//! on the pool's other threads; what the search decides never depends on
//! it, only how many views are rendered and how soon.
//!
//! With `lookahead = 1` and an estimate that never falls below the true
//! gain, the first complete trajectory popped is optimal, but proving it
//! means rendering every alternative whose estimate is higher. With
//! `lookahead < 1` the search trusts what it has rendered over the
//! estimate: a path's key grows with every step whose rendered gain is at
//! least `lookahead` times what the estimate promised for it, so the
//! search follows the heuristic's plan and renders alternatives only where
//! the views fall that far short. At the default `0.8` the plans stay
//! within a few per cent of value iteration's on the hop lattices (every
//! corpus and bundled scenario; `tests/search.rs`) while the search renders
//! one to four views per drone and step; on the dynamic lattice, whose
//! heuristic leaves the velocity out, `0.95` keeps them within 1 % of it at
//! a few more views. With `gamma = 1` the allowance adds the same
//! constant to every complete estimate and changes nothing.
//!
//! A `budget` bounds the states expanded (for online use): when it runs out
//! the best partial trajectory (the deepest, then the largest key) is
//! completed greedily on the key, one step at a time (on the immediate
//! reward alone without lookahead).

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap, HashSet};
use std::sync::RwLock;
use std::sync::atomic::{AtomicUsize, Ordering as AtomicOrdering};

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use crate::coverage::{DEFAULT_FAR, DEFAULT_NEAR, View};
use crate::error::{Error, Result};
use crate::objective::CoverageLedger;
use crate::plan::drone::context::{Context, SinglePlan, StepMoves};
use crate::plan::space::constraints::FreeSpace;
use crate::plan::space::lattice::{Action, Lattice, State};
use crate::world::{Actor, DronePose, HeightMap, SetGeometry, World};

/// The most states one search labels (about 100 bytes each with its heap
/// entry): past it the search completes its best partial trajectory, as
/// when its budget runs out, so that its memory is bounded whatever the
/// world (`crate::plan::memory` counts on it).
pub const MAX_LABELS: usize = 4_000_000;

/// The most views one search renders before it completes its best partial
/// trajectory (likewise; the completion renders at most a step's children
/// per step more).
pub const MAX_RENDERS: usize = 50_000;

/// Parameters of [`plan`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchParams {
    /// Discount per step, in (0, 1].
    pub discount: f64,
    /// Reward allowance per step subtracted in the key (see the module docs).
    pub allowance: f64,
    /// Most states expanded; when reached the best partial trajectory is
    /// completed greedily on the key (bounded effort for online use).
    /// `None`: no limit.
    pub budget: Option<usize>,
    /// Weight of the heuristic's estimate of the rest of the horizon in the
    /// key, `>= 0`: 0 is the thesis's search (no heuristic is computed), 1 is
    /// A*, in between the search follows the heuristic's plan more closely
    /// (see the module docs).
    pub lookahead: f64,
    /// When the search must answer (anytime use: a live tick's budget):
    /// past it the search completes its best partial trajectory as a
    /// budget would, and, with a heuristic, on its estimates alone,
    /// rendering nothing more. `None`: no deadline.
    pub deadline: Option<std::time::Instant>,
}

impl SearchParams {
    /// The search as the thesis publishes it (Algorithm 1): discount 0.9, no
    /// lookahead, no budget.
    pub const THESIS: SearchParams =
        SearchParams { discount: 0.9, allowance: 0.0, budget: None, lookahead: 0.0, deadline: None };
}

impl SearchParams {
    /// The one check of the search's parameters (every planner that runs
    /// the view search, offline and live, calls it before it plans).
    pub fn validate(&self) -> Result<()> {
        if !(self.discount > 0.0 && self.discount <= 1.0) {
            return Err(Error::invalid("search.discount", self.discount, "must be within (0, 1]"));
        }
        if !(self.allowance.is_finite() && self.allowance >= 0.0) {
            return Err(Error::invalid("search.allowance", self.allowance, "must be finite and >= 0"));
        }
        if !(self.lookahead.is_finite() && self.lookahead >= 0.0) {
            return Err(Error::invalid("search.lookahead", self.lookahead, "must be finite and >= 0"));
        }
        Ok(())
    }
}

impl Default for SearchParams {
    /// The undiscounted reward (value iteration's objective), no allowance,
    /// no budget, lookahead 0.95 (on the dynamic lattice, whose heuristic
    /// leaves the velocity out, 0.8 falls up to 4 % short of value
    /// iteration on the bundled scenarios and 0.95 stays within 1 % there;
    /// 1.0 costs 2 to 10 times the views).
    fn default() -> Self {
        SearchParams { discount: 1.0, allowance: 0.0, budget: None, lookahead: 0.95, deadline: None }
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

/// Plans drone `d` by best-first view search.
pub fn plan(ctx: &Context, d: usize, params: &SearchParams) -> Result<SinglePlan> {
    params.validate()?;
    let lattice = Lattice::new(ctx.world, d);
    let free = FreeSpace::new(ctx.world, d);
    let heuristic = if params.lookahead > 0.0 {
        Some(Heuristic::new(ctx, d, &lattice, &free, &relaxed_actions(&lattice), params)?)
    } else {
        None
    };
    let moves = std::cell::RefCell::new((0..ctx.world.time().horizon).map(|_| StepMoves::new(&lattice)).collect());
    Search { ctx, d, lattice: &lattice, free: &free, params, heuristic: heuristic.as_ref(), moves }.run()
}

/// The moves the heuristic plans with: the lattice's actions without the
/// velocity (on the dynamic lattice, every cell offset and turn some
/// velocity allows, from any velocity: a relaxation, so the estimate of
/// the rest stays optimistic), in tie order.
fn relaxed_actions(lattice: &Lattice) -> Vec<Action> {
    if !lattice.is_dynamic() {
        return lattice.actions_at(lattice.start()).to_vec();
    }
    let mut a: Vec<Action> = lattice.actions().iter().map(|a| Action::hop(a.di, a.dj, a.dk)).collect();
    a.sort_by_key(|x| (!x.is_stationary(), *x));
    a.dedup();
    a
}

/// What the search knows of a state: its best path's key terms, the reward
/// along that path, and where it came from.
#[derive(Debug, Clone, Copy)]
struct Label {
    /// Discounted cumulative key of the best path here (without the heuristic).
    acc: f64,
    /// The state's own marginal gain as `acc` counts it: rendered when
    /// `exact`, else the heuristic's estimate.
    own: f64,
    exact: bool,
    /// Marginal view reward (without bonuses) along the path.
    gain: f64,
    /// Marginal view reward plus bonuses along the path.
    value: f64,
    parent: Option<State>,
    processed: bool,
    /// The heap entry that is current for this state.
    order: u64,
}

struct Search<'a> {
    ctx: &'a Context<'a>,
    d: usize,
    lattice: &'a Lattice<'a>,
    free: &'a FreeSpace<'a>,
    params: &'a SearchParams,
    heuristic: Option<&'a Heuristic<'a>>,
    /// Per step, the allowed moves looked up so far (a primitive's checks
    /// are shared by every heading at its cell and velocity).
    moves: std::cell::RefCell<Vec<StepMoves<'a>>>,
}

impl Search<'_> {
    fn gain_of(&self, s: State) -> Result<f64> {
        Ok(self.ctx.ledger.gain(s.t as usize, &*self.ctx.cache.get(self.d, s)?))
    }

    fn weight(&self, t: u32) -> f64 {
        self.params.discount.powi(t as i32)
    }

    /// The heuristic's term of a state's key (0 without lookahead).
    fn ahead(&self, s: State) -> f64 {
        self.heuristic.map_or(0.0, |h| self.params.lookahead * h.togo(s))
    }

    /// Renders, in one parallel batch with `s`, the states the search is
    /// likely to pop next: the best children by estimated key from `s` on,
    /// as many as the thread pool has threads. What the search decides does
    /// not depend on it (it reads only the gains of the states it pops),
    /// only how many views are rendered and how fast.
    fn speculate(&self, s: State, requested: &mut HashSet<State>) -> Result<()> {
        let Some(h) = self.heuristic else { return Ok(()) };
        let threads = rayon::current_num_threads();
        if threads < 2 {
            return Ok(());
        }
        let horizon = self.ctx.world.time().horizon;
        let mut batch = Vec::with_capacity(threads);
        let mut cur = s;
        loop {
            if requested.insert(cur) {
                batch.push(cur);
            }
            if batch.len() >= threads || cur.t as usize + 1 >= horizon {
                break;
            }
            let w = self.weight(cur.t + 1);
            let key = |(n, a): &(State, Action)| {
                w * (h.estimate(*n) + self.ctx.bonuses.of(*a)) + self.params.lookahead * h.togo(*n)
            };
            let mut best: Option<((State, Action), f64)> = None;
            for x in self.successors(cur) {
                let k = key(&x);
                if best.is_none_or(|b| k > b.1) {
                    best = Some((x, k));
                }
            }
            let Some(((n, _), _)) = best else { break };
            cur = n;
        }
        self.ctx.cache.prefetch(self.d, &batch)
    }

    fn successors(&self, s: State) -> Vec<(State, Action)> {
        let mut next = Vec::new();
        let mut moves = self.moves.borrow_mut();
        moves[s.t as usize].for_each(self.ctx, self.free, s, |a, n| {
            if self.heuristic.is_none_or(|h| h.togo(n) > f64::NEG_INFINITY) {
                next.push((n, a));
            }
        });
        next
    }

    fn run(&self) -> Result<SinglePlan> {
        let d = self.d;
        let horizon = self.ctx.world.time().horizon;
        let allowance = self.params.allowance;
        let start = self.lattice.start();
        let g0 = self.gain_of(start)?;
        let mut labels: HashMap<State, Label> = HashMap::new();
        let acc0 = g0 - allowance;
        labels.insert(
            start,
            Label { acc: acc0, own: g0, exact: true, gain: g0, value: g0, parent: None, processed: false, order: 0 },
        );
        let mut heap = BinaryHeap::new();
        let mut order = 0u64;
        heap.push(Ranked { key: acc0 + self.ahead(start), order, item: start });
        let mut expanded = 0usize;
        let mut best_partial = start;
        let mut requested: HashSet<State> = HashSet::new();
        let mut renders = 0usize;
        let goal = loop {
            let Some(node) = heap.pop() else {
                return Err(Error::infeasible(format!("drones[{d}]"), "no feasible trajectory over the whole horizon"));
            };
            let s = node.item;
            let label = labels[&s];
            if label.processed || node.order != label.order {
                continue; // a stale heap entry
            }
            if !label.exact {
                // Lazy evaluation: render the state now that it is on top and
                // put it back with its true reward.
                self.speculate(s, &mut requested)?;
                renders += 1;
                let real = self.gain_of(s)?;
                let delta = real - label.own;
                order += 1;
                let l = labels.get_mut(&s).expect("labelled");
                l.acc += self.weight(s.t) * delta;
                l.gain += delta;
                l.value += delta;
                l.own = real;
                l.exact = true;
                l.order = order;
                heap.push(Ranked { key: l.acc + self.ahead(s), order, item: s });
                continue;
            }
            if s.t as usize + 1 == horizon {
                break s;
            }
            labels.get_mut(&s).expect("labelled").processed = true;
            if (s.t, label.acc + self.ahead(s)) > (best_partial.t, labels[&best_partial].acc + self.ahead(best_partial))
            {
                best_partial = s;
            }
            expanded += 1;
            // The budget, and the memory: past MAX_LABELS states or
            // MAX_RENDERS views the search completes its best partial
            // trajectory as a budget would (what the memory estimate counts
            // on).
            if self.params.budget.is_some_and(|b| expanded > b)
                || labels.len() > MAX_LABELS
                || renders + requested.len() > MAX_RENDERS
                || self.late()
            {
                return self.complete(&labels, best_partial);
            }
            let weight = self.weight(s.t + 1);
            let next = self.successors(s);
            if self.heuristic.is_none() {
                // The thesis's search renders every child at once.
                self.ctx.cache.prefetch(d, &next.iter().map(|x| x.0).collect::<Vec<_>>())?;
            }
            for (n, a) in next {
                let known = labels.get(&n).filter(|l| l.exact).map(|l| l.own);
                let (own, exact) = match (known, self.heuristic) {
                    (Some(g), _) => (g, true),
                    (None, Some(h)) => (h.estimate(n), false),
                    (None, None) => (self.gain_of(n)?, true),
                };
                let bonus = self.ctx.bonuses.of(a);
                let acc = label.acc + weight * (own + bonus - allowance);
                match labels.get(&n) {
                    Some(l) if l.processed || l.acc >= acc => continue,
                    _ => {}
                }
                order += 1;
                labels.insert(
                    n,
                    Label {
                        acc,
                        own,
                        exact,
                        gain: label.gain + own,
                        value: label.value + own + bonus,
                        parent: Some(s),
                        processed: false,
                        order,
                    },
                );
                heap.push(Ranked { key: acc + self.ahead(n), order, item: n });
            }
        };
        Ok(backtrack(&labels, goal))
    }

    /// Whether the deadline has passed.
    fn late(&self) -> bool {
        self.params.deadline.is_some_and(|d| std::time::Instant::now() >= d)
    }

    /// Finishes the best partial trajectory step by step, taking the move
    /// with the largest key: immediate reward plus bonus, plus the
    /// heuristic's estimate of the rest. With a heuristic, children are
    /// rendered in the order of their estimated key until the best rendered
    /// one beats every estimate left (past the deadline: none are, and the
    /// plan's gain is partly estimated).
    fn complete(&self, labels: &HashMap<State, Label>, from: State) -> Result<SinglePlan> {
        // Past the deadline the estimates stand for the views (nothing is
        // rendered); without a heuristic there are none to stand in.
        let estimates_only = self.heuristic.is_some() && self.late();
        let mut plan = backtrack(labels, from);
        let horizon = self.ctx.world.time().horizon;
        let mut s = from;
        while (s.t as usize) + 1 < horizon {
            let weight = self.weight(s.t + 1);
            let next = self.successors(s);
            // (key, gain, rendered, state, bonus) per child.
            let mut cand: Vec<(f64, f64, bool, State, f64)> = Vec::with_capacity(next.len());
            if self.heuristic.is_none() {
                self.ctx.cache.prefetch(self.d, &next.iter().map(|x| x.0).collect::<Vec<_>>())?;
            }
            for &(n, a) in &next {
                let bonus = self.ctx.bonuses.of(a);
                let (g, exact) = match self.heuristic {
                    Some(h) => (h.estimate(n), false),
                    None => (self.gain_of(n)?, true),
                };
                cand.push((weight * (g + bonus) + self.ahead(n), g, exact, n, bonus));
            }
            let pick = loop {
                // First best in action order.
                let mut best: Option<usize> = None;
                for (k, c) in cand.iter().enumerate() {
                    if best.is_none_or(|b| c.0 > cand[b].0) {
                        best = Some(k);
                    }
                }
                let Some(b) = best else {
                    return Err(Error::infeasible(
                        format!("drones[{}]", self.d),
                        format!("the search budget ran out and step {} has no feasible move", s.t + 1),
                    ));
                };
                if cand[b].2 || estimates_only {
                    break b;
                }
                let real = self.gain_of(cand[b].3)?;
                cand[b].0 += weight * (real - cand[b].1);
                cand[b].1 = real;
                cand[b].2 = true;
            };
            let (_, g, _, n, bonus) = cand[pick];
            plan.states.push(n);
            plan.gain += g;
            plan.value += g + bonus;
            s = n;
        }
        Ok(plan)
    }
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

/// A cell offset's heading steps (modulo the headings), each with its
/// bonus less the allowance.
type Turns = Vec<(usize, f64)>;

/// The search's heuristic: for every state the drone can reach (and from
/// which it can finish the horizon), an estimate of its marginal gain that
/// needs no rendering, and the best discounted key the rest of the horizon
/// can add on those estimates (one backward pass of value iteration).
struct Heuristic<'a> {
    ny: usize,
    headings: usize,
    /// The estimated views of the drone's camera, and the ledger the
    /// marginal gains are taken against: a state's estimate is computed
    /// when asked (the search asks for few), not kept per slot (a long shot
    /// has tens of millions).
    est: std::sync::Arc<Estimates>,
    ledger: &'a CoverageLedger,
    /// Per step and dense slot `(i ny + j) headings + k`: the best key the
    /// rest adds (`-inf` where unreachable or the horizon cannot be
    /// finished from).
    togo: Vec<Vec<f32>>,
}

impl<'a> Heuristic<'a> {
    fn new(
        ctx: &'a Context,
        d: usize,
        lattice: &Lattice,
        free: &FreeSpace,
        actions: &[Action],
        params: &SearchParams,
    ) -> Result<Heuristic<'a>> {
        let world = ctx.world;
        let horizon = world.time().horizon;
        let m = world.map();
        let (nx, ny) = (m.nx(), m.ny());
        let headings = world.lattice().headings as usize;
        let slots = nx * ny * headings;
        // The actions grouped by cell offset: an offset's heading steps and
        // their bonuses, offsets alike in both sharing one group. The two
        // passes below then take a state's best move in two stages, heading
        // steps per target cell and group, then offsets with whole heading
        // rows at once: the same maximum over the same moves (the product
        // of offsets and turns it usually is, 3 x 13 on a long shot, costs
        // 3 + 13 instead of 39 per slot).
        let mut groups: Vec<Turns> = Vec::new();
        let mut offsets: Vec<(i64, i64, usize)> = Vec::new();
        {
            let mut by_offset: Vec<((i32, i32), Turns)> = Vec::new();
            for a in actions {
                let turn = ((a.dk as i64).rem_euclid(headings as i64) as usize, ctx.bonuses.of(*a) - params.allowance);
                match by_offset.iter_mut().find(|e| e.0 == (a.di, a.dj)) {
                    Some(e) => e.1.push(turn),
                    None => by_offset.push(((a.di, a.dj), vec![turn])),
                }
            }
            for ((di, dj), turns) in by_offset {
                let bits = |v: &[(usize, f64)]| v.iter().map(|&(k, b)| (k, b.to_bits())).collect::<Vec<_>>();
                let g = match groups.iter().position(|g| bits(g) == bits(&turns)) {
                    Some(g) => g,
                    None => {
                        groups.push(turns);
                        groups.len() - 1
                    }
                };
                offsets.push((di as i64, dj as i64, g));
            }
        }
        // The cells free at each step (obstacles, actors' safety radii;
        // other drones are left out: a relaxation, the search avoids them).
        let open: Vec<Vec<bool>> = (0..horizon)
            .map(|t| {
                (0..nx * ny).map(|c| free.allows(State::at((c / ny) as u16, (c % ny) as u16, 0, t as u32))).collect()
            })
            .collect();
        // Mesh walls between free cells, asked outside the offset loops so
        // that the height-map loops stay as tight as they were.
        let walls = free.checks_moves();
        let crosses =
            |c: usize, o: &(i64, i64, usize)| walls && !free.allows_offset(c / ny, c % ny, o.0 as i32, o.1 as i32);
        // The cell at offset `o` from cell `c`, if on the map.
        let shifted = |c: usize, di: i64, dj: i64| -> Option<usize> {
            let (ci, cj) = ((c / ny) as i64 + di, (c % ny) as i64 + dj);
            (ci >= 0 && cj >= 0 && ci < nx as i64 && cj < ny as i64).then(|| ci as usize * ny + cj as usize)
        };

        // Forward: the reachable slots. A free cell's heading k is reached
        // under group g's offsets when the source cell's heading k was
        // (and the move crosses no wall), then turned by g's heading steps.
        let start = lattice.start();
        let mut reach: Vec<Vec<bool>> = vec![vec![false; slots]; horizon];
        reach[0][(start.i as usize * ny + start.j as usize) * headings + start.k as usize] = true;
        for t in 1..horizon {
            let (before, after) = reach.split_at_mut(t);
            let (prev, next) = (&before[t - 1], &mut after[0]);
            next.par_chunks_mut(headings).enumerate().for_each(|(c, out)| {
                if !open[t][c] {
                    return;
                }
                let mut from = vec![false; headings];
                for (g, turns) in groups.iter().enumerate() {
                    from.fill(false);
                    for o in offsets.iter().filter(|o| o.2 == g) {
                        let Some(src) = shifted(c, -o.0, -o.1) else { continue };
                        if crosses(src, o) {
                            continue;
                        }
                        for (f, &r) in from.iter_mut().zip(&prev[src * headings..(src + 1) * headings]) {
                            *f |= r;
                        }
                    }
                    for (k, _) in from.iter().enumerate().filter(|x| *x.1) {
                        for &(dk, _) in turns {
                            out[(k + dk) % headings] = true;
                        }
                    }
                }
            });
        }

        // Estimated gains of the reachable slots, cell by cell, from the
        // estimated views the cache keeps for this camera: one step at a
        // time, as the backward pass needs them.
        let est = ctx.cache.memo(d, || Estimates::new(world, d));

        // Backward: the best rest of the horizon, in the same two stages:
        // per free target cell, group and source heading k, the best of the
        // group's heading steps; then per reachable slot the best over its
        // offsets (each move's key `w (estimate + bonus) + to-go` as one
        // expression, so the maximum is the one over all moves).
        // Kept in f32 (a long shot has tens of millions of slots; an
        // estimate's precision), each step summed in f64.
        let mut togo: Vec<Vec<f32>> = vec![Vec::new(); horizon];
        togo[horizon - 1] = reach[horizon - 1].iter().map(|&r| if r { 0.0 } else { f32::NEG_INFINITY }).collect();
        let mut best: Vec<Vec<f64>> = vec![vec![f64::NEG_INFINITY; slots]; groups.len()];
        for t in (0..horizon - 1).rev() {
            let w = params.discount.powi(t as i32 + 1);
            let next_est = est.step_gains(ctx.ledger, t + 1, &reach[t + 1]);
            // Done with: to-go marks the unreachable slots from here on.
            reach[t + 1] = Vec::new();
            let next_togo = &togo[t + 1];
            for (turns, row) in groups.iter().zip(&mut best) {
                row.par_chunks_mut(headings).enumerate().for_each(|(c, out)| {
                    if !open[t + 1][c] {
                        out.fill(f64::NEG_INFINITY);
                        return;
                    }
                    for (k, v) in out.iter_mut().enumerate() {
                        *v = f64::NEG_INFINITY;
                        for &(dk, b) in turns {
                            let n = c * headings + (k + dk) % headings;
                            *v = v.max(w * (next_est[n] + b) + next_togo[n] as f64);
                        }
                    }
                });
            }
            let mut now = vec![f32::NEG_INFINITY; slots];
            now.par_chunks_mut(headings).enumerate().for_each(|(c, out)| {
                let here = &reach[t][c * headings..(c + 1) * headings];
                if !here.iter().any(|&r| r) {
                    return;
                }
                let mut v = vec![f64::NEG_INFINITY; headings];
                for o in &offsets {
                    let Some(n) = shifted(c, o.0, o.1) else { continue };
                    if crosses(c, o) {
                        continue;
                    }
                    for (x, &y) in v.iter_mut().zip(&best[o.2][n * headings..(n + 1) * headings]) {
                        *x = x.max(y);
                    }
                }
                for ((o, x), &r) in out.iter_mut().zip(v).zip(here) {
                    if r {
                        *o = x as f32;
                    }
                }
            });
            togo[t] = now;
        }
        let h = Heuristic { ny, headings, est, ledger: ctx.ledger, togo };
        if h.togo(start) == f64::NEG_INFINITY {
            return Err(Error::infeasible(format!("drones[{d}]"), "no feasible trajectory over the whole horizon"));
        }
        Ok(h)
    }

    fn slot(&self, s: State) -> Option<(usize, usize)> {
        let t = s.t as usize;
        let sl = (s.i as usize * self.ny + s.j as usize) * self.headings + s.k as usize;
        (t < self.togo.len() && sl < self.togo[t].len()).then_some((t, sl))
    }

    /// The estimated marginal gain of `s` (0 where unreachable).
    fn estimate(&self, s: State) -> f64 {
        let Some((t, sl)) = self.slot(s) else { return 0.0 };
        if self.togo[t][sl] == f32::NEG_INFINITY {
            return 0.0;
        }
        let (c, k) = (sl / self.headings, sl % self.headings);
        self.est.gain(self.ledger, t, c, k)
    }

    /// The best key the rest of the horizon adds from `s` on the estimates.
    fn togo(&self, s: State) -> f64 {
        self.slot(s).map_or(f64::NEG_INFINITY, |(t, sl)| self.togo[t][sl] as f64)
    }
}

/// One actor at one step, as the estimate sees it.
struct ActorAt {
    /// Bounding sphere of its triangles.
    centre: DVec3,
    radius: f64,
    /// Vertical axis base and height, for the visibility rays, and the
    /// largest horizontal distance of its vertices from the axis.
    base: DVec2,
    height: f64,
    footprint: f64,
    /// Its distinct vertices in the world.
    vertices: Vec<DVec3>,
    /// (global face index, area, triangles as vertex indices).
    faces: Vec<(usize, f64, Vec<[u32; 3]>)>,
}

impl ActorAt {
    /// Whether the actor stands in the way of the segment from `eye` to
    /// `p`: the segment enters the vertical cylinder on its axis (of the
    /// radius of about its footprint's area, 0.8 of the largest) between
    /// its ends and below its top.
    fn hides(&self, eye: DVec3, p: DVec3) -> bool {
        let r = 0.8 * self.footprint;
        let (e, d) = (eye.truncate(), (p - eye).truncate());
        let f = e - self.base;
        let a = d.length_squared();
        let (b, c) = (f.dot(d), f.length_squared() - r * r);
        let disc = b * b - a * c;
        if a <= 0.0 || disc <= 0.0 {
            return false;
        }
        let (u0, u1) = ((-b - disc.sqrt()) / a, ((-b + disc.sqrt()) / a).min(1.0));
        if u0 <= 0.0 || u0 >= u1 {
            return false;
        }
        let z = |u: f64| eye.z + (p.z - eye.z) * u;
        z(u0).min(z(u1)) < self.height
    }
}

/// Estimated views of one camera (intrinsics, tilt, altitude) on one
/// world: per step and cell, per heading, the PPA the estimate gives each
/// face the view would see. They do not depend on the ledger, so the view
/// cache keeps them ([`ViewCache::memo`](crate::plan::space::cache::ViewCache::memo)) for
/// every drone with that camera and every re-plan, packed, up to
/// [`ESTIMATE_MEMO_SHARE`] of the memory budget: each cell is estimated the
/// first time a search reaches it, and past that share estimated again
/// each time (a long shot's estimates outgrow any budget; estimates are
/// pure functions of the world, so what is kept changes no result).
pub(crate) struct Estimates {
    map: HeightMap,
    /// The set meshes (empty on height-map worlds).
    set: SetGeometry,
    /// The camera's altitude.
    z: f64,
    /// Per step, per actor.
    actors: Vec<Vec<ActorAt>>,
    /// The camera's side planes through the eye (inward unit normals,
    /// camera frame): the same at every pose.
    planes: [DVec3; 4],
    /// The camera's full-resolution view at each heading (the eye to be placed).
    headings: Vec<View>,
    /// The kept estimates, per step.
    memo: Memo,
    /// Bytes they hold (their share of [`KEPT`]).
    used: AtomicUsize,
}

/// The share of the memory budget ([`crate::budget::memory_budget`]) that
/// the kept estimates of every camera of every plan in the process may
/// hold together.
pub(crate) const ESTIMATE_MEMO_SHARE: f64 = 0.125;

/// Bytes all live [`Estimates`] keep.
static KEPT: AtomicUsize = AtomicUsize::new(0);

impl Drop for Estimates {
    fn drop(&mut self) {
        KEPT.fetch_sub(*self.used.get_mut(), AtomicOrdering::Relaxed);
    }
}

/// A cell nobody estimated yet, and one that sees nothing (the index's
/// two values that are not records).
const NOT_ESTIMATED: u32 = u32::MAX;
const SEES_NOTHING: u32 = u32::MAX - 1;

/// Face ids and per-heading counts of the kept estimates: u8 where the
/// world has at most 255 faces (box actors), u16 up to 65535 (most
/// worlds), else u32: 5, 6 or 8 bytes a face with its PPA.
trait Packed: Copy + Send + Sync + 'static {
    fn pack(v: usize) -> Option<Self>;
    fn unpack(self) -> usize;
}

impl Packed for u8 {
    fn pack(v: usize) -> Option<u8> {
        u8::try_from(v).ok()
    }
    fn unpack(self) -> usize {
        self as usize
    }
}

impl Packed for u16 {
    fn pack(v: usize) -> Option<u16> {
        u16::try_from(v).ok()
    }
    fn unpack(self) -> usize {
        self as usize
    }
}

impl Packed for u32 {
    fn pack(v: usize) -> Option<u32> {
        u32::try_from(v).ok()
    }
    fn unpack(self) -> usize {
        self as usize
    }
}

/// The kept estimates of every step.
enum Memo {
    Tiny(Vec<RwLock<StepMemo<u8>>>),
    Narrow(Vec<RwLock<StepMemo<u16>>>),
    Wide(Vec<RwLock<StepMemo<u32>>>),
}

/// The kept estimates of one step: most cells of a large set see a few
/// faces at a few headings, and a long shot has millions of cells, so
/// they share a few arrays instead of a pair of allocations each.
struct StepMemo<I> {
    /// Per cell: [`NOT_ESTIMATED`], [`SEES_NOTHING`] or its record.
    index: Vec<u32>,
    /// Per record, its first pair in `faces` and `ppa`.
    first: Vec<u32>,
    /// Per record and heading, how many pairs the heading sees.
    counts: Vec<I>,
    /// The (global face, PPA) pairs, heading by heading.
    faces: Vec<I>,
    ppa: Vec<f32>,
}

/// One cell's estimated views: per heading `counts[k]` (global face, PPA)
/// pairs, heading by heading (PPAs in f32: an estimate's precision).
struct CellView<'a, I> {
    counts: &'a [I],
    faces: &'a [I],
    ppa: &'a [f32],
}

impl<I: Packed> CellView<'_, I> {
    /// The estimated marginal gain of heading `k` alone (what the search
    /// asks for each child it labels: no buffers).
    fn gain(&self, ledger: &CoverageLedger, t: usize, k: usize) -> f64 {
        let Some(n) = self.counts.get(k).map(|c| c.unpack()) else { return 0.0 };
        let at: usize = self.counts[..k].iter().map(|c| c.unpack()).sum();
        (at..at + n)
            .map(|i| {
                let l = ledger.ppa(t, self.faces[i].unpack());
                (l + self.ppa[i] as f64).sqrt() - l.sqrt()
            })
            .sum()
    }

    /// The estimated marginal gains against `ledger` at step `t` into
    /// `out[k]` for every heading `k` with `wanted[k]` (0 where it sees
    /// nothing).
    fn gains(&self, ledger: &CoverageLedger, t: usize, wanted: &[bool], out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate() {
            if wanted[k] {
                *o = self.gain(ledger, t, k);
            }
        }
    }
}

/// A cell's estimate as [`Estimates::estimate`] makes it (empty counts:
/// it sees nothing).
struct CellEstimate {
    counts: Vec<u32>,
    faces: Vec<u32>,
    ppa: Vec<f32>,
}

impl CellEstimate {
    fn view(&self) -> CellView<'_, u32> {
        CellView { counts: &self.counts, faces: &self.faces, ppa: &self.ppa }
    }

    /// Bytes it takes kept (beyond the index), with face ids of `size` bytes.
    fn kept_bytes(&self, size: usize) -> usize {
        4 + (self.counts.len() + self.faces.len()) * size + self.ppa.len() * 4
    }
}

impl<I: Packed> StepMemo<I> {
    fn new(cells: usize) -> StepMemo<I> {
        StepMemo {
            index: vec![NOT_ESTIMATED; cells],
            first: Vec::new(),
            counts: Vec::new(),
            faces: Vec::new(),
            ppa: Vec::new(),
        }
    }

    /// Cell `c`'s kept estimate: `None` if not kept, an empty view if it
    /// sees nothing.
    fn get(&self, c: usize) -> Option<CellView<'_, I>> {
        match self.index[c] {
            NOT_ESTIMATED => None,
            SEES_NOTHING => Some(CellView { counts: &[], faces: &[], ppa: &[] }),
            r => {
                let (r, headings) = (r as usize, self.counts.len() / self.first.len());
                let counts = &self.counts[r * headings..(r + 1) * headings];
                let n: usize = counts.iter().map(|c| c.unpack()).sum();
                let at = self.first[r] as usize;
                Some(CellView { counts, faces: &self.faces[at..at + n], ppa: &self.ppa[at..at + n] })
            }
        }
    }

    /// Keeps `e` as cell `c`'s estimate, unless it does not pack (a face id
    /// or a count past `I`, a step past 4 G pairs): it is then made again
    /// when asked.
    fn keep(&mut self, c: usize, e: &CellEstimate) -> bool {
        if self.index[c] != NOT_ESTIMATED {
            return false;
        }
        if e.counts.is_empty() {
            self.index[c] = SEES_NOTHING;
            return true;
        }
        let (Ok(first), Ok(record)) = (u32::try_from(self.faces.len()), u32::try_from(self.first.len())) else {
            return false;
        };
        let counts: Option<Vec<I>> = e.counts.iter().map(|&n| I::pack(n as usize)).collect();
        let faces: Option<Vec<I>> = e.faces.iter().map(|&f| I::pack(f as usize)).collect();
        let (Some(counts), Some(faces)) = (counts, faces) else { return false };
        if record >= SEES_NOTHING {
            return false;
        }
        // The index last: a record is whole once the index names it.
        self.first.push(first);
        self.counts.extend(counts);
        self.faces.extend(faces);
        self.ppa.extend_from_slice(&e.ppa);
        self.index[c] = record;
        true
    }
}

/// Rays per actor for the visibility fraction: points on its axis and
/// beside it, as (lateral offset in footprint radii, height fraction).
const RAYS: [(f64, f64); 4] = [(0.0, 0.25), (0.0, 0.8), (-0.6, 0.5), (0.6, 0.5)];

impl Estimates {
    fn new(world: &World, drone: usize) -> Estimates {
        let horizon = world.time().horizon;
        let mut offset = 0;
        let mut per_actor: Vec<(usize, &Actor)> = Vec::new();
        for a in world.actors() {
            per_actor.push((offset, a));
            offset += a.faces().len();
        }
        let actors = (0..horizon)
            .map(|t| {
                per_actor
                    .iter()
                    .map(|&(off, a)| {
                        let mut vertices: Vec<DVec3> = Vec::new();
                        let mut seen: HashMap<[u64; 3], u32> = HashMap::new();
                        let mut id = |p: DVec3| {
                            *seen.entry([p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]).or_insert_with(|| {
                                vertices.push(p);
                                vertices.len() as u32 - 1
                            })
                        };
                        let faces: Vec<(usize, f64, Vec<[u32; 3]>)> = (0..a.faces().len())
                            .map(|f| {
                                (
                                    off + f,
                                    a.face_area(f, t),
                                    a.world_triangles(f, t).map(|tri| tri.map(&mut id)).collect(),
                                )
                            })
                            .collect();
                        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
                        for p in &vertices {
                            lo = lo.min(*p);
                            hi = hi.max(*p);
                        }
                        let pose = a.pose(t);
                        ActorAt {
                            centre: 0.5 * (lo + hi),
                            radius: 0.5 * (hi - lo).length(),
                            base: DVec2::new(pose.x, pose.y),
                            height: hi.z.max(0.0),
                            footprint: vertices
                                .iter()
                                .map(|v| (v.truncate() - DVec2::new(pose.x, pose.y)).length())
                                .fold(0.0, f64::max),
                            vertices,
                            faces,
                        }
                    })
                    .collect()
            })
            .collect();
        let drone = &world.drones()[drone];
        let cam = &drone.camera;
        let (f, w, h) = (cam.focal_px, cam.width as f64, cam.height as f64);
        let (px, py) = (cam.principal_point.x, cam.principal_point.y);
        let planes =
            [DVec3::new(f, 0.0, px), DVec3::new(-f, 0.0, w - px), DVec3::new(0.0, f, py), DVec3::new(0.0, -f, h - py)]
                .map(|n| n.normalize());
        let z = drone.start.z;
        let headings = (0..world.lattice().headings)
            .map(|k| {
                let pose = DronePose::new(0.0, 0.0, z, world.lattice().yaw_of(k));
                View::new(cam, &pose, 1.0, DEFAULT_NEAR, DEFAULT_FAR)
            })
            .collect();
        let m = world.map();
        let cells = m.nx() * m.ny();
        let memo = if world.face_count() <= u8::MAX as usize {
            Memo::Tiny((0..horizon).map(|_| RwLock::new(StepMemo::new(cells))).collect())
        } else if world.face_count() <= u16::MAX as usize {
            Memo::Narrow((0..horizon).map(|_| RwLock::new(StepMemo::new(cells))).collect())
        } else {
            Memo::Wide((0..horizon).map(|_| RwLock::new(StepMemo::new(cells))).collect())
        };
        // The index is there whatever is kept.
        let index = horizon * cells * 4;
        KEPT.fetch_add(index, AtomicOrdering::Relaxed);
        Estimates {
            map: m.clone(),
            set: world.set().clone(),
            z,
            actors,
            planes,
            headings,
            memo,
            used: AtomicUsize::new(index),
        }
    }

    /// The estimated marginal gains at step `t` against `ledger` of every
    /// slot `(i ny + j) headings + k` with `wanted[slot]` (0 elsewhere):
    /// kept cells from the memo, the others estimated (in parallel) and
    /// kept while the memo has room.
    fn step_gains(&self, ledger: &CoverageLedger, t: usize, wanted: &[bool]) -> Vec<f64> {
        match &self.memo {
            Memo::Tiny(steps) => self.step_gains_in(&steps[t], ledger, t, wanted),
            Memo::Narrow(steps) => self.step_gains_in(&steps[t], ledger, t, wanted),
            Memo::Wide(steps) => self.step_gains_in(&steps[t], ledger, t, wanted),
        }
    }

    fn step_gains_in<I: Packed>(
        &self,
        step: &RwLock<StepMemo<I>>,
        ledger: &CoverageLedger,
        t: usize,
        wanted: &[bool],
    ) -> Vec<f64> {
        let h = self.headings.len();
        let mut out = vec![0.0; wanted.len()];
        let made: Vec<(usize, CellEstimate)> = {
            let memo = step.read().unwrap_or_else(|e| e.into_inner());
            out.par_chunks_mut(h)
                .zip(wanted.par_chunks(h))
                .enumerate()
                .filter(|(_, (_, w))| w.iter().any(|&r| r))
                .filter_map(|(c, (o, w))| match memo.get(c) {
                    Some(v) => {
                        v.gains(ledger, t, w, o);
                        None
                    }
                    None => {
                        let e = self.estimate(t, c);
                        e.view().gains(ledger, t, w, o);
                        Some((c, e))
                    }
                })
                .collect()
        };
        self.keep(step, made.iter().map(|(c, e)| (*c, e)));
        out
    }

    /// The estimated marginal gain of heading `k` at cell `c` and step `t`.
    fn gain(&self, ledger: &CoverageLedger, t: usize, c: usize, k: usize) -> f64 {
        match &self.memo {
            Memo::Tiny(steps) => self.gain_in(&steps[t], ledger, t, c, k),
            Memo::Narrow(steps) => self.gain_in(&steps[t], ledger, t, c, k),
            Memo::Wide(steps) => self.gain_in(&steps[t], ledger, t, c, k),
        }
    }

    fn gain_in<I: Packed>(
        &self,
        step: &RwLock<StepMemo<I>>,
        ledger: &CoverageLedger,
        t: usize,
        c: usize,
        k: usize,
    ) -> f64 {
        if let Some(v) = step.read().unwrap_or_else(|e| e.into_inner()).get(c) {
            return v.gain(ledger, t, k);
        }
        let e = self.estimate(t, c);
        let g = e.view().gain(ledger, t, k);
        self.keep(step, std::iter::once((c, &e)));
        g
    }

    /// Keeps new estimates of one step while the memos have room (in cell
    /// order, so what one plan keeps does not depend on its threads).
    fn keep<'e, I: Packed>(&self, step: &RwLock<StepMemo<I>>, made: impl Iterator<Item = (usize, &'e CellEstimate)>) {
        let size = size_of::<I>();
        let cap = (crate::budget::memory_budget() as f64 * ESTIMATE_MEMO_SHARE) as usize;
        let mut memo = None;
        for (c, e) in made {
            let bytes = e.kept_bytes(size);
            if KEPT.load(AtomicOrdering::Relaxed) + bytes > cap {
                return;
            }
            let memo = memo.get_or_insert_with(|| step.write().unwrap_or_else(|e| e.into_inner()));
            if memo.keep(c, e) {
                KEPT.fetch_add(bytes, AtomicOrdering::Relaxed);
                self.used.fetch_add(bytes, AtomicOrdering::Relaxed);
            }
        }
    }

    /// Estimates cell `c` at step `t`: per heading, the projected, clipped
    /// area of every front face in full-resolution pixels, times its
    /// actor's visible fraction from the cell, over the face's area.
    fn estimate(&self, t: usize, c: usize) -> CellEstimate {
        let ny = self.map.ny();
        let centre = self.map.cell_center(c / ny, c % ny);
        let eye = DVec3::new(centre.x, centre.y, self.z);
        let actors = &self.actors[t];
        let views: Vec<View> = self.headings.iter().map(|v| View { eye, ..*v }).collect();
        let meshes = !self.set.is_empty();
        let fractions: Vec<f64> = actors
            .iter()
            .enumerate()
            .map(|(n, a)| {
                // Only actors some heading can see need their rays.
                if !views.iter().any(|v| self.sphere_in_view(v, a.centre, a.radius)) {
                    return 0.0;
                }
                let along = (a.base - eye.truncate()).normalize_or_zero();
                let side = DVec2::new(-along.y, along.x) * a.footprint;
                let seen = RAYS
                    .iter()
                    .filter(|&&(l, h)| {
                        let q = a.base + side * l;
                        let p = DVec3::new(q.x, q.y, h * a.height);
                        unblocked(&self.map, eye, p)
                            && (!meshes || !self.set.blocks_segment(eye, p))
                            && !actors.iter().enumerate().any(|(o, b)| o != n && b.hides(eye, p))
                    })
                    .count();
                seen as f64 / RAYS.len() as f64
            })
            .collect();
        let mut counts = Vec::with_capacity(views.len());
        let mut faces = Vec::new();
        let mut ppa = Vec::new();
        let mut cam: Vec<DVec3> = Vec::new();
        let mut image: Vec<Option<DVec2>> = Vec::new();
        for view in &views {
            let before = faces.len();
            let (w, h) = (view.width as f64, view.height as f64);
            for (a, actor) in actors.iter().enumerate() {
                let v = fractions[a];
                if v <= 0.0 || !self.sphere_in_view(view, actor.centre, actor.radius) {
                    continue;
                }
                cam.clear();
                cam.extend(actor.vertices.iter().map(|&p| view.to_camera(p)));
                image.clear();
                image.extend(cam.iter().map(|&c| {
                    let q = (c.z >= view.near).then(|| view.project(c))?;
                    (q.x >= 0.0 && q.x <= w && q.y >= 0.0 && q.y <= h).then_some(q)
                }));
                for (face, area, tris) in &actor.faces {
                    let mut px = 0.0;
                    for tri in tris {
                        let c = tri.map(|k| cam[k as usize]);
                        // Back faces (the eye is the camera frame's origin).
                        if (c[1] - c[0]).cross(c[2] - c[0]).dot(c[0]) >= 0.0 {
                            continue;
                        }
                        px += match tri.map(|k| image[k as usize]) {
                            [Some(p0), Some(p1), Some(p2)] => 0.5 * (p1 - p0).perp_dot(p2 - p0).abs(),
                            _ => clipped_pixels(view, &c),
                        };
                    }
                    if px > 0.0 && *area > 0.0 {
                        faces.push(*face as u32);
                        ppa.push((v * px / area) as f32);
                    }
                }
            }
            counts.push((faces.len() - before) as u32);
        }
        if faces.is_empty() {
            counts.clear();
        }
        CellEstimate { counts, faces, ppa }
    }

    /// Whether a sphere may overlap the view frustum (near plane and the
    /// four image borders).
    fn sphere_in_view(&self, view: &View, centre: DVec3, radius: f64) -> bool {
        let c = view.to_camera(centre);
        c.z + radius >= view.near && self.planes.iter().all(|n| n.dot(c) >= -radius)
    }
}

/// The area, in pixels, that a front-facing triangle (camera frame) covers
/// in the image, clipped to the near plane and the image borders.
fn clipped_pixels(view: &View, cam: &[DVec3; 3]) -> f64 {
    let (w, h) = (view.width as f64, view.height as f64);
    // Near plane.
    let mut poly = [DVec2::ZERO; 12];
    let mut len = 0;
    for k in 0..3 {
        let (a, b) = (cam[k], cam[(k + 1) % 3]);
        let (ia, ib) = (a.z >= view.near, b.z >= view.near);
        if ia {
            poly[len] = view.project(a);
            len += 1;
        }
        if ia != ib {
            let u = (view.near - a.z) / (b.z - a.z);
            poly[len] = view.project(a + (b - a) * u);
            len += 1;
        }
    }
    // Image borders: x >= 0, x <= w, y >= 0, y <= h.
    for (axis, bound, keep_above) in [(0, 0.0, true), (0, w, false), (1, 0.0, true), (1, h, false)] {
        if len == 0 {
            return 0.0;
        }
        let inside = |p: DVec2| {
            let c = if axis == 0 { p.x } else { p.y };
            if keep_above { c >= bound } else { c <= bound }
        };
        let mut out = [DVec2::ZERO; 12];
        let mut olen = 0;
        for k in 0..len {
            let (a, b) = (poly[k], poly[(k + 1) % len]);
            let (ia, ib) = (inside(a), inside(b));
            if ia {
                out[olen] = a;
                olen += 1;
            }
            if ia != ib && olen < out.len() {
                let (ca, cb) = if axis == 0 { (a.x, b.x) } else { (a.y, b.y) };
                let u = (bound - ca) / (cb - ca);
                out[olen] = a + (b - a) * u;
                olen += 1;
            }
        }
        poly = out;
        len = olen;
    }
    let mut area = 0.0;
    for k in 0..len {
        let (a, b) = (poly[k], poly[(k + 1) % len]);
        area += a.x * b.y - b.x * a.y;
    }
    0.5 * area.abs()
}

/// Whether the segment from `eye` to `p` passes no height-map cell that
/// stands above it (cells walked exactly, the segment's lowest point in
/// each cell compared with the cell's height).
fn unblocked(map: &HeightMap, eye: DVec3, p: DVec3) -> bool {
    let g = map.cell_size();
    let o = map.origin();
    let (ax, ay) = ((eye.x - o.x) / g, (eye.y - o.y) / g);
    let (bx, by) = ((p.x - o.x) / g, (p.y - o.y) / g);
    let (dx, dy) = (bx - ax, by - ay);
    let (mut i, mut j) = (ax.floor() as i64, ay.floor() as i64);
    let (si, sj) = (if dx > 0.0 { 1 } else { -1 }, if dy > 0.0 { 1 } else { -1 });
    let (tdx, tdy) = (
        if dx != 0.0 { 1.0 / dx.abs() } else { f64::INFINITY },
        if dy != 0.0 { 1.0 / dy.abs() } else { f64::INFINITY },
    );
    let mut tmx = if dx > 0.0 {
        (i as f64 + 1.0 - ax) / dx
    } else if dx < 0.0 {
        (i as f64 - ax) / dx
    } else {
        f64::INFINITY
    };
    let mut tmy = if dy > 0.0 {
        (j as f64 + 1.0 - ay) / dy
    } else if dy < 0.0 {
        (j as f64 - ay) / dy
    } else {
        f64::INFINITY
    };
    let z = |t: f64| eye.z + (p.z - eye.z) * t;
    let mut t0 = 0.0;
    let (nx, ny) = (map.nx() as i64, map.ny() as i64);
    for _ in 0..(2 * (nx + ny) + 4) {
        let t1 = tmx.min(tmy).min(1.0);
        if (0..nx).contains(&i) && (0..ny).contains(&j) && map.height(i as usize, j as usize) > z(t0).min(z(t1)) {
            return false;
        }
        if t1 >= 1.0 {
            return true;
        }
        if tmx < tmy {
            i += si;
            t0 = tmx;
            tmx += tdx;
        } else {
            j += sj;
            t0 = tmy;
            tmy += tdy;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coverage::{CoverageEngine, CoverageOptions};
    use crate::objective::{Bonuses, CoverageLedger};
    use crate::plan::space::cache::ViewCache;
    use crate::world::{
        ActorShape, ActorSpec, BoxFaces, Camera, Drone, DronePose, LatticeSpec, MotionLimits, MotionModel, Pose2,
        StartHeading, TimeGrid, TrajectoryExtend,
    };

    /// A 20 x 10 m flat world, one box actor at (12, 5), one drone at
    /// (4.5, 5.5, 5) looking along +x; with `wall`, a 6 m wall across x = 8.
    fn world(wall: bool) -> World {
        world_with(wall, false)
    }

    /// [`world`], with `mesh`: the wall as a thin set mesh (6 m high, x = 8).
    fn world_with(wall: bool, mesh: bool) -> World {
        let mut h = vec![0.0; 200];
        if wall {
            for j in 0..10 {
                h[8 * 10 + j] = 6.0;
            }
        }
        let map = HeightMap::new(20, 10, 1.0, DVec2::ZERO, h).unwrap();
        let mut b = World::builder(map, TimeGrid { horizon: 2, step: 1.0 });
        if mesh {
            let v = [(-1.0, 0.0), (11.0, 0.0), (11.0, 6.0), (-1.0, 6.0)].map(|(y, z)| DVec3::new(8.0, y, z));
            b.add_mesh(crate::world::SetMesh::new("wall", v.to_vec(), vec![[0, 1, 2], [0, 2, 3]]));
        }
        b.lattice(LatticeSpec {
            headings: 8,
            heading_zero_yaw: 0.0,
            start_heading: StartHeading::Nearest,
            motion: MotionModel::OneCell,
        })
        .actor(ActorSpec {
            name: None,
            shape: ActorShape::Box { length: 0.6, width: 0.8, height: 1.8, faces: BoxFaces::Sides },
            trajectory: vec![Pose2::new(12.0, 5.0, 0.4), Pose2::new(12.5, 5.2, 0.6)],
            extend: TrajectoryExtend::Exact,
            safety_radius: 0.0,
            placements: None,
        })
        .drone(Drone {
            name: String::new(),
            start: DronePose::new(4.5, 5.5, 5.0, 0.0),
            camera: Camera::new(800.0, 640, 480, 1.2),
            limits: MotionLimits::new(1.5, 1.6),
            safety_radius: 0.0,
        })
        .build()
        .unwrap()
    }

    /// (estimated, rendered) marginal gain of the start view, against an
    /// empty ledger and against one that holds the view once already.
    fn gains(w: &World) -> [(f64, f64); 2] {
        let engine = CoverageEngine::new(w, CoverageOptions::default()).unwrap();
        let cache = ViewCache::new(w, &engine);
        let lattice = Lattice::new(w, 0);
        let s = lattice.start();
        let est = Estimates::new(w, 0);
        let mut ledger = CoverageLedger::new(2, w.face_count());
        let mut out = [(0.0, 0.0); 2];
        for o in &mut out {
            let ctx = Context { world: w, cache: &cache, ledger: &ledger, occupancy: None, bonuses: Bonuses::NONE };
            let e = est.gain(ctx.ledger, 0, s.i as usize * w.map().ny() + s.j as usize, s.k as usize);
            *o = (e, ledger.gain(0, &cache.get(0, s).unwrap()));
            ledger.add(0, &cache.get(0, s).unwrap());
        }
        out
    }

    #[test]
    fn the_estimate_sees_set_meshes() {
        let w = world_with(false, true);
        let set = w.set();
        let eye = DVec3::new(4.5, 5.5, 5.0);
        assert!(set.blocks_segment(eye, DVec3::new(12.0, 5.0, 1.0)), "through the wall");
        assert!(!set.blocks_segment(eye, DVec3::new(7.9, 5.0, 1.0)), "short of it");
        assert!(!set.blocks_segment(DVec3::new(4.5, 5.5, 7.0), DVec3::new(12.0, 5.0, 6.5)), "over it");
        assert!(!SetGeometry::default().blocks_segment(eye, DVec3::new(12.0, 5.0, 1.0)));
        // The wall hides the actor from the start as the height-map wall does.
        for (e, _) in gains(&w) {
            assert_eq!(e, 0.0);
        }
        assert!(gains(&world(false))[0].0 > 0.0);
    }

    #[test]
    fn the_estimate_is_the_render_of_an_unoccluded_view() {
        for (e, r) in gains(&world(false)) {
            assert!(r > 0.0, "the drone sees the actor");
            assert!((e - r).abs() <= 0.02 * r, "estimated {e}, rendered {r}");
        }
    }

    #[test]
    fn the_height_map_hides_the_actor_from_the_estimate_too() {
        for (e, r) in gains(&world(true)) {
            assert_eq!((e, r), (0.0, 0.0));
        }
    }

    #[test]
    fn clipping_keeps_the_part_in_the_image() {
        let v = View::new(&Camera::new(100.0, 200, 100, 0.0), &DronePose::new(0.0, 0.0, 10.0, 0.0), 1.0, 0.05, 1e3);
        // A ground triangle under the camera, half of it right of the image.
        let tri = [DVec3::new(0.0, 0.0, 0.0), DVec3::new(0.0, -20.0, 0.0), DVec3::new(5.0, 0.0, 0.0)];
        let cam = tri.map(|p| v.to_camera(p));
        let inside = clipped_pixels(&v, &cam);
        let full = 0.5 * (v.project(cam[1]) - v.project(cam[0])).perp_dot(v.project(cam[2]) - v.project(cam[0])).abs();
        assert!(inside > 0.0 && inside < full, "{inside} of {full}");
        // Wholly inside: the triangle's own area.
        let small =
            [DVec3::new(0.0, 0.0, 0.0), DVec3::new(0.0, -1.0, 0.0), DVec3::new(1.0, 0.0, 0.0)].map(|p| v.to_camera(p));
        let a =
            0.5 * (v.project(small[1]) - v.project(small[0])).perp_dot(v.project(small[2]) - v.project(small[0])).abs();
        assert!((clipped_pixels(&v, &small) - a).abs() < 1e-9);
    }
}
