//! The fleet's joint plan (`lacam`) on tiny random grids: a plan it returns passes a brute-force
//! check of every pair at every step, and it answers "no plan" only when a breadth-first search
//! over every joint state finds none either. The pair rule here is written from the contract
//! (closest approach of two linear moves), not taken from the planner.

use std::collections::{HashSet, VecDeque};

use proptest::prelude::*;

use catswarm_core::lacam::{solve, Budget, Fleet, Outcome};
use catswarm_core::scenario::{Format, Scenario, Source};
use catswarm_core::workspace::Node;
use catswarm_core::{Point, Workspace};

/// Least distance between `p0 -> p1` and `q0 -> q1`, moved over the same step.
fn approach(p0: Point, p1: Point, q0: Point, q1: Point) -> f64 {
    let r = p0 - q0;
    let d = (p1 - p0) - (q1 - q0);
    let s = if d.dot(d) == 0.0 {
        0.0
    } else {
        (-r.dot(d) / d.dot(d)).clamp(0.0, 1.0)
    };
    (r + d * s).length()
}

/// Whether robots moving `a -> b` (one node each) keep `sep` between every two.
fn pairs_keep(ws: &Workspace, a: &[Node], b: &[Node], sep: f64) -> bool {
    (0..a.len()).all(|i| {
        (i + 1..a.len()).all(|j| {
            let (p0, p1) = (ws.node_point(a[i]), ws.node_point(b[i]));
            let (q0, q1) = (ws.node_point(a[j]), ws.node_point(b[j]));
            approach(p0, p1, q0, q1) >= sep - 1e-9
        })
    })
}

/// Every joint move from `c`: each robot waits or takes a grid move, and the pairs keep `sep`.
fn successors(ws: &Workspace, c: &[Node], sep: f64) -> Vec<Vec<Node>> {
    let options: Vec<Vec<Node>> = c
        .iter()
        .map(|&v| {
            std::iter::once(v)
                .chain(ws.neighbors(v).map(|m| m.0))
                .collect()
        })
        .collect();
    let mut out = Vec::new();
    let mut next = Vec::with_capacity(c.len());
    fn fill(
        ws: &Workspace,
        c: &[Node],
        sep: f64,
        options: &[Vec<Node>],
        next: &mut Vec<Node>,
        out: &mut Vec<Vec<Node>>,
    ) {
        let k = next.len();
        if k == c.len() {
            out.push(next.clone());
            return;
        }
        for &m in &options[k] {
            next.push(m);
            if pairs_keep(ws, &c[..=k], next, sep) {
                fill(ws, c, sep, options, next, out);
            }
            next.pop();
        }
    }
    fill(ws, c, sep, &options, &mut next, &mut out);
    out
}

/// Whether some sequence of joint moves takes the robots from `starts` to `goals`.
fn plan_exists(ws: &Workspace, starts: &[Node], goals: &[Node], sep: f64) -> bool {
    let mut seen: HashSet<Vec<Node>> = HashSet::from([starts.to_vec()]);
    let mut queue = VecDeque::from([starts.to_vec()]);
    while let Some(c) = queue.pop_front() {
        if c == goals {
            return true;
        }
        for n in successors(ws, &c, sep) {
            if seen.insert(n.clone()) {
                queue.push_back(n);
            }
        }
    }
    false
}

/// The workspace of a `w` x `h` map with `blocked` cells (row-major) and the move rule `moves`,
/// and its free cells' nodes.
fn grid(w: usize, h: usize, blocked: &[bool], moves: u8) -> (Workspace, Vec<Node>) {
    let mut map = format!("type octile\nheight {h}\nwidth {w}\nmap\n");
    for row in blocked[..w * h].chunks(w) {
        map.extend(row.iter().map(|&b| if b { '@' } else { '.' }));
        map.push('\n');
    }
    let free: Vec<(usize, usize)> = (0..w * h)
        .filter(|&k| !blocked[k])
        .map(|k| (k % w, k / w))
        .collect();
    let (x, y) = free.first().copied().unwrap_or((0, 0));
    let toml = format!(
        "[workspace]\nmap = \"g.map\"\n[[robots]]\nname = \"a\"\nstart = [{x}.0, {y}.0]\n\
         goal = [{x}.0, {y}.0]\n[sim]\nmoves = {moves}\n"
    );
    let src = Source {
        path: "g.toml",
        stem: "g",
        text: &toml,
        format: Format::Toml,
    };
    let sc = Scenario::load(src, &mut |_| Ok(("g.map".to_string(), map.clone())))
        .expect("a tiny map scenario loads");
    let ws = Workspace::for_scenario(&sc);
    let nodes = free
        .iter()
        .map(|&(x, y)| ws.node_at(Point::new(x as f64, y as f64)).expect("a node"))
        .collect();
    (ws, nodes)
}

