//! `vp4d simulate`: fly a scenario with actors that deviate from their
//! script, planned once (offline) or replanned every step (receding), and
//! score both on the true actors (`vp4d::live::simulate`).

use std::path::{Path, PathBuf};
use std::time::Duration;

use vp4d::Scenario;
use vp4d::live::simulate::{Mode, Predictor, Simulation, SimulationSettings, simulate};
use vp4d::plan::PlannerKind;
use vp4d::world::World;

#[derive(clap::Args)]
pub struct SimulateArgs {
    /// Scenario file (its actor trajectories are the script).
    file: PathBuf,
    /// How far the true actors stray from the script, metres: the RMS of a
    /// smooth random offset per axis, and the scale of a time warp along
    /// the path (see `vp4d::live::simulate`).
    #[arg(long, value_name = "SIGMA", default_value_t = 0.0)]
    deviation: f64,
    /// Seed of the deviation (runs with the same seed see the same actors).
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    /// receding (replan every step from the observed actors) or offline
    /// (plan once on the script, fly it unchanged).
    #[arg(long, default_value = "receding")]
    mode: String,
    /// Receding: steps per tick's plan.
    #[arg(long, value_name = "H", default_value_t = 10)]
    horizon: usize,
    /// Receding: most milliseconds per tick, or `inf` for no limit (then
    /// the run is the same on any machine).
    #[arg(long, value_name = "B", default_value = "100")]
    budget_ms: String,
    /// Receding: how the replanner predicts the actors: script (the
    /// default: the script ahead plus the actor's observed offset from it
    /// and its trend, fading with a 2 s time constant), observed (a
    /// constant turn-rate-and-velocity Kalman filter on the observed poses
    /// alone) or oracle (the true future: a bound, not a predictor a host
    /// has).
    #[arg(long, default_value = "script")]
    predictor: String,
    /// Receding: how many sigmas of the prediction's uncertainty each
    /// actor's keep-out grows by at each look-ahead step (0: the safety
    /// radius alone).
    #[arg(long, value_name = "K", default_value_t = vp4d::live::KEEP_OUT_SIGMAS)]
    keep_out_sigmas: f64,
    /// Receding: the most metres an actor's keep-out grows by.
    #[arg(long, value_name = "M", default_value_t = vp4d::live::KEEP_OUT_CAP)]
    keep_out_cap: f64,
    /// Receding: skip the safety filter that ends every tick (to measure
    /// what it does).
    #[arg(long)]
    no_safety_filter: bool,
    /// sequential | view-search | coordinated | coordinated-search (receding
    /// takes these; offline also sequential-unconstrained and myopic).
    #[arg(long, value_name = "P", default_value = "view-search")]
    planner: String,
    /// Render scale in (0, 1] for planning and scoring (0.1: 400 x 300 of a
    /// 4000 x 3000 camera).
    #[arg(long, value_name = "R", default_value_t = vp4d::live::LIVE_RENDER_SCALE)]
    render_scale: f64,
    /// Write the result as JSON here (`-` for standard output, and the
    /// human lines go to standard error).
    #[arg(long, value_name = "OUT")]
    json: PathBuf,
    /// Also run the other mode with the same seed and write offline.json,
    /// receding.json and reward.png (both modes' view reward per step,
    /// scored on the true actors) into this folder.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// Where the lines for people go (standard error when the JSON goes to
/// standard output).
fn human_lines(json: &Path) -> fn(String) {
    crate::io::human_lines(Some(json))
}

/// The settings the arguments ask for, on `s`.
fn settings(s: &Scenario, a: &SimulateArgs) -> vp4d::Result<SimulationSettings> {
    let mode = Mode::from_name(&a.mode)
        .ok_or_else(|| vp4d::Error::invalid("--mode", &a.mode, "expected receding or offline"))?;
    let planner = PlannerKind::from_name(&a.planner)
        .ok_or_else(|| vp4d::Error::invalid("--planner", &a.planner, PlannerKind::EXPECTED))?;
    let predictor = Predictor::from_name(&a.predictor)
        .ok_or_else(|| vp4d::Error::invalid("--predictor", &a.predictor, "expected observed, script or oracle"))?;
    let budget = match a.budget_ms.trim() {
        "inf" | "none" => None,
        text => match text.parse::<f64>() {
            Ok(ms) if ms.is_finite() && ms >= 0.0 => Some(Duration::from_secs_f64(ms / 1e3)),
            _ => {
                return Err(vp4d::Error::invalid(
                    "--budget-ms",
                    text,
                    "expected a number of milliseconds >= 0, or inf for no limit",
                ));
            }
        },
    };
    let mut st = SimulationSettings::new(&s.world, mode);
    st.plan = vp4d::setup::plan_settings_with(s, planner);
    st.plan.coverage.render_scale = Some(a.render_scale);
    st.deviation = a.deviation;
    st.seed = a.seed;
    st.horizon = a.horizon;
    st.budget = budget;
    st.predictor = predictor;
    st.keep_out_sigmas = a.keep_out_sigmas;
    st.keep_out_cap = a.keep_out_cap;
    st.safety_filter = !a.no_safety_filter;
    // The simulator's own checks, named by the flags that set the fields.
    st.validate().map_err(|e| match e.field() {
        f @ ("deviation" | "horizon" | "keep_out_sigmas" | "keep_out_cap" | "render_scale") => {
            let flag = format!("--{}", f.replace('_', "-"));
            e.with_field(flag)
        }
        _ => e,
    })?;
    Ok(st)
}

/// Runs one simulation with a progress bar on a terminal.
fn run_one(world: &World, st: &SimulationSettings) -> vp4d::Result<Simulation> {
    crate::io::with_progress(&format!("simulating {}", st.mode.name()), |progress| simulate(world, st, progress))
}

fn summary(world: &World, sim: &Simulation) -> String {
    let e = &sim.realized;
    let t = sim.tick_totals();
    let ticks = if t.ticks == 0 {
        String::new()
    } else {
        format!(
            ", ticks p50 {:.1} ms p99 {:.1} ms ({} over budget, {} without a feasible plan)",
            t.ms_p50, t.ms_p99, t.budget_exhausted, t.failed
        )
    };
    format!(
        "{}: {} at deviation {} m (seed {}), realized mean view reward {:.1}, {} drones in collisions, \
         {} actor safety violations{}",
        world.name(),
        sim.settings.mode.name(),
        sim.settings.deviation,
        sim.settings.seed,
        e.mean_view_reward,
        e.collisions,
        sim.actor_safety_violations,
        ticks
    )
}

pub fn run(a: &SimulateArgs) -> vp4d::Result<()> {
    let s = Scenario::load(&a.file)?;
    let st = settings(&s, a)?;
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir).map_err(|e| vp4d::Error::io(dir, e))?;
    }
    let say = human_lines(&a.json);
    let sim = run_one(&s.world, &st).map_err(|e| e.in_file(&a.file))?;
    say(summary(&s.world, &sim));
    crate::io::write_json(&a.json, &sim.to_json(&s.world))?;
    if let Some(dir) = &a.out {
        let other_mode = match st.mode {
            Mode::Offline => Mode::Receding,
            Mode::Receding => Mode::Offline,
        };
        let other = run_one(&s.world, &SimulationSettings { mode: other_mode, ..st.clone() })
            .map_err(|e| e.in_file(&a.file))?;
        say(summary(&s.world, &other));
        let mut series = Vec::new();
        for r in [&sim, &other] {
            let name = r.settings.mode.name();
            crate::io::write_json(&dir.join(format!("{name}.json")), &r.to_json(&s.world))?;
            let label = match r.settings.mode {
                Mode::Offline => "offline".to_string(),
                Mode::Receding => format!("receding ({} predictor)", r.settings.predictor.name()),
            };
            series.push((label, r.realized.view_reward_per_step.clone()));
        }
        series.sort_by(|x, y| x.0.cmp(&y.0));
        crate::pictures::reward(&series).save(&dir.join("reward.png"))?;
        say(format!("wrote {}: offline.json, receding.json, reward.png", dir.display()));
    }
    Ok(())
}
