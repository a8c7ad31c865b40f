//! Parameters: the description of the animal and its controller, constant during a run.
//!
//! Every field documents its unit and its default (docs/MODEL.md section 10, a horse-like body; the
//! paper gives only the duty factors and the speeds). [`Params`] is the one schema shared
//! by the Rust API, the CLI's TOML files and the Python package (with the `serde` feature
//! every section deserializes with unknown keys rejected). Validation happens once, in
//! [`crate::Model::new`]; stepping never re-checks.

use crate::energy;
use crate::error::{ParamError, Rule};
use crate::gait::GaitLadder;
use crate::schema::{FieldType, SchemaType};
use crate::section;
use crate::NUM_LEGS;
use core::f64::consts::PI;

section! {
    /// The trunk and the leg attachment points.
    #[derive(Clone, Copy, Debug, PartialEq)]
    #[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
    #[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
    pub struct Body: "body" {
        /// Trunk mass m, kg, in [1e-3, 1e6]. Default 500.
        pub mass: f64 = 500.0,
        /// Trunk pitch moment of inertia I about the centre of mass, kg m^2, in [1e-9, 1e9].
        /// Default 130.
        pub inertia: f64 = 130.0,
        /// Hip offsets l_i along the trunk axis, m, legs LF, RF, LH, RH; positive fore,
        /// negative hind; 1e-3 <= |l_i| <= 100. Default (0.6, 0.6, -0.6, -0.6).
        pub hip_offset: [f64; NUM_LEGS] = [0.6, 0.6, -0.6, -0.6],
        /// Gravitational acceleration g, m/s^2, in [0.01, 1000]. Default 9.81.
        pub gravity: f64 = 9.81,
        /// Coefficient of friction mu between foot and ground, dimensionless. Default: none
        /// (None in Python, absent in TOML): unlimited, the paper's no-slip assumption. With a value, a step in which a stance
        /// leg needs a friction ratio |F_X| / F_Y above mu stops the run with a slip halt
        /// (docs/MODEL.md section 12). In (0, 1000].
        #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
        pub friction: Option<f64> = None,
        /// Length of each foot, m, heel to toe with the ankle at its middle: with
        /// `control.distribution = "contact_qp"` the centre of pressure of a leg with ankle
        /// torque stays on the foot, |T_a| <= F_Y foot_length / 2 (docs/MODEL.md section
        /// 6). Default: none (None in Python, absent in TOML): a pinned foot that takes any
        /// moment, the paper's. In (0, 100].
        #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
        pub foot_length: Option<f64> = None,
    }
}

section! {
    /// Trunk controller of appendix B: targets and PD gains.
    #[derive(Clone, Copy, Debug, PartialEq)]
    #[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
    #[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
    pub struct Control: "control" {
        /// Target trunk height Y_d, m, in [1e-3, 100]. Also the leg scale of eqs (11), (15),
        /// (20). Default 1.2.
        pub height: f64 = 1.2,
        /// Target trunk attitude psi_d, rad from the downward vertical; pi/2 is horizontal.
        /// Default pi/2.
        pub pitch: f64 = PI / 2.0,
        /// Forward damping gain B_X, N s/m, in (0, 1e12]. Default 500.
        pub b_x: f64 = 500.0,
        /// Vertical stiffness K_Y, N/m, in (0, 1e12]. Default 5.0e4.
        pub k_y: f64 = 5.0e4,
        /// Vertical damping B_Y, N s/m, in (0, 1e12]. Default 7.0e3.
        pub b_y: f64 = 7.0e3,
        /// Pitch stiffness K_psi, N m/rad, in (0, 1e12]. Default 1.3e4.
        pub k_psi: f64 = 1.3e4,
        /// Pitch damping B_psi, N m s/rad, in (0, 1e12]. Default 1820.
        pub b_psi: f64 = 1820.0,
        /// Whether stance legs have an ankle torque (3 actuators per leg). Without it (2
        /// actuators: hip and knee) the model walks and trots but cannot hold pitch in the
        /// bound. Default true.
        pub ankle_torque: bool = true,
        /// How the wrench is shared among the stance legs: "min_norm" (the paper's
        /// pseudo-inverse) or "contact_qp" (forces a real foot can deliver). Default
        /// "min_norm".
        pub distribution: Distribution = Distribution::MinNorm,
        /// Least vertical force of a stance leg under "contact_qp", N, in [0, 1e9].
        /// Default 0.
        pub min_vertical_force: f64 = 0.0,
    }
}

