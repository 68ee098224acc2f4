//! The MovingAI MAPF benchmark's text formats: `.map` grid maps and `.scen` scenario files
//! (Stern et al., SoCS 2019). Parsing only: the caller reads the files.

use crate::grid::Grid;

/// A problem in a map or scen file, with the 1-based line where there is one.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct FormatError {
    pub line: usize,
    pub message: String,
}

fn err(line: usize, message: impl Into<String>) -> FormatError {
    FormatError {
        line,
        message: message.into(),
    }
}

/// A MovingAI grid map: cell `(column, row)` is blocked for `@ O T W`, free for `.` and `G`
/// (and `S`, swamp, which the benchmark treats as passable).
#[derive(Clone, PartialEq)]
pub struct GridMap {
    cells: Grid<bool>,
}

impl std::fmt::Debug for GridMap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.cells.fmt(f)
    }
}

impl GridMap {
    /// Parses a map's text.
    ///
    /// # Example
    /// ```
    /// let m = catswarm_core::mapf::GridMap::parse("type octile\nheight 2\nwidth 3\nmap\n.@.\n...\n").unwrap();
    /// assert!(m.is_blocked(1, 0) && !m.is_blocked(1, 1) && m.is_blocked(-1, 0));
    /// ```
    pub fn parse(text: &str) -> Result<GridMap, FormatError> {
        if text.len() as u64 > crate::limits::MAP_BYTES {
            return Err(err(
                1,
                format!(
                    "the file is {}, more than the {} a map of at most 2^26 cells takes",
                    crate::limits::human_bytes(text.len() as u64),
                    crate::limits::human_bytes(crate::limits::MAP_BYTES)
                ),
            ));
        }
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let lines: Vec<&str> = text.lines().map(|l| l.trim_end_matches('\r')).collect();
        let (width, height) = map_header(&lines)?;
        let mut cells = Grid::new(width, height, true);
        for row in 0..height {
            let ln = 5 + row;
            let l = lines.get(4 + row).ok_or_else(|| {
                err(
                    ln,
                    format!("the map is truncated: {height} rows announced, {row} found"),
                )
            })?;
            let cells_in_row = l.trim_end().chars().count();
            if cells_in_row != width {
                return Err(err(
                    ln,
                    format!("row {row} has {cells_in_row} cells, the header says {width}"),
                ));
            }
            for (col, ch) in l.chars().take(width).enumerate() {
                let blocked = match ch {
                    '.' | 'G' | 'S' => false,
                    '@' | 'O' | 'T' | 'W' => true,
                    other => {
                        return Err(err(
                            ln,
                            format!(
                                "unknown cell character `{}` in column {col}; a cell is one of . G S @ O T W",
                                other.escape_debug()
                            ),
                        ))
                    }
                };
                cells.set(col, row, blocked);
            }
        }
        if let Some(k) = (4 + height..lines.len()).find(|&k| !lines[k].trim().is_empty()) {
            return Err(err(
                k + 1,
                format!("the header says {height} rows, but the file goes on after them"),
            ));
        }
        Ok(GridMap { cells })
    }

    pub fn width(&self) -> usize {
        self.cells.width
    }

    pub fn height(&self) -> usize {
        self.cells.height
    }

    /// Whether cell `(col, row)` is blocked; everything outside the map is.
    #[inline]
    pub fn is_blocked(&self, col: i64, row: i64) -> bool {
        !self.cells.contains(col, row) || *self.cells.get(col as usize, row as usize)
    }

    /// The cells as a grid, `true` = blocked.
    pub fn cells(&self) -> &Grid<bool> {
        &self.cells
    }
}

