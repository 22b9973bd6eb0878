//! The plan as a USD stage (`.usda`, USD's text form) for the DCC tools and
//! engines that exchange scenes in USD (Omniverse, Houdini, Maya, Unreal,
//! Blender): one `UsdGeom.Camera` per drone, its transform sampled from the
//! flyable trajectory, and optionally the actors and the set.
//!
//! Conventions, written into the stage so that a reader needs nothing else:
//! - `upAxis = "Z"` and `metersPerUnit = 1`: vp4d's own frame (x, y on the
//!   ground, z up, metres), so positions are written as they are.
//! - `timeCodesPerSecond` (and `framesPerSecond`) = the sample rate: the
//!   sample at `t` seconds is at time code `t * rate`, step `k` of the plan at
//!   `k * step * rate`.
//! - A USD camera looks down its local -Z with +Y up in the image. Its
//!   transform's rows are the image's right, the image's up, minus the
//!   viewing direction, and the position (USD's row-vector matrices).
//! - Lens: the filmback is a 36 mm-wide sensor with the image's aspect;
//!   `focalLength` is 36 mm times the focal length in pixels over the
//!   image width, so the field of view is the drone camera's. UsdGeom gives
//!   lens and filmback values in tenths of a scene unit, which with
//!   metres is 0.1 m: a 36 mm sensor is written `horizontalAperture = 0.36`.
//!   A principal point off the centre becomes the aperture offsets.

use std::fmt::Write as _;

use glam::DVec3;

use crate::export::samples::ExportDrone;
use crate::flight::smooth::Sample;
use crate::world::{Camera, World};

/// Width of the sensor the lens values are given for, millimetres.
pub const SENSOR_WIDTH_MM: f64 = 36.0;

/// Millimetres per "tenth of a scene unit" at `metersPerUnit = 1`.
const MM_PER_LENS_UNIT: f64 = 100.0;

/// One drone for [`usda`]: its samples and its camera's intrinsics.
#[derive(Debug, Clone, Copy)]
pub struct UsdDrone<'a> {
    /// The samples, name and index.
    pub drone: ExportDrone<'a>,
    /// Its camera (focal length, image size, principal point).
    pub camera: Camera,
}

/// What [`usda`] writes beside the cameras.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UsdOptions {
    /// The samples' rate, Hz: the stage's `timeCodesPerSecond`.
    pub rate: f64,
    /// Write the actors (a mesh each, its points sampled at every plan
    /// step, so that deforming characters deform) and the set (the height
    /// map's boxes and the set meshes, as one static mesh).
    pub scene: bool,
}

/// A USD identifier for a prim: `d<index>` then the name's letters, digits
/// and underscores (USD prim names are C identifiers).
fn prim_name(prefix: &str, index: usize, name: &str) -> String {
    let mut out = format!("{prefix}{index}");
    let clean: String = name.chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '_' }).collect();
    if !clean.is_empty() {
        out.push('_');
        out.push_str(&clean);
    }
    out
}

