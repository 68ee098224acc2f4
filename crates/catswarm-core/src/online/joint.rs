//! A short joint replan of two robots in each other's way, beyond the paper: a breadth-first
//! search over the pair's positions together, in a small window of the grid, for the fewest steps
//! that bring each robot to the best place the window offers on its way (its goal, if inside).
//! It finds the manoeuvres that no single robot's plan can: a robot parked on its goal in a
//! dead-end corridor leaves it entirely, lets the other in, and comes back.

use crate::geometry::{closest_approach, Point, MARGIN};
use crate::online::navigate::attach;
use crate::workspace::{Node, Workspace};

/// How far (in cells, each way) the window reaches from the pair's midpoint.
pub const WINDOW: i64 = 6;

/// Scripts for the two robots: their positions at each following step (equal lengths), or
/// `None` when the window holds no joint way. `dist_a` / `dist_b` give each robot's length to its
/// goal from a node; `others` are robots standing in the window, kept clear of.
pub(crate) fn plan_pair(
    ws: &Workspace,
    (pa, pb): (Point, Point),
    dist_a: &dyn Fn(Node) -> f64,
    dist_b: &dyn Fn(Node) -> f64,
    others: &[Point],
    sep: f64,
) -> Option<(Vec<Point>, Vec<Point>)> {
    let (na, nb, snapped) = snap_pair(ws, (pa, pb), sep)?;
    let (ia, ja) = ws.node_coords(na);
    let (ib, jb) = ws.node_coords(nb);
    let (ci, cj) = ((ia + ib) as i64 / 2, (ja + jb) as i64 / 2);
    let clear = |n: Node| {
        let q = ws.node_point(n);
        others.iter().all(|o| o.distance(q) >= sep + MARGIN)
    };
    // The window's free nodes, numbered; `slot` maps a window cell to its number (dense arrays:
    // this search runs in the simulation's inner loop, hashing would dominate it).
    let side = (2 * WINDOW + 1) as usize;
    let (i0, j0) = (ci - WINDOW, cj - WINDOW);
    let mut slot = vec![usize::MAX; side * side];
    let cell = |n: Node| {
        let (i, j) = ws.node_coords(n);
        let (di, dj) = (i as i64 - i0, j as i64 - j0);
        (di >= 0 && dj >= 0 && (di as usize) < side && (dj as usize) < side)
            .then(|| dj as usize * side + di as usize)
    };
    let mut nodes: Vec<Node> = Vec::new();
    for j in (cj - WINDOW).max(0)..=(cj + WINDOW).min(ws.ny as i64 - 1) {
        for i in (ci - WINDOW).max(0)..=(ci + WINDOW).min(ws.nx as i64 - 1) {
            let n = j as usize * ws.nx + i as usize;
            if ws.free.data[n] && (clear(n) || n == na || n == nb) {
                slot[cell(n).expect("inside the window")] = nodes.len();
                nodes.push(n);
            }
        }
    }
    let local = |n: Node| cell(n).map(|c| slot[c]).filter(|&k| k != usize::MAX);
    let (sa, sb) = (local(na)?, local(nb)?);
    let best = |d: &dyn Fn(Node) -> f64| {
        (0..nodes.len())
            .filter(|&k| d(nodes[k]).is_finite())
            .min_by(|&x, &y| d(nodes[x]).total_cmp(&d(nodes[y])).then(x.cmp(&y)))
    };
    let (ta, tb) = (best(dist_a)?, best(dist_b)?);
    if ta == tb {
        return None;
    }
    let moves: Vec<Vec<usize>> = nodes
        .iter()
        .map(|&n| {
            let mut m = vec![local(n).expect("a window node")];
            m.extend(ws.neighbors(n).filter_map(|(k, _)| local(k)));
            m
        })
        .collect();
    let w = nodes.len();
    let key = |x: usize, y: usize| x * w + y;
    // parent[k]: the state the search came from (u32::MAX: unseen; the start points to itself).
    let mut parent: Vec<u32> = vec![u32::MAX; w * w];
    parent[key(sa, sb)] = key(sa, sb) as u32;
    let mut frontier = vec![(sa, sb)];
    while !frontier.is_empty() {
        let mut next = Vec::new();
        for &(x, y) in &frontier {
            if (x, y) == (ta, tb) {
                let mut way = vec![(x, y)];
                let mut k = key(x, y);
                while parent[k] as usize != k {
                    k = parent[k] as usize;
                    way.push((k / w, k % w));
                }
                if !snapped {
                    way.pop();
                }
                way.reverse();
                let pt = |i: usize| ws.node_point(nodes[i]);
                return Some((
                    way.iter().map(|s| pt(s.0)).collect(),
                    way.iter().map(|s| pt(s.1)).collect(),
                ));
            }
            let (px, py) = (ws.node_point(nodes[x]), ws.node_point(nodes[y]));
            for &x2 in &moves[x] {
                for &y2 in &moves[y] {
                    let k = key(x2, y2);
                    if x2 == y2 || parent[k] != u32::MAX {
                        continue;
                    }
                    let (qx, qy) = (ws.node_point(nodes[x2]), ws.node_point(nodes[y2]));
                    if closest_approach(px, qx, py, qy) < sep + MARGIN {
                        continue;
                    }
                    parent[k] = key(x, y) as u32;
                    next.push((x2, y2));
                }
            }
        }
        frontier = next;
    }
    None
}

/// The pair's starting nodes, and whether a robot must first step onto its own. In an open world
/// robots move along straight lines, off the grid: a robot there first steps onto its nearest
/// node within one move, and the two snaps must keep apart. Elsewhere both must stand on nodes.
fn snap_pair(ws: &Workspace, (pa, pb): (Point, Point), sep: f64) -> Option<(Node, Node, bool)> {
    let open = crate::online::navigate::open_world(ws);
    let snap = |p: Point| {
        ws.node_at(p).or_else(|| {
            if !open {
                return None;
            }
            attach(ws, p)
                .into_iter()
                .min_by(|x, y| x.1.total_cmp(&y.1).then(x.0.cmp(&y.0)))
                .map(|x| x.0)
        })
    };
    let (na, nb) = (snap(pa)?, snap(pb)?);
    let snapped = ws.node_point(na) != pa || ws.node_point(nb) != pb;
    let apart =
        !snapped || closest_approach(pa, ws.node_point(na), pb, ws.node_point(nb)) >= sep + MARGIN;
    (na != nb && apart).then_some((na, nb, snapped))
}
