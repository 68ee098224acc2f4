//! The grid planner among moving blocks: the blocks' table against brute force, plans clear of
//! it, a block crossing a robot's way, a robot stepping out of a block's lane and back, and a
//! robot no plan could save, with the reason the report gives.

use catswarm_core::lacam::{Among, BlockTable, Budget, Fleet, Outcome, Until};
use catswarm_core::offline::plan_all;
use catswarm_core::online::obstacles::{robot_block_distance, Blocks};
use catswarm_core::online::{never_all_home, simulate};
use catswarm_core::report::{self, RunReport, Timings};
use catswarm_core::run::Run;
use catswarm_core::scenario::Scenario;
use catswarm_core::verify::{verify, Verdict};
use catswarm_core::workspace::Node;
use catswarm_core::{Point, Workspace};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// A scenario on a map given as text (`map.map`), or from tests/data.
fn load(text: &str, map: Option<&str>) -> Scenario {
    match map {
        Some(m) => crate::common::load(text, &[("map.map", m)]),
        None => crate::common::load(text, &[]),
    }
}

fn run(sc: &Scenario) -> (Run, Verdict, RunReport) {
    let ws = Workspace::for_scenario(sc);
    let paths = plan_all(&ws, &sc.robots, &sc.apf).unwrap();
    let run = simulate(sc, &ws, &paths);
    let verdict = verify(sc, &report::trajectories(sc, &run));
    let rep = RunReport::new(sc, &paths, &run, &verdict, Timings::default());
    (run, verdict, rep)
}

/// Runs `sc` and asserts what a solved run among blocks is: no violation, every robot home, by
/// step `by`; its report.
fn home_clean_by(sc: &Scenario, by: usize) -> RunReport {
    let (_, verdict, rep) = run(sc);
    assert!(verdict.violations.is_empty(), "{:?}", verdict.violations);
    assert!(rep.success(), "{:?}", rep.summary);
    assert!(
        rep.summary.steps <= by,
        "home at step {}",
        rep.summary.steps
    );
    rep
}

/// The blocks' centres at steps `0..=steps`, by their own rule.
fn foresee(sc: &Scenario, steps: usize) -> (Vec<Vec<Point>>, Vec<Point>) {
    let mut blocks = Blocks::new(&sc.moving);
    let mut rng = ChaCha8Rng::seed_from_u64(sc.seed);
    rng.set_stream(1);
    let mut out = vec![blocks.centers.clone()];
    for _ in 0..steps {
        blocks.advance(&sc.world, &mut rng);
        out.push(blocks.centers.clone());
    }
    (out, blocks.half.clone())
}

/// The move over step `s` keeps the clearance from every block: all of them, no index.
fn brute_clear(
    ws: &Workspace,
    future: &[Vec<Point>],
    half: &[Point],
    s: usize,
    a: Node,
    b: Node,
) -> bool {
    let (p, q) = (ws.node_point(a), ws.node_point(b));
    (0..half.len())
        .all(|k| robot_block_distance(p, q, future[s - 1][k], future[s][k], half[k]) >= 0.5 - 1e-9)
}

fn random_map_with_blocks(robots: usize, blocks: usize) -> Scenario {
    map_with_blocks("random-32-32-10", robots, blocks)
}

/// The bench's instance of `map` (tests/data), scen 1, 8 moves, separation 0.7, seed 1.
fn map_with_blocks(map: &str, robots: usize, blocks: usize) -> Scenario {
    map_scen_with_blocks(map, 1, robots, blocks, 0.7)
}

/// [`map_with_blocks`] with the .scen file `scen`, at separation `sep`.
fn map_scen_with_blocks(map: &str, scen: u32, robots: usize, blocks: usize, sep: f64) -> Scenario {
    let inst = catswarm_core::bench::Instance {
        map: map.into(),
        scen_kind: "random".into(),
        scen,
        robots,
        blocks,
        seed: 1,
        moves: 8,
        method: catswarm_core::scenario::Method::Catswarm,
        separation: catswarm_core::bench::Separation::new(sep).unwrap(),
        max_steps: None,
    };
    let read = |n: String| {
        std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("tests/data")
                .join(n),
        )
        .unwrap()
    };
    let (m, s) = (read(inst.map_file()), read(inst.scen_file()));
    let files = catswarm_core::bench::Files {
        map_path: "map",
        map_text: &m,
        scen_path: "scen",
        scen_text: &s,
    };
    catswarm_core::bench::build_scenario(&inst, files).unwrap()
}

#[test]
fn the_blocks_table_says_what_brute_force_says_for_every_move() {
    let sc = random_map_with_blocks(50, 20);
    let ws = Workspace::for_scenario(&sc);
    let (future, half) = foresee(&sc, 12);
    let table = BlockTable::new(&ws, &future, &half, 0.5);
    assert_eq!(table.horizon(), 12);
    let (mut cut, mut checked) = (0, 0);
    for s in 1..=12 {
        for a in (0..ws.len()).filter(|&n| ws.free.data[n]) {
            for b in ws.neighbors(a).map(|(m, _)| m).chain([a]) {
                let want = brute_clear(&ws, &future, &half, s, a, b);
                assert_eq!(
                    table.clear(s, a as u32, b as u32),
                    want,
                    "step {s}, {a}->{b}"
                );
                cut += !want as usize;
                checked += 1;
            }
        }
    }
    assert!(
        cut > 100 && cut < checked / 4,
        "{cut} of {checked} moves cut"
    );
    // Moved on a step at a time (its doomed nodes recomputed only as far back as they change),
    // the table is the one made from there, at every step.
    let (longer, _) = foresee(&sc, 12 + 40);
    let mut shifted = table.clone();
    for k in 1..=40 {
        shifted.shift(&ws, &longer[12 + k]);
        let fresh = BlockTable::new(&ws, &longer[k..=12 + k], &half, 0.5);
        for s in 0..=12 {
            for a in (0..ws.len() as u32).filter(|&n| ws.free.data[n as usize]) {
                assert_eq!(
                    shifted.alive(s, a),
                    fresh.alive(s, a),
                    "shift {k}, step {s}, node {a}"
                );
                for (b, _) in ws.neighbors(a as Node).filter(|_| s > 0) {
                    let b = b as u32;
                    assert_eq!(
                        shifted.clear(s, a, b),
                        fresh.clear(s, a, b),
                        "shift {k}, step {s}, {a}->{b}"
                    );
                }
            }
        }
    }
}

