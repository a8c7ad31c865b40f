//! Conversions between Python objects, TOML values and the core's serde types.
//!
//! Python values reach the core's serde schema through [`toml::Value`], not JSON: TOML
//! floats carry NaN and infinities, so `Params(mass=float("nan"))` reaches the core's
//! validation and fails there with `body.mass must be finite, got NaN`, instead of
//! failing as a type error. Deserialization goes through `serde_path_to_error`, so a
//! wrong type or an unknown key names its dotted key path.

use crate::errors::{Error, Result};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use quadgait_scenario::load;
use serde::de::DeserializeOwned;
use serde::Serialize;

/// Deepest nesting of lists and dicts accepted in a Python value (a scenario is at most
/// four levels deep): deeper is an error, not a stack overflow of the conversion.
pub const MAX_DEPTH: usize = 32;

/// A serde value as a Python object through pythonize, the serde bridge made for pyo3:
/// structs and maps to dicts, every sequence to a list (fixed-size arrays too, which
/// pythonize makes tuples), so the dict has the TOML layout, value for value.
pub fn to_py<'py, T: Serialize>(py: Python<'py>, v: &T) -> Result<Bound<'py, PyAny>> {
    let obj = pythonize::pythonize(py, v)
        .map_err(|e| Error::invalid("", format!("cannot convert: {e}")))?;
    Ok(tuples_to_lists(obj)?)
}

/// Replaces every tuple inside dicts and lists by a list. Recursive, over values this
/// binding serialized itself (a few levels deep).
fn tuples_to_lists(obj: Bound<'_, PyAny>) -> PyResult<Bound<'_, PyAny>> {
    if let Ok(d) = obj.cast::<PyDict>() {
        for (k, v) in d.iter() {
            if v.is_instance_of::<PyDict>()
                || v.is_instance_of::<PyList>()
                || v.is_instance_of::<PyTuple>()
            {
                d.set_item(k, tuples_to_lists(v)?)?;
            }
        }
        return Ok(obj);
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let items = obj
            .try_iter()?
            .map(|x| x.and_then(tuples_to_lists))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(PyList::new(obj.py(), items)?.into_any());
    }
    Ok(obj)
}

/// A serde value from a Python object, through pythonize, after [`check_depth`]; a
/// mismatch names its key path after `path` (for example `initial.theta[2]`).
pub fn from_py<T: DeserializeOwned>(obj: &Bound<'_, PyAny>, path: &str) -> Result<T> {
    check_depth(obj, path)?;
    let mut de = pythonize::Depythonizer::from_object(obj);
    serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let inner = e.path().to_string();
        let at = match (path.is_empty(), inner == ".") {
            (true, _) => inner,
            (false, true) => path.to_string(),
            (false, false) => format!("{path}.{inner}"),
        };
        let inner = e.into_inner().to_string();
        let message = match quadgait_scenario::error::plain_type_words(&inner) {
            Some(p) => format!("{at} {p}"),
            // pythonize reports a failed extraction as Python's own exception text.
            None => match inner.strip_prefix("TypeError: ") {
                Some(why) => format!("{at} has the wrong type ({why})"),
                None => format!("{at}: {inner}"),
            },
        };
        Error::type_error(at, message)
    })
}

/// Refuses a value nested deeper than [`MAX_DEPTH`] lists or dicts, walking it without
/// recursion, so that a list nested 15,000 deep is an error and not a stack overflow of
/// the (recursive) conversion that follows.
pub fn check_depth(obj: &Bound<'_, PyAny>, path: &str) -> Result<()> {
    let mut stack: Vec<(Bound<'_, PyAny>, usize)> = vec![(obj.clone(), 0)];
    while let Some((v, depth)) = stack.pop() {
        if depth > MAX_DEPTH {
            let at = if path.is_empty() { "the value" } else { path };
            return Err(Error::invalid(
                path.chars().take(60).collect::<String>(),
                format!(
                    "{} is nested deeper than {MAX_DEPTH} levels of lists or dicts: \
                     parameters are numbers, bools, strings and short lists or dicts",
                    at.chars().take(60).collect::<String>()
                ),
            ));
        }
        if let Ok(d) = v.cast::<PyDict>() {
            for (_, item) in d.iter() {
                stack.push((item, depth + 1));
            }
        } else if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
            for item in v.try_iter()? {
                stack.push((item?, depth + 1));
            }
        }
    }
    Ok(())
}

/// Python object to a TOML value; `path` names it in errors.
pub fn py_to_toml(obj: &Bound<'_, PyAny>, path: &str) -> Result<toml::Value> {
    to_toml(obj, path, 0)
}

