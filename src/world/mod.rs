//! The world model: the static set (height map), the actors and their
//! trajectories, the drones, time, and the lattice conventions.
//!
//! # Conventions (native)
//! Metres, radians, seconds. Right-handed frame, z up, ground at z = 0.
//! Yaw 0 looks along +x, counter-clockwise positive. Time steps are indexed
//! `t = 0 .. horizon - 1`; step `t` happens at `t * step` seconds; every actor
//! trajectory has exactly one pose per step; drones are at their start pose at
//! `t = 0`. Imported GreedyPerspectives worlds are converted into these
//! conventions on load (see [`crate::scenario::gp`]).
//!
//! A [`World`] is immutable once built and `Send + Sync`: build it with a
//! [`WorldBuilder`], which validates every field.

mod actor;
mod angle;
pub(crate) mod check;
pub(crate) mod derived;
mod drone;
pub mod geo;
mod heightmap;
mod mesh;
mod solid;

pub use actor::{
    Actor, ActorShape, BoxFaces, DeformingMesh, Face, MAX_CYLINDER_SIDES, MAX_MESH_TRIANGLES, Pose2,
    REFERENCE_BOX_TRIANGLES, reference_box_corners,
};
pub use angle::{unwrap_towards, wrap_angle};
pub use drone::{
    Camera, DEFAULT_LIMITS, DEFAULT_MAX_ACCELERATION, DEFAULT_MAX_YAW_ACCELERATION, Drone, DronePose, MAX_IMAGE_SIDE,
    MotionLimits,
};
pub use geo::{GeoOrigin, Geodetic};
pub use heightmap::{CellGrid, HeightMap, MAX_MAP_SIDE, MIN_CELL_SIZE};
pub use mesh::{MAX_SET_TRIANGLES, SetGeometry, SetMesh};

use std::f64::consts::TAU;

use glam::{DVec2, DVec3};

use crate::error::{Error, Result};

/// Where a world's conventions come from; later stages pick their defaults
/// (render scale, planner bonuses, motion model) from it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Profile {
    /// vp4d's own conventions.
    #[default]
    Native,
    /// Imported from GreedyPerspectives: reproduces the reference code.
    GreedyPerspectives,
}

/// The planning horizon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeGrid {
    /// Number of time steps (>= 1); actors have one pose per step.
    pub horizon: usize,
    /// Duration of one step in seconds.
    pub step: f64,
}

/// Largest accepted horizon, in steps.
pub const MAX_HORIZON: usize = 100_000;

/// How a continuous start yaw is mapped to a lattice heading.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StartHeading {
    /// The nearest heading.
    #[default]
    Nearest,
    /// Truncation towards zero, then wrapped (the GreedyPerspectives rule).
    Truncate,
}

/// Which actions the lattice offers per step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MotionModel {
    /// A state lattice of motion primitives a drone can fly (the default):
    /// a state also carries the drone's velocity, and each step is a
    /// primitive from one lattice state to the next that starts at the
    /// velocity the last one ended with and stays within the drone's speed,
    /// acceleration, yaw-rate and yaw-acceleration limits (`vp4d::plan::Segment`
    /// is one such step). Headings are refined where the yaw limits
    /// cannot turn by one heading in a step ([`LatticeSpec::refined_for`]).
    #[default]
    Dynamic,
    /// Derived from each drone's speed and yaw-rate limits and the step
    /// duration: hops at full speed and heading jumps, which the smoothing
    /// must re-time to fly.
    Limits,
    /// dx, dy in {-1, 0, 1} cells and heading -1, 0, +1 step, whatever the
    /// limits (what the GreedyPerspectives code executes).
    OneCell,
}

impl MotionModel {
    /// The names [`MotionModel::from_name`] takes, for messages.
    pub const EXPECTED: &'static str = "expected dynamic, limits or one-cell";

    /// The model's name as the CLI takes it (a file's `lattice.motion`
    /// writes `one_cell`).
    pub fn name(self) -> &'static str {
        match self {
            MotionModel::Dynamic => "dynamic",
            MotionModel::Limits => "limits",
            MotionModel::OneCell => "one-cell",
        }
    }

    /// The model of a name: `dynamic`, `limits`, `one-cell` (or a file's
    /// `one_cell`).
    pub fn from_name(name: &str) -> Option<MotionModel> {
        match name {
            "dynamic" => Some(MotionModel::Dynamic),
            "limits" => Some(MotionModel::Limits),
            "one-cell" | "one_cell" => Some(MotionModel::OneCell),
            _ => None,
        }
    }
}

/// The planning lattice: drone states are (cell i, cell j, heading k, t) over
/// the height-map cells; a state sits at the cell centre at the drone's
/// altitude with yaw `heading_zero_yaw + 2 pi k / headings`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatticeSpec {
    /// Number of discrete headings (>= 1).
    pub headings: u32,
    /// Yaw of heading 0 in radians (pi/2 on GreedyPerspectives worlds, whose
    /// heading 0 looks along +y).
    pub heading_zero_yaw: f64,
    /// Rule for the start heading.
    pub start_heading: StartHeading,
    /// Action set.
    pub motion: MotionModel,
}

