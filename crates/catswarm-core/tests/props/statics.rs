//! `robot-static-obstacle` on a map: a move touches a blocked cell exactly when it comes within
//! 1e-9 of that cell's closed square, checked against every blocked cell of random maps by the
//! test's own distance (the least over the move, by ternary search), for moves of any length and
//! direction. The verifier walks only the columns and rows a move crosses; this finds a walk that
//! skips a cell.

use proptest::prelude::*;

use catswarm_core::scenario::{Format, Scenario, Source};
use catswarm_core::verify::{verify, Trajectories, ViolationKind};
use catswarm_core::Point;

const N: usize = 6;

/// Least distance from the move `a`–`b` to the closed square of side 1 about `c`.
fn distance_to_cell(a: Point, b: Point, c: Point) -> f64 {
    let gap = |s: f64| {
        let q = a + (b - a) * s - c;
        (q.abs() - Point::splat(0.5)).max(Point::ZERO).length()
    };
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..200 {
        let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
        if gap(m1) <= gap(m2) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    gap(lo).min(gap(0.0)).min(gap(1.0))
}

proptest! {
    #![proptest_config(super::config(4000, "tests/props/regressions/statics.txt"))]

    #[test]
    fn a_move_touches_a_blocked_cell_exactly_when_it_comes_within_1e_9_of_its_square(
        blocked in prop::collection::vec(prop::bool::weighted(0.25), N * N),
        start in any::<prop::sample::Index>(),
        end in (-1.0f64..N as f64, -1.0f64..N as f64),
        snap in any::<bool>(),
    ) {
        let free: Vec<usize> = (0..N * N).filter(|&k| !blocked[k]).collect();
        prop_assume!(!free.is_empty());
        let k = free[start.index(free.len())];
        let a = Point::new((k % N) as f64, (k / N) as f64);
        // Half the moves end on a cell centre or edge, where touching is exact.
        let b = if snap {
            Point::new((end.0 * 2.0).round() / 2.0, (end.1 * 2.0).round() / 2.0)
        } else {
            Point::new(end.0, end.1)
        };
        let mut map = format!("type octile\nheight {N}\nwidth {N}\nmap\n");
        for row in blocked.chunks(N) {
            map.extend(row.iter().map(|&x| if x { '@' } else { '.' }));
            map.push('\n');
        }
        let toml = format!(
            "[workspace]\nmap = \"m.map\"\n[[robots]]\nname = \"R\"\nstart = [{:?}, {:?}]\ngoal = [{:?}, {:?}]\n",
            a.x, a.y, a.x, a.y
        );
        let src = Source { path: "s.toml", stem: "s", text: &toml, format: Format::Toml };
        let sc = Scenario::load(src, &mut |_| Ok(("m.map".to_string(), map.clone())))
            .expect("a start on a free cell loads");
        let t = Trajectories { robots: vec![vec![a, b]], blocks: vec![] };
        let flagged = verify(&sc, &t)
            .violations
            .iter()
            .any(|v| v.kind == ViolationKind::RobotStaticObstacle);
        let touching: Vec<usize> = (0..N * N)
            .filter(|&c| blocked[c])
            .filter(|&c| {
                let centre = Point::new((c % N) as f64, (c / N) as f64);
                distance_to_cell(a, b, centre) <= 1e-9
            })
            .collect();
        prop_assert_eq!(flagged, !touching.is_empty(), "{} -> {}: touching {:?}\n{}", a, b, touching, map);
    }
}
