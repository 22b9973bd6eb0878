//! The geometry a renderer draws, prepared once per world: actor triangles
//! in world coordinates for every time step, the occluding cells, and the
//! set-mesh triangles with their culling tree.

use glam::{DVec2, DVec3};

use super::bvh::Bvh;
use crate::world::World;

/// One actor triangle at one time step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ActorTri {
    pub v: [DVec3; 3],
    /// Global face index (faces of actor 0 first, then actor 1, ...).
    pub face: u32,
}

/// Where an actor is at one time step, for culling.
///
/// A deforming actor's triangles also share their vertices
/// (`Step::verts[verts.0..verts.1]`, indexed by `Step::idx`), so that a
/// renderer moves each vertex into the camera once, not once per corner.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ActorBounds {
    /// Position on the ground.
    pub center: DVec2,
    /// Radius of a vertical cylinder about `center` holding the shape.
    pub radius: f64,
    /// Lowest and highest point of the shape at this step, metres.
    pub bottom: f64,
    pub top: f64,
    /// Its triangles: `tris[start..end]` of the step.
    pub start: usize,
    pub end: usize,
    /// Its shared vertices, `Step::verts[verts.0..verts.1]` (empty: its
    /// triangles are not indexed).
    pub verts: (usize, usize),
}

/// All actor geometry at one time step.
#[derive(Debug, Clone, Default)]
pub(crate) struct Step {
    pub tris: Vec<ActorTri>,
    pub actors: Vec<ActorBounds>,
    /// The indexed actors' vertices, world coordinates.
    pub verts: Vec<DVec3>,
    /// Per triangle of an indexed actor (`tris[k]` is `idx[k]`, the
    /// actor's first triangle at `idx[start]`), its corners in `verts`;
    /// `tris` holds the same points.
    pub idx: Vec<[u32; 3]>,
}

/// A height-map cell with a non-zero height: a box from z = 0 to `h`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Cell {
    pub lo: DVec2,
    pub hi: DVec2,
    pub h: f64,
}

/// Prepared geometry of a world.
#[derive(Debug, Clone)]
pub(crate) struct Scene {
    pub steps: Vec<Step>,
    /// Occluding cells, indexed `i * ny + j`, `None` for flat ground.
    pub grid: Vec<Option<Cell>>,
    /// Every occluding cell, in index order.
    pub cells: Vec<Cell>,
    pub nx: usize,
    pub ny: usize,
    pub origin: DVec2,
    pub cell_size: f64,
    pub face_count: usize,
    /// Every static set-mesh triangle, world coordinates (two-sided
    /// occluders), in the order of `World::set().world_triangles()`.
    pub set_tris: Vec<[DVec3; 3]>,
    /// A tree over `set_tris`, so that the fast renderer finds the few set
    /// triangles between the eye and an actor without visiting all.
    pub set_bvh: Bvh,
}

