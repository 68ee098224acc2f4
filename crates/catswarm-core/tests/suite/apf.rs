//! Eq. 1–8 against values worked by hand, and the descent's stopping rules.

use catswarm_core::offline::apf::{self, StallReason};
use catswarm_core::scenario::ApfParams;
use catswarm_core::{Point, Workspace};

use super::common::load_toml;

fn p(x: f64, y: f64) -> Point {
    Point::new(x, y)
}

fn close(a: Point, b: Point) -> bool {
    (a - b).length() < 1e-12
}

/// The paper's parameters: ζ = 0.5, d*goal = 15, η = 1, Q* = 1.
const PAPER: ApfParams = ApfParams {
    zeta: 0.5,
    d_goal: 15.0,
    eta: 1.0,
    q_star: 1.0,
};

/// A 10 × 10 rect workspace with a unit disc at (5, 5).
fn disc_workspace() -> Workspace {
    let sc = load_toml(
        "[workspace]\nwidth = 10.0\nheight = 10.0\n[[obstacles]]\ncircle = { center = [5.0, 5.0], radius = 1.0 }\n\
         [[robots]]\nname = \"R\"\nstart = [1.0, 1.0]\ngoal = [9.0, 9.0]\n",
    );
    Workspace::new(&sc.world)
}

#[test]
fn eq1_attractive_potential_is_quadratic_near_and_conic_far() {
    // Goal at the origin.
    // q = (3, 4): d = 5 ≤ 15, U = ½ · 0.5 · 25 = 6.25.
    assert!((apf::attractive_potential(p(3., 4.), Point::ZERO, &PAPER) - 6.25).abs() < 1e-12);
    // q = (30, 40): d = 50 > 15, U = 15 · 0.5 · 50 − ½ · 0.5 · 225 = 375 − 56.25 = 318.75.
    assert!((apf::attractive_potential(p(30., 40.), Point::ZERO, &PAPER) - 318.75).abs() < 1e-12);
    // Continuous at d = d*goal: both branches give ½ · 0.5 · 225 = 56.25.
    let u = apf::attractive_potential(p(15., 0.), Point::ZERO, &PAPER);
    assert!((u - 56.25).abs() < 1e-12);
    let u2 = apf::attractive_potential(p(15. + 1e-9, 0.), Point::ZERO, &PAPER);
    assert!((u2 - 56.25).abs() < 1e-6);
}

#[test]
fn eq5_attractive_gradient_matches_hand_values() {
    // Goal (1, 1), q = (4, 5): q − goal = (3, 4), d = 5 ≤ 15: ζ (q − goal) = (1.5, 2).
    assert!(close(
        apf::attractive_gradient(p(4., 5.), p(1., 1.), &PAPER),
        p(1.5, 2.0)
    ));
    // Goal at the origin, q = (30, 40), d = 50 > 15: 15 · 0.5 · (30, 40) / 50 = (4.5, 6).
    assert!(close(
        apf::attractive_gradient(p(30., 40.), Point::ZERO, &PAPER),
        p(4.5, 6.0)
    ));
    // Zero at the goal.
    assert!(close(
        apf::attractive_gradient(p(2., 2.), p(2., 2.), &PAPER),
        Point::ZERO
    ));
}

#[test]
fn eq2_repulsive_potential_matches_hand_values() {
    // d = 0.5: ½ · 1 · (1/0.5 − 1/1)² = ½ · 1 = 0.5.
    assert!((apf::repulsive_potential(0.5, &PAPER) - 0.5).abs() < 1e-12);
    // d = 0.25: ½ · (4 − 1)² = 4.5.
    assert!((apf::repulsive_potential(0.25, &PAPER) - 4.5).abs() < 1e-12);
    // At and beyond Q* it vanishes; on the obstacle it diverges.
    assert_eq!(apf::repulsive_potential(1.0, &PAPER), 0.0);
    assert_eq!(apf::repulsive_potential(3.0, &PAPER), 0.0);
    assert_eq!(apf::repulsive_potential(0.0, &PAPER), f64::INFINITY);
}

