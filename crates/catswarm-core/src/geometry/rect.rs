use super::{segment_segment_distance, Point};

/// Distance from `p` to the closed box `[min, max]`, 0 inside.
#[inline]
pub fn point_rect_distance(p: Point, min: Point, max: Point) -> f64 {
    (p - p.clamp(min, max)).length()
}

/// Distance from segment `a`–`b` to the closed box `[min, max]`, 0 when they meet.
#[inline]
pub fn segment_rect_distance(a: Point, b: Point, min: Point, max: Point) -> f64 {
    let inside = |p: Point| p.x >= min.x && p.x <= max.x && p.y >= min.y && p.y <= max.y;
    if inside(a) || inside(b) {
        return 0.0;
    }
    let c = [min, Point::new(max.x, min.y), max, Point::new(min.x, max.y)];
    (0..4)
        .map(|i| segment_segment_distance(a, b, c[i], c[(i + 1) % 4]))
        .fold(f64::INFINITY, f64::min)
}
