//! The plan as glTF 2.0: one animated camera node per drone, sampled from
//! the flyable trajectory, optionally with the scene it flies in.
//!
//! Conventions:
//! - Axes: glTF is Y-up, so vp4d `(x, y, z)` is glTF `(x, -z, y)`, as the
//!   loader reads scenes (`scenario::gltf`), and Blender's importer turns it
//!   back into Blender's (and vp4d's) Z-up frame.
//! - A camera node looks down its local -Z with +Y up in the image; its
//!   translation and rotation are keyed at every sample (`LINEAR`, times in
//!   seconds), its rest pose is the first sample, and its `perspective`
//!   camera has the drone's vertical field of view and aspect ratio.
//! - With the scene, every node says its role in `extras.vp4d.role`
//!   (`drone`, `actor`, `set`), so that vp4d reads the file back as the
//!   same world. Each actor is a mesh of its step-0 triangles in world
//!   coordinates with one morph target per step (the step's triangles minus
//!   step 0's) and a `STEP` weights channel that switches target `k` on at
//!   step `k`'s time: every shape, rigid or deforming, is written alike and
//!   exactly. The set is one static mesh (height-map boxes and set meshes).
//! - Positions are stored as glTF's 32-bit floats (sub-millimetre over
//!   kilometres), times as seconds.

use glam::{DMat3, DQuat, DVec3};
use serde_json::{Value, json};

use crate::export::samples::ExportDrone;
use crate::export::usd::{camera_axes, set_triangles};
use crate::flight::smooth::Sample;
use crate::world::{Camera, World};

/// One drone for [`gltf`]: its samples and camera.
#[derive(Debug, Clone, Copy)]
pub struct GltfDrone<'a> {
    /// The samples, name and index.
    pub drone: ExportDrone<'a>,
    /// Its camera.
    pub camera: Camera,
}

/// A vp4d point in glTF's axes.
fn to_gltf(p: DVec3) -> [f32; 3] {
    [p.x as f32, p.z as f32, -p.y as f32]
}

/// The camera's orientation in glTF's axes: its local X, Y, Z are the
/// image's right, the image's up and backwards.
pub fn camera_rotation(s: &Sample) -> DQuat {
    let [right, up, forward] = camera_axes(s);
    let axes = |v: DVec3| DVec3::new(v.x, v.z, -v.y);
    DQuat::from_mat3(&DMat3::from_cols(axes(right), axes(up), axes(-forward))).normalize()
}

