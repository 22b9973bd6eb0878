//! glTF 2.0 scenes as worlds: the node hierarchy, the axis mapping, animation
//! sampling for each interpolation, roles by default and by extras, cameras
//! as drones, writing back, and bad files (one clear error each, no panic).
//! The files are written by `common/gltf_writer.rs`; every expected pose is
//! computed by hand in the test.

#[path = "common/gltf_writer.rs"]
mod gltf_writer;

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
use std::path::Path;
use std::process::Command;

use glam::{DAffine3, DQuat, DVec2, DVec3};
// TETRA (in glTF axes): its vp4d bounds' bottom centre is its local origin,
// (+-0.5, 0, +-0.5) and the apex (0, 2, 0).
use gltf_writer::{Gltf, LINES, TETRA, TETRA_TRIS, TRIANGLES, base64};
use serde_json::json;
use vp4d::Scenario;
use vp4d::scenario::Format;
use vp4d::world::{
    ActorShape, ActorSpec, BoxFaces, Camera, Drone, DronePose, HeightMap, MotionLimits, SetMesh, TimeGrid,
    TrajectoryExtend, World, placement_pose,
};

fn close(a: DVec3, b: DVec3, tol: f64) -> bool {
    (a - b).abs().max_element() <= tol
}

/// A flat 2 x 2 m quad in the glTF x-z plane (the ground), centred at the origin.
fn ground_quad(g: &mut Gltf) -> usize {
    g.mesh(
        &[[-1.0, 0.0, -1.0], [1.0, 0.0, -1.0], [1.0, 0.0, 1.0], [-1.0, 0.0, 1.0]],
        &[[0, 2, 1], [0, 3, 2]],
        TRIANGLES,
    )
}

fn quat_y(angle: f64) -> [f32; 4] {
    let q = DQuat::from_rotation_y(angle);
    [q.x as f32, q.y as f32, q.z as f32, q.w as f32]
}

fn load(g: &Gltf, name: &str) -> (tempfile::TempDir, Scenario) {
    let dir = tempfile::tempdir().unwrap();
    let path = g.write_glb(dir.path(), name);
    let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    (dir, s)
}

#[test]
fn a_vertex_maps_from_y_up_and_a_child_lands_under_its_parent() {
    let mut g = Gltf::new();
    let m = g.mesh(&[[1.0, 2.0, 3.0], [1.0, 2.0, 4.0], [2.0, 2.0, 3.0]], &[[0, 1, 2]], TRIANGLES);
    g.node(json!({"name": "Plain", "mesh": m}));
    // A child translated by (1, 0, 0) under a parent at (10, 0, 0) turned
    // 90 degrees about glTF +Y (which takes +x to -z): the child's origin is
    // at glTF (10, 0, -1), its vertex (0, 1, 0) at glTF (10, 1, -1), which is
    // vp4d (10, 1, 1).
    let m2 = g.mesh(&[[0.0, 1.0, 0.0], [0.0, 1.0, 1.0], [1.0, 1.0, 0.0]], &[[0, 1, 2]], TRIANGLES);
    let child = g.node(json!({"name": "Child", "mesh": m2, "translation": [1.0, 0.0, 0.0]}));
    g.node(
        json!({"name": "Parent", "children": [child], "translation": [10.0, 0.0, 0.0], "rotation": quat_y(FRAC_PI_2)}),
    );
    // A static world needs an actor: one marked by extras.
    let t = g.mesh(&TETRA, &TETRA_TRIS, TRIANGLES);
    g.node(json!({"name": "Statue", "mesh": t, "translation": [5.0, 0.0, 5.0], "extras": {"vp4d": {"role": "actor"}}}));
    let (_d, s) = load(&g, "axes");
    let set = s.world.set();
    let names: Vec<&str> = set.meshes().iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["Plain", "Child"]);
    assert!(close(set.meshes()[0].vertices[0], DVec3::new(1.0, -3.0, 2.0), 1e-12), "{:?}", set.meshes()[0].vertices);
    let v = set.meshes()[1].vertices[0];
    assert!(close(v, DVec3::new(10.0, 1.0, 1.0), 1e-6), "{v:?}");
    // The statue's origin (bottom centre of its bounds) is its node's position: glTF (5, 0, 5) = vp4d (5, -5, 0).
    let a = &s.world.actors()[0];
    assert_eq!(a.name(), "Statue");
    assert!(close(a.placements().unwrap()[0].translation, DVec3::new(5.0, -5.0, 0.0), 1e-9));
    assert_eq!(s.world.time().horizon, 1);
    assert_eq!(s.world.render_scale(), 0.1);
}

/// One actor node "Runner" at the root (or under `parent`), animated by one
/// translation channel along glTF +x, plus a static 2 x 2 m ground quad.
fn animated(interp: &str, times: &[f32], xs: &[f32]) -> Gltf {
    let mut g = Gltf::new();
    let q = ground_quad(&mut g);
    g.node(json!({"name": "Ground", "mesh": q}));
    let t = g.mesh(&TETRA, &TETRA_TRIS, TRIANGLES);
    let runner = g.node(json!({"name": "Runner", "mesh": t}));
    let values: Vec<f32> = xs.iter().flat_map(|&x| [x, 0.0, 0.0]).collect();
    g.animate(runner, "translation", interp, times, &values);
    g
}

fn origins(s: &Scenario, actor: usize) -> Vec<DVec3> {
    s.world.actors()[actor].placements().unwrap().iter().map(|p| p.translation).collect()
}

#[test]
fn step_and_linear_sampling_match_the_spec_and_hold_the_last_key() {
    // Keys at 0, 1, 2 s; sampled every 0.5 s from 0 to 2: 5 steps.
    let (_d, s) = load(&animated("STEP", &[0.0, 1.0, 2.0], &[0.0, 2.0, 4.0]), "step");
    assert_eq!(s.world.time(), TimeGrid { horizon: 5, step: 0.5 });
    let xs: Vec<f64> = origins(&s, 0).iter().map(|p| p.x).collect();
    assert_eq!(xs, [0.0, 0.0, 2.0, 2.0, 4.0]);
    let (_d, s) = load(&animated("LINEAR", &[0.0, 1.0, 2.0], &[0.0, 2.0, 4.0]), "linear");
    let xs: Vec<f64> = origins(&s, 0).iter().map(|p| p.x).collect();
    for (x, want) in xs.iter().zip([0.0, 1.0, 2.0, 3.0, 4.0]) {
        assert!((x - want).abs() < 1e-6, "{xs:?}");
    }
    // The ground stays set; the runner is the only actor.
    assert_eq!(s.world.set().meshes().len(), 1);
    assert_eq!(s.world.actors().len(), 1);
    assert_eq!(s.world.actors()[0].name(), "Runner");
}

