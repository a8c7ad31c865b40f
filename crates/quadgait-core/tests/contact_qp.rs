//! The contact-aware distribution (`control.distribution = "contact_qp"`): the paper's
//! minimum-norm efforts where those are feasible, every contact limit held, and the
//! closest wrench a real foot can deliver where they are not, checked against Clarabel on
//! a problem assembled here from the legs' statics (force at the foot, moment about the
//! centre of mass, the foot's moment from its centre of pressure), not from the Jacobians.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
};
use nalgebra::{Matrix3, Vector3};
use quadgait_core::contact_qp::{dense_problem, distribute_qp, ActiveConstraint, ContactLimits};
use quadgait_core::kinematics::{attitude_sin_cos, LegFrame};
use quadgait_core::qp::Problem;
use quadgait_core::trunk_control::distribute;
use quadgait_core::{Distribution, Params, Simulator, NUM_LEGS};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

const OFFSETS: [f64; NUM_LEGS] = [0.6, 0.6, -0.6, -0.6];

/// A trunk pose and four feet on the ground: the Jacobians, the foot positions, and
/// which legs stand.
struct Stance {
    q: [f64; 3],
    feet: [f64; NUM_LEGS],
    jac: [Matrix3<f64>; NUM_LEGS],
    on: [bool; NUM_LEGS],
}

fn random_stance(rng: &mut SmallRng) -> Stance {
    let q = [
        0.0,
        rng.random_range(1.0..1.3),
        std::f64::consts::FRAC_PI_2 + rng.random_range(-0.15..0.15),
    ];
    let (s, c) = attitude_sin_cos(q[2]);
    let mut st = Stance {
        q,
        feet: [0.0; NUM_LEGS],
        jac: [Matrix3::zeros(); NUM_LEGS],
        on: [false; NUM_LEGS],
    };
    while !st.on.iter().any(|&x| x) {
        for i in 0..NUM_LEGS {
            st.on[i] = rng.random_bool(0.6);
        }
    }
    for i in 0..NUM_LEGS {
        let (hx, hy) = (q[0] + OFFSETS[i] * s, q[1] - OFFSETS[i] * c);
        let foot = hx + rng.random_range(-0.5..0.5);
        let (dx, dy) = (hx - foot, hy);
        st.feet[i] = foot;
        st.jac[i] = LegFrame::new(dx.atan2(dy), dx.hypot(dy), s, c, OFFSETS[i]).jacobian();
    }
    st
}

fn limits(mu: Option<f64>, half: Option<f64>, fmin: f64) -> ContactLimits {
    ContactLimits {
        min_vertical_force: fmin,
        friction: mu,
        half_foot: half,
        moment_scale: 0.6,
    }
}

fn weight_rhs(rng: &mut SmallRng, spread: f64) -> Vector3<f64> {
    Vector3::new(
        rng.random_range(-1.0..1.0) * spread * 1000.0,
        4905.0 + rng.random_range(-1.0..1.0) * spread * 3000.0,
        rng.random_range(-1.0..1.0) * spread * 2000.0,
    )
}

