//! The two renderers: the full-frame reference and the fast footprint path.
//! Both draw through [`super::raster`] and resolve visibility with the same
//! depth keys, so they agree pixel for pixel.
//!
//! Occluders are the height map's boxes and the set meshes' triangles. Set
//! triangles are two-sided (DCC meshes are open or mixed in winding), so
//! neither renderer culls their back faces, and a camera inside a closed
//! mesh sees its inner faces like any other occluder: unlike a height-map
//! box, a mesh needs no inside test.

use glam::{DVec2, DVec3};

use super::bvh::Plane;
use super::camera::View;
use super::raster::{
    CentreRange, Projected, SMALL_CENTRES, Setup, setup_camera_polygon, setup_projected, small_triangle,
};
use super::scene::{ActorBounds, Cell, Scene, cell_quads, faces_eye};
use crate::world::CellGrid;

/// Owner code of a pixel nothing covers.
pub const BACKGROUND: u32 = u32::MAX;
/// Owner code of a pixel where an occluder (a height-map box or a set-mesh
/// triangle) is nearest.
pub const OCCLUDER: u32 = u32::MAX - 1;

/// A pixel's visibility key: inverse depth (as f32: positive floats order
/// like their bit patterns) in the high half, the tie-break rank in the low
/// half. The surface with the largest key is the one seen, so occluders win
/// ties (rank `u32::MAX`), then lower face ids; background is 0.
#[inline]
fn key(w: f64, rank: u32) -> u64 {
    ((w as f32).to_bits() as u64) << 32 | rank as u64
}

#[inline]
fn face_rank(face: u32) -> u32 {
    u32::MAX - 1 - face
}

const OCCLUDER_RANK: u32 = u32::MAX;

/// The owner code of a key.
#[inline]
fn owner_of(key: u64) -> u32 {
    match key as u32 {
        0 => BACKGROUND,
        OCCLUDER_RANK => OCCLUDER,
        rank => u32::MAX - 1 - rank,
    }
}

/// Draws `s` over rows `rows` and, per row, columns `cols(r)`, into `buf`
/// (row `r` starting at `r * stride - c0`), keeping the larger key.
#[inline]
fn draw(
    s: &Setup,
    rank: u32,
    buf: &mut [u64],
    stride: usize,
    (r0, c0): (i32, i32),
    rows: (i32, i32),
    cols: impl Fn(i32) -> (i32, i32),
) {
    for j in rows.0.max(s.rows.0)..=rows.1.min(s.rows.1) {
        let (lo, hi) = cols(j);
        let Some((lo, hi, k)) = s.span(j, lo, hi) else { continue };
        let row = (j - r0) as usize * stride;
        let line = &mut buf[row + (lo - c0) as usize..=row + (hi - c0) as usize];
        for (px, i) in line.iter_mut().zip(lo..) {
            *px = (*px).max(key(s.depth_at(i, k), rank));
        }
    }
}

