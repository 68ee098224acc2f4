//! The last resort of an online step among the blocks: when no configuration sequence clear of
//! the blocks was found, the fleet still takes one step, every robot–robot rule kept, and each
//! robot whose move a block's sweep cuts is named with the reason no clear move was open to it.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::escape::on_escape;
use super::pibt::Pibt;
use super::table::BlockTable;
use super::Fleet;
use crate::workspace::Node;

/// Why a robot's move this step could not keep the clearance from the blocks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reason {
    /// Every move open to it this step (staying too) comes within the clearance of a block's
    /// motion: no plan could have kept it clear from where it stood.
    Surrounded,
    /// Some move was clear of the blocks, but robots (which keep the separation from it) held
    /// each such node or crossed each such move.
    Crowded,
    /// Some move was clear of the blocks now, but every such move led to more hits ahead than
    /// the one taken (the robot alone, over the table's horizon): it crossed a block's path at
    /// the cost of a hit rather than wait where the block would hit it more often.
    Trapped,
}

impl Reason {
    /// The report's spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Reason::Surrounded => "surrounded: every move open to the robot (staying too) comes within the clearance of a block",
            Reason::Crowded => "crowded: the moves clear of the blocks were held by other robots",
            Reason::Trapped => "trapped: every move clear of the blocks now led to more hits ahead than this one, the robot alone",
        }
    }
}

/// A robot that could not be kept clear of the blocks at a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cornered {
    pub robot: usize,
    pub reason: Reason,
}

/// Further PIBT passes the last resort makes, the robots it left in a block's way first.
const CORNERED_TRIES: usize = 3;

/// The robots whose move `cur` → `next` a block cuts, and those it leaves doomed (or cut).
fn hits(cur: &[u32], next: &[u32], table: &BlockTable) -> (usize, usize) {
    let cut = (0..cur.len())
        .filter(|&i| !table.clear(1, cur[i], next[i]))
        .count();
    let trapped = (0..cur.len())
        .filter(|&i| !table.safe(1, cur[i], next[i]))
        .count();
    (cut, trapped)
}

impl Fleet<'_> {
    /// One step from `cur` by PIBT alone, in `priority` order (robots a block is about to reach
    /// first), preferring moves clear of `table` but taking the best other when a robot has
    /// none ([`Self::uncleared`] names the robots left so). Robot–robot separation holds as in
    /// every step.
    pub fn cornered_step(
        &self,
        cur: &[Node],
        table: &BlockTable,
        priority: &[f32],
        seed: u64,
    ) -> Vec<Node> {
        self.cornered_step_escaping(cur, table, priority, seed, &[])
    }

    /// [`Self::cornered_step`] with the threatened robots' escapes ([`Fleet::escapes`]): those
    /// robots decide right after the ones a block is about to take, their escapes' moves first.
    pub fn cornered_step_escaping(
        &self,
        cur: &[Node],
        table: &BlockTable,
        priority: &[f32],
        seed: u64,
        escape: &[Vec<u32>],
    ) -> Vec<Node> {
        let cur: Vec<u32> = cur.iter().map(|&v| v as u32).collect();
        let mut order: Vec<u32> = (0..cur.len() as u32).collect();
        order.sort_by(|&a, &b| priority[b as usize].total_cmp(&priority[a as usize]));
        // The escapes start where the robots stand (`cur`): step 1 is the next.
        order.sort_by_key(|&i| {
            let v = cur[i as usize];
            (table.safe(1, v, v), !on_escape(escape, i as usize, 1, v))
        });
        let mut pibt = Pibt::among(&self.g, &self.dist, table).with_escapes(escape);
        pibt.soft = true;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(2);
        // PIBT's configuration keeps the separation by construction; should it fail its own
        // last check, everyone staying does too.
        let mut best = pibt
            .generate(&cur, &order, &[], &mut rng)
            .unwrap_or_else(|| cur.clone());
        // A robot that decided late found its clear moves taken, or was pushed out of a clear
        // stay into a block's way: the robots so left decide first, a few times, and the step
        // that leaves the fewest robots in a block's way (then in a trap) is taken.
        let mut score = hits(&cur, &best, table);
        for _ in 0..CORNERED_TRIES {
            let late: Vec<u32> = (0..cur.len() as u32)
                .filter(|&i| !table.safe(1, cur[i as usize], best[i as usize]))
                .collect();
            if score == (0, 0) || late.is_empty() {
                break;
            }
            order = late
                .iter()
                .copied()
                .chain(order.iter().copied().filter(|i| !late.contains(i)))
                .collect();
            let Some(next) = pibt.generate(&cur, &order, &[], &mut rng) else {
                continue;
            };
            let s = hits(&cur, &next, table);
            if s < score {
                (best, score) = (next, s);
            }
        }
        best.iter().map(|&v| v as Node).collect()
    }

    /// The robots whose move `cur` → `next` (this step) a block's sweep cuts, each with the
    /// reason: a plan may hold such a move too, for a robot no move could keep clear.
    pub fn uncleared(&self, cur: &[u32], next: &[u32], table: &BlockTable) -> Vec<Cornered> {
        (0..cur.len())
            .filter(|&i| !table.clear(1, cur[i], next[i]))
            .map(|i| {
                let v = cur[i];
                let open = self.g.neighbors(v).iter().chain([&v]);
                let fewest_clear = open
                    .filter(|&&w| table.clear(1, v, w))
                    .map(|&w| table.hits_after(1, v, w))
                    .min();
                let reason = match fewest_clear {
                    None => Reason::Surrounded,
                    Some(h) if table.hits_after(1, v, next[i]) < h => Reason::Trapped,
                    Some(_) => Reason::Crowded,
                };
                Cornered { robot: i, reason }
            })
            .collect()
    }
}
