//! Anytime refinement of a joint plan by large-neighbourhood search (beyond the paper; after
//! MAPF-LNS, Li et al. 2021, and LaCAM3's refiner): a few robots' paths are taken out and each
//! is planned again in turn by space-time A* against all the others ([`Reservations`]); the
//! new paths are kept when their sum of costs is no higher (equal sums too, unlike MAPF-LNS:
//! a sideways step off a plateau). Neighbourhoods are drawn three ways
//! (the robots in a late robot's way, the robots through a crossing of the map, robots at
//! random), under MAPF's rule without blocks four (also a robot kept off its goal and the robots
//! passing the goal later), each chosen as often as it has paid lately. Under MAPF's rule without
//! blocks each A* also breaks ties among equal costs in a new random order. The plan is never
//! worse and always keeps the contract's rule (the table's, checked once more whole at the
//! end). Seeded; a wall-clock stop ends it early (then, and only then, the plan depends on the
//! machine). With robots as wide as a cell and no blocks each robot is planned over safe
//! intervals instead ([`super::sipp`]: as short a path, where the untied plans' long waits made
//! the space-time A* hit its cap).
//!
//! Among moving blocks ([`AmongBlocks`], beyond MAPF-LNS) the A* also keeps every move the
//! blocks' table allows at its step and rests a robot on its goal only where the table lets it
//! stay: a plan searched among blocks leaves its knots to be undone past the table's horizon,
//! and the A* times them into the gaps the blocks leave within it.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::time::Instant;

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::graph::Graph;
use super::reserve::{FxMap, Reservations};
use super::seen::Seen;
use super::table::BlockTable;
use crate::workspace::Node;

const NONE: u32 = u32::MAX;
/// Robots replanned together.
pub const NEIGHBOURHOOD: usize = 8;
/// Robots replanned together without blocks when robots are as wide as a cell
/// ([`Graph::straight_only`]; issue 10, session 6). There a round keeps far more often than at
/// 0.7 (60% against 8% on random-32-32-10 × 200) and costs about eight times the expansions: with
/// the same expansions four robots lowered the sum of costs further than eight on each instance
/// tried (random-32-32-10, empty-32-32, warehouse-10-20-10-2-1 × 200: 4–8%), and on
/// bench/reference.toml at 1.0 the median ratio to LaCAM3 too (docs/benchmarks.md, "Session 6,
/// wide"); at 0.7 eight did as well or better on the 32 × 32 maps, so it stays. Over safe
/// intervals ([`super::sipp`], session 8) two did better than four within a fixed budget on the
/// dense instances but worse within the bench's 10 s on the small ones (room-32-32-4 × 100,
/// empty-32-32 × 200: the small rounds stall), so four stays.
pub const NEIGHBOURHOOD_WIDE: usize = 4;
/// Nodes one A* may expand before it gives up (the neighbourhood is then left as it was).
pub(super) const SEARCH_EXPANSIONS: u64 = 20_000;
/// Expansions a round among blocks counts at least (see [`refine`]).
const ROUND_AMONG_BLOCKS: u64 = 1_000;
/// How fast a way of drawing neighbourhoods forgets what it paid.
const REACTION: f64 = 0.1;
/// Robots drawn to find one kept off its goal ([`Search::goal_busy`]): at the stall about one
/// robot in eight waits so (random-32-32-10 × 200), so sixteen draws find one nine times in ten.
const GOAL_DRAWS: usize = 16;

/// How much a refinement may do: A* expansions in all (deterministic), and a wall-clock stop.
#[derive(Debug, Clone, Copy)]
pub struct Refine {
    pub expansions: u64,
    pub stop: Option<Instant>,
}

/// The moving blocks a refinement among them keeps clear of (beyond MAPF-LNS): every move of
/// a new path is one the table allows at its step (the plan's configuration `t` is `t` steps
/// ahead), and a robot comes to rest on its goal only where the table lets it stay there up to
/// step `rest_until` (the plan's end, as the search that made it checked it).
#[derive(Clone, Copy)]
pub(crate) struct AmongBlocks<'t> {
    pub table: &'t BlockTable,
    pub rest_until: usize,
}

