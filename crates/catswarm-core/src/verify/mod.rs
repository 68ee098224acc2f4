//! The independent verifier: re-checks every agent's positions against the contract's rules.
//!
//! It shares no code with the planner: the boundary, obstacle and distance tests are written again
//! here ([`geom`]) from the contract, with the tolerances of the outside checker
//! (`shared/tools/check.py`), so the planner's geometry cannot vouch for itself. Steps are checked
//! in parallel; the answer does not depend on the number of threads.
//!
//! | kind | rule (step `t >= 1` covers the move `t - 1` → `t`; step 0 the start positions) |
//! | --- | --- |
//! | `not-at-start` | step-0 position farther than 1e-6 from the start |
//! | `outside-workspace` | a position outside the rect (1e-7 slack), the circle (1e-7) or the map's open box `(-0.5, W - 0.5)` |
//! | `speed` | a move longer than `sqrt(2) * resolution + 1e-6` |
//! | `robot-static-obstacle` | the move enters a circle (centre closer than `r - 1e-7`), a rect shrunk by 1e-6, a polygon deeper than 1e-6 (exact), or comes within 1e-9 of a blocked map cell |
//! | `robot-robot` | closest approach of the two linear moves below `robot_separation - 1e-7` |
//! | `robot-moving-obstacle` | closest approach of the robot to the block (0 inside) below `obstacle_clearance - 1e-7` |
//! | `moving-obstacle` | a block's step-0 centre farther than 1e-6 from its `center`; a step longer than its speed `max(|vx|, |vy|) + 1e-6` along either axis; its box, shrunk by 1e-6, outside the workspace or overlapping the inside of a static obstacle (a blocked cell's square) |
//! | `moving-obstacle-rule` | a block's centre farther than 1e-6 from where the blocks' deterministic rule (replayed from the seed, [`replay_blocks`]) puts it: one entry at each step where it leaves the rule's track |

mod blocks;
mod csv;
mod geom;
mod pairs;
mod statics;

use rayon::prelude::*;

pub use self::blocks::replay as replay_blocks;
pub use self::csv::{parse_csv, CsvError};
use self::geom::{point_box_dist, seg_box_dist};
use self::statics::Statics;
use crate::geometry::Point;
use crate::scenario::{Boundary, Scenario};

/// check.py's slack on the boundary, circles and the separation and clearance distances.
const EPS: f64 = 1e-7;
/// How far a start, a goal or a position may be from where it should be.
const POS_TOL: f64 = 1e-6;

/// The contract's violation kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ViolationKind {
    RobotRobot,
    RobotMovingObstacle,
    RobotStaticObstacle,
    OutsideWorkspace,
    Speed,
    NotAtStart,
    /// A block that does not move as blocks do (the contract's rules).
    MovingObstacle,
    /// A block that is not where the blocks' deterministic rule puts it (catswarm's addition).
    MovingObstacleRule,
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
            ViolationKind::MovingObstacle => "moving-obstacle",
            ViolationKind::MovingObstacleRule => "moving-obstacle-rule",
        }
    }
}

/// One violation: one per kind, step and set of agents.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    pub kind: ViolationKind,
    pub step: usize,
    /// Scenario names: one robot; for `robot-robot` the two robots, the smaller name first (as
    /// check.py orders them); for `robot-moving-obstacle` the robot, then the block; for
    /// `moving-obstacle` and `moving-obstacle-rule` the block.
    pub agents: Vec<String>,
    /// What was measured: the closest approach (`robot-robot`, `robot-moving-obstacle`), the
    /// move's length (`speed`), the distance from the start (`not-at-start`, and a block's at
    /// step 0), a block's longest move along an axis (`moving-obstacle`), its distance from where
    /// the rule puts it (`moving-obstacle-rule`); `None` otherwise.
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
    /// Sorted by step, then kind (in [`ViolationKind`]'s order), then agents.
    pub violations: Vec<Violation>,
    /// Per scenario robot: its last position is within 1e-6 of its goal.
    pub reached: Vec<bool>,
    pub steps: usize,
}

/// The scenario, read once into what the rules need.
struct Rules<'a> {
    sc: &'a Scenario,
    vmax: f64,
    statics: Statics<'a>,
    sep: f64,
    cell_size: f64,
}