#[test]
fn where_min_norm_is_feasible_the_qp_is_min_norm() {
    let mut rng = SmallRng::seed_from_u64(14);
    let mut compared = 0;
    let mut worst: f64 = 0.0;
    for _ in 0..20_000 {
        let st = random_stance(&mut rng);
        let rhs = weight_rhs(&mut rng, 0.3);
        for ankle in [true, false] {
            let mn = distribute(&st.jac, st.on, &rhs, ankle);
            // Feasible for the QP's limits: every stance leg kept, pushing, inside the
            // cone and the foot, and the wrench produced exactly.
            let lim = limits(Some(1.5), Some(0.3), 0.0);
            let exact = (0..3).all(|c| (mn.wrench[c] - rhs[c]).abs() < 1e-9 * rhs.norm());
            let ok = exact
                && (0..NUM_LEGS).all(|i| {
                    let [fx, fy] = mn.force[i];
                    !st.on[i]
                        || (mn.active[i]
                            && fy >= 0.0
                            && fx.abs() <= 1.5 * fy
                            && mn.tau[i][2].abs() <= 0.3 * fy)
                });
            if !ok {
                continue;
            }
            compared += 1;
            let qp = distribute_qp(&st.jac, st.on, &rhs, ankle, &lim);
            let scale = rhs.norm();
            for c in 0..3 {
                assert!((qp.efforts.wrench[c] - mn.wrench[c]).abs() <= 1e-7 * scale);
            }
            // The efforts: the regularisation picks, among the efforts that produce the
            // wrench, the minimum-norm ones as eps -> 0; at eps = 1e-9 of the fit's scale
            // they agree to a few 1e-4 where the stance set is nearly degenerate.
            let tnorm: f64 = mn.tau.iter().flatten().map(|t| t * t).sum::<f64>().sqrt();
            for i in 0..NUM_LEGS {
                for j in 0..3 {
                    let d = (qp.efforts.tau[i][j] - mn.tau[i][j]).abs();
                    worst = worst.max(d / tnorm);
                    assert!(
                        d <= 1e-3 * tnorm,
                        "leg {i} effort {j}: {} vs {}",
                        qp.efforts.tau[i][j],
                        mn.tau[i][j]
                    );
                }
            }
            assert!(
                qp.active.iter().all(|&a| a == 0),
                "a limit binds: {:?}",
                qp.active
            );
        }
    }
    eprintln!("{compared} cases; worst relative effort difference {worst:e}");
    assert!(compared > 2000, "only {compared} feasible cases");
}

/// Clarabel on the same distribution in force variables: per stance leg (F_X, F_Y, M)
/// with M the ground's moment on the foot (counter-clockwise), its wrench on the trunk
/// (F_X, F_Y, (P - C) x F + M), the limits F_Y >= f_min, |F_X| <= mu F_Y,
/// |M| <= F_Y L / 2 (the centre of pressure on the foot). Returns the wrench produced.
fn clarabel_wrench(st: &Stance, rhs: &Vector3<f64>, ankle: bool, lim: &ContactLimits) -> [f64; 3] {
    let legs: Vec<usize> = (0..NUM_LEGS).filter(|&i| st.on[i]).collect();
    let nv = if ankle { 3 } else { 2 };
    let n = legs.len() * nv;
    // Wrench rows: w = A x.
    let mut a = vec![vec![0.0; n]; 3];
    for (s, &i) in legs.iter().enumerate() {
        let (px, py) = (st.feet[i] - st.q[0], 0.0 - st.q[1]);
        a[0][s * nv] = 1.0;
        a[1][s * nv + 1] = 1.0;
        a[2][s * nv] = -py; // (P - C) x F = px F_Y - py F_X
        a[2][s * nv + 1] = px;
        if ankle {
            a[2][s * nv + 2] = 1.0;
        }
    }
    let w = [1.0, 1.0, 1.0 / (lim.moment_scale * lim.moment_scale)];
    let mut p = vec![vec![0.0; n]; n];
    let mut q = vec![0.0; n];
    for u in 0..n {
        for v in 0..n {
            p[u][v] = (0..3).map(|c| a[c][u] * w[c] * a[c][v]).sum::<f64>();
        }
        p[u][u] += 1e-12;
        // In kilonewtons: Clarabel's tolerances are absolute as well as relative.
        q[u] = -(0..3)
            .map(|c| a[c][u] * w[c] * rhs[c] / 1000.0)
            .sum::<f64>();
    }
    // G x <= h.
    let (mut g, mut h) = (vec![], vec![]);
    for s in 0..legs.len() {
        let mut row = vec![0.0; n];
        row[s * nv + 1] = -1.0;
        g.push(row);
        h.push(-lim.min_vertical_force / 1000.0);
        if let Some(mu) = lim.friction {
            for sign in [1.0, -1.0] {
                let mut row = vec![0.0; n];
                row[s * nv] = sign;
                row[s * nv + 1] = -mu;
                g.push(row);
                h.push(0.0);
            }
        }
        if let (true, Some(half)) = (ankle, lim.half_foot) {
            for sign in [1.0, -1.0] {
                let mut row = vec![0.0; n];
                row[s * nv + 2] = sign;
                row[s * nv + 1] = -half;
                g.push(row);
                h.push(0.0);
            }
        }
    }
    let csc = |rows: &[Vec<f64>], triu: bool| {
        let (mut colptr, mut rowval, mut nzval) = (vec![0], vec![], vec![]);
        for c in 0..n {
            for (r, row) in rows.iter().enumerate() {
                if (!triu || r <= c) && row[c] != 0.0 {
                    rowval.push(r);
                    nzval.push(row[c]);
                }
            }
            colptr.push(rowval.len());
        }
        CscMatrix::new(rows.len(), n, colptr, rowval, nzval)
    };
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-9)
        .tol_gap_rel(1e-9)
        .tol_feas(1e-9)
        .build()
        .unwrap();
    let cones = [NonnegativeConeT(h.len())];
    let mut solver =
        DefaultSolver::new(&csc(&p, true), &q, &csc(&g, false), &h, &cones, settings).unwrap();
    solver.solve();
    assert!(
        matches!(
            solver.solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ),
        "clarabel: {:?}",
        solver.solution.status
    );
    let x = &solver.solution.x;
    let mut out = [0.0; 3];
    for (c, o) in out.iter_mut().enumerate() {
        *o = 1000.0 * (0..n).map(|u| a[c][u] * x[u]).sum::<f64>();
    }
    out
}

