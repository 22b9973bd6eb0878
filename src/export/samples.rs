//! Writing sampled trajectories for drone and DCC tools: CSV, JSON,
//! QGroundControl `.plan` missions, Litchi mission CSV and KML.
//!
//! Every writer is a pure function from samples to text (or a JSON value):
//! the samples arrive at the rate wanted ([`crate::flight::smooth()`] makes
//! them) and are written as they are, in the world's frame, and, where a
//! [`GeoOrigin`] is given, as WGS84 positions converted exactly
//! ([`crate::world::geo`]). Nothing here reads or writes files.
//!
//! Altitudes are measured in the [`GeoFrame`]'s reference
//! ([`crate::export::altitude`]): the CSV and JSON `altitude`, the KML
//! coordinates, the `.plan` and Litchi waypoints. `ellipsoid` is the
//! geodetic altitude of the point, above the WGS84 ellipsoid when
//! `geo.altitude` is ellipsoidal, above mean sea level when it is AMSL.
//! KML's `absolute` altitudes, MAVLink's `MAV_FRAME_GLOBAL` and
//! QGroundControl's home are read as AMSL, so for those give
//! `geo.altitude` as AMSL. A format that cannot state a reference refuses
//! it with an error naming `--altitude` ([`crate::export::ExportFormat::altitudes`]).

use std::fmt::Write as _;

use serde_json::{Map, Value, json};

use crate::export::altitude::{Altimeter, AltitudeReference, GeoFrame};
use crate::export::palette::drone_colour;
use crate::flight::smooth::Sample;
use crate::{Error, Result};

/// One drone's samples for a writer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExportDrone<'a> {
    /// The drone's index (the CSV's and JSON's `drone`).
    pub drone: usize,
    /// Display name (JSON, KML).
    pub name: &'a str,
    /// The samples, in time order, at the rate to write.
    pub samples: &'a [Sample],
}

/// The CSV header without geo-referencing: a contract that scripts read by
/// name, so columns are only ever appended.
pub const CSV_HEADER: &str = "drone,t,x,y,z,yaw,pitch,vx,vy,vz";

/// The columns [`csv()`] and [`json()`] append with a [`GeoOrigin`]: degrees,
/// degrees, metres, compass degrees.
pub const GEO_COLUMNS: [&str; 4] = ["latitude", "longitude", "altitude", "heading"];

/// The `schema` of [`json()`]'s object.
pub const JSON_SCHEMA: &str = "vp4d-samples/1";

/// The per-sample columns shared by CSV and JSON, without `drone`.
const COLUMNS: [&str; 9] = ["t", "x", "y", "z", "yaw", "pitch", "vx", "vy", "vz"];

fn row(s: &Sample) -> [f64; 9] {
    [s.t, s.x, s.y, s.z, s.yaw, s.pitch, s.vx, s.vy, s.vz]
}

/// Latitude, longitude, altitude (in the frame's reference, by the
/// drone's altimeter) and compass heading of a sample.
fn geo_row(geo: &GeoFrame, altimeter: &Altimeter, s: &Sample) -> [f64; 4] {
    let (g, altitude) = altimeter.place(s);
    [g.latitude, g.longitude, altitude, geo.origin.bearing_of_yaw(s.yaw)]
}

/// The error of a writer asked for an altitude reference its format cannot state.
fn unsupported(format: &str, r: AltitudeReference, why: &str) -> Error {
    Error::invalid("--altitude", r.name(), format!("{format} cannot state it: {why}"))
}

/// The samples as CSV: the header [`CSV_HEADER`] (then [`GEO_COLUMNS`]
/// with `geo`), one row per sample, drones in the order given. `yaw` is
/// the local, unwrapped heading in radians, `pitch` radians below the
/// horizon; `heading` the compass bearing of the yaw.
///
/// Numbers are written with Rust's `Display` for `f64`, the shortest text
/// that reads back as the same double, so every value round-trips exactly
/// (positions and degrees to the last bit, far below a nanometre); never
/// in exponent notation, which some CSV readers do not take.
pub fn csv(drones: &[ExportDrone], geo: Option<&GeoFrame>) -> String {
    let mut out = String::from(CSV_HEADER);
    if geo.is_some() {
        for c in GEO_COLUMNS {
            out.push(',');
            out.push_str(c);
        }
    }
    out.push('\n');
    for d in drones {
        let altimeter = geo.zip(d.samples.first()).map(|(g, first)| g.altimeter(first));
        for s in d.samples {
            // Writing to a String cannot fail.
            let _ = write!(out, "{}", d.drone);
            for v in row(s) {
                let _ = write!(out, ",{v}");
            }
            if let (Some(geo), Some(a)) = (geo, &altimeter) {
                for v in geo_row(geo, a, s) {
                    let _ = write!(out, ",{v}");
                }
            }
            out.push('\n');
        }
    }
    out
}

