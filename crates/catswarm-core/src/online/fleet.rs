//! Following the fleet's joint plan ([`crate::lacam`]), beyond the paper. On a grid map every
//! robot starts on a node, so the whole fleet can be planned together before the first step;
//! the robots then follow that plan in lockstep for as long as the blocks leave it clear. When a
//! block would come near a planned move within [`HORIZON`] steps, the plan is dropped and the
//! reactive layer (collision detection, the cat swarm's seek and track modes, escapes, pushes)
//! takes over; once every robot stands on a node again, the fleet is planned anew from there.
//!
//! Among moving blocks ([`Planner::step_among`]) the plan is made with the blocks: every step the
//! blocks' foreseen motion is a [`BlockTable`], the plan being followed is checked against it, and
//! when a block would cut it the fleet is planned again from where it stands, with the table;
//! the reactive layer is not needed.

use std::time::Instant;

use crate::geometry::Point;
use crate::lacam::{self, Among, BlockTable, Budget, Fleet, Outcome, Until};
use crate::online::bot::Bot;
use crate::online::view::StepView;
use crate::run::{CorneredAt, JointPlan};
use crate::scenario::{Method, Scenario};
use crate::workspace::{Node, Workspace};

/// Steps ahead a followed plan must be clear of the blocks (the reactive layer then has these
/// steps to get a robot out of a block's way).
pub(crate) const HORIZON: usize = 3;
/// Steps between two searches after a plan was dropped.
pub(crate) const REPLAN_EVERY: usize = 16;
/// Robot moves (configurations generated times robots) all of a run's searches may spend
/// together, at the least: deterministic, and about 6 s here (PIBT makes about 1.3 million robot
/// moves a second on this machine; a plan for 1,000 robots on Berlin_1_256 takes 0.3–0.7 million).
pub(crate) const SEARCH_BUDGET: u64 = 8_000_000;
/// Configurations all of a run's searches may generate together (times the robots: the run's
/// budget grows with the fleet, never below [`SEARCH_BUDGET`]).
pub(crate) const RUN_CONFIGS: u64 = 40_000;
/// Configurations one search may generate (times the robots, never below a quarter of
/// [`SEARCH_BUDGET`]): a search that fails leaves the rest of the run's budget to the next,
/// which starts where its best partial plan ends.
pub(crate) const SEARCH_CONFIGS_EACH: u64 = 20_000;

/// A* expansions per robot the refinement of a static plan may make without a deadline
/// ([`lacam::Refine`]; deterministic: 200 robots about a second here), at most
/// [`REFINE_EXPANSIONS`] in all. With a deadline (the bench's time limit) it has [`REFINE_SHARE`]
/// of the time left instead.
pub(crate) const REFINE_PER_ROBOT: u64 = 5_000;
pub(crate) const REFINE_EXPANSIONS: u64 = 20_000_000;
/// The share of the time left before the deadline the refinement may take: the rest is the
/// run's, to follow the plan.
pub(crate) const REFINE_SHARE: f64 = 0.7;

/// Seconds the run takes to follow one robot's step of a plan, with room for load: measured
/// (issue 10) 2.9–3.6 µs on Berlin_1_256 × 1,000 on a quiet machine (session 4's reference run,
/// which had no time to refine: online seconds less the search, over robots × steps, the
/// distance tables included) and 4.8 µs on warehouse-10-20-10-2-1 × 1,000 under load (session
/// 5); about twice the quiet figure here. The refinement leaves twice this per
/// robot-step of the plan before the deadline (the refined plan may be a little longer, and a
/// loaded machine slower), so that the plan can still be followed to its end. (It was 30 µs,
/// from a den312d run whose figure included the reactive layer: then 1,000 robots × 300 steps
/// left no time to refine at a 10 s limit.)
pub(crate) const FOLLOW_SECONDS: f64 = 6e-6;
/// [`FOLLOW_SECONDS`] under MAPF's rule ([`lacam::Fleet::checks_by_node`]), where the refined
/// plan's final check is one pass over the robots a step: measured (issue 10, session 9, load
/// about 7) 0.2–0.4 µs a robot-step to follow the plan on warehouse-10-20-10-2-1 and Berlin_1_256
/// × 1,000, so this is five to ten times that (under load 11–16 those runs ended 0.3–0.6 s
/// before a 10 s deadline with half of it). With the 6 µs the refinement of those stopped with
/// 4.5–6.7 s of a 10 s limit left unused; the general rule's check still scans the robots
/// around each (about 2 µs a robot-step under load), so it keeps [`FOLLOW_SECONDS`].
pub(crate) const FOLLOW_SECONDS_BY_NODE: f64 = 2e-6;

