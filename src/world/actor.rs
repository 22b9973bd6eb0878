//! Actors: the people being filmed. Each is a shape whose faces are the
//! coverage units of the objective, moved along a known trajectory: rigid,
//! or a mesh whose vertices move from step to step (a skinned or morphing
//! character, [`DeformingMesh`]).

use std::sync::Arc;

use glam::{DVec2, DVec3};

use super::check;
use crate::error::{Error, Result};

/// A planar pose on the ground: position in metres, yaw in radians (0 = +x,
/// counter-clockwise positive).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose2 {
    /// x in metres.
    pub x: f64,
    /// y in metres.
    pub y: f64,
    /// Heading in radians, 0 along +x, counter-clockwise positive.
    pub yaw: f64,
}

impl Pose2 {
    /// A pose from its parts.
    pub const fn new(x: f64, y: f64, yaw: f64) -> Self {
        Pose2 { x, y, yaw }
    }

    /// Maps a point of the actor's local frame (x forward, y left, z up; origin
    /// at the base centre on the ground) into the world.
    pub fn transform(&self, p: DVec3) -> DVec3 {
        let (s, c) = self.yaw.sin_cos();
        DVec3::new(self.x + c * p.x - s * p.y, self.y + s * p.x + c * p.y, p.z)
    }
}

/// How a box's surface is split into coverage faces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BoxFaces {
    /// Six faces, one per side (two triangles each).
    #[default]
    Sides,
    /// Twelve faces, one per triangle of [`BoxFaces::Sides`]' split (each
    /// side's diagonal runs from its first bottom corner to its second top
    /// corner; the top and bottom are fans from the (+x, -y) corner), in the
    /// same order: +x, +y, -x, -y, top, bottom.
    Triangles,
    /// Twelve faces, the GreedyPerspectives reference's own triangles, in its
    /// face order and with its diagonals (see [`REFERENCE_BOX_TRIANGLES`]).
    /// The reward takes a square root per face, so which diagonal splits a
    /// side changes the score even when the side's pixel total is the same.
    GreedyPerspectives,
}

/// The GreedyPerspectives reference's box, as its code builds it (corpus
/// README): corners `v0 (-x, -y, 0)`, `v1 (+x, -y, 0)`, `v2 (+x, +y, 0)`,
/// `v3 (-x, +y, 0)` and `v4..v7` the same at the top, with x = length / 2 and
/// y = width / 2 (the reference's w along local x, l along local y); its 12
/// triangles by corner index in face-id order: bottom, side x = -length/2,
/// side y = -width/2, side x = +length/2, side y = +width/2, top. The
/// reference winds some of them inward; [`BoxFaces::GreedyPerspectives`]
/// keeps each triangle's corners and first corner and winds it outward (the
/// renderers cull back faces).
pub const REFERENCE_BOX_TRIANGLES: [[usize; 3]; 12] = [
    [0, 1, 2],
    [2, 3, 0],
    [0, 4, 7],
    [7, 3, 0],
    [0, 1, 5],
    [5, 4, 0],
    [1, 5, 6],
    [6, 1, 2],
    [3, 7, 6],
    [6, 3, 2],
    [4, 5, 6],
    [6, 7, 4],
];

/// The reference box's corners `v0..v7` (see [`REFERENCE_BOX_TRIANGLES`]).
pub fn reference_box_corners(length: f64, width: f64, height: f64) -> [DVec3; 8] {
    let (x, y) = (0.5 * length, 0.5 * width);
    [
        DVec3::new(-x, -y, 0.0),
        DVec3::new(x, -y, 0.0),
        DVec3::new(x, y, 0.0),
        DVec3::new(-x, y, 0.0),
        DVec3::new(-x, -y, height),
        DVec3::new(x, -y, height),
        DVec3::new(x, y, height),
        DVec3::new(-x, y, height),
    ]
}

