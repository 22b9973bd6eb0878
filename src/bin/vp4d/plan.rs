//! `vp4d plan`, `vp4d evaluate`, `vp4d reproduce table-3.2`.

use std::path::{Path, PathBuf};

use crate::io::{human_lines, output_dir, read_trajectories, with_progress, write_file, write_json};

use serde::Serialize;
use vp4d::Scenario;
use vp4d::coverage::CoverageEngine;
use vp4d::plan::{Evaluation, Plan, PlanSettings, PlannerKind, Trajectory};
use vp4d::setup::plan_settings_with;
use vp4d::world::{MotionModel, World};

#[derive(clap::Args)]
pub struct PlanArgs {
    /// Scenario file.
    file: PathBuf,
    /// sequential | sequential-unconstrained | formation | formation-flyable | coordinated | coordinated-search | view-search | myopic
    /// (default: what the file asks for).
    #[arg(long)]
    planner: Option<String>,
    /// Rounds of sequential planning (> 1: round robin; default: the file's).
    #[arg(long)]
    iterations: Option<u32>,
    /// The lattice to plan on: dynamic (velocity in the state, flown as
    /// planned), limits (hops at full speed) or one-cell (default: the
    /// file's `lattice.motion`).
    #[arg(long, value_name = "MODEL")]
    motion: Option<String>,
    /// A GreedyPerspectives starts.csv whose configuration replaces the drone starts.
    #[arg(long, value_name = "CSV")]
    starts: Option<PathBuf>,
    /// Which configuration of --starts (0-based).
    #[arg(long, default_value_t = 0, requires = "starts")]
    start_index: usize,
    /// Render scale in (0, 1] (default: the world's).
    #[arg(long)]
    render_scale: Option<f64>,
    /// Worker threads (default: all cores; 1: the calling thread only).
    #[arg(long)]
    threads: Option<usize>,
    /// Renderer: auto (a hardware GPU if the build has one, else the CPU), cpu or gpu.
    #[arg(long, default_value = "auto")]
    backend: String,
    /// Formation baseline as the reference code runs it: formations turn
    /// with the actor, only the first actor's orientation is optimised (by
    /// its drones' plain PPA sum), its fixed camera (focal 2500, 4000 x 3000).
    #[arg(long)]
    reference_formation: bool,
    /// Plan with a view cache keyed by state only, as the reference code
    /// does (drones plan with other drones' images); scored with their own.
    #[arg(long)]
    reference_cache: bool,
    /// Coordinated planners: most seconds in the constraint tree; when it
    /// runs out the best breach-free plan found (at worst the sequential
    /// plan) is returned.
    #[arg(long, value_name = "SECONDS")]
    time_budget: Option<f64>,
    /// Coordinated planners: most constraint-tree nodes expanded.
    #[arg(long, value_name = "N")]
    coordinated_nodes: Option<usize>,
    /// Coordinated planners: the focal factor w >= 1 (among open nodes
    /// within a factor w of the best objective, expand the one with the
    /// fewest breaches; 1 = best-first).
    #[arg(long, value_name = "W")]
    focal_weight: Option<f64>,
    /// Write the plan as JSON here (`-` for standard output).
    #[arg(long, value_name = "OUT")]
    json: Option<PathBuf>,
    /// Write plan.json, trajectories.csv, topdown.png, views.png and reward.png into this folder.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Also plan with these planners (comma-separated) and plot their rewards in reward.png.
    #[arg(long, value_name = "PLANNERS", value_delimiter = ',')]
    compare: Vec<String>,
}

