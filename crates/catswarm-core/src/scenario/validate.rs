//! `ScenarioFile` → `Scenario`: every check happens here, once.

use std::sync::Arc;

use super::file::*;
use super::*;
use crate::geometry::{Point, Shape};
use crate::mapf::{parse_scen, GridMap};

/// At most this many planning-grid nodes (2^26 ≈ 67 M: about 1.5 GiB of fields at most).
pub(crate) const MAX_GRID_NODES: f64 = (1u64 << 26) as f64;

struct Ctx<'a> {
    path: &'a str,
    text: &'a str,
    format: Format,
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
        let header = format!("[[{table}]]");
        match self.format {
            Format::Toml => self
                .text
                .lines()
                .enumerate()
                .filter(|(_, l)| l.trim_start().starts_with(&header))
                .nth(n)
                .map(|(i, _)| i + 1),
            Format::Json => self.key_line(table),
        }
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
    let cx = Ctx {
        path: src.path,
        text: src.text,
        format: src.format,
    };
    let raw: ScenarioFile = match src.format {
        Format::Toml => toml::from_str(src.text).map_err(|e| {
            let line = e.span().map(|s| line_of_offset(src.text, s.start));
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
        Format::Json => serde_json::from_str(src.text).map_err(|e| {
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
            format!("must be positive, is {v}"),
            "write a number above 0",
        ))
    }
}

fn point(cx: &Ctx, field: &str, line: Option<usize>, v: [f64; 2]) -> Result<Point, InputError> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(Point::new(v[0], v[1]))
    } else {
        Err(cx.err(
            line,
            field,
            format!("[{}, {}] is not a finite point", v[0], v[1]),
            "write two finite numbers",
        ))
    }
}

