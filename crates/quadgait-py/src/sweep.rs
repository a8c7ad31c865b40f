//! `quadgait.Sweep` and `quadgait.SweepResult`: the sweep crate (`quadgait-sweep`, the code
//! under the CLI's `quadgait sweep`) seen from Python.
//!
//! The work of a sweep is a list of independent tasks. Python ships them anywhere (a
//! process pool, a Dask cluster) as `(sweep JSON, task dict)`; each worker runs its tasks
//! with [`quadgait_sweep::run_task`] (GIL released) and returns each result as exact JSON
//! (shortest round-trip floats, NaN as null). `SweepResult.assemble` orders the
//! results in Rust with [`quadgait_sweep::SweepResult::assemble`], so the tables, and the
//! CSV texts, are the same bytes whoever ran the tasks, and the same as the CLI's files.

use crate::convert::from_py;
use crate::convert::{py_to_toml, type_name};
use crate::errors::{Error, Result};
use crate::params::PyParams;
use crate::sim::{json_to_py, serde_to_py};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
use quadgait_sweep::{Sweep, SweepResult, Task, TaskResult};
use serde_json::Value;
use std::path::PathBuf;
use std::sync::Arc;

/// A validated sweep definition: a base parameter set, a grid over any of its keys, and the
/// experiments run at every grid point (the schema of the CLI's sweep files, see `sweeps/`).
///
/// `Sweep(source)` takes a path (str or os.PathLike; TOML, or JSON when it ends in
/// `.json`), TOML text (a str containing a newline or `=`), a dict of the same schema, or
/// another `Sweep`. Invalid definitions raise `SweepError` (a `ParamError`) whose `field`
/// names the key path. Immutable, picklable (as its JSON), comparable with `==`.
#[pyclass(frozen, name = "Sweep", module = "quadgait._core")]
#[derive(Clone)]
pub struct PySweep {
    pub(crate) inner: Arc<Sweep>,
}

impl PySweep {
    fn wrap(s: Sweep) -> Self {
        Self { inner: Arc::new(s) }
    }

    /// A sweep from any of the sources `Sweep(...)` accepts.
    pub fn load(source: &Bound<'_, PyAny>) -> Result<Self> {
        if let Ok(s) = source.cast::<PySweep>() {
            return Ok(s.get().clone());
        }
        if source.is_instance_of::<PyDict>() {
            return Self::from_dict_value(source);
        }
        if let Ok(s) = source.cast::<PyString>() {
            let text = s.to_cow()?;
            if text.contains('\n') || text.contains('=') {
                return Ok(Self::wrap(Sweep::from_toml_str(&text)?));
            }
        }
        let path: PathBuf = source.extract().map_err(|_| {
            Error::type_error(
                "definition",
                format!(
                    "a sweep is a path (str or os.PathLike), TOML text, a dict or a Sweep, got {}",
                    type_name(source)
                ),
            )
        })?;
        // A bare name that is not a file names an example sweep (`sweeps()`).
        if !path.exists() && path.components().count() == 1 && path.extension().is_none() {
            let name = path.to_string_lossy();
            return match quadgait_sweep::example_sweep(&name) {
                Some(s) => Ok(Self::wrap(s?)),
                None => {
                    let names: Vec<&str> = quadgait_sweep::EXAMPLE_SWEEPS
                        .iter()
                        .map(|(n, _)| *n)
                        .collect();
                    Err(Error::Sweep {
                        field: "definition".into(),
                        message: format!(
                            "\"{name}\" is neither a file nor an example sweep ({})",
                            names.join(", ")
                        ),
                    })
                }
            };
        }
        Ok(Self::wrap(Sweep::from_path(&path)?))
    }

    fn from_dict_value(d: &Bound<'_, PyAny>) -> Result<Self> {
        // Through a TOML value: NaN and infinities reach the validation, which names the key.
        let v = py_to_toml(d, "").map_err(|e| match e {
            Error::Value { field, message, .. } | Error::Type { field, message } => {
                Error::Sweep { field, message }
            }
            other => other,
        })?;
        Ok(Self::wrap(Sweep::from_toml_value(v)?))
    }

    fn task_of(&self, task: &Bound<'_, PyAny>) -> Result<Task> {
        if !task.is_instance_of::<PyDict>() {
            return Err(Error::type_error(
                "task",
                format!(
                    "a task is a dict as Sweep.tasks() lists them, got {}",
                    type_name(task)
                ),
            ));
        }
        let t: Task = from_py(task, "task")?;
        Ok(t)
    }
}

