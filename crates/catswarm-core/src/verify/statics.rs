//! `robot-static-obstacle`: a move against the shapes as the scenario writes them, and against a
//! map's blocked cells.

use super::geom::{seg_box_dist, seg_enters_poly, seg_meets_box, seg_point_dist};
use super::EPS;
use crate::geometry::{Point, Shape};
use crate::grid::Grid;
use crate::scenario::Scenario;

/// How deep a rect or polygon may be grazed (check.py shrinks them by this much).
const SHRINK: f64 = 1e-6;
/// How near a blocked map cell's closed square counts as touching it.
const CELL_TOUCH: f64 = 1e-9;

/// A static obstacle, prepared for its test.
enum Static {
    /// Hit when the move passes the centre closer than `r`.
    Circle { c: Point, r: f64 },
    /// Hit when the move meets the closed box (already shrunk).
    Rect,
    /// Hit when the move holds a point deeper than [`SHRINK`] inside.
    Polygon(Vec<Point>),
}

/// The static obstacles, each with a box around what can be hit, and the map's cells.
pub(super) struct Statics<'a> {
    shapes: Vec<(Static, Point, Point)>,
    cells: Option<&'a Grid<bool>>,
}

impl<'a> Statics<'a> {
    pub(super) fn new(sc: &'a Scenario) -> Statics<'a> {
        let shapes = sc
            .world
            .obstacles
            .iter()
            .filter_map(|s| match s {
                Shape::Circle { center, radius } => {
                    let r = radius - EPS;
                    let e = Point::splat(r);
                    (r > 0.0).then(|| (Static::Circle { c: *center, r }, *center - e, *center + e))
                }
                Shape::Rect { min, max } => {
                    let (lo, hi) = (*min + Point::splat(SHRINK), *max - Point::splat(SHRINK));
                    (lo.x <= hi.x && lo.y <= hi.y).then_some((Static::Rect, lo, hi))
                }
                Shape::Polygon(v) => {
                    let lo = v.iter().fold(Point::splat(f64::INFINITY), |m, p| m.min(*p));
                    let hi = v
                        .iter()
                        .fold(Point::splat(f64::NEG_INFINITY), |m, p| m.max(*p));
                    Some((Static::Polygon(v.clone()), lo, hi))
                }
            })
            .collect();
        Statics {
            shapes,
            cells: sc.world.map.as_deref().map(|m| m.cells()),
        }
    }

    /// Whether the move `a`–`b` enters a shape or touches a blocked cell.
    pub(super) fn hits(&self, a: Point, b: Point) -> bool {
        let (lo, hi) = (a.min(b), a.max(b));
        let shapes = self.shapes.iter().any(|(s, slo, shi)| {
            if lo.x > shi.x || hi.x < slo.x || lo.y > shi.y || hi.y < slo.y {
                return false;
            }
            match s {
                Static::Circle { c, r } => seg_point_dist(a, b, *c) < *r,
                Static::Rect => seg_meets_box(a, b, *slo, *shi),
                Static::Polygon(v) => seg_enters_poly(a, b, v, SHRINK),
            }
        });
        shapes || self.cells.is_some_and(|g| touches_blocked_cell(a, b, g))
    }
}

/// Whether segment `a`–`b` comes within [`CELL_TOUCH`] of a blocked cell's closed square. Cells
/// outside the map are left to `outside-workspace` (as check.py does). Walks the segment's columns
/// and, in each, only the rows the segment spans there, so a long move costs its length, not its
/// box.
fn touches_blocked_cell(a: Point, b: Point, g: &Grid<bool>) -> bool {
    if !(a.is_finite() && b.is_finite()) || g.width == 0 || g.height == 0 {
        return false;
    }
    let (w, h) = (g.width as i64 - 1, g.height as i64 - 1);
    let clamp = |v: f64, top: i64| (v as i64).clamp(0, top);
    let (x0, x1) = (a.x.min(b.x), a.x.max(b.x));
    for cx in clamp((x0 - 0.5).floor(), w)..=clamp((x1 + 0.5).ceil(), w) {
        // The part of the segment over this column (widened a hair), as a range of y.
        let (sx0, sx1) = (cx as f64 - 0.5 - CELL_TOUCH, cx as f64 + 0.5 + CELL_TOUCH);
        let (ya, yb) = if a.x == b.x {
            (a.y, b.y)
        } else {
            let (ta, tb) = ((sx0 - a.x) / (b.x - a.x), (sx1 - a.x) / (b.x - a.x));
            let (t0, t1) = (ta.min(tb).max(0.0), ta.max(tb).min(1.0));
            if t0 > t1 {
                continue;
            }
            (a.y + t0 * (b.y - a.y), a.y + t1 * (b.y - a.y))
        };
        let (y0, y1) = (ya.min(yb), ya.max(yb));
        for cy in clamp((y0 - 0.5).floor(), h)..=clamp((y1 + 0.5).ceil(), h) {
            if *g.get(cx as usize, cy as usize) {
                let c = Point::new(cx as f64, cy as f64);
                if seg_box_dist(a, b, c - Point::splat(0.5), c + Point::splat(0.5)) <= CELL_TOUCH {
                    return true;
                }
            }
        }
    }
    false
}
