//! glTF 2.0 scenes (`.gltf`, `.glb`) as worlds: the static set, actors from
//! animated nodes and drones from cameras. The rules are in
//! `examples/scenarios/FORMAT.md` ("glTF scenes").
//!
//! The `gltf` crate parses the JSON (and validates its references) and loads
//! the buffers; accessors are read here, with every offset, stride and count
//! checked against the buffer before anything is allocated for it, so that a
//! file claiming 10^8 triangles is refused by its numbers; the sizes a file
//! claims (buffers, accessors, the horizon it is sampled over times its
//! nodes) are checked against the memory budget (`crate::budget`) first.
//!
//! Axis mapping: vp4d (x, y, z) = glTF (x, -z, y). glTF is +Y up in metres;
//! the mapping is the one Blender's importer uses, so an exported scene lands
//! in Blender's own coordinates.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use glam::{DAffine3, DMat3, DMat4, DQuat, DVec2, DVec3};
use gltf::accessor::{DataType, Dimensions};
use gltf::animation::{Interpolation, Property};
use gltf::mesh::Mode;

use crate::budget::Estimate;
use crate::error::{Error, Result};
use crate::world::{
    ActorShape, ActorSpec, BoxFaces, Camera, Drone, DronePose, MAX_MESH_TRIANGLES, MAX_SET_TRIANGLES, MotionLimits,
    Pose2, SetMesh, TimeGrid, TrajectoryExtend, check, placement_pose,
};

/// Step between sampled times when neither the scenario nor the scene's
/// extras give one, seconds.
pub const DEFAULT_STEP: f64 = 0.5;
/// Planning-grid cell side of a scene without a height map, metres.
pub const DEFAULT_CELL_SIZE: f64 = 1.0;
/// Margin of the generated planning grid around the scene's ground bounds, metres.
pub const DEFAULT_MARGIN: f64 = 5.0;
/// Render scale of worlds made from scenes (4000 x 3000 renders at 400 x 300).
pub const DEFAULT_RENDER_SCALE: f64 = 0.1;
/// Default image size of a camera drone, pixels (width x height).
pub const DEFAULT_IMAGE: [u32; 2] = [4000, 3000];
/// Default motion limits of a camera drone: m/s and rad/s.
pub const DEFAULT_LIMITS: MotionLimits = crate::world::DEFAULT_LIMITS;
/// Default safety radius of a camera drone, metres.
pub const DEFAULT_DRONE_SAFETY_RADIUS: f64 = 0.5;
/// Sides of a `faces: cylinder` proxy.
pub const PROXY_CYLINDER_SIDES: u32 = 12;

/// vp4d (x, y, z) = glTF (x, -z, y).
const AXES: DMat4 = DMat4::from_cols_array(&[
    1.0, 0.0, 0.0, 0.0, //
    0.0, 0.0, 1.0, 0.0, //
    0.0, -1.0, 0.0, 0.0, //
    0.0, 0.0, 0.0, 1.0,
]);

/// A glTF point in vp4d's frame.
pub fn to_vp4d(p: DVec3) -> DVec3 {
    DVec3::new(p.x, -p.z, p.y)
}

/// What a node's `extras.vp4d.role` (or an ancestor's, the nearest wins) makes it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// A moving actor (mesh nodes).
    Actor,
    /// Static set geometry, posed at the start time.
    Set,
    /// Left out of the world.
    Ignore,
    /// A drone (camera nodes).
    Drone,
}

/// How an actor's coverage faces are made from its node's mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FacesMode {
    /// The mesh itself, one face per triangle (the default of rigid and
    /// morphing meshes; a morphing one is deformed at every step).
    #[default]
    Mesh,
    /// The mesh itself, coplanar triangles grouped into one face (coplanar
    /// in the first step's pose for a deforming mesh).
    MeshGrouped,
    /// Body parts (skinned meshes; their default): each triangle belongs to
    /// the joint with the largest summed weight over its three vertices, one
    /// face per joint that has triangles, named after the joint's node
    /// (`joint<i>` when nameless), deformed at every step.
    Parts,
    /// A box fitted to the mesh's bounds.
    Box,
    /// A 12-sided cylinder fitted to the mesh's bounds.
    Cylinder,
}

/// One actor of a scene: which node, and how its faces are made.
#[derive(Debug, Clone, PartialEq)]
pub struct ActorRole {
    /// Display name; the node's name when `None`.
    pub name: Option<String>,
    /// The node's name.
    pub node: String,
    /// Face mode; `None` picks [`FacesMode::Parts`] for skinned meshes and
    /// [`FacesMode::Mesh`] for the others.
    pub faces: Option<FacesMode>,
    /// Metres drones keep clear of.
    pub safety_radius: f64,
}

/// One drone of a scene: which camera node, and what the file does not say.
#[derive(Debug, Clone, PartialEq)]
pub struct DroneRole {
    /// Display name; the camera node's name when `None`.
    pub name: Option<String>,
    /// The camera node's name.
    pub camera: String,
    /// Image `[width, height]` in pixels; default: height 3000 and width from
    /// the camera's aspect ratio (4000 without one).
    pub image: Option<[u32; 2]>,
    /// Motion limits.
    pub limits: MotionLimits,
    /// Metres.
    pub safety_radius: f64,
}

/// How a scenario uses a scene file; `None` fields take the scene's extras,
/// then the defaults.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SceneOptions {
    /// Seconds per step.
    pub step: Option<f64>,
    /// Steps.
    pub horizon: Option<usize>,
    /// Scene time of step 0, seconds.
    pub start: Option<f64>,
    /// Actors; `None`: every moving mesh node (see FORMAT.md).
    pub actors: Option<Vec<ActorRole>>,
    /// Drones; `None`: every camera node.
    pub drones: Option<Vec<DroneRole>>,
}

/// How [`Scene::clip_actor`] plays a character in another world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clip<'a> {
    /// The world's steps.
    pub time: TimeGrid,
    /// The clip's time at step 0, seconds.
    pub offset: f64,
    /// Whether the clip repeats (first to last keyframe).
    pub looped: bool,
    /// One ground pose per step placing the character, or `None` to keep
    /// its own glTF world positions.
    pub path: Option<&'a [Pose2]>,
}

/// A scene turned into world parts, with the resolved roles that reproduce it.
#[derive(Debug, Clone)]
pub struct SceneWorld {
    /// Static meshes, world frame.
    pub meshes: Vec<SetMesh>,
    /// Actors, with placements.
    pub actors: Vec<ActorSpec>,
    /// Drones.
    pub drones: Vec<Drone>,
    /// Horizon and step.
    pub time: TimeGrid,
    /// Scene time of step 0.
    pub start: f64,
    /// Ground bounds (x, y) of the set, the actors over time and the cameras.
    pub ground: (DVec2, DVec2),
    /// The actor roles as resolved (every field explicit).
    pub actor_roles: Vec<ActorRole>,
    /// The drone roles as resolved.
    pub drone_roles: Vec<DroneRole>,
    /// Planning-grid cell size from the scene's extras, when it has one.
    pub extras_cell_size: Option<f64>,
    /// What the scene had that the world leaves out or changes, one line
    /// each (cameras that are not drones, camera roll, skin weights
    /// normalised), for `validate` and the loaders' warnings.
    pub warnings: Vec<String>,
}

/// Skin weights within this of 1 in sum are used as stored (a normalised
/// set rounded to f32); the others are divided by their sum.
const WEIGHT_SUM_TOLERANCE: f64 = 1e-6;

#[derive(Debug, Clone, Copy)]
enum Local {
    Matrix(DMat4),
    Trs { t: DVec3, r: DQuat, s: DVec3 },
}

#[derive(Debug, Clone)]
struct NodeDef {
    name: String,
    parent: Option<usize>,
    local: Local,
    mesh: Option<usize>,
    camera: Option<usize>,
    skin: Option<usize>,
    weights: Option<Vec<f64>>,
    role: Option<Role>,
    in_scene: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Target {
    T,
    R,
    S,
    W,
}

#[derive(Debug, Clone)]
struct Channel {
    node: usize,
    target: Target,
    interp: Interpolation,
    times: Vec<f64>,
    /// Flat values: `width` per key (three times as many for cubic splines:
    /// in-tangent, value, out-tangent).
    values: Vec<f64>,
    width: usize,
}

/// What [`Scene::actor`] and its helpers need of one actor: its node, the
/// node's decoded mesh, its role and face mode, whether it deforms, and the
/// scene sampled at the actor's steps (world matrices and times).
#[derive(Clone, Copy)]
struct ActorJob<'a> {
    n: usize,
    prims: &'a [Prim],
    role: &'a ActorRole,
    faces: FacesMode,
    deforms: bool,
    worlds: &'a [Vec<DMat4>],
    times: &'a [f64],
}

#[derive(Debug, Clone)]
struct Prim {
    positions: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    targets: Vec<Vec<DVec3>>,
    joints: Vec<[u32; 4]>,
    weights: Vec<[f64; 4]>,
}

/// A parsed glTF file: node graph, animations, buffers. Meshes are decoded
/// when a node that uses them is.
pub struct Scene {
    path: PathBuf,
    doc: gltf::Document,
    buffers: Vec<Vec<u8>>,
    nodes: Vec<NodeDef>,
    /// The scene's nodes, parents before children.
    order: Vec<usize>,
    channels: Vec<Channel>,
    /// Indices into `channels` per node (sampling looks a node's channels up
    /// once per node and step).
    by_node: Vec<Vec<usize>>,
    step: Option<f64>,
    cell_size: Option<f64>,
}

impl std::fmt::Debug for Scene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scene").field("path", &self.path).field("nodes", &self.nodes.len()).finish()
    }
}

fn node_field(nodes: &[NodeDef], n: usize) -> String {
    format!("nodes[{n}] {:?}", nodes[n].name)
}

/// Every primitive's POSITION accessor index is one the file has (what the
/// gltf crate's validator takes for granted).
fn check_positions(json: &gltf::json::Root) -> Result<()> {
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let position = gltf::json::validation::Checked::Valid(gltf::Semantic::Positions);
            if let Some(a) = prim.attributes.get(&position)
                && a.value() >= json.accessors.len()
            {
                return Err(Error::invalid(
                    format!("meshes[{m}].primitives[{p}].attributes.POSITION"),
                    a.value(),
                    format!("not a valid glTF 2.0 file: no such accessor (the file has {})", json.accessors.len()),
                ));
            }
        }
    }
    Ok(())
}

