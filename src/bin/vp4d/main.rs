//! `vp4d`: the command-line program.
//!
//! Exit codes: 0 success, 2 bad input (with one `error:` line on stderr).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use vp4d::Scenario;

mod bench;
mod query;
mod summary;

#[derive(Parser)]
#[command(name = "vp4d", version, about = "Occlusion-aware multi-drone view planning for 4D capture")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Args)]
pub(crate) struct StartsArgs {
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
    /// The first-person view of a drone: pixels and PPA per actor face, and an id-coloured picture.
    Query(query::QueryArgs),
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

pub(crate) fn load(file: &Path, starts: &StartsArgs) -> vp4d::Result<Scenario> {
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
            print!("{}", summary::summary(&s));
            Ok(())
        }
        Command::Query(args) => query::run(&args),
        Command::Bench { what: BenchWhat::Coverage { file, render_scale, threads, renderer, seconds } } => {
            bench::coverage(&file, render_scale, threads, &renderer, seconds)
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
