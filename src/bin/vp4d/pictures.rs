//! The pictures `vp4d plan --out` and `vp4d render` draw (thesis figures 3.9,
//! 3.11): the top-down plan, every drone's first-person views over time, and
//! the view reward per step. A small RGB canvas with lines, discs and 8x8
//! bitmap text, written as PNG.

use std::path::Path;

use vp4d::coverage::{BACKGROUND, CoverageEngine, CoverageOptions, OCCLUDER, View};
use vp4d::export::palette::{actor_colour, drone_colour};
use vp4d::flight::smooth::Smoothed;
use vp4d::plan::{FreeSpace, Trajectory, evaluate};
use vp4d::world::World;

pub(crate) use vp4d::export::palette::Rgb;

const WHITE: Rgb = [255, 255, 255];
const INK: Rgb = [30, 30, 30];
const SKY: Rgb = [200, 222, 240];
const OCCLUDER_GREY: Rgb = [120, 120, 120];
const BLOCKED: Rgb = [150, 70, 60];
/// Set-mesh triangles wholly above the drones' altitude (a bridge deck,
/// a canopy they fly under), drawn see-through.
const OVERHEAD: Rgb = [120, 150, 200];

/// An RGB image to draw on.
pub struct Canvas {
    width: u32,
    height: u32,
    px: Vec<Rgb>,
    /// Drawing is confined to `[x0, x1) x [y0, y1)` when set.
    clip: Option<(i64, i64, i64, i64)>,
}

impl Canvas {
    pub fn new(width: u32, height: u32, bg: Rgb) -> Canvas {
        Canvas { width, height, px: vec![bg; (width * height) as usize], clip: None }
    }

    fn set(&mut self, x: i64, y: i64, c: Rgb) {
        if let Some((x0, y0, x1, y1)) = self.clip
            && !(x >= x0 && x < x1 && y >= y0 && y < y1)
        {
            return;
        }
        if x >= 0 && y >= 0 && x < self.width as i64 && y < self.height as i64 {
            self.px[(y as u32 * self.width + x as u32) as usize] = c;
        }
    }

    pub(crate) fn rect(&mut self, x0: i64, y0: i64, w: i64, h: i64, c: Rgb) {
        for y in y0..y0 + h {
            for x in x0..x0 + w {
                self.set(x, y, c);
            }
        }
    }

    /// Fills a triangle (pixel centres inside it), blending `alpha` of `c`
    /// over what is there.
    fn triangle(&mut self, p: [(f64, f64); 3], c: Rgb, alpha: f64) {
        let (x0, x1) = (
            p.iter().map(|q| q.0).fold(f64::INFINITY, f64::min),
            p.iter().map(|q| q.0).fold(f64::NEG_INFINITY, f64::max),
        );
        let (y0, y1) = (
            p.iter().map(|q| q.1).fold(f64::INFINITY, f64::min),
            p.iter().map(|q| q.1).fold(f64::NEG_INFINITY, f64::max),
        );
        let edge = |a: (f64, f64), b: (f64, f64), x: f64, y: f64| (b.0 - a.0) * (y - a.1) - (b.1 - a.1) * (x - a.0);
        let area = edge(p[0], p[1], p[2].0, p[2].1);
        if area == 0.0 {
            return;
        }
        for y in y0.floor() as i64..=y1.ceil() as i64 {
            for x in x0.floor() as i64..=x1.ceil() as i64 {
                let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
                let w = [edge(p[1], p[2], cx, cy), edge(p[2], p[0], cx, cy), edge(p[0], p[1], cx, cy)];
                if w.iter().all(|&v| v * area >= 0.0)
                    && x >= 0
                    && y >= 0
                    && x < self.width as i64
                    && y < self.height as i64
                {
                    let old = self.px[(y as u32 * self.width + x as u32) as usize];
                    let mix = |o: u8, n: u8| (o as f64 * (1.0 - alpha) + n as f64 * alpha).round() as u8;
                    self.set(x, y, [mix(old[0], c[0]), mix(old[1], c[1]), mix(old[2], c[2])]);
                }
            }
        }
    }

