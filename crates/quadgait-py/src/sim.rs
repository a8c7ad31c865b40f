//! `quadgait.Simulator` (the Rust part: `quadgait.Simulator` in Python subclasses it and
//! wraps `_run` into a `RunResult`), `quadgait.State` and `quadgait.StepResult`.

use crate::controller::PyCommand;
use crate::convert::{
    float_arg, from_toml_value, py_to_toml, reduce_to, serde_bits_eq, serde_bits_hash,
    to_toml_value, toml_to_py, type_name,
};
use crate::errors::{Error, Result};
use crate::events::PyEvent;
use crate::params::{PyModel, PyParams};
use crate::profile::PySpeedProfile;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use quadgait_core::{
    step_with_output, ControlOutput, Data, Diagnostics, Event, HaltReason, Model, RunError,
    StepReport, NUM_LEGS,
};
use quadgait_scenario::{EventRecord, Recorder, RunSummary, SpeedProfile, TRACE_COLUMNS};
use serde::{Deserialize, Serialize};

/// Most trace values (rows x columns) one `run` may hold in memory: 2.5e8 floats, 2 GB.
pub const MAX_TRACE_VALUES: u64 = 250_000_000;

/// Steps between two checks for Ctrl-C while the GIL is released.
const SIGNAL_CHECK_STEPS: u64 = 200_000;

/// Names of the gaits of a model's ladder.
pub fn gait_names(model: &Model) -> Vec<String> {
    model.params().gaits.names().map(String::from).collect()
}

fn tuple4<T: Copy>(f: impl Fn(usize) -> T) -> (T, T, T, T) {
    (f(0), f(1), f(2), f(3))
}

// ---------------------------------------------------------------------------------------
// State

/// A snapshot of everything that changes during a run (the core's `Data`), and the
/// simulator's last commanded speed: immutable, so it can be kept, compared and restored
/// (`sim.state = saved` restores the command too) for branching experiments. Two
/// simulators restored to the same state and given the same commands stay bit-identical.
#[pyclass(frozen, name = "State", module = "quadgait._core")]
#[derive(Clone)]
pub struct PyState {
    pub(crate) data: Data,
    /// The simulator's last commanded speed when the snapshot was taken, m/s (`None` for a
    /// state that did not come from a simulator).
    pub(crate) speed_command: Option<f64>,
}

#[pymethods]
impl PyState {
    /// Simulated time, s.
    #[getter]
    fn time(&self) -> f64 {
        self.data.time
    }

    /// Steps taken.
    #[getter]
    fn steps(&self) -> u64 {
        self.data.steps
    }

    /// Trunk pose (X, Y, psi): m, m, rad (psi from the downward vertical, pi/2 level).
    #[getter]
    fn position(&self) -> (f64, f64, f64) {
        let p = self.data.plant.position;
        (p[0], p[1], p[2])
    }

    /// Trunk velocity (Xdot, Ydot, psidot): m/s, m/s, rad/s.
    #[getter]
    fn velocity(&self) -> (f64, f64, f64) {
        let v = self.data.plant.velocity;
        (v[0], v[1], v[2])
    }

    /// Ladder index of the current gait.
    #[getter]
    fn gait(&self) -> usize {
        self.data.gait().index()
    }

    /// Oscillator phases (LF, RF, LH, RH), rad in [0, 2 pi).
    #[getter]
    fn phase(&self) -> (f64, f64, f64, f64) {
        tuple4(|i| self.data.controller.cpg().phase[i])
    }

    /// Phase-difference target D1 (right minus left), rad.
    #[getter]
    fn d1(&self) -> f64 {
        self.data.controller.cpg().d1
    }

    /// Phase-difference target D2 (fore minus ipsilateral hind), rad.
    #[getter]
    fn d2(&self) -> f64 {
        self.data.controller.cpg().d2
    }

    /// Steps still to come before the switching rule may switch again (the dwell after a
    /// switch, counted in steps: there is one clock, `steps * dt`).
    #[getter]
    fn dwell_steps(&self) -> u64 {
        self.data.controller.dwell_steps()
    }

    /// Leg angles theta (LF, RF, LH, RH), rad from the downward vertical, positive with the
    /// foot behind the hip.
    #[getter]
    fn theta(&self) -> (f64, f64, f64, f64) {
        tuple4(|i| self.data.plant.legs[i].theta)
    }

    /// Leg lengths r (hip to foot), m.
    #[getter]
    fn length(&self) -> (f64, f64, f64, f64) {
        tuple4(|i| self.data.plant.legs[i].length)
    }

