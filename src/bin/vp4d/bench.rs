//! `vp4d bench`: performance tables.

use std::path::Path;

use vp4d::Scenario;

/// Queries per second over every distinct reachable lattice view, on one
/// thread and on all of them.
pub fn coverage(
    file: &Path,
    scale: Option<f64>,
    threads: Option<usize>,
    renderer: &str,
    backend: &str,
    seconds: f64,
) -> vp4d::Result<()> {
    use std::time::Instant;
    use vp4d::coverage::{CoverageEngine, CoverageOptions, Renderer};
    let renderer = match renderer {
        "fast" => Renderer::Fast,
        "reference" => Renderer::Reference,
        other => return Err(vp4d::Error::invalid("--renderer", other, "expected fast or reference")),
    };
    let backend = vp4d::coverage::Backend::parse("--backend", backend)?;
    let s = Scenario::load(file)?;
    let views = vp4d::plan::distinct_views(&s.world);
    let cores = threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    println!("scenario {}: {} distinct reachable views", s.world.name(), views.len());
    println!("{:<10} {:>8} {:>12} {:>14} {:>12}", "threads", "scale", "queries/s", "queries/s/core", "us/query");
    for n in [1, cores] {
        let opts = CoverageOptions { render_scale: scale, renderer, backend, threads: Some(n), ..Default::default() };
        let engine = CoverageEngine::new(&s.world, opts)?;
        if n == 1 {
            println!("backend {}", engine.backend());
        }
        let start = Instant::now();
        let mut done = 0usize;
        while start.elapsed().as_secs_f64() < seconds {
            let images = engine.query_many(&views)?;
            done += images.len();
        }
        let rate = done as f64 / start.elapsed().as_secs_f64();
        println!(
            "{:<10} {:>8} {:>12.0} {:>14.0} {:>12.2}",
            n,
            engine.render_scale(),
            rate,
            rate / n as f64,
            1e6 / rate * n as f64
        );
        if cores == 1 {
            break;
        }
    }
    Ok(())
}

/// The GPU backend's views per second for each batch size, and its setup:
/// opening the device (once per process) and uploading the world (once per
/// engine) are timed apart from the batches.
pub fn gpu(file: &Path, scale: Option<f64>, batches: &str, seconds: f64, with_cpu: bool) -> vp4d::Result<()> {
    use std::time::Instant;
    use vp4d::coverage::{Backend, CoverageEngine, CoverageOptions, GpuPath};
    let sizes = batches
        .split(',')
        .map(|b| b.trim().parse::<usize>().ok().filter(|&n| n > 0))
        .collect::<Option<Vec<_>>>()
        .ok_or_else(|| vp4d::Error::invalid("--batches", batches, "expected positive integers, e.g. 1,64,1024"))?;
    let s = Scenario::load(file)?;
    let views = vp4d::plan::distinct_views(&s.world);
    if views.is_empty() {
        return Err(vp4d::Error::invalid("file", file.display(), "the scenario has no reachable views"));
    }
    let opts = |backend, gpu_path| CoverageOptions { render_scale: scale, backend, gpu_path, ..Default::default() };
    let start = Instant::now();
    let raster = CoverageEngine::new(&s.world, opts(Backend::Gpu, GpuPath::Raster))?;
    let first = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let compute = CoverageEngine::new(&s.world, opts(Backend::Gpu, GpuPath::Compute))?;
    let upload = start.elapsed().as_secs_f64();
    let mut warm = Vec::new();
    for e in [&raster, &compute] {
        let start = Instant::now();
        e.query_many(&views[..1])?;
        warm.push(start.elapsed().as_secs_f64());
    }
    println!("scenario {}: {} distinct reachable views, scale {}", s.world.name(), views.len(), raster.render_scale());
    println!("backend  {}", raster.backend());
    println!(
        "setup    device {:.1} ms (once per process), world upload {:.1} ms (per engine), \
         first batch {:.1} ms raster / {:.1} ms compute",
        1e3 * (first - upload).max(0.0),
        1e3 * upload,
        1e3 * warm[0],
        1e3 * warm[1]
    );
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let cpu = if with_cpu { Some(CoverageEngine::new(&s.world, opts(Backend::Cpu, GpuPath::Raster))?) } else { None };
    println!("{:<22} {:>8} {:>12} {:>12}", "backend", "batch", "views/s", "ms/batch");
    for &b in &sizes {
        let engines = [("gpu raster".to_string(), &raster), ("gpu compute".to_string(), &compute)]
            .into_iter()
            .chain(cpu.as_ref().map(|c| (format!("cpu ({cores} threads)"), c)));
        for (name, engine) in engines {
            let t0 = Instant::now();
            let (mut done, mut batches, mut at) = (0usize, 0usize, 0usize);
            while t0.elapsed().as_secs_f64() < seconds || batches == 0 {
                let batch: Vec<_> = (0..b).map(|k| views[(at + k) % views.len()]).collect();
                at = (at + b) % views.len();
                done += engine.query_many(&batch)?.len();
                batches += 1;
            }
            let secs = t0.elapsed().as_secs_f64();
            println!("{:<22} {:>8} {:>12.0} {:>12.3}", name, b, done as f64 / secs, 1e3 * secs / batches as f64);
        }
    }
    Ok(())
}

