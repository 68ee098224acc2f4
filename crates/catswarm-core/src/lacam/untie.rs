//! Robots as wide as a cell (issue 10): untying the knots a whole search leaves, one at a time.
//!
//! At separation 1.0 two robots in a one-cell aisle, one of them bound past the other, pass only
//! at a junction, and PIBT takes thousands of LaCAM's constraints to find that (measured: four
//! robots of warehouse-10-20-10-2-1 in one aisle, 7,239 configurations; 117 at 0.7). A whole
//! search with twenty such knots apart from each other meets no configuration of the whole
//! fleet twice (each knot cycles at its own pace), so LaCAM's constraints, which grow only at a
//! configuration met again, never reach them: warehouse × 500 went 10,843 steps deep with 76
//! robots short. Searched one knot at a time, the rest of the fleet standing still, a knot's
//! configurations repeat and LaCAM is complete on it again; the knots' costs add up instead of
//! multiplying.

use std::time::Instant;

use super::graph::Graph;
use super::{search, Budget, Fleet, Outcome, Partials, Plan};
use crate::workspace::Node;

/// Grid steps around a robot short of its goal within which the others move with it.
pub(crate) const RADIUS: u32 = 5;
/// Configurations one knot's search may generate (times the robots that move in it).
pub(crate) const KNOT_CONFIGS: u64 = 5_000;
/// Robots in a knot beyond which the configuration is not untied from.
pub(crate) const MAX_KNOT: usize = 48;
/// Steps beyond twice the longest robot's own distance at which the configuration to untie
/// from is taken (the search's nearest configuration may lie thousands of steps deep).
pub(crate) const EARLY_SLACK: u32 = 50;

/// A search for one knot: every robot's target (its goal when it moves, else where it stands),
/// which robots decide, and the others (they stay).
pub(crate) struct Local {
    pub target: Vec<u32>,
    pub moves: Vec<bool>,
    pub stays: Vec<u32>,
}

impl Local {
    /// The robots that decide (the search counts its work by them).
    pub fn movers(&self) -> usize {
        self.target.len() - self.stays.len()
    }
}

/// What a search aims at: every robot's goal, or for a knot untied alone ([`Local`]) its
/// targets.
pub(crate) fn targets(fleet: &Fleet<'_>, local: Option<&Local>) -> Vec<u32> {
    match local {
        Some(l) => l.target.clone(),
        None => fleet.goals.iter().map(|&v| v as u32).collect(),
    }
}

/// For a knot untied alone, adds to LaCAM's constraints `fixed` every robot outside it, staying
/// where it stands in `config` (only the knot's robots decide, and are constrained).
pub(crate) fn fix(local: Option<&Local>, config: &[u32], fixed: &mut Vec<(u32, u32)>) {
    if let Some(l) = local {
        fixed.extend(l.stays.iter().map(|&i| (i, config[i as usize])));
    }
}

/// How untying ended.
pub(crate) enum Untied {
    /// Every robot home: the whole plan.
    Home(Plan),
    /// A knot was not untied within the budget: the plan as far as it got.
    Short(Plan),
}

/// Half of a budget (of the robot moves and of the time left).
fn half(b: Budget) -> Budget {
    let half = b.deadline.map(|d| {
        let now = Instant::now();
        now + d.saturating_duration_since(now) / 2
    });
    Budget {
        robot_moves: b.robot_moves / 2,
        deadline: half,
        ..b
    }
}

/// The deepest step from which the search's nearest configuration is untied.
pub(crate) fn early_cap(dist: &[Vec<u32>], starts: &[Node]) -> u32 {
    let far = (0..starts.len()).map(|i| dist[i][starts[i]]).max();
    far.unwrap_or(0)
        .saturating_mul(2)
        .saturating_add(EARLY_SLACK)
}

/// Rounds of a whole search and the untying of its knots one solve may make.
pub(crate) const ROUNDS: usize = 4;

