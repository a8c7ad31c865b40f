//! The central pattern generator (section 4.1): four phase oscillators whose phase
//! differences are steered by the potential (17), and the hip targets (20), (21).
//!
//! - Targets: `dD1/dt = kD sin((beta - beta0) pi) cos(D1 - pi/2)`,
//!   `dD2/dt = -kD sin(D2 - 2 pi beta)`. D1 settles at pi (beta > beta0) or 0 (beta < beta0);
//!   D2 at 2 pi beta.
//! - Desired offsets relative to LF: `c = [0, D1, -D2, D1 - D2]`.
//! - Oscillators: `dphi_i/dt = omega + Kc sum_j sin(phi_j - phi_i - (c_j - c_i))` over the
//!   ladder graph LF-RF, LH-RH, LF-LH, RF-RH (plus the diagonals on request), with
//!   `omega = 2 pi (1 - beta) / T_sw`.
//! - Stance while `phi` is in `[0, pi beta]` or `[(2 - beta) pi, 2 pi)`.

use crate::{LF, LH, NUM_LEGS, RF, RH};
use core::f64::consts::{PI, TAU};

/// Oscillator phases and phase-difference targets.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CpgState {
    /// Phase of each leg's oscillator, rad, in [0, 2 pi). Legs LF, RF, LH, RH.
    pub phase: [f64; NUM_LEGS],
    /// Target D1 (right minus left), rad, in [0, 2 pi).
    pub d1: f64,
    /// Target D2 (fore minus ipsilateral hind), rad, in [0, 2 pi).
    pub d2: f64,
}

impl CpgState {
    /// Locked at the potential's minimum for duty factor `beta` (the steady gait), LF at
    /// phase `lf_phase` (rad).
    pub fn locked(beta: f64, beta0: f64, lf_phase: f64) -> Self {
        let (d1, d2) = target_minimum(beta, beta0);
        let c = offsets(d1, d2);
        let mut phase = [0.0; NUM_LEGS];
        for i in 0..NUM_LEGS {
            phase[i] = wrap(lf_phase + c[i]);
        }
        Self { phase, d1, d2 }
    }

    /// The phase differences actually realised, `(D1, D2)` in [0, 2 pi), measured on the
    /// left legs: `phi_RF - phi_LF` and `phi_LF - phi_LH`.
    pub fn realised_differences(&self) -> (f64, f64) {
        (
            wrap(self.phase[RF] - self.phase[LF]),
            wrap(self.phase[LF] - self.phase[LH]),
        )
    }

    /// Largest deviation, rad, of any coupled pair from its desired offset: 0 when locked.
    pub fn locking_error(&self, diagonals: bool) -> f64 {
        let c = offsets(self.d1, self.d2);
        let mut worst = 0.0_f64;
        for &(i, j) in edges(diagonals) {
            let e = wrap_signed(self.phase[j] - self.phase[i] - (c[j] - c[i]));
            worst = worst.max(libm::fabs(e));
        }
        worst
    }
}

/// The minimum `(D1, D2)` of the potential (17) for duty factor `beta`.
pub fn target_minimum(beta: f64, beta0: f64) -> (f64, f64) {
    let d1 = if beta > beta0 { PI } else { 0.0 };
    (d1, wrap(TAU * beta))
}

/// Potential (17), dimensionless: `-sin((beta - beta0) pi) sin(D1 - pi/2) - cos(D2 - 2 pi beta)`.
pub fn potential(d1: f64, d2: f64, beta: f64, beta0: f64) -> f64 {
    -libm::sin((beta - beta0) * PI) * libm::sin(d1 - PI / 2.0) - libm::cos(d2 - TAU * beta)
}

/// Desired offsets relative to LF, rad: `[0, D1, -D2, D1 - D2]`.
#[inline]
pub fn offsets(d1: f64, d2: f64) -> [f64; NUM_LEGS] {
    [0.0, d1, -d2, d1 - d2]
}

const LADDER_EDGES: [(usize, usize); 4] = [(LF, RF), (LH, RH), (LF, LH), (RF, RH)];
const ALL_EDGES: [(usize, usize); 6] = [(LF, RF), (LH, RH), (LF, LH), (RF, RH), (LF, RH), (RF, LH)];

/// The coupling graph: Fig. 7's ladder, or the ladder plus the diagonals.
#[inline]
pub fn edges(diagonals: bool) -> &'static [(usize, usize)] {
    if diagonals {
        &ALL_EDGES
    } else {
        &LADDER_EDGES
    }
}

