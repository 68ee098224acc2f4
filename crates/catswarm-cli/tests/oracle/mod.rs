//! The test's own reading of a run's outputs: `trajectories.csv` parsed here, and every number
//! `report.json` states about the run recomputed from it by the contract's definitions, with
//! geometry written here (not the project's), so a report cannot vouch for itself.

use std::collections::BTreeMap;
use std::path::Path;

use serde_json::Value;

type Xy = (f64, f64);

/// One agent's rows, by step.
#[derive(Debug, Clone)]
pub struct Track {
    pub name: String,
    pub pos: Vec<Xy>,
    pub modes: Vec<String>,
}

/// `trajectories.csv` as read here.
#[derive(Debug, Clone)]
pub struct Csv {
    pub steps: usize,
    pub robots: Vec<Track>,
    pub blocks: Vec<Track>,
}

/// Reads `dir/trajectories.csv`: every row in step order, agents in their first step's order.
pub fn read_csv(dir: &Path) -> Csv {
    let text = std::fs::read_to_string(dir.join("trajectories.csv")).expect("trajectories.csv");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("step,agent,kind,x,y,mode"));
    let (mut robots, mut blocks): (Vec<Track>, Vec<Track>) = (vec![], vec![]);
    let mut steps = 0;
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), 6, "row {line}");
        let step: usize = f[0].parse().expect("a step");
        let p = (f[3].parse().expect("an x"), f[4].parse().expect("a y"));
        let list = if f[2] == "robot" {
            &mut robots
        } else {
            &mut blocks
        };
        let k = match list.iter().position(|t| t.name == f[1]) {
            Some(k) => k,
            None => {
                assert_eq!(step, 0, "{} first appears at step {step}", f[1]);
                list.push(Track {
                    name: f[1].to_string(),
                    pos: vec![],
                    modes: vec![],
                });
                list.len() - 1
            }
        };
        assert_eq!(list[k].pos.len(), step, "{} rows out of step order", f[1]);
        list[k].pos.push(p);
        list[k].modes.push(f[5].to_string());
        steps = steps.max(step);
    }
    for t in robots.iter().chain(&blocks) {
        assert_eq!(t.pos.len(), steps + 1, "{} has a row at every step", t.name);
    }
    Csv {
        steps,
        robots,
        blocks,
    }
}

/// The scenario's distances, as the test knows them.
pub struct Rules {
    pub separation: f64,
    pub clearance: f64,
    pub resolution: f64,
    /// Each block's size (width, height), by name.
    pub sizes: BTreeMap<String, Xy>,
}

fn sub(a: Xy, b: Xy) -> Xy {
    (a.0 - b.0, a.1 - b.1)
}

fn len(a: Xy) -> f64 {
    (a.0 * a.0 + a.1 * a.1).sqrt()
}

/// Closest approach of two points moving linearly over one step.
fn approach(p0: Xy, p1: Xy, q0: Xy, q1: Xy) -> f64 {
    let r = sub(p0, q0);
    let d = sub(sub(p1, p0), sub(q1, q0));
    let dd = d.0 * d.0 + d.1 * d.1;
    let s = if dd == 0.0 {
        0.0
    } else {
        (-(r.0 * d.0 + r.1 * d.1) / dd).clamp(0.0, 1.0)
    };
    len((r.0 + s * d.0, r.1 + s * d.1))
}