/// Planning time per scenario: mean and best of `runs`, views rendered, peak memory.
pub fn plan(files: &[std::path::PathBuf], planner: &str, runs: usize, threads: Option<usize>) -> vp4d::Result<()> {
    use vp4d::plan::PlannerKind;
    let kind = PlannerKind::from_name(planner)
        .ok_or_else(|| vp4d::Error::invalid("--planner", planner, PlannerKind::EXPECTED))?;
    println!(
        "{:<16} {:>7} {:>8} {:>8} {:>10} {:>10} {:>12} {:>10}",
        "scenario", "drones", "steps", "views", "mean s", "best s", "reward/drone", "peak MB"
    );
    for file in files {
        let s = Scenario::load(file)?;
        let mut settings = vp4d::setup::plan_settings_with(&s, kind);
        settings.coverage.threads = threads;
        let mut times = Vec::new();
        let mut last = None;
        for _ in 0..runs.max(1) {
            let p = vp4d::plan::run(&s.world, &settings, &mut |_| true)?.expect("not cancelled");
            times.push(p.wall_seconds);
            last = Some(p);
        }
        let p = last.expect("at least one run");
        let mean = times.iter().sum::<f64>() / times.len() as f64;
        let best = times.iter().copied().fold(f64::INFINITY, f64::min);
        println!(
            "{:<16} {:>7} {:>8} {:>8} {:>10.3} {:>10.3} {:>12.1} {:>10.1}",
            s.world.name(),
            p.trajectories.len(),
            s.world.time().horizon,
            p.views_rendered,
            mean,
            best,
            p.evaluation.mean_view_reward_per_drone,
            peak_mb()
        );
    }
    Ok(())
}

/// Peak resident memory of this process so far (Linux), MB; 0 elsewhere.
fn peak_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(0.0, |kb| kb / 1024.0)
}

/// `vp4d bench online`'s options (see its help).
pub struct OnlineArgs {
    /// Steps per tick's plan.
    pub horizon: usize,
    /// Ticks timed per file.
    pub ticks: usize,
    /// Milliseconds per tick, or `inf`.
    pub budget_ms: String,
    /// The actors' deviation, metres.
    pub deviation: f64,
    /// The first flight's seed.
    pub seed: u64,
    /// The planner's name.
    pub planner: String,
    /// The predictor's name.
    pub predictor: String,
    /// Render scale in (0, 1].
    pub render_scale: f64,
}

