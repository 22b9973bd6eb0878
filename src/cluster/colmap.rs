//! Reading COLMAP sparse models (text and binary) and CSV pose lists into a
//! validated [`Model`], and writing models back as COLMAP text or binary.
//!
//! # COLMAP models
//!
//! The files are those of COLMAP's "Output Format" documentation,
//! <https://colmap.github.io/format.html>: `cameras`, `images` and
//! (optionally) `points3D`, each as `.txt` or `.bin`. A directory holding
//! both is read as binary, as COLMAP does. The rig and frame files of
//! COLMAP 3.12 and later (`rigs.*`, `frames.*`) are not read: the
//! documentation states that `cameras` and `images` keep their old layout,
//! and every image still carries its own world-to-camera pose.
//!
//! Text files: lines starting with `#` are comments and blank lines are
//! skipped; `cameras.txt` has `CAMERA_ID MODEL WIDTH HEIGHT PARAMS...`;
//! `images.txt` has two lines per image, `IMAGE_ID QW QX QY QZ TX TY TZ
//! CAMERA_ID NAME` and the `POINTS2D` line of `X Y POINT3D_ID` triples
//! (possibly empty: it is checked for well-formedness and dropped, since
//! the clustering does not use 2D points); `points3D.txt` has `POINT3D_ID X
//! Y Z R G B ERROR` followed by `(IMAGE_ID, POINT2D_IDX)` pairs. The `NAME`
//! is the rest of the line after `CAMERA_ID`, so names with spaces survive.
//!
//! Binary files are little-endian. The documentation page defers their byte
//! layout to COLMAP's reader, so it was checked against
//! `src/colmap/scene/reconstruction_io_binary.cc` and the id types of
//! `src/colmap/util/types.h` (`camera_t`, `image_t` and `point2D_t` are
//! `u32`, `point3D_t` is `u64`):
//!
//! - `cameras.bin`: `u64` count; per camera `u32 camera_id`, `i32
//!   model_id`, `u64 width`, `u64 height`, then as many `f64` parameters as
//!   the model has (the table below);
//! - `images.bin`: `u64` count; per image `u32 image_id`, `f64 qw qx qy
//!   qz`, `f64 tx ty tz`, `u32 camera_id`, the name's bytes ending in a NUL,
//!   `u64 num_points2D`, then per 2D point `f64 x`, `f64 y`, `u64
//!   point3D_id` (`u64::MAX`, that is -1, when it has none);
//! - `points3D.bin`: `u64` count; per point `u64 point3D_id`, `f64 x y z`,
//!   `u8 r g b`, `f64 error`, `u64 track_length`, then per track element
//!   `u32 image_id`, `u32 point2D_idx`.
//!
//! Camera models (id, name, parameter count), from `src/colmap/sensor/models.h`:
//! 0 `SIMPLE_PINHOLE` 3, 1 `PINHOLE` 4, 2 `SIMPLE_RADIAL` 4, 3 `RADIAL` 5,
//! 4 `OPENCV` 8, 5 `OPENCV_FISHEYE` 8, 6 `FULL_OPENCV` 12, 7 `FOV` 5,
//! 8 `SIMPLE_RADIAL_FISHEYE` 4, 9 `RADIAL_FISHEYE` 5, 10 `THIN_PRISM_FISHEYE`
//! 12, 11 `RAD_TAN_THIN_PRISM_FISHEYE` 16, 12 `SIMPLE_DIVISION` 4,
//! 13 `DIVISION` 5, 14 `SIMPLE_FISHEYE` 3, 15 `FISHEYE` 4, 16 `EUCM` 6. Model 17
//! (`EQUIRECTANGULAR`) is refused: a spherical camera has no pinhole part,
//! and the clustering casts pinhole rays.
//!
//! # Validation
//!
//! Every error names the file, the line (text) or record and byte offset
//! (binary), the field and the value. Refused: missing `cameras` or
//! `images` files; numbers that do not parse; NaN or infinity in a pose,
//! an intrinsic, a point or its error; parameter counts that do not match
//! the model; zero widths or heights and non-positive focal lengths;
//! quaternions whose norm is more than [`QUATERNION_TOLERANCE`] from 1;
//! duplicate camera, image or point ids; images naming an unknown camera;
//! tracks naming an unknown image; names that are empty or not UTF-8;
//! truncated binary files, bytes after the last record, and binary counts
//! that the rest of the file cannot hold (checked before anything is
//! allocated for them).
//!
//! Accepted quaternions are rescaled to unit norm, except those already
//! unit to within rounding (1e-12), which are kept bit for bit so that a
//! written model reads back identical. Tracks are reduced to their distinct
//! image ids, ascending (an image that sees a point through two keypoints
//! counts once). Cameras and points come out by ascending id, images in
//! capture order: by name, then id.
//!
//! # CSV of poses
//!
//! [`load_csv`] reads a CSV with a header row and one camera per row:
//! required columns `x, y, z` (the camera centre in the world) and `qw, qx,
//! qy, qz` (the camera-to-world rotation, Hamilton convention, in the
//! COLMAP/OpenCV camera axes: the camera looks along its +z, image +x to
//! the right, +y down); optional `name` (default: the row number); optional
//! intrinsics `fx, fy, cx, cy, width, height` (all six or none). Column
//! names are matched without regard to case; other columns are ignored.
//! Each row becomes the image whose id is its 0-based row number, with the
//! COLMAP pose `qvec = conj(q)`, `tvec = -R C` (`R` the world-to-camera
//! rotation). With intrinsics every row gets its own `PINHOLE` camera (id =
//! row); without, all share [`default_csv_camera`]: camera 0, `PINHOLE`,
//! 4000 x 3000 pixels, 70 degrees horizontal field of view, principal point
//! at the image centre. Rows keep file order; a CSV has no tie points.
//!
//! # Writing
//!
//! [`write_text`] and [`write_binary`] write `cameras`, `images` and
//! `points3D` in the layouts above, for tests and for converting a CSV or
//! one COLMAP format into another. The images get an empty `POINTS2D` list
//! (the model keeps no keypoints), and each track element gets
//! `POINT2D_IDX` = its position in the track, colour 128 128 128 and error
//! 0. Text numbers are written with Rust's shortest round-trip formatting,
//! so text and binary models read back equal. COLMAP itself checks that
//! each `POINT2D_IDX` names a keypoint of its image, so it will not import
//! a written model that has tie points; one without them it does.

use std::fmt;
use std::fs;
use std::io;
use std::path::Path;
use std::str::FromStr;

use glam::{DMat3, DQuat, DVec3};

use super::model::{CameraModel, Image, Model, ModelSource, Point3D};
use crate::error::{Error, Result};

/// How far from 1 a quaternion's norm may be before it is refused rather
/// than rescaled: COLMAP's text files carry 6 (older versions) to 17
/// significant digits, so an honest quaternion is unit to about 1e-6; a
/// larger error means a corrupted or hand-edited pose.
pub const QUATERNION_TOLERANCE: f64 = 1e-3;

/// Norm error below which a quaternion is taken as already unit (left bit
/// for bit, so that models round-trip exactly).
const UNIT_ROUNDING: f64 = 1e-12;

