//! Random small worlds for the safety properties: a rect or circle workspace with random circles
//! and rects, or a random MovingAI grid map; a few robots, a few blocks; both separations, both
//! move rules, every method. What the scenario file would refuse (a start inside an obstacle, two
//! starts too close, a block on a robot) is left out while the world is written, so nearly every
//! drawn world is a valid scenario; the loader still has the last word.

use proptest::prelude::*;

use catswarm_core::scenario::{Format, Scenario, Source};
use catswarm_core::Point;

/// The map file a map world's scenario names.
pub const MAP_FILE: &str = "w.map";

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    Rect,
    Circle,
    Map,
}

/// A static obstacle of a continuous world: a circle (centre, radius) or a rect (min, size).
#[derive(Debug, Clone)]
pub enum Obstacle {
    Circle((u8, u8), f64),
    Rect((u8, u8), (u8, u8)),
}

/// A block: cell, size (in halves), velocity (each component -1, 0 or 1, times `speed`).
#[derive(Debug, Clone)]
pub struct BlockSpec {
    pub at: (u8, u8),
    pub size: (u8, u8),
    pub dir: (i8, i8),
    pub speed: f64,
}

#[derive(Debug, Clone)]
pub struct World {
    pub kind: Kind,
    pub size: u8,
    pub obstacles: Vec<Obstacle>,
    /// Map worlds: one flag per cell, row-major, `true` blocked.
    pub blocked: Vec<bool>,
    /// Start and goal, as indices into the free positions (taken modulo their count).
    pub robots: Vec<(u16, u16)>,
    pub blocks: Vec<BlockSpec>,
    pub separation: f64,
    pub moves: u8,
    pub method: &'static str,
    pub spherical: bool,
    pub seed: u64,
    pub max_steps: u32,
}

pub fn world() -> impl Strategy<Value = World> {
    let kind = prop_oneof![Just(Kind::Rect), Just(Kind::Circle), Just(Kind::Map)];
    let obstacle = prop_oneof![
        ((1u8..10, 1u8..10), 0.4f64..1.6).prop_map(|(c, r)| Obstacle::Circle(c, r)),
        ((1u8..10, 1u8..10), (1u8..4, 1u8..4)).prop_map(|(m, s)| Obstacle::Rect(m, s)),
    ];
    let block = (
        (0u8..12, 0u8..12),
        (1u8..4, 1u8..4),
        (-1i8..=1, -1i8..=1),
        prop_oneof![Just(0.5), Just(1.0)],
    )
        .prop_map(|(at, size, dir, speed)| BlockSpec {
            at,
            size,
            dir,
            speed,
        });
    (
        (kind, 5u8..=10),
        prop::collection::vec(obstacle, 0..=3),
        prop::collection::vec(prop::bool::weighted(0.18), 100),
        prop::collection::vec((any::<u16>(), any::<u16>()), 1..=5),
        prop::collection::vec(block, 0..=3),
        (
            prop_oneof![Just(0.7), Just(1.0)],
            prop_oneof![Just(8u8), Just(4u8)],
        ),
        (
            prop_oneof![Just("catswarm"), Just("reactive"), Just("paper")],
            any::<bool>(),
            any::<u32>().prop_map(u64::from),
            40u32..=100,
        ),
    )
        .prop_map(
            |((kind, size), obstacles, blocked, robots, blocks, (separation, moves), rest)| {
                let (method, spherical, seed, max_steps) = rest;
                let n = size as usize * size as usize;
                World {
                    kind,
                    size,
                    obstacles: if kind == Kind::Map { vec![] } else { obstacles },
                    blocked: if kind == Kind::Map {
                        blocked[..n].to_vec()
                    } else {
                        vec![]
                    },
                    robots,
                    blocks,
                    separation,
                    moves,
                    method,
                    spherical,
                    seed,
                    max_steps,
                }
            },
        )
}

/// Distance from `p` to the box `[lo, hi]`, 0 inside.
fn box_gap(p: Point, lo: Point, hi: Point) -> f64 {
    (lo - p).max(p - hi).max(Point::ZERO).length()
}

impl World {
    fn w(&self) -> f64 {
        self.size as f64
    }

    fn cell_blocked(&self, x: i64, y: i64) -> bool {
        let n = self.size as i64;
        !(0..n).contains(&x) || !(0..n).contains(&y) || self.blocked[(y * n + x) as usize]
    }

