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

/// Most edges a primitive has: a quad clipped by the near and far planes
/// (each cut adds at most one).
const MAX_EDGES: usize = 6;

/// A convex polygon ready to rasterise: edge functions `a x + b y + c >= 0`
/// inside, an inverse-depth plane, and its pixel bounds.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Setup {
    /// Left edges (`a > 0`, bound the span from below), then right edges
    /// (`a < 0`), then horizontal ones.
    edges: [Edge; MAX_EDGES],
    n: u8,
    n_left: u8,
    n_right: u8,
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
}

impl Edge {
    #[inline]
    fn new([a, b, c]: [f64; 3]) -> Edge {
        Edge { a, b, c, inv_a: if a != 0.0 { 1.0 / a } else { 0.0 } }
    }

    #[inline]
    fn inside(&self, x: f64, k: f64) -> bool {
        let v = self.a * x + k;
        // The tie rule: a centre exactly on the edge is inside when the
        // function grows towards +x (or, horizontal, towards +y).
        v > 0.0 || (v == 0.0 && (self.a > 0.0 || (self.a == 0.0 && self.b > 0.0)))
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
#[inline]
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
        for &p in s {
            min = min.min(p);
            max = max.max(p);
        }
        // The pixel centres the bounds hold, before the edges are set up:
        // most triangles of a distant, finely meshed character hold none.
        let (rows, cols) = centre_bounds(min, max, width, height)?;
        Setup::within(s, depth, (farthest, nearest), (rows, cols))
    }

    /// [`Setup::new`] given the polygon's [`centre_bounds`], already known
    /// to hold a centre.
    fn within(
        s: &[DVec2],
        depth: [f64; 3],
        (farthest, nearest): (f64, f64),
        (rows, cols): ((i32, i32), (i32, i32)),
    ) -> Option<Setup> {
        let n = s.len();
        let mut centroid = DVec2::ZERO;
        for &p in s {
            if !p.is_finite() {
                return None;
            }
            centroid += p;
        }
        centroid /= n as f64;
        // Left edges first, then right, then horizontal, each in the
        // polygon's order: a stable partition by class, into place.
        let mut edges = [Edge::default(); MAX_EDGES];
        let mut class = [0u8; MAX_EDGES];
        let mut count = [0u8; 3];
        for k in 0..n {
            let (p, q) = (s[k], s[if k + 1 == n { 0 } else { k + 1 }]);
            if p == q {
                return None;
            }
            let e = Edge::new(edge(p, q, centroid)?);
            let c = if e.a > 0.0 {
                0
            } else if e.a < 0.0 {
                1
            } else {
                2
            };
            (edges[k], class[k]) = (e, c);
            count[c as usize] += 1;
        }
        let mut sorted = [Edge::default(); MAX_EDGES];
        let mut at = [0, count[0], count[0] + count[1]];
        for k in 0..n {
            let c = class[k] as usize;
            sorted[at[c] as usize] = edges[k];
            at[c] += 1;
        }
        let (n_left, n_right) = (count[0], count[1]);
        Some(Setup { edges: sorted, n: n as u8, n_left, n_right, depth, rows, cols, nearest, farthest })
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
        let (left, rest) = self.edges[..self.n as usize].split_at(self.n_left as usize);
        let (right, flat) = rest.split_at(self.n_right as usize);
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
        self.edges[..self.n as usize].iter().all(|e| e.inside(x, e.b * y + e.c))
    }
}

/// The rows and columns of the pixel centres within the screen box
/// `min`..`max` on a `width` x `height` image, `None` when it holds none
/// (then no polygon inside the box covers a pixel).
#[inline]
pub(crate) fn centre_bounds(min: DVec2, max: DVec2, width: u32, height: u32) -> Option<((i32, i32), (i32, i32))> {
    let [c0, _, r0, _] = CentreRange::of(min, width, height).0;
    let [_, c1, _, r1] = CentreRange::of(max, width, height).0;
    CentreRange([c0, c1, r0, r1]).clamped(width, height)
}

/// A screen point's first and last centre column and row `[c0, c1, r0, r1]`
/// before the image's bounds: the centres at or after it and at or before
/// it. Both are monotone in the point, so a polygon's bounds are the min
/// and max of its corners' (exactly [`centre_bounds`] of its box), and a
/// mesh's shared vertices need computing once.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CentreRange([i32; 4]);

impl CentreRange {
    #[inline]
    pub fn of(p: DVec2, width: u32, height: u32) -> CentreRange {
        // Clamped into the i32 range first (an off-image bound stays off
        // it; NaN, which no setup accepts, goes off it too), then rounded
        // once without the library call: the first centre is at the
        // ceiling, the floor unless on a centre, the last at the floor.
        let range = |v: f64, n: u32| {
            let x = (v - 0.5).max(-2.0).min(n as f64 + 1.0);
            let floor = x.floor_fast();
            (floor + (floor as f64 != x) as i32, floor.min(n as i32))
        };
        let ((c0, c1), (r0, r1)) = (range(p.x, width), range(p.y, height));
        CentreRange([c0, c1, r0, r1])
    }

