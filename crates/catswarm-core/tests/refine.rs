//! The grid planner's refinement (`Fleet::refine`, large-neighbourhood search) and its
//! Monte-Carlo draws: never a dearer plan, always a safe one, the same for the same seed.

use catswarm_core::geometry::closest_approach;
use catswarm_core::lacam::{cost, Budget, Fleet, Outcome, Refine};
use catswarm_core::scenario::Scenario;
use catswarm_core::workspace::Node;
use catswarm_core::Workspace;

use crate::common::{nodes, run};

/// The first `robots` agents of `{map}-random-1.scen` on `{map}.map`, catswarm's method.
fn on_map(map: &str, robots: usize, moves: u8, sep: f64) -> Scenario {
    crate::common::on_map(map, robots, moves, sep, "catswarm")
}

const BUDGET: Budget = Budget {
    robot_moves: 50_000_000,
    retries: 0,
    deadline: None,
};

fn first_plan(fleet: &Fleet<'_>, starts: &[Node], seed: u64) -> Vec<Vec<Node>> {
    match fleet.solve(starts, seed, BUDGET).0 {
        Outcome::Solved(plan) => plan,
        other => panic!("{other:?}"),
    }
}

/// Every move a grid edge or a wait, and no two robots closer than `sep` at any instant.
fn assert_safe(ws: &Workspace, plan: &[Vec<Node>], sep: f64) {
    for (t, w) in plan.windows(2).enumerate() {
        let (a, b) = (&w[0], &w[1]);
        for i in 0..a.len() {
            assert!(a[i] == b[i] || ws.neighbors(a[i]).any(|(m, _)| m == b[i]));
            for j in i + 1..a.len() {
                let p = |v: Node| ws.node_point(v);
                let d = closest_approach(p(a[i]), p(b[i]), p(a[j]), p(b[j]));
                assert!(d >= sep - 1e-9, "step {}: {i} and {j} at {d}", t + 1);
            }
        }
    }
}

#[test]
fn refinement_lowers_the_sum_of_costs_and_keeps_the_rule_at_both_widths() {
    for (moves, sep) in [(4, 0.7), (4, 1.0), (8, 0.7)] {
        let sc = on_map("random-32-32-10", 120, moves, sep);
        let ws = Workspace::for_scenario(&sc);
        let (starts, goals) = nodes(&ws, &sc);
        let fleet = Fleet::new(&ws, &goals, sep);
        let plan = first_plan(&fleet, &starts, 1);
        let before = cost(&plan, &goals);
        let budget = Refine {
            expansions: 300_000,
            stop: None,
        };
        let (better, info) = fleet.refine(plan, 1, budget);
        let after = cost(&better, &goals);
        assert_eq!((info.first_cost, info.cost), (before, after));
        // At separation 1.0 the first plan's paths are long and a small budget may find no
        // cheaper neighbourhood; never a dearer plan.
        assert!(after <= before);
        if sep < 1.0 {
            assert!(
                after < before,
                "moves {moves}, sep {sep}: {before} -> {after}"
            );
        }
        assert_eq!(better.first().map(Vec::as_slice), Some(&starts[..]));
        assert_eq!(better.last().map(Vec::as_slice), Some(&goals[..]));
        assert_safe(&ws, &better, sep);
    }
}

#[test]
fn refinement_is_the_same_for_the_same_seed() {
    let sc = on_map("room-32-32-4", 60, 4, 0.7);
    let ws = Workspace::for_scenario(&sc);
    let (starts, goals) = nodes(&ws, &sc);
    let fleet = Fleet::new(&ws, &goals, 0.7).with_draws(3);
    let budget = Refine {
        expansions: 100_000,
        stop: None,
    };
    let refined = |seed| fleet.refine(first_plan(&fleet, &starts, seed), seed, budget);
    assert_eq!(refined(2), refined(2));
}

