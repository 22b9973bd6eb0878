//! Where a drone may be (thesis 3.4.2): the world's obstacles at its
//! altitude (height-map boxes and set meshes), its safety radius against
//! them (the boxes by `HeightMap::box_distance`, the meshes by parry), the
//! actors' keep-out radii (their safety radii, plus in a live window the
//! margin for prediction error at each step, [`Actor::keep_out`]), and the
//! drones already planned.
//!
//! [`Actor::keep_out`]: crate::world::Actor::keep_out
//!
//! Set meshes block in full 3D: a cell is blocked when a set triangle comes
//! within the safety radius of the drone at the cell centre and its
//! altitude, so a drone may fly under a bridge deck or through an arch
//! where it clears. A thin mesh wall can stand between two free cells, and
//! a diagonal move between two free cells can graze a box's corner, so on
//! mesh worlds, and on height maps for drones with a safety radius or with
//! hops longer than a cell, every straight move between cells is checked
//! too ([`FreeSpace::allows_move`]).

use std::sync::Arc;

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use crate::plan::space::conflict::{self, Place};
use crate::plan::space::lattice::{Lattice, State, state_position};
use crate::plan::space::primitive::Segment;
use crate::world::CellGrid;
use crate::world::{LatticeSpec, World};

/// The least clearance a drone keeps from set triangles, metres, when its
/// safety radius is 0: a drone never sits on a triangle, and a move never
/// grazes one (parry's distances are f32; a zero clearance would let
/// rounding decide).
pub const MESH_MIN_CLEARANCE: f64 = 1e-3;

/// A move segment that cannot be proven clear is split down to this
/// fraction of a cell and then refused: a refused move comes within the
/// safety radius plus half of it (plus rounding) of a set triangle, which
/// bounds how conservative the move check is and how much it costs.
const MOVE_SPLIT: f64 = 1e-2;

/// A lattice cell `(i, j)`.
type Cell = (u16, u16);

/// A drone already planned, as the one being planned must avoid it.
#[derive(Debug, Clone)]
struct Planned {
    /// Place per step.
    places: Vec<Place>,
    /// Length of its move from step t to t + 1 (on the dynamic lattice, how
    /// far its primitive strays from where it starts).
    moves: Vec<f64>,
    /// Its primitive per step, on the dynamic lattice.
    segments: Option<Vec<Segment>>,
    /// Its safety radius, metres.
    radius: f64,
}

