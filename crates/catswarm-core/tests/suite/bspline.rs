//! The clamped B-spline: end points, convex hull, pinning.

use catswarm_core::offline::bspline::BSpline;
use catswarm_core::Point;
use proptest::prelude::*;

/// Convex hull (Andrew's monotone chain), counter-clockwise, no collinear points.
fn hull(points: &[Point]) -> Vec<Point> {
    let mut p: Vec<Point> = points.to_vec();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: Point, a: Point, b: Point| (a - o).perp_dot(b - o);
    let mut h: Vec<Point> = Vec::new();
    for pass in 0..2 {
        let start = h.len();
        let it: Box<dyn Iterator<Item = &Point>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in it {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], q) <= 0.0 {
                h.pop();
            }
            h.push(q);
        }
        h.pop();
    }
    h
}

/// Whether `q` lies in the convex hull `h` (counter-clockwise), with a tolerance.
fn in_hull(h: &[Point], q: Point) -> bool {
    match h.len() {
        0 => false,
        1 => q.distance(h[0]) < 1e-9,
        2 => catswarm_core::geometry::segment_point_distance(h[0], h[1], q) < 1e-9,
        n => (0..n).all(|i| {
            let (a, b) = (h[i], h[(i + 1) % n]);
            (b - a).perp_dot(q - a) >= -1e-9 * (1.0 + (b - a).length())
        }),
    }
}

fn pt() -> impl Strategy<Value = Point> {
    (-10.0..10.0f64, -10.0..10.0f64).prop_map(|(x, y)| Point::new(x, y))
}

proptest! {
    #[test]
    fn bspline_passes_its_end_points_and_stays_in_the_control_hull(
        ctrl in prop::collection::vec(pt(), 2..12),
        per in 1usize..12,
    ) {
        let s = BSpline::new(&ctrl);
        let pts = s.sample(per);
        prop_assert_eq!(pts[0], ctrl[0]);
        prop_assert_eq!(*pts.last().unwrap(), *ctrl.last().unwrap());
        // The curve's own end values agree with the control end points.
        prop_assert!((s.point(0.0) - ctrl[0]).length() < 1e-9);
        prop_assert!((s.point(s.spans() as f64) - *ctrl.last().unwrap()).length() < 1e-9);
        let h = hull(&ctrl);
        for q in &pts {
            prop_assert!(in_hull(&h, *q), "{:?} outside the hull of {:?}", q, ctrl);
        }
        // Each span lies in the hull of its own control points (the local property).
        for span in 0..s.spans() {
            let local = hull(&ctrl[s.span_controls(span)]);
            for q in s.sample_span(span, 7) {
                prop_assert!(in_hull(&local, q), "span {} leaves its local hull", span);
            }
        }
    }

    #[test]
    fn tripled_control_point_lies_on_the_curve(
        ctrl in prop::collection::vec(pt(), 4..9),
        k in 1usize..7,
    ) {
        let k = k.min(ctrl.len() - 2);
        let mut c = ctrl[..k].to_vec();
        c.extend([ctrl[k]; 3]);
        c.extend(&ctrl[k + 1..]);
        let s = BSpline::new(&c);
        // The tripled point sits at the knot between its spans.
        let dmin = s.sample(64).iter().map(|q| q.distance(ctrl[k])).fold(f64::INFINITY, f64::min);
        prop_assert!(dmin < 1e-9, "nearest sample {} away", dmin);
    }
}

#[test]
fn cubic_span_on_two_distinct_control_points_is_their_segment() {
    // Control points A, B, B, B, C: the first span (A, B, B, B) lies on segment AB.
    let (a, b, c) = (Point::new(0., 0.), Point::new(4., 2.), Point::new(5., 7.));
    let s = BSpline::new(&[a, b, b, b, c]);
    assert_eq!(s.degree(), 3);
    for q in s.sample_span(0, 10) {
        assert!(catswarm_core::geometry::segment_point_distance(a, b, q) < 1e-12);
    }
}

#[test]
fn few_control_points_lower_the_degree() {
    let (a, b, c) = (Point::new(0., 0.), Point::new(2., 2.), Point::new(4., 0.));
    let line = BSpline::new(&[a, c]);
    assert_eq!((line.degree(), line.spans()), (1, 1));
    assert!((line.point(0.5) - Point::new(2., 0.)).length() < 1e-12);
    // Quadratic Bézier: at t = ½, ¼ a + ½ b + ¼ c = (2, 1).
    let quad = BSpline::new(&[a, b, c]);
    assert_eq!(quad.degree(), 2);
    assert!((quad.point(0.5) - Point::new(2., 1.)).length() < 1e-12);
}

#[test]
fn uniform_cubic_interior_knot_value_matches_hand_computation() {
    // Nine control points P_i = (i, i²), clamped cubic: knots [0,0,0,0,1,2,3,4,5,6,6,6,6], 6 spans.
    // At t = 3 = u6 the non-zero basis functions are N3, N4, N5 (N6 starts at u6), with supports
    // [0,1,2,3,4], [1,2,3,4,5], [2,3,4,5,6]: all uniform, so at t = 3 they take the uniform cubic
    // B-spline's knot values 1/6, 2/3, 1/6.
    // C(3) = (P3 + 4 P4 + P5) / 6 = ((3, 9) + (16, 64) + (5, 25)) / 6 = (24, 98) / 6.
    let ctrl: Vec<Point> = (0..9)
        .map(|i| Point::new(i as f64, (i * i) as f64))
        .collect();
    let s = BSpline::new(&ctrl);
    assert_eq!(s.spans(), 6);
    let want = Point::new(24.0 / 6.0, 98.0 / 6.0);
    assert!((s.point(3.0) - want).length() < 1e-12, "{:?}", s.point(3.0));
}
