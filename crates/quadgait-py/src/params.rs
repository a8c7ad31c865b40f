//! `quadgait.Params` and its read-only sections, and `quadgait.Model` (derived constants
//! and the closed forms of section 3).
//!
//! The Python face keeps no second copy of the parameter list: values go in and out
//! through the core's serde schema (see [`crate::convert`]), and are validated by the
//! core's `Params::validate`. The section classes only give attribute access with the
//! units in their docstrings.

use crate::convert::{
    from_toml_text, from_toml_value, py_to_toml, reduce_to, serde_bits_eq, serde_bits_hash,
    to_toml_value, toml_to_py, type_name,
};
use crate::errors::{Error, Result};
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use quadgait_core as core;

/// The sections of the schema, in order.
pub const SECTIONS: [&str; 5] = ["body", "control", "cpg", "energy", "switching"];

/// Every field name of every section is unique across sections, so `replace(mass=400)` is
/// unambiguous. Returns the section of a field name.
fn section_of(field: &str) -> Option<&'static str> {
    Some(match field {
        "mass" | "inertia" | "hip_offset" | "gravity" | "friction" => "body",
        "height" | "pitch" | "b_x" | "k_y" | "b_y" | "k_psi" | "b_psi" | "ankle_torque" => {
            "control"
        }
        "swing_time" | "coupling_gain" | "diagonal_coupling" | "k_d" | "beta0" | "d_kick"
        | "swing_lag" | "swing_length_ratio" => "cpg",
        "viscosity" | "basal" => "energy",
        "enabled" | "ratio" | "dwell_cycles" | "speed_source" => "switching",
        _ => return None,
    })
}

/// The fields whose default is "absent" (`None` in Python): `replace(friction=None)` and
/// a section dict `{"friction": None}` restore the default.
const OPTIONAL_FIELDS: [&str; 1] = ["friction"];