impl Default for LatticeSpec {
    fn default() -> Self {
        LatticeSpec {
            headings: 8,
            heading_zero_yaw: 0.0,
            start_heading: StartHeading::Nearest,
            motion: MotionModel::Dynamic,
        }
    }
}

/// Whether a drone within `limits` can fly from rest to the next cell (of
/// `cell` metres) in one step of `step` seconds by the dynamic lattice's
/// two-phase primitive: some end speed `w <= max_speed` with both phases'
/// accelerations `(4 cell - w T) / T^2` and `(3 w T - 4 cell) / T^2` and
/// the middle speed within the limits.
fn leaves_a_cell_from_rest(limits: &MotionLimits, step: f64, cell: f64) -> bool {
    let (t, a, v) = (step, limits.max_acceleration * (1.0 + 1e-9), limits.max_speed * (1.0 + 1e-9));
    (0..=1000).any(|k| {
        let w = v * k as f64 / 1000.0;
        let a1 = (4.0 * cell - w * t) / (t * t);
        let a2 = (3.0 * w * t - 4.0 * cell) / (t * t);
        a1.abs() <= a && a2.abs() <= a && a1 * t / 2.0 <= v
    })
}

/// The most a dynamic lattice refines the headings (see
/// [`LatticeSpec::refined_for`]).
pub const MAX_HEADING_REFINEMENT: u32 = 16;

/// Largest accepted number of lattice headings.
pub const MAX_HEADINGS: u32 = 3600;

impl LatticeSpec {
    /// Yaw of heading `k`, radians.
    pub fn yaw_of(&self, k: u32) -> f64 {
        self.heading_zero_yaw + TAU * k as f64 / self.headings as f64
    }

    /// The heading index of a continuous yaw under the start-heading rule.
    pub fn heading_of(&self, yaw: f64) -> u32 {
        let steps = (yaw - self.heading_zero_yaw) / (TAU / self.headings as f64);
        let k = match self.start_heading {
            StartHeading::Nearest => steps.round(),
            StartHeading::Truncate => steps.trunc(),
        };
        (k as i64).rem_euclid(self.headings as i64) as u32
    }

    /// The lattice the dynamic model plans on for these drones: the
    /// headings times the smallest power of two (at most
    /// [`MAX_HEADING_REFINEMENT`], and [`MAX_HEADINGS`] in all) at which
    /// every drone can turn by one heading in one step from rest to rest
    /// within its yaw rate and yaw acceleration (a 45 degree lattice cannot
    /// be flown by a drone that yaws 46 degrees a second: it would have to
    /// turn at full rate from the first instant). Unchanged for the other
    /// motion models, and where the headings already allow it.
    ///
    /// Where a drone cannot fly from rest to the next cell in one step (a
    /// short step on fine cells: from rest at 3 m/s^2 a drone covers 0.375 m
    /// in 0.5 s), the dynamic lattice would hold it in its start cell for
    /// good; such worlds plan on the `limits` lattice instead (whose plans
    /// the smoothing re-times), with their headings as given.
    pub fn refined_for(&self, drones: &[Drone], step: f64, cell: f64) -> LatticeSpec {
        if self.motion != MotionModel::Dynamic || drones.is_empty() {
            return *self;
        }
        if !drones.iter().all(|d| leaves_a_cell_from_rest(&d.limits, step, cell)) {
            return LatticeSpec { motion: MotionModel::Limits, ..*self };
        }
        let mut out = *self;
        // Rest to rest in one step: peak rate 2 dpsi / T, acceleration 4 dpsi / T^2.
        let turns = |factor: u32| {
            let dpsi = TAU / (self.headings * factor) as f64;
            drones.iter().all(|d| {
                2.0 * dpsi / step <= d.limits.max_yaw_rate * (1.0 + 1e-9)
                    && 4.0 * dpsi / (step * step) <= d.limits.max_yaw_acceleration * (1.0 + 1e-9)
            })
        };
        // Where no refinement lets them turn, they keep their headings (and
        // cannot turn): more headings would only cost views.
        let factor = std::iter::successors(Some(1u32), |f| Some(f * 2))
            .take_while(|&f| f <= MAX_HEADING_REFINEMENT && self.headings * f <= MAX_HEADINGS)
            .find(|&f| turns(f))
            .unwrap_or(1);
        out.headings = self.headings * factor;
        out
    }

    fn validate(&self) -> Result<()> {
        if self.headings == 0 || self.headings > MAX_HEADINGS {
            return Err(Error::invalid(
                "lattice.headings",
                self.headings,
                format!("must be within 1..={MAX_HEADINGS}"),
            ));
        }
        check::finite("lattice.heading_zero_yaw", self.heading_zero_yaw)?;
        Ok(())
    }
}

