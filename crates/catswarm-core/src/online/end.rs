//! When a run is over although some robot is not home, and why each such robot is not.
//!
//! A run is *settled* when, for [`SETTLE_STEPS`] steps in a row, no block moved, no robot came
//! onto or left its goal, and no robot stood anywhere it had not stood before in the run: every
//! robot's position repeats what it already did, so the run would only go on repeating itself.
//! The step loop then stops early instead of spending the rest of `max_steps`.

use std::collections::{HashMap, HashSet, VecDeque};

use crate::geometry::{Point, SAME_POINT};
use crate::run::End;
use crate::scenario::Scenario;
use crate::workspace::{Node, Workspace};

/// Steps without anything new before a run counts as settled. Generous: the deadlock handling
/// escalates over a few dozen steps (stall counts of 6, back-offs, joint replans), so a run that
/// repeats itself for this long has tried what it has.
pub const SETTLE_STEPS: usize = 200;

/// A robot that stood somewhere new within this many steps of the end is still on its way.
const HELD_STEPS: usize = 20;
/// Robots whose blocker is searched for; the others are only said to make no progress.
const MAX_ANALYSED: usize = 256;
/// Nodes one such search may reach.
const MAX_SEARCH: usize = 1 << 20;

/// What the loop watches to see that nothing changes any more.
pub(super) struct Watch {
    /// Per robot, every position it has stood on (quantised to 1e-6).
    seen: Vec<HashSet<(i64, i64), PlaceHash>>,
    /// Per robot, the place it stood on at the last step (in `seen` already: a robot that did not
    /// move costs no lookup).
    last: Vec<(i64, i64)>,
    /// Per robot, the last step it stood somewhere new.
    pub(super) new_at: Vec<usize>,
    /// The last step anything new happened (a new position, an arrival or departure, a block
    /// moving).
    changed_at: usize,
    home: Vec<bool>,
    blocks: Vec<Point>,
}

/// Quantised places are our own numbers (no untrusted keys): a multiply-and-rotate hash is
/// enough, and far cheaper than SipHash for every robot every step.
#[derive(Default)]
struct PlaceHasher(u64);

impl std::hash::Hasher for PlaceHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }
    fn write_u64(&mut self, n: u64) {
        self.0 = (self.0.rotate_left(23) ^ n).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    }
    fn write_i64(&mut self, n: i64) {
        self.write_u64(n as u64);
    }
}

type PlaceHash = std::hash::BuildHasherDefault<PlaceHasher>;

fn key(p: Point) -> (i64, i64) {
    (round_i64(p.x * 1e6), round_i64(p.y * 1e6))
}

/// `v.round() as i64` (half away from zero, saturating, NaN to 0) without `round`, a libm call
/// on baseline x86-64 without SSE4.1 (the watch asks it twice per robot and step). Below
/// 2^53 the truncation is exact and so is the fraction left; above, `v` is whole and the fraction
/// 0; beyond `i64`'s range the truncation saturates as the plain version does. Tested against it.
#[inline]
fn round_i64(v: f64) -> i64 {
    let t = v as i64;
    let f = v - t as f64;
    if f >= 0.5 {
        t.saturating_add(1)
    } else if f <= -0.5 {
        t.saturating_sub(1)
    } else {
        t
    }
}

impl Watch {
    pub(super) fn new(pos: &[Point], goals: &[Point], blocks: &[Point]) -> Watch {
        Watch {
            seen: pos
                .iter()
                .map(|&p| [key(p)].into_iter().collect())
                .collect(),
            last: pos.iter().map(|&p| key(p)).collect(),
            new_at: vec![0; pos.len()],
            changed_at: 0,
            home: pos
                .iter()
                .zip(goals)
                .map(|(p, g)| p.distance(*g) <= SAME_POINT)
                .collect(),
            blocks: blocks.to_vec(),
        }
    }

    /// Books step `t`'s positions; `true` when the run has settled.
    pub(super) fn observe(
        &mut self,
        t: usize,
        pos: &[Point],
        goals: &[Point],
        blocks: &[Point],
    ) -> bool {
        for (i, &p) in pos.iter().enumerate() {
            let k = key(p);
            if k != self.last[i] && self.seen[i].insert(k) {
                self.new_at[i] = t;
                self.changed_at = t;
            }
            self.last[i] = k;
            let home = p.distance(goals[i]) <= SAME_POINT;
            if home != self.home[i] {
                self.home[i] = home;
                self.changed_at = t;
            }
        }
        if blocks != self.blocks.as_slice() {
            self.blocks.clear();
            self.blocks.extend_from_slice(blocks);
            self.changed_at = t;
        }
        t - self.changed_at >= SETTLE_STEPS
    }

    /// Counts step `t` as a change: the run is not settled while something is bound to change.
    pub(super) fn hold(&mut self, t: usize) {
        self.changed_at = t;
    }
}

