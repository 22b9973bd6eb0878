//! The C harness (tests/c/harness.c) against the checked-in header, linked
//! statically and dynamically, under valgrind when it is installed (CI
//! installs it); its plan and its smoothing of that plan must equal the Rust
//! plan and smoothing of the same scenario.

mod common;

/// What the harness prints when every check passed.
const SUCCESS: &str = "all C ABI checks passed";

use std::path::Path;
use std::process::Command;

/// The scenario's world and its sequential plan, as the harness plans it.
fn rust_plan(scenario: &Path) -> (vp4d::world::World, vp4d::plan::Plan) {
    use vp4d::plan::PlannerKind;
    let s = vp4d::Scenario::load(scenario).unwrap();
    let mut settings = vp4d::setup::plan_settings(&s).unwrap();
    settings.planner = PlannerKind::Sequential;
    let p = vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap().unwrap();
    (s.world, p)
}

/// The harness's plan output, as the Rust API computes it.
fn rust_plan_lines(p: &vp4d::plan::Plan) -> String {
    let mut out = String::new();
    for (t, r) in p.evaluation.view_reward_per_step.iter().enumerate() {
        out += &format!("reward {t} {}\n", c_float(*r));
    }
    for tr in &p.trajectories {
        for (t, q) in tr.poses.iter().enumerate() {
            out += &format!(
                "pose {} {t} {} {} {} {}\n",
                tr.drone,
                c_float(q.x),
                c_float(q.y),
                c_float(q.z),
                c_float(q.yaw)
            );
        }
    }
    out
}

/// The harness's smoothing output (`knot K TIME`, then `smooth DRONE T X Y
/// Z YAW PITCH VX VY VZ` at 20 Hz), as the Rust API computes it: the plan
/// smoothed within the limits the harness passes in its vp4d_smooth_desc
/// (5 m/s, 4 m/s^2, 3 rad/s), the other settings the defaults.
fn rust_smooth_lines(world: &vp4d::world::World, p: &vp4d::plan::Plan) -> String {
    use vp4d::flight::smooth::{DEFAULT_SAMPLE_RATE, LimitOverrides, SmoothSettings, smooth};
    let settings = SmoothSettings {
        limits: LimitOverrides { max_speed: Some(5.0), max_acceleration: Some(4.0), max_yaw_rate: Some(3.0) },
        ..Default::default()
    };
    let sm = smooth(world, &p.trajectories, &settings).unwrap();
    assert!(sm.is_clear(), "the harness expects this plan to smooth clear");
    let mut out = String::new();
    for (k, t) in sm.knot_times.iter().enumerate() {
        out += &format!("knot {k} {}\n", c_float(*t));
    }
    for (d, tr) in sm.trajectories.iter().enumerate() {
        for q in tr.samples(DEFAULT_SAMPLE_RATE).unwrap() {
            out += &format!(
                "smooth {d} {}\n",
                [q.t, q.x, q.y, q.z, q.yaw, q.pitch, q.vx, q.vy, q.vz].map(c_float).join(" ")
            );
        }
    }
    out
}

/// What the harness should expect of the GPU backend (what the Rust API
/// does), and the counts it should print: the same queries through Rust.
fn rust_gpu_lines(scenario: &Path) -> (&'static str, String) {
    use vp4d::coverage::{Backend, CoverageEngine, CoverageOptions};
    let w = vp4d::Scenario::load(scenario).unwrap().world;
    let engine = match CoverageEngine::new(&w, CoverageOptions { backend: Backend::Gpu, ..Default::default() }) {
        Ok(e) => e,
        Err(e) => {
            assert_eq!(e.kind(), vp4d::ErrorKind::Unsupported, "{e}");
            return ("unsupported", String::new());
        }
    };
    let pose = vp4d::world::DronePose::new(15.5, 1.5, 5.0, std::f64::consts::FRAC_PI_2);
    let mut out = String::new();
    for t in 0..3 {
        let img = engine.query(&w.drones()[0].camera, &pose, t).unwrap();
        for f in img.faces().filter(|f| f.pixels > 0.0) {
            out += &format!("gpu {t} {} {} {}\n", f.actor, f.face, c_float(f.pixels));
        }
    }
    ("ok", out)
}