/// Width of the default camera of a CSV without intrinsics, pixels.
pub const DEFAULT_CSV_WIDTH: u64 = 4000;
/// Height of the default camera of a CSV without intrinsics, pixels.
pub const DEFAULT_CSV_HEIGHT: u64 = 3000;
/// Horizontal field of view of the default camera of a CSV without
/// intrinsics, degrees (a common drone camera).
pub const DEFAULT_CSV_HFOV_DEG: f64 = 70.0;

/// The camera every row of a CSV without intrinsics shares: id 0,
/// `PINHOLE`, [`DEFAULT_CSV_WIDTH`] x [`DEFAULT_CSV_HEIGHT`] pixels,
/// [`DEFAULT_CSV_HFOV_DEG`] horizontal field of view, square pixels and the
/// principal point at the image centre.
pub fn default_csv_camera() -> CameraModel {
    let (w, h) = (DEFAULT_CSV_WIDTH as f64, DEFAULT_CSV_HEIGHT as f64);
    let f = (w / 2.0) / (DEFAULT_CSV_HFOV_DEG.to_radians() / 2.0).tan();
    CameraModel {
        id: 0,
        model: "PINHOLE".to_string(),
        width: DEFAULT_CSV_WIDTH,
        height: DEFAULT_CSV_HEIGHT,
        params: vec![f, f, w / 2.0, h / 2.0],
    }
}

/// One COLMAP camera model: binary id, name, parameter count and how many
/// of the leading parameters are focal lengths (1: `f`, 2: `fx, fy`).
struct ModelSpec {
    id: i32,
    name: &'static str,
    params: usize,
    focals: usize,
}

const fn spec(id: i32, name: &'static str, params: usize, focals: usize) -> ModelSpec {
    ModelSpec { id, name, params, focals }
}

/// The perspective models of COLMAP's `models.h`.
const MODELS: [ModelSpec; 17] = [
    spec(0, "SIMPLE_PINHOLE", 3, 1),
    spec(1, "PINHOLE", 4, 2),
    spec(2, "SIMPLE_RADIAL", 4, 1),
    spec(3, "RADIAL", 5, 1),
    spec(4, "OPENCV", 8, 2),
    spec(5, "OPENCV_FISHEYE", 8, 2),
    spec(6, "FULL_OPENCV", 12, 2),
    spec(7, "FOV", 5, 2),
    spec(8, "SIMPLE_RADIAL_FISHEYE", 4, 1),
    spec(9, "RADIAL_FISHEYE", 5, 1),
    spec(10, "THIN_PRISM_FISHEYE", 12, 2),
    spec(11, "RAD_TAN_THIN_PRISM_FISHEYE", 16, 2),
    spec(12, "SIMPLE_DIVISION", 4, 1),
    spec(13, "DIVISION", 5, 2),
    spec(14, "SIMPLE_FISHEYE", 3, 1),
    spec(15, "FISHEYE", 4, 2),
    spec(16, "EUCM", 6, 2),
];

/// COLMAP's spherical model, named so that its refusal says why.
const EQUIRECTANGULAR: (i32, &str) = (17, "EQUIRECTANGULAR");

fn known_model_names() -> String {
    MODELS.iter().map(|m| m.name).collect::<Vec<_>>().join(", ")
}

fn spec_by_name(name: &str) -> Result<&'static ModelSpec> {
    if let Some(s) = MODELS.iter().find(|m| m.name == name) {
        return Ok(s);
    }
    if name == EQUIRECTANGULAR.1 {
        return Err(spherical_refused().with_value(name));
    }
    Err(Error::invalid("MODEL", name, format!("unknown COLMAP camera model (known: {})", known_model_names())))
}

fn spec_by_id(id: i32) -> Result<&'static ModelSpec> {
    if let Some(s) = MODELS.iter().find(|m| m.id == id) {
        return Ok(s);
    }
    if id == EQUIRECTANGULAR.0 {
        return Err(spherical_refused().with_field("MODEL_ID".to_string()).with_value(id));
    }
    Err(Error::invalid("MODEL_ID", id, format!("unknown COLMAP camera model id (known: 0 to {})", MODELS.len() - 1)))
}

fn spherical_refused() -> Error {
    Error::unsupported(
        "MODEL",
        "EQUIRECTANGULAR is a spherical camera without a pinhole part; the clustering needs perspective cameras",
    )
}

/// Checks a camera against its model: parameter count, finite parameters,
/// positive size and focal lengths.
fn check_camera(cam: &CameraModel) -> Result<()> {
    let spec = spec_by_name(&cam.model)?;
    if cam.params.len() != spec.params {
        return Err(Error::invalid(
            "PARAMS",
            format!("{} values", cam.params.len()),
            format!("{} takes {} parameters", spec.name, spec.params),
        ));
    }
    for (k, p) in cam.params.iter().enumerate() {
        if !p.is_finite() {
            return Err(Error::invalid(format!("PARAMS[{k}]"), p, "must be finite"));
        }
    }
    for (k, f) in cam.params.iter().take(spec.focals).enumerate() {
        if *f <= 0.0 {
            return Err(Error::invalid(format!("PARAMS[{k}]"), f, "a focal length must be positive"));
        }
    }
    if cam.width == 0 {
        return Err(Error::invalid("WIDTH", 0, "must be positive"));
    }
    if cam.height == 0 {
        return Err(Error::invalid("HEIGHT", 0, "must be positive"));
    }
    Ok(())
}

/// Rescales `q` to unit norm; `None` when its norm is more than
/// [`QUATERNION_TOLERANCE`] from 1 (or not finite).
fn unit_quaternion(q: [f64; 4]) -> Option<[f64; 4]> {
    let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    let err = (norm - 1.0).abs();
    if err <= UNIT_ROUNDING {
        Some(q)
    } else if err <= QUATERNION_TOLERANCE {
        Some(q.map(|v| v / norm))
    } else {
        // Also NaN: no comparison holds for it.
        None
    }
}

fn quaternion_refused(field: &str, q: [f64; 4]) -> Error {
    let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    Error::invalid(
        field,
        format!("({}, {}, {}, {})", q[0], q[1], q[2], q[3]),
        format!("the quaternion's norm is {norm}, not within {QUATERNION_TOLERANCE} of 1"),
    )
}

/// Checks a COLMAP pose (finite values, unit quaternion) and returns the
/// quaternion rescaled to unit norm.
fn check_pose(qvec: [f64; 4], tvec: [f64; 3]) -> Result<[f64; 4]> {
    for (name, v) in ["QW", "QX", "QY", "QZ"].into_iter().zip(qvec) {
        finite(name, v)?;
    }
    for (name, v) in ["TX", "TY", "TZ"].into_iter().zip(tvec) {
        finite(name, v)?;
    }
    unit_quaternion(qvec).ok_or_else(|| quaternion_refused("QW QX QY QZ", qvec))
}

fn finite(field: &str, v: f64) -> Result<f64> {
    if v.is_finite() { Ok(v) } else { Err(Error::invalid(field, v, "must be finite")) }
}

/// Where in a file something is; formatted only when an error needs it, so
/// that parsing a large model allocates nothing per field.
#[derive(Debug, Clone, Copy)]
enum At {
    /// A binary file's header.
    Header,
    /// A text line, numbered from 1.
    Line(usize),
    /// A binary record (from 0) whose id is not read yet.
    Record(usize),
    /// A binary record (from 0) and its entry's id.
    Entry { kind: &'static str, id: u64, index: usize },
}

impl fmt::Display for At {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            At::Header => f.write_str("header"),
            At::Line(n) => write!(f, "line {n}"),
            At::Record(i) => write!(f, "record {i}"),
            At::Entry { kind, id, index } => write!(f, "{kind} {id} (record {index})"),
        }
    }
}

