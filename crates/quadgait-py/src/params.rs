//! `quadgait.Params` and its read-only sections, and `quadgait.Model` (derived constants
//! and the closed forms of section 3).
//!
//! The binding holds no list of the parameters. Each section's fields, their types and
//! their docs come from the core's schema (`Section::FIELDS`, written once above each Rust
//! field); the Python package turns them into the attributes of these classes
//! (`quadgait/_schema.py`), and scripts/gen_stubs.py into their stubs. Values are checked
//! against that schema ([`crate::schema`]), cross the serde bridge (pythonize) and are
//! validated by the core's `Params::validate`.

use crate::convert::{from_py, from_toml_text, serde_bits_eq, serde_bits_hash, to_py, type_name};
use crate::errors::{Error, Result};
use crate::schema::{check_value, docstring, merge_section, python_type, shown, suggestion};
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use quadgait_core as core;
use quadgait_core::schema::{Field, FieldType, Section};

/// A frozen Python class around a section of the schema: its attributes are installed
/// from `Section::FIELDS` by the package (`_get` reads one), so this macro lists none.
macro_rules! section_class {
    ($ty:ident, $pyname:literal, $core:ty) => {
        #[doc = concat!("`quadgait.", $pyname, "`: a read-only section of the parameters.")]
        #[pyclass(frozen, name = $pyname, module = "quadgait._core")]
        #[derive(Clone)]
        pub struct $ty {
            pub(crate) inner: $core,
        }

        #[pymethods]
        impl $ty {
            /// The value of the field `name` (what the attribute of that name returns).
            fn _get<'py>(&self, py: Python<'py>, name: &str) -> Result<Bound<'py, PyAny>> {
                field_value(py, &self.inner, <$core as Section>::FIELDS, name)
            }

            /// The section as a dict (the layout of its TOML table).
            fn to_dict<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
                to_py(py, &self.inner)
            }

            fn __repr__(&self, py: Python<'_>) -> Result<String> {
                Ok(format!(
                    "{}({})",
                    stringify!($ty),
                    fields_repr(py, &self.inner, <$core as Section>::FIELDS)?
                ))
            }

            /// Bit-for-bit equality of every value (0.0 differs from -0.0).
            fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
                other
                    .cast::<$ty>()
                    .map(|o| serde_bits_eq(&o.get().inner, &self.inner))
                    .unwrap_or(false)
            }

            /// A hash of the values' bits, consistent with `==`.
            fn __hash__(&self) -> Result<u64> {
                serde_bits_hash(&self.inner)
            }

            fn __copy__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
                slf
            }

            fn __deepcopy__<'py>(
                slf: PyRef<'py, Self>,
                _memo: &Bound<'py, PyAny>,
            ) -> PyRef<'py, Self> {
                slf
            }

            /// Pickling: rebuilt by `from_dict` from `to_dict()`.
            fn __reduce__<'py>(
                slf: &Bound<'py, Self>,
            ) -> Result<(Bound<'py, PyAny>, (Bound<'py, PyAny>,))> {
                let ctor = slf.get_type().getattr("from_dict")?;
                Ok((ctor, (to_py(slf.py(), &slf.get().inner)?,)))
            }

            /// The section from a dict of its TOML table (`to_dict()` output, the way it
            /// unpickles); missing fields take their defaults. Types and keys are checked,
            /// ranges are not: a section is read only, `Params` checks the values it is
            /// built with.
            #[classmethod]
            fn from_dict(
                _cls: &Bound<'_, pyo3::types::PyType>,
                d: &Bound<'_, PyAny>,
            ) -> Result<Self> {
                let key = <$core as Section>::KEY;
                let table = PyDict::new(d.py());
                merge_section(&table, d, key, <$core as Section>::FIELDS)?;
                Ok(Self {
                    inner: from_py(table.as_any(), key)?,
                })
            }
        }
    };
}

section_class!(Body, "Body", core::Body);
section_class!(Control, "Control", core::Control);
section_class!(Cpg, "Cpg", core::Cpg);
section_class!(Energy, "Energy", core::Energy);
section_class!(Switching, "Switching", core::Switching);
section_class!(Gait, "Gait", core::Gait);

