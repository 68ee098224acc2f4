//! The online phase's state and its stages, in the order a step runs them (see [`super::online`]).

use std::collections::VecDeque;

use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::geometry::{Point, SAME_POINT};
use crate::lacam::BlockTable;
use crate::offline::OfflinePath;
use crate::online::bot::Bot;
use crate::online::csa;
use crate::online::deadlock::{self, STALL_STEPS};
use crate::online::detect::SpatialHash;
use crate::online::end::{self, Watch};
use crate::online::fleet::{FleetPlan, Planner, TABLE_STEPS};
use crate::online::navigate::GoalFields;
use crate::online::obstacles::Blocks;
use crate::online::step::{SeekClock, Step};
use crate::online::view::{BlockIndex, StepView};
use crate::online::LOOKAHEAD;
use crate::run::{End, Mode, RobotTrack, Run};
use crate::scenario::{Method, Scenario, SeekCount};
use crate::workspace::Workspace;

/// Everything the online phase carries from one step to the next.
pub(super) struct Online<'a> {
    sc: &'a Scenario,
    ws: &'a Workspace,
    rng: ChaCha8Rng,
    sep: f64,
    clear: f64,
    /// The longest move in one step.
    hop: f64,
    /// The distance the cat swarm's copies keep from objects (eq. 9's "1", scaled).
    unit: f64,
    /// Whether the robots use catswarm's additions to the paper (foresight, deadlock handling).
    extended: bool,
    bots: Vec<Bot>,
    fields: GoalFields,
    /// The blocks run ahead of the robots by the foresight, on their own random stream.
    blocks: Blocks,
    block_rng: ChaCha8Rng,
    /// The blocks' centres now (`future[0]`) and at each foreseen step.
    future: VecDeque<Vec<Point>>,
    half: Vec<Point>,
    tracks: Vec<RobotTrack>,
    block_tracks: Vec<Vec<Point>>,
    hash: SpatialHash,
    near_blocks: BlockIndex,
    /// The finer moves near blocks in an open world (see [`crate::online::view::dodges`]).
    dodges: Vec<Point>,
    run: Run,
    planner: Planner<'a>,
    fleet: Option<FleetPlan>,
    /// This step's frame, made by [`Online::index`]: positions and the blocks' foreseen centres
    /// (as far as the reactive layer foresees them).
    pos: Vec<Point>,
    future_now: Vec<Vec<Point>>,
    /// Steps the reactive layer foresees the blocks.
    lookahead: usize,
    /// Whether the fleet plans among the blocks (a grid map with blocks, `method = "catswarm"`),
    /// and then the blocks' table, moved on every step.
    among: bool,
    table: Option<BlockTable>,
    /// Whether anything still changes (see [`end`]).
    watch: Watch,
    /// The refuge searches' marks, kept between steps for their memory.
    marks: deadlock::Marks,
}