/// Prefixes the error's field with where in the file it is and attaches the
/// file.
fn locate(e: Error, at: impl fmt::Display, path: &Path) -> Error {
    let field = if e.field().is_empty() { at.to_string() } else { format!("{at}, {}", e.field()) };
    e.with_field(field).in_file(path)
}

/// Prefixes the error's field with an element of a list: `X` becomes
/// `POINTS2D[3].X`, and an empty field `PARAMS[3]`.
fn element(e: Error, list: &str, k: usize) -> Error {
    let field = if e.field().is_empty() { format!("{list}[{k}]") } else { format!("{list}[{k}].{}", e.field()) };
    e.with_field(field)
}

/// A parsed entry and where it came from (text line or binary record), for
/// the cross-checks that run once all files are read.
struct Located<T> {
    value: T,
    pos: usize,
}

/// What the three files of a model gave, before the cross-checks.
struct Parts<'a> {
    cameras: Vec<Located<CameraModel>>,
    images: Vec<Located<Image>>,
    points: Vec<Located<Point3D>>,
    camera_file: &'a Path,
    image_file: &'a Path,
    point_file: &'a Path,
    text: bool,
}

impl Parts<'_> {
    fn at(&self, kind: &'static str, id: u64, pos: usize) -> At {
        if self.text { At::Line(pos) } else { At::Entry { kind, id, index: pos } }
    }
}

fn file_name(path: &Path) -> String {
    path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned())
}

/// Cross-checks ids and puts everything into the model's order.
fn assemble(mut parts: Parts<'_>, source: ModelSource) -> Result<Model> {
    // Stable sorts keep file order among equal ids, so the error names the
    // first occurrence as the original and the second as the duplicate.
    parts.cameras.sort_by_key(|c| c.value.id);
    for w in parts.cameras.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if a.value.id == b.value.id {
            let id = u64::from(a.value.id);
            let first = parts.at("camera", id, a.pos);
            let e = Error::invalid("CAMERA_ID", id, format!("duplicate camera id (also at {first})"));
            return Err(locate(e, parts.at("camera", id, b.pos), parts.camera_file));
        }
    }

    let images = &parts.images;
    let mut by_id: Vec<usize> = (0..images.len()).collect();
    by_id.sort_by_key(|&i| images[i].value.id);
    for w in by_id.windows(2) {
        let (a, b) = (&images[w[0]], &images[w[1]]);
        if a.value.id == b.value.id {
            let id = u64::from(a.value.id);
            let first = parts.at("image", id, a.pos);
            let e = Error::invalid("IMAGE_ID", id, format!("duplicate image id (also at {first})"));
            return Err(locate(e, parts.at("image", id, b.pos), parts.image_file));
        }
    }
    let image_ids: Vec<u32> = by_id.iter().map(|&i| images[i].value.id).collect();

    for im in images {
        if parts.cameras.binary_search_by_key(&im.value.camera_id, |c| c.value.id).is_err() {
            let e = Error::invalid(
                "CAMERA_ID",
                im.value.camera_id,
                format!("image {} names a camera that {} does not have", im.value.id, file_name(parts.camera_file)),
            );
            return Err(locate(e, parts.at("image", u64::from(im.value.id), im.pos), parts.image_file));
        }
    }

    parts.points.sort_by_key(|p| p.value.id);
    for w in parts.points.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if a.value.id == b.value.id {
            let first = parts.at("point", a.value.id, a.pos);
            let e = Error::invalid("POINT3D_ID", a.value.id, format!("duplicate point id (also at {first})"));
            return Err(locate(e, parts.at("point", b.value.id, b.pos), parts.point_file));
        }
    }
    for p in &parts.points {
        if let Some(&missing) = p.value.track.iter().find(|id| image_ids.binary_search(id).is_err()) {
            let e = Error::invalid(
                "TRACK",
                missing,
                format!(
                    "point {}'s track names image {missing}, which {} does not have",
                    p.value.id,
                    file_name(parts.image_file)
                ),
            );
            return Err(locate(e, parts.at("point", p.value.id, p.pos), parts.point_file));
        }
    }

    let mut images: Vec<Image> = parts.images.into_iter().map(|l| l.value).collect();
    images.sort_by(|a, b| a.name.cmp(&b.name).then(a.id.cmp(&b.id)));
    Ok(Model {
        cameras: parts.cameras.into_iter().map(|l| l.value).collect(),
        images,
        points: parts.points.into_iter().map(|l| l.value).collect(),
        source,
    })
}

/// Reads a file the model cannot do without, saying so when it is missing.
fn read_required(path: &Path, why: &str) -> Result<Vec<u8>> {
    read_input(path)?.map_err(|e| Error::io(path, e).with_message(format!("missing: {why}")))
}

/// Reads a file the model may lack.
fn read_optional(path: &Path) -> Result<Option<Vec<u8>>> {
    Ok(read_input(path)?.ok())
}

/// Reads a whole input file ([`crate::budget::read_file`]: a regular file
/// within the memory budget); a missing file is `Ok(Err(why))`, for the
/// caller to say what it means.
fn read_input(path: &Path) -> Result<std::result::Result<Vec<u8>, io::Error>> {
    if let Err(e) = fs::metadata(path)
        && e.kind() == io::ErrorKind::NotFound
    {
        return Ok(Err(e));
    }
    crate::budget::read_file(path).map(Ok)
}

/// Loads a COLMAP model directory (binary when `cameras.bin` and
/// `images.bin` are there, else text from `cameras.txt` and `images.txt`;
/// `points3D` is optional in both) or, for a file ending in `.csv`, a CSV
/// of poses ([`load_csv`]). See the module docs for what is validated.
pub fn load(path: &Path) -> Result<Model> {
    let meta = fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if !meta.is_dir() {
        if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("csv")) {
            return load_csv(path);
        }
        return Err(Error::unsupported(
            "",
            "expected a COLMAP model directory (cameras and images as .bin or .txt) or a .csv file of poses",
        )
        .in_file(path));
    }
    let has = |name: &str| path.join(name).is_file();
    if has("cameras.bin") && has("images.bin") {
        return load_binary(path);
    }
    if has("cameras.txt") && has("images.txt") {
        return load_text(path);
    }
    let all = ["cameras.bin", "images.bin", "points3D.bin", "cameras.txt", "images.txt", "points3D.txt"];
    let found: Vec<&str> = all.into_iter().filter(|n| has(n)).collect();
    let found = if found.is_empty() { "none of them".to_string() } else { format!("only {}", found.join(", ")) };
    let hint = if path.join("sparse").is_dir() {
        " (this looks like a COLMAP workspace: its models are in sparse/0, sparse/1, ...)"
    } else if path.join("0").is_dir() {
        " (COLMAP keeps one model per numbered folder: try 0/)"
    } else {
        ""
    };
    let message = format!(
        "no COLMAP model here: looked for cameras.bin + images.bin (binary) or cameras.txt + images.txt (text), \
         with optional points3D; found {found}{hint}"
    );
    Err(Error::io(path, io::Error::new(io::ErrorKind::NotFound, message)))
}

