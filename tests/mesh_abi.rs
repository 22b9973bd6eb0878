//! Set meshes and mesh actors through the C ABI: a world built with
//! `vp4d_world_builder_add_mesh` and `vp4d_world_builder_add_mesh_actor`
//! plans and counts pixels exactly as the same world built in Rust.

mod common;

use std::ptr::{null, null_mut};

use glam::{DAffine3, DQuat, DVec2, DVec3};
use vp4d::coverage::{CoverageEngine, CoverageOptions};
use vp4d::ffi::*;
use vp4d::plan::PlannerKind;
use vp4d::world::{
    ActorShape, ActorSpec, Camera, Drone, DronePose, HeightMap, MotionLimits, SetMesh, TimeGrid, TrajectoryExtend,
    World, placement_pose,
};

const STEPS: usize = 12;

/// The bridge deck: an axis-aligned slab over x in [4, 8), z in [4, 4.5].
fn deck() -> (Vec<f64>, Vec<u32>) {
    let mut v = Vec::new();
    for k in 0..8 {
        v.extend([
            if k & 1 == 0 { 4.0 } else { 8.0 },
            if k & 2 == 0 { -0.5 } else { 3.5 },
            if k & 4 == 0 { 4.0 } else { 4.5 },
        ]);
    }
    let quads = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]];
    let ix = quads.iter().flat_map(|q| [q[0], q[1], q[2], q[0], q[2], q[3]]).collect();
    (v, ix)
}

/// A 0.6 m square pyramid, 1.8 m tall, its base (two triangles) one face.
fn pyramid() -> (Vec<f64>, Vec<u32>, Vec<u32>) {
    let v = vec![-0.3, -0.3, 0.0, 0.3, -0.3, 0.0, 0.3, 0.3, 0.0, -0.3, 0.3, 0.0, 0.0, 0.0, 1.8];
    let ix = vec![0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4, 0, 2, 1, 0, 3, 2];
    (v, ix, vec![0, 1, 2, 3, 4, 4])
}

/// Per step (x, y, z, qx, qy, qz, qw): walking along y while turning,
/// tilted a little about x.
fn raw_placements() -> Vec<[f64; 7]> {
    (0..STEPS)
        .map(|k| {
            let q = DQuat::from_rotation_z(0.2 * k as f64) * DQuat::from_rotation_x(0.05);
            [10.5, 0.8 + 0.1 * k as f64, 0.0, q.x, q.y, q.z, q.w]
        })
        .collect()
}

/// The placements as the C ABI reads them (the quaternion normalised).
fn placements() -> Vec<DAffine3> {
    raw_placements()
        .iter()
        .map(|r| {
            let q = DQuat::from_xyzw(r[3], r[4], r[5], r[6]);
            DAffine3::from_rotation_translation(q / q.length(), DVec3::new(r[0], r[1], r[2]))
        })
        .collect()
}

fn drone() -> Drone {
    Drone {
        name: String::new(),
        start: DronePose::new(0.5, 1.5, 3.0, 0.0),
        camera: Camera::new(500.0, 640, 480, 1.2),
        limits: MotionLimits::new(1.5, 1.6),
        safety_radius: 0.4,
    }
}

fn rust_world() -> World {
    let (dv, dix) = deck();
    let (pv, pix, ids) = pyramid();
    let v3 = |v: &[f64]| v.chunks(3).map(|c| DVec3::new(c[0], c[1], c[2])).collect::<Vec<_>>();
    let t3 = |ix: &[u32]| ix.chunks(3).map(|c| [c[0], c[1], c[2]]).collect::<Vec<_>>();
    let mut faces = vec![Vec::new(); 5];
    for (t, &f) in ids.iter().enumerate() {
        faces[f as usize].push(t as u32);
    }
    let m = placements();
    let map = HeightMap::new(12, 3, 1.0, DVec2::ZERO, vec![0.0; 36]).unwrap();
    World::builder(map, TimeGrid { horizon: STEPS, step: 1.0 })
        .name("built")
        .mesh(SetMesh::new("deck", v3(&dv), t3(&dix)))
        .actor(ActorSpec {
            name: Some("pyramid".into()),
            shape: ActorShape::Mesh { vertices: v3(&pv), triangles: t3(&pix), faces: Some(faces) },
            trajectory: m.iter().map(placement_pose).collect(),
            extend: TrajectoryExtend::Exact,
            safety_radius: 0.0,
            placements: Some(m),
        })
        .drone(drone())
        .build()
        .unwrap()
}

