//! `quadgait.State` (a snapshot of the core's `Data` and the simulator's last command),
//! its per-leg view `quadgait.LegState`, and the flat float64 state vector of
//! `Simulator.get_state()` / `set_state()` with its documented layout
//! ([`layout`], `State.layout()`).
//!
//! The vector and `State.replace` both go through `Parts`, the state taken apart into
//! plain values: the controller's fields are private in the core (no edit can put its
//! gait off a ladder), so it is put back together through its serde form and checked
//! where the core checks deserialized states (`Data::validate_fields` here,
//! `Data::validate` when a simulator takes it).

use crate::controller::{bools, floats, PyObservation};
use crate::convert::{float_arg, from_toml_value, py_to_toml, to_toml_value, type_name};
use crate::convert::{from_py, to_py};
use crate::errors::{Error, Result};
use crate::value::{to_value_pyclass, value_class, Value};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyTuple};
use quadgait_core::cpg::CpgState;
use quadgait_core::{
    Controller, Data, EnergyTotals, GaitIndex, HaltReason, LegState, Model, Plant, LEG_NAMES,
    MAX_GAITS, MAX_SPEED, MAX_STEPS, NUM_LEGS,
};
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

// ---------------------------------------------------------------------------------------
// The state taken apart

/// A state as plain values: what the vector's slots and `State.replace`'s fields hold.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Parts {
    time: f64,
    steps: u64,
    speed_command: Option<f64>,
    plant: Plant,
    cpg: CpgState,
    gait: usize,
    dwell_steps: u64,
    energy: EnergyTotals,
    halted: Option<HaltReason>,
}

/// The controller's serde form (its fields are private in the core).
#[derive(Serialize, Deserialize)]
struct ControllerParts {
    cpg: CpgState,
    gait: GaitIndex,
    dwell_steps: u64,
}

impl Parts {
    fn of(data: &Data, speed_command: Option<f64>) -> Self {
        Self {
            time: data.time,
            steps: data.steps,
            speed_command,
            plant: data.plant,
            cpg: *data.controller.cpg(),
            gait: data.gait().index(),
            dwell_steps: data.controller.dwell_steps(),
            energy: data.energy,
            halted: data.halted,
        }
    }

    /// The core state, with the checks that need no model (`Data::validate_fields`).
    fn data(&self) -> Result<Data> {
        let gait = GaitIndex::new(self.gait).ok_or_else(|| {
            Error::value(
                "state.gait",
                self.gait as f64,
                format!(
                    "state.gait must be a ladder index below {MAX_GAITS}, got {}",
                    self.gait
                ),
            )
        })?;
        let controller: Controller = from_toml_value(
            to_toml_value(&ControllerParts {
                cpg: self.cpg,
                gait,
                dwell_steps: self.dwell_steps,
            })?,
            "state.controller",
        )?;
        let data = Data {
            time: self.time,
            steps: self.steps,
            controller,
            plant: self.plant,
            energy: self.energy,
            halted: self.halted,
        };
        data.validate_fields().map_err(|e| core_state_error(&e))?;
        Ok(data)
    }
}

/// A core state error with its field under `state.` as `State.to_dict()` names it.
fn core_state_error(e: &quadgait_core::ParamError) -> Error {
    let field = format!("state.{}", e.path());
    Error::value(field, e.value, format!("state.{e}"))
}

/// Checks that `data` can be stepped with `model`: the core's [`Data::validate`], its
/// field named under `state.` as Python users address it.
pub(crate) fn check_state(model: &Model, data: &Data) -> Result<()> {
    data.validate(model).map_err(|e| core_state_error(&e))
}

// ---------------------------------------------------------------------------------------
// The vector layout

/// What one slot of the state vector holds.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Slot {
    Time,
    Steps,
    SpeedCommand,
    Position(usize),
    Velocity(usize),
    Gait,
    DwellSteps,
    D1,
    D2,
    Phase(usize),
    Theta(usize),
    Length(usize),
    FootX(usize),
    Contact(usize),
    Energy(EnergySlot),
    Halted,
    HaltedLeg,
    HaltedRatio,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum EnergySlot {
    Distance,
    Steps,
    Time,
    MuscleHip,
    MuscleTheta,
    Basal,
    Mechanical,
    Model,
}

/// One slot: its name, unit and description, as `State.layout()` lists them.
#[derive(Clone, Debug)]
pub struct SlotInfo {
    slot: Slot,
    /// Name, e.g. `theta_LF`.
    pub name: String,
    /// Unit (`s`, `m`, `rad`, `m/s`, `rad/s`, `J`), or what an exact number means:
    /// `count`, `index`, `0/1`, `code`.
    pub unit: &'static str,
    /// One line.
    pub description: String,
}

