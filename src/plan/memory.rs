//! What a planning run will allocate, estimated from the world and the
//! settings before anything is built, for the memory budget
//! ([`crate::budget`]).
//!
//! The planners' large buffers grow with products of the input's sizes: the
//! per-step state index of value iteration is horizon x cells x headings,
//! the actor clearance tables horizon x cells, the move table cells x move
//! offsets, the views one image of every face per reachable state. A few
//! innocent-looking fields (a fine map, many headings, a long horizon)
//! multiply into terabytes, and the allocator's failure would abort the host
//! process. [`estimate`] counts those buffers (not the small ones), so that
//! [`crate::plan::run`] and [`crate::live::Replanner::new`] can refuse such a request
//! with an error that names the field and the estimate.

use std::mem::size_of;

use crate::budget::Estimate;
use crate::coverage::CoverageEngine;
use crate::error::Result;
use crate::plan::drone::LowLevel;
use crate::plan::drone::search::{ESTIMATE_MEMO_SHARE, MAX_LABELS, MAX_RENDERS};
use crate::plan::settings::PlanSettings;
use crate::plan::space::lattice::{State, StepReach, camera_key, dynamic_turn, step_reach, velocity_grid};
use crate::world::{MotionModel, World};

/// Bytes per reachable state in value iteration: the state (twice, for
/// the slack of a layer grown by pushing), its gain, its value (8 each) and
/// its choice (an action).
const PER_STATE: f64 = (2 * size_of::<State>() + 8 + 8 + size_of::<crate::plan::Action>()) as f64;

/// Bytes per state the view search labels: the hash map's entry (the
/// state and its label, at its load factor) and its heap entry.
const PER_LABEL: f64 = 100.0;

/// Bytes per view in the view cache beyond its counts: the shared image
/// (56), and the hash map's slot (a 72-byte key and the pointer) at its
/// load factor, with the old table beside the new one while it grows.
const PER_VIEW: f64 = 200.0;

/// Bytes per view of a batch being rendered, beyond its counts: the query,
/// the prepared view and the state it is for.
const PER_QUERY: f64 = 400.0;

/// The lattice's size for one drone, counted without building it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Motion {
    /// Largest cell offset of a move (the disc's radius in cells).
    reach: f64,
    /// Distinct cell offsets, the stay included.
    offsets: f64,
    /// Heading changes per step (total, the stay included).
    turns: f64,
    /// Largest heading change of a step either way.
    turn: f64,
    /// Velocities a state can have (1 off the dynamic lattice).
    velocities: f64,
}

fn motion(world: &World, d: usize) -> Motion {
    let l = world.lattice();
    let headings = l.headings as f64;
    match l.motion {
        MotionModel::OneCell => {
            Motion { reach: 1.0, offsets: 9.0, turns: 3.0_f64.min(headings), turn: 1.0, velocities: 1.0 }
        }
        MotionModel::Limits => {
            let sr = step_reach(world, d);
            let (k0, k1) = sr.heading_changes(l.headings);
            let StepReach { reach, turn, ri, rj } = sr;
            let (ri, rj) = (ri as f64, rj as f64);
            // ri and rj are at most the reach, floored.
            let turns = f64::from(k1 - k0 + 1);
            Motion { reach: ri.max(rj), offsets: disc_points(reach, ri, rj), turns, turn: turn as f64, velocities: 1.0 }
        }
        MotionModel::Dynamic => {
            let g = velocity_grid(world, d);
            let turn = dynamic_turn(world, d);
            let (k0, k1) = StepReach { reach: g.reach, turn, ri: 0, rj: 0 }.heading_changes(l.headings);
            let side = (world.map().nx().max(world.map().ny()) - 1) as f64;
            let r = g.reach.ceil().min(side);
            Motion {
                reach: r,
                offsets: disc_points(g.reach, r, r),
                turns: f64::from(k1 - k0 + 1),
                turn: turn as f64,
                velocities: g.velocities.len() as f64,
            }
        }
    }
}

