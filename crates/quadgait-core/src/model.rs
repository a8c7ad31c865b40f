//! The validated model: [`Params`] plus the constants derived from them once.

use crate::cpg::GaitConstants;
use crate::energy::{switch_speed_ratios, EnergyModel};
use crate::error::ParamError;
use crate::gait::MAX_GAITS;
use crate::params::Params;
use crate::NUM_LEGS;

/// Validated parameters and derived constants, immutable during a run (MuJoCo's
/// `mjModel`). Build it with [`Model::new`]; pass it by reference to every step.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    params: Params,
    /// Energy coefficients K1, K2 of eq (1).
    pub energy: EnergyModel,
    /// Switching threshold E_sw = ratio * 2 sqrt(K1 K2), J/m.
    pub switch_energy: f64,
    /// Theta0 of eq (16), rad.
    pub optimal_amplitude: f64,
    /// Nominal hip heights h_i = Y_d - l_i cos psi_d, m.
    pub hip_height: [f64; NUM_LEGS],
    /// Swing leg length, m.
    pub swing_length: f64,
    /// exp(-dt / tau_sw): the swing lag's exact one-step decay.
    pub lag_decay: f64,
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

    /// Number of gaits on the ladder.
    #[inline]
    pub fn num_gaits(&self) -> usize {
        self.params.gaits.len()
    }

    /// Constants of ladder gait `index`. Panics if `index >= num_gaits()` (an internal
    /// invariant: the state only ever holds valid indices).
    #[inline]
    pub fn gait(&self, index: usize) -> &GaitConstants {
        &self.gaits[..self.num_gaits()][index]
    }

    /// Speed of least energy v0 of ladder gait `index`, m/s (eq 2).
    pub fn optimal_speed(&self, index: usize) -> f64 {
        self.energy.optimal_speed(self.gait(index).beta)
    }

    /// Predicted switch speeds of the rule, m/s, for leaving gait `index` upward (to
    /// `index + 1`) and downward (to `index - 1`): `x_up v0` and `v0 / x_up` (SPEC 8).
    pub fn predicted_switch_speeds(&self, index: usize) -> (f64, f64) {
        let (up, down) = switch_speed_ratios(self.params.switching.ratio);
        let v0 = self.optimal_speed(index);
        (up * v0, down * v0)
    }
}