/// A per-leg group of slots: the slot of leg `i`, the group's name, unit and description.
type LegGroup = (fn(usize) -> Slot, &'static str, &'static str, &'static str);

/// The halt codes of slot `halted`, in code order (-1 is a running state).
const HALT_CODES: [&str; 5] = [
    "trunk_on_ground",
    "hip_on_ground",
    "leg_horizontal",
    "non_finite",
    "slip",
];

/// Largest integer a count slot holds: every integer up to 2^53 is exact in float64.
const MAX_EXACT: u64 = 1 << 53;

/// The slots of the state vector, in order.
pub fn layout() -> &'static [SlotInfo] {
    static LAYOUT: OnceLock<Vec<SlotInfo>> = OnceLock::new();
    LAYOUT.get_or_init(|| {
        let mut v = Vec::new();
        let mut add = |slot, name: &str, unit, description: &str| {
            v.push(SlotInfo {
                slot,
                name: name.to_string(),
                unit,
                description: description.to_string(),
            })
        };
        add(Slot::Time, "time", "s", "simulated time, steps * dt");
        add(Slot::Steps, "steps", "count", "steps taken");
        add(
            Slot::SpeedCommand,
            "speed_command",
            "m/s",
            "the simulator's last commanded speed (NaN: none, set_state keeps the command)",
        );
        for (i, (n, u, d)) in [
            ("X", "m", "trunk position forward"),
            ("Y", "m", "trunk height"),
            (
                "psi",
                "rad",
                "trunk attitude from the downward vertical (pi/2 level)",
            ),
        ]
        .into_iter()
        .enumerate()
        {
            add(Slot::Position(i), n, u, d);
        }
        for (i, (n, u, d)) in [
            ("Xdot", "m/s", "trunk velocity forward"),
            ("Ydot", "m/s", "trunk velocity upward"),
            ("psidot", "rad/s", "trunk pitch rate"),
        ]
        .into_iter()
        .enumerate()
        {
            add(Slot::Velocity(i), n, u, d);
        }
        add(
            Slot::Gait,
            "gait",
            "index",
            "ladder index of the current gait",
        );
        add(
            Slot::DwellSteps,
            "dwell_steps",
            "count",
            "steps before the switching rule may switch again",
        );
        add(
            Slot::D1,
            "d1",
            "rad",
            "phase-difference target D1 (right minus left)",
        );
        add(
            Slot::D2,
            "d2",
            "rad",
            "phase-difference target D2 (fore minus ipsilateral hind)",
        );
        let per_leg: [LegGroup; 5] = [
            (Slot::Phase, "phase", "rad", "oscillator phase"),
            (
                Slot::Theta,
                "theta",
                "rad",
                "leg angle from the downward vertical, positive with the foot behind the hip",
            ),
            (Slot::Length, "length", "m", "leg length r, hip to foot"),
            (
                Slot::FootX,
                "foot_x",
                "m",
                "foot position along X while in stance (stale in swing)",
            ),
            (Slot::Contact, "contact", "0/1", "foot on the ground"),
        ];
        for (slot, group, unit, what) in per_leg {
            for (i, leg) in LEG_NAMES.iter().enumerate() {
                add(
                    slot(i),
                    &format!("{group}_{leg}"),
                    unit,
                    &format!("{what}, leg {leg}"),
                );
            }
        }
        for (e, n, u, d) in [
            (
                EnergySlot::Distance,
                "distance",
                "m",
                "forward distance integrated",
            ),
            (EnergySlot::Steps, "steps", "count", "steps integrated"),
            (EnergySlot::Time, "time", "s", "time integrated"),
            (
                EnergySlot::MuscleHip,
                "muscle_hip",
                "J",
                "muscle viscosity at the hip joint rate",
            ),
            (
                EnergySlot::MuscleTheta,
                "muscle_theta",
                "J",
                "muscle viscosity at the leg angle rate",
            ),
            (EnergySlot::Basal, "basal", "J", "basal term of eq (14)"),
            (
                EnergySlot::Mechanical,
                "mechanical",
                "J",
                "mechanical work, abs(tau dq) summed over the stance legs",
            ),
            (
                EnergySlot::Model,
                "model",
                "J",
                "integral of eq (1) times the speed",
            ),
        ] {
            add(Slot::Energy(e), &format!("energy_{n}"), u, d);
        }
        let codes: Vec<String> = HALT_CODES
            .iter()
            .enumerate()
            .map(|(i, c)| format!("{i} {c}"))
            .collect();
        add(
            Slot::Halted,
            "halted",
            "code",
            &format!("why the run stopped: -1 running, {}", codes.join(", ")),
        );
        add(
            Slot::HaltedLeg,
            "halted_leg",
            "index",
            "leg of a hip_on_ground, leg_horizontal or slip halt (0-3: LF, RF, LH, RH), else -1",
        );
        add(
            Slot::HaltedRatio,
            "halted_ratio",
            "1",
            "friction ratio abs(F_X) / F_Y of a slip halt, else 0",
        );
        v
    })
}

/// Number of slots of the state vector.
pub fn state_size() -> usize {
    layout().len()
}

/// The float integral of an energy slot (None for the step count, an integer).
fn energy_float(e: &mut EnergyTotals, s: EnergySlot) -> Option<&mut f64> {
    Some(match s {
        EnergySlot::Distance => &mut e.distance,
        EnergySlot::Time => &mut e.time,
        EnergySlot::MuscleHip => &mut e.muscle_hip,
        EnergySlot::MuscleTheta => &mut e.muscle_theta,
        EnergySlot::Basal => &mut e.basal,
        EnergySlot::Mechanical => &mut e.mechanical,
        EnergySlot::Model => &mut e.model,
        EnergySlot::Steps => return None,
    })
}

