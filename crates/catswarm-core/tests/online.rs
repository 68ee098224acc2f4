//! The online phase end to end: scenarios the paper's method must get through, each checked by
//! the independent verifier.

use catswarm_core::run::{Mode, Run};
use catswarm_core::scenario::Scenario;
use catswarm_core::verify::Verdict;

use crate::common::{run, scenario};
use catswarm_core::offline::plan_all;
use catswarm_core::online::simulate;
use catswarm_core::{Point, Workspace};

fn assert_success(sc: &Scenario, run: &Run, v: &Verdict) {
    assert!(
        v.violations.is_empty(),
        "{}: violations {:?}",
        sc.name,
        v.violations
    );
    let missing: Vec<&str> = sc
        .robots
        .iter()
        .zip(&v.reached)
        .filter(|(_, r)| !**r)
        .map(|(r, _)| r.name.as_str())
        .collect();
    assert!(
        missing.is_empty(),
        "{}: not at their goals after {} steps: {missing:?}",
        sc.name,
        run.steps
    );
}

#[test]
fn paper_demo_reaches_every_goal_without_violation() {
    let sc = Scenario::paper();
    let (run, v) = run(&sc);
    assert_success(&sc, &run, &v);
    assert_eq!(run.robots.len(), 12);
    assert!(
        run.robots.iter().any(|r| r.seek_steps > 0),
        "the demo should exercise seek mode"
    );
}

/// Seek mode's time is each decision's own, within the online phase: a pushed robot's decision
/// runs inside its pusher's and was counted in both, and the paper's 12 robots once reported
/// more seek time than their whole online phase. Uncapped here (the report caps an estimate at
/// the online phase; that cap is not what is tested).
#[test]
fn seek_seconds_count_each_decision_once_within_the_online_phase() {
    for seed in 1..=3 {
        let mut sc = Scenario::paper();
        sc.seed = seed;
        let ws = Workspace::for_scenario(&sc);
        let paths = plan_all(&ws, &sc.robots, &sc.apf).unwrap_or_else(|e| panic!("{e}"));
        let clock = std::time::Instant::now();
        let run = simulate(&sc, &ws, &paths);
        let online = clock.elapsed().as_secs_f64();
        assert!(run.seek_decisions > 0, "seed {seed}: no seek decision");
        assert!(run.seek_seconds > 0.0, "seed {seed}: seek mode timed at 0");
        assert!(
            run.seek_seconds <= online,
            "seed {seed}: seek {} s in an online phase of {online} s",
            run.seek_seconds
        );
    }
}

#[test]
fn head_on_robots_pass_each_other() {
    let sc = scenario(
        r#"
[workspace]
width = 10.0
height = 10.0
[[robots]]
name = "east"
start = [1.0, 5.0]
goal = [9.0, 5.0]
[[robots]]
name = "west"
start = [9.0, 5.0]
goal = [1.0, 5.0]
"#,
    );
    let (run, v) = run(&sc);
    assert_success(&sc, &run, &v);
}

#[test]
fn crossing_robots_do_not_collide() {
    let sc = scenario(
        r#"
[workspace]
width = 10.0
height = 10.0
[[robots]]
name = "a"
start = [1.0, 5.0]
goal = [9.0, 5.0]
[[robots]]
name = "b"
start = [5.0, 1.0]
goal = [5.0, 9.0]
[[robots]]
name = "c"
start = [1.0, 1.0]
goal = [9.0, 9.0]
[[robots]]
name = "d"
start = [9.0, 1.0]
goal = [1.0, 9.0]
"#,
    );
    let (run, v) = run(&sc);
    assert_success(&sc, &run, &v);
}

#[test]
fn antipodal_swap_on_a_circle() {
    let mut text =
        String::from("[workspace]\nwidth = 20.0\nheight = 20.0\nboundary = \"circle\"\n");
    let n = 12;
    for k in 0..n {
        let a = std::f64::consts::TAU * k as f64 / n as f64;
        let (x, y) = (10.0 + 8.0 * a.cos(), 10.0 + 8.0 * a.sin());
        let (gx, gy) = (20.0 - x, 20.0 - y);
        text += &format!("[[robots]]\nname = \"r{k}\"\nstart = [{x}, {y}]\ngoal = [{gx}, {gy}]\n");
    }
    let sc = scenario(&text);
    let (run, v) = run(&sc);
    assert_success(&sc, &run, &v);
}

