//! `catswarm.Scenario`: a validated scenario, loaded the ways the issue names. Files are read
//! through the CLI's library (`input::load`), so a bad file raises the CLI's message.

use std::path::{Path, PathBuf};

use catswarm_cli::input::{self, Loaded};
use catswarm_core::bench::place_finishable_blocks;
use catswarm_core::scenario::{Format, Scenario as CoreScenario, Source};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::{scenario_error, ScenarioError};

/// A validated scenario (the contract's fields). Build it with one of the ``from_*`` methods.
#[pyclass(frozen, module = "catswarm")]
pub struct Scenario {
    pub loaded: Loaded,
}

/// A copy of a loaded scenario (a run takes its own, with its own seed).
pub fn copy(l: &Loaded) -> Loaded {
    Loaded {
        scenario: l.scenario.clone(),
        path: l.path.clone(),
        text: l.text.clone(),
    }
}

/// Validates scenario text (named `shown` in messages, `stem` when it has no `name`); map and
/// `.scen` files it names are read relative to `base`.
fn from_text(
    (shown, stem): (&str, &str),
    text: String,
    format: Format,
    base: &Path,
) -> PyResult<Scenario> {
    // The CLI's bounded reader: a map or .scen as `catswarm run` reads it.
    let mut resolve = |name: &str| -> Result<(String, String), String> {
        let p = base.join(name);
        let kind = input::kind_of(name);
        let text = input::read_text(&p, &kind).map_err(|e| format!("{}: {e}", p.display()))?;
        Ok((p.display().to_string(), text))
    };
    let src = Source {
        path: shown,
        stem,
        text: &text,
        format,
    };
    let scenario =
        CoreScenario::load(src, &mut resolve).map_err(|e| ScenarioError::new_err(e.to_string()))?;
    // What `catswarm run` prints as `catswarm: warning: ...`, as Python warnings.
    if !scenario.warnings.is_empty() {
        Python::attach(|py| -> PyResult<()> {
            let warnings = py.import("warnings")?;
            for w in &scenario.warnings {
                warnings.call_method1("warn", (w.as_str(),))?;
            }
            Ok(())
        })?;
    }
    Ok(Scenario {
        loaded: Loaded {
            scenario,
            path: shown.to_string(),
            text,
        },
    })
}

/// A TOML basic string (a JSON string literal is one: same quotes and escapes).
fn quote(s: &str) -> String {
    serde_json::Value::String(s.to_string()).to_string()
}

#[pymethods]
impl Scenario {
    /// Reads and validates a scenario file (``.toml``, or ``.json`` with the same fields), as
    /// ``catswarm run FILE`` does; maps and ``.scen`` files are relative to the file.
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Scenario> {
        let loaded = input::load(&path).map_err(scenario_error)?;
        Ok(Scenario { loaded })
    }

    /// Validates a scenario written as TOML text (named ``scenario`` unless it has a ``name``); maps and ``.scen`` files it names are relative
    /// to ``base`` (default: the current folder).
    #[staticmethod]
    #[pyo3(signature = (text, base = None))]
    fn from_toml(text: String, base: Option<PathBuf>) -> PyResult<Scenario> {
        let base = base.unwrap_or_default();
        from_text(("<toml>", "scenario"), text, Format::Toml, &base)
    }

    /// Validates a scenario given as a dict with the contract's fields (as the JSON file has
    /// them); maps and ``.scen`` files are relative to ``base`` (default: the current folder).
    #[staticmethod]
    #[pyo3(signature = (d, base = None))]
    fn from_dict(
        py: Python<'_>,
        d: &Bound<'_, PyDict>,
        base: Option<PathBuf>,
    ) -> PyResult<Scenario> {
        let text: String = py
            .import("json")?
            .call_method1("dumps", (d,))
            .map_err(|e| ScenarioError::new_err(format!("<dict>: not JSON data: {e}")))?
            .extract()?;
        let base = base.unwrap_or_default();
        from_text(("<dict>", "scenario"), text, Format::Json, &base)
    }

    /// A MovingAI instance: the map, the first ``count`` agents of the ``.scen`` (named a0, a1,
    /// ...), ``moves`` 8 or 4, the robots' separation in cells, and ``blocks`` moving 1x1 blocks
    /// placed from ``seed`` as ``catswarm bench`` places them (a placement no plan could finish
    /// within ``max_steps``, or that dooms a robot from its start, is drawn again).
    #[staticmethod]
    #[pyo3(signature = (map_path, scen_path, count, moves = 8, separation = 1.0, blocks = 0, seed = 1))]
    fn from_movingai(
        map_path: PathBuf,
        scen_path: PathBuf,
        count: usize,
        moves: u8,
        separation: f64,
        blocks: usize,
        seed: u64,
    ) -> PyResult<Scenario> {
        let stem = map_path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let mut text = format!(
            "name = {}\nseed = {seed}\n[workspace]\nmap = {}\n[robots_from_scen]\nfile = {}\ncount = {count}\n[sim]\nmoves = {moves}\nrobot_separation = {separation:?}\n",
            quote(&format!("{stem}-{count}")),
            quote(&map_path.display().to_string()),
            quote(&scen_path.display().to_string()),
        );
        let shown = scen_path.display().to_string();
        let sc = from_text((&shown, &stem), text.clone(), Format::Toml, Path::new(""))?;
        if blocks == 0 {
            return Ok(sc);
        }
        let core = &sc.loaded.scenario;
        let placed = place_finishable_blocks(core, blocks, seed).map_err(|problem| {
            ScenarioError::new_err(format!(
                "{shown}: blocks: {problem}; ask for fewer blocks or fewer robots"
            ))
        })?;
        for b in placed {
            text += &format!(
                "[[moving_obstacles]]\nname = {}\ncenter = [{:?}, {:?}]\nsize = [{:?}, {:?}]\nvelocity = [{:?}, {:?}]\n",
                quote(&b.name), b.center.x, b.center.y, b.size.x, b.size.y, b.velocity.x, b.velocity.y
            );
        }
        from_text((&shown, &stem), text, Format::Toml, Path::new(""))
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.loaded.scenario.name.clone()
    }

    /// The seed every random choice comes from (``run(seed=...)`` overrides it).
    #[getter]
    fn seed(&self) -> u64 {
        self.loaded.scenario.seed
    }

    /// The robots' names, in scenario order (the order of every array's robot axis).
    #[getter]
    fn robots(&self) -> Vec<String> {
        let r = &self.loaded.scenario.robots;
        r.iter().map(|r| r.name.clone()).collect()
    }

    /// The moving blocks' names, in scenario order.
    #[getter]
    fn blocks(&self) -> Vec<String> {
        let m = &self.loaded.scenario.moving;
        m.iter().map(|m| m.name.clone()).collect()
    }

    /// Where the scenario came from, as messages name it.
    #[getter]
    fn path(&self) -> String {
        self.loaded.path.clone()
    }

    fn __repr__(&self) -> String {
        let sc = &self.loaded.scenario;
        format!(
            "Scenario({:?}: {} robots, {} moving blocks, {:?})",
            sc.name,
            sc.robots.len(),
            sc.moving.len(),
            self.loaded.path
        )
    }
}
