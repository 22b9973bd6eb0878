//! The GPU backend against the CPU renderer (feature `gpu`).
//!
//! Without an adapter these tests fail when `VP4D_REQUIRE_GPU=1` (CI sets
//! it and installs lavapipe) and otherwise say so on stderr (past libtest's
//! capture) and return: a developer machine may have no GPU library at all.
//! Without Vulkan, wgpu opens Mesa's GL, and every test here runs on it,
//! several at once. `VP4D_EXPECT_ADAPTER` names
//! (a substring of) the adapter the run must use, `VP4D_EXPECT_API` its API
//! (`Vulkan`, `Gl`, ...); `VP4D_REQUIRE_GL=1` runs the parity tests a second
//! time on wgpu's GL backend, in a child process.
#![cfg(feature = "gpu")]

mod common;

use vp4d::coverage::{Backend, CoverageEngine, CoverageImage, CoverageOptions, GpuPath, Query};
use vp4d::plan::PlannerKind;
use vp4d::world::{DronePose, World};

fn gpu_engine(w: &World, scale: f64) -> Option<CoverageEngine> {
    common::gl::gpu_engine_on(w, scale, GpuPath::Compute)
}

fn cpu_engine(w: &World, scale: f64) -> CoverageEngine {
    CoverageEngine::new(w, CoverageOptions { render_scale: Some(scale), backend: Backend::Cpu, ..Default::default() })
        .unwrap()
}

fn corpus_world(exp: &str) -> World {
    vp4d::Scenario::load(common::corpus_dir().join(exp).join("seq.yaml")).unwrap().world
}

/// On the hop lattice: CPU and GPU agree whatever the lattice, and the hop
/// lattice keeps these checks as fast as they were.
fn bundled(name: &str) -> vp4d::Scenario {
    common::bundled_on_limits(name)
}

/// How far a GPU count may be from the CPU's, in render pixels: hardware
/// rasterisation snaps vertices to a sub-pixel grid (1/256 px on lavapipe),
/// so only centres within about that step of an edge can flip; their number
/// grows with the face's perimeter, about the square root of its area. (The
/// compute path differs only by f32 rounding, far less.)
fn face_bound(cpu: u32, gpu: u32) -> u64 {
    2 + (cpu.max(gpu) as f64).sqrt() as u64 / 4
}

/// Compares two runs of the same queries face by face; returns (pixels,
/// sum |diff|, views equal pixel for pixel).
fn compare(what: &str, queries: &[Query], cpu: &[CoverageImage], gpu: &[CoverageImage]) -> (u64, u64, usize) {
    let (mut total, mut diff, mut equal) = (0u64, 0u64, 0usize);
    for (k, (a, b)) in cpu.iter().zip(gpu).enumerate() {
        assert_eq!(a.pixel_weight(), b.pixel_weight());
        let mut view_diff = 0;
        for (g, (&p, &q)) in a.raw_counts().iter().zip(b.raw_counts()).enumerate() {
            let d = (p as i64 - q as i64).unsigned_abs();
            assert!(d <= face_bound(p, q), "{what}: query {k} {:?} face {g}: cpu {p} gpu {q}", queries[k]);
            total += p as u64;
            view_diff += d;
        }
        diff += view_diff;
        equal += (view_diff == 0) as usize;
    }
    (total, diff, equal)
}

#[test]
fn gpu_counts_match_the_cpu_on_every_corpus_scenario() {
    if !common::have_corpus() {
        return;
    }
    corpus_parity(GpuPath::Raster);
}

#[test]
fn gpu_counts_match_the_cpu_on_every_corpus_scenario_compute_path() {
    if !common::have_corpus() {
        return;
    }
    corpus_parity(GpuPath::Compute);
}

