//! `quadgait.SpeedProfile`: the scenario files' speed profiles (constant, steps, ramps,
//! points), wrapping `quadgait_scenario::SpeedProfile` so that `at(t)` is the very code
//! the CLI runs.

use crate::convert::to_py;
use crate::convert::{from_toml_value, py_to_toml, serde_bits_eq, serde_bits_hash, type_name};
use crate::errors::{Error, Result};
use numpy::{PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyType};
use quadgait_scenario::SpeedProfile;

/// A forward speed command over time, m/s as a function of s, as in a scenario's
/// `[speed]` table. Build one with `SpeedProfile.constant(v)`, `.steps(initial, steps)`,
/// `.ramps(initial, ramps)`, `.points(points)` or `.from_dict(d)`; evaluate it with
/// `at(t)`. Times are the simulator's clock (`sim.time`, s; 0 at its start), in a run
/// that continues an earlier one too: `sim.run(1.0, speed=SpeedProfile.steps(1.0, [(1.5,
/// 2.0)]))` after one second steps at t = 1.5 s, half a second into the call. Before the
/// first step, ramp or point the speed is the initial one, after the last it holds.
#[pyclass(frozen, name = "SpeedProfile", module = "quadgait._core")]
#[derive(Clone)]
pub struct PySpeedProfile {
    pub(crate) inner: SpeedProfile,
}

/// Pairs or dicts to a TOML array of tables with the given keys.
fn rows(v: &Bound<'_, PyAny>, what: &str, keys: &[&str]) -> Result<toml::Value> {
    if v.is_instance_of::<pyo3::types::PyString>() || !v.hasattr("__iter__")? {
        return Err(Error::type_error(
            format!("speed.{what}"),
            format!("speed.{what} must be a list, got {}", type_name(v)),
        ));
    }
    let mut out = Vec::new();
    for (i, item) in v.try_iter()?.enumerate() {
        let item = item?;
        let path = format!("speed.{what}[{i}]");
        if item.is_instance_of::<PyDict>() {
            out.push(py_to_toml(&item, &path)?);
            continue;
        }
        let seq: Vec<Bound<'_, PyAny>> = match item.try_iter() {
            Ok(it) => it.collect::<PyResult<_>>()?,
            Err(_) => {
                return Err(Error::type_error(
                    path.clone(),
                    format!(
                        "{path} must be a ({}) tuple or a dict, got {}",
                        keys.join(", "),
                        type_name(&item)
                    ),
                ))
            }
        };
        if seq.len() != keys.len() {
            return Err(Error::type_error(
                path.clone(),
                format!(
                    "{path} must hold {} values ({}), got {}",
                    keys.len(),
                    keys.join(", "),
                    seq.len()
                ),
            ));
        }
        let mut t = toml::Table::new();
        for (k, x) in keys.iter().zip(&seq) {
            t.insert(k.to_string(), py_to_toml(x, &format!("{path}.{k}"))?);
        }
        out.push(toml::Value::Table(t));
    }
    Ok(toml::Value::Array(out))
}

impl PySpeedProfile {
    /// A validated profile from the `[speed]` table layout.
    fn from_table(t: toml::Table) -> Result<Self> {
        let p: SpeedProfile = from_toml_value(toml::Value::Table(t), "speed")?;
        p.validate().map_err(|e| Error::Value {
            value: None,
            message: e.to_string(),
            field: e.key,
        })?;
        Ok(Self { inner: p })
    }

    fn table(kind: &str) -> toml::Table {
        let mut t = toml::Table::new();
        t.insert("profile".into(), toml::Value::String(kind.into()));
        t
    }
}

#[pymethods]
impl PySpeedProfile {
    /// One speed for the whole run, m/s.
    #[classmethod]
    fn constant(_cls: &Bound<'_, PyType>, value: &Bound<'_, PyAny>) -> Result<Self> {
        let mut t = Self::table("constant");
        t.insert("value".into(), py_to_toml(value, "speed.value")?);
        Self::from_table(t)
    }

    /// `initial` (m/s) until the first step, then each step's speed from its time on;
    /// `steps` is a list of `(time, speed)` pairs (s, m/s) by strictly increasing time.
    #[classmethod]
    fn steps(
        _cls: &Bound<'_, PyType>,
        initial: &Bound<'_, PyAny>,
        steps: &Bound<'_, PyAny>,
    ) -> Result<Self> {
        let mut t = Self::table("steps");
        t.insert("initial".into(), py_to_toml(initial, "speed.initial")?);
        t.insert("steps".into(), rows(steps, "steps", &["time", "speed"])?);
        Self::from_table(t)
    }

