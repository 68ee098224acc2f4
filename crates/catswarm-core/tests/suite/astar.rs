//! A* against the MovingAI optimal lengths and the `pathfinding` crate; the distance field
//! against A*.

use std::ops::Add;

use catswarm_core::offline::astar::{self, Search};
use catswarm_core::workspace::DIRS;
use catswarm_core::{Point, Workspace};
use pathfinding::num_traits::Zero;
use pathfinding::prelude::{astar as pf_astar, dijkstra_all};
use proptest::prelude::*;

use super::common::{load_toml, map_scenario, scen_len};

/// An f64 cost ordered by `total_cmp`, so `pathfinding` can use exact float costs.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Cost(f64);
impl Eq for Cost {}
impl PartialOrd for Cost {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Cost {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0)
    }
}
impl Add for Cost {
    type Output = Cost;
    fn add(self, o: Cost) -> Cost {
        Cost(self.0 + o.0)
    }
}
impl Zero for Cost {
    fn zero() -> Cost {
        Cost(0.0)
    }
    fn is_zero(&self) -> bool {
        self.0 == 0.0
    }
}

const MAPS: [(&str, &str); 4] = [
    ("empty-8-8.map", "empty-8-8-random-1.scen"),
    ("random-32-32-10.map", "random-32-32-10-random-1.scen"),
    ("maze-32-32-2.map", "maze-32-32-2-random-1.scen"),
    ("room-32-32-4.map", "room-32-32-4-random-1.scen"),
];

/// The node path is a chain of free moves and its cost is their length.
fn assert_valid_path(ws: &Workspace, path: &[usize], cost: f64) {
    let mut sum = 0.0;
    for w in path.windows(2) {
        let step = ws.neighbors(w[0]).find(|&(m, _)| m == w[1]);
        let (_, c) = step.unwrap_or_else(|| panic!("{} -> {} is not a free move", w[0], w[1]));
        sum += c;
    }
    assert!(
        (sum - cost).abs() < 1e-9,
        "path length {sum} vs reported cost {cost}"
    );
}

#[test]
fn astar_lengths_equal_movingai_optimal_lengths() {
    for (map, scen) in MAPS {
        let sc = map_scenario(map, scen, scen_len(scen));
        let ws = Workspace::new(&sc.world);
        let mut search = Search::new(ws.len());
        for r in &sc.robots {
            let (s, t) = (ws.nearest_node(r.start), ws.nearest_node(r.goal));
            let (path, cost) = search
                .astar(&ws, s, t)
                .unwrap_or_else(|| panic!("{map} {}: no path", r.name));
            let want = r.optimal_length.expect("from a .scen");
            assert!(
                (cost - want).abs() < 1e-6,
                "{map} {}: A* {cost}, optimal {want}",
                r.name
            );
            assert_eq!((path[0], *path.last().unwrap()), (s, t));
            assert_valid_path(&ws, &path, cost);
        }
    }
}

/// Successors on a MovingAI map straight from its cells, independent of `Workspace`: 8 moves, a
/// diagonal only when both cells beside it are free (no corner cutting).
fn map_successors(
    map: &catswarm_core::mapf::GridMap,
    (x, y): (i64, i64),
) -> Vec<((i64, i64), Cost)> {
    let free = |x: i64, y: i64| !map.is_blocked(x, y);
    DIRS.iter()
        .filter_map(|&(dx, dy)| {
            let (a, b) = (x + dx, y + dy);
            let ok = free(a, b) && (dx == 0 || dy == 0 || (free(x + dx, y) && free(x, y + dy)));
            let cost = if dx != 0 && dy != 0 {
                std::f64::consts::SQRT_2
            } else {
                1.0
            };
            ok.then_some(((a, b), Cost(cost)))
        })
        .collect()
}

#[test]
fn astar_agrees_with_pathfinding_on_maps_built_from_the_cells() {
    for (map, scen) in MAPS {
        let sc = map_scenario(map, scen, 60.min(scen_len(scen)));
        let ws = Workspace::new(&sc.world);
        let cells = sc.map().expect("a map").clone();
        for r in &sc.robots {
            let (s, t) = (
                (r.start.x as i64, r.start.y as i64),
                (r.goal.x as i64, r.goal.y as i64),
            );
            let octile = |&(x, y): &(i64, i64)| {
                let (dx, dy) = ((x - t.0).abs() as f64, (y - t.1).abs() as f64);
                Cost(dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy))
            };
            let (_, want) = pf_astar(&s, |&n| map_successors(&cells, n), octile, |&n| n == t)
                .expect("solvable");
            let (_, got) = astar::astar(&ws, ws.nearest_node(r.start), ws.nearest_node(r.goal))
                .expect("solvable");
            assert!(
                (got - want.0).abs() < 1e-9,
                "{map} {}: ours {got}, pathfinding {}",
                r.name,
                want.0
            );
        }
    }
}