/// `(code, leg, ratio)` of a halt.
fn halt_code(h: Option<HaltReason>) -> Result<(f64, f64, f64)> {
    Ok(match h {
        None => (-1.0, -1.0, 0.0),
        Some(HaltReason::TrunkOnGround) => (0.0, -1.0, 0.0),
        Some(HaltReason::HipOnGround(i)) => (1.0, f64::from(i), 0.0),
        Some(HaltReason::LegHorizontal(i)) => (2.0, f64::from(i), 0.0),
        Some(HaltReason::NonFinite) => (3.0, -1.0, 0.0),
        Some(HaltReason::Slip { leg, ratio }) => (4.0, f64::from(leg), ratio),
        Some(other) => {
            return Err(Error::invalid(
                "halted",
                format!("state vector: no code for the halt {other}"),
            ))
        }
    })
}

/// The state as its vector (see [`layout`]).
pub(crate) fn to_vector(data: &Data, speed_command: Option<f64>) -> Result<Vec<f64>> {
    let p = Parts::of(data, speed_command);
    let (code, leg, ratio) = halt_code(p.halted)?;
    let mut out = Vec::with_capacity(state_size());
    let mut e = p.energy;
    for (k, s) in layout().iter().enumerate() {
        let count = |n: u64| {
            if n <= MAX_EXACT {
                Ok(n as f64)
            } else {
                Err(Error::value(
                    s.name.clone(),
                    n as f64,
                    format!(
                        "state[{k}] ({}) = {n} is above 2^53, which a float64 vector cannot \
                         hold exactly: use the State object (sim.state) instead",
                        s.name
                    ),
                ))
            }
        };
        out.push(match s.slot {
            Slot::Time => p.time,
            Slot::Steps => count(p.steps)?,
            Slot::SpeedCommand => p.speed_command.unwrap_or(f64::NAN),
            Slot::Position(i) => p.plant.position[i],
            Slot::Velocity(i) => p.plant.velocity[i],
            Slot::Gait => p.gait as f64,
            Slot::DwellSteps => count(p.dwell_steps)?,
            Slot::D1 => p.cpg.d1,
            Slot::D2 => p.cpg.d2,
            Slot::Phase(i) => p.cpg.phase[i],
            Slot::Theta(i) => p.plant.legs[i].theta,
            Slot::Length(i) => p.plant.legs[i].length,
            Slot::FootX(i) => p.plant.legs[i].foot_x,
            Slot::Contact(i) => f64::from(u8::from(p.plant.legs[i].contact)),
            Slot::Energy(es) => match energy_float(&mut e, es) {
                Some(x) => *x,
                None => count(p.energy.steps)?,
            },
            Slot::Halted => code,
            Slot::HaltedLeg => leg,
            Slot::HaltedRatio => ratio,
        });
    }
    Ok(out)
}

/// A bad slot value: a `ParamError` naming the slot (`field` = its name) and the value.
fn slot_error(k: usize, v: f64, rule: &str) -> Error {
    let name = &layout()[k].name;
    Error::value(
        name.clone(),
        v,
        format!("state[{k}] ({name}) must be {rule}, got {}", show(v)),
    )
}

/// A float as Python shows it (`nan`, `inf`, `3.0`).
fn show(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.into()
    } else if v == v.trunc() && v.abs() < 1e16 {
        format!("{v:.1}")
    } else {
        format!("{v}")
    }
}

/// An integer in `[lo, hi]` held exactly by slot `k`.
fn integer(k: usize, v: f64, lo: f64, hi: f64) -> Result<f64> {
    if v.is_finite() && v == v.trunc() && (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        let bound = if hi == MAX_EXACT as f64 {
            "2^53".to_string()
        } else {
            format!("{hi}")
        };
        Err(slot_error(k, v, &format!("an integer in [{lo}, {bound}]")))
    }
}