/// The samples as a JSON object: `schema` ([`JSON_SCHEMA`]), `columns`
/// (`t, x, y, z, yaw, pitch, vx, vy, vz`, then [`GEO_COLUMNS`] with
/// `geo`), `geo` (the origin, when given, with its `altitude_reference`) and `drones`, each `{drone,
/// name, samples}` with one array per sample in the order of `columns`.
/// Always a `Value::Object`, so that a caller can add keys (the CLI adds
/// its smoothing settings).
pub fn json(drones: &[ExportDrone], geo: Option<&GeoFrame>) -> Value {
    let mut columns: Vec<&str> = COLUMNS.to_vec();
    if geo.is_some() {
        columns.extend(GEO_COLUMNS);
    }
    let drones: Vec<Value> = drones
        .iter()
        .map(|d| {
            let altimeter = geo.zip(d.samples.first()).map(|(g, first)| g.altimeter(first));
            let samples: Vec<Value> = d
                .samples
                .iter()
                .map(|s| {
                    let mut r: Vec<f64> = row(s).to_vec();
                    if let (Some(geo), Some(a)) = (geo, &altimeter) {
                        r.extend(geo_row(geo, a, s));
                    }
                    json!(r)
                })
                .collect();
            json!({"drone": d.drone, "name": d.name, "samples": samples})
        })
        .collect();
    let mut obj = Map::new();
    obj.insert("schema".into(), json!(JSON_SCHEMA));
    obj.insert("columns".into(), json!(columns));
    if let Some(f) = geo {
        let g = f.origin;
        obj.insert(
            "geo".into(),
            json!({"latitude": g.latitude, "longitude": g.longitude, "altitude": g.altitude, "heading": g.heading,
                   "altitude_reference": f.altitude.name()}),
        );
    }
    obj.insert("drones".into(), Value::Array(drones));
    Value::Object(obj)
}

/// The autopilot a `.plan` is written for (its `firmwareType`, MAVLink's
/// `MAV_AUTOPILOT`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum QgcFirmware {
    /// PX4 (`MAV_AUTOPILOT_PX4` = 12).
    #[default]
    Px4,
    /// ArduPilot (`MAV_AUTOPILOT_ARDUPILOTMEGA` = 3).
    ArduPilot,
}

impl QgcFirmware {
    /// Its `MAV_AUTOPILOT` value.
    pub fn mav_autopilot(self) -> u32 {
        match self {
            QgcFirmware::Px4 => 12,
            QgcFirmware::ArduPilot => 3,
        }
    }
}

/// How [`qgc_plan`] writes a mission.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QgcOptions {
    /// Waypoint acceptance radius, metres (param 2 of `MAV_CMD_NAV_WAYPOINT`).
    pub acceptance_radius: f64,
    /// A new `MAV_CMD_DO_CHANGE_SPEED` is written when the horizontal speed
    /// differs from the last one written by more than this, m/s.
    pub speed_step: f64,
    /// The autopilot.
    pub firmware: QgcFirmware,
}

impl Default for QgcOptions {
    fn default() -> Self {
        QgcOptions { acceptance_radius: 0.5, speed_step: 0.1, firmware: QgcFirmware::Px4 }
    }
}

// MAVLink command and frame numbers, from the MAVLink common message set
// (message_definitions/v1.0/common.xml, https://mavlink.io/en/messages/common.html).

