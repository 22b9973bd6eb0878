//! Triangle rasterisation shared by the reference and the fast renderer.
//!
//! Both renderers call exactly these routines, so a pixel's coverage and
//! depth are bit-identical whichever path drew it; the renderers differ only
//! in which triangles and pixels they visit.
//!
//! Rules:
//! - **Pixel centres**: pixel `(i, j)` is sampled at `(i + 0.5, j + 0.5)`.
//! - **Edges**: a centre exactly on an edge belongs to the triangle whose edge
//!   function grows towards +x (or, for a horizontal edge, towards +y), so a
//!   centre on an edge shared by two triangles is counted once. Edge
//!   coefficients come from the endpoints in a canonical order, which makes the
//!   two triangles' functions exact negatives of each other.
//! - **Depth**: inverse depth `w = 1 / z`, affine in screen space, taken from
//!   the primitive's plane in camera space (not fitted through vertices), so
//!   every piece of a clipped face has the same depth function. Larger is
//!   nearer; ties are broken by a priority: occluders win, then lower face ids.
//! - **Primitives**: convex planar polygons (actor triangles, box quads).
//! - **Clipping**: against the near and far planes, in camera space.

use glam::{DVec2, DVec3};

use super::camera::View;

/// Most edges a primitive has: a quad clipped by the near and far planes.
const MAX_EDGES: usize = 8;

/// A convex polygon ready to rasterise: edge functions `a x + b y + c >= 0`
/// inside, an inverse-depth plane, and its pixel bounds.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Setup {
    /// Left edges (`a > 0`, bound the span from below), then right edges
    /// (`a < 0`), then horizontal ones.
    edges: [Edge; MAX_EDGES],
    n: usize,
    n_left: usize,
    n_right: usize,
    depth: [f64; 3],
    /// Inclusive pixel rows touched.
    pub rows: (i32, i32),
    /// Inclusive pixel columns touched.
    pub cols: (i32, i32),
    /// Largest inverse depth over the polygon (its nearest point).
    pub nearest: f64,
    /// Smallest inverse depth over the polygon (its farthest point).
    pub farthest: f64,
}

/// `a x + b y + c`, with what the span search needs precomputed.
#[derive(Debug, Clone, Copy, Default)]
struct Edge {
    a: f64,
    b: f64,
    c: f64,
    /// `1 / a`, or 0 for a horizontal edge.
    inv_a: f64,
    /// Whether a centre exactly on the edge is inside (the tie rule).
    tie: bool,
}

impl Edge {
    fn new([a, b, c]: [f64; 3]) -> Edge {
        Edge { a, b, c, inv_a: if a != 0.0 { 1.0 / a } else { 0.0 }, tie: a > 0.0 || (a == 0.0 && b > 0.0) }
    }

    #[inline]
    fn inside(&self, x: f64, k: f64) -> bool {
        let v = self.a * x + k;
        v > 0.0 || (v == 0.0 && self.tie)
    }
}

/// Distance from a pixel centre within which a span bound is checked
/// against the exact per-pixel test, in pixels.
const ROOT_MARGIN: f64 = 1e-4;

trait FloorFast {
    /// `floor` for values already clamped to the i32 range; the std version
    /// is a library call on baseline x86-64, and this is the hot loop.
    fn floor_fast(self) -> i32;
}

impl FloorFast for f64 {
    #[inline]
    fn floor_fast(self) -> i32 {
        let i = self as i32;
        if (i as f64) > self { i - 1 } else { i }
    }
}

fn canonical(p: DVec2, q: DVec2) -> (DVec2, DVec2) {
    if (p.x, p.y) <= (q.x, q.y) { (p, q) } else { (q, p) }
}

/// Edge function of the line through `p` and `q`, oriented so that `r` is
/// inside; `None` when `r` is on the line.
fn edge(p: DVec2, q: DVec2, r: DVec2) -> Option<[f64; 3]> {
    let (p, q) = canonical(p, q);
    let a = p.y - q.y;
    let b = q.x - p.x;
    let c = -(a * p.x + b * p.y);
    let at_r = a * r.x + (b * r.y + c);
    if at_r > 0.0 {
        Some([a, b, c])
    } else if at_r < 0.0 {
        Some([-a, -b, -c])
    } else {
        None
    }
}

