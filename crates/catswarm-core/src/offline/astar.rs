//! A* on the 8-connected planning grid (Algorithm 1, step 7: `Path_A* = A*(SS_i, G_i)`; a
//! workspace built with `moves = 4` is 4-connected, and so is every search here), and the
//! whole-grid distance field that the online phase uses as its seek-mode fitness (eq. 12).
//!
//! Hand-written on flat arrays rather than through a generic crate: a [`Search`] keeps its arrays
//! between searches and marks them with a generation stamp, so a search costs what it expands,
//! not what the grid holds (a 256 × 256 map, 1,000 robots). The `pathfinding` crate checks it in
//! the tests.
//!
//! Costs are `f64` world lengths (`resolution` straight, `√2 · resolution` diagonal), compared
//! with `total_cmp`; integer-scaled costs would drift from the MovingAI `optimal_length`.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use crate::grid::Grid;
use crate::workspace::{Node, Workspace, DIRS};

/// The octile distance between two nodes, in world units: the length of the shortest
/// 8-connected path on an empty grid. A* uses it as its heuristic (admissible and consistent).
///
/// # Example
/// ```
/// use catswarm_core::{offline::astar, scenario::{Format, Scenario, Source}, Workspace};
/// let text = "[workspace]\nwidth = 4.0\nheight = 4.0\n[[robots]]\nname = \"R\"\nstart = [0.5, 0.5]\ngoal = [3.0, 3.0]\n";
/// let sc = Scenario::load(Source { path: "s.toml", stem: "s", text, format: Format::Toml }, &mut |_| Err("".into())).unwrap();
/// let ws = Workspace::new(&sc.world);
/// // From node (0, 0) to node (3, 1): two straight moves and one diagonal.
/// let d = astar::octile(&ws, 0, 1 * ws.nx + 3);
/// assert!((d - (2.0 + 2f64.sqrt())).abs() < 1e-12);
/// ```
#[inline]
pub fn octile(ws: &Workspace, a: Node, b: Node) -> f64 {
    let (ax, ay) = ws.node_coords(a);
    let (bx, by) = ws.node_coords(b);
    let dx = ax.abs_diff(bx) as f64;
    let dy = ay.abs_diff(by) as f64;
    let (lo, hi) = if dx < dy { (dx, dy) } else { (dy, dx) };
    ws.resolution * (hi + (std::f64::consts::SQRT_2 - 1.0) * lo)
}

/// An open-list entry. The heap pops the smallest `f`; among equal `f` the largest `g` (the
/// entry nearest the goal, which expands fewer nodes); then the smallest node index, so the
/// search is deterministic.
#[derive(Debug, Clone, Copy)]
struct Open {
    f: f64,
    g: f64,
    node: u32,
}

impl PartialEq for Open {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Open {}
impl PartialOrd for Open {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Open {
    /// Reversed on `f` and `node` so that `BinaryHeap` (a max-heap) pops the best entry.
    fn cmp(&self, o: &Self) -> Ordering {
        o.f.total_cmp(&self.f)
            .then(self.g.total_cmp(&o.g))
            .then(o.node.cmp(&self.node))
    }
}

const NO_PARENT: u32 = u32::MAX;

/// Reusable search state: per node a cost, a parent and the generation that wrote them, so that
/// starting a search is O(1) and only the nodes it touches are ever written.
#[derive(Debug, Clone, Default)]
pub struct Search {
    g: Vec<f64>,
    parent: Vec<u32>,
    /// `2 · generation` when the node was reached in this search, `2 · generation + 1` once closed.
    stamp: Vec<u32>,
    generation: u32,
    heap: BinaryHeap<Open>,
}

impl Search {
    /// State for a workspace of `nodes` nodes (it grows on demand).
    pub fn new(nodes: usize) -> Search {
        let mut s = Search::default();
        s.reset(nodes);
        s
    }

    fn reset(&mut self, nodes: usize) {
        if self.g.len() != nodes || self.generation >= u32::MAX / 2 - 1 {
            self.g = vec![f64::INFINITY; nodes];
            self.parent = vec![NO_PARENT; nodes];
            self.stamp = vec![0; nodes];
            self.generation = 0;
        }
        self.generation += 1;
        self.heap.clear();
    }

    /// Whether the last search reached node `n`.
    #[inline]
    pub fn reached(&self, n: Node) -> bool {
        self.stamp
            .get(n)
            .is_some_and(|&s| s >> 1 == self.generation)
    }

    #[inline]
    fn closed(&self, n: Node) -> bool {
        self.stamp[n] == 2 * self.generation + 1
    }

    #[inline]
    fn cost(&self, n: Node) -> f64 {
        if self.reached(n) {
            self.g[n]
        } else {
            f64::INFINITY
        }
    }

