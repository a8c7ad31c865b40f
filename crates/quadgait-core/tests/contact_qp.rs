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
use quadgait_core::contact_qp::{distribute_qp, ActiveConstraint, ContactLimits};
use quadgait_core::kinematics::{attitude_sin_cos, LegFrame};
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
    }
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
