//! The native scenario format (`format: vp4d-scenario`): the conversion
//! between its file types and a [`Scenario`] (the validating world build,
//! height maps, placements, shapes, scene roles, and the way back).
//!
//! The file types themselves live in `schema.rs` and are re-exported here,
//! where they have always been named (`vp4d::scenario::native::ScenarioFile`);
//! `examples/scenarios/FORMAT.md` documents every field.

use std::path::{Path, PathBuf};

use glam::{DAffine3, DMat3, DQuat, DVec2, DVec3};

use super::gltf;
pub use super::gltf::FacesMode;
use super::grid::{self, Grid};
use super::loaded::Scenario;
pub use super::loaded::SceneSource;
pub use super::schema::{
    ActorFile, BoxFacesFile, CameraFile, CameraRef, DroneFile, ExtendFile, FORMAT_TAG, GeoFile, HeightMapFile,
    LatticeFile, Layout, LimitsFile, MeshFile, MotionFile, ProfileFile, SCHEMA_VERSION, ScenarioFile, SetFile,
    ShapeFile, StartHeadingFile, TimeFile,
};
use crate::error::{Error, ErrorKind, Result};
use crate::world::{
    ActorShape, ActorSpec, BoxFaces, DeformingMesh, Drone, DronePose, GeoOrigin, HeightMap, MotionLimits, Pose2,
    Profile, SetMesh, TimeGrid, TrajectoryExtend, World, check, placement_pose,
};

impl LimitsFile {
    fn to_limits(self) -> MotionLimits {
        let l = MotionLimits::new(self.max_speed, self.max_yaw_rate);
        let l = self.max_acceleration.map_or(l, |a| l.with_acceleration(a));
        self.max_yaw_acceleration.map_or(l, |a| l.with_yaw_acceleration(a))
    }
}

fn missing(field: &str, key: &str) -> Error {
    Error::parse(field, format!("missing field `{key}`"))
}

fn placement_of(field: &str, v: &[f64]) -> Result<DAffine3> {
    for (c, x) in v.iter().enumerate() {
        check::finite(&format!("{field}[{c}]"), *x)?;
    }
    match v.len() {
        7 => {
            let q = check::unit_quaternion(DQuat::from_xyzw(v[3], v[4], v[5], v[6])).map_err(|norm| {
                Error::invalid(
                    field,
                    format!("{v:?}"),
                    format!(
                        "the quaternion must have unit length (norm {norm}, more than {} from 1)",
                        check::QUATERNION_TOLERANCE
                    ),
                )
            })?;
            Ok(DAffine3::from_rotation_translation(q, DVec3::new(v[0], v[1], v[2])))
        }
        12 => Ok(DAffine3::from_mat3_translation(
            DMat3::from_cols(DVec3::new(v[0], v[4], v[8]), DVec3::new(v[1], v[5], v[9]), DVec3::new(v[2], v[6], v[10])),
            DVec3::new(v[3], v[7], v[11]),
        )),
        n => Err(Error::invalid(
            field,
            format!("{n} numbers"),
            "expected [x, y, z, qx, qy, qz, qw] or a 3 x 4 matrix row by row (12 numbers)",
        )),
    }
}

fn placement_row(m: &DAffine3) -> Vec<f64> {
    let r = m.matrix3;
    let t = m.translation;
    vec![
        r.x_axis.x, r.y_axis.x, r.z_axis.x, t.x, r.x_axis.y, r.y_axis.y, r.z_axis.y, t.y, r.x_axis.z, r.y_axis.z,
        r.z_axis.z, t.z,
    ]
}