    pub(crate) fn disc(&mut self, cx: f64, cy: f64, r: f64, c: Rgb) {
        let (x0, x1, y0, y1) = ((cx - r).floor(), (cx + r).ceil(), (cy - r).floor(), (cy + r).ceil());
        for y in y0 as i64..=y1 as i64 {
            for x in x0 as i64..=x1 as i64 {
                if (x as f64 + 0.5 - cx).hypot(y as f64 + 0.5 - cy) <= r {
                    self.set(x, y, c);
                }
            }
        }
    }

    /// A line `width` pixels wide (discs along it).
    pub(crate) fn line(&mut self, (x0, y0): (f64, f64), (x1, y1): (f64, f64), width: f64, c: Rgb) {
        let n = ((x1 - x0).hypot(y1 - y0) * 2.0).ceil().max(1.0) as usize;
        for k in 0..=n {
            let f = k as f64 / n as f64;
            self.disc(x0 + (x1 - x0) * f, y0 + (y1 - y0) * f, width / 2.0, c);
        }
    }

    /// Text in the 8x8 font, `scale` pixels per font pixel.
    pub(crate) fn text(&mut self, x: i64, y: i64, s: &str, scale: i64, c: Rgb) {
        for (k, ch) in s.chars().enumerate() {
            let glyph = font8x8::legacy::BASIC_LEGACY[(ch as usize).min(127)];
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..8 {
                    if bits >> col & 1 == 1 {
                        let (gx, gy) = (x + (k as i64 * 8 + col) * scale, y + row as i64 * scale);
                        self.rect(gx, gy, scale, scale, c);
                    }
                }
            }
        }
    }

    /// Copies `other` with its top-left corner at (x, y).
    fn blit(&mut self, other: &Canvas, x: i64, y: i64) {
        for j in 0..other.height as i64 {
            for i in 0..other.width as i64 {
                self.set(x + i, y + j, other.px[(j * other.width as i64 + i) as usize]);
            }
        }
    }

    pub fn save(&self, path: &Path) -> vp4d::Result<()> {
        let file = std::fs::File::create(path).map_err(|e| vp4d::Error::io(path, e))?;
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), self.width, self.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let io = |e: png::EncodingError| vp4d::Error::io(path, std::io::Error::other(e));
        let mut w = enc.write_header().map_err(io)?;
        let bytes: Vec<u8> = self.px.iter().flatten().copied().collect();
        w.write_image_data(&bytes).map_err(io)?;
        w.finish().map_err(io)
    }
}

/// Where a camera's image corners meet the ground, in world x, y; rays at or
/// above the horizon are cut `reach` metres out.
fn footprint(v: &View, reach: f64) -> Vec<(f64, f64)> {
    let (w, h) = (v.width as f64, v.height as f64);
    [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]
        .iter()
        .map(|&(u, vv)| {
            let ray = v.forward + v.right * ((u - v.principal.x) / v.focal) + v.down * ((vv - v.principal.y) / v.focal);
            let flat = ray.truncate().normalize_or_zero() * reach;
            if ray.z < -1e-9 {
                let s = -v.eye.z / ray.z;
                let p = v.eye + ray * s;
                if (p.truncate() - v.eye.truncate()).length() <= reach {
                    return (p.x, p.y);
                }
            }
            (v.eye.x + flat.x, v.eye.y + flat.y)
        })
        .collect()
}

/// Pieces each step of a dynamic-lattice path is drawn in: at the top-down
/// picture's scale (tens of pixels a metre, a step at most a cell or two)
/// the polyline then reads as the curve, with no visible kinks.
const PIECES_PER_STEP: usize = 16;

/// The horizontal path a drone flies, as a polyline through its poses
/// (pose `k` is point `k * PIECES_PER_STEP` of a dynamic-lattice path, or
/// point `k` of a path of hops). On the dynamic lattice the drone flies
/// each step's primitive, which bends where the velocity is not along the
/// chord, so the chord would misdraw where it goes; hops are flown (and
/// drawn) straight.
fn flight_path(world: &World, tr: &Trajectory) -> Vec<(f64, f64)> {
    let poses = &tr.poses;
    if tr.velocities.as_ref().is_none_or(|v| v.len() != poses.len()) {
        return poses.iter().map(|p| (p.x, p.y)).collect();
    }
    let step = world.time().step;
    let mut out = Vec::with_capacity((poses.len().max(1) - 1) * PIECES_PER_STEP + 1);
    out.extend(poses.first().map(|p| (p.x, p.y)));
    for (k, b) in poses.iter().enumerate().skip(1) {
        let seg = tr.segment(k - 1, step).expect("pose k follows pose k - 1");
        for n in 1..PIECES_PER_STEP {
            let q = seg.position(step * n as f64 / PIECES_PER_STEP as f64);
            out.push((q.x, q.y));
        }
        // The pose itself, not the primitive's end, so that the path meets
        // the pose markers exactly.
        out.push((b.x, b.y));
    }
    out
}

