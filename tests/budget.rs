//! The memory budget (issue 18): work whose memory would exceed it is
//! refused before anything is allocated, with an error (`TooLarge`, C
//! `VP4D_STATUS_TOO_LARGE`) that names the field and the estimate.
//!
//! The oracle for "before allocating" is the allocator itself: this test
//! binary counts every byte it allocates, so a refusal can be shown to have
//! allocated next to nothing, and an estimate can be compared with the peak
//! that the same run really reaches. The CLI case runs under `ulimit -v`, so
//! a large allocation would abort the process instead of passing.
//!
//! The budget is process-wide: every test here holds [`LOCK`].

mod common;
#[path = "common/gltf_writer.rs"]
mod gltf_writer;

use gltf_writer::{Gltf, TETRA, TETRA_TRIS, TRIANGLES};

use std::alloc::{GlobalAlloc, Layout, System};
use std::ffi::CStr;
use std::path::Path;
use std::process::Command;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use vp4d::budget::{self, DEFAULT_MEMORY_BUDGET};
use vp4d::coverage::{CoverageEngine, CoverageOptions, Query};
use vp4d::plan::{PlanSettings, PlannerKind};
use vp4d::world::{
    ActorShape, ActorSpec, BoxFaces, Camera, Drone, DronePose, HeightMap, LatticeSpec, MotionLimits, MotionModel,
    Pose2, StartHeading, TimeGrid, TrajectoryExtend, World,
};
use vp4d::{ErrorKind, Scenario};

/// Counts the bytes live and the peak since the last [`reset_peak`].
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grew(n: usize) {
    let now = LIVE.fetch_add(n, Ordering::Relaxed) + n;
    PEAK.fetch_max(now, Ordering::Relaxed);
}

// SAFETY: every call forwards to the system allocator with the same layout
// and pointer; the counters are atomics and never allocate.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's layout contract is System's.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as for `alloc`.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from this allocator (System) with `layout`.
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: `ptr` came from System with `layout`; the caller promises
        // a valid `new_size`.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
            grew(new_size);
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// The peak of live bytes above the live bytes now, from here on.
fn reset_peak() -> usize {
    let now = LIVE.load(Ordering::Relaxed);
    PEAK.store(now, Ordering::Relaxed);
    now
}

fn peak_since(base: usize) -> usize {
    PEAK.load(Ordering::Relaxed).saturating_sub(base)
}

static LOCK: Mutex<()> = Mutex::new(());

fn lock() -> std::sync::MutexGuard<'static, ()> {
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

/// A flat test world: `nx` x `nx` cells, one actor held in the middle,
/// drones in rows of 8 beside it.
struct Spec {
    nx: usize,
    cell: f64,
    headings: u32,
    horizon: usize,
    drones: usize,
    camera: (u32, u32),
    /// `None`: one-cell moves; else moves from these limits.
    limits: Option<MotionLimits>,
    actor: ActorShape,
}

impl Spec {
    fn new(nx: usize, cell: f64, headings: u32, horizon: usize) -> Spec {
        Spec {
            nx,
            cell,
            headings,
            horizon,
            drones: 1,
            camera: (64, 48),
            limits: None,
            actor: ActorShape::Box { length: 0.5, width: 0.6, height: 1.8, faces: BoxFaces::Sides },
        }
    }

    fn build(self) -> World {
        let side = self.nx as f64 * self.cell;
        let (w, h) = self.camera;
        let mut b = World::builder(
            HeightMap::flat(self.nx, self.nx, self.cell).unwrap(),
            TimeGrid { horizon: self.horizon, step: 1.0 },
        )
        .lattice(LatticeSpec {
            headings: self.headings,
            heading_zero_yaw: 0.0,
            start_heading: StartHeading::Nearest,
            motion: if self.limits.is_some() { MotionModel::Limits } else { MotionModel::OneCell },
        })
        .render_scale(1.0)
        .actor(ActorSpec {
            name: None,
            shape: self.actor,
            trajectory: vec![Pose2::new(side / 2.0, side / 2.0, 0.0)],
            extend: TrajectoryExtend::HoldLast,
            safety_radius: 0.0,
            placements: None,
        });
        for d in 0..self.drones {
            let x = side / 2.0 + self.cell * ((d % 8) as f64 - 3.5);
            b = b.drone(Drone {
                name: String::new(),
                start: DronePose::new(x, side / 2.0 - 3.0 - self.cell * (d / 8) as f64, 5.0, 1.57),
                camera: Camera::new(w as f64 * 0.8, w, h, 1.2),
                limits: self.limits.unwrap_or(MotionLimits::new(1.0, 1.0)),
                safety_radius: 0.0,
            });
        }
        b.build().unwrap()
    }
}

