//! Small geometry: points, the obstacle shapes of a scenario, and each distance or intersection
//! test once (one file per pair of shapes, as parry does).

mod circle;
mod polygon;
mod rect;
mod segment;

pub use circle::{segment_circle_distance, smallest_enclosing_circle};
pub use polygon::{point_in_polygon, polygon_distance, segment_enters_polygon};
pub use rect::{point_rect_distance, robot_block_distance, segment_rect_distance};
pub use segment::{
    closest_approach, closest_approach_squared, segment_point_distance,
    segment_point_distance_squared, segment_segment_distance,
};

/// Tolerance on the contract's distances. The verifier flags a distance below `limit - 1e-7`;
/// the planners allow down to `limit - 1e-9` (`limit + MARGIN`), so robots on neighbouring cells
/// of a unit grid (exactly one separation apart) are allowed, and rounding can never make a
/// violation.
pub const MARGIN: f64 = -1e-9;

/// Two positions this close are the same point (a robot on its goal, on its refuge).
pub const SAME_POINT: f64 = 1e-9;

/// A position or displacement in the plane (world units).
pub type Point = glam::DVec2;

/// `d2.sqrt() < c` for a sum of squares `d2` (never below 0), the same answer, with the root
/// taken only near the bound ([`below_by_square`]): the safety tests compare a distance with the
/// separation for every neighbour they ask, and a root costs a dozen cycles or more.
///
/// # Example
/// ```
/// use catswarm_core::geometry::root_below;
/// assert!(root_below(0.81, 1.0));
/// assert!(!root_below(1.0, 1.0));
/// assert!(!root_below(f64::NAN, 1.0));
/// ```
#[inline(always)]
pub fn root_below(d2: f64, c: f64) -> bool {
    below_by_square(d2, c).unwrap_or_else(|| d2.sqrt() < c)
}

/// `Some(d2 < c²)` where that is the answer of a root of the sum of squares `d2` compared with
/// `c` (or with a bound computed from the root), taken without the root; `None` where the root
/// must be taken: `d2` within a relative 1e-9 of `c²`, or a `c` under 1e-100 (its square may
/// underflow; a separation of 0 makes it negative) or NaN. Exact: below `c²(1 - 1e-9)` (its
/// rounding is a relative 1e-16 or so, a root's and a division's as small) the root is below
/// `c` by far more than its own rounding; above `c²(1 + 1e-9)`, above it.
#[inline(always)]
pub fn below_by_square(d2: f64, c: f64) -> Option<bool> {
    let c2 = c * c;
    if c.is_nan() || c < 1e-100 {
        None
    } else if d2 < c2 * (1.0 - 1e-9) {
        Some(true)
    } else if d2 > c2 * (1.0 + 1e-9) {
        Some(false)
    } else {
        None
    }
}

/// A static obstacle shape as a scenario writes it.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A disc.
    Circle { center: Point, radius: f64 },
    /// A closed axis-aligned rectangle, `min` the lower-left corner.
    Rect { min: Point, max: Point },
    /// A simple polygon, vertices in order (either orientation), at least 3.
    Polygon(Vec<Point>),
}

/// An axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    pub min: Point,
    pub max: Point,
}

impl Aabb {
    /// The box around a set of points; `None` for no points.
    pub fn around(points: impl IntoIterator<Item = Point>) -> Option<Aabb> {
        let mut it = points.into_iter();
        let first = it.next()?;
        Some(it.fold(
            Aabb {
                min: first,
                max: first,
            },
            |b, p| Aabb {
                min: b.min.min(p),
                max: b.max.max(p),
            },
        ))
    }

    /// This box grown by `margin` on every side.
    pub fn expand(self, margin: f64) -> Aabb {
        Aabb {
            min: self.min - Point::splat(margin),
            max: self.max + Point::splat(margin),
        }
    }
}

impl Shape {
    /// The shape's bounding box.
    pub fn aabb(&self) -> Aabb {
        match self {
            Shape::Circle { center, radius } => Aabb {
                min: *center - Point::splat(*radius),
                max: *center + Point::splat(*radius),
            },
            Shape::Rect { min, max } => Aabb {
                min: *min,
                max: *max,
            },
            Shape::Polygon(v) => Aabb::around(v.iter().copied()).expect("validated polygon"),
        }
    }

    /// Distance from `p` to the shape, 0 on or inside it.
    pub fn distance(&self, p: Point) -> f64 {
        match self {
            Shape::Circle { center, radius } => (p.distance(*center) - radius).max(0.0),
            Shape::Rect { min, max } => point_rect_distance(p, *min, *max),
            Shape::Polygon(v) => {
                if point_in_polygon(p, v) {
                    0.0
                } else {
                    polygon_distance(p, v)
                }
            }
        }
    }

    /// The point of the shape's boundary nearest to `p` (for `p` outside the shape), which gives
    /// the direction of eq. 7, `(q - c) / d(q, c)`.
    pub fn closest_point(&self, p: Point) -> Point {
        match self {
            Shape::Circle { center, radius } => {
                let d = p - *center;
                let n = d.length();
                if n == 0.0 {
                    *center + Point::new(*radius, 0.0)
                } else {
                    *center + d * (*radius / n)
                }
            }
            Shape::Rect { min, max } => p.clamp(*min, *max),
            Shape::Polygon(v) => {
                let mut best = v[0];
                let mut best_d = f64::INFINITY;
                for i in 0..v.len() {
                    let (a, b) = (v[i], v[(i + 1) % v.len()]);
                    let c = segment::closest_point_on_segment(a, b, p);
                    let d = c.distance_squared(p);
                    if d < best_d {
                        best_d = d;
                        best = c;
                    }
                }
                best
            }
        }
    }

    /// Whether the motion segment `a`–`b` enters the shape's interior (touching the boundary is
    /// allowed), with the same tolerance rule the contract's checker uses.
    pub fn segment_enters(&self, a: Point, b: Point) -> bool {
        const EPS: f64 = 1e-7;
        match self {
            Shape::Circle { center, radius } => {
                segment_circle_distance(a, b, *center, *radius) < -EPS
            }
            Shape::Rect { min, max } => {
                let lo = *min + Point::splat(1e-6);
                let hi = *max - Point::splat(1e-6);
                lo.x <= hi.x && lo.y <= hi.y && segment_rect_distance(a, b, lo, hi) == 0.0
            }
            Shape::Polygon(v) => segment_enters_polygon(a, b, v),
        }
    }

    /// The smallest circle that encloses the shape: the paper's "prepared (spherical) workspace"
    /// maps every obstacle to one (Section III.1.A).
    pub fn enclosing_circle(&self) -> (Point, f64) {
        match self {
            Shape::Circle { center, radius } => (*center, *radius),
            Shape::Rect { min, max } => ((*min + *max) * 0.5, (*max - *min).length() * 0.5),
            Shape::Polygon(v) => smallest_enclosing_circle(v),
        }
    }
}

#[cfg(test)]
mod tests;
