//! The artificial potential field (Algorithm 1, steps 2 and 5; Section III.1.B–C, eq. 1–8) and
//! the gradient descent that turns it into a path.
//!
//! The field is never stored for planning: the descent asks for the force at the points it
//! visits, which costs what the path costs, not what the grid costs. [`potential_grid`] builds the
//! whole field only for figures (the paper's Figure 2).
//!
//! Obstacles (the `i` of eq. 2–4 and 6) are what [`Workspace::for_each_obstacle_near`] yields:
//! each planning shape, the workspace boundary (the paper is silent on it; a robot must not leave
//! the workspace, so the boundary repels like any obstacle), and on a map the nearest blocked cell.

use crate::geometry::Point;
use crate::grid::Grid;
use crate::scenario::ApfParams;
use crate::workspace::Workspace;

/// Below this distance to an obstacle, eq. 2 and 6 are treated as singular: the potential is
/// infinite and the direction of eq. 7 is undefined.
const SINGULAR: f64 = 1e-12;

/// Eq. 1: the attractive potential at `q`, quadratic up to `d_goal` from the goal and conic
/// (linear in the distance) beyond, so the pull stays bounded far from the goal.
///
/// # Example
/// ```
/// use catswarm_core::{offline::apf, scenario::ApfParams, Point};
/// // ζ = 0.5, d = 5 ≤ d*goal = 15: ½ · 0.5 · 5² = 6.25
/// let u = apf::attractive_potential(Point::new(3.0, 4.0), Point::ZERO, &ApfParams::default());
/// assert!((u - 6.25).abs() < 1e-12);
/// ```
pub fn attractive_potential(q: Point, goal: Point, p: &ApfParams) -> f64 {
    let d = q.distance(goal);
    if d <= p.d_goal {
        0.5 * p.zeta * d * d
    } else {
        p.d_goal * p.zeta * d - 0.5 * p.zeta * p.d_goal * p.d_goal
    }
}

/// Eq. 5: the gradient of eq. 1. Inside `d_goal` it grows with the distance; beyond, it has the
/// constant magnitude `d_goal · ζ` (the two branches agree at `d = d_goal`).
///
/// # Example
/// ```
/// use catswarm_core::{offline::apf, scenario::ApfParams, Point};
/// // d = 50 > 15: 15 · 0.5 · (30, 40) / 50 = (4.5, 6)
/// let g = apf::attractive_gradient(Point::new(30.0, 40.0), Point::ZERO, &ApfParams::default());
/// assert!((g - Point::new(4.5, 6.0)).length() < 1e-12);
/// ```
pub fn attractive_gradient(q: Point, goal: Point, p: &ApfParams) -> Point {
    let v = q - goal;
    let d = v.length();
    if d <= p.d_goal {
        v * p.zeta
    } else {
        v * (p.d_goal * p.zeta / d)
    }
}

/// Eq. 2: the repulsive potential of one obstacle at distance `d` (eq. 3): zero beyond `q_star`,
/// growing without bound as the robot nears the obstacle.
///
/// # Example
/// ```
/// use catswarm_core::{offline::apf, scenario::ApfParams};
/// // η = 1, Q* = 1, d = 0.5: ½ · (1/0.5 − 1/1)² = 0.5
/// assert!((apf::repulsive_potential(0.5, &ApfParams::default()) - 0.5).abs() < 1e-12);
/// assert_eq!(apf::repulsive_potential(1.5, &ApfParams::default()), 0.0);
/// ```
pub fn repulsive_potential(d: f64, p: &ApfParams) -> f64 {
    if d > p.q_star {
        0.0
    } else if d < SINGULAR {
        f64::INFINITY
    } else {
        let k = 1.0 / d - 1.0 / p.q_star;
        0.5 * p.eta * k * k
    }
}

