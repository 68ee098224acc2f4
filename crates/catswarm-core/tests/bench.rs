//! The bench runner: instances as scenarios, blocks from the seed, the move rule `moves = 4`
//! end to end, the lower bound against an independent BFS, the deadline, and results that do not
//! depend on the threads.

use std::time::{Duration, Instant};

use catswarm_core::bench::{
    self, build_scenario, lower_bound, place_blocks, run_instance, run_suite, Files, Instance, Row,
    Status, Suite, BLOCK_START_DISTANCE,
};
use catswarm_core::offline::plan_all;
use catswarm_core::online::navigate::GoalField;
use catswarm_core::online::{doomed_at_start, never_all_home, simulate, simulate_until};
use catswarm_core::{Point, Scenario, Workspace};

fn data(name: &str) -> String {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn instance(map: &str, robots: usize, blocks: usize, moves: u8, seed: u64) -> Instance {
    Instance {
        map: map.into(),
        scen_kind: "random".into(),
        scen: 1,
        robots,
        blocks,
        seed,
        moves,
        method: catswarm_core::scenario::Method::Catswarm,
        separation: Default::default(),
        max_steps: None,
    }
}

fn scenario(inst: &Instance) -> Scenario {
    let (m, s) = (data(&inst.map_file()), data(&inst.scen_file()));
    let files = Files {
        map_path: "map",
        map_text: &m,
        scen_path: "scen",
        scen_text: &s,
    };
    build_scenario(inst, files).unwrap_or_else(|e| panic!("{e}"))
}

/// Rows with the measured columns (seconds, memory) cleared.
fn measured_out(rows: &[Row]) -> Vec<Row> {
    rows.iter()
        .map(|r| Row {
            offline_seconds: 0.0,
            online_seconds: 0.0,
            peak_rss_mb: None,
            first_seconds: None,
            ..r.clone()
        })
        .collect()
}

#[test]
fn blocks_are_placed_from_the_seed_away_from_every_start() {
    let inst = instance("random-32-32-10", 100, 10, 8, 3);
    let sc = scenario(&inst);
    assert_eq!(sc.moving.len(), 10);
    assert_eq!(sc.moving, scenario(&inst).moving, "same seed, same blocks");
    let other = scenario(&instance("random-32-32-10", 100, 10, 8, 4));
    assert_ne!(sc.moving, other.moving, "another seed, other blocks");
    let map = sc.map().unwrap();
    for (k, b) in sc.moving.iter().enumerate() {
        assert_eq!(b.size, Point::new(1.0, 1.0));
        assert_eq!(b.center, b.center.round(), "{} is on a cell", b.name);
        assert!(!map.is_blocked(b.center.x as i64, b.center.y as i64));
        let v = b.velocity;
        assert!(v.x.abs() <= 1.0 && v.y.abs() <= 1.0 && v != Point::ZERO);
        assert_eq!(v, v.round());
        for r in &sc.robots {
            let d = (b.center - r.start).abs();
            assert!(
                d.x.max(d.y) >= BLOCK_START_DISTANCE as f64,
                "{} is {d:?} from {}'s start",
                b.name,
                r.name
            );
        }
        for c in &sc.moving[..k] {
            assert_ne!(b.center, c.center, "{} and {} overlap", b.name, c.name);
        }
    }
    // The placement alone is a pure function of its inputs.
    let starts: Vec<Point> = sc.robots.iter().map(|r| r.start).collect();
    let a = place_blocks(map, &starts, 10, 3).unwrap();
    assert_eq!(a, sc.moving);
}

#[test]
fn a_placement_no_plan_could_finish_is_drawn_again() {
    // room-32-32-4 × 100 with 10 blocks, scen 1: the first draw leaves, at every one of the
    // 2,000 steps, some goal under a block (no stay on it nor a move onto it clear), so no
    // planner could finish it: the bench draws again from the same stream and keeps the first
    // placement without that proof.
    let mut inst = instance("room-32-32-4", 100, 10, 8, 1);
    inst.separation = bench::Separation::new(0.7).unwrap();
    let sc = scenario(&inst);
    let ws = Workspace::for_scenario(&sc);
    let starts: Vec<Point> = sc.robots.iter().map(|r| r.start).collect();
    let first = place_blocks(sc.map().unwrap(), &starts, 10, 1).unwrap();
    let mut drawn = sc.clone();
    drawn.moving = first;
    let proof = never_all_home(&drawn, &ws, 2000).expect("the first draw is impossible");
    assert_eq!(proof.steps, 2000);
    assert!(proof.covered.iter().any(|&c| c > 0));
    assert_ne!(sc.moving, drawn.moving, "drawn again");
    assert_eq!(
        never_all_home(&sc, &ws, 2000),
        None,
        "the draw kept is not proven impossible"
    );
    // A placement without the proof is the first draw, as before.
    let ok = scenario(&instance("random-32-32-10", 100, 10, 8, 3));
    let starts: Vec<Point> = ok.robots.iter().map(|r| r.start).collect();
    assert_eq!(
        ok.moving,
        place_blocks(ok.map().unwrap(), &starts, 10, 3).unwrap()
    );
}

#[test]
fn a_placement_that_dooms_a_robot_from_its_start_is_drawn_again() {
    // maze-32-32-2 × 50 with 10 blocks, scen 1: under the first draw some robot has no path
    // from its start that keeps clear of the blocks, alone on the grid (session 8 proved such
    // hits unavoidable after the run). The bench draws again and keeps a placement with no
    // robot doomed that can still be finished.
    let inst = instance("maze-32-32-2", 50, 10, 8, 1);
    let sc = scenario(&inst);
    let ws = Workspace::for_scenario(&sc);
    let starts: Vec<Point> = sc.robots.iter().map(|r| r.start).collect();
    let mut first = sc.clone();
    first.moving = place_blocks(sc.map().unwrap(), &starts, 10, 1).unwrap();
    let steps = bench::farthest_goal(&ws, &sc.robots);
    let doomed = doomed_at_start(&first, &ws, steps);
    assert!(!doomed.is_empty(), "the first draw dooms a robot");
    // The doom is real: run the first draw, and each doomed robot is hit whatever the planner
    // did, by the step the farthest robot could be home (the run cannot end sooner).
    first.sim.max_steps = steps.min(63) as u32;
    let run = simulate(
        &first,
        &ws,
        &plan_all(&ws, &first.robots, &first.apf).unwrap(),
    );
    let verdict =
        catswarm_core::verify::verify(&first, &catswarm_core::report::trajectories(&first, &run));
    for &i in &doomed {
        let name = &first.robots[i].name;
        assert!(
            verdict
                .violations
                .iter()
                .any(|v| v.kind.as_str() == "robot-moving-obstacle"
                    && v.agents.first() == Some(name)),
            "{name} doomed but not hit"
        );
    }
    assert_ne!(sc.moving, first.moving, "drawn again");
    assert_eq!(doomed_at_start(&sc, &ws, steps), Vec::<usize>::new());
    assert_eq!(never_all_home(&sc, &ws, 2000), None);
}

#[test]
fn an_instance_no_draw_can_make_finishable_is_run_and_marked_impossible() {
    // room-32-32-4 × 100 with 40 blocks, 60 steps: none of the draws leaves every goal free at
    // once in time. The row says so (`impossible`), and results.csv writes it.
    let mut inst = instance("room-32-32-4", 100, 40, 8, 1);
    inst.max_steps = Some(60);
    let sc = scenario(&inst);
    let ws = Workspace::for_scenario(&sc);
    assert!(never_all_home(&sc, &ws, 60).is_some());
    let row = run_instance(&inst, &sc, Some(Duration::from_millis(50)));
    assert_ne!(row.status, Status::Solved);
    assert!(row.impossible);
    let csv = bench::results_csv(&[row]);
    let line = csv.lines().nth(1).unwrap();
    assert!(line.ends_with(",true"), "{line}");
    // The run alone says why each robot left short is: no plan could have them all home.
    let run = simulate(&sc, &ws, &plan_all(&ws, &sc.robots, &sc.apf).unwrap());
    let why: Vec<&String> = run.why.iter().flatten().collect();
    assert!(!why.is_empty());
    for w in why {
        assert!(
            w.contains("no plan on the grid has every robot home by step 60"),
            "{w}"
        );
    }
}

#[test]
fn too_many_blocks_is_an_input_error() {
    let inst = instance("empty-8-8", 4, 60, 8, 1);
    let (m, s) = (data(&inst.map_file()), data(&inst.scen_file()));
    let files = Files {
        map_path: "map",
        map_text: &m,
        scen_path: "scen",
        scen_text: &s,
    };
    let e = build_scenario(&inst, files).unwrap_err();
    assert!(e.problem.contains("60 moving blocks"), "{e}");
}

/// Every consecutive pair of points is the same point or one cell apart along one axis.
fn axis_unit_moves(points: &[Point]) -> Result<(), String> {
    for (k, w) in points.windows(2).enumerate() {
        let d = (w[1] - w[0]).abs();
        let ok = d == Point::ZERO || d == Point::new(1.0, 0.0) || d == Point::new(0.0, 1.0);
        if !ok {
            return Err(format!("move {k}: {:?} -> {:?}", w[0], w[1]));
        }
    }
    Ok(())
}

#[test]
fn moves_4_plans_and_runs_only_axis_aligned_unit_moves() {
    for (map, robots, blocks) in [
        ("random-32-32-10", 60, 0),
        ("random-32-32-10", 60, 10),
        ("room-32-32-4", 40, 5),
    ] {
        let sc = scenario(&instance(map, robots, blocks, 4, 1));
        assert_eq!(sc.sim.moves, 4);
        let ws = Workspace::for_scenario(&sc);
        assert_eq!(ws.moves(), 4);
        let paths = plan_all(&ws, &sc.robots, &sc.apf).unwrap();
        for (r, p) in sc.robots.iter().zip(&paths) {
            axis_unit_moves(&p.points).unwrap_or_else(|e| panic!("{map} {} offline: {e}", r.name));
            assert!(!p.local_minimum);
        }
        let run = simulate(&sc, &ws, &paths);
        assert!(run.steps > 0);
        let mut moved = 0;
        for (r, t) in sc.robots.iter().zip(&run.robots) {
            axis_unit_moves(&t.positions)
                .unwrap_or_else(|e| panic!("{map} b{blocks} {} online: {e}", r.name));
            moved += t.positions.windows(2).filter(|w| w[0] != w[1]).count();
        }
        assert!(moved > robots, "{map}: the robots hardly moved");
    }
}

#[test]
fn a_4_connected_workspace_has_only_axis_edges_and_fields() {
    let sc = scenario(&instance("random-32-32-10", 5, 0, 4, 1));
    let ws4 = Workspace::for_scenario(&sc);
    let ws8 = Workspace::new(&sc.world);
    assert_eq!((ws4.moves(), ws8.moves()), (4, 8));
    assert_eq!(ws4.max_step(), 1.0);
    assert!((ws8.max_step() - 2f64.sqrt()).abs() < 1e-12);
    for n in 0..ws4.len() {
        for (m, len) in ws4.neighbors(n) {
            let (a, b) = (ws4.node_point(n), ws4.node_point(m));
            assert_eq!(len, 1.0);
            assert_eq!((a - b).abs().x + (a - b).abs().y, 1.0);
        }
        let axis8 = ws8.neighbors(n).filter(|(_, l)| *l == 1.0).count();
        assert_eq!(ws4.neighbors(n).count(), axis8, "node {n}");
    }
    // The goal field counts axis moves: its route moves along the axes.
    let r = &sc.robots[0];
    let f = GoalField::new(&ws4, r.goal).unwrap();
    let route = f.route(&ws4, r.start).unwrap();
    assert_eq!(route.last(), Some(&r.goal));
    let mut dedup = route.clone();
    dedup.dedup();
    axis_unit_moves(&dedup).unwrap();
    let steps = bench::Bfs::default()
        .steps(&ws4, ws4.nearest_node(r.start), ws4.nearest_node(r.goal))
        .unwrap();
    assert_eq!(f.value_at(&ws4, r.start), steps as f64);
    assert_eq!(dedup.len() - 1, steps as usize);
}

/// The fewest moves between two cells of the map, by `pathfinding`'s BFS over the map's own
/// cells (independent of the workspace): 4 axis moves, or 8 moves with no corner cutting.
fn oracle_steps(map: &catswarm_core::mapf::GridMap, a: Point, b: Point, moves: u8) -> usize {
    let free = |x: i64, y: i64| !map.is_blocked(x, y);
    let start = (a.x as i64, a.y as i64);
    let goal = (b.x as i64, b.y as i64);
    let path = pathfinding::prelude::bfs(
        &start,
        |&(x, y)| {
            let mut out = Vec::new();
            for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                if free(x + dx, y + dy) {
                    out.push((x + dx, y + dy));
                }
            }
            if moves == 8 {
                for (dx, dy) in [(1, 1), (1, -1), (-1, 1), (-1, -1)] {
                    if free(x + dx, y + dy) && free(x + dx, y) && free(x, y + dy) {
                        out.push((x + dx, y + dy));
                    }
                }
            }
            out
        },
        |&p| p == goal,
    )
    .expect("scen agents are solvable");
    path.len() - 1
}

