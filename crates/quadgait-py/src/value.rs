//! Frozen value classes (`State`, `LegState`, `StepResult`, `Observation`, `Command`,
//! `Event`) from one declaration each: `value_class!` writes a class's getters, each
//! with its docstring, from ONE list of `/// doc` + `name => expression` entries, and its
//! value protocol (bitwise `==`, `hash`, `copy`, `deepcopy`, pickling through a serde
//! state, a `repr` from its fields) from its [`Value`] impl.
//!
//! Getter values go to Python through [`ToValue`]: a core field is named as it is
//! (`position => s.data.plant.position`) and becomes the right Python value by its type:
//! `[f64; N]` a read-only float64 array of shape `(N,)`, `[bool; N]` a read-only bool
//! array, `[[f64; M]; N]` a read-only `(N, M)` array, `Option` None or the value, numbers
//! and strings themselves. Arrays are fresh copies marked read-only, so a frozen value
//! cannot be changed through them.

use crate::convert::from_py;
use crate::convert::type_name;
use crate::errors::{Error, Result};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde::de::DeserializeOwned;
use serde::Serialize;

/// A Rust value as the Python value a getter returns (see the module docs).
pub trait ToValue {
    /// The Python value.
    fn to_value<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>>;
}

macro_rules! to_value_by_into_pyobject {
    ($($t:ty),* $(,)?) => {$(
        impl ToValue for $t {
            #[inline]
            fn to_value<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                Ok(self.into_pyobject(py)?.to_owned().into_any())
            }
        }
    )*};
}

to_value_by_into_pyobject!(f64, bool, u8, u64, usize, i64, String, &'static str);

/// A read-only array: numpy's WRITEABLE flag cleared on a fresh array.
fn read_only<'py, D: numpy::ndarray::Dimension, T: numpy::Element>(
    a: Bound<'py, numpy::PyArray<T, D>>,
) -> Bound<'py, PyAny> {
    a.readwrite().make_nonwriteable();
    a.into_any()
}

impl<const N: usize> ToValue for [f64; N] {
    fn to_value<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(read_only(PyArray1::from_slice(py, &self)))
    }
}

impl<const N: usize> ToValue for [i64; N] {
    fn to_value<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(read_only(PyArray1::from_slice(py, &self)))
    }
}

impl<const N: usize> ToValue for [bool; N] {
    fn to_value<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(read_only(PyArray1::from_slice(py, &self)))
    }
}

impl<const N: usize, const M: usize> ToValue for [[f64; M]; N] {
    fn to_value<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let flat: Vec<f64> = self.iter().flatten().copied().collect();
        let a = numpy::ndarray::Array2::from_shape_vec((N, M), flat)
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
        Ok(read_only(PyArray2::from_owned_array(py, a)))
    }
}

impl<T: ToValue> ToValue for Option<T> {
    fn to_value<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        match self {
            Some(v) => v.to_value(py),
            None => Ok(py.None().into_bound(py)),
        }
    }
}

impl<T: ToValue> ToValue for Vec<T> {
    fn to_value<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let list = PyList::empty(py);
        for v in self {
            list.append(v.to_value(py)?)?;
        }
        Ok(list.into_any())
    }
}

impl<T: ToValue, E: Into<PyErr>> ToValue for std::result::Result<T, E> {
    fn to_value<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.map_err(Into::into)?.to_value(py)
    }
}

impl ToValue for Bound<'_, PyAny> {
    fn to_value<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(self.unbind().into_bound(py))
    }
}

impl ToValue for Bound<'_, PyDict> {
    fn to_value<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(self.into_any().unbind().into_bound(py))
    }
}

/// [`ToValue`] for pyclasses: a new Python object holding the value.
macro_rules! to_value_pyclass {
    ($($t:ty),* $(,)?) => {$(
        impl $crate::value::ToValue for $t {
            fn to_value<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                Ok(Bound::new(py, self)?.into_any())
            }
        }
    )*};
}
pub(crate) use to_value_pyclass;

/// What a value class compares, hashes and pickles: its serde state.
pub trait Value: Sized {
    /// The serde state (every value the class holds).
    type State: Serialize + DeserializeOwned;
    /// The class's Python name (`repr`) and the name of its state in errors.
    const NAME: &'static str;
    /// The getters `repr` shows, in order (those that are None are left out).
    const REPR: &'static [&'static str];
    /// The state.
    fn state(&self) -> Self::State;
    /// The value back from its state; checks what the state alone can violate.
    fn from_state(state: Self::State) -> Result<Self>;
}

