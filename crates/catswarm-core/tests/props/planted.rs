//! Collisions planted at a random step and pair into clean trajectories: the verifier finds each
//! one, at its step, between its agents, with a distance no larger than the planted one.

use proptest::prelude::*;

use catswarm_core::scenario::{Format, Scenario, Source};
use catswarm_core::verify::{verify, Trajectories, ViolationKind};
use catswarm_core::Point;

/// Robots on a lattice 3 apart, each wandering within half a unit of its own lattice point: every
/// move is legal and no two robots ever come within 2 of each other, so the verifier finds
/// nothing until something is planted.
fn wander(n: usize, steps: usize, jitter: &[(f64, f64)]) -> (String, Vec<Vec<Point>>) {
    let cols = 4;
    let home = |i: usize| Point::new(2.0 + 3.0 * (i % cols) as f64, 2.0 + 3.0 * (i / cols) as f64);
    let mut toml = String::from("name = \"planted\"\n[workspace]\nwidth = 16.0\nheight = 16.0\n");
    toml.push_str("[[moving_obstacles]]\nname = \"M\"\ncenter = [14.0, 14.0]\nsize = [1.0, 1.0]\nvelocity = [0.0, 0.0]\n");
    let mut tracks = Vec::new();
    for i in 0..n {
        let h = home(i);
        toml.push_str(&format!(
            "[[robots]]\nname = \"R{i}\"\nstart = [{:?}, {:?}]\ngoal = [{:?}, {:?}]\n",
            h.x, h.y, h.x, h.y
        ));
        let track = (0..=steps)
            .map(|t| {
                if t == 0 {
                    return h;
                }
                let (a, b) = jitter[(i * 31 + t * 7) % jitter.len()];
                h + Point::new(a, b)
            })
            .collect();
        tracks.push(track);
    }
    (toml, tracks)
}

fn load(toml: &str) -> Scenario {
    let src = Source {
        path: "planted.toml",
        stem: "planted",
        text: toml,
        format: Format::Toml,
    };
    Scenario::load(src, &mut |n| Err(format!("no file {n}"))).expect("a valid scenario")
}

proptest! {
    #![proptest_config(super::config(1000, "tests/props/regressions/planted.txt"))]

    /// Robot `j` put within `share` x the separation of robot `i` at step `t`: a `robot-robot`
    /// violation of the pair at step `t` (the move into that position, or the start positions).
    #[test]
    fn a_planted_robot_robot_collision_is_always_found(
        n in 2usize..=8,
        steps in 1usize..=6,
        jitter in prop::collection::vec((-0.5f64..0.5, -0.5f64..0.5), 1..16),
        pick in (any::<prop::sample::Index>(), any::<prop::sample::Index>(), any::<prop::sample::Index>()),
        share in 0.0f64..0.999,
        angle in 0.0f64..std::f64::consts::TAU,
        sep in prop_oneof![Just(0.7), Just(1.0)],
    ) {
        let (mut toml, mut robots) = wander(n, steps, &jitter);
        toml.push_str(&format!("[sim]\nrobot_separation = {sep:?}\n"));
        let sc = load(&toml);
        let clean = Trajectories { robots: robots.clone(), blocks: vec![vec![Point::splat(14.0); steps + 1]] };
        prop_assert!(verify(&sc, &clean).violations.is_empty());
        let t = pick.0.index(steps + 1);
        let i = pick.1.index(n);
        let j = (i + 1 + pick.2.index(n - 1)) % n;
        let d = share * sep;
        robots[j][t] = robots[i][t] + Point::new(angle.cos(), angle.sin()) * d;
        let traj = Trajectories { robots, blocks: clean.blocks };
        let v = verify(&sc, &traj);
        let (a, b) = (format!("R{}", i.min(j)), format!("R{}", i.max(j)));
        // Names sort as strings: "R1" < "R10" never arises below 10 robots.
        let hit = v.violations.iter().find(|x| {
            x.kind == ViolationKind::RobotRobot && x.step == t && x.agents == [a.clone(), b.clone()]
        });
        prop_assert!(hit.is_some(), "step {t}, {a}/{b} at {d}: {:?}", v.violations);
        prop_assert!(hit.unwrap().distance.unwrap() <= d + 1e-9);
    }

    /// Robot `i` put within `share` x the clearance of a block's box at step `t` (the block of
    /// random size moved next to it): a `robot-moving-obstacle` violation at step `t`.
    #[test]
    fn a_planted_robot_block_collision_is_always_found(
        n in 1usize..=6,
        steps in 1usize..=6,
        jitter in prop::collection::vec((-0.5f64..0.5, -0.5f64..0.5), 1..16),
        pick in (any::<prop::sample::Index>(), any::<prop::sample::Index>()),
        size in (0.2f64..2.5, 0.2f64..2.5),
        share in 0.0f64..0.999,
        angle in 0.0f64..std::f64::consts::TAU,
        clear in prop_oneof![Just(0.5), Just(1.0), 0.05f64..1.5],
    ) {
        let (toml, robots) = wander(n, steps, &jitter);
        let toml = toml
            .replace("size = [1.0, 1.0]", &format!("size = [{:?}, {:?}]", size.0, size.1))
            + &format!("[sim]\nobstacle_clearance = {clear:?}\n");
        let sc = load(&toml);
        let t = pick.0.index(steps + 1);
        let i = pick.1.index(n);
        // The block's centre such that the robot is `share * clear` from its box along `angle`.
        let half = Point::new(size.0, size.1) * 0.5;
        let dir = Point::new(angle.cos(), angle.sin());
        let face = Point::new(half.x * dir.x.signum(), half.y * dir.y.signum());
        let centre = robots[i][t] - face - dir * (share * clear);
        let mut block = vec![Point::splat(14.0); steps + 1];
        block[t] = centre;
        let traj = Trajectories { robots, blocks: vec![block] };
        let v = verify(&sc, &traj);
        let who = [format!("R{i}"), "M".to_string()];
        let hit = v.violations.iter().find(|x| {
            x.kind == ViolationKind::RobotMovingObstacle && x.step == t && x.agents == who
        });
        prop_assert!(hit.is_some(), "step {t}, R{i} at {}: {:?}", share * clear, v.violations);
        prop_assert!(hit.unwrap().distance.unwrap() <= share * clear + 1e-9);
    }
}
