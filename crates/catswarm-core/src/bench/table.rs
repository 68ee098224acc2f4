//! `results.csv` and `summary.md` as strings.

use std::fmt::Write;

use super::Row;

/// The header of `results.csv`.
pub const RESULTS_HEADER: &str = "map,scen,robots,blocks,seed,moves,method,separation,status,reached,violations,deadlocks_resolved,sum_of_costs,makespan,lower_bound,soc_ratio,offline_seconds,online_seconds,peak_rss_mb,first_sum_of_costs,first_seconds,surrounded,crowded,unavoidable,impossible";

/// A CSV field, quoted when it holds a comma, a quote or a line break.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn opt<T: std::fmt::Display>(v: Option<T>) -> String {
    v.map_or_else(String::new, |v| v.to_string())
}

/// `results.csv`: the header, then one row per instance in the order given. Empty cells:
/// `makespan` when some robot did not arrive, `soc_ratio` likewise, `lower_bound` when a goal is
/// unreachable, `peak_rss_mb` when it was not measured, `first_sum_of_costs` and `first_seconds`
/// (the grid planner's first solution, before its refinement) without a static joint plan;
/// `surrounded` and `crowded` count the robot–block hits the grid planner named, by reason, and
/// `unavoidable` those of them no plan could have avoided; `impossible` is `true` when no plan
/// on the grid's moves could have solved the instance within its `max_steps` (some goal covered
/// by a block at every step), else `false`.
pub fn results_csv(rows: &[Row]) -> String {
    let mut s = String::with_capacity(64 * (rows.len() + 1));
    s.push_str(RESULTS_HEADER);
    s.push('\n');
    for r in rows {
        let i = &r.instance;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{:.6},{:.6},{},{},{},{},{},{},{}",
            field(&i.map),
            field(&i.scen_label()),
            i.robots,
            i.blocks,
            i.seed,
            i.moves,
            i.method.as_str(),
            i.separation,
            r.status.as_str(),
            r.reached,
            r.violations,
            r.deadlocks_resolved,
            r.sum_of_costs,
            opt(r.makespan),
            opt(r.lower_bound),
            opt(r.soc_ratio().map(|x| format!("{x:.4}"))),
            r.offline_seconds,
            r.online_seconds,
            opt(r.peak_rss_mb.map(|x| format!("{x:.1}"))),
            opt(r.first_sum_of_costs),
            opt(r.first_seconds.map(|x| format!("{x:.6}"))),
            r.surrounded,
            r.crowded,
            r.unavoidable,
            r.impossible,
        );
    }
    s
}

/// The median of `v` (the mean of the middle two for an even count); `None` when empty.
pub fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    })
}

/// A summary line's key: map, moves, method, separation, blocks, robots.
pub type Key = (
    String,
    u8,
    crate::scenario::Method,
    super::Separation,
    usize,
    usize,
);

/// Rows grouped by (map, moves, blocks, robots): maps and move rules in the order they first
/// appear, then blocks and robots ascending.
pub fn groups(rows: &[Row]) -> Vec<(Key, Vec<&Row>)> {
    let mut maps: Vec<&str> = Vec::new();
    let mut moves: Vec<u8> = Vec::new();
    for r in rows {
        if !maps.contains(&r.instance.map.as_str()) {
            maps.push(&r.instance.map);
        }
        if !moves.contains(&r.instance.moves) {
            moves.push(r.instance.moves);
        }
    }
    let rank = |m: &str, mv: u8| {
        (
            maps.iter().position(|x| *x == m).unwrap_or(0),
            moves.iter().position(|x| *x == mv).unwrap_or(0),
        )
    };
    let mut out: Vec<(Key, Vec<&Row>)> = Vec::new();
    for r in rows {
        let i = &r.instance;
        let key = (
            i.map.clone(),
            i.moves,
            i.method,
            i.separation,
            i.blocks,
            i.robots,
        );
        match out.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => v.push(r),
            None => out.push((key, vec![r])),
        }
    }
    out.sort_by_key(|(k, _)| (rank(&k.0, k.1), k.2, k.3, k.4, k.5));
    out
}

