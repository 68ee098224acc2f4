//! The modified cat swarm algorithm (Algorithm 4, eq. 10–17): the mixture ratio splits the robots
//! into seek and track mode; seek mode spreads copies of a robot around it and keeps the copy
//! whose path to the goal is shortest (eq. 12), breaking ties by eq. 13–15; track mode follows the
//! path or waits (eq. 16–17).

use rand::seq::SliceRandom;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::geometry::Point;
use crate::scenario::CsaParams;
use crate::workspace::{unit_moves, DIRS};

/// Eq. 10: robots in seek mode, `round(MR × n)` (half away from zero: 0.4 × 12 = 4.8 → 5).
///
/// # Example
/// ```
/// assert_eq!(catswarm_core::online::csa::seek_count(0.4, 12), 5);
/// assert_eq!(catswarm_core::online::csa::track_count(0.4, 12), 7);
/// ```
pub fn seek_count(mixture_ratio: f64, robots: usize) -> usize {
    ((mixture_ratio * robots as f64).round() as usize).min(robots)
}

/// Eq. 11: the rest are in track mode.
pub fn track_count(mixture_ratio: f64, robots: usize) -> usize {
    robots - seek_count(mixture_ratio, robots)
}

/// Algorithm 4 steps 1–2: flags by remaining path length, the longest in seek mode (`true`);
/// equal lengths are ordered by a draw from the seed (the paper: "randomly select").
/// `remaining[i] = None` leaves robot `i` out (it has arrived).
pub fn assign_flags(
    remaining: &[Option<f64>],
    mixture_ratio: f64,
    rng: &mut ChaCha8Rng,
) -> Vec<bool> {
    let mut active: Vec<(usize, f64, u64)> = remaining
        .iter()
        .enumerate()
        .filter_map(|(i, r)| r.map(|l| (i, l, rng.gen::<u64>())))
        .collect();
    let n_seek = seek_count(mixture_ratio, active.len());
    // Only which robots come first matters, not their order: a selection, not a sort (the
    // stable sort of a thousand was ~2% of the ring of 1,000's step). Ties are broken by index,
    // as the stable sort of the robots in index order broke them (`assign_flags_plain`).
    if n_seek > 0 && n_seek < active.len() {
        active.select_nth_unstable_by(n_seek - 1, |a, b| {
            b.1.total_cmp(&a.1).then(a.2.cmp(&b.2)).then(a.0.cmp(&b.0))
        });
    }
    let mut flags = vec![false; remaining.len()];
    for &(i, _, _) in active.iter().take(n_seek) {
        flags[i] = true;
    }
    flags
}

/// [`assign_flags`] by a stable sort of every robot (the oracle of its test).
#[cfg(test)]
fn assign_flags_plain(
    remaining: &[Option<f64>],
    mixture_ratio: f64,
    rng: &mut ChaCha8Rng,
) -> Vec<bool> {
    let mut active: Vec<(usize, f64, u64)> = remaining
        .iter()
        .enumerate()
        .filter_map(|(i, r)| r.map(|l| (i, l, rng.gen::<u64>())))
        .collect();
    active.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.2.cmp(&b.2)));
    let n_seek = seek_count(mixture_ratio, active.len());
    let mut flags = vec![false; remaining.len()];
    for &(i, _, _) in active.iter().take(n_seek) {
        flags[i] = true;
    }
    flags
}

/// The unit moves a copy may take: with CDC = 2 both coordinates change (8 directions), with
/// CDC = 1 only one (4 directions); `moves = 4` also restricts to the axes.
pub fn copy_directions(params: &CsaParams, moves: u8) -> Vec<Point> {
    unit_moves(if params.cdc == 2 { moves } else { 4 }).collect()
}

