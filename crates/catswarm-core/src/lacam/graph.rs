//! The planning grid as the configuration search sees it: neighbour lists, each robot's
//! distance in steps to its goal, and which pairs of moves keep the separation.

use crate::geometry::{closest_approach, Point};
use crate::workspace::{Node, Workspace};

/// A distance for nodes from which the goal cannot be reached.
pub(crate) const FAR: u32 = u32::MAX;

/// The grid's free moves (the workspace's edges, so the move rule and corner rules are the
/// simulation's own) and the separation moves must keep.
pub(crate) struct Graph<'w> {
    pub ws: &'w Workspace,
    start: Vec<u32>,
    adj: Vec<u32>,
    sep: f64,
    /// Robots whose nodes are further apart than this (in cells, on either axis) cannot come
    /// closer than the separation within one step.
    pub reach: i64,
    /// Robots whose nodes are further apart than this (cells, on either axis) conflict over a
    /// step only by both ending on one node: at separation 0.7 or 1.0 with axis moves, 1 (a swap,
    /// following a robot that turns), where [`Self::reach`] is 2. A check of a move may then ask
    /// the one robot bound for its end node, and only the robots this near for the rest.
    pub near: i64,
    /// Whether a robot may enter a node only behind one that leaves it straight on: true when
    /// following one that turns at right angles comes closer than the separation (on a unit
    /// grid, from `sep > 1/sqrt(2)`: robots as wide as a cell). PIBT then plans its pushes by
    /// this rule instead of finding it out by failing (see [`super::pibt`]).
    pub straight_only: bool,
    /// Whether two moves conflict only by sharing a node (at the start or the end) or by a
    /// swap: MAPF's rule, which separation 0.7 with axis moves reduces to (checked on the unit
    /// pattern within reach). [`Self::conflict`] then answers without the continuous test.
    pub node_rule: bool,
    /// Each node's cell, to read the moves' offsets without dividing.
    cell: Vec<[i32; 2]>,
    /// [`Self::conflict`]'s continuous test for one-cell moves of robots at most
    /// [`CONFLICT_SPAN`] cells apart, by offsets (see [`conflict_table`]); `None` unless the
    /// resolution is a power of two.
    near_conflict: Option<Vec<bool>>,
}

/// Whether robots `sep` apart on `ws`'s grid may follow one another only straight on: the
/// closest two robots come when one follows the other into its node while that one turns at
/// right angles, half a diagonal (separation 1.0 on a unit grid; not MAPF's 0.7).
pub fn straight_only(ws: &Workspace, sep: f64) -> bool {
    let h = ws.resolution;
    let turn = closest_approach(
        Point::new(0.0, 0.0),
        Point::new(h, 0.0),
        Point::new(h, 0.0),
        Point::new(h, h),
    );
    turn < sep + crate::geometry::MARGIN
}

/// The offsets (cells, on either axis) between two robots the conflict table covers.
const CONFLICT_SPAN: i32 = 4;