/// A validated world. Cheap to share: wrap it in an `Arc`.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    name: String,
    profile: Profile,
    map: HeightMap,
    time: TimeGrid,
    lattice: LatticeSpec,
    /// The lattice as given, before [`LatticeSpec::refined_for`]: another
    /// motion model starts from it ([`World::with_motion`]).
    requested: LatticeSpec,
    render_scale: f64,
    actors: Vec<Actor>,
    drones: Vec<Drone>,
    /// Per drone, its horizontal velocity at step 0 (m/s); empty: all at
    /// rest, as every world but a live shoot's window starts.
    start_velocities: Vec<DVec2>,
    set: SetGeometry,
    /// Tables derived from the fixed parts, shared with every clone.
    derived: derived::Derived,
}

const _: () = {
    const fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<World>();
};

impl World {
    /// A builder for a world on `map` over `time`.
    pub fn builder(map: HeightMap, time: TimeGrid) -> WorldBuilder {
        WorldBuilder::new(map, time)
    }

    /// Display name (from the file, or given to the builder).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Where its conventions come from.
    pub fn profile(&self) -> Profile {
        self.profile
    }

    /// The height map.
    pub fn map(&self) -> &HeightMap {
        &self.map
    }

    /// Horizon and step duration.
    pub fn time(&self) -> TimeGrid {
        self.time
    }

    /// The planning lattice.
    pub fn lattice(&self) -> LatticeSpec {
        self.lattice
    }

    /// The lattice as the file or the builder gave it: [`World::lattice`]
    /// is it refined for the drones' yaw limits, or on the `limits` model
    /// where the dynamic one cannot move them ([`LatticeSpec::refined_for`]).
    pub fn requested_lattice(&self) -> LatticeSpec {
        self.requested
    }

    /// The same world planned on another motion model (a host's choice
    /// over the file's): the requested lattice with `motion`, refined for
    /// the drones as a file of that model would be (the set's meshes are
    /// shared, not copied).
    pub fn with_motion(&self, motion: MotionModel) -> World {
        let mut w = self.clone();
        w.requested = LatticeSpec { motion, ..self.requested };
        w.lattice = w.requested.refined_for(&self.drones, self.time.step, self.map.cell_size());
        w
    }

    /// Default render scale for pixel-density queries (1 = full resolution).
    pub fn render_scale(&self) -> f64 {
        self.render_scale
    }

    /// The actors.
    pub fn actors(&self) -> &[Actor] {
        &self.actors
    }

    /// The drones.
    pub fn drones(&self) -> &[Drone] {
        &self.drones
    }

    /// The tables planners derive from this world's fixed parts, shared
    /// with its clones (live windows).
    pub(crate) fn derived(&self) -> &derived::Derived {
        &self.derived
    }

    /// The static set meshes (occluders and obstacles beside the height map).
    pub fn set(&self) -> &SetGeometry {
        &self.set
    }

    /// Total number of coverage faces over all actors.
    pub fn face_count(&self) -> usize {
        self.actors.iter().map(|a| a.faces().len()).sum()
    }

    /// Drone `d`'s horizontal velocity at step 0, m/s: zero but in a live
    /// shoot's window ([`WindowSpec::velocities`]).
    pub fn start_velocity(&self, d: usize) -> DVec2 {
        self.start_velocities.get(d).copied().unwrap_or(DVec2::ZERO)
    }

    /// Lattice start state `(i, j, heading)` of drone `d`.
    pub fn start_state(&self, d: usize) -> (usize, usize, u32) {
        let s = self.drones[d].start;
        let (i, j) = self.map.cell_at(s.x, s.y).expect("validated: drone starts on the map");
        (i, j, self.lattice.heading_of(s.yaw))
    }

    /// The same world under another display name.
    pub fn renamed(mut self, name: impl Into<String>) -> World {
        self.name = name.into();
        self
    }

    /// The same world with new drone start poses (one per drone), validated
    /// like the original (e.g. a start configuration from `starts.csv`).
    pub fn with_drone_starts(&self, starts: &[DronePose]) -> Result<World> {
        if starts.len() != self.drones.len() {
            return Err(Error::invalid(
                "starts",
                format!("{} poses", starts.len()),
                format!("expected one per drone ({})", self.drones.len()),
            ));
        }
        let mut w = self.clone();
        for (d, (drone, start)) in w.drones.iter_mut().zip(starts).enumerate() {
            drone.start = *start;
            validate_drone(&self.map, &self.set, &self.actors, drone).map_err(|e| e.at(&format!("drones[{d}]")))?;
        }
        check_drone_separation(&w.drones)?;
        Ok(w)
    }
}

