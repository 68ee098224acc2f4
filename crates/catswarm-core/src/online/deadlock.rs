//! Deadlock: detection and resolution, beyond the paper.
//!
//! The paper claims its method is free of deadlock; it is not in general (two robots meeting
//! head-on in a one-lane corridor, a robot whose goal blocks another's only way). A robot that has
//! made no progress for [`STALL_STEPS`] steps is deadlocked. The robot in its way with the lower
//! priority backs off: it plans a way (breadth-first over the grid, never through the stalled
//! robot) to the nearest free node off the stalled robot's path, holds there until that robot has
//! passed, then returns to its own goal. An order carries the priority of the robot it serves, so a
//! robot backing off can in turn move a lower robot out of its own way (priority inheritance), and
//! no two robots can order each other out of the way in a cycle.

use std::collections::VecDeque;

use crate::geometry::{Point, SAME_POINT};
use crate::online::bot::{Bot, Evade};
use crate::online::detect::{cell_index, SpatialHash};
use crate::online::navigate::{attach, GoalFields};
use crate::workspace::Workspace;

/// Steps without progress after which a robot counts as deadlocked.
pub const STALL_STEPS: u32 = 6;
/// How far along the stalled robot's path the refuge must stay clear of.
const PATH_HORIZON: usize = 48;
/// At most this many other robots in the window for a joint replan of two.
const CROWD: usize = 12;
/// How many nodes the search for a refuge may visit.
const SEARCH_LIMIT: usize = 4096;

fn priority(b: &Bot) -> u32 {
    b.evade.as_ref().map_or(b.rank, |e| e.priority.min(b.rank))
}

/// The refuge search's memory, kept from one search to the next: which grid nodes the search
/// has reached (`seen[n] == round`) and from where. A search used to hash its nodes into a map
/// made anew each time (with the test against the served robot's way, most of a ring's deadlock
/// handling); a round number makes the marks of earlier searches void at no cost.
#[derive(Debug, Clone, Default)]
pub(crate) struct Marks {
    round: u32,
    seen: Vec<u32>,
    parent: Vec<u32>,
}

impl Marks {
    /// A new search over `nodes` grid nodes: no node reached yet.
    fn begin(&mut self, nodes: usize) {
        if self.seen.len() != nodes || self.round == u32::MAX {
            self.seen = vec![0; nodes];
            self.parent = vec![0; nodes];
            self.round = 0;
        }
        self.round += 1;
    }

    fn reached(&self, n: usize) -> bool {
        self.seen[n] == self.round
    }

    /// Marks `n` reached from `from` (`u32::MAX`: a first node).
    fn reach(&mut self, n: usize, from: u32) {
        self.seen[n] = self.round;
        self.parent[n] = from;
    }
}

/// Releases finished orders and issues new ones; returns how many deadlocks it resolved.
pub(crate) fn resolve(
    bots: &mut [Bot],
    ws: &Workspace,
    hash: &SpatialHash,
    sep: f64,
    t: usize,
    (fields, marks): (&mut GoalFields, &mut Marks),
) -> usize {
    // The longest move in one step (the contract's speed limit).
    let hop = ws.resolution * std::f64::consts::SQRT_2;
    release(bots, ws, sep + hop, t, fields);
    issue(bots, ws, hash, (sep, hop), t, (fields, marks))
}

/// Ends the orders that are done: the served robot has passed (its way ahead keeps clear of
/// us by more than `reach`), arrived, or time is up.
fn release(bots: &mut [Bot], ws: &Workspace, reach: f64, t: usize, fields: &mut GoalFields) {
    for i in 0..bots.len() {
        let Some(e) = bots[i].evade.clone() else {
            continue;
        };
        let served = &bots[e.for_robot];
        let at_refuge = bots[i].pos.distance(e.refuge) <= SAME_POINT;
        let clear = served
            .ahead(PATH_HORIZON)
            .iter()
            .chain(std::iter::once(&served.pos))
            .all(|p| p.distance(bots[i].pos) > reach);
        if t > e.deadline || (at_refuge && (clear || served.arrived)) {
            bots[i].evade = None;
            if bots[i].replan(i, ws, fields) {
                bots[i].arrived = false;
            }
        }
    }
}

