//! Shared by the integration tests: where the GreedyPerspectives corpus is.
#![allow(dead_code)]

pub mod abi;
pub mod catalogue;
pub mod cc;
pub mod gl;
pub mod pinhole;
pub mod python;
pub mod synth;

use std::path::PathBuf;

use vp4d::coverage::Query;
use vp4d::plan::Lattice;
use vp4d::world::{DronePose, World};

/// The corpus folder: `$VP4D_CORPUS`, else `../shared/corpus/greedy-perspectives`
/// beside the repository (where CI has it). A test calls [`have_corpus`]
/// first; past that, a missing corpus fails it.
pub fn corpus_dir() -> PathBuf {
    let dir = corpus_path();
    assert!(
        dir.join("split/seq.yaml").is_file(),
        "GreedyPerspectives corpus not found at {} (set VP4D_CORPUS)",
        dir.display()
    );
    dir
}

fn corpus_path() -> PathBuf {
    std::env::var_os("VP4D_CORPUS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/corpus/greedy-perspectives")))
}

/// Whether the GreedyPerspectives corpus is here, for a test that reads it
/// (`if !common::have_corpus() { return; }`). Without it the test says on
/// stderr that it is skipped and how to run it, and returns: a fresh clone
/// has no `../shared`. `VP4D_REQUIRE_CORPUS=1` (CI sets it) fails the test
/// instead, so that CI cannot pass by skipping.
pub fn have_corpus() -> bool {
    let dir = corpus_path();
    if dir.join("split/seq.yaml").is_file() {
        return true;
    }
    let test = std::thread::current().name().unwrap_or("this test").to_string();
    assert_ne!(
        std::env::var("VP4D_REQUIRE_CORPUS").as_deref(),
        Ok("1"),
        "{test}: VP4D_REQUIRE_CORPUS=1 but the GreedyPerspectives corpus is not at {}",
        dir.display()
    );
    skip_note(&format!(
        "skipped {test}: no GreedyPerspectives corpus at {} (set VP4D_CORPUS to its folder, or put it at \
         ../shared/corpus/greedy-perspectives beside the repository, to run it)",
        dir.display()
    ));
    false
}

/// The Khronos glTF samples (`../shared/assets/khronos`, beside the
/// repository) when they are there; else, like [`have_corpus`], a skip line
/// on stderr and `None`, or a failure when `VP4D_REQUIRE_ASSETS=1` (CI).
pub fn khronos_assets() -> Option<PathBuf> {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/khronos"));
    if dir.join("CesiumMan.gltf").is_file() {
        return Some(dir);
    }
    let test = std::thread::current().name().unwrap_or("this test").to_string();
    assert_ne!(
        std::env::var("VP4D_REQUIRE_ASSETS").as_deref(),
        Ok("1"),
        "{test}: VP4D_REQUIRE_ASSETS=1 but the Khronos glTF assets are not at {}",
        dir.display()
    );
    skip_note(&format!(
        "skipped {test}: no Khronos glTF assets at {} (put ../shared/assets/khronos beside the repository to run it)",
        dir.display()
    ));
    None
}

/// Writes `line` to the process's stderr, past libtest's capture (which
/// hides a passing test's `eprintln!`): a skipped test must say so in the
/// output of a plain `cargo test`.
pub fn skip_note(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "{line}");
}

/// The five experiments.
pub const EXPERIMENTS: [&str; 5] = ["split", "large", "merge", "corridor", "forest"];
/// Planner files per experiment.
pub const FILES: [&str; 4] = ["seq", "nocol", "rr", "form"];

/// Where cargo left `libvp4d.a` and `libvp4d.so` for this test run: the
/// test binary's own `deps` folder (a plain `cargo test` builds every crate
/// type there; only `cargo build` copies them one level up).
pub fn lib_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test binary path");
    let deps = exe.parent().expect("deps folder").to_path_buf();
    for dir in [deps.clone(), deps.parent().expect("profile folder").to_path_buf()] {
        if dir.join("libvp4d.a").is_file() && dir.join("libvp4d.so").is_file() {
            return dir;
        }
    }
    panic!("libvp4d.a / libvp4d.so not found next to {}", exe.display());
}

