//! What the GPU tests share: their engine, which must be on the adapter
//! and API the run expects, and their run on GL (wgpu picks its device
//! once per process, so a child process runs the named tests with
//! `WGPU_BACKEND=gl`).

/// Runs `tests` of the current test binary in a child process on GL
/// (`VP4D_EXPECT_API=Gl`, the GPU required) and fails, naming `what`, unless
/// each of them ran and passed. Does nothing unless `VP4D_REQUIRE_GL=1`
/// (and not inside such a child).
pub fn run_on_gl(what: &str, tests: &[&str]) {
    if std::env::var("VP4D_REQUIRE_GL").as_deref() != Ok("1") || std::env::var("WGPU_BACKEND").is_ok() {
        return;
    }
    // libtest's threads, several at once: vp4d serialises its use of the
    // GL device (wgpu's GL backend panics where two threads wait on its
    // context for long), and this is where that is tested.
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact"])
        .args(tests)
        .env("WGPU_BACKEND", "gl")
        .env("VP4D_EXPECT_API", "Gl")
        .env("VP4D_REQUIRE_GPU", "1")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{what} on GL failed:\n{text}");
    if let Err(why) = child_run_passed(&text, tests) {
        panic!("{what} on GL: {why}:\n{text}");
    }
}

/// Whether a libtest run's output shows exactly `tests`, each `... ok`,
/// and a summary of that many passed with none failed or ignored.
pub fn child_run_passed(output: &str, tests: &[&str]) -> Result<(), String> {
    let mut ran = std::collections::BTreeMap::new();
    for line in output.lines() {
        if let Some((name, outcome)) = line.strip_prefix("test ").and_then(|rest| rest.split_once(" ... ")) {
            ran.insert(name.to_string(), outcome.trim().to_string());
        }
    }
    for t in tests {
        match ran.get(*t).map(String::as_str) {
            Some("ok") => {}
            Some(other) => return Err(format!("{t}: {other}")),
            None => return Err(format!("{t} did not run")),
        }
    }
    if let Some(extra) = ran.keys().find(|k| !tests.contains(&k.as_str())) {
        return Err(format!("{extra} ran, which was not asked for"));
    }
    let summary = output
        .lines()
        .find_map(|l| l.strip_prefix("test result: "))
        .ok_or_else(|| "no `test result:` line".to_string())?;
    let count = |what: &str| -> Option<usize> {
        summary.split([';', '.']).find_map(|part| part.trim().strip_suffix(what)?.trim().parse().ok())
    };
    let expected = (Some(tests.len()), Some(0), Some(0));
    let got = (count(" passed"), count(" failed"), count(" ignored"));
    if !summary.starts_with("ok.") || got != expected {
        return Err(format!("`test result: {summary}`: expected ok. {} passed; 0 failed; 0 ignored", tests.len()));
    }
    Ok(())
}

/// A GPU engine on `w` (`None`, saying so, where there is no adapter,
/// unless `VP4D_REQUIRE_GPU=1`), checked against `VP4D_EXPECT_ADAPTER` and
/// `VP4D_EXPECT_API`.
#[cfg(feature = "gpu")]
pub fn gpu_engine_on(
    w: &vp4d::world::World,
    scale: f64,
    gpu_path: vp4d::coverage::GpuPath,
) -> Option<vp4d::coverage::CoverageEngine> {
    let opts = vp4d::coverage::CoverageOptions {
        render_scale: Some(scale),
        backend: vp4d::coverage::Backend::Gpu,
        gpu_path,
        ..Default::default()
    };
    match vp4d::coverage::CoverageEngine::new(w, opts) {
        Ok(e) => {
            let info = e.backend();
            assert_eq!(info.backend, vp4d::coverage::Backend::Gpu);
            if let Ok(want) = std::env::var("VP4D_EXPECT_ADAPTER") {
                let name = info.adapter.clone().unwrap_or_default();
                assert!(name.to_lowercase().contains(&want.to_lowercase()), "adapter {info} is not {want:?}");
            }
            if let Ok(want) = std::env::var("VP4D_EXPECT_API") {
                assert_eq!(info.api.as_deref(), Some(want.as_str()), "adapter {info}");
            }
            Some(e)
        }
        Err(e) => {
            assert_ne!(std::env::var("VP4D_REQUIRE_GPU").as_deref(), Ok("1"), "VP4D_REQUIRE_GPU=1 but: {e}");
            assert_eq!(e.kind(), vp4d::ErrorKind::Unsupported, "{e}");
            let test = std::thread::current().name().unwrap_or("a GPU test").to_string();
            super::skip_note(&format!("skipped {test}: no GPU adapter here (VP4D_REQUIRE_GPU=1 requires one): {e}"));
            None
        }
    }
}
