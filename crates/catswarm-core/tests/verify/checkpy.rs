//! Agreement with the outside checker, `shared/tools/check.py`, on the planted-fault cases.
//!
//! The shared folder is looked for beside the repository (`../../../shared` from this crate), or
//! wherever `CATSWARM_SHARED` says. Without it (or without `python3`) a test prints why and
//! passes on a developer's machine, but fails when the environment variable `CI` is set: CI must
//! never count a comparison it did not make as agreement.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use catswarm_core::scenario::{Format, Scenario, Source, PAPER_TOML};
use catswarm_core::verify::{verify, Trajectories, Verdict, ViolationKind};

use super::csv::write_csv;
use super::{agreeing_cases, case_polygon_sliver, case_teleport_through, Case, MAP_NAME};

fn checker() -> Option<PathBuf> {
    let shared = shared();
    let path = shared.join("tools/check.py");
    if !path.is_file() {
        return skip(&format!(
            "no check.py at {} (set CATSWARM_SHARED)",
            path.display()
        ));
    }
    if Command::new("python3").arg("--version").output().is_err() {
        return skip("python3 is not available");
    }
    Some(path)
}

/// A comparison that cannot be made: skipped with a note, except under CI, where it fails.
fn skip<T>(why: &str) -> Option<T> {
    assert!(
        std::env::var_os("CI").is_none(),
        "CI is set, and the comparison with check.py cannot run: {why}"
    );
    println!("skipped: {why}");
    None
}

/// The shared folder: `CATSWARM_SHARED`, or `shared/` beside the repository.
fn shared() -> PathBuf {
    std::env::var_os("CATSWARM_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"))
}

/// check.py's verdict on a case: the violation count and the count per kind, from its last line
/// `... violations N [kind=count,...] ...`.
fn run_checker(checker: &Path, c: &Case) -> (usize, BTreeMap<String, usize>) {
    let files: Vec<(String, String)> = c
        .map
        .iter()
        .map(|m| (MAP_NAME.to_string(), m.to_string()))
        .collect();
    run_checker_on(checker, c.name, &c.toml, &files, &c.scenario(), &c.traj)
}

