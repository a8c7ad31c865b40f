//! `quadgait.Controller` on its own, as a robot stack would run it: an `Observation` of
//! the trunk and legs and a commanded speed in, a `Command` out (the core's
//! `Controller::update`).

use crate::convert::{float_arg, type_name};
use crate::convert::{from_py, to_py};
use crate::errors::{Error, Result};
use crate::events::PyEvent;
use crate::params::PyParams;
use crate::sim::{gait_index, gait_names, speed_value};
use crate::state::{check_state, PyState};
use crate::value::{to_value_pyclass, value_class, ToValue, Value};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use quadgait_core::{
    Command, Controller, Data, HaltReason, LegObservation, Model, Observation, Plant, Telemetry,
    NUM_LEGS,
};
use quadgait_scenario::EventRecord;
use serde::{Deserialize, Serialize};

/// Largest |value| accepted for a trunk coordinate or rate in an observation: far beyond
/// anything physical, small enough that the torque solve stays finite.
pub const MAX_OBSERVED: f64 = quadgait_core::controller::MAX_OBSERVED;
/// Shortest accepted leg length of a stance leg, m (the Jacobian divides by it).
pub const MIN_LEG_LENGTH: f64 = quadgait_core::controller::MIN_LEG_LENGTH;
/// Longest accepted leg length, m.
pub const MAX_LEG_LENGTH: f64 = quadgait_core::controller::MAX_LEG_LENGTH;

pub(crate) fn floats<const N: usize>(obj: &Bound<'_, PyAny>, field: &str) -> Result<[f64; N]> {
    if obj.is_instance_of::<pyo3::types::PyString>() {
        return Err(Error::type_error(
            field,
            format!("{field} must be a sequence of {N} numbers, got str"),
        ));
    }
    let items: Vec<Bound<'_, PyAny>> = match obj.try_iter() {
        Ok(it) => it.collect::<PyResult<_>>()?,
        Err(_) => {
            return Err(Error::type_error(
                field,
                format!(
                    "{field} must be a sequence of {N} numbers, got {}",
                    type_name(obj)
                ),
            ))
        }
    };
    if items.len() != N {
        return Err(Error::type_error(
            field,
            format!("{field} must hold {N} values, got {}", items.len()),
        ));
    }
    let mut out = [0.0; N];
    for (i, x) in items.iter().enumerate() {
        out[i] = float_arg(x, &format!("{field}[{i}]"))?;
    }
    Ok(out)
}

pub(crate) fn bools(obj: &Bound<'_, PyAny>, field: &str) -> Result<[bool; NUM_LEGS]> {
    let items: Vec<Bound<'_, PyAny>> = match obj.try_iter() {
        Ok(it) if !obj.is_instance_of::<pyo3::types::PyString>() => it.collect::<PyResult<_>>()?,
        _ => {
            return Err(Error::type_error(
                field,
                format!(
                    "{field} must be a sequence of 4 bools, got {}",
                    type_name(obj)
                ),
            ))
        }
    };
    if items.len() != NUM_LEGS {
        return Err(Error::type_error(
            field,
            format!("{field} must hold 4 values, got {}", items.len()),
        ));
    }
    let mut out = [false; NUM_LEGS];
    for (i, x) in items.iter().enumerate() {
        // bool, numpy.bool_, or 0/1.
        out[i] = if let Ok(b) = x.extract::<bool>() {
            b
        } else {
            let v = float_arg(x, &format!("{field}[{i}]"))?;
            if v == 0.0 || v == 1.0 {
                v == 1.0
            } else {
                return Err(Error::value(
                    format!("{field}[{i}]"),
                    v,
                    format!("{field}[{i}] must be a bool (or 0/1), got {v}"),
                ));
            }
        };
    }
    Ok(out)
}

/// Checks an observation before the controller sees it, by the core's rules
/// ([`Observation::validate`]), naming the field as the Python constructor does:
/// `position[1]`, `velocity[0]`, `theta[2]`, `length[1]`.
pub fn validate_observation(o: &Observation) -> Result<()> {
    o.validate().map_err(observation_error)
}

