//! The documents promise what the code does: README's test command is the
//! one CI runs, and ARCHITECTURE.md names every module folder.

use std::path::Path;

fn read(p: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(p)).unwrap_or_else(|e| panic!("{p}: {e}"))
}

#[test]
fn ci_runs_the_readme_test_command() {
    let readme = read("README.md");
    let ci = read(".ci/run");
    let last = ci.lines().rev().find(|l| !l.trim().is_empty() && !l.starts_with('#')).unwrap().trim();
    assert!(readme.lines().any(|l| l.trim() == last), "README.md must show CI's command `{last}`");
    // The two commands sit at the top, before any other section.
    let try_it = readme.find("## Try it").expect("a `Try it` section");
    assert!(readme[..try_it].matches("\n## ").count() == 0, "`Try it` is the first section");
    let run = readme.find("cargo run --release -- ").expect("the run command");
    assert!(run > try_it && readme.find(last).unwrap() > run);
}

#[test]
fn architecture_names_every_module_folder() {
    let arch = read("ARCHITECTURE.md");
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    for entry in std::fs::read_dir(&src).unwrap() {
        let entry = entry.unwrap();
        let name = entry.file_name().to_string_lossy().into_owned();
        if name == "lib.rs" {
            continue;
        }
        let shown = if entry.path().is_dir() { format!("src/{name}/") } else { format!("src/{name}") };
        assert!(arch.contains(&shown), "ARCHITECTURE.md does not mention {shown}");
    }
    for folder in ["world", "scenario", "coverage", "plan", "bin/vp4d"] {
        for file in std::fs::read_dir(src.join(folder)).unwrap() {
            let name = file.unwrap().file_name().to_string_lossy().into_owned();
            if name != "mod.rs" {
                assert!(arch.contains(&format!("`{name}`")), "ARCHITECTURE.md does not describe src/{folder}/{name}");
            }
        }
    }
}