#[test]
fn a_plan_among_blocks_keeps_every_move_clear_of_them_by_brute_force() {
    let sc = random_map_with_blocks(100, 20);
    let ws = Workspace::for_scenario(&sc);
    let (future, half) = foresee(&sc, 40);
    let table = BlockTable::new(&ws, &future, &half, 0.5);
    let at = |p| ws.node_at(p).unwrap();
    let starts: Vec<Node> = sc.robots.iter().map(|r| at(r.start)).collect();
    let goals: Vec<Node> = sc.robots.iter().map(|r| at(r.goal)).collect();
    let fleet = Fleet::new(&ws, &goals, 0.7);
    let budget = Budget {
        robot_moves: 4_000_000,
        retries: 0,
        deadline: None,
    };
    for until in [Until::Home, Until::Steps(20)] {
        let among = Among {
            table: &table,
            until,
            priority: None,
            escape: &[],
        };
        let (out, _) = fleet.solve_among(&starts, 1, budget, Some(among));
        let Outcome::Solved(plan) = out else {
            panic!("{until:?}: {out:?}")
        };
        assert_eq!(plan[0], starts);
        // The static plan would be hit: the blocks matter here.
        let moves = plan.windows(2).take(40).enumerate();
        let mut near = 0;
        for (t, w) in moves {
            for (i, (&a, &b)) in w[0].iter().zip(&w[1]).enumerate() {
                assert!(
                    brute_clear(&ws, &future, &half, t + 1, a, b),
                    "{until:?}: step {}, robot {i}",
                    t + 1
                );
                near += table.near(t + 1, a as u32) as usize;
            }
        }
        assert!(near > 0, "no move of the plan came near a block");
    }
    let (static_plan, _) = fleet.solve(&starts, 1, budget);
    let Outcome::Solved(static_plan) = static_plan else {
        panic!()
    };
    let hit = static_plan.windows(2).take(40).enumerate().any(|(t, w)| {
        (0..starts.len()).any(|i| !brute_clear(&ws, &future, &half, t + 1, w[0][i], w[1][i]))
    });
    assert!(hit, "the plan that ignores the blocks is hit by one");
}

#[test]
fn a_whole_search_among_blocks_cut_short_gives_its_nearest_steps_and_the_static_search_finishes_them(
) {
    // The fleet's whole search among blocks, out of budget, hands over the steps to the visit
    // nearest the goals (not the deepest, as a safe plan's): each move clear of the blocks, the
    // end nearer the goals than the start. From its end, past the table's horizon, the static
    // search finishes the plan (online/fleet.rs: warehouse × 200 among 10 blocks).
    let sc = random_map_with_blocks(100, 20);
    let ws = Workspace::for_scenario(&sc);
    let (future, half) = foresee(&sc, 12);
    let table = BlockTable::new(&ws, &future, &half, 0.5);
    let at = |p| ws.node_at(p).unwrap();
    let starts: Vec<Node> = sc.robots.iter().map(|r| at(r.start)).collect();
    let goals: Vec<Node> = sc.robots.iter().map(|r| at(r.goal)).collect();
    let fleet = Fleet::new(&ws, &goals, 0.7);
    let among = Among {
        table: &table,
        until: Until::Home,
        priority: None,
        escape: &[],
    };
    let budget = |robot_moves| Budget {
        robot_moves,
        retries: 0,
        deadline: None,
    };
    let (out, _, near) = fleet.solve_among_or_deepest(&starts, 1, budget(4_000), among);
    assert!(matches!(out, Outcome::Budget), "{out:?}");
    let near = near.expect("a partial plan");
    assert_eq!(near[0], starts);
    assert!(fleet.nearer(&near, &starts));
    let dist = |c: &[Node]| -> u64 {
        (0..c.len())
            .map(|i| u64::from(fleet.distance(i, c[i])))
            .sum()
    };
    // Nearest: no configuration of the partial plan is nearer than its end.
    let end = dist(near.last().unwrap());
    assert!(near.iter().all(|c| dist(c) >= end));
    for (t, w) in near.windows(2).enumerate().take(table.horizon()) {
        for (&a, &b) in w[0].iter().zip(&w[1]) {
            assert!(
                brute_clear(&ws, &future, &half, t + 1, a, b),
                "step {}",
                t + 1
            );
        }
    }
    let (rest, _) = fleet.solve(near.last().unwrap(), 1, budget(4_000_000));
    let Outcome::Solved(rest) = rest else {
        panic!("{rest:?}")
    };
    assert_eq!(rest[0], *near.last().unwrap());
    assert_eq!(*rest.last().unwrap(), goals);
}

