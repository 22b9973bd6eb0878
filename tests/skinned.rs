//! Skinned characters as exact targets: the Khronos CesiumMan and
//! RiggedFigure walk cycles placed on a path by a composed scenario, their
//! pixels per body part from the fast and reference renderers against an
//! oracle written here from the glTF 2.0 specification alone (its own glTF
//! reader, animation sampler, linear blend skinning with normalised
//! weights, body-part assignment and a ray cast through every pixel
//! centre), partly hidden by a wall.
//!
//! The assets are read from `../shared/assets/khronos` (their licences are
//! beside them); without them the tests say so and skip, unless
//! `VP4D_REQUIRE_ASSETS=1` (CI sets it).

mod common;

use std::path::PathBuf;

use common::pinhole::{Pinhole, ray_triangle as hit};
use glam::{DMat4, DQuat, DVec3, DVec4};
use serde_json::{Value, json};
use vp4d::Scenario;
use vp4d::coverage::{CoverageEngine, CoverageOptions, Renderer};
use vp4d::world::{Camera, DronePose};

fn assets() -> Option<PathBuf> {
    common::khronos_assets()
}

// ------------------------------------------------------------ the oracle's glTF

/// Just enough of a glTF 2.0 reader for the two characters: data-URI
/// buffers, float and unsigned accessors, TRS nodes, linear and step
/// animation channels.
struct Doc {
    json: Value,
    buffers: Vec<Vec<u8>>,
}

fn base64_decode(text: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {c}"),
    } as u32;
    let bytes: Vec<u8> = text.bytes().filter(|&c| c != b'=').collect();
    let mut out = Vec::with_capacity(bytes.len() * 3 / 4);
    for chunk in bytes.chunks(4) {
        let mut n = 0u32;
        for (k, &c) in chunk.iter().enumerate() {
            n |= value(c) << (18 - 6 * k);
        }
        out.extend_from_slice(&n.to_be_bytes()[1..chunk.len()]);
    }
    out
}

impl Doc {
    fn load(path: &std::path::Path) -> Doc {
        let json: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let buffers = json["buffers"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| {
                let uri = b["uri"].as_str().unwrap();
                match uri.split_once(";base64,") {
                    Some((_, data)) => base64_decode(data),
                    None => std::fs::read(path.parent().unwrap().join(uri)).unwrap(),
                }
            })
            .collect();
        Doc { json, buffers }
    }

    /// Accessor `a` as rows of floats (unsigned integers as their values).
    fn read(&self, a: usize) -> Vec<Vec<f64>> {
        let acc = &self.json["accessors"][a];
        let width = match acc["type"].as_str().unwrap() {
            "SCALAR" => 1,
            "VEC2" => 2,
            "VEC3" => 3,
            "VEC4" => 4,
            "MAT4" => 16,
            t => panic!("type {t}"),
        };
        let (size, kind) = match acc["componentType"].as_u64().unwrap() {
            5121 => (1, 'b'),
            5123 => (2, 's'),
            5125 => (4, 'i'),
            5126 => (4, 'f'),
            c => panic!("component {c}"),
        };
        let view = &self.json["bufferViews"][acc["bufferView"].as_u64().unwrap() as usize];
        let data = &self.buffers[view["buffer"].as_u64().unwrap() as usize];
        let start =
            view["byteOffset"].as_u64().unwrap_or(0) as usize + acc["byteOffset"].as_u64().unwrap_or(0) as usize;
        let stride = view["byteStride"].as_u64().map_or(size * width, |s| s as usize);
        let count = acc["count"].as_u64().unwrap() as usize;
        (0..count)
            .map(|i| {
                (0..width)
                    .map(|c| {
                        let at = start + i * stride + c * size;
                        let b = &data[at..at + size];
                        match kind {
                            'b' => b[0] as f64,
                            's' => u16::from_le_bytes([b[0], b[1]]) as f64,
                            'i' => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                            _ => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                        }
                    })
                    .collect()
            })
            .collect()
    }

    fn nodes(&self) -> &Vec<Value> {
        self.json["nodes"].as_array().unwrap()
    }

