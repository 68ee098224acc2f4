//! The verifier: one valid run with no violation, one planted fault per violation kind of the
//! contract (and the faults only a continuous check sees), `parse_csv`'s errors, and agreement
//! with the outside checker `shared/tools/check.py`.

mod blocks;
mod boundary;
mod checkpy;
mod csv;

use catswarm_core::scenario::{Format, Scenario, Source};
use catswarm_core::verify::{verify, Trajectories, ViolationKind};
use catswarm_core::Point;

/// A scenario (TOML, with its map's text when it names one), trajectories, and what the verifier
/// must find: `(kind, step, agents)`.
pub struct Case {
    pub name: &'static str,
    pub toml: String,
    pub map: Option<&'static str>,
    pub traj: Trajectories,
    pub expect: Vec<(ViolationKind, usize, Vec<&'static str>)>,
}

impl Case {
    pub fn scenario(&self) -> Scenario {
        load(&self.toml, self.map)
    }

    /// Runs the verifier and compares with `expect`.
    pub fn check(&self) {
        let v = verify(&self.scenario(), &self.traj);
        let got: Vec<(ViolationKind, usize, Vec<String>)> = v
            .violations
            .iter()
            .map(|x| (x.kind, x.step, x.agents.clone()))
            .collect();
        let want: Vec<(ViolationKind, usize, Vec<String>)> = self
            .expect
            .iter()
            .map(|(k, s, a)| (*k, *s, a.iter().map(|n| n.to_string()).collect()))
            .collect();
        assert_eq!(got, want, "case {}", self.name);
    }
}

pub const MAP_NAME: &str = "m.map";

pub fn load(toml: &str, map: Option<&str>) -> Scenario {
    try_load(toml, map).unwrap_or_else(|e| panic!("test scenario is invalid: {e}"))
}

pub fn try_load(
    toml: &str,
    map: Option<&str>,
) -> Result<Scenario, catswarm_core::scenario::InputError> {
    let src = Source {
        path: "test.toml",
        stem: "test",
        text: toml,
        format: Format::Toml,
    };
    Scenario::load(src, &mut |name| match map {
        Some(text) if name == MAP_NAME => Ok((name.to_string(), text.to_string())),
        _ => Err(format!("no file {name}")),
    })
}

fn p(x: f64, y: f64) -> Point {
    Point::new(x, y)
}

fn track(points: &[(f64, f64)], len: usize) -> Vec<Point> {
    let mut t: Vec<Point> = points.iter().map(|&(x, y)| p(x, y)).collect();
    let last = *t.last().expect("a track has a point");
    t.resize(len, last);
    t
}

/// From `a`, `n` moves of `d`, then waiting; `len` positions in all.
fn walk(a: (f64, f64), d: (f64, f64), n: usize, len: usize) -> Vec<Point> {
    let pts: Vec<(f64, f64)> = (0..=n)
        .map(|k| (a.0 + d.0 * k as f64, a.1 + d.1 * k as f64))
        .collect();
    track(&pts, len)
}

fn robot(name: &str, start: (f64, f64), goal: (f64, f64)) -> String {
    format!(
        "[[robots]]\nname = \"{name}\"\nstart = [{:?}, {:?}]\ngoal = [{:?}, {:?}]\n",
        start.0, start.1, goal.0, goal.1
    )
}

const STEPS: usize = 7;

/// A 20 x 20 rect with one static obstacle of each shape, a moving block and six robots: A, B, C
/// in the open, D beside the circle, E beside the rect, F beside the polygon.
fn base_toml() -> String {
    let mut s = String::from(
        "name = \"base\"\n[workspace]\nwidth = 20.0\nheight = 20.0\nspherical = false\n\
         [[obstacles]]\ncircle = { center = [10.0, 10.0], radius = 1.5 }\n\
         [[obstacles]]\nrect = { min = [2.0, 14.0], max = [4.0, 16.0] }\n\
         [[obstacles]]\npolygon = [[14.0, 2.0], [18.0, 2.0], [16.0, 6.0]]\n\
         [[moving_obstacles]]\nname = \"M1\"\ncenter = [10.0, 17.0]\nsize = [1.0, 1.0]\nvelocity = [1.0, 0.0]\n",
    );
    for r in [
        robot("A", (1.0, 1.0), (6.0, 1.0)),
        robot("B", (1.0, 3.0), (6.0, 3.0)),
        robot("C", (1.0, 5.0), (6.0, 5.0)),
        robot("D", (7.5, 10.0), (7.5, 13.0)),
        robot("E", (1.0, 15.0), (1.0, 18.0)),
        robot("F", (13.0, 1.0), (13.0, 5.0)),
    ] {
        s.push_str(&r);
    }
    s
}

fn base_traj() -> Trajectories {
    let n = STEPS + 1;
    Trajectories {
        robots: vec![
            walk((1.0, 1.0), (1.0, 0.0), 5, n),
            walk((1.0, 3.0), (1.0, 0.0), 5, n),
            walk((1.0, 5.0), (1.0, 0.0), 5, n),
            walk((7.5, 10.0), (0.0, 1.0), 3, n),
            walk((1.0, 15.0), (0.0, 1.0), 3, n),
            walk((13.0, 1.0), (0.0, 1.0), 4, n),
        ],
        blocks: vec![walk((10.0, 17.0), (1.0, 0.0), STEPS, n)],
    }
}

fn base_case(name: &'static str) -> Case {
    Case {
        name,
        toml: base_toml(),
        map: None,
        traj: base_traj(),
        expect: vec![],
    }
}

use ViolationKind::*;

pub fn case_valid() -> Case {
    base_case("valid")
}

pub fn case_not_at_start() -> Case {
    let mut c = base_case("not-at-start");
    c.traj.robots[0][0] = p(1.0, 1.0 + 1e-5);
    c.expect = vec![(NotAtStart, 0, vec!["A"])];
    c
}

pub fn case_outside_rect() -> Case {
    let mut c = base_case("outside-rect");
    c.traj.robots[2] = track(
        &[(1.0, 5.0), (0.5, 5.0), (-0.2, 5.0), (0.5, 5.0), (1.0, 5.0)],
        STEPS + 1,
    );
    c.expect = vec![(OutsideWorkspace, 2, vec!["C"])];
    c
}

pub fn case_speed() -> Case {
    let mut c = base_case("speed");
    c.traj.robots[1] = track(
        &[
            (1.0, 3.0),
            (2.0, 3.0),
            (3.0, 3.0),
            (4.5, 3.0),
            (5.5, 3.0),
            (6.0, 3.0),
        ],
        STEPS + 1,
    );
    c.expect = vec![(Speed, 3, vec!["B"])];
    c
}

pub fn case_static_circle() -> Case {
    let mut c = base_case("static-circle");
    c.traj.robots[3] = track(
        &[
            (7.5, 10.0),
            (8.8, 10.5),
            (7.5, 11.0),
            (7.5, 12.0),
            (7.5, 13.0),
        ],
        STEPS + 1,
    );
    // Both moves cross the disc: into (8.8, 10.5), 1.3 from its centre, and out again.
    c.expect = vec![
        (RobotStaticObstacle, 1, vec!["D"]),
        (RobotStaticObstacle, 2, vec!["D"]),
    ];
    c
}

pub fn case_static_rect() -> Case {
    let mut c = base_case("static-rect");
    // Step 1 only touches the rect's edge x = 2 (allowed); step 2 enters, step 3 comes back out.
    c.traj.robots[4] = track(
        &[
            (1.0, 15.0),
            (2.0, 15.0),
            (2.5, 15.0),
            (1.5, 15.0),
            (1.0, 16.0),
            (1.0, 17.0),
            (1.0, 18.0),
        ],
        STEPS + 1,
    );
    c.expect = vec![
        (RobotStaticObstacle, 2, vec!["E"]),
        (RobotStaticObstacle, 3, vec!["E"]),
    ];
    c
}

pub fn case_static_polygon_corner() -> Case {
    let mut c = base_case("static-polygon-corner");
    // Step 3 cuts the triangle's corner at (14, 2), starting and ending outside it.
    c.traj.robots[5] = track(
        &[
            (13.0, 1.0),
            (13.3, 2.0),
            (13.8, 2.3),
            (14.6, 1.9),
            (14.6, 1.2),
        ],
        STEPS + 1,
    );
    c.expect = vec![(RobotStaticObstacle, 3, vec!["F"])];
    c
}

/// Several faults at once, in one scenario: the order is step, kind, agents.
pub fn case_mixed() -> Case {
    let mut c = base_case("mixed");
    c.traj.robots[0][0] = p(1.0, 1.0 + 1e-5);
    c.traj.robots[1] = track(
        &[
            (1.0, 3.0),
            (2.0, 3.0),
            (3.0, 3.0),
            (4.5, 3.0),
            (5.5, 3.0),
            (6.0, 3.0),
        ],
        STEPS + 1,
    );
    // C comes within 0.5 of B at step 3 (B is at (4.5, 3)).
    c.traj.robots[2] = track(
        &[
            (1.0, 5.0),
            (2.0, 4.5),
            (3.0, 4.1),
            (4.0, 3.4),
            (5.0, 4.4),
            (6.0, 5.0),
        ],
        STEPS + 1,
    );
    c.traj.robots[4] = track(
        &[
            (1.0, 15.0),
            (2.0, 15.0),
            (2.5, 15.0),
            (1.5, 15.0),
            (1.0, 16.0),
            (1.0, 17.0),
            (1.0, 18.0),
        ],
        STEPS + 1,
    );
    c.expect = vec![
        (NotAtStart, 0, vec!["A"]),
        (RobotStaticObstacle, 2, vec!["E"]),
        (RobotRobot, 3, vec!["B", "C"]),
        (RobotStaticObstacle, 3, vec!["E"]),
        (Speed, 3, vec!["B"]),
        (RobotRobot, 4, vec!["B", "C"]),
    ];
    c
}

/// Two pairs one separation apart at every whole step: `q2`/`q10` swap places, `r1`/`r2` cross
/// diagonally. Only the motion between steps brings them together.
pub fn case_swap_and_crossing() -> Case {
    let mut toml = String::from("name = \"pairs\"\n[workspace]\nwidth = 20.0\nheight = 20.0\n");
    for r in [
        robot("q2", (5.0, 5.0), (6.0, 5.0)),
        robot("q10", (6.0, 5.0), (5.0, 5.0)),
        robot("r1", (5.0, 8.0), (6.0, 9.0)),
        robot("r2", (6.0, 8.0), (5.0, 9.0)),
        robot("s1", (10.0, 10.0), (11.0, 10.0)),
        robot("s2", (10.0, 11.0), (11.0, 11.0)),
    ] {
        toml.push_str(&r);
    }
    Case {
        name: "swap-and-crossing",
        toml,
        map: None,
        traj: Trajectories {
            robots: vec![
                track(&[(5.0, 5.0), (6.0, 5.0)], 3),
                track(&[(6.0, 5.0), (5.0, 5.0)], 3),
                track(&[(5.0, 8.0), (6.0, 9.0)], 3),
                track(&[(6.0, 8.0), (5.0, 9.0)], 3),
                // Exactly one separation apart, side by side in lockstep: allowed.
                track(&[(10.0, 10.0), (11.0, 10.0)], 3),
                track(&[(10.0, 11.0), (11.0, 11.0)], 3),
            ],
            blocks: vec![],
        },
        // Names in string order, as check.py pairs them: "q10" < "q2".
        expect: vec![
            (RobotRobot, 1, vec!["q10", "q2"]),
            (RobotRobot, 1, vec!["r1", "r2"]),
        ],
    }
}

/// K passes through block M between two steps (0.55 from it before and after); L stands 0.3
/// from the block at step 2.
pub fn case_through_block() -> Case {
    let mut toml = String::from(
        "name = \"block\"\n[workspace]\nwidth = 20.0\nheight = 20.0\n\
         [[moving_obstacles]]\nname = \"M\"\ncenter = [10.0, 3.0]\nsize = [1.0, 1.0]\nvelocity = [1.0, 0.0]\n",
    );
    toml.push_str(&robot("K", (11.05, 3.0), (9.95, 3.0)));
    toml.push_str(&robot("L", (12.0, 5.0), (12.0, 3.8)));
    Case {
        name: "through-block",
        toml,
        map: None,
        traj: Trajectories {
            robots: vec![
                track(&[(11.05, 3.0), (9.95, 3.0)], 4),
                track(&[(12.0, 5.0), (12.0, 4.0), (12.0, 3.8)], 4),
            ],
            blocks: vec![walk((10.0, 3.0), (1.0, 0.0), 3, 4)],
        },
        expect: vec![
            (RobotMovingObstacle, 1, vec!["K", "M"]),
            (RobotMovingObstacle, 2, vec!["L", "M"]),
            (RobotMovingObstacle, 3, vec!["L", "M"]),
        ],
    }
}

pub const MAP: &str = "type octile\nheight 4\nwidth 5\nmap\n.....\n.@...\n.....\n.....\n";

/// On a map with cell (1, 1) blocked: A's diagonal (0, 1) → (1, 2) cuts the blocked cell's
/// corner (0.5, 1.5); B's diagonal among free cells is fine; C steps off the map.
pub fn case_map_corner() -> Case {
    let mut toml = format!("name = \"map\"\n[workspace]\nmap = \"{MAP_NAME}\"\n");
    toml.push_str(&robot("A", (0.0, 1.0), (1.0, 2.0)));
    toml.push_str(&robot("B", (3.0, 3.0), (4.0, 2.0)));
    toml.push_str(&robot("C", (4.0, 0.0), (4.0, 0.0)));
    Case {
        name: "map-corner",
        toml,
        map: Some(MAP),
        traj: Trajectories {
            robots: vec![
                track(&[(0.0, 1.0), (1.0, 2.0)], 3),
                track(&[(3.0, 3.0), (4.0, 2.0)], 3),
                track(&[(4.0, 0.0), (4.0, 0.0), (4.5, 0.0)], 3),
            ],
            blocks: vec![],
        },
        expect: vec![
            (RobotStaticObstacle, 1, vec!["A"]),
            (OutsideWorkspace, 2, vec!["C"]),
        ],
    }
}

/// In the circular workspace (centre (10, 10), radius 10), (2.8, 2.8) lies inside the square but
/// outside the circle.
pub fn case_circle_exit() -> Case {
    let mut toml = String::from(
        "name = \"circle\"\n[workspace]\nwidth = 20.0\nheight = 20.0\nboundary = \"circle\"\n",
    );
    toml.push_str(&robot("A", (3.5, 3.5), (4.0, 4.0)));
    Case {
        name: "circle-exit",
        toml,
        map: None,
        traj: Trajectories {
            robots: vec![track(&[(3.5, 3.5), (2.8, 2.8), (3.5, 3.5), (4.0, 4.0)], 4)],
            blocks: vec![],
        },
        expect: vec![(OutsideWorkspace, 1, vec!["A"])],
    }
}

/// A move skimming the apex of a triangle by 0.01: the inside chord (0.01 long) falls between
/// two of check.py's 33 samples, so check.py does not see what the exact test does.
pub fn case_polygon_sliver() -> Case {
    let mut toml = String::from(
        "name = \"sliver\"\n[workspace]\nwidth = 20.0\nheight = 20.0\nspherical = false\n\
         [[obstacles]]\npolygon = [[14.0, 2.0], [18.0, 2.0], [16.0, 6.0]]\n",
    );
    toml.push_str(&robot("A", (15.32, 5.99), (16.72, 5.99)));
    Case {
        name: "polygon-sliver",
        toml,
        map: None,
        traj: Trajectories {
            robots: vec![track(&[(15.32, 5.99), (16.72, 5.99)], 2)],
            blocks: vec![],
        },
        expect: vec![(RobotStaticObstacle, 1, vec!["A"])],
    }
}

/// A jumps 18 units in one step, straight through B: a speed violation, and a robot-robot one
/// that check.py's hash (sized for legal moves) cannot see; the verifier's hash keeps such movers
/// apart and compares them with everyone.
pub fn case_teleport_through() -> Case {
    let mut toml = String::from("name = \"teleport\"\n[workspace]\nwidth = 20.0\nheight = 20.0\n");
    toml.push_str(&robot("A", (1.0, 10.0), (19.0, 10.0)));
    toml.push_str(&robot("B", (10.0, 10.0), (10.0, 10.0)));
    Case {
        name: "teleport-through",
        toml,
        map: None,
        traj: Trajectories {
            robots: vec![
                track(&[(1.0, 10.0), (19.0, 10.0)], 2),
                track(&[(10.0, 10.0)], 2),
            ],
            blocks: vec![],
        },
        expect: vec![(RobotRobot, 1, vec!["A", "B"]), (Speed, 1, vec!["A"])],
    }
}

/// Every case on which check.py and this verifier must agree.
pub fn agreeing_cases() -> Vec<Case> {
    vec![
        case_valid(),
        case_not_at_start(),
        case_outside_rect(),
        case_speed(),
        case_static_circle(),
        case_static_rect(),
        case_static_polygon_corner(),
        case_mixed(),
        case_swap_and_crossing(),
        case_through_block(),
        case_map_corner(),
        case_circle_exit(),
    ]
}

#[test]
fn valid_run_has_no_violation_and_every_robot_arrives() {
    let c = case_valid();
    let v = verify(&c.scenario(), &c.traj);
    assert!(v.violations.is_empty(), "{:?}", v.violations);
    assert_eq!(v.reached, vec![true; 6]);
    assert_eq!(v.steps, STEPS);
}

#[test]
fn not_at_start_is_caught() {
    case_not_at_start().check();
}

#[test]
fn outside_rect_is_caught() {
    case_outside_rect().check();
}

#[test]
fn outside_circle_inside_its_square_is_caught() {
    case_circle_exit().check();
}

#[test]
fn speed_is_caught_and_a_full_diagonal_is_not() {
    case_speed().check();
    let mut c = case_valid();
    c.traj.robots[0] = track(
        &[
            (1.0, 1.0),
            (2.0, 2.0),
            (3.0, 1.0),
            (4.0, 1.0),
            (5.0, 1.0),
            (6.0, 1.0),
        ],
        STEPS + 1,
    );
    c.check();
}

#[test]
fn crossing_a_circle_is_caught() {
    case_static_circle().check();
}

#[test]
fn passing_a_circle_at_its_radius_is_allowed() {
    let mut c = case_valid();
    // x = 8.5 is exactly the disc's left edge.
    c.traj.robots[3] = track(
        &[
            (7.5, 10.0),
            (8.5, 9.0),
            (8.5, 11.0),
            (7.5, 12.0),
            (7.5, 13.0),
        ],
        STEPS + 1,
    );
    // The move (8.5, 9) -> (8.5, 11) is 2 long: a speed violation, but not an obstacle one.
    c.expect = vec![(Speed, 2, vec!["D"])];
    c.check();
}

#[test]
fn entering_a_rect_is_caught_and_touching_it_is_not() {
    case_static_rect().check();
}

#[test]
fn cutting_a_polygon_corner_is_caught() {
    case_static_polygon_corner().check();
}

#[test]
fn skimming_a_polygon_between_samples_is_caught() {
    case_polygon_sliver().check();
}

#[test]
fn diagonal_cutting_a_blocked_cells_corner_is_caught() {
    case_map_corner().check();
}

#[test]
fn swap_and_crossing_between_whole_steps_are_caught() {
    case_swap_and_crossing().check();
}

#[test]
fn a_robot_jumping_through_another_is_caught() {
    case_teleport_through().check();
}

#[test]
fn passing_through_a_block_between_steps_is_caught() {
    case_through_block().check();
}

#[test]
fn violations_are_sorted_by_step_kind_agents() {
    case_mixed().check();
}

#[test]
fn distances_are_measured() {
    let c = case_through_block();
    let v = verify(&c.scenario(), &c.traj);
    assert_eq!(v.violations[0].distance, Some(0.0));
    assert!((v.violations[1].distance.unwrap() - 0.3).abs() < 1e-9);
    let c = case_speed();
    let v = verify(&c.scenario(), &c.traj);
    assert!((v.violations[0].distance.unwrap() - 1.5).abs() < 1e-12);
    let c = case_swap_and_crossing();
    let v = verify(&c.scenario(), &c.traj);
    assert!(v.violations.iter().all(|x| x.distance == Some(0.0)));
}

#[test]
fn reached_looks_at_the_last_position() {
    let mut c = case_valid();
    c.traj.robots[0][STEPS] = p(6.0, 1.0 + 2e-6);
    let v = verify(&c.scenario(), &c.traj);
    assert_eq!(v.reached, [false, true, true, true, true, true]);
}

/// Random walks of 200 robots, with a few teleports (speed violations that the hash cannot hold):
/// the hash must find exactly the pairs that comparing every pair finds.
#[test]
fn robot_robot_hash_matches_every_pair() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut toml = String::from("name = \"crowd\"\n[workspace]\nwidth = 60.0\nheight = 60.0\n");
    let mut starts = Vec::new();
    for i in 0..200 {
        let s = (2.0 + 3.0 * (i % 15) as f64, 2.0 + 3.0 * (i / 15) as f64);
        toml.push_str(&robot(&format!("r{i}"), s, s));
        starts.push(p(s.0, s.1));
    }
    let sc = load(&toml, None);
    let steps = 60;
    let robots: Vec<Vec<Point>> = starts
        .iter()
        .map(|&s| {
            let mut t = vec![s];
            for _ in 0..steps {
                let last = *t.last().unwrap();
                let next = if rng.gen_bool(0.01) {
                    p(rng.gen_range(0.0..60.0), rng.gen_range(0.0..60.0))
                } else {
                    let d = p(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0));
                    (last + d).clamp(Point::ZERO, Point::splat(60.0))
                };
                t.push(next);
            }
            t
        })
        .collect();
    let traj = Trajectories {
        robots,
        blocks: vec![],
    };
    let got: Vec<(usize, Vec<String>)> = verify(&sc, &traj)
        .violations
        .into_iter()
        .filter(|v| v.kind == RobotRobot)
        .map(|v| (v.step, v.agents))
        .collect();
    let mut want = Vec::new();
    for t in 0..=steps {
        for i in 0..200 {
            for j in i + 1..200 {
                let r = &traj.robots;
                let (a0, b0) = if t == 0 {
                    (r[i][0], r[j][0])
                } else {
                    (r[i][t - 1], r[j][t - 1])
                };
                let (rel0, rel1) = (a0 - b0, r[i][t] - r[j][t]);
                // The relative motion is linear: minimise |rel0 + s (rel1 - rel0)| over s in [0, 1].
                let d = rel1 - rel0;
                let s = if d.length_squared() == 0.0 {
                    0.0
                } else {
                    (-rel0.dot(d) / d.length_squared()).clamp(0.0, 1.0)
                };
                if (rel0 + d * s).length() < 1.0 - 1e-7 {
                    let (a, b) = (sc.robots[i].name.clone(), sc.robots[j].name.clone());
                    want.push((t, if a <= b { vec![a, b] } else { vec![b, a] }));
                }
            }
        }
    }
    want.sort();
    assert!(
        want.len() > 20,
        "the crowd should collide now and then ({} pairs)",
        want.len()
    );
    assert_eq!(got, want);
}
