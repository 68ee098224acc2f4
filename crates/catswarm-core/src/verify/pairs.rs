//! `robot-robot` over one step: a uniform spatial hash of each robot's swept box, so that a
//! thousand robots cost a few thousand candidate pairs, not half a million.
//!
//! Each robot's motion over the step is boxed and the box grown by half the separation; two
//! robots can only come closer than the separation if their grown boxes meet. A box is entered
//! into every hash cell it covers, and a pair sharing several cells is examined only in the cell
//! holding the lower corner of the two boxes' overlap, so each pair is examined once. A robot
//! whose move spans more than a few cells (a speed violation) is kept out of the hash and compared
//! with every robot instead, so the answer stays exact whatever the input.

use super::geom::closest_approach;
use crate::geometry::Point;

/// A robot whose grown box covers more cells than this is compared with everyone.
const MAX_CELLS: i64 = 16;

/// Buffers reused from one step to the next on a thread.
#[derive(Debug, Default)]
pub(super) struct Scratch {
    boxes: Vec<(Point, Point)>,
    entries: Vec<(u64, u32)>,
    big: Vec<u32>,
    is_big: Vec<bool>,
}

#[inline]
fn cell(v: f64, size: f64) -> i32 {
    // `floor` without the libm call. `as` saturates, so far-away points land in the outermost
    // cells: still monotone, so still exact.
    let q = v / size;
    let i = q as i32;
    if (i as f64) > q {
        i - 1
    } else {
        i
    }
}

#[inline]
fn key(ix: i32, iy: i32) -> u64 {
    ((ix as u32 as u64) << 32) | iy as u32 as u64
}

#[inline]
fn overlap((alo, ahi): (Point, Point), (blo, bhi): (Point, Point)) -> bool {
    alo.x <= bhi.x && blo.x <= ahi.x && alo.y <= bhi.y && blo.y <= ahi.y
}

/// Pairs `(i, j, distance)`, `i < j` robot indices, whose closest approach over step `t` (the
/// move from `t - 1` to `t`; the positions at step 0) is below `threshold`. `separation` sizes the
/// boxes and `cell_size` the hash.
pub(super) fn close_pairs(
    tracks: &[Vec<Point>],
    t: usize,
    separation: f64,
    threshold: f64,
    cell_size: f64,
    s: &mut Scratch,
    out: &mut Vec<(u32, u32, f64)>,
) {
    let half = Point::splat(0.5 * separation);
    let ends = |i: usize| {
        let p1 = tracks[i][t];
        (if t == 0 { p1 } else { tracks[i][t - 1] }, p1)
    };
    s.boxes.clear();
    s.entries.clear();
    s.big.clear();
    s.is_big.clear();
    for i in 0..tracks.len() {
        let (p0, p1) = ends(i);
        let b = (p0.min(p1) - half, p0.max(p1) + half);
        s.boxes.push(b);
        let (x0, x1) = (cell(b.0.x, cell_size), cell(b.1.x, cell_size));
        let (y0, y1) = (cell(b.0.y, cell_size), cell(b.1.y, cell_size));
        let cells = (x1 as i64 - x0 as i64 + 1).saturating_mul(y1 as i64 - y0 as i64 + 1);
        let big = !(1..=MAX_CELLS).contains(&cells);
        s.is_big.push(big);
        if big {
            s.big.push(i as u32);
            continue;
        }
        for ix in x0..=x1 {
            for iy in y0..=y1 {
                s.entries.push((key(ix, iy), i as u32));
            }
        }
    }
    // By cell only (a plain u64 compare); within a cell the order is whatever the sort leaves,
    // which is deterministic, and each pair is put in index order before it is tested.
    s.entries.sort_unstable_by_key(|e| e.0);
    let mut test = |i: u32, j: u32| {
        let ((a0, a1), (b0, b1)) = (ends(i as usize), ends(j as usize));
        let d = closest_approach(a0, a1, b0, b1);
        if d < threshold {
            out.push((i, j, d));
        }
    };
    let mut k = 0;
    while k < s.entries.len() {
        let here = s.entries[k].0;
        let end = k + s.entries[k..].iter().take_while(|e| e.0 == here).count();
        let group = &s.entries[k..end];
        for (x, &(_, i)) in group.iter().enumerate() {
            for &(_, j) in &group[x + 1..] {
                let (i, j) = (i.min(j), i.max(j));
                let bi = s.boxes[i as usize];
                let bj = s.boxes[j as usize];
                if !overlap(bi, bj) {
                    continue;
                }
                let corner = bi.0.max(bj.0);
                if key(cell(corner.x, cell_size), cell(corner.y, cell_size)) == here {
                    test(i, j);
                }
            }
        }
        k = end;
    }
    for &i in &s.big {
        let bi = s.boxes[i as usize];
        for j in 0..tracks.len() as u32 {
            let skip = j == i || (s.is_big[j as usize] && j < i);
            if !skip && overlap(bi, s.boxes[j as usize]) {
                test(i.min(j), i.max(j));
            }
        }
    }
}
