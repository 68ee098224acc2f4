//! The total potential of eq. 4 for one robot's goal, sampled for figures (the paper's Figure 2),
//! and `field.svg`: the potential as a heat map (log scale, clipped so that the repulsive spikes
//! do not wash out the attractive bowl) under the force of eq. 8 on a sparse lattice.

use std::fmt::Write;

use catswarm_core::geometry::Point;
use catswarm_core::offline::apf;
use catswarm_core::scenario::Boundary;
use catswarm_core::{Scenario, Workspace};

use crate::encode::base64;
use crate::layers;
use crate::style::{self, Rgb};
use crate::svg::{self, esc, n};
use crate::transform::{bounds, View};
use crate::Scene;

/// Samples along the longer side of a workspace that is not a map.
const SAMPLES: f64 = 200.0;
/// At most this many map cells per side are sampled (larger maps are sampled every k-th cell).
const MAX_MAP_SAMPLES: f64 = 256.0;
/// Arrows along the longer side.
const ARROWS: f64 = 22.0;
/// The colour levels of [`Field::level`]: `0..=TOP` the colour scale.
pub const TOP: u8 = 252;
/// [`Field::level`] of a sample on an obstacle (infinite potential).
pub const OBSTACLE: u8 = 254;
/// [`Field::level`] of a sample outside the workspace.
pub const OUTSIDE: u8 = 255;

/// The sampled potential for one robot's goal.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// The robot whose goal it is.
    pub robot: usize,
    pub nx: usize,
    pub ny: usize,
    /// World position of the sample grid's lower-left corner; sample `(i, j)` covers the square
    /// `origin + [i, i + 1] × [j, j + 1] · step`.
    pub origin: Point,
    pub step: f64,
    /// Eq. 4 per sample, row-major (`j * nx + i`, `j` along +y): infinite on an obstacle, NaN
    /// outside the workspace.
    pub values: Vec<f64>,
    /// The smallest potential in the free space.
    pub lo: f64,
    /// Where the colour scale saturates: the largest attractive potential (eq. 1) in the free
    /// space, so that only repulsion near obstacles goes beyond.
    pub hi: f64,
    /// Lattice points with the unit direction of the force there (eq. 8).
    pub arrows: Vec<(Point, Point)>,
}

impl Field {
    /// Samples eq. 4 for the goal of robot `robot`.
    pub fn new(sc: &Scenario, ws: &Workspace, robot: usize) -> Field {
        let goal = sc.robots[robot].goal;
        let (min, max) = bounds(&sc.world);
        let ext = max - min;
        let on_map = sc.world.boundary == Boundary::Map;
        let step = if on_map {
            (ext.x.max(ext.y) / MAX_MAP_SAMPLES).ceil().max(1.0)
        } else {
            ext.x.max(ext.y) / SAMPLES
        };
        let nx = ((ext.x / step).ceil() as usize).max(1);
        let ny = ((ext.y / step).ceil() as usize).max(1);
        let mut values = Vec::with_capacity(nx * ny);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for j in 0..ny {
            for i in 0..nx {
                let mut p = min + Point::new(i as f64 + 0.5, j as f64 + 0.5) * step;
                if on_map {
                    p = p.round();
                }
                let u = if !sc.world.inside(p) {
                    f64::NAN
                } else if !ws.point_free(p) {
                    f64::INFINITY
                } else {
                    let u = apf::total_potential(ws, p, goal, &sc.apf);
                    if u.is_finite() {
                        lo = lo.min(u);
                        hi = hi.max(apf::attractive_potential(p, goal, &sc.apf));
                    }
                    u
                };
                values.push(u);
            }
        }
        if !lo.is_finite() {
            (lo, hi) = (0.0, 1.0);
        }
        if hi <= lo {
            hi = lo + 1.0;
        }
        let spacing = ext.x.max(ext.y) / ARROWS;
        let mut arrows = Vec::new();
        let (ax, ay) = (
            (ext.x / spacing).floor() as usize,
            (ext.y / spacing).floor() as usize,
        );
        for j in 0..ay {
            for i in 0..ax {
                let p = min + Point::new(i as f64 + 0.5, j as f64 + 0.5) * spacing;
                if !ws.point_free(p) {
                    continue;
                }
                let f = apf::force(ws, p, goal, &sc.apf);
                let l = f.length();
                if l.is_finite() && l > 1e-9 {
                    arrows.push((p, f / l));
                }
            }
        }
        Field {
            robot,
            nx,
            ny,
            origin: min,
            step,
            values,
            lo,
            hi,
            arrows,
        }
    }

