//! `ScenarioFile` → `Scenario`: every check happens here, once. The build is a list of named
//! parts: the workspace and its obstacles ([`world`]), the robots and blocks ([`agents`]), the
//! parameters ([`params`]).

mod agents;
mod params;
mod world;

use super::file::*;
use super::*;
use crate::geometry::Point;
use crate::limits::{self, short_number};

/// At most this many planning-grid nodes (2^26 ≈ 67 M: about 1.5 GiB of fields at most).
pub(crate) const MAX_GRID_NODES: f64 = (1u64 << 26) as f64;

pub(super) struct Ctx<'a> {
    path: &'a str,
    text: &'a str,
    format: Format,
    /// Each table's `[[table]]` header lines in TOML, found on the first ask: one scan of the
    /// text per table, not one per entry (the robots of a ring of 1,000 each scanned the whole
    /// file: ~7% of the run's instructions, quadratic in the robots).
    headers: std::cell::RefCell<Vec<(String, Vec<usize>)>>,
}

impl Ctx<'_> {
    fn err(
        &self,
        line: Option<usize>,
        field: impl Into<String>,
        problem: impl Into<String>,
        fix: impl Into<String>,
    ) -> InputError {
        InputError {
            file: self.path.to_string(),
            line,
            field: field.into(),
            problem: problem.into(),
            fix: fix.into(),
        }
    }

    /// The line of the `n`-th (0-based) `[[table]]` header in TOML, or of the key in JSON.
    fn table_line(&self, table: &str, n: usize) -> Option<usize> {
        if self.format == Format::Json {
            return self.key_line(table);
        }
        let mut headers = self.headers.borrow_mut();
        if let Some((_, lines)) = headers.iter().find(|(t, _)| t == table) {
            return lines.get(n).copied();
        }
        let header = format!("[[{table}]]");
        let lines: Vec<usize> = self
            .text
            .lines()
            .enumerate()
            .filter(|(_, l)| l.trim_start().starts_with(&header))
            .map(|(i, _)| i + 1)
            .collect();
        let line = lines.get(n).copied();
        headers.push((table.to_string(), lines));
        line
    }

    /// The first line on which `key` appears as a key (`key =` or `"key":`).
    fn key_line(&self, key: &str) -> Option<usize> {
        let quoted = format!("\"{key}\"");
        self.text.lines().enumerate().find_map(|(i, l)| {
            let t = l.trim_start();
            let hit = match self.format {
                Format::Toml => {
                    t.starts_with(key) && t[key.len()..].trim_start().starts_with('=')
                        || t.starts_with(&format!("[{key}]"))
                }
                Format::Json => t.contains(&quoted),
            };
            hit.then_some(i + 1)
        })
    }

    /// The first line naming `name` in quotes (a robot's or block's entry).
    fn name_line(&self, name: &str) -> Option<usize> {
        let q = format!("\"{name}\"");
        self.text
            .lines()
            .position(|l| l.contains(&q))
            .map(|i| i + 1)
    }
}

fn line_of_offset(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())]
        .bytes()
        .filter(|&b| b == b'\n')
        .count()
        + 1
}

pub(super) fn load(src: Source<'_>, resolve: &mut Resolver<'_>) -> Result<Scenario, InputError> {
    // A byte-order mark is not part of the text, in TOML or in JSON.
    let text = src.text.strip_prefix('\u{feff}').unwrap_or(src.text);
    let cx = Ctx {
        path: src.path,
        text,
        format: src.format,
        headers: Default::default(),
    };
    if text.len() as u64 > limits::SCENARIO_BYTES {
        return Err(cx.err(
            None,
            "",
            format!(
                "the file is {}, more than the {} a scenario file may hold",
                limits::human_bytes(text.len() as u64),
                limits::human_bytes(limits::SCENARIO_BYTES)
            ),
            "put many robots in a .scen file ([robots_from_scen]) and the obstacles in a map",
        ));
    }
    let raw: ScenarioFile = match src.format {
        Format::Toml => toml::from_str(text).map_err(|e| {
            let line = e.span().map(|s| line_of_offset(text, s.start));
            cx.err(
                line,
                "",
                format!(
                    "not a valid scenario: {}",
                    e.message().trim().replace('\n', ", ")
                ),
                "see CONTRACT.md for the fields",
            )
        })?,
        Format::Json => serde_json::from_str(text).map_err(|e| {
            cx.err(
                Some(e.line()),
                "",
                format!("not a valid scenario: {e}"),
                "see CONTRACT.md for the fields",
            )
        })?,
    };
    build(&cx, src.stem, raw, resolve)
}

fn finite(cx: &Ctx, field: &str, v: f64) -> Result<f64, InputError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(cx.err(
            cx.key_line(field.rsplit('.').next().unwrap_or(field)),
            field,
            format!("{v} is not a finite number"),
            "write a finite number",
        ))
    }
}

fn positive(cx: &Ctx, field: &str, v: f64) -> Result<f64, InputError> {
    let v = finite(cx, field, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(cx.err(
            cx.key_line(field.rsplit('.').next().unwrap_or(field)),
            field,
            format!("must be positive, is {}", short_number(v)),
            "write a number above 0",
        ))
    }
}

fn point(cx: &Ctx, field: &str, line: Option<usize>, v: Xy) -> Result<Point, InputError> {
    let [x, y] = v.0;
    if x.is_finite() && y.is_finite() {
        Ok(Point::new(x, y))
    } else {
        Err(cx.err(
            line,
            field,
            format!("[{}, {}] is not a finite point", x, y),
            "write two finite numbers",
        ))
    }
}

