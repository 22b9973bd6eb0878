//! A small glTF 2.0 writer for the tests: JSON built with serde_json and
//! one binary buffer, written as `.glb` or as `.gltf` + external `.bin`.
//! Fields are public so that a test can corrupt any of them.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use serde_json::{Value, json};

/// A tetrahedron's vertices in glTF's frame (y up), 2 m high, and its
/// triangles wound outwards: the tests' smallest closed mesh.
pub const TETRA: [[f32; 3]; 4] = [[-0.5, 0.0, -0.5], [0.5, 0.0, -0.5], [0.0, 0.0, 0.5], [0.0, 2.0, 0.0]];
/// [`TETRA`]'s triangles.
pub const TETRA_TRIS: [[u32; 3]; 4] = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]];

/// Standard base64 with padding (RFC 4648), for data URIs.
pub fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in bytes.chunks(3) {
        let n =
            (u32::from(c[0]) << 16) | (u32::from(*c.get(1).unwrap_or(&0)) << 8) | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            s.push(if k <= c.len() { A[((n >> (18 - 6 * k)) & 63) as usize] as char } else { '=' });
        }
    }
    s
}

/// glTF primitive modes.
pub const TRIANGLES: u32 = 4;
/// `LINES`.
pub const LINES: u32 = 1;

/// A document under construction.
#[derive(Clone, Default)]
pub struct Gltf {
    pub nodes: Vec<Value>,
    pub meshes: Vec<Value>,
    pub accessors: Vec<Value>,
    pub views: Vec<Value>,
    pub animations: Vec<Value>,
    pub cameras: Vec<Value>,
    pub skins: Vec<Value>,
    /// Root nodes of scene 0; all parentless nodes when `None`.
    pub roots: Option<Vec<usize>>,
    pub scene_extras: Option<Value>,
    pub bin: Vec<u8>,
    /// `buffers[0].byteLength` when set (else the real length).
    pub claimed_buffer_length: Option<usize>,
}

impl Gltf {
    pub fn new() -> Gltf {
        Gltf::default()
    }