impl Scene {
    pub fn new(world: &World) -> Scene {
        let m = world.map();
        let (nx, ny, g, o) = (m.nx(), m.ny(), m.cell_size(), m.origin());
        // Cell corners come from one formula so that neighbours share
        // bit-identical vertices.
        let corner = |i: usize, j: usize| DVec2::new(o.x + i as f64 * g, o.y + j as f64 * g);
        let mut grid = vec![None; nx * ny];
        let mut cells = Vec::new();
        for i in 0..nx {
            for j in 0..ny {
                let h = m.height(i, j);
                if h > 0.0 {
                    let c = Cell { lo: corner(i, j), hi: corner(i + 1, j + 1), h };
                    grid[i * ny + j] = Some(c);
                    cells.push(c);
                }
            }
        }
        let steps = (0..world.time().horizon)
            .map(|t| {
                let mut step = Step::default();
                let mut face = 0u32;
                for actor in world.actors() {
                    let pose = actor.pose(t);
                    let start = step.tris.len();
                    let v0 = step.verts.len();
                    match actor.world_mesh(t) {
                        Some((verts, faces)) => {
                            // The idx entries line up with tris from the
                            // first indexed actor on: pad the rigid ones before.
                            step.idx.resize(start, [0; 3]);
                            for tris in faces {
                                for tri in tris {
                                    step.tris.push(ActorTri { v: tri.map(|i| verts[i as usize]), face });
                                    step.idx.push(tri.map(|i| i + v0 as u32));
                                }
                                face += 1;
                            }
                            step.verts.extend(verts);
                        }
                        None => {
                            for f in 0..actor.faces().len() {
                                for v in actor.world_triangles(f, t) {
                                    step.tris.push(ActorTri { v, face });
                                }
                                face += 1;
                            }
                        }
                    }
                    // Bounds from the placed triangles themselves, whatever the shape.
                    let center = DVec2::new(pose.x, pose.y);
                    let (mut radius, mut bottom, mut top) = (0.0f64, f64::INFINITY, f64::NEG_INFINITY);
                    for v in step.tris[start..].iter().flat_map(|t| t.v) {
                        radius = radius.max((v.truncate() - center).length());
                        bottom = bottom.min(v.z);
                        top = top.max(v.z);
                    }
                    let verts = (v0, step.verts.len());
                    step.actors.push(ActorBounds { center, radius, bottom, top, start, end: step.tris.len(), verts });
                }
                step
            })
            .collect();
        let set_tris: Vec<[DVec3; 3]> = world.set().world_triangles().collect();
        let set_bvh = Bvh::new(&set_tris);
        Scene { steps, grid, cells, nx, ny, origin: o, cell_size: g, face_count: world.face_count(), set_tris, set_bvh }
    }
}

impl Scene {
    /// Whether `eye` is inside an occluding cell's box (then the camera sees
    /// the box from inside: nothing else). A point on a box's boundary is
    /// outside.
    pub fn eye_inside_occluder(&self, eye: DVec3) -> bool {
        let fx = (eye.x - self.origin.x) / self.cell_size;
        let fy = (eye.y - self.origin.y) / self.cell_size;
        if !(fx >= 0.0 && fy >= 0.0) {
            return false;
        }
        let (i, j) = (fx.floor() as usize, fy.floor() as usize);
        if i >= self.nx || j >= self.ny {
            return false;
        }
        self.grid[i * self.ny + j].as_ref().is_some_and(|c| {
            eye.x > c.lo.x && eye.x < c.hi.x && eye.y > c.lo.y && eye.y < c.hi.y && eye.z > 0.0 && eye.z < c.h
        })
    }
}

/// Whether a triangle (counter-clockwise seen from outside) faces `eye`.
#[inline]
pub(crate) fn faces_eye(v: &[DVec3; 3], eye: DVec3) -> bool {
    (v[1] - v[0]).cross(v[2] - v[0]).dot(eye - v[0]) > 0.0
}

