//! What a robot knows when it decides: the safety test and the blocks' threat.

use crate::geometry::{
    closest_approach_squared, root_below, segment_point_distance_squared, Point, MARGIN,
};
use crate::online::detect::{cell_index, SpatialHash};
use crate::online::obstacles::robot_block_distance;
use crate::workspace::Workspace;

/// What the robots know this step: everyone's current position, the commitments so far, and the
/// blocks' positions now, next step (what Algorithm 2 uses) and a few steps further.
///
/// Blocks do not react to robots, so their rule (straight on, turning at walls, obstacles and each
/// other, a seeded draw when both reflections are blocked, from a random stream of their own)
/// foresees them exactly: `future[0]` is now, `future[s]` is `s` steps ahead.
pub(crate) struct StepView<'a> {
    pub ws: &'a Workspace,
    pub sep: f64,
    pub clear: f64,
    pub pos: &'a [Point],
    pub committed: &'a [Option<Point>],
    /// How far each robot moves this step: its committed move's length from where it stands
    /// (`pos`), 0 while it is still to decide. Measured once when it commits, not once for each
    /// robot near it that asks (a root each).
    pub moved: &'a [f64],
    /// Built from `pos` (the same points, bit for bit): the safety test reads a robot's point
    /// and squared distance from the hash's answer instead of from `pos`.
    pub hash: &'a SpatialHash,
    pub future: &'a [Vec<Point>],
    /// Half sizes of the blocks.
    pub half: &'a [Point],
    /// Which blocks' sweeps pass near each cell of the workspace this step.
    pub near_blocks: &'a BlockIndex,
    pub reach: f64,
    /// The moves a robot a block may reach tries, in an open world (see [`dodges`]); empty
    /// elsewhere, where the move rule's unit moves serve.
    pub dodges: &'a [Point],
}

