//! The online phase, step by step: the blocks advance, every robot decides (collision detection,
//! then the cat swarm algorithm), everything moves.
//!
//! Robots decide one after another, and each robot's move is checked against the moves already
//! committed this step and against the *current* positions of the robots still to decide. So a
//! robot that has not decided can always stay where it is, and every pair of robots is checked
//! exactly once: robot–robot safety holds by construction, whatever the cat swarm chooses.

mod bot;
mod decide;
mod plan;
mod step;
mod view;

pub(crate) use bot::Bot;
pub(crate) use view::{BlockIndex, StepView};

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
use crate::scenario::{Method, Scenario};
use crate::workspace::{Node, Workspace};
use decide::decide;
use step::Step;

/// Tolerance on the contract's distances. The verifier flags a distance below `limit - 1e-7`;
/// we allow down to `limit - 1e-9`, so robots on neighbouring cells of a unit grid (exactly one
/// separation apart) are allowed, and rounding can never make a violation.
pub(crate) const MARGIN: f64 = -1e-9;
/// Steps a robot foresees a block keeping its velocity.
pub(crate) const LOOKAHEAD: usize = 8;

/// Eq. 13 sums the distances between every pair of a copy's path points, O(N²): we score the
/// first points of each path only, where tied copies differ (their ways soon merge).
pub(crate) const TIE_BREAK_POINTS: usize = 48;

/// How many points of a replanned route a robot holds at a time (Step 6.6 replans often).
pub(crate) const ROUTE_POINTS: usize = 48;

/// How many robots deep one robot may push others out of its way in a step.
pub(crate) const PUSH_DEPTH: usize = 3;
/// Steps without progress after which a robot starts pushing.
pub(crate) const PUSH_STALL: u32 = 2;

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
    // The paper's robots know the blocks' next positions only (Algorithm 2).
    let extended = sc.sim.method != Method::Paper;
    let lookahead = if extended { LOOKAHEAD } else { 0 };
    let mut planner = plan::Planner::new(sc);
    // Among blocks the grid planner foresees them further (its table); the reactive layer still
    // sees `lookahead` steps of it.
    let among = planner.among_blocks(sc);
    let ahead = if among {
        plan::TABLE_STEPS.max(lookahead)
    } else {
        lookahead
    };
    for _ in 0..=ahead {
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
    let mut near_blocks = BlockIndex::new(
        Point::splat(-1.0),
        Point::new(sc.world.width, sc.world.height) + Point::splat(1.0),
    );
    let mut run = Run::default();
    let mut table: Option<crate::lacam::BlockTable> = None;
    let mut fleet: Option<plan::FleetPlan> = None;
    // A followed plan is checked against the blocks only, before anyone commits.
    let uncommitted: Vec<Option<Point>> = vec![None; n];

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
        let future_all: Vec<Vec<Point>> = future.iter().cloned().collect();
        let future_now = &future_all[..lookahead + 2];
        let sweep: Vec<(Point, Point)> = (0..half.len())
            .map(|k| {
                let it = future_now.iter().map(|f| f[k]);
                (
                    it.clone().fold(Point::INFINITY, Point::min),
                    it.fold(Point::NEG_INFINITY, Point::max),
                )
            })
            .collect();
        near_blocks.rebuild(&sweep, &half, clear + 1e-6 + 2.0 * hop);

        let pos: Vec<Point> = bots.iter().map(|b| b.pos).collect();
        hash.rebuild(&pos);
        let among_next = if among {
            // The table moves on with the blocks: the step that is now past is dropped, the one
            // newly foreseen added.
            let table = match table.as_mut() {
                Some(tb) => {
                    let last = &future_all[tb.horizon()];
                    tb.shift(ws, last);
                    tb
                }
                None => table.insert(crate::lacam::BlockTable::new(ws, &future_all, &half, clear)),
            };
            planner.step_among(t, sc, ws, &bots, table, deadline)
        } else {
            None
        };
        if among && deadline.is_some_and(|d| std::time::Instant::now() >= d) {
            timed_out = true;
            break;
        }
        if fleet.is_none() && among_next.is_none() {
            fleet = planner.search(t, sc, ws, &bots, deadline);
            if deadline.is_some_and(|d| std::time::Instant::now() >= d) {
                timed_out = true;
                break;
            }
        }
        let follow = among_next.is_none()
            && fleet.as_ref().is_some_and(|f| {
                f.clear(&StepView {
                    ws,
                    sep,
                    clear,
                    pos: &pos,
                    committed: &uncommitted,
                    hash: &hash,
                    future: future_now,
                    half: &half,
                    near_blocks: &near_blocks,
                    reach: hop,
                })
            });
        if among_next.is_none() && fleet.is_some() && !follow {
            // A block comes near the plan: the robots go on alone, each from its goal field.
            fleet = None;
            for (i, b) in bots.iter_mut().enumerate() {
                b.arrived = b.pos == b.goal;
                replan(b, i, ws, &mut fields);
            }
        }
        let modes = if let Some((next, cornered)) = among_next {
            run.cornered.extend(cornered);
            follow_plan(&mut bots, &next)
        } else if let Some(f) = fleet.as_mut() {
            let modes = follow_plan(&mut bots, f.advance());
            if f.done() {
                fleet = None;
            }
            modes
        } else {
            let remaining: Vec<Option<f64>> = bots
                .iter()
                .map(|b| (!b.arrived).then(|| b.remaining()))
                .collect();
            let flags = csa::assign_flags(&remaining, sc.csa.mixture_ratio, &mut rng);

            if extended {
                run.deadlocks_resolved +=
                    deadlock::resolve(&mut bots, ws, &hash, sep, t, &mut fields);
            }

            let mut step = Step {
                ws,
                sc,
                unit,
                hop,
                pos: &pos,
                hash: &hash,
                future: future_now,
                half: &half,
                near_blocks: &near_blocks,
                flags: &flags,
                bots: &mut bots,
                committed: vec![None; n],
                busy: vec![false; n],
                modes: vec![Mode::Wait; n],
                fields: &mut fields,
                rng: &mut rng,
                scratch: Vec::new(),
                objects: Vec::new(),
                run: &mut run,
            };
            for i in step.order() {
                step.settle(i, None, 0, 0);
            }
            std::mem::take(&mut step.modes)
        };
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

/// Replans robot `i` from where it stands along its goal field (Step 6.6): the route's first
/// points and the length of the rest. `false`, the plan unchanged, when the goal cannot be
/// reached from there.
pub(crate) fn replan(
    bot: &mut Bot,
    i: usize,
    ws: &Workspace,
    fields: &mut [Option<Option<GoalField>>],
) -> bool {
    let (goal, pos) = (bot.goal, bot.pos);
    match field(fields, ws, i, goal, pos).and_then(|f| f.route_within(ws, pos, ROUTE_POINTS)) {
        Some(route) => {
            bot.set_route(route);
            true
        }
        None => false,
    }
}
