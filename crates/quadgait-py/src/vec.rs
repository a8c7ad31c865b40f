//! `quadgait.VecSimulator`: n simulations stepped in lockstep in Rust ([`crate::batch`]),
//! over the cores, with the GIL released; whole arrays in and out, no per-member Python
//! objects. Also the array arguments the batch classes share.

use crate::batch::{self, Member, Outcome, OBSERVATION, OBS_SIZE};
use crate::convert::{float_arg, type_name};
use crate::errors::{Error, Result};
use crate::params::PyParams;
use crate::profile::PySpeedProfile;
use crate::sim::{gait_index, gait_names};
use crate::state::{check_state, check_vector_state, PyState};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use quadgait_core::{GaitChoice, Model, Params};
use quadgait_scenario::SpeedProfile;

/// Steps between two checks for Ctrl-C in `run` (members times steps).
const SIGNAL_CHECK_WORK: u64 = 2_000_000;

/// `n` floats from `obj`: a number (the same for every member) or a 1-D array-like of `n`
/// numbers. `field` names the argument in errors.
pub(crate) fn floats_arg(obj: &Bound<'_, PyAny>, field: &str, n: usize) -> Result<Vec<f64>> {
    if let Ok(a) = obj.cast::<PyArray1<f64>>() {
        if let Ok(r) = a.try_readonly() {
            if let Ok(s) = r.as_slice() {
                return check_len(s.to_vec(), field, n);
            }
        }
    }
    if obj.is_instance_of::<pyo3::types::PyFloat>() || obj.is_instance_of::<pyo3::types::PyInt>() {
        return Ok(vec![float_arg(obj, field)?; n]);
    }
    if obj.is_instance_of::<pyo3::types::PyString>() || obj.is_none() {
        return Err(Error::type_error(
            field,
            format!(
                "{field} must be a number or an array of {n} numbers, got {}",
                type_name(obj)
            ),
        ));
    }
    let py = obj.py();
    let np = py.import("numpy")?;
    let arr = np
        .call_method1("asarray", (obj, np.getattr("float64")?))
        .map_err(|_| {
            Error::type_error(
                field,
                format!(
                    "{field} must be a number or an array of {n} numbers, got {}",
                    type_name(obj)
                ),
            )
        })?;
    let ndim: usize = arr.getattr("ndim")?.extract()?;
    if ndim == 0 {
        return Ok(vec![arr.extract::<f64>()?; n]);
    }
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    // (n, 1): a column, as a batch of one-element Box actions comes.
    let flat = if ndim == 2 && shape[1] == 1 {
        arr.call_method0("ravel")?
    } else if ndim == 1 {
        arr
    } else {
        return Err(Error::invalid(
            field,
            format!("{field} must have shape ({n},), got {shape:?}"),
        ));
    };
    // Read through numpy's buffer, not element by element.
    let flat = flat.call_method1("astype", (np.getattr("float64")?,))?;
    let a = flat.cast::<PyArray1<f64>>().map_err(PyErr::from)?;
    let v = a
        .to_vec()
        .map_err(|e| Error::invalid(field, e.to_string()))?;
    check_len(v, field, n)
}

fn check_len(v: Vec<f64>, field: &str, n: usize) -> Result<Vec<f64>> {
    if v.len() == n {
        Ok(v)
    } else {
        Err(Error::invalid(
            field,
            format!("{field} must have shape ({n},), got ({},)", v.len()),
        ))
    }
}

/// Speeds in [0, MAX_SPEED] m/s, the i-th named `field[i]` in errors.
pub(crate) fn check_speeds(v: &[f64], field: &str) -> Result<()> {
    for (i, &s) in v.iter().enumerate() {
        if !(0.0..=quadgait_core::MAX_SPEED).contains(&s) {
            return Err(Error::value(
                format!("{field}[{i}]"),
                s,
                format!(
                    "{field}[{i}] must be in [0, {}] m/s, got {s}",
                    quadgait_core::MAX_SPEED
                ),
            ));
        }
    }
    Ok(())
}