fn world(nx: usize, cell: f64, headings: u32, horizon: usize, drones: usize, camera: (u32, u32)) -> World {
    Spec { drones, camera, ..Spec::new(nx, cell, headings, horizon) }.build()
}

#[test]
fn the_issue_world_is_refused_in_microseconds_naming_the_horizon() {
    let _g = lock();
    // The world of the issue: a 4000 x 4000 map of 5 cm cells, 3600
    // headings, 100,000 steps, 32 drones. Planning it used to abort the
    // process after 14 s at 5.9 GB resident.
    let w = world(4000, 0.05, 3600, 100_000, 32, (4000, 3000));
    // The formations plan no lattice: their ledger and rings fit, and are
    // planned (slowly) rather than refused.
    for kind in PlannerKind::ALL.into_iter().filter(|&k| !k.is_formation()) {
        let settings = PlanSettings::new(&w, kind);
        let base = reset_peak();
        let started = std::time::Instant::now();
        let e = vp4d::plan::run(&w, &settings, &mut |_| true).unwrap_err();
        let (took, used) = (started.elapsed(), peak_since(base));
        assert_eq!(e.kind(), ErrorKind::TooLarge, "{kind:?}: {e}");
        let text = e.to_string();
        assert!(text.contains("memory budget of 4.0 GiB"), "{kind:?}: {text}");
        assert!(text.contains("would need an estimated"), "{kind:?}: {text}");
        // The per-step index alone: 1e5 x 1.6e7 x 3600 x 4 B = 20.5 PiB.
        assert_eq!(e.field(), "horizon", "{kind:?}: {text}");
        assert_eq!(e.value(), Some("100000"));
        assert!(text.contains("PiB"), "{kind:?}: {text}");
        // Refused before allocating: the estimate itself costs kilobytes.
        assert!(used < 1 << 20, "{kind:?}: {used} bytes allocated before the refusal");
        assert!(took.as_secs_f64() < 2.0, "{kind:?}: refused after {took:?}");
        eprintln!("{kind:?}: refused after {took:?}, {used} bytes allocated: {text}");
    }
    // The replanner's windows of 20 steps are refused too: the map and the
    // headings alone need 20 x 1.6e7 x 3600 x 4 B.
    let settings = vp4d::live::OnlineSettings { horizon: 20, ..vp4d::live::OnlineSettings::new(&w) };
    let e = vp4d::live::Replanner::new(&w, settings).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::TooLarge, "{e}");
    assert!(e.to_string().contains("the replanner would need"), "{e}");
}