// ---------------------------------------------------------------- text

/// The lines of a text file, numbered from 1, without line ends.
fn text_lines<'a>(path: &Path, data: &'a [u8]) -> Result<Vec<(usize, &'a str)>> {
    data.split(|&b| b == b'\n')
        .enumerate()
        .map(|(i, raw)| {
            let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
            std::str::from_utf8(raw).map(|s| (i + 1, s)).map_err(|e| {
                let e = Error::parse("", format!("not UTF-8 (bad byte at column {})", e.valid_up_to() + 1));
                locate(e, At::Line(i + 1), path)
            })
        })
        .collect()
}

fn skippable(line: &str) -> bool {
    let t = line.trim();
    t.is_empty() || t.starts_with('#')
}

/// Whitespace-separated fields of one line, taken left to right.
struct Fields<'a> {
    rest: &'a str,
}

const INT_U32: &str = "an integer in 0..=4294967295";
const INT_U64: &str = "a non-negative integer";
const INT_U8: &str = "an integer in 0..=255";
const NUMBER: &str = "a number";

impl<'a> Fields<'a> {
    fn new(line: &'a str) -> Self {
        Fields { rest: line }
    }

    fn token(&mut self, name: &str) -> Result<&'a str> {
        let s = self.rest.trim_start();
        if s.is_empty() {
            return Err(Error::parse(name, "missing: the line ends early"));
        }
        let end = s.find(char::is_whitespace).unwrap_or(s.len());
        self.rest = &s[end..];
        Ok(&s[..end])
    }

    fn parse<T: FromStr>(&mut self, name: &str, expected: &str) -> Result<T> {
        let tok = self.token(name)?;
        tok.parse().map_err(|_| Error::parse(name, format!("not {expected}")).with_value(tok))
    }

    fn number(&mut self, name: &str) -> Result<f64> {
        self.parse(name, NUMBER)
    }

    fn is_empty(&self) -> bool {
        self.rest.trim().is_empty()
    }

    /// The rest of the line, trimmed.
    fn rest(&self) -> &'a str {
        self.rest.trim()
    }
}

/// Loads a COLMAP text model: `cameras.txt` and `images.txt` (required) and
/// `points3D.txt` (optional) in `dir`.
pub fn load_text(dir: &Path) -> Result<Model> {
    load_files(dir, ModelSource::ColmapText, (cameras_text, images_text, points_text))
}

/// The three parsers of one format: cameras, images, points.
type Parsers = (
    fn(&Path, &[u8]) -> Result<Vec<Located<CameraModel>>>,
    fn(&Path, &[u8]) -> Result<Vec<Located<Image>>>,
    fn(&Path, &[u8]) -> Result<Vec<Located<Point3D>>>,
);

/// Reads a model's files in `dir` (`points3D` optional) with one format's
/// parsers, and joins them.
fn load_files(dir: &Path, source: ModelSource, (cameras, images, points): Parsers) -> Result<Model> {
    let (kind, ext) = if source == ModelSource::ColmapText { ("text", "txt") } else { ("binary", "bin") };
    let camera_file = dir.join(format!("cameras.{ext}"));
    let image_file = dir.join(format!("images.{ext}"));
    let point_file = dir.join(format!("points3D.{ext}"));
    let need = format!("a COLMAP {kind} model needs cameras.{ext} and images.{ext}");
    let cameras = cameras(&camera_file, &read_required(&camera_file, &need)?)?;
    let images = images(&image_file, &read_required(&image_file, &need)?)?;
    let points = match read_optional(&point_file)? {
        Some(d) => points(&point_file, &d)?,
        None => Vec::new(),
    };
    let parts = Parts {
        cameras,
        images,
        points,
        camera_file: &camera_file,
        image_file: &image_file,
        point_file: &point_file,
        text: source == ModelSource::ColmapText,
    };
    assemble(parts, source)
}

fn cameras_text(path: &Path, data: &[u8]) -> Result<Vec<Located<CameraModel>>> {
    let mut out = Vec::new();
    for (n, line) in text_lines(path, data)? {
        if skippable(line) {
            continue;
        }
        let cam = camera_line(line).map_err(|e| locate(e, At::Line(n), path))?;
        out.push(Located { value: cam, pos: n });
    }
    Ok(out)
}

fn camera_line(line: &str) -> Result<CameraModel> {
    let mut f = Fields::new(line);
    let id = f.parse("CAMERA_ID", INT_U32)?;
    let model = f.token("MODEL")?.to_string();
    let width = f.parse("WIDTH", INT_U64)?;
    let height = f.parse("HEIGHT", INT_U64)?;
    let mut params = Vec::new();
    while !f.is_empty() {
        let k = params.len();
        params.push(f.number("").map_err(|e| element(e, "PARAMS", k))?);
    }
    let cam = CameraModel { id, model, width, height, params };
    check_camera(&cam)?;
    Ok(cam)
}

fn images_text(path: &Path, data: &[u8]) -> Result<Vec<Located<Image>>> {
    let lines = text_lines(path, data)?;
    let mut out = Vec::new();
    let mut rest = lines.iter();
    while let Some(&(n, line)) = rest.next() {
        if skippable(line) {
            continue;
        }
        let image = image_line(line).map_err(|e| locate(e, At::Line(n), path))?;
        // The POINTS2D line follows at once and may be empty; a file that
        // ends right after the last image line lacks it, which COLMAP's
        // reader also takes as no points.
        if let Some(&(n2, points2d)) = rest.next() {
            points2d_line(points2d)
                .map_err(|e| locate(e, format_args!("line {n2} (POINTS2D of image {})", image.id), path))?;
        }
        out.push(Located { value: image, pos: n });
    }
    Ok(out)
}

fn image_line(line: &str) -> Result<Image> {
    let mut f = Fields::new(line);
    let id = f.parse("IMAGE_ID", INT_U32)?;
    let q = [f.number("QW")?, f.number("QX")?, f.number("QY")?, f.number("QZ")?];
    let tvec = [f.number("TX")?, f.number("TY")?, f.number("TZ")?];
    let camera_id = f.parse("CAMERA_ID", INT_U32)?;
    let name = f.rest();
    if name.is_empty() {
        return Err(Error::parse("NAME", "missing: the line ends early"));
    }
    let qvec = check_pose(q, tvec)?;
    Ok(Image { id, name: name.to_string(), camera_id, qvec, tvec })
}

fn points2d_line(line: &str) -> Result<()> {
    let mut f = Fields::new(line);
    let mut k = 0usize;
    while !f.is_empty() {
        let point = |f: &mut Fields<'_>| -> Result<()> {
            f.number("X")?;
            f.number("Y")?;
            let id = f.token("POINT3D_ID")?;
            if id.parse::<i64>().is_err() && id.parse::<u64>().is_err() {
                return Err(Error::parse("POINT3D_ID", "not an integer (-1 for none)").with_value(id));
            }
            Ok(())
        };
        point(&mut f).map_err(|e| element(e, "POINTS2D", k))?;
        k += 1;
    }
    Ok(())
}

