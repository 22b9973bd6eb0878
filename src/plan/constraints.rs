//! Where a drone may be (thesis 3.4.2): the world's obstacles at its
//! altitude, its safety radius against them (parry distance queries), the
//! actors' safety radii, and the drones already planned.

use glam::DVec2;
use parry3d::math::{Pose, Vector};
use parry3d::query::PointQuery;
use parry3d::shape::Cuboid;

use super::lattice::State;
use crate::world::World;

/// A lattice cell `(i, j)`.
type Cell = (u16, u16);

/// The cells of other drones' plans, per step.
#[derive(Debug, Clone, Default)]
pub struct Occupancy {
    /// `paths[d][t]` = cell of planned drone `d` at step `t`.
    paths: Vec<Vec<(u16, u16)>>,
    /// Cells blocked at every step (the reference's start-cell rule).
    always: Vec<(u16, u16)>,
    /// Cells forbidden at one step: `(t, cell)` (coordinated planning).
    cells: Vec<(u32, (u16, u16))>,
    /// Moves forbidden between `t` and `t + 1`: `(t, from, to)`.
    moves: Vec<(u32, Cell, Cell)>,
}

impl Occupancy {
    /// Nothing planned yet.
    pub fn new() -> Occupancy {
        Occupancy::default()
    }

    /// Adds a planned drone's cells.
    pub fn add(&mut self, states: &[State]) {
        self.paths.push(states.iter().map(|s| (s.i, s.j)).collect());
    }

    /// Blocks a cell for the whole horizon.
    pub fn block_always(&mut self, cell: (u16, u16)) {
        self.always.push(cell);
    }

    /// Forbids `cell` at step `t`.
    pub fn forbid_cell(&mut self, t: u32, cell: (u16, u16)) {
        self.cells.push((t, cell));
    }

    /// Forbids moving from `from` at step `t` to `to` at `t + 1`.
    pub fn forbid_move(&mut self, t: u32, from: (u16, u16), to: (u16, u16)) {
        self.moves.push((t, from, to));
    }

    /// Whether moving from `from` (at t) to `to` (at t + 1) meets a planned
    /// drone (the same cell at t + 1, or the two swapping cells) or breaks
    /// a constraint.
    pub fn conflicts(&self, from: State, to: State) -> bool {
        let (a, b) = ((from.i, from.j), (to.i, to.j));
        if self.always.contains(&b) || self.cells.contains(&(to.t, b)) || self.moves.contains(&(from.t, a, b)) {
            return true;
        }
        let t = from.t as usize;
        self.paths.iter().any(|p| p.get(t + 1) == Some(&b) || (p.get(t) == Some(&b) && p.get(t + 1) == Some(&a)))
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