fn to_toml(obj: &Bound<'_, PyAny>, path: &str, depth: usize) -> Result<toml::Value> {
    if depth > MAX_DEPTH {
        let at = if path.is_empty() { "the value" } else { path };
        let shown: String = at.chars().take(60).collect();
        let cut = if shown.len() < at.len() { "..." } else { "" };
        return Err(Error::invalid(
            path.chars().take(60).collect::<String>(),
            format!(
                "{shown}{cut} is nested deeper than {MAX_DEPTH} levels of lists or dicts: \
                 parameters are numbers, bools, strings and short lists or dicts"
            ),
        ));
    }
    if obj.is_none() {
        return Err(Error::type_error(
            path,
            format!("{path} must be a value, got None"),
        ));
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(obj.extract::<bool>()?));
    }
    if obj.is_instance_of::<PyInt>() {
        return match obj.extract::<i64>() {
            Ok(i) => Ok(toml::Value::Integer(i)),
            // Beyond i64: keep it as a float so that range checks report it.
            Err(_) => Ok(toml::Value::Float(obj.extract::<f64>()?)),
        };
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(obj.extract::<f64>()?));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(toml::Value::String(s.to_cow()?.into_owned()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in d.iter() {
            let key: String = k.extract().map_err(|_| {
                Error::type_error(
                    path,
                    format!("{path}: keys must be str, got {}", type_name(&k)),
                )
            })?;
            let sub = if path.is_empty() {
                key.clone()
            } else {
                format!("{path}.{key}")
            };
            table.insert(key, to_toml(&v, &sub, depth + 1)?);
        }
        return Ok(toml::Value::Table(table));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut out = Vec::new();
        for (i, item) in obj.try_iter()?.enumerate() {
            out.push(to_toml(&item?, &format!("{path}[{i}]"), depth + 1)?);
        }
        return Ok(toml::Value::Array(out));
    }
    // numpy arrays and scalars: arrays through tolist(), scalars through item().
    if obj.hasattr("tolist")? && obj.hasattr("ndim")? {
        let list = obj.call_method0("tolist")?;
        return to_toml(&list, path, depth + 1);
    }
    if obj.hasattr("__index__")? {
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(toml::Value::Integer(i));
        }
    }
    if obj.hasattr("__float__")? {
        if let Ok(f) = obj.extract::<f64>() {
            return Ok(toml::Value::Float(f));
        }
    }
    Err(Error::type_error(
        path,
        format!(
            "{path} must be a number, bool, str, list or dict, got {}",
            type_name(obj)
        ),
    ))
}

/// TOML value to a Python object (tables to dicts, arrays to lists).
pub fn toml_to_py<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => PyFloat::new(py, *f).into_any(),
        toml::Value::String(s) => PyString::new(py, s).into_any(),
        toml::Value::Datetime(d) => PyString::new(py, &d.to_string()).into_any(),
        toml::Value::Array(a) => {
            let list = PyList::empty(py);
            for item in a {
                list.append(toml_to_py(py, item)?)?;
            }
            list.into_any()
        }
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, item) in t {
                d.set_item(k, toml_to_py(py, item)?)?;
            }
            d.into_any()
        }
    })
}

/// The Python type name of `obj`, for messages.
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "object".into())
}

/// Serializes a serde value to TOML.
pub fn to_toml_value<T: Serialize>(v: &T) -> Result<toml::Value> {
    toml::Value::try_from(v).map_err(|e| Error::invalid("", format!("cannot serialize: {e}")))
}

/// Deserializes `T` from a TOML value through the one loader
/// (`quadgait_scenario::load`), naming the key path in errors. `prefix` is put in front of
/// the path (for example `"initial"`).
pub fn from_toml_value<T: DeserializeOwned>(v: toml::Value, prefix: &str) -> Result<T> {
    load::from_toml_value(v, prefix).map_err(|l| loader_error(l, None))
}

/// Deserializes `T` from TOML text through the one loader, naming the source (a file name,
/// or `<string>`), line and key path in errors.
pub fn from_toml_text<T: DeserializeOwned>(text: &str, source: &str) -> Result<T> {
    load::from_toml_str(text).map_err(|l| loader_error(l, Some(source)))
}

