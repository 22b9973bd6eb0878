//! Fidelity to the GreedyPerspectives reference beyond the import counts:
//! its exact box triangles (the corpus README's table), per-triangle pixel
//! counts against an independent ray caster written from the README's camera
//! description, and its formation figures.

mod common;

use std::f64::consts::FRAC_PI_2;
use std::path::Path;

use common::{EXPERIMENTS, corpus_dir};
use glam::DVec3;
use vp4d::Scenario;
use vp4d::coverage::{CoverageEngine, CoverageOptions, Renderer};
use vp4d::world::{Camera, DronePose, World};

// ------------------------------------------------ the README's box, by hand

/// The corpus README's box: w = 1 along local x, l = 1 along local y, h = 2.5.
const W: f64 = 1.0;
const L: f64 = 1.0;
const H: f64 = 2.5;

/// v0..v7 as the README lists them.
fn readme_corners() -> [DVec3; 8] {
    let (x, y) = (W / 2.0, L / 2.0);
    [
        DVec3::new(-x, -y, 0.0),
        DVec3::new(x, -y, 0.0),
        DVec3::new(x, y, 0.0),
        DVec3::new(-x, y, 0.0),
        DVec3::new(-x, -y, H),
        DVec3::new(x, -y, H),
        DVec3::new(x, y, H),
        DVec3::new(-x, y, H),
    ]
}

/// The README's triangles in face-id order 0..11.
const README_TRIANGLES: [[usize; 3]; 12] = [
    [0, 1, 2],
    [2, 3, 0], // bottom
    [0, 4, 7],
    [7, 3, 0], // side x = -w/2
    [0, 1, 5],
    [5, 4, 0], // side y = -l/2
    [1, 5, 6],
    [6, 1, 2], // side x = +w/2
    [3, 7, 6],
    [6, 3, 2], // side y = +l/2
    [4, 5, 6],
    [6, 7, 4], // top
];

/// The same sides split along their other diagonals (what a box of its own
/// choosing may do), for showing that the counts below tell them apart.
const OTHER_DIAGONALS: [[usize; 3]; 12] = [
    [0, 1, 3],
    [1, 2, 3],
    [0, 4, 3],
    [4, 7, 3],
    [0, 1, 4],
    [1, 5, 4],
    [1, 5, 2],
    [5, 6, 2],
    [3, 7, 2],
    [7, 6, 2],
    [4, 5, 7],
    [5, 6, 7],
];

/// The README's world triangles of a box at trajectory row `[x, y, theta]`:
/// its local frame turned by theta about z, then moved to (x, y).
fn readme_world_triangles(table: &[[usize; 3]; 12], [x, y, theta]: [f64; 3]) -> Vec<[DVec3; 3]> {
    let (s, c) = theta.sin_cos();
    let v = readme_corners().map(|p| DVec3::new(x + c * p.x - s * p.y, y + s * p.x + c * p.y, p.z));
    table.iter().map(|t| t.map(|i| v[i])).collect()
}

/// The actors' trajectory rows `[x, y, theta]` read from the YAML text by
/// hand (`- actor:` starts an actor; its rows are `- [x, y, theta]`), so that
/// the expectations do not come from vp4d's importer.
fn yaml_trajectories(path: &Path) -> Vec<Vec<[f64; 3]>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut actors: Vec<Vec<[f64; 3]>> = Vec::new();
    let mut in_actors = false;
    for line in text.lines() {
        let l = line.split('#').next().unwrap().trim();
        match l {
            "actors:" => in_actors = true,
            "agents:" | "formation:" => in_actors = false,
            "- actor:" if in_actors => actors.push(Vec::new()),
            _ if in_actors && l.starts_with("- [") => {
                let nums: Vec<f64> =
                    l[3..l.len() - 1].split(',').map(|n| n.trim().parse().expect("trajectory number")).collect();
                actors.last_mut().expect("rows after an actor").push([nums[0], nums[1], nums[2]]);
            }
            _ => {}
        }
    }
    actors
}

fn load(exp: &str, file: &str) -> (Scenario, Vec<Vec<[f64; 3]>>) {
    let path = corpus_dir().join(exp).join(format!("{file}.yaml"));
    let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    (s, yaml_trajectories(&path))
}

