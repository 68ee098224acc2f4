//! The offline phase end to end: the paper's scenario, the MovingAI maps, random scenarios and
//! the refusals.

use catswarm_core::geometry::Shape;
use catswarm_core::offline::{self, OfflinePath, PlanError};
use catswarm_core::scenario::{Boundary, Robot, World};
use catswarm_core::{Point, Scenario, Workspace};
use pathfinding::prelude::bfs;
use proptest::prelude::*;

use super::common::{load_toml, map_scenario, scen_len, try_load_toml};

/// Everything the contract and `OfflinePath` promise about one robot's path, checked against the
/// world as written (`World::segment_hits_static`, `World::inside`).
fn assert_path_ok(world: &World, r: &Robot, p: &OfflinePath) {
    let res = world.resolution;
    assert_eq!(
        p.points[0], r.start,
        "{}: does not start at the start",
        r.name
    );
    assert_eq!(
        *p.points.last().unwrap(),
        r.goal,
        "{}: does not end exactly at the goal",
        r.name
    );
    for (k, w) in p.points.windows(2).enumerate() {
        let d = w[0].distance(w[1]);
        assert!(
            d <= res + 1e-9,
            "{}: points {k}, {} are {d} apart (resolution {res})",
            r.name,
            k + 1
        );
        assert!(d > 1e-12, "{}: repeated point at {k}", r.name);
        assert!(
            world.inside(w[0]) && world.inside(w[1]),
            "{}: segment {k} leaves the workspace",
            r.name
        );
        assert!(
            !world.segment_hits_static(w[0], w[1]),
            "{}: segment {k} {:?} enters an obstacle",
            r.name,
            w
        );
    }
    let len: f64 = p.points.windows(2).map(|w| w[0].distance(w[1])).sum();
    assert!((len - p.length).abs() < 1e-9);
    assert!(p.length + 1e-9 >= r.start.distance(r.goal));
    assert!(p.apf_points >= 1 && p.apf_points <= p.points.len());
    assert_eq!(p.local_minimum, p.stuck_at.is_some());
    assert_eq!(p.local_minimum, p.stall_reason.is_some());
    if !p.local_minimum {
        assert_eq!(
            p.apf_points,
            p.points.len(),
            "{}: a path without local minimum is all APF",
            r.name
        );
    }
}

#[test]
fn paper_scenario_every_robot_plans_and_at_least_three_stall_in_a_local_minimum() {
    let sc = Scenario::paper();
    let ws = Workspace::new(&sc.world);
    let paths = offline::plan_all(&ws, &sc.robots, &sc.apf).expect("every paper robot has a path");
    for (r, p) in sc.robots.iter().zip(&paths) {
        assert_path_ok(&sc.world, r, p);
    }
    let stalled: Vec<&str> = sc
        .robots
        .iter()
        .zip(&paths)
        .filter(|(_, p)| p.local_minimum)
        .map(|(r, _)| r.name.as_str())
        .collect();
    assert!(stalled.len() >= 3, "only {stalled:?} stall");
    // The layout's wall of circles is there to trap R1-R3 (see scenarios/paper.toml).
    for name in ["R1", "R2", "R3"] {
        assert!(
            stalled.contains(&name),
            "{name} does not stall: {stalled:?}"
        );
    }
    // SS is the last APF point, and the A* part continues from it.
    for p in paths.iter().filter(|p| p.local_minimum) {
        assert_eq!(Some(p.points[p.apf_points - 1]), p.stuck_at);
    }
}

#[test]
fn paper_robots_in_open_space_follow_the_apf_alone() {
    // R4 (11, 4) → (7, 8): nothing in the way; the APF path is the straight line, 6 cells of
    // length 1 and a last step of 4√2 − 5 ≈ 0.657 into the goal.
    let sc = Scenario::paper();
    let ws = Workspace::new(&sc.world);
    let r4 = &sc.robots[3];
    let p = offline::plan_robot(&ws, r4, &sc.apf).unwrap();
    assert!(!p.local_minimum);
    assert_eq!(p.points.len(), 7);
    assert!((p.length - 32f64.sqrt()).abs() < 1e-9);
}