section! {
    /// The central pattern generator (section 4.1) and the legs' swing behaviour.
    #[derive(Clone, Copy, Debug, PartialEq)]
    #[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
    #[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
    pub struct Cpg: "cpg" {
        /// Swing time T_sw, s, in [1e-3, 100], the same for every gait: period
        /// T = T_sw / (1 - beta). Default 0.35.
        pub swing_time: f64 = 0.35,
        /// Oscillator coupling gain K_c, rad/s, in (0, 1e6]. Default 5.
        pub coupling_gain: f64 = 5.0,
        /// Also couple the diagonal pairs (LF-RH, RF-LH), not only the ladder graph of Fig. 7.
        /// Default false.
        pub diagonal_coupling: bool = false,
        /// Time-scale factor k_D of the target dynamics (18), (19), 1/s, in (0, 1e6]; 1 is the
        /// paper literally. Default 3.
        pub k_d: f64 = 3.0,
        /// Duty factor beta_0 at which the D1 potential (17) flips, in (0, 1) and strictly
        /// between the ladder's last two rungs: as in the paper, only the fastest gait moves
        /// left and right legs in phase (the bound). Default 0.375.
        pub beta0: f64 = 0.375,
        /// Nudge d_kick, rad, given at a switch to a target that sits on a fixed point that has
        /// just become unstable. Default 0.1.
        pub d_kick: f64 = 0.1,
        /// Time constant tau_sw of the swing leg's first-order lag behind its hip target, s,
        /// in [1e-6, 100]. Default 0.01.
        pub swing_lag: f64 = 0.01,
        /// Swing leg length as a fraction of Y_d. Default 0.9.
        pub swing_length_ratio: f64 = 0.9,
    }
}

section! {
    /// Energy model of section 3.
    #[derive(Clone, Copy, Debug, PartialEq)]
    #[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
    #[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
    pub struct Energy: "energy" {
        /// Muscle viscosity b, N m s/rad, in [1e-9, 1e12]; K1 = 4 b / Y_d^2 (eqs 11, 12).
        /// Default 60.
        pub viscosity: f64 = 60.0,
        /// Basal coefficient K2 of eq (14), J/s (energy per unit time at rho = 1), in
        /// [1e-9, 1e15]. Default 1500.
        pub basal: f64 = 1500.0,
    }
}

/// Which forward speed the switching rule evaluates eq (1) at.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum SpeedSource {
    /// The trunk's measured forward speed Xdot (default).
    #[default]
    Measured,
    /// The commanded speed Xdot_d.
    Commanded,
}

impl SchemaType for SpeedSource {
    const TYPE: FieldType = FieldType::Choice(&["measured", "commanded"]);
}

/// How the trunk controller shares its wrench among the stance legs (docs/MODEL.md
/// section 6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Distribution {
    /// The paper's: the minimum-norm efforts that produce the wrench exactly, legs whose
    /// vertical force would pull dropped (default).
    #[default]
    MinNorm,
    /// A quadratic program: the efforts whose wrench is closest to the PD wrench, with
    /// every stance leg's vertical force at least `control.min_vertical_force`, within
    /// the friction cone of `body.friction` and with its centre of pressure on a foot of
    /// `body.foot_length`; what it cannot produce is reported as the shortfall.
    ContactQp,
}

impl SchemaType for Distribution {
    const TYPE: FieldType = FieldType::Choice(&["min_norm", "contact_qp"]);
}

section! {
    /// The energy-based switching rule of section 5.2.1.
    #[derive(Clone, Copy, Debug, PartialEq)]
    #[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
    #[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
    pub struct Switching: "switching" {
        /// Whether the rule runs at all (off: the gait stays fixed). Default true.
        pub enabled: bool = true,
        /// E_sw / (2 sqrt(K1 K2)), dimensionless, at most 1000. Must exceed the ladder's
        /// chatter bound (2/sqrt(3) = 1.1547 for the default ladder). Default 1.2.
        pub ratio: f64 = 1.2,
        /// Cycles of the new gait during which no further switch happens, in [0, 1e6].
        /// Default 1.
        pub dwell_cycles: f64 = 1.0,
        /// Speed the rule reads. Default measured.
        pub speed_source: SpeedSource = SpeedSource::Measured,
    }
}