    /// Where `u` sits on the colour scale, in `[0, 1]` (log scale from `lo`, clipped at `hi`).
    pub fn scale(&self, u: f64) -> f64 {
        ((1.0 + (u - self.lo).max(0.0)).ln() / (1.0 + self.hi - self.lo).ln()).clamp(0.0, 1.0)
    }

    /// Sample `k`'s level: `0..=TOP` on the colour scale, [`OBSTACLE`] or [`OUTSIDE`].
    pub fn level(&self, k: usize) -> u8 {
        let u = self.values[k];
        if u.is_nan() {
            OUTSIDE
        } else if u.is_infinite() {
            OBSTACLE
        } else {
            (self.scale(u) * TOP as f64).round() as u8
        }
    }

    /// The level of the sample that covers world point `p`, if one does.
    pub fn level_at(&self, p: Point) -> Option<u8> {
        let q = (p - self.origin) / self.step;
        let (i, j) = (q.x.floor(), q.y.floor());
        if i < 0.0 || j < 0.0 || i as usize >= self.nx || j as usize >= self.ny {
            return None;
        }
        Some(self.level(j as usize * self.nx + i as usize))
    }

    /// The colour of a level, `None` for a sample outside the workspace.
    pub fn color(level: u8) -> Option<Rgb> {
        match level {
            OUTSIDE => None,
            OBSTACLE => Some(style::FIELD_OBSTACLE),
            l => Some(style::colormap(l as f64 / TOP as f64)),
        }
    }

    /// The heat map as a PNG, row 0 at the top of the figure.
    pub fn png(&self, y_down: bool) -> Vec<u8> {
        let mut pm = tiny_skia::Pixmap::new(self.nx as u32, self.ny as u32)
            .expect("a field has at least one sample");
        let data = pm.data_mut();
        for r in 0..self.ny {
            let j = if y_down { r } else { self.ny - 1 - r };
            for i in 0..self.nx {
                let o = (r * self.nx + i) * 4;
                if let Some(c) = Field::color(self.level(j * self.nx + i)) {
                    data[o..o + 4].copy_from_slice(&[c.0, c.1, c.2, 255]);
                }
            }
        }
        pm.encode_png().expect("PNG encoding of a pixmap in memory")
    }
}

const PLOT: f64 = 600.0;
const MARGIN: f64 = 20.0;
const TITLE: f64 = 44.0;
const BAR: f64 = 170.0;

