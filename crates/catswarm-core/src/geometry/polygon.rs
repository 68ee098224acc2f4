use super::{segment_point_distance, segment_segment_distance, Point};

/// Even-odd point-in-polygon test.
pub fn point_in_polygon(p: Point, poly: &[Point]) -> bool {
    let mut inside = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a.y > p.y) != (b.y > p.y) {
            let x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
            if x > p.x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Distance from `p` to the polygon's boundary.
pub fn polygon_distance(p: Point, poly: &[Point]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| segment_point_distance(poly[i], poly[(i + 1) % n], p))
        .fold(f64::INFINITY, f64::min)
}

/// Whether segment `a`–`b` passes through the polygon's interior (more than 1e-6 inside).
///
/// Exact rather than sampled: the segment enters the interior iff an end point is strictly inside,
/// or it properly crosses an edge, or a piece of it between two consecutive boundary contacts has
/// its midpoint strictly inside.
pub fn segment_enters_polygon(a: Point, b: Point, poly: &[Point]) -> bool {
    let strictly_inside = |p: Point| point_in_polygon(p, poly) && polygon_distance(p, poly) > 1e-6;
    if strictly_inside(a) || strictly_inside(b) {
        return true;
    }
    let n = poly.len();
    let d = b - a;
    let len2 = d.length_squared();
    // Parameters along a–b where it meets the boundary (crossings and touching vertices).
    let mut ts = vec![0.0, 1.0];
    for i in 0..n {
        let (c, e) = (poly[i], poly[(i + 1) % n]);
        if segment_segment_distance(a, b, c, e) > 1e-9 {
            continue;
        }
        for q in [c, e] {
            if len2 > 0.0 && segment_point_distance(a, b, q) <= 1e-9 {
                ts.push(((q - a).dot(d) / len2).clamp(0.0, 1.0));
            }
        }
        let f = e - c;
        let den = d.perp_dot(f);
        if den.abs() > 1e-300 {
            let t = (c - a).perp_dot(f) / den;
            if (0.0..=1.0).contains(&t) {
                ts.push(t);
            }
        }
    }
    ts.sort_by(f64::total_cmp);
    ts.windows(2)
        .any(|w| w[1] - w[0] > 1e-12 && strictly_inside(a + d * ((w[0] + w[1]) * 0.5)))
}