impl AmongBlocks<'_> {
    /// Whether the table allows the move `u`→`v` over the plan's step `t` → `t + 1`.
    #[inline]
    pub(super) fn allows(&self, t: u32, u: u32, v: u32) -> bool {
        self.table.allowed(t as usize + 1, u, v)
    }

    /// Whether the table allows a robot's stay on `goal` over the plan's step `t` → `t + 1`
    /// when that is its rest, past its path's end: as [`Self::rest_from`] asks, the stay must
    /// also be clear of every block's sweep (not the any-move a trapped robot is allowed).
    #[inline]
    pub(super) fn allows_rest(&self, t: u32, goal: u32) -> bool {
        self.table.allowed_clear(t as usize + 1, goal, goal)
    }

    /// The first step from which a robot may rest on `goal` up to [`Self::rest_until`]: after
    /// the last step over which staying there is not allowed, or not clear (the table allows a
    /// robot it has trapped any move, and a stay on a goal that a block is sweeping then is one:
    /// counted as a rest, it put the rest's start a step too early and hid every arrival timed
    /// behind a block that bounces across the goal, issue 9).
    pub(super) fn rest_from(&self, goal: u32) -> u32 {
        (1..=self.rest_until.min(self.table.horizon()))
            .rev()
            .find(|&s| !self.table.allowed_clear(s, goal, goal))
            .map_or(0, |s| s as u32)
    }
}

/// What a refinement did: the sums of costs before and after, neighbourhoods tried and kept.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Refined {
    pub first_cost: u64,
    pub cost: u64,
    pub rounds: u64,
    pub kept: u64,
    pub expansions: u64,
}

/// The plan `plan` (configurations from the starts to `goals`) refined within `budget`.
pub(crate) fn refine(
    g: &Graph<'_>,
    dist: &[Vec<u32>],
    goals: &[u32],
    plan: Vec<Vec<Node>>,
    seed: u64,
    budget: Refine,
    blocks: Option<AmongBlocks<'_>>,
) -> (Vec<Vec<Node>>, Refined) {
    let n = goals.len();
    let table = plan_table(g, &plan, goals);
    let lb: u64 = (0..n).map(|i| dist[i][plan[0][i]] as u64).sum();
    let first_cost = total(&table);

    let mut s = Search::new(table, dist, goals, (seed, first_cost), blocks);
    let mut rounds = 0;
    let mut kept = 0;
    while s.cost > lb && s.spent < budget.expansions && n > 1 {
        if budget.stop.is_some_and(|d| Instant::now() >= d) {
            break;
        }
        rounds += 1;
        let before = s.spent;
        kept += s.round(budget.expansions) as u64;
        // Among blocks a round can end having expanded next to nothing (a robot's rest on its
        // goal out of the limit's reach): it counts as [`ROUND_AMONG_BLOCKS`], so that the budget
        // ends the rounds (counted as one, 100 robots on empty-32-32 with 20 blocks ran 100,000
        // rounds a refinement, 265 s of a run).
        if blocks.is_some() {
            s.spent = s.spent.max(before + ROUND_AMONG_BLOCKS);
        }
    }
    let info = Refined {
        first_cost,
        cost: s.cost,
        rounds,
        kept,
        expansions: s.spent,
    };
    // The table's rule is the contract's: a plan it let through that breaks it would be a bug.
    // Then the first plan stands.
    if kept == 0 || !valid(&s.table, blocks) {
        debug_assert!(kept == 0, "the refined plan breaks the rule");
        return (
            plan,
            Refined {
                cost: first_cost,
                ..info
            },
        );
    }
    (configs(&s.table), info)
}

/// Robot `i`'s path in `plan`, up to the step from which it rests on its goal.
pub(super) fn robot_path(plan: &[Vec<Node>], i: usize, goal: u32) -> Vec<u32> {
    let end = plan
        .iter()
        .rposition(|c| c[i] as u32 != goal)
        .map_or(0, |t| t + 1);
    plan[..=end].iter().map(|c| c[i] as u32).collect()
}

/// The table of every robot's path in `plan` ([`robot_path`]: up to its rest on its goal).
pub(super) fn plan_table<'g>(
    g: &'g Graph<'g>,
    plan: &[Vec<Node>],
    goals: &[u32],
) -> Reservations<'g> {
    let mut table = Reservations::new(g, goals.len());
    for (i, &goal) in goals.iter().enumerate() {
        table.insert(i as u32, robot_path(plan, i, goal));
    }
    table
}

fn total(table: &Reservations<'_>) -> u64 {
    table.paths.iter().map(|p| p.len() as u64 - 1).sum()
}

/// The table's paths as configurations, one per step, to the last arrival.
pub(super) fn configs(table: &Reservations<'_>) -> Vec<Vec<Node>> {
    let len = table.paths.iter().map(Vec::len).max().unwrap_or(1);
    (0..len as u32)
        .map(|t| {
            (0..table.paths.len() as u32)
                .map(|i| table.node(i, t) as Node)
                .collect()
        })
        .collect()
}

