//! Trunk controller of appendix B: a PD wrench, distributed over the stance legs by the
//! minimum-norm solution of `sum_i J_i^T tau_i = F - G`, with unilateral contact.
//!
//! With ankle torque a stance leg's `J_i` is square, so `J_s^T` (3 x 3n) has full row rank
//! and `tau_i = J_i y`, `y = (sum_i J_i^T J_i)^{-1} (F - G)`. Without ankle torque the
//! ankle row is removed (`T_a = 0`) and the normal matrix can be singular (a bound's two
//! fore legs share one line of action): then `y = (sum_i J_i^T J_i)^+ (F - G)` with a
//! symmetric-eigen pseudo-inverse, which is still the minimum-norm least-squares solution
//! because `(J_s^T)^+ = J_s (J_s^T J_s)^+`.
//!
//! Unilateral contact (section 4.2) is an active set: a stance leg whose vertical force
//! `F_Yi` comes out negative is dropped (the most negative first) and the rest re-solved,
//! until every remaining `F_Yi >= 0` or no leg is left (then the trunk is ballistic).

use crate::params::Control;
use crate::NUM_LEGS;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// Relative tolerance on the eigenvalues of the normal matrix: below
/// `RANK_TOLERANCE * largest`, a direction counts as unreachable.
pub const RANK_TOLERANCE: f64 = 1e-10;

/// PD wrench `F = [f_X, f_Y, f_psi]` (N, N, N m) of eqs (B.1)-(B.3) for a trunk at
/// `q = [X, Y, psi]` moving at `qd`, commanded forward speed `speed` (m/s).
#[inline]
pub fn pd_wrench(c: &Control, q: &[f64; 3], qd: &[f64; 3], speed: f64) -> Vector3<f64> {
    Vector3::new(
        c.b_x * (speed - qd[0]),
        -c.b_y * qd[1] + c.k_y * (c.height - q[1]),
        -c.b_psi * qd[2] + c.k_psi * (c.pitch - q[2]),
    )
}

/// Efforts and forces of the stance legs after the active-set solve.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct LegEfforts {
    /// Per leg `[T_h, T_k, T_a]`: N m, N, N m. Zero for legs not producing force.
    pub tau: [[f64; 3]; NUM_LEGS],
    /// Per leg the force `[F_X, F_Y]` on the trunk (= ground reaction), N.
    pub force: [[f64; 2]; NUM_LEGS],
    /// Per leg: in contact and producing force (kept by the active set).
    pub active: [bool; NUM_LEGS],
    /// The wrench the legs actually produce, `sum_i J_i^T tau_i`: N, N, N m.
    pub wrench: [f64; 3],
}

/// Solves for the minimum-norm leg efforts producing `rhs = F - G` with the legs flagged
/// in `candidate` (the stance legs), their Jacobians `jac`, and the unilateral active set.
/// Without `ankle_torque` the ankle rows are dropped (`T_a = 0`).
pub fn distribute(
    jac: &[Matrix3<f64>; NUM_LEGS],
    candidate: [bool; NUM_LEGS],
    rhs: &Vector3<f64>,
    ankle_torque: bool,
) -> LegEfforts {
    // Without ankle torque the ankle rows are zeroed in a copy; with it (the paper's
    // case) the Jacobians are used in place (the copy cost about 50 instructions a step).
    let zeroed;
    let j = if ankle_torque {
        jac
    } else {
        let mut z = *jac;
        for m in z.iter_mut() {
            m.row_mut(2).fill(0.0);
        }
        zeroed = z;
        &zeroed
    };
    let mut active = candidate;
    // At most NUM_LEGS drops; each pass removes one leg or ends.
    for _ in 0..=NUM_LEGS {
        if !active.iter().any(|&a| a) {
            break;
        }
        let mut normal = Matrix3::zeros();
        for i in 0..NUM_LEGS {
            if active[i] {
                normal += j[i].tr_mul(&j[i]);
            }
        }
        let y = solve_normal(&normal, rhs);
        let mut out = LegEfforts {
            active,
            ..LegEfforts::default()
        };
        let mut worst: Option<(usize, f64)> = None;
        let mut total = Vector3::zeros();
        for i in 0..NUM_LEGS {
            if !active[i] {
                continue;
            }
            let tau = j[i] * y;
            let w = j[i].tr_mul(&tau);
            total += w;
            out.tau[i] = [tau[0], tau[1], tau[2]];
            out.force[i] = [w[0], w[1]];
            if w[1] < 0.0 && worst.is_none_or(|(_, f)| w[1] < f) {
                worst = Some((i, w[1]));
            }
        }
        match worst {
            Some((i, _)) => active[i] = false,
            None => {
                out.wrench = [total[0], total[1], total[2]];
                return out;
            }
        }
    }
    LegEfforts::default()
}

