//! One step's decisions: robots settle in order, push the robots in their way, scripted pairs
//! move in lockstep.

use rand_chacha::ChaCha8Rng;

use crate::geometry::{closest_approach, Point, MARGIN};
use crate::online::bot::Bot;
use crate::online::decide::decide;
use crate::online::detect::SpatialHash;
use crate::online::navigate::GoalFields;
use crate::online::view::{BlockIndex, Near, Scratch, StepView};
use crate::run::{Mode, Run};
use crate::scenario::Scenario;
use crate::workspace::Workspace;

/// A push's buffers: the hash's answer, and the robots cut from it that its moves could meet.
type PushBuffers = (Vec<usize>, Vec<(usize, Near)>);

/// How many robots deep one robot may push others out of its way in a step.
const PUSH_DEPTH: usize = 3;
/// Steps without progress after which a robot starts pushing.
const PUSH_STALL: u32 = 2;

/// One step's decisions. Robots settle one after another; a robot that cannot move may first
/// make the robot in its way settle, asking it to vacate its place (priority inheritance, as in
/// PIBT), to a depth of [`PUSH_DEPTH`]: beyond the paper, which lets such robots wait.
pub(super) struct Step<'a> {
    pub(super) ws: &'a Workspace,
    pub(super) sc: &'a Scenario,
    pub(super) unit: f64,
    pub(super) hop: f64,
    pub(super) pos: &'a [Point],
    pub(super) hash: &'a SpatialHash,
    pub(super) future: &'a [Vec<Point>],
    pub(super) half: &'a [Point],
    pub(super) near_blocks: &'a BlockIndex,
    pub(super) dodges: &'a [Point],
    pub(super) flags: &'a [bool],
    pub(super) bots: &'a mut Vec<Bot>,
    pub(super) committed: Vec<Option<Point>>,
    /// Each committed move's length (see [`StepView::moved`]).
    pub(super) moved: Vec<f64>,
    /// Robots settled or being settled (on the chain of pushes) this step.
    pub(super) busy: Vec<bool>,
    pub(super) modes: Vec<Mode>,
    pub(super) fields: &'a mut GoalFields,
    pub(super) rng: &'a mut ChaCha8Rng,
    pub(super) scratch: Scratch,
    /// Buffers for the pushes' neighbours (the hash's answer and the list cut from it), one
    /// pair a level of the chain, kept for their memory.
    pub(super) pool: Vec<PushBuffers>,
    /// Seek mode's clock over this step's decisions.
    pub(super) clock: SeekClock,
    pub(super) run: &'a mut Run,
}

/// Seek mode's time is measured on one chain of decisions in this many (a robot's decision with
/// the pushes it starts) and counted this many times over: reading the clock around every
/// decision cost about 1% of a step (two reads a robot) for a number a reproducible report writes
/// as 0.
const CLOCK_EVERY: u32 = 8;
/// A fleet of at most this many robots has every decision timed: there the clock's two reads
/// cost little, and one chain in eight, counted eight times, is too coarse an estimate (the
/// paper's 12 robots: 0.00143 s of seek mode in a 0.00125 s online phase).
const CLOCK_ALL: usize = 64;

/// Seek mode's clock. A timed chain times each of its decisions, and each counts its own time
/// only: the decisions a push starts run inside their pusher's and are counted on their own
/// (counted in the pusher's as well, a pushed robot's seek time was counted twice).
#[derive(Debug, Default)]
pub(super) struct SeekClock {
    chains: u32,
    timing: bool,
    /// Time of the decisions started inside the one being timed, so far.
    inner: f64,
}

/// One decision's start on the [`SeekClock`].
struct Lap {
    at: Option<std::time::Instant>,
    outer: f64,
}

impl SeekClock {
    fn every(robots: usize) -> u32 {
        if robots <= CLOCK_ALL {
            1
        } else {
            CLOCK_EVERY
        }
    }