impl Setup {
    /// Sets up a convex polygon given by its screen vertices (in order) and
    /// its inverse-depth plane `w = a x + b y + c`; `None` when it is
    /// degenerate or misses the `width x height` image.
    pub fn new(
        s: &[DVec2],
        depth: [f64; 3],
        (farthest, nearest): (f64, f64),
        width: u32,
        height: u32,
    ) -> Option<Setup> {
        let n = s.len();
        if !(3..=MAX_EDGES).contains(&n) {
            return None;
        }
        let (mut min, mut max) = (s[0], s[0]);
        let mut centroid = DVec2::ZERO;
        for &p in s {
            if !p.is_finite() {
                return None;
            }
            min = min.min(p);
            max = max.max(p);
            centroid += p;
        }
        centroid /= n as f64;
        // The pixel centres the bounds hold, before the edges are set up:
        // most triangles of a distant, finely meshed character hold none.
        let (rows, cols) = centre_bounds(min, max, width, height)?;
        let mut edges = [Edge::default(); MAX_EDGES];
        for k in 0..n {
            let (p, q) = (s[k], s[(k + 1) % n]);
            if p == q {
                return None;
            }
            edges[k] = Edge::new(edge(p, q, centroid)?);
        }
        // Left edges first, then right, then horizontal (a stable order).
        edges[..n].sort_by_key(|e| {
            if e.a > 0.0 {
                0
            } else if e.a < 0.0 {
                1
            } else {
                2
            }
        });
        let n_left = edges[..n].iter().filter(|e| e.a > 0.0).count();
        let n_right = edges[..n].iter().filter(|e| e.a < 0.0).count();
        Some(Setup { edges, n, n_left, n_right, depth, rows, cols, nearest, farthest })
    }

    /// The inclusive column span of row `j` within `[lo, hi]`, and the row's
    /// depth constant for [`Setup::depth_at`]. Exactly the centres for which
    /// every edge test passes.
    #[inline]
    pub fn span(&self, j: i32, lo: i32, hi: i32) -> Option<(i32, i32, f64)> {
        let y = j as f64 + 0.5;
        let (lo, hi) = (lo.max(self.cols.0), hi.min(self.cols.1));
        if lo > hi {
            return None;
        }
        let (left, rest) = self.edges[..self.n].split_at(self.n_left);
        let (right, flat) = rest.split_at(self.n_right);
        for e in flat {
            if !e.inside(0.0, e.b * y + e.c) {
                return None;
            }
        }
        // The tightest roots in closed form. Far from a pixel centre they
        // decide alone (rounding cannot move a root by 1e-4 px, nor flip the
        // per-pixel test there); close to one, the bound is settled against
        // the exact test of every edge, so the span is precisely the centres
        // inside.
        let root = |e: &Edge| -(e.b * y + e.c) * e.inv_a;
        let lo_root = left.iter().map(root).fold(f64::NEG_INFINITY, f64::max);
        let hi_root = right.iter().map(root).fold(f64::INFINITY, f64::min);
        let px = |i: i32| i as f64 + 0.5;
        let all = |edges: &[Edge], i: i32| edges.iter().all(|e| e.inside(px(i), e.b * y + e.c));
        let clamp = |r: f64| r.clamp(lo as f64 - 2.0, hi as f64 + 2.0) - 0.5;
        let near_centre = |x: f64, cell: i32| {
            let frac = x - cell as f64;
            frac <= ROOT_MARGIN || frac >= 1.0 - ROOT_MARGIN
        };
        // First centre at or right of the left bound.
        let x = clamp(lo_root);
        let cell = x.floor_fast();
        let mut first = (cell + 1).clamp(lo, hi + 1);
        if near_centre(x, cell) {
            while first > lo && all(left, first - 1) {
                first -= 1;
            }
            while first <= hi && !all(left, first) {
                first += 1;
            }
        }
        // Last centre left of the right bound.
        let x = clamp(hi_root);
        let cell = x.floor_fast();
        let mut last = cell.clamp(lo - 1, hi);
        if near_centre(x, cell) {
            while last < hi && all(right, last + 1) {
                last += 1;
            }
            while last >= lo && !all(right, last) {
                last -= 1;
            }
        }
        (first <= last).then(|| (first, last, self.depth[1] * y + self.depth[2]))
    }

    /// Inverse depth at column `i` of a row whose constant is `row_k`.
    #[inline]
    pub fn depth_at(&self, i: i32, row_k: f64) -> f64 {
        self.depth[0] * (i as f64 + 0.5) + row_k
    }

