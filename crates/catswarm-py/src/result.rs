//! `catswarm.Run`: a finished run, its report, its arrays and its files.

use std::path::PathBuf;

use catswarm_cli::pipeline::Finished;
use catswarm_core::run::Mode;
use catswarm_core::Point;
use catswarm_viz::Field;
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray2, PyArray3};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{IntoPyDict, PyDict, PyList};

/// The contract's modes, in the order of `Run.modes`' codes.
const MODES: [Mode; 6] = [
    Mode::Start,
    Mode::Path,
    Mode::Seek,
    Mode::Track,
    Mode::Wait,
    Mode::Arrived,
];

/// A finished run: offline paths, every position at every step, the verifier's finding.
#[pyclass(frozen, module = "catswarm")]
pub struct Run {
    pub done: Finished,
    positions: PyOnceLock<Py<PyArray3<f64>>>,
}

impl Run {
    pub fn new(done: Finished) -> Run {
        Run {
            done,
            positions: PyOnceLock::new(),
        }
    }
}

/// `(steps + 1, tracks, 2)` from per-agent tracks (a track shorter than the run repeats its last
/// position, as `trajectories.csv` does): the one copy out of the run.
fn stack<'a>(steps: usize, tracks: impl ExactSizeIterator<Item = &'a [Point]>) -> Array3<f64> {
    let tracks: Vec<&[Point]> = tracks.collect();
    let n = tracks.len();
    let mut a = Array3::<f64>::zeros((steps + 1, n, 2));
    for (i, track) in tracks.iter().enumerate() {
        for t in 0..=steps {
            if let Some(p) = track.get(t).or(track.last()) {
                a[[t, i, 0]] = p.x;
                a[[t, i, 1]] = p.y;
            }
        }
    }
    a
}

/// A JSON text as Python data.
fn json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// Marks an array read-only: it is shared by every read of the property.
fn frozen<'py, T>(a: Bound<'py, T>) -> PyResult<Bound<'py, T>> {
    let kwargs = [("write", false)].into_py_dict(a.py())?;
    a.as_any().call_method("setflags", (), Some(&kwargs))?;
    Ok(a)
}

