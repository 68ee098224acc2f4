//! What a run writes, as data: the contract's `report.json` ([`RunReport`], [`PlanReport`]) and
//! `trajectories.csv` ([`trajectories_csv`]). No I/O: the CLI writes the strings.
//!
//! Numbers are written so that they re-read bit-identical: JSON through `serde_json` (shortest
//! round-trip), CSV as Rust's `{}` writes `f64` (also shortest round-trip, never an exponent; `decimal`
//! writes the same text faster).
//! So `catswarm verify` on the files finds exactly what the in-process verifier found.

use serde::Serialize;

mod decimal;

use crate::geometry::Point;
use crate::offline::OfflinePath;
use crate::run::Run;
use crate::scenario::Scenario;
use crate::verify::{Trajectories, Verdict};

/// The contract's report format tag.
pub const FORMAT: &str = "catswarm-report/1";

/// Who checked the run (`summary.verifier`).
pub const VERIFIER: &str = "catswarm-verify";

/// A point as the report writes it, `[x, y]`.
pub type Xy = [f64; 2];

fn xy(p: Point) -> Xy {
    [p.x, p.y]
}

/// Wall-clock seconds of each phase. All zero for a reproducible report.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Timings {
    pub offline: f64,
    pub online: f64,
    pub verify: f64,
    /// The part of `online` spent in decisions that ended in a seek move.
    pub seek: f64,
}

/// `report.json` of `catswarm run` and `catswarm demo`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunReport {
    pub format: &'static str,
    /// Which command wrote it: `run` (beyond the contract).
    pub phase: &'static str,
    pub scenario: String,
    pub seed: u64,
    pub summary: RunSummary,
    pub robots: Vec<RobotRun>,
    pub violations: Vec<ViolationEntry>,
    /// The run was stopped early (Ctrl-C) at the end of step `summary.steps`: what is written
    /// is that partial run, consistent in itself (beyond the contract).
    pub interrupted: bool,
    /// Robots the grid planner could not keep clear of the blocks at a step, and why (beyond
    /// the contract; left out when there are none).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub cornered: Vec<CorneredEntry>,
    /// The grid planner's first static plan: its first solution and its refinement (beyond the
    /// contract; left out when none was made).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint_plan: Option<JointPlanEntry>,
}

/// `joint_plan` of the run report: sums of costs of the first solution and of the refined plan
/// the robots followed, seconds to each (0 in a reproducible report), neighbourhoods replanned.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointPlanEntry {
    /// Which planner made the first plan: `search` (the joint search at the fleet's own
    /// separation) or `delays` (a plan under MAPF's rule run at separation 1.0 by delays).
    pub first_plan: &'static str,
    pub first_sum_of_costs: u64,
    pub first_seconds: f64,
    pub sum_of_costs: u64,
    pub seconds: f64,
    pub rounds: u64,
    pub kept: u64,
}

/// A robot whose move at `step` no plan found kept clear of the blocks.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CorneredEntry {
    pub step: usize,
    pub robot: String,
    pub reason: &'static str,
    /// Present when no plan could have avoided the hit: why (see `online/forced.rs`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unavoidable: Option<String>,
}

