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
    let views = vp4d::plan::lattice::distinct_views(&s.world);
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
    let views = vp4d::plan::lattice::distinct_views(&s.world);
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
