//! The C clustering program (tests/c/cluster.c) against the checked-in
//! header, linked statically and dynamically, under valgrind when it is
//! installed (CI installs it), on a synthetic COLMAP model written as text
//! and as binary: its groups, medoids and measures must be exactly the
//! Rust API's of the same model.

mod common;

/// What the program prints last when every check passed.
const SUCCESS: &str = "all C cluster checks passed";

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::process::Command;

use glam::{DMat3, DQuat, DVec3};
use vp4d::cluster::{self, CameraModel, ClusterSettings, Image, Method, Model, ModelSource, Point3D, Target, colmap};

/// The two boxes the cameras look at: centre on the ground, half extents.
const BOXES: [(DVec3, DVec3); 2] =
    [(DVec3::new(-4.0, 0.0, 0.0), DVec3::new(1.0, 1.0, 1.0)), (DVec3::new(4.0, 0.0, 0.0), DVec3::new(1.0, 1.0, 1.0))];

/// A world-to-camera pose (COLMAP's `qvec`, `tvec`) of a camera at `c`
/// looking at `target` (camera +z forward, +x right, +y down; z up).
fn look_at(c: DVec3, target: DVec3) -> ([f64; 4], [f64; 3]) {
    let f = (target - c).normalize();
    let r = f.cross(DVec3::Z).normalize();
    let d = f.cross(r);
    let r_wc = DMat3::from_cols(r, d, f).transpose();
    let q = DQuat::from_mat3(&r_wc).normalize();
    ([q.w, q.x, q.y, q.z], (-(r_wc * c)).to_array())
}

/// 12 images on a circle of radius 12, 6 m up, each looking at the nearer
/// of two 2 m boxes; tie points on the boxes' tops and sides and on the
/// ground around them, each seen by the images that look at its box from
/// its side. Image ids are a permutation of 1..=12 unlike capture (name)
/// order, so that ids and indices cannot be confused.
fn synthetic_model() -> Model {
    let camera = CameraModel {
        id: 1,
        model: "PINHOLE".into(),
        width: 1000,
        height: 750,
        params: vec![800.0, 800.0, 500.0, 375.0],
    };
    let mut images = Vec::new();
    let mut looks_at = Vec::new();
    for k in 0..12u32 {
        let a = 2.0 * PI * (k as f64 + 0.5) / 12.0;
        let c = DVec3::new(12.0 * a.cos(), 12.0 * a.sin(), 6.0);
        let b = usize::from(c.x > 0.0);
        let (qvec, tvec) = look_at(c, BOXES[b].0 + DVec3::new(0.0, 0.0, 1.0));
        images.push(Image { id: (k * 5) % 12 + 1, name: format!("img_{k:02}.jpg"), camera_id: 1, qvec, tvec });
        looks_at.push((b, c));
    }
    let mut surface: Vec<(usize, DVec3)> = Vec::new();
    for (b, (centre, half)) in BOXES.iter().enumerate() {
        for (u, v) in [(-0.5, -0.5), (0.5, -0.5), (-0.5, 0.5), (0.5, 0.5)] {
            surface.push((b, *centre + DVec3::new(u * half.x, v * half.y, 2.0 * half.z)));
        }
        for side in 0..4 {
            let a = side as f64 * PI / 2.0;
            let (n, t) = (DVec3::new(a.cos(), a.sin(), 0.0), DVec3::new(-a.sin(), a.cos(), 0.0));
            for (u, h) in [(-0.5, 0.5), (0.5, 0.5), (-0.5, 1.5), (0.5, 1.5)] {
                surface.push((b, *centre + n * half.x + t * (u * half.y) + DVec3::new(0.0, 0.0, h * half.z)));
            }
        }
        for g in 0..16 {
            let a = 2.0 * PI * (g as f64 + 0.25) / 16.0;
            let r = 2.0 + 0.5 * (g % 3) as f64;
            surface.push((b, *centre + DVec3::new(r * a.cos(), r * a.sin(), 0.0)));
        }
    }
    let points = surface
        .iter()
        .enumerate()
        .map(|(p, &(b, xyz))| {
            let centre = BOXES[b].0;
            let out = (xyz - centre).with_z(0.0);
            let mut track: Vec<u32> = images
                .iter()
                .zip(&looks_at)
                .filter(|(_, (lb, c))| {
                    // Tops are seen by every camera of the box, the rest
                    // from the side they are on.
                    *lb == b
                        && (out.length() < 0.75 || out.normalize().dot((*c - centre).with_z(0.0).normalize()) > 0.2)
                })
                .map(|(im, _)| im.id)
                .collect();
            track.sort_unstable();
            Point3D { id: p as u64 + 1, xyz, track }
        })
        .filter(|p| p.track.len() >= 2)
        .collect();
    Model { cameras: vec![camera], images, points, source: ModelSource::ColmapText }
}

