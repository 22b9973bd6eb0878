//! Writing a smoothing in the hand-off formats (`export::export_files`):
//! the bytes `vp4d export` writes, for hosts that write files themselves.

use super::smooth::{smooth_ref, vp4d_smooth};
use super::status::*;
use super::world::vp4d_world;
use crate::Error;
use crate::export::altitude::AltitudeReference;
use crate::export::{ExportFormat, ExportRequest, export_files};
use crate::world::GeoOrigin;

/// Formats for `vp4d_export_desc.format`: `drone,t,x,y,z,yaw,pitch,vx,vy,vz`
/// CSV (geo columns appended with a geo origin).
pub const VP4D_EXPORT_CSV: u32 = 1;
/// JSON samples (`vp4d-samples/1`) with the smoothing report.
pub const VP4D_EXPORT_JSON: u32 = 2;
/// A QGroundControl `.plan` mission (one drone; needs a geo origin).
pub const VP4D_EXPORT_QGC_PLAN: u32 = 3;
/// A KML path per drone (needs a geo origin).
pub const VP4D_EXPORT_KML: u32 = 4;
/// A USD stage (`.usda` text): a camera per drone, optionally the scene.
pub const VP4D_EXPORT_USD: u32 = 5;
/// glTF 2.0 (`.gltf` text, or `.glb` with `binary`): camera nodes, optionally the scene.
pub const VP4D_EXPORT_GLTF: u32 = 6;
/// A Litchi mission CSV (one drone; needs a geo origin).
pub const VP4D_EXPORT_LITCHI: u32 = 7;
/// A DJI WPML mission `.kmz` (one drone; needs a geo origin; binary).
pub const VP4D_EXPORT_WPML: u32 = 8;

/// Altitude references for `vp4d_export_desc.altitude`: the format's
/// default (ellipsoid for CSV, JSON and KML; take-off for the missions).
pub const VP4D_ALTITUDE_DEFAULT: u32 = 0;
/// Above the take-off point (the ground below the drone's first waypoint).
pub const VP4D_ALTITUDE_TAKEOFF: u32 = 1;
/// Geodetic: above the WGS84 ellipsoid.
pub const VP4D_ALTITUDE_ELLIPSOID: u32 = 2;
/// Above the height map under the drone.
pub const VP4D_ALTITUDE_GROUND: u32 = 3;

/// `vp4d_export_desc.drone`: every trajectory (for the one-drone formats,
/// only when the smoothing has one).
pub const VP4D_EXPORT_ALL_DRONES: u32 = 0xFFFF_FFFF;

/// Options of `vp4d_smooth_export`; fill with `vp4d_export_desc_init`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct vp4d_export_desc {
    /// `sizeof(vp4d_export_desc)`.
    pub struct_size: u32,
    /// A `VP4D_EXPORT_*` format (default CSV).
    pub format: u32,
    /// A `VP4D_ALTITUDE_*` reference (default: the format's).
    pub altitude: u32,
    /// 1: USD and glTF carry the actors and the set too (default 0).
    pub with_scene: u32,
    /// 1: glTF as binary `.glb` (default 0: `.gltf` text with the buffer inline).
    pub binary: u32,
    /// The trajectory to write (its index in the smoothing), or
    /// `VP4D_EXPORT_ALL_DRONES` (the default).
    pub drone: u32,
    /// 0 (default): the world's geo origin (a scenario file's `geo`; a built
    /// world has none); 1: `geo_latitude` ... `geo_heading`.
    pub use_geo: u32,
    /// Reserved, 0.
    pub reserved: u32,
    /// Sample rate, Hz, within (0, 1000]; 0 (default): 20 Hz, and for the
    /// missions (QGC, Litchi, WPML) a waypoint per plan step.
    pub rate: f64,
    /// Degrees north, within [-90, 90] (with `use_geo` 1).
    pub geo_latitude: f64,
    /// Degrees east, within [-180, 180].
    pub geo_longitude: f64,
    /// Metres: the geodetic altitude of the ground plane z = 0 at the origin.
    pub geo_altitude: f64,
    /// Compass degrees of the local +y axis.
    pub geo_heading: f64,
}

