//! The sample writers of `vp4d::export::samples` on synthetic trajectories (a
//! drone circling with an unwrapped yaw, one on a line whose speed and
//! gimbal pitch change in steps), read back with independent parsers (the
//! csv crate, serde_json, roxmltree) and converted back to the local frame
//! with `GeoOrigin::to_local`, at several latitudes and headings.

use std::f64::consts::PI;

use glam::DVec3;
use serde_json::Value;
use vp4d::export::altitude::{AltitudeReference, GeoFrame};
use vp4d::export::samples::{self, CSV_HEADER, ExportDrone, GEO_COLUMNS, JSON_SCHEMA, QgcFirmware, QgcOptions};
use vp4d::flight::smooth::Sample;
use vp4d::world::{GeoOrigin, Geodetic};

const KML_NS: &str = "http://www.opengis.net/kml/2.2";

/// A drone flying a 40 m circle around (10, -5) at 12 m, 2.5 laps: its yaw
/// (the tangent) runs past 2 pi unwrapped, its pitch wanders.
fn circle() -> Vec<Sample> {
    let (r, w) = (40.0, 0.2);
    (0..80)
        .map(|k| {
            let t = k as f64 * 0.5;
            let a = w * t;
            Sample {
                t,
                x: 10.0 + r * a.cos(),
                y: -5.0 + r * a.sin(),
                z: 12.0 + 0.5 * (0.3 * t).sin(),
                yaw: a + PI / 2.0,
                pitch: 0.4 + 0.1 * (0.2 * t).cos(),
                vx: -r * w * a.sin(),
                vy: r * w * a.cos(),
                vz: 0.15 * (0.3 * t).cos(),
                ax: -r * w * w * a.cos(),
                ay: -r * w * w * a.sin(),
                az: 0.0,
                yaw_rate: w,
            }
        })
        .collect()
}

/// A drone flying north-east along a 1.4 km line at 20 m: its speed is 2
/// m/s, then 2.05 (under the default speed step), then 3; its pitch holds
/// at 0.3 rad, then 0.6 for the last third.
fn line() -> Vec<Sample> {
    let dir = DVec3::new(1.0, 1.0, 0.0).normalize();
    let mut p = DVec3::new(-3.0, 4.0, 20.0);
    let mut out = Vec::new();
    for k in 0..60 {
        let speed = if k < 20 {
            2.0
        } else if k < 40 {
            2.05
        } else {
            3.0
        };
        let v = dir * speed;
        out.push(Sample {
            t: k as f64 * 10.0,
            x: p.x,
            y: p.y,
            z: p.z,
            yaw: PI / 4.0,
            pitch: if k < 40 { 0.3 } else { 0.6 },
            vx: v.x,
            vy: v.y,
            vz: 0.0,
            ..Sample::default()
        });
        p += v * 10.0;
    }
    out
}

fn origins() -> [GeoOrigin; 4] {
    [
        GeoOrigin { latitude: 46.017, longitude: 7.75, altitude: 1673.0, heading: 0.0 },
        GeoOrigin { latitude: -33.8568, longitude: 151.2153, altitude: 21.0, heading: 123.0 },
        GeoOrigin { latitude: 60.17, longitude: 24.94, altitude: 0.0, heading: 271.5 },
        GeoOrigin { latitude: 0.0, longitude: -179.999, altitude: -12.0, heading: -90.0 },
    ]
}

fn drones<'a>(circle: &'a [Sample], line: &'a [Sample]) -> [ExportDrone<'a>; 2] {
    [ExportDrone { drone: 0, name: "circler", samples: circle }, ExportDrone { drone: 1, name: "liner", samples: line }]
}

fn local(s: &Sample) -> DVec3 {
    DVec3::new(s.x, s.y, s.z)
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn csv_header_is_the_contract_and_every_value_reads_back_exactly() {
    let (c, l) = (circle(), line());
    let text = samples::csv(&drones(&c, &l), None);
    assert_eq!(text.lines().next(), Some("drone,t,x,y,z,yaw,pitch,vx,vy,vz"));
    assert_eq!(CSV_HEADER, "drone,t,x,y,z,yaw,pitch,vx,vy,vz");
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(header.join(","), CSV_HEADER);
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), c.len() + l.len());
    let expected = c.iter().map(|s| (0, s)).chain(l.iter().map(|s| (1, s)));
    for (row, (drone, s)) in rows.iter().zip(expected) {
        assert_eq!(row.len(), 10);
        assert_eq!(row[0].parse::<usize>().unwrap(), drone);
        let values: Vec<f64> = row.iter().skip(1).map(|v| v.parse().unwrap()).collect();
        // Display writes the shortest text of the same double: exact.
        assert_eq!(values, [s.t, s.x, s.y, s.z, s.yaw, s.pitch, s.vx, s.vy, s.vz]);
    }
    // The unwrapped yaw is written as it is, past 2 pi.
    assert!(c.last().unwrap().yaw > 2.0 * PI);
    assert!(text.lines().skip(1).all(|l| !l.contains('e')), "no exponent notation");
}

