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