#[test]
fn limits_hold_and_the_wrench_is_the_closest_one_a_foot_can_deliver() {
    let mut rng = SmallRng::seed_from_u64(1996);
    let mut short = 0;
    let mut worst_fit: f64 = 0.0;
    let mut kinds = 0u8;
    for case in 0..3000 {
        let st = random_stance(&mut rng);
        let rhs = weight_rhs(&mut rng, 1.0);
        let ankle = rng.random_bool(0.6);
        let lim = limits(
            Some(rng.random_range(0.2..1.0)),
            Some(rng.random_range(0.02..0.1)),
            rng.random_range(0.0..300.0),
        );
        let qp = distribute_qp(&st.jac, st.on, &rhs, ankle, &lim);
        for i in 0..NUM_LEGS {
            let [fx, fy] = qp.efforts.force[i];
            if !st.on[i] {
                assert_eq!(qp.efforts.tau[i], [0.0; 3]);
                continue;
            }
            let tol = 1e-7 * rhs.norm();
            assert!(fy >= lim.min_vertical_force - tol, "case {case}: F_Y {fy}");
            assert!(
                fx.abs() <= lim.friction.unwrap() * fy + tol,
                "case {case}: friction"
            );
            let ta = qp.efforts.tau[i][2];
            if ankle {
                assert!(
                    ta.abs() <= lim.half_foot.unwrap() * fy + tol,
                    "case {case}: CoP"
                );
            } else {
                assert_eq!(ta, 0.0);
            }
            kinds |= qp.active[i];
        }
        // The shortfall is the PD wrench minus the wrench produced.
        for c in 0..3 {
            assert_eq!(qp.shortfall[c], rhs[c] - qp.efforts.wrench[c]);
        }
        let scale = rhs.norm();
        let sn =
            (qp.shortfall[0].powi(2) + qp.shortfall[1].powi(2) + (qp.shortfall[2] / 0.6).powi(2))
                .sqrt();
        short += usize::from(sn > 1e-6 * scale);
        // Clarabel's closest wrench, from the statics: the same to its tolerance.
        let wr = clarabel_wrench(&st, &rhs, ankle, &lim);
        let d = ((qp.efforts.wrench[0] - wr[0]).powi(2)
            + (qp.efforts.wrench[1] - wr[1]).powi(2)
            + ((qp.efforts.wrench[2] - wr[2]) / 0.6).powi(2))
        .sqrt();
        assert!(
            d <= 1e-5 * scale,
            "case {case}: wrench {:?} vs clarabel {wr:?}",
            qp.efforts.wrench
        );
        // The fit |S (wrench - rhs)|^2, the objective but for the regularisations (1e-9
        // of the fit's scale here, 1e-12 there): the same to 1e-8 of |S rhs|^2, and
        // never worse than Clarabel's by more than that.
        let fit = |w: &[f64; 3]| {
            (w[0] - rhs[0]).powi(2) + (w[1] - rhs[1]).powi(2) + ((w[2] - rhs[2]) / 0.6).powi(2)
        };
        let w2 = rhs[0].powi(2) + rhs[1].powi(2) + (rhs[2] / 0.6).powi(2);
        let (fq, fc) = (fit(&qp.efforts.wrench), fit(&wr));
        worst_fit = worst_fit.max((fq - fc).abs() / w2);
        assert!(
            (fq - fc).abs() <= 1e-8 * w2,
            "case {case}: fit {fq:e} vs clarabel's {fc:e}"
        );
    }
    eprintln!("worst fit difference from clarabel's, over |S rhs|^2: {worst_fit:e}");
    // Both kinds of case were drawn, and every limit was binding somewhere.
    assert!(short > 300 && short < 2900, "{short} cases short");
    for k in [
        ActiveConstraint::MinVertical,
        ActiveConstraint::FrictionForward,
        ActiveConstraint::FrictionBackward,
        ActiveConstraint::Heel,
        ActiveConstraint::Toe,
    ] {
        assert!(kinds & k as u8 != 0, "{k:?} never binds");
    }
}