#[test]
fn cubic_spline_sampling_uses_the_tangents_scaled_by_the_interval() {
    // Keys t = 0 and 2: value 0 with out-tangent 1, value 4 with in-tangent 3.
    // p(s) = h00 v0 + h10 td b0 + h01 v1 + h11 td a1, td = 2, by hand:
    // s = 0.25: 0.140625*2*1 + 0.15625*4 - 0.046875*2*3 = 0.625
    // s = 0.5:  0.125*2 + 0.5*4 - 0.125*6 = 1.5
    // s = 0.75: 0.046875*2 + 0.84375*4 - 0.140625*6 = 2.625
    let mut g = Gltf::new();
    let q = ground_quad(&mut g);
    g.node(json!({"name": "Ground", "mesh": q}));
    let t = g.mesh(&TETRA, &TETRA_TRIS, TRIANGLES);
    let runner = g.node(json!({"name": "Runner", "mesh": t}));
    // (in-tangent, value, out-tangent) per key, VEC3 each.
    let values = [9.0, 9.0, 9.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 3.0, 0.0, 0.0, 4.0, 0.0, 0.0, 7.0, 7.0, 7.0];
    g.animate(runner, "translation", "CUBICSPLINE", &[0.0, 2.0], &values);
    let (_d, s) = load(&g, "cubic");
    let xs: Vec<f64> = origins(&s, 0).iter().map(|p| p.x).collect();
    for (x, want) in xs.iter().zip([0.0, 0.625, 1.5, 2.625, 4.0]) {
        assert!((x - want).abs() < 1e-6, "{xs:?}");
    }
}

#[test]
fn rotations_slerp_and_parents_compose_and_early_ends_hold() {
    let mut g = Gltf::new();
    let q = ground_quad(&mut g);
    g.node(json!({"name": "Ground", "mesh": q}));
    let t = g.mesh(&TETRA, &TETRA_TRIS, TRIANGLES);
    // Spinner: rotation about glTF +Y (= vp4d +z) from 0 to 90 degrees over [0, 1] s.
    let spinner = g.node(json!({"name": "Spinner", "mesh": t, "translation": [0.0, 0.0, 3.0]}));
    let mut rot = quat_y(0.0).to_vec();
    rot.extend(quat_y(FRAC_PI_2));
    g.animate(spinner, "rotation", "LINEAR", &[0.0, 1.0], &rot);
    // Child: translation (0,0,0) -> (4,0,0) over [0, 2] s under a parent at
    // glTF (0, 0, -5) turned 90 degrees about +Y. At t = 0.5 the child is at
    // local (1, 0, 0), which the parent turns to (0, 0, -1): glTF (0, 0, -6),
    // vp4d (0, 6, 0).
    let child = g.node(json!({"name": "Child", "mesh": t}));
    g.node(
        json!({"name": "Parent", "children": [child], "translation": [0.0, 0.0, -5.0], "rotation": quat_y(FRAC_PI_2)}),
    );
    g.animate(child, "translation", "LINEAR", &[0.0, 2.0], &[0.0, 0.0, 0.0, 4.0, 0.0, 0.0]);
    let (_d, s) = load(&g, "rot");
    let w = &s.world;
    let names: Vec<&str> = w.actors().iter().map(|a| a.name()).collect();
    assert_eq!(names, ["Spinner", "Child"]);
    assert_eq!(w.time().horizon, 5);
    let spin = w.actors()[0].trajectory();
    for (k, want) in [0.0, FRAC_PI_4, FRAC_PI_2, FRAC_PI_2, FRAC_PI_2].into_iter().enumerate() {
        // The spinner's animation ends at 1 s: it holds 90 degrees after.
        assert!((spin[k].yaw - want).abs() < 1e-6, "step {k}: {spin:?}");
        assert!((spin[k].x - 0.0).abs() < 1e-9 && (spin[k].y + 3.0).abs() < 1e-9, "{spin:?}");
    }
    let child = origins(&s, 1);
    assert!(close(child[1], DVec3::new(0.0, 6.0, 0.0), 1e-6), "{child:?}");
    assert!(close(child[4], DVec3::new(0.0, 9.0, 0.0), 1e-6), "{child:?}");
    // The parent's turn shows in the child's heading: glTF +x turned to -z is vp4d +y.
    assert!((w.actors()[1].trajectory()[0].yaw - FRAC_PI_2).abs() < 1e-6);
    // A world vertex of the child: its apex, glTF local (0, 2, 0), is 2 m above its origin.
    let apex = w.actors()[1].world_triangles(1, 1).flat_map(|t| t.into_iter()).fold(f64::MIN, |m, p| m.max(p.z));
    assert!((apex - 2.0).abs() < 1e-6);
}

fn roles_scene() -> Gltf {
    let mut g = Gltf::new();
    let q = ground_quad(&mut g);
    let t = g.mesh(&TETRA, &TETRA_TRIS, TRIANGLES);
    g.node(json!({"name": "House", "mesh": q}));
    let runner = g.node(json!({"name": "Runner", "mesh": t, "translation": [3.0, 0.0, 0.0]}));
    g.node(
        json!({"name": "Statue", "mesh": t, "translation": [-3.0, 0.0, 0.0], "extras": {"vp4d": {"role": "actor"}}}),
    );
    let door =
        g.node(json!({"name": "Door", "mesh": t, "translation": [0.0, 0.0, 3.0], "extras": {"vp4d": {"role": "set"}}}));
    // An ignored empty hides its mesh child.
    let hidden = g.node(json!({"name": "Hidden", "mesh": t}));
    g.node(json!({"name": "Helpers", "children": [hidden], "extras": {"vp4d": {"role": "ignore"}}}));
    let cam = g.camera(0.8, Some(1.5));
    // Looking along vp4d +x, 30 degrees below the horizon: glTF direction (cos 30, -sin 30, 0).
    let dir = DVec3::new((PI / 6.0).cos(), -(PI / 6.0).sin(), 0.0);
    let r = DQuat::from_rotation_arc(DVec3::NEG_Z, dir);
    g.node(json!({"name": "Cam", "camera": cam, "translation": [-8.0, 10.0, -4.0], "rotation": [r.x, r.y, r.z, r.w]}));
    g.animate(runner, "translation", "LINEAR", &[0.0, 1.0], &[3.0, 0.0, 0.0, 4.0, 0.0, 0.0]);
    g.animate(door, "rotation", "LINEAR", &[0.0, 1.0], &[quat_y(0.0), quat_y(1.0)].concat());
    g
}