/// A string as a USD string literal.
fn quoted(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\x{:02x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A time code: `t * rate`, snapped to the integer when within rounding of
/// it (samples at `k / rate` land on frame `k`).
fn time_code(t: f64, rate: f64) -> f64 {
    let code = t * rate;
    if (code - code.round()).abs() < 1e-9 * code.abs().max(1.0) { code.round() } else { code }
}

/// The camera-to-world matrix of a sample, as USD's row vectors: image
/// right, image up, backwards, position.
pub fn camera_matrix(s: &Sample) -> [[f64; 4]; 4] {
    let [right, up, forward] = camera_axes(s);
    [
        [right.x, right.y, right.z, 0.0],
        [up.x, up.y, up.z, 0.0],
        [-forward.x, -forward.y, -forward.z, 0.0],
        [s.x, s.y, s.z, 1.0],
    ]
}

/// A sample's camera frame in vp4d's axes: the image's right, the image's
/// up and the viewing direction (level: no roll).
pub fn camera_axes(s: &Sample) -> [DVec3; 3] {
    let (sy, cy) = s.yaw.sin_cos();
    let (sp, cp) = s.pitch.sin_cos();
    let forward = DVec3::new(cp * cy, cp * sy, -sp);
    let right = DVec3::new(sy, -cy, 0.0);
    [right, right.cross(forward), forward]
}

/// `(a, b, c)` of doubles, each as the shortest text that reads back the same.
fn tuple(values: &[f64]) -> String {
    let parts: Vec<String> = values.iter().map(|v| format!("{v}")).collect();
    format!("({})", parts.join(", "))
}

/// The lens values of a camera: focal length, horizontal and vertical
/// aperture and their offsets, in tenths of a scene unit.
pub fn lens(camera: &Camera) -> [f64; 5] {
    let (w, h) = (camera.width as f64, camera.height as f64);
    let mm = SENSOR_WIDTH_MM / w; // millimetres per pixel on the sensor
    let focal = camera.focal_px * mm;
    let (ha, va) = (SENSOR_WIDTH_MM, h * mm);
    // The filmback's centre relative to the lens axis: right and up.
    let ho = (w / 2.0 - camera.principal_point.x) * mm;
    let vo = (camera.principal_point.y - h / 2.0) * mm;
    [focal, ha, va, ho, vo].map(|v| v / MM_PER_LENS_UNIT)
}

/// The stage: a `World` xform with a `Drones` scope of cameras and, with
/// [`UsdOptions::scene`], `Actors` and `Set`. `world` gives the name, the
/// step and the scene.
pub fn usda(world: &World, drones: &[UsdDrone], options: &UsdOptions) -> String {
    let rate = options.rate;
    let codes = drones.iter().flat_map(|d| d.drone.samples.iter().map(|s| time_code(s.t, rate)));
    let (mut start, mut end) = codes.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), c| (a.min(c), b.max(c)));
    if options.scene {
        let last = world.time().horizon.saturating_sub(1) as f64 * world.time().step;
        start = start.min(0.0);
        end = end.max(time_code(last, rate));
    }
    if !start.is_finite() {
        (start, end) = (0.0, 0.0);
    }
    let mut out = String::from("#usda 1.0\n(\n");
    let _ = writeln!(out, "    defaultPrim = \"World\"");
    let doc = format!("vp4d plan of {}: drone cameras on their flyable trajectories", world.name());
    let _ = writeln!(out, "    doc = {}", quoted(&doc));
    let _ = writeln!(out, "    endTimeCode = {end}");
    let _ = writeln!(out, "    framesPerSecond = {rate}");
    let _ = writeln!(out, "    metersPerUnit = 1");
    let _ = writeln!(out, "    startTimeCode = {start}");
    let _ = writeln!(out, "    timeCodesPerSecond = {rate}");
    let _ = writeln!(out, "    upAxis = \"Z\"");
    out.push_str(")\n\ndef Xform \"World\"\n{\n    def Scope \"Drones\"\n    {\n");
    for d in drones {
        write_camera(&mut out, d, rate);
    }
    out.push_str("    }\n");
    if options.scene {
        write_actors(&mut out, world, rate);
        write_set(&mut out, world);
    }
    out.push_str("}\n");
    out
}

fn write_camera(out: &mut String, d: &UsdDrone, rate: f64) {
    let [focal, ha, va, ho, vo] = lens(&d.camera);
    let _ = writeln!(out, "        def Camera \"{}\"\n        {{", prim_name("d", d.drone.drone, d.drone.name));
    let _ = writeln!(out, "            float2 clippingRange = (0.1, 100000)");
    let _ = writeln!(out, "            float focalLength = {focal}");
    let _ = writeln!(out, "            float horizontalAperture = {ha}");
    let _ = writeln!(out, "            float horizontalApertureOffset = {ho}");
    let _ = writeln!(out, "            token projection = \"perspective\"");
    let _ = writeln!(out, "            float verticalAperture = {va}");
    let _ = writeln!(out, "            float verticalApertureOffset = {vo}");
    let _ = writeln!(out, "            custom int vp4d:drone = {}", d.drone.drone);
    let _ = writeln!(out, "            custom string vp4d:name = {}", quoted(d.drone.name));
    let _ = writeln!(out, "            custom double vp4d:focalLengthPixels = {}", d.camera.focal_px);
    let _ = writeln!(out, "            custom int2 vp4d:imageSize = ({}, {})", d.camera.width, d.camera.height);
    out.push_str("            matrix4d xformOp:transform.timeSamples = {\n");
    for s in d.drone.samples {
        let rows: Vec<String> = camera_matrix(s).iter().map(|r| tuple(r)).collect();
        let _ = writeln!(out, "                {}: ( {} ),", time_code(s.t, rate), rows.join(", "));
    }
    out.push_str("            }\n");
    out.push_str("            uniform token[] xformOpOrder = [\"xformOp:transform\"]\n        }\n");
}

/// `[(x, y, z), ...]` of points.
fn points(ps: impl Iterator<Item = DVec3>) -> String {
    let parts: Vec<String> = ps.map(|p| tuple(&[p.x, p.y, p.z])).collect();
    format!("[{}]", parts.join(", "))
}

/// A triangle mesh's topology: `faceVertexCounts` and `faceVertexIndices`
/// of `n` unshared triangles.
fn triangle_topology(out: &mut String, indent: &str, n: usize) {
    let counts = vec!["3"; n].join(", ");
    let indices: Vec<String> = (0..3 * n).map(|i| i.to_string()).collect();
    let _ = writeln!(out, "{indent}int[] faceVertexCounts = [{counts}]");
    let _ = writeln!(out, "{indent}int[] faceVertexIndices = [{}]", indices.join(", "));
}

