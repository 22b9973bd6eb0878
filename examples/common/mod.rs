//! What every example shares: which scenario it reads, and how it exits.

use std::path::PathBuf;
use std::process::ExitCode;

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
