use super::Point;

/// The point of segment `a`–`b` nearest to `p`.
#[inline]
pub(crate) fn closest_point_on_segment(a: Point, b: Point, p: Point) -> Point {
    let d = b - a;
    let l = d.length_squared();
    let t = if l == 0.0 {
        0.0
    } else {
        ((p - a).dot(d) / l).clamp(0.0, 1.0)
    };
    a + d * t
}

/// Distance from point `p` to segment `a`–`b`.
///
/// # Example
/// ```
/// use catswarm_core::geometry::{segment_point_distance, Point};
/// let d = segment_point_distance(Point::new(0.0, 0.0), Point::new(2.0, 0.0), Point::new(1.0, 1.0));
/// assert!((d - 1.0).abs() < 1e-12);
/// ```
#[inline]
pub fn segment_point_distance(a: Point, b: Point, p: Point) -> f64 {
    closest_point_on_segment(a, b, p).distance(p)
}

/// [`segment_point_distance`] squared: the number it takes the root of, bit for bit.
#[inline]
pub fn segment_point_distance_squared(a: Point, b: Point, p: Point) -> f64 {
    closest_point_on_segment(a, b, p).distance_squared(p)
}

#[inline]
fn orient(p: Point, q: Point, r: Point) -> f64 {
    (q - p).perp_dot(r - p)
}

/// Distance between segments `a`–`b` and `c`–`d` (0 when they cross).
#[inline]
pub fn segment_segment_distance(a: Point, b: Point, c: Point, d: Point) -> f64 {
    let (o1, o2, o3, o4) = (
        orient(a, b, c),
        orient(a, b, d),
        orient(c, d, a),
        orient(c, d, b),
    );
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return 0.0;
    }
    segment_point_distance(a, b, c)
        .min(segment_point_distance(a, b, d))
        .min(segment_point_distance(c, d, a))
        .min(segment_point_distance(c, d, b))
}

/// Least distance between two points moving linearly and together over one step: `p0`→`p1` and
/// `q0`→`q1`. This is what makes a swap or a crossing between whole steps visible.
#[inline]
pub fn closest_approach(p0: Point, p1: Point, q0: Point, q1: Point) -> f64 {
    closest_approach_squared(p0, p1, q0, q1).sqrt()
}

/// [`closest_approach`] squared: the number it takes the root of, bit for bit.
#[inline]
pub fn closest_approach_squared(p0: Point, p1: Point, q0: Point, q1: Point) -> f64 {
    let r = p0 - q0;
    let d = (p1 - p0) - (q1 - q0);
    let l = d.length_squared();
    let t = if l == 0.0 {
        0.0
    } else {
        (-r.dot(d) / l).clamp(0.0, 1.0)
    };
    (r + d * t).length_squared()
}