/// Adds [`drone`] to the builder through the C ABI and builds the world.
///
/// # Safety
///
/// `b` is a live builder that this thread alone uses.
unsafe fn add_drone_and_build(b: *mut vp4d_world_builder) -> *mut vp4d_world {
    let d = drone();
    let mut w: *mut vp4d_world = null_mut();
    let mut dd = common::abi::desc_init(vp4d_drone_desc_init);
    dd.start = vp4d_pose { x: d.start.x, y: d.start.y, z: d.start.z, yaw: d.start.yaw };
    dd.camera = vp4d_camera { width: 640, height: 480, focal_px: 500.0, cx: 0.0, cy: 0.0 };
    (dd.tilt, dd.max_speed, dd.max_yaw_rate, dd.safety_radius) = (1.2, 1.5, 1.6, 0.4);
    // SAFETY: `b` is live and this thread's (this function's contract);
    // `dd` and `w` are valid for the calls.
    unsafe {
        assert_eq!(vp4d_world_builder_add_drone(b, &dd), 0);
        assert_eq!(vp4d_world_builder_build(b, &mut w), 0);
    }
    w
}

/// The same world through the C ABI (as tests/c/harness.c builds it).
fn c_world() -> *mut vp4d_world {
    let (dv, dix) = deck();
    let (pv, pix, ids) = pyramid();
    let raw: Vec<f64> = raw_placements().concat();
    let name = c"deck";
    let actor_name = c"pyramid";
    let mut b: *mut vp4d_world_builder = null_mut();
    let w: *mut vp4d_world;
    let heights = [0.0f64; 36];
    // SAFETY: every array outlives the calls that read it and holds the
    // length passed with it; `b` is used by this thread alone and freed once.
    unsafe {
        let mut bd = common::abi::desc_init(vp4d_world_builder_desc_init);
        (bd.map_nx, bd.map_ny, bd.steps, bd.heights) = (12, 3, STEPS as u32, heights.as_ptr());
        assert_eq!(vp4d_world_builder_new(&bd, &mut b), 0);
        assert_eq!(vp4d_world_builder_add_mesh(b, name.as_ptr(), dv.as_ptr(), 8, dix.as_ptr(), 12), 0);
        let mut a = common::abi::desc_init(vp4d_mesh_actor_desc_init);
        a.vertices = pv.as_ptr();
        a.vertex_count = 5;
        a.indices = pix.as_ptr();
        a.triangle_count = 6;
        a.face_ids = ids.as_ptr();
        a.placements = raw.as_ptr();
        a.steps = STEPS;
        a.name = actor_name.as_ptr();
        assert_eq!(vp4d_world_builder_add_mesh_actor(b, &a), 0);
        w = add_drone_and_build(b);
        vp4d_world_builder_free(b);
    }
    w
}

