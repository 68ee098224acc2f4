//! `scaling.svg`, written by hand: runtime and success rate against the number of robots, one
//! line per map (colour), one dash pattern per variant (move rule, blocks).

use std::fmt::Write;

use catswarm_core::bench::{groups, median, Row, Separation, Status};
use catswarm_core::scenario::Method;

pub(crate) const PANEL_W: f64 = 420.0;
pub(crate) const PANEL_H: f64 = 280.0;
pub(crate) const LEFT: f64 = 64.0;
pub(crate) const TOP: f64 = 40.0;
pub(crate) const GAP: f64 = 90.0;
pub(crate) const COLOURS: [&str; 8] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf",
];
pub(crate) const DASHES: [&str; 4] = ["", "6 3", "2 3", "8 3 2 3"];

/// One line: a map and a variant, with (robots, median seconds, success %) per robot count (in
/// `blocks.svg`: (blocks, value, value) per panel).
pub(crate) struct Series {
    pub label: String,
    pub colour: &'static str,
    pub dash: &'static str,
    pub points: Vec<(f64, f64, f64)>,
}

/// A "nice" step (1, 2 or 5 times a power of ten) for about `n` ticks over `span`.
pub(crate) fn nice_step(span: f64, n: f64) -> f64 {
    let raw = (span / n).max(1e-12);
    let p = 10f64.powf(raw.log10().floor());
    let f = raw / p;
    p * if f <= 1.0 {
        1.0
    } else if f <= 2.0 {
        2.0
    } else if f <= 5.0 {
        5.0
    } else {
        10.0
    }
}

pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn series(rows: &[Row]) -> Vec<Series> {
    let mut maps: Vec<String> = Vec::new();
    let mut variants: Vec<(u8, Method, Separation, usize)> = Vec::new();
    let mut out: Vec<Series> = Vec::new();
    for ((map, moves, method, sep, blocks, robots), g) in groups(rows) {
        if !maps.contains(&map) {
            maps.push(map.clone());
        }
        if !variants.contains(&(moves, method, sep, blocks)) {
            variants.push((moves, method, sep, blocks));
        }
        let mi = maps.iter().position(|m| *m == map).unwrap_or(0);
        let vi = variants
            .iter()
            .position(|v| *v == (moves, method, sep, blocks))
            .unwrap_or(0);
        let how = if method == Method::Catswarm {
            String::new()
        } else {
            format!(", {}", method.as_str())
        };
        let label = format!("{map}, {moves} moves, sep {sep}, {blocks} blocks{how}");
        let secs = median(g.iter().map(|r| r.seconds()).collect()).unwrap_or(0.0);
        let ok = g.iter().filter(|r| r.status == Status::Solved).count();
        let rate = 100.0 * ok as f64 / g.len() as f64;
        let point = (robots as f64, secs, rate);
        match out.iter_mut().find(|s| s.label == label) {
            Some(s) => s.points.push(point),
            None => out.push(Series {
                label,
                colour: COLOURS[mi % COLOURS.len()],
                dash: DASHES[vi % DASHES.len()],
                points: vec![point],
            }),
        }
    }
    for s in &mut out {
        s.points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    out
}

/// A panel: axes, ticks, grid, and each series as a polyline with markers. `y` maps a value to
/// the panel's [0, 1] height; `ticks` are (value, label) on the y axis; `xlabel` names the x
/// axis.
#[allow(clippy::too_many_arguments)]
pub(crate) fn panel(
    s: &mut String,
    x0: f64,
    title: &str,
    ylabel: &str,
    xmax: f64,
    ticks: &[(f64, String)],
    y: &dyn Fn(f64) -> f64,
    all: &[Series],
    pick: fn(&(f64, f64, f64)) -> f64,
    xlabel: &str,
) {
    let (left, top) = (x0 + LEFT, TOP);
    let px = |v: f64| left + PANEL_W * v / xmax;
    let py = |v: f64| top + PANEL_H * (1.0 - y(v).clamp(0.0, 1.0));
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="{:.1}" font-size="14" text-anchor="middle">{}</text>"#,
        left + PANEL_W / 2.0,
        top - 16.0,
        esc(title)
    );
    let _ = writeln!(
        s,
        r##"<rect x="{left:.1}" y="{top:.1}" width="{PANEL_W}" height="{PANEL_H}" fill="none" stroke="#444"/>"##
    );
    for (v, label) in ticks {
        let yy = py(*v);
        let _ = writeln!(
            s,
            r##"<line x1="{left:.1}" y1="{yy:.1}" x2="{:.1}" y2="{yy:.1}" stroke="#ddd"/><text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"##,
            left + PANEL_W,
            left - 6.0,
            yy + 4.0,
            esc(label)
        );
    }
    let step = nice_step(xmax, 5.0);
    let mut v = 0.0;
    while v <= xmax + 1e-9 {
        let xx = px(v);
        let _ = writeln!(
            s,
            r##"<line x1="{xx:.1}" y1="{top:.1}" x2="{xx:.1}" y2="{:.1}" stroke="#eee"/><text x="{xx:.1}" y="{:.1}" text-anchor="middle">{v}</text>"##,
            top + PANEL_H,
            top + PANEL_H + 16.0
        );
        v += step;
    }
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
        left + PANEL_W / 2.0,
        top + PANEL_H + 36.0,
        esc(xlabel)
    );
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" transform="rotate(-90 {:.1} {:.1})">{}</text>"#,
        left - 46.0,
        top + PANEL_H / 2.0,
        left - 46.0,
        top + PANEL_H / 2.0,
        esc(ylabel)
    );
    for se in all {
        let pts: Vec<String> = se
            .points
            .iter()
            .map(|p| format!("{:.1},{:.1}", px(p.0), py(pick(p))))
            .collect();
        if pts.len() > 1 {
            let _ = writeln!(
                s,
                r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="2" stroke-dasharray="{}"/>"#,
                pts.join(" "),
                se.colour,
                se.dash
            );
        }
        for p in &se.points {
            let _ = writeln!(
                s,
                r#"<circle cx="{:.1}" cy="{:.1}" r="3" fill="{}"/>"#,
                px(p.0),
                py(pick(p)),
                se.colour
            );
        }
    }
}

