//! Space-utilisation optimisation (beyond the paper, after LaCAM3's "scatter", Okumura 2024; our
//! own formulation): before a static search, every robot gets one path to its goal that avoids
//! the nodes the other robots' paths use, within [`MARGIN`] steps of its shortest. PIBT then takes
//! a robot's next node on that path first when the robot stands on it ([`Scatter::next`]), so
//! flows spread over parallel aisles instead of all taking the one shortest way and meeting
//! head-on in it. Without blocks only (a search among blocks plans around them instead).
//!
//! A path's cost is its collisions with the others' paths, step by step (as LaCAM3 counts them):
//! another robot on the node it enters at that step, another taking the same edge the other way,
//! and a node where another robot already rests on its goal. Each robot's path is found by a
//! best-first search over nodes (fewest collisions, then shortest), and all are improved in
//! rounds against the others while the total falls. Departure from LaCAM3: robots in their index
//! order each round, not a random one (no random draw at all), and at most [`ROUNDS`] rounds.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::time::Instant;

use super::graph::{Graph, FAR};
use super::reserve::FxMap;

/// Steps a scattered path may be longer than the robot's shortest.
pub const MARGIN: u32 = 10;
/// Rounds of replanning every robot against the others' paths, at most (the first plans each
/// against those planned before it; after the second, only while the collisions fall and more
/// than one in [`FEW`] robots collides). Measured on warehouse-10-20-10-2-1 × 1,000 random-1: the
/// first plan's sum of costs 173,303 after two rounds, 159,637 after four.
pub const ROUNDS: usize = 4;
/// Collisions per robot below which more rounds are not worth their time (Berlin_1_256 × 1,000:
/// 810, then 38 collisions, then 18 at the cost of another second).
const FEW: u64 = 20;

/// Every robot's next node along its scattered path, by the node it stands on.
pub(crate) struct Scatter {
    next: Vec<FxMap<u32, u32>>,
}

impl Scatter {
    /// Paths for robots from `starts` to their goals (`dist`: each robot's distance table).
    /// Rounds stop at `deadline` (robots not planned yet get no path).
    pub fn new(
        g: &Graph<'_>,
        dist: &[Vec<u32>],
        starts: &[u32],
        deadline: Option<Instant>,
    ) -> Scatter {
        let n = starts.len();
        // Every path's steps stay within its robot's distance plus the margin.
        let horizon = (0..n)
            .filter_map(|i| Some(dist[i][starts[i] as usize]).filter(|&d| d != FAR))
            .max()
            .unwrap_or(0) as usize
            + MARGIN as usize
            + 2;
        let mut table = Collisions::new(n, g.ws.len(), horizon);
        let mut paths: Vec<Vec<u32>> = vec![Vec::new(); n];
        let mut search = Search::new(g.ws.len());
        let mut last = u64::MAX;
        for round in 0..ROUNDS {
            for i in 0..n {
                if i % 64 == 0 && deadline.is_some_and(|d| Instant::now() >= d) {
                    break;
                }
                table.enroll(&paths[i], -1);
                paths[i] = search.path(g, &dist[i], starts[i], &table);
                table.enroll(&paths[i], 1);
            }
            let now = paths.iter().map(|p| table.along(p)).sum::<u64>();
            if now * FEW <= n as u64 || (round >= 1 && now >= last) {
                break;
            }
            last = now;
        }
        let next = paths
            .iter()
            .map(|p| p.windows(2).map(|w| (w[0], w[1])).collect())
            .collect();
        Scatter { next }
    }

    /// Robot `i`'s next node on its path from `here`, when it stands on the path (not at its end).
    #[inline]
    pub fn next(&self, i: u32, here: u32) -> Option<u32> {
        self.next[i as usize].get(&here).copied()
    }
}

/// A best-first search's working arrays, reused from robot to robot.
struct Search {
    /// The search each node was last settled in, and where from.
    seen: Vec<u32>,
    from: Vec<u32>,
    round: u32,
}

