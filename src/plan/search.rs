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
//! the actor that no height-map cell blocks; the faces' PPA then enter the
//! ledger's marginal gain as rendered ones would. On a view no occluder cuts
//! into, the estimate is the rendered gain to sampling error; occlusion the
//! rays miss and actors hiding each other make it optimistic. Children are
//! not rendered when generated: a child enters the heap with its estimated
//! gain and is rendered when it reaches the top, then goes back with its
//! true gain (lazy evaluation), so the views rendered are the states popped.
//!
//! With `lookahead = 1` and an estimate that never falls below the true
//! gain, the first complete trajectory popped is optimal, but proving it
//! means rendering every alternative whose estimate is higher, and an
//! optimistic estimate makes many. With `lookahead < 1` the search trusts
//! what it has rendered over the estimate: a path's key grows with every
//! step whose rendered gain is at least `lookahead` times what the estimate
//! promised for it, so the search follows the heuristic's plan and renders
//! alternatives only where the views fall that far short. The default
//! `0.8` allows the estimate's usual optimism (10 - 25 % on the bundled
//! bottleneck, where actors walk in file): the plans stay within a few per
//! cent of value iteration's while the search renders one to three views
//! per drone and step.
//! With `gamma = 1` the allowance adds the same constant to every complete
//! estimate and changes nothing.
//!
//! A `budget` bounds the states expanded (for online use): when it runs out
//! the best partial trajectory (the deepest, then the largest key) is
//! completed greedily on the key, one step at a time (on the immediate
//! reward alone without lookahead).

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use super::constraints::FreeSpace;
use super::lattice::{Action, Lattice, State};
use super::single::{Context, SinglePlan, allowed_step, ordered_actions};
use crate::coverage::{DEFAULT_FAR, DEFAULT_NEAR, View};
use crate::error::{Error, Result};
use crate::world::{Actor, HeightMap, World};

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
}

impl SearchParams {
    /// The search as the thesis publishes it (Algorithm 1): discount 0.9, no
    /// lookahead, no budget.
    pub const THESIS: SearchParams = SearchParams { discount: 0.9, allowance: 0.0, budget: None, lookahead: 0.0 };
}

