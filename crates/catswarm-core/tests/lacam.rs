//! The fleet's joint plan (`lacam`) and the simulation following it: every plan checked pair by
//! pair by brute force, every run by the independent verifier.

use catswarm_core::geometry::closest_approach;
use catswarm_core::lacam::{cost, solve, Budget, Fleet, Outcome};
use catswarm_core::run::Mode;
use catswarm_core::workspace::Node;
use catswarm_core::Workspace;

use crate::common::{load, nodes, on_map, run};

fn budget(robot_moves: u64) -> Budget {
    Budget {
        robot_moves,
        retries: 0,
        deadline: None,
    }
}

/// From the starts to the goals, one grid move (or none) per robot per step, and no two robots
/// closer than `sep` at any instant: every pair, every step, by brute force.
fn assert_plan_safe(ws: &Workspace, plan: &[Vec<Node>], starts: &[Node], goals: &[Node], sep: f64) {
    assert_eq!(plan.last().map(Vec::as_slice), Some(goals));
    assert_steps_safe(ws, plan, starts, sep);
}

/// Robot `i`'s move over step `t + 1` (from `a` to `b`) is one grid move or a wait.
fn assert_moves_on_the_grid(ws: &Workspace, (a, b): (&[Node], &[Node]), i: usize, t: usize) {
    assert!(
        a[i] == b[i] || ws.neighbors(a[i]).any(|(m, _)| m == b[i]),
        "step {}: robot {i} jumps",
        t + 1
    );
}

/// Robots `i` and `j` keep `sep` apart at every instant of step `t + 1` (from `a` to `b`).
fn assert_apart(
    ws: &Workspace,
    (a, b): (&[Node], &[Node]),
    (i, j): (usize, usize),
    sep: f64,
    t: usize,
) {
    let d = closest_approach(
        ws.node_point(a[i]),
        ws.node_point(b[i]),
        ws.node_point(a[j]),
        ws.node_point(b[j]),
    );
    assert!(
        d >= sep - 1e-9,
        "step {}: robots {i} and {j} come within {d}",
        t + 1
    );
}

/// [`assert_plan_safe`] for a plan that need not end on the goals (a partial one).
fn assert_steps_safe(ws: &Workspace, plan: &[Vec<Node>], starts: &[Node], sep: f64) {
    assert_eq!(plan.first().map(Vec::as_slice), Some(starts));
    for (t, w) in plan.windows(2).enumerate() {
        let (a, b) = (&w[0], &w[1]);
        for i in 0..a.len() {
            assert_moves_on_the_grid(ws, (a, b), i, t);
            for j in i + 1..a.len() {
                assert_apart(ws, (a, b), (i, j), sep, t);
            }
        }
    }
}

#[test]
fn joint_plan_keeps_the_separation_at_every_instant_in_both_move_rules() {
    for (moves, sep) in [(4, 0.7), (8, 0.7), (4, 1.0), (8, 1.0)] {
        let sc = on_map("random-32-32-10", 60, moves, sep, "catswarm");
        let ws = Workspace::for_scenario(&sc);
        let (starts, goals) = nodes(&ws, &sc);
        match solve(&ws, &starts, &goals, sep, 1, budget(50_000_000)).0 {
            Outcome::Solved(plan) => assert_plan_safe(&ws, &plan, &starts, &goals, sep),
            other => panic!("moves {moves}, separation {sep}: {other:?}"),
        }
    }
}

/// With separation 1 a robot may not follow another that turns away, so the rule must be the
/// continuous one: a plan valid under MAPF's cell rules alone would fail this check.
#[test]
fn joint_plan_at_separation_one_never_follows_a_robot_that_turns() {
    let sc = on_map("room-32-32-4", 40, 4, 1.0, "catswarm");
    let ws = Workspace::for_scenario(&sc);
    let (starts, goals) = nodes(&ws, &sc);
    let Outcome::Solved(plan) = solve(&ws, &starts, &goals, 1.0, 1, budget(50_000_000)).0 else {
        panic!("no plan");
    };
    for w in plan.windows(2) {
        for i in 0..w[0].len() {
            // Robot i moves into the node robot j leaves: j must go on in i's direction.
            if let Some(j) = (0..w[0].len()).find(|&j| j != i && w[0][j] == w[1][i]) {
                let d = |v: &[Node], k: usize| ws.node_point(v[k]);
                let (di, dj) = (d(&w[1], i) - d(&w[0], i), d(&w[1], j) - d(&w[0], j));
                assert_eq!(di, dj, "robot {i} follows robot {j} round a corner");
            }
        }
    }
}