/// A core observation error with the Python argument's name (`legs[2].theta` is
/// `theta[2]` here).
pub fn observation_error(e: quadgait_core::ParamError) -> Error {
    let core_path = e.path().to_string();
    let field = match (e.field, e.index) {
        ("legs.theta", Some(i)) => format!("theta[{i}]"),
        ("legs.length", Some(i)) => format!("length[{i}]"),
        _ => core_path.clone(),
    };
    let message = e.to_string().replacen(&core_path, &field, 1);
    Error::value(field, e.value, message)
}

/// What the controller is told each step: trunk pose and rates, leg angles, lengths and
/// contacts.
///
/// `Observation(position, velocity, theta, length, contact)`: `position` = (X, Y, psi) in
/// m, m, rad (psi from the downward vertical, pi/2 level); `velocity` = (Xdot, Ydot,
/// psidot) in m/s, m/s, rad/s; per leg (LF, RF, LH, RH) `theta` in rad (positive with the
/// foot behind the hip, |theta| < pi/2), `length` in m, `contact` bools. Values are
/// checked: finite, |trunk values| <= 1e6, stance leg lengths in [1e-3, 1e3] m.
/// Immutable and hashable; `==` compares every value by its bits; pickles and copies.
#[pyclass(frozen, name = "Observation", module = "quadgait._core")]
#[derive(Clone)]
pub struct PyObservation {
    pub(crate) inner: Observation,
}

impl Value for PyObservation {
    type State = Observation;
    const NAME: &'static str = "Observation";
    const REPR: &'static [&'static str] = &["position", "velocity", "theta", "length", "contact"];

    fn state(&self) -> Observation {
        self.inner
    }

    /// As it was: an observation of a fallen state pickles too.
    fn from_state(inner: Observation) -> Result<Self> {
        Ok(Self { inner })
    }
}

to_value_pyclass!(PyObservation, PyCommand);

value_class! {
    PyObservation as s, py;
    getters {
        /// Trunk pose (X, Y, psi), shape (3,): m, m, rad.
        position => s.inner.position;
        /// Trunk velocity (Xdot, Ydot, psidot), shape (3,): m/s, m/s, rad/s.
        velocity => s.inner.velocity;
        /// Leg angles theta, rad, shape (4,): legs LF, RF, LH, RH.
        theta => s.inner.legs.map(|l| l.theta);
        /// Leg lengths r, m, shape (4,).
        length => s.inner.legs.map(|l| l.length);
        /// Feet on the ground, bool array of shape (4,).
        contact => s.inner.legs.map(|l| l.contact);
    }
    methods {
        #[new]
        fn py_new(
            position: &Bound<'_, PyAny>,
            velocity: &Bound<'_, PyAny>,
            theta: &Bound<'_, PyAny>,
            length: &Bound<'_, PyAny>,
            contact: &Bound<'_, PyAny>,
        ) -> Result<Self> {
            let position: [f64; 3] = floats(position, "position")?;
            let velocity: [f64; 3] = floats(velocity, "velocity")?;
            let theta: [f64; NUM_LEGS] = floats(theta, "theta")?;
            let length: [f64; NUM_LEGS] = floats(length, "length")?;
            let contact = bools(contact, "contact")?;
            let mut legs = [LegObservation::default(); NUM_LEGS];
            for i in 0..NUM_LEGS {
                legs[i] = LegObservation {
                    theta: theta[i],
                    length: length[i],
                    contact: contact[i],
                };
            }
            let inner = Observation {
                position,
                velocity,
                legs,
            };
            validate_observation(&inner)?;
            Ok(Self { inner })
        }
    }
}

/// A serde value from the dict a `__reduce__` made, `what` naming it in errors.
fn from_state<T: serde::de::DeserializeOwned>(state: &Bound<'_, PyAny>, what: &str) -> Result<T> {
    if !state.is_instance_of::<PyDict>() {
        return Err(Error::type_error(
            what,
            format!("{what} state must be a dict, got {}", type_name(state)),
        ));
    }
    from_py(state, what)
}

/// The items of a sequence (list, tuple, numpy array) that must hold `n` of them: not a
/// sequence is a TypeError, another length a ParamError naming `field`.
fn items<'py>(
    obj: &Bound<'py, PyAny>,
    field: &str,
    n: usize,
    shape: &str,
) -> Result<Vec<Bound<'py, PyAny>>> {
    let it = match obj.try_iter() {
        Ok(it) if !obj.is_instance_of::<pyo3::types::PyString>() => it,
        _ => {
            return Err(Error::type_error(
                field,
                format!(
                    "{field} must be a sequence of shape {shape}, got {}",
                    type_name(obj)
                ),
            ))
        }
    };
    let v: Vec<Bound<'py, PyAny>> = it.collect::<PyResult<_>>()?;
    if v.len() != n {
        return Err(Error::invalid(
            field,
            format!("{field} must have shape {shape}, got {} values", v.len()),
        ));
    }
    Ok(v)
}