impl Default for SearchParams {
    /// The undiscounted reward (value iteration's objective), no allowance,
    /// no budget, lookahead 0.8.
    fn default() -> Self {
        SearchParams { discount: 1.0, allowance: 0.0, budget: None, lookahead: 0.8 }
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
    if !(params.discount > 0.0 && params.discount <= 1.0) {
        return Err(Error::invalid("search.discount", params.discount, "must be within (0, 1]"));
    }
    if !(params.allowance.is_finite() && params.allowance >= 0.0) {
        return Err(Error::invalid("search.allowance", params.allowance, "must be finite and >= 0"));
    }
    if !(params.lookahead.is_finite() && params.lookahead >= 0.0) {
        return Err(Error::invalid("search.lookahead", params.lookahead, "must be finite and >= 0"));
    }
    let lattice = Lattice::new(ctx.world, d);
    let free = FreeSpace::new(ctx.world, d);
    let actions: Vec<Action> = ordered_actions(&lattice);
    let heuristic =
        if params.lookahead > 0.0 { Some(Heuristic::new(ctx, d, &lattice, &free, &actions, params)?) } else { None };
    Search { ctx, d, lattice: &lattice, free: &free, actions: &actions, params, heuristic: heuristic.as_ref() }.run()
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
    free: &'a FreeSpace,
    actions: &'a [Action],
    params: &'a SearchParams,
    heuristic: Option<&'a Heuristic>,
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

    fn successors(&self, s: State) -> Vec<(State, Action)> {
        let mut next = Vec::new();
        for &a in self.actions {
            if let Some(n) = allowed_step(self.ctx, self.lattice, self.free, s, a) {
                if self.heuristic.is_none_or(|h| h.togo(n) > f64::NEG_INFINITY) {
                    next.push((n, a));
                }
            }
        }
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
            if self.params.budget.is_some_and(|b| expanded > b) {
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

    /// Finishes the best partial trajectory step by step, taking the move
    /// with the largest key: immediate reward plus bonus, plus the
    /// heuristic's estimate of the rest. With a heuristic, children are
    /// rendered in the order of their estimated key until the best rendered
    /// one beats every estimate left.
    fn complete(&self, labels: &HashMap<State, Label>, from: State) -> Result<SinglePlan> {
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
                if cand[b].2 {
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

/// The search's heuristic: for every state the drone can reach (and from
/// which it can finish the horizon), an estimate of its marginal gain that
/// needs no rendering, and the best discounted key the rest of the horizon
/// can add on those estimates (one backward pass of value iteration).
struct Heuristic {
    slots: usize,
    ny: usize,
    headings: usize,
    /// Per step: dense slot -> position in the layer (`u32::MAX`: unreachable).
    index: Vec<Vec<u32>>,
    /// Per step and position: the estimated marginal gain.
    estimate: Vec<Vec<f64>>,
    /// Per step and position: the best key the rest adds (`-inf`: the
    /// horizon cannot be finished from there).
    togo: Vec<Vec<f64>>,
}

impl Heuristic {
    fn new(
        ctx: &Context,
        d: usize,
        lattice: &Lattice,
        free: &FreeSpace,
        actions: &[Action],
        params: &SearchParams,
    ) -> Result<Heuristic> {
        let world = ctx.world;
        let horizon = world.time().horizon;
        let m = world.map();
        let headings = world.lattice().headings as usize;
        let slots = m.nx() * m.ny() * headings;
        let ny = m.ny();
        let slot = |s: &State| (s.i as usize * ny + s.j as usize) * headings + s.k as usize;

        // Forward: the reachable layers, each state's moves kept for the
        // backward pass. Other drones are left out (a relaxation: the
        // estimate stays optimistic, the search itself avoids them).
        let start = lattice.start();
        let mut layers: Vec<Vec<State>> = vec![vec![start]];
        let mut index: Vec<Vec<u32>> = Vec::with_capacity(horizon);
        // Per step t < horizon - 1: CSR offsets per state, then (child position, action).
        let mut offsets: Vec<Vec<u32>> = Vec::with_capacity(horizon);
        let mut edges: Vec<Vec<(u32, u8)>> = Vec::with_capacity(horizon);
        let mut first = vec![u32::MAX; slots];
        first[slot(&start)] = 0;
        index.push(first);
        for t in 1..horizon {
            let mut idx = vec![u32::MAX; slots];
            let mut layer = Vec::new();
            let mut off = Vec::with_capacity(layers[t - 1].len() + 1);
            let mut e = Vec::new();
            for &s in &layers[t - 1] {
                off.push(e.len() as u32);
                for (ai, &a) in actions.iter().enumerate() {
                    let Some(n) = lattice.apply(s, a).filter(|n| free.allows(*n)) else { continue };
                    let k = slot(&n);
                    if idx[k] == u32::MAX {
                        idx[k] = layer.len() as u32;
                        layer.push(n);
                    }
                    e.push((idx[k], ai as u8));
                }
            }
            off.push(e.len() as u32);
            layers.push(layer);
            index.push(idx);
            offsets.push(off);
            edges.push(e);
        }

        // Estimated gains, layer by layer.
        let est = Estimator::new(world, d);
        let estimate: Vec<Vec<f64>> = layers
            .iter()
            .enumerate()
            .map(|(t, layer)| {
                let vis = est.visibility(lattice, t, layer);
                layer.par_iter().map(|&s| est.gain(ctx, lattice, &vis, s)).collect()
            })
            .collect();

        // Backward: the best rest of the horizon.
        let bonus: Vec<f64> = actions.iter().map(|&a| ctx.bonuses.of(a) - params.allowance).collect();
        let mut togo: Vec<Vec<f64>> = vec![Vec::new(); horizon];
        togo[horizon - 1] = vec![0.0; layers[horizon - 1].len()];
        for t in (0..horizon - 1).rev() {
            let w = params.discount.powi(t as i32 + 1);
            let (next_togo, next_est) = (&togo[t + 1], &estimate[t + 1]);
            let (off, e) = (&offsets[t], &edges[t]);
            togo[t] = (0..layers[t].len())
                .map(|p| {
                    e[off[p] as usize..off[p + 1] as usize]
                        .iter()
                        .map(|&(k, ai)| w * (next_est[k as usize] + bonus[ai as usize]) + next_togo[k as usize])
                        .fold(f64::NEG_INFINITY, f64::max)
                })
                .collect();
        }
        if togo[0][0] == f64::NEG_INFINITY {
            return Err(Error::infeasible(format!("drones[{d}]"), "no feasible trajectory over the whole horizon"));
        }
        Ok(Heuristic { slots, ny, headings, index, estimate, togo })
    }

    fn position(&self, s: State) -> Option<(usize, usize)> {
        let k = (s.i as usize * self.ny + s.j as usize) * self.headings + s.k as usize;
        let t = s.t as usize;
        if t >= self.index.len() || k >= self.slots {
            return None;
        }
        let p = self.index[t][k];
        (p != u32::MAX).then_some((t, p as usize))
    }

    /// The estimated marginal gain of `s` (0 where unreachable).
    fn estimate(&self, s: State) -> f64 {
        self.position(s).map_or(0.0, |(t, p)| self.estimate[t][p])
    }

    /// The best key the rest of the horizon adds from `s` on the estimates.
    fn togo(&self, s: State) -> f64 {
        self.position(s).map_or(f64::NEG_INFINITY, |(t, p)| self.togo[t][p])
    }
}

/// One actor at one step, as the estimate sees it.
struct ActorAt {
    /// Bounding sphere of its triangles.
    centre: DVec3,
    radius: f64,
    /// Vertical axis base and height, for the visibility rays.
    base: DVec2,
    height: f64,
    /// Its distinct vertices in the world.
    vertices: Vec<DVec3>,
    /// (global face index, area, triangles as vertex indices).
    faces: Vec<(usize, f64, Vec<[u32; 3]>)>,
}

/// Estimates a view's marginal gain without rendering it.
struct Estimator<'w> {
    world: &'w World,
    /// Per step, per actor.
    actors: Vec<Vec<ActorAt>>,
    /// See [`Estimator::new`].
    planes: [DVec3; 4],
    /// The camera's view at each heading (the eye to be placed).
    headings: Vec<View>,
}

/// Rays per actor for the visibility fraction: points on its axis and
/// beside it, as (lateral offset in bounding radii, height fraction).
const RAYS: [(f64, f64); 4] = [(0.0, 0.25), (0.0, 0.8), (-0.6, 0.5), (0.6, 0.5)];

impl<'w> Estimator<'w> {
    fn new(world: &'w World, drone: usize) -> Estimator<'w> {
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
                                    a.faces()[f].area(),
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
                            vertices,
                            faces,
                        }
                    })
                    .collect()
            })
            .collect();
        // The camera's side planes through the eye (inward unit normals,
        // camera frame): the same at every pose.
        let cam = &world.drones()[drone].camera;
        let (f, w, h) = (cam.focal_px, cam.width as f64, cam.height as f64);
        let (px, py) = (cam.principal_point.x, cam.principal_point.y);
        let planes =
            [DVec3::new(f, 0.0, px), DVec3::new(-f, 0.0, w - px), DVec3::new(0.0, f, py), DVec3::new(0.0, -f, h - py)]
                .map(|n| n.normalize());
        let lattice = Lattice::new(world, drone);
        let headings = (0..world.lattice().headings as u16)
            .map(|k| View::new(cam, &lattice.pose(State { i: 0, j: 0, k, t: 0 }), 1.0, DEFAULT_NEAR, DEFAULT_FAR))
            .collect();
        Estimator { world, actors, planes, headings }
    }

    /// The visible fraction of every actor at step `t` from every cell of
    /// `layer`, by cell.
    fn visibility(&self, lattice: &Lattice, t: usize, layer: &[State]) -> HashMap<(u16, u16), Vec<f64>> {
        let mut cells: Vec<(u16, u16)> = layer.iter().map(|s| (s.i, s.j)).collect();
        cells.sort_unstable();
        cells.dedup();
        let map = self.world.map();
        let actors = &self.actors[t];
        cells
            .par_iter()
            .map(|&(i, j)| {
                let eye = self.view(lattice, State { i, j, k: 0, t: t as u32 }).eye;
                let views: Vec<View> = self.headings.iter().map(|v| View { eye, ..*v }).collect();
                let fractions = actors
                    .iter()
                    .map(|a| {
                        // Only actors some heading can see need their rays.
                        if !views.iter().any(|v| self.sphere_in_view(v, a.centre, a.radius)) {
                            return 0.0;
                        }
                        let along = (a.base - eye.truncate()).normalize_or_zero();
                        let side = DVec2::new(-along.y, along.x) * a.radius;
                        let seen = RAYS
                            .iter()
                            .filter(|&&(l, h)| {
                                let p = a.base + side * l;
                                unblocked(map, eye, DVec3::new(p.x, p.y, h * a.height))
                            })
                            .count();
                        seen as f64 / RAYS.len() as f64
                    })
                    .collect();
                ((i, j), fractions)
            })
            .collect()
    }

    /// The estimated marginal gain of state `s`: the projected, clipped
    /// area of every front face in full-resolution pixels, times its actor's
    /// visible fraction, over the face's area, into the ledger's gain.
    fn gain(&self, ctx: &Context, lattice: &Lattice, vis: &HashMap<(u16, u16), Vec<f64>>, s: State) -> f64 {
        let t = s.t as usize;
        let view = self.view(lattice, s);
        let (w, h) = (view.width as f64, view.height as f64);
        let fractions = &vis[&(s.i, s.j)];
        let mut cam: Vec<DVec3> = Vec::new();
        let mut image: Vec<Option<DVec2>> = Vec::new();
        let mut g = 0.0;
        for (a, actor) in self.actors[t].iter().enumerate() {
            let v = fractions[a];
            if v <= 0.0 || !self.sphere_in_view(&view, actor.centre, actor.radius) {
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
                        _ => clipped_pixels(&view, &c),
                    };
                }
                if px > 0.0 && *area > 0.0 {
                    let l = ctx.ledger.ppa(t, *face);
                    g += (l + v * px / area).sqrt() - l.sqrt();
                }
            }
        }
        g
    }

    /// The full-resolution view of state `s`.
    fn view(&self, lattice: &Lattice, s: State) -> View {
        let p = lattice.pose(s);
        View { eye: DVec3::new(p.x, p.y, p.z), ..self.headings[s.k as usize] }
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
    use crate::plan::ViewCache;
    use crate::world::{
        ActorShape, ActorSpec, BoxFaces, Camera, Drone, DronePose, Lattice as LatticeSpec, MotionLimits, MotionModel,
        Pose2, StartHeading, TimeGrid, TrajectoryExtend,
    };

    /// A 20 x 10 m flat world, one box actor at (12, 5), one drone at
    /// (4.5, 5.5, 5) looking along +x; with `wall`, a 6 m wall across x = 8.
    fn world(wall: bool) -> World {
        let mut h = vec![0.0; 200];
        if wall {
            for j in 0..10 {
                h[8 * 10 + j] = 6.0;
            }
        }
        let map = HeightMap::new(20, 10, 1.0, DVec2::ZERO, h).unwrap();
        World::builder(map, TimeGrid { horizon: 2, step: 1.0 })
            .lattice(LatticeSpec {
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
            })
            .drone(Drone {
                name: String::new(),
                start: DronePose::new(4.5, 5.5, 5.0, 0.0),
                camera: Camera::new(800.0, 640, 480, 1.2),
                limits: MotionLimits { max_speed: 1.5, max_yaw_rate: 1.6 },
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
        let est = Estimator::new(w, 0);
        let vis = est.visibility(&lattice, 0, &[s]);
        let mut ledger = CoverageLedger::new(2, w.face_count());
        let mut out = [(0.0, 0.0); 2];
        for o in &mut out {
            let ctx = Context { world: w, cache: &cache, ledger: &ledger, occupancy: None, bonuses: Bonuses::NONE };
            *o = (est.gain(&ctx, &lattice, &vis, s), ledger.gain(0, &cache.get(0, s).unwrap()));
            ledger.add(0, &cache.get(0, s).unwrap());
        }
        out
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
