//! `report.json`'s numbers from a run built by hand: arrival steps, makespan and sum of costs
//! by the contract's definitions.

use catswarm_core::report::{RunReport, Timings};
use catswarm_core::run::{Mode, RobotTrack, Run};
use catswarm_core::scenario::{Format, Scenario, Source};
use catswarm_core::verify::{verify, Trajectories};
use catswarm_core::Point;

fn track(points: &[(f64, f64)]) -> RobotTrack {
    let positions: Vec<Point> = points.iter().map(|&(x, y)| Point::new(x, y)).collect();
    let mut modes = vec![Mode::Path; positions.len()];
    modes[0] = Mode::Start;
    RobotTrack {
        positions,
        modes,
        ..RobotTrack::default()
    }
}

/// A reaches its goal (3, 1) at step 2, leaves it at step 3 and is back at step 5 to stay: its
/// arrival is 5, not 2. B starts on its goal and never moves: 0. C never arrives: no arrival,
/// so no makespan, and the sum of costs counts A and B only.
#[test]
fn arrival_step_is_the_first_step_from_which_the_robot_stays_on_its_goal() {
    let text = "[workspace]\nwidth = 10.0\nheight = 10.0\n\
        [[robots]]\nname = \"A\"\nstart = [1.0, 1.0]\ngoal = [3.0, 1.0]\n\
        [[robots]]\nname = \"B\"\nstart = [8.0, 8.0]\ngoal = [8.0, 8.0]\n\
        [[robots]]\nname = \"C\"\nstart = [1.0, 8.0]\ngoal = [5.0, 8.0]\n";
    let src = Source {
        path: "r.toml",
        stem: "r",
        text,
        format: Format::Toml,
    };
    let sc = Scenario::load(src, &mut |n| Err(format!("no file {n}"))).unwrap();
    let a = [
        (1.0, 1.0),
        (2.0, 1.0),
        (3.0, 1.0),
        (3.0, 2.0),
        (3.0, 2.0),
        (3.0, 1.0),
        (3.0, 1.0),
    ];
    let c = [
        (1.0, 8.0),
        (2.0, 8.0),
        (3.0, 8.0),
        (3.0, 8.0),
        (3.0, 8.0),
        (3.0, 8.0),
        (3.0, 8.0),
    ];
    let run = Run {
        steps: 6,
        robots: vec![track(&a), track(&[(8.0, 8.0); 7]), track(&c)],
        ..Run::default()
    };
    let t = Trajectories {
        robots: run.robots.iter().map(|r| r.positions.clone()).collect(),
        blocks: vec![],
    };
    let verdict = verify(&sc, &t);
    assert!(verdict.violations.is_empty(), "{:?}", verdict.violations);
    let report = RunReport::new(&sc, &[], &run, &verdict, Timings::default());
    let arrivals: Vec<Option<usize>> = report.robots.iter().map(|r| r.arrival_step).collect();
    assert_eq!(arrivals, [Some(5), Some(0), None]);
    assert_eq!(report.summary.makespan, None);
    assert_eq!(report.summary.sum_of_costs, 5);
    assert_eq!(report.summary.reached, 2);
    assert!(!report.success());
}

/// `summary.planner` names what moved the robots: the paper's demo is moved by the cat swarm
/// layer alone (named after the paper's method, not after `method = "reactive"`), a static grid
/// map by the fleet's joint plan alone; the steps of each add up to the run's.
#[test]
fn summary_planner_names_the_cat_swarm_layer_and_the_joint_plan() {
    let paper = crate::common::scenario(include_str!("../../../scenarios/paper.toml"));
    let grid = crate::common::on_map("random-32-32-10", 30, 4, 0.7, "catswarm");
    for (sc, planner) in [(paper, "cat-swarm"), (grid, "joint-plan")] {
        let (run, verdict) = crate::common::run(&sc);
        assert!(verdict.violations.is_empty());
        let by = run.planned_by;
        assert_eq!(by.as_str(), planner);
        assert_eq!(by.joint + by.partial + by.reactive, run.steps, "{planner}");
    }
}

/// `joint_plan.first_plan` names the planner of the fleet's first plan: the search under MAPF's
/// rule at separation 0.7, and in warehouse aisles at 1.0 a plan under MAPF's rule run by
/// delays (issue 10, session 10: there the delayed plan is the cheaper).
#[test]
fn joint_plan_names_the_planner_of_its_first_plan() {
    for (map, robots, sep, first) in [
        ("random-32-32-10", 30, 0.7, "search"),
        ("warehouse-10-20-10-2-1", 100, 1.0, "delays"),
    ] {
        let sc = crate::common::on_map(map, robots, 4, sep, "catswarm");
        let (run, verdict) = crate::common::run(&sc);
        assert!(verdict.violations.is_empty(), "{map}");
        let report = RunReport::new(&sc, &[], &run, &verdict, Timings::default());
        let j = report.joint_plan.expect("a joint plan");
        assert_eq!(j.first_plan, first, "{map} at {sep}");
    }
}