    /// A decision starts: `top` when no robot asked (a chain starts).
    fn start(&mut self, top: bool, robots: usize) -> Lap {
        if top {
            self.chains += 1;
            self.timing = (self.chains - 1) % Self::every(robots) == 0;
        }
        Lap {
            at: self.timing.then(std::time::Instant::now),
            outer: std::mem::take(&mut self.inner),
        }
    }

    /// The decision ends: its own seconds, weighted by the sample (0 when it was not timed).
    fn stop(&mut self, lap: Lap, robots: usize) -> f64 {
        let Some(at) = lap.at else {
            self.inner = lap.outer;
            return 0.0;
        };
        let whole = at.elapsed().as_secs_f64();
        let own = (whole - self.inner).max(0.0);
        self.inner = lap.outer + whole;
        f64::from(Self::every(robots)) * own
    }
}

macro_rules! view {
    ($s:expr) => {
        StepView {
            ws: $s.ws,
            sep: $s.sc.sim.robot_separation,
            clear: $s.sc.sim.obstacle_clearance,
            pos: $s.pos,
            committed: &$s.committed,
            moved: &$s.moved,
            hash: $s.hash,
            future: $s.future,
            half: $s.half,
            near_blocks: $s.near_blocks,
            reach: $s.hop,
            dodges: $s.dodges,
        }
    };
}

