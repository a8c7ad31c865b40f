//! The paper's experiments (Ito, Yuasa & Ito 1996, Figs. 9-13): the scenario files of the
//! repository's `scenarios/` folder (a link to this crate's own `scenarios/`, so that the
//! crate packages whole), embedded at build time, with the figure each belongs to. The files are the one definition of these runs (gait, speed command, duration);
//! the figures crate and the Python package read them from here.

use crate::error::ScenarioError;
use crate::scenario::Scenario;

/// One experiment of the paper: a scenario file of `scenarios/` and the figure it shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PaperExperiment {
    /// The scenario's `name`, also its file name: `scenarios/NAME.toml`.
    pub name: &'static str,
    /// The paper's figure: 9 for the steady runs, 10 to 13 for the speed steps.
    pub figure: u32,
    /// The gait the switching rule should switch to, once; `None` for a steady run, which
    /// should not switch.
    pub switches_to: Option<&'static str>,
    /// The scenario file's text.
    pub toml: &'static str,
}

impl PaperExperiment {
    /// The file's path in the repository, for example `scenarios/walk-to-trot.toml`.
    pub fn file(&self) -> String {
        format!("scenarios/{}.toml", self.name)
    }

    /// The parsed and validated scenario; an error names the file.
    pub fn scenario(&self) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml_str(self.toml).map_err(|e| e.in_file(self.file()))
    }
}

/// `PaperExperiment` of `scenarios/$name.toml`, so that the name and the file cannot differ.
macro_rules! experiment {
    ($name:literal, $figure:literal, $switches_to:expr) => {
        PaperExperiment {
            name: $name,
            figure: $figure,
            switches_to: $switches_to,
            toml: include_str!(concat!("../scenarios/", $name, ".toml")),
        }
    };
}

/// The paper's experiments in figure order: the steady walk, trot and gallop of Fig. 9,
/// then the speed steps of Figs. 10 to 13 (walk to trot, trot to gallop, gallop to trot,
/// trot to walk).
pub const PAPER_EXPERIMENTS: [PaperExperiment; 7] = [
    experiment!("steady-walk", 9, None),
    experiment!("steady-trot", 9, None),
    experiment!("steady-gallop", 9, None),
    experiment!("walk-to-trot", 10, Some("trot")),
    experiment!("trot-to-gallop", 11, Some("gallop")),
    experiment!("gallop-to-trot", 12, Some("trot")),
    experiment!("trot-to-walk", 13, Some("walk")),
];

/// The names of the scenarios shipped in `scenarios/`: the default ramp, then the paper's
/// experiments in figure order. Every front end can name them instead of a path
/// (`quadgait run walk-to-trot`, `qg.run_scenario("walk-to-trot")`).
pub fn shipped_names() -> Vec<&'static str> {
    core::iter::once(DEFAULT_RAMP)
        .chain(PAPER_EXPERIMENTS.iter().map(|e| e.name))
        .collect()
}

/// Name of the default ramp ([`Scenario::default_ramp`], `scenarios/default-ramp.toml`).
pub const DEFAULT_RAMP: &str = "default-ramp";

/// The shipped scenario called `name` ([`shipped_names`]), validated; `None` if there is
/// none of that name.
pub fn shipped(name: &str) -> Option<Result<Scenario, ScenarioError>> {
    if name == DEFAULT_RAMP {
        return Some(Ok(Scenario::default_ramp()));
    }
    PAPER_EXPERIMENTS
        .iter()
        .find(|e| e.name == name)
        .map(PaperExperiment::scenario)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn scenarios_dir() -> &'static Path {
        Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios"))
    }

    #[test]
    fn every_shipped_file_can_be_named_and_gives_the_file() {
        let names = shipped_names();
        assert_eq!(names.len(), 8);
        for name in names {
            let file =
                std::fs::read_to_string(scenarios_dir().join(format!("{name}.toml"))).unwrap();
            let want = Scenario::from_toml_str(&file).unwrap();
            assert_eq!(shipped(name).unwrap().unwrap(), want, "{name}");
            assert_eq!(want.name, name, "a scenario's name is its file name");
        }
        assert!(shipped("no-such-scenario").is_none());
    }

    #[test]
    fn every_paper_file_of_scenarios_is_listed_once_and_the_default_ramp_is_not() {
        let mut on_disk: Vec<String> = std::fs::read_dir(scenarios_dir())
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
            .filter(|n| n != "default-ramp")
            .collect();
        on_disk.sort();
        let mut listed: Vec<String> = PAPER_EXPERIMENTS
            .iter()
            .map(|e| e.name.to_string())
            .collect();
        listed.sort();
        assert_eq!(listed, on_disk);
    }

    #[test]
    fn each_embedded_text_is_its_file_and_parses_to_its_name() {
        for e in PAPER_EXPERIMENTS {
            let path = scenarios_dir().join(format!("{}.toml", e.name));
            assert_eq!(
                e.toml,
                std::fs::read_to_string(&path).unwrap(),
                "{}",
                e.name
            );
            let s = e.scenario().unwrap();
            assert_eq!(s, Scenario::from_path(&path).unwrap());
            assert_eq!(s.name, e.name);
            assert_eq!(e.file(), format!("scenarios/{}.toml", e.name));
        }
    }

    #[test]
    fn steady_runs_hold_a_constant_speed_and_speed_steps_step_once_between_gaits() {
        use crate::SpeedProfile;
        for e in PAPER_EXPERIMENTS {
            let s = e.scenario().unwrap();
            let gait = s.initial.gait.as_deref();
            match (e.switches_to, &s.speed) {
                (None, SpeedProfile::Constant { .. }) => assert_eq!(e.figure, 9),
                (Some(to), SpeedProfile::Steps { steps, .. }) => {
                    assert_eq!(steps.len(), 1, "{}", e.name);
                    assert!((10..=13).contains(&e.figure));
                    assert!(gait.is_some_and(|g| g != to), "{}", e.name);
                    assert!(s.gaits.index_of(to).is_some(), "{}", e.name);
                }
                (to, p) => panic!("{}: switches_to {to:?} with a {} profile", e.name, p.kind()),
            }
            // The file names its starting gait; the figures need it.
            assert!(gait.is_some(), "{}", e.name);
        }
    }

    #[test]
    fn a_broken_file_is_an_error_naming_it() {
        let broken = PaperExperiment {
            name: "broken",
            figure: 9,
            switches_to: None,
            toml:
                "name = \"broken\"\nduration = -1.0\n[speed]\nprofile = \"constant\"\nvalue = 1.0\n",
        };
        let msg = broken.scenario().unwrap_err().to_string();
        assert!(msg.starts_with("scenarios/broken.toml"), "{msg}");
        assert!(msg.contains("duration"), "{msg}");
    }
}
