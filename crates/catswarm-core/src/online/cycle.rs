//! The blocks' motion, once it repeats, and the goals its cycle keeps from ever being reached
//! (beyond the paper, issue 9).
//!
//! Blocks never react to robots: their state is their centres, their velocities and the
//! position in their own random stream (a draw happens only when a block is boxed in). Once that
//! whole state comes back, the motion repeats for good with that period. A run ends at the first
//! step at which every robot is on its goal, so a robot can be home at a step `T` only if it can
//! be on its goal then: staying there over step `T`, or stepping onto it from a neighbour, clear
//! of every block. A goal that no step of the cycle leaves reachable is out of reach for the rest
//! of time (room-32-32-4 × 50 + 20 blocks: a block bouncing on the diagonal of a 3 × 3 room
//! covers its centre every step, and another, on a row, two goals at alternate steps).

use std::collections::HashMap;

use rand_chacha::ChaCha8Rng;

use super::obstacles::{robot_block_distance, Blocks};
use crate::geometry::{Point, MARGIN};
use crate::scenario::Scenario;
use crate::workspace::Workspace;

/// Steps the blocks are run looking for the repeat, past the run's end if need be: the blocks'
/// own periods are short (2-42 steps on room-32-32-4) but the whole state's is their least
/// common multiple (360 with 20 blocks, 2,520 with 10), and a goal is out of reach only once it
/// repeats. A few milliseconds for 20 blocks.
const MAX_STEPS: usize = 10_000;
/// Block-steps kept while looking (each a key and a centre: about 50 bytes): many blocks are
/// looked at over fewer steps.
const MAX_BLOCK_STEPS: usize = 500_000;

/// The blocks' cycle: from step `start` on, their motion repeats every `period` steps.
pub(super) struct Cycle {
    pub start: usize,
    pub period: usize,
    /// The blocks' centres at steps `start..=start + period`.
    frames: Vec<Vec<Point>>,
    half: Vec<Point>,
}

/// A state as a key: centres and velocities quantised to 1e-6, and the stream's position.
fn key(b: &Blocks, rng: &ChaCha8Rng) -> (Vec<i64>, u128) {
    let q = |v: f64| (v * 1e6).round() as i64;
    let k = b
        .centers
        .iter()
        .chain(&b.velocities)
        .flat_map(|p| [q(p.x), q(p.y)])
        .collect();
    (k, rng.get_word_pos())
}

impl Cycle {
    /// The cycle the blocks of `sc` fall into within [`MAX_STEPS`] steps (fewer for many blocks:
    /// [`MAX_BLOCK_STEPS`]), or `None`: no block, or no repeat that soon.
    pub(super) fn find(sc: &Scenario) -> Option<Cycle> {
        if sc.moving.is_empty() {
            return None;
        }
        let mut blocks = Blocks::new(&sc.moving);
        let mut rng = Blocks::stream(sc.seed);
        let mut seen = HashMap::new();
        let mut centers = Vec::new();
        for t in 0..=MAX_STEPS.min(MAX_BLOCK_STEPS / sc.moving.len()) {
            if let Some(&start) = seen.get(&key(&blocks, &rng)) {
                centers.push(blocks.centers.clone());
                return Some(Cycle {
                    start,
                    period: t - start,
                    frames: centers.split_off(start),
                    half: blocks.half.clone(),
                });
            }
            seen.insert(key(&blocks, &rng), t);
            centers.push(blocks.centers.clone());
            blocks.advance(&sc.world, &mut rng);
        }
        None
    }

    /// For each step of the cycle, whether a robot can be on the node `goal` at that step's end
    /// ([`on_goal_clear`] against every block).
    pub(super) fn reachable(&self, ws: &Workspace, goal: Point, clearance: f64) -> Vec<bool> {
        let Some(from) = ways_onto(ws, goal) else {
            return vec![true; self.period];
        };
        let all: Vec<usize> = (0..self.half.len()).collect();
        (1..=self.period)
            .map(|s| {
                let (c0, c1) = (&self.frames[s - 1], &self.frames[s]);
                on_goal_clear(&from, (c0, c1), &self.half, &all, clearance)
            })
            .collect()
    }
}

/// The goal's node point first, then its free neighbours' (where a robot on the grid can be
/// one step before standing on it); `None` for a goal off the grid's nodes.
fn ways_onto(ws: &Workspace, goal: Point) -> Option<Vec<Point>> {
    let n = ws.node_at(goal)?;
    Some(
        std::iter::once(ws.node_point(n))
            .chain(ws.neighbors(n).map(|(m, _)| ws.node_point(m)))
            .collect(),
    )
}

/// Whether a robot can be on the goal `from[0]` at a step's end, the blocks `near` moving from
/// `c.0` to `c.1` over that step: staying there, or stepping onto it from a neighbour, keeping
/// `clearance` from each of them (the planner's measure and margin).
fn on_goal_clear(
    from: &[Point],
    c: (&[Point], &[Point]),
    half: &[Point],
    near: &[usize],
    clearance: f64,
) -> bool {
    let g = from[0];
    from.iter().any(|&p| {
        near.iter()
            .all(|&k| robot_block_distance(p, g, c.0[k], c.1[k], half[k]) >= clearance + MARGIN)
    })
}

/// Proof that no plan on the grid's moves has every robot home within the first `steps` steps:
/// at each of them some goal is covered by a block (no way onto it, nor a stay on it, is clear).
#[derive(Debug, Clone, PartialEq)]
pub struct NeverAllHome {
    pub steps: usize,
    /// Per robot, the steps among them at which its goal was covered.
    pub covered: Vec<usize>,
}