#[derive(clap::Args)]
pub struct RenderArgs {
    /// Scenario file the plan was made on.
    file: PathBuf,
    /// The plan (plan.json as `plan --out` or `plan --json` writes it).
    #[arg(long, value_name = "plan.json")]
    plan: PathBuf,
    /// Folder for topdown.png, views.png and reward.png.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

/// One row per drone and step: drone, t, time, x, y, z, yaw, pitch.
fn trajectories_csv(world: &World, trs: &[Trajectory]) -> String {
    let mut out = String::from("drone,t,time,x,y,z,yaw,pitch\n");
    for tr in vp4d::export::plan_json::trajectories_json(world, trs) {
        for p in tr.poses {
            out += &format!(
                "{},{},{},{},{},{},{},{}\n",
                tr.drone,
                p.t,
                p.time,
                p.x,
                p.y,
                p.z,
                p.yaw,
                p.pitch.unwrap_or_default()
            );
        }
    }
    out
}

fn settings_for(s: &Scenario, a: &PlanArgs) -> vp4d::Result<PlanSettings> {
    let planner = match &a.planner {
        Some(p) => {
            PlannerKind::from_name(p).ok_or_else(|| vp4d::Error::invalid("--planner", p, PlannerKind::EXPECTED))?
        }
        None => vp4d::setup::planner_kind(s).map_err(|e| e.in_file(&a.file))?,
    };
    let mut settings = plan_settings_with(s, planner);
    if let Some(k) = a.iterations {
        if k == 0 {
            return Err(vp4d::Error::invalid("--iterations", 0, "must be >= 1"));
        }
        settings.iterations = k;
    }
    settings.coverage.render_scale = a.render_scale.or(settings.coverage.render_scale);
    settings.coverage.threads = a.threads;
    settings.coverage.backend = vp4d::coverage::Backend::parse("--backend", &a.backend)?;
    settings.formation.first_actor_only = a.reference_formation;
    settings.reference_shared_cache = a.reference_cache;
    if let Some(b) = a.time_budget {
        if !(b.is_finite() && b >= 0.0) {
            return Err(vp4d::Error::invalid("--time-budget", b, "must be a number of seconds >= 0"));
        }
        settings.time_budget = Some(b);
    }
    if let Some(n) = a.coordinated_nodes {
        settings.coordinated_nodes = n;
    }
    if let Some(w) = a.focal_weight {
        if !(w.is_finite() && w >= 1.0) {
            return Err(vp4d::Error::invalid("--focal-weight", w, "must be >= 1"));
        }
        settings.focal_weight = w;
    }
    Ok(settings)
}

/// Runs a plan with a progress bar on a terminal.
fn run_plan(world: &World, settings: &PlanSettings) -> vp4d::Result<Plan> {
    with_progress("planning", |progress| vp4d::plan::run(world, settings, progress))
}

pub fn plan(a: &PlanArgs) -> vp4d::Result<()> {
    let mut s = Scenario::load(&a.file)?;
    if let Some(csv) = &a.starts {
        s = s.with_gp_starts(csv, a.start_index)?;
    }
    if let Some(m) = &a.motion {
        let m = MotionModel::from_name(m).ok_or_else(|| vp4d::Error::invalid("--motion", m, MotionModel::EXPECTED))?;
        s.world = s.world.with_motion(m);
    }
    let settings = settings_for(&s, a)?;
    let compare = a
        .compare
        .iter()
        .map(|name| {
            PlannerKind::from_name(name).ok_or_else(|| vp4d::Error::invalid("--compare", name, PlannerKind::EXPECTED))
        })
        .collect::<vp4d::Result<Vec<_>>>()?;
    if let Some(dir) = &a.out {
        output_dir(dir)?;
    }
    let p = run_plan(&s.world, &settings).map_err(|e| e.in_file(&a.file))?;
    let e = &p.evaluation;
    let say = human_lines(a.json.as_deref());
    say(format!(
        "{}: {} on {} drones, mean view reward {:.1} ({:.1} per drone), {} drones in collisions, {:.2} s, {} views rendered",
        s.world.name(),
        p.planner.name(),
        p.trajectories.len(),
        e.mean_view_reward,
        e.mean_view_reward_per_drone,
        e.collisions,
        p.wall_seconds,
        p.views_rendered
    ));
    if let Some(out) = &a.json {
        write_json(out, &vp4d::export::plan_json::plan_json(&s.world, &p))?;
    }
    if let Some(dir) = &a.out {
        let mut series = vec![(p.planner.name().to_string(), e.view_reward_per_step.clone())];
        for kind in compare.into_iter().filter(|&k| k != p.planner) {
            let other = run_plan(&s.world, &PlanSettings { planner: kind, ..settings.clone() })?;
            say(format!("  compared: {} mean view reward {:.1}", kind.name(), other.evaluation.mean_view_reward));
            series.push((kind.name().to_string(), other.evaluation.view_reward_per_step));
        }
        write_file(&dir.join("plan.json"), &(vp4d::export::plan_json::plan_json(&s.world, &p) + "\n"))?;
        write_file(&dir.join("trajectories.csv"), &trajectories_csv(&s.world, &p.trajectories))?;
        // The flyable version beside the lattice one; a smoothing that fails
        // its clearance check is not written (`vp4d export --allow-unsafe`
        // writes it with its violations). Its flight, scored as the plan was
        // (same render scale), is drawn beside the plan in reward.png.
        let smooth_csv = match vp4d::flight::smooth::smooth(&s.world, &p.trajectories, &Default::default()) {
            Ok(sm) => {
                say(format!("  {}", crate::export::summary(&sm)));
                let csv = crate::export::smooth_csv(
                    &s.world,
                    &sm,
                    vp4d::flight::smooth::DEFAULT_SAMPLE_RATE,
                    s.geo.as_ref(),
                )?;
                write_file(&dir.join("smooth.csv"), &csv)?;
                let engine = CoverageEngine::new(&s.world, settings.coverage)?;
                // Next to the plan's own line, before any --compare planner.
                series.insert(1, crate::pictures::flown_series(&s.world, &engine, p.planner.name(), &sm)?);
                "smooth.csv, "
            }
            Err(e) => {
                // Not a stale one from an earlier run beside the new plan either.
                match std::fs::remove_file(dir.join("smooth.csv")) {
                    Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                        return Err(vp4d::Error::io(&dir.join("smooth.csv"), e));
                    }
                    _ => {}
                }
                eprintln!("warning: smooth.csv not written: {e}");
                ""
            }
        };
        crate::pictures::write_all(dir, &s.world, &p.trajectories, &series)?;
        say(format!(
            "wrote {}: plan.json, trajectories.csv, {smooth_csv}topdown.png, views.png, reward.png",
            dir.display()
        ));
    }
    Ok(())
}

