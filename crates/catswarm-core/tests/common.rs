//! What several test modules share: a scenario from TOML text (with files from tests/data, or
//! given), a MovingAI instance, its robots' nodes, and a run through both phases checked by the
//! verifier.

use catswarm_core::offline::plan_all;
use catswarm_core::online::simulate;
use catswarm_core::run::Run;
use catswarm_core::scenario::{Format, Scenario, Source};
use catswarm_core::verify::{verify, Trajectories, Verdict};
use catswarm_core::workspace::Node;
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

/// A scenario whose files come from tests/data, or from `extra` (name, text) pairs.
pub fn load(text: &str, extra: &[(&str, &str)]) -> Scenario {
    let src = Source {
        path: "test.toml",
        stem: "test",
        text,
        format: Format::Toml,
    };
    let mut resolve = |name: &str| -> Result<(String, String), String> {
        if let Some((_, t)) = extra.iter().find(|(n, _)| *n == name) {
            return Ok((name.to_string(), t.to_string()));
        }
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data")
            .join(name);
        std::fs::read_to_string(&p)
            .map(|t| (p.display().to_string(), t))
            .map_err(|e| e.to_string())
    };
    Scenario::load(src, &mut resolve).unwrap_or_else(|e| panic!("{e}"))
}

/// The first `robots` agents of `{map}-random-1.scen` on `{map}.map`.
pub fn on_map(map: &str, robots: usize, moves: u8, sep: f64, method: &str) -> Scenario {
    load(
        &format!(
            "seed = 1\n[workspace]\nmap = \"{map}.map\"\n[robots_from_scen]\n\
             file = \"{map}-random-1.scen\"\ncount = {robots}\n\
             [sim]\nmoves = {moves}\nrobot_separation = {sep}\nmethod = \"{method}\"\n"
        ),
        &[],
    )
}

pub fn nodes(ws: &Workspace, sc: &Scenario) -> (Vec<Node>, Vec<Node>) {
    let at = |p| ws.node_at(p).expect("on a node");
    (
        sc.robots.iter().map(|r| at(r.start)).collect(),
        sc.robots.iter().map(|r| at(r.goal)).collect(),
    )
}