/// Draws an occluder polygon over an actor's row extents, skipping rows where
/// the polygon is behind every actor pixel (depth is affine along a row, so
/// its nearest point over a span is an end of it). Afterwards each extent is
/// shrunk past its ends' hidden pixels, so that later (farther) occluders
/// skip what is already hidden. Returns how many extents it emptied, so
/// that a caller can stop once the actor is wholly hidden.
#[inline]
fn draw_occluder(
    s: &Setup,
    buf: &mut [u64],
    stride: usize,
    (r0, c0): (i32, i32),
    er0: i32,
    extents: &mut [Extent],
) -> usize {
    let first = s.rows.0.max(er0);
    let last = s.rows.1.min(er0 + extents.len() as i32 - 1);
    let mut emptied = 0;
    for j in first..=last {
        let e = extents[(j - er0) as usize];
        if e.lo > e.hi || behind(s.nearest, e.farthest) {
            continue;
        }
        let Some((lo, hi, k)) = s.span(j, e.lo, e.hi) else { continue };
        if behind(s.depth_at(lo, k).max(s.depth_at(hi, k)), e.farthest) {
            continue;
        }
        let row = (j - r0) as usize * stride;
        let line = &mut buf[row + (lo - c0) as usize..=row + (hi - c0) as usize];
        for (px, i) in line.iter_mut().zip(lo..) {
            *px = (*px).max(key(s.depth_at(i, k), OCCLUDER_RANK));
        }
        let e = &mut extents[(j - er0) as usize];
        let shows_actor = |i: i32| {
            let rank = buf[row + (i - c0) as usize] as u32;
            rank != 0 && rank != OCCLUDER_RANK
        };
        while e.lo <= e.hi && !shows_actor(e.lo) {
            e.lo += 1;
        }
        while e.hi >= e.lo && !shows_actor(e.hi) {
            e.hi -= 1;
        }
        emptied += (e.lo > e.hi) as usize;
    }
    emptied
}

fn to_camera<const N: usize>(view: &View, v: &[DVec3; N]) -> [DVec3; N] {
    v.map(|p| view.to_camera(p))
}

/// Renders the whole frame: every occluding cell's camera-facing faces,
/// every set triangle (both sides) and every camera-facing actor triangle
/// into a full z-buffer. Returns the owner of each pixel, row-major.
pub(crate) fn reference(scene: &Scene, view: &View, t: usize) -> Vec<u32> {
    let (w, h) = (view.width as usize, view.height as usize);
    if scene.eye_inside_occluder(view.eye) {
        // A camera inside a box sees its inside faces, which culling drops.
        return vec![OCCLUDER; w * h];
    }
    let mut buf = vec![0u64; w * h];
    let all_rows = (0, h as i32 - 1);
    let all_cols = |_| (0, w as i32 - 1);
    for c in &scene.cells {
        cell_quads(c, view.eye, view.near, |quad| {
            setup_camera_polygon(view, &to_camera(view, &quad), |s| {
                draw(&s, OCCLUDER_RANK, &mut buf, w, (0, 0), all_rows, all_cols)
            })
        });
    }
    for tri in &scene.set_tris {
        setup_camera_polygon(view, &to_camera(view, tri), |s| {
            draw(&s, OCCLUDER_RANK, &mut buf, w, (0, 0), all_rows, all_cols)
        });
    }
    for tri in &scene.steps[t].tris {
        if faces_eye(&tri.v, view.eye) {
            setup_camera_polygon(view, &to_camera(view, &tri.v), |s| {
                draw(&s, face_rank(tri.face), &mut buf, w, (0, 0), all_rows, all_cols)
            });
        }
    }
    buf.into_iter().map(owner_of).collect()
}

/// Reusable buffers of the fast renderer (one per thread).
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    setups: Vec<(Setup, u32)>,
    /// An indexed actor's vertices in the camera, and on the image when
    /// inside the depth range.
    cam: Vec<Projected>,
    ranges: Vec<CentreRange>,
    /// The indexed actor's triangles that hold a pixel centre.
    live: Vec<u32>,
    actors: Vec<Footprint>,
    pixels: Vec<Pixel>,
    buf: Vec<u64>,
    extents: Vec<Extent>,
    rows: Vec<Extent>,
    cells: Vec<(f64, usize)>,
    stamp: Vec<u32>,
    generation: u32,
}

/// One row of an actor's footprint: its columns and the inverse depth of
/// its farthest pixel there.
#[derive(Debug, Clone, Copy)]
struct Extent {
    lo: i32,
    hi: i32,
    farthest: f64,
}

const EMPTY: Extent = Extent { lo: i32::MAX, hi: i32::MIN, farthest: f64::INFINITY };

