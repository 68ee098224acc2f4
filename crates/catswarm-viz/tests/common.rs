//! Scenes to draw: the paper demo (run once per test binary) and small scenarios from text.

use std::sync::OnceLock;

use catswarm_core::offline::{plan_all, OfflinePath};
use catswarm_core::run::Run;
use catswarm_core::scenario::{Format, Source};
use catswarm_core::verify::{self, Verdict};
use catswarm_core::{online, report, Scenario, Workspace};
use catswarm_viz::Scene;

/// Everything a scene borrows.
pub struct Owned {
    pub sc: Scenario,
    pub ws: Workspace,
    pub paths: Vec<OfflinePath>,
    pub run: Run,
    pub verdict: Verdict,
}

impl Owned {
    pub fn of(sc: Scenario) -> Owned {
        let ws = Workspace::new(&sc.world);
        let paths = plan_all(&ws, &sc.robots, &sc.apf).expect("the scenario plans");
        let run = online::simulate(&sc, &ws, &paths);
        let verdict = verify::verify(&sc, &report::trajectories(&sc, &run));
        Owned {
            sc,
            ws,
            paths,
            run,
            verdict,
        }
    }

    pub fn scene(&self) -> Scene<'_> {
        Scene {
            scenario: &self.sc,
            workspace: &self.ws,
            paths: &self.paths,
            run: &self.run,
            verdict: &self.verdict,
        }
    }
}

/// The paper's 12-robot demo, planned and run once.
pub fn paper() -> &'static Owned {
    static PAPER: OnceLock<Owned> = OnceLock::new();
    PAPER.get_or_init(|| Owned::of(Scenario::paper()))
}

/// A scenario from TOML text; `files` are the map and `.scen` files it names.
pub fn scenario(text: &str, files: &[(&str, &str)]) -> Scenario {
    let src = Source {
        path: "test.toml",
        stem: "test",
        text,
        format: Format::Toml,
    };
    Scenario::load(src, &mut |name| {
        files
            .iter()
            .find(|f| f.0 == name)
            .map(|f| (f.0.to_string(), f.1.to_string()))
            .ok_or_else(|| format!("{name}: no such test file"))
    })
    .expect("a valid test scenario")
}

/// A 6 x 4 map with one blocked cell in row 0 and robots on rows 0 and 3.
pub fn small_map() -> Owned {
    let map = "type octile\nheight 4\nwidth 6\nmap\n@.....\n......\n......\n......\n";
    let text = "[workspace]\nmap = \"m.map\"\n\
        [[robots]]\nname = \"top\"\nstart = [2.0, 0.0]\ngoal = [5.0, 0.0]\n\
        [[robots]]\nname = \"bottom\"\nstart = [2.0, 3.0]\ngoal = [5.0, 3.0]\n";
    Owned::of(scenario(text, &[("m.map", map)]))
}
