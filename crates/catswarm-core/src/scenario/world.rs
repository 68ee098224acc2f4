//! The world as the scenario writes it: boundary and static obstacles, with the contract's rules
//! for "inside the workspace" and "enters a static obstacle". The verifier and validation use
//! these; planning uses the prepared workspace built from them.

use std::sync::Arc;

use crate::geometry::{
    point_in_polygon, segment_rect_distance, segment_segment_distance, Point, Shape,
};
use crate::mapf::GridMap;

/// The workspace boundary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Boundary {
    /// `[0, width] × [0, height]`.
    Rect,
    /// The circle inscribed in the rectangle (the paper's spherical workspace).
    Circle,
    /// A MovingAI map: the open box `(-0.5, width - 0.5) × (-0.5, height - 0.5)`; outside is blocked.
    Map,
}

const EPS: f64 = 1e-7;

/// Boundary and static obstacles, as written.
#[derive(Debug, Clone)]
pub struct World {
    pub width: f64,
    pub height: f64,
    /// Planning-grid cell size.
    pub resolution: f64,
    pub boundary: Boundary,
    /// Plan around each rect or polygon's smallest enclosing circle (the paper's prepared workspace).
    pub spherical: bool,
    pub obstacles: Vec<Shape>,
    pub map: Option<Arc<GridMap>>,
}

impl World {
    /// Centre and radius of the circular boundary.
    pub fn circle(&self) -> (Point, f64) {
        (
            Point::new(self.width / 2.0, self.height / 2.0),
            self.width.min(self.height) / 2.0,
        )
    }

    /// The contract's `outside-workspace` rule, negated.
    pub fn inside(&self, p: Point) -> bool {
        match self.boundary {
            Boundary::Rect => {
                p.x >= -EPS && p.x <= self.width + EPS && p.y >= -EPS && p.y <= self.height + EPS
            }
            Boundary::Circle => {
                let (c, r) = self.circle();
                p.distance(c) <= r + EPS
            }
            Boundary::Map => {
                p.x > -0.5 && p.x < self.width - 0.5 && p.y > -0.5 && p.y < self.height - 0.5
            }
        }
    }

    /// The contract's `robot-static-obstacle` rule: the motion `a`–`b` enters a shape as written,
    /// or touches a blocked map cell's closed square.
    pub fn segment_hits_static(&self, a: Point, b: Point) -> bool {
        self.obstacles.iter().any(|s| s.segment_enters(a, b))
            || self.segment_touches_blocked_cell(a, b)
    }

    /// Whether segment `a`–`b` touches the closed unit square of a blocked map cell.
    pub fn segment_touches_blocked_cell(&self, a: Point, b: Point) -> bool {
        let Some(map) = &self.map else { return false };
        let lo = a.min(b);
        let hi = a.max(b);
        for cx in (lo.x - 0.5).floor() as i64..=(hi.x + 0.5).ceil() as i64 {
            for cy in (lo.y - 0.5).floor() as i64..=(hi.y + 0.5).ceil() as i64 {
                if map.is_blocked(cx, cy) {
                    let c = Point::new(cx as f64, cy as f64);
                    if segment_rect_distance(a, b, c - Point::splat(0.5), c + Point::splat(0.5))
                        <= 1e-9
                    {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// Distance from `p` to the nearest static obstacle as written (map cells included), looking
    /// no farther than `limit`.
    pub fn clearance(&self, p: Point, limit: f64) -> f64 {
        let mut best = limit;
        for s in &self.obstacles {
            best = best.min(s.distance(p));
        }
        if let Some(map) = &self.map {
            let r = limit.ceil() as i64 + 1;
            let (px, py) = (p.x.round() as i64, p.y.round() as i64);
            for cx in px - r..=px + r {
                for cy in py - r..=py + r {
                    if map.is_blocked(cx, cy) {
                        let c = Point::new(cx as f64, cy as f64);
                        let d = crate::geometry::point_rect_distance(
                            p,
                            c - Point::splat(0.5),
                            c + Point::splat(0.5),
                        );
                        best = best.min(d);
                    }
                }
            }
        }
        best
    }

    /// Whether the open box `(min, max)` overlaps a static obstacle as written or a blocked cell.
    pub fn box_hits_static(&self, min: Point, max: Point) -> bool {
        let shapes = self
            .obstacles
            .iter()
            .any(|s| box_overlaps_shape(min, max, s));
        shapes || self.box_hits_blocked_cell(min, max)
    }

    fn box_hits_blocked_cell(&self, min: Point, max: Point) -> bool {
        let Some(map) = &self.map else { return false };
        for cx in (min.x - 0.5).floor() as i64..=(max.x + 0.5).ceil() as i64 {
            for cy in (min.y - 0.5).floor() as i64..=(max.y + 0.5).ceil() as i64 {
                let (x, y) = (cx as f64, cy as f64);
                let overlap =
                    x - 0.5 < max.x && x + 0.5 > min.x && y - 0.5 < max.y && y + 0.5 > min.y;
                if overlap && map.is_blocked(cx, cy) {
                    return true;
                }
            }
        }
        false
    }

    /// Whether the closed box `[min, max]` lies inside the boundary.
    pub fn box_inside(&self, min: Point, max: Point) -> bool {
        let corners = [min, Point::new(max.x, min.y), max, Point::new(min.x, max.y)];
        match self.boundary {
            Boundary::Map => {
                min.x >= -0.5
                    && min.y >= -0.5
                    && max.x <= self.width - 0.5
                    && max.y <= self.height - 0.5
            }
            _ => corners.iter().all(|&c| self.inside(c)),
        }
    }
}

/// Whether the open box `(min, max)` and a shape's interior overlap.
pub(crate) fn box_overlaps_shape(min: Point, max: Point, s: &Shape) -> bool {
    match s {
        Shape::Circle { center, radius } => {
            crate::geometry::point_rect_distance(*center, min, max) < *radius - EPS
        }
        Shape::Rect { min: a, max: b } => a.x < max.x && b.x > min.x && a.y < max.y && b.y > min.y,
        Shape::Polygon(v) => {
            let c = (min + max) * 0.5;
            if point_in_polygon(c, v)
                || v.iter()
                    .any(|p| p.x > min.x && p.x < max.x && p.y > min.y && p.y < max.y)
            {
                return true;
            }
            let corners = [min, Point::new(max.x, min.y), max, Point::new(min.x, max.y)];
            (0..v.len()).any(|i| {
                let (a, b) = (v[i], v[(i + 1) % v.len()]);
                (0..4).any(|k| {
                    segment_segment_distance(a, b, corners[k], corners[(k + 1) % 4]) == 0.0
                        && segment_rect_distance(
                            a,
                            b,
                            min + Point::splat(1e-9),
                            max - Point::splat(1e-9),
                        ) == 0.0
                })
            })
        }
    }
}