/// check.py on a scenario's text (with the files it names), its loaded form and trajectories.
fn run_checker_on(
    checker: &Path,
    name: &str,
    toml: &str,
    files: &[(String, String)],
    sc: &Scenario,
    traj: &Trajectories,
) -> (usize, BTreeMap<String, usize>) {
    let v = verify(sc, traj);
    let dir = std::env::temp_dir().join(format!("catswarm-verify-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scen = dir.join("scenario.toml");
    std::fs::write(&scen, toml).unwrap();
    for (file, text) in files {
        std::fs::write(dir.join(file), text).unwrap();
    }
    std::fs::write(dir.join("trajectories.csv"), write_csv(sc, traj)).unwrap();
    let reached = v.reached.iter().filter(|r| **r).count();
    let report = format!(
        "{{\"summary\": {{\"collisions\": {}, \"reached\": {reached}}}}}",
        v.violations.len()
    );
    std::fs::write(dir.join("report.json"), report).unwrap();
    let out = Command::new("python3")
        .arg(checker)
        .arg(&scen)
        .arg(&dir)
        .arg("--quiet")
        .output()
        .expect("python3 runs");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let _ = std::fs::remove_dir_all(&dir);
    let last = stdout.lines().last().unwrap_or_default();
    let after = last.split("violations ").nth(1).unwrap_or_else(|| {
        panic!(
            "case {name}: unexpected check.py output: {stdout}{}",
            String::from_utf8_lossy(&out.stderr)
        )
    });
    let (n, rest) = after.split_once(' ').expect("a count, then the kinds");
    let kinds = rest
        .trim_start_matches('[')
        .split(']')
        .next()
        .unwrap_or_default();
    let mut by_kind: BTreeMap<String, usize> = kinds
        .split(',')
        .filter(|k| *k != "none")
        .map(|k| {
            let (kind, count) = k.split_once('=').expect("kind=count");
            (kind.to_string(), count.parse().expect("a count"))
        })
        .collect();
    // The blocks' own faults come on a line of their own: `moving-obstacle: N block-steps ...`.
    if let Some(n) = stdout
        .lines()
        .find_map(|l| l.strip_prefix("moving-obstacle: "))
        .and_then(|l| l.split(' ').next())
    {
        by_kind.insert(
            "moving-obstacle".into(),
            n.parse().expect("a block-step count"),
        );
    }
    let their_reached = last
        .split("reached ")
        .nth(1)
        .and_then(|r| r.split('/').next());
    assert_eq!(
        their_reached,
        Some(reached.to_string().as_str()),
        "case {name}: reached differs: {last}"
    );
    (n.parse().expect("a violation count"), by_kind)
}

/// Our verdict as check.py counts: the robots' violations, and per kind those and the blocks'
/// `moving-obstacle` block-steps. check.py does not know the blocks' rule, so
/// `moving-obstacle-rule` is left out.
fn count_by_kind(v: &Verdict) -> (usize, BTreeMap<String, usize>) {
    let mut by_kind = BTreeMap::new();
    let mut robots = 0;
    for x in &v.violations {
        match x.kind {
            ViolationKind::MovingObstacleRule => continue,
            ViolationKind::MovingObstacle => {}
            _ => robots += 1,
        }
        *by_kind.entry(x.kind.as_str().to_string()).or_insert(0) += 1;
    }
    (robots, by_kind)
}

fn ours(c: &Case) -> (usize, BTreeMap<String, usize>) {
    count_by_kind(&verify(&c.scenario(), &c.traj))
}

#[test]
fn check_py_counts_what_the_verifier_counts() {
    let Some(checker) = checker() else { return };
    for c in agreeing_cases() {
        c.check();
        assert_eq!(run_checker(&checker, &c), ours(&c), "case {}", c.name);
    }
}

/// Known disagreement 1: check.py samples 33 points along a move, and a move that skims a
/// polygon's corner between two samples passes its test. The verifier's test is exact.
#[test]
fn check_py_misses_a_polygon_skimmed_between_samples() {
    let Some(checker) = checker() else { return };
    let c = case_polygon_sliver();
    assert_eq!(ours(&c).0, 1);
    assert_eq!(run_checker(&checker, &c).0, 0);
}

/// Known disagreement 2: check.py's robot-robot hash assumes legal moves, so a robot that jumps
/// through another in one step is only a speed violation there.
#[test]
fn check_py_misses_a_robot_jumping_through_another() {
    let Some(checker) = checker() else { return };
    let c = case_teleport_through();
    let (_, kinds) = run_checker(&checker, &c);
    assert_eq!(kinds.get("speed"), Some(&1));
    assert_eq!(kinds.get("robot-robot"), None);
    assert_eq!(ours(&c).1.get("robot-robot"), Some(&1));
}

/// A planner that ignores everything: each robot heads straight for its goal, one unit a step,
/// while each block keeps its velocity. Plenty of every kind of violation, on real geometry.
fn straight_to_goal(sc: &Scenario, steps: usize) -> Trajectories {
    let robots = sc
        .robots
        .iter()
        .map(|r| {
            let mut t = vec![r.start];
            for _ in 0..steps {
                let p = *t.last().unwrap();
                let d = r.goal - p;
                t.push(if d.length() <= 1.0 {
                    r.goal
                } else {
                    p + d / d.length()
                });
            }
            t
        })
        .collect();
    let blocks = sc
        .moving
        .iter()
        .map(|m| {
            (0..=steps)
                .map(|k| m.center + m.velocity * k as f64)
                .collect()
        })
        .collect();
    Trajectories { robots, blocks }
}

/// The paper's scenario (or its text changed by `edit`) driven straight to the goals: our
/// verdict and check.py's, counted alike.
fn paper_straight(
    checker: &Path,
    name: &str,
    edit: &dyn Fn(&str) -> String,
) -> [(usize, BTreeMap<String, usize>); 2] {
    let toml = edit(PAPER_TOML);
    let src = Source {
        path: "paper.toml",
        stem: "paper",
        text: &toml,
        format: Format::Toml,
    };
    let sc = Scenario::load(src, &mut |f| Err(format!("no file {f}"))).expect("valid");
    let traj = straight_to_goal(&sc, 40);
    let ours = count_by_kind(&verify(&sc, &traj));
    assert!(
        ours.1.len() >= 2,
        "the straight run should break several rules: {ours:?}"
    );
    let theirs = run_checker_on(checker, name, &toml, &[], &sc, &traj);
    println!("{name}, straight to goal: {ours:?}");
    [ours, theirs]
}

#[test]
fn check_py_agrees_on_the_paper_scenario_driven_straight() {
    let Some(checker) = checker() else { return };
    let [ours, theirs] = paper_straight(&checker, "paper-straight", &|t| t.to_string());
    // Known disagreement 3: check.py does not check blocks against a circular boundary, and the
    // paper's blocks, kept at their velocity, leave the circle. On a rect below they agree.
    let robots_only = |mut c: (usize, BTreeMap<String, usize>)| {
        c.1.remove("moving-obstacle");
        c
    };
    assert!(ours.1["moving-obstacle"] > theirs.1["moving-obstacle"]);
    assert_eq!(robots_only(theirs), robots_only(ours));
}

#[test]
fn check_py_counts_the_blocks_faults_as_the_verifier_does() {
    let Some(checker) = checker() else { return };
    let rect = |t: &str| t.replace("boundary = \"circle\"", "boundary = \"rect\"");
    let [ours, theirs] = paper_straight(&checker, "paper-rect-straight", &rect);
    assert!(ours.1["moving-obstacle"] > 0, "{ours:?}");
    assert_eq!(theirs, ours);
}

#[test]
fn check_py_agrees_on_a_movingai_map_driven_straight() {
    let Some(checker) = checker() else { return };
    let data = shared().join("data/mapf");
    let (map, scen) = ("random-32-32-10.map", "random-32-32-10-random-1.scen");
    let (Ok(map_text), Ok(scen_text)) = (
        std::fs::read_to_string(data.join(map)),
        std::fs::read_to_string(data.join(scen)),
    ) else {
        let _: Option<()> = skip(&format!("no {map} / {scen} in {}", data.display()));
        return;
    };
    let toml = format!(
        "name = \"random-straight\"\n[workspace]\nmap = \"{map}\"\n\
         [robots_from_scen]\nfile = \"{scen}\"\ncount = 100\n"
    );
    let src = Source {
        path: "random.toml",
        stem: "random",
        text: &toml,
        format: Format::Toml,
    };
    let sc = Scenario::load(src, &mut |f| match f {
        f if f == map => Ok((f.to_string(), map_text.clone())),
        f if f == scen => Ok((f.to_string(), scen_text.clone())),
        _ => Err(format!("no file {f}")),
    })
    .expect("the benchmark scenario loads");
    let traj = straight_to_goal(&sc, 50);
    let ours = count_by_kind(&verify(&sc, &traj));
    assert!(
        ours.1.contains_key("robot-static-obstacle") && ours.1.contains_key("robot-robot"),
        "{ours:?}"
    );
    let files = [
        (map.to_string(), map_text.clone()),
        (scen.to_string(), scen_text.clone()),
    ];
    let theirs = run_checker_on(&checker, "map-straight", &toml, &files, &sc, &traj);
    println!("{map}, straight to goal: {ours:?}");
    assert_eq!(theirs, ours);
    // The same run snapped to whole cells, as a grid planner moves: agreement there too.
    let snapped = Trajectories {
        robots: traj
            .robots
            .iter()
            .map(|t| t.iter().map(|p| p.round()).collect())
            .collect(),
        blocks: vec![],
    };
    let ours = count_by_kind(&verify(&sc, &snapped));
    let theirs = run_checker_on(&checker, "map-snapped", &toml, &files, &sc, &snapped);
    println!("{map}, snapped to cells: {ours:?}");
    assert_eq!(theirs, ours);
}
