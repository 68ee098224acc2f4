//! `replay.html`: one self-contained page (no network: the data as JSON and the script inline)
//! that replays the run on a `<canvas>`, with the offline paths, the potential field of one
//! robot's goal and the verifier's violations. Positions are packed as `i8` steps on a 1/64-cell
//! grid ([`crate::encode::pack`]), so 1,000 robots over 1,000 steps stay a few megabytes.

use catswarm_core::geometry::{Point, Shape};
use catswarm_core::scenario::Boundary;
use serde_json::{json, Value};

use crate::encode::{base64, pack, Packed};
use crate::field::{Field, TOP};
use crate::style;
use crate::transform::bounds;
use crate::Scene;

const TEMPLATE: &str = include_str!("replay/replay.html");
const SCRIPT: &str = include_str!("replay/replay.js");
/// At most this many violations are embedded (the page says how many there were).
pub const MAX_VIOLATIONS: usize = 5000;

fn packed(p: Packed) -> Value {
    json!({ "format": p.format, "quantum": p.quantum, "starts": p.starts, "steps": p.steps })
}

fn shape(s: &Shape) -> Value {
    match s {
        Shape::Circle { center, radius } => json!({ "circle": [center.x, center.y, radius] }),
        Shape::Rect { min, max } => json!({ "rect": [min.x, min.y, max.x, max.y] }),
        Shape::Polygon(v) => {
            json!({ "polygon": v.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>() })
        }
    }
}

fn flat(points: impl Iterator<Item = Point>) -> Vec<f64> {
    points.flat_map(|p| [p.x, p.y]).collect()
}

fn rgb(c: style::Rgb) -> [u8; 3] {
    [c.0, c.1, c.2]
}