/// The binary buffer and its views and accessors, grown as data is added.
#[derive(Default)]
struct Buffer {
    bytes: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Buffer {
    /// Adds `values` (floats, `width` per element) as an accessor of
    /// `kind`; returns its index. `bounds` writes min and max (POSITION
    /// and animation inputs need them).
    fn floats(&mut self, values: &[f32], width: usize, kind: &str, bounds: bool) -> usize {
        while !self.bytes.len().is_multiple_of(4) {
            self.bytes.push(0);
        }
        let offset = self.bytes.len();
        for v in values {
            self.bytes.extend_from_slice(&v.to_le_bytes());
        }
        self.views.push(json!({"buffer": 0, "byteOffset": offset, "byteLength": values.len() * 4}));
        let mut acc = json!({
            "bufferView": self.views.len() - 1,
            "componentType": 5126,
            "count": values.len() / width,
            "type": kind,
        });
        if bounds && !values.is_empty() {
            let (mut lo, mut hi) = (vec![f32::INFINITY; width], vec![f32::NEG_INFINITY; width]);
            for e in values.chunks_exact(width) {
                for k in 0..width {
                    lo[k] = lo[k].min(e[k]);
                    hi[k] = hi[k].max(e[k]);
                }
            }
            acc["min"] = json!(lo);
            acc["max"] = json!(hi);
        }
        self.accessors.push(acc);
        self.accessors.len() - 1
    }
}

/// The glTF document (JSON) and its binary buffer. [`to_gltf_text`] and
/// [`to_glb`] package them.
pub fn gltf(world: &World, drones: &[GltfDrone], scene: bool) -> (Value, Vec<u8>) {
    let mut buf = Buffer::default();
    let (mut nodes, mut cameras, mut meshes) = (Vec::new(), Vec::new(), Vec::new());
    let (mut channels, mut samplers) = (Vec::new(), Vec::new());
    for d in drones {
        let c = &d.camera;
        let yfov = 2.0 * (c.height as f64 / (2.0 * c.focal_px)).atan();
        cameras.push(json!({
            "type": "perspective",
            "perspective": {"yfov": yfov, "aspectRatio": c.width as f64 / c.height as f64, "znear": 0.1, "zfar": 100000.0},
        }));
        let samples = d.drone.samples;
        let first = samples.first().copied().unwrap_or_default();
        let (t0, r0) = (to_gltf(first.position()), camera_rotation(&first));
        let node = nodes.len();
        nodes.push(json!({
            "name": d.drone.name,
            "camera": cameras.len() - 1,
            "translation": t0,
            "rotation": [r0.x, r0.y, r0.z, r0.w],
            "extras": {"vp4d": {"role": "drone", "drone": d.drone.drone, "image": [c.width, c.height]}},
        }));
        if samples.is_empty() {
            continue;
        }
        let times: Vec<f32> = samples.iter().map(|s| s.t as f32).collect();
        let input = buf.floats(&times, 1, "SCALAR", true);
        let positions: Vec<f32> = samples.iter().flat_map(|s| to_gltf(s.position())).collect();
        // q and -q are the same rotation: each key takes the sign nearer
        // the last, so that an interpolating reader turns the short way.
        let mut last = DQuat::IDENTITY;
        let rotations: Vec<f32> = samples
            .iter()
            .flat_map(|s| {
                let mut q = camera_rotation(s);
                if q.dot(last) < 0.0 {
                    q = -q;
                }
                last = q;
                [q.x as f32, q.y as f32, q.z as f32, q.w as f32]
            })
            .collect();
        for (path, output) in [
            ("translation", buf.floats(&positions, 3, "VEC3", false)),
            ("rotation", buf.floats(&rotations, 4, "VEC4", false)),
        ] {
            samplers.push(json!({"input": input, "output": output, "interpolation": "LINEAR"}));
            channels.push(json!({"sampler": samplers.len() - 1, "target": {"node": node, "path": path}}));
        }
    }
    if scene {
        let horizon = world.time().horizon;
        let step = world.time().step;
        // A reader samples step k at k * step in its own precision: keyed at
        // the float at or just before it, a STEP channel has switched by then.
        let times: Vec<f32> = (0..horizon)
            .map(|t| {
                let exact = t as f64 * step;
                let f = exact as f32;
                if f as f64 > exact { f.next_down() } else { f }
            })
            .collect();
        let input = (horizon > 1).then(|| buf.floats(&times, 1, "SCALAR", true));
        for actor in world.actors() {
            let at = |t: usize| -> Vec<DVec3> {
                (0..actor.faces().len()).flat_map(|f| actor.world_triangles(f, t)).flatten().collect()
            };
            let base = at(0);
            let position: Vec<f32> = base.iter().flat_map(|&p| to_gltf(p)).collect();
            let pos = buf.floats(&position, 3, "VEC3", true);
            let mut targets = Vec::new();
            for t in 1..horizon {
                let delta: Vec<f32> = at(t).iter().zip(&base).flat_map(|(&p, &q)| to_gltf(p - q)).collect();
                targets.push(json!({"POSITION": buf.floats(&delta, 3, "VEC3", true)}));
            }
            let mut mesh = json!({"name": actor.name(), "primitives": [{"attributes": {"POSITION": pos}, "mode": 4}]});
            if !targets.is_empty() {
                mesh["primitives"][0]["targets"] = json!(targets);
                mesh["weights"] = json!(vec![0.0; targets.len()]);
            }
            meshes.push(mesh);
            nodes.push(json!({"name": actor.name(), "mesh": meshes.len() - 1, "extras": {"vp4d": {"role": "actor"}}}));
            if let Some(input) = input {
                // Step k shows target k (k >= 1): one weight on, the others off.
                let weights: Vec<f32> =
                    (0..horizon).flat_map(|t| (1..horizon).map(move |k| (k == t) as u8 as f32)).collect();
                let output = buf.floats(&weights, 1, "SCALAR", false);
                samplers.push(json!({"input": input, "output": output, "interpolation": "STEP"}));
                channels.push(
                    json!({"sampler": samplers.len() - 1, "target": {"node": nodes.len() - 1, "path": "weights"}}),
                );
            }
        }
        let set = set_triangles(world);
        if !set.is_empty() {
            let position: Vec<f32> = set.iter().flatten().flat_map(|&p| to_gltf(p)).collect();
            let pos = buf.floats(&position, 3, "VEC3", true);
            meshes.push(json!({"name": "set", "primitives": [{"attributes": {"POSITION": pos}, "mode": 4}]}));
            nodes.push(json!({"name": "set", "mesh": meshes.len() - 1, "extras": {"vp4d": {"role": "set"}}}));
        }
    }
    let mut doc = json!({
        "asset": {"version": "2.0", "generator": format!("vp4d {}", env!("CARGO_PKG_VERSION"))},
        "scene": 0,
        "scenes": [{
            "name": world.name(),
            "nodes": (0..nodes.len()).collect::<Vec<_>>(),
            // The plan's step and grid, so that vp4d reads the same time and lattice back.
            "extras": {"vp4d": {"step": world.time().step, "cell_size": world.map().cell_size()}},
        }],
        "nodes": nodes,
        "cameras": cameras,
    });
    if !meshes.is_empty() {
        doc["meshes"] = json!(meshes);
    }
    if !channels.is_empty() {
        doc["animations"] = json!([{"name": "flight", "channels": channels, "samplers": samplers}]);
    }
    if !buf.bytes.is_empty() {
        while !buf.bytes.len().is_multiple_of(4) {
            buf.bytes.push(0);
        }
        doc["buffers"] = json!([{"byteLength": buf.bytes.len()}]);
        doc["bufferViews"] = json!(buf.views);
        doc["accessors"] = json!(buf.accessors);
    }
    (doc, buf.bytes)
}

/// A `.gltf`: the JSON with the buffer inline as a base64 data URI.
pub fn to_gltf_text(mut doc: Value, bytes: &[u8]) -> String {
    if let Some(b) = doc.get_mut("buffers").and_then(|b| b.get_mut(0)) {
        b["uri"] = json!(format!("data:application/octet-stream;base64,{}", base64(bytes)));
    }
    serde_json::to_string_pretty(&doc).expect("plain data") + "\n"
}

/// A `.glb`: the binary container (header, JSON chunk, BIN chunk); `None`
/// past the 4 GiB its 32-bit lengths can say (a `.gltf` has no such limit).
pub fn to_glb(doc: &Value, bytes: &[u8]) -> Option<Vec<u8>> {
    let mut json = serde_json::to_vec(doc).expect("plain data");
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let total = 12 + 8 + json.len() + if bytes.is_empty() { 0 } else { 8 + bytes.len() };
    u32::try_from(total).ok()?;
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    if !bytes.is_empty() {
        out.extend_from_slice(&(bytes.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(bytes);
    }
    Some(out)
}

/// Standard base64 with padding (RFC 4648).
fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648() {
        for (text, want) in [("", ""), ("f", "Zg=="), ("fo", "Zm8="), ("foo", "Zm9v"), ("foobar", "Zm9vYmFy")] {
            assert_eq!(base64(text.as_bytes()), want);
        }
    }

    #[test]
    fn the_camera_looks_along_the_yaw_and_pitch_in_gltf_axes() {
        let s = Sample { yaw: 0.9, pitch: 0.3, ..Default::default() };
        let q = camera_rotation(&s);
        let forward = q * DVec3::NEG_Z;
        let want = to_gltf(DVec3::new(0.3f64.cos() * 0.9f64.cos(), 0.3f64.cos() * 0.9f64.sin(), -0.3f64.sin()));
        for k in 0..3 {
            assert!((forward[k] - want[k] as f64).abs() < 1e-6, "{forward} vs {want:?}");
        }
        assert!((q * DVec3::Y).y > 0.0, "the image's up is up (glTF +Y)");
        assert!((q * DVec3::X).y.abs() < 1e-12, "level: no roll");
    }

    #[test]
    fn a_glb_is_a_header_a_json_chunk_and_a_bin_chunk() {
        let glb = to_glb(&json!({"asset": {"version": "2.0"}}), &[1, 2, 3, 4]).unwrap();
        let word = |at: usize| u32::from_le_bytes(glb[at..at + 4].try_into().unwrap()) as usize;
        assert_eq!(&glb[..4], b"glTF");
        assert_eq!((word(4), word(8)), (2, glb.len()));
        let json_len = word(12);
        assert_eq!(&glb[16..20], b"JSON");
        assert!(json_len.is_multiple_of(4));
        let doc: Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
        assert_eq!(doc["asset"]["version"], "2.0");
        let bin = 20 + json_len;
        assert_eq!((word(bin), &glb[bin + 4..bin + 8]), (4, &b"BIN\0"[..]));
        assert_eq!(&glb[bin + 8..], &[1, 2, 3, 4]);
    }
}
