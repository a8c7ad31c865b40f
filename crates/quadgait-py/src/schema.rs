//! Python values checked against the core's parameter schema
//! ([`quadgait_core::schema`]): each field's type comes from its [`Field`] description, so
//! the binding holds no list of the parameters. A checked value is normalized (a Python
//! float, bool, str or list of floats) before the serde bridge (pythonize) turns it into
//! the core's type; a value of the wrong type fails here, with the field and the value in
//! the message, never as serde's wording.

use crate::convert::type_name;
use crate::errors::{Error, Result};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use quadgait_core::schema::{Field, FieldType};

/// A short `repr` of a value for a message (at most 40 characters).
pub fn shown(v: &Bound<'_, PyAny>) -> String {
    // A value too deep for Python's own repr (RecursionError) is shown by its type alone.
    let Ok(r) = v.repr().map(|r| r.to_string()) else {
        return "(too deep to show)".into();
    };
    if r.chars().count() > 40 {
        format!("{}...", r.chars().take(37).collect::<String>())
    } else {
        r
    }
}

/// `got str 'heavy'`: the type and a short repr.
fn got(v: &Bound<'_, PyAny>) -> String {
    format!("got {} {}", type_name(v), shown(v))
}

fn is_numpy_bool(v: &Bound<'_, PyAny>) -> bool {
    let t = v.get_type();
    let module = t
        .getattr("__module__")
        .map(|m| m.to_string())
        .unwrap_or_default();
    let name = type_name(v);
    module == "numpy" && (name == "bool_" || name == "bool")
}

/// A real number: a Python int or float, or a numpy number; never a bool or a str.
pub fn check_float<'py>(v: &Bound<'py, PyAny>, path: &str) -> Result<Bound<'py, PyAny>> {
    let wrong = || Error::type_error(path, format!("{path} must be a number, {}", got(v)));
    if v.is_instance_of::<PyBool>() || is_numpy_bool(v) || v.is_instance_of::<PyString>() {
        return Err(wrong());
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(v.clone());
    }
    if v.is_instance_of::<PyInt>() || v.hasattr("__index__")? || v.hasattr("__float__")? {
        // Arrays of one element have __float__ too: only scalars are numbers here.
        if v.hasattr("ndim")? && v.getattr("ndim")?.extract::<usize>().unwrap_or(1) != 0 {
            return Err(wrong());
        }
        let f: f64 = v.extract().map_err(|_| wrong())?;
        return Ok(PyFloat::new(v.py(), f).into_any());
    }
    Err(wrong())
}

/// `v` checked as a value of type `ty` at `path`, normalized for the serde bridge.
/// `None` stands for an absent optional field.
pub fn check_value<'py>(
    v: &Bound<'py, PyAny>,
    ty: FieldType,
    path: &str,
) -> Result<Option<Bound<'py, PyAny>>> {
    let py = v.py();
    Ok(Some(match ty {
        FieldType::Float => check_float(v, path)?,
        FieldType::OptionalFloat => {
            if v.is_none() {
                return Ok(None);
            }
            check_float(v, path)?
        }
        FieldType::Bool => {
            if v.is_instance_of::<PyBool>() || is_numpy_bool(v) {
                PyBool::new(py, v.is_truthy()?).to_owned().into_any()
            } else {
                return Err(Error::type_error(
                    path,
                    format!("{path} must be True or False, {}", got(v)),
                ));
            }
        }
        FieldType::PerLeg => {
            let items: Vec<Bound<'py, PyAny>> =
                if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
                    v.try_iter()?.collect::<PyResult<_>>()?
                } else if v.hasattr("ndim")? && v.hasattr("tolist")? {
                    let list = v.call_method0("tolist")?;
                    if !list.is_instance_of::<PyList>() {
                        return Err(Error::type_error(
                            path,
                            format!("{path} must be 4 numbers (legs LF, RF, LH, RH), {}", got(v)),
                        ));
                    }
                    list.try_iter()?.collect::<PyResult<_>>()?
                } else {
                    return Err(Error::type_error(
                        path,
                        format!("{path} must be 4 numbers (legs LF, RF, LH, RH), {}", got(v)),
                    ));
                };
            if items.len() != quadgait_core::NUM_LEGS {
                return Err(Error::invalid(
                    path,
                    format!(
                        "{path} must be 4 numbers (legs LF, RF, LH, RH), got {}",
                        items.len()
                    ),
                ));
            }
            let out = PyList::empty(py);
            for (i, item) in items.iter().enumerate() {
                out.append(check_float(item, &format!("{path}[{i}]"))?)?;
            }
            out.into_any()
        }
        FieldType::Choice(names) => {
            let list = names
                .iter()
                .map(|n| format!("'{n}'"))
                .collect::<Vec<_>>()
                .join(", ");
            match v.cast::<PyString>() {
                Ok(s) if names.contains(&s.to_cow()?.as_ref()) => v.clone(),
                _ => {
                    let msg = format!("{path} must be one of {list}, {}", got(v));
                    return Err(if v.is_instance_of::<PyString>() {
                        Error::invalid(path, msg)
                    } else {
                        Error::type_error(path, msg)
                    });
                }
            }
        }
        FieldType::Text => {
            let Ok(s) = v.cast::<PyString>() else {
                return Err(Error::type_error(
                    path,
                    format!("{path} must be a str, {}", got(v)),
                ));
            };
            let n = s.to_cow()?.len();
            if n > quadgait_core::gait::MAX_GAIT_NAME {
                return Err(Error::invalid(
                    path,
                    format!(
                        "{path} must be at most {} bytes of UTF-8, got {n}: {}",
                        quadgait_core::gait::MAX_GAIT_NAME,
                        shown(v)
                    ),
                ));
            }
            v.clone()
        }
        FieldType::Section(_) | FieldType::Ladder => {
            return Err(Error::invalid(
                path,
                format!("{path} is a section or the ladder, not a single value"),
            ))
        }
    }))
}

