//! `vp4d export --format wpml` (DJI WPML `.kmz`) and `--altitude
//! takeoff|ellipsoid|ground` in every format that carries altitudes.
//!
//! The archive is opened by Python's `zipfile` where a Python 3 runs (it
//! checks every entry's CRC), else by a reader written here for stored
//! entries; the XML by roxmltree, namespaces and all. Positions go back to
//! the local frame with `GeoOrigin::to_local`, and the ground under each
//! sample is looked up in the scenario's height map by index arithmetic of
//! this file's own.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use glam::DVec3;
use vp4d::flight::smooth::{self, Sample, SmoothSettings};
use vp4d::world::{GeoOrigin, Geodetic};

const KML_NS: &str = "http://www.opengis.net/kml/2.2";
const WPML_NS: &str = "http://www.dji.com/wpmz/1.0.2";
const GEO: &str = "47.3769,8.5417,408.0,30";
const ORIGIN: GeoOrigin = GeoOrigin { latitude: 47.3769, longitude: 8.5417, altitude: 408.0, heading: 30.0 };

fn vp4d(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vp4d")).args(args).env("VP4D_GPU", "off").output().expect("run vp4d")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios").join(name)
}

/// A scenario planned by the program, and the API's smoothing of the plan.
struct Planned {
    _dir: tempfile::TempDir,
    dir: PathBuf,
    file: String,
    plan: String,
    world: vp4d::world::World,
    smoothed: smooth::Smoothed,
}

/// split.yaml: four drones among buildings.
fn split() -> Planned {
    planned(tempfile::tempdir().unwrap(), scenario("split.yaml"))
}

/// tiny.json on sloping ground (every cell raised by 0.1 m per column and
/// 0.05 m per row), so that a drone is always over ground that is not its
/// take-off point's.
fn sloped() -> Planned {
    let dir = tempfile::tempdir().unwrap();
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(scenario("tiny.json")).unwrap()).unwrap();
    for (i, row) in v["height_map"]["heights"].as_array_mut().unwrap().iter_mut().enumerate() {
        for (j, h) in row.as_array_mut().unwrap().iter_mut().enumerate() {
            *h = (h.as_f64().unwrap() + 0.05 * i as f64 + 0.1 * j as f64).into();
        }
    }
    let file = dir.path().join("sloped.json");
    std::fs::write(&file, v.to_string()).unwrap();
    planned(dir, file)
}

