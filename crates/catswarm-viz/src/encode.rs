//! Compact encodings for the HTML replay: base64, and point sequences as small integer steps.

use catswarm_core::geometry::Point;

const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Standard base64 with padding.
pub fn base64(bytes: &[u8]) -> String {
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let v = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[(v >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// Point sequences packed for the page. Either `"d8"`: every point rounded to `1 / quantum`
/// world units, each sequence's first point as two little-endian `i32`, every later point as
/// the `i8` step from the one before (exact on the rounded grid, so no drift); or `"f32"`: all
/// points as little-endian `f32` pairs, when some step is too long for an `i8`.
#[derive(Debug, Clone, PartialEq)]
pub struct Packed {
    pub format: &'static str,
    pub quantum: f64,
    /// Base64 of the `i32` first points (`"d8"`) or of every `f32` (`"f32"`).
    pub starts: String,
    /// Base64 of the `i8` steps (`"d8"`; empty for `"f32"`).
    pub steps: String,
}

/// Packs the sequences; `quantum` points per world unit (`"d8"` needs every step within
/// 127 / quantum).
pub fn pack(seqs: &[&[Point]], quantum: f64) -> Packed {
    let q = |v: f64| (v * quantum).round() as i64;
    let mut starts = Vec::new();
    let mut steps = Vec::new();
    let mut fits = true;
    'outer: for s in seqs {
        let mut prev: Option<(i64, i64)> = None;
        for p in s.iter() {
            let c = (q(p.x), q(p.y));
            match prev {
                None => {
                    if i32::try_from(c.0).is_err() || i32::try_from(c.1).is_err() {
                        fits = false;
                        break 'outer;
                    }
                    starts.extend_from_slice(&(c.0 as i32).to_le_bytes());
                    starts.extend_from_slice(&(c.1 as i32).to_le_bytes());
                }
                Some(o) => {
                    let (dx, dy) = (c.0 - o.0, c.1 - o.1);
                    if dx.abs() > 127 || dy.abs() > 127 {
                        fits = false;
                        break 'outer;
                    }
                    steps.push(dx as i8 as u8);
                    steps.push(dy as i8 as u8);
                }
            }
            prev = Some(c);
        }
    }
    if fits {
        return Packed {
            format: "d8",
            quantum,
            starts: base64(&starts),
            steps: base64(&steps),
        };
    }
    let mut all = Vec::new();
    for s in seqs {
        for p in s.iter() {
            all.extend_from_slice(&(p.x as f32).to_le_bytes());
            all.extend_from_slice(&(p.y as f32).to_le_bytes());
        }
    }
    Packed {
        format: "f32",
        quantum,
        starts: base64(&all),
        steps: String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_the_rfc_examples() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
    }

    #[test]
    fn a_long_step_falls_back_to_f32() {
        let a = [Point::new(0.0, 0.0), Point::new(1.0, 1.0)];
        assert_eq!(pack(&[&a], 64.0).format, "d8");
        let b = [Point::new(0.0, 0.0), Point::new(3.0, 0.0)];
        assert_eq!(pack(&[&b], 64.0).format, "f32");
    }
}