/// What a receding-horizon window of a world changes: where it starts in
/// the world's time, how long it is, where the actors will be and where
/// the drones are ([`World::window`]).
#[derive(Debug, Clone, PartialEq)]
pub struct WindowSpec<'a> {
    /// The world step the window's step 0 stands for (its scripted actor
    /// placements give the tilt and height of mesh actors there; steps past
    /// the world's horizon use its last).
    pub first_step: usize,
    /// Steps in the window.
    pub horizon: usize,
    /// Per actor, one ground pose per window step.
    pub actors: &'a [Vec<Pose2>],
    /// Per drone, its pose now (the window's start).
    pub drones: &'a [DronePose],
    /// Per drone, its horizontal velocity now, m/s (x, y); empty: every
    /// drone at rest. The dynamic lattice starts from the grid velocity
    /// nearest to it.
    pub velocities: &'a [DVec2],
    /// Per actor, metres added to its safety radius at each window step (a
    /// live shoot's allowance for prediction error: the keep-out grows
    /// with the predictor's uncertainty); empty: none.
    pub margins: &'a [Vec<f64>],
}

impl World {
    /// The world as seen from a moment of a live shoot: the same set,
    /// lattice, cameras and limits over `spec.horizon` steps, actors at the
    /// given ground poses (mesh actors with rigid placements keep, relative
    /// to their ground pose, the scripted placement of the same world
    /// step), drones starting where they are. Checks that every pose is
    /// finite, actors are on the map and drones on the map and out of
    /// obstacles; unlike [`WorldBuilder::build`] it accepts drones that are
    /// already too close to an actor or to each other (that is the present
    /// the plan must get out of), and it shares the set geometry.
    pub fn window(&self, spec: &WindowSpec) -> Result<World> {
        if spec.horizon < 2 || spec.horizon > MAX_HORIZON {
            return Err(Error::invalid("horizon", spec.horizon, format!("must be within 2..={MAX_HORIZON} steps")));
        }
        if spec.actors.len() != self.actors.len() {
            return Err(Error::invalid(
                "actors",
                format!("{} actors", spec.actors.len()),
                format!("expected one pose list per world actor ({})", self.actors.len()),
            ));
        }
        if spec.drones.len() != self.drones.len() {
            return Err(Error::invalid(
                "drones",
                format!("{} poses", spec.drones.len()),
                format!("expected one per world drone ({})", self.drones.len()),
            ));
        }
        let mut w = self.clone();
        w.time = TimeGrid { horizon: spec.horizon, step: self.time.step };
        for (a, (actor, poses)) in w.actors.iter_mut().zip(spec.actors).enumerate() {
            let at = |e: Error| e.at(&format!("actors[{a}]"));
            if poses.len() != spec.horizon {
                return Err(at(Error::invalid(
                    "poses",
                    format!("{} poses", poses.len()),
                    format!("expected one per window step ({})", spec.horizon),
                )));
            }
            for (k, p) in poses.iter().enumerate() {
                for (c, v) in [p.x, p.y, p.yaw].into_iter().enumerate() {
                    check::finite(&format!("poses[{k}][{c}]"), v).map_err(at)?;
                }
                if self.map.cell_at(p.x, p.y).is_none() {
                    let (lo, hi) = self.map.extent();
                    return Err(at(Error::invalid(
                        format!("poses[{k}]"),
                        format!("({}, {})", p.x, p.y),
                        format!("outside the map (x in [{}, {}), y in [{}, {}))", lo.x, hi.x, lo.y, hi.y),
                    )));
                }
            }
            if let Some(script) = &actor.placements {
                let last = script.len() - 1;
                actor.placements = Some(
                    poses
                        .iter()
                        .enumerate()
                        .map(|(k, p)| {
                            let m = script[(spec.first_step + k).min(last)];
                            let g = placement_pose(&m);
                            ground_affine(*p) * ground_affine(g).inverse() * m
                        })
                        .collect(),
                );
            }
            if !actor.frames.is_empty() {
                let last = actor.frames.len() - 1;
                actor.frames = (0..spec.horizon).map(|k| actor.frames[(spec.first_step + k).min(last)]).collect();
            }
            actor.trajectory = poses.clone();
            actor.margins.clear();
            if let Some(m) = spec.margins.get(a) {
                if m.len() != spec.horizon {
                    return Err(at(Error::invalid(
                        "margins",
                        format!("{} margins", m.len()),
                        format!("expected one per window step ({})", spec.horizon),
                    )));
                }
                for (k, &v) in m.iter().enumerate() {
                    check::non_negative(&format!("margins[{k}]"), v).map_err(at)?;
                }
                actor.margins = m.clone();
            }
        }
        if !spec.margins.is_empty() && spec.margins.len() != self.actors.len() {
            return Err(Error::invalid(
                "margins",
                format!("{} margin lists", spec.margins.len()),
                format!("expected none or one per world actor ({})", self.actors.len()),
            ));
        }
        if !spec.velocities.is_empty() && spec.velocities.len() != self.drones.len() {
            return Err(Error::invalid(
                "velocities",
                format!("{} velocities", spec.velocities.len()),
                format!("expected none (at rest) or one per world drone ({})", self.drones.len()),
            ));
        }
        for (d, v) in spec.velocities.iter().enumerate() {
            for (c, x) in [v.x, v.y].into_iter().enumerate() {
                check::finite(&format!("velocities[{d}][{c}]"), x)?;
            }
        }
        w.start_velocities = spec.velocities.to_vec();
        for (d, (drone, pose)) in w.drones.iter_mut().zip(spec.drones).enumerate() {
            drone.start = *pose;
            let mut alone = drone.clone();
            // The present may already be too close to an actor or a drone.
            alone.safety_radius = 0.0;
            validate_drone(&w.map, &SetGeometry::default(), &[], &alone).map_err(|e| e.at(&format!("drones[{d}]")))?;
        }
        Ok(w)
    }
}

