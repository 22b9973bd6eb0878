//! The drone lattice (thesis eq. 3.1): states (cell i, cell j, heading k, t),
//! on the dynamic lattice with the drone's velocity too, the action set each
//! drone's motion model allows (per velocity on the dynamic lattice, see
//! [`super::primitive`]), and the states reachable from a drone's start
//! without entering an obstacle.

use std::collections::HashSet;
use std::f64::consts::TAU;

use glam::DVec2;

use super::primitive::{LIMIT_SLACK, Segment};
use crate::world::{DronePose, MotionModel, World};

/// A lattice state. Indices are small: maps up to 16384 cells a side,
/// 3600 headings and 100000 steps fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct State {
    /// Cell index along x.
    pub i: u16,
    /// Cell index along y.
    pub j: u16,
    /// Heading index.
    pub k: u16,
    /// Time step.
    pub t: u32,
    /// Velocity along x in the drone's velocity units
    /// ([`Lattice::velocity_unit`]); 0 off the dynamic lattice.
    pub vi: i8,
    /// Velocity along y, likewise.
    pub vj: i8,
}

impl State {
    /// A state at rest (every state of the `limits` and `one_cell` lattices).
    pub const fn at(i: u16, j: u16, k: u16, t: u32) -> State {
        State { i, j, k, t, vi: 0, vj: 0 }
    }

    /// The state as its view sees it: the velocity does not change what the
    /// camera sees, so views are keyed, cached and estimated without it.
    pub const fn view(self) -> State {
        State { vi: 0, vj: 0, ..self }
    }
}

/// One step's move: cells along x and y, heading steps and, on the dynamic
/// lattice, the velocity it ends with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct Action {
    /// Cells along x.
    pub di: i32,
    /// Cells along y.
    pub dj: i32,
    /// Heading steps (counter-clockwise positive).
    pub dk: i32,
    /// The velocity along x at the end of the step, in velocity units (0
    /// off the dynamic lattice).
    pub vi: i8,
    /// The velocity along y at the end of the step.
    pub vj: i8,
}

impl Action {
    /// Staying put.
    pub const STAY: Action = Action { di: 0, dj: 0, dk: 0, vi: 0, vj: 0 };

    /// A move that ends at rest.
    pub const fn hop(di: i32, dj: i32, dk: i32) -> Action {
        Action { di, dj, dk, vi: 0, vj: 0 }
    }

    /// Whether the drone neither moves nor turns.
    pub fn is_stationary(&self) -> bool {
        *self == Action::STAY
    }
}

/// What the objective's stationarity bonus sees of an action.
impl From<Action> for crate::objective::Move {
    fn from(a: Action) -> crate::objective::Move {
        crate::objective::Move { di: a.di, dj: a.dj, dk: a.dk }
    }
}

/// Where drone `drone` is in state `s`: the cell centre at the drone's
/// altitude ([`Lattice::pose`] without the heading), without building the
/// drone's lattice (conflict checks ask it for every state of every plan).
pub fn state_position(world: &World, drone: usize, s: State) -> glam::DVec3 {
    let c = world.map().cell_center(s.i as usize, s.j as usize);
    glam::DVec3::new(c.x, c.y, world.drones()[drone].start.z)
}

/// The velocity of drone `drone` in state `s`, m/s: zero off the dynamic
/// lattice; like [`state_position`], without building the drone's lattice
/// (the conflict rule asks it for every state of every plan).
pub fn state_velocity(world: &World, drone: usize, s: State) -> DVec2 {
    if world.lattice().motion != MotionModel::Dynamic {
        return DVec2::ZERO;
    }
    let per = velocity_unit(world, drone) * world.map().cell_size() / world.time().step;
    DVec2::new(s.vi as f64, s.vj as f64) * per
}

/// Rounding slack when comparing reach with cell distances, so that a limit
/// of exactly one cell per step allows one cell.
const REACH_SLACK: f64 = 1e-9;

/// What one step of a drone may do under [`MotionModel::Limits`]: the
/// lattice and the memory estimate (`crate::plan::memory`) both size the action
/// set from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StepReach {
    /// The longest move in cells (a move's length may not exceed it).
    pub reach: f64,
    /// The most heading steps either way.
    pub turn: i32,
    /// The longest move along x and along y, in cells: no move leaves the
    /// map, so none longer than it is listed (a long step over a fine map
    /// would otherwise list billions).
    pub ri: i32,
    pub rj: i32,
}