impl StepView<'_> {
    /// The moves (offsets) a robot at `p` tries when it must get out of a block's way, or make
    /// room for one that must: in an open world near a block, [`dodges`]; else the move rule's
    /// unit moves.
    pub fn moves_at(&self, p: Point, moves: u8) -> Vec<Point> {
        if self.fine_at(p) {
            self.dodges.to_vec()
        } else {
            let res = self.ws.resolution;
            crate::workspace::unit_moves(moves)
                .map(|d| d * res)
                .collect()
        }
    }

    /// Whether a robot at `p` is in an open world near a block's foreseen sweep: there it moves
    /// off the grid (see [`dodges`]).
    pub fn fine_at(&self, p: Point) -> bool {
        !self.dodges.is_empty() && !self.near_blocks.at(p).is_empty()
    }

    /// Whether robot `i` may move `from`→`to` this step: free of static obstacles, never closer
    /// than the separation to a committed move or an undecided robot, never closer than the
    /// clearance to a block's motion.
    pub fn safe(&self, i: usize, from: Point, to: Point) -> bool {
        self.safe_except(i, usize::MAX, from, to)
    }

    /// [`Self::safe`], leaving robot `except` out (a partner whose move is checked with ours).
    pub fn safe_except(&self, i: usize, except: usize, from: Point, to: Point) -> bool {
        if from == to {
            // Staying put is always safe from the robots for a robot still to decide (every one
            // asked here is): each committed move was checked against where it stands. The
            // robot test would only find nothing, at the cost of a neighbour query.
            return self.clear_of_blocks(from, to, 1);
        }
        let Some(len) = self.move_len(from, to) else {
            return false;
        };
        // `hits` on the hash's copy of where each robot stands and the squared distance it
        // measured (the same numbers `hits` would read and compute again).
        let hit = self
            .hash
            .any_within_at(from, self.sep + self.reach + len, |j, at, d2| {
                j != i
                    && j != except
                    && self.hits_at(at, (self.committed[j], self.moved[j]), d2, (from, to), len)
            });
        !hit && self.clear_of_blocks(from, to, 1)
    }

    /// The length of the move `from`→`to` as the robot test takes it (a hair more, so that a
    /// bound on it errs on the safe side), `None` when the move is over the speed limit or not
    /// free of static obstacles: the checks both safety tests ([`Self::safe_except`] on the hash,
    /// [`Self::safe_near`] on a neighbour list) make before asking the robots.
    #[inline(always)]
    fn move_len(&self, from: Point, to: Point) -> Option<f64> {
        let d = from.distance(to);
        (d <= self.reach + 1e-9 && self.ws.segment_free(from, to)).then_some(d + 1e-6)
    }

    /// Whether the move `from`→`to`, `len` long (a hair more), comes too close to robot `j`.
    /// Robot j's move stays within `reach` of where it stands, ours within `len` of `from`: a
    /// robot farther than the separation and both cannot come too close, and one still to decide
    /// (it stands still) not when farther than the separation and `len`. Exact bounds, so only
    /// robots that cannot pass are left out before [`Self::too_close`].
    ///
    /// A robot that has committed to a move `m` long cannot come within `d - len - m` of the
    /// move, `d` its distance from `from` (the gap between two points moving at once shrinks by
    /// at most their two lengths): farther than the separation and both, it is left out too.
    /// The bound is exact (`len` carries 1e-6 of slack, far above rounding), so no robot
    /// `too_close` finds is left out; in the ring's crowd most committed neighbours are that far.
    /// The step asks it through [`Self::hits_at`] (the safety test, on the hash's numbers) and
    /// [`Self::hits_near`] (the pushes, on numbers read once); this is their oracle in the tests.
    #[cfg(test)]
    pub(crate) fn hits(&self, j: usize, from: Point, to: Point, len: f64) -> bool {
        let (at, then) = (self.pos[j], self.committed[j]);
        self.hits_at(
            at,
            (then, moved(at, then)),
            at.distance_squared(from),
            (from, to),
            len,
        )
    }

    /// [`Self::hits`] on a robot standing at `at`, `d2` (squared) from `from`, with the
    /// committed move `then`, `moved` long.
    #[inline(always)]
    fn hits_at(
        &self,
        at: Point,
        (then, moved): (Option<Point>, f64),
        d2: f64,
        (from, to): (Point, Point),
        len: f64,
    ) -> bool {
        within_bound(d2, self.sep + len, moved) && self.too_close_at(at, then, from, to)
    }

    /// The robots other than `i` that a move from `from` could come too close to (those within
    /// the separation and two moves, in no set order: every caller asks [`Self::safe_near`], an
    /// `any` over them), each as the safety test of a move from `from` reads it (where it
    /// stands, its committed move, its squared distance from `from`): read once for all the
    /// moves tested from there, not once a move. Valid while no robot commits (one decision).
    /// Where each stands and its distance are the hash's own copy and measure (the same numbers).
    ///
    /// Only the robots that [`Self::safe_near`] could find too close for some move it tests (at
    /// most `reach` long, a hair more) are kept: the query's radius allows for a committed move
    /// of the longest length, and most neighbours, standing still or moving less, are beyond the
    /// bound of [`Self::hits`] for every move. Tested once here, not once per move (the seek
    /// copies are eight moves from one place).
    pub(crate) fn around_near(&self, i: usize, from: Point, out: &mut Vec<Near>) {
        out.clear();
        // Every move `safe_near` tests is at most `reach + 1e-9` long, so its `len` (1e-6 more)
        // stays under `reach + 1e-5`.
        let longest = self.sep + self.reach + 1e-5;
        self.hash
            .for_each_within(from, self.sep + 2.0 * self.reach + 1e-6, |j, at, d2| {
                if j == i {
                    return;
                }
                let near = Near {
                    at,
                    then: self.committed[j],
                    d2,
                    moved: self.moved[j],
                };
                if within_bound(near.d2, longest, near.moved) {
                    out.push(near);
                }
            });
    }

    /// The robots of `ids` other than `i` that [`Self::hits`] could find too close to some move
    /// from `from` at most `longest` long (its length as `hits` takes it, slack included), each
    /// read as `hits` reads it (where it stands, its committed move, its squared distance from
    /// `from`), in `ids`' order: read once for all of a push's moves, not once a move. Valid
    /// while no robot commits. A robot left out is beyond `hits`' bound for every such move (the
    /// bound grows with the length), so [`Self::hits_near`] over the list finds what `hits` over
    /// `ids` finds.
    pub(crate) fn near_list(
        &self,
        i: usize,
        from: Point,
        longest: f64,
        ids: &[usize],
        out: &mut Vec<(usize, Near)>,
    ) {
        out.clear();
        let reach = self.sep + longest;
        out.extend(ids.iter().filter(|&&j| j != i).filter_map(|&j| {
            let at = self.pos[j];
            let near = Near {
                at,
                then: self.committed[j],
                d2: at.distance_squared(from),
                moved: self.moved[j],
            };
            within_bound(near.d2, reach, near.moved).then_some((j, near))
        }));
    }

    /// [`Self::hits`] on a robot as [`Self::near_list`] read it: the same numbers, the same
    /// answer.
    #[inline(always)]
    pub(crate) fn hits_near(&self, n: &Near, from: Point, to: Point, len: f64) -> bool {
        within_bound(n.d2, self.sep + len, n.moved) && self.too_close_at(n.at, n.then, from, to)
    }

    /// [`Self::safe`] against the robots of [`Self::around_near`] (made for the same robot and
    /// `from`, nobody having committed since): the same tests on the same numbers, one neighbour
    /// query for all the moves from one place. It asks first `near[*last]`, the robot that made
    /// the last move tested unsafe (`*last` is set to whichever does now): the same answer, since
    /// the test of each robot depends on nothing else, and moves from one place in a crowd are
    /// mostly stopped by the same neighbour.
    pub(crate) fn safe_near(
        &self,
        from: Point,
        to: Point,
        near: &[Near],
        last: &mut usize,
    ) -> bool {
        if from == to {
            return self.clear_of_blocks(from, to, 1);
        }
        let Some(len) = self.move_len(from, to) else {
            return false;
        };
        // `hits`, on the numbers read before.
        let reach = self.sep + len;
        let hit = |n: &Near| {
            within_bound(n.d2, reach, n.moved) && self.too_close_at(n.at, n.then, from, to)
        };
        if near.get(*last).is_some_and(hit) {
            return false;
        }
        match near.iter().position(hit) {
            Some(k) => {
                *last = k;
                false
            }
            None => self.clear_of_blocks(from, to, 1),
        }
    }

    /// Whether the move `from`→`to` comes closer than the separation to robot `j`: to its
    /// committed move, or, while it is still to decide, to where it stands. (The step asks
    /// [`Self::hits`]; this is its oracle in the tests.)
    #[cfg(test)]
    pub fn too_close(&self, j: usize, from: Point, to: Point) -> bool {
        self.too_close_at(self.pos[j], self.committed[j], from, to)
    }

    /// [`Self::too_close`] for a robot standing at `at` with the committed move `then`.
    #[inline]
    fn too_close_at(&self, at: Point, then: Option<Point>, from: Point, to: Point) -> bool {
        // The distance's square against the bound's (`root_below`: the same answer as the root).
        let d2 = match then {
            Some(nj) => closest_approach_squared(from, to, at, nj),
            None => segment_point_distance_squared(from, to, at),
        };
        root_below(d2, self.sep + MARGIN)
    }

    /// Whether the move `from`→`to` over the step that ends `s` steps ahead keeps the clearance
    /// from every block.
    pub fn clear_of_blocks(&self, from: Point, to: Point, s: usize) -> bool {
        let (a, b) = (&self.future[s - 1], &self.future[s]);
        let (lo, hi) = (from.min(to), from.max(to));
        self.near_blocks
            .at(from)
            .iter()
            .map(|&k| k as usize)
            .all(|k| {
                // The boxes around the two motions apart by the clearance on some axis: clear.
                let reach = self.half[k] + Point::splat(self.clear + 1e-6);
                let (blo, bhi) = (a[k].min(b[k]) - reach, a[k].max(b[k]) + reach);
                let apart = lo.x > bhi.x || hi.x < blo.x || lo.y > bhi.y || hi.y < blo.y;
                apart
                    || robot_block_distance(from, to, a[k], b[k], self.half[k])
                        >= self.clear + MARGIN
            })
    }

    /// How much the blocks threaten position `p` if the robot stood there from the next step
    /// on: every foreseen step whose block would come within the clearance adds weight, the
    /// sooner the more. 0 when no block will come near within the foresight.
    pub fn danger(&self, p: Point) -> f64 {
        let last = self.future.len() - 1;
        let near = self.near_blocks.at(p);
        if near.is_empty() {
            return 0.0;
        }
        let mut total = 0.0;
        for s in 2..=last {
            let (a, b) = (&self.future[s - 1], &self.future[s]);
            let hit = near.iter().map(|&k| k as usize).any(|k| {
                robot_block_distance(p, p, a[k], b[k], self.half[k]) < self.clear + MARGIN
            });
            if hit {
                total += (last + 2 - s) as f64;
            }
        }
        total
    }

    /// Whether a block is in the short or medium class of robot `p`'s surroundings: measured as
    /// the gap to the block's box less the clearance, in separation units (Algorithm 4 step 5).
    pub fn block_near(&self, p: Point, unit: f64) -> bool {
        (0..self.half.len()).any(|k| {
            let h = self.half[k];
            let d = [self.future[0][k], self.future[1][k]]
                .iter()
                .map(|c| crate::geometry::point_rect_distance(p, *c - h, *c + h))
                .fold(f64::INFINITY, f64::min);
            d - self.clear <= 3.0 * unit
        })
    }
}