/// A deterministic uniform number in [0, 1).
pub fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

/// Random lattice states (free cells, any heading and step) and random
/// continuous poses of a world's drones.
pub fn random_queries(w: &World, n: usize, seed: u64) -> Vec<Query> {
    let mut seed = seed;
    let m = w.map();
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let d = (lcg(&mut seed) * w.drones().len() as f64) as usize;
        let drone = &w.drones()[d];
        let t = (lcg(&mut seed) * w.time().horizon as f64) as usize;
        let (i, j) = ((lcg(&mut seed) * m.nx() as f64) as usize, (lcg(&mut seed) * m.ny() as f64) as usize);
        if m.is_obstacle(i, j, drone.start.z) {
            continue;
        }
        let pose = if out.len() % 4 == 3 {
            let c = m.cell_center(i, j);
            DronePose::new(
                c.x + lcg(&mut seed) - 0.5,
                c.y + lcg(&mut seed) - 0.5,
                1.0 + 6.0 * lcg(&mut seed),
                lcg(&mut seed) * 7.0,
            )
        } else {
            let lattice = Lattice::new(w, d);
            let k = (lcg(&mut seed) * w.lattice().headings as f64) as u16;
            lattice.pose(vp4d::plan::State { i: i as u16, j: j as u16, k, t: t as u32, ..Default::default() })
        };
        out.push(Query { camera: drone.camera, pose, t });
    }
    out
}

/// Writes `<exp>/<file>.yaml` of the corpus, edited by `edit`, into `dir`
/// as `name` (with the experiment's `map.npy` beside it, where the importer
/// finds it) and returns its path.
pub fn corpus_variant(
    dir: &std::path::Path,
    exp: &str,
    file: &str,
    name: &str,
    edit: impl Fn(&str) -> String,
) -> PathBuf {
    let src = corpus_dir().join(exp);
    let text = std::fs::read_to_string(src.join(format!("{file}.yaml"))).unwrap();
    let edited = edit(&text);
    assert_ne!(edited, text, "the edit of {exp}/{file}.yaml changed nothing");
    std::fs::copy(src.join("map.npy"), dir.join("map.npy")).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, edited).unwrap();
    path
}

/// A GreedyPerspectives file's text with an empty `agents` list.
pub fn without_agents(text: &str) -> String {
    let cut = text.find("    agents:").expect("an agents list");
    format!("{}    agents: []\n", &text[..cut])
}

/// A bundled scenario (`examples/scenarios/<file>`) as it is.
#[allow(dead_code)]
pub fn bundled(file: &str) -> vp4d::Scenario {
    vp4d::Scenario::load(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios").join(file))
        .unwrap()
}

/// A bundled scenario (`examples/scenarios/<file>`, YAML or JSON) on the hop
/// lattice (`motion: limits`) instead of its dynamic one: for the tests of
/// what the motion model does not touch (the GPU against the CPU, the
/// simulator's statistics, the hop lattice itself).
#[allow(dead_code)]
pub fn bundled_on_limits(file: &str) -> vp4d::Scenario {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios");
    let text = std::fs::read_to_string(dir.join(file)).unwrap();
    let (text, format) = if file.ends_with(".json") {
        (text.replace("\"motion\": \"dynamic\"", "\"motion\": \"limits\""), vp4d::scenario::Format::Json)
    } else {
        (text.replace("  motion: dynamic\n", "  motion: limits\n"), vp4d::scenario::Format::Yaml)
    };
    let s = vp4d::Scenario::from_text(&text, format, &dir).unwrap();
    assert_eq!(s.world.lattice().motion, vp4d::world::MotionModel::Limits, "{file}");
    s
}
