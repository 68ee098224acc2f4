//! A few helpers to write SVG text.

use std::fmt::Write;

/// A number for SVG: at most two decimals, no trailing zeros.
pub fn n(x: f64) -> String {
    let mut s = format!("{:.2}", x);
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" {
        s = "0".into();
    }
    s
}

/// Text escaped for XML content and attribute values.
pub fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if (c as u32) < 0x20 && c != '\n' && c != '\t' => {}
            c => out.push(c),
        }
    }
    out
}

/// A polyline's `d` attribute from pixel points, with two decimals (one when the figure is
/// drawn at under 5 pixels per world unit, as a large map is), repeated points left out.
pub fn path_d(points: impl IntoIterator<Item = (f64, f64)>, scale: f64) -> String {
    let round = |v: f64| {
        if scale < 5.0 {
            let mut s = format!("{:.1}", v);
            if s.ends_with(".0") {
                s.truncate(s.len() - 2);
            }
            if s == "-0" {
                s = "0".into();
            }
            s
        } else {
            n(v)
        }
    };
    let mut d = String::new();
    let mut last = String::new();
    for (x, y) in points {
        let xy = format!("{} {}", round(x), round(y));
        if xy == last {
            continue;
        }
        let _ = write!(d, "{}{xy}", if last.is_empty() { "M" } else { "L" });
        last = xy;
    }
    d
}

/// The document's opening tag, white background included.
pub fn open(width: f64, height: f64, title: &str) -> String {
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" \
         font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n<title>{t}</title>\n\
         <rect id=\"background\" x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\" fill=\"#ffffff\"/>\n",
        w = n(width),
        h = n(height),
        t = esc(title)
    )
}

/// `<text>` at `(x, y)`.
pub fn text(x: f64, y: f64, size: f64, anchor: &str, fill: &str, s: &str) -> String {
    format!(
        "<text x=\"{}\" y=\"{}\" font-size=\"{}\" text-anchor=\"{anchor}\" fill=\"{fill}\">{}</text>\n",
        n(x),
        n(y),
        n(size),
        esc(s)
    )
}
