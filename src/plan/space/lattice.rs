//! The drone lattice (thesis eq. 3.1): states (cell i, cell j, heading k, t),
//! the action set each drone's motion model allows, and the states reachable
//! from a drone's start without entering an obstacle.

use std::collections::HashSet;
use std::f64::consts::TAU;

use crate::world::{DronePose, MotionModel, World};

/// A lattice state. Indices are small: maps up to 16384 cells a side,
/// 3600 headings and 100000 steps fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct State {
    /// Cell index along x.
    pub i: u16,
    /// Cell index along y.
    pub j: u16,
    /// Heading index.
    pub k: u16,
    /// Time step.
    pub t: u32,
}

/// One step's move: cells along x and y, heading steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Action {
    /// Cells along x.
    pub di: i32,
    /// Cells along y.
    pub dj: i32,
    /// Heading steps (counter-clockwise positive).
    pub dk: i32,
}

impl Action {
    /// Staying put.
    pub const STAY: Action = Action { di: 0, dj: 0, dk: 0 };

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

/// The lattice of one drone: its action set and altitude on a world.
#[derive(Debug, Clone)]
pub struct Lattice<'w> {
    world: &'w World,
    drone: usize,
    actions: Vec<Action>,
}

impl<'w> Lattice<'w> {
    /// The lattice of drone `drone` of `world`.
    pub fn new(world: &'w World, drone: usize) -> Lattice<'w> {
        let l = world.lattice();
        let mut actions = Vec::new();
        match l.motion {
            MotionModel::OneCell => {
                for di in -1..=1 {
                    for dj in -1..=1 {
                        for dk in -1..=1 {
                            actions.push(Action { di, dj, dk });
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
                                actions.push(Action { di, dj, dk });
                            }
                        }
                    }
                }
            }
        }
        actions.sort();
        actions.dedup();
        Lattice { world, drone, actions }
    }

    /// The actions offered at every state (always including [`Action::STAY`]).
    pub fn actions(&self) -> &[Action] {
        &self.actions
    }

    /// The drone's start state.
    pub fn start(&self) -> State {
        let (i, j, k) = self.world.start_state(self.drone);
        State { i: i as u16, j: j as u16, k: k as u16, t: 0 }
    }

    /// Whether cell `(i, j)` blocks the drone (its top reaches the altitude).
    pub fn blocked(&self, i: usize, j: usize) -> bool {
        self.world.map().is_obstacle(i, j, self.world.drones()[self.drone].start.z)
    }

    /// The successor of `s` under `a`, if it stays on the map and in free cells
    /// and before the horizon.
    pub fn apply(&self, s: State, a: Action) -> Option<State> {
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
        Some(State { i: i as u16, j: j as u16, k: k as u16, t: s.t + 1 })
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
                for &a in &self.actions {
                    if let Some(n) = self.apply(s, a) {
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
                if seen.insert((key, s)) {
                    out.push(crate::coverage::Query { camera, pose: lattice.pose(s), t: s.t as usize });
                }
            }
        }
    }
    out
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
