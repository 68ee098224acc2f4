//! Benchmarks at scale: suites of MovingAI instances (maps × robot counts × moving blocks × move
//! rules × `.scen` files × seeds), each run through the whole method — offline phase, online
//! phase with a deadline, verification — and the tables and figure of what they did.
//!
//! No I/O here: the caller reads the map and `.scen` texts ([`Files`]), builds the scenarios with
//! [`build_scenario`], runs them with [`run_suite`], and writes [`results_csv`] and
//! [`summary_md`] (and catswarm-viz's `scaling_svg` draws the figure from the same rows).
//!
//! | part | what |
//! | --- | --- |
//! | [`Suite`] | the suite file and its instances, in suite order |
//! | [`build_scenario`], [`place_blocks`] | an instance as a validated scenario, its blocks from the seed |
//! | [`continuous_scenario`] | the generated continuous worlds `@ring` and `@disc` (no files) |
//! | [`lower_bound`] | the sum of each robot's own shortest path, in steps, under the same move rule |
//! | [`run_instance`], [`run_suite`] | one instance with a deadline; many in parallel, results in suite order |
//! | [`results_csv`], [`summary_md`] | `results.csv`, `summary.md` |
//! | [`groups`], [`median`] | the rows a summary line (or a figure's point) stands for |

mod continuous;
mod instance;
mod suite;
mod table;

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

pub use continuous::{continuous_scenario, continuous_toml, is_generated, DISC, RING, SQUARE};
pub use instance::{
    build_scenario, farthest_goal, lower_bound, place_blocks, place_finishable_blocks,
    scenario_toml, scenario_toml_at, Bfs, Files, BLOCK_START_DISTANCE,
};
pub use suite::{parse_list, Group, Suite};
pub use table::{groups, median, results_csv, summary_md, Key, RunInfo, RESULTS_HEADER};

use crate::offline::plan_all;
use crate::online::{never_all_home, simulate_until};
use crate::report::{self, RunReport, Timings};
use crate::scenario::Scenario;
use crate::verify::verify;
use crate::Workspace;

/// The separation benchmark instances keep between robots unless a suite says otherwise: 0.7
/// cell. MAPF's rules let a robot follow another into its cell whatever way that one leaves,
/// and a cycle of robots rotate; two robots doing so come within `1/√2 ≈ 0.707` cell of each
/// other mid-step. So 0.7 is the benchmark's own rule in continuous time (robots 0.7 cell wide);
/// with 1.0 (the contract's default, robots as wide as a cell) a robot may follow another only
/// straight on (or diagonally forward): a harder problem than the one MAPF solvers solve.
pub const MAPF_SEPARATION: f64 = 0.7;

/// A robot separation for a benchmark axis: finite and positive, so it compares and hashes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Separation(f64);

impl Separation {
    /// `None` unless `v` is finite and within `(0, 100]`.
    pub fn new(v: f64) -> Option<Separation> {
        (v.is_finite() && v > 0.0 && v <= 100.0).then_some(Separation(v))
    }

    /// [`Separation::new`], or the message a suite file or the command line shows.
    pub fn checked(v: f64) -> Result<Separation, String> {
        Separation::new(v).ok_or_else(|| {
            format!("{v} is not a separation; give a number of cells above 0, at most 100")
        })
    }

    pub fn get(self) -> f64 {
        self.0
    }
}

impl Default for Separation {
    fn default() -> Self {
        Separation(MAPF_SEPARATION)
    }
}

impl Eq for Separation {}

impl PartialOrd for Separation {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Separation {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

impl std::hash::Hash for Separation {
    fn hash<H: std::hash::Hasher>(&self, h: &mut H) {
        self.0.to_bits().hash(h);
    }
}

impl std::fmt::Display for Separation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// One benchmark instance: which map, agents, blocks, move rule and seed.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Instance {
    /// The map's name, without `.map`.
    pub map: String,
    /// `random` or `even`.
    pub scen_kind: String,
    /// The `.scen` file's number.
    pub scen: u32,
    /// The first `robots` agents of the `.scen`.
    pub robots: usize,
    /// Moving blocks placed from the seed.
    pub blocks: usize,
    pub seed: u64,
    /// 8 or 4.
    pub moves: u8,
    /// The online phase: catswarm's, catswarm's without the joint plan, or the paper's alone.
    pub method: crate::scenario::Method,
    /// The scenario's `sim.robot_separation`, in cells.
    pub separation: Separation,
    /// The scenario's `sim.max_steps`; `None`: its default.
    pub max_steps: Option<u32>,
}

impl Instance {
    /// `{map}.map`.
    pub fn map_file(&self) -> String {
        format!("{}.map", self.map)
    }

    /// `{map}-{scen_kind}-{scen}.scen`.
    pub fn scen_file(&self) -> String {
        format!("{}-{}.scen", self.map, self.scen_label())
    }

    /// `{scen_kind}-{scen}`, as `results.csv` writes it.
    pub fn scen_label(&self) -> String {
        format!("{}-{}", self.scen_kind, self.scen)
    }