/// [`Fleet::solve_or_nearest`] for robots as wide as a cell: the whole search of any width;
/// when it stops short, its knots untied from a configuration it reached early ([`untie`]);
/// when some are left, a whole search again from there (fresh priorities, half of what is
/// left), and so on for [`ROUNDS`]. What follows the first search may spend its budget again,
/// and half its time again past its deadline. A plan found so is one plan from `starts` (the
/// refinement then shortens the knots' waits).
pub(crate) fn solve(
    fleet: &Fleet<'_>,
    starts: &[Node],
    seed: u64,
    budget: Budget,
) -> (Outcome, u64, Option<Plan>) {
    let h = |c: &[Node]| -> u64 { (0..c.len()).map(|i| fleet.dist[i][c[i]] as u64).sum() };
    let mut spent = 0;
    let mut prefix: Plan = vec![starts.to_vec()];
    let mut first_nearest = None;
    // The first search is the one of any width (the same plan whenever it ends); what follows
    // it may spend as much again, and half as long again past its deadline.
    let now = Instant::now();
    let extra = Budget {
        robot_moves: budget.robot_moves.saturating_mul(2),
        deadline: budget
            .deadline
            .map(|d| d + d.saturating_duration_since(now) / 2),
        ..budget
    };
    for round in 0..ROUNDS {
        let from = prefix[prefix.len() - 1].clone();
        let rest = Budget {
            robot_moves: extra.robot_moves.saturating_sub(spent),
            ..extra
        };
        let first = if round == 0 { budget } else { half(rest) };
        let (mut nearest, mut early): (_, Vec<Plan>) = (None, Vec::new());
        let want = Partials {
            nearest: &mut nearest,
            early: Some((&mut early, early_cap(&fleet.dist, &from))),
        };
        let seed = super::mix_seed(seed, round as u64);
        let (outcome, more) = fleet.solve_with(&from, seed, first, None, Some(want));
        spent += more;
        let join = |prefix: &Plan, p: Plan| -> Plan {
            prefix
                .iter()
                .cloned()
                .chain(p.into_iter().skip(1))
                .collect()
        };
        if round == 0 {
            first_nearest = nearest;
        }
        match outcome {
            Outcome::Solved(p) => return (Outcome::Solved(join(&prefix, p)), spent, None),
            Outcome::Budget | Outcome::Deadline => {}
            other if round == 0 => return (other, spent, first_nearest),
            _ => break,
        }
        // The shallowest configuration whose knots are all small (robots short of their goals
        // on the way there, not yet knotted, would make one knot of half the fleet).
        // Else the one whose largest knot is the smallest.
        let largest = |p: &Plan| {
            let c: Vec<u32> = p[p.len() - 1].iter().map(|&v| v as u32).collect();
            let goals: Vec<u32> = fleet.goals.iter().map(|&v| v as u32).collect();
            let knots = knots(&fleet.g, &fleet.dist, &c, &goals, RADIUS);
            knots.iter().map(Vec::len).max().unwrap_or(0)
        };
        let sizes: Vec<usize> = early.iter().map(largest).collect();
        let pick = sizes
            .iter()
            .position(|&k| k <= MAX_KNOT)
            .or_else(|| (0..sizes.len()).min_by_key(|&k| sizes[k]));
        let Some(early) = pick.map(|k| early.swap_remove(k)) else {
            break;
        };
        let rest = Budget {
            robot_moves: extra.robot_moves.saturating_sub(spent),
            ..extra
        };
        let (untied, more) = untie(fleet, early, seed, rest);
        spent += more;
        match untied {
            Untied::Home(p) => return (Outcome::Solved(join(&prefix, p)), spent, None),
            Untied::Short(p) if p.last().is_some_and(|c| h(c) < h(&from)) => {
                prefix = join(&prefix, p);
            }
            Untied::Short(_) => break,
        }
        if spent >= extra.robot_moves || extra.deadline.is_some_and(|d| Instant::now() >= d) {
            break;
        }
    }
    // Short: the steps so far when they end nearer the goals than the first search's nearest.
    let end = |p: &Option<Plan>| p.as_ref().and_then(|p| p.last()).map_or(u64::MAX, |c| h(c));
    let so_far = Some(prefix).filter(|p| p.len() >= 2);
    let nearer = if end(&so_far) < end(&first_nearest) {
        so_far
    } else {
        first_nearest
    };
    (Outcome::Budget, spent, nearer)
}

