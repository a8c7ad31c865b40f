//! The contact-aware force distribution (`control.distribution = "contact_qp"`): the
//! stance efforts whose wrench comes closest to the PD wrench among those a real foot can
//! deliver, by one quadratic program a step.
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
//!
//! The solve uses the program's structure: the Hessian is `eps I + B^T B` with `B = S A`
//! of rank 3, and every limit touches one leg's 2 or 3 efforts. It is Goldfarb and
//! Idnani's dual active-set method (the one [`crate::qp`] implements densely) in which
//! each point of the path is the minimiser with the active limits held as equalities,
//! found leg by leg: the active rows of a leg fix part of its efforts, the rest are free,
//! and the free efforts of all legs meet in one small system (the 3 x 3 one in the
//! wrench's space when more than 3 are free and it is well conditioned, else their own
//! least-squares problem). A four-leg call with 4 iterations costs about 8,000
//! instructions against the dense solver's 45,000 (BENCHMARKS.md), with nothing 12 x 12
//! zeroed or factored. Where it gives up (rows that rounding leaves dependent, the
//! iteration limit) the dense solver takes the same problem ([`dense_problem`]).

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

/// Most limits of one leg.
const MAX_ROWS: usize = 5;

/// Most active-set iterations of the structured solve before it hands the problem to the
/// dense solver ([`crate::qp`]): far more than a step needs (about one per binding limit).
const MAX_ITERATIONS: u32 = 40;

/// A limit's row is taken as a combination of its leg's active rows when what is left of
/// it after projecting them out is below this fraction of its length.
const DEPENDENT: f64 = 1e-9;

/// `B P B^T` counts as well conditioned when its determinant is at least this fraction
/// of the cube of its trace: its least eigenvalue is then at least that fraction of the
/// trace, so that rounding in mu, of the size of the efforts over that eigenvalue's square
/// root, stays near 1e-12 of them.
const WELL_CONDITIONED: f64 = 1e-7;

/// Three 3-vectors (a basis, a factor's rows, or a symmetric matrix's lower triangle).
type Mat3 = [[f64; 3]; 3];

/// One stance leg of the structured solve, in its own efforts (three entries; the third
/// zero without ankle torque), with the factorisation of its active rows.
#[derive(Clone, Copy)]
struct Leg {
    /// Efforts: 3, or 2 without ankle torque.
    nv: usize,
    /// Column v of B_i = S A_i: the scaled wrench of one unit of effort v.
    b: Mat3,
    /// `B_i B_i^T` (lower triangle).
    bb: Mat3,
    /// Limit rows `rows[j] . tau_i >= rhs[j]`, their kinds and number (the slots past
    /// `nrows` zero rows with `rhs` minus infinity).
    rows: [[f64; 3]; MAX_ROWS],
    rhs: [f64; MAX_ROWS],
    kind: [ActiveConstraint; MAX_ROWS],
    nrows: usize,
    /// The active rows (indices into `rows`, also as bits of `mask`) and multipliers.
    act: [usize; 3],
    u: [f64; 3],
    nact: usize,
    mask: u8,
    /// The efforts.
    x: [f64; 3],
    /// The active rows as `Q R` ([`Leg::refresh`]): `row[act[j]] = sum_l r[l][j] q[l]`,
    /// `q` orthonormal; the least-norm efforts on them `x0 = Q beta`, their wrench
    /// `B_i x0`, and `B_i P_i B_i^T` (lower) with `P_i = I - Q Q^T`.
    q: Mat3,
    r: Mat3,
    beta: [f64; 3],
    x0: [f64; 3],
    bx0: [f64; 3],
    bpb: Mat3,
}