#[test]
fn a_trot_on_real_feet_holds_with_the_qp_and_reports_no_shortfall_at_steady_state() {
    let mut p = Params::default();
    p.control.distribution = Distribution::ContactQp;
    p.body.friction = Some(0.8);
    p.body.foot_length = Some(0.15);
    let mut sim = Simulator::new(p, "trot", 3.0).unwrap();
    let mut worst_cop: f64 = 0.0;
    for _ in 0..5000 {
        let r = sim.step(3.0).unwrap();
        assert!(
            r.halt().is_none(),
            "halted at {}: {:?}",
            r.diagnostics.time,
            r.halt()
        );
        for l in &r.diagnostics.legs {
            if l.active && l.force[1] > 0.0 {
                worst_cop = worst_cop.max(l.tau[2].abs() / l.force[1]);
                assert!(l.friction_ratio <= 0.8 + 1e-9);
            }
        }
    }
    assert!(worst_cop <= 0.075 + 1e-9, "{worst_cop}");
    assert!((sim.data.plant.velocity[0] - 3.0).abs() < 0.05);
}

/// The efforts of the dense problem's minimiser ([`quadgait_core::qp::solve`], itself
/// checked against Clarabel and the KKT conditions in tests/qp.rs), leg by leg.
fn dense_efforts(
    st: &Stance,
    rhs: &Vector3<f64>,
    ankle: bool,
    lim: &ContactLimits,
) -> [[f64; 3]; NUM_LEGS] {
    let (p, _) = dense_problem(&st.jac, st.on, rhs, ankle, lim);
    let sol = quadgait_core::qp::solve(&p).expect("dense solve");
    let nv = if ankle { 3 } else { 2 };
    let mut out = [[0.0; 3]; NUM_LEGS];
    let mut slot = 0;
    for (i, o) in out.iter_mut().enumerate() {
        if st.on[i] {
            o[..nv].copy_from_slice(&sol.x[slot * nv..(slot + 1) * nv]);
            slot += 1;
        }
    }
    out
}

