//! `blocks.svg`: what the moving blocks cost, against their number. Three panels: the success
//! rate, the verifier's violations per instance (among blocks, robot–block collisions: PIBT keeps
//! robots apart by construction) and the sum of costs over the lower bound (median of the solved
//! instances); one line per map, robot count and variant (colour per map and robot count, dash
//! per variant). Written by `catswarm bench` when a suite varies the number of blocks.

use catswarm_core::bench::{median, Row, Status};

use crate::scaling::{
    axis_top, close, nice_step, open, panel, rate_ticks, Series, COLOURS, DASHES, GAP, LEFT,
    PANEL_W,
};

/// The values one instance group gives at one number of blocks.
struct Point3 {
    blocks: f64,
    rate: f64,
    violations: f64,
    ratio: Option<f64>,
}

/// A line's label and its points, in the rows' order of first appearance.
type Line = (String, usize, usize, Vec<Point3>);

fn lines(rows: &[Row]) -> Vec<Line> {
    let mut keys: Vec<String> = Vec::new();
    let mut variants: Vec<String> = Vec::new();
    let mut out: Vec<Line> = Vec::new();
    for r in rows {
        let i = &r.instance;
        let key = format!("{}, {} robots", i.map, i.robots);
        let variant = format!(
            "{} moves, sep {}, {}",
            i.moves,
            i.separation,
            i.method.as_str()
        );
        let k = index_of(&mut keys, key.clone());
        let v = index_of(&mut variants, variant.clone());
        let label = format!("{key}, {variant}");
        let at = match out.iter().position(|l| l.0 == label) {
            Some(at) => at,
            None => {
                out.push((label, k, v, Vec::new()));
                out.len() - 1
            }
        };
        let line = &mut out[at].3;
        let b = i.blocks as f64;
        if !line.iter().any(|p| p.blocks == b) {
            let group: Vec<&Row> = rows
                .iter()
                .filter(|x| {
                    let j = &x.instance;
                    j.map == i.map
                        && j.robots == i.robots
                        && j.moves == i.moves
                        && j.separation == i.separation
                        && j.method == i.method
                        && j.blocks == i.blocks
                })
                .collect();
            let n = group.len() as f64;
            let solved = group.iter().filter(|x| x.status == Status::Solved).count();
            line.push(Point3 {
                blocks: b,
                rate: 100.0 * solved as f64 / n,
                violations: group.iter().map(|x| x.violations as f64).sum::<f64>() / n,
                ratio: median(group.iter().filter_map(|x| x.soc_ratio()).collect()),
            });
        }
    }
    for l in &mut out {
        l.3.sort_by(|a, b| a.blocks.total_cmp(&b.blocks));
    }
    out
}

fn index_of(list: &mut Vec<String>, s: String) -> usize {
    list.iter().position(|x| *x == s).unwrap_or_else(|| {
        list.push(s);
        list.len() - 1
    })
}

/// `blocks.svg`, or `None` when no line has two numbers of blocks (the suite does not vary
/// them).
pub fn blocks_svg(rows: &[Row]) -> Option<String> {
    let all = lines(rows);
    if !all.iter().any(|l| l.3.len() >= 2) {
        return None;
    }
    let series = |pick: fn(&Point3) -> Option<f64>| -> Vec<Series> {
        all.iter()
            .map(|(label, k, v, pts)| Series {
                label: label.clone(),
                colour: COLOURS[k % COLOURS.len()],
                dash: DASHES[v % DASHES.len()],
                points: pts
                    .iter()
                    .filter_map(|p| pick(p).map(|y| (p.blocks, y, y)))
                    .collect(),
            })
            .collect()
    };
    let rate = series(|p| Some(p.rate));
    let viol = series(|p| Some(p.violations));
    let ratio = series(|p| p.ratio);
    let xmax = all
        .iter()
        .flat_map(|l| l.3.iter().map(|p| p.blocks))
        .fold(1.0f64, f64::max);
    let xmax = axis_top(xmax);
    let ticks = |hi: f64, unit: &str| -> (f64, Vec<(f64, String)>) {
        let step = nice_step(hi.max(1e-9), 4.0);
        let top = step * (hi.max(1e-9) / step).ceil();
        let n = (top / step).round() as usize;
        let t = (0..=n)
            .map(|k| {
                let v = step * k as f64;
                (v, format!("{}{unit}", trim(v)))
            })
            .collect();
        (top, t)
    };
    let rate_ticks = rate_ticks();
    let vmax = viol
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .fold(1.0, f64::max);
    let (vtop, viol_ticks) = ticks(vmax, "");
    let rmax = ratio
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .fold(1.0, f64::max);
    let (rtop, ratio_ticks) = ticks(rmax, "");
    let per = PANEL_W + GAP;
    let mut s = open(3.0 * per - GAP + LEFT + 24.0, all.len(), 3);
    let x = "moving blocks";
    let p1 = |p: &(f64, f64, f64)| p.1;
    panel(
        &mut s,
        0.0,
        "success rate (every robot home, no violation)",
        "solved",
        xmax,
        &rate_ticks,
        &|v| v / 100.0,
        &rate,
        p1,
        x,
    );
    panel(
        &mut s,
        per,
        "violations per instance (mean)",
        "violations",
        xmax,
        &viol_ticks,
        &move |v| v / vtop,
        &viol,
        p1,
        x,
    );
    panel(
        &mut s,
        2.0 * per,
        "SoC / LB (median, solved)",
        "SoC / LB",
        xmax,
        &ratio_ticks,
        &move |v| v / rtop,
        &ratio,
        p1,
        x,
    );
    Some(close(s, &rate, 3))
}

/// A tick's number without trailing zeros.
fn trim(v: f64) -> String {
    let t = format!("{v:.2}");
    t.trim_end_matches('0').trim_end_matches('.').to_string()
}
