//! The clamped uniform B-spline that smooths the A* path (Algorithm 1, step 7:
//! `Path_smooth = B-Spline(Path_A*)`; the paper's ref. [19]).
//!
//! Cubic (degree 3) when there are at least four control points, else the highest degree the
//! points allow (a quadratic Bézier for three, the segment for two). The knot vector is clamped
//! (the end knots repeated `degree + 1` times) so the curve starts on the first control point and
//! ends on the last: the smoothed path joins SS and ends on the goal. Two properties the offline
//! phase relies on:
//! - *convex hull*: each span lies in the convex hull of the `degree + 1` control points that
//!   shape it, so the curve stays near the A* polyline;
//! - *pinning*: a control point repeated `degree` times lies on the curve, and a span whose
//!   control points take at most two consecutive distinct values is the straight segment between
//!   them. Repeating points therefore pulls the curve back onto the (free) polyline where needed.

use crate::geometry::Point;

/// A clamped uniform B-spline over control points.
///
/// # Example
/// ```
/// use catswarm_core::{offline::bspline::BSpline, Point};
/// let ctrl = [Point::new(0.0, 0.0), Point::new(1.0, 2.0), Point::new(3.0, 2.0), Point::new(4.0, 0.0)];
/// let s = BSpline::new(&ctrl);
/// let pts = s.sample(8);
/// assert_eq!(pts.first(), Some(&ctrl[0]));                 // clamped: starts on the first point
/// assert!((*pts.last().unwrap() - ctrl[3]).length() < 1e-12); // and ends on the last
/// assert_eq!(pts.len(), 8 * s.spans() + 1);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct BSpline {
    ctrl: Vec<Point>,
    degree: usize,
    knots: Vec<f64>,
}

impl BSpline {
    /// The clamped uniform B-spline of degree `min(3, n − 1)` over `ctrl` (`n ≥ 1` points).
    pub fn new(ctrl: &[Point]) -> BSpline {
        assert!(!ctrl.is_empty(), "a B-spline needs a control point");
        let m = ctrl.len();
        let degree = 3.min(m - 1);
        let inner = m - degree; // number of spans
        let mut knots = Vec::with_capacity(m + degree + 1);
        knots.extend(std::iter::repeat_n(0.0, degree + 1));
        knots.extend((1..inner).map(|k| k as f64));
        knots.extend(std::iter::repeat_n(inner as f64, degree + 1));
        BSpline {
            ctrl: ctrl.to_vec(),
            degree,
            knots,
        }
    }

    /// The degree: 3 for four control points or more.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// Number of polynomial spans; the parameter runs over `[0, spans]`, span `s` over `[s, s + 1]`.
    pub fn spans(&self) -> usize {
        (self.ctrl.len() - self.degree).max(1)
    }

    /// Indices of the control points that shape span `s`.
    pub fn span_controls(&self, s: usize) -> std::ops::RangeInclusive<usize> {
        s..=s + self.degree
    }

    /// The curve at parameter `t ∈ [0, spans]` (clamped to it), by de Boor's algorithm.
    pub fn point(&self, t: f64) -> Point {
        if self.degree == 0 {
            return self.ctrl[0];
        }
        let p = self.degree;
        let t = t.clamp(0.0, self.spans() as f64);
        // Knot span k with knots[k] <= t < knots[k + 1]; the last span is closed at its end.
        let s = (t.floor() as usize).min(self.spans() - 1);
        let k = s + p;
        let mut d: [Point; 4] = [Point::ZERO; 4];
        for (j, dj) in d.iter_mut().enumerate().take(p + 1) {
            *dj = self.ctrl[j + k - p];
        }
        for r in 1..=p {
            for j in (r..=p).rev() {
                let i = j + k - p;
                let (lo, hi) = (self.knots[i], self.knots[i + p + 1 - r]);
                let a = if hi > lo { (t - lo) / (hi - lo) } else { 0.0 };
                d[j] = d[j - 1] * (1.0 - a) + d[j] * a;
            }
        }
        d[p]
    }

    /// `per_span` points on each span (at least 1), then the end point: `per_span · spans + 1`
    /// points from the first control point to the last.
    pub fn sample(&self, per_span: usize) -> Vec<Point> {
        let per = per_span.max(1);
        let mut out = Vec::with_capacity(per * self.spans() + 1);
        for s in 0..self.spans() {
            out.extend(self.sample_span(s, per));
        }
        out.push(*self.ctrl.last().expect("a control point"));
        out
    }

    /// `count` points of span `s` at `t = s + i / count`, `i = 0 … count − 1` (the span's end
    /// is the next span's start).
    pub fn sample_span(&self, s: usize, count: usize) -> impl Iterator<Item = Point> + '_ {
        let count = count.max(1);
        (0..count).map(move |i| {
            if s == 0 && i == 0 {
                self.ctrl[0]
            } else {
                self.point(s as f64 + i as f64 / count as f64)
            }
        })
    }
}