#[test]
fn default_roles_and_extras_overrides() {
    let (_d, s) = load(&roles_scene(), "roles");
    let w = &s.world;
    let actors: Vec<&str> = w.actors().iter().map(|a| a.name()).collect();
    assert_eq!(actors, ["Runner", "Statue"]);
    let set: Vec<&str> = w.set().meshes().iter().map(|m| m.name.as_str()).collect();
    assert_eq!(set, ["House", "Door"]);
    assert_eq!(w.drones().len(), 1);
    // Rigid mesh actors: one face per triangle.
    assert_eq!(w.actors()[0].faces().len(), 4);
    assert!(matches!(w.actors()[0].shape(), ActorShape::Mesh { .. }));
}

#[test]
fn a_camera_becomes_a_drone_with_its_pose_tilt_and_focal_length() {
    let (_d, s) = load(&roles_scene(), "cam");
    let d = &s.world.drones()[0];
    assert_eq!(d.name, "Cam");
    // glTF (-8, 10, -4) is vp4d (-8, 4, 10): it flies at 10 m.
    assert!(close(DVec3::new(d.start.x, d.start.y, d.start.z), DVec3::new(-8.0, 4.0, 10.0), 1e-5), "{:?}", d.start);
    assert!(d.start.yaw.abs() < 1e-6, "{}", d.start.yaw);
    // 30 degrees below the horizon is 60 degrees from straight down.
    assert!((d.camera.tilt - PI / 3.0).abs() < 1e-6, "{}", d.camera.tilt);
    assert_eq!((d.camera.width, d.camera.height), (4500, 3000));
    let focal = 1500.0 / (0.4f32 as f64).tan();
    assert!((d.camera.focal_px - focal).abs() < 1e-3 * focal, "{}", d.camera.focal_px);
    assert_eq!(d.limits, MotionLimits::new(2.0, 0.8));
    assert_eq!(d.safety_radius, 0.5);
}

#[test]
fn a_scenario_names_nodes_and_cameras() {
    let dir = tempfile::tempdir().unwrap();
    roles_scene().write_glb(dir.path(), "street");
    let yaml = dir.path().join("street.yaml");
    std::fs::write(
        &yaml,
        "format: vp4d-scenario\nversion: 1\nset: {file: street.glb, cell_size: 0.5, margin: 2}\n\
         time: {step: 0.25}\nactors:\n  - {node: Statue, faces: box, safety_radius: 0.3}\n\
         drones:\n  - camera: Cam\n    image: [800, 600]\n    limits: {max_speed: 1.0, max_yaw_rate: 0.5}\n",
    )
    .unwrap();
    let s = Scenario::load(&yaml).unwrap_or_else(|e| panic!("{e}"));
    let w = &s.world;
    assert_eq!(w.actors().len(), 1);
    assert!(matches!(w.actors()[0].shape(), ActorShape::Box { .. }));
    assert_eq!(w.actors()[0].safety_radius(), 0.3);
    // The runner, not named, is set now (posed at the start time).
    let set: Vec<&str> = w.set().meshes().iter().map(|m| m.name.as_str()).collect();
    assert_eq!(set, ["House", "Runner", "Door"]);
    assert_eq!(w.time(), TimeGrid { horizon: 5, step: 0.25 });
    assert_eq!(w.map().cell_size(), 0.5);
    assert_eq!((w.drones()[0].camera.width, w.drones()[0].camera.height), (800, 600));
    // The grid covers the camera at x = -8 with the 2 m margin.
    assert!((w.map().origin().x - -10.0).abs() < 1e-6, "{:?}", w.map().origin());

    let bad = dir.path().join("bad.yaml");
    std::fs::write(&bad, "format: vp4d-scenario\nversion: 1\nset: {file: street.glb}\nactors:\n  - {node: Nobody}\n")
        .unwrap();
    let e = Scenario::load(&bad).unwrap_err();
    assert_eq!(e.field(), "actors[0].node", "{e}");
    assert!(e.message().contains("no mesh node"), "{e}");
}

#[test]
fn writing_back_names_the_scene_and_reloads_the_same_world() {
    let dir = tempfile::tempdir().unwrap();
    let glb = roles_scene().write_glb(dir.path(), "street");
    let s = Scenario::load(&glb).unwrap();
    let sub = dir.path().join("out");
    std::fs::create_dir(&sub).unwrap();
    let yaml = sub.join("street.yaml");
    s.save_native(&yaml).unwrap();
    let text = std::fs::read_to_string(&yaml).unwrap();
    assert!(text.contains("file: ../street.glb"), "{text}");
    assert!(text.contains("node: Runner") && text.contains("camera: Cam"), "{text}");
    assert!(!text.contains("vertices"), "no geometry copied:\n{text}");
    let back = Scenario::load(&yaml).unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert!(back.world == s.world, "the world changed through {text}");
    for format in [Format::Json, Format::Toml] {
        let out = sub.join(format!("street.{}", format.name()));
        s.save_native(&out).unwrap();
        assert!(Scenario::load(&out).unwrap().world == s.world, "{}", format.name());
    }
}

#[test]
fn a_height_map_beside_a_scene_is_the_lattice_and_is_written_back() {
    let dir = tempfile::tempdir().unwrap();
    roles_scene().write_glb(dir.path(), "street");
    let yaml = dir.path().join("hm.yaml");
    let row = format!("[{}]", vec!["0"; 20].join(", "));
    let mut rows = vec![row.clone(); 20];
    rows[0] = format!("[3{}]", ", 0".repeat(19));
    std::fs::write(
        &yaml,
        format!(
            "format: vp4d-scenario\nversion: 1\nset: {{file: street.glb}}\n\
             height_map: {{cell_size: 1.0, origin: [-10, -10], heights: [{}]}}\n",
            rows.join(", ")
        ),
    )
    .unwrap();
    let s = Scenario::load(&yaml).unwrap_or_else(|e| panic!("{e}"));
    let m = s.world.map();
    assert_eq!((m.nx(), m.ny(), m.origin()), (20, 20, DVec2::new(-10.0, -10.0)));
    assert_eq!(m.height(0, 0), 3.0);
    let out = dir.path().join("back.yaml");
    s.save_native(&out).unwrap();
    let back = Scenario::load(&out).unwrap();
    assert!(back.world == s.world);
    assert_eq!(back.world.map().height(0, 0), 3.0);
}