    /// Node `n`'s local matrix at time `t` (its animation channels sampled).
    fn local(&self, n: usize, t: f64) -> DMat4 {
        let node = &self.nodes()[n];
        let get =
            |k: &str, d: Vec<f64>| node[k].as_array().map_or(d, |a| a.iter().map(|v| v.as_f64().unwrap()).collect());
        let mut tr = get("translation", vec![0.0; 3]);
        let mut r = get("rotation", vec![0.0, 0.0, 0.0, 1.0]);
        let mut s = get("scale", vec![1.0; 3]);
        if let Some(m) = node["matrix"].as_array() {
            let m: Vec<f64> = m.iter().map(|v| v.as_f64().unwrap()).collect();
            return DMat4::from_cols_slice(&m);
        }
        for anim in self.json["animations"].as_array().into_iter().flatten() {
            for ch in anim["channels"].as_array().unwrap() {
                if ch["target"]["node"].as_u64() != Some(n as u64) {
                    continue;
                }
                let sampler = &anim["samplers"][ch["sampler"].as_u64().unwrap() as usize];
                let times: Vec<f64> = self.read(sampler["input"].as_u64().unwrap() as usize).concat();
                let values = self.read(sampler["output"].as_u64().unwrap() as usize);
                let interp = sampler["interpolation"].as_str().unwrap_or("LINEAR");
                assert_ne!(interp, "CUBICSPLINE", "the oracle samples linear and step channels");
                let path = ch["target"]["path"].as_str().unwrap();
                let v = sample(&times, &values, t, interp, path == "rotation");
                match path {
                    "translation" => tr = v,
                    "rotation" => r = v,
                    "scale" => s = v,
                    _ => {}
                }
            }
        }
        DMat4::from_scale_rotation_translation(
            DVec3::new(s[0], s[1], s[2]),
            DQuat::from_xyzw(r[0], r[1], r[2], r[3]).normalize(),
            DVec3::new(tr[0], tr[1], tr[2]),
        )
    }

    /// Every node's world matrix at `t`.
    fn worlds(&self, t: f64) -> Vec<DMat4> {
        let n = self.nodes().len();
        let mut parent = vec![None; n];
        for (p, node) in self.nodes().iter().enumerate() {
            for c in node["children"].as_array().into_iter().flatten() {
                parent[c.as_u64().unwrap() as usize] = Some(p);
            }
        }
        fn world(d: &Doc, n: usize, t: f64, parent: &[Option<usize>], memo: &mut [Option<DMat4>]) -> DMat4 {
            if let Some(m) = memo[n] {
                return m;
            }
            let local = d.local(n, t);
            let m = match parent[n] {
                Some(p) => world(d, p, t, parent, memo) * local,
                None => local,
            };
            memo[n] = Some(m);
            m
        }
        let mut memo = vec![None; n];
        (0..n).map(|k| world(self, k, t, &parent, &mut memo)).collect()
    }
}

/// A channel's value at `t`: held before the first and after the last key;
/// linear (spherical for rotations) or step between.
fn sample(times: &[f64], values: &[Vec<f64>], t: f64, interp: &str, rotation: bool) -> Vec<f64> {
    if t <= times[0] {
        return values[0].clone();
    }
    let last = times.len() - 1;
    if t >= times[last] {
        return values[last].clone();
    }
    let k = times.partition_point(|&x| x <= t) - 1;
    if interp == "STEP" {
        return values[k].clone();
    }
    let u = (t - times[k]) / (times[k + 1] - times[k]);
    let (a, b) = (&values[k], &values[k + 1]);
    if rotation {
        let qa = DQuat::from_xyzw(a[0], a[1], a[2], a[3]);
        let qb = DQuat::from_xyzw(b[0], b[1], b[2], b[3]);
        let q = qa.slerp(qb, u);
        return vec![q.x, q.y, q.z, q.w];
    }
    a.iter().zip(b).map(|(x, y)| x + u * (y - x)).collect()
}

/// The character as the oracle sees it: per step its world triangles, each
/// with the body part (joint node name) it belongs to.
struct Character {
    /// Per step, per triangle, its three world vertices.
    steps: Vec<Vec<[DVec3; 3]>>,
    /// Per triangle, its part's name.
    parts: Vec<String>,
}