    /// Foot positions along X of the stance legs, m (stale for swing legs).
    #[getter]
    fn foot_x(&self) -> (f64, f64, f64, f64) {
        tuple4(|i| self.data.plant.legs[i].foot_x)
    }

    /// Whether each foot is on the ground.
    #[getter]
    fn contact(&self) -> (bool, bool, bool, bool) {
        tuple4(|i| self.data.plant.legs[i].contact)
    }

    /// The energy integrals since the start (J; distance m, time s) as a dict.
    #[getter]
    fn energy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(toml_to_py(py, &to_toml_value(&self.data.energy)?)?)
    }

    /// Why the run stopped, or None while it runs.
    #[getter]
    fn halted(&self) -> Option<String> {
        self.data.halted.map(|h| h.to_string())
    }

    /// What a controller observes in this state (`Observation`).
    fn observation(&self) -> crate::controller::PyObservation {
        crate::controller::PyObservation {
            inner: self.data.plant.observe(),
        }
    }

    /// The simulator's last commanded speed when the snapshot was taken, m/s (None for a
    /// state built otherwise); restoring the state restores it.
    #[getter]
    fn speed_command(&self) -> Option<f64> {
        self.speed_command
    }

    /// The state as a nested dict (round-trips through `State.from_dict`), the commanded
    /// speed under `speed_command` when there is one.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let d = toml_to_py(py, &to_toml_value(&self.data)?)?;
        if let Some(v) = self.speed_command {
            d.set_item("speed_command", v)?;
        }
        Ok(d)
    }

    /// A state from `to_dict()` output. What needs no model is checked here (the step
    /// count, a halt naming a leg of the body); the rest when it is given to a simulator.
    #[classmethod]
    fn from_dict(_cls: &Bound<'_, pyo3::types::PyType>, d: &Bound<'_, PyAny>) -> Result<Self> {
        let mut value = py_to_toml(d, "state")?;
        let speed_command = match value.as_table_mut().and_then(|t| t.remove("speed_command")) {
            Some(v) => Some(speed_value(
                &toml_to_py(d.py(), &v)?,
                "state.speed_command",
            )?),
            None => None,
        };
        let data: Data = from_toml_value(value, "state")?;
        data.validate_fields().map_err(|e| {
            let field = format!("state.{}", e.path());
            Error::value(field.clone(), e.value, format!("state.{e}"))
        })?;
        Ok(Self {
            data,
            speed_command,
        })
    }

    /// The same state (states are immutable).
    fn copy(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __copy__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __deepcopy__<'py>(slf: PyRef<'py, Self>, _memo: &Bound<'py, PyAny>) -> PyRef<'py, Self> {
        slf
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyAny>,))> {
        let ctor = slf.get_type().getattr("from_dict")?;
        Ok((ctor, (slf.get().to_dict(slf.py())?,)))
    }

    /// Bit-for-bit equality of every state value (NaN equals NaN, 0.0 differs from -0.0).
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyState>()
            .map(|o| {
                let o = o.get();
                serde_bits_eq(&o.data, &self.data)
                    && o.speed_command.map(f64::to_bits) == self.speed_command.map(f64::to_bits)
            })
            .unwrap_or(false)
    }

    /// A hash of the values' bits, consistent with `==`.
    fn __hash__(&self) -> Result<u64> {
        let speed = self.speed_command.map_or(u64::MAX, f64::to_bits);
        Ok(
            serde_bits_hash(&self.data)?
                ^ speed.rotate_left(29).wrapping_mul(0x9E37_79B9_7F4A_7C15),
        )
    }

    fn __repr__(&self) -> String {
        let p = self.data.plant.position;
        format!(
            "State(time={}, gait={}, X={}, Y={}, psi={}, halted={:?})",
            self.data.time,
            self.data.gait().index(),
            p[0],
            p[1],
            p[2],
            self.data.halted.map(|h| h.to_string())
        )
    }
}

/// Checks that `data` can be stepped with `model`: the core's [`Data::validate`], its
/// field named under `state.` as Python users address it.
pub(crate) fn check_state(model: &Model, data: &Data) -> Result<()> {
    data.validate(model).map_err(|e| {
        let field = format!("state.{}", e.path());
        Error::value(field.clone(), e.value, format!("state.{e}"))
    })
}

// ---------------------------------------------------------------------------------------
// StepResult

/// What one `Simulator.step` reports: the step's diagnostics, its events and the
/// controller's `command` that drove the plant. Immutable and hashable; `==` compares
/// every value by its bits (NaN equals NaN); pickles and copies.
#[pyclass(frozen, name = "StepResult", module = "quadgait._core")]
pub struct PyStepResult {
    d: Diagnostics,
    events: Vec<EventRecord>,
    out: ControlOutput,
    names: std::sync::Arc<[String]>,
}

