//! The validated model: [`Params`] plus the constants derived from them once.

use crate::cpg::GaitConstants;
use crate::energy::{switch_speed_ratios, EnergyModel};
use crate::error::{ParamError, Rule};
use crate::gait::{GaitIndex, MAX_GAITS};
use crate::params::Params;
use crate::NUM_LEGS;

/// Validated parameters and derived constants, immutable during a run (MuJoCo's
/// `mjModel`). Build it with [`Model::new`]; pass it by reference to every step.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    params: Params,
    energy: EnergyModel,
    switch_energy: f64,
    optimal_amplitude: f64,
    hip_height: [f64; NUM_LEGS],
    swing_length: f64,
    lag_decay: f64,
    gaits: [GaitConstants; MAX_GAITS],
}

impl Model {
    /// Validates `params` and derives the constants. The error names the first bad field
    /// and its value.
    pub fn new(params: Params) -> Result<Self, ParamError> {
        params.validate()?;
        let p = &params;
        let energy = EnergyModel::new(
            p.energy.viscosity,
            p.energy.basal,
            p.control.height,
            p.cpg.swing_time,
        );
        let mut gaits = [GaitConstants::new(0.5, 1.0, 0.0, 0.0); MAX_GAITS];
        for (k, g) in p.gaits.gaits().iter().enumerate() {
            gaits[k] = GaitConstants::new(g.beta, p.cpg.swing_time, p.cpg.k_d, p.cpg.beta0);
        }
        let mut hip_height = [0.0; NUM_LEGS];
        for i in 0..NUM_LEGS {
            hip_height[i] = p.control.height - p.body.hip_offset[i] * libm::cos(p.control.pitch);
        }
        // Every derived constant is finite and positive where the model divides by it; the
        // parameter ranges guarantee it, this check keeps a future range from breaking it
        // silently.
        let derived = [
            ("energy.viscosity", energy.k1),
            ("energy.basal", energy.k2),
            ("energy.basal", energy.min_energy()),
            ("switching.ratio", p.switching.ratio * energy.min_energy()),
            ("cpg.swing_time", energy.optimal_amplitude()),
        ];
        for (field, v) in derived {
            if !(v.is_finite() && v > 0.0) {
                return Err(ParamError::new(field, v, Rule::Derived));
            }
        }
        for (i, g) in gaits[..p.gaits.len()].iter().enumerate() {
            let v0 = energy.optimal_speed(g.beta);
            let ok = [g.omega, g.period, v0]
                .iter()
                .all(|v| v.is_finite() && *v > 0.0)
                && g.d1_gain.is_finite();
            if !ok {
                return Err(ParamError::new("gaits.beta", g.beta, Rule::Derived).at(i));
            }
        }
        Ok(Self {
            energy,
            switch_energy: p.switching.ratio * energy.min_energy(),
            optimal_amplitude: energy.optimal_amplitude(),
            hip_height,
            swing_length: p.cpg.swing_length_ratio * p.control.height,
            lag_decay: libm::exp(-p.dt / p.cpg.swing_lag),
            gaits,
            params,
        })
    }

    /// The parameters this model was built from.
    #[inline]
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Energy coefficients K1, K2 of eq (1).
    #[inline]
    pub fn energy(&self) -> &EnergyModel {
        &self.energy
    }

    /// Switching threshold E_sw = ratio * 2 sqrt(K1 K2), J/m.
    #[inline]
    pub fn switch_energy(&self) -> f64 {
        self.switch_energy
    }

    /// Theta0 of eq (16), rad.
    #[inline]
    pub fn optimal_amplitude(&self) -> f64 {
        self.optimal_amplitude
    }

    /// Nominal hip heights h_i = Y_d - l_i cos psi_d, m.
    #[inline]
    pub fn hip_height(&self) -> &[f64; NUM_LEGS] {
        &self.hip_height
    }

    /// The largest |hip offset|, m: the length that turns the trunk's moment into a force
    /// in the contact-aware distribution's fit.
    #[inline]
    pub fn moment_scale(&self) -> f64 {
        self.params
            .body
            .hip_offset
            .iter()
            .fold(0.0, |m: f64, l| m.max(libm::fabs(*l)))
    }

    /// Swing leg length, m.
    #[inline]
    pub fn swing_length(&self) -> f64 {
        self.swing_length
    }

    /// exp(-dt / tau_sw): the swing lag's exact one-step decay.
    #[inline]
    pub fn lag_decay(&self) -> f64 {
        self.lag_decay
    }

    /// Ladder index `i` checked against this ladder (field `gait`).
    pub fn gait_index(&self, i: usize) -> Result<GaitIndex, ParamError> {
        match GaitIndex::new(i) {
            Some(g) if i < self.num_gaits() => Ok(g),
            _ => Err(ParamError::new(
                "gait",
                i as f64,
                Rule::Index {
                    len: self.num_gaits(),
                },
            )),
        }
    }

    /// Number of gaits on the ladder.
    #[inline]
    pub fn num_gaits(&self) -> usize {
        self.params.gaits.len()
    }

    /// Constants of ladder gait `g`. Panics if `g` is off this ladder (an internal
    /// invariant: indices come from [`Model::gait_index`] or are checked where a state
    /// enters: `Data::validate`, `step`, `Controller::update`).
    #[inline]
    pub fn gait(&self, g: GaitIndex) -> &GaitConstants {
        &self.gaits[..self.num_gaits()][g.index()]
    }

    /// Speed of least energy v0 of ladder gait `g`, m/s (eq 2).
    pub fn optimal_speed(&self, g: GaitIndex) -> f64 {
        self.energy.optimal_speed(self.gait(g).beta)
    }

    /// The ladder's indices, slowest gait first.
    pub fn gait_indices(&self) -> impl Iterator<Item = GaitIndex> {
        (0..self.num_gaits()).filter_map(GaitIndex::new)
    }

    /// Predicted switch speeds of the rule, m/s, for leaving gait `g` upward (to the next
    /// rung) and downward (to the previous): `x_up v0` and `v0 / x_up`.
    pub fn predicted_switch_speeds(&self, g: GaitIndex) -> (f64, f64) {
        let (up, down) = switch_speed_ratios(self.params.switching.ratio);
        let v0 = self.optimal_speed(g);
        (up * v0, down * v0)
    }
}