/// The glTF file's one skinned mesh deformed at `times` and placed on
/// `path` (`[x, y, yaw]` per step): glTF (x, y, z) is vp4d (x, -z, y),
/// turned by yaw about z and moved to (x, y, 0).
fn character(doc: &Doc, times: &[f64], path: &[[f64; 3]]) -> Character {
    let (n, node) = doc.nodes().iter().enumerate().find(|(_, n)| n.get("skin").is_some()).unwrap();
    let skin = &doc.json["skins"][node["skin"].as_u64().unwrap() as usize];
    let joints: Vec<usize> = skin["joints"].as_array().unwrap().iter().map(|j| j.as_u64().unwrap() as usize).collect();
    let ibm: Vec<DMat4> = doc
        .read(skin["inverseBindMatrices"].as_u64().unwrap() as usize)
        .iter()
        .map(|m| DMat4::from_cols_slice(m))
        .collect();
    let mesh = &doc.json["meshes"][node["mesh"].as_u64().unwrap() as usize];
    let _ = n;
    let mut positions = Vec::new();
    let mut joint_of = Vec::new();
    let mut weight_of = Vec::new();
    let mut tris: Vec<[usize; 3]> = Vec::new();
    for p in mesh["primitives"].as_array().unwrap() {
        let base = positions.len();
        let attr = |k: &str| doc.read(p["attributes"][k].as_u64().unwrap() as usize);
        positions.extend(attr("POSITION").iter().map(|v| DVec3::new(v[0], v[1], v[2])));
        joint_of.extend(attr("JOINTS_0"));
        weight_of.extend(attr("WEIGHTS_0"));
        let idx: Vec<usize> =
            doc.read(p["indices"].as_u64().unwrap() as usize).concat().iter().map(|&i| i as usize).collect();
        tris.extend(idx.chunks(3).map(|c| [base + c[0], base + c[1], base + c[2]]));
    }
    // Normalised weights: each vertex's divided by their sum.
    let weights: Vec<Vec<f64>> = weight_of
        .iter()
        .map(|w| {
            let s: f64 = w.iter().sum();
            w.iter().map(|x| x / s).collect()
        })
        .collect();
    let names: Vec<String> = joints
        .iter()
        .enumerate()
        .map(|(j, &node)| doc.nodes()[node]["name"].as_str().map_or(format!("joint{j}"), str::to_string))
        .collect();
    let parts = tris
        .iter()
        .map(|t| {
            let mut sum = vec![0.0; joints.len()];
            for &v in t {
                for k in 0..4 {
                    sum[joint_of[v][k] as usize] += weights[v][k];
                }
            }
            let best = (0..sum.len()).fold(0, |b, j| if sum[j] > sum[b] { j } else { b });
            names[best].clone()
        })
        .collect();
    let steps = times
        .iter()
        .zip(path)
        .map(|(&t, &[x, y, yaw])| {
            let w = doc.worlds(t);
            let mats: Vec<DMat4> = joints.iter().zip(&ibm).map(|(&j, b)| w[j] * *b).collect();
            let (s, c) = yaw.sin_cos();
            let placed: Vec<DVec3> = positions
                .iter()
                .enumerate()
                .map(|(v, p)| {
                    let mut g = DVec4::ZERO;
                    for k in 0..4 {
                        g += weights[v][k] * (mats[joint_of[v][k] as usize] * p.extend(1.0));
                    }
                    let m = DVec3::new(g.x, -g.z, g.y);
                    DVec3::new(x + c * m.x - s * m.y, y + s * m.x + c * m.y, m.z)
                })
                .collect();
            tris.iter().map(|t| t.map(|i| placed[i])).collect()
        })
        .collect();
    Character { steps, parts }
}

// ------------------------------------------------------------ the ray cast

/// The twelve triangles of an axis-aligned box.
fn cuboid(lo: DVec3, hi: DVec3) -> Vec<[DVec3; 3]> {
    let c = |i: usize| DVec3::new([lo.x, hi.x][i & 1], [lo.y, hi.y][(i >> 1) & 1], [lo.z, hi.z][i >> 2]);
    let quads = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]];
    quads.iter().flat_map(|q| [[c(q[0]), c(q[1]), c(q[2])], [c(q[0]), c(q[2]), c(q[3])]]).collect()
}