proptest! {
    #![proptest_config(super::config(1000, "tests/props/regressions/joint.txt"))]

    #[test]
    fn joint_plans_keep_every_pair_apart_and_no_plan_means_none_exists(
        (w, h) in (2usize..=4, 2usize..=4),
        blocked in prop::collection::vec(prop::bool::weighted(0.2), 16),
        robots in 2usize..=3,
        picks in prop::collection::vec(any::<prop::sample::Index>(), 6),
        moves in prop_oneof![Just(4u8), Just(8u8)],
        sep in prop_oneof![Just(0.7), Just(1.0)],
        seed in any::<u64>(),
    ) {
        let mut blocked = blocked;
        blocked[0] = false;
        let (ws, free) = grid(w, h, &blocked, moves);
        prop_assume!(free.len() >= robots);
        // Distinct starts and distinct goals, drawn without replacement.
        let draw = |from: usize| {
            let mut pool = free.clone();
            (0..robots).map(|k| pool.remove(picks[from + k].index(pool.len()))).collect::<Vec<Node>>()
        };
        let (starts, goals) = (draw(0), draw(3));
        let budget = Budget { robot_moves: 20_000_000, retries: 0, deadline: None };
        match solve(&ws, &starts, &goals, sep, seed, budget).0 {
            Outcome::Solved(plan) => {
                prop_assert_eq!(plan.first(), Some(&starts));
                prop_assert_eq!(plan.last(), Some(&goals));
                for (t, step) in plan.windows(2).enumerate() {
                    for (i, (&a, &b)) in step[0].iter().zip(&step[1]).enumerate() {
                        prop_assert!(a == b || ws.neighbors(a).any(|m| m.0 == b),
                            "step {}: robot {} jumps from {} to {}", t + 1, i, a, b);
                    }
                    prop_assert!(pairs_keep(&ws, &step[0], &step[1], sep),
                        "step {}: two robots come closer than {}: {:?}", t + 1, sep, step);
                }
            }
            Outcome::NoPlan => prop_assert!(!plan_exists(&ws, &starts, &goals, sep),
                "the planner found no plan, but one exists: {:?} -> {:?}", starts, goals),
            other => prop_assert!(false, "a tiny grid ran out of budget: {:?}", other),
        }
    }
}

proptest! {
    #![proptest_config(super::config(200, "tests/props/regressions/joint.txt"))]

    /// Robots as wide as a cell, packed tight (up to half the cells of a 6 x 6 grid): every
    /// configuration PIBT generates, with its pushes, trains and robots making way planned by
    /// the straight-on rule, keeps the separation at every instant, whether the search ends
    /// with a plan or is cut short and gives its best partial plan.
    #[test]
    fn at_separation_one_every_generated_step_keeps_robots_a_cell_apart(
        (w, h) in (4usize..=6, 4usize..=6),
        blocked in prop::collection::vec(prop::bool::weighted(0.15), 36),
        robots in 4usize..=14,
        picks in prop::collection::vec(any::<prop::sample::Index>(), 28),
        moves in prop_oneof![Just(4u8), Just(8u8)],
        seed in any::<u64>(),
    ) {
        let mut blocked = blocked;
        blocked[0] = false;
        let (ws, free) = grid(w, h, &blocked, moves);
        let robots = robots.min(free.len() / 2);
        prop_assume!(robots >= 2);
        let draw = |from: usize| {
            let mut pool = free.clone();
            (0..robots).map(|k| pool.remove(picks[from + k].index(pool.len()))).collect::<Vec<Node>>()
        };
        let (starts, goals) = (draw(0), draw(14));
        let budget = Budget { robot_moves: 3_000 * robots as u64, retries: 0, deadline: None };
        let (outcome, _, nearest) = Fleet::new(&ws, &goals, 1.0).solve_or_nearest(&starts, seed, budget);
        let plan = match outcome {
            Outcome::Solved(plan) => plan,
            _ => nearest.unwrap_or_default(),
        };
        for (t, step) in plan.windows(2).enumerate() {
            for (i, (&a, &b)) in step[0].iter().zip(&step[1]).enumerate() {
                prop_assert!(a == b || ws.neighbors(a).any(|m| m.0 == b),
                    "step {}: robot {} jumps from {} to {}", t + 1, i, a, b);
            }
            prop_assert!(pairs_keep(&ws, &step[0], &step[1], 1.0),
                "step {}: two robots come closer than a cell: {:?}", t + 1, step);
        }
    }
}

/// The planner's node and swap rules hold whatever the separation, even 0 (where the
/// distance rule allows everything): two robots in a 3 x 1 corridor can never trade places.
#[test]
fn at_separation_zero_robots_still_never_share_a_node_or_swap() {
    let (ws, nodes) = grid(3, 1, &[false; 3], 4);
    let budget = Budget {
        robot_moves: 1_000_000,
        retries: 0,
        deadline: None,
    };
    let (starts, goals) = ([nodes[0], nodes[2]], [nodes[2], nodes[0]]);
    assert_eq!(
        solve(&ws, &starts, &goals, 0.0, 1, budget).0,
        Outcome::NoPlan
    );
    // One robot passing a standing one is no trade: still no plan, the corridor is one wide.
    let (starts, goals) = ([nodes[0], nodes[1]], [nodes[2], nodes[1]]);
    assert_eq!(
        solve(&ws, &starts, &goals, 0.0, 1, budget).0,
        Outcome::NoPlan
    );
}
