//! The world as SVG layers, shared by `paths.svg` and `field.svg`: the boundary, the blocked map
//! cells, the static obstacles as written and the spherical workspace's planning circles.

use std::collections::HashMap;
use std::fmt::Write;

use catswarm_core::geometry::{Point, Shape};
use catswarm_core::mapf::GridMap;
use catswarm_core::scenario::{Boundary, World};
use catswarm_core::Workspace;

use crate::style::{self, Rgb};
use crate::svg::n;
use crate::transform::View;

/// Blocked map cells merged into rectangles `(col0, row0, col1, row1)` (half-open): runs along a
/// row, stacked while the rows below repeat them. Far fewer shapes than cells on any real map.
pub fn blocked_rects(map: &GridMap) -> Vec<(usize, usize, usize, usize)> {
    let cells = map.cells();
    let (w, h) = (cells.width, cells.height);
    let mut done = Vec::new();
    let mut open: HashMap<(usize, usize), usize> = HashMap::new();
    for row in 0..=h {
        let mut runs = Vec::new();
        if row < h {
            let mut c = 0;
            while c < w {
                if *cells.get(c, row) {
                    let c0 = c;
                    while c < w && *cells.get(c, row) {
                        c += 1;
                    }
                    runs.push((c0, c));
                } else {
                    c += 1;
                }
            }
        }
        let mut next = HashMap::with_capacity(runs.len());
        for r in runs {
            let start = open.remove(&r).unwrap_or(row);
            next.insert(r, start);
        }
        for ((c0, c1), r0) in open.drain() {
            done.push((c0, r0, c1, row));
        }
        open = next;
    }
    done.sort_unstable();
    done
}

/// A shape as an SVG element with the given presentation attributes.
pub fn shape(s: &Shape, view: &View, attrs: &str) -> String {
    match s {
        Shape::Circle { center, radius } => {
            let (x, y) = view.pt(*center);
            format!(
                "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" {attrs}/>\n",
                n(x),
                n(y),
                n(view.len(*radius))
            )
        }
        Shape::Rect { min, max } => {
            let (x, y) = view.corner(*min, *max);
            format!(
                "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" {attrs}/>\n",
                n(x),
                n(y),
                n(view.len(max.x - min.x)),
                n(view.len(max.y - min.y))
            )
        }
        Shape::Polygon(v) => {
            let pts: Vec<String> = v
                .iter()
                .map(|p| {
                    let (x, y) = view.pt(*p);
                    format!("{},{}", n(x), n(y))
                })
                .collect();
            format!("<polygon points=\"{}\" {attrs}/>\n", pts.join(" "))
        }
    }
}

/// The boundary's outline.
pub fn boundary(world: &World, view: &View, fill: &str) -> String {
    let attrs = format!(
        "id=\"boundary\" fill=\"{fill}\" stroke=\"{}\" stroke-width=\"{}\"",
        style::INK.hex(),
        n((view.scale * 0.06).clamp(1.0, 2.0))
    );
    match world.boundary {
        Boundary::Circle => {
            let (c, r) = world.circle();
            shape(
                &Shape::Circle {
                    center: c,
                    radius: r,
                },
                view,
                &attrs,
            )
        }
        _ => shape(
            &Shape::Rect {
                min: view.min,
                max: view.max,
            },
            view,
            &attrs,
        ),
    }
}

/// The blocked cells of a map as one path.
pub fn map_cells(world: &World, view: &View, color: Rgb) -> String {
    let Some(map) = &world.map else {
        return String::new();
    };
    let mut d = String::new();
    for (c0, r0, c1, r1) in blocked_rects(map) {
        let min = Point::new(c0 as f64 - 0.5, r0 as f64 - 0.5);
        let max = Point::new(c1 as f64 - 0.5, r1 as f64 - 0.5);
        let (x, y) = view.corner(min, max);
        let _ = write!(
            d,
            "M{} {}h{}v{}h-{}z",
            n(x),
            n(y),
            n(view.len(max.x - min.x)),
            n(view.len(max.y - min.y)),
            n(view.len(max.x - min.x))
        );
    }
    format!(
        "<path id=\"map-cells\" fill=\"{}\" stroke=\"none\" d=\"{d}\"/>\n",
        color.hex()
    )
}

/// Static obstacles as written, filled.
pub fn obstacles(world: &World, view: &View, fill: &str, stroke: &str) -> String {
    let mut s = String::from("<g id=\"obstacles\">\n");
    let attrs = format!(
        "class=\"obstacle\" fill=\"{fill}\" stroke=\"{stroke}\" stroke-width=\"{}\"",
        n((view.scale * 0.04).clamp(0.5, 1.2))
    );
    for o in &world.obstacles {
        s.push_str(&shape(o, view, &attrs));
    }
    s.push_str("</g>\n");
    s
}

/// The planning circles that differ from the shapes as written (the spherical workspace),
/// lighter and dashed.
pub fn planning(ws: &Workspace, view: &View) -> String {
    let mut s = String::from("<g id=\"planning\">\n");
    let w = (view.scale * 0.05).clamp(0.6, 1.4);
    let attrs = format!(
        "class=\"planning\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" stroke-dasharray=\"{} {}\"",
        style::PLANNING.hex(),
        n(w),
        n(w * 4.0),
        n(w * 3.0)
    );
    for (p, o) in ws.planning.iter().zip(&ws.world.obstacles) {
        if p != o {
            s.push_str(&shape(p, view, &attrs));
        }
    }
    s.push_str("</g>\n");
    s
}
