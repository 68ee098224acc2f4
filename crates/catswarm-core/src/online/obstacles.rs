//! Moving obstacles (Section III.2.A): axis-aligned blocks that move by their velocity every step,
//! never turn for robots, and change direction at the workspace's edge, a static obstacle or
//! another block.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::geometry::Point;
use crate::scenario::{MovingBlock, World};

/// The moving blocks' state: centres and velocities, in scenario order.
#[derive(Debug, Clone, PartialEq)]
pub struct Blocks {
    pub centers: Vec<Point>,
    pub velocities: Vec<Point>,
    /// Half sizes (width / 2, height / 2).
    pub half: Vec<Point>,
}

impl Blocks {
    /// The blocks' own random stream for a scenario seeded `seed` (stream 1 of ChaCha8, apart
    /// from the robots' draws): the simulator draws from it, and so does whatever runs the blocks
    /// ahead as it will (their cycle, the proof that no plan can finish). The verifier spells
    /// its own, to stay independent.
    pub fn stream(seed: u64) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(1);
        rng
    }

    pub fn new(blocks: &[MovingBlock]) -> Blocks {
        Blocks {
            centers: blocks.iter().map(|b| b.center).collect(),
            velocities: blocks.iter().map(|b| b.velocity).collect(),
            half: blocks.iter().map(|b| b.size * 0.5).collect(),
        }
    }

    pub fn len(&self) -> usize {
        self.centers.len()
    }

    pub fn is_empty(&self) -> bool {
        self.centers.is_empty()
    }

    /// Whether block `k` may stand at `c`: inside the boundary, clear of static obstacles and of
    /// the other blocks both where they are and where they go (`placed[j]` for blocks already
    /// moved this step).
    fn fits(&self, world: &World, k: usize, c: Point, placed: &[Point]) -> bool {
        let h = self.half[k];
        let (lo, hi) = (c - h, c + h);
        if !world.box_inside(lo, hi) || world.box_hits_static(lo, hi) {
            return false;
        }
        let overlaps = |o: Point, hj: Point| {
            let gap = (c - o).abs() - (h + hj);
            gap.x < 0.0 && gap.y < 0.0
        };
        (0..self.len()).filter(|&j| j != k).all(|j| {
            let now = !overlaps(self.centers[j], self.half[j]);
            let next = placed.get(j).is_none_or(|&p| !overlaps(p, self.half[j]));
            now && next
        })
    }

    /// The blocks' positions one step ahead. Blocks move in scenario order; a blocked block first
    /// reflects the blocked component of its velocity (as a ball off a wall), then, if still
    /// blocked, takes a direction drawn from the seed among the eight (the paper's directions,
    /// at its speed), and stays if none is free.
    pub fn advance(&mut self, world: &World, rng: &mut ChaCha8Rng) {
        let mut placed: Vec<Point> = Vec::with_capacity(self.len());
        for k in 0..self.len() {
            let (c, v) = (self.centers[k], self.velocities[k]);
            let mut next = None;
            if self.fits(world, k, c + v, &placed) {
                next = Some((c + v, v));
            } else {
                let x_ok = self.fits(world, k, c + Point::new(v.x, 0.0), &placed);
                let y_ok = self.fits(world, k, c + Point::new(0.0, v.y), &placed);
                let r = Point::new(if x_ok { v.x } else { -v.x }, if y_ok { v.y } else { -v.y });
                let r = if x_ok && y_ok { -v } else { r };
                if self.fits(world, k, c + r, &placed) {
                    next = Some((c + r, r));
                } else {
                    let s = v.x.abs().max(v.y.abs());
                    let free: Vec<Point> = crate::workspace::DIRS
                        .iter()
                        .map(|&(dx, dy)| Point::new(dx as f64, dy as f64) * s)
                        .filter(|&d| s > 0.0 && self.fits(world, k, c + d, &placed))
                        .collect();
                    if !free.is_empty() {
                        let d = free[rng.gen_range(0..free.len())];
                        next = Some((c + d, d));
                    }
                }
            }
            let (n, nv) = next.unwrap_or((c, v));
            self.velocities[k] = nv;
            placed.push(n);
        }
        self.centers = placed;
    }

    /// Where block `k` would be `steps` steps ahead if it kept its velocity (no turning): what a
    /// robot can foresee.
    pub fn predict(&self, k: usize, steps: f64) -> Point {
        self.centers[k] + self.velocities[k] * steps
    }
}

pub use crate::geometry::robot_block_distance;
