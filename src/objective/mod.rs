//! The view-planning objective (thesis eq. 3.2–3.4).
//!
//! Per face `f` and step `t`, the view reward is `R_v = sqrt(sum over drones
//! of PPA)`: diminishing returns for repeated views, which makes the team
//! objective monotone and submodular. A small stationarity bonus `R_s`
//! rewards drones that do not move. The *reported* view reward never
//! includes bonuses.
//!
//! The objective knows nothing of the planners: a decision reaches it as a
//! plain [`Move`] (cells along x and y, heading steps), which the planners'
//! lattice actions convert into.

use crate::coverage::CoverageImage;
use crate::world::{Profile, World};

/// A drone's move over one step, in lattice units: what the stationarity
/// bonus (eq. 3.3) is decided on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Move {
    /// Cells along x.
    pub di: i32,
    /// Cells along y.
    pub dj: i32,
    /// Heading steps (counter-clockwise positive).
    pub dk: i32,
}

impl Move {
    /// Whether the drone neither translates nor turns.
    pub fn is_stationary(&self) -> bool {
        self.di == 0 && self.dj == 0 && self.dk == 0
    }
}

impl From<(i32, i32, i32)> for Move {
    fn from((di, dj, dk): (i32, i32, i32)) -> Move {
        Move { di, dj, dk }
    }
}

/// How a stationarity bonus is decided.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BonusRule {
    /// As the thesis intends (eq. 3.3): the translation bonus when the drone
    /// stays in its cell, the heading bonus when it keeps its heading.
    #[default]
    Intended,
    /// As the GreedyPerspectives code executes it: the translation bonus when
    /// `dx + dy == 0` (so also for the anti-diagonal moves), and the heading
    /// bonus never (its test reads the action's time component).
    AsExecuted,
}

/// Planner-internal bonuses, added to a drone's decision value per step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bonuses {
    /// Added when the drone does not translate.
    pub stay: f64,
    /// Added when the drone does not turn.
    pub keep_heading: f64,
    /// Added when it does neither (thesis eq. 3.3's ε).
    pub stationary: f64,
    /// How the two are decided.
    pub rule: BonusRule,
}

impl Bonuses {
    /// No bonus at all.
    pub const NONE: Bonuses = Bonuses { stay: 0.0, keep_heading: 0.0, stationary: 0.0, rule: BonusRule::Intended };

    /// The defaults of a world's profile: the reference planner's +100 / +200
    /// as it executes them on GreedyPerspectives worlds; a small ε for
    /// standing still (no translation, no turn) natively.
    pub fn for_world(world: &World) -> Bonuses {
        match world.profile() {
            Profile::GreedyPerspectives => {
                Bonuses { stay: 100.0, keep_heading: 200.0, stationary: 0.0, rule: BonusRule::AsExecuted }
            }
            Profile::Native => {
                Bonuses { stay: 0.0, keep_heading: 0.0, stationary: NATIVE_EPSILON, rule: BonusRule::Intended }
            }
        }
    }

    /// The bonus a move earns (a [`Move`], a `(di, dj, dk)` triple or a
    /// planner's lattice action).
    pub fn of(&self, m: impl Into<Move>) -> f64 {
        let a = m.into();
        match self.rule {
            BonusRule::Intended => {
                let still = a.di == 0 && a.dj == 0;
                let straight = a.dk == 0;
                let mut b = 0.0;
                if still {
                    b += self.stay;
                }
                if straight {
                    b += self.keep_heading;
                }
                if still && straight {
                    b += self.stationary;
                }
                b
            }
            BonusRule::AsExecuted => {
                let mut b = if a.di + a.dj == 0 { self.stay } else { 0.0 };
                if a.is_stationary() {
                    b += self.stationary;
                }
                b
            }
        }
    }
}

/// The native stationarity bonus ε per drone and step: small against a
/// view reward of thousands, enough to break ties towards standing still.
pub const NATIVE_EPSILON: f64 = 1.0;

/// Summed PPA per (step, global face) of the drones fixed so far: the state
/// that makes a drone's marginal gain exact.
#[derive(Debug, Clone, PartialEq)]
pub struct CoverageLedger {
    faces: usize,
    ppa: Vec<f64>,
}

impl CoverageLedger {
    /// An empty ledger for `horizon` steps of `faces` faces.
    pub fn new(horizon: usize, faces: usize) -> CoverageLedger {
        CoverageLedger { faces, ppa: vec![0.0; horizon * faces] }
    }

    /// Number of steps.
    pub fn horizon(&self) -> usize {
        self.ppa.len() / self.faces.max(1)
    }

    fn row(&self, t: usize) -> &[f64] {
        &self.ppa[t * self.faces..(t + 1) * self.faces]
    }

    /// Summed PPA of global face `g` at step `t`.
    pub fn ppa(&self, t: usize, g: usize) -> f64 {
        self.ppa[t * self.faces + g]
    }

    /// The view reward at step `t`: sum over faces of sqrt(summed PPA).
    pub fn view_reward(&self, t: usize) -> f64 {
        self.row(t).iter().map(|p| p.sqrt()).sum()
    }

    /// What adding `img` at step `t` would add to the view reward.
    pub fn gain(&self, t: usize, img: &CoverageImage) -> f64 {
        let row = self.row(t);
        let mut g = 0.0;
        for (f, &c) in img.raw_counts().iter().enumerate() {
            if c > 0 {
                let p = row[f];
                g += (p + img.ppa(f)).sqrt() - p.sqrt();
            }
        }
        g
    }

    /// Adds a drone's view at step `t`.
    pub fn add(&mut self, t: usize, img: &CoverageImage) {
        self.apply(t, img, 1.0);
    }

    /// Removes a view added before (re-planning a drone).
    pub fn remove(&mut self, t: usize, img: &CoverageImage) {
        self.apply(t, img, -1.0);
    }

    fn apply(&mut self, t: usize, img: &CoverageImage, sign: f64) {
        let faces = self.faces;
        let row = &mut self.ppa[t * faces..(t + 1) * faces];
        for (f, &c) in img.raw_counts().iter().enumerate() {
            if c > 0 {
                // Clamp the rounding residue of add-then-remove at zero.
                row[f] = (row[f] + sign * img.ppa(f)).max(0.0);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bonus_rules() {
        let gp = Bonuses { stay: 100.0, keep_heading: 200.0, stationary: 0.0, rule: BonusRule::AsExecuted };
        let a = |di, dj, dk| Move { di, dj, dk };
        assert_eq!(gp.of(a(0, 0, 0)), 100.0);
        assert_eq!(gp.of(a(1, -1, 0)), 100.0, "the executed test fires on anti-diagonals");
        assert_eq!(gp.of(a(1, 0, 0)), 0.0);
        assert_eq!(gp.of(a(0, 0, 1)), 100.0, "the heading bonus never fires");
        let intended = Bonuses { stay: 100.0, keep_heading: 200.0, stationary: 1.0, rule: BonusRule::Intended };
        assert_eq!(intended.of(a(0, 0, 0)), 301.0);
        assert_eq!(intended.of(a(0, 0, 1)), 100.0);
        assert_eq!(intended.of(a(1, -1, 0)), 200.0);
        assert_eq!(intended.of(a(1, -1, 1)), 0.0);
    }
}