#[test]
fn eq6_corrected_repulsive_gradient_pushes_away_where_the_printed_one_pulls_in() {
    // Unit disc at the origin; q = (0, 1.5): c = (0, 1), d = 0.5, eq. 7: ∇d = (q − c)/d = (0, 1).
    // Corrected eq. 6: η (1/Q* − 1/d) (1/d²) ∇d = 1 · (1 − 2) · 4 · (0, 1) = (0, −4).
    let q = p(0., 1.5);
    let g = apf::repulsive_gradient(q, p(0., 1.), 0.5, &PAPER);
    assert!(close(g, p(0., -4.)));
    // The force (eq. 8) is −∇U_rep = (0, 4): away from the disc.
    assert!((-g).y > 0.0);
    // Eq. 6 as printed, η (1/Q* − 1/d)² (1/d²) ∇d = 1 · 1 · 4 · (0, 1) = (0, 4), whose negative
    // (0, −4) would pull the robot into the disc.
    let printed = p(0., 1.) * (1.0f64 / 1.0 - 1.0 / 0.5).powi(2) / 0.25;
    assert!((-printed).y < 0.0);
    // A central difference of eq. 2 agrees with the corrected gradient: U(d) = ½ (1/d − 1)².
    let h = 1e-6;
    let du = (apf::repulsive_potential(0.5 + h, &PAPER)
        - apf::repulsive_potential(0.5 - h, &PAPER))
        / (2.0 * h);
    assert!(
        (du - g.y).abs() < 1e-5,
        "dU/dd = {du}, gradient along ∇d = {}",
        g.y
    );
    // Beyond Q*: no gradient.
    assert!(close(
        apf::repulsive_gradient(p(0., 2.5), p(0., 1.), 1.5, &PAPER),
        Point::ZERO
    ));
}

#[test]
fn eq4_eq8_total_potential_and_force_sum_attraction_and_one_obstacle() {
    // Disc of radius 1 at (5, 5), goal (9, 5), q = (3.5, 5).
    // Obstacle: c = (4, 5), d = 0.5, U_rep = 0.5, ∇U_rep = (1 − 2) · 4 · (−1, 0) = (4, 0).
    // Boundary: nearest side x = 0 at 3.5 > Q*: nothing.
    // Attraction: q − goal = (−5.5, 0), d = 5.5: U_att = ½ · 0.5 · 30.25 = 7.5625,
    // ∇U_att = (−2.75, 0).
    // Eq. 4: U = 7.5625 + 0.5 = 8.0625. Eq. 8: F = (2.75, 0) − (4, 0) = (−1.25, 0).
    let ws = disc_workspace();
    let (q, goal) = (p(3.5, 5.), p(9., 5.));
    assert!((apf::total_potential(&ws, q, goal, &PAPER) - 8.0625).abs() < 1e-12);
    assert!(close(apf::force(&ws, q, goal, &PAPER), p(-1.25, 0.)));
}

#[test]
fn rect_boundary_repels_like_an_obstacle() {
    // q = (0.5, 5) in the 10 × 10 rect, goal (9, 5), the disc 3.5 away.
    // Attraction: −ζ (q − goal) = −0.5 · (−8.5, 0) = (4.25, 0).
    // Boundary x = 0: c = (0, 5), d = 0.5, ∇d = (1, 0), ∇U_rep = (1 − 2) · 4 · (1, 0) = (−4, 0).
    // F = (4.25, 0) + (4, 0) = (8.25, 0).
    let ws = disc_workspace();
    assert!(close(
        apf::force(&ws, p(0.5, 5.), p(9., 5.), &PAPER),
        p(8.25, 0.)
    ));
}

#[test]
fn circle_boundary_repels_inwards() {
    // Circular workspace: centre (5, 5), radius 5. q = (5, 9.5), goal (5, 5).
    // Boundary: c = (5, 10), d = 0.5, ∇d = (q − c)/d = (0, −1), ∇U_rep = −4 · (0, −1) = (0, 4).
    // Attraction: ∇U_att = 0.5 · (0, 4.5) = (0, 2.25). F = −(0, 2.25) − (0, 4) = (0, −6.25).
    let sc = load_toml(
        "[workspace]\nwidth = 10.0\nheight = 10.0\nboundary = \"circle\"\n\
         [[robots]]\nname = \"R\"\nstart = [5.0, 9.5]\ngoal = [5.0, 5.0]\n",
    );
    let ws = Workspace::new(&sc.world);
    assert!(close(
        apf::force(&ws, p(5., 9.5), p(5., 5.), &PAPER),
        p(0., -6.25)
    ));
}

#[test]
fn descent_in_open_space_steps_one_cell_and_ends_exactly_on_the_goal() {
    let ws = disc_workspace();
    let (start, goal) = (p(2., 8.), p(8.3, 7.1));
    let d = apf::descend(&ws, start, goal, &PAPER);
    assert!(d.reached(), "{:?}", d.stall);
    assert_eq!(d.points[0], start);
    assert_eq!(*d.points.last().unwrap(), goal);
    let n = d.points.len();
    for w in d.points[..n - 1].windows(2) {
        assert!((w[0].distance(w[1]) - ws.resolution).abs() < 1e-9);
    }
    assert!(d.points[n - 2].distance(goal) <= ws.resolution + 1e-9);
}