impl<'w> Graph<'w> {
    pub fn new(ws: &'w Workspace, sep: f64) -> Graph<'w> {
        let mut start = Vec::with_capacity(ws.len() + 1);
        let mut adj = Vec::new();
        for n in 0..ws.len() {
            start.push(adj.len() as u32);
            if ws.free.data[n] {
                adj.extend(ws.neighbors(n).map(|(m, _)| m as u32));
            }
        }
        start.push(adj.len() as u32);
        // Two robots `k` cells apart on an axis, each moving at most one cell per axis, stay at
        // least `k - 2` cells apart on it: safe once `(k - 2) * resolution >= sep`.
        let reach = ((sep / ws.resolution + 2.0 - 1e-9).ceil() as i64 - 1).max(1);
        let cell = (0..ws.len())
            .map(|n| [(n % ws.nx) as i32, (n / ws.nx) as i32])
            .collect();
        Graph {
            ws,
            start,
            adj,
            sep,
            reach,
            near: near_reach(ws, sep, reach),
            straight_only: straight_only(ws, sep),
            node_rule: node_rule(ws, sep, reach),
            cell,
            near_conflict: conflict_table(ws.resolution, sep),
        }
    }

    /// [`waits_by_node`] for this grid and separation.
    pub fn waits_by_node(&self) -> bool {
        waits_by_node(self.ws, self.sep, self.reach)
    }

    #[inline]
    pub fn neighbors(&self, n: u32) -> &[u32] {
        &self.adj[self.start[n as usize] as usize..self.start[n as usize + 1] as usize]
    }

    /// Whether the moves `a0`→`a1` and `b0`→`b1`, made together over one step, come closer than
    /// the separation at some instant (the contract's rule; a swap, a crossing of diagonals or
    /// a robot turning away from one that follows it into its cell all do).
    #[inline]
    pub fn conflict(&self, a0: u32, a1: u32, b0: u32, b1: u32) -> bool {
        // The node and swap rules first: they hold whatever the separation (even 0).
        if a1 == b1 || (a0 == b1 && a1 == b0) {
            return true;
        }
        if self.node_rule {
            // Robots that start on one node are at distance 0 at once; nothing else conflicts.
            // (A tenth of a search's and a refinement's instructions at 0.7 went to the table.)
            return a0 == b0;
        }
        if let Some(t) = &self.near_conflict {
            let c = |n: u32| self.cell[n as usize];
            let (pa, pb) = (c(a0), c(b0));
            let (qa, qb) = (c(a1), c(b1));
            let ma = [qa[0] - pa[0], qa[1] - pa[1]];
            let mb = [qb[0] - pb[0], qb[1] - pb[1]];
            let o = [pb[0] - pa[0], pb[1] - pa[1]];
            if o[0].abs() <= CONFLICT_SPAN
                && o[1].abs() <= CONFLICT_SPAN
                && ma.iter().chain(&mb).all(|m| m.abs() <= 1)
            {
                return t[conflict_index(o, ma, mb)];
            }
        }
        let p = |n: u32| self.ws.node_point(n as Node);
        closest_approach(p(a0), p(a1), p(b0), p(b1)) < self.sep + crate::geometry::MARGIN
    }

    /// Calls `f` for every node within [`Self::reach`] cells of `n` on both axes.
    #[inline]
    pub fn around(&self, n: u32, f: impl FnMut(u32) -> bool) -> bool {
        self.around_within(n, self.reach, f)
    }

    /// Calls `f` for every node within `r` cells of `n` on both axes, while it returns true;
    /// whether it always did.
    #[inline]
    pub fn around_within(&self, n: u32, r: i64, mut f: impl FnMut(u32) -> bool) -> bool {
        let (nx, ny) = (self.ws.nx as i64, self.ws.ny as i64);
        let (x, y) = (n as i64 % nx, n as i64 / nx);
        for j in (y - r).max(0)..=(y + r).min(ny - 1) {
            for i in (x - r).max(0)..=(x + r).min(nx - 1) {
                if !f((j * nx + i) as u32) {
                    return false;
                }
            }
        }
        true
    }

    /// Steps from every node to `goal` (breadth-first; the grid's moves are symmetric), [`FAR`]
    /// where it cannot be reached.
    pub fn distances(&self, goal: u32) -> Vec<u32> {
        let mut d = vec![FAR; self.ws.len()];
        // Each node enters the queue once: a plain vector read from the front is the queue.
        let mut queue: Vec<u32> = Vec::with_capacity(self.ws.len());
        d[goal as usize] = 0;
        queue.push(goal);
        let mut head = 0;
        while let Some(&v) = queue.get(head) {
            head += 1;
            let next = d[v as usize] + 1;
            for &m in self.neighbors(v) {
                if d[m as usize] == FAR {
                    d[m as usize] = next;
                    queue.push(m);
                }
            }
        }
        d
    }
}

/// Calls `f` for every pair of one-cell moves (or waits) of the grid's move set on the unit
/// pattern: one robot from the origin to `a1`, the other from `o` (within `reach` cells on both
/// axes) to `b1`, with the closest approach of the two moves; while `f` returns true, and whether
/// it always did. ([`node_rule`] and [`near_reach`] read the same pattern.)
fn unit_move_pairs(
    ws: &Workspace,
    reach: i64,
    mut f: impl FnMut((i64, i64), (i64, i64), (i64, i64), f64) -> bool,
) -> bool {
    let r = ws.resolution;
    let dirs: Vec<(i64, i64)> = crate::workspace::unit_moves(ws.moves())
        .map(|p| (p.x.round() as i64, p.y.round() as i64))
        .chain([(0, 0)])
        .collect();
    let pt = |x: i64, y: i64| Point::new(x as f64 * r, y as f64 * r);
    for ox in -reach..=reach {
        for oy in -reach..=reach {
            for &(ax, ay) in &dirs {
                for &(bx, by) in &dirs {
                    let b1 = (ox + bx, oy + by);
                    let d = closest_approach(pt(0, 0), pt(ax, ay), pt(ox, oy), pt(b1.0, b1.1));
                    if !f((ox, oy), (ax, ay), b1, d) {
                        return false;
                    }
                }
            }
        }
    }
    true
}

/// [`Graph::node_rule`]: whether every pair of one-cell moves (or waits) from nodes within
/// `reach` that shares no node and is no swap keeps the separation, tried on the unit pattern.
fn node_rule(ws: &Workspace, sep: f64, reach: i64) -> bool {
    // At separation 0 robots starting on one node need not conflict: no rule to shortcut.
    if sep <= 0.0 {
        return false;
    }
    unit_move_pairs(ws, reach, |o, a1, b1, d| {
        let shared = o == (0, 0) || a1 == b1 || (a1 == o && b1 == (0, 0));
        shared || d >= sep + crate::geometry::MARGIN
    })
}

/// Whether a robot waiting on a node conflicts with another's one-cell move (or wait) only when
/// that one starts or ends on the node, tried on the unit pattern within `reach`: true with axis
/// moves up to separation 1.0 (a robot passing beside one that waits keeps a cell from it), not
/// with diagonal moves (one cutting a corner passes half a diagonal from it). The refinement's
/// search over safe intervals ([`super::sipp`]) needs it.
pub(super) fn waits_by_node(ws: &Workspace, sep: f64, reach: i64) -> bool {
    unit_move_pairs(ws, reach, |o, a1, b1, d| {
        a1 != (0, 0) || o == (0, 0) || b1 == (0, 0) || d >= sep + crate::geometry::MARGIN
    })
}

/// [`Graph::near`]: the largest offset (cells, on either axis) between two robots' nodes at
/// which a pair of one-cell moves (or waits) not ending on one node comes closer than `sep`,
/// tried on the unit pattern within `reach` (a swap counts whatever the separation).
fn near_reach(ws: &Workspace, sep: f64, reach: i64) -> i64 {
    let mut near = 0;
    unit_move_pairs(ws, reach, |o, a1, b1, d| {
        let swap = a1 == o && b1 == (0, 0);
        if a1 != b1 && (swap || d < sep + crate::geometry::MARGIN) {
            near = near.max(o.0.abs().max(o.1.abs()));
        }
        true
    });
    near
}

/// Where the continuous test of robots `o` cells apart, moving by `ma` and `mb` cells, sits in the
/// conflict table.
#[inline]
fn conflict_index(o: [i32; 2], ma: [i32; 2], mb: [i32; 2]) -> usize {
    let side = 2 * CONFLICT_SPAN + 1;
    let at = (o[1] + CONFLICT_SPAN) * side + (o[0] + CONFLICT_SPAN);
    let m = |d: [i32; 2]| (d[1] + 1) * 3 + (d[0] + 1);
    (at * 81 + m(ma) * 9 + m(mb)) as usize
}

/// [`Graph::conflict`]'s continuous test (closest approach below the separation) for every
/// offset between two robots up to [`CONFLICT_SPAN`] cells and every pair of one-cell moves,
/// computed once: the test is most of PIBT's time and every robot asks it of each robot around,
/// for each of its moves. Only when the resolution `h` is a power of two: the nodes' coordinates
/// are then whole multiples of it, so their differences (all the test reads) come out exactly
/// the same from the first robot at the origin as from anywhere on the grid, and the table
/// answers bit for bit what the test would.
fn conflict_table(h: f64, sep: f64) -> Option<Vec<bool>> {
    let power_of_two = h > 0.0 && h.is_finite() && h.to_bits() & ((1u64 << 52) - 1) == 0;
    if !power_of_two {
        return None;
    }
    let side = 2 * CONFLICT_SPAN + 1;
    let mut t = vec![false; (side * side * 81) as usize];
    let p = |x: i32, y: i32| Point::new(x as f64, y as f64) * h;
    for oy in -CONFLICT_SPAN..=CONFLICT_SPAN {
        for ox in -CONFLICT_SPAN..=CONFLICT_SPAN {
            for ma in 0..9 {
                for mb in 0..9 {
                    let (ax, ay) = (ma % 3 - 1, ma / 3 - 1);
                    let (bx, by) = (mb % 3 - 1, mb / 3 - 1);
                    let d = closest_approach(p(0, 0), p(ax, ay), p(ox, oy), p(ox + bx, oy + by));
                    t[conflict_index([ox, oy], [ax, ay], [bx, by])] =
                        d < sep + crate::geometry::MARGIN;
                }
            }
        }
    }
    Some(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The move checks that ask only the robot bound for a move's end node and the robots
    /// within [`Graph::near`] are exact: beyond `near` (within reach) no pair of moves conflicts
    /// unless both end on one node; and at the benchmark's widths `near` is 1 with axis moves.
    #[test]
    fn beyond_near_only_a_shared_end_node_conflicts() {
        let sc = crate::Scenario::paper();
        for moves in [4, 8] {
            let ws = Workspace::with_moves(&sc.world, moves);
            for sep in [0.0, 0.5, 0.7, 1.0, 1.5] {
                let g = Graph::new(&ws, sep);
                if moves == 4 && (sep == 0.7 || sep == 1.0) && ws.resolution == 1.0 {
                    assert_eq!((g.near, g.reach), (1, 2));
                }
                let (x, y) = (ws.nx as u32 / 2, ws.ny as u32 / 2);
                let a0 = y * ws.nx as u32 + x;
                let far = |b: u32| {
                    let dx = (b % ws.nx as u32).abs_diff(x) as i64;
                    let dy = (b / ws.nx as u32).abs_diff(y) as i64;
                    dx.max(dy) > g.near && dx.max(dy) <= g.reach
                };
                for b0 in (0..ws.len() as u32).filter(|&b| ws.free.data[b as usize] && far(b)) {
                    for &a1 in g.neighbors(a0).iter().chain([&a0]) {
                        for &b1 in g.neighbors(b0).iter().chain([&b0]) {
                            assert!(
                                a1 == b1 || !g.conflict(a0, a1, b0, b1),
                                "sep {sep}: {a0}->{a1}, {b0}->{b1}"
                            );
                        }
                    }
                }
            }
        }
    }

    /// The table is a shortcut: for every pair of moves it covers, on a grid whose resolution is
    /// a power of two, it must answer what the continuous test answers.
    #[test]
    fn the_conflict_table_and_the_node_rule_answer_what_the_continuous_test_does() {
        let sc = crate::Scenario::paper();
        let mut node_rule = Vec::new();
        for (moves, sep) in [4, 8]
            .into_iter()
            .flat_map(|m| [0.0, 0.5, 0.7, 1.0, 1.5].map(|s| (m, s)))
        {
            let ws = Workspace::with_moves(&sc.world, moves);
            let g = Graph::new(&ws, sep);
            if g.node_rule {
                node_rule.push((moves, sep));
            }
            assert!(g.near_conflict.is_some() == (ws.resolution.to_bits() << 12 == 0));
            let p = |n: u32| ws.node_point(n as Node);
            let (x, y) = (ws.nx as u32 / 2, ws.ny as u32 / 2);
            let a0 = y * ws.nx as u32 + x;
            let mut checked = 0;
            for b0 in (0..ws.len() as u32).filter(|&b| ws.free.data[b as usize]) {
                if (b0 % ws.nx as u32).abs_diff(x) > 5 || (b0 / ws.nx as u32).abs_diff(y) > 5 {
                    continue;
                }
                for &a1 in g.neighbors(a0).iter().chain([&a0]) {
                    for &b1 in g.neighbors(b0).iter().chain([&b0]) {
                        let want = a1 == b1
                            || (a0 == b1 && a1 == b0)
                            || closest_approach(p(a0), p(a1), p(b0), p(b1))
                                < sep + crate::geometry::MARGIN;
                        assert_eq!(g.conflict(a0, a1, b0, b1), want, "{a0}->{a1}, {b0}->{b1}");
                        checked += 1;
                    }
                }
            }
            assert!(checked > 1000, "{checked}");
        }
        // MAPF's rule at 0.7 with axis moves (and below); never with diagonals (they cross).
        assert_eq!(node_rule, [(4, 0.5), (4, 0.7)]);
    }
}