/// Receding-horizon tick times: the simulator's receding flight (actors
/// deviating by `deviation` metres, so that the predictions change every
/// tick) on each file, a table of tick p50, p99 and max and the views
/// rendered and reused per tick.
pub fn online(files: &[std::path::PathBuf], a: OnlineArgs) -> vp4d::Result<()> {
    use vp4d::live::simulate::{Mode, Predictor, SimulationSettings, fly_receding, percentile, true_actor_poses};
    use vp4d::plan::PlannerKind;
    let OnlineArgs { horizon, ticks, budget_ms, deviation, seed, planner, predictor, render_scale } = a;
    let kind = PlannerKind::from_name(&planner)
        .ok_or_else(|| vp4d::Error::invalid("--planner", &planner, PlannerKind::EXPECTED))?;
    let predictor = Predictor::from_name(&predictor)
        .ok_or_else(|| vp4d::Error::invalid("--predictor", &predictor, "expected observed, script or oracle"))?;
    if !(render_scale.is_finite() && render_scale > 0.0 && render_scale <= 1.0) {
        return Err(vp4d::Error::invalid("--render-scale", render_scale, "must be within (0, 1]"));
    }
    if !(deviation.is_finite() && deviation >= 0.0) {
        return Err(vp4d::Error::invalid("--deviation", deviation, "must be a number of metres >= 0"));
    }
    if ticks == 0 {
        return Err(vp4d::Error::invalid("--ticks", 0, "must be >= 1"));
    }
    let budget = match budget_ms.trim() {
        "inf" | "none" => None,
        text => match text.parse::<f64>() {
            Ok(ms) if ms.is_finite() && ms >= 0.0 => Some(std::time::Duration::from_secs_f64(ms / 1e3)),
            _ => {
                return Err(vp4d::Error::invalid(
                    "--budget-ms",
                    text,
                    "expected a number of milliseconds >= 0, or inf for no limit",
                ));
            }
        },
    };
    let files: Vec<std::path::PathBuf> = if files.is_empty() {
        let corpus = std::env::var_os("VP4D_CORPUS")
            .map(std::path::PathBuf::from)
            .unwrap_or_else(|| "../shared/corpus/greedy-perspectives".into());
        vec!["examples/scenarios/split.yaml".into(), corpus.join("split/seq.yaml")]
    } else {
        files.to_vec()
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!(
        "receding ticks: {} per drone, horizon {horizon}, render scale {render_scale}, budget {}, \
         actors deviating {deviation} m (seeds from {seed}), {} predictor, {cores} cores; backend setup untimed",
        kind.name(),
        budget.map_or("none".to_string(), |b| format!("{} ms", b.as_secs_f64() * 1e3)),
        predictor.name(),
    );
    println!(
        "{:<16} {:>6} {:>6} {:>8} {:>8} {:>8} {:>9} {:>9} {:>6} {:>13} {:>12}",
        "scenario",
        "drones",
        "ticks",
        "p50 ms",
        "p99 ms",
        "max ms",
        "first ms",
        "over bud.",
        "failed",
        "rendered/tick",
        "reused/tick"
    );
    for file in &files {
        let s = Scenario::load(file)?;
        let w = &s.world;
        let mut st = SimulationSettings::new(w, Mode::Receding);
        st.plan = vp4d::setup::plan_settings_with(&s, kind);
        st.plan.coverage.render_scale = Some(render_scale);
        st.horizon = horizon;
        st.budget = budget;
        st.deviation = deviation;
        st.seed = seed;
        st.predictor = predictor;
        // The process's one-time setup (opening the coverage backend, which
        // probes for a GPU) is not a tick's: done before the clock runs.
        vp4d::coverage::CoverageEngine::new(w, st.plan.coverage)?;
        // Flights of every world step but the last, seeds seed, seed + 1,
        // ..., until `ticks` ticks are timed.
        let want = ticks;
        let (mut records, mut first) = (Vec::new(), Vec::new());
        let mut k = 0;
        while records.len() < want {
            let actors = true_actor_poses(w, deviation, seed.wrapping_add(k))?;
            st.seed = seed.wrapping_add(k);
            let flight = fly_receding(w, &st, &actors, want - records.len(), &mut |_| true)
                .map_err(|e| e.in_file(file))?
                .expect("never cancelled");
            first.push(flight.ticks[0].millis);
            records.extend(flight.ticks);
            k += 1;
        }
        let ms: Vec<f64> = records.iter().map(|t| t.millis).collect();
        let count = records.len().max(1) as f64;
        println!(
            "{:<16} {:>6} {:>6} {:>8.1} {:>8.1} {:>8.1} {:>9} {:>9} {:>6} {:>13.1} {:>12.1}",
            w.name(),
            w.drones().len(),
            records.len(),
            percentile(&ms, 0.5),
            percentile(&ms, 0.99),
            ms.iter().copied().fold(0.0, f64::max),
            first.iter().map(|m| format!("{m:.0}")).collect::<Vec<_>>().join("/"),
            records.iter().filter(|t| t.budget_exhausted).count(),
            records.iter().filter(|t| t.failure.is_some()).count(),
            records.iter().map(|t| t.views_rendered).sum::<u64>() as f64 / count,
            records.iter().map(|t| t.views_reused).sum::<u64>() as f64 / count,
        );
    }
    Ok(())
}
