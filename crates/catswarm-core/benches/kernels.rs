//! Kernel benchmarks on Berlin_1_256 (256 x 256) with the first 1,000 agents of
//! `Berlin_1_256-random-1.scen`, each checking what it times:
//!
//! - `apf_potential_grid`: eq. 4 at every node for one goal (finite exactly on the free nodes);
//! - `astar_longest` / `astar_longest_4`: A* for the agent with the longest optimal path, 8- and
//!   4-connected (8: the length equals the benchmark's `optimal_length`; 4: it equals the BFS
//!   step count);
//! - `goal_field` / `goal_field_whole`: the distance-to-goal field of the online phase
//!   (`navigate::GoalField::new`, a lazy Dijkstra from the goal) asked for the start's length,
//!   which equals the A* length (to f32 precision), and settled over the whole map;
//! - `sim_step_1000`: one simulation step (`simulate` with `max_steps = 1`) of 1,000 robots and
//!   10 moving blocks, offline paths planned beforehand; nothing is subtracted (the step includes
//!   the set-up `simulate` does and the goal fields the step's seek moves compute);
//! - `verify_1000`: the verifier on a 200-step run of the 1,000 robots (no violation).
//!
//! The MovingAI files are read from `$CATSWARM_DATA` (default: the shared folder beside the
//! repository, `../../../shared/data/mapf` from this crate); every bench is skipped, with a note,
//! when they are missing. Run: `cargo bench -p catswarm-core --bench kernels`.

mod common;

use std::hint::black_box;

use catswarm_core::bench::{Bfs, Instance};
use catswarm_core::offline::plan_all;
use catswarm_core::offline::{apf, astar};
use catswarm_core::online::navigate::GoalField;
use catswarm_core::online::simulate;
use catswarm_core::verify::verify;
use catswarm_core::{report, Scenario, Workspace};
use criterion::{criterion_group, criterion_main, Criterion};

const MAP: &str = "Berlin_1_256";

/// The Berlin instance with `robots` agents, `blocks` blocks, `moves` and `max_steps`, built as
/// `catswarm bench` builds it; `None` (with a note) when the files are missing.
fn berlin(robots: usize, blocks: usize, moves: u8, max_steps: Option<u32>) -> Option<Scenario> {
    let inst = Instance {
        map: MAP.into(),
        scen_kind: "random".into(),
        scen: 1,
        robots,
        blocks,
        seed: 1,
        moves,
        method: catswarm_core::scenario::Method::Catswarm,
        separation: Default::default(),
        max_steps,
    };
    common::instance_scenario(&inst, "the kernel benches")
}

