//! Writes the generated part of the seed corpora (`fuzz/seed.sh` copies the
//! bundled files beside them): every example and corpus scenario written
//! back as native YAML, JSON and TOML, `.npy` maps of every dtype and both
//! orders, small glTF scenes (animated, skinned, morphing, with cameras) as
//! `.glb` and as `.gltf` with an embedded buffer, COLMAP models in text and
//! binary and as pose CSVs (from the tests' synthetic reconstruction), and
//! plan JSON of the bundled `tiny` world, and pseudo-random inputs for the
//! C ABI target.
//!
//! Usage: `seed OUT_DIR [CORPUS_DIR]`; each target's seeds go to
//! `OUT_DIR/<target>/`.

use std::f64::consts::FRAC_PI_2;
use std::fs;
use std::path::{Path, PathBuf};

use glam::DQuat;
use serde_json::json;
use vp4d::Scenario;
use vp4d::cluster::colmap;
use vp4d::scenario::Format;

#[path = "../../../tests/common/gltf_writer.rs"]
mod gltf_writer;
#[path = "../../../tests/common/synth.rs"]
mod synth;

use gltf_writer::{Gltf, TETRA, TETRA_TRIS, TRIANGLES, base64};
// `cargo fuzz build` instruments every binary of this crate for coverage;
// libFuzzer provides the counters' symbols (its `main` stays unused).
use libfuzzer_sys as _;

fn put(out: &Path, target: &str, name: &str, bytes: &[u8]) {
    let dir = out.join(target);
    fs::create_dir_all(&dir).expect("create a corpus folder");
    fs::write(dir.join(name), bytes).expect("write a seed");
}

/// The files under `dir` with one of `exts`, sorted.
fn files(dir: &Path, exts: &[&str]) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().and_then(|e| e.to_str()).is_some_and(|e| exts.contains(&e)))
        .collect();
    v.sort();
    v
}

/// Every loadable scenario written back as a native file in each format.
fn scenarios(out: &Path, repo: &Path, corpus: &Path) {
    let mut sources: Vec<(String, PathBuf)> = Vec::new();
    for p in files(&repo.join("examples/scenarios"), &["yaml", "json", "toml"]) {
        sources.push((p.file_stem().unwrap().to_string_lossy().into_owned(), p));
    }
    for exp in ["split", "large", "merge", "corridor", "forest"] {
        for p in files(&corpus.join(exp), &["yaml"]) {
            sources.push((format!("gp-{exp}-{}", p.file_stem().unwrap().to_string_lossy()), p));
        }
    }
    sources.push(("street".into(), repo.join("examples/scenes/street.glb")));
    for (name, path) in sources {
        let Ok(s) = Scenario::load(&path) else {
            eprintln!("seed: {} does not load, skipped", path.display());
            continue;
        };
        for (format, target, ext) in [
            (Format::Yaml, "scenario_yaml", "yaml"),
            (Format::Json, "scenario_json", "json"),
            (Format::Toml, "scenario_toml", "toml"),
        ] {
            let Ok(text) = s.to_native(format) else { continue };
            // A scene is named by its path as loaded; the fuzz targets keep a
            // copy beside the scenario under its own name.
            let text = text.replace(&path.display().to_string(), "street.glb");
            put(out, target, &format!("native-{name}.{ext}"), text.as_bytes());
        }
    }
}