impl ScenarioFile {
    /// Builds the scenario; relative grid and scene paths resolve against `base_dir`.
    pub fn into_scenario(self, base_dir: &Path) -> Result<Scenario> {
        if self.format != FORMAT_TAG {
            return Err(Error::invalid("format", &self.format, format!("must be `{FORMAT_TAG}`")));
        }
        if self.version != SCHEMA_VERSION {
            return Err(Error::unsupported(
                "version",
                format!(
                    "schema version {} is not supported by vp4d {} (it reads version {SCHEMA_VERSION})",
                    self.version,
                    crate::VERSION
                ),
            ));
        }
        // Nothing below depends on the origin, so its error comes first
        // rather than after a long world build.
        let geo = self.geo.map(GeoOrigin::from);
        if let Some(g) = &geo {
            g.validate()?;
        }
        let set = self.set.clone().unwrap_or_default();
        let inline: Vec<SetMesh> = set
            .meshes
            .iter()
            .enumerate()
            .map(|(m, f)| {
                SetMesh::new(
                    f.name.clone().unwrap_or_else(|| format!("mesh{m}")),
                    f.vertices.iter().map(|&v| DVec3::from_array(v)).collect(),
                    f.triangles.clone(),
                )
            })
            .collect();
        if let Some(file) = &set.file {
            return self.into_scene_scenario(base_dir, file, &set, inline, geo);
        }
        if let Some(k) = ["cell_size", "margin"]
            .into_iter()
            .zip([set.cell_size, set.margin])
            .find_map(|(k, v)| v.is_some().then_some(k))
        {
            return Err(Error::invalid(format!("set.{k}"), "given", "only applies with `set.file` (a scene file)"));
        }
        let time = self.time.ok_or_else(|| missing("", "time"))?;
        let horizon = time.horizon.ok_or_else(|| missing("time", "horizon"))?;
        let step = time.step.ok_or_else(|| missing("time", "step"))?;
        if time.start.is_some() {
            return Err(Error::invalid("time.start", "given", "only applies with `set.file` (a scene file)"));
        }
        let map = self.height_map.as_ref().ok_or_else(|| missing("", "height_map"))?.load(base_dir)?;
        let actors = self.actors.ok_or_else(|| missing("", "actors"))?;
        let drones = self.drones.ok_or_else(|| missing("", "drones"))?;
        let mut b = World::builder(map, TimeGrid { horizon, step })
            .name(self.name.unwrap_or_else(|| "scenario".into()))
            .profile(match self.profile {
                ProfileFile::Native => Profile::Native,
                ProfileFile::GreedyPerspectives => Profile::GreedyPerspectives,
            })
            .lattice(self.lattice.into())
            .render_scale(self.render_scale.unwrap_or(1.0));
        for m in inline {
            b = b.mesh(m);
        }
        let time = TimeGrid { horizon, step };
        let mut files = SceneFiles::default();
        let mut warnings = Vec::new();
        for (i, a) in actors.into_iter().enumerate() {
            let field = format!("actors[{i}]");
            if a.file.is_some() {
                let (spec, w) = files.actor(base_dir, &field, &a, time)?;
                warnings.extend(w);
                b = b.actor(spec);
                continue;
            }
            for (key, given) in [("node", a.node.is_some()), ("faces", a.faces.is_some())] {
                if given {
                    return Err(Error::invalid(
                        format!("{field}.{key}"),
                        "given",
                        "names a scene node: needs `set.file` or the actor's own `file`",
                    ));
                }
            }
            b = b.actor(inline_actor(&field, a)?);
        }
        for (i, d) in drones.into_iter().enumerate() {
            let field = format!("drones[{i}]");
            if matches!(d.camera, CameraRef::Node(_)) {
                return Err(Error::invalid(
                    format!("{field}.camera"),
                    "a node name",
                    "names a scene camera: needs `set.file`",
                ));
            }
            b = b.drone(native_drone(&field, d)?);
        }
        let world = b.build()?;
        if let Some(p) = &self.planner {
            p.validate().map_err(|e| e.at("planner"))?;
        }
        Ok(Scenario { world, planner: self.planner, source: None, geo, warnings })
    }

