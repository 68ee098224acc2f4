//! What the online phase produces: every agent's position at every step, and how it got there.

use crate::geometry::Point;

/// How a robot got to its position at a step (the contract's `mode` column).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Mode {
    Start,
    Path,
    Seek,
    Track,
    Wait,
    Arrived,
}

impl Mode {
    /// The contract's spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Start => "start",
            Mode::Path => "path",
            Mode::Seek => "seek",
            Mode::Track => "track",
            Mode::Wait => "wait",
            Mode::Arrived => "arrived",
        }
    }
}

/// One robot over the run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RobotTrack {
    /// Position at steps `0..=steps`.
    pub positions: Vec<Point>,
    /// Mode at steps `0..=steps` (`Start` at step 0).
    pub modes: Vec<Mode>,
    pub seek_steps: usize,
    pub track_steps: usize,
    pub wait_steps: usize,
}

impl RobotTrack {
    /// The first step from which the robot stays within 1e-6 of `goal` to the end.
    pub fn arrival_step(&self, goal: Point) -> Option<usize> {
        let last = self.positions.last()?;
        if last.distance(goal) > 1e-6 {
            return None;
        }
        let mut k = self.positions.len() - 1;
        while k > 0 && self.positions[k - 1].distance(goal) <= 1e-6 {
            k -= 1;
        }
        Some(k)
    }

    /// Points of the path actually driven: one per step that moved (waiting adds none), plus the start.
    pub fn driven_points(&self) -> usize {
        1 + self
            .positions
            .windows(2)
            .filter(|w| w[0].distance(w[1]) > 1e-12)
            .count()
    }

    /// Length of the path actually driven.
    pub fn driven_length(&self) -> f64 {
        self.positions.windows(2).map(|w| w[0].distance(w[1])).sum()
    }
}

/// Why the online phase stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum End {
    /// Every robot is on its goal with nothing left to do.
    Arrived,
    /// Nothing could change any more: no block moved and no robot reached a place it had not
    /// been, for [`crate::online::SETTLE_STEPS`] steps (each robot's `why` says what holds it).
    Settled,
    /// `max_steps` ran out.
    #[default]
    MaxSteps,
    /// The deadline (bench's time limit) passed.
    TimeLimit,
    /// The caller asked it to stop (Ctrl-C), at the end of a step.
    Interrupted,
    /// The run kept as many steps as memory allows ([`crate::limits::MAX_AGENT_STEPS`]).
    MemoryLimit,
}

impl End {
    /// As `report.json` spells it (`summary.end`).
    pub fn as_str(self) -> &'static str {
        match self {
            End::Arrived => "arrived",
            End::Settled => "settled",
            End::MaxSteps => "max-steps",
            End::TimeLimit => "time-limit",
            End::Interrupted => "interrupted",
            End::MemoryLimit => "memory-limit",
        }
    }
}

/// The whole online phase.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Run {
    /// The last step; every track has `steps + 1` positions.
    pub steps: usize,
    /// In scenario order.
    pub robots: Vec<RobotTrack>,
    /// Moving blocks' centres at steps `0..=steps`, in scenario order.
    pub blocks: Vec<Vec<Point>>,
    /// How often a deadlock was detected and resolved (beyond the paper).
    pub deadlocks_resolved: usize,
    /// Seek-mode decisions made (for the paper's seek-mode timing).
    pub seek_decisions: usize,
    /// Time spent in the decisions that ended in a seek move (the paper reports 1.3082 s),
    /// each decision's own time (a push's decisions are not counted in the pusher's), measured
    /// on one chain of decisions in eight and counted eight times (see `step::CLOCK_EVERY`), on
    /// every decision in a fleet of at most 64 robots; the report caps the estimate at the
    /// online phase's time.
    pub seek_seconds: f64,
    /// Why the run stopped.
    pub end: End,
    /// Per robot in scenario order: why it is not on its goal at the end (`None` when it is),
    /// e.g. `cannot pass B in a one-cell corridor at [4, 2.5] from step 23`.
    pub why: Vec<Option<String>>,
    /// Robots the grid planner could not keep clear of the blocks, and why (beyond the paper).
    pub cornered: Vec<CorneredAt>,
    /// The fleet's first static plan, when one was made (beyond the paper).
    pub joint_plan: Option<JointPlan>,
    /// Which planner produced the robots' moves, step by step (beyond the paper).
    pub planned_by: PlannedBy,
}

/// The fleet's first static plan (beyond the paper): the search's first solution and what the
/// refinement ([`crate::lacam::Fleet::refine`]) made of it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointPlan {
    /// Seconds from the search's start to its first solution: the first plan found, before
    /// the retries with other draws (with them where robots are as wide as a cell, whose
    /// searches untie knots: [`crate::lacam::Fleet::solve_timed`]).
    pub first_seconds: f64,
    /// That plan's sum of costs.
    pub first_sum_of_costs: u64,
    /// That plan was made under MAPF's rule and run at separation 1.0 by delays
    /// ([`crate::lacam::FirstPlan::by_delays`]), not by the search at 1.0.
    pub first_by_delays: bool,
    /// After the refinement.
    pub sum_of_costs: u64,
    /// Seconds from the search's start to the end of the refinement.
    pub seconds: f64,
    /// Neighbourhoods replanned, and kept.
    pub rounds: u64,
    pub kept: u64,
}

/// Steps of a run by the planner that produced the robots' moves: the fleet's joint plan
/// ([`crate::lacam`]) whole, the best partial plan of a search that stopped short, or the
/// reactive layer (the cat swarm's seek and track modes, escapes and pushes: Algorithm 4 and
/// what catswarm adds to it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PlannedBy {
    /// Steps of a whole joint plan (among blocks: any step the joint planner made).
    pub joint: usize,
    /// Steps of a partial joint plan (to the configuration a search reached nearest the goals).
    pub partial: usize,
    /// Steps of the reactive layer.
    pub reactive: usize,
}

impl PlannedBy {
    /// `report.json`'s `summary.planner`: `joint-plan` when every step came from whole joint
    /// plans, `joint-plan+partial` when some came from partial ones, `+cat-swarm` added when the
    /// reactive layer made some, `cat-swarm` when it made all (and `none` for a run of no step).
    /// The reactive layer is named after the paper's method, not after `method = "reactive"`:
    /// it moves the robots under every method (the paper demo, every continuous world).
    pub fn as_str(&self) -> &'static str {
        match (
            self.joint + self.partial > 0,
            self.partial > 0,
            self.reactive > 0,
        ) {
            (false, _, false) => "none",
            (false, _, true) => "cat-swarm",
            (true, false, false) => "joint-plan",
            (true, true, false) => "joint-plan+partial",
            (true, false, true) => "joint-plan+cat-swarm",
            (true, true, true) => "joint-plan+partial+cat-swarm",
        }
    }
}

/// A robot whose move at `step` the grid planner could not keep clear of the blocks.
#[derive(Debug, Clone, PartialEq)]
pub struct CorneredAt {
    pub step: usize,
    pub robot: usize,
    /// Why, as [`crate::lacam::Reason::as_str`] says it.
    pub reason: &'static str,
    /// When no plan could have kept the robot to fewer hits by this step, the proof (found
    /// once the run is over, from the blocks' whole motion: `online/forced.rs`).
    pub unavoidable: Option<String>,
}
