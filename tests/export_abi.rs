//! `vp4d_smooth_export` against `vp4d export`: a plan made and smoothed
//! through the C ABI writes, in every format, the bytes the program writes
//! for the same plan (read back from the plan's own JSON); bad requests get
//! errors naming the desc field, and outputs stay untouched.

mod common;

use std::ffi::{CStr, CString};
use std::path::Path;
use std::process::Command;
use std::ptr::{null, null_mut};

use vp4d::ffi::*;

fn last_error() -> String {
    // SAFETY: vp4d_last_error_message returns a NUL-terminated string that
    // stays valid until the next vp4d call on this thread.
    unsafe { CStr::from_ptr(vp4d_last_error_message()) }.to_string_lossy().into_owned()
}

/// A world, its plan and the plan's smoothing, made through the C ABI.
struct Handles {
    world: *mut vp4d_world,
    plan: *mut vp4d_plan,
    smooth: *mut vp4d_smooth,
}

impl Drop for Handles {
    fn drop(&mut self) {
        // SAFETY: each is NULL or a live handle this test made, freed once.
        unsafe {
            vp4d_smooth_free(self.smooth);
            vp4d_plan_free(self.plan);
            vp4d_world_free(self.world);
        }
    }
}

fn handles(scenario: &Path) -> Handles {
    let mut h = Handles { world: null_mut(), plan: null_mut(), smooth: null_mut() };
    let path = CString::new(scenario.to_str().unwrap()).unwrap();
    let mut desc = common::abi::desc_init(vp4d_plan_desc_init);
    desc.planner = VP4D_PLANNER_SEQUENTIAL;
    desc.backend = VP4D_BACKEND_CPU;
    // A coarse render: the plan is only the input here.
    desc.render_scale = 0.05;
    // SAFETY: valid C strings, descriptors and out-pointers, as a C caller passes them.
    unsafe {
        assert_eq!(vp4d_world_load(path.as_ptr(), &mut h.world), VP4D_STATUS_OK, "{}", last_error());
        assert_eq!(vp4d_plan_run(h.world, &desc, &mut h.plan), VP4D_STATUS_OK, "{}", last_error());
        assert_eq!(vp4d_plan_smooth(h.world, h.plan, null(), &mut h.smooth), VP4D_STATUS_OK, "{}", last_error());
    }
    h
}

/// The plan as `vp4d plan --json` writes it.
fn plan_json(h: &Handles) -> String {
    let mut len = 0usize;
    // SAFETY: a live plan; the length query, then a buffer of that length.
    unsafe {
        assert_eq!(vp4d_plan_to_json(h.plan, null_mut(), 0, &mut len), VP4D_STATUS_BUFFER_TOO_SMALL);
        let mut buf = vec![0u8; len];
        assert_eq!(vp4d_plan_to_json(h.plan, buf.as_mut_ptr().cast(), len, &mut len), VP4D_STATUS_OK);
        CStr::from_bytes_with_nul(&buf).unwrap().to_str().unwrap().to_string()
    }
}

/// `vp4d_smooth_export` as a C caller does it: the length, then the bytes.
fn export(h: &Handles, desc: &vp4d_export_desc) -> Result<Vec<u8>, (vp4d_status, String)> {
    let mut len = 0usize;
    // SAFETY: live handles, a filled desc, and a buffer of the length asked.
    unsafe {
        let s = vp4d_smooth_export(h.world, h.smooth, desc, null_mut(), 0, &mut len);
        if s != VP4D_STATUS_BUFFER_TOO_SMALL {
            return Err((s, last_error()));
        }
        let mut buf = vec![0u8; len];
        let s = vp4d_smooth_export(h.world, h.smooth, desc, buf.as_mut_ptr(), len, &mut len);
        assert_eq!(s, VP4D_STATUS_OK, "{}", last_error());
        assert_eq!(len, buf.len());
        Ok(buf)
    }
}

/// Format code, the CLI's arguments, the drone of the one-drone formats,
/// altitude code, binary (a `.glb` out for the CLI), with scene.
type Case<'a> = (u32, Vec<&'a str>, u32, u32, u32, u32);

const GEO: [f64; 4] = [47.3769, 8.5417, 408.0, 30.0];