/// New orders for the robots stalled longest: a back-off to a refuge or a joint replan of the
/// pair; returns how many it issued.
fn issue(
    bots: &mut [Bot],
    ws: &Workspace,
    hash: &SpatialHash,
    (sep, hop): (f64, f64),
    t: usize,
    (fields, marks): (&mut GoalFields, &mut Marks),
) -> usize {
    let mut resolved = 0;
    let mut order: Vec<usize> = (0..bots.len())
        .filter(|&i| !bots[i].arrived && bots[i].stall >= STALL_STEPS && bots[i].script.is_empty())
        .collect();
    order.sort_by_key(|&i| (priority(&bots[i]), i));
    let mut near = Vec::new();
    for a in order {
        if bots[a].stall < STALL_STEPS {
            continue;
        }
        let Some(b) = blocker(bots, a, hash, sep, hop, &mut near) else {
            // Nothing to move: a fresh plan may find another way.
            if bots[a].stall >= 2 * STALL_STEPS && bots[a].evade.is_none() {
                bots[a].replan(a, ws, fields);
            }
            continue;
        };
        let (pa, pb) = (priority(&bots[a]), priority(&bots[b]));
        let (mover, served) = if pa < pb || bots[b].arrived {
            (b, a)
        } else {
            (a, b)
        };
        if bots[mover]
            .evade
            .as_ref()
            .is_some_and(|e| e.for_robot == served)
        {
            continue;
        }
        if !bots[b].script.is_empty() {
            continue;
        }
        // A goal near the pair (one robot may have to get past the other to it, or out of its
        // way): the pair's joint replan first; else a back-off first, and the joint replan when
        // there is no way out for one robot alone.
        let mid = (bots[a].pos + bots[b].pos) * 0.5;
        let window = crate::online::joint::WINDOW as f64 * ws.resolution;
        let near_goal = |k: usize| (bots[k].goal - mid).abs().max_element() <= window;
        let goal_in_way = near_goal(a) || near_goal(b);
        if goal_in_way && self_plan(ws, hash, bots, (a, b), sep, fields, &mut resolved) {
            continue;
        }
        // The served robot may itself be backing off for the mover (an older order the other
        // way round): that order is void now, or the two would back off for each other.
        if bots[served]
            .evade
            .as_ref()
            .is_some_and(|e| e.for_robot == mover)
        {
            bots[served].evade = None;
            bots[served].replan(served, ws, fields);
        }
        if let Some(way) = refuge(ws, hash, bots, (mover, served), sep, marks) {
            let p = priority(&bots[served]);
            let refuge = *way.last().expect("a way has points");
            let deadline = t + 8 * way.len() + 4 * PATH_HORIZON;
            bots[mover].evade = Some(Evade {
                for_robot: served,
                priority: p,
                refuge,
                deadline,
            });
            bots[mover].set_path(way);
            bots[mover].arrived = false;
            bots[a].stall = 0;
            resolved += 1;
            continue;
        }
        if !goal_in_way {
            self_plan(ws, hash, bots, (a, b), sep, fields, &mut resolved);
        }
    }
    resolved
}