/// The pictures of a saved plan, its rewards from the file, and its flight
/// (the smoothing of the plan, when it is clear) scored at the step times.
pub fn render(a: &RenderArgs) -> vp4d::Result<()> {
    let s = Scenario::load(&a.file)?;
    let trs = read_trajectories(&s, &a.plan)?;
    let text = std::fs::read_to_string(&a.plan).map_err(|e| vp4d::Error::io(&a.plan, e))?;
    let value: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| vp4d::Error::parse("plan", e.to_string()).in_file(&a.plan))?;
    let name = value.get("planner").and_then(|v| v.as_str()).unwrap_or("plan").to_string();
    // The flight is scored at the render scale the plan was scored at, so
    // that its line compares with the file's rewards.
    let render_scale = value.pointer("/settings/render_scale").and_then(|v| v.as_f64());
    let engine =
        || CoverageEngine::new(&s.world, vp4d::coverage::CoverageOptions { render_scale, ..Default::default() });
    let rewards: Vec<f64> = match value.get("view_reward_per_step") {
        Some(v) => serde_json::from_value(v.clone())
            .map_err(|e| vp4d::Error::parse("view_reward_per_step", e.to_string()).in_file(&a.plan))?,
        // A bare trajectories file: score it.
        None => vp4d::plan::evaluate(&s.world, &engine()?, &trs)?.view_reward_per_step,
    };
    let mut series = vec![(name, rewards)];
    // A plan whose smoothing fails its clearance check has no flight to
    // draw (`vp4d export` says why).
    if let Ok(sm) = vp4d::flight::smooth::smooth(&s.world, &trs, &Default::default()) {
        let flown = crate::pictures::flown_series(&s.world, &engine()?, &series[0].0, &sm)?;
        series.push(flown);
    }
    output_dir(&a.out)?;
    crate::pictures::write_all(&a.out, &s.world, &trs, &series)?;
    println!("wrote {}: topdown.png, views.png, reward.png", a.out.display());
    Ok(())
}

#[derive(clap::Args)]
pub struct EvaluateArgs {
    /// Scenario file.
    file: PathBuf,
    /// JSON file holding `trajectories` (as `vp4d plan --json` writes), or just that array.
    #[arg(long)]
    trajectories: PathBuf,
    /// Write the scores as JSON here (`-` for standard output).
    #[arg(long, value_name = "OUT")]
    json: Option<PathBuf>,
}

