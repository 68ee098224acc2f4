//! The workspace: from a MovingAI map or from a width and height, then the static obstacles.

use std::sync::Arc;

use super::{point, positive, Ctx, MAX_GRID_NODES};
use crate::geometry::{segment_segment_distance, Point, Shape};
use crate::limits::short_number;
use crate::mapf::GridMap;
use crate::scenario::file::{ObstacleFile, WorkspaceFile};
use crate::scenario::{Boundary, InputError, Resolver, World};

/// A polygon may have this many vertices (its self-intersection check is quadratic).
pub(crate) const MAX_POLYGON_VERTICES: usize = 4096;

/// Static obstacles a scenario may list (maps hold their own).
pub(crate) const MAX_OBSTACLES: usize = 100_000;

/// The size and boundary of the workspace, before the obstacles.
struct Frame {
    width: f64,
    height: f64,
    resolution: f64,
    boundary: Boundary,
    map: Option<Arc<GridMap>>,
}

pub(super) fn build_world(
    cx: &Ctx,
    ws: &WorkspaceFile,
    obstacles: &[ObstacleFile],
    resolve: &mut Resolver<'_>,
) -> Result<World, InputError> {
    let f = match &ws.map {
        Some(m) => world_from_map(cx, ws, m, resolve)?,
        None => world_from_size(cx, ws)?,
    };
    let nodes = (f.width / f.resolution + 1.0) * (f.height / f.resolution + 1.0);
    if nodes > MAX_GRID_NODES {
        return Err(cx.err(
            cx.key_line("resolution"),
            "workspace.resolution",
            format!(
                "the planning grid would have {} nodes, more than {MAX_GRID_NODES:.0}",
                short_number(nodes.round())
            ),
            "use a coarser resolution or a smaller workspace",
        ));
    }
    if obstacles.len() > MAX_OBSTACLES {
        return Err(cx.err(
            cx.key_line("obstacles"),
            "obstacles",
            format!("{} obstacles, more than {MAX_OBSTACLES}", obstacles.len()),
            "draw many small obstacles as a MovingAI map (workspace.map)",
        ));
    }
    let shapes = obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| build_shape(cx, i, o))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(World {
        width: f.width,
        height: f.height,
        resolution: f.resolution,
        boundary: f.boundary,
        spherical: ws.spherical.unwrap_or(true),
        obstacles: shapes,
        map: f.map,
    })
}

/// A MovingAI map sets the size, resolution 1 and a rect boundary: given values must agree.
fn world_from_map(
    cx: &Ctx,
    ws: &WorkspaceFile,
    m: &str,
    resolve: &mut Resolver<'_>,
) -> Result<Frame, InputError> {
    let line = cx.key_line("map");
    let (mpath, mtext) = resolve(m).map_err(|e| {
        cx.err(
            line,
            "workspace.map",
            format!("cannot read `{m}`: {e}"),
            "give a MovingAI .map path relative to the scenario file",
        )
    })?;
    let map = GridMap::parse(&mtext).map_err(|e| InputError {
        file: mpath.clone(),
        line: Some(e.line),
        field: String::new(),
        problem: e.message,
        fix: "give a complete MovingAI .map file".into(),
    })?;
    let (w, h) = (map.width() as f64, map.height() as f64);
    for (key, given, want) in [("width", ws.width, w), ("height", ws.height, h)] {
        if let Some(g) = given.filter(|&g| g != want) {
            return Err(cx.err(
                cx.key_line(key),
                format!("workspace.{key}"),
                format!("is {} but the map's is {want}", short_number(g)),
                "leave it out: the map sets it",
            ));
        }
    }
    if ws.resolution.is_some_and(|r| r != 1.0) {
        return Err(cx.err(
            cx.key_line("resolution"),
            "workspace.resolution",
            "a map's resolution is 1",
            "leave it out",
        ));
    }
    if ws.boundary.as_deref().is_some_and(|b| b != "rect") {
        return Err(cx.err(
            cx.key_line("boundary"),
            "workspace.boundary",
            "a map has a rect boundary",
            "leave it out",
        ));
    }
    Ok(Frame {
        width: w,
        height: h,
        resolution: 1.0,
        boundary: Boundary::Map,
        map: Some(Arc::new(map)),
    })
}