#[test]
fn lower_bound_is_the_sum_of_bfs_steps_under_the_move_rule() {
    for moves in [4u8, 8] {
        let sc = scenario(&instance("random-32-32-10", 50, 0, moves, 1));
        let ws = Workspace::for_scenario(&sc);
        let map = sc.map().unwrap();
        let want: usize = sc
            .robots
            .iter()
            .map(|r| oracle_steps(map, r.start, r.goal, moves))
            .sum();
        assert_eq!(
            lower_bound(&ws, &sc.robots),
            Some(want as u64),
            "moves {moves}"
        );
    }
    // LaCAM3's published lower bound for the first 400 agents of random-32-32-10-random-1.scen
    // (the sum of 4-connected distances) is 8,500.
    let sc = scenario(&instance("random-32-32-10", 400, 0, 4, 1));
    assert_eq!(
        lower_bound(&Workspace::for_scenario(&sc), &sc.robots),
        Some(8500)
    );
    // On an open map the 4-connected bound is the Manhattan distance.
    let sc = scenario(&instance("empty-8-8", 8, 0, 4, 1));
    let ws = Workspace::for_scenario(&sc);
    let manhattan: f64 = sc
        .robots
        .iter()
        .map(|r| (r.start - r.goal).abs().x + (r.start - r.goal).abs().y)
        .sum();
    assert_eq!(lower_bound(&ws, &sc.robots), Some(manhattan as u64));
}