/// Algorithm 4 steps 6.1–6.2: the candidates of seek mode. SMP copies, each SRD cells away in a
/// direction drawn without replacement from the seed; with SPC one copy fewer and the present
/// position as a candidate (it comes first in the list).
pub fn seek_copies(
    pos: Point,
    resolution: f64,
    params: &CsaParams,
    moves: u8,
    rng: &mut ChaCha8Rng,
) -> Vec<Point> {
    // `seek_copies_plain` without its two vectors and its sort (~2% of the ring of 1,000's
    // step): the directions on the stack, shuffled as the plain list was (the same draws, the
    // same permutation: a shuffle does not look at what it moves), and the ones kept listed in
    // the sort's order, `y` then `x`, which for unit moves is the order of `(y + 1) * 3 + x + 1`.
    let m = if params.cdc == 2 { moves } else { 4 };
    let mut dirs = [(0i64, 0i64); 8];
    let mut n = 0;
    for (d, &v) in DIRS.iter().enumerate() {
        if m == 8 || d % 2 == 0 {
            dirs[n] = v;
            n += 1;
        }
    }
    let want = if params.spc {
        params.smp.saturating_sub(1)
    } else {
        params.smp
    } as usize;
    let mut out = Vec::with_capacity(want.min(n) + 1);
    if params.spc {
        out.push(pos);
    }
    let at =
        |(dx, dy): (i64, i64)| pos + Point::new(dx as f64, dy as f64) * (params.srd * resolution);
    if want < n {
        dirs[..n].shuffle(rng);
        let kept = dirs[..want]
            .iter()
            .fold(0u16, |m, &(dx, dy)| m | 1 << ((dy + 1) * 3 + dx + 1));
        out.extend(
            (0..9)
                .filter(|k| kept & 1 << k != 0)
                .map(|k| at((k % 3 - 1, k / 3 - 1))),
        );
    } else {
        out.extend(dirs[..n].iter().map(|&d| at(d)));
    }
    out
}

/// [`seek_copies`] as first written: a list of directions, shuffled, cut and sorted (the oracle
/// of its test).
#[cfg(test)]
fn seek_copies_plain(
    pos: Point,
    resolution: f64,
    params: &CsaParams,
    moves: u8,
    rng: &mut ChaCha8Rng,
) -> Vec<Point> {
    let mut dirs = copy_directions(params, moves);
    let want = if params.spc {
        params.smp.saturating_sub(1)
    } else {
        params.smp
    } as usize;
    let mut out = Vec::with_capacity(want + 1);
    if params.spc {
        out.push(pos);
    }
    if want < dirs.len() {
        dirs.shuffle(rng);
        dirs.truncate(want);
        // Keep the list in a fixed direction order so later ties do not depend on the shuffle.
        dirs.sort_by(|a, b| a.y.total_cmp(&b.y).then(a.x.total_cmp(&b.x)));
    }
    out.extend(
        dirs.into_iter()
            .map(|d| pos + d * (params.srd * resolution)),
    );
    out
}

