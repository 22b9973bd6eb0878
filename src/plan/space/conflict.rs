//! The one inter-drone conflict rule. The planners' constraints
//! ([`Occupancy`](crate::plan::space::constraints::Occupancy)), the coordinated planner's
//! constraint tree and the evaluation of any trajectories all call these
//! functions, so that a plan one of them calls breach-free is breach-free for
//! all of them.
//!
//! Drones are balls of their safety radius, flying straight lines at constant
//! speed between the poses of consecutive steps (all drones over the same
//! interval). Two drones breach
//!
//! - **at a step** when they are closer than the sum of their radii (3D), or
//!   in one map cell at altitudes less than `max(cell size, summed radii)`
//!   apart (the lattice's notion of two drones in one place, which also holds
//!   for drones of radius 0);
//! - **during a step's move** when their closest approach while both fly
//!   their straight moves is closer than the summed radii (crossing diagonals
//!   included), or when they exchange cells at such altitudes (a swap).
//!
//! A radius of 0 makes a drone a point: two points breach only by meeting
//! (closer than [`MEETING_DISTANCE`]) or by the cell rules.
//!
//! On the dynamic lattice a step's move is its motion primitive, not a
//! straight line: the closest approach is then taken over the two paths
//! sampled at the primitive's clearance instants, joined by straight
//! pieces ([`paths_during_move`]); a pair of which only one is curved is
//! judged the same way, with the straight one as a primitive of constant
//! velocity.

use glam::{DVec2, DVec3};

use super::primitive::Segment;
use crate::world::{CellGrid, DronePose};

/// Two drones closer than this meet, whatever their radii (a floor for
/// drones of radius 0, whose straight moves can cross at one point).
pub const MEETING_DISTANCE: f64 = 1e-6;

/// Whether two drones at altitudes `dz` apart share a cell's space.
fn stacked(grid: &CellGrid, dz: f64, clearance: f64) -> bool {
    dz.abs() < grid.cell_size.max(clearance)
}

/// A distance no breach between two drones at one instant reaches: the
/// clearance, or the farthest two points of one cell at stacked altitudes
/// can be apart (used to skip far drones before the exact tests).
pub fn reach(grid: &CellGrid, clearance: f64) -> f64 {
    let g = grid.cell_size;
    clearance.max(MEETING_DISTANCE).max((2.0 * g * g + g.max(clearance).powi(2)).sqrt()) * (1.0 + 1e-9)
}

/// A drone's position at a pose.
pub fn position(p: &DronePose) -> DVec3 {
    DVec3::new(p.x, p.y, p.z)
}

/// A drone's position and the map cell it is in (`None` off the map).
/// Lattice planners know the cell of a state, so they skip the lookup.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Place {
    /// Position, metres.
    pub p: DVec3,
    /// Its map cell.
    pub cell: Option<(usize, usize)>,
}

impl Place {
    /// The place of a position on `grid`.
    pub fn on(grid: &CellGrid, p: DVec3) -> Place {
        Place { p, cell: grid.cell_at(p.x, p.y) }
    }
}

/// [`at_step`] on places.
pub fn places_at_step(grid: &CellGrid, a: Place, b: Place, clearance: f64) -> bool {
    a.p.distance(b.p) < clearance.max(MEETING_DISTANCE)
        || (a.cell.is_some() && a.cell == b.cell && stacked(grid, a.p.z - b.p.z, clearance))
}

/// Whether two drones exchange cells in one step at altitudes that share a
/// cell's space (the swap rule of both move rules).
fn swapped(grid: &CellGrid, [a0, a1, b0, b1]: [Place; 4], clearance: f64) -> bool {
    a0.cell.is_some()
        && b0.cell.is_some()
        && a0.cell != b0.cell
        && a1.cell == b0.cell
        && b1.cell == a0.cell
        && stacked(grid, a0.p.z - b0.p.z, clearance)
}

/// [`during_move`] on places.
pub fn places_during_move(grid: &CellGrid, a0: Place, a1: Place, b0: Place, b1: Place, clearance: f64) -> bool {
    closest_approach(a0.p, a1.p, b0.p, b1.p).0 < clearance.max(MEETING_DISTANCE)
        || swapped(grid, [a0, a1, b0, b1], clearance)
}