#[test]
fn simulate_until_stops_at_the_deadline_and_agrees_without_one() {
    let sc = scenario(&instance("random-32-32-10", 40, 3, 8, 2));
    let ws = Workspace::for_scenario(&sc);
    let paths = plan_all(&ws, &sc.robots, &sc.apf).unwrap();
    let (run, timed_out) = simulate_until(&sc, &ws, &paths, Some(Instant::now()));
    assert!(timed_out);
    assert_eq!(run.steps, 0);
    assert!(run.robots.iter().all(|t| t.positions.len() == 1));
    // Runs agree but for the measured seek-mode seconds (compared without them: a failure here
    // would print two whole runs).
    let untimed = |r: catswarm_core::run::Run| catswarm_core::run::Run {
        seek_seconds: 0.0,
        ..r
    };
    let (full, timed_out) = simulate_until(&sc, &ws, &paths, None);
    assert!(!timed_out);
    assert!(full.steps > 0);
    let full = untimed(full);
    assert!(
        full == untimed(simulate(&sc, &ws, &paths)),
        "simulate = simulate_until(None)"
    );
    let far = Instant::now() + Duration::from_secs(3600);
    let (late, timed_out) = simulate_until(&sc, &ws, &paths, Some(far));
    assert!(!timed_out);
    assert!(full == untimed(late), "a far deadline changes nothing");
}

