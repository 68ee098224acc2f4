//! Greedy label placement for `paths.svg`: each label tries eight spots around its marker, its
//! preferred side first, and takes the first that covers no marker and no label placed before
//! it, passing over as few path points as it can.

/// A pixel box `(x0, y0, x1, y1)`.
type Box2 = (f64, f64, f64, f64);

fn overlaps(a: Box2, b: Box2) -> bool {
    a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
}

/// Placed labels, the markers they must not cover and the path points they should avoid.
#[derive(Debug)]
pub struct Labels {
    area: Box2,
    hard: Vec<Box2>,
    soft: Vec<(f64, f64)>,
}

impl Labels {
    /// Labels that must stay inside the pixel box `area`.
    pub fn within(area: Box2) -> Labels {
        Labels {
            area,
            hard: Vec::new(),
            soft: Vec::new(),
        }
    }

    /// A marker no label may cover: a square of half-size `r` around `(x, y)`.
    pub fn marker(&mut self, (x, y): (f64, f64), r: f64) {
        self.hard.push((x - r, y - r, x + r, y + r));
    }

    /// A path point labels should rather not cover.
    pub fn point(&mut self, p: (f64, f64)) {
        self.soft.push(p);
    }

    /// Places a `w` × `h` label `gap` pixels off the marker at `at`, preferably in direction
    /// `dir` (pixels; any length). Returns the text's centre x and baseline y, or `None` when
    /// every spot covers a marker or a label and `optional` is set.
    pub fn place(
        &mut self,
        at: (f64, f64),
        dir: (f64, f64),
        gap: f64,
        (w, h): (f64, f64),
        optional: bool,
    ) -> Option<(f64, f64)> {
        let len = (dir.0 * dir.0 + dir.1 * dir.1).sqrt();
        let base = if len > 1e-9 {
            dir.1.atan2(dir.0)
        } else {
            -std::f64::consts::FRAC_PI_2
        };
        let mut best: Option<(usize, Box2)> = None;
        for k in [0i32, 1, -1, 2, -2, 3, -3, 4] {
            let a = base + k as f64 * std::f64::consts::FRAC_PI_4;
            let (ux, uy) = (a.cos(), a.sin());
            // The box's centre: far enough along u that the box clears the gap.
            let t = gap
                + (w / 2.0 * ux.abs())
                    .max(h / 2.0 * uy.abs())
                    .min(w / 2.0 + h / 2.0);
            let (cx, cy) = (at.0 + ux * t, at.1 + uy * t);
            let b = (cx - w / 2.0, cy - h / 2.0, cx + w / 2.0, cy + h / 2.0);
            let a = self.area;
            let outside = b.0 < a.0 || b.1 < a.1 || b.2 > a.2 || b.3 > a.3;
            let hard = self.hard.iter().filter(|&&o| overlaps(o, b)).count() + outside as usize;
            let soft = self
                .soft
                .iter()
                .filter(|p| p.0 > b.0 && p.0 < b.2 && p.1 > b.1 && p.1 < b.3)
                .count();
            let score = hard * 10_000 + soft;
            if best.is_none_or(|(s, _)| score < s) {
                best = Some((score, b));
            }
            if score == 0 {
                break;
            }
        }
        let (score, b) = best.expect("eight candidates");
        if optional && score >= 10_000 {
            return None;
        }
        self.hard.push(b);
        Some(((b.0 + b.2) / 2.0, b.3 - h * 0.22))
    }
}
