//! Which set meshes are solids, and whether a point is inside one.
//!
//! The planner's free space knows the set by its distance only (a point
//! far from every triangle is free), so the inside of a closed building is
//! "free" too. No move crosses a wall, so no drone can get in; but a drone
//! that *starts* inside one would plan a whole flight within the walls.
//! [`super::WorldBuilder::build`] refuses such a start.
//!
//! A mesh counts as a solid when it is closed (welded by exact vertex
//! position, every edge is shared by exactly two triangles) and encloses a
//! positive signed volume (its triangles wind outwards, as DCC tools and
//! glTF exporters write buildings). A closed mesh wound inwards is a room
//! seen from inside (a studio to fly in): its inside is free. Open meshes
//! (walls, decks, terrain patches) have no inside.

use std::collections::HashMap;

use glam::DVec3;

use super::mesh::SetMesh;

/// Directions of the containment rays: generic (no axis, no diagonal), so
/// that a ray through a vertex or along an edge is unlikely; three of them
/// vote, so that one such ray cannot decide.
const RAYS: [DVec3; 3] =
    [DVec3::new(0.5773, 0.5714, 0.5832), DVec3::new(-0.6211, 0.3198, 0.7155), DVec3::new(0.2718, -0.8317, 0.4843)];

/// The first of `meshes` that is a solid and has `p` inside. Nothing is
/// copied: a mesh's bounds are its vertices', and only a mesh whose bounds
/// hold `p` (rarely more than one, often none) is checked for being closed
/// and wound outwards, then voted on by the rays.
pub(crate) fn enclosing(meshes: &[SetMesh], p: DVec3) -> Option<usize> {
    meshes.iter().position(|m| {
        let (lo, hi) =
            m.vertices.iter().fold((DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        !(p.cmplt(lo).any() || p.cmpgt(hi).any()) && is_closed(m) && signed_volume(m) > 0.0 && contains(m, p)
    })
}

/// Whether every edge of `m`, welded by exact vertex position, is shared
/// by exactly two triangles (a watertight surface).
fn is_closed(m: &SetMesh) -> bool {
    if m.triangles.len() < 4 {
        return false;
    }
    let key = |v: DVec3| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
    let mut ids: HashMap<[u64; 3], u32> = HashMap::new();
    let welded: Vec<u32> = m
        .vertices
        .iter()
        .map(|&v| {
            let n = ids.len() as u32;
            *ids.entry(key(v)).or_insert(n)
        })
        .collect();
    let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
    for t in &m.triangles {
        let w = t.map(|i| welded[i as usize]);
        if w[0] == w[1] || w[1] == w[2] || w[0] == w[2] {
            // A degenerate triangle: no area, no side.
            continue;
        }
        for (a, b) in [(w[0], w[1]), (w[1], w[2]), (w[2], w[0])] {
            *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    !edges.is_empty() && edges.values().all(|&c| c == 2)
}

/// The volume the triangles enclose, positive when they wind outwards
/// (counter-clockwise seen from outside).
fn signed_volume(m: &SetMesh) -> f64 {
    m.world_triangles().map(|[a, b, c]| a.dot(b.cross(c))).sum::<f64>() / 6.0
}

/// Whether `p` is inside closed mesh `m`: at least two of three rays cross
/// its surface an odd number of times.
fn contains(m: &SetMesh, p: DVec3) -> bool {
    RAYS.iter().filter(|&&d| crossings(m, p, d.normalize()) % 2 == 1).count() >= 2
}

fn crossings(m: &SetMesh, o: DVec3, d: DVec3) -> usize {
    m.world_triangles().filter(|t| hits(o, d, t)).count()
}

/// Möller–Trumbore: whether the ray from `o` along `d` crosses triangle `t`
/// at a positive distance.
fn hits(o: DVec3, d: DVec3, [a, b, c]: &[DVec3; 3]) -> bool {
    let (e1, e2) = (*b - *a, *c - *a);
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-15 {
        return false;
    }
    let inv = 1.0 / det;
    let s = o - *a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let q = s.cross(e1);
    let v = d.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    e2.dot(q) * inv > 1e-12
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An axis-aligned box from `lo` to `hi`, wound outwards, with each
    /// face's vertices its own (split as exporters split them at seams).
    fn cube(lo: DVec3, hi: DVec3, inwards: bool) -> SetMesh {
        let c = |x: usize, y: usize, z: usize| DVec3::new([lo.x, hi.x][x], [lo.y, hi.y][y], [lo.z, hi.z][z]);
        // Quads counter-clockwise seen from outside.
        let quads = [
            [c(0, 0, 0), c(0, 1, 0), c(1, 1, 0), c(1, 0, 0)],
            [c(0, 0, 1), c(1, 0, 1), c(1, 1, 1), c(0, 1, 1)],
            [c(0, 0, 0), c(1, 0, 0), c(1, 0, 1), c(0, 0, 1)],
            [c(1, 1, 0), c(0, 1, 0), c(0, 1, 1), c(1, 1, 1)],
            [c(0, 1, 0), c(0, 0, 0), c(0, 0, 1), c(0, 1, 1)],
            [c(1, 0, 0), c(1, 1, 0), c(1, 1, 1), c(1, 0, 1)],
        ];
        let mut vertices = Vec::new();
        let mut triangles = Vec::new();
        for q in quads {
            let n = vertices.len() as u32;
            vertices.extend(q);
            let (t1, t2) = ([n, n + 1, n + 2], [n, n + 2, n + 3]);
            if inwards {
                triangles.extend([[t1[0], t1[2], t1[1]], [t2[0], t2[2], t2[1]]]);
            } else {
                triangles.extend([t1, t2]);
            }
        }
        SetMesh::new("cube", vertices, triangles)
    }

    #[test]
    fn a_closed_outward_box_is_a_solid_and_contains_its_inside() {
        let m = cube(DVec3::ZERO, DVec3::new(4.0, 3.0, 5.0), false);
        assert!(is_closed(&m));
        assert!((signed_volume(&m) - 60.0).abs() < 1e-9);
        let s = std::slice::from_ref(&m);
        assert_eq!(enclosing(s, DVec3::new(2.0, 1.5, 2.5)), Some(0));
        assert_eq!(enclosing(s, DVec3::new(0.01, 2.99, 4.99)), Some(0));
        for p in [DVec3::new(-0.01, 1.5, 2.5), DVec3::new(2.0, 1.5, 5.01), DVec3::new(9.0, 9.0, 9.0)] {
            assert_eq!(enclosing(s, p), None, "{p}");
        }
    }

    #[test]
    fn rooms_and_open_meshes_have_no_solid_inside() {
        // Wound inwards: a room to fly in.
        let room = cube(DVec3::ZERO, DVec3::splat(10.0), true);
        assert!(is_closed(&room) && signed_volume(&room) < 0.0);
        // A box without its top face: open.
        let mut open = cube(DVec3::ZERO, DVec3::splat(2.0), false);
        open.triangles.drain(2..4);
        assert!(!is_closed(&open));
        // Points inside each of them are in no solid.
        assert_eq!(enclosing(&[room, open], DVec3::splat(1.0)), None);
    }
}