#[test]
fn robot_already_on_its_goal_gets_a_one_point_path() {
    let sc = load_toml(
        "[workspace]\nwidth = 6.0\nheight = 6.0\n[[robots]]\nname = \"still\"\nstart = [2.5, 2.5]\ngoal = [2.5, 2.5]\n",
    );
    let ws = Workspace::new(&sc.world);
    let p = offline::plan_robot(&ws, &sc.robots[0], &sc.apf).unwrap();
    assert_eq!(p.points, vec![Point::new(2.5, 2.5)]);
    assert_eq!((p.apf_points, p.local_minimum, p.length), (1, false, 0.0));
}

#[test]
fn plan_all_is_deterministic_and_equals_planning_robots_one_by_one() {
    let sc = map_scenario("room-32-32-4.map", "room-32-32-4-random-1.scen", 80);
    let ws = Workspace::new(&sc.world);
    let a = offline::plan_all(&ws, &sc.robots, &sc.apf).unwrap();
    let b = offline::plan_all(&ws, &sc.robots, &sc.apf).unwrap();
    assert_eq!(a, b);
    let one_by_one: Vec<OfflinePath> = sc
        .robots
        .iter()
        .map(|r| offline::plan_robot(&ws, r, &sc.apf).unwrap())
        .collect();
    assert_eq!(a, one_by_one);
}

#[test]
fn movingai_agents_all_get_free_paths_ending_on_their_goals() {
    for (map, scen) in [
        ("empty-8-8.map", "empty-8-8-random-1.scen"),
        ("random-32-32-10.map", "random-32-32-10-random-1.scen"),
        ("maze-32-32-2.map", "maze-32-32-2-random-1.scen"),
        ("room-32-32-4.map", "room-32-32-4-random-1.scen"),
    ] {
        let sc = map_scenario(map, scen, scen_len(scen).min(150));
        let ws = Workspace::new(&sc.world);
        let paths =
            offline::plan_all(&ws, &sc.robots, &sc.apf).unwrap_or_else(|e| panic!("{map}: {e}"));
        for (r, p) in sc.robots.iter().zip(&paths) {
            assert_path_ok(&sc.world, r, p);
        }
        if map.starts_with("maze") {
            // Corridors one cell wide: the APF cannot get far, A* completes the paths.
            assert!(paths.iter().filter(|p| p.local_minimum).count() > paths.len() / 2);
        }
    }
}

#[test]
fn goal_behind_a_wall_is_refused_as_a_different_region() {
    let sc = load_toml(
        "[workspace]\nwidth = 10.0\nheight = 6.0\nspherical = false\n\
         [[obstacles]]\nrect = { min = [4.6, -1.0], max = [5.4, 7.0] }\n\
         [[robots]]\nname = \"west\"\nstart = [1.0, 3.0]\ngoal = [3.0, 1.0]\n\
         [[robots]]\nname = \"cut-off\"\nstart = [1.0, 1.0]\ngoal = [9.0, 1.0]\n",
    );
    let ws = Workspace::new(&sc.world);
    assert!(offline::plan_robot(&ws, &sc.robots[0], &sc.apf).is_ok());
    let e: PlanError = offline::plan_robot(&ws, &sc.robots[1], &sc.apf).unwrap_err();
    assert_eq!(e.robot, "cut-off");
    assert!(
        e.reason
            .contains("goal unreachable from start: they are in different connected regions"),
        "{e}"
    );
    assert!(e.to_string().starts_with("robot cut-off: "));
    // plan_all reports that robot.
    let all = offline::plan_all(&ws, &sc.robots, &sc.apf).unwrap_err();
    assert_eq!(all, e);
}

