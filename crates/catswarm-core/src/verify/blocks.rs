//! The moving blocks' rows, checked against the scenario: `moving-obstacle` (the contract's rules
//! for any block: its start, its speed, never inside a static obstacle nor outside the workspace)
//! and `moving-obstacle-rule` (catswarm's blocks are deterministic from the seed, so each row must
//! be exactly where the rule puts it).
//!
//! The rule is replayed here from its documentation (docs/method.md, "Moving obstacles"), with
//! the verifier's own geometry: no code is shared with the simulator's blocks, and a test checks
//! that the two agree on many random scenarios.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::geom::{point_box_dist, point_in_poly, seg_meets_box};
use super::{Violation, ViolationKind, EPS, POS_TOL};
use crate::geometry::{Point, Shape};
use crate::scenario::{Boundary, Scenario};

/// How far a block's box is shrunk for the contract's checks (check.py's slack): touching a
/// wall or an obstacle is not overlapping it.
const SHRINK: f64 = 1e-6;

/// The eight directions a blocked block may draw from, in the documented order: east first, then
/// counter-clockwise.
const DIRECTIONS: [(f64, f64); 8] = [
    (1.0, 0.0),
    (1.0, 1.0),
    (0.0, 1.0),
    (-1.0, 1.0),
    (-1.0, 0.0),
    (-1.0, -1.0),
    (0.0, -1.0),
    (1.0, -1.0),
];

/// Every block violation over steps `0..len`, per step.
pub(super) fn check(sc: &Scenario, blocks: &[Vec<Point>], len: usize) -> Vec<Vec<Violation>> {
    let mut out = vec![Vec::new(); len];
    let expected = replay(sc, len.saturating_sub(1));
    for (k, track) in blocks.iter().enumerate() {
        let name = &sc.moving[k].name;
        let v = |kind, t, distance| Violation {
            kind,
            step: t,
            agents: vec![name.clone()],
            distance,
        };
        let mut off_rule = false;
        for t in 0..len {
            if let Some(d) = moves_wrongly(sc, k, track, t) {
                out[t].push(v(ViolationKind::MovingObstacle, t, d));
            }
            // One entry where the block leaves the rule's track, not one per step after.
            let d = track[t].distance(expected[k][t]);
            let off = d.is_nan() || d > POS_TOL;
            if off && !off_rule {
                out[t].push(v(ViolationKind::MovingObstacleRule, t, Some(d)));
            }
            off_rule = off;
        }
    }
    out
}

/// The contract's `moving-obstacle` rule for block `k` at step `t`: `Some(measure)` when it is
/// broken (the distance from the centre at step 0, the move's larger component for a step too
/// long, `None` for a box outside the workspace or in a static obstacle).
fn moves_wrongly(sc: &Scenario, k: usize, track: &[Point], t: usize) -> Option<Option<f64>> {
    let b = &sc.moving[k];
    let c = track[t];
    if t == 0 {
        let d = c.distance(b.center);
        if d.is_nan() || d > POS_TOL {
            return Some(Some(d));
        }
    } else {
        let step = (c - track[t - 1]).abs();
        let speed = b.velocity.x.abs().max(b.velocity.y.abs());
        let longest = step.x.max(step.y);
        if longest.is_nan() || longest > speed + POS_TOL {
            return Some(Some(longest));
        }
    }
    let half = b.size * 0.5 - Point::splat(SHRINK);
    let (lo, hi) = (c - half, c + half);
    (!box_in_workspace(sc, lo, hi) || box_in_static(sc, lo, hi)).then_some(None)
}

/// Whether the closed box `[lo, hi]` lies inside the workspace: its corners inside the rect or the
/// circle (with the boundary's slack), inside the map's box `[-0.5, W - 0.5]`.
fn box_in_workspace(sc: &Scenario, lo: Point, hi: Point) -> bool {
    let (w, h) = (sc.world.width, sc.world.height);
    match sc.world.boundary {
        Boundary::Map => lo.x >= -0.5 && lo.y >= -0.5 && hi.x <= w - 0.5 && hi.y <= h - 0.5,
        Boundary::Rect => lo.x >= -EPS && lo.y >= -EPS && hi.x <= w + EPS && hi.y <= h + EPS,
        Boundary::Circle => {
            let (c, r) = (Point::new(w / 2.0, h / 2.0), w.min(h) / 2.0);
            let corners = [lo, Point::new(hi.x, lo.y), hi, Point::new(lo.x, hi.y)];
            corners.iter().all(|&q| q.distance(c) <= r + EPS)
        }
    }
}

/// Whether the open box `(lo, hi)` overlaps the inside of a static obstacle as written, or a
/// blocked map cell's square.
fn box_in_static(sc: &Scenario, lo: Point, hi: Point) -> bool {
    let shapes = sc.world.obstacles.iter().any(|s| match s {
        Shape::Circle { center, radius } => point_box_dist(*center, lo, hi) < radius - EPS,
        Shape::Rect { min, max } => min.x < hi.x && max.x > lo.x && min.y < hi.y && max.y > lo.y,
        Shape::Polygon(v) => box_meets_polygon(lo, hi, v),
    });
    shapes || box_in_blocked_cell(sc, lo, hi)
}

