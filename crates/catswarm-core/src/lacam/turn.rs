//! Robots as wide as a cell (issue 10): a plan made under MAPF's rule, repaired toward fewer
//! follows round a turn before it is run at separation 1.0 by delays ([`super::delay`]).
//!
//! Every follow round a turn costs the delayed run a step, and that step runs down every queue
//! behind it (random-32-32-10 × 400 and den312d × 500: delayed plans 2.7–9.5 × the plan they
//! delay). So the plan is repaired first, as MAPF-LNS2 (Li et al., AAAI 2022) repairs the
//! collisions of a plan: a few robots at a time, drawn among those that follow or are followed
//! round a turn, are taken out and each planned again by space-time A* under MAPF's rule, a
//! follow round a turn costing [`TURN_COST`] steps more than its step; the new paths are kept
//! when their sum of costs plus that price for each follow round a turn left is no higher. The
//! plan stays one under MAPF's rule (every move is checked by it, and no move closes a cycle
//! of robots), so the delays run it as before.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::graph::Graph;
use super::reserve::{FxMap, Reservations};
use super::Plan;
use crate::workspace::Node;

const NONE: u32 = u32::MAX;

/// Steps of the sum of costs a follow round a turn is worth to the repair (random-32-32-10 ×
/// 400 random-1, 2 M expansions: delayed 23,263 at 1, 24,933 at 3).
const TURN_COST: u64 = 1;
/// A* expansions a repair may spend per robot (without a clock, the whole budget).
pub(super) const PER_ROBOT: u64 = 25_000;
/// Expansions per robot after which a repair that has removed less than a fiftieth of the
/// follows round a turn stops: on den312d × 500 2 M expansions removed 4% of 15,840, where on
/// random-32-32-10 × 400 they removed 74% of 4,197 (and den312d's search at 1.0 needs the time:
/// with a trial of 500 a robot its first plans at 1.0 came out 10% dearer under load).
const TRIAL_PER_ROBOT: u64 = 100;
/// Expansions per robot without a pair removed after which a repair stops (the few pairs left
/// on the small instances held the repair to its deadline: the search at 1.0 and the
/// refinement had that much less time).
const STALL_PER_ROBOT: u64 = 500;
/// Robots replanned together.
const SIZE: usize = 4;
/// Expansions one robot's search may take.
const SEARCH: u64 = 20_000;

/// What a repair may spend: A* expansions, and a clock.
#[derive(Debug, Clone, Copy)]
pub(super) struct Budget {
    pub expansions: u64,
    pub stop: Option<std::time::Instant>,
}

/// The repair's state: the table of every robot's path under MAPF's rule, the wider rule
/// `wide`, and each robot's count of the moves the wider rule refuses it.
struct Repair<'a, 'g> {
    table: Reservations<'g>,
    wide: &'a Graph<'a>,
    dist: &'a [Vec<u32>],
    goals: &'a [u32],
    bad: Vec<u32>,
    rng: ChaCha8Rng,
    spent: u64,
}

/// The robots that follow robot `i` round a turn, or that it follows so, in the table (MAPF's
/// rule): a robot leaving the node `i` enters sideways in the same step, or one entering the
/// node `i` leaves from another side. With axis moves these are the only pairs MAPF's rule
/// allows and the wider one (`wide`) refuses.
fn follows(
    table: &Reservations<'_>,
    wide: &Graph<'_>,
    i: u32,
    t: u32,
    (u, v): (u32, u32),
) -> [u32; 2] {
    let mut out = [NONE; 2];
    if u == v {
        return out;
    }
    let ahead = table.who(v, t);
    if ahead != NONE && ahead != i && wide.conflict(u, v, v, table.node(ahead, t + 1)) {
        out[0] = ahead;
    }
    let behind = table.who(u, t + 1);
    if behind != NONE && behind != i && wide.conflict(u, v, table.node(behind, t), u) {
        out[1] = behind;
    }
    out
}

/// The partners of robot `i`'s follows round a turn (one entry per step and partner), into `out`.
fn partners(table: &Reservations<'_>, wide: &Graph<'_>, i: u32, out: &mut Vec<u32>) {
    out.clear();
    let p = &table.paths[i as usize];
    for t in 0..p.len().saturating_sub(1) {
        let f = follows(table, wide, i, t as u32, (p[t], p[t + 1]));
        out.extend(f.iter().filter(|&&j| j != NONE));
    }
}