/// Each of k draws comes from the search's own generator, so the first equals the one draw of a
/// search with k = 1: the cheapest of k is never dearer at the first step.
#[test]
fn more_draws_never_make_the_first_step_dearer() {
    let sc = on_map("random-32-32-10", 150, 4, 0.7);
    let ws = Workspace::for_scenario(&sc);
    let (starts, goals) = nodes(&ws, &sc);
    let step = |k| {
        let fleet = Fleet::new(&ws, &goals, 0.7).with_draws(k);
        let plan = first_plan(&fleet, &starts, 5);
        fleet.step_cost(&plan[0], &plan[1])
    };
    let one = step(1);
    for k in [2, 4, 8] {
        assert!(step(k) <= one, "{k} draws: {} > {one}", step(k));
    }
}

/// The first solution a solve reports is its first search's plan (the one a solve without
/// retries returns), found before the retries; the plan it returns is never dearer.
#[test]
fn the_first_solution_is_the_first_search_before_its_retries() {
    let sc = on_map("random-32-32-10", 100, 4, 0.7);
    let ws = Workspace::for_scenario(&sc);
    let (starts, goals) = nodes(&ws, &sc);
    let fleet = Fleet::new(&ws, &goals, 0.7);
    let began = std::time::Instant::now();
    let with = Budget {
        retries: 8,
        ..BUDGET
    };
    let (outcome, _, _, found) = fleet.solve_timed(&starts, 5, with);
    let Outcome::Solved(best) = outcome else {
        panic!("{outcome:?}")
    };
    let found = found.expect("a first plan at separation 0.7");
    assert_eq!(found.cost, cost(&first_plan(&fleet, &starts, 5), &goals));
    assert!(cost(&best, &goals) <= found.cost);
    assert!(found.at >= began && found.at <= std::time::Instant::now());
}

/// The refined plan as the run follows it: every robot home, the verifier finds nothing, and
/// the report's figures agree with the plan's.
#[test]
fn a_run_follows_the_refined_plan_and_verifies() {
    let sc = on_map("random-32-32-10", 100, 4, 0.7);
    let (run, v) = run(&sc);
    assert!(v.violations.is_empty(), "{:?}", v.violations);
    assert!(v.reached.iter().all(|&r| r));
    let j = run.joint_plan.expect("a joint plan was made");
    assert!(j.sum_of_costs <= j.first_sum_of_costs);
    let soc: u64 = run
        .robots
        .iter()
        .zip(&sc.robots)
        .map(|(t, r)| t.arrival_step(r.goal).unwrap() as u64)
        .sum();
    assert_eq!(soc, j.sum_of_costs);
}

/// Robots as wide as a cell: the refinement replans four robots at a time
/// (`lacam::NEIGHBOURHOOD_WIDE`), over safe intervals since session 8, and lowers the sum of
/// costs by a fifth at least.
#[test]
fn at_separation_one_the_refinement_lowers_random_32_32_10_with_200_robots_by_a_fifth() {
    let sc = on_map("random-32-32-10", 200, 4, 1.0);
    let ws = Workspace::for_scenario(&sc);
    let (starts, goals) = nodes(&ws, &sc);
    let fleet = Fleet::new(&ws, &goals, 1.0);
    let plan = first_plan(&fleet, &starts, 1);
    let before = cost(&plan, &goals);
    let budget = Refine {
        expansions: 1_000_000,
        stop: None,
    };
    let (better, info) = fleet.refine(plan, 1, budget);
    assert_safe(&ws, &better, 1.0);
    let after = cost(&better, &goals);
    eprintln!(
        "first {before}, refined {after}, rounds {}, kept {}",
        info.rounds, info.kept
    );
    assert!(after * 100 <= before * 80, "{before} -> {after}");
}

