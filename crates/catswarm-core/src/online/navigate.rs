//! Distance-to-goal fields. Eq. 12 asks, for every seek-mode copy, the length of its shortest path
//! to the goal; the paper plans one path per copy. We search once per robot, backwards from the
//! goal, and keep the search: a reverse resumable A* (Silver 2005) whose heuristic points at the
//! robot, so it settles the band around the robot's way first and answers each copy in O(1) once
//! its node is settled; a query off the band resumes the search until that node is settled. The
//! values are exact shortest free-path lengths on the planning grid (the heuristic is consistent).
//! The same field replans a robot's path after a seek move (Step 6.6).

use std::cell::RefCell;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::geometry::Point;
use crate::workspace::{Node, Workspace};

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
    // A node two cells from the nearest one is at least 1.5 cells away: beyond one move.
    for j in cj.saturating_sub(1)..=(cj + 1).min(ws.ny - 1) {
        for i in ci.saturating_sub(1)..=(ci + 1).min(ws.nx - 1) {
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

/// The resumable search: tentative lengths, settled nodes, the open list keyed by `g + h`
/// (an `f32` and a node packed in a `u64`, so the heap compares plain integers).
#[derive(Debug, Clone)]
struct Search {
    nodes: Tiles,
    open: BinaryHeap<Reverse<u64>>,
    /// Heuristic target in grid coordinates, `None` for a plain Dijkstra.
    toward: Option<(f64, f64)>,
}

impl Search {
    #[inline]
    fn h(&self, ws: &Workspace, n: Node) -> f32 {
        let Some((tx, ty)) = self.toward else {
            return 0.0;
        };
        let (i, j) = ws.node_coords(n);
        let (dx, dy) = ((i as f64 - tx).abs(), (j as f64 - ty).abs());
        let (lo, hi) = if dx < dy { (dx, dy) } else { (dy, dx) };
        // Octile distance, shrunk a hair so f32 rounding cannot make it inconsistent.
        (((hi - lo) + lo * std::f64::consts::SQRT_2) * ws.resolution * (1.0 - 1e-5)) as f32
    }

    #[inline]
    fn push(&mut self, ws: &Workspace, n: Node, g: f32) {
        let f = g + self.h(ws, n);
        self.open
            .push(Reverse(((f.to_bits() as u64) << 32) | n as u64));
    }

    /// Settles nodes until `n` is settled (or nothing is left); returns its length.
    fn settle(&mut self, ws: &Workspace, n: Node) -> f32 {
        while !self.nodes.settled(n) {
            let Some(Reverse(key)) = self.open.pop() else {
                break;
            };
            let m = (key & 0xffff_ffff) as usize;
            if self.nodes.settled(m) {
                continue;
            }
            let gm = self.nodes.settle(m);
            for (k, c) in ws.neighbors(m) {
                let gk = gm + c as f32;
                if self.nodes.improve(k, gk) {
                    self.push(ws, k, gk);
                }
            }
        }
        if self.nodes.settled(n) {
            self.nodes.g(n)
        } else {
            f32::INFINITY
        }
    }
}

/// Side of a square tile of [`Tiles`], in nodes.
const TILE: usize = 16;

/// A search's tentative lengths and settled marks over the planning grid, stored in 16 × 16-node
/// tiles made on first write. A goal field's search settles a band around the robot's way, on a
/// large workspace a small part of it: flat arrays cost every robot the whole grid (the ring of
/// 1,000 robots: 160,000 nodes, 800 KB a robot, most of the run's memory).
#[derive(Debug, Clone)]
struct Tiles {
    nx: usize,
    /// Tiles per row of tiles.
    across: usize,
    tiles: Vec<Option<Box<Tile>>>,
}

#[derive(Debug, Clone)]
struct Tile {
    g: [f32; TILE * TILE],
    settled: [bool; TILE * TILE],
}

impl Tiles {
    fn new(nx: usize, ny: usize) -> Tiles {
        let across = nx.div_ceil(TILE);
        Tiles {
            nx,
            across,
            tiles: vec![None; across * ny.div_ceil(TILE)],
        }
    }

    /// The tile of node `n` and its place in the tile.
    #[inline]
    fn at(&self, n: Node) -> (usize, usize) {
        let (i, j) = (n % self.nx, n / self.nx);
        (
            (j / TILE) * self.across + i / TILE,
            (j % TILE) * TILE + i % TILE,
        )
    }

    #[inline]
    fn g(&self, n: Node) -> f32 {
        let (t, k) = self.at(n);
        self.tiles[t].as_ref().map_or(f32::INFINITY, |x| x.g[k])
    }

    #[inline]
    fn settled(&self, n: Node) -> bool {
        let (t, k) = self.at(n);
        self.tiles[t].as_ref().is_some_and(|x| x.settled[k])
    }

    /// Marks `n` settled; returns its length.
    #[inline]
    fn settle(&mut self, n: Node) -> f32 {
        let (t, k) = self.at(n);
        let tile = self.tiles[t].get_or_insert_with(Tile::empty);
        tile.settled[k] = true;
        tile.g[k]
    }

    /// Lowers `n`'s tentative length to `g` unless it is settled or already as short; whether it
    /// did.
    #[inline]
    fn improve(&mut self, n: Node, g: f32) -> bool {
        let (t, k) = self.at(n);
        match &mut self.tiles[t] {
            Some(x) if x.settled[k] || g >= x.g[k] => false,
            Some(x) => {
                x.g[k] = g;
                true
            }
            slot @ None => {
                slot.get_or_insert_with(Tile::empty).g[k] = g;
                true
            }
        }
    }

    fn count_settled(&self) -> usize {
        self.tiles
            .iter()
            .flatten()
            .map(|x| x.settled.iter().filter(|&&s| s).count())
            .sum()
    }
}

impl Tile {
    fn empty() -> Box<Tile> {
        Box::new(Tile {
            g: [f32::INFINITY; TILE * TILE],
            settled: [false; TILE * TILE],
        })
    }
}

/// Shortest free-path length from the grid's nodes to one goal point, computed as asked.
#[derive(Debug, Clone)]
pub struct GoalField {
    pub goal: Point,
    lengths: Lengths,
}

/// How a field knows its lengths.
#[derive(Debug, Clone)]
enum Lengths {
    /// The resumable search, and the cached next steps of the shortest paths found so far.
    Search {
        search: RefCell<Search>,
        next: RefCell<std::collections::HashMap<u32, Option<Step>, NodeHash>>,
    },
    /// An open world (see [`open_world`]): every point sees the goal along a free straight
    /// line, so the shortest free path is that line and its length the Euclidean distance. No
    /// search, no memory per node, and routes that leave the grid. Beyond the paper, which plans
    /// a path per copy; a robot on the grid's nodes (the search's routes) cannot approach a goal
    /// between two parked neighbours 1.2 apart (the ring) when no node lies in the narrow strip
    /// that leads in, which left the last robots of the ring of 4,000 outside for good.
    Straight,
}

/// Whether the workspace is open: no obstacle and no map, a convex boundary (a circle or a
/// rectangle) around nothing. Every continuous world of the ring and disc benchmarks is.
pub(crate) fn open_world(ws: &Workspace) -> bool {
    ws.world.map.is_none() && ws.world.obstacles.is_empty() && ws.planning.is_empty()
}

/// Node ids are small distinct integers: one multiply hashes them well enough, far cheaper than
/// SipHash on this hot path (no untrusted keys here).
#[derive(Debug, Clone, Default)]
pub(crate) struct NodeHasher(u64);

impl std::hash::Hasher for NodeHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0.rotate_left(8) ^ b as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        }
    }
    fn write_u32(&mut self, n: u32) {
        self.0 = (n as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    }
    fn write_usize(&mut self, n: usize) {
        self.0 = (n as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    }
}

pub(crate) type NodeHash = std::hash::BuildHasherDefault<NodeHasher>;

/// The next step of a shortest path.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Step {
    Goal,
    Node(Node),
}