const METHODS: [Method; 4] = [Method::Sequence, Method::Grid, Method::RayGround, Method::SharedPoints];

/// What the C program prints for `model` (the lines it prints before its
/// checks), computed through the Rust API with the same settings.
fn rust_lines(model: &Model) -> String {
    let source = match model.source {
        ModelSource::ColmapText => "colmap-text",
        ModelSource::ColmapBinary => "colmap-binary",
        ModelSource::Csv => "csv",
    };
    let mut out = format!("model {source} {} {} {}\n", model.images.len(), model.cameras.len(), model.points.len());
    for target in [Target::Size(4), Target::Clusters(3)] {
        let label = match target {
            Target::Size(s) => format!("size={s}"),
            Target::Clusters(k) => format!("clusters={k}"),
        };
        for method in METHODS {
            let settings = ClusterSettings { method, target, seed: 7, ground: None };
            let g = cluster::cluster(model, &settings).unwrap_or_else(|e| panic!("{} {label}: {e}", method.name()));
            let name = method.name();
            let ids = |v: &[usize]| v.iter().map(|&i| format!(" {}", model.images[i].id)).collect::<String>();
            for (i, group) in g.groups.iter().enumerate() {
                writeln!(out, "group {name} {label} {i}{}", ids(group)).unwrap();
            }
            writeln!(out, "medoids {name} {label}{}", ids(g.medoids.as_deref().unwrap_or_default())).unwrap();
            let q = &g.quality;
            let bits = |v: f64| format!("{:016x}", v.to_bits());
            let ground = g.ground.map(|p| [p.normal.x, p.normal.y, p.normal.z, -p.normal.dot(p.point)]);
            writeln!(
                out,
                "quality {name} {label} groups={} medoids={} shared={}:{} angle={} overlap={}:{} no_group={} \
                 several={} ground={}:{}",
                g.groups.len(),
                g.medoids.is_some() as u32,
                q.mean_shared_points.is_some() as u32,
                bits(q.mean_shared_points.unwrap_or(0.0)),
                bits(q.mean_view_angle_deg),
                q.mean_footprint_overlap.is_some() as u32,
                bits(q.mean_footprint_overlap.unwrap_or(0.0)),
                q.images_in_no_group,
                q.images_in_several_groups,
                ground.is_some() as u32,
                ground.unwrap_or([0.0; 4]).map(bits).join(","),
            )
            .unwrap();
        }
    }
    out
}