/// Per part, the render pixels whose centre ray meets that part's front
/// faces first (the wall's faces hide), and the pixels too close to call
/// (a centre within 1e-6 of an edge, or two owners at nearly one depth).
fn ray_cast(ch: &Character, t: usize, wall: &[[DVec3; 3]], rays: &Pinhole) -> (Vec<(String, usize)>, usize) {
    let front: Vec<(usize, [DVec3; 3])> = ch.steps[t]
        .iter()
        .enumerate()
        .filter(|(_, v)| (v[1] - v[0]).cross(v[2] - v[0]).dot(rays.eye - v[0]) > 0.0)
        .map(|(k, v)| (k, *v))
        .collect();
    let mut counts: std::collections::BTreeMap<String, usize> = Default::default();
    let mut unsure = 0;
    // Only pixels the character's projected bounds cover can show it.
    let (mut lo, mut hi) = (glam::DVec2::INFINITY, glam::DVec2::NEG_INFINITY);
    for p in ch.steps[t].iter().flatten() {
        let q = rays.project(*p);
        lo = lo.min(q);
        hi = hi.max(q);
    }
    let cols = (lo.x.floor().max(0.0) as usize)..((hi.x.ceil() as usize + 1).min(rays.w));
    let rows = (lo.y.floor().max(0.0) as usize)..((hi.y.ceil() as usize + 1).min(rays.h));
    for j in rows {
        for i in cols.clone() {
            let d = rays.dir(i, j);
            let mut hits: Vec<(f64, Option<usize>, f64)> = wall
                .iter()
                .filter_map(|v| hit(rays.eye, d, v).map(|(z, m)| (z, None, m)))
                .chain(front.iter().filter_map(|(k, v)| hit(rays.eye, d, v).map(|(z, m)| (z, Some(*k), m))))
                .filter(|h| h.0 >= vp4d::coverage::DEFAULT_NEAR)
                .collect();
            hits.sort_by(|a, b| a.0.total_cmp(&b.0));
            let Some(&(z, owner, margin)) = hits.first() else { continue };
            if margin < 1e-6 || hits.get(1).is_some_and(|h| h.1 != owner && h.0 - z <= 1e-5 * z) {
                unsure += 1;
            }
            if let Some(k) = owner {
                *counts.entry(ch.parts[k].clone()).or_default() += 1;
            }
        }
    }
    (counts.into_iter().collect(), unsure)
}

// ------------------------------------------------------------ the tests

const STEP: f64 = 0.25;
const HORIZON: usize = 10;
const OFFSET: f64 = 0.4;
/// Render scale of the comparisons: 400 x 300 pixels.
const SCALE: f64 = 0.1;

/// A path past a wall: east along y = 6, turning as it goes.
fn path() -> Vec<[f64; 3]> {
    (0..HORIZON).map(|k| [3.0 + 0.3 * k as f64, 6.0 + 0.05 * k as f64, 0.1 * k as f64]).collect()
}

/// The composed scenario: a 12 x 12 m height map with a 1.2 m wall at
/// x = 6..7, y = 3..5, the character from its own file, looped from
/// `OFFSET` s, on `path()`, and a native drone.
fn scenario(file: &std::path::Path, dir: &std::path::Path) -> Scenario {
    let mut heights = vec![vec![0.0; 12]; 12];
    for row in heights.iter_mut().skip(6).take(1) {
        for h in row.iter_mut().skip(3).take(2) {
            *h = 1.2;
        }
    }
    let s = json!({
        "format": "vp4d-scenario", "version": 1, "name": "walk",
        "time": {"horizon": HORIZON, "step": STEP},
        "height_map": {"cell_size": 1.0, "origin": [0.0, 0.0], "heights": heights},
        "actors": [{"file": file, "loop": true, "time_offset": OFFSET, "safety_radius": 0.5, "trajectory": path()}],
        "drones": [{"start": [6.0, 1.0, 2.0, 1.6], "camera": {"focal_px": 2000.0, "width": 4000, "height": 3000, "tilt": 1.3},
                    "limits": {"max_speed": 1.5, "max_yaw_rate": 0.8}}],
    });
    let p = dir.join("walk.json");
    std::fs::write(&p, serde_json::to_string(&s).unwrap()).unwrap();
    Scenario::load(&p).unwrap_or_else(|e| panic!("{e}"))
}

