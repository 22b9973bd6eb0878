//! A drone's flight as a DJI WPML mission (`.kmz`), the waypoint format of
//! DJI Pilot 2 and FlightHub 2 (DJI's published "WPML" specification,
//! namespace `http://www.dji.com/wpmz/1.0.2`): a ZIP archive holding
//! `wpmz/template.kml` (the waypoint template the apps edit) and
//! `wpmz/waylines.wpml` (what the aircraft executes).
//!
//! Each sample is a waypoint (`Placemark`) with:
//! - its WGS84 longitude and latitude, and its height in the chosen
//!   [`AltitudeReference`]: above the take-off point
//!   (`relativeToStartPoint`), above the ellipsoid (`WGS84`), or above the
//!   ground (`realTimeFollowSurface` in the waylines, `aboveGroundLevel` in
//!   the template);
//! - the speed of the leg that starts there (its 3-D chord over its time,
//!   at least [`MIN_SPEED`]; the last repeats the last leg's);
//! - the compass heading of its yaw in [-180, 180], reached smoothly over
//!   the leg before it (`smoothTransition`, the shorter way round:
//!   `followBadArc`, which is the way the plan turns since no leg turns
//!   half a revolution);
//! - a curvature-continuous pass through the point
//!   (`toPointAndPassWithContinuityCurvature`), or a stop where the plan's
//!   speed is below [`STOP_SPEED`] (at rest, as at the start and end);
//! - a `gimbalRotate` action on arrival with `gimbalPitchRotateAngle` the
//!   camera pitch (DJI's sign: negative down; roll and yaw untouched, so
//!   the camera looks along the aircraft's heading), and a
//!   `gimbalEvenlyRotate` over the leg that follows towards the next
//!   waypoint's pitch, so the pitch changes as smoothly as it was planned.
//!
//! The mission ends hovering at the last waypoint (`finishAction`
//! `noAction`): a fleet sent home at once would fly paths nobody planned;
//! the pilots bring each aircraft back. The take-off security height is the
//! first waypoint's height above take-off (within DJI's [1.2, 1500] m).
//!
//! Ellipsoidal heights: the waylines state them as `WGS84`. The template
//! can only state absolute heights as EGM96 (above the geoid), which vp4d
//! cannot compute without a geoid model, so in that mode the template's
//! `height` is above take-off (`relativeToStartPoint`) and every waypoint
//! carries its `ellipsoidHeight` beside it.

use std::fmt::Write as _;

use crate::export::altitude::{AltitudeReference, GeoFrame};
use crate::export::samples::{ExportDrone, xml_escape};
use crate::export::zip;
use crate::flight::smooth::Sample;

/// WPML's XML namespace (specification version 1.0.2).
pub const WPML_NAMESPACE: &str = "http://www.dji.com/wpmz/1.0.2";
/// The template's path inside the `.kmz`.
pub const TEMPLATE_PATH: &str = "wpmz/template.kml";
/// The waylines' path inside the `.kmz`.
pub const WAYLINES_PATH: &str = "wpmz/waylines.wpml";

/// The slowest leg speed written, m/s: DJI reads a waypoint speed of 0 as
/// "use the global speed".
pub const MIN_SPEED: f64 = 0.1;
/// A waypoint where the plan flies slower than this (m/s) is a stop.
pub const STOP_SPEED: f64 = 0.05;

/// The aircraft and camera a mission declares (WPML `droneInfo` and
/// `payloadInfo`; the numbers are DJI's product enumeration).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WpmlOptions {
    /// `droneEnumValue` (77: Mavic 3 Enterprise series).
    pub drone_enum: u32,
    /// `droneSubEnumValue` (0: M3E).
    pub drone_sub_enum: u32,
    /// `payloadEnumValue` (66: the M3E camera).
    pub payload_enum: u32,
    /// `payloadPositionIndex` (0: the main gimbal).
    pub payload_position: u32,
}

impl Default for WpmlOptions {
    fn default() -> Self {
        WpmlOptions { drone_enum: 77, drone_sub_enum: 0, payload_enum: 66, payload_position: 0 }
    }
}