#[test]
fn a_world_built_in_code_with_meshes_and_placements_round_trips() {
    let map = HeightMap::new(10, 10, 1.0, DVec2::ZERO, vec![0.0; 100]).unwrap();
    let placements: Vec<DAffine3> = (0..3)
        .map(|k| {
            DAffine3::from_rotation_translation(
                DQuat::from_rotation_z(0.3 * k as f64 + 0.1),
                DVec3::new(2.0 + k as f64, 3.0, 0.2),
            )
        })
        .collect();
    let world = World::builder(map, TimeGrid { horizon: 3, step: 0.5 })
        .mesh(SetMesh::new(
            "wall",
            vec![DVec3::new(6.0, 6.0, 0.0), DVec3::new(8.0, 6.0, 0.0), DVec3::new(8.0, 6.0, 3.1)],
            vec![[0, 1, 2]],
        ))
        .actor(ActorSpec {
            name: Some("crate".into()),
            shape: ActorShape::Box { length: 1.0, width: 0.5, height: 1.0, faces: BoxFaces::Sides },
            trajectory: placements.iter().map(placement_pose).collect(),
            extend: TrajectoryExtend::Exact,
            safety_radius: 0.0,
            placements: Some(placements),
        })
        .drone(Drone {
            name: "d".into(),
            start: DronePose::new(1.5, 8.5, 5.0, 0.0),
            camera: Camera::new(500.0, 640, 480, 1.0),
            limits: MotionLimits::new(1.0, 1.0),
            safety_radius: 0.3,
        })
        .build()
        .unwrap();
    let s = Scenario { world, planner: None, source: None, geo: None, warnings: Vec::new() };
    for format in [Format::Yaml, Format::Json, Format::Toml] {
        let text = s.to_native(format).unwrap();
        let back = Scenario::from_text(&text, format, Path::new(".")).unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert!(back.world == s.world, "{}:\n{text}", format.name());
    }
}

#[test]
fn a_skinned_mesh_is_deformed_exactly_into_body_part_faces_or_a_box_when_asked() {
    let mut g = Gltf::new();
    let q = ground_quad(&mut g);
    g.node(json!({"name": "Ground", "mesh": q}));
    let m = g.mesh(&TETRA, &TETRA_TRIS, TRIANGLES);
    // The three base vertices follow joint 1, the apex joint 0.
    let joints: Vec<u8> = [[1u8, 0, 0, 0], [1, 0, 0, 0], [1, 0, 0, 0], [0, 0, 0, 0]].concat();
    let weights: Vec<f32> = [[1.0f32, 0.0, 0.0, 0.0]; 4].concat();
    let ja = g.raw(&joints, 5121, 4, "VEC4");
    let wa = g.floats(&weights, "VEC4");
    g.meshes[m]["primitives"][0]["attributes"]["JOINTS_0"] = json!(ja);
    g.meshes[m]["primitives"][0]["attributes"]["WEIGHTS_0"] = json!(wa);
    let j1 = g.node(json!({"name": "Bone"}));
    let j0 = g.node(json!({"name": "Root", "children": [j1]}));
    let ibm: Vec<f32> = [glam::Mat4::IDENTITY.to_cols_array(); 2].concat();
    let ibm = g.floats(&ibm, "MAT4");
    g.skins.push(json!({"joints": [j0, j1], "inverseBindMatrices": ibm}));
    // The skinned node's own transform is ignored (glTF 2.0, 3.7.3.3).
    g.node(json!({"name": "Body", "mesh": m, "skin": 0, "translation": [100.0, 0.0, 0.0]}));
    g.animate(j1, "translation", "LINEAR", &[0.0, 1.0], &[0.0, 0.0, 0.0, 2.0, 0.0, 0.0]);
    let (_d, s) = load(&g, "skin");
    let a = &s.world.actors()[0];
    assert_eq!(a.name(), "Body");
    // By default the mesh itself, deformed per step, in body parts: every
    // triangle has more of its weight on Bone (the base) than on Root.
    assert!(a.deforms());
    assert_eq!(a.faces().len(), 1);
    assert_eq!(a.face_name(0), Some("Bone"));
    // The base follows Bone 2 m per second (0.5 s steps), the apex stays.
    for t in 0..3 {
        let v: Vec<DVec3> = a.world_triangles(0, t).flatten().collect();
        let apex = v.iter().copied().fold(DVec3::ZERO, |m, p| if p.z > m.z { p } else { m });
        assert!(close(apex, DVec3::new(0.0, 0.0, 2.0), 1e-9), "t = {t}: apex {apex:?}");
        let base_max = v.iter().filter(|p| p.z < 1e-9).map(|p| p.x).fold(f64::NEG_INFINITY, f64::max);
        assert!((base_max - (0.5 + t as f64)).abs() < 1e-9, "t = {t}: base reaches x = {base_max}");
    }
    // With `faces: box`, a box fitted to the deformed bounds. Base x spans
    // [-0.5, 0.5] + 2 t, the apex stays at x = 0: bounds x [-0.5, 0.5],
    // [0, 1.5], [0, 2.5]; y [-0.5, 0.5]; z [0, 2].
    let dir = tempfile::tempdir().unwrap();
    g.write_glb(dir.path(), "skin");
    let yaml = dir.path().join("s.yaml");
    std::fs::write(
        &yaml,
        "format: vp4d-scenario\nversion: 1\nset: {file: skin.glb}\nactors: [{node: Body, faces: box}]\n",
    )
    .unwrap();
    let s = Scenario::load(&yaml).unwrap_or_else(|e| panic!("{e}"));
    let a = &s.world.actors()[0];
    match a.shape() {
        ActorShape::Box { length, width, height, .. } => {
            assert!(
                (length - 2.5).abs() < 1e-6 && (width - 1.0).abs() < 1e-6 && (height - 2.0).abs() < 1e-6,
                "{:?}",
                a.shape()
            )
        }
        other => panic!("{other:?}"),
    }
    let xs: Vec<f64> = origins(&s, 0).iter().map(|p| p.x).collect();
    for (x, want) in xs.iter().zip([0.0, 0.75, 1.25]) {
        assert!((x - want).abs() < 1e-6, "{xs:?}");
    }
    // Parts need a skin.
    std::fs::write(
        &yaml,
        "format: vp4d-scenario\nversion: 1\nset: {file: skin.glb}\nactors: [{node: Ground, faces: parts}]\n",
    )
    .unwrap();
    let e = Scenario::load(&yaml).unwrap_err();
    assert_eq!(e.field(), "actors[0].faces", "{e}");
    assert!(e.message().contains("not skinned"), "{e}");
}

