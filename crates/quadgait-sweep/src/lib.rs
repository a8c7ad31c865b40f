//! # quadgait-sweep
//!
//! The study users come for: which gait at which speed, where the transitions are going up
//! and coming down, and what each gait costs, over a grid of any parameters.
//!
//! A [`Sweep`] (TOML or JSON) names a base parameter set, a grid over any of its keys and
//! the experiments to run at every grid point: a [`TransitionMap`] (slow ramps up and down:
//! switch speeds per rung and hysteresis width) and a [`CostTable`] (steady runs in every
//! gait over a speed grid, switching off: mean speed, eq (1), measured muscle and basal
//! energies, cost of transport, peak ground force, friction needed, falls).
//!
//! The work is split into independent [`Task`]s; [`run_task`] runs one anywhere (a rayon
//! thread, a Python process, a Dask worker) and [`SweepResult::assemble`] orders the
//! results, so the tables are bit-identical whoever ran them. [`run`] does it all on a
//! rayon pool.

pub mod definition;
pub mod error;
pub mod examples;
pub mod experiments;
pub mod results;

pub use definition::{CostTable, GridPoint, Sweep, Task, TransitionMap, MAX_POINTS};
pub use error::SweepError;
pub use examples::{example_sweep, EXAMPLE_SWEEPS};
pub use experiments::{CostResult, RungTransition, TransitionResult};
pub use results::{
    run, run_task, run_tasks, ShardResults, SweepResult, TaskResult, COST_FILE, SWEEP_FILE,
    TRANSITION_FILE,
};