impl StepReach {
    /// The heading changes of one step, `k0..=k1`: turning half the
    /// headings either way reaches every heading, and then each change is
    /// listed once.
    pub fn heading_changes(&self, headings: u32) -> (i32, i32) {
        let h = headings as i32;
        if 2 * self.turn >= h { (-(h - 1) / 2, h / 2) } else { (-self.turn, self.turn) }
    }
}

/// [`StepReach`] of drone `d` of `world`.
pub(crate) fn step_reach(world: &World, d: usize) -> StepReach {
    let (l, drone, step) = (world.lattice(), &world.drones()[d], world.time().step);
    let reach = drone.limits.max_speed * step / world.map().cell_size() + REACH_SLACK;
    let turn = (drone.limits.max_yaw_rate * step / (TAU / l.headings as f64) + REACH_SLACK).floor() as i32;
    let r = reach.floor().min(i32::MAX as f64) as i32;
    let m = world.map();
    StepReach { reach, turn, ri: r.min(m.nx() as i32 - 1), rj: r.min(m.ny() as i32 - 1) }
}

/// Velocity grid points per cell per step on the dynamic lattice: half a
/// cell per step, fine enough that a drone can start from rest (to one cell
/// at one cell per step takes 3 cells/step^2) and hold a diagonal at full
/// speed.
pub const VELOCITY_DIVISIONS: f64 = 2.0;

/// The most velocity grid points either way along an axis: a drone that
/// crosses many cells a step gets a coarser grid instead of a larger state
/// space.
pub const MAX_VELOCITY_LEVELS: i32 = 4;

/// The dynamic lattice's tables for one drone.
#[derive(Debug, Clone)]
struct Dynamics {
    /// Cells per step of one velocity unit.
    unit: f64,
    /// Velocity units either way along an axis.
    levels: i32,
    /// `(vi + levels) * side + (vj + levels)` to the velocity's index in
    /// `from` (`u32::MAX`: not a velocity of the grid).
    index: Vec<u32>,
    /// Per velocity, the actions it allows, in tie order: by position
    /// primitive (`moves`), then by turn (`turns`), so standing still comes
    /// first.
    from: Vec<Vec<Action>>,
    /// Per velocity, its position primitives (heading change 0): standing
    /// still first, then sorted.
    moves: Vec<Vec<Action>>,
    /// The heading changes, 0 first, then -1, +1, -2, ...
    turns: Vec<i32>,
    /// Every action of every velocity, sorted ([`Lattice::actions`]).
    actions: Vec<Action>,
}

/// What [`dynamics_of`] reads: the drone's limits, the step, the cell size,
/// the map's larger side and the headings (bit patterns).
type DynamicsKey = [u64; 8];

/// The dynamic lattice's tables of drone `d`, built once per distinct
/// [`DynamicsKey`] of the world and its clones ([`World::derived`]: a live
/// shoot makes lattices on every tick's window, and the tables take longer
/// to build than a tick's search on small maps).
fn shared_dynamics(world: &World, d: usize) -> std::sync::Arc<Dynamics> {
    let (lim, m) = (world.drones()[d].limits, world.map());
    let key: DynamicsKey = [
        lim.max_speed.to_bits(),
        lim.max_yaw_rate.to_bits(),
        lim.max_acceleration.to_bits(),
        lim.max_yaw_acceleration.to_bits(),
        world.time().step.to_bits(),
        m.cell_size().to_bits(),
        m.nx().max(m.ny()) as u64,
        world.lattice().headings as u64,
    ];
    world.derived().get(key, || dynamics_of(world, d))
}

impl Dynamics {
    fn side(&self) -> usize {
        (2 * self.levels + 1) as usize
    }

    fn velocity_index(&self, vi: i8, vj: i8) -> Option<usize> {
        let (l, side) = (self.levels, self.side());
        let (a, b) = (vi as i32 + l, vj as i32 + l);
        if a < 0 || b < 0 || a >= side as i32 || b >= side as i32 {
            return None;
        }
        let k = self.index[a as usize * side + b as usize];
        (k != u32::MAX).then_some(k as usize)
    }

