//! The binding four-leg case of the contact-aware distribution, shared by the criterion
//! bench (`benches/step.rs`) and the instruction-count example
//! (`examples/contact_qp_cost.rs`), so that both measure the same call.

use nalgebra::{Matrix3, Vector3};
use quadgait_core::contact_qp::ContactLimits;
use quadgait_core::kinematics::{attitude_sin_cos, LegFrame};

/// Four feet down under a trunk pitched 1.65 rad and pushed forward, up and round
/// (`rhs`, N, N, N m), friction 0.8 and a 0.15 m foot: friction and foot limits bind (four
/// active-set iterations). Returns the legs' Jacobians, the wrench and the limits.
pub fn binding_four_legs() -> ([Matrix3<f64>; 4], Vector3<f64>, ContactLimits) {
    let (s, c) = attitude_sin_cos(1.65);
    let offsets = [0.6, 0.6, -0.6, -0.6];
    let feet_dx = [0.3, -0.1, 0.25, -0.3];
    let jac = core::array::from_fn(|i| {
        let dy = 1.2 - offsets[i] * c;
        let dx: f64 = feet_dx[i];
        LegFrame::new(dx.atan2(dy), dx.hypot(dy), s, c, offsets[i]).jacobian()
    });
    let rhs = Vector3::new(2500.0, 5500.0, 1800.0);
    let limits = ContactLimits {
        min_vertical_force: 0.0,
        friction: Some(0.8),
        half_foot: Some(0.075),
        moment_scale: 0.6,
    };
    (jac, rhs, limits)
}