/// A point as messages write it: `[4, 2.5]`.
fn at(p: Point) -> String {
    format!("[{}, {}]", round(p.x), round(p.y))
}

fn round(v: f64) -> f64 {
    (v * 1e3).round() / 1e3
}

/// Why each robot is not on its goal at the end of a run that stopped for `end` at step `t`
/// (`None` for a robot on its goal). For a robot held in place, the robot in its way: the first
/// one whose body (the nodes closer to it than `robot_separation`) covers a node of its shortest
/// way to the goal (the planning grid, other robots ignored), and whether that body closes the
/// passage (no way around it: a one-cell corridor).
pub(super) fn reasons(
    sc: &Scenario,
    ws: &Workspace,
    pos: &[Point],
    new_at: &[usize],
    end: End,
    t: usize,
) -> Vec<Option<String>> {
    let mut near: HashMap<Node, Vec<usize>> = HashMap::new();
    for (j, &p) in pos.iter().enumerate() {
        near.entry(ws.nearest_node(p)).or_default().push(j);
    }
    let mut analysed = 0;
    let stopped = match end {
        End::Arrived | End::Settled => String::new(),
        End::MaxSteps => format!(" (max_steps = {} ran out)", sc.sim.max_steps),
        End::TimeLimit => format!(" (the time limit stopped the run at step {t})"),
        End::Interrupted => format!(" (the run was interrupted at step {t})"),
        End::MemoryLimit => format!(" (the run kept as many steps as memory allows: {t})"),
    };
    let away = (0..pos.len()).any(|i| pos[i].distance(sc.robots[i].goal) > 1e-6);
    // Out of reach for good: the blocks' cycle keeps a goal (or every goal at once) covered
    // for a robot that moves on the map's grid (the catswarm method's joint plan does).
    let on_grid = sc.world.map.is_some() && sc.sim.method == crate::scenario::Method::Catswarm;
    let mut out_of_reach = if away && on_grid {
        super::cycle::unreachable(sc, ws, t)
    } else {
        vec![None; pos.len()]
    };
    // Without a cycle (many blocks), the steps the run had: none of them left every goal
    // reachable at once, so no plan could have ended it sooner.
    if away && on_grid && end == End::MaxSteps && out_of_reach.iter().all(Option::is_none) {
        if let Some(p) = super::cycle::never_all_home(sc, ws, t) {
            for (i, o) in out_of_reach.iter_mut().enumerate() {
                let own = match p.covered[i] {
                    0 => "never this one's".to_string(),
                    n => format!("this one's at {n} of them"),
                };
                *o = Some(format!(
                    "no plan on the grid has every robot home by step {t}: at each step some \
                     goal is covered by a block ({own})"
                ));
            }
        }
    }
    (0..pos.len())
        .map(|i| {
            if pos[i].distance(sc.robots[i].goal) <= 1e-6 {
                return None;
            }
            if let Some(why) = &out_of_reach[i] {
                return Some(format!("{why}{stopped}"));
            }
            if end != End::Settled && t - new_at[i] < HELD_STEPS {
                return Some(format!("still on its way at {}{stopped}", at(pos[i])));
            }
            // A search per robot held: bounded, for a crowd on a huge map.
            analysed += 1;
            let held = (analysed <= MAX_ANALYSED)
                .then(|| held_by(sc, ws, pos, &near, i))
                .flatten();
            let what = held.unwrap_or_else(|| format!("makes no progress at {}", at(pos[i])));
            Some(format!("{what} from step {}{stopped}", new_at[i]))
        })
        .collect()
}

/// The nodes within `r` of `p`.
fn body(ws: &Workspace, p: Point, r: f64) -> Vec<Node> {
    let k = (r / ws.resolution).ceil() as i64 + 1;
    let (cx, cy) = ws.node_coords(ws.nearest_node(p));
    let mut out = Vec::new();
    for y in cy as i64 - k..=cy as i64 + k {
        for x in cx as i64 - k..=cx as i64 + k {
            if x < 0 || y < 0 || x >= ws.nx as i64 || y >= ws.ny as i64 {
                continue;
            }
            let n = y as usize * ws.nx + x as usize;
            if ws.node_point(n).distance(p) < r {
                out.push(n);
            }
        }
    }
    out
}

