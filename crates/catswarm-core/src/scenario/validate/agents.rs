//! The robots (`[[robots]]` and `[robots_from_scen]`) and the moving blocks, and the checks of
//! where they stand.

use super::{check_name, point, Ctx};
use crate::geometry::{Point, Shape};
use crate::limits::{self, short_number};
use crate::mapf::parse_scen;
use crate::scenario::file::{MovingFile, ScenRefFile, ScenarioFile};
use crate::scenario::{InputError, MovingBlock, Resolver, Robot, SimParams, World};

/// Where each robot was written: the file and line of its entry.
pub(super) type Lines = Vec<(String, Option<usize>)>;

/// Moving blocks a scenario may hold (their overlap check is quadratic).
pub(crate) const MAX_BLOCKS: usize = 10_000;

/// `[[robots]]`, then `[robots_from_scen]`'s agents.
pub(super) fn build_robots(
    cx: &Ctx,
    raw: &ScenarioFile,
    world: &World,
    resolve: &mut Resolver<'_>,
    warnings: &mut Vec<String>,
) -> Result<(Vec<Robot>, Lines), InputError> {
    let mut robots = Vec::new();
    let mut lines = Vec::new();
    if raw.robots.len() > limits::MAX_AGENTS {
        return Err(cx.err(
            cx.key_line("robots"),
            "robots",
            format!(
                "{} robots, more than {}",
                raw.robots.len(),
                limits::MAX_AGENTS
            ),
            "run fewer robots",
        ));
    }
    for (i, r) in raw.robots.iter().enumerate() {
        let line = cx.table_line("robots", i).or_else(|| cx.name_line(&r.name));
        check_name(cx, &format!("robots[{i}].name"), line, &r.name)?;
        let field = format!("robots[{i}] ({})", r.name);
        robots.push(Robot {
            name: r.name.clone(),
            start: point(cx, &format!("{field}.start"), line, r.start)?,
            goal: point(cx, &format!("{field}.goal"), line, r.goal)?,
            optimal_length: None,
        });
        lines.push((cx.path.to_string(), line));
    }
    if let Some(sr) = &raw.robots_from_scen {
        let map_name = raw.workspace.map.as_deref();
        let taken = robots.len();
        let (more, at) = robots_from_scen(cx, sr, world, map_name, resolve, warnings, taken)?;
        robots.extend(more);
        lines.extend(at);
    }
    if robots.is_empty() {
        return Err(cx.err(
            None,
            "robots",
            "the scenario has no robots",
            "add [[robots]] entries or a [robots_from_scen] table",
        ));
    }
    Ok((robots, lines))
}

/// The first `count` agents of a MovingAI `.scen` on the workspace's map, named `a0, a1, ...`.
/// A `.scen` made for a map of another size is refused; one naming another map file only warns
/// (maps are often renamed or copied).
fn robots_from_scen(
    cx: &Ctx,
    sr: &ScenRefFile,
    world: &World,
    map_name: Option<&str>,
    resolve: &mut Resolver<'_>,
    warnings: &mut Vec<String>,
    taken: usize,
) -> Result<(Vec<Robot>, Lines), InputError> {
    let (mut robots, mut lines) = (Vec::new(), Vec::new());
    let line = cx.key_line("robots_from_scen");
    let Some(map) = &world.map else {
        return Err(cx.err(
            line,
            "robots_from_scen",
            "needs a map",
            "set workspace.map to the MovingAI map the .scen file belongs to",
        ));
    };
    let most = limits::MAX_AGENTS.saturating_sub(taken);
    if sr.count < 1 || sr.count as u64 > most as u64 {
        return Err(cx.err(
            line,
            "robots_from_scen.count",
            format!("must be 1 to {most}, is {}", sr.count),
            "ask for one agent or more, and not more than the scenario may hold",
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
    let map_file = map_name.map(file_name);
    let mut named_other = None;
    for (i, e) in entries.iter().take(count).enumerate() {
        let size = (map.width(), map.height());
        if e.map_size != size {
            return Err(InputError {
                file: spath.clone(),
                line: Some(e.line),
                field: format!("agent {i}"),
                problem: format!(
                    "is for a {} x {} map, the workspace's map is {} x {}",
                    e.map_size.0, e.map_size.1, size.0, size.1
                ),
                fix: "give the .scen file made for this map".into(),
            });
        }
        if map_file.is_some_and(|m| m != file_name(&e.map)) && named_other.is_none() {
            named_other = Some((e.line, e.map.clone()));
        }
        robots.push(Robot {
            name: format!("a{i}"),
            start: Point::new(e.start.0 as f64, e.start.1 as f64),
            goal: Point::new(e.goal.0 as f64, e.goal.1 as f64),
            optimal_length: Some(e.optimal_length),
        });
        lines.push((spath.clone(), Some(e.line)));
    }
    if let (Some((l, other)), Some(m)) = (named_other, map_file) {
        warnings.push(format!(
            "{spath}:{l}: the .scen names the map `{other}`, the scenario `{m}` (same size); \
             check that they belong together"
        ));
    }
    Ok((robots, lines))
}

/// The last part of a path, `/` or `\` separated.
fn file_name(p: &str) -> &str {
    p.rsplit(['/', '\\']).next().unwrap_or(p)
}

/// The moving blocks: named, positive sizes, inside the workspace, clear of static obstacles
/// and of each other.
pub(super) fn build_blocks(
    cx: &Ctx,
    raw: &[MovingFile],
    world: &World,
) -> Result<Vec<MovingBlock>, InputError> {
    if raw.len() > MAX_BLOCKS {
        return Err(cx.err(
            cx.key_line("moving_obstacles"),
            "moving_obstacles",
            format!("{} blocks, more than {MAX_BLOCKS}", raw.len()),
            "use fewer moving obstacles",
        ));
    }
    let moving = raw
        .iter()
        .enumerate()
        .map(|(i, m)| build_block(cx, i, m, world))
        .collect::<Result<Vec<_>, _>>()?;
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
    Ok(moving)
}

fn build_block(
    cx: &Ctx,
    i: usize,
    m: &MovingFile,
    world: &World,
) -> Result<MovingBlock, InputError> {
    let line = cx
        .table_line("moving_obstacles", i)
        .or_else(|| cx.name_line(&m.name));
    check_name(cx, &format!("moving_obstacles[{i}].name"), line, &m.name)?;
    let field = format!("moving_obstacles[{i}] ({})", m.name);
    let size = point(
        cx,
        &format!("{field}.size"),
        line,
        m.size.unwrap_or(crate::scenario::file::Xy([1.0, 1.0])),
    )?;
    if size.x <= 0.0 || size.y <= 0.0 {
        return Err(cx.err(
            line,
            format!("{field}.size"),
            format!(
                "must be positive, is [{}, {}]",
                short_number(size.x),
                short_number(size.y)
            ),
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
                "[{}, {}] moves farther in one step than the workspace is wide ({} x {})",
                short_number(velocity.x),
                short_number(velocity.y),
                world.width,
                world.height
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
    Ok(MovingBlock {
        name: m.name.clone(),
        center,
        size,
        velocity,
    })
}
pub(super) fn check_robots(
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
