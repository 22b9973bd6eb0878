//! Where a drone may be (thesis 3.4.2): the world's obstacles at its
//! altitude, its safety radius against them (parry distance queries), the
//! actors' safety radii, and the drones already planned.

use glam::{DVec2, DVec3};
use parry3d::math::{Pose, Vector};
use parry3d::query::PointQuery;
use parry3d::shape::Cuboid;

use super::conflict::{self, Grid, Place};
use super::lattice::{State, state_position};
use crate::world::World;

/// A lattice cell `(i, j)`.
type Cell = (u16, u16);

/// A drone already planned, as the one being planned must avoid it.
#[derive(Debug, Clone)]
struct Planned {
    /// Place per step.
    places: Vec<Place>,
    /// Length of its move from step t to t + 1.
    moves: Vec<f64>,
    /// Its safety radius, metres.
    radius: f64,
}

/// What a drone being planned must keep clear of: the drones planned before
/// it (by the one conflict rule of [`super::conflict`]), cells blocked for
/// the whole horizon, and the coordinated planner's per-step cell and move
/// constraints.
#[derive(Debug, Clone, Default)]
pub struct Occupancy {
    /// The map's grid (set once a planned drone is added).
    grid: Option<Grid>,
    /// The planning drone's own safety radius.
    radius: f64,
    /// Drones planned before.
    planned: Vec<Planned>,
    /// Cells blocked at every step (the reference's start-cell rule), as
    /// [`cell_key`]s: planning scans these lists for every move, and plain
    /// integers compare fastest.
    always: Vec<u32>,
    /// Cells forbidden at one step: `t << 32 | cell_key` (coordinated planning).
    cells: Vec<u64>,
    /// Moves forbidden between `t` and `t + 1`: `t << 64 | from << 32 | to`.
    moves: Vec<u128>,
}

fn cell_key(c: Cell) -> u32 {
    (c.0 as u32) << 16 | c.1 as u32
}

fn step_key(t: u32, c: Cell) -> u64 {
    (t as u64) << 32 | cell_key(c) as u64
}

fn move_key(t: u32, from: Cell, to: Cell) -> u128 {
    (t as u128) << 64 | (cell_key(from) as u128) << 32 | cell_key(to) as u128
}

impl Occupancy {
    /// Nothing planned yet, no constraint.
    pub fn new() -> Occupancy {
        Occupancy::default()
    }

    /// Nothing planned yet for drone `d` of `world` (its radius set for the
    /// drones added later).
    pub fn for_drone(world: &World, d: usize) -> Occupancy {
        Occupancy { grid: Some(Grid::of(world.map())), radius: world.drones()[d].safety_radius, ..Occupancy::default() }
    }

    /// Adds planned drone `e`'s lattice path.
    pub fn add(&mut self, world: &World, e: usize, states: &[State]) {
        self.grid.get_or_insert_with(|| Grid::of(world.map()));
        let places: Vec<Place> = states
            .iter()
            .map(|&s| Place { p: state_position(world, e, s), cell: Some((s.i as usize, s.j as usize)) })
            .collect();
        let moves = places.windows(2).map(|w| w[0].p.distance(w[1].p)).collect();
        self.planned.push(Planned { places, moves, radius: world.drones()[e].safety_radius });
    }

    /// Blocks a cell for the whole horizon.
    pub fn block_always(&mut self, cell: Cell) {
        self.always.push(cell_key(cell));
    }

    /// Forbids `cell` at step `t`.
    pub fn forbid_cell(&mut self, t: u32, cell: Cell) {
        self.cells.push(step_key(t, cell));
    }

    /// Forbids moving from `from` at step `t` to `to` at `t + 1`.
    pub fn forbid_move(&mut self, t: u32, from: Cell, to: Cell) {
        self.moves.push(move_key(t, from, to));
    }

