//! The contact-aware force distribution (`control.distribution = "contact_qp"`): the
//! stance efforts whose wrench comes closest to the PD wrench among those a real foot can
//! deliver, by one quadratic program a step ([`crate::qp`]).
//!
//! Variables: the efforts `tau_i = [T_h, T_k, T_a]` of each stance leg (`[T_h, T_k]`
//! without ankle torque, `T_a = 0`), at most 12. Objective:
//! `|S (sum_i J_i^T tau_i - w)|^2 + eps |tau|^2`, with `w` the PD wrench plus gravity
//! compensation, `S = diag(1, 1, 1/l)` (the moment over the largest hip offset l, so that
//! newtons and newton-metres weigh alike) and `eps` = [`REGULARISATION`] times the
//! largest diagonal entry of the fit term: when the wrench can be produced the solution is
//! the paper's minimum-norm one to about `eps`. Constraints, per stance leg, on its ground
//! force `(F_X, F_Y)` (the first two components of `J_i^T tau_i`):
//! - `F_Y >= control.min_vertical_force`;
//! - with `body.friction = mu`: `|F_X| <= mu F_Y`;
//! - with ankle torque and `body.foot_length = L`: `|T_a| <= F_Y L / 2`, the centre of
//!   pressure `-T_a / F_Y` (m ahead of the ankle) on a foot whose ankle is at its middle.
//!
//! The point `F_Y = f_min, F_X = 0, T_a = 0` satisfies every constraint of a leg, so the
//! program is always feasible; what it cannot produce is the shortfall `w - sum J^T tau`.

use crate::qp::{self, Problem, MAX_CONSTRAINTS, MAX_VARS};
use crate::trunk_control::LegEfforts;
use crate::NUM_LEGS;
use nalgebra::{Matrix3, Vector3};

/// The regularisation on the efforts, relative to the largest diagonal entry of the fit
/// term `J S^2 J^T`.
pub const REGULARISATION: f64 = 1e-9;

/// A stance leg whose vertical force comes out below this fraction of |w| carries nothing:
/// its efforts are set to zero (changing the wrench by less than that fraction, which the
/// shortfall reports), so that a friction ratio of two rounding errors never reads as a
/// slip.
pub const UNLOADED: f64 = 1e-6;

/// What bounds the stance forces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLimits {
    /// Least vertical force, N.
    pub min_vertical_force: f64,
    /// Friction coefficient mu, or None for no friction limit.
    pub friction: Option<f64>,
    /// Half the foot length, m (centre-of-pressure bound), or None for a pinned foot.
    pub half_foot: Option<f64>,
    /// Length scale of the moment in the fit, m.
    pub moment_scale: f64,
}

/// Which constraints bind at the solution, per leg (bits of [`ActiveConstraint`]).
pub type ActiveConstraints = [u8; NUM_LEGS];

/// The constraints of one leg, as bits of [`ActiveConstraints`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum ActiveConstraint {
    /// `F_Y = min_vertical_force`.
    MinVertical = 1,
    /// `F_X = mu F_Y` (pushing forward at the limit).
    FrictionForward = 2,
    /// `F_X = -mu F_Y` (braking at the limit).
    FrictionBackward = 4,
    /// Centre of pressure at the heel (`T_a = F_Y L / 2`).
    Heel = 8,
    /// Centre of pressure at the toe (`T_a = -F_Y L / 2`).
    Toe = 16,
}

/// The result of one contact-aware distribution.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct QpEfforts {
    /// Efforts, forces, the legs producing force and the wrench produced.
    pub efforts: LegEfforts,
    /// `w - sum J^T tau`: what the legs could not produce, N, N, N m.
    pub shortfall: [f64; 3],
    /// The binding constraints of each leg.
    pub active: ActiveConstraints,
    /// Active-set iterations of the solve.
    pub iterations: u32,
}

/// The minimiser of `|S (A x - w)|^2 + eps |x|^2` (A's columns in `a`, `s2` the squared
/// diagonal of S): `x = A^T S y` with `(S A A^T S + eps I) y = S w`, a 3 x 3 Cholesky
/// solve. None if that system is not positive definite (non-finite input).
fn free_minimum(
    a: &[[f64; 3]; MAX_VARS],
    n: usize,
    s2: &[f64; 3],
    rhs: &Vector3<f64>,
    eps: f64,
) -> Option<[f64; MAX_VARS]> {
    // M = S A A^T S + eps I (symmetric), z = S w; y = M^-1 z; x = A^T S y.
    let s = [libm::sqrt(s2[0]), libm::sqrt(s2[1]), libm::sqrt(s2[2])];
    let mut mm = Matrix3::zeros();
    for col in a.iter().take(n) {
        for r in 0..3 {
            for c in 0..3 {
                mm[(r, c)] += s[r] * col[r] * col[c] * s[c];
            }
        }
    }
    for d in 0..3 {
        mm[(d, d)] += eps;
    }
    let z = Vector3::new(s[0] * rhs[0], s[1] * rhs[1], s[2] * rhs[2]);
    let y = mm.cholesky()?.solve(&z);
    let mut x = [0.0; MAX_VARS];
    for (v, col) in a.iter().enumerate().take(n) {
        x[v] = col[0] * s[0] * y[0] + col[1] * s[1] * y[1] + col[2] * s[2] * y[2];
    }
    Some(x)
}