#[derive(Serialize)]
struct EvaluationJson<'a> {
    schema: &'static str,
    view_reward_per_step: &'a [f64],
    mean_view_reward: f64,
    mean_view_reward_per_drone: f64,
    collisions: usize,
    conflict_events: usize,
    /// Per actor face, its share of the mean view reward.
    faces: Vec<FaceRewardJson>,
}

#[derive(Serialize)]
struct FaceRewardJson {
    actor: usize,
    face: usize,
    /// The face's name (a body part of a skinned character), when it has one.
    #[serde(skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    mean_reward: f64,
}

pub fn evaluate(a: &EvaluateArgs) -> vp4d::Result<()> {
    let s = Scenario::load(&a.file)?;
    let w = &s.world;
    let trs = read_trajectories(&s, &a.trajectories)?;
    let engine = CoverageEngine::new(w, Default::default())?;
    let e: Evaluation = vp4d::plan::evaluate(w, &engine, &trs).map_err(|e| e.in_file(&a.trajectories))?;
    human_lines(a.json.as_deref())(format!(
        "{}: {} trajectories, mean view reward {:.1} ({:.1} per drone), {} drones in collisions",
        w.name(),
        trs.len(),
        e.mean_view_reward,
        e.mean_view_reward_per_drone,
        e.collisions
    ));
    if let Some(out) = &a.json {
        let json = EvaluationJson {
            schema: "vp4d-evaluation/1",
            view_reward_per_step: &e.view_reward_per_step,
            mean_view_reward: e.mean_view_reward,
            mean_view_reward_per_drone: e.mean_view_reward_per_drone,
            collisions: e.collisions,
            conflict_events: e.conflict_events,
            faces: w
                .actors()
                .iter()
                .enumerate()
                .flat_map(|(a, actor)| (0..actor.faces().len()).map(move |f| (a, f, actor)))
                .zip(&e.face_reward)
                .map(|((actor, face, x), &mean_reward)| FaceRewardJson {
                    actor,
                    face,
                    name: x.face_name(face).map(str::to_string),
                    mean_reward,
                })
                .collect(),
        };
        write_json(out, &serde_json::to_string_pretty(&json).expect("plain data"))?;
    }
    Ok(())
}

