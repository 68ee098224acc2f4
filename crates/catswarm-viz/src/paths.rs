//! `paths.svg`, the paper's Figures 1, 3 and 4: the workspace and its spherical version, each
//! robot's offline path (the APF part solid, the A* + B-spline completion dashed, the point SS
//! where the APF stalled), and over it the path the robot actually drove.

use std::fmt::Write;

use catswarm_core::geometry::Point;

use crate::labels::Labels;
use crate::layers;
use crate::style::{self, Rgb};
use crate::svg::{self, esc, n, path_d};
use crate::transform::View;
use crate::Scene;

/// Longer side of the plot, in pixels.
const PLOT: f64 = 640.0;
const MARGIN: f64 = 20.0;
const TITLE: f64 = 44.0;
const LEGEND: f64 = 230.0;
/// More robots than this and names are left out (markers would drown in text).
pub(crate) const MAX_LABELS: usize = 40;

/// `paths.svg`. One `<g class="robot" data-name=…>` per robot, holding `path.apf`,
/// `path.completion` (when A* completed it), `path.driven`, the S and G markers, and SS.
pub fn paths_svg(scene: &Scene<'_>) -> String {
    let sc = scene.scenario;
    let view = View::new(&sc.world, PLOT, MARGIN, TITLE);
    let (w, h) = (
        MARGIN * 3.0 + view.width() + LEGEND,
        TITLE + view.height() + MARGIN,
    );
    let mut s = svg::open(w, h, &format!("{}: paths", sc.name));
    let minima = scene.paths.iter().filter(|p| p.local_minimum).count();
    s.push_str(&svg::text(
        MARGIN,
        20.0,
        15.0,
        "start",
        &style::INK.hex(),
        &format!("{}: offline paths and the paths driven", sc.name),
    ));
    s.push_str(&svg::text(
        MARGIN,
        36.0,
        11.0,
        "start",
        &style::MUTED.hex(),
        &format!(
            "{} robots, {} completed by A* + B-spline after an APF local minimum, {} steps online",
            sc.robots.len(),
            minima,
            scene.run.steps
        ),
    ));
    s.push_str(&layers::boundary(&sc.world, &view, "none"));
    s.push_str(&layers::map_cells(&sc.world, &view, style::OBSTACLE));
    s.push_str(&layers::obstacles(
        &sc.world,
        &view,
        &style::OBSTACLE.hex(),
        &style::INK.hex(),
    ));
    s.push_str(&layers::planning(scene.workspace, &view));
    s.push_str(&blocks(scene, &view));
    s.push_str(&robots(scene, &view));
    s.push_str(&legend(MARGIN * 2.0 + view.width() + MARGIN, TITLE, &view));
    s.push_str("</svg>\n");
    s
}

/// Each moving block at step 0 and the track of its centre.
fn blocks(scene: &Scene<'_>, view: &View) -> String {
    let mut s = String::from("<g id=\"moving-blocks\">\n");
    let col = style::BLOCK.hex();
    for (k, b) in scene.scenario.moving.iter().enumerate() {
        let track = scene.run.blocks.get(k).map(Vec::as_slice).unwrap_or(&[]);
        if track.len() > 1 {
            let _ = writeln!(
                s,
                "<path class=\"block-track\" fill=\"none\" stroke=\"{col}\" stroke-opacity=\"0.5\" stroke-width=\"1\" stroke-dasharray=\"1 2\" d=\"{}\"/>",
                path_d(track.iter().map(|p| view.pt(*p)), view.scale)
            );
        }
        let c = track.first().copied().unwrap_or(b.center);
        let (min, max) = (c - b.size * 0.5, c + b.size * 0.5);
        let (x, y) = view.corner(min, max);
        let _ = writeln!(
            s,
            "<rect class=\"block\" data-name=\"{}\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{col}\" fill-opacity=\"0.35\" stroke=\"{col}\" stroke-width=\"1\"/>",
            esc(&b.name),
            n(x),
            n(y),
            n(view.len(b.size.x)),
            n(view.len(b.size.y))
        );
        if scene.scenario.robots.len() <= MAX_LABELS {
            let (tx, ty) = view.pt(c);
            s.push_str(&svg::text(
                tx,
                ty + view.len(b.size.y * 0.5) + 11.0,
                9.0,
                "middle",
                &col,
                &b.name,
            ));
        }
    }
    s.push_str("</g>\n");
    s
}

/// The direction (pixels) from a path's first point to a point a few points along it.
fn heading(view: &View, pts: &[Point]) -> (f64, f64) {
    let Some(&a) = pts.first() else {
        return (0.0, 0.0);
    };
    let b = pts.get(pts.len().min(4) - 1).copied().unwrap_or(a);
    let (ax, ay) = view.pt(a);
    let (bx, by) = view.pt(b);
    (bx - ax, by - ay)
}

