//! Where the actors will be: the replanner's built-in predictors and the
//! uncertainty of every prediction, per actor and look-ahead step.
//!
//! **The script predictor** ([`PredictorKind::Script`], the default) knows
//! the blocking: the world's actor trajectories are the script. An actor
//! observed off its mark is predicted at its script ahead plus its present
//! offset `d` (observed minus scripted position, and yaw) and the offset's
//! trend `d'` (from the last two observations), fading into the script:
//! `script(t + tau) + e^(-tau / F) (d + d' tc (1 - e^(-tau / tc)))`, with
//! `F` = [`SCRIPT_FADE_SECONDS`] and `tc` = [`TREND_SECONDS`]. An actor on
//! its marks is predicted at its script exactly.
//!
//! **The observed predictor** ([`PredictorKind::Observed`]) uses nothing
//! but the observations: an extended Kalman filter on a constant
//! turn-rate-and-velocity (CTRV) model, state `(x, y, course, speed, turn
//! rate)`, observed in position, driven by white noise in acceleration and
//! turn acceleration. The noise is estimated from the filter's own errors:
//! after each observation the normalised innovation squared (which has mean
//! 2 for a filter whose noise is right) rescales the process noise, so a
//! filter that is surprised opens up and one that is never surprised
//! tightens (Bar-Shalom, Li and Kirubarajan, *Estimation with Applications
//! to Tracking and Navigation*, 2001, 11.2). A prediction that would leave
//! the map stops at its edge.
//!
//! **Uncertainty.** Every prediction a tick makes is kept and, when later
//! observations arrive at its steps, scored: per actor and look-ahead step
//! `k`, the mean squared distance between what was predicted and what was
//! observed. The uncertainty `sigma[a][k]` (metres, per axis: half the mean
//! squared distance, square-rooted) is that, pooled with the other actors'
//! while an actor has few scores, never decreasing in `k`, and growing in
//! proportion to `k` past the last step scored yet (the observed
//! predictor's there is its filter's own covariance instead). The caller's own
//! predictions ([`crate::live::ActorInput::Predicted`]) are scored the same
//! way (their step 0 is the observation). The replanner keeps each actor
//! [`KEEP_OUT_SIGMAS`] sigmas further away at each step.

use std::collections::VecDeque;

use crate::world::{Pose2, World, wrap_angle};

/// The keep-out confidence: an actor's keep-out radius at look-ahead step
/// `k` is its safety radius plus this many `sigma[a][k]` (under a Gaussian
/// error of `sigma` per axis, the actor is inside with probability
/// `1 - e^(-9/2)`, 98.9 %).
pub const KEEP_OUT_SIGMAS: f64 = 3.0;

/// The most metres an actor's keep-out grows by, whatever the uncertainty
/// (`OnlineSettings::keep_out_cap`).
pub const KEEP_OUT_CAP: f64 = 3.0;

/// The script predictor's time constant, seconds, with which an actor's
/// present offset from its script fades into the script ahead (the offset
/// has mean zero, so far ahead the script itself is the best guess).
pub const SCRIPT_FADE_SECONDS: f64 = 2.0;

/// The script predictor's time constant, seconds, over which the offset's
/// present trend is followed.
pub const TREND_SECONDS: f64 = 1.0;

/// Scores an actor needs before its own errors outweigh the other actors'.
const POOL_WEIGHT: f64 = 2.0;

/// The observed predictor's position noise of an observation, metres.
const OBSERVATION_NOISE: f64 = 0.05;
/// Its initial acceleration noise, m/s^2, and turn acceleration noise, rad/s^2.
const ACCELERATION_NOISE: f64 = 0.5;
const TURN_NOISE: f64 = 0.3;
/// The range the innovation rescales the process noise within.
const NOISE_SCALE: (f64, f64) = (1e-2, 1e2);

/// The replanner's built-in predictor (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PredictorKind {
    /// The script ahead plus the observed offset and its trend, fading.
    #[default]
    Script,
    /// A CTRV extended Kalman filter on the observations alone.
    Observed,
}

impl PredictorKind {
    /// Every kind, in the order of the C codes (`VP4D_PREDICTOR_*`).
    pub const ALL: [PredictorKind; 2] = [PredictorKind::Script, PredictorKind::Observed];