/// The harness's `motion STEPS MEAN` line: the view search on the corpus
/// world moved to the dynamic lattice (`World::with_motion`), on the CPU.
fn rust_motion_line(scenario: &Path) -> String {
    use vp4d::plan::PlannerKind;
    use vp4d::world::MotionModel;
    let s = vp4d::Scenario::load(scenario).unwrap();
    assert_eq!(s.world.lattice().motion, MotionModel::OneCell, "the file's own lattice is another");
    let moved = vp4d::Scenario { world: s.world.with_motion(MotionModel::Dynamic), ..s };
    let mut settings = vp4d::setup::plan_settings_with(&moved, PlannerKind::ViewSearch);
    settings.coverage.backend = vp4d::coverage::Backend::Cpu;
    let p = vp4d::plan::run(&moved.world, &settings, &mut |_| true).unwrap().unwrap();
    format!("motion {} {}\n", p.evaluation.view_reward_per_step.len(), c_float(p.evaluation.mean_view_reward))
}

/// The harness's `simulate MODE STEPS MEAN COLLISIONS VIOLATIONS` lines:
/// the view search at render scale 0.05 on the CPU, the actors 0.5 m off
/// their script (seed 7), offline and then receding over 3 steps without a
/// tick budget, as `vp4d_simulate` runs them.
fn rust_simulate_lines(scenario: &Path) -> String {
    use vp4d::live::simulate::{Mode, SimulationSettings, simulate};
    use vp4d::plan::PlannerKind;
    let s = vp4d::Scenario::load(scenario).unwrap();
    let mut out = String::new();
    for mode in [Mode::Offline, Mode::Receding] {
        let mut st = SimulationSettings::new(&s.world, mode);
        st.plan = vp4d::setup::plan_settings_with(&s, PlannerKind::ViewSearch);
        st.plan.coverage.render_scale = Some(0.05);
        st.plan.coverage.backend = vp4d::coverage::Backend::Cpu;
        (st.deviation, st.seed, st.horizon, st.budget) = (0.5, 7, 3, None);
        let sim = simulate(&s.world, &st, &mut |_| true).unwrap().unwrap();
        out += &format!(
            "simulate {} {} {} {} {}\n",
            mode.name(),
            sim.realized.view_reward_per_step.len(),
            c_float(sim.realized.mean_view_reward),
            sim.realized.collisions,
            sim.actor_safety_violations
        );
    }
    out
}

/// C's `%.17g`, which round-trips a double: compare the values, not the text.
fn c_float(v: f64) -> String {
    format!("{v:e}")
}

/// The lines of a normalised text whose first word is one of `kinds`.
fn section(text: &str, kinds: &[&str]) -> String {
    text.lines().filter(|l| kinds.contains(&l.split(' ').next().unwrap_or(""))).map(|l| format!("{l}\n")).collect()
}

/// Asserts that the harness's output `got` (normalised) holds exactly the
/// expected plan and smoothing sections, naming the first differing line.
fn assert_output(label: &str, got: &str, plan: &str, smooth: &str) {
    for (what, kinds, want) in [("plan", &["reward", "pose"][..], plan), ("smoothing", &["knot", "smooth"][..], smooth)]
    {
        let have = section(got, kinds);
        if have != want {
            let first = have
                .lines()
                .zip(want.lines())
                .position(|(a, b)| a != b)
                .unwrap_or(have.lines().count().min(want.lines().count()));
            panic!(
                "{label}: the C {what} differs from the Rust {what} at line {first} (C {} lines, Rust {}):\n  \
                 C:    {}\n  Rust: {}",
                have.lines().count(),
                want.lines().count(),
                have.lines().nth(first).unwrap_or("(none)"),
                want.lines().nth(first).unwrap_or("(none)")
            );
        }
    }
    let stray: Vec<&str> = got
        .lines()
        .filter(|l| !["reward", "pose", "knot", "smooth"].contains(&l.split(' ').next().unwrap_or("")))
        .collect();
    assert!(stray.is_empty(), "{label}: unexpected lines in the harness output: {stray:?}");
}