/// Where one visible actor lands on the image.
#[derive(Debug, Clone, Copy)]
struct Footprint {
    actor: usize,
    /// Its setups: `setups[start..end]`.
    start: usize,
    end: usize,
    /// Inclusive bounds.
    rows: (i32, i32),
    cols: (i32, i32),
    /// Inverse depth of its farthest drawn point.
    farthest: f64,
    /// Its per-row column extents: `extents[ext..ext + rows]`.
    ext: usize,
    /// Its small triangles' pixels: `pixels[pixels_start..pixels_end]`.
    pixels_start: usize,
    pixels_end: usize,
}

impl Footprint {
    /// Grows the bounds over a drawn primitive's.
    #[inline]
    fn take(&mut self, rows: (i32, i32), cols: (i32, i32), farthest: f64) {
        self.farthest = self.farthest.min(farthest);
        self.rows = (self.rows.0.min(rows.0), self.rows.1.max(rows.1));
        self.cols = (self.cols.0.min(cols.0), self.cols.1.max(cols.1));
    }
}

/// A covered pixel of a small actor triangle ([`small_triangle`]): its
/// column, row, inverse depth and face.
#[derive(Debug, Clone, Copy)]
struct Pixel {
    i: i32,
    j: i32,
    w: f64,
    face: u32,
}

/// Slack for the conservative culling tests, metres: far above rounding
/// error, far below anything that changes which cells can occlude.
const CULL_SLACK: f64 = 1e-6;

/// Relative slack of depth culling: keys hold inverse depth as f32, so two
/// depths closer than its precision (about 1.2e-7) may tie, and a tie goes
/// to the occluder. Culling only what is farther by more than this keeps the
/// fast path exactly equal to the reference.
const DEPTH_SLACK: f64 = 1e-6;

/// Whether something whose nearest inverse depth is `nearest` is certainly
/// behind a surface at inverse depth `farthest`.
#[inline]
fn behind(nearest: f64, farthest: f64) -> bool {
    nearest * (1.0 + DEPTH_SLACK) < farthest
}

/// Whether a sphere (camera coordinates) can reach into the view frustum.
fn sphere_in_frustum(view: &View, c: DVec3, r: f64) -> bool {
    if c.z + r < view.near || c.z - r > view.far {
        return false;
    }
    let (f, cx, cy) = (view.focal, view.principal.x, view.principal.y);
    let (w, h) = (view.width as f64, view.height as f64);
    // Inward normals of the four side planes through the eye.
    let planes =
        [DVec3::new(f, 0.0, cx), DVec3::new(-f, 0.0, w - cx), DVec3::new(0.0, f, cy), DVec3::new(0.0, -f, h - cy)];
    planes.iter().all(|n| n.dot(c) >= -r * n.length())
}

