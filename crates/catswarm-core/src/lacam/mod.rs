//! A configuration-level search for the whole fleet, beyond the paper: LaCAM (Okumura, AAAI
//! 2023) with PIBT as its successor generator, on the planning grid, under the contract's
//! continuous separation rule (see [`pibt`]).
//!
//! The search walks configurations (every robot's node at once) depth first. Each configuration
//! keeps a queue of *constraints* (some robots' next nodes fixed), grown one robot at a time
//! each time the configuration is visited again; PIBT fills in the rest. So a configuration that
//! PIBT alone would leave in a knot is left another way the next time, and the search over
//! constraints, in the end over every successor, makes the method complete: on a finite grid it
//! finds a plan whenever one exists, given the budget. Seeded: the same input, the same plan.

mod arrive;
mod delay;
mod escape;
mod graph;
mod lns;
mod monte_carlo;
mod online;
mod pibt;
mod repair;
mod reserve;
mod scatter;
mod seen;
mod sipp;
mod table;
mod turn;
mod untie;

pub use escape::MARGIN as ESCAPE_MARGIN;
pub use graph::straight_only;
pub use lns::{Refine, Refined, NEIGHBOURHOOD, NEIGHBOURHOOD_WIDE};
pub use monte_carlo::DRAWS;
pub use online::{Cornered, Reason};
pub use table::{BlockTable, MAX_HORIZON};

use std::collections::{HashMap, VecDeque};
use std::hash::{BuildHasherDefault, Hasher};
use std::rc::Rc;

use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::workspace::{Node, Workspace};
use graph::{Graph, FAR};
use pibt::Pibt;
use scatter::Scatter;

/// How much a search may do: configurations generated times robots (deterministic: the same
/// budget stops the same search at the same place on any machine), and a wall-clock deadline
/// (the benchmark's time limit), checked now and then.
#[derive(Debug, Clone, Copy)]
pub struct Budget {
    pub robot_moves: u64,
    /// Searches to make after the first plan is found, each with other random draws (at most
    /// [`RETRIES`]; the cheapest plan is kept).
    pub retries: usize,
    pub deadline: Option<std::time::Instant>,
}

/// The first plan a solve found, before its retries with other draws: when, and its sum of
/// costs (LaCAM3's "initial solution").
#[derive(Debug, Clone, Copy)]
pub struct FirstPlan {
    pub at: std::time::Instant,
    pub cost: u64,
    /// Made under MAPF's rule and run at separation 1.0 by delays ([`delay`]), not by the
    /// search at the fleet's own separation.
    pub by_delays: bool,
}

/// How a search ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// The configurations from the start (first) to the goals (last), one per step.
    Solved(Vec<Vec<Node>>),
    /// No plan exists (the search space was exhausted) or a goal cannot be reached.
    NoPlan,
    /// The budget ran out first.
    Budget,
    /// The deadline passed first.
    Deadline,
}

/// A search among the moving blocks: every move of the plan's first steps clear of `table`.
#[derive(Clone, Copy)]
pub struct Among<'t> {
    pub table: &'t BlockTable,
    pub until: Until,
    /// PIBT's priorities to start from (carried over from step to step by an online planner),
    /// instead of each robot's distance to its goal.
    pub priority: Option<&'t [f32]>,
    /// Each threatened robot's escape from the start ([`Fleet::escapes`]; empty for the others,
    /// or no entry at all): the search takes those robots first and their escapes' moves first.
    pub escape: &'t [Vec<u32>],
}

/// Where a search among the blocks may end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Until {
    /// Every robot on its goal (a whole plan).
    Home,
    /// That many steps, every one clear of the blocks (or every robot home before): a plan
    /// that keeps the fleet safe while a whole one is out of reach.
    Steps(usize),
}

/// One visited configuration.
struct Visit {
    config: Rc<[u32]>,
    parent: u32,
    /// Steps from the search's start.
    depth: u32,
    /// PIBT's priorities: they grow with every step a robot spends off its goal.
    priority: Vec<f32>,
    order: Vec<u32>,
    /// Constraints still to try from here (indices into the constraint arena).
    tree: VecDeque<u32>,
    /// Constraints tried from here that gave no configuration.
    fails: u32,
}

/// One constraint: robot `who` goes to `node`, on top of its parent's constraints.
struct Constraint {
    parent: u32,
    who: u32,
    node: u32,
    depth: u32,
}

const ROOT: u32 = u32::MAX;

impl Constraint {
    /// The root of every visit's tree: no robot fixed.
    const ROOT: Constraint = Constraint {
        parent: ROOT,
        who: 0,
        node: 0,
        depth: 0,
    };
}

/// The grid and every robot's distances to its goal, made once for the searches of a run (a
/// breadth-first search per robot, on the caller's rayon threads: on Berlin_1_256 with 1,000
/// robots about a second of one core here, and 260 MB).
pub struct Fleet<'w> {
    g: Graph<'w>,
    /// Shared with the fleet of the same robots under MAPF's rule ([`Self::narrow`]).
    dist: std::sync::Arc<Vec<Vec<u32>>>,
    goals: Vec<Node>,
    /// PIBT draws per configuration in a search without blocks ([`monte_carlo`]).
    draws: usize,
    /// Whether a search without blocks scatters the robots' paths first ([`scatter`]).
    scatter: bool,
    /// Whether PIBT rotates no cycle of robots (for a plan run wider by [`delay`]).
    acyclic: bool,
    /// Whether a static search at separation 1.0 with axis moves also runs a plan made under
    /// MAPF's rule by delays ([`Self::delayed`]) and keeps the cheaper.
    delays: bool,
}