#[test]
fn the_solution_satisfies_the_kkt_conditions_and_matches_the_dense_solver() {
    let mut rng = SmallRng::seed_from_u64(2026);
    let (mut binding, mut skipped, mut loose) = (0, 0, 0);
    let mut worst_pg = [0.0f64; 3];
    let (mut worst_kkt, mut worst_dx, mut worst_w, mut worst_dense): (f64, f64, f64, f64) =
        (0.0, 0.0, 0.0, 0.0);
    for case in 0..20_000 {
        let st = random_stance(&mut rng);
        let spread = rng.random_range(0.0..1.5);
        let rhs = weight_rhs(&mut rng, spread);
        let ankle = rng.random_bool(0.6);
        let mu = rng.random_bool(0.8).then(|| rng.random_range(0.05..1.2));
        let half = rng.random_bool(0.8).then(|| rng.random_range(0.01..0.15));
        let fmin = if rng.random_bool(0.3) {
            0.0
        } else {
            rng.random_range(0.0..800.0)
        };
        let lim = limits(mu, half, fmin);
        let qp = distribute_qp(&st.jac, st.on, &rhs, ankle, &lim);
        let (p, kinds) = dense_problem(&st.jac, st.on, &rhs, ankle, &lim);
        let n = p.n;
        let nv = if ankle { 3 } else { 2 };
        let legs: Vec<usize> = (0..NUM_LEGS).filter(|&i| st.on[i]).collect();
        // A leg left unloaded has its efforts zeroed, which moves them off the
        // minimiser by up to that load: such cases are skipped.
        let zeroed = legs.iter().any(|&i| {
            !qp.efforts.active[i] && qp.efforts.tau[i] == [0.0; 3] && {
                let x = &dense_efforts(&st, &rhs, ankle, &lim)[i];
                x.iter().any(|&t| t != 0.0) && x.iter().map(|t| t.abs()).sum::<f64>() > 1e-9
            }
        });
        if zeroed {
            skipped += 1;
            continue;
        }
        binding += usize::from(qp.iterations > 0);
        let x: Vec<f64> = legs
            .iter()
            .flat_map(|&i| qp.efforts.tau[i][..nv].to_vec())
            .collect();
        // Stationarity G x + a = C_A^T u on the reported active set, u >= 0 by least
        // squares; every limit kept; the active ones at equality.
        let grad: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|k| p.g[i][k] * x[k]).sum::<f64>() + p.a[i])
            .collect();
        let scale = norm(&grad).max(norm(&p.a[..n])).max(1e-300);
        let act: Vec<usize> = (0..p.m)
            .filter(|&j| qp.active[legs[kinds[j].0]] & kinds[j].1 as u8 != 0)
            .collect();
        let (u, r) = least_squares(
            &act.iter()
                .map(|&j| p.c[j][..n].to_vec())
                .collect::<Vec<_>>(),
            &grad,
        );
        let res = norm(&r) / scale;
        worst_kkt = worst_kkt.max(res);
        assert!(
            res <= 1e-9,
            "case {case}: stationarity {res:e}, active {:?}",
            qp.active
        );
        for &ui in u.iter() {
            assert!(ui >= -1e-9 * scale, "case {case}: multiplier {ui:e}");
        }
        for j in 0..p.m {
            // (To the rounding of its terms.)
            let cx: f64 = (0..n).map(|k| p.c[j][k] * x[k]).sum();
            let cscale = 1.0 + p.b[j].abs() + (0..n).map(|k| (p.c[j][k] * x[k]).abs()).sum::<f64>();
            assert!(
                cx - p.b[j] >= -1e-10 * cscale,
                "case {case}: limit {j} violated by {:e} of {cscale:e}",
                cx - p.b[j]
            );
            if act.contains(&j) {
                assert!(
                    (cx - p.b[j]).abs() <= 1e-9 * cscale,
                    "case {case}: {j} not at its bound: {:e} of {cscale:e}",
                    cx - p.b[j]
                );
            }
        }
        // The minimiser on the reported active set by a stable route that never forms G:
        // x = x_p + N z, N an orthonormal basis of what the active rows leave free, z the
        // least-squares solution of [B N; sqrt(eps) I] z = [c - B x_p; 0] (B = S A,
        // c = S w). Along directions the fit barely sees, the efforts are set at the
        // scale of eps, where rounding moves any f64 method's answer by up to about
        // 1e-16 / 1e-9 of it (the gradient on the free space, over eps |x|, is near 1e-7
        // at the reference itself): the efforts must be the reference's to 1e-6, most
        // to 1e-9. The dense solver (which factors G, of condition about 1e9) is
        // reported beside them.
        let dense = dense_efforts(&st, &rhs, ankle, &lim);
        let xd: Vec<f64> = legs.iter().flat_map(|&i| dense[i][..nv].to_vec()).collect();
        let (xr, pgs) = reference_minimiser(&p, &act, &st, &rhs, ankle, &[&x, &xd]);
        let xnorm = norm(&xr).max(1e-12 * rhs.norm());
        let dx = norm(&x.iter().zip(&xr).map(|(a, b)| a - b).collect::<Vec<_>>()) / xnorm;
        worst_dx = worst_dx.max(dx);
        assert!(
            dx <= 1e-6,
            "case {case}: efforts {dx:e} from the reference; projected gradients (reference, \
             qp, dense) {pgs:?}; iterations {} active {:?} ankle {ankle} on {:?}",
            qp.iterations,
            qp.active,
            st.on
        );
        loose += usize::from(dx > 1e-9);
        worst_pg[0] = worst_pg[0].max(pgs[0]);
        worst_pg[1] = worst_pg[1].max(pgs[1]);
        worst_pg[2] = worst_pg[2].max(pgs[2]);
        worst_dense = worst_dense
            .max(norm(&xd.iter().zip(&xr).map(|(a, b)| a - b).collect::<Vec<_>>()) / xnorm);
        let mut wd = Vector3::zeros();
        for &i in &legs {
            wd += st.jac[i].tr_mul(&Vector3::from(dense[i]));
        }
        let dw = (0..3)
            .map(|c| (qp.efforts.wrench[c] - wd[c]).abs())
            .fold(0.0, f64::max)
            / rhs.norm();
        worst_w = worst_w.max(dw);
        assert!(
            dw <= 1e-9,
            "case {case}: wrench {:?} vs dense {wd:?}",
            qp.efforts.wrench
        );
    }
    eprintln!(
        "{binding} binding, {skipped} skipped, {loose} beyond 1e-9 of the reference; worst \
         stationarity {worst_kkt:e}, efforts from the reference {worst_dx:e} (the dense \
         solver's {worst_dense:e}), wrench from the dense solver's {worst_w:e}; projected \
         gradients over eps |x| (reference, qp, dense) {worst_pg:?}"
    );
    assert!(binding > 5000, "{binding}");
    assert!(loose < 2000, "{loose} cases beyond 1e-9 of the reference");
}