/// `MAV_CMD_NAV_WAYPOINT`: params hold time s, acceptance radius m, pass
/// radius m, yaw degrees (compass), latitude, longitude, altitude.
const NAV_WAYPOINT: u32 = 16;
/// `MAV_CMD_NAV_TAKEOFF`: params pitch, empty, empty, yaw degrees,
/// latitude, longitude, altitude.
const NAV_TAKEOFF: u32 = 22;
/// `MAV_CMD_DO_CHANGE_SPEED`: params speed type (`SPEED_TYPE`: 0 airspeed,
/// 1 ground speed), speed m/s (-1 no change), throttle % (-1 no change),
/// then reserved.
const DO_CHANGE_SPEED: u32 = 178;
/// `MAV_CMD_DO_MOUNT_CONTROL`: params pitch, roll, yaw (degrees, pitch
/// positive up), altitude, latitude, longitude, mode (`MAV_MOUNT_MODE`).
const DO_MOUNT_CONTROL: u32 = 205;
/// `SPEED_TYPE_GROUNDSPEED`.
const SPEED_TYPE_GROUND: u32 = 1;
/// `MAV_MOUNT_MODE_MAVLINK_TARGETING`: the mount takes angles from MAVLink.
const MOUNT_MODE_MAVLINK_TARGETING: u32 = 2;
/// `MAV_FRAME_MISSION`: the frame of commands without a position.
const FRAME_MISSION: u32 = 2;
/// `MAV_FRAME_GLOBAL_RELATIVE_ALT`: latitude, longitude, metres above home.
const FRAME_GLOBAL_RELATIVE_ALT: u32 = 3;
/// `MAV_FRAME_GLOBAL`: latitude, longitude, metres above mean sea level.
const FRAME_GLOBAL: u32 = 0;
/// `MAV_FRAME_GLOBAL_TERRAIN_ALT`: latitude, longitude, metres above the terrain.
const FRAME_GLOBAL_TERRAIN_ALT: u32 = 10;
/// `MAV_TYPE_QUADROTOR`, the `.plan`'s `vehicleType`.
const VEHICLE_QUADROTOR: u32 = 2;
/// QGroundControl's altitude modes (`QGroundControlQmlGlobal::AltMode`):
/// "relative to launch" (`AltitudeModeRelative`, with
/// `MAV_FRAME_GLOBAL_RELATIVE_ALT`), AMSL (`AltitudeModeAbsolute`, with
/// `MAV_FRAME_GLOBAL`) and "terrain frame" (`AltitudeModeTerrainFrame`,
/// with `MAV_FRAME_GLOBAL_TERRAIN_ALT`, the autopilot following its own
/// terrain data).
const QGC_ALTITUDE_RELATIVE: u32 = 1;
const QGC_ALTITUDE_ABSOLUTE: u32 = 2;
const QGC_ALTITUDE_TERRAIN_FRAME: u32 = 4;

/// The MAVLink frame and QGroundControl altitude mode of a reference.
fn qgc_altitude(r: AltitudeReference) -> (u32, u32) {
    match r {
        AltitudeReference::Takeoff => (FRAME_GLOBAL_RELATIVE_ALT, QGC_ALTITUDE_RELATIVE),
        AltitudeReference::Ellipsoid => (FRAME_GLOBAL, QGC_ALTITUDE_ABSOLUTE),
        AltitudeReference::Ground => (FRAME_GLOBAL_TERRAIN_ALT, QGC_ALTITUDE_TERRAIN_FRAME),
    }
}

/// The slowest speed a `MAV_CMD_DO_CHANGE_SPEED` asks for, m/s: autopilots
/// read 0 as "stop" or refuse it (ArduPilot Rover needs at least 0.1),
/// while a hovering shot only wants the vehicle slow.
pub const QGC_MIN_SPEED: f64 = 0.1;

/// Samples closer than this (metres) are one place: a hover.
const HOLD_DISTANCE: f64 = 1e-6;

/// A gimbal pitch change smaller than this (degrees) writes no new
/// `MAV_CMD_DO_MOUNT_CONTROL`: it is rounding, not a move of the camera.
const PITCH_EPSILON_DEG: f64 = 1e-6;