fn corpus_parity(path: GpuPath) {
    for exp in common::EXPERIMENTS {
        let w = corpus_world(exp);
        let Some(gpu) = common::gl::gpu_engine_on(&w, 0.1, path) else { return };
        let queries = common::random_queries(&w, 250, 0x6e1 ^ exp.len() as u64);
        let cpu = cpu_engine(&w, 0.1).query_many(&queries).unwrap();
        let got = gpu.query_many(&queries).unwrap();
        let (total, diff, equal) = compare(exp, &queries, &cpu, &got);
        eprintln!(
            "{exp} ({path:?}) on {}: {} views, {total} px, sum |gpu - cpu| = {diff} px ({:.4} %), {equal} views equal",
            gpu.backend(),
            queries.len(),
            100.0 * diff as f64 / total as f64
        );
        assert!(total > 10_000, "{exp}: the views see actors");
        // The compute path is the CPU's arithmetic in f32: nearly exact.
        let (share, equal_share) = if path == GpuPath::Compute { (1e-4, 0.98) } else { (1e-3, 0.5) };
        assert!(diff as f64 <= share * total as f64, "{exp} ({path:?}): {diff} of {total} px differ");
        assert!(equal as f64 >= equal_share * queries.len() as f64, "{exp} ({path:?}): {equal} views equal");
    }
}

const PATHS: [GpuPath; 2] = [GpuPath::Compute, GpuPath::Raster];

#[test]
fn gpu_counts_match_the_cpu_on_cylinders_meshes_and_other_scales() {
    for (name, scale, path) in [
        ("bottleneck.yaml", 0.1, GpuPath::Compute),
        ("bottleneck.yaml", 0.1, GpuPath::Raster),
        ("forest.yaml", 0.25, GpuPath::Compute),
        ("forest.yaml", 0.25, GpuPath::Raster),
        ("tiny.json", 0.1, GpuPath::Compute),
        ("tiny.json", 0.1, GpuPath::Raster),
        ("merge.yaml", 0.1, GpuPath::Compute),
        ("split.yaml", 0.02, GpuPath::Raster),
    ] {
        let w = bundled(name).world;
        let Some(gpu) = common::gl::gpu_engine_on(&w, scale, path) else { return };
        let queries = common::random_queries(&w, 60, 0xb0 ^ name.len() as u64);
        let cpu = cpu_engine(&w, scale).query_many(&queries).unwrap();
        let (total, diff, _) = compare(name, &queries, &cpu, &gpu.query_many(&queries).unwrap());
        assert!(diff as f64 <= 2e-3 * total as f64 + 4.0, "{name} at {scale} ({path:?}): {diff} of {total} px differ");
    }
}

#[test]
fn gpu_counts_do_not_depend_on_the_batch() {
    if !common::have_corpus() {
        return;
    }
    for path in PATHS {
        batch_independence(path);
    }
}

fn batch_independence(path: GpuPath) {
    let w = corpus_world("forest");
    let Some(gpu) = common::gl::gpu_engine_on(&w, 0.1, path) else { return };
    let queries = common::random_queries(&w, 90, 7);
    let all = gpu.query_many(&queries).unwrap();
    let mut pieces = Vec::new();
    for chunk in queries.chunks(13) {
        pieces.extend(gpu.query_many(chunk).unwrap());
    }
    assert_eq!(all, pieces);
    for (q, img) in queries.iter().zip(&all).take(5) {
        assert_eq!(&gpu.query(&q.camera, &q.pose, q.t).unwrap(), img);
    }
    // A second engine on the same device, and threads sharing one engine.
    let other = common::gl::gpu_engine_on(&w, 0.1, path).unwrap();
    assert_eq!(other.query_many(&queries).unwrap(), all);
    std::thread::scope(|s| {
        let handles: Vec<_> = (0..3).map(|_| s.spawn(|| gpu.query_many(&queries[..20]).unwrap())).collect();
        for h in handles {
            assert_eq!(h.join().unwrap(), all[..20]);
        }
    });
}

#[test]
fn views_of_different_sizes_share_a_batch() {
    if !common::have_corpus() {
        return;
    }
    for path in PATHS {
        mixed_sizes(path);
    }
}