#[test]
fn a_morphing_mesh_is_deformed_by_its_weights_at_every_step() {
    let mut g = Gltf::new();
    let q = ground_quad(&mut g);
    g.node(json!({"name": "Ground", "mesh": q}));
    let m = g.mesh(&TETRA, &TETRA_TRIS, TRIANGLES);
    // One target raising the apex by 2 m (glTF +Y); its weight goes 0 -> 1 over [0, 1] s.
    let d = g.floats(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0], "VEC3");
    g.meshes[m]["primitives"][0]["targets"] = json!([{"POSITION": d}]);
    g.meshes[m]["weights"] = json!([0.0]);
    let blob = g.node(json!({"name": "Blob", "mesh": m, "translation": [0.0, 0.0, -3.0]}));
    g.animate(blob, "weights", "LINEAR", &[0.0, 1.0], &[0.0, 1.0]);
    let (_d, s) = load(&g, "morph");
    let a = &s.world.actors()[0];
    assert_eq!(a.name(), "Blob");
    // The mesh itself, one face per triangle: the apex at heights 2, 3, 4 m
    // over the steps, at the node's position, glTF (0, 0, -3) = vp4d (0, 3, 0);
    // the side faces' areas grow with it (base edge 1 m wide at y = 3.5).
    assert!(a.deforms());
    assert_eq!(a.faces().len(), 4);
    for (t, h) in [2.0, 3.0, 4.0].into_iter().enumerate() {
        let top = (0..4).flat_map(|f| a.world_triangles(f, t)).flatten().fold(f64::NEG_INFINITY, |m, p| m.max(p.z));
        assert!((top - h).abs() < 1e-9, "t = {t}: apex at {top}");
        let apex = (0..4).flat_map(|f| a.world_triangles(f, t)).flatten().find(|p| p.z > 1.0).unwrap();
        assert!(close(apex, DVec3::new(0.0, 3.0, h), 1e-9), "{apex:?}");
        // Face 1: base (-0.5, 0.5) .. (0.5, 0.5) in the local frame, apex
        // over (0, 0): area = 0.5 * 1 * sqrt(0.5^2 + h^2).
        let want = 0.5 * (0.25f64 + h * h).sqrt();
        assert!((a.face_area(1, t) - want).abs() < 1e-9, "t = {t}: area {} vs {want}", a.face_area(1, t));
    }
    // A box over the morphed bounds when asked: 4 m high.
    let dir = tempfile::tempdir().unwrap();
    g.write_glb(dir.path(), "morph");
    let yaml = dir.path().join("s.yaml");
    std::fs::write(
        &yaml,
        "format: vp4d-scenario\nversion: 1\nset: {file: morph.glb}\nactors: [{node: Blob, faces: box}]\n",
    )
    .unwrap();
    let s = Scenario::load(&yaml).unwrap_or_else(|e| panic!("{e}"));
    match s.world.actors()[0].shape() {
        ActorShape::Box { height, .. } => assert!((height - 4.0).abs() < 1e-6, "{:?}", s.world.actors()[0].shape()),
        other => panic!("{other:?}"),
    }
    for p in origins(&s, 0) {
        assert!(close(p, DVec3::new(0.0, 3.0, 0.0), 1e-6), "{p:?}");
    }
}

#[test]
fn coplanar_grouping_and_scene_extras() {
    // A unit cube, 12 triangles on 6 planes.
    let v: Vec<[f32; 3]> = (0..8).map(|i| [(i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32]).collect();
    let quads = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]];
    let tris: Vec<[u32; 3]> = quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
    let mut g = Gltf::new();
    let m = g.mesh(&v, &tris, TRIANGLES);
    let cube = g.node(json!({"name": "Cube", "mesh": m, "scale": [2.0, 2.0, 2.0]}));
    g.animate(cube, "translation", "LINEAR", &[0.0, 1.0], &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
    g.scene_extras = Some(json!({"vp4d": {"step": 0.25, "cell_size": 2.0}}));
    let dir = tempfile::tempdir().unwrap();
    g.write_glb(dir.path(), "cube");
    let s = Scenario::load(dir.path().join("cube.glb")).unwrap();
    assert_eq!(s.world.time(), TimeGrid { horizon: 5, step: 0.25 });
    assert_eq!(s.world.map().cell_size(), 2.0);
    assert_eq!(s.world.actors()[0].faces().len(), 12);
    // The constant scale is baked: 2 m sides, 4 m^2 per side.
    let area: f64 = s.world.actors()[0].faces().iter().map(|f| f.area()).sum();
    assert!((area - 24.0).abs() < 1e-9, "{area}");
    let yaml = dir.path().join("c.yaml");
    std::fs::write(
        &yaml,
        "format: vp4d-scenario\nversion: 1\nset: {file: cube.glb}\nactors: [{node: Cube, faces: mesh_grouped}]\n",
    )
    .unwrap();
    let s = Scenario::load(&yaml).unwrap();
    let faces = s.world.actors()[0].faces();
    assert_eq!(faces.len(), 6);
    assert!(faces.iter().all(|f| (f.area() - 4.0).abs() < 1e-9));
}