/// Every move an edge (or a wait) and every pair of moves keeping the rule, at every step; among
/// blocks, every move one the table allows.
pub(super) fn valid(table: &Reservations<'_>, blocks: Option<AmongBlocks<'_>>) -> bool {
    if table.g.node_rule && blocks.is_none() {
        let fast = valid_by_nodes(table);
        debug_assert_eq!(fast, valid_by_scan(table, blocks));
        return fast;
    }
    valid_by_scan(table, blocks)
}

/// [`valid`] under MAPF's rule ([`Graph::node_rule`]) without blocks, read from the paths alone:
/// at every step each robot on a node of its own, each move an edge or a wait, no two robots
/// trading places. One pass over the robots a step, where the scan asks the table around every
/// robot: on Berlin_1_256 × 1,000 (443 steps) the scan took 0.9 s under load, more than
/// following the plan, and it runs after the refinement's stop (issue 10, session 9).
fn valid_by_nodes(table: &Reservations<'_>) -> bool {
    let g = table.g;
    let n = table.paths.len() as u32;
    let len = table.paths.iter().map(Vec::len).max().unwrap_or(1) as u32;
    let mut now = vec![NONE; g.ws.len()];
    let mut next = vec![NONE; g.ws.len()];
    for i in 0..n {
        let v = table.node(i, 0) as usize;
        if now[v] != NONE {
            return false;
        }
        now[v] = i;
    }
    for t in 0..len.saturating_sub(1) {
        for i in 0..n {
            let (u, v) = (table.node(i, t), table.node(i, t + 1));
            if next[v as usize] != NONE || (u != v && !g.neighbors(u).contains(&v)) {
                return false;
            }
            next[v as usize] = i;
        }
        for i in 0..n {
            let (u, v) = (table.node(i, t), table.node(i, t + 1));
            let j = now[v as usize];
            if u != v && j != NONE && table.node(j, t + 1) == u {
                return false;
            }
        }
        for i in 0..n {
            now[table.node(i, t) as usize] = NONE;
        }
        std::mem::swap(&mut now, &mut next);
    }
    true
}

/// [`valid`] by asking, for every robot at every step, every robot within reach.
fn valid_by_scan(table: &Reservations<'_>, blocks: Option<AmongBlocks<'_>>) -> bool {
    let g = table.g;
    let len = table.paths.iter().map(Vec::len).max().unwrap_or(1) as u32;
    (0..len.saturating_sub(1)).all(|t| {
        (0..table.paths.len() as u32).all(|i| {
            let (u, v) = (table.node(i, t), table.node(i, t + 1));
            (u == v || g.neighbors(u).contains(&v))
                && blocks.is_none_or(|b| b.allows(t, u, v))
                && g.around(u, |w| {
                    let j = table.who(w, t);
                    j == NONE || j <= i || !g.conflict(u, v, w, table.node(j, t + 1))
                })
        })
    })
}

/// The refinement's state between rounds.
struct Search<'a, 'g> {
    table: Reservations<'g>,
    dist: &'a [Vec<u32>],
    goals: &'a [u32],
    rng: ChaCha8Rng,
    /// How well each way of drawing neighbourhoods paid lately (see [`Self::round`]).
    weights: [f64; 4],
    /// The ways in use: the first three, or all four under MAPF's rule without blocks (the last,
    /// [`Self::goal_busy`], never drawn otherwise, so those plans stay what they were).
    ways: usize,
    /// Each A* breaks ties among equal `f` and step in an order of its own ([`Seen::tie`]).
    shuffle_ties: bool,
    /// Nodes with three ways or more, where map-based neighbourhoods are centred.
    crossings: Vec<u32>,
    spent: u64,
    cost: u64,
    blocks: Option<AmongBlocks<'a>>,
    /// The A*'s reached pairs, kept from one search to the next.
    seen: Seen,
    /// Robots per neighbourhood.
    size: usize,
    /// Each robot replanned over safe intervals ([`super::sipp`]) rather than by space-time A*.
    intervals: bool,
    /// The safe intervals' cache of [`super::sipp`].
    cache: super::sipp::Intervals,
}

