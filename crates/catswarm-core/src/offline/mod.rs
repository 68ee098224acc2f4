//! The offline phase, Algorithm 1: per robot, the APF path down the negative gradient; where it
//! stalls in a local minimum, A* from the stuck point SS to the goal, smoothed by a B-spline.
//!
//! The paper runs A* "from SS to G" on a grid but does not say how two arbitrary points meet the
//! grid, nor what happens where the B-spline cuts a corner through an obstacle. Here:
//! 1. SS (and the goal) join the grid by a free straight segment to a nearby node
//!    ([`connect_candidates`]: rings of nodes around the point, nearest first);
//! 2. A* runs between those nodes ([`crate::offline::astar`]); the A* search is the only grid-sized work,
//!    and its arrays are kept per thread between robots;
//! 3. the control polygon `SS, nodes…, G` is smoothed by a clamped cubic B-spline
//!    ([`crate::offline::bspline`]); where a span of the curve is not free, the control points shaping it
//!    are repeated three times, which pulls the curve onto the (free) polygon there, and the
//!    curve is rebuilt, until every span is free (at worst the raw polygon);
//! 4. the curve is resampled so that consecutive points are at most `resolution` apart (one
//!    robot step) and every segment between them is free.
//!
//! Under the MAPF benchmark's move rule (`moves = 4`) the path is the 4-connected A* path itself
//! (see `plan_on_axes`): APF descent and smoothing leave the grid's axes.

pub mod apf;
pub mod astar;
pub mod bspline;

use std::cell::RefCell;

use crate::geometry::Point;
use crate::scenario::{ApfParams, Robot};
use crate::workspace::{Node, Workspace};
use apf::StallReason;
use astar::Search;
use bspline::BSpline;

/// One robot's offline path.
#[derive(Debug, Clone, PartialEq)]
pub struct OfflinePath {
    /// From the start to the goal (exactly), consecutive points at most `resolution` apart and
    /// every segment free.
    pub points: Vec<Point>,
    /// `points[..apf_points]` came from the APF descent; the rest from A* + B-spline.
    pub apf_points: usize,
    /// The APF stopped short (a local minimum) and A* completed the path.
    pub local_minimum: bool,
    /// SS, where the APF stalled.
    pub stuck_at: Option<Point>,
    /// Euclidean length of the path.
    pub length: f64,
    /// Which sign of a local minimum stopped the APF descent, if one did.
    pub stall_reason: Option<StallReason>,
}

/// A robot whose goal no path reaches.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("robot {robot}: {reason}")]
pub struct PlanError {
    pub robot: String,
    pub reason: String,
}

/// How many rings of nodes around a point [`connect_candidates`] searches.
pub const CONNECT_RINGS: usize = 16;
/// How many of the origin's candidate nodes the completion tries before it gives up.
const MAX_ORIGINS: usize = 4;

thread_local! {
    /// A* state per thread, reused across robots so that no robot pays for the whole grid.
    static SEARCH: RefCell<Search> = RefCell::new(Search::default());
}

/// Plans one robot (Algorithm 1, steps 5–8).
///
/// Step 5: the APF descent ([`apf::descend`]). Step 7: if it reached the goal, that is the path.
/// Otherwise the path is completed from SS by A* and a B-spline (see the module documentation).
/// If SS lies in a part of the free space that the grid does not join to the goal (a gap the
/// descent slipped through is narrower than the grid sees), the completion is tried from the start
/// instead; the path then holds only the start of the APF part (`apf_points == 1`).
///
/// # Example
/// ```
/// use catswarm_core::{offline, Scenario, Workspace};
/// let sc = Scenario::paper();
/// let ws = Workspace::new(&sc.world);
/// let p = offline::plan_robot(&ws, &sc.robots[3], &sc.apf).unwrap();
/// assert_eq!(p.points.first(), Some(&sc.robots[3].start));
/// assert_eq!(p.points.last(), Some(&sc.robots[3].goal));
/// ```
pub fn plan_robot(
    ws: &Workspace,
    robot: &Robot,
    apf: &ApfParams,
) -> Result<OfflinePath, PlanError> {
    let fail = |reason: String| PlanError {
        robot: robot.name.clone(),
        reason,
    };
    if ws.moves() == 4 {
        return plan_on_axes(ws, robot).map_err(fail);
    }
    let descent = apf::descend(ws, robot.start, robot.goal, apf);
    let Some(stall) = descent.stall else {
        let n = descent.points.len();
        return Ok(finish(descent.points, n, None));
    };
    SEARCH.with(|s| {
        let mut search = s.borrow_mut();
        let from_ss = complete(
            ws,
            &mut search,
            stall.at,
            "the point SS where the APF stalled",
            robot.goal,
        );
        let (mut points, poly) = match from_ss {
            Ok(poly) => (descent.points, poly),
            Err(_) if stall.at != robot.start => {
                let poly = complete(ws, &mut search, robot.start, "the start", robot.goal)
                    .map_err(fail)?;
                (vec![robot.start], poly)
            }
            Err(e) => return Err(fail(e)),
        };
        let apf_points = points.len();
        let smooth = resample(ws, &smooth(ws, &poly));
        points.extend(smooth.into_iter().skip(1));
        Ok(finish(points, apf_points, Some(stall)))
    })
}