/// `n` finite numbers of a command field: wrong shape (also a nested sequence) or a
/// non-finite value is a ParamError naming the field (`tau[2][1]`).
fn command_floats<const N: usize>(
    obj: &Bound<'_, PyAny>,
    field: &str,
    shape: &str,
) -> Result<[f64; N]> {
    let v = items(obj, field, N, shape)?;
    let mut out = [0.0; N];
    for (i, x) in v.iter().enumerate() {
        let at = format!("{field}[{i}]");
        let is_seq = !x.is_instance_of::<pyo3::types::PyString>() && x.try_iter().is_ok();
        if is_seq {
            return Err(Error::invalid(
                at.clone(),
                format!("{field} must have shape {shape}, got a sequence at {at}"),
            ));
        }
        let f = float_arg(x, &at)?;
        if !f.is_finite() {
            return Err(Error::value(
                at.clone(),
                f,
                format!("{at} must be finite, got {f}"),
            ));
        }
        out[i] = f;
    }
    Ok(out)
}

/// What goes to the plant for one step, and what the controller reported about it.
///
/// `Command(hip_target, stance, tau)` builds the actuator command of a controller of your
/// own, for `Plant.step`: `hip_target` = hip-angle targets theta_d per leg (LF, RF, LH,
/// RH), rad (swing legs follow them with the lag `cpg.swing_lag`); `stance` = the contact
/// schedule, True = the leg should be on the ground (a swing leg touches down, a stance
/// leg lifts off); `tau` = actuator efforts (T_h, T_k, T_a) per leg, shape (4, 3): N m,
/// N, N m (only legs in contact act on the trunk; T_a only with `control.ankle_torque`).
/// Sequences or numpy arrays; a wrong shape or a non-finite value raises `ParamError`
/// naming the field (`tau[2][1]`). Such a command has no telemetry: `force`, `active`,
/// `joint_rate`, `wrench`, `shortfall`, `constraints`, `gait`, `gait_name`, `speed_read`,
/// `energy` and `amplitude` are
/// None (and `switch`). Immutable and hashable; `==` compares every value by its bits;
/// pickles and copies.
#[pyclass(frozen, name = "Command", module = "quadgait._core")]
pub struct PyCommand {
    pub(crate) command: Command,
    /// What the controller reported; None for a command built in Python.
    pub(crate) telemetry: Option<Telemetry>,
    pub(crate) names: std::sync::Arc<[String]>,
}

/// Everything a `Command` holds, as it pickles and compares.
#[derive(Serialize, Deserialize)]
pub struct CommandState {
    command: Command,
    #[serde(default)]
    telemetry: Option<Telemetry>,
    names: Vec<String>,
}

impl Value for PyCommand {
    type State = CommandState;
    const NAME: &'static str = "Command";
    const REPR: &'static [&'static str] = &["gait_name", "hip_target", "stance", "tau", "switch"];

    fn state(&self) -> CommandState {
        CommandState {
            command: self.command,
            telemetry: self.telemetry,
            names: self.names.to_vec(),
        }
    }

    fn from_state(s: CommandState) -> Result<Self> {
        Ok(Self {
            command: s.command,
            telemetry: s.telemetry,
            names: s.names.into(),
        })
    }
}

impl PyCommand {
    /// The switch decided in this step as a dict, or None.
    fn switch_dict<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(s) = self.telemetry.and_then(|t| t.switch) else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("from_gait", s.from.index())?;
        d.set_item("to_gait", s.to.index())?;
        d.set_item("from_name", self.names.get(s.from.index()).cloned())?;
        d.set_item("to_name", self.names.get(s.to.index()).cloned())?;
        d.set_item("speed", s.speed)?;
        d.set_item("energy", s.energy)?;
        d.set_item("amplitude", s.amplitude)?;
        Ok(Some(d))
    }
}

