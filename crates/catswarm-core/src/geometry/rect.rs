use super::{segment_point_distance, Point};

/// Distance from `p` to the closed box `[min, max]`, 0 inside.
#[inline]
pub fn point_rect_distance(p: Point, min: Point, max: Point) -> f64 {
    (p - p.clamp(min, max)).length()
}

/// Whether segment `a`–`b` meets the closed box `[min, max]` (Liang–Barsky clipping).
#[inline]
fn segment_meets_rect(a: Point, b: Point, min: Point, max: Point) -> bool {
    let d = b - a;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-d.x, a.x - min.x),
        (d.x, max.x - a.x),
        (-d.y, a.y - min.y),
        (d.y, max.y - a.y),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

/// Distance from segment `a`–`b` to the closed box `[min, max]`, 0 when they meet.
///
/// Apart, the least distance between a segment and a box is reached at a vertex of one of them:
/// an end of the segment, or a corner of the box.
///
/// # Example
/// ```
/// use catswarm_core::geometry::{segment_rect_distance, Point};
/// let (lo, hi) = (Point::new(0.0, 0.0), Point::new(1.0, 1.0));
/// assert_eq!(segment_rect_distance(Point::new(-1.0, 0.5), Point::new(2.0, 0.5), lo, hi), 0.0);
/// let d = segment_rect_distance(Point::new(3.0, 0.0), Point::new(0.0, 3.0), lo, hi);
/// assert!((d - 0.5f64.sqrt()).abs() < 1e-12);
/// ```
#[inline]
pub fn segment_rect_distance(a: Point, b: Point, min: Point, max: Point) -> f64 {
    if segment_meets_rect(a, b, min, max) {
        return 0.0;
    }
    let ends = point_rect_distance(a, min, max).min(point_rect_distance(b, min, max));
    [min, Point::new(max.x, min.y), max, Point::new(min.x, max.y)]
        .into_iter()
        .map(|c| segment_point_distance(a, b, c))
        .fold(ends, f64::min)
}

/// Least distance between a robot moving `p0`→`p1` and block `[c0 ± half]`→`[c1 ± half]` over one
/// step: in the block's frame the robot's motion is the segment `p0 - c0` → `p1 - c1`.
#[inline]
pub fn robot_block_distance(p0: Point, p1: Point, c0: Point, c1: Point, half: Point) -> f64 {
    let (a, b) = (p0 - c0, p1 - c1);
    // Far apart on either axis: the gap on that axis bounds the distance from below, and most
    // pairs are far, so skip the exact test.
    let gap = (a.abs().min(b.abs()) - half).max(Point::ZERO);
    if a.x.signum() == b.x.signum() && a.y.signum() == b.y.signum() && gap.max_element() > 4.0 {
        return gap.max_element();
    }
    segment_rect_distance(a, b, -half, half)
}