section! {
    /// Everything that describes a run and stays constant during it.
    #[derive(Clone, Debug, PartialEq)]
    #[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
    #[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
    pub struct Params: "params" {
        /// Fixed time step, s. Accepted in [1e-6, 0.01]. Default 0.001.
        pub dt: f64 = 0.001,
        /// Trunk and legs. Default: a horse-like body of 500 kg.
        pub body: Body = Body::default(),
        /// Trunk controller. Default: the gains of appendix B.
        pub control: Control = Control::default(),
        /// Oscillators and swing. Default: section 4.1.
        pub cpg: Cpg = Cpg::default(),
        /// Energy model. Default: section 3.
        pub energy: Energy = Energy::default(),
        /// Switching rule. Default: section 5.2.1.
        pub switching: Switching = Switching::default(),
        /// The gait ladder, slowest first. Default: walk 0.75, trot 0.5, gallop 0.25.
        pub gaits: GaitLadder = GaitLadder::default(),
    }
}

/// Largest accepted time step, s: beyond it the PD loops (10 rad/s) and the oscillators
/// are no longer resolved.
pub const MAX_DT: f64 = 0.01;

/// Smallest accepted time step, s: below it a second of model time takes more than a
/// million steps and rounding in the phase and energy sums starts to matter.
pub const MIN_DT: f64 = 1e-6;

fn finite(field: &'static str, v: f64) -> Result<f64, ParamError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ParamError::new(field, v, Rule::Finite))
    }
}

fn positive(field: &'static str, v: f64) -> Result<(), ParamError> {
    if finite(field, v)? > 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(field, v, Rule::Positive))
    }
}

/// Largest accepted PD gain (B_X, K_Y, B_Y, K_psi, B_psi), in its unit.
pub const MAX_GAIN: f64 = 1e12;

/// Finite and in `[lo, hi]`. A value of the wrong sign is reported as such
/// (`body.mass must be > 0, got -3`), one of the right sign as out of the range.
fn range(field: &'static str, v: f64, lo: f64, hi: f64) -> Result<(), ParamError> {
    finite(field, v)?;
    if lo > 0.0 && v <= 0.0 {
        Err(ParamError::new(field, v, Rule::Positive))
    } else if lo == 0.0 && v < 0.0 {
        Err(ParamError::new(field, v, Rule::NonNegative))
    } else if v >= lo && v <= hi {
        Ok(())
    } else {
        Err(ParamError::new(field, v, Rule::ClosedInterval { lo, hi }))
    }
}

/// Finite, > 0 and <= `hi`.
fn positive_at_most(field: &'static str, v: f64, hi: f64) -> Result<(), ParamError> {
    positive(field, v)?;
    if v <= hi {
        Ok(())
    } else {
        Err(ParamError::new(field, v, Rule::AtMost { bound: hi }))
    }
}

fn open_interval(field: &'static str, v: f64, lo: f64, hi: f64) -> Result<(), ParamError> {
    if finite(field, v)? > lo && v < hi {
        Ok(())
    } else {
        Err(ParamError::new(field, v, Rule::OpenInterval { lo, hi }))
    }
}

impl Params {
    /// Checks every field; the first violation is returned with its field and value.
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("dt", self.dt)?;
        if self.dt < MIN_DT {
            return Err(ParamError::new(
                "dt",
                self.dt,
                Rule::AtLeast { bound: MIN_DT },
            ));
        }
        if self.dt > MAX_DT {
            return Err(ParamError::new(
                "dt",
                self.dt,
                Rule::AtMost { bound: MAX_DT },
            ));
        }

