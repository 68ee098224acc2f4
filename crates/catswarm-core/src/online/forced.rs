//! Which robot–block hits no plan could have avoided (issue 9, item 6; beyond the paper, whose
//! collision check by eq. 9 looks one step ahead and proves nothing).
//!
//! Blocks never react to robots, so once a run is over their whole motion is known. For a robot
//! the grid planner named (`cornered`), a dynamic programme over space and time finds, at each
//! step `t`, the fewest steps up to `t` at which a block cuts the move of *any* path on the grid
//! from the robot's start, the robot alone on the map (the table's measure: the verifier's
//! closest approach of the moving point to the moving box). Other robots only take moves away,
//! so no plan of the fleet does better: when the robot's `j`-th named hit comes at a step `t`
//! by which every path has been hit `j` times at least, that many hits were forced, and the
//! report says so. Every other named hit was avoidable for the robot alone: a defect of the
//! plan, or of the crowd around it (robots in one trap with one way out), which this does not
//! try to prove.

use super::obstacles::Blocks;
use crate::geometry::Point;
use crate::lacam::{BlockTable, MAX_HORIZON};
use crate::run::CorneredAt;
use crate::scenario::Scenario;
use crate::workspace::{Node, Workspace};

/// Node-steps the check may look at (robots named × steps × nodes), so that a large map with a
/// long run and many named robots does not take seconds after the run: beyond it, no proof
/// (maze-32-32-2 × 100 + 20 blocks, 60 robots named over 2,000 steps: 1.2·10⁸, 0.5 s here).
pub(super) const MAX_WORK: u64 = 500_000_000;

/// Hit counts beyond this are not told apart (a robot hit more often is proven for this many).
const CAP: u8 = u8::MAX - 1;
const FAR: u8 = u8::MAX;

/// For each entry of `cornered`, the proof that no plan could have kept its robot to fewer hits
/// by then, when there is one: `blocks[k][t]` is block `k`'s centre at step `t`.
pub(super) fn unavoidable(
    ws: &Workspace,
    starts: &[Point],
    (blocks, half, clear): (&[Vec<Point>], &[Point], f64),
    cornered: &[CorneredAt],
) -> Vec<Option<String>> {
    let mut out = vec![None; cornered.len()];
    let steps = blocks.first().map_or(0, |b| b.len().saturating_sub(1));
    // Per robot named: its entries (index into `cornered`), in step order.
    let mut named: Vec<(usize, Vec<usize>)> = Vec::new();
    for (k, c) in cornered.iter().enumerate() {
        match named.iter_mut().find(|(r, _)| *r == c.robot) {
            Some((_, e)) => e.push(k),
            None => named.push((c.robot, vec![k])),
        }
    }
    let last = cornered
        .iter()
        .map(|c| c.step)
        .max()
        .unwrap_or(0)
        .min(steps);
    let work = named.len() as u64 * last as u64 * ws.len() as u64;
    if named.is_empty() || last == 0 || work > MAX_WORK {
        return out;
    }
    let at = |t: usize| -> Vec<Point> { blocks.iter().map(|b| b[t]).collect() };
    let h = crate::lacam::MAX_HORIZON.min(steps);
    let future: Vec<Vec<Point>> = (0..=h).map(at).collect();
    let mut table = BlockTable::new(ws, &future, half, clear);
    // best[r][v]: the fewest cut steps of a path of robot r that is on v now.
    let mut best: Vec<Vec<u8>> = named
        .iter()
        .map(|(r, _)| {
            let mut b = vec![FAR; ws.len()];
            if let Some(v) = ws.node_at(starts[*r]) {
                b[v] = 0;
            }
            b
        })
        .collect();
    let mut next = vec![FAR; ws.len()];
    let mut base = 0;
    for t in 1..=last {
        // The table's step 1 is the move from step `base` to `base + 1`.
        while t - 1 > base && base + table.horizon() < steps {
            table.shift(ws, &at(base + table.horizon() + 1));
            base += 1;
        }
        let s = t - base;
        for ((_, entries), b) in named.iter().zip(best.iter_mut()) {
            if cornered[*entries.last().expect("a robot named has an entry")].step < t {
                continue;
            }
            step_hits(ws, &table, s, b, &mut next);
            std::mem::swap(b, &mut next);
            let fewest = b.iter().copied().min().unwrap_or(FAR);
            for (j, &k) in entries.iter().enumerate() {
                if cornered[k].step == t && fewest != FAR && fewest as usize > j {
                    out[k] = Some(format!(
                        "unavoidable: even alone on the grid, every path of the robot from its \
                         start is cut by a block at {fewest} of the steps 1 to {t} at least \
                         (this is its hit {})",
                        j + 1
                    ));
                }
            }
        }
    }
    out
}

/// The robots of `sc` that no path keeps clear of the blocks from their start, alone on the
/// grid, over the blocks' first `steps` steps (at most [`MAX_HORIZON`] and `max_steps`; the
/// planner's table: a lone robot's doomed nodes at step 0), in scenario order. A run lasts at
/// least until the farthest robot could be home, so with `steps` no more than that each of them
/// will be hit at least once, whatever any planner does. `catswarm bench` draws such a
/// placement again (issue 9: session 8 found 34 of the hits on maze and room forced this way,
/// at steps 2-39). Robots off the grid's nodes are not judged.
pub fn doomed_at_start(sc: &Scenario, ws: &Workspace, steps: usize) -> Vec<usize> {
    if sc.moving.is_empty() || steps == 0 {
        return Vec::new();
    }
    let mut blocks = Blocks::new(&sc.moving);
    let mut rng = Blocks::stream(sc.seed);
    let steps = steps.min(sc.sim.max_steps as usize).min(MAX_HORIZON);
    let mut future = vec![blocks.centers.clone()];
    for _ in 0..steps {
        blocks.advance(&sc.world, &mut rng);
        future.push(blocks.centers.clone());
    }
    let table = BlockTable::new(ws, &future, &blocks.half, sc.sim.obstacle_clearance);
    sc.robots
        .iter()
        .enumerate()
        .filter(|(_, r)| {
            ws.node_at(r.start)
                .is_some_and(|v| !table.alive(0, v as u32))
        })
        .map(|(i, _)| i)
        .collect()
}

/// One step of the programme: `next[w]` is the fewest cut steps of a path on `w` after step `s`
/// of the table, from `best` before it.
fn step_hits(ws: &Workspace, table: &BlockTable, s: usize, best: &[u8], next: &mut [u8]) {
    next.fill(FAR);
    for (v, &b) in best.iter().enumerate() {
        if b == FAR {
            continue;
        }
        let v32 = v as u32;
        for w in ws.neighbors(v as Node).map(|(w, _)| w).chain([v as Node]) {
            let cut = !table.clear(s, v32, w as u32);
            let c = (b + cut as u8).min(CAP);
            if c < next[w] {
                next[w] = c;
            }
        }
    }
}
