//! The scenario schema, its parsers (TOML, JSON) and its validation.

use crate::error::ScenarioError;
use crate::load::{self, Format};
use crate::plan::Plan;
use crate::profile::{Ramp, SpeedProfile};
use quadgait_core::{Body, Control, Cpg, Energy, GaitLadder, ParamError, Params, Switching};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Most simulation steps one scenario may take (1e9: about 11 days of model time at 1 ms).
pub const MAX_STEPS: u64 = 1_000_000_000;

/// Most trace rows a run keeps in memory ([`crate::run_plan`]; each row holds 73 numbers,
/// 528 bytes). A run streamed to disk ([`crate::run_to_folder`], `quadgait run`) has no
/// row limit.
pub const MAX_TRACE_ROWS: u64 = 1_000_000;

/// Longest scenario name, in bytes.
pub const MAX_NAME: usize = 100;

/// The starting state of a run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Initial {
    /// Name of the starting gait on the ladder (`gaits`). Default: the ladder's first
    /// (slowest) gait, `walk` with the default ladder.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gait: Option<String>,
    /// Starting forward speed, m/s (the trunk starts moving at it, in the steady gait).
    /// Default: the speed profile's command at t = 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed: Option<f64>,
}

/// What a run records and which files [`crate::RunOutput::write_to`] writes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Output {
    /// A trace row is recorded after every `every`-th step (and after the last step).
    /// At least 1. Default 10 (every 10 ms at dt = 1 ms).
    pub every: u64,
    /// Write `trace.csv`. Default true.
    pub trace: bool,
    /// Write `events.csv`. Default true.
    pub events: bool,
    /// Write `summary.json`. Default true.
    pub summary: bool,
    /// Write `scenario.toml`, the scenario itself, so the folder alone repeats the run.
    /// Default true.
    pub scenario: bool,
}

impl Default for Output {
    fn default() -> Self {
        Self {
            every: 10,
            trace: true,
            events: true,
            summary: true,
            scenario: true,
        }
    }
}

fn default_dt() -> f64 {
    Params::default().dt
}

/// One scenario: the model's parameters (sections of [`quadgait_core::Params`], each on
/// top of its defaults), the initial state, the speed command, and what to record.
///
/// Deserialized from TOML (or JSON, same schema) with unknown keys rejected:
///
/// ```toml
/// name = "walk-to-trot"   # also the output folder's name: letters, digits, - _ .
/// duration = 8.0          # s of model time
/// dt = 0.001              # s, the fixed step (default 0.001)
///
/// [body]                  # any key of quadgait_core::Body, e.g. mass = 500.0
/// [control]               # quadgait_core::Control
/// [cpg]                   # quadgait_core::Cpg
/// [energy]                # quadgait_core::Energy
/// [switching]             # quadgait_core::Switching
/// # [[gaits]]             # optional ladder, slowest first: name = "walk", beta = 0.75
///
/// [initial]
/// gait = "walk"           # default: the ladder's first gait
/// speed = 1.0             # m/s; default: the speed command at t = 0
///
/// [speed]                 # see crate::profile for the four kinds
/// profile = "steps"
/// initial = 1.0
/// steps = [{ time = 2.0, speed = 3.0 }]
///
/// [output]
/// every = 10              # trace row every N steps
/// trace = true            # which files to write
/// events = true
/// summary = true
/// scenario = true
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name, also the output folder's: 1 to 100 characters among letters, digits, `-`, `_`
    /// and `.`, not starting with `.`.
    pub name: String,
    /// Animal preset the parameters start from (`presets/NAME.toml`: horse, pony, dog,
    /// chipmunk; docs/MODEL.md section 10): the file's own parameter keys go on top of it,
    /// section by section. Absent: the defaults (the horse). Once read, every parameter
    /// field holds the resolved value, so a written scenario shows the values used, with
    /// the preset kept as provenance (reading it back gives the same values).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// Simulated time, s (finite, > 0). The run takes `round(duration / dt)` steps.
    pub duration: f64,
    /// Fixed time step, s. Default 0.001.
    #[serde(default = "default_dt")]
    pub dt: f64,
    /// Trunk and legs (defaults: docs/MODEL.md section 10).
    #[serde(default)]
    pub body: Body,
    /// Trunk controller.
    #[serde(default)]
    pub control: Control,
    /// Oscillators and swing legs.
    #[serde(default)]
    pub cpg: Cpg,
    /// Energy model.
    #[serde(default)]
    pub energy: Energy,
    /// Switching rule.
    #[serde(default)]
    pub switching: Switching,
    /// The gait ladder, slowest first (TOML `[[gaits]]` tables with `name` and `beta`).
    /// Default walk 0.75, trot 0.5, gallop 0.25.
    #[serde(default)]
    pub gaits: GaitLadder,
    /// Starting gait and speed.
    #[serde(default)]
    pub initial: Initial,
    /// Forward speed command, m/s over time.
    pub speed: SpeedProfile,
    /// Sampling and files.
    #[serde(default)]
    pub output: Output,
}