        let b = &self.body;
        range("body.mass", b.mass, 1e-3, 1e6)?;
        range("body.inertia", b.inertia, 1e-9, 1e9)?;
        range("body.gravity", b.gravity, 0.01, 1000.0)?;
        if let Some(mu) = b.friction {
            positive_at_most("body.friction", mu, 1000.0)?;
        }
        if let Some(len) = b.foot_length {
            positive_at_most("body.foot_length", len, 100.0)?;
        }
        for (i, &l) in b.hip_offset.iter().enumerate() {
            range("body.hip_offset", l, -100.0, 100.0).map_err(|e| e.at(i))?;
            if l == 0.0 {
                return Err(ParamError::new("body.hip_offset", l, Rule::NonZero).at(i));
            }
            if libm::fabs(l) < 1e-3 {
                return Err(
                    ParamError::new("body.hip_offset", l, Rule::AtLeast { bound: 1e-3 }).at(i),
                );
            }
        }

        let c = &self.control;
        range("control.height", c.height, 1e-3, 100.0)?;
        open_interval("control.pitch", c.pitch, 0.0, PI)?;
        for (i, &l) in b.hip_offset.iter().enumerate() {
            // The hip targets (20), (21) divide by the nominal hip height h_i.
            let h = c.height - l * libm::cos(c.pitch);
            if h <= 0.0 {
                return Err(ParamError::new(
                    "body.hip_offset",
                    l,
                    Rule::AtMost {
                        bound: c.height / libm::fabs(libm::cos(c.pitch)),
                    },
                )
                .at(i));
            }
        }
        positive_at_most("control.b_x", c.b_x, MAX_GAIN)?;
        positive_at_most("control.k_y", c.k_y, MAX_GAIN)?;
        positive_at_most("control.b_y", c.b_y, MAX_GAIN)?;
        positive_at_most("control.k_psi", c.k_psi, MAX_GAIN)?;
        positive_at_most("control.b_psi", c.b_psi, MAX_GAIN)?;
        range("control.min_vertical_force", c.min_vertical_force, 0.0, 1e9)?;

        self.gaits.validate()?;

        let p = &self.cpg;
        range("cpg.swing_time", p.swing_time, 1e-3, 100.0)?;
        positive_at_most("cpg.coupling_gain", p.coupling_gain, 1e6)?;
        positive_at_most("cpg.k_d", p.k_d, 1e6)?;
        open_interval("cpg.beta0", p.beta0, 0.0, 1.0)?;
        // The potential (17) makes D1 = pi (left and right alternate) above beta0 and D1 = 0
        // (in phase) below it. As in the paper, only the fastest rung moves its left and
        // right legs in phase (the bound): beta0 lies strictly between the last two rungs.
        let gaits = self.gaits.gaits();
        if gaits.len() >= 2 {
            let (hi, lo) = (gaits[gaits.len() - 2].beta, gaits[gaits.len() - 1].beta);
            if !(p.beta0 > lo && p.beta0 < hi) {
                return Err(ParamError::new(
                    "cpg.beta0",
                    p.beta0,
                    Rule::OpenInterval { lo, hi },
                ));
            }
        } else if libm::fabs(gaits[0].beta - p.beta0) < 1e-9 {
            // On the rung, sin((beta - beta0) pi) = 0 and D1 has no preferred value.
            return Err(ParamError::new(
                "cpg.beta0",
                p.beta0,
                Rule::OpenInterval {
                    lo: 0.0,
                    hi: gaits[0].beta,
                },
            ));
        }
        open_interval("cpg.d_kick", p.d_kick, 0.0, PI)?;
        range("cpg.swing_lag", p.swing_lag, 1e-6, 100.0)?;
        open_interval("cpg.swing_length_ratio", p.swing_length_ratio, 0.0, 2.0)?;

        range("energy.viscosity", self.energy.viscosity, 1e-9, 1e12)?;
        range("energy.basal", self.energy.basal, 1e-9, 1e15)?;

        let s = &self.switching;
        let bound = energy::chatter_bound(&self.gaits);
        // Finite first, so the comparison below is between numbers.
        finite("switching.ratio", s.ratio)?;
        if s.ratio <= bound {
            return Err(ParamError::new(
                "switching.ratio",
                s.ratio,
                Rule::Above { bound },
            ));
        }
        if s.ratio > 1000.0 {
            return Err(ParamError::new(
                "switching.ratio",
                s.ratio,
                Rule::AtMost { bound: 1000.0 },
            ));
        }
        range("switching.dwell_cycles", s.dwell_cycles, 0.0, 1e6)?;
        Ok(())
    }
}
