//! The energy-based switching rule (section 5.2.1).
//!
//! With `E` from eq (1) and `Theta` from eq (15), both at the speed read (measured or
//! commanded) and the current duty factor:
//! - `E > E_sw` and `Theta > Theta0`: to the next faster gait (lower beta, the ladder
//!   index plus one: "up" in [`crate::Model::predicted_switch_speeds`]);
//! - `E > E_sw` and `Theta <= Theta0`: to the next slower gait (index - 1, "down");
//! - at the ends of the ladder, nothing. After a switch, no new switch for
//!   `dwell_cycles` periods of the new gait.
//!
//! See docs/MODEL.md section 8. `Theta > Theta0` is the same as `v > v0(beta)`, so the
//! rule leaves a gait upward at `v = x_up v0` and downward at `v = v0 / x_up`,
//! `x_up + 1/x_up = 2 ratio` (hysteresis).

use crate::gait::GaitIndex;
use crate::model::Model;

/// What the rule decided for one reading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Verdict {
    /// Eq (1) at the speed read, J/m.
    pub energy: f64,
    /// Eq (15) at the speed read, rad.
    pub amplitude: f64,
    /// The ladder index to move to, if the rule fires.
    pub next: Option<GaitIndex>,
}

/// Applies the rule for gait `gait` (ladder index) at speed `v` (m/s), ignoring dwell.
pub fn evaluate(model: &Model, gait: GaitIndex, v: f64) -> Verdict {
    let beta = model.gait(gait).beta;
    let energy = model.energy().energy(v, beta);
    let amplitude = model.energy().amplitude(v, beta);
    let mut next = None;
    if energy > model.switch_energy() {
        if amplitude > model.optimal_amplitude() {
            if gait.index() + 1 < model.num_gaits() {
                next = Some(gait.up());
            }
        } else if gait.index() > 0 {
            next = Some(gait.down());
        }
    }
    Verdict {
        energy,
        amplitude,
        next,
    }
}
