//! Drawing with tiny-skia for the GIF: a few shape helpers and the world's still layer.

use catswarm_core::geometry::{Point, Shape};
use catswarm_core::scenario::Boundary;
use tiny_skia::{
    Color, FillRule, LineCap, LineJoin, Paint, PathBuilder, Pixmap, Rect, Stroke, StrokeDash,
    Transform,
};

use crate::layers::blocked_rects;
use crate::style::{self, Rgb};
use crate::transform::View;
use crate::Scene;

/// The area outside a circular boundary.
pub const OUTSIDE: Rgb = Rgb(236, 236, 236);

fn paint(c: Rgb, alpha: f32) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(Color::from_rgba8(
        c.0,
        c.1,
        c.2,
        (alpha * 255.0).round() as u8,
    ));
    p.anti_alias = true;
    p
}

fn stroke(width: f64) -> Stroke {
    Stroke {
        width: width as f32,
        line_cap: LineCap::Round,
        line_join: LineJoin::Round,
        ..Stroke::default()
    }
}

/// A filled disc.
pub fn disc(pm: &mut Pixmap, (x, y): (f64, f64), r: f64, c: Rgb) {
    if let Some(path) = PathBuilder::from_circle(x as f32, y as f32, r as f32) {
        pm.fill_path(
            &path,
            &paint(c, 1.0),
            FillRule::Winding,
            Transform::identity(),
            None,
        );
    }
}

/// A circle's outline.
pub fn ring(pm: &mut Pixmap, (x, y): (f64, f64), r: f64, width: f64, c: Rgb) {
    if let Some(path) = PathBuilder::from_circle(x as f32, y as f32, r as f32) {
        pm.stroke_path(
            &path,
            &paint(c, 1.0),
            &stroke(width),
            Transform::identity(),
            None,
        );
    }
}

/// A filled box given by its pixel corners.
pub fn boxed(pm: &mut Pixmap, (x0, y0): (f64, f64), (x1, y1): (f64, f64), c: Rgb, alpha: f32) {
    let (l, r) = (x0.min(x1) as f32, x0.max(x1) as f32);
    let (t, b) = (y0.min(y1) as f32, y0.max(y1) as f32);
    if let Some(rect) = Rect::from_ltrb(l, t, r.max(l + 0.5), b.max(t + 0.5)) {
        pm.fill_rect(rect, &paint(c, alpha), Transform::identity(), None);
    }
}

/// A filled box snapped to whole pixels, without anti-aliasing, so that boxes side by side
/// (a map's merged cells) leave no seam between them.
pub fn crisp_box(pm: &mut Pixmap, (x0, y0): (f64, f64), (x1, y1): (f64, f64), c: Rgb) {
    let (l, r) = (x0.min(x1).round() as f32, x0.max(x1).round() as f32);
    let (t, b) = (y0.min(y1).round() as f32, y0.max(y1).round() as f32);
    if let Some(rect) = Rect::from_ltrb(l, t, r.max(l + 1.0), b.max(t + 1.0)) {
        let mut p = paint(c, 1.0);
        p.anti_alias = false;
        pm.fill_rect(rect, &p, Transform::identity(), None);
    }
}

/// One stroke through many polylines (pixels).
pub fn polylines(pm: &mut Pixmap, lines: &[Vec<(f64, f64)>], width: f64, c: Rgb) {
    let mut pb = PathBuilder::new();
    for l in lines {
        for (k, &(x, y)) in l.iter().enumerate() {
            if k == 0 {
                pb.move_to(x as f32, y as f32);
            } else {
                pb.line_to(x as f32, y as f32);
            }
        }
    }
    if let Some(path) = pb.finish() {
        pm.stroke_path(
            &path,
            &paint(c, 1.0),
            &stroke(width),
            Transform::identity(),
            None,
        );
    }
}