// SAFETY: #[repr(C)], and its first field is `struct_size: u32` (asserted below).
unsafe impl StructSize for vp4d_export_desc {
    const NAME: &'static str = "vp4d_export_desc";
}
const _: () = {
    assert!(std::mem::offset_of!(vp4d_export_desc, struct_size) == 0);
    assert!(std::mem::size_of::<vp4d_export_desc>() == 72);
};

fn default_desc() -> vp4d_export_desc {
    vp4d_export_desc {
        struct_size: std::mem::size_of::<vp4d_export_desc>() as u32,
        format: VP4D_EXPORT_CSV,
        altitude: VP4D_ALTITUDE_DEFAULT,
        with_scene: 0,
        binary: 0,
        drone: VP4D_EXPORT_ALL_DRONES,
        use_geo: 0,
        reserved: 0,
        rate: 0.0,
        geo_latitude: 0.0,
        geo_longitude: 0.0,
        geo_altitude: 0.0,
        geo_heading: 0.0,
    }
}

/// Fills `*desc` (caller-owned; the caller sets `desc->struct_size`, the
/// rest is written, up to that many bytes) with the defaults: CSV of every
/// drone at 20 Hz, the world's geo origin, the format's altitude
/// reference. Thread-safe.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_export_desc_init(desc: *mut vp4d_export_desc) -> vp4d_status {
    guard(|| {
        // SAFETY: `desc` is NULL or a caller-owned vp4d_export_desc of its
        // struct_size bytes (header rules "out" and "struct_size").
        unsafe { write_out(desc, "desc", default_desc()) }
    })
}

fn format_of(code: u32) -> Result<ExportFormat, Failure> {
    Ok(match code {
        VP4D_EXPORT_CSV => ExportFormat::Csv,
        VP4D_EXPORT_JSON => ExportFormat::Json,
        VP4D_EXPORT_QGC_PLAN => ExportFormat::QgcPlan,
        VP4D_EXPORT_KML => ExportFormat::Kml,
        VP4D_EXPORT_USD => ExportFormat::Usd,
        VP4D_EXPORT_GLTF => ExportFormat::Gltf,
        VP4D_EXPORT_LITCHI => ExportFormat::Litchi,
        VP4D_EXPORT_WPML => ExportFormat::Wpml,
        other => return Err(invalid(format!("desc.format = {other}: expected a VP4D_EXPORT_* value"))),
    })
}

fn altitude_of(code: u32) -> Result<Option<AltitudeReference>, Failure> {
    Ok(match code {
        VP4D_ALTITUDE_DEFAULT => None,
        VP4D_ALTITUDE_TAKEOFF => Some(AltitudeReference::Takeoff),
        VP4D_ALTITUDE_ELLIPSOID => Some(AltitudeReference::Ellipsoid),
        VP4D_ALTITUDE_GROUND => Some(AltitudeReference::Ground),
        other => return Err(invalid(format!("desc.altitude = {other}: expected a VP4D_ALTITUDE_* value"))),
    })
}

fn flag(name: &str, v: u32) -> Result<bool, Failure> {
    match v {
        0 => Ok(false),
        1 => Ok(true),
        other => Err(invalid(format!("desc.{name} = {other}: expected 0 or 1"))),
    }
}

/// A request's error naming the desc field (`desc.altitude`).
fn in_desc(e: Error) -> Failure {
    let field = match e.field() {
        f @ ("altitude" | "rate" | "with_scene" | "drone" | "binary") => format!("desc.{f}"),
        "geo" => "desc.use_geo".to_string(),
        f if f.starts_with("geo.") => format!("desc.geo_{}", &f[4..]),
        _ => return e.into(),
    };
    e.with_field(field).into()
}