/// Whether a robot `d2` (squared) from a move's start that moves `moved` this step may come
/// within the separation of that move: `reach` is the separation and the move's length (with its
/// slack). See [`StepView::hits`].
#[inline]
fn within_bound(d2: f64, reach: f64, moved: f64) -> bool {
    let r = reach + moved;
    d2 <= r * r
}

/// How far a robot at `at` moves this step: its committed move's length, 0 while it is still to
/// decide (it stands still; `reach + 0.0` is `reach` exactly, the bound the safety test had).
/// The step keeps it in [`StepView::moved`]; the tests' oracle measures it here.
#[cfg(test)]
fn moved(at: Point, then: Option<Point>) -> f64 {
    then.map_or(0.0, |nj| nj.distance(at))
}

/// A robot near a move's start, as [`StepView::around_near`] read it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Near {
    at: Point,
    then: Option<Point>,
    d2: f64,
    moved: f64,
}

/// The buffers of one decision's neighbour queries, kept from one decision to the next.
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    pub ids: Vec<usize>,
    pub near: Vec<Near>,
    /// Seek mode's copies with their scores, and the safe ones that tie the best.
    pub scored: Vec<(f64, usize, Point)>,
    pub cands: Vec<(usize, Point, f64)>,
}

/// Directions of [`dodges`]: every 22.5°.
const DODGE_DIRECTIONS: usize = 16;