/// Width, height, resolution and boundary as written.
fn world_from_size(cx: &Ctx, ws: &WorkspaceFile) -> Result<Frame, InputError> {
    let given = |key: &str, v: Option<f64>| {
        let v = v.ok_or_else(|| {
            cx.err(
                cx.key_line("workspace"),
                format!("workspace.{key}"),
                "is missing",
                "give width and height, or a map",
            )
        })?;
        positive(cx, &format!("workspace.{key}"), v)
    };
    let w = given("width", ws.width)?;
    let h = given("height", ws.height)?;
    let res = positive(cx, "workspace.resolution", ws.resolution.unwrap_or(1.0))?;
    if res > w.min(h) {
        return Err(cx.err(
            cx.key_line("resolution"),
            "workspace.resolution",
            format!("{} is larger than the workspace", short_number(res)),
            "use a cell size below the width and height",
        ));
    }
    let boundary = match ws.boundary.as_deref().unwrap_or("rect") {
        "rect" => Boundary::Rect,
        "circle" => Boundary::Circle,
        other => {
            return Err(cx.err(
                cx.key_line("boundary"),
                "workspace.boundary",
                format!("`{other}` is not a boundary"),
                "use \"rect\" or \"circle\"",
            ))
        }
    };
    Ok(Frame {
        width: w,
        height: h,
        resolution: res,
        boundary,
        map: None,
    })
}

/// One static obstacle: exactly one of circle, rect or polygon.
fn build_shape(cx: &Ctx, i: usize, o: &ObstacleFile) -> Result<Shape, InputError> {
    let line = cx.table_line("obstacles", i);
    let field = format!("obstacles[{i}]");
    let given = [o.circle.is_some(), o.rect.is_some(), o.polygon.is_some()]
        .iter()
        .filter(|b| **b)
        .count();
    if given != 1 {
        return Err(cx.err(
            line,
            field,
            format!("has {given} shapes"),
            "give exactly one of circle, rect or polygon",
        ));
    }
    if let Some(c) = &o.circle {
        let center = point(cx, &format!("{field}.circle.center"), line, c.center)?;
        if !(c.radius.is_finite() && c.radius > 0.0) {
            return Err(cx.err(
                line,
                format!("{field}.circle.radius"),
                format!("must be a positive number, is {}", short_number(c.radius)),
                "give a radius above 0",
            ));
        }
        return Ok(Shape::Circle {
            center,
            radius: c.radius,
        });
    }
    if let Some(r) = &o.rect {
        let min = point(cx, &format!("{field}.rect.min"), line, r.min)?;
        let max = point(cx, &format!("{field}.rect.max"), line, r.max)?;
        if !(min.x < max.x && min.y < max.y) {
            return Err(cx.err(
                line,
                format!("{field}.rect"),
                "min must be below and left of max",
                "swap or fix the corners",
            ));
        }
        return Ok(Shape::Rect { min, max });
    }
    let v = o.polygon.as_deref().unwrap_or_default();
    let pts = v
        .iter()
        .map(|p| point(cx, &format!("{field}.polygon"), line, *p))
        .collect::<Result<Vec<_>, _>>()?;
    check_polygon(&pts)
        .map_err(|(problem, fix)| cx.err(line, format!("{field}.polygon"), problem, fix))?;
    Ok(Shape::Polygon(pts))
}

/// A simple polygon: 3 to [`MAX_POLYGON_VERTICES`] vertices enclosing some area, and no two edges
/// that cross or touch except neighbours at their shared corner. A self-intersecting outline has
/// no single inside, so "enters the obstacle" would mean different things to different tests.
fn check_polygon(pts: &[Point]) -> Result<(), (String, &'static str)> {
    if pts.len() > MAX_POLYGON_VERTICES {
        return Err((
            format!(
                "has {} vertices, more than {MAX_POLYGON_VERTICES}",
                pts.len()
            ),
            "simplify the outline, or split it into several polygons",
        ));
    }
    let n = pts.len();
    if n < 3 {
        return Err(needs_area());
    }
    let edge = |k: usize| (pts[k], pts[(k + 1) % n]);
    for a in 0..n {
        for b in a + 1..n {
            let (p, q) = (edge(a), edge(b));
            let neighbours = b == a + 1 || (a == 0 && b == n - 1);
            let touch = segment_segment_distance(p.0, p.1, q.0, q.1) <= 0.0;
            // Neighbours share a corner; they may not fold back onto each other.
            let folds = neighbours && {
                let (shared, u, w) = if b == a + 1 {
                    (p.1, p.0, q.1)
                } else {
                    (p.0, p.1, q.0)
                };
                let (du, dw) = (u - shared, w - shared);
                du.perp_dot(dw).abs() <= 1e-12 * du.length() * dw.length() && du.dot(dw) > 0.0
            };
            if (touch && !neighbours) || folds {
                return Err((
                    format!("its edges {a} and {b} (from vertex 0) cross or touch"),
                    "list the corners of a simple polygon in order around it",
                ));
            }
        }
    }
    let area2: f64 = (0..n).map(|k| pts[k].perp_dot(pts[(k + 1) % n])).sum();
    if area2.abs() < 1e-12 {
        return Err(needs_area());
    }
    Ok(())
}

fn needs_area() -> (String, &'static str) {
    (
        "needs at least 3 vertices enclosing some area".into(),
        "list the polygon's corners in order",
    )
}
