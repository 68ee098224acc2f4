//! The verifier's own geometry, written from the contract and kept apart from `crate::geometry`
//! so that a bug in the planner's tests cannot hide a bug in the verifier's.

use crate::geometry::Point;

/// `|(x, y)|`. Plain `sqrt` rather than libm's `hypot` (check.py's): several times faster, and
/// the two differ by at most an ulp, far inside every tolerance here.
#[inline]
fn len(x: f64, y: f64) -> f64 {
    (x * x + y * y).sqrt()
}

/// Distance from `p` to segment `a`–`b` (clamped projection, as check.py computes it).
#[inline]
pub(super) fn seg_point_dist(a: Point, b: Point, p: Point) -> f64 {
    let d = b - a;
    let l = d.x * d.x + d.y * d.y;
    let t = if l == 0.0 {
        0.0
    } else {
        (((p.x - a.x) * d.x + (p.y - a.y) * d.y) / l).clamp(0.0, 1.0)
    };
    len(a.x + t * d.x - p.x, a.y + t * d.y - p.y)
}

/// Least distance between two points that move linearly over the same interval,
/// `p0`→`p1` and `q0`→`q1`.
#[inline]
pub(super) fn closest_approach(p0: Point, p1: Point, q0: Point, q1: Point) -> f64 {
    let (rx, ry) = (p0.x - q0.x, p0.y - q0.y);
    let (dx, dy) = ((p1.x - p0.x) - (q1.x - q0.x), (p1.y - p0.y) - (q1.y - q0.y));
    let l = dx * dx + dy * dy;
    let t = if l == 0.0 {
        0.0
    } else {
        (-(rx * dx + ry * dy) / l).clamp(0.0, 1.0)
    };
    len(rx + t * dx, ry + t * dy)
}

