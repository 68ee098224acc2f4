//! The moving blocks' foreseen motion as the grid planner sees it: a time-indexed table of the
//! nodes each block's sweep comes near at every step ahead, and for each of them which of its
//! nine moves (eight and staying) the contract's continuous test cuts over that step (what
//! SIPP's safe intervals and LaCAM3's collision table do for known trajectories, here for boxes
//! with a clearance).
//!
//! Blocks never react to robots, so the simulation runs their own rule ahead of time and the
//! table is exact over its horizon; beyond it the planner knows nothing of them. The table moves
//! on with the run a step at a time ([`BlockTable::shift`]): only the new last step is computed.

use std::collections::VecDeque;

use crate::geometry::{robot_block_distance, Point};
use crate::workspace::{Node, Workspace};

/// Steps a table may hold (one bit per step in `near`, one more for `doomed`).
pub const MAX_HORIZON: usize = 63;

/// The blocks over the next steps, and which moves they cut.
#[derive(Debug, Clone)]
pub struct BlockTable {
    /// Block centres `s` steps ahead, `s = 0..=horizon` (0: now).
    centers: VecDeque<Vec<Point>>,
    half: Vec<Point>,
    clear: f64,
    nx: usize,
    /// `touched[s - 1]`: the nodes a block's sweep comes near over step `s` (from `s - 1` to `s`
    /// steps ahead), to forget them when the step is dropped.
    touched: VecDeque<Vec<u32>>,
    /// The moves cut, one mask per node and step in a ring of `slots` steps (step `s` in slot
    /// `(head + s - 1) % slots`): bit `(dy + 1) * 3 + (dx + 1)`, the move by `(dx, dy)` cells
    /// loses the clearance. Dense, so that the planner's test is one load (it was a binary
    /// search in each step's list of nodes, a fifth of a search's time among 40 blocks).
    masks: Vec<u16>,
    head: usize,
    slots: usize,
    /// Bit `s - 1` set: the node is in `touched[s - 1]`.
    near: Vec<u64>,
    /// Bit `s` set: a robot on the node `s` steps ahead cannot stay clear of the blocks up to the
    /// horizon, whatever it does (alone on the grid).
    doomed: Vec<u64>,
    /// `hits[slot * nodes + n]`, for a node doomed `s` steps ahead (step `s` in slot
    /// `(hits_head + s) % slots`, so that a shift moves no row): the fewest moves a block's sweep
    /// cuts on any way from it up to the horizon, a lone robot's (see [`Self::hits_ahead`]);
    /// left stale elsewhere.
    hits: Vec<u8>,
    hits_head: usize,
    /// Whether a doomed robot may cross a block's path for fewer hits ahead ([`Self::allowed`],
    /// and PIBT's order): on unless [`Self::set_crossing`] turns it off.
    crossing: bool,
    /// The cut masks of one block's motion by offset from its cell, computed once per motion
    /// (see [`Memo`]).
    memo: Vec<Memo>,
    /// Per node: the moves open to a robot there (its grid moves and staying, bits as in
    /// [`MOVES`]).
    open: Vec<u16>,
}

/// The cut masks of a block moving by `v` with half size `half`, by a node's offset in cells from
/// the block's cell (a square of side `2 * radius + 1`; `UNKNOWN` until computed). Only for blocks
/// on grid points moving by whole cells on a grid whose resolution is a power of two: the
/// distance test then reads the same numbers wherever the block is (every difference is exact),
/// so a mask computed once is the mask computed anew, bit for bit.
#[derive(Debug, Clone)]
struct Memo {
    key: [u64; 4],
    radius: i64,
    masks: Vec<u16>,
}

const UNKNOWN: u16 = u16::MAX;

