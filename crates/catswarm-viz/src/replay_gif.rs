//! `replay.gif`, the paper's Figure 7: the online phase step by step, each robot coloured by its
//! mode, the moving blocks, short trails, the step number. Long runs are subsampled so that the
//! GIF has at most [`MAX_FRAMES`] frames; each frame after the first stores only the pixels that
//! changed (the rest transparent), which keeps the paper demo far under 2 MB.

use std::collections::HashMap;

use catswarm_core::run::Mode;

use crate::font;
use crate::raster::{self, OUTSIDE};
use crate::style::{self, Rgb};
use crate::transform::View;
use crate::Scene;

/// At most this many frames, whatever the run's length.
pub const MAX_FRAMES: usize = 300;
/// The image's width in pixels.
pub const WIDTH: u32 = 600;
const HEADER: f64 = 26.0;
const FOOTER: f64 = 28.0;
const MARGIN: f64 = 10.0;
/// Trail length, in frames.
const TRAIL: usize = 6;
/// The palette index left transparent in delta frames.
const TRANSPARENT: u8 = 255;

/// `replay.gif`.
pub fn replay_gif(scene: &Scene<'_>) -> Vec<u8> {
    replay_gif_with(scene, &mut |_, _| {})
}

/// The steps shown, in order: every `stride`-th step, and always the last.
pub fn frame_steps(steps: usize) -> Vec<usize> {
    let stride = (steps + 1).div_ceil(MAX_FRAMES).max(1);
    let mut v: Vec<usize> = (0..=steps).step_by(stride).collect();
    if v.last() != Some(&steps) {
        if v.len() >= MAX_FRAMES {
            v.pop();
        }
        v.push(steps);
    }
    v
}

