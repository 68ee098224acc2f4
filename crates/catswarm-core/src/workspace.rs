//! The prepared workspace (Algorithm 1, step 1; Section III.1.A): the obstacles the planner plans
//! around (each rect or polygon mapped to its smallest enclosing circle when `spherical`), the
//! planning grid over them, and the free-space queries every phase asks.

use crate::geometry::{Aabb, Point, Shape};
use crate::grid::Grid;
use crate::scenario::{Boundary, World};

/// The 8 grid directions, counter-clockwise from east. Odd indices are diagonals.
pub const DIRS: [(i64, i64); 8] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
];

/// The unit moves a robot may make, in [`DIRS`] order: all 8 directions, or the 4 axis ones for
/// the MAPF benchmark's rule (`moves = 4`).
pub fn unit_moves(moves: u8) -> impl Iterator<Item = crate::geometry::Point> {
    DIRS.iter()
        .enumerate()
        .filter(move |(d, _)| moves == 8 || d % 2 == 0)
        .map(|(_, &(dx, dy))| crate::geometry::Point::new(dx as f64, dy as f64))
}

/// A node of the planning grid, as a flat index `j * nx + i`.
pub type Node = usize;

/// Bucket index of shapes, so that queries cost what is near, not what exists.
#[derive(Debug, Clone)]
struct ShapeIndex {
    cell: f64,
    nx: usize,
    ny: usize,
    buckets: Vec<Vec<u32>>,
}