/// `extras.vp4d` of a glTF object, parsed.
fn vp4d_extras(extras: &gltf::json::Extras, field: &str) -> Result<Option<serde_json::Map<String, serde_json::Value>>> {
    let Some(raw) = extras else { return Ok(None) };
    let v: serde_json::Value = serde_json::from_str(raw.get())
        .map_err(|e| Error::parse(format!("{field}.extras"), format!("not JSON: {e}")))?;
    match v.get("vp4d") {
        None => Ok(None),
        Some(serde_json::Value::Object(m)) => Ok(Some(m.clone())),
        Some(other) => Err(Error::invalid(format!("{field}.extras.vp4d"), other, "must be an object")),
    }
}

fn extras_number(m: &serde_json::Map<String, serde_json::Value>, key: &str, field: &str) -> Result<Option<f64>> {
    match m.get(key) {
        None => Ok(None),
        Some(v) => match v.as_f64() {
            Some(x) => check::positive(&format!("{field}.extras.vp4d.{key}"), x).map(Some),
            None => Err(Error::invalid(format!("{field}.extras.vp4d.{key}"), v, "must be a number")),
        },
    }
}

/// One accessor, checked against its buffer: read component by component.
struct Components<'a> {
    bytes: &'a [u8],
    stride: usize,
    count: usize,
    ncomp: usize,
    dtype: DataType,
    normalized: bool,
    /// Byte offset of a matrix column (mat2/mat3 columns of 1- and 2-byte
    /// types are padded to 4 bytes).
    column: usize,
    rows: usize,
}

impl Components<'_> {
    fn get(&self, i: usize, c: usize) -> f64 {
        let size = self.dtype.size();
        let (col, row) = (c / self.rows, c % self.rows);
        let at = i * self.stride + col * self.column + row * size;
        let b = &self.bytes[at..at + size];
        let n = self.normalized;
        match self.dtype {
            DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            DataType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            DataType::U16 => {
                let v = u16::from_le_bytes([b[0], b[1]]) as f64;
                if n { v / 65535.0 } else { v }
            }
            DataType::I16 => {
                let v = i16::from_le_bytes([b[0], b[1]]) as f64;
                if n { (v / 32767.0).max(-1.0) } else { v }
            }
            DataType::U8 => {
                let v = b[0] as f64;
                if n { v / 255.0 } else { v }
            }
            DataType::I8 => {
                let v = b[0] as i8 as f64;
                if n { (v / 127.0).max(-1.0) } else { v }
            }
        }
    }
}

fn dims(d: Dimensions) -> (usize, usize) {
    // (components, rows per column)
    match d {
        Dimensions::Scalar => (1, 1),
        Dimensions::Vec2 => (2, 2),
        Dimensions::Vec3 => (3, 3),
        Dimensions::Vec4 => (4, 4),
        Dimensions::Mat2 => (4, 2),
        Dimensions::Mat3 => (9, 3),
        Dimensions::Mat4 => (16, 4),
    }
}

