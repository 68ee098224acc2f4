//! Reading a scenario file and the map and `.scen` files it names (relative to its folder).

use std::borrow::Cow;
use std::io::Read;
use std::path::Path;

use catswarm_core::limits::{self, human_bytes};
use catswarm_core::offline::PlanError;
use catswarm_core::scenario::{Format, Scenario, Source, PAPER_TOML};

use crate::Fatal;

/// A validated scenario and where it came from.
pub struct Loaded {
    pub scenario: Scenario,
    /// The path as the user gave it, for messages.
    pub path: String,
    /// The scenario file's text (to find a robot's line).
    pub text: String,
}

/// The paper's scenario, built into the binary.
pub fn paper() -> Loaded {
    Loaded {
        scenario: Scenario::paper(),
        path: "scenarios/paper.toml".into(),
        text: PAPER_TOML.into(),
    }
}

/// What a file holds, for the messages of [`read_text`]: `a scenario file`, `a .map file`.
#[derive(Debug, Clone)]
pub struct Kind {
    pub what: &'static str,
    /// The most bytes a file of this kind may have.
    pub limit: u64,
    /// Why that limit, for the message: `a map has at most 2^26 cells`.
    pub why: Cow<'static, str>,
}

pub const SCENARIO: Kind = Kind {
    what: "a scenario file",
    limit: limits::SCENARIO_BYTES,
    why: Cow::Borrowed("maps and .scen files are read separately"),
};
pub const MAP: Kind = Kind {
    what: "a MovingAI .map file",
    limit: limits::MAP_BYTES,
    why: Cow::Borrowed("a map has at most 2^26 cells"),
};
pub const SCEN: Kind = Kind {
    what: "a MovingAI .scen file",
    limit: limits::SCEN_BYTES,
    why: Cow::Borrowed("the benchmark's .scen files hold a few thousand agents"),
};
pub const SUITE: Kind = Kind {
    what: "a suite file",
    limit: limits::SUITE_BYTES,
    why: Cow::Borrowed("a suite lists maps and axes"),
};

/// Reads a text file of `kind`, refusing what is not a regular file (a FIFO would block, a
/// device such as /dev/zero never ends; a symlink to a regular file is fine) and anything longer
/// than the kind's limit, without ever holding more than that in memory. The error says what is
/// wrong, without the path (the caller names the file and the fix).
pub fn read_text(path: &Path, kind: &Kind) -> Result<String, String> {
    // Metadata follows symlinks, and does not open the file: opening a FIFO blocks.
    let meta = std::fs::metadata(path).map_err(|e| e.to_string())?;
    if !meta.is_file() {
        let is = if meta.is_dir() {
            "a folder"
        } else {
            "not a regular file (a device, FIFO or socket)"
        };
        return Err(format!("is {is}, not {}", kind.what));
    }
    let too_large = |size: String| {
        format!(
            "is {size}, more than the {} {} may hold ({})",
            human_bytes(kind.limit),
            kind.what,
            kind.why
        )
    };
    if meta.len() > kind.limit {
        return Err(too_large(human_bytes(meta.len())));
    }
    let file = std::fs::File::open(path).map_err(|e| e.to_string())?;
    // The file may have changed since: read one byte past the limit at most, and check.
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(kind.limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > kind.limit {
        return Err(too_large("longer than that".into()));
    }
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        format!(
            "is not UTF-8 text (invalid byte at offset {at}), as {} is",
            kind.what
        )
    })
}

/// `trajectories.csv` of a run of `sc`: at most one row per agent and step up to `max_steps`.
pub fn csv_kind(sc: &Scenario) -> Kind {
    let agents = sc.robots.len() + sc.moving.len();
    Kind {
        what: "a trajectories.csv",
        limit: limits::csv_bytes(agents, sc.sim.max_steps),
        why: Cow::Owned(format!(
            "{agents} agents x {} steps x {} bytes a row at most",
            u64::from(sc.sim.max_steps) + 1,
            limits::CSV_ROW_BYTES
        )),
    }
}

/// Reads and validates a scenario file.
pub fn load(path: &Path) -> Result<Loaded, Fatal> {
    let shown = path.display().to_string();
    let text = read_text(path, &SCENARIO).map_err(|e| {
        Fatal(format!(
            "{shown}: cannot read the scenario: {e}; check the path"
        ))
    })?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let base = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let mut resolve = |name: &str| -> Result<(String, String), String> {
        let p = base.join(name);
        let text = read_text(&p, &kind_of(name)).map_err(|e| format!("{}: {e}", p.display()))?;
        Ok((p.display().to_string(), text))
    };
    let src = Source {
        path: &shown,
        stem: &stem,
        text: &text,
        format: Format::from_path(&shown),
    };
    let scenario = Scenario::load(src, &mut resolve).map_err(|e| Fatal(e.to_string()))?;
    for w in &scenario.warnings {
        eprintln!("catswarm: warning: {w}");
    }
    Ok(Loaded {
        scenario,
        path: shown,
        text,
    })
}

/// A file the scenario names: a `.scen` by its extension, a map otherwise.
pub fn kind_of(name: &str) -> Kind {
    if name.to_ascii_lowercase().ends_with(".scen") {
        SCEN
    } else {
        MAP
    }
}

impl Loaded {
    /// The message for a robot whose goal no path reaches: file, line of its entry, robot, why.
    pub fn plan_error(&self, e: &PlanError) -> Fatal {
        let quoted = format!("\"{}\"", e.robot);
        let line = self
            .text
            .lines()
            .position(|l| l.contains(&quoted))
            .map(|i| format!(":{}", i + 1))
            .unwrap_or_default();
        Fatal(format!(
            "{}{line}: robot {}: {}; move its start or goal, or the obstacles, so that a path joins them",
            self.path, e.robot, e.reason
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unreachable_goal_names_the_file_line_and_robot() {
        let e = PlanError {
            robot: "R3".into(),
            reason: "no path reaches the goal".into(),
        };
        let Fatal(msg) = paper().plan_error(&e);
        let line = PAPER_TOML
            .lines()
            .position(|l| l.contains("\"R3\""))
            .unwrap()
            + 1;
        assert!(
            msg.starts_with(&format!("scenarios/paper.toml:{line}: robot R3: no path")),
            "{msg}"
        );
    }
}