#[test]
fn descent_stalls_when_robot_obstacle_and_goal_are_aligned() {
    // Start (2.5, 5), disc at (5, 5), goal (8, 5). Worked by hand:
    // at (2.5, 5): d_obs = 1.5 > Q*, F = −0.5 · (−5.5, 0) = (2.75, 0): step to (3.5, 5);
    // at (3.5, 5): d_obs = 0.5, F = (2.25, 0) − (4, 0) = (−1.75, 0): step back to (2.5, 5),
    // the point visited two steps before: an oscillation. SS is (3.5, 5), nearest the goal.
    let ws = disc_workspace();
    let d = apf::descend(&ws, p(2.5, 5.), p(8., 5.), &PAPER);
    let stall = d.stall.expect("a local minimum");
    assert_eq!(stall.reason, StallReason::Oscillation);
    assert!(close(stall.at, p(3.5, 5.)));
    assert_eq!(d.points.len(), 2);
    assert_eq!(*d.points.last().unwrap(), stall.at);
}

#[test]
fn descent_stops_on_a_step_into_an_obstacle() {
    // Thin wall x ∈ [5, 5.2] straight across the way; with Q* = 0.1 the repulsion starts too late
    // for a one-cell step: the step from (4.5, 5) would enter the wall.
    let sc = load_toml(
        "[workspace]\nwidth = 10.0\nheight = 10.0\nspherical = false\n\
         [[obstacles]]\nrect = { min = [5.0, 1.0], max = [5.2, 9.0] }\n\
         [[robots]]\nname = \"R\"\nstart = [1.5, 5.0]\ngoal = [8.0, 5.0]\n",
    );
    let ws = Workspace::new(&sc.world);
    let params = ApfParams {
        q_star: 0.1,
        ..PAPER
    };
    let d = apf::descend(&ws, p(1.5, 5.), p(8., 5.), &params);
    let stall = d.stall.expect("blocked");
    assert_eq!(stall.reason, StallReason::Blocked);
    assert!(close(stall.at, p(4.5, 5.)));
    for w in d.points.windows(2) {
        assert!(ws.segment_free(w[0], w[1]));
    }
}

#[test]
fn descent_stalls_inside_a_u_shaped_trap() {
    // A U open towards the start (west), goal behind its closed east side.
    let sc = load_toml(
        "[workspace]\nwidth = 20.0\nheight = 20.0\nspherical = false\n\
         [[obstacles]]\nrect = { min = [12.0, 6.0], max = [13.0, 14.0] }\n\
         [[obstacles]]\nrect = { min = [6.0, 13.0], max = [13.0, 14.0] }\n\
         [[obstacles]]\nrect = { min = [6.0, 6.0], max = [13.0, 7.0] }\n\
         [[robots]]\nname = \"R\"\nstart = [3.0, 10.0]\ngoal = [17.0, 10.0]\n",
    );
    let ws = Workspace::new(&sc.world);
    let d = apf::descend(&ws, p(3., 10.), p(17., 10.), &PAPER);
    let stall = d.stall.expect("trapped in the U");
    // Trapped inside the U, at most on the face of its closed side (x = 12): the unit steps from
    // x = 3 land on it exactly, where eq. 2 is singular, and the next step would enter the wall.
    assert!(
        stall.at.x > 6.0 && stall.at.x <= 12.0 && stall.at.y > 7.0 && stall.at.y < 13.0,
        "{stall:?}"
    );
    // The step budget is not what stopped it.
    assert_ne!(stall.reason, StallReason::StepBudget);
}

#[test]
fn potential_grid_is_infinite_on_obstacles_and_lowest_at_the_goal() {
    let ws = disc_workspace();
    let goal = p(8., 2.);
    let g = apf::potential_grid(&ws, goal, &PAPER);
    assert_eq!((g.width, g.height), (ws.nx, ws.ny));
    assert_eq!(*g.get(5, 5), f32::INFINITY);
    let (mut best, mut at) = (f32::INFINITY, (0, 0));
    for y in 0..g.height {
        for x in 0..g.width {
            if *g.get(x, y) < best {
                best = *g.get(x, y);
                at = (x, y);
            }
        }
    }
    assert_eq!(at, (8, 2));
    // Node (2, 5): attraction ½ · 0.5 · (36 + 9) = 11.25; the disc is 2 away, boundary 2 away.
    assert!((*g.get(2, 5) - 11.25).abs() < 1e-5);
}