    /// Holds every centre: a vertex that has no projection.
    pub const ALL: CentreRange = CentreRange([i32::MIN, i32::MAX, i32::MIN, i32::MAX]);

    /// The range of a triangle of three corners.
    #[inline]
    pub fn triangle([a, b, c]: [CentreRange; 3]) -> CentreRange {
        let (a, b, c) = (a.0, b.0, c.0);
        CentreRange([
            a[0].min(b[0]).min(c[0]),
            a[1].max(b[1]).max(c[1]),
            a[2].min(b[2]).min(c[2]),
            a[3].max(b[3]).max(c[3]),
        ])
    }

    /// Whether a centre of the image is in the range ([`CentreRange::clamped`]
    /// is `Some`), without a branch.
    #[inline]
    pub fn holds_centre(self, width: u32, height: u32) -> bool {
        let [c0, c1, r0, r1] = self.0;
        (c0.max(0) <= c1.min(width as i32 - 1)) & (r0.max(0) <= r1.min(height as i32 - 1))
    }

    /// The `(rows, cols)` on the image, `None` when no centre is there.
    #[inline]
    pub fn clamped(self, width: u32, height: u32) -> Option<((i32, i32), (i32, i32))> {
        let [c0, c1, r0, r1] = self.0;
        let rows = (r0.max(0), r1.min(height as i32 - 1));
        let cols = (c0.max(0), c1.min(width as i32 - 1));
        (rows.0 <= rows.1 && cols.0 <= cols.1).then_some((rows, cols))
    }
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
    let Some(depth) = depth_plane(view, poly) else { return };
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
        if let Some(setup) = Setup::new(&screen[..k], depth, (farthest, nearest), view.width, view.height) {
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

/// A camera-space vertex and, when within the depth range, its projection:
/// what [`setup_camera_polygon`] would compute from it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Projected {
    pub cam: DVec3,
    pub screen: DVec2,
    /// `1 / cam.z`.
    pub inv_z: f64,
    /// Whether `cam` is within the depth range (else `screen` and `inv_z`
    /// are unset, and a triangle with it needs clipping).
    pub in_range: bool,
}

impl Projected {
    /// The vertex and its centre range ([`CentreRange::ALL`] when it is
    /// outside the depth range).
    #[inline]
    pub fn new(view: &View, cam: DVec3) -> (Projected, CentreRange) {
        if !(cam.z >= view.near && cam.z <= view.far) {
            let unset = Projected { cam, screen: DVec2::ZERO, inv_z: 0.0, in_range: false };
            return (unset, CentreRange::ALL);
        }
        let screen = view.project(cam);
        let v = Projected { cam, screen, inv_z: 1.0 / cam.z, in_range: true };
        (v, CentreRange::of(screen, view.width, view.height))
    }
}

/// The setup of a triangle whose vertices are all within the depth range
/// (`in_range`), from their projections, given its centre bounds on the
/// image: the same setup, bit for bit, as [`setup_camera_polygon`] makes of
/// their `cam`.
#[inline]
pub(crate) fn setup_projected(view: &View, v: [&Projected; 3], bounds: ((i32, i32), (i32, i32))) -> Option<Setup> {
    let depth = depth_plane(view, &[v[0].cam, v[1].cam, v[2].cam])?;
    let (mut farthest, mut nearest) = (f64::INFINITY, 0.0f64);
    for p in v {
        nearest = nearest.max(p.inv_z);
        farthest = farthest.min(p.inv_z);
    }
    Setup::within(&[v[0].screen, v[1].screen, v[2].screen], depth, (farthest, nearest), bounds)
}

/// Most pixel centres a triangle's bounds may hold for [`small_triangle`]:
/// over nine in ten of the triangles of CesiumMan (4,672) that reach a
/// centre at 400 x 300 hold no more, and testing each is cheaper than a
/// setup.
pub(crate) const SMALL_CENTRES: i32 = 9;

/// The pixels a triangle of [`setup_projected`]'s kind covers, when its
/// `bounds` hold few centres, each with its inverse depth: exactly those its
/// setup's spans and `depth_at` would give (the same edge functions, tie
/// rule and plane), found without the setup. Emits `(column, row, w)`.
#[inline]
pub(crate) fn small_triangle(
    view: &View,
    v: [&Projected; 3],
    ((r0, r1), (c0, c1)): ((i32, i32), (i32, i32)),
    mut emit: impl FnMut(i32, i32, f64),
) {
    let s = [v[0].screen, v[1].screen, v[2].screen];
    if !s.iter().all(|p| p.is_finite()) {
        return;
    }
    let centroid = (s[0] + s[1] + s[2]) / 3.0;
    let mut edges = [[0.0; 3]; 3];
    for k in 0..3 {
        let (p, q) = (s[k], s[if k == 2 { 0 } else { k + 1 }]);
        if p == q {
            return;
        }
        let Some(e) = edge(p, q, centroid) else { return };
        edges[k] = e;
    }
    // `inside` reads only `a` and `b`: no reciprocal needed.
    let edges = edges.map(|[a, b, c]| Edge { a, b, c, inv_a: 0.0 });
    let mut depth = None;
    for j in r0..=r1 {
        let y = j as f64 + 0.5;
        let k = edges.map(|e| e.b * y + e.c);
        for i in c0..=c1 {
            let x = i as f64 + 0.5;
            if !(edges[0].inside(x, k[0]) && edges[1].inside(x, k[1]) && edges[2].inside(x, k[2])) {
                continue;
            }
            // Planes only for triangles that cover a centre; one seen
            // edge-on has no setup, so no pixel.
            let d = match depth {
                Some(d) => d,
                None => {
                    let Some(d) = depth_plane(view, &[v[0].cam, v[1].cam, v[2].cam]) else { return };
                    *depth.insert(d)
                }
            };
            emit(i, j, d[0] * x + (d[1] * y + d[2]));
        }
    }
}

/// The inverse-depth plane `w = a x + b y + c` of a camera-space polygon,
/// `None` when it is seen edge-on.
#[inline]
fn depth_plane(view: &View, poly: &[DVec3]) -> Option<[f64; 3]> {
    // The plane n . p = d in camera space gives 1/z at image point (u, v):
    // (n . ((u - cx) / f, (v - cy) / f, 1)) / d.
    let n = (poly[1] - poly[0]).cross(poly[2] - poly[0]);
    let d = n.dot(poly[0]);
    if d == 0.0 || !d.is_finite() {
        return None;
    }
    let (f, cx, cy) = (view.focal, view.principal.x, view.principal.y);
    let a = n.x / (f * d);
    let b = n.y / (f * d);
    let c = (n.z - n.x * cx / f - n.y * cy / f) / d;
    Some([a, b, c])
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
    fn small_triangles_cover_what_their_setups_do() {
        use crate::world::{Camera, DronePose};
        // A camera looking straight down from 10 m: camera-space points at
        // depth 5 to 9 m, small enough on a 64 x 48 image to hold a few
        // centres each, half of them on the centre grid to hit the ties.
        let view = View::new(&Camera::new(40.0, 64, 48, 0.0), &DronePose::new(0.0, 0.0, 10.0, 0.0), 1.0, 0.1, 100.0);
        let mut seed = 11;
        let (mut small, mut covered, mut tied) = (0, 0, 0);
        for n in 0..20000 {
            let (cx, cy) = (lcg(&mut seed) * 70.0 - 3.0, lcg(&mut seed) * 54.0 - 3.0);
            let mut corner = || {
                let (mut x, mut y) = (cx + lcg(&mut seed) * 4.0 - 2.0, cy + lcg(&mut seed) * 4.0 - 2.0);
                if n % 2 == 0 {
                    (x, y) = ((x * 2.0).round() / 2.0, (y * 2.0).round() / 2.0);
                }
                let z = 5.0 + lcg(&mut seed) * 4.0;
                // The camera point that projects to (x, y) at depth z.
                let cam =
                    DVec3::new((x - view.principal.x) * z / view.focal, (y - view.principal.y) * z / view.focal, z);
                Projected::new(&view, cam)
            };
            let (a, b, c) = (corner(), corner(), corner());
            let range = CentreRange::triangle([a.1, b.1, c.1]);
            let Some(bounds) = range.clamped(view.width, view.height) else { continue };
            let ((r0, r1), (c0, c1)) = bounds;
            if (r1 - r0 + 1) * (c1 - c0 + 1) > SMALL_CENTRES {
                continue;
            }
            small += 1;
            let v = [&a.0, &b.0, &c.0];
            let mut ours = Vec::new();
            small_triangle(&view, v, bounds, |i, j, w| ours.push((i, j, w.to_bits())));
            // The general path from the camera points: setup, spans, depths.
            let mut theirs = Vec::new();
            setup_camera_polygon(&view, &[a.0.cam, b.0.cam, c.0.cam], |st| {
                assert_eq!((st.rows, st.cols), bounds, "the corners' ranges give the setup's bounds");
                for j in st.rows.0..=st.rows.1 {
                    if let Some((lo, hi, k)) = st.span(j, 0, view.width as i32 - 1) {
                        theirs.extend((lo..=hi).map(|i| (i, j, st.depth_at(i, k).to_bits())));
                    }
                }
            });
            theirs.sort();
            ours.sort();
            assert_eq!(ours, theirs, "triangle {n}: {:?}", [a.0.screen, b.0.screen, c.0.screen]);
            covered += !ours.is_empty() as usize;
            tied += (n % 2 == 0 && !ours.is_empty()) as usize;
        }
        assert!(small > 5000 && covered > 2000 && tied > 1000, "{small} small, {covered} covering, {tied} on the grid");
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