value_class! {
    PyCommand as s, py;
    getters {
        /// Hip-angle targets theta_d, rad, shape (4,): legs LF, RF, LH, RH; eq (21) for
        /// swing legs (to follow), eq (20) for stance legs (a reference).
        hip_target => s.command.hip_target;
        /// Contact schedule, bool array of shape (4,): True = the leg should be in stance.
        stance => s.command.stance;
        /// Actuator efforts, shape (4, 3): per leg (T_h, T_k, T_a) in N m, N, N m (zero in
        /// swing).
        tau => s.command.tau;
        /// Force on the trunk (= ground reaction), shape (4, 2): per leg (F_X, F_Y), N;
        /// None for a command built in Python.
        force => s.telemetry.map(|t| t.force);
        /// Legs in contact kept by the unilateral active set, bool array of shape (4,)
        /// (None for a built command).
        active => s.telemetry.map(|t| t.active);
        /// Joint rates of legs in contact, shape (4, 3): per leg (hip, knee, ankle) in
        /// rad/s, m/s, rad/s (None for a built command).
        joint_rate => s.telemetry.map(|t| t.joint_rate);
        /// Wrench the legs produce on the trunk (F_X, F_Y, M_psi), shape (3,): N, N, N m
        /// (gravity excluded; None for a built command).
        wrench => s.telemetry.map(|t| t.wrench);
        /// What the legs did not produce of the PD wrench plus gravity compensation,
        /// shape (3,): N, N, N m (None for a built command).
        shortfall => s.telemetry.map(|t| t.shortfall);
        /// Under `control.distribution = "contact_qp"`, the binding limits of each leg,
        /// int array of shape (4,): bits min-vertical 1, friction forward 2, friction
        /// backward 4, heel 8, toe 16 (0 under "min_norm"; None for a built command).
        constraints => s.telemetry.map(|t| t.constraints.map(i64::from));
        /// Ladder index of the gait in force after this step (None for a built command).
        gait => s.telemetry.map(|t| t.gait.index());
        /// Name of the gait in force after this step (None for a built command).
        gait_name => s
            .telemetry
            .and_then(|t| s.names.get(t.gait.index()).cloned());
        /// The switch decided in this step as a dict (from_gait, to_gait, from_name,
        /// to_name, speed m/s, energy J/m, amplitude rad), or None.
        switch => s.switch_dict(py);
        /// Speed the switching rule read, m/s (None for a built command).
        speed_read => s.telemetry.map(|t| t.speed_read);
        /// Eq (1) at that speed in the gait that was in force, J/m (None for a built
        /// command).
        energy => s.telemetry.map(|t| t.energy);
        /// Eq (15) amplitude at that speed in the gait that was in force, rad (None for a
        /// built command).
        amplitude => s.telemetry.map(|t| t.amplitude);
    }
    methods {
        #[new]
        fn py_new(
            hip_target: &Bound<'_, PyAny>,
            stance: &Bound<'_, PyAny>,
            tau: &Bound<'_, PyAny>,
        ) -> Result<Self> {
            let hip_target: [f64; NUM_LEGS] = command_floats(hip_target, "hip_target", "(4,)")?;
            let stance_items = items(stance, "stance", NUM_LEGS, "(4,)")?;
            let mut st = [false; NUM_LEGS];
            for (i, x) in stance_items.iter().enumerate() {
                let at = format!("stance[{i}]");
                st[i] = if let Ok(b) = x.extract::<bool>() {
                    b
                } else {
                    let v = float_arg(x, &at)?;
                    if v == 0.0 || v == 1.0 {
                        v == 1.0
                    } else {
                        return Err(Error::value(
                            at.clone(),
                            v,
                            format!("{at} must be a bool (or 0/1), got {v}"),
                        ));
                    }
                };
            }
            let rows = items(tau, "tau", NUM_LEGS, "(4, 3)")?;
            let mut t = [[0.0; 3]; NUM_LEGS];
            for (i, row) in rows.iter().enumerate() {
                let at = format!("tau[{i}]");
                if row.is_instance_of::<pyo3::types::PyString>() || row.try_iter().is_err() {
                    return Err(Error::invalid(
                        at.clone(),
                        format!(
                            "tau must have shape (4, 3), (T_h, T_k, T_a) per leg, got a {} at {at}",
                            type_name(row)
                        ),
                    ));
                }
                t[i] = command_floats(row, &at, "(3,)")?;
            }
            Ok(Self {
                command: Command {
                    hip_target,
                    stance: st,
                    tau: t,
                },
                telemetry: None,
                names: std::sync::Arc::from(Vec::<String>::new()),
            })
        }
    }
}