#[test]
fn imported_boxes_are_the_readme_triangles_turned_by_theta() {
    if !common::have_corpus() {
        return;
    }
    let mut checked = 0;
    for exp in EXPERIMENTS {
        for file in ["seq", "form"] {
            let (s, rows) = load(exp, file);
            let w = &s.world;
            assert_eq!(rows.len(), w.actors().len(), "{exp}/{file}");
            for (a, (actor, rows)) in w.actors().iter().zip(&rows).enumerate() {
                assert_eq!(actor.faces().len(), 12);
                assert_eq!(rows.len(), w.time().horizon, "{exp}/{file} actor {a}");
                for (t, &row) in rows.iter().enumerate() {
                    let want = readme_world_triangles(&README_TRIANGLES, row);
                    for (f, want) in want.iter().enumerate() {
                        let got: Vec<[DVec3; 3]> = actor.world_triangles(f, t).collect();
                        assert_eq!(got.len(), 1, "{exp}/{file} actor {a} face {f}: one triangle");
                        let got = got[0];
                        // Vertex for vertex: the same corners (vp4d winds each
                        // triangle outward, so two of them may swap), the
                        // first one first.
                        assert!(
                            (got[0] - want[0]).length() < 1e-12,
                            "{exp}/{file} a{a} t{t} f{f}: {got:?} vs {want:?}"
                        );
                        let same = |p: &DVec3, q: &DVec3| (*p - *q).length() < 1e-12;
                        let straight = same(&got[1], &want[1]) && same(&got[2], &want[2]);
                        let swapped = same(&got[1], &want[2]) && same(&got[2], &want[1]);
                        assert!(straight || swapped, "{exp}/{file} a{a} t{t} f{f}: {got:?} vs {want:?}");
                        checked += 1;
                    }
                }
            }
        }
    }
    // 2 files x 12 faces x (actors x steps) summed over the experiments.
    assert_eq!(checked, 2 * 12 * (2 * 15 + 6 * 10 + 2 * 17 + 2 * 17 + 3 * 20));
}

// ------------------------------------------- an independent ray caster

/// Render size and focal of the reference's 1/10-scale render of its
/// 4000 x 3000, focal 2500 camera.
const RW: usize = 400;
const RH: usize = 300;
const RF: f64 = 250.0;

/// A reference drone pose: x, y, z and theta in the reference's convention
/// (yaw 0 looks along +y), with its camera's tilt.
#[derive(Clone, Copy, Debug)]
struct RefView {
    t: usize,
    x: f64,
    y: f64,
    z: f64,
    theta: f64,
    tilt: f64,
}

fn ray_triangle(o: DVec3, d: DVec3, tri: &[DVec3; 3]) -> Option<f64> {
    let (e1, e2) = (tri[1] - tri[0], tri[2] - tri[0]);
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-15 {
        return None;
    }
    let s = o - tri[0];
    let u = s.dot(p) / det;
    let q = s.cross(e1);
    let v = d.dot(q) / det;
    let t = e2.dot(q) / det;
    (u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > 0.0).then_some(t)
}

/// Where the ray `o + t d` first meets the surface of the box [lo, hi] at or
/// beyond `t_near`: its entry, or its exit when the entry is nearer (the box
/// is drawn without back-face culling and clipped at the near plane, as
/// OpenGL draws it).
fn ray_box(o: DVec3, d: DVec3, lo: DVec3, hi: DVec3, t_near: f64) -> Option<f64> {
    let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
    for a in 0..3 {
        let (oa, da) = (o[a], d[a]);
        if da == 0.0 {
            if oa < lo[a] || oa > hi[a] {
                return None;
            }
            continue;
        }
        let (mut n, mut f) = ((lo[a] - oa) / da, (hi[a] - oa) / da);
        if n > f {
            std::mem::swap(&mut n, &mut f);
        }
        t0 = t0.max(n);
        t1 = t1.min(f);
    }
    if t0 > t1 {
        return None;
    }
    let first = if t0 >= t_near { t0 } else { t1 };
    (first >= t_near).then_some(first)
}