/// The reference's 12 triangles, each wound outward (local frame).
fn reference_box(length: f64, width: f64, height: f64) -> Vec<[DVec3; 3]> {
    let v = reference_box_corners(length, width, height);
    let centre = DVec3::new(0.0, 0.0, 0.5 * height);
    REFERENCE_BOX_TRIANGLES
        .iter()
        .map(|&[a, b, c]| {
            let (a, b, c) = (v[a], v[b], v[c]);
            let outward = (b - a).cross(c - a).dot((a + b + c) / 3.0 - centre) > 0.0;
            if outward { [a, b, c] } else { [a, c, b] }
        })
        .collect()
}

/// The geometry of an actor, in its local frame: x forward (the yaw
/// direction), y left, z up, base centred on the origin at z = 0.
#[derive(Debug, Clone, PartialEq)]
pub enum ActorShape {
    /// A rectangular box: `length` along local x, `width` along local y.
    Box {
        /// Extent along local x in metres.
        length: f64,
        /// Extent along local y in metres.
        width: f64,
        /// Height in metres.
        height: f64,
        /// Face split.
        faces: BoxFaces,
    },
    /// A regular N-sided polygonal cylinder (Jiang & Isler's actor model): one
    /// face per side, plus the top and the bottom.
    Cylinder {
        /// Number of sides, >= 3.
        sides: u32,
        /// Circumradius in metres (distance from the axis to a vertical edge).
        radius: f64,
        /// Height in metres.
        height: f64,
    },
    /// A triangle mesh. Triangles wind counter-clockwise seen from outside.
    Mesh {
        /// Vertices in the local frame, metres.
        vertices: Vec<DVec3>,
        /// Vertex indices, three per triangle.
        triangles: Vec<[u32; 3]>,
        /// Faces as lists of triangle indices; `None` makes each triangle a face.
        faces: Option<Vec<Vec<u32>>>,
    },
    /// A triangle mesh whose vertices move from step to step (a skinned or
    /// morphing character, deformed once per step by its loader). Shared:
    /// a live shoot's windows copy the world every tick.
    Deforming(Arc<DeformingMesh>),
}

/// A mesh with one vertex array per step: the same triangles and faces,
/// vertices in the actor's local frame at each step (placed by the step's
/// placement or pose like any shape).
#[derive(Debug, Clone, PartialEq)]
pub struct DeformingMesh {
    /// `frames[k][v]`: vertex `v` at the actor's `k`-th step (one frame per
    /// trajectory pose; a trajectory completed by `hold_last` holds the
    /// last frame too).
    pub frames: Vec<Vec<DVec3>>,
    /// Vertex indices, three per triangle, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// Faces as lists of triangle indices: every triangle in exactly one.
    pub faces: Vec<Vec<u32>>,
    /// One name per face (a body part's joint), or empty.
    pub face_names: Vec<String>,
}

impl DeformingMesh {
    /// The vertices of a frame (clamped to the last).
    pub fn frame(&self, k: usize) -> &[DVec3] {
        &self.frames[k.min(self.frames.len() - 1)]
    }

    /// Face `f`'s area in frame `k`, m².
    pub fn face_area(&self, f: usize, k: usize) -> f64 {
        let v = self.frame(k);
        self.faces[f]
            .iter()
            .map(|&t| {
                let [a, b, c] = self.triangles[t as usize].map(|i| v[i as usize]);
                0.5 * (b - a).cross(c - a).length()
            })
            .sum()
    }

    /// The bytes its frames hold (for the memory budget).
    pub fn frame_bytes(vertices: usize, frames: usize) -> f64 {
        vertices as f64 * frames as f64 * std::mem::size_of::<DVec3>() as f64
    }

