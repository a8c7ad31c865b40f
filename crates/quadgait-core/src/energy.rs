//! Energy per unit distance (section 3): the closed forms of the paper and the energies
//! measured from a simulation.
//!
//! Closed forms, with `rho = beta / (1 - beta)`:
//! - (1)  `E(v, beta) = K1 rho v + K2 / (rho v)`, J/m
//! - (2)  `v0 = sqrt(K2 / K1) / rho`, the speed of least energy, minimum `2 sqrt(K1 K2)`
//! - (15) `v = 2 Y_d tan(Theta) / (rho T_sw)`, stance amplitude `Theta` against speed
//! - (16) `E = K1 2 Y_d tan(Theta) / T_sw + K2 T_sw / (2 Y_d tan(Theta))`, free of beta
//! - `Theta0 = atan(T_sw / (2 Y_d) sqrt(K2 / K1))`, the amplitude that minimises (16).

use crate::gait::GaitLadder;

/// The energy coefficients of eq (1).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct EnergyModel {
    /// K1 = 4 b / Y_d^2, J s/m^2 (eqs 11, 12).
    pub k1: f64,
    /// K2, J/s (eq 14).
    pub k2: f64,
    /// Y_d, m.
    pub height: f64,
    /// T_sw, s.
    pub swing_time: f64,
}

impl EnergyModel {
    /// Coefficients from the muscle viscosity b (N m s/rad), the basal term K2 (J/s), the
    /// trunk height Y_d (m) and the swing time T_sw (s).
    pub fn new(viscosity: f64, basal: f64, height: f64, swing_time: f64) -> Self {
        Self {
            k1: 4.0 * viscosity / (height * height),
            k2: basal,
            height,
            swing_time,
        }
    }

    /// Eq (1): energy per unit distance, J/m, at speed `v` (m/s) and duty factor `beta`.
    /// Infinite for `v <= 0` (standing still costs basal energy over no distance).
    #[inline]
    pub fn energy(&self, v: f64, beta: f64) -> f64 {
        let rv = rho(beta) * v;
        if rv > 0.0 {
            self.k1 * rv + self.k2 / rv
        } else {
            f64::INFINITY
        }
    }

    /// The viscous (first) term of eq (1), eq (12), J/m.
    #[inline]
    pub fn viscous_term(&self, v: f64, beta: f64) -> f64 {
        self.k1 * rho(beta) * v
    }

    /// The basal (second) term of eq (1), eq (14), J/m.
    #[inline]
    pub fn basal_term(&self, v: f64, beta: f64) -> f64 {
        self.k2 / (rho(beta) * v)
    }

    /// Eq (2): the speed of least energy for duty factor `beta`, m/s.
    #[inline]
    pub fn optimal_speed(&self, beta: f64) -> f64 {
        libm::sqrt(self.k2 / self.k1) / rho(beta)
    }

    /// The least energy `2 sqrt(K1 K2)`, J/m, the same for every duty factor.
    #[inline]
    pub fn min_energy(&self) -> f64 {
        2.0 * libm::sqrt(self.k1 * self.k2)
    }

    /// Eq (15) solved for the amplitude: `Theta(v, beta)`, rad.
    #[inline]
    pub fn amplitude(&self, v: f64, beta: f64) -> f64 {
        libm::atan(rho(beta) * v * self.swing_time / (2.0 * self.height))
    }

    /// Eq (15): the speed reached with stance amplitude `theta` (rad) at duty factor `beta`.
    #[inline]
    pub fn speed_from_amplitude(&self, theta: f64, beta: f64) -> f64 {
        2.0 * self.height * libm::tan(theta) / (rho(beta) * self.swing_time)
    }

    /// Eq (16): energy per unit distance from the amplitude `theta` (rad) alone, J/m.
    #[inline]
    pub fn energy_from_amplitude(&self, theta: f64) -> f64 {
        let s = 2.0 * self.height * libm::tan(theta) / self.swing_time;
        self.k1 * s + self.k2 / s
    }

    /// `Theta0`, rad: the amplitude that minimises (16), reached at `v0` in every gait.
    #[inline]
    pub fn optimal_amplitude(&self) -> f64 {
        libm::atan(self.swing_time / (2.0 * self.height) * libm::sqrt(self.k2 / self.k1))
    }
}

/// `rho = beta / (1 - beta)`.
#[inline]
pub fn rho(beta: f64) -> f64 {
    beta / (1.0 - beta)
}

/// Speed ratios `v / v0` at which the rule leaves a gait, `(up, down)`: `E = ratio * Emin`
/// where `x + 1/x = 2 ratio`, so `up = ratio + sqrt(ratio^2 - 1)` and `down = 1 / up`.
pub fn switch_speed_ratios(ratio: f64) -> (f64, f64) {
    let up = ratio + libm::sqrt((ratio * ratio - 1.0).max(0.0));
    (up, 1.0 / up)
}

/// The smallest `E_sw` ratio that does not chatter on `ladder`.
///
/// Leaving gait `i` upward at `x_up v0_i` lands in gait `i+1` at `x_up v0_i / v0_{i+1}`;
/// that gait must not itself exceed `E_sw`. With `k = v0_{i+1} / v0_i = rho_i / rho_{i+1}`
/// the bound is `(sqrt(k) + 1/sqrt(k)) / 2` (the down-switch gives the same), the largest
/// over adjacent rungs: `2 / sqrt(3)` for walk/trot/gallop (k = 3). 1 for a single rung.
pub fn chatter_bound(ladder: &GaitLadder) -> f64 {
    let g = ladder.gaits();
    let mut bound = 1.0_f64;
    for pair in g.windows(2) {
        let k = pair[0].rho() / pair[1].rho();
        let s = libm::sqrt(k);
        bound = bound.max(0.5 * (s + 1.0 / s));
    }
    bound
}