impl Scene {
    /// Parses a `.gltf` or `.glb` file and loads its buffers (external files
    /// relative to it, data URIs, the GLB binary chunk). Meshes are decoded
    /// later, node by node.
    pub fn load(path: &Path) -> Result<Scene> {
        let bytes = crate::budget::read_file(path)?;
        // The gltf crate (1.4) does not check all that it indexes or
        // unwraps. The cases known (a GLB length under its header, a
        // POSITION accessor index, an animation target's node and path) are
        // checked before it gets there; any other panic it raises ends here:
        // a malformed file must be an error, not a host program's crash.
        let loaded = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| Self::from_slice(&bytes, path)));
        match loaded {
            Ok(r) => r.map_err(|e| e.in_file(path)),
            Err(panic) => {
                let why = panic
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| panic.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "an internal check failed".into());
                Err(Error::parse(
                    "",
                    format!("not a valid glTF 2.0 file: it refers to objects it does not have ({why})"),
                )
                .in_file(path))
            }
        }
    }

    fn from_slice(bytes: &[u8], path: &Path) -> Result<Scene> {
        // The gltf crate (1.4) subtracts the GLB header's size from the
        // length the header declares without checking it first.
        if bytes.starts_with(b"glTF")
            && let Some(len) = bytes.get(8..12).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            && len < 12
        {
            return Err(Error::parse(
                "",
                format!(
                    "not a valid glTF 2.0 file: its GLB header declares a length of {len} bytes, less than the 12 of the header itself"
                ),
            ));
        }
        if bytes.starts_with(b"glTF") {
            check_glb_lengths(bytes)?;
        }
        let bad = |e: gltf::Error| Error::parse("", format!("not a valid glTF 2.0 file: {e}"));
        let g = gltf::Gltf::from_slice_without_validation(bytes).map_err(bad)?;
        // The crate's validator reads each primitive's POSITION accessor
        // before it has checked the index: check it first.
        let json = g.document.into_json();
        check_positions(&json)?;
        let doc = gltf::Document::from_json(json).map_err(bad)?;
        let base = path.parent().unwrap_or(Path::new("."));
        if let Some(ext) = doc.extensions_required().next() {
            return Err(Error::unsupported("extensionsRequired", format!("extension {ext:?} is not supported")));
        }
        // The buffers' claimed sizes against the budget before any is loaded.
        let mut estimate = Estimate::new();
        for b in doc.buffers() {
            estimate.add(format!("buffers[{}].byteLength", b.index()), b.length(), "of buffers", b.length() as f64);
        }
        estimate.check("loading the scene's buffers")?;
        // Name a missing external buffer file by its buffer and uri; one
        // that is not a regular file (a device would never end) or is over
        // the budget is refused before the gltf crate reads it. Then each
        // buffer's byteLength is held to what its source has (the GLB's BIN
        // chunk, a data URI's text, the file), before any is decoded or read.
        for b in doc.buffers() {
            let field = format!("buffers[{}]", b.index());
            let (have, source) = match b.source() {
                gltf::buffer::Source::Bin => {
                    (g.blob.as_ref().map_or(0, |x| x.len() as u64), "the GLB's BIN chunk".to_string())
                }
                gltf::buffer::Source::Uri(uri) => match buffer_source(base, uri) {
                    BufferSource::Data(text) => (data_uri_capacity(text), "its data URI".to_string()),
                    BufferSource::Other => continue,
                    BufferSource::NotUtf8 => {
                        return Err(Error::invalid(
                            format!("{field}.uri"),
                            uri,
                            "its percent-escapes do not decode to UTF-8 text",
                        ));
                    }
                    BufferSource::File(file) => {
                        let meta = std::fs::metadata(&file).map_err(|e| {
                            Error::invalid(format!("{field}.uri"), uri, format!("cannot read {}: {e}", file.display()))
                        })?;
                        crate::budget::check_file(&file).map_err(|e| {
                            if e.kind() == crate::ErrorKind::TooLarge {
                                e
                            } else {
                                Error::invalid(format!("{field}.uri"), uri, e.message().to_string())
                            }
                        })?;
                        (meta.len(), format!("file {}", file.display()))
                    }
                },
            };
            // The gltf crate pads what it loads to a multiple of 4 bytes.
            let have = have.div_ceil(4) * 4;
            if b.length() as u64 > have {
                return Err(Error::parse(
                    format!("{field}.byteLength"),
                    format!("exceeds the {have} bytes of {source}: the buffer is shorter than its byteLength"),
                )
                .with_value(b.length()));
            }
        }
        let buffers = gltf::import_buffers(&doc, Some(base), g.blob).map_err(|e| match e {
            gltf::Error::BufferLength { buffer, expected, actual } => Error::invalid(
                format!("buffers[{buffer}]"),
                format!("{actual} bytes"),
                format!("shorter than its byteLength ({expected} bytes)"),
            ),
            gltf::Error::Io(e) => Error::invalid("buffers", "external file", format!("cannot load a buffer: {e}")),
            other => Error::invalid("buffers", "uri", format!("cannot load a buffer: {other}")),
        })?;
        let buffers: Vec<Vec<u8>> = buffers.into_iter().map(|d| d.0).collect();

        let mut nodes: Vec<NodeDef> = Vec::new();
        for n in doc.nodes() {
            let name = n.name().map(str::to_string).unwrap_or_else(|| format!("node{}", n.index()));
            let local = match n.transform() {
                gltf::scene::Transform::Matrix { matrix } => {
                    Local::Matrix(DMat4::from_cols_array_2d(&matrix.map(|c| c.map(f64::from))))
                }
                gltf::scene::Transform::Decomposed { translation, rotation, scale } => Local::Trs {
                    t: DVec3::from_array(translation.map(f64::from)),
                    // glTF asks for unit quaternions; exporters round them.
                    r: DQuat::from_array(rotation.map(f64::from)).normalize(),
                    s: DVec3::from_array(scale.map(f64::from)),
                },
            };
            let field = format!("nodes[{}] {name:?}", n.index());
            let role = match vp4d_extras(n.extras(), &field)? {
                None => None,
                Some(m) => match m.get("role") {
                    None => None,
                    Some(v) => Some(match v.as_str() {
                        Some("actor") => Role::Actor,
                        Some("set") => Role::Set,
                        Some("ignore") => Role::Ignore,
                        Some("drone") => Role::Drone,
                        _ => {
                            return Err(Error::invalid(
                                format!("{field}.extras.vp4d.role"),
                                v,
                                "expected \"actor\", \"set\", \"ignore\" or \"drone\"",
                            ));
                        }
                    }),
                },
            };
            nodes.push(NodeDef {
                name,
                parent: None,
                local,
                mesh: n.mesh().map(|m| m.index()),
                camera: n.camera().map(|c| c.index()),
                skin: n.skin().map(|s| s.index()),
                weights: n.weights().map(|w| w.iter().map(|&x| x as f64).collect()),
                role,
                in_scene: false,
            });
        }
        for n in doc.nodes() {
            for c in n.children() {
                if let Some(p) = nodes[c.index()].parent {
                    return Err(Error::invalid(
                        format!("nodes[{}].children", n.index()),
                        c.index(),
                        format!("node {} already has a parent (nodes[{p}]): the hierarchy must be a tree", c.index()),
                    ));
                }
                nodes[c.index()].parent = Some(n.index());
            }
        }
        // Local transforms must be finite (a NaN would poison every pose below it).
        for (i, n) in nodes.iter().enumerate() {
            let finite = match n.local {
                Local::Matrix(m) => m.is_finite(),
                Local::Trs { t, r, s } => t.is_finite() && r.is_finite() && s.is_finite(),
            };
            if !finite {
                return Err(Error::invalid(
                    node_field(&nodes, i),
                    "NaN or infinite",
                    "the node's transform must be finite",
                ));
            }
        }

        let scene = doc.default_scene().or_else(|| doc.scenes().next());
        let roots: Vec<usize> = match &scene {
            Some(s) => s.nodes().map(|n| n.index()).collect(),
            None => (0..nodes.len()).filter(|&i| nodes[i].parent.is_none()).collect(),
        };
        let mut order = Vec::new();
        let mut stack: Vec<usize> = roots.iter().rev().copied().collect();
        while let Some(n) = stack.pop() {
            if nodes[n].in_scene {
                return Err(Error::invalid(node_field(&nodes, n), "cycle", "the node hierarchy has a cycle"));
            }
            if let Some(p) = nodes[n].parent
                && !nodes[p].in_scene
            {
                return Err(Error::invalid(
                    "scenes",
                    n,
                    format!("node {n} is listed as a root but has a parent (nodes[{p}])"),
                ));
            }
            nodes[n].in_scene = true;
            order.push(n);
            let children: Vec<usize> = doc.nodes().nth(n).expect("valid index").children().map(|c| c.index()).collect();
            stack.extend(children.into_iter().rev());
        }

        let (mut step, mut cell_size) = (None, None);
        if let Some(s) = &scene {
            let field = format!("scenes[{}]", s.index());
            if let Some(m) = vp4d_extras(s.extras(), &field)? {
                step = extras_number(&m, "step", &field)?;
                cell_size = extras_number(&m, "cell_size", &field)?;
            }
        }

        let by_node = vec![Vec::new(); nodes.len()];
        let mut scene = Scene {
            path: path.to_path_buf(),
            doc,
            buffers,
            nodes,
            order,
            channels: Vec::new(),
            by_node,
            step,
            cell_size,
        };
        scene.channels = scene.read_channels()?;
        for (k, c) in scene.channels.iter().enumerate() {
            scene.by_node[c.node].push(k);
        }
        Ok(scene)
    }

    /// Checks an accessor against its buffer view and buffer; `max` bounds
    /// its count before anything is read.
    fn components(&self, acc: &gltf::Accessor, field: &str, max: usize) -> Result<Components<'_>> {
        if acc.sparse().is_some() {
            return Err(Error::unsupported(field, format!("accessors[{}] is sparse: not supported", acc.index())));
        }
        let count = acc.count();
        let (ncomp, rows) = dims(acc.dimensions());
        // Decoded, every component takes an f64: a claim over the budget is
        // refused from the count alone, before the caps and buffer checks.
        let (task, what) =
            (format!("reading accessors[{}]", acc.index()), format!("of accessors[{}] decoded", acc.index()));
        crate::budget::check_one(&task, field, format!("count {count}"), &what, count as f64 * ncomp as f64 * 8.0)?;
        if count > max {
            return Err(Error::invalid(
                field,
                format!("count {count}"),
                format!("accessors[{}] claims more elements than vp4d accepts here ({max})", acc.index()),
            ));
        }
        let size = acc.data_type().size();
        let column = if matches!(acc.dimensions(), Dimensions::Mat2 | Dimensions::Mat3) {
            (rows * size).div_ceil(4) * 4
        } else {
            rows * size
        };
        let elem = column * (ncomp / rows);
        let Some(view) = acc.view() else {
            return Err(Error::unsupported(field, format!("accessors[{}] has no bufferView", acc.index())));
        };
        let buf = &self.buffers[view.buffer().index()];
        let stride = view.stride().unwrap_or(elem);
        let bad = |why: String| Error::invalid(field, format!("accessors[{}]", acc.index()), why);
        if stride < elem {
            return Err(bad(format!("byteStride {stride} is smaller than an element ({elem} bytes)")));
        }
        let view_end = view.offset().checked_add(view.length()).filter(|&e| e <= buf.len()).ok_or_else(|| {
            bad(format!(
                "bufferViews[{}] (offset {}, length {}) runs past the end of buffers[{}] ({} bytes)",
                view.index(),
                view.offset(),
                view.length(),
                view.buffer().index(),
                buf.len()
            ))
        })?;
        let start = view
            .offset()
            .checked_add(acc.offset())
            .ok_or_else(|| bad(format!("byteOffset {} overflows", acc.offset())))?;
        let need = if count == 0 { Some(0) } else { (count - 1).checked_mul(stride).and_then(|n| n.checked_add(elem)) }
            .and_then(|n| n.checked_add(start));
        match need {
            Some(end) if end <= view_end => {}
            _ => {
                return Err(bad(format!(
                    "{count} elements of {elem} bytes (stride {stride}) at offset {} do not fit in bufferViews[{}] ({} bytes)",
                    acc.offset(),
                    view.index(),
                    view.length()
                )));
            }
        }
        Ok(Components {
            bytes: &buf[start..view_end],
            stride,
            count,
            ncomp,
            dtype: acc.data_type(),
            normalized: acc.normalized(),
            column,
            rows,
        })
    }

    fn read_floats(&self, acc: &gltf::Accessor, field: &str, max: usize) -> Result<(Vec<f64>, usize)> {
        let c = self.components(acc, field, max)?;
        let mut out = Vec::with_capacity(c.count * c.ncomp);
        for i in 0..c.count {
            for k in 0..c.ncomp {
                let v = c.get(i, k);
                if !v.is_finite() {
                    return Err(Error::invalid(format!("{field}[{i}][{k}]"), v, "must be a finite number"));
                }
                out.push(v);
            }
        }
        Ok((out, c.ncomp))
    }

    fn read_vec3(&self, acc: &gltf::Accessor, field: &str, max: usize) -> Result<Vec<DVec3>> {
        if acc.dimensions() != Dimensions::Vec3 {
            return Err(Error::invalid(field, format!("{:?}", acc.dimensions()), "expected VEC3"));
        }
        let (v, _) = self.read_floats(acc, field, max)?;
        Ok(v.chunks_exact(3).map(|c| DVec3::new(c[0], c[1], c[2])).collect())
    }

    fn read_channels(&self) -> Result<Vec<Channel>> {
        let mut out: Vec<Channel> = Vec::new();
        let mut seen = std::collections::HashSet::new();
        for anim in self.doc.animations() {
            for ch in anim.channels() {
                let field = format!("animations[{}].channels[{}]", anim.index(), ch.index());
                // `Target::node` unwraps: check the index against the nodes first.
                let raw = self.doc.as_json().animations[anim.index()].channels[ch.index()].target.node.value();
                if raw >= self.doc.nodes().len() {
                    return Err(Error::invalid(
                        format!("{field}.target.node"),
                        raw,
                        format!("no such node (the file has {})", self.doc.nodes().len()),
                    ));
                }
                // Nor is the target's path checked by the crate's validator,
                // and `property` unwraps it.
                let path = &self.doc.as_json().animations[anim.index()].channels[ch.index()].target.path;
                if !matches!(path, gltf::json::validation::Checked::Valid(_)) {
                    return Err(Error::invalid(
                        format!("{field}.target.path"),
                        "not a glTF property",
                        "expected \"translation\", \"rotation\", \"scale\" or \"weights\"",
                    ));
                }
                let node = ch.target().node().index();
                let target = match ch.target().property() {
                    Property::Translation => Target::T,
                    Property::Rotation => Target::R,
                    Property::Scale => Target::S,
                    Property::MorphTargetWeights => Target::W,
                };
                // One channel per node and property: the first animation's
                // (the clips of a file play together from scene time 0).
                if !seen.insert((node, target)) {
                    continue;
                }
                let s = ch.sampler();
                let sfield = format!("animations[{}].samplers[{}]", anim.index(), s.index());
                let input = s.input();
                if input.dimensions() != Dimensions::Scalar {
                    return Err(Error::invalid(
                        format!("{sfield}.input"),
                        format!("{:?}", input.dimensions()),
                        "expected SCALAR",
                    ));
                }
                let limit = MAX_SET_TRIANGLES;
                let (times, _) = self.read_floats(&input, &format!("{sfield}.input"), limit)?;
                if times.is_empty() {
                    return Err(Error::invalid(
                        format!("{sfield}.input"),
                        "[]",
                        "an animation sampler needs a keyframe",
                    ));
                }
                if let Some(k) = (1..times.len()).find(|&k| times[k] <= times[k - 1]) {
                    return Err(Error::invalid(
                        format!("{sfield}.input[{k}]"),
                        times[k],
                        format!("keyframe times must increase (the one before is {})", times[k - 1]),
                    ));
                }
                let (values, ncomp) =
                    self.read_floats(&s.output(), &format!("{sfield}.output"), limit.saturating_mul(4))?;
                let per_key = if s.interpolation() == Interpolation::CubicSpline { 3 } else { 1 };
                let width = match target {
                    Target::T | Target::S => 3,
                    Target::R => 4,
                    Target::W => values.len() / (times.len() * per_key).max(1),
                };
                if (target != Target::W && ncomp != width)
                    || width == 0
                    || values.len() != times.len() * per_key * width
                {
                    return Err(Error::invalid(
                        format!("{sfield}.output"),
                        format!("{} values", values.len()),
                        format!(
                            "expected {} keyframes x {per_key} x {width} components for {field} ({:?})",
                            times.len(),
                            ch.target().property()
                        ),
                    ));
                }
                out.push(Channel { node, target, interp: s.interpolation(), times, values, width });
            }
        }
        Ok(out)
    }

    /// The first and last keyframe time over every channel (0, 0 without animation).
    fn time_range(&self) -> (f64, f64) {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for c in &self.channels {
            lo = lo.min(c.times[0]);
            hi = hi.max(*c.times.last().expect("non-empty"));
        }
        if lo.is_finite() { (lo, hi) } else { (0.0, 0.0) }
    }

    /// The channels animating node `n`.
    fn channels_of(&self, n: usize) -> impl Iterator<Item = &Channel> + '_ {
        self.by_node[n].iter().map(|&c| &self.channels[c])
    }

    fn local_at(&self, n: usize, t: f64) -> DMat4 {
        let node = &self.nodes[n];
        let (mut tr, mut r, mut s) = match node.local {
            Local::Matrix(m) => {
                if !self.channels_of(n).any(|c| c.target != Target::W) {
                    return m;
                }
                let (s, r, t) = m.to_scale_rotation_translation();
                (t, r, s)
            }
            Local::Trs { t, r, s } => (t, r, s),
        };
        for c in self.channels_of(n) {
            let v = sample(c, t);
            match c.target {
                Target::T => tr = DVec3::new(v[0], v[1], v[2]),
                Target::S => s = DVec3::new(v[0], v[1], v[2]),
                Target::R => r = DQuat::from_xyzw(v[0], v[1], v[2], v[3]).normalize(),
                Target::W => {}
            }
        }
        DMat4::from_scale_rotation_translation(s, r, tr)
    }

    /// Every scene node's world matrix at scene time `t`, glTF frame.
    fn world_at(&self, t: f64) -> Vec<DMat4> {
        let mut w = vec![DMat4::IDENTITY; self.nodes.len()];
        for &n in &self.order {
            let local = self.local_at(n, t);
            w[n] = match self.nodes[n].parent {
                Some(p) => w[p] * local,
                None => local,
            };
        }
        w
    }

    fn morph_weights_at(&self, n: usize, targets: usize, t: f64) -> Vec<f64> {
        if let Some(c) = self.channels_of(n).find(|c| c.target == Target::W) {
            let mut v = sample(c, t);
            v.resize(targets, 0.0);
            return v;
        }
        let node = &self.nodes[n];
        let mesh_w = node.mesh.and_then(|m| self.doc.meshes().nth(m)).and_then(|m| m.weights().map(|w| w.to_vec()));
        let mut v =
            node.weights.clone().or_else(|| mesh_w.map(|w| w.into_iter().map(f64::from).collect())).unwrap_or_default();
        v.resize(targets, 0.0);
        v
    }

    fn role_of(&self, n: usize) -> Option<Role> {
        let mut at = Some(n);
        while let Some(i) = at {
            if let Some(r) = self.nodes[i].role {
                return Some(r);
            }
            at = self.nodes[i].parent;
        }
        None
    }

    fn moves(&self, n: usize) -> bool {
        let node = &self.nodes[n];
        if node.skin.is_some() || self.channels_of(n).any(|c| c.target == Target::W) {
            return true;
        }
        let mut at = Some(n);
        while let Some(i) = at {
            if self.channels_of(i).any(|c| c.target != Target::W) {
                return true;
            }
            at = self.nodes[i].parent;
        }
        false
    }

    fn find(&self, name: &str, field: &str, what: &str) -> Result<usize> {
        let hits: Vec<usize> = self.order.iter().copied().filter(|&n| self.nodes[n].name == name).collect();
        let mut sorted = hits.clone();
        sorted.sort_unstable();
        match sorted.as_slice() {
            [n] => Ok(*n),
            [] => Err(Error::invalid(field, name, format!("no {what} node of that name in the scene"))),
            many => Err(Error::invalid(field, name, format!("several nodes have that name ({many:?}): rename them"))),
        }
    }

    /// Decodes node `n`'s mesh. `held` is what the meshes decoded before it
    /// hold: this mesh's estimate joins it, and the sum is checked too, so
    /// that many nodes sharing one large mesh cannot add up past the budget.
    fn decode_mesh(&self, n: usize, held: &mut Estimate) -> Result<Vec<Prim>> {
        let m = self.nodes[n].mesh.expect("mesh node");
        let mesh = self.doc.meshes().nth(m).expect("validated index");
        let skinned = self.nodes[n].skin.is_some();
        let field = format!("{}.mesh", node_field(&self.nodes, n));
        // What decoding would hold, from the accessors' counts alone, before
        // anything is read: positions as f64 and as vectors (48 bytes a
        // vertex, morph targets alike; many targets may share one buffer
        // range, so only their sum bounds the memory), indices and triangles.
        let mut estimate = Estimate::new();
        for p in mesh.primitives() {
            let at = format!("{field}.primitives[{}]", p.index());
            let mut add = |f: String, a: &gltf::Accessor, what: &str, per: f64| {
                estimate.add(f, format!("count {}", a.count()), what, a.count() as f64 * per);
            };
            if let Some(a) = p.get(&gltf::Semantic::Positions) {
                add(format!("{at}.attributes.POSITION"), &a, "of vertex positions", 48.0);
            }
            if let Some(a) = p.indices() {
                add(format!("{at}.indices"), &a, "of indices and triangles", 8.0);
            }
            for (k, t) in p.morph_targets().enumerate() {
                match (t.positions(), p.get(&gltf::Semantic::Positions)) {
                    (Some(a), _) => add(format!("{at}.targets[{k}].POSITION"), &a, "of morph targets", 48.0),
                    // A target without positions is held as zeros, one per vertex.
                    (None, Some(a)) => add(format!("{at}.targets[{k}]"), &a, "of morph targets", 24.0),
                    (None, None) => {}
                }
            }
        }
        estimate.check("decoding the mesh")?;
        held.extend(&estimate);
        held.check("decoding the scene's meshes")?;
        // The triangle total, from the accessors' counts alone, before anything is read.
        let mut claimed = 0usize;
        for p in mesh.primitives() {
            let c = match p.indices() {
                Some(a) => a.count(),
                None => p.get(&gltf::Semantic::Positions).map_or(0, |a| a.count()),
            };
            claimed = claimed.saturating_add(c / 3);
        }
        if claimed > MAX_SET_TRIANGLES {
            return Err(Error::invalid(
                field,
                format!("{claimed} triangles"),
                format!("more than the {MAX_SET_TRIANGLES} set triangles vp4d accepts"),
            ));
        }
        let mut out = Vec::new();
        for p in mesh.primitives() {
            let field = format!("{field}.primitives[{}]", p.index());
            out.push(self.decode_primitive(&p, &field, skinned)?);
        }
        Ok(out)
    }

    fn decode_primitive(&self, p: &gltf::Primitive, field: &str, skinned: bool) -> Result<Prim> {
        let mode = p.mode();
        if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
            return Err(Error::unsupported(
                format!("{field}.mode"),
                format!("mode {mode:?} is not triangles: only TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN are read"),
            ));
        }
        let Some(pos) = p.get(&gltf::Semantic::Positions) else {
            return Err(Error::invalid(format!("{field}.attributes"), "no POSITION", "a primitive needs positions"));
        };
        let max_vertices = 3 * MAX_SET_TRIANGLES;
        let positions = self.read_vec3(&pos, &format!("{field}.attributes.POSITION"), max_vertices)?;
        let nv = positions.len();
        let index: Vec<u32> = match p.indices() {
            None => (0..nv as u32).collect(),
            Some(acc) => {
                let f = format!("{field}.indices");
                if acc.dimensions() != Dimensions::Scalar
                    || !matches!(acc.data_type(), DataType::U8 | DataType::U16 | DataType::U32)
                {
                    return Err(Error::invalid(
                        &f,
                        format!("{:?} {:?}", acc.data_type(), acc.dimensions()),
                        "indices must be SCALAR unsigned integers",
                    ));
                }
                let c = self.components(&acc, &f, 3 * MAX_SET_TRIANGLES)?;
                let mut v = Vec::with_capacity(c.count);
                for i in 0..c.count {
                    let x = c.get(i, 0);
                    if x as usize >= nv {
                        return Err(Error::invalid(
                            format!("{f}[{i}]"),
                            x,
                            format!("vertex index out of range (the primitive has {nv} vertices)"),
                        ));
                    }
                    v.push(x as u32);
                }
                v
            }
        };
        let triangles: Vec<[u32; 3]> = match mode {
            Mode::Triangles => {
                if !index.len().is_multiple_of(3) {
                    return Err(Error::invalid(
                        format!("{field}.indices"),
                        format!("{} indices", index.len()),
                        "TRIANGLES needs a multiple of 3",
                    ));
                }
                index.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
            }
            Mode::TriangleStrip => (0..index.len().saturating_sub(2))
                .map(|i| {
                    if i % 2 == 0 {
                        [index[i], index[i + 1], index[i + 2]]
                    } else {
                        [index[i + 1], index[i], index[i + 2]]
                    }
                })
                .collect(),
            _ => (0..index.len().saturating_sub(2)).map(|i| [index[i + 1], index[i + 2], index[0]]).collect(),
        };
        let mut targets = Vec::new();
        for (k, t) in p.morph_targets().enumerate() {
            if let Some(acc) = t.positions() {
                let f = format!("{field}.targets[{k}].POSITION");
                let d = self.read_vec3(&acc, &f, max_vertices)?;
                if d.len() != nv {
                    return Err(Error::invalid(
                        f,
                        format!("{} vertices", d.len()),
                        format!("expected {nv} like POSITION"),
                    ));
                }
                targets.push(d);
            } else {
                targets.push(vec![DVec3::ZERO; nv]);
            }
        }
        let (mut joints, mut weights) = (Vec::new(), Vec::new());
        if skinned {
            let (Some(ja), Some(wa)) = (p.get(&gltf::Semantic::Joints(0)), p.get(&gltf::Semantic::Weights(0))) else {
                return Err(Error::invalid(
                    format!("{field}.attributes"),
                    "no JOINTS_0/WEIGHTS_0",
                    "a skinned mesh needs JOINTS_0 and WEIGHTS_0",
                ));
            };
            let fj = format!("{field}.attributes.JOINTS_0");
            let cj = self.components(&ja, &fj, max_vertices)?;
            let fw = format!("{field}.attributes.WEIGHTS_0");
            let (wv, wn) = self.read_floats(&wa, &fw, max_vertices)?;
            if cj.count != nv || cj.ncomp != 4 || wn != 4 || wv.len() != 4 * nv {
                return Err(Error::invalid(
                    format!("{field}.attributes"),
                    format!("{} joints, {} weights", cj.count, wv.len() / 4),
                    format!("JOINTS_0 and WEIGHTS_0 need one VEC4 per vertex ({nv})"),
                ));
            }
            for i in 0..nv {
                joints.push([0, 1, 2, 3].map(|k| cj.get(i, k) as u32));
                let w = [wv[4 * i], wv[4 * i + 1], wv[4 * i + 2], wv[4 * i + 3]];
                for (k, &x) in w.iter().enumerate() {
                    if !(x.is_finite() && x >= 0.0) {
                        return Err(Error::invalid(
                            format!("{fw}[{i}][{k}]"),
                            x,
                            "a skin weight must be finite and >= 0",
                        ));
                    }
                }
                if w.iter().sum::<f64>() <= 0.0 {
                    return Err(Error::invalid(
                        format!("{fw}[{i}]"),
                        format!("{w:?}"),
                        "the vertex's skin weights sum to 0: it belongs to no joint",
                    ));
                }
                weights.push(w);
            }
        }
        Ok(Prim { positions, triangles, targets, joints, weights })
    }

    /// The node's vertices at scene time `t` in vp4d's world frame: skinned,
    /// morphed, then placed by its world matrix (a skinned mesh is placed by
    /// its joints alone, as the spec says).
    fn deformed_world(&self, n: usize, prims: &[Prim], world: &[DMat4], t: f64) -> Result<Vec<DVec3>> {
        let node = &self.nodes[n];
        let joint_mats: Option<Vec<DMat4>> = match node.skin {
            None => None,
            Some(s) => {
                let skin = self.doc.skins().nth(s).expect("validated index");
                let joints: Vec<usize> = skin.joints().map(|j| j.index()).collect();
                let field = format!("skins[{s}].inverseBindMatrices");
                let ibm: Vec<DMat4> = match skin.inverse_bind_matrices() {
                    None => vec![DMat4::IDENTITY; joints.len()],
                    Some(acc) => {
                        if acc.count() != joints.len() {
                            return Err(Error::invalid(
                                field,
                                format!("count {}", acc.count()),
                                format!("expected one MAT4 per joint ({} joints)", joints.len()),
                            ));
                        }
                        let (v, nc) = self.read_floats(&acc, &field, joints.len())?;
                        if nc != 16 || v.len() != 16 * joints.len() {
                            return Err(Error::invalid(
                                field,
                                format!("{} values", v.len()),
                                "expected one MAT4 per joint",
                            ));
                        }
                        v.chunks_exact(16).map(DMat4::from_cols_slice).collect()
                    }
                };
                for &j in &joints {
                    if !self.nodes[j].in_scene {
                        return Err(Error::invalid(format!("skins[{s}].joints"), j, "joint node is not in the scene"));
                    }
                }
                Some(joints.iter().zip(&ibm).map(|(&j, b)| world[j] * *b).collect())
            }
        };
        let mut out = Vec::new();
        for (pi, p) in prims.iter().enumerate() {
            let w = self.morph_weights_at(n, p.targets.len(), t);
            for (i, &v0) in p.positions.iter().enumerate() {
                let mut v = v0;
                for (k, tgt) in p.targets.iter().enumerate() {
                    v += w[k] * tgt[i];
                }
                let g = match &joint_mats {
                    None => world[n].transform_point3(v),
                    Some(m) => {
                        let mut acc = DVec3::ZERO;
                        let sum: f64 = p.weights[i].iter().sum();
                        let norm = if (sum - 1.0).abs() > WEIGHT_SUM_TOLERANCE { sum } else { 1.0 };
                        for (k, &j) in p.joints[i].iter().enumerate() {
                            let wk = p.weights[i][k] / norm;
                            if wk == 0.0 {
                                continue;
                            }
                            let Some(mj) = m.get(j as usize) else {
                                return Err(Error::invalid(
                                    format!(
                                        "{}.mesh.primitives[{pi}].attributes.JOINTS_0[{i}]",
                                        node_field(&self.nodes, n)
                                    ),
                                    j,
                                    format!("joint index out of range (the skin has {} joints)", m.len()),
                                ));
                            };
                            acc += wk * mj.transform_point3(v);
                        }
                        acc
                    }
                };
                out.push(to_vp4d(g));
            }
        }
        Ok(out)
    }

    fn camera_drone(
        &self,
        n: usize,
        role: &DroneRole,
        world: &[DMat4],
        field: &str,
        warnings: &mut Vec<String>,
    ) -> Result<Drone> {
        let cam = self.doc.cameras().nth(self.nodes[n].camera.expect("camera node")).expect("validated index");
        let gltf::camera::Projection::Perspective(p) = cam.projection() else {
            return Err(Error::unsupported(
                field,
                format!(
                    "camera of {} is orthographic: only perspective cameras become drones",
                    node_field(&self.nodes, n)
                ),
            ));
        };
        let m = AXES * world[n];
        let pos = m.transform_point3(DVec3::ZERO);
        let dir = m.transform_vector3(DVec3::NEG_Z).normalize_or_zero();
        let up = m.transform_vector3(DVec3::Y);
        // Looking straight down or up, the image's top gives the heading.
        let horiz = if dir.truncate().length() > 1e-9 { dir.truncate() } else { up.truncate() * dir.z.signum() * -1.0 };
        let yaw = if horiz.length() > 1e-12 { horiz.y.atan2(horiz.x) } else { 0.0 };
        let tilt = (-dir.z).clamp(-1.0, 1.0).acos();
        // A drone's camera is level (its image rows horizontal): a rolled
        // camera is flown without its roll, said once.
        let right = m.transform_vector3(DVec3::X).normalize_or_zero();
        let roll = right.z.clamp(-1.0, 1.0).asin();
        if roll.abs() > 1e-6 && dir.truncate().length() > 1e-9 {
            warnings.push(format!(
                "{} rolls its camera by {:.2} deg: drones fly level, the roll is dropped",
                node_field(&self.nodes, n),
                roll.to_degrees()
            ));
        }
        let yfov = p.yfov() as f64;
        check::in_range(&format!("{field}.yfov"), yfov, 1e-6, std::f64::consts::PI - 1e-6)?;
        let [w, h] = match role.image {
            Some(i) => i,
            None => match p.aspect_ratio() {
                Some(a) if a.is_finite() && a > 0.0 => [(3000.0 * a as f64).round().max(1.0) as u32, 3000],
                _ => DEFAULT_IMAGE,
            },
        };
        let focal = (h as f64 / 2.0) / (yfov / 2.0).tan();
        Ok(Drone {
            name: role.name.clone().unwrap_or_else(|| self.nodes[n].name.clone()),
            start: DronePose::new(pos.x, pos.y, pos.z, yaw),
            camera: Camera::new(focal, w, h, tilt),
            limits: role.limits,
            safety_radius: role.safety_radius,
        })
    }

    /// The scene as world parts under `opts`.
    pub fn build(&self, opts: &SceneOptions) -> Result<SceneWorld> {
        let (lo, hi) = self.time_range();
        let step = match opts.step.or(self.step) {
            Some(s) => check::positive("time.step", s)?,
            None => DEFAULT_STEP,
        };
        let start = check::finite("time.start", opts.start.unwrap_or(lo))?;
        let horizon = match opts.horizon {
            Some(h) => h,
            None => {
                // In floating point first: keys far apart over a tiny step
                // give a count that no integer holds. Key times are f32 in
                // glTF: a last key a float's rounding short of a step's
                // time (4.2 s stored as 4.1999998) still reaches it.
                // (At most half a step: a count too large to hold changes not.)
                let span = (hi - start) / step;
                let steps = (span + (1e-9 + 1e-6 * span.abs()).min(0.5)).floor().max(0.0) + 1.0;
                if !steps.is_finite() || steps > crate::world::MAX_HORIZON as f64 {
                    let shown = if steps < 1e15 { format!("{steps}") } else { format!("{steps:e}") };
                    return Err(Error::invalid(
                        "time.horizon",
                        shown,
                        format!(
                            "the animation runs {} s past time.start ({start} s): at a time.step of {step} s that is \
                             more than {} steps; give a longer step or a horizon",
                            hi - start,
                            crate::world::MAX_HORIZON
                        ),
                    ));
                }
                steps as usize
            }
        };
        if horizon == 0 || horizon > crate::world::MAX_HORIZON {
            return Err(Error::invalid(
                "time.horizon",
                horizon,
                format!("must be within 1..={}", crate::world::MAX_HORIZON),
            ));
        }
        // Every node's world matrix is kept for every step (the actors read
        // them), and each mesh node may become an actor with a placement and
        // a pose per step: a long horizon over many nodes is refused first.
        let mut estimate = Estimate::new();
        let (nodes, mesh_nodes) =
            (self.nodes.len() as f64, self.nodes.iter().filter(|n| n.mesh.is_some()).count() as f64);
        estimate.add("time.horizon", horizon, "of node transforms per step", horizon as f64 * nodes * 128.0);
        estimate.add("time.horizon", horizon, "of actor placements per step", horizon as f64 * mesh_nodes * 128.0);
        estimate.check("sampling the scene")?;
        let times: Vec<f64> = (0..horizon).map(|k| start + k as f64 * step).collect();
        let worlds: Vec<Vec<DMat4>> = times.iter().map(|&t| self.world_at(t)).collect();

        // Roles.
        let mesh_nodes: Vec<usize> =
            self.order_in_file().into_iter().filter(|&n| self.nodes[n].mesh.is_some()).collect();
        let actor_roles: Vec<(usize, ActorRole)> = match &opts.actors {
            Some(list) => list
                .iter()
                .enumerate()
                .map(|(a, r)| {
                    let f = format!("actors[{a}].node");
                    let n = self.find(&r.node, &f, "mesh")?;
                    if self.nodes[n].mesh.is_none() {
                        return Err(Error::invalid(f, &r.node, "the node has no mesh"));
                    }
                    Ok((n, r.clone()))
                })
                .collect::<Result<_>>()?,
            None => mesh_nodes
                .iter()
                .copied()
                .filter(|&n| match self.role_of(n) {
                    Some(Role::Actor) => true,
                    Some(_) => false,
                    None => self.moves(n),
                })
                .map(|n| {
                    (n, ActorRole { name: None, node: self.nodes[n].name.clone(), faces: None, safety_radius: 0.0 })
                })
                .collect(),
        };
        let camera_nodes: Vec<usize> =
            self.order_in_file().into_iter().filter(|&n| self.nodes[n].camera.is_some()).collect();
        let mut warnings = Vec::new();
        let drone_roles: Vec<(usize, DroneRole)> = match &opts.drones {
            Some(list) => list
                .iter()
                .enumerate()
                .map(|(d, r)| {
                    let f = format!("drones[{d}].camera");
                    let n = self.find(&r.camera, &f, "camera")?;
                    if self.nodes[n].camera.is_none() {
                        return Err(Error::invalid(f, &r.camera, "the node has no camera"));
                    }
                    Ok((n, r.clone()))
                })
                .collect::<Result<_>>()?,
            None => camera_nodes
                .iter()
                .copied()
                .filter(|&n| matches!(self.role_of(n), None | Some(Role::Drone)))
                .filter(|&n| {
                    let cam = self.doc.cameras().nth(self.nodes[n].camera.expect("camera node"));
                    let perspective =
                        cam.is_some_and(|c| matches!(c.projection(), gltf::camera::Projection::Perspective(_)));
                    if !perspective {
                        warnings.push(format!(
                            "{} has an orthographic camera: not a drone, skipped",
                            node_field(&self.nodes, n)
                        ));
                    }
                    perspective
                })
                .map(|n| {
                    (
                        n,
                        DroneRole {
                            name: None,
                            camera: self.nodes[n].name.clone(),
                            image: None,
                            limits: DEFAULT_LIMITS,
                            safety_radius: DEFAULT_DRONE_SAFETY_RADIUS,
                        },
                    )
                })
                .collect(),
        };

        // A scenario that lists its drones leaves the file's other cameras out: said, one line each.
        if opts.drones.is_some() {
            for &n in &camera_nodes {
                if !drone_roles.iter().any(|(d, _)| *d == n) && self.role_of(n) != Some(Role::Ignore) {
                    warnings.push(format!(
                        "{} is a camera the scenario's drones do not name: skipped",
                        node_field(&self.nodes, n)
                    ));
                }
            }
        }
        let mut decoded: HashMap<usize, Vec<Prim>> = HashMap::new();
        let mut ground: Option<(DVec2, DVec2)> = None;
        let mut grow = |p: DVec3| {
            let q = p.truncate();
            ground = Some(match ground {
                None => (q, q),
                Some((a, b)) => (a.min(q), b.max(q)),
            });
        };

        // The set: every other mesh node not ignored, posed at the start time.
        let mut meshes = Vec::new();
        let mut set_total = 0usize;
        let mut held = Estimate::new();
        for &n in &mesh_nodes {
            if actor_roles.iter().any(|(a, _)| *a == n) || self.role_of(n) == Some(Role::Ignore) {
                continue;
            }
            let prims = self.decode_mesh(n, &mut held)?;
            let verts = self.deformed_world(n, &prims, &worlds[0], times[0])?;
            let mut tris = Vec::new();
            let mut base = 0u32;
            for p in &prims {
                tris.extend(p.triangles.iter().map(|t| t.map(|i| i + base)));
                base += p.positions.len() as u32;
            }
            set_total += tris.len();
            if set_total > MAX_SET_TRIANGLES {
                return Err(Error::invalid(
                    format!("{}.mesh", node_field(&self.nodes, n)),
                    format!("{set_total} set triangles so far"),
                    format!("at most {MAX_SET_TRIANGLES} are accepted"),
                ));
            }
            if tris.is_empty() {
                continue;
            }
            verts.iter().for_each(|&v| grow(v));
            meshes.push(SetMesh::new(self.nodes[n].name.clone(), verts, tris));
            decoded.insert(n, prims);
        }

        let mut actors = Vec::new();
        let mut resolved_actors = Vec::new();
        for (a, (n, role)) in actor_roles.iter().enumerate() {
            let field = format!("actors[{a}]");
            let prims = match decoded.remove(n) {
                Some(p) => p,
                None => self.decode_mesh(*n, &mut held)?,
            };
            let deforms = self.nodes[*n].skin.is_some() || prims.iter().any(|p| !p.targets.is_empty());
            let faces = role.faces.unwrap_or(self.default_faces(*n));
            if let Some(w) = self.weight_warning(*n, &prims) {
                warnings.push(w);
            }
            let job = ActorJob { n: *n, prims: &prims, role, faces, deforms, worlds: &worlds, times: &times };
            let (spec, seen) = self.actor(&job, None).map_err(|e| {
                if e.field().starts_with("nodes[") || e.field().starts_with("skins[") { e } else { e.at(&field) }
            })?;
            if let Some((lo, hi)) = seen {
                grow(lo);
                grow(hi);
            }
            actors.push(spec);
            resolved_actors.push(ActorRole { faces: Some(faces), ..role.clone() });
        }

        let mut drones = Vec::new();
        let mut resolved_drones = Vec::new();
        for (d, (n, role)) in drone_roles.iter().enumerate() {
            let drone = self.camera_drone(*n, role, &worlds[0], &format!("drones[{d}].camera"), &mut warnings)?;
            grow(DVec3::new(drone.start.x, drone.start.y, 0.0));
            resolved_drones.push(DroneRole { image: Some([drone.camera.width, drone.camera.height]), ..role.clone() });
            drones.push(drone);
        }
        let ground = ground.unwrap_or((DVec2::ZERO, DVec2::ZERO));
        Ok(SceneWorld {
            meshes,
            actors,
            drones,
            time: TimeGrid { horizon, step },
            start,
            ground,
            actor_roles: resolved_actors,
            drone_roles: resolved_drones,
            extras_cell_size: self.cell_size,
            warnings,
        })
    }

    /// An actor from this file placed in another scenario's world (a
    /// character in its own file): node `node` (or the file's one skinned
    /// mesh node, else its one mesh node), its clip sampled at
    /// `clip.offset + k * step` for the world's steps (looped over the
    /// first to last keyframe when `clip.looped`, else held at the ends),
    /// and on `clip.path` its vertices at step `k` are `Rz(yaw_k)` applied
    /// to their vp4d-mapped glTF world position, plus `(x_k, y_k, 0)`.
    /// Returns the actor, the role as resolved (node and faces filled in)
    /// and the warnings.
    pub fn clip_actor(
        &self,
        node: Option<&str>,
        role: &ActorRole,
        clip: &Clip,
    ) -> Result<(ActorSpec, ActorRole, Vec<String>)> {
        let n = match node {
            Some(name) => {
                let n = self.find(name, "node", "mesh")?;
                if self.nodes[n].mesh.is_none() {
                    return Err(Error::invalid("node", name, "the node has no mesh"));
                }
                n
            }
            None => {
                let meshes: Vec<usize> =
                    self.order_in_file().into_iter().filter(|&n| self.nodes[n].mesh.is_some()).collect();
                let skinned: Vec<usize> = meshes.iter().copied().filter(|&n| self.nodes[n].skin.is_some()).collect();
                match (skinned.as_slice(), meshes.as_slice()) {
                    ([n], _) | ([], [n]) => *n,
                    _ => {
                        let names: Vec<&str> = meshes.iter().map(|&n| self.nodes[n].name.as_str()).collect();
                        return Err(Error::invalid(
                            "node",
                            "absent",
                            format!("the file has several mesh nodes ({names:?}): name one"),
                        ));
                    }
                }
            }
        };
        let TimeGrid { horizon, step } = clip.time;
        check::finite("time_offset", clip.offset)?;
        if let Some(p) = clip.path
            && p.len() != horizon
        {
            return Err(Error::invalid(
                "trajectory",
                format!("{} poses", p.len()),
                format!("expected one [x, y, yaw] per step ({horizon})"),
            ));
        }
        let mut estimate = Estimate::new();
        estimate.add(
            "time.horizon",
            horizon,
            "of node transforms per step",
            horizon as f64 * self.nodes.len() as f64 * 128.0,
        );
        estimate.check("sampling the actor's clip")?;
        let (lo, hi) = self.time_range();
        let times: Vec<f64> = (0..horizon)
            .map(|k| {
                let t = clip.offset + k as f64 * step;
                if clip.looped && hi > lo { lo + (t - lo).rem_euclid(hi - lo) } else { t }
            })
            .collect();
        let worlds: Vec<Vec<DMat4>> = times.iter().map(|&t| self.world_at(t)).collect();
        let prims = self.decode_mesh(n, &mut Estimate::new())?;
        let deforms = self.nodes[n].skin.is_some() || prims.iter().any(|p| !p.targets.is_empty());
        let faces = role.faces.unwrap_or(self.default_faces(n));
        let job = ActorJob { n, prims: &prims, role, faces, deforms, worlds: &worlds, times: &times };
        let (spec, _) = self.actor(&job, clip.path)?;
        let warnings = self.weight_warning(n, &prims).into_iter().collect();
        Ok((spec, ActorRole { node: self.nodes[n].name.clone(), faces: Some(faces), ..role.clone() }, warnings))
    }

    fn order_in_file(&self) -> Vec<usize> {
        let mut v = self.order.clone();
        v.sort_unstable();
        v
    }

    /// One actor: its spec and the bounds of every world position it takes
    /// (for the grid; `None` without vertices).
    fn actor(&self, job: &ActorJob, path: Option<&[Pose2]>) -> Result<(ActorSpec, Option<(DVec3, DVec3)>)> {
        let ActorJob { n, prims, role, faces, deforms, worlds, times } = *job;
        let node = node_field(&self.nodes, n);
        let name = role.name.clone().unwrap_or_else(|| self.nodes[n].name.clone());
        let mut local: Vec<DVec3> = prims.iter().flat_map(|p| p.positions.iter().copied()).collect();
        let mut tris = Vec::new();
        let mut base = 0u32;
        for p in prims {
            tris.extend(p.triangles.iter().map(|t| t.map(|i| i + base)));
            base += p.positions.len() as u32;
        }
        if tris.len() > MAX_MESH_TRIANGLES {
            return Err(Error::invalid(
                format!("{node}.mesh"),
                format!("{} triangles", tris.len()),
                format!("an actor mesh has at most {MAX_MESH_TRIANGLES} triangles"),
            ));
        }
        // The bounds of every position the actor takes (for the grid), kept
        // as they grow: the positions themselves (vertices times steps)
        // could be far more than the scene's size.
        let mut seen: Option<(DVec3, DVec3)> = None;
        let mut see = |lo: DVec3, hi: DVec3| seen = Some(seen.map_or((lo, hi), |(a, b)| (a.min(lo), b.max(hi))));
        if faces == FacesMode::Parts && self.nodes[n].skin.is_none() {
            return Err(Error::invalid("faces", "parts", format!("{node} is not skinned: parts are its joints")));
        }
        let mesh_faces = matches!(faces, FacesMode::Mesh | FacesMode::MeshGrouped | FacesMode::Parts);
        if mesh_faces && (deforms || self.has_animated_scale(n) || path.is_some()) {
            return self.deforming_actor(job, path, &tris);
        }
        if let Some(path) = path {
            return self.proxy_on_path(job, path);
        }
        if deforms || self.has_animated_scale(n) {
            // Proxy fitted to the deformed world bounds at each step.
            let mut per_step = Vec::new();
            for (k, w) in worlds.iter().enumerate() {
                let v = self.deformed_world(n, prims, w, times[k])?;
                let (lo, hi) = bounds(&v);
                see(lo, hi);
                per_step.push((lo, hi));
            }
            let size = per_step.iter().fold(DVec3::ZERO, |m, (lo, hi)| m.max(*hi - *lo));
            // Every point of a box lies within half its diagonal of the centre.
            let radius =
                per_step.iter().map(|(lo, hi)| 0.5 * (hi.truncate() - lo.truncate()).length()).fold(0.0, f64::max);
            let shape = proxy_shape(faces, size, radius, &node)?;
            let placements: Vec<DAffine3> = per_step
                .iter()
                .map(|(lo, hi)| DAffine3::from_translation(DVec3::new(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), lo.z)))
                .collect();
            return Ok((spec(name, shape, placements, role.safety_radius), seen));
        }
        // Rigid: world = R (S C v) + t per step, S constant (checked above).
        let mut rigid = Vec::new();
        let mut scale = None;
        for (k, w) in worlds.iter().enumerate() {
            let m = AXES * w[n] * AXES.inverse();
            let a = DMat3::from_mat4(m);
            let s = DVec3::new(a.x_axis.length(), a.y_axis.length(), a.z_axis.length());
            if s.min_element() <= 1e-12 {
                return Err(Error::invalid(node.to_string(), format!("scale {s:?} at t = {}", times[k]), "zero scale"));
            }
            let r = DMat3::from_cols(a.x_axis / s.x, a.y_axis / s.y, a.z_axis / s.z);
            let off = (r.transpose() * r - DMat3::IDENTITY).to_cols_array().iter().fold(0.0f64, |x, v| x.max(v.abs()));
            if off > 1e-6 || r.determinant() < 0.0 {
                return Err(Error::invalid(
                    node.to_string(),
                    format!("t = {}", times[k]),
                    "its world transform shears or mirrors (a non-uniform scale above a rotation): use faces: box or cylinder",
                ));
            }
            scale = Some(s);
            rigid.push(DAffine3::from_mat3_translation(r, m.w_axis.truncate()));
        }
        let s = scale.expect("horizon >= 1");
        for v in &mut local {
            *v = to_vp4d(*v) * s;
        }
        let (lo, hi) = bounds(&local);
        let origin = DVec3::new(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), lo.z);
        for v in &mut local {
            *v -= origin;
        }
        let placements: Vec<DAffine3> = rigid
            .iter()
            .map(|p| DAffine3::from_mat3_translation(p.matrix3, p.translation + p.matrix3 * origin))
            .collect();
        for p in &placements {
            let (lo, hi) = local.iter().fold((p.translation, p.translation), |(lo, hi), &v| {
                let w = p.transform_point3(v);
                (lo.min(w), hi.max(w))
            });
            // The origin (the planning position) may lie outside the vertices' hull.
            see(lo, hi);
        }
        let shape = match faces {
            FacesMode::Mesh | FacesMode::MeshGrouped => {
                // Zero-area triangles (common in DCC exports) cover nothing: dropped.
                let tris: Vec<[u32; 3]> = tris
                    .into_iter()
                    .filter(|t| {
                        let [a, b, c] = t.map(|i| local[i as usize]);
                        (b - a).cross(c - a).length() > 1e-12
                    })
                    .collect();
                if tris.is_empty() {
                    return Err(Error::invalid(
                        format!("{node}.mesh"),
                        "0 triangles",
                        "the actor's mesh has no triangle of non-zero area",
                    ));
                }
                let groups = (faces == FacesMode::MeshGrouped).then(|| coplanar_groups(&local, &tris));
                ActorShape::Mesh { vertices: local, triangles: tris, faces: groups }
            }
            _ => {
                let radius = local.iter().map(|v| v.truncate().length()).fold(0.0, f64::max);
                proxy_shape(faces, hi - lo, radius, &node)?
            }
        };
        Ok((spec(name, shape, placements, role.safety_radius), seen))
    }

    /// How many of skinned node `n`'s vertices have weights that do not
    /// sum to 1, said in a line (`None`: all do, or it is not skinned).
    fn weight_warning(&self, n: usize, prims: &[Prim]) -> Option<String> {
        let sums: Vec<f64> = prims.iter().flat_map(|p| p.weights.iter().map(|w| w.iter().sum::<f64>())).collect();
        let off: Vec<f64> = sums.into_iter().filter(|s| (s - 1.0).abs() > WEIGHT_SUM_TOLERANCE).collect();
        (!off.is_empty()).then(|| {
            format!(
                "{}: {} vertices' skin weights do not sum to 1 (from {:.3} to {:.3}): normalised",
                node_field(&self.nodes, n),
                off.len(),
                off.iter().copied().fold(f64::INFINITY, f64::min),
                off.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            )
        })
    }

    /// The face mode a node's actor takes when the scenario names none.
    fn default_faces(&self, n: usize) -> FacesMode {
        if self.nodes[n].skin.is_some() { FacesMode::Parts } else { FacesMode::Mesh }
    }

    /// A deforming mesh actor: node `n` skinned and morphed at every step.
    /// On a `path` (one `[x, y, yaw]` per step) the glTF world positions
    /// are the local frame and the path places them; without one, each
    /// step's vertices are placed at their own bounds' ground centre.
    fn deforming_actor(
        &self,
        job: &ActorJob,
        path: Option<&[Pose2]>,
        tris: &[[u32; 3]],
    ) -> Result<(ActorSpec, Option<(DVec3, DVec3)>)> {
        let ActorJob { n, prims, role, faces, worlds, times, .. } = *job;
        let node = node_field(&self.nodes, n);
        let name = role.name.clone().unwrap_or_else(|| self.nodes[n].name.clone());
        let nv: usize = prims.iter().map(|p| p.positions.len()).sum();
        crate::budget::check_one(
            "deforming the actor",
            "time.horizon",
            format!("{} steps x {nv} vertices", worlds.len()),
            "of deformed vertices",
            crate::world::DeformingMesh::frame_bytes(nv, worlds.len()),
        )?;
        let mut frames = Vec::with_capacity(worlds.len());
        let mut placements = Vec::with_capacity(worlds.len());
        let mut seen: Option<(DVec3, DVec3)> = None;
        for (k, w) in worlds.iter().enumerate() {
            let mut v = self.deformed_world(n, prims, w, times[k])?;
            let place = match path {
                Some(p) => {
                    let q = p[k];
                    DAffine3::from_rotation_translation(DQuat::from_rotation_z(q.yaw), DVec3::new(q.x, q.y, 0.0))
                }
                None => {
                    let (lo, hi) = bounds(&v);
                    let c = DVec3::new(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), lo.z);
                    v.iter_mut().for_each(|p| *p -= c);
                    DAffine3::from_translation(c)
                }
            };
            let (lo, hi) = v
                .iter()
                .map(|&p| place.transform_point3(p))
                .fold((DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)), |(lo, hi), p| {
                    (lo.min(p), hi.max(p))
                });
            seen = Some(seen.map_or((lo, hi), |(a, b)| (a.min(lo), b.max(hi))));
            frames.push(v);
            placements.push(place);
        }
        // Triangles of zero area in every step (common in DCC exports) cover nothing.
        let area = |t: &[u32; 3], f: &[DVec3]| {
            let [a, b, c] = t.map(|i| f[i as usize]);
            (b - a).cross(c - a).length()
        };
        let kept: Vec<[u32; 3]> = tris.iter().copied().filter(|t| frames.iter().any(|f| area(t, f) > 1e-12)).collect();
        if kept.is_empty() {
            return Err(Error::invalid(
                format!("{node}.mesh"),
                "0 triangles",
                "the actor's mesh has no triangle of non-zero area",
            ));
        }
        let (face_tris, face_names) = match faces {
            FacesMode::Mesh => ((0..kept.len() as u32).map(|t| vec![t]).collect(), Vec::new()),
            FacesMode::MeshGrouped => (coplanar_groups(&frames[0], &kept), Vec::new()),
            _ => self.part_faces(n, prims, &kept)?,
        };
        let mesh = crate::world::DeformingMesh { frames, triangles: kept, faces: face_tris, face_names };
        let shape = ActorShape::Deforming(std::sync::Arc::new(mesh));
        let trajectory: Vec<Pose2> = match path {
            Some(p) => p.to_vec(),
            None => placements.iter().map(placement_pose).collect(),
        };
        let spec = ActorSpec {
            name: Some(name),
            shape,
            trajectory,
            extend: TrajectoryExtend::Exact,
            safety_radius: role.safety_radius,
            placements: path.is_none().then_some(placements),
        };
        Ok((spec, seen))
    }

    /// Body-part faces of skinned node `n`'s triangles `tris`: each goes to
    /// the joint with the largest summed (normalised) weight over its three
    /// vertices (the lowest joint index on a tie); one face per joint with
    /// triangles, in joint order, named after the joint's node.
    fn part_faces(&self, n: usize, prims: &[Prim], tris: &[[u32; 3]]) -> Result<(Vec<Vec<u32>>, Vec<String>)> {
        let s = self.nodes[n].skin.expect("checked: skinned");
        let joints: Vec<usize> =
            self.doc.skins().nth(s).expect("validated index").joints().map(|j| j.index()).collect();
        let mut influence: Vec<Vec<(u32, f64)>> = Vec::new();
        for p in prims {
            for (j, w) in p.joints.iter().zip(&p.weights) {
                let sum: f64 = w.iter().sum();
                influence.push(j.iter().zip(w).filter(|(_, x)| **x > 0.0).map(|(&j, &x)| (j, x / sum)).collect());
            }
        }
        let mut by_joint: Vec<Vec<u32>> = vec![Vec::new(); joints.len()];
        for (t, tri) in tris.iter().enumerate() {
            let mut sums = vec![0.0; joints.len()];
            for &v in tri {
                for &(j, x) in &influence[v as usize] {
                    let Some(slot) = sums.get_mut(j as usize) else {
                        return Err(Error::invalid(
                            format!("{}.mesh.attributes.JOINTS_0[{v}]", node_field(&self.nodes, n)),
                            j,
                            format!("joint index out of range (the skin has {} joints)", joints.len()),
                        ));
                    };
                    *slot += x;
                }
            }
            let best = (0..sums.len()).fold(0, |b, j| if sums[j] > sums[b] { j } else { b });
            by_joint[best].push(t as u32);
        }
        let mut faces = Vec::new();
        let mut names = Vec::new();
        for (j, tris) in by_joint.into_iter().enumerate() {
            if tris.is_empty() {
                continue;
            }
            let named = self.doc.nodes().nth(joints[j]).and_then(|n| n.name()).filter(|n| !n.is_empty());
            names.push(named.map_or_else(|| format!("joint{j}"), str::to_string));
            faces.push(tris);
        }
        Ok((faces, names))
    }

    /// A box or cylinder proxy on a `path`: fitted to the bounds of every
    /// step's glTF world positions, which the path then places.
    fn proxy_on_path(&self, job: &ActorJob, path: &[Pose2]) -> Result<(ActorSpec, Option<(DVec3, DVec3)>)> {
        let ActorJob { n, prims, role, faces, worlds, times, .. } = *job;
        let node = node_field(&self.nodes, n);
        let name = role.name.clone().unwrap_or_else(|| self.nodes[n].name.clone());
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for (k, w) in worlds.iter().enumerate() {
            let (a, b) = bounds(&self.deformed_world(n, prims, w, times[k])?);
            lo = lo.min(a);
            hi = hi.max(b);
        }
        let c = DVec3::new(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), lo.z);
        let radius = 0.5 * (hi.truncate() - lo.truncate()).length();
        let shape = proxy_shape(faces, hi - lo, radius, &node)?;
        let placements: Vec<DAffine3> = path
            .iter()
            .map(|q| {
                DAffine3::from_rotation_translation(DQuat::from_rotation_z(q.yaw), DVec3::new(q.x, q.y, 0.0))
                    * DAffine3::from_translation(c)
            })
            .collect();
        let mut seen: Option<(DVec3, DVec3)> = None;
        for p in &placements {
            let q = p.translation;
            let r = DVec3::new(radius, radius, hi.z - lo.z);
            seen = Some(seen.map_or((q - r, q + r), |(a, b)| (a.min(q - r), b.max(q + r))));
        }
        Ok((spec(name, shape, placements, role.safety_radius), seen))
    }

    fn has_animated_scale(&self, n: usize) -> bool {
        let mut at = Some(n);
        while let Some(i) = at {
            if self.channels_of(i).any(|c| c.target == Target::S) {
                return true;
            }
            at = self.nodes[i].parent;
        }
        false
    }
}

