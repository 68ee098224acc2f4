//! Distance-to-goal fields: one Dijkstra from a goal over the planning grid answers, for every
//! seek-mode copy, the length of its shortest path to the goal (eq. 12) in O(1), where the paper
//! plans a path per copy; the same field replans a robot's path after a seek move (Step 6.6).

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::geometry::Point;
use crate::workspace::{Node, Workspace};

/// Shortest free-path length from every node to one goal point.
#[derive(Debug, Clone)]
pub struct GoalField {
    pub goal: Point,
    /// Per node, in world units; `INFINITY` where the goal cannot be reached.
    pub dist: Vec<f32>,
}

#[derive(PartialEq)]
struct Key(f32);
impl Eq for Key {}
impl PartialOrd for Key {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Key {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0)
    }
}

/// Longest single move of the workspace's move rule: the contract's speed limit `√2 · resolution`,
/// or one cell with `moves = 4` (so every field, attachment and route is 4-connected there).
fn hop(ws: &Workspace) -> f64 {
    ws.max_step() + 1e-9
}

/// Nodes within one move of `p` that a free straight segment joins to it.
pub fn attach(ws: &Workspace, p: Point) -> Vec<(Node, f64)> {
    let h = hop(ws);
    let (ci, cj) = ws.node_coords(ws.nearest_node(p));
    let mut out = Vec::new();
    for j in cj.saturating_sub(2)..=(cj + 2).min(ws.ny - 1) {
        for i in ci.saturating_sub(2)..=(ci + 2).min(ws.nx - 1) {
            let n = j * ws.nx + i;
            let q = ws.node_point(n);
            let d = p.distance(q);
            if d <= h && ws.free.data[n] && ws.segment_free(p, q) {
                out.push((n, d));
            }
        }
    }
    out
}

impl GoalField {
    /// Dijkstra from the goal (seeded at the nodes that reach it in one free move).
    /// `None` when no node reaches the goal.
    pub fn new(ws: &Workspace, goal: Point) -> Option<GoalField> {
        let mut dist = vec![f32::INFINITY; ws.len()];
        let mut heap = BinaryHeap::new();
        for (n, d) in attach(ws, goal) {
            dist[n] = d as f32;
            heap.push(Reverse((Key(d as f32), n)));
        }
        if heap.is_empty() {
            return None;
        }
        while let Some(Reverse((Key(d), n))) = heap.pop() {
            if d > dist[n] {
                continue;
            }
            for (m, c) in ws.neighbors(n) {
                let nd = d + c as f32;
                if nd < dist[m] {
                    dist[m] = nd;
                    heap.push(Reverse((Key(nd), m)));
                }
            }
        }
        Some(GoalField { goal, dist })
    }

    /// Shortest free-path length from `p` to the goal (eq. 12's path length), through the nodes
    /// one move from `p`; `INFINITY` when none reaches it.
    pub fn value_at(&self, ws: &Workspace, p: Point) -> f64 {
        if p.distance(self.goal) <= hop(ws) && ws.segment_free(p, self.goal) {
            return p.distance(self.goal);
        }
        attach(ws, p)
            .into_iter()
            .map(|(n, d)| d + self.dist[n] as f64)
            .fold(f64::INFINITY, f64::min)
    }

    /// The shortest path from `p` to the goal, moves of at most √2·resolution (Step 6.6's
    /// replanning). Starts with `p`, ends exactly at the goal; `None` if unreachable.
    pub fn route(&self, ws: &Workspace, p: Point) -> Option<Vec<Point>> {
        let mut out = vec![p];
        if p.distance(self.goal) <= hop(ws) && ws.segment_free(p, self.goal) {
            out.push(self.goal);
            return Some(out);
        }
        let (mut n, _) = attach(ws, p)
            .into_iter()
            .map(|(n, d)| (n, d + self.dist[n] as f64))
            .filter(|x| x.1.is_finite())
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))?;
        loop {
            let q = ws.node_point(n);
            out.push(q);
            let here = self.dist[n] as f64;
            if q.distance(self.goal) <= hop(ws)
                && (q.distance(self.goal) - here).abs() < 1e-4
                && ws.segment_free(q, self.goal)
            {
                if q.distance(self.goal) > 1e-12 {
                    out.push(self.goal);
                }
                return Some(out);
            }
            let next = ws
                .neighbors(n)
                .map(|(m, c)| (m, c + self.dist[m] as f64))
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))?;
            if self.dist[next.0] as f64 >= here {
                return None;
            }
            n = next.0;
        }
    }
}