/// What WPML calls each reference: the waylines' `executeHeightMode`
/// and the template's `heightMode`.
fn height_modes(r: AltitudeReference) -> (&'static str, &'static str) {
    match r {
        AltitudeReference::Takeoff => ("relativeToStartPoint", "relativeToStartPoint"),
        AltitudeReference::Ellipsoid => ("WGS84", "relativeToStartPoint"),
        AltitudeReference::Ground => ("realTimeFollowSurface", "aboveGroundLevel"),
    }
}

/// One waypoint, in the units WPML writes.
struct Waypoint {
    longitude: f64,
    latitude: f64,
    /// In the frame's reference.
    height: f64,
    above_take_off: f64,
    ellipsoid: f64,
    /// Leg speed from here, m/s.
    speed: f64,
    /// Compass degrees in [-180, 180].
    heading: f64,
    /// Degrees, negative down.
    gimbal_pitch: f64,
    stop: bool,
}

fn waypoints(samples: &[Sample], frame: &GeoFrame) -> Vec<Waypoint> {
    let Some(first) = samples.first() else { return Vec::new() };
    let altimeter = frame.altimeter(first);
    let take_off = altimeter.take_off().altitude;
    let leg = |i: usize| -> Option<f64> {
        let (a, b) = (samples.get(i)?, samples.get(i + 1)?);
        let dt = b.t - a.t;
        let d = ((b.x - a.x).powi(2) + (b.y - a.y).powi(2) + (b.z - a.z).powi(2)).sqrt();
        (dt > 0.0).then(|| (d / dt).max(MIN_SPEED))
    };
    let mut speed = MIN_SPEED;
    samples
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let (g, height) = altimeter.place(s);
            speed = leg(i).unwrap_or(speed);
            let bearing = frame.origin.bearing_of_yaw(s.yaw).rem_euclid(360.0);
            Waypoint {
                longitude: g.longitude,
                latitude: g.latitude,
                height,
                above_take_off: g.altitude - take_off,
                ellipsoid: g.altitude,
                speed,
                heading: if bearing > 180.0 { bearing - 360.0 } else { bearing },
                gimbal_pitch: -s.pitch.to_degrees(),
                stop: (s.vx * s.vx + s.vy * s.vy + s.vz * s.vz).sqrt() < STOP_SPEED,
            }
        })
        .collect()
}

fn mission_config(out: &mut String, wps: &[Waypoint], options: &WpmlOptions, template: bool) {
    let top = wps.iter().map(|w| w.speed).fold(MIN_SPEED, f64::max);
    let security = wps.first().map_or(1.2, |w| w.above_take_off.clamp(1.2, 1500.0));
    out.push_str("    <wpml:missionConfig>\n");
    let _ = write!(
        out,
        "      <wpml:flyToWaylineMode>safely</wpml:flyToWaylineMode>\n\
         \x20     <wpml:finishAction>noAction</wpml:finishAction>\n\
         \x20     <wpml:exitOnRCLost>executeLostAction</wpml:exitOnRCLost>\n\
         \x20     <wpml:executeRCLostAction>hover</wpml:executeRCLostAction>\n\
         \x20     <wpml:takeOffSecurityHeight>{security}</wpml:takeOffSecurityHeight>\n"
    );
    if template {
        if let Some(w) = wps.first() {
            // The take-off point: the ground below the first waypoint.
            let _ = writeln!(
                out,
                "      <wpml:takeOffRefPoint>{},{},{}</wpml:takeOffRefPoint>",
                w.latitude,
                w.longitude,
                w.ellipsoid - w.above_take_off
            );
        }
    }
    let _ = write!(
        out,
        "      <wpml:globalTransitionalSpeed>{top}</wpml:globalTransitionalSpeed>\n\
         \x20     <wpml:droneInfo>\n\
         \x20       <wpml:droneEnumValue>{}</wpml:droneEnumValue>\n\
         \x20       <wpml:droneSubEnumValue>{}</wpml:droneSubEnumValue>\n\
         \x20     </wpml:droneInfo>\n\
         \x20     <wpml:payloadInfo>\n\
         \x20       <wpml:payloadEnumValue>{}</wpml:payloadEnumValue>\n\
         \x20       <wpml:payloadPositionIndex>{}</wpml:payloadPositionIndex>\n\
         \x20     </wpml:payloadInfo>\n\
         \x20   </wpml:missionConfig>\n",
        options.drone_enum, options.drone_sub_enum, options.payload_enum, options.payload_position
    );
}