    /// The path the last search found to `n`, with its cost, if it closed `n`. After a search
    /// that failed (it closed the start's whole connected region) this is the shortest path to
    /// any node of that region: with a consistent heuristic every closed node's cost is optimal.
    pub fn path_to(&self, n: Node) -> Option<(Vec<Node>, f64)> {
        if !self.reached(n) || !self.closed(n) {
            return None;
        }
        let mut path = vec![n];
        let mut k = n;
        while self.parent[k] != NO_PARENT {
            k = self.parent[k] as usize;
            path.push(k);
        }
        path.reverse();
        Some((path, self.g[n]))
    }

    /// A* from `from` to `to` over the free moves of `ws` (8-connected, or 4-connected for a
    /// workspace built with `moves = 4`). Returns the node path
    /// (both ends included) and its length in world units, or `None` when `to` lies in another
    /// connected region (or either end is not a free node).
    pub fn astar(&mut self, ws: &Workspace, from: Node, to: Node) -> Option<(Vec<Node>, f64)> {
        self.reset(ws.len());
        if from >= ws.len() || to >= ws.len() || !ws.free.data[from] || !ws.free.data[to] {
            return None;
        }
        let gen2 = 2 * self.generation;
        let (nx, res) = (ws.nx, ws.resolution);
        let (tx, ty) = ws.node_coords(to);
        let diag = res * std::f64::consts::SQRT_2;
        // The octile heuristic from grid coordinates (no division in the inner loop); on a
        // 4-connected workspace (`moves = 4`) the Manhattan distance, its exact empty-grid length.
        let diag_gain = if ws.moves() == 4 {
            1.0
        } else {
            std::f64::consts::SQRT_2 - 1.0
        };
        let h = |x: usize, y: usize| {
            let (dx, dy) = (x.abs_diff(tx) as f64, y.abs_diff(ty) as f64);
            let (lo, hi) = if dx < dy { (dx, dy) } else { (dy, dx) };
            res * (hi + diag_gain * lo)
        };
        self.g[from] = 0.0;
        self.parent[from] = NO_PARENT;
        self.stamp[from] = gen2;
        let (fx, fy) = ws.node_coords(from);
        self.heap.push(Open {
            f: h(fx, fy),
            g: 0.0,
            node: from as u32,
        });
        while let Some(Open { g, node, .. }) = self.heap.pop() {
            let n = node as usize;
            if self.closed(n) || g > self.g[n] {
                continue;
            }
            self.stamp[n] = gen2 + 1;
            if n == to {
                return self.path_to(to);
            }
            let (x, y) = (n % nx, n / nx);
            for (d, &(dx, dy)) in DIRS.iter().enumerate() {
                if !ws.edge_free(n, d) {
                    continue;
                }
                // A free move stays on the grid, so the coordinates are in range.
                let (mx, my) = ((x as i64 + dx) as usize, (y as i64 + dy) as usize);
                let m = my * nx + mx;
                let ng = g + if d % 2 == 1 { diag } else { res };
                if ng < self.cost(m) && !self.closed(m) {
                    self.g[m] = ng;
                    self.parent[m] = node;
                    self.stamp[m] = gen2;
                    self.heap.push(Open {
                        f: ng + h(mx, my),
                        g: ng,
                        node: m as u32,
                    });
                }
            }
        }
        None
    }
}

/// A* from node `from` to node `to` with fresh state; see [`Search::astar`].
pub fn astar(ws: &Workspace, from: Node, to: Node) -> Option<(Vec<Node>, f64)> {
    Search::new(ws.len()).astar(ws, from, to)
}

/// The length of the shortest path over the workspace's moves (8- or 4-connected) from every
/// node to `goal` (Dijkstra from the goal; moves are symmetric, so the reverse search gives the
/// forward lengths). Unreachable and blocked nodes hold `f32::INFINITY`. The online phase reads
/// it as the seek-mode fitness (eq. 12: the length of the path from a copy to the goal) in O(1)
/// per copy.
pub fn distance_field(ws: &Workspace, goal: Node) -> Grid<f32> {
    let mut dist = vec![f64::INFINITY; ws.len()];
    let mut out = Grid::new(ws.nx, ws.ny, f32::INFINITY);
    if goal >= ws.len() || !ws.free.data[goal] {
        return out;
    }
    let mut heap = BinaryHeap::new();
    dist[goal] = 0.0;
    heap.push(Open {
        f: 0.0,
        g: 0.0,
        node: goal as u32,
    });
    while let Some(Open { f: d, node, .. }) = heap.pop() {
        let n = node as usize;
        if d > dist[n] {
            continue;
        }
        for (m, w) in ws.neighbors(n) {
            let nd = d + w;
            if nd < dist[m] {
                dist[m] = nd;
                heap.push(Open {
                    f: nd,
                    g: 0.0,
                    node: m as u32,
                });
            }
        }
    }
    for (o, d) in out.data.iter_mut().zip(&dist) {
        *o = *d as f32;
    }
    out
}