    /// Whether the centre of pixel `(i, j)` is inside (the per-pixel test
    /// that [`Setup::span`] computes in closed form).
    #[cfg(test)]
    pub fn covers(&self, i: i32, j: i32) -> bool {
        let (x, y) = (i as f64 + 0.5, j as f64 + 0.5);
        self.edges[..self.n].iter().all(|e| e.inside(x, e.b * y + e.c))
    }
}

/// The rows and columns of the pixel centres within the screen box
/// `min`..`max` on a `width` x `height` image, `None` when it holds none
/// (then no polygon inside the box covers a pixel).
#[inline]
pub(crate) fn centre_bounds(min: DVec2, max: DVec2, width: u32, height: u32) -> Option<((i32, i32), (i32, i32))> {
    // Clamped into the i32 range first (an off-image bound stays off it),
    // then rounded without the library call: ceil(x) = -floor(-x).
    let lo = |v: f64, n: u32| -(-(v - 0.5).clamp(-2.0, n as f64 + 1.0)).floor_fast();
    let hi = |v: f64, n: u32| (v - 0.5).clamp(-2.0, n as f64 + 1.0).floor_fast().min(n as i32);
    let rows = (lo(min.y, height), hi(max.y, height));
    let cols = (lo(min.x, width), hi(max.x, width));
    let rows = (rows.0.max(0), rows.1.min(height as i32 - 1));
    let cols = (cols.0.max(0), cols.1.min(width as i32 - 1));
    (rows.0 <= rows.1 && cols.0 <= cols.1).then_some((rows, cols))
}

/// The point where the segment `p`–`q` meets the plane `z = plane`; the
/// endpoints are taken in a canonical order so that both triangles sharing an
/// edge compute the same point.
fn cut(p: DVec3, q: DVec3, plane: f64) -> DVec3 {
    let (p, q) = if (p.x, p.y, p.z) <= (q.x, q.y, q.z) { (p, q) } else { (q, p) };
    let t = (plane - p.z) / (q.z - p.z);
    let mut r = p + (q - p) * t;
    r.z = plane;
    r
}

/// Clips a camera-space polygon to `z >= plane` (`keep_above`) or `z <= plane`.
fn clip(poly: &[DVec3], plane: f64, keep_above: bool, out: &mut Vec<DVec3>) {
    out.clear();
    let keep = |p: &DVec3| if keep_above { p.z >= plane } else { p.z <= plane };
    for (k, &p) in poly.iter().enumerate() {
        let q = poly[(k + 1) % poly.len()];
        match (keep(&p), keep(&q)) {
            (true, true) => out.push(q),
            (true, false) => out.push(cut(p, q, plane)),
            (false, true) => {
                out.push(cut(p, q, plane));
                out.push(q);
            }
            (false, false) => {}
        }
    }
}