/// A `.npy` file: header for `descr`, order and shape, then `data`.
fn npy(major: u8, descr: &str, fortran: bool, shape: &str, data: &[u8]) -> Vec<u8> {
    let order = if fortran { "True" } else { "False" };
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': {order}, 'shape': {shape}, }}");
    let lead = if major == 1 { 10 } else { 12 };
    while (lead + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY".to_vec();
    out.extend_from_slice(&[major, 0]);
    if major == 1 {
        out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    } else {
        out.extend_from_slice(&(header.len() as u32).to_le_bytes());
    }
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(data);
    out
}

fn npys(out: &Path) {
    let vals = [0.0f64, 1.0, 2.5, 0.0, 3.0, 0.0, 0.0, 4.0, 1.0, 0.0, 0.5, 2.0];
    let f8: Vec<u8> = vals.iter().flat_map(|v| v.to_le_bytes()).collect();
    let f8be: Vec<u8> = vals.iter().flat_map(|v| v.to_be_bytes()).collect();
    let f4: Vec<u8> = vals.iter().flat_map(|&v| (v as f32).to_le_bytes()).collect();
    let i8: Vec<u8> = vals.iter().flat_map(|&v| (v as i64).to_le_bytes()).collect();
    let i4: Vec<u8> = vals.iter().flat_map(|&v| (v as i32).to_le_bytes()).collect();
    let i2: Vec<u8> = vals.iter().flat_map(|&v| (v as i16).to_le_bytes()).collect();
    let u1: Vec<u8> = vals.iter().map(|&v| v as u8).collect();
    let u2: Vec<u8> = vals.iter().flat_map(|&v| (v as u16).to_le_bytes()).collect();
    let u4: Vec<u8> = vals.iter().flat_map(|&v| (v as u32).to_le_bytes()).collect();
    let seeds: [(&str, Vec<u8>); 12] = [
        ("f8", npy(1, "<f8", false, "(3, 4)", &f8)),
        ("f8-fortran", npy(1, "<f8", true, "(3, 4)", &f8)),
        ("f8-big-endian", npy(1, ">f8", false, "(4, 3)", &f8be)),
        ("f8-v2", npy(2, "<f8", false, "(2, 6)", &f8)),
        ("f4", npy(1, "<f4", false, "(3, 4)", &f4)),
        ("i8", npy(1, "<i8", false, "(3, 4)", &i8)),
        ("i4", npy(1, "<i4", true, "(6, 2)", &i4)),
        ("i2", npy(1, "<i2", false, "(3, 4)", &i2)),
        ("u1", npy(1, "|u1", false, "(12, 1)", &u1)),
        ("u2", npy(1, "<u2", false, "(1, 12)", &u2)),
        ("u4", npy(1, "<u4", false, "(3, 4)", &u4)),
        ("one-cell", npy(1, "<f8", false, "(1, 1)", &f8[..8])),
    ];
    for (name, bytes) in seeds {
        put(out, "heightmap_npy", &format!("{name}.npy"), &bytes);
    }
    let csvs = [
        ("plain", "0,1,2\n3,0,0\n"),
        ("spaced-comments", "# heights\n 0 , 1 ,2\n\n3, 0 ,0.5 # note\n"),
        ("one-cell", "7\n"),
        ("exponents", "1e0,2.5E-1,0\n-0,inf,nan\n"),
    ];
    for (name, text) in csvs {
        put(out, "heightmap_csv", &format!("{name}.csv"), text.as_bytes());
    }
}

fn ground(g: &mut Gltf) {
    let q = g.mesh(
        &[[-4.0, 0.0, -4.0], [4.0, 0.0, -4.0], [4.0, 0.0, 4.0], [-4.0, 0.0, 4.0]],
        &[[0, 2, 1], [0, 3, 2]],
        TRIANGLES,
    );
    g.node(json!({"name": "Ground", "mesh": q}));
}

fn camera(g: &mut Gltf) {
    let c = g.camera(0.8, Some(1.5));
    let q = DQuat::from_rotation_x(-0.6);
    g.node(json!({"name": "Cam", "camera": c, "translation": [0.0, 4.0, 6.0],
        "rotation": [q.x as f32, q.y as f32, q.z as f32, q.w as f32]}));
}

fn scenes() -> Vec<(&'static str, Gltf)> {
    let mut out = Vec::new();
    for interp in ["LINEAR", "STEP", "CUBICSPLINE"] {
        let mut g = Gltf::new();
        ground(&mut g);
        let t = g.mesh(&TETRA, &TETRA_TRIS, TRIANGLES);
        let runner = g.node(json!({"name": "Runner", "mesh": t}));
        let keys = [0.0f32, 1.0, 2.0];
        let xs: Vec<f32> = if interp == "CUBICSPLINE" {
            keys.iter().flat_map(|&k| [0.5, 0.0, 0.0, k, 0.0, 0.0, 0.5, 0.0, 0.0]).collect()
        } else {
            keys.iter().flat_map(|&k| [k, 0.0, 0.0]).collect()
        };
        g.animate(runner, "translation", interp, &keys, &xs);
        camera(&mut g);
        out.push((interp, g));
    }
    // A turning actor under a moving parent, with scene extras.
    let mut g = Gltf::new();
    ground(&mut g);
    let t = g.mesh(&TETRA, &TETRA_TRIS, TRIANGLES);
    let child = g.node(json!({"name": "Walker", "mesh": t, "translation": [1.0, 0.0, 0.0]}));
    let parent = g.node(json!({"name": "Cart", "children": [child]}));
    let rot: Vec<f32> = [0.0, FRAC_PI_2, 2.0 * FRAC_PI_2]
        .iter()
        .flat_map(|&a| {
            let q = DQuat::from_rotation_y(a);
            [q.x as f32, q.y as f32, q.z as f32, q.w as f32]
        })
        .collect();
    g.animate(parent, "rotation", "LINEAR", &[0.0, 1.0, 2.0], &rot);
    g.scene_extras = Some(json!({"vp4d": {"step": 0.25, "cell_size": 0.5}}));
    camera(&mut g);
    out.push(("hierarchy", g));
    // A skinned mesh: the base follows a bone.
    let mut g = Gltf::new();
    ground(&mut g);
    let m = g.mesh(&TETRA, &TETRA_TRIS, TRIANGLES);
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
    g.node(json!({"name": "Body", "mesh": m, "skin": 0}));
    g.animate(j1, "translation", "LINEAR", &[0.0, 1.0], &[0.0, 0.0, 0.0, 2.0, 0.0, 0.0]);
    camera(&mut g);
    out.push(("skin", g));
    // A morphing mesh with weights animated.
    let mut g = Gltf::new();
    ground(&mut g);
    let m = g.mesh(&TETRA, &TETRA_TRIS, TRIANGLES);
    let offsets: Vec<f32> = [[0.0f32, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]].concat();
    let target = g.floats(&offsets, "VEC3");
    g.meshes[m]["primitives"][0]["targets"] = json!([{"POSITION": target}]);
    g.meshes[m]["weights"] = json!([0.0]);
    let n = g.node(json!({"name": "Blob", "mesh": m, "extras": {"vp4d": {"role": "actor"}}}));
    g.animate(n, "weights", "LINEAR", &[0.0, 1.0], &[0.0, 1.0]);
    camera(&mut g);
    out.push(("morph", g));
    out
}

fn gltfs(out: &Path, repo: &Path) {
    put(out, "gltf", "street.glb", &fs::read(repo.join("examples/scenes/street.glb")).expect("the bundled street"));
    for (name, g) in scenes() {
        put(out, "gltf", &format!("{name}.glb"), &g.to_glb());
        let uri = format!("data:application/octet-stream;base64,{}", base64(&g.bin));
        let text = serde_json::to_string_pretty(&g.json(Some(&uri))).expect("JSON");
        put(out, "gltf", &format!("{name}.gltf"), text.as_bytes());
    }
}

fn colmaps(out: &Path) {
    let tmp = std::env::temp_dir().join(format!("vp4d-seed-{}", std::process::id()));
    for (k, (b, per, pts)) in [(1usize, 3usize, 6usize), (2, 4, 10), (3, 3, 0)].into_iter().enumerate() {
        let scene = synth::buildings(b, 40.0, per, pts, 60.0, 4, 11 + k as u64);
        let model = scene.model;
        let dir = tmp.join(format!("m{k}"));
        fs::create_dir_all(&dir).expect("scratch");
        colmap::write_text(&model, &dir).expect("write text");
        let read = |n: &str| fs::read(dir.join(n)).expect("read back");
        let mut text = read("cameras.txt");
        text.extend_from_slice(b"\n=====\n");
        text.extend(read("images.txt"));
        if pts > 0 {
            text.extend_from_slice(b"\n=====\n");
            text.extend(read("points3D.txt"));
        }
        put(out, "colmap_text", &format!("model{k}.txt"), &text);
        colmap::write_binary(&model, &dir).expect("write binary");
        let (c, i) = (read("cameras.bin"), read("images.bin"));
        let mut bin = (c.len() as u32).to_le_bytes().to_vec();
        bin.extend((i.len() as u32).to_le_bytes());
        bin.extend(c);
        bin.extend(i);
        if pts > 0 {
            bin.extend(read("points3D.bin"));
        }
        put(out, "colmap_binary", &format!("model{k}.bin"), &bin);
        // The same cameras as a pose CSV: centre and camera-to-world rotation.
        let mut csv = String::from(if k == 1 {
            "name,x,y,z,qw,qx,qy,qz,fx,fy,cx,cy,width,height\n"
        } else {
            "x,y,z,qw,qx,qy,qz\n"
        });
        for im in &model.images {
            let c = im.center();
            let q = DQuat::from_xyzw(im.qvec[1], im.qvec[2], im.qvec[3], im.qvec[0]).conjugate();
            let pose = format!("{},{},{},{},{},{},{}", c.x, c.y, c.z, q.w, q.x, q.y, q.z);
            if k == 1 {
                csv.push_str(&format!("{},{pose},600,600,400,300,800,600\n", im.name));
            } else {
                csv.push_str(&format!("{pose}\n"));
            }
        }
        put(out, "colmap_csv", &format!("poses{k}.csv"), csv.as_bytes());
    }
    let _ = fs::remove_dir_all(&tmp);
}

fn plans(out: &Path, repo: &Path) {
    let s = Scenario::load(repo.join("examples/scenarios/tiny.json")).expect("tiny.json loads");
    for (name, kind) in
        [("sequential", vp4d::plan::PlannerKind::Sequential), ("formation", vp4d::plan::PlannerKind::Formation)]
    {
        let mut settings = vp4d::plan::PlanSettings::new(&s.world, kind);
        settings.coverage.render_scale = Some(0.02);
        let plan = vp4d::plan::run(&s.world, &settings, &mut |_| true).expect("tiny plans").expect("not cancelled");
        let json = vp4d::export::plan_json::plan_json(&s.world, &plan);
        put(out, "plan_json", &format!("tiny-{name}.json"), json.as_bytes());
        // Just the trajectories array, as `evaluate` also reads it.
        let v: serde_json::Value = serde_json::from_str(&json).expect("plan JSON");
        put(out, "plan_json", &format!("tiny-{name}-array.json"), v["trajectories"].to_string().as_bytes());
    }
}

/// Pseudo-random inputs for the structure-aware C ABI target (any bytes
/// decode to an input there), from a fixed seed so that seeding repeats.
fn randoms(out: &Path) {
    let mut state = 0x5EED_u64;
    let mut next = || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    for k in 0..16 {
        let bytes: Vec<u8> = (0..64 + 48 * k).map(|_| next() as u8).collect();
        put(out, "c_abi", &format!("random-{k:02}"), &bytes);
    }
}

fn main() {
    let mut args = std::env::args_os().skip(1);
    let out = PathBuf::from(args.next().expect("usage: seed OUT_DIR [CORPUS_DIR]"));
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("fuzz/ has a parent").to_path_buf();
    let corpus = args.next().map(PathBuf::from).unwrap_or_else(|| repo.join("../shared/corpus/greedy-perspectives"));
    scenarios(&out, &repo, &corpus);
    npys(&out);
    gltfs(&out, &repo);
    colmaps(&out);
    plans(&out, &repo);
    randoms(&out);
}