/// The lattice points (di, dj) in a disc of radius `r` (cells) with
/// |di| <= `ri` and |dj| <= `rj`: exact (`ri` is at most a map side), and
/// the clipped square when the disc covers it.
fn disc_points(r: f64, ri: f64, rj: f64) -> f64 {
    if !r.is_finite() || r * r >= ri * ri + rj * rj {
        return (2.0 * ri + 1.0) * (2.0 * rj + 1.0);
    }
    let n = r.floor().min(ri) as i64;
    (-n..=n).map(|di| (2.0 * ((r * r - (di * di) as f64).max(0.0)).sqrt().floor() + 1.0).min(2.0 * rj + 1.0)).sum()
}

/// A count for messages: exact up to a million, then 1.2e15 style.
fn count(n: f64) -> String {
    if n < 1e6 { format!("{n:.0}") } else { format!("{n:.2e}") }
}

/// The states a drone can reach over `horizon` steps, obstacles ignored: at
/// step t at most the square of side 2 reach t + 1 cells (clipped to the map)
/// times the headings `t` turns can reach; from several starts spread over
/// `spread` cells, the square grows by the spread. Also the widest step's
/// count.
fn reachable(world: &World, m: &Motion, horizon: usize, spread: (f64, f64)) -> (f64, f64) {
    let (nx, ny) = (world.map().nx() as f64, world.map().ny() as f64);
    let headings = world.lattice().headings as f64;
    let (mut total, mut widest) = (0.0, 0.0);
    for t in 0..horizon {
        let t = t as f64;
        let side = 2.0 * m.reach * t + 1.0;
        let (sx, sy) = (side + spread.0, side + spread.1);
        let cells = sx.min(nx) * sy.min(ny);
        let heads = (2.0 * m.turn * t + 1.0).min(headings);
        total += cells * heads;
        widest = cells * heads;
        if sx >= nx && sy >= ny && heads >= headings {
            // Saturated: every later step reaches every state.
            total += (horizon as f64 - t - 1.0) * nx * ny * headings;
            break;
        }
    }
    (total, widest)
}

/// Typical sizes, for naming the field that makes a product large: a
/// horizon of 100 steps, a 256 x 256 map, 16 headings.
const TYPICAL_HORIZON: f64 = 100.0;
const TYPICAL_CELLS: f64 = 65536.0;
const TYPICAL_HEADINGS: f64 = 16.0;

/// The sizes a product of horizon, cells and (optionally) headings grows
/// with, and which of them to name: the one furthest above its typical
/// value, since that is the one a user most likely set by mistake.
#[derive(Debug, Clone)]
struct Sizes {
    horizon: usize,
    map: String,
    cells: f64,
    headings: u32,
}

impl Sizes {
    /// `(field, value)` for a product of horizon x cells (x headings).
    fn driver(&self, with_headings: bool) -> (&'static str, String) {
        let mut best = ("horizon", self.horizon.to_string(), self.horizon as f64 / TYPICAL_HORIZON);
        if self.cells / TYPICAL_CELLS > best.2 {
            best = ("height_map", self.map.clone(), self.cells / TYPICAL_CELLS);
        }
        if with_headings && self.headings as f64 / TYPICAL_HEADINGS > best.2 {
            best = ("lattice.headings", self.headings.to_string(), self.headings as f64 / TYPICAL_HEADINGS);
        }
        (best.0, best.1)
    }
}