/// vp4d's default near plane, metres of camera depth.
const NEAR: f64 = 0.05;

/// Pixels (full resolution, 100 per render pixel) per actor triangle of a
/// view, the box triangles built from `table` at the YAML rows, the height
/// map's cells as boxes. Camera as the README states it: looking down -z
/// with +y up, turned about its x axis by the tilt, then about z by theta.
fn ray_cast(w: &World, rows: &[Vec<[f64; 3]>], table: &[[usize; 3]; 12], v: RefView) -> Vec<Vec<u64>> {
    let (st, ct) = v.tilt.sin_cos();
    let (s, c) = v.theta.sin_cos();
    let rot = |p: DVec3| DVec3::new(c * p.x - s * p.y, s * p.x + c * p.y, p.z);
    let forward = rot(DVec3::new(0.0, st, -ct));
    let up = rot(DVec3::new(0.0, ct, st));
    let right = rot(DVec3::X);
    let eye = DVec3::new(v.x, v.y, v.z);
    let tris: Vec<Vec<[DVec3; 3]>> = rows.iter().map(|r| readme_world_triangles(table, r[v.t])).collect();
    let m = w.map();
    let g = m.cell_size();
    let mut cells = Vec::new();
    for i in 0..m.nx() {
        for j in 0..m.ny() {
            let h = m.height(i, j);
            if h > 0.0 {
                let o = m.origin();
                cells.push((
                    DVec3::new(o.x + i as f64 * g, o.y + j as f64 * g, 0.0),
                    DVec3::new(o.x + (i + 1) as f64 * g, o.y + (j + 1) as f64 * g, h),
                ));
            }
        }
    }
    let mut counts = vec![vec![0u64; 12]; rows.len()];
    for r in 0..RH {
        for col in 0..RW {
            let (u, vv) = (col as f64 + 0.5 - RW as f64 / 2.0, r as f64 + 0.5 - RH as f64 / 2.0);
            let d = forward * RF + right * u - up * vv;
            let mut best: Option<(f64, usize, usize)> = None;
            for (a, ts) in tris.iter().enumerate() {
                for (f, tri) in ts.iter().enumerate() {
                    if let Some(t) = ray_triangle(eye, d, tri)
                        && best.is_none_or(|b| t < b.0)
                    {
                        best = Some((t, a, f));
                    }
                }
            }
            let Some((t, a, f)) = best else { continue };
            // The ray's camera depth is t * RF (d's forward component).
            if cells.iter().any(|&(lo, hi)| ray_box(eye, d, lo, hi, NEAR / RF).is_some_and(|tb| tb <= t)) {
                continue;
            }
            counts[a][f] += 100;
        }
    }
    counts
}

fn vp4d_counts(w: &World, engine: &CoverageEngine, v: RefView) -> Vec<Vec<u64>> {
    let camera = Camera::new(2500.0, 4000, 3000, v.tilt);
    // Native yaw = reference theta + pi/2.
    let img = engine.query(&camera, &DronePose::new(v.x, v.y, v.z, v.theta + FRAC_PI_2), v.t).unwrap();
    (0..w.actors().len()).map(|a| (0..12).map(|f| img.face_pixels(a, f) as u64).collect()).collect()
}

/// Views of Split's actors: the YAML start poses, a frontal look at each
/// side of actor 0 and oblique ones from above, at steps where the actor's
/// theta is 0, 0.1, 0.2 and 0.3; a view through the obstacles.
fn split_views() -> Vec<RefView> {
    let v = |t, x, y, z, theta, tilt| RefView { t, x, y, z, theta, tilt };
    vec![
        // Actor 0 at (17, 4, 0): its side y = -l/2 frontally from -y ...
        v(0, 17.03, 0.61, 2.9, 0.0, 1.4),
        // ... its side x = +w/2 from +x (theta pi/2 looks along -x) ...
        v(0, 20.87, 4.02, 3.4, FRAC_PI_2, 1.4),
        // ... its side x = -w/2 from -x, and side y = +l/2 from +y.
        v(0, 13.2, 3.9, 3.1, -FRAC_PI_2, 1.4),
        v(0, 16.8, 7.4, 4.0, std::f64::consts::PI + 0.05, 1.2),
        // Oblique from above, between two sides (actor 0 at (18, 9, 0.3)).
        v(3, 14.6, 5.3, 5.0, -0.83, 1.2),
        v(3, 21.3, 5.6, 5.0, 0.77, 1.4),
        // The YAML start poses of Split's drones that see an actor.
        v(0, 15.5, 1.0, 5.0, 0.0, 1.2),
        v(0, 12.0, 3.0, 5.0, -1.0, 1.4),
        v(0, 19.0, 3.0, 5.0, 2.0, 1.4),
        // Level, at mid-height, side y = -l/2 of actor 0 obliquely from +x
        // (see `oblique_side_splits_as_derived_by_hand`).
        level_oblique_view(),
    ]
}