/// The rigid motion of a ground pose: turn by yaw about z, then move to (x, y).
fn ground_affine(p: Pose2) -> glam::DAffine3 {
    glam::DAffine3::from_rotation_translation(glam::DQuat::from_rotation_z(p.yaw), DVec3::new(p.x, p.y, 0.0))
}

/// Everything needed to build an [`Actor`]; the builder derives the faces.
#[derive(Debug, Clone, PartialEq)]
pub struct ActorSpec {
    /// Display name; `actor{i}` when `None`.
    pub name: Option<String>,
    /// Geometry in the local frame.
    pub shape: ActorShape,
    /// One pose per step (or fewer, with [`TrajectoryExtend::HoldLast`]).
    pub trajectory: Vec<Pose2>,
    /// What to do with a trajectory shorter than the horizon.
    pub extend: TrajectoryExtend,
    /// Radius drones must keep clear of, metres.
    pub safety_radius: f64,
    /// Full rigid placements of the shape's local frame in the world, one per
    /// step (or fewer, completed like `trajectory`): rotation and translation
    /// only. When given they place the triangles (a glTF node's animated
    /// transform, tilted or lifted off the ground), and `trajectory` must be
    /// the same length: it is what planning and conflicts use (the local
    /// origin's ground position and heading, [`placement_pose`]).
    pub placements: Option<Vec<glam::DAffine3>>,
}

/// The ground pose of a rigid placement: its origin's (x, y) and the heading
/// of its local +x axis (0 when that axis points straight up or down).
pub fn placement_pose(m: &glam::DAffine3) -> Pose2 {
    let x = m.matrix3.x_axis;
    let yaw = if x.x == 0.0 && x.y == 0.0 { 0.0 } else { x.y.atan2(x.x) };
    Pose2::new(m.translation.x, m.translation.y, yaw)
}

/// How a trajectory shorter than the horizon is completed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TrajectoryExtend {
    /// It is not: a length other than the horizon is an error.
    #[default]
    Exact,
    /// The last pose is held until the horizon.
    HoldLast,
}

/// Builds and validates a [`World`].
#[derive(Debug, Clone)]
pub struct WorldBuilder {
    name: String,
    profile: Profile,
    map: HeightMap,
    time: TimeGrid,
    lattice: LatticeSpec,
    render_scale: f64,
    actors: Vec<ActorSpec>,
    drones: Vec<Drone>,
    meshes: Vec<SetMesh>,
}

impl WorldBuilder {
    /// A builder with no actors and drones, the native lattice and render scale 1.
    pub fn new(map: HeightMap, time: TimeGrid) -> Self {
        WorldBuilder {
            name: String::from("world"),
            profile: Profile::Native,
            map,
            time,
            lattice: LatticeSpec::default(),
            render_scale: 1.0,
            actors: Vec::new(),
            drones: Vec::new(),
            meshes: Vec::new(),
        }
    }

    /// Sets the display name.
    pub fn name(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }

    /// Sets the profile.
    pub fn profile(mut self, profile: Profile) -> Self {
        self.profile = profile;
        self
    }

    /// Sets the lattice.
    pub fn lattice(mut self, lattice: LatticeSpec) -> Self {
        self.lattice = lattice;
        self
    }

    /// Sets the default render scale, within (0, 1].
    pub fn render_scale(mut self, scale: f64) -> Self {
        self.render_scale = scale;
        self
    }

    /// Adds an actor.
    pub fn actor(mut self, actor: ActorSpec) -> Self {
        self.actors.push(actor);
        self
    }

    /// Adds a drone.
    pub fn drone(mut self, drone: Drone) -> Self {
        self.drones.push(drone);
        self
    }

    /// Adds an actor in place (for hosts that build step by step).
    pub fn add_actor(&mut self, actor: ActorSpec) {
        self.actors.push(actor);
    }

    /// Adds a drone in place.
    pub fn add_drone(&mut self, drone: Drone) {
        self.drones.push(drone);
    }

    /// Adds a static set mesh (an occluder and obstacle).
    pub fn mesh(mut self, mesh: SetMesh) -> Self {
        self.meshes.push(mesh);
        self
    }