fn build(
    cx: &Ctx,
    stem: &str,
    raw: ScenarioFile,
    resolve: &mut Resolver<'_>,
) -> Result<Scenario, InputError> {
    let name = raw.name.clone().unwrap_or_else(|| stem.to_string());
    if name.trim().is_empty() {
        return Err(cx.err(
            cx.key_line("name"),
            "name",
            "is empty",
            "give the scenario a name or leave the field out",
        ));
    }
    let world = build_world(cx, &raw.workspace, &raw.obstacles, resolve)?;
    let apf = build_apf(cx, &raw.apf)?;
    let sim = build_sim(cx, &raw.sim)?;
    let csa = build_csa(cx, &raw.csa, sim.method)?;

    let mut robots = Vec::new();
    let mut robot_lines = Vec::new();
    for (i, r) in raw.robots.iter().enumerate() {
        let line = cx.table_line("robots", i).or_else(|| cx.name_line(&r.name));
        let field = format!("robots[{i}] ({})", r.name);
        if r.name.trim().is_empty() {
            return Err(cx.err(
                line,
                format!("robots[{i}].name"),
                "is empty",
                "give every robot a name",
            ));
        }
        robots.push(Robot {
            name: r.name.clone(),
            start: point(cx, &format!("{field}.start"), line, r.start)?,
            goal: point(cx, &format!("{field}.goal"), line, r.goal)?,
            optimal_length: None,
        });
        robot_lines.push((cx.path.to_string(), line));
    }
    if let Some(sr) = &raw.robots_from_scen {
        let line = cx.key_line("robots_from_scen");
        if world.map.is_none() {
            return Err(cx.err(
                line,
                "robots_from_scen",
                "needs a map",
                "set workspace.map to the MovingAI map the .scen file belongs to",
            ));
        }
        if sr.count < 1 {
            return Err(cx.err(
                line,
                "robots_from_scen.count",
                format!("must be at least 1, is {}", sr.count),
                "ask for one agent or more",
            ));
        }
        let (spath, stext) = resolve(&sr.file).map_err(|e| {
            cx.err(
                line,
                "robots_from_scen.file",
                format!("cannot read `{}`: {e}", sr.file),
                "give a .scen path relative to the scenario file",
            )
        })?;
        let entries = parse_scen(&stext).map_err(|e| InputError {
            file: spath.clone(),
            line: Some(e.line),
            field: String::new(),
            problem: e.message,
            fix: "give a MovingAI .scen file".into(),
        })?;
        let count = sr.count as usize;
        if entries.len() < count {
            return Err(cx.err(
                line,
                "robots_from_scen.count",
                format!(
                    "asks for {count} agents but `{spath}` has {}",
                    entries.len()
                ),
                format!("ask for at most {} agents", entries.len()),
            ));
        }
        // Agent lines start on line 2 of the .scen file (after `version 1`), blank lines aside.
        let scen_lines: Vec<usize> = stext
            .lines()
            .enumerate()
            .skip(1)
            .filter(|(_, l)| !l.trim().is_empty())
            .map(|(i, _)| i + 1)
            .collect();
        for (i, e) in entries.into_iter().take(count).enumerate() {
            robots.push(Robot {
                name: format!("a{i}"),
                start: Point::new(e.start.0 as f64, e.start.1 as f64),
                goal: Point::new(e.goal.0 as f64, e.goal.1 as f64),
                optimal_length: Some(e.optimal_length),
            });
            robot_lines.push((spath.clone(), scen_lines.get(i).copied()));
        }
    }
    if robots.is_empty() {
        return Err(cx.err(
            None,
            "robots",
            "the scenario has no robots",
            "add [[robots]] entries or a [robots_from_scen] table",
        ));
    }

    let mut moving = Vec::new();
    for (i, m) in raw.moving_obstacles.iter().enumerate() {
        let line = cx
            .table_line("moving_obstacles", i)
            .or_else(|| cx.name_line(&m.name));
        let field = format!("moving_obstacles[{i}] ({})", m.name);
        if m.name.trim().is_empty() {
            return Err(cx.err(
                line,
                format!("moving_obstacles[{i}].name"),
                "is empty",
                "give every moving obstacle a name",
            ));
        }
        let size = point(
            cx,
            &format!("{field}.size"),
            line,
            m.size.unwrap_or([1.0, 1.0]),
        )?;
        if size.x <= 0.0 || size.y <= 0.0 {
            return Err(cx.err(
                line,
                format!("{field}.size"),
                format!("must be positive, is [{}, {}]", size.x, size.y),
                "give the block a positive width and height",
            ));
        }
        let center = point(cx, &format!("{field}.center"), line, m.center)?;
        let velocity = point(cx, &format!("{field}.velocity"), line, m.velocity)?;
        // A block that crosses the whole workspace in one step means nothing, and a huge one
        // would overflow its positions to infinity within a run.
        if velocity.x.abs() > world.width || velocity.y.abs() > world.height {
            return Err(cx.err(
                line,
                format!("{field}.velocity"),
                format!(
                    "[{:?}, {:?}] moves farther in one step than the workspace is wide ({} x {})",
                    velocity.x, velocity.y, world.width, world.height
                ),
                "give a displacement per step, e.g. [1.0, 0.0]",
            ));
        }
        let (lo, hi) = (center - size * 0.5, center + size * 0.5);
        if !world.box_inside(lo, hi) {
            return Err(cx.err(
                line,
                format!("{field}.center"),
                "the block does not lie inside the workspace",
                "move it inside the boundary",
            ));
        }
        if world.box_hits_static(lo, hi) {
            return Err(cx.err(
                line,
                format!("{field}.center"),
                "the block starts inside a static obstacle",
                "move it to free space",
            ));
        }
        moving.push(MovingBlock {
            name: m.name.clone(),
            center,
            size,
            velocity,
        });
    }
    for i in 0..moving.len() {
        for j in 0..i {
            let (a, b) = (&moving[i], &moving[j]);
            let gap = (a.center - b.center).abs() - (a.size + b.size) * 0.5;
            if gap.x < 0.0 && gap.y < 0.0 {
                return Err(cx.err(
                    cx.table_line("moving_obstacles", i),
                    format!("moving_obstacles[{i}] ({})", a.name),
                    format!("overlaps moving obstacle {}", b.name),
                    "move the blocks apart",
                ));
            }
        }
    }

    check_names(cx, &robots, &robot_lines, &moving)?;
    check_robots(cx, &world, &robots, &robot_lines, &moving, &sim)?;

    Ok(Scenario {
        name,
        seed: raw.seed.unwrap_or(0),
        world,
        moving,
        robots,
        apf,
        csa,
        sim,
    })
}