/// `replay.gif`, calling `progress(frames done, frames)` after each frame.
pub fn replay_gif_with(scene: &Scene<'_>, progress: &mut dyn FnMut(usize, usize)) -> Vec<u8> {
    let sc = scene.scenario;
    let run = scene.run;
    let plot = WIDTH as f64 - 2.0 * MARGIN;
    let probe = View::new(&sc.world, plot, MARGIN, HEADER);
    // A tall world is fitted to the width's budget on its longer side.
    let view = View::new(
        &sc.world,
        plot,
        MARGIN + (plot - probe.width()) / 2.0,
        HEADER,
    );
    let height = (HEADER + view.height() + FOOTER).ceil() as u32;
    let still = raster::still_layer(scene, &view, WIDTH, height);
    let palette = Palette::new();
    let r = style::robot_radius(view.scale, sc.sim.robot_separation);
    let outline = r >= 3.0;
    let steps = frame_steps(run.steps);
    let stride = steps.get(1).copied().unwrap_or(1).max(1);
    let delay = if steps.len() > 150 { 6 } else { 10 };

    let mut out = Vec::new();
    {
        let mut enc = gif::Encoder::new(&mut out, WIDTH as u16, height as u16, &palette.rgb)
            .expect("a GIF header in memory");
        enc.set_repeat(gif::Repeat::Infinite)
            .expect("a GIF extension in memory");
        let mut prev: Option<Vec<u8>> = None;
        let mut shown_violations = 0usize;
        for (k, &t) in steps.iter().enumerate() {
            let mut pm = still.clone();
            // Trails: the last few frames' positions.
            let from = t.saturating_sub(TRAIL * stride);
            let trails: Vec<Vec<(f64, f64)>> = run
                .robots
                .iter()
                .map(|tr| {
                    (from..=t.min(tr.positions.len().saturating_sub(1)))
                        .map(|s| view.pt(tr.positions[s]))
                        .collect()
                })
                .collect();
            raster::polylines(&mut pm, &trails, (r * 0.5).max(1.0), style::TRAIL);
            for (b, track) in sc.moving.iter().zip(&run.blocks) {
                if let Some(&c) = track.get(t) {
                    let h = b.size * 0.5;
                    raster::boxed(&mut pm, view.pt(c - h), view.pt(c + h), style::BLOCK, 1.0);
                }
            }
            // Violations found in the steps this frame covers.
            let lo = if k == 0 { 0 } else { steps[k - 1] + 1 };
            for v in &scene.verdict.violations[shown_violations..] {
                if v.step > t {
                    break;
                }
                shown_violations += 1;
                if v.step < lo {
                    continue;
                }
                for name in &v.agents {
                    if let Some(i) = crate::robot_index(sc, name) {
                        let p = run.robots[i].positions[t.min(run.robots[i].positions.len() - 1)];
                        raster::ring(&mut pm, view.pt(p), r * 2.2, 2.0, style::VIOLATION);
                    }
                }
            }
            let names = sc.robots.len() <= crate::paths::MAX_LABELS;
            for tr in &run.robots {
                let s = t.min(tr.positions.len().saturating_sub(1));
                let (p, m) = (
                    tr.positions[s],
                    tr.modes.get(s).copied().unwrap_or(Mode::Wait),
                );
                let c = style::mode_color(m);
                if outline {
                    raster::disc(&mut pm, view.pt(p), r + 0.8, c.mix(Rgb(0, 0, 0), 0.45));
                }
                raster::disc(&mut pm, view.pt(p), r, c);
            }
            let data = pm.data_mut();
            if names {
                for (robot, tr) in sc.robots.iter().zip(&run.robots) {
                    let (x, y) = view.pt(tr.positions[t.min(tr.positions.len() - 1)]);
                    let w = font::text_width(&robot.name, 1) as f64;
                    // Right of the robot, or left of it near the right edge.
                    let x = if x + r + 1.0 + w < WIDTH as f64 - 2.0 {
                        x + r + 1.0
                    } else {
                        x - r - 1.0 - w
                    };
                    let (x, y) = (x.round() as i32, (y - r - 7.0).round().max(0.0) as i32);
                    font::draw(data, WIDTH, x, y, 1, [34, 34, 34], &robot.name);
                }
            }
            let label = format!("STEP {t}/{}", run.steps);
            font::draw(data, WIDTH, 10, 6, 2, [34, 34, 34], &label);
            legend(data, height);
            let name = sc.name.to_ascii_uppercase();
            let nx = WIDTH as i32 - 10 - font::text_width(&name, 2) as i32;
            font::draw(data, WIDTH, nx, 6, 2, [110, 110, 110], &name);
            let cur = palette.index(pm.data());
            write_frame(&mut enc, &cur, prev.as_deref(), height, {
                if k + 1 == steps.len() {
                    250
                } else if k == 0 {
                    60
                } else {
                    delay
                }
            });
            prev = Some(cur);
            progress(k + 1, steps.len());
        }
    }
    out
}

/// The modes' colours and the moving block, along the bottom.
fn legend(data: &mut [u8], height: u32) {
    let y = height as i32 - 21;
    let mut x = 10i32;
    let swatch = |data: &mut [u8], x: &mut i32, c: Rgb, label: &str| {
        for dy in 0..12 {
            for dx in 0..12 {
                let o = (((y + dy) as u32 * WIDTH + (*x + dx) as u32) * 4) as usize;
                data[o..o + 4].copy_from_slice(&[c.0, c.1, c.2, 255]);
            }
        }
        font::draw(
            data,
            WIDTH,
            *x + 17,
            y + 6 - font::HEIGHT as i32,
            2,
            [34, 34, 34],
            label,
        );
        *x += 17 + font::text_width(label, 2) as i32 + 16;
    };
    for m in style::MODES {
        swatch(data, &mut x, style::mode_color(m), m.as_str());
    }
    swatch(data, &mut x, style::BLOCK, "block");
}