    /// A name for messages and the scenario: `random-32-32-10/random-1/r100/b10/m4/s1`.
    pub fn name(&self) -> String {
        format!(
            "{}/{}/r{}/b{}/m{}/s{}",
            self.map,
            self.scen_label(),
            self.robots,
            self.blocks,
            self.moves,
            self.seed
        ) + &if self.method == crate::scenario::Method::Catswarm {
            String::new()
        } else {
            format!("/{}", self.method.as_str())
        } + &if self.separation == Separation::default() {
            String::new()
        } else {
            format!("/sep{}", self.separation)
        }
    }
}

/// How an instance ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Status {
    /// Every robot reached its goal and the verifier found no violation.
    Solved,
    /// The run used its steps (or ended) with some robot short of its goal, or with a violation.
    Incomplete,
    /// The time limit stopped the instance.
    Timeout,
    /// The offline phase found no path for some robot (the instance never ran).
    Error,
}

impl Status {
    /// As `results.csv` writes it.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Solved => "solved",
            Status::Incomplete => "incomplete",
            Status::Timeout => "timeout",
            Status::Error => "error",
        }
    }
}

/// What one instance did: a row of `results.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub instance: Instance,
    pub status: Status,
    /// Robots on their goals at the end, as the verifier found.
    pub reached: usize,
    /// The verifier's violations (of the steps run, for a timeout).
    pub violations: usize,
    pub deadlocks_resolved: usize,
    /// The arrival steps of the robots that arrived, added up (as `report.json`).
    pub sum_of_costs: usize,
    /// The largest arrival step; `None` when some robot did not arrive.
    pub makespan: Option<usize>,
    /// [`lower_bound`]; `None` when some goal is unreachable.
    pub lower_bound: Option<u64>,
    /// Steps simulated.
    pub steps: usize,
    pub offline_seconds: f64,
    pub online_seconds: f64,
    /// The process's peak resident memory so far, in MiB, when the caller measured it.
    pub peak_rss_mb: Option<f64>,
    /// The grid planner's first solution before its refinement: sum of costs, and seconds from
    /// the search's start (beyond the contract; `None` without a static joint plan).
    pub first_sum_of_costs: Option<u64>,
    pub first_seconds: Option<f64>,
    /// Robot–block hits the grid planner named (report.json's `cornered`), by reason:
    /// `surrounded` (no move open to the robot was clear) and `crowded` (clear moves were held
    /// by other robots: a defect of the plan); a `trapped` robot (it took a hit that spared it
    /// more ahead, see [`crate::lacam::Reason::Trapped`]) is counted in neither.
    pub surrounded: usize,
    pub crowded: usize,
    /// Of those, the hits no plan could have avoided (report.json's `cornered[].unavoidable`).
    pub unavoidable: usize,
    /// Proven that no plan on the grid's moves could have solved the instance within its
    /// `max_steps`: at every step some goal was covered by a block ([`never_all_home`]; looked
    /// for on unsolved grid instances with blocks, after the run and outside its timings).
    pub impossible: bool,
}

impl Row {
    /// Sum of costs over the lower bound, when every robot arrived (and the bound is positive).
    pub fn soc_ratio(&self) -> Option<f64> {
        match (self.makespan, self.lower_bound) {
            (Some(_), Some(lb)) if lb > 0 => Some(self.sum_of_costs as f64 / lb as f64),
            _ => None,
        }
    }

    /// Offline plus online seconds.
    pub fn seconds(&self) -> f64 {
        self.offline_seconds + self.online_seconds
    }
}

/// The longest time limit per instance, in seconds (about 11.6 days): beyond it a limit means
/// nothing, and `Duration` cannot hold every `f64`.
pub const MAX_TIME_LIMIT: f64 = 1e6;

/// A time limit per instance in seconds: positive, finite, at most [`MAX_TIME_LIMIT`].
pub fn check_time_limit(t: f64) -> Result<Duration, String> {
    if t.is_finite() && t > 0.0 && t <= MAX_TIME_LIMIT {
        Ok(Duration::from_secs_f64(t))
    } else {
        Err(format!(
            "must be a positive number of seconds up to {MAX_TIME_LIMIT:e}, is {}",
            crate::limits::short_number(t)
        ))
    }
}

/// Runs one instance: the offline phase (on a workspace built for the scenario's move rule), the
/// online phase until every robot arrives, `max_steps` runs out or the deadline `time_limit`
/// after the start passes (checked once per step, and once after the offline phase), then the
/// verifier on what was run. The result does not depend on the number of threads, except for the
/// seconds.
pub fn run_instance(inst: &Instance, sc: &Scenario, time_limit: Option<Duration>) -> Row {
    let (mut row, ws) = run_timed(inst, sc, time_limit);
    // Not the planner's work: computed after the run, outside its timings and its deadline.
    row.lower_bound = lower_bound(&ws, &sc.robots);
    row.impossible = row.status != Status::Solved
        && sc.world.map.is_some()
        && never_all_home(sc, &ws, sc.sim.max_steps as usize).is_some();
    row
}

