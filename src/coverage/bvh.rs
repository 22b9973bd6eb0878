//! A bounding-volume hierarchy over the set's triangles, so that the fast
//! renderer visits only the few triangles that can stand between the eye and
//! an actor instead of all of them.
//!
//! Our own tree rather than parry's `Bvh`: parry keeps f32 boxes, and the
//! culling must be conservative to keep the fast renderer equal to the
//! reference count for count; f64 boxes built from the very corners the
//! renderers project need no widening argument. Building is deterministic
//! (ties in the split order broken by triangle index), so the traversal order
//! and everything downstream is the same on every run and thread count.

use glam::DVec3;

/// Triangles per leaf: small enough that a leaf's box is tight around thin
/// features (window frames, ledges), large enough to keep the tree shallow.
const LEAF: usize = 4;

/// One node: an axis-aligned box and either two children (`count == 0`:
/// nodes `first` and `first + 1`) or a leaf's triangles
/// (`order[first..first + count]`).
#[derive(Debug, Clone, Copy)]
struct Node {
    lo: DVec3,
    hi: DVec3,
    first: u32,
    count: u32,
}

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
        let p = DVec3::select(self.n.cmpge(DVec3::ZERO), hi, lo);
        self.n.dot(p) < self.d
    }

    /// Whether every corner of a triangle lies outside (then all of it does).
    #[inline]
    fn rejects_triangle(&self, v: &[DVec3; 3]) -> bool {
        v.iter().all(|p| self.n.dot(*p) < self.d)
    }
}

/// The tree over a scene's `set_tris`.
#[derive(Debug, Clone, Default)]
pub(crate) struct Bvh {
    nodes: Vec<Node>,
    /// Triangle indices into the scene's `set_tris`, leaf by leaf.
    order: Vec<u32>,
}

impl Bvh {
    /// Builds the tree by median splits along the longest axis of the
    /// triangles' centroids.
    pub fn new(tris: &[[DVec3; 3]]) -> Bvh {
        if tris.is_empty() {
            return Bvh::default();
        }
        let centroids: Vec<DVec3> = tris.iter().map(|t| (t[0] + t[1] + t[2]) / 3.0).collect();
        let mut order: Vec<u32> = (0..tris.len() as u32).collect();
        let mut nodes = vec![Node { lo: DVec3::ZERO, hi: DVec3::ZERO, first: 0, count: 0 }];
        // (node, range of `order`), processed depth first.
        let mut todo = vec![(0usize, 0usize, tris.len())];
        while let Some((node, start, end)) = todo.pop() {
            let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
            let (mut clo, mut chi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
            for &k in &order[start..end] {
                for v in tris[k as usize] {
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
                clo = clo.min(centroids[k as usize]);
                chi = chi.max(centroids[k as usize]);
            }
            nodes[node].lo = lo;
            nodes[node].hi = hi;
            let extent = chi - clo;
            if end - start <= LEAF || extent.max_element() <= 0.0 {
                nodes[node].first = start as u32;
                nodes[node].count = (end - start) as u32;
                continue;
            }
            let axis = if extent.x >= extent.y && extent.x >= extent.z {
                0
            } else if extent.y >= extent.z {
                1
            } else {
                2
            };
            let mid = start + (end - start) / 2;
            order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
                centroids[a as usize][axis].total_cmp(&centroids[b as usize][axis]).then(a.cmp(&b))
            });
            let left = nodes.len();
            nodes.push(Node { lo: DVec3::ZERO, hi: DVec3::ZERO, first: 0, count: 0 });
            nodes.push(Node { lo: DVec3::ZERO, hi: DVec3::ZERO, first: 0, count: 0 });
            nodes[node].first = left as u32;
            todo.push((left + 1, mid, end));
            todo.push((left, start, mid));
        }
        Bvh { nodes, order }
    }

    /// Whether the tree holds no triangle.
    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// Calls `f` with the index of every triangle of `tris` (the slice the
    /// tree was built on) that may meet the intersection of `planes`: no
    /// plane has all its corners outside. Conservative: a triangle meeting
    /// the region is always given; some that do not may be. In tree order,
    /// the same on every call.
    pub fn visit(&self, tris: &[[DVec3; 3]], planes: &[Plane], stack: &mut Vec<u32>, mut f: impl FnMut(u32)) {
        if self.nodes.is_empty() {
            return;
        }
        stack.clear();
        stack.push(0);
        while let Some(n) = stack.pop() {
            let node = self.nodes[n as usize];
            if planes.iter().any(|p| p.rejects_box(node.lo, node.hi)) {
                continue;
            }
            if node.count == 0 {
                stack.push(node.first + 1);
                stack.push(node.first);
                continue;
            }
            for &k in &self.order[node.first as usize..(node.first + node.count) as usize] {
                if !planes.iter().any(|p| p.rejects_triangle(&tris[k as usize])) {
                    f(k);
                }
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
        let tris: Vec<[DVec3; 3]> = (0..2000)
            .map(|_| {
                let c = DVec3::new(r(), r(), r());
                [c, c + DVec3::new(r(), r(), r()) * 0.1, c + DVec3::new(r(), r(), r()) * 0.1]
            })
            .collect();
        let bvh = Bvh::new(&tris);
        let mut stack = Vec::new();
        for _ in 0..50 {
            let planes: Vec<Plane> =
                (0..4).map(|_| Plane { n: DVec3::new(r(), r(), r()).normalize(), d: r() * 0.5 - 3.0 }).collect();
            let mut got = Vec::new();
            bvh.visit(&tris, &planes, &mut stack, |k| got.push(k));
            got.sort();
            let want: Vec<u32> = (0..tris.len() as u32)
                .filter(|&k| !planes.iter().any(|p| p.rejects_triangle(&tris[k as usize])))
                .collect();
            assert_eq!(got, want);
        }
    }
}