impl BlockTable {
    /// The table of blocks with half sizes `half` at centres `future[s]` (`s` steps ahead, at
    /// most [`MAX_HORIZON`] + 1 entries), moves keeping `clear` from them.
    pub fn new(ws: &Workspace, future: &[Vec<Point>], half: &[Point], clear: f64) -> BlockTable {
        let horizon = future.len().saturating_sub(1).min(MAX_HORIZON);
        let mut table = BlockTable {
            centers: future[..1].iter().cloned().collect(),
            half: half.to_vec(),
            clear,
            nx: ws.nx,
            touched: VecDeque::new(),
            masks: vec![0; horizon.max(1) * ws.len()],
            head: 0,
            slots: horizon.max(1),
            near: vec![0; ws.len()],
            doomed: vec![0; ws.len()],
            hits: vec![0; horizon.max(1) * ws.len()],
            hits_head: 0,
            crossing: true,
            memo: Vec::new(),
            open: (0..ws.len())
                .map(|v| {
                    let (x, y) = ((v % ws.nx) as i64, (v / ws.nx) as i64);
                    ws.neighbors(v as Node)
                        .map(|(w, _)| (w as i64 % ws.nx as i64 - x, w as i64 / ws.nx as i64 - y))
                        .chain([(0, 0)])
                        .fold(0u16, |m, (dx, dy)| m | 1 << ((dy + 1) * 3 + (dx + 1)))
                })
                .collect(),
        };
        for c in &future[1..=horizon] {
            table.push(ws, c.clone());
        }
        table.find_doomed(ws, false);
        table
    }

    /// The same table one step later: the first step dropped, `last` (the blocks one step
    /// beyond the old horizon) added.
    pub fn shift(&mut self, ws: &Workspace, last: &[Point]) {
        let Some(gone) = self.touched.pop_front() else {
            return;
        };
        self.centers.pop_front();
        let base = self.head * self.near.len();
        for &n in &gone {
            self.masks[base + n as usize] = 0;
        }
        self.head = (self.head + 1) % self.slots;
        self.hits_head = (self.hits_head + 1) % self.slots;
        for b in &mut self.near {
            *b >>= 1;
        }
        self.push(ws, last.to_vec());
        self.find_doomed(ws, true);
    }