impl Step<'_> {
    /// Who decides first: robots a block threatens (the least threatened, farthest down the lane,
    /// first, so the ones ahead make room for those behind), then robots backing off, then
    /// stalled robots, then the rest; robots on their goals last. Within a class, by rank.
    pub(super) fn order(&self) -> Vec<usize> {
        let view = view!(self);
        let keys: Vec<(u8, u64, u32)> = self
            .bots
            .iter()
            .map(|b| {
                let danger = view.danger(b.pos);
                let class = if danger > 0.0 {
                    0
                } else if b.evade.is_some() {
                    1
                } else if b.stall > 0 {
                    2
                } else if !b.arrived {
                    3
                } else {
                    4
                };
                (class, (danger * 1e6) as u64, b.rank)
            })
            .collect();
        order_by_keys(&keys)
    }

    /// Decides robot `i`'s move and commits it. `requester`: the robot that asked `i` to vacate.
    /// `inherited`: the push priority of the chain that asked, 0 when none.
    pub(super) fn settle(
        &mut self,
        i: usize,
        requester: Option<usize>,
        depth: usize,
        inherited: u64,
    ) {
        if self.busy[i] {
            return;
        }
        self.busy[i] = true;
        if !self.bots[i].script.is_empty() && requester.is_none() && self.settle_pair(i) {
            return;
        }
        let lap = self.clock.start(requester.is_none(), self.bots.len());
        let here = self.bots[i].pos;
        let (mut next, mut mode, mut replan) = match requester {
            Some(_) => self.vacate(i),
            None => {
                let view = view!(self);
                decide(
                    i,
                    self.bots,
                    &view,
                    self.flags,
                    self.sc,
                    self.unit,
                    self.rng,
                    self.fields,
                    &mut self.scratch,
                )
            }
        };
        if next == here && depth < PUSH_DEPTH && self.wants_push(i, requester) {
            // In an open world a robot a block threatens outranks every robot it pushes: a
            // block never yields, so the robots around must make way (beyond the paper; on the
            // grid the age rule stands).
            let threatened = !self.dodges.is_empty() && self.danger(here) > 0.0;
            let priority = if threatened {
                u64::MAX
            } else {
                inherited.max(self.bots[i].priority())
            };
            if let Some(q) = self.push(i, requester, depth, priority) {
                (next, mode, replan) = (q, Mode::Seek, self.bots[i].evade.is_none());
                if requester.is_none() && self.bots[i].stall >= PUSH_STALL {
                    // A stalled robot got through by moving others: a deadlock resolved.
                    self.run.deadlocks_resolved += 1;
                }
            }
        }
        let own = self.clock.stop(lap, self.bots.len());
        if mode == Mode::Seek {
            self.run.seek_decisions += 1;
            self.run.seek_seconds += own;
        }
        self.commit(i, next, mode, replan);
    }

    /// A scripted pair moves in lockstep: both take their next scripted positions together
    /// (checked as a pair, and each against everyone else), or both wait. A pair that cannot go on
    /// (a block comes, or it has waited 8 steps) drops its scripts and decides as usual.
    fn settle_pair(&mut self, i: usize) -> bool {
        let p = self.bots[i].partner;
        if p >= self.bots.len()
            || self.busy[p] && self.committed[p].is_none()
            || self.bots[p].script.is_empty()
        {
            self.bots[i].script.clear();
            return false;
        }
        if self.committed[p].is_some() {
            return false;
        }
        self.busy[p] = true;
        let (a0, p0) = (self.bots[i].pos, self.bots[p].pos);
        let (a1, p1) = (self.bots[i].script[0], self.bots[p].script[0]);
        let sep = self.sc.sim.robot_separation;
        let (go, stay) = {
            let v = view!(self);
            let go = closest_approach(a0, a1, p0, p1) >= sep + MARGIN
                && v.danger(a1) == 0.0
                && v.danger(p1) == 0.0
                && v.safe_except(i, p, a0, a1)
                && v.safe_except(p, i, p0, p1);
            // Waiting for the partner is fine unless a block is coming: then the script ends.
            let stay = v.safe(i, a0, a0)
                && v.safe(p, p0, p0)
                && v.danger(a0) == 0.0
                && v.danger(p0) == 0.0;
            (go, stay)
        };
        let waited = self.bots[i].stall.max(self.bots[p].stall);
        if go || stay && waited < 8 {
            for (k, to) in [(i, if go { a1 } else { a0 }), (p, if go { p1 } else { p0 })] {
                self.set_committed(k, to);
                let b = &mut self.bots[k];
                let mode = if to == b.pos { Mode::Wait } else { Mode::Track };
                self.modes[k] = mode;
                b.pos = to;
                b.stall = if go { 0 } else { waited + 1 };
                if go {
                    b.script.pop_front();
                    if b.script.is_empty() {
                        b.replan(k, self.ws, self.fields);
                        b.arrived = false;
                    }
                }
            }
            return true;
        }
        self.bots[i].script.clear();
        self.bots[p].script.clear();
        self.busy[p] = false;
        false
    }

    /// Whether robot `i` is on its goal or one move from it. Such a robot pushes and vacates with
    /// the finer moves near a block in an open world, so that it steps just aside and comes back
    /// (the 100 robots among 10 blocks of `bench/square.toml`: with unit moves 6 of 10 seeds
    /// solved, with the finer moves 10). Robots on their way keep the unit moves: in the ring's
    /// crowd, where a block drives through, finer pushes packed the robots tighter and more were
    /// hit (ring of 100, 250, 1,000 among 10 blocks, seeds 1–3: 68, 51, 11 robot–block
    /// violations with unit pushes, 86, 118, 34 with finer ones).
    fn homing(&self, i: usize) -> bool {
        let b = &self.bots[i];
        b.arrived || b.next_point().distance(b.goal) <= crate::geometry::SAME_POINT
    }

    /// [`StepView::danger`], making no view where no block comes near (most places; every
    /// place in a world without blocks): the pushes ask it for each of their moves.
    fn danger(&self, p: Point) -> f64 {
        if self.near_blocks.at(p).is_empty() {
            return 0.0;
        }
        view!(self).danger(p)
    }

    /// [`StepView::clear_of_blocks`] over this step, making no view where no block comes near.
    fn clear_of_blocks(&self, from: Point, to: Point) -> bool {
        self.near_blocks.at(from).is_empty() || view!(self).clear_of_blocks(from, to, 1)
    }

    fn wants_push(&self, i: usize, requester: Option<usize>) -> bool {
        let b = &self.bots[i];
        self.sc.sim.method != crate::scenario::Method::Paper
            && b.script.is_empty()
            && (requester.is_some() || b.stall >= PUSH_STALL || self.danger(b.pos) > 0.0)
    }

    /// What robot `i` would rather be at: its field's length to the goal (or to its refuge), and
    /// far more the more a block threatens the place.
    fn preference(&mut self, i: usize, q: Point) -> f64 {
        let b = &self.bots[i];
        let (goal, pos) = (b.goal, b.pos);
        let danger = self.danger(q);
        let base = match &self.bots[i].evade {
            Some(e) => q.distance(e.refuge),
            None => self
                .fields
                .field(self.ws, i, goal, pos)
                .map_or_else(|| q.distance(goal), |f| f.value_at(self.ws, q)),
        };
        base + 1e3 * danger
    }

    /// The unit moves around robot `i`, best first by [`Self::preference`], that leave its place;
    /// with `fine`, the finer moves near a block in an open world (see [`StepView::moves_at`]).
    fn moves_by_preference(&mut self, i: usize, fine: bool) -> Vec<(Point, f64)> {
        let here = self.bots[i].pos;
        // `moves_at`'s moves, without collecting them first.
        let dodge = fine && view!(self).fine_at(here);
        let res = self.ws.resolution;
        let mut out: Vec<(Point, f64)> =
            Vec::with_capacity(if dodge { self.dodges.len() } else { 8 });
        let free = |d: Point| Some(here + d).filter(|&q| self.ws.segment_free(here, q));
        if dodge {
            out.extend(
                self.dodges
                    .iter()
                    .filter_map(|&d| free(d))
                    .map(|q| (q, 0.0)),
            );
        } else {
            out.extend(
                crate::workspace::unit_moves(self.sc.sim.moves)
                    .filter_map(|d| free(d * res))
                    .map(|q| (q, 0.0)),
            );
        }
        for c in out.iter_mut() {
            c.1 = self.preference(i, c.0);
        }
        out.retain(|c| c.1.is_finite());
        out.sort_by(|a, b| {
            a.1.total_cmp(&b.1)
                .then(a.0.x.total_cmp(&b.0.x))
                .then(a.0.y.total_cmp(&b.0.y))
        });
        out
    }

    /// Robot `i` was asked to leave its place: the best safe move away, else stay. (Moves onto
    /// the asking robot's place fail the safety test: it has not moved yet.) In an open world it
    /// is never pushed where a foreseen block will come (beyond the paper): there it would be
    /// chased down the block's lane from the next step on, in the crowd that pushed it (the ring
    /// of 250 among 10 blocks: r243, pushed into M0's lane, was hit two steps later; r182, pushed
    /// into M1's, eight steps later). It stays instead, and the robot that asked tries its next
    /// move. (Letting it go where it can still get clear, `escape::can_clear`, as a robot crossing
    /// a lane may, was worse on the ring sample of docs/benchmarks.md: 117 robot–block violations
    /// but a run clean before hit twice; never: 140, and none.)
    fn vacate(&mut self, i: usize) -> (Point, Mode, bool) {
        let here = self.bots[i].pos;
        let fine = self.homing(i);
        let open = !self.dodges.is_empty();
        let mut around = std::mem::take(&mut self.scratch);
        view!(self).around_near(i, here, &mut around.near);
        let mut out = (here, Mode::Wait, false);
        let mut last = 0;
        for (q, _) in self.moves_by_preference(i, fine) {
            let view = view!(self);
            if view.safe_near(here, q, &around.near, &mut last) && !(open && view.danger(q) > 0.0) {
                out = (q, Mode::Seek, self.bots[i].evade.is_none());
                break;
            }
        }
        // The buffer back for the next decision (no settle runs in between).
        self.scratch = around;
        out
    }

    /// Robot `i` cannot move: try its preferred moves, making the one or two undecided robots in
    /// the way settle first (asked to vacate). The first move that becomes safe.
    /// Only robots of lower priority than `priority` are pushed, so two robots cannot push each
    /// other back and forth: the one longer away from its goal goes first.
    fn push(
        &mut self,
        i: usize,
        requester: Option<usize>,
        depth: usize,
        priority: u64,
    ) -> Option<Point> {
        let here = self.bots[i].pos;
        let sep = self.sc.sim.robot_separation;
        let stay = self.preference(i, here);
        let urgent = requester.is_some() || self.danger(here) > 0.0;
        // The robots any move from here could come too close to: the same for every move, in
        // no set order (the blockers are sorted below).
        // Buffers from the pool: the pushes below settle other robots, which take their own.
        let (mut near, mut cut) = self.pool.pop().unwrap_or_default();
        self.hash
            .within_unordered(here, sep + 2.0 * self.hop, &mut near);
        let found = self.push_through(
            i,
            (requester, depth, priority),
            (stay, urgent),
            (&near, &mut cut),
        );
        self.pool.push((near, cut));
        found
    }

    /// [`Self::push`] over its moves, `near` the robots any of them could come too close to,
    /// `cut` the buffer for those some move of this push could (see [`StepView::near_list`]).
    fn push_through(
        &mut self,
        i: usize,
        (requester, depth, priority): (Option<usize>, usize, u64),
        (stay, urgent): (f64, bool),
        (near, cut): (&[usize], &mut Vec<(usize, Near)>),
    ) -> Option<Point> {
        let here = self.bots[i].pos;
        let sep = self.sc.sim.robot_separation;
        let moves = self.moves_by_preference(i, self.homing(i));
        // `hits` is `too_close` with exact bounds first (no robot it leaves out could come
        // too close): the same blockers, fewer closest-approach tests. Its bound grows with the
        // move's length, so the robots beyond it for the longest move are read once and left
        // out for all (most of the list in a crowd: it allows for two moves of the longest
        // length), and read again only after the blockers of a move settle.
        let longest = moves
            .iter()
            .map(|&(q, _)| here.distance(q) + 1e-6)
            .fold(0.0, f64::max);
        let mut stale = true;
        for (q, pref) in moves {
            if !urgent && pref >= stay {
                break;
            }
            if requester.is_some_and(|r| q.distance(self.pos[r]) < sep)
                || !self.clear_of_blocks(here, q)
            {
                continue;
            }
            let len = here.distance(q) + 1e-6;
            // One view for the whole scan: nobody commits until the blockers settle below.
            let view = view!(self);
            if stale {
                view.near_list(i, here, longest, near, cut);
                stale = false;
            }
            let mut blockers = Vec::new();
            let mut fixed = false;
            for (j, n) in cut.iter() {
                if view.hits_near(n, here, q, len) {
                    let bj = &self.bots[*j];
                    if self.busy[*j]
                        || bj.priority() >= priority
                        || bj.evade.is_some()
                        || !bj.script.is_empty()
                    {
                        fixed = true;
                    } else {
                        blockers.push(*j);
                    }
                }
            }
            if fixed || blockers.len() > 2 {
                continue;
            }
            // In index order, as the sorted neighbour list gave them.
            blockers.sort_unstable();
            stale |= !blockers.is_empty();
            for j in blockers {
                self.settle(j, Some(i), depth + 1, priority);
            }
            if view!(self).safe(i, here, q) {
                return Some(q);
            }
        }
        None
    }

    /// Records robot `i`'s decision and updates its plan.
    /// Robot `k` commits to `to`: its move's length is kept with it, for the safety tests of
    /// the robots that decide after it ([`StepView::moved`]); the two are written only here.
    fn set_committed(&mut self, k: usize, to: Point) {
        self.committed[k] = Some(to);
        self.moved[k] = to.distance(self.pos[k]);
    }

    fn commit(&mut self, i: usize, next: Point, mode: Mode, replan: bool) {
        let (ws, hop) = (self.ws, self.hop);
        self.set_committed(i, next);
        self.modes[i] = mode;
        let b = &mut self.bots[i];
        // Decided outside its pair (which dropped its script): no script any more.
        b.script.clear();
        let moved = next.distance(b.pos) > 1e-12;
        let on_plan = b
            .path
            .get(b.cursor)
            .is_some_and(|p| p.distance(next) <= 1e-12);
        b.pos = next;
        if replan && b.evade.is_none() {
            if b.replan(i, ws, self.fields) {
                b.arrived = false;
            }
        } else if on_plan {
            b.cursor += 1;
        } else if moved {
            // Off the plan without a replan (a dodge): rejoin the plan from here when its next
            // point is one free move away, else give up any evasion and replan to the goal.
            let rejoin = b
                .path
                .get(b.cursor)
                .copied()
                .filter(|&q| q.distance(next) <= hop + 1e-9 && ws.segment_free(next, q));
            if let Some(q) = rejoin {
                let mut p = vec![next, q];
                p.extend_from_slice(&b.path[b.cursor + 1..]);
                b.set_path(p);
            } else {
                b.evade = None;
                if b.replan(i, ws, self.fields) {
                    b.arrived = false;
                }
            }
        }
    }
}