/// A rect workspace with random circles, at resolution 0.5.
fn random_workspace(circles: &[(f64, f64, f64)]) -> Workspace {
    let mut text = String::from("[workspace]\nwidth = 12.0\nheight = 9.0\nresolution = 0.5\n");
    for (x, y, r) in circles {
        text += &format!("[[obstacles]]\ncircle = {{ center = [{x}, {y}], radius = {r} }}\n");
    }
    text += "[[robots]]\nname = \"R\"\nstart = [0.0, 0.0]\ngoal = [12.0, 9.0]\n";
    match super::common::try_load_toml(&text) {
        Ok(sc) => Workspace::new(&sc.world),
        // A circle over a corner robot: drop the circles.
        Err(_) => random_workspace(&[]),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn astar_agrees_with_pathfinding_on_random_workspaces(
        circles in prop::collection::vec((0.0..12.0f64, 0.0..9.0f64, 0.3..2.0f64), 0..10),
        a in 0usize..25 * 19,
        b in 0usize..25 * 19,
    ) {
        let ws = random_workspace(&circles);
        let h = |n: &usize| Cost(astar::octile(&ws, *n, b));
        let want = if ws.free.data[a] && ws.free.data[b] {
            pf_astar(&a, |&n| ws.neighbors(n).map(|(m, c)| (m, Cost(c))).collect::<Vec<_>>(), h, |&n| n == b)
        } else {
            None
        };
        let got = astar::astar(&ws, a, b);
        match (got, want) {
            (None, None) => {}
            (Some((path, cost)), Some((_, c))) => {
                prop_assert!((cost - c.0).abs() < 1e-9, "ours {}, pathfinding {}", cost, c.0);
                assert_valid_path(&ws, &path, cost);
            }
            (g, w) => prop_assert!(false, "ours {:?}, pathfinding {:?}", g.map(|x| x.1), w.map(|x| x.1)),
        }
    }

    #[test]
    fn distance_field_equals_pathfinding_dijkstra_from_the_goal(
        circles in prop::collection::vec((0.0..12.0f64, 0.0..9.0f64, 0.3..2.0f64), 0..10),
        goal in 0usize..25 * 19,
    ) {
        let ws = random_workspace(&circles);
        let field = astar::distance_field(&ws, goal);
        if !ws.free.data[goal] {
            prop_assert!(field.data.iter().all(|d| d.is_infinite()));
        } else {
            let all = dijkstra_all(&goal, |&n| ws.neighbors(n).map(|(m, c)| (m, Cost(c))).collect::<Vec<_>>());
            for n in 0..ws.len() {
                let want = if n == goal { Some(0.0) } else { all.get(&n).map(|(_, c)| c.0) };
                match want {
                    Some(w) => prop_assert!((field.data[n] as f64 - w).abs() < 1e-4, "node {}: {} vs {}", n, field.data[n], w),
                    None => prop_assert!(field.data[n].is_infinite(), "node {} unreachable but {}", n, field.data[n]),
                }
            }
        }
    }
}

#[test]
fn distance_field_matches_astar_on_a_maze() {
    let sc = map_scenario("maze-32-32-2.map", "maze-32-32-2-random-1.scen", 20);
    let ws = Workspace::new(&sc.world);
    let mut search = Search::new(ws.len());
    for r in &sc.robots {
        let goal = ws.nearest_node(r.goal);
        let field = astar::distance_field(&ws, goal);
        let start = ws.nearest_node(r.start);
        let (_, cost) = search.astar(&ws, start, goal).expect("solvable");
        assert!((field.data[start] as f64 - cost).abs() < 1e-4);
        assert_eq!(field.data[goal], 0.0);
        // Blocked cells are unreachable.
        for n in 0..ws.len() {
            if !ws.free.data[n] {
                assert!(field.data[n].is_infinite());
            }
        }
    }
}

#[test]
fn astar_returns_none_across_a_wall_and_then_knows_the_region_it_exhausted() {
    // A wall from bottom to top at x ∈ [4.6, 5.4] splits a 10 × 6 workspace in two.
    let sc = load_toml(
        "[workspace]\nwidth = 10.0\nheight = 6.0\nspherical = false\n\
         [[obstacles]]\nrect = { min = [4.6, -1.0], max = [5.4, 7.0] }\n\
         [[robots]]\nname = \"R\"\nstart = [1.0, 1.0]\ngoal = [9.0, 1.0]\n",
    );
    let ws = Workspace::new(&sc.world);
    let (a, b) = (
        ws.nearest_node(Point::new(1., 1.)),
        ws.nearest_node(Point::new(9., 1.)),
    );
    let mut search = Search::new(ws.len());
    assert!(search.astar(&ws, a, b).is_none());
    // It closed the whole western region, with optimal costs.
    let west = ws.nearest_node(Point::new(4., 5.));
    assert!(search.reached(west) && !search.reached(b));
    let (_, c) = search.path_to(west).expect("closed");
    // From (1, 1) to (4, 5): three diagonal moves and one straight.
    assert!((c - (1.0 + 3.0 * std::f64::consts::SQRT_2)).abs() < 1e-9);
}

#[test]
fn astar_is_deterministic_between_equal_cost_paths() {
    let sc = map_scenario("empty-8-8.map", "empty-8-8-random-1.scen", 10);
    let ws = Workspace::new(&sc.world);
    let mut s1 = Search::new(ws.len());
    for r in &sc.robots {
        let (s, t) = (ws.nearest_node(r.start), ws.nearest_node(r.goal));
        let first = s1.astar(&ws, s, t);
        assert_eq!(first, astar::astar(&ws, s, t));
        assert_eq!(first, s1.astar(&ws, s, t));
    }
}
