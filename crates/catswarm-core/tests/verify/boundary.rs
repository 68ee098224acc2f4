//! Every distance rule of the verifier at its boundary: exactly at the limit is allowed, a hair
//! (2e-7, twice check.py's slack) below it is flagged, and the measured `distance` is reported.
//! Separations 0.7 and 1.0, blocks of several sizes, diagonal motion, a swap, and crossings that
//! only the motion between whole steps brings close. The robot–block cases sit between 0.7 and
//! 1.0 times the clearance, so a verifier that used a smaller clearance fails them.

use catswarm_core::verify::{verify, Trajectories, Verdict, ViolationKind};
use catswarm_core::Point;

use super::{load, MAP, MAP_NAME};
use ViolationKind::*;

/// Twice check.py's slack (1e-7): far enough below a limit to be a violation.
const HAIR: f64 = 2e-7;

fn p(x: f64, y: f64) -> Point {
    Point::new(x, y)
}

/// A block: size, centres per step.
struct Block {
    size: (f64, f64),
    track: Vec<Point>,
}

/// A scenario of `robots` (each starts, and has its goal, where its track starts) and `blocks`
/// (velocity from their first move) in a 20 x 20 rect, with `extra` TOML appended; and the
/// verifier's verdict on the tracks.
fn check(extra: &str, robots: &[Vec<Point>], blocks: &[Block], map: Option<&str>) -> Verdict {
    let mut toml = String::from("name = \"edge\"\n");
    if map.is_none() {
        toml.push_str("[workspace]\nwidth = 20.0\nheight = 20.0\nspherical = false\n");
    }
    toml.push_str(extra);
    for (k, b) in blocks.iter().enumerate() {
        let c = b.track[0];
        let v = b.track.get(1).map_or(Point::ZERO, |&n| n - c);
        toml.push_str(&format!(
            "[[moving_obstacles]]\nname = \"M{k}\"\ncenter = [{:?}, {:?}]\nsize = [{:?}, {:?}]\n\
             velocity = [{:?}, {:?}]\n",
            c.x, c.y, b.size.0, b.size.1, v.x, v.y
        ));
    }
    for (i, t) in robots.iter().enumerate() {
        let s = t[0];
        toml.push_str(&format!(
            "[[robots]]\nname = \"R{i}\"\nstart = [{:?}, {:?}]\ngoal = [{:?}, {:?}]\n",
            s.x, s.y, s.x, s.y
        ));
    }
    let sc = load(&toml, map);
    let traj = Trajectories {
        robots: robots.to_vec(),
        blocks: blocks.iter().map(|b| b.track.clone()).collect(),
    };
    verify(&sc, &traj)
}

/// `(kind, step, agents)` of each violation.
fn found(v: &Verdict) -> Vec<(ViolationKind, usize, Vec<String>)> {
    v.violations
        .iter()
        .map(|x| (x.kind, x.step, x.agents.clone()))
        .collect()
}

fn names(a: &[&str]) -> Vec<String> {
    a.iter().map(|s| s.to_string()).collect()
}

fn sep_toml(sep: f64) -> String {
    format!("[sim]\nrobot_separation = {sep:?}\n")
}

/// Two robots, `R1` fixed at (5, 5), `R0` stepping one unit right to `to` at step 1.
fn pair_at(sep: f64, to: Point) -> Verdict {
    let fixed = vec![p(5.0, 5.0); 2];
    let mover = vec![to - p(1.0, 0.0), to];
    check(&sep_toml(sep), &[mover, fixed], &[], None)
}

#[test]
fn robots_exactly_one_separation_apart_are_allowed_and_a_hair_closer_are_flagged() {
    for sep in [0.7, 1.0] {
        // Along an axis: 4 - sep is not exact in binary, so the distance is sep to an ulp.
        let at = pair_at(sep, p(5.0 - sep, 5.0));
        assert!(at.violations.is_empty(), "sep {sep}: {:?}", at.violations);
        let below = pair_at(sep, p(5.0 - sep + HAIR, 5.0));
        assert_eq!(
            found(&below),
            [(RobotRobot, 1, names(&["R0", "R1"]))],
            "sep {sep}"
        );
        let d = below.violations[0].distance.unwrap();
        assert!((d - (sep - HAIR)).abs() < 1e-12, "sep {sep}: distance {d}");
        // Diagonally: at (sep / sqrt 2, sep / sqrt 2) from R1.
        let h = sep / 2f64.sqrt();
        let at = pair_at(sep, p(5.0 - h, 5.0 - h));
        assert!(at.violations.is_empty(), "sep {sep}: {:?}", at.violations);
        let h = (sep - HAIR) / 2f64.sqrt();
        let below = pair_at(sep, p(5.0 - h, 5.0 - h));
        assert_eq!(found(&below).len(), 1, "sep {sep} diagonal");
    }
}