    fn into_scene_scenario(
        self,
        base_dir: &Path,
        file: &str,
        set: &SetFile,
        inline: Vec<SetMesh>,
        geo: Option<GeoOrigin>,
    ) -> Result<Scenario> {
        let path = base_dir.join(file);
        let scene = gltf::Scene::load(&path)?;
        let time = self.time.unwrap_or_default();
        // The entries that are the set file's nodes and cameras become its
        // roles; the others (actors from their own files or inline, native
        // drones) are added after the scene is sampled, in the list's order.
        let own = |a: &ActorFile| a.file.is_some() || a.shape.is_some();
        let actors = match &self.actors {
            None => None,
            Some(list) => Some(
                list.iter()
                    .enumerate()
                    .filter(|(_, a)| !own(a))
                    .map(|(i, a)| {
                        let field = format!("actors[{i}]");
                        for (key, given) in [
                            ("trajectory", a.trajectory.is_some()),
                            ("placements", a.placements.is_some()),
                            ("extend", a.extend != ExtendFile::Exact),
                            ("time_offset", a.time_offset.is_some()),
                            ("loop", a.looped),
                        ] {
                            if given {
                                return Err(Error::invalid(
                                    format!("{field}.{key}"),
                                    "given",
                                    "a set-file actor's geometry and motion come from its node (give the actor its \
                                     own `file` to place it on a trajectory)",
                                ));
                            }
                        }
                        let node = a.node.clone().ok_or_else(|| missing(&field, "node"))?;
                        check::non_negative(&format!("{field}.safety_radius"), a.safety_radius)?;
                        Ok(gltf::ActorRole {
                            name: a.name.clone(),
                            node,
                            faces: a.faces,
                            safety_radius: a.safety_radius,
                        })
                    })
                    .collect::<Result<Vec<_>>>()?,
            ),
        };
        let drones = match &self.drones {
            None => None,
            Some(list) => Some(
                list.iter()
                    .enumerate()
                    .filter_map(|(i, d)| match &d.camera {
                        CameraRef::Node(camera) => Some((i, d, camera)),
                        CameraRef::Intrinsics(_) => None,
                    })
                    .map(|(i, d, camera)| {
                        let field = format!("drones[{i}]");
                        if d.start.is_some() {
                            return Err(Error::invalid(
                                format!("{field}.start"),
                                "given",
                                "comes from the camera node",
                            ));
                        }
                        Ok(gltf::DroneRole {
                            name: d.name.clone(),
                            camera: camera.clone(),
                            image: d.image,
                            limits: d.limits.map(LimitsFile::to_limits).unwrap_or(gltf::DEFAULT_LIMITS),
                            safety_radius: d.safety_radius.unwrap_or(gltf::DEFAULT_DRONE_SAFETY_RADIUS),
                        })
                    })
                    .collect::<Result<Vec<_>>>()?,
            ),
        };
        let opts = gltf::SceneOptions { step: time.step, horizon: time.horizon, start: time.start, actors, drones };
        let sw = scene.build(&opts).map_err(|e| if e.file().is_some() { e } else { e.in_file(&path) })?;
        let map = match &self.height_map {
            Some(h) => h.load(base_dir)?,
            None => {
                let cell = match set.cell_size.or(sw.extras_cell_size) {
                    Some(c) => check::positive("set.cell_size", c)?,
                    None => gltf::DEFAULT_CELL_SIZE,
                };
                let margin = check::non_negative("set.margin", set.margin.unwrap_or(gltf::DEFAULT_MARGIN))?;
                let (lo, hi) = sw.ground;
                let lo = lo - DVec2::splat(margin);
                let hi = hi + DVec2::splat(margin);
                let side = |a: f64, b: f64| (((b - a) / cell).ceil().max(1.0)) as usize;
                let (nx, ny) = (side(lo.x, hi.x), side(lo.y, hi.y));
                if nx > crate::world::MAX_MAP_SIDE || ny > crate::world::MAX_MAP_SIDE {
                    return Err(Error::invalid(
                        "set.cell_size",
                        cell,
                        format!(
                            "the scene's ground bounds need {nx} x {ny} cells, more than {} a side: raise it",
                            crate::world::MAX_MAP_SIDE
                        ),
                    ));
                }
                // The flat grid (up to 2^28 cells) against the budget before it is made.
                crate::budget::check_one(
                    "making the scene's planning grid",
                    "set.cell_size",
                    format!("{cell} ({nx} x {ny} cells)"),
                    "of heights",
                    (nx * ny) as f64 * 8.0,
                )?;
                HeightMap::new(nx, ny, cell, lo, vec![0.0; nx * ny]).map_err(|e| e.at("set"))?
            }
        };
        let own_actors = self.actors.as_ref().is_some_and(|l| l.iter().any(own));
        if sw.actors.is_empty() && !own_actors {
            return Err(Error::invalid(
                "actors",
                "[]",
                "the scene has no moving mesh node: animate one, give it the extras {\"vp4d\": {\"role\": \"actor\"}}, or name it in a scenario's `actors`",
            )
            .in_file(&path));
        }
        let scene_meshes = sw.meshes.len();
        let mut b = World::builder(map, sw.time)
            .name(self.name.unwrap_or_else(|| "scenario".into()))
            .profile(match self.profile {
                ProfileFile::Native => Profile::Native,
                ProfileFile::GreedyPerspectives => Profile::GreedyPerspectives,
            })
            .lattice(self.lattice.into())
            .render_scale(self.render_scale.unwrap_or(gltf::DEFAULT_RENDER_SCALE));
        for m in sw.meshes.into_iter().chain(inline) {
            b = b.mesh(m);
        }
        let mut warnings: Vec<String> = sw.warnings.iter().map(|w| format!("{}: {w}", path.display())).collect();
        let (mut scene_actors, mut scene_drones) = (Vec::new(), Vec::new());
        match self.actors {
            None => {
                scene_actors = vec![true; sw.actors.len()];
                for a in sw.actors {
                    b = b.actor(a);
                }
            }
            Some(list) => {
                let mut from_scene = sw.actors.into_iter();
                let mut files = SceneFiles::default();
                for (i, a) in list.into_iter().enumerate() {
                    let field = format!("actors[{i}]");
                    scene_actors.push(!own(&a));
                    b = b.actor(if a.file.is_some() {
                        let (spec, w) = files.actor(base_dir, &field, &a, sw.time)?;
                        warnings.extend(w);
                        spec
                    } else if a.shape.is_some() {
                        inline_actor(&field, a)?
                    } else {
                        from_scene.next().expect("one scene actor per scene role")
                    });
                }
            }
        }
        match self.drones {
            None => {
                scene_drones = vec![true; sw.drones.len()];
                for d in sw.drones {
                    b = b.drone(d);
                }
            }
            Some(list) => {
                let mut from_scene = sw.drones.into_iter();
                for (i, d) in list.into_iter().enumerate() {
                    let scene = matches!(d.camera, CameraRef::Node(_));
                    scene_drones.push(scene);
                    b = b.drone(if scene {
                        from_scene.next().expect("one scene drone per scene role")
                    } else {
                        native_drone(&format!("drones[{i}]"), d)?
                    });
                }
            }
        }
        let world = b.build()?;
        if let Some(p) = &self.planner {
            p.validate().map_err(|e| e.at("planner"))?;
        }
        let source = SceneSource {
            file: path,
            cell_size: set.cell_size,
            margin: set.margin,
            start: sw.start,
            actors: sw.actor_roles,
            drones: sw.drone_roles,
            height_map: self.height_map.is_some(),
            scene_meshes,
            scene_actors,
            scene_drones,
        };
        Ok(Scenario { world, planner: self.planner, source: Some(source), geo, warnings })
    }

