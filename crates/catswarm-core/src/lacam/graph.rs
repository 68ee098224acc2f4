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
    /// Whether a robot may enter a node only behind one that leaves it straight on: true when
    /// following one that turns at right angles comes closer than the separation (on a unit
    /// grid, from `sep > 1/sqrt(2)`: robots as wide as a cell). PIBT then plans its pushes by
    /// this rule instead of finding it out by failing (see [`super::pibt`]).
    pub straight_only: bool,
}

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
        // The closest two robots come when one follows the other into its node while that one
        // turns at right angles: half a diagonal.
        let h = ws.resolution;
        let turn = closest_approach(
            Point::new(0.0, 0.0),
            Point::new(h, 0.0),
            Point::new(h, 0.0),
            Point::new(h, h),
        );
        Graph {
            ws,
            start,
            adj,
            sep,
            reach,
            straight_only: turn < sep + crate::geometry::MARGIN,
        }
    }

    /// The separation moves keep.
    pub fn sep(&self) -> f64 {
        self.sep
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
        let p = |n: u32| self.ws.node_point(n as Node);
        // The node and swap rules first: they hold whatever the separation (even 0).
        a1 == b1
            || (a0 == b1 && a1 == b0)
            || closest_approach(p(a0), p(a1), p(b0), p(b1)) < self.sep + crate::geometry::MARGIN
    }

    /// Calls `f` for every node within [`Self::reach`] cells of `n` on both axes.
    #[inline]
    pub fn around(&self, n: u32, mut f: impl FnMut(u32) -> bool) -> bool {
        let (nx, ny) = (self.ws.nx as i64, self.ws.ny as i64);
        let (x, y) = (n as i64 % nx, n as i64 / nx);
        let r = self.reach;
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
        let mut queue = std::collections::VecDeque::new();
        d[goal as usize] = 0;
        queue.push_back(goal);
        while let Some(v) = queue.pop_front() {
            let next = d[v as usize] + 1;
            for &m in self.neighbors(v) {
                if d[m as usize] == FAR {
                    d[m as usize] = next;
                    queue.push_back(m);
                }
            }
        }
        d
    }
}