/// The models of a batch of `n`: from one `Params`, a list of `n`, or None (defaults).
pub(crate) fn batch_models(
    params: Option<&Bound<'_, PyAny>>,
    n: usize,
    cls: &str,
) -> Result<Vec<Model>> {
    let one = |p: Params| -> Result<Model> { Ok(Model::new(PyParams::new_checked(p)?.inner)?) };
    match params {
        Some(obj) if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() => {
            let len = obj.len()?;
            if len != n {
                return Err(Error::invalid(
                    "params",
                    format!("params must be one Params or a list of n = {n}, got a list of {len}"),
                ));
            }
            let mut models = Vec::with_capacity(n);
            for (i, p) in obj.try_iter()?.enumerate() {
                let p = p?;
                let inner = crate::params::params_arg(Some(&p), cls).map_err(|e| match e {
                    Error::Type { message, .. } => Error::Type {
                        field: format!("params[{i}]"),
                        message: format!("params[{i}]: {message}"),
                    },
                    other => other,
                })?;
                models.push(one(inner)?);
            }
            Ok(models)
        }
        _ => {
            let m = one(crate::params::params_arg(params, cls)?)?;
            Ok(vec![m; n])
        }
    }
}

/// The batch size argument: an int >= 1.
pub(crate) fn size_arg(n: &Bound<'_, PyAny>, field: &str) -> Result<usize> {
    if n.is_instance_of::<pyo3::types::PyBool>() {
        return Err(Error::type_error(
            field,
            format!("{field} must be an int >= 1, got bool"),
        ));
    }
    let v: i64 = n.extract().map_err(|_| {
        Error::type_error(
            field,
            format!("{field} must be an int >= 1, got {}", type_name(n)),
        )
    })?;
    if v < 1 {
        return Err(Error::value(
            field,
            v as f64,
            format!("{field} must be >= 1, got {v}"),
        ));
    }
    if v > 1 << 24 {
        return Err(Error::value(
            field,
            v as f64,
            format!("{field} must be at most {}, got {v}", 1 << 24),
        ));
    }
    Ok(v as usize)
}

/// The observation layout as a tuple of `(name, unit, description)`.
pub(crate) fn observation_tuple(py: Python<'_>) -> PyResult<Bound<'_, PyTuple>> {
    PyTuple::new(py, OBSERVATION.iter().map(|&(n, u, d)| (n, u, d)))
}

/// n simulations of the model stepped in lockstep in Rust, spread over the cores, with the
/// GIL released.
///
/// `VecSimulator(n, params=None, gait="walk", speed=1.0, *, autoreset=False)`: `params`
/// one `Params` for all or a list of `n`; `gait` a name or ladder index, or a list of `n`;
/// `speed` (m/s) a number or an array of `n`. Member `i` goes through the same states, bit
/// for bit, as a `Simulator` started alike and given the same speeds. A member that halts
/// (falls, slips, diverges) stops, and the others go on; with `autoreset=True` it starts
/// again from its start at the end of the step it halted in (`halted` says which did).
#[pyclass(subclass, name = "VecSimulator", module = "quadgait._core")]
pub struct PyVecSimulator {
    members: Vec<Member>,
    outcomes: Vec<Outcome>,
    names: Vec<Vec<String>>,
    autoreset: bool,
}

/// What one batch step hands back: the arrays of `VecSimulator.step`.
type StepArrays<'py> = (
    Bound<'py, PyAny>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<bool>>,
);