/// Whether robot `i`'s move `u`→`v` over step `t` closes a cycle of robots each entering the
/// next one's node (which the delays cannot run).
fn closes_cycle(table: &Reservations<'_>, i: u32, t: u32, (u, v): (u32, u32)) -> bool {
    let mut x = v;
    for _ in 0..table.paths.len() {
        let j = table.who(x, t);
        if j == NONE || j == i {
            return false;
        }
        let y = table.node(j, t + 1);
        if y == x {
            return false;
        }
        if y == u {
            return true;
        }
        x = y;
    }
    false
}

/// `plan` (valid under MAPF's rule and rotating no cycle, up to every robot's rest on `goals`)
/// repaired toward fewer follows round a turn, which the wider rule `wide` refuses, within
/// `budget` (`None` when its trial removed too few: then the plan is delayed as it is, and
/// the delays check one plan, not two: on den312d × 500 the check of a delayed plan takes
/// some 0.3 s); with the follows round a turn at the end and at the start.
pub(super) fn repair(
    narrow: &Graph<'_>,
    wide: &Graph<'_>,
    dist: &[Vec<u32>],
    goals: &[u32],
    plan: &[Vec<Node>],
    (seed, budget): (u64, Budget),
) -> (Option<Plan>, u64, u64) {
    let table = super::lns::plan_table(narrow, plan, goals);
    let n = goals.len();
    let mut buf = Vec::new();
    let bad: Vec<u32> = (0..n as u32)
        .map(|i| {
            partners(&table, wide, i, &mut buf);
            buf.len() as u32
        })
        .collect();
    let mut r = Repair {
        table,
        wide,
        dist,
        goals,
        bad,
        rng: ChaCha8Rng::seed_from_u64(seed),
        spent: 0,
    };
    r.rng.set_stream(11);
    let first = r.pairs();
    let (mut least, mut since) = (first, 0);
    while r.spent < budget.expansions {
        if budget.stop.is_some_and(|d| std::time::Instant::now() >= d) {
            break;
        }
        let pairs = r.pairs();
        if pairs < least {
            (least, since) = (pairs, r.spent);
        }
        if r.spent >= TRIAL_PER_ROBOT * n as u64 && pairs * 50 > first * 49 {
            return (None, pairs, first);
        }
        if r.spent - since > STALL_PER_ROBOT * n as u64 {
            break;
        }
        let Some(set) = r.draw() else {
            break;
        };
        r.round(set, budget.expansions);
    }
    (Some(super::lns::configs(&r.table)), r.pairs(), first)
}

impl Repair<'_, '_> {
    /// Follows round a turn, in all.
    fn pairs(&self) -> u64 {
        self.bad.iter().map(|&b| b as u64).sum::<u64>() / 2
    }

    /// A robot with a follow round a turn, drawn at random, with robots it shares them with (and
    /// theirs), up to [`SIZE`]; `None` when no robot has one.
    fn draw(&mut self) -> Option<Vec<u32>> {
        let with: Vec<u32> = (0..self.bad.len() as u32)
            .filter(|&i| self.bad[i as usize] > 0)
            .collect();
        let &first = with.choose(&mut self.rng)?;
        let mut set = vec![first];
        let mut buf = Vec::new();
        let mut k = 0;
        while set.len() < SIZE && k < set.len() {
            partners(&self.table, self.wide, set[k], &mut buf);
            buf.shuffle(&mut self.rng);
            for &j in &buf {
                if set.len() < SIZE && !set.contains(&j) {
                    set.push(j);
                }
            }
            k += 1;
        }
        Some(set)
    }

    /// Counts `set`'s follows round a turn into `bad` (`add`) or out of it: each robot's own, and
    /// one for each partner outside the set.
    fn book(&mut self, set: &[u32], add: bool) {
        let mut buf = Vec::new();
        for &i in set {
            partners(&self.table, self.wide, i, &mut buf);
            for &j in buf.iter().filter(|j| !set.contains(j)) {
                let b = &mut self.bad[j as usize];
                *b = if add { *b + 1 } else { *b - 1 };
            }
            self.bad[i as usize] = if add { buf.len() as u32 } else { 0 };
        }
    }