impl Search {
    fn new(len: usize) -> Search {
        Search {
            seen: vec![0; len],
            from: vec![0; len],
            round: 0,
        }
    }

    /// The path from `start` to the goal (`d`'s zero) with the fewest collisions with the others' paths (`table`),
    /// then the shortest, among those at most [`MARGIN`] steps longer than the shortest; a node
    /// is settled by the first entry taken off the queue for it.
    fn path(&mut self, g: &Graph<'_>, d: &[u32], start: u32, table: &Collisions) -> Vec<u32> {
        if d[start as usize] == FAR {
            return vec![start];
        }
        self.round += 1;
        let limit = d[start as usize] + MARGIN;
        // Entries: (collisions, steps + distance left, steps, node, where from), least first,
        // and of equals the deepest (on an open grid every node between start and goal lies on
        // a shortest path: breadth first among them would settle them all).
        let mut open = BinaryHeap::new();
        open.push(Reverse((
            0u32,
            d[start as usize],
            Reverse(0u32),
            start,
            start,
        )));
        let mut end = start;
        while let Some(Reverse((cost, _, Reverse(steps), v, from))) = open.pop() {
            if self.seen[v as usize] == self.round {
                continue;
            }
            (self.seen[v as usize], self.from[v as usize]) = (self.round, from);
            if d[v as usize] == 0 {
                end = v;
                break;
            }
            let s = steps + 1;
            for &w in g.neighbors(v) {
                let f = s.saturating_add(d[w as usize]);
                if f > limit || self.seen[w as usize] == self.round {
                    continue;
                }
                open.push(Reverse((
                    cost + table.cost(v, w, steps),
                    f,
                    Reverse(s),
                    w,
                    v,
                )));
            }
        }
        let mut path = vec![end];
        while *path.last().unwrap() != start {
            let v = *path.last().unwrap();
            path.push(self.from[v as usize]);
        }
        path.reverse();
        path
    }
}

/// The others' paths, step by step: who enters a node at a step, who takes an edge, and when
/// robots come to rest on their goals.
struct Collisions {
    /// Robots entering each node at each step: dense (`step * nodes + node`) while nodes ×
    /// steps stay under [`DENSE_ENTRIES`], else by key; both give the same counts.
    at: Entries,
    moves: FxMap<u64, u32>,
    /// Per goal node: the steps robots' paths end there (they rest there from then on).
    rest: Vec<Vec<u32>>,
}

/// Node × step entries below which the table of robots entering nodes is a plain array of 16-bit
/// counts (at most one robot enters a node a step per robot: fewer than 65,536 robots). 32 M: 64
/// MB, Berlin_1_256 (65,536 nodes) at 450 steps; its hash map took a third of the scattering's
/// time there, the scattering 15% of a 10 s run (issue 10, session 9).
const DENSE_ENTRIES: usize = 32 << 20;

enum Entries {
    Dense { nodes: usize, count: Vec<u16> },
    Keyed(FxMap<u64, u32>),
}

impl Entries {
    #[inline]
    fn get(&self, t: u32, v: u32) -> u32 {
        match self {
            Entries::Dense { nodes, count } => count
                .get(t as usize * nodes + v as usize)
                .map_or(0, |&c| c as u32),
            Entries::Keyed(m) => m.get(&node_key(t, v)).copied().unwrap_or(0),
        }
    }

    fn bump(&mut self, t: u32, v: u32, by: i32) {
        match self {
            Entries::Dense { nodes, count } => {
                let k = t as usize * *nodes + v as usize;
                if k >= count.len() {
                    count.resize(k + 1, 0);
                }
                count[k] = count[k].wrapping_add_signed(by as i16);
            }
            Entries::Keyed(m) => {
                let c = m.entry(node_key(t, v)).or_insert(0);
                *c = c.wrapping_add_signed(by);
            }
        }
    }
}

