//! Collision detection (Algorithms 2–3, eq. 9): the distance classes of the objects around a
//! robot's current and next positions, found through a spatial hash so that the cost grows with
//! the robots nearby, not with the square of the fleet.
//!
//! The paper's class bounds overlap (short (0, 2], medium (1, 3], long (2, 4], very long > 3) and
//! its `else if` chain makes the effective classes short (0, 2], medium (2, 3], long (3, 4] and
//! very long > 4; we use these, in units of the robot separation. Algorithm 2 step 6 joins
//! "short not empty" AND "medium not empty", which would miss a robot with a single close
//! neighbour: we raise the collision flag when either class is non-empty (OR).

use crate::geometry::Point;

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

/// `c.floor().max(0.0) as usize` without the call to `floor` (a library call on the baseline
/// x86-64 target, ~3% of a ring's run): `as` truncates toward zero and saturates, so a `c` at
/// or above 0 truncates to its floor, one in (-1, 0) to 0, lower ones and NaN to 0, as before.
#[inline]
pub(crate) fn cell_index(c: f64) -> usize {
    c as usize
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
        }
    }

    #[inline]
    fn key(&self, p: Point) -> (usize, usize) {
        let c = (p - self.origin) / self.cell;
        (
            cell_index(c.x).min(self.nx - 1),
            cell_index(c.y).min(self.ny - 1),
        )
    }

    /// Replaces the contents with `points`, id = index.
    pub fn rebuild(&mut self, points: &[Point]) {
        self.start.iter_mut().for_each(|s| *s = 0);
        let keys: Vec<usize> = points
            .iter()
            .map(|&p| {
                let (x, y) = self.key(p);
                y * self.nx + x
            })
            .collect();
        for &k in &keys {
            self.start[k + 1] += 1;
        }
        for c in 0..self.nx * self.ny {
            self.start[c + 1] += self.start[c];
        }
        let mut fill = self.start.clone();
        self.items.clear();
        self.items.resize(points.len(), 0);
        self.pts.clear();
        self.pts.resize(points.len(), Point::ZERO);
        for (id, &k) in keys.iter().enumerate() {
            self.items[fill[k] as usize] = id as u32;
            self.pts[fill[k] as usize] = points[id];
            fill[k] += 1;
        }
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

    /// The ids whose points lie within `radius` of `p` (a hair more, never less), in increasing
    /// order: [`Self::near`] without the ones the caller would only find too far.
    pub fn within(&self, p: Point, radius: f64, out: &mut Vec<usize>) {
        out.clear();
        let r2 = (radius + 1e-9) * (radius + 1e-9);
        for range in self.rows(p, radius) {
            for k in range {
                if self.pts[k].distance_squared(p) <= r2 {
                    out.push(self.items[k] as usize);
                }
            }
        }
        out.sort_unstable();
    }

    /// Whether `hit` holds for some id of [`Self::near`]'s cells (in no set order: for tests
    /// whose answer does not depend on it).
    #[inline]
    pub fn any_near(&self, p: Point, radius: f64, mut hit: impl FnMut(usize) -> bool) -> bool {
        self.rows(p, radius)
            .any(|range| self.items[range].iter().any(|&k| hit(k as usize)))
    }

    /// Whether `hit` holds for some id whose point lies within `radius` of `p` (in no set
    /// order: for tests whose answer does not depend on it).
    #[inline]
    pub fn any_within(&self, p: Point, radius: f64, mut hit: impl FnMut(usize) -> bool) -> bool {
        let r2 = (radius + 1e-9) * (radius + 1e-9);
        for range in self.rows(p, radius) {
            for k in range {
                if self.pts[k].distance_squared(p) <= r2 && hit(self.items[k] as usize) {
                    return true;
                }
            }
        }
        false
    }

    /// The ids in the cells within `radius` of `p`'s cell (a superset of the ids within
    /// `radius`), in increasing order.
    pub fn near(&self, p: Point, radius: f64, out: &mut Vec<usize>) {
        out.clear();
        for range in self.rows(p, radius) {
            out.extend(self.items[range].iter().map(|&i| i as usize));
        }
        out.sort_unstable();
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