/// A level camera (tilt pi/2) at the box's mid-height, at (19, 1), looking at
/// the centre of actor 0's side y = -l/2, (17, 3.5), at step 0 (theta 0).
fn level_oblique_view() -> RefView {
    let (dx, dy): (f64, f64) = (17.0 - 19.0, 3.5 - 1.0);
    RefView { t: 0, x: 19.0, y: 1.0, z: H / 2.0, theta: dy.atan2(dx) - FRAC_PI_2, tilt: FRAC_PI_2 }
}

#[test]
fn per_triangle_pixels_match_an_independent_ray_caster() {
    if !common::have_corpus() {
        return;
    }
    let (s, rows) = load("split", "seq");
    let w = &s.world;
    let engine = CoverageEngine::new(w, CoverageOptions::default()).unwrap();
    assert_eq!(engine.render_scale(), 0.1);
    let mut distinguished = 0;
    let mut seen = 0;
    for v in split_views() {
        let want = ray_cast(w, &rows, &README_TRIANGLES, v);
        let got = vp4d_counts(w, &engine, v);
        assert_eq!(got, want, "{v:?}: per-triangle pixels, vp4d vs the ray caster");
        seen += want.iter().flatten().filter(|&&p| p > 0).count();
        // The other diagonals give the same side totals but another split.
        let other = ray_cast(w, &rows, &OTHER_DIAGONALS, v);
        for (a, (r, o)) in want.iter().zip(&other).enumerate() {
            for side in 0..6 {
                let (rs, os) = (&r[2 * side..2 * side + 2], &o[2 * side..2 * side + 2]);
                let (rt, ot) = (rs[0] + rs[1], os[0] + os[1]);
                assert!(rt.abs_diff(ot) <= 200, "{v:?} actor {a} side {side}: totals {rt} vs {ot}");
                if rs[0].abs_diff(os[0]) > 1000 {
                    distinguished += 1;
                }
            }
        }
    }
    assert!(seen > 40, "the views see many triangles ({seen})");
    assert!(distinguished >= 10, "the views tell the diagonals apart ({distinguished} sides)");
}

#[test]
fn oblique_side_splits_as_derived_by_hand() {
    if !common::have_corpus() {
        return;
    }
    // A level camera at mid-height sees side y = -l/2 of actor 0 as a
    // trapezoid whose parallel sides are the side's vertical edges, of image
    // lengths f H / d (d = depth of the edge). A diagonal cuts a trapezoid into
    // two triangles of the same height |u_near - u_far|, one on each parallel
    // side: each triangle's pixels are proportional to its vertical edge.
    // The README's (0, 1, 5) holds edge v1-v5 (x = +w/2, the near one) and
    // (5, 4, 0) edge v4-v0 (x = -w/2, the far one); the other diagonal would
    // give (0, 1, 4) the far edge and reverse the split.
    let (s, _) = load("split", "seq");
    let w = &s.world;
    let engine = CoverageEngine::new(w, CoverageOptions::default()).unwrap();
    let v = level_oblique_view();
    let eye = DVec3::new(v.x, v.y, v.z);
    let forward = (DVec3::new(17.0, 3.5, v.z) - eye).normalize();
    let right = DVec3::new(forward.y, -forward.x, 0.0);
    let edge = |x: f64| {
        let p = DVec3::new(x, 3.5, v.z) - eye;
        let depth = p.dot(forward);
        (RF * H / depth, RF * p.dot(right) / depth)
    };
    let ((near_len, near_u), (far_len, far_u)) = (edge(17.5), edge(16.5));
    let width = (near_u - far_u).abs();
    // Full-resolution pixels: 100 per render pixel.
    let (want_near, want_far) = (100.0 * 0.5 * near_len * width, 100.0 * 0.5 * far_len * width);
    let got = &vp4d_counts(w, &engine, v)[0];
    let (f4, f5) = (got[4] as f64, got[5] as f64);
    assert!((f4 / want_near - 1.0).abs() < 0.02, "face 4: {f4} vs {want_near:.0}");
    assert!((f5 / want_far - 1.0).abs() < 0.02, "face 5: {f5} vs {want_far:.0}");
    let ratio = near_len / far_len;
    assert!(ratio > 1.2, "the near edge is clearly longer ({ratio})");
    assert!((f4 / f5 / ratio - 1.0).abs() < 0.005, "face 4 / face 5 = {} vs {ratio}", f4 / f5);
}