fn mixed_sizes(path: GpuPath) {
    let w = corpus_world("split");
    let Some(gpu) = common::gl::gpu_engine_on(&w, 0.1, path) else { return };
    let mut queries = common::random_queries(&w, 40, 11);
    for (k, q) in queries.iter_mut().enumerate() {
        if k % 2 == 1 {
            q.camera = vp4d::world::Camera::new(1800.0, 3000, 2000, q.camera.tilt);
        }
    }
    let cpu = cpu_engine(&w, 0.1).query_many(&queries).unwrap();
    let got = gpu.query_many(&queries).unwrap();
    compare("mixed sizes", &queries, &cpu, &got);
    let alone: Vec<_> = queries.iter().map(|q| gpu.query(&q.camera, &q.pose, q.t).unwrap()).collect();
    assert_eq!(got, alone);
}

#[test]
fn a_gpu_camera_inside_a_wall_sees_nothing_and_errors_are_clear() {
    if !common::have_corpus() {
        return;
    }
    let w = corpus_world("corridor");
    let Some(gpu) = gpu_engine(&w, 0.1) else { return };
    let cam = w.drones()[0].camera;
    // Corridor walls are at y 10..19: a camera inside one sees its inside.
    let inside = gpu.query(&cam, &DronePose::new(5.5, 12.5, 2.0, 0.0), 0).unwrap();
    assert_eq!(inside.total_pixels(), 0.0);
    let e = gpu.query(&cam, &DronePose::new(f64::NAN, 1.0, 5.0, 0.0), 0).unwrap_err();
    assert_eq!(e.field(), "pose[0]");
    let opts =
        CoverageOptions { backend: Backend::Gpu, renderer: vp4d::coverage::Renderer::Reference, ..Default::default() };
    let e = CoverageEngine::new(&w, opts).unwrap_err();
    assert_eq!((e.kind(), e.field()), (vp4d::ErrorKind::Invalid, "renderer"));
}

#[test]
fn auto_does_not_pick_a_software_adapter() {
    if !common::have_corpus() {
        return;
    }
    let w = corpus_world("split");
    let Some(gpu) = gpu_engine(&w, 0.1) else { return };
    let auto = CoverageEngine::new(&w, CoverageOptions::default()).unwrap();
    if gpu.backend().device_type.as_deref() == Some("Cpu") {
        assert_eq!(auto.backend().backend, Backend::Cpu, "auto chose {}", auto.backend());
    } else {
        assert_eq!(auto.backend(), gpu.backend());
    }
}

/// The bundled split world cut to its first `steps` steps and `drones`
/// drones: the same set, actors and cameras, with fewer views to render.
/// (Its whole sequential plan renders for 135 s on lavapipe, and the test
/// runs on Vulkan and on GL: a third of the GPU tests' time in CI.)
fn split_cut(steps: usize, drones: usize) -> vp4d::Scenario {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenarios");
    let text =
        std::fs::read_to_string(format!("{dir}/split.yaml")).unwrap().replace("motion: dynamic", "motion: limits");
    let mut v: serde_json::Value = serde_saphyr::from_str(&text).unwrap();
    v["time"]["horizon"] = steps.into();
    for actor in v["actors"].as_array_mut().unwrap() {
        actor["trajectory"].as_array_mut().unwrap().truncate(steps);
    }
    v["drones"].as_array_mut().unwrap().truncate(drones);
    let s = vp4d::Scenario::from_text(&v.to_string(), vp4d::scenario::Format::Json, std::path::Path::new(dir)).unwrap();
    assert_eq!((s.world.time().horizon, s.world.drones().len()), (steps, drones));
    s
}