/// Eq. 6 with eq. 7: the gradient of one obstacle's repulsive potential at `q`, where the
/// obstacle's nearest point is `c` at distance `d` (eq. 3).
///
/// **Eq. 6 as printed is wrong.** It squares the bracket, `η (1/Q* − 1/d)² (1/d²) ∇d`, which is
/// always a positive multiple of ∇d: its negative (eq. 8) would pull the robot *into* the
/// obstacle. The derivative of eq. 2 is
/// `d/dq [½ η (1/d − 1/Q*)²] = η (1/d − 1/Q*) · (−1/d²) ∇d = η (1/Q* − 1/d) (1/d²) ∇d`,
/// a negative multiple of ∇d for `d < Q*`, so its negative pushes the robot away. We use that.
///
/// Eq. 7: `∇d = (q − c) / d(q, c)`, the unit vector from the obstacle's nearest point to `q`.
/// At `d = 0` the direction is undefined and the obstacle contributes nothing (the descent never
/// stands on an obstacle: its steps are checked free).
///
/// # Example
/// ```
/// use catswarm_core::{offline::apf, scenario::ApfParams, Point};
/// // Unit disc at the origin, q = (0, 1.5): c = (0, 1), d = 0.5, ∇d = (0, 1);
/// // η (1/1 − 1/0.5) (1/0.25) ∇d = −4 ∇d = (0, −4): its negative pushes q away, up.
/// let g = apf::repulsive_gradient(Point::new(0.0, 1.5), Point::new(0.0, 1.0), 0.5, &ApfParams::default());
/// assert!((g - Point::new(0.0, -4.0)).length() < 1e-12);
/// ```
pub fn repulsive_gradient(q: Point, c: Point, d: f64, p: &ApfParams) -> Point {
    if d > p.q_star || d < SINGULAR {
        return Point::ZERO;
    }
    let v = q - c;
    let n = v.length();
    if n < SINGULAR {
        return Point::ZERO;
    }
    let grad_d = v / n;
    grad_d * (p.eta * (1.0 / p.q_star - 1.0 / d) / (d * d))
}

/// Eq. 4: the total potential at `q`, the attractive potential plus each obstacle's repulsive
/// potential. Infinite on an obstacle.
pub fn total_potential(ws: &Workspace, q: Point, goal: Point, p: &ApfParams) -> f64 {
    let mut u = attractive_potential(q, goal, p);
    ws.for_each_obstacle_near(q, p.q_star, |d, _| u += repulsive_potential(d, p));
    u
}

/// Eq. 8: the total negative gradient, the force that drives the robot: `−∇U_att − Σ_i ∇U_rep,i`.
pub fn force(ws: &Workspace, q: Point, goal: Point, p: &ApfParams) -> Point {
    let mut f = -attractive_gradient(q, goal, p);
    ws.for_each_obstacle_near(q, p.q_star, |d, c| f -= repulsive_gradient(q, c, d, p));
    f
}

/// Eq. 4 at every planning-grid node for one goal (Algorithm 1, step 2; the paper's Figure 2).
/// Nodes that are not free hold `f32::INFINITY` (eq. 2 diverges on an obstacle).
pub fn potential_grid(ws: &Workspace, goal: Point, p: &ApfParams) -> Grid<f32> {
    let mut g = Grid::new(ws.nx, ws.ny, f32::INFINITY);
    for n in 0..ws.len() {
        if ws.free.data[n] {
            g.data[n] = total_potential(ws, ws.node_point(n), goal, p) as f32;
        }
    }
    g
}

/// Why the descent stopped short of the goal: the signs of a local minimum (Section III.1.D).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StallReason {
    /// Attraction and repulsion cancel: the force (eq. 8) has (near-)zero length.
    ZeroForce,
    /// The next step would enter an obstacle or leave the workspace.
    Blocked,
    /// The distance to the goal did not shrink by a meaningful amount over a window of steps.
    NoProgress,
    /// The next step returns close to a point visited a few steps earlier.
    Oscillation,
    /// The step budget ran out.
    StepBudget,
}

/// Where and why the descent stalled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stall {
    /// SS: the last good point, which is the last point of [`Descent::points`].
    pub at: Point,
    pub reason: StallReason,
}

/// The APF path (Algorithm 1, step 5).
#[derive(Debug, Clone, PartialEq)]
pub struct Descent {
    /// From the start; consecutive points `resolution` apart (the last step into the goal may be
    /// shorter), every segment free. Ends at the goal exactly when `stall` is `None`, else at SS.
    pub points: Vec<Point>,
    /// `None` when the descent reached the goal.
    pub stall: Option<Stall>,
}

