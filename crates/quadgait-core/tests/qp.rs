//! The dense QP solver (src/qp.rs) against Clarabel, an interior-point solver sharing no
//! code or method with it, and against the KKT conditions, on random problems of every
//! size it takes.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
};
use quadgait_core::qp::{solve, Problem, QpError, MAX_CONSTRAINTS, MAX_VARS};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

/// A dense matrix (rows) as Clarabel's CSC, keeping the upper triangle if `triu`.
fn csc(rows: &[Vec<f64>], ncols: usize, triu: bool) -> CscMatrix<f64> {
    let (mut colptr, mut rowval, mut nzval) = (vec![0], vec![], vec![]);
    for c in 0..ncols {
        for (r, row) in rows.iter().enumerate() {
            if (!triu || r <= c) && row[c] != 0.0 {
                rowval.push(r);
                nzval.push(row[c]);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(rows.len(), ncols, colptr, rowval, nzval)
}

/// Clarabel's minimiser of `p`: `c x >= b` as `-c x + s = -b`, `s >= 0`.
fn clarabel(p: &Problem) -> Vec<f64> {
    let n = p.n;
    let g: Vec<Vec<f64>> = (0..n).map(|i| p.g[i][..n].to_vec()).collect();
    let a: Vec<Vec<f64>> = (0..p.m)
        .map(|j| p.c[j][..n].iter().map(|v| -v).collect())
        .collect();
    let b: Vec<f64> = (0..p.m).map(|j| -p.b[j]).collect();
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .max_iter(200)
        .build()
        .unwrap();
    let cones = [NonnegativeConeT(p.m)];
    let mut s = DefaultSolver::new(
        &csc(&g, n, true),
        &p.a[..n],
        &csc(&a, n, false),
        &b,
        &cones,
        settings,
    )
    .unwrap();
    s.solve();
    assert!(
        matches!(
            s.solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ),
        "clarabel: {:?}",
        s.solution.status
    );
    s.solution.x.clone()
}

/// A random strictly convex problem with a known feasible point; `tight` of its
/// constraints pass through that point (so some are active at the minimum).
fn random_problem(rng: &mut SmallRng, n: usize, m: usize) -> Problem {
    let mut p = Problem {
        n,
        m,
        ..Problem::default()
    };
    let scale = 10f64.powf(rng.random_range(-2.0..3.0));
    let b: Vec<Vec<f64>> = (0..n)
        .map(|_| (0..n).map(|_| rng.random_range(-1.0..1.0)).collect())
        .collect();
    for i in 0..n {
        for k in 0..n {
            let mut s = if i == k { 0.05 } else { 0.0 };
            for row in &b {
                s += row[i] * row[k];
            }
            p.g[i][k] = s * scale;
        }
        p.a[i] = rng.random_range(-10.0..10.0) * scale;
    }
    let x0: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
    for j in 0..m {
        let mut cx = 0.0;
        for k in 0..n {
            p.c[j][k] = rng.random_range(-1.0..1.0);
            cx += p.c[j][k] * x0[k];
        }
        let slack = if rng.random_bool(0.4) {
            0.0
        } else {
            rng.random_range(0.0..1.0)
        };
        p.b[j] = cx - slack;
    }
    p
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

#[test]
fn random_problems_match_clarabel_and_satisfy_kkt() {
    let mut rng = SmallRng::seed_from_u64(20261217);
    let mut active_seen = 0;
    let mut worst_dx: f64 = 0.0;
    for case in 0..3000 {
        let n = rng.random_range(1..=MAX_VARS);
        let m = rng.random_range(0..=MAX_CONSTRAINTS);
        let p = random_problem(&mut rng, n, m);
        let s = solve(&p).unwrap_or_else(|e| panic!("case {case}: {e:?}"));
        let x = &s.x[..n];
        // KKT: G x + a = sum u_j c_j, c x >= b, u >= 0, u_j (c_j x - b_j) = 0.
        let mut grad: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|k| p.g[i][k] * x[k]).sum::<f64>() + p.a[i])
            .collect();
        let scale = norm(&grad).max(norm(&p.a[..n])).max(1.0);
        for j in 0..m {
            for i in 0..n {
                grad[i] -= s.u[j] * p.c[j][i];
            }
            let cx: f64 = (0..n).map(|k| p.c[j][k] * x[k]).sum();
            let cscale = 1.0 + p.b[j].abs() + cx.abs();
            assert!(
                cx - p.b[j] >= -1e-10 * cscale,
                "case {case}: constraint {j} violated"
            );
            assert!(s.u[j] >= 0.0);
            assert!(
                (s.u[j] * (cx - p.b[j])).abs() <= 1e-9 * scale * cscale,
                "case {case}: complementarity of {j}"
            );
            active_seen += usize::from(s.active[j]);
        }
        assert!(
            norm(&grad) <= 1e-9 * scale,
            "case {case}: stationarity {}",
            norm(&grad)
        );
        // Clarabel's minimiser: the same point (the minimiser of a strictly convex QP is
        // unique). An interior-point method stops short of the boundary (slacks of about
        // 1e-7 on constraints that are active), so its objective is the sharp comparison
        // (to 1e-8 relative, and never below this solver's: the KKT point is the
        // minimum), its point the loose one.
        let xr = clarabel(&p);
        let f = |x: &[f64]| -> f64 {
            (0..n)
                .map(|i| 0.5 * x[i] * (0..n).map(|k| p.g[i][k] * x[k]).sum::<f64>() + p.a[i] * x[i])
                .sum()
        };
        let (fo, fr) = (f(x), f(&xr));
        let ftol = 1e-8 * (1.0 + fo.abs());
        assert!(
            (fo - fr).abs() <= ftol,
            "case {case}: objective {fo} vs clarabel's {fr}"
        );
        assert!(
            fo <= fr + 1e-10 * (1.0 + fo.abs()),
            "case {case}: clarabel found lower"
        );
        let d: Vec<f64> = x.iter().zip(&xr).map(|(a, b)| a - b).collect();
        worst_dx = worst_dx.max(norm(&d) / (1.0 + norm(&xr)));
        assert!(
            norm(&d) <= 1e-5 * (1.0 + norm(&xr)),
            "case {case}: |x - x_clarabel| = {:e}",
            norm(&d)
        );
    }
    eprintln!("worst relative distance to clarabel's point: {worst_dx:e}");
    // Most cases agree far closer than the bound.
    assert!(worst_dx < 1e-5, "{worst_dx:e}");
    assert!(
        active_seen > 3000,
        "only {active_seen} active constraints in all cases"
    );
}

#[test]
fn the_unconstrained_minimum_is_taken_when_it_is_feasible() {
    let mut p = Problem {
        n: 2,
        m: 1,
        ..Problem::default()
    };
    p.g[0][0] = 2.0;
    p.g[1][1] = 4.0;
    p.a = [-2.0, -4.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    p.c[0][0] = 1.0;
    p.b[0] = -5.0; // x0 >= -5: loose
    let s = solve(&p).unwrap();
    assert!((s.x[0] - 1.0).abs() < 1e-15 && (s.x[1] - 1.0).abs() < 1e-15);
    assert_eq!(s.iterations, 0);
    // x0 + x1 >= 4: the minimum of (x0-1)^2 + 2 (x1-1)^2 on that line is x = (7/3, 5/3).
    p.c[0] = [1.0; MAX_VARS];
    p.b[0] = 4.0;
    let s = solve(&p).unwrap();
    assert!((s.x[0] - 7.0 / 3.0).abs() < 1e-15 && (s.x[1] - 5.0 / 3.0).abs() < 1e-15);
    assert!(s.active[0] && (s.u[0] - 8.0 / 3.0).abs() < 1e-14);
}

#[test]
fn infeasible_indefinite_and_oversized_problems_are_refused() {
    let mut p = Problem {
        n: 1,
        m: 2,
        ..Problem::default()
    };
    p.g[0][0] = 1.0;
    p.c[0][0] = 1.0;
    p.b[0] = 1.0; // x >= 1
    p.c[1][0] = -1.0;
    p.b[1] = 0.0; // x <= 0
    assert_eq!(solve(&p), Err(QpError::Infeasible));
    p.m = 0;
    p.g[0][0] = -1.0;
    assert_eq!(solve(&p), Err(QpError::NotPositiveDefinite));
    p.g[0][0] = f64::NAN;
    assert_eq!(solve(&p), Err(QpError::NotPositiveDefinite));
    p.g[0][0] = 1.0;
    p.a[0] = f64::NAN;
    assert_eq!(solve(&p), Err(QpError::BadSize));
    p.n = MAX_VARS + 1;
    assert_eq!(solve(&p), Err(QpError::BadSize));
}
