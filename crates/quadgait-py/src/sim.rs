//! `quadgait.Simulator` (the Rust part: `quadgait.Simulator` in Python subclasses it and
//! wraps `_run` into a `RunResult`) and `quadgait.StepResult`; `quadgait.State` and the
//! state vector are in [`crate::state`].

use crate::controller::PyCommand;
use crate::convert::{float_arg, type_name};
use crate::errors::{Error, Result};
use crate::events::PyEvent;
use crate::params::{PyModel, PyParams};
use crate::profile::PySpeedProfile;
use crate::state::{check_state, check_vector_state, PyState};
use crate::value::{value_class, Value};
use crate::vec::size_arg;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use quadgait_core::{
    step_into, step_with_output_into, ControlOutput, Data, Diagnostics, Event, HaltReason, Model,
    RunError, StepError, StepReport,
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

/// `Simulator.advance` releases the GIL from this many steps on (about 0.3 us each): for
/// one step the handover would cost more than the step.
const ADVANCE_DETACH_FROM: usize = 64;

// ---------------------------------------------------------------------------------------
// StepResult

/// What one `Simulator.step` reports: the step's diagnostics, its events and the
/// controller's `command` that drove the plant. Per-leg values are read-only arrays in leg
/// order LF, RF, LH, RH. Immutable and hashable; `==` compares every value by its bits
/// (NaN equals NaN); pickles and copies.
#[pyclass(frozen, name = "StepResult", module = "quadgait._core")]
pub struct PyStepResult(Box<StepResultData>);

/// What a `StepResult` holds, behind one pointer: the Python object stays small, so
/// creating one per `step()` moves 8 bytes, not a kilobyte through each of pyo3's layers
/// (six such copies were a fifth of a `step()` call's overhead).
pub struct StepResultData {
    /// The core's report, written in place by the step.
    report: StepReport,
    /// `Data::steps` after the step.
    step: u64,
    out: ControlOutput,
    names: std::sync::Arc<[String]>,
}

impl StepResultData {
    /// The step's diagnostics.
    fn d(&self) -> &Diagnostics {
        &self.report.diagnostics
    }

    /// The step's events as records: each at the step's end time and speed command.
    fn records(&self) -> impl Iterator<Item = EventRecord> + '_ {
        self.report.events.iter().map(|e| EventRecord {
            time: self.report.diagnostics.time,
            step: self.step,
            speed_command: self.report.diagnostics.speed_command,
            event: *e,
        })
    }
}

impl std::ops::Deref for PyStepResult {
    type Target = StepResultData;
    fn deref(&self) -> &StepResultData {
        &self.0
    }
}

/// An event record as `StepResult` pickles it.
#[derive(Serialize, Deserialize)]
pub struct EventState {
    time: f64,
    step: u64,
    speed_command: f64,
    event: Event,
}

/// Everything a `StepResult` holds, as it pickles and compares.
#[derive(Serialize, Deserialize)]
pub struct StepResultState {
    diagnostics: Diagnostics,
    events: Vec<EventState>,
    output: ControlOutput,
    names: Vec<String>,
}