#[test]
fn a_mesh_world_built_through_c_plans_and_counts_as_in_rust() {
    let rw = rust_world();
    let cw = c_world();
    let mut info = vp4d_world_info { struct_size: std::mem::size_of::<vp4d_world_info>() as u32, ..Default::default() };
    // SAFETY: a live world and a writable info.
    assert_eq!(unsafe { vp4d_world_get_info(cw, &mut info) }, 0);
    assert_eq!((info.set_triangles, info.actors, info.faces, info.steps), (12, 1, 5, STEPS as u32));

    // The plan: trajectories and rewards equal, and the drone passes under the deck.
    let mut settings = vp4d::setup::plan_settings(&vp4d::Scenario {
        world: rw.clone(),
        planner: None,
        source: None,
        geo: None,
        warnings: Vec::new(),
    })
    .unwrap();
    settings.planner = PlannerKind::Sequential;
    let rp = vp4d::plan::run(&rw, &settings, &mut |_| true).unwrap().unwrap();
    let mut desc = common::abi::desc_init(vp4d_plan_desc_init);
    desc.planner = VP4D_PLANNER_SEQUENTIAL;
    let mut plan: *mut vp4d_plan = null_mut();
    let mut poses = vec![vp4d_pose::default(); STEPS];
    let mut rewards = vec![0.0; STEPS];
    let mut len = 0usize;
    // SAFETY: the world is live; the buffers hold STEPS records as said;
    // the plan is freed once.
    unsafe {
        assert_eq!(vp4d_plan_run(cw, &desc, &mut plan), 0);
        assert_eq!(vp4d_plan_get_trajectory(plan, 0, poses.as_mut_ptr(), STEPS, &mut len), 0);
        assert_eq!(len, STEPS);
        assert_eq!(vp4d_plan_get_view_rewards(plan, rewards.as_mut_ptr(), STEPS, &mut len), 0);
        vp4d_plan_free(plan);
    }
    let rust_poses: Vec<vp4d_pose> =
        rp.trajectories[0].poses.iter().map(|p| vp4d_pose { x: p.x, y: p.y, z: p.z, yaw: p.yaw }).collect();
    assert_eq!(poses, rust_poses);
    assert_eq!(rewards, rp.evaluation.view_reward_per_step);
    assert!(poses.iter().any(|p| (4.0..8.0).contains(&p.x)), "under the deck: {poses:?}");

    // Pixel counts per face at a few poses and steps.
    assert_c_counts_as_rust(cw, &rw, &[(0, 6.5), (5, 8.5), (11, 9.0)]);
}

/// The pyramid deforming through the C ABI (`frames`: its apex rising
/// 0.1 m a step, named faces): the world counts pixels per face as the
/// same deforming actor built in Rust, and bad frames are refused by name.
#[test]
fn a_deforming_mesh_actor_through_c_counts_as_in_rust_and_bad_frames_are_refused() {
    let (pv, pix, ids) = pyramid();
    let frames: Vec<f64> = (0..STEPS)
        .flat_map(|k| {
            let mut v = pv.clone();
            v[14] += 0.1 * k as f64;
            v
        })
        .collect();
    let raw: Vec<f64> = raw_placements().concat();
    let names = [c"side0", c"side1", c"side2", c"side3", c"base"];
    let name_ptrs: Vec<*const std::ffi::c_char> = names.iter().map(|c| c.as_ptr()).collect();
    let heights = [0.0f64; 36];
    let build = |frames: &[f64], vertices: bool, face_count: usize| -> (i32, String, *mut vp4d_world) {
        let mut b: *mut vp4d_world_builder = null_mut();
        let mut w: *mut vp4d_world = null_mut();
        // SAFETY: every array outlives the calls and holds the length
        // passed with it (frames: 5 vertices x STEPS steps); `b` is this
        // thread's and freed once.
        unsafe {
            let mut bd = common::abi::desc_init(vp4d_world_builder_desc_init);
            (bd.map_nx, bd.map_ny, bd.steps, bd.heights) = (12, 3, STEPS as u32, heights.as_ptr());
            assert_eq!(vp4d_world_builder_new(&bd, &mut b), 0);
            let mut a = common::abi::desc_init(vp4d_mesh_actor_desc_init);
            a.frames = frames.as_ptr();
            a.vertices = if vertices { pv.as_ptr() } else { null() };
            a.vertex_count = 5;
            a.indices = pix.as_ptr();
            a.triangle_count = 6;
            a.face_ids = ids.as_ptr();
            a.face_names = name_ptrs.as_ptr();
            a.face_count = face_count;
            a.placements = raw.as_ptr();
            a.steps = STEPS;
            let s = vp4d_world_builder_add_mesh_actor(b, &a);
            let msg = std::ffi::CStr::from_ptr(vp4d_last_error_message()).to_string_lossy().into_owned();
            if s == 0 {
                w = add_drone_and_build(b);
            }
            vp4d_world_builder_free(b);
            (s, msg, w)
        }
    };
    let (s, msg, cw) = build(&frames, false, 5);
    assert_eq!(s, 0, "{msg}");
    // The same actor in Rust.
    let rust_frames: Vec<Vec<DVec3>> =
        frames.chunks_exact(15).map(|f| f.chunks_exact(3).map(|c| DVec3::new(c[0], c[1], c[2])).collect()).collect();
    let tris: Vec<[u32; 3]> = pix.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let faces: Vec<Vec<u32>> = (0..5).map(|f| (0..6u32).filter(|&t| ids[t as usize] == f).collect()).collect();
    let mesh = vp4d::world::DeformingMesh {
        frames: rust_frames,
        triangles: tris,
        faces,
        face_names: ["side0", "side1", "side2", "side3", "base"].map(String::from).to_vec(),
    };
    let rw = World::builder(HeightMap::flat(12, 3, 1.0).unwrap(), TimeGrid { horizon: STEPS, step: 1.0 })
        .actor(ActorSpec {
            name: None,
            shape: ActorShape::Deforming(std::sync::Arc::new(mesh)),
            trajectory: placements().iter().map(placement_pose).collect(),
            extend: TrajectoryExtend::Exact,
            safety_radius: 0.0,
            placements: Some(placements()),
        })
        .drone(drone())
        .build()
        .unwrap();
    assert_eq!(rw.actors()[0].face_name(4), Some("base"));
    assert_c_counts_as_rust(cw, &rw, &[(0, 8.0), (5, 8.5), (11, 7.0)]);
    // Refused, naming the field.
    let mut nan = frames.clone();
    nan[15 * 3 + 7] = f64::NAN;
    let (s, msg, _) = build(&nan, false, 5);
    assert_eq!(s, VP4D_STATUS_INVALID_ARGUMENT);
    assert!(msg.contains("desc.frames[52]") && msg.contains("step 3, vertex 2"), "{msg}");
    let (s, msg, _) = build(&frames, true, 5);
    assert_eq!(s, VP4D_STATUS_INVALID_ARGUMENT);
    assert!(msg.contains("desc.vertices and desc.frames"), "{msg}");
    let (s, msg, _) = build(&frames, false, 4);
    assert_eq!(s, VP4D_STATUS_INVALID_ARGUMENT);
    assert!(msg.contains("desc.face_count = 4") && msg.contains("(5)"), "{msg}");
}