/// What a drone being planned must keep clear of: the drones planned before
/// it (by the one conflict rule of [`crate::plan::space::conflict`]), cells blocked for
/// the whole horizon, and the coordinated planner's per-step cell and move
/// constraints.
#[derive(Debug, Clone, Default)]
pub struct Occupancy {
    /// The map's grid (set once a planned drone is added).
    grid: Option<CellGrid>,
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
    /// The longest move the planning drone makes in a step, metres (how far
    /// a primitive strays from its start), when known.
    own_reach: Option<f64>,
    /// Per step t, per cell: whether a drone planned before comes near
    /// enough that a move from (`near[t].0`) or into (`near[t].1`) the cell
    /// could breach it; a move with neither is clear of every planned drone
    /// (planning asks every move of every state, most far from any drone).
    near: Vec<(Vec<bool>, Vec<bool>)>,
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
        let lattice = Lattice::new(world, d);
        let own_reach = if lattice.is_dynamic() {
            world.drones()[d].limits.max_speed * world.time().step
        } else {
            let c = world.map().cell_size();
            lattice.actions().iter().map(|a| (a.di as f64).hypot(a.dj as f64) * c).fold(0.0, f64::max)
        };
        Occupancy {
            grid: Some(world.map().grid()),
            radius: world.drones()[d].safety_radius,
            own_reach: Some(own_reach * (1.0 + 1e-9) + 1e-9),
            ..Occupancy::default()
        }
    }

    /// Marks the cells near planned drone `o` in `near` (see there).
    fn mark_near(&mut self, o: usize) {
        let (Some(grid), Some(own)) = (self.grid, self.own_reach) else { return };
        let p = &self.planned[o];
        let steps = p.places.len().saturating_sub(1);
        let cells = grid.nx * grid.ny;
        if self.near.len() < steps {
            self.near.resize_with(steps, || (vec![false; cells], vec![false; cells]));
        }
        let clearance = self.radius + p.radius;
        for t in 0..steps {
            // The quick test of `conflicts` with this step's largest move.
            let r = conflict::reach(&grid, clearance) + own + p.moves[t];
            let (near_from, near_to) = &mut self.near[t];
            for (mark, at) in [(near_from, p.places[t].p), (near_to, p.places[t + 1].p)] {
                let g = grid.cell_size;
                let lo = |x: f64, o: f64| (((x - r - o) / g).floor().max(0.0)) as usize;
                let hi = |x: f64, o: f64, n: usize| ((((x + r - o) / g).ceil()) as usize).min(n.saturating_sub(1));
                for i in lo(at.x, grid.origin.x)..=hi(at.x, grid.origin.x, grid.nx) {
                    for j in lo(at.y, grid.origin.y)..=hi(at.y, grid.origin.y, grid.ny) {
                        // Horizontal distance: never more than the 3D one.
                        if grid.cell_center(i, j).distance(at.truncate()) < r {
                            mark[i * grid.ny + j] = true;
                        }
                    }
                }
            }
        }
    }

    /// Adds planned drone `e`'s lattice path.
    pub fn add(&mut self, world: &World, e: usize, states: &[State]) {
        self.grid.get_or_insert_with(|| world.map().grid());
        let places: Vec<Place> = states
            .iter()
            .map(|&s| Place { p: state_position(world, e, s), cell: Some((s.i as usize, s.j as usize)) })
            .collect();
        let lattice = Lattice::new(world, e);
        let (moves, segments) = if lattice.is_dynamic() {
            let segs: Vec<Segment> = states.windows(2).map(|w| lattice.segment(w[0], w[1])).collect();
            (segs.iter().map(|g| g.reach_from(g.p0)).collect(), Some(segs))
        } else {
            (places.windows(2).map(|w| w[0].p.distance(w[1].p)).collect(), None)
        };
        self.planned.push(Planned { places, moves, segments, radius: world.drones()[e].safety_radius });
        self.mark_near(self.planned.len() - 1);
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

    /// Whether moving from `from` (at t) to `to` (at t + 1) on `lattice`
    /// breaches a planned drone or a constraint (on the dynamic lattice the
    /// move is its primitive).
    pub fn conflicts(&self, from: State, to: State, lattice: &Lattice) -> bool {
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
        let t = from.t as usize;
        if let Some((near_from, near_to)) = self.near.get(t) {
            let ny = grid.ny;
            let (a, b) = (from.i as usize * ny + from.j as usize, to.i as usize * ny + to.j as usize);
            if !near_from.get(a).copied().unwrap_or(true) && !near_to.get(b).copied().unwrap_or(true) {
                return false;
            }
        }
        let place = |s: State| Place { p: lattice.position(s), cell: Some((s.i as usize, s.j as usize)) };
        let (pf, pt) = (place(from), place(to));
        let own = lattice.is_dynamic().then(|| lattice.segment(from, to));
        let own_move = own.map_or_else(|| pf.p.distance(pt.p), |g| g.reach_from(g.p0));
        self.planned.iter().any(|o| match (o.places.get(t), o.places.get(t + 1)) {
            (Some(&o0), Some(&o1)) => {
                let clearance = self.radius + o.radius;
                // Planning checks every move against every planned drone, and
                // most are far away: no breach is possible when both
                // relative positions are farther than the largest breach
                // distance plus the two moves' lengths (or how far each
                // primitive strays from its start).
                let reach = conflict::reach(grid, clearance) + own_move + o.moves[t];
                let r2 = reach * reach;
                if (pt.p - o1.p).length_squared() >= r2 && (pf.p - o0.p).length_squared() >= r2 {
                    return false;
                }
                let theirs = o.segments.as_ref().map(|g| g[t]);
                if own.is_none() && theirs.is_none() {
                    return conflict::places_into_step(grid, pf, pt, o0, o1, clearance);
                }
                let step = lattice.step();
                let mine = own.unwrap_or_else(|| conflict::straight(pf.p, pt.p, step));
                let theirs = theirs.unwrap_or_else(|| conflict::straight(o0.p, o1.p, step));
                conflict::paths_into_step(grid, [pf, pt, o0, o1], &mine, &theirs, clearance)
            }
            _ => false,
        })
    }
}

