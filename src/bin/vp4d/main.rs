//! `vp4d`: the command-line program.
//!
//! Exit codes: 0 success, 2 bad input (with one `error:` line on stderr).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use vp4d::Scenario;
use vp4d::world::{ActorShape, MotionModel, Profile, StartHeading};

#[derive(Parser)]
#[command(name = "vp4d", version, about = "Occlusion-aware multi-drone view planning for 4D capture")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Args)]
struct StartsArgs {
    /// A GreedyPerspectives `starts.csv` whose start configuration replaces the file's drone starts.
    #[arg(long, value_name = "CSV")]
    starts: Option<PathBuf>,
    /// Which configuration of `--starts` to use (0-based).
    #[arg(long, value_name = "K", default_value_t = 0, requires = "starts")]
    start_set: usize,
}

#[derive(Subcommand)]
enum Command {
    /// Load a scenario (native or GreedyPerspectives), check every field, print a summary.
    Validate {
        /// Scenario file (.yaml, .yml, .json, .toml).
        file: PathBuf,
        #[command(flatten)]
        starts: StartsArgs,
    },
    /// Measure performance (prints a table).
    Bench {
        #[command(subcommand)]
        what: BenchWhat,
    },
    /// Convert a scenario (e.g. a GreedyPerspectives file) into a native scenario file.
    Convert {
        /// Scenario file to read.
        file: PathBuf,
        /// Output file; the format follows its extension (.yaml, .json, .toml).
        #[arg(long, value_name = "OUT")]
        to: PathBuf,
        #[command(flatten)]
        starts: StartsArgs,
    },
}

#[derive(Subcommand)]
enum BenchWhat {
    /// Pixel-density queries per second over every distinct reachable lattice view.
    Coverage {
        /// Scenario file.
        file: PathBuf,
        /// Render scale in (0, 1]; default: the world's (0.1 on GreedyPerspectives worlds).
        #[arg(long)]
        render_scale: Option<f64>,
        /// Threads for the parallel run (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Renderer: fast (default) or reference.
        #[arg(long, default_value = "fast")]
        renderer: String,
        /// Time each configuration at least this long, seconds.
        #[arg(long, default_value_t = 2.0)]
        seconds: f64,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn load(file: &Path, starts: &StartsArgs) -> vp4d::Result<Scenario> {
    let s = Scenario::load(file)?;
    match &starts.starts {
        Some(csv) => s.with_gp_starts(csv, starts.start_set),
        None => Ok(s),
    }
}

fn run(command: Command) -> vp4d::Result<()> {
    match command {
        Command::Validate { file, starts } => {
            let s = load(&file, &starts)?;
            print!("{}", summary(&s));
            Ok(())
        }
        Command::Bench { what: BenchWhat::Coverage { file, render_scale, threads, renderer, seconds } } => {
            bench_coverage(&file, render_scale, threads, &renderer, seconds)
        }
        Command::Convert { file, to, starts } => {
            let s = load(&file, &starts)?;
            s.save_native(&to)?;
            println!(
                "wrote {} ({} actors, {} drones, {} steps)",
                to.display(),
                s.world.actors().len(),
                s.world.drones().len(),
                s.world.time().horizon
            );
            Ok(())
        }
    }
}

fn summary(s: &Scenario) -> String {
    use std::fmt::Write;
    let w = &s.world;
    let m = w.map();
    let mut out = String::new();
    let profile = match w.profile() {
        Profile::Native => "native",
        Profile::GreedyPerspectives => "GreedyPerspectives",
    };
    let _ = writeln!(out, "scenario  {} ({profile} conventions)", w.name());
    let (lo, hi) = m.extent();
    let _ = writeln!(
        out,
        "map       {} x {} cells of {} m, x {}..{} m, y {}..{} m, max height {} m, {} occluding cells",
        m.nx(),
        m.ny(),
        m.cell_size(),
        lo.x,
        hi.x,
        lo.y,
        hi.y,
        m.max_height(),
        m.occluder_count()
    );
    let mut altitudes: Vec<f64> = w.drones().iter().map(|d| d.start.z).collect();
    altitudes.sort_by(f64::total_cmp);
    altitudes.dedup();
    for z in altitudes {
        let _ = writeln!(out, "obstacles {} cells at or above {z} m (drone altitude)", m.obstacle_count(z));
    }
    let t = w.time();
    let _ = writeln!(out, "time      {} steps of {} s ({:.2} s)", t.horizon, t.step, t.horizon as f64 * t.step);
    let _ = writeln!(out, "actors    {} with {} faces in all", w.actors().len(), w.face_count());
    for a in w.actors() {
        let shape = match a.shape() {
            ActorShape::Box { length, width, height, .. } => format!("box {length} x {width} x {height} m"),
            ActorShape::Cylinder { sides, radius, height } => {
                format!("{sides}-sided cylinder r {radius} m, h {height} m")
            }
            ActorShape::Mesh { triangles, .. } => format!("mesh of {} triangles", triangles.len()),
        };
        let (p0, p1) = (a.pose(0), a.pose(t.horizon - 1));
        let _ = writeln!(
            out,
            "  {:<10} {shape}, {} faces, ({:.2}, {:.2}) -> ({:.2}, {:.2})",
            a.name(),
            a.faces().len(),
            p0.x,
            p0.y,
            p1.x,
            p1.y
        );
    }
    let _ = writeln!(out, "drones    {}", w.drones().len());
    for (d, drone) in w.drones().iter().enumerate() {
        let (i, j, k) = w.start_state(d);
        let c = &drone.camera;
        let _ = writeln!(
            out,
            "  {:<10} start ({}, {}, {}) yaw {:.1} deg -> cell ({i}, {j}) heading {k}; camera f {} px {}x{} tilt {} rad; {} m/s, {} rad/s",
            drone.name,
            drone.start.x,
            drone.start.y,
            drone.start.z,
            drone.start.yaw.to_degrees(),
            c.focal_px,
            c.width,
            c.height,
            c.tilt,
            drone.limits.max_speed,
            drone.limits.max_yaw_rate
        );
    }
    let l = w.lattice();
    let _ = writeln!(
        out,
        "lattice   {} headings from {:.1} deg, start heading {}, motion {}; render scale {}",
        l.headings,
        l.heading_zero_yaw.to_degrees(),
        match l.start_heading {
            StartHeading::Nearest => "nearest",
            StartHeading::Truncate => "truncated",
        },
        match l.motion {
            MotionModel::Limits => "from limits",
            MotionModel::OneCell => "one cell",
        },
        w.render_scale()
    );
    if let Some(p) = &s.planner {
        let _ = writeln!(
            out,
            "planner   {:?}, {} iteration(s), inter-robot constraints {}",
            p.method,
            p.iterations,
            if p.inter_robot_constraints { "on" } else { "off" }
        );
    }
    out
}

fn bench_coverage(file: &Path, scale: Option<f64>, threads: Option<usize>, renderer: &str, seconds: f64) -> vp4d::Result<()> {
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
        println!("{:<10} {:>8} {:>12.0} {:>14.0} {:>12.2}", n, engine.render_scale(), rate, rate / n as f64, 1e6 / rate * n as f64);
        if cores == 1 {
            break;
        }
    }
    Ok(())
}