/// The controller alone: CPG, gait, switching rule and trunk control, without a body.
///
/// `Controller(params=None, gait="walk")` starts locked in `gait` (a name or a ladder
/// index) with the left fore leg at phase 0. Each `update(observation, speed)` advances
/// it by `params.dt` and returns a `Command`.
#[pyclass(name = "Controller", module = "quadgait._core")]
#[derive(Clone)]
pub struct PyController {
    model: Model,
    ctrl: Controller,
    initial: Controller,
    /// Updates since creation or `reset()`: the clock, as `Data::steps` is the simulator's.
    steps: u64,
    names: std::sync::Arc<[String]>,
}

#[pymethods]
impl PyController {
    #[new]
    #[pyo3(signature = (params = None, gait = None, **extra))]
    fn py_new(
        params: Option<&Bound<'_, PyAny>>,
        gait: Option<&Bound<'_, PyAny>>,
        extra: Option<&Bound<'_, PyDict>>,
    ) -> Result<Self> {
        crate::params::no_unknown_keywords("Controller", extra, &["params", "gait"])?;
        let p = crate::params::params_arg(params, "Controller")?;
        let model = Model::new(p)?;
        let names: std::sync::Arc<[String]> = gait_names(&model).into();
        let g = match gait {
            Some(obj) if !obj.is_none() => crate::sim::gait_index(&model, obj, &names)?,
            _ => 0,
        };
        let ctrl = Controller::new(&model, g);
        Ok(Self {
            model,
            ctrl: ctrl?,
            initial: ctrl?,
            steps: 0,
            names,
        })
    }

    /// One control step of `params.dt` for `observation` at commanded forward speed
    /// `speed` (m/s, finite, >= 0): torques for the observed contacts, then the CPG, the
    /// switching rule, the hip targets and the contact schedule.
    fn update(
        &mut self,
        observation: &Bound<'_, PyAny>,
        speed: &Bound<'_, PyAny>,
    ) -> Result<PyCommand> {
        let obs = observation.cast::<PyObservation>().map_err(|_| {
            Error::type_error(
                "observation",
                format!(
                    "observation must be a quadgait.Observation, got {}",
                    type_name(observation)
                ),
            )
        })?;
        let v = float_arg(speed, "speed")?;
        if !(0.0..=quadgait_core::MAX_SPEED).contains(&v) {
            return Err(Error::value(
                "speed",
                v,
                format!(
                    "speed must be in [0, {}] m/s, got {v}",
                    quadgait_core::MAX_SPEED
                ),
            ));
        }
        // Observations built by `Observation(...)` are checked already; those taken from a
        // `State` (perhaps from `State.from_dict`) are checked by the core's update.
        let cmd = self
            .ctrl
            .update(&self.model, &obs.get().inner, v)
            .map_err(|e| match e {
                quadgait_core::StepError::InvalidObservation(e) => observation_error(e),
                other => Error::Step(other),
            })?;
        self.steps += 1;
        Ok(PyCommand {
            command: cmd.command,
            telemetry: Some(cmd.telemetry),
            names: self.names.clone(),
        })
    }

    /// Back to the state it was created in.
    fn reset(&mut self) {
        self.ctrl = self.initial;
        self.steps = 0;
    }

    /// An independent copy (same parameters, same state).
    fn copy(&self) -> Self {
        self.clone()
    }

    fn __copy__(&self) -> Self {
        self.copy()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.copy()
    }