/// Runs `tasks` one after the other, each result as exact JSON.
fn run_all(sweep: &Sweep, tasks: &[Task]) -> Result<Vec<String>> {
    tasks
        .iter()
        .map(|&t| Ok(quadgait_sweep::run_task(sweep, t)?.to_json_string()))
        .collect()
}

#[pymethods]
impl PySweep {
    #[new]
    fn py_new(source: &Bound<'_, PyAny>) -> Result<Self> {
        Self::load(source)
    }

    /// A sweep from TOML text (errors name the line and the key).
    #[classmethod]
    fn from_toml(_cls: &Bound<'_, pyo3::types::PyType>, text: &str) -> Result<Self> {
        Ok(Self::wrap(Sweep::from_toml_str(text)?))
    }

    /// A sweep from JSON text (the schema of `to_json()` and of sweep.json's `sweep`).
    #[classmethod]
    fn from_json(_cls: &Bound<'_, pyo3::types::PyType>, text: &str) -> Result<Self> {
        Ok(Self::wrap(Sweep::from_json_str(text)?))
    }

    /// A sweep from a file: JSON if the name ends in `.json`, else TOML.
    #[classmethod]
    fn from_path(_cls: &Bound<'_, pyo3::types::PyType>, path: PathBuf) -> Result<Self> {
        Ok(Self::wrap(Sweep::from_path(&path)?))
    }

    /// A sweep from a dict of the file schema (`name`, `base`, `grid`, `transition_map`,
    /// `cost_table`).
    #[classmethod]
    fn from_dict(_cls: &Bound<'_, pyo3::types::PyType>, d: &Bound<'_, PyAny>) -> Result<Self> {
        if !d.is_instance_of::<PyDict>() {
            return Err(Error::type_error(
                "definition",
                format!("from_dict expects a dict, got {}", type_name(d)),
            ));
        }
        Self::from_dict_value(d)
    }

    /// The sweep's name (also the CLI's default output folder, `out/NAME`).
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// Number of grid points (the product of the grid's value counts; 1 for no grid).
    #[getter]
    fn num_points(&self) -> usize {
        self.inner.num_points()
    }

    /// The grid keys, in the order the grid varies them (sorted; the last varies fastest).
    #[getter]
    fn grid_keys(&self) -> Vec<String> {
        self.inner.grid.keys().cloned().collect()
    }

    /// Names of the gait ladder, slowest first (the ladder index of the tables).
    /// Friction ratio |F_X| / F_Y above which a row of the tables is marked invalid
    /// (dimensionless; the file's top-level `friction_threshold`, default 1.0).
    #[getter]
    fn friction_threshold(&self) -> f64 {
        self.inner.friction_threshold
    }

    #[getter]
    fn gait_names(&self) -> Vec<String> {
        self.inner.base.gaits.names().map(String::from).collect()
    }

    /// Every task, in the sweep's fixed order: per grid point the transition map
    /// (`{"kind": "transition", "point": p}`), then the cost table's steady runs
    /// (`{"kind": "cost", "point": p, "gait": g, "speed": s}`, ladder and speed indices).
    fn tasks<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyList>> {
        let l = PyList::empty(py);
        for t in self.inner.tasks() {
            l.append(serde_to_py(py, &t)?)?;
        }
        Ok(l)
    }

    /// Runs one task (a dict of `tasks()`) with the GIL released; returns its result as
    /// exact JSON text (what `SweepResult.assemble` takes).
    fn run_task(&self, py: Python<'_>, task: &Bound<'_, PyAny>) -> Result<String> {
        let t = self.task_of(task)?;
        let sweep = Arc::clone(&self.inner);
        py.detach(move || run_all(&sweep, &[t]))
            .map(|mut v| v.pop().unwrap_or_default())
    }

    /// Runs several tasks one after the other with the GIL released; returns their results
    /// as JSON texts, in the same order.
    fn run_tasks(&self, py: Python<'_>, tasks: &Bound<'_, PyAny>) -> Result<Vec<String>> {
        let mut ts = Vec::new();
        for (i, t) in tasks.try_iter()?.enumerate() {
            ts.push(self.task_of(&t?).map_err(|e| match e {
                Error::Type { message, .. } => Error::type_error(format!("tasks[{i}]"), message),
                other => other,
            })?);
        }
        let sweep = Arc::clone(&self.inner);
        py.detach(move || run_all(&sweep, &ts))
    }