fn write_frame(
    enc: &mut gif::Encoder<&mut Vec<u8>>,
    cur: &[u8],
    prev: Option<&[u8]>,
    height: u32,
    delay: u16,
) {
    let w = WIDTH as usize;
    let mut frame = gif::Frame {
        delay,
        dispose: gif::DisposalMethod::Keep,
        ..gif::Frame::default()
    };
    match prev {
        None => {
            frame.width = WIDTH as u16;
            frame.height = height as u16;
            frame.buffer = cur.into();
        }
        Some(prev) => {
            let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
            for (k, (a, b)) in cur.iter().zip(prev).enumerate() {
                if a != b {
                    let (x, y) = (k % w, k / w);
                    x0 = x0.min(x);
                    x1 = x1.max(x);
                    y0 = y0.min(y);
                    y1 = y1.max(y);
                }
            }
            if x0 == usize::MAX {
                (x0, y0, x1, y1) = (0, 0, 0, 0);
            }
            let mut buf = Vec::with_capacity((x1 - x0 + 1) * (y1 - y0 + 1));
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let k = y * w + x;
                    buf.push(if cur[k] == prev[k] {
                        TRANSPARENT
                    } else {
                        cur[k]
                    });
                }
            }
            frame.left = x0 as u16;
            frame.top = y0 as u16;
            frame.width = (x1 - x0 + 1) as u16;
            frame.height = (y1 - y0 + 1) as u16;
            frame.transparent = Some(TRANSPARENT);
            frame.buffer = buf.into();
        }
    }
    enc.write_frame(&frame).expect("a GIF frame in memory");
}

/// A fixed palette of the figure's colours and their blends (for anti-aliased edges), with a
/// 15-bit lookup table to the nearest entry.
struct Palette {
    rgb: Vec<u8>,
    lut: Vec<u8>,
    exact: HashMap<u32, u8>,
}

impl Palette {
    fn new() -> Palette {
        let mut bases = vec![
            style::BACKGROUND,
            style::INK,
            style::MUTED,
            style::OBSTACLE,
            style::PLANNING,
            style::BLOCK,
            style::VIOLATION,
            style::TRAIL,
            OUTSIDE,
        ];
        for m in style::MODES {
            let c = style::mode_color(m);
            bases.push(c);
            bases.push(c.mix(Rgb(0, 0, 0), 0.45));
        }
        let grounds = [style::BACKGROUND, OUTSIDE, style::TRAIL, style::OBSTACLE];
        let mut colors: Vec<Rgb> = Vec::new();
        let mut seen = HashMap::new();
        let mut add = |c: Rgb, colors: &mut Vec<Rgb>| {
            if colors.len() < 255 && seen.insert(c, ()).is_none() {
                colors.push(c);
            }
        };
        for &c in &bases {
            add(c, &mut colors);
        }
        for &c in &bases {
            for &g in &grounds {
                for t in [0.25, 0.5, 0.75] {
                    add(c.mix(g, t), &mut colors);
                }
            }
        }
        let mut rgb = Vec::with_capacity(256 * 3);
        for c in &colors {
            rgb.extend_from_slice(&[c.0, c.1, c.2]);
        }
        rgb.resize(256 * 3, 0);
        let mut lut = vec![0u8; 1 << 15];
        for (k, slot) in lut.iter_mut().enumerate() {
            let q = |s: usize| (((k >> s) & 31) * 255 / 31) as i32;
            let (r, g, b) = (q(10), q(5), q(0));
            let mut best = (i32::MAX, 0u8);
            for (i, c) in colors.iter().enumerate() {
                let d = (r - c.0 as i32).pow(2) + (g - c.1 as i32).pow(2) + (b - c.2 as i32).pow(2);
                if d < best.0 {
                    best = (d, i as u8);
                }
            }
            *slot = best.1;
        }
        let exact = colors
            .iter()
            .enumerate()
            .map(|(i, c)| (u32::from_le_bytes([c.0, c.1, c.2, 0]), i as u8))
            .collect();
        Palette { rgb, lut, exact }
    }

    /// Indexes an opaque RGBA8 image: a palette colour exactly, anything else (anti-aliased
    /// edges) through the lookup table.
    fn index(&self, rgba: &[u8]) -> Vec<u8> {
        let mut last = (u32::MAX, 0u8);
        rgba.chunks_exact(4)
            .map(|p| {
                let key = u32::from_le_bytes([p[0], p[1], p[2], 0]);
                if key != last.0 {
                    let i = self.exact.get(&key).copied().unwrap_or_else(|| {
                        let k = ((p[0] as usize >> 3) << 10)
                            | ((p[1] as usize >> 3) << 5)
                            | (p[2] as usize >> 3);
                        self.lut[k]
                    });
                    last = (key, i);
                }
                last.1
            })
            .collect()
    }
}
