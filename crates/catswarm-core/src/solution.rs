//! mapf-visualizer's solution format, which is also the step lines of LaCAM3's `result.txt`: one
//! line per step, `t:(x,y),(x,y),...,` with one tuple per robot in scenario order, each followed
//! by a comma; `x` is the column and `y` the row, `(0,0)` the top-left cell. Writing it from a run
//! ([`solution_txt`]) and reading any solver's plan back ([`parse_solution`]) so the verifier can
//! check it under the continuous-time rules. The text comes from and goes to the caller: the
//! library does no I/O.

use std::fmt::Write;

use crate::geometry::Point;
use crate::report;
use crate::run::Run;
use crate::scenario::Scenario;
use crate::verify::{CsvError, Trajectories};

/// How far from a cell centre a position may be and still be written as that cell.
const ON_CELL: f64 = 1e-9;

/// The run as `solution.txt`, when the scenario is on a MovingAI map and every robot stands on a
/// cell centre at every step (steps `0..=run.steps`, as `trajectories.csv` has them); `None`
/// otherwise (a position between cells has no tuple in this format).
///
/// # Example
/// ```
/// use catswarm_core::{run::{Run, RobotTrack}, solution::solution_txt, Point, Scenario};
/// // The paper's scenario is not on a map: no solution file.
/// let sc = Scenario::paper();
/// let run = Run { robots: vec![RobotTrack::default(); 12], ..Default::default() };
/// assert_eq!(solution_txt(&sc, &run), None);
/// ```
pub fn solution_txt(sc: &Scenario, run: &Run) -> Option<String> {
    sc.map()?;
    let t = report::trajectories(sc, run);
    let cell = |p: Point| -> Option<(u64, u64)> {
        let (x, y) = (p.x.round(), p.y.round());
        let on = (p.x - x).abs() <= ON_CELL && (p.y - y).abs() <= ON_CELL;
        (on && x >= 0.0 && y >= 0.0).then_some((x as u64, y as u64))
    };
    let mut s = String::with_capacity((run.steps + 1) * (8 + 9 * sc.robots.len()));
    for step in 0..=run.steps {
        let _ = write!(s, "{step}:");
        for track in &t.robots {
            let (x, y) = cell(track[step])?;
            let _ = write!(s, "({x},{y}),");
        }
        s.push('\n');
    }
    Some(s)
}

/// Whether `text` is a solution file rather than `trajectories.csv`: its first line that is not
/// blank is a step line (`0:(...`) or a `key=value` header line, as LaCAM3's `result.txt` starts.
pub fn is_solution(text: &str) -> bool {
    text.lines()
        .map(str::trim)
        .find(|l| !l.is_empty())
        .is_some_and(|l| header(l).is_some() || step_line(l).is_some())
}

/// A `key=value` header line of LaCAM3's `result.txt` (`agents=100`, `solver=planner`,
/// `starts=(5,3),...`, `solution=`): the key, lowercase letters and underscores.
fn header(line: &str) -> Option<(&str, &str)> {
    let (key, value) = line.split_once('=')?;
    let ok = !key.is_empty() && key.bytes().all(|b| b.is_ascii_lowercase() || b == b'_');
    ok.then_some((key, value))
}

/// `t:` and the rest of a step line.
fn step_line(line: &str) -> Option<(&str, &str)> {
    let (t, rest) = line.split_once(':')?;
    (!t.is_empty() && t.bytes().all(|b| b.is_ascii_digit())).then_some((t, rest))
}

/// `(x,y),(x,y),...` into cells; the last comma may be left out.
fn tuples(rest: &str) -> Result<Vec<Point>, String> {
    let mut out = Vec::new();
    let mut s = rest.trim();
    while !s.is_empty() {
        let inner = s
            .strip_prefix('(')
            .and_then(|r| r.split_once(')'))
            .ok_or_else(|| format!("expected `(x,y)` at `{}`", clip(s)))?;
        let (pair, tail) = inner;
        let (x, y) = pair
            .split_once(',')
            .ok_or_else(|| format!("`({pair})` is not `(x,y)`"))?;
        let num = |v: &str| v.trim().parse::<u32>().map(f64::from);
        match (num(x), num(y)) {
            (Ok(x), Ok(y)) => out.push(Point::new(x, y)),
            _ => return Err(format!("`({pair})`: x and y must be whole cell numbers")),
        }
        s = tail.trim_start();
        s = s.strip_prefix(',').unwrap_or(s).trim_start();
    }
    Ok(out)
}

fn clip(s: &str) -> String {
    s.chars().take(24).collect()
}