/// An event record as `StepResult` pickles it.
#[derive(Serialize, Deserialize)]
struct EventState {
    time: f64,
    step: u64,
    speed_command: f64,
    event: Event,
}

/// Everything a `StepResult` holds, as it pickles and compares.
#[derive(Serialize, Deserialize)]
struct StepResultState {
    diagnostics: Diagnostics,
    events: Vec<EventState>,
    output: ControlOutput,
    names: Vec<String>,
}

impl PyStepResult {
    fn state(&self) -> StepResultState {
        StepResultState {
            diagnostics: self.d,
            events: self
                .events
                .iter()
                .map(|e| EventState {
                    time: e.time,
                    step: e.step,
                    speed_command: e.speed_command,
                    event: e.event,
                })
                .collect(),
            output: self.out,
            names: self.names.to_vec(),
        }
    }
}

#[pymethods]
impl PyStepResult {
    /// Time at the end of the step, s.
    #[getter]
    fn time(&self) -> f64 {
        self.d.time
    }

    /// Commanded forward speed, m/s.
    #[getter]
    fn speed_command(&self) -> f64 {
        self.d.speed_command
    }

    /// Speed the switching rule read, m/s.
    #[getter]
    fn speed_read(&self) -> f64 {
        self.d.speed_read
    }

    /// Eq (1) at that speed in the gait in force during the step, J/m.
    #[getter]
    fn energy(&self) -> f64 {
        self.d.energy
    }

    /// Eq (15) amplitude at that speed, rad.
    #[getter]
    fn amplitude(&self) -> f64 {
        self.d.amplitude
    }

    /// Ladder index of the gait after the step.
    #[getter]
    fn gait(&self) -> usize {
        self.d.gait.index()
    }

    /// Name of the gait after the step.
    #[getter]
    fn gait_name(&self) -> String {
        self.names
            .get(self.d.gait.index())
            .cloned()
            .unwrap_or_default()
    }

    /// Legs (LF, RF, LH, RH) in contact at the start of the step.
    #[getter]
    fn contact(&self) -> (bool, bool, bool, bool) {
        tuple4(|i| self.d.legs[i].contact)
    }

    /// Legs in contact and producing force (kept by the unilateral active set).
    #[getter]
    fn active(&self) -> (bool, bool, bool, bool) {
        tuple4(|i| self.d.legs[i].active)
    }

    /// Actuator efforts per leg, 4 tuples (T_h, T_k, T_a): N m, N, N m.
    #[getter]
    fn tau(&self) -> [(f64, f64, f64); NUM_LEGS] {
        core_array(|i| {
            let t = self.d.legs[i].tau;
            (t[0], t[1], t[2])
        })
    }

    /// Ground reaction per leg, 4 tuples (F_X, F_Y), N.
    #[getter]
    fn force(&self) -> [(f64, f64); NUM_LEGS] {
        core_array(|i| {
            let f = self.d.legs[i].force;
            (f[0], f[1])
        })
    }

    /// Friction ratio |F_X| / F_Y each leg needs not to slip (0 without vertical force).
    #[getter]
    fn friction_ratio(&self) -> (f64, f64, f64, f64) {
        tuple4(|i| self.d.legs[i].friction_ratio)
    }

    /// Hip targets theta_d after the step, rad.
    #[getter]
    fn hip_target(&self) -> (f64, f64, f64, f64) {
        tuple4(|i| self.d.legs[i].hip_target)
    }

    /// The events of the step (`Event` list).
    #[getter]
    fn events(&self) -> Vec<PyEvent> {
        self.events
            .iter()
            .map(|e| PyEvent::new(e, &self.names))
            .collect()
    }

    /// The gait switch of the step as an `Event`, or None.
    #[getter]
    fn switch(&self) -> Option<PyEvent> {
        self.events
            .iter()
            .find(|e| matches!(e.event, Event::Switch(_)))
            .map(|e| PyEvent::new(e, &self.names))
    }

    /// Why the run stopped in this step, or None.
    #[getter]
    fn halted(&self) -> Option<String> {
        self.events.iter().find_map(|e| match e.event {
            Event::Halt(h) => Some(h.to_string()),
            _ => None,
        })
    }

    /// True if the step ended in a fall.
    #[getter]
    fn fell(&self) -> bool {
        self.events
            .iter()
            .any(|e| matches!(e.event, Event::Halt(h) if h.is_fall()))
    }

