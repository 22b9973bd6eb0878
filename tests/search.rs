//! The view search at its default settings against value iteration:
//! sequential planning of every drone, the same world, the same objective.

mod common;

use vp4d::coverage::Backend;
use vp4d::plan::SearchParams;
use vp4d::plan::{Plan, PlannerKind};

fn load(name: &str) -> vp4d::Scenario {
    let path = if name.ends_with("seq.yaml") {
        common::corpus_dir().join(name)
    } else {
        std::path::PathBuf::from(format!("{}/examples/scenarios/{name}", env!("CARGO_MANIFEST_DIR")))
    };
    vp4d::Scenario::load(path).unwrap()
}

fn plan(s: &vp4d::Scenario, kind: PlannerKind, search: SearchParams, scale: Option<f64>) -> Plan {
    let mut settings = vp4d::setup::plan_settings_with(s, kind);
    settings.search = search;
    settings.coverage.backend = Backend::Cpu;
    if scale.is_some() {
        settings.coverage.render_scale = scale;
    }
    vp4d::plan::run(&s.world, &settings, &mut |_| true).unwrap().unwrap()
}

#[test]
fn the_default_view_search_keeps_most_of_value_iterations_reward_with_few_views() {
    if !common::have_corpus() {
        return;
    }
    for name in
        ["split/seq.yaml", "corridor/seq.yaml", "forest/seq.yaml", "bottleneck.yaml", "forest.yaml", "tiny.json"]
    {
        let s = load(name);
        let vi = plan(&s, PlannerKind::Sequential, SearchParams::default(), Some(0.05));
        let vs = plan(&s, PlannerKind::ViewSearch, SearchParams::default(), Some(0.05));
        let (r_vi, r_vs) = (vi.evaluation.mean_view_reward, vs.evaluation.mean_view_reward);
        eprintln!(
            "{name}: value iteration {r_vi:.1} ({} views), view search {r_vs:.1} ({} views)",
            vi.views_rendered, vs.views_rendered
        );
        assert!(r_vi > 0.0, "{name}: the drones see the actors");
        assert!(r_vs >= 0.8 * r_vi, "{name}: view search {r_vs:.1} < 80 % of value iteration's {r_vi:.1}");
        assert!(
            10 * vs.views_rendered <= vi.views_rendered,
            "{name}: view search rendered {} views, value iteration {}",
            vs.views_rendered,
            vi.views_rendered
        );
        assert_eq!(vs.evaluation.conflict_events, 0, "{name}: inter-robot constraints hold");
        assert_eq!(vs.states.as_ref().map(|p| p.len()), Some(s.world.drones().len()));
    }
}

#[test]
fn the_plan_does_not_depend_on_the_thread_count() {
    if !common::have_corpus() {
        return;
    }
    // Speculative rendering uses the pool's threads; what the search decides
    // must not change with them.
    let s = load("merge/seq.yaml");
    let on = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| plan(&s, PlannerKind::ViewSearch, SearchParams::default(), Some(0.05)).states)
    };
    let one = on(1);
    assert_eq!(one, on(4));
    assert_eq!(one, on(2));
}

#[test]
fn the_thesis_search_is_greedy_whatever_the_discount() {
    if !common::have_corpus() {
        return;
    }
    // Rewards are non-negative, so the best child of the state just popped
    // tops the heap: the discount never changes what is popped.
    let s = load("split/seq.yaml");
    let at = |discount| {
        let p = plan(&s, PlannerKind::ViewSearch, SearchParams { discount, ..SearchParams::THESIS }, Some(0.05));
        (p.states, p.views_rendered)
    };
    let (a, b, c) = (at(0.9), at(0.5), at(1.0));
    assert_eq!(a, b);
    assert_eq!(a, c);
}