/// Reads a solution file against the scenario into the verifier's [`Trajectories`]: every line
/// `t:(x,y),...` with `t` counting 0, 1, 2, ... and one tuple per scenario robot. Blank lines and
/// LaCAM3's `key=value` header lines are skipped; an `agents=N` header must agree with the
/// scenario. Anything else is an error with its line. The file carries no moving blocks, so the
/// scenario must have none.
///
/// # Example
/// ```
/// use catswarm_core::scenario::{Format, Scenario, Source};
/// use catswarm_core::solution::parse_solution;
/// let text = "[workspace]\nwidth = 10.0\nheight = 10.0\n[[robots]]\nname = \"R1\"\nstart = [1.0, 1.0]\ngoal = [2.0, 1.0]\n";
/// let src = Source { path: "s.toml", stem: "s", text, format: Format::Toml };
/// let sc = Scenario::load(src, &mut |_| Err("no files".into())).unwrap();
/// let t = parse_solution(&sc, "agents=1\nsolution=\n0:(1,1),\n1:(2,1),\n").unwrap();
/// assert_eq!(t.robots[0].len(), 2);
/// assert_eq!(parse_solution(&sc, "0:(1,1),\n2:(2,1),\n").unwrap_err().line, Some(2));
/// ```
pub fn parse_solution(sc: &Scenario, text: &str) -> Result<Trajectories, CsvError> {
    let err = |line: usize, message: String| CsvError {
        line: Some(line),
        message,
    };
    if !sc.moving.is_empty() {
        return Err(CsvError {
            line: None,
            message: "a solution file has no moving blocks; verify it against a scenario \
                      without [[moving_obstacles]]"
                .into(),
        });
    }
    let n = sc.robots.len();
    let mut robots: Vec<Vec<Point>> = vec![Vec::new(); n];
    let mut steps = 0usize;
    for (i, raw) in text.lines().enumerate() {
        let (line, no) = (raw.trim(), i + 1);
        if line.is_empty() {
            continue;
        }
        if let Some((key, value)) = header(line) {
            if key == "agents" && value.trim().parse::<usize>().is_ok_and(|a| a != n) {
                let msg = format!("agents={}, but the scenario has {n} robots", value.trim());
                return Err(err(no, msg));
            }
            continue;
        }
        let Some((t, rest)) = step_line(line) else {
            let msg = format!("`{}` is neither `t:(x,y),...` nor `key=value`", clip(line));
            return Err(err(no, msg));
        };
        if t.parse::<usize>().ok() != Some(steps) {
            return Err(err(no, format!("step {t}, expected step {steps}")));
        }
        let cells = tuples(rest).map_err(|m| err(no, m))?;
        if cells.len() != n {
            let msg = format!("{} positions, the scenario has {n} robots", cells.len());
            return Err(err(no, msg));
        }
        for (track, p) in robots.iter_mut().zip(cells) {
            track.push(p);
        }
        steps += 1;
    }
    if steps == 0 {
        return Err(CsvError {
            line: None,
            message: "no step line `0:(x,y),...`".into(),
        });
    }
    Ok(Trajectories {
        robots,
        blocks: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::{Mode, RobotTrack};
    use crate::scenario::{Format, Source};

    const MAP: &str = "type octile\nheight 3\nwidth 3\nmap\n...\n...\n...\n";

    fn on_map() -> Scenario {
        let text = "[workspace]\nmap = \"m.map\"\n\
            [[robots]]\nname = \"a\"\nstart = [0.0, 0.0]\ngoal = [1.0, 0.0]\n\
            [[robots]]\nname = \"b\"\nstart = [1.0, 0.0]\ngoal = [1.0, 1.0]\n";
        let src = Source {
            path: "s.toml",
            stem: "s",
            text,
            format: Format::Toml,
        };
        Scenario::load(src, &mut |_| Ok(("m.map".into(), MAP.into()))).unwrap()
    }

    fn track(points: &[(f64, f64)]) -> RobotTrack {
        RobotTrack {
            positions: points.iter().map(|&(x, y)| Point::new(x, y)).collect(),
            modes: vec![Mode::Path; points.len()],
            ..RobotTrack::default()
        }
    }

    #[test]
    fn a_run_on_cells_is_written_and_reads_back_as_its_trajectories() {
        let sc = on_map();
        let run = Run {
            steps: 2,
            robots: vec![
                track(&[(0.0, 0.0), (1.0, 0.0)]), // shorter than the run: stays at its last cell
                track(&[(1.0, 0.0), (1.0, 1.0), (1.0, 1.0)]),
            ],
            ..Run::default()
        };
        let text = solution_txt(&sc, &run).expect("on cells");
        assert_eq!(text, "0:(0,0),(1,0),\n1:(1,0),(1,1),\n2:(1,0),(1,1),\n");
        assert!(is_solution(&text));
        let back = parse_solution(&sc, &text).unwrap();
        assert_eq!(back, report::trajectories(&sc, &run));
    }

    #[test]
    fn a_robot_between_cells_means_no_solution_file() {
        let sc = on_map();
        let run = Run {
            steps: 1,
            robots: vec![
                track(&[(0.0, 0.0), (0.5, 0.0)]),
                track(&[(1.0, 0.0), (1.0, 1.0)]),
            ],
            ..Run::default()
        };
        assert_eq!(solution_txt(&sc, &run), None);
    }

    #[test]
    fn a_trajectories_csv_is_not_taken_for_a_solution() {
        assert!(!is_solution(
            "step,agent,kind,x,y,mode\n0,a,robot,0,0,start\n"
        ));
        assert!(is_solution("\n agents=2\nsolution=\n"));
        assert!(is_solution("0:(0,0),(1,0),\n"));
    }

    #[test]
    fn tuples_need_whole_cells_and_a_trailing_comma_is_optional() {
        let sc = on_map();
        assert!(parse_solution(&sc, "0:(0,0),(1,0)\n").is_ok());
        let e = parse_solution(&sc, "0:(0,0),(1.5,0),\n").unwrap_err();
        assert_eq!(e.line, Some(1));
        assert!(e.message.contains("whole cell numbers"), "{}", e.message);
        let e = parse_solution(&sc, "0:(0,0),[1,0],\n").unwrap_err();
        assert!(e.message.contains("expected `(x,y)`"), "{}", e.message);
        assert!(parse_solution(&sc, "agents=2\n").is_err(), "no step line");
    }
}