/// The estimate of planning `world` with `settings` over `horizon` steps
/// (the world's own for [`crate::plan::run`], the window's for the replanner).
pub fn estimate(world: &World, settings: &PlanSettings, horizon: usize) -> Estimate {
    let mut e = Estimate::new();
    let m = world.map();
    let (nx, ny) = (m.nx(), m.ny());
    let cells = nx as f64 * ny as f64;
    let headings = world.lattice().headings as f64;
    let faces = world.face_count() as f64;
    let h = horizon as f64;
    let drones = world.drones().len();
    let map = format!("{nx} x {ny}");
    let sizes = Sizes { horizon, map: map.clone(), cells, headings: world.lattice().headings };
    let (f2, v2) = sizes.driver(false);
    let (f3, v3) = sizes.driver(true);

    e.add(
        "horizon",
        horizon,
        format!("for the coverage ledger ({horizon} steps x {faces} faces)"),
        h * faces * 8.0 * if settings.planner.is_formation() { 2.0 } else { 1.0 },
    );
    if settings.planner.is_formation() {
        let f = &settings.formation;
        e.add(
            "formation",
            format!("{} per actor", f.per_actor),
            "for the formation's poses",
            (f.per_actor as f64) * world.actors().len() as f64 * h * 48.0,
        );
        return e;
    }

    // The run's output: every drone's states and poses over the horizon.
    e.add("drones", drones, "for the trajectories", drones as f64 * h * (size_of::<State>() as f64 + 56.0));

    // The largest single-drone working set: the planners plan one drone at
    // a time (the coordinated one two children side by side).
    let low_level = settings.planner.low_level(settings.search);
    let coordinated = settings.planner.is_coordinated();
    let side_by_side = if coordinated && settings.coverage.threads.is_none() { 2.0 } else { 1.0 };
    let mut worst: Option<(usize, Estimate, f64)> = None;
    // Per camera key: the largest motion and the start cells' bounds.
    let mut views: Vec<([u64; 7], Motion, [f64; 4])> = Vec::new();
    let mut max_actions = 0.0f64;
    for d in 0..drones {
        let mo = motion(world, d);
        max_actions = max_actions.max(mo.offsets * mo.turns * mo.velocities);
        let drone = &world.drones()[d];
        let mut w = Estimate::new();
        // On the dynamic lattice each velocity has its own list, of at most
        // every offset, end velocity and turn.
        let actions = mo.offsets * mo.turns * mo.velocities * mo.velocities;
        w.add(
            format!("drones[{d}].limits"),
            format!("{} cells and {} headings a step", mo.reach, mo.turn),
            format!("for the lattice's actions ({} moves)", count(actions)),
            actions * size_of::<crate::plan::Action>() as f64,
        );
        w.add("height_map", &map, "for the obstacle and distance tables", cells * 9.0);
        w.add(f2, &v2, format!("for the actor clearance tables ({horizon} steps x {map} cells)"), h * cells);
        if drones > 1 {
            w.add(
                f2,
                &v2,
                format!("for the planned drones' neighbourhoods ({horizon} steps x {map} cells x 2)"),
                2.0 * h * cells,
            );
        }
        if mo.offsets > 1.0 {
            w.add(
                "height_map",
                &map,
                format!("for the move table ({map} cells x {} offsets)", mo.offsets - 1.0),
                cells * (mo.offsets - 1.0),
            );
        }
        let (states, widest) = reachable(world, &mo, horizon, (0.0, 0.0));
        // Views do not depend on the velocity; states do.
        let states = states * mo.velocities;
        // What the planner holds per state it labels: value iteration every
        // reachable state; the view search at most MAX_LABELS of them.
        let (states, per_state) = match low_level {
            LowLevel::ViewSearch(_) => (states.min(MAX_LABELS as f64), PER_LABEL),
            _ => (states, PER_STATE),
        };
        match low_level {
            LowLevel::ViewSearch(_) => {
                // Dense per-step tables over every slot (to-go in f32 and
                // reach), and the estimated views of each step and cell:
                // an index, and the records the memo keeps, at least a
                // count per heading each and at most its share of the budget.
                let id = if faces <= u8::MAX as f64 {
                    1.0
                } else if faces <= u16::MAX as f64 {
                    2.0
                } else {
                    4.0
                };
                let cap = crate::budget::memory_budget() as f64 * ESTIMATE_MEMO_SHARE;
                w.add(
                    f3,
                    &v3,
                    format!(
                        "for the view search's tables ({horizon} steps x {map} cells x {headings} headings x 5 B) and its \
                         estimated views (4 B a step and cell, and up to {:.0} MB kept)",
                        cap / 1e6
                    ),
                    h * cells * headings * 5.0 + h * cells * 4.0 + cap.min(h * cells * (4.0 + headings * id)),
                );
            }
            _ => {
                w.add(
                    f3,
                    &v3,
                    format!(
                        "for the per-step state index ({horizon} steps x {map} cells x {headings} headings{} x 4 B)",
                        if mo.velocities > 1.0 { format!(" x {} velocities", mo.velocities) } else { String::new() }
                    ),
                    h * cells * headings * mo.velocities * 4.0,
                );
            }
        }
        w.add(f3, &v3, format!("for the reachable states (up to {})", count(states)), states * per_state);
        w.add(
            f3,
            &v3,
            format!("for the views of a step being rendered (up to {})", count(widest)),
            widest * (PER_QUERY + 2.0 * 4.0 * faces),
        );
        let total = w.total();
        if worst.as_ref().is_none_or(|(_, _, t)| total > *t) {
            worst = Some((d, w, total));
        }
        // Views are kept for the whole run, shared by drones with the same
        // camera at the same altitude.
        let key = camera_key(&drone.camera, drone.start.z);
        // Drones from other starts reach other states: the union is
        // bounded by the states reachable from the box around their starts.
        let (i, j, _) = world.start_state(d);
        let (i, j) = (i as f64, j as f64);
        match views.iter_mut().find(|(k, _, _)| *k == key) {
            Some((_, m, b)) => {
                m.reach = m.reach.max(mo.reach);
                m.turn = m.turn.max(mo.turn);
                *b = [b[0].min(i), b[1].max(i), b[2].min(j), b[3].max(j)];
            }
            None => views.push((key, mo, [i, i, j, j])),
        }
    }
    if let Some((_, w, _)) = worst {
        e.extend_scaled(&w, side_by_side);
    }
    let view_count: f64 =
        views.iter().map(|(_, m, b)| reachable(world, m, horizon, (b[1] - b[0], b[3] - b[2])).0).sum();
    // The view search renders at most MAX_RENDERS views a drone, and its
    // completion a step's children per step.
    let view_count = match low_level {
        LowLevel::ViewSearch(_) => view_count.min(drones as f64 * (MAX_RENDERS as f64 + h * max_actions)),
        _ => view_count,
    };
    e.add(
        f3,
        &v3,
        format!("for the rendered views (up to {} views x {faces} faces)", count(view_count)),
        view_count * (faces * 4.0 + PER_VIEW),
    );
    if coordinated {
        let nodes = settings.coordinated_nodes as f64;
        e.add(
            "coordinated_nodes",
            settings.coordinated_nodes,
            format!("for the search tree ({nodes} nodes x ({drones} paths + a ledger of {horizon} steps))"),
            nodes * h * (drones as f64 * size_of::<State>() as f64 + faces * 8.0),
        );
    }
    e
}

/// Refuses planning `world` with `settings` when the planner's buffers and
/// the coverage engine's would exceed the memory budget.
pub fn check(world: &World, settings: &PlanSettings) -> Result<()> {
    let mut e = estimate(world, settings, world.time().horizon);
    e.extend(&CoverageEngine::memory_estimate(world, &settings.coverage));
    e.check("planning")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn disc_points_count_the_lattice_points() {
        let big = 1e9;
        assert_eq!(disc_points(0.0, big, big), 1.0);
        assert_eq!(disc_points(1.0, big, big), 5.0);
        assert_eq!(disc_points(2f64.sqrt() + 1e-9, big, big), 9.0);
        assert_eq!(disc_points(2.0, big, big), 13.0);
        // Clipped to a map of 5 x 4 cells: at most 9 x 7 offsets.
        assert_eq!(disc_points(2.0, 4.0, 1.0), 5.0 + 3.0 + 3.0);
        assert_eq!(disc_points(28_965.0, 4.0, 3.0), 63.0);
        assert_eq!(disc_points(f64::INFINITY, 4.0, 3.0), 63.0);
    }
}