/// The sections of `Params`: the one place that pairs a `Params` field with its class.
/// Everything else (keys, fields, types, docs) comes from the core's schema.
macro_rules! params_sections {
    ($($key:ident: $ty:ident),* $(,)?) => {
        /// Each section of `Params`: its key and its fields.
        pub const PARAM_SECTIONS: &[(&str, &[Field])] = &[
            $((<core::$ty as Section>::KEY, <core::$ty as Section>::FIELDS)),*
        ];

        /// The section called `key` of `p`, as its Python class.
        fn section_object<'py>(
            py: Python<'py>,
            p: &core::Params,
            key: &str,
        ) -> PyResult<Option<Bound<'py, PyAny>>> {
            $(
                if key == <core::$ty as Section>::KEY {
                    return Ok(Some(Bound::new(py, $ty { inner: p.$key })?.into_any()));
                }
            )*
            Ok(None)
        }

        /// A section object (`Body`, `Control`...) as its dict; `None` for anything else.
        fn section_dict<'py>(v: &Bound<'py, PyAny>) -> Result<Option<Bound<'py, PyAny>>> {
            $(
                if let Ok(s) = v.cast::<$ty>() {
                    return Ok(Some(to_py(v.py(), &s.get().inner)?));
                }
            )*
            Ok(None)
        }

        /// The schema of every class whose attributes the package installs: (class name,
        /// section key, class doc, fields).
        fn classes() -> Vec<(&'static str, &'static str, &'static str, &'static [Field])> {
            vec![
                ("Params", "", <core::Params as Section>::DOC, <core::Params as Section>::FIELDS),
                $((
                    <core::$ty as Section>::NAME,
                    <core::$ty as Section>::KEY,
                    <core::$ty as Section>::DOC,
                    <core::$ty as Section>::FIELDS,
                ),)*
                (
                    <core::Gait as Section>::NAME,
                    <core::Gait as Section>::KEY,
                    <core::Gait as Section>::DOC,
                    <core::Gait as Section>::FIELDS,
                ),
            ]
        }
    };
}

params_sections!(
    body: Body,
    control: Control,
    cpg: Cpg,
    energy: Energy,
    switching: Switching,
);

/// The Python value of field `name` of a serializable value described by `fields`:
/// numbers, bools, strs, tuples for per-leg values, `None` for an absent optional one.
fn field_value<'py, T: serde::Serialize>(
    py: Python<'py>,
    v: &T,
    fields: &[Field],
    name: &str,
) -> Result<Bound<'py, PyAny>> {
    let Some(f) = fields.iter().find(|f| f.name == name) else {
        return Err(Error::type_error(name, format!("no field {name:?}")));
    };
    pick(&to_py(py, v)?, f)
}

/// Field `f` of a section's dict, as its attribute shows it.
fn pick<'py>(d: &Bound<'py, PyAny>, f: &Field) -> Result<Bound<'py, PyAny>> {
    let py = d.py();
    let Some(x) = d
        .cast::<PyDict>()
        .ok()
        .and_then(|d| d.get_item(f.name).ok().flatten())
    else {
        return Ok(py.None().into_bound(py));
    };
    Ok(match f.ty {
        FieldType::PerLeg => {
            PyTuple::new(py, x.try_iter()?.collect::<PyResult<Vec<_>>>()?)?.into_any()
        }
        _ => x,
    })
}

/// `mass=500.0, inertia=130.0, ...`: every field as Python writes it.
fn fields_repr<T: serde::Serialize>(py: Python<'_>, v: &T, fields: &[Field]) -> Result<String> {
    let d = to_py(py, v)?;
    let mut parts = Vec::new();
    for f in fields {
        parts.push(format!("{}={}", f.name, pick(&d, f)?.repr()?));
    }
    Ok(parts.join(", "))
}

/// The schema as the package reads it (`quadgait._schema` installs the attributes from
/// it, scripts/gen_stubs.py writes the stubs): one dict per class, with `name`, `key`,
/// `doc` and `fields`, a list of dicts with `name`, `type` (the Python annotation) and
/// `doc`.
#[pyfunction]
pub fn _schema(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    let out = PyList::empty(py);
    for (name, key, doc, fields) in classes() {
        let c = PyDict::new(py);
        c.set_item("name", name)?;
        c.set_item("key", key)?;
        c.set_item("doc", docstring(doc))?;
        let fl = PyList::empty(py);
        for f in fields {
            let d = PyDict::new(py);
            d.set_item("name", f.name)?;
            d.set_item("type", python_type(f.ty))?;
            d.set_item("doc", docstring(f.doc))?;
            fl.append(d)?;
        }
        c.set_item("fields", fl)?;
        out.append(c)?;
    }
    Ok(out)
}

/// Every parameter of a run (docs/MODEL.md section 10 defaults), validated on construction and
/// immutable: derive changed sets with `replace(**changes)`.
///
/// Sections mirror the TOML layout: `dt`, `body`, `control`, `cpg`, `energy`, `switching`,
/// `gaits`. Keyword arguments (here and in `replace`) are either field names, which are
/// unique across sections (`Params(mass=400, ratio=1.3)`), or whole sections as dicts
/// (`Params(body={"mass": 400})`) or section objects, or `dt`, or `gaits` (a list of
/// `Gait`, `(name, beta)` pairs or `{"name", "beta"}` dicts, or a dict `{name: beta}`,
/// slowest first). `None` for an optional field (`friction=None`) restores its default.
/// Invalid values raise `ParamError` naming the field and the value; values of the wrong
/// type raise `TypeError`.
#[pyclass(frozen, name = "Params", module = "quadgait._core")]
#[derive(Clone)]
pub struct PyParams {
    pub(crate) inner: core::Params,
}

/// The section whose fields include `name`, if any (names are unique across sections).
fn section_of_field(name: &str) -> Option<(&'static str, &'static Field)> {
    PARAM_SECTIONS
        .iter()
        .find_map(|(key, fields)| fields.iter().find(|f| f.name == name).map(|f| (*key, f)))
}

