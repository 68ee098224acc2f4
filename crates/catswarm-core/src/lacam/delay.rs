//! Robots as wide as a cell (issue 10): a plan made under MAPF's rule (separation 0.7), run at
//! the wider separation by delays alone, as an action-dependency graph executes a MAPF plan
//! (Hönig et al. 2016, "Multi-agent path finding with kinematic constraints"; Berndt et al.
//! 2020's temporal plan graph).
//!
//! Each robot keeps its sequence of nodes (the plan's waits dropped) and each node keeps the
//! plan's order of visits, which is what makes the plan free of deadlocks. A robot enters a node
//! only once the one before it in that order has left: in the same step when it may follow that
//! one (at 1.0 with axis moves, straight on: [`Graph::conflict`] decides), else a step later.
//! Every move is then made as early as these orders allow. With axis moves up to separation 1.0
//! the only pair of moves MAPF's rule allows and the wider rule does not is a follow into a node
//! left sideways (the two come within `1/√2`), so the schedule keeps the rule; the result is
//! checked whole all the same ([`super::lns::valid`]). A cycle of robots rotating together has
//! no such schedule (at 1.0 every rotation turns somewhere): then the delays give no plan, and
//! the search at 1.0 plans alone.

use super::graph::Graph;
use super::reserve::Reservations;
use super::Plan;
use crate::workspace::Node;

/// Not yet scheduled / being scheduled (a step's chain of followers), in [`schedule`].
const TODO: u32 = u32::MAX;
const BUSY: u32 = u32::MAX - 1;

/// One robot's move into its `k`-th node of the plan (the waits dropped).
#[derive(Clone, Copy)]
struct Move {
    robot: u32,
    k: u32,
}

/// `plan` (configurations, one per step, valid under MAPF's rule) run under `g`'s rule by
/// delays: the configurations of the schedule, or `None` when the plan rotates a cycle of robots
/// (no schedule exists) or, with moves other than along the axes, the schedule breaks `g`'s rule.
pub(crate) fn delay(g: &Graph<'_>, plan: &[Vec<Node>]) -> Option<Plan> {
    let n = plan.first()?.len();
    // Each robot's nodes, and the step of the plan at which it reached each.
    let mut nodes: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut at: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (t, c) in plan.iter().enumerate() {
        for (i, &v) in c.iter().enumerate() {
            if nodes[i].last() != Some(&(v as u32)) {
                nodes[i].push(v as u32);
                at[i].push(t as u32);
            }
        }
    }
    let when = schedule(g, &nodes, &at)?;
    let out = configs(&nodes, &when);
    let mut table = Reservations::new(g, n);
    for i in 0..n {
        table.insert(i as u32, out.iter().map(|c| c[i] as u32).collect());
    }
    super::lns::valid(&table, None).then_some(out)
}

/// The step at which each robot reaches each of its `nodes` (reached in the plan at steps
/// `at`), as early as the robots' own orders and each node's order of visits allow; `None` on
/// a cycle.
fn schedule(g: &Graph<'_>, nodes: &[Vec<u32>], at: &[Vec<u32>]) -> Option<Vec<Vec<u32>>> {
    // Every node's visits in the plan's order: (node, step reached, robot, index in its nodes).
    let mut visits: Vec<(u32, u32, u32, u32)> = Vec::new();
    for (i, p) in nodes.iter().enumerate() {
        for (k, &v) in p.iter().enumerate() {
            visits.push((v, at[i][k], i as u32, k as u32));
        }
    }
    visits.sort_unstable();
    // The move each move waits for (the previous visitor leaving its node), and whether a step
    // later (it may not follow that one in the same step).
    let mut after: Vec<Vec<Option<(Move, u32)>>> =
        nodes.iter().map(|p| vec![None; p.len()]).collect();
    for w in visits.windows(2) {
        let ((v, _, b, kb), (v2, _, a, ka)) = (w[0], w[1]);
        if v != v2 {
            continue;
        }
        // A visit before another one of the same node is left (the plan is valid), and the
        // later one is a move in (robots start on nodes of their own).
        let leave = *nodes[b as usize].get(kb as usize + 1)?;
        let from = nodes[a as usize][ka.checked_sub(1)? as usize];
        let gap = u32::from(g.conflict(from, v, v, leave));
        let m = Move {
            robot: b,
            k: kb + 1,
        };
        after[a as usize][ka as usize] = Some((m, gap));
    }
    let mut when: Vec<Vec<u32>> = nodes.iter().map(|p| vec![TODO; p.len()]).collect();
    for w in &mut when {
        w[0] = 0;
    }
    // The moves in the plan's order: a move waits only for moves of its own robot before it
    // (earlier in the plan) and for one leaving its node, at the same step of the plan at the
    // latest; those of the same step (a train following on) are settled along the chain.
    let mut moves: Vec<(u32, Move)> = (0..nodes.len())
        .flat_map(|i| {
            (1..nodes[i].len()).map(move |k| {
                let m = Move {
                    robot: i as u32,
                    k: k as u32,
                };
                (at[i][k], m)
            })
        })
        .collect();
    moves.sort_unstable_by_key(|&(t, m)| (t, m.robot, m.k));
    let mut chain: Vec<Move> = Vec::new();
    for &(_, m) in &moves {
        // The chain of moves not yet settled that `m` waits for, nearest first.
        chain.clear();
        let mut cur = m;
        while when[cur.robot as usize][cur.k as usize] == TODO {
            when[cur.robot as usize][cur.k as usize] = BUSY;
            chain.push(cur);
            match after[cur.robot as usize][cur.k as usize] {
                Some((p, _)) if when[p.robot as usize][p.k as usize] >= BUSY => {
                    if when[p.robot as usize][p.k as usize] == BUSY {
                        return None;
                    }
                    cur = p;
                }
                _ => break,
            }
        }
        for &c in chain.iter().rev() {
            let (i, k) = (c.robot as usize, c.k as usize);
            let own = when[i][k - 1];
            if own >= BUSY {
                return None;
            }
            let mut t = own + 1;
            if let Some((p, gap)) = after[i][k] {
                t = t.max(when[p.robot as usize][p.k as usize] + gap);
            }
            when[i][k] = t;
        }
    }
    Some(when)
}

