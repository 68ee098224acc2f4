//! `catswarm` from Python: a thin PyO3 module over `catswarm-core` (the planner, which knows
//! nothing of Python) and the CLI's library (reading scenarios, writing a run's files), so a run
//! from Python is the CLI's run and writes the CLI's files. The Python package around it
//! (`python/catswarm/__init__.py`) adds `bench`'s DataFrame; the stubs are `__init__.pyi`.

mod result;
mod scenario;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use catswarm_cli::args::BenchOpts;
use catswarm_cli::{bench as cli_bench, pipeline, Fatal};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use result::Run;
use scenario::Scenario;

pyo3::create_exception!(
    catswarm,
    ScenarioError,
    pyo3::exceptions::PyValueError,
    "The input cannot be used: the CLI's message (file, line, field or robot, what is wrong, the fix)."
);

/// The CLI's message as a `ScenarioError`.
pub(crate) fn scenario_error(Fatal(msg): Fatal) -> PyErr {
    ScenarioError::new_err(msg)
}

/// How often the online phase looks for Ctrl-C (it takes the GIL to do so).
const SIGNAL_CHECK: Duration = Duration::from_millis(20);

/// Runs the scenario as ``catswarm run`` does (offline phase, online phase, verifier) without
/// the GIL. ``seed`` overrides the scenario's; ``time_limit`` (seconds) stops the online phase
/// at the first step after it (``Run.stopped``). Ctrl-C stops it between two steps and raises
/// ``KeyboardInterrupt``.
#[pyfunction]
#[pyo3(signature = (scenario, seed = None, time_limit = None))]
fn run(
    py: Python<'_>,
    scenario: &Scenario,
    seed: Option<u64>,
    time_limit: Option<f64>,
) -> PyResult<Run> {
    let mut loaded = scenario::copy(&scenario.loaded);
    if let Some(seed) = seed {
        loaded.scenario.seed = seed;
    }
    let deadline = match time_limit {
        Some(s) if s.is_finite() && s > 0.0 => Some(Instant::now() + Duration::from_secs_f64(s)),
        Some(s) => {
            let msg = format!("time_limit: must be a positive number of seconds, is {s}");
            return Err(pyo3::exceptions::PyValueError::new_err(msg));
        }
        None => None,
    };
    let mut interrupted: Option<PyErr> = None;
    let done = py.detach(|| {
        let mut checked = Instant::now();
        pipeline::execute(loaded, deadline, &mut |_| {
            if checked.elapsed() < SIGNAL_CHECK {
                return true;
            }
            checked = Instant::now();
            match Python::attach(|py| py.check_signals()) {
                Ok(()) => true,
                Err(e) => {
                    interrupted = Some(e);
                    false
                }
            }
        })
    });
    if let Some(e) = interrupted {
        return Err(e);
    }
    Ok(Run::new(done.map_err(scenario_error)?))
}

/// The offline phase only (APF, A* completion, B-spline), as ``catswarm plan``: one float64
/// array of shape ``(points, 2)`` per robot, in scenario order.
#[pyfunction]
fn plan<'py>(py: Python<'py>, scenario: &Scenario) -> PyResult<Vec<Bound<'py, PyArray2<f64>>>> {
    let offline = py.detach(|| pipeline::offline(&scenario.loaded));
    let (_, paths, _) = offline.map_err(scenario_error)?;
    let arrays = paths.iter().map(|p| {
        let mut a = Array2::<f64>::zeros((p.points.len(), 2));
        for (k, q) in p.points.iter().enumerate() {
            a[[k, 0]] = q.x;
            a[[k, 1]] = q.y;
        }
        a.into_pyarray(py)
    });
    Ok(arrays.collect())
}

/// ``catswarm bench SUITE``: the rows as dicts (``results.csv``'s columns). The package's
/// ``bench`` wraps this (and makes a DataFrame when pandas is there).
#[pyfunction]
#[pyo3(signature = (suite, data = None, out = None, time_limit = None, jobs = None))]
fn _bench<'py>(
    py: Python<'py>,
    suite: PathBuf,
    data: Option<PathBuf>,
    out: Option<PathBuf>,
    time_limit: Option<f64>,
    jobs: Option<usize>,
) -> PyResult<Bound<'py, PyList>> {
    let opts = BenchOpts {
        suite: Some(suite),
        data,
        out: out.clone().unwrap_or_default(),
        time_limit,
        jobs,
        map: Vec::new(),
        robots: None,
        blocks: None,
        moves: None,
        method: None,
        separation: None,
        scen: None,
        scen_kind: None,
        seeds: None,
        max_steps: None,
        scenarios: None,
    };
    let ran = py.detach(|| {
        let ran = cli_bench::run(&opts, false, out.as_deref())?;
        if let Some(dir) = &out {
            cli_bench::write(&ran, dir)?;
        }
        Ok::<_, Fatal>(ran)
    });
    let ran = ran.map_err(scenario_error)?;
    let rows = PyList::empty(py);
    for r in &ran.rows {
        let i = &r.instance;
        let d = PyDict::new(py);
        d.set_item("map", &i.map)?;
        d.set_item("scen", i.scen_label())?;
        d.set_item("robots", i.robots)?;
        d.set_item("blocks", i.blocks)?;
        d.set_item("seed", i.seed)?;
        d.set_item("moves", i.moves)?;
        d.set_item("method", i.method.as_str())?;
        d.set_item("separation", i.separation.get())?;
        d.set_item("status", r.status.as_str())?;
        d.set_item("reached", r.reached)?;
        d.set_item("violations", r.violations)?;
        d.set_item("deadlocks_resolved", r.deadlocks_resolved)?;
        d.set_item("sum_of_costs", r.sum_of_costs)?;
        d.set_item("makespan", r.makespan)?;
        d.set_item("lower_bound", r.lower_bound)?;
        d.set_item("soc_ratio", r.soc_ratio())?;
        d.set_item("steps", r.steps)?;
        d.set_item("offline_seconds", r.offline_seconds)?;
        d.set_item("online_seconds", r.online_seconds)?;
        d.set_item("peak_rss_mb", r.peak_rss_mb)?;
        d.set_item("first_sum_of_costs", r.first_sum_of_costs)?;
        d.set_item("first_seconds", r.first_seconds)?;
        d.set_item("surrounded", r.surrounded)?;
        d.set_item("crowded", r.crowded)?;
        d.set_item("unavoidable", r.unavoidable)?;
        d.set_item("impossible", r.impossible)?;
        rows.append(d)?;
    }
    Ok(rows)
}

#[pymodule]
fn _catswarm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add_class::<Scenario>()?;
    m.add_class::<Run>()?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(_bench, m)?)?;
    Ok(())
}
