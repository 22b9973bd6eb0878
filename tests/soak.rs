//! The soak (tests/c/soak.c, linked statically): worlds loaded from two
//! bundled scenarios and one built with the builder, CPU coverage engines
//! and sequential plans, created, used and freed in a loop from 8 threads
//! at once through the C ABI. Every run must equal the serial run of its
//! input bit for bit (and that serial run equals Rust's plan), and after a
//! warm-up round the resident memory and the heap in use must come back to
//! their baseline and not creep upwards. A run that leaks its plan and
//! engine must fail the same checks, and the program runs clean under
//! ASan, LSan and UBSan.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use std::time::Instant;

/// Rounds of 8 threads; the first is the warm-up after which the baseline
/// is taken (glibc's arenas for the threads, their caches and the
/// library's lazily built state all exist by then). With `ITERATIONS`,
/// sized for this file's tests to take under 30 s on CI's 2 cores: a run
/// is 50 to 90 ms of CPU, and the soak's 224 runs are 18 s of CPU (9 s
/// on 2 cores).
const ROUNDS: usize = 14;
/// Runs per thread and round.
const ITERATIONS: usize = 2;
/// Fast bundled scenarios (a plan in tens of milliseconds), besides the
/// world soak.c builds: a mesh actor on a 10 x 10 map, and two drones in a
/// corridor.
const SCENARIOS: [&str; 2] = ["tiny.json", "corridor-8.yaml"];

/// How far above the baseline the last round's resident memory may end.
/// Resident memory counts pages, and glibc keeps some freed memory
/// resident in each thread's arena (malloc_trim releases the free pages
/// inside an arena but not the top of a thread's arena) and caches thread
/// stacks: measured, it stayed within 8 KiB of the baseline over 13 rounds
/// of this soak, but swung by up to 2.1 MiB between rounds of tiny.json
/// alone, the heap in use constant meanwhile. A leak of each run's plan and
/// engine (about 62 KiB a run, 1 MiB a round) passes this within 5 rounds;
/// the leak control ends 7.4 MiB above its baseline.
const RSS_TOLERANCE_KIB: i64 = 4096;
/// How much the mean resident memory of the last rounds may exceed that
/// of the first measured rounds: a leak slower than the tolerance catches
/// still shows as a trend (the leak control's: 3.6 MiB).
const RSS_TREND_KIB: i64 = 1024;
/// The same for the heap in use (glibc's count of allocated bytes over all
/// arenas, exact where resident memory counts pages): measured constant to
/// the KiB from round 1 on, so these catch a single leaked plan and engine
/// in the whole soak; the slack is for the blocks cached per thread in
/// glibc's tcache, which vary with the schedule.
const HEAP_TOLERANCE_KIB: i64 = 32;
const HEAP_TREND_KIB: i64 = 16;
/// Rounds averaged at each end for the trends.
const TREND_ROUNDS: usize = 3;

/// One `round` line of the soak.
#[derive(Debug)]
struct Round {
    runs: usize,
    rss_before: i64,
    rss_after: i64,
    heap_before: i64,
    heap_after: i64,
    mismatches: usize,
    seconds: f64,
}

/// The soak's output: its `reference` lines and its rounds.
struct Soak {
    references: Vec<String>,
    rounds: Vec<Round>,
    mmap_threshold_fixed: bool,
    thp_disabled: bool,
}

fn field(line: &str, key: &str) -> String {
    line.split(' ')
        .find_map(|w| w.strip_prefix(key).and_then(|v| v.strip_prefix('=')))
        .unwrap_or_else(|| panic!("no {key}= in {line:?}"))
        .to_string()
}

fn parse(stdout: &str) -> Soak {
    let num = |line: &str, key: &str| field(line, key).parse::<i64>().unwrap();
    let rounds = stdout
        .lines()
        .filter(|l| l.starts_with("round "))
        .map(|l| Round {
            runs: num(l, "runs") as usize,
            rss_before: num(l, "rss_before_kib"),
            rss_after: num(l, "rss_after_kib"),
            heap_before: num(l, "heap_before_kib"),
            heap_after: num(l, "heap_after_kib"),
            mismatches: num(l, "mismatches") as usize,
            seconds: field(l, "seconds").parse().unwrap(),
        })
        .collect();
    Soak {
        references: stdout.lines().filter(|l| l.starts_with("reference ")).map(str::to_string).collect(),
        rounds,
        mmap_threshold_fixed: stdout.lines().any(|l| l == "mmap_threshold_fixed=1"),
        thp_disabled: stdout.lines().any(|l| l == "thp_disabled=1"),
    }
}