impl Scenario {
    /// A scenario with every parameter at its default.
    pub fn new(name: &str, duration: f64, speed: SpeedProfile) -> Self {
        let p = Params::default();
        Self {
            name: name.to_string(),
            preset: None,
            duration,
            dt: p.dt,
            body: p.body,
            control: p.control,
            cpg: p.cpg,
            energy: p.energy,
            switching: p.switching,
            gaits: p.gaits,
            initial: Initial::default(),
            speed,
            output: Output::default(),
        }
    }

    /// The embedded default: the default body, 2 s of walking at 0.5 m/s, a 30 s ramp to
    /// 12 m/s, 6 s there, a 30 s ramp back to 0.5 m/s and 6 s more (74 s in all). The ramps
    /// (0.38 m/s^2) are slow against the speed loop's time constant m / B_X = 1 s, so the
    /// measured speed trails the command by about 0.4 m/s and the four switches
    /// (walk -> trot -> gallop -> trot -> walk) happen at the speeds docs/MODEL.md section 8
    /// predicts.
    pub fn default_ramp() -> Self {
        let mut s = Self::new(
            "default-ramp",
            74.0,
            SpeedProfile::Ramps {
                initial: 0.5,
                ramps: vec![
                    Ramp {
                        start: 2.0,
                        end: 32.0,
                        speed: 12.0,
                    },
                    Ramp {
                        start: 38.0,
                        end: 68.0,
                        speed: 0.5,
                    },
                ],
            },
        );
        s.initial.gait = Some("walk".into());
        s
    }

