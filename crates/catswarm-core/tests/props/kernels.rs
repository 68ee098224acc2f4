//! The simulator's safety distances against the test's own: each is the minimum over the step
//! of a convex function of time, found here by ternary search instead of a formula. These are
//! what `too_close` (closest approach, distance to a standing robot) and `clear_of_blocks`
//! (robot to block) compare with the separation and the clearance.

use proptest::prelude::*;

use catswarm_core::geometry::{closest_approach, segment_point_distance};
use catswarm_core::online::obstacles::robot_block_distance;
use catswarm_core::Point;

/// The least value of `f` (convex) on [0, 1].
fn minimum(f: impl Fn(f64) -> f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..200 {
        let (a, b) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
        if f(a) <= f(b) {
            hi = b;
        } else {
            lo = a;
        }
    }
    f(lo).min(f(0.0)).min(f(1.0))
}

fn lerp(a: Point, b: Point, s: f64) -> Point {
    a + (b - a) * s
}

fn point() -> impl Strategy<Value = Point> {
    (-12.0f64..12.0, -12.0f64..12.0).prop_map(|(x, y)| Point::new(x, y))
}

/// A move of up to `r` on each axis from `p`.
fn near(p: Point, r: f64) -> impl Strategy<Value = Point> {
    (-r..r, -r..r).prop_map(move |(x, y)| p + Point::new(x, y))
}

proptest! {
    #![proptest_config(super::config(1000, "tests/props/regressions/kernels.txt"))]

    #[test]
    fn closest_approach_and_segment_distance_are_the_least_distance_over_the_step(
        (p0, p1) in point().prop_flat_map(|p| (Just(p), near(p, 1.5))),
        (q0, q1) in point().prop_flat_map(|q| (Just(q), near(q, 1.5))),
    ) {
        let d = closest_approach(p0, p1, q0, q1);
        let want = minimum(|s| lerp(p0, p1, s).distance(lerp(q0, q1, s)));
        prop_assert!((d - want).abs() < 1e-9, "closest approach {} against {}", d, want);
        let d = segment_point_distance(p0, p1, q0);
        let want = minimum(|s| lerp(p0, p1, s).distance(q0));
        prop_assert!((d - want).abs() < 1e-9, "segment to point {} against {}", d, want);
    }

    /// Never more than the true distance (so never unsafe), and exact up to 4 (the shortcut for
    /// far blocks only ever answers beyond that), for blocks of any size moving up to 8 a step.
    #[test]
    fn robot_block_distance_is_exact_near_and_a_lower_bound_far(
        (p0, p1) in point().prop_flat_map(|p| (Just(p), near(p, 1.5))),
        (c0, c1) in point().prop_flat_map(|c| (Just(c), near(c, 8.0))),
        half in (0.05f64..2.0, 0.05f64..2.0).prop_map(|(x, y)| Point::new(x, y)),
    ) {
        let d = robot_block_distance(p0, p1, c0, c1, half);
        let gap = |q: Point| (q.abs() - half).max(Point::ZERO).length();
        let want = minimum(|s| gap(lerp(p0, p1, s) - lerp(c0, c1, s)));
        prop_assert!(d <= want + 1e-9, "{} is more than the distance {}", d, want);
        if want <= 4.0 {
            prop_assert!((d - want).abs() < 1e-9, "{} against {}", d, want);
        }
    }
}

/// A block crossing a standing robot's side at 10 a step, 0.1 from it: the robot's offset from
/// the block changes sign along the motion, so no shortcut for far blocks may answer (the
/// offsets at both ends are 4.5 off the box along the motion, and only 0.1 across it).
#[test]
fn robot_block_distance_sees_a_fast_block_passing_close() {
    let (robot, half) = (Point::new(5.0, 0.6), Point::splat(0.5));
    let (c0, c1) = (Point::new(0.0, 0.0), Point::new(10.0, 0.0));
    let d = robot_block_distance(robot, robot, c0, c1, half);
    assert!((d - 0.1).abs() < 1e-9, "along x: {d}");
    let flip = |p: Point| Point::new(p.y, p.x);
    let d = robot_block_distance(flip(robot), flip(robot), flip(c0), flip(c1), half);
    assert!((d - 0.1).abs() < 1e-9, "along y: {d}");
}