/// `field.svg`.
pub fn svg(scene: &Scene<'_>, field: &Field) -> String {
    let sc = scene.scenario;
    let robot = &sc.robots[field.robot];
    let view = View::new(&sc.world, PLOT, MARGIN, TITLE);
    let (w, h) = (
        MARGIN * 3.0 + view.width() + BAR,
        TITLE + view.height() + MARGIN,
    );
    let mut s = svg::open(
        w,
        h,
        &format!("{}: potential field for {}", sc.name, robot.name),
    );
    s.push_str(&svg::text(
        MARGIN,
        20.0,
        15.0,
        "start",
        &style::INK.hex(),
        &format!(
            "{}: total potential U (eq. 4) for the goal of {}",
            sc.name, robot.name
        ),
    ));
    s.push_str(&svg::text(
        MARGIN,
        36.0,
        11.0,
        "start",
        &style::MUTED.hex(),
        &format!(
            "ζ = {}, d*goal = {}, η = {}, Q* = {}; arrows: direction of the force −∇U (eq. 8)",
            sc.apf.zeta, sc.apf.d_goal, sc.apf.eta, sc.apf.q_star
        ),
    ));
    // The heat map.
    let far = field.origin + Point::new(field.nx as f64, field.ny as f64) * field.step;
    let (x, y) = view.corner(field.origin, far);
    let pixelated = if view.y_down {
        " style=\"image-rendering:pixelated\""
    } else {
        ""
    };
    let _ = writeln!(
        s,
        "<image id=\"heatmap\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" preserveAspectRatio=\"none\"{pixelated} href=\"data:image/png;base64,{}\"/>",
        n(x),
        n(y),
        n(view.len(far.x - field.origin.x)),
        n(view.len(far.y - field.origin.y)),
        base64(&field.png(view.y_down))
    );
    s.push_str(&layers::map_cells(&sc.world, &view, style::FIELD_OBSTACLE));
    s.push_str(&layers::obstacles(
        &sc.world,
        &view,
        "none",
        &Rgb(235, 235, 235).hex(),
    ));
    s.push_str(&layers::planning(scene.workspace, &view));
    s.push_str(&layers::boundary(&sc.world, &view, "none"));
    s.push_str(&arrows(field, &view));
    // The robot's start and goal.
    let r = style::robot_radius(view.scale, sc.sim.robot_separation).max(4.0);
    let (sx, sy) = view.pt(robot.start);
    let (gx, gy) = view.pt(robot.goal);
    let _ = writeln!(
        s,
        "<circle class=\"start\" cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"#ffffff\" stroke=\"#000000\" stroke-width=\"1.5\"/>",
        n(sx),
        n(sy),
        n(r)
    );
    let _ = writeln!(
        s,
        "<rect class=\"goal\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#ff3060\" stroke=\"#ffffff\" stroke-width=\"1.5\"/>",
        n(gx - r),
        n(gy - r),
        n(2.0 * r),
        n(2.0 * r)
    );
    let name = esc(&robot.name);
    for (x, y, t) in [(sx, sy, "S"), (gx, gy, "G")] {
        let _ = writeln!(
            s,
            "<text class=\"label\" x=\"{}\" y=\"{}\" font-size=\"12\" font-weight=\"bold\" fill=\"#ffffff\" stroke=\"#000000\" stroke-width=\"2.5\" paint-order=\"stroke\">{t} {name}</text>",
            n(x + r + 3.0),
            n(y - r - 2.0)
        );
    }
    s.push_str(&colorbar(
        field,
        MARGIN * 2.0 + view.width() + MARGIN,
        TITLE,
        view.height(),
    ));
    s.push_str("</svg>\n");
    s
}

/// The force's direction on the lattice: white arrows over a dark halo on the dark end of the
/// scale, dark arrows over a light halo on the bright end.
fn arrows(field: &Field, view: &View) -> String {
    let len = PLOT / ARROWS * 0.62;
    let head = len * 0.32;
    let (mut light, mut dark) = (String::new(), String::new());
    for &(p, u) in &field.arrows {
        let (cx, cy) = view.pt(p);
        // Pixel direction: y flips unless the view is y-down.
        let (ux, uy) = (u.x, if view.y_down { u.y } else { -u.y });
        let (tx, ty) = (cx - ux * len / 2.0, cy - uy * len / 2.0);
        let (hx, hy) = (cx + ux * len / 2.0, cy + uy * len / 2.0);
        // The head's two barbs, 28° off the shaft.
        let (c, s) = (0.883, 0.469);
        let (b1x, b1y) = (-ux * c + uy * s, -uy * c - ux * s);
        let (b2x, b2y) = (-ux * c - uy * s, -uy * c + ux * s);
        let bright = field
            .level_at(p)
            .is_some_and(|l| l > (TOP as f64 * 0.6) as u8 && l <= TOP);
        let d = if bright { &mut dark } else { &mut light };
        let _ = write!(
            d,
            "M{} {}L{} {}M{} {}L{} {}L{} {}",
            n(tx),
            n(ty),
            n(hx),
            n(hy),
            n(hx + b1x * head),
            n(hy + b1y * head),
            n(hx),
            n(hy),
            n(hx + b2x * head),
            n(hy + b2y * head)
        );
    }
    format!(
        "<g id=\"arrows\" fill=\"none\" stroke-linecap=\"round\" stroke-linejoin=\"round\">\n\
         <path stroke=\"#000000\" stroke-opacity=\"0.45\" stroke-width=\"2.6\" d=\"{light}\"/>\n\
         <path class=\"force\" stroke=\"#ffffff\" stroke-width=\"1.1\" d=\"{light}\"/>\n\
         <path stroke=\"#ffffff\" stroke-opacity=\"0.5\" stroke-width=\"2.6\" d=\"{dark}\"/>\n\
         <path class=\"force\" stroke=\"#202020\" stroke-width=\"1.1\" d=\"{dark}\"/>\n</g>\n"
    )
}

