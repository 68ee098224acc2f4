//! Every robot–block collision explained (issue 9, item 6): a collision is a defect unless no
//! plan could have avoided it. Here a block drives down a dead end where two robots stand (R1 on
//! its goal at the closed end, R2 in front of it, bound past the block): neither can get out of
//! its way. Every hit must be named in the report; R1's as `surrounded`, and each such claim must
//! be true by brute force (every move open to the robot, staying too, comes within the
//! clearance). (R2 is named `crowded`: its one clear move was onto R1's node, R1 could not make
//! way; it then slips past the block behind it and reaches its goal.)

use catswarm_core::bench::farthest_goal;
use catswarm_core::offline::plan_all;
use catswarm_core::online::obstacles::robot_block_distance;
use catswarm_core::online::{doomed_at_start, simulate};
use catswarm_core::report::{self, RunReport, Timings};
use catswarm_core::verify::verify;
use catswarm_core::Workspace;

/// A dead end one cell wide, closed at the bottom (y = 6): M1 comes down from y = 2 and bounces
/// back off the end.
const MAP: &str = "type octile\nheight 8\nwidth 3\nmap\n@@@\n@.@\n@.@\n@.@\n@.@\n@.@\n@.@\n@@@\n";

fn dead_end(sep: f64) -> catswarm_core::Scenario {
    let text = format!(
        "seed = 1\n[workspace]\nmap = \"map.map\"\n[sim]\nrobot_separation = {sep:?}\nmax_steps = 12\n\
         [[robots]]\nname = \"R1\"\nstart = [1.0, 6.0]\ngoal = [1.0, 6.0]\n\
         [[robots]]\nname = \"R2\"\nstart = [1.0, 5.0]\ngoal = [1.0, 1.0]\n\
         [[moving_obstacles]]\nname = \"M1\"\ncenter = [1.0, 2.0]\nsize = [1.0, 1.0]\nvelocity = [0.0, 1.0]\n"
    );
    crate::common::load(&text, &[("map.map", MAP)])
}

#[test]
fn a_block_driving_into_a_dead_end_hits_robots_the_report_names_surrounded_truly() {
    for sep in [0.7, 1.0] {
        let sc = dead_end(sep);
        let ws = Workspace::for_scenario(&sc);
        let paths = plan_all(&ws, &sc.robots, &sc.apf).unwrap();
        let run = simulate(&sc, &ws, &paths);
        let verdict = verify(&sc, &report::trajectories(&sc, &run));
        let rep = RunReport::new(&sc, &paths, &run, &verdict, Timings::default());
        let hits: Vec<_> = verdict
            .violations
            .iter()
            .filter(|v| v.kind.as_str() == "robot-moving-obstacle")
            .collect();
        assert!(!hits.is_empty(), "sep {sep}: the block must hit someone");
        // Every collision carries a reason; R1, at the closed end, had no move clear.
        for v in &hits {
            let named = rep
                .cornered
                .iter()
                .find(|c| c.step == v.step && c.robot == v.agents[0])
                .unwrap_or_else(|| panic!("sep {sep}, step {}: {} not named", v.step, v.agents[0]));
            if v.agents[0] == "R1" {
                assert!(named.reason.starts_with("surrounded"), "{}", named.reason);
            }
        }
        assert!(hits.iter().any(|v| v.agents[0] == "R1"));
        // Every `surrounded` claim holds: from where the robot stood, each neighbour and
        // staying comes within the clearance of the block over that step.
        let clear = sc.sim.obstacle_clearance;
        let half = catswarm_core::Point::new(0.5, 0.5);
        for c in rep
            .cornered
            .iter()
            .filter(|c| c.reason.starts_with("surrounded"))
        {
            let i = sc.robots.iter().position(|r| r.name == c.robot).unwrap();
            let p = run.robots[i].positions[c.step - 1];
            let n = ws.node_at(p).expect("on a node");
            let (b0, b1) = (run.blocks[0][c.step - 1], run.blocks[0][c.step]);
            for m in ws.neighbors(n).map(|(m, _)| m).chain([n]) {
                let q = ws.node_point(m);
                let d = robot_block_distance(p, q, b0, b1, half);
                assert!(
                    d < clear + 1e-6,
                    "sep {sep}, step {}: {p:?}->{q:?} is clear ({d})",
                    c.step
                );
            }
        }
    }
}