impl ShapeIndex {
    fn new(shapes: &[Shape], width: f64, height: f64) -> ShapeIndex {
        let cell = 2.0f64.max(width.max(height) / 256.0);
        let nx = (width / cell).ceil() as usize + 1;
        let ny = (height / cell).ceil() as usize + 1;
        let mut buckets = vec![Vec::new(); nx * ny];
        for (k, s) in shapes.iter().enumerate() {
            let b = s.aabb();
            let (x0, y0, x1, y1) = Self::range(cell, nx, ny, b);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    buckets[y * nx + x].push(k as u32);
                }
            }
        }
        ShapeIndex {
            cell,
            nx,
            ny,
            buckets,
        }
    }

    fn range(cell: f64, nx: usize, ny: usize, b: Aabb) -> (usize, usize, usize, usize) {
        let c = |v: f64, n: usize| ((v / cell).floor().max(0.0) as usize).min(n - 1);
        (
            c(b.min.x, nx),
            c(b.min.y, ny),
            c(b.max.x, nx),
            c(b.max.y, ny),
        )
    }

    /// Calls `f` once for each shape whose box may meet `b`.
    fn query(&self, b: Aabb, seen: &mut Vec<u32>, mut f: impl FnMut(usize) -> bool) -> bool {
        let (x0, y0, x1, y1) = Self::range(self.cell, self.nx, self.ny, b);
        seen.clear();
        for y in y0..=y1 {
            for x in x0..=x1 {
                for &k in &self.buckets[y * self.nx + x] {
                    if !seen.contains(&k) {
                        seen.push(k);
                        if f(k as usize) {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }
}

/// The prepared workspace and its planning grid. Node `(i, j)` sits at `(i, j) * resolution`
/// (on a MovingAI map: at cell `(column, row)`).
#[derive(Debug, Clone)]
pub struct Workspace {
    pub world: World,
    /// What the planner plans around: circles in the spherical workspace, else the shapes as written.
    pub planning: Vec<Shape>,
    pub nx: usize,
    pub ny: usize,
    pub resolution: f64,
    /// Free nodes (`true` = free).
    pub free: Grid<bool>,
    /// Per node, bit `d` set when the straight move in `DIRS[d]` stays free (and, with
    /// `moves == 4`, is one of the four axis moves).
    edges: Vec<u8>,
    index: ShapeIndex,
    /// The move rule the grid's edges follow: 8 (axis and diagonal moves) or 4 (axis moves only).
    moves: u8,
}

/// The edge bits of the four axis moves (even indices of [`DIRS`]).
const AXIS_EDGES: u8 = 0b0101_0101;

impl Workspace {
    /// Prepares the workspace of a validated world, with the paper's eight moves.
    pub fn new(world: &World) -> Workspace {
        Workspace::with_moves(world, 8)
    }

    /// Prepares the workspace for a scenario: its world and its move rule (`sim.moves`).
    pub fn for_scenario(sc: &crate::scenario::Scenario) -> Workspace {
        Workspace::with_moves(&sc.world, sc.sim.moves)
    }

    /// Prepares the workspace of a validated world for a move rule: `moves = 8` keeps every free
    /// straight move to the 8 neighbouring nodes; `moves = 4` (the MAPF benchmark's rule) keeps
    /// only the four axis moves, so that A*, the distance fields and every search over the grid's
    /// edges ([`Workspace::neighbors`], [`Workspace::edge_free`]) are 4-connected, and
    /// [`Workspace::max_step`] is one cell. Any other value counts as 8.
    ///
    /// # Example
    /// ```
    /// use catswarm_core::{Scenario, Workspace};
    /// let sc = Scenario::paper();
    /// let four = Workspace::with_moves(&sc.world, 4);
    /// let n = four.nearest_node(sc.robots[0].start);
    /// assert!(four.neighbors(n).all(|(_, len)| len == four.resolution));
    /// assert_eq!(four.max_step(), four.resolution);
    /// ```
    pub fn with_moves(world: &World, moves: u8) -> Workspace {
        let moves = if moves == 4 { 4 } else { 8 };
        let planning: Vec<Shape> = world
            .obstacles
            .iter()
            .map(|s| match (world.spherical && world.map.is_none(), s) {
                (true, Shape::Rect { .. } | Shape::Polygon(_)) => {
                    let (center, radius) = s.enclosing_circle();
                    Shape::Circle { center, radius }
                }
                _ => s.clone(),
            })
            .collect();
        let res = world.resolution;
        let (nx, ny) = match world.boundary {
            Boundary::Map => (world.width as usize, world.height as usize),
            _ => (
                (world.width / res + 1e-9).floor() as usize + 1,
                (world.height / res + 1e-9).floor() as usize + 1,
            ),
        };
        let index = ShapeIndex::new(&planning, world.width, world.height);
        let mut ws = Workspace {
            world: world.clone(),
            planning,
            nx,
            ny,
            resolution: res,
            free: Grid::new(nx, ny, false),
            edges: vec![0; nx * ny],
            index,
            moves,
        };
        let mut seen = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                let p = ws.node_point(i + j * nx);
                let f = ws.point_free_with(p, &mut seen);
                ws.free.set(i, j, f);
            }
        }
        for n in 0..nx * ny {
            if !ws.free.data[n] {
                continue;
            }
            let mut mask = 0u8;
            let (i, j) = (n % nx, n / nx);
            for (d, &(dx, dy)) in DIRS.iter().enumerate() {
                let (a, b) = (i as i64 + dx, j as i64 + dy);
                if !ws.free.contains(a, b) || !*ws.free.get(a as usize, b as usize) {
                    continue;
                }
                // Edges are symmetric: reuse the answer of the reverse edge when known.
                let m = b as usize * nx + a as usize;
                let ok = if m < n {
                    ws.edges[m] & (1 << ((d + 4) % 8)) != 0
                } else {
                    ws.segment_free_with(ws.node_point(n), ws.node_point(m), &mut seen)
                };
                if ok {
                    mask |= 1 << d;
                }
            }
            ws.edges[n] = mask;
        }
        if moves == 4 {
            for e in &mut ws.edges {
                *e &= AXIS_EDGES;
            }
        }
        ws
    }

    /// The move rule of the grid's edges: 8 or 4.
    #[inline]
    pub fn moves(&self) -> u8 {
        self.moves
    }

    /// The longest single move of the move rule: `√2 · resolution` (8 moves) or `resolution`
    /// (4 moves).
    #[inline]
    pub fn max_step(&self) -> f64 {
        if self.moves == 4 {
            self.resolution
        } else {
            self.resolution * std::f64::consts::SQRT_2
        }
    }

    /// Number of planning-grid nodes.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// Whether the grid has no node (never, for a validated world).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// World position of a node.
    #[inline]
    pub fn node_point(&self, n: Node) -> Point {
        Point::new((n % self.nx) as f64, (n / self.nx) as f64) * self.resolution
    }

    /// Grid coordinates of a node.
    #[inline]
    pub fn node_coords(&self, n: Node) -> (usize, usize) {
        (n % self.nx, n / self.nx)
    }

    /// The node nearest to `p` (clamped to the grid).
    pub fn nearest_node(&self, p: Point) -> Node {
        let i = ((p.x / self.resolution).round().max(0.0) as usize).min(self.nx - 1);
        let j = ((p.y / self.resolution).round().max(0.0) as usize).min(self.ny - 1);
        j * self.nx + i
    }

    /// Whether the move from `n` in direction `d` (an index into [`DIRS`]) stays free.
    #[inline]
    pub fn edge_free(&self, n: Node, d: usize) -> bool {
        self.edges[n] & (1 << d) != 0
    }

    /// The free neighbours of `n` with the move's length in world units.
    #[inline]
    pub fn neighbors(&self, n: Node) -> impl Iterator<Item = (Node, f64)> + '_ {
        let mask = self.edges[n];
        let nx = self.nx as i64;
        let res = self.resolution;
        (0..8).filter(move |d| mask & (1 << d) != 0).map(move |d| {
            let (dx, dy) = DIRS[d];
            let m = (n as i64 + dx + dy * nx) as usize;
            (
                m,
                if d % 2 == 1 {
                    res * std::f64::consts::SQRT_2
                } else {
                    res
                },
            )
        })
    }

    /// [`Self::neighbors`]' nodes, each with its [`Self::node_point`] (the same point) made from
    /// `n`'s coordinates and the move instead of a division and a remainder per neighbour: the
    /// deadlock handling's refuge search asks it of every node it visits. (An edge bit is set
    /// only for a neighbour inside the grid, so its coordinates are `n`'s plus the move's.)
    #[inline]
    pub fn neighbor_points(&self, n: Node) -> impl Iterator<Item = (Node, Point)> + '_ {
        let mask = self.edges[n];
        let nx = self.nx as i64;
        let (x, y) = ((n % self.nx) as i64, (n / self.nx) as i64);
        let res = self.resolution;
        (0..8).filter(move |d| mask & (1 << d) != 0).map(move |d| {
            let (dx, dy) = DIRS[d];
            let m = (n as i64 + dx + dy * nx) as usize;
            (m, Point::new((x + dx) as f64, (y + dy) as f64) * res)
        })
    }

    /// Whether `p` is free: inside the boundary, outside every planning obstacle and blocked cell.
    pub fn point_free(&self, p: Point) -> bool {
        self.point_free_with(p, &mut Vec::new())
    }

    fn point_free_with(&self, p: Point, seen: &mut Vec<u32>) -> bool {
        if !self.world.inside(p) {
            return false;
        }
        let b = Aabb { min: p, max: p };
        if self
            .index
            .query(b, seen, |k| self.planning[k].distance(p) <= 1e-9)
        {
            return false;
        }
        if self.world.map.is_some() && self.world.segment_touches_blocked_cell(p, p) {
            return false;
        }
        // Shapes as written always lie inside their planning circles; check them when they differ.
        !(self.world.spherical && self.world.obstacles.iter().any(|s| s.distance(p) <= 1e-9))
    }

    /// Whether the straight move `a`–`b` is free: both ends inside the (convex) boundary, no
    /// planning obstacle entered, no blocked cell touched.
    #[inline]
    pub fn segment_free(&self, a: Point, b: Point) -> bool {
        // Nothing inside a convex boundary: both ends inside is the whole answer. Inlined: an
        // open world's step asks it of every move it tests, millions a run.
        if self.planning.is_empty() && self.world.obstacles.is_empty() && self.world.map.is_none() {
            return self.world.inside(a) && self.world.inside(b);
        }
        self.segment_free_among(a, b)
    }

    /// [`Self::segment_free`] with something inside the boundary.
    fn segment_free_among(&self, a: Point, b: Point) -> bool {
        // Between two neighbouring grid nodes (every move of a robot on a map, most moves
        // elsewhere) the answer was computed once, exactly, when the workspace was prepared.
        if let (Some(n), Some(m)) = (self.node_at(a), self.node_at(b)) {
            if n == m {
                return self.free.data[n];
            }
            let (i, j) = self.node_coords(n);
            let (k, l) = self.node_coords(m);
            let (dx, dy) = (k as i64 - i as i64, l as i64 - j as i64);
            if let Some(d) = DIRS.iter().position(|&v| v == (dx, dy)) {
                return self.free.data[n] && self.edge_free(n, d);
            }
        }
        self.segment_free_with(a, b, &mut Vec::new())
    }

    /// The node standing exactly at `p`, if one does.
    #[inline]
    pub fn node_at(&self, p: Point) -> Option<Node> {
        let n = self.nearest_node(p);
        (self.node_point(n) == p).then_some(n)
    }

    fn segment_free_with(&self, a: Point, b: Point, seen: &mut Vec<u32>) -> bool {
        if !self.world.inside(a) || !self.world.inside(b) {
            return false;
        }
        let bb = Aabb {
            min: a.min(b),
            max: a.max(b),
        };
        if self
            .index
            .query(bb, seen, |k| self.planning[k].segment_enters(a, b))
        {
            return false;
        }
        !self.world.segment_hits_static(a, b)
    }

    /// Calls `f(distance, closest point)` for each obstacle within `range` of `p`, as eq. 2–4
    /// sum them: each planning shape is one obstacle; the boundary is one; on a map the blocked
    /// cells together are one (eq. 3 over cells: the nearest blocked cell's square).
    pub fn for_each_obstacle_near(&self, p: Point, range: f64, mut f: impl FnMut(f64, Point)) {
        let b = Aabb { min: p, max: p }.expand(range);
        let mut seen = Vec::new();
        self.index.query(b, &mut seen, |k| {
            let s = &self.planning[k];
            let d = s.distance(p);
            if d <= range {
                f(d, s.closest_point(p));
            }
            false
        });
        match self.world.boundary {
            Boundary::Circle => {
                let (c, r) = self.world.circle();
                let v = p - c;
                let n = v.length();
                let d = r - n;
                if d <= range && n > 0.0 {
                    f(d.max(0.0), c + v * (r / n));
                }
            }
            Boundary::Rect => {
                let (w, h) = (self.world.width, self.world.height);
                let cands = [
                    (p.x, Point::new(0.0, p.y)),
                    (w - p.x, Point::new(w, p.y)),
                    (p.y, Point::new(p.x, 0.0)),
                    (h - p.y, Point::new(p.x, h)),
                ];
                let (d, c) = cands
                    .into_iter()
                    .min_by(|a, b| a.0.total_cmp(&b.0))
                    .expect("four sides");
                if d <= range {
                    f(d.max(0.0), c);
                }
            }
            Boundary::Map => {}
        }
        if let Some(map) = &self.world.map {
            let r = range.ceil() as i64 + 1;
            let (px, py) = (p.x.round() as i64, p.y.round() as i64);
            let mut best: Option<(f64, Point)> = None;
            for cx in px - r..=px + r {
                for cy in py - r..=py + r {
                    if map.is_blocked(cx, cy) {
                        let c = Point::new(cx as f64, cy as f64);
                        let q = p.clamp(c - Point::splat(0.5), c + Point::splat(0.5));
                        let d = p.distance(q);
                        if d <= range && best.is_none_or(|(bd, _)| d < bd) {
                            best = Some((d, q));
                        }
                    }
                }
            }
            if let Some((d, q)) = best {
                f(d, q);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Workspace;

    /// The refuge search's neighbours with their points are `neighbors` with `node_point`:
    /// the same nodes in the same order, bit-identical points, over every node of the paper's
    /// workspace (obstacles and the circular boundary clip the edges).
    #[test]
    fn neighbor_points_are_neighbors_with_node_point() {
        let sc = crate::Scenario::paper();
        let ws = Workspace::new(&sc.world);
        let mut edges = 0;
        for n in 0..ws.free.data.len() {
            let plain: Vec<_> = ws
                .neighbors(n)
                .map(|(m, _)| (m, ws.node_point(m)))
                .collect();
            let fast: Vec<_> = ws.neighbor_points(n).collect();
            assert_eq!(fast.len(), plain.len());
            for ((m, p), (k, q)) in fast.iter().zip(&plain) {
                assert_eq!(m, k);
                assert_eq!(
                    (p.x.to_bits(), p.y.to_bits()),
                    (q.x.to_bits(), q.y.to_bits())
                );
            }
            edges += fast.len();
        }
        assert!(edges > 0);
    }
}