fn robots(scene: &Scene<'_>, view: &View) -> String {
    let sc = scene.scenario;
    let count = sc.robots.len();
    let width = style::stroke(view.scale);
    let r = style::robot_radius(view.scale, sc.sim.robot_separation);
    let labels = count <= MAX_LABELS;
    let font = (view.scale * 0.5).clamp(7.0, 11.0);
    let mut s = String::from("<g id=\"robots\">\n");
    // Paths first, markers after, so no path hides a marker.
    for (i, robot) in sc.robots.iter().enumerate() {
        let col = style::robot_color(i, count).hex();
        let _ = writeln!(s, "<g class=\"robot\" data-name=\"{}\">", esc(&robot.name));
        if let Some(p) = scene.paths.get(i) {
            let split = p.apf_points.clamp(1, p.points.len());
            let apf = &p.points[..split];
            let _ = writeln!(
                s,
                "<path class=\"apf\" fill=\"none\" stroke=\"{col}\" stroke-opacity=\"0.55\" stroke-width=\"{}\" stroke-linejoin=\"round\" d=\"{}\"/>",
                n(width * 2.0),
                path_d(apf.iter().map(|q| view.pt(*q)), view.scale)
            );
            if split < p.points.len() {
                let rest = &p.points[split - 1..];
                let _ = writeln!(
                    s,
                    "<path class=\"completion\" fill=\"none\" stroke=\"{col}\" stroke-opacity=\"0.7\" stroke-width=\"{}\" stroke-dasharray=\"{} {}\" stroke-linejoin=\"round\" d=\"{}\"/>",
                    n(width * 2.0),
                    n(width * 3.0),
                    n(width * 2.5),
                    path_d(rest.iter().map(|q| view.pt(*q)), view.scale)
                );
            }
        }
        if let Some(track) = scene.run.robots.get(i) {
            let dark = style::robot_color(i, count).mix(Rgb(0, 0, 0), 0.25).hex();
            let _ = writeln!(
                s,
                "<path class=\"driven\" fill=\"none\" stroke=\"{dark}\" stroke-width=\"{}\" stroke-linejoin=\"round\" d=\"{}\"/>",
                n(width * 0.6),
                path_d(track.positions.iter().map(|q| view.pt(*q)), view.scale)
            );
        }
        s.push_str("</g>\n");
    }
    for (i, robot) in sc.robots.iter().enumerate() {
        let col = style::robot_color(i, count).hex();
        let name = esc(&robot.name);
        let (sx, sy) = view.pt(robot.start);
        let (gx, gy) = view.pt(robot.goal);
        let _ = writeln!(
            s,
            "<circle class=\"start\" data-name=\"{name}\" cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{col}\" stroke=\"#ffffff\" stroke-width=\"1\"/>",
            n(sx),
            n(sy),
            n(r)
        );
        let _ = writeln!(
            s,
            "<rect class=\"goal\" data-name=\"{name}\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#ffffff\" stroke=\"{col}\" stroke-width=\"{}\"/>",
            n(gx - r),
            n(gy - r),
            n(2.0 * r),
            n(2.0 * r),
            n((r * 0.35).clamp(1.0, 2.5))
        );
        let path = scene.paths.get(i);
        if let Some(ss) = path.and_then(|p| p.stuck_at) {
            let (x, y) = view.pt(ss);
            let k = r * 0.9;
            let _ = writeln!(
                s,
                "<path class=\"ss\" data-name=\"{name}\" stroke=\"{}\" stroke-width=\"{}\" d=\"M{} {}L{} {}M{} {}L{} {}\"/>",
                style::INK.hex(),
                n((r * 0.3).clamp(1.0, 2.0)),
                n(x - k),
                n(y - k),
                n(x + k),
                n(y + k),
                n(x - k),
                n(y + k),
                n(x + k),
                n(y - k)
            );
        }
    }
    if labels {
        s.push_str(&names(scene, view, r, font));
    }
    s.push_str("</g>\n");
    s
}

/// The S, G and SS labels, placed so that none covers a marker or another label.
fn names(scene: &Scene<'_>, view: &View, r: f64, font: f64) -> String {
    let sc = scene.scenario;
    let count = sc.robots.len();
    let mut placed = Labels::within((
        2.0,
        TITLE - 4.0,
        view.left + view.width() + MARGIN - 2.0,
        view.top + view.height() + MARGIN - 2.0,
    ));
    for (i, robot) in sc.robots.iter().enumerate() {
        placed.marker(view.pt(robot.start), r);
        placed.marker(view.pt(robot.goal), r);
        let path = scene.paths.get(i);
        if let Some(ss) = path.and_then(|p| p.stuck_at) {
            placed.marker(view.pt(ss), r * 0.9);
        }
        for q in path.map(|p| p.points.as_slice()).unwrap_or(&[]) {
            placed.point(view.pt(*q));
        }
        if let Some(t) = scene.run.robots.get(i) {
            for q in &t.positions {
                placed.point(view.pt(*q));
            }
        }
    }
    let size = |t: &str, f: f64| (t.chars().count() as f64 * f * 0.62 + 2.0, f * 1.05);
    let mut s = String::new();
    let text = |s: &mut String, (x, y): (f64, f64), f: f64, fill: &str, t: &str| {
        let _ = writeln!(
            s,
            "<text class=\"label\" x=\"{}\" y=\"{}\" font-size=\"{}\" text-anchor=\"middle\" fill=\"{fill}\" font-weight=\"bold\">{}</text>",
            n(x),
            n(y),
            n(f),
            esc(t)
        );
    };
    for (i, robot) in sc.robots.iter().enumerate() {
        let col = style::robot_color(i, count).hex();
        let pts = scene
            .paths
            .get(i)
            .map(|p| p.points.as_slice())
            .unwrap_or(&[]);
        let away = |d: (f64, f64)| (-d.0, -d.1);
        let t = format!("S{}", short(&robot.name));
        let at = view.pt(robot.start);
        if let Some(p) = placed.place(at, away(heading(view, pts)), r + 2.0, size(&t, font), false)
        {
            text(&mut s, p, font, &col, &t);
        }
        let back: Vec<Point> = pts.iter().rev().copied().collect();
        let t = format!("G{}", short(&robot.name));
        let at = view.pt(robot.goal);
        if let Some(p) = placed.place(
            at,
            away(heading(view, &back)),
            r + 2.0,
            size(&t, font),
            false,
        ) {
            text(&mut s, p, font, &col, &t);
        }
    }
    let ink = style::INK.hex();
    for p in scene.paths {
        if let Some(ss) = p.stuck_at {
            let f = font * 0.8;
            if let Some(q) =
                placed.place(view.pt(ss), (1.0, -1.0), r * 0.9 + 1.0, size("SS", f), true)
            {
                text(&mut s, q, f, &ink, "SS");
            }
        }
    }
    s
}