/// A one-lane corridor (y = 2) with one bay above it at x = 10..11, and two robots sent to
/// each other's ends.
fn corridor_with_one_bay(method: &str, max_steps: u32) -> String {
    format!(
        r#"
[workspace]
width = 21.0
height = 5.0
spherical = false
[[obstacles]]
rect = {{ min = [0.0, 0.0], max = [21.0, 1.5] }}
[[obstacles]]
rect = {{ min = [0.0, 2.5], max = [9.5, 5.0] }}
[[obstacles]]
rect = {{ min = [11.5, 2.5], max = [21.0, 5.0] }}
[[robots]]
name = "east"
start = [1.0, 2.0]
goal = [20.0, 2.0]
[[robots]]
name = "west"
start = [20.0, 2.0]
goal = [1.0, 2.0]
[sim]
max_steps = {max_steps}
method = "{method}"
"#
    )
}

/// The single-lane corridor with one bay: the two robots meet head-on, so one of them must step
/// into the bay and let the other pass, or they deadlock (which the paper says cannot happen).
#[test]
fn corridor_with_one_bay_resolves_head_on_deadlock() {
    let sc = scenario(&corridor_with_one_bay("catswarm", 400));
    let (run, v) = run(&sc);
    assert_success(&sc, &run, &v);
    let bay = |p: &Point| p.y > 2.5;
    assert!(
        run.robots.iter().any(|r| r.positions.iter().any(bay)),
        "one robot should have used the bay"
    );
}

/// A robot already on its goal steps aside from a block heading for it and comes back.
#[test]
fn robot_at_goal_dodges_a_block_and_returns() {
    let sc = scenario(
        r#"
[workspace]
width = 12.0
height = 12.0
[[moving_obstacles]]
name = "M"
center = [5.0, 10.5]
size = [1.0, 1.0]
velocity = [0.0, -1.0]
[[robots]]
name = "parked"
start = [5.0, 5.0]
goal = [5.0, 5.0]
[[robots]]
name = "traveller"
start = [1.0, 1.0]
goal = [11.0, 11.0]
[sim]
max_steps = 300
"#,
    );
    let (run, v) = run(&sc);
    assert_success(&sc, &run, &v);
    let parked = &run.robots[0];
    let goal = Point::new(5.0, 5.0);
    assert!(
        parked.positions.iter().any(|p| p.distance(goal) > 0.5),
        "the parked robot should have stepped aside"
    );
    assert!(parked.positions.last().unwrap().distance(goal) < 1e-9);
    // The block really passed over the goal while the robot was away.
    let over_goal = run.blocks[0].iter().any(|c| c.distance(goal) < 0.6);
    assert!(over_goal, "the block should sweep the goal");
}

#[test]
fn paths_swept_by_blocks_stay_clear() {
    let sc = scenario(
        r#"
seed = 7
[workspace]
width = 16.0
height = 16.0
[[moving_obstacles]]
name = "V"
center = [8.0, 2.0]
velocity = [0.0, 1.0]
[[moving_obstacles]]
name = "H"
center = [2.0, 8.5]
velocity = [1.0, 0.0]
[[moving_obstacles]]
name = "D"
center = [12.5, 12.5]
velocity = [-1.0, -1.0]
[[robots]]
name = "a"
start = [1.0, 4.0]
goal = [15.0, 12.0]
[[robots]]
name = "b"
start = [15.0, 4.0]
goal = [1.0, 12.0]
[[robots]]
name = "c"
start = [4.0, 15.0]
goal = [12.0, 1.0]
[[robots]]
name = "d"
start = [12.0, 15.0]
goal = [4.0, 1.0]
[sim]
max_steps = 500
"#,
    );
    let (run, v) = run(&sc);
    assert_success(&sc, &run, &v);
}