/// The run's figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunSummary {
    pub robots: usize,
    /// Robots whose last position is on their goal, as the verifier found.
    pub reached: usize,
    /// The number of entries in `violations`.
    pub collisions: usize,
    pub steps: usize,
    /// The largest arrival step; `null` when some robot did not arrive.
    pub makespan: Option<usize>,
    /// The arrival steps of the robots that arrived, added up.
    pub sum_of_costs: usize,
    pub offline_seconds: f64,
    pub online_seconds: f64,
    pub verify_seconds: f64,
    /// Time spent in seek-mode decisions (the paper reports 1.3082 s for its MATLAB), each its
    /// own (not the decisions of the robots it pushed): measured on every decision in a fleet
    /// of at most 64 robots, estimated from one chain of decisions in eight in larger ones,
    /// and never more than `online_seconds`.
    pub seek_seconds: f64,
    pub deadlocks_resolved: usize,
    /// Seek-mode decisions made over the run (the paper times this work).
    pub seek_decisions: usize,
    /// Robots whose APF descent stalled and A* completed the path.
    pub local_minima: usize,
    pub moving_obstacles: usize,
    /// `sim.method`: `catswarm` (the paper and what catswarm adds) or `paper` (the paper alone).
    pub method: &'static str,
    pub verifier: &'static str,
    /// Why the run stopped: `arrived`, `settled` (nothing could change any more), `max-steps`,
    /// `time-limit` or `interrupted` (beyond the contract).
    pub end: &'static str,
    /// Which planner produced the robots' moves (beyond the contract; see
    /// [`crate::run::PlannedBy::as_str`]), and its steps of each kind.
    pub planner: &'static str,
    pub planner_steps: PlannerSteps,
}

/// `summary.planner_steps`: steps by the planner that made them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlannerSteps {
    pub joint_plan: usize,
    pub partial_plan: usize,
    /// Steps of the reactive layer (the cat swarm's modes and catswarm's escapes and pushes).
    pub cat_swarm: usize,
}

/// One robot's line of the run report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobotRun {
    pub name: String,
    pub start: Xy,
    pub goal: Xy,
    pub reached: bool,
    /// The first step from which the robot stays on its goal; `null` when it did not arrive.
    pub arrival_step: Option<usize>,
    /// Points of the offline path (the paper's "path length before path following").
    pub offline_points: usize,
    /// Points of the path driven, waiting adds none ("after path following").
    pub online_points: usize,
    pub offline_length: f64,
    pub online_length: f64,
    pub local_minimum: bool,
    pub seek_steps: usize,
    pub track_steps: usize,
    pub wait_steps: usize,
    /// `offline_path[..apf_points]` came from the APF descent, the rest from A* + B-spline.
    pub apf_points: usize,
    /// SS, where the APF descent stalled.
    pub stuck_at: Option<Xy>,
    /// Why the robot is not on its goal at the end (`null` when it is), e.g. `cannot pass B in
    /// a one-cell corridor at [4, 2.5] from step 23` (beyond the contract).
    pub why: Option<String>,
    pub offline_path: Vec<Xy>,
}

/// One violation as the verifier found it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ViolationEntry {
    pub kind: &'static str,
    pub step: usize,
    pub agents: Vec<String>,
    pub distance: Option<f64>,
}

/// `report.json` of `catswarm plan`: the offline phase only.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanReport {
    pub format: &'static str,
    /// Which command wrote it: `plan` (beyond the contract).
    pub phase: &'static str,
    pub scenario: String,
    pub seed: u64,
    pub summary: PlanSummary,
    pub robots: Vec<RobotPlan>,
}

/// The offline phase's figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanSummary {
    pub robots: usize,
    pub local_minima: usize,
    pub offline_seconds: f64,
}

/// One robot's offline path.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobotPlan {
    pub name: String,
    pub start: Xy,
    pub goal: Xy,
    pub offline_points: usize,
    pub offline_length: f64,
    pub local_minimum: bool,
    pub apf_points: usize,
    pub stuck_at: Option<Xy>,
    pub offline_path: Vec<Xy>,
}