    /// The CLI / JSON name.
    pub fn name(self) -> &'static str {
        match self {
            PredictorKind::Script => "script",
            PredictorKind::Observed => "observed",
        }
    }

    /// The kind of a CLI / JSON name.
    pub fn from_name(name: &str) -> Option<PredictorKind> {
        PredictorKind::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// A tick's predictions: per actor, one pose and one uncertainty per
/// window step (step 0: the observation, uncertainty 0).
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// `poses[a][k]`: actor `a` at the tick's time plus `k` steps.
    pub poses: Vec<Vec<Pose2>>,
    /// `sigmas[a][k]`: its uncertainty there, metres per axis.
    pub sigmas: Vec<Vec<f64>>,
}

impl Prediction {
    /// The keep-out margins: `sigmas` of them ([`KEEP_OUT_SIGMAS`] by
    /// default), at most `cap` metres ([`KEEP_OUT_CAP`]).
    pub fn margins(&self, sigmas: f64, cap: f64) -> Vec<Vec<f64>> {
        self.sigmas.iter().map(|s| s.iter().map(|&v| (sigmas * v).min(cap)).collect()).collect()
    }
}

/// The script of `poses` (one per step of `step` seconds) at `tau` seconds:
/// linear between steps, yaw the shortest way, held at the ends.
pub fn script_at(poses: &[Pose2], step: f64, tau: f64) -> Pose2 {
    let last = poses.len() - 1;
    let u = (tau / step).clamp(0.0, last as f64);
    let i = (u.floor() as usize).min(last);
    let f = u - i as f64;
    if i == last || f == 0.0 {
        return poses[i];
    }
    let (a, b) = (poses[i], poses[i + 1]);
    Pose2::new(a.x + f * (b.x - a.x), a.y + f * (b.y - a.y), a.yaw + f * wrap_angle(b.yaw - a.yaw))
}

/// The CTRV extended Kalman filter of one actor (module docs).
#[derive(Debug, Clone, PartialEq)]
struct Ctrv {
    /// `(x, y, course, speed, turn rate)`.
    x: [f64; 5],
    p: [[f64; 5]; 5],
    /// The process noise's scale, from the innovations.
    scale: f64,
    /// The running mean of the normalised innovation squared.
    nis: f64,
    /// The last observation's time and yaw (the actor may face away from
    /// its course; its yaw turns at the filter's turn rate).
    time: f64,
    yaw: f64,
}

type M5 = [[f64; 5]; 5];