/// The faces of a cell's box that face `eye` (top and up to two sides; the
/// bottom lies on the ground and is never seen from above it), as quads
/// wound outward. Both renderers draw exactly these.
///
/// When the eye is within `near` of the box (on its boundary: touching a
/// wall, or between two adjacent boxes; or so close that the near plane
/// cuts a front face away) every face is given, each wound towards the eye:
/// the box then shows its far faces from inside, as a box drawn without
/// back-face culling does (the GreedyPerspectives reference's renders). Far
/// from the box the back faces lie behind its front faces, so drawing them
/// would change nothing.
pub(crate) fn cell_quads(c: &Cell, eye: DVec3, near: f64, mut emit: impl FnMut([DVec3; 4])) {
    let (x0, y0, x1, y1, h) = (c.lo.x, c.lo.y, c.hi.x, c.hi.y, c.h);
    let p = |x: f64, y: f64, z: f64| DVec3::new(x, y, z);
    let top = [p(x0, y0, h), p(x1, y0, h), p(x1, y1, h), p(x0, y1, h)];
    let east = [p(x1, y0, 0.0), p(x1, y1, 0.0), p(x1, y1, h), p(x1, y0, h)];
    let west = [p(x0, y1, 0.0), p(x0, y0, 0.0), p(x0, y0, h), p(x0, y1, h)];
    let north = [p(x1, y1, 0.0), p(x0, y1, 0.0), p(x0, y1, h), p(x1, y1, h)];
    let south = [p(x0, y0, 0.0), p(x1, y0, 0.0), p(x1, y0, h), p(x0, y0, h)];
    let close = eye.x >= x0 - near
        && eye.x <= x1 + near
        && eye.y >= y0 - near
        && eye.y <= y1 + near
        && eye.z >= -near
        && eye.z <= h + near;
    if close {
        let bottom = [p(x0, y0, 0.0), p(x0, y1, 0.0), p(x1, y1, 0.0), p(x1, y0, 0.0)];
        // (face, eye in front of it, eye on its plane: seen edge-on, left out).
        let faces = [
            (top, eye.z > h, eye.z == h),
            (east, eye.x > x1, eye.x == x1),
            (west, eye.x < x0, eye.x == x0),
            (north, eye.y > y1, eye.y == y1),
            (south, eye.y < y0, eye.y == y0),
            (bottom, eye.z < 0.0, eye.z == 0.0),
        ];
        for (q, front, edge_on) in faces {
            if !edge_on {
                emit(if front { q } else { [q[3], q[2], q[1], q[0]] });
            }
        }
        return;
    }
    if eye.z > h {
        emit(top);
    }
    if eye.x > x1 {
        emit(east);
    } else if eye.x < x0 {
        emit(west);
    }
    if eye.y > y1 {
        emit(north);
    } else if eye.y < y0 {
        emit(south);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cell_faces_point_at_the_eye() {
        let c = Cell { lo: DVec2::new(0.0, 0.0), hi: DVec2::new(1.0, 1.0), h: 2.0 };
        for eye in [DVec3::new(3.0, 0.5, 5.0), DVec3::new(-2.0, -2.0, 1.0), DVec3::new(0.5, 4.0, 3.0)] {
            let mut n = 0;
            cell_quads(&c, eye, 0.05, |q| {
                assert!(faces_eye(&[q[0], q[1], q[2]], eye), "{q:?} from {eye}");
                assert!(faces_eye(&[q[0], q[2], q[3]], eye), "{q:?} from {eye}");
                n += 1;
            });
            assert!(n >= 1);
        }
        // Directly above: only the top.
        let mut n = 0;
        cell_quads(&c, DVec3::new(0.5, 0.5, 5.0), 0.05, |_| n += 1);
        assert_eq!(n, 1);
    }

    #[test]
    fn a_box_at_the_eye_shows_every_face_towards_it() {
        let c = Cell { lo: DVec2::new(0.0, 0.0), hi: DVec2::new(1.0, 1.0), h: 2.0 };
        // On the wall x = 1, on the shared face of two boxes (y = 1), on an
        // edge, within near of the wall outside: every face not edge-on,
        // each facing the eye.
        for (eye, faces) in [
            (DVec3::new(1.0, 0.5, 1.0), 5),
            (DVec3::new(0.5, 1.0, 1.5), 5),
            (DVec3::new(1.0, 1.0, 1.5), 4),
            (DVec3::new(1.03, 0.5, 1.0), 6),
        ] {
            let mut n = 0;
            cell_quads(&c, eye, 0.05, |q| {
                assert!(faces_eye(&[q[0], q[1], q[2]], eye), "{q:?} from {eye}");
                n += 1;
            });
            assert_eq!(n, faces, "{eye}");
        }
        // Beyond near: the camera-facing faces only.
        let mut n = 0;
        cell_quads(&c, DVec3::new(1.2, 0.5, 1.0), 0.05, |_| n += 1);
        assert_eq!(n, 1);
    }
}
