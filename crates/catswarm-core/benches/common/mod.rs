//! What the benches share: the MovingAI folder and building an instance as `catswarm bench` does.

use std::path::PathBuf;

use catswarm_core::bench::{build_scenario, Files, Instance};
use catswarm_core::Scenario;

/// The MovingAI files: `$CATSWARM_DATA`, else the shared folder beside the repository.
pub fn data_dir() -> PathBuf {
    match std::env::var_os("CATSWARM_DATA") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/mapf"),
    }
}

/// `inst`'s scenario, built as `catswarm bench` builds it; `None`, with a note naming `what` is
/// skipped, when its map or `.scen` is missing.
#[allow(dead_code)] // not every bench builds instances
pub fn instance_scenario(inst: &Instance, what: &str) -> Option<Scenario> {
    let dir = data_dir();
    let (mp, sp) = (dir.join(inst.map_file()), dir.join(inst.scen_file()));
    let (Ok(map_text), Ok(scen_text)) =
        (std::fs::read_to_string(&mp), std::fs::read_to_string(&sp))
    else {
        eprintln!(
            "note: skipping {what}: {} has no {} / {} (set CATSWARM_DATA to the MovingAI folder)",
            dir.display(),
            inst.map_file(),
            inst.scen_file()
        );
        return None;
    };
    let files = Files {
        map_path: &mp.display().to_string(),
        map_text: &map_text,
        scen_path: &sp.display().to_string(),
        scen_text: &scen_text,
    };
    Some(build_scenario(inst, files).expect("the bench instance is valid"))
}