/// One drone's samples as a QGroundControl plan file (JSON, the format of
/// <https://docs.qgroundcontrol.com/master/en/qgc-dev-guide/file_formats/plan.html>:
/// `fileType` "Plan", `version` 1, a `mission` of version 2 for a
/// quadrotor, empty `geoFence` and `rallyPoints`).
///
/// The home (`plannedHomePosition`) is the ground point below the first
/// sample (local z = 0), with its geodetic altitude. The items, each a
/// `SimpleItem` with `doJumpId` 1, 2, ...:
/// - `MAV_CMD_NAV_TAKEOFF` to the first sample's position;
/// - per sample, a `MAV_CMD_NAV_WAYPOINT` with params `[hold, acceptance
///   radius, 0 pass radius, compass bearing of the yaw, latitude,
///   longitude, altitude]` in the frame of `geo.altitude`:
///   `MAV_FRAME_GLOBAL_RELATIVE_ALT` above home (`takeoff`, QGroundControl's
///   altitude mode 1), `MAV_FRAME_GLOBAL` (`ellipsoid`, mode 2; read as
///   AMSL), or `MAV_FRAME_GLOBAL_TERRAIN_ALT` (`ground`, mode 4); samples
///   at one place with the same yaw and pitch (a hover) are one waypoint
///   whose hold is the time they span, and a waypoint at the last one's
///   place with another yaw or pitch (a turn on the spot) holds for the
///   time since it;
/// - before it, `MAV_CMD_DO_MOUNT_CONTROL` with the gimbal pitch (degrees,
///   MAVLink's positive up: minus the sample's pitch below the horizon;
///   roll and yaw 0, so the camera looks along the drone's heading; mode
///   `MAV_MOUNT_MODE_MAVLINK_TARGETING`) at the first sample and whenever
///   the pitch changes, and `MAV_CMD_DO_CHANGE_SPEED` (ground speed: the
///   leg's horizontal chord over its time, at least [`QGC_MIN_SPEED`], so
///   that straight legs keep the smoothed timing) at the first waypoint
///   and whenever it moves more than `options.speed_step` from the last one
///   written. Autopilots run such commands when they set off towards the
///   next waypoint, so each leg flies with its end sample's pitch and speed.
///
/// The altitude above home is the difference of geodetic altitudes, so
/// that every waypoint lies exactly on its sample: it equals the sample's
/// z up to the Earth's curvature between the first sample and this one
/// (`d^2 / 2R`, 7.8 cm at 1 km). `cruiseSpeed` and `hoverSpeed` are the
/// fastest leg speed (QGroundControl's time estimates use them).
/// A drone without samples gives a mission without items, which
/// QGroundControl refuses to open.
pub fn qgc_plan(drone: &ExportDrone, geo: &GeoFrame, options: &QgcOptions) -> String {
    let samples = drone.samples;
    let first = samples.first().copied().unwrap_or_default();
    let altimeter = geo.altimeter(&first);
    let home = altimeter.take_off();
    let (frame, altitude_mode) = qgc_altitude(geo.altitude);
    // A leg's speed is its horizontal chord over its time: what the
    // autopilot, flying straight from waypoint to waypoint, must hold to
    // keep the smoothed timing (the speed at a waypoint is 0 wherever the
    // smooth path stops there).
    let leg = |i: usize| -> Option<f64> {
        let (a, b) = (samples.get(i.checked_sub(1)?)?, samples.get(i)?);
        let dt = b.t - a.t;
        let d = (b.x - a.x).hypot(b.y - a.y);
        (dt > 0.0 && d > HOLD_DISTANCE).then(|| (d / dt).max(QGC_MIN_SPEED))
    };
    let top_speed = (1..samples.len()).filter_map(leg).fold(QGC_MIN_SPEED, f64::max);

    let mut items: Vec<Value> = Vec::new();
    let push = |items: &mut Vec<Value>, command: u32, frame: u32, params: [Value; 7], altitude: Option<f64>| {
        let mut item = Map::new();
        if let Some(alt) = altitude {
            item.insert("AMSLAltAboveTerrain".into(), Value::Null);
            item.insert("Altitude".into(), json!(alt));
            item.insert("AltitudeMode".into(), json!(altitude_mode));
        }
        item.insert("autoContinue".into(), json!(true));
        item.insert("command".into(), json!(command));
        item.insert("doJumpId".into(), json!(items.len() + 1));
        item.insert("frame".into(), json!(frame));
        item.insert("params".into(), Value::Array(params.into()));
        item.insert("type".into(), json!("SimpleItem"));
        items.push(Value::Object(item));
    };
    // Latitude, longitude, altitude and compass bearing.
    let place = |s: &Sample| {
        let (g, altitude) = altimeter.place(s);
        (g, altitude, geo.origin.bearing_of_yaw(s.yaw))
    };

    if let Some(s) = samples.first() {
        let (g, alt, bearing) = place(s);
        push(
            &mut items,
            NAV_TAKEOFF,
            frame,
            [json!(0), json!(0), json!(0), json!(bearing), json!(g.latitude), json!(g.longitude), json!(alt)],
            Some(alt),
        );
    }
    let mut last_pitch: Option<f64> = None;
    let mut last_speed: Option<f64> = None;
    // The last waypoint item and its sample, to fold holds into.
    let mut last_waypoint: Option<(usize, usize)> = None;
    for (i, s) in samples.iter().enumerate() {
        let mount = -s.pitch.to_degrees();
        let (g, alt, bearing) = place(s);
        if let Some((item, j)) = last_waypoint {
            let prev = &samples[j];
            let still = (s.x - prev.x).hypot(s.y - prev.y) <= HOLD_DISTANCE && (s.z - prev.z).abs() <= HOLD_DISTANCE;
            let same_view = (geo.origin.bearing_of_yaw(prev.yaw) - bearing).abs() < PITCH_EPSILON_DEG
                && last_pitch.is_some_and(|p| (p - mount).abs() <= PITCH_EPSILON_DEG);
            if still && same_view {
                // A hover: one waypoint that holds for the time it lasts.
                if let Some(params) = items[item].get_mut("params").and_then(Value::as_array_mut) {
                    let held = params[0].as_f64().unwrap_or(0.0);
                    params[0] = json!(held + (s.t - samples[i - 1].t));
                }
                continue;
            }
        }
        if last_pitch.is_none_or(|p| (p - mount).abs() > PITCH_EPSILON_DEG) {
            push(
                &mut items,
                DO_MOUNT_CONTROL,
                FRAME_MISSION,
                [json!(mount), json!(0), json!(0), json!(0), json!(0), json!(0), json!(MOUNT_MODE_MAVLINK_TARGETING)],
                None,
            );
            last_pitch = Some(mount);
        }
        // The first waypoint is where the takeoff ends: it sets the speed
        // of the leg after it.
        if let Some(v) = leg(i).or_else(|| if i == 0 { leg(1) } else { None }) {
            if last_speed.is_none_or(|l| (l - v).abs() > options.speed_step) {
                push(
                    &mut items,
                    DO_CHANGE_SPEED,
                    FRAME_MISSION,
                    [json!(SPEED_TYPE_GROUND), json!(v), json!(-1), json!(0), json!(0), json!(0), json!(0)],
                    None,
                );
                last_speed = Some(v);
            }
        }
        // A waypoint at the last one's place (turning on the spot) holds
        // for the time since it.
        let hold = match last_waypoint {
            Some((_, j)) if (s.x - samples[j].x).hypot(s.y - samples[j].y) <= HOLD_DISTANCE => s.t - samples[i - 1].t,
            _ => 0.0,
        };
        last_waypoint = Some((items.len(), i));
        push(
            &mut items,
            NAV_WAYPOINT,
            frame,
            [
                json!(hold),
                json!(options.acceptance_radius),
                json!(0),
                json!(bearing),
                json!(g.latitude),
                json!(g.longitude),
                json!(alt),
            ],
            Some(alt),
        );
    }

    let plan = json!({
        "fileType": "Plan",
        "version": 1,
        "groundStation": "QGroundControl",
        "mission": {
            "version": 2,
            "firmwareType": options.firmware.mav_autopilot(),
            "vehicleType": VEHICLE_QUADROTOR,
            "globalPlanAltitudeMode": altitude_mode,
            "cruiseSpeed": top_speed,
            "hoverSpeed": top_speed,
            "plannedHomePosition": [home.latitude, home.longitude, home.altitude],
            "items": items,
        },
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "rallyPoints": {"points": [], "version": 2},
    });
    // A Value always serialises.
    serde_json::to_string_pretty(&plan).unwrap_or_default() + "\n"
}