/// The robot in `a`'s way: the nearest one close to the next few points of its plan that is
/// not moving on either (stalled, home, or backing off).
fn blocker(
    bots: &[Bot],
    a: usize,
    hash: &SpatialHash,
    sep: f64,
    hop: f64,
    near: &mut Vec<usize>,
) -> Option<usize> {
    let ahead: Vec<Point> = bots[a].ahead(3).to_vec();
    // In no set order: the nearest is chosen with ties broken by index.
    hash.near_unordered(bots[a].pos, sep + 4.0 * hop, near);
    // A robot closer than `r` to a point ahead lies within `r` of it on each axis: the box
    // around the points ahead, grown by `r` and a hair (far above rounding), leaves out only
    // robots the distance test below would (most of the 5 × 5 cells asked, each robot read once
    // instead of measured against three points).
    let r = sep + hop * 0.5;
    let gap = r + 1e-6;
    let lo = ahead.iter().copied().fold(Point::INFINITY, Point::min) - Point::splat(gap);
    let hi = ahead.iter().copied().fold(Point::NEG_INFINITY, Point::max) + Point::splat(gap);
    near.iter()
        .copied()
        .filter(|&j| j != a)
        .filter(|&j| {
            let q = bots[j].pos;
            q.x >= lo.x && q.x <= hi.x && q.y >= lo.y && q.y <= hi.y
        })
        .filter(|&j| ahead.iter().any(|p| p.distance(bots[j].pos) < r))
        .filter(|&j| bots[j].stall > 0 || bots[j].arrived || bots[j].evade.is_some())
        .min_by(|&x, &y| {
            bots[x]
                .pos
                .distance(bots[a].pos)
                .total_cmp(&bots[y].pos.distance(bots[a].pos))
                .then(x.cmp(&y))
        })
}

/// Gives robots `a` and `b` the scripts of their joint replan, if the window holds one.
fn self_plan(
    ws: &Workspace,
    hash: &SpatialHash,
    bots: &mut [Bot],
    (a, b): (usize, usize),
    sep: f64,
    fields: &mut GoalFields,
    resolved: &mut usize,
) -> bool {
    let Some((sa, sb)) = pair_plan(ws, hash, bots, (a, b), sep, fields) else {
        return false;
    };
    bots[a].script = sa.into();
    bots[b].script = sb.into();
    bots[a].partner = b;
    bots[b].partner = a;
    for k in [a, b] {
        bots[k].evade = None;
        bots[k].stall = 0;
        bots[k].arrived = false;
    }
    *resolved += 1;
    true
}

/// The joint replan of robots `a` and `b` (see `joint`), with the robots around them kept clear of.
fn pair_plan(
    ws: &Workspace,
    hash: &SpatialHash,
    bots: &[Bot],
    (a, b): (usize, usize),
    sep: f64,
    fields: &mut GoalFields,
) -> Option<(Vec<Point>, Vec<Point>)> {
    let (pa, pb) = (bots[a].pos, bots[b].pos);
    let mut near = Vec::new();
    let reach = (crate::online::joint::WINDOW as f64 + 2.0) * ws.resolution;
    hash.near((pa + pb) * 0.5, reach, &mut near);
    let others: Vec<Point> = near
        .iter()
        .filter(|&&j| j != a && j != b)
        .map(|&j| bots[j].pos)
        .collect();
    // In a crowd a plan for two is out of date at once, and it holds up the others: leave crowds
    // to the pushes and back-offs.
    if others.len() > CROWD {
        return None;
    }
    fields.field(ws, a, bots[a].goal, pa)?;
    fields.field(ws, b, bots[b].goal, pb)?;
    let fa = fields.made(a)?;
    let fb = fields.made(b)?;
    crate::online::joint::plan_pair(
        ws,
        (pa, pb),
        &|n| fa.dist(ws, n),
        &|n| fb.dist(ws, n),
        &others,
        sep,
    )
}