impl<'a, 'g> Search<'a, 'g> {
    /// The search from `table` (every robot's path), its generator seeded by `seed`, at sum of
    /// costs `cost`.
    fn new(
        table: Reservations<'g>,
        dist: &'a [Vec<u32>],
        goals: &'a [u32],
        (seed, cost): (u64, u64),
        blocks: Option<AmongBlocks<'a>>,
    ) -> Search<'a, 'g> {
        let g = table.g;
        // Under MAPF's rule without blocks (separation 0.7, four moves) the two rules of issue
        // 10, session 10: a fourth way of drawing a neighbourhood, and ties broken anew in every
        // A*. Elsewhere the plans stay what they were.
        let mapf = blocks.is_none() && g.node_rule;
        let mut s = Search {
            dist,
            goals,
            rng: ChaCha8Rng::seed_from_u64(seed),
            weights: [1.0, 1.0, 1.0, if mapf { 1.0 } else { 0.0 }],
            ways: if mapf { 4 } else { 3 },
            shuffle_ties: mapf,
            crossings: (0..g.ws.len() as u32)
                .filter(|&v| g.neighbors(v).len() >= 3)
                .collect(),
            spent: 0,
            cost,
            blocks,
            seen: Seen::new(g.ws.len()),
            size: if blocks.is_none() && g.straight_only {
                NEIGHBOURHOOD_WIDE
            } else {
                NEIGHBOURHOOD
            },
            intervals: blocks.is_none() && g.straight_only && g.waits_by_node(),
            cache: super::sipp::Intervals::new(g.ws.len()),
            table,
        };
        s.rng.set_stream(7);
        s
    }
}

impl Search<'_, '_> {
    /// One neighbourhood drawn, replanned and kept when cheaper; whether it was kept.
    fn round(&mut self, budget: u64) -> bool {
        let total: f64 = self.weights[..self.ways].iter().sum();
        let mut x = self.rng.gen::<f64>() * total;
        let mut way = 0;
        while way + 1 < self.ways && x >= self.weights[way] {
            x -= self.weights[way];
            way += 1;
        }
        let mut set = match way {
            0 => self.late_robot(),
            1 => self.crossing(),
            2 => self.at_random(),
            _ => self.goal_busy(),
        };
        self.fill(&mut set);
        let gain = self.replan(&mut set, budget);
        self.weights[way] =
            (1.0 - REACTION) * self.weights[way] + REACTION * (gain as f64 / set.len() as f64);
        self.weights[way] = self.weights[way].max(0.01);
        gain > 0
    }

    /// A late robot (the latest of a few drawn, by its delay over its distance) and the robots
    /// in its way: on its shortest path, at the steps it would pass there.
    fn late_robot(&mut self) -> Vec<u32> {
        let n = self.goals.len() as u32;
        let delay = |s: &Self, i: u32| {
            let p = &s.table.paths[i as usize];
            p.len() as u32 - 1 - s.dist[i as usize][p[0] as usize]
        };
        let mut a = self.rng.gen_range(0..n);
        for _ in 0..3 {
            let b = self.rng.gen_range(0..n);
            if delay(self, b) > delay(self, a) {
                a = b;
            }
        }
        let mut set = vec![a];
        let d = &self.dist[a as usize];
        let mut v = self.table.paths[a as usize][0];
        let mut t = 0;
        while d[v as usize] > 0 && set.len() < self.size {
            let nb = self.table.g.neighbors(v);
            let best = nb.iter().map(|&w| d[w as usize]).min().unwrap_or(u32::MAX);
            let ways: Vec<u32> = nb
                .iter()
                .copied()
                .filter(|&w| d[w as usize] == best)
                .collect();
            v = ways[self.rng.gen_range(0..ways.len())];
            t += 1;
            for j in [self.table.who(v, t), self.table.who(v, t - 1)] {
                if j != NONE && !set.contains(&j) && set.len() < self.size {
                    set.push(j);
                }
            }
        }
        set
    }

    /// A robot kept from resting on its goal by robots passing there after it could arrive (the
    /// longest kept of [`GOAL_DRAWS`] drawn), and those robots, the earliest first. A plan
    /// refined by the other three ways still owed half its delay to such waits
    /// (random-32-32-10 × 200 random-4, 3 s: 142 of 288 steps, 28 robots), and a random
    /// neighbourhood seldom holds the robot together with the ones that keep it waiting.
    fn goal_busy(&mut self) -> Vec<u32> {
        let n = self.goals.len() as u32;
        let wait = |s: &Self, i: u32| {
            let p = &s.table.paths[i as usize];
            let d = s.dist[i as usize][p[0] as usize];
            s.table.free_from(i, s.goals[i as usize]).saturating_sub(d)
        };
        let mut a = self.rng.gen_range(0..n);
        let mut longest = wait(self, a);
        for _ in 1..GOAL_DRAWS {
            let b = self.rng.gen_range(0..n);
            let w = wait(self, b);
            if w > longest {
                (a, longest) = (b, w);
            }
        }
        let mut set = vec![a];
        if longest == 0 {
            return set;
        }
        let ia = a as usize;
        let d = self.dist[ia][self.table.paths[ia][0] as usize];
        let mut later: Vec<(u32, u32)> = self
            .table
            .visits_of(self.goals[ia])
            .iter()
            .copied()
            .filter(|&(t, j)| j != a && t >= d)
            .collect();
        later.sort_unstable();
        for (_, j) in later {
            if !set.contains(&j) && set.len() < self.size {
                set.push(j);
            }
        }
        set
    }

