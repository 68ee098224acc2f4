//! The independent verifier (STUB: being written on branch `verify`).

use crate::geometry::Point;
use crate::scenario::Scenario;

/// The contract's violation kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ViolationKind {
    RobotRobot,
    RobotMovingObstacle,
    RobotStaticObstacle,
    OutsideWorkspace,
    Speed,
    NotAtStart,
}

impl ViolationKind {
    /// The contract's spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            ViolationKind::RobotRobot => "robot-robot",
            ViolationKind::RobotMovingObstacle => "robot-moving-obstacle",
            ViolationKind::RobotStaticObstacle => "robot-static-obstacle",
            ViolationKind::OutsideWorkspace => "outside-workspace",
            ViolationKind::Speed => "speed",
            ViolationKind::NotAtStart => "not-at-start",
        }
    }
}

/// One violation: one per kind, step and set of agents.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    pub kind: ViolationKind,
    pub step: usize,
    pub agents: Vec<String>,
    pub distance: Option<f64>,
}

/// Positions per agent per step, in scenario order (robots, then moving blocks).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectories {
    pub robots: Vec<Vec<Point>>,
    pub blocks: Vec<Vec<Point>>,
}

/// What the verifier found.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Verdict {
    pub violations: Vec<Violation>,
    /// Per scenario robot: its last position is within 1e-6 of its goal.
    pub reached: Vec<bool>,
    pub steps: usize,
}

/// Checks trajectories against the scenario by the contract's rules.
pub fn verify(sc: &Scenario, t: &Trajectories) -> Verdict {
    let reached = sc
        .robots
        .iter()
        .zip(&t.robots)
        .map(|(r, p)| p.last().is_some_and(|q| q.distance(r.goal) <= 1e-6))
        .collect();
    Verdict {
        violations: Vec::new(),
        reached,
        steps: t.robots.first().map_or(0, |p| p.len().saturating_sub(1)),
    }
}