/// Within check.py's slack (1e-7) a distance counts as the limit itself: rounding is not a fault.
#[test]
fn robots_within_the_slack_below_the_separation_are_allowed() {
    let v = pair_at(1.0, p(4.0 + 0.5e-7, 5.0));
    assert!(v.violations.is_empty(), "{:?}", v.violations);
}

#[test]
fn robots_one_unit_apart_pass_at_separation_one_and_are_flagged_per_step_at_1_2() {
    // R0 moves from 2 units left of R1 to 1 unit and back: fine at separation 1.0; at 1.2 both
    // moves (into and out of the close position) are flagged, each measured as 1.0.
    let r0 = vec![p(3.0, 5.0), p(4.0, 5.0), p(3.0, 5.0)];
    let r1 = vec![p(5.0, 5.0); 3];
    let v = check(&sep_toml(1.0), &[r0.clone(), r1.clone()], &[], None);
    assert!(v.violations.is_empty(), "{:?}", v.violations);
    let v = check(&sep_toml(1.2), &[r0, r1], &[], None);
    assert_eq!(
        found(&v),
        [
            (RobotRobot, 1, names(&["R0", "R1"])),
            (RobotRobot, 2, names(&["R0", "R1"]))
        ]
    );
    assert!(v.violations.iter().all(|x| x.distance == Some(1.0)));
}

/// A robot turning away from one that follows it into its cell: 1 apart at both whole steps,
/// 1/sqrt 2 at half step. Allowed at separation 0.7, flagged at 1.0 (MAPF's following rule is
/// not the contract's).
#[test]
fn following_a_robot_that_turns_is_flagged_only_above_its_half_step_distance() {
    let lead = vec![p(6.0, 5.0), p(6.0, 6.0)];
    let follow = vec![p(5.0, 5.0), p(6.0, 5.0)];
    let v = check(&sep_toml(0.7), &[follow.clone(), lead.clone()], &[], None);
    assert!(v.violations.is_empty(), "{:?}", v.violations);
    let v = check(&sep_toml(1.0), &[follow, lead], &[], None);
    assert_eq!(found(&v), [(RobotRobot, 1, names(&["R0", "R1"]))]);
    let d = v.violations[0].distance.unwrap();
    assert!((d - 0.5f64.sqrt()).abs() < 1e-12, "{d}");
}

#[test]
fn a_swap_of_neighbours_is_flagged_at_both_separations() {
    for sep in [0.7, 1.0] {
        let a = vec![p(5.0, 5.0), p(6.0, 5.0)];
        let b = vec![p(6.0, 5.0), p(5.0, 5.0)];
        let v = check(&sep_toml(sep), &[a, b], &[], None);
        assert_eq!(found(&v), [(RobotRobot, 1, names(&["R0", "R1"]))]);
        assert_eq!(v.violations[0].distance, Some(0.0));
    }
}

/// Two robots passing side by side in opposite directions, 2 apart at both whole steps: the
/// closest approach is the lanes' gap at half step, so a gap of exactly the separation is allowed.
#[test]
fn robots_passing_in_lanes_are_judged_at_their_gap_mid_step() {
    for (gap, flagged) in [(1.0, false), (1.0 - HAIR, true)] {
        let a = vec![p(5.0, 5.0), p(6.0, 5.0)];
        let b = vec![p(6.0, 5.0 + gap), p(5.0, 5.0 + gap)];
        // Starts 1.41 apart: the scenario accepts them at separation 1.
        let v = check(&sep_toml(1.0), &[a, b], &[], None);
        assert_eq!(!v.violations.is_empty(), flagged, "gap {gap}");
    }
}