/// Whether segment `a`–`b` meets the closed box `[lo, hi]` (Liang–Barsky clipping).
#[inline]
pub(super) fn seg_meets_box(a: Point, b: Point, lo: Point, hi: Point) -> bool {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (a, d, lo, hi) in [(a.x, b.x - a.x, lo.x, hi.x), (a.y, b.y - a.y, lo.y, hi.y)] {
        if d == 0.0 {
            if a < lo || a > hi {
                return false;
            }
        } else {
            let (ta, tb) = ((lo - a) / d, (hi - a) / d);
            let (ta, tb) = if ta <= tb { (ta, tb) } else { (tb, ta) };
            t0 = t0.max(ta);
            t1 = t1.min(tb);
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

/// Distance from `p` to the closed box `[lo, hi]`, 0 inside.
#[inline]
pub(super) fn point_box_dist(p: Point, lo: Point, hi: Point) -> f64 {
    let dx = (lo.x - p.x).max(p.x - hi.x).max(0.0);
    let dy = (lo.y - p.y).max(p.y - hi.y).max(0.0);
    len(dx, dy)
}

/// Distance from segment `a`–`b` to the closed box `[lo, hi]`, 0 when they meet. Two disjoint
/// convex shapes are closest at a vertex of one of them, so the segment's ends against the box
/// and the box's corners against the segment cover every case.
#[inline]
pub(super) fn seg_box_dist(a: Point, b: Point, lo: Point, hi: Point) -> f64 {
    if seg_meets_box(a, b, lo, hi) {
        return 0.0;
    }
    let corners = [lo, Point::new(hi.x, lo.y), hi, Point::new(lo.x, hi.y)];
    corners.iter().map(|&c| seg_point_dist(a, b, c)).fold(
        point_box_dist(a, lo, hi).min(point_box_dist(b, lo, hi)),
        f64::min,
    )
}

/// Even-odd ray casting, half-open in y (check.py's `point_in_poly`).
pub(super) fn point_in_poly(p: Point, poly: &[Point]) -> bool {
    let mut inside = false;
    let n = poly.len();
    for i in 0..n {
        let (u, v) = (poly[i], poly[(i + 1) % n]);
        if (u.y > p.y) != (v.y > p.y) {
            let x = u.x + (p.y - u.y) * (v.x - u.x) / (v.y - u.y);
            if x > p.x {
                inside = !inside;
            }
        }
    }
    inside
}

/// The parameters `t` (unclamped) where `a + t d` lies within `r` of the segment `u`–`v`: the
/// line's chord through that capsule. The capsule is convex, so the chord is one interval: the
/// hull of its chords through the two end discs and the middle rectangle. `d` must be non-zero.
fn capsule_chord(a: Point, d: Point, u: Point, v: Point, r: f64) -> Option<(f64, f64)> {
    let dd = d.dot(d);
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for c in [u, v] {
        let w = a - c;
        let (b, cc) = (d.dot(w), w.dot(w) - r * r);
        let disc = b * b - dd * cc;
        if disc >= 0.0 {
            let s = disc.sqrt();
            lo = lo.min((-b - s) / dd);
            hi = hi.max((-b + s) / dd);
        }
    }
    let e = v - u;
    let len = e.length();
    if len > 0.0 {
        let (ex, ey) = (e.x / len, e.y / len);
        let w = a - u;
        // Along the edge: s(t) in [0, len]; across it: n(t) in [-r, r]; both linear in t.
        let slabs = [
            (w.x * ex + w.y * ey, d.x * ex + d.y * ey, 0.0, len),
            (w.y * ex - w.x * ey, d.y * ex - d.x * ey, -r, r),
        ];
        let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
        for (s0, ds, smin, smax) in slabs {
            if ds == 0.0 {
                if s0 < smin || s0 > smax {
                    t0 = f64::INFINITY;
                }
            } else {
                let (ta, tb) = ((smin - s0) / ds, (smax - s0) / ds);
                t0 = t0.max(ta.min(tb));
                t1 = t1.min(ta.max(tb));
            }
        }
        if t0 <= t1 {
            lo = lo.min(t0);
            hi = hi.max(t1);
        }
    }
    (lo <= hi).then_some((lo, hi))
}

/// Whether segment `a`–`b` holds a point inside `poly` farther than `margin` from its boundary,
/// computed exactly: the parts of the segment within `margin` of some edge are a union of
/// intervals (one per edge); between them the segment cannot cross the boundary, so one point per
/// gap decides that gap.
pub(super) fn seg_enters_poly(a: Point, b: Point, poly: &[Point], margin: f64) -> bool {
    let n = poly.len();
    let d = b - a;
    if d.x == 0.0 && d.y == 0.0 {
        return point_in_poly(a, poly)
            && (0..n).all(|i| seg_point_dist(poly[i], poly[(i + 1) % n], a) > margin);
    }
    let mut near: Vec<(f64, f64)> = (0..n)
        .filter_map(|i| capsule_chord(a, d, poly[i], poly[(i + 1) % n], margin))
        .filter(|&(lo, hi)| hi >= 0.0 && lo <= 1.0)
        .collect();
    near.sort_by(|x, y| x.0.total_cmp(&y.0));
    let probe = |s: f64, e: f64| s < e && point_in_poly(a + d * (0.5 * (s + e)), poly);
    let mut free_from = 0.0f64;
    for (lo, hi) in near {
        if probe(free_from, lo.min(1.0)) {
            return true;
        }
        free_from = free_from.max(hi);
        if free_from >= 1.0 {
            return false;
        }
    }
    probe(free_from, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, y: f64) -> Point {
        Point::new(x, y)
    }

    #[test]
    fn segment_box_distance_cases() {
        let (lo, hi) = (p(0.0, 0.0), p(1.0, 1.0));
        assert_eq!(seg_box_dist(p(-1.0, 0.5), p(2.0, 0.5), lo, hi), 0.0);
        assert!((seg_box_dist(p(-1.0, 2.0), p(2.0, 2.0), lo, hi) - 1.0).abs() < 1e-12);
        // Passing a corner diagonally.
        let d = seg_box_dist(p(1.0, 2.0), p(2.0, 1.0), lo, hi);
        assert!((d - 0.5f64.sqrt()).abs() < 1e-12);
        assert_eq!(seg_box_dist(p(0.5, 0.5), p(0.5, 0.5), lo, hi), 0.0);
    }

    #[test]
    fn polygon_entry_exact() {
        let tri = [p(0.0, 0.0), p(4.0, 0.0), p(0.0, 4.0)];
        // Through the middle.
        assert!(seg_enters_poly(p(-1.0, 1.0), p(5.0, 1.0), &tri, 1e-6));
        // Along an edge: touching is allowed.
        assert!(!seg_enters_poly(p(-1.0, 0.0), p(5.0, 0.0), &tri, 1e-6));
        // Clipping the corner at (4, 0) by a hair more than the margin.
        assert!(seg_enters_poly(p(3.9, -0.1), p(4.0, 0.001), &tri, 1e-6));
        assert!(!seg_enters_poly(p(5.0, 0.0), p(5.0, 3.0), &tri, 1e-6));
        // A point at rest inside, and one on the boundary.
        assert!(seg_enters_poly(p(1.0, 1.0), p(1.0, 1.0), &tri, 1e-6));
        assert!(!seg_enters_poly(p(2.0, 2.0), p(2.0, 2.0), &tri, 1e-6));
        // At rest inside but within the margin of each edge: not deep enough.
        for q in [p(1e-7, 1.0), p(1.0, 1e-7), p(2.0 - 1e-7, 2.0 - 1e-7)] {
            assert!(!seg_enters_poly(q, q, &tri, 1e-6), "{q}");
        }
        // Parallel to an edge, inside but within the margin of it: not deep enough; just past
        // the margin: deep.
        assert!(!seg_enters_poly(p(0.5, 0.5e-6), p(3.0, 0.5e-6), &tri, 1e-6));
        assert!(!seg_enters_poly(p(0.5e-6, 0.5), p(0.5e-6, 3.0), &tri, 1e-6));
        assert!(seg_enters_poly(p(0.5, 2e-6), p(3.0, 2e-6), &tri, 1e-6));
        assert!(seg_enters_poly(p(2e-6, 0.5), p(2e-6, 3.0), &tri, 1e-6));
        // Straight up through the middle, and straight up beside it.
        assert!(seg_enters_poly(p(1.0, -1.0), p(1.0, 5.0), &tri, 1e-6));
        assert!(!seg_enters_poly(p(-1.0, -1.0), p(-1.0, 5.0), &tri, 1e-6));
    }

    /// A random star-shaped polygon (simple, often not convex) about the origin, and a random
    /// move near it.
    fn star_and_move(rng: &mut rand_chacha::ChaCha8Rng) -> (Vec<Point>, Point, Point) {
        use rand::Rng;
        let n = rng.gen_range(3..9);
        let mut angles: Vec<f64> = (0..n)
            .map(|_| rng.gen_range(0.0..std::f64::consts::TAU))
            .collect();
        angles.sort_by(f64::total_cmp);
        let poly: Vec<Point> = angles
            .iter()
            .map(|a| {
                let r = rng.gen_range(0.2..2.0);
                p(r * a.cos(), r * a.sin())
            })
            .collect();
        let a = p(rng.gen_range(-2.5..2.5), rng.gen_range(-2.5..2.5));
        let b = a + p(rng.gen_range(-1.5..1.5), rng.gen_range(-1.5..1.5));
        (poly, a, b)
    }

    /// Dense sampling (check.py's method with 4,001 points instead of 33) never finds a deep
    /// point that the exact test misses, on random star-shaped (so simple, often non-convex)
    /// polygons and random moves.
    #[test]
    fn polygon_entry_finds_whatever_sampling_finds() {
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let (mut hits, mut both) = (0, 0);
        for _ in 0..2000 {
            let (poly, a, b) = star_and_move(&mut rng);
            let exact = seg_enters_poly(a, b, &poly, 1e-6);
            let n = poly.len();
            let sampled = (0..=4000).any(|k| {
                let q = a + (b - a) * (k as f64 / 4000.0);
                point_in_poly(q, &poly)
                    && (0..n).all(|i| seg_point_dist(poly[i], poly[(i + 1) % n], q) > 1e-6)
            });
            assert!(
                exact || !sampled,
                "sampling finds an entry the exact test misses: {a} {b} {poly:?}"
            );
            hits += exact as usize;
            both += (exact && sampled) as usize;
        }
        // The random moves do enter polygons, and sampling nearly always agrees.
        assert!(hits > 300 && both * 100 >= hits * 99, "{hits} {both}");
    }

    /// Whether `q` is inside `poly` by its winding number (angles summed), not by ray casting.
    fn winds(q: Point, poly: &[Point]) -> bool {
        let n = poly.len();
        let turn: f64 = (0..n)
            .map(|i| {
                let (u, v) = (poly[i] - q, poly[(i + 1) % n] - q);
                u.perp_dot(v).atan2(u.dot(v))
            })
            .sum();
        turn.abs() > std::f64::consts::PI
    }

    /// Two-sided, with a margin (0.05) large enough for sampling to see: every move that samples
    /// show going deeper than the margin inside a polygon is an entry for the exact test, and
    /// every entry it reports has samples deeper than the margin less 1e-3 (depth changes by at
    /// most the samples' spacing, under 6e-4). Inside is judged here by winding number, so ray
    /// casting (`point_in_poly`) is checked too.
    #[test]
    fn polygon_entry_is_bracketed_by_sampling_at_two_margins() {
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (m, mut entries, mut misses) = (0.05, 0, 0);
        for _ in 0..1000 {
            let (poly, a, b) = star_and_move(&mut rng);
            let n = poly.len();
            let deep = |margin: f64| {
                (0..=4000).any(|k| {
                    let q = a + (b - a) * (k as f64 / 4000.0);
                    winds(q, &poly)
                        && (0..n).all(|i| seg_point_dist(poly[i], poly[(i + 1) % n], q) > margin)
                })
            };
            let exact = seg_enters_poly(a, b, &poly, m);
            assert!(exact || !deep(m), "a deep point missed: {a} {b} {poly:?}");
            assert!(
                !exact || deep(m - 1e-3),
                "an entry no sample sees: {a} {b} {poly:?}"
            );
            entries += exact as usize;
            misses += (!exact) as usize;
        }
        assert!(entries > 100 && misses > 100, "{entries} {misses}");
    }

    #[test]
    fn closest_approach_of_a_swap_is_zero() {
        assert_eq!(
            closest_approach(p(0.0, 0.0), p(1.0, 0.0), p(1.0, 0.0), p(0.0, 0.0)),
            0.0
        );
    }
}