    /// `initial` (m/s), then linear ramps holding the speed in between; `ramps` is a list
    /// of `(start, end, speed)` (s, s, m/s reached at `end`), in order, not overlapping.
    #[classmethod]
    fn ramps(
        _cls: &Bound<'_, PyType>,
        initial: &Bound<'_, PyAny>,
        ramps: &Bound<'_, PyAny>,
    ) -> Result<Self> {
        let mut t = Self::table("ramps");
        t.insert("initial".into(), py_to_toml(initial, "speed.initial")?);
        t.insert(
            "ramps".into(),
            rows(ramps, "ramps", &["start", "end", "speed"])?,
        );
        Self::from_table(t)
    }

    /// Piecewise linear through `points`, a list of `(time, speed)` pairs (s, m/s) by
    /// strictly increasing time; constant before the first and after the last.
    #[classmethod]
    fn points(_cls: &Bound<'_, PyType>, points: &Bound<'_, PyAny>) -> Result<Self> {
        let mut t = Self::table("points");
        t.insert("points".into(), rows(points, "points", &["time", "speed"])?);
        Self::from_table(t)
    }

    /// A profile from a scenario's `[speed]` table as a dict, for example
    /// `{"profile": "steps", "initial": 1.0, "steps": [{"time": 2.0, "speed": 3.0}]}`.
    #[classmethod]
    fn from_dict(_cls: &Bound<'_, PyType>, d: &Bound<'_, PyAny>) -> Result<Self> {
        match py_to_toml(d, "speed")? {
            toml::Value::Table(t) => Self::from_table(t),
            _ => Err(Error::type_error(
                "speed",
                format!("speed must be a dict, got {}", type_name(d)),
            )),
        }
    }

    /// The profile as a `[speed]` table dict (round-trips through `from_dict`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(to_py(py, &self.inner)?)
    }

    /// "constant", "steps", "ramps" or "points".
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind()
    }

    /// Largest speed the profile ever commands, m/s.
    #[getter]
    fn max_speed(&self) -> f64 {
        self.inner.max_speed()
    }

    /// The commanded speed at time `t` (s), m/s: a float for a float, an ndarray of the
    /// same shape for an array.
    fn at<'py>(&self, t: &Bound<'py, PyAny>) -> Result<Bound<'py, PyAny>> {
        let py = t.py();
        if !t.hasattr("__len__")? && !t.hasattr("ndim")? {
            let x = crate::convert::float_arg(t, "t")?;
            return Ok(pyo3::types::PyFloat::new(py, self.inner.at(x)).into_any());
        }
        let np = py.import("numpy")?;
        let arr = np.call_method1("asarray", (t, "float64")).map_err(|_| {
            Error::type_error(
                "t",
                format!("t must be a number or an array, got {}", type_name(t)),
            )
        })?;
        let arr = arr
            .cast_into::<PyArrayDyn<f64>>()
            .map_err(|_| Error::type_error("t", "t must be an array of float64"))?;
        let out = arr.readonly().as_array().mapv(|x| self.inner.at(x));
        Ok(numpy::PyArray::from_owned_array(py, out).into_any())
    }

    fn __call__<'py>(&self, t: &Bound<'py, PyAny>) -> Result<Bound<'py, PyAny>> {
        self.at(t)
    }

    fn __repr__(&self) -> String {
        match &self.inner {
            SpeedProfile::Constant { value } => format!("SpeedProfile.constant({value})"),
            SpeedProfile::Steps { initial, steps } => format!(
                "SpeedProfile.steps({initial}, [{}])",
                steps
                    .iter()
                    .map(|s| format!("({}, {})", s.time, s.speed))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            SpeedProfile::Ramps { initial, ramps } => format!(
                "SpeedProfile.ramps({initial}, [{}])",
                ramps
                    .iter()
                    .map(|r| format!("({}, {}, {})", r.start, r.end, r.speed))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            SpeedProfile::Points { points } => format!(
                "SpeedProfile.points([{}])",
                points
                    .iter()
                    .map(|s| format!("({}, {})", s.time, s.speed))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }
    }

    /// Bit-for-bit equality of every value (0.0 differs from -0.0).
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PySpeedProfile>()
            .map(|o| serde_bits_eq(&o.get().inner, &self.inner))
            .unwrap_or(false)
    }

    /// A hash of the values' bits, consistent with `==`.
    fn __hash__(&self) -> Result<u64> {
        serde_bits_hash(&self.inner)
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyAny>,))> {
        let ctor = slf.get_type().getattr("from_dict")?;
        Ok((ctor, (slf.get().to_dict(slf.py())?,)))
    }
}
