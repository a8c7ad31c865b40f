//! A small dense quadratic program, solved exactly by the dual active-set method of
//! Goldfarb and Idnani (1983), "A numerically stable dual method for solving strictly
//! convex quadratic programs", Math. Programming 27: the method of the `quadprog`
//! libraries, here with fixed-size storage (no allocation, `no_std`) for the force
//! distribution's at most [`MAX_VARS`] efforts and [`MAX_CONSTRAINTS`] inequalities.
//!
//! Problem: minimise `1/2 x^T G x + a^T x` subject to `c_j . x >= b_j` for each
//! constraint j, with G symmetric positive definite. The method starts at the
//! unconstrained minimum and adds violated constraints one at a time (dropping ones whose
//! multiplier would turn negative), keeping `J = L^-T Q` and the upper-triangular `R` of
//! the active constraints' QR factorisation updated by Givens rotations: each iteration
//! costs O(n^2), and a problem whose unconstrained minimum is feasible costs one Cholesky
//! factorisation and one check of each constraint.

/// Most variables.
pub const MAX_VARS: usize = 12;

/// Most inequality constraints.
pub const MAX_CONSTRAINTS: usize = 24;

/// Most iterations (additions plus drops) before giving up: far more than a problem of
/// this size needs (each constraint is added at most a few times).
const MAX_ITERATIONS: u32 = 200;

/// A problem: the leading `n` x `n` block of `g` and `n` entries of `a`, the first `m`
/// rows of `c` (each a constraint's `n` coefficients) and entries of `b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Problem {
    /// Number of variables, at most [`MAX_VARS`].
    pub n: usize,
    /// Number of constraints, at most [`MAX_CONSTRAINTS`].
    pub m: usize,
    /// The Hessian G (symmetric positive definite).
    pub g: [[f64; MAX_VARS]; MAX_VARS],
    /// The linear term a.
    pub a: [f64; MAX_VARS],
    /// Constraint j: `c[j] . x >= b[j]`.
    pub c: [[f64; MAX_VARS]; MAX_CONSTRAINTS],
    /// Constraint bounds.
    pub b: [f64; MAX_CONSTRAINTS],
}

impl Default for Problem {
    fn default() -> Self {
        Self {
            n: 0,
            m: 0,
            g: [[0.0; MAX_VARS]; MAX_VARS],
            a: [0.0; MAX_VARS],
            c: [[0.0; MAX_VARS]; MAX_CONSTRAINTS],
            b: [0.0; MAX_CONSTRAINTS],
        }
    }
}

/// The minimiser and its multipliers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solution {
    /// The minimiser (first `n` entries).
    pub x: [f64; MAX_VARS],
    /// The Lagrange multiplier of each constraint (first `m`), >= 0; > 0 only for active
    /// ones: `G x + a = sum_j u_j c_j`.
    pub u: [f64; MAX_CONSTRAINTS],
    /// Constraints in the final active set.
    pub active: [bool; MAX_CONSTRAINTS],
    /// Iterations taken (constraint additions and drops).
    pub iterations: u32,
}

/// Why a problem was not solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QpError {
    /// `n` or `m` above the storage, or a non-finite entry.
    BadSize,
    /// G is not (numerically) positive definite.
    NotPositiveDefinite,
    /// The constraints have no common point.
    Infeasible,
    /// The iteration limit was reached (rounding cycling).
    IterationLimit,
}

pub(crate) type Mat = [[f64; MAX_VARS]; MAX_VARS];

#[inline]
fn dot(n: usize, x: &[f64; MAX_VARS], y: &[f64; MAX_VARS]) -> f64 {
    let mut s = 0.0;
    for k in 0..n {
        s += x[k] * y[k];
    }
    s
}

