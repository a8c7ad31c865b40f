//! `quadgait.Event`: one touch-down, lift-off, gait switch or halt, with its time.

use crate::errors::Result;
use crate::value::{to_value_pyclass, value_class, Value};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use quadgait_core::{Event, GaitSwitch};
use quadgait_scenario::EventRecord;
use serde::{Deserialize, Serialize};

/// Something that happened during a run: `kind` is "touch_down", "lift_off", "switch" or
/// "halt"; `time` (s) is the end of the step that reported it. Fields that do not apply to
/// the kind are None (and left out of the repr). Immutable and hashable; `==` compares every value by its bits (NaN
/// equals NaN); pickles and copies.
#[pyclass(frozen, name = "Event", module = "quadgait._core")]
#[derive(Clone, Serialize, Deserialize)]
pub struct PyEvent {
    pub(crate) time: f64,
    pub(crate) event: Event,
    /// Gait names of a switch (from, to).
    #[serde(default)]
    pub(crate) names: Option<(String, String)>,
}

impl PyEvent {
    /// An event; `gait_names` resolves switch indices to names.
    pub fn new(e: &EventRecord, gait_names: &[String]) -> Self {
        let names = match e.event {
            Event::Switch(s) => Some((
                gait_names.get(s.from.index()).cloned().unwrap_or_default(),
                gait_names.get(s.to.index()).cloned().unwrap_or_default(),
            )),
            _ => None,
        };
        Self {
            time: e.time,
            event: e.event,
            names,
        }
    }
}

impl Value for PyEvent {
    type State = Self;
    const NAME: &'static str = "Event";
    const REPR: &'static [&'static str] = &[
        "time",
        "kind",
        "leg_name",
        "foot_x",
        "from_name",
        "to_name",
        "speed",
        "reason",
    ];

    fn state(&self) -> Self {
        self.clone()
    }

    fn from_state(s: Self) -> Result<Self> {
        Ok(s)
    }
}

to_value_pyclass!(PyEvent);

impl PyEvent {
    fn kind_str(&self) -> &'static str {
        match self.event {
            Event::TouchDown { .. } => "touch_down",
            Event::LiftOff { .. } => "lift_off",
            Event::Switch(_) => "switch",
            Event::Halt(_) => "halt",
            _ => "other",
        }
    }

    fn leg_index(&self) -> Option<u8> {
        match self.event {
            Event::TouchDown { leg, .. } | Event::LiftOff { leg } => Some(leg),
            Event::Halt(h) => h.leg(),
            _ => None,
        }
    }

    fn switch(&self) -> Option<GaitSwitch> {
        match self.event {
            Event::Switch(s) => Some(s),
            _ => None,
        }
    }

    fn left_name(&self) -> Option<String> {
        self.names.as_ref().map(|n| n.0.clone())
    }

    fn entered_name(&self) -> Option<String> {
        self.names.as_ref().map(|n| n.1.clone())
    }

    /// The event as a dict (the fields that apply to its kind).
    pub fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("time", self.time)?;
        d.set_item("kind", self.kind_str())?;
        let leg_name = self.leg_index().map(quadgait_core::leg_name);
        match self.event {
            Event::TouchDown { leg, foot_x } => {
                d.set_item("leg", leg)?;
                d.set_item("leg_name", leg_name)?;
                d.set_item("foot_x", foot_x)?;
            }
            Event::LiftOff { leg } => {
                d.set_item("leg", leg)?;
                d.set_item("leg_name", leg_name)?;
            }
            Event::Switch(s) => {
                d.set_item("from_gait", s.from.index())?;
                d.set_item("to_gait", s.to.index())?;
                d.set_item("from_name", self.left_name())?;
                d.set_item("to_name", self.entered_name())?;
                d.set_item("speed", s.speed)?;
                d.set_item("energy", s.energy)?;
                d.set_item("amplitude", s.amplitude)?;
            }
            Event::Halt(h) => d.set_item("reason", h.to_string())?,
            _ => {}
        }
        Ok(d)
    }
}

value_class! {
    PyEvent as s, py;
    getters {
        /// Time at the end of the step that reported the event, s.
        time => s.time;
        /// "touch_down", "lift_off", "switch" or "halt".
        kind => s.kind_str();
        /// Leg index 0..3 (LF, RF, LH, RH) of a touch-down, a lift-off or a halt that names
        /// a leg (a fall of its hip or leg, a slip), else None.
        leg => s.leg_index();
        /// Leg name ("LF", "RF", "LH", "RH") of a touch-down, a lift-off or a halt that
        /// names a leg, else None.
        leg_name => s.leg_index().map(quadgait_core::leg_name);
        /// Foot position along X of a touch-down, m, else None.
        foot_x => match s.event {
            Event::TouchDown { foot_x, .. } => Some(foot_x),
            _ => None,
        };
        /// Ladder index of the gait a switch left, else None.
        from_gait => s.switch().map(|w| w.from.index());
        /// Ladder index of the gait a switch entered, else None.
        to_gait => s.switch().map(|w| w.to.index());
        /// Name of the gait a switch left, else None.
        from_name => s.left_name();
        /// Name of the gait a switch entered, else None.
        to_name => s.entered_name();
        /// Speed the switching rule read at a switch, m/s, else None.
        speed => s.switch().map(|w| w.speed);
        /// Eq (1) at that speed in the gait left, J/m (switches only).
        energy => s.switch().map(|w| w.energy);
        /// Eq (15) amplitude at that speed in the gait left, rad (switches only).
        amplitude => s.switch().map(|w| w.amplitude);
        /// Why the run stopped (halts only), for example "fall: the trunk reached the
        /// ground".
        reason => match s.event {
            Event::Halt(h) => Some(h.to_string()),
            _ => None,
        };
    }
    methods {
        /// The event as a dict (the fields that apply to its kind).
        #[pyo3(name = "to_dict")]
        fn py_to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
            self.to_dict(py)
        }
    }
}