#[test]
fn each_large_field_alone_is_refused_and_named() {
    let _g = lock();
    let opts = CoverageOptions { threads: Some(2), ..CoverageOptions::default() };
    // Each with the field named and the estimate's largest item.
    let fields: [(&str, World, &str, &str); 4] = [
        // 5 cm cells and 50 m/s over 1 s steps: hops of up to 1,000 cells,
        // clipped to the 400 x 400 map, 638,401 offsets: a move table of
        // 160,000 cells x 638,400 offsets (95 GiB).
        (
            "long hops over a fine map",
            Spec { limits: Some(MotionLimits::new(50.0, 10.0)), ..Spec::new(400, 0.05, 8, 2) }.build(),
            "height_map",
            "95.1 GiB for the move table (400 x 400 cells x 638400 offsets)",
        ),
        // A 65536 x 65536 camera at render scale 1, two workers: 96 GiB of frames.
        (
            "a huge render",
            world(8, 1.0, 4, 2, 1, (65536, 65536)),
            "render_scale",
            "96.0 GiB for the frames rendered at once (2 workers x 4294967296 pixels)",
        ),
        // 100,000 steps on a 2,000 x 2,000 map with 64 headings.
        (
            "a long horizon",
            world(2000, 0.5, 64, 100_000, 1, (64, 48)),
            "horizon",
            "93.1 TiB for the per-step state index (100000 steps x 2000 x 2000 cells",
        ),
        // A 4,000 x 4,000 map of 5 cm cells with 3,600 headings, 10 steps.
        (
            "a fine map with many headings",
            world(4000, 0.05, 3600, 10, 1, (64, 48)),
            "height_map",
            "2.1 TiB for the per-step state index (10 steps x 4000 x 4000 cells x 3600 headings x 4 B)",
        ),
    ];
    for (label, w, field, largest) in fields {
        let mut settings = PlanSettings::new(&w, PlannerKind::Sequential);
        settings.coverage = opts;
        let base = reset_peak();
        let e = vp4d::plan::run(&w, &settings, &mut |_| true).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::TooLarge, "{label}: {e}");
        assert_eq!(e.field(), field, "{label}: {e}");
        assert!(e.to_string().contains(largest), "{label}: {e}");
        assert!(peak_since(base) < 1 << 20, "{label}: allocated before refusing");
        eprintln!("{label}: {e}");
    }
    // The render alone refuses the engine, whatever plans it.
    let w = world(8, 1.0, 4, 2, 1, (65536, 65536));
    let e = CoverageEngine::new(&w, opts).unwrap_err();
    assert_eq!((e.kind(), e.field()), (ErrorKind::TooLarge, "render_scale"), "{e}");
    assert!(e.to_string().contains("the coverage engine would need an estimated 96.0 GiB"), "{e}");
    // At a render scale of 1/64 the same camera is 1,024 x 1,024: fine.
    let small = CoverageOptions { render_scale: Some(1.0 / 64.0), ..opts };
    assert!(CoverageEngine::new(&w, small).is_ok());
}

/// Found by fuzzing the C ABI: a step of 452 s over a 5 x 4 map of 1.6 cm
/// cells made the lattice list every hop of up to 28,965 cells (billions of
/// moves) and ran out of memory. No move can leave the map, so none longer
/// than the map is listed: the world plans, with 9 x 7 offsets.
#[test]
fn a_step_longer_than_the_map_lists_no_move_off_it() {
    let _g = lock();
    let map = HeightMap::flat(5, 4, 0.015625).unwrap();
    let world = World::builder(map, TimeGrid { horizon: 4, step: 452.578 })
        .lattice(LatticeSpec {
            headings: 8,
            heading_zero_yaw: 0.0,
            start_heading: StartHeading::Nearest,
            motion: MotionModel::Limits,
        })
        .actor(ActorSpec {
            name: None,
            shape: ActorShape::Box { length: 0.5, width: 0.6, height: 1.8, faces: BoxFaces::Sides },
            trajectory: vec![Pose2::new(0.02, 0.02, 0.0)],
            extend: TrajectoryExtend::HoldLast,
            safety_radius: 0.0,
            placements: None,
        })
        .drone(Drone {
            name: String::new(),
            start: DronePose::new(0.07, 0.05, 2.0, 0.0),
            camera: Camera::new(40.0, 48, 36, 1.2),
            limits: MotionLimits::new(1.0, 1.0),
            safety_radius: 0.0,
        })
        .build()
        .unwrap();
    let lattice = vp4d::plan::Lattice::new(&world, 0);
    // 9 x 7 offsets (the map's cells either way), 8 heading changes each.
    assert_eq!(lattice.actions().len(), 63 * 8);
    assert!(lattice.actions().iter().all(|a| a.di.abs() <= 4 && a.dj.abs() <= 3));
    let base = reset_peak();
    let settings = PlanSettings::new(&world, PlannerKind::Sequential);
    let plan = vp4d::plan::run(&world, &settings, &mut |_| true).unwrap().unwrap();
    assert_eq!(plan.trajectories[0].poses.len(), 4);
    assert!(peak_since(base) < 64 << 20, "{}", peak_since(base));
}