#[test]
fn strips_fans_and_embedded_buffers_are_read() {
    // A quad as a strip (0 1 2, 2 1 3) and as a fan (1 2 0, 2 3 0), from a
    // .gltf whose buffer is a base64 data URI.
    let mut g = one_actor();
    let quad = [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, -1.0]];
    let strip = g.mesh(&quad, &[[0, 1, 2], [3, 0, 0]], 5);
    g.meshes[strip]["primitives"][0]["indices"] = json!(g.indices(&[0, 1, 2, 3]));
    g.node(json!({"name": "Strip", "mesh": strip}));
    let fan = g.mesh(&quad, &[[0, 1, 3], [2, 0, 0]], 6);
    g.meshes[fan]["primitives"][0]["indices"] = json!(g.indices(&[0, 1, 3, 2]));
    g.node(json!({"name": "Fan", "mesh": fan}));
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("embedded.gltf");
    let uri = format!("data:application/octet-stream;base64,{}", base64(&g.bin));
    std::fs::write(&p, serde_json::to_vec(&g.json(Some(&uri))).unwrap()).unwrap();
    let s = Scenario::load(&p).unwrap_or_else(|e| panic!("{e}"));
    let set = s.world.set();
    assert_eq!(set.meshes()[0].triangles, [[0, 1, 2], [2, 1, 3]]);
    assert_eq!(set.meshes()[1].triangles, [[1, 3, 0], [3, 2, 0]]);
    // An orthographic camera is no drone: skipped with a warning by
    // default, refused by name when a scenario asks for it.
    g.cameras
        .push(json!({"type": "orthographic", "orthographic": {"xmag": 1.0, "ymag": 1.0, "znear": 0.1, "zfar": 100.0}}));
    g.node(json!({"name": "Ortho", "camera": 0, "translation": [0.0, 10.0, 0.0]}));
    let s = Scenario::load(g.write_glb(dir.path(), "ortho")).unwrap_or_else(|e| panic!("{e}"));
    assert!(s.world.drones().is_empty());
    assert_eq!(s.warnings.len(), 1, "{:?}", s.warnings);
    assert!(s.warnings[0].contains("\"Ortho\"") && s.warnings[0].contains("orthographic"), "{:?}", s.warnings);
    let yaml = dir.path().join("o.yaml");
    std::fs::write(&yaml, "format: vp4d-scenario\nversion: 1\nset: {file: ortho.glb}\ndrones: [{camera: Ortho}]\n")
        .unwrap();
    let e = Scenario::load(&yaml).unwrap_err();
    assert_eq!(e.field(), "drones[0].camera", "{e}");
    assert!(e.message().contains("\"Ortho\"") && e.message().contains("orthographic"), "{e}");
}

// --- bad files --------------------------------------------------------------

fn expect_error(path: &Path, field: &str, needles: &[&str]) {
    let e = match std::panic::catch_unwind(|| Scenario::load(path)) {
        Ok(Err(e)) => e,
        Ok(Ok(_)) => panic!("{} loaded", path.display()),
        Err(_) => panic!("{} panicked", path.display()),
    };
    let text = e.to_string();
    assert!(e.field().contains(field), "field `{}` lacks `{field}`: {text}", e.field());
    for n in needles {
        assert!(text.contains(n), "`{text}` lacks `{n}`");
    }
    assert_eq!(text.lines().count(), 1, "{text}");
}

fn one_actor() -> Gltf {
    let mut g = Gltf::new();
    let t = g.mesh(&TETRA, &TETRA_TRIS, TRIANGLES);
    g.node(json!({"name": "Statue", "mesh": t, "extras": {"vp4d": {"role": "actor"}}}));
    g
}

#[test]
fn bad_files_give_one_clear_error_each() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();

    // Truncated GLB.
    let glb = one_actor().to_glb();
    let p = d.join("truncated.glb");
    std::fs::write(&p, &glb[..glb.len() / 2]).unwrap();
    expect_error(&p, "", &["truncated.glb", "not a valid glTF"]);

    // The buffer is shorter than its byteLength.
    let mut g = one_actor();
    g.claimed_buffer_length = Some(g.bin.len() + 64);
    expect_error(&g.write_glb(d, "short"), "buffers[0]", &["shorter than its byteLength"]);

    // A vertex index past the vertex count.
    let mut g = Gltf::new();
    let m = g.mesh(&TETRA, &[[0, 1, 2], [0, 1, 9]], TRIANGLES);
    g.node(json!({"name": "Bridge", "mesh": m, "extras": {"vp4d": {"role": "actor"}}}));
    expect_error(
        &g.write_glb(d, "index"),
        "nodes[0] \"Bridge\".mesh.primitives[0].indices[5]",
        &["out of range", "4 vertices"],
    );

    // A NaN vertex.
    let mut g = Gltf::new();
    let m = g.mesh(&[[0.0, 0.0, 0.0], [1.0, f32::NAN, 0.0], [0.0, 1.0, 0.0]], &[[0, 1, 2]], TRIANGLES);
    g.node(json!({"name": "Bad", "mesh": m}));
    expect_error(&g.write_glb(d, "nan"), "POSITION[1][1]", &["finite"]);

    // Lines are not triangles.
    let mut g = one_actor();
    let m = g.mesh(&TETRA, &[[0, 1, 2]], LINES);
    g.node(json!({"name": "Wire", "mesh": m}));
    expect_error(&g.write_glb(d, "lines"), "nodes[1] \"Wire\".mesh.primitives[0].mode", &["Lines", "not triangles"]);

    // 3 * 10^8 indices claimed over a 12-byte view: refused by the count,
    // before anything is allocated (an allocation of that size would abort
    // the test process).
    let mut g = one_actor();
    let m = g.mesh(&TETRA, &[[0, 1, 2]], TRIANGLES);
    let ind = g.meshes[m]["primitives"][0]["indices"].as_u64().unwrap() as usize;
    g.accessors[ind]["count"] = json!(300_000_000u64);
    g.node(json!({"name": "Huge", "mesh": m}));
    expect_error(&g.write_glb(d, "huge"), "nodes[1] \"Huge\".mesh", &["100000000 triangles", "16777216"]);
    // Just under the triangle cap, the view is still too small.
    g.accessors[ind]["count"] = json!(3_000_000u64);
    expect_error(&g.write_glb(d, "big"), "indices", &["do not fit"]);

    // A .gltf whose external buffer is missing.
    let g = one_actor();
    let p = g.write_gltf(d, "external");
    assert!(Scenario::load(&p).is_ok());
    std::fs::remove_file(d.join("external.bin")).unwrap();
    expect_error(&p, "buffers[0].uri", &["external.bin", "cannot read"]);

    // A scene without any actor says so.
    let mut g = Gltf::new();
    let q = ground_quad(&mut g);
    g.node(json!({"name": "Ground", "mesh": q}));
    expect_error(&g.write_glb(d, "static"), "actors", &["no moving mesh node", "role"]);
}

