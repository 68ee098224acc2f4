//! Timing the fleet's arrival among the moving blocks (beyond the paper): a whole plan found
//! among blocks that ends past the table's horizon is cut short into one that brings every robot
//! home at a step the table sees.
//!
//! A run ends when every robot is on its goal at once. Among blocks a goal that a block's lane
//! crosses is free only between passes, so a plan made by PIBT steps (each robot steps off its
//! goal when a block comes and back when it has gone) has every robot home together only by
//! chance; its search ends past the horizon, where it sees no block, and the plan is cut when the
//! table comes to see that far (random-32-32-10, 100 robots, 10 blocks: every whole plan was 65
//! steps long with the 62-step table, cut at its 56th, twelve times, the run ended at step 697).
//! Here a step `s` within the horizon is chosen, the earliest at which no robot away from its
//! goal in the plan has that goal cut by a block; the plan is kept up to `s`, and each robot away
//! from its goal at `s` is planned again from a few steps before `s` by space-time A* against the
//! others (`lns`'s space-time A*, from a later start) to arrive by `s` and rest on its goal
//! up to `s` where the table lets it stay. The plan then ends at `s` with every robot home, every
//! step of it checked against the blocks (and once more whole, as the refinement checks its
//! plans). A plan being followed is timed again now and then (`fleet::ARRIVE_EVERY`): the table
//! sees further each step.

use std::time::Instant;

use super::graph::Graph;
use super::lns::{self, AmongBlocks, Refine};
use super::reserve::Reservations;
use super::seen::Seen;
use super::table::BlockTable;
use crate::workspace::Node;

/// End steps tried, earliest first.
const TRIES: usize = 6;

/// `plan` (from the fleet's configuration now to every robot home, ending past `table`'s horizon)
/// ending instead at a step the table sees with every robot home, or `None` when no such plan was
/// found within `budget` (A* expansions in all, and a wall-clock stop); with the expansions spent.
pub(crate) fn arrive(
    g: &Graph<'_>,
    dist: &[Vec<u32>],
    goals: &[u32],
    plan: &[Vec<Node>],
    table: &BlockTable,
    budget: Refine,
) -> (Option<Vec<Vec<Node>>>, u64) {
    let last = plan.len().saturating_sub(1);
    // The plan is good up to the first step the table cuts (a plan followed for a while was
    // made when the table saw less far than now); an end is chosen before it.
    let checked = (1..=last.min(table.horizon()))
        .find(|&s| {
            plan[s - 1]
                .iter()
                .zip(&plan[s])
                .any(|(&u, &v)| !table.allowed(s, u as u32, v as u32))
        })
        .map_or(table.horizon().min(last), |s| s - 1);
    if (checked == last && last <= table.horizon()) || goals.len() < 2 || checked < 1 {
        return (None, 0);
    }
    let away = |s: usize| -> Vec<u32> {
        (0..goals.len() as u32)
            .filter(|&i| plan[s][i as usize] as u32 != goals[i as usize])
            .collect()
    };
    // The soonest any end could be: every robot's distance from where it stands now.
    let soonest = (0..goals.len())
        .map(|i| dist[i][plan[0][i]] as usize)
        .max()
        .unwrap_or(0)
        .max(1);
    // An end where a robot is away because a block passes its goal then is no end: only steps
    // at which every goal of a robot away may be stayed on. (Asking more, that each such goal
    // be free for longer than the robot's way back, or few robots away, lost more ends that
    // work than it saved searches: random-32-32-10 × 100, 10 blocks, scen 1, home at step 93
    // instead of 37.)
    let open_at = |s: usize| {
        away(s)
            .iter()
            .all(|&i| reachable_at(g, table, s, goals[i as usize]))
    };
    // Earliest first: an earlier end is a shorter run and a lower sum of costs (ordered by the
    // fewest robots away instead, the SoC row at 0.7, random-32-32-10 × 100 with 10
    // blocks, scen 1-5, had a median SoC / LB of 1.61, 1.36 this way).
    let ends: Vec<usize> = (soonest..=checked.min(last - 1))
        .filter(|&s| open_at(s))
        .collect();
    let mut spent = 0;
    for &s in ends.iter().take(TRIES) {
        if spent >= budget.expansions || budget.stop.is_some_and(|d| Instant::now() >= d) {
            break;
        }
        let found = end_at(
            g,
            dist,
            goals,
            &plan[..=s],
            &away(s),
            table,
            &mut spent,
            budget,
        );
        if found.is_some() {
            return (found, spent);
        }
    }
    (None, spent)
}

