//! The one place where errors become Python exceptions.
//!
//! Every fallible function of the binding returns [`Error`]; `impl From<Error> for PyErr`
//! below decides the Python class. The classes (re-exported by `quadgait`):
//! - `quadgait.ParamError(ValueError)`: a parameter or an input value is invalid; carries
//!   `field` (dotted key path, `str`) and `value` (the offending number, or `None`).
//! - `quadgait.SimulationError(RuntimeError)`: a run fell or diverged under `strict=True`,
//!   or a stopped simulation was stepped; carries `reason` (`str`) and `time` (s).
//! - `quadgait.ScenarioError(ParamError)`: a scenario file or dict is invalid.
//! - `quadgait.SweepError(ParamError)`: a sweep definition (file, text or dict) is invalid,
//!   or task results do not belong to their sweep; `field` is the key path
//!   (`transition_map.v_max`, `grid.body.mass`, `cost_table.speeds[1]`).
//! - `TypeError`: a value of the wrong type (the message names the field).
//! - `OSError` (`FileNotFoundError`, ...): a file could not be read.

use pyo3::exceptions::{PyOSError, PyRuntimeError, PyTypeError};
use pyo3::prelude::*;
use pyo3::PyErr;
use quadgait_core::{HaltReason, ParamError, Rule, StepError};

/// Python exception classes defined by the extension.
pub mod exc {
    use pyo3::exceptions::{PyRuntimeError, PyValueError};
    pyo3::create_exception!(
        quadgait,
        ParamError,
        PyValueError,
        "An invalid parameter or input value. `field` names it (dotted key path, for example \
         `body.mass`), `value` holds the offending number (or None)."
    );
    pyo3::create_exception!(
        quadgait,
        SimulationError,
        PyRuntimeError,
        "A run that fell or diverged under `strict=True`, or a step asked of a stopped \
         simulation. `reason` says why, `time` when (s); `result`, when set, holds the run \
         up to the fall."
    );
    pyo3::create_exception!(
        quadgait,
        ScenarioError,
        ParamError,
        "An invalid scenario (file or dict): `field` names the key path."
    );
    pyo3::create_exception!(
        quadgait,
        SweepError,
        ParamError,
        "An invalid sweep definition (file, TOML text or dict), or task results that do not \
         belong to their sweep: `field` names the key path (for example \
         `transition_map.v_max`, `grid.body.mass`, `cost_table.speeds[1]`)."
    );
}

/// Every error of the binding.
#[derive(Debug)]
pub enum Error {
    /// A core parameter error (field, value, rule).
    Param(ParamError),
    /// A refused step.
    Step(StepError),
    /// A run fell or diverged and the caller asked for `strict`.
    Fell {
        /// Why.
        reason: HaltReason,
        /// Simulated time of the fall, s.
        time: f64,
    },
    /// A value of the wrong type: `field` and a one-line message.
    Type {
        /// Dotted key path.
        field: String,
        /// What was wrong, one line.
        message: String,
    },
    /// A value of the right type that is not acceptable (out of range, unknown key...).
    Value {
        /// Dotted key path.
        field: String,
        /// The number, when there is one.
        value: Option<f64>,
        /// One line, naming the field.
        message: String,
    },
    /// A scenario error from `quadgait-scenario` (already one line naming the key).
    Scenario {
        /// Key path when known.
        field: String,
        /// One line.
        message: String,
    },
    /// A sweep error from `quadgait-sweep` (already one line naming the key).
    Sweep {
        /// Key path when known.
        field: String,
        /// One line.
        message: String,
    },
    /// A file that could not be read or written.
    Io {
        /// The path.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// An exception raised by Python code the binding called (a speed callable).
    Python(PyErr),
}

/// Result of the binding's functions.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// A type error on `field`.
    pub fn type_error(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Type {
            field: field.into(),
            message: message.into(),
        }
    }

    /// A value error on `field` with the offending number.
    pub fn value(field: impl Into<String>, value: f64, message: impl Into<String>) -> Self {
        Self::Value {
            field: field.into(),
            value: Some(value),
            message: message.into(),
        }
    }

    /// A value error on `field` without a number (unknown key, bad string...).
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Value {
            field: field.into(),
            value: None,
            message: message.into(),
        }
    }
}

impl From<ParamError> for Error {
    fn from(e: ParamError) -> Self {
        Self::Param(e)
    }
}

impl From<StepError> for Error {
    fn from(e: StepError) -> Self {
        Self::Step(e)
    }
}

impl From<quadgait_sweep::SweepError> for Error {
    fn from(e: quadgait_sweep::SweepError) -> Self {
        use quadgait_sweep::SweepError as S;
        match e {
            S::Read { path, source } => Error::Io {
                path: path.display().to_string(),
                source,
            },
            S::Output(o) => o.into(),
            S::Step { source, .. } => Error::Step(source),
            other => Error::Sweep {
                field: sweep_field(&other),
                message: other.to_string(),
            },
        }
    }
}

