//! # quadgait-scenario
//!
//! Scenario files for quadgait, shared by the `quadgait` command line and the Python
//! package so that one TOML file gives the same numbers, bit for bit, from both.
//!
//! A [`Scenario`] is the core's parameter sections (the core's own serde types:
//! [`quadgait_core::Body`], [`quadgait_core::Control`], ...; no second copy of the
//! parameter list), an initial gait and speed, a [`SpeedProfile`] and what to record.
//! [`run()`] steps the model and returns a [`RunOutput`]: the sampled [`Trace`], every event
//! and a [`Summary`] (through the one run loop, [`quadgait_core::run`], and the one
//! [`Recorder`]; the trace's columns, with their units, are the one table [`COLUMNS`]);
//! [`RunOutput::write_to`] writes `trace.csv`, `events.csv`, `summary.json` and
//! `scenario.toml` atomically; [`run_to_folder`] streams a run of any
//! length to its folder in bounded memory, stoppable between blocks (the CLI's way).
//! [`PAPER_EXPERIMENTS`] embeds the
//! paper's scenario files (`scenarios/`: the steady runs of Fig. 9, the speed steps of
//! Figs. 10-13), the one definition of those runs for the figures and the Python package.
//!
//! ```
//! use quadgait_scenario::{run, Scenario};
//!
//! let s = Scenario::from_toml_str(r#"
//!     name = "walk-to-trot"
//!     duration = 5.0
//!     [speed]
//!     profile = "steps"
//!     initial = 1.0
//!     steps = [{ time = 2.0, speed = 3.0 }]
//! "#).unwrap();
//! let out = run(&s).unwrap();
//! assert_eq!(out.summary.run.switches.len(), 1);
//! assert_eq!(out.summary.run.switches[0].to_name, "trot");
//!
//! let e = Scenario::from_toml_str("name = \"x\"\nduration = 1.0\n[body]\nmass = -3\n[speed]\nprofile = \"constant\"\nvalue = 1.0\n").unwrap_err();
//! assert_eq!(e.to_string(), "line 4, column 8: body.mass must be > 0, got -3");
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod columns;
pub mod error;
pub mod folder;
pub mod load;
pub mod paper;
pub mod plan;
pub mod preset;
pub mod profile;
pub mod record;
pub mod run;
pub mod scenario;
pub mod stream;
pub mod write;

pub use columns::{
    column_of, trace_columns, trace_units, Column, ColumnKind, COLUMNS, TRACE_COLUMNS,
};
pub use error::{Located, ScenarioError};
pub use load::{Format, KeyPath};
pub use paper::{shipped, shipped_names, PaperExperiment, PAPER_EXPERIMENTS};
pub use plan::Plan;
pub use preset::{preset_names, preset_params, preset_table, DEFAULT_PRESET, PRESETS};
pub use profile::{ProfileError, Ramp, SpeedPoint, SpeedProfile};
pub use record::{
    initial_row, ladder_summary, record_run, trace_row, trace_rows, EnergySummary, EventRecord,
    GaitSummary, HaltRecord, PredictedSwitch, Recorder, Recording, RunSummary, Software,
    SwitchRecord, Trace,
};
pub use run::{run, run_plan, RunOutput, Summary};
pub use scenario::{Initial, Output, Scenario, MAX_STEPS, MAX_TRACE_ROWS};
pub use stream::{run_to_folder, Watch, Written};
pub use write::{
    write_atomic, EVENTS_FILE, EVENT_COLUMNS, SCENARIO_FILE, SUMMARY_FILE, TRACE_FILE,
};