/// A robot standing still beside a block, `off` away from the block's box along `dir` (a unit
/// axis or a diagonal from a corner).
fn robot_beside_block(size: (f64, f64), clear: f64, dir: Point, off: f64) -> Verdict {
    let c = p(10.0, 10.0);
    let half = p(size.0 / 2.0, size.1 / 2.0);
    // The box's nearest point in that direction: a face's middle or a corner.
    let sign = |v: f64| if v == 0.0 { 0.0 } else { v.signum() };
    let near = c + p(half.x * sign(dir.x), half.y * sign(dir.y));
    let robot = near + dir * (off / dir.length());
    let far = robot + dir * (5.0 / dir.length());
    // Start far (the scenario refuses a start within the clearance), then step in.
    let mut track = vec![far];
    let mut q = far;
    while q.distance(robot) > 1.0 {
        q = q + (robot - q) / q.distance(robot);
        track.push(q);
    }
    track.push(robot);
    let n = track.len();
    let block = Block {
        size,
        track: vec![c; n],
    };
    let extra = format!("[sim]\nobstacle_clearance = {clear:?}\n");
    check(&extra, &[track], &[block], None)
}

#[test]
fn a_robot_exactly_at_the_clearance_from_a_block_is_allowed_and_a_hair_closer_is_flagged() {
    let dirs = [p(1.0, 0.0), p(0.0, -1.0), p(1.0, 1.0), p(-1.0, 1.0)];
    for size in [(1.0, 1.0), (2.0, 1.0), (0.5, 3.0)] {
        for clear in [0.5, 1.0] {
            for dir in dirs {
                let at = robot_beside_block(size, clear, dir, clear);
                assert!(
                    at.violations.is_empty(),
                    "size {size:?}, clearance {clear}, {dir}: {:?}",
                    at.violations
                );
                let below = robot_beside_block(size, clear, dir, clear - HAIR);
                let what = format!("size {size:?}, clearance {clear}, {dir}");
                assert_eq!(below.violations.len(), 1, "{what}");
                let v = &below.violations[0];
                // Only the last move, the one that ends beside the block.
                assert_eq!(
                    (v.kind, v.step, v.agents.clone()),
                    (RobotMovingObstacle, below.steps, names(&["R0", "M0"])),
                    "{what}"
                );
                let d = v.distance.unwrap();
                assert!((d - (clear - HAIR)).abs() < 1e-9, "{what}: distance {d}");
            }
        }
    }
}

/// Robots at 0.72, 0.8 and 0.9 of the clearance from blocks of several sizes: a verifier that
/// measured against 0.7 x the clearance would let every one of them through.
#[test]
fn a_robot_between_seven_tenths_and_all_of_the_clearance_is_flagged() {
    for size in [(1.0, 1.0), (2.0, 1.0), (0.5, 3.0)] {
        for share in [0.72, 0.8, 0.9] {
            for dir in [p(-1.0, 0.0), p(0.0, 1.0), p(1.0, -1.0)] {
                let v = robot_beside_block(size, 0.5, dir, 0.5 * share);
                assert_eq!(v.violations.len(), 1, "size {size:?}, {share}, {dir}");
                let d = v.violations[0].distance.unwrap();
                assert!((d - 0.5 * share).abs() < 1e-9, "{d}");
            }
        }
    }
}

/// The block moves, the robot does not: a 2 x 1 block sliding past a robot whose gap to the
/// block's path is `gap`.
#[test]
fn a_block_sliding_past_a_robot_is_judged_at_its_closest_instant() {
    for (gap, flagged) in [(0.5, false), (0.5 - HAIR, true), (0.4, true)] {
        // The block's top face is at y = 10.5; the robot at y = 10.5 + gap, x = 10.
        let robot = vec![p(10.0, 10.5 + gap); 11];
        let block = Block {
            size: (2.0, 1.0),
            track: (0..11).map(|k| p(4.0 + k as f64, 10.0)).collect(),
        };
        let extra = "[sim]\nobstacle_clearance = 0.5\n";
        let v = check(extra, &[robot], &[block], None);
        let steps: Vec<usize> = v.violations.iter().map(|x| x.step).collect();
        if flagged {
            // The block's face spans x in [c - 1, c + 1]: over x = 10 from centre 9 to 11, so
            // during the moves into steps 5, 6, 7 (centres 8 -> 9, ..., 10 -> 11) and at step 8.
            assert_eq!(steps, [5, 6, 7, 8], "gap {gap}");
        } else {
            assert!(steps.is_empty(), "gap {gap}: {:?}", v.violations);
        }
    }
}