impl RunReport {
    /// The report of a finished run: `verdict` is the verifier's finding on `run`, which the
    /// report repeats (`reached`, `collisions`, `violations`).
    ///
    /// # Example
    /// ```
    /// use catswarm_core::{report::{RunReport, Timings}, run::Run, verify::Verdict, Scenario};
    /// let sc = Scenario::paper();
    /// let run = Run { robots: vec![Default::default(); 12], ..Default::default() };
    /// let verdict = Verdict { reached: vec![false; 12], ..Default::default() };
    /// let r = RunReport::new(&sc, &[], &run, &verdict, Timings::default());
    /// assert_eq!((r.summary.robots, r.summary.reached, r.summary.makespan), (12, 0, None));
    /// ```
    pub fn new(
        sc: &Scenario,
        paths: &[OfflinePath],
        run: &Run,
        verdict: &Verdict,
        t: Timings,
    ) -> RunReport {
        let mut robots = Vec::with_capacity(sc.robots.len());
        for (i, r) in sc.robots.iter().enumerate() {
            let plan = RobotPlan::new(r, paths.get(i));
            let track = run.robots.get(i);
            let reached = verdict.reached.get(i).copied().unwrap_or(false);
            let arrival_step = if reached {
                track.and_then(|k| k.arrival_step(r.goal))
            } else {
                None
            };
            robots.push(RobotRun {
                name: plan.name,
                start: plan.start,
                goal: plan.goal,
                reached,
                arrival_step,
                offline_points: plan.offline_points,
                online_points: track.map_or(0, |k| k.driven_points()),
                offline_length: plan.offline_length,
                online_length: track.map_or(0.0, |k| k.driven_length()),
                local_minimum: plan.local_minimum,
                seek_steps: track.map_or(0, |k| k.seek_steps),
                track_steps: track.map_or(0, |k| k.track_steps),
                wait_steps: track.map_or(0, |k| k.wait_steps),
                apf_points: plan.apf_points,
                stuck_at: plan.stuck_at,
                why: run.why.get(i).cloned().flatten(),
                offline_path: plan.offline_path,
            });
        }
        let arrivals: Vec<Option<usize>> = robots.iter().map(|r| r.arrival_step).collect();
        let violations: Vec<ViolationEntry> = verdict
            .violations
            .iter()
            .map(|v| ViolationEntry {
                kind: v.kind.as_str(),
                step: v.step,
                agents: v.agents.clone(),
                distance: v.distance,
            })
            .collect();
        RunReport {
            format: FORMAT,
            phase: "run",
            scenario: sc.name.clone(),
            seed: sc.seed,
            summary: RunSummary {
                robots: sc.robots.len(),
                reached: robots.iter().filter(|r| r.reached).count(),
                collisions: violations.len(),
                steps: run.steps,
                makespan: arrivals
                    .iter()
                    .copied()
                    .try_fold(0, |m, a| a.map(|a| m.max(a))),
                sum_of_costs: arrivals.iter().flatten().sum(),
                offline_seconds: t.offline,
                online_seconds: t.online,
                verify_seconds: t.verify,
                // Seek mode's time is part of the online phase's: an estimate (one chain of
                // decisions in eight in a large fleet, `Run::seek_seconds`) never says more.
                seek_seconds: t.seek.min(t.online),
                deadlocks_resolved: run.deadlocks_resolved,
                seek_decisions: run.seek_decisions,
                local_minima: robots.iter().filter(|r| r.local_minimum).count(),
                moving_obstacles: sc.moving.len(),
                method: sc.sim.method.as_str(),
                verifier: VERIFIER,
                end: run.end.as_str(),
                planner: run.planned_by.as_str(),
                planner_steps: PlannerSteps {
                    joint_plan: run.planned_by.joint,
                    partial_plan: run.planned_by.partial,
                    cat_swarm: run.planned_by.reactive,
                },
            },
            robots,
            violations,
            interrupted: run.end == crate::run::End::Interrupted,
            cornered: run
                .cornered
                .iter()
                .map(|c| CorneredEntry {
                    step: c.step,
                    robot: sc.robots[c.robot].name.clone(),
                    reason: c.reason,
                    unavoidable: c.unavoidable.clone(),
                })
                .collect(),
            joint_plan: run.joint_plan.map(|j| {
                // A reproducible report (all timings zero) writes no seconds either.
                let timed = t != Timings::default();
                JointPlanEntry {
                    first_plan: if j.first_by_delays {
                        "delays"
                    } else {
                        "search"
                    },
                    first_sum_of_costs: j.first_sum_of_costs,
                    first_seconds: if timed { j.first_seconds } else { 0.0 },
                    sum_of_costs: j.sum_of_costs,
                    seconds: if timed { j.seconds } else { 0.0 },
                    rounds: j.rounds,
                    kept: j.kept,
                }
            }),
        }
    }