fn points_text(path: &Path, data: &[u8]) -> Result<Vec<Located<Point3D>>> {
    let mut out = Vec::new();
    for (n, line) in text_lines(path, data)? {
        if skippable(line) {
            continue;
        }
        let p = point_line(line).map_err(|e| locate(e, At::Line(n), path))?;
        out.push(Located { value: p, pos: n });
    }
    Ok(out)
}

fn point_line(line: &str) -> Result<Point3D> {
    let mut f = Fields::new(line);
    let id = f.parse("POINT3D_ID", INT_U64)?;
    let xyz = [f.number("X")?, f.number("Y")?, f.number("Z")?];
    for c in ["R", "G", "B"] {
        f.parse::<u8>(c, INT_U8)?;
    }
    let error = f.number("ERROR")?;
    let mut track = Vec::new();
    while !f.is_empty() {
        let k = track.len();
        let mut pair = || -> Result<u32> {
            let image_id = f.parse::<u32>("IMAGE_ID", INT_U32)?;
            f.parse::<u32>("POINT2D_IDX", INT_U32)?;
            Ok(image_id)
        };
        track.push(pair().map_err(|e| element(e, "TRACK", k))?);
    }
    check_point(xyz, error)?;
    track.sort_unstable();
    track.dedup();
    Ok(Point3D { id, xyz: DVec3::from_array(xyz), track })
}

fn check_point(xyz: [f64; 3], error: f64) -> Result<()> {
    for (name, v) in ["X", "Y", "Z"].into_iter().zip(xyz) {
        finite(name, v)?;
    }
    finite("ERROR", error)?;
    Ok(())
}

// ---------------------------------------------------------------- binary

/// Smallest `cameras.bin` record: id, model id, width, height (the
/// parameters come on top).
const CAMERA_MIN_BYTES: usize = 4 + 4 + 8 + 8;
/// Smallest `images.bin` record: id, pose, camera id, a one-byte name (its
/// NUL) and the 2D point count.
const IMAGE_MIN_BYTES: usize = 4 + 7 * 8 + 4 + 1 + 8;
/// One 2D point in `images.bin`.
const POINT2D_BYTES: usize = 8 + 8 + 8;
/// Smallest `points3D.bin` record: id, position, colour, error, track length.
const POINT_MIN_BYTES: usize = 8 + 3 * 8 + 3 + 8 + 8;
/// One track element in `points3D.bin`.
const TRACK_ELEMENT_BYTES: usize = 4 + 4;

/// A bounds-checked little-endian cursor over a whole binary file. Every
/// read names where it is (`at`) and what it reads (`field`, a `&str` or
/// `format_args!`), formatted only if the read fails.
struct Reader<'a> {
    path: &'a Path,
    data: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn new(path: &'a Path, data: &'a [u8]) -> Self {
        Reader { path, data, pos: 0 }
    }

    fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }

    fn fail(&self, e: Error, at: At, field: impl fmt::Display) -> Error {
        locate(e.with_field(field.to_string()), at, self.path)
    }

    fn truncated(&self, at: At, field: impl fmt::Display, need: usize) -> Error {
        let e = Error::parse(
            "",
            format!("truncated at byte {}: {need} more bytes needed, the file has {} bytes", self.pos, self.data.len()),
        );
        self.fail(e, at, field)
    }

    fn take<const N: usize>(&mut self, at: At, field: impl fmt::Display) -> Result<[u8; N]> {
        let Some(bytes) = self.data.get(self.pos..self.pos.saturating_add(N)).and_then(|s| <[u8; N]>::try_from(s).ok())
        else {
            return Err(self.truncated(at, field, N));
        };
        self.pos += N;
        Ok(bytes)
    }

    fn u8(&mut self, at: At, field: impl fmt::Display) -> Result<u8> {
        Ok(u8::from_le_bytes(self.take(at, field)?))
    }

    fn u32(&mut self, at: At, field: impl fmt::Display) -> Result<u32> {
        Ok(u32::from_le_bytes(self.take(at, field)?))
    }

    fn i32(&mut self, at: At, field: impl fmt::Display) -> Result<i32> {
        Ok(i32::from_le_bytes(self.take(at, field)?))
    }

    fn u64(&mut self, at: At, field: impl fmt::Display) -> Result<u64> {
        Ok(u64::from_le_bytes(self.take(at, field)?))
    }

    fn f64(&mut self, at: At, field: impl fmt::Display) -> Result<f64> {
        Ok(f64::from_le_bytes(self.take(at, field)?))
    }

    /// A count of records that are at least `min_record` bytes each,
    /// refused when the rest of the file cannot hold them, so that a
    /// corrupt header never drives an allocation.
    fn count(&mut self, at: At, field: &str, min_record: usize) -> Result<usize> {
        let start = self.pos;
        let n = self.u64(at, field)?;
        let remaining = self.remaining();
        match usize::try_from(n).ok().filter(|&k| k.checked_mul(min_record).is_some_and(|b| b <= remaining)) {
            Some(k) => Ok(k),
            None => {
                let e = Error::invalid(
                    "",
                    n,
                    format!(
                        "cannot fit in the file: {n} records of at least {min_record} bytes each, \
                         but only {remaining} bytes follow the count at byte {start}"
                    ),
                );
                Err(self.fail(e, at, field))
            }
        }
    }

    fn skip(&mut self, n: usize, at: At, field: &str) -> Result<()> {
        if n > self.remaining() {
            return Err(self.truncated(at, field, n));
        }
        self.pos += n;
        Ok(())
    }

    /// A NUL-terminated UTF-8 name.
    fn name(&mut self, at: At, field: &str) -> Result<String> {
        let start = self.pos;
        let Some(len) = self.data[start..].iter().position(|&b| b == 0) else {
            let e = Error::parse(
                "",
                format!(
                    "truncated at byte {start}: no NUL ends the name before the end of the file ({} bytes)",
                    self.data.len()
                ),
            );
            return Err(self.fail(e, at, field));
        };
        let bytes = &self.data[start..start + len];
        self.pos = start + len + 1;
        match std::str::from_utf8(bytes) {
            Ok("") => Err(self.fail(Error::invalid("", "\"\"", format!("empty name at byte {start}")), at, field)),
            Ok(s) => Ok(s.to_string()),
            Err(e) => {
                let bad = start + e.valid_up_to();
                let e = Error::invalid("", String::from_utf8_lossy(bytes), format!("not UTF-8 (bad byte at {bad})"));
                Err(self.fail(e, at, field))
            }
        }
    }

    /// Refuses bytes after the last record: they mean the file's layout is
    /// not the one assumed here.
    fn finish(&self) -> Result<()> {
        if self.pos == self.data.len() {
            return Ok(());
        }
        Err(Error::parse(
            "",
            format!(
                "{} unexpected bytes after the last record (at byte {}): not the COLMAP layout this reader knows",
                self.remaining(),
                self.pos
            ),
        )
        .in_file(self.path))
    }
}

/// Loads a COLMAP binary model: `cameras.bin` and `images.bin` (required)
/// and `points3D.bin` (optional) in `dir`.
pub fn load_binary(dir: &Path) -> Result<Model> {
    load_files(dir, ModelSource::ColmapBinary, (cameras_bin, images_bin, points_bin))
}