#[test]
fn every_format_through_the_c_abi_is_the_programs_file_byte_for_byte() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = root.join("examples/scenarios/split.yaml");
    let h = handles(&scenario);
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("plan.json");
    std::fs::write(&plan, plan_json(&h)).unwrap();
    let geo = GEO.map(|v| v.to_string()).join(",");

    let cases: Vec<Case> = vec![
        (VP4D_EXPORT_CSV, vec!["--format", "csv"], VP4D_EXPORT_ALL_DRONES, 0, 0, 0),
        (
            VP4D_EXPORT_CSV,
            vec!["--format", "csv", "--rate", "7.5", "--altitude", "ground"],
            VP4D_EXPORT_ALL_DRONES,
            VP4D_ALTITUDE_GROUND,
            0,
            0,
        ),
        (VP4D_EXPORT_JSON, vec!["--format", "json"], VP4D_EXPORT_ALL_DRONES, 0, 0, 0),
        (VP4D_EXPORT_KML, vec!["--format", "kml"], VP4D_EXPORT_ALL_DRONES, 0, 0, 0),
        (VP4D_EXPORT_USD, vec!["--format", "usd", "--with-scene"], VP4D_EXPORT_ALL_DRONES, 0, 0, 1),
        (VP4D_EXPORT_GLTF, vec!["--format", "gltf"], VP4D_EXPORT_ALL_DRONES, 0, 0, 0),
        (VP4D_EXPORT_GLTF, vec!["--format", "gltf", "--with-scene"], VP4D_EXPORT_ALL_DRONES, 0, 1, 1),
        (VP4D_EXPORT_QGC_PLAN, vec!["--format", "qgc-plan"], 2, 0, 0, 0),
        (VP4D_EXPORT_LITCHI, vec!["--format", "litchi", "--altitude", "ground"], 1, VP4D_ALTITUDE_GROUND, 0, 0),
        (VP4D_EXPORT_WPML, vec!["--format", "wpml"], 3, 0, 0, 0),
        (
            VP4D_EXPORT_WPML,
            vec!["--format", "wpml", "--rate", "2", "--altitude", "ellipsoid"],
            0,
            VP4D_ALTITUDE_ELLIPSOID,
            0,
            0,
        ),
    ];
    for (n, (format, args, drone, altitude, binary, scene)) in cases.into_iter().enumerate() {
        let ext = if binary == 1 { "glb" } else { "out" };
        let out = dir.path().join(format!("case{n}.{ext}"));
        let mut cli: Vec<&str> = vec!["export", scenario.to_str().unwrap(), "--plan", plan.to_str().unwrap()];
        cli.extend(["--geo", &geo, "--no-score", "--out", out.to_str().unwrap()]);
        cli.extend(args.iter().copied());
        let o = Command::new(env!("CARGO_BIN_EXE_vp4d")).args(&cli).env("VP4D_GPU", "off").output().unwrap();
        assert!(o.status.success(), "{cli:?}: {}", String::from_utf8_lossy(&o.stderr));
        // The one-drone formats write OUT-d<k> per drone.
        let file = if drone == VP4D_EXPORT_ALL_DRONES {
            out.clone()
        } else {
            dir.path().join(format!("case{n}-d{drone}.{ext}"))
        };
        let want = std::fs::read(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));

        let mut desc = common::abi::desc_init(vp4d_export_desc_init);
        desc.format = format;
        desc.drone = drone;
        desc.altitude = altitude;
        desc.binary = binary;
        desc.with_scene = scene;
        desc.use_geo = 1;
        [desc.geo_latitude, desc.geo_longitude, desc.geo_altitude, desc.geo_heading] = GEO;
        if let Some(i) = args.iter().position(|a| *a == "--rate") {
            desc.rate = args[i + 1].parse().unwrap();
        }
        let got = export(&h, &desc).unwrap_or_else(|e| panic!("{args:?}: {e:?}"));
        if format == VP4D_EXPORT_JSON {
            // The report's wall time differs between two smoothings; the rest is the same.
            let mut a: serde_json::Value = serde_json::from_slice(&got).unwrap();
            let mut b: serde_json::Value = serde_json::from_slice(&want).unwrap();
            for v in [&mut a, &mut b] {
                v["smoothing"].as_object_mut().unwrap().remove("wall_seconds");
            }
            assert_eq!(a, b, "{args:?}");
        } else {
            assert!(got == want, "{args:?}: {} bytes from C, {} from the program", got.len(), want.len());
        }
    }
}

