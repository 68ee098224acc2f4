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
    /// Length of the way beyond the plan's last point, when the plan is a replanned route's
    /// first points only (0: the plan ends at the goal, or is an evasion's way).
    tail: f64,
    pub arrived: bool,
    /// Best remaining length since the plan was last set, and steps since it last improved.
    best: f64,
    pub stall: u32,
    pub evade: Option<Evade>,
    /// Fixed priority drawn from the seed; lower decides first among equals and wins deadlocks.
    pub rank: u32,
    /// Steps since the robot was last on its goal: the longer, the more it may push (PIBT).
    pub age: u32,
    /// A joint replan's positions for the coming steps, first first (see `joint`), and the
    /// partner who follows the other half in lockstep.
    pub script: std::collections::VecDeque<Point>,
    pub partner: usize,
}

impl Bot {
    /// Push priority: age first, then rank (a lower rank wins). Higher is stronger.
    fn priority(&self) -> u64 {
        ((self.age as u64) << 32) | (u32::MAX - self.rank) as u64
    }
}

impl Bot {
    pub fn set_path(&mut self, path: Vec<Point>) {
        let mut suffix = vec![0.0; path.len()];
        for k in (0..path.len().saturating_sub(1)).rev() {
            suffix[k] = suffix[k + 1] + path[k].distance(path[k + 1]);
        }
        self.path = path;
        self.suffix = suffix;
        self.tail = 0.0;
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

    /// A replanned route: its first points and the length of the rest.
    pub fn set_route(&mut self, (path, tail): (Vec<Point>, f64)) {
        self.set_path(path);
        self.tail = tail;
        self.best = self.remaining();
    }

    /// Remaining length of the plan from the current position.
    pub fn remaining(&self) -> f64 {
        self.tail
            + match self.path.get(self.cursor) {
                Some(p) => self.pos.distance(*p) + self.suffix[self.cursor],
                None => 0.0,
            }
    }

    /// Extends a partial route before the robot runs out of it.
    fn extend_route(&mut self, ws: &Workspace, f: &GoalField) {
        if self.tail <= 0.0 || self.cursor + ROUTE_POINTS / 4 < self.path.len() {
            return;
        }
        let last = *self.path.last().unwrap_or(&self.pos);
        if let Some((more, tail)) = f.route_within(ws, last, ROUTE_POINTS) {
            let (cursor, best, stall) = (self.cursor, self.best, self.stall);
            let mut path = std::mem::take(&mut self.path);
            path.extend_from_slice(&more[1..]);
            self.set_path(path);
            (self.cursor, self.best, self.stall, self.tail) = (cursor, best, stall, tail);
        }
    }

    /// The next `n` points of the plan.
    pub fn ahead(&self, n: usize) -> &[Point] {
        let end = (self.cursor + n).min(self.path.len());
        &self.path[self.cursor.min(end)..end]
    }
}

/// What the robots know this step: everyone's current position, the commitments so far, and the
/// blocks' positions now, next step (what Algorithm 2 uses) and a few steps further.
///
/// Blocks do not react to robots, so their rule (straight on, turning at walls, obstacles and each
/// other, a seeded draw when both reflections are blocked, from a random stream of their own)
/// foresees them exactly: `future[0]` is now, `future[s]` is `s` steps ahead.
pub(crate) struct StepView<'a> {
    pub ws: &'a Workspace,
    pub sep: f64,
    pub clear: f64,
    pub pos: &'a [Point],
    pub committed: &'a [Option<Point>],
    pub hash: &'a SpatialHash,
    pub future: &'a [Vec<Point>],
    /// Half sizes of the blocks.
    pub half: &'a [Point],
    /// Per block, the box around its centres over the foresight (a quick "nowhere near").
    pub sweep: &'a [(Point, Point)],
    pub reach: f64,
}

