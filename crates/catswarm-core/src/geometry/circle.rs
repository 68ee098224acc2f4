use super::{segment_point_distance, Point};

/// Signed clearance of segment `a`–`b` from the disc: distance to the centre less the radius
/// (negative when the segment enters the disc).
#[inline]
pub fn segment_circle_distance(a: Point, b: Point, center: Point, radius: f64) -> f64 {
    segment_point_distance(a, b, center) - radius
}

/// The smallest circle enclosing `points` (Welzl's algorithm, iterative form; deterministic,
/// so no seed is needed). Returns centre and radius.
pub fn smallest_enclosing_circle(points: &[Point]) -> (Point, f64) {
    let contains = |c: (Point, f64), p: Point| p.distance(c.0) <= c.1 * (1.0 + 1e-12) + 1e-12;
    let mut c = (points[0], 0.0);
    for i in 1..points.len() {
        if contains(c, points[i]) {
            continue;
        }
        c = (points[i], 0.0);
        for j in 0..i {
            if contains(c, points[j]) {
                continue;
            }
            c = (
                (points[i] + points[j]) * 0.5,
                points[i].distance(points[j]) * 0.5,
            );
            for k in 0..j {
                if !contains(c, points[k]) {
                    c = circumcircle(points[i], points[j], points[k]);
                }
            }
        }
    }
    c
}

fn circumcircle(a: Point, b: Point, c: Point) -> (Point, f64) {
    let (bx, by) = (b.x - a.x, b.y - a.y);
    let (cx, cy) = (c.x - a.x, c.y - a.y);
    let d = 2.0 * (bx * cy - by * cx);
    if d.abs() < 1e-300 {
        // Collinear: the circle on the two farthest points.
        let pairs = [(a, b), (a, c), (b, c)];
        let (p, q) = pairs
            .into_iter()
            .max_by(|x, y| x.0.distance(x.1).total_cmp(&y.0.distance(y.1)))
            .expect("three pairs");
        return ((p + q) * 0.5, p.distance(q) * 0.5);
    }
    let ux = (cy * (bx * bx + by * by) - by * (cx * cx + cy * cy)) / d;
    let uy = (bx * (cx * cx + cy * cy) - cx * (bx * bx + by * by)) / d;
    let center = Point::new(a.x + ux, a.y + uy);
    let r = center
        .distance(a)
        .max(center.distance(b))
        .max(center.distance(c));
    (center, r)
}