/// Checks `n` records kept as `T` against the memory
/// budget, once the file has been found to hold them: a file within the
/// budget may still hold more records than memory allows, records being
/// larger in memory than on disk.
fn within_budget<T>(n: usize, field: &str) -> Result<()> {
    crate::budget::check_one("reading the model", field, n, "of records", n as f64 * std::mem::size_of::<T>() as f64)
}

fn cameras_bin(path: &Path, data: &[u8]) -> Result<Vec<Located<CameraModel>>> {
    let mut r = Reader::new(path, data);
    let n = r.count(At::Header, "NUM_CAMERAS", CAMERA_MIN_BYTES)?;
    within_budget::<Located<CameraModel>>(n, "NUM_CAMERAS").map_err(|e| locate(e, At::Header, path))?;
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let id = r.u32(At::Record(i), "CAMERA_ID")?;
        let at = At::Entry { kind: "camera", id: u64::from(id), index: i };
        let model_id = r.i32(at, "MODEL_ID")?;
        let spec = spec_by_id(model_id).map_err(|e| locate(e, at, path))?;
        let width = r.u64(at, "WIDTH")?;
        let height = r.u64(at, "HEIGHT")?;
        let mut params = Vec::with_capacity(spec.params);
        for k in 0..spec.params {
            params.push(r.f64(at, format_args!("PARAMS[{k}]"))?);
        }
        let cam = CameraModel { id, model: spec.name.to_string(), width, height, params };
        check_camera(&cam).map_err(|e| locate(e, at, path))?;
        out.push(Located { value: cam, pos: i });
    }
    r.finish()?;
    Ok(out)
}

fn images_bin(path: &Path, data: &[u8]) -> Result<Vec<Located<Image>>> {
    let mut r = Reader::new(path, data);
    let n = r.count(At::Header, "NUM_IMAGES", IMAGE_MIN_BYTES)?;
    within_budget::<Located<Image>>(n, "NUM_IMAGES").map_err(|e| locate(e, At::Header, path))?;
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let id = r.u32(At::Record(i), "IMAGE_ID")?;
        let at = At::Entry { kind: "image", id: u64::from(id), index: i };
        let mut q = [0.0; 4];
        for (v, name) in q.iter_mut().zip(["QW", "QX", "QY", "QZ"]) {
            *v = r.f64(at, name)?;
        }
        let mut tvec = [0.0; 3];
        for (v, name) in tvec.iter_mut().zip(["TX", "TY", "TZ"]) {
            *v = r.f64(at, name)?;
        }
        let camera_id = r.u32(at, "CAMERA_ID")?;
        let name = r.name(at, "NAME")?;
        let points2d = r.count(at, "NUM_POINTS2D", POINT2D_BYTES)?;
        // `count` has checked that the points fit.
        r.skip(points2d * POINT2D_BYTES, at, "POINTS2D")?;
        let qvec = check_pose(q, tvec).map_err(|e| locate(e, at, path))?;
        out.push(Located { value: Image { id, name, camera_id, qvec, tvec }, pos: i });
    }
    r.finish()?;
    Ok(out)
}

fn points_bin(path: &Path, data: &[u8]) -> Result<Vec<Located<Point3D>>> {
    let mut r = Reader::new(path, data);
    let n = r.count(At::Header, "NUM_POINTS3D", POINT_MIN_BYTES)?;
    within_budget::<Located<Point3D>>(n, "NUM_POINTS3D").map_err(|e| locate(e, At::Header, path))?;
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let id = r.u64(At::Record(i), "POINT3D_ID")?;
        let at = At::Entry { kind: "point", id, index: i };
        let mut xyz = [0.0; 3];
        for (v, name) in xyz.iter_mut().zip(["X", "Y", "Z"]) {
            *v = r.f64(at, name)?;
        }
        for c in ["R", "G", "B"] {
            r.u8(at, c)?;
        }
        let error = r.f64(at, "ERROR")?;
        // No budget check per track: `count` holds its 8-byte elements to the
        // bytes left, so the track's 4-byte ids are at most half of a file
        // that was within the budget when it was read.
        let len = r.count(at, "TRACK_LENGTH", TRACK_ELEMENT_BYTES)?;
        let mut track = Vec::with_capacity(len);
        for k in 0..len {
            track.push(r.u32(at, format_args!("TRACK[{k}].IMAGE_ID"))?);
            r.u32(at, format_args!("TRACK[{k}].POINT2D_IDX"))?;
        }
        check_point(xyz, error).map_err(|e| locate(e, at, path))?;
        track.sort_unstable();
        track.dedup();
        out.push(Located { value: Point3D { id, xyz: DVec3::from_array(xyz), track }, pos: i });
    }
    r.finish()?;
    Ok(out)
}

// ---------------------------------------------------------------- CSV

const CSV_POSE: [&str; 7] = ["x", "y", "z", "qw", "qx", "qy", "qz"];
const CSV_INTRINSICS: [&str; 6] = ["fx", "fy", "cx", "cy", "width", "height"];

/// Where each known column of a pose CSV is.
struct CsvColumns {
    pose: [usize; 7],
    name: Option<usize>,
    intrinsics: Option<[usize; 6]>,
}

impl CsvColumns {
    fn find(header: &csv::StringRecord) -> Result<Self> {
        let names: Vec<String> =
            header.iter().map(|h| h.trim_start_matches('\u{feff}').trim().to_ascii_lowercase()).collect();
        let known = CSV_POSE.iter().chain(&CSV_INTRINSICS).chain(&["name"]);
        for k in known {
            if names.iter().filter(|n| n == k).count() > 1 {
                return Err(Error::parse("header", format!("column `{k}` appears more than once"))
                    .with_value(header.iter().collect::<Vec<_>>().join(",")));
            }
        }
        let find = |k: &str| names.iter().position(|n| n == k);
        let missing: Vec<&str> = CSV_POSE.iter().copied().filter(|k| find(k).is_none()).collect();
        if !missing.is_empty() {
            return Err(Error::parse(
                "header",
                format!(
                    "missing required column(s) {}: a pose CSV needs x, y, z (the camera centre) and \
                     qw, qx, qy, qz (the camera-to-world rotation)",
                    missing.iter().map(|m| format!("`{m}`")).collect::<Vec<_>>().join(", ")
                ),
            )
            .with_value(header.iter().collect::<Vec<_>>().join(",")));
        }
        let pose = CSV_POSE.map(|k| find(k).unwrap_or(0));
        let present: Vec<&str> = CSV_INTRINSICS.iter().copied().filter(|k| find(k).is_some()).collect();
        let intrinsics = match present.len() {
            0 => None,
            6 => Some(CSV_INTRINSICS.map(|k| find(k).unwrap_or(0))),
            _ => {
                let absent: Vec<&str> = CSV_INTRINSICS.iter().copied().filter(|k| find(k).is_none()).collect();
                return Err(Error::parse(
                    "header",
                    format!(
                        "intrinsics need all of fx, fy, cx, cy, width, height or none; missing {}",
                        absent.join(", ")
                    ),
                )
                .with_value(header.iter().collect::<Vec<_>>().join(",")));
            }
        };
        Ok(CsvColumns { pose, name: find("name"), intrinsics })
    }
}

fn csv_cell<'r>(record: &'r csv::StringRecord, index: usize, name: &str) -> Result<&'r str> {
    match record.get(index) {
        Some(s) if !s.is_empty() => Ok(s),
        _ => Err(Error::parse(name, "missing: the cell is empty")),
    }
}

