//! What the fuzz targets share: the memory budget they run under, a scratch
//! folder per process with the side files that inputs may name, and numbers
//! for the structure-aware target that are mostly ordinary and sometimes
//! hostile.
//!
//! The targets live in `fuzz_targets/`; `README.md` says how to seed, run
//! them and reproduce what they find.

use std::path::{Path, PathBuf};
use std::sync::{Once, OnceLock};

use arbitrary::{Arbitrary, Result as ArbResult, Unstructured};

/// The memory budget every target sets (`vp4d::budget`): an input that asks
/// for more than this must be refused by vp4d's estimates (an error of kind
/// `TooLarge`), or by its checks of claimed lengths against the file (kind
/// `Parse`), before anything is allocated for it. What slips past them is
/// caught by libFuzzer: `run.sh` reads this constant and passes
/// `-malloc_limit_mb` at it (any one allocation over the budget is a finding;
/// checked in sanitizer builds) and `-rss_limit_mb` at it plus a headroom for
/// ASan's shadow and quarantine. Keep it written as `N << 20`.
pub const BUDGET: u64 = 256 << 20;

/// Sets the memory budget, once per process. Every target calls it first.
pub fn init() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        vp4d::budget::set_memory_budget(BUDGET).expect("the fuzz budget is above the minimum");
    });
}

/// This process's scratch folder: `$VP4D_FUZZ_TMP`, else `/dev/shm` (tmpfs:
/// the per-run file writes cost no disk), else the system's temporary
/// folder; a subfolder named after the process id, so that parallel runs
/// never share files. `run.sh` removes it after each target.
pub fn scratch() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let root = std::env::var_os("VP4D_FUZZ_TMP").map(PathBuf::from).unwrap_or_else(|| {
            let shm = Path::new("/dev/shm");
            if shm.is_dir() { shm.to_path_buf() } else { std::env::temp_dir() }
        });
        let dir = root.join(format!("vp4d-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("create the scratch folder");
        dir
    })
}

/// A subfolder of [`scratch`] for one purpose, created on first use.
pub fn subdir(name: &str) -> PathBuf {
    let d = scratch().join(name);
    std::fs::create_dir_all(&d).expect("create a scratch subfolder");
    d
}

/// Writes `bytes` as `dir/name` and returns the path.
pub fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).expect("write a scratch file");
    p
}

/// Removes `dir/name` if it is there (an optional file an input leaves out
/// must not survive from the input before).
pub fn remove(dir: &Path, name: &str) {
    let _ = std::fs::remove_file(dir.join(name));
}

/// The repository root (the fuzz crate's parent).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("fuzz/ has a parent").to_path_buf()
}

/// The GreedyPerspectives corpus: `$VP4D_CORPUS`, else
/// `../shared/corpus/greedy-perspectives` beside the repository (as the
/// tests find it). It may be missing; callers fall back to bundled files.
pub fn corpus_dir() -> PathBuf {
    match std::env::var_os("VP4D_CORPUS") {
        Some(p) => PathBuf::from(p),
        None => repo_root().join("../shared/corpus/greedy-perspectives"),
    }
}

/// The side files a native scenario may name (`npy:`, `csv:`, `set.file`):
/// the bundled examples' maps and the glTF street, under the names the
/// examples use, so that the example seeds load in full.
const SCENARIO_SIDE_FILES: [(&str, &[u8]); 5] = [
    ("forest-map.npy", include_bytes!("../../examples/scenarios/forest-map.npy")),
    ("merge-map.npy", include_bytes!("../../examples/scenarios/merge-map.npy")),
    ("bottleneck-map.csv", include_bytes!("../../examples/scenarios/bottleneck-map.csv")),
    ("large-map.csv", include_bytes!("../../examples/scenarios/large-map.csv")),
    ("street.glb", include_bytes!("../../examples/scenes/street.glb")),
];

/// The folder native scenario texts resolve their file references in,
/// holding [`SCENARIO_SIDE_FILES`] (and `map.npy`, `map.csv`, `scene.glb`
/// aliases, names a mutated input easily reaches).
pub fn scenario_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = subdir("scenario");
        for (name, bytes) in SCENARIO_SIDE_FILES {
            write(&d, name, bytes);
        }
        write(&d, "map.npy", SCENARIO_SIDE_FILES[1].1);
        write(&d, "map.csv", SCENARIO_SIDE_FILES[2].1);
        write(&d, "scene.glb", SCENARIO_SIDE_FILES[4].1);
        d
    })
}

/// The folder GreedyPerspectives files resolve `map.file` in: the corpus's
/// `split/map.npy` as `map.npy` (a bundled 30 x 30 map without the corpus).
pub fn gp_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = subdir("gp");
        let map =
            std::fs::read(corpus_dir().join("split/map.npy")).unwrap_or_else(|_| SCENARIO_SIDE_FILES[1].1.to_vec());
        write(&d, "map.npy", &map);
        d
    })
}

/// A number for structure-aware inputs: mostly small values on a 1/64 grid
/// (valid sizes, poses and angles are easy to reach), sometimes a special
/// value (0, -0, NaN, infinities, extremes), sometimes any bit pattern.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

/// The special values [`Num`] picks from.
const SPECIAL: [f64; 16] = [
    0.0,
    -0.0,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e-300,
    1e300,
    f64::MAX,
    f64::MIN_POSITIVE,
    1e-9,
    0.5,
    1.0,
    2.0,
    std::f64::consts::PI,
    -1.0,
    1e6,
];

impl<'a> Arbitrary<'a> for Num {
    fn arbitrary(u: &mut Unstructured<'a>) -> ArbResult<Self> {
        let tag: u8 = u.arbitrary()?;
        Ok(Num(match tag {
            0..=223 => f64::from(i16::arbitrary(u)?) / 64.0,
            224..=239 => SPECIAL[usize::from(tag - 224)],
            _ => f64::from_bits(u64::arbitrary(u)?),
        }))
    }
}