/// `scaling.svg`: on the left the median seconds per instance (offline + online, log scale)
/// against the number of robots, on the right the success rate (solved / instances); a legend
/// below names each line.
pub fn scaling_svg(rows: &[Row]) -> String {
    let all = series(rows);
    let xmax = all
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .fold(1.0f64, f64::max);
    let xmax = axis_top(xmax);
    // Log scale over whole decades around the medians.
    let secs: Vec<f64> = all
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1.max(1e-4)))
        .collect();
    let lo = secs.iter().copied().fold(1.0f64, f64::min).log10().floor();
    let hi = secs.iter().copied().fold(1.0f64, f64::max).log10().ceil();
    let hi = if hi <= lo { lo + 1.0 } else { hi };
    let log_y = move |v: f64| (v.max(1e-4).log10() - lo) / (hi - lo);
    let sec_ticks: Vec<(f64, String)> = (lo as i32..=hi as i32)
        .map(|e| {
            let v = 10f64.powi(e);
            let label = if e < 0 {
                format!("{v:.*}", (-e) as usize)
            } else {
                format!("{v:.0}")
            };
            (v, label)
        })
        .collect();
    let rate_ticks = rate_ticks();
    let mut s = open(2.0 * (LEFT + PANEL_W) + GAP - LEFT + 24.0, all.len(), 2);
    panel(
        &mut s,
        0.0,
        "runtime per instance (median, offline + online)",
        "seconds",
        xmax,
        &sec_ticks,
        &log_y,
        &all,
        |p| p.1,
        "robots",
    );
    panel(
        &mut s,
        LEFT + PANEL_W + GAP - LEFT,
        "success rate (every robot arrived, no violation)",
        "solved",
        xmax,
        &rate_ticks,
        &|v| v / 100.0,
        &all,
        |p| p.2,
        "robots",
    );
    close(s, &all, 2)
}

/// A figure's opening: an SVG `width` wide on white, tall enough for one row of panels and a
/// legend of `entries` lines in `columns` (see [`close`]).
pub(crate) fn open(width: f64, entries: usize, columns: usize) -> String {
    let height = TOP + PANEL_H + 60.0 + 18.0 * entries.div_ceil(columns) as f64 + 10.0;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="sans-serif" font-size="12">"#
    );
    s.push_str("<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n");
    s
}

/// A figure's end: the legend under the panels, `columns` lines a row, one panel apart, and the
/// closing tag.
pub(crate) fn close(mut s: String, series: &[Series], columns: usize) -> String {
    let ly = TOP + PANEL_H + 60.0;
    for (k, se) in series.iter().enumerate() {
        let x = LEFT + (k % columns) as f64 * (PANEL_W + GAP);
        let y = ly + 18.0 * (k / columns) as f64;
        let _ = writeln!(
            s,
            r#"<line x1="{x:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="{}" stroke-width="2" stroke-dasharray="{}"/><text x="{:.1}" y="{:.1}">{}</text>"#,
            x + 28.0,
            se.colour,
            se.dash,
            x + 34.0,
            y + 4.0,
            esc(&se.label)
        );
    }
    s.push_str("</svg>\n");
    s
}

/// The success-rate axis: 0 to 100% by 20.
pub(crate) fn rate_ticks() -> Vec<(f64, String)> {
    (0..=5)
        .map(|k| (20.0 * k as f64, format!("{}%", 20 * k)))
        .collect()
}

/// `x` rounded up to a whole number of the step [`nice_step`] picks for five ticks.
pub(crate) fn axis_top(x: f64) -> f64 {
    nice_step(x, 5.0) * (x / nice_step(x, 5.0)).ceil()
}