/// The state of a vector (see [`layout`]): every slot checked by itself (integers,
/// 0/1 contacts, halt codes, finite clock, phases, targets and energies), then the
/// whole by `Data::validate_fields`. What needs a model is checked when a simulator
/// takes it.
pub(crate) fn from_vector(v: &[f64]) -> Result<(Data, Option<f64>)> {
    let n = state_size();
    if v.len() != n {
        return Err(Error::value(
            "state",
            v.len() as f64,
            format!(
                "a state vector holds {n} values (State.layout()), got {}",
                v.len()
            ),
        ));
    }
    let mut p = Parts {
        time: 0.0,
        steps: 0,
        speed_command: None,
        plant: Plant::default(),
        cpg: CpgState {
            phase: [0.0; NUM_LEGS],
            d1: 0.0,
            d2: 0.0,
        },
        gait: 0,
        dwell_steps: 0,
        energy: EnergyTotals::default(),
        halted: None,
    };
    let finite = |k: usize, x: f64| {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(slot_error(k, x, "finite"))
        }
    };
    let count = |k: usize, x: f64| integer(k, x, 0.0, MAX_EXACT as f64).map(|c| c as u64);
    let (mut code, mut leg, mut ratio) = (-1.0, -1.0, 0.0);
    let (mut leg_at, mut ratio_at) = (0, 0);
    for (k, s) in layout().iter().enumerate() {
        let x = v[k];
        match s.slot {
            Slot::Time => p.time = finite(k, x)?,
            Slot::Steps => p.steps = integer(k, x, 0.0, MAX_STEPS as f64)? as u64,
            Slot::SpeedCommand => {
                p.speed_command = if x.is_nan() {
                    None
                } else if (0.0..=MAX_SPEED).contains(&x) {
                    Some(x)
                } else {
                    return Err(slot_error(
                        k,
                        x,
                        &format!("a speed in [0, {MAX_SPEED}] m/s, or NaN for none"),
                    ));
                }
            }
            Slot::Position(i) => p.plant.position[i] = x,
            Slot::Velocity(i) => p.plant.velocity[i] = x,
            Slot::Gait => p.gait = integer(k, x, 0.0, (MAX_GAITS - 1) as f64)? as usize,
            Slot::DwellSteps => p.dwell_steps = count(k, x)?,
            Slot::D1 => p.cpg.d1 = finite(k, x)?,
            Slot::D2 => p.cpg.d2 = finite(k, x)?,
            Slot::Phase(i) => p.cpg.phase[i] = finite(k, x)?,
            Slot::Theta(i) => p.plant.legs[i].theta = x,
            Slot::Length(i) => p.plant.legs[i].length = x,
            Slot::FootX(i) => p.plant.legs[i].foot_x = x,
            Slot::Contact(i) => {
                p.plant.legs[i].contact = match x {
                    0.0 => false,
                    1.0 => true,
                    _ => return Err(slot_error(k, x, "0 or 1")),
                }
            }
            Slot::Energy(es) => match energy_float(&mut p.energy, es) {
                Some(e) => *e = finite(k, x)?,
                None => p.energy.steps = count(k, x)?,
            },
            Slot::Halted => code = integer(k, x, -1.0, 4.0)?,
            Slot::HaltedLeg => (leg, leg_at) = (x, k),
            Slot::HaltedRatio => (ratio, ratio_at) = (x, k),
        }
    }
    let names_a_leg = matches!(code as i64, 1 | 2 | 4);
    let leg_index = if names_a_leg {
        integer(leg_at, leg, 0.0, (NUM_LEGS - 1) as f64)? as u8
    } else {
        if leg.to_bits() != (-1.0_f64).to_bits() {
            return Err(slot_error(leg_at, leg, "-1 (no leg) for this halt code"));
        }
        0
    };
    if code as i64 == 4 {
        if ratio.is_nan() || ratio < 0.0 {
            return Err(slot_error(ratio_at, ratio, "a friction ratio >= 0"));
        }
    } else if ratio.to_bits() != 0 {
        return Err(slot_error(ratio_at, ratio, "0 for this halt code"));
    }
    p.halted = match code as i64 {
        0 => Some(HaltReason::TrunkOnGround),
        1 => Some(HaltReason::HipOnGround(leg_index)),
        2 => Some(HaltReason::LegHorizontal(leg_index)),
        3 => Some(HaltReason::NonFinite),
        4 => Some(HaltReason::Slip {
            leg: leg_index,
            ratio,
        }),
        _ => None,
    };
    Ok((p.data()?, p.speed_command))
}

/// [`check_state`] for a state from a vector: the core's error names its slot.
pub(crate) fn check_vector_state(model: &Model, data: &Data) -> Result<()> {
    let Err(e) = data.validate(model) else {
        return Ok(());
    };
    let slot = match (e.field, e.index) {
        ("time", _) => Some(Slot::Time),
        ("steps", _) => Some(Slot::Steps),
        ("halted", _) => Some(Slot::HaltedLeg),
        ("controller.gait", _) => Some(Slot::Gait),
        ("controller.cpg.phase", Some(i)) => Some(Slot::Phase(i)),
        ("controller.cpg.d1", _) => Some(Slot::D1),
        ("controller.cpg.d2", _) => Some(Slot::D2),
        ("plant.legs.length", Some(i)) => Some(Slot::Length(i)),
        (f, _) => f.strip_prefix("energy.").and_then(|name| {
            layout()
                .iter()
                .find(|s| s.name.strip_prefix("energy_") == Some(name))
                .map(|s| s.slot)
        }),
    };
    let core_path = e.path().to_string();
    let message = e.to_string();
    Err(
        match slot.and_then(|s| layout().iter().position(|x| x.slot == s)) {
            Some(k) => {
                let name = &layout()[k].name;
                Error::value(
                    name.clone(),
                    e.value,
                    message.replacen(&core_path, &format!("state[{k}] ({name})"), 1),
                )
            }
            None => Error::value("state", e.value, format!("state vector: the {message}")),
        },
    )
}