    /// Grid point `index`'s values as a dict `{key: value}` (empty for no grid).
    fn point<'py>(&self, py: Python<'py>, index: usize) -> Result<Bound<'py, PyAny>> {
        let p = self.inner.point(index)?;
        Ok(json_to_py(
            py,
            &Value::Object(p.values.into_iter().collect()),
        )?)
    }

    /// The validated parameters at grid point `index`.
    fn point_params(&self, index: usize) -> Result<PyParams> {
        PyParams::new_checked(self.inner.point(index)?.params)
    }

    /// The definition as pretty JSON; `Sweep.from_json(s.to_json()) == s`.
    fn to_json(&self) -> String {
        self.inner.to_json_string()
    }

    /// The definition as a dict of the file schema, every default filled in.
    fn to_dict<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        serde_to_py(py, &*self.inner)
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PySweep>()
            .map(|o| o.get().inner == self.inner)
            .unwrap_or(false)
    }

    fn __repr__(&self) -> String {
        let s = &self.inner;
        let mut exps = Vec::new();
        if s.transition_map.is_some() {
            exps.push("transition_map");
        }
        if s.cost_table.is_some() {
            exps.push("cost_table");
        }
        format!(
            "Sweep(name={:?}, points={}, tasks={}, grid={:?}, experiments={:?})",
            s.name,
            s.num_points(),
            s.tasks().len(),
            s.grid.keys().collect::<Vec<_>>(),
            exps
        )
    }

    /// Pickling: rebuilt from `to_json()`.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let ctor = slf.get_type().getattr("from_json")?;
        Ok((ctor, (slf.get().to_json(),)))
    }
}

/// The tables of a finished sweep, assembled in Rust from the task results (in any order),
/// so they are the same whoever ran the tasks.
///
/// `transition_map` and `cost_table` are dicts of columns named as in the CLI's CSV files
/// (numbers as numpy arrays, names as lists); `transition_csv()` and `cost_csv()` are
/// those files' exact texts; `write(dir)` writes the CLI's files.
#[pyclass(frozen, name = "SweepResult", module = "quadgait._core")]
pub struct PySweepResult {
    inner: Arc<SweepResult>,
}

/// A grid column: float64 when every value is a number (int64 when all are integers), bool
/// when all are bools, else a list.
fn grid_column<'py>(py: Python<'py>, vals: &[&Value]) -> PyResult<Bound<'py, PyAny>> {
    if !vals.is_empty() && vals.iter().all(|v| v.is_i64()) {
        let c: Vec<i64> = vals.iter().filter_map(|v| v.as_i64()).collect();
        return Ok(PyArray1::from_vec(py, c).into_any());
    }
    if !vals.is_empty() && vals.iter().all(|v| v.is_number()) {
        let c: Vec<f64> = vals
            .iter()
            .map(|v| v.as_f64().unwrap_or(f64::NAN))
            .collect();
        return Ok(PyArray1::from_vec(py, c).into_any());
    }
    if !vals.is_empty() && vals.iter().all(|v| v.is_boolean()) {
        let c: Vec<bool> = vals.iter().map(|v| v.as_bool().unwrap_or(false)).collect();
        return Ok(PyArray1::from_vec(py, c).into_any());
    }
    let l = PyList::empty(py);
    for v in vals {
        l.append(json_to_py(py, v)?)?;
    }
    Ok(l.into_any())
}

impl PySweepResult {
    /// `point` and the grid columns for rows at the given points.
    fn grid_columns<'py>(
        &self,
        py: Python<'py>,
        d: &Bound<'py, PyDict>,
        points: &[usize],
    ) -> PyResult<()> {
        let r = &*self.inner;
        let idx: Vec<i64> = points.iter().map(|&p| p as i64).collect();
        d.set_item("point", PyArray1::from_vec(py, idx))?;
        for (j, key) in r.sweep.grid.keys().enumerate() {
            let vals: Vec<&Value> = points.iter().map(|&p| &r.points[p][j].1).collect();
            d.set_item(key, grid_column(py, &vals)?)?;
        }
        Ok(())
    }

    fn csv(
        &self,
        f: impl FnOnce(&SweepResult, &mut Vec<u8>) -> std::io::Result<()>,
    ) -> Result<String> {
        let mut buf = Vec::new();
        f(&self.inner, &mut buf).map_err(|e| Error::invalid("", format!("cannot format: {e}")))?;
        String::from_utf8(buf).map_err(|e| Error::invalid("", format!("not UTF-8: {e}")))
    }
}