/// The offline path under the MAPF benchmark's move rule (`moves = 4`, a workspace built with
/// [`Workspace::with_moves`]): the APF descent and the B-spline do not keep to the grid's axes,
/// so the path is the 4-connected A* path from the start to the goal itself, unsmoothed (every
/// point a node, every move one cell along an axis, when start and goal are nodes, as on a
/// MovingAI map). A join to the grid longer than one cell (a start off the nodes) is cut into
/// equal pieces of at most a cell. `apf_points` is 1 (only the start) and `local_minimum` false.
fn plan_on_axes(ws: &Workspace, robot: &Robot) -> Result<OfflinePath, String> {
    SEARCH.with(|s| {
        let poly = complete(
            ws,
            &mut s.borrow_mut(),
            robot.start,
            "the start",
            robot.goal,
        )?;
        let mut points = vec![poly[0]];
        for w in poly.windows(2) {
            let k = (w[0].distance(w[1]) / ws.resolution - 1e-9).ceil().max(1.0) as usize;
            for i in 1..k {
                points.push(w[0].lerp(w[1], i as f64 / k as f64));
            }
            points.push(w[1]);
        }
        Ok(finish(points, 1, None))
    })
}

/// Plans every robot (Algorithm 1, steps 3–10), in parallel; the result does not depend on the
/// number of threads. The first robot (in scenario order) without a path is the error.
pub fn plan_all(
    ws: &Workspace,
    robots: &[Robot],
    apf: &ApfParams,
) -> Result<Vec<OfflinePath>, PlanError> {
    use rayon::prelude::*;
    let results: Vec<Result<OfflinePath, PlanError>> =
        robots.par_iter().map(|r| plan_robot(ws, r, apf)).collect();
    results.into_iter().collect()
}

fn finish(mut points: Vec<Point>, apf_points: usize, stall: Option<apf::Stall>) -> OfflinePath {
    // Drop repeated points (an SS on a node, a goal on a node), keeping the APF count right.
    let mut apf_kept = 0;
    let mut out: Vec<Point> = Vec::with_capacity(points.len());
    for (k, p) in points.drain(..).enumerate() {
        if out.last().is_some_and(|q| q.distance(p) <= 1e-12) {
            continue;
        }
        if k < apf_points {
            apf_kept += 1;
        }
        out.push(p);
    }
    let length = out.windows(2).map(|w| w[0].distance(w[1])).sum();
    OfflinePath {
        points: out,
        apf_points: apf_kept,
        local_minimum: stall.is_some(),
        stuck_at: stall.map(|s| s.at),
        length,
        stall_reason: stall.map(|s| s.reason),
    }
}