    /// Adds a static set mesh in place.
    pub fn add_mesh(&mut self, mesh: SetMesh) {
        self.meshes.push(mesh);
    }

    /// Validates every field and builds the world. Errors name the field path
    /// (`drones[2].camera.focal_px`) and the value.
    pub fn build(self) -> Result<World> {
        let WorldBuilder { name, profile, map, time, lattice, render_scale, actors, drones, meshes } = self;
        if time.horizon == 0 || time.horizon > MAX_HORIZON {
            return Err(Error::invalid(
                "time.horizon",
                time.horizon,
                format!("must be within 1..={MAX_HORIZON} steps"),
            ));
        }
        check::positive("time.step", time.step)?;
        lattice.validate()?;
        if !(render_scale.is_finite() && render_scale > 0.0 && render_scale <= 1.0) {
            return Err(Error::invalid("render_scale", render_scale, "must be within (0, 1]"));
        }
        if actors.is_empty() {
            return Err(Error::invalid("actors", "[]", "a world needs at least one actor"));
        }
        // What building adds to the inputs: the set's distance structure
        // (parry's mesh and tree, about 250 B a triangle) and every actor's
        // pose (and placement) at every step.
        let mut need = crate::budget::Estimate::new();
        let tris: usize = meshes.iter().map(|m| m.triangles.len()).sum();
        need.add("set", format!("{tris} triangles"), "for the set's distance structure", tris as f64 * 250.0);
        let per_step: f64 = actors.iter().map(|a| if a.placements.is_some() { 24.0 + 96.0 } else { 24.0 }).sum();
        for (a, spec) in actors.iter().enumerate() {
            if let ActorShape::Deforming(m) = &spec.shape {
                let n = m.frames.first().map_or(0, Vec::len);
                need.add(
                    format!("actors[{a}].shape"),
                    format!("{n} vertices x {} frames", m.frames.len()),
                    "for the deformed vertices",
                    DeformingMesh::frame_bytes(n, m.frames.len()),
                );
            }
        }
        need.add(
            "time.horizon",
            time.horizon,
            format!("for the actors' poses at every step ({} actors)", actors.len()),
            time.horizon as f64 * per_step,
        );
        need.check("the world")?;
        let set = SetGeometry::new(meshes)?;
        let actors = actors
            .into_iter()
            .enumerate()
            .map(|(a, spec)| build_actor(a, spec, &map, time.horizon).map_err(|e| e.at(&format!("actors[{a}]"))))
            .collect::<Result<Vec<_>>>()?;
        let drones = drones
            .into_iter()
            .enumerate()
            .map(|(d, mut drone)| {
                if drone.name.is_empty() {
                    drone.name = format!("drone{d}");
                }
                validate_drone(&map, &set, &actors, &drone).map_err(|e| e.at(&format!("drones[{d}]")))?;
                Ok(drone)
            })
            .collect::<Result<Vec<_>>>()?;
        check_drone_separation(&drones)?;
        let requested = lattice;
        let lattice = lattice.refined_for(&drones, time.step, map.cell_size());
        Ok(World {
            name,
            profile,
            map,
            time,
            lattice,
            requested,
            render_scale,
            actors,
            drones,
            start_velocities: Vec::new(),
            derived: Default::default(),
            set,
        })
    }
}

fn build_actor(a: usize, spec: ActorSpec, map: &HeightMap, horizon: usize) -> Result<Actor> {
    spec.shape.validate().map_err(|e| e.at("shape"))?;
    let mut placements = spec.placements;
    if let Some(p) = &mut placements {
        validate_placements(p, spec.trajectory.len())?;
        if p.len() < horizon && spec.extend == TrajectoryExtend::HoldLast {
            let last = *p.last().expect("validated: as long as the trajectory");
            p.resize(horizon, last);
        }
    }
    let mut trajectory = spec.trajectory;
    let spec_len = trajectory.len();
    if trajectory.is_empty() {
        return Err(Error::invalid("trajectory", "[]", format!("needs one pose per time step ({horizon})")));
    }
    for (k, p) in trajectory.iter().enumerate() {
        for (c, v) in [p.x, p.y, p.yaw].into_iter().enumerate() {
            check::finite(&format!("trajectory[{k}][{c}]"), v)?;
        }
        if map.cell_at(p.x, p.y).is_none() {
            let (lo, hi) = map.extent();
            return Err(Error::invalid(
                format!("trajectory[{k}]"),
                format!("({}, {})", p.x, p.y),
                format!("outside the map (x in [{}, {}), y in [{}, {}))", lo.x, hi.x, lo.y, hi.y),
            ));
        }
    }
    match (trajectory.len().cmp(&horizon), spec.extend) {
        (std::cmp::Ordering::Equal, _) => {}
        (std::cmp::Ordering::Less, TrajectoryExtend::HoldLast) => {
            let last = *trajectory.last().expect("non-empty");
            trajectory.resize(horizon, last);
        }
        (std::cmp::Ordering::Less, TrajectoryExtend::Exact) => {
            return Err(Error::invalid(
                "trajectory",
                format!("{} poses", trajectory.len()),
                format!("shorter than the horizon ({horizon} steps); set `extend: hold_last` to hold the last pose"),
            ));
        }
        (std::cmp::Ordering::Greater, _) => {
            return Err(Error::invalid(
                "trajectory",
                format!("{} poses", trajectory.len()),
                format!("longer than the horizon ({horizon} steps)"),
            ));
        }
    }
    check::non_negative("safety_radius", spec.safety_radius)?;
    let frames = match &spec.shape {
        ActorShape::Deforming(m) => {
            if m.frames.len() != spec_len {
                return Err(Error::invalid(
                    "shape.frames",
                    format!("{} frames", m.frames.len()),
                    format!("must match the trajectory ({spec_len} poses)"),
                ));
            }
            (0..horizon).map(|t| t.min(spec_len - 1) as u32).collect()
        }
        _ => Vec::new(),
    };
    Ok(Actor {
        name: spec.name.unwrap_or_else(|| format!("actor{a}")),
        faces: spec.shape.faces(),
        shape: spec.shape,
        trajectory,
        safety_radius: spec.safety_radius,
        placements,
        margins: Vec::new(),
        frames,
    })
}

