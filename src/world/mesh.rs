//! Static triangle meshes of the set (buildings, arches, bridges, trees as a
//! DCC tool holds them): occluders for coverage and obstacles for planning,
//! beside the height map.

use std::sync::Arc;

use glam::DVec3;
use parry3d::math::{Pose, Vector};
use parry3d::query::{PointQuery, Ray, RayCast};
use parry3d::shape::TriMesh;

use super::check;
use crate::error::{Error, Result};

/// Largest accepted number of set triangles over all meshes of a world: far
/// above a previs set (a city block is about 10^5-10^6), low enough that a
/// file claiming more is refused before anything is allocated for it.
pub const MAX_SET_TRIANGLES: usize = 1 << 24;

/// One static triangle mesh of the set, in world coordinates (vp4d's frame:
/// metres, z up). Occluder triangles are two-sided: winding does not matter
/// (DCC meshes are often open or mixed), and a drone must keep its safety
/// radius from every triangle.
#[derive(Debug, Clone, PartialEq)]
pub struct SetMesh {
    /// Display name (the glTF node's name, or given by the builder).
    pub name: String,
    /// Vertices in world coordinates, metres.
    pub vertices: Vec<DVec3>,
    /// Vertex indices, three per triangle.
    pub triangles: Vec<[u32; 3]>,
}

impl SetMesh {
    /// A mesh from its parts.
    pub fn new(name: impl Into<String>, vertices: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> SetMesh {
        SetMesh { name: name.into(), vertices, triangles }
    }

    /// Triangle `k`'s corners.
    pub fn triangle(&self, k: usize) -> [DVec3; 3] {
        self.triangles[k].map(|i| self.vertices[i as usize])
    }

    /// Every triangle's corners.
    pub fn world_triangles(&self) -> impl Iterator<Item = [DVec3; 3]> + '_ {
        (0..self.triangles.len()).map(|k| self.triangle(k))
    }

    /// Checks vertices (finite) and indices (in range, at least one triangle).
    /// Zero-area triangles are accepted (DCC exports have them; they cover no
    /// pixel and block nothing).
    pub(crate) fn validate(&self) -> Result<()> {
        if self.triangles.is_empty() {
            return Err(Error::invalid("triangles", "[]", "a set mesh needs at least one triangle"));
        }
        if self.triangles.len() > MAX_SET_TRIANGLES {
            return Err(Error::invalid(
                "triangles",
                format!("{} triangles", self.triangles.len()),
                format!("at most {MAX_SET_TRIANGLES} set triangles are accepted"),
            ));
        }
        for (k, v) in self.vertices.iter().enumerate() {
            for (a, c) in v.to_array().iter().enumerate() {
                check::finite(&format!("vertices[{k}][{a}]"), *c)?;
            }
        }
        for (k, t) in self.triangles.iter().enumerate() {
            for (a, &i) in t.iter().enumerate() {
                if i as usize >= self.vertices.len() {
                    return Err(Error::invalid(
                        format!("triangles[{k}][{a}]"),
                        i,
                        format!("vertex index out of range (the mesh has {} vertices)", self.vertices.len()),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// Every set mesh of a world, with a distance structure over all their
/// triangles (parry's `TriMesh` and its BVH), built once.
#[derive(Debug, Clone, Default)]
pub struct SetGeometry {
    /// Shared, so that a copy (the view search's estimate keeps one) costs
    /// no vertex copy.
    meshes: Arc<[SetMesh]>,
    collider: Option<Arc<TriMesh>>,
    triangles: usize,
}

impl PartialEq for SetGeometry {
    fn eq(&self, other: &Self) -> bool {
        // The collider is derived from the meshes.
        self.meshes == other.meshes
    }
}

impl SetGeometry {
    /// Validates `meshes` and builds their distance structure.
    pub(crate) fn new(meshes: Vec<SetMesh>) -> Result<SetGeometry> {
        let mut total = 0usize;
        for (m, mesh) in meshes.iter().enumerate() {
            mesh.validate().map_err(|e| e.at(&format!("meshes[{m}]")))?;
            total += mesh.triangles.len();
            if total > MAX_SET_TRIANGLES {
                return Err(Error::invalid(
                    "meshes",
                    format!("{total} triangles (and more)"),
                    format!("at most {MAX_SET_TRIANGLES} set triangles are accepted"),
                ));
            }
        }
        let collider = collider(&meshes)?;
        Ok(SetGeometry { meshes: meshes.into(), collider, triangles: total })
    }

    /// The meshes, in the order they were added.
    pub fn meshes(&self) -> &[SetMesh] {
        &self.meshes
    }

    /// Whether the set has no mesh.
    pub fn is_empty(&self) -> bool {
        self.meshes.is_empty()
    }

    /// Total number of set triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles
    }

    /// Every set triangle's corners, mesh by mesh.
    pub fn world_triangles(&self) -> impl Iterator<Item = [DVec3; 3]> + '_ {
        self.meshes.iter().flat_map(SetMesh::world_triangles)
    }

    /// Distance from `p` to the nearest set triangle (infinite without
    /// meshes). Computed in f32 by parry: good to about 1e-6 of the
    /// coordinates' magnitude.
    pub fn distance(&self, p: DVec3) -> f64 {
        match &self.collider {
            None => f64::INFINITY,
            Some(mesh) => {
                let q = Vector::new(p.x as f32, p.y as f32, p.z as f32);
                mesh.distance_to_point(&Pose::IDENTITY, q, false) as f64
            }
        }
    }

    /// Whether the segment from `a` to `b` meets a set triangle (false
    /// without meshes): one ray cast through the collider's BVH, in f32.
    pub fn blocks_segment(&self, a: DVec3, b: DVec3) -> bool {
        let Some(mesh) = &self.collider else { return false };
        let len = a.distance(b);
        if len <= 0.0 {
            return false;
        }
        let d = (b - a) / len;
        let ray =
            Ray::new(Vector::new(a.x as f32, a.y as f32, a.z as f32), Vector::new(d.x as f32, d.y as f32, d.z as f32));
        mesh.intersects_ray(&Pose::IDENTITY, &ray, len as f32)
    }

    /// The axis-aligned bounds of every set vertex, `None` without meshes.
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        let mut it = self.meshes.iter().flat_map(|m| m.vertices.iter().copied());
        let first = it.next()?;
        Some(it.fold((first, first), |(lo, hi), v| (lo.min(v), hi.max(v))))
    }
}

fn collider(meshes: &[SetMesh]) -> Result<Option<Arc<TriMesh>>> {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    for m in meshes {
        let base = vertices.len() as u32;
        vertices.extend(m.vertices.iter().map(|v| Vector::new(v.x as f32, v.y as f32, v.z as f32)));
        // parry's distance queries need no degenerate triangle; they block
        // nothing, so they are left out of the collider.
        indices.extend(
            m.triangles
                .iter()
                .filter(|t| {
                    let [a, b, c] = t.map(|i| m.vertices[i as usize]);
                    (b - a).cross(c - a).length_squared() > 0.0
                })
                .map(|t| t.map(|i| i + base)),
        );
    }
    if indices.is_empty() {
        return Ok(None);
    }
    TriMesh::new(vertices, indices)
        .map(|m| Some(Arc::new(m)))
        .map_err(|e| Error::invalid("meshes", "triangles", format!("cannot build the collision mesh: {e}")))
}