#[test]
fn csv_with_geo_appends_latitude_longitude_altitude_heading() {
    let (c, l) = (circle(), line());
    for geo in origins() {
        let text = samples::csv(&drones(&c, &l), Some(&GeoFrame::new(&geo, AltitudeReference::Ellipsoid)));
        assert_eq!(text.lines().next().unwrap(), format!("{CSV_HEADER},latitude,longitude,altitude,heading"));
        let mut reader = csv::Reader::from_reader(text.as_bytes());
        let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
        for (row, s) in rows.iter().zip(c.iter().chain(&l)) {
            assert_eq!(row.len(), 14);
            let v: Vec<f64> = row.iter().skip(10).map(|v| v.parse().unwrap()).collect();
            let g = Geodetic { latitude: v[0], longitude: v[1], altitude: v[2] };
            let back = geo.to_local(&g);
            assert!((back - local(s)).length() < 1e-6, "{geo:?}: {back} != {}", local(s));
            assert_eq!(v[3], geo.bearing_of_yaw(s.yaw));
            assert!((0.0..360.0).contains(&v[3]));
        }
    }
}

#[test]
fn json_has_the_schema_columns_geo_and_samples() {
    let (c, l) = (circle(), line());
    let plain = samples::json(&drones(&c, &l), None);
    assert_eq!(plain["schema"], JSON_SCHEMA);
    assert_eq!(plain["schema"], "vp4d-samples/1");
    let columns: Vec<&str> = plain["columns"].as_array().unwrap().iter().map(|c| c.as_str().unwrap()).collect();
    assert_eq!(columns, ["t", "x", "y", "z", "yaw", "pitch", "vx", "vy", "vz"]);
    assert!(plain.get("geo").is_none());
    let list = plain["drones"].as_array().unwrap();
    assert_eq!(list.len(), 2);
    for (d, (name, samples)) in list.iter().zip([("circler", &c), ("liner", &l)]) {
        assert_eq!(d["name"], name);
        let rows = d["samples"].as_array().unwrap();
        assert_eq!(rows.len(), samples.len());
        for (r, s) in rows.iter().zip(samples.iter()) {
            let r: Vec<f64> = r.as_array().unwrap().iter().map(num).collect();
            assert_eq!(r, [s.t, s.x, s.y, s.z, s.yaw, s.pitch, s.vx, s.vy, s.vz]);
        }
    }
    assert_eq!(list[0]["drone"], 0);
    assert_eq!(list[1]["drone"], 1);

    let geo = origins()[1];
    let mut with_geo = samples::json(&drones(&c, &l), Some(&GeoFrame::new(&geo, AltitudeReference::Ellipsoid)));
    let columns: Vec<&str> = with_geo["columns"].as_array().unwrap().iter().map(|c| c.as_str().unwrap()).collect();
    assert_eq!(columns[9..], GEO_COLUMNS);
    assert_eq!(num(&with_geo["geo"]["latitude"]), geo.latitude);
    assert_eq!(num(&with_geo["geo"]["longitude"]), geo.longitude);
    assert_eq!(num(&with_geo["geo"]["altitude"]), geo.altitude);
    assert_eq!(num(&with_geo["geo"]["heading"]), geo.heading);
    for (r, s) in with_geo["drones"][1]["samples"].as_array().unwrap().iter().zip(&l) {
        let r: Vec<f64> = r.as_array().unwrap().iter().map(num).collect();
        assert_eq!(r.len(), 13);
        let back = geo.to_local(&Geodetic { latitude: r[9], longitude: r[10], altitude: r[11] });
        assert!((back - local(s)).length() < 1e-6);
        assert_eq!(r[12], geo.bearing_of_yaw(s.yaw));
    }
    // An object, so the CLI can add its smoothing settings.
    with_geo.as_object_mut().unwrap().insert("smoothing".into(), serde_json::json!({}));
    // Through text and back, every double survives.
    let text = serde_json::to_string(&with_geo).unwrap();
    assert_eq!(serde_json::from_str::<Value>(&text).unwrap(), with_geo);
}

