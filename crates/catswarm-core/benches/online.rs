//! The online phase's benchmarks, which check what they time.
//!
//! - `demo/whole-process`: the paper's 12 robots, offline phase, online phase and verification
//!   (target: under 50 ms; every robot on its goal, no violation);
//! - `berlin-1000-blocks-20/online`: the first 1,000 agents of `Berlin_1_256-random-1.scen` and
//!   20 moving blocks placed from the seed on free cells at least 3 cells from every start
//!   (target: under 1 ms per simulated step on average); the per-step figure is printed.
//!
//! The MovingAI files are read from `$CATSWARM_DATA` (default: `../../../shared/data/mapf`
//! relative to this crate); the map bench is skipped, with a note, when it is missing.

use std::hint::black_box;
use std::path::PathBuf;

use catswarm_core::mapf::{parse_scen, GridMap};
use catswarm_core::scenario::{Format, Scenario, Source};
use catswarm_core::verify::{verify, Trajectories};
use catswarm_core::{offline, sim, Workspace};
use criterion::{criterion_group, criterion_main, Criterion};
use rand::{Rng, SeedableRng};

fn data_dir() -> PathBuf {
    match std::env::var_os("CATSWARM_DATA") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/mapf"),
    }
}

fn whole_process(sc: &Scenario) -> (usize, usize, usize) {
    let ws = Workspace::new(&sc.world);
    let paths = offline::plan_all(&ws, &sc.robots, &sc.apf).expect("plannable");
    let run = sim::simulate(sc, &ws, &paths);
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

/// Berlin with 1,000 agents and `blocks` moving blocks placed from `seed`.
fn berlin(blocks: usize, seed: u64) -> Option<Scenario> {
    let dir = data_dir();
    let (map, scen) = ("Berlin_1_256.map", "Berlin_1_256-random-1.scen");
    let (Ok(mtext), Ok(stext)) = (
        std::fs::read_to_string(dir.join(map)),
        std::fs::read_to_string(dir.join(scen)),
    ) else {
        eprintln!(
            "note: skipping the Berlin bench: {} has no {map} / {scen} (set CATSWARM_DATA)",
            dir.display()
        );
        return None;
    };
    let grid = GridMap::parse(&mtext).expect("a valid map");
    let starts: Vec<(usize, usize)> = parse_scen(&stext)
        .expect("a valid scen")
        .iter()
        .take(1000)
        .map(|e| e.start)
        .collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut text = format!("seed = {seed}\n[workspace]\nmap = \"{map}\"\n[robots_from_scen]\nfile = \"{scen}\"\ncount = 1000\n[sim]\nmax_steps = 3000\n");
    let mut placed: Vec<(i64, i64)> = Vec::new();
    let dirs = [
        (1, 0),
        (1, 1),
        (0, 1),
        (-1, 1),
        (-1, 0),
        (-1, -1),
        (0, -1),
        (1, -1),
    ];
    while placed.len() < blocks {
        let (x, y) = (
            rng.gen_range(0..grid.width() as i64),
            rng.gen_range(0..grid.height() as i64),
        );
        let far =
            |a: (i64, i64), b: (i64, i64), d: i64| (a.0 - b.0).abs().max((a.1 - b.1).abs()) >= d;
        if grid.is_blocked(x, y)
            || !starts
                .iter()
                .all(|&(sx, sy)| far((x, y), (sx as i64, sy as i64), 3))
            || !placed.iter().all(|&p| far((x, y), p, 2))
        {
            continue;
        }
        let (vx, vy) = dirs[rng.gen_range(0..8)];
        placed.push((x, y));
        text += &format!("[[moving_obstacles]]\nname = \"M{}\"\ncenter = [{x}.0, {y}.0]\nvelocity = [{vx}.0, {vy}.0]\n", placed.len());
    }
    let src = Source {
        path: "bench.toml",
        stem: "bench",
        text: &text,
        format: Format::Toml,
    };
    Some(
        Scenario::load(src, &mut |name: &str| {
            let p = dir.join(name);
            std::fs::read_to_string(&p)
                .map(|t| (p.display().to_string(), t))
                .map_err(|e| e.to_string())
        })
        .expect("the benchmark scenario is valid"),
    )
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
    let run = sim::simulate(&sc, &ws, &paths);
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
        b.iter(|| black_box(sim::simulate(&sc, &ws, &paths).steps))
    });
    group.finish();
}

criterion_group!(benches, bench_demo, bench_berlin);
criterion_main!(benches);
