//! A scenario validated once into what a run needs: the parse-into-a-plan step between a
//! file and the run loop. Its fields are private, so a plan can only hold checked values.

use crate::error::ScenarioError;
use crate::load::Format;
use crate::scenario::{param_error, validate_name, with_toml_line, Scenario, MAX_STEPS};
use quadgait_core::{Data, Model, Shown};
use std::path::Path;

/// A validated run: the scenario, its [`Model`] and its initial state.
#[derive(Clone, Debug)]
pub struct Plan {
    scenario: Scenario,
    model: Model,
    initial: Data,
}

impl Plan {
    /// Validates `scenario` into a plan: every check a run needs, each once (the parameters
    /// once, in [`Model::new`]); the error names the key and the value.
    pub fn new(scenario: Scenario) -> Result<Self, ScenarioError> {
        let s = &scenario;
        validate_name(&s.name)?;
        if !s.duration.is_finite() {
            return Err(ScenarioError::invalid(
                "duration",
                format!(
                    "duration must be a finite time in s, got {}",
                    Shown(s.duration)
                ),
            ));
        }
        // Finite from here on.
        if s.duration <= 0.0 {
            return Err(ScenarioError::invalid(
                "duration",
                format!("duration must be > 0 s, got {}", Shown(s.duration)),
            ));
        }
        let model = Model::new(s.params()).map_err(param_error)?;
        let n = s.steps();
        if n == 0 {
            return Err(ScenarioError::invalid(
                "duration",
                format!(
                    "duration must be at least one step (dt = {} s), got {}",
                    Shown(s.dt),
                    Shown(s.duration)
                ),
            ));
        }
        if n > MAX_STEPS {
            return Err(ScenarioError::invalid(
                "duration",
                format!(
                    "duration / dt must be at most {MAX_STEPS} steps, got {n} (duration = {} s, dt = {} s)",
                    Shown(s.duration),
                    Shown(s.dt)
                ),
            ));
        }
        if let Some(name) = &s.initial.gait {
            if s.gaits.index_of(name).is_none() {
                let names: Vec<&str> = s.gaits.names().collect();
                return Err(ScenarioError::invalid(
                    "initial.gait",
                    format!(
                        "initial.gait must name a gait of the ladder ({}), got \"{name}\"",
                        names.join(", ")
                    ),
                ));
            }
        }
        if let Some(v) = s.initial.speed {
            if !(0.0..=quadgait_core::MAX_SPEED).contains(&v) {
                return Err(ScenarioError::invalid(
                    "initial.speed",
                    format!(
                        "initial.speed must be in [0, {}] m/s, got {}",
                        quadgait_core::MAX_SPEED,
                        Shown(v)
                    ),
                ));
            }
        }
        s.speed
            .validate()
            .map_err(|e| ScenarioError::invalid(e.key.clone(), e.to_string()))?;
        let every = s.output.every;
        if every == 0 {
            return Err(ScenarioError::invalid(
                "output.every",
                "output.every must be >= 1 step, got 0",
            ));
        }
        // The core's own checks of the initial state (the core names its own fields:
        // `gait`, `speed`; in the file they sit under `initial`).
        let initial = Data::new(&model, s.initial_gait(), s.initial_speed()).map_err(|e| {
            ScenarioError::invalid(format!("initial.{}", e.path()), format!("initial.{e}"))
        })?;
        Ok(Self {
            scenario,
            model,
            initial,
        })
    }

    /// Parses and validates a TOML scenario. Errors name the key path and the line.
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        Self::new(Scenario::parse_toml(text)?).map_err(|e| with_toml_line(e, text))
    }

    /// Parses and validates a JSON scenario (same schema as TOML).
    pub fn from_json_str(text: &str) -> Result<Self, ScenarioError> {
        Self::new(Scenario::parse_json(text)?)
    }

    /// Reads, parses and validates a scenario file: JSON if its name ends in `.json`, else
    /// TOML. Errors start with the file name.
    pub fn from_path(path: &Path) -> Result<Self, ScenarioError> {
        Self::from_path_with_preset(path, None)
    }

    /// [`Plan::from_path`] with animal preset `preset` under a file that names none (the
    /// file's own keys on top of it); a file whose `preset` names another one is an error
    /// about that key, at its line.
    pub fn from_path_with_preset(path: &Path, preset: Option<&str>) -> Result<Self, ScenarioError> {
        let (s, text, format) = Scenario::parse_path_with(path, preset)?;
        let plan = match format {
            Format::Json => Self::new(s),
            Format::Toml => Self::new(s).map_err(|e| with_toml_line(e, &text)),
        };
        plan.map_err(|e| e.in_file(path))
    }

    /// The scenario as read.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The validated model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The state the run starts from.
    pub fn initial_state(&self) -> &Data {
        &self.initial
    }

    /// Steps the run takes, `round(duration / dt)`.
    pub fn steps(&self) -> u64 {
        self.scenario.steps()
    }

    /// The scenario, giving up the rest.
    pub fn into_scenario(self) -> Scenario {
        self.scenario
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plan_holds_the_checked_model_and_start_and_errors_keep_their_line() {
        let text = "name = \"p\"\nduration = 1.5\n[initial]\ngait = \"trot\"\nspeed = 2.5\n[speed]\nprofile = \"constant\"\nvalue = 3.0\n";
        let plan = Plan::from_toml_str(text).unwrap();
        assert_eq!(plan.model().params(), &plan.scenario().params());
        let start = Data::new(plan.model(), 1, 2.5).unwrap();
        assert_eq!(plan.initial_state(), &start);
        assert_eq!(plan.steps(), 1500);
        let a = crate::run_plan(&plan).unwrap();
        let b = crate::run(plan.scenario()).unwrap();
        assert_eq!(a.trace, b.trace);
        assert_eq!(a.summary, b.summary);

        // A bad value is reported at its line, under the file's key.
        let bad = text.replace("speed = 2.5", "speed = -1.0");
        let e = Plan::from_toml_str(&bad).unwrap_err();
        assert_eq!(e.key(), Some("initial.speed"));
        assert!(e.to_string().starts_with("line 5"), "{e}");
        // The core's own names get the file's prefix.
        let mut s = plan.scenario().clone();
        s.gaits = quadgait_core::GaitLadder::from_gaits(&s.gaits.gaits()[1..]).unwrap();
        s.initial.gait = None;
        s.initial.speed = Some(f64::INFINITY);
        let e = Plan::new(s).unwrap_err();
        assert_eq!(e.key(), Some("initial.speed"), "{e}");
    }
}