/// The moves a robot near a block may try in an open world, beyond the paper: 16 directions at
/// the longest move, one cell and half a cell, longest first. Robots there follow straight lines
/// off the grid, so the eight unit moves of a robot in a crowd rarely land where the separation
/// allows (on the grid they do: the neighbours stand on nodes a cell apart), and a robot in a
/// block's lane with neighbours around it could not step out of the way (`bench/continuous.toml`:
/// the ring of 250 among 10 blocks, 37 robot–block violations with unit moves only, all robots
/// hit while waiting). Empty when the world is not open: there the grid's moves serve.
pub(crate) fn dodges(ws: &Workspace) -> Vec<Point> {
    if !crate::online::navigate::open_world(ws) {
        return Vec::new();
    }
    // A hair under the speed limit, so that rounding cannot push a move over it.
    let longest = ws.max_step() * (1.0 - 1e-9);
    let mut lengths = vec![longest, ws.resolution, 0.5 * ws.resolution];
    lengths.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
    let mut out = Vec::new();
    for len in lengths {
        for k in 0..DODGE_DIRECTIONS {
            let a = std::f64::consts::TAU * k as f64 / DODGE_DIRECTIONS as f64;
            out.push(Point::new(a.cos(), a.sin()) * len);
        }
    }
    out
}