/// A two-cell dead end (rows 4–5, x = 12..20) off a junction, cut from maze-32-32-2: M1
/// bounces through the junction and sweeps the dead end to its closed end and back, every few
/// dozen steps. R1–R3 wait on their goals inside it while R4 crosses the map, so the three must
/// leave together, before the block comes, and come back after it.
const TRAP: &str = "type octile\nheight 10\nwidth 22\nmap\n\
@@@@@@@@@@@@@@@@@@@@@@\n@..@..@..............@\n@..@..@..............@\n@..@..@..@@@@@@@@@@@@@\n\
@.....@..............@\n@.....@..............@\n@..@@@@@@@..@@@@@@@@@@\n@...........@........@\n\
@...........@........@\n@@@@@@@@@@@@@@@@@@@@@@\n";

/// Main before session 7 let R1–R3 wait on their goals until each could just get out alone, and
/// R1 was caught behind the others (6 hits, `surrounded`): a trap that three robots share is
/// not a lone robot's. Now they get their escapes planned together, early enough.
#[test]
fn robots_that_share_a_dead_end_a_block_sweeps_leave_it_together_and_are_never_hit() {
    let mut text = String::from(
        "seed = 1\n[workspace]\nmap = \"trap.map\"\n[sim]\nrobot_separation = 0.7\nmax_steps = 300\n",
    );
    for (name, x) in [("R1", 16), ("R2", 14), ("R3", 18)] {
        text +=
            &format!("[[robots]]\nname = \"{name}\"\nstart = [{x}.0, 4.0]\ngoal = [{x}.0, 4.0]\n");
    }
    text += "[[robots]]\nname = \"R4\"\nstart = [1.0, 8.0]\ngoal = [20.0, 1.0]\n\
             [[moving_obstacles]]\nname = \"M1\"\ncenter = [5.0, 7.0]\nsize = [1.0, 1.0]\n\
             velocity = [-1.0, -1.0]\n";
    let sc = crate::common::load(&text, &[("trap.map", TRAP)]);
    let (run, verdict) = crate::common::run(&sc);
    assert!(
        verdict.violations.is_empty(),
        "{:?}",
        verdict
            .violations
            .iter()
            .map(|v| (v.step, v.agents.clone()))
            .collect::<Vec<_>>()
    );
    let home = run
        .robots
        .iter()
        .zip(&sc.robots)
        .all(|(r, b)| r.positions.last() == Some(&b.goal));
    assert!(home, "every robot home");
}

/// The dead end above with a one-cell niche beside it at y = 5: one robot can wait there while
/// the block drives past to the closed end and back; two cannot.
const NICHE: &str =
    "type octile\nheight 8\nwidth 4\nmap\n@@@@\n@.@@\n@.@@\n@.@@\n@.@@\n@..@\n@.@@\n@@@@\n";