fn section_fields(key: &str) -> Option<&'static [Field]> {
    PARAM_SECTIONS
        .iter()
        .find(|(k, _)| *k == key)
        .map(|(_, f)| *f)
}

/// Every name a keyword may take, for suggestions.
fn keyword_names() -> Vec<&'static str> {
    let mut names: Vec<&str> = <core::Params as Section>::FIELDS
        .iter()
        .map(|f| f.name)
        .collect();
    names.extend(
        PARAM_SECTIONS
            .iter()
            .flat_map(|(_, f)| f.iter().map(|f| f.name)),
    );
    names
}

impl PyParams {
    /// Validated parameters.
    pub fn new_checked(p: core::Params) -> Result<Self> {
        p.validate()?;
        Ok(Self { inner: p })
    }

    /// `self` with `changes` (keyword names as in `replace`) applied, validated.
    fn with_changes(&self, changes: Option<&Bound<'_, PyDict>>) -> Result<Self> {
        let Some(changes) = changes else {
            return Ok(self.clone());
        };
        let root = to_py(changes.py(), &self.inner)?
            .cast_into::<PyDict>()
            .map_err(|_| Error::invalid("", "parameters did not convert to a dict"))?;
        let mut changed = Vec::new();
        for (k, v) in changes.iter() {
            let key: String = k.extract()?;
            changed.push(apply(&root, &key, &v, Keywords::Fields)?);
        }
        let p: core::Params = from_py(root.as_any(), "")?;
        p.validate().map_err(|e| blame(e, &changed))?;
        Ok(Self { inner: p })
    }

    /// Parameters from a dict of the TOML layout (missing keys take their defaults).
    fn from_layout(d: &Bound<'_, PyAny>) -> Result<Self> {
        let Ok(d) = d.cast::<PyDict>() else {
            return Err(Error::type_error(
                "params",
                format!("from_dict expects a dict, got {}", type_name(d)),
            ));
        };
        let root = to_py(d.py(), &core::Params::default())?
            .cast_into::<PyDict>()
            .map_err(|_| Error::invalid("", "parameters did not convert to a dict"))?;
        for (k, v) in d.iter() {
            let key: String = k.extract().map_err(|_| {
                Error::type_error("params", format!("keys must be str, got {}", type_name(&k)))
            })?;
            apply(&root, &key, &v, Keywords::Layout)?;
        }
        Self::new_checked(from_py(root.as_any(), "")?)
    }
}

/// A validation error of a field the caller did not change: says which change made the
/// value it kept invalid (`cpg.beta0 must be in (0.5, 0.75), got 0.375: cpg.beta0 kept its
/// value, which the change of gaits makes invalid; set cpg.beta0 as well`).
fn blame(e: core::ParamError, changed: &[String]) -> Error {
    let path = e.path().to_string();
    let field = e.field;
    // A change covers its own path and everything below it (`cpg` covers `cpg.beta0`,
    // `body.hip_offset` covers `body.hip_offset[2]`).
    let covered = changed.iter().any(|c| {
        path.strip_prefix(c.as_str())
            .is_some_and(|rest| rest.is_empty() || rest.starts_with(['.', '[']))
    });
    if covered || changed.is_empty() {
        return e.into();
    }
    Error::value(
        path,
        e.value,
        format!(
            "{e}: {field} kept its value, which the change of {} makes invalid; set {field} as well",
            changed.join(", ")
        ),
    )
}

/// What a top-level key may be.
#[derive(Clone, Copy, PartialEq)]
enum Keywords {
    /// The constructor's keywords: a section, `dt`, `gaits` or any field name.
    Fields,
    /// The TOML layout (`from_dict`): a section, `dt` or `gaits` only.
    Layout,
}