/// `plan` (ending where a whole search came near the goals) carried on towards the goals: each
/// knot's robots searched alone while the others stand still, from the same configuration,
/// and the knots' steps laid over each other where they keep clear of one another (else one
/// after the other). A knot not untied is left for the next pass, which takes the robots
/// within twice the radius ([`RADIUS`], then 2 and 4 times it). With the robot moves spent;
/// `Short` carries the plan as far as it got.
pub(crate) fn untie(fleet: &Fleet<'_>, mut plan: Plan, seed: u64, budget: Budget) -> (Untied, u64) {
    let goals: Vec<u32> = fleet.goals.iter().map(|&v| v as u32).collect();
    let mut spent = 0;
    let mut stream = 100;
    let out_of_budget = |spent: u64| {
        spent >= budget.robot_moves || budget.deadline.is_some_and(|d| Instant::now() >= d)
    };
    for radius in [RADIUS, 2 * RADIUS, 4 * RADIUS] {
        let Some(cur) = plan.last().cloned() else {
            return (Untied::Short(plan), spent);
        };
        let c: Vec<u32> = cur.iter().map(|&v| v as u32).collect();
        let mut merged = vec![cur.clone()];
        let mut after = Vec::new();
        for members in knots(&fleet.g, &fleet.dist, &c, &goals, radius) {
            if out_of_budget(spent) {
                break;
            }
            // Half the fleet on its way, not a knot: left to the next whole search.
            if members.len() > MAX_KNOT << (radius / RADIUS - 1) {
                continue;
            }
            stream += 1;
            let each = knot_budget(budget, spent, members.len());
            let r = knot(fleet, &cur, &members, (seed, stream), each, &mut spent);
            if let Some(steps) = r {
                if !overlay(&fleet.g, &mut merged, &steps, &members) {
                    after.push(members);
                }
            }
        }
        plan.extend(merged.into_iter().skip(1));
        // The knots whose steps came too near another's: one after the other, from where the
        // others ended.
        for members in after {
            if out_of_budget(spent) {
                break;
            }
            stream += 1;
            let each = knot_budget(budget, spent, members.len());
            let end = plan[plan.len() - 1].clone();
            if let Some(steps) = knot(fleet, &end, &members, (seed, stream), each, &mut spent) {
                plan.extend(steps.into_iter().skip(1));
            }
        }
        if plan.last().is_some_and(|c| c[..] == fleet.goals[..]) {
            return (Untied::Home(plan), spent);
        }
        if out_of_budget(spent) {
            break;
        }
    }
    (Untied::Short(plan), spent)
}

/// One knot's budget: [`KNOT_CONFIGS`] per robot in it, within what is left.
fn knot_budget(budget: Budget, spent: u64, robots: usize) -> Budget {
    Budget {
        robot_moves: (spent + KNOT_CONFIGS * robots as u64).min(budget.robot_moves),
        retries: 0,
        deadline: budget.deadline,
    }
}

/// Lays `steps` (knot `members`' moves, from `merged`'s first configuration) over `merged`,
/// when no member comes too near a robot outside the knot at any step (each stands on its last
/// node once its steps end); whether it did.
fn overlay(g: &Graph<'_>, merged: &mut Plan, steps: &[Vec<Node>], members: &[u32]) -> bool {
    const NONE: u32 = u32::MAX;
    let len = merged.len().max(steps.len());
    let mut member = vec![false; merged[0].len()];
    for &i in members {
        member[i as usize] = true;
    }
    let out: Plan = (0..len)
        .map(|t| {
            let mut c = merged[t.min(merged.len() - 1)].clone();
            let s = &steps[t.min(steps.len() - 1)];
            for &i in members {
                c[i as usize] = s[i as usize];
            }
            c
        })
        .collect();
    let mut occ = vec![NONE; g.ws.len()];
    for t in 1..len {
        let (a, b) = (&out[t - 1], &out[t]);
        for (j, &v) in a.iter().enumerate() {
            occ[v] = j as u32;
        }
        let clear = members.iter().all(|&i| {
            let (a0, a1) = (a[i as usize] as u32, b[i as usize] as u32);
            g.around(a0, |w| {
                let j = occ[w as usize];
                j == NONE
                    || member[j as usize]
                    || !g.conflict(a0, a1, a[j as usize] as u32, b[j as usize] as u32)
            })
        });
        for &v in a {
            occ[v] = NONE;
        }
        if !clear {
            return false;
        }
    }
    *merged = out;
    true
}