fn spec(name: String, shape: ActorShape, placements: Vec<DAffine3>, safety_radius: f64) -> ActorSpec {
    ActorSpec {
        name: Some(name),
        shape,
        trajectory: placements.iter().map(placement_pose).collect::<Vec<Pose2>>(),
        extend: TrajectoryExtend::Exact,
        safety_radius,
        placements: Some(placements),
    }
}

fn proxy_shape(faces: FacesMode, size: DVec3, radius: f64, node: &str) -> Result<ActorShape> {
    let eps = 1e-3;
    match faces {
        FacesMode::Box => Ok(ActorShape::Box {
            length: size.x.max(eps),
            width: size.y.max(eps),
            height: size.z.max(eps),
            faces: BoxFaces::Sides,
        }),
        FacesMode::Cylinder => Ok(ActorShape::Cylinder {
            sides: PROXY_CYLINDER_SIDES,
            // The polygon's inscribed circle encloses the mesh.
            radius: (radius / (std::f64::consts::PI / PROXY_CYLINDER_SIDES as f64).cos()).max(eps),
            height: size.z.max(eps),
        }),
        _ => Err(Error::invalid(node, format!("{faces:?}"), "not a proxy")),
    }
}

fn bounds(v: &[DVec3]) -> (DVec3, DVec3) {
    v.iter().fold((DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)), |(lo, hi), &p| (lo.min(p), hi.max(p)))
}