/// The minimiser of `|S (A x - w)|^2 + eps |x|^2` (MODEL.md section 6: A's columns the
/// stance legs' Jacobian rows, `S = diag(1, 1, 1 / 0.6)`, eps 1e-9 of the fit's largest
/// diagonal entry) with the rows `act` of the dense problem `p` held as equalities,
/// without forming its Hessian.
fn reference_minimiser(
    p: &Problem,
    act: &[usize],
    st: &Stance,
    w: &Vector3<f64>,
    ankle: bool,
    others: &[&[f64]],
) -> (Vec<f64>, Vec<f64>) {
    let n = p.n;
    let nv = if ankle { 3 } else { 2 };
    let sd = [1.0, 1.0, 1.0 / 0.6];
    let legs: Vec<usize> = (0..NUM_LEGS).filter(|&i| st.on[i]).collect();
    let b: Vec<Vec<f64>> = (0..3)
        .map(|e| {
            legs.iter()
                .flat_map(|&i| (0..nv).map(move |v| sd[e] * st.jac[i][(v, e)]))
                .collect()
        })
        .collect();
    let c: Vec<f64> = (0..3).map(|e| sd[e] * w[e]).collect();
    let largest = (0..n)
        .map(|v| (0..3).map(|e| b[e][v] * b[e][v]).sum::<f64>())
        .fold(0.0, f64::max);
    let eps = 1e-9 * largest;
    // Orthonormal rows of the active set, then the complement from the unit vectors.
    let rows: Vec<Vec<f64>> = act.iter().map(|&j| p.c[j][..n].to_vec()).collect();
    let mut basis: Vec<Vec<f64>> = vec![];
    for v in rows.iter().cloned().chain((0..n).map(|k| {
        let mut e = vec![0.0; n];
        e[k] = 1.0;
        e
    })) {
        let mut v = v;
        for _ in 0..2 {
            for q in &basis {
                let d: f64 = q.iter().zip(&v).map(|(a, b)| a * b).sum();
                v.iter_mut().zip(q).for_each(|(a, b)| *a -= d * b);
            }
        }
        let h = norm(&v);
        if h > 1e-6 {
            basis.push(v.iter().map(|a| a / h).collect());
        }
    }
    let (qa, nb) = basis.split_at(rows.len());
    // x_p: least norm on the active rows (in span qa): C (qa^T y) = b.
    let (y, _) = least_squares(
        &qa.iter()
            .map(|q| {
                rows.iter()
                    .map(|r| r.iter().zip(q).map(|(a, b)| a * b).sum())
                    .collect()
            })
            .collect::<Vec<Vec<f64>>>(),
        &act.iter().map(|&j| p.b[j]).collect::<Vec<_>>(),
    );
    let mut xp = vec![0.0; n];
    for (q, yi) in qa.iter().zip(&y) {
        xp.iter_mut().zip(q).for_each(|(a, b)| *a += yi * b);
    }
    // [B N; sqrt(eps) I] z = [c - B x_p; -sqrt(eps) x_p] (N^T x_p = 0).
    let se = eps.sqrt();
    let bx = |x: &[f64]| -> Vec<f64> {
        b.iter()
            .map(|row| row.iter().zip(x).map(|(a, b)| a * b).sum())
            .collect()
    };
    let cols: Vec<Vec<f64>> = nb
        .iter()
        .enumerate()
        .map(|(k, nv)| {
            let mut col = bx(nv);
            col.extend((0..nb.len()).map(|l| if l == k { se } else { 0.0 }));
            col
        })
        .collect();
    let bxp = bx(&xp);
    let mut rhs: Vec<f64> = (0..3).map(|e| c[e] - bxp[e]).collect();
    rhs.extend(std::iter::repeat_n(0.0, nb.len()));
    let (z, _) = least_squares(&cols, &rhs);
    let mut x = xp;
    for (nv, zi) in nb.iter().zip(&z) {
        x.iter_mut().zip(nv).for_each(|(a, b)| *a += zi * b);
    }
    // The gradient eps x + B^T (B x - c) on the free space, over eps |x|: zero at the
    // minimiser, for x and each of `others`.
    let pg = |x: &[f64]| -> f64 {
        let bxx = bx(x);
        let r: Vec<f64> = (0..3).map(|e| bxx[e] - c[e]).collect();
        let g: Vec<f64> = (0..n)
            .map(|k| eps * x[k] + (0..3).map(|e| b[e][k] * r[e]).sum::<f64>())
            .collect();
        let ng: f64 = nb
            .iter()
            .map(|q| q.iter().zip(&g).map(|(a, b)| a * b).sum::<f64>().powi(2))
            .sum::<f64>()
            .sqrt();
        ng / (eps * norm(x)).max(1e-300)
    };
    let mut gs = vec![pg(&x)];
    gs.extend(others.iter().map(|o| pg(o)));
    (x, gs)
}