fn build_world(
    cx: &Ctx,
    ws: &WorkspaceFile,
    obstacles: &[ObstacleFile],
    resolve: &mut Resolver<'_>,
) -> Result<World, InputError> {
    let spherical = ws.spherical.unwrap_or(true);
    let (width, height, resolution, boundary, map) = if let Some(m) = &ws.map {
        let line = cx.key_line("map");
        let (mpath, mtext) = resolve(m).map_err(|e| {
            cx.err(
                line,
                "workspace.map",
                format!("cannot read `{m}`: {e}"),
                "give a MovingAI .map path relative to the scenario file",
            )
        })?;
        let map = GridMap::parse(&mtext).map_err(|e| InputError {
            file: mpath.clone(),
            line: Some(e.line),
            field: String::new(),
            problem: e.message,
            fix: "give a complete MovingAI .map file".into(),
        })?;
        let (w, h) = (map.width() as f64, map.height() as f64);
        for (key, given, want) in [("width", ws.width, w), ("height", ws.height, h)] {
            if given.is_some_and(|g| g != want) {
                return Err(cx.err(
                    cx.key_line(key),
                    format!("workspace.{key}"),
                    format!("is {} but the map's is {want}", given.unwrap_or(0.0)),
                    "leave it out: the map sets it",
                ));
            }
        }
        if ws.resolution.is_some_and(|r| r != 1.0) {
            return Err(cx.err(
                cx.key_line("resolution"),
                "workspace.resolution",
                "a map's resolution is 1",
                "leave it out",
            ));
        }
        if ws.boundary.as_deref().is_some_and(|b| b != "rect") {
            return Err(cx.err(
                cx.key_line("boundary"),
                "workspace.boundary",
                "a map has a rect boundary",
                "leave it out",
            ));
        }
        (w, h, 1.0, Boundary::Map, Some(Arc::new(map)))
    } else {
        let w = positive(
            cx,
            "workspace.width",
            ws.width.ok_or_else(|| {
                cx.err(
                    cx.key_line("workspace"),
                    "workspace.width",
                    "is missing",
                    "give width and height, or a map",
                )
            })?,
        )?;
        let h = positive(
            cx,
            "workspace.height",
            ws.height.ok_or_else(|| {
                cx.err(
                    cx.key_line("workspace"),
                    "workspace.height",
                    "is missing",
                    "give width and height, or a map",
                )
            })?,
        )?;
        let res = positive(cx, "workspace.resolution", ws.resolution.unwrap_or(1.0))?;
        if res > w.min(h) {
            return Err(cx.err(
                cx.key_line("resolution"),
                "workspace.resolution",
                format!("{res} is larger than the workspace"),
                "use a cell size below the width and height",
            ));
        }
        let boundary = match ws.boundary.as_deref().unwrap_or("rect") {
            "rect" => Boundary::Rect,
            "circle" => Boundary::Circle,
            other => {
                return Err(cx.err(
                    cx.key_line("boundary"),
                    "workspace.boundary",
                    format!("`{other}` is not a boundary"),
                    "use \"rect\" or \"circle\"",
                ))
            }
        };
        (w, h, res, boundary, None)
    };
    let nodes = (width / resolution + 1.0) * (height / resolution + 1.0);
    if nodes > MAX_GRID_NODES {
        return Err(cx.err(
            cx.key_line("resolution"),
            "workspace.resolution",
            format!("the planning grid would have {nodes:.0} nodes, more than {MAX_GRID_NODES:.0}"),
            "use a coarser resolution or a smaller workspace",
        ));
    }
    let mut shapes = Vec::new();
    for (i, o) in obstacles.iter().enumerate() {
        let line = cx.table_line("obstacles", i);
        let field = format!("obstacles[{i}]");
        let given = [o.circle.is_some(), o.rect.is_some(), o.polygon.is_some()]
            .iter()
            .filter(|b| **b)
            .count();
        if given != 1 {
            return Err(cx.err(
                line,
                field,
                format!("has {given} shapes"),
                "give exactly one of circle, rect or polygon",
            ));
        }
        let shape = if let Some(c) = &o.circle {
            let center = point(cx, &format!("{field}.circle.center"), line, c.center)?;
            if !(c.radius.is_finite() && c.radius > 0.0) {
                return Err(cx.err(
                    line,
                    format!("{field}.circle.radius"),
                    format!("must be a positive number, is {}", c.radius),
                    "give a radius above 0",
                ));
            }
            Shape::Circle {
                center,
                radius: c.radius,
            }
        } else if let Some(r) = &o.rect {
            let min = point(cx, &format!("{field}.rect.min"), line, r.min)?;
            let max = point(cx, &format!("{field}.rect.max"), line, r.max)?;
            if !(min.x < max.x && min.y < max.y) {
                return Err(cx.err(
                    line,
                    format!("{field}.rect"),
                    "min must be below and left of max",
                    "swap or fix the corners",
                ));
            }
            Shape::Rect { min, max }
        } else {
            let v = o.polygon.as_ref().expect("one shape given");
            let pts = v
                .iter()
                .map(|p| point(cx, &format!("{field}.polygon"), line, *p))
                .collect::<Result<Vec<_>, _>>()?;
            let area2: f64 = (0..pts.len())
                .map(|k| pts[k].perp_dot(pts[(k + 1) % pts.len()]))
                .sum();
            if pts.len() < 3 || area2.abs() < 1e-12 {
                return Err(cx.err(
                    line,
                    format!("{field}.polygon"),
                    "needs at least 3 vertices enclosing some area",
                    "list the polygon's corners in order",
                ));
            }
            Shape::Polygon(pts)
        };
        shapes.push(shape);
    }
    Ok(World {
        width,
        height,
        resolution,
        boundary,
        spherical,
        obstacles: shapes,
        map,
    })
}

