//! Repairing a whole plan the blocks cut (beyond the paper; issue 9, session 10). A whole plan
//! searched among blocks is checked against them only up to the table's horizon when it is made;
//! its later steps were planned as if there were no blocks. As the table comes to see them, a
//! block's lane crosses a few robots' moves there (Berlin_1_256 × 1,000 among 100 blocks at
//! separation 1.0: the 522-step plan made at the first step was cut at step 57 by nine robots'
//! moves at its step 64, the first past the table's first view). Before, the whole fleet was
//! then searched again from where it stood, and from mid-run, 1,000 robots at 1.0, those searches
//! failed on their budget seven times in a row, till the run's budget was gone. Here only the
//! robots the table cuts are planned again, each by space-time A* (`lns`'s, with the table's
//! moves) against every other robot's old path, which they keep. A robot that finds no path is
//! tried again after the others (one of them may have stood in its way), and when that fails
//! too, the robots near it at the step it was cut join it, each planned again in turn, and then
//! the robots its late rejoins met further on (session 11): late, its followers must be too.

use std::time::Instant;

use super::graph::Graph;
use super::lns::{self, AmongBlocks, Refine};
use super::reserve::Reservations;
use super::seen::Seen;
use super::table::BlockTable;
use crate::workspace::Node;

/// Steps a repaired path may end after the old plan's end (the others' rests up to the new
/// end are then checked, and repaired in turn: [`repair`]).
pub(crate) const SLACK: usize = 32;
/// Cells around a robot that found no path within which the others join it, at the step it was
/// first cut.
const AROUND: u32 = 5;
/// Robots that may join one that found no path.
const JOIN: usize = 12;
/// Robots met by late rejoins that may join it as well ([`Ctx::replan_with_blockers`]).
const BLOCKERS: usize = 12;
/// Rounds of robots met by late rejoins at most.
const BLOCKER_ROUNDS: usize = 4;

/// The robots of `plan` (from where the fleet stands now, to every robot home) with a move
/// over its first steps the table does not allow (on its rest on its goal, a stay a block's
/// sweep cuts: [`allowed_on`]), each with the first such step.
pub(crate) fn cut_robots(
    plan: &[Vec<Node>],
    goals: &[u32],
    table: &BlockTable,
) -> Vec<(u32, usize)> {
    let h = (plan.len() - 1).min(table.horizon());
    let blocks = AmongBlocks {
        table,
        rest_until: plan.len() - 1,
    };
    (0..plan[0].len())
        .filter_map(|i| {
            let end = lns::robot_path(plan, i, goals[i]).len() - 1;
            (1..=h)
                .find(|&s| {
                    let (u, v) = (plan[s - 1][i] as u32, plan[s][i] as u32);
                    !allowed_on(blocks, s as u32 - 1, (u, v), end)
                })
                .map(|s| (i as u32, s))
        })
        .collect()
}

/// Whether the table allows a robot's move `u`→`v` over the plan's step `t` → `t + 1`, its
/// path's last step being `end`: past it (its rest on its goal) the stay must also keep clear of
/// every block's sweep, as the refinement asks of a rest ([`AmongBlocks::rest_from`]). The
/// any-move the table allows a robot it has trapped lets the others still be planned; on a rest
/// it would let a repaired plan rest a robot into a hit.
fn allowed_on(blocks: AmongBlocks<'_>, t: u32, (u, v): (u32, u32), end: usize) -> bool {
    if t as usize >= end {
        blocks.allows_rest(t, v)
    } else {
        blocks.allows(t, u, v)
    }
}

/// `plan` with the robots the table cuts planned again against the others, or `None` when
/// some robot cut within `keep` steps found no path within `budget` (A* expansions in all, and
/// a wall-clock stop); with the expansions spent.
pub(crate) fn repair(
    g: &Graph<'_>,
    dist: &[Vec<u32>],
    goals: &[u32],
    plan: &[Vec<Node>],
    table: &BlockTable,
    (budget, keep): (Refine, usize),
) -> (Option<Vec<Vec<Node>>>, u64) {
    // A repaired path may end later than the plan did, so the others' rests on their goals
    // now count up to its new end: the robots they leave cut are repaired in turn.
    let (mut c, mut spent) = repair_once(g, dist, goals, plan, table, (budget, keep));
    for _ in 1..ROUNDS {
        let Some(p) = c.as_ref() else { break };
        if p.len() == plan.len() || cut_robots(p, goals, table).iter().all(|&(_, s)| s > keep) {
            break;
        }
        let left = Refine {
            expansions: budget.expansions.saturating_sub(spent),
            ..budget
        };
        let (again, n) = repair_once(g, dist, goals, p, table, (left, keep));
        spent += n;
        c = again;
    }
    (c, spent)
}