impl StepView<'_> {
    /// Whether robot `i` may move `from`→`to` this step: free of static obstacles, never closer
    /// than the separation to a committed move or an undecided robot, never closer than the
    /// clearance to a block's motion.
    pub fn safe(&self, i: usize, from: Point, to: Point, scratch: &mut Vec<usize>) -> bool {
        self.safe_except(i, usize::MAX, from, to, scratch)
    }

    /// [`Self::safe`], leaving robot `except` out (a partner whose move is checked with ours).
    pub fn safe_except(
        &self,
        i: usize,
        except: usize,
        from: Point,
        to: Point,
        scratch: &mut Vec<usize>,
    ) -> bool {
        if from != to && (from.distance(to) > self.reach + 1e-9 || !self.ws.segment_free(from, to))
        {
            return false;
        }
        self.hash.near(from, self.sep + 2.0 * self.reach, scratch);
        for &j in scratch.iter() {
            if j == i || j == except {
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
        self.clear_of_blocks(from, to, 1)
    }

    /// Whether the move `from`→`to` over the step that ends `s` steps ahead keeps the clearance
    /// from every block.
    pub fn clear_of_blocks(&self, from: Point, to: Point, s: usize) -> bool {
        let (a, b) = (&self.future[s - 1], &self.future[s]);
        let (lo, hi) = (from.min(to), from.max(to));
        (0..a.len()).all(|k| {
            // The boxes around the two motions apart by the clearance on some axis: clear.
            let reach = self.half[k] + Point::splat(self.clear + 1e-6);
            let (blo, bhi) = (a[k].min(b[k]) - reach, a[k].max(b[k]) + reach);
            let apart = lo.x > bhi.x || hi.x < blo.x || lo.y > bhi.y || hi.y < blo.y;
            apart || robot_block_distance(from, to, a[k], b[k], self.half[k]) >= self.clear + MARGIN
        })
    }

    /// How much the blocks threaten position `p` if the robot stood there from the next step
    /// on: every foreseen step whose block would come within the clearance adds weight, the
    /// sooner the more. 0 when no block will come near within the foresight.
    pub fn danger(&self, p: Point) -> f64 {
        let last = self.future.len() - 1;
        let near = (0..self.half.len()).any(|k| {
            let r = self.half[k] + Point::splat(self.clear + 1e-6);
            let (lo, hi) = self.sweep[k];
            p.x >= lo.x - r.x && p.x <= hi.x + r.x && p.y >= lo.y - r.y && p.y <= hi.y + r.y
        });
        if !near {
            return 0.0;
        }
        let mut total = 0.0;
        for s in 2..=last {
            if !self.clear_of_blocks(p, p, s) {
                total += (last + 2 - s) as f64;
            }
        }
        total
    }

    /// Whether a block is in the short or medium class of robot `p`'s surroundings: measured as
    /// the gap to the block's box less the clearance, in separation units (Algorithm 4 step 5).
    pub fn block_near(&self, p: Point, unit: f64) -> bool {
        (0..self.half.len()).any(|k| {
            let h = self.half[k];
            let d = [self.future[0][k], self.future[1][k]]
                .iter()
                .map(|c| crate::geometry::point_rect_distance(p, *c - h, *c + h))
                .fold(f64::INFINITY, f64::min);
            d - self.clear <= 3.0 * unit
        })
    }
}

/// Runs the online phase on the offline paths (one per robot, scenario order).
pub fn simulate(sc: &Scenario, ws: &Workspace, paths: &[OfflinePath]) -> Run {
    simulate_with(sc, ws, paths, &mut |_| {})
}

/// [`simulate`], calling `progress(t)` after each step `t` (for a progress bar).
pub fn simulate_with(
    sc: &Scenario,
    ws: &Workspace,
    paths: &[OfflinePath],
    progress: &mut dyn FnMut(usize),
) -> Run {
    online(sc, ws, paths, None, progress).0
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
    online(sc, ws, paths, deadline, &mut |_| {})
}

/// [`simulate_with`] and [`simulate_until`] in one: the run, and whether the deadline stopped it.
fn online(
    sc: &Scenario,
    ws: &Workspace,
    paths: &[OfflinePath],
    deadline: Option<std::time::Instant>,
    progress: &mut dyn FnMut(usize),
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
                tail: 0.0,
                arrived: r.start.distance(r.goal) <= 1e-9,
                best: 0.0,
                stall: 0,
                evade: None,
                rank,
                age: 0,
                script: std::collections::VecDeque::new(),
                partner: usize::MAX,
            };
            b.set_path(p.points.clone());
            b
        })
        .collect();
    let mut fields: Vec<Option<Option<GoalField>>> = vec![None; n];
    // The blocks run ahead of the robots by the foresight, on their own random stream.
    let mut blocks = Blocks::new(&sc.moving);
    let mut block_rng = ChaCha8Rng::seed_from_u64(sc.seed);
    block_rng.set_stream(1);
    let mut future: std::collections::VecDeque<Vec<Point>> = std::collections::VecDeque::new();
    future.push_back(blocks.centers.clone());
    for _ in 0..=LOOKAHEAD {
        blocks.advance(&sc.world, &mut block_rng);
        future.push_back(blocks.centers.clone());
    }
    let half = blocks.half.clone();
    let mut tracks: Vec<RobotTrack> = bots
        .iter()
        .map(|b| RobotTrack {
            positions: vec![b.pos],
            modes: vec![Mode::Start],
            ..RobotTrack::default()
        })
        .collect();
    let mut block_tracks: Vec<Vec<Point>> = future[0].iter().map(|&c| vec![c]).collect();
    let mut hash = SpatialHash::new(
        (sep + 2.0 * hop).max(ws.resolution),
        Point::splat(-1.0),
        Point::new(sc.world.width, sc.world.height) + Point::splat(1.0),
    );
    let mut run = Run::default();

    for t in 1..=sc.sim.max_steps as usize {
        if bots
            .iter()
            .all(|b| b.arrived && b.evade.is_none() && b.script.is_empty())
            && t > 1
        {
            break;
        }
        if deadline.is_some_and(|d| std::time::Instant::now() >= d) {
            timed_out = true;
            break;
        }
        for (i, b) in bots.iter_mut().enumerate() {
            if b.tail > 0.0 {
                let (goal, pos) = (b.goal, b.pos);
                if let Some(f) = field(&mut fields, ws, i, goal, pos) {
                    b.extend_route(ws, f);
                }
            }
        }
        let future_now: Vec<Vec<Point>> = future.iter().cloned().collect();
        let sweep: Vec<(Point, Point)> = (0..half.len())
            .map(|k| {
                let it = future_now.iter().map(|f| f[k]);
                (
                    it.clone().fold(Point::INFINITY, Point::min),
                    it.fold(Point::NEG_INFINITY, Point::max),
                )
            })
            .collect();

        let remaining: Vec<Option<f64>> = bots
            .iter()
            .map(|b| (!b.arrived).then(|| b.remaining()))
            .collect();
        let flags = csa::assign_flags(&remaining, sc.csa.mixture_ratio, &mut rng);

        let pos: Vec<Point> = bots.iter().map(|b| b.pos).collect();
        hash.rebuild(&pos);
        run.deadlocks_resolved += deadlock::resolve(&mut bots, ws, &hash, sep, t, &mut fields);

        let committed: Vec<Option<Point>> = vec![None; n];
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
                future: &future_now,
                half: &half,
                sweep: &sweep,
                reach: hop,
            };
            // Robots a block threatens go first, the least threatened (farthest down the lane)
            // first, so the ones ahead make room for those behind.
            let mut order: Vec<(u8, u64, u32, usize)> = bots
                .iter()
                .enumerate()
                .map(|(i, b)| {
                    let danger = view.danger(b.pos);
                    let class = if danger > 0.0 {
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
                    (class, (danger * 1e6) as u64, b.rank, i)
                })
                .collect();
            order.sort_unstable();
            order
        };
        let mut step = Step {
            ws,
            sc,
            unit,
            hop,
            pos: &pos,
            hash: &hash,
            future: &future_now,
            half: &half,
            sweep: &sweep,
            flags: &flags,
            bots: &mut bots,
            committed,
            busy: vec![false; n],
            modes: vec![Mode::Wait; n],
            fields: &mut fields,
            rng: &mut rng,
            scratch: Vec::new(),
            objects: Vec::new(),
            run: &mut run,
        };
        for &(_, _, _, i) in &order {
            step.settle(i, None, 0, 0);
        }
        let modes = std::mem::take(&mut step.modes);
        for (i, b) in bots.iter_mut().enumerate() {
            let rem = b.remaining();
            let holding = b
                .evade
                .as_ref()
                .is_some_and(|e| b.pos.distance(e.refuge) <= 1e-9);
            if !b.script.is_empty() {
                // A scripted pair keeps its own count of steps waited (see `settle_pair`).
            } else if rem < b.best - 1e-9 || holding {
                b.best = rem.min(b.best);
                b.stall = 0;
            } else if !b.arrived {
                b.stall += 1;
            }
            if b.evade.is_none() && b.pos.distance(b.goal) <= 1e-9 {
                b.arrived = true;
                b.stall = 0;
            }
            b.age = if b.pos.distance(b.goal) <= 1e-9 {
                0
            } else {
                b.age + 1
            };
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
        future.pop_front();
        blocks.advance(&sc.world, &mut block_rng);
        future.push_back(blocks.centers.clone());
        for (k, c) in future[0].iter().enumerate() {
            block_tracks[k].push(*c);
        }
        run.steps = t;
        progress(t);
    }
    if std::env::var_os("CATSWARM_DEBUG_FIELDS").is_some() {
        let made: Vec<usize> = fields
            .iter()
            .flatten()
            .flatten()
            .map(|f| f.settled())
            .collect();
        eprintln!(
            "fields made {} settled total {} free nodes {}",
            made.len(),
            made.iter().sum::<usize>(),
            ws.free.data.iter().filter(|&&f| f).count()
        );
    }
    run.robots = tracks;
    run.blocks = block_tracks;
    (run, timed_out)
}