/// Counts the pixels of every face at step `t`, drawing only inside the
/// actors' projected footprints and, per actor, only the cells that can
/// stand in front of it. `counts` (one per global face) is overwritten.
pub(crate) fn fast(scene: &Scene, view: &View, t: usize, scratch: &mut Scratch, counts: &mut [u32]) {
    counts.fill(0);
    if scene.eye_inside_occluder(view.eye) {
        return;
    }
    let step = &scene.steps[t];
    let s = scratch;
    s.setups.clear();
    s.pixels.clear();
    s.actors.clear();
    let mut ext = 0;
    for (a, bounds) in step.actors.iter().enumerate() {
        let half = 0.5 * (bounds.top - bounds.bottom);
        let centre = view.to_camera(bounds.center.extend(bounds.bottom + half));
        if !sphere_in_frustum(view, centre, bounds.radius.hypot(half) + CULL_SLACK) {
            continue;
        }
        let start = s.setups.len();
        let mut fp = Footprint {
            actor: a,
            start,
            end: start,
            rows: (i32::MAX, i32::MIN),
            cols: (i32::MAX, i32::MIN),
            farthest: f64::INFINITY,
            ext,
            pixels_start: s.pixels.len(),
            pixels_end: s.pixels.len(),
        };
        // An indexed actor's vertices go into the camera once each, and
        // onto the image when inside the depth range. A triangle of three
        // such vertices is set up from them (as it would be from its camera
        // coordinates), and passed over when its image box holds no pixel
        // centre (its setup would find the same: nothing to draw), which
        // is most of a distant, finely meshed character's, before its
        // facing is tested.
        let (v0, v1) = bounds.verts;
        s.cam.clear();
        s.ranges.clear();
        for &p in &step.verts[v0..v1] {
            let (v, range) = Projected::new(view, view.to_camera(p));
            s.cam.push(v);
            s.ranges.push(range);
        }
        let setups = &mut s.setups;
        let mut add = |fp: &mut Footprint, st: Setup, face: u32| {
            fp.take(st.rows, st.cols, st.farthest);
            setups.push((st, face));
        };
        let tris = &step.tris[bounds.start..bounds.end];
        if v1 == v0 {
            for tri in tris {
                if faces_eye(&tri.v, view.eye) {
                    setup_camera_polygon(view, &to_camera(view, &tri.v), |st| add(&mut fp, st, tri.face));
                }
            }
        }
        // First, without a branch to mispredict, the triangles whose image
        // box holds a pixel centre (a vertex outside the depth range holds
        // every centre): well under half of a distant character's.
        let idx: &[[u32; 3]] = if v1 > v0 { &step.idx[bounds.start..bounds.end] } else { &[] };
        s.live.resize(idx.len(), 0);
        let mut live = 0;
        for (k, tri) in idx.iter().enumerate() {
            let range = CentreRange::triangle(tri.map(|i| s.ranges[i as usize - v0]));
            s.live[live] = k as u32;
            live += range.holds_centre(view.width, view.height) as usize;
        }
        for &k in &s.live[..live] {
            let (tri, k) = (&tris[k as usize], k as usize);
            if !faces_eye(&tri.v, view.eye) {
                continue;
            }
            let ix = idx[k].map(|i| i as usize - v0);
            let range = CentreRange::triangle(ix.map(|i| s.ranges[i]));
            let on_image = range.clamped(view.width, view.height).expect("a live triangle holds a centre");
            let v = ix.map(|i| &s.cam[i]);
            if !v.iter().all(|v| v.in_range) {
                setup_camera_polygon(view, &v.map(|v| v.cam), |st| add(&mut fp, st, tri.face));
                continue;
            }
            let ((top, bottom), (left, right)) = on_image;
            if (bottom - top + 1) * (right - left + 1) > SMALL_CENTRES {
                if let Some(st) = setup_projected(view, v, on_image) {
                    add(&mut fp, st, tri.face);
                }
                continue;
            }
            // A triangle of few centres goes in as its pixels, with the
            // farthest point its setup would have.
            let farthest = v.iter().fold(f64::INFINITY, |f, v| f.min(v.inv_z));
            small_triangle(view, v, on_image, |i, j, w| {
                fp.take((j, j), (i, i), farthest);
                s.pixels.push(Pixel { i, j, w, face: tri.face });
            });
        }
        fp.pixels_end = s.pixels.len();
        fp.end = s.setups.len();
        if fp.end > start || fp.pixels_end > fp.pixels_start {
            ext += (fp.rows.1 - fp.rows.0 + 1) as usize;
            s.actors.push(fp);
        }
    }
    if s.actors.is_empty() {
        return;
    }
    let r0 = s.actors.iter().map(|f| f.rows.0).min().expect("non-empty");
    let r1 = s.actors.iter().map(|f| f.rows.1).max().expect("non-empty");
    let c0 = s.actors.iter().map(|f| f.cols.0).min().expect("non-empty");
    let c1 = s.actors.iter().map(|f| f.cols.1).max().expect("non-empty");
    let bw = (c1 - c0 + 1) as usize;
    s.buf.clear();
    s.buf.resize(bw * (r1 - r0 + 1) as usize, 0);
    s.extents.clear();
    s.extents.resize(ext, EMPTY);

    // Actors into the footprint buffer, recording each actor's row extents.
    for fp in &s.actors {
        for (st, face) in &s.setups[fp.start..fp.end] {
            let rank = face_rank(*face);
            for j in st.rows.0..=st.rows.1 {
                let Some((lo, hi, k)) = st.span(j, c0, c1) else { continue };
                let e = &mut s.extents[fp.ext + (j - fp.rows.0) as usize];
                // Depth is affine along the row: the far end is an end.
                let far = st.depth_at(lo, k).min(st.depth_at(hi, k));
                *e = Extent { lo: e.lo.min(lo), hi: e.hi.max(hi), farthest: e.farthest.min(far) };
                let row = (j - r0) as usize * bw;
                let line = &mut s.buf[row + (lo - c0) as usize..=row + (hi - c0) as usize];
                for (px, i) in line.iter_mut().zip(lo..) {
                    *px = (*px).max(key(st.depth_at(i, k), rank));
                }
            }
        }
        for p in &s.pixels[fp.pixels_start..fp.pixels_end] {
            let e = &mut s.extents[fp.ext + (p.j - fp.rows.0) as usize];
            *e = Extent { lo: e.lo.min(p.i), hi: e.hi.max(p.i), farthest: e.farthest.min(p.w) };
            let px = &mut s.buf[(p.j - r0) as usize * bw + (p.i - c0) as usize];
            *px = (*px).max(key(p.w, face_rank(p.face)));
        }
    }

    // Occluders, actor by actor: only cells between the eye and the actor,
    // tall enough to reach a line of sight to it, nearer than its farthest
    // point and overlapping its footprint; drawn only over its row extents.
    // A cell drawn for two actors writes the same keys twice: harmless.
    for n in 0..s.actors.len() {
        let fp = s.actors[n];
        if scene.cells.is_empty() {
            s.cells.clear(); // a mesh-only set: no cell to look for
        } else {
            collect_cells(scene, view, &step.actors[fp.actor], s);
        }
        let extents = &mut s.extents[fp.ext..fp.ext + (fp.rows.1 - fp.rows.0 + 1) as usize];
        for &(_, idx) in &s.cells {
            let cell = scene.grid[idx].as_ref().expect("collected cells occlude");
            if !cell_may_cover(view, cell, fp.rows.0, &*extents) {
                continue;
            }
            cell_quads(cell, view.eye, view.near, |quad| {
                setup_camera_polygon(view, &to_camera(view, &quad), |st| {
                    if behind(st.nearest, fp.farthest) || st.cols.1 < fp.cols.0 || st.cols.0 > fp.cols.1 {
                        return;
                    }
                    draw_occluder(&st, &mut s.buf, bw, (r0, c0), fp.rows.0, extents);
                })
            });
        }
        if !scene.set_bvh.is_empty() {
            let buf = (&mut s.buf[..], bw, (r0, c0));
            draw_set_triangles(scene, view, &fp, extents, buf);
        }
    }

    // Count within the union of the actors' (shrunk) row extents: outside
    // them every pixel is background or hidden.
    s.rows.clear();
    s.rows.resize((r1 - r0 + 1) as usize, EMPTY);
    for fp in &s.actors {
        for (n, e) in s.extents[fp.ext..fp.ext + (fp.rows.1 - fp.rows.0 + 1) as usize].iter().enumerate() {
            let u = &mut s.rows[(fp.rows.0 - r0) as usize + n];
            (u.lo, u.hi) = (u.lo.min(e.lo), u.hi.max(e.hi));
        }
    }
    for (r, u) in s.rows.iter().enumerate() {
        if u.lo > u.hi {
            continue;
        }
        let row = r * bw;
        for &k in &s.buf[row + (u.lo - c0) as usize..=row + (u.hi - c0) as usize] {
            let rank = k as u32;
            if rank != 0 && rank != OCCLUDER_RANK {
                counts[(u32::MAX - 1 - rank) as usize] += 1;
            }
        }
    }
}

