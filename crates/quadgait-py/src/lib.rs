//! # quadgait-py
//!
//! The extension module `quadgait._core` of the Python package `quadgait` (built by
//! maturin from the repository's `pyproject.toml`; the pure-Python part lives in
//! `python/quadgait`). A thin face over `quadgait-core`, `quadgait-scenario`,
//! `quadgait-sweep` ([`sweep`]: sweep definitions, tasks, assembled tables) and
//! `quadgait-figures` (a sweep's SVG plots, the colour palettes): no model code here, only conversions, the run
//! loop's recording and the error mapping ([`errors`], the one place where Rust errors
//! become Python exceptions).
//!
//! Long loops stay in Rust: `Simulator._run` steps and records without touching Python
//! (with the GIL released unless the speed is a Python callable) and hands whole numpy
//! arrays back at the end.
#![forbid(unsafe_code)]
// `!(x > 0.0)` is meant: it is also true for NaN. `Ok(f()?)` converts between the
// binding's error and `PyErr`, which clippy does not see through.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_question_mark)]

pub mod batch;
pub mod cli;
pub mod controller;
pub mod convert;
pub mod env;
pub mod errors;
pub mod events;
pub mod params;
pub mod profile;
pub mod scenario;
pub mod schema;
pub mod sim;
pub mod state;
pub mod sweep;
pub mod value;
pub mod vec;

use pyo3::prelude::*;

/// Native run of the core for benchmarks: `steps` steps of the default model in `gait` at
/// `speed` m/s through `quadgait_core::Simulator::run_for`, nothing recorded, GIL
/// released. Returns the wall time in seconds (what `Simulator.run` is compared with).
#[pyfunction]
#[pyo3(signature = (duration, gait = "walk", speed = 1.0))]
fn _native_run_seconds(
    py: Python<'_>,
    duration: f64,
    gait: &str,
    speed: f64,
) -> errors::Result<f64> {
    let mut sim = quadgait_core::Simulator::new(quadgait_core::Params::default(), gait, speed)?;
    let secs = py.detach(|| -> errors::Result<f64> {
        let t = std::time::Instant::now();
        let mut sink = 0.0;
        sim.run_for(duration, |_| speed, |d, _| sink += d.plant.position[0])?;
        std::hint::black_box(sink);
        Ok(t.elapsed().as_secs_f64())
    })?;
    Ok(secs)
}

/// Native run of the scenario crate for benchmarks: `quadgait_scenario::run` of a
/// constant-speed scenario of `duration` s, recording every step. Wall time, s.
#[pyfunction]
#[pyo3(signature = (duration, gait = "walk", speed = 1.0))]
fn _native_scenario_seconds(
    py: Python<'_>,
    duration: f64,
    gait: &str,
    speed: f64,
) -> errors::Result<f64> {
    let mut s = quadgait_scenario::Scenario::new(
        "bench",
        duration,
        quadgait_scenario::SpeedProfile::Constant { value: speed },
    );
    s.initial.gait = Some(gait.to_string());
    s.output.every = 1;
    let secs = py.detach(|| -> errors::Result<f64> {
        let t = std::time::Instant::now();
        let out = quadgait_scenario::run(&s)?;
        std::hint::black_box(&out.trace);
        Ok(t.elapsed().as_secs_f64())
    })?;
    Ok(secs)
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("ParamError", py.get_type::<errors::exc::ParamError>())?;
    m.add(
        "SimulationError",
        py.get_type::<errors::exc::SimulationError>(),
    )?;
    m.add("ScenarioError", py.get_type::<errors::exc::ScenarioError>())?;
    m.add("SweepError", py.get_type::<errors::exc::SweepError>())?;
    m.add_class::<params::PyParams>()?;
    m.add_class::<params::Body>()?;
    m.add_class::<params::Control>()?;
    m.add_class::<params::Cpg>()?;
    m.add_class::<params::Energy>()?;
    m.add_class::<params::Switching>()?;
    m.add_class::<params::Gait>()?;
    m.add_class::<params::PyModel>()?;
    m.add_class::<profile::PySpeedProfile>()?;
    m.add_class::<events::PyEvent>()?;
    m.add_class::<state::PyState>()?;
    m.add_class::<state::PyLegState>()?;
    m.add_class::<sim::PyStepResult>()?;
    m.add_class::<sim::PySimulator>()?;
    m.add_class::<controller::PyObservation>()?;
    m.add_class::<controller::PyCommand>()?;
    m.add_class::<controller::PyController>()?;
    m.add_class::<controller::PyPlant>()?;
    m.add_class::<sweep::PySweep>()?;
    m.add_class::<sweep::PySweepResult>()?;
    m.add_class::<vec::PyVecSimulator>()?;
    m.add_class::<env::PyEnvBatch>()?;
    m.add_function(wrap_pyfunction!(params::_schema, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::_run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::load_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::default_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::paper_experiments, m)?)?;
    m.add_function(wrap_pyfunction!(cli::_cli_main, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::_trace_column_table, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweeps, m)?)?;
    m.add_function(wrap_pyfunction!(_native_run_seconds, m)?)?;
    m.add_function(wrap_pyfunction!(_native_scenario_seconds, m)?)?;
    m.add("TRACE_COLUMNS", quadgait_scenario::trace_columns())?;
    m.add("LEG_NAMES", quadgait_core::LEG_NAMES.to_vec())?;
    m.add("MAX_SPEED", quadgait_core::MAX_SPEED)?;
    // The figures' palettes as `#rrggbb` strings, for quadgait.plot.
    let hex = |colors: &[quadgait_figures::palette::Rgb]| -> Vec<String> {
        colors
            .iter()
            .map(|c| quadgait_figures::palette::hex(*c))
            .collect()
    };
    use pyo3::types::PyTuple;
    m.add(
        "GAIT_COLORS",
        PyTuple::new(py, hex(&quadgait_figures::palette::GAIT_COLORS))?,
    )?;
    m.add(
        "LEG_COLORS",
        PyTuple::new(py, hex(&quadgait_figures::palette::LEG_COLORS))?,
    )?;
    m.add(
        "POINT_COLORS",
        PyTuple::new(py, hex(&quadgait_figures::palette::POINT_COLORS))?,
    )?;
    m.add(
        "INVALID_COLOR",
        quadgait_figures::palette::hex(quadgait_figures::palette::INVALID_COLOR),
    )?;
    m.add(
        "SWITCH_COLOR",
        quadgait_figures::palette::hex(quadgait_figures::palette::SWITCH_COLOR),
    )?;
    Ok(())
}