/// The per-waypoint elements the template and the waylines share: speed,
/// heading, turn and the gimbal's action groups.
fn waypoint_body(out: &mut String, wps: &[Waypoint], i: usize, options: &WpmlOptions) {
    let w = &wps[i];
    let turn = if w.stop { "toPointAndStopWithContinuityCurvature" } else { "toPointAndPassWithContinuityCurvature" };
    let _ = write!(
        out,
        "        <wpml:waypointSpeed>{}</wpml:waypointSpeed>\n\
         \x20       <wpml:waypointHeadingParam>\n\
         \x20         <wpml:waypointHeadingMode>smoothTransition</wpml:waypointHeadingMode>\n\
         \x20         <wpml:waypointHeadingAngle>{}</wpml:waypointHeadingAngle>\n\
         \x20         <wpml:waypointPoiPoint>0.000000,0.000000,0.000000</wpml:waypointPoiPoint>\n\
         \x20         <wpml:waypointHeadingPathMode>followBadArc</wpml:waypointHeadingPathMode>\n\
         \x20       </wpml:waypointHeadingParam>\n\
         \x20       <wpml:waypointTurnParam>\n\
         \x20         <wpml:waypointTurnMode>{turn}</wpml:waypointTurnMode>\n\
         \x20         <wpml:waypointTurnDampingDist>0</wpml:waypointTurnDampingDist>\n\
         \x20       </wpml:waypointTurnParam>\n\
         \x20       <wpml:useStraightLine>0</wpml:useStraightLine>\n",
        w.speed, w.heading
    );
    let pos = options.payload_position.to_string();
    let pitch = w.gimbal_pitch.to_string();
    // Group ids are unique in the route: 2i on arrival, 2i + 1 on the leg.
    let rotate = [
        ("gimbalHeadingYawBase", "aircraft"),
        ("gimbalRotateMode", "absoluteAngle"),
        ("gimbalPitchRotateEnable", "1"),
        ("gimbalPitchRotateAngle", &pitch),
        ("gimbalRollRotateEnable", "0"),
        ("gimbalRollRotateAngle", "0"),
        ("gimbalYawRotateEnable", "0"),
        ("gimbalYawRotateAngle", "0"),
        ("gimbalRotateTimeEnable", "0"),
        ("gimbalRotateTime", "0"),
        ("payloadPositionIndex", &pos),
    ];
    action_group(out, 2 * i, (i, i), "reachPoint", "gimbalRotate", &rotate);
    if let Some(next) = wps.get(i + 1) {
        let next_pitch = next.gimbal_pitch.to_string();
        let evenly = [("gimbalPitchRotateAngle", next_pitch.as_str()), ("payloadPositionIndex", &pos)];
        action_group(out, 2 * i + 1, (i, i + 1), "betweenAdjacentPoints", "gimbalEvenlyRotate", &evenly);
    }
}

