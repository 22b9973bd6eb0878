//! The bundled example scenarios in `examples/scenarios/`: every file loads,
//! has the counts of the thesis's Table 3.1, puts its actors on free ground and
//! its drones in free cells, and survives the round trip through a native file.

use std::path::{Path, PathBuf};

use vp4d::Scenario;
use vp4d::scenario::Format;

/// Actors never stand in a cell at least this high.
const FREE_GROUND: f64 = 2.5;

/// What each bundled file must hold: file stem, drones, actors, steps, and
/// whether some cells block flight at the drones' altitude (env collision).
/// Table 3.1 of the thesis, plus the tiny JSON/TOML world.
const EXPECTED: &[(&str, usize, usize, usize, bool)] = &[
    ("split", 4, 2, 15, true),
    ("large", 18, 6, 10, false),
    ("merge", 4, 2, 17, true),
    ("corridor", 2, 2, 17, true),
    // The ego-centric corridor of thesis 3.10.1 (Table 3.3): 8 steps, 2 drones, 2 actors.
    ("corridor-8", 2, 2, 8, true),
    ("forest", 2, 3, 20, true),
    ("bottleneck", 4, 4, 11, true),
    ("tiny", 1, 1, 6, true),
];

const TABLE_3_1: [&str; 6] = ["split", "large", "merge", "corridor", "forest", "bottleneck"];

fn examples_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples").join("scenarios")
}

/// Every scenario file (by extension) in `examples/scenarios`, sorted.
fn scenario_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(examples_dir())
        .expect("examples/scenarios exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && Format::from_path(p).is_some())
        .collect();
    files.sort();
    files
}

fn stem(path: &Path) -> &str {
    path.file_stem().and_then(|s| s.to_str()).unwrap()
}

fn load(path: &Path) -> Scenario {
    Scenario::load(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn every_table_row_is_bundled_in_yaml() {
    for name in TABLE_3_1 {
        let path = examples_dir().join(format!("{name}.yaml"));
        assert!(path.is_file(), "missing {}", path.display());
    }
    let files = scenario_files();
    for format in ["json", "toml"] {
        assert!(files.iter().any(|p| p.extension().is_some_and(|e| e == format)), "no bundled {format} scenario");
    }
}

#[test]
fn bundled_scenarios_match_table_3_1() {
    let files = scenario_files();
    assert!(files.len() >= TABLE_3_1.len() + 2, "{files:?}");
    for path in &files {
        let name = path.display();
        let &(_, drones, actors, steps, collision) = EXPECTED
            .iter()
            .find(|e| e.0 == stem(path))
            .unwrap_or_else(|| panic!("{name}: not in the EXPECTED table of tests/examples.rs"));
        let s = load(path);
        let w = &s.world;
        let map = w.map();
        assert_eq!(w.drones().len(), drones, "{name}: drones");
        assert_eq!(w.actors().len(), actors, "{name}: actors");
        assert_eq!(w.time().horizon, steps, "{name}: steps");

        // Environment collision at every drone altitude (all are 5 m here).
        for d in w.drones() {
            let obstacles = map.obstacle_count(d.start.z);
            if collision {
                assert!(obstacles > 0, "{name}: no obstacle at {} m", d.start.z);
            } else {
                assert_eq!(obstacles, 0, "{name}: obstacles at {} m", d.start.z);
                assert!(map.occluder_count() > 0, "{name}: nothing occludes");
            }
        }

        // Actors walk on free ground, on the map, at every step.
        for a in w.actors() {
            assert_eq!(a.trajectory().len(), steps, "{name}/{}", a.name());
            for (t, p) in a.trajectory().iter().enumerate() {
                let (i, j) = map
                    .cell_at(p.x, p.y)
                    .unwrap_or_else(|| panic!("{name}/{} t={t}: ({}, {}) off the map", a.name(), p.x, p.y));
                let h = map.height(i, j);
                assert!(
                    h < FREE_GROUND,
                    "{name}/{} t={t}: ({}, {}) in cell ({i}, {j}) of height {h} m",
                    a.name(),
                    p.x,
                    p.y
                );
            }
            assert!(a.safety_radius() > 0.0, "{name}/{}: no safety radius", a.name());
        }

        // Drones start in free cells (the loader checks this too).
        for (k, d) in w.drones().iter().enumerate() {
            let (i, j, _) = w.start_state(k);
            assert!(!map.is_obstacle(i, j, d.start.z), "{name}/{}: starts in an obstacle", d.name);
            assert!(d.safety_radius > 0.0, "{name}/{}: no safety radius", d.name);
        }
    }
}

#[test]
fn bundled_scenarios_round_trip_through_native_yaml() {
    for path in scenario_files() {
        let name = path.display();
        let s = load(&path);
        let text = s.to_native(Format::Yaml).unwrap();
        // A different base directory: the written file is self-contained.
        let back = Scenario::from_text(&text, Format::Yaml, Path::new("/nonexistent"))
            .unwrap_or_else(|e| panic!("{name} after to_native: {e}"));
        let renamed = back.world.clone().renamed(s.world.name());
        assert_eq!(renamed, s.world, "{name}: the world changed");
        assert_eq!(back.planner, s.planner, "{name}: the planner settings changed");
    }
}

#[test]
fn bundled_scenarios_round_trip_through_native_json_and_toml() {
    for path in scenario_files() {
        let name = path.display();
        let s = load(&path);
        for format in [Format::Json, Format::Toml] {
            let text = s.to_native(format).unwrap();
            let back = Scenario::from_text(&text, format, &examples_dir())
                .unwrap_or_else(|e| panic!("{name} as {}: {e}", format.name()));
            let renamed = back.world.renamed(s.world.name());
            assert_eq!(renamed, s.world, "{name} as {}", format.name());
        }
    }
}

#[test]
fn tiny_json_and_toml_are_the_same_world() {
    let json = load(&examples_dir().join("tiny.json"));
    let toml = load(&examples_dir().join("tiny.toml"));
    assert_eq!(json, toml);
}