/// A way for `mover` to a free node off `served`'s path: breadth-first over the grid, never
/// within the separation of `served`, ending where no other robot stands.
fn refuge(
    ws: &Workspace,
    hash: &SpatialHash,
    bots: &[Bot],
    (mover, served): (usize, usize),
    sep: f64,
    marks: &mut Marks,
) -> Option<Vec<Point>> {
    let s = &bots[served];
    let hop = ws.resolution * std::f64::consts::SQRT_2;
    let mut avoid: Vec<Point> = vec![s.pos];
    avoid.extend_from_slice(s.ahead(PATH_HORIZON));
    let avoid = Buckets::new(&avoid, sep + hop * 0.5);
    let on_path = |q: Point| avoid.near_any(q);
    let blocked_by_served = |q: Point| q.distance(s.pos) < sep + 1e-6;
    // No robot has moved yet this step: the hash's points are where the robots stand, and its
    // squared distance is the one `distance` takes the root of (no robot read again).
    let taken = |q: Point| {
        hash.any_within_at(q, sep + 1e-6, |j, _, d2| {
            j != mover && d2.sqrt() < sep + 1e-6
        })
    };
    let start = bots[mover].pos;
    marks.begin(ws.free.data.len());
    let mut queue = VecDeque::new();
    for (n, _) in attach(ws, start) {
        if !blocked_by_served(ws.node_point(n)) && !marks.reached(n) {
            marks.reach(n, u32::MAX);
            queue.push_back(n);
        }
    }
    let mut visited = 0;
    while let Some(n) = queue.pop_front() {
        visited += 1;
        if visited > SEARCH_LIMIT {
            return None;
        }
        let q = ws.node_point(n);
        if !on_path(q) && !taken(q) {
            let mut way = vec![q];
            let mut k = n;
            while marks.reached(k) {
                let p = marks.parent[k];
                if p == u32::MAX {
                    break;
                }
                way.push(ws.node_point(p as usize));
                k = p as usize;
            }
            way.push(start);
            way.reverse();
            way.dedup_by(|x, y| x.distance(*y) <= 1e-12);
            return Some(way);
        }
        for (m, p) in ws.neighbor_points(n) {
            if !marks.reached(m) && !blocked_by_served(p) {
                marks.reach(m, n as u32);
                queue.push_back(m);
            }
        }
    }
    None
}

/// Whether some point of `pts` lies closer than `r` to `q`: `pts.iter().any(|p| p.distance(q) <
/// r)`, the same answer, with the square root skipped for points farther than `r` on one axis.
/// The refuge search asks it of every node it visits against the served robot's next 48 points
/// (most of a ring's deadlock handling). Exact: a computed distance is never below either axis
/// gap (rounding costs a relative 1e-16 at most, far under the 1e-12 of slack).
fn near_any(pts: &[Point], q: Point, r: f64) -> bool {
    let gap = r * (1.0 + 1e-12);
    pts.iter().any(|p| {
        let d = *p - q;
        d.x.abs() <= gap && d.y.abs() <= gap && p.distance(q) < r
    })
}

/// Points bucketed into square cells of twice the radius `r`, for [`near_any`]'s question
/// asked of many places: only the 3 × 3 cells around a place hold points within `r` of it.
/// The served robot's way is 49 points; a refuge search asks it of every node it visits.
struct Buckets {
    r: f64,
    cell: f64,
    origin: Point,
    nx: usize,
    ny: usize,
    /// `pts[start[c]..start[c + 1]]` are the points of cell `c`.
    start: Vec<u32>,
    pts: Vec<Point>,
}

impl Buckets {
    /// At most this many cells a side: a way longer than that (never, at 48 points a move apart
    /// and a radius of a move) goes into the border cells, which stay exact.
    const MAX_SIDE: usize = 64;

    fn new(pts: &[Point], r: f64) -> Buckets {
        let cell = (2.0 * r * (1.0 + 1e-12)).max(1e-9);
        let lo = pts.iter().copied().fold(Point::INFINITY, Point::min);
        let hi = pts.iter().copied().fold(Point::NEG_INFINITY, Point::max);
        let origin = if pts.is_empty() { Point::ZERO } else { lo };
        let side = |w: f64| ((w / cell) as usize + 1).clamp(1, Self::MAX_SIDE);
        let (nx, ny) = if pts.is_empty() {
            (1, 1)
        } else {
            (side(hi.x - lo.x), side(hi.y - lo.y))
        };
        let mut b = Buckets {
            r,
            cell,
            origin,
            nx,
            ny,
            start: vec![0; nx * ny + 1],
            pts: vec![Point::ZERO; pts.len()],
        };
        let keys: Vec<usize> = pts.iter().map(|&p| b.key(p)).collect();
        for &k in &keys {
            b.start[k + 1] += 1;
        }
        for c in 0..nx * ny {
            b.start[c + 1] += b.start[c];
        }
        let mut fill = b.start.clone();
        for (p, &k) in pts.iter().zip(&keys) {
            b.pts[fill[k] as usize] = *p;
            fill[k] += 1;
        }
        b
    }

