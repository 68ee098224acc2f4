//! The offline phase's benchmarks, which check what they time (as `pathfinding`'s `movingai`
//! bench does): every path starts at its start and ends at its goal, A* lengths equal the
//! benchmark's `optimal_length`.
//!
//! - `paper-12/*`: the paper's 12 robots (target: offline phase under 2 ms);
//! - `berlin-1000/*`: the first 1,000 agents of `Berlin_1_256-random-1.scen` (target: under 2 s,
//!   peak memory under 1 GiB).
//!
//! The MovingAI files are read from `$CATSWARM_DATA` (default: `../../../shared/data/mapf`
//! relative to this crate); the map benches are skipped, with a note, when it is missing.

mod common;

use std::hint::black_box;

use catswarm_core::offline::{self, astar};
use catswarm_core::scenario::{Format, Scenario, Source};
use catswarm_core::Workspace;
use criterion::{criterion_group, criterion_main, Criterion};

fn map_scenario(map: &str, scen: &str, count: usize) -> Option<Scenario> {
    let dir = common::data_dir();
    if !dir.join(map).is_file() || !dir.join(scen).is_file() {
        eprintln!(
            "note: skipping the {map} benches: {} has no {map} / {scen} (set CATSWARM_DATA to the MovingAI folder)",
            dir.display()
        );
        return None;
    }
    let text = format!(
        "[workspace]\nmap = \"{map}\"\n[robots_from_scen]\nfile = \"{scen}\"\ncount = {count}\n"
    );
    let src = Source {
        path: "bench.toml",
        stem: "bench",
        text: &text,
        format: Format::Toml,
    };
    let sc = Scenario::load(src, &mut |name: &str| {
        let p = dir.join(name);
        std::fs::read_to_string(&p)
            .map(|t| (p.display().to_string(), t))
            .map_err(|e| e.to_string())
    })
    .expect("the benchmark scenario is valid");
    Some(sc)
}

fn check_paths(sc: &Scenario, paths: &[offline::OfflinePath]) {
    assert_eq!(paths.len(), sc.robots.len());
    for (r, p) in sc.robots.iter().zip(paths) {
        assert_eq!(
            p.points.first(),
            Some(&r.start),
            "{} does not start at its start",
            r.name
        );
        assert_eq!(
            p.points.last(),
            Some(&r.goal),
            "{} does not end at its goal",
            r.name
        );
    }
}

fn paper(c: &mut Criterion) {
    let sc = Scenario::paper();
    let ws = Workspace::new(&sc.world);
    check_paths(
        &sc,
        &offline::plan_all(&ws, &sc.robots, &sc.apf).expect("paper robots plan"),
    );
    let mut g = c.benchmark_group("paper-12");
    g.bench_function("plan_all", |b| {
        b.iter(|| {
            let paths = offline::plan_all(black_box(&ws), &sc.robots, &sc.apf).expect("plans");
            assert!(paths
                .iter()
                .zip(&sc.robots)
                .all(|(p, r)| p.points.last() == Some(&r.goal)));
            paths
        })
    });
    g.bench_function("workspace_and_plan_all", |b| {
        b.iter(|| {
            let ws = Workspace::new(black_box(&sc.world));
            let paths = offline::plan_all(&ws, &sc.robots, &sc.apf).expect("plans");
            assert!(paths
                .iter()
                .zip(&sc.robots)
                .all(|(p, r)| p.points.last() == Some(&r.goal)));
            paths
        })
    });
    g.finish();
}

fn berlin(c: &mut Criterion) {
    let Some(sc) = map_scenario("Berlin_1_256.map", "Berlin_1_256-random-1.scen", 1000) else {
        return;
    };
    let ws = Workspace::new(&sc.world);
    let paths = offline::plan_all(&ws, &sc.robots, &sc.apf).expect("Berlin robots plan");
    check_paths(&sc, &paths);
    let stalled = paths.iter().filter(|p| p.local_minimum).count();
    eprintln!(
        "berlin-1000: {stalled} of {} robots completed by A* after an APF local minimum",
        paths.len()
    );

    let mut g = c.benchmark_group("berlin-1000");
    g.sample_size(10);
    g.bench_function("workspace", |b| {
        b.iter(|| Workspace::new(black_box(&sc.world)))
    });
    g.bench_function("plan_all", |b| {
        b.iter(|| {
            let paths = offline::plan_all(black_box(&ws), &sc.robots, &sc.apf).expect("plans");
            assert!(paths
                .iter()
                .zip(&sc.robots)
                .all(|(p, r)| p.points.last() == Some(&r.goal)));
            paths
        })
    });
    g.bench_function("workspace_and_plan_all", |b| {
        b.iter(|| {
            let ws = Workspace::new(black_box(&sc.world));
            let paths = offline::plan_all(&ws, &sc.robots, &sc.apf).expect("plans");
            assert!(paths
                .iter()
                .zip(&sc.robots)
                .all(|(p, r)| p.points.last() == Some(&r.goal)));
            paths
        })
    });
    g.bench_function("astar_start_to_goal", |b| {
        let mut search = astar::Search::new(ws.len());
        b.iter(|| {
            for r in &sc.robots {
                let (s, t) = (ws.nearest_node(r.start), ws.nearest_node(r.goal));
                let (_, cost) = search.astar(&ws, s, t).expect("scen agents are solvable");
                let want = r.optimal_length.expect("scen robots carry optimal_length");
                assert!(
                    (cost - want).abs() < 1e-6,
                    "{}: A* {cost} vs optimal {want}",
                    r.name
                );
            }
        })
    });
    g.finish();
}

criterion_group!(benches, paper, berlin);
criterion_main!(benches);