/// Triangles sharing a plane (unit normal and offset within 1e-6) form one
/// face, faces in the order of their first triangle.
fn coplanar_groups(v: &[DVec3], tris: &[[u32; 3]]) -> Vec<Vec<u32>> {
    let mut planes: Vec<(DVec3, f64)> = Vec::new();
    let mut groups: Vec<Vec<u32>> = Vec::new();
    for (k, t) in tris.iter().enumerate() {
        let [a, b, c] = t.map(|i| v[i as usize]);
        let nrm = (b - a).cross(c - a).normalize();
        let d = nrm.dot(a);
        match planes.iter().position(|(n, e)| (*n - nrm).abs().max_element() < 1e-6 && (e - d).abs() < 1e-6) {
            Some(g) => groups[g].push(k as u32),
            None => {
                planes.push((nrm, d));
                groups.push(vec![k as u32]);
            }
        }
    }
    groups
}

/// A channel's value at scene time `t` (glTF 2.0 section 3.11 and appendix C):
/// before the first key its first value, after the last its last.
fn sample(c: &Channel, t: f64) -> Vec<f64> {
    let w = c.width;
    let cubic = c.interp == Interpolation::CubicSpline;
    // Value k of the key list (the middle of the triplet for cubic splines).
    let value = |k: usize| -> &[f64] {
        if cubic { &c.values[(3 * k + 1) * w..(3 * k + 2) * w] } else { &c.values[k * w..(k + 1) * w] }
    };
    let last = c.times.len() - 1;
    if t <= c.times[0] {
        return value(0).to_vec();
    }
    if t >= c.times[last] {
        return value(last).to_vec();
    }
    let k = c.times.partition_point(|&x| x <= t) - 1;
    let (t0, t1) = (c.times[k], c.times[k + 1]);
    let td = t1 - t0;
    let s = (t - t0) / td;
    let mut out = match c.interp {
        Interpolation::Step => value(k).to_vec(),
        Interpolation::Linear => {
            if c.target == Target::R {
                let q0 = DQuat::from_slice(value(k)).normalize();
                let q1 = DQuat::from_slice(value(k + 1)).normalize();
                return q0.slerp(q1, s).normalize().to_array().to_vec();
            }
            value(k).iter().zip(value(k + 1)).map(|(a, b)| a + s * (b - a)).collect()
        }
        Interpolation::CubicSpline => {
            let out_tangent = &c.values[(3 * k + 2) * w..(3 * k + 3) * w];
            let in_tangent = &c.values[(3 * (k + 1)) * w..(3 * (k + 1) + 1) * w];
            let (s2, s3) = (s * s, s * s * s);
            let (h00, h10, h01, h11) = (2.0 * s3 - 3.0 * s2 + 1.0, s3 - 2.0 * s2 + s, -2.0 * s3 + 3.0 * s2, s3 - s2);
            (0..w)
                .map(|i| {
                    h00 * value(k)[i] + h10 * td * out_tangent[i] + h01 * value(k + 1)[i] + h11 * td * in_tangent[i]
                })
                .collect::<Vec<f64>>()
        }
    };
    if c.target == Target::R {
        let q = DQuat::from_slice(&out).normalize();
        out = q.to_array().to_vec();
    }
    out
}