impl<'w> Fleet<'w> {
    /// Robots bound for `goals` (workspace nodes, all distinct), kept `sep` apart at every instant.
    pub fn new(ws: &'w Workspace, goals: &[Node], sep: f64) -> Fleet<'w> {
        use rayon::prelude::*;
        let g = Graph::new(ws, sep);
        // One search per robot, each on its own: on the caller's threads (each table is the
        // same whoever computes it).
        let dist = goals.par_iter().map(|&v| g.distances(v as u32)).collect();
        Fleet {
            g,
            dist: std::sync::Arc::new(dist),
            goals: goals.to_vec(),
            draws: monte_carlo::DRAWS,
            scatter: true,
            acyclic: false,
            delays: false,
        }
    }

    /// The same fleet, its static searches at separation 1.0 also trying a plan made under
    /// MAPF's rule and delayed ([`Self::delayed`]), or not (the default).
    pub fn with_delays(mut self, delays: bool) -> Fleet<'w> {
        self.delays = delays;
        self
    }

    /// The same robots under MAPF's rule (separation [`NARROW`]: following allowed whichever
    /// way the robot ahead leaves), rotating no cycle: the fleet whose plans [`delay`] runs at
    /// this one's separation. The distances are shared.
    fn narrow(&self) -> Fleet<'w> {
        Fleet {
            g: Graph::new(self.g.ws, NARROW),
            dist: self.dist.clone(),
            goals: self.goals.clone(),
            draws: self.draws,
            scatter: self.scatter,
            acyclic: true,
            delays: false,
        }
    }

    /// A plan from `starts` searched under MAPF's rule ([`Self::narrow`], no rotation) and run
    /// at this fleet's separation by delays ([`delay`]), with that search's plan's sum of costs;
    /// and the robot moves spent. The search has the whole `budget` (no retries): given a
    /// quarter of its time, its scattering was cut short under load and warehouse-10-20-10-2-1 ×
    /// 500's first plans came out 72–80 k instead of 59–63 k.
    fn delayed(&self, starts: &[Node], seed: u64, budget: Budget) -> (Option<(Plan, u64)>, u64) {
        let narrow = self.narrow();
        let b = Budget {
            retries: 0,
            ..budget
        };
        match narrow.solve_first(starts, seed, b, (None, None), &mut None) {
            (Outcome::Solved(plan), spent) => {
                let c = cost(&plan, &self.goals);
                // The plan repaired toward fewer follows round a turn ([`turn`]), run by
                // delays; the plan as it was when the repair's trial fails. Under a clock the
                // repair stops halfway to the search's deadline: the search at 1.0 after it
                // keeps the other half where the delayed plan is not near its 0.7 plan
                // ([`DELAY_ENOUGH`]; review: to the deadline it could leave that search a
                // quarter of its time only).
                let goals: Vec<u32> = self.goals.iter().map(|&v| v as u32).collect();
                let now = std::time::Instant::now();
                let repair = turn::Budget {
                    expansions: turn::PER_ROBOT * starts.len() as u64,
                    stop: budget
                        .deadline
                        .map(|d| now + d.saturating_duration_since(now) / 2),
                };
                let (fixed, _, _) = turn::repair(
                    &narrow.g,
                    &self.g,
                    &self.dist,
                    &goals,
                    &plan,
                    (seed, repair),
                );
                // A round is kept on arrivals plus the turns' price, so the repaired plan
                // delayed is cheaper as a rule, not always: both are delayed, the cheaper kept.
                let plain = || delay::delay(&self.g, &plan);
                let best = match fixed.and_then(|p| delay::delay(&self.g, &p)) {
                    Some(f) => match plain() {
                        Some(d) if cost(&d, &self.goals) < cost(&f, &self.goals) => Some(d),
                        _ => Some(f),
                    },
                    None => plain(),
                };
                (best.map(|d| (d, c)), spent)
            }
            (_, spent) => (None, spent),
        }
    }

    /// The same fleet, its searches without blocks scattering the paths first or not.
    pub fn with_scatter(mut self, scatter: bool) -> Fleet<'w> {
        self.scatter = scatter;
        self
    }

    /// The same fleet searching with `draws` PIBT draws per configuration (at least one).
    pub fn with_draws(mut self, draws: usize) -> Fleet<'w> {
        self.draws = draws.max(1);
        self
    }

    /// PIBT's priorities at `starts` before any step: nearer the goal, lower (below 1, so one
    /// step off the goal outweighs any distance).
    pub fn first_priority(&self, starts: &[Node]) -> Vec<f32> {
        let len = self.g.ws.len() as f32 + 1.0;
        (0..starts.len())
            .map(|i| self.dist[i][starts[i]] as f32 / len)
            .collect()
    }

    /// Whether moves conflict only by a shared node or a swap (MAPF's rule,
    /// [`Graph::node_rule`]: separation 0.7 with four moves), so that a static plan's refinement
    /// checks its result in one pass over the robots a step.
    pub fn checks_by_node(&self) -> bool {
        self.g.node_rule
    }

    /// Whether the first plan from `starts`, of sum of costs `cost`, is within
    /// [`RETRY_EXCESS`] of the lower bound (the robots' distances summed): then retries with other
    /// draws cannot win more than that, and the refinement gets their time. On Berlin_1_256 ×
    /// 1,000 (first plans 1.4% above the bound) six retries ended within 0.2% of the first plan,
    /// all dearer, and took 2 s of the 10 (issue 10, session 9); on warehouse-10-20-10-2-1 and
    /// den312d, twice the bound, they win 4–10%.
    fn near_the_bound(&self, starts: &[Node], cost: u64) -> bool {
        let lb: u64 = (0..starts.len())
            .map(|i| self.dist[i][starts[i]] as u64)
            .sum();
        cost * 100 <= lb * (100 + RETRY_EXCESS)
    }

    /// The robots' goals.
    pub fn goals(&self) -> &[Node] {
        &self.goals
    }

    /// Robot `i`'s fewest steps from node `v` to its goal (other robots ignored).
    pub fn distance(&self, i: usize, v: Node) -> u32 {
        self.dist[i][v]
    }

    /// Whether `plan` ends nearer the goals than `cur` (the robots' distances added up).
    pub fn nearer(&self, plan: &[Vec<Node>], cur: &[Node]) -> bool {
        let sum = |c: &[Node]| -> u64 {
            c.iter()
                .enumerate()
                .map(|(i, &v)| u64::from(self.distance(i, v)))
                .sum()
        };
        plan.last().is_some_and(|end| sum(end) < sum(cur))
    }

    /// `plan` (a plan of [`Self::solve`]) with a lower sum of costs, or the same, found by
    /// large-neighbourhood search within `budget` ([`lns`]); with what the refinement did.
    pub fn refine(
        &self,
        plan: Vec<Vec<Node>>,
        seed: u64,
        budget: Refine,
    ) -> (Vec<Vec<Node>>, Refined) {
        let goals: Vec<u32> = self.goals.iter().map(|&v| v as u32).collect();
        lns::refine(&self.g, &self.dist, &goals, plan, seed, budget, None)
    }

    /// [`Self::refine`] for a plan of [`Self::solve_among`] with `table`: every new move one
    /// the table allows, and robots rest on their goals only where it lets them stay to the
    /// plan's end. A search among blocks is a chain of PIBT steps (the depth in its key means a
    /// configuration is never met again within the table's horizon, so LaCAM grows no
    /// constraint there), and it leaves a knot by the blocks to be undone past the horizon,
    /// where it sees no block; space-time A* takes the gaps the blocks leave within it.
    pub fn refine_among(
        &self,
        plan: Vec<Vec<Node>>,
        table: &BlockTable,
        seed: u64,
        budget: Refine,
    ) -> (Vec<Vec<Node>>, Refined) {
        let goals: Vec<u32> = self.goals.iter().map(|&v| v as u32).collect();
        let rest_until = plan.len().saturating_sub(1);
        let blocks = lns::AmongBlocks { table, rest_until };
        lns::refine(
            &self.g,
            &self.dist,
            &goals,
            plan,
            seed,
            budget,
            Some(blocks),
        )
    }

    /// `plan` (a whole plan of [`Self::solve_among`] with `table`) ending instead at a step
    /// the table sees, with every robot home then ([`arrive`]); `None` when it ends there
    /// already or no such end was found within `budget`.
    pub fn arrive_among(
        &self,
        plan: &[Vec<Node>],
        table: &BlockTable,
        budget: Refine,
    ) -> Option<Vec<Vec<Node>>> {
        let goals: Vec<u32> = self.goals.iter().map(|&v| v as u32).collect();
        arrive::arrive(&self.g, &self.dist, &goals, plan, table, budget).0
    }

    /// `plan` (a whole plan being followed, from where the fleet stands) with only the robots
    /// whose moves `table` now cuts planned again, against the others' paths and the table
    /// ([`repair`]); `None` when it is not cut, or some robot cut within `keep` steps found no
    /// path within `budget` (one cut further ahead keeps its old path).
    pub fn repair_among(
        &self,
        plan: &[Vec<Node>],
        table: &BlockTable,
        budget: Refine,
        keep: usize,
    ) -> Option<Vec<Vec<Node>>> {
        let goals: Vec<u32> = self.goals.iter().map(|&v| v as u32).collect();
        repair::repair(&self.g, &self.dist, &goals, plan, table, (budget, keep)).0
    }

    /// What the step from configuration `cur` to `next` costs plus what is left (the
    /// Monte-Carlo draws' measure, [`monte_carlo`]).
    pub fn step_cost(&self, cur: &[Node], next: &[Node]) -> u64 {
        let c = |v: &[Node]| v.iter().map(|&x| x as u32).collect::<Vec<u32>>();
        let goals: Vec<u32> = self.goals.iter().map(|&v| v as u32).collect();
        monte_carlo::step_cost(&c(cur), &c(next), &goals, &self.dist)
    }

    /// Searches a joint plan from `starts`; with the robot moves the search spent.
    pub fn solve(&self, starts: &[Node], seed: u64, budget: Budget) -> (Outcome, u64) {
        self.solve_among(starts, seed, budget, None)
    }

    /// [`Self::solve`], and when the search stops short (its budget or the deadline), the best
    /// partial plan: the steps from `starts` to the configuration it visited nearest the goals
    /// (the least sum of distances; `None` when none was nearer than the start). A caller may
    /// follow it and search again from there. With robots as wide as a cell a search that stops
    /// short is carried on knot by knot ([`untie`]): that may spend `budget` again, and half its
    /// time again past its deadline.
    pub fn solve_or_nearest(
        &self,
        starts: &[Node],
        seed: u64,
        budget: Budget,
    ) -> (Outcome, u64, Option<Vec<Vec<Node>>>) {
        let (outcome, spent, nearest, _) = self.solve_timed(starts, seed, budget);
        (outcome, spent, nearest)
    }

    /// [`Self::solve_or_nearest`], with the first plan the search found before its retries
    /// (when it found one from `starts` in one search: not after knots untied at separation 1.0).
    pub fn solve_timed(
        &self,
        starts: &[Node],
        seed: u64,
        budget: Budget,
    ) -> (Outcome, u64, Option<Vec<Vec<Node>>>, Option<FirstPlan>) {
        let mut nearest = None;
        if !self.g.straight_only {
            let want = Partials::nearest(&mut nearest);
            let mut first = None;
            let (outcome, spent) =
                self.solve_first(starts, seed, budget, (None, Some(want)), &mut first);
            return (outcome, spent, nearest, first);
        }
        // Robots as wide as a cell: the knots a search leaves are untied one by one; and without
        // blocks, with axis moves, a plan under MAPF's rule is run at this width by delays. The
        // cheaper of the two is kept; when the delayed plan is near the plan it delays
        // ([`DELAY_ENOUGH`]) the search at 1.0 may only spend [`DELAY_CHECK`] times the moves
        // the search under MAPF's rule spent (enough where it finds its plan straight away, as
        // on Berlin_1_256; where it must untie knots, as in warehouse aisles, it stops early).
        let began = std::time::Instant::now();
        let tried = self.delays && self.g.waits_by_node() && starts.len() <= DELAY_ROBOTS;
        let (delayed, before) = if tried {
            self.delayed(starts, seed, budget)
        } else {
            (None, 0)
        };
        let delayed_at = std::time::Instant::now();
        let delayed = delayed.map(|(d, narrow)| (cost(&d, &self.goals), d, narrow));
        let (delayed, cap) = match delayed {
            Some((dc, d, narrow)) if dc * 100 <= narrow * DELAY_ENOUGH => {
                (Some((dc, d)), before.saturating_mul(DELAY_CHECK))
            }
            d => (d.map(|(dc, d, _)| (dc, d)), u64::MAX),
        };
        // Otherwise the search at 1.0 keeps the time it had before the delays were tried (so it
        // finds what it found without them); the refinement has that much less.
        // The extension is at most a quarter of the search's own time, so that where the delays
        // failed after a long search the run's clock is not overrun (the planner's share of the
        // time left, plus untying's, stays below the run's limit).
        let budget = if tried {
            let spent_here = began.elapsed();
            Budget {
                robot_moves: budget.robot_moves.min(cap),
                deadline: budget
                    .deadline
                    .map(|d| d + spent_here.min(d.saturating_duration_since(began) / 4)),
                ..budget
            }
        } else {
            budget
        };
        let (outcome, spent, nearest) = untie::solve(self, starts, seed, budget);
        let spent = spent + before;
        // A delayed plan kept is the first plan, found when the delays gave it (the search at
        // 1.0 that ran after it was not needed for it).
        let by_delays = |dc| {
            Some(FirstPlan {
                at: delayed_at,
                cost: dc,
                by_delays: true,
            })
        };
        match (outcome, delayed) {
            (Outcome::Solved(p), Some((dc, d))) if dc < cost(&p, &self.goals) => {
                (Outcome::Solved(d), spent, None, by_delays(dc))
            }
            (Outcome::Solved(p), _) => (Outcome::Solved(p), spent, None, None),
            (_, Some((dc, d))) => (Outcome::Solved(d), spent, None, by_delays(dc)),
            (outcome, None) => (outcome, spent, nearest, None),
        }
    }

    /// Each robot's escape from `cur` among the blocks of `table`, for the robots a trap
    /// threatens (empty for the others): see [`escape`].
    pub fn escapes(&self, cur: &[Node], table: &BlockTable) -> Vec<Vec<u32>> {
        let cur: Vec<u32> = cur.iter().map(|&v| v as u32).collect();
        escape::escapes(&self.g, table, &cur)
    }

    /// [`Self::solve_among`], and when the search does not reach its end (a safe plan's steps:
    /// [`Until::Steps`]), the deepest partial plan it found: the steps from `starts` to the
    /// deepest configuration it visited (of equals, the nearest the goals; `None` when none was
    /// deeper than the start). Every move of it is one the table allows, so its first step
    /// keeps every robot that could be kept clear (and out of the blocks' traps) so, where the
    /// last resort ([`Self::cornered_step`]) would not.
    pub fn solve_among_or_deepest(
        &self,
        starts: &[Node],
        seed: u64,
        budget: Budget,
        among: Among<'_>,
    ) -> (Outcome, u64, Option<Vec<Vec<Node>>>) {
        let mut deepest = None;
        let want = Partials::nearest(&mut deepest);
        let (outcome, spent) = self.solve_with(starts, seed, budget, Some(among), Some(want));
        (outcome, spent, deepest)
    }

    /// [`Self::solve`], among the moving blocks when `among` is given.
    pub fn solve_among(
        &self,
        starts: &[Node],
        seed: u64,
        budget: Budget,
        among: Option<Among<'_>>,
    ) -> (Outcome, u64) {
        self.solve_with(starts, seed, budget, among, None)
    }

    fn solve_with(
        &self,
        starts: &[Node],
        seed: u64,
        budget: Budget,
        among: Option<Among<'_>>,
        nearest: Option<Partials<'_>>,
    ) -> (Outcome, u64) {
        self.solve_first(starts, seed, budget, (among, nearest), &mut None)
    }

    /// [`Self::solve_with`], writing to `found` when and at what cost the first search found
    /// its plan.
    fn solve_first(
        &self,
        starts: &[Node],
        seed: u64,
        budget: Budget,
        (among, nearest): (Option<Among<'_>>, Option<Partials<'_>>),
        found: &mut Option<FirstPlan>,
    ) -> (Outcome, u64) {
        let goals = &self.goals[..];
        let mut spent: u64 = 0;
        // Scattered once for all the retries: the paths depend on the starts alone. Under a
        // deadline the scattering may take a third of the search's time (then the robots not
        // reached get no path: PIBT chooses for them as without). Half of it (LaCAM3 gives it
        // half of all the time left) let Berlin_1_256 × 1,000's first search run out of time
        // under load (issue 10, session 9).
        let c: Vec<u32> = starts.iter().map(|&v| v as u32).collect();
        let until = budget.deadline.map(|d| {
            let now = std::time::Instant::now();
            now + d.saturating_duration_since(now) / 3
        });
        let spread =
            (among.is_none() && self.scatter).then(|| Scatter::new(&self.g, &self.dist, &c, until));
        let spread = spread.as_ref();
        let first = search(
            self,
            starts,
            (seed, 2),
            budget,
            (among, spread, None),
            &mut spent,
            nearest,
        );
        let Outcome::Solved(mut best) = first else {
            return (first, spent);
        };
        // PIBT's ties are broken at random, and the sums of costs of differently drawn plans
        // spread by a few percent: search again with other draws, within a small share of the
        // budget, and keep the cheapest plan. Each retry gets at most what the first one spent.
        let once = spent;
        let mut best_cost = cost(&best, goals);
        // Among blocks and off MAPF's rule as before: the new rules are measured on static
        // searches at separation 0.7 only.
        let large = among.is_none() && self.g.node_rule && starts.len() >= RETRY_LARGE;
        let retries = if large && self.near_the_bound(starts, best_cost) {
            0
        } else {
            budget.retries.min(RETRIES) as u64
        };
        let (slack, all) = retry_room(large, once);
        let cap = spent + (retries * once).min(all);
        *found = Some(FirstPlan {
            at: std::time::Instant::now(),
            cost: best_cost,
            by_delays: false,
        });
        for k in 0..retries {
            if spent + once > cap.min(budget.robot_moves) {
                break;
            }
            let retry = Budget {
                robot_moves: (spent + once + slack).min(budget.robot_moves),
                ..budget
            };
            let with = (among, spread, None);
            match search(self, starts, (seed, 3 + k), retry, with, &mut spent, None) {
                Outcome::Solved(plan) => {
                    let c = cost(&plan, goals);
                    if c < best_cost {
                        (best, best_cost) = (plan, c);
                    }
                }
                Outcome::Deadline => break,
                _ => {}
            }
        }
        (Outcome::Solved(best), spent)
    }
}