/// Energies measured along a run (integrals since the last [`EnergyTotals::reset`]).
///
/// Divide by the distance travelled for energy per unit distance; see the methods.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct EnergyTotals {
    /// Forward distance travelled by the trunk, m.
    pub distance: f64,
    /// Steps integrated.
    pub steps: u64,
    /// Time integrated, s: always `steps * dt` (one clock with `Data::time`), not a sum.
    pub time: f64,
    /// Sum over legs of the integral of `b (dtheta/dt + dpsi/dt)^2`: viscosity at the hip
    /// joint rate (eq 3 with the relative hip angle), J.
    pub muscle_hip: f64,
    /// Sum over legs of the integral of `b (dtheta/dt)^2`: viscosity at the absolute leg
    /// angle rate (eq 3 as the paper derives it), J.
    pub muscle_theta: f64,
    /// Integral of the basal rate `K2 (1 - beta) / beta` of eq (14), J.
    pub basal: f64,
    /// Integral over stance legs of `sum |tau_j * qdot_j|`, positive and negative work
    /// alike, J.
    pub mechanical: f64,
    /// Integral of `E(v, beta) * v` (eq 1 at the measured speed), J: divided by the
    /// distance, the distance-weighted mean of the model energy.
    pub model: f64,
}

impl EnergyTotals {
    /// Zeroes every integral (for example to measure the last seconds only).
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// Adds one step of `model.params().dt` to the integrals: muscle viscosity at the hip
    /// and leg-angle rates (stance legs from the joint rates `J_i qdot`, swing legs from
    /// their angle rate `swing_rate`, rad/s, and the trunk's pitch rate), the mechanical
    /// work of the active legs, the basal term and eq (1), in the gait of duty factor
    /// `beta` in force during the step; `obs` is the observation at the step's start and
    /// `dx` (m) the forward distance it covered.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub fn accumulate(
        &mut self,
        model: &crate::Model,
        beta: f64,
        obs: &crate::Observation,
        cmd: &crate::Command,
        tel: &crate::Telemetry,
        swing_rate: &[f64; crate::NUM_LEGS],
        dx: f64,
    ) {
        let p = model.params();
        let dt = p.dt;
        let b = p.energy.viscosity;
        let psi_rate = obs.velocity[2];
        for i in 0..crate::NUM_LEGS {
            let (hip, theta) = if obs.legs[i].contact {
                (tel.joint_rate[i][0], tel.joint_rate[i][2])
            } else {
                (swing_rate[i] + psi_rate, swing_rate[i])
            };
            self.muscle_hip += b * hip * hip * dt;
            self.muscle_theta += b * theta * theta * dt;
            if tel.active[i] {
                let (t, r) = (&cmd.tau[i], &tel.joint_rate[i]);
                self.mechanical +=
                    (libm::fabs(t[0] * r[0]) + libm::fabs(t[1] * r[1]) + libm::fabs(t[2] * r[2]))
                        * dt;
            }
        }
        let r = rho(beta);
        let v = obs.velocity[0];
        let k = model.energy();
        self.basal += k.k2 / r * dt;
        self.model += (k.k1 * r * v * v + k.k2 / r) * dt;
        self.distance += dx;
        self.steps = self.steps.saturating_add(1);
        self.time = self.steps as f64 * dt;
    }

    /// The integrals gathered since `start` (an earlier copy of the same totals): every
    /// integral minus its value then, and the time as the steps since then times `dt` (s),
    /// on the one clock of `Data::time`.
    pub fn since(&self, start: &EnergyTotals, dt: f64) -> EnergyTotals {
        let steps = self.steps.saturating_sub(start.steps);
        EnergyTotals {
            distance: self.distance - start.distance,
            steps,
            time: steps as f64 * dt,
            muscle_hip: self.muscle_hip - start.muscle_hip,
            muscle_theta: self.muscle_theta - start.muscle_theta,
            basal: self.basal - start.basal,
            mechanical: self.mechanical - start.mechanical,
            model: self.model - start.model,
        }
    }

    fn per_distance(&self, x: f64) -> f64 {
        if self.distance > 0.0 {
            x / self.distance
        } else {
            f64::NAN
        }
    }

    /// Measured muscle energy per distance at the hip joint rate, J/m (NaN with no distance).
    pub fn muscle_hip_per_distance(&self) -> f64 {
        self.per_distance(self.muscle_hip)
    }

    /// Measured muscle energy per distance at the absolute leg rate, J/m.
    pub fn muscle_theta_per_distance(&self) -> f64 {
        self.per_distance(self.muscle_theta)
    }

    /// Basal energy per distance, J/m (compare with eq 14).
    pub fn basal_per_distance(&self) -> f64 {
        self.per_distance(self.basal)
    }

    /// Distance-weighted mean of eq (1) at the measured speed, J/m.
    pub fn model_per_distance(&self) -> f64 {
        self.per_distance(self.model)
    }

    /// Mechanical cost of transport: work / (m g distance), dimensionless.
    pub fn cost_of_transport(&self, mass: f64, gravity: f64) -> f64 {
        self.per_distance(self.mechanical) / (mass * gravity)
    }

    /// Mean forward speed, m/s (NaN with no time).
    pub fn mean_speed(&self) -> f64 {
        if self.time > 0.0 {
            self.distance / self.time
        } else {
            f64::NAN
        }
    }
}