#[pymethods]
impl Run {
    /// ``report.json``'s ``summary`` (robots, reached, collisions, steps, makespan,
    /// sum_of_costs, the timings, ...).
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.report(py, false)?.get_item("summary")
    }

    /// ``report.json`` as a dict (``reproducible=True`` writes 0.0 for every ``*_seconds``).
    #[pyo3(signature = (reproducible = false))]
    fn report<'py>(&self, py: Python<'py>, reproducible: bool) -> PyResult<Bound<'py, PyAny>> {
        json(py, &self.done.report(reproducible).to_json())
    }

    /// Every robot's position at every step: float64, shape ``(steps + 1, robots, 2)``, x and y
    /// (on a map: column, row). Built once, read-only.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let a = self.positions.get_or_try_init(py, || -> PyResult<_> {
            let run = &self.done.run;
            let tracks = run.robots.iter().map(|r| r.positions.as_slice());
            Ok(frozen(stack(run.steps, tracks).into_pyarray(py))?.unbind())
        })?;
        Ok(a.bind(py).clone())
    }

    /// The moving blocks' centres at every step: float64, shape ``(steps + 1, blocks, 2)``.
    #[getter]
    fn obstacles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let run = &self.done.run;
        let tracks = run.blocks.iter().map(Vec::as_slice);
        frozen(stack(run.steps, tracks).into_pyarray(py))
    }

    /// How each robot got to its position at each step: a str array of shape
    /// ``(steps + 1, robots)`` holding ``start``, ``path``, ``seek``, ``track``, ``wait`` or
    /// ``arrived`` (the ``mode`` column of ``trajectories.csv``).
    #[getter]
    fn modes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let run = &self.done.run;
        let n = run.robots.len();
        let mut codes = Array2::<u8>::zeros((run.steps + 1, n));
        for (i, r) in run.robots.iter().enumerate() {
            for t in 0..=run.steps {
                let m = r.modes.get(t).or(r.modes.last()).copied();
                let m = m.unwrap_or(Mode::Wait);
                codes[[t, i]] = MODES.iter().position(|&x| x == m).unwrap_or(4) as u8;
            }
        }
        let codes: Bound<'py, PyArray2<u8>> = codes.into_pyarray(py);
        let names: Vec<&str> = MODES.iter().map(|m| m.as_str()).collect();
        let names = py.import("numpy")?.call_method1("array", (names,))?;
        names.get_item(codes)
    }

    /// The number of the last step (``positions`` has ``steps + 1`` rows).
    #[getter]
    fn steps(&self) -> usize {
        self.done.run.steps
    }

    /// The run was stopped by ``time_limit`` before it ended by itself.
    #[getter]
    fn stopped(&self) -> bool {
        self.done.stopped
    }

    /// The verifier's violations (``report.json``'s ``violations``): a list of dicts with
    /// ``kind``, ``step``, ``agents`` and ``distance``; empty when there is none.
    fn verify<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        for v in &self.done.verdict.violations {
            let d = PyDict::new(py);
            d.set_item("kind", v.kind.as_str())?;
            d.set_item("step", v.step)?;
            d.set_item("agents", v.agents.clone())?;
            d.set_item("distance", v.distance)?;
            out.append(d)?;
        }
        Ok(out)
    }

    /// Writes the run's files into ``dir`` (created), exactly as ``catswarm run --out DIR``
    /// writes them: ``report.json``, ``trajectories.csv``, ``solution.txt`` (on a map, when every
    /// robot stays on cell centres) and, with ``figures``, ``paths.svg``, ``field.svg``,
    /// ``replay.gif`` and ``replay.html``; an earlier run's files that this one does not write
    /// are removed. Returns the paths written.
    #[pyo3(signature = (dir, figures = true, reproducible = false, field_robot = None))]
    fn save(
        &self,
        py: Python<'_>,
        dir: PathBuf,
        figures: bool,
        reproducible: bool,
        field_robot: Option<String>,
    ) -> PyResult<Vec<String>> {
        let field = self.field_robot(field_robot.as_deref())?;
        let files = py.detach(|| {
            let rep = self.done.report(reproducible);
            self.done.save(&dir, &rep, figures.then_some(field))
        });
        let files = files.map_err(|e| PyOSError::new_err(e.0))?;
        Ok(files.iter().map(|p| p.display().to_string()).collect())
    }

    /// The replay page (``replay.html``), shown inline by Jupyter in a sandboxed frame.
    fn _repr_html_(&self, py: Python<'_>) -> String {
        let html = py.detach(|| {
            let sc = &self.done.loaded.scenario;
            let field = Field::new(sc, &self.done.workspace, 0);
            catswarm_viz::replay_html(&self.done.scene(), &field)
        });
        let escaped = html.replace('&', "&amp;").replace('"', "&quot;");
        format!(
            "<iframe srcdoc=\"{escaped}\" style=\"width:100%;height:640px;border:0\" sandbox=\"allow-scripts\"></iframe>"
        )
    }

    fn __repr__(&self) -> String {
        let rep = self.done.report(true);
        let s = &rep.summary;
        format!(
            "Run({:?}: {}/{} reached, {} violations, {} steps{})",
            rep.scenario,
            s.reached,
            s.robots,
            s.collisions,
            s.steps,
            if self.done.stopped { ", stopped" } else { "" }
        )
    }
}

impl Run {
    fn field_robot(&self, name: Option<&str>) -> PyResult<usize> {
        let Some(name) = name else { return Ok(0) };
        catswarm_viz::robot_index(&self.done.loaded.scenario, name).ok_or_else(|| {
            PyValueError::new_err(format!(
                "field_robot: the scenario has no robot named `{name}`"
            ))
        })
    }
}
