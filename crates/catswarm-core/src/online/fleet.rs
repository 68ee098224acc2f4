//! Following the fleet's joint plan ([`crate::lacam`]), beyond the paper. On a grid map every
//! robot starts on a node, so the whole fleet can be planned together before the first step;
//! the robots then follow that plan in lockstep for as long as the blocks leave it clear. When a
//! block would come near a planned move within [`HORIZON`] steps, the plan is dropped and the
//! reactive layer (collision detection, the cat swarm's seek and track modes, escapes, pushes)
//! takes over; once every robot stands on a node again, the fleet is planned anew from there.

use crate::geometry::Point;
use crate::lacam::{self, Budget, Fleet, Outcome};
use crate::online::bot::Bot;
use crate::online::view::StepView;
use crate::scenario::{Method, Scenario};
use crate::workspace::{Node, Workspace};

/// Steps ahead a followed plan must be clear of the blocks (the reactive layer then has these
/// steps to get a robot out of a block's way).
pub(crate) const HORIZON: usize = 3;
/// Steps between two searches after a plan was dropped.
pub(crate) const REPLAN_EVERY: usize = 16;
/// Robot moves (configurations generated times robots) all of a run's searches may spend
/// together: deterministic, and at most about 6 s here (PIBT makes about 1.3 million robot moves
/// a second on this machine; a plan for 1,000 robots on Berlin_1_256 takes 0.3–0.7 million).
pub(crate) const SEARCH_BUDGET: u64 = 8_000_000;

/// The plan being followed: every robot's position at each step, the current one at `at`.
pub(super) struct FleetPlan {
    configs: Vec<Vec<Point>>,
    at: usize,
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
}

impl<'w> Planner<'w> {
    /// Joint plans are made for `method = "catswarm"` on a grid map.
    pub(super) fn new(sc: &Scenario) -> Planner<'w> {
        Planner {
            fleet: None,
            enabled: sc.sim.method == Method::Catswarm && sc.world.map.is_some(),
            left: SEARCH_BUDGET,
            next_try: 0,
            searches: 0,
        }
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
        if self.fleet.is_none() {
            let Some(goals) = bots
                .iter()
                .map(|b| ws.node_at(b.goal))
                .collect::<Option<Vec<Node>>>()
            else {
                // A goal off the grid's nodes (possible on a map only when written by hand).
                self.enabled = false;
                return None;
            };
            self.fleet = Some(Fleet::new(ws, &goals, sc.sim.robot_separation));
        }
        let fleet = self.fleet.as_ref()?;
        self.next_try = t + REPLAN_EVERY;
        self.searches += 1;
        let budget = Budget {
            robot_moves: self.left,
            // Only the first plan is worth the retries: a later one is likely cut short by a block.
            retries: if self.searches == 1 {
                lacam::RETRIES
            } else {
                0
            },
            deadline,
        };
        let seed = sc.seed ^ (t as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let (outcome, spent) = fleet.solve(&starts, seed, budget);
        self.left = self.left.saturating_sub(spent);
        match outcome {
            // A plan that cannot end within the run's steps would leave robots short for sure.
            Outcome::Solved(configs)
                if configs.len() > (sc.sim.max_steps as usize + 2).saturating_sub(t) =>
            {
                None
            }
            Outcome::Solved(configs) => Some(FleetPlan {
                configs: configs
                    .iter()
                    .map(|c| c.iter().map(|&v| ws.node_point(v)).collect())
                    .collect(),
                at: 0,
            }),
            // No plan from here means none from anywhere the robots could reach: stop asking.
            Outcome::NoPlan => {
                self.enabled = false;
                None
            }
            Outcome::Budget => {
                self.left = 0;
                None
            }
            Outcome::Deadline => {
                self.next_try = usize::MAX;
                None
            }
        }
    }
}