/// Eq. 13–15, the tie-break: `D / L`, where `D` sums the Euclidean distances between every pair
/// of points `i > j` of the copy's path and `L` is its number of points. Smaller is better, as
/// eq. 13's `min` says: it favours the path whose points stay close together. The paper says
/// this makes the robot "move forward but not backward"; as written it prefers, among paths of
/// the same number of points, one that folds over one that runs straight (the test below works
/// an example by hand). We keep the formula as written.
pub fn tie_break_score(path: &[Point]) -> f64 {
    if path.is_empty() {
        return f64::INFINITY;
    }
    let mut d = 0.0;
    for i in 0..path.len() {
        for j in 0..i {
            d += path[i].distance(path[j]);
        }
    }
    d / path.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn eq10_11_split_twelve_robots_five_and_seven() {
        assert_eq!((seek_count(0.4, 12), track_count(0.4, 12)), (5, 7));
        assert_eq!((seek_count(0.4, 2), track_count(0.4, 2)), (1, 1));
        assert_eq!(seek_count(0.0, 7), 0);
        assert_eq!(seek_count(1.0, 7), 7);
    }

    /// The selection flags the robots the stable sort flagged, and draws as many numbers, on
    /// lengths with many ties (whole cells, as on a grid) and a few robots left out.
    #[test]
    fn assign_flags_selects_what_the_sort_flagged() {
        let mut draw = ChaCha8Rng::seed_from_u64(11);
        for seed in 0..300 {
            let n = draw.gen_range(0..300);
            let rem: Vec<Option<f64>> = (0..n)
                .map(|_| draw.gen_bool(0.9).then(|| draw.gen_range(0..20) as f64))
                .collect();
            let mr = draw.gen_range(0.0..1.0);
            let (mut a, mut b) = (
                ChaCha8Rng::seed_from_u64(seed),
                ChaCha8Rng::seed_from_u64(seed),
            );
            assert_eq!(
                assign_flags(&rem, mr, &mut a),
                assign_flags_plain(&rem, mr, &mut b)
            );
            assert_eq!(a.gen::<u64>(), b.gen::<u64>());
        }
    }

    /// The copies on the stack are the plain list's, in its order, and leave the stream where
    /// it left it: every CDC, SPC, SMP from 0 to 9 and both move rules.
    #[test]
    fn seek_copies_are_the_plain_lists() {
        let mut params = CsaParams::default();
        for seed in 0..40 {
            for (cdc, spc, smp, moves) in (1..=2u32).flat_map(|c| {
                [false, true].into_iter().flat_map(move |s| {
                    (0..10u32).flat_map(move |k| [4u8, 8].into_iter().map(move |m| (c, s, k, m)))
                })
            }) {
                (params.cdc, params.spc, params.smp, params.srd) = (cdc, spc, smp, 1.5);
                let pos = Point::new(3.25, -7.5);
                let (mut a, mut b) = (
                    ChaCha8Rng::seed_from_u64(seed),
                    ChaCha8Rng::seed_from_u64(seed),
                );
                assert_eq!(
                    seek_copies(pos, 0.5, &params, moves, &mut a),
                    seek_copies_plain(pos, 0.5, &params, moves, &mut b)
                );
                assert_eq!(a.gen::<u64>(), b.gen::<u64>());
            }
        }
    }

    #[test]
    fn flags_go_to_the_longest_remaining_paths() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let rem = [Some(5.0), Some(9.0), None, Some(1.0), Some(7.0)];
        let f = assign_flags(&rem, 0.5, &mut rng);
        // Four active robots, two seek: the 9 and the 7.
        assert_eq!(f, vec![false, true, false, false, true]);
    }

    #[test]
    fn equal_lengths_are_split_by_the_seed() {
        let rem = vec![Some(4.0); 10];
        let picks: std::collections::HashSet<Vec<bool>> = (0..8)
            .map(|s| assign_flags(&rem, 0.3, &mut ChaCha8Rng::seed_from_u64(s)))
            .collect();
        assert!(picks.iter().all(|f| f.iter().filter(|b| **b).count() == 3));
        assert!(
            picks.len() > 1,
            "different seeds should pick different robots"
        );
        let a = assign_flags(&rem, 0.3, &mut ChaCha8Rng::seed_from_u64(5));
        let b = assign_flags(&rem, 0.3, &mut ChaCha8Rng::seed_from_u64(5));
        assert_eq!(a, b);
    }

    #[test]
    fn seek_copies_spread_srd_cells_in_distinct_directions() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let p = CsaParams {
            spc: false,
            ..CsaParams::default()
        };
        let c = seek_copies(Point::new(5.0, 5.0), 1.0, &p, 8, &mut rng);
        assert_eq!(c.len(), 8);
        for q in &c {
            let d = *q - Point::new(5.0, 5.0);
            assert!(d.x.abs() == 1.0 || d.y.abs() == 1.0);
            assert!(d.x.abs() <= 1.0 && d.y.abs() <= 1.0);
        }
        let uniq: std::collections::HashSet<(i64, i64)> =
            c.iter().map(|q| (q.x as i64, q.y as i64)).collect();
        assert_eq!(uniq.len(), 8);
        // SPC: the present position plus SMP - 1 = 7 copies.
        let p = CsaParams::default();
        let c = seek_copies(Point::new(5.0, 5.0), 1.0, &p, 8, &mut rng);
        assert_eq!(c.len(), 8);
        assert_eq!(c[0], Point::new(5.0, 5.0));
        // CDC = 1 changes one coordinate only: the four axis moves.
        let p = CsaParams {
            cdc: 1,
            spc: false,
            ..CsaParams::default()
        };
        let c = seek_copies(Point::new(5.0, 5.0), 0.5, &p, 8, &mut rng);
        assert_eq!(c.len(), 4);
        assert!(c
            .iter()
            .all(|q| (*q - Point::new(5.0, 5.0)).length() == 0.5));
    }

    #[test]
    fn eq13_as_written_prefers_the_folded_path_to_the_straight_one_of_as_many_points() {
        // Both paths have 3 points; the straight one spreads its points wider (D larger) than the
        // folded one, so eq. 13 as written picks the folded one. Worked by hand:
        // straight (0,0),(1,0),(2,0): D = 1 + 2 + 1 = 4, D/L = 4/3;
        // folded (0,0),(1,0),(1,1): D = 1 + sqrt 2 + 1 = 3.414.., D/L = 1.138..
        let straight = [Point::new(0., 0.), Point::new(1., 0.), Point::new(2., 0.)];
        let folded = [Point::new(0., 0.), Point::new(1., 0.), Point::new(1., 1.)];
        assert!((tie_break_score(&straight) - 4.0 / 3.0).abs() < 1e-12);
        assert!((tie_break_score(&folded) - (2.0 + 2f64.sqrt()) / 3.0).abs() < 1e-12);
        assert!(tie_break_score(&folded) < tie_break_score(&straight));
    }
}