    /// Every robot reached its goal and the verifier found no violation (exit status 0).
    pub fn success(&self) -> bool {
        self.summary.reached == self.summary.robots && self.summary.collisions == 0
    }

    /// The report as pretty JSON, ending in a newline.
    pub fn to_json(&self) -> String {
        to_json(self)
    }
}

impl PlanReport {
    /// The report of the offline phase.
    pub fn new(sc: &Scenario, paths: &[OfflinePath], offline_seconds: f64) -> PlanReport {
        let robots: Vec<RobotPlan> = sc
            .robots
            .iter()
            .enumerate()
            .map(|(i, r)| RobotPlan::new(r, paths.get(i)))
            .collect();
        PlanReport {
            format: FORMAT,
            phase: "plan",
            scenario: sc.name.clone(),
            seed: sc.seed,
            summary: PlanSummary {
                robots: robots.len(),
                local_minima: robots.iter().filter(|r| r.local_minimum).count(),
                offline_seconds,
            },
            robots,
        }
    }

    /// The report as pretty JSON, ending in a newline.
    pub fn to_json(&self) -> String {
        to_json(self)
    }
}

impl RobotPlan {
    fn new(r: &crate::scenario::Robot, path: Option<&OfflinePath>) -> RobotPlan {
        RobotPlan {
            name: r.name.clone(),
            start: xy(r.start),
            goal: xy(r.goal),
            offline_points: path.map_or(0, |p| p.points.len()),
            offline_length: path.map_or(0.0, |p| p.length),
            local_minimum: path.is_some_and(|p| p.local_minimum),
            apf_points: path.map_or(0, |p| p.apf_points),
            stuck_at: path.and_then(|p| p.stuck_at).map(xy),
            offline_path: path
                .map_or_else(Vec::new, |p| p.points.iter().copied().map(xy).collect()),
        }
    }
}

/// Pretty JSON with every array that holds no object on one line (`[4.0, 12.5]`, a whole
/// `offline_path`), as the contract's example writes it. Numbers are serde_json's (shortest
/// round-trip); only whitespace outside strings changes.
fn to_json<T: Serialize>(v: &T) -> String {
    // Serializing plain structs of numbers, strings and vectors cannot fail.
    let compact = serde_json::to_string(v).expect("a report serializes");
    let mut s = pretty_flat(&compact);
    s.push('\n');
    s
}

