//! The online phase's benchmarks, which check what they time.
//!
//! - `demo/whole-process`: the paper's 12 robots, offline phase, online phase and verification
//!   (target: under 50 ms; every robot on its goal, no violation);
//! - `berlin-1000-blocks-20/online`: the first 1,000 agents of `Berlin_1_256-random-1.scen` and
//!   20 moving blocks placed as `catswarm bench` places them (target: under 1 ms per simulated
//!   step on average); the per-step figure is printed.
//! - `ring-1000/online` and `ring-1000/trajectories-csv`: the ring of 1,000 (`@ring`, RVO2's
//!   Circle example resized; issue 14's target: a step no dearer than RVO2's), every robot home
//!   at step 683; and writing its trajectories.csv (1.4 million coordinates).
//!
//! The MovingAI files are read from `$CATSWARM_DATA` (default: `../../../shared/data/mapf`
//! relative to this crate); the map bench is skipped, with a note, when it is missing.

mod common;

use std::hint::black_box;

use catswarm_core::bench::Instance;
use catswarm_core::scenario::Scenario;
use catswarm_core::verify::{verify, Trajectories};
use catswarm_core::{offline, online, Workspace};
use criterion::{criterion_group, criterion_main, Criterion};

fn whole_process(sc: &Scenario) -> (usize, usize, usize) {
    let ws = Workspace::new(&sc.world);
    let paths = offline::plan_all(&ws, &sc.robots, &sc.apf).expect("plannable");
    let run = online::simulate(sc, &ws, &paths);
    let t = Trajectories {
        robots: run.robots.iter().map(|r| r.positions.clone()).collect(),
        blocks: run.blocks.clone(),
    };
    let v = verify(sc, &t);
    (
        v.reached.iter().filter(|r| **r).count(),
        v.violations.len(),
        run.steps,
    )
}

/// Berlin with 1,000 agents and `blocks` moving blocks, built as `catswarm bench` builds an
/// instance (blocks placed from the seed); `None` (with a note) when the files are missing.
fn berlin(blocks: usize, seed: u64) -> Option<Scenario> {
    let inst = Instance {
        map: "Berlin_1_256".into(),
        scen_kind: "random".into(),
        scen: 1,
        robots: 1000,
        blocks,
        seed,
        moves: 8,
        method: catswarm_core::scenario::Method::Catswarm,
        separation: Default::default(),
        max_steps: Some(3000),
    };
    common::instance_scenario(&inst, "the Berlin bench")
}

fn bench_demo(c: &mut Criterion) {
    let sc = Scenario::paper();
    let (reached, violations, _) = whole_process(&sc);
    assert_eq!(
        (reached, violations),
        (12, 0),
        "the demo must reach every goal without violation"
    );
    c.bench_function("demo/whole-process", |b| {
        b.iter(|| black_box(whole_process(black_box(&sc))))
    });
}

fn bench_berlin(c: &mut Criterion) {
    let Some(sc) = berlin(20, 1) else { return };
    let ws = Workspace::new(&sc.world);
    let paths = offline::plan_all(&ws, &sc.robots, &sc.apf).expect("plannable");
    let t0 = std::time::Instant::now();
    let run = online::simulate(&sc, &ws, &paths);
    let secs = t0.elapsed().as_secs_f64();
    let goals = sc
        .robots
        .iter()
        .zip(&run.robots)
        .filter(|(r, t)| {
            t.positions
                .last()
                .is_some_and(|p| p.distance(r.goal) <= 1e-6)
        })
        .count();
    eprintln!(
        "berlin-1000-blocks-20: {} steps, {goals}/1000 on their goals, {:.3} ms per step (one run)",
        run.steps,
        secs * 1e3 / run.steps as f64
    );
    // A regression guard, not the goal: docs/benchmarks.md says what it reaches.
    assert!(
        goals >= 950,
        "the online phase should bring nearly every robot home (got {goals})"
    );
    let mut group = c.benchmark_group("berlin-1000-blocks-20");
    group.sample_size(10);
    group.bench_function("online", |b| {
        b.iter(|| black_box(online::simulate(&sc, &ws, &paths).steps))
    });
    group.finish();
}

/// The ring of `n` robots as `catswarm bench` builds `@ring` (no files needed).
fn ring(n: usize) -> Scenario {
    let inst = Instance {
        map: catswarm_core::bench::RING.into(),
        scen_kind: "random".into(),
        scen: 1,
        robots: n,
        blocks: 0,
        seed: 1,
        moves: 8,
        method: catswarm_core::scenario::Method::Catswarm,
        separation: catswarm_core::bench::Separation::new(1.0).expect("a valid separation"),
        max_steps: None,
    };
    catswarm_core::bench::continuous_scenario(&inst).expect("the ring is valid")
}

fn bench_ring(c: &mut Criterion) {
    let sc = ring(1000);
    let ws = Workspace::new(&sc.world);
    let paths = offline::plan_all(&ws, &sc.robots, &sc.apf).expect("plannable");
    let t0 = std::time::Instant::now();
    let run = online::simulate(&sc, &ws, &paths);
    let secs = t0.elapsed().as_secs_f64();
    let home = sc
        .robots
        .iter()
        .zip(&run.robots)
        .filter(|(r, t)| t.positions.last().is_some_and(|p| *p == r.goal))
        .count();
    eprintln!(
        "ring-1000: {} steps, {home}/1000 home, {:.3} ms per step (one run)",
        run.steps,
        secs * 1e3 / run.steps as f64
    );
    // What docs/benchmarks.md reports for the ring of 1,000 (issue 14): all home at step 683.
    assert_eq!((home, run.steps), (1000, 683), "the ring of 1,000 changed");
    let mut group = c.benchmark_group("ring-1000");
    group.sample_size(10);
    group.bench_function("online", |b| {
        b.iter(|| black_box(online::simulate(&sc, &ws, &paths).steps))
    });
    group.bench_function("trajectories-csv", |b| {
        b.iter(|| black_box(catswarm_core::report::trajectories_csv(&sc, &run).len()))
    });
    group.finish();
}

criterion_group!(benches, bench_demo, bench_berlin, bench_ring);
criterion_main!(benches);