/// Searches a joint plan that takes robots from `starts` to `goals` (workspace nodes, all
/// distinct) keeping `sep` between every two robots at every instant; with the robot moves the
/// search spent. (A [`Fleet`] made for one search.)
pub fn solve(
    ws: &Workspace,
    starts: &[Node],
    goals: &[Node],
    sep: f64,
    seed: u64,
    budget: Budget,
) -> (Outcome, u64) {
    Fleet::new(ws, goals, sep).solve(starts, seed, budget)
}

/// The separation of the fleet under MAPF's rule whose plans are delayed for robots as wide as a
/// cell ([`Fleet::narrow`]): the benchmark's 0.7, below half a diagonal, so that a robot may
/// follow one that turns.
pub const NARROW: f64 = 0.7;

/// Percent of the sum of costs of the plan made under MAPF's rule within which its delayed run
/// at separation 1.0 leaves the search at 1.0 only a short budget ([`DELAY_CHECK`],
/// [`Fleet::solve_timed`]). On the reference instances (issue 10, session 10; `catswarm run`,
/// scen 1–5) the delayed plans within 1.3 × their plan (warehouse-10-20-10-2-1 × 250 / 500
/// 1.02–1.16, maze-32-32-2 × 50, random-32-32-10 × 100) were cheaper than the search at 1.0
/// found (on warehouse × 500 2.2–3.1 × cheaper, and that search took 5–6 s of a 10 s limit),
/// but on Berlin_1_256 × 1,000 (1.17 ×) the search at 1.0 found a plan 4% cheaper at once;
/// beyond 1.3 × the search at 1.0 has its whole budget (den312d × 500: delayed 8–9 × its plan,
/// the search at 1.0 about 1.8 ×).
pub const DELAY_ENOUGH: u64 = 130;
/// Robots up to which a static search at separation 1.0 tries the delayed plan (issue 10's
/// target at 1.0 is up to 500 robots). On Berlin_1_256 × 1,000 the search at 1.0 finds a plan
/// within 1.2 × the bound at once, and the search under MAPF's rule before it (its scattering
/// alone takes seconds there) cost the bench's 10 s limit four of five instances under load.
pub const DELAY_ROBOTS: usize = 500;
/// Times the moves of the search under MAPF's rule that the search at 1.0 may spend when the
/// delayed plan is within [`DELAY_ENOUGH`].
pub const DELAY_CHECK: u64 = 2;