/// Distance from segment `a`–`b` to the box `[-h, h]`, by ternary search on the convex distance
/// along the segment (exact to 1e-12 over 200 rounds), 0 when they meet.
fn segment_box(a: Xy, b: Xy, h: Xy) -> f64 {
    let at = |s: f64| {
        let p = (a.0 + s * (b.0 - a.0), a.1 + s * (b.1 - a.1));
        len(((p.0.abs() - h.0).max(0.0), (p.1.abs() - h.1).max(0.0)))
    };
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..200 {
        let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
        if at(m1) <= at(m2) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    at(lo).min(at(0.0)).min(at(1.0))
}

/// A violation: kind, step, agents, distance.
pub type Found = (String, usize, Vec<String>, f64);

/// The `robot-robot`, `robot-moving-obstacle` and `speed` violations of the run, by the
/// contract's rules with check.py's slack (1e-7 on distances, 1e-6 on speed).
pub fn violations(csv: &Csv, rules: &Rules) -> Vec<Found> {
    let mut out = Vec::new();
    let ends = |t: &Track, s: usize| (t.pos[s.saturating_sub(1)], t.pos[s]);
    for s in 0..=csv.steps {
        for (i, a) in csv.robots.iter().enumerate() {
            let (a0, a1) = ends(a, s);
            for b in &csv.robots[i + 1..] {
                let (b0, b1) = ends(b, s);
                let d = approach(a0, a1, b0, b1);
                if d < rules.separation - 1e-7 {
                    let mut pair = vec![a.name.clone(), b.name.clone()];
                    pair.sort();
                    out.push(("robot-robot".to_string(), s, pair, d));
                }
            }
            for m in &csv.blocks {
                let (c0, c1) = ends(m, s);
                let size = rules.sizes[&m.name];
                let d = segment_box(sub(a0, c0), sub(a1, c1), (size.0 / 2.0, size.1 / 2.0));
                if d < rules.clearance - 1e-7 {
                    let who = vec![a.name.clone(), m.name.clone()];
                    out.push(("robot-moving-obstacle".to_string(), s, who, d));
                }
            }
            let moved = len(sub(a1, a0));
            if moved > std::f64::consts::SQRT_2 * rules.resolution + 1e-6 {
                out.push(("speed".to_string(), s, vec![a.name.clone()], moved));
            }
        }
    }
    out.sort_by(|x, y| (x.1, &x.0, &x.2).cmp(&(y.1, &y.0, &y.2)));
    out
}

/// The first step from which `t` stays within 1e-6 of `goal` to the end, if it ends there.
pub fn arrival(t: &Track, goal: Xy) -> Option<usize> {
    let on = |p: Xy| len(sub(p, goal)) <= 1e-6;
    if !on(*t.pos.last()?) {
        return None;
    }
    Some(t.pos.iter().rposition(|&p| !on(p)).map_or(0, |k| k + 1))
}

fn xy(v: &Value) -> Xy {
    (v[0].as_f64().expect("x"), v[1].as_f64().expect("y"))
}

/// Asserts that every number the report states about the run is what the trajectories say:
/// steps, reached, arrival steps, makespan, sum of costs, driven points and length, the mode
/// counts, seek decisions, and the violations (kind, step, agents, distance) with their count.
/// Also the offline fields' own consistency: `apf_points`, `stuck_at`, `local_minima`.
/// Returns the violations found here.
pub fn check_report(report: &Value, csv: &Csv, rules: &Rules) -> Vec<Found> {
    let s = &report["summary"];
    let robots = report["robots"].as_array().expect("robots[]");
    assert_eq!(s["steps"].as_u64(), Some(csv.steps as u64), "summary.steps");
    assert_eq!(robots.len(), csv.robots.len(), "one robot line per robot");
    assert_eq!(s["robots"].as_u64(), Some(robots.len() as u64));
    let mut arrivals = Vec::new();
    let mut seek_rows = 0;
    for (r, t) in robots.iter().zip(&csv.robots) {
        let name = r["name"].as_str().expect("a name");
        assert_eq!(name, t.name, "robots in scenario order");
        let a = arrival(t, xy(&r["goal"]));
        assert_eq!(r["reached"].as_bool(), Some(a.is_some()), "{name}.reached");
        assert_eq!(
            r["arrival_step"].as_u64(),
            a.map(|k| k as u64),
            "{name}.arrival_step"
        );
        arrivals.push(a);
        let moves = t.pos.windows(2).filter(|w| len(sub(w[1], w[0])) > 1e-12);
        assert_eq!(
            r["online_points"].as_u64(),
            Some(1 + moves.count() as u64),
            "{name}.online_points"
        );
        let driven: f64 = t.pos.windows(2).map(|w| len(sub(w[1], w[0]))).sum();
        let l = r["online_length"].as_f64().expect("online_length");
        assert!(
            (l - driven).abs() <= 1e-9 * (1.0 + driven),
            "{name}.online_length {l}"
        );
        for (field, mode) in [
            ("seek_steps", "seek"),
            ("track_steps", "track"),
            ("wait_steps", "wait"),
        ] {
            let rows = t.modes.iter().filter(|m| *m == mode).count();
            assert_eq!(r[field].as_u64(), Some(rows as u64), "{name}.{field}");
        }
        seek_rows += t.modes.iter().filter(|m| *m == "seek").count();
        assert_eq!(t.modes[0], "start", "{name}'s step 0");
        check_offline(r);
    }
    let reached = arrivals.iter().filter(|a| a.is_some()).count();
    assert_eq!(
        s["reached"].as_u64(),
        Some(reached as u64),
        "summary.reached"
    );
    let makespan = arrivals
        .iter()
        .try_fold(0, |m, a| a.map(|a| m.max(a as u64)));
    assert_eq!(s["makespan"].as_u64(), makespan, "summary.makespan");
    let soc: usize = arrivals.iter().flatten().sum();
    assert_eq!(s["sum_of_costs"].as_u64(), Some(soc as u64), "sum_of_costs");
    assert_eq!(
        s["seek_decisions"].as_u64(),
        Some(seek_rows as u64),
        "summary.seek_decisions: one per seek row"
    );
    let locals = robots.iter().filter(|r| r["local_minimum"] == true).count();
    assert_eq!(s["local_minima"].as_u64(), Some(locals as u64));

    let ours = violations(csv, rules);
    let theirs = report["violations"].as_array().expect("violations[]");
    assert_eq!(
        s["collisions"].as_u64(),
        Some(theirs.len() as u64),
        "collisions counts violations[]"
    );
    // Both sorted by step, kind, agents (the report orders kinds its own way within a step).
    let mut listed: Vec<Found> = theirs
        .iter()
        .map(|v| {
            let agents = v["agents"].as_array().expect("agents");
            (
                v["kind"].as_str().expect("kind").to_string(),
                v["step"].as_u64().expect("step") as usize,
                agents
                    .iter()
                    .map(|a| a.as_str().unwrap().to_string())
                    .collect(),
                v["distance"].as_f64().expect("a distance"),
            )
        })
        .collect();
    listed.sort_by(|x, y| (x.1, &x.0, &x.2).cmp(&(y.1, &y.0, &y.2)));
    let key = |f: &Found| (f.0.clone(), f.1, f.2.clone());
    assert_eq!(
        listed.iter().map(key).collect::<Vec<_>>(),
        ours.iter().map(key).collect::<Vec<_>>(),
        "violations[]: kind, step, agents"
    );
    for (v, f) in listed.iter().zip(&ours) {
        assert!((v.3 - f.3).abs() < 1e-9, "{f:?}: the report says {}", v.3);
    }
    ours
}

/// A robot's offline fields agree with each other: the path has `offline_points` points from
/// its start to its goal, its first `apf_points` from the APF descent, and `stuck_at` is where
/// that descent stopped (its last point), exactly when `local_minimum` says it stalled.
fn check_offline(r: &Value) {
    let name = &r["name"];
    let path = r["offline_path"].as_array().expect("offline_path");
    let n = r["offline_points"].as_u64().expect("offline_points") as usize;
    let apf = r["apf_points"].as_u64().expect("apf_points") as usize;
    assert_eq!(path.len(), n, "{name}: offline_points");
    assert_eq!(
        path.first(),
        Some(&r["start"]),
        "{name}: the path starts at the start"
    );
    let last = xy(path.last().expect("a point"));
    assert!(
        len(sub(last, xy(&r["goal"]))) < 1e-6,
        "{name}: the path ends at the goal"
    );
    assert!((1..=n).contains(&apf), "{name}: apf_points {apf} of {n}");
    if r["local_minimum"] == true {
        assert_eq!(
            r["stuck_at"],
            path[apf - 1],
            "{name}: stuck_at is the last APF point"
        );
    } else {
        assert!(
            r["stuck_at"].is_null(),
            "{name}: stuck_at without a local minimum"
        );
        // Without a local minimum the whole path is APF's, or (the 4-move rule, planned by A*
        // alone) only the start is.
        assert!(apf == n || apf == 1, "{name}: apf_points {apf} of {n}");
    }
}