/// Where world x, y land on the top-down picture: the map, `margin` pixels
/// in, north up. Shared with the tests, which look for the paths' pixels.
#[derive(Debug, Clone, Copy)]
struct Frame {
    origin: glam::DVec2,
    /// The map's extent, metres.
    size: glam::DVec2,
    /// Pixels a metre.
    scale: f64,
    margin: f64,
}

impl Frame {
    fn new(world: &World) -> Frame {
        let m = world.map();
        let size = glam::DVec2::new(m.nx() as f64 * m.cell_size(), m.ny() as f64 * m.cell_size());
        Frame { origin: m.origin(), size, scale: (720.0 / size.x.max(size.y)).max(4.0), margin: 40.0 }
    }

    fn px(&self, x: f64, y: f64) -> (f64, f64) {
        (self.margin + (x - self.origin.x) * self.scale, self.margin + (self.origin.y + self.size.y - y) * self.scale)
    }
}

/// The top-down plan: the height map shaded by height, the cells that block
/// flight at the drones' altitude, the set meshes seen from above (shaded by
/// height; the parts that reach the drones' altitude in the blocking colour,
/// the parts wholly above it see-through, so that a passage under a bridge
/// shows), the actors' and drones' paths (a drone on the dynamic lattice
/// along the primitives it flies, hops straight) with start (disc) and end
/// (square) markers and time ticks, camera footprints at the first and
/// middle step (cut 8 m out), and a legend.
pub fn topdown(world: &World, trajectories: &[Trajectory]) -> Canvas {
    let m = world.map();
    let frame = Frame::new(world);
    let (sx, sy, scale, margin) = (frame.size.x, frame.size.y, frame.scale, frame.margin);
    let legend = 220;
    let (w, h) = ((sx * scale + 2.0 * margin) as u32 + legend, (sy * scale + 2.0 * margin) as u32 + 20);
    let mut c = Canvas::new(w, h, WHITE);
    let o = m.origin();
    let to_px = |x: f64, y: f64| frame.px(x, y);
    let max_h =
        (0..m.nx()).flat_map(|i| (0..m.ny()).map(move |j| (i, j))).map(|(i, j)| m.height(i, j)).fold(0.0, f64::max);
    let altitude = world.drones().iter().map(|d| d.start.z).fold(f64::INFINITY, f64::min);
    let radius = world.drones().iter().map(|d| d.safety_radius).fold(0.0, f64::max);
    let max_h = world.set().bounds().map_or(max_h, |(_, hi)| max_h.max(hi.z));
    for i in 0..m.nx() {
        for j in 0..m.ny() {
            let hgt = m.height(i, j);
            let shade = if max_h > 0.0 { 235.0 - 135.0 * hgt / max_h } else { 235.0 } as u8;
            let colour = if hgt >= altitude {
                BLOCKED.map(|v| (v as f64 * (0.6 + 0.4 * shade as f64 / 235.0)) as u8)
            } else {
                [shade; 3]
            };
            let (x0, y1) = to_px(o.x + i as f64 * m.cell_size(), o.y + j as f64 * m.cell_size());
            let (x1, y0) = to_px(o.x + (i + 1) as f64 * m.cell_size(), o.y + (j + 1) as f64 * m.cell_size());
            c.rect(x0.round() as i64, y0.round() as i64, (x1 - x0).round() as i64, (y1 - y0).round() as i64, colour);
        }
    }
    // Set meshes from above, lowest first so that higher surfaces cover
    // lower ones. Where they reach the drones' altitude they block: the
    // cells the free space refuses, and those no drone can reach from its
    // start (a closed building's inside is far from its walls, but no move
    // crosses a wall), in the blocking colour; a surface wholly above the
    // altitude with reachable free space under it (a bridge deck, an arch's
    // lintel) is drawn last, see-through.
    if !world.set().is_empty() {
        let lowest =
            (0..world.drones().len()).min_by(|&a, &b| world.drones()[a].start.z.total_cmp(&world.drones()[b].start.z));
        let reach = lowest.map(|d| FreeSpace::new(world, d).reachable_cells(&vp4d::plan::Lattice::new(world, d)));
        let cell_colour = |i: usize, j: usize| {
            let r = reach.as_ref()?;
            (!r[i * m.ny() + j]).then_some(BLOCKED)
        };
        for i in 0..m.nx() {
            for j in 0..m.ny() {
                if let Some(colour) = cell_colour(i, j) {
                    let (x0, y1) = to_px(o.x + i as f64 * m.cell_size(), o.y + j as f64 * m.cell_size());
                    let (x1, y0) = to_px(o.x + (i + 1) as f64 * m.cell_size(), o.y + (j + 1) as f64 * m.cell_size());
                    let light = colour.map(|v| ((v as u16 + 255) / 2) as u8);
                    c.rect(
                        x0.round() as i64,
                        y0.round() as i64,
                        (x1 - x0).round() as i64,
                        (y1 - y0).round() as i64,
                        light,
                    );
                }
            }
        }
        let mut tris: Vec<[glam::DVec3; 3]> = world.set().world_triangles().collect();
        let top = |t: &[glam::DVec3; 3]| t.iter().map(|v| v.z).fold(f64::NEG_INFINITY, f64::max);
        let bottom = |t: &[glam::DVec3; 3]| t.iter().map(|v| v.z).fold(f64::INFINITY, f64::min);
        let over_free = |t: &[glam::DVec3; 3]| {
            let centre = (t[0] + t[1] + t[2]) / 3.0;
            bottom(t) > altitude + radius
                && reach.as_ref().is_some_and(|r| m.cell_at(centre.x, centre.y).is_some_and(|(i, j)| r[i * m.ny() + j]))
        };
        tris.sort_by(|a, b| over_free(a).cmp(&over_free(b)).then(top(a).total_cmp(&top(b))));
        for t in &tris {
            let p = t.map(|v| to_px(v.x, v.y));
            let shade = if max_h > 0.0 { 225.0 - 125.0 * top(t) / max_h } else { 225.0 };
            if over_free(t) {
                c.triangle(p, OVERHEAD, 0.35);
            } else if top(t) >= altitude - radius {
                c.triangle(p, BLOCKED.map(|v| (v as f64 * (0.6 + 0.4 * shade / 235.0)) as u8), 1.0);
            } else {
                c.triangle(p, [shade as u8; 3], 1.0);
            }
        }
    }
    let horizon = world.time().horizon;
    let tick_every = (horizon / 6).max(1);
    // `line` is what is flown between the poses `pts` (the markers and ticks).
    let path = |c: &mut Canvas, line: &[(f64, f64)], pts: &[(f64, f64)], colour: Rgb, width: f64| {
        for pair in line.windows(2) {
            c.line(to_px(pair[0].0, pair[0].1), to_px(pair[1].0, pair[1].1), width, colour);
        }
        for (t, &(x, y)) in pts.iter().enumerate() {
            let (px, py) = to_px(x, y);
            c.disc(px, py, width * 0.9, colour);
            if t % tick_every == 0 && t > 0 && t + 1 < pts.len() {
                c.text(px as i64 + 4, py as i64 - 10, &t.to_string(), 1, INK);
            }
        }
        let (px, py) = to_px(pts[0].0, pts[0].1);
        c.disc(px, py, 6.0, INK);
        c.disc(px, py, 4.5, colour);
        let (qx, qy) = to_px(pts[pts.len() - 1].0, pts[pts.len() - 1].1);
        c.rect(qx as i64 - 6, qy as i64 - 6, 12, 12, INK);
        c.rect(qx as i64 - 4, qy as i64 - 4, 8, 8, colour);
    };
    // Camera footprints first, under the paths, inside the map.
    c.clip = Some((margin as i64, margin as i64, (margin + sx * scale) as i64, (margin + sy * scale) as i64));
    let engine = CoverageEngine::new(world, CoverageOptions::default()).ok();
    for tr in trajectories {
        let colour = drone_colour(tr.drone);
        let light = colour.map(|v| ((v as u16 + 2 * 255) / 3) as u8);
        for t in [0, horizon / 2] {
            let Some(e) = &engine else { break };
            let pts = footprint(&e.view(&tr.camera, &tr.poses[t]), 8.0);
            let eye = to_px(tr.poses[t].x, tr.poses[t].y);
            for k in 0..pts.len() {
                let (a, b) = (to_px(pts[k].0, pts[k].1), to_px(pts[(k + 1) % 4].0, pts[(k + 1) % 4].1));
                c.line(a, b, 1.5, light);
            }
            c.line(eye, to_px(pts[0].0, pts[0].1), 1.0, light);
            c.line(eye, to_px(pts[1].0, pts[1].1), 1.0, light);
        }
    }
    c.clip = None;
    for (a, actor) in world.actors().iter().enumerate() {
        let pts: Vec<(f64, f64)> = (0..horizon).map(|t| actor.pose(t)).map(|p| (p.x, p.y)).collect();
        path(&mut c, &pts, &pts, actor_colour(a), 3.0);
    }
    for tr in trajectories {
        let pts: Vec<(f64, f64)> = tr.poses.iter().map(|p| (p.x, p.y)).collect();
        path(&mut c, &flight_path(world, tr), &pts, drone_colour(tr.drone), 2.5);
    }
    // Legend.
    let lx = (sx * scale + 2.0 * margin) as i64 + 10;
    let mut ly = margin as i64;
    c.text(lx, ly, world.name(), 2, INK);
    ly += 28;
    c.text(lx, ly, &format!("{horizon} steps of {} s", world.time().step), 1, INK);
    ly += 20;
    for (a, actor) in world.actors().iter().enumerate() {
        c.rect(lx, ly, 14, 6, actor_colour(a));
        let name = if actor.name().is_empty() { format!("actor {a}") } else { actor.name().to_string() };
        c.text(lx + 20, ly - 1, &name, 1, INK);
        ly += 14;
    }
    ly += 6;
    for tr in trajectories {
        c.rect(lx, ly, 14, 6, drone_colour(tr.drone));
        c.text(lx + 20, ly - 1, &format!("drone {}", tr.drone), 1, INK);
        ly += 14;
    }
    ly += 10;
    c.disc(lx as f64 + 6.0, ly as f64 + 3.0, 5.0, INK);
    c.text(lx + 20, ly - 1, "start", 1, INK);
    ly += 14;
    c.rect(lx + 1, ly - 2, 10, 10, INK);
    c.text(lx + 20, ly - 1, "end (numbers: steps)", 1, INK);
    ly += 14;
    c.rect(lx, ly, 14, 8, BLOCKED);
    c.text(lx + 20, ly, &format!("blocks flight at {altitude} m"), 1, INK);
    ly += 14;
    if !world.set().is_empty() {
        c.rect(lx, ly, 14, 8, [200, 210, 225]);
        c.text(lx + 20, ly, "overhead, free under", 1, INK);
        ly += 14;
    }
    c.rect(lx, ly, 7, 8, [100; 3]);
    c.rect(lx + 7, ly, 7, 8, [220; 3]);
    c.text(lx + 20, ly, &format!("height 0 - {max_h:.1} m"), 1, INK);
    ly += 14;
    c.line((lx as f64, ly as f64 + 4.0), (lx as f64 + 14.0, ly as f64 + 4.0), 1.5, [160; 3]);
    c.text(lx + 20, ly, "camera footprint", 1, INK);
    // Scale bar: 5 m.
    let (bx, by) = (margin, sy * scale + margin + 12.0);
    c.line((bx, by), (bx + 5.0 * scale, by), 2.0, INK);
    c.text((bx + 5.0 * scale) as i64 + 6, by as i64 - 4, "5 m", 1, INK);
    c
}