#[test]
fn an_instance_over_its_time_limit_is_a_timeout() {
    let inst = instance("random-32-32-10", 60, 0, 8, 1);
    let sc = scenario(&inst);
    let row = run_instance(&inst, &sc, Some(Duration::ZERO));
    assert_eq!(row.status, Status::Timeout);
    assert!(row.lower_bound.is_some());
    assert_eq!(row.soc_ratio(), None);
    let row = run_instance(&inst, &sc, None);
    assert_ne!(row.status, Status::Timeout);
    assert!(row.reached > 0);
}

#[test]
fn suite_results_come_in_suite_order_whatever_the_threads() {
    let suite = Suite::parse(
        "moves = [8, 4]\nblocks = [0, 2]\n[[maps]]\nname = \"empty-8-8\"\nrobots = \"3,6\"\n",
        "tiny",
    )
    .unwrap();
    let cases: Vec<(Instance, Scenario)> = suite
        .instances()
        .into_iter()
        .map(|i| {
            let sc = scenario(&i);
            (i, sc)
        })
        .collect();
    assert_eq!(cases.len(), 8);
    let order: Vec<(usize, usize, u8)> = cases
        .iter()
        .map(|(i, _)| (i.robots, i.blocks, i.moves))
        .collect();
    assert_eq!(
        order,
        [
            (3, 0, 8),
            (3, 0, 4),
            (3, 2, 8),
            (3, 2, 4),
            (6, 0, 8),
            (6, 0, 4),
            (6, 2, 8),
            (6, 2, 4)
        ]
    );
    let limit = Some(Duration::from_secs(30));
    let calls = std::sync::atomic::AtomicUsize::new(0);
    let one = run_suite(&cases, 1, limit, |r| {
        calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        r.peak_rss_mb = Some(1.0);
    });
    assert_eq!(calls.into_inner(), 8);
    assert!(one.iter().all(|r| r.peak_rss_mb == Some(1.0)));
    let two = run_suite(&cases, 2, limit, |_| {});
    assert_eq!(measured_out(&one), measured_out(&two));
    for (r, (i, _)) in one.iter().zip(&cases) {
        assert_eq!(&r.instance, i);
    }
    let csv = bench::results_csv(&one);
    assert_eq!(csv.lines().next(), Some(bench::RESULTS_HEADER));
    assert_eq!(csv.lines().count(), 9);
    let md = bench::summary_md(
        &one,
        bench::RunInfo {
            suite: "tiny",
            time_limit: 30.0,
            jobs: 1,
            interrupted_of: None,
        },
    );
    assert_eq!(
        md.lines()
            .filter(|l| l.starts_with("| empty-8-8 |"))
            .count(),
        8
    );
}