impl<'a> Online<'a> {
    /// The state before step 1: robots on their starts with their offline paths, the blocks and
    /// their foreseen motion, empty tracks.
    pub(super) fn start(sc: &'a Scenario, ws: &'a Workspace, paths: &[OfflinePath]) -> Online<'a> {
        let mut rng = ChaCha8Rng::seed_from_u64(sc.seed);
        let n = sc.robots.len();
        let sep = sc.sim.robot_separation;
        let hop = ws.max_step();
        let mut ranks: Vec<u32> = (0..n as u32).collect();
        ranks.shuffle(&mut rng);
        let bots: Vec<Bot> = sc
            .robots
            .iter()
            .zip(paths)
            .zip(&ranks)
            .map(|((r, p), &rank)| Bot::at_start(r.start, r.goal, rank, p.points.clone()))
            .collect();
        let mut blocks = Blocks::new(&sc.moving);
        let mut block_rng = Blocks::stream(sc.seed);
        let mut future = VecDeque::new();
        future.push_back(blocks.centers.clone());
        // The paper's robots know the blocks' next positions only (Algorithm 2).
        let extended = sc.sim.method != Method::Paper;
        let lookahead = if extended { LOOKAHEAD } else { 0 };
        let planner = Planner::new(sc);
        // Among blocks the grid planner foresees them further (its table); the reactive layer
        // still sees `lookahead` steps of it.
        let among = planner.among_blocks(sc);
        let ahead = if among {
            TABLE_STEPS.max(lookahead)
        } else {
            lookahead
        };
        for _ in 0..=ahead {
            blocks.advance(&sc.world, &mut block_rng);
            future.push_back(blocks.centers.clone());
        }
        let half = blocks.half.clone();
        let tracks = bots
            .iter()
            .map(|b| RobotTrack {
                positions: vec![b.pos],
                modes: vec![Mode::Start],
                ..RobotTrack::default()
            })
            .collect();
        let block_tracks: Vec<Vec<Point>> = future[0].iter().map(|&c| vec![c]).collect();
        let starts: Vec<Point> = bots.iter().map(|b| b.pos).collect();
        let goals: Vec<Point> = bots.iter().map(|b| b.goal).collect();
        let watch = Watch::new(&starts, &goals, &future[0]);
        let (lo, hi) = (
            Point::splat(-1.0),
            Point::new(sc.world.width, sc.world.height) + Point::splat(1.0),
        );
        Online {
            sc,
            ws,
            rng,
            sep,
            clear: sc.sim.obstacle_clearance,
            hop,
            unit: if sep > 0.0 { sep } else { ws.resolution },
            extended,
            bots,
            fields: GoalFields::new(n),
            blocks,
            block_rng,
            future,
            half,
            tracks,
            block_tracks,
            hash: SpatialHash::new((sep + 2.0 * hop).max(ws.resolution), lo, hi),
            near_blocks: BlockIndex::new(lo, hi),
            dodges: crate::online::view::dodges(ws),
            run: Run::default(),
            planner,
            fleet: None,
            pos: Vec::new(),
            future_now: Vec::new(),
            lookahead,
            among,
            table: None,
            watch,
            marks: deadlock::Marks::default(),
        }
    }

    /// Whether every robot is home with nothing left to do (on its goal, no evasion, no
    /// scripted moves).
    pub(super) fn all_home(&self) -> bool {
        self.bots.iter().all(|b| {
            b.arrived
                && b.pos.distance(b.goal) <= SAME_POINT
                && b.evade.is_none()
                && b.script.is_empty()
        })
    }

    /// Whether nothing can change any more after step `t` (see [`end`]).
    pub(super) fn settled(&mut self, t: usize) -> bool {
        let pos: Vec<Point> = self.bots.iter().map(|b| b.pos).collect();
        let goals: Vec<Point> = self.bots.iter().map(|b| b.goal).collect();
        let settled = self.watch.observe(t, &pos, &goals, &self.future[0]);
        // A joint plan followed without blocks ends by itself (every robot home, or a partial
        // plan's end, where the next search starts), but a robot may wait or shuttle over nodes
        // it has stood on for more than `SETTLE_STEPS` of it while the others are home: the run
        // must not end there (issue 10: warehouse-10-20-10-2-1 × 250 at separation 1.0 ended so
        // at step 539 of a longer plan, one robot short).
        if self.fleet.is_some() && !self.among && self.future[0].is_empty() {
            self.watch.hold(t);
            return false;
        }
        settled
    }

    /// Robots whose plan is a replanned route's first points get its next points (Step 6.6).
    pub(super) fn extend_routes(&mut self) {
        for (i, b) in self.bots.iter_mut().enumerate() {
            if b.tail > 0.0 {
                let (goal, pos) = (b.goal, b.pos);
                if let Some(f) = self.fields.field(self.ws, i, goal, pos) {
                    b.extend_route(self.ws, f);
                }
            }
        }
    }

    /// This step's frame: the blocks' foreseen centres and the parts of the workspace they may
    /// sweep, the robots' positions and their spatial hash.
    pub(super) fn index(&mut self) {
        self.future_now = self
            .future
            .iter()
            .take(self.lookahead + 2)
            .cloned()
            .collect();
        let sweep: Vec<(Point, Point)> = (0..self.half.len())
            .map(|k| {
                let it = self.future_now.iter().map(|f| f[k]);
                (
                    it.clone().fold(Point::INFINITY, Point::min),
                    it.fold(Point::NEG_INFINITY, Point::max),
                )
            })
            .collect();
        self.near_blocks
            .rebuild(&sweep, &self.half, self.clear + 1e-6 + 2.0 * self.hop);
        self.pos = self.bots.iter().map(|b| b.pos).collect();
        self.hash.rebuild(&self.pos);
    }

    /// Among blocks, the fleet's step from the joint plan made with them (see
    /// [`Planner::step_among`]): every robot's mode, or `None` when the fleet does not plan
    /// among blocks (and the stages below run).
    pub(super) fn step_among(
        &mut self,
        t: usize,
        deadline: Option<std::time::Instant>,
    ) -> Option<Vec<Mode>> {
        if !self.among {
            return None;
        }
        // The table moves on with the blocks: the step now past is dropped, the one newly
        // foreseen added.
        let table = match self.table.as_mut() {
            Some(tb) => {
                tb.shift(self.ws, &self.future[tb.horizon()]);
                tb
            }
            None => {
                let future: Vec<Vec<Point>> = self.future.iter().cloned().collect();
                let mut tb = BlockTable::new(self.ws, &future, &self.half, self.clear);
                tb.set_crossing(!crate::lacam::straight_only(self.ws, self.sep));
                self.table.insert(tb)
            }
        };
        let (next, cornered) = self
            .planner
            .step_among(t, self.sc, self.ws, &self.bots, table, deadline)?;
        self.run.cornered.extend(cornered);
        self.run.planned_by.joint += 1;
        Some(follow_plan(&mut self.bots, &next))
    }

    /// Plans the fleet on a grid map when no plan is being followed (see [`super::fleet`]).
    pub(super) fn plan_fleet(&mut self, t: usize, deadline: Option<std::time::Instant>) {
        if self.fleet.is_none() {
            self.fleet = self
                .planner
                .search(t, self.sc, self.ws, &self.bots, deadline);
        }
    }

    /// Drops the followed plan when a block comes near it: the robots then go on alone, each
    /// from its goal field.
    pub(super) fn check_fleet(&mut self) {
        let Some(plan) = self.fleet.as_ref() else {
            return;
        };
        // A followed plan is checked against the blocks only, before anyone commits.
        let uncommitted = vec![None; self.bots.len()];
        let view = StepView {
            ws: self.ws,
            sep: self.sep,
            clear: self.clear,
            pos: &self.pos,
            committed: &uncommitted,
            moved: &vec![0.0; self.bots.len()],
            hash: &self.hash,
            future: &self.future_now,
            half: &self.half,
            near_blocks: &self.near_blocks,
            reach: self.hop,
            dodges: &self.dodges,
        };
        if !plan.clear(&view) {
            self.fleet = None;
            for (i, b) in self.bots.iter_mut().enumerate() {
                b.arrived = b.pos == b.goal;
                b.replan(i, self.ws, &mut self.fields);
            }
        }
    }

    /// One step of the followed plan, in lockstep: every robot's mode, or `None` when no plan is
    /// followed.
    pub(super) fn follow_fleet(&mut self) -> Option<Vec<Mode>> {
        let plan = self.fleet.as_mut()?;
        let by = &mut self.run.planned_by;
        *if plan.partial {
            &mut by.partial
        } else {
            &mut by.joint
        } += 1;
        let modes = follow_plan(&mut self.bots, plan.advance());
        if plan.done() {
            self.fleet = None;
        }
        Some(modes)
    }

    /// One step of the reactive layer: the cat swarm's flags (eq. 10–11), deadlock handling
    /// beyond the paper, then every robot settles its move in turn (Algorithm 4).
    pub(super) fn settle_all(&mut self, t: usize) -> Vec<Mode> {
        let n = self.bots.len();
        self.run.planned_by.reactive += 1;
        // Eq. 10–11's `n`: the paper counts every robot; catswarm counts those not yet home, so
        // that the last robots moving still get a seek-mode share (docs/method.md).
        let all = self.sc.csa.count == SeekCount::All;
        let remaining: Vec<Option<f64>> = self
            .bots
            .iter()
            .map(|b| (all || !b.arrived).then(|| b.remaining()))
            .collect();
        let flags = csa::assign_flags(&remaining, self.sc.csa.mixture_ratio, &mut self.rng);
        if self.extended {
            self.run.deadlocks_resolved += deadlock::resolve(
                &mut self.bots,
                self.ws,
                &self.hash,
                self.sep,
                t,
                (&mut self.fields, &mut self.marks),
            );
        }
        let mut step = Step {
            ws: self.ws,
            sc: self.sc,
            unit: self.unit,
            hop: self.hop,
            pos: &self.pos,
            hash: &self.hash,
            future: &self.future_now,
            half: &self.half,
            near_blocks: &self.near_blocks,
            dodges: &self.dodges,
            flags: &flags,
            bots: &mut self.bots,
            committed: vec![None; n],
            moved: vec![0.0; n],
            busy: vec![false; n],
            modes: vec![Mode::Wait; n],
            fields: &mut self.fields,
            rng: &mut self.rng,
            scratch: Default::default(),
            pool: Vec::new(),
            clock: SeekClock::default(),
            run: &mut self.run,
        };
        for i in step.order() {
            step.settle(i, None, 0, 0);
        }
        std::mem::take(&mut step.modes)
    }

    /// Books the step: progress and stalls, arrival, and every robot's position and mode.
    pub(super) fn record(&mut self, modes: &[Mode]) {
        for (i, b) in self.bots.iter_mut().enumerate() {
            let rem = b.remaining();
            let holding = b
                .evade
                .as_ref()
                .is_some_and(|e| b.pos.distance(e.refuge) <= SAME_POINT);
            if !b.script.is_empty() {
                // A scripted pair keeps its own count of steps waited (see `settle_pair`).
            } else if rem < b.best - 1e-9 || holding {
                b.best = rem.min(b.best);
                b.stall = 0;
            } else if !b.arrived {
                b.stall += 1;
            }
            let home = b.pos.distance(b.goal) <= SAME_POINT;
            if b.evade.is_none() && home {
                b.arrived = true;
                b.stall = 0;
            } else if b.arrived && !home && b.evade.is_none() && b.script.is_empty() {
                // Moved off its goal (a dodge or a push) with nothing to bring it back: it is
                // not arrived any more, and heads home again.
                b.arrived = false;
                b.replan(i, self.ws, &mut self.fields);
            }
            // In continuous worlds only: on a grid map the fleet's joint plan undoes such knots,
            // and there the reactive layer's back-offs among blocks did more harm than good
            // (bench/quick.toml: 5 fewer instances solved, 10% more robot–block violations).
            let block_near = !self.near_blocks.at(b.goal).is_empty();
            if self.extended && self.sc.world.map.is_none() && b.book_arrival(block_near) {
                b.stall = b.stall.max(STALL_STEPS);
            }
            b.age = if b.pos.distance(b.goal) <= SAME_POINT {
                0
            } else {
                b.age + 1
            };
            // `arrived` means on the goal: a robot elsewhere that stood still waited.
            let mode = match modes[i] {
                Mode::Wait | Mode::Arrived if b.arrived && home => Mode::Arrived,
                Mode::Arrived => Mode::Wait,
                m => m,
            };
            let tr = &mut self.tracks[i];
            match mode {
                Mode::Seek => tr.seek_steps += 1,
                Mode::Track => tr.track_steps += 1,
                Mode::Wait => tr.wait_steps += 1,
                _ => {}
            }
            tr.positions.push(b.pos);
            tr.modes.push(mode);
        }
    }

    /// The blocks move on by their own rule, and the foresight by one more step.
    pub(super) fn advance_blocks(&mut self, t: usize) {
        self.future.pop_front();
        self.blocks.advance(&self.sc.world, &mut self.block_rng);
        self.future.push_back(self.blocks.centers.clone());
        for (k, c) in self.future[0].iter().enumerate() {
            self.block_tracks[k].push(*c);
        }
        self.run.steps = t;
    }

    /// The run: every robot's and block's track, why it ended, and why each robot not on its
    /// goal is not.
    pub(super) fn finish(mut self, end: End) -> Run {
        let pos: Vec<Point> = self.bots.iter().map(|b| b.pos).collect();
        self.run.why = end::reasons(
            self.sc,
            self.ws,
            &pos,
            &self.watch.new_at,
            end,
            self.run.steps,
        );
        // The hits no plan could have avoided, now that the blocks' whole motion is known.
        let starts: Vec<Point> = self.sc.robots.iter().map(|r| r.start).collect();
        let blocks = (&self.block_tracks[..], &self.half[..], self.clear);
        let proofs = super::forced::unavoidable(self.ws, &starts, blocks, &self.run.cornered);
        for (c, p) in self.run.cornered.iter_mut().zip(proofs) {
            c.unavoidable = p;
        }
        self.run.end = end;
        self.run.joint_plan = self.planner.refined;
        self.run.robots = self.tracks;
        self.run.blocks = self.block_tracks;
        self.run
    }
}

/// Moves every robot to its next position on a joint plan: `path` when it moves, `wait` when not.
fn follow_plan(bots: &mut [Bot], next: &[Point]) -> Vec<Mode> {
    bots.iter_mut()
        .zip(next)
        .map(|(b, &q)| {
            let moved = q != b.pos;
            b.pos = q;
            // On the plan a robot may cross its goal and leave it again.
            b.arrived = false;
            if moved {
                Mode::Path
            } else {
                Mode::Wait
            }
        })
        .collect()
}