/// A robot crossing in front of a moving block: 0.64 from the block at both whole steps, 0.4
/// at half step (both move one unit: the block right, the robot left).
#[test]
fn a_robot_crossing_a_moving_block_mid_step_is_flagged() {
    let robot = vec![p(7.0, 3.9), p(6.0, 3.9), p(5.0, 3.9), p(4.0, 3.9)];
    let block = Block {
        size: (1.0, 1.0),
        track: vec![p(2.0, 3.0), p(3.0, 3.0), p(4.0, 3.0), p(5.0, 3.0)],
    };
    let v = check(
        "[sim]\nobstacle_clearance = 0.5\n",
        &[robot],
        &[block],
        None,
    );
    assert_eq!(found(&v), [(RobotMovingObstacle, 3, names(&["R0", "M0"]))]);
    let d = v.violations[0].distance.unwrap();
    assert!((d - 0.4).abs() < 1e-9, "{d}");
}

/// A robot moving diagonally past a block's corner: the corner is `gap` from the move.
#[test]
fn a_diagonal_move_past_a_blocks_corner_is_judged_by_its_distance_to_the_corner() {
    // Block box [9.5, 10.5]^2. The move at step 2 runs along x + y = s, at (s - 21) / sqrt 2
    // from the corner (10.5, 10.5), and its foot lies inside the move; its ends stay 0.5 or more
    // from the box, as does step 1's move in from above. 0.36 is above 0.7 x the clearance.
    for (gap, flagged) in [(0.5, false), (0.5 - HAIR, true), (0.36, true)] {
        // Corner c = (10.5, 10.5); the line x + y = 21 + gap * sqrt 2 lies `gap` from it.
        let s = 21.0 + gap * 2f64.sqrt();
        let a = p(10.5 + 0.5, s - 11.0);
        let b = p(s - 11.0, 10.5 + 0.5);
        let start = a + p(0.0, 1.0);
        let robot = vec![start, a, b];
        let block = Block {
            size: (1.0, 1.0),
            track: vec![p(10.0, 10.0); 3],
        };
        let v = check(
            "[sim]\nobstacle_clearance = 0.5\n",
            &[robot],
            &[block],
            None,
        );
        assert_eq!(
            v.violations.iter().map(|x| x.step).collect::<Vec<_>>(),
            if flagged { vec![2] } else { vec![] },
            "gap {gap}: {:?}",
            v.violations
        );
    }
}

#[test]
fn passing_a_circle_a_hair_inside_its_radius_is_flagged() {
    let extra = "[[obstacles]]\ncircle = { center = [10.0, 10.0], radius = 1.5 }\n";
    for (x, flagged) in [(8.5, false), (8.5 + HAIR, true)] {
        let robot = vec![p(x, 8.0), p(x, 9.0), p(x, 10.0), p(x, 11.0)];
        let v = check(extra, &[robot], &[], None);
        assert_eq!(
            found(&v).iter().map(|f| f.0).collect::<Vec<_>>(),
            if flagged {
                vec![RobotStaticObstacle; 2]
            } else {
                vec![]
            },
            "x {x}"
        );
    }
}

#[test]
fn a_rect_may_be_grazed_by_its_shrink_of_1e_6_and_not_more() {
    let extra = "[[obstacles]]\nrect = { min = [10.0, 10.0], max = [12.0, 12.0] }\n";
    for (depth, flagged) in [(0.0, false), (0.5e-6, false), (2e-6, true)] {
        let x = 10.0 + depth;
        let robot = vec![p(x, 8.0), p(x, 9.0), p(x, 10.0), p(x, 11.0)];
        let v = check(extra, &[robot], &[], None);
        let steps: Vec<usize> = v.violations.iter().map(|x| x.step).collect();
        assert_eq!(
            steps,
            if flagged { vec![3] } else { vec![] },
            "depth {depth}"
        );
    }
}

