//! What every example shares: which scenario it reads, and how it exits.

use std::path::PathBuf;
use std::process::ExitCode;

use vp4d::Scenario;
use vp4d::coverage::Backend;
use vp4d::plan::PlanSettings;

/// The scenario named by the first argument, else the bundled split
/// (found from the crate root, so that an example runs from any folder).
pub fn scenario_path() -> PathBuf {
    std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios/split.yaml"))
}

/// Runs an example's body: exit status 0, or one `error:` line with
/// vp4d's message (which names the file, field and value) and status 1.
pub fn main(run: fn() -> vp4d::Result<()>) -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The file's planner settings, rendered at scale 0.1 on the CPU, so that
/// the examples run in a second and give the same numbers on any machine.
/// (`PlanSettings::new(&world, PlannerKind::Sequential)` would give the
/// world's defaults without looking at the file.)
#[allow(dead_code)] // not every example plans
pub fn settings(scenario: &Scenario) -> vp4d::Result<PlanSettings> {
    let mut settings = vp4d::setup::plan_settings(scenario)?;
    settings.coverage.render_scale = Some(0.1);
    settings.coverage.backend = Backend::Cpu;
    Ok(settings)
}