    fn validate(&self) -> Result<()> {
        if self.triangles.is_empty() {
            return Err(Error::invalid("triangles", "[]", "a mesh needs at least one triangle"));
        }
        if self.triangles.len() > MAX_MESH_TRIANGLES {
            return Err(Error::invalid(
                "triangles",
                format!("{} triangles", self.triangles.len()),
                format!("at most {MAX_MESH_TRIANGLES} are accepted"),
            ));
        }
        let Some(first) = self.frames.first() else {
            return Err(Error::invalid("frames", "[]", "a deforming mesh needs one frame per step"));
        };
        let n = first.len();
        for (k, frame) in self.frames.iter().enumerate() {
            if frame.len() != n {
                return Err(Error::invalid(
                    format!("frames[{k}]"),
                    format!("{} vertices", frame.len()),
                    format!("expected {n} like frames[0]"),
                ));
            }
            // Named only when one is bad: a character has thousands of
            // vertices a step.
            if let Some(v) = frame.iter().position(|p| !p.is_finite()) {
                for (a, c) in frame[v].to_array().iter().enumerate() {
                    check::finite(&format!("frames[{k}][{v}][{a}]"), *c)?;
                }
            }
        }
        for (k, t) in self.triangles.iter().enumerate() {
            for (a, &i) in t.iter().enumerate() {
                if i as usize >= n {
                    return Err(Error::invalid(
                        format!("triangles[{k}][{a}]"),
                        i,
                        format!("vertex index out of range (the mesh has {n} vertices)"),
                    ));
                }
            }
        }
        check_partition(&self.faces, self.triangles.len())?;
        if !self.face_names.is_empty() && self.face_names.len() != self.faces.len() {
            return Err(Error::invalid(
                "face_names",
                format!("{} names", self.face_names.len()),
                format!("expected none or one per face ({})", self.faces.len()),
            ));
        }
        Ok(())
    }
}

/// Checks that `faces` (lists of triangle indices) put each of `triangles`
/// triangles in exactly one face.
fn check_partition(faces: &[Vec<u32>], triangles: usize) -> Result<()> {
    let mut owner = vec![usize::MAX; triangles];
    for (f, tris) in faces.iter().enumerate() {
        if tris.is_empty() {
            return Err(Error::invalid(format!("faces[{f}]"), "[]", "a face needs at least one triangle"));
        }
        for (k, &t) in tris.iter().enumerate() {
            let field = format!("faces[{f}][{k}]");
            let Some(slot) = owner.get_mut(t as usize) else {
                return Err(Error::invalid(
                    field,
                    t,
                    format!("triangle index out of range (the mesh has {triangles} triangles)"),
                ));
            };
            if *slot != usize::MAX {
                return Err(Error::invalid(field, t, format!("triangle already belongs to faces[{}]", *slot)));
            }
            *slot = f;
        }
    }
    if let Some(t) = owner.iter().position(|&o| o == usize::MAX) {
        return Err(Error::invalid("faces", format!("triangle {t}"), "every triangle must belong to exactly one face"));
    }
    Ok(())
}

/// Largest accepted cylinder side count / mesh triangle count; far above any
/// sensible coverage model, low enough to keep a typo from exhausting memory.
pub const MAX_CYLINDER_SIDES: u32 = 1024;
/// See [`MAX_CYLINDER_SIDES`].
pub const MAX_MESH_TRIANGLES: usize = 1 << 20;

/// One coverage unit: one or more triangles of the actor's surface in its
/// local frame, with their total area.
#[derive(Debug, Clone, PartialEq)]
pub struct Face {
    triangles: Vec<[DVec3; 3]>,
    area: f64,
    normal: DVec3,
}

impl Face {
    fn new(triangles: Vec<[DVec3; 3]>) -> Self {
        let mut area = 0.0;
        let mut n = DVec3::ZERO;
        for t in &triangles {
            let c = (t[1] - t[0]).cross(t[2] - t[0]);
            area += 0.5 * c.length();
            n += c;
        }
        Face { triangles, area, normal: n.normalize_or_zero() }
    }