#[test]
fn plan_all_reports_the_first_failing_robot_in_scenario_order() {
    let sc = load_toml(
        "[workspace]\nwidth = 10.0\nheight = 6.0\nspherical = false\n\
         [[obstacles]]\nrect = { min = [4.6, -1.0], max = [5.4, 7.0] }\n\
         [[robots]]\nname = \"a\"\nstart = [1.0, 1.0]\ngoal = [2.0, 5.0]\n\
         [[robots]]\nname = \"b\"\nstart = [1.0, 3.0]\ngoal = [9.0, 3.0]\n\
         [[robots]]\nname = \"c\"\nstart = [8.0, 1.0]\ngoal = [1.0, 5.0]\n",
    );
    let ws = Workspace::new(&sc.world);
    for _ in 0..5 {
        assert_eq!(
            offline::plan_all(&ws, &sc.robots, &sc.apf)
                .unwrap_err()
                .robot,
            "b"
        );
    }
}

#[test]
fn goal_sealed_in_a_box_without_grid_nodes_is_refused() {
    // A closed box of four thin walls around (5.5, 5.5), inside (5.2, 5.8)²: no grid node inside.
    let sc = load_toml(
        "[workspace]\nwidth = 10.0\nheight = 10.0\nspherical = false\n\
         [[obstacles]]\nrect = { min = [5.1, 5.1], max = [5.9, 5.2] }\n\
         [[obstacles]]\nrect = { min = [5.1, 5.8], max = [5.9, 5.9] }\n\
         [[obstacles]]\nrect = { min = [5.1, 5.1], max = [5.2, 5.9] }\n\
         [[obstacles]]\nrect = { min = [5.8, 5.1], max = [5.9, 5.9] }\n\
         [[robots]]\nname = \"boxed\"\nstart = [1.0, 1.0]\ngoal = [5.5, 5.5]\n",
    );
    let ws = Workspace::new(&sc.world);
    let e = offline::plan_robot(&ws, &sc.robots[0], &sc.apf).unwrap_err();
    assert_eq!(e.robot, "boxed");
    assert!(
        e.reason
            .contains("the goal [5.5, 5.5] cannot be joined to the planning grid"),
        "{e}"
    );
}

#[test]
fn connect_candidates_come_nearest_first_and_only_by_free_segments() {
    let sc = Scenario::paper();
    let ws = Workspace::new(&sc.world);
    for r in &sc.robots {
        let c = offline::connect_candidates(&ws, r.start);
        assert!(!c.is_empty(), "{}", r.name);
        let d: Vec<f64> = c
            .iter()
            .map(|&n| ws.node_point(n).distance(r.start))
            .collect();
        assert!(d.windows(2).all(|w| w[0] <= w[1]));
        assert!(c
            .iter()
            .all(|&n| ws.segment_free(r.start, ws.node_point(n))));
    }
}

/// A random scenario: a rect workspace with circles and rects, robots placed where the contract
/// allows (inside, off every obstacle and, when spherical, off every enclosing circle, starts and
/// goals at least 1 apart).
#[derive(Debug, Clone)]
struct RandomCase {
    width: f64,
    height: f64,
    resolution: f64,
    spherical: bool,
    circles: Vec<(f64, f64, f64)>,
    rects: Vec<(f64, f64, f64, f64)>,
    robots: Vec<(f64, f64, f64, f64)>,
}

fn random_case() -> impl Strategy<Value = RandomCase> {
    (
        8.0..24.0f64,
        8.0..24.0f64,
        prop_oneof![Just(1.0), Just(0.5), Just(0.7)],
        any::<bool>(),
    )
        .prop_flat_map(|(w, h, res, spherical)| {
            let circle = (0.0..w, 0.0..h, 0.3..3.0f64);
            let rect = (0.0..w, 0.0..h, 0.3..5.0f64, 0.3..5.0f64);
            let robot = (0.0..w, 0.0..h, 0.0..w, 0.0..h);
            (
                prop::collection::vec(circle, 0..7),
                prop::collection::vec(rect, 0..5),
                prop::collection::vec(robot, 1..8),
            )
                .prop_map(move |(circles, rects, robots)| RandomCase {
                    width: w,
                    height: h,
                    resolution: res,
                    spherical,
                    circles,
                    rects,
                    robots,
                })
        })
}