/// The refinement's budget for a plan of `robots` over `steps`, each robot-step to be followed
/// in `follow` seconds: see [`REFINE_PER_ROBOT`] and [`FOLLOW_SECONDS`].
fn refine_budget(
    (robots, steps): (usize, usize),
    follow: f64,
    deadline: Option<std::time::Instant>,
) -> lacam::Refine {
    let now = std::time::Instant::now();
    match deadline {
        Some(d) => {
            let follow = std::time::Duration::from_secs_f64(2.0 * follow * (robots * steps) as f64);
            let share = now + d.saturating_duration_since(now).mul_f64(REFINE_SHARE);
            lacam::Refine {
                expansions: u64::MAX,
                stop: Some(share.min(d.checked_sub(follow).unwrap_or(now)).max(now)),
            }
        }
        None => lacam::Refine {
            expansions: (REFINE_PER_ROBOT * robots as u64).min(REFINE_EXPANSIONS),
            stop: None,
        },
    }
}

/// Seconds to leave per robot-step of a static plan for the run to follow it after the
/// refinement: [`FOLLOW_SECONDS_BY_NODE`] where the refined plan is checked by node, else
/// [`FOLLOW_SECONDS`].
fn follow_seconds(fleet: &Fleet<'_>) -> f64 {
    if fleet.checks_by_node() {
        FOLLOW_SECONDS_BY_NODE
    } else {
        FOLLOW_SECONDS
    }
}

/// Steps of the blocks' motion the planner foresees among blocks (the table's horizon).
pub(crate) const TABLE_STEPS: usize = 62;
/// Steps ahead a followed plan is checked against the blocks, every step, among blocks.
pub(crate) const FOLLOW_CHECK: usize = 8;
/// Steps a safe plan keeps the fleet clear of the blocks, when a whole plan is out of reach.
pub(crate) const SAFE_STEPS: usize = 8;
/// Configurations one whole search among blocks may generate (times the robots: its budget).
pub(crate) const SEARCH_CONFIGS: u64 = 4_000;
/// A* expansions the refinement of a whole plan among blocks may make ([`Fleet::refine_among`];
/// deterministic): this many per robot away from its goal, at most [`REFINE_AMONG_PER_ROBOT`]
/// per robot of the fleet (measured on room-32-32-4 × 50, 10 blocks: every robot home at step
/// 857 with 1,000 per robot away, 413 with these, 249 with 1,000 per robot of the fleet, which
/// made a run that never ends, empty-32-32 × 100 with 20 blocks at 1.0, 3 times slower).
pub(crate) const REFINE_AMONG_PER_AWAY: u64 = 5_000;
pub(crate) const REFINE_AMONG_PER_ROBOT: u64 = 1_000;
/// And at most this many in all: a round replans 8 robots, so in a large fleet the expansions
/// buy little (Berlin_1_256 × 1,000 with 100 blocks: 1,000,000 expansions, 1.3 s, cut SoC by
/// 1.2%, and six such refinements were 5.9 of the run's 7.5 online seconds), and the plan is
/// searched again at the next cut by a block anyway. Fleets up to 250 robots are not touched.
pub(crate) const REFINE_AMONG_MAX: u64 = 250_000;
/// A* expansions per robot of the fleet that timing a whole plan's end among blocks may make
/// ([`Fleet::arrive_among`]; deterministic).
pub(crate) const ARRIVE_PER_ROBOT: u64 = 1_000;
/// Steps between two tries at timing the end of a followed whole plan that ends past the
/// table's horizon ([`Planner::arrive_again`]).
pub(crate) const ARRIVE_EVERY: usize = 8;
/// A* expansions per robot of the fleet that repairing a whole plan the table cuts may make
/// ([`Fleet::repair_among`]; deterministic).
pub(crate) const REPAIR_PER_ROBOT: u64 = 1_000;
/// The share of the time left before the deadline one repair may take: when it fails, the
/// whole search that follows has its own share ([`WHOLE_SHARE`]) of what is left.
pub(crate) const REPAIR_SHARE: f64 = 0.25;
/// Configurations a safe search may generate.
pub(crate) const SAFE_CONFIGS: u64 = 64;
/// The share of the time left before the deadline one whole search among blocks may take.
pub(crate) const WHOLE_SHARE: f64 = 0.25;