#[test]
fn a_batch_over_the_budget_is_refused_before_rendering() {
    let _g = lock();
    // A 1,024-sided cylinder: 1,026 faces, 8 KiB of counts per view.
    let w = Spec { actor: ActorShape::Cylinder { sides: 1024, radius: 0.4, height: 1.8 }, ..Spec::new(8, 1.0, 4, 2) }
        .build();
    let engine = CoverageEngine::new(&w, CoverageOptions::default()).unwrap();
    let q = Query { camera: w.drones()[0].camera, pose: w.drones()[0].start, t: 1 };
    // Under a 1 MiB budget, 200 views need 1.6 MiB of results.
    budget::set_memory_budget(1 << 20).unwrap();
    let queries = vec![q; 200];
    let base = reset_peak();
    let e = engine.query_many(&queries);
    let used = peak_since(base);
    budget::set_memory_budget(0).unwrap();
    let e = e.unwrap_err();
    assert_eq!((e.kind(), e.field()), (ErrorKind::TooLarge, "queries"), "{e}");
    assert_eq!(e.value(), Some("200"));
    assert!(e.to_string().contains("over the memory budget of 1.0 MiB"), "{e}");
    assert!(used < 64 << 10, "{used} bytes allocated before the refusal");
    // Under the default budget the same batch renders, equal to one by one.
    let images = engine.query_many(&queries[..3]).unwrap();
    assert_eq!(images[2].raw_counts(), engine.query(&q.camera, &q.pose, 1).unwrap().raw_counts());
}

#[test]
fn estimates_match_the_peak_a_planning_run_really_allocates() {
    let _g = lock();
    // Worlds where the planners' tables are large enough to measure: the
    // estimate must be neither far above (it would refuse what fits) nor
    // far below (it would let through what does not) the real peak.
    let cases = [
        (
            "sequential, 100 x 100 cells, 8 headings, 25 steps",
            world(100, 1.0, 8, 25, 1, (64, 48)),
            PlannerKind::Sequential,
        ),
        (
            "view search, 100 x 100 cells, 8 headings, 25 steps",
            world(100, 1.0, 8, 25, 1, (64, 48)),
            PlannerKind::ViewSearch,
        ),
        (
            "sequential, 2 drones, 60 x 60 cells, 16 headings, 30 steps",
            world(60, 1.0, 16, 30, 2, (64, 48)),
            PlannerKind::Sequential,
        ),
        (
            "coordinated, 2 drones, 60 x 60 cells, 16 headings, 30 steps",
            world(60, 1.0, 16, 30, 2, (64, 48)),
            PlannerKind::Coordinated,
        ),
    ];
    for (label, w, kind) in cases {
        let mut settings = PlanSettings::new(&w, kind);
        settings.coverage.threads = Some(2);
        let estimate = vp4d::plan::memory::estimate(&w, &settings, w.time().horizon).total()
            + CoverageEngine::memory_estimate(&w, &settings.coverage).total();
        let base = reset_peak();
        let plan = vp4d::plan::run(&w, &settings, &mut |_| true).unwrap().unwrap();
        let peak = peak_since(base) as f64;
        drop(plan);
        let ratio = peak / estimate;
        eprintln!(
            "{label}: estimate {:.1} MiB, peak {:.1} MiB, peak/estimate {ratio:.2}",
            estimate / 1048576.0,
            peak / 1048576.0
        );
        // The view search's estimate is what it may hold at most (the
        // states it may label and the views it may render before it
        // completes greedily), not what a short search holds: it may be
        // further above its peak.
        let lowest = if kind == PlannerKind::ViewSearch { 0.25 } else { 0.5 };
        assert!((lowest..=1.6).contains(&ratio), "{label}: estimate {estimate}, peak {peak}");
    }
}