impl Descent {
    /// Whether the descent reached the goal (Algorithm 1, step 7's test).
    pub fn reached(&self) -> bool {
        self.stall.is_none()
    }
}

/// Steps over which the distance to the goal must shrink by [`MIN_PROGRESS`] steps' length.
pub const PROGRESS_WINDOW: usize = 16;
/// Meaningful progress, in steps' length, over [`PROGRESS_WINDOW`] steps.
pub const MIN_PROGRESS: f64 = 0.5;
/// A step landing within this many steps' length of one of the last [`OSCILLATION_LOOKBACK`]
/// points (the current one excepted) is an oscillation.
pub const OSCILLATION_RADIUS: f64 = 0.3;
/// How far back the oscillation test looks, in points.
pub const OSCILLATION_LOOKBACK: usize = 8;
/// The step budget, in multiples of `(width + height) / resolution`.
pub const BUDGET_FACTOR: f64 = 4.0;

/// Gradient descent on the potential field from `start` (Algorithm 1, step 5; Section III.1.C).
///
/// The paper gives no step rule. Each step has the length of one planning-grid cell,
/// `resolution`, along the normalised force of eq. 8: the path then has the grid's spacing
/// (what the paper's "path length (grid)" counts) and the force's magnitude, which spans orders
/// of magnitude near obstacles, only sets the direction. Within one step of the goal the next
/// point is the goal itself, so a path that reaches the goal ends on it exactly.
///
/// The descent stops at a local minimum when the force vanishes, when the next step is not free,
/// when it oscillates, when it makes no progress over [`PROGRESS_WINDOW`] steps, or when the step
/// budget runs out. SS is then the last good point: the current point when the force vanished or
/// the step was blocked; otherwise the visited point nearest the goal (the steps after it made no
/// progress and are dropped).
pub fn descend(ws: &Workspace, start: Point, goal: Point, p: &ApfParams) -> Descent {
    let step = ws.resolution;
    let budget = (BUDGET_FACTOR * (ws.world.width + ws.world.height) / step).ceil() as usize;
    let mut points = vec![start];
    let mut q = start;
    let mut best = (start.distance(goal), 0usize);
    let mut anchor = (best.0, 0usize);
    let stop_here = |points: Vec<Point>, reason| {
        let at = *points.last().expect("the start");
        Descent {
            points,
            stall: Some(Stall { at, reason }),
        }
    };
    let stop_at_best = |mut points: Vec<Point>, best: usize, reason| {
        points.truncate(best + 1);
        stop_here(points, reason)
    };
    for k in 1..=budget {
        let dg = q.distance(goal);
        if dg <= step * (1.0 + 1e-12) {
            if dg == 0.0 {
                return Descent {
                    points,
                    stall: None,
                };
            }
            if ws.segment_free(q, goal) {
                points.push(goal);
                return Descent {
                    points,
                    stall: None,
                };
            }
            return stop_here(points, StallReason::Blocked);
        }
        let f = force(ws, q, goal, p);
        let fl = f.length();
        if fl.is_nan() || fl <= 1e-9 {
            return stop_here(points, StallReason::ZeroForce);
        }
        let next = q + f * (step / fl);
        if !ws.segment_free(q, next) {
            return stop_here(points, StallReason::Blocked);
        }
        let n = points.len();
        let back = &points[n.saturating_sub(OSCILLATION_LOOKBACK + 1)..n - 1];
        if back
            .iter()
            .any(|b| b.distance(next) < OSCILLATION_RADIUS * step)
        {
            return stop_at_best(points, best.1, StallReason::Oscillation);
        }
        points.push(next);
        q = next;
        let d = next.distance(goal);
        if d < best.0 {
            best = (d, points.len() - 1);
        }
        if d < anchor.0 - MIN_PROGRESS * step {
            anchor = (d, k);
        }
        if k - anchor.1 >= PROGRESS_WINDOW {
            return stop_at_best(points, best.1, StallReason::NoProgress);
        }
    }
    stop_at_best(points, best.1, StallReason::StepBudget)
}