#[test]
fn the_cli_validates_and_converts_a_scene() {
    let dir = tempfile::tempdir().unwrap();
    let glb = roles_scene().write_glb(dir.path(), "street");
    let run =
        |args: &[&str]| Command::new(env!("CARGO_BIN_EXE_vp4d")).args(args).env("VP4D_GPU", "off").output().unwrap();
    let out = run(&["validate", glb.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for needle in ["actors    2", "drones    1", "set       2 meshes, 6 triangles", "street.glb", "render scale 0.1"] {
        assert!(stdout.contains(needle), "summary lacks `{needle}`:\n{stdout}");
    }
    // The scene alone is enough to query and plan.
    let out = run(&["query", glb.to_str().unwrap(), "--drone", "0", "--t", "0", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let q: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(q.is_object(), "{q}");
    let out = run(&["plan", glb.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let yaml = dir.path().join("street.yaml");
    let out = run(&["convert", glb.to_str().unwrap(), "--to", yaml.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(std::fs::read_to_string(&yaml).unwrap().contains("file: street.glb"));
    let bad = dir.path().join("bad.glb");
    std::fs::write(&bad, b"glTF\x02\x00\x00\x00").unwrap();
    let out = run(&["validate", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.starts_with("error: ") && stderr.contains("bad.glb") && stderr.lines().count() == 1, "{stderr}");
}

/// The same buildings as height-map cells and as glTF box meshes (one node
/// per building, in glTF's axes, loaded through a native scenario that
/// names the file beside a flat height map) hide exactly the same pixels of
/// every face, over many random views.
#[test]
fn boxes_as_gltf_meshes_count_like_the_same_height_map() {
    use vp4d::coverage::{CoverageEngine, CoverageOptions};
    let (n, cell) = (20usize, 1.0);
    let origin = DVec2::new(-10.0, -10.0);
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut rnd = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    // Buildings on cells away from the actor's square in the middle.
    let mut heights = vec![0.0; n * n];
    let mut g = Gltf::new();
    for i in 0..n {
        for j in 0..n {
            let middle = (7..13).contains(&i) && (7..13).contains(&j);
            if middle || rnd() > 0.12 {
                continue;
            }
            let h = (1.0 + (rnd() * 8.0).floor()) as f32;
            heights[i * n + j] = h as f64;
            let (x0, y0) = ((origin.x + i as f64 * cell) as f32, (origin.y + j as f64 * cell) as f32);
            let (x1, y1) = (x0 + cell as f32, y0 + cell as f32);
            // vp4d (x, y, z) is glTF (x, z, -y); corner k: x = bit 0, y = bit 1, z = bit 2.
            let v: Vec<[f32; 3]> = (0..8)
                .map(|k| {
                    let (x, y, z) = (
                        if k & 1 == 0 { x0 } else { x1 },
                        if k & 2 == 0 { y0 } else { y1 },
                        if k & 4 == 0 { 0.0 } else { h },
                    );
                    [x, z, -y]
                })
                .collect();
            let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
            let tris: Vec<[u32; 3]> = quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
            let m = g.mesh(&v, &tris, TRIANGLES);
            g.node(json!({"name": format!("b{i}_{j}"), "mesh": m}));
        }
    }
    // The actor: a rigid tetrahedron node made an actor by its extras.
    let t = g.mesh(&TETRA, &TETRA_TRIS, TRIANGLES);
    g.node(json!({"name": "Actor", "mesh": t, "translation": [0.3, 0.0, 0.2], "rotation": quat_y(0.4), "extras": {"vp4d": {"role": "actor"}}}));
    let dir = tempfile::tempdir().unwrap();
    g.write_glb(dir.path(), "blocks");
    let zeros = vec![vec![0.0; n]; n];
    let yaml = format!(
        "format: vp4d-scenario\nversion: 1\ntime: {{horizon: 1, step: 1.0}}\n\
         height_map: {{cell_size: {cell}, origin: [{}, {}], heights: {}}}\n\
         set: {{file: blocks.glb}}\n",
        origin.x,
        origin.y,
        serde_json::to_string(&zeros).unwrap()
    );
    std::fs::write(dir.path().join("blocks.yaml"), yaml).unwrap();
    let meshes = Scenario::load(dir.path().join("blocks.yaml")).unwrap_or_else(|e| panic!("{e}")).world;
    assert!(meshes.set().triangle_count() >= 12 * 20, "{} set triangles", meshes.set().triangle_count());
    assert!((0..n).all(|i| (0..n).all(|j| meshes.map().height(i, j) == 0.0)));
    let map = HeightMap::new(n, n, cell, origin, heights).unwrap();
    let a = &meshes.actors()[0];
    let spec = || ActorSpec {
        name: None,
        shape: a.shape().clone(),
        trajectory: a.trajectory().to_vec(),
        extend: TrajectoryExtend::Exact,
        safety_radius: 0.0,
        placements: a.placements().map(<[_]>::to_vec),
    };
    let grid = TimeGrid { horizon: 1, step: 1.0 };
    let boxes = World::builder(map, grid).actor(spec()).build().unwrap();
    let flat = HeightMap::new(n, n, cell, origin, vec![0.0; n * n]).unwrap();
    let free_world = World::builder(flat, grid).actor(spec()).build().unwrap();
    let opts = CoverageOptions { render_scale: Some(1.0), ..Default::default() };
    let (em, eb) = (CoverageEngine::new(&meshes, opts).unwrap(), CoverageEngine::new(&boxes, opts).unwrap());
    let ef = CoverageEngine::new(&free_world, opts).unwrap();
    let (mut seen, mut hidden) = (0, 0);
    for k in 0..400 {
        // Eyes around the actor, outside every building (on free cells).
        let (x, y, z) = (-9.5 + 19.0 * rnd(), -9.5 + 19.0 * rnd(), 0.5 + 9.0 * rnd());
        let (i, j) = boxes.map().cell_at(x, y).unwrap();
        if boxes.map().height(i, j) > 0.0 {
            continue;
        }
        let yaw = (-0.2 - y).atan2(0.3 - x) - 0.2 + 0.4 * rnd();
        // Tilted to look at the actor's middle, give or take.
        let aim = (x - 0.3).hypot(y + 0.2).atan2(z - 1.0) - 0.1 + 0.2 * rnd();
        let mut camera = Camera::new(600.0 + 400.0 * rnd(), 200, 150, aim.clamp(0.0, 3.0));
        camera.principal_point = DVec2::new(100.0, 75.0);
        let pose = DronePose::new(x, y, z, yaw);
        let (cm, cb) = (em.query(&camera, &pose, 0).unwrap(), eb.query(&camera, &pose, 0).unwrap());
        assert_eq!(cm.raw_counts(), cb.raw_counts(), "view {k} at {pose:?}: glTF boxes vs height map, per face");
        let free = ef.query(&camera, &pose, 0).unwrap();
        let (s, f) = (cb.raw_counts().iter().sum::<u32>(), free.raw_counts().iter().sum::<u32>());
        seen += usize::from(s > 0);
        hidden += usize::from(s < f);
    }
    assert!(
        seen > 100 && hidden > 20,
        "{seen} views see the actor, {hidden} partly hidden: the test must exercise occlusion"
    );
}

/// Files that made the gltf crate itself panic (found by mutating the
/// street example): references to accessors and nodes the file does not
/// have. Each is one clear error, never a panic.
#[test]
fn references_to_missing_objects_are_errors_not_panics() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, edit: &dyn Fn(&mut serde_json::Value)| {
        let mut g = one_actor();
        g.animate(0, "translation", "LINEAR", &[0.0, 1.0], &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
        let bin = format!("{name}.bin");
        std::fs::write(dir.path().join(&bin), &g.bin).unwrap();
        let mut v = g.json(Some(&bin));
        edit(&mut v);
        let p = dir.path().join(format!("{name}.gltf"));
        std::fs::write(&p, serde_json::to_vec(&v).unwrap()).unwrap();
        p
    };
    // A POSITION accessor past the end of `accessors` (the crate's own
    // validator indexes it unchecked).
    let p = write("position", &|v| v["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(90));
    expect_error(&p, "", &["position.gltf", "not a valid glTF"]);
    // An animation channel aimed at a node the file does not have.
    let p = write("target", &|v| v["animations"][0]["channels"][0]["target"]["node"] = json!(9));
    expect_error(&p, "animations[0].channels[0].target.node", &["target.gltf", "no such node"]);
}

/// A tetrahedron skinned to a two-joint skin: `joints` and `weights` per
/// vertex, `ibm` inverse bind matrices (two is right), and whether joint 1
/// is in the scene.
fn skinned(joints: [[u8; 4]; 4], weights: [[f32; 4]; 4], ibm: usize, joint_in_scene: bool) -> Gltf {
    let mut g = Gltf::new();
    let m = g.mesh(&TETRA, &TETRA_TRIS, TRIANGLES);
    let ja = g.raw(&joints.concat(), 5121, 4, "VEC4");
    let wa = g.floats(&weights.concat(), "VEC4");
    g.meshes[m]["primitives"][0]["attributes"]["JOINTS_0"] = json!(ja);
    g.meshes[m]["primitives"][0]["attributes"]["WEIGHTS_0"] = json!(wa);
    let j1 = g.node(json!({"name": "Bone"}));
    let j0 = g.node(if joint_in_scene { json!({"name": "Root", "children": [j1]}) } else { json!({"name": "Root"}) });
    let mats: Vec<f32> = vec![glam::Mat4::IDENTITY.to_cols_array(); ibm].concat();
    let ibm = g.floats(&mats, "MAT4");
    g.skins.push(json!({"joints": [j0, j1], "inverseBindMatrices": ibm}));
    let body = g.node(json!({"name": "Body", "mesh": m, "skin": 0}));
    g.animate(j0, "translation", "LINEAR", &[0.0, 1.0], &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
    // Without the parent link, Bone is nobody's child and no root: outside the scene.
    g.roots = Some(vec![j0, body]);
    g
}

#[test]
fn bad_skins_give_one_clear_error_each() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let ok_joints = [[0u8, 1, 0, 0]; 4];
    let ok_weights = [[0.5f32, 0.5, 0.0, 0.0]; 4];
    // The good one loads, deformed, in parts.
    let s =
        Scenario::load(skinned(ok_joints, ok_weights, 2, true).write_glb(d, "ok")).unwrap_or_else(|e| panic!("{e}"));
    assert!(s.world.actors()[0].deforms());
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    // Weights that do not sum to 1 are normalised, and said.
    let s = Scenario::load(skinned(ok_joints, [[0.25, 0.25, 0.0, 0.0]; 4], 2, true).write_glb(d, "half"))
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(s.warnings.iter().any(|w| w.contains("4 vertices' skin weights do not sum to 1")), "{:?}", s.warnings);
    let (a, b) = (&s.world.actors()[0], {
        let s = Scenario::load(d.join("ok.glb")).unwrap();
        s.world.actors()[0].clone()
    });
    for t in 0..a.trajectory().len() {
        let p: Vec<DVec3> = a.world_triangles(0, t).flatten().collect();
        let q: Vec<DVec3> = b.world_triangles(0, t).flatten().collect();
        assert!(p.iter().zip(&q).all(|(x, y)| close(*x, *y, 1e-9)), "normalised halves deform like the whole");
    }
    let mut far = ok_joints;
    far[2] = [0, 7, 0, 0];
    expect_error(
        &skinned(far, ok_weights, 2, true).write_glb(d, "far"),
        "JOINTS_0[2]",
        &["joint index out of range", "2 joints"],
    );
    let mut negative = ok_weights;
    negative[1] = [1.5, -0.5, 0.0, 0.0];
    expect_error(&skinned(ok_joints, negative, 2, true).write_glb(d, "neg"), "WEIGHTS_0[1][1]", &["-0.5", ">= 0"]);
    let mut nan = ok_weights;
    nan[3] = [f32::NAN, 0.5, 0.0, 0.0];
    expect_error(&skinned(ok_joints, nan, 2, true).write_glb(d, "nan"), "WEIGHTS_0[3][0]", &["NaN", "finite"]);
    let mut zero = ok_weights;
    zero[0] = [0.0; 4];
    expect_error(&skinned(ok_joints, zero, 2, true).write_glb(d, "zero"), "WEIGHTS_0[0]", &["sum to 0"]);
    expect_error(
        &skinned(ok_joints, ok_weights, 3, true).write_glb(d, "ibm"),
        "inverseBindMatrices",
        &["one MAT4 per joint"],
    );
    expect_error(
        &skinned(ok_joints, ok_weights, 2, false).write_glb(d, "orphan"),
        "skins[0].joints",
        &["not in the scene"],
    );
}
