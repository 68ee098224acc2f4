//! How large an input may be: one place for every size limit a reader applies, so that a file
//! that is endless (`/dev/zero`), huge or hostile is refused before it is read whole. The CLI
//! reads at most these many bytes; the parsers refuse longer texts too (the library does no I/O,
//! but it checks what it is given).

/// A scenario file (TOML or JSON). The largest real one, 1,000 robots written out, is about
/// 100 KB; maps and `.scen` files are read separately.
pub const SCENARIO_BYTES: u64 = 16 << 20;

/// A MovingAI `.map`: at most 2^26 cells (the map-size cap), one byte each, plus a line end of up
/// to two bytes per row and the header.
pub const MAP_BYTES: u64 = 3 << 26;

/// A MovingAI `.scen`: the benchmark's files hold a few thousand agent lines of under 100 bytes.
pub const SCEN_BYTES: u64 = 64 << 20;

/// A benchmark suite file (TOML): a few lists of maps and axes.
pub const SUITE_BYTES: u64 = 1 << 20;

/// Robots and moving blocks a scenario may hold (a `.scen` file holds at most a few thousand).
pub const MAX_AGENTS: usize = 100_000;

/// A name (robot, block, scenario) may be this many bytes long: enough for any label, short
/// enough for a table line.
pub const NAME_BYTES: usize = 256;

/// A line of `trajectories.csv` is at most this long: step, name (at most [`NAME_BYTES`]), kind,
/// two numbers of at most 25 characters each as catswarm writes them, mode, commas. Generous.
pub const CSV_ROW_BYTES: u64 = 512;

/// Agent-steps (one agent's position at one step) a run may keep: its positions, modes and
/// `trajectories.csv` take about [`BYTES_PER_AGENT_STEP`] each, so this holds a run to about
/// 4 GB whatever `max_steps` says. A run that would go further stops at the last step that fits
/// (`summary.end` = `memory-limit`); validation warns when `max_steps` allows that.
pub const MAX_AGENT_STEPS: u64 = 40_000_000;

/// What one agent-step costs in memory, about: a position (16 bytes), a mode, the csv row (~50
/// bytes), the figures' share.
pub const BYTES_PER_AGENT_STEP: u64 = 100;

/// The most steps a run of `agents` agents may keep (step 0 included), at least 2.
pub fn max_kept_steps(agents: usize) -> u64 {
    (MAX_AGENT_STEPS / (agents.max(1) as u64)).max(2)
}

/// The largest `trajectories.csv` a verifier reads: a file for `agents` agents over at most
/// `max_steps` steps (no more than a run may keep), with [`CSV_ROW_BYTES`] per row, and a header.
pub fn csv_bytes(agents: usize, max_steps: u32) -> u64 {
    let steps = (u64::from(max_steps) + 1).min(max_kept_steps(agents));
    (agents as u64)
        .saturating_mul(steps)
        .saturating_mul(CSV_ROW_BYTES)
        .saturating_add(CSV_ROW_BYTES)
}

/// Bytes shown for a person: `16 MiB`, `3.2 GiB`, `512 bytes`.
pub fn human_bytes(n: u64) -> String {
    const UNITS: [&str; 4] = ["KiB", "MiB", "GiB", "TiB"];
    if n < 1024 {
        return format!("{n} bytes");
    }
    let mut v = n as f64 / 1024.0;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < UNITS.len() {
        v /= 1024.0;
        u += 1;
    }
    if v.fract() == 0.0 {
        format!("{v:.0} {}", UNITS[u])
    } else {
        format!("{v:.1} {}", UNITS[u])
    }
}

/// A number as a message shows it: short, so `1e308` is not printed with 309 digits.
pub fn short_number(v: f64) -> String {
    if v.is_finite() && v != 0.0 && !(1e-6..1e15).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_are_shown_in_binary_units() {
        assert_eq!(human_bytes(SCENARIO_BYTES), "16 MiB");
        assert_eq!(human_bytes(512), "512 bytes");
        assert_eq!(human_bytes(3 << 26), "192 MiB");
    }

    #[test]
    fn huge_numbers_are_shown_short() {
        assert_eq!(short_number(1e308), "1e308");
        assert_eq!(short_number(2.5), "2.5");
        assert_eq!(short_number(-3.0), "-3");
    }

    #[test]
    fn the_csv_bound_is_what_a_run_may_keep() {
        assert_eq!(csv_bytes(1, 0), 2 * CSV_ROW_BYTES);
        assert_eq!(
            csv_bytes(1000, u32::MAX),
            MAX_AGENT_STEPS * CSV_ROW_BYTES + CSV_ROW_BYTES
        );
        // Absurd counts saturate instead of overflowing.
        assert_eq!(csv_bytes(usize::MAX, u32::MAX), u64::MAX);
    }
}