/// Robots from which a search reads the clock at every configuration it generates.
const LARGE_FLEET: usize = 100;

/// Failed constraints after which a search among blocks gives a configuration up.
pub const NODE_FAILS: u32 = 8;
/// Steps ahead a block near a robot puts it early in the order of a search among blocks.
const NEAR_STEPS: usize = 4;

/// Searches made after the first plan is found, each with its own random draws.
pub const RETRIES: usize = 8;
/// Robot moves all retries of one solve may spend together.
pub const RETRY_BUDGET: u64 = 1_000_000;

/// Robots from which, without blocks and under MAPF's rule ([`Graph::node_rule`]), a retry may spend a third more than the first search
/// ([`RETRY_SLACK`]), all the retries together [`RETRY_BUDGET_LARGE`], and a first plan near the
/// lower bound is not retried ([`RETRY_EXCESS`]).
pub const RETRY_LARGE: usize = 500;
/// A retry of a large fleet may spend the first search's moves and `1 / RETRY_SLACK` of them
/// more. A search of hundreds of robots hardly backtracks (warehouse-10-20-10-2-1 × 1,000: 433
/// configurations for a plan 386 steps long), so a retry held to the first one's moves failed as
/// soon as its plan was a step longer: on warehouse × 1,000 and Berlin_1_256 × 1,000 no retry
/// ever ended (issue 10, session 9). With a third more they end, and on warehouse × 1,000 their
/// plans spread by 4–7% (random-4: first plan 168,235, a retry's 156,835).
pub const RETRY_SLACK: u64 = 3;
/// Robot moves all retries of one solve of a large fleet may spend together (about four retries of
/// 1,000 robots over 450 steps).
pub const RETRY_BUDGET_LARGE: u64 = 2_500_000;