fn csv_number(record: &csv::StringRecord, index: usize, name: &str) -> Result<f64> {
    let s = csv_cell(record, index, name)?;
    let v: f64 = s.parse().map_err(|_| Error::parse(name, "not a number").with_value(s))?;
    if v.is_finite() { Ok(v) } else { Err(Error::invalid(name, s, "must be finite")) }
}

/// A pixel count, also as a spreadsheet writes it (`4000.0`).
fn csv_size(record: &csv::StringRecord, index: usize, name: &str) -> Result<u64> {
    let s = csv_cell(record, index, name)?;
    if let Ok(v) = s.parse::<u64>() {
        if v > 0 {
            return Ok(v);
        }
    } else if let Ok(v) = s.parse::<f64>() {
        if v.fract() == 0.0 && v >= 1.0 && v < u64::MAX as f64 {
            return Ok(v as u64);
        }
    }
    Err(Error::invalid(name, s, "must be a positive whole number of pixels"))
}

/// Loads a CSV of camera poses (see the module docs for its columns and
/// conventions).
pub fn load_csv(path: &Path) -> Result<Model> {
    let data = read_input(path)?.map_err(|e| Error::io(path, e))?;
    let csv_err = |e: csv::Error| Error::parse("", e.to_string()).in_file(path);
    let mut reader = csv::ReaderBuilder::new().has_headers(true).trim(csv::Trim::All).from_reader(data.as_slice());
    let header = reader.headers().map_err(csv_err)?.clone();
    let columns = CsvColumns::find(&header).map_err(|e| e.in_file(path))?;
    let mut images = Vec::new();
    let mut cameras = Vec::new();
    for (row, record) in reader.records().enumerate() {
        let record = record.map_err(csv_err)?;
        let line = record.position().map_or(0, |p| p.line());
        let (image, camera) =
            csv_row(&columns, row, &record).map_err(|e| locate(e, format_args!("row {row} (line {line})"), path))?;
        images.push(image);
        cameras.extend(camera);
    }
    if columns.intrinsics.is_none() {
        cameras.push(default_csv_camera());
    }
    Ok(Model { cameras, images, points: Vec::new(), source: ModelSource::Csv })
}

fn csv_row(columns: &CsvColumns, row: usize, record: &csv::StringRecord) -> Result<(Image, Option<CameraModel>)> {
    let id = u32::try_from(row).map_err(|_| Error::invalid("", row, "too many rows: image ids are 32-bit"))?;
    let mut v = [0.0; 7];
    for ((out, &index), name) in v.iter_mut().zip(&columns.pose).zip(CSV_POSE) {
        *out = csv_number(record, index, name)?;
    }
    let centre = DVec3::new(v[0], v[1], v[2]);
    let q = [v[3], v[4], v[5], v[6]];
    let [qw, qx, qy, qz] = unit_quaternion(q).ok_or_else(|| quaternion_refused("qw qx qy qz", q))?;
    // The CSV gives camera-to-world; COLMAP stores its inverse.
    let world_to_camera = DQuat::from_xyzw(qx, qy, qz, qw).conjugate();
    let tvec = -(DMat3::from_quat(world_to_camera) * centre);
    let name = match columns.name.and_then(|i| record.get(i)).filter(|s| !s.is_empty()) {
        Some(s) => s.to_string(),
        None => row.to_string(),
    };
    let camera = match columns.intrinsics {
        None => None,
        Some([fx, fy, cx, cy, w, h]) => {
            let mut params = [0.0; 4];
            for ((out, index), name) in params.iter_mut().zip([fx, fy, cx, cy]).zip(["fx", "fy", "cx", "cy"]) {
                *out = csv_number(record, index, name)?;
            }
            for (k, name) in ["fx", "fy"].into_iter().enumerate() {
                if params[k] <= 0.0 {
                    return Err(Error::invalid(name, params[k], "a focal length must be positive"));
                }
            }
            let cam = CameraModel {
                id,
                model: "PINHOLE".to_string(),
                width: csv_size(record, w, "width")?,
                height: csv_size(record, h, "height")?,
                params: params.to_vec(),
            };
            check_camera(&cam)?;
            Some(cam)
        }
    };
    let image = Image {
        id,
        name,
        camera_id: if camera.is_some() { id } else { 0 },
        qvec: [world_to_camera.w, world_to_camera.x, world_to_camera.y, world_to_camera.z],
        tvec: tvec.to_array(),
    };
    Ok((image, camera))
}

// ---------------------------------------------------------------- writers

/// Refuses what a file could not carry (or what the reader would refuse
/// about the cameras), before anything is written.
fn check_writable(model: &Model, text: bool) -> Result<()> {
    for (i, cam) in model.cameras.iter().enumerate() {
        check_camera(cam).map_err(|e| e.at(&format!("cameras[{i}]")))?;
    }
    for (i, im) in model.images.iter().enumerate() {
        let field = format!("images[{i}].name");
        if im.name.is_empty() {
            return Err(Error::invalid(field, "\"\"", "an image needs a name"));
        }
        if text && (im.name.contains(['\n', '\r']) || im.name.trim() != im.name) {
            return Err(Error::invalid(
                field,
                format!("{:?}", im.name),
                "a line break or leading or trailing white space would not survive the text format",
            ));
        }
        if !text && im.name.contains('\0') {
            return Err(Error::invalid(field, format!("{:?}", im.name), "a NUL would end the name early"));
        }
    }
    Ok(())
}

fn write_file(path: &Path, data: &[u8]) -> Result<()> {
    fs::write(path, data).map_err(|e| Error::io(path, e))
}

fn mean_track_length(model: &Model) -> f64 {
    if model.points.is_empty() {
        0.0
    } else {
        model.points.iter().map(|p| p.track.len()).sum::<usize>() as f64 / model.points.len() as f64
    }
}

/// Writes `model` as a COLMAP text model (`cameras.txt`, `images.txt`,
/// `points3D.txt`) into `dir`, creating it if needed. See the module docs
/// for what is written in place of keypoints.
pub fn write_text(model: &Model, dir: &Path) -> Result<()> {
    check_writable(model, true)?;
    fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;

    let mut s = String::from("# Camera list with one line of data per camera:\n");
    s += "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n";
    s += &format!("# Number of cameras: {}\n", model.cameras.len());
    for c in &model.cameras {
        s += &format!("{} {} {} {}", c.id, c.model, c.width, c.height);
        for p in &c.params {
            s += &format!(" {p}");
        }
        s.push('\n');
    }
    write_file(&dir.join("cameras.txt"), s.as_bytes())?;

    let mut s = String::from("# Image list with two lines of data per image:\n");
    s += "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n";
    s += "#   POINTS2D[] as (X, Y, POINT3D_ID)\n";
    s += &format!("# Number of images: {}, mean observations per image: 0\n", model.images.len());
    for im in &model.images {
        let [qw, qx, qy, qz] = im.qvec;
        let [tx, ty, tz] = im.tvec;
        s += &format!("{} {qw} {qx} {qy} {qz} {tx} {ty} {tz} {} {}\n\n", im.id, im.camera_id, im.name);
    }
    write_file(&dir.join("images.txt"), s.as_bytes())?;

    let mut s = String::from("# 3D point list with one line of data per point:\n");
    s += "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n";
    s += &format!("# Number of points: {}, mean track length: {}\n", model.points.len(), mean_track_length(model));
    for p in &model.points {
        s += &format!("{} {} {} {} 128 128 128 0", p.id, p.xyz.x, p.xyz.y, p.xyz.z);
        for (k, id) in p.track.iter().enumerate() {
            s += &format!(" {id} {k}");
        }
        s.push('\n');
    }
    write_file(&dir.join("points3D.txt"), s.as_bytes())
}