/// Rounds of [`repair`] at most.
const ROUNDS: usize = 3;

/// One round of [`repair`].
fn repair_once(
    g: &Graph<'_>,
    dist: &[Vec<u32>],
    goals: &[u32],
    plan: &[Vec<Node>],
    table: &BlockTable,
    (budget, keep): (Refine, usize),
) -> (Option<Vec<Vec<Node>>>, u64) {
    let end = plan.len() - 1;
    let home = |c: &[Node]| c.iter().zip(goals).all(|(&v, &goal)| v as u32 == goal);
    if end == 0 || !home(&plan[end]) {
        return (None, 0);
    }
    let cut = cut_robots(plan, goals, table);
    if cut.is_empty() {
        return (None, 0);
    }
    let limit = end + SLACK;
    let blocks = AmongBlocks {
        table,
        rest_until: limit,
    };
    let mut res = lns::plan_table(g, plan, goals);
    let mut ctx = Ctx {
        dist,
        goals,
        blocks,
        limit: limit as u64,
        seen: Seen::new(g.ws.len()),
        spent: 0,
        budget,
        blockers: Vec::new(),
    };
    // The robot cut soonest first: it has the fewest steps left to leave the blocks' way.
    let mut order = cut.clone();
    order.sort_by_key(|&(i, s)| (s, i));
    let mut order: Vec<u32> = order.into_iter().map(|(i, _)| i).collect();
    let mut replanned = order.clone();
    while !order.is_empty() {
        let later: Vec<u32> = order
            .iter()
            .copied()
            .filter(|&i| !ctx.replan(&mut res, i))
            .collect();
        if later.is_empty() {
            break;
        }
        if later.len() == order.len() {
            // No pass brought one more robot through: the robots around the first that found
            // no path, where it was cut, are planned again with it.
            let i = later[0];
            let at = cut.iter().find(|c| c.0 == i).map_or(1, |c| c.1);
            let near = around(g, plan, i, at, &replanned);
            // A robot cut only further ahead than `keep` steps keeps its old path (the others
            // were planned around it): the repair is tried again when its cut comes nearer, with
            // the table seeing further and the robots around it elsewhere.
            // (Asked once: a second search after one that succeeded was work thrown away, and
            // could fail a repair that had succeeded.)
            let mut joined = !near.is_empty() && ctx.replan_with(&mut res, i, &near);
            let mut near = near;
            // Before it fails the repair: the robots its late rejoins met join it as well.
            if !joined && at <= keep {
                (joined, near) = ctx.replan_with_blockers(&mut res, i, around(g, plan, i, at, &[]));
            }
            if joined {
                for j in near {
                    if !replanned.contains(&j) {
                        replanned.push(j);
                    }
                }
            } else if at > keep {
                replanned.retain(|&j| j != i);
            } else {
                return (None, ctx.spent);
            }
            order = later[1..].to_vec();
        } else {
            order = later;
        }
        if ctx.out() {
            return (None, ctx.spent);
        }
    }
    let configs = lns::configs(&res);
    let ok = home(configs.last().expect("a plan has steps"))
        && replanned.iter().all(|&i| keeps(&res, i, blocks));
    // Robots kept on their old paths may still be cut beyond `keep` (tolerated above, repaired
    // when the cut comes nearer), so the whole check here is between the robots only.
    debug_assert!(!ok || lns::valid(&res, None));
    (ok.then_some(configs), ctx.spent)
}

/// What the repair's searches share.
struct Ctx<'a, 't> {
    dist: &'a [Vec<u32>],
    goals: &'a [u32],
    blocks: AmongBlocks<'t>,
    limit: u64,
    seen: Seen,
    spent: u64,
    budget: Refine,
    /// Robots whose paths a late rejoin of robot `.0` met (`.1`), as the detours found them:
    /// the ones that may have to be late too.
    blockers: Vec<(u32, u32)>,
}

impl Ctx<'_, '_> {
    /// Whether the budget is spent or the stop has come.
    fn out(&self) -> bool {
        self.spent >= self.budget.expansions
            || self.budget.stop.is_some_and(|d| Instant::now() >= d)
    }

    /// Robot `i` planned again against every robot in `res` ([`Self::mend`]); whether it found
    /// a path (else its old one is kept).
    fn replan(&mut self, res: &mut Reservations<'_>, i: u32) -> bool {
        let old = res.remove(i);
        let mended = self
            .mend(res, i, old.clone())
            .or_else(|| self.whole(res, i, old[0]));
        let found = mended.is_some();
        res.insert(i, mended.unwrap_or(old));
        found
    }