/// Touching the rect shrunk by 1e-6 counts (its box is closed), on each of its four sides: a
/// move along the line 1e-6 inside each side is flagged, one along 0.5e-6 inside is not.
#[test]
fn a_move_exactly_at_a_rects_shrink_is_flagged_on_every_side() {
    let extra = "[[obstacles]]\nrect = { min = [10.0, 10.0], max = [12.0, 12.0] }\n";
    let (lo, hi) = (10.0, 12.0);
    for (depth, flagged) in [(1e-6, true), (0.5e-6, false)] {
        let lines = [
            (p(lo + depth, 8.0), p(0.0, 1.0)),
            (p(hi - depth, 8.0), p(0.0, 1.0)),
            (p(8.0, lo + depth), p(1.0, 0.0)),
            (p(8.0, hi - depth), p(1.0, 0.0)),
        ];
        for (from, dir) in lines {
            let robot: Vec<Point> = (0..=5).map(|k| from + dir * k as f64).collect();
            let v = check(extra, &[robot], &[], None);
            assert_eq!(
                !v.violations.is_empty(),
                flagged,
                "depth {depth} from {from}"
            );
        }
    }
}

/// A move heading straight at a rect from each side: stopping 0.5 short is allowed, going 0.3 in
/// is flagged (the clipping is done on each axis in its own direction).
#[test]
fn a_move_straight_at_a_rect_is_flagged_only_if_it_gets_in() {
    let extra = "[[obstacles]]\nrect = { min = [10.0, 10.0], max = [12.0, 12.0] }\n";
    let c = p(11.0, 11.0);
    for dir in [p(0.0, 1.0), p(1.0, 0.0), p(0.0, -1.0), p(-1.0, 0.0)] {
        // The side facing a robot coming from -dir lies 1 from the centre.
        for (end, flagged) in [(1.5, false), (0.7, true)] {
            let b = c - dir * end;
            let a = b - dir * 1.3;
            let robot = vec![a - dir * 1.0, a, b];
            let v = check(extra, &[robot], &[], None);
            assert_eq!(
                !v.violations.is_empty(),
                flagged,
                "from {dir}, to {b}: {:?}",
                v.violations
            );
        }
    }
}

/// A diagonal move through a corner of the rect shrunk by 1e-6 touches it at one point: flagged.
#[test]
fn a_diagonal_through_a_rects_shrunk_corner_is_flagged() {
    let extra = "[[obstacles]]\nrect = { min = [10.0, 10.0], max = [12.0, 12.0] }\n";
    let (k, h) = (10.0 + 1e-6, 12.0 - 1e-6);
    // Through the lower-left corner (k, k) along x + y = 2k, and the lower-right (h, k) along
    // x - y = h - k.
    for (a, b) in [
        (p(k - 0.5, k + 0.5), p(k + 0.5, k - 0.5)),
        (p(h - 0.5, k - 0.5), p(h + 0.5, k + 0.5)),
    ] {
        let robot = vec![a + (a - b), a, b];
        let v = check(extra, &[robot], &[], None);
        let steps: Vec<usize> = v.violations.iter().map(|x| x.step).collect();
        assert!(steps.contains(&2), "{a} -> {b}: {:?}", v.violations);
    }
}

/// A blocked cell's closed square is touched from each side and at each corner: a move along
/// the square's edge line, or a diagonal through its corner, is flagged; the same 2e-9 off is not.
#[test]
fn a_blocked_cells_square_is_touched_from_every_side_and_corner() {
    // MAP: cell (1, 1) blocked, its square [0.5, 1.5]^2.
    let extra = format!("[workspace]\nmap = \"{MAP_NAME}\"\n");
    let off = 2e-9;
    for (shift, flagged) in [(0.0, true), (off, false)] {
        let moves = [
            // Along each edge line, from outside the square's span to past it.
            (p(0.5 - shift, 0.0), p(0.5 - shift, 2.0)),
            (p(1.5 + shift, 0.0), p(1.5 + shift, 2.0)),
            (p(0.0, 0.5 - shift), p(2.0, 0.5 - shift)),
            (p(0.0, 1.5 + shift), p(2.0, 1.5 + shift)),
            // Diagonals through each corner.
            (p(0.0 - shift, 1.0), p(1.0 - shift, 0.0)),
            (p(1.0 + shift, 0.0), p(2.0 + shift, 1.0)),
            (p(0.0 - shift, 1.0), p(1.0 - shift, 2.0)),
            (p(1.0 + shift, 2.0), p(2.0 + shift, 1.0)),
        ];
        for (a, b) in moves {
            // Each move in unit steps (the diagonals are one step).
            let n = (a.distance(b).ceil() as usize).max(1);
            let robot: Vec<Point> = (0..=n)
                .map(|k| a + (b - a) * (k as f64 / n as f64))
                .collect();
            let v = check(&extra, &[robot], &[], Some(MAP));
            let statics = v
                .violations
                .iter()
                .filter(|x| x.kind == RobotStaticObstacle)
                .count();
            assert_eq!(
                statics > 0,
                flagged,
                "{a} -> {b}, shift {shift}: {:?}",
                v.violations
            );
        }
    }
}