/// Shares `rhs` (N, N, N m) among the legs flagged in `candidate` with Jacobians `jac`
/// under `limits`; without `ankle_torque`, `T_a = 0`. If the solve fails (non-finite
/// input, or the iteration limit), no leg produces force and the shortfall is all of
/// `rhs`.
pub fn distribute_qp(
    jac: &[Matrix3<f64>; NUM_LEGS],
    candidate: [bool; NUM_LEGS],
    rhs: &Vector3<f64>,
    ankle_torque: bool,
    limits: &ContactLimits,
) -> QpEfforts {
    let per_leg = if ankle_torque { 3 } else { 2 };
    let mut legs = [0usize; NUM_LEGS];
    let mut k = 0;
    for (i, &c) in candidate.iter().enumerate() {
        if c {
            legs[k] = i;
            k += 1;
        }
    }
    let none = QpEfforts {
        shortfall: [rhs[0], rhs[1], rhs[2]],
        ..QpEfforts::default()
    };
    if k == 0 {
        return none;
    }
    let n = k * per_leg;
    // Column v of A (3 x n): the wrench of one unit of effort v, row j of J_i.
    let mut a = [[0.0; 3]; MAX_VARS];
    for (slot, &i) in legs[..k].iter().enumerate() {
        for j in 0..per_leg {
            let col = &mut a[slot * per_leg + j];
            for (c, v) in col.iter_mut().enumerate() {
                *v = jac[i][(j, c)];
            }
        }
    }
    let s2 = [1.0, 1.0, 1.0 / (limits.moment_scale * limits.moment_scale)];
    let mut p = Problem {
        n,
        ..Problem::default()
    };
    let mut largest: f64 = 0.0;
    for u in 0..n {
        for v in 0..n {
            let mut g = 0.0;
            for c in 0..3 {
                g += a[u][c] * s2[c] * a[v][c];
            }
            p.g[u][v] = g;
        }
        largest = largest.max(p.g[u][u]);
        let mut lin = 0.0;
        for c in 0..3 {
            lin -= a[u][c] * s2[c] * rhs[c];
        }
        p.a[u] = lin;
    }
    let eps = REGULARISATION * largest.max(f64::MIN_POSITIVE);
    for u in 0..n {
        p.g[u][u] += eps;
    }
    // Constraints c . x >= b, leg by leg (`kinds` remembers which).
    let mut kinds = [(0usize, ActiveConstraint::MinVertical); MAX_CONSTRAINTS];
    let mut m = 0;
    for slot in 0..k {
        let cols = slot * per_leg..(slot + 1) * per_leg;
        let mut fx = [0.0; MAX_VARS];
        let mut fy = [0.0; MAX_VARS];
        for v in cols.clone() {
            fx[v] = a[v][0];
            fy[v] = a[v][1];
        }
        p.c[m] = fy;
        p.b[m] = limits.min_vertical_force;
        kinds[m] = (slot, ActiveConstraint::MinVertical);
        m += 1;
        if let Some(mu) = limits.friction {
            for (sign, kind) in [
                (-1.0, ActiveConstraint::FrictionForward),
                (1.0, ActiveConstraint::FrictionBackward),
            ] {
                for v in cols.clone() {
                    p.c[m][v] = mu * fy[v] + sign * fx[v];
                }
                kinds[m] = (slot, kind);
                m += 1;
            }
        }
        if let (true, Some(h)) = (ankle_torque, limits.half_foot) {
            let ta = slot * per_leg + 2;
            for (sign, kind) in [(-1.0, ActiveConstraint::Heel), (1.0, ActiveConstraint::Toe)] {
                for v in cols.clone() {
                    p.c[m][v] = h * fy[v];
                }
                p.c[m][ta] += sign;
                kinds[m] = (slot, kind);
                m += 1;
            }
        }
    }
    p.m = m;
    // The regularised least-squares efforts without the limits, by the 3 x 3 system of
    // the push-through identity (B^T B + eps)^-1 B^T = B^T (B B^T + eps)^-1, B = S A:
    // when they keep every limit (most steps of a walk or trot) they are the program's
    // solution, found without the n x n factorisation.
    let x_free = free_minimum(&a, n, &s2, rhs, eps);
    let feasible = x_free.is_some_and(|x| {
        (0..m).all(|r| {
            let mut cx = 0.0;
            for v in 0..n {
                cx += p.c[r][v] * x[v];
            }
            cx >= p.b[r]
        })
    });
    let sol = match (feasible, x_free) {
        (true, Some(x)) => qp::Solution {
            x,
            u: [0.0; MAX_CONSTRAINTS],
            active: [false; MAX_CONSTRAINTS],
            iterations: 0,
        },
        _ => match qp::solve(&p) {
            Ok(sol) => sol,
            Err(_) => return none,
        },
    };
    let mut out = QpEfforts {
        iterations: sol.iterations,
        ..QpEfforts::default()
    };
    let mut total = Vector3::zeros();
    let unloaded = UNLOADED * rhs.norm();
    for (slot, &i) in legs[..k].iter().enumerate() {
        let mut tau = [0.0; 3];
        tau[..per_leg].copy_from_slice(&sol.x[slot * per_leg..(slot + 1) * per_leg]);
        let w = jac[i].tr_mul(&Vector3::from(tau));
        if w[1] < unloaded {
            continue;
        }
        total += w;
        out.efforts.tau[i] = tau;
        out.efforts.force[i] = [w[0], w[1]];
        out.efforts.active[i] = true;
    }
    for (j, &(slot, kind)) in kinds[..m].iter().enumerate() {
        if sol.active[j] {
            out.active[legs[slot]] |= kind as u8;
        }
    }
    out.efforts.wrench = [total[0], total[1], total[2]];
    out.shortfall = [rhs[0] - total[0], rhs[1] - total[1], rhs[2] - total[2]];
    out
}