#[test]
fn every_bundled_and_corpus_scenario_fits_the_default_budget_with_room() {
    if !common::have_corpus() {
        return;
    }
    let _g = lock();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<_> = std::fs::read_dir(root.join("examples/scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml" || e == "json" || e == "toml"))
        .collect();
    files.push(root.join("examples/scenes/street.glb"));
    let corpus = common::corpus_dir();
    for e in common::EXPERIMENTS {
        for f in common::FILES {
            files.push(corpus.join(e).join(format!("{f}.yaml")));
        }
    }
    let mut largest = (0.0f64, String::new());
    for path in files {
        let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let settings = vp4d::setup::plan_settings(&s).unwrap();
        let total = vp4d::plan::memory::estimate(&s.world, &settings, s.world.time().horizon).total()
            + CoverageEngine::memory_estimate(&s.world, &settings.coverage).total();
        eprintln!("{}: {:.1} MiB", path.display(), total / 1048576.0);
        assert!(total < DEFAULT_MEMORY_BUDGET as f64 / 4.0, "{}: {total} bytes", path.display());
        vp4d::plan::memory::check(&s.world, &settings).unwrap();
        if total > largest.0 {
            largest = (total, path.display().to_string());
        }
    }
    eprintln!("largest: {} at {:.1} MiB", largest.1, largest.0 / 1048576.0);
}

#[test]
fn the_budget_is_a_setting() {
    let _g = lock();
    assert_eq!(budget::memory_budget(), DEFAULT_MEMORY_BUDGET);
    let e = budget::set_memory_budget(1000).unwrap_err();
    assert_eq!((e.kind(), e.field()), (ErrorKind::Invalid, "memory_budget"));
    // A bundled scenario plans under the default and is refused under 1 MiB.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let s = Scenario::load(root.join("examples/scenarios/split.yaml")).unwrap();
    let settings = vp4d::setup::plan_settings(&s).unwrap();
    vp4d::plan::memory::check(&s.world, &settings).unwrap();
    budget::set_memory_budget(1 << 20).unwrap();
    assert_eq!(budget::memory_budget(), 1 << 20);
    let e = vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap_err();
    budget::set_memory_budget(0).unwrap();
    assert_eq!(e.kind(), ErrorKind::TooLarge, "{e}");
    assert_eq!(budget::memory_budget(), DEFAULT_MEMORY_BUDGET);
}

fn last_error() -> String {
    // SAFETY: vp4d_last_error_message returns a NUL-terminated string owned
    // by vp4d, valid until the next call on this thread.
    unsafe { CStr::from_ptr(vp4d::ffi::vp4d_last_error_message()) }.to_string_lossy().into_owned()
}

#[test]
fn the_c_abi_reports_too_large_with_the_estimate() {
    use vp4d::ffi::*;
    let _g = lock();
    assert_eq!(vp4d_get_memory_budget(), DEFAULT_MEMORY_BUDGET);
    assert_eq!(vp4d_set_memory_budget(12), VP4D_STATUS_INVALID_ARGUMENT);
    assert!(last_error().contains("memory_budget = 12"), "{}", last_error());
    // A world loaded through C whose plan would need petabytes.
    let dir = tempfile::tempdir().unwrap();
    let file = write_issue_scenario(dir.path());
    let path = std::ffi::CString::new(file.to_str().unwrap()).unwrap();
    let mut world = std::ptr::null_mut();
    // SAFETY: a NUL-terminated path and a valid out pointer.
    assert_eq!(unsafe { vp4d_world_load(path.as_ptr(), &mut world) }, VP4D_STATUS_OK, "{}", last_error());
    let desc = common::abi::desc_init(vp4d_plan_desc_init);
    let mut plan = std::ptr::null_mut();
    let base = reset_peak();
    // SAFETY: a live world, an initialised desc, a valid out.
    let status = unsafe { vp4d_plan_run(world, &desc, &mut plan) };
    assert_eq!(status, VP4D_STATUS_TOO_LARGE, "{}", last_error());
    assert!(plan.is_null());
    assert!(peak_since(base) < 1 << 20);
    let msg = last_error();
    assert!(msg.starts_with("horizon = 100000: planning would need an estimated"), "{msg}");
    assert!(msg.contains("vp4d_set_memory_budget"), "{msg}");
    // A raised budget moves the refusal, it does not remove it: 1 TiB is
    // still far below petabytes.
    assert_eq!(vp4d_set_memory_budget(1 << 40), VP4D_STATUS_OK);
    // SAFETY: as above.
    let status = unsafe { vp4d_plan_run(world, &desc, &mut plan) };
    assert_eq!(status, VP4D_STATUS_TOO_LARGE);
    assert!(last_error().contains("over the memory budget of 1.0 TiB"), "{}", last_error());
    assert_eq!(vp4d_set_memory_budget(0), VP4D_STATUS_OK);
    // SAFETY: the world is live and freed once.
    unsafe { vp4d_world_free(world) };
}