/// The robots sorted by their keys `(class, danger, rank)`, then by index: [`order_plain`]'s
/// order. The ranks are a permutation of the robots (a shuffle at the start), and only the
/// threatened class has a danger other than 0: so the threatened robots are sorted, and every
/// other class is read off the robots in rank order, in time linear in the fleet (the sort of a
/// thousand keys was ~3% of the ring of 1,000's step). Keys that break this (never made by the
/// step) take the sort.
pub(super) fn order_by_keys(keys: &[(u8, u64, u32)]) -> Vec<usize> {
    let n = keys.len();
    let mut by_rank = vec![usize::MAX; n];
    for (i, &(class, danger, rank)) in keys.iter().enumerate() {
        let r = rank as usize;
        if r >= n || by_rank[r] != usize::MAX || class > 4 || (class > 0 && danger != 0) {
            return order_plain(keys);
        }
        by_rank[r] = i;
    }
    let mut first: Vec<(u64, u32, usize)> = keys
        .iter()
        .enumerate()
        .filter(|(_, k)| k.0 == 0)
        .map(|(i, k)| (k.1, k.2, i))
        .collect();
    first.sort_unstable();
    let mut out: Vec<usize> = first.into_iter().map(|(_, _, i)| i).collect();
    out.reserve(n - out.len());
    for class in 1..=4 {
        out.extend(by_rank.iter().copied().filter(|&i| keys[i].0 == class));
    }
    out
}