/// Oscillator frequency omega = 2 pi (1 - beta) / T_sw, rad/s.
#[inline]
pub fn frequency(beta: f64, swing_time: f64) -> f64 {
    TAU * (1.0 - beta) / swing_time
}

/// Gait period T = T_sw / (1 - beta), s.
#[inline]
pub fn period(beta: f64, swing_time: f64) -> f64 {
    swing_time / (1.0 - beta)
}

/// Constants of one gait that the step reuses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaitConstants {
    /// Duty factor.
    pub beta: f64,
    /// omega, rad/s.
    pub omega: f64,
    /// Period T, s.
    pub period: f64,
    /// kD sin((beta - beta0) pi), 1/s: the D1 gain.
    pub d1_gain: f64,
    /// 2 pi beta, rad: the D2 minimum.
    pub d2_target: f64,
    /// Phase of lift-off, pi beta, rad.
    pub lift_off: f64,
    /// Phase of touch-down, (2 - beta) pi, rad.
    pub touch_down: f64,
}

impl GaitConstants {
    /// Constants of the gait with duty factor `beta`.
    pub fn new(beta: f64, swing_time: f64, k_d: f64, beta0: f64) -> Self {
        Self {
            beta,
            omega: frequency(beta, swing_time),
            period: period(beta, swing_time),
            d1_gain: k_d * libm::sin((beta - beta0) * PI),
            d2_target: TAU * beta,
            lift_off: PI * beta,
            touch_down: (2.0 - beta) * PI,
        }
    }

    /// Whether phase `phi` (rad, in [0, 2 pi)) is in the stance set.
    #[inline]
    pub fn in_stance(&self, phi: f64) -> bool {
        phi <= self.lift_off || phi >= self.touch_down
    }
}

/// Advances phases and targets by `dt` (s), explicit Euler, all from the values at the
/// start of the step. `k_d` is the target time scale (1/s).
pub fn advance(
    state: &mut CpgState,
    g: &GaitConstants,
    coupling_gain: f64,
    diagonals: bool,
    k_d: f64,
    dt: f64,
) {
    let c = offsets(state.d1, state.d2);
    let mut rate = [g.omega; NUM_LEGS];
    for &(i, j) in edges(diagonals) {
        let s = coupling_gain * libm::sin(state.phase[j] - state.phase[i] - (c[j] - c[i]));
        rate[i] += s;
        rate[j] -= s;
    }
    for i in 0..NUM_LEGS {
        state.phase[i] = wrap(state.phase[i] + rate[i] * dt);
    }
    // cos(D1 - pi/2) = sin(D1).
    let d1_rate = g.d1_gain * sin_target(state.d1);
    let d2_rate = -k_d * libm::sin(state.d2 - g.d2_target);
    state.d1 = wrap(state.d1 + d1_rate * dt);
    state.d2 = wrap(state.d2 + d2_rate * dt);
}

/// libm's `sin(pi)` (the f64 nearest pi is 1.2246e-16 short of it), bit for bit: a test
/// holds it to `libm::sin(PI)`.
const SIN_PI: f64 = 1.2246467991473532e-16;

/// `libm::sin(d1)`, bit for bit, with D1's fixed point pi (where it sits in every steady
/// gait with `beta > beta0`) answered without libm's argument reduction near pi (about
/// 110 instructions a step, the most costly sine of the step).
#[inline]
fn sin_target(d1: f64) -> f64 {
    if d1 == PI {
        SIN_PI
    } else {
        libm::sin(d1)
    }
}

/// At a switch to the gait `g`: a target closer than `d_kick` to a fixed point that is
/// unstable for the new gait is moved by `+d_kick`, else its zero gradient would hold it
/// there for ever (docs/MODEL.md section 4).
pub fn kick_unstable(state: &mut CpgState, g: &GaitConstants, d_kick: f64) {
    // D1 fixed points 0 and pi; the one not selected by sign(d1_gain) is unstable.
    let unstable_d1 = if g.d1_gain > 0.0 { 0.0 } else { PI };
    if libm::fabs(wrap_signed(state.d1 - unstable_d1)) < d_kick {
        state.d1 = wrap(state.d1 + d_kick);
    }
    let unstable_d2 = g.d2_target + PI;
    if libm::fabs(wrap_signed(state.d2 - unstable_d2)) < d_kick {
        state.d2 = wrap(state.d2 + d_kick);
    }
}