/// Percent above the lower bound within which a large fleet's first plan is not retried
/// ([`Fleet::near_the_bound`]).
pub const RETRY_EXCESS: u64 = 5;

/// A retry's moves beyond the first search's `once`, and all the retries' moves, for a static
/// search of a `large` fleet ([`RETRY_LARGE`] robots or more) or any other.
fn retry_room(large: bool, once: u64) -> (u64, u64) {
    if large {
        (once / RETRY_SLACK, RETRY_BUDGET_LARGE)
    } else {
        (0, RETRY_BUDGET)
    }
}

/// A plan's sum of costs as the report counts it: each robot's arrival, the first step from
/// which it stays on its goal.
pub fn cost(plan: &[Vec<Node>], goals: &[Node]) -> u64 {
    (0..goals.len())
        .map(|i| {
            plan.iter()
                .rposition(|c| c[i] != goals[i])
                .map_or(0, |t| t as u64 + 1)
        })
        .sum()
}

/// Visits without one nearer the goals after which a search at separation 1.0 that has gone
/// deep stops ([`Nearest::stalled`]).
const STALL: u32 = 2_000;

/// A plan: one configuration per step.
type Plan = Vec<Vec<Node>>;

/// Where a search that stops short writes its partial plans: the one to the configuration
/// nearest the goals, and (`early`) the ones to the nearest within a depth, twice and four
/// times that depth (shallowest first).
struct Partials<'a> {
    nearest: &'a mut Option<Plan>,
    early: Option<(&'a mut Vec<Plan>, u32)>,
}