impl GoalField {
    /// A field searched from the goal outwards evenly (a lazy Dijkstra). `None` when no node
    /// reaches the goal in one free move.
    pub fn new(ws: &Workspace, goal: Point) -> Option<GoalField> {
        Self::build(ws, goal, None)
    }

    /// A field whose search heads for `from` first (where the robot is): cheap for the queries a
    /// robot near its way makes.
    pub fn toward(ws: &Workspace, goal: Point, from: Point) -> Option<GoalField> {
        Self::build(
            ws,
            goal,
            Some((from.x / ws.resolution, from.y / ws.resolution)),
        )
    }

    fn build(ws: &Workspace, goal: Point, toward: Option<(f64, f64)>) -> Option<GoalField> {
        let seeds = attach(ws, goal);
        if seeds.is_empty() {
            return None;
        }
        if open_world(ws) {
            return Some(GoalField {
                goal,
                lengths: Lengths::Straight,
            });
        }
        let mut s = Search {
            nodes: Tiles::new(ws.nx, ws.ny),
            open: BinaryHeap::new(),
            toward,
        };
        for (n, d) in seeds {
            if s.nodes.improve(n, d as f32) {
                s.push(ws, n, d as f32);
            }
        }
        Some(GoalField {
            goal,
            lengths: Lengths::Search {
                search: RefCell::new(s),
                next: RefCell::new(std::collections::HashMap::default()),
            },
        })
    }