/// Writes `smooth` (made from `world`'s plan) as `desc` asks (NULL: the
/// defaults) into `out` (caller-owned, `cap` bytes; NULL when `cap` is 0):
/// the bytes of the file `vp4d export --format ...` writes, without a NUL
/// (text formats are UTF-8; `.glb` and `.kmz` are binary). `*len` = bytes
/// needed; BUFFER_TOO_SMALL when `cap` is less. The file is made on each
/// call, so a length query costs one export: a caller that knows a bound
/// passes a buffer that large at once.
///
/// The one-drone formats (QGC, Litchi, WPML) write one trajectory:
/// `desc->drone`, or the only one. The JSON's `smoothing` is the
/// smoothing's report (the CLI adds the plans' scores, which need a
/// coverage engine). INVALID_ARGUMENT (naming the desc field) for a bad
/// code, a rate out of range, a format that needs a geo origin without
/// one, an altitude reference the format cannot state, `with_scene` for a
/// format without a scene, a drone the smoothing does not have; TOO_LARGE
/// past what a `.glb` or `.kmz` holds (4 GiB). Blocks the calling thread
/// (milliseconds for a 4-drone, 20-step plan at 20 Hz); thread-safe on a
/// shared world and smoothing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn vp4d_smooth_export(
    world: *const vp4d_world,
    smooth: *const vp4d_smooth,
    desc: *const vp4d_export_desc,
    out: *mut u8,
    cap: usize,
    len: *mut usize,
) -> vp4d_status {
    guard(|| {
        // SAFETY: `world` is NULL or a live world handle (header rule "handle").
        let w = unsafe { ref_arg(world, "world") }?;
        // SAFETY: `smooth` is NULL or a live smoothing handle (header rule "handle").
        let s = unsafe { smooth_ref(smooth) }?;
        // SAFETY: `desc` is NULL or a vp4d_export_desc with struct_size
        // set, whole when that is its size, unchanged during the call
        // (header rules "in" and "struct_size").
        let d = unsafe { opt_read_desc(desc, "desc", default_desc()) }?;
        if d.reserved != 0 {
            return Err(invalid(format!("desc.reserved = {}: must be 0", d.reserved)));
        }
        if !(d.rate == 0.0 || d.rate.is_finite() && d.rate > 0.0) {
            return Err(invalid(format!("desc.rate = {}: must be 0 (the default) or within (0, 1000] Hz", d.rate)));
        }
        let geo = match flag("use_geo", d.use_geo)? {
            false => w.scenario.geo,
            true => Some(GeoOrigin {
                latitude: d.geo_latitude,
                longitude: d.geo_longitude,
                altitude: d.geo_altitude,
                heading: d.geo_heading,
            }),
        };
        let sm = s.smoothed();
        let format = format_of(d.format)?;
        let drone = match d.drone {
            VP4D_EXPORT_ALL_DRONES if format.per_drone() && sm.trajectories.len() != 1 => {
                return Err(invalid(format!(
                    "desc.drone = VP4D_EXPORT_ALL_DRONES: {} writes one mission per drone, and the smoothing has {}: set desc.drone",
                    format.name(),
                    sm.trajectories.len()
                )));
            }
            VP4D_EXPORT_ALL_DRONES => None,
            k => Some(k as usize),
        };
        let report = sm.report_json();
        let req = ExportRequest {
            format,
            rate: (d.rate > 0.0).then_some(d.rate),
            geo,
            altitude: altitude_of(d.altitude)?,
            with_scene: flag("with_scene", d.with_scene)?,
            drone,
            report: Some(&report),
            binary: flag("binary", d.binary)?,
        };
        let files = export_files(&w.scenario.world, sm, &req).map_err(in_desc)?;
        // One file: every drone's, or the one drone's.
        let bytes = files.first().map(|f| f.bytes.as_slice()).unwrap_or_default();
        // SAFETY: `out` is NULL or has `cap` writable bytes and `len` is NULL
        // or a writable size_t, neither overlapping the other (header rule "out").
        unsafe { copy_out(bytes, out, cap, len, "bytes") }
    })
}