/// Camera poses looking at the character at step `t` from around it, the
/// first from behind the wall.
fn poses(ch: &Character, t: usize) -> Vec<DronePose> {
    let (lo, hi) =
        ch.steps[t].iter().flatten().fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(a, b), &p| (a.min(p), b.max(p)));
    let centre = 0.5 * (lo + hi);
    let around = [(0.4f64, 3.5, 2.5), (2.2, 4.5, 1.2), (3.6, 3.0, 3.0)]
        .iter()
        .map(|&(angle, dist, z)| (centre.truncate() + dist * glam::DVec2::new(angle.cos(), angle.sin()), z));
    // Behind the wall (x 6..7, y 3..5, 1.2 m): it hides the legs.
    std::iter::once((glam::DVec2::new(7.6, 3.4), 1.4))
        .chain(around)
        .map(|(eye, z)| {
            let to = centre.truncate() - eye;
            DronePose::new(eye.x, eye.y, z, to.y.atan2(to.x))
        })
        .collect()
}

/// The tilt that points the optical axis from `pose` at `target`.
fn tilt_to(pose: &DronePose, target: DVec3) -> f64 {
    let d = target - DVec3::new(pose.x, pose.y, pose.z);
    d.truncate().length().atan2(-d.z)
}

fn check_character(name: &str) {
    let Some(dir) = assets() else { return };
    let file = dir.join(name);
    let tmp = tempfile::tempdir().unwrap();
    let s = scenario(&file, tmp.path());
    let w = &s.world;
    let doc = Doc::load(&file);
    // The clip's time range, for the loop.
    let mut range = (f64::INFINITY, f64::NEG_INFINITY);
    for anim in doc.json["animations"].as_array().unwrap() {
        for sm in anim["samplers"].as_array().unwrap() {
            let t = doc.read(sm["input"].as_u64().unwrap() as usize).concat();
            range = (range.0.min(t[0]), range.1.max(*t.last().unwrap()));
        }
    }
    let times: Vec<f64> = (0..HORIZON)
        .map(|k| {
            let t = OFFSET + k as f64 * STEP;
            range.0 + (t - range.0).rem_euclid(range.1 - range.0)
        })
        .collect();
    assert!(times.iter().any(|&t| t < OFFSET), "{name}: the path outlasts the clip, so the loop is exercised");
    let ch = character(&doc, &times, &path());
    let actor = &w.actors()[0];
    // Every deformed vertex where the oracle puts it.
    for t in [0, 3, HORIZON - 1] {
        let mut ours: Vec<[DVec3; 3]> = (0..actor.faces().len()).flat_map(|f| actor.world_triangles(f, t)).collect();
        let mut theirs: Vec<[DVec3; 3]> =
            ch.steps[t].iter().copied().filter(|v| (v[1] - v[0]).cross(v[2] - v[0]).length() > 1e-12).collect();
        let key = |v: &[DVec3; 3]| [v[0].x, v[0].y, v[0].z, v[1].x, v[2].x];
        ours.sort_by(|a, b| key(a).partial_cmp(&key(b)).unwrap());
        theirs.sort_by(|a, b| key(a).partial_cmp(&key(b)).unwrap());
        assert_eq!(ours.len(), theirs.len(), "{name} t = {t}: triangle count");
        let worst =
            ours.iter().zip(&theirs).flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[k]).length())).fold(0.0, f64::max);
        assert!(worst < 1e-6, "{name} t = {t}: a deformed vertex is {worst} m from the oracle's");
    }
    // One face per part, named and sized like the oracle's.
    let mut oracle_parts: Vec<String> = ch.parts.clone();
    oracle_parts.sort();
    oracle_parts.dedup();
    let names: Vec<String> = (0..actor.faces().len()).map(|f| actor.face_name(f).unwrap().to_string()).collect();
    let mut sorted = names.clone();
    sorted.sort();
    assert_eq!(sorted, oracle_parts, "{name}: one face per joint that has triangles");
    let wall = cuboid(DVec3::new(6.0, 3.0, 0.0), DVec3::new(7.0, 5.0, 1.2));
    let mut hidden = 0;
    let engines: Vec<(Renderer, CoverageEngine)> = [Renderer::Fast, Renderer::Reference]
        .into_iter()
        .map(|renderer| {
            let options = CoverageOptions { renderer, render_scale: Some(SCALE), ..Default::default() };
            (renderer, CoverageEngine::new(w, options).unwrap())
        })
        .collect();
    for t in [1, 6] {
        for pose in poses(&ch, t) {
            let (lo, hi) = ch.steps[t]
                .iter()
                .flatten()
                .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(a, b), &p| (a.min(p), b.max(p)));
            let cam = Camera::new(2000.0, 4000, 3000, tilt_to(&pose, 0.5 * (lo + hi)));
            let rays = Pinhole::new(&cam, &pose, SCALE);
            let (oracle, unsure) = ray_cast(&ch, t, &wall, &rays);
            let (bare, _) = ray_cast(&ch, t, &[], &rays);
            let seen: usize = oracle.iter().map(|p| p.1).sum();
            hidden += bare.iter().map(|p| p.1).sum::<usize>() - seen;
            assert!(seen > 150, "{name} t = {t}: the pose sees the character ({seen} pixels)");
            for (renderer, engine) in &engines {
                let img = engine.query(&cam, &pose, t).unwrap();
                let mut off = 0usize;
                let show = std::env::var_os("VP4D_SHOW_PARTS").is_some();
                for (f, part) in names.iter().enumerate() {
                    let ours = (img.face_pixels(0, f) / img.pixel_weight()).round() as usize;
                    let theirs = oracle.iter().find(|p| &p.0 == part).map_or(0, |p| p.1);
                    off += ours.abs_diff(theirs);
                    if show && (ours > 0 || theirs > 0) {
                        eprintln!(
                            "{name} {renderer:?} t={t} pose=({:.2},{:.2},{:.2}) {part}: vp4d {ours} oracle {theirs}",
                            pose.x, pose.y, pose.z
                        );
                    }
                }
                if show {
                    eprintln!("{name} {renderer:?} t={t}: {seen} px, {off} differ, {unsure} too close to call");
                }
                assert!(
                    off <= unsure,
                    "{name} {renderer:?} t = {t} pose {pose:?}: {off} pixels differ from the ray cast over {seen} \
                     ({unsure} too close to call)"
                );
                // The areas the PPA divides by are the deformed step's.
                let area: f64 = (0..names.len()).map(|f| actor.face_area(f, t)).sum();
                let oracle_area: f64 =
                    ch.steps[t].iter().map(|v| 0.5 * (v[1] - v[0]).cross(v[2] - v[0]).length()).sum();
                assert!(
                    (area - oracle_area).abs() < 1e-6 * oracle_area,
                    "{name}: deformed area {area} vs {oracle_area}"
                );
                // PPA divides by the step's own deformed area, not step 0's:
                // checked on every face this view sees.
                // (Some of those faces' areas differ from step 0's by far
                // more than the tolerance, so step 0's areas would fail it.)
                let mut stretched = 0;
                for f in (0..names.len()).filter(|&f| img.face_pixels(0, f) > 0.0) {
                    let want = img.face_pixels(0, f) / actor.face_area(f, t);
                    assert!((img.ppa(f) - want).abs() <= 1e-12 * want, "{name} t = {t}: PPA of face {f}");
                    let (a, a0) = (actor.face_area(f, t), actor.face_area(f, 0));
                    stretched += ((a - a0).abs() > 1e-6 * a0) as usize;
                }
                assert!(stretched > 0, "{name} t = {t}: some seen part changes area with the pose");
            }
        }
    }
    assert!(hidden > 0, "{name}: the wall hides part of the character in some view");
}