    /// The triangles, local frame, counter-clockwise seen from outside.
    pub fn triangles(&self) -> &[[DVec3; 3]] {
        &self.triangles
    }

    /// Total area in m².
    pub fn area(&self) -> f64 {
        self.area
    }

    /// Area-weighted outward unit normal in the local frame (zero when the
    /// triangles cancel out).
    pub fn normal(&self) -> DVec3 {
        self.normal
    }
}

impl ActorShape {
    /// Checks the dimensions; `field` is the path of the shape for messages.
    pub(crate) fn validate(&self) -> Result<()> {
        match self {
            ActorShape::Box { length, width, height, .. } => {
                check::positive("length", *length)?;
                check::positive("width", *width)?;
                check::positive("height", *height)?;
            }
            ActorShape::Cylinder { sides, radius, height } => {
                if *sides < 3 || *sides > MAX_CYLINDER_SIDES {
                    return Err(Error::invalid("sides", sides, format!("must be within 3..={MAX_CYLINDER_SIDES}")));
                }
                check::positive("radius", *radius)?;
                check::positive("height", *height)?;
            }
            ActorShape::Mesh { vertices, triangles, faces } => {
                if triangles.is_empty() {
                    return Err(Error::invalid("triangles", "[]", "a mesh needs at least one triangle"));
                }
                if triangles.len() > MAX_MESH_TRIANGLES {
                    return Err(Error::invalid(
                        "triangles",
                        format!("{} triangles", triangles.len()),
                        format!("at most {MAX_MESH_TRIANGLES} are accepted"),
                    ));
                }
                for (k, v) in vertices.iter().enumerate() {
                    for (a, c) in v.to_array().iter().enumerate() {
                        check::finite(&format!("vertices[{k}][{a}]"), *c)?;
                    }
                }
                for (k, t) in triangles.iter().enumerate() {
                    for (a, &i) in t.iter().enumerate() {
                        if i as usize >= vertices.len() {
                            return Err(Error::invalid(
                                format!("triangles[{k}][{a}]"),
                                i,
                                format!("vertex index out of range (the mesh has {} vertices)", vertices.len()),
                            ));
                        }
                    }
                    let [a, b, c] = t.map(|i| vertices[i as usize]);
                    if (b - a).cross(c - a).length() <= 1e-12 {
                        return Err(Error::invalid(
                            format!("triangles[{k}]"),
                            format!("{t:?}"),
                            "degenerate triangle (zero area)",
                        ));
                    }
                }
                if let Some(faces) = faces {
                    check_partition(faces, triangles.len())?;
                }
            }
            ActorShape::Deforming(m) => m.validate()?,
        }
        Ok(())
    }

    /// The coverage faces of a validated shape, local frame.
    pub(crate) fn faces(&self) -> Vec<Face> {
        match self {
            ActorShape::Box { length, width, height, faces } => {
                let (l, w) = (0.5 * length, 0.5 * width);
                let outline = [DVec2::new(l, -w), DVec2::new(l, w), DVec2::new(-l, w), DVec2::new(-l, -w)];
                let one_per_triangle = |tris: Vec<[DVec3; 3]>| tris.into_iter().map(|t| Face::new(vec![t])).collect();
                match faces {
                    BoxFaces::Sides => prism(&outline, *height).into_iter().map(Face::new).collect(),
                    BoxFaces::Triangles => one_per_triangle(prism(&outline, *height).into_iter().flatten().collect()),
                    BoxFaces::GreedyPerspectives => one_per_triangle(reference_box(*length, *width, *height)),
                }
            }
            ActorShape::Cylinder { sides, radius, height } => {
                let n = *sides as usize;
                let outline: Vec<DVec2> = (0..n)
                    .map(|k| {
                        let a = std::f64::consts::TAU * k as f64 / n as f64;
                        DVec2::new(radius * a.cos(), radius * a.sin())
                    })
                    .collect();
                prism(&outline, *height).into_iter().map(Face::new).collect()
            }
            ActorShape::Mesh { vertices, triangles, faces } => {
                let tri = |t: &[u32; 3]| t.map(|i| vertices[i as usize]);
                match faces {
                    None => triangles.iter().map(|t| Face::new(vec![tri(t)])).collect(),
                    Some(faces) => faces
                        .iter()
                        .map(|f| Face::new(f.iter().map(|&t| tri(&triangles[t as usize])).collect()))
                        .collect(),
                }
            }
            // The first frame's: the areas and triangles of the other
            // frames come from `Actor::face_area` and `Actor::world_triangles`.
            ActorShape::Deforming(m) => {
                let v = &m.frames[0];
                m.faces
                    .iter()
                    .map(|f| Face::new(f.iter().map(|&t| m.triangles[t as usize].map(|i| v[i as usize])).collect()))
                    .collect()
            }
        }
    }