fn build_apf(cx: &Ctx, a: &ApfFile) -> Result<ApfParams, InputError> {
    let d = ApfParams::default();
    let eta = finite(cx, "apf.eta", a.eta.unwrap_or(d.eta))?;
    if eta < 0.0 {
        return Err(cx.err(
            cx.key_line("eta"),
            "apf.eta",
            format!("must not be negative, is {eta}"),
            "use 0 or more",
        ));
    }
    Ok(ApfParams {
        zeta: positive(cx, "apf.zeta", a.zeta.unwrap_or(d.zeta))?,
        d_goal: positive(cx, "apf.d_goal", a.d_goal.unwrap_or(d.d_goal))?,
        eta,
        q_star: positive(cx, "apf.q_star", a.q_star.unwrap_or(d.q_star))?,
    })
}

fn build_csa(cx: &Ctx, c: &CsaFile, method: Method) -> Result<CsaParams, InputError> {
    let d = CsaParams::for_method(method);
    let mr = finite(
        cx,
        "csa.mixture_ratio",
        c.mixture_ratio.unwrap_or(d.mixture_ratio),
    )?;
    if !(0.0..=1.0).contains(&mr) {
        return Err(cx.err(
            cx.key_line("mixture_ratio"),
            "csa.mixture_ratio",
            format!("must lie in [0, 1], is {mr}"),
            "use a share between 0 and 1",
        ));
    }
    let smp = c.smp.unwrap_or(d.smp as i64);
    if !(1..=8).contains(&smp) {
        return Err(cx.err(
            cx.key_line("smp"),
            "csa.smp",
            format!("must be 1 to 8, is {smp}"),
            "a robot has eight directions: use 8 or fewer copies",
        ));
    }
    let cdc = c.cdc.unwrap_or(d.cdc as i64);
    if !(1..=2).contains(&cdc) {
        return Err(cx.err(
            cx.key_line("cdc"),
            "csa.cdc",
            format!("must be 1 or 2, is {cdc}"),
            "the workspace has 2 dimensions",
        ));
    }
    let srd = positive(cx, "csa.srd", c.srd.unwrap_or(d.srd))?;
    if srd > 1.0 {
        return Err(cx.err(
            cx.key_line("srd"),
            "csa.srd",
            format!("must be at most 1 (a copy is one move away), is {srd}"),
            "use a value in (0, 1]",
        ));
    }
    Ok(CsaParams {
        mixture_ratio: mr,
        smp: smp as u32,
        srd,
        cdc: cdc as u32,
        spc: c.spc.unwrap_or(d.spc),
        count: match c.count.as_deref() {
            None => d.count,
            Some(name) => SeekCount::parse(name).ok_or_else(|| {
                cx.err(
                    cx.key_line("count"),
                    "csa.count",
                    format!("`{name}` is not a count"),
                    "use \"all\" (eq. 10 over every robot, the paper) or \"moving\" (over the robots not yet home)",
                )
            })?,
        },
        fitness: match c.fitness.as_deref() {
            None => d.fitness,
            Some(name) => Fitness::parse(name).ok_or_else(|| {
                cx.err(
                    cx.key_line("fitness"),
                    "csa.fitness",
                    format!("`{name}` is not a fitness"),
                    "use \"points\" (eq. 12 as written: points of the copy's path) or \"length\" (its length)",
                )
            })?,
        },
    })
}

