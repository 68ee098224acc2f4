//! The online phase, step by step: the blocks advance, every robot decides (collision detection,
//! then the cat swarm algorithm), everything moves.
//!
//! Robots decide one after another, and each robot's move is checked against the moves already
//! committed this step and against the *current* positions of the robots still to decide. So a
//! robot that has not decided can always stay where it is, and every pair of robots is checked
//! exactly once: robot–robot safety holds by construction, whatever the cat swarm chooses.

use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::csa;
use crate::deadlock::{self, Evade};
use crate::detect::{detect, SpatialHash};
use crate::geometry::{closest_approach, segment_point_distance, Point};
use crate::navigate::GoalField;
use crate::obstacles::{robot_block_distance, Blocks};
use crate::offline::OfflinePath;
use crate::run::{Mode, RobotTrack, Run};
use crate::scenario::Scenario;
use crate::workspace::Workspace;

/// Tolerance on the contract's distances. The verifier flags a distance below `limit - 1e-7`;
/// we allow down to `limit - 1e-9`, so robots on neighbouring cells of a unit grid (exactly one
/// separation apart) are allowed, and rounding can never make a violation.
pub(crate) const MARGIN: f64 = -1e-9;
/// Steps a robot foresees a block keeping its velocity.
const LOOKAHEAD: usize = 8;

/// One robot's state during the run.
#[derive(Debug, Clone)]
pub(crate) struct Bot {
    pub pos: Point,
    pub goal: Point,
    /// The plan; `path[cursor]` is the next point.
    pub path: Vec<Point>,
    pub cursor: usize,
    /// `suffix[k]`: length of the plan from `path[k]` to its end.
    suffix: Vec<f64>,
    pub arrived: bool,
    /// Best remaining length since the plan was last set, and steps since it last improved.
    best: f64,
    pub stall: u32,
    pub evade: Option<Evade>,
    /// Fixed priority drawn from the seed; lower decides first among equals and wins deadlocks.
    pub rank: u32,
}

impl Bot {
    pub fn set_path(&mut self, path: Vec<Point>) {
        let mut suffix = vec![0.0; path.len()];
        for k in (0..path.len().saturating_sub(1)).rev() {
            suffix[k] = suffix[k + 1] + path[k].distance(path[k + 1]);
        }
        self.path = path;
        self.suffix = suffix;
        self.cursor = self
            .path
            .iter()
            .position(|p| p.distance(self.pos) > 1e-12)
            .unwrap_or(self.path.len());
        self.best = self.remaining();
        self.stall = 0;
    }

    /// The next point of the plan (the robot's position when the plan is used up).
    pub fn next_point(&self) -> Point {
        self.path.get(self.cursor).copied().unwrap_or(self.pos)
    }

    /// Remaining length of the plan from the current position.
    pub fn remaining(&self) -> f64 {
        match self.path.get(self.cursor) {
            Some(p) => self.pos.distance(*p) + self.suffix[self.cursor],
            None => 0.0,
        }
    }

    /// The next `n` points of the plan.
    pub fn ahead(&self, n: usize) -> &[Point] {
        let end = (self.cursor + n).min(self.path.len());
        &self.path[self.cursor.min(end)..end]
    }
}

/// What the robots know this step: everyone's current position, the commitments so far, the
/// blocks' current and next positions.
pub(crate) struct StepView<'a> {
    pub ws: &'a Workspace,
    pub sep: f64,
    pub clear: f64,
    pub pos: &'a [Point],
    pub committed: &'a [Option<Point>],
    pub hash: &'a SpatialHash,
    pub blocks_now: &'a [Point],
    pub blocks_next: &'a [Point],
    pub blocks: &'a Blocks,
    pub reach: f64,
}