/// `compact` JSON (no whitespace outside strings, as serde_json writes it) laid out as
/// serde_json's pretty printer does (two spaces a level, `"key": value`, `{}` and `[]` when
/// empty), but each array that contains no object on one line, its items joined by `, `.
/// What `to_string_pretty` and then joining the flat arrays gave (a test checks it on the
/// reports), without the pretty text in between: at the ring of 1,000 that text was four times
/// the report, nearly all of it indentation inside the offline paths.
///
/// Byte by byte: outside strings JSON is ASCII, so nothing outside a string can be part of a
/// wider character; strings are copied whole.
fn pretty_flat(compact: &str) -> String {
    let b = compact.as_bytes();
    // Pass 1: for the k-th `[` outside strings, whether no object opens before its `]`.
    let mut flat: Vec<bool> = Vec::new();
    let mut stack: Vec<(usize, bool)> = Vec::new();
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'"' => i = string_end(b, i),
            b'[' => {
                stack.push((flat.len(), false));
                flat.push(false);
            }
            b'{' => {
                if let Some(top) = stack.last_mut() {
                    top.1 = true;
                }
            }
            b']' => {
                if let Some((open, has_object)) = stack.pop() {
                    flat[open] = !has_object;
                    if let (true, Some(top)) = (has_object, stack.last_mut()) {
                        top.1 = true;
                    }
                }
            }
            _ => {}
        }
        i += 1;
    }
    // Pass 2: lay out; inside a flat array (`inline` deep) only `,` changes, to `, `.
    let mut out: Vec<u8> = Vec::with_capacity(b.len() + b.len() / 4);
    let (mut level, mut inline, mut opened, mut i) = (0usize, 0usize, 0usize, 0usize);
    let newline = |out: &mut Vec<u8>, level: usize| {
        out.push(b'\n');
        out.extend(std::iter::repeat_n(b' ', 2 * level));
    };
    while i < b.len() {
        let c = b[i];
        match c {
            b'"' => {
                let end = string_end(b, i).min(b.len() - 1);
                out.extend_from_slice(&b[i..=end]);
                i = end;
            }
            b'[' if inline > 0 || flat.get(opened).copied().unwrap_or(true) => {
                opened += 1;
                inline += 1;
                out.push(c);
            }
            b']' if inline > 0 => {
                inline -= 1;
                out.push(c);
            }
            b',' if inline > 0 => out.extend_from_slice(b", "),
            _ if inline > 0 => {
                // The bytes up to the next one the arms above take (in a flat array only those
                // four change anything) are copied as they are, in one run: most of a report
                // is numbers in flat arrays.
                let end = b[i..]
                    .iter()
                    .position(|&c| matches!(c, b'"' | b'[' | b']' | b','))
                    .map_or(b.len(), |k| i + k);
                out.extend_from_slice(&b[i..end]);
                i = end - 1;
            }
            b'[' | b'{' => {
                opened += usize::from(c == b'[');
                out.push(c);
                let close = if c == b'[' { b']' } else { b'}' };
                if b.get(i + 1) == Some(&close) {
                    out.push(close);
                    i += 1;
                } else {
                    level += 1;
                    newline(&mut out, level);
                }
            }
            b']' | b'}' => {
                level = level.saturating_sub(1);
                newline(&mut out, level);
                out.push(c);
            }
            b',' => {
                out.push(c);
                newline(&mut out, level);
            }
            b':' => out.extend_from_slice(b": "),
            _ => out.push(c),
        }
        i += 1;
    }
    // Only ASCII bytes outside strings were added, and strings were copied whole.
    String::from_utf8(out).unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned())
}

/// The index of the `"` that closes the string opening at `b[open]` (`b.len()` if none).
fn string_end(b: &[u8], open: usize) -> usize {
    let mut i = open + 1;
    while i < b.len() {
        match b[i] {
            b'\\' => i += 2,
            b'"' => return i,
            _ => i += 1,
        }
    }
    b.len()
}

/// The positions the verifier checks, taken from a run: exactly those that [`trajectories_csv`]
/// writes, so verifying the file finds what verifying these finds.
pub fn trajectories(sc: &Scenario, run: &Run) -> Trajectories {
    let span = |v: Option<&Vec<Point>>, fallback: Point| -> Vec<Point> {
        (0..=run.steps)
            .map(|t| v.and_then(|v| at(v, t)).unwrap_or(fallback))
            .collect()
    };
    Trajectories {
        robots: sc
            .robots
            .iter()
            .enumerate()
            .map(|(i, r)| span(run.robots.get(i).map(|k| &k.positions), r.start))
            .collect(),
        blocks: sc
            .moving
            .iter()
            .enumerate()
            .map(|(i, m)| span(run.blocks.get(i), m.center))
            .collect(),
    }
}

/// The contract's header of `trajectories.csv`.
pub const CSV_HEADER: &str = "step,agent,kind,x,y,mode";

