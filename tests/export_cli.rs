//! `vp4d export` and `plan --out`'s `smooth.csv`: every format written by
//! the program agrees with the Rust API's smoothing; unsafe trajectories
//! are refused unless asked for, and then flagged.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use glam::DVec3;
use vp4d::flight::smooth::{self, SmoothSettings};
use vp4d::world::{GeoOrigin, Geodetic};

fn vp4d(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vp4d")).args(args).env("VP4D_GPU", "off").output().expect("run vp4d")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn tiny() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios/tiny.json")
}

/// `vp4d plan tiny.json --json` into `dir`, and the API's smoothing of it.
fn planned(dir: &Path) -> (PathBuf, vp4d::Scenario, smooth::Smoothed, Vec<vp4d::plan::Trajectory>) {
    let plan = dir.join("plan.json");
    let o = vp4d(&["plan", tiny().to_str().unwrap(), "--render-scale", "0.05", "--json", plan.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let s = vp4d::Scenario::load(tiny()).unwrap();
    let list = vp4d::export::plan_json::parse_trajectories(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    let trs = vp4d::export::plan_json::trajectories_from_json(&s.world, &list, None).unwrap();
    let sm = smooth::smooth(&s.world, &trs, &SmoothSettings::default()).unwrap();
    (plan, s, sm, trs)
}

#[test]
fn every_format_agrees_with_the_api() {
    let dir = tempfile::tempdir().unwrap();
    let (plan, _, sm, _) = planned(dir.path());
    let (file, plan) = (tiny().to_str().unwrap().to_string(), plan.to_str().unwrap().to_string());
    let out = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let samples = sm.trajectories[0].samples(20.0).unwrap();

    // CSV at the default 20 Hz: the contract header, the API's samples bit for bit.
    let o = vp4d(&["export", &file, "--plan", &plan, "--format", "csv", "--out", &out("s.csv")]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    assert!(
        stdout.contains("clearance checks passed") && stdout.contains("lattice") && stdout.contains("smoothed"),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(out("s.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("drone,t,x,y,z,yaw,pitch,vx,vy,vz"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), samples.len());
    for (r, s) in rows.iter().zip(&samples) {
        assert_eq!(r, &vec![0.0, s.t, s.x, s.y, s.z, s.yaw, s.pitch, s.vx, s.vy, s.vz]);
    }

    // --rate changes the sampling; JSON carries the smoothing report and the scores.
    let o = vp4d(&["export", &file, "--plan", &plan, "--format", "json", "--rate", "5", "--out", &out("s.json")]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out("s.json")).unwrap()).unwrap();
    assert_eq!(json["schema"], "vp4d-samples/1");
    let got = json["drones"][0]["samples"].as_array().unwrap();
    assert_eq!(got.len(), sm.trajectories[0].samples(5.0).unwrap().len());
    let report = &json["smoothing"];
    assert_eq!(report["clear"], true);
    assert_eq!(report["duration"].as_f64().unwrap(), sm.duration());
    assert_eq!(report["max_lag"].as_f64().unwrap(), sm.max_lag());
    assert!(report["lattice_mean_view_reward"].as_f64().unwrap() > 0.0);
    assert!(report["smoothed_mean_view_reward"].as_f64().unwrap() > 0.0);

    // KML and a QGroundControl mission need a geo origin; given, their
    // coordinates land on the samples.
    let o = vp4d(&["export", &file, "--plan", &plan, "--format", "kml", "--out", &out("s.kml")]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("geo origin"), "{}", text(&o.stderr));
    let geo = GeoOrigin { latitude: 47.3769, longitude: 8.5417, altitude: 408.0, heading: 30.0 };
    let g = "47.3769,8.5417,408,30";
    let o = vp4d(&["export", &file, "--plan", &plan, "--format", "kml", "--geo", g, "--out", &out("s.kml")]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let kml = std::fs::read_to_string(out("s.kml")).unwrap();
    let doc = roxmltree::Document::parse(&kml).unwrap();
    let coords = doc.descendants().find(|n| n.has_tag_name("coordinates")).unwrap().text().unwrap();
    let points: Vec<&str> = coords.split_whitespace().collect();
    assert_eq!(points.len(), samples.len());
    for (p, s) in points.iter().zip(&samples) {
        let v: Vec<f64> = p.split(',').map(|x| x.parse().unwrap()).collect();
        let local = geo.to_local(&Geodetic { latitude: v[1], longitude: v[0], altitude: v[2] });
        assert!(local.distance(DVec3::new(s.x, s.y, s.z)) < 1e-3, "{local} vs {s:?}");
    }
    let o = vp4d(&["export", &file, "--plan", &plan, "--format", "qgc-plan", "--geo", g, "--out", &out("s.plan")]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let mission: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out("s.plan")).unwrap()).unwrap();
    assert_eq!(mission["fileType"], "Plan");
    let waypoints: Vec<&serde_json::Value> =
        mission["mission"]["items"].as_array().unwrap().iter().filter(|i| i["command"] == 16).collect();
    // Without --rate, a mission's waypoints are the step poses, in order (a
    // hover over several steps is one waypoint that holds).
    let knots = sm.trajectories[0].knot_samples();
    assert!(!waypoints.is_empty() && waypoints.len() <= knots.len());
    let mut next = knots.iter();
    for w in &waypoints {
        let p: Vec<f64> = (4..6).map(|i| w["params"][i].as_f64().unwrap()).collect();
        let local = geo.to_local(&Geodetic { latitude: p[0], longitude: p[1], altitude: geo.altitude + 5.0 });
        assert!(next.any(|k| (local.x - k.x).hypot(local.y - k.y) < 1e-3), "waypoint {local} is not a later step pose");
    }

    // Bad arguments name themselves.
    for (args, want) in [
        (vec!["--format", "csv", "--rate", "0"], "--rate"),
        (vec!["--format", "kml", "--geo", "91,0,0"], "latitude"),
        (vec!["--format", "csv", "--max-speed=-1"], "max_speed"),
    ] {
        let bad = out("bad");
        let mut all = vec!["export", &file, "--plan", &plan, "--out", &bad];
        all.extend(args);
        let o = vp4d(&all);
        assert_eq!(o.status.code(), Some(2), "{all:?}");
        assert!(text(&o.stderr).contains(want), "{all:?}: {}", text(&o.stderr));
    }
}

#[test]
fn an_unsafe_plan_is_refused_unless_asked_for_and_then_flagged() {
    let dir = tempfile::tempdir().unwrap();
    // Across the 6 m block of cells (4..5, 4..5) at 5 m altitude.
    let poses: Vec<String> = [(2.5, 4.5), (3.5, 4.5), (6.5, 4.5), (7.5, 4.5), (7.5, 4.5), (7.5, 4.5)]
        .iter()
        .enumerate()
        .map(|(t, (x, y))| format!("{{\"t\": {t}, \"x\": {x}, \"y\": {y}, \"z\": 5.0, \"yaw\": 0.0}}"))
        .collect();
    let plan = dir.path().join("unsafe.json");
    std::fs::write(&plan, format!("[{{\"drone\": 0, \"poses\": [{}]}}]", poses.join(", "))).unwrap();
    let (file, plan) = (tiny().to_str().unwrap().to_string(), plan.to_str().unwrap().to_string());
    let csv = dir.path().join("u.csv");
    let o = vp4d(&["export", &file, "--plan", &plan, "--format", "csv", "--no-score", "--out", csv.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("clearance") && text(&o.stderr).contains("--allow-unsafe"), "{}", text(&o.stderr));
    assert!(!csv.exists(), "nothing is written for a refused smoothing");
    let report = dir.path().join("report.json");
    let o = vp4d(&[
        "export",
        &file,
        "--plan",
        &plan,
        "--format",
        "csv",
        "--no-score",
        "--allow-unsafe",
        "--out",
        csv.to_str().unwrap(),
        "--json",
        report.to_str().unwrap(),
    ]);
    // Written as asked, but with an exit code of its own: not a success.
    assert_eq!(o.status.code(), Some(3), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("UNSAFE"), "{}", text(&o.stdout));
    assert!(text(&o.stderr).contains("warning:"), "{}", text(&o.stderr));
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(r["clear"], false);
    assert!(r["violations"].as_array().unwrap().iter().all(|v| v["kind"] == "set"));
    assert!(csv.exists());
}

#[test]
fn plan_out_writes_smooth_csv() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p");
    let o = vp4d(&["plan", tiny().to_str().unwrap(), "--render-scale", "0.05", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("smooth.csv"), "{}", text(&o.stdout));
    let (_, _, sm, _) = planned(dir.path());
    let csv = std::fs::read_to_string(out.join("smooth.csv")).unwrap();
    assert!(csv.starts_with("drone,t,x,y,z,yaw,pitch,vx,vy,vz\n"));
    assert_eq!(csv.lines().count() - 1, sm.trajectories[0].samples(20.0).unwrap().len());
}

#[test]
fn litchi_missions_put_a_waypoint_on_every_step_pose_above_take_off() {
    let dir = tempfile::tempdir().unwrap();
    let (plan, _, sm, _) = planned(dir.path());
    let (file, plan) = (tiny().to_str().unwrap().to_string(), plan.to_str().unwrap().to_string());
    let out = dir.path().join("m.csv");
    let g = "47.3769,8.5417,408.0,30";
    let o = vp4d(&["export", &file, "--plan", &plan, "--format", "litchi", "--geo", g, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let geo = GeoOrigin { latitude: 47.3769, longitude: 8.5417, altitude: 408.0, heading: 30.0 };
    let body = std::fs::read_to_string(&out).unwrap();
    let mut lines = body.lines();
    // Litchi Mission Hub's column list, written out here independently.
    let mut want = String::from(
        "latitude,longitude,altitude(m),heading(deg),curvesize(m),rotationdir,gimbalmode,gimbalpitchangle",
    );
    for k in 1..=15 {
        want.push_str(&format!(",actiontype{k},actionparam{k}"));
    }
    want.push_str(
        ",altitudemode,speed(m/s),poi_latitude,poi_longitude,poi_altitude(m),poi_altitudemode,photo_timeinterval,photo_distinterval",
    );
    assert_eq!(lines.next(), Some(want.as_str()));
    let knots = sm.trajectories[0].knot_samples();
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), knots.len(), "a waypoint per step pose");
    let home = geo.to_geodetic(DVec3::new(knots[0].x, knots[0].y, 0.0));
    for (r, k) in rows.iter().zip(&knots) {
        assert_eq!(r.len(), 8 + 30 + 8, "every column");
        // Altitude above take-off: the geodetic altitude over the ground below the first pose.
        let local = geo.to_local(&Geodetic { latitude: r[0], longitude: r[1], altitude: home.altitude + r[2] });
        assert!(local.distance(DVec3::new(k.x, k.y, k.z)) < 1e-3, "{local} vs {k:?}");
        assert!((r[2] - k.z).abs() < 1e-3, "about the pose's height above the ground at this range");
        let bearing = geo.bearing_of_yaw(k.yaw).rem_euclid(360.0);
        assert!((r[3] - bearing).abs() < 1e-9 && (0.0..360.0).contains(&r[3]), "compass heading");
        assert_eq!((r[4], r[5], r[6]), (0.0, 0.0, 2.0), "straight passes, gimbal interpolated");
        assert!((r[7] + k.pitch.to_degrees()).abs() < 1e-9, "gimbal pitch negative down");
        assert!(r[8..38].chunks(2).all(|a| a == [-1.0, 0.0]), "no actions");
        assert_eq!(r[38], 0.0, "altitude mode: above take-off");
        assert!(r[39] >= 0.1, "a speed Litchi flies (0 would mean its cruise speed)");
        assert_eq!(&r[44..], &[-1.0, -1.0], "no photo intervals");
    }
}