#[test]
fn a_knot_at_a_rooms_doors_that_a_block_keeps_closing_is_undone_and_every_robot_gets_home() {
    // room-32-32-4 × 50 with 10 blocks (the bench's row, scen 1, separation 0.7): M5 bounces in
    // the 3 × 3 room at x 9-11, y 29-31 and leaves its two doors passable only every few steps.
    // Robots crossing it both ways stood there to the end of the run (43/50 home after 2,000
    // steps): the search among blocks left the knot to be undone past its table's horizon,
    // where it sees no block, and the plan was cut each time the table saw that far. The plan's
    // refinement among the blocks (space-time A*) times the crossings within the horizon.
    let sc = map_with_blocks("room-32-32-4", 50, 10);
    assert!(sc.moving.iter().any(|b| b.center == Point::new(10.0, 30.0)));
    let (_, verdict, rep) = run(&sc);
    assert!(verdict.violations.is_empty(), "{:?}", verdict.violations);
    assert!(rep.success(), "{:?}", rep.summary);
    assert!(rep.cornered.is_empty());
}

#[test]
fn a_fleet_among_blocks_is_timed_to_be_home_together_at_a_step_the_table_sees() {
    // random-32-32-10 × 100 with 10 blocks (the SoC / LB row, scen 1, separation 0.7):
    // 35 goals lie in a block's lane, and every whole plan ended past the table's 62-step
    // horizon, where it sees no block; it was cut when the table came to see that far, twelve
    // times, and the run ended at step 697 (SoC / LB 13.2). The plan's end is now chosen within
    // the horizon, at a step every goal is free, and the robots away then are planned again to
    // be home by it (lacam/arrive.rs).
    let sc = random_map_with_blocks(100, 10);
    let ws = Workspace::for_scenario(&sc);
    let lb = catswarm_core::bench::lower_bound(&ws, &sc.robots).unwrap();
    let rep = home_clean_by(&sc, 62);
    let ratio = rep.summary.sum_of_costs as f64 / lb as f64;
    assert!(ratio <= 1.6, "SoC / LB {ratio:.2}");
}

#[test]
fn a_fleet_at_separation_1_among_20_blocks_gets_every_robot_home() {
    // random-32-32-10 × 100 with 20 blocks, scen 1, separation 1.0: 89 of 100 home after
    // 2,000 steps before, 139 robot-block violations. The first whole plan's end cannot be
    // timed (at separation 1.0 the robots away at each end tried found no way home beside the
    // others); the second plan's can, and every robot is home at step 88.
    let sc = map_scen_with_blocks("random-32-32-10", 1, 100, 20, 1.0);
    home_clean_by(&sc, 200);
}

#[test]
fn a_followed_plan_whose_end_comes_into_the_tables_view_is_timed_again() {
    // random-32-32-10 × 100 with 10 blocks, scen 2, separation 1.0: the first whole plan's end
    // cannot be timed when it is made; tried again as the plan is followed and the table sees
    // further (every 8 steps), it is, and every robot is home at step 50 (at step 94 without
    // the second try, as before this branch).
    let sc = map_scen_with_blocks("random-32-32-10", 2, 100, 10, 1.0);
    home_clean_by(&sc, 70);
}

/// An empty 9 × 5 map.
const OPEN: &str =
    "type octile\nheight 5\nwidth 9\nmap\n.........\n.........\n.........\n.........\n.........\n";

#[test]
fn a_block_crossing_a_robots_way_is_avoided_with_no_violation() {
    // R1 drives along row 2; M1 comes down column 4 and bounces between the map's edges, so it
    // crosses the row again and again.
    let text = "seed = 1\n[workspace]\nmap = \"map.map\"\n[sim]\nrobot_separation = 0.7\n\
        [[robots]]\nname = \"R1\"\nstart = [2.0, 2.0]\ngoal = [8.0, 2.0]\n\
        [[moving_obstacles]]\nname = \"M1\"\ncenter = [4.0, 0.0]\nsize = [1.0, 1.0]\nvelocity = [0.0, 1.0]\n";
    let sc = load(text, Some(OPEN));
    let ws = Workspace::for_scenario(&sc);
    // Driving straight on at full speed, the robot's shortest way, meets the block.
    let (future, half) = foresee(&sc, 6);
    let node = |x: usize| ws.node_at(Point::new(x as f64, 2.0)).unwrap();
    let straight_hit =
        (1..=6).any(|t| !brute_clear(&ws, &future, &half, t, node(1 + t), node(2 + t)));
    assert!(straight_hit);
    let (_, verdict, rep) = run(&sc);
    assert!(verdict.violations.is_empty(), "{:?}", verdict.violations);
    assert!(
        rep.success() && rep.cornered.is_empty(),
        "{:?}",
        rep.summary
    );
}

#[test]
fn a_robot_whose_goal_is_in_a_blocks_lane_steps_aside_and_comes_back() {
    // R1 stands on its goal (4, 2); M1 runs along row 2 and reaches it at step 3. R2 has a long
    // way to go, so the run lasts until M1 has passed.
    let text = "seed = 1\n[workspace]\nmap = \"map.map\"\n[sim]\nrobot_separation = 0.7\n\
        [[robots]]\nname = \"R1\"\nstart = [4.0, 2.0]\ngoal = [4.0, 2.0]\n\
        [[robots]]\nname = \"R2\"\nstart = [0.0, 4.0]\ngoal = [8.0, 0.0]\n\
        [[moving_obstacles]]\nname = \"M1\"\ncenter = [1.0, 2.0]\nsize = [1.0, 1.0]\nvelocity = [1.0, 0.0]\n";
    let sc = load(text, Some(OPEN));
    let (run, verdict, rep) = run(&sc);
    assert!(verdict.violations.is_empty(), "{:?}", verdict.violations);
    assert!(rep.success(), "{:?}", rep.summary);
    let goal = Point::new(4.0, 2.0);
    let r1 = &run.robots[0].positions;
    assert!(r1.iter().any(|&p| p != goal), "R1 never left its goal");
    assert_eq!(*r1.last().unwrap(), goal, "R1 came back");
}