/// `trajectories.csv`: for each step `0..=run.steps`, a row per robot (scenario order, its mode
/// from the run) and then a row per moving block (mode `moving`).
///
/// A track shorter than the run (which the simulator never writes) repeats its last position,
/// as [`trajectories`] does.
///
/// # Example
/// ```
/// use catswarm_core::{report::trajectories_csv, run::{Mode, Run, RobotTrack}, Point, Scenario};
/// let mut sc = Scenario::paper();
/// sc.robots.truncate(1);
/// sc.moving.clear();
/// let track = RobotTrack { positions: vec![Point::new(4.0, 12.5), Point::new(4.5, 13.0)],
///     modes: vec![Mode::Start, Mode::Path], ..Default::default() };
/// let run = Run { steps: 1, robots: vec![track], ..Default::default() };
/// assert_eq!(trajectories_csv(&sc, &run),
///     "step,agent,kind,x,y,mode\n0,R1,robot,4,12.5,start\n1,R1,robot,4.5,13,path\n");
/// ```
pub fn trajectories_csv(sc: &Scenario, run: &Run) -> String {
    use decimal::{push_f64, push_usize};
    let names: Vec<String> = sc.robots.iter().map(|r| csv_field(&r.name)).collect();
    let blocks: Vec<String> = sc.moving.iter().map(|m| csv_field(&m.name)).collect();
    let rows = (run.steps + 1) * (names.len() + blocks.len());
    let mut s = String::with_capacity(32 + rows * 48);
    s.push_str(CSV_HEADER);
    s.push('\n');
    // Each row as `{t},{name},robot,{x},{y},{mode}` would write it, without `write!`. Each
    // object's `{x},{y}` text is kept from its last row and written again while its point keeps
    // the same bits (the same text): robots waiting or home repeat their place for many steps.
    let row = |s: &mut String,
               t: &str,
               name: &str,
               kind: &str,
               p: Point,
               mode: &str,
               last: &mut XyText| {
        s.push_str(t);
        s.push(',');
        s.push_str(name);
        s.push_str(kind);
        let bits = (p.x.to_bits(), p.y.to_bits());
        if last.0 != Some(bits) {
            last.1.clear();
            push_f64(&mut last.1, p.x);
            last.1.push(',');
            push_f64(&mut last.1, p.y);
            last.0 = Some(bits);
        }
        s.push_str(&last.1);
        s.push(',');
        s.push_str(mode);
        s.push('\n');
    };
    let mut last: Vec<XyText> = vec![(None, String::new()); names.len() + blocks.len()];
    let mut t_text = String::new();
    for t in 0..=run.steps {
        t_text.clear();
        push_usize(&mut t_text, t);
        for (i, name) in names.iter().enumerate() {
            let track = run.robots.get(i);
            let p = track
                .and_then(|k| at(&k.positions, t))
                .unwrap_or(sc.robots[i].start);
            let mode = track
                .and_then(|k| at(&k.modes, t))
                .map_or("wait", |m| m.as_str());
            row(&mut s, &t_text, name, ",robot,", p, mode, &mut last[i]);
        }
        for (i, name) in blocks.iter().enumerate() {
            let p = run
                .blocks
                .get(i)
                .and_then(|b| at(b, t))
                .unwrap_or(sc.moving[i].center);
            let last = &mut last[names.len() + i];
            row(&mut s, &t_text, name, ",obstacle,", p, "moving", last);
        }
    }
    s
}

/// A point's bits and its `{x},{y}` text in `trajectories.csv` (no point yet: `None`).
type XyText = (Option<(u64, u64)>, String);

fn at<T: Copy>(v: &[T], t: usize) -> Option<T> {
    v.get(t).or(v.last()).copied()
}