/// Walks a plan's items; checks what every item must have and returns them.
fn plan_items(plan: &Value) -> &Vec<Value> {
    let items = plan["mission"]["items"].as_array().unwrap();
    for (k, item) in items.iter().enumerate() {
        assert_eq!(item["type"], "SimpleItem");
        assert_eq!(item["autoContinue"], true);
        assert_eq!(item["doJumpId"].as_u64(), Some(k as u64 + 1), "doJumpIds run 1..n");
        assert_eq!(item["params"].as_array().map(Vec::len), Some(7));
    }
    items
}

#[test]
fn qgc_plan_has_the_format_and_waypoints_land_on_the_samples() {
    let (c, l) = (circle(), line());
    for geo in origins() {
        for (d, options) in drones(&c, &l).iter().zip([
            QgcOptions::default(),
            QgcOptions { acceptance_radius: 1.5, speed_step: 0.5, firmware: QgcFirmware::ArduPilot },
        ]) {
            let text = samples::qgc_plan(d, &GeoFrame::new(&geo, AltitudeReference::Takeoff), &options);
            let plan: Value = serde_json::from_str(&text).unwrap();
            assert_eq!(plan["fileType"], "Plan");
            assert_eq!(plan["version"], 1);
            assert_eq!(plan["groundStation"], "QGroundControl");
            assert_eq!(plan["geoFence"], serde_json::json!({"circles": [], "polygons": [], "version": 2}));
            assert_eq!(plan["rallyPoints"], serde_json::json!({"points": [], "version": 2}));
            let m = &plan["mission"];
            assert_eq!(m["version"], 2);
            assert_eq!(m["vehicleType"], 2);
            assert_eq!(m["firmwareType"], if options.firmware == QgcFirmware::Px4 { 12 } else { 3 });
            assert!(num(&m["cruiseSpeed"]) > 0.0 && num(&m["hoverSpeed"]) > 0.0);
            // Home: the ground below the first sample.
            let home: Vec<f64> = m["plannedHomePosition"].as_array().unwrap().iter().map(num).collect();
            let first = d.samples[0];
            let home_local = geo.to_local(&Geodetic { latitude: home[0], longitude: home[1], altitude: home[2] });
            assert!((home_local - DVec3::new(first.x, first.y, 0.0)).length() < 1e-6, "{home_local}");

            let items = plan_items(&plan);
            assert_eq!(items[0]["command"], 22, "takeoff first");
            let to_local = |item: &Value| {
                let p: Vec<f64> = item["params"].as_array().unwrap().iter().map(num).collect();
                assert_eq!(item["frame"], 3);
                assert_eq!(item["AltitudeMode"], 1);
                assert!(item["AMSLAltAboveTerrain"].is_null());
                assert_eq!(num(&item["Altitude"]), p[6]);
                geo.to_local(&Geodetic { latitude: p[4], longitude: p[5], altitude: home[2] + p[6] })
            };
            assert!((to_local(&items[0]) - local(&first)).length() < 1e-3);

            let (mut pitch, mut speed) = (None, None);
            let mut samples = d.samples.iter();
            let (mut mounts, mut speeds) = (0, 0);
            for item in &items[1..] {
                let p: Vec<f64> = item["params"].as_array().unwrap().iter().map(num).collect();
                match item["command"].as_u64().unwrap() {
                    205 => {
                        assert_eq!(item["frame"], 2);
                        assert_eq!(p[1..], [0.0, 0.0, 0.0, 0.0, 0.0, 2.0], "MAV_MOUNT_MODE_MAVLINK_TARGETING");
                        pitch = Some(p[0]);
                        mounts += 1;
                    }
                    178 => {
                        assert_eq!(item["frame"], 2);
                        assert_eq!((p[0], p[2]), (1.0, -1.0), "ground speed, throttle unchanged");
                        assert!(p[1] >= 0.1);
                        speed = Some(p[1]);
                        speeds += 1;
                    }
                    16 => {
                        let i = d.samples.len() - samples.len();
                        let s = samples.next().expect("one waypoint per sample");
                        let back = to_local(item);
                        assert!((back - local(s)).length() < 1e-3, "{geo:?}: {back} != {}", local(s));
                        assert_eq!(p[0], 0.0);
                        assert_eq!(p[1], options.acceptance_radius);
                        assert_eq!(p[2], 0.0);
                        assert_eq!(p[3], geo.bearing_of_yaw(s.yaw));
                        let mount = pitch.expect("a mount command before the first waypoint");
                        assert!((mount + s.pitch.to_degrees()).abs() < 1e-5, "mount {mount} for pitch {}", s.pitch);
                        // The leg's chord over its time (the first waypoint: the next leg's).
                        let (a, b) = if i == 0 { (&d.samples[0], &d.samples[1]) } else { (&d.samples[i - 1], s) };
                        let v = ((b.x - a.x).hypot(b.y - a.y) / (b.t - a.t)).max(0.1);
                        let set = speed.expect("a speed command before the first waypoint");
                        assert!((set - v).abs() <= options.speed_step + 1e-12, "speed {set} for {v}");
                    }
                    other => panic!("unexpected command {other}"),
                }
            }
            assert!(samples.next().is_none(), "every sample has its waypoint");
            if d.drone == 1 {
                // Two pitches; the speed is written at the start and once
                // more (2 -> 2.05 is within either step, 2 -> 3 is not).
                assert_eq!(mounts, 2);
                assert_eq!(speeds, 2);
            } else {
                assert_eq!(speeds, 1, "constant speed on the circle");
                assert!(mounts > 10, "the pitch changes all along");
            }
        }
    }
}