/// `Value::from_state` of the dict a `__reduce__` made.
pub fn from_state_dict<T: Value>(state: &Bound<'_, PyAny>) -> Result<T> {
    let what = human(T::NAME).replace(' ', "_");
    if !state.is_instance_of::<PyDict>() {
        return Err(Error::type_error(
            what.clone(),
            format!(
                "{} state must be a dict, got {}",
                human(T::NAME),
                type_name(state)
            ),
        ));
    }
    let s: T::State = from_py(state, &what)?;
    T::from_state(s)
}

/// `StepResult` as `step result`, for messages.
fn human(name: &str) -> String {
    let mut out = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_uppercase() && i > 0 {
            out.push(' ');
        }
        out.extend(c.to_lowercase());
    }
    out
}

/// `Name(field=value, ...)` of the getters `fields` of `obj` that are not None, each by
/// its Python `repr` (arrays as lists: every float in its shortest exact form).
pub fn repr_of(obj: &Bound<'_, PyAny>, name: &str, fields: &[&str]) -> PyResult<String> {
    let mut parts = Vec::with_capacity(fields.len());
    for f in fields {
        let v = obj.getattr(*f)?;
        if v.is_none() {
            continue;
        }
        let shown = if v.hasattr("tolist")? && v.hasattr("ndim")? {
            v.call_method0("tolist")?.repr()?
        } else {
            v.repr()?
        };
        parts.push(format!("{f}={}", shown.to_cow()?));
    }
    Ok(format!("{name}({})", parts.join(", ")))
}

/// One frozen value class: its getters from one list and the value protocol from its
/// [`Value`] impl, in the class's one `#[pymethods]` block; further methods follow the
/// getters (`methods { ... }`).
///
/// ```ignore
/// value_class! {
///     PyState as s, py;
///     getters {
///         /// Simulated time, s.
///         time => s.data.time;
///     }
///     methods {
///         fn observation(&self) -> PyObservation { ... }
///     }
/// }
/// ```
///
/// Each getter binds the class instance to the first name (`s`) and the interpreter to
/// the second (`py`) for its expression, whose value goes to Python by [`ToValue`]; its
/// doc comment is its Python docstring.
macro_rules! value_class {
    (
        $ty:ident as $s:ident, $py:ident;
        getters {
            $(
                $(#[doc = $doc:tt])*
                $name:ident => $e:expr;
            )*
        }
        methods { $($methods:tt)* }
    ) => {
        #[pymethods]
        impl $ty {
            $(
                $(#[doc = $doc])*
                #[getter]
                #[allow(unused_variables, clippy::clone_on_copy, clippy::wrong_self_convention)]
                fn $name<'py>(&self, $py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                    let $s = self;
                    $crate::value::ToValue::to_value($e, $py)
                }
            )*

            /// Bit-for-bit equality of every value (NaN equals NaN, 0.0 differs from -0.0).
            fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
                other
                    .cast::<Self>()
                    .map(|o| {
                        $crate::convert::serde_bits_eq(
                            &$crate::value::Value::state(o.get()),
                            &$crate::value::Value::state(self),
                        )
                    })
                    .unwrap_or(false)
            }

            /// A hash of the values' bits, consistent with `==`.
            fn __hash__(&self) -> $crate::errors::Result<u64> {
                $crate::convert::serde_bits_hash(&$crate::value::Value::state(self))
            }

            /// The same value (values are immutable).
            fn __copy__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
                slf
            }

            /// The same value (values are immutable).
            fn __deepcopy__<'py>(
                slf: PyRef<'py, Self>,
                _memo: &Bound<'py, PyAny>,
            ) -> PyRef<'py, Self> {
                slf
            }

            /// Pickling: rebuilt by `_from_state` from its serde dict.
            fn __reduce__<'py>(
                slf: &Bound<'py, Self>,
            ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyAny>,))> {
                $crate::convert::reduce_to(
                    slf.as_any(),
                    "_from_state",
                    &$crate::value::Value::state(slf.get()),
                )
            }

            /// The value from the dict `__reduce__` makes (for pickle).
            #[staticmethod]
            fn _from_state(state: &Bound<'_, PyAny>) -> $crate::errors::Result<Self> {
                $crate::value::from_state_dict(state)
            }

            fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
                $crate::value::repr_of(
                    slf.as_any(),
                    <Self as $crate::value::Value>::NAME,
                    <Self as $crate::value::Value>::REPR,
                )
            }

            $($methods)*
        }
    };
}
pub(crate) use value_class;

#[cfg(test)]
mod tests {
    use super::human;

    #[test]
    fn class_names_read_as_words() {
        assert_eq!(human("StepResult"), "step result");
        assert_eq!(human("Event"), "event");
        assert_eq!(human("LegState"), "leg state");
    }
}
