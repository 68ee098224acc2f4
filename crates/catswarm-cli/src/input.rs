//! Reading a scenario file and the map and `.scen` files it names (relative to its folder).

use std::path::Path;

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

/// Reads and validates a scenario file.
pub fn load(path: &Path) -> Result<Loaded, Fatal> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| {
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
        let text = std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
        Ok((p.display().to_string(), text))
    };
    let src = Source {
        path: &shown,
        stem: &stem,
        text: &text,
        format: Format::from_path(&shown),
    };
    let scenario = Scenario::load(src, &mut resolve).map_err(|e| Fatal(e.to_string()))?;
    Ok(Loaded {
        scenario,
        path: shown,
        text,
    })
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