impl<'a> Rules<'a> {
    fn new(sc: &'a Scenario) -> Rules<'a> {
        let vmax = std::f64::consts::SQRT_2 * sc.world.resolution + POS_TOL;
        let sep = sc.sim.robot_separation;
        Rules {
            sc,
            vmax,
            statics: Statics::new(sc),
            sep,
            cell_size: (sep + vmax).max(1e-3),
        }
    }

    fn outside(&self, p: Point) -> bool {
        let (w, h) = (self.sc.world.width, self.sc.world.height);
        match self.sc.world.boundary {
            Boundary::Rect => !(p.x >= -EPS && p.x <= w + EPS && p.y >= -EPS && p.y <= h + EPS),
            Boundary::Circle => {
                let c = Point::new(w / 2.0, h / 2.0);
                // Written so that a NaN position counts as outside.
                let inside = p.distance(c) <= w.min(h) / 2.0 + EPS;
                !inside
            }
            Boundary::Map => !(p.x > -0.5 && p.x < w - 0.5 && p.y > -0.5 && p.y < h - 0.5),
        }
    }

    /// Every violation of step `t`, sorted by kind and agents.
    fn step(
        &self,
        robots: &[Vec<Point>],
        blocks: &[Vec<Point>],
        t: usize,
        scratch: &mut pairs::Scratch,
    ) -> Vec<Violation> {
        let sc = self.sc;
        let mut out = Vec::new();
        let one = |kind, i: usize, distance| Violation {
            kind,
            step: t,
            agents: vec![sc.robots[i].name.clone()],
            distance,
        };
        let clear = sc.sim.obstacle_clearance - EPS;
        for (i, track) in robots.iter().enumerate() {
            let p1 = track[t];
            let p0 = if t == 0 { p1 } else { track[t - 1] };
            if t == 0 {
                let d = p1.distance(sc.robots[i].start);
                let at_start = d <= POS_TOL;
                if !at_start {
                    out.push(one(ViolationKind::NotAtStart, i, Some(d)));
                }
            }
            if self.outside(p1) {
                out.push(one(ViolationKind::OutsideWorkspace, i, None));
            }
            let len = p1.distance(p0);
            if len > self.vmax {
                out.push(one(ViolationKind::Speed, i, Some(len)));
            }
            if self.statics.hits(p0, p1) {
                out.push(one(ViolationKind::RobotStaticObstacle, i, None));
            }
            for (k, block) in blocks.iter().enumerate() {
                let c1 = block[t];
                let c0 = if t == 0 { c1 } else { block[t - 1] };
                // In the block's frame the robot's motion is one straight segment.
                let (ra, rb) = (p0 - c0, p1 - c1);
                let half = sc.moving[k].size * 0.5;
                // The segment is no nearer the block than its bounding box is: a cheap exact cut.
                if point_box_dist(Point::ZERO, ra.min(rb) - half, ra.max(rb) + half) >= clear {
                    continue;
                }
                let d = seg_box_dist(ra, rb, -half, half);
                if d < clear {
                    out.push(Violation {
                        kind: ViolationKind::RobotMovingObstacle,
                        step: t,
                        agents: vec![sc.robots[i].name.clone(), sc.moving[k].name.clone()],
                        distance: Some(d),
                    });
                }
            }
        }
        let threshold = self.sep - EPS;
        if threshold > 0.0 {
            let mut close = Vec::new();
            pairs::close_pairs(
                robots,
                t,
                self.sep,
                threshold,
                self.cell_size,
                scratch,
                &mut close,
            );
            for (i, j, d) in close {
                let (a, b) = (&sc.robots[i as usize].name, &sc.robots[j as usize].name);
                let (a, b) = if a <= b { (a, b) } else { (b, a) };
                out.push(Violation {
                    kind: ViolationKind::RobotRobot,
                    step: t,
                    agents: vec![a.clone(), b.clone()],
                    distance: Some(d),
                });
            }
        }
        out.sort_by(|x, y| (x.kind, &x.agents).cmp(&(y.kind, &y.agents)));
        out
    }
}

/// Checks trajectories against the scenario by the contract's rules.
///
/// `t` holds one track per scenario robot and per moving block, in scenario order, each with the
/// positions at steps `0..=T`. Tracks beyond the scenario's are ignored and the shortest track
/// sets `T`, so a malformed input cannot panic here ([`parse_csv`] rejects one first); `reached`
/// looks at the position at step `T`.
///
/// # Example
/// ```
/// use catswarm_core::scenario::{Format, Scenario, Source};
/// use catswarm_core::verify::{verify, Trajectories, ViolationKind};
/// use catswarm_core::Point;
/// let text = "[workspace]\nwidth = 10.0\nheight = 10.0\n\
///     [[robots]]\nname = \"A\"\nstart = [1.0, 1.0]\ngoal = [2.2, 1.0]\n\
///     [[robots]]\nname = \"B\"\nstart = [2.2, 1.0]\ngoal = [1.0, 1.0]\n";
/// let src = Source { path: "s.toml", stem: "s", text, format: Format::Toml };
/// let sc = Scenario::load(src, &mut |_| Err("no files".into())).unwrap();
/// let p = |x: f64| Point::new(x, 1.0);
/// // A and B swap places in one step: 1.2 apart before and after, but they pass through each other.
/// let t = Trajectories { robots: vec![vec![p(1.0), p(2.2)], vec![p(2.2), p(1.0)]], blocks: vec![] };
/// let v = verify(&sc, &t);
/// assert_eq!(v.reached, [true, true]);
/// assert_eq!(v.violations.len(), 1);
/// assert_eq!((v.violations[0].kind, v.violations[0].step), (ViolationKind::RobotRobot, 1));
/// assert_eq!(v.violations[0].agents, ["A", "B"]);
/// ```
pub fn verify(sc: &Scenario, t: &Trajectories) -> Verdict {
    let robots = &t.robots[..sc.robots.len().min(t.robots.len())];
    let blocks = &t.blocks[..sc.moving.len().min(t.blocks.len())];
    let len = robots.iter().chain(blocks).map(Vec::len).min().unwrap_or(0);
    let reached = (0..sc.robots.len())
        .map(|i| {
            let last = robots.get(i).and_then(|p| p.get(len.wrapping_sub(1)));
            last.is_some_and(|q| q.distance(sc.robots[i].goal) <= POS_TOL)
        })
        .collect();
    if len == 0 {
        return Verdict {
            violations: Vec::new(),
            reached,
            steps: 0,
        };
    }
    let rules = Rules::new(sc);
    let mut per_step: Vec<Vec<Violation>> = (0..len)
        .into_par_iter()
        .map_init(pairs::Scratch::default, |s, k| {
            rules.step(robots, blocks, k, s)
        })
        .collect();
    // The blocks' replay runs through time, so it is one sequential pass beside the steps.
    for (t, found) in blocks::check(sc, blocks, len).into_iter().enumerate() {
        if !found.is_empty() {
            per_step[t].extend(found);
            per_step[t].sort_by(|x, y| (x.kind, &x.agents).cmp(&(y.kind, &y.agents)));
        }
    }
    Verdict {
        violations: per_step.into_iter().flatten().collect(),
        reached,
        steps: len - 1,
    }
}