/// Colour of a pixel owner in a first-person view.
fn owner_colour(world: &World, offsets: &[usize], owner: u32) -> Rgb {
    match owner {
        BACKGROUND => SKY,
        OCCLUDER => OCCLUDER_GREY,
        g => {
            let g = g as usize;
            let a = offsets.partition_point(|&o| o <= g) - 1;
            let face = g - offsets[a];
            let n = world.actors()[a].faces().len().max(1);
            // Faces of one actor in lighter and darker shades of its colour.
            let f = 0.65 + 0.35 * face as f64 / n as f64;
            actor_colour(a).map(|v| (v as f64 * f).min(255.0) as u8)
        }
    }
}

/// The first-person views: one row per drone, one column per step, each the
/// id-coloured image (actors in their colours, boxes grey, sky blue).
pub fn views(world: &World, trajectories: &[Trajectory]) -> vp4d::Result<Canvas> {
    let horizon = world.time().horizon;
    let width = trajectories.iter().map(|t| t.camera.width).max().unwrap_or(1) as f64;
    let thumb_w = (2400.0 / horizon as f64).clamp(60.0, 200.0);
    let scale = (thumb_w / width).min(1.0);
    let engine = CoverageEngine::new(world, CoverageOptions { render_scale: Some(scale), ..Default::default() })?;
    let mut offsets = vec![0];
    for a in world.actors() {
        offsets.push(offsets.last().unwrap() + a.faces().len());
    }
    let mut cells = Vec::new();
    let (mut cw, mut ch) = (1u32, 1u32);
    for tr in trajectories {
        let mut row = Vec::new();
        for (t, pose) in tr.poses.iter().enumerate() {
            let img = engine.id_image(&tr.camera, pose, t)?;
            let mut cell = Canvas::new(img.width, img.height, SKY);
            for (k, &o) in img.owners.iter().enumerate() {
                cell.px[k] = owner_colour(world, &offsets, o);
            }
            (cw, ch) = (cw.max(img.width), ch.max(img.height));
            row.push(cell);
        }
        cells.push(row);
    }
    let (left, top, gap) = (70u32, 30u32, 4u32);
    let w = left + horizon as u32 * (cw + gap);
    let h = top + trajectories.len() as u32 * (ch + gap) + 10;
    let mut c = Canvas::new(w, h, WHITE);
    for t in 0..horizon {
        c.text((left + t as u32 * (cw + gap)) as i64, 10, &format!("t={t}"), 1, INK);
    }
    for (r, (tr, row)) in trajectories.iter().zip(&cells).enumerate() {
        let y = top + r as u32 * (ch + gap);
        c.rect(6, y as i64 + 4, 10, 10, drone_colour(tr.drone));
        c.text(20, y as i64 + 5, &format!("d{}", tr.drone), 1, INK);
        for (t, cell) in row.iter().enumerate() {
            c.blit(cell, (left + t as u32 * (cw + gap)) as i64, y as i64);
        }
    }
    Ok(c)
}