/// `vp4d reproduce table-3.2`: five scenarios x 10 start configurations x
/// {formation, sequential without and with inter-robot constraints}.
pub fn table_3_2(corpus: &Path, configs: usize) -> vp4d::Result<()> {
    let paper = [
        ("split", 1380.0, (1352.0, 34.0, 0.4), (1351.0, 35.0)),
        ("large", 1413.0, (1390.0, 27.0, 10.7), (1381.0, 27.0)),
        ("merge", 1149.0, (1275.0, 26.0, 0.2), (1274.0, 28.0)),
        ("corridor", 1612.0, (1808.0, 86.0, 0.8), (1812.0, 85.0)),
        ("forest", 2114.0, (2534.0, 73.0, 0.2), (2505.0, 116.0)),
    ];
    println!("Table 3.2: mean view reward per robot over {configs} start configurations (this run | paper)");
    println!(
        "{:<9} | {:>7} {:>7} {:>7} | {:>22} {:>19} | {:>11} {:>11} {:>11} | {:>7}",
        "test",
        "form.",
        "(ref.)",
        "paper",
        "seq. w/o inter-robot",
        "paper",
        "sequential",
        "(ref. cache)",
        "paper",
        "time/s"
    );
    for (name, p_form, p_nocol, p_seq) in paper {
        let dir = corpus.join(name);
        let seq = Scenario::load(dir.join("seq.yaml"))?;
        let form = Scenario::load(dir.join("form.yaml"))?;
        let csv = dir.join("starts.csv");
        let start = std::time::Instant::now();
        let mut f = plan_settings_with(&form, PlannerKind::Formation);
        // Per robot of the sequential team, as the paper reports Forest (its
        // formation gets a third drone "for free" but is divided by two).
        let robots = seq.world.drones().len() as f64;
        let formation = run_plan(&form.world, &f)?.evaluation.mean_view_reward / robots;
        f.formation.first_actor_only = true;
        let formation_ref = run_plan(&form.world, &f)?.evaluation.mean_view_reward / robots;
        let (mut nocol, mut constrained, mut rc, mut shared) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for k in 0..configs {
            let s = seq.with_gp_starts(&csv, k)?;
            let mut settings = plan_settings_with(&s, PlannerKind::SequentialUnconstrained);
            let p = run_plan(&s.world, &settings)?;
            nocol.push(p.evaluation.mean_view_reward_per_drone);
            rc.push(p.evaluation.collisions as f64);
            settings.planner = PlannerKind::Sequential;
            constrained.push(run_plan(&s.world, &settings)?.evaluation.mean_view_reward_per_drone);
            // The same, planned through the reference's state-only view cache.
            settings.reference_shared_cache = true;
            shared.push(run_plan(&s.world, &settings)?.evaluation.mean_view_reward_per_drone);
        }
        let (m1, s1) = mean_std(&nocol);
        let (m2, s2) = mean_std(&constrained);
        let (r, _) = mean_std(&rc);
        let (m3, s3) = mean_std(&shared);
        println!(
            "{:<9} | {:>7.0} {:>7.0} {:>7.0} | {:>4.0} ± {:>3.0} r_c {:>4.1} | {:>4.0} ± {:>3.0} r_c {:>4.1} | {:>4.0} ± {:>4.0} | {:>4.0} ± {:>4.0} | {:>4.0} ± {:>4.0} | {:>7.1}",
            name,
            formation,
            formation_ref,
            p_form,
            m1,
            s1,
            r,
            p_nocol.0,
            p_nocol.1,
            p_nocol.2,
            m2,
            s2,
            m3,
            s3,
            p_seq.0,
            p_seq.1,
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len().max(1) as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / n;
    (m, var.sqrt())
}

/// `vp4d reproduce table-3.3`: sequential planning with value iteration, the
/// coordinated planner with value iteration and with the view search, and
/// the unconstrained upper reference, on scenarios where the inter-robot
/// constraints bind (thesis 3.10.1, Table 3.3, Figures 3.13-3.15).
pub fn table_3_3(files: &[PathBuf], render_scale: Option<f64>) -> vp4d::Result<()> {
    let paper = [
        ("Sequential w/ Value Itr.", 4127.0, 482.0),
        ("Coordinated w/ Value Itr.", 4662.0, 3981.0),
        ("Coordinated w/ View Search", 3922.0, 2.7),
    ];
    let methods = [
        (PlannerKind::Sequential, "sequential + value iteration"),
        (PlannerKind::Coordinated, "coordinated + value iteration"),
        (PlannerKind::CoordinatedSearch, "coordinated + view search"),
        (PlannerKind::SequentialUnconstrained, "no inter-robot constraints"),
    ];
    println!("Table 3.3 (reward = view reward summed over the horizon, all drones; the paper's is 'scaled')");
    println!("paper, corridor: {}", paper.map(|(m, r, t)| format!("{m} {r:.0} in {t} s")).join("; "));
    for file in files {
        let s = Scenario::load(file)?;
        println!();
        println!(
            "{} ({} steps, {} drones, {} actors)",
            s.world.name(),
            s.world.time().horizon,
            s.world.drones().len(),
            s.world.actors().len()
        );
        println!("{:<30} {:>10} {:>9} {:>9} {:>8}  reward per step", "method", "reward", "time/s", "views", "breach");
        for (kind, label) in methods {
            let mut settings = plan_settings_with(&s, kind);
            settings.coverage.render_scale = render_scale.or(settings.coverage.render_scale);
            let p = run_plan(&s.world, &settings)?;
            let e = &p.evaluation;
            let steps: Vec<String> = e.view_reward_per_step.iter().map(|r| format!("{r:.0}")).collect();
            println!(
                "{:<30} {:>10.0} {:>9.3} {:>9} {:>8}  {}",
                label,
                e.view_reward_per_step.iter().sum::<f64>(),
                p.wall_seconds,
                p.views_rendered,
                e.conflict_events,
                steps.join(" ")
            );
        }
    }
    Ok(())
}