    /// The set's follows round a turn, each once.
    fn set_pairs(&self, set: &[u32]) -> u64 {
        let mut buf = Vec::new();
        let mut pairs = 0;
        for &i in set {
            partners(&self.table, self.wide, i, &mut buf);
            pairs += buf.iter().filter(|&&j| !set.contains(&j) || i < j).count() as u64;
        }
        pairs
    }

    /// Takes `set`'s paths out, plans each again, and keeps the new paths when their sum of
    /// costs plus [`TURN_COST`] a follow round a turn is no higher; whether kept.
    fn round(&mut self, mut set: Vec<u32>, budget: u64) -> bool {
        set.shuffle(&mut self.rng);
        let old_pairs = self.set_pairs(&set);
        self.book(&set, false);
        let (wide, dist, goals, spent) = (self.wide, self.dist, self.goals, &mut self.spent);
        let price = TURN_COST * old_pairs;
        let kept =
            super::lns::replan_set(&mut self.table, dist, &set, price, |t, i, start, limit| {
                let left = budget.saturating_sub(*spent).min(SEARCH);
                let at = (i, start, goals[i as usize]);
                let (found, n) = astar(t, wide, &dist[i as usize], at, limit, left);
                *spent += n;
                found
            })
            .is_some();
        self.book(&set, true);
        kept
    }
}