/// `x` with `R x = d` for the upper-triangular top-left `n x n` of `r` (back
/// substitution; rows `i < n` read `r[i][i..n]`).
#[inline]
pub(crate) fn back_substitute(r: &Mat, d: &[f64; MAX_VARS], n: usize) -> [f64; MAX_VARS] {
    let mut x = [0.0; MAX_VARS];
    for i in (0..n).rev() {
        let mut s = d[i];
        for k in i + 1..n {
            s -= r[i][k] * x[k];
        }
        x[i] = s / r[i][i];
    }
    x
}

/// A Givens rotation `(c, s)` with `c a + s b = h`, `-s a + c b = 0`; returns `(c, s, h)`.
#[inline]
fn givens(a: f64, b: f64) -> (f64, f64, f64) {
    if b == 0.0 {
        return (1.0, 0.0, a);
    }
    // sqrt(a^2 + b^2) rather than hypot: the entries are far from overflow (efforts and
    // Jacobian entries), and hypot's care cost about 20 ns a rotation.
    let h = libm::sqrt(a * a + b * b);
    (a / h, b / h, h)
}

/// Rotates columns `i` and `k` of the first `n` rows of `j` by `(c, s)`:
/// `col_i <- c col_i + s col_k`, `col_k <- -s col_i + c col_k`.
#[inline]
fn rotate_columns(j: &mut Mat, n: usize, i: usize, k: usize, c: f64, s: f64) {
    for row in j.iter_mut().take(n) {
        let (a, b) = (row[i], row[k]);
        row[i] = c * a + s * b;
        row[k] = -s * a + c * b;
    }
}