#[test]
fn suite_files_name_the_bad_field() {
    let bad = |text: &str, needle: &str| {
        let e = Suite::parse(text, "s").unwrap_err();
        assert!(e.contains(needle), "`{e}` lacks `{needle}`");
    };
    bad("", "no [[maps]]");
    bad("[[maps]]\nname = \"m\"\n", "robots");
    bad("[[maps]]\nname = \"m\"\nrobots = [0]\n", "robots");
    bad(
        "moves = [6]\n[[maps]]\nname = \"m\"\nrobots = 5\n",
        "neither 4 nor 8",
    );
    bad("[[maps]]\nname = \"m\"\nrobots = \"5-1\"\n", "backwards");
    bad(
        "[[maps]]\nname = \"m\"\nrobots = 5\nscen_kind = \"odd\"\n",
        "scen_kind",
    );
    bad(
        "time_limit = -1\n[[maps]]\nname = \"m\"\nrobots = 5\n",
        "time_limit",
    );
    bad("[[maps]]\nname = \"m\"\nrobots = 5\ncolour = 1\n", "line 4");
    // Per-map axes override the suite's.
    let s = Suite::parse(
        "seeds = [1, 2]\nscen = \"1-3\"\n[[maps]]\nname = \"a.map\"\nrobots = 5\n[[maps]]\nname = \"b\"\nrobots = [5, 10]\nseeds = 7\n",
        "s",
    )
    .unwrap();
    assert_eq!(s.groups[0].map, "a");
    assert_eq!(s.groups[0].instances().len(), 6);
    assert_eq!(s.groups[1].seeds, [7]);
    assert_eq!(s.instances().len(), 6 + 6);
    assert_eq!(s.instances()[0].scen_file(), "a-random-1.scen");
}