/// A count: mostly 0 to 16, sometimes a boundary or huge value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Count(pub u64);

/// The boundary and huge values [`Count`] picks from.
const SPECIAL_COUNTS: [u64; 8] = [0, 1, 255, 65_536, 1 << 24, (1 << 24) + 1, u32::MAX as u64, u64::MAX];

impl<'a> Arbitrary<'a> for Count {
    fn arbitrary(u: &mut Unstructured<'a>) -> ArbResult<Self> {
        let tag: u8 = u.arbitrary()?;
        Ok(Count(match tag {
            0..=239 => u64::from(tag % 17),
            240..=247 => SPECIAL_COUNTS[usize::from(tag - 240)],
            _ => u64::arbitrary(u)?,
        }))
    }
}

impl Count {
    /// The count as a `u32`, saturating.
    pub fn u32(self) -> u32 {
        u32::try_from(self.0).unwrap_or(u32::MAX)
    }
}

/// A number, or `default` when the input leaves it out (`None`), so that
/// most inputs build valid worlds and reach the deeper calls.
pub fn num(v: Option<Num>, default: f64) -> f64 {
    v.map_or(default, |n| n.0)
}

/// A count, or `default` when the input leaves it out.
pub fn count(v: Option<Count>, default: u64) -> u64 {
    v.map_or(default, |c| c.0)
}

/// Loads a scenario text with its file references in [`scenario_dir`];
/// when it loads, the native file written back from it (same format) must
/// load again to an equal scenario. Any error is fine; a panic is a bug.
pub fn scenario_text(text: &str, format: vp4d::scenario::Format) {
    let dir = scenario_dir();
    let Ok(s) = vp4d::Scenario::from_text(text, format, dir) else { return };
    let back = s.to_native(format).unwrap_or_else(|e| panic!("a loaded scenario cannot be written back: {e}"));
    match vp4d::Scenario::from_text(&back, format, dir) {
        Ok(again) => assert!(again == s, "the written-back scenario loads differently:\n{back}"),
        Err(e) => panic!("the written-back scenario does not load: {e}\n{back}"),
    }
}

/// A small native scenario (JSON: parsed far faster than YAML, so that the
/// map file gets the time) whose `height_map` block names `source`
/// (`"npy": "map.npy"`) with `layout`: one box actor standing on cell
/// (0, 0) and one drone high above it, so that most maps of at least one
/// cell build a world.
pub fn map_scenario(source: &str, layout: &str) -> String {
    format!(
        r#"{{"format": "vp4d-scenario", "version": 1, "time": {{"horizon": 2, "step": 1.0}},
"height_map": {{"cell_size": 1.0, "layout": "{layout}", {source}}},
"actors": [{{"shape": {{"type": "box", "length": 0.5, "width": 0.5, "height": 1.0}},
  "trajectory": [[0.5, 0.5, 0.0], [0.5, 0.5, 0.1]]}}],
"drones": [{{"start": [0.5, 0.5, 1000.0, 0.0],
  "camera": {{"focal_px": 50.0, "width": 64, "height": 48, "tilt": 0.5}},
  "limits": {{"max_speed": 1.0, "max_yaw_rate": 1.0}}}}]}}"#
    )
}

/// The line between the files of a COLMAP text input.
pub const TEXT_SEPARATOR: &[u8] = b"\n=====\n";

/// `data` cut at each `sep` (at most three parts: the third keeps the rest).
pub fn split_parts<'a>(data: &'a [u8], sep: &'a [u8]) -> impl Iterator<Item = &'a [u8]> + 'a {
    let mut rest = Some(data);
    let mut taken = 0;
    std::iter::from_fn(move || {
        let r = rest?;
        taken += 1;
        let cut = if taken < 3 { r.windows(sep.len()).position(|w| w == sep) } else { None };
        match cut {
            Some(at) => {
                rest = Some(&r[at + sep.len()..]);
                Some(&r[..at])
            }
            None => {
                rest = None;
                Some(r)
            }
        }
    })
}

/// Three files from one input: two little-endian u32 lengths, the first two
/// files (cut to what is there), then the third, `None` when nothing is left.
pub fn length_prefixed(data: &[u8]) -> (&[u8], &[u8], Option<&[u8]>) {
    let len = |at: usize| data.get(at..at + 4).map_or(0, |b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize);
    let (a, b) = (len(0), len(4));
    let rest = data.get(8..).unwrap_or_default();
    let (first, rest) = rest.split_at(a.min(rest.len()));
    let (second, rest) = rest.split_at(b.min(rest.len()));
    (first, second, (!rest.is_empty()).then_some(rest))
}

/// Clusters a loaded model when it is small (at most 24 images: one run
/// stays in milliseconds), with a method, target and seed drawn from the
/// input's bytes. Errors are fine; a panic is a bug.
pub fn cluster_small(model: &vp4d::cluster::Model, data: &[u8]) {
    use vp4d::cluster::{ClusterSettings, Method, Target};
    if model.images.len() > 24 {
        return;
    }
    let h = data.iter().fold(0u64, |h, &b| h.wrapping_mul(31).wrapping_add(u64::from(b)));
    let method = [Method::Sequence, Method::Grid, Method::RayGround, Method::SharedPoints][(h % 4) as usize];
    let n = 1 + ((h >> 8) % 5) as usize;
    let target = if (h >> 16) % 2 == 0 { Target::Size(n) } else { Target::Clusters(n) };
    let settings = ClusterSettings { method, target, seed: h >> 24, ground: None };
    let _ = vp4d::cluster::cluster(model, &settings);
}
