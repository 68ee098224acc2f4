//! Continuous worlds at scale: the generated `@ring` and `@disc` instances, run and verified.

use catswarm_core::bench::{continuous_scenario, Instance, Separation, DISC, RING, SQUARE};
use catswarm_core::scenario::Method;

use crate::common::{run, scenario};

fn instance(map: &str, robots: usize, blocks: usize) -> Instance {
    Instance {
        map: map.into(),
        scen_kind: "random".into(),
        scen: 1,
        robots,
        blocks,
        seed: 1,
        moves: 8,
        method: Method::Catswarm,
        separation: Separation::checked(1.0).unwrap(),
        max_steps: None,
    }
}

#[test]
fn ring_puts_robots_on_a_circle_bound_for_the_antipodes() {
    let sc = continuous_scenario(&instance(RING, 40, 0)).unwrap();
    assert_eq!(sc.robots.len(), 40);
    let c = sc.world.circle().0;
    let r = sc.robots[0].start.distance(c);
    for (a, b) in sc.robots.iter().zip(sc.robots.iter().skip(1)) {
        assert!((a.start.distance(c) - r).abs() < 1e-9);
        assert!(
            (a.goal - c + (a.start - c)).length() < 1e-9,
            "goal antipodal"
        );
        assert!(
            (a.start.distance(b.start) - 1.2).abs() < 0.01,
            "neighbours 1.2 apart"
        );
    }
    let again = continuous_scenario(&instance(RING, 40, 0)).unwrap();
    assert_eq!(format!("{:?}", sc.robots), format!("{:?}", again.robots));
}

#[test]
fn disc_pairs_and_blocks_are_drawn_from_the_seed_apart_from_each_other() {
    let a = continuous_scenario(&instance(DISC, 60, 5)).unwrap();
    let b = continuous_scenario(&instance(DISC, 60, 5)).unwrap();
    assert_eq!(format!("{:?}", a.robots), format!("{:?}", b.robots));
    let mut other = instance(DISC, 60, 5);
    other.seed = 2;
    let c = continuous_scenario(&other).unwrap();
    assert_ne!(format!("{:?}", a.robots), format!("{:?}", c.robots));
    assert_eq!((a.robots.len(), a.moving.len()), (60, 5));
    for (i, r) in a.robots.iter().enumerate() {
        for s in &a.robots[i + 1..] {
            assert!(r.start.distance(s.start) >= 1.5 && r.goal.distance(s.goal) >= 1.5);
        }
        for m in &a.moving {
            assert!(m.center.distance(r.start) >= 3.0);
        }
    }
}

/// Two robots whose goals lie so close that each one's last move passes within the separation of
/// the other's goal pushed each other off in turn for ever: the ring of 150 left one robot
/// short after 3,000 steps (r226 and r227 of the ring of 250 likewise). A robot that keeps
/// bouncing off its goal now counts as stalled, and the pair's deadlock handling undoes it.
#[test]
fn ring_of_150_brings_every_robot_home_without_a_touch() {
    let sc = continuous_scenario(&instance(RING, 150, 0)).unwrap();
    let (run, v) = run(&sc);
    assert!(
        v.violations.is_empty(),
        "{:?}",
        &v.violations[..v.violations.len().min(5)]
    );
    let missing = missing(&sc, &v.reached);
    assert!(
        missing.is_empty(),
        "not home after {} steps: {missing:?}",
        run.steps
    );
    assert!(
        run.steps < sc.sim.max_steps as usize,
        "the run ends once all are home"
    );
}

/// A run of `sc` with no violation and every robot home.
fn assert_clean_and_home(sc: &catswarm_core::Scenario) {
    let (run, v) = run(sc);
    assert!(
        v.violations.is_empty(),
        "{} violations, first {:?}",
        v.violations.len(),
        &v.violations[..v.violations.len().min(3)]
    );
    assert!(
        missing(sc, &v.reached).is_empty(),
        "not home after {} steps: {:?}",
        run.steps,
        missing(sc, &v.reached)
    );
}

/// Robots not home, by name.
fn missing<'a>(sc: &'a catswarm_core::Scenario, reached: &[bool]) -> Vec<&'a str> {
    sc.robots
        .iter()
        .zip(reached)
        .filter(|(_, &r)| !r)
        .map(|(r, _)| r.name.as_str())
        .collect()
}

/// In an open world (no obstacle, no map) the goal fields are straight lines, not grid searches:
/// the ring of 200 must still bring everyone home without a touch, and end once they are.
#[test]
fn ring_of_200_with_straight_goal_fields_brings_every_robot_home_without_a_touch() {
    let sc = continuous_scenario(&instance(RING, 200, 0)).unwrap();
    let (run, v) = run(&sc);
    assert!(
        v.violations.is_empty(),
        "{:?}",
        &v.violations[..v.violations.len().min(5)]
    );
    assert!(
        missing(&sc, &v.reached).is_empty(),
        "{:?}",
        missing(&sc, &v.reached)
    );
    assert!(run.steps < sc.sim.max_steps as usize);
}