    /// The robots that pass nearest a crossing drawn at random (breadth first from it).
    fn crossing(&mut self) -> Vec<u32> {
        let mut set = Vec::new();
        let Some(&c) = self.crossings.choose(&mut self.rng) else {
            return set;
        };
        let g = self.table.g;
        let mut seen: FxMap<u32, ()> = FxMap::default();
        let mut queue = std::collections::VecDeque::from([c]);
        seen.insert(c, ());
        let mut looked = 0;
        while let Some(v) = queue.pop_front() {
            looked += 1;
            if set.len() >= self.size || looked > 64 {
                break;
            }
            let mut here = self.table.robots_through(v);
            here.shuffle(&mut self.rng);
            for j in here {
                if !set.contains(&j) && set.len() < self.size {
                    set.push(j);
                }
            }
            for &w in g.neighbors(v) {
                if seen.insert(w, ()).is_none() {
                    queue.push_back(w);
                }
            }
        }
        set
    }

    fn at_random(&mut self) -> Vec<u32> {
        let n = self.goals.len() as u32;
        let k = self.size.min(n as usize);
        rand::seq::index::sample(&mut self.rng, n as usize, k)
            .iter()
            .map(|i| i as u32)
            .collect()
    }

    /// Tops the neighbourhood up with robots drawn at random.
    fn fill(&mut self, set: &mut Vec<u32>) {
        let n = self.goals.len() as u32;
        let k = self.size.min(n as usize);
        while set.len() < k {
            let j = self.rng.gen_range(0..n);
            if !set.contains(&j) {
                set.push(j);
            }
        }
    }

    /// Takes `set`'s paths out, plans each robot again in a random order, and keeps the new
    /// paths when their sum is no higher ([`replan_set`]); the gain.
    fn replan(&mut self, set: &mut [u32], budget: u64) -> u64 {
        set.shuffle(&mut self.rng);
        let (dist, goals, blocks) = (self.dist, self.goals, self.blocks);
        let (intervals, shuffle_ties) = (self.intervals, self.shuffle_ties);
        let (rng, seen, cache, spent) = (
            &mut self.rng,
            &mut self.seen,
            &mut self.cache,
            &mut self.spent,
        );
        let kept = replan_set(&mut self.table, dist, set, 0, |table, i, start, limit| {
            let left = budget.saturating_sub(*spent).min(SEARCH_EXPANSIONS);
            let goal = goals[i as usize];
            let (path, n) = if intervals {
                let at = (i, start, goal);
                super::sipp::path(table, &dist[i as usize], at, limit, left, cache)
            } else {
                if shuffle_ties {
                    seen.tie = rng.gen_range(0..=PACK_MAX as u32);
                }
                let at = (i, (0, start), goal);
                space_time_astar(table, dist, at, limit, left, blocks, seen)
            };
            *spent += n;
            path.map(|p| {
                let len = p.len() as u64 - 1;
                (p, len)
            })
        });
        let Some((old_cost, new_cost)) = kept else {
            return 0;
        };
        self.cost -= old_cost - new_cost;
        old_cost - new_cost
    }
}

