//! Getting out of a block's way, beyond the paper. The paper's robots see the blocks' current
//! and next positions only (Algorithm 2), which is too late in a corridor: a robot that waits for
//! a block to pass is run over. Blocks do not react to robots, so their future is known exactly
//! (see `sim::StepView`); a robot that a block will reach searches the moves it could make over
//! the foreseen steps (breadth-first over positions and time, waiting allowed) for the nearest
//! place out of every block's way, and takes the first move of that escape.

use std::collections::HashSet;

use crate::geometry::Point;
use crate::sim::StepView;
use crate::workspace::DIRS;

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
    scratch: &mut Vec<usize>,
) -> Option<Point> {
    let horizon = view.future.len() - 1;
    let res = view.ws.resolution;
    let steps: Vec<Point> = std::iter::once(Point::ZERO)
        .chain(
            DIRS.iter()
                .enumerate()
                .filter(|(d, _)| moves == 8 || d % 2 == 0)
                .map(|(_, &(dx, dy))| Point::new(dx as f64, dy as f64) * res),
        )
        .collect();
    let key = |p: Point| {
        let d = (p - here) / res;
        (d.x.round() as i32, d.y.round() as i32)
    };
    // Positions reachable at step s, each with the first move that leads there.
    let mut layer: Vec<(Point, Point)> = vec![(here, here)];
    for s in 1..=horizon {
        let mut seen = HashSet::new();
        let mut next = Vec::new();
        for &(p, first) in &layer {
            for &d in &steps {
                let q = p + d;
                if !seen.insert(key(q)) {
                    continue;
                }
                let ok = if s == 1 {
                    view.safe(i, here, q, scratch)
                } else {
                    (d == Point::ZERO || view.ws.segment_free(p, q))
                        && view.clear_of_blocks(p, q, s)
                };
                if ok {
                    next.push((q, if s == 1 { q } else { first }));
                }
            }
        }
        if next.is_empty() {
            break;
        }
        let out_of_the_way = next
            .iter()
            .filter(|(q, _)| (s + 1..=horizon).all(|k| view.clear_of_blocks(*q, *q, k)))
            .min_by(|a, b| a.0.distance(target).total_cmp(&b.0.distance(target)));
        if let Some(&(_, first)) = out_of_the_way {
            return Some(first);
        }
        layer = next;
    }
    if layer.len() == 1 && layer[0].0 == here && layer[0].1 == here {
        // Not even one step survives.
        return None;
    }
    layer.first().map(|&(_, first)| first)
}