impl PyVecSimulator {
    fn arrays<'py>(&self, py: Python<'py>) -> Result<StepArrays<'py>> {
        let n = self.members.len();
        let mut obs = Vec::with_capacity(n * OBS_SIZE);
        for o in &self.outcomes {
            obs.extend_from_slice(&o.obs);
        }
        let obs = Array2::from_shape_vec((n, OBS_SIZE), obs)
            .map_err(|e| Error::invalid("", format!("observation shape: {e}")))?
            .into_pyarray(py)
            .into_any();
        let rate = PyArray1::from_iter(py, self.outcomes.iter().map(|o| o.obs[13]));
        let dist = PyArray1::from_iter(py, self.outcomes.iter().map(|o| o.distance));
        let gait = PyArray1::from_iter(py, self.outcomes.iter().map(|o| o.obs[11] as i64));
        let halted = PyArray1::from_iter(py, self.outcomes.iter().map(|o| o.halt.is_some()));
        Ok((obs, rate, dist, gait, halted))
    }

    fn member(&self, i: &Bound<'_, PyAny>) -> Result<usize> {
        let n = self.members.len();
        let k: i64 = i.extract().map_err(|_| {
            Error::type_error(
                "i",
                format!("i must be a member index, got {}", type_name(i)),
            )
        })?;
        let k = if k < 0 { k + n as i64 } else { k };
        if (0..n as i64).contains(&k) {
            Ok(k as usize)
        } else {
            Err(Error::value(
                "i",
                k as f64,
                format!("i must be a member index in [0, {n}), got {k}"),
            ))
        }
    }

    /// Steps every member once at `speeds` (checked), resetting halted ones when asked.
    fn step_all(&mut self, speeds: &[f64]) {
        let autoreset = self.autoreset;
        batch::for_each(&mut self.members, &mut self.outcomes, |i, m, o| {
            *o = m.step(speeds[i], GaitChoice::EnergyRule, 1);
            if autoreset && o.halt.is_some() {
                m.reset();
                m.observe(&mut o.obs, 0.0, 0.0);
            }
        });
    }
}