/// The memory checks the soak must pass, each broken one as a sentence:
/// against the baseline (the warm-up round's end), the last round's end
/// and the trend from the first measured rounds to the last.
fn memory_breaches(rounds: &[Round]) -> Vec<String> {
    assert!(rounds.len() > 2 * TREND_ROUNDS, "too few rounds for the trend");
    let measured = &rounds[1..];
    let mut breaches = Vec::new();
    let mut check = |what: &str, of: fn(&Round) -> i64, tolerance: i64, trend: i64| {
        let baseline = of(&rounds[0]);
        let last = of(measured.last().unwrap());
        if last > baseline + tolerance {
            breaches.push(format!(
                "{what} ended at {last} KiB, {} KiB above the baseline {baseline} KiB (tolerance {tolerance})",
                last - baseline
            ));
        }
        let mean = |rs: &[Round]| rs.iter().map(of).sum::<i64>() as f64 / rs.len() as f64;
        let (first, end) = (mean(&measured[..TREND_ROUNDS]), mean(&measured[measured.len() - TREND_ROUNDS..]));
        if end - first > trend as f64 {
            breaches.push(format!(
                "{what} crept up: {end:.0} KiB over the last {TREND_ROUNDS} rounds, {first:.0} KiB over the first \
                 {TREND_ROUNDS} measured (tolerance {trend})"
            ));
        }
    };
    check("resident memory", |r| r.rss_after, RSS_TOLERANCE_KIB, RSS_TREND_KIB);
    check("heap in use", |r| r.heap_after, HEAP_TOLERANCE_KIB, HEAP_TREND_KIB);
    breaches
}

fn scenario_paths() -> Vec<PathBuf> {
    SCENARIOS.iter().map(|s| Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios").join(s)).collect()
}

/// soak.c, built once for the tests of this file, in cargo's folder for
/// integration tests' files.
fn soak_exe() -> &'static Path {
    static EXE: OnceLock<PathBuf> = OnceLock::new();
    EXE.get_or_init(|| {
        let exe = Path::new(env!("CARGO_TARGET_TMPDIR")).join("soak");
        let lib = common::lib_dir().join("libvp4d.a");
        common::cc::compile("soak.c", &exe, &[lib.to_str().unwrap()]);
        exe
    })
}

/// A soak run of `rounds` rounds, `leak` making every run keep its plan
/// and engine; its stdout, which reported success.
fn run_soak(rounds: usize, leak: bool) -> String {
    let mut cmd = Command::new(soak_exe());
    // The CPU backend is asked for by name; VP4D_GPU=off keeps even the
    // backend probe away from the Vulkan drivers.
    cmd.env("VP4D_GPU", "off").arg(rounds.to_string()).arg(ITERATIONS.to_string()).args(scenario_paths());
    if leak {
        cmd.env("VP4D_SOAK_LEAK", "1");
    } else {
        cmd.env_remove("VP4D_SOAK_LEAK");
    }
    common::cc::run(&mut cmd, "soak passed")
}

