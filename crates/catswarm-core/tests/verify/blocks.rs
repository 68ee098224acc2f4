//! The verifier checks the blocks' rows: the contract's `moving-obstacle` rules and the exact
//! positions the blocks' deterministic rule gives (`moving-obstacle-rule`), replayed in the
//! verifier from the documentation; here checked against the simulator's own blocks.

use catswarm_core::online::obstacles::Blocks;
use catswarm_core::verify::{replay_blocks, verify, Trajectories, ViolationKind};
use catswarm_core::Point;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{load, p, robot, track, walk};

/// The case: M1 at (20, 3) moving (0, 1), R1 standing on (20, 10).
fn block_meets_robot() -> String {
    format!(
        "[workspace]\nwidth = 30.0\nheight = 30.0\n\
         [[moving_obstacles]]\nname = \"M1\"\ncenter = [20.0, 3.0]\nvelocity = [0.0, 1.0]\n{}",
        robot("R1", (20.0, 10.0), (20.0, 10.0))
    )
}

fn kinds(sc_toml: &str, traj: &Trajectories) -> Vec<(ViolationKind, usize)> {
    let v = verify(&load(sc_toml, None), traj);
    v.violations.iter().map(|x| (x.kind, x.step)).collect()
}

#[test]
fn a_block_kept_at_its_start_breaks_the_rule() {
    let n = 10;
    let traj = Trajectories {
        robots: vec![track(&[(20.0, 10.0)], n)],
        blocks: vec![track(&[(20.0, 3.0)], n)],
    };
    assert_eq!(
        kinds(&block_meets_robot(), &traj),
        [(ViolationKind::MovingObstacleRule, 1)]
    );
}

#[test]
fn the_rules_block_reaching_a_standing_robot_is_a_collision() {
    let n = 10;
    let sc = load(&block_meets_robot(), None);
    let traj = Trajectories {
        robots: vec![track(&[(20.0, 10.0)], n)],
        blocks: replay_blocks(&sc, n - 1),
    };
    let v = verify(&sc, &traj);
    assert!(v
        .violations
        .iter()
        .all(|x| x.kind == ViolationKind::RobotMovingObstacle));
    assert_eq!(v.violations.first().map(|x| x.step), Some(7));
}

#[test]
fn a_block_off_its_start_too_fast_or_in_a_wall_is_a_moving_obstacle_violation() {
    let toml = format!(
        "[workspace]\nwidth = 30.0\nheight = 30.0\n\
         [[obstacles]]\nrect = {{ min = [0.0, 20.0], max = [30.0, 30.0] }}\n\
         [[moving_obstacles]]\nname = \"M1\"\ncenter = [5.0, 3.0]\nvelocity = [1.0, 0.0]\n{}",
        robot("R1", (1.0, 1.0), (1.0, 1.0))
    );
    let bad = |blocks: Vec<Point>| {
        let n = blocks.len();
        let traj = Trajectories {
            robots: vec![track(&[(1.0, 1.0)], n)],
            blocks: vec![blocks],
        };
        let v = verify(&load(&toml, None), &traj);
        v.violations
            .iter()
            .filter(|x| x.kind == ViolationKind::MovingObstacle)
            .map(|x| x.step)
            .collect::<Vec<_>>()
    };
    // Off its centre at step 0.
    assert_eq!(bad(walk((5.5, 3.0), (1.0, 0.0), 2, 3)), [0]);
    // Two cells in one step, at speed 1.
    assert_eq!(bad(vec![p(5.0, 3.0), p(7.0, 3.0), p(8.0, 3.0)]), [1]);
    // Into the rect at y >= 20 (one cell a step, so only the position is wrong).
    let climb: Vec<Point> = (0..20).map(|k| p(5.0, 3.0 + k as f64)).collect();
    assert_eq!(bad(climb), [17, 18, 19]);
    // Out of the workspace on the left.
    let left: Vec<Point> = (0..7).map(|k| p(5.0 - k as f64, 3.0)).collect();
    assert_eq!(bad(left), [5, 6]);
}

