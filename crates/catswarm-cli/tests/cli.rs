//! The command line against CONTRACT.md: outputs, exit codes, and the messages for bad input.
//! One test binary for the crate (faster to link); each test is named after what it guards.
//! Exit codes are the ones the contract requires for the input, never read back from the run's
//! own report, and the report's numbers are recomputed from trajectories.csv ([`oracle`]).

mod oracle;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use serde_json::Value;
use tempfile::TempDir;

#[path = "cli/hostile.rs"]
mod hostile;

const BIN: &str = env!("CARGO_BIN_EXE_catswarm");

fn paper_toml() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper.toml")
}

/// Runs `catswarm ARGS` in `cwd`.
fn catswarm(cwd: &Path, args: &[&str]) -> Output {
    catswarm_with(cwd, args, None)
}

/// [`catswarm`] with `CATSWARM_DATA` set to `data`, or unset (whatever the tests' own
/// environment holds).
fn catswarm_with(cwd: &Path, args: &[&str], data: Option<&Path>) -> Output {
    let mut cmd = Command::new(BIN);
    cmd.args(args).current_dir(cwd);
    match data {
        Some(d) => cmd.env("CATSWARM_DATA", d),
        None => cmd.env_remove("CATSWARM_DATA"),
    };
    let out = cmd.output().expect("the binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !stderr.contains("panicked"),
        "catswarm {args:?} panicked:\n{stderr}"
    );
    out
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn read_report(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("report.json")).expect("report.json is written");
    serde_json::from_str(&text).expect("report.json is JSON")
}

/// The paper scenario's distances and its two 1 x 1 blocks.
fn paper_rules() -> oracle::Rules {
    rules(1.0, 0.5, &[("M1", (1.0, 1.0)), ("M2", (1.0, 1.0))])
}

fn rules(separation: f64, clearance: f64, blocks: &[(&str, (f64, f64))]) -> oracle::Rules {
    oracle::Rules {
        separation,
        clearance,
        resolution: 1.0,
        sizes: blocks.iter().map(|(n, s)| (n.to_string(), *s)).collect(),
    }
}

/// The report in `dir` checked against `dir/trajectories.csv`; the violations found there.
fn check_outputs(dir: &Path, rules: &oracle::Rules) -> Vec<oracle::Found> {
    oracle::check_report(&read_report(dir), &oracle::read_csv(dir), rules)
}

/// A folder holding scenario files; every run writes into `out/` under it.
struct Case {
    dir: TempDir,
}

impl Case {
    fn new() -> Case {
        Case {
            dir: tempfile::tempdir().expect("a temporary folder"),
        }
    }

    fn path(&self) -> &Path {
        self.dir.path()
    }

    fn file(&self, name: &str, text: &str) -> &Case {
        std::fs::write(self.path().join(name), text).expect("write a test file");
        self
    }

    fn out(&self) -> PathBuf {
        self.path().join("out")
    }

    /// The names of the files in the out folder, sorted.
    fn out_names(&self) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(self.out())
            .expect("the out folder exists")
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    fn run(&self, scenario: &str) -> Output {
        catswarm(self.path(), &["run", scenario, "--out", "out"])
    }

    /// `run SCENARIO` must exit 2, write nothing, and say each of `needles` on stderr.
    fn refuses(&self, scenario: &str, needles: &[&str]) {
        let out = self.run(scenario);
        let err = stderr(&out);
        assert_eq!(
            out.status.code(),
            Some(2),
            "exit status for {scenario}; stderr:\n{err}"
        );
        assert!(
            !self.out().exists(),
            "{scenario}: the out folder was created for a bad input"
        );
        assert!(err.starts_with("catswarm: error: "), "stderr: {err}");
        for n in needles {
            assert!(err.contains(n), "stderr lacks `{n}`:\n{err}");
        }
        assert!(
            stdout(&out).is_empty(),
            "stdout for a bad input: {}",
            stdout(&out)
        );
    }
}

const WS: &str = "[workspace]\nwidth = 10.0\nheight = 10.0\n";
const R1: &str = "[[robots]]\nname = \"R1\"\nstart = [1.0, 1.0]\ngoal = [8.0, 8.0]\n";

/// An open 4 x 4 MovingAI map and a `.scen` with one agent.
const OPEN_MAP: &str = "type octile\nheight 4\nwidth 4\nmap\n....\n....\n....\n....\n";
const ONE_AGENT_SCEN: &str = "version 1\n0\topen.map\t4\t4\t0\t0\t3\t3\t4.24264069\n";

// ---- the outputs -------------------------------------------------------------------------------