    /// The controller's output of the step: the actuator command that drove the plant
    /// (hip targets, contact schedule, efforts) and its telemetry (`Command`). Giving
    /// these commands to a `Plant` from the same start reproduces the run bit for bit.
    #[getter]
    fn command(&self) -> PyCommand {
        PyCommand {
            command: self.out.command,
            telemetry: Some(self.out.telemetry),
            names: self.names.clone(),
        }
    }

    /// Bit-for-bit equality of every value (NaN equals NaN, 0.0 differs from -0.0).
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyStepResult>()
            .map(|o| serde_bits_eq(&o.get().state(), &self.state()))
            .unwrap_or(false)
    }

    /// A hash of the values' bits, consistent with `==`.
    fn __hash__(&self) -> Result<u64> {
        serde_bits_hash(&self.state())
    }

    fn __copy__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __deepcopy__<'py>(slf: PyRef<'py, Self>, _memo: &Bound<'py, PyAny>) -> PyRef<'py, Self> {
        slf
    }

    /// Pickling: rebuilt by `StepResult._from_state` from its serde dict.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyAny>,))> {
        reduce_to(slf.as_any(), "_from_state", &slf.get().state())
    }

    /// The step result from the dict `__reduce__` makes (for pickle).
    #[staticmethod]
    fn _from_state(state: &Bound<'_, PyAny>) -> Result<Self> {
        if !state.is_instance_of::<PyDict>() {
            return Err(Error::type_error(
                "step_result",
                format!("step result state must be a dict, got {}", type_name(state)),
            ));
        }
        let s: StepResultState = from_toml_value(py_to_toml(state, "step_result")?, "step_result")?;
        Ok(Self {
            d: s.diagnostics,
            events: s
                .events
                .into_iter()
                .map(|e| EventRecord {
                    time: e.time,
                    step: e.step,
                    speed_command: e.speed_command,
                    event: e.event,
                })
                .collect(),
            out: s.output,
            names: s.names.into(),
        })
    }

    /// Every value as a dict (per-leg values as lists of four).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let d = PyDict::new(py);
        d.set_item("time", self.time())?;
        d.set_item("speed_command", self.speed_command())?;
        d.set_item("speed_read", self.speed_read())?;
        d.set_item("energy", self.energy())?;
        d.set_item("amplitude", self.amplitude())?;
        d.set_item("gait", self.gait())?;
        d.set_item("gait_name", self.gait_name())?;
        d.set_item("contact", self.contact())?;
        d.set_item("active", self.active())?;
        d.set_item("tau", self.tau())?;
        d.set_item("force", self.force())?;
        d.set_item("friction_ratio", self.friction_ratio())?;
        d.set_item("hip_target", self.hip_target())?;
        let ev = PyList::empty(py);
        for e in self.events() {
            ev.append(e.to_dict(py)?)?;
        }
        d.set_item("events", ev)?;
        d.set_item("halted", self.halted())?;
        Ok(d.into_any())
    }

    fn __repr__(&self) -> String {
        format!(
            "StepResult(time={:?}, gait='{}', speed_read={:?}, energy={:?}, events={})",
            self.d.time,
            self.gait_name(),
            self.d.speed_read,
            self.d.energy,
            self.events.len()
        )
    }
}

fn core_array<T: Copy + Default>(f: impl Fn(usize) -> T) -> [T; NUM_LEGS] {
    let mut a = [T::default(); NUM_LEGS];
    for (i, x) in a.iter_mut().enumerate() {
        *x = f(i);
    }
    a
}

// ---------------------------------------------------------------------------------------
// Run summary

/// The summary of one `Simulator.run`: the one run summary of every front end, with the
/// parameters beside it (a simulator run has no scenario that would hold them).
#[derive(Serialize)]
struct SimulatorRunSummary<'a> {
    #[serde(flatten)]
    run: &'a RunSummary,
    params: &'a quadgait_core::Params,
}

/// A serde value as a Python object, through JSON semantics (None for null; non-finite
/// floats, which JSON cannot hold, become None as in summary.json).
pub fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value as J;
    Ok(match v {
        J::Null => py.None().into_bound(py),
        J::Bool(b) => pyo3::types::PyBool::new(py, *b).to_owned().into_any(),
        J::Number(n) => {
            if let Some(i) = n.as_i64() {
                i.into_pyobject(py)?.into_any()
            } else if let Some(u) = n.as_u64() {
                u.into_pyobject(py)?.into_any()
            } else {
                n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any()
            }
        }
        J::String(s) => pyo3::types::PyString::new(py, s).into_any(),
        J::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(json_to_py(py, x)?)?;
            }
            l.into_any()
        }
        J::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// A serializable value as a Python object (see [`json_to_py`]).
