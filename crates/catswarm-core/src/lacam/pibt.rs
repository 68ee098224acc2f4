//! PIBT (Okumura et al., 2022) as LaCAM's successor generator: from one configuration, every
//! robot picks its next node in priority order, the nearest to its goal first; a robot that wants
//! a node another robot stands on asks it to move first (priority inheritance), and takes another
//! node when that one cannot.
//!
//! Beyond the grid rules MAPF solvers use (no shared node, no swap), every move is checked
//! against the contract's continuous rule: two robots never closer than the separation at any
//! instant of the step. On a unit grid with separation 1 this forbids following a robot that
//! turns away at right angles, and rotating a cycle of robots; a robot may still follow one that
//! goes straight on (or, with 8 moves, diagonally forward).

use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

use super::graph::Graph;
use super::scatter::Scatter;
use super::table::BlockTable;

const NONE: u32 = u32::MAX;
/// Nodes a look-ahead along a train of robots to be pushed may visit.
const FOLLOW_LOOKAHEAD: u32 = 64;
/// PIBT passes again, late robots first, when one among blocks fails.
const RETRIES_AMONG_BLOCKS: usize = 3;

/// The generator's working arrays, reused from call to call.
pub(crate) struct Pibt<'g> {
    g: &'g Graph<'g>,
    dist: &'g [Vec<u32>],
    /// Who stands on each node now / has taken it for the next step.
    occ_now: Vec<u32>,
    occ_next: Vec<u32>,
    cur: Vec<u32>,
    next: Vec<u32>,
    /// The blocks' foreseen motion, and the step (1: the first of the table) the configuration
    /// being generated moves over; `soft`: a robot with no move clear of the blocks takes the
    /// best of the others rather than failing the configuration (the last resort of a step).
    blocks: Option<&'g BlockTable>,
    /// Without blocks: each robot's scattered path, its next node taken first ([`Scatter`]).
    scatter: Option<&'g Scatter>,
    pub step: usize,
    pub soft: bool,
    /// Among blocks: each threatened robot's escape from the search's start, node at each step
    /// (empty for the others; see [`super::escape`]): its next node on it is taken first.
    pub escape: &'g [Vec<u32>],
    /// No cycle of robots moving together into one another's nodes (a rotation, which MAPF's
    /// rule allows): for a plan to be run at separation 1.0 by delays ([`super::delay`]), where
    /// no rotation can be.
    pub acyclic: bool,
}

impl<'g> Pibt<'g> {
    pub fn new(g: &'g Graph<'g>, dist: &'g [Vec<u32>]) -> Pibt<'g> {
        let n = dist.len();
        Pibt {
            g,
            dist,
            occ_now: vec![NONE; g.ws.len()],
            occ_next: vec![NONE; g.ws.len()],
            cur: vec![NONE; n],
            next: vec![NONE; n],
            blocks: None,
            scatter: None,
            step: 1,
            soft: false,
            escape: &[],
            acyclic: false,
        }
    }

    /// The generator that keeps every move clear of `table` (see [`Self::step`]).
    pub fn among(g: &'g Graph<'g>, dist: &'g [Vec<u32>], table: &'g BlockTable) -> Pibt<'g> {
        Pibt {
            blocks: Some(table),
            ..Pibt::new(g, dist)
        }
    }

    /// The same generator, steering the robots with an `escape` (see [`Self::escape`]).
    pub fn with_escapes(self, escape: &'g [Vec<u32>]) -> Pibt<'g> {
        Pibt { escape, ..self }
    }

    /// The generator that takes each robot's next node on its scattered path first.
    pub fn scattered(g: &'g Graph<'g>, dist: &'g [Vec<u32>], scatter: &'g Scatter) -> Pibt<'g> {
        Pibt {
            scatter: Some(scatter),
            ..Pibt::new(g, dist)
        }
    }

    /// Whether robot `i`, on `here`, is on its escape with a step of it still to make.
    #[inline]
    fn escaping(&self, i: u32, here: u32) -> bool {
        super::escape::on_escape(self.escape, i as usize, self.step, here)
    }

    /// Whether the move `from`→`to` keeps clear of the blocks this step (always, without them).
    #[inline]
    fn clear_of_blocks(&self, from: u32, to: u32) -> bool {
        self.blocks.is_none_or(|t| t.allowed(self.step, from, to))
    }