/// Eq. 13 sums the distances between every pair of a copy's path points, O(N²): we score the
/// first points of each path only, where tied copies differ (their ways soon merge).
const TIE_BREAK_POINTS: usize = 48;

/// How many points of a replanned route a robot holds at a time (Step 6.6 replans often).
pub(crate) const ROUTE_POINTS: usize = 48;

/// How many robots deep one robot may push others out of its way in a step.
const PUSH_DEPTH: usize = 3;
/// Steps without progress after which a robot starts pushing.
const PUSH_STALL: u32 = 2;

/// One step's decisions. Robots settle one after another; a robot that cannot move may first
/// make the robot in its way settle, asking it to vacate its place (priority inheritance, as in
/// PIBT), to a depth of [`PUSH_DEPTH`]: beyond the paper, which lets such robots wait.
struct Step<'a> {
    ws: &'a Workspace,
    sc: &'a Scenario,
    unit: f64,
    hop: f64,
    pos: &'a [Point],
    hash: &'a SpatialHash,
    future: &'a [Vec<Point>],
    half: &'a [Point],
    sweep: &'a [(Point, Point)],
    flags: &'a [bool],
    bots: &'a mut Vec<Bot>,
    committed: Vec<Option<Point>>,
    /// Robots settled or being settled (on the chain of pushes) this step.
    busy: Vec<bool>,
    modes: Vec<Mode>,
    fields: &'a mut Vec<Option<Option<GoalField>>>,
    rng: &'a mut ChaCha8Rng,
    scratch: Vec<usize>,
    objects: Vec<(usize, Point, Point)>,
    run: &'a mut Run,
}

