//! What several test modules share: a scenario from TOML text, and a run through both phases
//! checked by the verifier.

use catswarm_core::offline::plan_all;
use catswarm_core::online::simulate;
use catswarm_core::run::Run;
use catswarm_core::scenario::{Format, Scenario, Source};
use catswarm_core::verify::{verify, Trajectories, Verdict};
use catswarm_core::Workspace;

/// A scenario from TOML text that names no file.
pub fn scenario(text: &str) -> Scenario {
    let src = Source {
        path: "test.toml",
        stem: "test",
        text,
        format: Format::Toml,
    };
    Scenario::load(src, &mut |_| Err("no files in this test".into()))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// The offline phase (on the workspace of the scenario's move rule), the online phase, and the
/// verifier's verdict on what was run.
pub fn run(sc: &Scenario) -> (Run, Verdict) {
    let ws = Workspace::for_scenario(sc);
    let paths = plan_all(&ws, &sc.robots, &sc.apf).unwrap_or_else(|e| panic!("{e}"));
    let run = simulate(sc, &ws, &paths);
    let t = Trajectories {
        robots: run.robots.iter().map(|r| r.positions.clone()).collect(),
        blocks: run.blocks.clone(),
    };
    let verdict = verify(sc, &t);
    (run, verdict)
}