    /// The next configuration from `cur`, robots deciding in `order`, with `fixed` robots' next
    /// nodes given (LaCAM's constraints); `None` when no valid one was found this way.
    pub fn generate(
        &mut self,
        cur: &[u32],
        order: &[u32],
        fixed: &[(u32, u32)],
        rng: &mut ChaCha8Rng,
    ) -> Option<Vec<u32>> {
        self.cur.copy_from_slice(cur);
        for (i, &v) in cur.iter().enumerate() {
            self.occ_now[v as usize] = i as u32;
        }
        let mut out = self.attempt(order, fixed, rng);
        // Among blocks a robot that decides late may find every move cut by a block or taken:
        // it decides first the next time (a few times), as PIBT's priorities would have it
        // once it had waited.
        let mut again: Vec<u32> = Vec::new();
        for _ in 0..RETRIES_AMONG_BLOCKS {
            let Some(t) = self.blocks.filter(|_| out.is_none()) else {
                break;
            };
            let late: Vec<u32> = (0..cur.len() as u32)
                .filter(|&i| {
                    let n = self.next[i as usize];
                    n == NONE || !t.allowed(self.step, cur[i as usize], n)
                })
                .filter(|i| !again.starts_with(std::slice::from_ref(i)))
                .collect();
            if late.is_empty() {
                break;
            }
            let rest = order.iter().copied().filter(|i| !late.contains(i));
            again = late.iter().copied().chain(rest).collect();
            self.clear_next();
            out = self.attempt(&again, fixed, rng);
        }
        for &v in cur {
            self.occ_now[v as usize] = NONE;
        }
        self.clear_next();
        out
    }

    /// One PIBT pass in `order`: the configuration when it is valid.
    fn attempt(
        &mut self,
        order: &[u32],
        fixed: &[(u32, u32)],
        rng: &mut ChaCha8Rng,
    ) -> Option<Vec<u32>> {
        self.next.fill(NONE);
        let ok = self.fill(order, fixed, rng) && self.valid();
        ok.then(|| self.next.clone())
    }

    /// Forgets the next nodes taken.
    fn clear_next(&mut self) {
        for &v in &self.next {
            if v != NONE {
                self.occ_next[v as usize] = NONE;
            }
        }
        self.next.fill(NONE);
    }

    fn fill(&mut self, order: &[u32], fixed: &[(u32, u32)], rng: &mut ChaCha8Rng) -> bool {
        for &(i, v) in fixed {
            if self.occ_next[v as usize] != NONE || self.next[i as usize] != NONE {
                return false;
            }
            self.next[i as usize] = v;
            self.occ_next[v as usize] = i;
        }
        for &i in order {
            if self.next[i as usize] == NONE {
                // A robot that cannot move stays; whether that is allowed is checked at the end.
                self.push(i, NONE, false, rng);
            }
        }
        true
    }