impl StepView<'_> {
    /// Whether robot `i` may move `from`→`to` this step: free of static obstacles, never closer
    /// than the separation to a committed move or an undecided robot, never closer than the
    /// clearance to a block's motion.
    pub fn safe(&self, i: usize, from: Point, to: Point, scratch: &mut Vec<usize>) -> bool {
        if from != to && (from.distance(to) > self.reach + 1e-9 || !self.ws.segment_free(from, to))
        {
            return false;
        }
        self.hash.near(from, self.sep + 2.0 * self.reach, scratch);
        for &j in scratch.iter() {
            if j == i {
                continue;
            }
            let d = match self.committed[j] {
                Some(nj) => closest_approach(from, to, self.pos[j], nj),
                None => segment_point_distance(from, to, self.pos[j]),
            };
            if d < self.sep + MARGIN {
                return false;
            }
        }
        (0..self.blocks_now.len()).all(|k| {
            robot_block_distance(
                from,
                to,
                self.blocks_now[k],
                self.blocks_next[k],
                self.blocks.half[k],
            ) >= self.clear + MARGIN
        })
    }

    /// How much the blocks threaten position `p` if the robot then stood still: a block threatens
    /// the lane it sweeps ahead of itself (its width plus the clearance, along its velocity), the
    /// more the sooner it gets there, for [`LOOKAHEAD`] steps ahead. 0 outside every lane. Only
    /// leaving the lane helps, so a dodge steps sideways instead of running ahead of the block
    /// into a wall.
    pub fn danger(&self, p: Point) -> f64 {
        let mut total = 0.0;
        for k in 0..self.blocks_next.len() {
            let v = self.blocks.velocities[k];
            let speed = v.length();
            if speed == 0.0 {
                continue;
            }
            let (u, h) = (v / speed, self.blocks.half[k]);
            let n = u.perp();
            let rel = p - self.blocks_next[k];
            let side = h.x * n.x.abs() + h.y * n.y.abs() + self.clear;
            let front = h.x * u.x.abs() + h.y * u.y.abs() + self.clear;
            let along = rel.dot(u);
            if rel.dot(n).abs() < side - 1e-9 && along > -front {
                let steps = (along - front).max(0.0) / speed;
                if steps <= LOOKAHEAD as f64 {
                    total += 1.0 + LOOKAHEAD as f64 - steps;
                }
            }
        }
        total
    }

    /// Whether a block is in the short or medium class of robot `p`'s surroundings: measured as
    /// the gap to the block's box less the clearance, in separation units (Algorithm 4 step 5).
    pub fn block_near(&self, p: Point, unit: f64) -> bool {
        (0..self.blocks_now.len()).any(|k| {
            let h = self.blocks.half[k];
            let d = [self.blocks_now[k], self.blocks_next[k]]
                .iter()
                .map(|c| crate::geometry::point_rect_distance(p, *c - h, *c + h))
                .fold(f64::INFINITY, f64::min);
            d - self.clear <= 3.0 * unit
        })
    }
}

/// Runs the online phase on the offline paths (one per robot, scenario order).
pub fn simulate(sc: &Scenario, ws: &Workspace, paths: &[OfflinePath]) -> Run {
    simulate_until(sc, ws, paths, None).0
}