    /// Parses and validates a TOML scenario. Errors name the key path and the line.
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        Plan::from_toml_str(text).map(Plan::into_scenario)
    }

    /// A scenario with every parameter of animal preset `name` (see [`crate::preset`]).
    pub fn with_preset(
        name: &str,
        duration: f64,
        speed: SpeedProfile,
        preset: &str,
    ) -> Result<Self, ScenarioError> {
        let p = crate::preset::preset_params(preset)?;
        let mut s = Self::new(name, duration, speed);
        s.preset = Some(preset.to_string());
        s.set_params(p);
        Ok(s)
    }

    /// The default ramp ([`Scenario::default_ramp`]) for animal preset `preset`, named
    /// `default-ramp-PRESET`: its speeds (0.5 and 12 m/s for the horse) scaled by
    /// [`crate::preset::speed_scale`], `sqrt(Y_d / 1.2 m)`, so that it spans the same
    /// Froude numbers and so the same gaits; its times unchanged.
    pub fn default_ramp_preset(preset: &str) -> Result<Self, ScenarioError> {
        let mut s = Self::default_ramp();
        let p = crate::preset::preset_params(preset)?;
        let k = crate::preset::speed_scale(&p);
        s.name = format!("default-ramp-{preset}");
        s.preset = Some(preset.to_string());
        s.set_params(p);
        if let SpeedProfile::Ramps { initial, ramps } = &mut s.speed {
            *initial *= k;
            for r in ramps {
                r.speed *= k;
            }
        }
        Ok(s)
    }

    /// Sets every parameter section (and `dt`) from `p`.
    pub fn set_params(&mut self, p: Params) {
        self.dt = p.dt;
        self.body = p.body;
        self.control = p.control;
        self.cpg = p.cpg;
        self.energy = p.energy;
        self.switching = p.switching;
        self.gaits = p.gaits;
    }

    /// Parses a TOML scenario without validating its values. The text is deserialized
    /// once as written (so a wrong type is reported at its line); with a `preset`, its
    /// keys are then merged onto the preset's and deserialized again.
    pub(crate) fn parse_toml(text: &str) -> Result<Self, ScenarioError> {
        Self::parse_toml_with(text, None)
    }

    /// [`Scenario::parse_toml`], with `preset` (when given) as the preset of a file that
    /// names none; a file that names another one is an error about its `preset` key.
    pub(crate) fn parse_toml_with(text: &str, preset: Option<&str>) -> Result<Self, ScenarioError> {
        let mut s: Self = load::from_toml_str(text).map_err(ScenarioError::Syntax)?;
        let Some(name) = resolve_preset(&mut s, preset).map_err(|e| with_toml_line(e, text))?
        else {
            return Ok(s);
        };
        let mut table: toml::Table = toml::from_str(text)
            .map_err(|e| ScenarioError::invalid("", crate::error::one_line(e.message())))?;
        table.insert("preset".into(), toml::Value::String(name.clone()));
        let merged =
            crate::preset::with_preset(&name, table).map_err(|e| with_toml_line(e, text))?;
        load::from_toml_value(toml::Value::Table(merged), "").map_err(ScenarioError::Syntax)
    }

    /// A scenario from a parsed TOML value (the Python package's dicts), a `preset`
    /// resolved as in a file; not validated. Errors name the key path, without a line.
    pub fn from_toml_value(value: toml::Value) -> Result<Self, ScenarioError> {
        let s: Self = load::from_toml_value(value.clone(), "").map_err(ScenarioError::Syntax)?;
        let (Some(name), toml::Value::Table(table)) = (s.preset.clone(), value) else {
            return Ok(s);
        };
        let merged = crate::preset::with_preset(&name, table)?;
        load::from_toml_value(toml::Value::Table(merged), "").map_err(ScenarioError::Syntax)
    }

    /// Parses and validates a JSON scenario (same schema as TOML).
    pub fn from_json_str(text: &str) -> Result<Self, ScenarioError> {
        Plan::from_json_str(text).map(Plan::into_scenario)
    }

    /// Parses a JSON scenario without validating its values.
    pub(crate) fn parse_json(text: &str) -> Result<Self, ScenarioError> {
        Self::parse_json_with(text, None)
    }

    /// [`Scenario::parse_json`] with a preset for a file that names none (see
    /// [`Scenario::parse_toml_with`]).
    pub(crate) fn parse_json_with(text: &str, preset: Option<&str>) -> Result<Self, ScenarioError> {
        let mut s: Self = load::from_json_str(text).map_err(ScenarioError::Syntax)?;
        let Some(name) = resolve_preset(&mut s, preset)? else {
            return Ok(s);
        };
        let mut value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| ScenarioError::invalid("", e.to_string()))?;
        if let Some(o) = value.as_object_mut() {
            o.insert("preset".into(), serde_json::Value::String(name.clone()));
        }
        let merged = crate::preset::with_preset_json(&name, value)?;
        serde_path_to_error::deserialize(merged).map_err(|e| {
            let inner = e.inner().to_string();
            let plain = crate::error::plain_type_words(&inner);
            ScenarioError::Syntax(crate::error::Located {
                file: None,
                line: None,
                column: None,
                key: load::KeyPath::of(e.path()),
                message: match &plain {
                    Some(p) => format!("{} {p}", e.path()),
                    None => format!("{}: {inner}", e.path()),
                },
                wrong_type: plain.is_some(),
            })
        })
    }

    /// Reads, parses and validates a scenario file: JSON if its name ends in `.json`, else
    /// TOML. Errors start with the file name.
    pub fn from_path(path: &Path) -> Result<Self, ScenarioError> {
        Plan::from_path(path).map(Plan::into_scenario)
    }

    /// Reads and parses a scenario file without validating its values, with `preset` (when
    /// given) as the preset of a file that names none.
    pub(crate) fn parse_path_with(
        path: &Path,
        preset: Option<&str>,
    ) -> Result<(Self, String, Format), ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let format = Format::of(path);
        let s = match format {
            Format::Toml => Self::parse_toml_with(&text, preset).map_err(|e| json_hint(e, &text)),
            Format::Json => Self::parse_json_with(&text, preset),
        }
        .map_err(|e| e.in_file(path))?;
        Ok((s, text, format))
    }

    /// The scenario as TOML; [`Scenario::from_toml_str`] reads it back to an equal value
    /// (floats are written in their shortest exact form).
    pub fn to_toml_string(&self) -> String {
        match toml::to_string(self) {
            Ok(s) => s,
            // Every field is a number, string, bool, array or table: serializing cannot
            // fail. Should it ever, the message ends up in the file, not silently nowhere.
            Err(e) => format!("# quadgait: this scenario could not be written as TOML: {e}\n"),
        }
    }

    /// The scenario as pretty JSON (same schema).
    pub fn to_json_string(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }

    /// The full parameter set of the run: the file's sections on top of the defaults.
    pub fn params(&self) -> Params {
        Params {
            dt: self.dt,
            body: self.body,
            control: self.control,
            cpg: self.cpg,
            energy: self.energy,
            switching: self.switching,
            gaits: self.gaits.clone(),
        }
    }

    /// Number of steps the run takes: `round(duration / dt)`.
    pub fn steps(&self) -> u64 {
        let n = (self.duration / self.dt).round();
        if n.is_finite() && n >= 0.0 {
            n as u64
        } else {
            0
        }
    }

    /// Ladder index of the initial gait (0 when unset). Valid after [`Scenario::validate`].
    pub fn initial_gait(&self) -> usize {
        match &self.initial.gait {
            Some(name) => self.gaits.index_of(name).unwrap_or(0),
            None => 0,
        }
    }

    /// Initial forward speed, m/s: `initial.speed`, else the command at t = 0.
    pub fn initial_speed(&self) -> f64 {
        self.initial.speed.unwrap_or_else(|| self.speed.at(0.0))
    }

    /// Checks everything a run needs; the error names the key and the value. A run builds
    /// its [`Plan`] instead, which checks the same once and keeps the result.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        Plan::new(self.clone()).map(|_| ())
    }
}