#[inline]
fn dot3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl Leg {
    /// No leg.
    const EMPTY: Leg = Leg {
        nv: 0,
        b: [[0.0; 3]; 3],
        bb: [[0.0; 3]; 3],
        rows: [[0.0; 3]; MAX_ROWS],
        rhs: [0.0; MAX_ROWS],
        kind: [ActiveConstraint::MinVertical; MAX_ROWS],
        nrows: 0,
        act: [0; 3],
        u: [0.0; 3],
        nact: 0,
        mask: 0,
        x: [0.0; 3],
        q: [[0.0; 3]; 3],
        r: [[0.0; 3]; 3],
        beta: [0.0; 3],
        x0: [0.0; 3],
        bx0: [0.0; 3],
        bpb: [[0.0; 3]; 3],
    };

    /// Makes this (empty) leg the stance leg with Jacobian `jac`, `s` the diagonal of S,
    /// no limit active. (In place: a `Leg` is about 700 bytes, and returning one by
    /// value cost a copy of each.)
    #[inline]
    fn init(
        &mut self,
        jac: &Matrix3<f64>,
        ankle_torque: bool,
        s: &[f64; 3],
        limits: &ContactLimits,
    ) {
        let leg = self;
        leg.nv = if ankle_torque { 3 } else { 2 };
        for v in 0..leg.nv {
            leg.b[v] = [s[0] * jac[(v, 0)], s[1] * jac[(v, 1)], s[2] * jac[(v, 2)]];
            let bv = leg.b[v];
            add_outer(&mut leg.bb, &bv, 1.0);
        }
        leg.bpb = leg.bb;
        // The limits, in the efforts: F_Y and F_X are rows 1 and 0 of J^T, T_a the third
        // effort.
        let mut fx = [0.0; 3];
        let mut fy = [0.0; 3];
        for v in 0..leg.nv {
            fx[v] = jac[(v, 0)];
            fy[v] = jac[(v, 1)];
        }
        leg.rows[0] = fy;
        leg.rhs[0] = limits.min_vertical_force;
        let mut m = 1;
        if let Some(mu) = limits.friction {
            for (sign, k) in [
                (-1.0, ActiveConstraint::FrictionForward),
                (1.0, ActiveConstraint::FrictionBackward),
            ] {
                for v in 0..3 {
                    leg.rows[m][v] = mu * fy[v] + sign * fx[v];
                }
                leg.kind[m] = k;
                m += 1;
            }
        }
        if let (true, Some(h)) = (ankle_torque, limits.half_foot) {
            for (sign, k) in [(-1.0, ActiveConstraint::Heel), (1.0, ActiveConstraint::Toe)] {
                for v in 0..3 {
                    leg.rows[m][v] = h * fy[v];
                }
                leg.rows[m][2] += sign;
                leg.kind[m] = k;
                m += 1;
            }
        }
        leg.nrows = m;
        // Rows past the last never bind, so that [`most_violated`] can test all five.
        leg.rhs[m..].fill(f64::NEG_INFINITY);
    }

    /// The largest `|B_i e_v|^2`: the leg's largest diagonal entry of the fit term.
    #[inline]
    fn largest_diagonal(&self) -> f64 {
        let mut g: f64 = 0.0;
        for bv in &self.b[..self.nv] {
            g = g.max(dot3(bv, bv));
        }
        g
    }

    /// `B_i v`: the scaled wrench of efforts v.
    #[inline]
    fn apply(&self, v: &[f64; 3]) -> [f64; 3] {
        let b = &self.b;
        [
            b[0][0] * v[0] + b[1][0] * v[1] + b[2][0] * v[2],
            b[0][1] * v[0] + b[1][1] * v[1] + b[2][1] * v[2],
            b[0][2] * v[0] + b[1][2] * v[1] + b[2][2] * v[2],
        ]
    }

    /// `B_i^T m`.
    #[inline]
    fn apply_t(&self, m: &[f64; 3]) -> [f64; 3] {
        [
            dot3(&self.b[0], m),
            dot3(&self.b[1], m),
            dot3(&self.b[2], m),
        ]
    }

    /// Refactors the active rows (Gram-Schmidt). False if a row is (nearly) a
    /// combination of the ones before it; the factors are then not to be used.
    #[inline]
    fn refresh(&mut self) -> bool {
        let mut bpb = self.bb;
        let mut x0 = [0.0; 3];
        let mut bx0 = [0.0; 3];
        self.mask = 0;
        for j in 0..self.nact {
            let c = &self.rows[self.act[j]];
            self.mask |= 1 << self.act[j];
            let mut v = *c;
            let mut s = self.rhs[self.act[j]];
            for l in 0..j {
                let d = dot3(&self.q[l], &v);
                self.r[l][j] = d;
                for e in 0..3 {
                    v[e] -= d * self.q[l][e];
                }
                s -= d * self.beta[l];
            }
            let h = libm::sqrt(dot3(&v, &v));
            if h.is_nan() || h <= DEPENDENT * libm::sqrt(dot3(c, c)) {
                return false;
            }
            self.r[j][j] = h;
            let q = [v[0] / h, v[1] / h, v[2] / h];
            self.q[j] = q;
            let beta = s / h;
            self.beta[j] = beta;
            let bq = self.apply(&q);
            add_outer(&mut bpb, &bq, -1.0);
            for e in 0..3 {
                x0[e] += beta * q[e];
                bx0[e] += beta * bq[e];
            }
        }
        self.bpb = bpb;
        self.x0 = x0;
        self.bx0 = bx0;
        true
    }

    /// `u` with `R u = w` on the active rows.
    #[inline]
    fn back_substitute(&self, w: &[f64; 3]) -> [f64; 3] {
        // Written out for each size, in the loop's order of operations (the bits of
        // [`crate::qp::back_substitute`]): called a few times an iteration, where the
        // loops cost more than the arithmetic.
        let r = &self.r;
        match self.nact {
            1 => [w[0] / r[0][0], 0.0, 0.0],
            2 => {
                let u1 = w[1] / r[1][1];
                [(w[0] - r[0][1] * u1) / r[0][0], u1, 0.0]
            }
            3 => {
                let u2 = w[2] / r[2][2];
                let u1 = (w[1] - r[1][2] * u2) / r[1][1];
                [(w[0] - r[0][1] * u1 - r[0][2] * u2) / r[0][0], u1, u2]
            }
            _ => [0.0; 3],
        }
    }

    /// An orthonormal basis of the efforts the active rows leave free, and its size.
    fn free_basis(&self) -> (Mat3, usize) {
        let mut out = [[0.0; 3]; 3];
        let q = &self.q;
        match (self.nv, self.nact) {
            (_, 0) => {
                for (v, o) in out.iter_mut().enumerate().take(self.nv) {
                    o[v] = 1.0;
                }
            }
            (2, 1) => out[0] = [-q[0][1], q[0][0], 0.0],
            (3, 1) => {
                // The axis least along q0, less its q0 part, and their cross product.
                let q0 = &q[0];
                let (a0, a1, a2) = (libm::fabs(q0[0]), libm::fabs(q0[1]), libm::fabs(q0[2]));
                let m = if a0 <= a1 && a0 <= a2 {
                    0
                } else if a1 <= a2 {
                    1
                } else {
                    2
                };
                let mut n1 = [0.0; 3];
                n1[m] = 1.0;
                for e in 0..3 {
                    n1[e] -= q0[m] * q0[e];
                }
                let h = libm::sqrt(dot3(&n1, &n1));
                for v in n1.iter_mut() {
                    *v /= h;
                }
                out[0] = n1;
                out[1] = cross(q0, &n1);
            }
            (3, 2) => out[0] = cross(&q[0], &q[1]),
            _ => {}
        }
        (out, self.nv.saturating_sub(self.nact))
    }
}