/// Writes `model` as a COLMAP binary model (`cameras.bin`, `images.bin`,
/// `points3D.bin`) into `dir`, creating it if needed. See the module docs
/// for what is written in place of keypoints.
pub fn write_binary(model: &Model, dir: &Path) -> Result<()> {
    check_writable(model, false)?;
    fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;

    let mut b = Vec::new();
    b.extend_from_slice(&(model.cameras.len() as u64).to_le_bytes());
    for c in &model.cameras {
        let spec = spec_by_name(&c.model)?;
        b.extend_from_slice(&c.id.to_le_bytes());
        b.extend_from_slice(&spec.id.to_le_bytes());
        b.extend_from_slice(&c.width.to_le_bytes());
        b.extend_from_slice(&c.height.to_le_bytes());
        for p in &c.params {
            b.extend_from_slice(&p.to_le_bytes());
        }
    }
    write_file(&dir.join("cameras.bin"), &b)?;

    let mut b = Vec::new();
    b.extend_from_slice(&(model.images.len() as u64).to_le_bytes());
    for im in &model.images {
        b.extend_from_slice(&im.id.to_le_bytes());
        for v in im.qvec.iter().chain(&im.tvec) {
            b.extend_from_slice(&v.to_le_bytes());
        }
        b.extend_from_slice(&im.camera_id.to_le_bytes());
        b.extend_from_slice(im.name.as_bytes());
        b.push(0);
        b.extend_from_slice(&0u64.to_le_bytes());
    }
    write_file(&dir.join("images.bin"), &b)?;

    let mut b = Vec::new();
    b.extend_from_slice(&(model.points.len() as u64).to_le_bytes());
    for p in &model.points {
        b.extend_from_slice(&p.id.to_le_bytes());
        for v in p.xyz.to_array() {
            b.extend_from_slice(&v.to_le_bytes());
        }
        b.extend_from_slice(&[128, 128, 128]);
        b.extend_from_slice(&0f64.to_le_bytes());
        b.extend_from_slice(&(p.track.len() as u64).to_le_bytes());
        for (k, id) in p.track.iter().enumerate() {
            b.extend_from_slice(&id.to_le_bytes());
            b.extend_from_slice(&(k as u32).to_le_bytes());
        }
    }
    write_file(&dir.join("points3D.bin"), &b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_table_is_consistent() {
        for (i, m) in MODELS.iter().enumerate() {
            assert_eq!(m.id as usize, i, "{} is out of order", m.name);
            assert!(m.focals >= 1 && m.focals < m.params, "{}", m.name);
            assert_eq!(spec_by_name(m.name).map(|s| s.id).ok(), Some(m.id));
            assert_eq!(spec_by_id(m.id).map(|s| s.name).ok(), Some(m.name));
        }
        let e = spec_by_id(17).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(e.contains("EQUIRECTANGULAR") && e.contains("MODEL_ID = 17"), "{e}");
        let e = spec_by_id(-1).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(e.contains("MODEL_ID = -1") && e.contains("unknown"), "{e}");
        assert!(spec_by_name("pinhole").is_err(), "COLMAP's names are upper case");
    }

    #[test]
    fn quaternions_near_unit_are_rescaled_and_unit_ones_kept() {
        let q = [0.5, 0.5, 0.5, 0.5];
        assert_eq!(unit_quaternion(q), Some(q));
        let scaled = unit_quaternion([1.0005, 0.0, 0.0, 0.0]);
        assert_eq!(scaled, Some([1.0, 0.0, 0.0, 0.0]));
        assert_eq!(unit_quaternion([1.01, 0.0, 0.0, 0.0]), None);
        assert_eq!(unit_quaternion([f64::NAN, 0.0, 0.0, 0.0]), None);
        assert_eq!(unit_quaternion([0.0; 4]), None);
    }

    #[test]
    fn fields_keep_names_with_spaces() {
        let im = image_line("3 1 0 0 0 1 2 3 7 dir/my photo 1.jpg").map_err(|e| e.to_string());
        let im = im.as_ref().map(|im| (im.id, im.camera_id, im.name.as_str(), im.tvec));
        assert_eq!(im, Ok((3, 7, "dir/my photo 1.jpg", [1.0, 2.0, 3.0])));
        let e = image_line("3 1 0 0 0 1 2 3 7").err().map(|e| e.to_string()).unwrap_or_default();
        assert!(e.contains("NAME") && e.contains("missing"), "{e}");
        let e = image_line("3 1 0 0 x 1 2 3 7 a.jpg").err().map(|e| e.to_string()).unwrap_or_default();
        assert!(e.contains("QZ = x"), "{e}");
    }

    #[test]
    fn points2d_lines_must_be_triples() {
        assert!(points2d_line("").is_ok());
        assert!(points2d_line("1.5 2 -1 3 4 18446744073709551615").is_ok());
        let e = points2d_line("1.5 2").err().map(|e| e.to_string()).unwrap_or_default();
        assert!(e.contains("POINTS2D[0].POINT3D_ID") && e.contains("missing"), "{e}");
        let e = points2d_line("1.5 2 x").err().map(|e| e.to_string()).unwrap_or_default();
        assert!(e.contains("POINTS2D[0].POINT3D_ID = x"), "{e}");
    }

    #[test]
    fn reader_refuses_short_data_and_oversized_counts() {
        let path = Path::new("x.bin");
        let data = [1u8, 0, 0];
        let mut r = Reader::new(path, &data);
        let e = r.u32(At::Record(0), "CAMERA_ID").err().map(|e| e.to_string()).unwrap_or_default();
        assert_eq!(e, "x.bin: record 0, CAMERA_ID: truncated at byte 0: 4 more bytes needed, the file has 3 bytes");

        let mut data = (u64::MAX / 2).to_le_bytes().to_vec();
        data.extend_from_slice(&[0; 100]);
        let mut r = Reader::new(path, &data);
        let e = r.count(At::Header, "N", 24).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(e.contains("header, N = 9223372036854775807: cannot fit"), "{e}");

        let mut data = 2u64.to_le_bytes().to_vec();
        data.extend_from_slice(&[0; 16]);
        assert_eq!(Reader::new(path, &data).count(At::Header, "N", 8).ok(), Some(2));
        assert!(Reader::new(path, &data[..20]).count(At::Header, "N", 8).is_err(), "12 bytes cannot hold 2 x 8");
    }

    #[test]
    fn default_csv_camera_has_a_70_degree_horizontal_view() {
        let c = default_csv_camera();
        let (fx, fy, cx, cy) = c.pinhole();
        let hfov = 2.0 * (cx / fx).atan();
        assert!((hfov.to_degrees() - 70.0).abs() < 1e-12);
        assert_eq!((fx, cx, cy), (fy, 2000.0, 1500.0));
        assert!(check_camera(&c).is_ok());
    }
}
