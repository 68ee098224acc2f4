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

use rand::SeedableRng;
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
        let mut rng = ChaCha8Rng::seed_from_u64(sc.seed);
        rng.set_stream(1);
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

    /// For each step of the cycle, whether a robot can be on the node `goal` at that step's end:
    /// staying there, or stepping onto it from a neighbour, keeping `clearance` from every block
    /// (the planner's measure and margin).
    pub(super) fn reachable(&self, ws: &Workspace, goal: Point, clearance: f64) -> Vec<bool> {
        let Some(n) = ws.node_at(goal) else {
            return vec![true; self.period];
        };
        let g = ws.node_point(n);
        let from: Vec<Point> = std::iter::once(g)
            .chain(ws.neighbors(n).map(|(m, _)| ws.node_point(m)))
            .collect();
        (1..=self.period)
            .map(|s| {
                let (c0, c1) = (&self.frames[s - 1], &self.frames[s]);
                from.iter().any(|&p| {
                    (0..self.half.len()).all(|k| {
                        robot_block_distance(p, g, c0[k], c1[k], self.half[k]) >= clearance + MARGIN
                    })
                })
            })
            .collect()
    }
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