/// [`simulate`] with a cooperative deadline, checked once before each step: when the clock has
/// passed `deadline`, the run stops there and the flag is `true` (the `Run` holds the steps done
/// so far). A step in progress is not interrupted. `None`: no deadline.
pub fn simulate_until(
    sc: &Scenario,
    ws: &Workspace,
    paths: &[OfflinePath],
    deadline: Option<std::time::Instant>,
) -> (Run, bool) {
    let mut timed_out = false;
    let mut rng = ChaCha8Rng::seed_from_u64(sc.seed);
    let n = sc.robots.len();
    let sep = sc.sim.robot_separation;
    let clear = sc.sim.obstacle_clearance;
    let hop = ws.max_step();
    let unit = if sep > 0.0 { sep } else { ws.resolution };
    let mut ranks: Vec<u32> = (0..n as u32).collect();
    ranks.shuffle(&mut rng);
    let mut bots: Vec<Bot> = sc
        .robots
        .iter()
        .zip(paths)
        .zip(&ranks)
        .map(|((r, p), &rank)| {
            let mut b = Bot {
                pos: r.start,
                goal: r.goal,
                path: Vec::new(),
                cursor: 0,
                suffix: Vec::new(),
                arrived: r.start.distance(r.goal) <= 1e-9,
                best: 0.0,
                stall: 0,
                evade: None,
                rank,
            };
            b.set_path(p.points.clone());
            b
        })
        .collect();
    let mut fields: Vec<Option<Option<GoalField>>> = vec![None; n];
    let mut blocks = Blocks::new(&sc.moving);
    let mut tracks: Vec<RobotTrack> = bots
        .iter()
        .map(|b| RobotTrack {
            positions: vec![b.pos],
            modes: vec![Mode::Start],
            ..RobotTrack::default()
        })
        .collect();
    let mut block_tracks: Vec<Vec<Point>> = blocks.centers.iter().map(|&c| vec![c]).collect();
    let mut hash = SpatialHash::new((sep + 2.0 * hop).max(ws.resolution));
    let mut run = Run::default();
    let mut scratch = Vec::new();
    let mut objects = Vec::new();

    for t in 1..=sc.sim.max_steps as usize {
        if bots.iter().all(|b| b.arrived && b.evade.is_none()) && t > 1 {
            break;
        }
        if deadline.is_some_and(|d| std::time::Instant::now() >= d) {
            timed_out = true;
            break;
        }
        let blocks_now = blocks.centers.clone();
        blocks.advance(&sc.world, &mut rng);
        let blocks_next = blocks.centers.clone();

        let remaining: Vec<Option<f64>> = bots
            .iter()
            .map(|b| (!b.arrived).then(|| b.remaining()))
            .collect();
        let flags = csa::assign_flags(&remaining, sc.csa.mixture_ratio, &mut rng);

        hash.clear();
        for (i, b) in bots.iter().enumerate() {
            hash.insert(b.pos, i);
        }
        let pos: Vec<Point> = bots.iter().map(|b| b.pos).collect();
        run.deadlocks_resolved += deadlock::resolve(&mut bots, ws, &hash, sep, t, &mut fields);

        let mut committed: Vec<Option<Point>> = vec![None; n];
        // Who decides first: robots a block threatens, then evading, then stalled robots, then the
        // rest; arrived robots last. Within a class, by rank.
        let order = {
            let view = StepView {
                ws,
                sep,
                clear,
                pos: &pos,
                committed: &committed,
                hash: &hash,
                blocks_now: &blocks_now,
                blocks_next: &blocks_next,
                blocks: &blocks,
                reach: hop,
            };
            let mut order: Vec<(u8, u32, usize)> = bots
                .iter()
                .enumerate()
                .map(|(i, b)| {
                    let class = if view.danger(b.pos) > 0.0 {
                        0
                    } else if b.evade.is_some() {
                        1
                    } else if b.stall > 0 {
                        2
                    } else if !b.arrived {
                        3
                    } else {
                        4
                    };
                    (class, b.rank, i)
                })
                .collect();
            order.sort_unstable();
            order
        };
        let mut modes = vec![Mode::Wait; n];
        for &(_, _, i) in &order {
            let view = StepView {
                ws,
                sep,
                clear,
                pos: &pos,
                committed: &committed,
                hash: &hash,
                blocks_now: &blocks_now,
                blocks_next: &blocks_next,
                blocks: &blocks,
                reach: hop,
            };
            let clock = std::time::Instant::now();
            let (next, mode, replan) = decide(
                i,
                &bots,
                &view,
                &flags,
                sc,
                unit,
                &mut rng,
                &mut fields,
                &mut scratch,
                &mut objects,
            );
            if mode == Mode::Seek {
                run.seek_decisions += 1;
                run.seek_seconds += clock.elapsed().as_secs_f64();
            }
            committed[i] = Some(next);
            modes[i] = mode;
            let b = &mut bots[i];
            let moved = next.distance(b.pos) > 1e-12;
            let on_plan = b
                .path
                .get(b.cursor)
                .is_some_and(|p| p.distance(next) <= 1e-12);
            b.pos = next;
            if replan && b.evade.is_none() {
                let f = field(&mut fields, ws, i, b.goal);
                if let Some(route) = f.and_then(|f| f.route(ws, next)) {
                    b.set_path(route);
                    b.arrived = false;
                }
            } else if on_plan {
                b.cursor += 1;
            } else if moved {
                // Off the plan without a replan (a dodge): rejoin the plan from here when its next
                // point is one free move away, else give up any evasion and replan to the goal.
                let rejoin = b
                    .path
                    .get(b.cursor)
                    .copied()
                    .filter(|&q| q.distance(next) <= hop + 1e-9 && ws.segment_free(next, q));
                if let Some(q) = rejoin {
                    let mut p = vec![next, q];
                    p.extend_from_slice(&b.path[b.cursor + 1..]);
                    b.set_path(p);
                } else {
                    b.evade = None;
                    let f = field(&mut fields, ws, i, b.goal);
                    if let Some(route) = f.and_then(|f| f.route(ws, next)) {
                        b.set_path(route);
                        b.arrived = false;
                    }
                }
            }
        }
        for (i, b) in bots.iter_mut().enumerate() {
            let rem = b.remaining();
            let holding = b
                .evade
                .as_ref()
                .is_some_and(|e| b.pos.distance(e.refuge) <= 1e-9);
            if rem < b.best - 1e-9 || holding {
                b.best = rem.min(b.best);
                b.stall = 0;
            } else if !b.arrived {
                b.stall += 1;
            }
            if b.evade.is_none() && b.pos.distance(b.goal) <= 1e-9 {
                b.arrived = true;
                b.stall = 0;
            }
            let mode = if b.arrived && modes[i] == Mode::Wait {
                Mode::Arrived
            } else {
                modes[i]
            };
            let tr = &mut tracks[i];
            match mode {
                Mode::Seek => tr.seek_steps += 1,
                Mode::Track => tr.track_steps += 1,
                Mode::Wait => tr.wait_steps += 1,
                _ => {}
            }
            tr.positions.push(b.pos);
            tr.modes.push(mode);
        }
        for (k, c) in blocks.centers.iter().enumerate() {
            block_tracks[k].push(*c);
        }
        run.steps = t;
    }
    run.robots = tracks;
    run.blocks = block_tracks;
    (run, timed_out)
}