    /// Robot `i` (out of `res`) planned again whole from `start`, to rest on its goal, against
    /// every robot in `res` (the refinement's space-time A*): where no detour rejoins its path.
    fn whole(&mut self, res: &Reservations<'_>, i: u32, start: u32) -> Option<Vec<u32>> {
        if self.out() {
            return None;
        }
        let left = (self.budget.expansions - self.spent).min(lns::SEARCH_EXPANSIONS);
        let (path, n) = lns::space_time_astar(
            res,
            self.dist,
            (i, (0, start), self.goals[i as usize]),
            self.limit,
            left,
            Some(self.blocks),
            &mut self.seen,
        );
        self.spent += n;
        path
    }

    /// Robot `i`'s `path` (`i` out of `res`) mended where the table cuts it or it conflicts
    /// with a robot in `res`, by detours that leave it a few steps before and rejoin it a few
    /// steps after, on time or late ([`detour`]), the shortest window first, one cut after
    /// another; `None` when a cut finds no detour.
    fn mend(&mut self, res: &Reservations<'_>, i: u32, mut path: Vec<u32>) -> Option<Vec<u32>> {
        let horizon = self.blocks.table.horizon();
        let len = res.paths.iter().map(Vec::len).max().unwrap_or(1);
        let mut mended_to = 0;
        while let Some(s) = first_cut(res, i, &path, len.max(horizon + 1), self.blocks) {
            // A detour mends its cut (each new move checked): a cut no later than the last one
            // mended is one the detour's rules let through (a rest on the goal that a block's
            // sweep cuts, which the detour may take): stop, rather than find the same path
            // again until the budget is spent (review of gate).
            if s <= mended_to {
                return None;
            }
            mended_to = s;
            let mut mended = None;
            for &(before, after) in &WINDOWS {
                if self.out() {
                    return None;
                }
                let t0 = s.saturating_sub(before);
                let left = (self.budget.expansions - self.spent).min(DETOUR_EXPANSIONS);
                let window = within_view((t0, s, s + after), horizon);
                let (d, n) = detour(
                    res,
                    i,
                    &path,
                    window,
                    self.blocks,
                    (left, self.limit),
                    &mut self.blockers,
                );
                self.spent += n;
                if d.is_some() {
                    mended = d;
                    break;
                }
            }
            path = mended?;
        }
        Some(path)
    }

    /// Robot `i` planned again with the robots `near` it where it was cut and, when that fails,
    /// with the robots its late rejoins met as well (and theirs in turn, [`BLOCKER_ROUNDS`]
    /// times at most): where the blocks make it late, the robots following its path close
    /// behind must be late too (Berlin_1_256 × 1,000 among 100 blocks at 1.0, step 101: robot
    /// 639, cut 8 steps ahead in open ground, could rejoin its path only 2 steps late, and
    /// late it met a robot 39 steps on that was not within [`AROUND`] cells of the cut; the
    /// repair failed, and two whole searches from mid-run took half the run's time). Whether
    /// all were planned, with the robots planned with it.
    fn replan_with_blockers(
        &mut self,
        res: &mut Reservations<'_>,
        i: u32,
        mut near: Vec<u32>,
    ) -> (bool, Vec<u32>) {
        let mut from: Vec<u32> = vec![i];
        for _ in 0..BLOCKER_ROUNDS {
            let more: Vec<u32> = self
                .blockers
                .iter()
                .filter(|&&(r, b)| from.contains(&r) && b != i && !near.contains(&b))
                .map(|&(_, b)| b)
                .collect();
            let before = near.len();
            for b in more {
                if !near.contains(&b) && near.len() < JOIN + BLOCKERS {
                    near.push(b);
                }
            }
            if near.len() == before || self.out() {
                break;
            }
            self.blockers.clear();
            if self.replan_with(res, i, &near) {
                return (true, near);
            }
            from = std::iter::once(i).chain(near.iter().copied()).collect();
        }
        (false, near)
    }

    /// Robot `i` and the robots `near` taken out and mended in turn, `i` first (each against
    /// the robots in `res`, those mended before it among them); whether all were (else every
    /// old path is put back).
    fn replan_with(&mut self, res: &mut Reservations<'_>, i: u32, near: &[u32]) -> bool {
        let set: Vec<u32> = std::iter::once(i).chain(near.iter().copied()).collect();
        let old: Vec<Vec<u32>> = set.iter().map(|&j| res.remove(j)).collect();
        let mut done = 0;
        for (k, &j) in set.iter().enumerate() {
            let mended = self
                .mend(res, j, old[k].clone())
                .or_else(|| self.whole(res, j, old[k][0]));
            match mended {
                Some(p) => res.insert(j, p),
                None => break,
            }
            done += 1;
        }
        if done < set.len() {
            for &j in &set[..done] {
                res.remove(j);
            }
            for (k, &j) in set.iter().enumerate() {
                res.insert(j, old[k].clone());
            }
            return false;
        }
        true
    }
}