/// Whether the open box `(lo, hi)` and a polygon's inside overlap: the box's centre is inside,
/// a vertex lies strictly inside the box, or an edge passes through the box's inside.
fn box_meets_polygon(lo: Point, hi: Point, v: &[Point]) -> bool {
    if point_in_poly((lo + hi) * 0.5, v) {
        return true;
    }
    let strictly_in = |p: &Point| p.x > lo.x && p.x < hi.x && p.y > lo.y && p.y < hi.y;
    if v.iter().any(strictly_in) {
        return true;
    }
    // Otherwise the outline must cross the box's inside (shrunk a hair: touching is not entering).
    let (ilo, ihi) = (lo + Point::splat(1e-9), hi - Point::splat(1e-9));
    (0..v.len()).any(|i| seg_meets_box(v[i], v[(i + 1) % v.len()], ilo, ihi))
}

/// Whether the open box `(lo, hi)` overlaps the square of a blocked map cell.
fn box_in_blocked_cell(sc: &Scenario, lo: Point, hi: Point) -> bool {
    let Some(map) = sc.world.map.as_deref() else {
        return false;
    };
    let g = map.cells();
    let (x0, x1) = ((lo.x - 0.5).floor() as i64, (hi.x + 0.5).ceil() as i64);
    let (y0, y1) = ((lo.y - 0.5).floor() as i64, (hi.y + 0.5).ceil() as i64);
    (x0..=x1).any(|cx| {
        (y0..=y1).any(|cy| {
            let (x, y) = (cx as f64, cy as f64);
            let overlap = x - 0.5 < hi.x && x + 0.5 > lo.x && y - 0.5 < hi.y && y + 0.5 > lo.y;
            let inside = cx >= 0 && cy >= 0 && (cx as usize) < g.width && (cy as usize) < g.height;
            // Outside the map everything is blocked.
            overlap && (!inside || *g.get(cx as usize, cy as usize))
        })
    })
}

/// The blocks' centres at steps `0..=steps` by the documented rule, in scenario order.
///
/// Every step the blocks move one after another in scenario order. A block goes to `c + v` if its
/// box fits there; otherwise it reflects the blocked components of its velocity (`vx` when
/// `c + (vx, 0)` does not fit, `vy` likewise; both when both fit, a corner) and goes to `c + r` if
/// that fits; otherwise it draws one of the directions of [`DIRECTIONS`] times its speed
/// `max(|vx|, |vy|)` that fit, uniformly (`gen_range(0..n)` on ChaCha8 seeded with the scenario's
/// seed, stream 1), and takes it as its velocity; with none it stays and keeps its velocity. A box
/// fits where it lies inside the workspace, overlaps no static obstacle's inside, and overlaps no
/// other block where that block is at the start of the step nor where it went this step.
pub fn replay(sc: &Scenario, steps: usize) -> Vec<Vec<Point>> {
    let m = sc.moving.len();
    let half: Vec<Point> = sc.moving.iter().map(|b| b.size * 0.5).collect();
    let mut at: Vec<Point> = sc.moving.iter().map(|b| b.center).collect();
    let mut vel: Vec<Point> = sc.moving.iter().map(|b| b.velocity).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(sc.seed);
    rng.set_stream(1);
    let mut tracks: Vec<Vec<Point>> = at.iter().map(|&c| vec![c]).collect();
    if m == 0 {
        return tracks;
    }
    for _ in 0..steps {
        let mut went: Vec<Point> = Vec::with_capacity(m);
        for k in 0..m {
            let fits = |c: Point| {
                let (lo, hi) = (c - half[k], c + half[k]);
                let clear_of = |o: Point, j: usize| {
                    let gap = (c - o).abs() - (half[k] + half[j]);
                    !(gap.x < 0.0 && gap.y < 0.0)
                };
                box_in_workspace(sc, lo, hi)
                    && !box_in_static(sc, lo, hi)
                    && (0..m).all(|j| {
                        j == k
                            || (clear_of(at[j], j) && went.get(j).is_none_or(|&p| clear_of(p, j)))
                    })
            };
            let (c, v) = (at[k], vel[k]);
            let chosen = if fits(c + v) {
                Some(v)
            } else {
                let x_ok = fits(c + Point::new(v.x, 0.0));
                let y_ok = fits(c + Point::new(0.0, v.y));
                let r = if x_ok && y_ok {
                    -v
                } else {
                    Point::new(if x_ok { v.x } else { -v.x }, if y_ok { v.y } else { -v.y })
                };
                if fits(c + r) {
                    Some(r)
                } else {
                    let s = v.x.abs().max(v.y.abs());
                    let free: Vec<Point> = DIRECTIONS
                        .iter()
                        .map(|&(dx, dy)| Point::new(dx, dy) * s)
                        .filter(|&d| s > 0.0 && fits(c + d))
                        .collect();
                    (!free.is_empty()).then(|| free[rng.gen_range(0..free.len())])
                }
            };
            match chosen {
                Some(d) => {
                    vel[k] = d;
                    went.push(c + d);
                }
                None => went.push(c),
            }
        }
        at = went;
        for (track, &c) in tracks.iter_mut().zip(&at) {
            track.push(c);
        }
    }
    tracks
}