/// The program's output without its last line (the success line `run`
/// checked), compared line by line with `want`, naming the first difference.
fn assert_output(label: &str, stdout: &str, want: &str) {
    let have = stdout.strip_suffix(concat!("all C cluster checks passed", "\n")).unwrap();
    if have != want {
        let first = have
            .lines()
            .zip(want.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(have.lines().count().min(want.lines().count()));
        panic!(
            "{label}: the C output differs from Rust's at line {first} (C {} lines, Rust {}):\n  C:    {}\n  \
             Rust: {}\nC output:\n{have}",
            have.lines().count(),
            want.lines().count(),
            have.lines().nth(first).unwrap_or("(none)"),
            want.lines().nth(first).unwrap_or("(none)")
        );
    }
}

#[test]
fn the_c_cluster_program_passes_linked_both_ways_and_matches_rust() {
    let libs = common::lib_dir();
    let dir = tempfile::tempdir().unwrap();
    let model = synthetic_model();
    let (text, binary) = (dir.path().join("text"), dir.path().join("binary"));
    colmap::write_text(&model, &text).unwrap();
    colmap::write_binary(&model, &binary).unwrap();
    // What C loads is what Rust loads; the files keep the synthetic model's
    // images (in capture order, with their ids) and tie points.
    let (from_text, from_binary) = (colmap::load(&text).unwrap(), colmap::load(&binary).unwrap());
    assert_eq!((from_text.source, from_binary.source), (ModelSource::ColmapText, ModelSource::ColmapBinary));
    for m in [&from_text, &from_binary] {
        let ids = |m: &Model| m.images.iter().map(|i| (i.id, i.name.clone())).collect::<Vec<_>>();
        assert_eq!(ids(m), ids(&model));
        assert_eq!(m.points.len(), model.points.len());
        assert!(m.points.iter().zip(&model.points).all(|(a, b)| a.track == b.track && a.xyz == b.xyz));
    }
    let (want_text, want_binary) = (rust_lines(&from_text), rust_lines(&from_binary));
    // Every method groups this model, and not trivially.
    assert!(want_text.contains("medoids shared-points size=4 ") && want_text.contains("quality grid size=4 "));
    assert_eq!(want_text.replace("colmap-text", "colmap-binary"), want_binary);

    let (stat, dynamic) = (dir.path().join("cluster_static"), dir.path().join("cluster_dynamic"));
    common::cc::compile("cluster.c", &stat, &[libs.join("libvp4d.a").to_str().unwrap()]);
    let rpath = format!("-Wl,-rpath,{}", libs.display());
    common::cc::compile("cluster.c", &dynamic, &["-L", libs.to_str().unwrap(), "-lvp4d", &rpath]);
    for (exe, model_dir, want) in
        [(&stat, &text, &want_text), (&dynamic, &text, &want_text), (&dynamic, &binary, &want_binary)]
    {
        let stdout = common::cc::run(Command::new(exe).env("LD_LIBRARY_PATH", &libs).arg(model_dir), SUCCESS);
        assert_output(&format!("{} {}", exe.display(), model_dir.display()), &stdout, want);
    }
    // Memory errors and leaks: valgrind, when present (CI installs it).
    if let Some(mut valgrind) = common::cc::valgrind("the C cluster program") {
        let stdout = common::cc::run(valgrind.env("LD_LIBRARY_PATH", &libs).arg(&dynamic).arg(&text), SUCCESS);
        assert_output("under valgrind", &stdout, &want_text);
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

/// The exact messages of the cluster calls' argument checks, from Rust,
/// with the outputs left alone; cases a C caller could only write with
/// undefined behaviour of its own (a misaligned pointer) live here.
#[test]
fn cluster_argument_checks_name_the_field_and_leave_outputs_alone() {
    use std::ptr::null_mut;
    use vp4d::ffi::*;
    let dir = tempfile::tempdir().unwrap();
    let mut bare = synthetic_model();
    bare.points.clear();
    colmap::write_text(&bare, dir.path()).unwrap();
    let path = std::ffi::CString::new(dir.path().to_str().unwrap()).unwrap();
    let mut model: *mut vp4d_image_model = null_mut();
    // SAFETY: a NUL-terminated path and a writable pointer, alive for the call.
    assert_eq!(unsafe { vp4d_image_model_load(path.as_ptr(), &mut model) }, VP4D_STATUS_OK);
    let mut info = vp4d_image_model_info {
        struct_size: std::mem::size_of::<vp4d_image_model_info>() as u32,
        ..Default::default()
    };
    // SAFETY: a live model, a writable info with its struct_size set.
    assert_eq!(unsafe { vp4d_image_model_get_info(model, &mut info) }, VP4D_STATUS_OK);
    assert_eq!((info.source, info.images, info.cameras, info.points), (VP4D_MODEL_SOURCE_COLMAP_TEXT, 12, 1, 0));

    let run = |d: &vp4d_cluster_desc| {
        let mut g: *mut vp4d_grouping = std::ptr::dangling_mut();
        // SAFETY: a live model, an initialised desc, a writable out.
        let status = unsafe { vp4d_cluster_run(model, d, &mut g) };
        if status == VP4D_STATUS_OK {
            // SAFETY: a grouping just made, freed once.
            unsafe { vp4d_grouping_free(g) };
            return (status, String::new());
        }
        assert_eq!(g, std::ptr::dangling_mut(), "out untouched on failure");
        (status, last_error())
    };
    let mut d = vp4d_cluster_desc {
        struct_size: 64,
        method: 99,
        size: 5,
        clusters: 5,
        seed: 1,
        has_ground: 7,
        reserved: 0,
        ground: [1.0; 4],
    };
    // SAFETY: `d` is writable.
    assert_eq!(unsafe { vp4d_cluster_desc_init(&mut d) }, VP4D_STATUS_OK);
    assert_eq!(
        d,
        vp4d_cluster_desc {
            struct_size: 64,
            method: VP4D_CLUSTER_SHARED_POINTS,
            size: 0,
            clusters: 0,
            seed: 0,
            has_ground: 0,
            reserved: 0,
            ground: [0.0; 4]
        }
    );
    let invalid = |m: &str| (VP4D_STATUS_INVALID_ARGUMENT, m.to_string());
    assert_eq!(
        run(&d),
        invalid("desc.size = 0 and desc.clusters = 0: set exactly one of them (a group size or a cluster count)")
    );
    d.size = 4;
    // Shared points, ray-ground and the fitted ground need tie points.
    assert_eq!(
        run(&d),
        invalid("points3D = none: shared-points needs SfM tie points with their tracks (points3D.txt or points3D.bin)")
    );
    d.method = VP4D_CLUSTER_RAY_GROUND;
    assert_eq!(
        run(&d),
        invalid(
            "desc.ground = none: ray-ground needs a ground plane: fewer than 3 tie points, or no plane through \
             them with the cameras on one side; give one (desc.has_ground = 1)"
        )
    );
    d.has_ground = 1;
    d.ground = [0.0, 0.0, 1.0, -0.5];
    assert_eq!(run(&d).0, VP4D_STATUS_OK);
    d.ground[0] = f64::INFINITY;
    assert_eq!(run(&d), invalid("desc.ground[0] = inf: the plane's coefficients must be finite"));
    d.ground = [0.0; 4];
    assert_eq!(
        run(&d),
        invalid("desc.ground = 0,0,0,0: expected a x + b y + c z + d = 0 with a finite, non-zero normal (a, b, c)")
    );
    d.has_ground = 0;
    // Grid does without tie points: the plane across the mean view direction.
    d.method = VP4D_CLUSTER_GRID;
    assert_eq!(run(&d).0, VP4D_STATUS_OK);
    d.size = 13;
    assert_eq!(run(&d), invalid("desc.size = 13: must be within 1..=12 (the model's images)"));
    d.size = 0;
    d.clusters = 13;
    assert_eq!(run(&d), invalid("desc.clusters = 13: must be within 1..=12 (the model's images)"));
    d.size = 2;
    assert_eq!(run(&d), invalid("desc.size = 2 and desc.clusters = 13: set exactly one of them, the other 0"));
    d.size = 0;
    d.clusters = 2;
    d.method = 4;
    assert_eq!(
        run(&d),
        invalid(
            "desc.method = 4: expected VP4D_CLUSTER_SEQUENCE (0), _GRID (1), _RAY_GROUND (2) or _SHARED_POINTS (3)"
        )
    );
    d.method = VP4D_CLUSTER_SEQUENCE;
    d.struct_size = 60;
    assert_eq!(run(&d), invalid("desc.struct_size = 60: expected at least 64 (set it to sizeof(vp4d_cluster_desc))"));

    // A misaligned info is refused, not written.
    let mut raw = [0u64; 5];
    let misaligned = (raw.as_mut_ptr() as *mut u8).wrapping_add(4) as *mut vp4d_image_model_info;
    // SAFETY: a live model; `misaligned` points into `raw` with room for the
    // struct, and vp4d must reject it before any access.
    assert_eq!(unsafe { vp4d_image_model_get_info(model, misaligned) }, VP4D_STATUS_INVALID_ARGUMENT);
    assert!(
        last_error().starts_with("info = 0x") && last_error().ends_with(": not aligned to 8 bytes"),
        "{}",
        last_error()
    );
    assert_eq!(raw, [0u64; 5]);

    // A grouping's queries: out-of-range groups, short buffers.
    d.struct_size = 64;
    let mut g: *mut vp4d_grouping = null_mut();
    // SAFETY: a live model, an initialised desc, a writable out.
    assert_eq!(unsafe { vp4d_cluster_run(model, &d, &mut g) }, VP4D_STATUS_OK);
    let (mut ids, mut len) = ([0u32; 8], 99usize);
    // SAFETY: a live grouping, 8 writable ids, a writable len.
    assert_eq!(unsafe { vp4d_grouping_get_group(g, 2, ids.as_mut_ptr(), 8, &mut len) }, VP4D_STATUS_OUT_OF_RANGE);
    assert_eq!((last_error().as_str(), len), ("index = 2: the grouping has 2 groups", 99));
    // SAFETY: as above, with a capacity of 5 of the 8.
    assert_eq!(unsafe { vp4d_grouping_get_group(g, 1, ids.as_mut_ptr(), 5, &mut len) }, VP4D_STATUS_BUFFER_TOO_SMALL);
    assert_eq!((last_error().as_str(), len, ids), ("out holds 5 image ids, 6 are needed", 6, [0; 8]));
    // SAFETY: as above.
    assert_eq!(unsafe { vp4d_grouping_get_group(g, 1, ids.as_mut_ptr(), 8, &mut len) }, VP4D_STATUS_OK);
    let want: Vec<u32> = bare.images[6..].iter().map(|i| i.id).collect();
    assert_eq!((&ids[..6], len), (&want[..], 6));
    // SAFETY: each handle is live, freed once, and not used afterwards.
    unsafe {
        vp4d_image_model_free(model);
        vp4d_grouping_free(g);
    }
}
