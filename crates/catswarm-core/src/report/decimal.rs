//! `f64` and `usize` as text, exactly as Rust's `{}` writes them, without the formatting
//! machinery: `trajectories.csv` holds millions of numbers at scale (the ring of 1,000, 683
//! steps: 1.4 million coordinates), and `{}` through `write!` was a tenth of the whole run.
//!
//! The digits are zmij's (Schubfach: the shortest string that reads back bit-identical, the
//! closest of those to the value), the same digits as `{}`'s (Grisu with Dragon4's fallback,
//! also shortest and closest) but for one case: a value exactly halfway between the two
//! closest shortest strings, where zmij rounds to even and `{}` up (2^-25: zmij
//! `2.9802322387695312e-8`, `{}` `…313`). Such a tie needs 16 or more digits and a value
//! whose exact decimal expansion has at most one digit more ([`may_tie`]); those few values
//! go through `{}`. The layout differs too (zmij writes `4.0` and `1.5e-7`, `{}` writes `4`
//! and `0.00000015`), so it is rearranged here. Tests compare the two on two million values.

use std::fmt::Write;

/// Appends `x` as `format!("{x}")` would (`4`, `12.5`, `0.00000015`).
pub(crate) fn push_f64(out: &mut String, x: f64) {
    if !x.is_finite() {
        // Never in a run's positions; kept exact all the same.
        out.push_str(&format!("{x}"));
        return;
    }
    let mut buf = zmij::Buffer::new();
    let s = buf.format_finite(x);
    // Ties need 16 digits or more, so a longer string; then the bits decide, and only the
    // few they leave open are counted.
    if s.len() > 15 && may_tie(x) && significant_digits(s) >= 16 {
        let _ = write!(out, "{x}");
        return;
    }
    // An exponent, if any, is among the last five bytes (`e-324`).
    let tail = s.len().saturating_sub(5);
    match s.as_bytes()[tail..].iter().position(|&c| c == b'e') {
        None => out.push_str(s.strip_suffix(".0").unwrap_or(s)),
        Some(k) => push_expanded(out, &s[..tail + k], &s[tail + k + 1..]),
    }
}

/// The significant digits of zmij's string: from the first nonzero digit to the last, before
/// any exponent.
fn significant_digits(s: &str) -> usize {
    let mantissa = s.split('e').next().unwrap_or(s);
    let digits = mantissa.bytes().filter(u8::is_ascii_digit);
    let (mut first, mut last, mut n) = (None, 0, 0);
    for c in digits {
        n += 1;
        if c != b'0' {
            first.get_or_insert(n - 1);
            last = n;
        }
    }
    first.map_or(1, |f| last - f)
}

/// Whether finite `x` could lie exactly halfway between its two closest shortest round-trip
/// strings, when that string has 16 digits or more (where zmij and `{}` part ways).
/// Conservative: `true` for every tie, and for a few values that are none.
///
/// Two strings of `d` digits both within `x`'s rounding interval (an ulp wide, at most 2^-52
/// of `x`) are at most that far apart, 10^-d of `x` at least: so `d` is 16 or more. And `x`
/// halfway between them has an exact expansion of `d + 1` significant digits, at most 18.
/// `x = m · 2^-q` (`m` odd) has exactly as many as `m · 5^q`, at least `(bits(m) - 1) · log10 2
/// + q · log10 5` (+1): 19 or more, no tie, when that bound reaches 18 (taken at 18.5, far
/// above the estimate's rounding). Integers of 16 digits or more (2^53 and up) are left to
/// `{}` whole.
fn may_tie(x: f64) -> bool {
    let bits = x.to_bits();
    let (biased, frac) = ((bits >> 52) & 0x7ff, bits & ((1 << 52) - 1));
    let (m, e) = if biased == 0 {
        (frac, -1074i64)
    } else {
        (frac | 1 << 52, biased as i64 - 1075)
    };
    if m == 0 {
        return false;
    }
    let (m, e) = (m >> m.trailing_zeros(), e + i64::from(m.trailing_zeros()));
    if e >= 0 {
        return true;
    }
    let significant_bits = 64 - m.leading_zeros();
    let lower = f64::from(significant_bits - 1) * std::f64::consts::LOG10_2
        + (-e) as f64 * (1.0 - std::f64::consts::LOG10_2);
    lower < 18.5
}