/// The steps that bring knot `members` home from `starts`, the other robots standing
/// still, when the search finds them within `budget`.
fn knot(
    fleet: &Fleet<'_>,
    starts: &[Node],
    members: &[u32],
    seed: (u64, u64),
    budget: Budget,
    spent: &mut u64,
) -> Option<Plan> {
    let n = fleet.goals.len();
    let mut moves = vec![false; n];
    for &i in members {
        moves[i as usize] = true;
    }
    let local = Local {
        target: (0..n)
            .map(|i| if moves[i] { fleet.goals[i] } else { starts[i] } as u32)
            .collect(),
        stays: (0..n as u32).filter(|&i| !moves[i as usize]).collect(),
        moves,
    };
    match search(
        fleet,
        starts,
        seed,
        budget,
        (None, None, Some(&local)),
        spent,
        None,
    ) {
        Outcome::Solved(steps) => Some(steps),
        _ => None,
    }
}

/// The knots of configuration `cur`: every robot short of its goal together with the robots
/// within `radius` grid steps of its shortest way home, those that share one robot joined; in order of their
/// first robot.
fn knots(
    g: &Graph<'_>,
    dist: &[Vec<u32>],
    cur: &[u32],
    goals: &[u32],
    radius: u32,
) -> Vec<Vec<u32>> {
    const NONE: u32 = u32::MAX;
    let mut occ = vec![NONE; g.ws.len()];
    for (i, &v) in cur.iter().enumerate() {
        occ[v as usize] = i as u32;
    }
    let mut root: Vec<u32> = (0..cur.len() as u32).collect();
    fn find(root: &mut [u32], mut i: u32) -> u32 {
        while root[i as usize] != i {
            root[i as usize] = root[root[i as usize] as usize];
            i = root[i as usize];
        }
        i
    }
    fn join(root: &mut [u32], i: u32, j: u32) {
        if j != NONE {
            let (a, b) = (find(root, i), find(root, j));
            root[a.max(b) as usize] = a.min(b);
        }
    }
    let mut seen = vec![NONE; g.ws.len()];
    let mut frontier = Vec::new();
    let short: Vec<u32> = (0..cur.len() as u32)
        .filter(|&i| cur[i as usize] != goals[i as usize])
        .collect();
    for &i in &short {
        // Around the robot's way home (the first steps of its shortest path), not only where
        // it stands: the robots on it must make way.
        frontier.clear();
        let d = &dist[i as usize];
        let mut v = cur[i as usize];
        for _ in 0..=2 * radius {
            seen[v as usize] = i;
            frontier.push(v);
            join(&mut root, i, occ[v as usize]);
            match g
                .neighbors(v)
                .iter()
                .find(|&&w| d[w as usize] < d[v as usize])
            {
                Some(&w) if seen[w as usize] != i => v = w,
                _ => break,
            }
        }
        for _ in 0..radius {
            let ring = std::mem::take(&mut frontier);
            for v in ring {
                for &w in g.neighbors(v) {
                    if seen[w as usize] != i {
                        seen[w as usize] = i;
                        frontier.push(w);
                        join(&mut root, i, occ[w as usize]);
                    }
                }
            }
        }
    }
    let mut of_root: Vec<Vec<u32>> = vec![Vec::new(); cur.len()];
    for i in 0..cur.len() as u32 {
        let r = find(&mut root, i);
        of_root[r as usize].push(i);
    }
    let mut out: Vec<Vec<u32>> = of_root
        .into_iter()
        .filter(|m| m.iter().any(|&i| cur[i as usize] != goals[i as usize]))
        .collect();
    out.sort_by_key(|m| m[0]);
    out
}
