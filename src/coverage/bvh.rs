//! A bounding-volume hierarchy over the set's triangles, so that the fast
//! renderer visits only the few triangles that can stand between the eye and
//! an actor instead of all of them.
//!
//! parry's `Bvh` (binned SAH build) over one box per triangle. It was
//! measured against our own f64 median-split tree (front-to-back walk, plane
//! masks) on the benchmark's 52,000-triangle city: about 19 µs per query
//! against 24 µs, its better tree outweighing the f32 boxes. parry keeps f32
//! boxes, and the culling must be conservative to keep the fast renderer
//! equal to the reference count for count, so each triangle's box is widened
//! by far more than the f32 rounding (about 6e-8 relative) before it is
//! stored; the tree's inner boxes are unions of those, exact in f32.
//! Whatever order the tree yields its leaves in, the counts are the same
//! (the renderer keeps the larger key per pixel); the build is sequential
//! and deterministic, so the order is too.

use glam::DVec3;
use parry3d::bounding_volume::Aabb;
use parry3d::math::Vector;
use parry3d::partitioning::{Bvh as Tree, BvhBuildStrategy};

/// A half-space `n . x >= d` (world coordinates).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Plane {
    pub n: DVec3,
    pub d: f64,
}

impl Plane {
    /// Whether a box lies wholly outside: its corner farthest along `n` is.
    #[inline]
    fn rejects_box(&self, lo: DVec3, hi: DVec3) -> bool {
        self.n.dot(DVec3::select(self.n.cmpge(DVec3::ZERO), hi, lo)) < self.d
    }

    /// Whether every corner of a triangle lies outside (then all of it does).
    #[inline]
    fn rejects_triangle(&self, v: &[DVec3; 3]) -> bool {
        v.iter().all(|p| self.n.dot(*p) < self.d)
    }
}

/// Widening of a triangle's box before rounding to f32: relative and
/// absolute (metres), each over ten times the rounding it must absorb.
const WIDEN: f64 = 1e-6;

/// The tree over a scene's `set_tris` (leaf data: the triangle's index).
#[derive(Debug, Clone, Default)]
pub(crate) struct Bvh {
    tree: Option<Tree>,
}

impl Bvh {
    /// Builds the tree over `tris`.
    pub fn new(tris: &[[DVec3; 3]]) -> Bvh {
        if tris.is_empty() {
            return Bvh::default();
        }
        let f32s = |p: DVec3| Vector::new(p.x as f32, p.y as f32, p.z as f32);
        let boxes: Vec<Aabb> = tris
            .iter()
            .map(|t| {
                let (lo, hi) = (t[0].min(t[1]).min(t[2]), t[0].max(t[1]).max(t[2]));
                let lo = lo - (lo.abs() * WIDEN + WIDEN);
                let hi = hi + (hi.abs() * WIDEN + WIDEN);
                Aabb::new(f32s(lo), f32s(hi))
            })
            .collect();
        Bvh { tree: Some(Tree::from_leaves(BvhBuildStrategy::Binned, &boxes)) }
    }

    /// Whether the tree holds no triangle.
    pub fn is_empty(&self) -> bool {
        self.tree.is_none()
    }

    /// Calls `f` with the index of every triangle of `tris` (the slice the
    /// tree was built on) that may meet the intersection of `planes`: no
    /// plane has all its corners outside. Conservative: a triangle meeting
    /// the region is always given; some that do not may be. Stops when `f`
    /// returns `false` (the caller has nothing left to hide).
    pub fn visit(&self, tris: &[[DVec3; 3]], planes: &[Plane], mut f: impl FnMut(u32) -> bool) {
        let Some(tree) = &self.tree else { return };
        let f64s = |v: Vector| DVec3::new(v.x as f64, v.y as f64, v.z as f64);
        let leaves = tree.leaves(|node| {
            let (lo, hi) = (f64s(node.mins()), f64s(node.maxs()));
            !planes.iter().any(|p| p.rejects_box(lo, hi))
        });
        for k in leaves {
            if !planes.iter().any(|p| p.rejects_triangle(&tris[k as usize])) && !f(k) {
                return;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn visits_exactly_what_brute_force_keeps() {
        let mut seed = 3;
        let mut r = || lcg(&mut seed) * 20.0 - 10.0;
        // Some triangles far from the origin, where f32 rounding is coarse.
        let tris: Vec<[DVec3; 3]> = (0..2000)
            .map(|k| {
                let c = DVec3::new(r(), r(), r()) + if k % 3 == 0 { DVec3::splat(5000.0) } else { DVec3::ZERO };
                [c, c + DVec3::new(r(), r(), r()) * 0.1, c + DVec3::new(r(), r(), r()) * 0.1]
            })
            .collect();
        let bvh = Bvh::new(&tris);
        for n in 0..60 {
            let shift = if n % 3 == 0 { 5000.0 } else { 0.0 };
            let planes: Vec<Plane> = (0..4)
                .map(|_| {
                    let n = DVec3::new(r(), r(), r()).normalize();
                    Plane { n, d: r() * 0.5 - 3.0 + n.dot(DVec3::splat(shift)) }
                })
                .collect();
            let mut got = Vec::new();
            bvh.visit(&tris, &planes, |k| {
                got.push(k);
                true
            });
            got.sort();
            let want: Vec<u32> = (0..tris.len() as u32)
                .filter(|&k| !planes.iter().any(|p| p.rejects_triangle(&tris[k as usize])))
                .collect();
            assert_eq!(got, want);
        }
    }
}