/// The plan being followed: every robot's position at each step, the current one at `at`.
pub(super) struct FleetPlan {
    configs: Vec<Vec<Point>>,
    at: usize,
    /// A partial plan: the best a search found before its budget ran out, to the configuration
    /// nearest the goals; the fleet is planned again where it ends.
    pub(super) partial: bool,
}

impl FleetPlan {
    /// Whether the plan's next steps keep every robot clear of the blocks' foreseen motion.
    pub(super) fn clear(&self, view: &StepView<'_>) -> bool {
        let h = HORIZON
            .min(self.configs.len() - 1 - self.at)
            .min(view.future.len() - 1);
        (1..=h).all(|s| {
            let (a, b) = (&self.configs[self.at + s - 1], &self.configs[self.at + s]);
            a.iter()
                .zip(b)
                .all(|(&p, &q)| view.clear_of_blocks(p, q, s))
        })
    }

    /// Moves on by one step: every robot's next position.
    pub(super) fn advance(&mut self) -> &[Point] {
        self.at += 1;
        &self.configs[self.at]
    }

    /// Whether the last position of the plan has been reached.
    pub(super) fn done(&self) -> bool {
        self.at + 1 >= self.configs.len()
    }
}

/// When the fleet is planned, and what is left to spend on it.
pub(super) struct Planner<'w> {
    /// The grid and the robots' distances to their goals, made at the first search.
    fleet: Option<Fleet<'w>>,
    enabled: bool,
    left: u64,
    next_try: usize,
    /// Searches made so far.
    searches: usize,
    /// Among blocks: the plan being followed (nodes, one configuration per step), its step, and
    /// whether it is whole (to the goals) or only safe (a few steps, replaced every step).
    among: Option<(Vec<Vec<Node>>, usize, bool)>,
    /// Among blocks: the plan the fleet followed last, kept while another is searched (a safe
    /// plan is searched again every step; a whole one the table now cuts is dropped): its steps
    /// the table still allows are the fallback when the new search comes short.
    spare: Option<(Vec<Vec<Node>>, usize)>,
    /// Among blocks: PIBT's priorities, carried from step to step.
    priority: Vec<f32>,
    /// The first static plan: its first solution and its refinement.
    pub(super) refined: Option<JointPlan>,
}