#[test]
fn a_robot_no_plan_could_save_is_named_with_the_reason() {
    // A dead-end corridor one cell wide: R1 at its closed end, M1 driving in. Blocks never
    // yield, and every move open to R1 (staying too) comes within the clearance.
    let map = "type octile\nheight 3\nwidth 8\nmap\n@@@@@@@@\n@......@\n@@@@@@@@\n";
    let text = "seed = 1\n[workspace]\nmap = \"map.map\"\n[sim]\nrobot_separation = 0.7\nmax_steps = 20\n\
        [[robots]]\nname = \"R1\"\nstart = [1.0, 1.0]\ngoal = [6.0, 1.0]\n\
        [[moving_obstacles]]\nname = \"M1\"\ncenter = [4.0, 1.0]\nsize = [1.0, 1.0]\nvelocity = [-1.0, 0.0]\n";
    let sc = load(text, Some(map));
    let (_, verdict, rep) = run(&sc);
    assert!(!verdict.violations.is_empty());
    for v in &verdict.violations {
        assert_eq!(v.kind.as_str(), "robot-moving-obstacle");
        let named = rep
            .cornered
            .iter()
            .find(|c| c.step == v.step && c.robot == "R1")
            .unwrap_or_else(|| panic!("step {}: not in the report's cornered list", v.step));
        assert!(named.reason.starts_with("surrounded"), "{}", named.reason);
    }
    let json = rep.to_json();
    assert!(json.contains("\"cornered\"") && json.contains("surrounded"));
}

#[test]
fn the_last_resort_does_not_push_a_robot_out_of_a_clear_stay_into_a_blocks_way() {
    // R2 stands on its goal (3, 2); its one other move, on to (4, 2), meets M1 coming down
    // into (4, 2). R1, behind it at (2, 2), must leave: M2 drives into its node from (1, 1).
    // R1's clear moves are onto R2's node (towards R1's goal, (4, 2)) and down to (2, 3). The
    // last resort's PIBT step, R1 first (it must leave), took R2's node and pushed R2 into M1
    // (`crowded`: R2's stay was clear). The robots a pass leaves in a block's way now decide
    // first in another pass: R2 stays, R1 steps down, neither is hit.
    let map = "type octile\nheight 5\nwidth 6\nmap\n@@@@@@\n@.@@.@\n@....@\n@@.@.@\n@@@@@@\n";
    let text = "seed = 1\n[workspace]\nmap = \"map.map\"\n[sim]\nrobot_separation = 0.7\n\
        [[robots]]\nname = \"R1\"\nstart = [2.0, 2.0]\ngoal = [4.0, 2.0]\n\
        [[robots]]\nname = \"R2\"\nstart = [3.0, 2.0]\ngoal = [3.0, 2.0]\n";
    let sc = load(text, Some(map));
    let ws = Workspace::for_scenario(&sc);
    let (cur, goals) = crate::common::nodes(&ws, &sc);
    let p = |x: f64, y: f64| Point::new(x, y);
    // The blocks over the coming step, as the table would foresee them.
    let future = vec![
        vec![p(4.0, 1.0), p(1.0, 1.0)],
        vec![p(4.0, 2.0), p(2.0, 2.0)],
    ];
    let half = vec![p(0.5, 0.5); 2];
    let table = BlockTable::new(&ws, &future, &half, sc.sim.obstacle_clearance);
    let at = |x: f64, y: f64| ws.node_at(p(x, y)).unwrap() as u32;
    let (c32, g32) = (cur[0] as u32, cur[1] as u32);
    assert!(!table.clear(1, c32, c32), "R1 must leave");
    assert!(table.clear(1, c32, g32) && table.clear(1, c32, at(2.0, 3.0)));
    assert!(table.clear(1, g32, g32) && !table.clear(1, g32, at(4.0, 2.0)));
    let fleet = Fleet::new(&ws, &goals, sc.sim.robot_separation);
    let priority = fleet.first_priority(&cur);
    for seed in 1..=5 {
        let next = fleet.cornered_step(&cur, &table, &priority, seed);
        let as32 = |c: &[Node]| c.iter().map(|&v| v as u32).collect::<Vec<u32>>();
        let hit = fleet.uncleared(&as32(&cur), &as32(&next), &table);
        assert!(
            hit.is_empty(),
            "seed {seed}: {next:?} leaves {hit:?} in a block's way"
        );
        assert_eq!(next[1], goals[1], "seed {seed}: R2 stays on its goal");
        let sep = brute_sep(&ws, &cur, &next);
        assert!(sep >= sc.sim.robot_separation, "seed {seed}: {sep}");
    }
}

