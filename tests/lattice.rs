//! The lattice enumerates exactly the reachable states the corpus README lists.

mod common;

use std::collections::HashSet;

use vp4d::plan::{Action, Lattice};

fn distinct_states(exp: &str) -> usize {
    let w = vp4d::Scenario::load(common::corpus_dir().join(exp).join("seq.yaml")).unwrap().world;
    let mut all = HashSet::new();
    for d in 0..w.drones().len() {
        for layer in Lattice::new(&w, d).reachable() {
            all.extend(layer.into_iter().map(|s| (s.i, s.j, s.k, s.t)));
        }
    }
    all.len()
}

#[test]
fn reachable_states_match_the_reference_counts() {
    if !common::have_corpus() {
        return;
    }
    // Exact counts from the corpus README (union over the drones of seq.yaml).
    assert_eq!(distinct_states("split"), 28_042);
    assert_eq!(distinct_states("corridor"), 29_758);
    // "About" counts in the README: within 0.5%.
    for (exp, about) in [("merge", 40_530.0), ("forest", 49_100.0), ("large", 20_950.0)] {
        let n = distinct_states(exp) as f64;
        assert!((n - about).abs() / about < 0.005, "{exp}: {n} states, README says about {about}");
    }
}

#[test]
fn gp_lattice_is_the_one_cell_model() {
    if !common::have_corpus() {
        return;
    }
    let w = vp4d::Scenario::load(common::corpus_dir().join("split/seq.yaml")).unwrap().world;
    let l = Lattice::new(&w, 0);
    assert_eq!(l.actions().len(), 27);
    assert!(l.actions().contains(&Action::STAY));
    let s = l.start();
    let p = l.pose(s);
    // Cell centre ((x + 0.5) g, (y + 0.5) g), start altitude, yaw 2 pi k / K + pi/2.
    assert_eq!((p.x, p.y, p.z), (15.5, 1.5, 5.0));
    assert!((p.yaw - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    let layers = l.reachable();
    assert_eq!(layers.len(), w.time().horizon);
    assert_eq!(layers[0], vec![s]);
    // Never inside an obstacle, never off the map.
    for layer in &layers {
        for st in layer {
            assert!(!l.blocked(st.i as usize, st.j as usize));
        }
    }
}

#[test]
fn the_limits_model_on_split_is_the_8_neighbourhood() {
    let s = common::bundled_on_limits("split.yaml");
    let l = Lattice::new(&s.world, 0);
    // 1.5 m/s x 1 s on 1 m cells: the 8-neighbourhood; 0.8 rad/s: one heading step.
    assert_eq!(l.actions().len(), 27);
    assert!(l.actions().contains(&Action::STAY));
}

#[test]
fn the_view_cache_keys_by_camera_and_state() {
    if !common::have_corpus() {
        return;
    }
    use vp4d::coverage::{CoverageEngine, CoverageOptions};
    use vp4d::plan::ViewCache;
    let w = vp4d::Scenario::load(common::corpus_dir().join("split/seq.yaml")).unwrap().world;
    let engine = CoverageEngine::new(&w, CoverageOptions::default()).unwrap();
    let cache = ViewCache::new(&w, &engine);
    // Drone 0 has tilt 1.2, drones 1-3 tilt 1.4: the same state is two views.
    let s = Lattice::new(&w, 0).start();
    let a = cache.get(0, s).unwrap();
    let b = cache.get(1, s).unwrap();
    let c = cache.get(2, s).unwrap();
    assert_eq!(cache.len(), 2);
    assert_ne!(a.raw_counts(), b.raw_counts(), "different tilts see differently");
    assert!(std::sync::Arc::ptr_eq(&b, &c), "equal cameras share the view");
    assert_eq!(cache.stats(), (1, 2));
    // Cached views are exactly the direct query.
    let direct = engine.query(&w.drones()[0].camera, &Lattice::new(&w, 0).pose(s), 0).unwrap();
    assert_eq!(*a, direct);
    // Prefetching a layer renders each missing view once, in one batch.
    let layer = &Lattice::new(&w, 1).reachable()[3];
    cache.prefetch(1, layer).unwrap();
    let n = cache.len();
    cache.prefetch(1, layer).unwrap();
    assert_eq!(cache.len(), n);
    for &st in layer {
        assert_eq!(
            *cache.get(1, st).unwrap(),
            engine.query(&w.drones()[1].camera, &Lattice::new(&w, 1).pose(st), 3).unwrap()
        );
    }
}