macro_rules! section_class {
    (
        $(#[doc = $cdoc:literal])*
        $ty:ident, $pyname:literal, $core:ty, $key:literal,
        { $( $(#[doc = $doc:literal])* $name:ident : $ret:ty = |$s:ident| $e:expr ; )* }
    ) => {
        $(#[doc = $cdoc])*
        #[pyclass(frozen, name = $pyname, module = "quadgait._core")]
        #[derive(Clone)]
        pub struct $ty {
            pub(crate) inner: $core,
        }

        #[pymethods]
        #[allow(clippy::needless_question_mark)]
        impl $ty {
            $(
                $(#[doc = $doc])*
                #[getter]
                fn $name(&self) -> $ret {
                    let $s = &self.inner;
                    $e
                }
            )*

            /// The section as a dict (the TOML layout of its `[section]` table).
            fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                Ok(toml_to_py(py, &to_toml_value(&self.inner)?)?)
            }

            fn __repr__(&self) -> String {
                let mut parts = Vec::new();
                if let Ok(toml::Value::Table(t)) = to_toml_value(&self.inner) {
                    for (k, v) in t {
                        parts.push(format!("{k}={}", repr_value(&v)));
                    }
                }
                format!("{}({})", $pyname, parts.join(", "))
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
            ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyAny>,))> {
                reduce_to(slf.as_any(), "from_dict", &slf.get().inner)
            }

            /// The section from a dict of its TOML table (`to_dict()` output, the way it
            /// unpickles). Types and keys are checked, values are not: a section is read
            /// only, `Params` checks the values it is built with.
            #[classmethod]
            fn from_dict(
                _cls: &Bound<'_, pyo3::types::PyType>,
                d: &Bound<'_, PyAny>,
            ) -> Result<Self> {
                if !d.is_instance_of::<PyDict>() {
                    return Err(Error::type_error(
                        $key,
                        format!("from_dict expects a dict, got {}", type_name(d)),
                    ));
                }
                let inner: $core = from_toml_value(py_to_toml(d, $key)?, $key)?;
                Ok(Self { inner })
            }
        }

        impl $ty {
            /// The schema key of this section.
            pub const KEY: &'static str = $key;
        }
    };
}

fn repr_value(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(f) => py_float(*f),
        toml::Value::Boolean(b) => {
            if *b {
                "True".into()
            } else {
                "False".into()
            }
        }
        toml::Value::String(s) => format!("{s:?}"),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Array(a) => format!(
            "({})",
            a.iter().map(repr_value).collect::<Vec<_>>().join(", ")
        ),
        toml::Value::Table(t) => format!(
            "{{{}}}",
            t.iter()
                .map(|(k, v)| format!("{k:?}: {}", repr_value(v)))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        toml::Value::Datetime(d) => format!("{:?}", d.to_string()),
    }
}

/// A float as Python's `repr` writes it (`1.0`, not `1`).
fn py_float(f: f64) -> String {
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

type Leg4 = (f64, f64, f64, f64);

section_class! {
    /// The trunk and the leg attachment points (read-only; change with `Params.replace`).
    Body, "Body", core::Body, "body",
    {
        /// Trunk mass m, kg. Default 500.
        mass: f64 = |b| b.mass;
        /// Trunk pitch moment of inertia I about the centre of mass, kg m^2. Default 130.
        inertia: f64 = |b| b.inertia;
        /// Hip offsets l_i along the trunk axis, m, legs (LF, RF, LH, RH); positive fore,
        /// negative hind. Default (0.6, 0.6, -0.6, -0.6).
        hip_offset: Leg4 = |b| (b.hip_offset[0], b.hip_offset[1], b.hip_offset[2], b.hip_offset[3]);
        /// Gravitational acceleration g, m/s^2. Default 9.81.
        gravity: f64 = |b| b.gravity;
        /// Coefficient of friction mu between foot and ground, dimensionless. Default None:
        /// unlimited, the paper's no-slip assumption. With a value, a step in which a stance
        /// leg needs a friction ratio |F_X| / F_Y above mu stops the run with a slip halt.
        friction: Option<f64> = |b| b.friction;
    }
}

section_class! {
    /// The trunk controller of appendix B: targets and PD gains (read-only).
    Control, "Control", core::Control, "control",
    {
        /// Target trunk height Y_d, m; also the leg scale of eqs (11), (15), (20). Default 1.2.
        height: f64 = |c| c.height;
        /// Target trunk attitude psi_d, rad from the downward vertical (pi/2 = horizontal).
        /// Default pi/2.
        pitch: f64 = |c| c.pitch;
        /// Forward damping gain B_X, N s/m. Default 500.
        b_x: f64 = |c| c.b_x;
        /// Vertical stiffness K_Y, N/m. Default 5.0e4.
        k_y: f64 = |c| c.k_y;
        /// Vertical damping B_Y, N s/m. Default 7.0e3.
        b_y: f64 = |c| c.b_y;
        /// Pitch stiffness K_psi, N m/rad. Default 1.3e4.
        k_psi: f64 = |c| c.k_psi;
        /// Pitch damping B_psi, N m s/rad. Default 1820.
        b_psi: f64 = |c| c.b_psi;
        /// Whether stance legs have an ankle torque (3 actuators per leg). Default True.
        ankle_torque: bool = |c| c.ankle_torque;
    }
}

section_class! {
    /// The central pattern generator (section 4.1) and the swing legs (read-only).
    Cpg, "Cpg", core::Cpg, "cpg",
    {
        /// Swing time T_sw, s, the same for every gait: period T = T_sw / (1 - beta).
        /// Default 0.35.
        swing_time: f64 = |c| c.swing_time;
        /// Oscillator coupling gain K_c, rad/s. Default 5.
        coupling_gain: f64 = |c| c.coupling_gain;
        /// Also couple the diagonal pairs (LF-RH, RF-LH). Default False.
        diagonal_coupling: bool = |c| c.diagonal_coupling;
        /// Time-scale factor k_D of the target dynamics (18), (19), 1/s. Default 3.
        k_d: f64 = |c| c.k_d;
        /// Duty factor beta_0 at which the D1 potential (17) flips, dimensionless, strictly
        /// between the ladder's last two rungs (only the fastest gait is in phase). Default 0.375.
        beta0: f64 = |c| c.beta0;
        /// Nudge d_kick, rad, given at a switch to a target on a just-unstable fixed point.
        /// Default 0.1.
        d_kick: f64 = |c| c.d_kick;
        /// Time constant tau_sw of the swing leg's lag behind its hip target, s. Default 0.01.
        swing_lag: f64 = |c| c.swing_lag;
        /// Swing leg length as a fraction of Y_d, dimensionless. Default 0.9.
        swing_length_ratio: f64 = |c| c.swing_length_ratio;
    }
}

section_class! {
    /// The energy model of section 3 (read-only).
    Energy, "Energy", core::Energy, "energy",
    {
        /// Muscle viscosity b, N m s/rad; K1 = 4 b / Y_d^2 (eqs 11, 12). Default 60.
        viscosity: f64 = |e| e.viscosity;
        /// Basal coefficient K2 of eq (14), J/s. Default 1500.
        basal: f64 = |e| e.basal;
    }
}

section_class! {
    /// The energy-based switching rule of section 5.2.1 (read-only).
    Switching, "Switching", core::Switching, "switching",
    {
        /// Whether the rule runs at all (False: the gait stays fixed). Default True.
        enabled: bool = |s| s.enabled;
        /// E_sw / (2 sqrt(K1 K2)), dimensionless; must exceed the ladder's chatter bound
        /// (2/sqrt(3) = 1.1547 for walk/trot/gallop). Default 1.2.
        ratio: f64 = |s| s.ratio;
        /// Cycles of the new gait during which no further switch happens. Default 1.
        dwell_cycles: f64 = |s| s.dwell_cycles;
        /// Speed the rule reads: "measured" (trunk Xdot) or "commanded". Default "measured".
        speed_source: &'static str = |s| match s.speed_source {
            core::SpeedSource::Measured => "measured",
            core::SpeedSource::Commanded => "commanded",
        };
    }
}

section_class! {
    /// One rung of the gait ladder (read-only).
    Gait, "Gait", core::Gait, "gaits",
    {
        /// Name shown in reports, for example "walk" (at most 16 bytes).
        name: String = |g| g.name.as_str().to_string();
        /// Duty factor beta: the fraction of a cycle each leg is on the ground, in (0, 1).
        beta: f64 = |g| g.beta;
    }
}

/// Every parameter of a run (docs/MODEL.md section 10 defaults), validated on construction and
/// immutable: derive changed sets with `replace(**changes)`.
///
/// Sections mirror the TOML layout: `dt`, `body`, `control`, `cpg`, `energy`, `switching`,
/// `gaits`. Keyword arguments (here and in `replace`) are either field names, which are
/// unique across sections (`Params(mass=400, ratio=1.3)`), or whole sections as dicts
/// (`Params(body={"mass": 400})`), or `dt`, or `gaits` (a list of `Gait`, `(name, beta)`
/// pairs or `{"name", "beta"}` dicts, or a dict `{name: beta}`, slowest first).
/// Invalid values raise `ParamError` naming the field and the value; values of the wrong
/// type raise `TypeError`.
#[pyclass(frozen, name = "Params", module = "quadgait._core")]
#[derive(Clone)]
pub struct PyParams {
    pub(crate) inner: core::Params,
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
        let mut root = match to_toml_value(&self.inner)? {
            toml::Value::Table(t) => t,
            _ => {
                return Err(Error::invalid(
                    "",
                    "parameters did not serialize to a table",
                ))
            }
        };
        for (k, v) in changes.iter() {
            let key: String = k.extract()?;
            if SECTIONS.contains(&key.as_str()) {
                if let Some(whole) = section_object(&v)? {
                    // A section object replaces the section, absent fields included.
                    root.insert(key.clone(), toml::Value::Table(whole));
                    continue;
                }
                let d = v.cast::<PyDict>().map_err(|_| {
                    Error::type_error(
                        key.clone(),
                        format!("{key} must be a dict of fields, got {}", type_name(&v)),
                    )
                })?;
                let table = root
                    .entry(key.clone())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()));
                if let toml::Value::Table(t) = table {
                    for (fk, fv) in d.iter() {
                        let fk: String = fk.extract().map_err(|_| {
                            Error::type_error(key.clone(), format!("{key}: keys must be str"))
                        })?;
                        if fv.is_none() && OPTIONAL_FIELDS.contains(&fk.as_str()) {
                            t.remove(&fk);
                        } else {
                            let path = format!("{key}.{fk}");
                            t.insert(fk, py_to_toml(&fv, &path)?);
                        }
                    }
                }
            } else if key == "dt" {
                root.insert(key.clone(), py_to_toml(&v, "dt")?);
            } else if key == "gaits" {
                root.insert(key.clone(), gaits_value(&v)?);
            } else if let Some(section) = section_of(&key) {
                let table = root
                    .entry(section)
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()));
                if let toml::Value::Table(t) = table {
                    if v.is_none() && OPTIONAL_FIELDS.contains(&key.as_str()) {
                        // None: the field's default, "absent" (unlimited friction).
                        t.remove(&key);
                    } else {
                        t.insert(key.clone(), py_to_toml(&v, &format!("{section}.{key}"))?);
                    }
                }
            } else {
                return Err(Error::type_error(
                    key.clone(),
                    format!(
                        "unknown parameter {key:?}: expected a field name (mass, ratio, ...), \
                         a section (body, control, cpg, energy, switching), dt or gaits"
                    ),
                ));
            }
        }
        let p: core::Params = from_toml_value(toml::Value::Table(root), "")?;
        Self::new_checked(p)
    }
}

