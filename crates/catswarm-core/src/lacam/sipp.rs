//! The refinement's single-robot search over safe intervals (SIPP, Phillips & Likhachev 2011)
//! for robots as wide as a cell (issue 10, session 8): a state is a node and one of its safe
//! intervals (the steps no other robot stands on it), reached as early as possible, so a wait
//! of a hundred steps is one transition where the space-time A* ([`super::lns`]) expanded a
//! hundred (node, step) pairs. At separation 1.0 the first plans are 4–5 × the lower bound and
//! their robots wait long: the space-time A* hit its expansion cap on nearly every search there
//! (den312d × 500: 100 of 103 rounds; docs/benchmarks.md, "Session 8, wide").
//!
//! The contract's rule is kept exactly: a move is checked by the table ([`Reservations::move_ok`])
//! at the step it is made, a wait by the node's safe interval, the rest on the goal from
//! [`Reservations::free_from`]. Only where waits conflict by the node alone (axis moves at
//! separation 1.0; [`super::graph::Graph::waits_by_node`]): then the earliest arrival in an
//! interval is as good as any later one, so the path is as short as the space-time A*'s.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::reserve::{FxMap, Reservations};

const NONE: u32 = u32::MAX;
/// An interval open to the end of time.
const FOREVER: u32 = u32::MAX;

/// Each node's safe intervals for the robot searched, computed when first asked in a search
/// (stamped per search; kept from one search to the next so as not to allocate).
pub(super) struct Intervals {
    of: Vec<Vec<(u32, u32)>>,
    stamp: Vec<u32>,
    now: u32,
}

impl Intervals {
    pub fn new(nodes: usize) -> Intervals {
        Intervals {
            of: vec![Vec::new(); nodes],
            stamp: vec![0; nodes],
            now: 0,
        }
    }

    /// Forgets every node's intervals (the table has changed).
    fn begin(&mut self) {
        self.now = self.now.wrapping_add(1);
        if self.now == 0 {
            self.stamp.fill(0);
            self.now = 1;
        }
    }

    /// Node `v`'s safe intervals for robot `i`.
    fn of(&mut self, table: &Reservations<'_>, i: u32, v: u32) -> &[(u32, u32)] {
        if self.stamp[v as usize] != self.now {
            self.stamp[v as usize] = self.now;
            table.safe_intervals(i, v, &mut self.of[v as usize]);
        }
        &self.of[v as usize]
    }

    #[inline]
    fn get(&self, v: u32, x: usize) -> (u32, u32) {
        self.of[v as usize][x]
    }
}

/// One state reached: a node, the safe interval it lies in, the step it was reached and the
/// state it came from.
struct State {
    node: u32,
    /// The last step of the interval ([`FOREVER`] for the last one).
    end: u32,
    at: u32,
    parent: u32,
    closed: bool,
}

