//! One robot's decision: collision detection (Algorithms 2–3), then track or seek mode
//! (Algorithm 4).

use rand_chacha::ChaCha8Rng;

use crate::geometry::{Point, SAME_POINT};
use crate::online::bot::Bot;
use crate::online::csa;
use crate::online::detect::within_medium;
use crate::online::navigate::{GoalField, GoalFields};
use crate::online::view::{Scratch, StepView};
use crate::run::Mode;
use crate::scenario::{Fitness, Scenario};
use crate::workspace::Workspace;

/// Eq. 13 sums the distances between every pair of a copy's path points, O(N²): we score the
/// first points of each path only, where tied copies differ (their ways soon merge).
const TIE_BREAK_POINTS: usize = 48;

/// One robot's decision: its next position, how it got there, and whether to replan from there
/// (Step 6.6, after a seek move).
#[allow(clippy::too_many_arguments)]
pub(super) fn decide(
    i: usize,
    bots: &[Bot],
    view: &StepView<'_>,
    flags: &[bool],
    sc: &Scenario,
    unit: f64,
    rng: &mut ChaCha8Rng,
    fields: &mut GoalFields,
    scratch: &mut Scratch,
) -> (Point, Mode, bool) {
    let b = &bots[i];
    let here = b.pos;
    // In an open world a robot with room around it may stay where a block will come while it
    // can still get out of the way in time (see `may_cross_lanes`): it leaves at the last safe
    // step, not when the block first comes into its foresight.
    let stay_ok = view.safe(i, here, here)
        && (view.danger(here) == 0.0
            || !view.dodges.is_empty()
                && may_cross_lanes(b, view, i, unit, &mut scratch.ids)
                && crate::online::escape::can_clear(i, here, sc.sim.moves, view));
    if !stay_ok && view.danger(here) > 0.0 {
        // A block will come where the robot stands: escape through its foreseen positions.
        let target = b.evade.as_ref().map_or(b.goal, |e| e.refuge);
        if let Some(q) = crate::online::escape::escape(i, here, target, sc.sim.moves, view) {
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
    let block_near = view.block_near(here, unit) || view.block_near(intent, unit);
    // Algorithm 4. Evading robots keep to their way out (track mode) unless a block forces a dodge.
    let seek_mode = if b.evade.is_some() {
        false
    } else {
        flags[i] || block_near
    };
    // A robot in seek mode follows its plan only when Algorithm 2 flags nothing and the move is
    // safe, and seeks otherwise: the flag asked first (it stops at the first robot near, most
    // often in its own cell) spares a flagged robot the move's safety test, a whole neighbour
    // scan, for the same decision. Others need the safety test whatever the flag says.
    let flagged = seek_mode.then(|| block_near || collision(i, here, intent, bots, view, unit));
    if flagged == Some(true) {
        return seek(i, b, view, sc, rng, fields, scratch, true);
    }
    let intent_ok = intent != here
        && view.safe(i, here, intent)
        && (view.danger(intent) == 0.0
            || may_cross_lanes(b, view, i, unit, &mut scratch.ids)
                && crate::online::escape::can_clear(i, intent, sc.sim.moves, view));
    // Algorithm 2, asked only when its answer matters (and asked once).
    let clear = match flagged {
        Some(f) => !f,
        None => !block_near && intent_ok && !collision(i, here, intent, bots, view, unit),
    };
    if clear && intent_ok {
        return (intent, Mode::Path, false);
    }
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

/// Algorithm 2 step 6 (with OR, see [`crate::online::detect`]): whether some robot is in the
/// short or medium class of robot `i`'s current or next position, by eq. 9 over the objects'
/// current and next positions (for a robot that has decided, its committed move; else the next
/// point of its plan). The verdict of `detect(..).collision()`, stopping at the first such robot.
/// The hash's cells are asked whole: a next point may lie beyond one move after a dodge.
fn collision(
    i: usize,
    here: Point,
    intent: Point,
    bots: &[Bot],
    view: &StepView<'_>,
    unit: f64,
) -> bool {
    view.hash
        .any_near_own_first(here, 4.0 * unit + 2.0 * view.reach, |j| {
            if j == i {
                return false;
            }
            let (oc, on) = (
                view.pos[j],
                view.committed[j].unwrap_or_else(|| bots[j].next_point()),
            );
            // The least of the four distances is in the class when one of them is: each
            // asked in turn, on its square (`within_medium`: the same answer).
            [
                here.distance_squared(oc),
                here.distance_squared(on),
                intent.distance_squared(oc),
                intent.distance_squared(on),
            ]
            .into_iter()
            .any(|d2| within_medium(d2, unit))
        })
}

/// Whether robot `i` may step into a block's lane, or stay in it, while the block is still some
/// steps off (and the escape search finds it a way out in time): only when no robot stands within
/// two separations (a crowd may close the way out it counted on), and only when it has waited at
/// the lane for a while ([`crate::online::deadlock::STALL_STEPS`]; a lane swept every few steps
/// would otherwise stop it for good). In an open world a robot on its goal or one move from it
/// needs no wait (beyond the paper): there blocks roam everywhere, and a robot that left its goal
/// whenever a block came into its foresight, and came back only when none was foreseen there, was
/// away so often that the 100 robots among 10 blocks of `bench/square.toml` were never all home
/// at once (7 away at a typical step, 0 of 10 seeds solved; with this rule, the finer moves and
/// the plan's next point as a seek copy, 10 of 10). Robots on their way keep the wait, as on the
/// grid.
fn may_cross_lanes(
    b: &Bot,
    view: &StepView<'_>,
    i: usize,
    unit: f64,
    scratch: &mut Vec<usize>,
) -> bool {
    let homing =
        !view.dodges.is_empty() && (b.arrived || b.next_point().distance(b.goal) <= SAME_POINT);
    if b.stall < crate::online::deadlock::STALL_STEPS && !homing {
        return false;
    }
    view.hash.within_unordered(b.pos, 2.0 * unit, scratch);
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
    fields: &mut GoalFields,
    scratch: &mut Scratch,
    replan: bool,
) -> (Point, Mode, bool) {
    let ws = view.ws;
    let here = b.pos;
    let mut copies = csa::seek_copies(here, ws.resolution, &sc.csa, sc.sim.moves, rng);
    // Near a block in an open world the robot stands off the grid, where the copies a cell away
    // rarely land on its goal or its straight way: the plan's next point is a copy too (beyond
    // the paper), so a robot that stepped aside for a block comes straight back.
    if view.fine_at(here) && b.evade.is_none() {
        let next = b.next_point();
        if !copies.iter().any(|c| c.distance(next) <= 1e-12) {
            copies.push(next);
        }
    }
    let target = b.evade.as_ref().map_or(b.goal, |e| e.refuge);
    let f = if b.evade.is_none() {
        fields.field(ws, i, b.goal, b.pos)
    } else {
        None
    };
    // Eq. 12: the paper scores a copy by the number of points of its path to the goal; catswarm
    // by the path's length (a diagonal move is √2 cells, not 1), which breaks fewer ties wrongly.
    let points = sc.csa.fitness == Fitness::Points;
    let fitness = |p: Point| match f {
        None => p.distance(target),
        Some(f) if points => f.route(ws, p).map_or(f64::INFINITY, |r| r.len() as f64),
        Some(f) => f.value_at(ws, p),
    };
    let may_cross = may_cross_lanes(
        b,
        view,
        i,
        sc.sim.robot_separation.max(ws.resolution),
        &mut scratch.ids,
    );
    // The scratch buffers are free again (`may_cross_lanes` is done with them).
    view.around_near(i, here, &mut scratch.near);
    let around = &scratch.near;
    let mut last = 0;
    // Every copy scored first (a place a block will reach costs heavily, unless the robot may
    // cross and can still get clear), then tested for safety best score first, and only while
    // a copy may still tie the best safe one: the same best copy and the same ties as testing
    // them all (the safety test was most of seek mode), listed back in the copies' order.
    // With the paper's fitness (a whole route a copy) the score costs more than the test: the
    // unsafe copies are left out first, as before.
    // Into buffers kept from one decision to the next (collected, `scored` grew a few times a
    // decision).
    let (scored, cands) = (&mut scratch.scored, &mut scratch.cands);
    scored.clear();
    scored.extend(
        copies
            .iter()
            .enumerate()
            .filter(|&(_, &c)| !points || view.safe_near(here, c, around, &mut last))
            .filter_map(|(k, &c)| {
                let danger = view.danger(c);
                let cross = danger > 0.0
                    && may_cross
                    && crate::online::escape::can_clear(i, c, sc.sim.moves, view);
                let threat = if cross { 0.0 } else { danger };
                let fit = fitness(c) + 1e3 * threat;
                fit.is_finite().then_some((fit, k, c))
            }),
    );
    // Unstable is stable here: no two entries share a copy's index.
    scored.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    cands.clear();
    for &(fit, k, c) in scored.iter() {
        if cands.first().is_some_and(|&(_, _, best)| fit > best + 1e-9) {
            break;
        }
        if points || view.safe_near(here, c, around, &mut last) {
            cands.push((k, c, fit));
        }
    }
    if cands.is_empty() {
        // Step 6.4: no copy left, the robot waits. If waiting is not safe either (a block comes),
        // any safe move beats standing in its way.
        let stay = view.safe(i, here, here);
        if !stay || view.danger(here) > 0.0 {
            let mut best: Option<(Point, f64)> = None;
            for d in view.moves_at(here, sc.sim.moves) {
                let c = here + d;
                if view.safe_near(here, c, around, &mut last) {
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
    // The first safe copy has the best score; those after it within 1e-9 tie it.
    cands.sort_unstable_by_key(|&(k, _, _)| k);
    let ties: Vec<Point> = cands.iter().map(|&(_, c, _)| c).collect();
    let choice = tie_break(&ties, f, view.ws, points);
    if choice.distance(here) <= 1e-12 {
        (here, Mode::Wait, false)
    } else {
        (choice, Mode::Seek, replan)
    }
}

/// Eq. 13 among seek copies of equal path length (`ties`, at least one): the smallest D / L of
/// the copy's path, the first of equal scores. With the paper's fitness the whole path is scored;
/// with ours its first points (eq. 13 is O(N²) in the points).
fn tie_break(ties: &[Point], f: Option<&GoalField>, ws: &Workspace, points: bool) -> Point {
    if ties.len() == 1 {
        return ties[0];
    }
    let whole = if points { usize::MAX } else { TIE_BREAK_POINTS };
    let score = |p: Point| {
        f.and_then(|f| f.route_within(ws, p, whole).map(|(r, _)| r))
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
}