/// The table of issue 12: per scenario, value iteration, the thesis's search
/// (as it was the default before) and the default search: mean view reward,
/// best wall time of `VP4D_RUNS` (3) runs, views rendered. At the
/// scenarios' own render scales (full resolution on native worlds: several
/// minutes in all). `cargo test --release --test search -- --ignored
/// --nocapture table`; `VP4D_SCENARIOS=split/seq.yaml,tiny.json` picks;
/// `VP4D_COORDINATED=1` compares the coordinated planners instead
/// (`coordinated` against `coordinated-search`).
#[test]
#[ignore]
fn table() {
    if !common::have_corpus() {
        return;
    }
    let all = "split/seq.yaml,large/seq.yaml,merge/seq.yaml,corridor/seq.yaml,forest/seq.yaml,bottleneck.yaml,\
               corridor-8.yaml,corridor.yaml,forest.yaml,large.yaml,merge.yaml,split.yaml,tiny.json,tiny.toml";
    let names = std::env::var("VP4D_SCENARIOS").unwrap_or(all.into());
    let runs: usize = std::env::var("VP4D_RUNS").ok().and_then(|r| r.parse().ok()).unwrap_or(3);
    let (exact, searching) = if std::env::var_os("VP4D_COORDINATED").is_some() {
        (PlannerKind::Coordinated, PlannerKind::CoordinatedSearch)
    } else {
        (PlannerKind::Sequential, PlannerKind::ViewSearch)
    };
    println!(
        "| scenario | VI reward | VI s | VI views | thesis reward | % | s | x | views | search reward | % | s | x | views |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for name in names.split(',') {
        let s = load(name);
        let mut row = Vec::new();
        for (kind, search) in
            [(exact, SearchParams::default()), (searching, SearchParams::THESIS), (searching, SearchParams::default())]
        {
            let mut best = f64::INFINITY;
            let mut last = None;
            for _ in 0..runs.max(1) {
                let p = plan(&s, kind, search, None);
                best = best.min(p.wall_seconds);
                last = Some(p);
            }
            let p = last.unwrap();
            row.push((p.evaluation.mean_view_reward, best, p.views_rendered));
        }
        let vi = row[0];
        let mut line = format!("| {name} | {:.1} | {:.3} | {} |", vi.0, vi.1, vi.2);
        for r in &row[1..] {
            line += &format!(" {:.1} | {:.1} | {:.3} | {:.1} | {} |", r.0, 100.0 * r.0 / vi.0, r.1, vi.1 / r.1, r.2);
        }
        println!("{line}");
    }
}

#[test]
fn past_its_deadline_the_search_answers_on_its_estimates_without_rendering() {
    // A deadline already passed: every drone's search completes at once on
    // the heuristic's estimates, so the run renders only its plan's own
    // views (one a drone and step, which the ledger of the drones after it
    // needs); the plan is still a feasible one over the whole horizon, on
    // the dynamic lattice within the limits. A far deadline changes nothing.
    let s = load("split.yaml");
    let at = |deadline| SearchParams { deadline, ..SearchParams::default() };
    let now = plan(&s, PlannerKind::ViewSearch, at(Some(std::time::Instant::now())), Some(0.1));
    let free = plan(&s, PlannerKind::ViewSearch, SearchParams::default(), Some(0.1));
    let far = plan(
        &s,
        PlannerKind::ViewSearch,
        at(Some(std::time::Instant::now() + std::time::Duration::from_secs(3600))),
        Some(0.1),
    );
    assert_eq!(far.trajectories, free.trajectories);
    assert_eq!(now.evaluation.collisions, 0);
    let (w, h) = (&s.world, s.world.time().horizon);
    let states = now.states.as_ref().expect("sequential planners keep their states");
    for (d, path) in states.iter().enumerate() {
        assert_eq!(path.len(), h);
        let lattice = vp4d::plan::Lattice::new(w, d);
        let space = vp4d::plan::FreeSpace::new(w, d);
        assert_eq!(path[0], lattice.start());
        for p in path.windows(2) {
            assert!(lattice.actions_at(p[0]).iter().any(|&a| lattice.apply(p[0], a) == Some(p[1])), "{p:?}");
            assert!(space.allows(p[1]));
            assert!(lattice.segment(p[0], p[1]).within(&w.drones()[d].limits));
        }
    }
    let own = (w.drones().len() * h) as u64;
    assert!(now.views_rendered <= own, "past the deadline {} views for {own} states", now.views_rendered);
    assert!(free.views_rendered > own, "without one the search renders more: {}", free.views_rendered);
    // It still plans something worth having: the estimates steer it.
    assert!(now.evaluation.mean_view_reward > 0.8 * free.evaluation.mean_view_reward);
}