/// Whether a drone moving `a0 -> a1` meets one moving `b0 -> b1` in the same
/// step: a breach at the end, or on the way when the start was clear (a
/// breach at the start is the previous step's, or the given starts'). What
/// a planner checks before taking a move.
pub fn places_into_step(grid: &CellGrid, a0: Place, a1: Place, b0: Place, b1: Place, clearance: f64) -> bool {
    places_at_step(grid, a1, b1, clearance)
        || (!places_at_step(grid, a0, b0, clearance) && places_during_move(grid, a0, a1, b0, b1, clearance))
}

/// Whether two drones at `a` and `b` (at one instant) breach; `clearance`
/// is the sum of their safety radii.
pub fn at_step(grid: &CellGrid, a: DVec3, b: DVec3, clearance: f64) -> bool {
    places_at_step(grid, Place::on(grid, a), Place::on(grid, b), clearance)
}

/// The closest approach of two drones flying `a0 -> a1` and `b0 -> b1` over
/// the same interval at constant speeds: the distance and the fraction of
/// the interval (in [0, 1]) at which it happens.
pub fn closest_approach(a0: DVec3, a1: DVec3, b0: DVec3, b1: DVec3) -> (f64, f64) {
    let d0 = a0 - b0;
    let v = (a1 - a0) - (b1 - b0);
    let vv = v.length_squared();
    let tau = if vv > 0.0 { (-d0.dot(v) / vv).clamp(0.0, 1.0) } else { 0.0 };
    ((d0 + v * tau).length(), tau)
}

/// Whether the moves `a0 -> a1` and `b0 -> b1` of one step breach on the
/// way: closest approach under the clearance, or a swap of cells. The end
/// points themselves are [`at_step`]'s to judge.
pub fn during_move(grid: &CellGrid, a0: DVec3, a1: DVec3, b0: DVec3, b1: DVec3, clearance: f64) -> bool {
    let on = |p| Place::on(grid, p);
    places_during_move(grid, on(a0), on(a1), on(b0), on(b1), clearance)
}

/// The straight move `p0 -> p1` at constant speed over `duration`, as a
/// primitive (what a lattice hop is to the conflict rule).
pub fn straight(p0: DVec3, p1: DVec3, duration: f64) -> Segment {
    let v = (p1 - p0).truncate() / duration;
    Segment::new(p0.truncate(), v, p1.truncate(), v, 0.0, 0.0, p0.z, duration)
}

/// The closest approach of two drones flying the primitives `a` and `b`
/// over the same step: over the paths sampled at `a`'s clearance instants
/// and joined by straight pieces (exact for two straight moves).
pub fn path_approach(a: &Segment, b: &Segment) -> f64 {
    let mut best = f64::INFINITY;
    let mut prev: Option<(DVec3, DVec3)> = None;
    for tau in a.check_times() {
        let (pa, pb) = (a.position(tau), b.position(tau));
        if let Some((qa, qb)) = prev {
            best = best.min(closest_approach(qa, pa, qb, pb).0);
        }
        prev = Some((pa, pb));
    }
    best
}

/// [`places_during_move`] for moves that are primitives: the closest
/// approach of the two paths ([`path_approach`]) under the clearance, or a
/// swap of cells.
pub fn paths_during_move(grid: &CellGrid, ends: [Place; 4], a: &Segment, b: &Segment, clearance: f64) -> bool {
    let [a0, a1, b0, b1] = ends;
    path_approach(a, b) < clearance.max(MEETING_DISTANCE) || swapped(grid, [a0, a1, b0, b1], clearance)
}

/// [`places_into_step`] for moves that are primitives.
pub fn paths_into_step(grid: &CellGrid, ends: [Place; 4], a: &Segment, b: &Segment, clearance: f64) -> bool {
    let [a0, a1, b0, b1] = ends;
    places_at_step(grid, a1, b1, clearance)
        || (!places_at_step(grid, a0, b0, clearance) && paths_during_move(grid, ends, a, b, clearance))
}

/// Where a breach happens.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BreachKind {
    /// At step `t` itself (the rule `at_step`).
    AtStep,
    /// While moving from step `t` to `t + 1` (the rule `during_move`).
    Move,
}