/// The preset a scenario starts from: its own `preset` key, else `asked`; the two must
/// agree when both are given. Sets `s.preset` to it.
fn resolve_preset(s: &mut Scenario, asked: Option<&str>) -> Result<Option<String>, ScenarioError> {
    match (s.preset.as_deref(), asked) {
        (Some(own), Some(a)) if own != a => Err(ScenarioError::invalid(
            "preset",
            format!(
                "the scenario's preset \"{}\" differs from the preset asked for, \"{}\" (remove one)",
                own.escape_default(),
                a.escape_default()
            ),
        )),
        (None, Some(a)) => {
            s.preset = Some(a.to_string());
            Ok(s.preset.clone())
        }
        _ => Ok(s.preset.clone()),
    }
}

pub(crate) fn validate_name(name: &str) -> Result<(), ScenarioError> {
    let ok_char = |c: char| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.');
    let problem = if name.is_empty() {
        Some("must not be empty")
    } else if name.len() > MAX_NAME {
        Some("must be at most 100 characters")
    } else if name.starts_with('.') {
        Some("must not start with `.`")
    } else if !name.chars().all(ok_char) {
        Some("may hold only letters, digits, `-`, `_` and `.` (it names the output folder)")
    } else {
        None
    };
    match problem {
        Some(p) => Err(ScenarioError::invalid(
            "name",
            format!("name {p}, got \"{}\"", name.escape_default()),
        )),
        None => Ok(()),
    }
}

/// A core parameter error, whose field names are the scenario file's keys already
/// (`body.mass`, `gaits[1].beta`, `initial.speed`).
pub(crate) fn param_error(e: ParamError) -> ScenarioError {
    ScenarioError::invalid(e.path().to_string(), e.to_string())
}

/// Adds the line of the offending key to a validation error, looking the key path up in
/// the parsed document (the nearest enclosing key that is present, when the value itself
/// is a default).
pub(crate) fn with_toml_line(mut e: ScenarioError, text: &str) -> ScenarioError {
    if let ScenarioError::Invalid(loc) = &mut e {
        if let Some((l, c)) = loc.key.locate_in_toml(text) {
            loc.line = Some(l);
            loc.column = Some(c);
        }
    }
    e
}