fn mul(a: &M5, b: &M5) -> M5 {
    let mut c = [[0.0; 5]; 5];
    for i in 0..5 {
        for j in 0..5 {
            c[i][j] = (0..5).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn transpose(a: &M5) -> M5 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
}

impl Ctrv {
    fn new(time: f64, p: Pose2) -> Ctrv {
        let r2 = OBSERVATION_NOISE * OBSERVATION_NOISE;
        let mut cov = [[0.0; 5]; 5];
        for (i, v) in [r2, r2, 1.0, 1.0, 0.01].into_iter().enumerate() {
            cov[i][i] = v;
        }
        Ctrv { x: [p.x, p.y, p.yaw, 0.0, 0.0], p: cov, scale: 1.0, nis: 2.0, time, yaw: p.yaw }
    }

    fn motion(x: &[f64; 5], dt: f64) -> [f64; 5] {
        let [px, py, psi, v, w] = *x;
        if w.abs() < 1e-6 {
            [px + v * psi.cos() * dt, py + v * psi.sin() * dt, psi, v, w]
        } else {
            let r = v / w;
            [
                px + r * ((psi + w * dt).sin() - psi.sin()),
                py + r * (psi.cos() - (psi + w * dt).cos()),
                psi + w * dt,
                v,
                w,
            ]
        }
    }

    /// The mean and covariance `dt` seconds on.
    fn predict(&mut self, dt: f64) {
        let f0 = Ctrv::motion(&self.x, dt);
        // The Jacobian by central differences: the turn-rate branch's
        // derivatives are long and ill-conditioned near a zero rate.
        let mut jac = [[0.0; 5]; 5];
        for j in 0..5 {
            let h = 1e-6 * self.x[j].abs().max(1.0);
            let (mut a, mut b) = (self.x, self.x);
            a[j] += h;
            b[j] -= h;
            let (fa, fb) = (Ctrv::motion(&a, dt), Ctrv::motion(&b, dt));
            for i in 0..5 {
                jac[i][j] = (fa[i] - fb[i]) / (2.0 * h);
            }
        }
        let psi = self.x[2];
        let h2 = 0.5 * dt * dt;
        let g = [[h2 * psi.cos(), 0.0], [h2 * psi.sin(), 0.0], [0.0, h2], [dt, 0.0], [0.0, dt]];
        let q = [ACCELERATION_NOISE.powi(2) * self.scale, TURN_NOISE.powi(2) * self.scale];
        let mut p = mul(&mul(&jac, &self.p), &transpose(&jac));
        for i in 0..5 {
            for j in 0..5 {
                p[i][j] += g[i][0] * q[0] * g[j][0] + g[i][1] * q[1] * g[j][1];
            }
        }
        self.x = f0;
        self.p = p;
    }

    /// The filter after a second observation: course and speed from the
    /// two positions (the standard two-point start; a filter started at
    /// rest would be surprised at once and open its noise up).
    fn from_two(t0: f64, p0: Pose2, t1: f64, p1: Pose2) -> Ctrv {
        let mut f = Ctrv::new(t1, p1);
        let dt = t1 - t0;
        let (dx, dy) = (p1.x - p0.x, p1.y - p0.y);
        let speed = dx.hypot(dy) / dt;
        f.x[2] = if speed > 1e-6 { dy.atan2(dx) } else { p1.yaw };
        f.x[3] = speed;
        let r2 = OBSERVATION_NOISE * OBSERVATION_NOISE;
        // The difference of two observations: twice their noise over dt^2.
        f.p[3][3] = 2.0 * r2 / (dt * dt) + 0.1;
        f.p[2][2] = if speed > 1e-6 { (2.0 * r2 / (dt * dt) / (speed * speed)).min(1.0) + 0.01 } else { 1.0 };
        f
    }

    /// Folds in an observation at `time`.
    // The gain and covariance updates index rows and columns as the
    // formulas do.
    #[allow(clippy::needless_range_loop)]
    fn update(&mut self, time: f64, z: Pose2) {
        self.predict(time - self.time);
        let r2 = OBSERVATION_NOISE * OBSERVATION_NOISE;
        let s = [[self.p[0][0] + r2, self.p[0][1]], [self.p[1][0], self.p[1][1] + r2]];
        let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
        let si = [[s[1][1] / det, -s[0][1] / det], [-s[1][0] / det, s[0][0] / det]];
        let y = [z.x - self.x[0], z.y - self.x[1]];
        let nis = y[0] * (si[0][0] * y[0] + si[0][1] * y[1]) + y[1] * (si[1][0] * y[0] + si[1][1] * y[1]);
        // K = P H^T S^-1: the first two columns of P times S^-1.
        let k: [[f64; 2]; 5] =
            std::array::from_fn(|i| std::array::from_fn(|j| self.p[i][0] * si[0][j] + self.p[i][1] * si[1][j]));
        for i in 0..5 {
            self.x[i] += k[i][0] * y[0] + k[i][1] * y[1];
        }
        let p = self.p;
        for i in 0..5 {
            for j in 0..5 {
                self.p[i][j] = p[i][j] - k[i][0] * p[0][j] - k[i][1] * p[1][j];
            }
        }
        // The innovation's running mean against its expected 2.
        self.nis = 0.7 * self.nis + 0.3 * nis;
        self.scale = (self.scale * (self.nis / 2.0).clamp(0.5, 2.0)).clamp(NOISE_SCALE.0, NOISE_SCALE.1);
        self.time = time;
        self.yaw = z.yaw;
        if self.x[3] < 0.0 {
            // A negative speed is the course reversed.
            self.x[3] = -self.x[3];
            self.x[2] += std::f64::consts::PI;
        }
    }

    /// `h` poses from the last observation on, every `step` seconds, and
    /// each one's position variance per axis.
    fn forecast(&self, step: f64, h: usize) -> Vec<(Pose2, f64)> {
        let mut f = self.clone();
        (0..h)
            .map(|k| {
                if k > 0 {
                    f.predict(step);
                }
                let var = if k == 0 { 0.0 } else { 0.5 * (f.p[0][0] + f.p[1][1]) };
                (Pose2::new(f.x[0], f.x[1], self.yaw + self.x[4] * k as f64 * step), var)
            })
            .collect()
    }
}

/// The predictions a tick made, scored against later observations.
#[derive(Debug, Clone, PartialEq, Default)]
struct ErrorTracker {
    /// The ticks' times and predictions still to be scored.
    past: VecDeque<(f64, Vec<Vec<Pose2>>)>,
    /// Per actor and look-ahead step, the sum of squared distances and the
    /// count of scores.
    sums: Vec<Vec<(f64, u32)>>,
}

impl ErrorTracker {
    /// Scores the kept predictions that have a step at `time`.
    fn score(&mut self, step: f64, time: f64, now: &[Pose2]) {
        for (t0, poses) in &self.past {
            let u = (time - t0) / step;
            let k = u.round();
            if (u - k).abs() > 1e-6 || k < 1.0 {
                continue;
            }
            let k = k as usize;
            for (a, (p, q)) in poses.iter().zip(now).enumerate() {
                let Some(p) = p.get(k) else { continue };
                if self.sums.len() <= a {
                    self.sums.resize(a + 1, Vec::new());
                }
                if self.sums[a].len() <= k {
                    self.sums[a].resize(k + 1, (0.0, 0));
                }
                let e = &mut self.sums[a][k];
                e.0 += (p.x - q.x).powi(2) + (p.y - q.y).powi(2);
                e.1 += 1;
            }
        }
        let h = self.past.iter().map(|(_, p)| p.first().map_or(0, Vec::len)).max().unwrap_or(0);
        self.past.retain(|(t0, _)| (time - t0) / step < h as f64 - 0.5);
    }

    /// The look-ahead steps `1 .. n` scored for some actor (`n`; 1: none).
    fn scored_steps(&self) -> usize {
        self.sums.iter().map(|s| s.iter().rposition(|e| e.1 > 0).map_or(1, |k| k + 1)).max().unwrap_or(1)
    }

    /// Keeps a tick's predictions for scoring.
    fn keep(&mut self, time: f64, poses: &[Vec<Pose2>]) {
        self.past.push_back((time, poses.to_vec()));
    }

    /// `sigma[a][k]` for `actors` actors and `h` steps (module docs).
    fn sigmas(&self, actors: usize, h: usize) -> Vec<Vec<f64>> {
        let pooled: Vec<(f64, u32)> = (0..h)
            .map(|k| self.sums.iter().filter_map(|s| s.get(k)).fold((0.0, 0), |(s, n), &(a, b)| (s + a, n + b)))
            .collect();
        (0..actors)
            .map(|a| {
                let own = self.sums.get(a);
                let mut out = vec![0.0; h];
                let mut last_scored: Option<(usize, f64)> = None;
                for k in 1..h {
                    let (ps, pn) = pooled[k];
                    let (s, n) = own.and_then(|o| o.get(k)).copied().unwrap_or((0.0, 0));
                    let v = if pn == 0 {
                        None
                    } else {
                        let pool = ps / pn as f64;
                        Some((s + POOL_WEIGHT * pool) / (n as f64 + POOL_WEIGHT))
                    };
                    let sigma = match (v, last_scored) {
                        (Some(v), _) => (0.5 * v).sqrt(),
                        // Past the steps scored so far: in proportion to k.
                        (None, Some((j, sj))) => sj * k as f64 / j as f64,
                        (None, None) => 0.0,
                    };
                    out[k] = sigma.max(out[k - 1]);
                    if v.is_some() {
                        last_scored = Some((k, out[k]));
                    }
                }
                out
            })
            .collect()
    }
}

/// The replanner's predictor state: the last observations, the filters and
/// the error scores.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Predictors {
    kind: PredictorKind,
    /// The last two observations `(time, pose of every actor)`, oldest first.
    observed: Vec<(f64, Vec<Pose2>)>,
    filters: Vec<Ctrv>,
    errors: ErrorTracker,
}

impl Predictors {
    pub(crate) fn new(kind: PredictorKind) -> Predictors {
        Predictors { kind, observed: Vec::new(), filters: Vec::new(), errors: ErrorTracker::default() }
    }

    /// Takes in the actors' poses now: scores the past predictions, feeds
    /// the filters.
    pub(crate) fn observe(&mut self, world: &World, time: f64, now: &[Pose2]) {
        let step = world.time().step;
        self.errors.score(step, time, now);
        if self.kind == PredictorKind::Observed {
            match (self.observed.last(), self.filters.len() == now.len()) {
                (_, true) => {
                    for (f, &p) in self.filters.iter_mut().zip(now) {
                        f.update(time, p);
                    }
                }
                (Some((t0, before)), false) if before.len() == now.len() => {
                    self.filters = before.iter().zip(now).map(|(&p0, &p1)| Ctrv::from_two(*t0, p0, time, p1)).collect();
                }
                // One observation: the pose is held until a second.
                _ => {}
            }
        }
        self.observed.push((time, now.to_vec()));
        if self.observed.len() > 2 {
            self.observed.remove(0);
        }
    }

    /// The last observation's velocity of every actor (from the last two
    /// observations; zero with one), m/s.
    pub(crate) fn observed_velocities(&self) -> Vec<glam::DVec2> {
        let Some((t1, now)) = self.observed.last() else { return Vec::new() };
        match self.observed.len().checked_sub(2).map(|i| &self.observed[i]) {
            Some((t0, before)) => {
                now.iter().zip(before).map(|(p, q)| glam::DVec2::new(p.x - q.x, p.y - q.y) / (t1 - t0)).collect()
            }
            None => vec![glam::DVec2::ZERO; now.len()],
        }
    }

    /// The built-in predictor's `h` poses per actor from the last
    /// observation on (module docs), with their uncertainties. Needs an
    /// observation.
    pub(crate) fn predict(&self, world: &World, h: usize) -> Prediction {
        let step = world.time().step;
        let (t1, now) = self.observed.last().expect("observed before predicting");
        let map = world.map();
        let (lo, hi) = map.extent();
        let margin = 1e-6 * map.cell_size();
        let onto_map = |p: Pose2| Pose2::new(p.x.clamp(lo.x, hi.x - margin), p.y.clamp(lo.y, hi.y - margin), p.yaw);
        let mut sigmas = self.errors.sigmas(now.len(), h);
        let poses = match self.kind {
            PredictorKind::Script => {
                let before = self.observed.len().checked_sub(2).map(|i| &self.observed[i]);
                world
                    .actors()
                    .iter()
                    .enumerate()
                    .map(|(a, actor)| {
                        let script = actor.trajectory();
                        let offset = |t: f64, p: Pose2| {
                            let s = script_at(script, step, t);
                            (p.x - s.x, p.y - s.y, wrap_angle(p.yaw - s.yaw))
                        };
                        let (dx, dy, dyaw) = offset(*t1, now[a]);
                        let (rx, ry) = match before {
                            Some((t0, b)) => {
                                let (bx, by, _) = offset(*t0, b[a]);
                                ((dx - bx) / (t1 - t0), (dy - by) / (t1 - t0))
                            }
                            None => (0.0, 0.0),
                        };
                        (0..h)
                            .map(|k| {
                                if k == 0 {
                                    return now[a];
                                }
                                let tau = k as f64 * step;
                                let s = script_at(script, step, t1 + tau);
                                let fade = (-tau / SCRIPT_FADE_SECONDS).exp();
                                let trend = TREND_SECONDS * (1.0 - (-tau / TREND_SECONDS).exp());
                                onto_map(Pose2::new(
                                    s.x + fade * (dx + rx * trend),
                                    s.y + fade * (dy + ry * trend),
                                    s.yaw + fade * dyaw,
                                ))
                            })
                            .collect()
                    })
                    .collect()
            }
            PredictorKind::Observed if self.filters.len() != now.len() => now.iter().map(|&p| vec![p; h]).collect(),
            PredictorKind::Observed => {
                let inside = |x: f64, y: f64| map.cell_at(x, y).is_some() && x > lo.x && y > lo.y;
                let scored = self.errors.scored_steps();
                self.filters
                    .iter()
                    .enumerate()
                    .map(|(a, f)| {
                        let mut last = now[a];
                        f.forecast(step, h)
                            .into_iter()
                            .enumerate()
                            .map(|(k, (p, var))| {
                                // The filter's own covariance until its
                                // errors at this look-ahead are known.
                                if k >= scored {
                                    sigmas[a][k] = var.sqrt();
                                }
                                // Past the map's edge the actor stops where it left it.
                                if k > 0 && inside(p.x, p.y) {
                                    last = p;
                                }
                                last
                            })
                            .collect()
                    })
                    .collect()
            }
        };
        for s in &mut sigmas {
            for k in 1..s.len() {
                s[k] = s[k].max(s[k - 1]);
            }
        }
        Prediction { poses, sigmas }
    }

    /// The uncertainties of the caller's own predictions (scored like the
    /// built-in ones').
    pub(crate) fn sigmas_only(&self, actors: usize, h: usize) -> Vec<Vec<f64>> {
        self.errors.sigmas(actors, h)
    }

    /// Keeps the tick's predictions to score them later.
    pub(crate) fn keep(&mut self, time: f64, poses: &[Vec<Pose2>]) {
        self.errors.keep(time, poses);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn script_reads_between_steps_the_short_way() {
        let p = [Pose2::new(0.0, 0.0, 3.0), Pose2::new(2.0, 4.0, -3.0)];
        let m = script_at(&p, 1.0, 0.5);
        assert!((m.x - 1.0).abs() < 1e-12 && (m.y - 2.0).abs() < 1e-12);
        // 3 -> -3 the short way passes through pi.
        assert!((crate::world::wrap_angle(m.yaw - std::f64::consts::PI)).abs() < 1e-12, "{}", m.yaw);
        assert_eq!(script_at(&p, 1.0, -1.0), p[0]);
        assert_eq!(script_at(&p, 1.0, 7.0), p[1]);
    }

    fn line(t: f64) -> Pose2 {
        Pose2::new(5.0 + 0.8 * t, 10.0 - 0.3 * t, (-0.3f64).atan2(0.8))
    }

    #[test]
    fn the_filter_locks_onto_a_straight_walk_and_a_circle() {
        let omega = 0.2;
        let circle = |t: f64| {
            let a = omega * t;
            Pose2::new(15.0 + 3.0 * a.cos(), 15.0 + 3.0 * a.sin(), a + std::f64::consts::FRAC_PI_2)
        };
        for truth in [&line as &dyn Fn(f64) -> Pose2, &circle] {
            let mut f = Ctrv::new(0.0, truth(0.0));
            for k in 1..30 {
                f.update(k as f64, truth(k as f64));
            }
            let fc = f.forecast(1.0, 6);
            for (k, (p, var)) in fc.iter().enumerate() {
                let want = truth(29.0 + k as f64);
                let e = (p.x - want.x).hypot(p.y - want.y);
                assert!(e < 0.05, "step {k}: {p:?} vs {want:?} ({e} m)");
                if k > 0 {
                    assert!(*var > fc[k - 1].1, "the variance grows with the look-ahead");
                }
            }
            // Never surprised, it tightens its noise.
            assert!(f.scale < 1.0, "{}", f.scale);
        }
    }

    #[test]
    fn errors_are_scored_per_step_and_grow_past_the_scored_steps() {
        let mut e = ErrorTracker::default();
        // Predicted at rest at 0; observed 0.3 m and 0.6 m away one and two
        // steps later (per axis 0.3 / sqrt 2 ... ).
        e.keep(0.0, &[vec![Pose2::new(0.0, 0.0, 0.0); 4]]);
        e.score(1.0, 1.0, &[Pose2::new(0.3, 0.0, 0.0)]);
        e.score(1.0, 2.0, &[Pose2::new(0.6, 0.0, 0.0)]);
        let s = e.sigmas(1, 4);
        assert_eq!(s[0][0], 0.0);
        assert!((s[0][1] - (0.5 * 0.09f64).sqrt()).abs() < 1e-12, "{s:?}");
        assert!((s[0][2] - (0.5 * 0.36f64).sqrt()).abs() < 1e-12, "{s:?}");
        assert!((s[0][3] - 1.5 * s[0][2]).abs() < 1e-12, "unscored steps grow in proportion: {s:?}");
    }
}
