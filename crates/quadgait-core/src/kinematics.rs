//! Leg kinematics of appendix A in the sign convention of docs/MODEL.md section 1.
//!
//! World X forward, Y up. Trunk pose `q = [X, Y, psi]`, psi from the downward vertical,
//! counter-clockwise positive (pi/2 = horizontal). Hip `H_i = (X + l_i sin psi,
//! Y - l_i cos psi)`. Leg angle theta from the downward vertical, positive when the foot is
//! behind the hip: foot `P_i = H_i + r_i (-sin theta, -cos theta)`.
//!
//! Joint coordinates, in actuator order (hip, knee, ankle): `q_h = theta + psi`,
//! `q_k = r`, `q_a = theta`.

use nalgebra::{Matrix3, Vector3};

/// `(sin psi, cos psi)` of a trunk attitude near the horizontal psi = pi/2, evaluated as
/// `(cos u, -sin u)` with `u = psi - pi/2` so that libm takes its small-argument path
/// (no argument reduction).
#[inline]
pub fn attitude_sin_cos(psi: f64) -> (f64, f64) {
    let (s, c) = libm::sincos(psi - core::f64::consts::FRAC_PI_2);
    (c, -s)
}

/// Leg angle theta (rad, from the downward vertical, positive with the foot behind the
/// hip) of a leg whose hip is `dx` ahead of and `dy` above its foot (m): `atan2(dx, dy)`.
/// With the hip above the ground (`dy > 0`) libm's `atan2(dx, dy)` is `atan(dx / dy)` bit
/// for bit (it evaluates `atan(|dx / dy|)` and restores the sign, as `atan` does), so that
/// is what is evaluated: `atan2`'s special cases cost about 40 instructions a stance leg.
#[inline]
pub fn leg_angle(dx: f64, dy: f64) -> f64 {
    if dy > 0.0 {
        libm::atan(dx / dy)
    } else {
        libm::atan2(dx, dy)
    }
}

/// Hip position `(x, y)`, m, of a leg with offset `l` (m) on a trunk at `(x, y, psi)`.
#[inline]
pub fn hip_position(q: &[f64; 3], l: f64) -> [f64; 2] {
    let (s, c) = attitude_sin_cos(q[2]);
    hip_position_with(q, l, s, c)
}

/// As [`hip_position`] with `(sin psi, cos psi)` already known.
#[inline]
pub fn hip_position_with(q: &[f64; 3], l: f64, sin_psi: f64, cos_psi: f64) -> [f64; 2] {
    [q[0] + l * sin_psi, q[1] - l * cos_psi]
}

/// Trigonometry of one leg against the trunk, enough to build its Jacobian without more
/// transcendental calls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegFrame {
    /// Leg length r, m.
    pub length: f64,
    /// sin(theta).
    pub sin_theta: f64,
    /// cos(theta).
    pub cos_theta: f64,
    /// sin(psi + theta).
    pub sin_sum: f64,
    /// cos(psi + theta).
    pub cos_sum: f64,
    /// Hip offset l, m.
    pub offset: f64,
}

impl LegFrame {
    /// From the leg angle theta (rad), length r (m), the trunk's `(sin psi, cos psi)` and
    /// the hip offset l (m).
    #[inline]
    pub fn new(theta: f64, length: f64, sin_psi: f64, cos_psi: f64, offset: f64) -> Self {
        let (st, ct) = libm::sincos(theta);
        Self::from_sin_cos(st, ct, length, sin_psi, cos_psi, offset)
    }

    /// As [`LegFrame::new`] from `sin(theta)` and `cos(theta)`.
    #[inline]
    pub fn from_sin_cos(
        st: f64,
        ct: f64,
        length: f64,
        sin_psi: f64,
        cos_psi: f64,
        offset: f64,
    ) -> Self {
        Self {
            length,
            sin_theta: st,
            cos_theta: ct,
            sin_sum: sin_psi * ct + cos_psi * st,
            cos_sum: cos_psi * ct - sin_psi * st,
            offset,
        }
    }

    /// Leg Jacobian `J_i`: joint rates `[q_h', q_k', q_a'] = J_i [X', Y', psi']` for a leg
    /// whose foot is fixed on the ground. Rows in actuator order (hip, knee, ankle):
    /// - hip:   `[cos th / r, -sin th / r, l cos(psi + th) / r + 1]`
    /// - knee:  `[sin th, cos th, l sin(psi + th)]`
    /// - ankle: `[cos th / r, -sin th / r, l cos(psi + th) / r]`
    #[inline]
    pub fn jacobian(&self) -> Matrix3<f64> {
        let inv_r = 1.0 / self.length;
        let a = self.cos_theta * inv_r;
        let b = -self.sin_theta * inv_r;
        let c = self.offset * self.cos_sum * inv_r;
        Matrix3::new(
            a,
            b,
            c + 1.0, //
            self.sin_theta,
            self.cos_theta,
            self.offset * self.sin_sum, //
            a,
            b,
            c,
        )
    }
}

/// The force `(F_X, F_Y)`, N, that a massless stance leg with actuator efforts
/// `tau = [T_h, T_k, T_a]` puts on the trunk: the first two rows of `J_i^T tau`. It equals
/// the ground reaction on the foot.
#[inline]
pub fn leg_force(jacobian: &Matrix3<f64>, tau: &Vector3<f64>) -> [f64; 2] {
    let w = jacobian.tr_mul(tau);
    [w[0], w[1]]
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::leg_angle;
    use rand::{rngs::SmallRng, Rng, SeedableRng};
    use std::vec;

    /// The claim `leg_angle` rests on, checked against libm's atan2 itself: the same bits
    /// for every dy > 0, over the magnitudes a leg can have and far beyond (ratios from
    /// 1e-300 to 1e300, both signs of dx, zeros, the x = 1 special case), and for dy <= 0.
    #[test]
    fn leg_angle_is_libm_atan2_bit_for_bit() {
        let mut rng = SmallRng::seed_from_u64(12);
        let mut cases = vec![
            (0.0, 1.0),
            (-0.0, 1.0),
            (0.3, 1.0),
            (-0.3, 1.0),
            (1.0, 1e-300),
            (1e300, 1e-10),
            (1e-300, 1e300),
            (0.5, 0.0),
            (0.5, -0.2),
            (-0.5, -0.2),
            (f64::NAN, 1.0),
            (1.0, f64::NAN),
            (f64::INFINITY, 1.0),
            (1.0, f64::INFINITY),
        ];
        for _ in 0..200_000 {
            let e: i32 = rng.random_range(-30..30);
            let dx = rng.random_range(-1.0..1.0) * 10f64.powi(e);
            let dy = rng.random_range(1e-9..3.0);
            cases.push((dx, dy));
            // Leg-like: |theta| < pi/2, r about 1 m.
            let th: f64 = rng.random_range(-1.5..1.5);
            cases.push((libm::sin(th), libm::cos(th) * rng.random_range(0.1..2.0)));
        }
        for (dx, dy) in cases {
            let (a, b) = (leg_angle(dx, dy), libm::atan2(dx, dy));
            assert!(
                a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                "atan2({dx:e}, {dy:e}) = {b:e}, leg_angle gave {a:e}"
            );
        }
    }
}