impl<'a> Partials<'a> {
    fn nearest(out: &'a mut Option<Plan>) -> Partials<'a> {
        Partials {
            nearest: out,
            early: None,
        }
    }
}

/// `seed` mixed with `k` (a step, a round): the seed of one of many searches made from one
/// scenario seed, each its own and the same on every run.
pub(crate) fn mix_seed(seed: u64, k: u64) -> u64 {
    seed ^ k.wrapping_mul(0x9E37_79B9_7F4A_7C15)
}

/// The search's generator and what it aims at: PIBT among the blocks, or along the scattered
/// paths, and for a knot untied alone ([`untie::Local`]) the robots that move and their targets.
type With<'a> = (
    Option<Among<'a>>,
    Option<&'a Scatter>,
    Option<&'a untie::Local>,
);

fn search(
    fleet: &Fleet<'_>,
    starts: &[Node],
    (seed, stream): (u64, u64),
    budget: Budget,
    (among, spread, local): With<'_>,
    spent: &mut u64,
    nearest: Option<Partials<'_>>,
) -> Outcome {
    let n = starts.len();
    let (g, dist) = (&fleet.g, &fleet.dist[..]);
    if (0..n).any(|i| dist[i][starts[i]] == FAR) {
        return Outcome::NoPlan;
    }
    let goal = untie::targets(fleet, local);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    let table = among.map(|a| a.table);
    let start: Rc<[u32]> = starts.iter().map(|&v| v as u32).collect();
    let mut pibt = generator(fleet, among, spread);
    // Among the blocks a configuration is a different place at each step the table knows (its
    // safe moves differ); from the horizon on, the same as without blocks.
    let horizon = table.map_or(0, |t| t.horizon() as u32);
    let key = |config: &Rc<[u32]>, depth: u32| -> Rc<[u32]> {
        match table {
            None => config.clone(),
            Some(_) => config.iter().copied().chain([depth.min(horizon)]).collect(),
        }
    };
    let until = among.map_or(Until::Home, |a| a.until);
    let mut visits: Vec<Visit> = Vec::new();
    let mut constraints: Vec<Constraint> = vec![Constraint::ROOT];
    let mut seen: HashMap<Rc<[u32]>, u32, BuildHasherDefault<Words>> = HashMap::default();

    let priority: Vec<f32> = match among.and_then(|a| a.priority) {
        Some(p) => p.to_vec(),
        None => fleet.first_priority(starts),
    };
    seen.insert(key(&start, 0), 0);
    visits.push(visit(start, ROOT, 0, priority, (table, pibt.escape, local)));
    let mut open: Vec<u32> = vec![0];
    let mut fixed: Vec<(u32, u32)> = Vec::new();
    let mut rounds: u64 = 0;
    let deepest = table.is_some() && matches!(until, Until::Steps(_));
    let mut near = nearest.map(|out| Nearest::new(out, dist, &visits[0].config, deepest));

    while let Some(&top) = open.last() {
        rounds += 1;
        let late = past_deadline(budget, rounds, n);
        let stalled = near.as_ref().is_some_and(|s| s.stalled(&visits, top));
        if late || *spent >= budget.robot_moves || stalled {
            if let Some(near) = near {
                near.write(&visits);
            }
            return if late {
                Outcome::Deadline
            } else {
                Outcome::Budget
            };
        }
        let v = &mut visits[top as usize];
        let far_enough = matches!(until, Until::Steps(d) if v.depth as usize >= d);
        if *v.config == *goal || far_enough {
            return Outcome::Solved(backtrack(&visits, top));
        }
        let Some(c) = v.tree.pop_front() else {
            open.pop();
            continue;
        };
        grow(&mut constraints, v, c, g, table, &mut rng);
        fixed_by(&constraints, c, &mut fixed);
        untie::fix(local, &visits[top as usize].config, &mut fixed);
        let config = visits[top as usize].config.clone();
        let order = std::mem::take(&mut visits[top as usize].order);
        let depth = visits[top as usize].depth;
        pibt.step = depth as usize + 1;
        // Among blocks one draw: the searches there are many and short (a step's safe plan).
        let draws = if table.is_some() { 1 } else { fleet.draws };
        let (next, made) = monte_carlo::best_of(
            &mut pibt,
            (&config, &order, &fixed),
            (&goal, dist),
            draws,
            &mut rng,
        );
        visits[top as usize].order = order;
        *spent += made * local.map_or(n, untie::Local::movers) as u64;
        let Some(next) = next else {
            // Among blocks a configuration can be a trap that only a deep tree of constraints
            // would get out of: after a few failures the search backs up and leaves it another
            // way (not complete any more, but a whole tree of 9^k constraints never ends).
            let v = &mut visits[top as usize];
            v.fails += 1;
            if table.is_some() && v.fails >= NODE_FAILS {
                v.tree.clear();
            }
            continue;
        };
        let next: Rc<[u32]> = next.into();
        let next_key = key(&next, depth + 1);
        if let Some(&id) = seen.get(&next_key) {
            open.push(id);
            continue;
        }
        let priority = child_priority(&visits[top as usize].priority, &next, &goal);
        let id = visits.len() as u32;
        if let Some(near) = near.as_mut() {
            near.offer(&next, id, depth + 1, dist);
        }
        visits.push(visit(
            next,
            top,
            depth + 1,
            priority,
            (table, pibt.escape, local),
        ));
        seen.insert(next_key, id);
        open.push(id);
    }
    near.map_or(Outcome::NoPlan, |n| n.exhausted(&visits))
}