/// The lengths a GLB's header and chunk headers declare, against the
/// file's size, naming the one that does not fit: the gltf crate refuses
/// them too, but without saying which or by how much.
fn check_glb_lengths(bytes: &[u8]) -> Result<()> {
    let u32_at = |at: usize| bytes.get(at..at + 4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
    let file = bytes.len() as u64;
    let bad = |field: &str, value: u32, why: String| {
        Error::parse(field, format!("{why}: not a valid glTF 2.0 file")).with_value(value)
    };
    if let Some(len) = u32_at(8)
        && u64::from(len) > file
    {
        return Err(bad("GLB header length", len, format!("exceeds the file's {file} bytes")));
    }
    // The JSON chunk, then (when anything follows it) the BIN chunk.
    let mut at = 12u64;
    for name in ["JSON chunk length", "BIN chunk length"] {
        if at >= file {
            break;
        }
        let Some(len) = u32_at(at as usize) else { break };
        let follow = file.saturating_sub(at + 8);
        if u64::from(len) > follow {
            return Err(bad(
                name,
                len,
                format!(
                    "exceeds the {follow} bytes that follow the chunk's header at byte {at} (the file has {file} bytes)"
                ),
            ));
        }
        at += 8 + u64::from(len);
    }
    Ok(())
}

/// Where a buffer's bytes come from, as the gltf crate (1.4) reads its URI.
enum BufferSource<'a> {
    /// A data URI: the base64 text it decodes.
    Data(&'a str),
    /// A file: `file:` URIs as written, relative URIs percent-decoded and
    /// joined to the scene's folder.
    File(PathBuf),
    /// A relative URI whose percent-escapes are not UTF-8 (the gltf crate
    /// unwraps that decoding: a panic).
    NotUtf8,
    /// A scheme the gltf crate refuses without reading anything.
    Other,
}

fn buffer_source<'a>(base: &Path, uri: &'a str) -> BufferSource<'a> {
    if !uri.contains(':') {
        return match urlencoding_decode(uri) {
            Some(rel) => BufferSource::File(base.join(rel)),
            None => BufferSource::NotUtf8,
        };
    }
    if let Some(rest) = uri.strip_prefix("data:") {
        // As the crate splits it: the text after the first `;base64,`, or
        // all of it when there is none.
        return BufferSource::Data(rest.split(";base64,").nth(1).unwrap_or(rest));
    }
    match uri.strip_prefix("file://").or_else(|| uri.strip_prefix("file:")) {
        Some(path) => BufferSource::File(PathBuf::from(path)),
        None => BufferSource::Other,
    }
}

/// The most bytes base64 text of this length decodes to.
fn data_uri_capacity(text: &str) -> u64 {
    (text.len() as u64 * 3).div_ceil(4)
}

/// Percent-decoding of a relative URI (glTF URIs are RFC 3986: `my%20file.bin`);
/// `None` when the bytes decoded are not UTF-8.
fn urlencoding_decode(uri: &str) -> Option<String> {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if b[i] == b'%'
            && let (Some(h), Some(l)) = (b.get(i + 1).and_then(|&c| hex(c)), b.get(i + 2).and_then(|&c| hex(c)))
        {
            out.push((h * 16 + l) as u8);
            i += 3;
            continue;
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8(out).ok()
}

/// Whether a path names a glTF scene (by its extension).
pub fn is_scene_path(path: &Path) -> bool {
    matches!(path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref(), Some("gltf" | "glb"))
}