impl<'w> Planner<'w> {
    /// Joint plans are made for `method = "catswarm"` on a grid map.
    pub(super) fn new(sc: &Scenario) -> Planner<'w> {
        Planner {
            fleet: None,
            enabled: sc.sim.method == Method::Catswarm && sc.world.map.is_some(),
            left: SEARCH_BUDGET.max(RUN_CONFIGS * sc.robots.len() as u64),
            next_try: 0,
            searches: 0,
            among: None,
            spare: None,
            priority: Vec::new(),
            refined: None,
        }
    }

    /// Whether the fleet moves by [`Self::step_among`]: a joint plan among moving blocks.
    pub(super) fn among_blocks(&self, sc: &Scenario) -> bool {
        self.enabled && !sc.moving.is_empty()
    }

    /// The grid and the distances, made at the first call; `None` when a goal is off the grid's
    /// nodes (possible on a map only when written by hand), and then never again.
    fn fleet(&mut self, sc: &Scenario, ws: &'w Workspace, bots: &[Bot]) -> Option<&Fleet<'w>> {
        if self.fleet.is_none() && self.enabled {
            let Some(goals) = bots
                .iter()
                .map(|b| ws.node_at(b.goal))
                .collect::<Option<Vec<Node>>>()
            else {
                self.enabled = false;
                return None;
            };
            // Without blocks a plan at separation 1.0 may be one made under MAPF's rule and
            // delayed (lacam/delay.rs); among them the searches are as before.
            let fleet = Fleet::new(ws, &goals, sc.sim.robot_separation);
            self.fleet = Some(fleet.with_delays(sc.moving.is_empty()));
        }
        self.fleet.as_ref()
    }

    /// A plan from where the robots stand at step `t`, when one may be searched now: every
    /// robot on a node and none in the middle of an escape or a scripted manoeuvre.
    pub(super) fn search(
        &mut self,
        t: usize,
        sc: &Scenario,
        ws: &'w Workspace,
        bots: &[Bot],
        deadline: Option<std::time::Instant>,
    ) -> Option<FleetPlan> {
        if !self.enabled || t < self.next_try || self.left == 0 {
            return None;
        }
        if bots.iter().all(|b| b.pos == b.goal)
            || bots
                .iter()
                .any(|b| b.evade.is_some() || !b.script.is_empty())
        {
            return None;
        }
        let starts: Vec<Node> = bots
            .iter()
            .map(|b| ws.node_at(b.pos))
            .collect::<Option<_>>()?;
        self.fleet(sc, ws, bots)?;
        let fleet = self.fleet.as_ref()?;
        self.next_try = t + REPLAN_EVERY;
        self.searches += 1;
        let n = bots.len() as u64;
        let budget = Budget {
            robot_moves: self
                .left
                .min((SEARCH_BUDGET / 4).max(SEARCH_CONFIGS_EACH * n)),
            // Only the first plan is worth the retries: a later one is likely cut short by a block.
            retries: if self.searches == 1 {
                lacam::RETRIES
            } else {
                0
            },
            // One search never takes all the time left: half of it, then its best partial plan.
            deadline: deadline.map(|d| {
                let now = std::time::Instant::now();
                now + d.saturating_duration_since(now) / 2
            }),
        };
        let seed = lacam::mix_seed(sc.seed, t as u64);
        let began = std::time::Instant::now();
        let (mut outcome, spent, nearest, found) = fleet.solve_timed(&starts, seed, budget);
        self.left = self.left.saturating_sub(spent);
        if let Outcome::Solved(plan) = &mut outcome {
            // The first solution is the first plan found (LaCAM3's initial solution), before the
            // retries with other draws; where the solve does not tell (knots untied at 1.0), the
            // plan after them.
            let first = found
                .map_or(began.elapsed(), |f| f.at - began)
                .as_secs_f64();
            let steps = plan.len();
            let (better, done) = fleet.refine(
                std::mem::take(plan),
                seed,
                refine_budget((starts.len(), steps), follow_seconds(fleet), deadline),
            );
            *plan = better;
            // Only a plan from the run's start (step 1 is the first move) is the run's first
            // solution: one found after partial plans covers the last leg alone, and its cost is
            // not the run's.
            if t == 1 {
                self.refined.get_or_insert(JointPlan {
                    first_seconds: first,
                    first_sum_of_costs: found.map_or(done.first_cost, |f| f.cost),
                    first_by_delays: found.is_some_and(|f| f.by_delays),
                    sum_of_costs: done.cost,
                    seconds: began.elapsed().as_secs_f64(),
                    rounds: done.rounds,
                    kept: done.kept,
                });
            }
        }
        let steps_left = (sc.sim.max_steps as usize + 2).saturating_sub(t);
        let plan = |configs: Vec<Vec<Node>>, partial| FleetPlan {
            configs: configs
                .iter()
                .map(|c| c.iter().map(|&v| ws.node_point(v)).collect())
                .collect(),
            at: 0,
            partial,
        };
        match outcome {
            // A plan that cannot end within the run's steps would leave robots short for sure.
            Outcome::Solved(configs) if configs.len() > steps_left => None,
            Outcome::Solved(configs) => Some(plan(configs, false)),
            // No plan from here means none from anywhere the robots could reach: stop asking.
            Outcome::NoPlan => {
                self.enabled = false;
                None
            }
            // The search stopped short: follow it to where it came nearest the goals, then
            // search again from there (the sum of distances falls with each, so this ends).
            Outcome::Budget | Outcome::Deadline => {
                self.next_try = t + REPLAN_EVERY;
                let partial = nearest.filter(|c| c.len() >= 2)?;
                self.next_try = t;
                Some(plan(
                    partial[..partial.len().min(steps_left)].to_vec(),
                    true,
                ))
            }
        }
    }
}