    /// The file for a scenario, with the height map inline (self-contained);
    /// a scenario from a scene file names it (`set.file`, relative to
    /// `out_dir` when given) and its roles, no geometry copied.
    pub fn from_scenario(s: &Scenario) -> Self {
        Self::from_scenario_at(s, None)
    }

    /// [`ScenarioFile::from_scenario`] for a file to be written in `out_dir`.
    pub fn from_scenario_at(s: &Scenario, out_dir: Option<&Path>) -> Self {
        let w = &s.world;
        let m = w.map();
        let heights = (0..m.nx()).map(|i| (0..m.ny()).map(|j| m.height(i, j)).collect()).collect();
        let height_map = HeightMapFile {
            cell_size: m.cell_size(),
            origin: m.origin().to_array(),
            layout: Layout::Xy,
            height_scale: 1.0,
            heights: Some(heights),
            npy: None,
            csv: None,
        };
        let mesh_file = |mesh: &SetMesh| MeshFile {
            name: Some(mesh.name.clone()),
            vertices: mesh.vertices.iter().map(|v| v.to_array()).collect(),
            triangles: mesh.triangles.clone(),
        };
        let profile = match w.profile() {
            Profile::Native => ProfileFile::Native,
            Profile::GreedyPerspectives => ProfileFile::GreedyPerspectives,
        };
        let limits = |l: &MotionLimits| LimitsFile {
            max_speed: l.max_speed,
            max_yaw_rate: l.max_yaw_rate,
            max_acceleration: (l.max_acceleration != crate::world::DEFAULT_MAX_ACCELERATION)
                .then_some(l.max_acceleration),
            max_yaw_acceleration: (l.max_yaw_acceleration != crate::world::DEFAULT_MAX_YAW_ACCELERATION)
                .then_some(l.max_yaw_acceleration),
        };
        if let Some(src) = &s.source {
            let inline: Vec<MeshFile> = w.set().meshes()[src.scene_meshes..].iter().map(mesh_file).collect();
            return ScenarioFile {
                format: FORMAT_TAG.into(),
                version: SCHEMA_VERSION,
                name: Some(w.name().to_string()),
                profile,
                time: Some(TimeFile {
                    horizon: Some(w.time().horizon),
                    step: Some(w.time().step),
                    start: Some(src.start),
                }),
                height_map: src.height_map.then_some(height_map),
                set: Some(SetFile {
                    file: Some(relative_path(&src.file, out_dir)),
                    cell_size: src.cell_size,
                    margin: src.margin,
                    meshes: inline,
                }),
                lattice: w.requested_lattice().into(),
                render_scale: Some(w.render_scale()),
                actors: Some({
                    let mut roles = src.actors.iter();
                    w.actors()
                        .iter()
                        .zip(&src.scene_actors)
                        .map(|(a, &scene)| match if scene { roles.next() } else { None } {
                            Some(r) => ActorFile {
                                name: r.name.clone(),
                                node: Some(r.node.clone()),
                                faces: r.faces,
                                safety_radius: r.safety_radius,
                                ..ActorFile::default()
                            },
                            None => inline_actor_file(a),
                        })
                        .collect()
                }),
                drones: Some({
                    let mut roles = src.drones.iter();
                    w.drones()
                        .iter()
                        .zip(&src.scene_drones)
                        .map(|(d, &scene)| match if scene { roles.next() } else { None } {
                            Some(r) => DroneFile {
                                name: r.name.clone(),
                                start: None,
                                camera: CameraRef::Node(r.camera.clone()),
                                image: r.image,
                                limits: Some(limits(&r.limits)),
                                safety_radius: Some(r.safety_radius),
                            },
                            None => native_drone_file(d, &limits),
                        })
                        .collect()
                }),
                planner: s.planner.clone(),
                geo: s.geo.map(GeoFile::from),
            };
        }
        let meshes: Vec<MeshFile> = w.set().meshes().iter().map(mesh_file).collect();
        ScenarioFile {
            format: FORMAT_TAG.into(),
            version: SCHEMA_VERSION,
            name: Some(w.name().to_string()),
            profile,
            time: Some(TimeFile { horizon: Some(w.time().horizon), step: Some(w.time().step), start: None }),
            height_map: Some(height_map),
            set: (!meshes.is_empty()).then(|| SetFile { meshes, ..SetFile::default() }),
            lattice: w.requested_lattice().into(),
            render_scale: Some(w.render_scale()),
            actors: Some(w.actors().iter().map(inline_actor_file).collect()),
            drones: Some(w.drones().iter().map(|d| native_drone_file(d, &limits)).collect()),
            planner: s.planner.clone(),
            geo: s.geo.map(GeoFile::from),
        }
    }
}

