//! The `vp4d` program: exit codes, one-line errors, summaries, conversion.

mod common;

use std::process::{Command, Output};

use common::corpus_dir;

/// Runs the program off the GPU (`auto` then never loads a Vulkan driver,
/// whose loader may print to stderr, which these tests read).
fn vp4d(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vp4d")).args(args).env("VP4D_GPU", "off").output().expect("run vp4d")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn validate_prints_a_summary() {
    if !common::have_corpus() {
        return;
    }
    let file = corpus_dir().join("corridor/seq.yaml");
    let out = vp4d(&["validate", file.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let s = text(&out.stdout);
    for needle in [
        "30 x 30 cells of 1 m",
        "281 cells at or above 5 m",
        "17 steps of 0.3 s",
        "actors    2 with 24 faces",
        "drones    2",
        "cell (18, 7) heading 0",
        "render scale 0.1",
    ] {
        assert!(s.contains(needle), "summary lacks `{needle}`:\n{s}");
    }
    assert!(s.lines().count() < 40, "one screen");
}

#[test]
fn validate_with_a_start_configuration() {
    if !common::have_corpus() {
        return;
    }
    let dir = corpus_dir().join("split");
    let (seq, csv) = (dir.join("seq.yaml"), dir.join("starts.csv"));
    let out = vp4d(&["validate", seq.to_str().unwrap(), "--starts", csv.to_str().unwrap(), "--start-set", "1"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    // Set 1 starts drone 0 at (14, 1).
    assert!(text(&out.stdout).contains("start (14, 1, 5)"), "{}", text(&out.stdout));
    let out = vp4d(&["validate", seq.to_str().unwrap(), "--starts", csv.to_str().unwrap(), "--start-set", "12"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("10 configurations"), "{}", text(&out.stderr));
}

#[test]
fn errors_are_one_line_with_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.yaml");
    std::fs::write(&bad, "format: vp4d-scenario\nversion: 1\ntime: {horizon: 0, step: 1}\n").unwrap();
    let missing = dir.path().join("missing.yaml");
    for (args, needle) in [
        (vec!["validate", missing.to_str().unwrap()], "missing.yaml"),
        (vec!["validate", bad.to_str().unwrap()], "missing field"),
    ] {
        let out = vp4d(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = text(&out.stderr);
        assert!(err.starts_with("error: ") && err.contains(needle), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: one line: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // Unknown subcommands and flags are usage errors (clap), also exit 2.
    assert_eq!(vp4d(&["frobnicate"]).status.code(), Some(2));
}

#[test]
fn convert_writes_a_native_file_that_validates() {
    if !common::have_corpus() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let src = corpus_dir().join("forest/seq.yaml");
    for ext in ["yaml", "json", "toml"] {
        let out_path = dir.path().join(format!("forest.{ext}"));
        let out = vp4d(&["convert", src.to_str().unwrap(), "--to", out_path.to_str().unwrap()]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        let written = std::fs::read_to_string(&out_path).unwrap();
        assert!(written.contains("vp4d-scenario"));
        let a = vp4d(&["validate", src.to_str().unwrap()]);
        let b = vp4d(&["validate", out_path.to_str().unwrap()]);
        assert!(b.status.success(), "{}", text(&b.stderr));
        // Same world, same summary (the name travels inside the file).
        assert_eq!(text(&a.stdout), text(&b.stdout));
    }
    let out = vp4d(&["convert", src.to_str().unwrap(), "--to", dir.path().join("x.txt").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("output format"));
}

#[test]
fn query_prints_json_and_writes_the_id_image() {
    if !common::have_corpus() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let file = corpus_dir().join("split/seq.yaml");
    let png_path = dir.path().join("view.png");
    let out = vp4d(&[
        "query",
        file.to_str().unwrap(),
        "--drone",
        "1",
        "--t",
        "2",
        "--json",
        "--png",
        png_path.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    let faces = v["faces"].as_array().expect("faces");
    assert!(!faces.is_empty());
    // The contract: actor, face, pixels (full resolution), ppa; zero faces omitted.
    let w = vp4d::Scenario::load(&file).unwrap().world;
    let engine = vp4d::coverage::CoverageEngine::new(&w, Default::default()).unwrap();
    let lattice = vp4d::plan::Lattice::new(&w, 1);
    let img = engine.query(&w.drones()[1].camera, &lattice.pose(lattice.start()), 2).unwrap();
    for f in faces {
        let (a, k) = (f["actor"].as_u64().unwrap() as usize, f["face"].as_u64().unwrap() as usize);
        assert_eq!(f["pixels"].as_f64().unwrap(), img.face_pixels(a, k));
        assert!(f["pixels"].as_f64().unwrap() > 0.0);
        let area = w.actors()[a].faces()[k].area();
        assert!((f["ppa"].as_f64().unwrap() - img.face_pixels(a, k) / area).abs() < 1e-9);
    }
    let actors = v["actors"].as_array().unwrap();
    assert_eq!(actors.len(), 2);
    assert_eq!(actors[0]["pixels"].as_f64().unwrap(), img.actor_pixels(0));
    // The picture: render resolution, face colours present, occluders grey.
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png_path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (400, 300));
    let px: Vec<[u8; 3]> = buf.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
    let grey = px.iter().filter(|p| **p == [128, 128, 128]).count();
    let coloured = px.iter().filter(|p| p[0] != p[1] || p[1] != p[2]).count();
    assert!(grey > 1000, "occluders drawn ({grey})");
    assert!(coloured as f64 >= img.total_pixels() / 100.0 * 0.99, "every counted pixel is coloured ({coloured})");
}

#[test]
fn query_takes_a_native_pose_and_rejects_bad_ones() {
    if !common::have_corpus() {
        return;
    }
    let file = corpus_dir().join("split/seq.yaml");
    let f = file.to_str().unwrap();
    // Native yaw 0 looks along +x: from (10, 4) the actors at x 15-17 are ahead.
    let out = vp4d(&["query", f, "--pose", "10,4,5,0", "--json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(!v["faces"].as_array().unwrap().is_empty());
    assert_eq!(v["pose"]["yaw"].as_f64().unwrap(), 0.0);
    // Looking the other way: nothing.
    let out = vp4d(&["query", f, "--pose=10,4,5,3.14159", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["faces"].as_array().unwrap().is_empty());
    for (args, needle) in [
        (vec!["query", f, "--pose", "1,2,3"], "--pose"),
        (vec!["query", f, "--drone", "9"], "--drone"),
        (vec!["query", f, "--t", "99"], "beyond the horizon"),
        (vec!["query", f, "--render-scale", "3"], "render_scale"),
    ] {
        let out = vp4d(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = text(&out.stderr);
        assert!(err.contains(needle) && err.lines().count() == 1, "{args:?}: {err}");
    }
}

#[test]
fn bench_coverage_prints_a_table() {
    if !common::have_corpus() {
        return;
    }
    let file = corpus_dir().join("split/seq.yaml");
    let out = vp4d(&["bench", "coverage", file.to_str().unwrap(), "--seconds", "0.2", "--threads", "1"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let s = text(&out.stdout);
    assert!(s.contains("46113 distinct reachable views"), "{s}");
    assert!(s.contains("queries/s/core"));
}

#[test]
fn plan_writes_json_and_evaluate_scores_it_the_same() {
    if !common::have_corpus() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let file = corpus_dir().join("corridor/seq.yaml");
    let csv = corpus_dir().join("corridor/starts.csv");
    let out_path = dir.path().join("plan.json");
    let out = vp4d(&[
        "plan",
        file.to_str().unwrap(),
        "--planner",
        "sequential",
        "--starts",
        csv.to_str().unwrap(),
        "--start-index",
        "3",
        "--json",
        out_path.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out_path).unwrap()).unwrap();
    let per_step = v["view_reward_per_step"].as_array().unwrap();
    assert_eq!(per_step.len(), 17);
    let mean = per_step.iter().map(|x| x.as_f64().unwrap()).sum::<f64>() / 17.0;
    assert!((v["mean_view_reward"].as_f64().unwrap() - mean).abs() < 1e-6);
    assert!((v["mean_view_reward_per_drone"].as_f64().unwrap() - mean / 2.0).abs() < 1e-6);
    assert_eq!(v["collisions"].as_u64(), Some(0));
    assert!(v["wall_seconds"].as_f64().unwrap() > 0.0);
    let trs = v["trajectories"].as_array().unwrap();
    assert_eq!(trs.len(), 2);
    for tr in trs {
        let poses = tr["poses"].as_array().unwrap();
        assert_eq!(poses.len(), 17);
        for (t, p) in poses.iter().enumerate() {
            assert_eq!(p["t"].as_u64(), Some(t as u64));
            for k in ["x", "y", "z", "yaw", "pitch"] {
                assert!(p[k].as_f64().is_some(), "pose field {k}");
            }
        }
        // Cell centres at the 5 m altitude; pitch = angle below the horizon.
        assert_eq!(poses[0]["z"].as_f64(), Some(5.0));
        assert!(poses[0]["x"].as_f64().unwrap().fract() == 0.5);
    }
    // The same scenario with the same starts, evaluated from the file: the same numbers.
    let starts_world = dir.path().join("world.yaml");
    let conv = vp4d(&[
        "convert",
        file.to_str().unwrap(),
        "--starts",
        csv.to_str().unwrap(),
        "--start-set",
        "3",
        "--to",
        starts_world.to_str().unwrap(),
    ]);
    assert!(conv.status.success());
    let eval_path = dir.path().join("eval.json");
    let out = vp4d(&[
        "evaluate",
        starts_world.to_str().unwrap(),
        "--trajectories",
        out_path.to_str().unwrap(),
        "--json",
        eval_path.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let e: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&eval_path).unwrap()).unwrap();
    assert_eq!(e["view_reward_per_step"], v["view_reward_per_step"]);
    assert_eq!(e["collisions"], v["collisions"]);
}

#[test]
fn plan_rejects_bad_arguments_in_one_line() {
    if !common::have_corpus() {
        return;
    }
    let file = corpus_dir().join("split/seq.yaml");
    let f = file.to_str().unwrap();
    for (args, needle) in [
        (vec!["plan", f, "--planner", "astar"], "--planner"),
        (vec!["plan", f, "--iterations", "0"], "--iterations"),
        (vec!["plan", "/nonexistent/x.yaml"], "x.yaml"),
        (vec!["evaluate", f, "--trajectories", "/nonexistent/t.json"], "t.json"),
    ] {
        let out = vp4d(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = text(&out.stderr);
        assert!(err.contains(needle) && err.trim_end().lines().count() == 1, "{args:?}: {err}");
    }
}

#[test]
fn reproduce_table_3_3_prints_every_method_and_breaches() {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenarios/corridor-8.yaml");
    let out = vp4d(&["reproduce", "table-3.3", "--scenario", file, "--render-scale", "0.05"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    let row = |label: &str| -> Vec<String> {
        let line = stdout.lines().find(|l| l.starts_with(label)).unwrap_or_else(|| panic!("{label}:\n{stdout}"));
        line[label.len()..].split_whitespace().map(str::to_string).collect()
    };
    for label in ["sequential + value iteration", "coordinated + value iteration", "coordinated + view search"] {
        let r = row(label);
        // reward, time, views, breaches, then one reward per step (8 steps).
        assert_eq!(r.len(), 4 + 8, "{label}: {r:?}");
        assert_eq!(r[3], "0", "{label}: breaches");
        assert!(r[0].parse::<f64>().unwrap() > 0.0);
    }
    assert!(row("no inter-robot constraints")[0].parse::<f64>().unwrap() > 0.0);
    let bad = vp4d(&["reproduce", "table-3.2"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(text(&bad.stderr).contains("--corpus"), "{}", text(&bad.stderr));
}

#[test]
fn plan_runs_a_myopic_file_and_refuses_optimal_and_empty_files() {
    if !common::have_corpus() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let method = |m: &'static str| move |t: &str| t.replacen("method: sequential", &format!("method: {m}"), 1);
    let myopic = common::corpus_variant(dir.path(), "split", "seq", "myopic.yaml", method("myopic"));
    let optimal = common::corpus_variant(dir.path(), "split", "seq", "optimal.yaml", method("optimal"));
    let empty = common::corpus_variant(dir.path(), "split", "seq", "empty.yaml", common::without_agents);
    let (myopic, optimal, empty) = (myopic.to_str().unwrap(), optimal.to_str().unwrap(), empty.to_str().unwrap());

    // The file's method, and --planner myopic on a sequential file: the same plan.
    let out = vp4d(&["plan", myopic]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let from_file = text(&out.stdout);
    assert!(from_file.contains("myopic on 4 drones"), "{from_file}");
    let seq = corpus_dir().join("split/seq.yaml");
    let out = vp4d(&["plan", seq.to_str().unwrap(), "--planner", "myopic"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let reward = |s: &str| s.split("mean view reward ").nth(1).unwrap().split(' ').next().unwrap().to_string();
    assert_eq!(reward(&text(&out.stdout)), reward(&from_file));

    // `optimal` is not planned: exit 2, one line naming the file and the field.
    let out = vp4d(&["plan", optimal]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stdout));
    let err = text(&out.stderr);
    assert!(err.contains(&format!("{optimal}: planner.method = optimal: ")), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    // ... but the file is valid, and another planner may be asked for.
    assert!(vp4d(&["validate", optimal]).status.success());
    let out = vp4d(&["plan", optimal, "--planner", "myopic"]);
    assert!(out.status.success(), "{}", text(&out.stderr));

    // No drones: nothing to plan, for every planner of the world's drones.
    assert!(vp4d(&["validate", empty]).status.success(), "validate accepts it");
    for planner in [None, Some("sequential-unconstrained"), Some("myopic"), Some("coordinated"), Some("view-search")] {
        let mut args = vec!["plan", empty];
        if let Some(p) = planner {
            args.extend(["--planner", p]);
        }
        let out = vp4d(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", text(&out.stdout));
        let err = text(&out.stderr);
        assert!(
            err.starts_with("error: ") && err.contains(&format!("{empty}: drones = []: the world has no drones")),
            "{args:?}: {err}"
        );
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(!text(&out.stdout).contains("0 drones"), "{args:?}");
    }
    // Formation makes its own drones.
    let out = vp4d(&["plan", empty, "--planner", "formation"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("formation on 2 drones"), "{}", text(&out.stdout));
}

#[test]
fn json_to_standard_output_is_only_json() {
    if !common::have_corpus() {
        return;
    }
    // `--json -` is for pipes (the Python tests read it): the line for
    // people goes to standard error then, and standard output parses.
    let f = corpus_dir().join("split/seq.yaml");
    let f = f.to_str().unwrap();
    let out = vp4d(&["plan", f, "--planner", "sequential", "--json", "-"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let plan: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is one JSON document");
    assert_eq!(plan["schema"], "vp4d-plan/1");
    assert!(text(&out.stderr).contains("mean view reward"), "{}", text(&out.stderr));
    let dir = tempfile::tempdir().unwrap();
    let saved = dir.path().join("plan.json");
    std::fs::write(&saved, &out.stdout).unwrap();
    let out = vp4d(&["evaluate", f, "--trajectories", saved.to_str().unwrap(), "--json", "-"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let scores: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is one JSON document");
    assert_eq!(scores["view_reward_per_step"], plan["view_reward_per_step"]);
    // With a file, the summary stays on standard output.
    let out = vp4d(&["plan", f, "--planner", "sequential", "--json", dir.path().join("p.json").to_str().unwrap()]);
    assert!(text(&out.stdout).contains("mean view reward"));
}