macro_rules! view {
    ($s:expr) => {
        StepView {
            ws: $s.ws,
            sep: $s.sc.sim.robot_separation,
            clear: $s.sc.sim.obstacle_clearance,
            pos: $s.pos,
            committed: &$s.committed,
            hash: $s.hash,
            future: $s.future,
            half: $s.half,
            sweep: $s.sweep,
            reach: $s.hop,
        }
    };
}

impl Step<'_> {
    /// Decides robot `i`'s move and commits it. `requester`: the robot that asked `i` to vacate.
    /// `inherited`: the push priority of the chain that asked, 0 when none.
    fn settle(&mut self, i: usize, requester: Option<usize>, depth: usize, inherited: u64) {
        if self.busy[i] {
            return;
        }
        self.busy[i] = true;
        if !self.bots[i].script.is_empty() && requester.is_none() && self.settle_pair(i) {
            return;
        }
        let clock = std::time::Instant::now();
        let here = self.bots[i].pos;
        let (mut next, mut mode, mut replan) = match requester {
            Some(r) => self.vacate(i, r),
            None => {
                let view = view!(self);
                decide(
                    i,
                    self.bots,
                    &view,
                    self.flags,
                    self.sc,
                    self.unit,
                    self.rng,
                    self.fields,
                    &mut self.scratch,
                    &mut self.objects,
                )
            }
        };
        if next == here && depth < PUSH_DEPTH && self.wants_push(i, requester) {
            let priority = inherited.max(self.bots[i].priority());
            if let Some(q) = self.push(i, requester, depth, priority) {
                (next, mode, replan) = (q, Mode::Seek, self.bots[i].evade.is_none());
                if requester.is_none() && self.bots[i].stall >= PUSH_STALL {
                    // A stalled robot got through by moving others: a deadlock resolved.
                    self.run.deadlocks_resolved += 1;
                }
            }
        }
        if mode == Mode::Seek {
            self.run.seek_decisions += 1;
            self.run.seek_seconds += clock.elapsed().as_secs_f64();
        }
        self.commit(i, next, mode, replan);
    }

    /// A scripted pair moves in lockstep: both take their next scripted positions together
    /// (checked as a pair, and each against everyone else), or both wait. A pair that cannot go on
    /// (a block comes, or it has waited 8 steps) drops its scripts and decides as usual.
    fn settle_pair(&mut self, i: usize) -> bool {
        let p = self.bots[i].partner;
        if p >= self.bots.len()
            || self.busy[p] && self.committed[p].is_none()
            || self.bots[p].script.is_empty()
        {
            self.bots[i].script.clear();
            return false;
        }
        if self.committed[p].is_some() {
            return false;
        }
        self.busy[p] = true;
        let (a0, p0) = (self.bots[i].pos, self.bots[p].pos);
        let (a1, p1) = (self.bots[i].script[0], self.bots[p].script[0]);
        let sep = self.sc.sim.robot_separation;
        let (go, stay) = {
            let v = view!(self);
            let mut sc = std::mem::take(&mut self.scratch);
            let go = closest_approach(a0, a1, p0, p1) >= sep + MARGIN
                && v.danger(a1) == 0.0
                && v.danger(p1) == 0.0
                && v.safe_except(i, p, a0, a1, &mut sc)
                && v.safe_except(p, i, p0, p1, &mut sc);
            // Waiting for the partner is fine unless a block is coming: then the script ends.
            let stay = v.safe(i, a0, a0, &mut sc)
                && v.safe(p, p0, p0, &mut sc)
                && v.danger(a0) == 0.0
                && v.danger(p0) == 0.0;
            self.scratch = sc;
            (go, stay)
        };
        let waited = self.bots[i].stall.max(self.bots[p].stall);
        if go || stay && waited < 8 {
            for (k, to) in [(i, if go { a1 } else { a0 }), (p, if go { p1 } else { p0 })] {
                let b = &mut self.bots[k];
                let mode = if to == b.pos { Mode::Wait } else { Mode::Track };
                self.committed[k] = Some(to);
                self.modes[k] = mode;
                b.pos = to;
                b.stall = if go { 0 } else { waited + 1 };
                if go {
                    b.script.pop_front();
                    if b.script.is_empty() {
                        let (goal, ws) = (b.goal, self.ws);
                        let f = field(self.fields, ws, k, goal, to);
                        if let Some(route) = f.and_then(|f| f.route_within(ws, to, ROUTE_POINTS)) {
                            self.bots[k].set_route(route);
                        }
                        self.bots[k].arrived = false;
                    }
                }
            }
            return true;
        }
        self.bots[i].script.clear();
        self.bots[p].script.clear();
        self.busy[p] = false;
        false
    }

    fn wants_push(&self, i: usize, requester: Option<usize>) -> bool {
        let b = &self.bots[i];
        b.script.is_empty()
            && (requester.is_some() || b.stall >= PUSH_STALL || view!(self).danger(b.pos) > 0.0)
    }

    /// What robot `i` would rather be at: its field's length to the goal (or to its refuge), and
    /// far more the more a block threatens the place.
    fn preference(&mut self, i: usize, q: Point) -> f64 {
        let b = &self.bots[i];
        let (goal, pos) = (b.goal, b.pos);
        let danger = view!(self).danger(q);
        let base = match &self.bots[i].evade {
            Some(e) => q.distance(e.refuge),
            None => field(self.fields, self.ws, i, goal, pos)
                .map_or_else(|| q.distance(goal), |f| f.value_at(self.ws, q)),
        };
        base + 1e3 * danger
    }

    /// The unit moves around robot `i`, best first by [`Self::preference`], that leave its place.
    fn moves_by_preference(&mut self, i: usize) -> Vec<(Point, f64)> {
        let here = self.bots[i].pos;
        let res = self.ws.resolution;
        let mut out: Vec<(Point, f64)> = crate::workspace::unit_moves(self.sc.sim.moves)
            .map(|d| here + d * res)
            .filter(|&q| self.ws.segment_free(here, q))
            .map(|q| (q, 0.0))
            .collect();
        for c in out.iter_mut() {
            c.1 = self.preference(i, c.0);
        }
        out.retain(|c| c.1.is_finite());
        out.sort_by(|a, b| {
            a.1.total_cmp(&b.1)
                .then(a.0.x.total_cmp(&b.0.x))
                .then(a.0.y.total_cmp(&b.0.y))
        });
        out
    }

    /// Robot `i` was asked by `requester` to leave its place: the best safe move away, else stay.
    /// (Moves onto the requester's place fail the safety test: it has not moved yet.)
    fn vacate(&mut self, i: usize, requester: usize) -> (Point, Mode, bool) {
        let _ = requester;
        let here = self.bots[i].pos;
        for (q, _) in self.moves_by_preference(i) {
            if view!(self).safe(i, here, q, &mut self.scratch) {
                return (q, Mode::Seek, self.bots[i].evade.is_none());
            }
        }
        (here, Mode::Wait, false)
    }

    /// Robot `i` cannot move: try its preferred moves, making the one or two undecided robots in
    /// the way settle first (asked to vacate). The first move that becomes safe.
    /// Only robots of lower priority than `priority` are pushed, so two robots cannot push each
    /// other back and forth: the one longer away from its goal goes first.
    fn push(
        &mut self,
        i: usize,
        requester: Option<usize>,
        depth: usize,
        priority: u64,
    ) -> Option<Point> {
        let here = self.bots[i].pos;
        let sep = self.sc.sim.robot_separation;
        let stay = self.preference(i, here);
        let urgent = requester.is_some() || view!(self).danger(here) > 0.0;
        for (q, pref) in self.moves_by_preference(i) {
            if !urgent && pref >= stay {
                break;
            }
            if requester.is_some_and(|r| q.distance(self.pos[r]) < sep)
                || !view!(self).clear_of_blocks(here, q, 1)
            {
                continue;
            }
            let mut near = std::mem::take(&mut self.scratch);
            self.hash.near(here, sep + 2.0 * self.hop, &mut near);
            let mut blockers = Vec::new();
            let mut fixed = false;
            for &j in &near {
                if j == i {
                    continue;
                }
                let d = match self.committed[j] {
                    Some(nj) => closest_approach(here, q, self.pos[j], nj),
                    None => segment_point_distance(here, q, self.pos[j]),
                };
                if d < sep + MARGIN {
                    let bj = &self.bots[j];
                    if self.busy[j]
                        || bj.priority() >= priority
                        || bj.evade.is_some()
                        || !bj.script.is_empty()
                    {
                        fixed = true;
                    } else {
                        blockers.push(j);
                    }
                }
            }
            self.scratch = near;
            if fixed || blockers.len() > 2 {
                continue;
            }
            for j in blockers {
                self.settle(j, Some(i), depth + 1, priority);
            }
            if view!(self).safe(i, here, q, &mut self.scratch) {
                return Some(q);
            }
        }
        None
    }

    /// Records robot `i`'s decision and updates its plan.
    fn commit(&mut self, i: usize, next: Point, mode: Mode, replan: bool) {
        let (ws, hop) = (self.ws, self.hop);
        self.committed[i] = Some(next);
        self.modes[i] = mode;
        let b = &mut self.bots[i];
        // Decided outside its pair (which dropped its script): no script any more.
        b.script.clear();
        let moved = next.distance(b.pos) > 1e-12;
        let on_plan = b
            .path
            .get(b.cursor)
            .is_some_and(|p| p.distance(next) <= 1e-12);
        b.pos = next;
        if replan && b.evade.is_none() {
            let f = field(self.fields, ws, i, b.goal, b.pos);
            if let Some(route) = f.and_then(|f| f.route_within(ws, next, ROUTE_POINTS)) {
                b.set_route(route);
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
                let f = field(self.fields, ws, i, b.goal, b.pos);
                if let Some(route) = f.and_then(|f| f.route_within(ws, next, ROUTE_POINTS)) {
                    b.set_route(route);
                    b.arrived = false;
                }
            }
        }
    }
}