/// A potential for a tick label.
fn fmt_u(u: f64) -> String {
    if u.abs() >= 10.0 {
        format!("{}", u.round())
    } else {
        format!("{:.1}", u)
    }
}

/// The colour scale: a vertical bar with ticks in U, and the obstacle and outside swatches.
fn colorbar(field: &Field, x: f64, y: f64, height: f64) -> String {
    let bar_h = (height * 0.7).max(120.0);
    let ink = style::INK.hex();
    let mut s = String::from("<g id=\"legend\">\n<defs><linearGradient id=\"scale\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">");
    for k in 0..=16 {
        let t = k as f64 / 16.0;
        let _ = write!(
            s,
            "<stop offset=\"{}\" stop-color=\"{}\"/>",
            n(t),
            style::colormap(t).hex()
        );
    }
    s.push_str("</linearGradient></defs>\n");
    s.push_str(&svg::text(x, y + 8.0, 12.0, "start", &ink, "U (log scale)"));
    let top = y + 20.0;
    let _ = writeln!(
        s,
        "<rect id=\"colorbar\" x=\"{}\" y=\"{}\" width=\"18\" height=\"{}\" fill=\"url(#scale)\" stroke=\"{ink}\" stroke-width=\"0.8\"/>",
        n(x),
        n(top),
        n(bar_h)
    );
    let mut ticks = vec![field.lo];
    let mut v = 1.0;
    while v < field.hi {
        for m in [1.0, 2.0, 5.0] {
            let u = v * m;
            if u > field.lo && u < field.hi {
                ticks.push(u);
            }
        }
        v *= 10.0;
    }
    ticks.push(field.hi);
    let mut last = f64::INFINITY;
    let count = ticks.len();
    for (k, u) in ticks.into_iter().enumerate() {
        let ty = top + bar_h * (1.0 - field.scale(u));
        let is_end = k == 0 || k + 1 == count;
        if !is_end && ((last - ty).abs() < 14.0 || (ty - top).abs() < 14.0) {
            continue;
        }
        last = ty;
        let label = if k + 1 == count {
            format!("≥ {}", fmt_u(u))
        } else {
            fmt_u(u)
        };
        let _ = writeln!(
            s,
            "<path d=\"M{} {}h5\" stroke=\"{ink}\"/>",
            n(x + 18.0),
            n(ty)
        );
        s.push_str(&svg::text(x + 26.0, ty + 4.0, 10.0, "start", &ink, &label));
    }
    let sy = top + bar_h + 24.0;
    let _ = writeln!(
        s,
        "<rect x=\"{}\" y=\"{}\" width=\"18\" height=\"12\" fill=\"{}\" stroke=\"{ink}\" stroke-width=\"0.8\"/>",
        n(x),
        n(sy),
        style::FIELD_OBSTACLE.hex()
    );
    s.push_str(&svg::text(
        x + 26.0,
        sy + 10.0,
        10.0,
        "start",
        &ink,
        "obstacle: U = ∞",
    ));
    s.push_str(&svg::text(
        x,
        sy + 34.0,
        9.5,
        "start",
        &style::MUTED.hex(),
        "colours saturate at the",
    ));
    s.push_str(&svg::text(
        x,
        sy + 46.0,
        9.5,
        "start",
        &style::MUTED.hex(),
        "largest attraction (eq. 1);",
    ));
    s.push_str(&svg::text(
        x,
        sy + 58.0,
        9.5,
        "start",
        &style::MUTED.hex(),
        "beyond is repulsion (eq. 2)",
    ));
    s.push_str("</g>\n");
    s
}