#[test]
fn a_plan_on_the_gpu_equals_the_plan_on_the_cpu() {
    for (name, s, scale, planner, path) in [
        ("tiny.json", bundled("tiny.json"), 0.05, PlannerKind::Sequential, GpuPath::Compute),
        ("tiny.json", bundled("tiny.json"), 0.05, PlannerKind::Sequential, GpuPath::Raster),
        ("split, 6 steps, 2 drones", split_cut(6, 2), 0.05, PlannerKind::Sequential, GpuPath::Compute),
        ("split.yaml", bundled("split.yaml"), 0.05, PlannerKind::Formation, GpuPath::Raster),
    ] {
        if gpu_engine(&s.world, scale).is_none() {
            return;
        }
        let mut settings = vp4d::setup::plan_settings(&s).unwrap();
        settings.planner = planner;
        settings.coverage.render_scale = Some(scale);
        settings.coverage.backend = Backend::Cpu;
        let cpu = vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap().unwrap();
        settings.coverage.backend = Backend::Gpu;
        settings.coverage.gpu_path = path;
        let gpu = vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap().unwrap();
        assert_eq!(cpu.trajectories, gpu.trajectories, "{name} {planner:?} ({path:?}): the plans differ");
        let (a, b) = (cpu.evaluation.mean_view_reward, gpu.evaluation.mean_view_reward);
        assert!((a - b).abs() <= 1e-3 * a, "{name} {planner:?}: reward {a} vs {b}");
    }
}

/// The bundled split world with 800 x 600 cameras (focal 500 px: the same
/// field of view as its 4000 x 3000 ones), as YAML: render scale 1 at a
/// size whose 48-view batches take seconds, not minutes, on a software GL
/// (llvmpipe renders a 4000 x 3000 batch of 48 for about 4 minutes on a
/// loaded 2-core machine), still long enough for threads to queue on the
/// device.
fn split_with_small_cameras() -> String {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenarios/split.yaml")).unwrap();
    let (big, small) =
        ("camera: {focal_px: 2500.0, width: 4000, height: 3000,", "camera: {focal_px: 500.0, width: 800, height: 600,");
    assert_eq!(text.matches(big).count(), 4, "split.yaml's four cameras");
    text.replace(big, small)
}

/// GPU engines made, queried and dropped on 4 threads at once, at render
/// scales 1 and 0.3 and on both paths: on GL (wgpu's one context, which
/// vp4d serialises) every call must succeed, and every result must equal
/// the CPU's within the GPU's tolerance and the same query alone on one
/// thread exactly.
#[test]
fn gpu_engines_on_four_threads_at_once_equal_the_cpu() {
    let dir = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenarios"));
    let w = vp4d::Scenario::from_text(&split_with_small_cameras(), vp4d::scenario::Format::Yaml, dir).unwrap().world;
    let Some(probe) = gpu_engine(&w, 0.3) else { return };
    eprintln!("4 threads on {}", probe.backend());
    drop(probe);
    const SCALES: [f64; 2] = [1.0, 0.3];
    let queries = common::random_queries(&w, 16, 0x4711);
    let cpu: Vec<Vec<CoverageImage>> =
        SCALES.iter().map(|&s| cpu_engine(&w, s).query_many(&queries).unwrap()).collect();
    let started = std::time::Instant::now();
    // Per engine: its scale's index, its path, its single views, its batch.
    type Run = (usize, GpuPath, Vec<CoverageImage>, Vec<CoverageImage>);
    let results: Vec<Vec<Run>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..4)
            .map(|k| {
                let (w, queries) = (&w, &queries);
                s.spawn(move || {
                    let mut out = Vec::new();
                    for round in 0..2 {
                        for i in 0..SCALES.len() {
                            // Threads start at different scales and paths:
                            // engines of each kind are made, used and
                            // dropped while the others query.
                            let si = (i + k) % SCALES.len();
                            let path = PATHS[(k + round) % PATHS.len()];
                            let gpu = common::gl::gpu_engine_on(w, SCALES[si], path).expect("a GPU engine");
                            let singles: Vec<_> = queries[..4]
                                .iter()
                                .map(|q| gpu.query(&q.camera, &q.pose, q.t).expect("a single view"))
                                .collect();
                            let batch = gpu.query_many(queries).expect("a batch");
                            out.push((si, path, singles, batch));
                        }
                    }
                    out
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().expect("no thread panicked")).collect()
    });
    eprintln!("4 threads x 2 rounds x 2 scales: {:.1} s", started.elapsed().as_secs_f64());
    let mut alone = std::collections::HashMap::new();
    for (si, path, singles, batch) in results.into_iter().flatten() {
        let what = format!("scale {} ({path:?}) on 4 threads", SCALES[si]);
        let (total, diff, _) = compare(&what, &queries, &cpu[si], &batch);
        let share = if path == GpuPath::Compute { 1e-4 } else { 1e-3 };
        assert!(diff as f64 <= share * total as f64 + 4.0, "{what}: {diff} of {total} px differ");
        assert_eq!(singles, batch[..4], "{what}: single views differ from the batch");
        // The same engine kind on one thread, once, gives the same counts.
        let reference = alone
            .entry((si, path == GpuPath::Raster))
            .or_insert_with(|| common::gl::gpu_engine_on(&w, SCALES[si], path).unwrap().query_many(&queries).unwrap());
        assert_eq!(&batch, reference, "{what}: differs from the same batch on one thread");
    }
}