/// Every random choice comes from the scenario's seed: the same seed gives the same tracks,
/// modes and blocks, and another seed (2) drives the paper's robots differently.
#[test]
fn same_seed_gives_the_same_run_and_seed_2_another() {
    let sc = Scenario::paper();
    let (a, _) = run(&sc);
    let (b, _) = run(&sc);
    assert_eq!(a.robots, b.robots);
    assert_eq!(a.blocks, b.blocks);
    let modes = |r: &Run| {
        r.robots
            .iter()
            .map(|t| t.modes.clone())
            .collect::<Vec<Vec<Mode>>>()
    };
    assert_eq!(modes(&a), modes(&b));
    let mut other = sc.clone();
    other.seed = 2;
    let (c, _) = run(&other);
    assert_ne!(a.robots, c.robots, "seed 2 gives the same tracks as seed 1");
}

/// The lazy, heuristic-guided distance-to-goal field must give exactly the eager Dijkstra's
/// lengths (the oracle in `astar::distance_field`), whichever node is asked first.
#[test]
fn lazy_goal_field_equals_eager_dijkstra_on_maps() {
    use catswarm_core::offline::astar::distance_field;
    use catswarm_core::online::navigate::GoalField;
    for (map, scen) in [
        ("maze-32-32-2.map", "maze-32-32-2-random-1.scen"),
        ("room-32-32-4.map", "room-32-32-4-random-1.scen"),
    ] {
        let sc = crate::suite::common::map_scenario(map, scen, 6);
        let ws = Workspace::new(&sc.world);
        for r in &sc.robots {
            let eager = distance_field(&ws, ws.nearest_node(r.goal));
            let lazy = GoalField::toward(&ws, r.goal, r.start).expect("goal on a free cell");
            // Ask in an order unrelated to the search's: far corner first, then every node.
            for n in (0..ws.len()).rev() {
                let (a, b) = (eager.data[n] as f64, lazy.dist(&ws, n));
                assert!(
                    a == b || (a - b).abs() < 1e-3,
                    "{map} node {n}: eager {a} lazy {b}"
                );
            }
            let route = lazy.route(&ws, r.start).expect("a route");
            let len: f64 = route.windows(2).map(|w| w[0].distance(w[1])).sum();
            assert!((len - eager.data[ws.nearest_node(r.start)] as f64).abs() < 1e-3);
            assert!(route.windows(2).all(|w| ws.segment_free(w[0], w[1])));
        }
    }
}

/// A robot parked on its goal in the middle of a dead-end corridor, and another whose goal is the
/// corridor's end: the parked robot must leave the corridor entirely, let the other in and come
/// back. No single robot's plan does that; the pair's joint replan does.
#[test]
fn goal_in_a_dead_end_corridor_is_reached_past_a_parked_robot() {
    let sc = scenario(
        r#"
[workspace]
width = 14.0
height = 7.0
spherical = false
[[obstacles]]
rect = { min = [5.5, 0.0], max = [14.0, 2.5] }
[[obstacles]]
rect = { min = [5.5, 3.5], max = [14.0, 7.0] }
[[robots]]
name = "parked"
start = [9.0, 3.0]
goal = [9.0, 3.0]
[[robots]]
name = "deep"
start = [1.0, 3.0]
goal = [13.0, 3.0]
[sim]
max_steps = 400
"#,
    );
    let (run, v) = run(&sc);
    assert_success(&sc, &run, &v);
    // The parked robot really left the corridor (x < 5.5) to make way.
    assert!(run.robots[0].positions.iter().any(|p| p.x < 5.5));
    assert!(run.deadlocks_resolved >= 1);
}

/// A block shuttles up and down a short lane across the robot's way, back within the robots'
/// foresight every few steps: waiting for the lane to be clear for the whole foresight would
/// stop the robot for good, so it crosses when it can still get clear of the block.
#[test]
fn robot_crosses_a_lane_a_block_sweeps_every_few_steps() {
    let sc = scenario(
        r#"
[workspace]
width = 10.0
height = 7.0
[[moving_obstacles]]
name = "M"
center = [5.0, 0.5]
size = [1.0, 1.0]
velocity = [0.0, 1.0]
[[robots]]
name = "r"
start = [1.0, 3.0]
goal = [9.0, 3.0]
[sim]
max_steps = 300
"#,
    );
    let (run, v) = run(&sc);
    assert_success(&sc, &run, &v);
}