#[test]
fn qgc_altitudes_above_home_are_z_up_to_the_earths_curvature() {
    let l = line();
    let geo = origins()[0];
    let d = ExportDrone { drone: 1, name: "liner", samples: &l };
    let plan: Value = serde_json::from_str(&samples::qgc_plan(
        &d,
        &GeoFrame::new(&geo, AltitudeReference::Takeoff),
        &QgcOptions::default(),
    ))
    .unwrap();
    let waypoints: Vec<f64> =
        plan_items(&plan).iter().filter(|i| i["command"] == 16).map(|i| num(&i["params"][6])).collect();
    let first = DVec3::new(l[0].x, l[0].y, 0.0);
    for (alt, s) in waypoints.iter().zip(&l) {
        let dist = (DVec3::new(s.x, s.y, 0.0) - first).length();
        let curvature = dist * dist / (2.0 * 6_371_000.0);
        assert!((alt - s.z - curvature).abs() < 0.002 + curvature * 0.01, "{dist} m out: {alt} vs z {}", s.z);
    }
    assert!((waypoints[0] - l[0].z).abs() < 1e-6);
    assert!(waypoints.last().unwrap() - l.last().unwrap().z > 0.1, "1.4 km out the curvature shows");
}

#[test]
fn qgc_plan_of_no_samples_has_no_items() {
    let geo = origins()[0];
    let plan: Value = serde_json::from_str(&samples::qgc_plan(
        &ExportDrone { drone: 0, name: "idle", samples: &[] },
        &GeoFrame::new(&geo, AltitudeReference::Takeoff),
        &QgcOptions::default(),
    ))
    .unwrap();
    assert_eq!(plan["mission"]["items"], serde_json::json!([]));
}

fn kml_child<'a, 'i>(node: roxmltree::Node<'a, 'i>, name: &str) -> roxmltree::Node<'a, 'i> {
    node.children()
        .find(|c| c.has_tag_name((KML_NS, name)))
        .unwrap_or_else(|| panic!("<{}> has no <{name}>", node.tag_name().name()))
}

#[test]
fn kml_parses_and_its_coordinates_land_on_the_samples() {
    let (c, l) = (circle(), line());
    for geo in origins() {
        let text =
            samples::kml(&drones(&c, &l), &GeoFrame::new(&geo, AltitudeReference::Ellipsoid), "shoot 1").unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap();
        let root = doc.root_element();
        assert!(root.has_tag_name((KML_NS, "kml")), "the KML 2.2 namespace");
        let document = kml_child(root, "Document");
        assert_eq!(kml_child(document, "name").text(), Some("shoot 1"));
        let styles: Vec<_> = document.children().filter(|n| n.has_tag_name((KML_NS, "Style"))).collect();
        assert_eq!(styles.len(), 2);
        let colour = |s: roxmltree::Node| kml_child(kml_child(s, "LineStyle"), "color").text().unwrap().to_string();
        assert_ne!(colour(styles[0]), colour(styles[1]), "distinct colours");
        for s in &styles {
            let c = colour(*s);
            assert!(c.len() == 8 && c.chars().all(|ch| ch.is_ascii_hexdigit()), "aabbggrr: {c}");
        }
        let placemarks: Vec<_> = document.children().filter(|n| n.has_tag_name((KML_NS, "Placemark"))).collect();
        assert_eq!(placemarks.len(), 2, "one per drone");
        for (p, (name, samples)) in placemarks.iter().zip([("circler", &c), ("liner", &l)]) {
            assert_eq!(kml_child(*p, "name").text(), Some(name));
            let style = kml_child(*p, "styleUrl").text().unwrap().trim_start_matches('#').to_string();
            assert!(styles.iter().any(|s| s.attribute("id") == Some(style.as_str())), "{style}");
            let line = kml_child(*p, "LineString");
            assert_eq!(kml_child(line, "altitudeMode").text(), Some("absolute"));
            let coords: Vec<&str> = kml_child(line, "coordinates").text().unwrap().split_whitespace().collect();
            assert_eq!(coords.len(), samples.len());
            for (t, s) in coords.iter().zip(samples.iter()) {
                let v: Vec<f64> = t.split(',').map(|x| x.parse().unwrap()).collect();
                assert_eq!(v.len(), 3, "lon,lat,alt");
                let back = geo.to_local(&Geodetic { latitude: v[1], longitude: v[0], altitude: v[2] });
                assert!((back - local(s)).length() < 1e-3, "{geo:?}: {back} != {}", local(s));
            }
        }
    }
}

