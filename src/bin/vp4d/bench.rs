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
    seconds: f64,
) -> vp4d::Result<()> {
    use std::time::Instant;
    use vp4d::coverage::{CoverageEngine, CoverageOptions, Renderer};
    let renderer = match renderer {
        "fast" => Renderer::Fast,
        "reference" => Renderer::Reference,
        other => return Err(vp4d::Error::invalid("--renderer", other, "expected fast or reference")),
    };
    let s = Scenario::load(file)?;
    let views = vp4d::plan::lattice::distinct_views(&s.world);
    let cores = threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    println!("scenario {}: {} distinct reachable views", s.world.name(), views.len());
    println!("{:<10} {:>8} {:>12} {:>14} {:>12}", "threads", "scale", "queries/s", "queries/s/core", "us/query");
    for n in [1, cores] {
        let opts = CoverageOptions { render_scale: scale, renderer, threads: Some(n), ..Default::default() };
        let engine = CoverageEngine::new(&s.world, opts)?;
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

/// Planning time per scenario: mean and best of `runs`, views rendered, peak memory.
pub fn plan(files: &[std::path::PathBuf], planner: &str, runs: usize, threads: Option<usize>) -> vp4d::Result<()> {
    use vp4d::plan::{PlanSettings, PlannerKind};
    let kind = PlannerKind::from_name(planner).ok_or_else(|| {
        vp4d::Error::invalid("--planner", planner, "expected sequential, sequential-unconstrained or formation")
    })?;
    println!(
        "{:<16} {:>7} {:>8} {:>8} {:>10} {:>10} {:>12} {:>10}",
        "scenario", "drones", "steps", "views", "mean s", "best s", "reward/drone", "peak MB"
    );
    for file in files {
        let s = Scenario::load(file)?;
        let mut settings = PlanSettings::for_scenario(&s);
        settings.planner = kind;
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