    /// The shapes as the planner sees them: with `spherical`, each rect's enclosing circle.
    fn clearance(&self, p: Point) -> f64 {
        self.obstacles
            .iter()
            .map(|o| match *o {
                Obstacle::Circle((x, y), r) => p.distance(Point::new(x as f64, y as f64)) - r,
                Obstacle::Rect((x, y), (w, h)) => {
                    let (lo, hi) = (
                        Point::new(x as f64, y as f64),
                        Point::new((x + w) as f64, (y + h) as f64),
                    );
                    let exact = box_gap(p, lo, hi);
                    if self.spherical {
                        exact.min(p.distance((lo + hi) * 0.5) - (hi - lo).length() / 2.0)
                    } else {
                        exact
                    }
                }
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Where robots may stand: the free cells of a map, the whole-unit points of a continuous
    /// world that are well inside it and clear of its obstacles. With a map, each point's
    /// 4-connected component, so that a goal can be drawn that its start can reach.
    fn free_points(&self) -> Vec<(Point, usize)> {
        let n = self.size as i64;
        let mut out = Vec::new();
        if self.kind == Kind::Map {
            let mut comp = vec![usize::MAX; (n * n) as usize];
            for s in 0..n * n {
                if self.blocked[s as usize] || comp[s as usize] != usize::MAX {
                    continue;
                }
                let mut stack = vec![s];
                comp[s as usize] = s as usize;
                while let Some(v) = stack.pop() {
                    let (x, y) = (v % n, v / n);
                    for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                        let (a, b) = (x + dx, y + dy);
                        if !self.cell_blocked(a, b) && comp[(b * n + a) as usize] == usize::MAX {
                            comp[(b * n + a) as usize] = s as usize;
                            stack.push(b * n + a);
                        }
                    }
                }
            }
            for v in 0..n * n {
                if !self.blocked[v as usize] {
                    out.push((Point::new((v % n) as f64, (v / n) as f64), comp[v as usize]));
                }
            }
            return out;
        }
        let c = Point::splat(self.w() / 2.0);
        for y in 1..n {
            for x in 1..n {
                let p = Point::new(x as f64, y as f64);
                let inside = self.kind == Kind::Rect || p.distance(c) <= self.w() / 2.0 - 0.6;
                if inside && self.clearance(p) > 0.35 {
                    out.push((p, 0));
                }
            }
        }
        out
    }

    /// The robots' starts and goals: drawn from the free points, dropping a robot whose start or
    /// goal is closer than the separation to another's.
    pub fn robot_points(&self) -> Vec<(Point, Point)> {
        let free = self.free_points();
        let mut out: Vec<(Point, Point)> = Vec::new();
        if free.is_empty() {
            return out;
        }
        for &(s, g) in &self.robots {
            let (start, comp) = free[s as usize % free.len()];
            let same: Vec<Point> = free.iter().filter(|f| f.1 == comp).map(|f| f.0).collect();
            let goal = same[g as usize % same.len()];
            let apart = out.iter().all(|&(s2, g2)| {
                start.distance(s2) >= self.separation && goal.distance(g2) >= self.separation
            });
            if apart {
                out.push((start, goal));
            }
        }
        out
    }

    /// Blocks that start inside the workspace, clear of obstacles, of each other and of the
    /// robots' starts by the clearance (0.5) and a little.
    fn block_boxes(&self, starts: &[Point]) -> Vec<(Point, Point, Point)> {
        let mut out: Vec<(Point, Point, Point)> = Vec::new();
        for b in &self.blocks {
            let (c, size, speed) = if self.kind == Kind::Map {
                let n = self.size;
                let at = Point::new((b.at.0 % n) as f64, (b.at.1 % n) as f64);
                (at, Point::splat(1.0), 1.0)
            } else {
                let n = self.size;
                let at = Point::new((b.at.0 % n) as f64 + 0.5, (b.at.1 % n) as f64 + 0.5);
                (
                    at,
                    Point::new(b.size.0 as f64, b.size.1 as f64) * 0.5,
                    b.speed,
                )
            };
            let (lo, hi) = (c - size * 0.5, c + size * 0.5);
            let inside = match self.kind {
                Kind::Map => !self.cell_blocked(c.x as i64, c.y as i64),
                Kind::Rect => lo.x >= 0.0 && lo.y >= 0.0 && hi.x <= self.w() && hi.y <= self.w(),
                Kind::Circle => {
                    let r = self.w() / 2.0;
                    (hi - lo).length() / 2.0 + c.distance(Point::splat(r)) <= r - 0.05
                }
            };
            let clear_of_shapes =
                self.kind == Kind::Map || self.clearance(c) > (hi - lo).length() / 2.0 + 0.1;
            let clear_of_robots = starts.iter().all(|&s| box_gap(s, lo, hi) >= 0.6);
            let clear_of_blocks = out
                .iter()
                .all(|&(_, l2, h2)| lo.x >= h2.x || l2.x >= hi.x || lo.y >= h2.y || l2.y >= hi.y);
            if inside && clear_of_shapes && clear_of_robots && clear_of_blocks {
                let v = Point::new(b.dir.0 as f64, b.dir.1 as f64) * speed;
                out.push((v, lo, hi));
            }
        }
        out
    }

    /// The map's text (map worlds).
    pub fn map_text(&self) -> String {
        let n = self.size as usize;
        let mut s = format!("type octile\nheight {n}\nwidth {n}\nmap\n");
        for row in self.blocked.chunks(n) {
            s.extend(row.iter().map(|&b| if b { '@' } else { '.' }));
            s.push('\n');
        }
        s
    }

    /// The scenario file (TOML) of this world.
    pub fn toml(&self) -> String {
        let robots = self.robot_points();
        let starts: Vec<Point> = robots.iter().map(|r| r.0).collect();
        let w = self.w();
        let mut s = format!("name = \"prop\"\nseed = {}\n[workspace]\n", self.seed);
        match self.kind {
            Kind::Map => s.push_str(&format!("map = \"{MAP_FILE}\"\n")),
            Kind::Rect | Kind::Circle => {
                let boundary = if self.kind == Kind::Circle {
                    "circle"
                } else {
                    "rect"
                };
                s.push_str(&format!(
                    "width = {w:?}\nheight = {w:?}\nboundary = \"{boundary}\"\nspherical = {}\n",
                    self.spherical
                ));
            }
        }
        for o in &self.obstacles {
            match *o {
                Obstacle::Circle((x, y), r) => s.push_str(&format!(
                    "[[obstacles]]\ncircle = {{ center = [{x}.0, {y}.0], radius = {r:?} }}\n"
                )),
                Obstacle::Rect((x, y), (a, b)) => s.push_str(&format!(
                    "[[obstacles]]\nrect = {{ min = [{x}.0, {y}.0], max = [{}.0, {}.0] }}\n",
                    x + a,
                    y + b
                )),
            }
        }
        for (k, (v, lo, hi)) in self.block_boxes(&starts).into_iter().enumerate() {
            let (c, size) = ((lo + hi) * 0.5, hi - lo);
            s.push_str(&format!(
                "[[moving_obstacles]]\nname = \"M{k}\"\ncenter = [{:?}, {:?}]\n\
                 size = [{:?}, {:?}]\nvelocity = [{:?}, {:?}]\n",
                c.x, c.y, size.x, size.y, v.x, v.y
            ));
        }
        for (i, (a, b)) in robots.iter().enumerate() {
            s.push_str(&format!(
                "[[robots]]\nname = \"R{i}\"\nstart = [{:?}, {:?}]\ngoal = [{:?}, {:?}]\n",
                a.x, a.y, b.x, b.y
            ));
        }
        s.push_str(&format!(
            "[sim]\nmax_steps = {}\nrobot_separation = {:?}\nmoves = {}\nmethod = \"{}\"\n",
            self.max_steps, self.separation, self.moves, self.method
        ));
        s
    }

    /// The scenario, or the loader's reason for refusing it.
    pub fn scenario(&self) -> Result<Scenario, String> {
        let toml = self.toml();
        let map = self.map_text();
        let src = Source {
            path: "prop.toml",
            stem: "prop",
            text: &toml,
            format: Format::Toml,
        };
        Scenario::load(src, &mut |name| {
            if name == MAP_FILE && self.kind == Kind::Map {
                Ok((name.to_string(), map.clone()))
            } else {
                Err(format!("no file {name}"))
            }
        })
        .map_err(|e| e.to_string())
    }
}