/// A name as a file may hold it: not blank, at most [`limits::NAME_BYTES`] long, and without
/// control characters (a newline or tab would break `trajectories.csv` and the tables).
fn check_name(cx: &Ctx, field: &str, line: Option<usize>, name: &str) -> Result<(), InputError> {
    let problem = if name.trim().is_empty() {
        "is empty".to_string()
    } else if name.len() > limits::NAME_BYTES {
        format!(
            "is {} bytes long, more than {}",
            name.len(),
            limits::NAME_BYTES
        )
    } else if let Some(c) = name.chars().find(|c| c.is_control()) {
        format!("holds the control character {c:?}")
    } else {
        return Ok(());
    };
    Err(cx.err(
        line,
        field,
        problem,
        format!(
            "give a name of printable characters, at most {} bytes",
            limits::NAME_BYTES
        ),
    ))
}

/// The scenario's name: the file's, else its stem.
fn scenario_name(cx: &Ctx, stem: &str, raw: &ScenarioFile) -> Result<String, InputError> {
    let name = raw.name.clone().unwrap_or_else(|| stem.to_string());
    check_name(cx, "name", cx.key_line("name"), &name)
        .map_err(|e| InputError {
            fix: format!("{}, or leave the field out", e.fix),
            ..e
        })
        .map(|_| name)
}

/// The parts in order; each refuses what it cannot use.
fn build(
    cx: &Ctx,
    stem: &str,
    raw: ScenarioFile,
    resolve: &mut Resolver<'_>,
) -> Result<Scenario, InputError> {
    let name = scenario_name(cx, stem, &raw)?;
    let world = world::build_world(cx, &raw.workspace, &raw.obstacles, resolve)?;
    let apf = params::build_apf(cx, &raw.apf)?;
    let sim = params::build_sim(cx, &raw.sim)?;
    let csa = params::build_csa(cx, &raw.csa, sim.method)?;
    let mut warnings = Vec::new();
    let (robots, robot_lines) = agents::build_robots(cx, &raw, &world, resolve, &mut warnings)?;
    let moving = agents::build_blocks(cx, &raw.moving_obstacles, &world)?;
    check_names(cx, &robots, &robot_lines, &moving)?;
    agents::check_robots(&world, &robots, &robot_lines, &moving, &sim)?;
    let kept = limits::max_kept_steps(robots.len() + moving.len());
    if u64::from(sim.max_steps) + 1 > kept {
        warnings.push(format!(
            "{}{}: sim.max_steps = {}: a run of {} agents keeps at most {} steps in memory \
             (about {} GB); it stops there if it gets that far",
            cx.path,
            cx.key_line("max_steps")
                .map(|l| format!(":{l}"))
                .unwrap_or_default(),
            sim.max_steps,
            robots.len() + moving.len(),
            kept - 1,
            limits::MAX_AGENT_STEPS * limits::BYTES_PER_AGENT_STEP / 1_000_000_000
        ));
    }
    Ok(Scenario {
        name,
        seed: raw.seed.unwrap_or(0),
        world,
        moving,
        robots,
        apf,
        csa,
        sim,
        warnings,
    })
}

fn check_names(
    cx: &Ctx,
    robots: &[Robot],
    lines: &[(String, Option<usize>)],
    moving: &[MovingBlock],
) -> Result<(), InputError> {
    let mut seen = std::collections::HashSet::new();
    let names = robots
        .iter()
        .map(|r| &r.name)
        .chain(moving.iter().map(|m| &m.name));
    for (i, n) in names.enumerate() {
        if !seen.insert(n.as_str()) {
            // A moving obstacle's line is its own `[[moving_obstacles]]` header, not the first
            // line that spells the name (which is the earlier entry's).
            let (file, line, field) = match lines.get(i) {
                Some((file, line)) => (file.clone(), *line, format!("name `{n}`")),
                None => {
                    let k = i - robots.len();
                    let line = cx.table_line("moving_obstacles", k);
                    (
                        cx.path.to_string(),
                        line,
                        format!("moving_obstacles[{k}].name `{n}`"),
                    )
                }
            };
            return Err(InputError {
                file,
                line,
                field,
                problem: "is used twice (robots and moving obstacles share one namespace)".into(),
                fix: "give every robot and moving obstacle its own name".into(),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The header lines found once per table are those a scan of the whole text for each entry
    /// found (the error messages' lines): asked in any order, across tables, past the last entry.
    #[test]
    fn table_line_found_once_is_the_scan_for_each_entry() {
        let text = "name = \"x\"\n[[robots]]\nname = \"a\"\n  [[robots]]\n[[moving_obstacles]]\n\
                    [[robots_from_scen]]\n[[robots]] # c\n[[moving_obstacles]]\n";
        let plain = |table: &str, n: usize| {
            let header = format!("[[{table}]]");
            text.lines()
                .enumerate()
                .filter(|(_, l)| l.trim_start().starts_with(&header))
                .nth(n)
                .map(|(i, _)| i + 1)
        };
        let cx = Ctx {
            path: "t.toml",
            text,
            format: Format::Toml,
            headers: Default::default(),
        };
        for n in [2, 0, 5, 1, 3, 0] {
            for table in ["moving_obstacles", "robots", "obstacles"] {
                assert_eq!(cx.table_line(table, n), plain(table, n), "{table} {n}");
            }
        }
        assert_eq!(cx.table_line("robots", 2), Some(7));
    }
}
