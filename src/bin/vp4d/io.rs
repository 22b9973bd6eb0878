//! What the commands share: where their output goes (folders, files,
//! standard output), progress bars, and reading a plan file back. Below
//! every command module.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use vp4d::Scenario;
use vp4d::plan::{PlannerKind, Trajectory};
use vp4d::setup::plan_settings_with;

/// Makes `dir` (and its parents) or says why not.
pub(crate) fn output_dir(dir: &Path) -> vp4d::Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| vp4d::Error::io(dir, e))?;
    // Fail now, not after planning, when the folder is not writable.
    let probe = dir.join(".vp4d-write-test");
    std::fs::write(&probe, b"").map_err(|e| vp4d::Error::io(dir, e))?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}

pub(crate) fn write_file(path: &Path, text: &str) -> vp4d::Result<()> {
    std::fs::write(path, text).map_err(|e| vp4d::Error::io(path, e))
}

/// Where the lines for people go: standard output, unless the JSON goes
/// there (`--json -`), which must stay parseable, so then standard error.
pub(crate) fn human_lines(json: Option<&Path>) -> fn(String) {
    if json == Some(Path::new("-")) { |line| eprintln!("{line}") } else { |line| println!("{line}") }
}

pub(crate) fn write_json(out: &Path, text: &str) -> vp4d::Result<()> {
    if out == Path::new("-") {
        println!("{text}");
        Ok(())
    } else {
        std::fs::write(out, text.to_string() + "\n").map_err(|e| vp4d::Error::io(out, e))
    }
}

/// Runs `work` (which reports its progress in [0, 1] and is never
/// cancelled) with a progress bar labelled `what` on a terminal.
pub(crate) fn with_progress<T>(
    what: &str,
    work: impl FnOnce(&mut dyn FnMut(f64) -> bool) -> vp4d::Result<Option<T>>,
) -> vp4d::Result<T> {
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(1000);
        let template = format!("{{spinner}} {what} [{{bar:40}}] {{percent}}% {{elapsed}}");
        b.set_style(indicatif::ProgressStyle::with_template(&template).expect("valid template"));
        b
    });
    let out = work(&mut |f| {
        if let Some(b) = &bar {
            b.set_position((f * 1000.0) as u64);
        }
        true
    })?
    .expect("never cancelled");
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(out)
}

/// The trajectories of a plan file (as `plan --json` writes it, or just its
/// `trajectories` array): each with its own camera and pitch when it has
/// them, else the world drone's camera, else (a world without drones) the
/// formation block's.
pub(crate) fn read_trajectories(s: &Scenario, path: &Path) -> vp4d::Result<Vec<Trajectory>> {
    let text = std::fs::read_to_string(path).map_err(|e| vp4d::Error::io(path, e))?;
    let list = vp4d::export::plan_json::parse_trajectories(&text).map_err(|e| e.in_file(path))?;
    let formation = plan_settings_with(s, PlannerKind::Formation).formation.camera;
    vp4d::export::plan_json::trajectories_from_json(&s.world, &list, Some(formation)).map_err(|e| e.in_file(path))
}

/// `--starts` / `--start-set`: a GreedyPerspectives start configuration
/// in place of the file's drone starts (every command that loads a file).
#[derive(clap::Args)]
pub(crate) struct StartsArgs {
    /// A GreedyPerspectives `starts.csv` whose start configuration replaces the file's drone starts.
    #[arg(long, value_name = "CSV")]
    starts: Option<PathBuf>,
    /// Which configuration of `--starts` to use (0-based).
    #[arg(long, value_name = "K", default_value_t = 0, requires = "starts")]
    start_set: usize,
}

/// Loads a scenario file with the start configuration `starts` asks for.
pub(crate) fn load(file: &Path, starts: &StartsArgs) -> vp4d::Result<Scenario> {
    let s = Scenario::load(file)?;
    for w in &s.warnings {
        eprintln!("warning: {w}");
    }
    match &starts.starts {
        Some(csv) => s.with_gp_starts(csv, starts.start_set),
        None => Ok(s),
    }
}
