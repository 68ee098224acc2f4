//! Collision detection (Algorithms 2–3, eq. 9): the distance classes of the objects around a
//! robot's current and next positions, found through a spatial hash so that the cost grows with
//! the robots nearby, not with the square of the fleet.
//!
//! The paper's class bounds overlap (short (0, 2], medium (1, 3], long (2, 4], very long > 3) and
//! its `else if` chain makes the effective classes short (0, 2], medium (2, 3], long (3, 4] and
//! very long > 4; we use these, in units of the robot separation. Algorithm 2 step 6 joins
//! "short not empty" AND "medium not empty", which would miss a robot with a single close
//! neighbour: we raise the collision flag when either class is non-empty (OR).

use crate::geometry::{below_by_square, Point};

/// The distance classes of Algorithm 3.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum DistanceClass {
    Short,
    Medium,
    Long,
    VeryLong,
}

/// Algorithm 3 for one distance `d` (eq. 9) in units of `unit`.
///
/// # Example
/// ```
/// use catswarm_core::online::detect::{classify, DistanceClass};
/// assert_eq!(classify(1.5, 1.0), DistanceClass::Short);
/// assert_eq!(classify(2.5, 1.0), DistanceClass::Medium);
/// assert_eq!(classify(9.0, 1.0), DistanceClass::VeryLong);
/// ```
pub fn classify(d: f64, unit: f64) -> DistanceClass {
    let u = d / unit;
    if u <= 2.0 {
        DistanceClass::Short
    } else if u <= 3.0 {
        DistanceClass::Medium
    } else if u <= 4.0 {
        DistanceClass::Long
    } else {
        DistanceClass::VeryLong
    }
}

/// `classify(d2.sqrt(), unit) <= DistanceClass::Medium` for a squared distance `d2`, the same
/// answer, with the root and the division taken only near the bound `3 unit`
/// ([`below_by_square`]): Algorithm 2's flag asks it of four distances for every robot near.
#[inline(always)]
pub(crate) fn within_medium(d2: f64, unit: f64) -> bool {
    below_by_square(d2, 3.0 * unit)
        .unwrap_or_else(|| classify(d2.sqrt(), unit) <= DistanceClass::Medium)
}

/// What the detection found around one robot.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Detection {
    /// Objects (indices into the caller's object list) in the short class.
    pub short: Vec<usize>,
    pub medium: Vec<usize>,
    /// The least distance from the robot's current or next position to any object's.
    pub nearest: f64,
}

impl Detection {
    /// Algorithm 2 step 6, with OR (see the module docs).
    pub fn collision(&self) -> bool {
        !self.short.is_empty() || !self.medium.is_empty()
    }
}

/// `(c.floor().max(0.0) as usize).min(n - 1)` (`n` ≥ 1) without the call to `floor` (a library
/// call on the baseline x86-64 target, ~3% of a ring's run) and through `i64`, not `usize`: the
/// baseline target has no float → unsigned conversion, so a saturating `as usize` is a dozen
/// instructions with branches, `as i64` one conversion and two compares. `as` truncates toward
/// zero and saturates, so a `c` at or above 0 truncates to its floor, one in (-1, 0) to 0, lower
/// ones and NaN to 0; one at or beyond 2^63 saturates to `i64::MAX` where `usize` kept more, and
/// both clamp to `n - 1`. Tested against the plain version in `online::view`.
#[inline]
pub(crate) fn cell_index(c: f64, n: usize) -> usize {
    (c as i64).clamp(0, n as i64 - 1) as usize
}

/// Points bucketed into square cells over the workspace, rebuilt every step: a counting sort into
/// one flat array (no hashing, no allocation per cell).
#[derive(Debug, Clone)]
pub struct SpatialHash {
    cell: f64,
    origin: Point,
    nx: usize,
    ny: usize,
    /// `items[start[c]..start[c + 1]]` are the ids in cell `c`, `pts[..]` their points.
    start: Vec<u32>,
    items: Vec<u32>,
    pts: Vec<Point>,
    /// The cell of each point and each cell's next free slot, kept between rebuilds for their
    /// memory.
    keys: Vec<u32>,
    fill: Vec<u32>,
}