/// A random scenario: a rect or circle workspace (or a small map), static shapes on whole and
/// half coordinates (so blocks touch them exactly), blocks with speeds of 0.5, 1 or 2.
fn random_scenario(rng: &mut ChaCha8Rng) -> (String, Option<String>) {
    let size = rng.gen_range(8..20) as f64;
    let mut s = format!("seed = {}\n[workspace]\n", rng.gen::<u32>());
    let mut map = None;
    match rng.gen_range(0..3) {
        0 => s.push_str(&format!("width = {size:?}\nheight = {size:?}\n")),
        1 => s.push_str(&format!(
            "width = {size:?}\nheight = {size:?}\nboundary = \"circle\"\n"
        )),
        _ => {
            let n = size as usize;
            let mut text = format!("type octile\nheight {n}\nwidth {n}\nmap\n");
            for _ in 0..n {
                let row: String = (0..n)
                    .map(|_| if rng.gen_bool(0.12) { '@' } else { '.' })
                    .collect();
                text.push_str(&row);
                text.push('\n');
            }
            s.push_str("map = \"m.map\"\n");
            map = Some(text);
        }
    }
    let half = |rng: &mut ChaCha8Rng, hi: f64| (rng.gen_range(0.0..hi) * 2.0).round() / 2.0;
    if map.is_none() {
        for _ in 0..rng.gen_range(0..4) {
            let (x, y) = (half(rng, size), half(rng, size));
            match rng.gen_range(0..3) {
                0 => s.push_str(&format!(
                    "[[obstacles]]\ncircle = {{ center = [{x:?}, {y:?}], radius = {:?} }}\n",
                    half(rng, 2.0) + 0.5
                )),
                1 => s.push_str(&format!(
                    "[[obstacles]]\nrect = {{ min = [{x:?}, {y:?}], max = [{:?}, {:?}] }}\n",
                    x + half(rng, 3.0) + 0.5,
                    y + half(rng, 3.0) + 0.5
                )),
                _ => s.push_str(&format!(
                    "[[obstacles]]\npolygon = [[{x:?}, {y:?}], [{:?}, {y:?}], [{x:?}, {:?}]]\n",
                    x + half(rng, 3.0) + 0.5,
                    y + half(rng, 3.0) + 0.5
                )),
            }
        }
    }
    for k in 0..rng.gen_range(1..7) {
        let speed = [0.5, 1.0, 2.0][rng.gen_range(0..3)];
        let comp = |rng: &mut ChaCha8Rng| [-speed, 0.0, speed][rng.gen_range(0..3)];
        let (vx, vy) = (comp(rng), comp(rng));
        let w = [0.5, 1.0, 2.0][rng.gen_range(0..3)];
        s.push_str(&format!(
            "[[moving_obstacles]]\nname = \"M{k}\"\ncenter = [{:?}, {:?}]\nsize = [{w:?}, 1.0]\nvelocity = [{vx:?}, {vy:?}]\n",
            half(rng, size),
            half(rng, size)
        ));
    }
    // A robot far from everything in a corner the blocks may still reach: it only makes the
    // scenario valid.
    s.push_str(&robot(
        "R",
        (size / 2.0, size / 2.0),
        (size / 2.0, size / 2.0),
    ));
    (s, map)
}

#[test]
fn the_verifiers_replay_of_the_blocks_agrees_with_the_simulators_blocks() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (mut tried, mut compared) = (0, 0);
    let (mut turns, mut draws) = (0usize, 0usize);
    while compared < 400 {
        tried += 1;
        assert!(tried < 40_000, "too few valid random scenarios");
        let (toml, map) = random_scenario(&mut rng);
        let Ok(sc) = super::try_load(&toml, map.as_deref()) else {
            continue;
        };
        compared += 1;
        let steps = 200;
        let want = replay_blocks(&sc, steps);
        let mut blocks = Blocks::new(&sc.moving);
        let mut block_rng = ChaCha8Rng::seed_from_u64(sc.seed);
        block_rng.set_stream(1);
        let mut sim: Vec<Vec<Point>> = blocks.centers.iter().map(|&c| vec![c]).collect();
        for _ in 0..steps {
            blocks.advance(&sc.world, &mut block_rng);
            for (track, &c) in sim.iter_mut().zip(&blocks.centers) {
                track.push(c);
            }
        }
        assert_eq!(sim, want, "the blocks differ in scenario\n{toml}\n{map:?}");
        for track in &sim {
            let moves: Vec<Point> = track.windows(2).map(|w| w[1] - w[0]).collect();
            for w in moves.windows(2) {
                let (a, b) = (w[0], w[1]);
                if a != b && b != Point::ZERO {
                    turns += 1;
                    // Not a reflection: the seeded draw among the eight directions.
                    draws += usize::from(b.abs() != a.abs());
                }
            }
        }
    }
    // The agreement covers the rule's every branch, not only blocks gliding in the open.
    assert!(turns > 1000 && draws > 50, "{turns} turns, {draws} draws");
}