fn build_sim(cx: &Ctx, s: &SimFile) -> Result<SimParams, InputError> {
    let d = SimParams::default();
    let max_steps = s.max_steps.unwrap_or(d.max_steps as i64);
    if !(1..=10_000_000).contains(&max_steps) {
        return Err(cx.err(
            cx.key_line("max_steps"),
            "sim.max_steps",
            format!("must be 1 to 10000000, is {max_steps}"),
            "give a positive step budget",
        ));
    }
    let sep = finite(
        cx,
        "sim.robot_separation",
        s.robot_separation.unwrap_or(d.robot_separation),
    )?;
    let clear = finite(
        cx,
        "sim.obstacle_clearance",
        s.obstacle_clearance.unwrap_or(d.obstacle_clearance),
    )?;
    for (k, v) in [("robot_separation", sep), ("obstacle_clearance", clear)] {
        if v < 0.0 {
            return Err(cx.err(
                cx.key_line(k),
                format!("sim.{k}"),
                format!("must not be negative, is {v}"),
                "use 0 or more",
            ));
        }
    }
    let moves = s.moves.unwrap_or(d.moves as i64);
    if moves != 4 && moves != 8 {
        return Err(cx.err(
            cx.key_line("moves"),
            "sim.moves",
            format!("must be 4 or 8, is {moves}"),
            "use 8 (the paper) or 4 (the MAPF benchmark)",
        ));
    }
    let method = match s.method.as_deref().map(|m| (m, Method::parse(m))) {
        None => Method::Catswarm,
        Some((_, Some(m))) => m,
        Some((other, None)) => {
            return Err(cx.err(
                cx.key_line("method"),
                "sim.method",
                format!("`{other}` is not a method"),
                "use \"catswarm\" (the default), \"reactive\" (without the fleet's joint plan) or \"paper\" (the paper's online phase alone)",
            ))
        }
    };
    Ok(SimParams {
        max_steps: max_steps as u32,
        robot_separation: sep,
        obstacle_clearance: clear,
        moves: moves as u8,
        method,
    })
}