#[test]
fn joint_plan_is_the_same_for_the_same_seed_and_differs_for_another() {
    let sc = on_map("random-32-32-10", 80, 8, 0.7, "catswarm");
    let ws = Workspace::for_scenario(&sc);
    let (starts, goals) = nodes(&ws, &sc);
    let plan = |seed| solve(&ws, &starts, &goals, 0.7, seed, budget(u64::MAX)).0;
    assert_eq!(plan(3), plan(3));
    assert_ne!(plan(3), plan(4));
}

#[test]
fn no_plan_when_a_goal_is_walled_off() {
    let map = "type octile\nheight 3\nwidth 5\nmap\n..@..\n..@..\n..@..\n";
    let sc = load(
        "[workspace]\nmap = \"wall.map\"\n\
         [[robots]]\nname = \"a\"\nstart = [0.0, 0.0]\ngoal = [1.0, 1.0]\n\
         [[robots]]\nname = \"b\"\nstart = [1.0, 0.0]\ngoal = [0.0, 1.0]\n",
        &[("wall.map", map)],
    );
    let ws = Workspace::for_scenario(&sc);
    let (starts, _) = nodes(&ws, &sc);
    let across = ws.node_at(catswarm_core::Point::new(4.0, 1.0)).unwrap();
    let goals = vec![across, ws.node_at(sc.robots[1].goal).unwrap()];
    assert_eq!(
        solve(&ws, &starts, &goals, 1.0, 1, budget(u64::MAX)).0,
        Outcome::NoPlan
    );
    // Two robots that must trade places in a 2 x 3 pocket: a plan exists and is found.
    let goals = vec![starts[1], starts[0]];
    match solve(&ws, &starts, &goals, 0.7, 1, budget(u64::MAX)).0 {
        Outcome::Solved(plan) => assert_plan_safe(&ws, &plan, &starts, &goals, 0.7),
        other => panic!("{other:?}"),
    }
}

#[test]
fn search_stops_at_its_budget() {
    let sc = on_map("random-32-32-10", 100, 4, 0.7, "catswarm");
    let ws = Workspace::for_scenario(&sc);
    let (starts, goals) = nodes(&ws, &sc);
    let (outcome, spent) = solve(&ws, &starts, &goals, 0.7, 1, budget(1_000));
    assert_eq!(outcome, Outcome::Budget);
    assert!(spent <= 1_000 + 100, "spent {spent}");
}

/// Robots as wide as a cell (issue 10): before PIBT planned its pushes by the straight-on rule,
/// room-32-32-4 with 100 robots ran out of a 10 s limit at separation 1 (bench/reference.toml);
/// now a search of 20,000 configurations finds a plan, safe at every instant.
#[test]
fn at_separation_one_a_room_map_of_100_robots_is_solved_within_a_small_budget() {
    assert_solved_within("room-32-32-4", 100, 1.0, 20_000);
}

/// The first `robots` agents of `map` (4 moves, seed 1) solved within `per_robot`
/// configurations per robot, by a plan safe at every instant.
fn assert_solved_within(map: &str, robots: usize, sep: f64, per_robot: u64) {
    let sc = on_map(map, robots, 4, sep, "catswarm");
    let ws = Workspace::for_scenario(&sc);
    let (starts, goals) = nodes(&ws, &sc);
    match solve(
        &ws,
        &starts,
        &goals,
        sep,
        1,
        budget(per_robot * robots as u64),
    )
    .0
    {
        Outcome::Solved(plan) => assert_plan_safe(&ws, &plan, &starts, &goals, sep),
        other => panic!("{map} x {robots}: {other:?}"),
    }
}

/// One-cell aisles (issue 10): two robots bound along the same aisle, the one with the nearer
/// goal ahead, must let the other pass at the junction. PIBT's swap in its "clear" case backs the
/// one ahead off even when the one behind has already chosen its move (LaCAM3's rule); without
/// that the pair shuttled between two nodes at the junction for ever, and warehouse-10-20-10-2-1
/// with 250 robots was not solved in 20,000 configurations (19 robots short). Now it takes
/// a few hundred.
#[test]
fn warehouse_aisles_with_250_robots_are_solved_within_2000_configurations() {
    assert_solved_within("warehouse-10-20-10-2-1", 250, 0.7, 2_000);
}