/// A 1-D float64 vector from a Python sequence or array (anything
/// `numpy.asarray(v, dtype=float64)` takes).
pub(crate) fn vector_arg(obj: &Bound<'_, PyAny>) -> Result<Vec<f64>> {
    let py = obj.py();
    if obj.is_none()
        || obj.is_instance_of::<pyo3::types::PyString>()
        || obj.is_instance_of::<PyDict>()
    {
        return Err(Error::type_error(
            "state",
            format!(
                "state must be a 1-D float64 vector (Simulator.get_state()), got {}",
                type_name(obj)
            ),
        ));
    }
    let np = py.import("numpy")?;
    let arr = np
        .call_method1("asarray", (obj, np.getattr("float64")?))
        .map_err(|_| {
            Error::type_error(
                "state",
                format!(
                    "state must be a 1-D float64 vector (Simulator.get_state()), got {}",
                    type_name(obj)
                ),
            )
        })?;
    let ndim: usize = arr.getattr("ndim")?.extract()?;
    if ndim != 1 {
        return Err(Error::value(
            "state",
            ndim as f64,
            format!("state must be a 1-D vector, got an array of {ndim} dimensions"),
        ));
    }
    let arr = arr.cast_into::<PyArray1<f64>>().map_err(PyErr::from)?;
    let ro = arr.readonly();
    Ok(ro.as_array().iter().copied().collect())
}

// ---------------------------------------------------------------------------------------
// State

/// A snapshot of everything that changes during a run (the core's `Data`), and the
/// simulator's last commanded speed: immutable, so it can be kept, compared and restored
/// (`sim.state = saved` restores the command too) for branching experiments. Two
/// simulators restored to the same state and given the same commands stay bit-identical.
///
/// Per-leg values are read-only float64 (or bool) arrays of shape (4,), legs LF, RF, LH,
/// RH; `state.leg("LF")` gives one leg's values. `replace(**changes)` makes a changed
/// copy; `to_vector()` / `State.from_vector(v)` convert to and from the flat float64
/// vector of `Simulator.get_state()` (slots: `State.layout()`). Immutable and hashable;
/// `==` compares every value by its bits; pickles and copies.
#[pyclass(frozen, name = "State", module = "quadgait._core")]
#[derive(Clone)]
pub struct PyState {
    pub(crate) data: Data,
    /// The simulator's last commanded speed when the snapshot was taken, m/s (`None` for a
    /// state that did not come from a simulator).
    pub(crate) speed_command: Option<f64>,
}

/// A `State` as it pickles and compares.
#[derive(Serialize, Deserialize)]
pub struct StateValue {
    data: Data,
    #[serde(default)]
    speed_command: Option<f64>,
}

impl Value for PyState {
    type State = StateValue;
    const NAME: &'static str = "State";
    const REPR: &'static [&'static str] =
        &["time", "steps", "gait", "position", "velocity", "halted"];

    fn state(&self) -> StateValue {
        StateValue {
            data: self.data,
            speed_command: self.speed_command,
        }
    }

    fn from_state(s: StateValue) -> Result<Self> {
        s.data.validate_fields().map_err(|e| core_state_error(&e))?;
        if let Some(v) = s.speed_command {
            if !(0.0..=MAX_SPEED).contains(&v) {
                return Err(Error::value(
                    "state.speed_command",
                    v,
                    format!("state.speed_command must be in [0, {MAX_SPEED}] m/s, got {v}"),
                ));
            }
        }
        Ok(Self {
            data: s.data,
            speed_command: s.speed_command,
        })
    }
}

/// The fields `State.replace` takes, in the order of the docs.
const REPLACEABLE: [&str; 16] = [
    "time",
    "steps",
    "speed_command",
    "position",
    "velocity",
    "gait",
    "dwell_steps",
    "d1",
    "d2",
    "phase",
    "theta",
    "length",
    "foot_x",
    "contact",
    "energy",
    "halted",
];

/// A count argument (a Python int or numpy integer, not a bool) named `field`.
fn count_arg(obj: &Bound<'_, PyAny>, field: &str) -> Result<u64> {
    if obj.is_instance_of::<PyBool>() || !obj.hasattr("__index__")? {
        return Err(Error::type_error(
            field,
            format!("{field} must be an int, got {}", type_name(obj)),
        ));
    }
    let i: i128 = obj.extract().map_err(|_| {
        Error::type_error(
            field,
            format!("{field} must be an int, got {}", type_name(obj)),
        )
    })?;
    u64::try_from(i)
        .ok()
        .filter(|&n| n <= MAX_EXACT)
        .ok_or_else(|| {
            Error::value(
                field,
                i as f64,
                format!("{field} must be an integer in [0, 2^53], got {i}"),
            )
        })
}

