//! `quadgait.Event`: one touch-down, lift-off, gait switch or halt, with its time.

use crate::convert::{
    from_toml_value, py_to_toml, reduce_to, serde_bits_eq, serde_bits_hash, type_name,
};
use crate::errors::{Error, Result};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use quadgait_core::Event;
use quadgait_scenario::EventRecord;
use serde::{Deserialize, Serialize};

/// Something that happened during a run: `kind` is "touch_down", "lift_off", "switch" or
/// "halt"; `time` (s) is the end of the step that reported it. Fields that do not apply to
/// the kind are None. Immutable and hashable; `==` compares every value by its bits (NaN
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

#[pymethods]
#[allow(clippy::wrong_self_convention)]
impl PyEvent {
    /// Time at the end of the step that reported the event, s.
    #[getter]
    fn time(&self) -> f64 {
        self.time
    }

    /// "touch_down", "lift_off", "switch" or "halt".
    #[getter]
    fn kind(&self) -> &'static str {
        match self.event {
            Event::TouchDown { .. } => "touch_down",
            Event::LiftOff { .. } => "lift_off",
            Event::Switch(_) => "switch",
            Event::Halt(_) => "halt",
            _ => "other",
        }
    }

    /// Leg index 0..3 (LF, RF, LH, RH) of a touch-down, a lift-off or a halt that names a
    /// leg (a fall of its hip or leg, a slip), else None.
    #[getter]
    fn leg(&self) -> Option<u8> {
        match self.event {
            Event::TouchDown { leg, .. } | Event::LiftOff { leg } => Some(leg),
            Event::Halt(h) => h.leg(),
            _ => None,
        }
    }

    /// Leg name ("LF", "RF", "LH", "RH") of a touch-down, a lift-off or a halt that names a
    /// leg, else None.
    #[getter]
    fn leg_name(&self) -> Option<&'static str> {
        self.leg().map(quadgait_core::leg_name)
    }

    /// Foot position along X of a touch-down, m, else None.
    #[getter]
    fn foot_x(&self) -> Option<f64> {
        match self.event {
            Event::TouchDown { foot_x, .. } => Some(foot_x),
            _ => None,
        }
    }

    /// Ladder index of the gait a switch left, else None.
    #[getter]
    fn from_gait(&self) -> Option<u8> {
        match self.event {
            Event::Switch(s) => Some(s.from.index() as u8),
            _ => None,
        }
    }

    /// Ladder index of the gait a switch entered, else None.
    #[getter]
    fn to_gait(&self) -> Option<u8> {
        match self.event {
            Event::Switch(s) => Some(s.to.index() as u8),
            _ => None,
        }
    }

    /// Name of the gait a switch left, else None.
    #[getter]
    fn from_name(&self) -> Option<String> {
        self.names.as_ref().map(|n| n.0.clone())
    }

    /// Name of the gait a switch entered, else None.
    #[getter]
    fn to_name(&self) -> Option<String> {
        self.names.as_ref().map(|n| n.1.clone())
    }

    /// Speed the switching rule read at a switch, m/s, else None.
    #[getter]
    fn speed(&self) -> Option<f64> {
        match self.event {
            Event::Switch(s) => Some(s.speed),
            _ => None,
        }
    }

    /// Eq (1) at that speed in the gait left, J/m (switches only).
    #[getter]
    fn energy(&self) -> Option<f64> {
        match self.event {
            Event::Switch(s) => Some(s.energy),
            _ => None,
        }
    }

    /// Eq (15) amplitude at that speed in the gait left, rad (switches only).
    #[getter]
    fn amplitude(&self) -> Option<f64> {
        match self.event {
            Event::Switch(s) => Some(s.amplitude),
            _ => None,
        }
    }

    /// Why the run stopped (halts only), for example "fall: the trunk reached the ground".
    #[getter]
    fn reason(&self) -> Option<String> {
        match self.event {
            Event::Halt(h) => Some(h.to_string()),
            _ => None,
        }
    }

    /// The event as a dict (the fields that apply to its kind).
    pub fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("time", self.time)?;
        d.set_item("kind", self.kind())?;
        match self.event {
            Event::TouchDown { leg, foot_x } => {
                d.set_item("leg", leg)?;
                d.set_item("leg_name", self.leg_name())?;
                d.set_item("foot_x", foot_x)?;
            }
            Event::LiftOff { leg } => {
                d.set_item("leg", leg)?;
                d.set_item("leg_name", self.leg_name())?;
            }
            Event::Switch(s) => {
                d.set_item("from_gait", s.from.index())?;
                d.set_item("to_gait", s.to.index())?;
                d.set_item("from_name", self.from_name())?;
                d.set_item("to_name", self.to_name())?;
                d.set_item("speed", s.speed)?;
                d.set_item("energy", s.energy)?;
                d.set_item("amplitude", s.amplitude)?;
            }
            Event::Halt(_) => d.set_item("reason", self.reason())?,
            _ => {}
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        match self.event {
            Event::TouchDown { foot_x, .. } => format!(
                "Event(time={}, kind='touch_down', leg='{}', foot_x={})",
                self.time,
                self.leg_name().unwrap_or("?"),
                foot_x
            ),
            Event::LiftOff { .. } => format!(
                "Event(time={}, kind='lift_off', leg='{}')",
                self.time,
                self.leg_name().unwrap_or("?")
            ),
            Event::Switch(s) => format!(
                "Event(time={}, kind='switch', from='{}', to='{}', speed={})",
                self.time,
                self.from_name().unwrap_or_default(),
                self.to_name().unwrap_or_default(),
                s.speed
            ),
            Event::Halt(h) => format!("Event(time={}, kind='halt', reason='{h}')", self.time),
            _ => format!("Event(time={})", self.time),
        }
    }

    /// Bit-for-bit equality of every value (NaN equals NaN, 0.0 differs from -0.0).
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyEvent>()
            .map(|o| serde_bits_eq(o.get(), self))
            .unwrap_or(false)
    }

    /// A hash of the values' bits, consistent with `==`.
    fn __hash__(&self) -> Result<u64> {
        serde_bits_hash(self)
    }

    fn __copy__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __deepcopy__<'py>(slf: PyRef<'py, Self>, _memo: &Bound<'py, PyAny>) -> PyRef<'py, Self> {
        slf
    }

    /// Pickling: rebuilt by `Event._from_state` from its serde dict.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyAny>,))> {
        reduce_to(slf.as_any(), "_from_state", slf.get())
    }

    /// The event from the dict `__reduce__` makes (for pickle).
    #[staticmethod]
    fn _from_state(state: &Bound<'_, PyAny>) -> Result<Self> {
        if !state.is_instance_of::<PyDict>() {
            return Err(Error::type_error(
                "event",
                format!("event state must be a dict, got {}", type_name(state)),
            ));
        }
        from_toml_value(py_to_toml(state, "event")?, "event")
    }
}
