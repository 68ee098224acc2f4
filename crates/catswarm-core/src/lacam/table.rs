//! The moving blocks' foreseen motion as the grid planner sees it: a time-indexed table of the
//! nodes each block's sweep comes near at every step ahead, and the contract's continuous test
//! of a robot's move against the blocks' moves over that step (what SIPP's safe intervals and
//! LaCAM3's collision table do for known trajectories, here for boxes with a clearance).
//!
//! Blocks never react to robots, so the simulation runs their own rule ahead of time and the
//! table is exact over its horizon; beyond it the planner knows nothing of them.

use crate::geometry::Point;
use crate::obstacles::robot_block_distance;
use crate::workspace::{Node, Workspace};

/// Steps a table may hold (one bit per step in [`BlockTable::near`], one more for `alive`).
pub const MAX_HORIZON: usize = 63;

/// The blocks over the next steps, and which nodes they come near.
#[derive(Debug, Clone)]
pub struct BlockTable {
    /// Block centres `s` steps ahead, `s = 0..=horizon` (0: now).
    centers: Vec<Vec<Point>>,
    half: Vec<Point>,
    clear: f64,
    nodes: Vec<Point>,
    /// Bit `s - 1` set: over step `s` (from `s - 1` to `s` steps ahead) some block's sweep comes
    /// near enough to the node that a move from it may lose the clearance.
    near: Vec<u64>,
    /// Per step, the (node, block) pairs behind the bits, sorted.
    pairs: Vec<Vec<(u32, u16)>>,
    /// Bit `s` clear: a robot on the node `s` steps ahead cannot stay clear of the blocks up to
    /// the horizon, whatever it does (alone on the grid). Only for nodes some block comes near.
    doomed: Vec<u64>,
}

impl BlockTable {
    /// The table of blocks with half sizes `half` at centres `future[s]` (`s` steps ahead, at
    /// most [`MAX_HORIZON`] + 1 entries), moves keeping `clear` from them.
    pub fn new(ws: &Workspace, future: &[Vec<Point>], half: &[Point], clear: f64) -> BlockTable {
        let horizon = future.len().saturating_sub(1).min(MAX_HORIZON);
        let mut near = vec![0u64; ws.len()];
        let mut pairs = vec![Vec::new(); horizon];
        let res = ws.resolution;
        // A robot moves at most one cell per axis in a step, so a node further than this from the
        // block's swept box (on some axis) cannot lose the clearance over the step.
        let reach = clear + res + 1e-6;
        for s in 1..=horizon {
            let (a, b) = (&future[s - 1], &future[s]);
            for k in 0..half.len() {
                let lo = a[k].min(b[k]) - half[k] - Point::splat(reach);
                let hi = a[k].max(b[k]) + half[k] + Point::splat(reach);
                let x0 = (lo.x / res).ceil().max(0.0) as usize;
                let y0 = (lo.y / res).ceil().max(0.0) as usize;
                let x1 = ((hi.x / res).floor() as i64).min(ws.nx as i64 - 1);
                let y1 = ((hi.y / res).floor() as i64).min(ws.ny as i64 - 1);
                for y in y0 as i64..=y1 {
                    for x in x0 as i64..=x1 {
                        let n = y as usize * ws.nx + x as usize;
                        if ws.free.data[n] {
                            near[n] |= 1 << (s - 1);
                            pairs[s - 1].push((n as u32, k as u16));
                        }
                    }
                }
            }
            pairs[s - 1].sort_unstable();
        }
        let mut table = BlockTable {
            centers: future[..=horizon].to_vec(),
            half: half.to_vec(),
            clear,
            nodes: (0..ws.len()).map(|n| ws.node_point(n as Node)).collect(),
            near,
            pairs,
            doomed: vec![0; ws.len()],
        };
        table.find_doomed(ws);
        table
    }

    /// Which (node, step) a lone robot cannot survive from: backwards from the horizon (where
    /// every node is safe), a node is doomed at `s` when every move from it over step `s + 1` is
    /// cut by a block or ends on a node doomed at `s + 1`. Nodes no block comes near from `s` on
    /// are never doomed there (the robot can stay), so only the blocks' band is computed.
    fn find_doomed(&mut self, ws: &Workspace) {
        let band: Vec<u32> = (0..self.near.len() as u32)
            .filter(|&n| self.near[n as usize] != 0)
            .collect();
        for s in (0..self.horizon()).rev() {
            for &v in &band {
                let escape = ws
                    .neighbors(v as Node)
                    .map(|(w, _)| w as u32)
                    .chain([v])
                    .any(|w| self.clear(s + 1, v, w) && self.alive(s + 1, w));
                if !escape {
                    self.doomed[v as usize] |= 1 << s;
                }
            }
        }
    }

    /// Whether a robot on node `n`, `s` steps ahead, can keep clear of the blocks up to the
    /// horizon (alone: other robots may still stand in its way).
    #[inline]
    pub fn alive(&self, s: usize, n: u32) -> bool {
        s > self.horizon() || self.doomed[n as usize] & (1 << s) == 0
    }

    /// Whether the move `from`→`to` over step `s` keeps clear of the blocks and leaves the
    /// robot alive (see [`Self::alive`]): the moves the planner may commit.
    #[inline]
    pub fn safe(&self, s: usize, from: u32, to: u32) -> bool {
        self.clear(s, from, to) && self.alive(s, to)
    }

    /// Steps ahead the table knows.
    pub fn horizon(&self) -> usize {
        self.centers.len() - 1
    }

    /// The blocks, `s` steps ahead.
    pub fn centers(&self, s: usize) -> &[Point] {
        &self.centers[s]
    }

    /// Whether the move `from`→`to` over step `s` (1: the coming step) keeps the clearance from
    /// every block's move over that step, by the verifier's measure (closest approach of the
    /// moving point to the moving box). Steps beyond the horizon are unknown: clear.
    #[inline]
    pub fn clear(&self, s: usize, from: u32, to: u32) -> bool {
        self.gap(s, from, to) >= self.clear + crate::sim::MARGIN
    }

    /// The least distance from the move `from`→`to` over step `s` to any block (infinite when
    /// none is near or `s` is beyond the horizon).
    pub fn gap(&self, s: usize, from: u32, to: u32) -> f64 {
        if s == 0 || s > self.horizon() || self.near[from as usize] & (1 << (s - 1)) == 0 {
            return f64::INFINITY;
        }
        let list = &self.pairs[s - 1];
        let first = list.partition_point(|&(n, _)| n < from);
        let (p, q) = (self.nodes[from as usize], self.nodes[to as usize]);
        let (a, b) = (&self.centers[s - 1], &self.centers[s]);
        list[first..]
            .iter()
            .take_while(|&&(n, _)| n == from)
            .map(|&(_, k)| {
                let k = k as usize;
                robot_block_distance(p, q, a[k], b[k], self.half[k])
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Whether a block's sweep comes near node `n` over step `s` (the cheap test before
    /// [`Self::clear`]).
    #[inline]
    pub fn near(&self, s: usize, n: u32) -> bool {
        s >= 1 && s <= self.horizon() && self.near[n as usize] & (1 << (s - 1)) != 0
    }
}