impl Value for PyStepResult {
    type State = StepResultState;
    const NAME: &'static str = "StepResult";
    const REPR: &'static [&'static str] = &[
        "time",
        "gait_name",
        "speed_command",
        "speed_read",
        "energy",
        "halted",
    ];

    fn state(&self) -> StepResultState {
        StepResultState {
            diagnostics: *self.d(),
            events: self
                .records()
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

    fn from_state(s: StepResultState) -> Result<Self> {
        // A step's events all happened at its end: the step's time and speed command.
        let d = s.diagnostics;
        let step = s.events.first().map_or(0, |e| e.step);
        let mut events = quadgait_core::Events::new();
        for e in &s.events {
            let same = e.time.to_bits() == d.time.to_bits()
                && e.speed_command.to_bits() == d.speed_command.to_bits()
                && e.step == step;
            if !same || events.push(e.event).is_err() {
                return Err(Error::invalid(
                    "events",
                    format!(
                        "a StepResult's events must be at most {} events of its own step \
                         (time {}, speed_command {})",
                        quadgait_core::events::MAX_EVENTS,
                        d.time,
                        d.speed_command
                    ),
                ));
            }
        }
        Ok(Self(Box::new(StepResultData {
            report: StepReport {
                diagnostics: d,
                events,
            },
            step,
            out: s.output,
            names: s.names.into(),
        })))
    }
}

impl PyStepResult {
    fn event_objects(&self) -> Vec<PyEvent> {
        self.records()
            .map(|e| PyEvent::new(&e, &self.names))
            .collect()
    }

    fn gait_name_str(&self) -> String {
        self.names
            .get(self.d().gait.index())
            .cloned()
            .unwrap_or_default()
    }
}

value_class! {
    PyStepResult as s, py;
    getters {
        /// Time at the end of the step, s.
        time => s.d().time;
        /// Commanded forward speed, m/s.
        speed_command => s.d().speed_command;
        /// Speed the switching rule read, m/s.
        speed_read => s.d().speed_read;
        /// Eq (1) at that speed in the gait in force during the step, J/m.
        energy => s.d().energy;
        /// Eq (15) amplitude at that speed, rad.
        amplitude => s.d().amplitude;
        /// Ladder index of the gait after the step.
        gait => s.d().gait.index();
        /// Name of the gait after the step.
        gait_name => s.gait_name_str();
        /// Legs in contact at the start of the step, bool array of shape (4,): legs LF,
        /// RF, LH, RH.
        contact => s.d().legs.map(|l| l.contact);
        /// Legs in contact and producing force (kept by the unilateral active set), bool
        /// array of shape (4,).
        active => s.d().legs.map(|l| l.active);
        /// Actuator efforts, shape (4, 3): per leg (T_h, T_k, T_a) in N m, N, N m.
        tau => s.d().legs.map(|l| l.tau);
        /// Ground reaction, shape (4, 2): per leg (F_X, F_Y), N.
        force => s.d().legs.map(|l| l.force);
        /// Friction ratio |F_X| / F_Y each leg needs not to slip, shape (4,) (0 without
        /// vertical force).
        friction_ratio => s.d().legs.map(|l| l.friction_ratio);
        /// Hip targets theta_d after the step, rad, shape (4,).
        hip_target => s.d().legs.map(|l| l.hip_target);
        /// What the legs did not produce of the PD wrench plus gravity compensation,
        /// shape (3,): N, N, N m.
        shortfall => s.d().shortfall;
        /// Under `control.distribution = "contact_qp"`, the binding limits of each leg,
        /// int array of shape (4,): bits min-vertical 1, friction forward 2, friction
        /// backward 4, heel 8, toe 16 (0 under "min_norm").
        constraints => s.d().legs.map(|l| i64::from(l.constraints));
        /// The events of the step (`Event` list).
        events => s.event_objects();
        /// The gait switch of the step as an `Event`, or None.
        switch => s
            .records()
            .find(|e| matches!(e.event, Event::Switch(_)))
            .map(|e| PyEvent::new(&e, &s.names));
        /// Why the run stopped in this step, or None.
        halted => s.report.events.iter().find_map(|e| match e {
            Event::Halt(h) => Some(h.to_string()),
            _ => None,
        });
        /// True if the step ended in a fall.
        fell => s
            .report
            .events
            .iter()
            .any(|e| matches!(e, Event::Halt(h) if h.is_fall()));
        /// The controller's output of the step: the actuator command that drove the plant
        /// (hip targets, contact schedule, efforts) and its telemetry (`Command`). Giving
        /// these commands to a `Plant` from the same start reproduces the run bit for bit.
        command => PyCommand {
            command: s.out.command,
            telemetry: Some(s.out.telemetry),
            names: s.names.clone(),
        };
    }
    methods {
        /// Every value as a dict of plain Python values (per-leg values as lists of four,
        /// `tau` and `force` as lists of four lists, events as dicts).
        fn to_dict<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
            let py = slf.py();
            let d = PyDict::new(py);
            for name in [
                "time",
                "speed_command",
                "speed_read",
                "energy",
                "amplitude",
                "gait",
                "gait_name",
                "contact",
                "active",
                "tau",
                "force",
                "friction_ratio",
                "hip_target",
                "shortfall",
                "constraints",
            ] {
                let v = slf.getattr(name)?;
                let v = if v.hasattr("tolist")? && v.hasattr("ndim")? {
                    v.call_method0("tolist")?
                } else {
                    v
                };
                d.set_item(name, v)?;
            }
            let ev = PyList::empty(py);
            for e in slf.get().event_objects() {
                ev.append(e.to_dict(py)?)?;
            }
            d.set_item("events", ev)?;
            d.set_item("halted", slf.getattr("halted")?)?;
            Ok(d.into_any())
        }
    }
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
/// The start `reset(gait, speed)` asks for: each argument given (a name or ladder index,
/// a speed in m/s) or, when None, the one the simulator or plant was created with.
pub(crate) fn start_or(
    model: &Model,
    names: &[String],
    (gait, speed): (Option<&Bound<'_, PyAny>>, Option<&Bound<'_, PyAny>>),
    (initial_gait, initial_speed): (usize, f64),
) -> Result<(usize, f64)> {
    let g = match gait {
        Some(obj) if !obj.is_none() => gait_index(model, obj, names)?,
        _ => initial_gait,
    };
    let v = match speed {
        Some(obj) if !obj.is_none() => speed_value(obj, "speed")?,
        _ => initial_speed,
    };
    Ok((g, v))
}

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
                "{field} must be in [0, {}] m/s, got {v}",
                quadgait_core::MAX_SPEED
            ),
        ))
    }
}