/// Robots as wide as a cell in one-cell aisles (issue 10): the whole search of
/// warehouse-10-20-10-2-1 × 500 at separation 1.0 leaves some twenty knots apart from each other
/// (two robots in one aisle, one bound past the other), and no configuration of the whole fleet
/// comes back, so LaCAM's constraints never reach them (main: 10,843 steps deep, 76 robots
/// short, in 20,000 configurations). Untied one at a time, the rest of the fleet standing still,
/// each takes a few hundred. The plan is checked step by step near each robot (the brute force of
/// [`assert_plan_safe`] is too slow here unoptimised).
#[test]
fn warehouse_aisles_at_separation_1_with_500_robots_are_solved_knot_by_knot() {
    let sc = on_map("warehouse-10-20-10-2-1", 500, 4, 1.0, "catswarm");
    let ws = Workspace::for_scenario(&sc);
    let (starts, goals) = nodes(&ws, &sc);
    let fleet = Fleet::new(&ws, &goals, 1.0);
    let (outcome, _, _) = fleet.solve_or_nearest(&starts, 1, budget(20_000 * 500));
    let Outcome::Solved(plan) = outcome else {
        panic!("{outcome:?}");
    };
    assert_eq!(plan.last().map(Vec::as_slice), Some(&goals[..]));
    assert_steps_safe_near(&ws, &plan, &starts, 1.0);
}

/// [`assert_steps_safe`] asking only the robots within two cells of each (a robot moves at
/// most one cell a step, so no pair farther apart can come within one cell).
fn assert_steps_safe_near(ws: &Workspace, plan: &[Vec<Node>], starts: &[Node], sep: f64) {
    assert_eq!(plan.first().map(Vec::as_slice), Some(starts));
    let mut at = vec![usize::MAX; ws.len()];
    for (t, w) in plan.windows(2).enumerate() {
        let (a, b) = (&w[0], &w[1]);
        for (i, &v) in a.iter().enumerate() {
            at[v] = i;
        }
        for i in 0..a.len() {
            assert_moves_on_the_grid(ws, (a, b), i, t);
            let (x, y) = (a[i] % ws.nx, a[i] / ws.nx);
            for yy in y.saturating_sub(2)..(y + 3).min(ws.ny) {
                for xx in x.saturating_sub(2)..(x + 3).min(ws.nx) {
                    let j = at[yy * ws.nx + xx];
                    if j == usize::MAX || j <= i {
                        continue;
                    }
                    assert_apart(ws, (a, b), (i, j), sep, t);
                }
            }
        }
        for &v in a {
            at[v] = usize::MAX;
        }
    }
}

/// Space-utilisation optimisation (issue 10): with every robot's path scattered away from the
/// others' first, PIBT's flows no longer meet head-on in the aisles, and warehouse-10-20-10-2-1
/// × 250's first plan costs about LaCAM3's (21,440; measured 21,754) instead of half as much
/// again (31,558 without).
#[test]
fn scattered_paths_cut_the_warehouse_first_plan_by_a_fifth() {
    let sc = on_map("warehouse-10-20-10-2-1", 250, 4, 0.7, "catswarm");
    let ws = Workspace::for_scenario(&sc);
    let (starts, goals) = nodes(&ws, &sc);
    let first = |scatter: bool| {
        let fleet = Fleet::new(&ws, &goals, 0.7).with_scatter(scatter);
        match fleet.solve(&starts, 1, budget(2_000 * 250)).0 {
            Outcome::Solved(plan) => {
                assert_plan_safe(&ws, &plan, &starts, &goals, 0.7);
                cost(&plan, &goals)
            }
            other => panic!("{other:?}"),
        }
    };
    let (plain, scattered) = (first(false), first(true));
    assert!(
        scattered * 5 <= plain * 4 && scattered <= 23_000,
        "scattered {scattered}, plain {plain}"
    );
}

/// Steps from every node to `goal` on the workspace's grid (breadth-first, for the tests).
fn steps_to(ws: &Workspace, goal: Node) -> Vec<u64> {
    let mut d = vec![u64::MAX; ws.len()];
    let mut queue = std::collections::VecDeque::from([goal]);
    d[goal] = 0;
    while let Some(v) = queue.pop_front() {
        for (m, _) in ws.neighbors(v) {
            if d[m] == u64::MAX {
                d[m] = d[v] + 1;
                queue.push_back(m);
            }
        }
    }
    d
}

