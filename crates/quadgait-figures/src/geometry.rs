//! The side view of the body at one instant, from the trunk pose and the leg angles and
//! lengths of a trace row, in the sign convention of docs/MODEL.md section 1: world X
//! forward, Y up, the ground at Y = 0; trunk pose `[X, Y, psi]` with psi from the downward
//! vertical (pi/2 = level); hip `H_i = (X + l_i sin psi, Y - l_i cos psi)`; leg angle
//! theta from the downward vertical, positive with the foot behind the hip, so that the
//! foot is `P_i = H_i + r_i (-sin theta_i, -cos theta_i)`.
//!
//! The animation ([`crate::animate`]) draws exactly these points: the page only
//! interpolates between them.

use quadgait_core::NUM_LEGS;

/// A point of the sagittal plane, m: `(X forward, Y up)`.
pub type Point = (f64, f64);

/// Hip of a leg at offset `l` along the trunk axis (l > 0 fore, l < 0 hind) of a trunk at
/// `(x, y)` with attitude `psi`: `(X + l sin psi, Y - l cos psi)`.
pub fn hip(x: f64, y: f64, psi: f64, l: f64) -> Point {
    (x + l * psi.sin(), y - l * psi.cos())
}

/// Foot of a leg of length `r` at angle `theta` hanging from `hip`:
/// `H + r (-sin theta, -cos theta)`.
pub fn foot(hip: Point, theta: f64, r: f64) -> Point {
    (hip.0 - r * theta.sin(), hip.1 - r * theta.cos())
}

/// The body at one instant: trunk ends, hips and feet, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// The trunk's centre of mass `(X, Y)`.
    pub trunk: Point,
    /// The trunk's tail and head: the trunk axis extended `overhang` m beyond the
    /// hindmost and foremost hips.
    pub ends: [Point; 2],
    /// Hips of LF, RF, LH, RH.
    pub hips: [Point; NUM_LEGS],
    /// Feet of LF, RF, LH, RH.
    pub feet: [Point; NUM_LEGS],
}

/// How far the drawn trunk reaches beyond the hips, m.
pub const OVERHANG: f64 = 0.2;

/// The pose of a trunk at `(x, y, psi)` with legs at offsets `hip_offset` (m), angles
/// `theta` (rad) and lengths `length` (m), LF, RF, LH, RH.
pub fn pose(
    x: f64,
    y: f64,
    psi: f64,
    hip_offset: &[f64; NUM_LEGS],
    theta: &[f64; NUM_LEGS],
    length: &[f64; NUM_LEGS],
) -> Pose {
    let hips: [Point; NUM_LEGS] = core::array::from_fn(|i| hip(x, y, psi, hip_offset[i]));
    let feet: [Point; NUM_LEGS] = core::array::from_fn(|i| foot(hips[i], theta[i], length[i]));
    let fore = hip_offset.iter().copied().fold(0.0_f64, f64::max) + OVERHANG;
    let hind = hip_offset.iter().copied().fold(0.0_f64, f64::min) - OVERHANG;
    Pose {
        trunk: (x, y),
        ends: [hip(x, y, psi, hind), hip(x, y, psi, fore)],
        hips,
        feet,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn a_level_trunk_puts_the_fore_hips_ahead_and_the_hind_hips_behind_at_its_height() {
        // psi = pi/2: the head points along +X (docs/MODEL.md section 1).
        let h = hip(10.0, 1.2, FRAC_PI_2, 0.6);
        assert!(
            (h.0 - 10.6).abs() < 1e-15 && (h.1 - 1.2).abs() < 1e-15,
            "{h:?}"
        );
        let h = hip(10.0, 1.2, FRAC_PI_2, -0.6);
        assert!(
            (h.0 - 9.4).abs() < 1e-15 && (h.1 - 1.2).abs() < 1e-15,
            "{h:?}"
        );
    }

    #[test]
    fn a_raised_head_lifts_the_fore_hips() {
        // psi > pi/2 raises the head: the fore hip above the centre, the hind one below.
        let psi = FRAC_PI_2 + 0.1;
        let fore = hip(0.0, 1.0, psi, 0.6);
        let hind = hip(0.0, 1.0, psi, -0.6);
        assert!(fore.1 > 1.0 && hind.1 < 1.0);
        assert!((fore.1 - 1.0 - 0.6 * 0.1_f64.sin()).abs() < 1e-15);
    }

    #[test]
    fn a_positive_leg_angle_puts_the_foot_behind_and_below_the_hip() {
        let f = foot((5.0, 1.2), 0.3, 1.2);
        assert!(f.0 < 5.0, "positive theta: the foot behind the hip, {f:?}");
        assert!((f.0 - (5.0 - 1.2 * 0.3_f64.sin())).abs() < 1e-15);
        assert!((f.1 - (1.2 - 1.2 * 0.3_f64.cos())).abs() < 1e-15);
        let f = foot((5.0, 1.2), -0.3, 1.2);
        assert!(f.0 > 5.0, "negative theta: the foot ahead, {f:?}");
        // theta = 0: straight down, a leg of the hip's height touches the ground.
        let f = foot((5.0, 1.2), 0.0, 1.2);
        assert_eq!(f, (5.0, 0.0));
    }

    #[test]
    fn the_trunk_ends_lie_beyond_the_hips_on_the_trunk_axis() {
        let p = pose(
            0.0,
            1.2,
            FRAC_PI_2,
            &[0.6, 0.6, -0.6, -0.6],
            &[0.0; 4],
            &[1.2; 4],
        );
        assert!((p.ends[0].0 + 0.8).abs() < 1e-12 && (p.ends[1].0 - 0.8).abs() < 1e-12);
        assert!(p.feet.iter().all(|f| f.1.abs() < 1e-12));
    }
}