impl<'w> Planner<'w> {
    /// The fleet's next positions among the blocks at step `t`, and the robots no plan kept clear
    /// of them: the plan being followed while `table` leaves its next [`FOLLOW_CHECK`] steps
    /// clear; else a whole plan searched from here with the table; else a plan of [`SAFE_STEPS`]
    /// steps clear of the blocks; else one step by PIBT alone, which names the robots it could
    /// not keep clear. `None` when a robot is off the grid's nodes.
    pub(super) fn step_among(
        &mut self,
        t: usize,
        sc: &Scenario,
        ws: &'w Workspace,
        bots: &[Bot],
        table: &BlockTable,
        deadline: Option<std::time::Instant>,
    ) -> Option<(Vec<Point>, Vec<CorneredAt>)> {
        let cur: Vec<Node> = bots
            .iter()
            .map(|b| ws.node_at(b.pos))
            .collect::<Option<_>>()?;
        self.fleet(sc, ws, bots)?;
        if self.priority.is_empty() {
            self.priority = self.fleet.as_ref()?.first_priority(&cur);
        }
        // The robots a trap threatens get their escapes (lacam/escape.rs), for every search and
        // the last resort of this step. (A whole plan is still followed while the table allows
        // it: dropping it for an escape made the run search a whole plan again at every step,
        // four times slower, since its refinement does not see the escapes.)
        let escape = self.fleet.as_ref()?.escapes(&cur, table);
        if let Some((plan, at, _)) = &self.among {
            if !followable(plan, *at, table) {
                // Only the robots the table now cuts are planned again; when that fails, the
                // whole fleet is searched again from here, as before.
                match self.repair(&cur, table, deadline) {
                    Some(c) => self.among = Some((c, 0, true)),
                    None => self.spare = self.among.take().map(|(p, at, _)| (p, at)),
                }
            }
        }
        let spare = self.spare.take();
        if self.among.is_none() {
            // The plan followed so far was made before the threats of this step were seen: it
            // is a fallback only while it takes the threatened robots out as early.
            let spare = spare
                .and_then(|(p, at)| allowed_steps(&p, at, &cur, table))
                .filter(|p| keeps_up(p, &escape, table));
            self.among = self.plan_among(t, sc, &cur, table, deadline, (spare, &escape));
        } else if t % ARRIVE_EVERY == 0 {
            self.arrive_again(&cur, table, deadline);
        }
        // A plan of the start alone (every robot home already) has no step: PIBT's step below
        // keeps them there, or takes them out of a block's way.
        if self
            .among
            .as_ref()
            .is_some_and(|(plan, _, _)| plan.len() < 2)
        {
            self.among = None;
        }
        let next: Vec<Node> = match self.among.as_mut() {
            Some((plan, at, whole)) => {
                *at += 1;
                let next = plan[*at].clone();
                // A safe plan is searched again from each step, so that its end (where the
                // blocks beyond it are unknown to it) stays SAFE_STEPS ahead.
                if *at + 1 >= plan.len() {
                    self.among = None;
                } else if !*whole {
                    self.spare = self.among.take().map(|(p, at, _)| (p, at));
                }
                next
            }
            None => {
                let seed = lacam::mix_seed(sc.seed, t as u64);
                let fleet = self.fleet.as_ref()?;
                fleet.cornered_step_escaping(&cur, table, &self.priority, seed, &escape)
            }
        };
        // A plan may hold a move a block cuts too: a robot no move could keep clear (the
        // search lets it take any, so that the others are still planned).
        let fleet = self.fleet.as_ref()?;
        let as32 = |c: &[Node]| c.iter().map(|&v| v as u32).collect::<Vec<u32>>();
        let cornered = fleet
            .uncleared(&as32(&cur), &as32(&next), table)
            .iter()
            .map(|c| CorneredAt {
                step: t,
                robot: c.robot,
                reason: c.reason.as_str(),
                unavoidable: None,
            })
            .collect();
        // PIBT's rule, kept across steps: a robot off its goal rises, one on it drops back.
        let goals = self.fleet.as_ref()?.goals();
        for (i, p) in self.priority.iter_mut().enumerate() {
            *p = if next[i] == goals[i] {
                p.fract()
            } else {
                *p + 1.0
            };
        }
        Some((next.iter().map(|&v| ws.node_point(v)).collect(), cornered))
    }