/// Solves `p`. Deterministic: the same problem gives the same bits.
pub fn solve(p: &Problem) -> Result<Solution, QpError> {
    let (n, m) = (p.n, p.m);
    if n == 0 || n > MAX_VARS || m > MAX_CONSTRAINTS {
        return Err(QpError::BadSize);
    }
    // Cholesky G = L L^T (L lower).
    let mut l: Mat = [[0.0; MAX_VARS]; MAX_VARS];
    for i in 0..n {
        for k in 0..=i {
            let mut s = p.g[i][k];
            for t in 0..k {
                s -= l[i][t] * l[k][t];
            }
            if i == k {
                if !(s.is_finite() && s > 0.0) {
                    // (NaN fails the comparison too.)
                    return Err(QpError::NotPositiveDefinite);
                }
                l[i][i] = libm::sqrt(s);
            } else {
                l[i][k] = s / l[k][k];
            }
        }
    }
    // J = L^-T: invert L (lower) column by column, then transpose.
    let mut j: Mat = [[0.0; MAX_VARS]; MAX_VARS];
    for col in 0..n {
        // Solve L y = e_col.
        let mut y = [0.0; MAX_VARS];
        for i in col..n {
            let mut s = if i == col { 1.0 } else { 0.0 };
            for t in col..i {
                s -= l[i][t] * y[t];
            }
            y[i] = s / l[i][i];
        }
        // y is column `col` of L^-1, so row `col` of J = L^-T.
        j[col][..n].copy_from_slice(&y[..n]);
    }
    // Unconstrained minimum x = -G^-1 a = -J J^T a.
    let mut x = [0.0; MAX_VARS];
    {
        let mut jta = [0.0; MAX_VARS];
        for k in 0..n {
            let mut s = 0.0;
            for i in 0..n {
                s += j[i][k] * p.a[i];
            }
            jta[k] = s;
        }
        for i in 0..n {
            let mut s = 0.0;
            for k in 0..n {
                s += j[i][k] * jta[k];
            }
            x[i] = -s;
        }
    }
    if p.a[..n].iter().any(|v| !v.is_finite()) {
        return Err(QpError::BadSize);
    }
    for r in 0..m {
        if !p.b[r].is_finite() || p.c[r][..n].iter().any(|v| !v.is_finite()) {
            return Err(QpError::BadSize);
        }
    }

    // Active set: `act[0..q]` constraint indices, `u_act[0..q]` their multipliers, R
    // (q x q upper triangular) with J's first q columns spanning them.
    let mut act = [0usize; MAX_VARS];
    let mut u_act = [0.0; MAX_VARS];
    let mut rmat: Mat = [[0.0; MAX_VARS]; MAX_VARS];
    let mut q = 0usize;
    let mut iterations = 0u32;
    let mut in_set = [false; MAX_CONSTRAINTS];
    loop {
        // Step 1: the most violated constraint (relative to its scale).
        let mut worst = 0.0;
        let mut pick = None;
        for r in 0..m {
            if in_set[r] {
                continue;
            }
            let cx = dot(n, &p.c[r], &x);
            let scale = 1.0 + libm::fabs(p.b[r]) + libm::fabs(cx);
            let viol = (p.b[r] - cx) / scale;
            if viol > 1e-13 && viol > worst {
                worst = viol;
                pick = Some(r);
            }
        }
        let Some(pc) = pick else {
            break;
        };
        let np = &p.c[pc];
        let mut u_new = 0.0;
        // Step 2 loop: move toward satisfying constraint pc, dropping blockers.
        loop {
            iterations += 1;
            if iterations > MAX_ITERATIONS {
                return Err(QpError::IterationLimit);
            }
            // d = J^T n_p.
            let mut d = [0.0; MAX_VARS];
            for k in 0..n {
                let mut s = 0.0;
                for i in 0..n {
                    s += j[i][k] * np[i];
                }
                d[k] = s;
            }
            // Primal direction z = J2 d2; dual direction r = R^-1 d1.
            let mut z = [0.0; MAX_VARS];
            for (i, zi) in z.iter_mut().enumerate().take(n) {
                let mut s = 0.0;
                for k in q..n {
                    s += j[i][k] * d[k];
                }
                *zi = s;
            }
            let rdir = back_substitute(&rmat, &d, q);
            // Step lengths: t1 keeps the active multipliers >= 0, t2 satisfies pc.
            let mut t1 = f64::INFINITY;
            let mut drop = None;
            for k in 0..q {
                if rdir[k] > 0.0 {
                    let t = u_act[k] / rdir[k];
                    if t < t1 {
                        t1 = t;
                        drop = Some(k);
                    }
                }
            }
            let zn = dot(n, &z, np);
            let nrm = libm::sqrt(dot(n, np, np)) * libm::sqrt(dot(n, &z, &z));
            // z^T n_p = |d2|^2 >= 0: zero (to rounding) when n_p is a combination of the
            // active constraints.
            let z_zero = zn <= 1e-14 * nrm.max(1e-300);
            let t2 = if z_zero {
                f64::INFINITY
            } else {
                (p.b[pc] - dot(n, np, &x)) / zn
            };
            let t = t1.min(t2);
            if !t.is_finite() {
                return Err(QpError::Infeasible);
            }
            if z_zero {
                // A dual step only: the blocker leaves the active set.
                for k in 0..q {
                    u_act[k] -= t * rdir[k];
                }
                u_new += t;
                let k = drop.unwrap_or(0);
                in_set[act[k]] = false;
                drop_constraint(&mut j, &mut rmat, &mut act, &mut u_act, n, &mut q, k);
                continue;
            }
            // A primal and dual step.
            for i in 0..n {
                x[i] += t * z[i];
            }
            for k in 0..q {
                u_act[k] -= t * rdir[k];
            }
            u_new += t;
            if t == t2 {
                // Full step: pc joins the active set. Rotate d so that d[q+1..n] = 0.
                for k in (q + 1..n).rev() {
                    let (c, s, h) = givens(d[k - 1], d[k]);
                    d[k - 1] = h;
                    d[k] = 0.0;
                    rotate_columns(&mut j, n, k - 1, k, c, s);
                }
                for (i, di) in d.iter().enumerate().take(q + 1) {
                    rmat[i][q] = *di;
                }
                act[q] = pc;
                u_act[q] = u_new;
                in_set[pc] = true;
                q += 1;
                break;
            }
            // Partial step: the blocker leaves; keep going toward pc.
            let k = drop.unwrap_or(0);
            in_set[act[k]] = false;
            drop_constraint(&mut j, &mut rmat, &mut act, &mut u_act, n, &mut q, k);
        }
    }
    let mut u = [0.0; MAX_CONSTRAINTS];
    let mut active = [false; MAX_CONSTRAINTS];
    for k in 0..q {
        u[act[k]] = u_act[k].max(0.0);
        active[act[k]] = true;
    }
    Ok(Solution {
        x,
        u,
        active,
        iterations,
    })
}