/// Clips a camera-space convex planar polygon to the view's depth range,
/// projects it and calls `emit` with its setup (if any pixel may be covered).
/// Polygons of more than 4 vertices are not expected (box quads, triangles).
pub(crate) fn setup_camera_polygon(view: &View, poly: &[DVec3], mut emit: impl FnMut(Setup)) {
    let (near, far) = (view.near, view.far);
    if poly.iter().all(|p| p.z < near) || poly.iter().all(|p| p.z > far) {
        return;
    }
    // The plane n . p = d in camera space gives 1/z at image point (u, v):
    // (n . ((u - cx) / f, (v - cy) / f, 1)) / d.
    let n = (poly[1] - poly[0]).cross(poly[2] - poly[0]);
    let d = n.dot(poly[0]);
    if d == 0.0 || !d.is_finite() {
        return; // seen edge-on
    }
    let (f, cx, cy) = (view.focal, view.principal.x, view.principal.y);
    let a = n.x / (f * d);
    let b = n.y / (f * d);
    let c = (n.z - n.x * cx / f - n.y * cy / f) / d;
    let mut screen = [DVec2::ZERO; MAX_EDGES];
    let mut emit_clipped = |pts: &[DVec3]| {
        let k = pts.len();
        if !(3..=MAX_EDGES).contains(&k) {
            return;
        }
        let (mut farthest, mut nearest) = (f64::INFINITY, 0.0f64);
        for (s, p) in screen.iter_mut().zip(pts) {
            *s = view.project(*p);
            nearest = nearest.max(1.0 / p.z);
            farthest = farthest.min(1.0 / p.z);
        }
        if let Some(setup) = Setup::new(&screen[..k], [a, b, c], (farthest, nearest), view.width, view.height) {
            emit(setup);
        }
    };
    if poly.iter().all(|p| p.z >= near && p.z <= far) {
        emit_clipped(poly);
        return;
    }
    let mut clipped_near = Vec::with_capacity(MAX_EDGES);
    let mut clipped = Vec::with_capacity(MAX_EDGES);
    clip(poly, near, true, &mut clipped_near);
    clip(&clipped_near, far, false, &mut clipped);
    emit_clipped(&clipped);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn spans_equal_the_per_pixel_test() {
        let mut seed = 7;
        let (w, h) = (64, 48);
        for n in 0..3000 {
            // Mix random and grid-aligned vertices to hit the tie cases.
            let mut v = || {
                let x = lcg(&mut seed) * 80.0 - 8.0;
                let y = lcg(&mut seed) * 60.0 - 6.0;
                if n % 3 == 0 { DVec2::new((x * 2.0).round() / 2.0, (y * 2.0).round() / 2.0) } else { DVec2::new(x, y) }
            };
            let s = [v(), v(), v()];
            let Some(setup) = Setup::new(&s, [0.0, 0.0, 1.0], (1.0, 1.0), w, h) else { continue };
            for j in -2..h as i32 + 2 {
                let span = if (0..h as i32).contains(&j) { setup.span(j, 0, w as i32 - 1) } else { None };
                for i in 0..w as i32 {
                    let by_span = span.is_some_and(|(a, b, _)| (a..=b).contains(&i));
                    let by_pixel = (0..h as i32).contains(&j) && setup.covers(i, j);
                    assert_eq!(by_span, by_pixel, "triangle {s:?} pixel ({i}, {j})");
                }
            }
        }
    }

    #[test]
    fn shared_edges_count_once() {
        // A square split along its diagonal, with centres exactly on the diagonal.
        let (a, b, c, d) = (DVec2::new(2.0, 2.0), DVec2::new(10.0, 2.0), DVec2::new(10.0, 10.0), DVec2::new(2.0, 10.0));
        let t1 = Setup::new(&[a, b, c], [0.0, 0.0, 1.0], (1.0, 1.0), 16, 16).unwrap();
        let t2 = Setup::new(&[a, c, d], [0.0, 0.0, 1.0], (1.0, 1.0), 16, 16).unwrap();
        let mut total = 0;
        for j in 0..16 {
            for i in 0..16 {
                let n = t1.covers(i, j) as u32 + t2.covers(i, j) as u32;
                assert!(n <= 1, "pixel ({i}, {j}) counted twice");
                total += n;
            }
        }
        assert_eq!(total, 64, "an 8 x 8 square covers 64 centres");
    }

    #[test]
    fn depth_plane_is_inverse_depth() {
        use crate::world::{Camera, DronePose};
        let view = View::new(&Camera::new(100.0, 200, 100, 0.0), &DronePose::new(0.0, 0.0, 10.0, 0.0), 1.0, 0.1, 100.0);
        // A tilted quad below the camera, in camera coordinates.
        let quad = [
            DVec3::new(-1.0, -1.0, 4.0),
            DVec3::new(1.0, -1.0, 5.0),
            DVec3::new(1.0, 1.0, 5.0),
            DVec3::new(-1.0, 1.0, 4.0),
        ];
        let mut setups = Vec::new();
        setup_camera_polygon(&view, &quad, |s| setups.push(s));
        assert_eq!(setups.len(), 1);
        let s = setups[0];
        // At the projection of the point (0.5, 0, 4.75) the plane gives 1 / 4.75.
        let p = view.project(DVec3::new(0.5, 0.0, 4.75));
        let w = s.depth[0] * p.x + s.depth[1] * p.y + s.depth[2];
        assert!((w - 1.0 / 4.75).abs() < 1e-12, "{w}");
        assert!((s.nearest - 0.25).abs() < 1e-12);
        // A quad crossing the near plane is clipped, not dropped.
        let crossing = [
            DVec3::new(-1.0, -1.0, -1.0),
            DVec3::new(1.0, -1.0, -1.0),
            DVec3::new(1.0, 1.0, 3.0),
            DVec3::new(-1.0, 1.0, 3.0),
        ];
        let mut n = 0;
        setup_camera_polygon(&view, &crossing, |_| n += 1);
        assert_eq!(n, 1);
    }
}