    /// Robot `i`'s next nodes from `here` (its neighbours and `here`), best first, in `buf`.
    fn candidates<'b>(
        &self,
        i: u32,
        here: u32,
        buf: &'b mut [u32; 9],
        rng: &mut ChaCha8Rng,
    ) -> &'b mut [u32] {
        let nb = self.g.neighbors(here);
        buf[..nb.len()].copy_from_slice(nb);
        buf[nb.len()] = here;
        let cands = &mut buf[..nb.len() + 1];
        // Ties (common: many moves are equally good on a grid) are broken at random, and a free
        // node before one another robot stands on.
        cands.shuffle(rng);
        let d = &self.dist[i as usize];
        let occ = &self.occ_now;
        if let Some(t) = self.blocks {
            // Moves that leave no way out of the blocks' way last, and of those, for a robot
            // doomed where it stands, the ones with the fewest hits ahead first (it leaves the
            // blocks' way by the shortest way instead of riding with a block); then the ones a
            // block's sweep cuts now after the others; then nodes a block takes the step after
            // (a robot there would have to leave at once); then as without blocks. (Ordering a
            // robot that can still be saved by its hits ahead too, in the last resort, cost
            // robots home at separation 1.0: docs/benchmarks.md, *Session 9, trap*.)
            // Each key is computed once and packed in a word with the candidate's place last:
            // an unstable sort of the words gives the order a stable sort by the keys would.
            let s = self.step;
            let trapped = t.crossing() && !t.alive(s - 1, here);
            let mut keyed = [0u64; 9];
            for (k, (slot, &v)) in keyed.iter_mut().zip(cands.iter()).enumerate() {
                let clear = t.clear(s, here, v);
                let unsafe_move = !(clear && t.alive(s, v));
                let ahead = if unsafe_move && trapped {
                    t.hits_after(s, here, v).min(255)
                } else {
                    0
                };
                let taken_next = t.near(s + 1, v) && !t.clear(s + 1, v, v);
                let occupied = occ[v as usize] != NONE && occ[v as usize] != i;
                *slot = (unsafe_move as u64) << 63
                    | (ahead as u64) << 55
                    | (!clear as u64) << 54
                    | (taken_next as u64) << 53
                    | (d[v as usize] as u64) << 5
                    | (occupied as u64) << 4
                    | k as u64;
            }
            let keyed = &mut keyed[..cands.len()];
            keyed.sort_unstable();
            let mut was = [0u32; 9];
            was[..cands.len()].copy_from_slice(cands);
            for (c, &w) in cands.iter_mut().zip(keyed.iter()) {
                *c = was[(w & 15) as usize];
            }
            // A threatened robot still on its escape takes the escape's next node first, when
            // that move is still safe: the robots of one trap leave it together, in time.
            let on = self.escaping(i, here).then(|| self.escape[i as usize][s]);
            if let Some(u) = on.filter(|&u| t.safe(s, here, u)) {
                if let Some(k) = cands.iter().position(|&v| v == u) {
                    cands[..=k].rotate_right(1);
                }
            }
        } else {
            // By distance, then a free node first; of equals, the shuffled order (the place
            // packed last: an unstable sort of the words gives the stable sort's order, in a
            // fraction of its instructions).
            let mut keyed = [0u64; 9];
            for (k, (slot, &v)) in keyed.iter_mut().zip(cands.iter()).enumerate() {
                let occupied = occ[v as usize] != NONE && occ[v as usize] != i;
                *slot = (d[v as usize] as u64) << 5 | (occupied as u64) << 4 | k as u64;
            }
            let keyed = &mut keyed[..cands.len()];
            keyed.sort_unstable();
            let mut was = [0u32; 9];
            was[..cands.len()].copy_from_slice(cands);
            for (c, &w) in cands.iter_mut().zip(keyed.iter()) {
                *c = was[(w & 15) as usize];
            }
            // On its scattered path, the robot's next node on it before all others (LaCAM3's
            // rule: the path is at most a few steps longer, and keeps flows apart).
            let on = self.scatter.and_then(|s| s.next(i, here));
            if let Some(k) = on.and_then(|u| cands.iter().position(|&v| v == u)) {
                cands[..=k].rotate_right(1);
            }
        }
        cands
    }

    /// Robot `i` picks its next node; `pusher` is the robot that wants `i`'s node, `leave`: `i`
    /// must leave its node (staying is its last resort, and a failure).
    fn push(&mut self, i: u32, pusher: u32, leave: bool, rng: &mut ChaCha8Rng) -> bool {
        let here = self.cur[i as usize];
        let mut buf = [0u32; 9];
        let cands = self.candidates(i, here, &mut buf, rng);
        let d = &self.dist[i as usize];
        // Head-on in a corridor: neither robot can make way where it stands, so `i` backs off
        // (its preferences reversed) and pulls the other after it, until a side way opens.
        let best = cands[0];
        // A robot on its escape does not back off into the trap it is leaving.
        let swap = if self.escaping(i, here) {
            NONE
        } else {
            self.swap_partner(i, here, best)
        };
        if swap != NONE {
            cands.reverse();
        }
        // Robots as wide as a cell: the robot on a node `i` wants, when it cannot go on straight
        // ahead, may still be asked to leave it some other way while `i` waits a step (see
        // [`Self::make_way`]), before `i` gives up moving closer to its goal.
        let wait_for = self.g.straight_only && pusher == NONE;
        let mut blocker = NONE;
        for (rank, &v) in cands.iter().enumerate() {
            if blocker != NONE && d[v as usize] >= d[here as usize] {
                if self.make_way(i, blocker, rng) {
                    return true;
                }
                blocker = NONE;
            }
            if self.occ_next[v as usize] != NONE
                || (pusher != NONE && v == self.cur[pusher as usize])
                || (leave && v == here)
                || !self.compatible(i, here, v)
                || (!self.soft && !self.clear_of_blocks(here, v))
                || (self.acyclic && self.closes_cycle(here, v))
            {
                continue;
            }
            let k = self.occ_now[v as usize];
            let asks = k != NONE && k != i && self.next[k as usize] == NONE;
            // A push that cannot be followed is not made: it would only fix `k` where it stands
            // (a pushed robot that fails stays), closing its own better moves.
            let closer = d[v as usize] < d[here as usize];
            if asks && self.g.straight_only && !self.may_follow(here, v, &mut { FOLLOW_LOOKAHEAD })
            {
                if wait_for && closer && blocker == NONE {
                    blocker = k;
                }
                continue;
            }
            // Pushed straight on away from its goal, `k` would rather step aside: `i` waits.
            if asks
                && wait_for
                && closer
                && !self.follow_helps(k, here, v)
                && self.make_way(i, k, rng)
            {
                return true;
            }
            if asks && self.next[k as usize] != NONE {
                continue;
            }
            self.next[i as usize] = v;
            self.occ_next[v as usize] = i;
            if asks && !self.push(k, i, false, rng) {
                if wait_for && closer && blocker == NONE {
                    blocker = k;
                }
                continue;
            }
            if rank == 0
                && swap != NONE
                && self.next[swap as usize] == NONE
                && self.occ_next[here as usize] == NONE
                && self.compatible(swap, self.cur[swap as usize], here)
                && (self.soft || self.clear_of_blocks(self.cur[swap as usize], here))
            {
                self.next[swap as usize] = here;
                self.occ_next[here as usize] = swap;
            }
            return true;
        }
        if blocker != NONE && self.make_way(i, blocker, rng) {
            return true;
        }
        self.next[i as usize] = here;
        self.occ_next[here as usize] = i;
        false
    }

    /// Whether a robot on `at` could leave it so that one entering from `from` may follow: to a
    /// node still free next step, past a train of robots still to decide that could each do the
    /// same (on a unit grid, straight on), within `budget` nodes looked at. Optimistic: the
    /// push itself checks the rest.
    fn may_follow(&self, from: u32, at: u32, budget: &mut u32) -> bool {
        self.g.neighbors(at).iter().any(|&w| {
            if self.occ_next[w as usize] != NONE
                || self.g.conflict(from, at, at, w)
                || (!self.soft && !self.clear_of_blocks(at, w))
            {
                return false;
            }
            let m = self.occ_now[w as usize];
            if m == NONE {
                return true;
            }
            let nm = self.next[m as usize];
            if nm != NONE {
                return !self.g.conflict(at, w, w, nm);
            }
            *budget > 0 && {
                *budget -= 1;
                self.may_follow(at, w, budget)
            }
        })
    }

    /// Whether robot `k` on `at`, pushed on by one entering from `from`, would come closer to its
    /// goal by a move that one may follow.
    fn follow_helps(&self, k: u32, from: u32, at: u32) -> bool {
        let d = &self.dist[k as usize];
        self.g
            .neighbors(at)
            .iter()
            .any(|&w| d[w as usize] < d[at as usize] && !self.g.conflict(from, at, at, w))
    }

    /// Robots as wide as a cell: `i` waits where it stands this step while `k` leaves the node
    /// `i` wants by any move (not only straight on, as a push into its node would need), so that
    /// `i` can enter it the step after. `k` was left undecided or, after a failed push, staying;
    /// when it cannot leave, both stay and `false` is returned.
    fn make_way(&mut self, i: u32, k: u32, rng: &mut ChaCha8Rng) -> bool {
        let (here, v) = (self.cur[i as usize], self.cur[k as usize]);
        if self.next[k as usize] != NONE {
            if self.next[k as usize] != v || self.occ_next[v as usize] != k {
                return false;
            }
            self.next[k as usize] = NONE;
            self.occ_next[v as usize] = NONE;
        }
        if self.occ_next[here as usize] != NONE {
            return false;
        }
        self.next[i as usize] = here;
        self.occ_next[here as usize] = i;
        if self.push(k, i, true, rng) {
            return true;
        }
        self.next[i as usize] = NONE;
        self.occ_next[here as usize] = NONE;
        false
    }

    /// The ways on from `v` other than back to `from`, not counting dead ends where a robot
    /// sits on its goal (it need not move).
    fn exits(&self, v: u32, from: u32) -> impl Iterator<Item = u32> + '_ {
        self.g.neighbors(v).iter().copied().filter(move |&u| {
            let k = self.occ_now[u as usize];
            u != from
                && !(self.g.neighbors(u).len() == 1
                    && k != NONE
                    && self.dist[k as usize][u as usize] == 0)
        })
    }

    /// The robot `i` (at `here`, best going to `best`) should back off from and pull after it
    /// into `here`, or `NONE`. Two cases (LaCAM3's swap, Okumura 2023): the robot on `best`
    /// must trade places with `i` in a corridor; or ("clear") a neighbour behind `i` would have
    /// to trade places with it once `i` had gone on to `best`, so `i` makes way for it now.
    fn swap_partner(&self, i: u32, here: u32, best: u32) -> u32 {
        if best == here {
            return NONE;
        }
        let j = self.occ_now[best as usize];
        if j != NONE
            && j != i
            && self.next[j as usize] == NONE
            && self.swap_required(i, j, here, best)
            && self.swap_possible(best, here)
        {
            return j;
        }
        // Among blocks only the first case: the searches there are tuned to it (bench/quick.toml).
        if self.blocks.is_some() {
            return NONE;
        }
        for &u in self.g.neighbors(here) {
            let k = self.occ_now[u as usize];
            if k != NONE
                && k != i
                && u != best
                && self.swap_required(k, i, here, best)
                && self.swap_possible(best, here)
            {
                return k;
            }
        }
        NONE
    }

    /// Whether `pusher` (at `v_pusher`) and `puller` (at `v_puller`, where the pusher wants to
    /// go) must trade places in a corridor: walking on from the puller towards the pusher's goal
    /// meets no side way before the corridor ends, and the puller wants to go the other way.
    /// (The swap operation of LaCAM3, Okumura 2023.)
    fn swap_required(
        &self,
        pusher: u32,
        puller: u32,
        mut v_pusher: u32,
        mut v_puller: u32,
    ) -> bool {
        let (dp, dq) = (&self.dist[pusher as usize], &self.dist[puller as usize]);
        for _ in 0..self.g.ws.len() {
            if dp[v_puller as usize] >= dp[v_pusher as usize] {
                break;
            }
            let mut ways = self.exits(v_puller, v_pusher);
            match (ways.next(), ways.next()) {
                // A side way: the puller can step aside there.
                (Some(_), Some(_)) => return false,
                // A dead end.
                (None, _) => break,
                (Some(on), None) => (v_pusher, v_puller) = (v_puller, on),
            }
        }
        dq[v_pusher as usize] < dq[v_puller as usize]
            && (dp[v_pusher as usize] == 0 || dp[v_puller as usize] < dp[v_pusher as usize])
    }

    /// Whether backing off from `v_puller` away from `v_pusher` reaches a side way (where the
    /// two can then pass) before a dead end.
    fn swap_possible(&self, v_pusher: u32, v_puller: u32) -> bool {
        let (origin, mut back, mut at) = (v_pusher, v_pusher, v_puller);
        for _ in 0..self.g.ws.len() {
            if at == origin {
                return false;
            }
            let mut ways = self.exits(at, back);
            match (ways.next(), ways.next()) {
                (Some(_), Some(_)) => return true,
                (None, _) => return false,
                (Some(on), None) => (back, at) = (at, on),
            }
        }
        false
    }

    /// Whether robot `i`'s move `from`→`to` keeps the separation from the robots around: from
    /// the moves already chosen, and from where the others still to choose stand (so each of
    /// them can always stay), except the one on `to`, which is asked to move.
    fn compatible(&self, i: u32, from: u32, to: u32) -> bool {
        if self.g.node_rule {
            let fast = self.compatible_by_nodes(i, from, to);
            debug_assert_eq!(
                fast,
                self.compatible_by_scan(i, from, to),
                "{i}: {from}->{to}"
            );
            return fast;
        }
        self.compatible_by_scan(i, from, to)
    }

    /// [`Self::compatible`] under MAPF's rule ([`Graph::node_rule`]): two moves conflict only by
    /// ending on one node or by a swap (the robots still to choose stay, on nodes of their own),
    /// so two look-ups answer what the scan of the robots around does. Every robot that has
    /// chosen holds its end node in `occ_next` (the scan's answer is the same: checked in debug
    /// builds at every call).
    #[inline]
    fn compatible_by_nodes(&self, i: u32, from: u32, to: u32) -> bool {
        let k = self.occ_next[to as usize];
        if k != NONE && k != i {
            return false;
        }
        let j = self.occ_now[to as usize];
        j == NONE || j == i || self.next[j as usize] != from
    }

    /// [`Self::compatible`] by asking every robot near enough to conflict.
    fn compatible_by_scan(&self, i: u32, from: u32, to: u32) -> bool {
        let mut r = self.g.reach;
        if self.g.near < r {
            // The robot bound for `to` (the one that has taken it), then only the robots near
            // enough to conflict otherwise ([`Graph::near`]): the same answer as asking every
            // robot within reach, in a third of the look-ups.
            let k = self.occ_next[to as usize];
            if k != NONE && k != i {
                return false;
            }
            r = self.g.near;
        }
        self.g.around_within(from, r, |w| {
            let j = self.occ_now[w as usize];
            if j == NONE || j == i {
                return true;
            }
            let (cj, nj) = (self.cur[j as usize], self.next[j as usize]);
            if nj != NONE {
                !self.g.conflict(from, to, cj, nj)
            } else {
                cj == to || !self.g.conflict(from, to, cj, cj)
            }
        })
    }

    /// Whether a move `here`→`v` closes a cycle of robots each moving into the next one's node:
    /// the robot on `v` moves on, the one on its next node too, and so on back to `here`.
    fn closes_cycle(&self, here: u32, mut v: u32) -> bool {
        for _ in 0..self.cur.len() {
            let k = self.occ_now[v as usize];
            if k == NONE || v == here {
                return false;
            }
            let w = self.next[k as usize];
            if w == here {
                return true;
            }
            if w == NONE || w == v {
                return false;
            }
            v = w;
        }
        false
    }

    /// The robot whose node robot `i` moves into, if any.
    fn enters(&self, i: usize) -> Option<usize> {
        let v = self.next[i];
        if v == NONE || v == self.cur[i] {
            return None;
        }
        let k = self.occ_now[v as usize];
        (k != NONE).then_some(k as usize)
    }

    /// Whether the configuration rotates a cycle of robots (each into the next one's node): a
    /// walk from robot to the robot whose node it enters that comes back on itself.
    fn rotates(&self) -> bool {
        // 0: not seen; 1: on the walk from the current robot; 2: leads to no cycle.
        let mut mark = vec![0u8; self.cur.len()];
        for s in 0..self.cur.len() {
            let mut i = s;
            loop {
                match mark[i] {
                    1 => return true,
                    2 => break,
                    _ => mark[i] = 1,
                }
                match self.enters(i) {
                    Some(k) => i = k,
                    None => break,
                }
            }
            let mut j = s;
            while mark[j] == 1 {
                mark[j] = 2;
                match self.enters(j) {
                    Some(k) => j = k,
                    None => break,
                }
            }
        }
        false
    }

    /// Every pair of moves of the configuration keeps the separation: the generator's checks
    /// made again, whole, so that no plan ever holds an unsafe step.
    fn valid(&self) -> bool {
        if self.acyclic && self.rotates() {
            return false;
        }
        if self.g.node_rule && self.blocks.is_none() && !self.next.contains(&NONE) {
            let fast = self.valid_by_nodes();
            debug_assert_eq!(fast, self.valid_by_scan());
            return fast;
        }
        self.valid_by_scan()
    }

    /// [`Self::valid`] under MAPF's rule ([`Graph::node_rule`]) without blocks: every robot on a
    /// node of its own now and next, and no two trading places (the pairs the scan finds in
    /// conflict, found in one pass over the robots).
    fn valid_by_nodes(&self) -> bool {
        (0..self.cur.len()).all(|i| {
            let (a0, a1) = (self.cur[i], self.next[i]);
            let j = self.occ_now[a1 as usize];
            self.occ_now[a0 as usize] == i as u32
                && self.occ_next[a1 as usize] == i as u32
                && (j == NONE || j == i as u32 || self.next[j as usize] != a0)
        })
    }

    /// [`Self::valid`] by asking, for every robot, every robot within reach.
    fn valid_by_scan(&self) -> bool {
        (0..self.cur.len()).all(|i| {
            let (a0, a1) = (self.cur[i], self.next[i]);
            (self.soft || self.clear_of_blocks(a0, a1))
                && self.g.around(a0, |w| {
                    let j = self.occ_now[w as usize];
                    j == NONE
                        || j as usize <= i
                        || !self
                            .g
                            .conflict(a0, a1, self.cur[j as usize], self.next[j as usize])
                })
        })
    }
}