    fn view(&mut self, bytes: &[u8]) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.views.push(json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len()}));
        self.views.len() - 1
    }

    /// An accessor of f32 values, `kind` "SCALAR", "VEC3", "VEC4", "MAT4".
    pub fn floats(&mut self, data: &[f32], kind: &str) -> usize {
        let n = match kind {
            "SCALAR" => 1,
            "VEC2" => 2,
            "VEC3" => 3,
            "VEC4" => 4,
            "MAT4" => 16,
            _ => panic!("kind {kind}"),
        };
        let bytes: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes);
        let mut acc = json!({"bufferView": view, "componentType": 5126, "count": data.len() / n, "type": kind});
        if kind == "VEC3" && !data.is_empty() {
            // POSITION accessors need min and max (of the finite values:
            // JSON has no NaN, and a test may plant one in the buffer).
            let mut lo = [0.0f32; 3];
            let mut hi = [0.0f32; 3];
            for c in data.chunks(3) {
                for k in 0..3 {
                    if c[k].is_finite() {
                        lo[k] = lo[k].min(c[k]);
                        hi[k] = hi[k].max(c[k]);
                    }
                }
            }
            acc["min"] = json!(lo);
            acc["max"] = json!(hi);
        }
        self.accessors.push(acc);
        self.accessors.len() - 1
    }

    /// An accessor of raw little-endian bytes: `component` is the glTF
    /// componentType (5121 u8, 5123 u16, ...).
    pub fn raw(&mut self, bytes: &[u8], component: u32, count: usize, kind: &str) -> usize {
        let view = self.view(bytes);
        self.accessors.push(json!({"bufferView": view, "componentType": component, "count": count, "type": kind}));
        self.accessors.len() - 1
    }

    /// An accessor of u32 indices.
    pub fn indices(&mut self, data: &[u32]) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes);
        self.accessors.push(json!({"bufferView": view, "componentType": 5125, "count": data.len(), "type": "SCALAR"}));
        self.accessors.len() - 1
    }

    /// A mesh of one primitive.
    pub fn mesh(&mut self, positions: &[[f32; 3]], triangles: &[[u32; 3]], mode: u32) -> usize {
        let p: Vec<f32> = positions.iter().flatten().copied().collect();
        let pos = self.floats(&p, "VEC3");
        let idx: Vec<u32> = triangles.iter().flatten().copied().collect();
        let ind = self.indices(&idx);
        self.meshes.push(json!({"primitives": [{"attributes": {"POSITION": pos}, "indices": ind, "mode": mode}]}));
        self.meshes.len() - 1
    }

    /// A node from its JSON (name, mesh, camera, children, translation, rotation, scale, extras, ...).
    pub fn node(&mut self, v: Value) -> usize {
        self.nodes.push(v);
        self.nodes.len() - 1
    }

    /// A perspective camera.
    pub fn camera(&mut self, yfov: f32, aspect: Option<f32>) -> usize {
        let mut p = json!({"yfov": yfov, "znear": 0.1});
        if let Some(a) = aspect {
            p["aspectRatio"] = json!(a);
        }
        self.cameras.push(json!({"type": "perspective", "perspective": p}));
        self.cameras.len() - 1
    }

    /// An animation of one channel: `path` translation | rotation | scale | weights.
    pub fn animate(&mut self, node: usize, path: &str, interp: &str, times: &[f32], values: &[f32]) {
        let kind = match path {
            "rotation" => "VEC4",
            "weights" => "SCALAR",
            _ => "VEC3",
        };
        let input = self.floats(times, "SCALAR");
        self.accessors[input]["min"] = json!([times[0]]);
        self.accessors[input]["max"] = json!([times[times.len() - 1]]);
        let output = self.floats(values, kind);
        self.animations.push(json!({
            "channels": [{"sampler": 0, "target": {"node": node, "path": path}}],
            "samplers": [{"input": input, "output": output, "interpolation": interp}],
        }));
    }

    pub fn json(&self, uri: Option<&str>) -> Value {
        let roots: Vec<usize> = self.roots.clone().unwrap_or_else(|| {
            let mut child = vec![false; self.nodes.len()];
            for n in &self.nodes {
                if let Some(c) = n.get("children").and_then(Value::as_array) {
                    for i in c {
                        child[i.as_u64().unwrap() as usize] = true;
                    }
                }
            }
            (0..self.nodes.len()).filter(|&i| !child[i]).collect()
        });
        let mut scene = json!({"nodes": roots});
        if let Some(e) = &self.scene_extras {
            scene["extras"] = e.clone();
        }
        let mut buffer = json!({"byteLength": self.claimed_buffer_length.unwrap_or(self.bin.len())});
        if let Some(u) = uri {
            buffer["uri"] = json!(u);
        }
        let mut root = json!({
            "asset": {"version": "2.0", "generator": "vp4d tests"},
            "scene": 0,
            "scenes": [scene],
            "nodes": self.nodes,
        });
        for (key, list) in [
            ("meshes", &self.meshes),
            ("accessors", &self.accessors),
            ("bufferViews", &self.views),
            ("animations", &self.animations),
            ("cameras", &self.cameras),
            ("skins", &self.skins),
        ] {
            if !list.is_empty() {
                root[key] = json!(list);
            }
        }
        if !self.bin.is_empty() || self.claimed_buffer_length.is_some() {
            root["buffers"] = json!([buffer]);
        }
        root
    }

    /// The binary glTF container.
    pub fn to_glb(&self) -> Vec<u8> {
        let mut js = serde_json::to_vec(&self.json(None)).unwrap();
        while !js.len().is_multiple_of(4) {
            js.push(b' ');
        }
        let mut bin = self.bin.clone();
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let total = 12 + 8 + js.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(js.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&js);
        if !bin.is_empty() {
            out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
            out.extend_from_slice(b"BIN\0");
            out.extend_from_slice(&bin);
        }
        out
    }

    /// Writes `dir/name.glb`.
    pub fn write_glb(&self, dir: &Path, name: &str) -> PathBuf {
        let p = dir.join(format!("{name}.glb"));
        std::fs::write(&p, self.to_glb()).unwrap();
        p
    }

    /// Writes `dir/name.gltf` and its buffer `dir/name.bin`.
    pub fn write_gltf(&self, dir: &Path, name: &str) -> PathBuf {
        let bin = format!("{name}.bin");
        std::fs::write(dir.join(&bin), &self.bin).unwrap();
        let p = dir.join(format!("{name}.gltf"));
        std::fs::write(&p, serde_json::to_vec_pretty(&self.json(Some(&bin))).unwrap()).unwrap();
        p
    }
}