/// The `type`, `height`, `width` and `map` lines: the map's width and height.
fn map_header(lines: &[&str]) -> Result<(usize, usize), FormatError> {
    let header = |i: usize, key: &str| -> Result<usize, FormatError> {
        let l = lines
            .get(i)
            .ok_or_else(|| err(i + 1, format!("the file ends before the `{key}` line")))?;
        let mut it = l.split_whitespace();
        match (it.next(), it.next().map(str::parse::<usize>), it.next()) {
            (Some(k), Some(Ok(v)), None) if k == key && v > 0 => Ok(v),
            _ => Err(err(
                i + 1,
                format!(
                    "expected `{key} N` with N a positive whole number, found `{}`",
                    l.escape_debug()
                ),
            )),
        }
    };
    if !lines.first().is_some_and(|l| l.starts_with("type")) {
        return Err(err(1, "expected `type octile` (a MovingAI .map file)"));
    }
    let height = header(1, "height")?;
    let width = header(2, "width")?;
    if lines.get(3).map(|l| l.trim()) != Some("map") {
        return Err(err(4, "expected the line `map`"));
    }
    if width.checked_mul(height).is_none_or(|n| n > 1 << 26) {
        return Err(err(
            2,
            format!("a {width} x {height} map is too large (at most 2^26 cells)"),
        ));
    }
    Ok((width, height))
}

/// One agent line of a `.scen` file.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenEntry {
    pub bucket: u32,
    pub map: String,
    /// The map's width and height as the line gives them.
    pub map_size: (usize, usize),
    pub start: (usize, usize),
    pub goal: (usize, usize),
    /// The benchmark's optimal single-agent length: octile distance, no corner cutting.
    pub optimal_length: f64,
    /// The 1-based line of the file it came from.
    pub line: usize,
}

/// Parses a `.scen` file (`version 1`, then tab-separated agent lines).
pub fn parse_scen(text: &str) -> Result<Vec<ScenEntry>, FormatError> {
    if text.len() as u64 > crate::limits::SCEN_BYTES {
        return Err(err(
            1,
            format!(
                "the file is {}, more than the {} a .scen file may hold",
                crate::limits::human_bytes(text.len() as u64),
                crate::limits::human_bytes(crate::limits::SCEN_BYTES)
            ),
        ));
    }
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text.lines().enumerate();
    match lines
        .next()
        .map(|(_, l)| l.split_whitespace().collect::<Vec<_>>())
    {
        Some(v) if v[..] == ["version", "1"] || v[..] == ["version", "1.0"] => {}
        Some(v) if v.first() == Some(&"version") => {
            return Err(err(
                1,
                format!(
                    "`{}`: only version 1 of the .scen format is known",
                    v.join(" ").escape_debug()
                ),
            ))
        }
        _ => return Err(err(1, "expected `version 1` (a MovingAI .scen file)")),
    }
    let mut out = Vec::new();
    for (i, l) in lines {
        let l = l.trim_end_matches('\r');
        if l.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = l.split('\t').collect();
        if f.len() != 9 {
            return Err(err(
                i + 1,
                format!("expected 9 tab-separated fields, found {}", f.len()),
            ));
        }
        let num = |k: usize, what: &str| -> Result<usize, FormatError> {
            f[k].trim().parse::<usize>().map_err(|_| {
                err(
                    i + 1,
                    format!(
                        "{what} `{}` is not a whole number of 0 or more",
                        f[k].escape_debug()
                    ),
                )
            })
        };
        let optimal_length = f[8]
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && *v >= 0.0)
            .ok_or_else(|| {
                err(
                    i + 1,
                    format!(
                        "optimal length `{}` is not a number of 0 or more",
                        f[8].escape_debug()
                    ),
                )
            })?;
        out.push(ScenEntry {
            bucket: num(0, "bucket")?.min(u32::MAX as usize) as u32,
            map: f[1].to_string(),
            map_size: (num(2, "map width")?, num(3, "map height")?),
            start: (num(4, "start x")?, num(5, "start y")?),
            goal: (num(6, "goal x")?, num(7, "goal y")?),
            optimal_length,
            line: i + 1,
        });
    }
    Ok(out)
}