impl Collisions {
    /// An empty table for the paths of `robots` on `nodes` nodes of at most `horizon` steps.
    fn new(robots: usize, nodes: usize, horizon: usize) -> Collisions {
        let at = if nodes.saturating_mul(horizon) <= DENSE_ENTRIES && robots <= u16::MAX as usize {
            Entries::Dense {
                nodes,
                count: vec![0; nodes * horizon],
            }
        } else {
            Entries::Keyed(FxMap::default())
        };
        Collisions {
            at,
            moves: FxMap::default(),
            rest: vec![Vec::new(); nodes],
        }
    }

    /// The collisions of a move `from`→`to` at step `t` (to `t + 1`) with the paths enrolled.
    #[inline]
    fn cost(&self, from: u32, to: u32, t: u32) -> u32 {
        let resting = self.rest[to as usize]
            .iter()
            .filter(|&&end| t + 1 > end)
            .count() as u32;
        // A robot taking the edge the other way stands on `to` at step `t`: from step 1 on, the
        // table of nodes entered says whether any does (most moves), before the edges are asked.
        let swaps = if t == 0 || self.at.get(t, to) > 0 {
            self.moves.get(&move_key(t, to, from)).copied().unwrap_or(0)
        } else {
            0
        };
        self.at.get(t + 1, to) + swaps + resting
    }

    /// The collisions along `path` with the paths enrolled (its own included, where counted).
    fn along(&self, path: &[u32]) -> u64 {
        path.windows(2)
            .enumerate()
            .map(|(t, w)| self.cost(w[0], w[1], t as u32).saturating_sub(1) as u64)
            .sum()
    }

    /// Adds (`by` 1) or removes (`by` -1) `path`.
    fn enroll(&mut self, path: &[u32], by: i32) {
        let Some(&end) = path.last() else {
            return;
        };
        for (t, w) in path.windows(2).enumerate() {
            self.at.bump(t as u32 + 1, w[1], by);
            let c = self
                .moves
                .entry(move_key(t as u32, w[0], w[1]))
                .or_insert(0);
            *c = c.wrapping_add_signed(by);
        }
        let steps = path.len() as u32 - 1;
        let r = &mut self.rest[end as usize];
        if by > 0 {
            r.push(steps);
        } else if let Some(k) = r.iter().position(|&s| s == steps) {
            r.swap_remove(k);
        }
    }
}

fn node_key(t: u32, v: u32) -> u64 {
    ((t as u64) << 32) | v as u64
}

fn move_key(t: u32, from: u32, to: u32) -> u64 {
    ((t as u64) << 44) ^ ((from as u64) << 22) ^ to as u64
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The dense table of 16-bit counts and the keyed one count the same collisions, for every
    /// move at every step, with paths enrolled and some taken out again (the keyed table is the
    /// one of 65,536 robots or more).
    #[test]
    fn the_dense_and_the_keyed_table_count_the_same_collisions() {
        let (nodes, horizon) = (30, 12);
        let mut dense = Collisions::new(100, nodes, horizon);
        let mut keyed = Collisions::new(1 << 16, nodes, horizon);
        assert!(matches!(dense.at, Entries::Dense { .. }));
        assert!(matches!(keyed.at, Entries::Keyed(_)));
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let paths: Vec<Vec<u32>> = (0..60)
            .map(|_| {
                let len = rng.gen_range(1..horizon);
                (0..len).map(|_| rng.gen_range(0..nodes as u32)).collect()
            })
            .collect();
        for (k, p) in paths.iter().enumerate() {
            for table in [&mut dense, &mut keyed] {
                table.enroll(p, 1);
                if k % 3 == 0 {
                    table.enroll(&paths[k / 2], -1);
                    table.enroll(&paths[k / 2], 1);
                }
            }
        }
        for t in 0..horizon as u32 {
            for from in 0..nodes as u32 {
                for to in 0..nodes as u32 {
                    assert_eq!(dense.cost(from, to, t), keyed.cost(from, to, t));
                }
            }
        }
        let along = |c: &Collisions| paths.iter().map(|p| c.along(p)).sum::<u64>();
        assert!(along(&dense) > 0);
        assert_eq!(along(&dense), along(&keyed));
    }
}
