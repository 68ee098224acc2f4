//! From world coordinates to pixels. A MovingAI map puts row 0 at the top (y down), as the map's
//! text does; any other workspace has y up, as the paper's figures do.

use catswarm_core::geometry::Point;
use catswarm_core::scenario::{Boundary, World};

/// A world rectangle mapped onto a pixel rectangle, with the same scale on both axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// The world rectangle shown.
    pub min: Point,
    pub max: Point,
    /// Pixels per world unit.
    pub scale: f64,
    /// Pixel position of the world rectangle's left and top edges.
    pub left: f64,
    pub top: f64,
    /// Row 0 at the top (a MovingAI map).
    pub y_down: bool,
}

impl View {
    /// The world's extent, its longer side `size` pixels long, placed at `(left, top)`.
    pub fn new(world: &World, size: f64, left: f64, top: f64) -> View {
        let (min, max) = bounds(world);
        let ext = max - min;
        View {
            min,
            max,
            scale: size / ext.x.max(ext.y).max(1e-9),
            left,
            top,
            y_down: world.boundary == Boundary::Map,
        }
    }

    /// Width of the world rectangle in pixels.
    pub fn width(&self) -> f64 {
        (self.max.x - self.min.x) * self.scale
    }

    /// Height of the world rectangle in pixels.
    pub fn height(&self) -> f64 {
        (self.max.y - self.min.y) * self.scale
    }

    pub fn x(&self, x: f64) -> f64 {
        self.left + (x - self.min.x) * self.scale
    }

    pub fn y(&self, y: f64) -> f64 {
        if self.y_down {
            self.top + (y - self.min.y) * self.scale
        } else {
            self.top + (self.max.y - y) * self.scale
        }
    }

    /// A world point in pixels.
    pub fn pt(&self, p: Point) -> (f64, f64) {
        (self.x(p.x), self.y(p.y))
    }

    /// A world length in pixels.
    pub fn len(&self, d: f64) -> f64 {
        d * self.scale
    }

    /// The pixel-space top-left corner of the world box `[min, max]`.
    pub fn corner(&self, min: Point, max: Point) -> (f64, f64) {
        let y = if self.y_down { min.y } else { max.y };
        (self.x(min.x), self.y(y))
    }
}

/// The world rectangle a figure shows: `[0, W] × [0, H]`, or on a map the cells' squares
/// `[-0.5, W - 0.5] × [-0.5, H - 0.5]`.
pub fn bounds(world: &World) -> (Point, Point) {
    match world.boundary {
        Boundary::Map => (
            Point::splat(-0.5),
            Point::new(world.width - 0.5, world.height - 0.5),
        ),
        _ => (Point::ZERO, Point::new(world.width, world.height)),
    }
}