pub fn serde_to_py<'py, T: Serialize>(py: Python<'py>, v: &T) -> Result<Bound<'py, PyAny>> {
    let j = serde_json::to_value(v)
        .map_err(|e| Error::invalid("", format!("cannot serialize: {e}")))?;
    Ok(json_to_py(py, &j)?)
}

// ---------------------------------------------------------------------------------------
// Simulator

/// A speed command evaluated without Python (so the GIL can be released).
enum RustSpeed {
    /// A number, m/s.
    Constant(f64),
    /// A profile evaluated in Rust.
    Profile(SpeedProfile),
}

impl RustSpeed {
    #[inline]
    fn at(&self, t: f64) -> f64 {
        match self {
            Self::Constant(v) => *v,
            Self::Profile(p) => p.at(t),
        }
    }
}

/// Where the speed command of a run comes from.
enum Speed<'py> {
    /// No Python involved.
    Rust(RustSpeed),
    /// A Python callable of time (s) returning m/s.
    Callable(Bound<'py, PyAny>),
}

/// The model of Ito, Yuasa & Ito (1996) stepping in Rust: trunk, legs, CPG, trunk control
/// and the energy-based gait switching rule.
///
/// `Simulator(params=None, gait="walk", speed=1.0, *, strict=False)` starts in the steady
/// state of `gait` (a name or a ladder index) at `speed` (m/s), with `params` (a `Params`;
/// None for the defaults of docs/MODEL.md section 10). With `strict=True` a fall raises
/// `SimulationError`; otherwise the step or run result says that it fell.
#[pyclass(subclass, name = "Simulator", module = "quadgait._core")]
pub struct PySimulator {
    model: Model,
    data: Data,
    params: Py<PyParams>,
    names: std::sync::Arc<[String]>,
    initial_gait: usize,
    initial_speed: f64,
    /// Last commanded speed, m/s (the default of `step()` and `run()`).
    speed: f64,
    strict: bool,
}

/// A ladder index from a gait name or an index.
pub(crate) fn gait_index(
    model: &Model,
    gait: &Bound<'_, PyAny>,
    names: &[String],
) -> Result<usize> {
    let list = names.join(", ");
    if let Ok(s) = gait.extract::<String>() {
        return model.params().gaits.index_of(&s).ok_or_else(|| {
            Error::invalid(
                "gait",
                format!("gait must name a gait of the ladder ({list}), got {s:?}"),
            )
        });
    }
    if gait.is_instance_of::<pyo3::types::PyBool>() {
        return Err(Error::type_error(
            "gait",
            "gait must be a gait name or a ladder index, got bool",
        ));
    }
    if let Ok(i) = gait.extract::<i64>() {
        if i >= 0 && (i as usize) < names.len() {
            return Ok(i as usize);
        }
        return Err(Error::value(
            "gait",
            i as f64,
            format!(
                "gait must be an index below {} ({list}), got {i}",
                names.len()
            ),
        ));
    }
    Err(Error::type_error(
        "gait",
        format!(
            "gait must be a gait name or a ladder index, got {}",
            type_name(gait)
        ),
    ))
}

/// A speed in m/s that must lie in [0, MAX_SPEED] (the core's range).
pub(crate) fn speed_value(obj: &Bound<'_, PyAny>, field: &str) -> Result<f64> {
    let v = float_arg(obj, field)?;
    if (0.0..=quadgait_core::MAX_SPEED).contains(&v) {
        Ok(v)
    } else {
        Err(Error::value(
            field,
            v,
            format!(
                "{field} must be a speed in [0, {}] m/s, got {v}",
                quadgait_core::MAX_SPEED
            ),
        ))
    }
}

impl PySimulator {
    fn step_report(&mut self, speed: f64) -> Result<(StepReport, ControlOutput)> {
        let out = step_with_output(&self.model, &mut self.data, speed)?;
        self.speed = speed;
        Ok(out)
    }
}