fn planned(dir: tempfile::TempDir, file: PathBuf) -> Planned {
    let plan = dir.path().join("plan.json");
    let o = vp4d(&["plan", file.to_str().unwrap(), "--render-scale", "0.05", "--json", plan.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let s = vp4d::Scenario::load(&file).unwrap();
    let list = vp4d::export::plan_json::parse_trajectories(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    let trs = vp4d::export::plan_json::trajectories_from_json(&s.world, &list, None).unwrap();
    let smoothed = smooth::smooth(&s.world, &trs, &SmoothSettings::default()).unwrap();
    Planned {
        dir: dir.path().to_path_buf(),
        _dir: dir,
        file: file.to_str().unwrap().to_string(),
        plan: plan.to_str().unwrap().to_string(),
        world: s.world,
        smoothed,
    }
}

impl Planned {
    fn out(&self, name: &str) -> String {
        self.dir.join(name).to_str().unwrap().to_string()
    }

    /// `vp4d export SCENARIO --plan P --geo G ARGS...`.
    fn export(&self, args: &[&str]) -> Output {
        let mut all = vec!["export", &self.file, "--plan", &self.plan, "--geo", GEO, "--no-score"];
        all.extend(args);
        vp4d(&all)
    }

    /// The height of the height map under `(x, y)`, 0 off the map, from
    /// the map's cells by this test's own arithmetic.
    fn ground(&self, x: f64, y: f64) -> f64 {
        let m = self.world.map();
        let (fi, fj) = ((x - m.origin().x) / m.cell_size(), (y - m.origin().y) / m.cell_size());
        if fi < 0.0 || fj < 0.0 || fi >= m.nx() as f64 || fj >= m.ny() as f64 {
            return 0.0;
        }
        m.heights()[fi as usize * m.ny() + fj as usize]
    }

    /// The altitude of `s` (of a drone whose first sample is `first`) in
    /// each reference: take-off, ellipsoid, ground.
    fn altitudes(&self, first: &Sample, s: &Sample) -> [f64; 3] {
        let at = |z: f64| ORIGIN.to_geodetic(DVec3::new(s.x, s.y, z)).altitude;
        let ell = at(s.z);
        let home = ORIGIN.to_geodetic(DVec3::new(first.x, first.y, 0.0)).altitude;
        [ell - home, ell, ell - at(self.ground(s.x, s.y))]
    }
}

/// The entries of a ZIP archive: by Python's `zipfile` (CRCs checked) when
/// a Python 3 runs here, else by reading the stored entries directly.
fn unzip(path: &str) -> Vec<(String, String)> {
    let script = "import json, sys, zipfile\n\
                  z = zipfile.ZipFile(sys.argv[1])\n\
                  assert z.testzip() is None, 'a CRC differs'\n\
                  print(json.dumps([[i.filename, i.compress_type, z.read(i).decode('utf-8')] for i in z.infolist()]))\n";
    if let Ok(o) = Command::new("python3").args(["-c", script, path]).output() {
        assert!(o.status.success(), "zipfile: {}", text(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        return v
            .as_array()
            .unwrap()
            .iter()
            .map(|e| {
                assert_eq!(e[1], 0, "stored");
                (e[0].as_str().unwrap().to_string(), e[2].as_str().unwrap().to_string())
            })
            .collect();
    }
    eprintln!("skipped the zipfile check: no python3 here; reading the stored entries directly");
    let bytes = std::fs::read(path).unwrap();
    let (mut at, mut out) = (0, Vec::new());
    let u16_at = |i: usize| u16::from_le_bytes([bytes[i], bytes[i + 1]]) as usize;
    while bytes[at..].starts_with(&[0x50, 0x4b, 3, 4]) {
        let size = u32::from_le_bytes(bytes[at + 18..at + 22].try_into().unwrap()) as usize;
        let (name_len, extra) = (u16_at(at + 26), u16_at(at + 28));
        let name = String::from_utf8(bytes[at + 30..at + 30 + name_len].to_vec()).unwrap();
        let data = at + 30 + name_len + extra;
        out.push((name, String::from_utf8(bytes[data..data + size].to_vec()).unwrap()));
        at = data + size;
    }
    out
}

fn wpml<'a>(node: roxmltree::Node<'a, 'a>, name: &str) -> Option<roxmltree::Node<'a, 'a>> {
    node.children().find(|c| c.has_tag_name((WPML_NS, name)))
}

fn wpml_num(node: roxmltree::Node, name: &str) -> f64 {
    let n = wpml(node, name).unwrap_or_else(|| panic!("no wpml:{name}"));
    n.text().unwrap().trim().parse().unwrap()
}

fn lon_lat(placemark: roxmltree::Node) -> (f64, f64) {
    let c = placemark.descendants().find(|n| n.has_tag_name((KML_NS, "coordinates"))).unwrap();
    let v: Vec<f64> = c.text().unwrap().trim().split(',').map(|x| x.parse().unwrap()).collect();
    (v[0], v[1])
}

#[test]
fn wpml_missions_put_every_step_pose_with_heading_speed_and_gimbal_pitch_in_a_kmz_per_drone() {
    let p = split();
    let o = p.export(&["--format", "wpml", "--out", &p.out("shot.kmz")]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let drones = p.smoothed.trajectories.len();
    assert!(drones >= 2, "split has several drones");
    for (k, tr) in p.smoothed.trajectories.iter().enumerate() {
        let entries = unzip(&p.out(&format!("shot-d{k}.kmz")));
        let names: Vec<&str> = entries.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["wpmz/template.kml", "wpmz/waylines.wpml"]);
        let knots = tr.knot_samples();
        let first = knots[0];
        for (name, xml) in &entries {
            let doc = roxmltree::Document::parse(xml).unwrap_or_else(|e| panic!("{name}: {e}"));
            let root = doc.root_element();
            assert!(root.has_tag_name((KML_NS, "kml")), "{name}");
            let document = root.children().find(|n| n.has_tag_name((KML_NS, "Document"))).unwrap();
            let config = wpml(document, "missionConfig").expect("missionConfig");
            assert_eq!(wpml(config, "finishAction").unwrap().text(), Some("noAction"));
            let info = wpml(config, "droneInfo").unwrap();
            assert_eq!(wpml_num(info, "droneEnumValue"), 77.0, "Mavic 3 Enterprise");
            let security = wpml_num(config, "takeOffSecurityHeight");
            assert!((1.2..=1500.0).contains(&security));
            let folder = document.children().find(|n| n.has_tag_name((KML_NS, "Folder"))).unwrap();
            let waylines = name.ends_with(".wpml");
            if waylines {
                assert_eq!(wpml(folder, "executeHeightMode").unwrap().text(), Some("relativeToStartPoint"));
                let duration = wpml_num(folder, "duration");
                assert!((duration - (knots.last().unwrap().t - first.t)).abs() < 1e-9);
            } else {
                assert_eq!(wpml(folder, "templateType").unwrap().text(), Some("waypoint"));
                let sys = wpml(folder, "waylineCoordinateSysParam").unwrap();
                assert_eq!(wpml(sys, "heightMode").unwrap().text(), Some("relativeToStartPoint"));
            }
            let marks: Vec<_> = folder.children().filter(|n| n.has_tag_name((KML_NS, "Placemark"))).collect();
            assert_eq!(marks.len(), knots.len(), "{name}: a waypoint per step pose");
            let mut group_ids = Vec::new();
            for (i, (m, s)) in marks.iter().zip(&knots).enumerate() {
                assert_eq!(wpml_num(*m, "index"), i as f64);
                let height = if waylines { wpml_num(*m, "executeHeight") } else { wpml_num(*m, "height") };
                let [take_off, ellipsoid, _] = p.altitudes(&first, s);
                assert!((height - take_off).abs() < 1e-9, "{name} {i}: height {height} vs {take_off}");
                if !waylines {
                    assert!((wpml_num(*m, "ellipsoidHeight") - ellipsoid).abs() < 1e-9);
                    assert!((wpml_num(*m, "gimbalPitchAngle") + s.pitch.to_degrees()).abs() < 1e-9);
                }
                // The point is the pose, within a millimetre.
                let (lon, lat) = lon_lat(*m);
                let home = ORIGIN.to_geodetic(DVec3::new(first.x, first.y, 0.0));
                let local =
                    ORIGIN.to_local(&Geodetic { latitude: lat, longitude: lon, altitude: home.altitude + height });
                assert!(local.distance(DVec3::new(s.x, s.y, s.z)) < 1e-3, "{name} {i}: {local} vs {s:?}");
                // The leg's speed: its 3-D chord over its time.
                let speed = wpml_num(*m, "waypointSpeed");
                if let Some(n) = knots.get(i + 1) {
                    let chord = DVec3::new(n.x - s.x, n.y - s.y, n.z - s.z).length() / (n.t - s.t);
                    assert!((speed - chord.max(0.1)).abs() < 1e-9, "{name} {i}: {speed} vs {chord}");
                }
                // The compass heading in [-180, 180].
                let heading = wpml(*m, "waypointHeadingParam").unwrap();
                assert_eq!(wpml(heading, "waypointHeadingMode").unwrap().text(), Some("smoothTransition"));
                let angle = wpml_num(heading, "waypointHeadingAngle");
                let bearing = ORIGIN.bearing_of_yaw(s.yaw);
                assert!((-180.0..=180.0).contains(&angle));
                assert!(((angle - bearing).rem_euclid(360.0) + 1e-9) % 360.0 < 2e-9, "{angle} vs {bearing}");
                if let Some(n) = knots.get(i + 1) {
                    assert!((n.yaw - s.yaw).abs() < std::f64::consts::PI, "the shorter way round is the plan's");
                }
                // Gimbal: rotate to the pitch on arrival, evenly to the next over the leg.
                let groups: Vec<_> = m.children().filter(|n| n.has_tag_name((WPML_NS, "actionGroup"))).collect();
                assert_eq!(groups.len(), if i + 1 < knots.len() { 2 } else { 1 });
                for g in &groups {
                    group_ids.push(wpml_num(*g, "actionGroupId") as i64);
                    let trigger =
                        wpml(wpml(*g, "actionTrigger").unwrap(), "actionTriggerType").unwrap().text().unwrap();
                    let action = wpml(*g, "action").unwrap();
                    let func = wpml(action, "actionActuatorFunc").unwrap().text().unwrap();
                    let pitch = wpml_num(wpml(action, "actionActuatorFuncParam").unwrap(), "gimbalPitchRotateAngle");
                    let (start, end) = (wpml_num(*g, "actionGroupStartIndex"), wpml_num(*g, "actionGroupEndIndex"));
                    match (trigger, func) {
                        ("reachPoint", "gimbalRotate") => {
                            assert_eq!((start, end), (i as f64, i as f64));
                            assert!((pitch + s.pitch.to_degrees()).abs() < 1e-9, "negative down");
                        }
                        ("betweenAdjacentPoints", "gimbalEvenlyRotate") => {
                            assert_eq!((start, end), (i as f64, i as f64 + 1.0));
                            assert!((pitch + knots[i + 1].pitch.to_degrees()).abs() < 1e-9);
                        }
                        other => panic!("unexpected action {other:?}"),
                    }
                }
            }
            let n = group_ids.len();
            group_ids.sort_unstable();
            group_ids.dedup();
            assert_eq!(group_ids.len(), n, "{name}: action group ids are unique");
        }
    }
}

/// Every format with altitudes, in every reference it can state, against
/// this file's own altitudes of the samples.
#[test]
fn altitude_references_are_written_where_each_format_can_state_them_and_refused_elsewhere() {
    let p = sloped();
    let tr = &p.smoothed.trajectories[0];
    let (knots, at_5hz) = (tr.knot_samples(), tr.samples(5.0).unwrap());
    let raised = |s: &Sample| (p.ground(s.x, s.y) - p.ground(knots[0].x, knots[0].y)).abs() > 0.01;
    assert!(at_5hz.iter().filter(|s| raised(s)).count() > at_5hz.len() / 2, "ground differs from take-off");
    let refs = ["takeoff", "ellipsoid", "ground"];
    for (r, reference) in refs.iter().enumerate() {
        let want = |ss: &[Sample]| -> Vec<f64> { ss.iter().map(|s| p.altitudes(&ss[0], s)[r]).collect() };
        let close = |got: &[f64], want: &[f64], what: &str| {
            assert_eq!(got.len(), want.len(), "{what}");
            for (g, w) in got.iter().zip(want) {
                assert!((g - w).abs() < 1e-6, "{what} --altitude {reference}: {g} vs {w}");
            }
        };
        // CSV: the `altitude` column of drone 0, at 5 Hz.
        let o = p.export(&["--format", "csv", "--rate", "5", "--altitude", reference, "--out", &p.out("a.csv")]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        let csv = std::fs::read_to_string(p.out("a.csv")).unwrap();
        let got: Vec<f64> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect::<Vec<_>>())
            .filter(|v| v[0] == 0.0)
            .map(|v| v[12])
            .collect();
        close(&got, &want(&at_5hz), "csv");

        // QGroundControl: the waypoints' frame, mode and altitude (hovers fold, so compare by time order).
        let o = p.export(&["--format", "qgc-plan", "--altitude", reference, "--out", &p.out("a.plan")]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        let plan: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(p.out("a.plan")).unwrap()).unwrap();
        let (frame, mode) = [(3, 1), (0, 2), (10, 4)][r];
        assert_eq!(plan["mission"]["globalPlanAltitudeMode"], mode);
        let items = plan["mission"]["items"].as_array().unwrap();
        let waypoints: Vec<&serde_json::Value> = items.iter().filter(|i| i["command"] == 16).collect();
        for w in &waypoints {
            assert_eq!(w["frame"], frame);
            assert_eq!(w["AltitudeMode"], mode);
            let (lat, lon, alt) =
                (w["params"][4].as_f64().unwrap(), w["params"][5].as_f64().unwrap(), w["params"][6].as_f64().unwrap());
            // The knot it sits on: the nearest in the plane.
            let k = knots
                .iter()
                .min_by(|a, b| {
                    let d = |s: &Sample| {
                        let l = ORIGIN.to_local(&Geodetic { latitude: lat, longitude: lon, altitude: ORIGIN.altitude });
                        (l.x - s.x).hypot(l.y - s.y)
                    };
                    d(a).total_cmp(&d(b))
                })
                .unwrap();
            let expect = p.altitudes(&knots[0], k)[r];
            assert!((alt - expect).abs() < 1e-6, "qgc --altitude {reference}: {alt} vs {expect}");
        }

        // Litchi: takeoff (mode 0) and ground (mode 1); no ellipsoid.
        let o = p.export(&["--format", "litchi", "--altitude", reference, "--out", &p.out("a.csv")]);
        if *reference == "ellipsoid" {
            assert_eq!(o.status.code(), Some(2));
            assert!(text(&o.stderr).contains("--altitude"), "{}", text(&o.stderr));
        } else {
            assert!(o.status.success(), "{}", text(&o.stderr));
            let body = std::fs::read_to_string(p.out("a.csv")).unwrap();
            let rows: Vec<Vec<f64>> =
                body.lines().skip(1).map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
            assert!(rows.iter().all(|row| row[38] == if r == 0 { 0.0 } else { 1.0 }), "altitudemode");
            close(&rows.iter().map(|row| row[2]).collect::<Vec<_>>(), &want(&knots), "litchi");
        }

        // KML: ellipsoid (absolute) and ground (relativeToGround); no take-off.
        let o = p.export(&["--format", "kml", "--rate", "5", "--altitude", reference, "--out", &p.out("a.kml")]);
        if *reference == "takeoff" {
            assert_eq!(o.status.code(), Some(2));
            assert!(text(&o.stderr).contains("--altitude"), "{}", text(&o.stderr));
        } else {
            assert!(o.status.success(), "{}", text(&o.stderr));
            let kml = std::fs::read_to_string(p.out("a.kml")).unwrap();
            let doc = roxmltree::Document::parse(&kml).unwrap();
            let mode = doc.descendants().find(|n| n.has_tag_name((KML_NS, "altitudeMode"))).unwrap().text();
            assert_eq!(mode, Some(if r == 1 { "absolute" } else { "relativeToGround" }));
            let coords = doc.descendants().find(|n| n.has_tag_name((KML_NS, "coordinates"))).unwrap().text().unwrap();
            let got: Vec<f64> =
                coords.split_whitespace().map(|c| c.split(',').nth(2).unwrap().parse().unwrap()).collect();
            // KML altitudes are written with 6 decimals.
            for (g, w) in got.iter().zip(want(&at_5hz)) {
                assert!((g - w).abs() < 1e-6 + 5e-7, "kml --altitude {reference}: {g} vs {w}");
            }
        }

        // WPML: the waylines' height mode and heights.
        let o = p.export(&["--format", "wpml", "--altitude", reference, "--out", &p.out("a.kmz")]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        let entries = unzip(&p.out("a.kmz"));
        let doc = roxmltree::Document::parse(&entries[1].1).unwrap();
        let mode = doc.descendants().find(|n| n.has_tag_name((WPML_NS, "executeHeightMode"))).unwrap().text();
        assert_eq!(mode, Some(["relativeToStartPoint", "WGS84", "realTimeFollowSurface"][r]));
        let got: Vec<f64> = doc
            .descendants()
            .filter(|n| n.has_tag_name((WPML_NS, "executeHeight")))
            .map(|n| n.text().unwrap().parse().unwrap())
            .collect();
        close(&got, &want(&knots), "wpml");
        let template = roxmltree::Document::parse(&entries[0].1).unwrap();
        let mode = template.descendants().find(|n| n.has_tag_name((WPML_NS, "heightMode"))).unwrap().text();
        assert_eq!(mode, Some(["relativeToStartPoint", "relativeToStartPoint", "aboveGroundLevel"][r]));
    }

    // Formats in the scene's frame have no altitudes, and CSV has them only with a geo origin.
    let file = &p.file;
    for (args, want) in [
        (vec!["--format", "usd", "--altitude", "takeoff"], "not altitudes"),
        (vec!["--format", "gltf", "--altitude", "ground"], "not altitudes"),
        (vec!["--format", "csv", "--altitude", "ground"], "geo origin"),
        (vec!["--format", "csv", "--altitude", "sea"], "takeoff, ellipsoid, ground"),
    ] {
        let mut all = vec!["export", file, "--plan", &p.plan, "--out", "-"];
        all.extend(&args);
        let o = vp4d(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = text(&o.stderr);
        assert!(err.contains("--altitude") && err.contains(want), "{args:?}: {err}");
    }
}