fn check_names(
    cx: &Ctx,
    robots: &[Robot],
    lines: &[(String, Option<usize>)],
    moving: &[MovingBlock],
) -> Result<(), InputError> {
    let mut seen = std::collections::HashMap::new();
    let names = robots
        .iter()
        .map(|r| &r.name)
        .chain(moving.iter().map(|m| &m.name));
    for (i, n) in names.enumerate() {
        if let Some(j) = seen.insert(n.as_str(), i) {
            let _ = j;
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

fn check_robots(
    cx: &Ctx,
    world: &World,
    robots: &[Robot],
    lines: &[(String, Option<usize>)],
    moving: &[MovingBlock],
    sim: &SimParams,
) -> Result<(), InputError> {
    let at = |i: usize, field: String, problem: String, fix: &str| {
        let (file, line) = lines[i].clone();
        InputError {
            file,
            line,
            field,
            problem,
            fix: fix.to_string(),
        }
    };
    let _ = cx;
    for (i, r) in robots.iter().enumerate() {
        for (what, p) in [("start", r.start), ("goal", r.goal)] {
            let field = format!("robot {}.{what}", r.name);
            let pp = format!("[{}, {}]", p.x, p.y);
            if !world.inside(p) {
                return Err(at(
                    i,
                    field,
                    format!("{pp} lies outside the workspace"),
                    "move it inside the boundary",
                ));
            }
            if world.clearance(p, 1e-6) < 1e-6 {
                return Err(at(
                    i,
                    field,
                    format!("{pp} lies inside (or on) a static obstacle"),
                    "move it to free space",
                ));
            }
            if world.spherical && world.map.is_none() {
                for s in &world.obstacles {
                    let (c, rad) = s.enclosing_circle();
                    if !matches!(s, Shape::Circle { .. }) && p.distance(c) <= rad {
                        return Err(at(i, field, format!("{pp} lies inside the circle that the spherical workspace draws around an obstacle (centre [{:.3}, {:.3}], radius {rad:.3})", c.x, c.y), "move it out, or set workspace.spherical = false to plan around the exact shapes"));
                    }
                }
            }
        }
        for m in moving {
            let gap = ((r.start - m.center).abs() - m.size * 0.5)
                .max(Point::ZERO)
                .length();
            if gap < sim.obstacle_clearance {
                return Err(at(
                    i,
                    format!("robot {}.start", r.name),
                    format!(
                        "is {gap:.3} from moving obstacle {}, closer than obstacle_clearance {}",
                        m.name, sim.obstacle_clearance
                    ),
                    "move the robot or the block",
                ));
            }
        }
    }
    for (what, pick) in [("start", 0usize), ("goal", 1)] {
        let pos = |r: &Robot| if pick == 0 { r.start } else { r.goal };
        // Sweep on x so 1,000 robots do not cost a million distance checks.
        let mut order: Vec<usize> = (0..robots.len()).collect();
        order.sort_by(|&a, &b| pos(&robots[a]).x.total_cmp(&pos(&robots[b]).x));
        for k in 0..order.len() {
            let i = order[k];
            for &j in &order[k + 1..] {
                let (pi, pj) = (pos(&robots[i]), pos(&robots[j]));
                if pj.x - pi.x >= sim.robot_separation {
                    break;
                }
                let d = pi.distance(pj);
                if d < sim.robot_separation {
                    let (hi, lo) = (i.max(j), i.min(j));
                    return Err(at(
                        hi,
                        format!("robot {}.{what}", robots[hi].name),
                        format!(
                            "is {d:.3} from robot {}'s {what}, closer than robot_separation {}",
                            robots[lo].name, sim.robot_separation
                        ),
                        "move them apart or lower sim.robot_separation",
                    ));
                }
            }
        }
    }
    Ok(())
}