fn kernels(c: &mut Criterion) {
    let Some(sc) = berlin(1000, 0, 8, None) else {
        return;
    };
    let ws = Workspace::for_scenario(&sc);
    let ws4 = Workspace::with_moves(&sc.world, 4);
    let longest = sc
        .robots
        .iter()
        .max_by(|a, b| {
            a.optimal_length
                .unwrap()
                .total_cmp(&b.optimal_length.unwrap())
        })
        .expect("robots");
    let (s, t) = (
        ws.nearest_node(longest.start),
        ws.nearest_node(longest.goal),
    );
    let want = longest
        .optimal_length
        .expect("scen robots carry optimal_length");
    let free = ws.free.data.iter().filter(|f| **f).count();

    let mut g = c.benchmark_group("kernels-berlin");
    g.sample_size(10);

    g.bench_function("apf_potential_grid", |b| {
        b.iter(|| {
            let grid = apf::potential_grid(black_box(&ws), longest.goal, &sc.apf);
            assert_eq!(grid.data.iter().filter(|v| v.is_finite()).count(), free);
            grid
        })
    });

    g.bench_function("astar_longest", |b| {
        let mut search = astar::Search::new(ws.len());
        b.iter(|| {
            let (path, cost) = search.astar(black_box(&ws), s, t).expect("solvable");
            assert!((cost - want).abs() < 1e-6, "A* {cost} vs optimal {want}");
            path.len()
        })
    });

    let steps4 = Bfs::default().steps(&ws4, s, t).expect("solvable") as usize;
    g.bench_function("astar_longest_4", |b| {
        let mut search = astar::Search::new(ws4.len());
        b.iter(|| {
            let (path, cost) = search.astar(black_box(&ws4), s, t).expect("solvable");
            assert_eq!(path.len() - 1, steps4);
            assert_eq!(cost, steps4 as f64);
            path.len()
        })
    });

    // The online phase's fields are lazy (a Dijkstra from the goal, resumed as queries need):
    // `goal_field` answers the start's length, `goal_field_whole` settles every node.
    let probe = GoalField::new(&ws, longest.goal).expect("the goal is free");
    probe.value_at(&ws, longest.start);
    eprintln!(
        "goal_field: the start's length settles {} of {free} free nodes",
        probe.settled()
    );
    g.bench_function("goal_field", |b| {
        b.iter(|| {
            let f = GoalField::new(black_box(&ws), longest.goal).expect("the goal is free");
            let v = f.value_at(&ws, longest.start);
            assert!(
                (v - want).abs() < 1e-3 * want,
                "field {v} vs optimal {want}"
            );
            f
        })
    });
    let free_nodes: Vec<usize> = (0..ws.len()).filter(|&n| ws.free.data[n]).collect();
    g.bench_function("goal_field_whole", |b| {
        b.iter(|| {
            let f = GoalField::new(black_box(&ws), longest.goal).expect("the goal is free");
            let reached = free_nodes
                .iter()
                .filter(|&&n| f.dist(&ws, n).is_finite())
                .count();
            assert_eq!(f.settled(), reached);
            let v = f.value_at(&ws, longest.start);
            assert!(
                (v - want).abs() < 1e-3 * want,
                "field {v} vs optimal {want}"
            );
            f
        })
    });

    // One step of 1,000 robots among 10 moving blocks.
    let step = berlin(1000, 10, 8, Some(1)).expect("files were there a moment ago");
    let paths = plan_all(&ws, &step.robots, &step.apf).expect("Berlin robots plan");
    g.bench_function("sim_step_1000", |b| {
        b.iter(|| {
            let run = simulate(black_box(&step), &ws, &paths);
            assert_eq!(run.steps, 1);
            assert_eq!(run.robots.len(), 1000);
            run
        })
    });
    let one = simulate(&step, &ws, &paths);
    // Each robot that seeks builds its goal field on first use (a Dijkstra over the map): that
    // is most of a first step's cost.
    eprintln!(
        "sim_step_1000: {} of 1000 robots in seek mode at step 1",
        one.robots
            .iter()
            .filter(|t| t.modes.get(1) == Some(&catswarm_core::run::Mode::Seek))
            .count()
    );
    let v = verify(&step, &report::trajectories(&step, &one));
    assert!(
        v.violations.is_empty(),
        "{:?}",
        &v.violations[..v.violations.len().min(5)]
    );

    // The verifier on a 200-step run of the 1,000 robots.
    let long = berlin(1000, 0, 8, Some(200)).expect("files were there a moment ago");
    let run = simulate(&long, &ws, &paths);
    let traj = report::trajectories(&long, &run);
    eprintln!(
        "verify_1000: a run of {} steps, {} of 1000 robots arrived",
        run.steps,
        run.robots
            .iter()
            .zip(&long.robots)
            .filter(|(t, r)| t.arrival_step(r.goal).is_some())
            .count()
    );
    g.bench_function("verify_1000", |b| {
        b.iter(|| {
            let v = verify(black_box(&long), &traj);
            assert!(
                v.violations.is_empty(),
                "{:?}",
                &v.violations[..v.violations.len().min(5)]
            );
            assert_eq!(v.steps, run.steps);
            v.steps
        })
    });
    g.finish();
}

criterion_group!(benches, kernels);
criterion_main!(benches);