/// The header of a Litchi mission CSV ([`litchi`]): Litchi's columns, in
/// its order (15 action pairs, then altitude mode, speed, point of
/// interest and photo intervals).
pub fn litchi_header() -> String {
    let mut cols: Vec<String> = [
        "latitude",
        "longitude",
        "altitude(m)",
        "heading(deg)",
        "curvesize(m)",
        "rotationdir",
        "gimbalmode",
        "gimbalpitchangle",
    ]
    .map(String::from)
    .to_vec();
    for k in 1..=15 {
        cols.push(format!("actiontype{k}"));
        cols.push(format!("actionparam{k}"));
    }
    for c in [
        "altitudemode",
        "speed(m/s)",
        "poi_latitude",
        "poi_longitude",
        "poi_altitude(m)",
        "poi_altitudemode",
        "photo_timeinterval",
        "photo_distinterval",
    ] {
        cols.push(c.into());
    }
    cols.join(",")
}

/// Litchi's `gimbalmode` that interpolates the gimbal pitch between waypoints.
const LITCHI_GIMBAL_INTERPOLATE: u32 = 2;
/// Litchi's `altitudemode` for altitudes above the take-off point.
const LITCHI_ALTITUDE_TAKEOFF: u32 = 0;
/// Litchi's `altitudemode` for altitudes above the ground (Litchi's own
/// elevation data under each waypoint).
const LITCHI_ALTITUDE_GROUND: u32 = 1;