impl From<quadgait_figures::FigureError> for Error {
    /// A sweep plot that could not be drawn or written (`SweepResult.write`): a file that
    /// cannot be written is an `OSError`, anything else a `SweepError`.
    fn from(e: quadgait_figures::FigureError) -> Self {
        use quadgait_figures::FigureError as F;
        match e {
            F::Io {
                path,
                action,
                message,
            } => Error::Io {
                path: path.display().to_string(),
                source: std::io::Error::other(format!("cannot {action}: {message}")),
            },
            other => Error::Sweep {
                field: String::new(),
                message: other.to_string(),
            },
        }
    }
}

/// The key a sweep error is about; for an unknown or missing key at the top level (where
/// the path is empty) that key itself, read from serde's message.
fn sweep_field(e: &quadgait_sweep::SweepError) -> String {
    if let Some(k) = e.key().filter(|k| *k != ".") {
        return k.to_string();
    }
    let msg = e.to_string();
    ["unknown field `", "missing field `"]
        .iter()
        .find_map(|pat| msg.split_once(pat))
        .and_then(|(_, rest)| rest.split_once('`'))
        .map_or_else(String::new, |(k, _)| k.to_string())
}

impl From<PyErr> for Error {
    fn from(e: PyErr) -> Self {
        Self::Python(e)
    }
}

/// The dotted path of a core parameter error, with its index (`body.hip_offset[2]`,
/// `gaits[1].beta`), as its `Display` writes it.
fn param_field(e: &ParamError) -> String {
    e.path().to_string()
}

/// Builds an exception of class `T` with attributes set on the instance.
fn with_attrs<T: pyo3::PyTypeInfo>(message: String, attrs: &[(&str, Attr)]) -> PyErr {
    Python::attach(|py| {
        let err = PyErr::new::<T, _>(message);
        let value = err.value(py);
        for (name, a) in attrs {
            // Setting an attribute on a fresh exception instance cannot fail in practice;
            // if it did, the exception would still carry its message.
            let _ = match a {
                Attr::Str(s) => value.setattr(*name, s.as_str()),
                Attr::Float(v) => value.setattr(*name, *v),
                Attr::None => value.setattr(*name, py.None()),
            };
        }
        err
    })
}

enum Attr {
    Str(String),
    Float(f64),
    None,
}

fn opt(v: Option<f64>) -> Attr {
    v.map_or(Attr::None, Attr::Float)
}

/// The offending number of a message that ends `..., got -1` (every range message of
/// the project does), so that `.value` is set whenever the message shows one.
fn value_in(message: &str) -> Option<f64> {
    let tail = message.rsplit_once(", got ")?.1.trim();
    match tail {
        "NaN" | "nan" => Some(f64::NAN),
        "inf" => Some(f64::INFINITY),
        "-inf" => Some(f64::NEG_INFINITY),
        t => t.parse::<f64>().ok(),
    }
}

impl From<Error> for PyErr {
    fn from(e: Error) -> PyErr {
        match e {
            Error::Param(p) => with_attrs::<exc::ParamError>(
                p.to_string(),
                &[
                    ("field", Attr::Str(param_field(&p))),
                    (
                        "value",
                        opt((!matches!(p.rule, Rule::UnknownGait)).then_some(p.value)),
                    ),
                ],
            ),
            Error::Step(StepError::InvalidSpeed(v)) => with_attrs::<exc::ParamError>(
                StepError::InvalidSpeed(v).to_string(),
                &[
                    ("field", Attr::Str("speed".into())),
                    ("value", Attr::Float(v)),
                ],
            ),
            Error::Step(s @ StepError::Halted(h)) => with_attrs::<exc::SimulationError>(
                s.to_string(),
                &[("reason", Attr::Str(h.to_string())), ("time", Attr::None)],
            ),
            Error::Step(other) => PyRuntimeError::new_err(other.to_string()),
            Error::Fell { reason, time } => with_attrs::<exc::SimulationError>(
                format!("{reason} at t = {time} s"),
                &[
                    ("reason", Attr::Str(reason.to_string())),
                    ("time", Attr::Float(time)),
                ],
            ),
            Error::Type { field, message } => {
                with_attrs::<PyTypeError>(message, &[("field", Attr::Str(field))])
            }
            Error::Value {
                field,
                value,
                message,
            } => {
                let value = opt(value.or_else(|| value_in(&message)));
                with_attrs::<exc::ParamError>(
                    message,
                    &[("field", Attr::Str(field)), ("value", value)],
                )
            }
            Error::Scenario { field, message } => {
                let value = opt(value_in(&message));
                with_attrs::<exc::ScenarioError>(
                    message,
                    &[("field", Attr::Str(field)), ("value", value)],
                )
            }
            Error::Sweep { field, message } => {
                let value = opt(value_in(&message));
                with_attrs::<exc::SweepError>(
                    message,
                    &[("field", Attr::Str(field)), ("value", value)],
                )
            }
            Error::Io { path, source } => {
                // PyOSError with (errno, strerror, filename) picks the right subclass
                // (FileNotFoundError, PermissionError, ...).
                match source.raw_os_error() {
                    Some(code) => PyOSError::new_err((code, source.to_string(), path)),
                    None => PyOSError::new_err(format!("{path}: {source}")),
                }
            }
            Error::Python(err) => err,
        }
    }
}