/// Which cells a drone may occupy at each step, and (where moves are
/// checked, see [`FreeSpace::checks_moves`]) which
/// straight moves between cells it may fly, before other drones.
#[derive(Debug, Clone)]
pub struct FreeSpace<'w> {
    world: &'w World,
    drone: usize,
    nx: usize,
    ny: usize,
    /// On the dynamic lattice, per cell: a lower bound of the distance from
    /// its centre (at the drone's altitude) to the set and the boxes, looked
    /// for as far as a primitive can stray plus the safety radius (else
    /// empty): most primitives are proven clear by it without sampling.
    clear: Arc<Vec<f64>>,
    /// Cells too close to an obstacle at the drone's altitude (or in one).
    static_blocked: Arc<Vec<bool>>,
    /// Per step, cells within an actor's keep-out distance.
    actor_blocked: Vec<Vec<bool>>,
    /// Mesh worlds, and height maps for a drone with a safety radius (else
    /// empty): the straight moves that pass within the clearance of a set
    /// triangle or box, `[cell * offsets + offset]`, for
    /// every move offset of the drone's lattice. Static: independent of the
    /// step and the heading.
    move_blocked: Arc<Vec<bool>>,
    /// The lattice's largest cell offset along either axis.
    reach: i32,
    /// `(di + reach) * (2 reach + 1) + (dj + reach)` to the offset's index
    /// in `move_blocked` (`u32::MAX`: not a move of the lattice).
    offset_index: Arc<Vec<u32>>,
    offsets: usize,
}

/// A free space's parts that do not depend on the actors, shared between
/// the free spaces of equal [`StaticKey`]s of a world and its clones
/// (`World::derived`: a live shoot makes one per drone on every tick's
/// window, and on large maps the boxes' distances take longer than a
/// tick's search).
#[derive(Debug, Clone)]
struct StaticParts {
    drone: usize,
    nx: usize,
    ny: usize,
    clear: Arc<Vec<f64>>,
    static_blocked: Arc<Vec<bool>>,
    move_blocked: Arc<Vec<bool>>,
    reach: i32,
    offset_index: Arc<Vec<u32>>,
    offsets: usize,
}

impl StaticParts {
    fn with_world(self, world: &World) -> FreeSpace<'_> {
        FreeSpace {
            world,
            drone: self.drone,
            nx: self.nx,
            ny: self.ny,
            clear: self.clear,
            static_blocked: self.static_blocked,
            actor_blocked: Vec::new(),
            move_blocked: self.move_blocked,
            reach: self.reach,
            offset_index: self.offset_index,
            offsets: self.offsets,
        }
    }
}

/// Everything the static parts of drone `d`'s free space are made from:
/// the map (its heights by a 64-bit hash, the rest exactly), the set (by
/// its shared meshes), the drone's altitude, radius and limits, the step
/// and the lattice.
#[derive(Debug, Clone, PartialEq)]
struct StaticKey {
    heights: u64,
    map: [u64; 5],
    set: (usize, usize),
    drone: [u64; 6],
    step: u64,
    lattice: LatticeSpec,
}