/// [`order_by_keys`] by a plain sort (the oracle of its test).
pub(super) fn order_plain(keys: &[(u8, u64, u32)]) -> Vec<usize> {
    let mut order: Vec<(u8, u64, u32, usize)> = keys
        .iter()
        .enumerate()
        .map(|(i, &(c, d, r))| (c, d, r, i))
        .collect();
    order.sort_unstable();
    order.into_iter().map(|(_, _, _, i)| i).collect()
}

#[cfg(test)]
mod tests {
    use super::{order_by_keys, order_plain};
    use rand::seq::SliceRandom;
    use rand::{Rng, SeedableRng};

    /// The step's order read off the ranks is the sort's, on shuffled ranks with every class
    /// and dangers drawn (and on keys that are no permutation, which take the sort).
    #[test]
    fn order_by_keys_is_the_sorted_order() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        for round in 0..300 {
            let n = rng.gen_range(0..200);
            let mut ranks: Vec<u32> = (0..n as u32).collect();
            ranks.shuffle(&mut rng);
            let keys: Vec<(u8, u64, u32)> = ranks
                .iter()
                .map(|&r| {
                    let class = rng.gen_range(0..5u8);
                    let danger = if class == 0 {
                        rng.gen_range(0..4u64) * 1_000_000
                    } else {
                        0
                    };
                    (
                        class,
                        danger,
                        if round % 10 == 9 {
                            rng.gen_range(0..3)
                        } else {
                            r
                        },
                    )
                })
                .collect();
            assert_eq!(order_by_keys(&keys), order_plain(&keys));
        }
    }
}