/// The robot's distance-to-goal field, computed on first use.
pub(crate) fn field<'f>(
    fields: &'f mut [Option<Option<GoalField>>],
    ws: &Workspace,
    i: usize,
    goal: Point,
) -> Option<&'f GoalField> {
    fields[i]
        .get_or_insert_with(|| GoalField::new(ws, goal))
        .as_ref()
}

/// One robot's decision: its next position, how it got there, and whether to replan from there
/// (Step 6.6, after a seek move).
#[allow(clippy::too_many_arguments)]
fn decide(
    i: usize,
    bots: &[Bot],
    view: &StepView<'_>,
    flags: &[bool],
    sc: &Scenario,
    unit: f64,
    rng: &mut ChaCha8Rng,
    fields: &mut [Option<Option<GoalField>>],
    scratch: &mut Vec<usize>,
    objects: &mut Vec<(usize, Point, Point)>,
) -> (Point, Mode, bool) {
    let b = &bots[i];
    let here = b.pos;
    let stay_ok = view.safe(i, here, here, scratch) && view.danger(here) == 0.0;
    if b.arrived && b.evade.is_none() {
        if stay_ok {
            return (here, Mode::Arrived, false);
        }
        // A block is coming for a robot on its goal: step aside, come back afterwards.
        return seek(i, b, view, sc, rng, fields, scratch, true);
    }
    let intent = b.next_point();
    // Algorithm 2: the robots around the current and next positions.
    view.hash.near(here, 4.0 * unit + 2.0 * view.reach, scratch);
    objects.clear();
    for &j in scratch.iter() {
        if j != i {
            let nj = view.committed[j].unwrap_or_else(|| bots[j].next_point());
            objects.push((j, view.pos[j], nj));
        }
    }
    let det = detect(here, intent, objects, unit);
    let block_near = view.block_near(here, unit) || view.block_near(intent, unit);
    let intent_ok =
        intent != here && view.safe(i, here, intent, scratch) && view.danger(intent) == 0.0;
    if !det.collision() && !block_near && intent_ok {
        return (intent, Mode::Path, false);
    }
    // Algorithm 4. Evading robots keep to their way out (track mode) unless a block forces a dodge.
    let seek_mode = if b.evade.is_some() {
        false
    } else {
        flags[i] || block_near
    };
    if !seek_mode {
        if intent_ok {
            return (intent, Mode::Track, false);
        }
        if stay_ok {
            return (here, Mode::Wait, false);
        }
    }
    seek(i, b, view, sc, rng, fields, scratch, b.evade.is_none())
}