/// `R7` is labelled `S7` and `G7` as in the paper; any other name is kept whole (`S a12`).
fn short(name: &str) -> String {
    match name.strip_prefix('R') {
        Some(d) if !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()) => d.to_string(),
        _ => format!(" {name}"),
    }
}

fn legend(x: f64, y: f64, view: &View) -> String {
    let w = style::stroke(view.scale).max(1.2);
    let ink = style::INK.hex();
    let demo = style::robot_color(0, 1).hex();
    let dark = style::robot_color(0, 1).mix(Rgb(0, 0, 0), 0.25).hex();
    let rows: Vec<(String, &str)> = vec![
        (
            format!("<rect x=\"0\" y=\"-6\" width=\"28\" height=\"12\" fill=\"none\" stroke=\"{ink}\" stroke-width=\"1.5\"/>"),
            "workspace boundary",
        ),
        (
            format!("<rect x=\"4\" y=\"-6\" width=\"20\" height=\"12\" fill=\"{}\" stroke=\"{ink}\" stroke-width=\"0.8\"/>", style::OBSTACLE.hex()),
            "static obstacle (as written)",
        ),
        (
            format!("<circle cx=\"14\" cy=\"0\" r=\"7\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.2\" stroke-dasharray=\"4 3\"/>", style::PLANNING.hex()),
            "planning circle (spherical)",
        ),
        (
            format!("<path d=\"M0 0H28\" stroke=\"{demo}\" stroke-opacity=\"0.55\" stroke-width=\"{}\"/>", n(w * 2.0)),
            "offline path: APF",
        ),
        (
            format!("<path d=\"M0 0H28\" stroke=\"{demo}\" stroke-opacity=\"0.7\" stroke-width=\"{}\" stroke-dasharray=\"{} {}\"/>", n(w * 2.0), n(w * 3.0), n(w * 2.5)),
            "offline path: A* + B-spline",
        ),
        (
            format!("<path d=\"M0 0H28\" stroke=\"{dark}\" stroke-width=\"{}\"/>", n(w * 0.6)),
            "path driven (online)",
        ),
        (
            format!("<circle cx=\"14\" cy=\"0\" r=\"5\" fill=\"{demo}\" stroke=\"#ffffff\"/>"),
            "S: start",
        ),
        (
            format!("<rect x=\"9\" y=\"-5\" width=\"10\" height=\"10\" fill=\"#ffffff\" stroke=\"{demo}\" stroke-width=\"1.8\"/>"),
            "G: goal",
        ),
        (
            format!("<path d=\"M10 -4L18 4M10 4L18 -4\" stroke=\"{ink}\" stroke-width=\"1.5\"/>"),
            "SS: APF local minimum",
        ),
        (
            format!("<rect x=\"9\" y=\"-5\" width=\"10\" height=\"10\" fill=\"{b}\" fill-opacity=\"0.35\" stroke=\"{b}\"/><path d=\"M20 0H28\" stroke=\"{b}\" stroke-dasharray=\"1 2\"/>", b = style::BLOCK.hex()),
            "moving block (step 0, track)",
        ),
    ];
    let mut s = format!(
        "<g id=\"legend\" transform=\"translate({} {})\">\n",
        n(x),
        n(y)
    );
    for (k, (glyph, label)) in rows.iter().enumerate() {
        let ty = 10.0 + k as f64 * 22.0;
        let _ = writeln!(
            s,
            "<g class=\"legend-item\" transform=\"translate(0 {})\">{glyph}<text x=\"36\" y=\"4\" font-size=\"11\" fill=\"{ink}\">{}</text></g>",
            n(ty),
            esc(label)
        );
    }
    s.push_str("</g>\n");
    s
}