/// Each actor as a mesh of its triangles (corners unshared, so that every
/// shape kind is written alike), its points at every step's time code: the
/// rigid ones move, the deforming ones deform.
fn write_actors(out: &mut String, world: &World, rate: f64) {
    out.push_str("    def Scope \"Actors\"\n    {\n");
    let step = world.time().step;
    for (a, actor) in world.actors().iter().enumerate() {
        let faces = actor.faces().len();
        let at = |t: usize| (0..faces).flat_map(move |f| actor.world_triangles(f, t)).flatten();
        let n = at(0).count() / 3;
        let _ = writeln!(out, "        def Mesh \"{}\"\n        {{", prim_name("a", a, actor.name()));
        triangle_topology(out, "            ", n);
        let _ = writeln!(out, "            uniform bool doubleSided = 1");
        out.push_str("            point3f[] points.timeSamples = {\n");
        for t in 0..world.time().horizon {
            let _ = writeln!(out, "                {}: {},", time_code(t as f64 * step, rate), points(at(t)));
        }
        out.push_str("            }\n");
        let _ = writeln!(out, "            custom string vp4d:name = {}", quoted(actor.name()));
        out.push_str("        }\n");
    }
    out.push_str("    }\n");
}

/// The set's triangles: each occluding height-map cell's box (its top and
/// four sides, wound outwards) and every set-mesh triangle.
pub fn set_triangles(world: &World) -> Vec<[DVec3; 3]> {
    let map = world.map();
    let g = map.cell_size();
    let mut tris: Vec<[DVec3; 3]> = Vec::new();
    for i in 0..map.nx() {
        for j in 0..map.ny() {
            let h = map.height(i, j);
            if h <= 0.0 {
                continue;
            }
            let lo = map.origin() + glam::DVec2::new(i as f64, j as f64) * g;
            let c = |dx: f64, dy: f64, z: f64| DVec3::new(lo.x + dx * g, lo.y + dy * g, z);
            let quads = [
                [c(0.0, 0.0, h), c(1.0, 0.0, h), c(1.0, 1.0, h), c(0.0, 1.0, h)],
                [c(0.0, 0.0, 0.0), c(1.0, 0.0, 0.0), c(1.0, 0.0, h), c(0.0, 0.0, h)],
                [c(1.0, 0.0, 0.0), c(1.0, 1.0, 0.0), c(1.0, 1.0, h), c(1.0, 0.0, h)],
                [c(1.0, 1.0, 0.0), c(0.0, 1.0, 0.0), c(0.0, 1.0, h), c(1.0, 1.0, h)],
                [c(0.0, 1.0, 0.0), c(0.0, 0.0, 0.0), c(0.0, 0.0, h), c(0.0, 1.0, h)],
            ];
            for [a, b, c, d] in quads {
                tris.push([a, b, c]);
                tris.push([a, c, d]);
            }
        }
    }
    tris.extend(world.set().world_triangles());
    tris
}

/// The set as one static mesh ([`set_triangles`]).
fn write_set(out: &mut String, world: &World) {
    let tris = set_triangles(world);
    if tris.is_empty() {
        return;
    }
    out.push_str("    def Mesh \"Set\"\n    {\n");
    triangle_topology(out, "        ", tris.len());
    let _ = writeln!(out, "        uniform bool doubleSided = 1");
    let _ = writeln!(out, "        point3f[] points = {}", points(tris.iter().flatten().copied()));
    out.push_str("    }\n");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_camera_frame_is_right_up_back_and_orthonormal() {
        let s = Sample { x: 1.0, y: 2.0, z: 3.0, yaw: 0.7, pitch: 0.4, ..Default::default() };
        let m = camera_matrix(&s);
        let row = |k: usize| DVec3::new(m[k][0], m[k][1], m[k][2]);
        let (right, up, back) = (row(0), row(1), row(2));
        assert!((right.cross(up) - back).length() < 1e-12, "right-handed: X x Y = Z");
        for (a, b) in [(right, up), (up, back), (back, right)] {
            assert!(a.dot(b).abs() < 1e-12);
        }
        // Looking along the yaw, pitched 0.4 rad below the horizon.
        let forward = -back;
        assert!((forward.z + 0.4f64.sin()).abs() < 1e-12);
        assert!((forward.y.atan2(forward.x) - 0.7).abs() < 1e-12);
        assert!(up.z > 0.0, "the image's up points up");
        assert_eq!(m[3], [1.0, 2.0, 3.0, 1.0]);
    }

    #[test]
    fn the_lens_gives_the_cameras_field_of_view() {
        let cam = Camera::new(1000.0, 4000, 3000, 0.5);
        let [focal, ha, va, ho, vo] = lens(&cam);
        let fov = 2.0 * (ha / (2.0 * focal)).atan();
        assert!((fov - 2.0 * (2000.0f64 / 1000.0).atan()).abs() < 1e-12);
        assert!((va / ha - 0.75).abs() < 1e-12);
        assert_eq!((ho, vo), (0.0, 0.0));
        assert!((ha - 0.36).abs() < 1e-12, "36 mm in tenths of a metre");
    }

    #[test]
    fn prim_names_are_identifiers() {
        assert_eq!(prim_name("d", 2, "cam A/1"), "d2_cam_A_1");
        assert_eq!(prim_name("d", 0, ""), "d0");
        assert_eq!(quoted("a\"b\\c"), "\"a\\\"b\\\\c\"");
    }
}
