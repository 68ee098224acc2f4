//! A time-indexed reservation table of the robots' paths, for replanning a few of them against
//! the others ([`super::lns`]): who stands on a node at a step, and whether a move or resting on
//! a goal keeps the contract's rule ([`Graph::conflict`]) with every other robot. At separation
//! 0.7 with axis moves the rule is the grid's (no shared node, no swap) and the move test asks
//! two cells; otherwise every robot within [`Graph::reach`] is asked, so the table is exact at
//! separation 1.0 (following only straight on) and with diagonal moves too.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use super::graph::Graph;

const NONE: u32 = u32::MAX;
/// Grids up to this many nodes keep the table dense (32 × 32: 1,024; warehouse-10-20-10-2-1:
/// 10,143; den312d: 5,265; Berlin_1_256's 65,536 would take 130 MB for 500 steps).
const DENSE_NODES: usize = 16_384;

/// A multiplicative hash for the table's `u64` keys (std's SipHash is several times slower, and
/// the keys are no attacker's).
#[derive(Default)]
pub(crate) struct Fx(u64);

impl Hasher for Fx {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

pub(crate) type FxMap<K, V> = HashMap<K, V, BuildHasherDefault<Fx>>;

/// Every robot's path (node at each step; it rests on the last from then on), indexed by time.
pub(crate) struct Reservations<'g> {
    pub g: &'g Graph<'g>,
    pub paths: Vec<Vec<u32>>,
    /// Who is where at the steps before their paths end: `(step << 32) | node` → robot.
    at: FxMap<u64, u32>,
    /// The same as a dense array `step * nodes + node` (grown as paths grow), when the grid is
    /// small enough: several times faster than the map.
    dense: Option<Vec<u32>>,
    /// Per node: the robot whose path ends there (it rests there from then on).
    parked: Vec<u32>,
    /// Per node: the step from which that robot rests there (beside `parked`, so that
    /// [`Self::who`] need not read the robot's path).
    parked_from: Vec<u32>,
    /// Per node: (step, robot) of every visit before a path's end.
    visits: Vec<Vec<(u32, u32)>>,
    /// The rule is the grid's: a move conflicts only by a shared node or a swap.
    grid_rule: bool,
}

#[inline]
fn key(t: u32, v: u32) -> u64 {
    ((t as u64) << 32) | v as u64
}

