//! Reading `trajectories.csv` (header `step,agent,kind,x,y,mode`) back into [`Trajectories`], for
//! `catswarm verify SCENARIO DIR`. The text comes from the caller: the library does no I/O.

use std::borrow::Cow;
use std::collections::HashMap;

use super::Trajectories;
use crate::geometry::Point;
use crate::scenario::Scenario;

/// Why a trajectories file cannot be used, with the 1-based line where there is one.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{message}", line.map(|l| format!("line {l}: ")).unwrap_or_default())]
pub struct CsvError {
    pub line: Option<usize>,
    pub message: String,
}

fn at(line: usize, message: impl Into<String>) -> CsvError {
    CsvError {
        line: Some(line),
        message: message.into(),
    }
}

const COLUMNS: [&str; 6] = ["step", "agent", "kind", "x", "y", "mode"];
const ROBOT_MODES: [&str; 6] = ["start", "path", "seek", "track", "wait", "arrived"];

/// Splits one CSV record: commas, with `"…"` quoting and `""` for a quote inside quotes. A record
/// without quotes (what catswarm writes) is split without copying.
fn fields(line: &str) -> Result<Vec<Cow<'_, str>>, &'static str> {
    if !line.contains('"') {
        return Ok(line.split(',').map(Cow::Borrowed).collect());
    }
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                cur.push('"');
            }
            (true, '"') => quoted = false,
            (false, '"') if cur.trim().is_empty() => {
                cur.clear();
                quoted = true;
            }
            (false, ',') => out.push(Cow::Owned(std::mem::take(&mut cur))),
            (_, c) => cur.push(c),
        }
    }
    if quoted {
        return Err("a quoted field is not closed");
    }
    out.push(Cow::Owned(cur));
    Ok(out)
}

/// One agent's rows: `(step, position, line)`.
type Rows = Vec<(usize, Point, usize)>;

/// Parses `trajectories.csv` against the scenario: every scenario robot and moving block must
/// have exactly one row for every step `0..=T` (`T` the largest step in the file), no other agent
/// may appear, `kind` must say what the agent is, `x` and `y` must be finite and `mode` one of the
/// contract's. Columns may come in any order; extra columns are ignored.
///
/// # Example
/// ```
/// use catswarm_core::scenario::{Format, Scenario, Source};
/// use catswarm_core::verify::parse_csv;
/// let text = "[workspace]\nwidth = 10.0\nheight = 10.0\n[[robots]]\nname = \"R1\"\nstart = [1.0, 1.0]\ngoal = [2.0, 1.0]\n";
/// let src = Source { path: "s.toml", stem: "s", text, format: Format::Toml };
/// let sc = Scenario::load(src, &mut |_| Err("no files".into())).unwrap();
/// let t = parse_csv(&sc, "step,agent,kind,x,y,mode\n0,R1,robot,1,1,start\n1,R1,robot,2,1,path\n").unwrap();
/// assert_eq!(t.robots[0].len(), 2);
/// let e = parse_csv(&sc, "step,agent,kind,x,y,mode\n0,R1,robot,1,1,start\n1,R1,robot,NaN,1,path\n").unwrap_err();
/// assert_eq!(e.line, Some(3));
/// ```
pub fn parse_csv(sc: &Scenario, text: &str) -> Result<Trajectories, CsvError> {
    let bound = crate::limits::csv_bytes(sc.robots.len() + sc.moving.len(), sc.sim.max_steps);
    if text.len() as u64 > bound {
        return Err(CsvError {
            line: None,
            message: format!(
                "the file is {}, more than the {} a run of this scenario can write",
                crate::limits::human_bytes(text.len() as u64),
                crate::limits::human_bytes(bound)
            ),
        });
    }
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text
        .lines()
        .map(|l| l.strip_suffix('\r').unwrap_or(l))
        .enumerate();
    let header = Header::read(lines.next().map(|(_, h)| h))?;
    let agents = Agents::of(sc);
    let mut robots: Vec<Rows> = vec![Vec::new(); sc.robots.len()];
    let mut blocks: Vec<Rows> = vec![Vec::new(); sc.moving.len()];
    for (i, raw) in lines {
        if raw.trim().is_empty() {
            continue;
        }
        let row = parse_row(&header, &agents, raw, i + 1)?;
        let rows = if row.is_robot {
            &mut robots[row.index]
        } else {
            &mut blocks[row.index]
        };
        rows.push((row.step, row.p, i + 1));
    }
    tracks(sc, robots, blocks)
}

/// The header's columns: where each of [`COLUMNS`] is, and how many there are.
struct Header {
    col: [usize; 6],
    width: usize,
    count: usize,
}

impl Header {
    fn read(line: Option<&str>) -> Result<Header, CsvError> {
        let header = match line {
            Some(h) if !h.trim().is_empty() => h,
            _ => {
                return Err(at(
                    1,
                    format!(
                        "the file is empty; expected the header `{}`",
                        COLUMNS.join(",")
                    ),
                ))
            }
        };
        let names = fields(header).map_err(|e| at(1, e))?;
        let mut col = [0usize; 6];
        for (k, want) in COLUMNS.iter().enumerate() {
            col[k] = names
                .iter()
                .position(|n| n.trim() == *want)
                .ok_or_else(|| {
                    at(
                        1,
                        format!(
                            "the header lacks the column `{want}` (expected `{}`)",
                            COLUMNS.join(",")
                        ),
                    )
                })?;
        }
        Ok(Header {
            col,
            width: col.iter().max().map_or(0, |m| m + 1),
            count: names.len(),
        })
    }
}