/// Applies the change `key = v` to the parameters' dict `root`, checked against the
/// schema.
/// Returns the dotted path of what it changed (`body.mass`, `gaits`, a whole section `cpg`).
fn apply(
    root: &Bound<'_, PyDict>,
    key: &str,
    v: &Bound<'_, PyAny>,
    kw: Keywords,
) -> Result<String> {
    let py = root.py();
    let top = <core::Params as Section>::FIELDS;
    if let Some(fields) = section_fields(key) {
        // A section object replaces the section, absent fields included; a dict changes
        // the fields it names (the TOML layout: fields it leaves out keep their defaults).
        if let Some(whole) = section_dict(v)? {
            root.set_item(key, whole)?;
            return Ok(key.to_string());
        }
        let table = match root.get_item(key)? {
            Some(t) => t
                .cast_into::<PyDict>()
                .map_err(|_| Error::invalid(key, "a section did not convert to a dict"))?,
            None => PyDict::new(py),
        };
        let table = table.copy()?;
        merge_section(&table, v, key, fields)?;
        root.set_item(key, table)?;
        return Ok(key.to_string());
    }
    match top.iter().find(|f| f.name == key) {
        Some(f) if f.ty == FieldType::Ladder => {
            root.set_item(key, gaits_list(v)?)?;
            return Ok(key.to_string());
        }
        Some(f) => {
            if let Some(x) = check_value(v, f.ty, key)? {
                root.set_item(key, x)?;
            }
            return Ok(key.to_string());
        }
        None => {}
    }
    if kw == Keywords::Fields {
        if let Some((section, f)) = section_of_field(key) {
            let table = root
                .get_item(section)?
                .and_then(|t| t.cast_into::<PyDict>().ok())
                .map(|t| t.copy())
                .transpose()?
                .unwrap_or_else(|| PyDict::new(py));
            let path = format!("{section}.{key}");
            match check_value(v, f.ty, &path)? {
                Some(x) => table.set_item(key, x)?,
                None => {
                    if table.contains(key)? {
                        table.del_item(key)?;
                    }
                }
            }
            root.set_item(section, table)?;
            return Ok(path);
        }
        let hint = suggestion(key, keyword_names())
            .map(|s| format!(" (did you mean {s}?)"))
            .unwrap_or_default();
        return Err(Error::type_error(
            key,
            format!(
                "unknown parameter {key:?}{hint}: expected a field name (mass, ratio, ...), \
                 a section ({}), dt or gaits",
                PARAM_SECTIONS
                    .iter()
                    .map(|(k, _)| *k)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    }
    // The layout: a field name at the top level is a likely slip for its section.
    let hint = match section_of_field(key) {
        Some((section, _)) => format!(": did you mean {section}.{key}?"),
        None => suggestion(key, top.iter().map(|f| f.name))
            .map(|s| format!(": did you mean {s}?"))
            .unwrap_or_default(),
    };
    Err(Error::invalid(
        key,
        format!(
            "unknown key {key:?}{hint} (keys: {})",
            top.iter().map(|f| f.name).collect::<Vec<_>>().join(", ")
        ),
    ))
}

/// The ladder from the accepted Python forms, as a list of `{"name", "beta"}` dicts.
fn gaits_list<'py>(v: &Bound<'py, PyAny>) -> Result<Bound<'py, PyList>> {
    let py = v.py();
    let fields = <core::Gait as Section>::FIELDS;
    let out = PyList::empty(py);
    let pair = |name: &Bound<'py, PyAny>,
                beta: &Bound<'py, PyAny>,
                path: &str|
     -> Result<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let raw = PyDict::new(py);
        raw.set_item("name", name)?;
        raw.set_item("beta", beta)?;
        merge_section(&d, raw.as_any(), path, fields)?;
        Ok(d)
    };
    if let Ok(d) = v.cast::<PyDict>() {
        for (i, (name, beta)) in d.iter().enumerate() {
            out.append(pair(&name, &beta, &format!("gaits[{i}]"))?)?;
        }
        return Ok(out);
    }
    if v.is_instance_of::<pyo3::types::PyString>() || !v.hasattr("__iter__")? {
        return Err(Error::type_error(
            "gaits",
            format!(
                "gaits must be a list of gaits, got {} {}",
                type_name(v),
                shown(v)
            ),
        ));
    }
    for (i, item) in v.try_iter()?.enumerate() {
        let item = item?;
        let path = format!("gaits[{i}]");
        if let Ok(g) = item.cast::<Gait>() {
            out.append(to_py(py, &g.get().inner)?)?;
        } else if let Ok(t) = item.cast::<PyTuple>() {
            if t.len() != 2 {
                return Err(Error::type_error(
                    path.clone(),
                    format!("{path} must be a (name, beta) pair, got {} items", t.len()),
                ));
            }
            out.append(pair(&t.get_item(0)?, &t.get_item(1)?, &path)?)?;
        } else if item.is_instance_of::<PyDict>() {
            let d = PyDict::new(py);
            merge_section(&d, &item, &path, fields)?;
            for f in fields {
                if !d.contains(f.name)? {
                    return Err(Error::invalid(
                        format!("{path}.{}", f.name),
                        format!("{path} needs a {}", f.name),
                    ));
                }
            }
            out.append(d)?;
        } else {
            return Err(Error::type_error(
                path.clone(),
                format!(
                    "{path} must be a Gait, a (name, beta) pair or a dict, got {} {}",
                    type_name(&item),
                    shown(&item)
                ),
            ));
        }
    }
    Ok(out)
}

#[pymethods]
impl PyParams {
    #[new]
    #[pyo3(signature = (**changes))]
    fn py_new(changes: Option<&Bound<'_, PyDict>>) -> Result<Self> {
        Self {
            inner: core::Params::default(),
        }
        .with_changes(changes)
    }

    /// Animal preset `name` (`presets/NAME.toml`: "chipmunk", "dog", "horse" = the
    /// defaults, "pony"; docs/MODEL.md section 10), with `changes` (the constructor's
    /// keywords) on top. An unknown name raises `ParamError` with field "preset".
    #[classmethod]
    #[pyo3(signature = (name, **changes))]
    fn preset(
        _cls: &Bound<'_, pyo3::types::PyType>,
        name: &str,
        changes: Option<&Bound<'_, PyDict>>,
    ) -> Result<Self> {
        let p = quadgait_scenario::preset_params(name)
            .map_err(|e| Error::invalid("preset", e.to_string()))?;
        Self { inner: p }.with_changes(changes)
    }

