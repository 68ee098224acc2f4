//! Agreement with the outside checker, `shared/tools/check.py`, on the planted-fault cases.
//!
//! The shared folder is looked for beside the repository (`../../../shared` from this crate), or
//! wherever `CATSWARM_SHARED` says; without it (or without `python3`) the test prints why and
//! passes.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::Command;

use catswarm_core::verify::verify;

use super::csv::write_csv;
use super::{agreeing_cases, case_polygon_sliver, case_teleport_through, Case, MAP_NAME};

fn checker() -> Option<PathBuf> {
    let shared = std::env::var_os("CATSWARM_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    let path = shared.join("tools/check.py");
    if !path.is_file() {
        println!(
            "skipped: no check.py at {} (set CATSWARM_SHARED)",
            path.display()
        );
        return None;
    }
    if Command::new("python3").arg("--version").output().is_err() {
        println!("skipped: python3 is not available");
        return None;
    }
    Some(path)
}

/// check.py's verdict on a case: the violation count and the count per kind, from its last line
/// `... violations N [kind=count,...] ...`.
fn run_checker(checker: &PathBuf, c: &Case) -> (usize, BTreeMap<String, usize>) {
    let sc = c.scenario();
    let v = verify(&sc, &c.traj);
    let dir =
        std::env::temp_dir().join(format!("catswarm-verify-{}-{}", std::process::id(), c.name));
    std::fs::create_dir_all(&dir).unwrap();
    let scen = dir.join("scenario.toml");
    std::fs::write(&scen, &c.toml).unwrap();
    if let Some(map) = c.map {
        std::fs::write(dir.join(MAP_NAME), map).unwrap();
    }
    std::fs::write(dir.join("trajectories.csv"), write_csv(&sc, &c.traj)).unwrap();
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
            "case {}: unexpected check.py output: {stdout}{}",
            c.name,
            String::from_utf8_lossy(&out.stderr)
        )
    });
    let (n, rest) = after.split_once(' ').expect("a count, then the kinds");
    let kinds = rest
        .trim_start_matches('[')
        .split(']')
        .next()
        .unwrap_or_default();
    let by_kind = kinds
        .split(',')
        .filter(|k| *k != "none")
        .map(|k| {
            let (name, count) = k.split_once('=').expect("kind=count");
            (name.to_string(), count.parse().expect("a count"))
        })
        .collect();
    let their_reached = last
        .split("reached ")
        .nth(1)
        .and_then(|r| r.split('/').next());
    assert_eq!(
        their_reached,
        Some(reached.to_string().as_str()),
        "case {}: reached differs: {last}",
        c.name
    );
    (n.parse().expect("a violation count"), by_kind)
}

fn ours(c: &Case) -> (usize, BTreeMap<String, usize>) {
    let v = verify(&c.scenario(), &c.traj);
    let mut by_kind = BTreeMap::new();
    for x in &v.violations {
        *by_kind.entry(x.kind.as_str().to_string()).or_insert(0) += 1;
    }
    (v.violations.len(), by_kind)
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
