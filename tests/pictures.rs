//! `vp4d plan --out` and `vp4d render`: the files, their contents against the
//! Rust API, the pictures' sizes and content, and bad arguments.

use std::path::Path;
use std::process::{Command, Output};

fn vp4d(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vp4d")).args(args).env("VP4D_GPU", "off").output().expect("run vp4d")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn scenario(name: &str) -> String {
    format!("{}/examples/scenarios/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// (width, height, RGB bytes) of a PNG.
fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb, "{}", path.display());
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// Share of non-white pixels and number of distinct colours.
fn stats(rgb: &[u8]) -> (f64, usize) {
    let px: Vec<[u8; 3]> = rgb.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let inked = px.iter().filter(|p| **p != [255, 255, 255]).count() as f64 / px.len() as f64;
    let distinct = px.iter().collect::<std::collections::HashSet<_>>().len();
    (inked, distinct)
}

#[test]
fn plan_out_writes_the_files_and_they_agree_with_the_api() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tiny-plan");
    let file = scenario("tiny.json");
    let o = vp4d(&["plan", &file, "--render-scale", "0.05", "--out", out.to_str().unwrap(), "--compare", "formation"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("wrote"), "{}", text(&o.stdout));

    // The same plan through the API.
    let s = vp4d::Scenario::load(&file).unwrap();
    let mut settings = vp4d::setup::plan_settings(&s).unwrap();
    settings.coverage.render_scale = Some(0.05);
    let p = vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap().unwrap();
    let horizon = s.world.time().horizon;

    // plan.json: schema, world, settings, rewards, trajectories.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("plan.json")).unwrap()).unwrap();
    assert_eq!(json["schema"], "vp4d-plan/1");
    assert_eq!(json["planner"], p.planner.name());
    assert_eq!(json["world"]["name"], "tiny");
    assert_eq!(json["world"]["horizon"], horizon);
    assert_eq!(json["world"]["map"]["nx"], 10);
    assert_eq!(json["world"]["drones"], 1);
    assert_eq!(json["settings"]["planner"], p.planner.name());
    assert_eq!(json["settings"]["render_scale"], 0.05);
    let rewards: Vec<f64> = serde_json::from_value(json["view_reward_per_step"].clone()).unwrap();
    assert_eq!(rewards, p.evaluation.view_reward_per_step);
    assert_eq!(json["mean_view_reward"].as_f64().unwrap(), p.evaluation.mean_view_reward);
    let trs = json["trajectories"].as_array().unwrap();
    assert_eq!(trs.len(), p.trajectories.len());
    for (tr, api) in trs.iter().zip(&p.trajectories) {
        let poses = tr["poses"].as_array().unwrap();
        assert_eq!(poses.len(), horizon);
        for (k, (pose, q)) in poses.iter().zip(&api.poses).enumerate() {
            assert_eq!(pose["t"], k);
            assert_eq!(pose["time"].as_f64().unwrap(), k as f64 * s.world.time().step);
            assert_eq!((pose["x"].as_f64().unwrap(), pose["y"].as_f64().unwrap()), (q.x, q.y));
            assert_eq!(pose["yaw"].as_f64().unwrap(), q.yaw);
        }
    }

    // trajectories.csv: a header and one row per drone and step, the same numbers.
    let csv = std::fs::read_to_string(out.join("trajectories.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows[0], "drone,t,time,x,y,z,yaw,pitch");
    assert_eq!(rows.len(), 1 + p.trajectories.len() * horizon);
    for (k, row) in rows[1..].iter().enumerate() {
        let f: Vec<f64> = row.split(',').map(|v| v.parse().unwrap()).collect();
        let (d, t) = (k / horizon, k % horizon);
        let q = &p.trajectories[d].poses[t];
        assert_eq!((f[0], f[1]), (d as f64, t as f64));
        assert_eq!((f[3], f[4], f[5], f[6]), (q.x, q.y, q.z, q.yaw));
        assert!((f[7] - (std::f64::consts::FRAC_PI_2 - p.trajectories[d].camera.tilt)).abs() < 1e-12);
    }

    // Pictures: expected sizes and real content.
    let (w, h, top) = decode(&out.join("topdown.png"));
    assert!(w > 700 && h > 700, "{w} x {h}");
    let (inked, colours) = stats(&top);
    assert!(inked > 0.5 && colours > 8, "topdown: {inked:.2} inked, {colours} colours");
    // views.png: 70 px of labels, then 6 steps of 200 x 150 px views, 4 px apart.
    let (w, h, views) = decode(&out.join("views.png"));
    assert_eq!((w, h), (70 + 6 * 204, 30 + 154 + 10));
    let (inked, colours) = stats(&views);
    assert!(inked > 0.6 && colours >= 5, "views: {inked:.2} inked, {colours} colours");
    // The actor (orange shades) shows in the first view: red well above blue.
    let orange = views.chunks_exact(3).filter(|c| c[0] > 150 && c[2] < 90).count();
    assert!(orange > 100, "views: {orange} actor pixels");
    let (w, h, plot) = decode(&out.join("reward.png"));
    assert_eq!((w, h), (720, 400));
    let (inked, colours) = stats(&plot);
    assert!(inked > 0.02 && colours > 4, "reward: {inked:.3} inked, {colours} colours");

    // `render` redraws the same pictures from the saved plan.
    let again = dir.path().join("again");
    let o =
        vp4d(&["render", &file, "--plan", out.join("plan.json").to_str().unwrap(), "--out", again.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    for name in ["topdown.png", "views.png"] {
        assert_eq!(std::fs::read(out.join(name)).unwrap(), std::fs::read(again.join(name)).unwrap(), "{name}");
    }
    assert_eq!(decode(&again.join("reward.png")).0, 720);
}

/// How many legend rows `reward.png` has: row `k` is a 14 x 6 swatch in
/// the `k`-th series colour at (440, 50 + 14 k) (the plot's layout: 70 px
/// left, 630 px wide, the legend 260 px in from its right end, 50 px down).
fn reward_legend_rows(rgb: &[u8]) -> usize {
    let at = |x: usize, y: usize| [rgb[3 * (y * 720 + x)], rgb[3 * (y * 720 + x) + 1], rgb[3 * (y * 720 + x) + 2]];
    (0..8)
        .take_while(|&k| {
            let colour = vp4d::export::palette::drone_colour(k);
            (440..454).all(|x| (50 + 14 * k..56 + 14 * k).all(|y| at(x, y) == colour))
        })
        .count()
}

#[test]
fn split_pictures_draw_the_flight_the_dynamic_lattice_plans() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("split-plan");
    let file = scenario("split.yaml");
    let o = vp4d(&["plan", &file, "--render-scale", "0.05", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let plan = out.join("plan.json");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    assert!(json["trajectories"][0]["poses"][0]["vx"].is_number(), "split plans on the dynamic lattice");

    // reward.png: the plan and, beside it, the plan as flown (smooth.csv
    // was written, so the smoothing is clear); on split the two lines
    // coincide, so the legend is what shows the second. The flown line is
    // drawn thinner on top of the planned one, so its colour shows too.
    assert!(out.join("smooth.csv").exists());
    let (w, h, plot) = decode(&out.join("reward.png"));
    assert_eq!((w, h), (720, 400));
    assert_eq!(reward_legend_rows(&plot), 2, "reward.png: planned and flown");
    let flown = vp4d::export::palette::drone_colour(1);
    let flown_px = plot.chunks_exact(3).filter(|c| [c[0], c[1], c[2]] == flown).count();
    assert!(flown_px > 84 + 200, "the flown line is drawn: {flown_px} pixels in its colour");

    // `render` adds the flown series of the plan it reads back too.
    let again = dir.path().join("again");
    let o = vp4d(&["render", &file, "--plan", plan.to_str().unwrap(), "--out", again.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(reward_legend_rows(&decode(&again.join("reward.png")).2), 2, "render: planned and flown");
    assert_eq!(std::fs::read(out.join("topdown.png")).unwrap(), std::fs::read(again.join("topdown.png")).unwrap());

    // The same plan without its velocities (a plan of hops to the same
    // poses) is drawn with straight steps: a different picture, because
    // the dynamic one follows the curved primitives.
    let mut hops = json.clone();
    for tr in hops["trajectories"].as_array_mut().unwrap() {
        for pose in tr["poses"].as_array_mut().unwrap() {
            let pose = pose.as_object_mut().unwrap();
            pose.remove("vx");
            pose.remove("vy");
        }
    }
    let hops_plan = dir.path().join("hops.json");
    std::fs::write(&hops_plan, serde_json::to_string(&hops).unwrap()).unwrap();
    let straight = dir.path().join("straight");
    let o = vp4d(&["render", &file, "--plan", hops_plan.to_str().unwrap(), "--out", straight.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let (curved, chords) = (decode(&out.join("topdown.png")), decode(&straight.join("topdown.png")));
    assert_eq!((curved.0, curved.1), (chords.0, chords.1));
    assert_ne!(curved.2, chords.2, "topdown.png draws the primitives, not the chords between the poses");
}

#[test]
fn bad_arguments_are_one_clear_line() {
    let dir = tempfile::tempdir().unwrap();
    let blocker = dir.path().join("a-file");
    std::fs::write(&blocker, "").unwrap();
    let tiny = scenario("tiny.json");
    let unwritable = blocker.join("out");
    let cases: [(&[&str], &str); 5] = [
        (&["plan", "no/such/file.yaml", "--out", "x"], "no/such/file.yaml"),
        (&["plan", &tiny, "--planner", "teleport"], "--planner = teleport"),
        (&["plan", &tiny, "--compare", "warp"], "--compare = warp"),
        (&["plan", &tiny, "--out", unwritable.to_str().unwrap()], "a-file"),
        (&["render", &tiny, "--plan", "missing.json", "--out", dir.path().to_str().unwrap()], "missing.json"),
    ];
    for (args, needle) in cases {
        let o = vp4d(args);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("error: ") && err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    // The unwritable folder is reported before any planning.
    assert!(!unwritable.exists());
}

#[test]
fn the_readme_pictures_are_committed_and_decode() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/pictures/split");
    for name in ["topdown.png", "views.png", "reward.png"] {
        assert!(readme.contains(&format!("examples/pictures/split/{name}")), "README shows {name}");
        let (w, h, rgb) = decode(&dir.join(name));
        let (inked, colours) = stats(&rgb);
        assert!(w >= 700 && h >= 300 && inked > 0.02 && colours > 4, "{name}: {w} x {h}, {inked:.3}, {colours}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap();
    assert_eq!(json["schema"], "vp4d-plan/1");
}