/// One drone's samples as a Litchi mission CSV (Litchi Mission Hub's
/// import format): the header [`litchi_header`], then a waypoint per
/// sample with its latitude and longitude, its altitude above the take-off
/// point (`altitudemode` 0: the ground point below the first sample, local
/// z = 0; the difference of geodetic altitudes, as for `.plan` missions)
/// or, with `ground`, above the height map (`altitudemode` 1),
/// the compass bearing of its yaw, a straight pass (`curvesize` 0), the
/// gimbal pitch in Litchi's sign (negative down: minus the pitch below the
/// horizon) interpolated towards the next waypoint (`gimbalmode` 2), no
/// actions (-1, 0), and the speed of the leg that starts there (its
/// horizontal chord over its time, at least [`QGC_MIN_SPEED`]; the last
/// waypoint repeats the last leg's), no point of interest and no photo
/// intervals (-1). Litchi has no ellipsoidal altitudes: `ellipsoid` is an
/// error naming `--altitude`.
pub fn litchi(drone: &ExportDrone, geo: &GeoFrame) -> Result<String> {
    let mode = match geo.altitude {
        AltitudeReference::Takeoff => LITCHI_ALTITUDE_TAKEOFF,
        AltitudeReference::Ground => LITCHI_ALTITUDE_GROUND,
        r => return Err(unsupported("litchi", r, "its altitudes are above take-off or above ground")),
    };
    let samples = drone.samples;
    let mut out = litchi_header();
    out.push('\n');
    let Some(first) = samples.first() else { return Ok(out) };
    let leg = |i: usize| -> Option<f64> {
        let (a, b) = (samples.get(i)?, samples.get(i + 1)?);
        let dt = b.t - a.t;
        (dt > 0.0).then(|| ((b.x - a.x).hypot(b.y - a.y) / dt).max(QGC_MIN_SPEED))
    };
    let mut speed = QGC_MIN_SPEED;
    let altimeter = geo.altimeter(first);
    for (i, s) in samples.iter().enumerate() {
        let (g, altitude) = altimeter.place(s);
        speed = leg(i).unwrap_or(speed);
        let heading = geo.origin.bearing_of_yaw(s.yaw).rem_euclid(360.0);
        let _ = write!(
            out,
            "{},{},{},{},0,0,{LITCHI_GIMBAL_INTERPOLATE},{}",
            g.latitude,
            g.longitude,
            altitude,
            heading,
            -s.pitch.to_degrees()
        );
        for _ in 0..15 {
            out.push_str(",-1,0");
        }
        let _ = writeln!(out, ",{mode},{speed},0,0,0,0,-1,-1");
    }
    Ok(out)
}