/// `target` as a path relative to `dir` (both made absolute), with `/`
/// separators; as given when `dir` is `None` or no relative path exists.
fn relative_path(target: &Path, dir: Option<&Path>) -> String {
    let plain = || target.to_string_lossy().replace('\\', "/");
    let Some(dir) = dir else { return plain() };
    let (Ok(t), Ok(d)) = (
        std::path::absolute(target),
        std::path::absolute(if dir.as_os_str().is_empty() { Path::new(".") } else { dir }),
    ) else {
        return plain();
    };
    fn norm(p: &Path) -> Vec<std::path::Component<'_>> {
        let mut out: Vec<std::path::Component<'_>> = Vec::new();
        for c in p.components() {
            match c {
                std::path::Component::CurDir => {}
                std::path::Component::ParentDir if matches!(out.last(), Some(std::path::Component::Normal(_))) => {
                    out.pop();
                }
                other => out.push(other),
            }
        }
        out
    }
    let (t, d) = (norm(&t), norm(&d));
    let common = t.iter().zip(&d).take_while(|(a, b)| a == b).count();
    if common == 0 {
        return plain();
    }
    let mut rel = PathBuf::new();
    for _ in common..d.len() {
        rel.push("..");
    }
    for c in &t[common..] {
        rel.push(c.as_os_str());
    }
    rel.to_string_lossy().replace('\\', "/")
}