    /// Cell coordinates of `p`, clamped to the grid (a place beyond it asks the border cells).
    fn coords(&self, p: Point) -> (usize, usize) {
        let c = (p - self.origin) / self.cell;
        (cell_index(c.x, self.nx), cell_index(c.y, self.ny))
    }

    fn key(&self, p: Point) -> usize {
        let (x, y) = self.coords(p);
        y * self.nx + x
    }

    /// [`near_any`] of all the points: the same answer. A point within `r` of `q` on both axes
    /// lies at most one cell from `q`'s on each axis (cells are `2r` wide, a hair more), and
    /// clamping keeps that true at the borders.
    fn near_any(&self, q: Point) -> bool {
        let (x, y) = self.coords(q);
        let (x0, x1) = (x.saturating_sub(1), (x + 1).min(self.nx - 1));
        for row in y.saturating_sub(1)..=(y + 1).min(self.ny - 1) {
            let (a, b) = (row * self.nx + x0, row * self.nx + x1);
            let pts = &self.pts[self.start[a] as usize..self.start[b + 1] as usize];
            if near_any(pts, q, self.r) {
                return true;
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::{near_any, Buckets};
    use crate::geometry::Point;
    use rand::{Rng, SeedableRng};

    /// The refuge search's shortcut gives the plain test's answer, on points at every distance
    /// from well inside to just outside the radius.
    #[test]
    fn near_any_agrees_with_the_plain_distance_test() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(14);
        for _ in 0..20_000 {
            let r = rng.gen_range(0.1..3.0);
            let q = Point::new(rng.gen_range(-50.0..50.0), rng.gen_range(-50.0..50.0));
            let pts: Vec<Point> = (0..rng.gen_range(0..6))
                .map(|_| {
                    let a = rng.gen_range(0.0..std::f64::consts::TAU);
                    // Mostly right at the radius, where rounding decides.
                    let d = r
                        * (1.0 + rng.gen_range(-1e-15..1e-15) * rng.gen_range(0.0..2.0f64))
                        * if rng.gen_bool(0.2) {
                            rng.gen_range(0.0..3.0)
                        } else {
                            1.0
                        };
                    q + Point::new(a.cos(), a.sin()) * d
                })
                .collect();
            let plain = pts.iter().any(|p| p.distance(q) < r);
            assert_eq!(near_any(&pts, q, r), plain);
        }
    }

    /// The buckets give the plain test's answer, for ways like a served robot's (a chain of
    /// moves, 49 points) and scattered points, asked at places near them and far off.
    #[test]
    fn buckets_agree_with_the_plain_distance_test() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(15);
        for round in 0..500 {
            let r = rng.gen_range(0.05..3.0);
            let mut p = Point::new(rng.gen_range(-300.0..300.0), rng.gen_range(-300.0..300.0));
            let n = rng.gen_range(0..60);
            let pts: Vec<Point> = (0..n)
                .map(|_| {
                    let a = rng.gen_range(0.0..std::f64::consts::TAU);
                    let step = if round % 3 == 0 {
                        rng.gen_range(0.0..40.0)
                    } else {
                        1.4
                    };
                    p += Point::new(a.cos(), a.sin()) * step;
                    p
                })
                .collect();
            let b = Buckets::new(&pts, r);
            for _ in 0..200 {
                let base = if pts.is_empty() || rng.gen_bool(0.1) {
                    Point::new(rng.gen_range(-600.0..600.0), rng.gen_range(-600.0..600.0))
                } else {
                    pts[rng.gen_range(0..pts.len())]
                };
                let a = rng.gen_range(0.0..std::f64::consts::TAU);
                let d = r * rng.gen_range(0.0..3.0) * (1.0 + rng.gen_range(-1e-15..1e-15));
                let q = base + Point::new(a.cos(), a.sin()) * d;
                assert_eq!(b.near_any(q), pts.iter().any(|p| p.distance(q) < r));
            }
        }
    }
}