    /// Names of the animal presets, in alphabetical order.
    #[staticmethod]
    fn presets() -> Vec<&'static str> {
        quadgait_scenario::preset_names()
    }

    /// A copy with `changes` applied (same keywords as the constructor), validated.
    #[pyo3(signature = (**changes))]
    fn replace(&self, changes: Option<&Bound<'_, PyDict>>) -> Result<Self> {
        self.with_changes(changes)
    }

    /// Parameters from a dict of the TOML layout: `dt`, `gaits` and the sections as dicts
    /// (missing keys take their defaults, unknown keys are refused).
    #[classmethod]
    fn from_dict(_cls: &Bound<'_, pyo3::types::PyType>, d: &Bound<'_, PyAny>) -> Result<Self> {
        Self::from_layout(d)
    }

    /// Parameters from a TOML file with the sections `dt`, `[body]`, `[control]`, `[cpg]`,
    /// `[energy]`, `[switching]`, `[[gaits]]`, or from a scenario file (its parameters:
    /// those sections on top of its `preset`, as `quadgait run` reads them). Errors,
    /// validation included, name the file, the line and the key.
    #[classmethod]
    fn from_toml(_cls: &Bound<'_, pyo3::types::PyType>, path: std::path::PathBuf) -> Result<Self> {
        let text = std::fs::read_to_string(&path).map_err(|source| Error::Io {
            path: path.display().to_string(),
            source,
        })?;
        params_from_toml(&text, &path.display().to_string())
    }

    /// Parameters from TOML text (see `from_toml`).
    #[classmethod]
    fn from_toml_str(_cls: &Bound<'_, pyo3::types::PyType>, text: &str) -> Result<Self> {
        params_from_toml(text, "<string>")
    }

    /// Every parameter as a nested dict (the TOML layout).
    fn to_dict<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyAny>> {
        to_py(py, &self.inner)
    }

    /// Every parameter as TOML text; `Params.from_toml_str(p.to_toml()) == p`.
    fn to_toml(&self) -> Result<String> {
        toml::to_string(&self.inner).map_err(|e| Error::invalid("", e.to_string()))
    }

    /// The value of the top-level field `name` (what the attribute of that name returns):
    /// `dt` a float, a section its class, `gaits` a tuple of `Gait`.
    fn _get<'py>(&self, py: Python<'py>, name: &str) -> Result<Bound<'py, PyAny>> {
        if let Some(s) = section_object(py, &self.inner, name)? {
            return Ok(s);
        }
        let top = <core::Params as Section>::FIELDS;
        match top.iter().find(|f| f.name == name).map(|f| f.ty) {
            Some(FieldType::Ladder) => {
                let items: Vec<Gait> = self
                    .inner
                    .gaits
                    .gaits()
                    .iter()
                    .map(|g| Gait { inner: g.clone() })
                    .collect();
                Ok(PyTuple::new(py, items)?.into_any())
            }
            _ => field_value(py, &self.inner, top, name),
        }
    }

    /// Names of the gaits of the ladder, slowest first.
    #[getter]
    fn gait_names(&self) -> Vec<String> {
        self.inner.gaits.names().map(String::from).collect()
    }

    /// The derived constants and closed forms (`Model`).
    #[getter]
    fn model(&self) -> Result<PyModel> {
        PyModel::from_params(&self.inner)
    }

    /// Bit-for-bit equality of every value (0.0 differs from -0.0).
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyParams>()
            .map(|o| serde_bits_eq(&o.get().inner, &self.inner))
            .unwrap_or(false)
    }

    /// A hash of the values' bits, consistent with `==`.
    fn __hash__(&self) -> Result<u64> {
        serde_bits_hash(&self.inner)
    }

    /// `Params(...)` with only the fields that differ from the defaults.
    fn __repr__(&self, py: Python<'_>) -> Result<String> {
        let d = core::Params::default();
        let mut parts = Vec::new();
        if self.inner.dt.to_bits() != d.dt.to_bits() {
            parts.push(format!(
                "dt={}",
                field_value(py, &self.inner, <core::Params as Section>::FIELDS, "dt")?.repr()?
            ));
        }
        let now = to_py(py, &self.inner)?;
        let def = to_py(py, &d)?;
        for (key, fields) in PARAM_SECTIONS {
            let a = now.get_item(key)?;
            let b = def.get_item(key)?;
            for f in *fields {
                let x = pick(&a, f)?;
                if x.repr()?.to_string() != pick(&b, f)?.repr()?.to_string() {
                    parts.push(format!("{}={}", f.name, x.repr()?));
                }
            }
        }
        if self.inner.gaits != d.gaits {
            let gaits: Vec<String> = self
                .inner
                .gaits
                .gaits()
                .iter()
                .map(|g| {
                    let name = pyo3::types::PyString::new(py, g.name.as_str())
                        .repr()
                        .map(|r| r.to_string())
                        .unwrap_or_default();
                    format!("({name}, {})", py_float(g.beta))
                })
                .collect();
            parts.push(format!("gaits=[{}]", gaits.join(", ")));
        }
        Ok(format!("Params({})", parts.join(", ")))
    }

    fn __copy__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __deepcopy__<'py>(slf: PyRef<'py, Self>, _memo: &Bound<'py, PyAny>) -> PyRef<'py, Self> {
        slf
    }

    /// Pickling: rebuilt from `to_dict()`.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> Result<(Bound<'py, PyAny>, (Bound<'py, PyAny>,))> {
        let ctor = slf.get_type().getattr("from_dict")?;
        Ok((ctor, (to_py(slf.py(), &slf.get().inner)?,)))
    }
}