    /// Adds the step from the last centres to `next`.
    fn push(&mut self, ws: &Workspace, next: Vec<Point>) {
        let s = self.touched.len() + 1;
        let a = self
            .centers
            .back()
            .expect("the table starts from now")
            .clone();
        let res = ws.resolution;
        let base = ((self.head + s - 1) % self.slots) * ws.len();
        // A robot moves at most one cell per axis in a step, so a node further than this from the
        // block's swept box (on some axis) cannot lose the clearance over the step.
        let (clear, reach) = (self.clear, self.clear + res + 1e-6);
        let mut touched: Vec<u32> = Vec::new();
        for k in 0..self.half.len() {
            let (c0, c1, h) = (a[k], next[k], self.half[k]);
            let lo = c0.min(c1) - h - Point::splat(reach);
            let hi = c0.max(c1) + h + Point::splat(reach);
            let x0 = (lo.x / res).ceil().max(0.0) as i64;
            let y0 = (lo.y / res).ceil().max(0.0) as i64;
            let x1 = ((hi.x / res).floor() as i64).min(ws.nx as i64 - 1);
            let y1 = ((hi.y / res).floor() as i64).min(ws.ny as i64 - 1);
            let radius = (((c1 - c0).abs().max_element() + h.max_element() + reach) / res).ceil();
            let memo = self.memo_for(res, c0, c1, h, radius as i64 + 1);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let n = y as usize * ws.nx + x as usize;
                    if !ws.free.data[n] {
                        continue;
                    }
                    if self.near[n] & (1 << (s - 1)) == 0 {
                        self.near[n] |= 1 << (s - 1);
                        touched.push(n as u32);
                    }
                    let p = ws.node_point(n as Node);
                    let m = match memo {
                        Some((i, cx, cy)) => {
                            let memo = &mut self.memo[i];
                            let r = memo.radius;
                            let at = ((y - cy + r) * (2 * r + 1) + (x - cx + r)) as usize;
                            if memo.masks[at] == UNKNOWN {
                                // The block moved to the origin: the same differences.
                                let o = Point::new(cx as f64, cy as f64) * res;
                                memo.masks[at] = cuts(p - o, Point::ZERO, c1 - c0, h, res, clear);
                            }
                            memo.masks[at]
                        }
                        None => cuts(p, c0, c1, h, res, clear),
                    };
                    self.masks[base + n] |= m;
                }
            }
        }
        touched.sort_unstable();
        self.touched.push_back(touched);
        self.centers.push_back(next);
    }

    /// The memo for a block moving from `c0` to `c1` with half size `h`, whose box reaches at
    /// most `radius` cells from the block's cell: its index and the block's cell, when the
    /// block's motion qualifies (see [`Memo`]).
    fn memo_for(
        &mut self,
        res: f64,
        c0: Point,
        c1: Point,
        h: Point,
        radius: i64,
    ) -> Option<(usize, i64, i64)> {
        let power_of_two = res > 0.0 && res.to_bits() & ((1u64 << 52) - 1) == 0;
        let cells = [c0.x / res, c0.y / res, c1.x / res, c1.y / res];
        if !power_of_two || cells.iter().any(|c| c.fract() != 0.0 || c.abs() > 1e9) {
            return None;
        }
        let v = c1 - c0;
        let key = [v.x.to_bits(), v.y.to_bits(), h.x.to_bits(), h.y.to_bits()];
        let i = match self.memo.iter().position(|m| m.key == key) {
            Some(i) if self.memo[i].radius >= radius => i,
            found => {
                let side = (2 * radius + 1) as usize;
                let m = Memo {
                    key,
                    radius,
                    masks: vec![UNKNOWN; side * side],
                };
                match found {
                    Some(i) => {
                        self.memo[i] = m;
                        i
                    }
                    None => {
                        self.memo.push(m);
                        self.memo.len() - 1
                    }
                }
            }
        };
        Some((i, cells[0] as i64, cells[1] as i64))
    }

    /// Which (node, step) a lone robot cannot survive from: backwards from the horizon (where
    /// every node is safe), a node is doomed at `s` when every move from it over step `s + 1` is
    /// cut by a block or ends on a node doomed at `s + 1`. Nodes no block comes near from `s` on
    /// are never doomed there (the robot can stay), so only the blocks' band is computed.
    ///
    /// After a [`Self::shift`] (`shifted`), step `s` depends only on step `s + 1` and on cuts the
    /// old table knew already, so the old answer moved on by one step is right from the first
    /// step (going backwards) that comes out the same: the walk stops there. The answer is the
    /// same as the whole computation's; it only skips what cannot change.
    fn find_doomed(&mut self, ws: &Workspace, shifted: bool) {
        let band: Vec<u32> = (0..self.near.len() as u32)
            .filter(|&n| self.near[n as usize] != 0 || self.doomed[n as usize] != 0)
            .collect();
        let old: Vec<u64> = if shifted {
            band.iter().map(|&v| self.doomed[v as usize] >> 1).collect()
        } else {
            Vec::new()
        };
        for &v in &band {
            self.doomed[v as usize] = 0;
        }
        let h = self.horizon();
        let mut settled = None;
        for s in (0..h).rev() {
            let mut same = true;
            for (k, &v) in band.iter().enumerate() {
                if self.near[v as usize] >> s == 0 {
                    same &= old.get(k).is_none_or(|&o| o & (1 << s) == 0);
                    continue;
                }
                let cut = self.cut_mask(s + 1, v);
                let escape = ws
                    .neighbors(v as Node)
                    .map(|(w, _)| w as u32)
                    .chain([v])
                    .any(|w| cut & (1 << self.move_bit(v, w)) == 0 && self.alive(s + 1, w));
                if !escape {
                    self.doomed[v as usize] |= 1 << s;
                }
                same &= old
                    .get(k)
                    .is_none_or(|&o| (o >> s) & 1 == u64::from(!escape));
            }
            if shifted && same {
                for (k, &v) in band.iter().enumerate() {
                    let below = (1u64 << s) - 1;
                    self.doomed[v as usize] |= old[k] & below;
                }
                settled = Some(s);
                break;
            }
        }
        self.find_hits(ws, &band, settled);
    }

    /// The slot of step `s`'s row in `hits`.
    #[inline]
    fn hits_slot(&self, s: usize) -> usize {
        (self.hits_head + s) % self.slots
    }

    /// [`Self::hits_ahead`] for every doomed node and step, backwards from the horizon: a doomed
    /// node's fewest is the least, over its moves, of the move's cut (0 or 1) and the fewest
    /// from where the move ends (0 where a robot is alive). Only doomed (node, step)s are
    /// written; the band holds every doomed node.
    ///
    /// After a shift whose doomed nodes came out as the old ones moved on from step `settled`
    /// down, a row that comes out as the old one (its slot still holds the old step `s + 1`)
    /// at such a step, below the old horizon, leaves every row under it as it was: their
    /// inputs (cuts, doomed nodes, the row above) are the old ones. The walk stops there, as
    /// [`Self::find_doomed`]'s does.
    fn find_hits(&mut self, ws: &Workspace, band: &[u32], settled: Option<usize>) {
        let (n, h) = (self.near.len(), self.horizon());
        for s in (0..h).rev() {
            let check = settled.is_some_and(|s0| s <= s0 && s + 1 < h);
            let mut same = true;
            for &v in band {
                if self.doomed[v as usize] & (1 << s) == 0 {
                    continue;
                }
                let cut = self.cut_mask(s + 1, v);
                let best = ws
                    .neighbors(v as Node)
                    .map(|(w, _)| w as u32)
                    .chain([v])
                    .map(|w| ((cut >> self.move_bit(v, w)) & 1) as u32 + self.hits_ahead(s + 1, w))
                    .min()
                    .unwrap_or(1);
                let at = self.hits_slot(s) * n + v as usize;
                let best = best.min(u8::MAX as u32) as u8;
                same &= !check || self.hits[at] == best;
                self.hits[at] = best;
            }
            if check && same {
                break;
            }
        }
    }

    /// The moves a block's sweep cuts from node `n` over step `s` (a mask as in [`MOVES`]).
    #[inline]
    fn cut_mask(&self, s: usize, n: u32) -> u16 {
        if s < 1 || s > self.horizon() {
            return 0;
        }
        let slot = (self.head + s - 1) % self.slots;
        self.masks[slot * self.near.len() + n as usize]
    }

    /// Steps ahead the table knows.
    pub fn horizon(&self) -> usize {
        self.touched.len()
    }

    /// The blocks, `s` steps ahead.
    pub fn centers(&self, s: usize) -> &[Point] {
        &self.centers[s]
    }

    /// Whether the move `from`→`to` (a grid move or staying) over step `s` (1: the coming step)
    /// keeps the clearance from every block's move over that step, by the verifier's measure
    /// (closest approach of the moving point to the moving box). Steps beyond the horizon are
    /// unknown: clear.
    #[inline]
    pub fn clear(&self, s: usize, from: u32, to: u32) -> bool {
        let cut = self.cut_mask(s, from);
        cut == 0 || cut & (1 << self.move_bit(from, to)) == 0
    }

    /// The bit of the move `from`→`to` (a grid move or staying) in a cut mask:
    /// `(dy + 1) * 3 + (dx + 1)`, as in [`MOVES`].
    #[inline]
    fn move_bit(&self, from: u32, to: u32) -> u32 {
        let nx = self.nx as i64;
        let (f, t) = (from as i64, to as i64);
        let (dx, dy) = (t % nx - f % nx, t / nx - f / nx);
        ((dy + 1) * 3 + (dx + 1)) as u32
    }

    /// Whether a block's sweep comes near node `n` over step `s` (the cheap test before
    /// [`Self::clear`]).
    #[inline]
    pub fn near(&self, s: usize, n: u32) -> bool {
        s >= 1 && s <= self.horizon() && self.near[n as usize] & (1 << (s - 1)) != 0
    }

    /// Whether a robot on node `n`, `s` steps ahead, can keep clear of the blocks up to the
    /// horizon (alone: other robots may still stand in its way).
    #[inline]
    pub fn alive(&self, s: usize, n: u32) -> bool {
        s > self.horizon() || self.doomed[n as usize] & (1 << s) == 0
    }

    /// The fewest steps, from node `n` `s` steps ahead up to the horizon, at which a block's
    /// sweep cuts a lone robot's move, whichever way it goes: 0 when it is alive there (see
    /// [`Self::alive`]), and at least 1 on a doomed node. What a robot the blocks have trapped
    /// minimizes, so that it leaves a block's way by the shortest way rather than ride with it.
    #[inline]
    pub fn hits_ahead(&self, s: usize, n: u32) -> u32 {
        if self.alive(s, n) {
            0
        } else {
            u32::from(self.hits[self.hits_slot(s) * self.near.len() + n as usize])
        }
    }

    /// The fewest hits a lone robot moving `from`→`to` over step `s` takes from there to the
    /// horizon: the move's own cut and [`Self::hits_ahead`] where it ends (0 for a safe move).
    #[inline]
    pub fn hits_after(&self, s: usize, from: u32, to: u32) -> u32 {
        u32::from(!self.clear(s, from, to)) + self.hits_ahead(s, to)
    }

    /// Steps (at most `cap`) a robot on `n`, `s` steps ahead, could stay there and still keep
    /// clear of the blocks afterwards, alone: 0 when it must leave at once (or is doomed).
    pub fn slack(&self, s: usize, n: u32, cap: usize) -> usize {
        (1..=cap)
            .take_while(|&w| self.clear(s + w, n, n) && self.alive(s + w, n))
            .last()
            .unwrap_or(0)
    }

    /// Whether the move `from`→`to` over step `s` keeps clear of the blocks and leaves the
    /// robot alive (see [`Self::alive`]): the moves the planner may commit.
    #[inline]
    pub fn safe(&self, s: usize, from: u32, to: u32) -> bool {
        self.clear(s, from, to) && self.alive(s, to)
    }

    /// [`Self::safe`] for a robot that can still be saved; for one already doomed where it
    /// stands (`from`, `s - 1` steps ahead), a clear move: it is kept clear as long as it can be,
    /// and the others are still planned around it; and once no move at all is clear for it
    /// ([`Self::surrounded`]), any move: no plan can save it, and a search that failed on it
    /// would leave every other robot unplanned too.
    ///
    /// A doomed robot may also take a cut move that leaves it the fewest hits ahead of all its
    /// moves ([`Self::hits_after`]): crossing a block's path now at the cost of one hit rather
    /// than wait, clear for one more step, where the block will then hit it again and again.
    #[inline]
    pub fn allowed(&self, s: usize, from: u32, to: u32) -> bool {
        self.safe(s, from, to)
            || (!self.alive(s - 1, from)
                && (self.clear(s, from, to)
                    || self.surrounded(s, from)
                    || (self.crossing
                        && self.hits_after(s, from, to) <= self.fewest_hits(s, from))))
    }

    /// Turns the crossing of a block's path for fewer hits ahead on or off (see
    /// [`Self::allowed`]). Off, a doomed robot moves as before session 9: among robots as wide
    /// as a cell the crossing jammed maze-32-32-2 × 100 + 20 (2,535 → 5,771 hits; docs/method.md).
    pub fn set_crossing(&mut self, on: bool) {
        self.crossing = on;
    }

    /// Whether a doomed robot may cross a block's path for fewer hits ahead.
    #[inline]
    pub fn crossing(&self) -> bool {
        self.crossing
    }

    /// The least [`Self::hits_after`] over the moves open to a robot on `from` over step `s`.
    pub fn fewest_hits(&self, s: usize, from: u32) -> u32 {
        let (open, nx) = (self.open[from as usize], self.nx as i64);
        MOVES
            .iter()
            .enumerate()
            .filter(|&(bit, _)| open & (1 << bit) != 0)
            .map(|(_, &(dx, dy))| {
                let to = (from as i64 + dx + dy * nx) as u32;
                self.hits_after(s, from, to)
            })
            .min()
            .unwrap_or(0)
    }

    /// [`Self::allowed`], and no block's sweep cuts the move: not the any-move a robot the
    /// blocks have trapped is allowed (what a rest on a goal or an arrival at the run's end may
    /// count on).
    #[inline]
    pub fn allowed_clear(&self, s: usize, from: u32, to: u32) -> bool {
        self.clear(s, from, to) && self.allowed(s, from, to)
    }

    /// Whether every move open to a robot on `n` over step `s` (staying too) loses the
    /// clearance from a block.
    pub fn surrounded(&self, s: usize, n: u32) -> bool {
        let open = self.open[n as usize];
        self.near(s, n) && self.cut_mask(s, n) & open == open
    }
}

/// The moves from `p` (of the nine, a mask as in [`MOVES`]) that come within `clear` of a block
/// with half size `h` moving from `c0` to `c1` over the step.
fn cuts(p: Point, c0: Point, c1: Point, h: Point, res: f64, clear: f64) -> u16 {
    let mut m = 0u16;
    for (bit, d) in MOVES.iter().enumerate() {
        let q = p + Point::new(d.0 as f64, d.1 as f64) * res;
        if robot_block_distance(p, q, c0, c1, h) < clear + crate::geometry::MARGIN {
            m |= 1 << bit;
        }
    }
    m
}

/// The nine moves of a node, in the order of the bits of a cut mask: `(dy + 1) * 3 + (dx + 1)`.
const MOVES: [(i64, i64); 9] = [
    (-1, -1),
    (0, -1),
    (1, -1),
    (-1, 0),
    (0, 0),
    (1, 0),
    (-1, 1),
    (0, 1),
    (1, 1),
];