/// Issue 9, item 6: a hit is reported `unavoidable` when even the robot alone on the grid could
/// not have kept clear of the block by then (the blocks' whole motion, known after the run), and
/// only then. In the dead end R1's first hit, at its closed end, is forced; beside the niche
/// one of the two robots is hit (they share one hiding place), but either alone could have
/// hidden there in time, so no hit of theirs is called unavoidable: such a hit is the crowd's,
/// not proven, and counts as a defect.
#[test]
fn a_hit_is_reported_unavoidable_only_when_the_robot_alone_could_not_have_kept_clear() {
    let unavoidable = |rep: &RunReport, who: &str| {
        rep.cornered
            .iter()
            .filter(|c| c.robot == who)
            .map(|c| c.unavoidable.clone())
            .collect::<Vec<_>>()
    };
    for sep in [0.7, 1.0] {
        let sc = dead_end(sep);
        let (run, verdict) = crate::common::run(&sc);
        let paths = plan_all(&Workspace::for_scenario(&sc), &sc.robots, &sc.apf).unwrap();
        let rep = RunReport::new(&sc, &paths, &run, &verdict, Timings::default());
        // R1's first hit is forced; a second, as it stays while the block fills the end, is
        // not: alone it could have crossed the block's path at the cost of that one hit.
        let r1 = unavoidable(&rep, "R1");
        let first = r1.first().cloned().flatten();
        let first = first.unwrap_or_else(|| panic!("sep {sep}: R1 {r1:?}"));
        assert!(
            first.starts_with("unavoidable: even alone on the grid"),
            "{first}"
        );
        assert!(first.contains("at 1 of the steps"), "{first}");
        assert_eq!(r1.iter().flatten().count(), 1, "sep {sep}: {r1:?}");
    }
    let text = "seed = 1\n[workspace]\nmap = \"niche.map\"\n[sim]\nmax_steps = 12\n\
         [[robots]]\nname = \"R1\"\nstart = [1.0, 6.0]\ngoal = [1.0, 6.0]\n\
         [[robots]]\nname = \"R2\"\nstart = [1.0, 5.0]\ngoal = [1.0, 1.0]\n\
         [[moving_obstacles]]\nname = \"M1\"\ncenter = [1.0, 1.0]\nsize = [1.0, 1.0]\nvelocity = [0.0, 1.0]\n";
    let sc = crate::common::load(text, &[("niche.map", NICHE)]);
    let (run, verdict) = crate::common::run(&sc);
    let paths = plan_all(&Workspace::for_scenario(&sc), &sc.robots, &sc.apf).unwrap();
    let rep = RunReport::new(&sc, &paths, &run, &verdict, Timings::default());
    let hits = verdict
        .violations
        .iter()
        .filter(|v| v.kind.as_str() == "robot-moving-obstacle")
        .count();
    assert!(hits > 0, "two robots, one niche: one is hit");
    assert!(!rep.cornered.is_empty());
    for who in ["R1", "R2"] {
        assert!(
            unavoidable(&rep, who).iter().all(Option::is_none),
            "{who}: {:?}",
            rep.cornered
        );
    }
}

/// The bench's placement test (issue 9): a robot that no path keeps clear of the blocks from
/// its start, alone on the grid, over the steps every run has (until the farthest robot could be
/// home), is doomed there; one that alone could hide in time is not. In the dead end R1, at its
/// closed end, is doomed (its first hit is the one the report proves unavoidable above), but not
/// over a single step (the block is still four cells away); beside the niche neither robot is,
/// though together one of them is hit.
#[test]
fn a_robot_is_doomed_at_its_start_only_when_no_path_alone_keeps_clear() {
    let sc = dead_end(0.7);
    let ws = Workspace::for_scenario(&sc);
    let steps = farthest_goal(&ws, &sc.robots);
    let doomed = doomed_at_start(&sc, &ws, steps);
    assert!(
        doomed.contains(&0),
        "over {steps} steps: R1 doomed, {doomed:?}"
    );
    assert_eq!(doomed_at_start(&sc, &ws, 1), Vec::<usize>::new());
    let text = "seed = 1\n[workspace]\nmap = \"niche.map\"\n[sim]\nmax_steps = 12\n\
         [[robots]]\nname = \"R1\"\nstart = [1.0, 6.0]\ngoal = [1.0, 6.0]\n\
         [[robots]]\nname = \"R2\"\nstart = [1.0, 5.0]\ngoal = [1.0, 1.0]\n\
         [[moving_obstacles]]\nname = \"M1\"\ncenter = [1.0, 1.0]\nsize = [1.0, 1.0]\nvelocity = [0.0, 1.0]\n";
    let sc = crate::common::load(text, &[("niche.map", NICHE)]);
    let ws = Workspace::for_scenario(&sc);
    assert_eq!(doomed_at_start(&sc, &ws, usize::MAX), Vec::<usize>::new());
}