    /// Whether moving from `from` (at t) to `to` (at t + 1) breaches a
    /// planned drone or a constraint; `position` gives a state's position
    /// (asked only when there are planned drones).
    pub fn conflicts(&self, from: State, to: State, position: &dyn Fn(State) -> DVec3) -> bool {
        let (a, b) = ((from.i, from.j), (to.i, to.j));
        if (!self.always.is_empty() && self.always.contains(&cell_key(b)))
            || (!self.cells.is_empty() && self.cells.contains(&step_key(to.t, b)))
            || (!self.moves.is_empty() && self.moves.contains(&move_key(from.t, a, b)))
        {
            return true;
        }
        let Some(grid) = &self.grid else { return false };
        if self.planned.is_empty() {
            return false;
        }
        let place = |s: State| Place { p: position(s), cell: Some((s.i as usize, s.j as usize)) };
        let (pf, pt) = (place(from), place(to));
        let t = from.t as usize;
        let own_move = pf.p.distance(pt.p);
        self.planned.iter().any(|o| match (o.places.get(t), o.places.get(t + 1)) {
            (Some(&o0), Some(&o1)) => {
                let clearance = self.radius + o.radius;
                // Planning checks every move against every planned drone, and
                // most are far away: no breach is possible when both
                // relative positions are farther than the largest breach
                // distance plus the two moves' lengths.
                let reach = conflict::reach(grid, clearance) + own_move + o.moves[t];
                let r2 = reach * reach;
                if (pt.p - o1.p).length_squared() >= r2 && (pf.p - o0.p).length_squared() >= r2 {
                    return false;
                }
                conflict::places_into_step(grid, pf, pt, o0, o1, clearance)
            }
            _ => false,
        })
    }
}

/// Which cells a drone may occupy at each step, before other drones.
#[derive(Debug, Clone)]
pub struct FreeSpace {
    nx: usize,
    ny: usize,
    /// Cells too close to an obstacle at the drone's altitude (or in one).
    static_blocked: Vec<bool>,
    /// Per step, cells within an actor's safety distance.
    actor_blocked: Vec<Vec<bool>>,
}

impl FreeSpace {
    /// The free space of drone `d` of `world`.
    pub fn new(world: &World, d: usize) -> FreeSpace {
        let m = world.map();
        let drone = &world.drones()[d];
        let (nx, ny, g) = (m.nx(), m.ny(), m.cell_size());
        let z = drone.start.z;
        let r = drone.safety_radius;
        let mut static_blocked = vec![false; nx * ny];
        let reach = (r / g).ceil() as i64 + 1;
        for i in 0..nx {
            for j in 0..ny {
                if m.is_obstacle(i, j, z) {
                    static_blocked[i * ny + j] = true;
                    continue;
                }
                if r <= 0.0 {
                    continue;
                }
                // Clearance in 3D: the drone's ball against every nearby
                // occluding cell's box.
                let c = m.cell_center(i, j);
                let p = Vector::new(c.x as f32, c.y as f32, z as f32);
                'near: for di in -reach..=reach {
                    for dj in -reach..=reach {
                        let (ci, cj) = (i as i64 + di, j as i64 + dj);
                        if ci < 0 || cj < 0 || ci >= nx as i64 || cj >= ny as i64 {
                            continue;
                        }
                        let h = m.height(ci as usize, cj as usize);
                        if h <= 0.0 {
                            continue;
                        }
                        let cc = m.cell_center(ci as usize, cj as usize);
                        let cuboid = Cuboid::new(Vector::new(g as f32 / 2.0, g as f32 / 2.0, h as f32 / 2.0));
                        let pose = Pose::translation(cc.x as f32, cc.y as f32, h as f32 / 2.0);
                        if (cuboid.distance_to_point(&pose, p, true) as f64) < r {
                            static_blocked[i * ny + j] = true;
                            break 'near;
                        }
                    }
                }
            }
        }
        let actor_blocked = (0..world.time().horizon)
            .map(|t| {
                let mut blocked = vec![false; nx * ny];
                for a in world.actors() {
                    let clearance = a.safety_radius() + r;
                    if clearance <= 0.0 {
                        continue;
                    }
                    let p = a.pose(t);
                    for i in 0..nx {
                        for j in 0..ny {
                            if (m.cell_center(i, j) - DVec2::new(p.x, p.y)).length() < clearance {
                                blocked[i * ny + j] = true;
                            }
                        }
                    }
                }
                blocked
            })
            .collect();
        FreeSpace { nx, ny, static_blocked, actor_blocked }
    }

    /// Whether the drone may be at `s`.
    pub fn allows(&self, s: State) -> bool {
        let (i, j) = (s.i as usize, s.j as usize);
        if i >= self.nx || j >= self.ny {
            return false;
        }
        let k = i * self.ny + j;
        !self.static_blocked[k] && !self.actor_blocked.get(s.t as usize).is_some_and(|b| b[k])
    }
}