/// `m += sign v v^T` on the lower triangle.
#[inline]
fn add_outer(m: &mut Mat3, v: &[f64; 3], sign: f64) {
    let w = [sign * v[0], sign * v[1], sign * v[2]];
    m[0][0] += w[0] * v[0];
    m[1][0] += w[1] * v[0];
    m[1][1] += w[1] * v[1];
    m[2][0] += w[2] * v[0];
    m[2][1] += w[2] * v[1];
    m[2][2] += w[2] * v[2];
}

#[inline]
fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The minimiser with each leg's active rows held as equalities, and their multipliers
/// (in each leg's active order), into `xs` and `us`. With `x0_i` the least-norm efforts
/// on leg i's active rows and `N_i` an orthonormal basis of what they leave free, the
/// efforts are `x0 + N y`; `r` free dimensions in all. For `r > 3` and `B P B^T` well
/// conditioned, `x = x0 + P B^T mu` with `(eps I + B P B^T) mu = c - B x0` (3 x 3,
/// `P = N N^T`) and the multipliers `eps R^-1 (beta - Q^T B^T mu)`, no 1 / eps anywhere.
/// Otherwise (the wrench out of reach of the free efforts, which needs `r < 3` or
/// degenerate legs, and mu of the size of 1 / eps) [`primal_solve`]. None if a system is
/// not positive definite or the efforts are not finite.
fn equality_solve(
    legs: &[Leg],
    c: &[f64; 3],
    eps: f64,
    xs: &mut [[f64; 3]; NUM_LEGS],
    us: &mut [[f64; 3]; NUM_LEGS],
) -> Option<()> {
    let mut r0 = *c;
    let mut free = 0;
    for leg in legs {
        free += leg.nv - leg.nact;
        for e in 0..3 {
            r0[e] -= leg.bx0[e];
        }
    }
    if free > 3 {
        let mut m = [[0.0; 3]; 3];
        for leg in legs {
            let p = &leg.bpb;
            m[0][0] += p[0][0];
            m[1][0] += p[1][0];
            m[1][1] += p[1][1];
            m[2][0] += p[2][0];
            m[2][1] += p[2][1];
            m[2][2] += p[2][2];
        }
        let trace = m[0][0] + m[1][1] + m[2][2];
        for (d, row) in m.iter_mut().enumerate() {
            row[d] += eps;
        }
        if let Some((mu, det)) = solve3(&m, &r0) {
            if det >= WELL_CONDITIONED * trace * trace * trace {
                for (i, leg) in legs.iter().enumerate() {
                    let t = leg.apply_t(&mu);
                    let mut x = [leg.x0[0] + t[0], leg.x0[1] + t[1], leg.x0[2] + t[2]];
                    let mut w = [0.0; 3];
                    for l in 0..leg.nact {
                        let ql = &leg.q[l];
                        let qt = dot3(ql, &t);
                        for e in 0..3 {
                            x[e] -= qt * ql[e];
                        }
                        w[l] = eps * (leg.beta[l] - qt);
                    }
                    xs[i] = x;
                    if leg.nact > 0 {
                        us[i] = leg.back_substitute(&w);
                    }
                }
                return finite(xs, legs.len());
            }
        }
    }
    primal_solve(legs, c, eps, &r0, xs, us)
}