/// The robots within [`AROUND`] cells (Chebyshev) of robot `i` at step `at` of `plan`, not yet
/// replanned, nearest first, at most [`JOIN`].
fn around(g: &Graph<'_>, plan: &[Vec<Node>], i: u32, at: usize, done: &[u32]) -> Vec<u32> {
    let c = &plan[at.min(plan.len() - 1)];
    let nx = g.ws.nx as i64;
    let xy = |v: Node| (v as i64 % nx, v as i64 / nx);
    let (x, y) = xy(c[i as usize]);
    let mut near: Vec<(i64, u32)> = c
        .iter()
        .enumerate()
        .filter(|&(j, _)| j as u32 != i && !done.contains(&(j as u32)))
        .filter_map(|(j, &v)| {
            let (a, b) = xy(v);
            let d = (a - x).abs().max((b - y).abs());
            (d <= AROUND as i64).then_some((d, j as u32))
        })
        .collect();
    near.sort_unstable();
    near.into_iter().take(JOIN).map(|(_, j)| j).collect()
}

/// Whether robot `i`'s path keeps the rule with every other robot in `res` and the table's
/// moves at every step up to the last of any path (its rest on the goal too): what its A*
/// asked of it, checked once more (the others' paths are the old plan's, checked when made).
fn keeps(res: &Reservations<'_>, i: u32, blocks: AmongBlocks<'_>) -> bool {
    let len = res.paths.iter().map(Vec::len).max().unwrap_or(1) as u32;
    let end = res.paths[i as usize].len() - 1;
    let g = res.g;
    (0..len.saturating_sub(1)).all(|t| {
        let (u, v) = (res.node(i, t), res.node(i, t + 1));
        (u == v || g.neighbors(u).contains(&v))
            && allowed_on(blocks, t, (u, v), end)
            && res.move_ok(i, t, u, v)
    })
}

/// The robot that robot `i`'s `rest` (the rest of its path, its first node at `step`) first
/// meets, noted in `met` as `(i, robot)` once.
fn note_met(
    res: &Reservations<'_>,
    i: u32,
    (rest, step): (&[u32], usize),
    met: &mut Vec<(u32, u32)>,
) {
    let g = res.g;
    let len = res.paths.iter().map(Vec::len).max().unwrap_or(1);
    let at = |s: usize| rest[s.min(rest.len() - 1)];
    let Some(s) = (0..len.saturating_sub(step))
        .find(|&s| !res.move_ok(i, (step + s) as u32, at(s), at(s + 1)))
    else {
        return;
    };
    let (t, u, v) = ((step + s) as u32, at(s), at(s + 1));
    let mut who = res.who(v, t + 1);
    if who == u32::MAX || who == i {
        who = u32::MAX;
        g.around(u, |w| {
            let j = res.who(w, t);
            let hit = j != u32::MAX && j != i && g.conflict(u, v, w, res.node(j, t + 1));
            if hit {
                who = j;
            }
            !hit
        });
    }
    if who != u32::MAX && !met.contains(&(i, who)) {
        met.push((i, who));
    }
}

/// (Steps before, steps after) a cut within which a detour is searched, shortest first.
const WINDOWS: [(usize, usize); 5] = [(2, 4), (4, 8), (8, 16), (16, 32), (32, 48)];
/// The window of a detour from step `t0` for a cut at step `s` rejoining at step `k`: (`t0`,
/// the step it rejoins at, the latest step it may come back, up to `k - t0` steps late). A cut
/// the table sees keeps the detour's new steps within its view: they rejoin by the horizon. Past
/// it the table sees no block, and a detour that ran ahead of a block along its lane to the
/// horizon and turned back through it there was as short as one that stepped aside
/// (warehouse-10-20-10-2-1 × 200 among 20 blocks at 0.7: a robot fled so along an aisle, was
/// caught there fifty steps later with the block at its heels, and no repair nor whole search
/// could take it out; the safe plans meanwhile led another robot into the blocks).
fn within_view((t0, s, k): (usize, usize, usize), horizon: usize) -> (usize, usize, usize) {
    let late = k + (k - t0);
    if s >= horizon {
        return (t0, k, late);
    }
    let k = k.min(horizon);
    (t0, k, (k + (k - t0)).min(horizon))
}