/// A section object (`Body`, `Control`...) as its TOML table; `None` for anything else.
fn section_object(v: &Bound<'_, PyAny>) -> Result<Option<toml::Table>> {
    let value = if let Ok(b) = v.cast::<Body>() {
        to_toml_value(&b.get().inner)?
    } else if let Ok(c) = v.cast::<Control>() {
        to_toml_value(&c.get().inner)?
    } else if let Ok(c) = v.cast::<Cpg>() {
        to_toml_value(&c.get().inner)?
    } else if let Ok(e) = v.cast::<Energy>() {
        to_toml_value(&e.get().inner)?
    } else if let Ok(s) = v.cast::<Switching>() {
        to_toml_value(&s.get().inner)?
    } else {
        return Ok(None);
    };
    match value {
        toml::Value::Table(t) => Ok(Some(t)),
        _ => Err(Error::invalid("", "a section did not serialize to a table")),
    }
}

/// The ladder from the accepted Python forms.
fn gaits_value(v: &Bound<'_, PyAny>) -> Result<toml::Value> {
    let mut out = Vec::new();
    if let Ok(d) = v.cast::<PyDict>() {
        for (i, (name, beta)) in d.iter().enumerate() {
            let mut t = toml::Table::new();
            t.insert(
                "name".into(),
                py_to_toml(&name, &format!("gaits[{i}].name"))?,
            );
            t.insert(
                "beta".into(),
                py_to_toml(&beta, &format!("gaits[{i}].beta"))?,
            );
            out.push(toml::Value::Table(t));
        }
        return Ok(toml::Value::Array(out));
    }
    if v.is_instance_of::<pyo3::types::PyString>() || !v.hasattr("__iter__")? {
        return Err(Error::type_error(
            "gaits",
            format!("gaits must be a list of gaits, got {}", type_name(v)),
        ));
    }
    for (i, item) in v.try_iter()?.enumerate() {
        let item = item?;
        let path = format!("gaits[{i}]");
        if let Ok(g) = item.cast::<Gait>() {
            out.push(to_toml_value(&g.get().inner)?);
        } else if let Ok(t) = item.cast::<PyTuple>() {
            if t.len() != 2 {
                return Err(Error::type_error(
                    path.clone(),
                    format!("{path} must be a (name, beta) pair, got {} items", t.len()),
                ));
            }
            let mut tab = toml::Table::new();
            tab.insert(
                "name".into(),
                py_to_toml(&t.get_item(0)?, &format!("{path}.name"))?,
            );
            tab.insert(
                "beta".into(),
                py_to_toml(&t.get_item(1)?, &format!("{path}.beta"))?,
            );
            out.push(toml::Value::Table(tab));
        } else {
            out.push(py_to_toml(&item, &path)?);
        }
    }
    Ok(toml::Value::Array(out))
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

    /// Parameters from a dict of the TOML layout (missing keys take their defaults,
    /// unknown keys are refused).
    #[classmethod]
    fn from_dict(_cls: &Bound<'_, pyo3::types::PyType>, d: &Bound<'_, PyAny>) -> Result<Self> {
        if !d.is_instance_of::<PyDict>() {
            return Err(Error::type_error(
                "params",
                format!("from_dict expects a dict, got {}", type_name(d)),
            ));
        }
        let p: core::Params = from_toml_value(py_to_toml(d, "")?, "")?;
        Self::new_checked(p)
    }

    /// Parameters from a TOML file with the sections `dt`, `[body]`, `[control]`, `[cpg]`,
    /// `[energy]`, `[switching]`, `[[gaits]]` (the scenario files' parameter sections).
    /// Errors name the file, the line and the key.
    #[classmethod]
    fn from_toml(_cls: &Bound<'_, pyo3::types::PyType>, path: std::path::PathBuf) -> Result<Self> {
        let text = std::fs::read_to_string(&path).map_err(|source| Error::Io {
            path: path.display().to_string(),
            source,
        })?;
        let p: core::Params = from_toml_text(&text, &path.display().to_string())?;
        Self::new_checked(p)
    }

    /// Parameters from TOML text (see `from_toml`).
    #[classmethod]
    fn from_toml_str(_cls: &Bound<'_, pyo3::types::PyType>, text: &str) -> Result<Self> {
        let p: core::Params = from_toml_text(text, "<string>")?;
        Self::new_checked(p)
    }

    /// Every parameter as a nested dict (the TOML layout).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(toml_to_py(py, &to_toml_value(&self.inner)?)?)
    }

    /// Every parameter as TOML text; `Params.from_toml_str(p.to_toml()) == p`.
    fn to_toml(&self) -> Result<String> {
        toml::to_string(&self.inner).map_err(|e| Error::invalid("", e.to_string()))
    }

    /// Fixed time step, s. Default 0.001.
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt
    }

    /// Trunk and legs (`Body`).
    #[getter]
    fn body(&self) -> Body {
        Body {
            inner: self.inner.body,
        }
    }

    /// Trunk controller (`Control`).
    #[getter]
    fn control(&self) -> Control {
        Control {
            inner: self.inner.control,
        }
    }

    /// Oscillators and swing (`Cpg`).
    #[getter]
    fn cpg(&self) -> Cpg {
        Cpg {
            inner: self.inner.cpg,
        }
    }

    /// Energy model (`Energy`).
    #[getter]
    fn energy(&self) -> Energy {
        Energy {
            inner: self.inner.energy,
        }
    }

    /// Switching rule (`Switching`).
    #[getter]
    fn switching(&self) -> Switching {
        Switching {
            inner: self.inner.switching,
        }
    }

    /// The gait ladder, slowest first: a tuple of `Gait`.
    #[getter]
    fn gaits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let items: Vec<Gait> = self
            .inner
            .gaits
            .gaits()
            .iter()
            .map(|g| Gait { inner: g.clone() })
            .collect();
        PyTuple::new(py, items)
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
    fn __repr__(&self) -> String {
        let d = core::Params::default();
        let (Ok(toml::Value::Table(now)), Ok(toml::Value::Table(def))) =
            (to_toml_value(&self.inner), to_toml_value(&d))
        else {
            return "Params(...)".into();
        };
        let mut parts = Vec::new();
        for (k, v) in &now {
            match (v, def.get(k)) {
                (toml::Value::Table(t), Some(toml::Value::Table(dt))) => {
                    for (fk, fv) in t {
                        if dt.get(fk) != Some(fv) {
                            parts.push(format!("{fk}={}", repr_value(fv)));
                        }
                    }
                }
                (v, Some(dv)) if v == dv => {}
                (toml::Value::Array(a), _) if k == "gaits" => parts.push(format!(
                    "gaits=[{}]",
                    a.iter()
                        .map(|g| format!(
                            "({}, {})",
                            g.get("name").map(repr_value).unwrap_or_default(),
                            g.get("beta").map(repr_value).unwrap_or_default()
                        ))
                        .collect::<Vec<_>>()
                        .join(", ")
                )),
                (v, _) => parts.push(format!("{k}={}", repr_value(v))),
            }
        }
        format!("Params({})", parts.join(", "))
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
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyAny>,))> {
        let py = slf.py();
        let ctor = slf.get_type().getattr("from_dict")?;
        Ok((ctor, (slf.get().to_dict(py)?,)))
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

    /// Eq (1): energy per unit distance E(v, beta), J/m, elementwise over `v` (m/s).
    fn energy<'py>(&self, v: &Bound<'py, PyAny>, beta: f64) -> Result<Bound<'py, PyAny>> {
        let e = self.model.energy();
        map_array(v, "v", |x| e.energy(x, beta))
    }

    /// Eq (15) solved for the amplitude Theta(v, beta), rad, elementwise over `v` (m/s).
    fn amplitude<'py>(&self, v: &Bound<'py, PyAny>, beta: f64) -> Result<Bound<'py, PyAny>> {
        let e = self.model.energy();
        map_array(v, "v", |x| e.amplitude(x, beta))
    }

    /// Eq (15): speed reached with amplitude `theta` (rad) at duty factor `beta`, m/s.
    fn speed_from_amplitude<'py>(
        &self,
        theta: &Bound<'py, PyAny>,
        beta: f64,
    ) -> Result<Bound<'py, PyAny>> {
        let e = self.model.energy();
        map_array(theta, "theta", |x| e.speed_from_amplitude(x, beta))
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