/// Whether the first `k` legs' efforts are finite, as an Option.
#[inline]
fn finite(xs: &[[f64; 3]; NUM_LEGS], k: usize) -> Option<()> {
    xs[..k]
        .iter()
        .flatten()
        .all(|v| v.is_finite())
        .then_some(())
}

/// [`equality_solve`] by the free efforts' own least-squares problem
/// `min |B N y - r0|^2 + eps |y|^2`, by Givens rotations of the rows of `B N` into
/// `sqrt(eps) I` (the normal equations are never formed, so an ill-conditioned `B N`
/// costs no accuracy beyond its own); the multipliers `R^-1 Q^T (eps x + B^T (B x - c))`.
fn primal_solve(
    legs: &[Leg],
    c: &[f64; 3],
    eps: f64,
    r0: &[f64; 3],
    xs: &mut [[f64; 3]; NUM_LEGS],
    us: &mut [[f64; 3]; NUM_LEGS],
) -> Option<()> {
    let mut bn = [[0.0; 3]; MAX_VARS];
    let mut basis = [(0usize, [0.0; 3]); MAX_VARS];
    let mut nf = 0;
    for (i, leg) in legs.iter().enumerate() {
        xs[i] = leg.x0;
        let (vs, count) = leg.free_basis();
        for v in &vs[..count] {
            bn[nf] = leg.apply(v);
            basis[nf] = (i, *v);
            nf += 1;
        }
    }
    if nf > 0 {
        let mut r = [[0.0; MAX_VARS]; MAX_VARS];
        let se = libm::sqrt(eps);
        for (j, row) in r.iter_mut().enumerate().take(nf) {
            row[j] = se;
        }
        let mut d = [0.0; MAX_VARS];
        for e in 0..3 {
            let mut row = [0.0; MAX_VARS];
            for (j, v) in row.iter_mut().enumerate().take(nf) {
                *v = bn[j][e];
            }
            let mut rhs = r0[e];
            for j in 0..nf {
                if row[j] == 0.0 {
                    continue;
                }
                let h = libm::sqrt(r[j][j] * r[j][j] + row[j] * row[j]);
                let (cs, sn) = (r[j][j] / h, row[j] / h);
                r[j][j] = h;
                for k in j + 1..nf {
                    let (a, b) = (r[j][k], row[k]);
                    r[j][k] = cs * a + sn * b;
                    row[k] = -sn * a + cs * b;
                }
                let (a, b) = (d[j], rhs);
                d[j] = cs * a + sn * b;
                rhs = -sn * a + cs * b;
            }
        }
        let y = qp::back_substitute(&r, &d, nf);
        for (a, (i, v)) in basis[..nf].iter().enumerate() {
            for e in 0..3 {
                xs[*i][e] += y[a] * v[e];
            }
        }
    }
    // The fit's residual B x - c, then each leg's gradient against its rows.
    let mut rho = [-c[0], -c[1], -c[2]];
    for (i, leg) in legs.iter().enumerate() {
        let bx = leg.apply(&xs[i]);
        for e in 0..3 {
            rho[e] += bx[e];
        }
    }
    for (i, leg) in legs.iter().enumerate() {
        if leg.nact == 0 {
            continue;
        }
        let x = &xs[i];
        let bt = leg.apply_t(&rho);
        let g = [eps * x[0] + bt[0], eps * x[1] + bt[1], eps * x[2] + bt[2]];
        let mut w = [0.0; 3];
        for l in 0..leg.nact {
            w[l] = dot3(&leg.q[l], &g);
        }
        us[i] = leg.back_substitute(&w);
    }
    finite(xs, legs.len())
}