/// A search cut short by its budget does not leave the run with nothing: its best partial plan
/// starts where the robots stand, keeps the separation at every instant, and ends nearer the
/// goals (by the sum of distances) than it started.
#[test]
fn a_search_cut_short_gives_a_safe_partial_plan_that_ends_nearer_the_goals() {
    for sep in [0.7, 1.0] {
        let sc = on_map("random-32-32-10", 200, 4, sep, "catswarm");
        let ws = Workspace::for_scenario(&sc);
        let (starts, goals) = nodes(&ws, &sc);
        let fleet = Fleet::new(&ws, &goals, sep);
        let (outcome, _, nearest) = fleet.solve_or_nearest(&starts, 1, budget(20 * 200));
        assert_eq!(outcome, Outcome::Budget);
        let plan = nearest.expect("a partial plan");
        assert_steps_safe(&ws, &plan, &starts, sep);
        let dist: Vec<Vec<u64>> = goals.iter().map(|&g| steps_to(&ws, g)).collect();
        let h = |c: &[Node]| -> u64 { (0..c.len()).map(|i| dist[i][c[i]]).sum() };
        assert!(
            h(plan.last().unwrap()) < h(&starts),
            "separation {sep}: {} -> {}",
            h(&starts),
            h(plan.last().unwrap())
        );
    }
}

#[test]
fn plan_cost_counts_each_robot_from_its_last_arrival() {
    // Robot 0 reaches its goal (node 5) at step 1, leaves at 2, is back at 3; robot 1 stays home.
    let plan = vec![vec![4, 9], vec![5, 9], vec![6, 9], vec![5, 9]];
    assert_eq!(cost(&plan, &[5, 9]), 3);
}

/// 200 robots on random-32-32-10 (22% of its free cells) with MAPF's rules: every robot home,
/// no violation, the sum of costs within 1.5 times the lower bound, and no robot ever in seek or
/// track mode (the reactive layer's own moves; its waits look like the plan's, so this does not
/// prove that every move was the plan's).
#[test]
fn catswarm_plans_a_dense_map_jointly_within_half_again_the_lower_bound() {
    let sc = on_map("random-32-32-10", 200, 4, 0.7, "catswarm");
    let (run, v) = run(&sc);
    assert!(v.violations.is_empty(), "{:?}", v.violations);
    assert!(
        v.reached.iter().all(|&r| r),
        "not every robot reached its goal"
    );
    let ws = Workspace::for_scenario(&sc);
    let lb = catswarm_core::bench::lower_bound(&ws, &sc.robots).unwrap();
    let soc: usize = run
        .robots
        .iter()
        .zip(&sc.robots)
        .map(|(t, r)| t.arrival_step(r.goal).unwrap())
        .sum();
    assert!(
        (soc as f64) <= 1.5 * lb as f64,
        "sum of costs {soc} against the lower bound {lb}"
    );
    let planned = |m: &Mode| matches!(m, Mode::Start | Mode::Path | Mode::Wait | Mode::Arrived);
    assert!(run.robots.iter().all(|t| t.modes.iter().all(planned)));
}

/// A block crosses the fleet's way: the fleet plans with it (the reactive layer, whose seek and
/// track modes would show, is not needed), arrives, and the verifier finds nothing.
#[test]
fn a_block_crossing_the_fleets_way_is_planned_around_without_the_reactive_layer() {
    let sc = load(
        "seed = 2\n[workspace]\nmap = \"empty-8-8.map\"\n\
         [[robots]]\nname = \"a\"\nstart = [0.0, 3.0]\ngoal = [7.0, 3.0]\n\
         [[robots]]\nname = \"b\"\nstart = [7.0, 4.0]\ngoal = [0.0, 4.0]\n\
         [[moving_obstacles]]\nname = \"m\"\ncenter = [3.0, 0.0]\nsize = [1.0, 1.0]\nvelocity = [0.0, 1.0]\n\
         [sim]\nmax_steps = 200\nmoves = 4\n",
        &[],
    );
    let (run, v) = run(&sc);
    assert!(v.violations.is_empty(), "{:?}", v.violations);
    assert!(v.reached.iter().all(|&r| r));
    let planned = |m: &Mode| matches!(m, Mode::Start | Mode::Path | Mode::Wait | Mode::Arrived);
    assert!(run.robots.iter().all(|t| t.modes.iter().all(planned)));
    // The block does cross row 3 or 4 while the robots are on their way.
    let crossing = run.blocks[0]
        .iter()
        .take(run.steps / 2 + 1)
        .any(|c| (2.0..=5.0).contains(&c.y));
    assert!(crossing);
}