/// The free nodes that `p` reaches by a free straight segment, nearest first (ties: lower node
/// index). Searches square rings of nodes around the node nearest `p`, out to the first ring with
/// a candidate and one ring beyond (a node of the next ring can be nearer in Euclidean distance),
/// at most [`CONNECT_RINGS`] rings. Empty when `p` reaches no node.
pub fn connect_candidates(ws: &Workspace, p: Point) -> Vec<Node> {
    let c = ws.nearest_node(p);
    let (ci, cj) = ws.node_coords(c);
    let (ci, cj) = (ci as i64, cj as i64);
    let mut found: Vec<(f64, Node)> = Vec::new();
    let mut first_ring = None;
    let try_node = |i: i64, j: i64, found: &mut Vec<(f64, Node)>| {
        if i < 0 || j < 0 || i >= ws.nx as i64 || j >= ws.ny as i64 {
            return;
        }
        let n = j as usize * ws.nx + i as usize;
        if ws.free.data[n] {
            let q = ws.node_point(n);
            if ws.segment_free(p, q) {
                found.push((p.distance(q), n));
            }
        }
    };
    for r in 0..=CONNECT_RINGS as i64 {
        if first_ring.is_some_and(|f| r > f + 1) {
            break;
        }
        if r == 0 {
            try_node(ci, cj, &mut found);
        } else {
            for k in -r..=r {
                try_node(ci + k, cj - r, &mut found);
                try_node(ci + k, cj + r, &mut found);
            }
            for k in -r + 1..r {
                try_node(ci - r, cj + k, &mut found);
                try_node(ci + r, cj + k, &mut found);
            }
        }
        if first_ring.is_none() && !found.is_empty() {
            first_ring = Some(r);
        }
    }
    found.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    found.into_iter().map(|(_, n)| n).collect()
}

fn fmt_point(p: Point) -> String {
    format!("[{}, {}]", p.x, p.y)
}

/// The raw completion polygon from `origin` to `goal`: `origin`, the A* nodes, `goal`. Every
/// segment is free (the joins are checked, the A* moves are free grid edges).
fn complete(
    ws: &Workspace,
    search: &mut Search,
    origin: Point,
    label: &str,
    goal: Point,
) -> Result<Vec<Point>, String> {
    let unjoined = |what: &str, p: Point| {
        format!(
            "{what} {} cannot be joined to the planning grid: no free grid node within {CONNECT_RINGS} cells \
             is reachable from it by a free straight segment (try a finer workspace.resolution)",
            fmt_point(p)
        )
    };
    let oc = connect_candidates(ws, origin);
    if oc.is_empty() {
        return Err(unjoined(label, origin));
    }
    let gc = connect_candidates(ws, goal);
    if gc.is_empty() {
        return Err(unjoined("the goal", goal));
    }
    let mut failed_once = false;
    for &o in oc.iter().take(MAX_ORIGINS) {
        if failed_once && search.reached(o) {
            continue; // In the region the last search exhausted.
        }
        let found = search.astar(ws, o, gc[0]).or_else(|| {
            // The search closed o's whole region: any goal candidate in it has its optimal path.
            gc.iter()
                .find(|&&g| search.reached(g))
                .and_then(|&g| search.path_to(g))
        });
        if let Some((nodes, _)) = found {
            let mut poly = Vec::with_capacity(nodes.len() + 2);
            poly.push(origin);
            poly.extend(nodes.iter().map(|&n| ws.node_point(n)));
            poly.push(goal);
            poly.dedup_by(|a, b| a.distance(*b) <= 1e-12);
            return Ok(poly);
        }
        failed_once = true;
    }
    Err(format!(
        "goal unreachable from start: they are in different connected regions of the planning grid \
         (no {}-connected path of free moves joins {label} {} to the goal {})",
        ws.moves(),
        fmt_point(origin),
        fmt_point(goal)
    ))
}

/// Points per B-spline span: about four per grid cell of the span's control polygon, so that the
/// sampled chords follow the curve closely.
fn samples_for(ctrl: &[Point], res: f64) -> usize {
    let len: f64 = ctrl.windows(2).map(|w| w[0].distance(w[1])).sum();
    ((len / (0.25 * res)).ceil() as usize).clamp(2, 256)
}