/// The blocks whose foreseen sweep (grown by their half size, the clearance and two moves)
/// covers each cell of a coarse grid over the workspace, rebuilt every step: a robot asks only
/// the few blocks near it.
#[derive(Debug, Clone)]
pub(crate) struct BlockIndex {
    cell: f64,
    origin: Point,
    nx: usize,
    ny: usize,
    lists: Vec<Vec<u16>>,
    /// Whether every list is empty (no block at all): then a robot asks no cell. Most of the
    /// ring's questions about blocks (is there danger here, is this move clear of them) had
    /// no block to ask about, and still looked up a cell.
    none: bool,
}

impl BlockIndex {
    pub(crate) fn new(min: Point, max: Point) -> BlockIndex {
        let cell = 4.0f64.max((max - min).max_element() / 128.0);
        let nx = (((max.x - min.x) / cell).ceil() as usize).max(1);
        let ny = (((max.y - min.y) / cell).ceil() as usize).max(1);
        BlockIndex {
            cell,
            origin: min,
            nx,
            ny,
            lists: vec![Vec::new(); nx * ny],
            none: true,
        }
    }

    fn key(&self, p: Point) -> (usize, usize) {
        let c = (p - self.origin) / self.cell;
        (cell_index(c.x, self.nx), cell_index(c.y, self.ny))
    }

    /// Fills the index from each block's sweep box `(lo, hi)` grown by `half + margin`.
    pub(crate) fn rebuild(&mut self, sweep: &[(Point, Point)], half: &[Point], margin: f64) {
        if self.none && sweep.is_empty() {
            // Empty, and stays so.
            return;
        }
        self.lists.iter_mut().for_each(Vec::clear);
        self.none = sweep.is_empty();
        for (k, &(lo, hi)) in sweep.iter().enumerate() {
            let r = half[k] + Point::splat(margin);
            let ((x0, y0), (x1, y1)) = (self.key(lo - r), self.key(hi + r));
            for y in y0..=y1 {
                for x in x0..=x1 {
                    self.lists[y * self.nx + x].push(k as u16);
                }
            }
        }
    }

    /// The blocks that may come near `p` this step or in the foresight.
    pub(crate) fn at(&self, p: Point) -> &[u16] {
        if self.none {
            return &[];
        }
        let (x, y) = self.key(p);
        &self.lists[y * self.nx + x]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::online::detect::cell_index;
    use rand::{Rng, SeedableRng};

    /// No blocks, now or ahead, on the 8 × 8 square the tests' robots stand in.
    fn no_blocks() -> (Vec<Vec<Point>>, BlockIndex) {
        let index = BlockIndex::new(Point::ZERO, Point::splat(8.0));
        (vec![Vec::new(), Vec::new()], index)
    }

    /// The step's view of robots at `pos` (some committed) without blocks or dodges.
    fn bare_view<'a>(
        ws: &'a Workspace,
        (sep, reach): (f64, f64),
        (pos, committed, moved): (&'a [Point], &'a [Option<Point>], &'a [f64]),
        hash: &'a SpatialHash,
        (future, near_blocks): (&'a [Vec<Point>], &'a BlockIndex),
    ) -> StepView<'a> {
        StepView {
            ws,
            sep,
            clear: 0.0,
            pos,
            committed,
            moved,
            hash,
            future,
            half: &[],
            near_blocks,
            reach,
            dodges: &[],
        }
    }