/// Robot `i`'s path from `start` at step 0 to rest on `goal`, under MAPF's rule against the
/// table, closing no cycle, of least arrival plus [`TURN_COST`] a follow round a turn (which the
/// wider rule `wide` refuses), that score at most `limit`; `d`: the distances to `goal`; with the
/// expansions spent.
fn astar(
    table: &Reservations<'_>,
    wide: &Graph<'_>,
    d: &[u32],
    (i, start, goal): (u32, u32, u32),
    limit: u64,
    expansions: u64,
) -> (Option<(Vec<u32>, u64)>, u64) {
    let free = table.free_from(i, goal);
    let limit = limit.min(u32::MAX as u64 / 2) as u32;
    if free > limit || d[start as usize] > limit {
        return (None, 0);
    }
    let h = |v: u32, t: u32| (t + d[v as usize]).max(free) - t;
    // (step, node) → (penalty so far, the node at the step before, closed).
    let mut seen: FxMap<u64, (u32, u32, bool)> = FxMap::default();
    let key = |t: u32, v: u32| (t as u64) << 32 | v as u64;
    // (score bound, later step first, node, step).
    let mut open: BinaryHeap<Reverse<(u32, Reverse<u32>, u32)>> = BinaryHeap::new();
    seen.insert(key(0, start), (0, NONE, false));
    open.push(Reverse((h(start, 0), Reverse(0), start)));
    let mut spent = 0;
    while let Some(Reverse((f, Reverse(t), v))) = open.pop() {
        let (pen, _, closed) = seen[&key(t, v)];
        if closed || f != t + pen + h(v, t) {
            continue;
        }
        seen.get_mut(&key(t, v)).expect("reached").2 = true;
        spent += 1;
        if v == goal && t >= free {
            let mut path = vec![0; t as usize + 1];
            let (mut s, mut x) = (t, v);
            loop {
                path[s as usize] = x;
                let p = seen[&key(s, x)].1;
                if p == NONE {
                    break;
                }
                (s, x) = (s - 1, p);
            }
            return (Some((path, (t + pen) as u64)), spent);
        }
        if spent >= expansions {
            break;
        }
        for &w in table.g.neighbors(v).iter().chain([v].iter()) {
            if !table.move_ok(i, t, v, w) || closes_cycle(table, i, t, (v, w)) {
                continue;
            }
            let turns = follows(table, wide, i, t, (v, w));
            let p = pen + TURN_COST as u32 * turns.iter().filter(|&&j| j != NONE).count() as u32;
            let fw = t + 1 + p + h(w, t + 1);
            if fw > limit {
                continue;
            }
            let e = seen.entry(key(t + 1, w)).or_insert((u32::MAX, NONE, false));
            if !e.2 && p < e.0 {
                *e = (p, v, false);
                open.push(Reverse((fw, Reverse(t + 1), w)));
            }
        }
    }
    (None, spent)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lacam::{cost, Fleet, Outcome};
    use crate::scenario::{Format, Scenario, Source};
    use crate::workspace::Workspace;

    /// The first `robots` agents of `{map}-{scen}.scen` at separation 1.0, four moves; the files
    /// from `dir`.
    fn mapf(dir: &str, map: &str, scen: &str, robots: usize) -> Scenario {
        let text = format!(
            "seed = 1\n[workspace]\nmap = \"{map}.map\"\n[robots_from_scen]\n\
             file = \"{map}-{scen}.scen\"\ncount = {robots}\n\
             [sim]\nmoves = 4\nrobot_separation = 1.0\nmethod = \"catswarm\"\n"
        );
        let src = Source {
            path: "turn.toml",
            stem: "turn",
            text: &text,
            format: Format::Toml,
        };
        Scenario::load(src, &mut |name: &str| {
            let p = format!("{dir}/{name}");
            std::fs::read_to_string(&p)
                .map(|t| (p.clone(), t))
                .map_err(|e| e.to_string())
        })
        .expect("a scenario")
    }

    /// The nodes of the robots' starts and goals.
    fn ends(ws: &Workspace, sc: &Scenario) -> (Vec<Node>, Vec<Node>) {
        let at = |p| ws.node_at(p).expect("on a node");
        (
            sc.robots.iter().map(|r| at(r.start)).collect(),
            sc.robots.iter().map(|r| at(r.goal)).collect(),
        )
    }

    /// The first plan under MAPF's rule rotating no cycle (what [`super::super::delay`] runs).
    fn narrow_plan(wide: &Fleet<'_>, starts: &[Node]) -> Plan {
        let b = crate::lacam::Budget {
            robot_moves: 50_000_000,
            retries: 0,
            deadline: None,
        };
        match wide
            .narrow()
            .solve_first(starts, 1, b, (None, None), &mut None)
            .0
        {
            Outcome::Solved(p) => p,
            o => panic!("{o:?}"),
        }
    }

    /// On random-32-32-10 × 300 the plan under MAPF's rule has 1,708 follows round a turn;
    /// repaired with 300,000 expansions, 523, and it still keeps MAPF's rule; run by delays it
    /// is valid at 1.0 (checked whole), brings every robot home, and is 11,238 where the plan's
    /// own delayed run is 16,317 (asserted: below four fifths).
    #[test]
    fn a_plan_repaired_toward_fewer_follows_round_a_turn_runs_shorter_by_delays_at_separation_one()
    {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data");
        let sc = mapf(dir, "random-32-32-10", "random-1", 300);
        let ws = Workspace::for_scenario(&sc);
        let (starts, goals) = ends(&ws, &sc);
        let wide = Fleet::new(&ws, &goals, 1.0);
        let narrow = wide.narrow();
        let plan = narrow_plan(&wide, &starts);
        let g32: Vec<u32> = goals.iter().map(|&v| v as u32).collect();
        let budget = Budget {
            expansions: 300_000,
            stop: None,
        };
        let (fixed, left, first) = repair(&narrow.g, &wide.g, &wide.dist, &g32, &plan, (1, budget));
        let fixed = fixed.expect("the trial passed");
        assert!(first > 1_000, "{first}");
        assert!(left * 3 < first, "{first} -> {left}");
        let table = super::super::lns::plan_table(&narrow.g, &fixed, &g32);
        assert!(super::super::lns::valid(&table, None));
        let before = super::super::delay::delay(&wide.g, &plan).expect("a schedule");
        let after = super::super::delay::delay(&wide.g, &fixed).expect("a schedule");
        let wide_table = super::super::lns::plan_table(&wide.g, &after, &g32);
        assert!(super::super::lns::valid(&wide_table, None));
        assert_eq!(after[0], starts);
        assert_eq!(after.last(), Some(&goals));
        let (b, a) = (cost(&before, &goals), cost(&after, &goals));
        assert!(a * 10 < b * 8, "delayed {b}, repaired and delayed {a}");
    }
}
