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

/// The byte size of each C ABI struct, by its C name.
macro_rules! sizes {
    ($($t:ident),* $(,)?) => {
        [$((stringify!($t), std::mem::size_of::<vp4d::ffi::$t>())),*]
    };
}

#[test]
fn readme_s_struct_table_has_every_struct_of_the_header_at_its_size() {
    let sizes = sizes![
        vp4d_image_model_info,
        vp4d_cluster_desc,
        vp4d_grouping_info,
        vp4d_coverage_desc,
        vp4d_pose,
        vp4d_face_coverage,
        vp4d_export_desc,
        vp4d_plan_desc,
        vp4d_plan_summary,
        vp4d_camera,
        vp4d_trajectory_desc,
        vp4d_replanner_desc,
        vp4d_pose2,
        vp4d_vec2,
        vp4d_command,
        vp4d_replanner_info,
        vp4d_simulate_desc,
        vp4d_simulation_info,
        vp4d_smooth_desc,
        vp4d_smooth_info,
        vp4d_sample,
        vp4d_violation,
        vp4d_actor_desc,
        vp4d_drone_desc,
        vp4d_world_builder_desc,
        vp4d_world_info,
        vp4d_mesh_actor_desc,
    ];
    // The list above is the header's: a struct added there must be added here.
    let header = read("include/vp4d.h");
    let mut declared: Vec<&str> = header
        .lines()
        .filter_map(|l| l.strip_prefix("} ")?.strip_suffix(';'))
        .filter(|n| n.starts_with("vp4d_"))
        .collect();
    let mut listed: Vec<&str> = sizes.iter().map(|s| s.0).collect();
    declared.sort_unstable();
    listed.sort_unstable();
    assert_eq!(declared, listed, "the header's structs");
    let readme = read("README.md");
    for (name, size) in sizes {
        // A row of the table (`| `name` | direction | bytes | ...`), or the
        // plain records' line (`name` bytes).
        let row = readme.lines().find(|l| l.starts_with(&format!("| `{name}` |")));
        let stated = match row {
            Some(row) => row.split('|').nth(3).unwrap().trim().to_string(),
            None => {
                let at = readme.find(&format!("`{name}` ")).unwrap_or_else(|| panic!("README.md lists {name}"));
                readme[at + name.len() + 3..].split([',', ' ']).next().unwrap().to_string()
            }
        };
        assert_eq!(stated, size.to_string(), "README.md's size of {name}");
    }
}