/// Whether a robot may be on `goal` at step `s`, the last of the run: by staying there over
/// step `s`, or by stepping onto it then. The run ends at `s`, so a goal that a block bouncing
/// across it leaves over step `s` can still be reached at `s`, from behind the block, though no
/// robot can rest there (room-32-32-4, a block bouncing through the centre of a 3 × 3 room: its
/// centre is covered at every step for a rest, free every 2nd step for an arrival). Clear moves
/// only: [`BlockTable::allowed`] lets a robot the blocks have trapped make any move.
pub(super) fn reachable_at(g: &Graph<'_>, table: &BlockTable, s: usize, goal: u32) -> bool {
    let ok = |u: u32| table.allowed_clear(s, u, goal);
    ok(goal) || g.neighbors(goal).iter().any(|&u| ok(u))
}

/// `plan` (its last configuration the end) with every robot of `away` planned again to be home
/// by the end, in turn, against all the others; `None` when one of them finds no path.
#[allow(clippy::too_many_arguments)]
fn end_at(
    g: &Graph<'_>,
    dist: &[Vec<u32>],
    goals: &[u32],
    plan: &[Vec<Node>],
    away: &[u32],
    table: &BlockTable,
    spent: &mut u64,
    budget: Refine,
) -> Option<Vec<Vec<Node>>> {
    let end = plan.len() - 1;
    let blocks = AmongBlocks {
        table,
        rest_until: end,
    };
    let mut res = Reservations::new(g, goals.len());
    for (i, &goal) in goals.iter().enumerate() {
        // A robot away at the end stands where the plan leaves it until it is planned again.
        let path = if plan[end][i] as u32 == goal {
            lns::robot_path(plan, i, goal)
        } else {
            plan.iter().map(|c| c[i] as u32).collect()
        };
        res.insert(i as u32, path);
    }
    // Farthest first: the robots with the longest way home have the fewest ways to choose. A
    // robot that finds no path is tried again after the others (one of them may stand on its
    // goal or in its way at the end), as long as a pass brings some robot home.
    let mut seen = Seen::new(g.ws.len());
    let mut order = away.to_vec();
    order.sort_by_key(|&i| std::cmp::Reverse(dist[i as usize][plan[0][i as usize]]));
    while !order.is_empty() {
        let mut later = Vec::new();
        for &i in &order {
            let old = res.remove(i);
            let path = home_by(
                (&res, &mut seen),
                dist,
                (i, goals[i as usize]),
                &old,
                blocks,
                spent,
                budget,
            );
            match path {
                Some(p) => res.insert(i, p),
                None => {
                    res.insert(i, old);
                    later.push(i);
                }
            }
        }
        if later.len() == order.len() || *spent >= budget.expansions {
            return None;
        }
        order = later;
    }
    let configs = lns::configs(&res);
    let home = configs
        .last()
        .is_some_and(|c| c.iter().zip(goals).all(|(&v, &goal)| v as u32 == goal));
    (home && lns::valid(&res, Some(blocks))).then_some(configs)
}

/// Steps before the end from which a robot away at the end is planned again, shortest first:
/// most are a step or two from their goals (out of a block's way), and a short window is a
/// small space-time search (from the plan's start at separation 1.0, 10,000–18,000 expansions
/// each, most of them failing; measured on random-32-32-10 × 100, 10 blocks, scen 1).
const WINDOWS: [usize; 3] = [6, 16, 32];

/// Robot `i`'s path `old` (to the end of the plan, where it is away) kept up to a step and
/// planned again from there to rest on `goal` by the end, against every robot in `res`; the
/// shortest window of [`WINDOWS`] that finds one.
fn home_by(
    (res, seen): (&Reservations<'_>, &mut Seen),
    dist: &[Vec<u32>],
    (i, goal): (u32, u32),
    old: &[u32],
    blocks: AmongBlocks<'_>,
    spent: &mut u64,
    budget: Refine,
) -> Option<Vec<u32>> {
    let end = old.len() - 1;
    let d = &dist[i as usize];
    for w in WINDOWS {
        let from = end.saturating_sub(w);
        if *spent >= budget.expansions {
            return None;
        }
        if d[old[from] as usize] as usize <= end - from {
            let left = (budget.expansions - *spent).min(lns::SEARCH_EXPANSIONS);
            let (tail, n) = lns::space_time_astar(
                res,
                dist,
                (i, (from as u32, old[from]), goal),
                end as u64,
                left,
                Some(blocks),
                seen,
            );
            *spent += n;
            if let Some(tail) = tail {
                return Some(old[..from].iter().copied().chain(tail).collect());
            }
        }
        if from == 0 {
            break;
        }
    }
    None
}