/// The least distance between the two robots over the step `cur` → `next` (linear motion).
fn brute_sep(ws: &Workspace, cur: &[Node], next: &[Node]) -> f64 {
    (0..=100)
        .map(|k| {
            let t = k as f64 / 100.0;
            let at = |i: usize| ws.node_point(cur[i]) * (1.0 - t) + ws.node_point(next[i]) * t;
            at(0).distance(at(1))
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn a_rest_on_a_goal_that_a_block_sweeps_is_not_counted_and_the_room_fleet_at_1_is_home_early() {
    // room-32-32-4 × 50 with 10 blocks, scen 1, separation 1.0 (the bench's row): the table lets
    // a robot it has trapped make any move, and the rest on a goal counted such a stay (a block
    // sweeping the goal) as allowed: the rest was put to start too early, and the ends timed
    // behind a block bouncing across a goal failed. Home at step 1,281 before (SoC / LB 9.9),
    // at 209 now.
    let sc = map_scen_with_blocks("room-32-32-4", 1, 50, 10, 1.0);
    home_clean_by(&sc, 400);
}

#[test]
fn a_goal_pair_that_a_bouncing_blocks_cycle_never_frees_together_is_named_out_of_reach() {
    // M1 bounces along a three-cell pocket (x 1-3, y 1), period 4 from step 1. Each end of the
    // pocket can be stayed on, or stepped onto, every other pair of steps, but never both at
    // once: R1's goal at one end, R2's at the other can never be home together. The report says
    // so (it said "makes no progress"), and the robots keep clear of the block.
    let map = "type octile\nheight 5\nwidth 9\nmap\n@@@@@@@@@\n@...@@@@@\n@.......@\n@.......@\n@@@@@@@@@\n";
    let text = "seed = 1\n[workspace]\nmap = \"map.map\"\n[sim]\nrobot_separation = 0.7\nmax_steps = 120\n\
        [[robots]]\nname = \"R1\"\nstart = [7.0, 3.0]\ngoal = [3.0, 1.0]\n\
        [[robots]]\nname = \"R2\"\nstart = [6.0, 3.0]\ngoal = [1.0, 1.0]\n\
        [[moving_obstacles]]\nname = \"M1\"\ncenter = [1.0, 1.0]\nsize = [1.0, 1.0]\nvelocity = [1.0, 0.0]\n";
    let sc = load(text, Some(map));
    let (run, verdict, rep) = run(&sc);
    assert!(verdict.violations.is_empty(), "{:?}", verdict.violations);
    assert!(!rep.success());
    let why: Vec<&str> = run.why.iter().flatten().map(String::as_str).collect();
    assert!(!why.is_empty());
    for w in why {
        assert!(
            w.contains("out of reach") && w.contains("repeats every 4 steps"),
            "{w}"
        );
    }
}

#[test]
fn no_step_with_every_goal_free_is_a_proof_and_a_solved_run_never_has_one() {
    // The pocket of the test above: at every step one of the two goals is under M1, and the
    // proof counts each goal covered at about every other step. The diagonal room of the test
    // below is solved: the proof must find a step with both goals free by the run's end.
    let pocket = "type octile\nheight 5\nwidth 9\nmap\n@@@@@@@@@\n@...@@@@@\n@.......@\n@.......@\n@@@@@@@@@\n";
    let text = "seed = 1\n[workspace]\nmap = \"map.map\"\n[sim]\nrobot_separation = 0.7\nmax_steps = 120\n\
        [[robots]]\nname = \"R1\"\nstart = [7.0, 3.0]\ngoal = [3.0, 1.0]\n\
        [[robots]]\nname = \"R2\"\nstart = [6.0, 3.0]\ngoal = [1.0, 1.0]\n\
        [[moving_obstacles]]\nname = \"M1\"\ncenter = [1.0, 1.0]\nsize = [1.0, 1.0]\nvelocity = [1.0, 0.0]\n";
    let sc = load(text, Some(pocket));
    let ws = Workspace::for_scenario(&sc);
    let p = never_all_home(&sc, &ws, 120).expect("never both free");
    assert!(p.covered.iter().all(|&c| (40..=80).contains(&c)), "{p:?}");
    assert!(p.covered.iter().sum::<usize>() >= 120, "{p:?}");
    let room = "type octile\nheight 5\nwidth 7\nmap\n@@@@@@@\n@...@..\n@......\n@...@..\n@@@@@@@\n";
    let text = "seed = 1\n[workspace]\nmap = \"map.map\"\n[sim]\nrobot_separation = 0.7\nmax_steps = 300\n\
        [[robots]]\nname = \"R1\"\nstart = [6.0, 3.0]\ngoal = [2.0, 2.0]\n\
        [[robots]]\nname = \"R2\"\nstart = [5.0, 1.0]\ngoal = [3.0, 3.0]\n\
        [[moving_obstacles]]\nname = \"M1\"\ncenter = [1.0, 3.0]\nsize = [1.0, 1.0]\nvelocity = [1.0, -1.0]\n";
    let sc = load(text, Some(room));
    let rep = home_clean_by(&sc, 40);
    let end = rep.summary.steps;
    assert_eq!(
        never_all_home(&sc, &Workspace::for_scenario(&sc), end),
        None
    );
    // And on bench instances solved among 20 blocks.
    for scen in [1, 2] {
        let sc = map_scen_with_blocks("random-32-32-10", scen, 50, 20, 0.7);
        let rep = home_clean_by(&sc, 2000);
        let ws = Workspace::for_scenario(&sc);
        assert_eq!(
            never_all_home(&sc, &ws, rep.summary.steps),
            None,
            "scen {scen}"
        );
    }
}

#[test]
fn a_goal_that_a_block_bouncing_across_it_leaves_is_reached_behind_it() {
    // M1 bounces on the diagonal of a 3 × 3 room (x 1-3, y 1-3) through its centre, R1's goal:
    // no step lets a robot stay there, every other step lets one step on behind the block. The
    // run ends the step R1 steps on, with R2 home too.
    let map = "type octile\nheight 5\nwidth 7\nmap\n@@@@@@@\n@...@..\n@......\n@...@..\n@@@@@@@\n";
    let text = "seed = 1\n[workspace]\nmap = \"map.map\"\n[sim]\nrobot_separation = 0.7\nmax_steps = 300\n\
        [[robots]]\nname = \"R1\"\nstart = [6.0, 3.0]\ngoal = [2.0, 2.0]\n\
        [[robots]]\nname = \"R2\"\nstart = [5.0, 1.0]\ngoal = [3.0, 3.0]\n\
        [[moving_obstacles]]\nname = \"M1\"\ncenter = [1.0, 3.0]\nsize = [1.0, 1.0]\nvelocity = [1.0, -1.0]\n";
    let sc = load(text, Some(map));
    home_clean_by(&sc, 40);
}

/// The fewest hits a lone robot on node `v`, `s` steps ahead, must take up to the horizon: by
/// brute force over every node and step (no doomed table, no band), backwards from the horizon.
fn brute_fewest_hits(
    ws: &Workspace,
    future: &[Vec<Point>],
    half: &[Point],
    h: usize,
) -> Vec<Vec<u32>> {
    let mut cost = vec![vec![0u32; ws.len()]; h + 1];
    for s in (0..h).rev() {
        for v in (0..ws.len()).filter(|&n| ws.free.data[n]) {
            cost[s][v] = ws
                .neighbors(v)
                .map(|(w, _)| w)
                .chain([v])
                .map(|w| u32::from(!brute_clear(ws, future, half, s + 1, v, w)) + cost[s + 1][w])
                .min()
                .unwrap();
        }
    }
    cost
}

/// A robot the blocks have trapped takes the way with the fewest hits, so the table's count of
/// them must be exact: 0 exactly where the robot is alive, and on a doomed node the fewest
/// brute force finds, also after the table has moved on a step at a time.
#[test]
fn the_fewest_hits_ahead_of_a_trapped_robot_are_what_brute_force_finds() {
    let sc = random_map_with_blocks(50, 20);
    let ws = Workspace::for_scenario(&sc);
    let (longer, half) = foresee(&sc, 12 + 10);
    let mut table = BlockTable::new(&ws, &longer[..=12], &half, 0.5);
    let mut doomed = 0;
    for k in 0..=10 {
        if k > 0 {
            table.shift(&ws, &longer[12 + k]);
        }
        let want = brute_fewest_hits(&ws, &longer[k..=12 + k], &half, 12);
        for (s, want) in want.iter().enumerate().take(12) {
            for v in (0..ws.len()).filter(|&n| ws.free.data[n]) {
                let got = table.hits_ahead(s, v as u32);
                assert_eq!(got, want[v], "shift {k}, step {s}, node {v}");
                assert_eq!(got == 0, table.alive(s, v as u32));
                doomed += (got > 0) as usize;
            }
        }
    }
    assert!(
        doomed > 50,
        "{doomed} doomed (node, step)s: the test tests nothing"
    );
}

/// The random map with 50 robots among 20 blocks, its table over 12 steps (clearance 0.5), and
/// the nodes a lone robot is doomed on now: the trapped robots' tests below.
fn trapped_on_random_map() -> (Scenario, Workspace, BlockTable, Vec<u32>) {
    let sc = random_map_with_blocks(50, 20);
    let ws = Workspace::for_scenario(&sc);
    let (future, half) = foresee(&sc, 12);
    let table = BlockTable::new(&ws, &future, &half, 0.5);
    let trapped = (0..ws.len() as u32)
        .filter(|&n| ws.free.data[n as usize] && !table.alive(0, n))
        .collect();
    (sc, ws, table, trapped)
}

/// Issue 9 (session 8: a robot rode inside a block along an aisle for 9 steps): a robot alone
/// that the blocks have trapped, wherever it stands, takes in the last resort a move that
/// leaves it the fewest hits ahead, not the move nearest its goal or the longest clear.
#[test]
fn a_trapped_robot_leaves_the_blocks_way_by_the_move_with_the_fewest_hits_ahead() {
    let (sc, ws, table, nodes) = trapped_on_random_map();
    let goal = ws.node_at(sc.robots[0].goal).unwrap();
    let fleet = Fleet::new(&ws, &[goal], 0.7);
    let mut trapped = 0;
    for v in nodes {
        let next = fleet.cornered_step(&[v as Node], &table, &[0.0], 1)[0] as u32;
        let fewest = table.fewest_hits(1, v);
        assert_eq!(table.hits_after(1, v, next), fewest, "node {v} -> {next}");
        // The trap's way out, when it costs a hit now, is taken (the search allows it).
        assert!(table.allowed(1, v, next));
        trapped += 1;
    }
    assert!(
        trapped > 5,
        "{trapped} trapped nodes: the test tests nothing"
    );
}

/// Among robots as wide as a cell the crossing jammed a maze (docs/method.md), so the online
/// phase turns it off there: a trapped robot then takes a cut move only when every move is cut,
/// as before session 9.
#[test]
fn without_crossing_a_trapped_robot_takes_a_cut_move_only_when_surrounded() {
    let (_, ws, mut table, trapped) = trapped_on_random_map();
    table.set_crossing(false);
    let mut cut_allowed_with = 0;
    for v in trapped {
        for (w, _) in ws.neighbors(v as Node) {
            let w = w as u32;
            if !table.clear(1, v, w) {
                assert_eq!(table.allowed(1, v, w), table.surrounded(1, v), "{v} -> {w}");
                table.set_crossing(true);
                cut_allowed_with += table.allowed(1, v, w) as usize;
                table.set_crossing(false);
            }
        }
    }
    assert!(
        cut_allowed_with > 0,
        "crossing on allows some cut move: the test tests nothing"
    );
    assert!(catswarm_core::lacam::straight_only(&ws, 1.0));
    assert!(!catswarm_core::lacam::straight_only(&ws, 0.7));
}

/// A whole plan made blind to the blocks (as a whole plan is past the table's first view) and
/// then cut by them is repaired: the robots the table cuts get paths it allows, every robot
/// still gets home, and the robots the plan still serves keep their paths (session 10: on
/// Berlin_1_256 × 1,000 among 100 blocks at 1.0 the whole fleet was searched again instead,
/// from mid-run, and those searches failed till the run's budget was gone).
#[test]
fn a_cut_plan_repaired_keeps_the_robots_it_still_serves() {
    let sc = map_scen_with_blocks("random-32-32-10", 1, 50, 20, 1.0);
    let ws = Workspace::for_scenario(&sc);
    let (future, half) = foresee(&sc, 62);
    let table = BlockTable::new(&ws, &future, &half, sc.sim.obstacle_clearance);
    let node = |p| ws.node_at(p).unwrap();
    let starts: Vec<Node> = sc.robots.iter().map(|r| node(r.start)).collect();
    let goals: Vec<Node> = sc.robots.iter().map(|r| node(r.goal)).collect();
    let fleet = Fleet::new(&ws, &goals, sc.sim.robot_separation);
    let budget = Budget {
        robot_moves: 4_000_000,
        retries: 0,
        deadline: None,
    };
    let (Outcome::Solved(plan), _) = fleet.solve(&starts, 1, budget) else {
        panic!("no static plan");
    };
    let h = table.horizon();
    let at = |p: &[Vec<Node>], t: usize, i: usize| p[t.min(p.len() - 1)][i] as u32;
    let cut_at = |p: &[Vec<Node>], i: usize| {
        (1..=h).find(|&s| !table.allowed(s, at(p, s - 1, i), at(p, s, i)))
    };
    let cut: Vec<usize> = (0..starts.len())
        .filter(|&i| cut_at(&plan, i).is_some_and(|s| s < plan.len()))
        .collect();
    assert!(!cut.is_empty(), "the blocks cut no robot of the blind plan");
    let budget = catswarm_core::lacam::Refine {
        expansions: 1_000_000,
        stop: None,
    };
    let fixed = fleet
        .repair_among(&plan, &table, budget, h)
        .expect("the cut plan is repaired");
    assert_eq!(fixed[0], plan[0]);
    assert_eq!(fixed.last().unwrap(), &goals);
    for i in 0..starts.len() {
        assert_eq!(cut_at(&fixed, i), None, "robot {i} is still cut");
    }
    // No two robots on one node, no swap, every move a wait or one of the grid's moves.
    for t in 1..fixed.len() {
        let (a, b) = (&fixed[t - 1], &fixed[t]);
        let mut seen = std::collections::HashSet::new();
        assert!(
            b.iter().all(|v| seen.insert(*v)),
            "two robots on one node at {t}"
        );
        for i in 0..b.len() {
            assert!(a[i] == b[i] || ws.neighbors(a[i]).any(|(m, _)| m == b[i]));
            assert!((0..b.len()).all(|j| j == i || a[j] != b[i] || b[j] != a[i] || a[i] == b[i]));
        }
    }
    let len = plan.len().max(fixed.len());
    let path = |p: &[Vec<Node>], i: usize| (0..len).map(|t| at(p, t, i)).collect::<Vec<u32>>();
    let kept = (0..starts.len())
        .filter(|&i| path(&plan, i) == path(&fixed, i))
        .count();
    assert!(
        kept + cut.len() >= starts.len() - 12 && kept < starts.len(),
        "{kept} kept of {}, {} cut",
        starts.len(),
        cut.len()
    );
}

/// A one-wide corridor (row 2, dead end at x = 29) crossed at x = 8 by a one-wide lane that a
/// block runs up and down, and a side branch at x = 17 (rows 3-4) that joins it.
const LANE_AND_DEAD_END: &str = "type octile\nheight 5\nwidth 30\nmap\n\
    @@@@@@@@.@@@@@@@@@@@@@@@@@@@@@\n\
    @@@@@@@@.@@@@@@@@@@@@@@@@@@@@@\n\
    ..............................\n\
    @@@@@@@@.@@@@@@@@.@@@@@@@@@@@@\n\
    @@@@@@@@.@@@@@@@@.@@@@@@@@@@@@\n";

/// Session 11 (Berlin_1_256 × 1,000 among 100 blocks at 1.0, step 101: the repair failed and
/// two whole searches from mid-run took half the run's time): a robot the block makes late
/// meets, further on, a robot that was nowhere near it where it was cut, close behind it in a
/// one-wide dead end it cannot leave; the repair plans that robot again with it, so that both
/// are late together, instead of failing.
#[test]
fn a_robot_made_late_by_a_block_and_the_robot_close_behind_it_further_on_are_late_together() {
    // A drives along row 2 and meets the block at the lane (x = 8) at step 2; B waits in the
    // side branch and follows A into the dead end one step behind it, to stop short of A's goal.
    let text = "seed = 1\n[workspace]\nmap = \"map.map\"\n[sim]\nrobot_separation = 0.7\n\
        [[robots]]\nname = \"A\"\nstart = [6.0, 2.0]\ngoal = [29.0, 2.0]\n\
        [[robots]]\nname = \"B\"\nstart = [17.0, 4.0]\ngoal = [27.0, 2.0]\n\
        [[moving_obstacles]]\nname = \"M1\"\ncenter = [8.0, 0.0]\nsize = [1.0, 1.0]\nvelocity = [0.0, 1.0]\n";
    let sc = load(text, Some(LANE_AND_DEAD_END));
    let ws = Workspace::for_scenario(&sc);
    let (future, half) = foresee(&sc, 62);
    let table = BlockTable::new(&ws, &future, &half, sc.sim.obstacle_clearance);
    let node = |x: usize, y: usize| ws.node_at(Point::new(x as f64, y as f64)).unwrap();
    // The plan blind to the block: A at (6 + t, 2); B in the branch until step 11, at (17, 2)
    // at step 12, then one cell behind A.
    let a: Vec<Node> = (6..=29).map(|x| node(x, 2)).collect();
    let mut b: Vec<Node> = vec![node(17, 4); 11];
    b.push(node(17, 3));
    b.extend((17..=27).map(|x| node(x, 2)));
    let len = a.len().max(b.len());
    let at = |p: &[Node], t: usize| p[t.min(p.len() - 1)];
    let plan: Vec<Vec<Node>> = (0..len).map(|t| vec![at(&a, t), at(&b, t)]).collect();
    let cut_at = |p: &[Vec<Node>], i: usize| {
        (1..=table.horizon().min(p.len() - 1))
            .find(|&s| !table.allowed(s, p[s - 1][i] as u32, p[s][i] as u32))
    };
    assert_eq!(
        cut_at(&plan, 0),
        Some(2),
        "the block cuts A where it crosses the lane"
    );
    assert_eq!(cut_at(&plan, 1), None, "B's path is clear of the block");
    let goals = vec![node(29, 2), node(27, 2)];
    let fleet = Fleet::new(&ws, &goals, sc.sim.robot_separation);
    let budget = catswarm_core::lacam::Refine {
        expansions: 100_000,
        stop: None,
    };
    let fixed = fleet
        .repair_among(&plan, &table, budget, table.horizon())
        .expect("A and B are repaired together");
    assert_eq!(fixed[0], plan[0]);
    assert_eq!(fixed.last().unwrap(), &goals);
    assert_eq!(cut_at(&fixed, 0), None, "A is still cut");
    assert_eq!(cut_at(&fixed, 1), None, "B is cut");
    for t in 1..fixed.len() {
        let (p, q) = (&fixed[t - 1], &fixed[t]);
        assert_ne!(q[0], q[1], "A and B on one node at step {t}");
        assert!(!(p[0] == q[1] && p[1] == q[0]), "A and B swap at step {t}");
        assert!(
            brute_sep(&ws, p, q) >= sc.sim.robot_separation - 1e-9,
            "step {t}"
        );
    }
    // B, which the block never cuts, was planned again: A's way into the dead end is late.
    let path = |p: &[Vec<Node>], i: usize| -> Vec<Node> {
        (0..len.max(p.len()))
            .map(|t| p[t.min(p.len() - 1)][i])
            .collect()
    };
    assert_ne!(path(&fixed, 1), path(&plan, 1), "B kept its old path");
}

/// An aisle one cell wide with a pocket on each side at x = 8.
const AISLE: &str = "type octile\nheight 3\nwidth 20\nmap\n@@@@@@@@.@@@@@@@@@@@\n....................\n@@@@@@@@.@@@@@@@@@@@\n";

/// Issue 9, session 11 (warehouse-10-20-10-2-1 × 200 among 20 blocks at 0.7, lost when the
/// repair ran below 500 robots): a robot resting on its goal in an aisle a block drives along is
/// repaired by stepping into the pocket behind it and back, every new step within the table's
/// view. Past the horizon the table sees no block, and a detour that fled ahead of the block to
/// the horizon and turned back through it there rejoined the rest as soon: that robot was caught
/// fleeing down the aisle fifty steps later, and no repair could take it out.
#[test]
fn a_detour_around_a_block_in_an_aisle_is_back_within_the_tables_view() {
    let text = "seed = 1\n[workspace]\nmap = \"map.map\"\n[sim]\nrobot_separation = 0.7\n\
        [[robots]]\nname = \"R1\"\nstart = [10.0, 1.0]\ngoal = [10.0, 1.0]\n\
        [[moving_obstacles]]\nname = \"M1\"\ncenter = [2.0, 1.0]\nsize = [1.0, 1.0]\nvelocity = [1.0, 0.0]\n";
    let sc = load(text, Some(AISLE));
    let ws = Workspace::for_scenario(&sc);
    let (future, half) = foresee(&sc, 11);
    let table = BlockTable::new(&ws, &future, &half, sc.sim.obstacle_clearance);
    let h = table.horizon();
    let goal = ws.node_at(Point::new(10.0, 1.0)).unwrap();
    let fleet = Fleet::new(&ws, &[goal], sc.sim.robot_separation);
    // The robot rests on its goal past the horizon; the block sweeps the goal at steps 8-9.
    let plan = vec![vec![goal]; h + 1];
    let g = goal as u32;
    assert!(
        (1..=h).any(|s| !table.clear(s, g, g)),
        "the block cuts no rest"
    );
    let budget = catswarm_core::lacam::Refine {
        expansions: 100_000,
        stop: None,
    };
    let fixed = fleet
        .repair_among(&plan, &table, budget, h)
        .expect("the rest is repaired");
    let at = |t: usize| fixed[t.min(fixed.len() - 1)][0];
    assert!(
        (1..=h).any(|t| at(t) != goal),
        "the robot never left its goal"
    );
    for s in 1..=h {
        let (u, v) = (at(s - 1) as u32, at(s) as u32);
        assert!(table.clear(s, u, v), "step {s}: {u} -> {v} is cut");
    }
    // Home by the horizon, and resting there: nothing the table could not see was planned.
    assert!(
        (h..fixed.len().max(h + 1)).all(|t| at(t) == goal),
        "{:?}",
        (0..fixed.len())
            .map(|t| ws.node_point(at(t)))
            .collect::<Vec<_>>()
    );
}