impl PyState {
    fn replaced(&self, changes: &Bound<'_, PyDict>) -> Result<Self> {
        let mut p = Parts::of(&self.data, self.speed_command);
        for (k, v) in changes.iter() {
            let name: String = k.extract()?;
            let field = format!("state.{name}");
            let f = field.as_str();
            match name.as_str() {
                "time" => p.time = float_arg(&v, f)?,
                "steps" => p.steps = count_arg(&v, f)?,
                "speed_command" => {
                    p.speed_command = if v.is_none() {
                        None
                    } else {
                        Some(crate::sim::speed_value(&v, f)?)
                    }
                }
                "position" => p.plant.position = floats(&v, f)?,
                "velocity" => p.plant.velocity = floats(&v, f)?,
                "gait" => p.gait = count_arg(&v, f)? as usize,
                "dwell_steps" => p.dwell_steps = count_arg(&v, f)?,
                "d1" => p.cpg.d1 = float_arg(&v, f)?,
                "d2" => p.cpg.d2 = float_arg(&v, f)?,
                "phase" => p.cpg.phase = floats(&v, f)?,
                "theta" | "length" | "foot_x" => {
                    let x: [f64; NUM_LEGS] = floats(&v, f)?;
                    for (leg, x) in p.plant.legs.iter_mut().zip(x) {
                        *match name.as_str() {
                            "theta" => &mut leg.theta,
                            "length" => &mut leg.length,
                            _ => &mut leg.foot_x,
                        } = x;
                    }
                }
                "contact" => {
                    let c = bools(&v, f)?;
                    for (leg, c) in p.plant.legs.iter_mut().zip(c) {
                        leg.contact = c;
                    }
                }
                "energy" => p.energy = energy_with(&p.energy, &v)?,
                "halted" => {
                    p.halted = if v.is_none() {
                        None
                    } else {
                        Some(from_py(&v, f)?)
                    }
                }
                _ => {
                    return Err(Error::type_error(
                        name.clone(),
                        format!(
                            "State.replace() got an unexpected keyword argument '{name}'; \
                             the fields are {}",
                            REPLACEABLE.join(", ")
                        ),
                    ))
                }
            }
        }
        Ok(Self {
            data: p.data()?,
            speed_command: p.speed_command,
        })
    }
}

/// The energy integrals with the entries of the dict `changes` in place.
fn energy_with(e: &EnergyTotals, changes: &Bound<'_, PyAny>) -> Result<EnergyTotals> {
    let d = changes.cast::<PyDict>().map_err(|_| {
        Error::type_error(
            "state.energy",
            format!(
                "state.energy must be a dict of energy integrals, got {}",
                type_name(changes)
            ),
        )
    })?;
    let mut table = to_toml_value(e)?;
    let keys: Vec<String> = table
        .as_table()
        .map(|t| t.keys().cloned().collect())
        .unwrap_or_default();
    for (k, v) in d.iter() {
        let key: String = k.extract()?;
        let field = format!("state.energy.{key}");
        let Some(slot) = table.as_table_mut().and_then(|t| t.get_mut(&key)) else {
            return Err(Error::invalid(
                field,
                format!(
                    "state.energy has no integral {key:?}; the integrals are {}",
                    keys.join(", ")
                ),
            ));
        };
        *slot = py_to_toml(&v, &field)?;
    }
    from_toml_value(table, "state.energy")
}

/// A leg from a name ("LF", "RF", "LH", "RH") or an index 0-3.
fn leg_arg(leg: &Bound<'_, PyAny>) -> Result<usize> {
    let names = LEG_NAMES.join(", ");
    if let Ok(s) = leg.extract::<String>() {
        return LEG_NAMES.iter().position(|n| *n == s).ok_or_else(|| {
            Error::invalid(
                "leg",
                format!("leg must be one of {names} (or an index 0-3), got '{s}'"),
            )
        });
    }
    if !leg.is_instance_of::<PyBool>() {
        if let Ok(i) = leg.extract::<i64>() {
            return usize::try_from(i)
                .ok()
                .filter(|&i| i < NUM_LEGS)
                .ok_or_else(|| {
                    Error::value(
                        "leg",
                        i as f64,
                        format!("leg must be an index 0-3 ({names}) or a name, got {i}"),
                    )
                });
        }
    }
    Err(Error::type_error(
        "leg",
        format!(
            "leg must be a leg name ({names}) or an index 0-3, got {}",
            type_name(leg)
        ),
    ))
}