/// The paper's online phase alone runs beside catswarm's when a suite asks for both, and its
/// instances' scenarios say so.
#[test]
fn a_suite_runs_the_paper_method_beside_catswarms() {
    use catswarm_core::scenario::Method;
    let s = bench::Suite::parse(
        "method = [\"catswarm\", \"paper\"]\n[[maps]]\nname = \"empty-8-8\"\nrobots = 4\n",
        "s",
    )
    .expect("a valid suite");
    let methods: Vec<Method> = s.instances().iter().map(|i| i.method).collect();
    assert_eq!(methods, [Method::Catswarm, Method::Paper]);
    let paper = &s.instances()[1];
    assert!(paper.name().ends_with("/paper"));
    assert_eq!(scenario(paper).sim.method, Method::Paper);
    assert!(bench::Suite::parse(
        "method = \"magic\"\n[[maps]]\nname = \"e\"\nrobots = 1\n",
        "s"
    )
    .unwrap_err()
    .contains("is not a method"));
}

#[test]
fn a_stopped_suite_returns_the_instances_finished_in_order() {
    use std::sync::atomic::{AtomicBool, Ordering};
    let suite = Suite::parse(
        "[[maps]]\nname = \"empty-8-8\"\nrobots = \"2,3,4\"\n",
        "tiny",
    )
    .unwrap();
    let cases: Vec<(Instance, Scenario)> = suite
        .instances()
        .into_iter()
        .map(|i| {
            let sc = scenario(&i);
            (i, sc)
        })
        .collect();
    let stop = AtomicBool::new(false);
    // Ctrl-C as the first instance ends: one worker starts nothing more.
    let rows = bench::run_suite_until(&cases, 1, None, &stop, |_| {
        stop.store(true, Ordering::SeqCst)
    });
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0].instance.robots, 2);
}

#[test]
fn a_stopped_run_ends_at_the_end_of_its_step_marked_interrupted() {
    use catswarm_core::run::End;
    use std::sync::atomic::AtomicBool;
    let sc = scenario(&instance("empty-8-8", 4, 0, 8, 1));
    let ws = Workspace::for_scenario(&sc);
    let paths = plan_all(&ws, &sc.robots, &sc.apf).unwrap();
    let stop = AtomicBool::new(true);
    let run = catswarm_core::online::simulate_stoppable(&sc, &ws, &paths, &stop, &mut |_| {});
    assert_eq!((run.steps, run.end), (1, End::Interrupted));
    assert!(run.robots.iter().all(|r| r.positions.len() == 2));
    assert!(run.blocks.iter().all(|b| b.len() == 2));
}