/// The configuration generator of a search: among the blocks (with the escapes planned from
/// them), along scattered paths, or plain PIBT.
fn generator<'g>(
    fleet: &'g Fleet<'_>,
    among: Option<Among<'g>>,
    spread: Option<&'g Scatter>,
) -> Pibt<'g> {
    let (g, dist) = (&fleet.g, &fleet.dist[..]);
    let mut pibt = match (among, spread) {
        (Some(a), _) => Pibt::among(g, dist, a.table).with_escapes(a.escape),
        (None, Some(s)) => Pibt::scattered(g, dist, s),
        (None, None) => Pibt::new(g, dist),
    };
    pibt.acyclic = fleet.acyclic;
    pibt
}

/// Whether a search of `n` robots in its round `rounds` is past its deadline. The clock is read
/// every round for a large fleet (a generation of 1,000 robots takes milliseconds: 64 of them
/// overran the deadline by a fifth of a second), else every 64.
fn past_deadline(budget: Budget, rounds: u64, n: usize) -> bool {
    (rounds % 64 == 0 || n >= LARGE_FLEET)
        && budget
            .deadline
            .is_some_and(|d| std::time::Instant::now() >= d)
}

/// The visit nearest the goals so far, by the sum of the robots' distances (or, `deepest`, the
/// deepest, then the nearest: for a safe plan among the blocks, where every step of it is clear;
/// a whole search among them wants the nearest, as without them), for a caller that asked for
/// the best partial plan of a search that stops short.
struct Nearest<'a> {
    out: &'a mut Option<Vec<Vec<Node>>>,
    h: u64,
    depth: u32,
    id: u32,
    deepest: bool,
    /// The same within depths: the output, the first depth, and the best so far within it,
    /// twice and four times it (sum, visit).
    early: Option<(&'a mut Vec<Plan>, u32)>,
    early_best: [(u64, u32); 3],
}