#[pymethods]
impl PySimulator {
    #[new]
    #[pyo3(signature = (params = None, gait = None, speed = None, *, strict = false, **extra))]
    fn py_new(
        py: Python<'_>,
        params: Option<&Bound<'_, PyAny>>,
        gait: Option<&Bound<'_, PyAny>>,
        speed: Option<&Bound<'_, PyAny>>,
        strict: bool,
        extra: Option<&Bound<'_, PyDict>>,
    ) -> Result<Self> {
        crate::params::no_unknown_keywords(
            "Simulator",
            extra,
            &["params", "gait", "speed", "strict"],
        )?;
        let p = PyParams::new_checked(crate::params::params_arg(params, "Simulator")?)?;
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
        // The report and the output are written straight into the result's box.
        let mut r = Box::new(StepResultData {
            report: StepReport::default(),
            step: 0,
            out: ControlOutput::default(),
            names: self.names.clone(),
        });
        step_with_output_into(&self.model, &mut self.data, v, &mut r.report, &mut r.out)?;
        self.speed = v;
        if self.strict {
            if let Some(h) = r.report.halt() {
                return Err(Error::Fell {
                    reason: h,
                    time: self.data.time,
                });
            }
        }
        r.step = self.data.steps;
        Ok(PyStepResult(r))
    }