/// The issue's scenario as a file: a 4000 x 4000 `.npy` map (one byte per
/// cell) at 5 cm, 3600 headings, 100,000 steps, 32 drones.
fn write_issue_scenario(dir: &Path) -> std::path::PathBuf {
    let header = "{'descr': '|u1', 'fortran_order': False, 'shape': (4000, 4000), }";
    let mut h = header.to_string();
    while !(10 + h.len() + 1).is_multiple_of(64) {
        h.push(' ');
    }
    h.push('\n');
    let mut npy = b"\x93NUMPY\x01\x00".to_vec();
    npy.extend_from_slice(&(h.len() as u16).to_le_bytes());
    npy.extend_from_slice(h.as_bytes());
    npy.resize(npy.len() + 4000 * 4000, 0);
    std::fs::write(dir.join("map.npy"), npy).unwrap();
    let mut yaml = String::from(
        "format: vp4d-scenario\nversion: 1\ntime: {horizon: 100000, step: 1.0}\n\
         height_map: {cell_size: 0.05, npy: map.npy}\n\
         lattice: {headings: 3600}\nrender_scale: 0.1\n\
         actors:\n  - shape: {type: box, length: 0.5, width: 0.6, height: 1.8}\n    \
         trajectory: [[100.0, 100.0, 0.0]]\n    extend: hold_last\ndrones:\n",
    );
    for d in 0..32 {
        yaml.push_str(&format!(
            "  - start: [{}, 90.0, 5.0, 1.57]\n    camera: {{focal_px: 2500, width: 4000, height: 3000, tilt: 1.4}}\n    \
             limits: {{max_speed: 2.0, max_yaw_rate: 0.5}}\n",
            80.0 + d as f64
        ));
    }
    let file = dir.join("huge.yaml");
    std::fs::write(&file, yaml).unwrap();
    file
}

#[test]
fn the_cli_refuses_the_issue_scenario_under_a_small_address_space() {
    let _g = lock();
    let dir = tempfile::tempdir().unwrap();
    let file = write_issue_scenario(dir.path());
    // 3 GiB of address space: the world itself (a 4000 x 4000 map) fits, a
    // single one of the old 230 GB allocations would abort the process.
    let started = std::time::Instant::now();
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v 3145728 && exec '{}' plan '{}' --backend cpu",
            env!("CARGO_BIN_EXE_vp4d"),
            file.display()
        ))
        .output()
        .unwrap();
    let took = started.elapsed();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("horizon = 100000: planning would need an estimated"), "{stderr}");
    assert!(stderr.contains("over the memory budget of 4.0 GiB"), "{stderr}");
    eprintln!("vp4d plan refused in {took:?}: {stderr}");
    // --memory-budget moves the budget; a bad one is named.
    let out = Command::new(env!("CARGO_BIN_EXE_vp4d"))
        .args(["plan", file.to_str().unwrap(), "--memory-budget", "1T", "--backend", "cpu"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("over the memory budget of 1.0 TiB"), "{stderr}");
    let out = Command::new(env!("CARGO_BIN_EXE_vp4d"))
        .args(["validate", file.to_str().unwrap(), "--memory-budget", "lots"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("--memory-budget = lots"), "{stderr}");
}

/// Issue 27: a length that a parser allocates from is held to the file
/// before the parser sees it, so refusing it allocates next to nothing
/// (npyz allocated a 13-byte `.npy`'s claimed 3.5 GiB header at once).
#[test]
fn lengths_past_the_file_are_refused_before_anything_is_allocated() {
    let _g = lock();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("map.npy"), b"\x93NUMPY\x02\x00\x00\xdf\xdf\xdf{").unwrap();
    let yaml = "format: vp4d-scenario\nversion: 1\ntime: {horizon: 2, step: 1.0}\n\
                height_map: {cell_size: 1.0, npy: map.npy}\nactors: []\ndrones: []\n";
    std::fs::write(d.join("s.yaml"), yaml).unwrap();
    let base = reset_peak();
    let e = Scenario::load(d.join("s.yaml")).unwrap_err();
    let peak = peak_since(base);
    assert_eq!((e.kind(), e.field(), e.value()), (ErrorKind::Parse, "header length", Some("3755990784")), "{e}");
    assert!(peak < 64 << 10, "{peak} bytes allocated before refusing: {e}");
}