/// Whether the blocks of `sc` leave every goal reachable at once at some step `1..=steps`
/// (`None`: they do, or there is no block; no proof either way that the robots can make it),
/// else the proof. Unlike [`unreachable`] it needs no cycle, so it also holds for many blocks
/// whose whole state never repeats within a run: for a run that used its `max_steps`, or for a
/// benchmark instance that no planner can finish (issue 9: 200 robots among 40 blocks on a
/// 32 × 32 map). The blocks are run as the simulator runs them, each step looking only at the
/// goals near a block's sweep (a grid of the goals' nodes): steps × blocks × the goals near one.
pub fn never_all_home(sc: &Scenario, ws: &Workspace, steps: usize) -> Option<NeverAllHome> {
    if sc.moving.is_empty() {
        return None;
    }
    let clear = sc.sim.obstacle_clearance;
    let from: Vec<Option<Vec<Point>>> = sc.robots.iter().map(|r| ways_onto(ws, r.goal)).collect();
    let mut at_node: HashMap<usize, Vec<usize>> = HashMap::new();
    for (i, f) in from.iter().enumerate() {
        if let Some(f) = f {
            at_node.entry(ws.nearest_node(f[0])).or_default().push(i);
        }
    }
    // A block can come within `clearance` of a robot on its way onto a goal only if the goal is
    // within this of the block's swept box (a way onto a goal is one move long at most).
    let reach = clear + ws.resolution * std::f64::consts::SQRT_2 + 1e-6;
    let mut blocks = Blocks::new(&sc.moving);
    let mut rng = Blocks::stream(sc.seed);
    let mut covered = vec![0; sc.robots.len()];
    let mut near: Vec<(usize, usize)> = Vec::new();
    let mut group = Vec::new();
    for _ in 1..=steps {
        let c0 = blocks.centers.clone();
        blocks.advance(&sc.world, &mut rng);
        let c1 = &blocks.centers;
        near.clear();
        for k in 0..c0.len() {
            let lo = c0[k].min(c1[k]) - blocks.half[k] - Point::new(reach, reach);
            let hi = c0[k].max(c1[k]) + blocks.half[k] + Point::new(reach, reach);
            let (x0, y0) = ws.node_coords(ws.nearest_node(lo));
            let (x1, y1) = ws.node_coords(ws.nearest_node(hi));
            for y in y0..=y1 {
                for x in x0..=x1 {
                    if let Some(goals) = at_node.get(&(y * ws.nx + x)) {
                        near.extend(goals.iter().map(|&i| (i, k)));
                    }
                }
            }
        }
        near.sort_unstable();
        let mut open = true;
        for run in near.chunk_by(|a, b| a.0 == b.0) {
            let i = run[0].0;
            group.clear();
            group.extend(run.iter().map(|&(_, k)| k));
            let f = from[i].as_deref().expect("only goals on nodes are indexed");
            if !on_goal_clear(f, (&c0, c1), &blocks.half, &group, clear) {
                covered[i] += 1;
                open = false;
            }
        }
        if open {
            return None;
        }
    }
    Some(NeverAllHome { steps, covered })
}

/// Robot-block-steps of reachability the proof may test (robots × period × blocks, five places
/// a robot may be on its goal from): beyond it no proof is tried (1,000 robots among 50 blocks
/// over a period of 10,000 steps would be 2.5 G distance tests after the run).
const MAX_TESTS: usize = 100_000_000;

/// Why robots cannot all be home after step `from` (the run's last) once the blocks repeat, by
/// robot (`None`: no proof): a robot whose goal no step of the cycle leaves reachable; or, when
/// every step leaves some goal out of reach (each alone reachable at some step), the robots whose
/// goals are out of reach at some step. Only from the cycle's start on: the steps before it are
/// not looked at, so a run that ended earlier gets no proof.
pub(super) fn unreachable(sc: &Scenario, ws: &Workspace, from: usize) -> Vec<Option<String>> {
    let mut out = vec![None; sc.robots.len()];
    let Some(cycle) = Cycle::find(sc) else {
        return out;
    };
    let tests = (sc.robots.len() * cycle.period).saturating_mul(5 * sc.moving.len());
    if from < cycle.start || tests > MAX_TESTS {
        return out;
    }
    let clear = sc.sim.obstacle_clearance;
    let open: Vec<Vec<bool>> = sc
        .robots
        .iter()
        .map(|r| cycle.reachable(ws, r.goal, clear))
        .collect();
    let repeat = format!(
        "the blocks' motion repeats every {} steps from step {}",
        cycle.period, cycle.start
    );
    for (i, o) in open.iter().enumerate() {
        if o.iter().all(|&r| !r) {
            out[i] = Some(format!(
                "its goal is covered by a block at every step ({repeat}): out of reach"
            ));
        }
    }
    let together = (0..cycle.period).any(|s| open.iter().all(|o| o[s]));
    if out.iter().all(Option::is_none) && !together {
        let who: Vec<usize> = (0..sc.robots.len())
            .filter(|&i| open[i].iter().any(|&r| !r))
            .collect();
        let names: Vec<&str> = who.iter().map(|&i| sc.robots[i].name.as_str()).collect();
        let note = format!(
            "no step leaves every goal reachable at once ({repeat}; goals covered at some \
             step: {}): out of reach",
            names.join(", ")
        );
        for &i in &who {
            out[i] = Some(note.clone());
        }
    }
    out
}