/// Parameters from TOML text: a parameter file, or a scenario file (one with a `duration`
/// or a `[speed]`, the keys every scenario has and no parameter file), whose parameters
/// are read as the CLI reads them, preset included. A validation error names `source`
/// and the line of the key; a misspelt key of a parameter file is reported as one.
fn params_from_toml(text: &str, source: &str) -> Result<PyParams> {
    let table: toml::Table = from_toml_text(text, source)?;
    if table.contains_key("duration") || table.contains_key("speed") {
        use quadgait_scenario::ScenarioError as S;
        let scenario = quadgait_scenario::Scenario::from_toml_str(text).map_err(|e| match e {
            S::Syntax(mut l) | S::Invalid(mut l) => {
                l.file = Some(source.into());
                Error::Scenario {
                    field: l.key.as_str().to_string(),
                    message: l.to_string(),
                }
            }
            other => Error::from(other),
        })?;
        return Ok(PyParams {
            inner: scenario.params(),
        });
    }
    let p: core::Params = from_toml_text(text, source)?;
    p.validate().map_err(|e| {
        let at = quadgait_scenario::KeyPath::new(e.path().to_string())
            .locate_in_toml(text)
            .map(|(line, _)| format!("{source}:{line}: "))
            .unwrap_or_default();
        Error::value(e.path().to_string(), e.value, format!("{at}{e}"))
    })?;
    Ok(PyParams { inner: p })
}

/// The `params` argument of `Simulator`, `Plant` and `Controller` (`cls`): a `Params` or
/// None for the defaults. A str (`Simulator("walk", 1.0)`: the gait in the place of the
/// parameters) or a dict says what to write instead.
pub fn params_arg(params: Option<&Bound<'_, PyAny>>, cls: &str) -> Result<core::Params> {
    let Some(obj) = params.filter(|o| !o.is_none()) else {
        return Ok(core::Params::default());
    };
    if let Ok(p) = obj.cast::<PyParams>() {
        return Ok(p.get().inner.clone());
    }
    let hint = if let Ok(s) = obj.extract::<String>() {
        format!(
            ": the first argument is the parameters; name the gait and the speed, \
             {cls}(gait={s:?}, speed=...)"
        )
    } else if obj.is_instance_of::<PyDict>() {
        "; build one with quadgait.Params(**d) (field names) or quadgait.Params.from_dict(d) \
         (the TOML layout)"
            .to_string()
    } else {
        String::new()
    };
    Err(Error::type_error(
        "params",
        format!(
            "params must be a quadgait.Params or None, got {} {}{hint}",
            type_name(obj),
            shown(obj)
        ),
    ))
}

/// Refuses keyword arguments `cls` does not take, as Python would but with the public
/// name (`Simulator()`, not pyo3's `Simulator.__new__()`), a suggestion and the list.
pub fn no_unknown_keywords(
    cls: &str,
    extra: Option<&Bound<'_, PyDict>>,
    names: &[&str],
) -> Result<()> {
    let Some((k, _)) = extra.and_then(|d| d.iter().next()) else {
        return Ok(());
    };
    let key = k.extract::<String>().unwrap_or_else(|_| k.to_string());
    let hint = suggestion(&key, names.iter().copied())
        .map(|s| format!(" (did you mean {s}?)"))
        .unwrap_or_default();
    Err(Error::type_error(
        key.clone(),
        format!(
            "{cls}() got an unexpected keyword argument {key:?}{hint}; its arguments are {}",
            names.join(", ")
        ),
    ))
}

/// A float as Python's `repr` writes it (`1.0`, not `1`; the shortest text that reads back).
pub fn py_float(f: f64) -> String {
    if f.is_nan() {
        "nan".into()
    } else if f.is_infinite() {
        if f > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        }
    } else if f == f.trunc() && f.abs() < 1e16 {
        format!("{f:.1}")
    } else {
        format!("{f}")
    }
}

/// Constants derived from a parameter set, and the closed forms of section 3 (eqs 1, 2,
/// 15, 16) evaluated by the same Rust code the simulator uses.
#[pyclass(frozen, name = "Model", module = "quadgait._core")]
pub struct PyModel {
    pub(crate) model: core::Model,
}

