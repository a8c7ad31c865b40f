//! The sweep definition: a base parameter set, a grid over any of its keys, and the
//! experiments to run at every grid point. Read from TOML (or JSON, same schema):
//!
//! ```toml
//! name = "ratio-and-mass"
//!
//! [base]                    # the scenario parameter sections: dt, body, control, cpg,
//! dt = 0.001                # energy, switching, gaits (each on top of the defaults)
//! [base.body]
//! mass = 500.0
//!
//! [grid]                    # key path in `base` -> values; the sweep takes every
//! "switching.ratio" = [1.2, 1.3]   # combination (keys in sorted order, the last varying
//! "body.mass" = [400.0, 500.0]     # fastest)
//!
//! [transition_map]          # slow ramps up and down: switch speeds and hysteresis
//! v_min = 0.5               # m/s
//! v_max = 12.0              # m/s
//! ramp_time = 30.0          # s for each ramp
//! hold = 2.0                # s at v_max between the ramps, and at v_min before and after
//!
//! [cost_table]              # steady runs, switching off, in every gait
//! speeds = [1.0, 2.0, 3.0]  # m/s
//! duration = 8.0            # s per run
//! measure = 4.0             # s at the end over which energies are measured
//! # gaits = ["walk", "trot"] # default: every gait of the ladder
//! ```
//!
//! A top-level `friction_threshold` (default 1.0) is the friction ratio |F_X| / F_Y above
//! which a row is marked invalid in the tables and plots (docs/MODEL.md section 12).

use crate::error::SweepError;
use quadgait_core::{Model, Params, Shown};
use quadgait_scenario::load::{self, Format};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

/// The transition-map experiment: ramp from `v_min` up to `v_max` and back.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TransitionMap {
    /// Lowest commanded speed, m/s (>= 0). Default 0.5.
    pub v_min: f64,
    /// Highest commanded speed, m/s (> v_min). Default 12.
    pub v_max: f64,
    /// Duration of each ramp, s (> 0). Default 30: slow enough that the measured speed
    /// lags the command by well under 1 %.
    pub ramp_time: f64,
    /// Time held at `v_min` before and after and at `v_max` between the ramps, s (>= 0).
    /// Default 2.
    pub hold: f64,
}

impl Default for TransitionMap {
    fn default() -> Self {
        Self {
            v_min: 0.5,
            v_max: 12.0,
            ramp_time: 30.0,
            hold: 2.0,
        }
    }
}

impl TransitionMap {
    /// Commanded speed at time `t`, m/s.
    pub fn speed_at(&self, t: f64) -> f64 {
        let (h, r) = (self.hold, self.ramp_time);
        let span = self.v_max - self.v_min;
        if t < h {
            self.v_min
        } else if t < h + r {
            self.v_min + span * (t - h) / r
        } else if t < 2.0 * h + r {
            self.v_max
        } else if t < 2.0 * h + 2.0 * r {
            self.v_max - span * (t - 2.0 * h - r) / r
        } else {
            self.v_min
        }
    }

    /// Time at which the ramp down begins, s: switches before it count as "up".
    pub fn peak_end(&self) -> f64 {
        2.0 * self.hold + self.ramp_time
    }

    /// Total simulated time, s.
    pub fn duration(&self) -> f64 {
        3.0 * self.hold + 2.0 * self.ramp_time
    }

    fn validate(&self) -> Result<(), SweepError> {
        let k = "transition_map";
        finite_at_least(&format!("{k}.v_min"), self.v_min, 0.0)?;
        finite_positive(&format!("{k}.ramp_time"), self.ramp_time)?;
        finite_at_least(&format!("{k}.hold"), self.hold, 0.0)?;
        if !(self.v_max.is_finite() && self.v_max > self.v_min) {
            return Err(SweepError::invalid(
                &format!("{k}.v_max"),
                format!(
                    "{k}.v_max must be finite and > v_min = {}, got {}",
                    Shown(self.v_min),
                    Shown(self.v_max)
                ),
            ));
        }
        Ok(())
    }
}

/// The cost-table experiment: steady runs in every gait over a speed grid, switching off.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CostTable {
    /// Commanded speeds, m/s (each finite and > 0). Default 0.5 to 12 in steps of 0.5.
    pub speeds: Vec<f64>,
    /// Duration of each run, s (> measure). Default 8.
    pub duration: f64,
    /// Final window over which energies, forces and speed are measured, s (> 0). Default 4.
    pub measure: f64,
    /// Gaits to run, by name. Default (absent): every gait of the ladder.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gaits: Option<Vec<String>>,
}

