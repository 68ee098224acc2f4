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
/// use catswarm_core::detect::{classify, DistanceClass};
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

/// A uniform hash of points into square cells, rebuilt every step.
#[derive(Debug, Clone)]
pub struct SpatialHash {
    cell: f64,
    map: std::collections::HashMap<(i64, i64), Vec<u32>>,
}

impl SpatialHash {
    pub fn new(cell: f64) -> SpatialHash {
        SpatialHash {
            cell,
            map: std::collections::HashMap::new(),
        }
    }

    fn key(&self, p: Point) -> (i64, i64) {
        (
            (p.x / self.cell).floor() as i64,
            (p.y / self.cell).floor() as i64,
        )
    }

    pub fn clear(&mut self) {
        self.map.values_mut().for_each(Vec::clear);
    }

    pub fn insert(&mut self, p: Point, id: usize) {
        let k = self.key(p);
        self.map.entry(k).or_default().push(id as u32);
    }

    pub fn remove(&mut self, p: Point, id: usize) {
        let k = self.key(p);
        if let Some(v) = self.map.get_mut(&k) {
            if let Some(i) = v.iter().position(|&x| x == id as u32) {
                v.swap_remove(i);
            }
        }
    }

    /// Calls `f` with every id stored within `radius` cells' reach of `p` (a superset of the ids
    /// within `radius`), in a deterministic order.
    pub fn near(&self, p: Point, radius: f64, out: &mut Vec<usize>) {
        out.clear();
        let r = (radius / self.cell).ceil() as i64;
        let (kx, ky) = self.key(p);
        for y in ky - r..=ky + r {
            for x in kx - r..=kx + r {
                if let Some(v) = self.map.get(&(x, y)) {
                    out.extend(v.iter().map(|&i| i as usize));
                }
            }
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
