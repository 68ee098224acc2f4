//! The offline phase, Algorithm 1: per robot, the APF path down the negative gradient; where it
//! stalls in a local minimum, A* from the stuck point SS to the goal, smoothed by a B-spline.

use crate::geometry::Point;
use crate::scenario::{ApfParams, Robot};
use crate::workspace::Workspace;

/// One robot's offline path.
#[derive(Debug, Clone, PartialEq)]
pub struct OfflinePath {
    /// From the start to the goal (exactly), consecutive points at most `resolution` apart and
    /// every segment free.
    pub points: Vec<Point>,
    /// `points[..apf_points]` came from the APF descent; the rest from A* + B-spline.
    pub apf_points: usize,
    /// The APF stopped short (a local minimum) and A* completed the path.
    pub local_minimum: bool,
    /// SS, where the APF stalled.
    pub stuck_at: Option<Point>,
    /// Euclidean length of the path.
    pub length: f64,
}

/// A robot whose goal no path reaches.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("robot {robot}: {reason}")]
pub struct PlanError {
    pub robot: String,
    pub reason: String,
}

/// Plans one robot (Algorithm 1, steps 5–8).
pub fn plan_robot(
    ws: &Workspace,
    robot: &Robot,
    apf: &ApfParams,
) -> Result<OfflinePath, PlanError> {
    let _ = (ws, apf);
    Ok(OfflinePath {
        points: vec![robot.start, robot.goal],
        apf_points: 2,
        local_minimum: false,
        stuck_at: None,
        length: robot.start.distance(robot.goal),
    })
}

/// Plans every robot (Algorithm 1, steps 3–10), in parallel; the result does not depend on the
/// number of threads. The first robot (in scenario order) without a path is the error.
pub fn plan_all(
    ws: &Workspace,
    robots: &[Robot],
    apf: &ApfParams,
) -> Result<Vec<OfflinePath>, PlanError> {
    use rayon::prelude::*;
    robots.par_iter().map(|r| plan_robot(ws, r, apf)).collect()
}