    /// How many nodes the search has settled so far (its cost; 0 in an open world).
    pub fn settled(&self) -> usize {
        match &self.lengths {
            Lengths::Search { search, .. } => search.borrow().nodes.count_settled(),
            Lengths::Straight => 0,
        }
    }

    /// Shortest free-path length from node `n` to the goal; `INFINITY` if unreachable.
    pub fn dist(&self, ws: &Workspace, n: Node) -> f64 {
        match &self.lengths {
            Lengths::Search { search, .. } => search.borrow_mut().settle(ws, n) as f64,
            Lengths::Straight if ws.free.data[n] => ws.node_point(n).distance(self.goal),
            Lengths::Straight => f64::INFINITY,
        }
    }

    /// Shortest free-path length from `p` to the goal (eq. 12's path length), through the nodes
    /// one move from `p`; `INFINITY` when none reaches it.
    pub fn value_at(&self, ws: &Workspace, p: Point) -> f64 {
        if let Lengths::Straight = self.lengths {
            return if ws.world.inside(p) {
                p.distance(self.goal)
            } else {
                f64::INFINITY
            };
        }
        if let Some(n) = ws.node_at(p) {
            // On a node (every position of a robot on a map) its own length is the answer.
            if ws.free.data[n] {
                return self.dist(ws, n);
            }
        }
        if p.distance(self.goal) <= hop(ws) && ws.segment_free(p, self.goal) {
            return p.distance(self.goal);
        }
        attach(ws, p)
            .into_iter()
            .map(|(n, d)| d + self.dist(ws, n))
            .fold(f64::INFINITY, f64::min)
    }

    /// The shortest path from `p` to the goal, moves of at most √2·resolution (Step 6.6's
    /// replanning). Starts with `p`, ends exactly at the goal; `None` if unreachable.
    pub fn route(&self, ws: &Workspace, p: Point) -> Option<Vec<Point>> {
        self.route_within(ws, p, usize::MAX).map(|(r, _)| r)
    }

    /// The first `max_points` points of [`Self::route`], and the length of the rest of the way
    /// (0 when these points reach the goal): a robot replanned after every seek move only needs
    /// the way ahead, and the rest is extended as it goes.
    pub fn route_within(
        &self,
        ws: &Workspace,
        p: Point,
        max_points: usize,
    ) -> Option<(Vec<Point>, f64)> {
        if let Lengths::Straight = self.lengths {
            return ws
                .world
                .inside(p)
                .then(|| straight(p, self.goal, hop(ws), max_points));
        }
        let mut out = vec![p];
        if ws.node_at(p).is_none()
            && p.distance(self.goal) <= hop(ws)
            && ws.segment_free(p, self.goal)
        {
            out.push(self.goal);
            return Some((out, 0.0));
        }
        let (mut n, _) = attach(ws, p)
            .into_iter()
            .map(|(n, d)| (n, d + self.dist(ws, n)))
            .filter(|x| x.1.is_finite())
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))?;
        loop {
            if out.len() >= max_points.max(2) {
                let rest = self.dist(ws, n) + ws.node_point(n).distance(out[out.len() - 1]);
                return Some((out, rest));
            }
            // A start on a node attaches to itself at distance 0: do not list it twice.
            if out[out.len() - 1] != ws.node_point(n) {
                out.push(ws.node_point(n));
            }
            match self.successor(ws, n)? {
                Step::Goal => {
                    if ws.node_point(n).distance(self.goal) > 1e-12 {
                        out.push(self.goal);
                    }
                    return Some((out, 0.0));
                }
                Step::Node(m) => n = m,
            }
        }
    }

    /// [`Self::route_within`] written into `out` (its buffer reused: a robot replans after
    /// every seek move), returning the rest's length; `out` is left as it was when there is no
    /// route.
    pub(crate) fn route_within_into(
        &self,
        ws: &Workspace,
        p: Point,
        max_points: usize,
        out: &mut Vec<Point>,
    ) -> Option<f64> {
        if let Lengths::Straight = self.lengths {
            if !ws.world.inside(p) {
                return None;
            }
            return Some(straight_into(p, self.goal, hop(ws), max_points, out));
        }
        let (route, rest) = self.route_within(ws, p, max_points)?;
        *out = route;
        Some(rest)
    }

    /// Where the shortest path from node `n` goes next: the goal itself, or a neighbour. Cached,
    /// so replanning along a known way costs one lookup a node.
    fn successor(&self, ws: &Workspace, n: Node) -> Option<Step> {
        let Lengths::Search { next, .. } = &self.lengths else {
            return self.next_step(ws, n);
        };
        if let Some(&c) = next.borrow().get(&(n as u32)) {
            return c;
        }
        let step = self.next_step(ws, n);
        next.borrow_mut().insert(n as u32, step);
        step
    }

    /// [`Self::successor`], uncached.
    fn next_step(&self, ws: &Workspace, n: Node) -> Option<Step> {
        let here = self.dist(ws, n);
        let q = ws.node_point(n);
        if !here.is_finite() {
            None
        } else if q.distance(self.goal) <= hop(ws)
            && (q.distance(self.goal) - here).abs() < 1e-4
            && ws.segment_free(q, self.goal)
        {
            Some(Step::Goal)
        } else {
            ws.neighbors(n)
                .map(|(m, c)| (m, c + self.dist(ws, m)))
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
                .filter(|&(m, _)| self.dist(ws, m) < here)
                .map(|(m, _)| Step::Node(m))
        }
    }
}