/// An actor written out whole (its shape inline).
fn inline_actor_file(a: &crate::world::Actor) -> ActorFile {
    ActorFile {
        name: Some(a.name().to_string()),
        shape: Some(ShapeFile::from_shape(a.shape())),
        trajectory: Some(a.trajectory().iter().map(|p| [p.x, p.y, p.yaw]).collect()),
        placements: a.placements().map(|p| p.iter().map(placement_row).collect()),
        safety_radius: a.safety_radius(),
        ..ActorFile::default()
    }
}

/// A drone written out as a native block.
fn native_drone_file(d: &Drone, limits: &dyn Fn(&MotionLimits) -> LimitsFile) -> DroneFile {
    DroneFile {
        name: Some(d.name.clone()),
        start: Some([d.start.x, d.start.y, d.start.z, d.start.yaw]),
        camera: CameraRef::Intrinsics(CameraFile::from_camera(&d.camera)),
        image: None,
        limits: Some(limits(&d.limits)),
        safety_radius: (d.safety_radius != 0.0).then_some(d.safety_radius),
    }
}

/// A native actor block (`shape`, `trajectory` or `placements`).
fn inline_actor(field: &str, a: ActorFile) -> Result<ActorSpec> {
    for (key, given) in [("time_offset", a.time_offset.is_some()), ("loop", a.looped)] {
        if given {
            return Err(Error::invalid(
                format!("{field}.{key}"),
                "given",
                "only applies to an actor with its own `file`",
            ));
        }
    }
    let shape = a.shape.ok_or_else(|| missing(field, "shape"))?;
    let placements = match &a.placements {
        None => None,
        Some(rows) => Some(
            rows.iter()
                .enumerate()
                .map(|(k, r)| placement_of(&format!("{field}.placements[{k}]"), r))
                .collect::<Result<Vec<_>>>()?,
        ),
    };
    let trajectory = match (a.trajectory, &placements) {
        (Some(t), _) => t.iter().map(|&[x, y, yaw]| Pose2::new(x, y, yaw)).collect(),
        (None, Some(p)) => p.iter().map(placement_pose).collect(),
        (None, None) => return Err(missing(field, "trajectory")),
    };
    Ok(ActorSpec {
        name: a.name,
        shape: shape.into_shape(),
        trajectory,
        extend: match a.extend {
            ExtendFile::Exact => TrajectoryExtend::Exact,
            ExtendFile::HoldLast => TrajectoryExtend::HoldLast,
        },
        safety_radius: a.safety_radius,
        placements,
    })
}

/// A native drone block (`start`, `camera` intrinsics, `limits`).
fn native_drone(field: &str, d: DroneFile) -> Result<Drone> {
    let CameraRef::Intrinsics(camera) = d.camera else { unreachable!("callers pass camera blocks only") };
    if d.image.is_some() {
        return Err(Error::invalid(format!("{field}.image"), "given", "only applies to a scene camera"));
    }
    let [x, y, z, yaw] = d.start.ok_or_else(|| missing(field, "start"))?;
    let limits = d.limits.ok_or_else(|| missing(field, "limits"))?;
    Ok(Drone {
        name: d.name.unwrap_or_default(),
        start: DronePose::new(x, y, z, yaw),
        camera: camera.to_camera(),
        limits: limits.to_limits(),
        safety_radius: d.safety_radius.unwrap_or(0.0),
    })
}