#[pymethods]
impl PySimulator {
    #[new]
    #[pyo3(signature = (params = None, gait = None, speed = None, *, strict = false))]
    fn py_new(
        py: Python<'_>,
        params: Option<&Bound<'_, PyAny>>,
        gait: Option<&Bound<'_, PyAny>>,
        speed: Option<&Bound<'_, PyAny>>,
        strict: bool,
    ) -> Result<Self> {
        let p = match params {
            None => PyParams::new_checked(quadgait_core::Params::default())?,
            Some(obj) if obj.is_none() => PyParams::new_checked(quadgait_core::Params::default())?,
            Some(obj) => match obj.cast::<PyParams>() {
                Ok(p) => p.get().clone(),
                Err(_) => {
                    return Err(Error::type_error(
                        "params",
                        format!(
                            "params must be a quadgait.Params or None, got {}",
                            type_name(obj)
                        ),
                    ))
                }
            },
        };
        let model = Model::new(p.inner.clone())?;
        let names: std::sync::Arc<[String]> = gait_names(&model).into();
        let g = match gait {
            None => 0,
            Some(obj) if obj.is_none() => 0,
            Some(obj) => gait_index(&model, obj, &names)?,
        };
        let v = match speed {
            None => 1.0,
            Some(obj) if obj.is_none() => 1.0,
            Some(obj) => speed_value(obj, "speed")?,
        };
        let data = Data::new(&model, g, v)?;
        Ok(Self {
            model,
            data,
            params: Py::new(py, p)?,
            names,
            initial_gait: g,
            initial_speed: v,
            speed: v,
            strict,
        })
    }

    /// Advances one step of `params.dt` at commanded speed `speed` (m/s; default: the last
    /// commanded speed) and returns its `StepResult`. A step that falls raises
    /// `SimulationError` if the simulator is strict; stepping a stopped simulator always
    /// raises it (call `reset()` or restore a `state`).
    #[pyo3(signature = (speed = None))]
    fn step(&mut self, speed: Option<&Bound<'_, PyAny>>) -> Result<PyStepResult> {
        let v = match speed {
            None => self.speed,
            Some(obj) => float_arg(obj, "speed")?,
        };
        let (report, out) = self.step_report(v)?;
        if self.strict {
            if let Some(h) = report.halt() {
                return Err(Error::Fell {
                    reason: h,
                    time: self.data.time,
                });
            }
        }
        let (time, step) = (self.data.time, self.data.steps);
        Ok(PyStepResult {
            d: report.diagnostics,
            events: report
                .events
                .iter()
                .map(|e| EventRecord {
                    time,
                    step,
                    speed_command: v,
                    event: *e,
                })
                .collect(),
            out,
            names: self.names.clone(),
        })
    }

