//! Behaviour kept across refactors: every plan, table and picture the CLI
//! makes from the bundled scenarios and the GreedyPerspectives corpus is
//! the same as when `tests/golden/unchanged.txt` was written (issue 28 moved
//! every planning file and merged the copies of its rules; this test is what
//! says that no plan, score or pixel moved with them).
//!
//! Each artefact is digested (FNV-1a, 64 bits) after the one thing that
//! legitimately changes from run to run is blanked: wall-clock times
//! (`"wall_seconds": 1.23` in JSON, `in 0.4 s` in the human lines). A
//! failure lists every artefact whose digest moved, so a reviewer can open
//! it. `VP4D_BLESS=1` rewrites the golden file (only for a change meant to
//! alter results, named in its commit).
//!
//! The planners run single-threaded (`--threads 1`) and on the CPU, so the
//! digests are the same whatever the machine's cores or GPU; vp4d's results
//! are deterministic in the thread count, which other tests check.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const GOLDEN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/unchanged.txt");

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// FNV-1a over the bytes: a digest, not a security property.
fn fnv(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// Blanks wall-clock figures: JSON members whose key names a duration
/// measured on the clock, the `N s` / `N ms` of human lines, and the
/// `time/s` column of the tables (from its header down to the next blank
/// line, the characters between the column before it and its end).
fn normalise(text: &str) -> String {
    if let Ok(mut v) = serde_json::from_str::<serde_json::Value>(text) {
        blank_clock(&mut v);
        return serde_json::to_string_pretty(&v).unwrap();
    }
    let mut out = String::with_capacity(text.len());
    let mut column: Option<Column> = None;
    for line in text.lines() {
        if line.trim().is_empty() {
            column = None;
        }
        let mut line = line.to_string();
        if let Some(p) = line.find("time/s") {
            column = Some(if line.contains('|') {
                Column::Field(line[p..].matches('|').count())
            } else {
                Column::Span(line[..p].trim_end().chars().count(), line[..p].chars().count() + "time/s".len())
            });
        } else if let Some(c) = column {
            line = c.blank(&line);
        }
        out.push_str(&blank_times(&line));
        out.push('\n');
    }
    out
}

/// Where a table's `time/s` column is: the n-th `|`-separated field from
/// the end (the header groups sub-columns between its bars, so counting from
/// the start would not match), or a span of characters in an aligned table.
#[derive(Clone, Copy)]
enum Column {
    Field(usize),
    Span(usize, usize),
}

impl Column {
    fn blank(self, line: &str) -> String {
        let digit = |c: char| if c.is_ascii_digit() || c == '.' { '#' } else { c };
        match self {
            Column::Field(n) => {
                let fields: Vec<&str> = line.split('|').collect();
                let at = fields.len().saturating_sub(n + 1);
                let blanked: Vec<String> = fields
                    .iter()
                    .enumerate()
                    // The whole field: a longer time is wider.
                    .map(|(i, f)| if i == at { " # ".to_string() } else { f.to_string() })
                    .collect();
                blanked.join("|")
            }
            Column::Span(a, b) => line
                .chars()
                .enumerate()
                .map(|(i, c)| if i >= a && i < b && (c == ' ' || c == '#' || digit(c) == '#') { '#' } else { c })
                .collect(),
        }
    }
}

/// Key endings of clock durations (`coordinated_tree_seconds` ends in
/// `tree_seconds`).
const CLOCK_KEYS: [&str; 8] = [
    "wall_seconds",
    "tree_seconds",
    "incumbent_seconds",
    "tick_ms",
    "tick_ms_p50",
    "tick_ms_p99",
    "tick_ms_max",
    "millis",
];

/// A JSON document's clock durations set to 0, at any depth.
fn blank_clock(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m.iter_mut() {
                if CLOCK_KEYS.iter().any(|c| k.ends_with(c)) {
                    *x = serde_json::Value::from(0);
                } else {
                    blank_clock(x);
                }
            }
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(blank_clock),
        _ => {}
    }
}