    /// Radius of the smallest vertical cylinder about the local z axis that
    /// holds the shape (for collision and culling).
    pub fn bounding_radius(&self) -> f64 {
        match self {
            ActorShape::Box { length, width, .. } => 0.5 * length.hypot(*width),
            ActorShape::Cylinder { radius, .. } => *radius,
            ActorShape::Mesh { vertices, .. } => vertices.iter().map(|v| v.truncate().length()).fold(0.0, f64::max),
            ActorShape::Deforming(m) => m.frames.iter().flatten().map(|v| v.truncate().length()).fold(0.0, f64::max),
        }
    }

    /// Top of the shape above its base, metres.
    pub fn top(&self) -> f64 {
        match self {
            ActorShape::Box { height, .. } | ActorShape::Cylinder { height, .. } => *height,
            ActorShape::Mesh { vertices, .. } => vertices.iter().map(|v| v.z).fold(f64::NEG_INFINITY, f64::max),
            ActorShape::Deforming(m) => m.frames.iter().flatten().map(|v| v.z).fold(f64::NEG_INFINITY, f64::max),
        }
    }
}

/// A vertical prism over a counter-clockwise outline from z = 0 to `height`:
/// one group of two triangles per side (side k runs from vertex k to k+1),
/// then the top fan, then the bottom fan. All wound outward.
fn prism(outline: &[DVec2], height: f64) -> Vec<Vec<[DVec3; 3]>> {
    let n = outline.len();
    let b = |k: usize| outline[k % n].extend(0.0);
    let t = |k: usize| outline[k % n].extend(height);
    let mut groups: Vec<Vec<[DVec3; 3]>> =
        (0..n).map(|k| vec![[b(k), b(k + 1), t(k + 1)], [b(k), t(k + 1), t(k)]]).collect();
    groups.push((1..n - 1).map(|k| [t(0), t(k), t(k + 1)]).collect());
    groups.push((1..n - 1).map(|k| [b(0), b(k + 1), b(k)]).collect());
    groups
}

/// An actor: shape, faces, trajectory (one pose per time step) and safety radius.
#[derive(Debug, Clone, PartialEq)]
pub struct Actor {
    pub(crate) name: String,
    pub(crate) shape: ActorShape,
    pub(crate) faces: Vec<Face>,
    pub(crate) trajectory: Vec<Pose2>,
    pub(crate) safety_radius: f64,
    pub(crate) placements: Option<Vec<glam::DAffine3>>,
    /// Per step, metres added to the safety radius (a live window's
    /// prediction uncertainty, [`WindowSpec::margins`]); empty: none.
    ///
    /// [`WindowSpec::margins`]: crate::world::WindowSpec::margins
    pub(crate) margins: Vec<f64>,
    /// A deforming actor's frame at each step (its shape's
    /// [`DeformingMesh::frames`] index); empty for rigid shapes. A live
    /// window re-indexes it as it does the placements.
    pub(crate) frames: Vec<u32>,
}