#[pymethods]
impl PySweepResult {
    /// Assembles task results (JSON texts from `Sweep.run_task`/`run_tasks`, in any order)
    /// into the sweep's tables. Raises `SweepError` unless there is exactly one result per
    /// task of `sweep`.
    #[staticmethod]
    fn assemble(py: Python<'_>, sweep: &PySweep, results: &Bound<'_, PyAny>) -> Result<Self> {
        let mut texts: Vec<String> = Vec::new();
        for (i, r) in results.try_iter()?.enumerate() {
            let r = r?;
            texts.push(r.extract().map_err(|_| {
                Error::type_error(
                    format!("results[{i}]"),
                    format!(
                        "results[{i}] must be the JSON text of a task result, got {}",
                        type_name(&r)
                    ),
                )
            })?);
        }
        let s = Arc::clone(&sweep.inner);
        let inner = py.detach(move || -> Result<SweepResult> {
            let parsed = texts
                .iter()
                .map(|t| TaskResult::from_json_str(t))
                .collect::<std::result::Result<Vec<_>, _>>()?;
            Ok(SweepResult::assemble(&s, parsed)?)
        })?;
        Ok(Self {
            inner: Arc::new(inner),
        })
    }

    /// The definition used.
    #[getter]
    fn sweep(&self) -> PySweep {
        PySweep {
            inner: Arc::new(self.inner.sweep.clone()),
        }
    }

