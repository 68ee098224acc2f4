//! Helpers shared by the test modules: loading scenarios from `tests/data`.

use catswarm_core::scenario::{Format, Scenario, Source};

/// The folder of the copied MovingAI files.
pub fn data_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

/// Loads a scenario written as TOML text, reading the files it names from `tests/data`.
pub fn load_toml(text: &str) -> Scenario {
    try_load_toml(text).unwrap_or_else(|e| panic!("scenario does not load: {e:?}\n{text}"))
}

/// Like [`load_toml`], but returns the validation error.
pub fn try_load_toml(text: &str) -> Result<Scenario, catswarm_core::scenario::InputError> {
    let src = Source {
        path: "test.toml",
        stem: "test",
        text,
        format: Format::Toml,
    };
    Scenario::load(src, &mut |name: &str| {
        let p = data_dir().join(name);
        std::fs::read_to_string(&p)
            .map(|t| (p.display().to_string(), t))
            .map_err(|e| e.to_string())
    })
}

/// A map scenario with the first `count` agents of `scen`.
pub fn map_scenario(map: &str, scen: &str, count: usize) -> Scenario {
    load_toml(&format!(
        "[workspace]\nmap = \"{map}\"\n[robots_from_scen]\nfile = \"{scen}\"\ncount = {count}\n"
    ))
}

/// Number of agent lines in a `.scen` file of `tests/data`.
pub fn scen_len(scen: &str) -> usize {
    let text = std::fs::read_to_string(data_dir().join(scen)).expect("scen file");
    catswarm_core::mapf::parse_scen(&text)
        .expect("valid scen")
        .len()
}
