//! One run of a scenario, as `catswarm run` does it and as the Python module does it: the
//! offline phase, the online phase, the verifier, and the files a run writes. Both front-ends
//! call these, so they produce the same run and the same files for the same seed.

use std::path::{Path, PathBuf};
use std::time::Instant;

use catswarm_core::offline::{plan_all, OfflinePath};
use catswarm_core::report::{self, RunReport, Timings};
use catswarm_core::run::Run;
use catswarm_core::verify::{self, Verdict};
use catswarm_core::{online, solution, Workspace};
use catswarm_viz::Scene;

use crate::input::Loaded;
use crate::{figures, output, Fatal};

/// A finished (or stopped) run with everything its files are made from.
pub struct Finished {
    pub loaded: Loaded,
    pub workspace: Workspace,
    pub paths: Vec<OfflinePath>,
    pub run: Run,
    pub verdict: Verdict,
    /// As measured (the report may write zeros instead, for reproducible files).
    pub timings: Timings,
    /// The deadline or the caller stopped the online phase before it ended by itself.
    pub stopped: bool,
}

/// The offline phase (timed): the prepared workspace (for the scenario's move rule) and every
/// robot's path.
pub fn offline(loaded: &Loaded) -> Result<(Workspace, Vec<OfflinePath>, f64), Fatal> {
    let sc = &loaded.scenario;
    let t = Instant::now();
    let ws = Workspace::for_scenario(sc);
    let paths = plan_all(&ws, &sc.robots, &sc.apf).map_err(|e| loaded.plan_error(&e))?;
    Ok((ws, paths, t.elapsed().as_secs_f64()))
}

/// Runs the scenario: offline phase, online phase (stopped at `deadline`, or when `keep_going(t)`
/// answers `false` after step `t`), then the verifier on what was run.
pub fn execute(
    loaded: Loaded,
    deadline: Option<Instant>,
    keep_going: &mut dyn FnMut(usize) -> bool,
) -> Result<Finished, Fatal> {
    let (workspace, paths, offline_seconds) = offline(&loaded)?;
    let sc = &loaded.scenario;

    let t = Instant::now();
    let (run, stopped) = online::simulate_controlled(sc, &workspace, &paths, deadline, keep_going);
    let online_seconds = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let verdict = verify::verify(sc, &report::trajectories(sc, &run));
    let verify_seconds = t.elapsed().as_secs_f64();

    let timings = Timings {
        offline: offline_seconds,
        online: online_seconds,
        verify: verify_seconds,
        seek: run.seek_seconds,
    };
    Ok(Finished {
        loaded,
        workspace,
        paths,
        run,
        verdict,
        timings,
        stopped,
    })
}

impl Finished {
    /// `report.json` as data; `reproducible` writes 0.0 for every `*_seconds` field.
    pub fn report(&self, reproducible: bool) -> RunReport {
        let written = if reproducible {
            Timings::default()
        } else {
            self.timings
        };
        let sc = &self.loaded.scenario;
        RunReport::new(sc, &self.paths, &self.run, &self.verdict, written)
    }

    /// What the figures are drawn from.
    pub fn scene(&self) -> Scene<'_> {
        Scene {
            scenario: &self.loaded.scenario,
            workspace: &self.workspace,
            paths: &self.paths,
            run: &self.run,
            verdict: &self.verdict,
        }
    }

    /// The files of a run, named: `report.json`, `trajectories.csv`, `solution.txt` (on a map,
    /// when every robot stands on a cell centre at every step), and with `figures` (the robot
    /// whose field is drawn) `paths.svg`, `field.svg`, `replay.gif` and `replay.html`.
    pub fn outputs(
        &self,
        report: &RunReport,
        figures: Option<usize>,
    ) -> Vec<(&'static str, Vec<u8>)> {
        let sc = &self.loaded.scenario;
        let mut out = vec![
            ("report.json", report.to_json().into_bytes()),
            (
                "trajectories.csv",
                report::trajectories_csv(sc, &self.run).into_bytes(),
            ),
        ];
        if let Some(text) = solution::solution_txt(sc, &self.run) {
            out.push(("solution.txt", text.into_bytes()));
        }
        if let Some(field_robot) = figures {
            out.extend(figures::render(&self.scene(), field_robot));
        }
        out
    }

    /// Writes [`Finished::outputs`] into `dir` (created), and removes what an earlier run left
    /// there that this one does not write (the figures without `figures`, `solution.txt` off a
    /// map), so every file in `dir` belongs to this run. Returns the paths written.
    pub fn save(
        &self,
        dir: &Path,
        report: &RunReport,
        figures: Option<usize>,
    ) -> Result<Vec<PathBuf>, Fatal> {
        let outputs = self.outputs(report, figures);
        let mut stale: Vec<&str> = Vec::new();
        if figures.is_none() {
            stale.extend(figures::NAMES);
        }
        if !outputs.iter().any(|(name, _)| *name == "solution.txt") {
            stale.push("solution.txt");
        }
        // Drawn already: from here a Ctrl-C waits for the files to be in place.
        crate::interrupt::enter(crate::interrupt::Phase::Writing);
        let files = output::write(dir, &outputs);
        let removed = files.is_ok().then(|| output::remove_stale(dir, &stale));
        crate::interrupt::enter(crate::interrupt::Phase::Other);
        let files = files?;
        removed.unwrap_or(Ok(()))?;
        Ok(files)
    }
}