#[test]
fn pinned_per_triangle_pixels_on_split() {
    if !common::have_corpus() {
        return;
    }
    // Counts the ray caster above gives for three of the views (full-resolution
    // pixels of actor 0, face ids 0..11), pinned: the split between the two
    // triangles of each side follows the README's diagonals.
    let (s, _) = load("split", "seq");
    let w = &s.world;
    let engine = CoverageEngine::new(w, CoverageOptions::default()).unwrap();
    let views = split_views();
    let pins: [(usize, [u64; 12]); 3] = [
        // Side y = -l/2 seen from the front and above its top (faces 4, 5), and the top.
        (0, [0, 0, 0, 0, 505600, 775300, 0, 0, 0, 0, 40400, 27500]),
        // From above between sides x = -w/2 and y = -l/2 (actor theta 0.3).
        (4, [0, 0, 193100, 153100, 70300, 94600, 0, 0, 0, 0, 44500, 47600]),
        // Level and oblique: sides y = -l/2 and x = +w/2.
        (9, [0, 0, 0, 0, 670600, 551600, 377800, 298600, 0, 0, 0, 0]),
    ];
    for (k, pin) in pins {
        assert_eq!(vp4d_counts(w, &engine, views[k])[0], pin, "view {k}: {:?}", views[k]);
    }
}

// ------------------------------ a camera on a box's boundary (Forest)

/// Forest formation views whose camera sits on the boundary of a tree's box
/// (the formation flies through trees): the reference draws boxes without
/// back-face culling, so a camera on the shared face of two trees, or on a
/// tree's wall looking into it, sees the tree from inside; one on a tree's
/// corner looking away sees out.
fn forest_boundary_views() -> Vec<RefView> {
    let v = |t, x, y, z, theta, tilt| RefView { t, x, y, z, theta, tilt };
    vec![
        // Between trees (10, 17) and (11, 17), looking at actor 0 (11, 13.5) along -y.
        v(2, 11.0, 17.5, 5.0, std::f64::consts::PI, 1.4),
        // On the corner of tree (17, 13), looking away from it at actor 0 (13, 13) along -x.
        v(0, 17.0, 13.0, 5.0, FRAC_PI_2, 1.4),
        // On tree (17, 13)'s wall x = 17, looking into it (+x) and away from
        // it, at actors 1 (14, 11) and 2 (15, 13) (native yaw atan2(-1.5, -2.5)).
        v(0, 17.0, 13.5, 5.0, -FRAC_PI_2, 1.4),
        v(0, 17.0, 13.5, 5.0, (-1.5f64).atan2(-2.5) - FRAC_PI_2, 1.4),
        // 3 cm outside that wall (within the 5 cm near plane), looking into it.
        v(0, 16.97, 13.5, 5.0, -FRAC_PI_2 + 0.3, 1.4),
    ]
}