/// View reward per step, one line per planner, with axes and a legend.
pub fn reward(series: &[(String, Vec<f64>)]) -> Canvas {
    let (w, h) = (720u32, 400u32);
    let (left, right, top, bottom) = (70.0, 20.0, 40.0, 50.0);
    let mut c = Canvas::new(w, h, WHITE);
    let steps = series.iter().map(|s| s.1.len()).max().unwrap_or(1).max(2);
    let max = series.iter().flat_map(|s| s.1.iter().copied()).fold(0.0, f64::max).max(1e-9);
    // A round axis top: 1, 2 or 5 times a power of ten.
    let mag = 10f64.powf(max.log10().floor());
    let top_value = [1.0, 2.0, 5.0, 10.0].iter().map(|k| k * mag).find(|&v| v >= max).unwrap_or(10.0 * mag);
    let pw = w as f64 - left - right;
    let ph = h as f64 - top - bottom;
    let to_px = |t: f64, v: f64| (left + pw * t / (steps - 1) as f64, top + ph * (1.0 - v / top_value));
    for k in 0..=5 {
        let v = top_value * k as f64 / 5.0;
        let (_, y) = to_px(0.0, v);
        c.line((left, y), (left + pw, y), 1.0, [225; 3]);
        c.text(4, y as i64 - 4, &format!("{v:>7.0}"), 1, INK);
    }
    for t in 0..steps {
        let (x, _) = to_px(t as f64, 0.0);
        c.line((x, top + ph), (x, top + ph + 4.0), 1.0, INK);
        if steps <= 20 || t % 2 == 0 {
            c.text(x as i64 - 4, (top + ph + 8.0) as i64, &t.to_string(), 1, INK);
        }
    }
    c.line((left, top), (left, top + ph), 1.5, INK);
    c.line((left, top + ph), (left + pw, top + ph), 1.5, INK);
    c.text((left + pw / 2.0) as i64 - 40, h as i64 - 18, "time step", 1, INK);
    c.text(left as i64, 12, "view reward per step", 2, INK);
    for (k, (name, values)) in series.iter().enumerate() {
        let colour = drone_colour(k);
        // Later series thinner, so that equal ones stay visible on top of each other.
        let width = (5.0 - 1.5 * k as f64).max(1.5);
        for (t, pair) in values.windows(2).enumerate() {
            c.line(to_px(t as f64, pair[0]), to_px(t as f64 + 1.0, pair[1]), width, colour);
        }
        for (t, &v) in values.iter().enumerate() {
            let (x, y) = to_px(t as f64, v);
            c.disc(x, y, width * 0.5 + 1.5, colour);
        }
        let (lx, ly) = (left as i64 + pw as i64 - 260, top as i64 + 10 + 14 * k as i64);
        c.rect(lx, ly, 14, 6, colour);
        c.text(lx + 20, ly - 1, name, 1, INK);
    }
    c
}