/// The coefficients u of `sum_j u_j cols[j]` nearest to `g` (modified Gram-Schmidt; the
/// columns independent) and the residual.
fn least_squares(cols: &[Vec<f64>], g: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let k = cols.len();
    let mut q: Vec<Vec<f64>> = vec![];
    let mut r = vec![vec![0.0; k]; k];
    for (j, c) in cols.iter().enumerate() {
        let mut v = c.clone();
        for (l, ql) in q.iter().enumerate() {
            let d: f64 = ql.iter().zip(&v).map(|(a, b)| a * b).sum();
            r[l][j] = d;
            v.iter_mut().zip(ql).for_each(|(a, b)| *a -= d * b);
        }
        let h = norm(&v);
        assert!(h > 1e-9 * norm(c), "dependent active rows");
        r[j][j] = h;
        q.push(v.iter().map(|a| a / h).collect());
    }
    let mut res = g.to_vec();
    let mut qg = vec![0.0; k];
    for (l, ql) in q.iter().enumerate() {
        qg[l] = ql.iter().zip(&res).map(|(a, b)| a * b).sum();
        res.iter_mut().zip(ql).for_each(|(a, b)| *a -= qg[l] * b);
    }
    let mut u = vec![0.0; k];
    for j in (0..k).rev() {
        u[j] = (qg[j] - (j + 1..k).map(|l| r[j][l] * u[l]).sum::<f64>()) / r[j][j];
    }
    (u, res)
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

#[test]
fn non_finite_input_produces_no_force_and_never_panics() {
    let mut rng = SmallRng::seed_from_u64(7);
    let st = random_stance(&mut rng);
    let lim = limits(Some(0.8), Some(0.075), 0.0);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let rhs = Vector3::new(0.0, bad, 0.0);
        let qp = distribute_qp(&st.jac, [true; NUM_LEGS], &rhs, true, &lim);
        assert_eq!(qp.efforts.active, [false; NUM_LEGS]);
        assert_eq!(qp.efforts.tau, [[0.0; 3]; NUM_LEGS]);
        let mut jac = st.jac;
        jac[1][(0, 1)] = bad;
        let rhs = Vector3::new(100.0, 4905.0, 50.0);
        let qp = distribute_qp(&jac, [true; NUM_LEGS], &rhs, true, &lim);
        assert_eq!(qp.efforts.active, [false; NUM_LEGS]);
        assert_eq!(qp.shortfall, [100.0, 4905.0, 50.0]);
    }
}