value_class! {
    PyState as s, py;
    getters {
        /// Simulated time, s: `steps * dt`.
        time => s.data.time;
        /// Steps taken.
        steps => s.data.steps;
        /// Trunk pose (X, Y, psi), shape (3,): m, m, rad (psi from the downward vertical,
        /// pi/2 level).
        position => s.data.plant.position;
        /// Trunk velocity (Xdot, Ydot, psidot), shape (3,): m/s, m/s, rad/s.
        velocity => s.data.plant.velocity;
        /// Ladder index of the current gait.
        gait => s.data.gait().index();
        /// Oscillator phases, rad in [0, 2 pi), shape (4,): legs LF, RF, LH, RH.
        phase => s.data.controller.cpg().phase;
        /// Phase-difference target D1 (right minus left), rad.
        d1 => s.data.controller.cpg().d1;
        /// Phase-difference target D2 (fore minus ipsilateral hind), rad.
        d2 => s.data.controller.cpg().d2;
        /// Steps still to come before the switching rule may switch again (the dwell after
        /// a switch, counted in steps: there is one clock, `steps * dt`).
        dwell_steps => s.data.controller.dwell_steps();
        /// Leg angles theta, rad from the downward vertical, positive with the foot behind
        /// the hip, shape (4,): legs LF, RF, LH, RH.
        theta => s.data.plant.legs.map(|l| l.theta);
        /// Leg lengths r (hip to foot), m, shape (4,).
        length => s.data.plant.legs.map(|l| l.length);
        /// Foot positions along X of the stance legs, m, shape (4,) (stale for swing legs).
        foot_x => s.data.plant.legs.map(|l| l.foot_x);
        /// Whether each foot is on the ground, bool array of shape (4,).
        contact => s.data.plant.legs.map(|l| l.contact);
        /// The energy integrals since the start as a dict: distance m, steps, time s,
        /// muscle_hip, muscle_theta, basal, mechanical and model J.
        energy => crate::convert::to_py(py, &s.data.energy).map_err(PyErr::from);
        /// Why the run stopped, or None while it runs.
        halted => s.data.halted.map(|h| h.to_string());
        /// The simulator's last commanded speed when the snapshot was taken, m/s (None for
        /// a state built otherwise); restoring the state restores it.
        speed_command => s.speed_command;
    }
    methods {
        /// One leg's values (`LegState`): `leg` is a name ("LF", "RF", "LH", "RH") or an
        /// index 0-3.
        fn leg(&self, leg: &Bound<'_, PyAny>) -> Result<PyLegState> {
            let i = leg_arg(leg)?;
            Ok(PyLegState {
                index: i as u8,
                leg: self.data.plant.legs[i],
                phase: self.data.controller.cpg().phase[i],
            })
        }

        /// A new state with the named fields changed, the rest as here: `time` (s),
        /// `steps`, `speed_command` (m/s or None), `position`, `velocity` (3 values),
        /// `gait` (ladder index), `dwell_steps`, `d1`, `d2` (rad), per leg (4 values)
        /// `phase`, `theta` (rad), `length`, `foot_x` (m), `contact` (bools), `energy` (a
        /// dict of the integrals to change) and `halted` (None, or a halt as `to_dict()`
        /// writes it). An unknown name raises TypeError; what needs no model is checked
        /// here (`Data::validate_fields`), the rest when a simulator takes the state (for
        /// example `time` must stay `steps * dt`).
        #[pyo3(signature = (**changes))]
        fn replace(&self, changes: Option<&Bound<'_, PyDict>>) -> Result<Self> {
            match changes {
                Some(c) => self.replaced(c),
                None => Ok(self.clone()),
            }
        }

        /// What a controller observes in this state (`Observation`).
        fn observation(&self) -> PyObservation {
            PyObservation {
                inner: self.data.plant.observe(),
            }
        }

        /// The state as the flat float64 vector of `Simulator.get_state()` (slots:
        /// `State.layout()`; `speed_command` NaN when there is none).
        fn to_vector<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyArray1<f64>>> {
            Ok(PyArray1::from_vec(py, to_vector(&self.data, self.speed_command)?))
        }

        /// A state from a vector of `to_vector()` or `Simulator.get_state()`: each slot is
        /// checked (integers, 0/1 contacts, halt codes, finite values where the model needs
        /// them), then what needs no model; the rest when a simulator takes it. A bad
        /// vector raises ParamError naming the slot and its value.
        #[classmethod]
        fn from_vector(
            _cls: &Bound<'_, pyo3::types::PyType>,
            vector: &Bound<'_, PyAny>,
        ) -> Result<Self> {
            let (data, speed_command) = from_vector(&vector_arg(vector)?)?;
            Ok(Self {
                data,
                speed_command,
            })
        }

        /// The slots of the state vector, in order: `(name, unit, description)` tuples
        /// (see docs/MODEL.md or the Python API docs). Counts, the gait index, the 0/1
        /// contacts and the halt code are whole numbers, exact in float64.
        #[staticmethod]
        fn layout<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
            layout_tuple(py)
        }

        /// The state as a nested dict (round-trips through `State.from_dict`), the
        /// commanded speed under `speed_command` when there is one.
        fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            let d = to_py(py, &self.data)?;
            if let Some(v) = self.speed_command {
                d.set_item("speed_command", v)?;
            }
            Ok(d)
        }

        /// A state from `to_dict()` output. What needs no model is checked here (the step
        /// count, a halt naming a leg of the body); the rest when it is given to a
        /// simulator.
        #[classmethod]
        fn from_dict(
            _cls: &Bound<'_, pyo3::types::PyType>,
            d: &Bound<'_, PyAny>,
        ) -> Result<Self> {
            let Ok(dict) = d.cast::<PyDict>() else {
                return Err(Error::type_error(
                    "state",
                    format!("state must be a dict, got {}", type_name(d)),
                ));
            };
            let dict = dict.copy()?;
            let speed_command = match dict.get_item("speed_command")? {
                Some(v) => {
                    dict.del_item("speed_command")?;
                    Some(crate::sim::speed_value(&v, "state.speed_command")?)
                }
                None => None,
            };
            let data: Data = from_py(dict.as_any(), "state")?;
            data.validate_fields().map_err(|e| core_state_error(&e))?;
            Ok(Self {
                data,
                speed_command,
            })
        }

        /// The same state (states are immutable).
        fn copy(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
            slf
        }
    }
}