    /// The whole plan being followed, which the table now cuts, with only the robots it cuts
    /// planned again ([`Fleet::repair_among`]): a search of the whole fleet from mid-run is
    /// what fails at scale (Berlin_1_256 × 1,000 among 100 blocks at 1.0: seven in a row).
    fn repair(
        &self,
        cur: &[Node],
        table: &BlockTable,
        deadline: Option<Instant>,
    ) -> Option<Vec<Vec<Node>>> {
        let (fleet, (plan, at, true)) = (self.fleet.as_ref()?, self.among.as_ref()?) else {
            return None;
        };
        if plan[*at] != cur {
            return None;
        }
        let budget = lacam::Refine {
            expansions: REPAIR_PER_ROBOT * cur.len() as u64,
            stop: deadline.map(|d| {
                let now = Instant::now();
                now + d.saturating_duration_since(now).mul_f64(REPAIR_SHARE)
            }),
        };
        fleet
            .repair_among(&plan[*at..], table, budget, FOLLOW_CHECK)
            .filter(|c| followable(c, 0, table))
    }

    /// The whole plan being followed, when it ends past the table's horizon, ending instead
    /// at a step the table now sees with every robot home ([`Fleet::arrive_among`]): the table
    /// sees further each step, and the end it sees may be one the plan can be timed to.
    fn arrive_again(&mut self, cur: &[Node], table: &BlockTable, deadline: Option<Instant>) {
        let (Some(fleet), Some((plan, at, true))) = (self.fleet.as_ref(), self.among.as_ref())
        else {
            return;
        };
        if plan[*at] != cur || plan.last().is_none_or(|c| c[..] != *fleet.goals()) {
            return;
        }
        let budget = lacam::Refine {
            expansions: ARRIVE_PER_ROBOT * cur.len() as u64,
            stop: deadline,
        };
        if let Some(c) = fleet.arrive_among(&plan[*at..], table, budget) {
            self.among = Some((c, 0, true));
        }
    }