impl StaticKey {
    fn of(world: &World, d: usize) -> StaticKey {
        use std::hash::{Hash, Hasher};
        let m = world.map();
        let mut h = std::collections::hash_map::DefaultHasher::new();
        for v in m.heights() {
            v.to_bits().hash(&mut h);
        }
        let drone = &world.drones()[d];
        let lim = drone.limits;
        StaticKey {
            heights: h.finish(),
            map: [
                m.nx() as u64,
                m.ny() as u64,
                m.cell_size().to_bits(),
                m.origin().x.to_bits(),
                m.origin().y.to_bits(),
            ],
            set: (world.set().meshes().as_ptr() as usize, world.set().triangle_count()),
            drone: [
                drone.start.z.to_bits(),
                drone.safety_radius.to_bits(),
                lim.max_speed.to_bits(),
                lim.max_yaw_rate.to_bits(),
                lim.max_acceleration.to_bits(),
                lim.max_yaw_acceleration.to_bits(),
            ],
            step: world.time().step.to_bits(),
            lattice: world.lattice(),
        }
    }
}

impl<'w> FreeSpace<'w> {
    /// The free space of drone `d` of `world`.
    pub fn new(world: &'w World, d: usize) -> FreeSpace<'w> {
        let m = world.map();
        let (nx, ny) = (m.nx(), m.ny());
        let r = world.drones()[d].safety_radius;
        let actor_blocked = (0..world.time().horizon)
            .map(|t| {
                let mut blocked = vec![false; nx * ny];
                for a in world.actors() {
                    let clearance = a.keep_out(t) + r;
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
        FreeSpace { actor_blocked, ..FreeSpace::without_actors(world, d) }
    }

    /// The free space of drone `d` of `world` for the static checks alone
    /// ([`FreeSpace::allows_segment_static`]): the actors' cells are not
    /// worked out, so [`FreeSpace::allows`] and the other checks ignore
    /// the actors.
    pub fn without_actors(world: &'w World, d: usize) -> FreeSpace<'w> {
        let parts = world.derived().get(StaticKey::of(world, d), || FreeSpace::new_static(world, d).stripped());
        FreeSpace { drone: d, ..StaticParts::clone(&parts).with_world(world) }
    }

    /// The static parts alone (no actors), with no world attached: what the
    /// memo keeps. Its arrays are shared with `self`.
    fn stripped(&self) -> StaticParts {
        StaticParts {
            drone: self.drone,
            nx: self.nx,
            ny: self.ny,
            clear: self.clear.clone(),
            static_blocked: self.static_blocked.clone(),
            move_blocked: self.move_blocked.clone(),
            reach: self.reach,
            offset_index: self.offset_index.clone(),
            offsets: self.offsets,
        }
    }

    /// The free space of drone `d` without actors, computed.
    fn new_static(world: &'w World, d: usize) -> FreeSpace<'w> {
        let m = world.map();
        let drone = &world.drones()[d];
        let (nx, ny) = (m.nx(), m.ny());
        let z = drone.start.z;
        let r = drone.safety_radius;
        let mut static_blocked = vec![false; nx * ny];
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
                // occluding cell's box, by the map's one distance rule (the
                // move check and the smoothing use it too).
                let c = m.cell_center(i, j);
                if m.box_distance(DVec3::new(c.x, c.y, z), r) < r {
                    static_blocked[i * ny + j] = true;
                }
            }
        }
        let mut free = FreeSpace {
            world,
            drone: d,
            nx,
            ny,
            clear: Arc::new(Vec::new()),
            static_blocked: Arc::new(static_blocked),
            actor_blocked: Vec::new(),
            move_blocked: Arc::new(Vec::new()),
            reach: 0,
            offset_index: Arc::new(Vec::new()),
            offsets: 0,
        };
        // Moves past boxes: for a drone with a radius, any move (a diagonal
        // grazes corners); for one without, the hops over more than one
        // cell, which can cross a box between two free cells.
        let lattice = Lattice::new(world, d);
        let long_hops = lattice.actions().iter().any(|a| a.di.abs() > 1 || a.dj.abs() > 1);
        let boxes = (r > 0.0 || long_hops) && m.occluder_count() > 0;
        if lattice.is_dynamic() {
            // Primitives are checked by `allows_segment`, not by the
            // straight-move table (which the search's heuristic, a
            // relaxation, still reads).
            free.add_clearance(world, d);
        }
        if !world.set().is_empty() || boxes {
            free.add_moves(world, &lattice);
        }
        free
    }

    /// The per-cell clearance bound of the dynamic lattice (`clear`).
    fn add_clearance(&mut self, world: &World, d: usize) {
        let (m, set) = (world.map(), world.set());
        let drone = &world.drones()[d];
        let (z, r) = (drone.start.z, drone.safety_radius);
        let far = r.max(MESH_MIN_CLEARANCE) + drone.limits.max_speed * world.time().step + m.cell_size();
        let boxes = m.occluder_count() > 0;
        let ny = self.ny;
        self.clear = Arc::new(
            (0..self.nx * ny)
                .into_par_iter()
                .map(|c| {
                    let q = m.cell_center(c / ny, c % ny);
                    let p = DVec3::new(q.x, q.y, z);
                    let b = if boxes { m.box_distance(p, far) } else { f64::INFINITY };
                    if set.is_empty() { b } else { b.min(set.distance(p)) }
                })
                .collect(),
        );
    }

    /// Whether the primitive `seg` from step `t` keeps the drone's clearance
    /// (dynamic lattice): on the map, from the height-map boxes and set
    /// meshes (by the smoothing's clearance rules) and from the actors at
    /// the same instants, checked at the primitive's clearance instants
    /// ([`Segment::check_times`]) unless the convex hull of its path proves
    /// it clear at once. The end states themselves are
    /// [`FreeSpace::allows`]'s to judge.
    pub fn allows_segment(&self, seg: &Segment, t: u32) -> bool {
        self.segment_clear(seg, t, true)
    }

    /// [`FreeSpace::allows_segment`] without the actors: the map, the boxes
    /// and the set meshes only, and [`FreeSpace::allows`] of the cell at
    /// `seg`'s end without them (a live tick's safety filter judges the
    /// actors by its own rule).
    pub fn allows_segment_static(&self, seg: &Segment, t: u32) -> bool {
        let m = self.world.map();
        let end = seg.position(seg.duration);
        let Some((i, j)) = m.cell_at(end.x, end.y) else { return false };
        !self.static_blocked[i * self.ny + j] && self.segment_clear(seg, t, false)
    }

    fn segment_clear(&self, seg: &Segment, t: u32, actors: bool) -> bool {
        let world = self.world;
        let m = world.map();
        let r = world.drones()[self.drone].safety_radius;
        let Some((i, j)) = m.cell_at(seg.p0.x, seg.p0.y) else { return false };
        let c = m.cell_center(i, j);
        let stray = seg.reach_from(c);
        let need_set = r.max(MESH_MIN_CLEARANCE);
        let static_clear = self.clear.get(i * self.ny + j).is_none_or(|&d| d - stray >= need_set + 1e-9);
        let edge = seg.hull().iter().any(|p| m.cell_at(p.x, p.y).is_none());
        let start = t as f64 * world.time().step;
        // The actors the hull bound cannot prove clear.
        let near: Vec<usize> = world
            .actors()
            .iter()
            .enumerate()
            .filter(|(a, actor)| {
                if !actors {
                    return false;
                }
                let need = actor.keep_out(t as usize).max(actor.keep_out(t as usize + 1)) + r;
                let (q0, q1) = (actor_at(world, *a, start), actor_at(world, *a, start + seg.duration));
                need > 0.0 && point_segment_distance(c, q0, q1) - stray < need
            })
            .map(|(a, _)| a)
            .collect();
        if static_clear && !edge && near.is_empty() {
            return true;
        }
        let sample_set = !static_clear || edge;
        let z = world.drones()[self.drone].start.z;
        let with_set = PointRules { set: true, actors: &near };
        let without_set = PointRules { set: false, actors: &near };
        seg.check_times().all(|tau| {
            let p = seg.position(tau);
            // The distance to the set and the boxes is 1-Lipschitz, so the
            // bound at the point's own cell centre, less the way to it,
            // proves most samples clear without scanning the boxes around
            // them; the others are checked in full.
            let proven = !sample_set
                || m.cell_at(p.x, p.y).is_some_and(|(i, j)| {
                    self.clear.get(i * self.ny + j).is_some_and(|&d| {
                        let q = m.cell_center(i, j);
                        d - p.distance(DVec3::new(q.x, q.y, z)) >= need_set + 1e-9
                    })
                });
            let rules = if proven { &without_set } else { &with_set };
            let mut clear = true;
            point_breaches(world, p, r, start + tau, rules, |_| clear = false);
            clear
        })
    }

    /// Blocks the cells within the clearance of a set triangle at the
    /// drone's altitude, and the moves between free cells that pass within
    /// the clearance of a set triangle or a height-map box. Cell centres
    /// clear of the boxes do not make the move between them clear: a
    /// diagonal move past a box's corner grazes it.
    fn add_moves(&mut self, world: &World, lattice: &Lattice) {
        let d = lattice.drone();
        let (m, set) = (world.map(), world.set());
        let drone = &world.drones()[d];
        // A drone of radius 0 may touch a box, not enter it: its long hops
        // keep the least clearance meshes do.
        let r = if set.is_empty() && drone.safety_radius > 0.0 {
            drone.safety_radius
        } else {
            drone.safety_radius.max(MESH_MIN_CLEARANCE)
        };
        let z = drone.start.z;
        let distance = |p: DVec3| set.distance(p).min(m.box_distance(p, r));
        let ny = self.ny;
        let at = |c: usize| {
            let p = m.cell_center(c / ny, c % ny);
            DVec3::new(p.x, p.y, z)
        };
        let dist: Vec<f64> = (0..self.nx * ny).into_par_iter().map(|c| distance(at(c))).collect();
        for (b, &dc) in Arc::make_mut(&mut self.static_blocked).iter_mut().zip(&dist) {
            *b |= dc < r;
        }
        let mut offsets: Vec<(i32, i32)> =
            lattice.actions().iter().map(|a| (a.di, a.dj)).filter(|&o| o != (0, 0)).collect();
        offsets.sort();
        offsets.dedup();
        let reach = offsets.iter().map(|o| o.0.abs().max(o.1.abs())).max().unwrap_or(0);
        let side = (2 * reach + 1) as usize;
        let mut offset_index = vec![u32::MAX; side * side];
        for (k, o) in offsets.iter().enumerate() {
            offset_index[(o.0 + reach) as usize * side + (o.1 + reach) as usize] = k as u32;
        }
        let split = MOVE_SPLIT * m.cell_size();
        let (nx, blocked) = (self.nx as i64, &self.static_blocked);
        let mut move_blocked = vec![false; self.nx * ny * offsets.len()];
        move_blocked.par_chunks_mut(offsets.len().max(1)).enumerate().for_each(|(c, out)| {
            if blocked[c] {
                return;
            }
            let (i, j) = ((c / ny) as i64, (c % ny) as i64);
            for (o, &(di, dj)) in out.iter_mut().zip(&offsets) {
                let (ti, tj) = (i + di as i64, j + dj as i64);
                if ti < 0 || tj < 0 || ti >= nx || tj >= ny as i64 {
                    continue;
                }
                let e = ti as usize * ny + tj as usize;
                if blocked[e] {
                    continue;
                }
                *o = !segment_clear(&distance, (at(c), dist[c]), (at(e), dist[e]), r, split);
            }
        });
        self.move_blocked = Arc::new(move_blocked);
        self.reach = reach;
        self.offset_index = Arc::new(offset_index);
        self.offsets = offsets.len();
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

    /// Whether cell `(i, j)` is free of the set (height map and meshes) at
    /// the drone's altitude, whatever the actors do: the static part of
    /// [`FreeSpace::allows`].
    pub fn allows_cell(&self, i: usize, j: usize) -> bool {
        i < self.nx && j < self.ny && !self.static_blocked[i * self.ny + j]
    }

    /// The cells the drone can ever reach from its start cell through free
    /// cells ([`FreeSpace::allows_cell`]) by the lattice's moves
    /// ([`FreeSpace::allows_offset`]), in any order: headings, time and the
    /// actors left out, so every cell of a reachable state is in it. Indexed
    /// `i * ny + j`. On mesh worlds this is what tells a closed building's
    /// inside (far from its walls, so not blocked by distance) from the
    /// street: no move crosses a wall.
    pub fn reachable_cells(&self, lattice: &Lattice) -> Vec<bool> {
        let mut seen = vec![false; self.nx * self.ny];
        let start = lattice.start();
        let (si, sj) = (start.i as usize, start.j as usize);
        if !self.allows_cell(si, sj) {
            return seen;
        }
        let mut offsets: Vec<(i32, i32)> =
            lattice.actions().iter().map(|a| (a.di, a.dj)).filter(|&o| o != (0, 0)).collect();
        offsets.sort_unstable();
        offsets.dedup();
        seen[si * self.ny + sj] = true;
        let mut queue = std::collections::VecDeque::from([(si, sj)]);
        while let Some((i, j)) = queue.pop_front() {
            for &(di, dj) in &offsets {
                let (ni, nj) = (i as i64 + di as i64, j as i64 + dj as i64);
                if ni < 0 || nj < 0 || ni >= self.nx as i64 || nj >= self.ny as i64 {
                    continue;
                }
                let (ni, nj) = (ni as usize, nj as usize);
                if !seen[ni * self.ny + nj] && self.allows_cell(ni, nj) && self.allows_offset(i, j, di, dj) {
                    seen[ni * self.ny + nj] = true;
                    queue.push_back((ni, nj));
                }
            }
        }
        seen
    }

    /// Whether moves are checked at all (mesh worlds, and height maps with
    /// boxes for a drone with a safety radius): without, every
    /// [`FreeSpace::allows_move`] is true, and hot loops can skip asking.
    #[inline]
    pub fn checks_moves(&self) -> bool {
        !self.move_blocked.is_empty()
    }

    /// Whether the straight move from `from`'s cell to `to`'s (both free)
    /// keeps the drone's clearance from every set triangle and height-map
    /// box: always where moves are not checked; standing still (or turning)
    /// always does.
    #[inline]
    pub fn allows_move(&self, from: State, to: State) -> bool {
        self.allows_offset(from.i as usize, from.j as usize, to.i as i32 - from.i as i32, to.j as i32 - from.j as i32)
    }

    /// [`FreeSpace::allows_move`] from cell `(i, j)` by `(di, dj)` cells.
    /// An offset the drone's lattice does not have is refused where moves are checked
    /// (it was never checked). Whether the cells themselves are free (and
    /// on the map) is [`FreeSpace::allows`]'s answer, not this one's.
    #[inline]
    pub fn allows_offset(&self, i: usize, j: usize, di: i32, dj: i32) -> bool {
        if self.move_blocked.is_empty() || (di == 0 && dj == 0) {
            return true;
        }
        if i >= self.nx || j >= self.ny || di.abs() > self.reach || dj.abs() > self.reach {
            return false;
        }
        let side = (2 * self.reach + 1) as usize;
        let o = self.offset_index[(di + self.reach) as usize * side + (dj + self.reach) as usize];
        o != u32::MAX && !self.move_blocked[(i * self.ny + j) * self.offsets + o as usize]
    }
}

/// An actor's position at `time` seconds: linear between its step poses,
/// held outside them (the planner's and the smoothing's one rule).
pub(crate) fn actor_at(world: &World, a: usize, time: f64) -> DVec2 {
    let tr = world.actors()[a].trajectory();
    let u = (time / world.time().step).clamp(0.0, (tr.len() - 1) as f64);
    let i = (u.floor() as usize).min(tr.len() - 1);
    let j = (i + 1).min(tr.len() - 1);
    let f = u - i as f64;
    DVec2::new(tr[i].x + f * (tr[j].x - tr[i].x), tr[i].y + f * (tr[j].y - tr[i].y))
}

/// A point that breaks clearance, and how.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum PointBreach {
    /// Off the map.
    Map,
    /// Closer to a height-map box or a set mesh than `required`.
    Set { distance: f64, required: f64 },
    /// Closer to actor `actor` (horizontally) than `required`.
    Actor { actor: usize, distance: f64, required: f64 },
}

/// Which of [`point_breaches`]' rules to check.
pub(crate) struct PointRules<'a> {
    /// The map's edge, the boxes and the set meshes.
    pub set: bool,
    /// These actors.
    pub actors: &'a [usize],
}

/// The clearance rules at one point and instant, for a drone of safety
/// radius `r`: on the map; from the height-map boxes (closer than `r`; a
/// drone of radius 0 may touch, not enter, and the slack keeps a touch that
/// rounds to -1e-16 a touch) and the set meshes (closer than `r`, at least
/// [`MESH_MIN_CLEARANCE`]); from each actor at that instant ([`actor_at`],
/// horizontally, against the two radii). Every breach is passed to `on`.
/// The planner's primitives and the smoothing's flights are checked by it.
pub(crate) fn point_breaches(
    world: &World,
    p: DVec3,
    r: f64,
    time: f64,
    rules: &PointRules,
    mut on: impl FnMut(PointBreach),
) {
    let m = world.map();
    if rules.set {
        if m.cell_at(p.x, p.y).is_none() {
            on(PointBreach::Map);
        } else {
            let c = m.box_distance(p, r);
            if c < r - 1e-9 {
                on(PointBreach::Set { distance: c, required: r });
            }
        }
        if !world.set().is_empty() {
            let need = r.max(MESH_MIN_CLEARANCE);
            let c = world.set().distance(p);
            if c < need {
                on(PointBreach::Set { distance: c, required: need });
            }
        }
    }
    for &a in rules.actors {
        let need = world.actors()[a].keep_out_at(time, world.time().step) + r;
        if need <= 0.0 {
            continue;
        }
        let c = p.truncate().distance(actor_at(world, a, time));
        if c < need {
            on(PointBreach::Actor { actor: a, distance: c, required: need });
        }
    }
}

/// The distance from `p` to the segment `a b`.
fn point_segment_distance(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let l2 = ab.length_squared();
    let u = if l2 > 0.0 { ((p - a).dot(ab) / l2).clamp(0.0, 1.0) } else { 0.0 };
    p.distance(a + ab * u)
}

/// Whether the segment from `a` to `b` (each with its distance to the set)
/// keeps a clearance of at least `r` from the set (`distance`, a lower
/// bound of the true distance), proven from
/// point distances alone: the distance to the set changes by at most the
/// distance moved, so every point of a segment of length `l` is at least
/// `(d(a) + d(b) - l) / 2` from the set. A segment that bound cannot clear
/// is split at its midpoint; one shorter than `split` that still cannot be
/// proven clear is refused (conservative: it passes within `r + split / 2`
/// of a triangle). Never optimistic: the bound is exact up to parry's f32
/// rounding, which `tol` covers.
fn segment_clear(
    distance: &impl Fn(DVec3) -> f64,
    (a, da): (DVec3, f64),
    (b, db): (DVec3, f64),
    r: f64,
    split: f64,
) -> bool {
    if da < r || db < r {
        return false;
    }
    let l = a.distance(b);
    // f32 distances are good to a few ulps of the coordinates' magnitude.
    let tol = 1e-6 * (1.0 + a.abs().max_element().max(b.abs().max_element()));
    if (da + db - l) / 2.0 >= r + tol {
        return true;
    }
    if l <= split {
        return false;
    }
    let mid = (a + b) / 2.0;
    let dm = distance(mid);
    segment_clear(distance, (a, da), (mid, dm), r, split) && segment_clear(distance, (mid, dm), (b, db), r, split)
}
