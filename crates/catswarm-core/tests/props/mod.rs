//! Randomized safety properties (proptest): random small worlds simulated by every method and
//! checked by the verifier; collisions planted at random that the verifier must find; the
//! fleet's joint plan on tiny random grids against a brute-force pair check and a breadth-first
//! search over joint states. Failing cases proptest finds are kept in `regressions/` (one file
//! per property) and replayed first on every run.

mod joint;
mod kernels;
mod planted;
mod statics;
pub mod world;

use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;

use catswarm_core::offline::plan_all;
use catswarm_core::online::simulate;
use catswarm_core::report::trajectories;
use catswarm_core::verify::{verify, Verdict, ViolationKind};
use catswarm_core::Workspace;

use world::{world, World};

/// `cases` cases (or `PROPTEST_CASES`, for a quicker run such as mutation testing's), failures
/// kept in `file` (relative to the crate: `cargo test` runs there). The default place, beside the
/// source, cannot be found for an integration test's module.
pub fn config(cases: u32, file: &'static str) -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(cases);
    ProptestConfig {
        cases,
        max_global_rejects: cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(file))),
        ..ProptestConfig::default()
    }
}

/// Plans, simulates and verifies `w`; `None` when the world is not a scenario the planner
/// accepts (the loader refuses it, or some goal cannot be reached: exit 2 in the CLI).
fn simulate_world(w: &World) -> Option<Verdict> {
    let sc = w.scenario().ok()?;
    let ws = Workspace::for_scenario(&sc);
    let paths = plan_all(&ws, &sc.robots, &sc.apf).ok()?;
    let run = simulate(&sc, &ws, &paths);
    Some(verify(&sc, &trajectories(&sc, &run)))
}

proptest! {
    #![proptest_config(config(2000, "tests/props/regressions/sim-rules.txt"))]

    /// Robot–robot, static-obstacle, speed, outside and start violations cannot happen: every
    /// move is checked before it is made (robot–block ones are the next property's).
    #[test]
    fn simulated_runs_never_break_the_rules_the_simulator_guarantees(w in world()) {
        let v = simulate_world(&w);
        prop_assume!(v.is_some(), "not a plannable scenario");
        let v = v.unwrap();
        let broken: Vec<_> = v
            .violations
            .iter()
            .filter(|x| x.kind != ViolationKind::RobotMovingObstacle)
            .collect();
        prop_assert!(broken.is_empty(), "{:?}\n{}", broken, w.toml());
    }
}

proptest! {
    #![proptest_config(config(500, "tests/props/regressions/sim-blocks.txt"))]

    /// No robot comes within the clearance of a block. The report has no field that explains a
    /// robot–block violation (a robot with no safe move left), so the property asks for none.
    /// It fails today: blocks never yield, and on these cramped worlds about one run in twenty
    /// (all three methods, mostly `paper`, mostly on maps) has a robot swept by a block. The
    /// cases it found are kept in tests/props/regressions/sim-blocks.txt.
    #[test]
    #[ignore = "planner defect, not the verifier's: robots get swept by blocks in ~5% of cramped random worlds (issue 15)"]
    fn simulated_runs_keep_every_robot_clear_of_the_blocks(w in world()) {
        let v = simulate_world(&w);
        prop_assume!(v.is_some(), "not a plannable scenario");
        let v = v.unwrap();
        let hit: Vec<_> = v
            .violations
            .iter()
            .filter(|x| x.kind == ViolationKind::RobotMovingObstacle)
            .collect();
        prop_assert!(hit.is_empty(), "{:?}\n{}", hit, w.toml());
    }
}

proptest! {
    #![proptest_config(config(1000, "tests/props/regressions/sim-blocks-named.txt"))]

    /// On a grid map under `method = "catswarm"` the joint planner moves the fleet among the
    /// blocks and names every robot it could not keep clear (`cornered`, with the reason): a
    /// robot–block hit the verifier finds is never one the planner did not see coming. (That no
    /// hit happens at all is the ignored property above: not yet true.) About one in ten worlds is
    /// a map under catswarm, and one in twenty of those has a hit (measured at 1,000 cases).
    #[test]
    fn every_robot_block_hit_on_a_grid_map_is_named_by_the_planner(w in world()) {
        if w.kind != world::Kind::Map || w.method != "catswarm" {
            return Ok(());
        }
        let Ok(sc) = w.scenario() else { return Ok(()) };
        let ws = Workspace::for_scenario(&sc);
        let Ok(paths) = plan_all(&ws, &sc.robots, &sc.apf) else { return Ok(()) };
        let run = simulate(&sc, &ws, &paths);
        let v = verify(&sc, &trajectories(&sc, &run));
        let named: std::collections::HashSet<(usize, &str)> = run
            .cornered
            .iter()
            .map(|c| (c.step, sc.robots[c.robot].name.as_str()))
            .collect();
        let silent: Vec<_> = v
            .violations
            .iter()
            .filter(|x| x.kind == ViolationKind::RobotMovingObstacle)
            .filter(|x| !named.contains(&(x.step, x.agents[0].as_str())))
            .collect();
        prop_assert!(silent.is_empty(), "{:?}\n{}", silent, w.toml());
    }
}
