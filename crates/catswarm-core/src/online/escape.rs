//! Getting out of a block's way, beyond the paper. The paper's robots see the blocks' current
//! and next positions only (Algorithm 2), which is too late in a corridor: a robot that waits for
//! a block to pass is run over. Blocks do not react to robots, so their future is known exactly
//! (see `online::view::StepView`); a robot that a block will reach searches the moves it could make over
//! the foreseen steps (breadth-first over positions and time, waiting allowed) for the nearest
//! place out of every block's way, and takes the first move of that escape.

use std::collections::HashSet;

use crate::geometry::{Point, MARGIN};
use crate::online::view::StepView;
use crate::workspace::unit_moves;

/// What the search over the foreseen steps found.
enum Found {
    /// A place where standing stays clear of every foreseen block, reached by this first move.
    Clear(Point),
    /// No such place; these first moves (in the order they were tried) keep clear longest.
    Survive(Vec<Point>),
    Nothing,
}

/// Breadth-first from `layer` (positions at step `s0`, each with its first move) over the
/// foreseen steps, each move checked against the blocks' foreseen motion.
/// With `robot = Some(i)`, places within the separation of where the other robots stand now are
/// out (a cautious guess that they stay).
fn search(
    view: &StepView<'_>,
    moves: u8,
    target: Point,
    mut layer: Vec<(Point, Point)>,
    s0: usize,
    robot: Option<usize>,
) -> Found {
    let mut near = Vec::new();
    let mut free_of_robots = |q: Point| {
        let Some(i) = robot else { return true };
        view.hash.within_unordered(q, view.sep, &mut near);
        near.iter()
            .all(|&j| j == i || view.pos[j].distance(q) >= view.sep + MARGIN)
    };
    let horizon = view.future.len() - 1;
    let res = view.ws.resolution;
    let steps: Vec<Point> = std::iter::once(Point::ZERO)
        .chain(unit_moves(moves).map(|d| d * res))
        .collect();
    let origin = layer.first().map_or(Point::ZERO, |l| l.0);
    let key = |p: Point| {
        let d = (p - origin) / res;
        (d.x.round() as i32, d.y.round() as i32)
    };
    for s in s0..=horizon {
        if s > s0 {
            let mut seen = HashSet::new();
            let mut next = Vec::new();
            for &(p, first) in &layer {
                for &d in &steps {
                    let q = p + d;
                    if seen.insert(key(q))
                        && (d == Point::ZERO || view.ws.segment_free(p, q))
                        && view.clear_of_blocks(p, q, s)
                        && free_of_robots(q)
                    {
                        next.push((q, first));
                    }
                }
            }
            if next.is_empty() {
                break;
            }
            layer = next;
        }
        let out_of_the_way = layer
            .iter()
            .filter(|(q, _)| (s + 1..=horizon).all(|k| view.clear_of_blocks(*q, *q, k)))
            .min_by(|a, b| a.0.distance(target).total_cmp(&b.0.distance(target)));
        if let Some(&(_, first)) = out_of_the_way {
            return Found::Clear(first);
        }
    }
    let mut alive: Vec<Point> = Vec::new();
    for &(_, first) in &layer {
        if !alive.contains(&first) {
            alive.push(first);
        }
    }
    if alive.is_empty() {
        Found::Nothing
    } else {
        Found::Survive(alive)
    }
}

/// The first move of an escape from the blocks for robot `i` standing at `here`: towards the
/// place, reachable soonest, where standing is clear of every foreseen block, nearest `target`
/// among those. With no such place, the move that stays clear longest. `None` when every move,
/// waiting included, meets a block or a robot at once.
pub(crate) fn escape(
    i: usize,
    here: Point,
    target: Point,
    moves: u8,
    view: &StepView<'_>,
) -> Option<Point> {
    // Near a block in an open world, finer first moves than the grid's (see `view::dodges`).
    let mut around = Vec::new();
    view.around_near(i, here, &mut around);
    let mut last = 0;
    let mut first: Vec<(Point, Point)> = std::iter::once(Point::ZERO)
        .chain(view.moves_at(here, moves))
        .map(|d| here + d)
        .filter(|&q| view.safe_near(here, q, &around, &mut last))
        .map(|q| (q, q))
        .collect();
    if first.is_empty() {
        return None;
    }
    // In an open world, first a way out around the other robots where they stand (a crowd does
    // not part by itself: a way out through robots that stay is no way out); then one through
    // them, as on the grid, but starting with one of the first moves that keep clear longest
    // around them: a first move that the blocks reach while the robots around stay (a step down
    // a block's lane, towards the block, into a crowd) leaves no safe move at the next step,
    // whatever the way through the robots promised (the ring of 250 among 10 blocks: r210 stepped
    // towards M0 in its lane and was hit while waiting; before, the first move of the way through
    // was taken whatever it was).
    if !view.dodges.is_empty() {
        match search(view, moves, target, first.clone(), 1, Some(i)) {
            Found::Clear(q) => return Some(q),
            Found::Survive(alive) => first.retain(|f| alive.contains(&f.0)),
            Found::Nothing => {}
        }
    }
    match search(view, moves, target, first, 1, None) {
        Found::Clear(q) => Some(q),
        Found::Survive(alive) => alive.first().copied(),
        Found::Nothing => None,
    }
}

/// Whether robot `i`, standing at `q` after this step, can still get out of every foreseen
/// block's way in time, around the other robots where they stand now: crossing a block's lane is
/// fine when the block is far enough off and the way out is open.
pub(crate) fn can_clear(i: usize, q: Point, moves: u8, view: &StepView<'_>) -> bool {
    view.danger(q) == 0.0
        || matches!(
            search(view, moves, q, vec![(q, q)], 1, Some(i)),
            Found::Clear(_)
        )
}