    /// Pickling: rebuilt by `Controller._restore` from the parameters and the state (the
    /// controller now and as created, the update count): a restored controller continues
    /// bit for bit like the original.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (PyParams, Bound<'py, PyAny>))> {
        let me = slf.borrow();
        let state = ControllerState {
            controller: me.ctrl,
            initial: me.initial,
            steps: me.steps,
        };
        let d = to_py(slf.py(), &state)?;
        Ok((slf.get_type().getattr("_restore")?, (me.params(), d)))
    }

    /// A controller from the pieces `__reduce__` makes (for pickle).
    #[staticmethod]
    fn _restore(params: &Bound<'_, PyParams>, state: &Bound<'_, PyAny>) -> Result<Self> {
        let model = Model::new(params.get().inner.clone())?;
        let s: ControllerState = from_state(state, "controller")?;
        for c in [&s.controller, &s.initial] {
            c.validate(&model)?;
        }
        Ok(Self {
            names: gait_names(&model).into(),
            model,
            ctrl: s.controller,
            initial: s.initial,
            steps: s.steps,
        })
    }

    /// Ladder index of the current gait.
    #[getter]
    fn gait(&self) -> usize {
        self.ctrl.gait().index()
    }

    /// Name of the current gait.
    #[getter]
    fn gait_name(&self) -> String {
        self.names
            .get(self.ctrl.gait().index())
            .cloned()
            .unwrap_or_default()
    }

    /// Time since creation or `reset()`, s: updates times `params.dt` (the simulator's one
    /// clock, `steps * dt`).
    #[getter]
    fn time(&self) -> f64 {
        self.steps as f64 * self.model.params().dt
    }

    /// Updates since creation or `reset()`.
    #[getter]
    fn steps(&self) -> u64 {
        self.steps
    }

    /// Updates still to come before the switching rule may switch again (the dwell after a
    /// switch, `round(dwell_cycles * T / dt)` of the new gait).
    #[getter]
    fn dwell_steps(&self) -> u64 {
        self.ctrl.dwell_steps()
    }

    /// Oscillator phases, rad, shape (4,): legs LF, RF, LH, RH (a new read-only array).
    #[getter]
    fn phase<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.ctrl.cpg().phase.to_value(py)
    }

    /// Phase-difference targets (D1, D2), rad, shape (2,).
    #[getter]
    fn targets<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        [self.ctrl.cpg().d1, self.ctrl.cpg().d2].to_value(py)
    }

    /// The parameters (`Params`).
    #[getter]
    fn params(&self) -> PyParams {
        PyParams {
            inner: self.model.params().clone(),
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Controller(time={}, gait='{}')",
            self.time(),
            self.gait_name()
        )
    }
}

/// A controller's pickled state.
#[derive(Serialize, Deserialize)]
struct ControllerState {
    controller: Controller,
    initial: Controller,
    steps: u64,
}

// ---------------------------------------------------------------------------------------
// Plant

/// The built-in body alone, for a controller of your own: the planar trunk on four
/// massless legs that `Simulator` steps, driven by a `Command` each step.
///
/// `Plant(params=None, gait="walk", speed=1.0, *, state=None, strict=False)` starts in
/// the same steady state as `Simulator(params, gait, speed)` (or, with `state`, in the
/// body of that `State`). Each `step(command)` advances `params.dt`: the efforts
/// `command.tau` of the legs in contact act on the trunk, swing legs follow
/// `command.hip_target`, `command.stance` lifts legs off and puts them down, and the new
/// `Observation` is returned. A fall (or a slip, with `body.friction`) sets `halted`, or
/// raises `SimulationError` with `strict=True`; stepping a stopped plant raises it. The
/// controller's energy integrals are not kept (they need its telemetry). Driven with the
/// commands of a `Simulator` run from the same start (`StepResult.command`), or by a
/// `Controller` that observes it, the plant goes through the run's states bit for bit.
#[pyclass(name = "Plant", module = "quadgait._core")]
#[derive(Clone)]
pub struct PyPlant {
    model: Model,
    plant: Plant,
    steps: u64,
    halted: Option<HaltReason>,
    events: Vec<EventRecord>,
    initial_gait: usize,
    initial_speed: f64,
    strict: bool,
    names: std::sync::Arc<[String]>,
}

/// A plant's pickled state.
#[derive(Serialize, Deserialize)]
struct PlantState {
    plant: Plant,
    steps: u64,
    #[serde(default)]
    halted: Option<HaltReason>,
    initial_gait: usize,
    initial_speed: f64,
    strict: bool,
}

impl PyPlant {
    /// The plant as a `Data` (a locked controller, no energy) for `check_state`.
    fn as_data(&self) -> Result<Data> {
        let mut d = Data::new(&self.model, 0, 0.0)?;
        d.plant = self.plant;
        d.steps = self.steps;
        d.time = self.steps as f64 * self.model.params().dt;
        d.halted = self.halted;
        Ok(d)
    }

