//! Colours, stroke widths and marker sizes shared by every figure.

use catswarm_core::run::Mode;

/// An opaque colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// `#rrggbb`.
    pub fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }

    /// This colour mixed with `other`: `t = 0` is `self`, `t = 1` is `other`.
    pub fn mix(self, other: Rgb, t: f64) -> Rgb {
        let m = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * t).round() as u8;
        Rgb(m(self.0, other.0), m(self.1, other.1), m(self.2, other.2))
    }
}

pub const BACKGROUND: Rgb = Rgb(255, 255, 255);
pub const INK: Rgb = Rgb(34, 34, 34);
pub const MUTED: Rgb = Rgb(110, 110, 110);
/// Static obstacles as written, and blocked map cells.
pub const OBSTACLE: Rgb = Rgb(120, 124, 130);
/// The planning circles of the spherical workspace.
pub const PLANNING: Rgb = Rgb(150, 150, 150);
pub const BLOCK: Rgb = Rgb(140, 70, 20);
pub const VIOLATION: Rgb = Rgb(220, 0, 40);
pub const TRAIL: Rgb = Rgb(175, 175, 175);
/// Where the potential is infinite (on an obstacle).
pub const FIELD_OBSTACLE: Rgb = Rgb(70, 70, 74);

/// Twelve colours that stay apart from one another (the paper's robots count), then hues
/// spread by the golden angle.
const ROBOTS: [Rgb; 12] = [
    Rgb(31, 119, 180),
    Rgb(255, 127, 14),
    Rgb(44, 160, 44),
    Rgb(214, 39, 40),
    Rgb(148, 103, 189),
    Rgb(140, 86, 75),
    Rgb(227, 119, 194),
    Rgb(100, 100, 100),
    Rgb(188, 189, 34),
    Rgb(23, 190, 207),
    Rgb(0, 0, 128),
    Rgb(128, 0, 64),
];

/// Robot `i`'s colour among `n`.
pub fn robot_color(i: usize, n: usize) -> Rgb {
    if n <= ROBOTS.len() {
        return ROBOTS[i];
    }
    let h = (i as f64 * 0.618_033_988_75).fract();
    hsl(h, 0.65, 0.45)
}

fn hsl(h: f64, s: f64, l: f64) -> Rgb {
    let c = (1.0 - (2.0 * l - 1.0).abs()) * s;
    let hp = h * 6.0;
    let x = c * (1.0 - (hp % 2.0 - 1.0).abs());
    let (r, g, b) = match hp as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = l - c / 2.0;
    let u = |v: f64| ((v + m) * 255.0).round().clamp(0.0, 255.0) as u8;
    Rgb(u(r), u(g), u(b))
}

/// The modes a replay shows, in legend order.
pub const MODES: [Mode; 5] = [
    Mode::Path,
    Mode::Seek,
    Mode::Track,
    Mode::Wait,
    Mode::Arrived,
];

/// A robot's colour in a replay, by how it got to its position.
pub fn mode_color(m: Mode) -> Rgb {
    match m {
        Mode::Start | Mode::Path => Rgb(31, 119, 180),
        Mode::Seek => Rgb(255, 127, 14),
        Mode::Track => Rgb(44, 160, 44),
        Mode::Wait => Rgb(214, 39, 40),
        Mode::Arrived => Rgb(148, 103, 189),
    }
}

/// The code of a mode in packed data (the index into [`MODES`]; `Start` shares `Path`'s colour
/// but keeps its own code, 5).
pub fn mode_code(m: Mode) -> u8 {
    match m {
        Mode::Path => 0,
        Mode::Seek => 1,
        Mode::Track => 2,
        Mode::Wait => 3,
        Mode::Arrived => 4,
        Mode::Start => 5,
    }
}

/// Viridis, sampled at 9 stops (matplotlib's), for the potential's heat map.
const VIRIDIS: [Rgb; 9] = [
    Rgb(68, 1, 84),
    Rgb(71, 45, 123),
    Rgb(59, 82, 139),
    Rgb(44, 114, 142),
    Rgb(33, 145, 140),
    Rgb(40, 174, 128),
    Rgb(94, 201, 98),
    Rgb(173, 220, 48),
    Rgb(253, 231, 37),
];

/// The heat map's colour at `t` in `[0, 1]`.
pub fn colormap(t: f64) -> Rgb {
    let t = t.clamp(0.0, 1.0) * (VIRIDIS.len() - 1) as f64;
    let k = (t.floor() as usize).min(VIRIDIS.len() - 2);
    VIRIDIS[k].mix(VIRIDIS[k + 1], t - k as f64)
}

/// Width of a path's stroke, in pixels, at `scale` pixels per world unit.
pub fn stroke(scale: f64) -> f64 {
    (0.12 * scale).clamp(0.5, 2.4)
}

/// Radius of a robot's marker, in pixels: a little under half the separation, so that robots
/// at the separation never overlap, but never too small to see.
pub fn robot_radius(scale: f64, separation: f64) -> f64 {
    let sep = if separation > 0.0 { separation } else { 1.0 };
    (0.4 * sep * scale).clamp(1.5, 9.0)
}
