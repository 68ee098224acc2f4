use super::*;

fn p(x: f64, y: f64) -> Point {
    Point::new(x, y)
}

#[test]
fn crossing_segments_have_zero_distance() {
    assert_eq!(
        segment_segment_distance(p(0., 0.), p(2., 2.), p(0., 2.), p(2., 0.)),
        0.0
    );
    let d = segment_segment_distance(p(0., 0.), p(2., 0.), p(0., 1.), p(2., 1.));
    assert!((d - 1.0).abs() < 1e-12);
}

#[test]
fn swap_is_caught_by_closest_approach() {
    // Two robots trading places pass through each other halfway.
    let d = closest_approach(p(0., 0.), p(1., 0.), p(1., 0.), p(0., 0.));
    assert!(d < 1e-12);
    // Parallel moves keep their distance.
    let d = closest_approach(p(0., 0.), p(1., 0.), p(0., 1.), p(1., 1.));
    assert!((d - 1.0).abs() < 1e-12);
}

#[test]
fn rect_distance_and_segment_entry() {
    let r = Shape::Rect {
        min: p(1., 1.),
        max: p(3., 2.),
    };
    assert!((r.distance(p(0., 1.5)) - 1.0).abs() < 1e-12);
    assert_eq!(r.distance(p(2., 1.5)), 0.0);
    assert!(r.segment_enters(p(0., 1.5), p(4., 1.5)));
    // Sliding along an edge touches but does not enter.
    assert!(!r.segment_enters(p(0., 1.0), p(4., 1.0)));
}

#[test]
fn polygon_entry_is_exact_for_thin_cuts() {
    let tri = vec![p(0., 0.), p(4., 0.), p(0., 4.)];
    assert!(segment_enters_polygon(p(-1., 1.), p(5., 1.), &tri));
    // Touching one vertex from outside is allowed.
    assert!(!segment_enters_polygon(p(-1., 0.), p(-1., 4.), &tri));
    assert!(!segment_enters_polygon(p(4., 0.), p(4., 4.), &tri));
    // Along an edge is allowed.
    assert!(!segment_enters_polygon(p(0., 0.), p(4., 0.), &tri));
    // A chord between two vertices runs through the interior of a non-convex polygon's notch.
    let u = vec![
        p(0., 0.),
        p(3., 0.),
        p(3., 3.),
        p(2., 3.),
        p(2., 1.),
        p(1., 1.),
        p(1., 3.),
        p(0., 3.),
    ];
    assert!(!segment_enters_polygon(p(1., 3.), p(2., 3.), &u));
    assert!(segment_enters_polygon(p(0.5, 2.), p(2.5, 2.), &u));
}

#[test]
fn enclosing_circle_contains_every_vertex_and_is_tight() {
    let sq = vec![p(0., 0.), p(2., 0.), p(2., 2.), p(0., 2.)];
    let (c, r) = smallest_enclosing_circle(&sq);
    assert!((c - p(1., 1.)).length() < 1e-9);
    assert!((r - 2f64.sqrt()).abs() < 1e-9);
    let tri = vec![p(0., 0.), p(10., 0.), p(5., 1.)];
    let (c, r) = smallest_enclosing_circle(&tri);
    assert!((c - p(5., 0.)).length() < 1e-9 && (r - 5.0).abs() < 1e-9);
}

#[test]
fn circle_closest_point_gives_eq7_direction() {
    let c = Shape::Circle {
        center: p(0., 0.),
        radius: 1.0,
    };
    let q = p(3., 4.);
    let cp = c.closest_point(q);
    assert!((cp - p(0.6, 0.8)).length() < 1e-12);
    assert!((c.distance(q) - 4.0).abs() < 1e-12);
}

/// The vertex formula for segment–box distance against the edge-by-edge one it replaced.
#[test]
fn segment_rect_distance_matches_edge_by_edge_distance() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let (lo, hi) = (p(-0.5, -0.5), p(0.5, 0.5));
    let c = [lo, p(hi.x, lo.y), hi, p(lo.x, hi.y)];
    let inside = |q: Point| q.x >= lo.x && q.x <= hi.x && q.y >= lo.y && q.y <= hi.y;
    for _ in 0..20_000 {
        let a = p(rng.gen_range(-3.0..3.0), rng.gen_range(-3.0..3.0));
        let b = if rng.gen_bool(0.2) {
            a
        } else {
            p(rng.gen_range(-3.0..3.0), rng.gen_range(-3.0..3.0))
        };
        let old = if inside(a) || inside(b) {
            0.0
        } else {
            (0..4)
                .map(|i| segment_segment_distance(a, b, c[i], c[(i + 1) % 4]))
                .fold(f64::INFINITY, f64::min)
        };
        let new = segment_rect_distance(a, b, lo, hi);
        assert!(
            (old - new).abs() < 1e-12,
            "{a} {b}: edge by edge {old}, vertex formula {new}"
        );
    }
}

/// `root_below` answers as the root compared: on random squares near and far from the bound,
/// on the floats next to `c²` and to the bound's own rounding, on 0, infinities and NaN.
#[test]
fn root_below_answers_as_the_root_compared() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let plain = |d2: f64, c: f64| d2.sqrt() < c;
    for _ in 0..200_000 {
        let c: f64 = rng.gen_range(1e-6..1e3);
        let c2 = c * c;
        let d2 = match rng.gen_range(0..4) {
            0 => rng.gen_range(0.0..4.0 * c2),
            1 => c2 * (1.0 + rng.gen_range(-1e-8..1e-8)),
            2 => c2 * (1.0 + rng.gen_range(-1e-14..1e-14)),
            _ => {
                // The floats next to c²: step up or down a few ulps.
                let k: i64 = rng.gen_range(-4..=4);
                f64::from_bits((c2.to_bits() as i64 + k) as u64)
            }
        };
        assert_eq!(root_below(d2, c), plain(d2, c), "d2 {d2:e}, c {c:e}");
        // The float whose root is c exactly, when one is: both sides of it.
        for x in [
            c2,
            f64::from_bits(c2.to_bits() + 1),
            f64::from_bits(c2.to_bits() - 1),
        ] {
            assert_eq!(root_below(x, c), plain(x, c), "d2 {x:e}, c {c:e}");
        }
    }
    for (d2, c) in [
        (0.0, 1.0),
        (f64::INFINITY, 1.0),
        (f64::NAN, 1.0),
        (1.0, f64::INFINITY),
        (f64::INFINITY, f64::INFINITY),
        (1e-300, 1e-150),
        (1e-300, 1e-200),
        (0.25, -1e-9),
        (0.0, -1e-9),
        (1e-19, 0.0),
    ] {
        assert_eq!(root_below(d2, c), plain(d2, c), "d2 {d2:e}, c {c:e}");
    }
}

/// The squared forms are the numbers the distances take the root of.
#[test]
fn squared_distances_are_the_roots_arguments() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
    let mut q = || p(rng.gen_range(-5.0..5.0), rng.gen_range(-5.0..5.0));
    for _ in 0..10_000 {
        let (a, b, c, d) = (q(), q(), q(), q());
        assert_eq!(
            closest_approach_squared(a, b, c, d).sqrt().to_bits(),
            closest_approach(a, b, c, d).to_bits()
        );
        assert_eq!(
            segment_point_distance_squared(a, b, c).sqrt().to_bits(),
            segment_point_distance(a, b, c).to_bits()
        );
    }
}