/// Seek mode (Algorithm 4 step 6): copies around the robot, the unsafe ones dropped (6.3), the
/// shortest path to the goal wins (eq. 12), ties by eq. 13; none left: wait (6.4).
#[allow(clippy::too_many_arguments)]
fn seek(
    i: usize,
    b: &Bot,
    view: &StepView<'_>,
    sc: &Scenario,
    rng: &mut ChaCha8Rng,
    fields: &mut [Option<Option<GoalField>>],
    scratch: &mut Vec<usize>,
    replan: bool,
) -> (Point, Mode, bool) {
    let ws = view.ws;
    let here = b.pos;
    let copies = csa::seek_copies(here, ws.resolution, &sc.csa, sc.sim.moves, rng);
    let target = b.evade.as_ref().map_or(b.goal, |e| e.refuge);
    let f = if b.evade.is_none() {
        field(fields, ws, i, b.goal)
    } else {
        None
    };
    let fitness = |p: Point| f.map_or_else(|| p.distance(target), |f| f.value_at(ws, p));
    let mut cands: Vec<(Point, f64)> = Vec::new();
    for c in copies {
        if view.safe(i, here, c, scratch) {
            let fit = fitness(c) + 1e3 * view.danger(c);
            if fit.is_finite() {
                cands.push((c, fit));
            }
        }
    }
    if cands.is_empty() {
        // Step 6.4: no copy left, the robot waits. If waiting is not safe either (a block comes),
        // any safe move beats standing in its way.
        let stay = view.safe(i, here, here, scratch);
        if !stay || view.danger(here) > 0.0 {
            let mut best: Option<(Point, f64)> = None;
            for (dx, dy) in crate::workspace::DIRS {
                let c = here + Point::new(dx as f64, dy as f64) * ws.resolution;
                if view.safe(i, here, c, scratch) {
                    let s = view.danger(c) * 1e3 + c.distance(target);
                    if best.is_none_or(|(_, bs)| s < bs) {
                        best = Some((c, s));
                    }
                }
            }
            if let Some((c, _)) = best {
                return (c, Mode::Seek, replan);
            }
        }
        return (here, Mode::Wait, false);
    }
    let best_fit = cands.iter().map(|c| c.1).fold(f64::INFINITY, f64::min);
    let ties: Vec<Point> = cands
        .iter()
        .filter(|c| c.1 <= best_fit + 1e-9)
        .map(|c| c.0)
        .collect();
    let choice = if ties.len() == 1 {
        ties[0]
    } else {
        // Eq. 13: among equal path lengths, the smallest D / L of the copy's path.
        let score = |p: Point| {
            f.and_then(|f| f.route(ws, p))
                .map_or(f64::INFINITY, |r| csa::tie_break_score(&r))
        };
        let mut best = (ties[0], score(ties[0]));
        for &p in &ties[1..] {
            let s = score(p);
            if s < best.1 - 1e-12 {
                best = (p, s);
            }
        }
        best.0
    };
    if choice.distance(here) <= 1e-12 {
        (here, Mode::Wait, false)
    } else {
        (choice, Mode::Seek, replan)
    }
}