    /// The grid velocity nearest to `v` (velocity units; ties to the
    /// first in (vi, vj) order, so the choice is deterministic).
    fn nearest(&self, v: DVec2) -> (i8, i8) {
        let l = self.levels;
        let mut best = ((0, 0), f64::INFINITY);
        for a in -l..=l {
            for b in -l..=l {
                let d = (a as f64 - v.x).powi(2) + (b as f64 - v.y).powi(2);
                if self.velocity_index(a as i8, b as i8).is_some() && d < best.1 {
                    best = ((a as i8, b as i8), d);
                }
            }
        }
        best.0
    }
}

/// The lattice of one drone: its action set and altitude on a world.
#[derive(Debug, Clone)]
pub struct Lattice<'w> {
    world: &'w World,
    drone: usize,
    /// The hop lattices' actions (empty on the dynamic lattice, whose
    /// shared tables hold them).
    actions: Vec<Action>,
    /// `actions` in tie order (standing still first, then sorted).
    ordered: Vec<Action>,
    dynamics: Option<std::sync::Arc<Dynamics>>,
}

impl<'w> Lattice<'w> {
    /// The lattice of drone `drone` of `world`.
    pub fn new(world: &'w World, drone: usize) -> Lattice<'w> {
        let l = world.lattice();
        let mut actions = Vec::new();
        let dynamics = None;
        match l.motion {
            MotionModel::OneCell => {
                for di in -1..=1 {
                    for dj in -1..=1 {
                        for dk in -1..=1 {
                            actions.push(Action::hop(di, dj, dk));
                        }
                    }
                }
            }
            MotionModel::Limits => {
                let sr = step_reach(world, drone);
                let (k0, k1) = sr.heading_changes(l.headings);
                let StepReach { reach, ri, rj, .. } = sr;
                for di in -ri..=ri {
                    for dj in -rj..=rj {
                        if ((di * di + dj * dj) as f64).sqrt() <= reach {
                            for dk in k0..=k1 {
                                actions.push(Action::hop(di, dj, dk));
                            }
                        }
                    }
                }
            }
            MotionModel::Dynamic => {
                let d = shared_dynamics(world, drone);
                // The shared tables hold the actions: nothing to copy.
                return Lattice { world, drone, actions: Vec::new(), ordered: Vec::new(), dynamics: Some(d) };
            }
        }
        actions.sort();
        actions.dedup();
        let mut ordered = actions.clone();
        ordered.sort_by_key(|x| (!x.is_stationary(), *x));
        Lattice { world, drone, actions, ordered, dynamics }
    }

    /// Every action the lattice has (on the dynamic lattice, those of every
    /// velocity: [`Lattice::actions_at`] gives a state's own), always
    /// including [`Action::STAY`].
    pub fn actions(&self) -> &[Action] {
        match &self.dynamics {
            Some(d) => &d.actions,
            None => &self.actions,
        }
    }

    /// The actions offered at `s`, in tie order (standing still first
    /// where it is one, then sorted): on the dynamic lattice the primitives
    /// from `s`'s velocity, elsewhere all of them. Empty for a velocity
    /// off the grid.
    pub fn actions_at(&self, s: State) -> &[Action] {
        match &self.dynamics {
            Some(d) => d.velocity_index(s.vi, s.vj).map_or(&[][..], |k| &d.from[k]),
            None => &self.ordered,
        }
    }

    /// On the dynamic lattice, `s`'s position primitives (heading change 0,
    /// in tie order) and the heading changes each may be combined with (0
    /// first): [`Lattice::actions_at`] is their product, primitive-major.
    /// A primitive's path, and so its clearance, does not depend on the
    /// heading, which is what value iteration's hot loop uses.
    pub(crate) fn moves_at(&self, s: State) -> Option<(&[Action], &[i32])> {
        let d = self.dynamics.as_ref()?;
        Some((d.velocity_index(s.vi, s.vj).map_or(&[][..], |k| &d.moves[k]), &d.turns))
    }

    /// Whether this is the dynamic lattice (velocity in the state).
    pub fn is_dynamic(&self) -> bool {
        self.dynamics.is_some()
    }

    /// Cells per step of one velocity unit of [`State::vi`] (0 off the
    /// dynamic lattice).
    pub fn velocity_unit(&self) -> f64 {
        self.dynamics.as_ref().map_or(0.0, |d| d.unit)
    }

    /// The number of velocities a state can have (1 off the dynamic lattice).
    pub fn velocities(&self) -> usize {
        self.dynamics.as_ref().map_or(1, |d| d.from.len())
    }

    /// The dense index of `s`'s velocity, `0..velocities()` (0 off the
    /// dynamic lattice, or for a velocity off the grid).
    pub fn velocity_slot(&self, s: State) -> usize {
        self.dynamics.as_ref().and_then(|d| d.velocity_index(s.vi, s.vj)).unwrap_or(0)
    }

    /// The velocity of `s` in m/s ([`state_velocity`]).
    pub fn velocity(&self, s: State) -> DVec2 {
        state_velocity(self.world, self.drone, s)
    }

    /// The flight from `s` to `n` (consecutive states): the primitive on the
    /// dynamic lattice; elsewhere the same formula between the two states
    /// at rest, which is the straight move at the end of a step's hop
    /// (the lattice's abstraction, not a flight; `flight::smooth` flies
    /// those plans).
    pub fn segment(&self, s: State, n: State) -> Segment {
        let (p0, p1) = (self.position(s), self.position(n));
        let l = self.world.lattice();
        Segment::new(
            p0.truncate(),
            self.velocity(s),
            p1.truncate(),
            self.velocity(n),
            l.yaw_of(s.k as u32),
            l.yaw_of(n.k as u32),
            p0.z,
            self.step(),
        )
    }

    /// The drone this lattice is of.
    pub fn drone(&self) -> usize {
        self.drone
    }

    /// The step's duration, seconds.
    pub fn step(&self) -> f64 {
        self.world.time().step
    }

    /// The drone's start state: at rest, but on the dynamic lattice at the
    /// grid velocity nearest to the world's [`World::start_velocity`] (a
    /// live shoot's window), as its position is the nearest cell centre.
    pub fn start(&self) -> State {
        let (i, j, k) = self.world.start_state(self.drone);
        let at = State::at(i as u16, j as u16, k as u16, 0);
        match &self.dynamics {
            Some(d) => {
                let per = d.unit * self.world.map().cell_size() / self.step();
                let (vi, vj) = d.nearest(self.world.start_velocity(self.drone) / per);
                State { vi, vj, ..at }
            }
            None => at,
        }
    }

    /// Whether cell `(i, j)` blocks the drone (its top reaches the altitude).
    pub fn blocked(&self, i: usize, j: usize) -> bool {
        self.world.map().is_obstacle(i, j, self.world.drones()[self.drone].start.z)
    }

    /// The successor of `s` under `a`, if `a` is one of `s`'s actions
    /// ([`Lattice::actions_at`]) and the successor stays on the map and in
    /// free cells and before the horizon.
    pub fn apply(&self, s: State, a: Action) -> Option<State> {
        if self.dynamics.is_some() && !self.actions_at(s).contains(&a) {
            return None;
        }
        self.successor(s, a)
    }

    /// [`Lattice::apply`] for an action taken from [`Lattice::actions_at`]`(s)`
    /// (the planners' hot loops, which need not look it up again).
    #[inline]
    pub(crate) fn successor(&self, s: State, a: Action) -> Option<State> {
        let m = self.world.map();
        let i = s.i as i64 + a.di as i64;
        let j = s.j as i64 + a.dj as i64;
        if s.t as usize + 1 >= self.world.time().horizon || i < 0 || j < 0 || i >= m.nx() as i64 || j >= m.ny() as i64 {
            return None;
        }
        if self.blocked(i as usize, j as usize) {
            return None;
        }
        let h = self.world.lattice().headings as i64;
        let k = (s.k as i64 + a.dk as i64).rem_euclid(h);
        Some(State { i: i as u16, j: j as u16, k: k as u16, t: s.t + 1, vi: a.vi, vj: a.vj })
    }

    /// The dense slot of a state in per-layer arrays: its cell, heading and
    /// velocity, `0..slots()`.
    #[inline]
    pub(crate) fn slot(&self, s: &State) -> usize {
        let (ny, headings) = (self.world.map().ny(), self.world.lattice().headings as usize);
        ((s.i as usize * ny + s.j as usize) * headings + s.k as usize) * self.velocities() + self.velocity_slot(*s)
    }

    /// The number of dense slots per layer.
    pub(crate) fn slots(&self) -> usize {
        let m = self.world.map();
        m.nx() * m.ny() * self.world.lattice().headings as usize * self.velocities()
    }

    /// The position of a state: cell centre at the drone's altitude.
    pub fn position(&self, s: State) -> glam::DVec3 {
        state_position(self.world, self.drone, s)
    }

    /// The world pose of a state: cell centre, lattice yaw, the drone's altitude.
    pub fn pose(&self, s: State) -> DronePose {
        let p = self.position(s);
        DronePose::new(p.x, p.y, p.z, self.world.lattice().yaw_of(s.k as u32))
    }

    /// Every state reachable from the start, layer by layer (`[t]` holds the
    /// states at step t, sorted).
    pub fn reachable(&self) -> Vec<Vec<State>> {
        let horizon = self.world.time().horizon;
        let mut layers = vec![vec![self.start()]];
        for _ in 1..horizon {
            let mut next: HashSet<State> = HashSet::new();
            for &s in layers.last().expect("non-empty") {
                for &a in self.actions_at(s) {
                    if let Some(n) = self.successor(s, a) {
                        next.insert(n);
                    }
                }
            }
            let mut next: Vec<State> = next.into_iter().collect();
            next.sort();
            layers.push(next);
        }
        layers
    }
}

/// Every distinct view the drones of `world` can take: the reachable states
/// of each drone with its own camera, deduplicated where two drones share a
/// camera, altitude and state (a view cache keyed by camera and state renders
/// exactly these). In drone order, then state order.
pub fn distinct_views(world: &World) -> Vec<crate::coverage::Query> {
    let mut seen = HashSet::new();
    let mut out = Vec::new();
    for d in 0..world.drones().len() {
        let lattice = Lattice::new(world, d);
        let camera = world.drones()[d].camera;
        let key = camera_key(&camera, world.drones()[d].start.z);
        for layer in lattice.reachable() {
            for s in layer {
                let s = s.view();
                if seen.insert((key, s)) {
                    out.push(crate::coverage::Query { camera, pose: lattice.pose(s), t: s.t as usize });
                }
            }
        }
    }
    out
}

/// The dynamic lattice's velocity grid for one drone, in cells and steps.
pub(crate) struct VelocityGrid {
    /// The speed limit, cells per step.
    pub reach: f64,
    /// Cells per step of one velocity unit.
    pub unit: f64,
    /// Units either way along an axis.
    pub levels: i32,
    /// The grid's velocities (in units) within the speed limit.
    pub velocities: Vec<(i32, i32)>,
}

/// Drone `d`'s speed limit in cells per step.
fn speed_reach(world: &World, d: usize) -> f64 {
    world.drones()[d].limits.max_speed * world.time().step / world.map().cell_size()
}

/// Cells per step of one velocity unit of drone `d` on the dynamic lattice.
fn velocity_unit(world: &World, d: usize) -> f64 {
    (1.0 / VELOCITY_DIVISIONS).max(speed_reach(world, d) / MAX_VELOCITY_LEVELS as f64)
}

/// [`VelocityGrid`] of drone `d` (the memory estimate sizes the dynamic
/// lattice from it without building the primitives).
pub(crate) fn velocity_grid(world: &World, d: usize) -> VelocityGrid {
    let reach = speed_reach(world, d);
    let unit = velocity_unit(world, d);
    let within = |x: f64, max: f64| x <= max * (1.0 + LIMIT_SLACK) + LIMIT_SLACK;
    let levels = if unit > 0.0 { ((reach / unit) * (1.0 + LIMIT_SLACK)).floor() as i32 } else { 0 };
    let levels = levels.clamp(0, MAX_VELOCITY_LEVELS);
    let mut velocities = Vec::new();
    for a in -levels..=levels {
        for b in -levels..=levels {
            if within((a as f64).hypot(b as f64) * unit, reach) {
                velocities.push((a, b));
            }
        }
    }
    VelocityGrid { reach, unit, levels, velocities }
}

/// The most heading steps a rest-to-rest turn of drone `d` makes in one
/// step within its yaw rate and yaw acceleration.
pub(crate) fn dynamic_turn(world: &World, d: usize) -> i32 {
    let (lim, step, l) = (world.drones()[d].limits, world.time().step, world.lattice());
    let dpsi = TAU / l.headings as f64;
    let within = |x: f64, max: f64| x <= max * (1.0 + LIMIT_SLACK) + LIMIT_SLACK;
    (0..=l.headings as i32 / 2)
        .take_while(|&k| {
            let turn = k as f64 * dpsi;
            within(2.0 * turn / step, lim.max_yaw_rate) && within(4.0 * turn / (step * step), lim.max_yaw_acceleration)
        })
        .last()
        .unwrap_or(0)
}

/// The dynamic lattice's velocity grid and primitives for drone `d`: per
/// grid velocity, every (cell offset, end velocity) the two-phase
/// primitive flies within the speed and acceleration limits, times every
/// heading change a rest-to-rest turn makes within the yaw limits.
fn dynamics_of(world: &World, d: usize) -> Dynamics {
    let (drone, step, cell) = (&world.drones()[d], world.time().step, world.map().cell_size());
    let lim = drone.limits;
    let VelocityGrid { reach, unit, levels, velocities } = velocity_grid(world, d);
    let side = (2 * levels + 1) as usize;
    let mut index = vec![u32::MAX; side * side];
    for (k, &(a, b)) in velocities.iter().enumerate() {
        index[(a + levels) as usize * side + (b + levels) as usize] = k as u32;
    }
    let l = world.lattice();
    let (k0, k1) = StepReach { reach, turn: dynamic_turn(world, d), ri: 0, rj: 0 }.heading_changes(l.headings);
    let m = world.map();
    let r = (reach.ceil() as i32).min(m.nx().max(m.ny()) as i32 - 1).max(0);
    // Speed and acceleration in cells per step (squared), as the primitive
    // checks them (the altitude is constant, so both are horizontal).
    let limits = crate::world::MotionLimits {
        max_speed: reach,
        max_acceleration: lim.max_acceleration * step * step / cell,
        ..crate::world::MotionLimits::new(0.0, 0.0)
    };
    // 0 first, then -1, +1, ...: standing still is the first action.
    let mut turns: Vec<i32> = (k0..=k1).collect();
    turns.sort_by_key(|&k| (k.abs(), k));
    let moves: Vec<Vec<Action>> = velocities
        .iter()
        .map(|&(a, b)| {
            let v0 = DVec2::new(a as f64, b as f64) * unit;
            let mut out = Vec::new();
            for di in -r..=r {
                for dj in -r..=r {
                    let dp = DVec2::new(di as f64, dj as f64);
                    for &(c, e) in &velocities {
                        let v1 = DVec2::new(c as f64, e as f64) * unit;
                        if Segment::new(DVec2::ZERO, v0, dp, v1, 0.0, 0.0, 0.0, 1.0).within(&limits) {
                            out.push(Action { di, dj, dk: 0, vi: c as i8, vj: e as i8 });
                        }
                    }
                }
            }
            out.sort_by_key(|x| (!x.is_stationary(), *x));
            out
        })
        .collect();
    let from: Vec<Vec<Action>> = moves
        .iter()
        .map(|m| m.iter().flat_map(|&a| turns.iter().map(move |&dk| Action { dk, ..a })).collect())
        .collect();
    let mut actions: Vec<Action> = from.iter().flatten().copied().collect();
    actions.sort();
    actions.dedup();
    Dynamics { unit, levels, index, from, moves, turns, actions }
}

/// Bit pattern of everything that makes a drone's view of a state: camera
/// intrinsics, tilt and altitude.
pub(crate) fn camera_key(c: &crate::world::Camera, z: f64) -> [u64; 7] {
    [
        c.focal_px.to_bits(),
        c.width as u64 | (c.height as u64) << 32,
        c.principal_point.x.to_bits(),
        c.principal_point.y.to_bits(),
        c.tilt.to_bits(),
        z.to_bits(),
        0,
    ]
}