/// The straight way from `p` to `goal` in equal moves of at most `hop`: its first `max_points`
/// points (from `p`) and the length of the rest.
fn straight(p: Point, goal: Point, hop: f64, max_points: usize) -> (Vec<Point>, f64) {
    let mut out = Vec::new();
    let rest = straight_into(p, goal, hop, max_points, &mut out);
    (out, rest)
}

/// [`straight`] into `out` (cleared first), returning the rest's length.
fn straight_into(p: Point, goal: Point, hop: f64, max_points: usize, out: &mut Vec<Point>) -> f64 {
    let d = p.distance(goal);
    // `hop` carries a hair of slack over the speed limit: stay under it.
    let moves = (d / (hop - 2e-9)).ceil().max(0.0) as usize;
    let take = moves.min(max_points.max(2) - 1);
    // `p`, then `p + (goal - p) * (k / moves)` for k = 1.., the goal itself last when the way
    // ends within the points. Written into the slice, not pushed one by one: a robot replans
    // after every seek move, and the 47 divisions then run back to back.
    let inner = if take == moves {
        take.saturating_sub(1)
    } else {
        take
    };
    out.clear();
    out.resize(take + 1, goal);
    out[0] = p;
    let (dir, m) = (goal - p, moves as f64);
    for (k, q) in (1i32..).zip(&mut out[1..=inner]) {
        // `k` is below `max_points`: an `i32`'s conversion is exact, and vectorises.
        *q = p + dir * (f64::from(k) / m);
    }
    if take == moves {
        0.0
    } else {
        out[take].distance(goal)
    }
}
/// Every robot's distance-to-goal field, each made on first use (`Some(None)`: made, and the goal
/// cannot be reached from where the robot stood).
#[derive(Debug, Clone, Default)]
pub(crate) struct GoalFields(Vec<Option<Option<GoalField>>>);

impl GoalFields {
    /// No field made yet, for `n` robots.
    pub(crate) fn new(n: usize) -> GoalFields {
        GoalFields(vec![None; n])
    }

    /// Robot `i`'s field, made on first use with its search aimed at `from`.
    pub(crate) fn field(
        &mut self,
        ws: &Workspace,
        i: usize,
        goal: Point,
        from: Point,
    ) -> Option<&GoalField> {
        self.0[i]
            .get_or_insert_with(|| GoalField::toward(ws, goal, from))
            .as_ref()
    }

    /// Robot `i`'s field if it has been made and reaches the goal.
    pub(crate) fn made(&self, i: usize) -> Option<&GoalField> {
        self.0[i].as_ref().and_then(|f| f.as_ref())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_straight_way_moves_under_the_speed_limit_and_ends_on_the_goal() {
        let hop = std::f64::consts::SQRT_2 + 1e-9;
        let (p, g) = (Point::new(0.3, 0.1), Point::new(7.7, -4.2));
        let (all, rest) = straight(p, g, hop, usize::MAX);
        assert_eq!((all[0], *all.last().unwrap(), rest), (p, g, 0.0));
        assert!(all.windows(2).all(|w| w[0].distance(w[1]) <= hop - 1e-9));
        let (first, rest) = straight(p, g, hop, 3);
        assert_eq!(first.len(), 3);
        assert!((rest + first[0].distance(first[2]) - p.distance(g)).abs() < 1e-9);
        assert_eq!(straight(g, g, hop, 48), (vec![g], 0.0));
    }
}