fn case_scenario(c: &RandomCase) -> Option<Scenario> {
    let world = World {
        width: c.width,
        height: c.height,
        resolution: c.resolution,
        boundary: Boundary::Rect,
        spherical: c.spherical,
        obstacles: c
            .circles
            .iter()
            .map(|&(x, y, r)| Shape::Circle {
                center: Point::new(x, y),
                radius: r,
            })
            .chain(c.rects.iter().map(|&(x, y, w, h)| Shape::Rect {
                min: Point::new(x, y),
                max: Point::new(x + w, y + h),
            }))
            .collect(),
        map: None,
    };
    let allowed = |p: Point| {
        world.inside(p)
            && world.clearance(p, 1e-3) >= 1e-3
            && !(world.spherical
                && world.obstacles.iter().any(|s| {
                    let (c, r) = s.enclosing_circle();
                    !matches!(s, Shape::Circle { .. }) && p.distance(c) <= r + 1e-3
                }))
    };
    let mut text = format!(
        "[workspace]\nwidth = {}\nheight = {}\nresolution = {}\nspherical = {}\n",
        c.width, c.height, c.resolution, c.spherical
    );
    for &(x, y, r) in &c.circles {
        text += &format!("[[obstacles]]\ncircle = {{ center = [{x}, {y}], radius = {r} }}\n");
    }
    for &(x, y, w, h) in &c.rects {
        text += &format!(
            "[[obstacles]]\nrect = {{ min = [{x}, {y}], max = [{}, {}] }}\n",
            x + w,
            y + h
        );
    }
    let (mut starts, mut goals): (Vec<Point>, Vec<Point>) = (Vec::new(), Vec::new());
    for &(sx, sy, gx, gy) in &c.robots {
        let (s, g) = (Point::new(sx, sy), Point::new(gx, gy));
        let apart = |v: &[Point], p: Point| v.iter().all(|q| q.distance(p) >= 1.01);
        if allowed(s) && allowed(g) && apart(&starts, s) && apart(&goals, g) {
            text += &format!(
                "[[robots]]\nname = \"r{}\"\nstart = [{sx}, {sy}]\ngoal = [{gx}, {gy}]\n",
                starts.len()
            );
            starts.push(s);
            goals.push(g);
        }
    }
    if starts.is_empty() {
        return None;
    }
    try_load_toml(&text).ok()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn random_scenarios_plan_free_paths_or_refuse_with_a_reason(case in random_case()) {
        let sc = case_scenario(&case);
        prop_assume!(sc.is_some());
        let sc = sc.unwrap();
        let ws = Workspace::new(&sc.world);
        for r in &sc.robots {
            match offline::plan_robot(&ws, r, &sc.apf) {
                Ok(p) => assert_path_ok(&sc.world, r, &p),
                Err(e) => {
                    prop_assert_eq!(&e.robot, &r.name);
                    prop_assert!(!e.reason.is_empty());
                    if e.reason.contains("different connected regions") {
                        // The grid really does not join the start to the goal.
                        let (s, g) = (offline::connect_candidates(&ws, r.start), offline::connect_candidates(&ws, r.goal));
                        prop_assert!(!s.is_empty() && !g.is_empty());
                        let joined = bfs(&s[0], |&n| ws.neighbors(n).map(|(m, _)| m).collect::<Vec<_>>(), |&n| n == g[0]);
                        prop_assert!(joined.is_none(), "{}: refused, but the grid joins start and goal", r.name);
                    } else {
                        prop_assert!(e.reason.contains("cannot be joined to the planning grid"), "{}", e.reason);
                    }
                }
            }
        }
    }
}