#[test]
fn a_camera_on_a_box_boundary_sees_what_an_unculled_box_shows() {
    if !common::have_corpus() {
        return;
    }
    let (s, rows) = load("forest", "seq");
    let w = &s.world;
    let fast = CoverageEngine::new(w, CoverageOptions::default()).unwrap();
    let reference =
        CoverageEngine::new(w, CoverageOptions { renderer: Renderer::Reference, ..Default::default() }).unwrap();
    let mut sees = Vec::new();
    for v in forest_boundary_views() {
        let want = ray_cast(w, &rows, &README_TRIANGLES, v);
        assert_eq!(vp4d_counts(w, &fast, v), want, "{v:?}: fast renderer vs the ray caster");
        assert_eq!(vp4d_counts(w, &reference, v), want, "{v:?}: reference renderer vs the ray caster");
        sees.push(want.iter().flatten().sum::<u64>() > 0);
    }
    // Between two trees and into a wall: nothing; on the corner and on the
    // wall looking away: the actors.
    assert_eq!(sees, [false, true, false, true, false]);
}

#[cfg(feature = "gpu")]
#[test]
fn the_gpu_paths_agree_on_a_box_boundary() {
    if !common::have_corpus() {
        return;
    }
    use vp4d::coverage::{Backend, GpuPath};
    let (s, _) = load("forest", "seq");
    let w = &s.world;
    let cpu = CoverageEngine::new(w, CoverageOptions { backend: Backend::Cpu, ..Default::default() }).unwrap();
    for path in [GpuPath::Compute, GpuPath::Raster] {
        let opts = CoverageOptions { backend: Backend::Gpu, gpu_path: path, ..Default::default() };
        let gpu = match CoverageEngine::new(w, opts) {
            Ok(e) => e,
            Err(e) => {
                assert_ne!(std::env::var("VP4D_REQUIRE_GPU").as_deref(), Ok("1"), "VP4D_REQUIRE_GPU=1 but: {e}");
                eprintln!("no GPU adapter here, GPU test not run: {e}");
                return;
            }
        };
        for v in forest_boundary_views().into_iter().chain(split_views()) {
            let (c, g) = (vp4d_counts(w, &cpu, v), vp4d_counts(w, &gpu, v));
            for (a, (c, g)) in c.iter().zip(&g).enumerate() {
                for (f, (c, g)) in c.iter().zip(g).enumerate() {
                    // The raster path snaps vertices to its sub-pixel grid:
                    // a few render pixels (100 each) may flip at an edge.
                    let slack = if path == GpuPath::Raster { 800 } else { 100 };
                    assert!(c.abs_diff(*g) <= slack, "{path:?} {v:?} actor {a} face {f}: cpu {c}, gpu {g}");
                }
            }
        }
    }
}

// ------------------------------------------------ the formation figures

/// The corpus README's figures of the reference's own formation runs: mean
/// view reward summed over drones, at the YAML start poses (`form.yaml`).
const README_FORMATION: [(&str, f64); 5] =
    [("split", 5518.2), ("large", 25446.5), ("merge", 4597.1), ("corridor", 3223.9), ("forest", 4227.6)];

fn formation_reward(exp: &str, reference: bool) -> f64 {
    let (s, _) = load(exp, "form");
    let mut settings = vp4d::setup::plan_settings(&s).unwrap();
    assert_eq!(settings.planner, vp4d::plan::PlannerKind::Formation);
    assert_eq!(engine_scale(&s.world), 0.1, "the reference's render scale");
    settings.formation.first_actor_only = reference;
    vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap().unwrap().evaluation.mean_view_reward
}

fn engine_scale(w: &World) -> f64 {
    CoverageEngine::new(w, CoverageOptions::default()).unwrap().render_scale()
}

#[test]
fn the_reference_formation_lands_on_the_readme_figures() {
    if !common::have_corpus() {
        return;
    }
    let mut report = Vec::new();
    for (exp, want) in README_FORMATION {
        let reference = formation_reward(exp, true);
        let thesis = formation_reward(exp, false);
        let off = reference / want - 1.0;
        report.push(format!("{exp}: {reference:.1} vs {want} ({:+.2} %), thesis method {thesis:.1}", 100.0 * off));
        assert!(off.abs() < 0.005, "{}", report.join("; "));
        // The thesis's formation (all actors, the joint objective) does at
        // least as well as the reference's.
        assert!(thesis >= reference, "{}", report.join("; "));
    }
    eprintln!("{}", report.join("\n"));
}