/// The robot's distance-to-goal field, made on first use with its search aimed at `from`.
pub(crate) fn field<'f>(
    fields: &'f mut [Option<Option<GoalField>>],
    ws: &Workspace,
    i: usize,
    goal: Point,
    from: Point,
) -> Option<&'f GoalField> {
    fields[i]
        .get_or_insert_with(|| GoalField::toward(ws, goal, from))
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
    if !stay_ok && view.danger(here) > 0.0 {
        // A block will come where the robot stands: escape through its foreseen positions.
        let target = b.evade.as_ref().map_or(b.goal, |e| e.refuge);
        if let Some(q) = crate::escape::escape(i, here, target, sc.sim.moves, view, scratch) {
            if q == here {
                return (here, Mode::Wait, false);
            }
            return (q, Mode::Seek, b.evade.is_none());
        }
    }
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
    let may_cross = may_cross_lanes(b, view, i, unit, scratch);
    let intent_ok = intent != here
        && view.safe(i, here, intent, scratch)
        && (view.danger(intent) == 0.0
            || may_cross && crate::escape::can_clear(i, intent, sc.sim.moves, view));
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

/// Whether robot `i` may step into a block's lane while the block is still some steps off: only
/// when it has waited at the lane for a while ([`crate::deadlock::STALL_STEPS`]; a lane swept
/// every few steps would otherwise stop it for good) and no robot stands within two separations
/// (a crowd may close the way out it counted on).
fn may_cross_lanes(
    b: &Bot,
    view: &StepView<'_>,
    i: usize,
    unit: f64,
    scratch: &mut Vec<usize>,
) -> bool {
    if b.stall < crate::deadlock::STALL_STEPS {
        return false;
    }
    view.hash.near(b.pos, 2.0 * unit, scratch);
    scratch
        .iter()
        .all(|&j| j == i || view.pos[j].distance(b.pos) > 2.0 * unit)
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
        field(fields, ws, i, b.goal, b.pos)
    } else {
        None
    };
    let fitness = |p: Point| f.map_or_else(|| p.distance(target), |f| f.value_at(ws, p));
    let may_cross = may_cross_lanes(
        b,
        view,
        i,
        sc.sim.robot_separation.max(ws.resolution),
        scratch,
    );
    let mut cands: Vec<(Point, f64)> = Vec::new();
    for c in copies {
        if view.safe(i, here, c, scratch) {
            // A place a block will reach costs heavily, unless the robot may cross and can still
            // get clear.
            let danger = view.danger(c);
            let cross =
                danger > 0.0 && may_cross && crate::escape::can_clear(i, c, sc.sim.moves, view);
            let threat = if cross { 0.0 } else { danger };
            let fit = fitness(c) + 1e3 * threat;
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
            for d in crate::workspace::unit_moves(sc.sim.moves) {
                let c = here + d * ws.resolution;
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
            f.and_then(|f| f.route_within(ws, p, TIE_BREAK_POINTS).map(|(r, _)| r))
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