impl PyModel {
    /// The model of `p` (validated).
    pub fn from_params(p: &core::Params) -> Result<Self> {
        Ok(Self {
            model: core::Model::new(p.clone())?,
        })
    }
}

/// Applies `f` elementwise to a float or an array-like (returning a float or an ndarray of
/// the same shape).
fn map_array<'py>(
    x: &Bound<'py, PyAny>,
    field: &str,
    f: impl Fn(f64) -> f64,
) -> Result<Bound<'py, PyAny>> {
    let py = x.py();
    if let Ok(v) = x.extract::<f64>() {
        if !x.is_instance_of::<pyo3::types::PyBool>() && !x.hasattr("ndim")? {
            return Ok(pyo3::types::PyFloat::new(py, f(v)).into_any());
        }
    }
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (x, "float64")).map_err(|_| {
        Error::type_error(
            field,
            format!(
                "{field} must be a number or an array of numbers, got {}",
                type_name(x)
            ),
        )
    })?;
    let arr = arr
        .cast_into::<PyArrayDyn<f64>>()
        .map_err(|_| Error::type_error(field, format!("{field} must be an array of float64")))?;
    let ro = arr.readonly();
    let out = ro.as_array().mapv(&f);
    let shape = arr.shape().to_vec();
    let out = numpy::PyArray::from_owned_array(py, out);
    debug_assert_eq!(out.shape(), shape.as_slice());
    Ok(out.into_any())
}

/// Applies `f` elementwise to two floats or array-likes broadcast together (numpy's
/// rules): a float when both are numbers, else an ndarray of the broadcast shape.
fn map_array2<'py>(
    x: &Bound<'py, PyAny>,
    y: &Bound<'py, PyAny>,
    names: (&str, &str),
    f: impl Fn(f64, f64) -> f64,
) -> Result<Bound<'py, PyAny>> {
    let py = x.py();
    let scalar = |v: &Bound<'py, PyAny>| -> Result<Option<f64>> {
        Ok(
            if v.is_instance_of::<pyo3::types::PyBool>() || v.hasattr("ndim")? {
                None
            } else {
                v.extract::<f64>().ok()
            },
        )
    };
    if let (Some(a), Some(b)) = (scalar(x)?, scalar(y)?) {
        return Ok(pyo3::types::PyFloat::new(py, f(a, b)).into_any());
    }
    let np = py.import("numpy")?;
    let as_array = |v: &Bound<'py, PyAny>, name: &str| -> Result<Bound<'py, PyAny>> {
        np.call_method1("asarray", (v, "float64")).map_err(|_| {
            Error::type_error(
                name,
                format!(
                    "{name} must be a number or an array of numbers, got {}",
                    type_name(v)
                ),
            )
        })
    };
    let (a, b) = (as_array(x, names.0)?, as_array(y, names.1)?);
    let pair = np.call_method1("broadcast_arrays", (&a, &b)).map_err(|e| {
        Error::invalid(
            format!("{}, {}", names.0, names.1),
            format!("{} and {} do not broadcast together: {e}", names.0, names.1),
        )
    })?;
    let flat = |i: usize| -> Result<Vec<f64>> {
        let arr = np.call_method1("ravel", (pair.get_item(i)?,))?;
        let arr = np.call_method1("ascontiguousarray", (arr, "float64"))?;
        let arr = arr
            .cast_into::<numpy::PyArray1<f64>>()
            .map_err(|_| Error::invalid("", "broadcast did not give a float64 array"))?;
        Ok(arr
            .readonly()
            .as_slice()
            .map_err(|e| Error::invalid("", e.to_string()))?
            .to_vec())
    };
    let (va, vb) = (flat(0)?, flat(1)?);
    let out: Vec<f64> = va.iter().zip(&vb).map(|(&p, &q)| f(p, q)).collect();
    let shape = pair.get_item(0)?.getattr("shape")?;
    Ok(numpy::PyArray1::from_vec(py, out)
        .call_method1("reshape", (shape,))?
        .into_any())
}

#[pymethods]
impl PyModel {
    #[new]
    #[pyo3(signature = (params = None))]
    fn py_new(params: Option<&Bound<'_, PyParams>>) -> Result<Self> {
        match params {
            Some(p) => Self::from_params(&p.get().inner),
            None => Self::from_params(&core::Params::default()),
        }
    }

    /// K1 = 4 b / Y_d^2, J s/m^2 (eqs 11, 12).
    #[getter]
    fn k1(&self) -> f64 {
        self.model.energy().k1
    }

    /// K2, J/s (eq 14).
    #[getter]
    fn k2(&self) -> f64 {
        self.model.energy().k2
    }

    /// Least energy per distance 2 sqrt(K1 K2), J/m, the same for every duty factor.
    #[getter]
    fn min_energy(&self) -> f64 {
        self.model.energy().min_energy()
    }

    /// Switching threshold E_sw = ratio * 2 sqrt(K1 K2), J/m.
    #[getter]
    fn switch_energy(&self) -> f64 {
        self.model.switch_energy()
    }

    /// Theta0 of eq (16), rad: the amplitude of least energy.
    #[getter]
    fn optimal_amplitude(&self) -> f64 {
        self.model.optimal_amplitude()
    }