/// The run as the page's JSON.
fn data(scene: &Scene<'_>, field: &Field) -> Value {
    let sc = scene.scenario;
    let run = scene.run;
    let world = &sc.world;
    let n = sc.robots.len();
    let quantum = 64.0 / world.resolution;
    let (min, max) = bounds(world);
    let (c, r) = world.circle();

    let tracks: Vec<&[Point]> = run.robots.iter().map(|t| t.positions.as_slice()).collect();
    let mut modes = Vec::with_capacity(n * (run.steps + 1));
    for t in &run.robots {
        modes.extend(t.modes.iter().map(|&m| style::mode_code(m)));
    }
    let block_tracks: Vec<&[Point]> = run.blocks.iter().map(Vec::as_slice).collect();
    let offline: Vec<&[Point]> = scene.paths.iter().map(|p| p.points.as_slice()).collect();

    let map = world.map.as_ref().map(|m| {
        let cells = m.cells();
        let mut bits = vec![0u8; cells.data.len().div_ceil(8)];
        for (k, &b) in cells.data.iter().enumerate() {
            if b {
                bits[k / 8] |= 1 << (k % 8);
            }
        }
        json!({ "width": cells.width, "height": cells.height, "bits": base64(&bits) })
    });
    let planning: Vec<Value> = scene
        .workspace
        .planning
        .iter()
        .zip(&world.obstacles)
        .filter(|(p, o)| p != o)
        .map(|(p, _)| shape(p))
        .collect();

    let violations: Vec<Value> = scene
        .verdict
        .violations
        .iter()
        .take(MAX_VIOLATIONS)
        .map(|v| {
            let at: Vec<Point> = v
                .agents
                .iter()
                .filter_map(|a| crate::robot_index(sc, a))
                .filter_map(|i| run.robots[i].positions.get(v.step).copied())
                .collect();
            let mid = at.iter().fold(Point::ZERO, |a, &b| a + b) / at.len().max(1) as f64;
            json!({
                "kind": v.kind.as_str(),
                "step": v.step,
                "agents": v.agents,
                "distance": v.distance,
                "at": if at.is_empty() { Value::Null } else { json!([mid.x, mid.y]) },
            })
        })
        .collect();

    let levels: Vec<u8> = (0..field.values.len()).map(|k| field.level(k)).collect();
    let colors: Vec<u8> = (0..=TOP)
        .flat_map(|l| rgb(Field::color(l).expect("a colour level")))
        .collect();

    json!({
        "format": "catswarm-replay/1",
        "name": sc.name,
        "seed": sc.seed,
        "steps": run.steps,
        "yDown": world.boundary == Boundary::Map,
        "bounds": [min.x, min.y, max.x, max.y],
        "boundary": match world.boundary {
            Boundary::Rect => "rect",
            Boundary::Circle => "circle",
            Boundary::Map => "map",
        },
        "circle": [c.x, c.y, r],
        "resolution": world.resolution,
        "separation": sc.sim.robot_separation,
        "obstacles": world.obstacles.iter().map(shape).collect::<Vec<_>>(),
        "planning": planning,
        "map": map,
        "robots": {
            "names": sc.robots.iter().map(|r| r.name.as_str()).collect::<Vec<_>>(),
            "starts": flat(sc.robots.iter().map(|r| r.start)),
            "goals": flat(sc.robots.iter().map(|r| r.goal)),
            "colors": (0..n).map(|i| style::robot_color(i, n).hex()).collect::<Vec<_>>(),
            "positions": packed(pack(&tracks, quantum)),
            "modes": base64(&modes),
            "reached": scene.verdict.reached,
        },
        "blocks": {
            "names": sc.moving.iter().map(|b| b.name.as_str()).collect::<Vec<_>>(),
            "sizes": flat(sc.moving.iter().map(|b| b.size)),
            "positions": packed(pack(&block_tracks, quantum)),
        },
        "paths": {
            "lengths": scene.paths.iter().map(|p| p.points.len()).collect::<Vec<_>>(),
            "apf": scene.paths.iter().map(|p| p.apf_points).collect::<Vec<_>>(),
            "ss": scene.paths.iter().map(|p| p.stuck_at.map(|q| [q.x, q.y])).collect::<Vec<_>>(),
            "points": packed(pack(&offline, quantum)),
        },
        "field": {
            "robot": sc.robots[field.robot].name,
            "nx": field.nx,
            "ny": field.ny,
            "origin": [field.origin.x, field.origin.y],
            "step": field.step,
            "lo": field.lo,
            "hi": field.hi,
            "levels": base64(&levels),
            "colors": base64(&colors),
            "obstacle": rgb(style::FIELD_OBSTACLE),
        },
        "modes": {
            "names": ["path", "seek", "track", "wait", "arrived", "start"],
            "colors": [
                rgb(style::mode_color(catswarm_core::run::Mode::Path)),
                rgb(style::mode_color(catswarm_core::run::Mode::Seek)),
                rgb(style::mode_color(catswarm_core::run::Mode::Track)),
                rgb(style::mode_color(catswarm_core::run::Mode::Wait)),
                rgb(style::mode_color(catswarm_core::run::Mode::Arrived)),
                rgb(style::mode_color(catswarm_core::run::Mode::Start)),
            ],
        },
        "violations": violations,
        "violationCount": scene.verdict.violations.len(),
        "colorsOf": {
            "background": rgb(style::BACKGROUND),
            "outside": rgb(crate::raster::OUTSIDE),
            "obstacle": rgb(style::OBSTACLE),
            "planning": rgb(style::PLANNING),
            "block": rgb(style::BLOCK),
            "violation": rgb(style::VIOLATION),
            "trail": rgb(style::TRAIL),
            "ink": rgb(style::INK),
        },
    })
}

/// JSON made safe inside a `<script>` element: no `<` at all (so no `</script>` or `<!--`).
fn script_safe(json: &str) -> String {
    json.replace('<', "\\u003c")
        .replace('\u{2028}', "\\u2028")
        .replace('\u{2029}', "\\u2029")
}

/// `replay.html` for the run, with the potential field `field`.
pub fn replay_html(scene: &Scene<'_>, field: &Field) -> String {
    let json = script_safe(&data(scene, field).to_string());
    let title = crate::svg::esc(&format!("{}: replay", scene.scenario.name));
    fill(
        TEMPLATE,
        &[
            ("{{TITLE}}", &title),
            ("{{DATA}}", &json),
            ("{{SCRIPT}}", SCRIPT),
        ],
    )
}

/// The template with each marker replaced once, in one pass (a value that happens to hold a
/// marker's text is left as it is).
fn fill(template: &str, values: &[(&str, &str)]) -> String {
    let mut out =
        String::with_capacity(template.len() + values.iter().map(|v| v.1.len()).sum::<usize>());
    let mut rest = template;
    loop {
        let next = values
            .iter()
            .filter_map(|&(m, v)| rest.find(m).map(|at| (at, m, v)))
            .min_by_key(|x| x.0);
        let Some((at, marker, value)) = next else {
            out.push_str(rest);
            return out;
        };
        out.push_str(&rest[..at]);
        out.push_str(value);
        rest = &rest[at + marker.len()..];
    }
}