fn run_timed(inst: &Instance, sc: &Scenario, time_limit: Option<Duration>) -> (Row, Workspace) {
    let start = Instant::now();
    // A deadline past what the clock can hold is no deadline.
    let deadline = time_limit.and_then(|d| start.checked_add(d));
    // The offline phase as `catswarm run` times it: the prepared workspace and every path.
    let ws = Workspace::for_scenario(sc);
    let planned = plan_all(&ws, &sc.robots, &sc.apf);
    let offline_seconds = start.elapsed().as_secs_f64();
    let mut row = Row {
        instance: inst.clone(),
        status: Status::Error,
        reached: 0,
        violations: 0,
        deadlocks_resolved: 0,
        sum_of_costs: 0,
        makespan: None,
        lower_bound: None,
        steps: 0,
        offline_seconds,
        online_seconds: 0.0,
        peak_rss_mb: None,
        first_sum_of_costs: None,
        first_seconds: None,
        surrounded: 0,
        crowded: 0,
        unavoidable: 0,
        impossible: false,
    };
    let Ok(paths) = planned else {
        return (row, ws);
    };
    if deadline.is_some_and(|d| Instant::now() >= d) {
        row.status = Status::Timeout;
        row.reached = sc
            .robots
            .iter()
            .filter(|r| r.start.distance(r.goal) <= 1e-6)
            .count();
        return (row, ws);
    }
    let t = Instant::now();
    let (run, timed_out) = simulate_until(sc, &ws, &paths, deadline);
    row.online_seconds = t.elapsed().as_secs_f64();
    let verdict = verify(sc, &report::trajectories(sc, &run));
    let rep = RunReport::new(sc, &paths, &run, &verdict, Timings::default());
    let s = &rep.summary;
    row.reached = s.reached;
    row.violations = s.collisions;
    row.deadlocks_resolved = s.deadlocks_resolved;
    row.sum_of_costs = s.sum_of_costs;
    row.first_sum_of_costs = run.joint_plan.map(|j| j.first_sum_of_costs);
    row.first_seconds = run.joint_plan.map(|j| j.first_seconds);
    row.makespan = s.makespan;
    let named = |r: crate::lacam::Reason| {
        let r = r.as_str();
        run.cornered.iter().filter(|c| c.reason == r).count()
    };
    row.surrounded = named(crate::lacam::Reason::Surrounded);
    row.crowded = named(crate::lacam::Reason::Crowded);
    row.unavoidable = run
        .cornered
        .iter()
        .filter(|c| c.unavoidable.is_some())
        .count();
    row.steps = s.steps;
    row.status = if timed_out {
        Status::Timeout
    } else if rep.success() {
        Status::Solved
    } else {
        Status::Incomplete
    };
    (row, ws)
}

/// Runs instances `jobs` at a time and returns their rows in the order given, whatever the
/// threads did. `after(&mut row)` runs on the worker as each instance ends (to measure memory,
/// to show progress).
///
/// Each of the `jobs` workers is a plain thread with its own rayon pool of
/// `max(1, cores / jobs)` threads for the instance's parallel parts (offline phase, verifier):
/// one rayon pool for all would let a thread waiting inside one instance steal and run a whole
/// other instance, charging its time (and its deadline) to the first.
pub fn run_suite<F>(
    cases: &[(Instance, Scenario)],
    jobs: usize,
    time_limit: Option<Duration>,
    after: F,
) -> Vec<Row>
where
    F: Fn(&mut Row) + Sync,
{
    run_suite_until(cases, jobs, time_limit, &AtomicBool::new(false), after)
}

/// [`run_suite`] that starts no instance once `stop` is true (Ctrl-C in the CLI); the running
/// ones finish. Returns the rows of the instances run, in the order given.
pub fn run_suite_until<F>(
    cases: &[(Instance, Scenario)],
    jobs: usize,
    time_limit: Option<Duration>,
    stop: &AtomicBool,
    after: F,
) -> Vec<Row>
where
    F: Fn(&mut Row) + Sync,
{
    let jobs = jobs.clamp(1, cases.len().max(1));
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let inner = (cores / jobs).max(1);
    let next = AtomicUsize::new(0);
    let rows: Mutex<Vec<Option<Row>>> = Mutex::new(vec![None; cases.len()]);
    std::thread::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(inner)
                    .build()
                    .expect("a rayon pool for the bench worker");
                while !stop.load(Ordering::Relaxed) {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some((inst, sc)) = cases.get(k) else {
                        break;
                    };
                    let mut row = pool.install(|| run_instance(inst, sc, time_limit));
                    after(&mut row);
                    rows.lock().expect("no worker panicked")[k] = Some(row);
                }
            });
        }
    });
    rows.into_inner()
        .expect("no worker panicked")
        .into_iter()
        .flatten()
        .collect()
}