/// A glTF scene whose `nodes` all use one mesh of 30,000 vertices (1.6 MiB
/// decoded, by the estimate), `nodes` of them.
fn walls_gltf(dir: &Path, nodes: usize) -> std::path::PathBuf {
    let mut g = Gltf::new();
    let mut positions = Vec::new();
    for t in 0..10_000 {
        let (x, z) = ((t % 100) as f32 * 0.01, (t / 100) as f32 * 0.01);
        positions.extend([[x, 0.0, z], [x + 0.005, 0.0, z], [x, 0.0, z + 0.005]]);
    }
    let triangles: Vec<[u32; 3]> = (0..10_000u32).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
    let m = g.mesh(&positions, &triangles, TRIANGLES);
    for k in 0..nodes {
        g.node(serde_json::json!({"name": format!("Wall{k}"), "mesh": m}));
    }
    // An actor and a camera, so that the scene makes a world.
    let t = g.mesh(&TETRA, &TETRA_TRIS, TRIANGLES);
    g.node(serde_json::json!({"name": "Statue", "mesh": t, "translation": [3.0, 0.0, 3.0],
                              "extras": {"vp4d": {"role": "actor"}}}));
    let cam = g.camera(0.8, Some(1.5));
    g.node(serde_json::json!({"name": "Cam", "camera": cam, "translation": [3.0, 10.0, 8.0]}));
    g.write_gltf(dir, &format!("walls{nodes}"))
}

/// Issue 27: each mesh was held to the budget alone, so many nodes using
/// one mesh (a few bytes of JSON each) added up past it; the meshes a scene
/// decodes are now checked as a sum as they are decoded.
#[test]
fn nodes_sharing_one_mesh_are_held_to_the_budget_together() {
    let _g = lock();
    let dir = tempfile::tempdir().unwrap();
    budget::set_memory_budget(8 << 20).unwrap();
    let one = Scenario::load(walls_gltf(dir.path(), 1));
    let base = reset_peak();
    let many = Scenario::load(walls_gltf(dir.path(), 8));
    let peak = peak_since(base);
    budget::set_memory_budget(0).unwrap();
    let one = one.unwrap_or_else(|e| panic!("one node of the mesh fits 8 MiB: {e}"));
    assert_eq!(one.world.set().triangle_count(), 10_000);
    let e = many.unwrap_err();
    assert_eq!(e.kind(), ErrorKind::TooLarge, "{e}");
    assert!(e.to_string().contains("decoding the scene's meshes would need"), "{e}");
    assert!(e.to_string().contains("over the memory budget of 8.0 MiB"), "{e}");
    assert!(peak < 8 << 20, "{peak} bytes allocated before refusing: {e}");
    eprintln!("peak {peak} B: {e}");
}

/// Issue 27: the flat planning grid made for a scene without a height map
/// (up to 16384 x 16384 cells: 2 GiB) is checked against the budget first.
#[test]
fn a_scene_grid_over_the_budget_is_refused_before_it_is_made() {
    let _g = lock();
    let dir = tempfile::tempdir().unwrap();
    let mut g = Gltf::new();
    let m = g.mesh(&[[0.0, 0.0, 0.0], [16_000.0, 0.0, 0.0], [0.0, 0.0, -16_000.0]], &[[0, 1, 2]], TRIANGLES);
    g.node(serde_json::json!({"name": "Field", "mesh": m}));
    let path = g.write_gltf(dir.path(), "field");
    budget::set_memory_budget(256 << 20).unwrap();
    let base = reset_peak();
    let e = Scenario::load(&path).map(drop);
    let peak = peak_since(base);
    budget::set_memory_budget(0).unwrap();
    let e = e.unwrap_err();
    assert_eq!((e.kind(), e.field()), (ErrorKind::TooLarge, "set.cell_size"), "{e}");
    assert!(e.to_string().contains("16010 x 16010 cells"), "{e}");
    assert!(peak < 1 << 20, "{peak} bytes allocated before refusing: {e}");
}