/// A TOML syntax error on text that starts like JSON gets a hint: the format is chosen by
/// the file's extension.
pub(crate) fn json_hint(e: ScenarioError, text: &str) -> ScenarioError {
    match e {
        ScenarioError::Syntax(mut l) if text.trim_start().starts_with('{') => {
            l.message
                .push_str(" (the file looks like JSON: name it .json to read it as JSON)");
            ScenarioError::Syntax(l)
        }
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::SpeedPoint;

    const HEAD: &str =
        "name = \"t\"\nduration = 1.0\n[speed]\nprofile = \"constant\"\nvalue = 1.0\n";

    fn err(text: &str) -> ScenarioError {
        match Scenario::from_toml_str(text) {
            Ok(s) => panic!("accepted: {s:?}"),
            Err(e) => e,
        }
    }

    fn every_kind() -> Vec<SpeedProfile> {
        vec![
            SpeedProfile::Constant { value: 1.25 },
            SpeedProfile::Steps {
                initial: 1.0,
                steps: vec![SpeedPoint {
                    time: 2.0,
                    speed: 3.0,
                }],
            },
            Scenario::default_ramp().speed,
            SpeedProfile::Points {
                points: vec![
                    SpeedPoint {
                        time: 0.0,
                        speed: 0.1,
                    },
                    SpeedPoint {
                        time: 1.0 / 3.0,
                        speed: std::f64::consts::PI,
                    },
                ],
            },
        ]
    }

    #[test]
    fn limits_are_inclusive_and_one_past_them_is_refused() {
        let base = || Scenario::new("t", 1.0, SpeedProfile::Constant { value: 1.0 });
        // Names of at most MAX_NAME characters.
        let mut s = base();
        s.name = "n".repeat(MAX_NAME);
        assert!(s.validate().is_ok());
        s.name.push('n');
        assert_eq!(s.validate().unwrap_err().key(), Some("name"));
        // At most MAX_STEPS steps: dt = 1 us for 1000 s is exactly 1e9.
        let mut s = base();
        s.dt = 1e-6;
        s.output.every = MAX_STEPS.div_ceil(MAX_TRACE_ROWS - 1);
        s.duration = 1000.0;
        assert_eq!(s.steps(), MAX_STEPS);
        assert!(s.validate().is_ok(), "{:?}", s.validate());
        s.duration = 1000.000001;
        assert_eq!(s.validate().unwrap_err().key(), Some("duration"));
        // No row cap in validation (a run streamed to disk has none); a trace kept in
        // memory holds at most MAX_TRACE_ROWS rows, n / every + 1 of them: 1 000 000 steps
        // every step make one too many, refused before a step with an `every` that fits.
        let mut s = base();
        s.duration = 1000.0;
        s.output.every = 1;
        assert!(s.validate().is_ok());
        let plan = Plan::new(s.clone()).unwrap();
        let e = crate::run_plan(&plan).unwrap_err();
        assert_eq!(e.key(), Some("output.every"));
        assert!(e.to_string().contains("at least 2"), "{e}");
        // Without a trace nothing limits the run.
        s.output.trace = false;
        let out = crate::run_plan(&Plan::new(s).unwrap()).unwrap();
        assert_eq!((out.summary.run.steps, out.trace.len()), (1_000_000, 0));
    }

    #[test]
    fn initial_speed_and_steps_of_an_unchecked_scenario() {
        let mut s = Scenario::new("t", 1.0, SpeedProfile::Constant { value: 2.5 });
        assert_eq!(s.initial_speed(), 2.5, "the command at t = 0");
        s.initial.speed = Some(0.5);
        assert_eq!(s.initial_speed(), 0.5);
        s.initial.speed = Some(-1.0);
        assert_eq!(s.validate().unwrap_err().key(), Some("initial.speed"));
        s.initial.speed = Some(f64::NAN);
        assert_eq!(s.validate().unwrap_err().key(), Some("initial.speed"));
        // steps() never overflows, whatever the duration.
        for d in [f64::INFINITY, f64::NAN, -1.0] {
            s.duration = d;
            assert_eq!(s.steps(), 0, "duration {d}");
        }
    }

    #[test]
    fn toml_and_json_round_trip_bit_for_bit() {
        for speed in every_kind() {
            let mut s = Scenario::default_ramp();
            s.speed = speed;
            // Values with long binary expansions must survive the text form exactly.
            s.body.mass = 0.1 + 0.2;
            s.control.pitch = std::f64::consts::FRAC_PI_2 * (1.0 - 1e-13);
            s.initial.speed = Some(1.0 / 7.0);
            s.output.every = 7;
            s.output.events = false;
            s.gaits = GaitLadder::from_gaits(&[
                quadgait_core::Gait::new("slow", 0.7),
                quadgait_core::Gait::new("fast", 0.5),
            ])
            .unwrap();
            s.cpg.beta0 = 0.55;
            s.initial.gait = Some("fast".into());
            let back = Scenario::from_toml_str(&s.to_toml_string()).unwrap();
            assert_eq!(back, s);
            assert_eq!(back.body.mass.to_bits(), s.body.mass.to_bits());
            let back = Scenario::from_json_str(&s.to_json_string()).unwrap();
            assert_eq!(back, s);
        }
    }

    #[test]
    fn missing_sections_take_the_core_defaults() {
        let s = Scenario::from_toml_str(HEAD).unwrap();
        assert_eq!(s.params(), Params::default());
        assert_eq!(s.output, Output::default());
        assert_eq!(s.initial_gait(), 0);
        assert_eq!(s.initial_speed(), 1.0);
        assert_eq!(s.steps(), 1000);
    }

    #[test]
    fn overrides_land_in_the_core_params() {
        let s = Scenario::from_toml_str(&format!(
            "{HEAD}[body]\nmass = 420\n[switching]\nspeed_source = \"commanded\"\n[[gaits]]\nname = \"amble\"\nbeta = 0.6\n"
        ))
        .unwrap();
        let p = s.params();
        assert_eq!(p.body.mass, 420.0);
        assert_eq!(p.body.inertia, Body::default().inertia);
        assert_eq!(
            p.switching.speed_source,
            quadgait_core::SpeedSource::Commanded
        );
        assert_eq!(p.gaits.len(), 1);
        assert_eq!(p.gaits.gaits()[0].name.as_str(), "amble");
    }

    #[test]
    fn errors_name_the_key_the_value_and_the_line() {
        let e = err(&format!("{HEAD}[body]\nmass = -3\n"));
        assert_eq!(e.key(), Some("body.mass"));
        assert_eq!(e.line(), Some(7));
        assert_eq!(
            e.to_string(),
            "line 7, column 8: body.mass must be > 0, got -3"
        );

        let e = err(&format!("{HEAD}[body]\nmas = 3\n"));
        assert_eq!(e.key(), Some("body.mas"));
        assert_eq!(e.line(), Some(7));
        assert!(e.to_string().contains("unknown field `mas`"), "{e}");

        let e = err(&format!("{HEAD}[body]\nmass = \"heavy\"\n"));
        assert_eq!(e.key(), Some("body.mass"));
        assert!(e.to_string().contains("\"heavy\""), "{e}");

        let e = err(&format!(
            "{HEAD}[[gaits]]\nname = \"walk\"\nbeta = 0.75\n[[gaits]]\nname = \"trot\"\nbeta = 1.2\n"
        ));
        assert_eq!(e.key(), Some("gaits[1].beta"));
        assert_eq!(e.line(), Some(11));
        assert!(e.to_string().ends_with("got 1.2"), "{e}");

        let e = err(&format!("{HEAD}[switching]\nratio = 1.1\n"));
        assert_eq!(e.key(), Some("switching.ratio"));
        assert!(e.to_string().contains("got 1.1"), "{e}");

        let e = err(&format!(
            "{HEAD}[body]\nhip_offset = [0.6, 0.6, -0.6, 0.0]\n"
        ));
        assert_eq!(e.key(), Some("body.hip_offset[3]"));
        assert_eq!(e.line(), Some(7));

        let e = err("name = \"t\"\nduration = nan\n[speed]\nprofile = \"constant\"\nvalue = 1.0\n");
        assert_eq!(e.key(), Some("duration"));
        assert_eq!(e.line(), Some(2));
        assert!(e.to_string().contains("NaN"), "{e}");

        let e = err(
            "name = \"t\"\nduration = 1.0\ndt = 0\n[speed]\nprofile = \"constant\"\nvalue = 1.0\n",
        );
        assert_eq!(e.key(), Some("dt"));
        assert!(e.to_string().ends_with("dt must be > 0, got 0"), "{e}");

        let e = err("name = \"t\"\nduration = 1.0\n[speed]\nprofile = \"points\"\npoints = []\n");
        assert_eq!(e.key(), Some("speed.points"));

        let e = err("name = \"t\"\nduration = 1.0\n[speed]\nprofile = \"steps\"\ninitial = 1\nsteps = [{ time = 2, speed = 1 }, { time = 1, speed = 2 }]\n");
        assert_eq!(e.key(), Some("speed.steps[1].time"));
        assert_eq!(e.line(), Some(6));

        let e = err("name = \"t\"\nduration = 1.0\n[speed]\nprofile = \"steps\"\nvalue = 1\n");
        assert!(e.to_string().contains("`value` is not used"), "{e}");

        let e = err(&format!("{HEAD}[initial]\ngait = \"canter\"\n"));
        assert_eq!(e.key(), Some("initial.gait"));
        assert!(e.to_string().contains("canter"), "{e}");

        let e = err(&format!("{HEAD}[initial]\nspeed = -1\n"));
        assert_eq!(e.key(), Some("initial.speed"));

        let e = err(&format!("{HEAD}[output]\nevery = 0\n"));
        assert_eq!(e.key(), Some("output.every"));

        let e =
            err("name = \"a/b\"\nduration = 1.0\n[speed]\nprofile = \"constant\"\nvalue = 1.0\n");
        assert_eq!(e.key(), Some("name"));

        let e = err("name = \"t\"\nduration = 1.0\n");
        assert!(e.to_string().contains("missing field `speed`"), "{e}");

        let e = err("this is not toml");
        assert!(matches!(e, ScenarioError::Syntax(_)));
        assert_eq!(e.line(), Some(1));

        // Every message is one line.
        for text in ["[speed\n", "x = [1,\n2,\n", "name = 1\n"] {
            let msg = err(text).to_string();
            assert!(!msg.contains('\n'), "{msg:?}");
        }
    }

    #[test]
    fn json_errors_name_the_key_and_line() {
        let e = Scenario::from_json_str(
            "{\n\"name\": \"t\",\n\"duration\": 1,\n\"body\": {\"mass\": \"x\"}\n}",
        )
        .unwrap_err();
        assert_eq!(e.key(), Some("body.mass"));
        assert_eq!(e.line(), Some(4));
        // The bad value `"x"` ends at column 20 of line 4.
        assert_eq!(
            e.to_string(),
            "line 4, column 20: body.mass must be a number, got the string \"x\""
        );
        // An empty text ends before its first column: line 1, no column.
        let empty = Scenario::from_json_str("").unwrap_err().in_file("f.json");
        assert_eq!(empty.to_string(), "f.json:1: EOF while parsing a value");

        let e = Scenario::from_json_str(
            "{\"name\": \"t\", \"duration\": 1, \"speed\": {\"profile\": \"constant\", \"value\": 1}, \"body\": {\"mass\": -3}}",
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "body.mass must be > 0, got -3");
    }

    #[test]
    fn file_errors_start_with_the_file() {
        let e = Scenario::from_path(Path::new("/nonexistent/dir/x.toml")).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("cannot read /nonexistent/dir/x.toml: "),
            "{e}"
        );
        let e = err(&format!("{HEAD}[body]\nmass = -3\n")).in_file("a.toml");
        assert_eq!(e.to_string(), "a.toml:7:8: body.mass must be > 0, got -3");
    }

    #[test]
    fn a_trace_too_long_for_memory_is_refused_with_a_fix_and_streams_to_disk() {
        let text = "name = \"t\"\nduration = 2000.0\n[output]\nevery = 1\n[speed]\nprofile = \"constant\"\nvalue = 1.0\n";
        // A valid scenario: `quadgait run` streams it (crate::stream) ...
        let plan = Plan::from_toml_str(text).unwrap();
        // ... but a trace of 2 000 001 rows is not kept in memory.
        let e = crate::run_plan(&plan).unwrap_err();
        assert_eq!(e.key(), Some("output.every"));
        assert!(
            e.to_string().contains("raise output.every to at least 3"),
            "{e}"
        );
    }
}