fn validate_placements(p: &[glam::DAffine3], trajectory: usize) -> Result<()> {
    if p.len() != trajectory {
        return Err(Error::invalid(
            "placements",
            format!("{} placements", p.len()),
            format!("must match the trajectory ({trajectory} poses)"),
        ));
    }
    for (k, m) in p.iter().enumerate() {
        let cols = m.to_cols_array();
        for (c, v) in cols.iter().enumerate() {
            check::finite(&format!("placements[{k}][{c}]"), *v)?;
        }
        // Faces keep their local areas only under a rotation.
        let r = m.matrix3;
        let off =
            (r.transpose() * r - glam::DMat3::IDENTITY).to_cols_array().iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if off > 1e-6 || r.determinant() < 0.0 {
            return Err(Error::invalid(
                format!("placements[{k}]"),
                format!("{:?}", r.to_cols_array()),
                "must be a rotation and a translation (no scale, shear or mirror)",
            ));
        }
    }
    Ok(())
}

/// Drones with safety radii must not start inside each other's (drones
/// without one, like the reference's, may share a start cell).
fn check_drone_separation(drones: &[Drone]) -> Result<()> {
    for (d, a) in drones.iter().enumerate() {
        for (e, b) in drones.iter().enumerate().skip(d + 1) {
            let clearance = a.safety_radius + b.safety_radius;
            let dist = (a.start.x - b.start.x).hypot(a.start.y - b.start.y);
            if clearance > 0.0 && dist < clearance && (a.start.z - b.start.z).abs() < clearance {
                return Err(Error::invalid(
                    format!("drones[{e}].start"),
                    format!("({}, {}, {})", b.start.x, b.start.y, b.start.z),
                    format!("{dist:.3} m from drones[{d}], inside their safety distance {clearance} m"),
                ));
            }
        }
    }
    Ok(())
}