impl Actor {
    /// Display name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The shape it was built from.
    pub fn shape(&self) -> &ActorShape {
        &self.shape
    }

    /// Its coverage faces, local frame.
    pub fn faces(&self) -> &[Face] {
        &self.faces
    }

    /// One pose per time step (`trajectory()[t]`, length = horizon).
    pub fn trajectory(&self) -> &[Pose2] {
        &self.trajectory
    }

    /// The pose at step `t`.
    pub fn pose(&self, t: usize) -> Pose2 {
        self.trajectory[t]
    }

    /// Radius around the actor that drones must not enter, metres.
    pub fn safety_radius(&self) -> f64 {
        self.safety_radius
    }

    /// The keep-out radius at step `t`: the safety radius plus the step's
    /// margin (a live window's allowance for prediction error; 0 in a
    /// scenario's own world). Past the last step, the last margin.
    pub fn keep_out(&self, t: usize) -> f64 {
        self.safety_radius + self.margins.get(t).or(self.margins.last()).copied().unwrap_or(0.0)
    }

    /// The keep-out radius at `time` seconds on a clock of `step` seconds
    /// per step: linear between the steps' ([`Actor::keep_out`]), as the
    /// actor's position is.
    pub fn keep_out_at(&self, time: f64, step: f64) -> f64 {
        if self.margins.is_empty() {
            return self.safety_radius;
        }
        let u = (time / step).max(0.0);
        let i = u.floor() as usize;
        let f = u - i as f64;
        self.keep_out(i) + f * (self.keep_out(i + 1) - self.keep_out(i))
    }

    /// The margins added to the safety radius per step (empty: none).
    pub fn margins(&self) -> &[f64] {
        &self.margins
    }

    /// The full rigid placements, one per step, when the actor has them
    /// (see `ActorSpec::placements`).
    pub fn placements(&self) -> Option<&[glam::DAffine3]> {
        self.placements.as_deref()
    }

    /// Maps a point of the local frame into the world at step `t`.
    pub fn place(&self, t: usize, p: DVec3) -> DVec3 {
        match &self.placements {
            Some(m) => m[t].transform_point3(p),
            None => self.trajectory[t].transform(p),
        }
    }

    /// The deforming mesh and its frame at step `t`, for deforming actors.
    fn deformed(&self, t: usize) -> Option<(&DeformingMesh, &[DVec3])> {
        match &self.shape {
            ActorShape::Deforming(m) => {
                let k = self.frames.get(t).or(self.frames.last()).map_or(0, |&k| k as usize);
                Some((m, m.frame(k)))
            }
            _ => None,
        }
    }

