//! `quadgait.run_scenario`: a scenario file (or dict) run by `quadgait_scenario::run`, the
//! code under the CLI's `quadgait run`, so both give the same numbers bit for bit.

use crate::convert::{from_toml_value, py_to_toml, type_name};
use crate::errors::{Error, Result};
use crate::events::PyEvent;
use crate::sim::serde_to_py;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use quadgait_scenario::{Plan, Scenario, ScenarioError};

impl From<ScenarioError> for Error {
    fn from(e: ScenarioError) -> Self {
        match e {
            ScenarioError::Read { path, source } => Error::Io {
                path: path.display().to_string(),
                source,
            },
            ScenarioError::Write { path, source } => Error::Io {
                path: path.display().to_string(),
                source,
            },
            other => Error::Scenario {
                field: other.key().unwrap_or("").to_string(),
                message: other.to_string(),
            },
        }
    }
}

/// A validated scenario from a path (str or os.PathLike: TOML, or JSON when it ends in
/// `.json`) or a dict of the same schema.
pub fn load(source: &Bound<'_, PyAny>) -> Result<Scenario> {
    Ok(plan(source)?.into_scenario())
}

/// A scenario (see `load`) validated once into the plan a run steps from.
pub fn plan(source: &Bound<'_, PyAny>) -> Result<Plan> {
    if source.is_instance_of::<PyDict>() {
        // Through a TOML value rather than JSON: NaN and infinities reach the validation
        // and are reported as out of range, naming the key.
        let value = py_to_toml(source, "")?;
        let s: Scenario = from_toml_value(value.clone(), "").map_err(|e| match e {
            Error::Value { field, message, .. } => Error::Scenario { field, message },
            other => other,
        })?;
        // A `preset` key is resolved as in a file (the dict's keys on top of it), once the
        // dict itself has passed (so a wrong type stays a TypeError).
        let s = match s.preset {
            Some(_) => Scenario::from_toml_value(value)?,
            None => s,
        };
        return Ok(Plan::new(s)?);
    }
    let path: std::path::PathBuf = source.extract().map_err(|_| {
        Error::type_error(
            "source",
            format!(
                "run_scenario expects a path (str or os.PathLike), the name of a shipped scenario or a dict, got {}",
                type_name(source)
            ),
        )
    })?;
    // A bare name that is not a file names a shipped scenario (`scenarios()`).
    if !path.exists() && path.components().count() == 1 && path.extension().is_none() {
        let name = path.to_string_lossy();
        return match quadgait_scenario::shipped(&name) {
            Some(s) => Ok(Plan::new(s?)?),
            None => Err(Error::Scenario {
                field: "source".into(),
                message: format!(
                    "\"{name}\" is neither a file nor a shipped scenario ({})",
                    quadgait_scenario::shipped_names().join(", ")
                ),
            }),
        };
    }
    Ok(Plan::from_path(&path)?)
}

/// The names of the scenarios shipped with the package (the repository's `scenarios/`),
/// each usable in place of a path: `run_scenario("walk-to-trot")`.
#[pyfunction]
pub fn scenarios() -> Vec<&'static str> {
    quadgait_scenario::shipped_names()
}

/// Runs a scenario (see `load`) and returns `(trace, events, summary)`, the trace an
/// `(n, len(TRACE_COLUMNS))` float64 array as `Simulator._run` returns it; with
/// `output_dir`, also writes the CLI's files there (trace.csv, events.csv, summary.json,
/// scenario.toml, as the scenario's `[output]` asks).
#[pyfunction]
#[pyo3(signature = (source, output_dir = None))]
pub fn _run_scenario<'py>(
    py: Python<'py>,
    source: &Bound<'py, PyAny>,
    output_dir: Option<std::path::PathBuf>,
) -> Result<(Bound<'py, PyAny>, Bound<'py, PyList>, Bound<'py, PyAny>)> {
    let plan = plan(source)?;
    let out = py.detach(|| -> Result<_> {
        let out = quadgait_scenario::run_plan(&plan)?;
        if let Some(dir) = &output_dir {
            out.write_to(dir)?;
        }
        Ok(out)
    })?;
    let names: Vec<String> = out
        .summary
        .scenario
        .gaits
        .names()
        .map(String::from)
        .collect();
    let summary = serde_to_py(py, &out.summary)?;
    let events = PyList::empty(py);
    for e in &out.events {
        events.append(PyEvent::new(e, &names))?;
    }
    let n_rows = out.trace.len();
    let matrix = numpy::ndarray::Array2::from_shape_vec(
        (n_rows, quadgait_scenario::TRACE_COLUMNS),
        out.trace.into_values(),
    )
    .map_err(|e| Error::invalid("", format!("trace shape: {e}")))?;
    let matrix = numpy::IntoPyArray::into_pyarray(matrix, py).into_any();
    Ok((matrix, events, summary))
}

/// The trace's column table, `quadgait_scenario::COLUMNS` (the one table of the trace.csv
/// header, `RunResult`'s attributes and `to_pandas()`): a list of dicts `{"name", "unit",
/// "kind", "per_leg", "of_step", "description"}` in trace order, `kind` one of `"float"`,
/// `"bool"`, `"int"`. `quadgait.COLUMNS` holds them as named tuples.
#[pyfunction]
pub fn _trace_column_table(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    let list = PyList::empty(py);
    for c in quadgait_scenario::COLUMNS {
        let d = PyDict::new(py);
        d.set_item("name", c.name)?;
        d.set_item("unit", c.unit)?;
        d.set_item("kind", c.kind.as_str())?;
        d.set_item("per_leg", c.per_leg)?;
        d.set_item("of_step", c.of_step)?;
        d.set_item("description", c.description)?;
        list.append(d)?;
    }
    Ok(list)
}

/// A scenario validated and returned as a dict of its full schema (defaults filled in).
#[pyfunction]
pub fn load_scenario<'py>(
    py: Python<'py>,
    source: &Bound<'py, PyAny>,
) -> Result<Bound<'py, PyAny>> {
    let s = load(source)?;
    serde_to_py(py, &s)
}

/// The embedded default scenario (0.5 -> 12 -> 0.5 m/s ramps, 74 s) as a dict.
#[pyfunction]
pub fn default_scenario(py: Python<'_>) -> Result<Bound<'_, PyAny>> {
    serde_to_py(py, &Scenario::default_ramp())
}

/// The paper's experiments (Figs. 9-13), read from the scenario files embedded in the
/// extension (`scenarios/*.toml`, [`quadgait_scenario::PAPER_EXPERIMENTS`]), in figure
/// order: a list of dicts `{"name", "figure", "switches_to", "scenario"}`, `switches_to`
/// the gait the rule should switch to (None for a steady run) and `scenario` the file as
/// a dict of its full schema (as `load_scenario` returns it).
#[pyfunction]
pub fn paper_experiments(py: Python<'_>) -> Result<Bound<'_, PyList>> {
    let list = PyList::empty(py);
    for e in &quadgait_scenario::PAPER_EXPERIMENTS {
        let d = PyDict::new(py);
        d.set_item("name", e.name)?;
        d.set_item("figure", e.figure)?;
        d.set_item("switches_to", e.switches_to)?;
        d.set_item("scenario", serde_to_py(py, &e.scenario()?)?)?;
        list.append(d)?;
    }
    Ok(list)
}
