//! Table-driven tests of bad scenario inputs: every case must come back as an
//! `Err` (never a panic) of the expected kind, naming the expected field path,
//! with the bad value and the reason in its Display text, and naming the file
//! for file inputs.
//!
//! All cases run in one loop and every failure is reported at once.
//!
//! The GreedyPerspectives corpus is read from `VP4D_CORPUS` or, by default,
//! `../shared/corpus/greedy-perspectives` next to the crate.

mod common;
#[path = "common/gltf_writer.rs"]
mod gltf_writer;

use gltf_writer::base64;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use vp4d::ErrorKind::{self, Invalid, Io, Parse, TooLarge, Unsupported};
use vp4d::cluster::colmap;
use vp4d::scenario::{Format, gp};
use vp4d::{Error, Scenario};

// ---------------------------------------------------------------------------
// Fixtures
// ---------------------------------------------------------------------------

/// A small valid native scenario: 6 x 6 cells of 1 m with a 4 m block on cells
/// (2..=3, 2..=3), one box actor walking along y, one drone at 3 m in the far corner.
/// `{MAP}` is replaced by the height-map source.
const YAML_TEMPLATE: &str = r"# A small valid native scenario.
format: vp4d-scenario
version: 1
name: tiny
time:
  horizon: 3
  step: 0.5
height_map:
  cell_size: 1.0
{MAP}
actors:
  - name: walker
    shape:
      type: box
      length: 1.0
      width: 1.0
      height: 2.0
    trajectory:
      - [1.5, 1.5, 0.0]
      - [1.5, 2.5, 0.0]
      - [1.5, 3.5, 0.0]
    safety_radius: 0.5
drones:
  - name: cam0
    start: [5.5, 5.5, 3.0, 0.0]
    camera:
      focal_px: 500.0
      width: 640
      height: 480
      tilt: 1.4
    limits:
      max_speed: 1.0
      max_yaw_rate: 1.0
";

/// The inline height map of the base document (rows are x, columns y).
const INLINE_MAP: &str = r"  heights:
    - [0, 0, 0, 0, 0, 0]   # x = 0
    - [0, 0, 0, 0, 0, 0.5] # x = 1
    - [0, 0, 4, 4, 0, 0]   # x = 2
    - [0, 0, 4, 4, 1, 0]   # x = 3
    - [0, 0, 0, 0, 0, 0]   # x = 4
    - [0, 0, 0, 0, 0, 0]   # x = 5";

/// The same map as CSV text.
const MAP_CSV: &str = "0,0,0,0,0,0\n0,0,0,0,0,0.5\n0,0,4,4,0,0\n0,0,4,4,1,0\n0,0,0,0,0,0\n0,0,0,0,0,0\n";

/// The base document's shape block, for replacing it with other shapes.
const BOX_SHAPE: &str = r"    shape:
      type: box
      length: 1.0
      width: 1.0
      height: 2.0
";

/// The base document's trajectory block.
const TRAJECTORY: &str = r"    trajectory:
      - [1.5, 1.5, 0.0]
      - [1.5, 2.5, 0.0]
      - [1.5, 3.5, 0.0]
";

/// Two more drones, appended to the `drones` list (the last one of the base
/// document); the third drone's focal length is negative.
const MORE_DRONES_BAD_THIRD: &str = r"  - start: [0.5, 5.5, 3.0, 0.0]
    camera: {focal_px: 500.0, width: 640, height: 480, tilt: 1.4}
    limits: {max_speed: 1.0, max_yaw_rate: 1.0}
  - start: [5.5, 0.5, 3.0, 0.0]
    camera: {focal_px: -5.0, width: 640, height: 480, tilt: 1.4}
    limits: {max_speed: 1.0, max_yaw_rate: 1.0}
";

/// A second drone, appended to the `drones` list, 0.5 m beside the first at
/// the same altitude, with a safety radius of 0.6 m.
const SECOND_DRONE_NEAR_FIRST: &str = r"  - start: [5.0, 5.5, 3.0, 0.0]
    camera: {focal_px: 500.0, width: 640, height: 480, tilt: 1.4}
    limits: {max_speed: 1.0, max_yaw_rate: 1.0}
    safety_radius: 0.6
";

const BASE_JSON: &str = r#"{
  "format": "vp4d-scenario",
  "version": 1,
  "name": "tiny",
  "time": {"horizon": 3, "step": 0.5},
  "height_map": {
    "cell_size": 1.0,
    "heights": [[0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 0.5], [0, 0, 4, 4, 0, 0],
                [0, 0, 4, 4, 1, 0], [0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 0]]
  },
  "actors": [{
    "name": "walker",
    "shape": {"type": "box", "length": 1.0, "width": 1.0, "height": 2.0},
    "trajectory": [[1.5, 1.5, 0.0], [1.5, 2.5, 0.0], [1.5, 3.5, 0.0]],
    "safety_radius": 0.5
  }],
  "drones": [{
    "name": "cam0",
    "start": [5.5, 5.5, 3.0, 0.0],
    "camera": {"focal_px": 500.0, "width": 640, "height": 480, "tilt": 1.4},
    "limits": {"max_speed": 1.0, "max_yaw_rate": 1.0}
  }]
}
"#;

const BASE_TOML: &str = r#"format = "vp4d-scenario"
version = 1
name = "tiny"

[time]
horizon = 3
step = 0.5