    /// The definition as a dict (what sweep.json holds under `sweep`).
    #[getter]
    fn definition<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        serde_to_py(py, &self.inner.sweep)
    }

    /// Grid values of every point, a list of dicts `{key: value}`.
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let l = PyList::empty(py);
        for p in &self.inner.points {
            l.append(json_to_py(py, &Value::Object(p.iter().cloned().collect()))?)?;
        }
        Ok(l)
    }

    /// Names of the gait ladder, slowest first.
    #[getter]
    fn gait_names(&self) -> Vec<String> {
        self.inner
            .sweep
            .base
            .gaits
            .names()
            .map(String::from)
            .collect()
    }

    /// The transition map (None if the sweep has none): one row per grid point and pair of
    /// adjacent rungs, columns as in transition_map.csv: `point` and the grid keys, `lower`,
    /// `upper` (gait names), `up_speed`, `down_speed` (measured speed at the first switch
    /// up / down, m/s, NaN if none), `hysteresis` (m/s), `predicted_up`, `predicted_down`
    /// (docs/MODEL.md section 8, m/s), `switches` (in the whole run), `halted` (why the run stopped
    /// early, or None), `peak_friction` (largest |F_X| / F_Y of the run), `valid` (bool: not
    /// halted, and `peak_friction` at most the sweep's `friction_threshold`).
    #[getter]
    fn transition_map<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let r = &*self.inner;
        if r.sweep.transition_map.is_none() {
            return Ok(None);
        }
        let rows: Vec<_> = r
            .transitions
            .iter()
            .flat_map(|(p, t)| t.rungs.iter().map(move |g| (*p, t, g)))
            .collect();
        let d = PyDict::new(py);
        let points: Vec<usize> = rows.iter().map(|x| x.0).collect();
        self.grid_columns(py, &d, &points)?;
        let names = |f: &dyn Fn(&quadgait_sweep::RungTransition) -> &str| {
            rows.iter().map(|x| f(x.2).to_string()).collect::<Vec<_>>()
        };
        d.set_item("lower", names(&|g| &g.lower_name))?;
        d.set_item("upper", names(&|g| &g.upper_name))?;
        let floats = |f: &dyn Fn(&quadgait_sweep::RungTransition) -> f64| {
            PyArray1::from_vec(py, rows.iter().map(|x| f(x.2)).collect())
        };
        d.set_item("up_speed", floats(&|g| g.up_speed))?;
        d.set_item("down_speed", floats(&|g| g.down_speed))?;
        d.set_item("hysteresis", floats(&|g| g.hysteresis))?;
        d.set_item("predicted_up", floats(&|g| g.predicted_up))?;
        d.set_item("predicted_down", floats(&|g| g.predicted_down))?;
        let sw: Vec<i64> = rows.iter().map(|x| x.1.switches as i64).collect();
        d.set_item("switches", PyArray1::from_vec(py, sw))?;
        let halted: Vec<Option<String>> = rows.iter().map(|x| x.1.halted.clone()).collect();
        d.set_item("halted", halted)?;
        let floats: Vec<f64> = rows.iter().map(|x| x.1.peak_friction).collect();
        d.set_item("peak_friction", PyArray1::from_vec(py, floats))?;
        let valid: Vec<bool> = rows.iter().map(|x| x.1.valid).collect();
        d.set_item("valid", PyArray1::from_vec(py, valid))?;
        Ok(Some(d))
    }

    /// The cost table (None if the sweep has none): one row per grid point, gait and speed,
    /// columns as in cost_table.csv: `point` and the grid keys, `gait` (name), `beta`,
    /// `speed_command`, `mean_speed` (m/s), `model_energy` (eq (1) at the mean speed),
    /// `muscle_hip_per_m`, `muscle_theta_per_m`, `basal_per_m`, `measured_per_m` (J/m),
    /// `cost_of_transport` (dimensionless), `peak_force` (N), `friction_needed`
    /// (|F_X| / F_Y), `fell`, `slipped` (bool; the measured values are NaN then), `valid`
    /// (bool: neither, and `friction_needed` at most the sweep's `friction_threshold`).
    #[getter]
    fn cost_table<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let r = &*self.inner;
        if r.sweep.cost_table.is_none() {
            return Ok(None);
        }
        let d = PyDict::new(py);
        let points: Vec<usize> = r.costs.iter().map(|x| x.0).collect();
        self.grid_columns(py, &d, &points)?;
        let gaits: Vec<String> = r.costs.iter().map(|x| x.1.gait_name.clone()).collect();
        d.set_item("gait", gaits)?;
        let floats = |f: &dyn Fn(&quadgait_sweep::CostResult) -> f64| {
            PyArray1::from_vec(py, r.costs.iter().map(|x| f(&x.1)).collect())
        };
        d.set_item("beta", floats(&|c| c.beta))?;
        d.set_item("speed_command", floats(&|c| c.speed_command))?;
        d.set_item("mean_speed", floats(&|c| c.mean_speed))?;
        d.set_item("model_energy", floats(&|c| c.model_energy))?;
        d.set_item("muscle_hip_per_m", floats(&|c| c.muscle_hip_per_m))?;
        d.set_item("muscle_theta_per_m", floats(&|c| c.muscle_theta_per_m))?;
        d.set_item("basal_per_m", floats(&|c| c.basal_per_m))?;
        d.set_item("measured_per_m", floats(&|c| c.measured_per_m))?;
        d.set_item("cost_of_transport", floats(&|c| c.cost_of_transport))?;
        d.set_item("peak_force", floats(&|c| c.peak_force))?;
        d.set_item("friction_needed", floats(&|c| c.friction_needed))?;
        let fell: Vec<bool> = r.costs.iter().map(|x| x.1.fell).collect();
        d.set_item("fell", PyArray1::from_vec(py, fell))?;
        let slipped: Vec<bool> = r.costs.iter().map(|x| x.1.slipped).collect();
        d.set_item("slipped", PyArray1::from_vec(py, slipped))?;
        let valid: Vec<bool> = r.costs.iter().map(|x| x.1.valid).collect();
        d.set_item("valid", PyArray1::from_vec(py, valid))?;
        Ok(Some(d))
    }

    /// The exact text of the CLI's transition_map.csv (None if the sweep has no transition
    /// map).
    fn transition_csv(&self) -> Result<Option<String>> {
        if self.inner.sweep.transition_map.is_none() {
            return Ok(None);
        }
        self.csv(|r, w| r.transition_csv(w)).map(Some)
    }

    /// The exact text of the CLI's cost_table.csv (None if the sweep has no cost table).
    fn cost_csv(&self) -> Result<Option<String>> {
        if self.inner.sweep.cost_table.is_none() {
            return Ok(None);
        }
        self.csv(|r, w| r.cost_csv(w)).map(Some)
    }

    /// Writes the CLI's files into `dir` (created if needed; each file atomically):
    /// transition_map.csv, cost_table.csv, sweep.json, gait_map.svg, energy_speed.svg (as
    /// the experiments allow). Returns the paths written. GIL released.
    fn write(&self, py: Python<'_>, dir: PathBuf) -> Result<Vec<String>> {
        let r = Arc::clone(&self.inner);
        let files = py.detach(move || -> Result<Vec<PathBuf>> {
            let mut files = r.write_to(&dir)?;
            files.extend(quadgait_figures::sweep_plots::write(&r, &dir)?);
            Ok(files)
        })?;
        Ok(files.iter().map(|p| p.display().to_string()).collect())
    }

    fn __repr__(&self) -> String {
        let r = &*self.inner;
        format!(
            "SweepResult(name={:?}, points={}, transition_rows={}, cost_rows={})",
            r.sweep.name,
            r.points.len(),
            r.transitions.iter().map(|t| t.1.rungs.len()).sum::<usize>(),
            r.costs.len()
        )
    }
}

/// The names of the example sweeps shipped with the package (the repository's `sweeps/`),
/// each usable in place of a path: `sweep("default-map")`.
#[pyfunction]
pub fn sweeps() -> Vec<&'static str> {
    quadgait_sweep::EXAMPLE_SWEEPS
        .iter()
        .map(|(n, _)| *n)
        .collect()
}