/// Draws the set triangles that may hide an actor's remaining (not yet
/// hidden) pixels over its row extents, stopping once none is left. The candidates come from the tree: those meeting the pyramid
/// from the eye through the remaining pixels' rectangle (one pixel of
/// slack), cut at the near plane and at the depth of their farthest pixel.
/// Every triangle that can cover one of those pixels centres, nearer or tied,
/// meets that pyramid, so skipping the others changes no count.
fn draw_set_triangles(
    scene: &Scene,
    view: &View,
    fp: &Footprint,
    extents: &mut [Extent],
    (buf, bw, origin): (&mut [u64], usize, (i32, i32)),
) {
    let (mut live, mut cols, mut rows) = (0usize, (i32::MAX, i32::MIN), (i32::MAX, i32::MIN));
    let mut farthest = f64::INFINITY;
    for (n, e) in extents.iter().enumerate() {
        if e.lo <= e.hi {
            live += 1;
            cols = (cols.0.min(e.lo), cols.1.max(e.hi));
            let j = fp.rows.0 + n as i32;
            rows = (rows.0.min(j), rows.1.max(j));
            farthest = farthest.min(e.farthest);
        }
    }
    if live == 0 {
        return;
    }
    let (f, cx, cy) = (view.focal, view.principal.x, view.principal.y);
    let (x0, x1) = (cols.0 as f64 - 0.5, cols.1 as f64 + 1.5);
    let (y0, y1) = (rows.0 as f64 - 0.5, rows.1 as f64 + 1.5);
    let (r, d, a) = (view.right, view.down, view.forward);
    let through_eye = |n: DVec3| {
        let n = n.normalize();
        Plane { n, d: n.dot(view.eye) - CULL_SLACK }
    };
    let depth0 = a.dot(view.eye);
    let far = farthest.recip() * (1.0 + 4.0 * DEPTH_SLACK) + CULL_SLACK;
    let planes = [
        Plane { n: a, d: depth0 + view.near - CULL_SLACK },
        Plane { n: -a, d: -(depth0 + far) },
        // Image x >= x0, x <= x1, y >= y0, y <= y1 as half-spaces through the eye.
        through_eye(r * f + a * (cx - x0)),
        through_eye(-r * f + a * (x1 - cx)),
        through_eye(d * f + a * (cy - y0)),
        through_eye(-d * f + a * (y1 - cy)),
    ];
    // In the tree's order: the counts do not depend on it.
    scene.set_bvh.visit(&scene.set_tris, &planes, |k| {
        setup_camera_polygon(view, &to_camera(view, &scene.set_tris[k as usize]), |st| {
            if behind(st.nearest, farthest) || st.cols.1 < cols.0 || st.cols.0 > cols.1 {
                return;
            }
            live -= draw_occluder(&st, buf, bw, origin, fp.rows.0, extents);
        });
        live > 0
    });
}