/// Robot `i`'s cheapest path from `start` at step 0 to rest on `goal` for good, arriving by step
/// `limit`, against every robot in `table` (as [`super::lns::space_time_astar`], over safe
/// intervals); `None` when there is none within `expansions` (counted as states expanded plus a
/// quarter of the moves checked, about the space-time A*'s unit of work); with what it spent.
pub(super) fn path(
    table: &Reservations<'_>,
    d: &[u32],
    (i, start, goal): (u32, u32, u32),
    limit: u64,
    expansions: u64,
    cache: &mut Intervals,
) -> (Option<Vec<u32>>, u64) {
    let free = table.free_from(i, goal);
    let limit = limit.min(FOREVER as u64 - 1) as u32;
    if free > limit || d[start as usize] > limit {
        return (None, 0);
    }
    cache.begin();
    let f = |v: u32, t: u32| (t + d[v as usize]).max(free);
    let mut states: Vec<State> = Vec::new();
    // (node, interval's first step) → the state.
    let mut index: FxMap<(u32, u32), u32> = FxMap::default();
    // (f, later step first, state).
    let mut open: BinaryHeap<Reverse<(u32, Reverse<u32>, u32)>> = BinaryHeap::new();
    let Some(&(s0, e0)) = cache.of(table, i, start).first().filter(|&&(s, _)| s == 0) else {
        return (None, 0);
    };
    states.push(State {
        node: start,
        end: e0,
        at: 0,
        parent: NONE,
        closed: false,
    });
    index.insert((start, s0), 0);
    open.push(Reverse((f(start, 0), Reverse(0), 0)));
    let (mut popped, mut checks) = (0u64, 0u64);
    while let Some(Reverse((_, Reverse(t), k))) = open.pop() {
        let (v, end) = (states[k as usize].node, states[k as usize].end);
        if states[k as usize].at != t || states[k as usize].closed {
            continue; // reached earlier since
        }
        states[k as usize].closed = true;
        popped += 1;
        if v == goal && end == FOREVER && t.max(free) <= limit {
            return (Some(unwind(&states, k, t.max(free))), popped + checks / 4);
        }
        if popped + checks / 4 >= expansions {
            break;
        }
        // Waits conflict only by the node: the robot may wait on `v` to its interval's end.
        let last = end.min(limit);
        for &w in table.g.neighbors(v) {
            let count = cache.of(table, i, w).len();
            for x in 0..count {
                let (ws, we) = cache.get(w, x);
                // Leave `v` at a step `s` in [t, last] to arrive at `s + 1` in [ws, we].
                let first = t.max(ws.saturating_sub(1));
                let final_ = last.min(we.saturating_sub(1));
                if ws > last.saturating_add(1) {
                    break;
                }
                if we == 0 {
                    continue;
                }
                let mut s = first;
                while s <= final_ && s as u64 + 1 + d[w as usize] as u64 <= limit as u64 {
                    checks += 1;
                    if table.move_ok(i, s, v, w) {
                        break;
                    }
                    s += 1;
                }
                let arrive = s + 1;
                if s > final_ || f(w, arrive) > limit {
                    continue;
                }
                let at = *index.entry((w, ws)).or_insert_with(|| {
                    states.push(State {
                        node: w,
                        end: we,
                        at: FOREVER,
                        parent: NONE,
                        closed: false,
                    });
                    states.len() as u32 - 1
                });
                let st = &mut states[at as usize];
                if arrive < st.at {
                    st.at = arrive;
                    st.parent = k;
                    open.push(Reverse((f(w, arrive), Reverse(arrive), at)));
                }
            }
        }
    }
    (None, popped + checks / 4)
}