/// Hip-angle target of one leg, rad: eq (20) in stance (a reference), eq (21) in swing.
///
/// `slope = Xdot_d T / (2 pi h_i)` (rad^-1) and `amplitude = atan(Xdot_d beta T / (2 h_i))`
/// (rad), with `h_i = Y_d - l_i cos psi_d`; see [`TargetConstants`].
#[inline]
pub fn hip_target(phi: f64, g: &GaitConstants, t: &TargetConstants) -> f64 {
    if phi <= g.lift_off {
        libm::atan(t.slope * phi)
    } else if phi >= g.touch_down {
        libm::atan(t.slope * (phi - TAU))
    } else {
        -(phi - PI) / ((1.0 - g.beta) * PI) * t.amplitude
    }
}

/// Per-leg factors of the hip targets for one speed and gait.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TargetConstants {
    /// `Xdot_d T / (2 pi h_i)`, 1/rad.
    pub slope: f64,
    /// `atan(Xdot_d beta T / (2 h_i))`, rad: the stance amplitude A at lift-off.
    pub amplitude: f64,
}

impl TargetConstants {
    /// For commanded speed `speed` (m/s), gait `g`, nominal hip height `h` (m).
    #[inline]
    pub fn new(speed: f64, g: &GaitConstants, h: f64) -> Self {
        let slope = speed * g.period / (TAU * h);
        Self {
            slope,
            amplitude: libm::atan(slope * g.lift_off),
        }
    }
}

/// `x` wrapped to [0, 2 pi).
#[inline]
pub fn wrap(x: f64) -> f64 {
    // `x - TAU floor(x / TAU)`, with the floor taken by comparisons for the quotients of
    // a phase one step past either end (the CPG's case): the same bits as the general
    // form, which is kept for the rest (the libm floor call cost about 13 instructions,
    // six times a step).
    let q = x / TAU;
    let y = if (0.0..1.0).contains(&q) {
        x + 0.0 // -0 to +0, as x - TAU * 0
    } else if (1.0..2.0).contains(&q) {
        x - TAU
    } else if (-1.0..0.0).contains(&q) {
        x + TAU
    } else {
        x - TAU * libm::floor(q)
    };
    // Rounding can give exactly 2 pi for tiny negative x.
    if y >= TAU {
        0.0
    } else {
        y
    }
}

/// `x` wrapped to [-pi, pi).
#[inline]
pub fn wrap_signed(x: f64) -> f64 {
    wrap(x + PI) - PI
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::wrap;
    use core::f64::consts::TAU;
    use rand::{rngs::SmallRng, Rng, SeedableRng};
    use std::vec;

    /// The general form `wrap` had before its comparisons took the floor's place.
    fn wrap_by_floor(x: f64) -> f64 {
        let y = x - TAU * libm::floor(x / TAU);
        if y >= TAU {
            0.0
        } else {
            y
        }
    }

    /// `sin_target` is libm's sine everywhere: its constant at pi, and around pi, 0 and -0
    /// libm's own result.
    #[test]
    fn the_sine_at_the_d1_fixed_point_is_libms() {
        assert_eq!(
            super::SIN_PI.to_bits(),
            libm::sin(core::f64::consts::PI).to_bits()
        );
        for d1 in [
            0.0,
            -0.0,
            1.0,
            3.0,
            3.2,
            6.0,
            f64::from_bits(core::f64::consts::PI.to_bits() + 1),
        ] {
            assert_eq!(
                super::sin_target(d1).to_bits(),
                libm::sin(d1).to_bits(),
                "{d1}"
            );
        }
        assert_eq!(
            super::sin_target(core::f64::consts::PI).to_bits(),
            libm::sin(core::f64::consts::PI).to_bits()
        );
    }

    /// `wrap` gives the bits of the floor form everywhere: around 0, 2 pi and -2 pi to the
    /// ulp (where x / TAU rounds to a whole number), for -0, far from the CPG's range, and
    /// for non-finite values.
    #[test]
    fn wrap_matches_the_floor_form_bit_for_bit() {
        let mut cases = vec![
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            -f64::INFINITY,
            1e300,
            -1e300,
        ];
        for centre in [0.0, TAU, -TAU, 2.0 * TAU, -2.0 * TAU, 3.0 * TAU] {
            let (mut up, mut down) = (centre, centre);
            for _ in 0..64 {
                cases.extend([up, down]);
                up = up.next_up();
                down = down.next_down();
            }
        }
        let mut rng = SmallRng::seed_from_u64(7);
        for _ in 0..200_000 {
            cases.push(rng.random_range(-3.0 * TAU..4.0 * TAU));
            cases.push(rng.random_range(-1e-12..1e-12));
        }
        for x in cases {
            let (a, b) = (wrap(x), wrap_by_floor(x));
            assert!(
                a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                "wrap({x:e}) = {a:e}, the floor form gives {b:e}"
            );
        }
    }
}