/// tests/c/gpu_threads.c: a C host that makes GPU engines
/// (`VP4D_BACKEND_GPU`) on 4 threads and queries single views and 48-view
/// batches at render scales 1 and 0.3 (of the split world with 800 x 600
/// cameras), on wgpu's GL backend (what a DCC tool on a machine without
/// Vulkan gets). It must exit 0, with no call failed (no
/// `VP4D_STATUS_PANIC`, nothing on stderr from a panic) and every result
/// equal to a CPU engine's within the GPU's tolerance. Skips without a GL
/// adapter unless `VP4D_REQUIRE_GL=1` or `VP4D_REQUIRE_GPU=1`. (Before
/// vp4d serialised GL, 4 of its 48 calls failed with `VP4D_STATUS_PANIC`,
/// "Could not lock adapter context"; with 4000 x 3000 cameras the process
/// aborted.)
#[test]
fn a_c_host_with_gpu_engines_on_four_threads_on_gl_does_not_abort() {
    let libs = common::lib_dir();
    let dir = tempfile::tempdir().unwrap();
    let exe = dir.path().join("gpu_threads");
    let rpath = format!("-Wl,-rpath,{}", libs.display());
    common::cc::compile("gpu_threads.c", &exe, &["-L", libs.to_str().unwrap(), "-lvp4d", &rpath]);
    let scenario = dir.path().join("split-small-cameras.yaml");
    std::fs::write(&scenario, split_with_small_cameras()).unwrap();
    let mut cmd = std::process::Command::new(&exe);
    cmd.arg(&scenario).env("LD_LIBRARY_PATH", &libs).env("WGPU_BACKEND", "gl").env_remove("VP4D_GPU");
    // VP4D_GPU_ADAPTER picks the GL adapter the run expects, if it names one.
    match std::env::var("VP4D_EXPECT_ADAPTER") {
        Ok(want) => cmd.env("VP4D_GPU_ADAPTER", want),
        Err(_) => cmd.env_remove("VP4D_GPU_ADAPTER"),
    };
    let started = std::time::Instant::now();
    let out = cmd.output().unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    let required = ["VP4D_REQUIRE_GL", "VP4D_REQUIRE_GPU"].iter().any(|v| std::env::var(v).as_deref() == Ok("1"));
    if out.status.code() == Some(3) && !required {
        common::skip_note(&format!(
            "skipped the 4-thread C host: no GL adapter here (VP4D_REQUIRE_GL=1 requires one): {}",
            stderr.trim()
        ));
        return;
    }
    eprintln!("{stdout}({:.1} s)", started.elapsed().as_secs_f64());
    assert!(out.status.success(), "the C host failed ({}):\n{stdout}\n{stderr}", out.status);
    assert!(stdout.contains("all GPU thread checks passed"), "{stdout}\n{stderr}");
    let backend = stdout.lines().find_map(|l| l.strip_prefix("backend ")).unwrap();
    assert!(backend.ends_with(", Gl)"), "the C host ran on {backend}, not on GL");
    assert!(stdout.contains(" failed=0 panics=0 "), "{stdout}");
    for bad in ["panicked", "GPU error", "backtrace"] {
        assert!(!stderr.contains(bad), "the C host's stderr has {bad:?}:\n{stderr}");
    }
}