[height_map]
cell_size = 1.0
heights = [
  [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
  [0.0, 0.0, 0.0, 0.0, 0.0, 0.5],
  [0.0, 0.0, 4.0, 4.0, 0.0, 0.0],
  [0.0, 0.0, 4.0, 4.0, 1.0, 0.0],
  [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
  [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
]

[[actors]]
name = "walker"
trajectory = [[1.5, 1.5, 0.0], [1.5, 2.5, 0.0], [1.5, 3.5, 0.0]]
safety_radius = 0.5

[actors.shape]
type = "box"
length = 1.0
width = 1.0
height = 2.0

[[drones]]
name = "cam0"
start = [5.5, 5.5, 3.0, 0.0]

[drones.camera]
focal_px = 500.0
width = 640
height = 480
tilt = 1.4

[drones.limits]
max_speed = 1.0
max_yaw_rate = 1.0
"#;

/// The base YAML document with another height-map source.
fn yaml_map(source: &str) -> String {
    YAML_TEMPLATE.replace("{MAP}", source)
}

/// The base YAML document (inline height map).
fn base_yaml() -> String {
    yaml_map(INLINE_MAP)
}

/// Replaces occurrence `n` (0-based) of `from` in `text`. A miss is a mistake
/// in this test (the case would silently test the valid base), so it panics.
fn replace_nth(text: &str, from: &str, to: &str, n: usize) -> String {
    let Some((at, _)) = text.match_indices(from).nth(n) else {
        panic!("test fixture: occurrence {n} of {from:?} not found in:\n{text}");
    };
    format!("{}{}{}", &text[..at], to, &text[at + from.len()..])
}

/// Applies `(from, to)` edits, each to the first occurrence.
fn edited(base: &str, edits: &[(&str, &str)]) -> String {
    edits.iter().fold(base.to_string(), |t, (from, to)| replace_nth(&t, from, to, 0))
}

fn yaml(edits: &[(&str, &str)]) -> Input {
    Input::Text(Format::Yaml, edited(&base_yaml(), edits))
}

fn json(edits: &[(&str, &str)]) -> Input {
    Input::Text(Format::Json, edited(BASE_JSON, edits))
}

fn toml(edits: &[(&str, &str)]) -> Input {
    Input::Text(Format::Toml, edited(BASE_TOML, edits))
}

fn corpus() -> PathBuf {
    match std::env::var_os("VP4D_CORPUS") {
        Some(p) => PathBuf::from(p),
        None => PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/corpus/greedy-perspectives")),
    }
}

fn corpus_file(rel: &str) -> Vec<u8> {
    let p = corpus().join(rel);
    std::fs::read(&p).unwrap_or_else(|e| panic!("corpus file {}: {e}", p.display()))
}

fn corpus_text(rel: &str) -> String {
    String::from_utf8(corpus_file(rel)).expect("corpus text is UTF-8")
}

/// A `.npy` v1 file of little-endian float64 values.
fn npy(shape: &str, values: &[f64]) -> Vec<u8> {
    npy_raw("<f8", shape, &values.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<_>>())
}

fn npy_raw(descr: &str, shape: &str, data: &[u8]) -> Vec<u8> {
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(data);
    out
}

/// The base map's heights, x-major, as for `npy("(6, 6)", ..)`.
fn base_heights() -> Vec<f64> {
    let mut h = vec![0.0; 36];
    h[6 + 5] = 0.5;
    for (i, j) in [(2, 2), (2, 3), (3, 2), (3, 3)] {
        h[i * 6 + j] = 4.0;
    }
    h[3 * 6 + 4] = 1.0;
    h
}

// ---------------------------------------------------------------------------
// The table
// ---------------------------------------------------------------------------

/// How a case's input reaches vp4d. Every case runs in its own temporary
/// directory (`dir`), where its side files are written first.
enum Input {
    /// `Scenario::from_text(text, format, dir)`: in memory.
    Text(Format, String),
    /// Written as `dir/name`, then `Scenario::load(dir/name)`.
    File(&'static str, Vec<u8>),
    /// `Scenario::load(dir/name)` of a path that is not written first (one
    /// that does not exist, or the directory itself).
    Path(&'static str),
    /// `Scenario::load(dir/seq.yaml)` (a side file), then
    /// `with_gp_starts(dir/starts.csv, k)`.
    GpStarts(usize),
    /// `gp::start_configurations(dir/starts.csv, drones)`.
    StartConfigs(usize),
    /// `colmap::load_binary(dir)` of the case's side files.
    ColmapBinary,
}

/// One bad input and what vp4d must say about it.
struct Case {
    name: &'static str,
    /// Side files written into the case's directory before it runs.
    files: Vec<(&'static str, Vec<u8>)>,
    /// Side files of a given length: the bytes, then a hole up to the
    /// length (a sparse file: a file larger than the memory budget that
    /// takes no disk).
    sized: Vec<(&'static str, Vec<u8>, u64)>,
    input: Input,
    kind: ErrorKind,
    /// The exact `err.field()`.
    field: &'static str,
    /// Substrings of `err.to_string()` (the bad value, the reason).
    says: &'static [&'static str],
    /// The file (in the case's directory) that `err.file()` must name and the
    /// Display text must start with; `None` requires `err.file()` to be `None`.
    file: Option<&'static str>,
}

/// A case with no side files. The error must name the input file for file
/// inputs (`starts.csv` for the start-configuration inputs) and no file for
/// text inputs; [`Case::with`] adds side files, [`Case::in_file`] names
/// another expected file (a referenced `.npy`, say).
fn case(name: &'static str, input: Input, kind: ErrorKind, field: &'static str, says: &'static [&'static str]) -> Case {
    let file = match &input {
        Input::File(n, _) | Input::Path(n) => Some(*n),
        Input::GpStarts(_) | Input::StartConfigs(_) => Some("starts.csv"),
        Input::Text(..) | Input::ColmapBinary => None,
    };
    Case { name, files: Vec::new(), sized: Vec::new(), input, kind, field, says, file }
}

impl Case {
    fn with(mut self, name: &'static str, bytes: impl Into<Vec<u8>>) -> Self {
        self.files.push((name, bytes.into()));
        self
    }

    /// A side file `name` of `len` bytes starting with `head` (sparse).
    fn with_sized(mut self, name: &'static str, head: impl Into<Vec<u8>>, len: u64) -> Self {
        self.sized.push((name, head.into(), len));
        self
    }

    fn in_file(mut self, name: &'static str) -> Self {
        self.file = Some(name);
        self
    }

    /// The GreedyPerspectives side files `with_gp_starts` needs.
    fn with_gp(self) -> Self {
        self.with("seq.yaml", corpus_file("split/seq.yaml")).with("map.npy", corpus_file("split/map.npy"))
    }
}

/// `split/seq.yaml` with occurrence `n` of `from` replaced.
fn seq_nth(from: &str, to: &str, n: usize) -> Input {
    Input::File("seq.yaml", replace_nth(&corpus_text("split/seq.yaml"), from, to, n).into_bytes())
}

fn seq(from: &str, to: &str) -> Input {
    seq_nth(from, to, 0)
}

/// `split/seq.yaml` as it is (for cases whose defect is in a side file).
fn seq_unedited() -> Input {
    Input::File("seq.yaml", corpus_file("split/seq.yaml"))
}

fn form(from: &str, to: &str) -> Input {
    Input::File("form.yaml", replace_nth(&corpus_text("split/form.yaml"), from, to, 0).into_bytes())
}

/// `split/starts.csv` with one edit.
fn starts_edited(from: &str, to: &str) -> String {
    replace_nth(&corpus_text("split/starts.csv"), from, to, 0)
}

fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// A glTF 2.0 document (`.gltf` JSON) whose one buffer is `bin`, embedded
/// as a data URI and `claimed` bytes long by its `byteLength` (`None`: its
/// real length); `body` holds the other top-level members.
fn gltf_doc(body: &str, bin: &[u8], claimed: Option<u64>) -> Vec<u8> {
    let len = claimed.unwrap_or(bin.len() as u64);
    let uri = format!("data:application/octet-stream;base64,{}", base64(bin));
    format!(r#"{{"asset": {{"version": "2.0"}}, "buffers": [{{"byteLength": {len}, "uri": "{uri}"}}], {body}}}"#)
        .into_bytes()
}

/// One triangle's positions (36 bytes): buffer view 0 and accessor 0
/// (`count` VEC3 elements claimed), mesh 0, and a node "Plate" using it.
fn triangle_members(count: u64) -> String {
    format!(
        r#""bufferViews": [{{"buffer": 0, "byteLength": 36}}],
        "accessors": [{{"bufferView": 0, "componentType": 5126, "count": {count}, "type": "VEC3", "min": [0, 0, 0], "max": [1, 0, 1]}}],
        "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}}],
        "nodes": [{{"name": "Plate", "mesh": 0}}]"#
    )
}

const TRIANGLE: [f32; 9] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];

/// A glTF scene of one triangle node "Runner" translated by one animation
/// channel with keys at 0 and `last` seconds; `scene_extras` is the scene's
/// `extras` (JSON) and `more_nodes` empty nodes follow the runner.
fn animated_gltf(last: f32, scene_extras: &str, more_nodes: usize) -> Vec<u8> {
    let mut bin = f32_bytes(&TRIANGLE);
    bin.extend(f32_bytes(&[0.0, last]));
    bin.extend(f32_bytes(&[0.0; 6]));
    let nodes: String = std::iter::once(r#"{"name": "Runner", "mesh": 0}"#.to_string())
        .chain((0..more_nodes).map(|_| "{}".to_string()))
        .collect::<Vec<_>>()
        .join(", ");
    let body = format!(
        r#""bufferViews": [{{"buffer": 0, "byteLength": 36}}, {{"buffer": 0, "byteOffset": 36, "byteLength": 8}},
                          {{"buffer": 0, "byteOffset": 44, "byteLength": 24}}],
        "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 0, 1]}},
                      {{"bufferView": 1, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [{last:e}]}},
                      {{"bufferView": 2, "componentType": 5126, "count": 2, "type": "VEC3"}}],
        "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}}],
        "nodes": [{nodes}],
        "animations": [{{"channels": [{{"sampler": 0, "target": {{"node": 0, "path": "translation"}}}}],
                         "samplers": [{{"input": 1, "output": 2}}]}}],
        "scenes": [{{"nodes": [0], "extras": {scene_extras}}}], "scene": 0"#
    );
    gltf_doc(&body, &bin, None)
}

/// `cameras.bin` with one PINHOLE camera (id 1, 640 x 480).
fn one_camera_bin() -> Vec<u8> {
    let mut b = 1u64.to_le_bytes().to_vec();
    b.extend(1u32.to_le_bytes());
    b.extend(1i32.to_le_bytes());
    b.extend(640u64.to_le_bytes());
    b.extend(480u64.to_le_bytes());
    for p in [500.0f64, 500.0, 320.0, 240.0] {
        b.extend(p.to_le_bytes());
    }
    b
}

/// `images.bin` with one image (id 1, "a.jpg", camera 1, identity pose, no 2D points).
fn one_image_bin() -> Vec<u8> {
    let mut b = 1u64.to_le_bytes().to_vec();
    b.extend(1u32.to_le_bytes());
    for v in [1.0f64, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0] {
        b.extend(v.to_le_bytes());
    }
    b.extend(1u32.to_le_bytes());
    b.extend(b"a.jpg\0");
    b.extend(0u64.to_le_bytes());
    b
}

/// Five GiB: past the default memory budget of 4 GiB, for the sparse side
/// files of the budget cases (they take no disk).
const OVER_BUDGET: u64 = 5 << 30;

/// The 13-byte `.npy` of issue 27, found by a held-out ASan fuzz run of
/// `heightmap_npy`: version 2, header length 0xdfdfdf00 (3755990784), then
/// one byte. npyz allocated the header length before reading the header
/// (an abort, exit 134, under `ulimit -v 1000000`).
const NPY_HUGE_HEADER: [u8; 13] = *b"\x93NUMPY\x02\x00\x00\xdf\xdf\xdf{";

/// 0xdfdfdf00: the length the cases below claim (3.5 GiB, under the default
/// budget of 4 GiB, so that only the check against the file refuses it).
const HUGE_U32: u32 = 0xdfdf_df00;

/// `bytes` with the little-endian u32 at `at` replaced by `v`.
fn patch_u32(mut bytes: Vec<u8>, at: usize, v: u32) -> Vec<u8> {
    bytes[at..at + 4].copy_from_slice(&v.to_le_bytes());
    bytes
}

/// `bytes` with the little-endian u64 at `at` replaced by `v`.
fn patch_u64(mut bytes: Vec<u8>, at: usize, v: u64) -> Vec<u8> {
    bytes[at..at + 8].copy_from_slice(&v.to_le_bytes());
    bytes
}

/// A GLB of one triangle node "Plate" (its JSON chunk, padded with spaces,
/// starts at byte 20; the BIN chunk's header follows it, at
/// [`glb_bin_header`]), its buffer `byte_length` bytes long by its claim.
fn triangle_glb(byte_length: u64) -> Vec<u8> {
    let mut json = format!(
        r#"{{"asset": {{"version": "2.0"}}, "buffers": [{{"byteLength": {byte_length}}}], {}}}"#,
        triangle_members(3)
    )
    .into_bytes();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let bin = f32_bytes(&TRIANGLE);
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = b"glTF".to_vec();
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((json.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(&json);
    out.extend((bin.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(&bin);
    out
}

/// Where [`triangle_glb`]'s BIN chunk header starts.
fn glb_bin_header(glb: &[u8]) -> usize {
    20 + u32::from_le_bytes([glb[12], glb[13], glb[14], glb[15]]) as usize
}

/// A `.gltf` of one triangle whose buffer is the external file `uri`,
/// `byte_length` bytes long by its claim.
fn external_buffer_gltf(uri: &str, byte_length: u64) -> Vec<u8> {
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "buffers": [{{"byteLength": {byte_length}, "uri": "{uri}"}}], {}}}"#,
        triangle_members(3)
    )
    .into_bytes()
}

/// `points3D.bin` with one point (id 1, seen by image 1) whose track
/// length is `track_length` (the track itself holds one element).
fn one_point_bin(track_length: u64) -> Vec<u8> {
    let mut b = 1u64.to_le_bytes().to_vec();
    b.extend(1u64.to_le_bytes());
    for v in [0.0f64, 0.0, -5.0] {
        b.extend(v.to_le_bytes());
    }
    b.extend([128u8, 128, 128]);
    b.extend(0.5f64.to_le_bytes());
    b.extend(track_length.to_le_bytes());
    b.extend(1u32.to_le_bytes());
    b.extend(0u32.to_le_bytes());
    b
}

fn cases() -> Vec<Case> {
    let map_npy = || corpus_file("split/map.npy");
    let npy_yaml = || yaml_map("  npy: map.npy");
    let csv_yaml = || yaml_map("  csv: map.csv").into_bytes();
    vec![
        // --- NaN and infinities ------------------------------------------------
        // YAML's `.nan`, `.inf` and `-.inf` reach the validators, as TOML's
        // `nan`/`inf` do: Invalid, naming the field and the value.
        case(
            "NaN focal length (.nan)",
            yaml(&[("focal_px: 500.0", "focal_px: .nan")]),
            Invalid,
            "drones[0].camera.focal_px",
            &["drones[0].camera.focal_px = NaN", "must be a finite number > 0"],
        ),
        case(
            "infinite cell size (.inf)",
            yaml(&[("cell_size: 1.0", "cell_size: .inf")]),
            Invalid,
            "height_map.cell_size",
            &["height_map.cell_size = inf", "must be within [0.000001, 1000000]"],
        ),
        case(
            "-inf in a trajectory row",
            yaml(&[("[1.5, 2.5, 0.0]", "[1.5, -.inf, 0.0]")]),
            Invalid,
            "actors[0].trajectory[1][1]",
            &["actors[0].trajectory[1][1] = -inf", "must be a finite number"],
        ),
        case(
            "NaN height in the inline map",
            yaml(&[("[0, 0, 0, 0, 0, 0]   # x = 0", "[.nan, 0, 0, 0, 0, 0]")]),
            Invalid,
            "height_map.heights[0][0]",
            &["height_map.heights[0][0] = NaN", "a height must be a finite number >= 0"],
        ),
        case(
            "NaN start x",
            yaml(&[("start: [5.5, 5.5", "start: [.nan, 5.5")]),
            Invalid,
            "drones[0].start[0]",
            &["drones[0].start[0] = NaN", "must be a finite number"],
        ),
        case(
            "infinite tilt",
            yaml(&[("tilt: 1.4", "tilt: .inf")]),
            Invalid,
            "drones[0].camera.tilt",
            &["drones[0].camera.tilt = inf", "within [0, 3.14"],
        ),
        case(
            "infinite max speed (.Inf, capitalised)",
            yaml(&[("max_speed: 1.0", "max_speed: .Inf")]),
            Invalid,
            "drones[0].limits.max_speed",
            &["drones[0].limits.max_speed = inf", "must be a finite number >= 0"],
        ),
        case(
            "NaN acceleration limit",
            yaml(&[("max_yaw_rate: 1.0", "max_yaw_rate: 1.0\n      max_acceleration: .nan")]),
            Invalid,
            "drones[0].limits.max_acceleration",
            &["drones[0].limits.max_acceleration = NaN", "must be a finite number > 0"],
        ),
        case(
            "zero acceleration limit",
            yaml(&[("max_yaw_rate: 1.0", "max_yaw_rate: 1.0\n      max_acceleration: 0")]),
            Invalid,
            "drones[0].limits.max_acceleration",
            &["drones[0].limits.max_acceleration = 0", "must be a finite number > 0"],
        ),
        case(
            "focal length 1e400 overflows: rejected by the YAML parser",
            yaml(&[("focal_px: 500.0", "focal_px: 1e400")]),
            Parse,
            "drones[0].camera.focal_px",
            &["invalid floating point", "line 33"],
        ),
        case(
            "TOML: nan focal length",
            toml(&[("focal_px = 500.0", "focal_px = nan")]),
            Invalid,
            "drones[0].camera.focal_px",
            &["drones[0].camera.focal_px = NaN", "finite number > 0"],
        ),
        case(
            "TOML: inf cell size",
            toml(&[("cell_size = 1.0", "cell_size = inf")]),
            Invalid,
            "height_map.cell_size",
            &["height_map.cell_size = inf", "must be within [0.000001, 1000000]"],
        ),
        case(
            "TOML: -inf tilt",
            toml(&[("tilt = 1.4", "tilt = -inf")]),
            Invalid,
            "drones[0].camera.tilt",
            &["= -inf", "within [0, 3.14"],
        ),
        case(
            "TOML: nan in a trajectory row",
            toml(&[("[1.5, 2.5, 0.0]", "[1.5, nan, 0.0]")]),
            Invalid,
            "actors[0].trajectory[1][1]",
            &["= NaN", "finite number"],
        ),
        case(
            "TOML: nan map origin",
            toml(&[("cell_size = 1.0", "cell_size = 1.0\norigin = [nan, 0.0]")]),
            Invalid,
            "height_map.origin[0]",
            &["= NaN", "finite number"],
        ),
        case(
            "TOML: nan heading_zero_yaw",
            toml(&[("[time]", "[lattice]\nheading_zero_yaw = nan\n\n[time]")]),
            Invalid,
            "lattice.heading_zero_yaw",
            &["= NaN", "finite number"],
        ),
        case(
            "JSON: NaN is not JSON",
            json(&[(r#""focal_px": 500.0"#, r#""focal_px": NaN"#)]),
            Parse,
            "drones",
            &["expected value at line 20"],
        ),
        case(
            "JSON: 1e400 is out of range",
            json(&[(r#""focal_px": 500.0"#, r#""focal_px": 1e400"#)]),
            Parse,
            "drones[0].camera.focal_px",
            &["number out of range"],
        ),
        // --- negative and zero sizes -------------------------------------------
        case(
            "zero cell size",
            yaml(&[("cell_size: 1.0", "cell_size: 0")]),
            Invalid,
            "height_map.cell_size",
            &["height_map.cell_size = 0:", "must be within [0.000001, 1000000]"],
        ),
        case(
            "negative cell size",
            yaml(&[("cell_size: 1.0", "cell_size: -1.5")]),
            Invalid,
            "height_map.cell_size",
            &["= -1.5", "must be within [0.000001, 1000000]"],
        ),
        case(
            "cell size below a micrometre",
            yaml(&[("cell_size: 1.0", "cell_size: 1e-7")]),
            Invalid,
            "height_map.cell_size",
            &["= 0.0000001", "must be within [0.000001, 1000000]"],
        ),
        case(
            "cell size above 1000 km",
            yaml(&[("cell_size: 1.0", "cell_size: 2e6")]),
            Invalid,
            "height_map.cell_size",
            &["= 2000000", "must be within [0.000001, 1000000]"],
        ),
        case(
            "negative focal length",
            yaml(&[("focal_px: 500.0", "focal_px: -5")]),
            Invalid,
            "drones[0].camera.focal_px",
            &["drones[0].camera.focal_px = -5:", "> 0"],
        ),
        case(
            "negative focal length of the third drone",
            Input::Text(Format::Yaml, base_yaml() + MORE_DRONES_BAD_THIRD),
            Invalid,
            "drones[2].camera.focal_px",
            &["drones[2].camera.focal_px = -5:", "> 0"],
        ),
        case(
            "image width 0",
            yaml(&[("width: 640", "width: 0")]),
            Invalid,
            "drones[0].camera.width",
            &["= 0", "1..=65536 pixels"],
        ),
        case(
            "image height above the maximum",
            yaml(&[("height: 480", "height: 70000")]),
            Invalid,
            "drones[0].camera.height",
            &["= 70000", "1..=65536"],
        ),
        case(
            "box length 0",
            yaml(&[("length: 1.0", "length: 0.0")]),
            Invalid,
            "actors[0].shape.length",
            &["= 0", "> 0"],
        ),
        case(
            "negative box height",
            yaml(&[("height: 2.0", "height: -2.0")]),
            Invalid,
            "actors[0].shape.height",
            &["= -2", "> 0"],
        ),
        case(
            "negative cylinder radius",
            yaml(&[(BOX_SHAPE, "    shape: {type: cylinder, sides: 6, radius: -1.0, height: 2.0}\n")]),
            Invalid,
            "actors[0].shape.radius",
            &["= -1", "> 0"],
        ),
        case(
            "cylinder with 2 sides",
            yaml(&[(BOX_SHAPE, "    shape: {type: cylinder, sides: 2, radius: 0.5, height: 2.0}\n")]),
            Invalid,
            "actors[0].shape.sides",
            &["= 2", "within 3..=1024"],
        ),
        case(
            "negative actor safety radius",
            yaml(&[("safety_radius: 0.5", "safety_radius: -0.5")]),
            Invalid,
            "actors[0].safety_radius",
            &["= -0.5", ">= 0"],
        ),
        case(
            "negative max speed",
            yaml(&[("max_speed: 1.0", "max_speed: -1.0")]),
            Invalid,
            "drones[0].limits.max_speed",
            &["= -1", ">= 0"],
        ),
        // --- trajectories --------------------------------------------------------
        case(
            "empty trajectory",
            yaml(&[(TRAJECTORY, "    trajectory: []\n")]),
            Invalid,
            "actors[0].trajectory",
            &["= []", "one pose per time step (3)"],
        ),
        case(
            "trajectory shorter than the horizon, no extend",
            yaml(&[("      - [1.5, 3.5, 0.0]\n", "")]),
            Invalid,
            "actors[0].trajectory",
            &["= 2 poses", "shorter than the horizon (3 steps)", "extend: hold_last"],
        ),
        case(
            "trajectory longer than the horizon",
            yaml(&[("      - [1.5, 3.5, 0.0]\n", "      - [1.5, 3.5, 0.0]\n      - [1.5, 4.5, 0.0]\n")]),
            Invalid,
            "actors[0].trajectory",
            &["= 4 poses", "longer than the horizon (3 steps)"],
        ),
        case(
            "longer trajectory is not rescued by extend: hold_last",
            yaml(&[(
                "      - [1.5, 3.5, 0.0]\n",
                "      - [1.5, 3.5, 0.0]\n      - [1.5, 4.5, 0.0]\n    extend: hold_last\n",
            )]),
            Invalid,
            "actors[0].trajectory",
            &["= 4 poses", "longer than the horizon"],
        ),
        case(
            "trajectory row with 2 numbers",
            yaml(&[("[1.5, 2.5, 0.0]", "[1.5, 2.5]")]),
            Parse,
            "actors[0].trajectory[1]",
            &["invalid length 2"],
        ),
        case(
            "unknown extend rule",
            yaml(&[("    safety_radius: 0.5", "    extend: loop\n    safety_radius: 0.5")]),
            Parse,
            "actors[0].extend",
            &["unknown variant `loop`", "hold_last"],
        ),
        case(
            "actor walking off the map",
            yaml(&[("[1.5, 3.5, 0.0]", "[1.5, 6.5, 0.0]")]),
            Invalid,
            "actors[0].trajectory[2]",
            &["actors[0].trajectory[2] = (1.5, 6.5)", "outside the map", "y in [0, 6)"],
        ),
        case(
            "actor starting at negative x",
            yaml(&[("[1.5, 1.5, 0.0]", "[-0.5, 1.5, 0.0]")]),
            Invalid,
            "actors[0].trajectory[0]",
            &["= (-0.5, 1.5)", "outside the map", "x in [0, 6)"],
        ),
        case(
            "actor pose on the map's far edge is outside it",
            yaml(&[("[1.5, 2.5, 0.0]", "[6.0, 2.5, 0.0]")]),
            Invalid,
            "actors[0].trajectory[1]",
            &["= (6, 2.5)", "outside the map"],
        ),
        case(
            "no actors",
            yaml(&[(
                &format!("actors:\n  - name: walker\n{BOX_SHAPE}{TRAJECTORY}    safety_radius: 0.5\n"),
                "actors: []\n",
            )]),
            Invalid,
            "actors",
            &["at least one actor"],
        ),
        // --- drone placement ------------------------------------------------------
        case(
            "drone starting inside an obstacle",
            yaml(&[("start: [5.5, 5.5, 3.0, 0.0]", "start: [2.5, 3.5, 3.0, 0.0]")]),
            Invalid,
            "drones[0].start",
            &["= (2.5, 3.5, 3)", "inside an obstacle", "cell (2, 3) is 4 m high"],
        ),
        case(
            "drone exactly at an obstacle's height is inside it",
            yaml(&[("start: [5.5, 5.5, 3.0, 0.0]", "start: [3.5, 4.5, 1.0, 0.0]")]),
            Invalid,
            "drones[0].start",
            &["inside an obstacle", "cell (3, 4)"],
        ),
        case(
            "drone beyond the map's x extent",
            yaml(&[("start: [5.5, 5.5, 3.0, 0.0]", "start: [6.0, 5.5, 3.0, 0.0]")]),
            Invalid,
            "drones[0].start",
            &["= (6, 5.5)", "outside the map", "x in [0, 6)"],
        ),
        case(
            "drone at negative y",
            yaml(&[("start: [5.5, 5.5, 3.0, 0.0]", "start: [1.0, -0.1, 3.0, 0.0]")]),
            Invalid,
            "drones[0].start",
            &["outside the map", "y in [0, 6)"],
        ),
        case(
            "drone at altitude 0",
            yaml(&[("start: [5.5, 5.5, 3.0, 0.0]", "start: [5.5, 5.5, 0.0, 0.0]")]),
            Invalid,
            "drones[0].start[2]",
            &["= 0", "> 0"],
        ),
        case(
            "drone inside the actor's safety radius at t = 0",
            yaml(&[("start: [5.5, 5.5, 3.0, 0.0]", "start: [1.7, 1.5, 3.0, 0.0]")]),
            Invalid,
            "drones[0].start",
            &["= (1.7, 1.5)", "0.200 m from actors[0] at t = 0", "safety distance 0.5 m"],
        ),
        case(
            "two drones starting inside their safety distance",
            Input::Text(Format::Yaml, base_yaml() + SECOND_DRONE_NEAR_FIRST),
            Invalid,
            "drones[1].start",
            &["drones[1].start = (5, 5.5, 3)", "0.500 m from drones[0]", "inside their safety distance 0.6 m"],
        ),
        case(
            "negative drone safety radius",
            yaml(&[("max_yaw_rate: 1.0", "max_yaw_rate: 1.0\n    safety_radius: -1")]),
            Invalid,
            "drones[0].safety_radius",
            &["= -1", ">= 0"],
        ),
        case(
            "principal point outside the image",
            yaml(&[("tilt: 1.4", "tilt: 1.4\n      principal_point: [700, 240]")]),
            Invalid,
            "drones[0].camera.principal_point[0]",
            &["= 700", "within [0, 640]"],
        ),
        // --- unknown keys, unknown variants, wrong types, missing fields ----------
        case(
            "unknown top-level key",
            yaml(&[("name: tiny", "name: tiny\ncolour: red")]),
            Parse,
            "colour",
            &["unknown field `colour`", "line 5", "expected one of `format`"],
        ),
        case(
            "unknown key inside drones[0].camera",
            yaml(&[("tilt: 1.4", "tilt: 1.4\n      fov: 1.2")]),
            Parse,
            "drones[0].camera.fov",
            &["unknown field `fov`", "expected one of `focal_px`"],
        ),
        case(
            "unknown key inside drones[0]",
            yaml(&[("    start: [5.5", "    speed: 2\n    start: [5.5")]),
            Parse,
            "drones[0].speed",
            &["unknown field `speed`"],
        ),
        case(
            "unknown key inside a shape",
            yaml(&[("length: 1.0", "length: 1.0\n      radius: 0.5")]),
            Parse,
            // Unlike the other unknown keys, the path stops at the (internally
            // tagged) shape instead of naming `actors[0].shape.radius`.
            "actors[0].shape",
            &["unknown field `radius`", "expected one of `length`"],
        ),
        case(
            "unknown key inside the lattice block",
            yaml(&[("actors:\n", "lattice:\n  heading: 8\nactors:\n")]),
            Parse,
            "lattice.heading",
            &["unknown field `heading`", "`headings`"],
        ),
        case(
            "unknown shape type",
            yaml(&[("type: box", "type: sphere")]),
            Parse,
            "actors[0].shape.type",
            &["unknown variant `sphere`", "`box`, `cylinder`, `mesh`"],
        ),
        case(
            "unknown profile",
            yaml(&[("name: tiny", "name: tiny\nprofile: unreal")]),
            Parse,
            "profile",
            &["unknown variant `unreal`"],
        ),
        case(
            "string for a number",
            yaml(&[("focal_px: 500.0", "focal_px: five hundred")]),
            Parse,
            "drones[0].camera.focal_px",
            // The message does not show the value (`five hundred`).
            &["invalid floating point", "line 33"],
        ),
        case(
            "negative number for an unsigned field",
            yaml(&[("width: 640", "width: -640")]),
            Parse,
            "drones[0].camera.width",
            &["invalid u32"],
        ),
        case(
            "missing camera tilt",
            yaml(&[("      tilt: 1.4\n", "")]),
            Parse,
            "drones[0].camera",
            &["missing field `tilt`"],
        ),
        case(
            "missing drones list",
            Input::Text(Format::Yaml, base_yaml().split("drones:\n").next().unwrap().to_string()),
            Parse,
            "",
            &["missing field `drones`"],
        ),
        case(
            "missing shape type",
            yaml(&[("      type: box\n", "")]),
            Parse,
            "actors[0].shape",
            &["missing field `type`"],
        ),
        case(
            "YAML syntax error",
            yaml(&[("[1.5, 2.5, 0.0]", "[1.5, 2.5, 0.0")]),
            Parse,
            "actors[0].trajectory",
            &["line 28"],
        ),
        case(
            "duplicate key",
            yaml(&[("focal_px: 500.0", "focal_px: 500.0\n      focal_px: 600.0")]),
            Parse,
            // The path of the mapping that holds the key twice.
            "drones[0].camera",
            &["duplicate mapping key: focal_px (a key may appear only once in a mapping)", "line 34"],
        ),
        // --- inline height map ----------------------------------------------------
        case(
            "inline height map with a short row",
            yaml(&[("[0, 0, 4, 4, 1, 0]", "[0, 0, 4, 4, 1]")]),
            Invalid,
            "height_map.heights[3]",
            &["= 5 values", "expected 6 like heights[0]"],
        ),
        case(
            "negative height",
            yaml(&[("[0, 0, 0, 0, 0, 0.5]", "[0, 0, 0, 0, -2, 0.5]")]),
            Invalid,
            "height_map.heights[1][4]",
            &["= -2", ">= 0"],
        ),
        case(
            "empty inline height map",
            Input::Text(Format::Yaml, yaml_map("  heights: []")),
            Invalid,
            "height_map.heights",
            &["at least one row"],
        ),
        case(
            "two height-map sources",
            Input::Text(Format::Yaml, yaml_map(&format!("  npy: map.npy\n{INLINE_MAP}"))),
            Invalid,
            "height_map",
            &["2 sources", "exactly one of `heights`, `npy` or `csv`"],
        ),
        case(
            "no height-map source",
            Input::Text(Format::Yaml, yaml_map("  origin: [0, 0]")),
            Invalid,
            "height_map",
            &["0 sources", "exactly one of"],
        ),
        case(
            "zero height scale",
            yaml(&[("cell_size: 1.0", "cell_size: 1.0\n  height_scale: 0")]),
            Invalid,
            "height_map.height_scale",
            &["= 0", "> 0"],
        ),
        // --- format tag, version, family -------------------------------------------
        case(
            "wrong format tag",
            yaml(&[("format: vp4d-scenario", "format: vp4d-scene")]),
            Invalid,
            "format",
            &["format = vp4d-scene", "must be `vp4d-scenario`"],
        ),
        case(
            "unsupported schema version 2",
            yaml(&[("version: 1", "version: 2")]),
            Unsupported,
            "version",
            &["schema version 2 is not supported", "reads version 1"],
        ),
        case(
            "neither native nor GreedyPerspectives",
            Input::Text(Format::Yaml, "name: something\nheights: [[0]]\n".into()),
            Parse,
            "",
            &["not a scenario", "format: vp4d-scenario", "planner:"],
        ),
        case(
            "a YAML list instead of a mapping",
            Input::Text(Format::Yaml, "- format\n- vp4d-scenario\n".into()),
            Parse,
            "",
            &["expected mapping start"],
        ),
        // --- time, lattice, render scale, planner ------------------------------------
        case(
            "lattice.headings 0",
            yaml(&[("actors:\n", "lattice:\n  headings: 0\nactors:\n")]),
            Invalid,
            "lattice.headings",
            &["lattice.headings = 0", "1..=3600"],
        ),
        case(
            "render_scale 0",
            yaml(&[("name: tiny", "name: tiny\nrender_scale: 0")]),
            Invalid,
            "render_scale",
            &["render_scale = 0", "within (0, 1]"],
        ),
        case(
            "render_scale 2",
            yaml(&[("name: tiny", "name: tiny\nrender_scale: 2")]),
            Invalid,
            "render_scale",
            &["render_scale = 2", "within (0, 1]"],
        ),
        case("time.step 0", yaml(&[("step: 0.5", "step: 0")]), Invalid, "time.step", &["time.step = 0", "> 0"]),
        case(
            "time.horizon 0",
            yaml(&[("horizon: 3", "horizon: 0")]),
            Invalid,
            "time.horizon",
            &["time.horizon = 0", "1..=100000"],
        ),
        case(
            "time.horizon above the maximum",
            yaml(&[("horizon: 3", "horizon: 100000000000")]),
            Invalid,
            "time.horizon",
            &["= 100000000000", "1..=100000"],
        ),
        case(
            "planner iterations 0",
            Input::Text(Format::Yaml, base_yaml() + "planner:\n  method: sequential\n  iterations: 0\n"),
            Invalid,
            "planner.iterations",
            &["planner.iterations = 0", ">= 1"],
        ),
        // --- meshes ----------------------------------------------------------------
        case(
            "mesh with an out-of-range vertex index",
            yaml(&[(
                BOX_SHAPE,
                "    shape:\n      type: mesh\n      vertices: [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]\n      triangles: [[0, 1, 2], [0, 1, 7]]\n",
            )]),
            Invalid,
            "actors[0].shape.triangles[1][2]",
            &["= 7", "vertex index out of range", "4 vertices"],
        ),
        case(
            "mesh with a degenerate triangle",
            yaml(&[(
                BOX_SHAPE,
                "    shape:\n      type: mesh\n      vertices: [[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]]\n      triangles: [[0, 1, 2], [0, 1, 3]]\n",
            )]),
            Invalid,
            "actors[0].shape.triangles[1]",
            &["[0, 1, 3]", "degenerate triangle"],
        ),
        case(
            "mesh without triangles",
            yaml(&[(BOX_SHAPE, "    shape: {type: mesh, vertices: [], triangles: []}\n")]),
            Invalid,
            "actors[0].shape.triangles",
            &["= []", "at least one triangle"],
        ),
        case(
            "mesh faces leaving a triangle out",
            yaml(&[(
                BOX_SHAPE,
                "    shape: {type: mesh, vertices: [[0, 0, 0], [1, 0, 0], [0, 1, 0]], triangles: [[0, 1, 2]], faces: []}\n",
            )]),
            Invalid,
            "actors[0].shape.faces",
            &["triangle 0", "exactly one face"],
        ),
        case(
            "cylinder with 4e9 sides",
            yaml(&[(BOX_SHAPE, "    shape: {type: cylinder, sides: 4000000000, radius: 1, height: 1}\n")]),
            Invalid,
            "actors[0].shape.sides",
            &["= 4000000000", "3..=1024"],
        ),
        case(
            "mesh face naming a triangle twice",
            yaml(&[(
                BOX_SHAPE,
                "    shape:\n      type: mesh\n      vertices: [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\n      triangles: [[0, 1, 2]]\n      faces: [[0], [0]]\n",
            )]),
            Invalid,
            "actors[0].shape.faces[1][0]",
            &["already belongs to faces[0]"],
        ),
        // --- JSON ---------------------------------------------------------------------
        case(
            "JSON: string for a number",
            json(&[(r#""focal_px": 500.0"#, r#""focal_px": "500""#)]),
            Parse,
            "drones[0].camera.focal_px",
            &["invalid type: string \"500\", expected f64"],
        ),
        case(
            "JSON: unknown key inside the camera",
            json(&[(r#""tilt": 1.4"#, r#""tilt": 1.4, "zoom": 2"#)]),
            Parse,
            "drones[0].camera.zoom",
            &["unknown field `zoom`"],
        ),
        case(
            "JSON: trajectory row with 2 numbers",
            json(&[("[1.5, 2.5, 0.0]", "[1.5, 2.5]")]),
            Parse,
            "actors[0].trajectory[1]",
            &["invalid length 2"],
        ),
        case(
            "JSON: negative box width",
            json(&[(r#""width": 1.0"#, r#""width": -1.0"#)]),
            Invalid,
            "actors[0].shape.width",
            &["= -1", "> 0"],
        ),
        case(
            "JSON: version 2",
            json(&[(r#""version": 1"#, r#""version": 2"#)]),
            Unsupported,
            "version",
            &["schema version 2"],
        ),
        case(
            "JSON: trailing comma",
            json(&[(r#""max_yaw_rate": 1.0}"#, r#""max_yaw_rate": 1.0,}"#)]),
            Parse,
            "drones",
            &["key must be a string at line 21"],
        ),
        case(
            "JSON: trailing garbage after the document",
            Input::Text(Format::Json, format!("{BASE_JSON}}}")),
            Parse,
            "",
            &["trailing characters"],
        ),
        // --- TOML ---------------------------------------------------------------------
        case(
            "TOML: unknown top-level key",
            toml(&[("name = \"tiny\"", "name = \"tiny\"\ncolour = \"red\"")]),
            Parse,
            "colour",
            &["unknown field `colour`", "(at line 4, column 1)"],
        ),
        case("TOML: image width 0", toml(&[("width = 640", "width = 0")]), Invalid, "drones[0].camera.width", &["= 0"]),
        case(
            "TOML: string for a number",
            toml(&[("step = 0.5", "step = \"0.5\"")]),
            Parse,
            "time.step",
            &["invalid type: string \"0.5\", expected f64", "(at line 7, column 8)"],
        ),
        case(
            "TOML: syntax error",
            toml(&[("horizon = 3", "horizon = = 3")]),
            Parse,
            "",
            &["extra `=`, expected nothing (at line 6, column 11)"],
        ),
        // --- files: scenario file itself ------------------------------------------------
        case("scenario file that does not exist", Input::Path("nope.yaml"), Io, "", &["nope.yaml"]),
        case(
            "non-UTF-8 bytes",
            Input::File("latin1.yaml", {
                let mut b = base_yaml().into_bytes();
                b.splice(2..2, [0xe9, 0xff]);
                b
            }),
            Parse,
            "",
            &["not UTF-8", "byte 2"],
        ),
        case("empty YAML file", Input::File("empty.yaml", Vec::new()), Parse, "", &["the file is empty"]),
        case("a directory instead of a file", Input::Path("."), Io, "", &["directory"]),
        case(
            "TOML text in a file with an unknown extension is read as YAML",
            Input::File("s.txt", BASE_TOML.as_bytes().to_vec()),
            Parse,
            "",
            &["expected mapping start"],
        ),
        case("empty JSON file", Input::File("empty.json", Vec::new()), Parse, "", &["the file is empty"]),
        case("empty TOML file", Input::File("empty.toml", Vec::new()), Parse, "", &["the file is empty"]),
        case(
            "YAML file of only blank lines and spaces",
            Input::File("blank.yaml", b"\n   \n\t\n".to_vec()),
            Parse,
            "",
            &["the file is empty"],
        ),
        case(
            "JSON file of only a byte-order mark",
            Input::File("bom.json", "\u{feff}".into()),
            Parse,
            "",
            &["the file is empty"],
        ),
        case(
            "TOML file of a byte-order mark and a newline",
            Input::File("bom.toml", "\u{feff}\n".into()),
            Parse,
            "",
            &["the file is empty"],
        ),
        case("empty YAML text", Input::Text(Format::Yaml, String::new()), Parse, "", &["the file is empty"]),
        // Text that is not blank but holds nothing is not a scenario.
        case(
            "YAML text of only a comment",
            Input::Text(Format::Yaml, "# nothing yet\n".into()),
            Parse,
            "",
            &["not a scenario", "format: vp4d-scenario"],
        ),
        case(
            "TOML text of only a comment",
            Input::Text(Format::Toml, "# nothing yet\n".into()),
            Parse,
            "",
            &["not a scenario", "format: vp4d-scenario"],
        ),
        case(
            "YAML text of only document markers",
            Input::Text(Format::Yaml, "---\n...\n".into()),
            Parse,
            "",
            &["expected mapping start"],
        ),
        // A top level that is not a mapping says so, in the user's terms.
        case(
            "JSON text `null`",
            Input::Text(Format::Json, "null".into()),
            Parse,
            "",
            &["invalid type: null, expected a mapping of scenario keys", "line 1 column 4"],
        ),
        case("empty JSON text", Input::Text(Format::Json, "  \n".into()), Parse, "", &["the file is empty"]),
        case("empty TOML text", Input::Text(Format::Toml, "\n".into()), Parse, "", &["the file is empty"]),
        case(
            "YAML file: drone inside an obstacle names the file",
            Input::File("s.yaml", edited(&base_yaml(), &[("start: [5.5, 5.5", "start: [2.5, 2.5")]).into_bytes()),
            Invalid,
            "drones[0].start",
            &["inside an obstacle"],
        ),
        case(
            "JSON file: negative cell size names the file",
            Input::File("s.json", edited(BASE_JSON, &[(r#""cell_size": 1.0"#, r#""cell_size": -1"#)]).into_bytes()),
            Invalid,
            "height_map.cell_size",
            &["height_map.cell_size = -1", "must be within [0.000001, 1000000]"],
        ),
        case(
            "TOML file: unknown key in the camera names the file",
            Input::File("s.toml", edited(BASE_TOML, &[("tilt = 1.4", "tilt = 1.4\nfov = 1")]).into_bytes()),
            Parse,
            "drones[0].camera.fov",
            &["unknown field `fov`", "(at line 40, column 1)"],
        ),
        // --- files: .npy height maps --------------------------------------------------------
        // A missing file is the scenario's fault (its `npy` key names it); errors
        // inside the .npy name the .npy and, for values, the cell as `[r][c]`.
        case(
            "missing .npy file",
            Input::File("s.yaml", yaml_map("  npy: missing.npy").into_bytes()),
            Io,
            "height_map.npy",
            &["height_map.npy: No such file"],
        )
        .in_file("missing.npy"),
        case(
            "garbage .npy file",
            Input::File("s.yaml", npy_yaml().into_bytes()),
            Parse,
            "",
            &["not a valid .npy file"],
        )
        .with("map.npy", b"this is not numpy at all, just some text \x00\x01\x02".to_vec())
        .in_file("map.npy"),
        case(
            "1-D .npy file",
            Input::File("s.yaml", npy_yaml().into_bytes()),
            Invalid,
            "shape",
            &["shape = [36]", "a height map must be a 2-D array"],
        )
        .with("map.npy", npy("(36,)", &base_heights()))
        .in_file("map.npy"),
        case(
            "3-D .npy file",
            Input::File("s.yaml", npy_yaml().into_bytes()),
            Invalid,
            "shape",
            &["shape = [1, 6, 6]", "2-D array"],
        )
        .with("map.npy", npy("(1, 6, 6)", &base_heights()))
        .in_file("map.npy"),
        case(
            "truncated .npy data",
            Input::File("s.yaml", npy_yaml().into_bytes()),
            Parse,
            "",
            &["not a valid .npy file"],
        )
        .with("map.npy", npy("(6, 6)", &base_heights()[..30]))
        .in_file("map.npy"),
        case(
            ".npy of strings",
            Input::File("s.yaml", npy_yaml().into_bytes()),
            Unsupported,
            "dtype",
            &["unsupported .npy dtype |S4", "float64"],
        )
        .with("map.npy", npy_raw("|S4", "(2, 2)", &[b'a'; 16]))
        .in_file("map.npy"),
        // A header whose element count overflows u64 is refused before npyz
        // multiplies the dimensions (which would panic).
        case(
            ".npy whose shape overflows",
            Input::File("s.yaml", npy_yaml().into_bytes()),
            Invalid,
            "shape",
            &["shape = [4294967296, 4294967296]", "more than 268435456 values"],
        )
        .with("map.npy", npy("(4294967296, 4294967296)", &[0.0; 4]))
        .in_file("map.npy"),
        case(
            ".npy whose shape is too large to allocate",
            Input::File("s.yaml", npy_yaml().into_bytes()),
            Invalid,
            "shape",
            &["shape = [100000, 100000]", "more than 268435456 values"],
        )
        .with("map.npy", npy("(100000, 100000)", &[0.0; 4]))
        .in_file("map.npy"),
        case(
            "empty .npy array",
            Input::File("s.yaml", npy_yaml().into_bytes()),
            Invalid,
            "shape",
            &["shape = [0, 6]", "the array is empty"],
        )
        .with("map.npy", npy("(0, 6)", &[]))
        .in_file("map.npy"),
        case(
            ".npy with a negative shape",
            Input::File("s.yaml", npy_yaml().into_bytes()),
            Parse,
            "",
            &["not a valid .npy file", "negative"],
        )
        .with("map.npy", npy("(-1, 6)", &[]))
        .in_file("map.npy"),
        case(
            ".npy with a negative height, read from memory text",
            Input::Text(Format::Yaml, npy_yaml()),
            Invalid,
            "[0][1]",
            &["[0][1] = -1", "a height must be a finite number >= 0"],
        )
        .with("map.npy", {
            let mut h = base_heights();
            h[1] = -1.0;
            npy("(6, 6)", &h)
        })
        .in_file("map.npy"),
        case(
            ".npy with a negative height names the .npy, not the scenario file",
            Input::File("s.yaml", npy_yaml().into_bytes()),
            Invalid,
            "[3][4]",
            &["map.npy: [3][4] = -1", "a height must be a finite number >= 0"],
        )
        .with("map.npy", {
            let mut h = base_heights();
            h[3 * 6 + 4] = -1.0;
            npy("(6, 6)", &h)
        })
        .in_file("map.npy"),
        case(
            ".npy with a NaN height",
            Input::File("s.yaml", npy_yaml().into_bytes()),
            Invalid,
            "[2][5]",
            &["[2][5] = NaN", "a height must be a finite number >= 0"],
        )
        .with("map.npy", {
            let mut h = base_heights();
            h[2 * 6 + 5] = f64::NAN;
            npy("(6, 6)", &h)
        })
        .in_file("map.npy"),
        case(
            ".npy with an infinite height",
            Input::File("s.yaml", npy_yaml().into_bytes()),
            Invalid,
            "[5][0]",
            &["[5][0] = inf", "a height must be a finite number >= 0"],
        )
        .with("map.npy", {
            let mut h = base_heights();
            h[5 * 6] = f64::INFINITY;
            npy("(6, 6)", &h)
        })
        .in_file("map.npy"),
        case(
            "int32 .npy with a negative height",
            Input::File("s.yaml", npy_yaml().into_bytes()),
            Invalid,
            "[1][0]",
            &["[1][0] = -3", "a height must be a finite number >= 0"],
        )
        .with(
            "map.npy",
            npy_raw("<i4", "(2, 2)", &[0i32, 0, -3, 0].iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<_>>()),
        )
        .in_file("map.npy"),
        case(
            "layout: yx does not swap the .npy cell named in an error",
            Input::File("s.yaml", yaml_map("  layout: yx\n  npy: map.npy").into_bytes()),
            Invalid,
            "[0][1]",
            &["[0][1] = -1"],
        )
        .with("map.npy", {
            let mut h = base_heights();
            h[1] = -1.0;
            npy("(6, 6)", &h)
        })
        .in_file("map.npy"),
        // --- files: CSV height maps --------------------------------------------------------
        // As for .npy, but cells are named `row R, column C` (1-based).
        case(
            "missing CSV file",
            Input::File("s.yaml", yaml_map("  csv: missing.csv").into_bytes()),
            Io,
            "height_map.csv",
            &["height_map.csv: No such file"],
        )
        .in_file("missing.csv"),
        case(
            "CSV height map with a negative height",
            Input::File("s.yaml", csv_yaml()),
            Invalid,
            "row 4, column 5",
            &["map.csv: row 4, column 5 = -1", "a height must be a finite number >= 0"],
        )
        .with("map.csv", MAP_CSV.replacen("0,0,4,4,1,0", "0,0,4,4,-1,0", 1))
        .in_file("map.csv"),
        case(
            "CSV height map with nan",
            Input::File("s.yaml", csv_yaml()),
            Invalid,
            "row 2, column 6",
            &["row 2, column 6 = NaN", "a height must be a finite number >= 0"],
        )
        .with("map.csv", MAP_CSV.replacen("0,0,0,0,0,0.5", "0,0,0,0,0,nan", 1))
        .in_file("map.csv"),
        case(
            "CSV height map with inf",
            Input::File("s.yaml", csv_yaml()),
            Invalid,
            "row 1, column 3",
            &["row 1, column 3 = inf", "a height must be a finite number >= 0"],
        )
        .with("map.csv", MAP_CSV.replacen("0,0,0,0,0,0\n", "0,0,inf,0,0,0\n", 1))
        .in_file("map.csv"),
        case(
            "layout: yx does not swap the CSV cell named in an error",
            Input::File("s.yaml", yaml_map("  layout: yx\n  csv: map.csv").into_bytes()),
            Invalid,
            "row 4, column 5",
            &["row 4, column 5 = -1"],
        )
        .with("map.csv", MAP_CSV.replacen("0,0,4,4,1,0", "0,0,4,4,-1,0", 1))
        .in_file("map.csv"),
        // The row as the file shows it, comment lines counted.
        case(
            "CSV negative height below a comment line: the row as the file shows it",
            Input::File("s.yaml", csv_yaml()),
            Invalid,
            "row 5, column 5",
            &["row 5, column 5 = -1"],
        )
        .with("map.csv", format!("# heights in metres\n{}", MAP_CSV.replacen("0,0,4,4,1,0", "0,0,4,4,-1,0", 1)))
        .in_file("map.csv"),
        case(
            "CSV non-numeric cell below a comment line: the row as the file shows it",
            Input::File("s.yaml", csv_yaml()),
            Parse,
            "row 5, column 5",
            &["`y` is not a number"],
        )
        .with("map.csv", format!("# heights in metres\n{}", MAP_CSV.replacen("0,0,4,4,1,0", "0,0,4,4,y,0", 1)))
        .in_file("map.csv"),
        case(
            "CSV height map with a non-numeric cell",
            Input::File("s.yaml", csv_yaml()),
            Parse,
            "row 3, column 2",
            &["`x` is not a number"],
        )
        .with("map.csv", MAP_CSV.replacen("0,0,4,4,0,0", "0,x,4,4,0,0", 1))
        .in_file("map.csv"),
        case(
            "CSV height map with ragged rows",
            Input::File("s.yaml", csv_yaml()),
            Invalid,
            "row 4",
            &["row 4 = 5 cells", "expected 6 like the first row"],
        )
        .with("map.csv", MAP_CSV.replacen("0,0,4,4,1,0", "0,0,4,4,1", 1))
        .in_file("map.csv"),
        case("empty CSV height map", Input::File("s.yaml", csv_yaml()), Invalid, "", &["no rows", "holds no numbers"])
            .with("map.csv", "# nothing here\n\n")
            .in_file("map.csv"),
        case(
            "CSV height map with a header",
            Input::File("s.yaml", csv_yaml()),
            Parse,
            "row 1, column 1",
            &["`y0` is not a number"],
        )
        .with("map.csv", format!("y0,y1,y2,y3,y4,y5\n{MAP_CSV}"))
        .in_file("map.csv"),
        // --- GreedyPerspectives files --------------------------------------------------------
        case(
            "GP: bad method name",
            seq("method: sequential", "method: greedy"),
            Invalid,
            "planner.method",
            &["planner.method = greedy", "sequential, formation, optimal, myopic"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP: intrinsics [2500, 0, 3000]",
            seq_nth("intrinsics: [2500, 4000, 3000]", "intrinsics: [2500, 0, 3000]", 1),
            Invalid,
            "planner.world.agents[1].agent.camera.intrinsics[1]",
            &["= 0", "whole number of pixels >= 1"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP: fractional image height",
            seq_nth("intrinsics: [2500, 4000, 3000]", "intrinsics: [2500, 4000, 2999.5]", 2),
            Invalid,
            "planner.world.agents[2].agent.camera.intrinsics[2]",
            &["= 2999.5", "whole number"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP: NaN focal length",
            seq_nth("intrinsics: [2500, 4000, 3000]", "intrinsics: [.nan, 4000, 3000]", 3),
            Invalid,
            "planner.world.agents[3].agent.camera.intrinsics[0]",
            &["planner.world.agents[3].agent.camera.intrinsics[0] = NaN", "must be a finite number > 0"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP: tilt out of range",
            seq("tilt: 1.2", "tilt: 4"),
            Invalid,
            "planner.world.agents[0].agent.camera.tilt",
            &["= 4", "within [0, 3.14"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP: missing map file",
            seq_unedited(),
            Invalid,
            "planner.world.map.file",
            &["experiments/split/map.npy", "no such file", "map.npy"],
        ),
        case(
            "GP: garbage map.npy",
            seq_unedited(),
            Parse,
            // As for native files: no field, the .npy named.
            "",
            &["not a valid .npy file"],
        )
        .with("map.npy", b"\x93NUMPY garbage".to_vec())
        .in_file("map.npy"),
        case(
            "GP: negative height in map.npy",
            seq_unedited(),
            Invalid,
            // The cell as the .npy shows it, with the .npy named.
            "[0][1]",
            &["map.npy: [0][1] = -1", "a height must be a finite number >= 0"],
        )
        .with("map.npy", {
            let mut h = vec![0.0; 900];
            h[1] = -1.0;
            npy("(30, 30)", &h)
        })
        .in_file("map.npy"),
        case("GP: 1-D map.npy", seq_unedited(), Invalid, "shape", &["shape = [900]", "2-D array"])
            .with("map.npy", npy("(900,)", &[0.0; 900]))
            .in_file("map.npy"),
        case(
            "GP: NaN height in map.npy",
            seq_unedited(),
            Invalid,
            "[29][29]",
            &["map.npy: [29][29] = NaN", "a height must be a finite number >= 0"],
        )
        .with("map.npy", {
            let mut h = vec![0.0; 900];
            h[899] = f64::NAN;
            npy("(30, 30)", &h)
        })
        .in_file("map.npy"),
        case(
            "GP: map.npy whose shape overflows",
            seq_unedited(),
            Invalid,
            "shape",
            &["shape = [4294967296, 4294967296]", "more than 268435456 values"],
        )
        .with("map.npy", npy("(4294967296, 4294967296)", &[0.0; 4]))
        .in_file("map.npy"),
        case("GP: empty map.npy", seq_unedited(), Invalid, "shape", &["shape = [30, 0]", "the array is empty"])
            .with("map.npy", npy("(30, 0)", &[]))
            .in_file("map.npy"),
        case(
            "GP: agent start pose inside an obstacle",
            seq("startPose: [12, 3, 5, -1]", "startPose: [12.5, 12.5, 5, -1]"),
            Invalid,
            "planner.world.agents[1].agent.startPose",
            &["(12.5, 12.5, 5)", "inside an obstacle", "cell (12, 12) is 5.5 m high"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP: agent outside the map",
            seq("startPose: [19, 3, 5, 2]", "startPose: [31, 3, 5, 2]"),
            Invalid,
            "planner.world.agents[2].agent.startPose",
            &["(31, 3)", "outside the map"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP: agent at altitude 0",
            seq("startPose: [15.5, 1, 5, 0]", "startPose: [15.5, 1, 0, 0]"),
            Invalid,
            "planner.world.agents[0].agent.startPose[2]",
            &["= 0", "> 0"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP: stepSize 0",
            seq("stepSize: 0.3", "stepSize: 0"),
            Invalid,
            "planner.world.time.stepSize",
            &["= 0", "> 0"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP: state_resolution.heading 0",
            seq("heading: 8", "heading: 0"),
            Invalid,
            "planner.world.state_resolution.heading",
            &["= 0", "1..=3600"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP: horizon longer than the actor trajectories",
            seq("horizon: 15", "horizon: 16"),
            Invalid,
            "planner.world.actors[0].actor.trajectory",
            &["= 15 poses", "shorter than the horizon (16 steps)"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP: actor trajectory leaving the map",
            seq("[17, 6, 0.1]", "[17, 31, 0.1]"),
            Invalid,
            "planner.world.actors[0].actor.trajectory[1]",
            &["planner.world.actors[0].actor.trajectory[1] = (17, 31)", "outside the map", "y in [0, 30)"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP: second actor starting at negative x",
            seq("[15, 4, 0]", "[-1, 4, 0]"),
            Invalid,
            "planner.world.actors[1].actor.trajectory[0]",
            &["= (-1, 4)", "outside the map", "x in [0, 30)"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP: trajectory row with 2 numbers",
            seq("[17, 6, 0.1]", "[17, 6]"),
            Parse,
            "planner.world.actors[0].actor.trajectory[1]",
            &["invalid length 2"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP: negative max translation velocity",
            seq("max_translation_velocity: 0.8", "max_translation_velocity: -0.8"),
            Invalid,
            "planner.world.action_space.max_translation_velocity",
            &["= -0.8", ">= 0"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP: zero map gridSize",
            seq_nth("gridSize: 1", "gridSize: 0", 1),
            Invalid,
            "planner.world.map.gridSize",
            &["= 0", "> 0"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP: lattice gridSize differs from the map's",
            seq_nth("gridSize: 1", "gridSize: 2", 0),
            Unsupported,
            "planner.world.state_resolution.gridSize",
            &["2 differs from map.gridSize (1)"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP: unknown key in an agent's camera",
            seq("tilt: 1.2 # rad from straight down (approx 60 deg)", "tilt: 1.2\n            fov: 1.0"),
            Parse,
            "planner.world.agents[0].agent.camera.fov",
            &["unknown field `fov`", "expected `intrinsics` or `tilt`"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP: string for the horizon",
            seq("horizon: 15", "horizon: fifteen"),
            Parse,
            "planner.world.time.horizon",
            &["invalid u64", "line 8"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP: iterations 0",
            seq("iterations: 1", "iterations: 0"),
            Invalid,
            "planner.iterations",
            &["= 0", ">= 1"],
        )
        .with("map.npy", map_npy()),
        // Formation errors use the file's names (`height`, `agents_per_actor`,
        // `intrinsics`), not the native ones.
        case(
            "GP form.yaml: formation height 0",
            form("      height: 5", "      height: 0"),
            Invalid,
            "planner.world.formation.height",
            &["planner.world.formation.height = 0", "> 0"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP form.yaml: formation focal length 0",
            form("intrinsics: [2500, 4000, 3000]", "intrinsics: [0, 4000, 3000]"),
            Invalid,
            "planner.world.formation.camera.intrinsics[0]",
            &["planner.world.formation.camera.intrinsics[0] = 0", "> 0"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP form.yaml: agents_per_actor 0",
            form("agents_per_actor: 2", "agents_per_actor: 0"),
            Invalid,
            "planner.world.formation.agents_per_actor",
            &["planner.world.formation.agents_per_actor = 0", ">= 1"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP form.yaml: negative formation radius",
            form("radius: 5", "radius: -5"),
            Invalid,
            "planner.world.formation.radius",
            &["planner.world.formation.radius = -5", "> 0"],
        )
        .with("map.npy", map_npy()),
        case(
            "GP form.yaml: formation image width 0",
            form("intrinsics: [2500, 4000, 3000]", "intrinsics: [2500, 0, 3000]"),
            Invalid,
            "planner.world.formation.camera.intrinsics[1]",
            &["= 0", "whole number of pixels"],
        )
        .with("map.npy", map_npy()),
        // --- GreedyPerspectives starts.csv ----------------------------------------------------
        case(
            "starts.csv with a non-numeric cell",
            Input::GpStarts(0),
            Parse,
            "row 3, column 2",
            &["`abc` is not a number"],
        )
        .with_gp()
        .with("starts.csv", starts_edited("12,3,5,-1.5", "12,abc,5,-1.5")),
        case(
            "starts.csv with 3 columns",
            Input::GpStarts(0),
            Invalid,
            "row 1",
            &["= 3 columns", "expected 4: x, y, z, theta"],
        )
        .with_gp()
        .with("starts.csv", "x,y,z\n15,1,5\n12,3,5\n16,6,5\n19,3,5\n"),
        case(
            "starts.csv with a ragged row",
            Input::GpStarts(0),
            Invalid,
            "row 4",
            &["= 3 cells", "expected 4 like the first row"],
        )
        .with_gp()
        .with("starts.csv", starts_edited("16,6,5,-3.1415", "16,6,5")),
        case(
            "starts.csv row count not a multiple of the drone count",
            Input::GpStarts(0),
            Invalid,
            "",
            &["6 rows", "not a whole number of configurations of 4 drones"],
        )
        .with_gp()
        .with("starts.csv", "x,y,z,theta\n15,1,5,0\n12,3,5,-1.5\n16,6,5,-3.1415\n19,3,5,1.5\n14,1,5,0\n12,4,5,-1.5\n"),
        case(
            "starts.csv start set index out of range",
            Input::GpStarts(10),
            Invalid,
            "start set",
            &["start set = 10", "10 configurations"],
        )
        .with_gp()
        .with("starts.csv", corpus_file("split/starts.csv")),
        // A bad pose names the CSV's set, drone and data row (1-based, header
        // not counted), and the coordinate when one is at fault.
        case(
            "starts.csv configuration with a drone inside an obstacle",
            Input::GpStarts(0),
            Invalid,
            "set 0, drone 1 (data row 2)",
            &["set 0, drone 1 (data row 2) = (12.5, 12.5, 5)", "inside an obstacle", "cell (12, 12)"],
        )
        .with_gp()
        .with("starts.csv", starts_edited("12,3,5,-1.5", "12.5,12.5,5,-1.5")),
        case(
            "starts.csv configuration 3 with a drone outside the map",
            Input::GpStarts(3),
            Invalid,
            "set 3, drone 1 (data row 14)",
            &["set 3, drone 1 (data row 14) = (31, 1)", "outside the map", "x in [0, 30)"],
        )
        .with_gp()
        .with("starts.csv", starts_edited("10,1,5,-1.5", "31,1,5,-1.5")),
        case(
            "starts.csv configuration 3 with a drone at altitude 0",
            Input::GpStarts(3),
            Invalid,
            "set 3, drone 2 (data row 15), z",
            &["set 3, drone 2 (data row 15), z = 0", "> 0"],
        )
        .with_gp()
        .with("starts.csv", starts_edited("13,7,5,-3.1415", "13,7,0,-3.1415")),
        case(
            "starts.csv with nan",
            Input::GpStarts(0),
            Invalid,
            "set 0, drone 0 (data row 1), x",
            &["set 0, drone 0 (data row 1), x = NaN", "must be a finite number"],
        )
        .with_gp()
        .with("starts.csv", starts_edited("15,1,5,0", "nan,1,5,0")),
        case(
            "starts.csv with an infinite y",
            Input::GpStarts(0),
            Invalid,
            "set 0, drone 2 (data row 3), y",
            &["set 0, drone 2 (data row 3), y = -inf", "must be a finite number"],
        )
        .with_gp()
        .with("starts.csv", starts_edited("16,6,5,-3.1415", "16,-inf,5,-3.1415")),
        case(
            "starts.csv with an infinite theta",
            Input::GpStarts(0),
            Invalid,
            "set 0, drone 3 (data row 4), theta",
            &["set 0, drone 3 (data row 4), theta = inf", "must be a finite number"],
        )
        .with_gp()
        .with("starts.csv", starts_edited("19,3,5,1.5", "19,3,5,inf")),
        case(
            "starts.csv last configuration (set 9) with a drone on the map's far edge",
            Input::GpStarts(9),
            Invalid,
            "set 9, drone 0 (data row 37)",
            &["set 9, drone 0 (data row 37) = (30, 2)", "outside the map"],
        )
        .with_gp()
        .with("starts.csv", starts_edited("17,2,5,0\n11,2,5", "30,2,5,0\n11,2,5")),
        case("starts.csv header only", Input::GpStarts(0), Invalid, "", &["no rows"])
            .with_gp()
            .with("starts.csv", "x,y,z,theta\n"),
        case("starts.csv missing", Input::GpStarts(0), Io, "", &["starts.csv"]).with_gp(),
        case(
            "start_configurations for 0 drones",
            Input::StartConfigs(0),
            Invalid,
            "drones",
            &["drones = 0", "a start configuration needs at least one drone"],
        )
        .with("starts.csv", corpus_file("split/starts.csv")),
        // --- Found by fuzzing (fuzz/, issue 18) -----------------------------------------
        // The inputs the fuzz targets found, minimised to the defect they hit.
        // glTF: keys far apart over the step gave a horizon that overflowed
        // the integer it was cast to (a panic in debug builds).
        case(
            "glTF: animation keys too far apart for the step",
            Input::File("scene.gltf", animated_gltf(2f32.powi(100), "{}", 0)),
            Invalid,
            "time.horizon",
            &["time.horizon = 2.535301200456459e30", "more than 100000 steps"],
        ),
        // glTF: a GLB header declaring less than its own 12 bytes made the
        // gltf crate subtract past zero (a panic in debug builds).
        case(
            "glTF: GLB header declaring a length under 12 bytes",
            Input::File("scene.glb", [b"glTF".as_slice(), &2u32.to_le_bytes(), &11u32.to_le_bytes(), b"JSON"].concat()),
            Parse,
            "",
            &["not a valid glTF 2.0 file", "declares a length of 11 bytes"],
        ),
        // glTF: the gltf crate's validator read a primitive's POSITION
        // accessor before checking its index (a panic).
        case(
            "glTF: POSITION naming an accessor the file does not have",
            Input::File(
                "scene.gltf",
                gltf_doc(
                    r#""meshes": [{"primitives": [{"attributes": {"POSITION": 5}}]}], "nodes": [{"mesh": 0}]"#,
                    &[0; 4],
                    None,
                ),
            ),
            Invalid,
            "meshes[0].primitives[0].attributes.POSITION",
            &["POSITION = 5", "no such accessor (the file has 0)"],
        ),
        // glTF: an animation target's path is not validated by the gltf
        // crate, which unwraps it (a panic).
        case(
            "glTF: animation channel with an unknown target path",
            Input::File(
                "scene.gltf",
                String::from_utf8(animated_gltf(1.0, "{}", 0))
                    .expect("JSON")
                    .replace(r#""path": "translation""#, r#""path": "position""#)
                    .into_bytes(),
            ),
            Invalid,
            "animations[0].channels[0].target.path",
            &["expected \"translation\", \"rotation\", \"scale\" or \"weights\""],
        ),
        // .npy: npyz's header parser takes exponential time on deeply nested
        // brackets (a 120-byte header ran for minutes).
        case(
            ".npy header nesting brackets deeply",
            Input::File("s.yaml", npy_yaml().into_bytes()),
            Parse,
            "",
            &["not a valid .npy file", "nests brackets 21 deep"],
        )
        .with("map.npy", npy_raw("<f8", "[[[[[[[[[[[[[[[[[[[(6, 6)]]]]]]]]]]]]]]]]]]]", &[0; 288]))
        .in_file("map.npy"),
        // --- Lengths checked against the file (issue 27) -----------------------------------
        // A length or count that a parser (npyz, the gltf crate, the COLMAP
        // reader) would allocate from is held to what the file has before it
        // gets there: kind Parse (the file is malformed), naming the length
        // and its value. Each claims 3.5 GiB or more: under the default
        // budget (4 GiB) where it can, so that the budget does not refuse it
        // first.
        case(
            ".npy v2 header length 0xdfdfdf00 in a 13-byte file (issue 27)",
            Input::File("s.yaml", npy_yaml().into_bytes()),
            Parse,
            "header length",
            &["header length = 3755990784", "exceeds the file's 13 bytes", "not a valid .npy file"],
        )
        .with("map.npy", NPY_HUGE_HEADER)
        .in_file("map.npy"),
        case(
            ".npy v1 header length 65535 in a 12-byte file",
            Input::File("s.yaml", npy_yaml().into_bytes()),
            Parse,
            "header length",
            &["header length = 65535", "exceeds the file's 12 bytes (2 after the 10-byte preamble)"],
        )
        .with("map.npy", *b"\x93NUMPY\x01\x00\xff\xff{'")
        .in_file("map.npy"),
        case(
            ".npy v3 header length one past the file",
            Input::File("s.yaml", npy_yaml().into_bytes()),
            Parse,
            "header length",
            &["header length = 129", "exceeds the file's 140 bytes (128 after the 12-byte preamble)"],
        )
        .with("map.npy", {
            let mut b = patch_u32(b"\x93NUMPY\x03\x00\0\0\0\0".to_vec(), 8, 129);
            b.extend([b' '; 128]);
            b
        })
        .in_file("map.npy"),
        case(
            "GLB header length past the end of the file",
            Input::File("scene.glb", patch_u32(triangle_glb(36), 8, HUGE_U32)),
            Parse,
            "GLB header length",
            &["GLB header length = 3755990784", "exceeds the file's", "not a valid glTF 2.0 file"],
        ),
        case(
            "GLB JSON chunk length past the end of the file",
            Input::File("scene.glb", {
                let glb = triangle_glb(36);
                let len = glb.len() as u32;
                patch_u32(patch_u32(glb, 12, HUGE_U32), 8, len)
            }),
            Parse,
            "JSON chunk length",
            &["JSON chunk length = 3755990784", "follow the chunk's header at byte 12", "not a valid glTF 2.0 file"],
        ),
        case(
            "GLB BIN chunk length past the end of the file",
            Input::File("scene.glb", {
                let glb = triangle_glb(36);
                let at = glb_bin_header(&glb);
                patch_u32(glb, at, HUGE_U32)
            }),
            Parse,
            "BIN chunk length",
            &["BIN chunk length = 3755990784", "exceeds the 36 bytes that follow the chunk's header"],
        ),
        case(
            "GLB buffer byteLength over its BIN chunk",
            Input::File("scene.glb", triangle_glb(u64::from(HUGE_U32))),
            Parse,
            "buffers[0].byteLength",
            &["buffers[0].byteLength = 3755990784", "exceeds the 36 bytes of the GLB's BIN chunk"],
        ),
        case(
            "glTF data-URI buffer byteLength over what its base64 holds",
            Input::File("scene.gltf", gltf_doc(&triangle_members(3), &f32_bytes(&TRIANGLE), Some(HUGE_U32.into()))),
            Parse,
            "buffers[0].byteLength",
            &["buffers[0].byteLength = 3755990784", "exceeds the 36 bytes of its data URI"],
        ),
        case(
            "glTF external buffer file shorter than its byteLength",
            Input::File("scene.gltf", external_buffer_gltf("tri.bin", HUGE_U32.into())),
            Parse,
            "buffers[0].byteLength",
            &["buffers[0].byteLength = 3755990784", "exceeds the 36 bytes of file", "tri.bin"],
        )
        .with("tri.bin", f32_bytes(&TRIANGLE)),
        case(
            "glTF file: URI naming a device",
            Input::File("scene.gltf", external_buffer_gltf("file:///dev/zero", 36)),
            Invalid,
            "buffers[0].uri",
            &["buffers[0].uri = file:///dev/zero", "not a regular file"],
        ),
        // The gltf crate unwraps the percent-decoding of a relative URI.
        case(
            "glTF buffer URI whose percent-escapes are not UTF-8",
            Input::File("scene.gltf", external_buffer_gltf("tri%FF.bin", 36)),
            Invalid,
            "buffers[0].uri",
            &["buffers[0].uri = tri%FF.bin", "do not decode to UTF-8"],
        ),
        case(
            "COLMAP cameras.bin claiming 0xdfdfdf00dfdfdf00 cameras",
            Input::ColmapBinary,
            Invalid,
            "header, NUM_CAMERAS",
            &["NUM_CAMERAS = 16131857585113390848", "cannot fit in the file"],
        )
        .with("cameras.bin", patch_u64(one_camera_bin(), 0, 0xdfdf_df00_dfdf_df00))
        .with("images.bin", one_image_bin())
        .in_file("cameras.bin"),
        case(
            "COLMAP images.bin claiming 2^32 images",
            Input::ColmapBinary,
            Invalid,
            "header, NUM_IMAGES",
            &["NUM_IMAGES = 4294967296", "cannot fit in the file"],
        )
        .with("cameras.bin", one_camera_bin())
        .with("images.bin", patch_u64(one_image_bin(), 0, 1 << 32))
        .in_file("images.bin"),
        case(
            "COLMAP images.bin image claiming 0xdfdfdf00 2D points",
            Input::ColmapBinary,
            Invalid,
            "image 1 (record 0), NUM_POINTS2D",
            &["NUM_POINTS2D = 3755990784", "cannot fit in the file"],
        )
        .with("cameras.bin", one_camera_bin())
        .with("images.bin", {
            let b = one_image_bin();
            let at = b.len() - 8;
            patch_u64(b, at, HUGE_U32.into())
        })
        .in_file("images.bin"),
        case(
            "COLMAP points3D.bin point claiming a track of 0xdfdfdf00",
            Input::ColmapBinary,
            Invalid,
            "point 1 (record 0), TRACK_LENGTH",
            &["TRACK_LENGTH = 3755990784", "cannot fit in the file"],
        )
        .with("cameras.bin", one_camera_bin())
        .with("images.bin", one_image_bin())
        .with("points3D.bin", one_point_bin(HUGE_U32.into()))
        .in_file("points3D.bin"),
        // --- Over the memory budget, and files that never end ----------------------------
        // Claimed sizes are checked against the memory budget (default 4 GiB,
        // vp4d::budget) before anything is allocated for them; so is the size
        // of every file read whole. Files too large for the budget are sparse.
        case(
            ".npy header claiming 16384 x 16384 float32 values",
            Input::File("s.yaml", npy_yaml().into_bytes()),
            TooLarge,
            "shape",
            &["shape = [16384, 16384]", "5.0 GiB", "over the memory budget of 4.0 GiB"],
        )
        .with("map.npy", npy_raw("<f4", "(16384, 16384)", &[0; 16]))
        .in_file("map.npy"),
        case(
            ".npy file larger than the memory budget",
            Input::File("s.yaml", npy_yaml().into_bytes()),
            TooLarge,
            "file size",
            &["file size = 5368709120 bytes", "over the memory budget"],
        )
        .with_sized("map.npy", npy("(6, 6)", &base_heights()), OVER_BUDGET)
        .in_file("map.npy"),
        case(
            "scenario file larger than the memory budget",
            Input::Path("big.yaml"),
            TooLarge,
            "file size",
            &["file size = 5368709120 bytes", "reading the file would need"],
        )
        .with_sized("big.yaml", base_yaml(), OVER_BUDGET),
        case(
            "height map naming a device that never ends",
            Input::File("s.yaml", yaml_map("  npy: /dev/zero").into_bytes()),
            Io,
            "height_map.npy",
            &["not a regular file"],
        )
        .in_file("/dev/zero"),
        case(
            "glTF buffer claiming 2^40 bytes",
            Input::File("scene.gltf", gltf_doc(&triangle_members(3), &f32_bytes(&TRIANGLE), Some(1 << 40))),
            TooLarge,
            "buffers[0].byteLength",
            &["buffers[0].byteLength = 1099511627776", "over the memory budget"],
        ),
        case(
            "glTF accessor claiming 2^40 positions",
            Input::File("scene.gltf", gltf_doc(&triangle_members(1 << 40), &f32_bytes(&TRIANGLE), None)),
            TooLarge,
            r#"nodes[0] "Plate".mesh.primitives[0].attributes.POSITION"#,
            &["= count 1099511627776", "decoding the mesh would need", "over the memory budget"],
        ),
        case(
            "glTF scene sampled over a long horizon with many nodes",
            Input::File("scene.gltf", animated_gltf(0.99, r#"{"vp4d": {"step": 1e-5}}"#, 399)),
            TooLarge,
            "time.horizon",
            &["time.horizon = 99001", "sampling the scene would need", "over the memory budget"],
        ),
        case(
            "glTF file larger than the memory budget",
            Input::Path("big.glb"),
            TooLarge,
            "file size",
            &["file size = 5368709120 bytes"],
        )
        .with_sized("big.glb", b"glTF".to_vec(), OVER_BUDGET),
        case(
            "glTF external buffer larger than the memory budget",
            Input::File(
                "scene.gltf",
                format!(
                    r#"{{"asset": {{"version": "2.0"}}, "buffers": [{{"byteLength": 36, "uri": "big.bin"}}], {}}}"#,
                    triangle_members(3)
                )
                .into_bytes(),
            ),
            TooLarge,
            "file size",
            &["file size = 5368709120 bytes"],
        )
        .with_sized("big.bin", f32_bytes(&TRIANGLE), OVER_BUDGET)
        .in_file("big.bin"),
        case(
            "glTF external buffer naming a device",
            Input::File(
                "scene.gltf",
                format!(
                    r#"{{"asset": {{"version": "2.0"}}, "buffers": [{{"byteLength": 36, "uri": "/dev/zero"}}], {}}}"#,
                    triangle_members(3)
                )
                .into_bytes(),
            ),
            Invalid,
            "buffers[0].uri",
            &["buffers[0].uri = /dev/zero", "not a regular file"],
        ),
        // A count the rest of the file cannot hold is refused as corrupt
        // before the budget is even asked (nothing is allocated for it).
        case(
            "COLMAP points3D.bin header claiming 2^40 points",
            Input::ColmapBinary,
            Invalid,
            "header, NUM_POINTS3D",
            &["NUM_POINTS3D = 1099511627776", "cannot fit in the file"],
        )
        .with("cameras.bin", one_camera_bin())
        .with("images.bin", one_image_bin())
        .with("points3D.bin", [(1u64 << 40).to_le_bytes().as_slice(), &[0; 64]].concat())
        .in_file("points3D.bin"),
        case(
            "COLMAP points3D.bin larger than the memory budget",
            Input::ColmapBinary,
            TooLarge,
            "file size",
            &["file size = 5368709120 bytes", "over the memory budget"],
        )
        .with("cameras.bin", one_camera_bin())
        .with("images.bin", one_image_bin())
        .with_sized("points3D.bin", 1u64.to_le_bytes(), OVER_BUDGET)
        .in_file("points3D.bin"),
    ]
}

// ---------------------------------------------------------------------------
// The runner
// ---------------------------------------------------------------------------

/// Runs a case's input; only the error matters, so a success is `Ok(())`.
fn run_input(input: &Input, dir: &Path) -> vp4d::Result<()> {
    match input {
        Input::Text(format, text) => Scenario::from_text(text, *format, dir).map(drop),
        Input::File(name, bytes) => {
            let p = dir.join(name);
            std::fs::write(&p, bytes).expect("write case file");
            Scenario::load(p).map(drop)
        }
        Input::Path(name) => Scenario::load(dir.join(name)).map(drop),
        Input::GpStarts(k) => {
            let s = Scenario::load(dir.join("seq.yaml")).expect("the unedited seq.yaml loads");
            s.with_gp_starts(&dir.join("starts.csv"), *k).map(drop)
        }
        Input::StartConfigs(n) => gp::start_configurations(&dir.join("starts.csv"), *n).map(drop),
        Input::ColmapBinary => colmap::load_binary(dir).map(drop),
    }
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(non-string panic)".into())
}

/// Every mismatch between `e` and the case, as text.
fn check(case: &Case, dir: &Path, e: &Error) -> Vec<String> {
    let shown = e.to_string();
    let mut bad = Vec::new();
    if e.kind() != case.kind {
        bad.push(format!("kind {:?}, expected {:?}", e.kind(), case.kind));
    }
    if e.field() != case.field {
        bad.push(format!("field {:?}, expected {:?}", e.field(), case.field));
    }
    for s in case.says {
        if !shown.contains(s) {
            bad.push(format!("message lacks {s:?}"));
        }
    }
    if let Some(v) = e.value() {
        if !shown.contains(v) {
            bad.push(format!("message lacks the value {v:?}"));
        }
    }
    if e.message().contains("error: ") {
        bad.push("message contains a stray `error: `".into());
    }
    if e.message().trim().is_empty() {
        bad.push("empty message".into());
    }
    if shown.contains('\n') {
        bad.push("message spans several lines".into());
    }
    match case.file {
        Some(name) => {
            let want = dir.join(name);
            if e.file() != Some(want.as_path()) {
                bad.push(format!("file {:?}, expected {}", e.file(), want.display()));
            }
            if !shown.starts_with(&format!("{}: ", want.display())) {
                bad.push(format!("message does not start with the path {}", want.display()));
            }
        }
        None => {
            if let Some(f) = e.file() {
                bad.push(format!("file {}, expected none", f.display()));
            }
        }
    }
    if !bad.is_empty() {
        bad.push(format!("(message: {shown})"));
    }
    bad
}

fn run_cases(cases: Vec<Case>) -> (usize, Vec<String>) {
    let n = cases.len();
    let mut failures = Vec::new();
    for case in &cases {
        let dir = tempfile::tempdir().expect("temp dir");
        for (name, bytes) in &case.files {
            std::fs::write(dir.path().join(name), bytes).expect("write side file");
        }
        for (name, head, len) in &case.sized {
            let f = std::fs::File::create(dir.path().join(name)).expect("create sized side file");
            std::io::Write::write_all(&mut &f, head).expect("write sized side file");
            f.set_len(*len).expect("extend sized side file");
        }
        let outcome = catch_unwind(AssertUnwindSafe(|| run_input(&case.input, dir.path())));
        let problems = match outcome {
            Err(p) => vec![format!("PANICKED: {}", panic_text(p.as_ref()))],
            Ok(Ok(_)) => vec!["loaded without an error".to_string()],
            Ok(Err(e)) => {
                // Shown with `--nocapture`: the whole catalogue of messages.
                println!("{:<60} {:?} | {e}", case.name, e.kind());
                check(case, dir.path(), &e)
            }
        };
        if !problems.is_empty() {
            failures.push(format!("- {}:\n    {}", case.name, problems.join("\n    ")));
        }
    }
    (n, failures)
}

#[test]
fn bad_inputs_are_rejected_with_clear_messages() {
    if !common::have_corpus() {
        return;
    }
    let (n, failures) = run_cases(cases());
    println!("{n} cases");
    assert!(n >= 40, "only {n} cases");
    assert!(failures.is_empty(), "{} of {n} bad-input cases failed:\n{}", failures.len(), failures.join("\n"));
}

// ---------------------------------------------------------------------------
// Positive controls: the valid bases load, so the cases above test one defect each.
// ---------------------------------------------------------------------------

fn assert_base_world(s: &Scenario) {
    let w = &s.world;
    assert_eq!((w.map().nx(), w.map().ny()), (6, 6));
    assert_eq!(w.map().height(2, 3), 4.0);
    assert_eq!(w.map().height(1, 5), 0.5);
    assert_eq!(w.map().height(3, 4), 1.0);
    assert_eq!(w.actors().len(), 1);
    assert_eq!(w.actors()[0].trajectory().len(), 3);
    assert_eq!(w.drones().len(), 1);
    assert_eq!(w.drones()[0].camera.focal_px, 500.0);
    assert_eq!(w.time().horizon, 3);
}

#[test]
fn the_base_documents_load() {
    let dir = tempfile::tempdir().unwrap();
    for (format, text) in
        [(Format::Yaml, base_yaml()), (Format::Json, BASE_JSON.to_string()), (Format::Toml, BASE_TOML.to_string())]
    {
        let s = Scenario::from_text(&text, format, dir.path())
            .unwrap_or_else(|e| panic!("base {format:?} does not load: {e}"));
        assert_base_world(&s);
    }
    let p = dir.path().join("tiny.yaml");
    std::fs::write(&p, base_yaml()).unwrap();
    assert_base_world(&Scenario::load(&p).unwrap());
    // A UTF-8 byte-order mark (as some Windows editors write) is accepted.
    std::fs::write(&p, format!("\u{feff}{}", base_yaml())).unwrap();
    assert_base_world(&Scenario::load(&p).unwrap());
    // Three drones, all valid.
    let three = base_yaml() + &MORE_DRONES_BAD_THIRD.replace("focal_px: -5.0", "focal_px: 5.0");
    let s = Scenario::from_text(&three, Format::Yaml, dir.path()).unwrap();
    assert_eq!(s.world.drones().len(), 3);
    // Drones may start close together when their safety radii allow it:
    // without radii (as in the reference), or far enough apart in altitude.
    let close = base_yaml() + &SECOND_DRONE_NEAR_FIRST.replace("    safety_radius: 0.6\n", "");
    assert_eq!(Scenario::from_text(&close, Format::Yaml, dir.path()).unwrap().world.drones().len(), 2);
    let stacked = base_yaml() + &SECOND_DRONE_NEAR_FIRST.replace("3.0, 0.0]", "4.0, 0.0]");
    assert_eq!(Scenario::from_text(&stacked, Format::Yaml, dir.path()).unwrap().world.drones().len(), 2);
}

#[test]
fn a_short_trajectory_with_hold_last_loads() {
    let text = edited(&base_yaml(), &[("      - [1.5, 3.5, 0.0]\n", "    extend: hold_last\n")]);
    let s = Scenario::from_text(&text, Format::Yaml, Path::new(".")).unwrap();
    let t = s.world.actors()[0].trajectory();
    assert_eq!(t.len(), 3);
    assert_eq!((t[2].x, t[2].y), (1.5, 2.5));
}

#[test]
fn npy_and_csv_height_maps_load() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("map.npy"), npy("(6, 6)", &base_heights())).unwrap();
    let s = Scenario::from_text(&yaml_map("  npy: map.npy"), Format::Yaml, dir.path()).unwrap();
    assert_base_world(&s);
    // Spaces and tabs around the numbers, comments and blank lines are accepted.
    let spaced = "# x-major\n 0 ,0, 0 ,0,0,0\n0,0,0,0,0, 0.5\n\n0,0,\t4,4 ,0,0\n0 , 0 , 4 , 4 , 1 , 0\n0,0,0,0,0,0\n0,0,0,0,0,0\n";
    std::fs::write(dir.path().join("map.csv"), spaced).unwrap();
    let s = Scenario::from_text(&yaml_map("  csv: map.csv"), Format::Yaml, dir.path()).unwrap();
    assert_base_world(&s);
}

#[test]
fn the_greedy_perspectives_controls_load() {
    if !common::have_corpus() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("seq.yaml"), corpus_file("split/seq.yaml")).unwrap();
    std::fs::write(d.join("map.npy"), corpus_file("split/map.npy")).unwrap();
    let s = Scenario::load(d.join("seq.yaml")).unwrap();
    assert_eq!(s.world.drones().len(), 4);
    let csv = corpus_file("split/starts.csv");
    std::fs::write(d.join("starts.csv"), &csv).unwrap();
    for k in [0, 9] {
        let moved = s.with_gp_starts(&d.join("starts.csv"), k).unwrap();
        assert_eq!(moved.world.drones().len(), 4);
    }
    assert_eq!(gp::start_configurations(&d.join("starts.csv"), 4).unwrap().len(), 10);
    // Messy spacing as in the README (`8,8 ,5,-1.5`) is accepted.
    let spaced = String::from_utf8(csv).unwrap().replace("15,1,5,0", "15 , 1,5 ,0");
    std::fs::write(d.join("spaced.csv"), spaced).unwrap();
    let first = s.with_gp_starts(&d.join("spaced.csv"), 0).unwrap();
    assert_eq!(first.world.drones()[0].start.x, 15.0);
    assert_eq!(first.world.drones()[0].start.y, 1.0);
    // A byte-order mark and no header (as a spreadsheet may save it).
    let bom = format!("\u{feff}{}", corpus_text("split/starts.csv").replacen("x,y,z,theta\n", "", 1));
    std::fs::write(d.join("bom.csv"), bom).unwrap();
    let first = s.with_gp_starts(&d.join("bom.csv"), 0).unwrap();
    assert_eq!(first.world.drones()[0].start.x, 15.0);
    std::fs::write(d.join("form.yaml"), corpus_file("split/form.yaml")).unwrap();
    Scenario::load(d.join("form.yaml")).unwrap();
}

// ---------------------------------------------------------------------------
// Under a memory limit (issue 27)
// ---------------------------------------------------------------------------

/// Runs `vp4d args` under `ulimit -v 1000000` (about 1 GB of address space,
/// as a container or a DCC tool with a memory limit gives it): an allocation
/// the limit refuses aborts the process (exit 134, "memory allocation of N
/// bytes failed").
fn vp4d_under_ulimit(args: &[&std::ffi::OsStr]) -> std::process::Output {
    std::process::Command::new("sh")
        .arg("-c")
        .arg(r#"ulimit -v 1000000 && exec "$@""#)
        .arg("sh")
        .arg(env!("CARGO_BIN_EXE_vp4d"))
        .args(args)
        .env("VP4D_GPU", "off")
        .output()
        .expect("run sh")
}

/// `out` is a clean failure (exit 2, one `error:` line) whose message holds
/// every one of `says`.
fn assert_clean_error(what: &str, out: &std::process::Output, says: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{what}: exit {:?} (134 is an abort), stderr:\n{err}", out.status);
    assert!(err.starts_with("error: ") && err.trim_end().lines().count() == 1, "{what}: stderr:\n{err}");
    for s in says {
        assert!(err.contains(s), "{what}: stderr lacks {s:?}:\n{err}");
    }
}

#[test]
fn lengths_past_the_file_are_clean_errors_under_a_memory_limit() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scenario = d.join("s.yaml");
    std::fs::write(&scenario, yaml_map("  npy: map.npy")).unwrap();
    // The control: under the same limit, the scenario with a good map loads.
    std::fs::write(d.join("map.npy"), npy("(6, 6)", &base_heights())).unwrap();
    let out = vp4d_under_ulimit(&["validate".as_ref(), scenario.as_os_str()]);
    assert!(out.status.success(), "the control fails under the limit: {}", String::from_utf8_lossy(&out.stderr));
    // The 13-byte .npy claiming a 3.5 GiB header: before the check, npyz
    // allocated it and the process aborted (exit 134).
    std::fs::write(d.join("map.npy"), NPY_HUGE_HEADER).unwrap();
    let out = vp4d_under_ulimit(&["validate".as_ref(), scenario.as_os_str()]);
    assert_clean_error(
        "the 13-byte .npy",
        &out,
        &["map.npy: header length = 3755990784: exceeds the file's 13 bytes", "not a valid .npy file"],
    );
    // A GLB whose buffer claims 3.5 GiB more than its BIN chunk holds.
    let glb = d.join("scene.glb");
    std::fs::write(&glb, triangle_glb(u64::from(HUGE_U32))).unwrap();
    let out = vp4d_under_ulimit(&["validate".as_ref(), glb.as_os_str()]);
    assert_clean_error("the GLB", &out, &["scene.glb", "buffers[0].byteLength = 3755990784"]);
    // A COLMAP binary model whose image claims 3.5 G 2D points.
    let model = d.join("model");
    std::fs::create_dir(&model).unwrap();
    std::fs::write(model.join("cameras.bin"), one_camera_bin()).unwrap();
    let images = one_image_bin();
    let at = images.len() - 8;
    std::fs::write(model.join("images.bin"), patch_u64(images, at, HUGE_U32.into())).unwrap();
    let args = [
        "cluster".as_ref(),
        model.as_os_str(),
        "--method".as_ref(),
        "sequence".as_ref(),
        "--size".as_ref(),
        "2".as_ref(),
        "--json".as_ref(),
        "-".as_ref(),
    ];
    let out = vp4d_under_ulimit(&args);
    assert_clean_error(
        "the COLMAP model",
        &out,
        &["images.bin", "NUM_POINTS2D = 3755990784", "cannot fit in the file"],
    );
}

// ---------------------------------------------------------------------------
// The catalogue in tests/README.md
// ---------------------------------------------------------------------------

/// The C name of the status an error kind leaves the C ABI with.
fn c_status(kind: ErrorKind) -> &'static str {
    let status = vp4d::ffi::status_of(kind);
    // SAFETY: vp4d_status_str returns a static NUL-terminated string.
    unsafe { std::ffi::CStr::from_ptr(vp4d::ffi::vp4d_status_str(status)) }.to_str().unwrap()
}

/// How a case's input reaches vp4d, in a few words.
fn how(input: &Input) -> String {
    match input {
        Input::Text(f, _) => format!("{f:?} text"),
        Input::File(name, _) => format!("file {name}"),
        Input::Path(name) => format!("path {name}"),
        Input::GpStarts(k) => format!("starts.csv, configuration {k}"),
        Input::StartConfigs(n) => format!("starts.csv for {n} drones"),
        Input::ColmapBinary => "COLMAP binary model".to_string(),
    }
}

#[test]
fn the_catalogue_in_tests_readme_is_current() {
    if !common::have_corpus() {
        return;
    }
    use common::catalogue::{Entry, c_cases, check_readme, render};
    let mut entries: Vec<Entry> = cases()
        .iter()
        .map(|c| Entry {
            source: "bad_inputs.rs".into(),
            input: format!("{} ({})", c.name, how(&c.input)),
            status: format!("{} ({:?})", c_status(c.kind), c.kind),
            says: std::iter::once(format!("field {}", c.field)).chain(c.says.iter().map(|s| s.to_string())).collect(),
        })
        .collect();
    let rust = entries.len();
    let harness = c_cases("harness.c");
    let cluster = c_cases("cluster.c");
    // Every failing C call the programs make is listed (the extraction
    // found them: a broken parse would list none).
    assert!(harness.len() >= 100 && cluster.len() >= 20, "{} harness, {} cluster cases", harness.len(), cluster.len());
    entries.extend(harness);
    entries.extend(cluster);
    println!("{rust} Rust cases, {} C cases", entries.len() - rust);
    check_readme(&render(&entries));
}