    /// A plan from `cur` among the blocks: a whole one when the budget allows (at most every
    /// [`REPLAN_EVERY`] steps after one failed), else [`SAFE_STEPS`] safe steps, else the
    /// longer of the search's deepest partial plan and `spare` (the steps of the plan followed
    /// so far that the table still allows, from `cur`).
    fn plan_among(
        &mut self,
        t: usize,
        sc: &Scenario,
        cur: &[Node],
        table: &BlockTable,
        deadline: Option<std::time::Instant>,
        (spare, escape): (Option<Vec<Vec<Node>>>, &[Vec<u32>]),
    ) -> Option<(Vec<Vec<Node>>, usize, bool)> {
        let fleet = self.fleet.as_ref()?;
        let n = cur.len() as u64;
        let seed = lacam::mix_seed(sc.seed, t as u64);
        // The escapes steer only the safe search: a whole search that follows them failed more
        // often and took the run's time (its plan is refined without them anyway).
        let among = |until, escape| Among {
            table,
            until,
            priority: Some(&self.priority),
            escape,
        };
        if t >= self.next_try && self.left > 0 {
            self.searches += 1;
            // A whole search that fails would otherwise take all the time left (200 robots
            // among 40 blocks: 4,000 configurations, 7 s here under load): it has a share of it,
            // and when that runs out it is tried again later, as when its budget runs out.
            let now = std::time::Instant::now();
            let slice =
                deadline.map(|d| now + d.saturating_duration_since(now).mul_f64(WHOLE_SHARE));
            let budget = Budget {
                robot_moves: self.left.min(SEARCH_CONFIGS * n),
                retries: if self.searches == 1 {
                    lacam::RETRIES
                } else {
                    0
                },
                deadline: slice,
            };
            let (outcome, spent, nearest) =
                fleet.solve_among_or_deepest(cur, seed, budget, among(Until::Home, &[]));
            self.left = self.left.saturating_sub(spent);
            let outcome = match (outcome, nearest) {
                (Outcome::Budget, Some(near)) if near.len() > table.horizon() + 1 => {
                    let (o, spent) = finish_static(fleet, near, seed, budget);
                    self.left = self.left.saturating_sub(spent);
                    o
                }
                (o, _) => o,
            };
            let past = deadline.is_some_and(|d| std::time::Instant::now() >= d);
            match outcome {
                Outcome::Solved(c)
                    if c.len() <= (sc.sim.max_steps as usize + 2).saturating_sub(t) =>
                {
                    // The robots still away from their goals are the ones worth the A*s.
                    let away = cur
                        .iter()
                        .zip(fleet.goals())
                        .filter(|(a, b)| a != b)
                        .count();
                    let refine = lacam::Refine {
                        expansions: (REFINE_AMONG_PER_AWAY * away as u64)
                            .min(REFINE_AMONG_PER_ROBOT * n)
                            .min(REFINE_AMONG_MAX),
                        stop: deadline,
                    };
                    // First the end: every robot home at a step the table sees, if the plan
                    // ends past it (lacam/arrive.rs); then the refinement, up to that end.
                    let arrive = lacam::Refine {
                        expansions: ARRIVE_PER_ROBOT * n,
                        stop: deadline,
                    };
                    let c = fleet.arrive_among(&c, table, arrive).unwrap_or(c);
                    let (c, _) = fleet.refine_among(c, table, seed, refine);
                    return Some((c, 0, true));
                }
                Outcome::Deadline if past => self.next_try = usize::MAX,
                _ => self.next_try = t + REPLAN_EVERY,
            }
        }
        let budget = Budget {
            robot_moves: SAFE_CONFIGS * n,
            retries: 0,
            deadline,
        };
        let until = Until::Steps(SAFE_STEPS.min(table.horizon()));
        let mut found = fleet.solve_among_or_deepest(cur, seed, budget, among(until, &[]));
        // The escapes steer the safe search only when the plan found without them leaves a
        // robot of a shared trap less room than its escape would (warehouse × 50, 20 blocks,
        // separation 1.0 was solved at step 207 and lost when they steered every safe search).
        let threatened = escape.iter().any(|e| !e.is_empty());
        if threatened && !matches!(&found.0, Outcome::Solved(c) if keeps_up(c, escape, table)) {
            found = fleet.solve_among_or_deepest(cur, seed, budget, among(until, escape));
        }
        match found {
            (Outcome::Solved(c), _, _) => Some((c, 0, false)),
            // Short of its steps, the deepest the search went, or the rest of the plan followed
            // so far where that goes further: their first step keeps every robot that can be
            // kept clear and out of the blocks' traps (the last resort, one PIBT step with the
            // blocks as a mere preference, led robots into dead ends a block was about to drive
            // into, and they were hit there a few steps later).
            (_, _, deepest) => {
                let longer = match (deepest, spare) {
                    (Some(d), Some(k)) => Some(if k.len() >= d.len() { k } else { d }),
                    (d, k) => d.or(k),
                };
                longer.map(|c| (c, 0, false))
            }
        }
    }
}