impl Default for CostTable {
    fn default() -> Self {
        Self {
            speeds: (1..=24).map(|k| 0.5 * k as f64).collect(),
            duration: 8.0,
            measure: 4.0,
            gaits: None,
        }
    }
}

impl CostTable {
    fn validate(&self, base: &Params) -> Result<(), SweepError> {
        let k = "cost_table";
        if self.speeds.is_empty() {
            return Err(SweepError::invalid(
                &format!("{k}.speeds"),
                format!("{k}.speeds must not be empty"),
            ));
        }
        for (i, &v) in self.speeds.iter().enumerate() {
            finite_positive(&format!("{k}.speeds[{i}]"), v)?;
        }
        finite_positive(&format!("{k}.measure"), self.measure)?;
        if !(self.duration.is_finite() && self.duration > self.measure) {
            return Err(SweepError::invalid(
                &format!("{k}.duration"),
                format!(
                    "{k}.duration must be finite and > measure = {} s, got {}",
                    Shown(self.measure),
                    Shown(self.duration)
                ),
            ));
        }
        if let Some(names) = &self.gaits {
            if names.is_empty() {
                return Err(SweepError::invalid(
                    &format!("{k}.gaits"),
                    format!("{k}.gaits must not be empty"),
                ));
            }
            for (i, n) in names.iter().enumerate() {
                if base.gaits.index_of(n).is_none() {
                    return Err(SweepError::invalid(
                        &format!("{k}.gaits[{i}]"),
                        format!("{k}.gaits[{i}] = {n:?} is not a gait of the ladder"),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// A whole sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// Name, also the output folder's.
    pub name: String,
    /// The parameter set every grid point starts from (scenario sections on top of the
    /// defaults of docs/MODEL.md section 10).
    #[serde(default)]
    pub base: Params,
    /// Key paths in `base` (`"switching.ratio"`, `"body.mass"`, `"dt"`, array elements as
    /// `"body.hip_offset[2]"`) and the values to take. Empty: a single point, the base itself.
    #[serde(default)]
    pub grid: BTreeMap<String, Vec<Value>>,
    /// Ramps up and down at every point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transition_map: Option<TransitionMap>,
    /// Steady runs at every point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cost_table: Option<CostTable>,
    /// Friction ratio |F_X| / F_Y above which a row of the tables and plots is marked
    /// invalid (besides the rows that fell or slipped): the run asked the ground for more
    /// friction than real ground gives (dry grass or soil about 0.5 to 0.8), dimensionless,
    /// finite and > 0. Default 1.0.
    #[serde(default = "default_friction_threshold")]
    pub friction_threshold: f64,
    /// An animal preset (`presets/NAME.toml`: horse, pony, dog, chipmunk) the base starts
    /// from; the `[base]` keys go on top of it. A grid key `"preset"` (a list of names)
    /// varies it per point instead.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// The `[base]` keys as written, before a preset or the defaults filled them in: what
    /// goes on top of each point's preset when the grid varies `"preset"`. Filled in by the
    /// loader (never written by hand); absent for sweeps without presets.
    #[serde(default, skip_serializing_if = "serde_json::Value::is_null")]
    pub base_as_written: Value,
}

/// The grid key that varies the animal preset.
pub const PRESET_KEY: &str = "preset";

/// The default [`Sweep::friction_threshold`].
pub const DEFAULT_FRICTION_THRESHOLD: f64 = 1.0;

fn default_friction_threshold() -> f64 {
    DEFAULT_FRICTION_THRESHOLD
}

/// Whether a sweep names a preset or varies one.
fn uses_presets(s: &Sweep) -> bool {
    s.preset.is_some() || s.grid.contains_key(PRESET_KEY)
}

/// A TOML document as JSON (presets merge in the JSON form, which a shipped sweep keeps).
fn toml_to_json(t: toml::Table) -> Result<Value, SweepError> {
    serde_json::to_value(t).map_err(|e| SweepError::invalid("", e.to_string()))
}

/// One point of the grid: its values and the validated parameters.
#[derive(Clone, Debug)]
pub struct GridPoint {
    /// Index in the grid's order.
    pub index: usize,
    /// `(key, value)` for every grid key, in key order.
    pub values: Vec<(String, Value)>,
    /// The parameters at this point.
    pub params: Params,
}

/// One unit of work: independent of every other, so it can run anywhere.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Task {
    /// The transition map at grid point `point`.
    Transition {
        /// Grid point index.
        point: usize,
    },
    /// One steady run of the cost table.
    Cost {
        /// Grid point index.
        point: usize,
        /// Ladder index of the gait.
        gait: usize,
        /// Index into `cost_table.speeds`.
        speed: usize,
    },
}

/// Most grid points a sweep may have.
pub const MAX_POINTS: usize = 100_000;

impl Sweep {
    /// Parses and validates a TOML sweep; errors name the key path and the line.
    pub fn from_toml_str(text: &str) -> Result<Self, SweepError> {
        Self::from_toml_text(text).map_err(|e| e.with_toml_line(text))
    }

    /// [`Sweep::from_toml_str`] before the line of the offending key is added.
    fn from_toml_text(text: &str) -> Result<Self, SweepError> {
        let table = toml::from_str::<toml::Table>(text);
        if let Ok(t) = &table {
            check_grid_finite(&toml::Value::Table(t.clone()))?;
        }
        // Read once as written, so that a wrong type keeps its line; then put the base on
        // top of its preset, if it names one.
        let s: Self = load::from_toml_str(text).map_err(SweepError::from)?;
        let s = if uses_presets(&s) {
            // A document serde reads but a TOML table cannot hold (an integer beyond i64)
            // is refused, as a scenario does, rather than losing its preset silently.
            let t = table.map_err(|e| {
                let m: Vec<&str> = e.message().lines().map(str::trim).collect();
                SweepError::invalid("", m.join("; "))
            })?;
            Self::with_presets(toml_to_json(t)?)?
        } else {
            s
        };
        s.validate()?;
        Ok(s)
    }

    /// Builds and validates a sweep from an already parsed TOML value (the Python binding's
    /// dicts arrive this way: TOML floats carry NaN and infinities to the validation, which
    /// reports them as out of range). Errors name the key path; there is no line.
    pub fn from_toml_value(value: toml::Value) -> Result<Self, SweepError> {
        check_grid_finite(&value)?;
        let s: Self = load::from_toml_value(value.clone(), "").map_err(SweepError::from)?;
        let s = if uses_presets(&s) {
            match value {
                toml::Value::Table(t) => Self::with_presets(toml_to_json(t)?)?,
                _ => s,
            }
        } else {
            s
        };
        s.validate()?;
        Ok(s)
    }

    /// Parses and validates a JSON sweep (same schema).
    pub fn from_json_str(text: &str) -> Result<Self, SweepError> {
        let s: Self = load::from_json_str(text).map_err(SweepError::from)?;
        let s = if uses_presets(&s) {
            let doc: Value =
                serde_json::from_str(text).map_err(|e| SweepError::invalid("", e.to_string()))?;
            Self::with_presets(doc)?
        } else {
            s
        };
        s.validate()?;
        Ok(s)
    }

    /// The sweep of document `doc` (JSON form) that names a preset or varies one: `[base]`
    /// as written is kept (`base_as_written`, unless the document carries it already, as a
    /// shipped sweep does), and `base` becomes the preset with those keys on top.
    fn with_presets(mut doc: Value) -> Result<Self, SweepError> {
        let written = match doc.get("base_as_written") {
            Some(w) if !w.is_null() => w.clone(),
            _ => doc
                .get("base")
                .cloned()
                .unwrap_or_else(|| Value::Object(Default::default())),
        };
        let preset = doc.get("preset").and_then(Value::as_str).map(String::from);
        if let Some(name) = &preset {
            let base = quadgait_scenario::preset::with_preset_json(name, written.clone())
                .map_err(|e| SweepError::invalid("preset", e.to_string()))?;
            doc["base"] = base;
        }
        doc["base_as_written"] = written;
        serde_path_to_error::deserialize(doc).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.inner().to_string();
            let message = match quadgait_scenario::error::plain_type_words(&inner) {
                Some(p) => format!("{path} {p}"),
                None => format!("{path}: {inner}"),
            };
            SweepError::invalid(&path, message)
        })
    }

    /// Reads a sweep file: JSON if it ends in `.json`, else TOML. Errors start with the file.
    pub fn from_path(path: &Path) -> Result<Self, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|source| SweepError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let parsed = match Format::of(path) {
            Format::Json => Self::from_json_str(&text),
            Format::Toml => Self::from_toml_str(&text),
        };
        parsed.map_err(|e| e.in_file(path))
    }

    /// The sweep as pretty JSON; [`Sweep::from_json_str`] reads it back equal.
    pub fn to_json_string(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }

    /// Checks the name, every experiment and every grid point's parameters.
    pub fn validate(&self) -> Result<(), SweepError> {
        quadgait_scenario::Scenario::new(
            &self.name,
            1.0,
            quadgait_scenario::SpeedProfile::Constant { value: 1.0 },
        )
        .validate()
        .map_err(|e| SweepError::invalid("name", e.to_string()))?;
        if self.transition_map.is_none() && self.cost_table.is_none() {
            return Err(SweepError::invalid(
                "",
                "a sweep needs [transition_map] or [cost_table] (or both)".to_string(),
            ));
        }
        if let Some(t) = &self.transition_map {
            t.validate()?;
        }
        finite_positive("friction_threshold", self.friction_threshold)?;
        for (key, values) in &self.grid {
            if values.is_empty() {
                return Err(SweepError::invalid(
                    &format!("grid.{key}"),
                    format!("grid.\"{key}\" must list at least one value"),
                ));
            }
        }
        let n = self.num_points();
        if n > MAX_POINTS {
            return Err(SweepError::invalid(
                "grid",
                format!("the grid has {n} points, more than {MAX_POINTS}"),
            ));
        }
        // Every point must build a valid model; the first bad one is reported.
        for p in self.points_iter() {
            let p = p?;
            if let Some(c) = &self.cost_table {
                c.validate(&p.params)?;
            }
        }
        Ok(())
    }

    /// Number of grid points (the product of the value counts; 1 for an empty grid).
    pub fn num_points(&self) -> usize {
        self.grid
            .values()
            .map(Vec::len)
            .fold(1usize, |a, n| a.saturating_mul(n))
    }

    /// Grid point `index` with its parameters; the error names the grid key and value when
    /// they make invalid parameters.
    pub fn point(&self, index: usize) -> Result<GridPoint, SweepError> {
        let n = self.num_points();
        if index >= n {
            return Err(SweepError::invalid(
                "grid",
                format!("grid point {index} does not exist (the grid has {n})"),
            ));
        }
        // Mixed radix, the last key varying fastest.
        let mut rest = index;
        let mut values = Vec::with_capacity(self.grid.len());
        for (key, vals) in self.grid.iter().rev() {
            values.push((key.clone(), vals[rest % vals.len()].clone()));
            rest /= vals.len();
        }
        values.reverse();
        let preset = values.iter().find(|(k, _)| k == PRESET_KEY);
        let mut tree = match preset {
            // The point's preset with the base's keys as written on top.
            Some((_, name)) => {
                let name = name.as_str().ok_or_else(|| {
                    SweepError::invalid(
                        "grid.preset",
                        format!("grid.preset must list preset names, got {name}"),
                    )
                })?;
                quadgait_scenario::preset::with_preset_json(name, self.base_as_written.clone())
                    .map_err(|e| SweepError::invalid("grid.preset", e.to_string()))?
            }
            None => serde_json::to_value(&self.base)
                .map_err(|e| SweepError::invalid("base", e.to_string()))?,
        };
        for (key, value) in values.iter().filter(|(k, _)| k != PRESET_KEY) {
            set_path(&mut tree, key, value.clone())?;
        }
        let shown = || {
            values
                .iter()
                .map(|(k, v)| format!("{k} = {v}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let params: Params = serde_path_to_error::deserialize(tree).map_err(|e| {
            SweepError::invalid(
                &format!("grid.{}", e.path()),
                format!(
                    "grid point {index} ({}): {}",
                    shown(),
                    quadgait_scenario::error::plain_type_words(&e.inner().to_string())
                        .map(|p| format!("{} {p}", e.path()))
                        .unwrap_or_else(|| e.inner().to_string())
                ),
            )
        })?;
        Model::new(params.clone()).map_err(|e| {
            // The field as a key path, element included (`body.hip_offset[2]`, `gaits[1].beta`).
            let field = e.path().to_string();
            let key = values
                .iter()
                .find(|(k, _)| *k == field || k == e.field)
                .map_or_else(|| format!("base.{field}"), |(k, _)| format!("grid.{k}"));
            SweepError::invalid(&key, format!("grid point {index} ({}): {e}", shown()))
        })?;
        Ok(GridPoint {
            index,
            values,
            params,
        })
    }

    fn points_iter(&self) -> impl Iterator<Item = Result<GridPoint, SweepError>> + '_ {
        (0..self.num_points()).map(move |i| self.point(i))
    }

    /// Every task of the sweep, in a fixed order: per point, the transition map first,
    /// then the cost table by gait, then by speed.
    pub fn tasks(&self) -> Vec<Task> {
        let mut out = Vec::new();
        for point in 0..self.num_points() {
            if self.transition_map.is_some() {
                out.push(Task::Transition { point });
            }
            if let Some(c) = &self.cost_table {
                for gait in self.cost_gaits(c) {
                    for speed in 0..c.speeds.len() {
                        out.push(Task::Cost { point, gait, speed });
                    }
                }
            }
        }
        out
    }

    /// Ladder indices of the cost table's gaits.
    pub fn cost_gaits(&self, c: &CostTable) -> Vec<usize> {
        match &c.gaits {
            Some(names) => names
                .iter()
                .filter_map(|n| self.base.gaits.index_of(n))
                .collect(),
            None => (0..self.base.gaits.len()).collect(),
        }
    }
}

/// Grid values are kept as JSON values, which cannot hold NaN or infinities (they would
/// turn into null): name them while the TOML still has them.
fn check_grid_finite(value: &toml::Value) -> Result<(), SweepError> {
    if let Some(grid) = value.get("grid").and_then(toml::Value::as_table) {
        for (key, vals) in grid {
            for (i, v) in vals.as_array().into_iter().flatten().enumerate() {
                if let Some(x) = v.as_float().filter(|x| !x.is_finite()) {
                    return Err(SweepError::invalid(
                        &format!("grid.{key}"),
                        format!("grid.\"{key}\"[{i}] must be finite, got {x}"),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Sets `tree[a][b]...` for the dotted `path` (`"switching.ratio"`); only keys that exist
/// in the schema can be set, so a typo is an error naming the key.
fn set_path(tree: &mut Value, path: &str, value: Value) -> Result<(), SweepError> {
    let mut node = tree;
    let parts: Vec<&str> = path.split('.').collect();
    for (i, part) in parts.iter().enumerate() {
        let key = format!("grid.{path}");
        let obj = node.as_object_mut().ok_or_else(|| {
            SweepError::invalid(
                &key,
                format!(
                    "grid key \"{path}\": {} is not a section",
                    parts[..i].join(".")
                ),
            )
        })?;
        // `name[k]` addresses element k of an array parameter (`body.hip_offset[2]`).
        let (name, index) = match part.strip_suffix(']').and_then(|p| p.split_once('[')) {
            Some((n, k)) => match k.parse::<usize>() {
                Ok(k) => (n, Some(k)),
                Err(_) => {
                    return Err(SweepError::invalid(
                        &key,
                        format!("grid key \"{path}\": `{part}` needs a whole-number index"),
                    ))
                }
            },
            None => (*part, None),
        };
        let Some(mut child) = obj.get_mut(name) else {
            return Err(SweepError::invalid(
                &key,
                format!("grid key \"{path}\" is not a parameter (unknown `{name}`)"),
            ));
        };
        if let Some(k) = index {
            let len = child.as_array().map_or(0, Vec::len);
            child = match child.as_array_mut().and_then(|a| a.get_mut(k)) {
                Some(c) => c,
                None => {
                    return Err(SweepError::invalid(
                        &key,
                        format!("grid key \"{path}\": `{name}` has no element {k} (it has {len})"),
                    ))
                }
            };
        }
        if i + 1 == parts.len() {
            if child.is_object() || child.is_array() {
                return Err(SweepError::invalid(
                    &key,
                    format!("grid key \"{path}\" names a section, not a value"),
                ));
            }
            *child = value;
            return Ok(());
        }
        node = child;
    }
    Err(SweepError::invalid("grid", "an empty grid key".to_string()))
}

fn finite_positive(key: &str, v: f64) -> Result<(), SweepError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(SweepError::invalid(
            key,
            format!("{key} must be finite and > 0, got {}", Shown(v)),
        ))
    }
}

fn finite_at_least(key: &str, v: f64, lo: f64) -> Result<(), SweepError> {
    if v.is_finite() && v >= lo {
        Ok(())
    } else {
        Err(SweepError::invalid(
            key,
            format!("{key} must be finite and >= {lo}, got {}", Shown(v)),
        ))
    }
}