    /// Face `f`'s triangles in the world at step `t` (a deforming actor's
    /// as deformed at that step).
    pub fn world_triangles(&self, f: usize, t: usize) -> impl Iterator<Item = [DVec3; 3]> + '_ {
        let deformed = self.deformed(t);
        let rigid = deformed.is_none().then(|| self.faces[f].triangles.iter()).into_iter().flatten();
        let moved = deformed
            .into_iter()
            .flat_map(move |(m, v)| m.faces[f].iter().map(move |&k| m.triangles[k as usize].map(|i| v[i as usize])));
        rigid.copied().chain(moved).map(move |tri| tri.map(|p| self.place(t, p)))
    }

    /// A deforming actor at step `t` as one indexed mesh: its vertices in
    /// the world (each placed once) and, per face, its triangles' vertex
    /// indices; the points equal [`Actor::world_triangles`]'. `None` for
    /// rigid actors.
    pub fn world_mesh(&self, t: usize) -> Option<(Vec<DVec3>, impl Iterator<Item = Vec<[u32; 3]>> + '_)> {
        let (m, v) = self.deformed(t)?;
        let placed = v.iter().map(|&p| self.place(t, p)).collect();
        Some((placed, m.faces.iter().map(move |f| f.iter().map(|&k| m.triangles[k as usize]).collect())))
    }

    /// Face `f`'s area at step `t`, m² (a deforming actor's changes with its
    /// frame; a rigid one's is [`Face::area`]).
    pub fn face_area(&self, f: usize, t: usize) -> f64 {
        match &self.shape {
            ActorShape::Deforming(m) => {
                let k = self.frames.get(t).or(self.frames.last()).map_or(0, |&k| k as usize);
                m.face_area(f, k)
            }
            _ => self.faces[f].area,
        }
    }

    /// Whether its vertices move from step to step.
    pub fn deforms(&self) -> bool {
        matches!(self.shape, ActorShape::Deforming(_))
    }

    /// Face `f`'s name (a body part), when its shape names its faces.
    pub fn face_name(&self, f: usize) -> Option<&str> {
        match &self.shape {
            ActorShape::Deforming(m) => m.face_names.get(f).map(String::as_str),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn total_area(faces: &[Face]) -> f64 {
        faces.iter().map(Face::area).sum()
    }

    #[test]
    fn box_faces_have_the_right_areas_and_outward_normals() {
        let shape = ActorShape::Box { length: 2.0, width: 1.0, height: 3.0, faces: BoxFaces::Sides };
        let faces = shape.faces();
        assert_eq!(faces.len(), 6);
        assert!((total_area(&faces) - 2.0 * (2.0 + 6.0 + 3.0)).abs() < 1e-12);
        // Side 0 is +x (length/2 out), area width * height.
        assert!((faces[0].normal() - DVec3::X).length() < 1e-12);
        assert!((faces[0].area() - 3.0).abs() < 1e-12);
        assert!((faces[4].normal() - DVec3::Z).length() < 1e-12);
        assert!((faces[5].normal() + DVec3::Z).length() < 1e-12);
        // Every face's normal points away from the centre.
        let centre = DVec3::new(0.0, 0.0, 1.5);
        for f in &faces {
            for t in f.triangles() {
                let c = (t[0] + t[1] + t[2]) / 3.0;
                assert!((t[1] - t[0]).cross(t[2] - t[0]).dot(c - centre) > 0.0);
            }
        }
        let tri = ActorShape::Box { length: 1.0, width: 1.0, height: 2.5, faces: BoxFaces::Triangles }.faces();
        assert_eq!(tri.len(), 12);
        assert!((total_area(&tri) - (4.0 * 2.5 + 2.0)).abs() < 1e-12);
        assert!(tri.iter().all(|f| f.area() > 0.0));
    }

    #[test]
    fn reference_box_has_the_reference_triangles_wound_outward() {
        let (l, w, h) = (1.0, 0.6, 2.5);
        let faces = ActorShape::Box { length: l, width: w, height: h, faces: BoxFaces::GreedyPerspectives }.faces();
        assert_eq!(faces.len(), 12);
        assert!((total_area(&faces) - 2.0 * (l * w + l * h + w * h)).abs() < 1e-12);
        let v = reference_box_corners(l, w, h);
        let centre = DVec3::new(0.0, 0.0, 0.5 * h);
        // Face normals: bottom, -x, -y, +x, +y, top, two triangles each.
        let normals = [-DVec3::Z, -DVec3::X, -DVec3::Y, DVec3::X, DVec3::Y, DVec3::Z];
        for (f, (face, idx)) in faces.iter().zip(REFERENCE_BOX_TRIANGLES).enumerate() {
            let [t] = face.triangles() else { panic!("face {f}: one triangle") };
            let mut got: Vec<[u64; 3]> = t.iter().map(|p| p.to_array().map(f64::to_bits)).collect();
            let mut want: Vec<[u64; 3]> = idx.iter().map(|&i| v[i].to_array().map(f64::to_bits)).collect();
            assert_eq!(t[0], v[idx[0]], "face {f} keeps its first corner");
            got.sort_unstable();
            want.sort_unstable();
            assert_eq!(got, want, "face {f}: the reference's corners");
            assert!((face.normal() - normals[f / 2]).length() < 1e-12, "face {f} faces outward");
            let c = (t[0] + t[1] + t[2]) / 3.0;
            assert!((t[1] - t[0]).cross(t[2] - t[0]).dot(c - centre) > 0.0);
        }
        // The diagonals differ from the native split's on four of six sides.
        let native = ActorShape::Box { length: l, width: w, height: h, faces: BoxFaces::Triangles }.faces();
        let diagonal_of = |a: &Face, b: &Face| {
            let (ta, tb) = (a.triangles()[0], b.triangles()[0]);
            let mut shared: Vec<[u64; 3]> =
                ta.iter().filter(|p| tb.contains(p)).map(|p| p.to_array().map(f64::to_bits)).collect();
            shared.sort_unstable();
            shared
        };
        // Native side order +x, +y, -x, -y, top, bottom; reference -z, -x, -y, +x, +y, +z.
        let same = [(0, 3), (1, 4), (2, 1), (3, 2), (4, 5), (5, 0)]
            .iter()
            .filter(|&&(n, r)| {
                diagonal_of(&native[2 * n], &native[2 * n + 1]) == diagonal_of(&faces[2 * r], &faces[2 * r + 1])
            })
            .count();
        assert_eq!(same, 2, "+x and -y share their diagonals");
    }

    #[test]
    fn cylinder_faces() {
        let shape = ActorShape::Cylinder { sides: 6, radius: 1.0, height: 2.0 };
        let faces = shape.faces();
        assert_eq!(faces.len(), 8);
        // Regular hexagon of circumradius 1: side length 1, area 3 sqrt(3) / 2.
        assert!((faces[0].area() - 2.0).abs() < 1e-12);
        assert!((faces[6].area() - 1.5 * 3f64.sqrt()).abs() < 1e-12);
        let n0 = faces[0].normal();
        assert!((n0 - DVec3::new(30f64.to_radians().cos(), 30f64.to_radians().sin(), 0.0)).length() < 1e-12);
    }

    #[test]
    fn mesh_validation_names_the_bad_part() {
        let v = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
        let ok = ActorShape::Mesh {
            vertices: v.clone(),
            triangles: vec![[0, 1, 2], [0, 1, 3]],
            faces: Some(vec![vec![0, 1]]),
        };
        ok.validate().unwrap();
        assert_eq!(ok.faces().len(), 1);
        assert!((ok.faces()[0].area() - 1.0).abs() < 1e-12);
        let bad_index = ActorShape::Mesh { vertices: v.clone(), triangles: vec![[0, 1, 7]], faces: None };
        assert_eq!(bad_index.validate().unwrap_err().field(), "triangles[0][2]");
        let degenerate = ActorShape::Mesh { vertices: v.clone(), triangles: vec![[0, 1, 1]], faces: None };
        assert!(degenerate.validate().unwrap_err().message().contains("degenerate"));
        let twice =
            ActorShape::Mesh { vertices: v.clone(), triangles: vec![[0, 1, 2]], faces: Some(vec![vec![0], vec![0]]) };
        assert_eq!(twice.validate().unwrap_err().field(), "faces[1][0]");
        let orphan =
            ActorShape::Mesh { vertices: v, triangles: vec![[0, 1, 2], [0, 1, 3]], faces: Some(vec![vec![1]]) };
        assert!(orphan.validate().is_err());
    }

    #[test]
    fn pose_transform_rotates_counter_clockwise() {
        let p = Pose2::new(1.0, 2.0, std::f64::consts::FRAC_PI_2);
        let w = p.transform(DVec3::new(1.0, 0.0, 0.5));
        assert!((w - DVec3::new(1.0, 3.0, 0.5)).length() < 1e-12);
    }
}