/// FNV-1a over the bytes of `values`, as soak.c hashes them.
fn fnv1a(values: impl IntoIterator<Item = f64>) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in values.into_iter().flat_map(f64::to_ne_bytes) {
        h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The reference line's plan figures for `scenario` as the Rust API
/// computes them: the mean view reward's bits and the hashes of the
/// per-step rewards and of every pose.
fn rust_figures(scenario: &Path) -> [String; 3] {
    let s = vp4d::Scenario::load(scenario).unwrap();
    let mut settings = vp4d::setup::plan_settings_with(&s, vp4d::plan::PlannerKind::Sequential);
    settings.coverage.backend = vp4d::coverage::Backend::Cpu;
    let p = vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap().unwrap();
    let e = &p.evaluation;
    [
        format!("{:016x}", e.mean_view_reward.to_bits()),
        fnv1a(e.view_reward_per_step.iter().copied()),
        fnv1a(p.trajectories.iter().flat_map(|t| t.poses.iter().flat_map(|q| [q.x, q.y, q.z, q.yaw]))),
    ]
}

#[test]
fn eight_threads_of_worlds_engines_and_plans_match_the_serial_run_and_leak_nothing() {
    let exe = soak_exe();
    let start = Instant::now();
    let stdout = run_soak(ROUNDS, false);
    let wall = start.elapsed().as_secs_f64();
    println!("{stdout}");
    let soak = parse(&stdout);
    assert!(soak.mmap_threshold_fixed, "glibc refused the fixed mmap threshold:\n{stdout}");
    assert!(soak.thp_disabled, "the kernel refused PR_SET_THP_DISABLE:\n{stdout}");

    // The serial runs: one per input, each with something to compare.
    assert_eq!(soak.references.len(), SCENARIOS.len() + 1, "{stdout}");
    for line in &soak.references {
        assert!(field(line, "records").parse::<u64>().unwrap() > 0, "nothing seen: {line}");
        assert_eq!(field(line, "json"), "1", "{line}");
        assert_ne!(field(line, "reward"), format!("{:016x}", 0f64.to_bits()), "no reward: {line}");
    }
    for (scenario, line) in scenario_paths().iter().zip(&soak.references) {
        let [reward, rewards, poses] = rust_figures(scenario);
        assert_eq!(
            [field(line, "reward"), field(line, "rewards"), field(line, "poses")],
            [reward, rewards, poses],
            "the C plan of {} differs from Rust's",
            scenario.display()
        );
    }
    let mut rewards: Vec<String> = soak.references.iter().map(|l| field(l, "reward")).collect();
    rewards.sort();
    rewards.dedup();
    assert_eq!(rewards.len(), soak.references.len(), "two inputs plan alike: {:#?}", soak.references);

    // Every round ran every run, and each matched its serial run.
    assert_eq!(soak.rounds.len(), ROUNDS, "{stdout}");
    for (i, r) in soak.rounds.iter().enumerate() {
        assert_eq!((r.runs, r.mismatches), (8 * ITERATIONS, 0), "round {i}: {r:?}");
    }
    let breaches = memory_breaches(&soak.rounds);
    let (base, last) = (&soak.rounds[0], soak.rounds.last().unwrap());
    println!(
        "soak: 8 threads x {ITERATIONS} runs x {ROUNDS} rounds = {} runs of {} inputs in {wall:.1} s ({:.2} s per \
         round); resident memory {} KiB at start, baseline {} KiB after the warm-up, {} KiB at the end ({:+} KiB); \
         heap in use {} KiB at start, baseline {} KiB, end {} KiB ({:+} KiB); {}",
        8 * ITERATIONS * ROUNDS,
        SCENARIOS.len() + 1,
        soak.rounds.iter().map(|r| r.seconds).sum::<f64>() / ROUNDS as f64,
        base.rss_before,
        base.rss_after,
        last.rss_after,
        last.rss_after - base.rss_after,
        base.heap_before,
        base.heap_after,
        last.heap_after,
        last.heap_after - base.heap_after,
        exe.display()
    );
    assert!(breaches.is_empty(), "{}", breaches.join("\n"));
}

/// The negative control of the memory checks: every run keeps its plan and
/// engine (about 62 KiB), which they must report.
#[test]
fn the_memory_checks_fail_on_a_soak_that_leaks_each_plan_and_engine() {
    let stdout = run_soak(1 + 2 * TREND_ROUNDS, true);
    println!("{stdout}");
    let breaches = memory_breaches(&parse(&stdout).rounds);
    println!("leak control: {breaches:#?}");
    for what in ["resident memory ended", "resident memory crept", "heap in use ended", "heap in use crept"] {
        assert!(breaches.iter().any(|b| b.starts_with(what)), "no {what:?} in {breaches:#?}\n{stdout}");
    }
}

/// One short soak under the sanitizers: the C side's buffers, the handles'
/// lifetimes from 8 threads, and no leak at exit (LSan checks every
/// allocation the library made). Its serial results equal the unsanitized
/// run's.
#[test]
fn a_short_soak_runs_clean_under_asan_lsan_and_ubsan() {
    let dir = tempfile::tempdir().unwrap();
    if !common::cc::sanitizers_available("the soak", dir.path()) {
        return;
    }
    let exe = dir.path().join("soak_sanitized");
    let lib = common::lib_dir().join("libvp4d.a");
    common::cc::compile_sanitized(Path::new("soak.c"), &exe, &[lib.to_str().unwrap()]);
    let start = Instant::now();
    let mut cmd = Command::new(&exe);
    cmd.env("VP4D_GPU", "off").env_remove("VP4D_SOAK_LEAK").args(["2", "1"]).args(scenario_paths());
    let stdout = common::cc::run_sanitized(&mut cmd, "soak passed");
    println!("{stdout}\nsanitized soak: {:.1} s", start.elapsed().as_secs_f64());
    let soak = parse(&stdout);
    assert_eq!(soak.rounds.len(), 2);
    assert!(soak.rounds.iter().all(|r| r.runs == 8 && r.mismatches == 0), "{stdout}");
    let plain = parse(&run_soak(1, false));
    assert_eq!(soak.references, plain.references, "the sanitized serial runs differ from the unsanitized ones");
}