/// `State.layout()`: `(name, unit, description)` per slot.
pub(crate) fn layout_tuple(py: Python<'_>) -> PyResult<Bound<'_, PyTuple>> {
    let items: Vec<Bound<'_, PyTuple>> = layout()
        .iter()
        .map(|s| (s.name.as_str(), s.unit, s.description.as_str()).into_pyobject(py))
        .collect::<PyResult<_>>()?;
    PyTuple::new(py, items)
}

// ---------------------------------------------------------------------------------------
// LegState

/// One leg of a `State` (`state.leg("LF")`): its angle, length, foot, contact and
/// oscillator phase. Immutable and hashable; `==` compares every value by its bits;
/// pickles and copies.
#[pyclass(frozen, name = "LegState", module = "quadgait._core")]
#[derive(Clone, Serialize, Deserialize)]
pub struct PyLegState {
    index: u8,
    leg: LegState,
    phase: f64,
}

impl Value for PyLegState {
    type State = Self;
    const NAME: &'static str = "LegState";
    const REPR: &'static [&'static str] =
        &["name", "theta", "length", "foot_x", "contact", "phase"];

    fn state(&self) -> Self {
        self.clone()
    }

    fn from_state(s: Self) -> Result<Self> {
        if usize::from(s.index) >= NUM_LEGS {
            return Err(Error::value(
                "leg_state.index",
                f64::from(s.index),
                format!("leg_state.index must be an index below 4, got {}", s.index),
            ));
        }
        Ok(s)
    }
}

to_value_pyclass!(PyLegState);

value_class! {
    PyLegState as s, py;
    getters {
        /// The leg's name: "LF", "RF", "LH" or "RH".
        name => quadgait_core::leg_name(s.index);
        /// The leg's index 0-3 (LF, RF, LH, RH): its column in per-leg arrays.
        index => s.index;
        /// Leg angle theta, rad from the downward vertical, positive with the foot behind
        /// the hip.
        theta => s.leg.theta;
        /// Leg length r (hip to foot), m.
        length => s.leg.length;
        /// Foot position along X while in stance, m (stale in swing).
        foot_x => s.leg.foot_x;
        /// Whether the foot is on the ground.
        contact => s.leg.contact;
        /// Oscillator phase, rad in [0, 2 pi).
        phase => s.phase;
    }
    methods {}
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> (Model, Data) {
        let model = Model::new(quadgait_core::Params::default()).unwrap();
        let mut data = Data::new(&model, 1, 3.0).unwrap();
        for _ in 0..1234 {
            quadgait_core::step(&model, &mut data, 3.3).unwrap();
        }
        (model, data)
    }

    #[test]
    fn the_layout_names_every_slot_once_and_has_a_unit_for_each() {
        let l = layout();
        let mut names: Vec<&str> = l.iter().map(|s| s.name.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), l.len());
        assert!(l
            .iter()
            .all(|s| !s.unit.is_empty() && !s.description.is_empty()));
        assert_eq!(l.len(), 44);
    }

    #[test]
    fn a_vector_round_trips_every_state_bit_for_bit() {
        let (model, data) = sample();
        for halted in [
            None,
            Some(HaltReason::TrunkOnGround),
            Some(HaltReason::HipOnGround(2)),
            Some(HaltReason::LegHorizontal(3)),
            Some(HaltReason::NonFinite),
            Some(HaltReason::Slip {
                leg: 1,
                ratio: 1.75,
            }),
        ] {
            let d = Data { halted, ..data };
            for speed in [None, Some(3.3), Some(0.0)] {
                let v = to_vector(&d, speed).unwrap();
                let (back, s) = from_vector(&v).unwrap();
                assert!(crate::convert::serde_bits_eq(&back, &d));
                assert_eq!(s.map(f64::to_bits), speed.map(f64::to_bits));
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&to_vector(&back, s).unwrap()), bits(&v));
            }
        }
        check_vector_state(&model, &data).unwrap();
    }

    #[test]
    fn halt_codes_are_the_halts_serde_names() {
        for h in [
            HaltReason::TrunkOnGround,
            HaltReason::HipOnGround(2),
            HaltReason::LegHorizontal(3),
            HaltReason::NonFinite,
            HaltReason::Slip {
                leg: 1,
                ratio: 1.75,
            },
        ] {
            let code = halt_code(Some(h)).unwrap().0 as usize;
            let tag = match to_toml_value(&h).unwrap() {
                toml::Value::String(s) => s,
                toml::Value::Table(t) => t.keys().next().unwrap().clone(),
                other => panic!("{other:?}"),
            };
            assert_eq!(HALT_CODES[code], tag);
        }
    }

    #[test]
    fn the_energy_slots_map_to_the_integrals() {
        let (_, data) = sample();
        let v = to_vector(&data, None).unwrap();
        let at = |n: &str| v[layout().iter().position(|s| s.name == n).unwrap()];
        let e = &data.energy;
        assert_eq!(at("energy_distance"), e.distance);
        assert_eq!(at("energy_steps"), e.steps as f64);
        assert_eq!(at("energy_time"), e.time);
        assert_eq!(at("energy_muscle_hip"), e.muscle_hip);
        assert_eq!(at("energy_muscle_theta"), e.muscle_theta);
        assert_eq!(at("energy_basal"), e.basal);
        assert_eq!(at("energy_mechanical"), e.mechanical);
        assert_eq!(at("energy_model"), e.model);
    }
}