/// The configurations of a schedule: each robot on its latest node reached, to the last arrival.
fn configs(nodes: &[Vec<u32>], when: &[Vec<u32>]) -> Plan {
    let len = when.iter().filter_map(|w| w.last()).max().map_or(0, |&t| t) as usize + 1;
    let mut out = vec![vec![0 as Node; nodes.len()]; len];
    for (i, p) in nodes.iter().enumerate() {
        let mut k = 0;
        for (t, c) in out.iter_mut().enumerate() {
            while k + 1 < p.len() && when[i][k + 1] as usize <= t {
                k += 1;
            }
            c[i] = p[k] as Node;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::workspace::Workspace;

    /// A node of the paper's world with the 5 × 5 cells around it free, and the row length.
    fn open_node(ws: &Workspace) -> (Node, Node) {
        let nx = ws.nx;
        let v = (2 * nx + 2..ws.len() - 2 * nx - 2)
            .find(|&v| {
                (v % nx >= 2 && v % nx + 2 < nx)
                    && (0..5).all(|dy| (0..5).all(|dx| ws.free.data[v - 2 * nx - 2 + dy * nx + dx]))
            })
            .expect("an open 5 x 5 block");
        (v, nx)
    }

    /// A robot that follows one turning away into its node (MAPF's rule allows it; at 1.0 the
    /// two come within half a diagonal) is delayed one step; the rest of the plan keeps its steps.
    #[test]
    fn a_follow_round_a_turn_is_delayed_one_step_at_separation_one() {
        let ws = Workspace::with_moves(&crate::Scenario::paper().world, 4);
        let g = Graph::new(&ws, 1.0);
        let (v, nx) = open_node(&ws);
        // Robot 0 on v turns up; robot 1, left of v, follows it in.
        let plan = vec![vec![v, v - 1], vec![v + nx, v]];
        assert!(g.conflict(v as u32, (v + nx) as u32, (v - 1) as u32, v as u32));
        let out = delay(&g, &plan).expect("a schedule");
        assert_eq!(
            out,
            vec![vec![v, v - 1], vec![v + nx, v - 1], vec![v + nx, v]]
        );
        // Straight on, the follower keeps its step.
        let straight = vec![vec![v, v - 1], vec![v + 1, v]];
        assert_eq!(delay(&g, &straight), Some(straight.clone()));
    }

    /// The delay runs down a train: the robot behind the turn enters a step after the one
    /// ahead has left, and the robots following it straight on keep pace with it.
    #[test]
    fn a_train_round_a_turn_spreads_out_and_keeps_the_order_of_visits() {
        let ws = Workspace::with_moves(&crate::Scenario::paper().world, 4);
        let g = Graph::new(&ws, 1.0);
        let (v, nx) = open_node(&ws);
        // Robots 0, 1, 2 in a row (0 on v, 1 and 2 to its right) move left together, 0 turning
        // up, then 1 and 2 on left.
        let plan = vec![
            vec![v, v + 1, v + 2],
            vec![v + nx, v, v + 1],
            vec![v + nx, v - 1, v],
        ];
        let out = delay(&g, &plan).expect("a schedule");
        // 1 enters v a step after 0 left it upwards; 2 follows 1 straight on, in 1's step.
        assert_eq!(
            out,
            vec![
                vec![v, v + 1, v + 2],
                vec![v + nx, v + 1, v + 2],
                vec![v + nx, v, v + 1],
                vec![v + nx, v - 1, v],
            ]
        );
    }

    /// Four robots rotating round a square (MAPF's rule allows it) have no schedule at 1.0:
    /// every one of them follows a robot that turns.
    #[test]
    fn a_rotation_has_no_schedule_at_separation_one() {
        let ws = Workspace::with_moves(&crate::Scenario::paper().world, 4);
        let g = Graph::new(&ws, 1.0);
        let (v, nx) = open_node(&ws);
        let square = [v, v + 1, v + 1 + nx, v + nx];
        let plan = vec![
            square.to_vec(),
            vec![square[1], square[2], square[3], square[0]],
        ];
        // The schedule itself finds the cycle (not only the whole check after it).
        let nodes: Vec<Vec<u32>> = (0..4)
            .map(|i| vec![square[i] as u32, square[(i + 1) % 4] as u32])
            .collect();
        assert!(schedule(&g, &nodes, &vec![vec![0, 1]; 4]).is_none());
        assert_eq!(delay(&g, &plan), None);
    }

    /// Steps of `plan` at which a cycle of robots moves round, each into the next one's node.
    fn rotations(plan: &[Vec<Node>]) -> usize {
        plan.windows(2)
            .filter(|w| {
                let (a, b) = (&w[0], &w[1]);
                let on: std::collections::HashMap<Node, usize> =
                    a.iter().enumerate().map(|(i, &v)| (v, i)).collect();
                (0..a.len()).any(|s| {
                    let mut i = s;
                    for _ in 0..a.len() {
                        match on.get(&b[i]).filter(|_| a[i] != b[i]) {
                            Some(&k) if k == s => return true,
                            Some(&k) => i = k,
                            None => return false,
                        }
                    }
                    false
                })
            })
            .count()
    }

    /// The fleet under MAPF's rule that plans for the delays rotates no cycle of robots (PIBT's
    /// `acyclic`), where the same search allowed to does; its plan, delayed, keeps the rule at
    /// 1.0 at every step (checked whole by the refinement's scan) and brings every robot home.
    #[test]
    fn the_plan_to_delay_rotates_no_cycle_and_its_delayed_run_keeps_separation_one() {
        let ws = Workspace::with_moves(&crate::Scenario::paper().world, 4);
        let free: Vec<Node> = (0..ws.len()).filter(|&n| ws.free.data[n]).collect();
        let k = free.len() / 3;
        let starts: Vec<Node> = (0..k).map(|i| free[i * free.len() / k]).collect();
        let goals: Vec<Node> = (0..k)
            .map(|i| free[(i * free.len() / k + 37) % free.len()])
            .collect();
        let budget = crate::lacam::Budget {
            robot_moves: 4_000_000,
            retries: 0,
            deadline: None,
        };
        let wide = crate::lacam::Fleet::new(&ws, &goals, 1.0);
        let plain = crate::lacam::Fleet::new(&ws, &goals, 0.7);
        let plan = |f: &crate::lacam::Fleet<'_>| match f.solve(&starts, 1, budget).0 {
            crate::lacam::Outcome::Solved(p) => p,
            other => panic!("{other:?}"),
        };
        let (free_plan, narrow_plan) = (plan(&plain), plan(&wide.narrow()));
        assert!(rotations(&free_plan) > 0);
        assert_eq!(rotations(&narrow_plan), 0);
        let out = delay(&wide.g, &narrow_plan).expect("a schedule");
        assert_eq!(out.last(), Some(&goals));
        assert_eq!(out[0], starts);
    }

    /// The premise of the schedule: with axis moves on a unit grid, every pair of moves (or
    /// waits) within reach that MAPF's rule allows (0.7) and separation 1.0 refuses is a robot
    /// entering the node another leaves, that one turning at right angles.
    #[test]
    fn with_axis_moves_only_a_follow_round_a_turn_is_clear_at_0_7_and_not_at_1() {
        let ws = Workspace::with_moves(&crate::Scenario::paper().world, 4);
        let (wide, narrow) = (Graph::new(&ws, 1.0), Graph::new(&ws, 0.7));
        let (v, nx) = open_node(&ws);
        let (v, nx) = (v as u32, nx as u32);
        let moves = |a: u32| -> Vec<u32> { wide.neighbors(a).iter().copied().chain([a]).collect() };
        let mut follows = 0;
        for b0 in (v - 2 * nx - 2..=v + 2 * nx + 2).filter(|&b| b != v && ws.free.data[b as usize])
        {
            if (b0 % nx).abs_diff(v % nx) > 2 {
                continue;
            }
            for &a1 in &moves(v) {
                for &b1 in &moves(b0) {
                    if narrow.conflict(v, a1, b0, b1) || !wide.conflict(v, a1, b0, b1) {
                        continue;
                    }
                    let turn = |f0: u32, f1: u32, l1: u32| f1 != l1 && f1 + f1 != f0 + l1;
                    let follow = (a1 == b0 && b1 != b0 && turn(v, a1, b1))
                        || (b1 == v && a1 != v && turn(b0, b1, a1));
                    assert!(follow, "{v}->{a1}, {b0}->{b1}");
                    follows += 1;
                }
            }
        }
        assert_eq!(follows, 16, "4 ways in, 2 turns, either robot ahead");
    }
}