/// The reward series of a plan as flown, for `reward.png` beside the
/// planned one: `smoothed`'s flight scored at the step times by `engine`
/// (the engine the plan was scored with, so that the two compare), named
/// "`planner` flown". A plan of hops is re-timed when smoothed, so its
/// flown views can lag the planned ones; a dynamic plan flies as planned
/// and the two lines coincide.
pub(crate) fn flown_series(
    world: &World,
    engine: &CoverageEngine,
    planner: &str,
    smoothed: &Smoothed,
) -> vp4d::Result<(String, Vec<f64>)> {
    let flown = evaluate(world, engine, &smoothed.step_trajectories())?;
    Ok((format!("{planner} flown"), flown.view_reward_per_step))
}

/// Writes `topdown.png`, `views.png` and `reward.png` into `dir`.
pub fn write_all(
    dir: &Path,
    world: &World,
    trajectories: &[Trajectory],
    series: &[(String, Vec<f64>)],
) -> vp4d::Result<()> {
    topdown(world, trajectories).save(&dir.join("topdown.png"))?;
    views(world, trajectories)?.save(&dir.join("views.png"))?;
    reward(series).save(&dir.join("reward.png"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use vp4d::plan::Segment;

    #[test]
    fn text_and_shapes_land_where_asked() {
        let mut c = Canvas::new(40, 20, WHITE);
        c.text(0, 0, "A", 1, INK);
        assert!(c.px[..8 * 40].contains(&INK), "the glyph is drawn in its 8x8 box");
        assert!(c.px[10 * 40..].iter().all(|&p| p == WHITE));
        c.disc(30.0, 10.0, 3.0, [1, 2, 3]);
        assert_eq!(c.px[10 * 40 + 30], [1, 2, 3]);
        c.set(-1, 5, INK); // off the canvas: ignored
    }

    /// Split (a dynamic-lattice scenario) planned at a low render scale on
    /// the CPU: a real plan whose steps curve, in well under a second.
    fn split_plan() -> (World, vp4d::plan::PlanSettings, Vec<Trajectory>) {
        let s = vp4d::Scenario::load(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenarios/split.yaml")).unwrap();
        let mut settings = vp4d::setup::plan_settings(&s).unwrap();
        settings.coverage.render_scale = Some(0.05);
        settings.coverage.backend = vp4d::coverage::Backend::Cpu;
        let p = vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap().unwrap();
        (s.world, settings, p.trajectories)
    }

    /// Distance from `q` to the segment `a`-`b`.
    fn off_chord(q: glam::DVec2, a: glam::DVec2, b: glam::DVec2) -> f64 {
        let ab = b - a;
        let f = if ab.length_squared() > 0.0 { ((q - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
        (q - (a + ab * f)).length()
    }

    #[test]
    fn dynamic_paths_follow_their_primitives_and_hops_stay_straight() {
        let (world, _, trs) = split_plan();
        let step = world.time().step;
        let mut most: f64 = 0.0;
        for tr in &trs {
            let v = tr.velocities.as_ref().expect("split plans on the dynamic lattice");
            let line = flight_path(&world, tr);
            assert_eq!(line.len(), (tr.poses.len() - 1) * PIECES_PER_STEP + 1);
            for (k, pair) in tr.poses.windows(2).enumerate() {
                let (a, b) = (glam::DVec2::new(pair[0].x, pair[0].y), glam::DVec2::new(pair[1].x, pair[1].y));
                assert_eq!(line[k * PIECES_PER_STEP], (a.x, a.y), "the path passes through pose {k}");
                let seg = Segment::new(a, v[k], b, v[k + 1], pair[0].yaw, pair[1].yaw, pair[0].z, step);
                for n in 1..PIECES_PER_STEP {
                    let q = line[k * PIECES_PER_STEP + n];
                    let want = seg.position(step * n as f64 / PIECES_PER_STEP as f64);
                    assert!((q.0 - want.x).abs() < 1e-12 && (q.1 - want.y).abs() < 1e-12, "step {k}, piece {n}");
                    most = most.max(off_chord(glam::DVec2::new(q.0, q.1), a, b));
                }
            }
            // Without velocities (a plan of hops) the path is the poses.
            let hops = Trajectory { velocities: None, ..tr.clone() };
            let poses: Vec<(f64, f64)> = tr.poses.iter().map(|p| (p.x, p.y)).collect();
            assert_eq!(flight_path(&world, &hops), poses);
        }
        // Else the plan flies straight and the test below proves nothing.
        assert!(most > 0.15, "some step of the plan curves: at most {most:.3} m off its chord");
    }

    #[test]
    fn topdown_draws_dynamic_steps_as_curves_not_chords() {
        let (world, _, trs) = split_plan();
        let straight: Vec<Trajectory> = trs.iter().map(|t| Trajectory { velocities: None, ..t.clone() }).collect();
        let (curved_px, chord_px) = (topdown(&world, &trs), topdown(&world, &straight));
        assert_eq!((curved_px.width, curved_px.height), (chord_px.width, chord_px.height));
        assert_ne!(curved_px.px, chord_px.px, "velocities change the picture");
        let frame = Frame::new(&world);
        let at = |c: &Canvas, (x, y): (f64, f64)| c.px[(y as u32 * c.width + x as u32) as usize];
        // Points of the curves well off their step's chord (more than the
        // 2.5 px line and its pose discs reach): drawn in the drone's
        // colour on the curved picture, not on the chords'.
        let mut found = 0;
        for tr in &trs {
            let colour = drone_colour(tr.drone);
            let line = flight_path(&world, tr);
            for (k, pair) in tr.poses.windows(2).enumerate() {
                let (a, b) = (frame.px(pair[0].x, pair[0].y), frame.px(pair[1].x, pair[1].y));
                let (a, b) = (glam::DVec2::new(a.0, a.1), glam::DVec2::new(b.0, b.1));
                for &(x, y) in &line[k * PIECES_PER_STEP + 1..(k + 1) * PIECES_PER_STEP] {
                    let q = frame.px(x, y);
                    if off_chord(glam::DVec2::new(q.0, q.1), a, b) > 4.0
                        && at(&curved_px, q) == colour
                        && at(&chord_px, q) != colour
                    {
                        found += 1;
                    }
                }
            }
        }
        assert!(found > 0, "no drone-coloured pixel off a step's chord: the curves are not drawn");
    }

    #[test]
    fn the_flown_series_is_the_smoothed_flight_scored_at_the_step_times() {
        let (world, settings, trs) = split_plan();
        let engine = CoverageEngine::new(&world, settings.coverage).unwrap();
        let planned = evaluate(&world, &engine, &trs).unwrap().view_reward_per_step;
        let sm = vp4d::flight::smooth::smooth(&world, &trs, &Default::default()).unwrap();
        let (name, flown) = flown_series(&world, &engine, "sequential", &sm).unwrap();
        assert_eq!(name, "sequential flown");
        assert_eq!(flown, evaluate(&world, &engine, &sm.step_trajectories()).unwrap().view_reward_per_step);
        // A dynamic plan flies as planned: the same views at the step times.
        assert_eq!(flown.len(), planned.len());
        for (t, (f, p)) in flown.iter().zip(&planned).enumerate() {
            assert!((f - p).abs() <= 1e-6 * p.abs().max(1.0), "step {t}: flown {f}, planned {p}");
        }
    }
}