/// `m^-1 b` for a symmetric 3 x 3 `m` (lower triangle used) by Cholesky, and `m`'s
/// determinant; None if it is not positive definite.
#[inline]
fn solve3(m: &Mat3, b: &[f64; 3]) -> Option<([f64; 3], f64)> {
    let d0 = m[0][0];
    if d0.is_nan() || d0 <= 0.0 {
        return None;
    }
    let l00 = libm::sqrt(d0);
    let l10 = m[1][0] / l00;
    let l20 = m[2][0] / l00;
    let d1 = m[1][1] - l10 * l10;
    if d1.is_nan() || d1 <= 0.0 {
        return None;
    }
    let l11 = libm::sqrt(d1);
    let l21 = (m[2][1] - l20 * l10) / l11;
    let d2 = m[2][2] - l20 * l20 - l21 * l21;
    if d2.is_nan() || d2 <= 0.0 {
        return None;
    }
    let l22 = libm::sqrt(d2);
    let y0 = b[0] / l00;
    let y1 = (b[1] - l10 * y0) / l11;
    let y2 = (b[2] - l20 * y0 - l21 * y1) / l22;
    let x2 = y2 / l22;
    let x1 = (y1 - l21 * x2) / l11;
    let x0 = (y0 - l10 * x1 - l20 * x2) / l00;
    Some(([x0, x1, x2], d0 * d1 * d2))
}

/// The most violated limit not active (relative to its scale, above 1e-13, the dense
/// solver's test), as (leg, row).
#[inline]
fn most_violated(legs: &[Leg]) -> Option<(usize, usize)> {
    let mut worst = 1e-13;
    let mut pick = None;
    for (i, leg) in legs.iter().enumerate() {
        for j in 0..MAX_ROWS {
            let cx = dot3(&leg.rows[j], &leg.x);
            let b = leg.rhs[j];
            // (A kept row, the usual case, needs neither the division nor the mask.)
            if b - cx <= 0.0 || leg.mask & (1 << j) != 0 {
                continue;
            }
            let viol = (b - cx) / (1.0 + libm::fabs(b) + libm::fabs(cx));
            if viol > worst {
                worst = viol;
                pick = Some((i, j));
            }
        }
    }
    pick
}

/// Removes active slot `k` of a leg (then [`Leg::refresh`]).
#[inline]
fn drop_slot(leg: &mut Leg, k: usize) {
    for s in k..leg.nact - 1 {
        leg.act[s] = leg.act[s + 1];
        leg.u[s] = leg.u[s + 1];
    }
    leg.nact -= 1;
}