/// `set`'s paths taken out of `table` and each robot planned again, in `set`'s order, by `plan`
/// (given the table, the robot, its start at step 0 and the most its path may score), kept when
/// every robot found a path and the new scores sum to no more than the old (the old paths'
/// lengths plus `extra`); else the old paths are put back. Each robot may score at most what
/// the robots planned before it left of the old sum, less the distances to their goals of the
/// robots after it. `Some((old, new))` sums when kept. The refinement scores a path by its
/// length, the turn repair (`turn.rs`) adds the price of its follows round a turn.
pub(super) fn replan_set(
    table: &mut Reservations<'_>,
    dist: &[Vec<u32>],
    set: &[u32],
    extra: u64,
    mut plan: impl FnMut(&Reservations<'_>, u32, u32, u64) -> Option<(Vec<u32>, u64)>,
) -> Option<(u64, u64)> {
    let old: Vec<Vec<u32>> = set.iter().map(|&i| table.remove(i)).collect();
    let old_score = old.iter().map(|p| p.len() as u64 - 1).sum::<u64>() + extra;
    let start = |k: usize| old[k][0];
    let mut rest: u64 = (0..set.len())
        .map(|k| dist[set[k] as usize][start(k) as usize] as u64)
        .sum();
    let mut score = 0;
    let mut done = 0;
    for (k, &i) in set.iter().enumerate() {
        rest -= dist[i as usize][start(k) as usize] as u64;
        // The new sum may not exceed the old one: what this robot may take at most. An equal
        // sum is kept too (a sideways step: other paths of the same cost open other
        // neighbourhoods; kept only when lower, random-32-32-10 x 200 stalled at SoC / LB 1.059,
        // with ties 1.051, docs/benchmarks.md "Session 7, lead").
        let Some(limit) = old_score.checked_sub(score + rest) else {
            break;
        };
        let Some((path, s)) = plan(table, i, start(k), limit) else {
            break;
        };
        score += s;
        table.insert(i, path);
        done += 1;
    }
    if done < set.len() {
        for &i in &set[..done] {
            table.remove(i);
        }
        for (k, p) in old.into_iter().enumerate() {
            table.insert(set[k], p);
        }
        return None;
    }
    Some((old_score, score))
}

/// Robot `i`'s cheapest path from `start` at step `t0` to rest on `goal` for good, arriving by
/// step `limit`, against every robot in the table (space-time A*, the distance to the goal as
/// heuristic, ties to the later step); the path from `t0` on, or `None` when there is none
/// within `expansions`; with the nodes expanded. Among blocks only moves the table allows, and
/// rest where it allows staying. The refinement starts at step 0; timing an arrival
/// (`arrive.rs`) keeps a robot's path up to a later step and searches on from there.
pub(super) fn space_time_astar(
    table: &Reservations<'_>,
    dist: &[Vec<u32>],
    (i, (t0, start), goal): (u32, (u32, u32), u32),
    limit: u64,
    expansions: u64,
    blocks: Option<AmongBlocks<'_>>,
    seen: &mut Seen,
) -> (Option<Vec<u32>>, u64) {
    let d = &dist[i as usize];
    let free = table.free_from(i, goal);
    let free = blocks.map_or(free, |b| free.max(b.rest_from(goal)));
    // Among blocks no new path may end after the plan's last step: the rest on a goal is known
    // to be allowed only up to there (`rest_until`, what the search checked), and a longer plan
    // would rest robots on goals a block may cross (proptest found one: sim-rules.txt's case).
    let limit = blocks.map_or(limit, |b| limit.min(b.rest_until as u64));
    let limit = limit.min(u32::MAX as u64 - 1) as u32;
    if free > limit || t0 + d[start as usize] > limit {
        return (None, 0);
    }
    let f = |v: u32, t: u32| (t + d[v as usize]).max(free);
    // (f, later step first, node); parent of (t, v) is the node at t - 1.
    let mut open = Open::new(table.g.ws.len(), limit, seen.tie);
    seen.begin(limit);
    open.push(f(start, t0), t0, start);
    seen.reach(t0, start, NONE);
    let mut spent = 0;
    // Every way to (t, v) costs t: the first found is as good as any, and each is queued once.
    while let Some((t, v)) = open.pop() {
        spent += 1;
        if v == goal && t >= free {
            return (Some(seen.unwind(t0, t, v)), spent);
        }
        if spent >= expansions {
            break;
        }
        let g = table.g;
        for &w in g.neighbors(v).iter().chain([v].iter()) {
            let fw = f(w, t + 1);
            if fw > limit
                || !table.move_ok(i, t, v, w)
                || blocks.is_some_and(|b| !b.allows(t, v, w))
            {
                continue;
            }
            if seen.reach(t + 1, w, v) {
                open.push(fw, t + 1, w);
            }
        }
    }
    (None, spent)
}

/// Bits of a packed open-list entry for the node and for the step (the rest is `f`).
const PACK: u32 = 21;
const PACK_MAX: u64 = (1 << PACK) - 1;

/// The space-time A*'s open list: the least `f` first, then the later step, then the lower
/// node. Packed into one `u64` when nodes and steps fit in [`PACK`] bits (every grid and plan
/// this project meets), else kept as the tuple: the same order either way, the packed one
/// compared in one instruction (the tuple's comparisons were a fifth of a refinement's time).
/// Packed, the node may be stored XOR a mask (`tie`, below [`PACK`] bits): then ties of `f`
/// and step go in the order the mask makes (0: the lower node first).
enum Open {
    Packed(BinaryHeap<Reverse<u64>>, u64),
    Tuple(BinaryHeap<Reverse<(u32, Reverse<u32>, u32)>>),
}

impl Open {
    /// For a search over `nodes` nodes in which no `f` or step exceeds `limit`, ties of both
    /// broken by the node XOR `tie` (packed only; the tuple keeps the lower node first).
    fn new(nodes: usize, limit: u32, tie: u32) -> Open {
        if nodes as u64 <= PACK_MAX && limit as u64 <= PACK_MAX {
            Open::Packed(BinaryHeap::new(), tie as u64 & PACK_MAX)
        } else {
            Open::Tuple(BinaryHeap::new())
        }
    }

    #[inline]
    fn push(&mut self, f: u32, t: u32, v: u32) {
        match self {
            Open::Packed(h, tie) => {
                let key =
                    (f as u64) << (2 * PACK) | (PACK_MAX - t as u64) << PACK | (v as u64 ^ *tie);
                h.push(Reverse(key));
            }
            Open::Tuple(h) => h.push(Reverse((f, Reverse(t), v))),
        }
    }

    /// The next (step, node) to expand.
    #[inline]
    fn pop(&mut self) -> Option<(u32, u32)> {
        match self {
            Open::Packed(h, tie) => h.pop().map(|Reverse(k)| {
                let t = PACK_MAX - (k >> PACK & PACK_MAX);
                (t as u32, ((k & PACK_MAX) ^ *tie) as u32)
            }),
            Open::Tuple(h) => h.pop().map(|Reverse((_, Reverse(t), v))| (t, v)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The table of `paths`, one per robot, as given.
    fn table_of<'g>(g: &'g Graph<'g>, paths: &[Vec<u32>]) -> Reservations<'g> {
        let mut table = Reservations::new(g, paths.len());
        for (i, p) in paths.iter().enumerate() {
            table.insert(i as u32, p.clone());
        }
        table
    }

    /// A node `b` with three neighbours `a`, `c`, `d`, and a free node `far` none of them.
    fn crossing(ws: &crate::workspace::Workspace, g: &Graph<'_>) -> [u32; 5] {
        let b = (0..ws.len() as u32)
            .find(|&v| g.neighbors(v).len() >= 3)
            .unwrap();
        let (a, c, d) = (g.neighbors(b)[0], g.neighbors(b)[1], g.neighbors(b)[2]);
        let far = (0..ws.len() as u32)
            .find(|&v| v != b && ws.free.data[v as usize] && !g.neighbors(b).contains(&v))
            .unwrap();
        [a, b, c, d, far]
    }

    /// The refined plan's final check by nodes (MAPF's rule, separation 0.7 with four moves)
    /// answers what the scan around every robot does: a joint plan and a robot following another
    /// pass; a swap, two robots ending on one node, a move that is no edge, two starting on one
    /// node fail.
    #[test]
    fn the_final_check_by_nodes_answers_what_the_scan_does() {
        let ws = crate::workspace::Workspace::with_moves(&crate::Scenario::paper().world, 4);
        let g = Graph::new(&ws, 0.7);
        assert!(g.node_rule);
        let check = |paths: &[Vec<u32>]| {
            let t = table_of(&g, paths);
            let fast = valid_by_nodes(&t);
            assert_eq!(fast, valid_by_scan(&t, None), "{paths:?}");
            fast
        };
        let (_, plan) = super::super::reserve::tests::joint_plan(&ws, 40, 7, 0.7);
        let paths: Vec<Vec<u32>> = (0..plan[0].len())
            .map(|i| plan.iter().map(|c| c[i] as u32).collect())
            .collect();
        assert!(check(&paths));
        // A crossing `b` with neighbours `a`, `c`, `d`, and a node `far` two steps or more away.
        let [a, b, c, d, far] = crossing(&ws, &g);
        assert!(check(&[vec![a, b], vec![b, d]]), "following");
        assert!(!check(&[vec![a, b], vec![b, a]]), "a swap");
        assert!(!check(&[vec![a, b], vec![c, b]]), "one node");
        assert!(!check(&[vec![b, far], vec![a, a]]), "no edge");
        assert!(!check(&[vec![b, a], vec![b, c]]), "one start");
    }

    /// With a tie mask the packed open list pops what the tuple pops with every node XOR the
    /// mask (the least `f`, then the later step, then the least node XOR mask), and gives the
    /// node back as it was pushed.
    #[test]
    fn a_tie_mask_orders_equal_entries_by_the_node_xor_the_mask() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for _ in 0..20 {
            let mask = rng.gen_range(0..=PACK_MAX as u32);
            let mut packed = Open::new(1_024, 100, mask);
            let mut tuple = Open::new(PACK_MAX as usize + 1, 100, 0);
            for _ in 0..500 {
                let (f, t, v) = (
                    rng.gen_range(0..3),
                    rng.gen_range(0..3),
                    rng.gen_range(0..1_024),
                );
                packed.push(f, t, v);
                tuple.push(f, t, v ^ mask);
            }
            let mut order = Vec::new();
            while let Some((t, v)) = tuple.pop() {
                assert_eq!(packed.pop(), Some((t, v ^ mask)));
                order.push(v ^ mask);
            }
            assert_eq!(packed.pop(), None);
            // Ties really are reordered: not always the lower node first.
            if mask > 0 {
                assert!(order.windows(2).any(|w| w[0] > w[1]));
            }
        }
    }

    /// A robot that waits off its goal while another passes there later is drawn with that
    /// robot (the only one kept off its goal among three); a fleet where no one waits so
    /// draws a neighbourhood of one robot.
    #[test]
    fn a_robot_kept_off_its_goal_is_drawn_with_the_robots_passing_it_later() {
        let ws = crate::workspace::Workspace::with_moves(&crate::Scenario::paper().world, 4);
        let g = Graph::new(&ws, 0.7);
        // A node `b` with neighbours `a`, `c`, `d`, and a node `far` away from them.
        let [a, b, c, d, far] = crossing(&ws, &g);
        let table_of = |paths: &[Vec<u32>]| table_of(&g, paths);
        // Robot 0 waits on `a` while robot 1 crosses its goal `b` (at step 1), then follows it
        // in: one step of distance, two of cost. Robot 2 rests on `far`, its goal.
        let goals = [b, d, far];
        let dist: Vec<Vec<u32>> = goals.iter().map(|&v| g.distances(v)).collect();
        let table = table_of(&[vec![a, a, b], vec![c, b, d], vec![far]]);
        assert!(valid_by_nodes(&table));
        let mut s = Search::new(table, &dist, &goals, (3, 5), None);
        assert_eq!((s.ways, s.shuffle_ties), (4, true));
        assert_eq!(s.goal_busy(), vec![0, 1]);
        // Robot 1 leaves `b` as robot 0 comes in: no one is kept off a goal.
        let table = table_of(&[vec![a, b], vec![b, d], vec![far]]);
        assert!(valid_by_nodes(&table));
        let mut s = Search::new(table, &dist, &goals, (3, 2), None);
        assert_eq!(s.goal_busy().len(), 1);
    }

    /// Outside MAPF's rule (separation 1.0 here) the refinement draws its neighbourhoods three
    /// ways and keeps the A*'s ties, so those plans are what they were before session 10.
    #[test]
    fn outside_mapfs_rule_the_neighbourhoods_are_drawn_three_ways_and_ties_kept() {
        let ws = crate::workspace::Workspace::with_moves(&crate::Scenario::paper().world, 4);
        let g = Graph::new(&ws, 1.0);
        assert!(!g.node_rule);
        let goals = [0u32; 0];
        let s = Search::new(Reservations::new(&g, 0), &[], &goals, (1, 0), None);
        assert_eq!((s.ways, s.shuffle_ties, s.seen.tie), (3, false, 0));
        assert_eq!(s.weights[3], 0.0);
    }

    /// The packed open list pops what the tuple pops, in the same order (ties of `f` to the
    /// later step, then to the lower node), for entries up to the packing's bounds.
    #[test]
    fn the_packed_open_list_pops_in_the_tuples_order() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let bound = PACK_MAX as u32;
        let mut packed = Open::new(bound as usize, bound, 0);
        let mut tuple = Open::new(bound as usize + 1, bound, 0);
        assert!(matches!(packed, Open::Packed(..)) && matches!(tuple, Open::Tuple(_)));
        for round in 0..2_000 {
            let small = round % 2 == 0;
            let pick = |rng: &mut ChaCha8Rng| {
                if small {
                    rng.gen_range(0..4)
                } else {
                    rng.gen_range(0..=bound)
                }
            };
            let (f, t, v) = (pick(&mut rng), pick(&mut rng), pick(&mut rng));
            packed.push(f, t, v);
            tuple.push(f, t, v);
            if round % 3 == 0 {
                assert_eq!(packed.pop(), tuple.pop());
            }
        }
        while let Some(e) = tuple.pop() {
            assert_eq!(packed.pop(), Some(e));
        }
        assert_eq!(packed.pop(), None);
    }
}