impl SpatialHash {
    /// Cells of side `cell` covering `[min, max]`; points outside go to the border cells.
    pub fn new(cell: f64, min: Point, max: Point) -> SpatialHash {
        let nx = (((max.x - min.x) / cell).ceil() as usize).max(1);
        let ny = (((max.y - min.y) / cell).ceil() as usize).max(1);
        SpatialHash {
            cell,
            origin: min,
            nx,
            ny,
            start: vec![0; nx * ny + 1],
            items: Vec::new(),
            pts: Vec::new(),
            keys: Vec::new(),
            fill: Vec::new(),
        }
    }

    #[inline]
    fn key(&self, p: Point) -> (usize, usize) {
        let c = (p - self.origin) / self.cell;
        (cell_index(c.x, self.nx), cell_index(c.y, self.ny))
    }

    /// Replaces the contents with `points`, id = index.
    pub fn rebuild(&mut self, points: &[Point]) {
        self.start.fill(0);
        let mut keys = std::mem::take(&mut self.keys);
        keys.clear();
        keys.extend(points.iter().map(|&p| {
            let (x, y) = self.key(p);
            (y * self.nx + x) as u32
        }));
        for &k in &keys {
            self.start[k as usize + 1] += 1;
        }
        let mut total = 0;
        for s in self.start.iter_mut() {
            total += *s;
            *s = total;
        }
        // Each cell's next free slot, in a buffer kept between rebuilds (no allocation a step).
        let mut fill = std::mem::take(&mut self.fill);
        fill.clear();
        fill.extend_from_slice(&self.start);
        self.items.clear();
        self.items.resize(points.len(), 0);
        self.pts.clear();
        self.pts.resize(points.len(), Point::ZERO);
        for (id, &k) in keys.iter().enumerate() {
            let slot = &mut fill[k as usize];
            self.items[*slot as usize] = id as u32;
            self.pts[*slot as usize] = points[id];
            *slot += 1;
        }
        self.keys = keys;
        self.fill = fill;
    }