    /// Gait names, slowest first.
    #[getter]
    fn gait_names(&self) -> Vec<String> {
        self.model
            .params()
            .gaits
            .names()
            .map(String::from)
            .collect()
    }

    /// Duty factors beta of the ladder, slowest first.
    #[getter]
    fn betas(&self) -> Vec<f64> {
        self.model
            .gait_indices()
            .map(|g| self.model.gait(g).beta)
            .collect()
    }

    /// Gait periods T = T_sw / (1 - beta), s.
    #[getter]
    fn periods(&self) -> Vec<f64> {
        self.model
            .gait_indices()
            .map(|g| self.model.gait(g).period)
            .collect()
    }

    /// Speeds of least energy v0 of each gait, m/s (eq 2).
    #[getter]
    fn optimal_speeds(&self) -> Vec<f64> {
        self.model
            .gait_indices()
            .map(|g| self.model.optimal_speed(g))
            .collect()
    }

    /// Speed ratios (x_up, x_down) = (r + sqrt(r^2 - 1), 1 / x_up) at which the rule
    /// leaves a gait, relative to its v0 (docs/MODEL.md section 8).
    #[getter]
    fn switch_speed_ratios(&self) -> (f64, f64) {
        core::energy::switch_speed_ratios(self.model.params().switching.ratio)
    }

    /// Predicted switch speeds per gait, m/s: a list of (up, down), where up is the speed
    /// at which the rule leaves the gait for the next faster one (None for the last gait)
    /// and down the speed at which it leaves for the slower one (None for the first).
    #[getter]
    fn predicted_switch_speeds(&self) -> Vec<(Option<f64>, Option<f64>)> {
        let n = self.model.num_gaits();
        self.model
            .gait_indices()
            .enumerate()
            .map(|(i, g)| {
                let (up, down) = self.model.predicted_switch_speeds(g);
                ((i + 1 < n).then_some(up), (i > 0).then_some(down))
            })
            .collect()
    }

    /// Eq (1): energy per unit distance E(v, beta), J/m, of a speed `v` (m/s) and a duty
    /// factor `beta`: numbers or arrays, broadcast together as numpy does.
    fn energy<'py>(
        &self,
        v: &Bound<'py, PyAny>,
        beta: &Bound<'py, PyAny>,
    ) -> Result<Bound<'py, PyAny>> {
        let e = self.model.energy();
        map_array2(v, beta, ("v", "beta"), |x, b| e.energy(x, b))
    }

    /// Eq (15) solved for the amplitude Theta(v, beta), rad; `v` (m/s) and `beta` numbers or
    /// arrays, broadcast together.
    fn amplitude<'py>(
        &self,
        v: &Bound<'py, PyAny>,
        beta: &Bound<'py, PyAny>,
    ) -> Result<Bound<'py, PyAny>> {
        let e = self.model.energy();
        map_array2(v, beta, ("v", "beta"), |x, b| e.amplitude(x, b))
    }

    /// Eq (15): speed reached with amplitude `theta` (rad) at duty factor `beta`, m/s;
    /// numbers or arrays, broadcast together.
    fn speed_from_amplitude<'py>(
        &self,
        theta: &Bound<'py, PyAny>,
        beta: &Bound<'py, PyAny>,
    ) -> Result<Bound<'py, PyAny>> {
        let e = self.model.energy();
        map_array2(theta, beta, ("theta", "beta"), |x, b| {
            e.speed_from_amplitude(x, b)
        })
    }

    /// Eq (16): energy per unit distance from the amplitude `theta` (rad) alone, J/m.
    fn energy_from_amplitude<'py>(&self, theta: &Bound<'py, PyAny>) -> Result<Bound<'py, PyAny>> {
        let e = self.model.energy();
        map_array(theta, "theta", |x| e.energy_from_amplitude(x))
    }

    /// The parameters of this model.
    #[getter]
    fn params(&self) -> PyParams {
        PyParams {
            inner: self.model.params().clone(),
        }
    }

    /// Models compare by value: equal when their parameters are (bit for bit), since
    /// everything else is derived from them.
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyModel>()
            .map(|o| serde_bits_eq(o.get().model.params(), self.model.params()))
            .unwrap_or(false)
    }

    /// A hash of the parameters' bits, consistent with `==`.
    fn __hash__(&self) -> Result<u64> {
        serde_bits_hash(self.model.params())
    }

    fn __copy__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __deepcopy__<'py>(slf: PyRef<'py, Self>, _memo: &Bound<'py, PyAny>) -> PyRef<'py, Self> {
        slf
    }

    /// Pickling: rebuilt as `Model(params)`.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (PyParams,))> {
        Ok((slf.get_type().into_any(), (slf.get().params(),)))
    }

    fn __repr__(&self) -> String {
        format!(
            "Model(k1={}, k2={}, switch_energy={}, optimal_speeds={:?})",
            self.model.energy().k1,
            self.model.energy().k2,
            self.model.switch_energy(),
            self.optimal_speeds()
        )
    }
}