#[test]
fn the_gl_backend_passes_the_same_tests() {
    // No corpus check here: the corpus tests among these skip themselves.
    // These tests exactly, each of which must run and pass.
    common::gl::run_on_gl(
        "the GPU tests",
        &[
            "gpu_counts_match_the_cpu_on_every_corpus_scenario",
            "gpu_counts_match_the_cpu_on_every_corpus_scenario_compute_path",
            "gpu_counts_match_the_cpu_on_cylinders_meshes_and_other_scales",
            "gpu_counts_do_not_depend_on_the_batch",
            "views_of_different_sizes_share_a_batch",
            "a_plan_on_the_gpu_equals_the_plan_on_the_cpu",
            "gpu_engines_on_four_threads_at_once_equal_the_cpu",
        ],
    );
}

#[test]
fn the_child_run_check_fails_for_the_reasons_it_names() {
    let tests = ["a", "b"];
    let ok = "running 2 tests\ntest a ... ok\ntest b ... ok\n\ntest result: ok. 2 passed; 0 failed; 0 ignored; 0 measured; 9 filtered out; finished in 0.1s\n";
    assert_eq!(common::gl::child_run_passed(ok, &tests), Ok(()));
    let one = "running 1 test\ntest a ... ok\n\ntest result: ok. 1 passed; 0 failed; 0 ignored; 0 measured; 10 filtered out\n";
    assert_eq!(common::gl::child_run_passed(one, &tests), Err("b did not run".into()));
    let ignored = ok
        .replace("test b ... ok", "test b ... ignored")
        .replace("2 passed; 0 failed; 0 ignored", "1 passed; 0 failed; 1 ignored");
    assert_eq!(common::gl::child_run_passed(&ignored, &tests), Err("b: ignored".into()));
    let failed = ok.replace("test b ... ok", "test b ... FAILED");
    assert_eq!(common::gl::child_run_passed(&failed, &tests), Err("b: FAILED".into()));
    let extra = ok.replace("test b ... ok", "test b ... ok\ntest c ... ok");
    assert_eq!(common::gl::child_run_passed(&extra, &tests), Err("c ran, which was not asked for".into()));
    let miscount = ok.replace("2 passed", "6 passed");
    assert!(common::gl::child_run_passed(&miscount, &tests).unwrap_err().contains("expected ok. 2 passed"));
    assert!(
        common::gl::child_run_passed("test a ... ok\ntest b ... ok\n", &tests)
            .unwrap_err()
            .contains("no `test result:`")
    );
}

/// A skinned character (the Khronos CesiumMan, in body parts, walking a
/// path in `examples/characters/walk.yaml`) on both GPU paths: its
/// deformed triangles of every step reach the GPU like the CPU's.
#[test]
fn gpu_counts_match_the_cpu_on_a_skinned_character() {
    let walk = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/characters/walk.yaml");
    if common::khronos_assets().is_none() {
        return;
    }
    let w = vp4d::Scenario::load(walk).unwrap().world;
    assert!(w.actors()[0].deforms());
    for path in PATHS {
        let Some(gpu) = common::gl::gpu_engine_on(&w, 0.1, path) else { return };
        let queries = common::random_queries(&w, 80, 0x5c1a);
        let cpu = cpu_engine(&w, 0.1).query_many(&queries).unwrap();
        let (total, diff, _) = compare("walk", &queries, &cpu, &gpu.query_many(&queries).unwrap());
        assert!(total > 5_000, "the views see the character ({total} px)");
        assert!(diff as f64 <= 2e-3 * total as f64 + 4.0, "walk ({path:?}): {diff} of {total} px differ");
    }
}