/// How the suite was run, for the summary's preamble.
#[derive(Debug, Clone, Copy)]
pub struct RunInfo<'a> {
    pub suite: &'a str,
    pub time_limit: f64,
    pub jobs: usize,
    /// `Some(total)`: Ctrl-C stopped the suite; `rows` are the instances finished of `total`.
    pub interrupted_of: Option<usize>,
}

fn cell(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "–".into(), |x| format!("{x:.digits$}"))
}

/// `summary.md`: per map, move rule, blocks and robot count, the success rate and the medians.
pub fn summary_md(rows: &[Row], info: RunInfo<'_>) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Benchmark: {}\n", info.suite);
    let solved = rows
        .iter()
        .filter(|r| r.status == super::Status::Solved)
        .count();
    let _ = writeln!(
        s,
        "{} instances, {solved} solved{}; time limit {} s per instance; {} instance(s) at a time.\n",
        rows.len(),
        match rows.iter().filter(|r| r.impossible).count() {
            0 => String::new(),
            n => format!(", {n} proven impossible"),
        },
        info.time_limit,
        info.jobs
    );
    if let Some(total) = info.interrupted_of {
        let _ = writeln!(
            s,
            "**Interrupted** (Ctrl-C): {} of the suite's {total} instances finished; the rest did not run.\n",
            rows.len()
        );
    }
    s.push_str(
        "- *solved*: every robot on its goal and no violation found by the verifier; *success* is \
         solved / instances.\n\
         - *impossible*: unsolved instances that no plan on the grid could have solved within \
         `max_steps` (at every step some goal was under a block: no stay on it, nor a move onto \
         it, clear); *success* counts them as unsolved.\n\
         - *reached*: the median share of robots on their goals at the end.\n\
         - *SoC / LB*: sum of costs over the lower bound (each robot's own shortest path in steps \
         under the same move rule), median over the instances where every robot arrived; \
         *makespan* likewise.\n\
         - *seconds*: wall-clock of the offline and online phases, median over all instances \
         (a timeout counts what it ran); instances run side by side share the machine.\n\
         - *peak MiB*: the process's peak resident memory (VmHWM) when the instance ended: a \
         peak so far over every instance before and beside it, not the instance's own.\n\n",
    );
    s.push_str("| map | moves | method | sep | blocks | robots | instances | solved | success | impossible | timeouts | reached | SoC / LB | makespan | offline s | online s | peak MiB |\n");
    s.push_str("| --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
    for ((map, moves, method, sep, blocks, robots), g) in groups(rows) {
        let n = g.len();
        let ok = g
            .iter()
            .filter(|r| r.status == super::Status::Solved)
            .count();
        let impossible = g.iter().filter(|r| r.impossible).count();
        let timeouts = g
            .iter()
            .filter(|r| r.status == super::Status::Timeout)
            .count();
        let reached = median(
            g.iter()
                .map(|r| 100.0 * r.reached as f64 / robots.max(1) as f64)
                .collect(),
        );
        let ratio = median(g.iter().filter_map(|r| r.soc_ratio()).collect());
        let makespan = median(
            g.iter()
                .filter_map(|r| r.makespan.map(|m| m as f64))
                .collect(),
        );
        let off = median(g.iter().map(|r| r.offline_seconds).collect());
        let on = median(g.iter().map(|r| r.online_seconds).collect());
        let peak = g
            .iter()
            .filter_map(|r| r.peak_rss_mb)
            .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))));
        let _ = writeln!(
            s,
            "| {map} | {moves} | {} | {sep} | {blocks} | {robots} | {n} | {ok} | {:.0}% | {impossible} | {timeouts} | {}% | {} | {} | {} | {} | {} |",
            method.as_str(),
            100.0 * ok as f64 / n as f64,
            cell(reached, 1),
            cell(ratio, 3),
            cell(makespan, 0),
            cell(off, 3),
            cell(on, 3),
            cell(peak, 0),
        );
    }
    s
}