fn validate_drone(map: &HeightMap, set: &SetGeometry, actors: &[Actor], drone: &Drone) -> Result<()> {
    let s = drone.start;
    for (c, v) in [s.x, s.y, s.z, s.yaw].into_iter().enumerate() {
        check::finite(&format!("start[{c}]"), v)?;
    }
    check::positive("start[2]", s.z)?;
    let Some((i, j)) = map.cell_at(s.x, s.y) else {
        let (lo, hi) = map.extent();
        return Err(Error::invalid(
            "start",
            format!("({}, {})", s.x, s.y),
            format!("outside the map (x in [{}, {}), y in [{}, {}))", lo.x, hi.x, lo.y, hi.y),
        ));
    };
    if map.is_obstacle(i, j, s.z) {
        return Err(Error::invalid(
            "start",
            format!("({}, {}, {})", s.x, s.y, s.z),
            format!(
                "inside an obstacle: cell ({i}, {j}) is {} m high, at or above the drone's altitude",
                map.height(i, j)
            ),
        ));
    }
    if !set.is_empty() {
        let clearance = set.distance(DVec3::new(s.x, s.y, s.z));
        if clearance < drone.safety_radius.max(1e-6) {
            return Err(Error::invalid(
                "start",
                format!("({}, {}, {})", s.x, s.y, s.z),
                format!(
                    "{clearance:.3} m from a set mesh triangle, inside the drone's safety radius {} m",
                    drone.safety_radius
                ),
            ));
        }
        let p = DVec3::new(s.x, s.y, s.z);
        if let Some(mesh) = solid::enclosing(set.meshes(), p) {
            let name = &set.meshes()[mesh].name;
            return Err(Error::invalid(
                "start",
                format!("({}, {}, {})", s.x, s.y, s.z),
                format!(
                    "inside the set mesh '{name}' (meshes[{}]), a closed solid wound outwards: \
                     start the drone outside it (if it is a room to fly in, wind its triangles inwards)",
                    mesh
                ),
            ));
        }
    }
    drone.camera.validate().map_err(|e| e.at("camera"))?;
    drone.limits.validate().map_err(|e| e.at("limits"))?;
    check::non_negative("safety_radius", drone.safety_radius)?;
    for (a, actor) in actors.iter().enumerate() {
        let p = actor.pose(0);
        let clearance = actor.safety_radius + drone.safety_radius;
        let dist = (p.x - s.x).hypot(p.y - s.y);
        if clearance > 0.0 && dist < clearance {
            return Err(Error::invalid(
                "start",
                format!("({}, {})", s.x, s.y),
                format!("{dist:.3} m from actors[{a}] at t = 0, inside the safety distance {clearance} m"),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn tiny() -> WorldBuilder {
        let mut h = vec![0.0; 25];
        h[2 * 5 + 2] = 6.0;
        let map = HeightMap::new(5, 5, 1.0, glam::DVec2::ZERO, h).unwrap();
        World::builder(map, TimeGrid { horizon: 3, step: 0.5 })
            .actor(ActorSpec {
                name: None,
                shape: ActorShape::Box { length: 1.0, width: 1.0, height: 2.0, faces: BoxFaces::Sides },
                trajectory: vec![Pose2::new(1.5, 1.5, 0.0); 3],
                extend: TrajectoryExtend::Exact,
                safety_radius: 0.5,
                placements: None,
            })
            .drone(Drone {
                name: String::new(),
                start: DronePose::new(4.5, 4.5, 5.0, 0.0),
                camera: Camera::new(500.0, 640, 480, 1.4),
                limits: MotionLimits::new(1.0, 1.0),
                safety_radius: 0.3,
            })
    }

    #[test]
    fn builds_and_names_defaults() {
        let w = tiny().build().unwrap();
        assert_eq!(w.actors()[0].name(), "actor0");
        assert_eq!(w.drones()[0].name, "drone0");
        assert_eq!(w.face_count(), 6);
        assert_eq!(w.start_state(0), (4, 4, 0));
    }

    #[test]
    fn drone_inside_obstacle_is_rejected() {
        let w = tiny().build().unwrap();
        let e = w.with_drone_starts(&[DronePose::new(2.5, 2.5, 5.0, 0.0)]).unwrap_err();
        assert_eq!(e.field(), "drones[0].start");
        assert!(e.message().contains("inside an obstacle"), "{e}");
        assert!(
            w.with_drone_starts(&[DronePose::new(9.0, 2.5, 5.0, 0.0)])
                .unwrap_err()
                .message()
                .contains("outside the map")
        );
        assert!(w.with_drone_starts(&[DronePose::new(1.6, 1.6, 5.0, 0.0)]).unwrap_err().message().contains("safety"));
    }

    #[test]
    fn actors_stay_on_the_map_and_drones_apart() {
        let mut b = tiny();
        b.actors[0].trajectory[2] = Pose2::new(5.5, 1.0, 0.0);
        let e = b.build().unwrap_err();
        assert_eq!(e.field(), "actors[0].trajectory[2]");
        assert!(e.message().contains("outside the map"), "{e}");
        let mut b = tiny();
        let second = b.drones[0].clone();
        b = b.drone(second);
        let e = b.clone().build().unwrap_err();
        assert_eq!(e.field(), "drones[1].start");
        // Without safety radii (the reference's drones) a shared start is allowed.
        for d in &mut b.drones {
            d.safety_radius = 0.0;
        }
        assert!(b.build().is_ok());
    }

    #[test]
    fn heading_rules() {
        let mut l = LatticeSpec {
            headings: 8,
            heading_zero_yaw: 0.0,
            start_heading: StartHeading::Truncate,
            motion: MotionModel::OneCell,
        };
        assert_eq!(l.heading_of(-1.0), 7);
        // The corpus writes pi as 3.1415: just below 4 steps, so heading 3.
        let corpus_pi = 31415.0 / 10000.0;
        assert_eq!(l.heading_of(corpus_pi), 3);
        assert_eq!(l.heading_of(-corpus_pi), 5);
        assert_eq!(l.heading_of(0.7), 0);
        l.start_heading = StartHeading::Nearest;
        assert_eq!(l.heading_of(0.7), 1);
        assert_eq!(l.heading_of(-0.1), 0);
        assert!((l.yaw_of(2) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }

    #[test]
    fn short_trajectories_need_an_extension_rule() {
        let mut b = tiny();
        b.actors[0].trajectory.truncate(2);
        let e = b.clone().build().unwrap_err();
        assert_eq!(e.field(), "actors[0].trajectory");
        b.actors[0].extend = TrajectoryExtend::HoldLast;
        let w = b.build().unwrap();
        assert_eq!(w.actors()[0].trajectory().len(), 3);
    }
}