/// The path to state `k`, one node per step from step 0, waiting on the goal up to `arrive`.
fn unwind(states: &[State], mut k: u32, arrive: u32) -> Vec<u32> {
    let mut path = vec![0; arrive as usize + 1];
    let mut upto = arrive as usize;
    while k != NONE {
        let s = &states[k as usize];
        for slot in &mut path[s.at as usize..=upto] {
            *slot = s.node;
        }
        upto = (s.at as usize).saturating_sub(1);
        k = s.parent;
    }
    path
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lacam::graph::Graph;
    use crate::lacam::lns::{plan_table, space_time_astar};
    use crate::lacam::reserve::tests::joint_plan;
    use crate::lacam::seen::Seen;
    use crate::workspace::{Node, Workspace};

    /// A joint plan at separation 1.0 of `k` robots spread over the paper's grid (4 moves),
    /// each bound for the free node `shift` places on, with its goals (the plan's last step).
    fn plan_at_one(ws: &Workspace, k: usize, shift: usize) -> (Vec<u32>, Vec<Vec<Node>>) {
        let (_, plan) = joint_plan(ws, k, shift, 1.0);
        let goals = plan.last().expect("a plan has steps");
        (goals.iter().map(|&v| v as u32).collect(), plan)
    }

    /// Replanning each robot of a plan at separation 1.0 against all the others, the search over
    /// safe intervals finds a path exactly as short as the space-time A*'s, that keeps the
    /// contract's rule with every other robot at every step and rests on the goal only from
    /// where the table allows; some of them wait on the way, and some come out shorter than the
    /// plan's own.
    #[test]
    fn safe_intervals_find_paths_as_short_as_space_time_astar_that_keep_the_rule_at_separation_1() {
        let ws = Workspace::with_moves(&crate::Scenario::paper().world, 4);
        let g = Graph::new(&ws, 1.0);
        assert!(g.straight_only && g.waits_by_node());
        assert!(!Graph::new(
            &Workspace::with_moves(&crate::Scenario::paper().world, 8),
            1.0
        )
        .waits_by_node());
        let (goals, plan) = plan_at_one(&ws, 60, 13);
        let k = goals.len();
        let mut table = plan_table(&g, &plan, &goals);
        let dist: Vec<Vec<u32>> = goals.iter().map(|&v| g.distances(v)).collect();
        let (mut seen, mut cache) = (Seen::new(ws.len()), Intervals::new(ws.len()));
        let (mut waited, mut shorter) = (0, 0);
        for i in 0..k as u32 {
            let old = table.remove(i);
            let (start, goal) = (old[0], goals[i as usize]);
            let limit = old.len() as u64 + 20;
            let at = (i, (0, start), goal);
            let (a, _) = space_time_astar(&table, &dist, at, limit, u64::MAX, None, &mut seen);
            let d = &dist[i as usize];
            let (p, _) = path(&table, d, (i, start, goal), limit, u64::MAX, &mut cache);
            let (a, p) = (a.expect("A* path"), p.expect("SIPP path"));
            assert_eq!(p.len(), a.len(), "robot {i}");
            assert_eq!((p[0], p[p.len() - 1]), (start, goal));
            for t in 0..p.len() - 1 {
                let (u, v) = (p[t], p[t + 1]);
                assert!(u == v || g.neighbors(u).contains(&v), "robot {i} step {t}");
                assert!(
                    table.move_ok(i, t as u32, u, v),
                    "robot {i} step {t}: {u}->{v}"
                );
            }
            assert!(p.len() as u32 > table.free_from(i, goal));
            waited += p.windows(2).any(|w| w[0] == w[1] && w[0] != goal) as usize;
            shorter += (p.len() < old.len()) as usize;
            table.insert(i, old);
        }
        assert!(
            waited >= 3 && shorter >= 3,
            "{waited} waited, {shorter} shorter"
        );
    }

    /// A node's safe intervals are the runs of steps between other robots' visits, the last
    /// one open unless a robot rests there for good.
    #[test]
    fn safe_intervals_are_the_runs_between_other_robots_visits() {
        let ws = Workspace::with_moves(&crate::Scenario::paper().world, 4);
        let g = Graph::new(&ws, 1.0);
        let v = (0..ws.len() as u32)
            .find(|&v| g.neighbors(v).len() >= 2)
            .unwrap();
        let (a, b) = (g.neighbors(v)[0], g.neighbors(v)[1]);
        let mut table = Reservations::new(&g, 3);
        // Robot 0 passes v at step 2, robot 1 at steps 5-6, robot 2 rests there from step 9.
        table.insert(0, vec![a, a, v, b]);
        table.insert(1, vec![b, b, b, b, b, v, v, a]);
        table.insert(2, vec![a, a, a, a, a, a, a, a, a, v]);
        let mut out = Vec::new();
        table.safe_intervals(1, v, &mut out);
        assert_eq!(out, [(0, 1), (3, 8)]);
        table.remove(2);
        table.safe_intervals(1, v, &mut out);
        assert_eq!(out, [(0, 1), (3, u32::MAX)]);
        table.safe_intervals(0, v, &mut out);
        assert_eq!(out, [(0, 4), (7, u32::MAX)]);
    }
}
