//! What the commands print: the paper's Table 1 and the verifier's findings.

use std::fmt::Write;
use std::path::PathBuf;

use catswarm_core::report::{PlanReport, RunReport, Timings, Xy};
use catswarm_core::verify::Verdict;

/// At most this many violations (and robots off their goals) are listed on stdout; report.json
/// has them all.
const SHOWN_VIOLATIONS: usize = 10;

/// Columns padded to their widest cell; the first `left` columns left-aligned, the rest right.
fn grid(rows: &[Vec<String>], left: usize) -> String {
    let cols = rows.iter().map(Vec::len).max().unwrap_or(0);
    let width: Vec<usize> = (0..cols)
        .map(|c| {
            rows.iter()
                .filter_map(|r| r.get(c))
                .map(|s| s.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut s = String::new();
    for r in rows {
        let mut line = String::new();
        for (c, cell) in r.iter().enumerate() {
            if c > 0 {
                line.push_str("  ");
            }
            // Padded by hand: `format!`'s width panics above 65,535 (a long robot name).
            let pad = " ".repeat(width[c] - cell.chars().count());
            if c < left {
                line.push_str(cell);
                line.push_str(&pad);
            } else {
                line.push_str(&pad);
                line.push_str(cell);
            }
        }
        s.push_str(line.trim_end());
        s.push('\n');
    }
    s
}

/// A point as the paper's Table 1 writes it: `[4,12.5]`.
fn point(p: Xy) -> String {
    format!("[{},{}]", p[0], p[1])
}

fn yes(b: bool) -> String {
    if b { "yes" } else { "no" }.to_string()
}

fn files_line(files: &[PathBuf]) -> String {
    let names: Vec<String> = files.iter().map(|p| p.display().to_string()).collect();
    format!("wrote {}\n", names.join(", "))
}

fn violation_line(kind: &str, step: usize, agents: &[String], distance: Option<f64>) -> String {
    let mut s = format!("step {step} {kind} {}", agents.join(","));
    if let Some(d) = distance {
        let _ = write!(s, " distance {d:.3}");
    }
    s.push('\n');
    s
}

/// Why the run stopped, in words.
fn end_line(end: &str, steps: usize) -> String {
    match end {
        "arrived" => format!("every robot on its goal at step {steps}"),
        "settled" => format!(
            "at step {steps}, nothing could change any more (no block moving, every robot's \
             position repeating for {} steps)",
            catswarm_core::online::SETTLE_STEPS
        ),
        "max-steps" => format!("max_steps ran out at step {steps}"),
        "time-limit" => format!("the time limit stopped it at step {steps}"),
        "interrupted" => format!("interrupted (Ctrl-C) at the end of step {steps}"),
        "memory-limit" => format!(
            "at step {steps}, as many steps as memory allows ({} agent-steps)",
            catswarm_core::limits::MAX_AGENT_STEPS
        ),
        other => format!("{other} at step {steps}"),
    }
}

fn verifier_line(violations: usize, reached: usize, robots: usize) -> String {
    let v = if violations == 1 {
        "violation"
    } else {
        "violations"
    };
    format!("verifier: {violations} {v}, {reached}/{robots} robots reached their goals\n")
}

/// `catswarm run` / `demo`: Table 1 with the online columns, the timings, the verifier's line.
pub fn run(rep: &RunReport, t: &Timings, files: &[PathBuf]) -> String {
    let mut rows = vec![[
        "robot", "start", "goal", "before", "after", "seek", "track", "wait", "reached", "arrival",
    ]
    .map(String::from)
    .to_vec()];
    for r in &rep.robots {
        rows.push(vec![
            r.name.clone(),
            point(r.start),
            point(r.goal),
            r.offline_points.to_string(),
            r.online_points.to_string(),
            r.seek_steps.to_string(),
            r.track_steps.to_string(),
            r.wait_steps.to_string(),
            yes(r.reached),
            r.arrival_step.map_or("-".into(), |a| a.to_string()),
        ]);
    }
    let s = &rep.summary;
    let mut out = format!(
        "scenario {} (seed {}): {} robots, {} moving obstacles\n",
        rep.scenario, rep.seed, s.robots, s.moving_obstacles
    );
    out.push_str("path length in points (grid) before and after path following; seek/track/wait: steps in each mode\n");
    out.push_str(&grid(&rows, 3));
    let _ = writeln!(
        out,
        "Total elapsed time (offline phase) = {:.4} s",
        t.offline
    );
    let _ = writeln!(out, "Total elapsed time (online phase) = {:.4} s", t.online);
    let _ = writeln!(out, "Elapsed time of the seek-mode work = {:.4} s", t.seek);
    let _ = writeln!(
        out,
        "seek-mode decisions: {}, deadlocks resolved: {}",
        s.seek_decisions, s.deadlocks_resolved
    );
    let makespan = s.makespan.map_or("-".into(), |m| m.to_string());
    let _ = writeln!(
        out,
        "steps: {}, makespan: {makespan}, sum of costs: {}",
        s.steps, s.sum_of_costs
    );
    let _ = writeln!(out, "the run ended: {}", end_line(s.end, s.steps));
    let held: Vec<_> = rep.robots.iter().filter(|r| r.why.is_some()).collect();
    for r in held.iter().take(SHOWN_VIOLATIONS) {
        let _ = writeln!(out, "{}: {}", r.name, r.why.as_deref().unwrap_or_default());
    }
    if held.len() > SHOWN_VIOLATIONS {
        let _ = writeln!(
            out,
            "... and {} more robots off their goals (report.json says why for each)",
            held.len() - SHOWN_VIOLATIONS
        );
    }
    for v in rep.violations.iter().take(SHOWN_VIOLATIONS) {
        out.push_str(&violation_line(v.kind, v.step, &v.agents, v.distance));
    }
    if rep.violations.len() > SHOWN_VIOLATIONS {
        let _ = writeln!(
            out,
            "... and {} more (report.json lists them all)",
            rep.violations.len() - SHOWN_VIOLATIONS
        );
    }
    out.push_str(&verifier_line(s.collisions, s.reached, s.robots));
    out.push_str(&files_line(files));
    out
}

/// `catswarm plan`: Table 1's offline columns and the offline phase's elapsed time.
pub fn plan(rep: &PlanReport, seconds: f64, files: &[PathBuf]) -> String {
    let mut rows = vec![["robot", "start", "goal", "points", "length", "A*"]
        .map(String::from)
        .to_vec()];
    for r in &rep.robots {
        rows.push(vec![
            r.name.clone(),
            point(r.start),
            point(r.goal),
            r.offline_points.to_string(),
            format!("{:.2}", r.offline_length),
            yes(r.local_minimum),
        ]);
    }
    let mut out = format!(
        "scenario {}: offline phase, {} robots\n",
        rep.scenario, rep.summary.robots
    );
    out.push_str("points: path length in points (grid); A*: the APF stalled in a local minimum and A* with a B-spline completed the path\n");
    out.push_str(&grid(&rows, 3));
    let _ = writeln!(out, "Total elapsed time (offline phase) = {seconds:.4} s");
    out.push_str(&files_line(files));
    out
}

/// `catswarm verify`: each violation on its line, then the summary line.
pub fn verdict(v: &Verdict) -> String {
    let mut out = String::new();
    for x in &v.violations {
        out.push_str(&violation_line(
            x.kind.as_str(),
            x.step,
            &x.agents,
            x.distance,
        ));
    }
    let reached = v.reached.iter().filter(|&&r| r).count();
    out.push_str(&verifier_line(v.violations.len(), reached, v.reached.len()));
    out
}