/// A CSV field, quoted (RFC 4180) when it holds a comma, a quote or a line break.
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::{Mode, RobotTrack};
    use crate::verify::{Violation, ViolationKind};

    fn two_robots() -> Scenario {
        let mut sc = Scenario::paper();
        sc.robots.truncate(2);
        sc.moving.truncate(1);
        sc
    }

    fn track(points: &[(f64, f64)], modes: &[Mode]) -> RobotTrack {
        RobotTrack {
            positions: points.iter().map(|&(x, y)| Point::new(x, y)).collect(),
            modes: modes.to_vec(),
            ..Default::default()
        }
    }

    #[test]
    fn makespan_is_null_when_a_robot_did_not_arrive() {
        let sc = two_robots();
        let g1 = sc.robots[0].goal;
        let run = Run {
            steps: 2,
            robots: vec![
                track(
                    &[(4.0, 12.5), (g1.x, g1.y), (g1.x, g1.y)],
                    &[Mode::Start, Mode::Path, Mode::Arrived],
                ),
                track(
                    &[(6.1, 12.5), (6.5, 13.0), (7.0, 13.0)],
                    &[Mode::Start, Mode::Path, Mode::Path],
                ),
            ],
            blocks: vec![vec![sc.moving[0].center; 3]],
            ..Default::default()
        };
        let verdict = Verdict {
            violations: vec![Violation {
                kind: ViolationKind::RobotRobot,
                step: 1,
                agents: vec!["R1".into(), "R2".into()],
                distance: Some(0.7),
            }],
            reached: vec![true, false],
            steps: 2,
        };
        let r = RunReport::new(&sc, &[], &run, &verdict, Timings::default());
        assert_eq!(r.summary.makespan, None);
        assert_eq!(r.summary.sum_of_costs, 1);
        assert_eq!(r.summary.collisions, 1);
        assert_eq!(r.robots[0].arrival_step, Some(1));
        assert_eq!(r.robots[1].arrival_step, None);
        assert!(!r.success());
        let v: serde_json::Value = serde_json::from_str(&r.to_json()).unwrap();
        assert!(v["summary"]["makespan"].is_null());
        assert_eq!(v["violations"][0]["kind"], "robot-robot");
        assert_eq!(v["violations"][0]["agents"][1], "R2");
    }

    #[test]
    fn csv_positions_round_trip_bit_identical() {
        let mut sc = two_robots();
        sc.moving.clear();
        sc.robots.truncate(1);
        let odd = [
            0.1 + 0.2,
            1.0 / 3.0,
            1e-7,
            12.345678901234567,
            -0.0,
            1e15 + 0.5,
        ];
        let pts: Vec<(f64, f64)> = odd.iter().map(|&v| (v, v * 7.0)).collect();
        let run = Run {
            steps: pts.len() - 1,
            robots: vec![track(&pts, &[Mode::Path; 6])],
            ..Default::default()
        };
        let csv = trajectories_csv(&sc, &run);
        for (line, &(x, y)) in csv.lines().skip(1).zip(&pts) {
            let f: Vec<&str> = line.split(',').collect();
            assert_eq!(
                f[3].parse::<f64>().unwrap().to_bits(),
                x.to_bits(),
                "{line}"
            );
            assert_eq!(
                f[4].parse::<f64>().unwrap().to_bits(),
                y.to_bits(),
                "{line}"
            );
        }
    }

    #[test]
    fn json_arrays_without_objects_sit_on_one_line() {
        let v = serde_json::json!({"a": [[1.0, 2.5], [3.0, 4.0]], "b": [{"c": ["x, ]y", "z\\\"["]}], "d": []});
        let s = pretty_flat(&serde_json::to_string(&v).unwrap());
        assert!(s.contains("\"a\": [[1.0, 2.5], [3.0, 4.0]]"), "{s}");
        assert!(s.contains("\"c\": [\"x, ]y\", \"z\\\\\\\"[\"]"), "{s}");
        assert_eq!(serde_json::from_str::<serde_json::Value>(&s).unwrap(), v);
    }

    /// [`pretty_flat`] of the compact text against what it replaced (serde_json's pretty text,
    /// then each array without an object joined onto one line, char by char; kept here as the
    /// oracle): strings holding brackets, braces, escapes and wide characters, empty and nested
    /// arrays and objects, and a whole report.
    #[test]
    fn pretty_flat_matches_pretty_then_joined() {
        let same = |v: &serde_json::Value| {
            let pretty = serde_json::to_string_pretty(v).expect("a value serializes");
            let compact = serde_json::to_string(v).expect("a value serializes");
            assert_eq!(pretty_flat(&compact), inline_flat_arrays_by_chars(&pretty));
        };
        let cases = [
            r#"{"a": [1, [2, 3]], "b": [{"c": [4]}], "d": "x[\"]{y:,", "e": ["ü]", "[{"]}"#,
            r#"[[], [[]], [{}], [[{"k": "\\\\"}]], "tail", {}, {"x": {}, "y": []}]"#,
            r#"{"n": null, "t": true, "f": -1.5e-7, "s": "", "o": {"p": {"q": [{"r": 1}]}}}"#,
            "[]",
            "{}",
            "3",
        ];
        for c in cases {
            same(&serde_json::from_str(c).expect("a valid case"));
        }
        let sc = two_robots();
        let run = Run {
            steps: 1,
            robots: vec![
                track(&[(1.0, 2.0), (1.5, 2.5)], &[Mode::Start, Mode::Path]),
                track(&[(3.0, 4.0), (3.0, 4.0)], &[Mode::Start, Mode::Wait]),
            ],
            ..Default::default()
        };
        let verdict = Verdict {
            reached: vec![true, false],
            ..Default::default()
        };
        let report = RunReport::new(&sc, &[], &run, &verdict, Timings::default());
        same(&serde_json::to_value(&report).expect("a report serializes"));
        // And on the structs themselves, whose field order a `Value` would sort.
        let pretty = serde_json::to_string_pretty(&report).expect("a report serializes");
        assert_eq!(
            report.to_json(),
            inline_flat_arrays_by_chars(&pretty) + "\n"
        );
        let plan = PlanReport::new(&sc, &[], 0.0);
        same(&serde_json::to_value(&plan).expect("a plan serializes"));
    }

    fn inline_flat_arrays_by_chars(pretty: &str) -> String {
        let b = pretty.as_bytes();
        // Pass 1: for each `[`, whether an object opens before its `]`.
        let mut flat = vec![false; b.len()];
        let mut stack: Vec<(usize, bool)> = Vec::new();
        let mut in_str = false;
        let mut i = 0;
        while i < b.len() {
            let c = b[i];
            if in_str {
                match c {
                    b'\\' => i += 1,
                    b'"' => in_str = false,
                    _ => {}
                }
            } else {
                match c {
                    b'"' => in_str = true,
                    b'[' => stack.push((i, false)),
                    b'{' => {
                        if let Some(top) = stack.last_mut() {
                            top.1 = true;
                        }
                    }
                    b']' => {
                        if let Some((open, has_object)) = stack.pop() {
                            flat[open] = !has_object;
                            if let (true, Some(top)) = (has_object, stack.last_mut()) {
                                top.1 = true;
                            }
                        }
                    }
                    _ => {}
                }
            }
            i += 1;
        }
        // Pass 2: inside a flat array, drop whitespace outside strings; a comma gets one space.
        let mut out = String::with_capacity(pretty.len());
        let (mut depth, mut in_str, mut escaped) = (0usize, false, false);
        for (i, ch) in pretty.char_indices() {
            if in_str {
                out.push(ch);
                if escaped {
                    escaped = false;
                } else if ch == '\\' {
                    escaped = true;
                } else if ch == '"' {
                    in_str = false;
                }
                continue;
            }
            match ch {
                '"' => {
                    in_str = true;
                    out.push(ch);
                }
                '[' if depth > 0 || flat[i] => {
                    depth += 1;
                    out.push(ch);
                }
                ']' if depth > 0 => {
                    depth -= 1;
                    out.push(ch);
                }
                ',' if depth > 0 => out.push_str(", "),
                c if depth > 0 && c.is_whitespace() => {}
                c => out.push(c),
            }
        }
        out
    }

    #[test]
    fn csv_quotes_names_with_commas() {
        assert_eq!(csv_field("a,b"), "\"a,b\"");
        assert_eq!(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
        assert_eq!(csv_field("R1"), "R1");
    }
}