/// One `actionGroup` of a single action: its id, the waypoints it spans,
/// its trigger, the actuator function and that function's parameters
/// (`wpml:` element names and values).
fn action_group(
    out: &mut String,
    id: usize,
    (start, end): (usize, usize),
    trigger: &str,
    func: &str,
    params: &[(&str, &str)],
) {
    let _ = write!(
        out,
        "        <wpml:actionGroup>\n\
         \x20         <wpml:actionGroupId>{id}</wpml:actionGroupId>\n\
         \x20         <wpml:actionGroupStartIndex>{start}</wpml:actionGroupStartIndex>\n\
         \x20         <wpml:actionGroupEndIndex>{end}</wpml:actionGroupEndIndex>\n\
         \x20         <wpml:actionGroupMode>sequence</wpml:actionGroupMode>\n\
         \x20         <wpml:actionTrigger>\n\
         \x20           <wpml:actionTriggerType>{trigger}</wpml:actionTriggerType>\n\
         \x20         </wpml:actionTrigger>\n\
         \x20         <wpml:action>\n\
         \x20           <wpml:actionId>0</wpml:actionId>\n\
         \x20           <wpml:actionActuatorFunc>{func}</wpml:actionActuatorFunc>\n\
         \x20           <wpml:actionActuatorFuncParam>\n"
    );
    for (name, value) in params {
        let _ = writeln!(out, "              <wpml:{name}>{value}</wpml:{name}>");
    }
    out.push_str(
        "            </wpml:actionActuatorFuncParam>\n\
         \x20         </wpml:action>\n\
         \x20       </wpml:actionGroup>\n",
    );
}

/// A waypoint's `Placemark` up to its index: its point and index.
fn placemark_head(out: &mut String, w: &Waypoint, i: usize) {
    let _ = write!(
        out,
        "      <Placemark>\n\
         \x20       <Point>\n\
         \x20         <coordinates>{},{}</coordinates>\n\
         \x20       </Point>\n\
         \x20       <wpml:index>{i}</wpml:index>\n",
        w.longitude, w.latitude
    );
}

fn header(out: &mut String, name: &str) {
    out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(out, "<kml xmlns=\"http://www.opengis.net/kml/2.2\" xmlns:wpml=\"{WPML_NAMESPACE}\">");
    out.push_str("  <Document>\n");
    let _ = writeln!(out, "    <name>{}</name>", xml_escape(name));
}

/// The route's length (3-D, metres) and duration (seconds).
fn distance_and_duration(samples: &[Sample]) -> (f64, f64) {
    let d = samples
        .windows(2)
        .map(|p| ((p[1].x - p[0].x).powi(2) + (p[1].y - p[0].y).powi(2) + (p[1].z - p[0].z).powi(2)).sqrt())
        .sum();
    let t = match (samples.first(), samples.last()) {
        (Some(a), Some(b)) => b.t - a.t,
        _ => 0.0,
    };
    (d, t)
}

/// `wpmz/waylines.wpml`: the route the aircraft executes, a waypoint per
/// sample (see the module docs).
pub fn waylines(drone: &ExportDrone, frame: &GeoFrame, options: &WpmlOptions) -> String {
    let wps = waypoints(drone.samples, frame);
    let (distance, duration) = distance_and_duration(drone.samples);
    let top = wps.iter().map(|w| w.speed).fold(MIN_SPEED, f64::max);
    let mut out = String::new();
    header(&mut out, drone.name);
    mission_config(&mut out, &wps, options, false);
    let _ = write!(
        out,
        "    <Folder>\n\
         \x20     <wpml:templateId>0</wpml:templateId>\n\
         \x20     <wpml:executeHeightMode>{}</wpml:executeHeightMode>\n\
         \x20     <wpml:waylineId>0</wpml:waylineId>\n\
         \x20     <wpml:distance>{distance}</wpml:distance>\n\
         \x20     <wpml:duration>{duration}</wpml:duration>\n\
         \x20     <wpml:autoFlightSpeed>{top}</wpml:autoFlightSpeed>\n",
        height_modes(frame.altitude).0
    );
    for (i, w) in wps.iter().enumerate() {
        placemark_head(&mut out, w, i);
        let _ = writeln!(out, "        <wpml:executeHeight>{}</wpml:executeHeight>", w.height);
        waypoint_body(&mut out, &wps, i, options);
        out.push_str("      </Placemark>\n");
    }
    out.push_str("    </Folder>\n  </Document>\n</kml>\n");
    out
}