    /// Runs `duration` seconds (rounded to whole steps) and returns the raw pieces of a
    /// run result: `(trace, events, summary)`, the trace an `(n, len(TRACE_COLUMNS))`
    /// float64 array whose first row is the state before the run (the one recorder's
    /// rule). `quadgait.Simulator.run` wraps them into a `RunResult`; see there.
    #[pyo3(signature = (duration, speed = None, every = None))]
    fn _run<'py>(
        &mut self,
        py: Python<'py>,
        duration: &Bound<'py, PyAny>,
        speed: Option<&Bound<'py, PyAny>>,
        every: Option<&Bound<'py, PyAny>>,
    ) -> Result<(Bound<'py, PyAny>, Bound<'py, PyList>, Bound<'py, PyAny>)> {
        let duration = float_arg(duration, "duration")?;
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(Error::value(
                "duration",
                duration,
                format!("duration must be a finite time >= 0 s, got {duration}"),
            ));
        }
        let every: i64 = match every {
            None => 1,
            Some(e) if e.is_none() => 1,
            Some(e) if e.is_instance_of::<pyo3::types::PyBool>() => {
                return Err(Error::type_error(
                    "every",
                    "every must be an int >= 1, got bool",
                ));
            }
            Some(e) => e.extract().map_err(|_| {
                Error::type_error(
                    "every",
                    format!("every must be an int >= 1, got {}", type_name(e)),
                )
            })?,
        };
        if every < 1 {
            return Err(Error::value(
                "every",
                every as f64,
                format!("every must be >= 1, got {every}"),
            ));
        }
        let every = every as u64;
        let speed = match speed {
            None => Speed::Rust(RustSpeed::Constant(self.speed)),
            Some(obj) if obj.is_none() => Speed::Rust(RustSpeed::Constant(self.speed)),
            Some(obj) => {
                if let Ok(p) = obj.cast::<PySpeedProfile>() {
                    Speed::Rust(RustSpeed::Profile(p.get().inner.clone()))
                } else if obj.is_callable() {
                    Speed::Callable(obj.clone())
                } else {
                    Speed::Rust(RustSpeed::Constant(speed_value(obj, "speed")?))
                }
            }
        };
        if self.data.halted.is_some() {
            return Err(Error::Step(quadgait_core::StepError::Halted(
                self.data.halted.unwrap_or(HaltReason::NonFinite),
            )));
        }
        let dt = self.model.params().dt;
        let steps = (duration / dt).round();
        let columns = TRACE_COLUMNS as f64;
        // Rows and values as floats first: `steps` may be astronomically large (a tiny dt).
        // The start, a row every `every` steps and the last step (`trace_rows`).
        let rows_f = (steps / every as f64).ceil() + 1.0;
        if !(rows_f * columns <= MAX_TRACE_VALUES as f64) {
            return Err(Error::value(
                "duration",
                duration,
                format!(
                    "duration = {duration} s at dt = {dt} s is {steps:e} steps, whose trace ({rows_f:e} rows of {columns}) would not fit in memory: raise `every` (now {every}) or run in pieces"
                ),
            ));
        }
        let n = steps as u64;
        let mut rec = Recorder::new(&self.model, &self.data, n, Some(every));
        let model = &self.model;
        let data = &mut self.data;
        let last_speed = &mut self.speed;
        // A refused step leaves the state before it: its error is the step's, at that time.
        let step_error = |e: RunError<Error>| match e {
            RunError::Step(s) => Error::Step(s),
            RunError::Speed(e) => e,
        };
        match speed {
            Speed::Callable(f) => {
                quadgait_core::run(
                    model,
                    data,
                    n,
                    |t| {
                        let out = f.call1((t,))?;
                        float_arg(&out, "speed")
                    },
                    |d, r| {
                        *last_speed = r.diagnostics.speed_command;
                        rec.record(model, d, r);
                    },
                )
                .map_err(step_error)?;
            }
            Speed::Rust(sp) => {
                // No Python involved: release the GIL, in chunks so that Ctrl-C still works.
                let mut halt = None;
                while rec.steps_taken(data) < n && halt.is_none() {
                    let chunk = (n - rec.steps_taken(data)).min(SIGNAL_CHECK_STEPS);
                    let rec_ref = &mut rec;
                    let d = &mut *data;
                    let ls = &mut *last_speed;
                    let sp = &sp;
                    halt = py
                        .detach(move || {
                            quadgait_core::run(
                                model,
                                d,
                                chunk,
                                |t| Ok::<f64, Error>(sp.at(t)),
                                |d, r| {
                                    *ls = r.diagnostics.speed_command;
                                    rec_ref.record(model, d, r);
                                },
                            )
                        })
                        .map_err(step_error)?;
                    if rec.steps_taken(data) < n && halt.is_none() {
                        py.check_signals()?;
                    }
                }
            }
        }
        let out = rec.finish(&self.model, &self.data);
        let summary = serde_to_py(
            py,
            &SimulatorRunSummary {
                run: &out.summary,
                params: self.model.params(),
            },
        )?;
        let events = PyList::empty(py);
        for e in &out.events {
            events.append(PyEvent::new(e, &self.names))?;
        }
        let n_rows = out.trace.len();
        let matrix = numpy::ndarray::Array2::from_shape_vec(
            (n_rows, TRACE_COLUMNS),
            out.trace.into_values(),
        )
        .map_err(|e| Error::invalid("", format!("trace shape: {e}")))?;
        let matrix = numpy::IntoPyArray::into_pyarray(matrix, py).into_any();
        Ok((matrix, events, summary))
    }

    /// The current state (a `State` snapshot, with the last commanded speed); assign a
    /// saved one to restore both.
    #[getter]
    fn get_state(&self) -> PyState {
        PyState {
            data: self.data,
            speed_command: Some(self.speed),
        }
    }

    #[setter]
    fn set_state(&mut self, state: &Bound<'_, PyAny>) -> Result<()> {
        let s = state.cast::<PyState>().map_err(|_| {
            Error::type_error(
                "state",
                format!("state must be a quadgait.State, got {}", type_name(state)),
            )
        })?;
        let data = s.get().data;
        check_state(&self.model, &data)?;
        self.data = data;
        if let Some(v) = s.get().speed_command {
            self.speed = v;
        }
        Ok(())
    }

    /// Back to the steady state of `gait` at `speed` (m/s), time 0; by default the gait and
    /// speed the simulator was created with.
    #[pyo3(signature = (gait = None, speed = None))]
    fn reset(
        &mut self,
        gait: Option<&Bound<'_, PyAny>>,
        speed: Option<&Bound<'_, PyAny>>,
    ) -> Result<()> {
        let g = match gait {
            Some(obj) if !obj.is_none() => gait_index(&self.model, obj, &self.names)?,
            _ => self.initial_gait,
        };
        let v = match speed {
            Some(obj) if !obj.is_none() => speed_value(obj, "speed")?,
            _ => self.initial_speed,
        };
        self.data = Data::new(&self.model, g, v)?;
        self.speed = v;
        Ok(())
    }

    /// Makes `self` an exact copy of `other` (parameters, state, initial gait and speed,
    /// last command, strictness). `quadgait.Simulator.copy` builds on it.
    fn _assign(&mut self, py: Python<'_>, other: &Bound<'_, PySimulator>) -> Result<()> {
        // `other` is `self` exactly when it is already (mutably) borrowed here.
        let Ok(o) = other.try_borrow() else {
            return Ok(());
        };
        let copy = o.copy(py)?;
        *self = copy;
        Ok(())
    }

    /// A new simulator with the same parameters and the same state.
    fn copy(&self, py: Python<'_>) -> PyResult<Self> {
        Ok(Self {
            model: self.model.clone(),
            data: self.data,
            params: self.params.clone_ref(py),
            names: self.names.clone(),
            initial_gait: self.initial_gait,
            initial_speed: self.initial_speed,
            speed: self.speed,
            strict: self.strict,
        })
    }

    /// Pickling: rebuilt by `_restore` from the parameters, the state, the initial gait
    /// and speed, the last commanded speed and the strictness (a restored simulator
    /// continues bit for bit like the original); a subclass's instance dict goes along.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>, Bound<'py, PyAny>)> {
        let py = slf.py();
        let ctor = slf.get_type().getattr("_restore")?;
        let me = slf.borrow();
        let args = (
            me.params.clone_ref(py),
            PyState {
                data: me.data,
                speed_command: None,
            },
            me.initial_gait,
            me.initial_speed,
            me.speed,
            me.strict,
        )
            .into_pyobject(py)?;
        let dict = match slf.getattr("__dict__") {
            Ok(d) if d.len().unwrap_or(0) > 0 => d,
            _ => py.None().into_bound(py),
        };
        Ok((ctor, args, dict))
    }

    /// A simulator from the pieces `__reduce__` makes (for pickle).
    #[classmethod]
    #[allow(clippy::too_many_arguments)]
    fn _restore<'py>(
        cls: &Bound<'py, pyo3::types::PyType>,
        params: &Bound<'py, PyAny>,
        state: &Bound<'py, PyAny>,
        initial_gait: &Bound<'py, PyAny>,
        initial_speed: &Bound<'py, PyAny>,
        speed: &Bound<'py, PyAny>,
        strict: bool,
    ) -> Result<Bound<'py, PyAny>> {
        let py = cls.py();
        let mut built = Self::py_new(
            py,
            Some(params),
            Some(initial_gait),
            Some(initial_speed),
            strict,
        )?;
        built.set_state(state)?;
        built.speed = speed_value(speed, "speed")?;
        // `__new__` without `__init__`: a subclass's own constructor is not called.
        let obj = cls.call_method1("__new__", (cls,))?;
        *obj.cast::<PySimulator>().map_err(PyErr::from)?.borrow_mut() = built;
        Ok(obj)
    }

    /// The parameters (`Params`).
    #[getter]
    fn params(&self, py: Python<'_>) -> Py<PyParams> {
        self.params.clone_ref(py)
    }

    /// Derived constants and closed forms (`Model`).
    #[getter]
    fn model(&self) -> PyModel {
        PyModel {
            model: self.model.clone(),
        }
    }

    /// Simulated time, s.
    #[getter]
    fn time(&self) -> f64 {
        self.data.time
    }

    /// Ladder index of the current gait.
    #[getter]
    fn gait(&self) -> usize {
        self.data.gait().index()
    }

    /// Name of the current gait.
    #[getter]
    fn gait_name(&self) -> String {
        self.names[self.data.gait().index()].clone()
    }

    /// Names of the ladder's gaits, slowest first.
    #[getter]
    fn gait_names<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.names.iter())
    }

    /// The last commanded speed, m/s (the default of `step()` and `run()`).
    #[getter]
    fn get_speed(&self) -> f64 {
        self.speed
    }

    #[setter]
    fn set_speed(&mut self, v: &Bound<'_, PyAny>) -> Result<()> {
        self.speed = speed_value(v, "speed")?;
        Ok(())
    }

    /// Whether a fall raises `SimulationError`.
    #[getter]
    fn strict(&self) -> bool {
        self.strict
    }

    /// Why the simulation stopped, or None while it runs.
    #[getter]
    fn halted(&self) -> Option<String> {
        self.data.halted.map(|h| h.to_string())
    }

    fn __repr__(&self) -> String {
        format!(
            "Simulator(time={}, gait='{}', speed={}, halted={:?})",
            self.data.time,
            self.names[self.data.gait().index()],
            self.speed,
            self.halted()
        )
    }
}