fn shape_path(s: &Shape, view: &View) -> Option<tiny_skia::Path> {
    match s {
        Shape::Circle { center, radius } => {
            let (x, y) = view.pt(*center);
            PathBuilder::from_circle(x as f32, y as f32, view.len(*radius) as f32)
        }
        Shape::Rect { min, max } => {
            let (x, y) = view.corner(*min, *max);
            Rect::from_xywh(
                x as f32,
                y as f32,
                view.len(max.x - min.x) as f32,
                view.len(max.y - min.y) as f32,
            )
            .map(PathBuilder::from_rect)
        }
        Shape::Polygon(v) => {
            let mut pb = PathBuilder::new();
            for (k, p) in v.iter().enumerate() {
                let (x, y) = view.pt(*p);
                if k == 0 {
                    pb.move_to(x as f32, y as f32);
                } else {
                    pb.line_to(x as f32, y as f32);
                }
            }
            pb.close();
            pb.finish()
        }
    }
}

/// What does not move: the boundary (outside greyed), blocked cells, obstacles as written, the
/// spherical workspace's planning circles (dashed), and (for a few robots) each goal as a small
/// grey square.
pub fn still_layer(scene: &Scene<'_>, view: &View, width: u32, height: u32) -> Pixmap {
    let sc = scene.scenario;
    let world = &sc.world;
    let mut pm = Pixmap::new(width, height).expect("a non-empty figure");
    pm.fill(Color::from_rgba8(255, 255, 255, 255));
    let (x0, y0) = view.corner(view.min, view.max);
    let (x1, y1) = (x0 + view.width(), y0 + view.height());
    let line = (view.scale * 0.06).clamp(1.0, 2.0);
    match world.boundary {
        Boundary::Circle => {
            boxed(&mut pm, (x0, y0), (x1, y1), OUTSIDE, 1.0);
            let (c, r) = world.circle();
            disc(&mut pm, view.pt(c), view.len(r), style::BACKGROUND);
            ring(&mut pm, view.pt(c), view.len(r), line, style::INK);
        }
        _ => {
            let pb = Rect::from_ltrb(x0 as f32, y0 as f32, x1 as f32, y1 as f32)
                .map(PathBuilder::from_rect);
            if let Some(p) = pb {
                pm.stroke_path(
                    &p,
                    &paint(style::INK, 1.0),
                    &stroke(line),
                    Transform::identity(),
                    None,
                );
            }
        }
    }
    if let Some(map) = &world.map {
        for (c0, r0, c1, r1) in blocked_rects(map) {
            let min = Point::new(c0 as f64 - 0.5, r0 as f64 - 0.5);
            let max = Point::new(c1 as f64 - 0.5, r1 as f64 - 0.5);
            crisp_box(&mut pm, view.pt(min), view.pt(max), style::OBSTACLE);
        }
    }
    for s in &world.obstacles {
        if let Some(p) = shape_path(s, view) {
            pm.fill_path(
                &p,
                &paint(style::OBSTACLE, 1.0),
                FillRule::Winding,
                Transform::identity(),
                None,
            );
        }
    }
    let dash_w = (view.scale * 0.05).clamp(0.8, 1.4);
    for (p, o) in scene.workspace.planning.iter().zip(&world.obstacles) {
        if p == o {
            continue;
        }
        if let Some(path) = shape_path(p, view) {
            let mut st = stroke(dash_w);
            st.line_cap = LineCap::Butt;
            st.dash = StrokeDash::new(vec![dash_w as f32 * 4.0, dash_w as f32 * 3.0], 0.0);
            pm.stroke_path(
                &path,
                &paint(style::PLANNING, 1.0),
                &st,
                Transform::identity(),
                None,
            );
        }
    }
    let r = style::robot_radius(view.scale, sc.sim.robot_separation);
    // Goals help with a few robots; among hundreds they only look like more obstacles.
    let goals = if sc.robots.len() <= crate::paths::MAX_LABELS {
        sc.robots.as_slice()
    } else {
        &[]
    };
    for robot in goals {
        let (x, y) = view.pt(robot.goal);
        let k = (r * 0.6).max(1.0);
        boxed(&mut pm, (x - k, y - k), (x + k, y + k), style::TRAIL, 1.0);
    }
    pm
}