    /// Each robot's committed move's length, as the step keeps it.
    fn lengths(pos: &[Point], committed: &[Option<Point>]) -> Vec<f64> {
        pos.iter()
            .zip(committed)
            .map(|(&p, &c)| moved(p, c))
            .collect()
    }

    /// The hash's, the block index's and the refuge buckets' cell, without `floor` and through
    /// `i64`, is the one `floor`, `as usize` and the clamp to the grid gave: negatives, NaN,
    /// infinities, values at and around 2^63 and 2^64 (where `i64` saturates and `usize` does
    /// not), exact cell boundaries and a hair either side, on grids of 1 to 2^40 cells.
    #[test]
    fn cell_index_is_the_floor_clamped_to_the_grid() {
        let plain = |x: f64, n: usize| (x.floor().max(0.0) as usize).min(n - 1);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(14);
        let mut xs = vec![
            0.0,
            -0.0,
            -0.5,
            -1.0,
            -1.5,
            0.999_999_999,
            1.0,
            7.0,
            1e300,
            -1e300,
            9.223_372_036_854_775e18,
            -9.223_372_036_854_775e18,
            1.844_674_407_370_955e19,
            2f64.powi(63),
            2f64.powi(64),
            f64::MAX,
            f64::MIN,
            f64::NAN,
            -f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
        ];
        // Each whole number and the floats either side of it (one ulp away).
        for k in (-3..200).filter(|&k| k != 0) {
            let b = f64::from(k);
            xs.extend([
                b,
                f64::from_bits(b.to_bits() - 1),
                f64::from_bits(b.to_bits() + 1),
            ]);
        }
        xs.extend((0..100_000).map(|_| rng.gen_range(-600.0..600.0)));
        xs.extend((0..1_000).map(|_| f64::from_bits(rng.gen())));
        for n in [1, 2, 7, 157, 1 << 20, 1 << 40] {
            for &x in &xs {
                assert_eq!(cell_index(x, n), plain(x, n), "x = {x:?}, n = {n}");
            }
        }
    }

    /// `hits`' bound on a committed robot (its distance less both moves' lengths) leaves out no
    /// robot `too_close` finds where it is tightest: head-on, each robot a hair either side of
    /// the separation at the end of the step, for moves of every length up to the speed limit.
    #[test]
    fn hits_bound_keeps_a_head_on_robot_at_the_separation() {
        let sc = crate::Scenario::paper();
        let ws = Workspace::new(&sc.world);
        let (sep, reach) = (1.0, ws.max_step());
        let (future, index) = no_blocks();
        let mut found = 0;
        for k in 0..=20 {
            let (l, m) = (
                reach * f64::from(k) / 20.0,
                reach * f64::from(20 - k) / 20.0,
            );
            for gap in [-1e-6, -1e-8, -2e-9, 0.0, 1e-12, 1e-8, 1e-6] {
                let (from, to) = (Point::new(1.0, 4.0), Point::new(1.0 + l, 4.0));
                let at = Point::new(1.0 + l + m + sep + gap, 4.0);
                let pos = vec![from, at];
                let committed = vec![None, Some(at - Point::new(m, 0.0))];
                let moved = lengths(&pos, &committed);
                let mut hash = SpatialHash::new(sep + 2.0 * reach, Point::ZERO, Point::splat(8.0));
                hash.rebuild(&pos);
                let view = bare_view(
                    &ws,
                    (sep, reach),
                    (&pos, &committed, &moved),
                    &hash,
                    (&future, &index),
                );
                let plain = view.too_close(1, from, to);
                found += usize::from(plain);
                assert_eq!(
                    view.hits(1, from, to, l + 1e-6),
                    plain,
                    "l {l} m {m} gap {gap}"
                );
                let mut near = Vec::new();
                view.around_near(0, from, &mut near);
                assert_eq!(
                    view.safe_near(from, to, &near, &mut 0),
                    view.safe(0, from, to)
                );
            }
        }
        assert!(found > 0, "some robot is too close");
    }