#[test]
fn cesium_man_pixels_per_body_part_equal_an_independent_skinning_and_ray_cast() {
    check_character("CesiumMan.gltf");
}

#[test]
fn rigged_figure_pixels_per_body_part_equal_an_independent_skinning_and_ray_cast() {
    check_character("RiggedFigure.gltf");
}

#[test]
fn cameras_gltf_loads_its_perspective_camera_as_a_drone_and_warns_of_the_orthographic_one() {
    let Some(dir) = assets() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let yaml = tmp.path().join("cameras.yaml");
    let file = dir.join("Cameras.gltf");
    std::fs::write(
        &yaml,
        format!("format: vp4d-scenario\nversion: 1\nset: {{file: {}}}\nactors: [{{node: node0}}]\n", file.display()),
    )
    .unwrap();
    let s = Scenario::load(&yaml).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.world.drones().len(), 1);
    assert_eq!(s.warnings.len(), 1, "{:?}", s.warnings);
    assert!(s.warnings[0].contains("nodes[2]") && s.warnings[0].contains("orthographic"), "{:?}", s.warnings);
    // The CLI says it on stderr and `validate` lists it.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_vp4d")).arg("validate").arg(&yaml).output().unwrap();
    assert!(out.status.success());
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("warning") && stdout.contains("orthographic"), "{stdout}");
    assert_eq!(stderr.matches("warning: ").count(), 1, "{stderr}");
}