    /// Advances `steps` steps of `params.dt` at commanded speed `speed` (m/s; default: the
    /// last commanded speed) without building a `StepResult` for each: MuJoCo's
    /// `mj_step(model, data, nstep)`, for loops that read the state (`time`, `state`,
    /// `get_state()`) rather than every step's diagnostics, and for settling before a
    /// recorded `run()`. The states are those of as many `step()` calls, bit for bit. A
    /// step that falls ends the call there (`halted` says why); it raises
    /// `SimulationError` if the simulator is strict, and stepping a stopped simulator
    /// always raises it.
    #[pyo3(signature = (speed = None, steps = None))]
    fn advance(
        &mut self,
        py: Python<'_>,
        speed: Option<&Bound<'_, PyAny>>,
        steps: Option<&Bound<'_, PyAny>>,
    ) -> Result<()> {
        let v = match speed {
            None => self.speed,
            Some(obj) if obj.is_none() => self.speed,
            Some(obj) => float_arg(obj, "speed")?,
        };
        let n = match steps {
            None => 1,
            Some(obj) if obj.is_none() => 1,
            Some(obj) => size_arg(obj, "steps")?,
        };
        let (model, data) = (&self.model, &mut self.data);
        let mut report = StepReport::default();
        let mut go = || -> std::result::Result<(), StepError> {
            for _ in 0..n {
                step_into(model, data, v, &mut report)?;
                if data.halted.is_some() {
                    break;
                }
            }
            Ok(())
        };
        // Long calls let other Python threads run; one step is cheaper than the handover.
        if n >= ADVANCE_DETACH_FROM {
            py.detach(go)?;
        } else {
            go()?;
        }
        self.speed = v;
        if self.strict {
            if let Some(h) = self.data.halted {
                return Err(Error::Fell {
                    reason: h,
                    time: self.data.time,
                });
            }
        }
        Ok(())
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
    #[getter(state)]
    fn state_object(&self) -> PyState {
        PyState {
            data: self.data,
            speed_command: Some(self.speed),
        }
    }

    #[setter(state)]
    fn set_state_object(&mut self, state: &Bound<'_, PyAny>) -> Result<()> {
        let s = state.cast::<PyState>().map_err(|_| {
            Error::type_error(
                "state",
                format!(
                    "state must be a quadgait.State, got {} (a state vector goes to \
                     set_state())",
                    type_name(state)
                ),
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

    /// The current state as a new 1-D float64 vector (`State.layout()` names its slots,
    /// with units): everything a run continues from, with the last commanded speed, so
    /// that `set_state` of it continues bit for bit. Counts, the gait index, contacts and
    /// the halt are whole numbers, exact in float64. The same as `sim.state.to_vector()`.
    fn get_state<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_vec(
            py,
            crate::state::to_vector(&self.data, Some(self.speed))?,
        ))
    }

    /// Restores a state vector of `get_state()` (or an edited one) bit for bit, and the
    /// commanded speed it holds (a NaN `speed_command` leaves the command as it is). A bad
    /// vector raises `ParamError` naming the slot and its value (wrong length, non-finite
    /// clock, phases or energies, a gait off this ladder, counts that are not whole,
    /// contacts not 0/1, a bad halt code, a plant the model cannot step from); the
    /// simulator is then left as it was. A `State` is taken too (as `sim.state = saved`).
    fn set_state(&mut self, state: &Bound<'_, PyAny>) -> Result<()> {
        if state.is_instance_of::<PyState>() {
            return self.set_state_object(state);
        }
        let (data, speed) = crate::state::from_vector(&crate::state::vector_arg(state)?)?;
        check_vector_state(&self.model, &data)?;
        self.data = data;
        if let Some(v) = speed {
            self.speed = v;
        }
        Ok(())
    }

    /// The slots of `get_state()`'s vector (`State.layout()`): `(name, unit,
    /// description)` tuples, in order.
    #[staticmethod]
    fn state_layout(py: Python<'_>) -> PyResult<Bound<'_, PyTuple>> {
        crate::state::layout_tuple(py)
    }

    /// Back to the steady state of `gait` at `speed` (m/s), time 0; by default the gait and
    /// speed the simulator was created with.
    #[pyo3(signature = (gait = None, speed = None))]
    fn reset(
        &mut self,
        gait: Option<&Bound<'_, PyAny>>,
        speed: Option<&Bound<'_, PyAny>>,
    ) -> Result<()> {
        let (g, v) = start_or(
            &self.model,
            &self.names,
            (gait, speed),
            (self.initial_gait, self.initial_speed),
        )?;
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
            None,
        )?;
        built.set_state_object(state)?;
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