/// A whole search among the blocks that ran out of budget with its nearest configuration
/// past the table's horizon: from there on it searched as if there were no blocks, only
/// with the weaker generator of a search among them (one draw, no scattered paths). The
/// static search finishes from that configuration (warehouse-10-20-10-2-1 × 200 among 10
/// blocks: the searches among them came within 6-8 robots of home, 350 steps deep, and
/// stopped there ten times over, till the run's budget was gone at step 145; the static
/// search finishes it in a few hundred configurations). The steps past the horizon are
/// checked against the table as it sees further, as any whole plan's.
fn finish_static(
    fleet: &Fleet<'_>,
    near: Vec<Vec<Node>>,
    seed: u64,
    budget: Budget,
) -> (Outcome, u64) {
    let end = near.last().expect("a partial plan has steps").clone();
    let (outcome, spent) = fleet.solve(&end, seed, budget);
    let outcome = match outcome {
        Outcome::Solved(rest) => {
            let mut c = near;
            c.extend(rest.into_iter().skip(1));
            Outcome::Solved(c)
        }
        o => o,
    };
    (outcome, spent)
}

/// The steps of `plan` from `at` (where the fleet stands: `cur`) that the table allows, as a plan
/// from `cur`; `None` when not even the first is.
fn allowed_steps(
    plan: &[Vec<Node>],
    at: usize,
    cur: &[Node],
    table: &BlockTable,
) -> Option<Vec<Vec<Node>>> {
    if plan.get(at).is_none_or(|c| c[..] != cur[..]) {
        return None;
    }
    let h = (plan.len() - 1 - at).min(table.horizon());
    let k = (1..=h)
        .take_while(|&s| {
            plan[at + s - 1]
                .iter()
                .zip(&plan[at + s])
                .all(|(&a, &b)| table.allowed(s, a as u32, b as u32))
        })
        .last()?;
    Some(plan[at..=at + k].to_vec())
}

/// Whether `plan` (from where the fleet stands) leaves every robot with an escape (see
/// [`Fleet::escapes`]) as much room as its escape: where the escape ends (or the plan, if that is
/// sooner), the robot's node leaves it as many of [`lacam::ESCAPE_MARGIN`] steps to wait there.
fn keeps_up(plan: &[Vec<Node>], escape: &[Vec<u32>], table: &BlockTable) -> bool {
    let m = lacam::ESCAPE_MARGIN;
    escape.iter().enumerate().all(|(i, e)| {
        let Some(s) = e.len().checked_sub(1).filter(|&s| s > 0) else {
            return true;
        };
        let k = s.min(plan.len() - 1);
        table.slack(k, plan[k][i] as u32, m) >= table.slack(k, e[k], m)
    })
}

/// Whether the plan's next [`FOLLOW_CHECK`] steps from `at` keep every robot clear of the table
/// and out of its traps (a node the blocks will close in on, as the table sees it now: it sees
/// further than when the plan was made).
fn followable(plan: &[Vec<Node>], at: usize, table: &BlockTable) -> bool {
    let h = FOLLOW_CHECK.min(plan.len() - 1 - at).min(table.horizon());
    (1..=h).all(|s| {
        plan[at + s - 1]
            .iter()
            .zip(&plan[at + s])
            .all(|(&a, &b)| table.allowed(s, a as u32, b as u32))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    /// Under MAPF's rule the refinement of 1,000 robots' plan of 450 steps, 10 s before the
    /// deadline, runs to its share of the time (7 s), not to a reserve for following the plan
    /// larger than following takes (at the general rule's 6 µs it stopped after 4.6 s, and runs
    /// ended with half of the limit unused); the general rule keeps that reserve.
    #[test]
    fn a_large_fleets_refinement_under_mapfs_rule_runs_to_its_share_of_the_time() {
        let now = Instant::now();
        let deadline = now + Duration::from_secs(10);
        let stop = |follow| {
            let b = refine_budget((1_000, 450), follow, Some(deadline));
            b.stop.unwrap().saturating_duration_since(now).as_secs_f64()
        };
        let by_node = stop(FOLLOW_SECONDS_BY_NODE);
        assert!((6.95..=7.05).contains(&by_node), "{by_node}");
        let general = stop(FOLLOW_SECONDS);
        assert!((4.5..=4.7).contains(&general), "{general}");
        // Without a deadline the budget is the expansions alone, as before.
        let b = refine_budget((1_000, 450), FOLLOW_SECONDS_BY_NODE, None);
        assert_eq!((b.expansions, b.stop), (REFINE_PER_ROBOT * 1_000, None));
    }
}