/// The robot in robot `i`'s way, as a phrase: `cannot pass B in a one-cell corridor at [..]` or
/// `B stands in its way at [..]`; `None` when no robot stands on its way. The way is the
/// planning grid's shortest (other robots ignored), or the straight line to the goal where the
/// grid does not join the two (a passage narrower than the grid sees).
fn held_by(
    sc: &Scenario,
    ws: &Workspace,
    pos: &[Point],
    near: &HashMap<Node, Vec<usize>>,
    i: usize,
) -> Option<String> {
    let goal = sc.robots[i].goal;
    let ends = attach(ws, pos[i]).zip(attach(ws, goal));
    let grid_way = ends.and_then(|(a, b)| shortest_way(ws, a, b, &HashSet::new()));
    let way: Vec<Point> = match &grid_way {
        Some(w) => w.iter().map(|&n| ws.node_point(n)).collect(),
        None => {
            let k = (pos[i].distance(goal) / (0.5 * ws.resolution))
                .ceil()
                .max(1.0) as usize;
            (0..=k)
                .map(|s| pos[i].lerp(goal, s as f64 / k as f64))
                .collect()
        }
    };
    let sep = sc.sim.robot_separation.max(ws.resolution * 0.5);
    let r = (sep / ws.resolution).ceil() as i64 + 1;
    let j = way.iter().find_map(|&q| {
        let (x, y) = ws.node_coords(ws.nearest_node(q));
        (-r..=r)
            .flat_map(|dy| (-r..=r).map(move |dx| (x as i64 + dx, y as i64 + dy)))
            .filter(|&(a, b)| a >= 0 && b >= 0 && a < ws.nx as i64 && b < ws.ny as i64)
            .filter_map(|(a, b)| near.get(&(b as usize * ws.nx + a as usize)))
            .flatten()
            .copied()
            .find(|&j| j != i && pos[j].distance(q) < sep)
    })?;
    let name = &sc.robots[j].name;
    let on_goal = if pos[j].distance(sc.robots[j].goal) <= 1e-6 {
        ", on its own goal,"
    } else {
        ""
    };
    let closed = match (ends, &grid_way) {
        // The grid's way around the other robot's body.
        (Some((a, b)), Some(_)) => {
            let body: HashSet<Node> = body(ws, pos[j], sep).into_iter().collect();
            shortest_way(ws, a, b, &body).is_none()
        }
        // No room beside it on either side, across the line to the goal.
        _ => {
            let d = (goal - pos[i]).normalize_or_zero();
            let side = Point::new(-d.y, d.x) * sep;
            !ws.segment_free(pos[j], pos[j] + side) && !ws.segment_free(pos[j], pos[j] - side)
        }
    };
    Some(if closed {
        format!(
            "cannot pass {name}{on_goal} in a one-cell corridor at {}",
            at(pos[j])
        )
    } else {
        format!("{name}{on_goal} stands in its way at {}", at(pos[j]))
    })
}

/// The free planning-grid node nearest `p` that a free segment joins to it.
fn attach(ws: &Workspace, p: Point) -> Option<Node> {
    crate::online::navigate::attach(ws, p)
        .into_iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(n, _)| n)
}

/// A shortest way (fewest moves) from `from` to `to` over free planning-grid edges, avoiding the
/// nodes `closed`; `None` when there is none.
fn shortest_way(ws: &Workspace, from: Node, to: Node, closed: &HashSet<Node>) -> Option<Vec<Node>> {
    let mut prev: HashMap<Node, Node> = HashMap::from([(from, from)]);
    let mut queue = VecDeque::from([from]);
    while let Some(n) = queue.pop_front() {
        if prev.len() > MAX_SEARCH {
            return None;
        }
        if n == to {
            let mut way = vec![to];
            let mut k = to;
            while k != from {
                k = prev[&k];
                way.push(k);
            }
            way.reverse();
            return Some(way);
        }
        for (m, _) in ws.neighbors(n) {
            if !closed.contains(&m) && !prev.contains_key(&m) {
                prev.insert(m, n);
                queue.push_back(m);
            }
        }
    }
    None
}

#[cfg(test)]
mod round_tests {
    use super::round_i64;
    use rand::{Rng, SeedableRng};

    /// The watch's rounding gives `round() as i64`'s answer: halves either side of zero, a
    /// hair around them, 2^52 to 2^64 and beyond, infinities, NaN, and random places scaled as
    /// the watch scales them.
    #[test]
    fn round_i64_is_round_as_i64() {
        let mut xs = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            -1.5,
            2.5,
            -2.5,
            0.49999999999999994,
            -0.49999999999999994,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
        ];
        for e in [52, 53, 62, 63, 64, 70] {
            let v = 2f64.powi(e);
            for x in [v, v + 0.5, v - 0.5, v + 1.0, v - 1.0, v * 1.5] {
                xs.extend([
                    x,
                    -x,
                    f64::from_bits(x.to_bits() + 1),
                    f64::from_bits(x.to_bits() - 1),
                ]);
            }
        }
        for k in -20..=20 {
            let h = f64::from(k) + 0.5;
            xs.extend([
                h,
                f64::from_bits(h.to_bits() + 1),
                f64::from_bits(h.to_bits() - 1),
            ]);
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(10);
        for _ in 0..100_000 {
            xs.push(rng.gen_range(-5000.0..5000.0) * 1e6);
            xs.push(rng.gen_range(-2.0..2.0));
        }
        for x in xs {
            assert_eq!(round_i64(x), x.round() as i64, "{x:e}");
        }
    }
}