/// Agent name -> (is a robot, index in scenario order).
struct Agents<'a>(HashMap<&'a str, (bool, usize)>);

impl<'a> Agents<'a> {
    fn of(sc: &'a Scenario) -> Agents<'a> {
        let robots = sc
            .robots
            .iter()
            .enumerate()
            .map(|(i, r)| (&*r.name, (true, i)));
        let blocks = sc
            .moving
            .iter()
            .enumerate()
            .map(|(i, m)| (&*m.name, (false, i)));
        Agents(robots.chain(blocks).collect())
    }
}

/// One row, checked.
struct Row {
    is_robot: bool,
    index: usize,
    step: usize,
    p: Point,
}

fn parse_row(h: &Header, agents: &Agents, raw: &str, ln: usize) -> Result<Row, CsvError> {
    let f = fields(raw).map_err(|e| at(ln, e))?;
    if f.len() < h.width {
        return Err(at(
            ln,
            format!("{} fields, the header has {}", f.len(), h.count),
        ));
    }
    let get = |k: usize| f[h.col[k]].trim();
    let step = get(0);
    // The name as written: a scenario name may start or end with a space.
    let name: &str = &f[h.col[1]];
    let shown = name.escape_debug();
    let step: usize = step.parse().map_err(|_| {
        at(
            ln,
            format!(
                "step `{}` is not a whole number of 0 or more",
                step.escape_debug()
            ),
        )
    })?;
    let &(is_robot, index) = agents.0.get(name).ok_or_else(|| {
        at(
            ln,
            format!("agent `{shown}` is neither a robot nor a moving obstacle of the scenario"),
        )
    })?;
    let (what, kind_word) = if is_robot {
        ("a robot", "robot")
    } else {
        ("a moving obstacle", "obstacle")
    };
    let kind = get(2);
    if kind != kind_word {
        return Err(at(
            ln,
            format!(
                "kind `{}`: `{shown}` is {what}, so its kind is `{kind_word}`",
                kind.escape_debug()
            ),
        ));
    }
    let coord = |k: usize, axis: &str| -> Result<f64, CsvError> {
        let s = get(k);
        match s.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(at(
                ln,
                format!(
                    "{axis} `{}` of `{shown}` at step {step} is not a finite number",
                    s.escape_debug()
                ),
            )),
        }
    };
    let p = Point::new(coord(3, "x")?, coord(4, "y")?);
    let mode = get(5);
    let mode_ok = if is_robot {
        ROBOT_MODES.contains(&mode)
    } else {
        mode == "moving"
    };
    if !mode_ok {
        let allowed = if is_robot {
            ROBOT_MODES.join(", ")
        } else {
            "moving".to_string()
        };
        return Err(at(
            ln,
            format!(
                "mode `{}` of `{shown}` is not one of {allowed}",
                mode.escape_debug()
            ),
        ));
    }
    Ok(Row {
        is_robot,
        index,
        step,
        p,
    })
}

/// Every agent's track, each with one row for every step `0..=T`.
fn tracks(sc: &Scenario, robots: Vec<Rows>, blocks: Vec<Rows>) -> Result<Trajectories, CsvError> {
    let last = robots.iter().chain(&blocks).flatten().map(|r| r.0).max();
    let Some(last) = last else {
        return Err(CsvError {
            line: None,
            message: "the file has a header but no rows".into(),
        });
    };
    let robots = robots.into_iter().zip(&sc.robots);
    let robots = robots.map(|(rows, r)| one_track(rows, "robot", &r.name, last));
    let blocks = blocks.into_iter().zip(&sc.moving);
    let blocks = blocks.map(|(rows, m)| one_track(rows, "moving obstacle", &m.name, last));
    Ok(Trajectories {
        robots: robots.collect::<Result<_, _>>()?,
        blocks: blocks.collect::<Result<_, _>>()?,
    })
}

/// One agent's positions at steps `0..=last`, from its rows in any order.
fn one_track(mut rows: Rows, what: &str, name: &str, last: usize) -> Result<Vec<Point>, CsvError> {
    rows.sort_by_key(|r| (r.0, r.2));
    let missing = |step: usize| CsvError {
        line: None,
        message: if rows.is_empty() {
            format!("{what} `{name}` of the scenario has no rows")
        } else {
            format!("{what} `{name}` has no row for step {step} (the file has steps 0 to {last})")
        },
    };
    let mut out = Vec::with_capacity(rows.len());
    for (k, &(step, p, line)) in rows.iter().enumerate() {
        if k > 0 && rows[k - 1].0 == step {
            let first = rows[k - 1].2;
            return Err(at(
                line,
                format!("a second row for `{name}` at step {step} (the first is on line {first})"),
            ));
        }
        if step != out.len() {
            return Err(missing(out.len()));
        }
        out.push(p);
    }
    if out.len() != last + 1 {
        return Err(missing(out.len()));
    }
    Ok(out)
}