    /// The rows of cells within `radius` of `p`'s cell: each row's range in `items`.
    #[inline]
    fn rows(&self, p: Point, radius: f64) -> impl Iterator<Item = std::ops::Range<usize>> + '_ {
        let r = (radius / self.cell).ceil() as usize;
        let (kx, ky) = self.key(p);
        (ky.saturating_sub(r)..=(ky + r).min(self.ny - 1)).map(move |y| {
            let row = y * self.nx;
            let (a, b) = (row + kx.saturating_sub(r), row + (kx + r).min(self.nx - 1));
            self.start[a] as usize..self.start[b + 1] as usize
        })
    }

    /// The rows of cells that the box `p ± radius` (a hair more) overlaps: each row's range in
    /// `items`. Every point within `radius` of `p` lies in them, since a cell's key grows with
    /// the point; fewer cells than [`Self::rows`]' square of whole cells around `p`'s (a radius
    /// of one cell and a hair, as the safety test asks, spans 3 × 3 cells here, not 5 × 5).
    // Always inlined: with the cheaper `cell_index` LLVM otherwise kept it out of line, and
    // the call cost what the conversion saved (callgrind, ring of 1,000).
    #[inline(always)]
    fn rows_over(
        &self,
        p: Point,
        radius: f64,
    ) -> impl Iterator<Item = std::ops::Range<usize>> + '_ {
        let r = Point::splat(radius + 1e-6);
        let ((x0, y0), (x1, y1)) = (self.key(p - r), self.key(p + r));
        (y0..=y1).map(move |y| {
            let row = y * self.nx;
            self.start[row + x0] as usize..self.start[row + x1 + 1] as usize
        })
    }

    /// The ids whose points lie within `radius` of `p` (a hair more, never less), in increasing
    /// order: [`Self::near`] without the ones the caller would only find too far.
    pub fn within(&self, p: Point, radius: f64, out: &mut Vec<usize>) {
        self.within_unordered(p, radius, out);
        out.sort_unstable();
    }

    /// [`Self::within`] in no set order (row by row of cells): for callers whose answer does
    /// not depend on it (an `any` or `all` over the ids), without the sort.
    pub fn within_unordered(&self, p: Point, radius: f64, out: &mut Vec<usize>) {
        out.clear();
        self.for_each_within(p, radius, |j, _, _| out.push(j));
    }

    /// Whether `hit` holds for some id of [`Self::near`]'s cells (in no set order: for tests
    /// whose answer does not depend on it).
    #[inline]
    pub fn any_near(&self, p: Point, radius: f64, mut hit: impl FnMut(usize) -> bool) -> bool {
        self.rows(p, radius)
            .any(|range| self.items[range].iter().any(|&k| hit(k as usize)))
    }

    /// [`Self::any_near`] over the same cells, `p`'s own cell first: the same answer, found
    /// sooner where robots stand close (in a crowd the robot that answers is most often in the
    /// same cell; Algorithm 2's flag asks 5 × 5 cells, and stops at the first robot near).
    #[inline]
    pub fn any_near_own_first(
        &self,
        p: Point,
        radius: f64,
        mut hit: impl FnMut(usize) -> bool,
    ) -> bool {
        let (kx, ky) = self.key(p);
        let c = ky * self.nx + kx;
        let own = self.start[c] as usize..self.start[c + 1] as usize;
        if self.items[own.clone()].iter().any(|&k| hit(k as usize)) {
            return true;
        }
        self.rows(p, radius).any(|range| {
            // Only the own row's range holds the own cell (an empty one splits nothing).
            let (a, b) = if range.start <= own.start && own.end <= range.end {
                (range.start..own.start, own.end..range.end)
            } else {
                (range, 0..0)
            };
            self.items[a]
                .iter()
                .chain(&self.items[b])
                .any(|&k| hit(k as usize))
        })
    }

    /// Whether `hit` holds for some id whose point lies within `radius` of `p` (in no set
    /// order: for tests whose answer does not depend on it).
    #[inline]
    pub fn any_within(&self, p: Point, radius: f64, mut hit: impl FnMut(usize) -> bool) -> bool {
        self.any_within_at(p, radius, |j, _, _| hit(j))
    }

    /// [`Self::any_within`], `hit` told each id's point as the hash holds it and its squared
    /// distance from `p` as the test measured it, so that the caller need not read and measure
    /// again.
    #[inline(always)]
    pub fn any_within_at(
        &self,
        p: Point,
        radius: f64,
        mut hit: impl FnMut(usize, Point, f64) -> bool,
    ) -> bool {
        let r2 = (radius + 1e-9) * (radius + 1e-9);
        for range in self.rows_over(p, radius) {
            for k in range {
                let q = self.pts[k];
                let d2 = q.distance_squared(p);
                if d2 <= r2 && hit(self.items[k] as usize, q, d2) {
                    return true;
                }
            }
        }
        false
    }

    /// [`Self::within_unordered`]'s ids, in its order, each given to `f` with its point as the
    /// hash holds it and its squared distance from `p`.
    #[inline]
    pub fn for_each_within(&self, p: Point, radius: f64, mut f: impl FnMut(usize, Point, f64)) {
        let r2 = (radius + 1e-9) * (radius + 1e-9);
        for range in self.rows_over(p, radius) {
            for k in range {
                let q = self.pts[k];
                let d2 = q.distance_squared(p);
                if d2 <= r2 {
                    f(self.items[k] as usize, q, d2);
                }
            }
        }
    }

    /// The ids in the cells within `radius` of `p`'s cell (a superset of the ids within
    /// `radius`), in increasing order.
    pub fn near(&self, p: Point, radius: f64, out: &mut Vec<usize>) {
        self.near_unordered(p, radius, out);
        out.sort_unstable();
    }

    /// [`Self::near`] in no set order, without the sort (see [`Self::within_unordered`]).
    pub fn near_unordered(&self, p: Point, radius: f64, out: &mut Vec<usize>) {
        out.clear();
        for range in self.rows(p, radius) {
            out.extend(self.items[range].iter().map(|&i| i as usize));
        }
    }
}

/// Algorithm 2: classify every object against the robot's current and next positions, using the
/// objects' current and next positions (`objects[i] = (current, next)`), distances by eq. 9.
pub fn detect(
    current: Point,
    next: Point,
    objects: &[(usize, Point, Point)],
    unit: f64,
) -> Detection {
    let mut det = Detection {
        nearest: f64::INFINITY,
        ..Detection::default()
    };
    for &(id, oc, on) in objects {
        let d = current
            .distance(oc)
            .min(current.distance(on))
            .min(next.distance(oc))
            .min(next.distance(on));
        det.nearest = det.nearest.min(d);
        match classify(d, unit) {
            DistanceClass::Short => det.short.push(id),
            DistanceClass::Medium => det.medium.push(id),
            _ => {}
        }
    }
    det
}