/// The single-lane corridor with one bay under the paper's method: with SPC (staying among the
/// seek candidates, which the paper never sets) the two robots can stay face to face for good
/// (safely), which is what catswarm's deadlock handling is for; as the paper writes it (no SPC) a
/// robot in seek mode must move, and the pair gets past by chance through the bay.
#[test]
fn paper_method_with_spc_can_stay_stuck_in_the_corridor_that_catswarm_clears() {
    let text = corridor_with_one_bay("paper", 300);
    let mut stuck = 0;
    for seed in 1..=5 {
        let mut exact = scenario(&text);
        exact.seed = seed;
        let (_, v) = run(&exact);
        assert!(v.violations.is_empty(), "seed {seed}: {:?}", v.violations);
        assert!(
            v.reached.iter().all(|&r| r),
            "seed {seed}: the paper's method as written gets past"
        );
        let mut spc = scenario(&text.replace("[sim]", "[csa]\nspc = true\n[sim]"));
        spc.seed = seed;
        let (run_p, v_p) = run(&spc);
        assert!(
            v_p.violations.is_empty(),
            "paper mode must still be safe: {:?}",
            v_p.violations
        );
        assert_eq!(run_p.deadlocks_resolved, 0);
        stuck += usize::from(v_p.reached.iter().any(|r| !r));
    }
    assert!(stuck > 0, "with SPC some seed was expected to stay stuck");
    let ours = scenario(&corridor_with_one_bay("catswarm", 300));
    let (run_c, v_c) = run(&ours);
    assert_success(&ours, &run_c, &v_c);
}

/// Issue 11's corridor: a 12 x 5 rect with one free row at y = 2.5; A and B must swap ends and
/// cannot pass each other.
fn corridor(method: &str) -> Scenario {
    scenario(&format!(
        "name = \"corridor-{method}\"\n[workspace]\nwidth = 12.0\nheight = 5.0\nspherical = false\n\
         [[obstacles]]\nrect = {{ min = [0.0, 0.0], max = [12.0, 2.0] }}\n\
         [[obstacles]]\nrect = {{ min = [0.0, 3.0], max = [12.0, 5.0] }}\n\
         [[robots]]\nname = \"A\"\nstart = [2.0, 2.5]\ngoal = [9.0, 2.5]\n\
         [[robots]]\nname = \"B\"\nstart = [9.0, 2.5]\ngoal = [2.0, 2.5]\n\
         [sim]\nmethod = \"{method}\"\n"
    ))
}

#[test]
fn a_robot_off_its_goal_is_never_in_mode_arrived() {
    for method in ["catswarm", "reactive", "paper"] {
        let sc = corridor(method);
        let (run, _) = run(&sc);
        for (r, track) in sc.robots.iter().zip(&run.robots) {
            for (t, (p, m)) in track.positions.iter().zip(&track.modes).enumerate() {
                assert!(
                    *m != Mode::Arrived || p.distance(r.goal) <= 1e-6,
                    "{method}: {} in mode arrived at {p:?}, step {t}",
                    r.name
                );
            }
        }
    }
}

#[test]
fn a_deadlocked_corridor_ends_when_nothing_can_change_and_says_why() {
    use catswarm_core::run::End;
    for method in ["catswarm", "reactive", "paper"] {
        let sc = corridor(method);
        let (run, v) = run(&sc);
        assert!(v.violations.is_empty(), "{method}: {:?}", v.violations);
        assert_eq!(run.end, End::Settled, "{method}");
        assert!(
            run.steps < 2 * catswarm_core::online::SETTLE_STEPS + 100,
            "{method}: {} steps",
            run.steps
        );
        // The paper's method may let one push the other past its goal and get home; whoever
        // is not home is held by the other.
        assert!(run.why.iter().any(Option::is_some), "{method}");
        for (i, other) in [(0, "B"), (1, "A")] {
            if let Some(why) = run.why[i].as_deref() {
                assert!(
                    why.starts_with(&format!("cannot pass {other}"))
                        && why.contains("one-cell corridor"),
                    "{method}: {why}"
                );
            }
        }
    }
}
