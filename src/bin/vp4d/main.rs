//! `vp4d`: the command-line program.
//!
//! Exit codes: 0 success, 2 bad input (with one `error:` line on stderr),
//! 3 for `export --allow-unsafe` when what it wrote fails its clearance check.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use io::{StartsArgs, load};

mod bench;
mod cluster;
mod export;
mod io;
mod pictures;
mod plan;
mod query;
mod simulate;
mod summary;

#[derive(Parser)]
#[command(name = "vp4d", version, about = "Occlusion-aware multi-drone view planning for 4D capture")]
struct Cli {
    /// The memory budget: work that would need more is refused before it
    /// allocates (bytes, or with a K, M, G or T suffix; default 4G, or
    /// VP4D_MEMORY_BUDGET).
    #[arg(long, global = true, value_name = "BYTES")]
    memory_budget: Option<String>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Load a scenario (native, GreedyPerspectives or a glTF scene), check every field, print a summary.
    Validate {
        /// Scenario file (.yaml, .yml, .json, .toml) or glTF scene (.gltf, .glb).
        file: PathBuf,
        #[command(flatten)]
        starts: StartsArgs,
    },
    /// The first-person view of a drone: pixels and PPA per actor face, and an id-coloured picture.
    Query(query::QueryArgs),
    /// Plan the drones' trajectories; with --out, write plan.json, trajectories.csv and pictures.
    Plan(plan::PlanArgs),
    /// Re-draw the pictures of a saved plan (topdown.png, views.png, reward.png).
    Render(plan::RenderArgs),
    /// Score given trajectories with the objective.
    Evaluate(plan::EvaluateArgs),
    /// Fly a scenario whose actors deviate from their script, planned once
    /// (offline) or replanned every step (receding), scored on the true actors.
    Simulate(simulate::SimulateArgs),
    /// Smooth a plan into flyable trajectories within the drones' limits,
    /// check their clearance densely, and write them as CSV, JSON, a
    /// QGroundControl mission or KML.
    Export(export::ExportArgs),
    /// Group the images of a COLMAP model (or a CSV of poses) that look at
    /// the same structures (thesis chapter 2), with quality measures.
    Cluster(cluster::ClusterArgs),
    /// Reproduce a table of the thesis on the GreedyPerspectives corpus.
    Reproduce {
        /// Which table: table-3.2 (the corpus) or table-3.3 (bundled scenarios).
        table: String,
        /// The corpus folder (holding split/, large/, merge/, corridor/, forest/); table-3.2.
        #[arg(long)]
        corpus: Option<PathBuf>,
        /// Scenarios of table-3.3.
        #[arg(long, num_args = 1.., default_values = ["examples/scenarios/corridor-8.yaml", "examples/scenarios/bottleneck.yaml"])]
        scenario: Vec<PathBuf>,
        /// Render scale of table-3.3 (default: each world's).
        #[arg(long)]
        render_scale: Option<f64>,
        /// Start configurations per scenario (the paper uses 10).
        #[arg(long, default_value_t = 10)]
        configs: usize,
    },
    /// Measure performance (prints a table).
    Bench {
        #[command(subcommand)]
        what: BenchWhat,
    },
    /// Convert a scenario (e.g. a GreedyPerspectives file, or a glTF scene: the
    /// written file names the scene and its roles) into a native scenario file.
    Convert {
        /// Scenario file or glTF scene to read.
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
    /// Receding-horizon tick time (p50, p99, max) and views rendered and
    /// reused per tick, with the actors deviating from their script so that
    /// the predictions change every tick.
    Online {
        /// Scenario files (default: the bundled split and the corpus's split/seq.yaml).
        files: Vec<PathBuf>,
        /// Steps per tick's plan.
        #[arg(long, default_value_t = 10)]
        horizon: usize,
        /// Ticks timed per file: flights over every world step but the
        /// last, with seeds seed, seed + 1, ..., until this many ticks.
        #[arg(long, default_value_t = 50)]
        ticks: usize,
        /// Most milliseconds per tick, or `inf` (the default) to time whole plans.
        #[arg(long, default_value = "inf")]
        budget_ms: String,
        /// The actors' deviation from their script, metres (`vp4d simulate --deviation`).
        #[arg(long, default_value_t = 1.0)]
        deviation: f64,
        /// Seed of the deviation.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// sequential | view-search | coordinated | coordinated-search.
        #[arg(long, default_value = "view-search")]
        planner: String,
        /// script (the default: the replanner's script predictor), observed
        /// (its CTRV Kalman filter) or oracle (`vp4d simulate --predictor`).
        #[arg(long, default_value = "script")]
        predictor: String,
        /// Render scale in (0, 1].
        #[arg(long, default_value_t = 0.1)]
        render_scale: f64,
    },
    /// Sequential planning time at the file's start poses.
    Plan {
        /// Scenario files.
        files: Vec<PathBuf>,
        /// sequential | sequential-unconstrained | formation | formation-flyable | coordinated | coordinated-search | view-search | myopic.
        #[arg(long, default_value = "sequential")]
        planner: String,
        /// Runs per file (the best is reported with the mean).
        #[arg(long, default_value_t = 3)]
        runs: usize,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Views per second of the GPU backend for several batch sizes, setup
    /// separated out, beside the CPU backend on the same views.
    Gpu {
        /// Scenario file.
        file: PathBuf,
        /// Render scale in (0, 1]; default: the world's (0.1 on GreedyPerspectives worlds).
        #[arg(long)]
        render_scale: Option<f64>,
        /// Batch sizes, comma-separated.
        #[arg(long, default_value = "1,64,1024")]
        batches: String,
        /// Time each configuration at least this long, seconds.
        #[arg(long, default_value_t = 2.0)]
        seconds: f64,
        /// Also time the CPU backend (all cores) on the same batches.
        #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
        cpu: bool,
    },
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
        /// auto, cpu (default here) or gpu.
        #[arg(long, default_value = "cpu")]
        backend: String,
        /// Time each configuration at least this long, seconds.
        #[arg(long, default_value_t = 2.0)]
        seconds: f64,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Some(text) = &cli.memory_budget
        && let Err(e) = vp4d::budget::parse_bytes(text)
            .map_err(|e| e.with_field("--memory-budget".into()))
            .and_then(|b| vp4d::budget::set_memory_budget(b).map_err(|e| e.with_field("--memory-budget".into())))
    {
        eprintln!("error: {e}");
        return ExitCode::from(2);
    }
    match run(cli.command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

/// Runs a command: its exit code (0, or 3 for an export written although
/// unsafe to fly), or the error that main prints with exit code 2.
fn run(command: Command) -> vp4d::Result<ExitCode> {
    let done = match command {
        Command::Validate { file, starts } => {
            let s = load(&file, &starts)?;
            print!("{}", summary::summary(&s));
            Ok(())
        }
        Command::Query(args) => query::run(&args),
        Command::Plan(args) => plan::plan(&args),
        Command::Render(args) => plan::render(&args),
        Command::Evaluate(args) => plan::evaluate(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::Export(args) => {
            // Written as asked (--allow-unsafe), but not safe to fly: a
            // script must not mistake it for success.
            return export::run(&args).map(|unsafe_| if unsafe_ { ExitCode::from(3) } else { ExitCode::SUCCESS });
        }
        Command::Cluster(args) => cluster::run(&args),
        Command::Reproduce { table, corpus, configs, scenario, render_scale } => match table.as_str() {
            "table-3.2" => match corpus {
                Some(c) => plan::table_3_2(&c, configs),
                None => {
                    Err(vp4d::Error::invalid("--corpus", "missing", "table-3.2 reads the GreedyPerspectives corpus"))
                }
            },
            "table-3.3" => plan::table_3_3(&scenario, render_scale),
            other => Err(vp4d::Error::invalid("table", other, "expected table-3.2 or table-3.3")),
        },
        Command::Bench {
            what:
                BenchWhat::Online { files, horizon, ticks, budget_ms, deviation, seed, planner, predictor, render_scale },
        } => bench::online(
            &files,
            bench::OnlineArgs { horizon, ticks, budget_ms, deviation, seed, planner, predictor, render_scale },
        ),
        Command::Bench { what: BenchWhat::Plan { files, planner, runs, threads } } => {
            bench::plan(&files, &planner, runs, threads)
        }
        Command::Bench { what: BenchWhat::Gpu { file, render_scale, batches, seconds, cpu } } => {
            bench::gpu(&file, render_scale, &batches, seconds, cpu)
        }
        Command::Bench { what: BenchWhat::Coverage { file, render_scale, threads, renderer, backend, seconds } } => {
            bench::coverage(&file, render_scale, threads, &renderer, &backend, seconds)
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
    };
    done.map(|()| ExitCode::SUCCESS)
}