/// The cells that may stand between the eye and an actor, nearest first,
/// into `s.cells`.
fn collect_cells(scene: &Scene, view: &View, b: &ActorBounds, s: &mut Scratch) {
    s.cells.clear();
    if s.stamp.len() != scene.grid.len() {
        s.stamp = vec![0; scene.grid.len()];
        s.generation = 0;
    }
    s.generation = s.generation.wrapping_add(1);
    if s.generation == 0 {
        s.stamp.fill(0);
        s.generation = 1;
    }
    let eye = view.eye;
    let eye2 = DVec2::new(eye.x, eye.y);
    let g = scene.cell_size;
    let half_diag = g * std::f64::consts::FRAC_1_SQRT_2;
    let reach = b.radius + half_diag + CULL_SLACK;
    let lo = eye2.min(b.center) - DVec2::splat(b.radius + CULL_SLACK);
    let hi = eye2.max(b.center) + DVec2::splat(b.radius + CULL_SLACK);
    let cells = CellGrid { origin: scene.origin, cell_size: g, nx: scene.nx, ny: scene.ny };
    let ((i0, j0), (i1, j1)) = (cells.cell_clamped(lo.x, lo.y), cells.cell_clamped(hi.x, hi.y));
    let l_min = ((b.center - eye2).length() - b.radius).max(0.0);
    for i in i0..=i1 {
        for j in j0..=j1 {
            let idx = i * scene.ny + j;
            let Some(cell) = &scene.grid[idx] else { continue };
            if s.stamp[idx] == s.generation {
                continue;
            }
            let centre = (cell.lo + cell.hi) * 0.5;
            if point_segment_distance(centre, eye2, b.center) > reach {
                continue;
            }
            if l_min > 0.0 {
                // A sight line from the eye to a point of the actor (at or
                // above its bottom) is, at horizontal distance d, at height
                // >= eye.z - (d / l_min) max(0, eye.z - bottom): lower cells
                // cannot reach it.
                let d_far = [cell.lo, cell.hi, DVec2::new(cell.lo.x, cell.hi.y), DVec2::new(cell.hi.x, cell.lo.y)]
                    .iter()
                    .map(|c| (*c - eye2).length())
                    .fold(0.0, f64::max);
                if cell.h < eye.z - d_far / l_min * (eye.z - b.bottom).max(0.0) - CULL_SLACK {
                    continue;
                }
            }
            s.stamp[idx] = s.generation;
            s.cells.push(((centre - eye2).length_squared(), idx));
        }
    }
    // Nearest first, in a fixed order.
    s.cells.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
}