/// Writes `mantissa` × 10^`exp` (zmij's `-d.ddd` and `[+-]NN`) without an exponent.
fn push_expanded(out: &mut String, mantissa: &str, exp: &str) {
    let (neg, m) = match mantissa.strip_prefix('-') {
        Some(m) => (true, m),
        None => (false, mantissa),
    };
    let exp: i64 = exp.trim_start_matches('+').parse().unwrap_or(0);
    let digits: String = m.chars().filter(|c| *c != '.').collect();
    let digits = digits.trim_end_matches('0');
    let digits = if digits.is_empty() { "0" } else { digits };
    let n = digits.len() as i64;
    // The decimal point falls after `k` digits.
    let k = exp + 1;
    if neg {
        out.push('-');
    }
    if k >= n {
        out.push_str(digits);
        out.extend(std::iter::repeat_n('0', (k - n) as usize));
    } else if k > 0 {
        out.push_str(&digits[..k as usize]);
        out.push('.');
        out.push_str(&digits[k as usize..]);
    } else {
        out.push_str("0.");
        out.extend(std::iter::repeat_n('0', (-k) as usize));
        out.push_str(digits);
    }
}

/// Appends `n` as `format!("{n}")` would.
pub(crate) fn push_usize(out: &mut String, n: usize) {
    out.push_str(itoa::Buffer::new().format(n));
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn same(x: f64) {
        let mut s = String::new();
        push_f64(&mut s, x);
        assert_eq!(s, format!("{x}"), "bits {:#x}", x.to_bits());
    }

    #[test]
    fn f64_text_matches_display_on_edges() {
        let mut edge = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            4.0,
            12.5,
            0.1,
            0.3,
            1e-7,
            1.5e-7,
            1e15,
            1e16,
            1e17,
            123456789012345680.0,
            1e21,
            1e22,
            1e23,
            1e300,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            f64::EPSILON,
            5e-324,
            -5e-324,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            // Ties: zmij rounds them to even, `{}` up.
            f64::from_bits(0x3e60_0000_0000_0000),
            f64::from_bits(0x4304_4d81_c865_330a),
        ];
        for e in -330..310 {
            let p = 10f64.powi(e);
            edge.extend([p, -p, p * 1.5, p * 0.999_999_999, p * 1.000_000_001]);
        }
        // Every power of two, built from its bits (`powi` rounds the smallest to zero), and
        // its neighbours.
        for e in -1074i64..1024 {
            let bits = if e < -1022 {
                1u64 << (e + 1074)
            } else {
                ((e + 1023) as u64) << 52
            };
            edge.extend([bits - 1, bits, bits + 1].map(f64::from_bits));
        }
        edge.into_iter().for_each(same);
    }

    #[test]
    fn f64_text_matches_display_on_random_values() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(14);
        for _ in 0..300_000 {
            same(f64::from_bits(rng.gen()));
            // The runs' coordinates: workspaces up to a few thousand wide, grid and off-grid.
            same(rng.gen_range(-10.0..5000.0));
            same((rng.gen_range(0..5_000_000) as f64) * 1e-3);
            same(rng.gen_range(0.0..1.0) * 10f64.powi(rng.gen_range(-20..25)));
            // Few significant bits, where ties live: m / 2^q.
            let width = rng.gen_range(1..54);
            let m = rng.gen_range(1u64..1 << width);
            same(m as f64 / 2f64.powi(rng.gen_range(0..80)));
            same(m as f64 * 2f64.powi(rng.gen_range(0..80)));
        }
    }

    #[test]
    fn usize_text_matches_display() {
        for n in [0, 1, 9, 10, 683, 3000, usize::MAX] {
            let mut s = String::new();
            push_usize(&mut s, n);
            assert_eq!(s, n.to_string());
        }
    }
}