    fn state(&self) -> PlantState {
        PlantState {
            plant: self.plant,
            steps: self.steps,
            halted: self.halted,
            initial_gait: self.initial_gait,
            initial_speed: self.initial_speed,
            strict: self.strict,
        }
    }
}

#[pymethods]
impl PyPlant {
    #[new]
    #[pyo3(signature = (params = None, gait = None, speed = None, *, state = None, strict = false, **extra))]
    fn py_new(
        params: Option<&Bound<'_, PyAny>>,
        gait: Option<&Bound<'_, PyAny>>,
        speed: Option<&Bound<'_, PyAny>>,
        state: Option<&Bound<'_, PyAny>>,
        strict: bool,
        extra: Option<&Bound<'_, PyDict>>,
    ) -> Result<Self> {
        crate::params::no_unknown_keywords(
            "Plant",
            extra,
            &["params", "gait", "speed", "state", "strict"],
        )?;
        let model = Model::new(crate::params::params_arg(params, "Plant")?)?;
        let names: std::sync::Arc<[String]> = gait_names(&model).into();
        let g = match gait {
            Some(obj) if !obj.is_none() => gait_index(&model, obj, &names)?,
            _ => 0,
        };
        let v = match speed {
            Some(obj) if !obj.is_none() => speed_value(obj, "speed")?,
            _ => 1.0,
        };
        let data = match state {
            Some(obj) if !obj.is_none() => {
                let s = obj.cast::<PyState>().map_err(|_| {
                    Error::type_error(
                        "state",
                        format!(
                            "state must be a quadgait.State or None, got {}",
                            type_name(obj)
                        ),
                    )
                })?;
                let data = s.get().data;
                check_state(&model, &data)?;
                data
            }
            _ => Data::new(&model, g, v)?,
        };
        Ok(Self {
            plant: data.plant,
            steps: data.steps,
            halted: data.halted,
            events: Vec::new(),
            initial_gait: g,
            initial_speed: v,
            strict,
            names,
            model,
        })
    }

    /// Advances one step of `params.dt` under `command` (a `Command`: your own or a
    /// controller's) and returns the new `Observation`. A step that falls (or slips) sets
    /// `halted`, or raises `SimulationError` if the plant is strict; stepping a stopped
    /// plant always raises it (call `reset()`).
    fn step(&mut self, command: &Bound<'_, PyAny>) -> Result<PyObservation> {
        let cmd = command.cast::<PyCommand>().map_err(|_| {
            Error::type_error(
                "command",
                format!(
                    "command must be a quadgait.Command, got {}",
                    type_name(command)
                ),
            )
        })?;
        if let Some(h) = self.halted {
            return Err(Error::Step(quadgait_core::StepError::Halted(h)));
        }
        let mut events = quadgait_core::Events::new();
        let outcome = quadgait_core::step_plant(
            &self.model,
            &mut self.plant,
            &cmd.get().command,
            &mut events,
        );
        self.steps = self.steps.saturating_add(1);
        let time = self.steps as f64 * self.model.params().dt;
        if let Err(h) = outcome {
            let _ = events.push(quadgait_core::Event::Halt(h));
            self.halted = Some(h);
        }
        self.events = events
            .iter()
            .map(|e| EventRecord {
                time,
                step: self.steps,
                speed_command: f64::NAN,
                event: *e,
            })
            .collect();
        if let (Err(h), true) = (outcome, self.strict) {
            return Err(Error::Fell { reason: h, time });
        }
        Ok(PyObservation {
            inner: self.plant.observe(),
        })
    }

    /// What a controller observes now (`Observation`).
    fn observation(&self) -> PyObservation {
        PyObservation {
            inner: self.plant.observe(),
        }
    }

    /// The touch-downs, lift-offs and halt of the last step (`Event` list).
    #[getter]
    fn events(&self) -> Vec<PyEvent> {
        self.events
            .iter()
            .map(|e| PyEvent::new(e, &self.names))
            .collect()
    }