/// Robots as wide as a cell in warehouse-10-20-10-2-1's one-cell aisles: the plan untied knot by
/// knot is long (its robots wait while other knots are untied: some 1,400 steps) and the
/// space-time A* hit its expansion cap on most robots there (`catswarm run`, scen 1: 58,083 →
/// 45,740 in 1.25 M expansions). Over safe intervals a wait is one transition: the refinement
/// at least halves the sum of costs (issue 10, session 8: 58,083 → 22,156).
#[test]
fn at_separation_one_the_refinement_halves_an_untied_warehouse_plan_over_safe_intervals() {
    let sc = on_map("warehouse-10-20-10-2-1", 250, 4, 1.0);
    let ws = Workspace::for_scenario(&sc);
    let (starts, goals) = nodes(&ws, &sc);
    let fleet = Fleet::new(&ws, &goals, 1.0);
    let budget = Budget {
        robot_moves: 20_000 * 250,
        ..BUDGET
    };
    let (Outcome::Solved(plan), _, _) = fleet.solve_or_nearest(&starts, 1, budget) else {
        panic!("no plan");
    };
    let before = cost(&plan, &goals);
    let budget = Refine {
        expansions: 1_000_000,
        stop: None,
    };
    let (better, info) = fleet.refine(plan, 1, budget);
    let after = cost(&better, &goals);
    eprintln!(
        "first {before}, refined {after}, rounds {}, kept {}",
        info.rounds, info.kept
    );
    assert_eq!(better.last().map(Vec::as_slice), Some(&goals[..]));
    assert_safe(&ws, &better, 1.0);
    assert!(after * 2 <= before, "{before} -> {after}");
}

/// Robots as wide as a cell in warehouse-10-20-10-2-1's one-cell aisles: the run's plan is one
/// made under MAPF's rule and run at 1.0 by delays (`lacam/delay.rs`, issue 10, session 10):
/// its first sum of costs is 22,396 where the search at 1.0 (knots untied one by one) made
/// 58,083; and the run that follows it, refined, passes the project's verifier with every robot
/// home.
#[test]
fn at_separation_one_a_mapf_plan_run_by_delays_passes_the_verifier_in_warehouse_aisles() {
    let sc = on_map("warehouse-10-20-10-2-1", 250, 4, 1.0);
    let (run, v) = run(&sc);
    assert!(v.violations.is_empty(), "{:?}", v.violations);
    assert!(v.reached.iter().all(|&r| r));
    let j = run.joint_plan.expect("a joint plan was made");
    assert!(j.first_sum_of_costs < 30_000, "{}", j.first_sum_of_costs);
    // The report says which planner made that first plan.
    assert!(j.first_by_delays);
    assert!(j.sum_of_costs <= j.first_sum_of_costs);
}

/// Under MAPF's rule (separation 0.7, four moves) the refinement draws a fourth kind of
/// neighbourhood (a robot kept off its goal with the robots passing there later) and breaks the
/// A*'s ties anew in every search (issue 10, session 10): 1 M expansions bring random-32-32-10
/// × 200 within 6.5% of the lower bound (1.0629; the same call with the three ways and fixed
/// ties of before gives 1.0695, 4,693 over a bound of 4,388).
#[test]
fn at_separation_0_7_the_refinement_brings_random_32_32_10_with_200_robots_within_6_5_percent_of_the_bound(
) {
    let sc = on_map("random-32-32-10", 200, 4, 0.7);
    let ws = Workspace::for_scenario(&sc);
    let (starts, goals) = nodes(&ws, &sc);
    let fleet = Fleet::new(&ws, &goals, 0.7);
    let lb: u64 = (0..starts.len())
        .map(|i| fleet.distance(i, starts[i]) as u64)
        .sum();
    let plan = first_plan(&fleet, &starts, 1);
    let budget = Refine {
        expansions: 1_000_000,
        stop: None,
    };
    let (better, info) = fleet.refine(plan, 1, budget);
    assert_safe(&ws, &better, 0.7);
    assert_eq!(better.last().map(Vec::as_slice), Some(&goals[..]));
    let after = cost(&better, &goals);
    eprintln!(
        "bound {lb}, first {}, refined {after}, rounds {}, kept {}",
        info.first_cost, info.rounds, info.kept
    );
    assert!(after * 1000 <= lb * 1065, "{lb} -> {after}");
}