/// Smooths the free polygon `poly` with a clamped cubic B-spline whose every sampled chord is free
/// (Algorithm 1, step 7: `Path_smooth = B-Spline(Path_A*)`).
///
/// The paper does not say what happens where the curve cuts a corner of an obstacle. Here each
/// span whose sampled chords are not all free has its shaping control points *pinned*: repeated
/// three times, so that the curve passes through them and, where all of a span's control points
/// are pinned, runs along the polygon itself. The curve is rebuilt until every span is free; at
/// worst it is the polygon, which is free.
fn smooth(ws: &Workspace, poly: &[Point]) -> Vec<Point> {
    let n = poly.len();
    if n <= 2 {
        return poly.to_vec();
    }
    let res = ws.resolution;
    let mut mult = vec![1usize; n];
    'rebuild: for _ in 0..=n {
        let mut ctrl = Vec::with_capacity(n + 8);
        let mut origin = Vec::with_capacity(n + 8);
        for (k, &p) in poly.iter().enumerate() {
            for _ in 0..mult[k] {
                ctrl.push(p);
                origin.push(k);
            }
        }
        let spline = BSpline::new(&ctrl);
        let mut out: Vec<Point> = Vec::with_capacity(4 * n);
        let mut pinned_any = false;
        let mut failed = false;
        for s in 0..spline.spans() {
            let range = spline.span_controls(s);
            let count = samples_for(&ctrl[range.clone()], res);
            let mut pts: Vec<Point> = spline.sample_span(s, count).collect();
            pts.push(if s + 1 == spline.spans() {
                poly[n - 1]
            } else {
                spline.point((s + 1) as f64)
            });
            let free = pts.windows(2).all(|w| ws.segment_free(w[0], w[1]));
            if !free {
                failed = true;
                for k in range.map(|i| origin[i]) {
                    if k > 0 && k + 1 < n && mult[k] < 3 {
                        mult[k] = 3;
                        pinned_any = true;
                    }
                }
            }
            if !failed {
                out.extend(&pts[..pts.len() - 1]);
            }
        }
        if !failed {
            out.push(poly[n - 1]);
            return out;
        }
        if !pinned_any {
            break 'rebuild;
        }
    }
    poly.to_vec()
}

/// Resamples the free polyline `poly` so that consecutive points are at most `resolution` apart
/// and every segment between them is free: greedily, the next point is the one `resolution`
/// further along the polyline if the chord to it is free, else the next vertex of the polyline
/// (which is at most half a cell ahead after subdivision, and whose chord lies on a free segment).
/// Ends on the polyline's last point exactly.
fn resample(ws: &Workspace, poly: &[Point]) -> Vec<Point> {
    let res = ws.resolution;
    // Subdivide so that every segment is at most half a cell long.
    let mut dense: Vec<Point> = Vec::with_capacity(poly.len() * 2);
    for w in poly.windows(2) {
        let k = ((w[0].distance(w[1]) / (0.5 * res)).ceil() as usize).max(1);
        for i in 0..k {
            dense.push(w[0].lerp(w[1], i as f64 / k as f64));
        }
    }
    let Some(&last) = poly.last() else {
        return Vec::new();
    };
    dense.push(last);
    dense.dedup_by(|a, b| a.distance(*b) <= 1e-12);
    let mut cum = Vec::with_capacity(dense.len());
    let mut acc = 0.0;
    cum.push(0.0);
    for w in dense.windows(2) {
        acc += w[0].distance(w[1]);
        cum.push(acc);
    }
    let total = acc;
    let mut out = vec![dense[0]];
    let (mut cur, mut s, mut seg) = (dense[0], 0.0f64, 0usize);
    while total - s > 1e-12 {
        // The point `res` further along (or the end); a hair less, so that rounding never
        // makes a chord on a straight stretch longer than `res`.
        let target = s + res * (1.0 - 1e-12);
        let (cand, cand_s, cand_seg) = if target >= total {
            (last, total, dense.len() - 1)
        } else {
            let mut k = seg;
            while cum[k + 1] < target {
                k += 1;
            }
            let t = (target - cum[k]) / (cum[k + 1] - cum[k]);
            (dense[k].lerp(dense[k + 1], t), target, k)
        };
        if cur.distance(cand) <= res * (1.0 + 1e-12) && ws.segment_free(cur, cand) {
            out.push(cand);
            (cur, s, seg) = (cand, cand_s, cand_seg);
        } else {
            let k = seg + 1;
            out.push(dense[k]);
            (cur, s, seg) = (dense[k], cum[k], k);
        }
    }
    if let Some(l) = out.last_mut() {
        *l = last;
    }
    out
}