#[test]
fn a_move_touching_a_blocked_cells_square_is_flagged_and_one_beside_it_is_not() {
    // MAP: 5 x 4, cell (1, 1) blocked, its square [0.5, 1.5]^2. A vertical move along x = 2.5
    // never comes near it; one along x = 1.5 runs on its edge, which counts as touching.
    let extra = format!("[workspace]\nmap = \"{MAP_NAME}\"\n");
    for (x, flagged) in [(2.0, false), (1.5 + 2e-9, false), (1.5, true)] {
        let robot = vec![p(x, 0.0), p(x, 1.0), p(x, 2.0)];
        let v = check(&extra, &[robot], &[], Some(MAP));
        assert_eq!(
            found(&v).iter().map(|f| (f.0, f.1)).collect::<Vec<_>>(),
            if flagged {
                vec![(RobotStaticObstacle, 1), (RobotStaticObstacle, 2)]
            } else {
                vec![]
            },
            "x {x}"
        );
    }
}

/// R0 steps from `inside` to `edge + out` and back; whether step 1 is `outside-workspace`.
fn steps_out(extra: &str, map: Option<&str>, inside: Point, to: Point) -> bool {
    let robot = vec![inside, to, inside];
    let v = check(extra, &[robot], &[], map);
    let kinds: Vec<ViolationKind> = v.violations.iter().map(|x| x.kind).collect();
    assert!(
        kinds.iter().all(|k| *k == OutsideWorkspace),
        "{:?}",
        v.violations
    );
    !kinds.is_empty()
}

#[test]
fn every_side_of_the_rect_allows_its_slack_of_1e_7_and_flags_beyond_it() {
    // Rect 20 x 20: on each side, the edge itself and 0.5e-7 past it are inside, 2e-7 is not.
    let sides = [
        (p(0.5, 5.0), p(0.0, 5.0), p(-1.0, 0.0)),
        (p(19.5, 5.0), p(20.0, 5.0), p(1.0, 0.0)),
        (p(5.0, 0.5), p(5.0, 0.0), p(0.0, -1.0)),
        (p(5.0, 19.5), p(5.0, 20.0), p(0.0, 1.0)),
    ];
    for (inside, edge, out) in sides {
        for (by, flagged) in [(0.0, false), (0.5e-7, false), (HAIR, true)] {
            let to = edge + out * by;
            assert_eq!(steps_out("", None, inside, to), flagged, "{to}");
        }
    }
}

#[test]
fn the_circle_allows_its_slack_of_1e_7_and_flags_beyond_it() {
    // Radius 10 about (10, 10): its lowest point (10, 0) and a point on the diagonal.
    let circle = "[workspace]\nwidth = 20.0\nheight = 20.0\nboundary = \"circle\"\n";
    let d = p(1.0, 1.0) / 2f64.sqrt();
    for (inside, edge, out) in [
        (p(10.0, 0.5), p(10.0, 0.0), p(0.0, -1.0)),
        (p(10.0, 10.0) + d * 9.5, p(10.0, 10.0) + d * 10.0, d),
    ] {
        for (by, flagged) in [(0.0, false), (0.5e-7, false), (HAIR, true)] {
            let mut toml = String::from(circle);
            toml.push_str(&format!(
                "[[robots]]\nname = \"R0\"\nstart = [{:?}, {:?}]\ngoal = [{:?}, {:?}]\n",
                inside.x, inside.y, inside.x, inside.y
            ));
            let sc = load(&toml, None);
            let t = Trajectories {
                robots: vec![vec![inside, edge + out * by, inside]],
                blocks: vec![],
            };
            let n = verify(&sc, &t).violations.len();
            assert_eq!(n, flagged as usize, "circle {edge} + {by}");
        }
    }
}

