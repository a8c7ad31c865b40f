//! # quadgait-core
//!
//! The complete model of S. Ito, H. Yuasa, K. Ito (1996), "Oscillator-Mechanical Model of
//! the Pattern Transition on Quadrupedal Locomotion Based on Energy Expenditure": four
//! phase oscillators steered by potential functions, hip targets from the phases, a planar
//! trunk on four massless legs driven by a minimum-norm pseudo-inverse with unilateral
//! contact, the energy per unit distance, and the rule that switches duty factor (walk,
//! trot, gallop) when the energy gets too high.
//!
//! `no_std`, no allocation, fixed-size nalgebra maths; every transcendental function comes
//! from `libm`, so results are bit-identical whatever the target's C library.
//!
//! The layout follows MuJoCo: [`Params`] (serde schema) is validated once into a
//! [`Model`] (constant), [`Data`] holds everything that changes, and [`step`] advances one
//! `dt`. The [`Controller`] works on its own (observation in, commands out); the
//! [`Plant`] is one possible body for it.
//!
//! ```
//! use quadgait_core::{Params, Simulator, events::Event};
//!
//! // Walk at 1 m/s, then command 3 m/s at t = 2 s: the rule switches to trot.
//! let mut sim = Simulator::new(Params::default(), "walk", 1.0).unwrap();
//! let mut switches = 0;
//! sim.run_for(5.0, |t| if t < 2.0 { 1.0 } else { 3.0 }, |data, report| {
//!     for e in &report.events {
//!         if let Event::Switch(s) = e {
//!             switches += 1;
//!             assert_eq!((s.from.index(), s.to.index()), (0, 1)); // walk -> trot
//!             assert!(data.time > 2.0 && s.speed > 1.8);
//!         }
//!     }
//! }).unwrap();
//! assert_eq!(switches, 1);
//! assert_eq!(sim.data.gait().index(), 1);
//! ```
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod contact_qp;
pub mod controller;
pub mod cpg;
pub mod energy;
pub mod error;
pub mod events;
pub mod gait;
pub mod kinematics;
pub mod model;
pub mod params;
pub mod plant;
pub mod qp;
pub mod schema;
pub mod sim;
pub mod switching;
pub mod trunk_control;

pub use controller::{
    efforts, Command, ControlOutput, Controller, Efforts, GaitChoice, LegObservation, Observation,
    Telemetry,
};
pub use energy::{EnergyModel, EnergyTotals};
pub use error::{ParamError, Rule, Shown, StepError};
pub use events::{leg_name, Event, Events, GaitSwitch, HaltReason};
pub use gait::{Gait, GaitIndex, GaitLadder, MAX_BETA, MAX_GAITS, MIN_BETA};
pub use model::Model;
pub use params::{Body, Control, Cpg, Distribution, Energy, Params, SpeedSource, Switching};
pub use plant::{LegState, Plant};
pub use sim::{
    run, step, step_choosing_into, step_into, step_plant, step_with_output, step_with_output_into,
    Data, Diagnostics, LegDiagnostics, RunError, Simulator, StepReport, MAX_STEPS,
};

/// Number of legs.
pub const NUM_LEGS: usize = 4;

/// Largest accepted forward speed, m/s, of a command or a starting state (Data::new): far
/// above any animal's (a cheetah's 30 m/s), low enough that eq (1) and the energy
/// integrals stay finite for every accepted parameter set.
pub const MAX_SPEED: f64 = 1000.0;
/// Index of the left fore leg.
pub const LF: usize = 0;
/// Index of the right fore leg.
pub const RF: usize = 1;
/// Index of the left hind leg.
pub const LH: usize = 2;
/// Index of the right hind leg.
pub const RH: usize = 3;
/// Leg names in index order.
pub const LEG_NAMES: [&str; NUM_LEGS] = ["LF", "RF", "LH", "RH"];