/// One line, `SOURCE:LINE: PATH: MESSAGE`: a wrong type becomes a `TypeError`, anything
/// else (unknown key, wrong length, bad syntax) a `ParamError` naming the key.
fn loader_error(l: quadgait_scenario::Located, source: Option<&str>) -> Error {
    let mut line = String::new();
    if let (Some(src), Some(n)) = (source, l.line) {
        line.push_str(&format!("{src}:{n}: "));
    }
    line.push_str(&l.message);
    let field = l.key.as_str().to_string();
    if l.wrong_type || l.message.contains("invalid type") {
        Error::type_error(field, line)
    } else {
        Error::invalid(field, line)
    }
}

/// A finite or non-finite float argument named `field`: a real number (bool refused).
pub fn float_arg(obj: &Bound<'_, PyAny>, field: &str) -> Result<f64> {
    // A Python float (the common case: a speed per step) is read directly.
    if let Ok(f) = obj.cast_exact::<PyFloat>() {
        return Ok(f.value());
    }
    if obj.is_instance_of::<PyBool>() || obj.is_instance_of::<PyString>() {
        return Err(Error::type_error(
            field,
            format!("{field} must be a number, got {}", type_name(obj)),
        ));
    }
    obj.extract::<f64>().map_err(|_| {
        Error::type_error(
            field,
            format!("{field} must be a number, got {}", type_name(obj)),
        )
    })
}

/// A float argument that must be finite.
pub fn finite_arg(obj: &Bound<'_, PyAny>, field: &str) -> Result<f64> {
    let v = float_arg(obj, field)?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::value(
            field,
            v,
            format!("{field} must be finite, got {v}"),
        ))
    }
}

/// Equality that compares floats by their bits (NaN equals NaN, 0.0 differs from -0.0):
/// the equality of the frozen value types (`State`, `Event`, `StepResult`, `Command`,
/// `Observation`, `Params` and its sections, `Model`), on their serde values, so that an
/// unpickled copy equals its original and `__hash__` ([`bits_hash`]) agrees with `==`.
pub fn bits_eq(a: &toml::Value, b: &toml::Value) -> bool {
    use toml::Value as V;
    match (a, b) {
        (V::Float(x), V::Float(y)) => x.to_bits() == y.to_bits(),
        (V::Array(x), V::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(p, q)| bits_eq(p, q))
        }
        (V::Table(x), V::Table(y)) => {
            x.len() == y.len()
                && x.iter()
                    .all(|(k, v)| y.get(k).is_some_and(|w| bits_eq(v, w)))
        }
        _ => a == b,
    }
}

/// A hash of a serde value consistent with [`bits_eq`]: floats by their bits, tables by
/// their sorted keys. Deterministic across processes (no random seed).
pub fn bits_hash(v: &toml::Value) -> u64 {
    use std::hash::{Hash, Hasher};
    fn feed(v: &toml::Value, h: &mut std::collections::hash_map::DefaultHasher) {
        use toml::Value as V;
        match v {
            V::Float(f) => (0u8, f.to_bits()).hash(h),
            V::Integer(i) => (1u8, *i).hash(h),
            V::Boolean(b) => (2u8, *b).hash(h),
            V::String(s) => (3u8, s).hash(h),
            V::Datetime(d) => (4u8, d.to_string()).hash(h),
            V::Array(a) => {
                (5u8, a.len()).hash(h);
                a.iter().for_each(|x| feed(x, h));
            }
            V::Table(t) => {
                (6u8, t.len()).hash(h);
                let mut keys: Vec<&String> = t.keys().collect();
                keys.sort();
                for k in keys {
                    k.hash(h);
                    feed(&t[k.as_str()], h);
                }
            }
        }
    }
    let mut h = std::collections::hash_map::DefaultHasher::new();
    feed(v, &mut h);
    h.finish()
}

/// `bits_eq` of two serializable values (false if either does not serialize).
pub fn serde_bits_eq<T: Serialize>(a: &T, b: &T) -> bool {
    match (to_toml_value(a), to_toml_value(b)) {
        (Ok(a), Ok(b)) => bits_eq(&a, &b),
        _ => false,
    }
}

/// `bits_hash` of a serializable value.
pub fn serde_bits_hash<T: Serialize>(v: &T) -> Result<u64> {
    Ok(bits_hash(&to_toml_value(v)?))
}

/// What `__reduce__` returns for a value rebuilt from its serde dict: the class's
/// constructor method `ctor` (looked up on the object's type, so a subclass stays one)
/// and the dict of `state`.
pub fn reduce_to<'py, T: Serialize>(
    slf: &Bound<'py, PyAny>,
    ctor: &str,
    state: &T,
) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyAny>,))> {
    let f = slf.get_type().getattr(ctor)?;
    let d = toml_to_py(slf.py(), &to_toml_value(state)?)?;
    Ok((f, (d,)))
}