#[test]
fn a_maps_open_box_flags_its_edge_on_every_side() {
    // MAP is 5 x 4: the open box (-0.5, 4.5) x (-0.5, 3.5). The edge is outside, 1e-6 in is not.
    let extra = format!("[workspace]\nmap = \"{MAP_NAME}\"\n");
    let sides = [
        (p(0.0, 3.0), p(-0.5, 3.0), p(1.0, 0.0)),
        (p(4.0, 3.0), p(4.5, 3.0), p(-1.0, 0.0)),
        (p(3.0, 0.0), p(3.0, -0.5), p(0.0, 1.0)),
        (p(3.0, 3.0), p(3.0, 3.5), p(0.0, -1.0)),
    ];
    for (inside, edge, back) in sides {
        assert!(steps_out(&extra, Some(MAP), inside, edge), "{edge}");
        let near = edge + back * 1e-6;
        assert!(!steps_out(&extra, Some(MAP), inside, near), "{near}");
    }
}

/// The kinds' names are the contract's, which report.json and check.py read.
#[test]
fn violation_kinds_are_spelled_as_the_contract_writes_them() {
    let kinds = [
        RobotRobot,
        RobotMovingObstacle,
        RobotStaticObstacle,
        OutsideWorkspace,
        Speed,
        NotAtStart,
    ];
    assert_eq!(
        kinds.map(ViolationKind::as_str),
        [
            "robot-robot",
            "robot-moving-obstacle",
            "robot-static-obstacle",
            "outside-workspace",
            "speed",
            "not-at-start"
        ]
    );
}

#[test]
fn a_move_of_sqrt2_resolution_is_allowed_and_a_micron_longer_is_flagged() {
    for res in [1.0, 0.5] {
        let extra = format!("[workspace]\nwidth = 20.0\nheight = 20.0\nresolution = {res:?}\n");
        let full = res * 2f64.sqrt();
        for (len, flagged) in [(full, false), (full + 0.5e-6, false), (full + 2e-6, true)] {
            let d = len / 2f64.sqrt();
            let robot = vec![p(5.0, 5.0), p(5.0 + d, 5.0 + d)];
            let mut toml = String::from("name = \"speed\"\n");
            toml.push_str(&extra);
            toml.push_str("[[robots]]\nname = \"R0\"\nstart = [5.0, 5.0]\ngoal = [5.0, 5.0]\n");
            let sc = load(&toml, None);
            let t = Trajectories {
                robots: vec![robot],
                blocks: vec![],
            };
            let v = verify(&sc, &t);
            let kinds: Vec<ViolationKind> = v.violations.iter().map(|x| x.kind).collect();
            assert_eq!(
                kinds,
                if flagged { vec![Speed] } else { vec![] },
                "res {res}, len {len}"
            );
            if flagged {
                assert!((v.violations[0].distance.unwrap() - len).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn a_start_a_micron_off_is_allowed_and_two_microns_off_is_flagged() {
    for (off, flagged) in [(0.0, false), (0.9e-6, false), (2e-6, true)] {
        let toml = "[workspace]\nwidth = 20.0\nheight = 20.0\n\
                    [[robots]]\nname = \"R0\"\nstart = [5.0, 5.0]\ngoal = [5.0, 5.0]\n";
        let sc = load(toml, None);
        let t = Trajectories {
            robots: vec![vec![p(5.0 + off, 5.0), p(5.0, 5.0)]],
            blocks: vec![],
        };
        let v = verify(&sc, &t);
        assert_eq!(
            found(&v),
            if flagged {
                vec![(NotAtStart, 0, names(&["R0"]))]
            } else {
                vec![]
            },
            "off {off}"
        );
        if flagged {
            assert!((v.violations[0].distance.unwrap() - off).abs() < 1e-12);
        }
        // Reached is judged with the same tolerance at the last step.
        let t = Trajectories {
            robots: vec![vec![p(5.0, 5.0), p(5.0 + off, 5.0)]],
            blocks: vec![],
        };
        assert_eq!(verify(&sc, &t).reached, [!flagged], "off {off}");
    }
}