/// Goldfarb and Idnani's dual active-set method on the legs' structure: from the free
/// minimum, add the most violated limit, moving along the path on which its multiplier
/// grows and dropping limits whose multipliers reach zero, each point of the path found
/// by [`equality_solve`] (the path is affine in the multiplier between changes of the
/// active set, so one solve gives its end and the drop points are interpolated). Returns
/// the iterations, or None (dependent rows that cannot be resolved, iteration limit,
/// non-finite numbers) for the dense solver to take over.
fn structured_solve(legs: &mut [Leg], c: &[f64; 3], eps: f64) -> Option<u32> {
    let mut xs = [[0.0; 3]; NUM_LEGS];
    let mut us = [[0.0; 3]; NUM_LEGS];
    let mut iterations = 0u32;
    while let Some((ip, jp)) = most_violated(legs) {
        // The multiplier of the added limit along the path.
        let mut tp = 0.0;
        loop {
            iterations += 1;
            if iterations > MAX_ITERATIONS {
                return None;
            }
            let leg = &mut legs[ip];
            // (A fourth row in three efforts is dependent.)
            let pushed = leg.nact < 3;
            if pushed {
                leg.act[leg.nact] = jp;
                leg.u[leg.nact] = tp;
                leg.nact += 1;
            }
            if pushed && leg.refresh() {
                equality_solve(legs, c, eps, &mut xs, &mut us)?;
                // The first multiplier (other than the new one's) to reach zero on the
                // way from the current point (s = 0) to the solve's (s = 1).
                let mut s = 1.0;
                let mut drop = None;
                for (i, leg) in legs.iter().enumerate() {
                    let last = if i == ip { leg.nact - 1 } else { leg.nact };
                    for slot in 0..last {
                        let (u0, u1) = (leg.u[slot], us[i][slot]);
                        if u1 < 0.0 {
                            let sk = u0 / (u0 - u1);
                            if sk < s {
                                s = sk;
                                drop = Some((i, slot));
                            }
                        }
                    }
                }
                let Some((id, kd)) = drop else {
                    for (i, leg) in legs.iter_mut().enumerate() {
                        leg.x = xs[i];
                        leg.u = us[i];
                    }
                    break;
                };
                for (i, leg) in legs.iter_mut().enumerate() {
                    for e in 0..3 {
                        leg.x[e] += s * (xs[i][e] - leg.x[e]);
                    }
                    for slot in 0..leg.nact {
                        leg.u[slot] += s * (us[i][slot] - leg.u[slot]);
                    }
                }
                let leg = &mut legs[ip];
                tp = leg.u[leg.nact - 1];
                leg.nact -= 1;
                leg.refresh();
                drop_slot(&mut legs[id], kd);
                legs[id].refresh();
            } else {
                // The new row is a combination of the leg's active ones: a step in the
                // multipliers only, until one of them reaches zero.
                if pushed {
                    leg.nact -= 1;
                    leg.refresh();
                }
                let np = &leg.rows[jp];
                let mut w = [0.0; 3];
                for (l, wl) in w.iter_mut().enumerate().take(leg.nact) {
                    *wl = dot3(&leg.q[l], np);
                }
                let coef = leg.back_substitute(&w);
                let mut t = f64::INFINITY;
                let mut drop = None;
                for slot in 0..leg.nact {
                    if coef[slot] > 0.0 {
                        let ts = leg.u[slot] / coef[slot];
                        if ts < t {
                            t = ts;
                            drop = Some(slot);
                        }
                    }
                }
                let kd = drop?;
                for slot in 0..leg.nact {
                    leg.u[slot] -= t * coef[slot];
                }
                tp += t;
                drop_slot(leg, kd);
                leg.refresh();
            }
        }
    }
    Some(iterations)
}

/// The stance legs flagged in `candidate`, in leg order, and how many.
#[inline]
fn stance_legs(candidate: [bool; NUM_LEGS]) -> ([usize; NUM_LEGS], usize) {
    let mut legs = [0usize; NUM_LEGS];
    let mut k = 0;
    for (i, &c) in candidate.iter().enumerate() {
        if c {
            legs[k] = i;
            k += 1;
        }
    }
    (legs, k)
}

/// The squared diagonal of S.
#[inline]
fn fit_weights(limits: &ContactLimits) -> [f64; 3] {
    [1.0, 1.0, 1.0 / (limits.moment_scale * limits.moment_scale)]
}

/// The diagonal of S.
#[inline]
fn scale_diagonal(limits: &ContactLimits) -> [f64; 3] {
    let s2 = fit_weights(limits);
    [libm::sqrt(s2[0]), libm::sqrt(s2[1]), libm::sqrt(s2[2])]
}