/// The glTF files a scenario's actors come from, each loaded once.
#[derive(Default)]
struct SceneFiles(std::collections::HashMap<PathBuf, gltf::Scene>);

impl SceneFiles {
    /// Actor `a` from its own `file` over the world's steps `time`, and the
    /// file's warnings about it.
    fn actor(
        &mut self,
        base_dir: &Path,
        field: &str,
        a: &ActorFile,
        time: TimeGrid,
    ) -> Result<(ActorSpec, Vec<String>)> {
        for (key, given) in [("shape", a.shape.is_some()), ("placements", a.placements.is_some())] {
            if given {
                return Err(Error::invalid(
                    format!("{field}.{key}"),
                    "given",
                    "an actor from its own `file` takes its geometry from the file (and its path from `trajectory`)",
                ));
            }
        }
        check::non_negative(&format!("{field}.safety_radius"), a.safety_radius)?;
        let path = base_dir.join(a.file.as_deref().expect("an actor with a file"));
        let scene = match self.0.entry(path.clone()) {
            std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
            std::collections::hash_map::Entry::Vacant(e) => e.insert(gltf::Scene::load(&path)?),
        };
        let mut trajectory: Option<Vec<Pose2>> =
            a.trajectory.as_ref().map(|t| t.iter().map(|&[x, y, yaw]| Pose2::new(x, y, yaw)).collect());
        if let Some(t) = &mut trajectory
            && a.extend == ExtendFile::HoldLast
            && !t.is_empty()
            && t.len() < time.horizon
        {
            let last = *t.last().expect("non-empty");
            t.resize(time.horizon, last);
        }
        let role = gltf::ActorRole {
            name: a.name.clone(),
            node: String::new(),
            faces: a.faces,
            safety_radius: a.safety_radius,
        };
        let clip =
            gltf::Clip { time, offset: a.time_offset.unwrap_or(0.0), looped: a.looped, path: trajectory.as_deref() };
        let (spec, _, warnings) = scene.clip_actor(a.node.as_deref(), &role, &clip).map_err(|e| {
            if e.file().is_some() {
                e
            } else if e.field().starts_with("nodes[") || e.field().starts_with("skins[") {
                e.in_file(&path)
            } else {
                e.at(field)
            }
        })?;
        let shown = path.display();
        Ok((spec, warnings.into_iter().map(|w| format!("{shown}: {w}")).collect()))
    }
}

impl ShapeFile {
    fn into_shape(self) -> ActorShape {
        match self {
            ShapeFile::Box { length, width, height, faces } => ActorShape::Box {
                length,
                width,
                height,
                faces: match faces {
                    BoxFacesFile::Sides => BoxFaces::Sides,
                    BoxFacesFile::Triangles => BoxFaces::Triangles,
                    BoxFacesFile::GreedyPerspectives => BoxFaces::GreedyPerspectives,
                },
            },
            ShapeFile::Cylinder { sides, radius, height } => ActorShape::Cylinder { sides, radius, height },
            ShapeFile::Mesh { vertices, triangles, faces } => {
                ActorShape::Mesh { vertices: vertices.into_iter().map(DVec3::from_array).collect(), triangles, faces }
            }
            ShapeFile::DeformingMesh { frames, triangles, faces, face_names } => {
                ActorShape::Deforming(std::sync::Arc::new(DeformingMesh {
                    frames: frames.into_iter().map(|f| f.into_iter().map(DVec3::from_array).collect()).collect(),
                    triangles,
                    faces,
                    face_names,
                }))
            }
        }
    }