#[cfg(test)]
mod tests {
    use super::{classify, within_medium, DistanceClass, SpatialHash};
    use crate::geometry::Point;
    use rand::{Rng, SeedableRng};

    /// `within_medium` answers as the root, the division and the class compared: squares near
    /// the bound and far from it, the floats next to `(3 unit)²`, units from tiny to large, 0,
    /// infinities and NaN.
    #[test]
    fn within_medium_answers_as_the_class_of_the_root() {
        let plain = |d2: f64, unit: f64| classify(d2.sqrt(), unit) <= DistanceClass::Medium;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for _ in 0..200_000 {
            let unit: f64 = rng.gen_range(1e-3..1e3);
            let b2 = (3.0 * unit) * (3.0 * unit);
            let d2 = match rng.gen_range(0..4) {
                0 => rng.gen_range(0.0..4.0 * b2),
                1 => b2 * (1.0 + rng.gen_range(-1e-8..1e-8)),
                2 => b2 * (1.0 + rng.gen_range(-1e-14..1e-14)),
                _ => f64::from_bits((b2.to_bits() as i64 + rng.gen_range(-6i64..=6)) as u64),
            };
            assert_eq!(within_medium(d2, unit), plain(d2, unit), "{d2:e} {unit:e}");
        }
        for (d2, unit) in [
            (0.0, 1.0),
            (9.0, 1.0),
            (f64::INFINITY, 1.0),
            (f64::NAN, 1.0),
            (1.0, 1e-200),
            (0.0, 0.0),
            (1.0, f64::INFINITY),
        ] {
            assert_eq!(within_medium(d2, unit), plain(d2, unit), "{d2:e} {unit:e}");
        }
    }

    /// `within` (over the cells the query's box overlaps) finds exactly the points a scan of
    /// all of them finds, `any_within` agrees, and `within_unordered` holds the same ids; with
    /// points beyond the hash's bounds (the border cells) and radii about a cell.
    #[test]
    fn within_finds_what_a_scan_of_every_point_finds() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        for _ in 0..200 {
            let cell = rng.gen_range(0.5..4.0);
            let (lo, hi) = (Point::ZERO, Point::splat(rng.gen_range(5.0..60.0)));
            let mut hash = SpatialHash::new(cell, lo, hi);
            let n = rng.gen_range(0..300);
            let pts: Vec<Point> = (0..n)
                .map(|_| {
                    Point::new(
                        rng.gen_range(-3.0..hi.x + 3.0),
                        rng.gen_range(-3.0..hi.y + 3.0),
                    )
                })
                .collect();
            hash.rebuild(&pts);
            let (mut out, mut un) = (Vec::new(), Vec::new());
            for _ in 0..50 {
                let p = Point::new(
                    rng.gen_range(-5.0..hi.x + 5.0),
                    rng.gen_range(-5.0..hi.y + 5.0),
                );
                let radius = cell * rng.gen_range(0.0..2.5);
                let r2 = (radius + 1e-9) * (radius + 1e-9);
                let scan: Vec<usize> = (0..n)
                    .filter(|&k| pts[k].distance_squared(p) <= r2)
                    .collect();
                hash.within(p, radius, &mut out);
                assert_eq!(out, scan);
                hash.within_unordered(p, radius, &mut un);
                un.sort_unstable();
                assert_eq!(un, scan);
                assert_eq!(hash.any_within(p, radius, |_| true), !scan.is_empty());
                // The own cell first: the same ids asked, each once.
                let (mut asked, mut all) = (Vec::new(), Vec::new());
                hash.any_near_own_first(p, radius, |k| {
                    asked.push(k);
                    false
                });
                hash.near(p, radius, &mut all);
                asked.sort_unstable();
                assert_eq!(asked, all);
                let pick = all.get(all.len() / 2).copied();
                assert_eq!(
                    hash.any_near_own_first(p, radius, |k| Some(k) == pick),
                    hash.any_near(p, radius, |k| Some(k) == pick)
                );
            }
        }
    }
}