    /// `hits`, the safety test's bound before `too_close`, leaves out no robot that
    /// `too_close` finds: the pushes ask it instead of `too_close`, with the same blockers.
    #[test]
    fn hits_and_the_push_list_agree_with_too_close_on_random_crowds() {
        let sc = crate::Scenario::paper();
        let ws = Workspace::new(&sc.world);
        let (sep, reach) = (1.0, ws.max_step());
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(6);
        let (mut in_cut, mut in_all) = (0, 0);
        for _ in 0..200 {
            let n = 40;
            let pos: Vec<Point> = (0..n)
                .map(|_| Point::new(rng.gen_range(0.0..8.0), rng.gen_range(0.0..8.0)))
                .collect();
            let committed: Vec<Option<Point>> = pos
                .iter()
                .map(|&p| {
                    rng.gen_bool(0.5).then(|| {
                        let a = rng.gen_range(0.0..std::f64::consts::TAU);
                        p + Point::new(a.cos(), a.sin()) * rng.gen_range(0.0..reach)
                    })
                })
                .collect();
            let mut hash = SpatialHash::new(sep + 2.0 * reach, Point::ZERO, Point::splat(8.0));
            hash.rebuild(&pos);
            let (future, index) = no_blocks();
            let moved = lengths(&pos, &committed);
            let view = bare_view(
                &ws,
                (sep, reach),
                (&pos, &committed, &moved),
                &hash,
                (&future, &index),
            );
            let from = Point::new(rng.gen_range(2.0..6.0), rng.gen_range(2.0..6.0));
            // The seek copies' test on the neighbours read once gives the plain safety test's
            // answer (robot 0 deciding; moves over the speed limit and none at all too).
            let mut near = Vec::new();
            view.around_near(0, from, &mut near);
            let mut last = 0;
            for _ in 0..16 {
                let a = rng.gen_range(0.0..std::f64::consts::TAU);
                let to = from + Point::new(a.cos(), a.sin()) * rng.gen_range(0.0..reach);
                let len = from.distance(to) + 1e-6;
                for j in 0..n {
                    assert_eq!(view.hits(j, from, to, len), view.too_close(j, from, to));
                }
                for to in [to, from, from + (to - from) * 1.5] {
                    let plain = view.safe(0, from, to);
                    assert_eq!(view.safe_near(from, to, &near, &mut last), plain);
                }
            }
            // The push's list cut for its longest move: `hits_near` over it finds the robots
            // `hits` finds over the hash's whole answer, in the same order, for every shorter
            // move (robot 0 pushing, as `Step::push_through` asks).
            let moves: Vec<Point> = (0..8)
                .map(|_| {
                    let a = rng.gen_range(0.0..std::f64::consts::TAU);
                    from + Point::new(a.cos(), a.sin()) * rng.gen_range(0.0..reach)
                })
                .collect();
            let longest = moves
                .iter()
                .map(|&q| from.distance(q) + 1e-6)
                .fold(0.0, f64::max);
            let mut all = Vec::new();
            hash.within(from, sep + 2.0 * reach, &mut all);
            let mut cut = Vec::new();
            view.near_list(0, from, longest, &all, &mut cut);
            (in_cut, in_all) = (in_cut + cut.len(), in_all + all.len());
            for &to in &moves {
                let len = from.distance(to) + 1e-6;
                let plain: Vec<usize> = all
                    .iter()
                    .copied()
                    .filter(|&j| j != 0 && view.hits(j, from, to, len))
                    .collect();
                let listed: Vec<usize> = cut
                    .iter()
                    .filter(|(_, n)| view.hits_near(n, from, to, len))
                    .map(|&(j, _)| j)
                    .collect();
                assert_eq!(listed, plain);
            }
        }
        // The cut leaves robots out (else it would save nothing), and only those the bound may.
        assert!(in_cut < in_all, "{in_cut} of {in_all}");
    }
}