fn blank_times(line: &str) -> String {
    // JSON: "key": number -> "key": 0, for the clock's keys.
    let mut s = line.to_string();
    for key in CLOCK_KEYS {
        let pat = format!("{key}\"");
        let mut from = 0;
        while let Some(p) = s[from..].find(&pat) {
            let p = from + p;
            let Some(colon) = s[p..].find(':').map(|c| p + c) else { break };
            let start = colon + 1;
            // A number, or an array of them (`"tick_ms": [..]`).
            let array = s[start..].trim_start().starts_with('[');
            let end = if array {
                s[start..].find(']').map(|e| start + e + 1)
            } else {
                s[start..].find([',', '}', ']']).map(|e| start + e)
            }
            .unwrap_or(s.len());
            s.replace_range(start..end, " 0");
            from = start;
        }
    }
    // Human lines: a number directly before " s", " ms", "s)" or "ms)".
    let words: Vec<&str> = s.split(' ').collect();
    let mut out = Vec::with_capacity(words.len());
    for (i, w) in words.iter().enumerate() {
        let next = words.get(i + 1).copied().unwrap_or("");
        let unit = |u: &str| next == u || next.starts_with(&format!("{u})")) || next.starts_with(&format!("{u},"));
        let is_num = !w.is_empty() && w.trim_start_matches(['(', '~']).parse::<f64>().is_ok();
        let glued = ["ms", "s", "ms)", "s)", "ms,", "s,"].iter().any(|u| {
            w.strip_suffix(u).is_some_and(|n| !n.is_empty() && n.trim_start_matches(['(', '~']).parse::<f64>().is_ok())
        });
        if (is_num && (unit("s") || unit("ms"))) || glued { out.push("#") } else { out.push(w) }
    }
    out.join(" ")
}

fn digest_file(path: &Path) -> u64 {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    if path.extension().is_some_and(|e| e == "png") {
        fnv(&bytes)
    } else {
        fnv(normalise(&String::from_utf8_lossy(&bytes)).as_bytes())
    }
}

/// Runs the CLI; its stdout (normalised, the temporary folder's name
/// blanked) is an artefact of its own.
fn vp4d(args: &[&str], tmp: &Path) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_vp4d")).args(args).env("VP4D_GPU", "off").output().expect("run vp4d");
    assert!(out.status.success(), "vp4d {}: {}\n{}", args.join(" "), out.status, String::from_utf8_lossy(&out.stderr));
    normalise(&String::from_utf8_lossy(&out.stdout).replace(tmp.to_str().unwrap(), "TMP"))
}

/// Digests of one group of artefacts, keyed `group/artefact`.
#[derive(Default)]
struct Digests(BTreeMap<String, u64>);

impl Digests {
    fn text(&mut self, key: String, text: &str) {
        self.0.insert(key, fnv(text.as_bytes()));
    }

    /// Every file a command wrote into `dir`.
    fn dir(&mut self, key: &str, dir: &Path) {
        let mut files: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
        files.sort();
        for f in files {
            let name = f.file_name().unwrap().to_string_lossy().into_owned();
            self.0.insert(format!("{key}/{name}"), digest_file(&f));
        }
    }
}

fn rel(p: &Path) -> String {
    let shown = p.strip_prefix(root()).unwrap_or(p);
    shown.to_string_lossy().replace('\\', "/")
}

/// Plans the file with its own planner, writing plan.json,
/// trajectories.csv, smooth.csv and the pictures; queries drone 0's first
/// view; and, where `compare` is given, plans with those planners too (their
/// rewards are in reward.png).
fn plan_outputs(d: &mut Digests, file: &Path, key: &str, compare: &str, tmp: &Path) {
    let f = file.to_str().unwrap();
    let dir = tmp.join(key.replace('/', "_"));
    let out = dir.to_str().unwrap();
    let mut args = vec!["plan", f, "--threads", "1", "--backend", "cpu", "--out", out];
    if !compare.is_empty() {
        args.extend(["--compare", compare]);
    }
    d.text(format!("{key}/plan.stdout"), &vp4d(&args, tmp));
    d.dir(key, &dir);
    if key.ends_with("/form") {
        return; // the formation files have no drones of their own to look through
    }
    let png = dir.join("query.png");
    d.text(
        format!("{key}/query.stdout"),
        &vp4d(&["query", f, "--backend", "cpu", "--json", "--png", png.to_str().unwrap()], tmp),
    );
    d.0.insert(format!("{key}/query.png"), digest_file(&png));
}

fn bundled_scenarios() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("examples/scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml" || e == "json" || e == "toml"))
        .collect();
    v.sort();
    v.push(root().join("examples/scenes/street.glb"));
    v
}