/// The regularisation eps: [`REGULARISATION`] times the largest diagonal entry of
/// `A^T S^2 A` (the stance legs' largest `|B_i e_v|^2`).
#[inline]
fn regularisation(legs: &[Leg]) -> f64 {
    let mut largest: f64 = 0.0;
    for leg in legs {
        largest = largest.max(leg.largest_diagonal());
    }
    REGULARISATION * largest.max(f64::MIN_POSITIVE)
}

/// The distribution as a dense [`Problem`] over the stance legs' efforts (leg by leg,
/// `[T_h, T_k, T_a]` or `[T_h, T_k]`), with each constraint's (slot among the stance
/// legs, kind): what [`distribute_qp`] falls back on, and a reference for tests.
pub fn dense_problem(
    jac: &[Matrix3<f64>; NUM_LEGS],
    candidate: [bool; NUM_LEGS],
    rhs: &Vector3<f64>,
    ankle_torque: bool,
    limits: &ContactLimits,
) -> (Problem, [(usize, ActiveConstraint); MAX_CONSTRAINTS]) {
    let per_leg = if ankle_torque { 3 } else { 2 };
    let (legs, k) = stance_legs(candidate);
    let n = k * per_leg;
    let mut kinds = [(0usize, ActiveConstraint::MinVertical); MAX_CONSTRAINTS];
    let mut p = Problem {
        n,
        ..Problem::default()
    };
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
    let s2 = fit_weights(limits);
    for u in 0..n {
        for v in 0..n {
            let mut g = 0.0;
            for c in 0..3 {
                g += a[u][c] * s2[c] * a[v][c];
            }
            p.g[u][v] = g;
        }
        let mut lin = 0.0;
        for c in 0..3 {
            lin -= a[u][c] * s2[c] * rhs[c];
        }
        p.a[u] = lin;
    }
    let s = scale_diagonal(limits);
    let mut st = [Leg::EMPTY; NUM_LEGS];
    for (leg, &i) in st.iter_mut().zip(&legs[..k]) {
        leg.init(&jac[i], ankle_torque, &s, limits);
    }
    let eps = regularisation(&st[..k]);
    for u in 0..n {
        p.g[u][u] += eps;
    }
    let mut m = 0;
    for (slot, leg) in st[..k].iter().enumerate() {
        for j in 0..leg.nrows {
            p.c[m][slot * per_leg..(slot + 1) * per_leg].copy_from_slice(&leg.rows[j][..per_leg]);
            p.b[m] = leg.rhs[j];
            kinds[m] = (slot, leg.kind[j]);
            m += 1;
        }
    }
    p.m = m;
    (p, kinds)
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
    let (legs, k) = stance_legs(candidate);
    let none = QpEfforts {
        shortfall: [rhs[0], rhs[1], rhs[2]],
        ..QpEfforts::default()
    };
    if k == 0 {
        return none;
    }
    let s = scale_diagonal(limits);
    let mut st = [Leg::EMPTY; NUM_LEGS];
    for (leg, &i) in st.iter_mut().zip(&legs[..k]) {
        leg.init(&jac[i], ankle_torque, &s, limits);
    }
    let eps = regularisation(&st[..k]);
    let c = [s[0] * rhs[0], s[1] * rhs[1], s[2] * rhs[2]];
    // The free minimum (no limit active), then the active-set iterations.
    let mut xs = [[0.0; 3]; NUM_LEGS];
    let mut us = [[0.0; 3]; NUM_LEGS];
    let structured = equality_solve(&st[..k], &c, eps, &mut xs, &mut us).and_then(|()| {
        for (leg, x) in st.iter_mut().zip(&xs) {
            leg.x = *x;
        }
        structured_solve(&mut st[..k], &c, eps)
    });
    let mut out = QpEfforts::default();
    let mut efforts = [[0.0; 3]; NUM_LEGS];
    match structured {
        Some(iterations) => {
            out.iterations = iterations;
            for (slot, leg) in st[..k].iter().enumerate() {
                efforts[slot] = leg.x;
                for &a in &leg.act[..leg.nact] {
                    out.active[legs[slot]] |= leg.kind[a] as u8;
                }
            }
        }
        None => {
            // The dense solver, for what the structured one gave up on.
            let (p, kinds) = dense_problem(jac, candidate, rhs, ankle_torque, limits);
            let Ok(sol) = qp::solve(&p) else {
                return none;
            };
            out.iterations = sol.iterations;
            for (slot, e) in efforts[..k].iter_mut().enumerate() {
                e[..per_leg].copy_from_slice(&sol.x[slot * per_leg..(slot + 1) * per_leg]);
            }
            for (j, &(slot, kind)) in kinds[..p.m].iter().enumerate() {
                if sol.active[j] {
                    out.active[legs[slot]] |= kind as u8;
                }
            }
        }
    }
    let mut total = Vector3::zeros();
    let unloaded = UNLOADED * rhs.norm();
    for (slot, &i) in legs[..k].iter().enumerate() {
        let tau = efforts[slot];
        let w = jac[i].tr_mul(&Vector3::from(tau));
        if w[1] < unloaded {
            continue;
        }
        total += w;
        out.efforts.tau[i] = tau;
        out.efforts.force[i] = [w[0], w[1]];
        out.efforts.active[i] = true;
    }
    out.efforts.wrench = [total[0], total[1], total[2]];
    out.shortfall = [rhs[0] - total[0], rhs[1] - total[1], rhs[2] - total[2]];
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::SmallRng;
    use rand::{Rng, SeedableRng};

    /// A leg's factors reproduce its active rows (`row[act[j]] = sum_l r[l][j] q[l]`,
    /// the `q` orthonormal), and its back-substitution solves `R u = w`, both checked by
    /// multiplying back, for one, two and three active rows. (The multipliers steer the
    /// active-set path but not where it ends, so the tests of the solution cannot see an
    /// error in them that keeps their signs.)
    #[test]
    fn a_legs_factors_reproduce_its_rows_and_its_back_substitution_inverts_r() {
        let mut rng = SmallRng::seed_from_u64(14);
        let mut factored = [0; 3];
        for case in 0..3000 {
            let mut leg = Leg::EMPTY;
            leg.nv = 3;
            leg.nrows = MAX_ROWS;
            for j in 0..MAX_ROWS {
                for v in 0..3 {
                    leg.rows[j][v] = rng.random_range(-2.0..2.0);
                }
                leg.rhs[j] = rng.random_range(-1.0..1.0);
            }
            let nact = 1 + case % 3;
            let first = rng.random_range(0..MAX_ROWS);
            for (s, a) in leg.act.iter_mut().enumerate().take(nact) {
                *a = (first + 2 * s) % MAX_ROWS;
            }
            leg.nact = nact;
            if !leg.refresh() {
                continue;
            }
            factored[nact - 1] += 1;
            for j in 0..nact {
                let row = leg.rows[leg.act[j]];
                for (e, &want) in row.iter().enumerate() {
                    let got: f64 = (0..=j).map(|l| leg.r[l][j] * leg.q[l][e]).sum();
                    assert!(
                        (got - want).abs() <= 1e-14 * 8.0,
                        "case {case}: {got} vs {want}"
                    );
                }
                for l in 0..nact {
                    let d = dot3(&leg.q[j], &leg.q[l]);
                    let want = if j == l { 1.0 } else { 0.0 };
                    // (Gram-Schmidt's loss of orthogonality grows with the rows'
                    // condition squared; random rows in 3-D are seldom ill conditioned.)
                    assert!((d - want).abs() <= 1e-10, "case {case}: q{j} . q{l} = {d}");
                }
            }
            let w: [f64; 3] = core::array::from_fn(|_| rng.random_range(-5.0..5.0));
            let u = leg.back_substitute(&w);
            for j in 0..nact {
                let terms: [f64; 3] = core::array::from_fn(|k| {
                    if k >= j && k < nact {
                        leg.r[j][k] * u[k]
                    } else {
                        0.0
                    }
                });
                let scale = w[j].abs() + terms.iter().map(|t| t.abs()).sum::<f64>();
                let got: f64 = terms.iter().sum();
                assert!(
                    (got - w[j]).abs() <= 1e-14 * scale,
                    "case {case}, {nact} rows: (R u)[{j}] = {got}, w = {}",
                    w[j]
                );
            }
            assert!(u[nact..].iter().all(|&x| x == 0.0), "case {case}: {u:?}");
        }
        assert!(factored.iter().all(|&n| n > 900), "{factored:?}");
    }
}