#[pymethods]
impl PyVecSimulator {
    #[new]
    #[pyo3(signature = (n, params = None, gait = None, speed = None, *, autoreset = false, **extra))]
    fn py_new(
        n: &Bound<'_, PyAny>,
        params: Option<&Bound<'_, PyAny>>,
        gait: Option<&Bound<'_, PyAny>>,
        speed: Option<&Bound<'_, PyAny>>,
        autoreset: bool,
        extra: Option<&Bound<'_, PyDict>>,
    ) -> Result<Self> {
        crate::params::no_unknown_keywords(
            "VecSimulator",
            extra,
            &["n", "params", "gait", "speed", "autoreset"],
        )?;
        let n = size_arg(n, "n")?;
        let models = batch_models(params, n, "VecSimulator")?;
        let speeds = match speed {
            Some(s) if !s.is_none() => floats_arg(s, "speed", n)?,
            _ => vec![1.0; n],
        };
        check_speeds(&speeds, "speed")?;
        let gaits: Vec<Option<Bound<'_, PyAny>>> = match gait {
            Some(g) if g.is_instance_of::<PyList>() || g.is_instance_of::<PyTuple>() => {
                let len = g.len()?;
                if len != n {
                    return Err(Error::invalid(
                        "gait",
                        format!("gait must be one gait or a list of n = {n}, got a list of {len}"),
                    ));
                }
                g.try_iter()?
                    .map(|x| x.map(Some))
                    .collect::<PyResult<_>>()?
            }
            Some(g) if !g.is_none() => vec![Some(g.clone()); n],
            _ => vec![None; n],
        };
        let mut members = Vec::with_capacity(n);
        let mut names = Vec::with_capacity(n);
        for (i, model) in models.into_iter().enumerate() {
            let nm = gait_names(&model);
            let g = match &gaits[i] {
                Some(obj) => gait_index(&model, obj, &nm)?,
                None => 0,
            };
            members.push(Member::new(model, g, speeds[i])?);
            names.push(nm);
        }
        let mut me = Self {
            outcomes: vec![Outcome::default(); n],
            members,
            names,
            autoreset,
        };
        for (m, o) in me.members.iter().zip(me.outcomes.iter_mut()) {
            m.observe(&mut o.obs, 0.0, 0.0);
            o.distance = m.data.energy.distance;
        }
        Ok(me)
    }

    /// Number of members.
    fn __len__(&self) -> usize {
        self.members.len()
    }

    /// Number of members.
    #[getter]
    fn n(&self) -> usize {
        self.members.len()
    }

    /// Whether a halted member starts again from its start.
    #[getter]
    fn autoreset(&self) -> bool {
        self.autoreset
    }

    /// The slots of an observation row: `(name, unit, description)` tuples, in order.
    #[staticmethod]
    fn observation_layout(py: Python<'_>) -> PyResult<Bound<'_, PyTuple>> {
        observation_tuple(py)
    }

    /// One step of `params.dt` of every member at `speeds` (m/s: a number for all, or an
    /// array of shape (n,); default: each member's last commanded speed). Returns the raw
    /// arrays `(observation (n, k), energy_rate (n,) W, distance (n,) m, gait (n,),
    /// halted (n,) bool)`; `quadgait.VecSimulator.step` names them (`VecStep`). A halted
    /// member is not stepped (its row stays) unless `autoreset`.
    #[pyo3(signature = (speeds = None))]
    fn _step<'py>(
        &mut self,
        py: Python<'py>,
        speeds: Option<&Bound<'py, PyAny>>,
    ) -> Result<StepArrays<'py>> {
        let n = self.members.len();
        let v = match speeds {
            Some(s) if !s.is_none() => floats_arg(s, "speeds", n)?,
            _ => self.members.iter().map(|m| m.speed).collect(),
        };
        check_speeds(&v, "speeds")?;
        py.detach(|| self.step_all(&v));
        self.arrays(py)
    }

    /// `duration` seconds (rounded to whole steps) of every member at `speeds` (a number,
    /// an array of shape (n,), or a `SpeedProfile` of time, the same for all; default:
    /// each member's last speed), in Rust with the GIL released. Returns the arrays of the
    /// last step, as `_step`; nothing is recorded on the way (use `Simulator.run` for a
    /// trace). Halted members stop (or start again, with `autoreset`).
    #[pyo3(signature = (duration, speeds = None))]
    fn _run<'py>(
        &mut self,
        py: Python<'py>,
        duration: &Bound<'py, PyAny>,
        speeds: Option<&Bound<'py, PyAny>>,
    ) -> Result<StepArrays<'py>> {
        let duration = float_arg(duration, "duration")?;
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(Error::value(
                "duration",
                duration,
                format!("duration must be a finite time >= 0 s, got {duration}"),
            ));
        }
        let n = self.members.len();
        let profile: Option<SpeedProfile> = match speeds {
            Some(s) => s
                .cast::<PySpeedProfile>()
                .ok()
                .map(|p| p.get().inner.clone()),
            None => None,
        };
        let constant = match (speeds, &profile) {
            (_, Some(_)) => None,
            (Some(s), None) if !s.is_none() => Some(floats_arg(s, "speeds", n)?),
            _ => Some(self.members.iter().map(|m| m.speed).collect()),
        };
        if let Some(v) = &constant {
            check_speeds(v, "speeds")?;
        }
        let dt = self.members[0].model.params().dt;
        if self
            .members
            .iter()
            .any(|m| m.model.params().dt.to_bits() != dt.to_bits())
        {
            return Err(Error::invalid(
                "duration",
                "run() needs one dt for all members (their params differ in dt); step() them",
            ));
        }
        let steps = (duration / dt).round();
        if !(steps <= quadgait_core::MAX_STEPS as f64) {
            return Err(Error::value(
                "duration",
                duration,
                format!("duration = {duration} s is too many steps at dt = {dt} s"),
            ));
        }
        let steps = steps as u64;
        let per_chunk = (SIGNAL_CHECK_WORK / n as u64).max(1);
        let mut done = 0;
        let mut speeds = constant.unwrap_or_else(|| vec![0.0; n]);
        while done < steps {
            let chunk = (steps - done).min(per_chunk);
            let bad = py.detach(|| {
                for _ in 0..chunk {
                    if let Some(p) = &profile {
                        // Each member's own clock (members reset by autoreset restart at 0).
                        for (s, m) in speeds.iter_mut().zip(&self.members) {
                            *s = p.at(m.data.time);
                        }
                        if let Err(e) = check_speeds(&speeds, "speeds") {
                            return Some(e);
                        }
                    }
                    self.step_all(&speeds);
                }
                None
            });
            if let Some(e) = bad {
                return Err(e);
            }
            done += chunk;
            if done < steps {
                py.check_signals()?;
            }
        }
        self.arrays(py)
    }

    /// Simulated time of each member, s, shape (n,).
    #[getter]
    fn time<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_iter(py, self.members.iter().map(|m| m.data.time))
    }

    /// Ladder index of each member's gait, shape (n,).
    #[getter]
    fn gait<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_iter(
            py,
            self.members.iter().map(|m| m.data.gait().index() as i64),
        )
    }

    /// Whether each member has halted, bool array of shape (n,).
    #[getter]
    fn halted<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_iter(py, self.members.iter().map(|m| m.data.halted.is_some()))
    }

    /// The last commanded speed of each member, m/s, shape (n,).
    #[getter]
    fn speed<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_iter(py, self.members.iter().map(|m| m.speed))
    }

    /// The observation of every member now, shape (n, k) (`observation_layout()`), with
    /// the energy rate of each member's last step.
    fn observation<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        Ok(self.arrays(py)?.0)
    }

    /// Why member `i` stopped, or None while it runs.
    fn halt_reason(&self, i: &Bound<'_, PyAny>) -> Result<Option<String>> {
        let i = self.member(i)?;
        Ok(self.members[i].data.halted.map(|h| h.to_string()))
    }

    /// Name of member `i`'s gait.
    fn gait_name(&self, i: &Bound<'_, PyAny>) -> Result<String> {
        let i = self.member(i)?;
        Ok(self.names[i][self.members[i].data.gait().index()].clone())
    }

    /// Member `i`'s parameters (`Params`).
    fn params(&self, i: &Bound<'_, PyAny>) -> Result<PyParams> {
        let i = self.member(i)?;
        PyParams::new_checked(self.members[i].model.params().clone())
    }

    /// Member `i`'s state as a `Simulator.get_state()` vector (with its last speed).
    fn get_state<'py>(
        &self,
        py: Python<'py>,
        i: &Bound<'py, PyAny>,
    ) -> Result<Bound<'py, PyArray1<f64>>> {
        let i = self.member(i)?;
        let m = &self.members[i];
        Ok(PyArray1::from_vec(
            py,
            crate::state::to_vector(&m.data, Some(m.speed))?,
        ))
    }

    /// Restores member `i` from a `get_state()` vector or a `State` (as
    /// `Simulator.set_state`); a bad one raises `ParamError` and leaves the member as it
    /// was.
    fn set_state(&mut self, i: &Bound<'_, PyAny>, state: &Bound<'_, PyAny>) -> Result<()> {
        let i = self.member(i)?;
        let m = &mut self.members[i];
        if let Ok(s) = state.cast::<PyState>() {
            let s = s.get();
            check_state(&m.model, &s.data)?;
            m.data = s.data;
            if let Some(v) = s.speed_command {
                m.speed = v;
            }
        } else {
            let (data, speed) = crate::state::from_vector(&crate::state::vector_arg(state)?)?;
            check_vector_state(&m.model, &data)?;
            m.data = data;
            if let Some(v) = speed {
                m.speed = v;
            }
        }
        m.observe(&mut self.outcomes[i].obs, 0.0, 0.0);
        self.outcomes[i].halt = m.data.halted;
        self.outcomes[i].distance = m.data.energy.distance;
        Ok(())
    }

    /// Member `i`'s state as a `State`.
    fn state(&self, i: &Bound<'_, PyAny>) -> Result<PyState> {
        let i = self.member(i)?;
        let m = &self.members[i];
        Ok(PyState {
            data: m.data,
            speed_command: Some(m.speed),
        })
    }

    /// Back to the start (the gait and speed each member was created with, time 0): every
    /// member, or member `i` only.
    #[pyo3(signature = (i = None))]
    fn reset(&mut self, i: Option<&Bound<'_, PyAny>>) -> Result<()> {
        let which: Vec<usize> = match i {
            Some(i) if !i.is_none() => vec![self.member(i)?],
            _ => (0..self.members.len()).collect(),
        };
        for k in which {
            let m = &mut self.members[k];
            m.reset();
            let o = &mut self.outcomes[k];
            *o = Outcome::default();
            m.observe(&mut o.obs, 0.0, 0.0);
        }
        Ok(())
    }

    fn __repr__(&self) -> String {
        let halted = self
            .members
            .iter()
            .filter(|m| m.data.halted.is_some())
            .count();
        format!(
            "VecSimulator(n={}, halted={halted}, autoreset={})",
            self.members.len(),
            if self.autoreset { "True" } else { "False" }
        )
    }
}