#[test]
fn bad_export_requests_name_the_desc_field_and_leave_the_buffer_alone() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let h = handles(&root.join("examples/scenarios/split.yaml"));
    let good = {
        let mut d = common::abi::desc_init(vp4d_export_desc_init);
        d.use_geo = 1;
        [d.geo_latitude, d.geo_longitude, d.geo_altitude, d.geo_heading] = GEO;
        d
    };
    assert_eq!(good.format, VP4D_EXPORT_CSV, "the default is CSV");
    assert_eq!(good.drone, VP4D_EXPORT_ALL_DRONES);
    let with = |f: &dyn Fn(&mut vp4d_export_desc)| {
        let mut d = good;
        f(&mut d);
        d
    };
    let cases: Vec<(vp4d_export_desc, vp4d_status, &str)> = vec![
        (with(&|d| d.format = 0), VP4D_STATUS_INVALID_ARGUMENT, "desc.format = 0"),
        (with(&|d| d.format = 99), VP4D_STATUS_INVALID_ARGUMENT, "desc.format = 99"),
        (with(&|d| d.altitude = 4), VP4D_STATUS_INVALID_ARGUMENT, "desc.altitude = 4"),
        (with(&|d| d.rate = f64::NAN), VP4D_STATUS_INVALID_ARGUMENT, "desc.rate = NaN"),
        (with(&|d| d.rate = 2000.0), VP4D_STATUS_INVALID_ARGUMENT, "desc.rate = 2000"),
        (with(&|d| d.rate = -1.0), VP4D_STATUS_INVALID_ARGUMENT, "desc.rate = -1"),
        (with(&|d| d.with_scene = 1), VP4D_STATUS_INVALID_ARGUMENT, "desc.with_scene = csv"),
        (with(&|d| d.with_scene = 2), VP4D_STATUS_INVALID_ARGUMENT, "desc.with_scene = 2"),
        (with(&|d| d.use_geo = 3), VP4D_STATUS_INVALID_ARGUMENT, "desc.use_geo = 3"),
        (with(&|d| d.reserved = 1), VP4D_STATUS_INVALID_ARGUMENT, "desc.reserved = 1"),
        (with(&|d| d.geo_latitude = 91.0), VP4D_STATUS_INVALID_ARGUMENT, "desc.geo_latitude = 91"),
        (with(&|d| d.drone = 4), VP4D_STATUS_INVALID_ARGUMENT, "desc.drone = 4"),
        // split.yaml has no geo of its own.
        (with(&|d| (d.format, d.use_geo) = (VP4D_EXPORT_KML, 0)), VP4D_STATUS_INVALID_ARGUMENT, "desc.use_geo = kml"),
        (with(&|d| d.format = VP4D_EXPORT_WPML), VP4D_STATUS_INVALID_ARGUMENT, "desc.drone = VP4D_EXPORT_ALL_DRONES"),
        (
            with(&|d| (d.format, d.drone, d.altitude) = (VP4D_EXPORT_LITCHI, 0, VP4D_ALTITUDE_ELLIPSOID)),
            VP4D_STATUS_INVALID_ARGUMENT,
            "desc.altitude = ellipsoid",
        ),
        (
            with(&|d| (d.format, d.altitude) = (VP4D_EXPORT_USD, VP4D_ALTITUDE_GROUND)),
            VP4D_STATUS_INVALID_ARGUMENT,
            "not altitudes",
        ),
        (with(&|d| d.struct_size = 8), VP4D_STATUS_INVALID_ARGUMENT, "desc.struct_size = 8"),
    ];
    for (desc, status, want) in &cases {
        let mut buf = [0x5au8; 64];
        let mut len = 7usize;
        // SAFETY: live handles, a desc, a 64-byte buffer and its length.
        let s = unsafe { vp4d_smooth_export(h.world, h.smooth, desc, buf.as_mut_ptr(), buf.len(), &mut len) };
        assert_eq!(s, *status, "{want}: {}", last_error());
        assert!(last_error().contains(want), "want {want:?} in {:?}", last_error());
        assert!(buf.iter().all(|&b| b == 0x5a) && len == 7, "{want}: outputs untouched");
    }

    // A short buffer: the length is reported, the buffer untouched.
    let mut buf = [0x5au8; 16];
    let mut len = 0usize;
    // SAFETY: as above.
    unsafe {
        assert_eq!(
            vp4d_smooth_export(h.world, h.smooth, &good, buf.as_mut_ptr(), 16, &mut len),
            VP4D_STATUS_BUFFER_TOO_SMALL
        );
        assert!(len > 16 && buf.iter().all(|&b| b == 0x5a));
        assert_eq!(
            vp4d_smooth_export(h.world, h.smooth, &good, buf.as_mut_ptr(), 16, null_mut()),
            VP4D_STATUS_NULL_ARGUMENT
        );
        assert_eq!(vp4d_smooth_export(null(), h.smooth, &good, null_mut(), 0, &mut len), VP4D_STATUS_NULL_ARGUMENT);
        assert_eq!(last_error(), "world is NULL");
        assert_eq!(vp4d_smooth_export(h.world, null(), &good, null_mut(), 0, &mut len), VP4D_STATUS_NULL_ARGUMENT);
        assert_eq!(last_error(), "smooth is NULL");
        // desc NULL: the defaults (CSV of every drone at 20 Hz, no geo columns without a geo origin).
        assert_eq!(
            vp4d_smooth_export(h.world, h.smooth, null(), null_mut(), 0, &mut len),
            VP4D_STATUS_BUFFER_TOO_SMALL
        );
        let mut csv = vec![0u8; len];
        assert_eq!(vp4d_smooth_export(h.world, h.smooth, null(), csv.as_mut_ptr(), len, &mut len), VP4D_STATUS_OK);
        assert!(csv.starts_with(b"drone,t,x,y,z,yaw,pitch,vx,vy,vz\n"));
    }
}