/// The C world `cw` (freed here) and the Rust world `rw` give the same
/// pixels and PPA per face at `views`: (step, x) from (x, 1.5, 3.0)
/// looking along +x; and some view sees the actor.
fn assert_c_counts_as_rust(cw: *mut vp4d_world, rw: &World, views: &[(usize, f64)]) {
    let engine = CoverageEngine::new(rw, CoverageOptions::default()).unwrap();
    let mut cov: *mut vp4d_coverage = null_mut();
    // SAFETY: a live world, NULL desc (the defaults), a writable out.
    assert_eq!(unsafe { vp4d_coverage_new(cw, null(), &mut cov) }, 0);
    let (mut seen, mut len) = (0, 0usize);
    for &(t, x) in views {
        let pose = DronePose::new(x, 1.5, 3.0, 0.0);
        let img = engine.query(&rw.drones()[0].camera, &pose, t).unwrap();
        let want: Vec<(u32, u32, f64, f64)> =
            img.faces().filter(|f| f.pixels > 0.0).map(|f| (f.actor as u32, f.face as u32, f.pixels, f.ppa)).collect();
        let mut out = vec![vp4d_face_coverage { actor: 0, face: 0, pixels: 0.0, ppa: 0.0 }; 16];
        let cp = vp4d_pose { x, y: 1.5, z: 3.0, yaw: 0.0 };
        // SAFETY: a live engine, an initialised pose, a 16-record buffer.
        assert_eq!(unsafe { vp4d_coverage_query(cov, 0, t as u32, &cp, out.as_mut_ptr(), 16, &mut len) }, 0);
        let got: Vec<(u32, u32, f64, f64)> = out[..len].iter().map(|f| (f.actor, f.face, f.pixels, f.ppa)).collect();
        assert_eq!(got, want, "t {t}, x {x}");
        seen += want.len();
    }
    assert!(seen > 0, "the views see the actor");
    // SAFETY: each handle is live, freed once, and not used afterwards.
    unsafe {
        vp4d_coverage_free(cov);
        vp4d_world_free(cw);
    }
}
