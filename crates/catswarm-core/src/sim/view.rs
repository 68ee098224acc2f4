//! What a robot knows when it decides: the safety test and the blocks' threat.

use super::*;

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
    pub hash: &'a SpatialHash,
    pub future: &'a [Vec<Point>],
    /// Half sizes of the blocks.
    pub half: &'a [Point],
    /// Per block, the box around its centres over the foresight (a quick "nowhere near").
    pub sweep: &'a [(Point, Point)],
    pub reach: f64,
}

impl StepView<'_> {
    /// Whether robot `i` may move `from`→`to` this step: free of static obstacles, never closer
    /// than the separation to a committed move or an undecided robot, never closer than the
    /// clearance to a block's motion.
    pub fn safe(&self, i: usize, from: Point, to: Point, scratch: &mut Vec<usize>) -> bool {
        self.safe_except(i, usize::MAX, from, to, scratch)
    }

    /// [`Self::safe`], leaving robot `except` out (a partner whose move is checked with ours).
    pub fn safe_except(
        &self,
        i: usize,
        except: usize,
        from: Point,
        to: Point,
        scratch: &mut Vec<usize>,
    ) -> bool {
        if from != to && (from.distance(to) > self.reach + 1e-9 || !self.ws.segment_free(from, to))
        {
            return false;
        }
        self.hash.near(from, self.sep + 2.0 * self.reach, scratch);
        for &j in scratch.iter() {
            if j == i || j == except {
                continue;
            }
            let d = match self.committed[j] {
                Some(nj) => closest_approach(from, to, self.pos[j], nj),
                None => segment_point_distance(from, to, self.pos[j]),
            };
            if d < self.sep + MARGIN {
                return false;
            }
        }
        self.clear_of_blocks(from, to, 1)
    }

    /// Whether the move `from`→`to` over the step that ends `s` steps ahead keeps the clearance
    /// from every block.
    pub fn clear_of_blocks(&self, from: Point, to: Point, s: usize) -> bool {
        let (a, b) = (&self.future[s - 1], &self.future[s]);
        let (lo, hi) = (from.min(to), from.max(to));
        (0..a.len()).all(|k| {
            // The boxes around the two motions apart by the clearance on some axis: clear.
            let reach = self.half[k] + Point::splat(self.clear + 1e-6);
            let (blo, bhi) = (a[k].min(b[k]) - reach, a[k].max(b[k]) + reach);
            let apart = lo.x > bhi.x || hi.x < blo.x || lo.y > bhi.y || hi.y < blo.y;
            apart || robot_block_distance(from, to, a[k], b[k], self.half[k]) >= self.clear + MARGIN
        })
    }

    /// How much the blocks threaten position `p` if the robot stood there from the next step
    /// on: every foreseen step whose block would come within the clearance adds weight, the
    /// sooner the more. 0 when no block will come near within the foresight.
    pub fn danger(&self, p: Point) -> f64 {
        let last = self.future.len() - 1;
        let near = (0..self.half.len()).any(|k| {
            let r = self.half[k] + Point::splat(self.clear + 1e-6);
            let (lo, hi) = self.sweep[k];
            p.x >= lo.x - r.x && p.x <= hi.x + r.x && p.y >= lo.y - r.y && p.y <= hi.y + r.y
        });
        if !near {
            return 0.0;
        }
        let mut total = 0.0;
        for s in 2..=last {
            if !self.clear_of_blocks(p, p, s) {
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