/// Compares with (or, blessing, rewrites) the golden file's lines of the
/// groups in `d`; the other groups' lines are kept as they are.
fn check(d: Digests, prefix: &str) {
    let text = std::fs::read_to_string(GOLDEN).unwrap_or_default();
    let mut golden: BTreeMap<String, String> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .filter_map(|l| l.rsplit_once(' ').map(|(k, v)| (k.to_string(), v.to_string())))
        .collect();
    let now: BTreeMap<String, String> = d.0.into_iter().map(|(k, v)| (k, format!("{v:016x}"))).collect();
    if std::env::var("VP4D_BLESS").as_deref() == Ok("1") {
        golden.retain(|k, _| !k.starts_with(prefix));
        golden.extend(now);
        let mut out = String::from(
            "# Digests of the CLI's plans, tables and pictures (tests/unchanged.rs); VP4D_BLESS=1 rewrites.\n",
        );
        for (k, v) in &golden {
            out.push_str(&format!("{k} {v}\n"));
        }
        std::fs::create_dir_all(Path::new(GOLDEN).parent().unwrap()).unwrap();
        std::fs::write(GOLDEN, out).unwrap();
        return;
    }
    let mut moved = Vec::new();
    for (k, v) in &now {
        match golden.get(k) {
            Some(g) if g == v => {}
            Some(g) => moved.push(format!("{k}: {g} -> {v}")),
            None => moved.push(format!("{k}: new (not in the golden file)")),
        }
    }
    for k in golden.keys().filter(|k| k.starts_with(prefix)) {
        if !now.contains_key(k) {
            moved.push(format!("{k}: no longer made"));
        }
    }
    assert!(
        moved.is_empty(),
        "{} of {} artefacts differ from tests/golden/unchanged.txt:\n{}",
        moved.len(),
        now.len(),
        moved.join("\n")
    );
}

#[test]
fn bundled_plans_tables_and_pictures_are_unchanged() {
    let tmp = tempfile::tempdir().unwrap();
    let mut d = Digests::default();
    for file in bundled_scenarios() {
        let key = format!("bundled/{}", rel(&file));
        // Every planner on the small worlds; the large ones plan only with
        // their own (coordinated planning on 18 drones takes minutes).
        let small = ["split", "merge", "corridor", "tiny"].iter().any(|n| key.contains(n));
        let compare = if small {
            "sequential,sequential-unconstrained,formation,coordinated,coordinated-search,view-search,myopic"
        } else {
            ""
        };
        plan_outputs(&mut d, &file, &key, compare, tmp.path());
    }
    // A plan's flight: every export format, from the plan just made.
    let split = root().join("examples/scenarios/split.yaml");
    let plan = tmp.path().join("bundled_examples_scenarios_split.yaml/plan.json");
    for (format, name) in
        [("csv", "samples.csv"), ("json", "samples.json"), ("kml", "path.kml"), ("qgc-plan", "m.plan")]
    {
        let out = tmp.path().join(name);
        let report = tmp.path().join(format!("{name}.report.json"));
        vp4d(
            &[
                "export",
                split.to_str().unwrap(),
                "--plan",
                plan.to_str().unwrap(),
                "--format",
                format,
                "--geo",
                "47.3769,8.5417,408,30",
                "--out",
                out.to_str().unwrap(),
                "--json",
                report.to_str().unwrap(),
            ],
            tmp.path(),
        );
        let mut written: Vec<PathBuf> = std::fs::read_dir(tmp.path())
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.file_name().unwrap().to_string_lossy().starts_with(name.split('.').next().unwrap()))
            .collect();
        written.sort();
        for f in written {
            d.0.insert(
                format!("bundled/export/{format}/{}", f.file_name().unwrap().to_string_lossy()),
                digest_file(&f),
            );
        }
    }
    // Live use: both modes of the simulator, deterministic without a tick budget.
    let sim = tmp.path().join("simulate");
    let json = sim.join("receding.json");
    std::fs::create_dir_all(&sim).unwrap();
    vp4d(
        &[
            "simulate",
            split.to_str().unwrap(),
            "--deviation",
            "1",
            "--seed",
            "3",
            "--budget-ms",
            "inf",
            "--json",
            json.to_str().unwrap(),
            "--out",
            sim.to_str().unwrap(),
        ],
        tmp.path(),
    );
    d.dir("bundled/simulate", &sim);
    // Table 3.3 (the planners side by side) on its own scenarios.
    let scenarios: Vec<String> = ["corridor-8", "bottleneck"]
        .iter()
        .map(|n| root().join(format!("examples/scenarios/{n}.yaml")).to_string_lossy().into_owned())
        .collect();
    let mut args = vec!["reproduce", "table-3.3", "--scenario"];
    args.extend(scenarios.iter().map(String::as_str));
    d.text("bundled/table-3.3".into(), &vp4d(&args, tmp.path()));
    check(d, "bundled/");
}

#[test]
fn corpus_plans_tables_and_pictures_are_unchanged() {
    if !common::have_corpus() {
        return;
    }
    let corpus = common::corpus_dir();
    let tmp = tempfile::tempdir().unwrap();
    let mut d = Digests::default();
    for e in common::EXPERIMENTS {
        for f in common::FILES {
            let file = corpus.join(e).join(format!("{f}.yaml"));
            plan_outputs(&mut d, &file, &format!("corpus/{e}/{f}"), "", tmp.path());
        }
    }
    d.text(
        "corpus/table-3.2".into(),
        &vp4d(&["reproduce", "table-3.2", "--corpus", corpus.to_str().unwrap(), "--configs", "2"], tmp.path()),
    );
    check(d, "corpus/");
}