fn normalise(text: &str) -> String {
    text.lines()
        .map(|l| {
            l.split(' ')
                .map(|w| w.parse::<f64>().map(c_float).unwrap_or_else(|_| w.to_string()))
                .collect::<Vec<_>>()
                .join(" ")
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

#[test]
fn the_c_harness_passes_linked_both_ways_and_matches_rust() {
    if !common::have_corpus() {
        return;
    }
    let libs = common::lib_dir();
    let dir = tempfile::tempdir().unwrap();
    let scenario = common::corpus_dir().join("split/seq.yaml");
    let (world, plan) = rust_plan(&scenario);
    let expected_plan = normalise(&rust_plan_lines(&plan));
    let expected_smooth = normalise(&rust_smooth_lines(&world, &plan));
    let (stat, dynamic) = (dir.path().join("harness_static"), dir.path().join("harness_dynamic"));
    common::cc::compile("harness.c", &stat, &[libs.join("libvp4d.a").to_str().unwrap()]);
    let rpath = format!("-Wl,-rpath,{}", libs.display());
    common::cc::compile("harness.c", &dynamic, &["-L", libs.to_str().unwrap(), "-lvp4d", &rpath]);
    let (gpu_mode, gpu_expected) = rust_gpu_lines(&scenario);
    let motion_expected = rust_motion_line(&scenario);
    let simulate_expected = rust_simulate_lines(&scenario);
    // A copy of the glTF street in the temporary folder (the harness writes
    // a truncated copy beside it).
    let scene = dir.path().join("street.glb");
    std::fs::copy(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/street.glb"), &scene).unwrap();
    for exe in [&stat, &dynamic] {
        let out = dir.path().join("plan.txt");
        let stdout = common::cc::run(
            Command::new(exe)
                .env("LD_LIBRARY_PATH", &libs)
                .env("VP4D_HARNESS_GPU", gpu_mode)
                .env("VP4D_HARNESS_SCENE", &scene)
                .arg(&scenario)
                .arg(&out),
            SUCCESS,
        );
        let got = normalise(&std::fs::read_to_string(&out).unwrap());
        assert_output(&exe.display().to_string(), &got, &expected_plan, &expected_smooth);
        let motion_got: String =
            stdout.lines().filter(|l| l.starts_with("motion ")).map(|l| format!("{l}\n")).collect();
        assert_eq!(
            normalise(&motion_got),
            normalise(&motion_expected),
            "{}: C's VP4D_MOTION_DYNAMIC plan",
            exe.display()
        );
        let simulate_got: String =
            stdout.lines().filter(|l| l.starts_with("simulate ")).map(|l| format!("{l}\n")).collect();
        assert_eq!(normalise(&simulate_got), normalise(&simulate_expected), "{}: C's simulations", exe.display());
        let gpu_got: String = stdout.lines().filter(|l| l.starts_with("gpu ")).map(|l| format!("{l}\n")).collect();
        assert_eq!(normalise(&gpu_got), normalise(&gpu_expected), "{}: C GPU counts differ from Rust's", exe.display());
    }
    // Memory errors and leaks: valgrind, when present (CI installs it).
    if let Some(mut valgrind) = common::cc::valgrind("the harness") {
        let out = dir.path().join("plan-valgrind.txt");
        // Off the GPU: loading a Vulkan driver under valgrind reports the
        // driver's and the loader's own errors.
        common::cc::run(
            valgrind
                .env("LD_LIBRARY_PATH", &libs)
                .env("VP4D_GPU", "off")
                .env("VP4D_HARNESS_SCENE", &scene)
                .arg(&dynamic)
                .arg(&scenario)
                .arg(&out),
            SUCCESS,
        );
        let got = normalise(&std::fs::read_to_string(&out).unwrap());
        assert_output("under valgrind", &got, &expected_plan, &expected_smooth);
    }
}

/// The text of `vp4d_last_error_message()`.
fn last_error() -> String {
    let p = vp4d::ffi::vp4d_last_error_message();
    // SAFETY: vp4d_last_error_message returns a NUL-terminated string that
    // stays valid until the next vp4d call on this thread; it is copied here
    // before any.
    unsafe { std::ffi::CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

/// The argument checks of src/ffi, from Rust: each failure has its status,
/// names the argument (and the value), and leaves the outputs untouched.
/// Cases a C caller could only write with undefined behaviour of its own
/// (a misaligned pointer) live here rather than in the harness.
#[test]
fn argument_checks_name_the_argument_and_leave_outputs_alone() {
    if !common::have_corpus() {
        return;
    }
    use std::ptr::{null, null_mut};
    use vp4d::ffi::*;
    let path = std::ffi::CString::new(common::corpus_dir().join("split/seq.yaml").to_str().unwrap()).unwrap();
    let mut world: *mut vp4d_world = null_mut();
    // SAFETY: `path` is a NUL-terminated string and `world` a writable
    // pointer, both alive for the call.
    let status = unsafe { vp4d_world_load(path.as_ptr(), &mut world) };
    assert_eq!(status, VP4D_STATUS_OK);

    // SAFETY: the NULL `text` is refused before any access; `world` is a
    // writable pointer.
    let status = unsafe { vp4d_world_load_from_memory(null(), 0, VP4D_FORMAT_YAML, &mut world) };
    assert_eq!(status, VP4D_STATUS_NULL_ARGUMENT);
    assert_eq!(last_error(), "text is NULL");
    assert!(!world.is_null(), "out untouched");

    // struct_size too small: the argument, its value and the type are named.
    let mut info = vp4d_world_info { struct_size: 8, actors: 77, ..Default::default() };
    // SAFETY: `world` is a live handle, `info` a writable struct.
    let status = unsafe { vp4d_world_get_info(world, &mut info) };
    assert_eq!(status, VP4D_STATUS_INVALID_ARGUMENT);
    assert_eq!(last_error(), "info.struct_size = 8: expected at least 48 (set it to sizeof(vp4d_world_info))");
    assert_eq!(info.actors, 77, "nothing written on failure");
    // A misaligned pointer is refused, not dereferenced.
    let mut raw = [0u64; 8];
    let misaligned = (raw.as_mut_ptr() as *mut u8).wrapping_add(4) as *mut vp4d_world_info;
    // SAFETY: `world` is live; `misaligned` points into `raw` with room for
    // the struct, and vp4d must reject it before any access.
    let status = unsafe { vp4d_world_get_info(world, misaligned) };
    assert_eq!(status, VP4D_STATUS_INVALID_ARGUMENT);
    assert!(
        last_error().starts_with("info = 0x") && last_error().ends_with(": not aligned to 8 bytes"),
        "{}",
        last_error()
    );
    assert_eq!(raw, [0u64; 8]);
    // SAFETY: the NULL world is refused; `info` is a writable struct.
    let status = unsafe { vp4d_world_get_info(null(), &mut info) };
    assert_eq!(status, VP4D_STATUS_NULL_ARGUMENT);
    assert_eq!(last_error(), "world is NULL");

    // An optional desc: NULL means the defaults, a bad struct_size is named.
    let mut engine: *mut vp4d_coverage = null_mut();
    let mut desc =
        vp4d_coverage_desc { struct_size: 4, backend: VP4D_BACKEND_CPU, threads: 0, reserved: 0, render_scale: 0.0 };
    // SAFETY: a live world, an initialised desc, a writable out.
    let status = unsafe { vp4d_coverage_new(world, &desc, &mut engine) };
    assert_eq!(status, VP4D_STATUS_INVALID_ARGUMENT);
    assert_eq!(last_error(), "desc.struct_size = 4: expected at least 24 (set it to sizeof(vp4d_coverage_desc))");
    assert!(engine.is_null());
    desc.struct_size = std::mem::size_of::<vp4d_coverage_desc>() as u32;
    // SAFETY: as above.
    let status = unsafe { vp4d_coverage_new(world, &desc, &mut engine) };
    assert_eq!(status, VP4D_STATUS_OK);

    // Output buffers: NULL is a buffer of capacity 0; the length is reported.
    let pose = vp4d_pose { x: 15.5, y: 1.5, z: 5.0, yaw: std::f64::consts::FRAC_PI_2 };
    let mut len = 0usize;
    // SAFETY: a live engine, an initialised pose, a NULL buffer with a
    // capacity of 0, a writable len.
    let status = unsafe { vp4d_coverage_query(engine, 0, 0, &pose, null_mut(), 0, &mut len) };
    assert_eq!(status, VP4D_STATUS_BUFFER_TOO_SMALL);
    assert!(len > 0);
    assert_eq!(last_error(), format!("out holds 0 records, {len} are needed"));
    // Input arrays: NULL is fine with a length of 0, named otherwise.
    // SAFETY: NULL arrays with n = 0, a NULL buffer of capacity 0, a writable len.
    let status = unsafe { vp4d_coverage_query_batch(engine, 0, null(), null(), 0, null_mut(), 0, &mut len) };
    assert_eq!(status, VP4D_STATUS_OK);
    assert_eq!(len, 0);
    let steps = [0u32, 1];
    // SAFETY: NULL poses with n = 2 (must be refused), `steps` has 2 elements.
    let status = unsafe { vp4d_coverage_query_batch(engine, 0, null(), steps.as_ptr(), 2, null_mut(), 0, &mut len) };
    assert_eq!(status, VP4D_STATUS_NULL_ARGUMENT);
    assert_eq!(last_error(), "poses is NULL");
    let mut pixels = [0.0f64; 3];
    let poses = [pose, pose];
    // SAFETY: 2 poses and 2 steps; `pixels` has room for 3 doubles, as said.
    let status = unsafe {
        vp4d_coverage_query_batch(engine, 0, poses.as_ptr(), steps.as_ptr(), 2, pixels.as_mut_ptr(), 3, &mut len)
    };
    assert_eq!(status, VP4D_STATUS_BUFFER_TOO_SMALL);
    assert_eq!(last_error(), "pixels holds 3 values, 48 are needed");
    assert_eq!((len, pixels), (48, [0.0; 3]));
    let mut name = [0 as std::ffi::c_char; 2];
    // SAFETY: a live engine, a 2-byte buffer, a writable len.
    let status = unsafe { vp4d_coverage_get_backend_name(engine, name.as_mut_ptr(), 2, &mut len) };
    assert_eq!(status, VP4D_STATUS_BUFFER_TOO_SMALL);
    assert_eq!(last_error(), "buf holds 2 bytes, 4 are needed");
    assert_eq!((len, name), (4, [0; 2]));

    // A builder's heights may be NULL (a flat map), and an actor's poses
    // when it has none.
    let mut desc = common::abi::desc_init(vp4d_world_builder_desc_init);
    (desc.map_nx, desc.map_ny, desc.steps) = (2, 2, 1);
    let mut builder: *mut vp4d_world_builder = null_mut();
    // SAFETY: an initialised desc, a writable out.
    let status = unsafe { vp4d_world_builder_new(&desc, &mut builder) };
    assert_eq!(status, VP4D_STATUS_OK);
    let mut actor = common::abi::desc_init(vp4d_actor_desc_init);
    // SAFETY: a live builder used by this thread alone, an initialised desc
    // with NULL poses and 0 steps, then with 1 step (must be refused).
    unsafe {
        assert_eq!(vp4d_world_builder_add_actor(builder, &actor), VP4D_STATUS_OK);
        actor.steps = 1;
        assert_eq!(vp4d_world_builder_add_actor(builder, &actor), VP4D_STATUS_NULL_ARGUMENT);
    }
    assert_eq!(last_error(), "desc.poses is NULL");

    // SAFETY: each handle is live, freed once, and not used afterwards.
    unsafe {
        vp4d_world_builder_free(builder);
        vp4d_coverage_free(engine);
        vp4d_world_free(world);
    }
}