#[test]
fn names_are_escaped() {
    let (c, l) = (circle(), line());
    let name = "cam <1> & \"B\" 'roll'";
    let d = [ExportDrone { drone: 0, name, samples: &c }, ExportDrone { drone: 1, name: "a\u{1}b", samples: &l[..1] }];
    let text = samples::kml(&d, &GeoFrame::new(&origins()[0], AltitudeReference::Ellipsoid), "<&>").unwrap();
    assert!(!text.contains("<1>") && !text.contains("<&>"), "raw markup in the output");
    let doc = roxmltree::Document::parse(&text).unwrap();
    let names: Vec<&str> =
        doc.descendants().filter(|n| n.has_tag_name((KML_NS, "name"))).filter_map(|n| n.text()).collect();
    assert_eq!(names, ["<&>", name, "a\u{FFFD}b"]);
    // One sample still makes a line (its point twice); no samples, a bare Placemark.
    let coords = doc.descendants().filter(|n| n.has_tag_name((KML_NS, "coordinates"))).nth(1).unwrap();
    assert_eq!(coords.text().unwrap().split_whitespace().count(), 2);
    let empty = samples::kml(
        &[ExportDrone { drone: 0, name: "idle", samples: &[] }],
        &GeoFrame::new(&origins()[0], AltitudeReference::Ellipsoid),
        "x",
    )
    .unwrap();
    let doc = roxmltree::Document::parse(&empty).unwrap();
    assert_eq!(doc.descendants().filter(|n| n.has_tag_name((KML_NS, "Placemark"))).count(), 1);
    // JSON and the plan carry names as JSON strings.
    let j = samples::json(&d, None);
    assert_eq!(j["drones"][0]["name"], name);
}

#[test]
fn qgc_plan_holds_hovers_and_keeps_the_leg_timing() {
    // East 10 m in 5 s, hover 3 s, turn on the spot for 1 s, then north 10 m in 2 s.
    let at = |t: f64, x: f64, y: f64, yaw: f64| Sample { t, x, y, z: 10.0, yaw, pitch: 0.2, ..Sample::default() };
    let samples = vec![
        at(0.0, 0.0, 0.0, 0.0),
        at(5.0, 10.0, 0.0, 0.0),
        at(6.0, 10.0, 0.0, 0.0),
        at(8.0, 10.0, 0.0, 0.0),
        at(9.0, 10.0, 0.0, PI / 2.0),
        at(11.0, 10.0, 10.0, PI / 2.0),
    ];
    let geo = GeoOrigin { latitude: 47.0, longitude: 8.0, altitude: 400.0, heading: 0.0 };
    let plan: Value = serde_json::from_str(&samples::qgc_plan(
        &ExportDrone { drone: 0, name: "d", samples: &samples },
        &GeoFrame::new(&geo, AltitudeReference::Takeoff),
        &QgcOptions::default(),
    ))
    .unwrap();
    let items = plan["mission"]["items"].as_array().unwrap();
    let waypoints: Vec<Vec<f64>> = items
        .iter()
        .filter(|i| i["command"] == 16)
        .map(|i| i["params"].as_array().unwrap().iter().map(num).collect())
        .collect();
    // Start, the hover (3 s held), the turn on the spot (1 s), the end.
    assert_eq!(waypoints.len(), 4, "{waypoints:?}");
    assert_eq!(waypoints[1][0], 3.0);
    assert_eq!(waypoints[2][0], 1.0);
    assert!((waypoints[2][3] - 0.0).abs() < 1e-9, "facing north after the turn: {}", waypoints[2][3]);
    let speeds: Vec<f64> = items.iter().filter(|i| i["command"] == 178).map(|i| num(&i["params"][1])).collect();
    // 10 m in 5 s, then 10 m in 2 s: the legs' own speeds, not the samples' (0 at the stops).
    assert_eq!(speeds, vec![2.0, 5.0]);
}