#[test]
fn a_scene_composed_from_a_set_file_a_character_file_and_native_drones_round_trips() {
    let Some(dir) = assets() else { return };
    let tmp = tempfile::tempdir().unwrap();
    // The set from Cameras.gltf (its quad, now set geometry: the actor list
    // names none of its nodes), CesiumMan from its own file on a path, a
    // scene camera and a native drone.
    let traj: Vec<[f64; 3]> = (0..6).map(|k| [0.5 + 0.2 * k as f64, -1.0, 0.0]).collect();
    let s = json!({
        "format": "vp4d-scenario", "version": 1, "name": "composed",
        "time": {"horizon": 6, "step": 0.5},
        "set": {"file": dir.join("Cameras.gltf")},
        "actors": [{"name": "walker", "file": dir.join("CesiumMan.gltf"), "loop": true, "trajectory": traj}],
        "drones": [{"camera": "node1"},
                   {"name": "native", "start": [3.0, 3.0, 2.0, 0.0], "camera": {"focal_px": 1000.0, "width": 800, "height": 600, "tilt": 1.2},
                    "limits": {"max_speed": 1.5, "max_yaw_rate": 0.8}}],
    });
    let p = tmp.path().join("composed.json");
    std::fs::write(&p, serde_json::to_string(&s).unwrap()).unwrap();
    let sc = Scenario::load(&p).unwrap_or_else(|e| panic!("{e}"));
    let w = &sc.world;
    assert_eq!(w.set().meshes().len(), 1, "the quad is set geometry");
    assert_eq!(w.actors().len(), 1);
    assert!(w.actors()[0].deforms());
    assert_eq!(w.actors()[0].faces().len(), 19, "CesiumMan's 19 joints all have triangles");
    assert_eq!(w.drones().iter().map(|d| d.name.as_str()).collect::<Vec<_>>(), ["node1", "native"]);
    // The file's other camera (node2) is no drone here: said once. CesiumMan's
    // weights are said too.
    let cams: Vec<&String> = sc.warnings.iter().filter(|w| w.contains("camera")).collect();
    assert_eq!(cams.len(), 1, "{:?}", sc.warnings);
    assert!(cams[0].contains("nodes[2]") && cams[0].contains("do not name"), "{:?}", sc.warnings);
    assert!(sc.warnings.iter().any(|w| w.contains("210 vertices' skin weights")), "{:?}", sc.warnings);
    for (k, pose) in w.actors()[0].trajectory().iter().enumerate() {
        assert!((pose.x - traj[k][0]).abs() < 1e-12 && (pose.y - traj[k][1]).abs() < 1e-12);
    }
    // Written out and read back: the same world.
    let back = tmp.path().join("back.yaml");
    sc.save_native(&back).unwrap();
    let again = Scenario::load(&back).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(again.world.actors()[0].shape(), w.actors()[0].shape());
    assert_eq!(again.world.drones(), w.drones());
    assert_eq!(again.world.set().meshes().len(), 1);
}