/// The drones' paths as KML 2.2 (`http://www.opengis.net/kml/2.2`): a
/// `Document` named `document_name` with one `Style` per drone (its line
/// colour, `aabbggrr`, distinct hues) and one `Placemark` per drone, named
/// after it, holding a `LineString` of its samples with `lon,lat,alt`
/// coordinates: `altitudeMode` `absolute` with the geodetic altitude
/// (`ellipsoid`; KML reads it as AMSL, see the module docs) or
/// `relativeToGround` with the altitude above the height map (`ground`;
/// Google Earth measures it from its own terrain). KML has no take-off
/// reference: `takeoff` is an error naming `--altitude`. Degrees are written with 10
/// decimals (11 micrometres), altitudes with 6. A drone with one sample
/// repeats it (a line needs two points); one without samples gets a
/// Placemark without geometry. Names are escaped; characters XML 1.0
/// cannot hold become U+FFFD.
pub fn kml(drones: &[ExportDrone], geo: &GeoFrame, document_name: &str) -> Result<String> {
    let mode = match geo.altitude {
        AltitudeReference::Ellipsoid => "absolute",
        AltitudeReference::Ground => "relativeToGround",
        r => return Err(unsupported("kml", r, "its altitudes are above sea level or above ground")),
    };
    let mut out = String::new();
    out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    out.push_str("<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n");
    let _ = writeln!(out, "  <name>{}</name>", xml_escape(document_name));
    for i in 0..drones.len() {
        let _ = writeln!(
            out,
            "  <Style id=\"drone-{i}\"><LineStyle><color>{}</color><width>3</width></LineStyle></Style>",
            kml_colour(i)
        );
    }
    for (i, d) in drones.iter().enumerate() {
        out.push_str("  <Placemark>\n");
        let _ = writeln!(out, "    <name>{}</name>", xml_escape(d.name));
        let _ = writeln!(out, "    <styleUrl>#drone-{i}</styleUrl>");
        if !d.samples.is_empty() {
            let _ = write!(out, "    <LineString>\n      <altitudeMode>{mode}</altitudeMode>\n      <coordinates>\n");
            let altimeter = geo.altimeter(&d.samples[0]);
            let point = |s: &Sample| {
                let (g, altitude) = altimeter.place(s);
                format!("        {:.10},{:.10},{:.6}\n", g.longitude, g.latitude, altitude)
            };
            for s in d.samples {
                out.push_str(&point(s));
            }
            if d.samples.len() == 1 {
                out.push_str(&point(&d.samples[0]));
            }
            out.push_str("      </coordinates>\n    </LineString>\n");
        }
        out.push_str("  </Placemark>\n");
    }
    out.push_str("</Document>\n</kml>\n");
    Ok(out)
}

/// Opaque KML colour (`aabbggrr`) of drone `i`: its colour in the
/// pictures ([`crate::export::palette`]).
fn kml_colour(i: usize) -> String {
    let [r, g, b] = drone_colour(i);
    format!("ff{b:02x}{g:02x}{r:02x}")
}

/// `s` as XML character data or attribute text.
pub(crate) fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // XML 1.0 Char: tab, newline, carriage return and U+0020 up,
            // less the surrogates (which a char cannot be) and U+FFFE/FFFF.
            '\t' | '\n' | '\r' => out.push(c),
            c if c < ' ' || c == '\u{FFFE}' || c == '\u{FFFF}' => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kml_colours_are_the_pictures_colours_opaque_in_kml_order() {
        // Drone 0 is [30, 90, 220] and drone 1 [0, 150, 140] in the
        // pictures: KML writes alpha, blue, green, red.
        assert_eq!(kml_colour(0), "ffdc5a1e");
        assert_eq!(kml_colour(1), "ff8c9600");
        // Six distinct drones, then the pictures' cycle again.
        let six: Vec<String> = (0..6).map(kml_colour).collect();
        assert!(six.iter().enumerate().all(|(i, c)| !six[..i].contains(c)), "{six:?}");
        assert_eq!(kml_colour(7), kml_colour(1));
    }

    #[test]
    fn escapes_markup_and_drops_what_xml_cannot_hold() {
        assert_eq!(xml_escape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&apos;");
        assert_eq!(xml_escape("x\u{1}y\tz"), "x\u{FFFD}y\tz");
    }

    #[test]
    fn firmware_numbers_are_mav_autopilot() {
        assert_eq!(QgcFirmware::Px4.mav_autopilot(), 12);
        assert_eq!(QgcFirmware::ArduPilot.mav_autopilot(), 3);
        assert_eq!(QgcOptions::default().firmware, QgcFirmware::Px4);
    }
}