impl<'g> Reservations<'g> {
    /// The table of `paths` (none in it yet when empty).
    pub fn new(g: &'g Graph<'g>, robots: usize) -> Reservations<'g> {
        Reservations {
            g,
            paths: vec![Vec::new(); robots],
            at: FxMap::default(),
            dense: (g.ws.len() <= DENSE_NODES).then(Vec::new),
            parked: vec![NONE; g.ws.len()],
            parked_from: vec![NONE; g.ws.len()],
            visits: vec![Vec::new(); g.ws.len()],
            grid_rule: g.node_rule,
        }
    }

    /// Books robot `i` on `path` (its old path must have been taken out).
    pub fn insert(&mut self, i: u32, path: Vec<u32>) {
        let last = path.len() - 1;
        let nodes = self.g.ws.len();
        if let Some(d) = self.dense.as_mut() {
            if d.len() < last * nodes {
                d.resize(last * nodes, NONE);
            }
        }
        for (t, &v) in path[..last].iter().enumerate() {
            match self.dense.as_mut() {
                Some(d) => d[t * nodes + v as usize] = i,
                None => {
                    self.at.insert(key(t as u32, v), i);
                }
            }
            self.visits[v as usize].push((t as u32, i));
        }
        self.parked[path[last] as usize] = i;
        self.parked_from[path[last] as usize] = last as u32;
        self.paths[i as usize] = path;
    }

    /// Takes robot `i`'s path out of the table, and returns it.
    pub fn remove(&mut self, i: u32) -> Vec<u32> {
        let path = std::mem::take(&mut self.paths[i as usize]);
        let last = path.len() - 1;
        let nodes = self.g.ws.len();
        for (t, &v) in path[..last].iter().enumerate() {
            match self.dense.as_mut() {
                Some(d) => d[t * nodes + v as usize] = NONE,
                None => {
                    self.at.remove(&key(t as u32, v));
                }
            }
            let list = &mut self.visits[v as usize];
            if let Some(k) = list.iter().position(|&e| e == (t as u32, i)) {
                list.swap_remove(k);
            }
        }
        self.parked[path[last] as usize] = NONE;
        self.parked_from[path[last] as usize] = NONE;
        path
    }

    /// The robot on node `v` at step `t`, if any. Always inlined: called from two searches
    /// (the space-time A* and [`super::sipp`]) the compiler stopped inlining it, and the A*
    /// took 35% more time at separation 1.0 with 8 moves.
    #[inline(always)]
    pub fn who(&self, v: u32, t: u32) -> u32 {
        let moving = match &self.dense {
            Some(d) => d
                .get(t as usize * self.g.ws.len() + v as usize)
                .copied()
                .unwrap_or(NONE),
            None => self.at.get(&key(t, v)).copied().unwrap_or(NONE),
        };
        if moving != NONE {
            return moving;
        }
        if t >= self.parked_from[v as usize] {
            self.parked[v as usize]
        } else {
            NONE
        }
    }

    /// Every visit (step, robot) to node `v` before a path's end, in no order.
    pub fn visits_of(&self, v: u32) -> &[(u32, u32)] {
        &self.visits[v as usize]
    }

    /// The robots that pass node `v` or rest there, each once.
    pub fn robots_through(&self, v: u32) -> Vec<u32> {
        let mut r: Vec<u32> = self.visits[v as usize].iter().map(|e| e.1).collect();
        if self.parked[v as usize] != NONE {
            r.push(self.parked[v as usize]);
        }
        r.sort_unstable();
        r.dedup();
        r
    }

    /// The safe intervals of node `v` for robot `i` ([`super::sipp`]): the maximal runs of
    /// steps (first, last; the last run open, `u32::MAX`, unless a robot rests there for good)
    /// at which no other robot stands on `v`, in order, into `out`.
    pub fn safe_intervals(&self, i: u32, v: u32, out: &mut Vec<(u32, u32)>) {
        let mut taken: Vec<u32> = self.visits[v as usize]
            .iter()
            .filter(|&&(_, j)| j != i)
            .map(|&(t, _)| t)
            .collect();
        taken.sort_unstable();
        out.clear();
        let parked = self.parked[v as usize];
        let until = if parked != NONE && parked != i {
            self.parked_from[v as usize]
        } else {
            u32::MAX
        };
        let mut from = 0u32;
        for t in taken.into_iter().filter(|&t| t < until) {
            if t > from {
                out.push((from, t - 1));
            }
            from = from.max(t + 1);
        }
        if until == u32::MAX {
            out.push((from, u32::MAX));
        } else if until > from {
            out.push((from, until - 1));
        }
    }

    /// Robot `j`'s node at step `t`.
    #[inline]
    pub fn node(&self, j: u32, t: u32) -> u32 {
        let p = &self.paths[j as usize];
        p[(t as usize).min(p.len() - 1)]
    }

    /// Whether robot `i`'s move `u`→`v` over step `t` (from `t` to `t + 1`) keeps the rule with
    /// every robot in the table.
    #[inline]
    pub fn move_ok(&self, i: u32, t: u32, u: u32, v: u32) -> bool {
        if self.grid_rule {
            let j = self.who(v, t + 1);
            if j != NONE && j != i {
                return false;
            }
            let k = self.who(v, t);
            return u == v || k == NONE || k == i || self.node(k, t + 1) != u;
        }
        if self.g.near < self.g.reach {
            // The robot ending on `v` (the one robot there at `t + 1`, wherever it came from),
            // then the few near enough to conflict otherwise ([`Graph::near`]): the same answer
            // as asking every robot within reach, in a third of the look-ups at separation 1.0.
            let j = self.who(v, t + 1);
            if j != NONE && j != i {
                return false;
            }
            return self.g.around_within(u, self.g.near, |w| {
                let j = self.who(w, t);
                j == NONE || j == i || !self.g.conflict(u, v, w, self.node(j, t + 1))
            });
        }
        self.g.around(u, |w| {
            let j = self.who(w, t);
            j == NONE || j == i || !self.g.conflict(u, v, w, self.node(j, t + 1))
        })
    }

    /// The first step from which robot `i` may rest on node `goal` for good: after the last
    /// step at which another robot's move conflicts with resting there; `u32::MAX` when a robot
    /// rests for good where that conflicts.
    pub fn free_from(&self, i: u32, goal: u32) -> u32 {
        if self.grid_rule {
            self.free_from_on_grid(i, goal)
        } else {
            self.free_from_within_reach(i, goal)
        }
    }

    /// [`Self::free_from`] under the grid's rule, where only the goal's own visits count:
    /// resting on `goal` over a step conflicts with another robot's move over it only when that
    /// robot starts or ends the step on `goal` (a shared node; a swap with a resting robot
    /// shares one too), so the rest may begin after every other robot's last visit. The same
    /// answer as asking every visit within reach (each calling the rule twice: a tenth of a
    /// refinement's instructions on random-32-32-10 × 200), from the goal's list alone.
    fn free_from_on_grid(&self, i: u32, goal: u32) -> u32 {
        let j = self.parked[goal as usize];
        if j != NONE && j != i {
            return u32::MAX;
        }
        self.visits[goal as usize]
            .iter()
            .filter(|&&(_, j)| j != i)
            .map(|&(t, _)| t + 1)
            .max()
            .unwrap_or(0)
    }

    /// [`Self::free_from`] by asking the rule about every visit within reach of the goal.
    fn free_from_within_reach(&self, i: u32, goal: u32) -> u32 {
        let mut from = 0u32;
        let ok = self.g.around(goal, |w| {
            let j = self.parked[w as usize];
            if j != NONE && j != i && self.g.conflict(goal, goal, w, w) {
                return false;
            }
            for &(t, j) in &self.visits[w as usize] {
                if j == i {
                    continue;
                }
                if self.g.conflict(goal, goal, w, self.node(j, t + 1)) {
                    from = from.max(t + 1);
                }
                if t > 0 && self.g.conflict(goal, goal, self.node(j, t - 1), w) {
                    from = from.max(t);
                }
            }
            true
        });
        if ok {
            from
        } else {
            u32::MAX
        }
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::lacam::{Budget, Outcome};
    use crate::workspace::{Node, Workspace};

    /// The paper's workspace on a grid of four moves.
    fn paper_grid() -> Workspace {
        Workspace::with_moves(&crate::Scenario::paper().world, 4)
    }

    /// The free nodes of `ws`, and a joint plan at separation `sep` of up to `robots` robots
    /// spread over them, each bound for the free node `shift` places on from its start (the
    /// refinement's tests in lacam/sipp.rs too).
    pub(in crate::lacam) fn joint_plan(
        ws: &Workspace,
        robots: usize,
        shift: usize,
        sep: f64,
    ) -> (Vec<usize>, Vec<Vec<Node>>) {
        let free: Vec<usize> = (0..ws.len()).filter(|&n| ws.free.data[n]).collect();
        let k = robots.min(free.len() / 3);
        let starts: Vec<usize> = (0..k).map(|i| free[i * free.len() / k]).collect();
        let goals: Vec<usize> = (0..k)
            .map(|i| free[(i * free.len() / k + shift) % free.len()])
            .collect();
        let budget = Budget {
            robot_moves: 4_000_000,
            retries: 0,
            deadline: None,
        };
        let (Outcome::Solved(plan), _) = crate::lacam::solve(ws, &starts, &goals, sep, 1, budget)
        else {
            panic!("no plan");
        };
        (free, plan)
    }

    /// The table of every robot's path in `plan` but robot `i`'s.
    fn all_but<'g>(g: &'g Graph<'g>, plan: &[Vec<Node>], i: u32) -> Reservations<'g> {
        let k = plan[0].len();
        let mut t = Reservations::new(g, k);
        for j in (0..k as u32).filter(|&j| j != i) {
            t.insert(j, plan.iter().map(|c| c[j as usize] as u32).collect());
        }
        t
    }

    /// The move check that asks the robot bound for the end node and then only the robots
    /// within [`Graph::near`] answers what asking every robot within reach does, for every move
    /// of every robot at every step of a joint plan at separation 1.0 (each robot taken out).
    #[test]
    fn the_near_move_check_answers_what_asking_every_robot_within_reach_does() {
        let ws = paper_grid();
        let (free, plan) = joint_plan(&ws, 40, 7, 1.0);
        let k = plan[0].len();
        let g = Graph::new(&ws, 1.0);
        assert!(g.near < g.reach && g.straight_only);
        let full = |t: &Reservations<'_>, i: u32, s: u32, u: u32, v: u32| {
            g.around(u, |w| {
                let j = t.who(w, s);
                j == NONE || j == i || !g.conflict(u, v, w, t.node(j, s + 1))
            })
        };
        let mut checked = 0;
        let mut refused = 0;
        for i in (0..k as u32).step_by(3) {
            let t = all_but(&g, &plan, i);
            for s in 0..plan.len() as u32 {
                for &u in &free {
                    let u = u as u32;
                    for &v in g.neighbors(u).iter().chain([&u]) {
                        let ok = t.move_ok(i, s, u, v);
                        assert_eq!(ok, full(&t, i, s, u, v), "robot {i} step {s}: {u}->{v}");
                        checked += 1;
                        refused += !ok as usize;
                    }
                }
            }
        }
        assert!(checked > 10_000 && refused > 1_000, "{checked} {refused}");
    }

    /// Under the grid's rule the rest on a goal may begin where asking every visit within reach
    /// says it may, for every robot (taken out) and every node of a joint plan at separation
    /// 0.7 with four moves, refused rests (`u32::MAX`) and late ones among them.
    #[test]
    fn the_rest_on_a_goal_under_the_grid_rule_begins_where_asking_every_visit_within_reach_says() {
        let ws = paper_grid();
        let (free, plan) = joint_plan(&ws, 60, 11, 0.7);
        let k = plan[0].len();
        let g = Graph::new(&ws, 0.7);
        let (mut late, mut refused) = (0, 0);
        for i in 0..k as u32 {
            let t = all_but(&g, &plan, i);
            assert!(t.grid_rule);
            for &v in &free {
                let fast = t.free_from(i, v as u32);
                assert_eq!(
                    fast,
                    t.free_from_within_reach(i, v as u32),
                    "robot {i} node {v}"
                );
                late += (fast > 0 && fast != u32::MAX) as usize;
                refused += (fast == u32::MAX) as usize;
            }
        }
        assert!(late > 1_000 && refused > 1_000, "{late} {refused}");
    }
}