    fn from_shape(s: &ActorShape) -> Self {
        match s {
            ActorShape::Box { length, width, height, faces } => ShapeFile::Box {
                length: *length,
                width: *width,
                height: *height,
                faces: match faces {
                    BoxFaces::Sides => BoxFacesFile::Sides,
                    BoxFaces::Triangles => BoxFacesFile::Triangles,
                    BoxFaces::GreedyPerspectives => BoxFacesFile::GreedyPerspectives,
                },
            },
            ActorShape::Cylinder { sides, radius, height } => {
                ShapeFile::Cylinder { sides: *sides, radius: *radius, height: *height }
            }
            ActorShape::Mesh { vertices, triangles, faces } => ShapeFile::Mesh {
                vertices: vertices.iter().map(|v| v.to_array()).collect(),
                triangles: triangles.clone(),
                faces: faces.clone(),
            },
            ActorShape::Deforming(m) => ShapeFile::DeformingMesh {
                frames: m.frames.iter().map(|f| f.iter().map(|v| v.to_array()).collect()).collect(),
                triangles: m.triangles.clone(),
                faces: m.faces.clone(),
                face_names: m.face_names.clone(),
            },
        }
    }
}

impl HeightMapFile {
    /// The height map. Errors about this block name `height_map.*` fields;
    /// errors inside a referenced `.npy` or CSV file name that file and the
    /// cell as the file shows it.
    fn load(&self, base_dir: &Path) -> Result<HeightMap> {
        let here = |e: Error| e.at("height_map");
        let sources = [self.heights.is_some(), self.npy.is_some(), self.csv.is_some()];
        let count = sources.iter().filter(|&&s| s).count();
        if count != 1 {
            return Err(here(Error::invalid(
                "",
                format!("{count} sources"),
                "give exactly one of `heights`, `npy` or `csv`",
            )));
        }
        crate::world::check::positive("height_scale", self.height_scale).map_err(here)?;
        // Missing files are the YAML's fault (the key names them); bad
        // content is the grid file's.
        let from_file = |key: &str, path: &Path, grid: Result<Grid>, csv: bool| -> Result<Grid> {
            let grid = grid.map_err(|e| if e.kind() == ErrorKind::Io { here(e.at(key)) } else { e })?;
            grid.check_heights(csv).map_err(|e| e.in_file(path))?;
            Ok(grid)
        };
        let grid = if let Some(rows) = &self.heights {
            let cols = rows.first().map_or(0, Vec::len);
            if rows.is_empty() || cols == 0 {
                return Err(here(Error::invalid("heights", "[]", "needs at least one row with one value")));
            }
            if let Some((r, row)) = rows.iter().enumerate().find(|(_, row)| row.len() != cols) {
                return Err(here(Error::invalid(
                    format!("heights[{r}]"),
                    format!("{} values", row.len()),
                    format!("expected {cols} like heights[0]"),
                )));
            }
            let grid = Grid { rows: rows.len(), cols, values: rows.concat(), lines: None };
            grid.check_heights(false).map_err(|e| here(e.at("heights")))?;
            grid
        } else if let Some(p) = &self.npy {
            let path = base_dir.join(p);
            from_file("npy", &path, grid::read_npy(&path), false)?
        } else {
            let path = base_dir.join(self.csv.as_ref().expect("one source"));
            from_file("csv", &path, grid::read_csv(&path, false), true)?
        };
        grid_to_map(&grid, self.layout, self.cell_size, DVec2::from_array(self.origin), self.height_scale).map_err(here)
    }
}

/// A grid as a height map: axis order, then scale to metres.
pub(crate) fn grid_to_map(grid: &Grid, layout: Layout, cell_size: f64, origin: DVec2, scale: f64) -> Result<HeightMap> {
    let (nx, ny) = match layout {
        Layout::Xy => (grid.rows, grid.cols),
        Layout::Yx => (grid.cols, grid.rows),
    };
    let mut heights = Vec::with_capacity(nx * ny);
    for i in 0..nx {
        for j in 0..ny {
            let v = match layout {
                Layout::Xy => grid.get(i, j),
                Layout::Yx => grid.get(j, i),
            };
            heights.push(v * scale);
        }
    }
    HeightMap::new(nx, ny, cell_size, origin, heights)
}