impl<'a> Nearest<'a> {
    fn new(want: Partials<'a>, dist: &[Vec<u32>], start: &[u32], deepest: bool) -> Nearest<'a> {
        let h = sum_of_distances(dist, start);
        Nearest {
            out: want.nearest,
            h,
            depth: 0,
            id: 0,
            deepest,
            early: want.early,
            early_best: [(h, 0); 3],
        }
    }

    /// Keeps visit `id` (its configuration `c`, `depth` steps from the start) when it is better
    /// than any before (the first of equals: the shallowest, or the first found).
    fn offer(&mut self, c: &[u32], id: u32, depth: u32, dist: &[Vec<u32>]) {
        if self.deepest && depth < self.depth {
            return;
        }
        let h = sum_of_distances(dist, c);
        let cap = self.early.as_ref().map_or(0, |e| e.1);
        for (k, best) in self.early_best.iter_mut().enumerate() {
            if depth <= cap << k && h < best.0 {
                *best = (h, id);
            }
        }
        if h < self.h || (self.deepest && depth > self.depth) {
            (self.h, self.depth, self.id) = (h, depth, id);
        }
    }

    /// Robots as wide as a cell (when the early partial plans are asked for): whether the
    /// search has gone twice as deep as the first of their depths, at visit `top`, and none of
    /// the last [`STALL`] visits came nearer the goals. Its knots then cycle, each at its own
    /// pace, and the rest of the budget is better spent untying them ([`untie`]).
    fn stalled(&self, visits: &[Visit], top: u32) -> bool {
        self.early.as_ref().is_some_and(|e| {
            visits[top as usize].depth > 2 * e.1 && visits.len() as u32 - self.id > STALL
        })
    }

    /// A search that ran out of configurations to try: no plan, but among the blocks (`deepest`)
    /// its deepest steps are still worth taking.
    fn exhausted(self, visits: &[Visit]) -> Outcome {
        if self.deepest {
            self.write(visits);
        }
        Outcome::NoPlan
    }

    /// The steps to the nearest visit, unless that is the start.
    fn write(self, visits: &[Visit]) {
        if self.id != 0 {
            *self.out = Some(backtrack(visits, self.id));
        }
        if let Some((out, _)) = self.early {
            let mut ids: Vec<u32> = self.early_best.iter().map(|b| b.1).collect();
            ids.dedup();
            out.extend(
                ids.into_iter()
                    .filter(|&id| id != 0)
                    .map(|id| backtrack(visits, id)),
            );
        }
    }
}

fn sum_of_distances(dist: &[Vec<u32>], c: &[u32]) -> u64 {
    c.iter()
        .enumerate()
        .map(|(i, &v)| dist[i][v as usize] as u64)
        .sum()
}

/// Grows the constraint tree below `c` by the next robot in the visit's order: every node it may
/// take (among blocks, only the moves the table leaves clear), in an order drawn from `rng`.
fn grow(
    constraints: &mut Vec<Constraint>,
    v: &mut Visit,
    c: u32,
    g: &Graph<'_>,
    table: Option<&BlockTable>,
    rng: &mut ChaCha8Rng,
) {
    let depth = constraints[c as usize].depth as usize;
    if depth >= v.order.len() {
        return;
    }
    let who = v.order[depth];
    let at = v.config[who as usize];
    let mut next: Vec<u32> = g.neighbors(at).to_vec();
    next.push(at);
    if let Some(t) = table {
        // A move the blocks cut can never be part of a valid configuration.
        let s = v.depth as usize + 1;
        next.retain(|&w| t.allowed(s, at, w));
    }
    next.shuffle(rng);
    for node in next {
        v.tree.push_back(constraints.len() as u32);
        constraints.push(Constraint {
            parent: c,
            who,
            node,
            depth: depth as u32 + 1,
        });
    }
}

/// The (robot, node) pairs constraint `c` and its ancestors fix, deepest first.
fn fixed_by(constraints: &[Constraint], c: u32, fixed: &mut Vec<(u32, u32)>) {
    fixed.clear();
    let mut k = c;
    while constraints[k as usize].parent != ROOT {
        let x = &constraints[k as usize];
        fixed.push((x.who, x.node));
        k = x.parent;
    }
}

/// A child's priorities: a robot on its goal keeps only the fraction (its tie-break), every other
/// robot gains one (PIBT's rule).
fn child_priority(parent: &[f32], next: &[u32], goal: &[u32]) -> Vec<f32> {
    parent
        .iter()
        .zip(next.iter().zip(goal))
        .map(|(&p, (a, b))| if a == b { p.fract() } else { p + 1.0 })
        .collect()
}

/// A new visit with its root constraint (none fixed) and its order: highest priority first,
/// robots that must leave their node (`first`: a block takes it) before all others; only the
/// robots of a knot untied alone (`local`).
fn visit(
    config: Rc<[u32]>,
    parent: u32,
    depth: u32,
    priority: Vec<f32>,
    (table, escape, local): (Option<&BlockTable>, &[Vec<u32>], Option<&untie::Local>),
) -> Visit {
    // Highest priority first, of equals the lower index: each robot's key packed above its
    // index, so an unstable sort of the words gives the stable sort's order (a search spent
    // about a tenth of its instructions sorting 400 robots by their priorities).
    let mut keyed: Vec<u64> = (0..config.len() as u32)
        .filter(|&i| local.is_none_or(|l| l.moves[i as usize]))
        .map(|i| (!ordered_bits(priority[i as usize]) as u64) << 32 | i as u64)
        .collect();
    keyed.sort_unstable();
    let mut order: Vec<u32> = keyed.into_iter().map(|k| k as u32).collect();
    if let Some(t) = table {
        // A stable sort: among the robots that must leave, and among the rest, priority decides.
        // Robots a block comes near over the next few steps next: the constraints LaCAM grows
        // one robot at a time then reach them first, where a trap among the blocks is undone.
        let s = depth as usize + 1;
        let soon = |v: u32| (s..s + NEAR_STEPS).any(|k| t.near(k, v));
        // Robots on their escape from a trap next (see [`escape`]).
        let escaping = |i: usize, v: u32| escape::on_escape(escape, i, s, v);
        order.sort_by_key(|&i| {
            let v = config[i as usize];
            (t.safe(s, v, v), !escaping(i as usize, v), !soon(v))
        });
    }
    Visit {
        config,
        parent,
        depth,
        priority,
        order,
        tree: VecDeque::from([0]),
        fails: 0,
    }
}

/// `x`'s bits as an unsigned word in [`f32::total_cmp`]'s order.
#[inline]
fn ordered_bits(x: f32) -> u32 {
    let b = x.to_bits();
    if b >> 31 == 1 {
        !b
    } else {
        b | 1 << 31
    }
}

/// A hash of the search's configurations (a robot's node per word) eight bytes at a time: std's
/// SipHash took about a twentieth of a search's instructions, and the keys are no attacker's.
#[derive(Default)]
struct Words(u64);

impl Hasher for Words {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        let mut chunks = bytes.chunks_exact(8);
        for c in &mut chunks {
            self.write_u64(u64::from_le_bytes(c.try_into().expect("eight bytes")));
        }
        for &b in chunks.remainder() {
            self.write_u64(b as u64);
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

fn backtrack(visits: &[Visit], mut at: u32) -> Vec<Vec<Node>> {
    let mut out = Vec::new();
    while at != ROOT {
        let v = &visits[at as usize];
        out.push(v.config.iter().map(|&x| x as Node).collect());
        at = v.parent;
    }
    out.reverse();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A retry of a large fleet may spend a third more than the first search (held to the same
    /// moves, no retry of warehouse-10-20-10-2-1 × 1,000 ever ended), with more for all the
    /// retries; a smaller fleet's retries are as before.
    #[test]
    fn a_retry_of_a_large_fleet_may_spend_more_than_the_first_search() {
        assert_eq!(retry_room(false, 90_000), (0, RETRY_BUDGET));
        assert_eq!(retry_room(true, 450_000), (150_000, RETRY_BUDGET_LARGE));
    }
}