/// The field called `name` of `fields`.
pub fn field<'a>(fields: &'a [Field], name: &str) -> Option<&'a Field> {
    fields.iter().find(|f| f.name == name)
}

pub use quadgait_scenario::error::suggestion;

/// A section's table (a dict) checked field by field into `out` (existing entries are
/// overwritten; `None` for an optional field removes it). Unknown keys are refused with
/// the section's field names and a suggestion.
pub fn merge_section(
    out: &Bound<'_, PyDict>,
    d: &Bound<'_, PyAny>,
    key: &str,
    fields: &[Field],
) -> Result<()> {
    let Ok(d) = d.cast::<PyDict>() else {
        return Err(Error::type_error(
            key,
            format!("{key} must be a dict of its fields, {}", got(d)),
        ));
    };
    for (k, v) in d.iter() {
        let Ok(name) = k.extract::<String>() else {
            return Err(Error::type_error(
                key,
                format!("{key}: field names must be str, {}", got(&k)),
            ));
        };
        let path = format!("{key}.{name}");
        let Some(f) = field(fields, &name) else {
            return Err(unknown_field(&path, &name, fields));
        };
        match check_value(&v, f.ty, &path)? {
            Some(v) => out.set_item(&name, v)?,
            None => {
                if out.contains(&name)? {
                    out.del_item(&name)?;
                }
            }
        }
    }
    Ok(())
}

/// `unknown field body.mas: did you mean mass? (fields: mass, inertia, ...)`.
pub fn unknown_field(path: &str, name: &str, fields: &[Field]) -> Error {
    let names: Vec<&str> = fields.iter().map(|f| f.name).collect();
    let hint = match suggestion(name, names.iter().copied()) {
        Some(s) => format!(": did you mean {s}?"),
        None => String::new(),
    };
    Error::invalid(
        path,
        format!("unknown field {path}{hint} (fields: {})", names.join(", ")),
    )
}

/// The Python type of a field, as the stubs write it.
pub fn python_type(ty: FieldType) -> String {
    match ty {
        FieldType::Float => "float".into(),
        FieldType::OptionalFloat => "Optional[float]".into(),
        FieldType::Bool => "bool".into(),
        FieldType::PerLeg => "Tuple[float, float, float, float]".into(),
        FieldType::Text => "str".into(),
        FieldType::Choice(names) => format!(
            "Literal[{}]",
            names
                .iter()
                .map(|n| format!("{n:?}"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        FieldType::Section(name) => name.into(),
        FieldType::Ladder => "Tuple[Gait, ...]".into(),
    }
}

/// A doc comment as a Python docstring: lines trimmed, joined by newlines.
pub fn docstring(doc: &str) -> String {
    doc.lines()
        .map(str::trim)
        .collect::<Vec<_>>()
        .join("\n")
        .trim()
        .to_string()
}