/// Nodes one detour's A* may expand.
const DETOUR_EXPANSIONS: u64 = 4_000;

/// The first step (1: over the plan's first step) before `last` at which robot `i`'s `path`
/// (its rest on the goal too, past its end) makes a move the table does not allow, or one that
/// conflicts with a robot in `res`.
fn first_cut(
    res: &Reservations<'_>,
    i: u32,
    path: &[u32],
    last: usize,
    blocks: AmongBlocks<'_>,
) -> Option<usize> {
    let at = |t: usize| path[t.min(path.len() - 1)];
    (1..last).find(|&s| {
        let (t, u, v) = (s as u32 - 1, at(s - 1), at(s));
        !allowed_on(blocks, t, (u, v), path.len() - 1) || !res.move_ok(i, t, u, v)
    })
}

/// `path` without the stays on its last node at its end (the table's paths end where the
/// robot comes to rest for good).
fn lns_trim(mut p: Vec<u32>) -> Vec<u32> {
    while p.len() > 1 && p[p.len() - 1] == p[p.len() - 2] {
        p.pop();
    }
    p
}

/// Robot `i`'s `path` with a detour from its node at step `t0` that rejoins it at its node of
/// step `k`, on time or up to `k - t0` steps late, and follows the rest of it as late: every
/// move keeping the rule with every robot in `res` and one the table allows (space-time A* to
/// the rejoining node, the grid's Chebyshev distance as heuristic: no move goes further; the
/// late rest checked whole when reached), arriving by `limit`; `None` within `expansions`;
/// with the nodes expanded.
fn detour(
    res: &Reservations<'_>,
    i: u32,
    path: &[u32],
    (t0, k, latest): (usize, usize, usize),
    blocks: AmongBlocks<'_>,
    (expansions, limit): (u64, u64),
    met: &mut Vec<(u32, u32)>,
) -> (Option<Vec<u32>>, u64) {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let g = res.g;
    let at = |t: usize| path[t.min(path.len() - 1)];
    let end = path.len() - 1;
    let (from, to) = (at(t0), at(k));
    let nx = g.ws.nx as i64;
    let h = |v: u32| {
        let (a, b) = (v as i64 % nx, v as i64 / nx);
        let (c, d) = (to as i64 % nx, to as i64 / nx);
        (a - c).abs().max((b - d).abs()) as usize
    };
    let len = res.paths.iter().map(Vec::len).max().unwrap_or(1);
    // The rest of the path from step `k`, `late` steps late, keeps the rule up to the last
    // step of any path, its rest too (a cut by the table further on is mended next, after it).
    let rest_ok = |late: usize| {
        end.max(k) + late <= limit as usize
            && (k..len.max(end + 1)).all(|t| {
                let (u, v) = (at(t), at(t + 1));
                res.move_ok(i, (t + late) as u32, u, v)
            })
    };
    if t0 + h(from) > latest {
        return (None, 0);
    }
    let mut parent: super::reserve::FxMap<(usize, u32), u32> = Default::default();
    let mut open = BinaryHeap::new();
    parent.insert((t0, from), u32::MAX);
    // The least f first (the step of arrival), then the later step, then the node.
    open.push(Reverse(((t0 + h(from)).max(k), Reverse(t0), from)));
    let mut spent = 0;
    while let Some(Reverse((_, Reverse(t), v))) = open.pop() {
        if v == to && t >= k && !rest_ok(t - k) {
            note_met(res, i, (&path[k.min(end)..], t), met);
        } else if v == to && t >= k {
            let mut d = vec![v];
            let (mut s, mut w) = (t, v);
            while s > t0 {
                w = parent[&(s, w)];
                s -= 1;
                d.push(w);
            }
            d.reverse();
            let mut p: Vec<u32> = (0..t0).map(at).collect();
            p.extend(d);
            p.extend((k + 1..=end.max(k)).map(at));
            return (Some(lns_trim(p)), spent);
        }
        spent += 1;
        if spent >= expansions {
            break;
        }
        for &w in g.neighbors(v).iter().chain([v].iter()) {
            let f = (t + 1 + h(w)).max(k);
            if f > latest
                || parent.contains_key(&(t + 1, w))
                || !res.move_ok(i, t as u32, v, w)
                || !blocks.allows(t as u32, v, w)
            {
                continue;
            }
            parent.insert((t + 1, w), v);
            open.push(Reverse((f, Reverse(t + 1), w)));
        }
    }
    (None, spent)
}
