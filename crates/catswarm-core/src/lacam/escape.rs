//! Escapes from the blocks' traps, planned ahead for the robots that share them (session 7,
//! issue 9; beyond the paper).
//!
//! The table's doomed nodes are a lone robot's: a robot deep in a two-cell dead end that a block
//! sweeps is alive as long as it can still get out *alone*, so the search lets it wait on its goal
//! until the last step it could leave, and then three robots must file out through one mouth in
//! the time one needs: some are caught. Here a robot that could wait fewer than [`MARGIN`] steps
//! where it stands and still get away (its *slack*, [`BlockTable::slack`]) is *threatened*: it
//! gets a path in space and time against the table, every move safe, to the first node and step
//! from which it could wait [`MARGIN`] steps (out of the trap), planned robot after robot, least
//! slack first, each clear of the paths planned before it under the separation rule; kept only
//! where the trap is shared (the escape passes on or beside another robot, or crosses another
//! escape). PIBT then takes a robot on its escape early in its order and the escape's next node
//! first ([`super::pibt`]), so the robots in one trap leave together, early enough, pushing the
//! ones that are only travelling.

use std::collections::HashMap;

use super::graph::Graph;
use super::table::BlockTable;

/// Steps a robot must be able to wait where it stands and still get away, or it is threatened.
pub const MARGIN: usize = 4;
/// Steps an escape may take at most.
const ESCAPE_STEPS: usize = 24;
/// Escapes shorter than this are not planned: a step aside, which PIBT finds alone.
const ESCAPE_MIN: usize = 3;

const NONE: u32 = u32::MAX;

/// Whether robot `i`, on `here` at step `s - 1` of the search (its escape's `s - 1`-th node),
/// is on its escape with a step of it still to make.
#[inline]
pub(crate) fn on_escape(escape: &[Vec<u32>], i: usize, s: usize, here: u32) -> bool {
    escape
        .get(i)
        .is_some_and(|p| p.len() > s && p[s - 1] == here)
}

/// Each robot's escape from `cur` (node at each step from now, `[0]` = where it stands), or an
/// empty path when it is not threatened, already doomed, or needs no more than a step aside.
pub(crate) fn escapes(g: &Graph<'_>, table: &BlockTable, cur: &[u32]) -> Vec<Vec<u32>> {
    let mut out = vec![Vec::new(); cur.len()];
    let mut threatened: Vec<(usize, usize)> = (0..cur.len())
        .filter(|&i| table.alive(0, cur[i]))
        .map(|i| (table.slack(0, cur[i], MARGIN), i))
        .filter(|&(s, _)| s < MARGIN)
        .collect();
    if threatened.is_empty() {
        return out;
    }
    threatened.sort_unstable();
    let mut planned: Vec<usize> = Vec::new();
    for &(_, i) in &threatened {
        if let Some(p) = escape(g, table, cur[i], &planned, &out) {
            if p.len() > ESCAPE_MIN {
                out[i] = p;
                planned.push(i);
            }
        }
    }
    // A lone robot's escape is what the doomed nodes already guarantee: only escapes that pass
    // on or beside another robot, or cross another escape, are kept (a trap shared).
    let mut on = vec![NONE; g.ws.len()];
    for (i, &v) in cur.iter().enumerate() {
        for &w in g.neighbors(v).iter().chain([&v]) {
            on[w as usize] = if on[w as usize] == NONE {
                i as u32
            } else {
                NONE - 1
            };
        }
    }
    // Per node, the one escape on it after its first step, or `NONE - 1` for two or more (one
    // pass: testing each pair of escapes was quadratic in the robots threatened).
    let mut crossed = vec![NONE; g.ws.len()];
    for &j in &planned {
        for &v in &out[j][1..] {
            let c = &mut crossed[v as usize];
            *c = if *c == NONE || *c == j as u32 {
                j as u32
            } else {
                NONE - 1
            };
        }
    }
    let shared: Vec<bool> = (0..cur.len())
        .map(|i| {
            let p = &out[i];
            !p.is_empty()
                && p[1..].iter().any(|&v| {
                    (on[v as usize] != NONE && on[v as usize] != i as u32)
                        || crossed[v as usize] == NONE - 1
                })
        })
        .collect();
    for (p, keep) in out.iter_mut().zip(shared) {
        if !keep {
            p.clear();
        }
    }
    out
}

/// Node of `path` at step `s` (its last once it ends).
fn at(path: &[u32], s: usize) -> u32 {
    path[s.min(path.len() - 1)]
}

/// The earliest path from `start` (breadth first over space and time) whose every move is safe,
/// clear of the `planned` robots' paths in `paths`, to a node and step with slack [`MARGIN`].
fn escape(
    g: &Graph<'_>,
    table: &BlockTable,
    start: u32,
    planned: &[usize],
    paths: &[Vec<u32>],
) -> Option<Vec<u32>> {
    let h = ESCAPE_STEPS.min(table.horizon().saturating_sub(MARGIN));
    // (step, node) -> the node at the step before.
    let mut parent: HashMap<(usize, u32), u32> = HashMap::new();
    let mut layer = vec![start];
    parent.insert((0, start), NONE);
    for s in 0..h {
        let mut next = Vec::new();
        for &v in &layer {
            for &w in g.neighbors(v).iter().chain([&v]) {
                if parent.contains_key(&(s + 1, w)) || !table.safe(s + 1, v, w) {
                    continue;
                }
                let free = planned.iter().all(|&j| {
                    let p = &paths[j];
                    !g.conflict(v, w, at(p, s), at(p, s + 1))
                });
                if !free {
                    continue;
                }
                parent.insert((s + 1, w), v);
                if table.slack(s + 1, w, MARGIN) >= MARGIN {
                    let mut path = vec![w];
                    let (mut t, mut u) = (s + 1, w);
                    while t > 0 {
                        u = parent[&(t, u)];
                        t -= 1;
                        path.push(u);
                    }
                    path.reverse();
                    return Some(path);
                }
                next.push(w);
            }
        }
        if next.is_empty() {
            return None;
        }
        layer = next;
    }
    None
}