/// `wpmz/template.kml`: the same waypoints as a waypoint template
/// (`templateType` `waypoint`), every value set per point (no globals
/// used), for DJI Pilot 2 and FlightHub 2 to open and edit.
pub fn template(drone: &ExportDrone, frame: &GeoFrame, options: &WpmlOptions) -> String {
    let wps = waypoints(drone.samples, frame);
    let top = wps.iter().map(|w| w.speed).fold(MIN_SPEED, f64::max);
    let height = |w: &Waypoint| match frame.altitude {
        AltitudeReference::Ellipsoid => w.above_take_off,
        _ => w.height,
    };
    let mut out = String::new();
    header(&mut out, drone.name);
    out.push_str("    <wpml:author>vp4d</wpml:author>\n");
    mission_config(&mut out, &wps, options, true);
    let _ = write!(
        out,
        "    <Folder>\n\
         \x20     <wpml:templateType>waypoint</wpml:templateType>\n\
         \x20     <wpml:templateId>0</wpml:templateId>\n\
         \x20     <wpml:waylineCoordinateSysParam>\n\
         \x20       <wpml:coordinateMode>WGS84</wpml:coordinateMode>\n\
         \x20       <wpml:heightMode>{}</wpml:heightMode>\n\
         \x20     </wpml:waylineCoordinateSysParam>\n\
         \x20     <wpml:autoFlightSpeed>{top}</wpml:autoFlightSpeed>\n\
         \x20     <wpml:globalHeight>{}</wpml:globalHeight>\n\
         \x20     <wpml:caliFlightEnable>0</wpml:caliFlightEnable>\n\
         \x20     <wpml:gimbalPitchMode>usePointSetting</wpml:gimbalPitchMode>\n\
         \x20     <wpml:globalWaypointHeadingParam>\n\
         \x20       <wpml:waypointHeadingMode>smoothTransition</wpml:waypointHeadingMode>\n\
         \x20       <wpml:waypointHeadingPathMode>followBadArc</wpml:waypointHeadingPathMode>\n\
         \x20     </wpml:globalWaypointHeadingParam>\n\
         \x20     <wpml:globalWaypointTurnMode>toPointAndPassWithContinuityCurvature</wpml:globalWaypointTurnMode>\n\
         \x20     <wpml:globalUseStraightLine>0</wpml:globalUseStraightLine>\n",
        height_modes(frame.altitude).1,
        wps.first().map_or(0.0, height)
    );
    for (i, w) in wps.iter().enumerate() {
        placemark_head(&mut out, w, i);
        let _ = write!(
            out,
            "        <wpml:ellipsoidHeight>{}</wpml:ellipsoidHeight>\n\
             \x20       <wpml:height>{}</wpml:height>\n\
             \x20       <wpml:useGlobalHeight>0</wpml:useGlobalHeight>\n\
             \x20       <wpml:useGlobalSpeed>0</wpml:useGlobalSpeed>\n\
             \x20       <wpml:useGlobalHeadingParam>0</wpml:useGlobalHeadingParam>\n\
             \x20       <wpml:useGlobalTurnParam>0</wpml:useGlobalTurnParam>\n\
             \x20       <wpml:gimbalPitchAngle>{}</wpml:gimbalPitchAngle>\n",
            w.ellipsoid,
            height(w),
            w.gimbal_pitch
        );
        waypoint_body(&mut out, &wps, i, options);
        out.push_str("      </Placemark>\n");
    }
    out.push_str("    </Folder>\n  </Document>\n</kml>\n");
    out
}

/// The `.kmz`: [`template`] and [`waylines`] in a ZIP archive at
/// [`TEMPLATE_PATH`] and [`WAYLINES_PATH`]. `None` past the 4 GiB a ZIP
/// without its 64-bit extension holds (some 800,000 waypoints).
pub fn kmz(drone: &ExportDrone, frame: &GeoFrame, options: &WpmlOptions) -> Option<Vec<u8>> {
    let t = template(drone, frame, options);
    let w = waylines(drone, frame, options);
    zip::stored(&[(TEMPLATE_PATH, t.as_bytes()), (WAYLINES_PATH, w.as_bytes())])
}