    /// Back to the steady state of `gait` at `speed` (m/s), time 0; by default the gait and
    /// speed the plant was created with.
    #[pyo3(signature = (gait = None, speed = None))]
    fn reset(
        &mut self,
        gait: Option<&Bound<'_, PyAny>>,
        speed: Option<&Bound<'_, PyAny>>,
    ) -> Result<()> {
        let (g, v) = crate::sim::start_or(
            &self.model,
            &self.names,
            (gait, speed),
            (self.initial_gait, self.initial_speed),
        )?;
        self.plant = Data::new(&self.model, g, v)?.plant;
        self.steps = 0;
        self.halted = None;
        self.events.clear();
        Ok(())
    }

    /// An independent copy (same parameters, same state).
    fn copy(&self) -> Self {
        self.clone()
    }

    fn __copy__(&self) -> Self {
        self.copy()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.copy()
    }

    /// Pickling: rebuilt by `Plant._restore` from the parameters and the state (a
    /// restored plant continues bit for bit like the original; the last step's events are
    /// not kept).
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (PyParams, Bound<'py, PyAny>))> {
        let me = slf.borrow();
        let d = to_py(slf.py(), &me.state())?;
        Ok((slf.get_type().getattr("_restore")?, (me.params(), d)))
    }

    /// A plant from the pieces `__reduce__` makes (for pickle).
    #[staticmethod]
    fn _restore(params: &Bound<'_, PyParams>, state: &Bound<'_, PyAny>) -> Result<Self> {
        let model = Model::new(params.get().inner.clone())?;
        let s: PlantState = from_state(state, "plant")?;
        let names: std::sync::Arc<[String]> = gait_names(&model).into();
        if s.initial_gait >= names.len() {
            return Err(Error::value(
                "plant.initial_gait",
                s.initial_gait as f64,
                format!(
                    "plant.initial_gait must be an index below {}, got {}",
                    names.len(),
                    s.initial_gait
                ),
            ));
        }
        let me = Self {
            model,
            plant: s.plant,
            steps: s.steps,
            halted: s.halted,
            events: Vec::new(),
            initial_gait: s.initial_gait,
            initial_speed: s.initial_speed,
            strict: s.strict,
            names,
        };
        check_state(&me.model, &me.as_data()?)?;
        // The initial speed, as `reset()` will use it.
        Data::new(&me.model, me.initial_gait, me.initial_speed)?;
        Ok(me)
    }

    /// Simulated time, s: steps times `params.dt`.
    #[getter]
    fn time(&self) -> f64 {
        self.steps as f64 * self.model.params().dt
    }

    /// Steps taken.
    #[getter]
    fn steps(&self) -> u64 {
        self.steps
    }

    /// Trunk pose (X, Y, psi), shape (3,): m, m, rad (psi from the downward vertical,
    /// pi/2 level). Per-plant arrays are new read-only copies.
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.plant.position.to_value(py)
    }

    /// Trunk velocity (Xdot, Ydot, psidot), shape (3,): m/s, m/s, rad/s.
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.plant.velocity.to_value(py)
    }

    /// Leg angles theta, rad, shape (4,): legs LF, RF, LH, RH.
    #[getter]
    fn theta<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.plant.legs.map(|l| l.theta).to_value(py)
    }

    /// Leg lengths r, m, shape (4,).
    #[getter]
    fn length<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.plant.legs.map(|l| l.length).to_value(py)
    }

    /// Foot positions along X of the stance legs, m, shape (4,) (stale for swing legs).
    #[getter]
    fn foot_x<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.plant.legs.map(|l| l.foot_x).to_value(py)
    }

    /// Whether each foot is on the ground, bool array of shape (4,).
    #[getter]
    fn contact<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.plant.legs.map(|l| l.contact).to_value(py)
    }

    /// Why the plant stopped (a fall, a slip, a diverged state), or None while it runs.
    #[getter]
    fn halted(&self) -> Option<String> {
        self.halted.map(|h| h.to_string())
    }

    /// Whether a fall raises `SimulationError`.
    #[getter]
    fn strict(&self) -> bool {
        self.strict
    }

    /// The parameters (`Params`).
    #[getter]
    fn params(&self) -> PyParams {
        PyParams {
            inner: self.model.params().clone(),
        }
    }

    /// Names of the ladder's gaits, slowest first.
    #[getter]
    fn gait_names<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.names.iter())
    }

    fn __repr__(&self) -> String {
        let p = self.plant.position;
        format!(
            "Plant(time={}, X={}, Y={}, psi={}, halted={:?})",
            self.time(),
            p[0],
            p[1],
            p[2],
            self.halted()
        )
    }
}