#[test]
fn demo_exits_0_and_writes_the_contract_report_and_trajectories() {
    let case = Case::new();
    let out = catswarm(case.path(), &["demo", "--out", "out"]);
    // The paper's scenario is solved without a violation: the contract's exit 0.
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let report = read_report(&case.out());
    let found = check_outputs(&case.out(), &paper_rules());
    assert!(found.is_empty(), "{found:?}");
    assert_eq!(report["summary"]["reached"], 12);

    assert_eq!(report["format"], "catswarm-report/1");
    assert_eq!(report["scenario"], "paper-12");
    assert_eq!(report["seed"], 1);
    let s = &report["summary"];
    for k in [
        "robots",
        "reached",
        "collisions",
        "steps",
        "sum_of_costs",
        "deadlocks_resolved",
    ] {
        assert!(s[k].is_u64(), "summary.{k} = {}", s[k]);
    }
    for k in ["offline_seconds", "online_seconds"] {
        assert!(
            s[k].as_f64().is_some_and(|v| v >= 0.0),
            "summary.{k} = {}",
            s[k]
        );
    }
    assert!(s["makespan"].is_u64() || s["makespan"].is_null());
    assert_eq!(s["robots"], 12);
    assert_eq!(s["verifier"], "catswarm-verify");
    let violations = report["violations"].as_array().expect("violations[]");
    assert_eq!(s["collisions"].as_u64(), Some(violations.len() as u64));

    let robots = report["robots"].as_array().expect("robots[]");
    assert_eq!(robots.len(), 12);
    let r1 = &robots[0];
    assert_eq!(r1["name"], "R1");
    assert_eq!(r1["start"], serde_json::json!([4.0, 12.5]));
    assert_eq!(r1["goal"], serde_json::json!([9.0, 24.0]));
    for k in [
        "offline_points",
        "online_points",
        "seek_steps",
        "track_steps",
        "wait_steps",
    ] {
        assert!(r1[k].is_u64(), "robots[0].{k} = {}", r1[k]);
    }
    for k in ["offline_length", "online_length"] {
        assert!(r1[k].is_f64(), "robots[0].{k} = {}", r1[k]);
    }
    assert!(r1["reached"].is_boolean() && r1["local_minimum"].is_boolean());
    let path = r1["offline_path"].as_array().expect("offline_path");
    assert_eq!(path.len() as u64, r1["offline_points"].as_u64().unwrap());
    assert_eq!(path[0], r1["start"]);
    let reached = robots.iter().filter(|r| r["reached"] == true).count() as u64;
    assert_eq!(s["reached"].as_u64(), Some(reached));
    for r in robots {
        assert_eq!(
            r["arrival_step"].is_u64(),
            r["reached"] == true,
            "{}",
            r["name"]
        );
    }

    let csv =
        std::fs::read_to_string(case.out().join("trajectories.csv")).expect("trajectories.csv");
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("step,agent,kind,x,y,mode"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let steps = s["steps"].as_u64().unwrap() as usize;
    assert_eq!(
        rows.len(),
        (steps + 1) * (12 + 2),
        "(steps + 1) x (robots + blocks) rows"
    );
    assert_eq!(rows[0], ["0", "R1", "robot", "4", "12.5", "start"]);
    assert_eq!(rows[12][..3], ["0", "M1", "obstacle"]);
    assert_eq!(rows[13][5], "moving");
    let modes = [
        "start", "path", "seek", "track", "wait", "arrived", "moving",
    ];
    assert!(rows.iter().all(|r| r.len() == 6 && modes.contains(&r[5])));
    let last = &rows[(steps + 1) * 14 - 14];
    assert_eq!(last[0], steps.to_string());

    let table = stdout(&out);
    assert!(
        table.contains("R12") && table.contains("[27.5,11]"),
        "{table}"
    );
    assert!(
        table.contains("Total elapsed time (offline phase)"),
        "{table}"
    );
    assert!(
        table.contains(&format!("verifier: {} violation", violations.len())),
        "{table}"
    );
    assert!(
        table.contains(&format!("{reached}/12 robots reached their goals")),
        "{table}"
    );
}

/// The demo's seek-mode time is part of its online phase: once one decision in eight was timed
/// and counted eight times, and the paper's 12 robots reported 0.00143 s of seek mode in a
/// 0.00125 s online phase.
#[test]
fn demo_seek_seconds_never_exceed_the_online_phase() {
    let case = Case::new();
    for seed in ["1", "2", "3"] {
        let out = catswarm(
            case.path(),
            &["demo", "--out", "out", "--no-figures", "--seed", seed],
        );
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        let s = &read_report(&case.out())["summary"];
        let (seek, online) = (s["seek_seconds"].as_f64(), s["online_seconds"].as_f64());
        let (seek, online) = (seek.expect("a number"), online.expect("a number"));
        assert!(seek > 0.0, "seed {seed}: seek mode timed at 0");
        assert!(
            seek <= online,
            "seed {seed}: seek {seek} s > online {online} s"
        );
    }
}

#[test]
fn out_defaults_to_catswarm_out() {
    let case = Case::new();
    catswarm(case.path(), &["demo"]);
    assert!(case.path().join("catswarm-out/report.json").is_file());
    assert!(case.path().join("catswarm-out/trajectories.csv").is_file());
}

const FIGURES: [&str; 4] = ["paths.svg", "field.svg", "replay.gif", "replay.html"];

#[test]
fn demo_writes_the_four_figures_beside_the_report() {
    let case = Case::new();
    let out = catswarm(case.path(), &["demo", "--out", "out"]);
    let table = stdout(&out);
    for f in FIGURES {
        let p = case.out().join(f);
        assert!(p.is_file(), "{f} is written");
        assert!(
            std::fs::metadata(&p).unwrap().len() > 1000,
            "{f} is not empty"
        );
        assert!(table.contains(f), "stdout names {f}:\n{table}");
    }
    let svg = std::fs::read_to_string(case.out().join("field.svg")).unwrap();
    assert!(
        svg.contains("for the goal of R1"),
        "the first robot's field by default"
    );
    assert!(
        std::fs::metadata(case.out().join("replay.gif"))
            .unwrap()
            .len()
            < 2 << 20
    );
    // Not a terminal: no progress bar on stderr.
    assert!(stderr(&out).is_empty(), "stderr: {}", stderr(&out));
}

#[test]
fn no_figures_writes_only_the_report_and_trajectories() {
    let case = Case::new();
    catswarm(case.path(), &["demo", "--out", "out", "--no-figures"]);
    assert_eq!(case.out_names(), ["report.json", "trajectories.csv"]);
}

#[test]
fn field_robot_chooses_whose_goal_the_field_shows() {
    let case = Case::new();
    catswarm(
        case.path(),
        &["demo", "--out", "out", "--field-robot", "R7"],
    );
    let svg = std::fs::read_to_string(case.out().join("field.svg")).unwrap();
    assert!(svg.contains("for the goal of R7"));
    let html = std::fs::read_to_string(case.out().join("replay.html")).unwrap();
    assert!(html.contains("\"robot\":\"R7\""));
}

#[test]
fn an_unknown_field_robot_is_refused_before_anything_is_written() {
    let case = Case::new();
    let out = catswarm(
        case.path(),
        &["demo", "--out", "out", "--field-robot", "R99"],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(!case.out().exists(), "nothing is written");
    let err = stderr(&out);
    assert!(
        err.starts_with("catswarm: error: ")
            && err.contains("--field-robot")
            && err.contains("R99"),
        "{err}"
    );
    assert!(
        err.contains("R1, R2"),
        "the message names robots to choose from: {err}"
    );
    assert!(stdout(&out).is_empty());
}

#[test]
fn run_of_the_shipped_paper_file_equals_the_built_in_demo() {
    let case = Case::new();
    let paper = paper_toml();
    catswarm(case.path(), &["demo", "--out", "a", "--reproducible"]);
    catswarm(
        case.path(),
        &[
            "run",
            paper.to_str().unwrap(),
            "--out",
            "b",
            "--reproducible",
        ],
    );
    for f in ["report.json", "trajectories.csv"] {
        let a = std::fs::read(case.path().join("a").join(f)).unwrap();
        let b = std::fs::read(case.path().join("b").join(f)).unwrap();
        assert!(
            a == b,
            "{f} differs between demo and run scenarios/paper.toml"
        );
    }
}

#[test]
fn reproducible_runs_write_byte_identical_files() {
    let case = Case::new();
    catswarm(case.path(), &["demo", "--out", "a", "--reproducible"]);
    catswarm(case.path(), &["demo", "--out", "b", "--reproducible"]);
    for f in ["report.json", "trajectories.csv"]
        .into_iter()
        .chain(FIGURES)
    {
        let a = std::fs::read(case.path().join("a").join(f)).unwrap();
        let b = std::fs::read(case.path().join("b").join(f)).unwrap();
        assert!(a == b, "{f} differs between two reproducible runs");
    }
    let s = &read_report(&case.path().join("a"))["summary"];
    for k in ["offline_seconds", "online_seconds", "verify_seconds"] {
        assert_eq!(s[k].as_f64(), Some(0.0), "summary.{k}");
    }
}

#[test]
fn seed_overrides_the_scenarios_seed() {
    let case = Case::new();
    catswarm(case.path(), &["demo", "--out", "a"]);
    catswarm(case.path(), &["demo", "--out", "b", "--seed", "42"]);
    assert_eq!(read_report(&case.path().join("a"))["seed"], 1);
    assert_eq!(read_report(&case.path().join("b"))["seed"], 42);
}

#[test]
fn plan_writes_the_offline_report_only() {
    let case = Case::new();
    let paper = paper_toml();
    let out = catswarm(
        case.path(),
        &["plan", paper.to_str().unwrap(), "--out", "out"],
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let report = read_report(&case.out());
    assert_eq!(report["format"], "catswarm-report/1");
    assert!(report["summary"]["offline_seconds"].is_f64());
    assert!(report["summary"].get("online_seconds").is_none());
    assert!(report.get("violations").is_none());
    let r = &report["robots"][11];
    assert_eq!(r["name"], "R12");
    assert!(
        r["offline_points"].is_u64()
            && r["offline_path"].is_array()
            && r["local_minimum"].is_boolean()
    );
    assert!(r.get("online_points").is_none() && r.get("reached").is_none());
    assert!(!case.out().join("trajectories.csv").exists());
    let table = stdout(&out);
    assert!(
        table.contains("A*") && table.contains("[27.5,11]"),
        "{table}"
    );
    assert!(
        table.contains("Total elapsed time (offline phase)"),
        "{table}"
    );
}

#[test]
fn a_json_scenario_with_the_same_fields_runs() {
    let case = Case::new();
    case.file(
        "s.json",
        r#"{
  "name": "json-two",
  "seed": 7,
  "workspace": { "width": 10.0, "height": 10.0, "boundary": "rect" },
  "obstacles": [ { "circle": { "center": [5.0, 5.0], "radius": 1.0 } } ],
  "robots": [
    { "name": "R1", "start": [1.0, 1.0], "goal": [8.0, 8.0] },
    { "name": "R2", "start": [1.0, 8.0], "goal": [8.0, 1.0] }
  ],
  "csa": { "mixture_ratio": 0.5 }
}
"#,
    );
    let out = case.run("s.json");
    // Two robots crossing an open 10 x 10 room: solvable, so exit 0.
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let report = read_report(&case.out());
    check_outputs(&case.out(), &rules(1.0, 0.5, &[]));
    assert_eq!(report["scenario"], "json-two");
    assert_eq!(report["seed"], 7);
    assert_eq!(report["robots"][1]["goal"], serde_json::json!([8.0, 1.0]));
}

#[test]
fn a_map_and_scen_are_read_relative_to_the_scenario_file() {
    let case = Case::new();
    std::fs::create_dir(case.path().join("maps")).unwrap();
    case.file("maps/open.map", OPEN_MAP).file("maps/open.scen", ONE_AGENT_SCEN).file(
        "maps/s.toml",
        "[workspace]\nmap = \"open.map\"\n[robots_from_scen]\nfile = \"open.scen\"\ncount = 1\n",
    );
    let out = case.run("maps/s.toml");
    // One agent on an open 4 x 4 map: solvable, so exit 0.
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let report = read_report(&case.out());
    check_outputs(&case.out(), &rules(1.0, 0.5, &[]));
    assert_eq!(
        report["scenario"], "s",
        "the default name is the file's stem"
    );
    assert_eq!(report["robots"][0]["name"], "a0");
    assert_eq!(report["robots"][0]["goal"], serde_json::json!([3.0, 3.0]));
}

#[test]
fn a_closed_stdout_pipe_is_not_an_error() {
    let case = Case::new();
    let mut child = Command::new(BIN)
        .args(["demo", "--out", "out"])
        .current_dir(case.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = stderr(&out);
    assert!(!err.contains("panicked") && !err.contains("error"), "{err}");
    // The demo still succeeds, and says so in its status.
    assert_eq!(out.status.code(), Some(0));
    assert!(case.out().join("trajectories.csv").is_file());
}

// ---- exit codes the contract requires, and the report against trajectories.csv ----------------

#[test]
fn small_solvable_scenarios_exit_0_with_every_robot_home() {
    let case = Case::new();
    let circle = "[workspace]\nwidth = 12.0\nheight = 12.0\nboundary = \"circle\"\n\
        [[obstacles]]\nrect = { min = [5.0, 5.0], max = [7.0, 7.0] }\n\
        [[robots]]\nname = \"A\"\nstart = [2.0, 6.0]\ngoal = [10.0, 6.0]\n\
        [[robots]]\nname = \"B\"\nstart = [6.0, 2.0]\ngoal = [6.0, 10.0]\n";
    case.file("rect.toml", &format!("{WS}{R1}"))
        .file("circle.toml", circle)
        .file("open.map", OPEN_MAP)
        .file("open.scen", ONE_AGENT_SCEN)
        .file(
            "map.toml",
            "[workspace]\nmap = \"open.map\"\n[robots_from_scen]\nfile = \"open.scen\"\ncount = 1\n",
        );
    for f in ["rect.toml", "circle.toml", "map.toml"] {
        let out = case.run(f);
        assert_eq!(out.status.code(), Some(0), "{f}: {}", stderr(&out));
        let found = check_outputs(&case.out(), &rules(1.0, 0.5, &[]));
        assert!(found.is_empty(), "{f}: {found:?}");
        let s = &read_report(&case.out())["summary"];
        assert_eq!(s["reached"], s["robots"], "{f}");
        std::fs::remove_dir_all(case.out()).unwrap();
    }
}

#[test]
fn a_run_cut_short_by_max_steps_exits_1_and_still_writes_its_outputs() {
    let case = Case::new();
    case.file("s.toml", &format!("{WS}{R1}[sim]\nmax_steps = 1\n"));
    let out = case.run("s.toml");
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let report = read_report(&case.out());
    check_outputs(&case.out(), &rules(1.0, 0.5, &[]));
    let s = &report["summary"];
    assert_eq!(
        (s["steps"].as_u64(), s["reached"].as_u64()),
        (Some(1), Some(0))
    );
    assert!(s["makespan"].is_null() && report["robots"][0]["arrival_step"].is_null());
    assert_eq!(s["sum_of_costs"], 0);
    assert!(
        stdout(&out).contains("0/1 robots reached"),
        "{}",
        stdout(&out)
    );
}

#[test]
fn an_unreachable_goal_exits_2_writes_nothing_and_names_the_robot() {
    let case = Case::new();
    // The goal (2, 2) is walled in by blocked cells.
    case.file(
        "walled.map",
        "type octile\nheight 4\nwidth 4\nmap\n....\n.@@@\n.@.@\n.@@@\n",
    )
    .file(
        "s.toml",
        "[workspace]\nmap = \"walled.map\"\n\
         [[robots]]\nname = \"R1\"\nstart = [0.0, 0.0]\ngoal = [2.0, 2.0]\n",
    );
    case.refuses("s.toml", &["s.toml:", "R1", "unreachable"]);
}

/// In a one-cell-wide corridor a block comes at R, which starts on its goal: R steps towards it
/// and back (1 from the block at each step, the clearance 0.5 kept), and the run ends when R is
/// home again. Its arrival is the step it came back, not step 0 when it first stood there.
#[test]
fn arrival_step_is_the_return_of_a_robot_that_left_its_goal() {
    let case = Case::new();
    case.file("corridor.map", "type octile\nheight 1\nwidth 5\nmap\n.....\n")
        .file(
            "s.toml",
            // The reactive layer's escape: among blocks on a grid map the catswarm method plans
            // with them instead (crates/catswarm-core/tests/dynamic.rs tests its step aside).
            "[workspace]\nmap = \"corridor.map\"\n[sim]\nmethod = \"reactive\"\n\
             [[moving_obstacles]]\nname = \"M\"\ncenter = [1.0, 0.0]\nsize = [1.0, 1.0]\nvelocity = [1.0, 0.0]\n\
             [[robots]]\nname = \"R\"\nstart = [4.0, 0.0]\ngoal = [4.0, 0.0]\n",
        );
    let out = case.run("s.toml");
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let csv = oracle::read_csv(&case.out());
    let r = &csv.robots[0];
    let left = r.pos.iter().position(|p| *p != (4.0, 0.0));
    assert!(left.is_some(), "R should leave its goal: {:?}", r.pos);
    let report = read_report(&case.out());
    let back = report["robots"][0]["arrival_step"]
        .as_u64()
        .expect("R arrives");
    assert!(
        back as usize > left.unwrap(),
        "arrival {back}, left at {left:?}"
    );
    assert_eq!(back, oracle::arrival(r, (4.0, 0.0)).unwrap() as u64);
    check_outputs(&case.out(), &rules(1.0, 0.5, &[("M", (1.0, 1.0))]));
}

/// A world the randomized safety property found (tests/props in the core crate): a 1.5 x 0.5
/// block at half speed sweeps R1 in a small circular room. The run must exit 1, and its
/// report must list each violation at its step with the distance measured here.
#[test]
fn a_run_with_a_violation_exits_1_and_reports_each_at_its_step_and_distance() {
    let case = Case::new();
    case.file("s.toml", SWEPT_BY_A_BLOCK);
    let out = case.run("s.toml");
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let found = check_outputs(&case.out(), &rules(1.0, 0.5, &[("M0", (1.5, 0.5))]));
    assert!(!found.is_empty(), "the block should reach R1");
    assert!(found
        .iter()
        .all(|f| f.0 == "robot-moving-obstacle" && f.2 == ["R1", "M0"]));
    let report = read_report(&case.out());
    let v = &report["violations"][0];
    assert!(v["step"].as_u64().unwrap() > 0 && v["distance"].as_f64().unwrap() < 0.5);
}

const SWEPT_BY_A_BLOCK: &str = "name = \"prop\"\nseed = 108553369\n\
    [workspace]\nwidth = 8.0\nheight = 8.0\nboundary = \"circle\"\nspherical = true\n\
    [[obstacles]]\nrect = { min = [7.0, 2.0], max = [8.0, 5.0] }\n\
    [[moving_obstacles]]\nname = \"M0\"\ncenter = [4.5, 3.5]\nsize = [1.5, 0.5]\nvelocity = [0.5, 0.0]\n\
    [[robots]]\nname = \"R0\"\nstart = [3.0, 1.0]\ngoal = [5.0, 3.0]\n\
    [[robots]]\nname = \"R1\"\nstart = [2.0, 2.0]\ngoal = [5.0, 6.0]\n\
    [[robots]]\nname = \"R2\"\nstart = [2.0, 4.0]\ngoal = [5.0, 2.0]\n\
    [sim]\nmax_steps = 40\nrobot_separation = 1.0\nmoves = 8\nmethod = \"catswarm\"\n";

// ---- verify ------------------------------------------------------------------------------------

#[test]
fn verify_on_a_demos_output_exits_0_and_repeats_the_reports_counts() {
    let case = Case::new();
    let paper = paper_toml();
    let paper = paper.to_str().unwrap();
    catswarm(case.path(), &["demo", "--out", "out"]);
    let report = read_report(&case.out());
    let out = catswarm(case.path(), &["verify", paper, "out"]);
    // The demo's trajectories break no rule and bring every robot home: exit 0.
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = stdout(&out);
    let s = &report["summary"];
    let want = format!("verifier: {} violation", s["collisions"]);
    assert!(text.contains(&want), "{text}");
    assert!(
        text.contains(&format!("{}/12 robots reached their goals", s["reached"])),
        "{text}"
    );
    assert_eq!(
        text.lines().count() as u64,
        s["collisions"].as_u64().unwrap() + 1,
        "{text}"
    );
}

#[test]
fn verify_finds_a_robot_moved_off_its_goal() {
    let case = Case::new();
    let paper = paper_toml();
    catswarm(case.path(), &["demo", "--out", "out"]);
    let csv_path = case.out().join("trajectories.csv");
    let csv = std::fs::read_to_string(&csv_path).unwrap();
    // Move R1's last row one hundredth away from its goal.
    let mut lines: Vec<String> = csv.lines().map(String::from).collect();
    let i = lines
        .iter()
        .rposition(|l| l.split(',').nth(1) == Some("R1"))
        .unwrap();
    let f: Vec<&str> = lines[i].split(',').collect();
    let x: f64 = f[3].parse().unwrap();
    lines[i] = format!("{},{},{},{},{},{}", f[0], f[1], f[2], x + 0.01, f[4], f[5]);
    std::fs::write(&csv_path, lines.join("\n") + "\n").unwrap();
    let out = catswarm(case.path(), &["verify", paper.to_str().unwrap(), "out"]);
    assert_eq!(out.status.code(), Some(1), "{}", stdout(&out));
    assert!(
        stdout(&out).contains("11/12 robots reached"),
        "{}",
        stdout(&out)
    );
}

#[test]
fn verify_refuses_an_unreadable_or_malformed_trajectories_file() {
    let case = Case::new();
    let paper = paper_toml();
    let paper = paper.to_str().unwrap();
    let out = catswarm(case.path(), &["verify", paper, "nowhere"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("trajectories.csv"),
        "{}",
        stderr(&out)
    );

    std::fs::create_dir(case.out()).unwrap();
    let bad = "step,agent,kind,x,y,mode\n0,R1,robot,4,12.5,start\n0,R2,robot,nan,12.5,start\n";
    case.file("out/trajectories.csv", bad);
    let out = catswarm(case.path(), &["verify", paper, "out"]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(
        err.contains("trajectories.csv:3:") && err.contains("not a finite number"),
        "{err}"
    );
}

// ---- bad input: exit 2, nothing written, the message names file, line and field ---------------

#[test]
fn malformed_toml_names_the_line() {
    let case = Case::new();
    let r1 = R1.replace("[1.0, 1.0]", "[1.0 1.0]");
    case.file("bad.toml", &format!("{WS}{r1}"));
    case.refuses("bad.toml", &["bad.toml:6:", "invalid array"]);
    assert_eq!(
        stderr(&case.run("bad.toml")).lines().count(),
        1,
        "one line on stderr"
    );
    case.file("bad2.toml", "[workspace]\nwidth = 10.0\nheight = = 10.0\n");
    case.refuses("bad2.toml", &["bad2.toml:3:"]);
}

#[test]
fn an_unknown_field_is_named_with_its_line() {
    let case = Case::new();
    case.file("s.toml", &format!("{WS}{R1}colour = \"red\"\n"));
    case.refuses("s.toml", &["s.toml:8:", "unknown field `colour`"]);
}

#[test]
fn a_nan_radius_is_refused() {
    let case = Case::new();
    case.file(
        "s.toml",
        &format!("{WS}[[obstacles]]\ncircle = {{ center = [5.0, 5.0], radius = nan }}\n{R1}"),
    );
    case.refuses(
        "s.toml",
        &["s.toml:4:", "obstacles[0].circle.radius", "NaN"],
    );
}

#[test]
fn a_negative_radius_is_refused() {
    let case = Case::new();
    case.file(
        "s.toml",
        &format!("{WS}[[obstacles]]\ncircle = {{ center = [5.0, 5.0], radius = -1.0 }}\n{R1}"),
    );
    case.refuses("s.toml", &["s.toml:4:", "obstacles[0].circle.radius", "-1"]);
}

#[test]
fn a_mixture_ratio_above_one_is_refused() {
    let case = Case::new();
    case.file("s.toml", &format!("{WS}{R1}[csa]\nmixture_ratio = 1.5\n"));
    case.refuses("s.toml", &["s.toml:9:", "csa.mixture_ratio", "1.5"]);
}

#[test]
fn an_unknown_online_method_is_refused() {
    let case = Case::new();
    case.file("s.toml", &format!("{WS}{R1}[sim]\nmethod = \"magic\"\n"));
    case.refuses("s.toml", &["s.toml:9:", "sim.method", "magic", "paper"]);
}

#[test]
fn a_start_inside_an_obstacle_is_refused() {
    let case = Case::new();
    case.file(
        "s.toml",
        &format!("{WS}[[obstacles]]\nrect = {{ min = [0.5, 0.5], max = [2.0, 2.0] }}\n{R1}"),
    );
    case.refuses("s.toml", &["s.toml:6:", "R1.start", "static obstacle"]);
}

#[test]
fn two_starts_closer_than_the_separation_are_refused() {
    let case = Case::new();
    let r2 = "[[robots]]\nname = \"R2\"\nstart = [1.5, 1.0]\ngoal = [3.0, 8.0]\n";
    case.file("s.toml", &format!("{WS}{R1}{r2}"));
    case.refuses(
        "s.toml",
        &["s.toml:8:", "R2.start", "R1", "robot_separation"],
    );
}

#[test]
fn duplicate_names_are_refused() {
    let case = Case::new();
    let again = "[[robots]]\nname = \"R1\"\nstart = [5.0, 1.0]\ngoal = [3.0, 8.0]\n";
    case.file("s.toml", &format!("{WS}{R1}{again}"));
    case.refuses("s.toml", &["s.toml:8:", "R1", "used twice"]);
    let block = "[[moving_obstacles]]\nname = \"R1\"\ncenter = [5.0, 5.0]\nvelocity = [1.0, 0.0]\n";
    case.file("m.toml", &format!("{WS}{R1}{block}"));
    case.refuses(
        "m.toml",
        &["m.toml:8:", "moving_obstacles[0]", "R1", "used twice"],
    );
}

#[test]
fn a_missing_map_file_is_named() {
    let case = Case::new();
    case.file("s.toml", &format!("[workspace]\nmap = \"nope.map\"\n{R1}"));
    case.refuses("s.toml", &["s.toml:2:", "workspace.map", "nope.map"]);
}

#[test]
fn a_truncated_map_is_named_with_its_line() {
    let case = Case::new();
    case.file(
        "cut.map",
        "type octile\nheight 4\nwidth 4\nmap\n....\n....\n",
    );
    case.file("s.toml", &format!("[workspace]\nmap = \"cut.map\"\n{R1}"));
    case.refuses("s.toml", &["cut.map:7:", "truncated"]);
}

#[test]
fn a_scen_with_fewer_agents_than_asked_is_refused() {
    let case = Case::new();
    case.file("open.map", OPEN_MAP)
        .file("open.scen", ONE_AGENT_SCEN);
    case.file(
        "s.toml",
        "[workspace]\nmap = \"open.map\"\n[robots_from_scen]\nfile = \"open.scen\"\ncount = 3\n",
    );
    case.refuses(
        "s.toml",
        &["s.toml:3:", "robots_from_scen.count", "3 agents", "has 1"],
    );
}

#[test]
fn a_moving_obstacle_inside_a_static_one_is_refused() {
    let case = Case::new();
    let block = "[[moving_obstacles]]\nname = \"M1\"\ncenter = [5.5, 5.5]\nvelocity = [1.0, 0.0]\n";
    case.file(
        "s.toml",
        &format!("{WS}[[obstacles]]\nrect = {{ min = [4.0, 4.0], max = [7.0, 7.0] }}\n{block}{R1}"),
    );
    case.refuses(
        "s.toml",
        &["s.toml:6:", "moving_obstacles[0] (M1)", "static obstacle"],
    );
}

#[test]
fn a_block_faster_than_the_workspace_is_refused() {
    let case = Case::new();
    let block =
        "[[moving_obstacles]]\nname = \"M1\"\ncenter = [5.0, 5.0]\nvelocity = [1e308, 0.0]\n";
    case.file("s.toml", &format!("{WS}{R1}{block}"));
    case.refuses(
        "s.toml",
        &["s.toml:8:", "moving_obstacles[0] (M1).velocity", "1e308"],
    );
}

#[test]
fn a_planning_grid_too_large_is_refused() {
    let case = Case::new();
    case.file(
        "s.toml",
        &format!("[workspace]\nwidth = 100000.0\nheight = 100000.0\nresolution = 0.01\n{R1}"),
    );
    case.refuses("s.toml", &["s.toml:4:", "workspace.resolution", "nodes"]);
}

#[test]
fn a_bad_json_scenario_names_its_line() {
    let case = Case::new();
    case.file(
        "s.json",
        "{\n  \"workspace\": { \"width\": 10.0, \"height\": 10.0 },\n  \"robots\": [ 1 ]\n}\n",
    );
    case.refuses("s.json", &["s.json:3:"]);
}

#[test]
fn a_missing_scenario_file_is_named() {
    let case = Case::new();
    case.refuses("absent.toml", &["absent.toml", "cannot read"]);
}

#[test]
fn plan_writes_nothing_for_a_bad_input() {
    let case = Case::new();
    case.file("s.toml", &format!("{WS}{R1}[csa]\nmixture_ratio = 1.5\n"));
    let out = catswarm(case.path(), &["plan", "s.toml", "--out", "out"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(!case.out().exists());
    assert!(
        stderr(&out).contains("csa.mixture_ratio"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn usage_errors_exit_2() {
    let case = Case::new();
    for args in [
        &["launch"][..],
        &["run"],
        &["demo", "--seed", "minus-one"],
        &["verify", "s.toml"],
    ] {
        let out = catswarm(case.path(), args);
        assert_eq!(out.status.code(), Some(2), "catswarm {args:?}");
        assert!(!stderr(&out).is_empty());
    }
    assert_eq!(catswarm(case.path(), &["--help"]).status.code(), Some(0));
}

// ---- bench -------------------------------------------------------------------------------------

/// The MovingAI files the core's tests ship (empty-8-8 and a few 32 x 32 maps, random-1 each).
fn core_data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../catswarm-core/tests/data")
}

const TINY_SUITE: &str = "name = \"tiny\"\nmoves = [8, 4]\nblocks = [0, 2]\n\
    [[maps]]\nname = \"empty-8-8\"\nrobots = [2, 5]\n";

const RESULTS_HEADER: &str = "map,scen,robots,blocks,seed,moves,method,separation,status,reached,violations,deadlocks_resolved,sum_of_costs,makespan,lower_bound,soc_ratio,offline_seconds,online_seconds,peak_rss_mb,first_sum_of_costs,first_seconds,surrounded,crowded,unavoidable,impossible";

fn bench(case: &Case, extra: &[&str]) -> Output {
    let data = core_data();
    let mut args = vec!["bench", "--data", data.to_str().expect("a UTF-8 path")];
    args.extend_from_slice(extra);
    catswarm(case.path(), &args)
}

fn results(dir: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(dir.join("results.csv")).expect("results.csv is written");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(RESULTS_HEADER));
    lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect()
}

fn column(name: &str) -> usize {
    RESULTS_HEADER
        .split(',')
        .position(|c| c == name)
        .expect("a results.csv column")
}

#[test]
fn bench_runs_a_suite_and_writes_results_summary_and_figure() {
    let case = Case::new();
    case.file("tiny.toml", TINY_SUITE);
    let out = bench(&case, &["tiny.toml", "--out", "b", "--jobs", "2"]);
    // Every instance of this suite is solved (checked row by row below): exit 0.
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        stdout(&out).contains("bench tiny: 8 instances"),
        "{}",
        stdout(&out)
    );
    let dir = case.path().join("b");
    let rows = results(&dir);
    assert_eq!(rows.len(), 8);
    let (robots, blocks, moves) = (column("robots"), column("blocks"), column("moves"));
    let order: Vec<(&str, &str, &str)> = rows
        .iter()
        .map(|r| (r[robots].as_str(), r[blocks].as_str(), r[moves].as_str()))
        .collect();
    assert_eq!(
        order,
        [
            ("2", "0", "8"),
            ("2", "0", "4"),
            ("2", "2", "8"),
            ("2", "2", "4"),
            ("5", "0", "8"),
            ("5", "0", "4"),
            ("5", "2", "8"),
            ("5", "2", "4")
        ],
        "suite order"
    );
    for r in &rows {
        assert_eq!(r.len(), RESULTS_HEADER.split(',').count());
        assert_eq!((r[0].as_str(), r[1].as_str()), ("empty-8-8", "random-1"));
        assert_eq!(r[column("status")], "solved", "{r:?}");
        let lb: u64 = r[column("lower_bound")].parse().expect("a lower bound");
        assert!(lb > 0);
        if r[column("status")] == "solved" {
            assert_eq!(r[column("reached")], r[robots]);
            assert_eq!(r[column("violations")], "0");
            let soc: f64 = r[column("sum_of_costs")].parse().unwrap();
            let ratio: f64 = r[column("soc_ratio")].parse().unwrap();
            assert!((ratio - soc / lb as f64).abs() < 1e-4);
            assert!(ratio >= 1.0, "the sum of costs is at least the lower bound");
        }
        let rss: f64 = r[column("peak_rss_mb")].parse().expect("VmHWM is read");
        assert!(rss > 0.0);
    }
    let summary = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(summary.starts_with("# Benchmark: tiny"));
    assert_eq!(
        summary
            .lines()
            .filter(|l| l.starts_with("| empty-8-8 |"))
            .count(),
        8
    );
    let svg = std::fs::read_to_string(dir.join("scaling.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("empty-8-8, 4 moves, sep 0.7, 2 blocks"));
    // Not a terminal: no progress bar, one line per instance on stderr.
    assert_eq!(
        stderr(&out).lines().filter(|l| l.starts_with('[')).count(),
        8
    );
}

#[test]
fn bench_with_flags_runs_the_same_instances_as_a_suite_file() {
    let case = Case::new();
    case.file("tiny.toml", TINY_SUITE);
    bench(&case, &["tiny.toml", "--out", "a", "--jobs", "1"]);
    let out = bench(
        &case,
        &[
            "--map",
            "empty-8-8",
            "--robots",
            "2,5",
            "--blocks",
            "0,2",
            "--moves",
            "8,4",
            "--scen",
            "1",
            "--seeds",
            "1",
            "--out",
            "b",
        ],
    );
    // The same 8 instances, all solved: exit 0.
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let strip = |rows: Vec<Vec<String>>| -> Vec<Vec<String>> {
        rows.into_iter()
            .map(|r| r[..column("offline_seconds")].to_vec())
            .collect()
    };
    assert_eq!(
        strip(results(&case.path().join("a"))),
        strip(results(&case.path().join("b")))
    );
}

#[test]
fn bench_scenarios_run_alone_give_the_bench_rows() {
    let case = Case::new();
    case.file("tiny.toml", TINY_SUITE);
    let out = bench(&case, &["tiny.toml", "--out", "b", "--scenarios", "sc"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let rows = results(&case.path().join("b"));
    let dir = case.path().join("sc");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), rows.len());
    for r in &rows {
        let name = format!(
            "{}_{}_r{}_b{}_m{}_s{}.toml",
            r[0],
            r[1],
            r[column("robots")],
            r[column("blocks")],
            r[column("moves")],
            r[column("seed")]
        );
        let file = dir.join(&name);
        assert!(file.is_file(), "{name} is written");
        let run = catswarm(
            case.path(),
            &["run", file.to_str().unwrap(), "--out", "r", "--no-figures"],
        );
        assert_eq!(run.status.code(), Some(0), "{name}: {}", stderr(&run));
        let report = read_report(&case.path().join("r"));
        let s = &report["summary"];
        assert_eq!(
            s["moving_obstacles"].to_string(),
            r[column("blocks")],
            "{name}"
        );
        assert_eq!(s["reached"].to_string(), r[column("reached")], "{name}");
        assert_eq!(
            s["sum_of_costs"].to_string(),
            r[column("sum_of_costs")],
            "{name}"
        );
    }
}

#[test]
fn bench_twice_writes_the_same_results_apart_from_seconds_and_memory() {
    let case = Case::new();
    case.file("tiny.toml", TINY_SUITE);
    bench(&case, &["tiny.toml", "--out", "one", "--jobs", "2"]);
    bench(&case, &["tiny.toml", "--out", "two", "--jobs", "1"]);
    let measured = [
        column("offline_seconds"),
        column("online_seconds"),
        column("peak_rss_mb"),
        column("first_seconds"),
    ];
    let strip = |rows: Vec<Vec<String>>| -> Vec<Vec<String>> {
        rows.into_iter()
            .map(|r| {
                r.into_iter()
                    .enumerate()
                    .filter(|(k, _)| !measured.contains(k))
                    .map(|(_, v)| v)
                    .collect()
            })
            .collect()
    };
    let one = strip(results(&case.path().join("one")));
    assert_eq!(one.len(), 8);
    assert_eq!(one, strip(results(&case.path().join("two"))));
}

#[test]
fn bench_over_the_time_limit_records_timeouts() {
    let case = Case::new();
    let out = bench(
        &case,
        &[
            "--map",
            "random-32-32-10",
            "--robots",
            "40",
            "--blocks",
            "0,3",
            "--time-limit",
            "0.000001",
            "--out",
            "t",
        ],
    );
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let rows = results(&case.path().join("t"));
    assert_eq!(rows.len(), 2);
    for r in &rows {
        assert_eq!(r[column("status")], "timeout");
        assert_eq!(r[column("makespan")], "");
        assert_eq!(r[column("soc_ratio")], "");
    }
    assert!(stdout(&out).contains("2 timeout"));
}

#[test]
fn bench_finds_the_movingai_folder_through_catswarm_data_without_data() {
    let case = Case::new();
    let args = ["bench", "--map", "empty-8-8", "--robots", "2", "--out", "b"];
    let out = catswarm_with(case.path(), &args, Some(&core_data()));
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(results(&case.path().join("b"))[0][0], "empty-8-8");
    // --data wins over the environment, and a CATSWARM_DATA that is no folder is named.
    let data = core_data();
    let with_data = [
        "bench",
        "--map",
        "empty-8-8",
        "--robots",
        "2",
        "--out",
        "c",
        "--data",
    ];
    let mut args = with_data.to_vec();
    args.push(data.to_str().expect("a UTF-8 path"));
    let out = catswarm_with(case.path(), &args, Some(Path::new("nowhere")));
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let args = ["bench", "--map", "empty-8-8", "--robots", "2", "--out", "d"];
    let out = catswarm_with(case.path(), &args, Some(Path::new("nowhere")));
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("nowhere: CATSWARM_DATA: not a folder"),
        "{}",
        stderr(&out)
    );
    assert!(!case.path().join("d").exists());
}

#[test]
fn bench_refuses_bad_input_with_exit_2() {
    let case = Case::new();
    // No --data and no ../shared/data/mapf beside the current folder.
    let out = catswarm(
        case.path(),
        &["bench", "--map", "empty-8-8", "--robots", "2"],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("pass --data"), "{}", stderr(&out));
    case.file(
        "bad.toml",
        "[[maps]]\nname = \"empty-8-8\"\nrobots = [2]\nmoves = [6]\n",
    );
    case.file(
        "far.toml",
        "[[maps]]\nname = \"empty-8-8\"\nrobots = [2]\nscen = [9]\n",
    );
    case.file(
        "many.toml",
        "[[maps]]\nname = \"empty-8-8\"\nrobots = [5000]\n",
    );
    for (args, needle) in [
        (&["bad.toml"][..], "neither 4 nor 8"),
        (&["far.toml"], "empty-8-8-random-9.scen"),
        (&["many.toml"], "robots_from_scen.count"),
        (&["missing.toml"], "missing.toml"),
        (&["--map", "nowhere", "--robots", "2"], "nowhere.map"),
        (&["--map", "empty-8-8"], "--robots"),
        (
            &["--map", "empty-8-8", "--robots", "2", "--jobs", "0"],
            "--jobs",
        ),
        (
            &["--map", "empty-8-8", "--robots", "2", "--time-limit", "0"],
            "--time-limit",
        ),
        (
            &["--map", "empty-8-8", "--robots", "2", "--blocks", "60"],
            "60 moving blocks",
        ),
    ] {
        let mut full = args.to_vec();
        full.extend_from_slice(&["--out", "out"]);
        let out = bench(&case, &full);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "bench {args:?}: {err}");
        assert!(err.starts_with("catswarm: error: "), "{err}");
        assert!(
            err.contains(needle),
            "bench {args:?}: `{needle}` not in {err}"
        );
        assert!(!case.out().exists(), "bench {args:?} wrote its outputs");
    }
}

#[test]
fn run_with_moves_4_drives_only_axis_aligned_unit_moves() {
    let case = Case::new();
    let data = core_data();
    let map = data.join("random-32-32-10.map");
    let scen = data.join("random-32-32-10-random-1.scen");
    case.file(
        "four.toml",
        &format!(
            "[workspace]\nmap = {:?}\n[robots_from_scen]\nfile = {:?}\ncount = 30\n[sim]\nmoves = 4\n",
            map.display().to_string(),
            scen.display().to_string()
        ),
    );
    let out = case.run("four.toml");
    // 30 robots of random-32-32-10 with MAPF's moves are all brought home: exit 0.
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let found = check_outputs(&case.out(), &rules(1.0, 0.5, &[]));
    assert!(found.is_empty(), "{found:?}");
    let text = std::fs::read_to_string(case.out().join("trajectories.csv")).unwrap();
    let mut last: std::collections::HashMap<String, (f64, f64)> = Default::default();
    let mut moves = 0;
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f[2] != "robot" {
            continue;
        }
        let p: (f64, f64) = (f[3].parse().unwrap(), f[4].parse().unwrap());
        if let Some(q) = last.insert(f[1].to_string(), p) {
            let d = ((p.0 - q.0).abs(), (p.1 - q.1).abs());
            assert!(
                [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)].contains(&d),
                "{} moved {q:?} -> {p:?} at step {}",
                f[1],
                f[0]
            );
            moves += usize::from(d != (0.0, 0.0));
        }
    }
    assert!(moves > 30);
}

// ---- mapf-visualizer's solution files --------------------------------------------------------

/// An open 3 x 3 map, and LaCAM3's `result.txt` for two agents on it: b leaves (1,0) downwards
/// while a moves into it from the left, a valid MAPF plan (no vertex or swap conflict) in which
/// the two pass within sqrt(0.5) = 0.707 of each other halfway through step 1.
const OPEN_3: &str = "type octile\nheight 3\nwidth 3\nmap\n...\n...\n...\n";
const LACAM_RESULT: &str = "agents=2\nmap_file=open-3.map\nsolver=planner\nsolved=1\nsoc=2\n\
    makespan=1\ncomp_time=0\nstarts=(0,0),(1,0),\ngoals=(1,0),(1,1),\nsolution=\n\
    0:(0,0),(1,0),\n1:(1,0),(1,1),\n";

fn corner_scenario(separation: f64) -> String {
    format!(
        "[workspace]\nmap = \"open-3.map\"\n\
         [[robots]]\nname = \"a\"\nstart = [0.0, 0.0]\ngoal = [1.0, 0.0]\n\
         [[robots]]\nname = \"b\"\nstart = [1.0, 0.0]\ngoal = [1.0, 1.0]\n\
         [sim]\nmoves = 4\nrobot_separation = {separation:?}\n"
    )
}

#[test]
fn verify_passes_a_lacam_solution_at_mapf_separation_and_shows_touching_at_one_cell() {
    let case = Case::new();
    case.file("open-3.map", OPEN_3)
        .file("result.txt", LACAM_RESULT)
        .file("sep07.toml", &corner_scenario(0.7))
        .file("sep10.toml", &corner_scenario(1.0));
    let ok = catswarm(case.path(), &["verify", "sep07.toml", "result.txt"]);
    assert_eq!(ok.status.code(), Some(0), "{}{}", stdout(&ok), stderr(&ok));
    assert!(stdout(&ok).contains("2/2"), "{}", stdout(&ok));

    let touch = catswarm(case.path(), &["verify", "sep10.toml", "result.txt"]);
    assert_eq!(touch.status.code(), Some(1), "{}", stderr(&touch));
    let text = stdout(&touch);
    let line = text
        .lines()
        .find(|l| l.contains("robot-robot"))
        .unwrap_or_else(|| panic!("no robot-robot line in:\n{text}"));
    assert!(
        line.contains("step 1") && line.contains('a') && line.contains("0.707"),
        "{line}"
    );
}

#[test]
fn verify_names_the_line_of_a_bad_solution_file() {
    let case = Case::new();
    case.file("open-3.map", OPEN_3)
        .file("s.toml", &corner_scenario(0.7))
        .file("three.txt", "0:(0,0),(1,0),\n1:(1,0),(1,1),(2,2),\n")
        .file("gap.txt", "0:(0,0),(1,0),\n2:(1,0),(1,1),\n")
        .file("agents.txt", "agents=3\nsolution=\n0:(0,0),(1,0),\n");
    for (file, needle) in [
        (
            "three.txt",
            "three.txt:2: 3 positions, the scenario has 2 robots",
        ),
        ("gap.txt", "gap.txt:2: step 2, expected step 1"),
        (
            "agents.txt",
            "agents.txt:1: agents=3, but the scenario has 2 robots",
        ),
    ] {
        let out = catswarm(case.path(), &["verify", "s.toml", file]);
        assert_eq!(out.status.code(), Some(2), "{file}: {}", stderr(&out));
        assert!(stderr(&out).contains(needle), "{file}: {}", stderr(&out));
    }
}

#[test]
fn a_run_on_a_map_writes_a_solution_txt_that_verify_reads_back() {
    let case = Case::new();
    case.file("open.map", OPEN_MAP)
        .file("open.scen", ONE_AGENT_SCEN)
        .file(
            "s.toml",
            "[workspace]\nmap = \"open.map\"\n[robots_from_scen]\nfile = \"open.scen\"\ncount = 1\n[sim]\nmoves = 4\n",
        );
    let out = case.run("s.toml");
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let report = read_report(&case.out());
    let steps = report["summary"]["steps"].as_u64().unwrap() as usize;
    let text = std::fs::read_to_string(case.out().join("solution.txt"))
        .expect("solution.txt is written on a map");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), steps + 1);
    assert_eq!(lines[0], "0:(0,0),");
    assert_eq!(lines[steps], format!("{steps}:(3,3),"));
    let again = catswarm(case.path(), &["verify", "s.toml", "out/solution.txt"]);
    assert_eq!(again.status.code(), Some(0), "{}", stderr(&again));
    // The folder form still reads trajectories.csv.
    let dir = catswarm(case.path(), &["verify", "s.toml", "out"]);
    assert_eq!(dir.status.code(), Some(0), "{}", stderr(&dir));
}

#[test]
fn a_run_off_a_map_writes_no_solution_txt_and_removes_an_earlier_one() {
    let case = Case::new();
    std::fs::create_dir(case.out()).unwrap();
    case.file("out/solution.txt", "0:(0,0),\n");
    let out = catswarm(case.path(), &["demo", "--out", "out", "--no-figures"]);
    assert!(out.status.code().is_some_and(|c| c < 2), "{}", stderr(&out));
    assert!(case.out().join("trajectories.csv").exists());
    assert!(!case.out().join("solution.txt").exists());
}