/// Whether a cell's box can hide any pixel of an actor whose footprint rows
/// start at `r0` with `extents`: some row where the box's projection meets
/// the actor's columns and the box's nearest point is nearer than the
/// actor's farthest pixel there (conservative: `true` when unsure).
fn cell_may_cover(view: &View, c: &Cell, r0: i32, extents: &[Extent]) -> bool {
    let mut min = DVec2::splat(f64::INFINITY);
    let mut max = DVec2::splat(f64::NEG_INFINITY);
    let mut nearest_z = f64::INFINITY;
    for (x, y) in [(c.lo.x, c.lo.y), (c.hi.x, c.lo.y), (c.lo.x, c.hi.y), (c.hi.x, c.hi.y)] {
        for z in [0.0, c.h] {
            let p = view.to_camera(DVec3::new(x, y, z));
            if p.z <= view.near {
                return true; // crosses the near plane: no bounds from projection
            }
            nearest_z = nearest_z.min(p.z);
            let q = view.project(p);
            min = min.min(q);
            max = max.max(q);
        }
    }
    let nearest = 1.0 / nearest_z;
    // Rows whose centre lies within the projection (one pixel of slack).
    let first = ((min.y - 1.5).floor() as i64).max(r0 as i64);
    let last = ((max.y + 0.5).ceil() as i64).min(r0 as i64 + extents.len() as i64 - 1);
    (first..=last).any(|j| {
        let e = extents[(j - r0 as i64) as usize];
        e.lo <= e.hi && !behind(nearest, e.farthest) && max.x + 1.0 >= e.lo as f64 && min.x - 1.0 <= e.hi as f64 + 1.0
    })
}

fn point_segment_distance(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 { ((p - a).dot(ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + ab * t)).length()
}

/// Per-face counts of an owner image (as [`reference`] returns).
pub(crate) fn count_owners(owners: &[u32], counts: &mut [u32]) {
    counts.fill(0);
    for &o in owners {
        if o < OCCLUDER {
            counts[o as usize] += 1;
        }
    }
}