/// The knot that left the last robots of the ring of 4,000 outside: a goal between two robots
/// parked on theirs 1.2 apart, off the grid's rows, so that no grid node leads in between them.
/// The robot must get in without a touch.
#[test]
fn goal_between_two_parked_neighbours_off_the_grid_is_reached() {
    let mut text = String::from(
        "[workspace]\nwidth = 20.0\nheight = 20.0\nboundary = \"rect\"\n\
         [sim]\nrobot_separation = 1.0\nmax_steps = 400\n",
    );
    for (k, y) in [7.9, 9.1, 11.5, 12.7].iter().enumerate() {
        text += &format!("[[robots]]\nname = \"p{k}\"\nstart = [17.3, {y}]\ngoal = [17.3, {y}]\n");
    }
    text += "[[robots]]\nname = \"r\"\nstart = [4.0, 4.0]\ngoal = [17.3, 10.3]\n";
    let sc = scenario(&text);
    let (_, v) = run(&sc);
    assert!(v.violations.is_empty(), "{:?}", v.violations);
    assert!(
        missing(&sc, &v.reached).is_empty(),
        "{:?}",
        missing(&sc, &v.reached)
    );
}

#[test]
fn square_holds_100_pairs_in_60_by_60_and_blocks_away_from_the_starts() {
    let sc = continuous_scenario(&instance(SQUARE, 100, 10)).unwrap();
    assert_eq!((sc.robots.len(), sc.moving.len()), (100, 10));
    assert_eq!((sc.world.width, sc.world.height), (60.0, 60.0));
    for (i, r) in sc.robots.iter().enumerate() {
        for p in [r.start, r.goal] {
            assert!(p.x >= 1.0 && p.x <= 59.0 && p.y >= 1.0 && p.y <= 59.0);
        }
        for s in &sc.robots[i + 1..] {
            assert!(r.start.distance(s.start) >= 1.5 && r.goal.distance(s.goal) >= 1.5);
        }
        assert!(sc.moving.iter().all(|m| m.center.distance(r.start) >= 3.0));
    }
}

/// A robot off the grid, in a crowd, in a block's lane: with the grid's eight unit moves none
/// fitted between its neighbours and it was hit while waiting (the ring of 60 among 5 blocks,
/// seed 3: 14 robot–block violations, 36 of 60 home after 1,500 steps). The finer moves near a
/// block, the way out searched around the robots where they stand, and pushes by the threatened
/// robot get everyone home untouched.
#[test]
fn ring_of_60_among_5_blocks_seed_3_brings_every_robot_home_without_a_touch() {
    let mut inst = instance(RING, 60, 5);
    inst.seed = 3;
    inst.max_steps = Some(1500);
    let sc = continuous_scenario(&inst).unwrap();
    assert_clean_and_home(&sc);
}

/// A robot a block threatens in a crowd must keep a safe move for the next step too (issue 14,
/// session 7). The ring of 120 among 5 blocks, seed 1, had 3 robot–block violations on main
/// (all 120 home at step 351): r44, in M4's lane, took the escape's first move of a way out
/// through the robots around it, which stepped further into the lane, and was hit at step 51
/// with no safe move left. The escape now starts a way through the robots with a first move
/// that keeps clear longest around them, and a pushed robot is never sent where a block will
/// come.
#[test]
fn ring_of_120_among_5_blocks_seed_1_keeps_a_safe_move_for_every_threatened_robot() {
    let sc = continuous_scenario(&instance(RING, 120, 5)).unwrap();
    assert_clean_and_home(&sc);
}

/// The world among blocks: 100 robots, 10 blocks roaming a 60 × 60 square. Robots left
/// their goals whenever a block came into their foresight and came back only once none was
/// foreseen there, so some were always away: seed 3 had 91 of 100 home after 3,000 steps, seed
/// 9 got all home at step 1,157 but was hit twice on the way. A robot at home now stays until it
/// must go and comes straight back; both seeds end with everyone home, untouched.
#[test]
fn square_of_100_among_10_blocks_has_every_robot_home_at_once_without_a_touch() {
    for seed in [3, 9] {
        let mut inst = instance(SQUARE, 100, 10);
        inst.seed = seed;
        let sc = continuous_scenario(&inst).unwrap();
        let (run, v) = run(&sc);
        assert!(
            v.violations.is_empty(),
            "seed {seed}: {:?}",
            &v.violations[..v.violations.len().min(3)]
        );
        assert!(
            missing(&sc, &v.reached).is_empty(),
            "seed {seed}: not home after {} steps: {:?}",
            run.steps,
            missing(&sc, &v.reached)
        );
        assert!(run.steps < 1000, "seed {seed}: {} steps", run.steps);
    }
}