/// `y = N^{-1} rhs` for the symmetric positive semi-definite normal matrix `N`: by the
/// closed-form (adjugate) inverse when it is well conditioned, else by its eigen
/// pseudo-inverse. Conditioning is judged by `det N / (N00 N11 N22)`, which is 1 for a
/// diagonal matrix and tends to 0 as `N` loses rank (Hadamard's inequality).
fn solve_normal(n: &Matrix3<f64>, rhs: &Vector3<f64>) -> Vector3<f64> {
    let c00 = n[(1, 1)] * n[(2, 2)] - n[(1, 2)] * n[(2, 1)];
    let c01 = n[(1, 2)] * n[(2, 0)] - n[(1, 0)] * n[(2, 2)];
    let c02 = n[(1, 0)] * n[(2, 1)] - n[(1, 1)] * n[(2, 0)];
    let det = n[(0, 0)] * c00 + n[(0, 1)] * c01 + n[(0, 2)] * c02;
    let diag = n[(0, 0)] * n[(1, 1)] * n[(2, 2)];
    if diag > 0.0 && det > WELL_CONDITIONED * diag {
        let c11 = n[(0, 0)] * n[(2, 2)] - n[(0, 2)] * n[(2, 0)];
        let c12 = n[(0, 1)] * n[(2, 0)] - n[(0, 0)] * n[(2, 1)];
        let c22 = n[(0, 0)] * n[(1, 1)] - n[(0, 1)] * n[(1, 0)];
        // N is symmetric, so its adjugate is too.
        let adj = Matrix3::new(c00, c01, c02, c01, c11, c12, c02, c12, c22);
        return adj * rhs / det;
    }
    pseudo_solve(n, rhs)
}

/// Bound on the symmetric eigen iterations (a 3x3 matrix converges in a handful).
const MAX_EIGEN_ITERATIONS: usize = 200;

/// Below this `det N / (N00 N11 N22)` the solve switches to the pseudo-inverse.
const WELL_CONDITIONED: f64 = 1e-8;

/// `N^+ rhs` by the symmetric eigen decomposition, dropping eigenvalues below
/// `RANK_TOLERANCE` times the largest.
///
/// Non-finite input gives zero (no force) rather than an endless eigen iteration; the
/// iteration itself is bounded.
pub fn pseudo_solve(normal: &Matrix3<f64>, rhs: &Vector3<f64>) -> Vector3<f64> {
    if !(normal.iter().all(|x| x.is_finite()) && rhs.iter().all(|x| x.is_finite())) {
        return Vector3::zeros();
    }
    let Some(eig) = SymmetricEigen::try_new(*normal, f64::EPSILON, MAX_EIGEN_ITERATIONS) else {
        return Vector3::zeros();
    };
    let largest = eig.eigenvalues.amax();
    let mut y = Vector3::zeros();
    if largest <= 0.0 {
        return y;
    }
    for k in 0..3 {
        let lambda = eig.eigenvalues[k];
        if lambda > RANK_TOLERANCE * largest {
            let v = eig.eigenvectors.column(k);
            y += v * (v.dot(rhs) / lambda);
        }
    }
    y
}