/// A breach between drones `a < b`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Breach {
    /// The first drone, `a < b`.
    pub a: usize,
    /// The other drone.
    pub b: usize,
    /// Step (for a move: the step it starts from).
    pub t: usize,
    /// At the step, or on the way to the next.
    pub kind: BreachKind,
}

/// The drones of a joint plan: one position per step each, and radii.
pub struct Fleet<'a> {
    /// The map's grid.
    pub grid: CellGrid,
    /// `positions[d][t]`.
    pub positions: &'a [Vec<DVec3>],
    /// Safety radius per drone, metres.
    pub radii: &'a [f64],
    /// Per drone, its velocity per step where it flies the dynamic
    /// lattice's primitives (`None`: straight moves); empty: all straight.
    pub velocities: &'a [Option<Vec<DVec2>>],
    /// The step's duration, seconds (for the primitives).
    pub step: f64,
}

impl Fleet<'_> {
    fn steps(&self) -> usize {
        self.positions.iter().map(Vec::len).min().unwrap_or(0)
    }

    /// Whether drones `a` and `b` breach at step `t` (`AtStep`) or between
    /// `t` and `t + 1` (`Move`).
    pub fn breaches(&self, a: usize, b: usize, t: usize, kind: BreachKind) -> bool {
        let (pa, pb) = (&self.positions[a], &self.positions[b]);
        let clearance = self.radii[a] + self.radii[b];
        match kind {
            BreachKind::AtStep => at_step(&self.grid, pa[t], pb[t], clearance),
            // A move whose end points breach is the end points' breach: a
            // start breach is nobody's move, and one at t + 1 is reported
            // there, so that each encounter counts once.
            BreachKind::Move => {
                t + 1 < pa.len().min(pb.len())
                    && !at_step(&self.grid, pa[t], pb[t], clearance)
                    && !at_step(&self.grid, pa[t + 1], pb[t + 1], clearance)
                    && match (self.path(a, t), self.path(b, t)) {
                        (None, None) => during_move(&self.grid, pa[t], pa[t + 1], pb[t], pb[t + 1], clearance),
                        (sa, sb) => {
                            let on = |p| Place::on(&self.grid, p);
                            let sa = sa.unwrap_or_else(|| straight(pa[t], pa[t + 1], self.step));
                            let sb = sb.unwrap_or_else(|| straight(pb[t], pb[t + 1], self.step));
                            let ends = [on(pa[t]), on(pa[t + 1]), on(pb[t]), on(pb[t + 1])];
                            paths_during_move(&self.grid, ends, &sa, &sb, clearance)
                        }
                    }
            }
        }
    }

    /// Drone `d`'s primitive from step `t`, where it flies one.
    fn path(&self, d: usize, t: usize) -> Option<Segment> {
        let v = self.velocities.get(d)?.as_ref()?;
        let (p0, p1) = (self.positions[d][t], self.positions[d][t + 1]);
        Some(Segment::new(p0.truncate(), v[t], p1.truncate(), v[t + 1], 0.0, 0.0, p0.z, self.step))
    }

    /// Every breach, in time order: the breaches at step t (by drone pair),
    /// then those on the way to t + 1. `skip_start` leaves out breaches at
    /// step 0 (fixed starts no planner can change).
    pub fn all(&self, skip_start: bool) -> impl Iterator<Item = Breach> + '_ {
        let n = self.positions.len();
        let pairs = move || (0..n).flat_map(move |a| (a + 1..n).map(move |b| (a, b)));
        (0..self.steps()).flat_map(move |t| {
            [BreachKind::AtStep, BreachKind::Move].into_iter().flat_map(move |kind| {
                pairs()
                    .filter(move |&(a, b)| {
                        !(skip_start && t == 0 && kind == BreachKind::AtStep) && self.breaches(a, b, t, kind)
                    })
                    .map(move |(a, b)| Breach { a, b, t, kind })
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    fn grid() -> CellGrid {
        CellGrid { origin: DVec2::ZERO, cell_size: 1.0, nx: 20, ny: 20 }
    }

    fn p(x: f64, y: f64) -> DVec3 {
        DVec3::new(x, y, 5.0)
    }

    #[test]
    fn passing_closer_than_the_radii_between_legal_end_points_is_a_breach() {
        // The held-out case of issue 12: both end points are 1.0 m apart or
        // more, the moves pass 0.949 m apart.
        let (a0, a1, b0, b1) = (p(2.5, 13.5), p(2.5, 11.5), p(2.5, 10.5), p(3.5, 11.5));
        let (d, tau) = closest_approach(a0, a1, b0, b1);
        assert!((d - 0.9f64.sqrt()).abs() < 1e-12, "{d}");
        assert!((tau - 0.9).abs() < 1e-12, "{tau}");
        assert!(!at_step(&grid(), a0, b0, 1.0) && !at_step(&grid(), a1, b1, 1.0));
        assert!(during_move(&grid(), a0, a1, b0, b1, 1.0));
        assert!(!during_move(&grid(), a0, a1, b0, b1, 0.9));
    }

    #[test]
    fn crossing_diagonals_and_swaps_breach_even_for_points() {
        let g = grid();
        assert!(during_move(&g, p(0.5, 0.5), p(1.5, 1.5), p(1.5, 0.5), p(0.5, 1.5), 0.0));
        assert!(during_move(&g, p(0.5, 0.5), p(1.5, 0.5), p(1.5, 0.5), p(0.5, 0.5), 0.0));
        // Parallel moves one cell apart do not.
        assert!(!during_move(&g, p(0.5, 0.5), p(1.5, 1.5), p(1.5, 0.5), p(2.5, 1.5), 0.0));
        // A swap 10 m apart in altitude is no breach.
        let high = DVec3::new(1.5, 0.5, 15.0);
        assert!(!during_move(&g, p(0.5, 0.5), p(1.5, 0.5), high, DVec3::new(0.5, 0.5, 15.0), 0.0));
    }

    #[test]
    fn curved_paths_breach_where_their_chords_do_not() {
        // Two drones one cell apart fly parallel one-cell moves east; the
        // southern one swings north on the way (it starts heading north-east
        // and ends heading south-east), coming within 0.4 m of the other.
        let g = grid();
        let (a0, a1) = (p(0.5, 1.5), p(1.5, 1.5));
        let (b0, b1) = (p(0.5, 0.5), p(1.5, 0.5));
        let sa = straight(a0, a1, 1.0);
        let sb =
            Segment::new(b0.truncate(), DVec2::new(1.0, 1.5), b1.truncate(), DVec2::new(1.0, -1.5), 0.0, 0.0, 5.0, 1.0);
        let on = |x| Place::on(&g, x);
        let ends = [on(a0), on(a1), on(b0), on(b1)];
        assert!(!during_move(&g, a0, a1, b0, b1, 0.8), "the chords stay 1 m apart");
        let gap = path_approach(&sa, &sb);
        assert!(gap < 0.7, "{gap}");
        assert!(paths_during_move(&g, ends, &sa, &sb, 0.8));
        // Two straight primitives give the exact rule's answer.
        assert!((path_approach(&sa, &straight(b0, b1, 1.0)) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn one_cell_is_a_breach_only_at_close_altitudes() {
        let g = grid();
        assert!(at_step(&g, p(0.2, 0.2), p(0.8, 0.8), 0.0));
        assert!(!at_step(&g, p(0.5, 0.5), DVec3::new(0.5, 0.5, 9.0), 0.0));
        assert!(at_step(&g, p(0.5, 0.5), DVec3::new(0.5, 0.5, 5.9), 0.0));
        assert!(!at_step(&g, p(0.5, 0.5), p(1.5, 0.5), 0.9));
        assert!(at_step(&g, p(0.5, 0.5), p(1.5, 0.5), 1.1));
    }

    #[test]
    fn fleet_lists_breaches_in_time_order() {
        let positions = vec![vec![p(0.5, 0.5), p(1.5, 1.5), p(2.5, 2.5)], vec![p(1.5, 0.5), p(0.5, 1.5), p(2.5, 2.5)]];
        let radii = [0.0, 0.0];
        let f = Fleet { grid: grid(), positions: &positions, radii: &radii, velocities: &[], step: 1.0 };
        let all: Vec<Breach> = f.all(false).collect();
        assert_eq!(
            all,
            vec![
                Breach { a: 0, b: 1, t: 0, kind: BreachKind::Move },
                Breach { a: 0, b: 1, t: 2, kind: BreachKind::AtStep }
            ]
        );
    }
}