/// Removes the active constraint at position `k`: shifts R's columns left and restores
/// its triangular form with Givens rotations on rows, applied to J's columns too.
fn drop_constraint(
    j: &mut Mat,
    r: &mut Mat,
    act: &mut [usize; MAX_VARS],
    u: &mut [f64; MAX_VARS],
    n: usize,
    q: &mut usize,
    k: usize,
) {
    let qq = *q;
    for col in k..qq - 1 {
        for row in r.iter_mut().take(qq) {
            row[col] = row[col + 1];
        }
        act[col] = act[col + 1];
        u[col] = u[col + 1];
    }
    for row in r.iter_mut().take(qq) {
        row[qq - 1] = 0.0;
    }
    // R is upper Hessenberg from column k: zero R[i+1][i] for i = k..qq-2.
    for i in k..qq - 1 {
        let (c, s, h) = givens(r[i][i], r[i + 1][i]);
        r[i][i] = h;
        r[i + 1][i] = 0.0;
        for col in i + 1..qq - 1 {
            let (a, b) = (r[i][col], r[i + 1][col]);
            r[i][col] = c * a + s * b;
            r[i + 1][col] = -s * a + c * b;
        }
        rotate_columns(j, n, i, i + 1, c, s);
    }
    *q = qq - 1;
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::SmallRng;
    use rand::{Rng, SeedableRng};

    /// The back-substitution solves `R x = d` (multiplied back) for every size up to
    /// [`MAX_VARS`], reading nothing below the diagonal or past `n`.
    #[test]
    fn back_substitution_inverts_an_upper_triangular_r() {
        let mut rng = SmallRng::seed_from_u64(12);
        for case in 0..2000 {
            let n = 1 + case % MAX_VARS;
            // NaN where the solve must not look.
            let mut r: Mat = [[f64::NAN; MAX_VARS]; MAX_VARS];
            for (i, row) in r.iter_mut().enumerate().take(n) {
                for (k, v) in row.iter_mut().enumerate().take(n).skip(i) {
                    *v = if k == i {
                        rng.random_range(0.5..2.0) * if rng.random_bool(0.5) { 1.0 } else { -1.0 }
                    } else {
                        rng.random_range(-1.0..1.0)
                    };
                }
            }
            let d: [f64; MAX_VARS] = core::array::from_fn(|i| {
                if i < n {
                    rng.random_range(-3.0..3.0)
                } else {
                    f64::NAN
                }
            });
            let x = back_substitute(&r, &d, n);
            for i in 0..n {
                let terms: [f64; MAX_VARS] =
                    core::array::from_fn(|k| if k >= i && k < n { r[i][k] * x[k] } else { 0.0 });
                let scale = d[i].abs() + terms.iter().map(|t| t.abs()).sum::<f64>();
                let got: f64 = terms.iter().sum();
                assert!(
                    (got - d[i]).abs() <= 1e-13 * scale,
                    "case {case}, n = {n}: (R x)[{i}] = {got}, d = {}",
                    d[i]
                );
            }
            assert!(x[n..].iter().all(|&v| v == 0.0), "case {case}: {x:?}");
        }
    }
}
