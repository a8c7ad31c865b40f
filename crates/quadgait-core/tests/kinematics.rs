//! The leg Jacobian, the leg force and the minimum-norm solve against independent truth.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use quadgait_core::kinematics::{hip_position, leg_force, LegFrame};
use quadgait_core::trunk_control::{distribute, pseudo_solve};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

/// Joint coordinates `[theta + psi, r, theta]` of a leg whose foot is fixed at `foot`,
/// computed from geometry alone.
fn joint_coordinates(q: &[f64; 3], l: f64, foot: [f64; 2]) -> Vector3<f64> {
    let h = hip_position(q, l);
    let (dx, dy) = (h[0] - foot[0], h[1] - foot[1]);
    let theta = dx.atan2(dy);
    Vector3::new(theta + q[2], (dx * dx + dy * dy).sqrt(), theta)
}

struct Pose {
    q: [f64; 3],
    l: f64,
    theta: f64,
    r: f64,
}

fn random_pose(rng: &mut SmallRng) -> Pose {
    Pose {
        q: [
            rng.random_range(-5.0..5.0),
            rng.random_range(0.8..1.5),
            rng.random_range(1.2..1.9),
        ],
        l: if rng.random_bool(0.5) {
            rng.random_range(0.3..0.9)
        } else {
            -rng.random_range(0.3..0.9)
        },
        theta: rng.random_range(-1.0..1.0),
        r: rng.random_range(0.7..1.6),
    }
}

fn frame(p: &Pose) -> LegFrame {
    LegFrame::new(p.theta, p.r, p.q[2].sin(), p.q[2].cos(), p.l)
}

fn foot_of(p: &Pose) -> [f64; 2] {
    let h = hip_position(&p.q, p.l);
    [h[0] - p.r * p.theta.sin(), h[1] - p.r * p.theta.cos()]
}

#[test]
fn jacobian_matches_central_finite_differences() {
    let mut rng = SmallRng::seed_from_u64(7);
    for _ in 0..500 {
        let p = random_pose(&mut rng);
        let foot = foot_of(&p);
        let j = frame(&p).jacobian();
        let h = 1e-6;
        for k in 0..3 {
            let (mut qp, mut qm) = (p.q, p.q);
            qp[k] += h;
            qm[k] -= h;
            let fd =
                (joint_coordinates(&qp, p.l, foot) - joint_coordinates(&qm, p.l, foot)) / (2.0 * h);
            for row in 0..3 {
                let err = (fd[row] - j[(row, k)]).abs();
                assert!(
                    err < 1e-7 * (1.0 + j[(row, k)].abs()),
                    "J[{row},{k}] = {} but FD {}",
                    j[(row, k)],
                    fd[row]
                );
            }
        }
    }
}

/// Free-body balance of the massless leg, derived without the Jacobian: the ground force
/// `f` on the foot satisfies `u . f = T_k` (axial, u from foot to hip) and the moment
/// balance about the hip `(P - H) x f = T_h + T_a`; the trunk receives `f` at the hip plus
/// the hip torque `T_h`.
fn free_body(p: &Pose, tau: &Vector3<f64>) -> Vector3<f64> {
    let (st, ct) = p.theta.sin_cos();
    let u = [st, ct];
    let n = [-ct, st]; // u x n = 1
    let c = -(tau[0] + tau[2]) / p.r; // u x f
    let f = [tau[1] * u[0] + c * n[0], tau[1] * u[1] + c * n[1]];
    let h = hip_position(&p.q, p.l);
    let arm = [h[0] - p.q[0], h[1] - p.q[1]];
    let moment = arm[0] * f[1] - arm[1] * f[0] + tau[0];
    Vector3::new(f[0], f[1], moment)
}

#[test]
fn jacobian_transpose_equals_free_body_balance() {
    let mut rng = SmallRng::seed_from_u64(11);
    for _ in 0..500 {
        let p = random_pose(&mut rng);
        let tau = Vector3::new(
            rng.random_range(-500.0..500.0),
            rng.random_range(-5e3..5e3),
            rng.random_range(-500.0..500.0),
        );
        let j = frame(&p).jacobian();
        let w = j.tr_mul(&tau);
        let fb = free_body(&p, &tau);
        assert!(
            (w - fb).norm() < 1e-9 * (1.0 + fb.norm()),
            "J^T tau {w} vs free body {fb}"
        );
        let f = leg_force(&j, &tau);
        assert_eq!([f[0], f[1]], [w[0], w[1]]);
    }
}

/// Stacks the Jacobians of the legs in `set` into `J_s^T` (3 x 12, zero columns for the
/// others) and returns its SVD pseudo-inverse applied to `rhs`.
fn svd_min_norm(
    jac: &[Matrix3<f64>; 4],
    set: [bool; 4],
    rhs: &Vector3<f64>,
    ankle: bool,
) -> SVector<f64, 12> {
    let mut jst = SMatrix::<f64, 3, 12>::zeros();
    for i in 0..4 {
        if set[i] {
            let mut j = jac[i];
            if !ankle {
                j.row_mut(2).fill(0.0);
            }
            jst.fixed_view_mut::<3, 3>(0, 3 * i)
                .copy_from(&j.transpose());
        }
    }
    jst.pseudo_inverse(1e-12).unwrap() * rhs
}

fn stacked(tau: &[[f64; 3]; 4]) -> SVector<f64, 12> {
    SVector::<f64, 12>::from_iterator(tau.iter().flatten().copied())
}

#[test]
fn minimum_norm_solve_matches_svd_pseudo_inverse() {
    let mut rng = SmallRng::seed_from_u64(3);
    let mut checked = 0;
    for case in 0..400 {
        let psi: f64 = rng.random_range(1.3..1.8);
        let offsets = [0.6, 0.6, -0.6, -0.6];
        let mut jac = [Matrix3::zeros(); 4];
        for i in 0..4 {
            let th = rng.random_range(-0.6..0.6);
            let r = rng.random_range(0.9..1.4);
            jac[i] = LegFrame::new(th, r, psi.sin(), psi.cos(), offsets[i]).jacobian();
        }
        // Legs 0 and 1 identical, as the fore pair of a bound: rank-deficient without ankles.
        if case % 2 == 0 {
            jac[1] = jac[0];
        }
        let set = [true, case % 3 != 0, case % 4 != 0, true];
        // Weight and a moderate wrench: every leg pushes, so the active set keeps them all.
        let rhs = Vector3::new(
            rng.random_range(-300.0..300.0),
            500.0 * 9.81,
            rng.random_range(-100.0..100.0),
        );
        for ankle in [true, false] {
            let sol = distribute(&jac, set, &rhs, ankle);
            if sol.active != set {
                continue; // the active set dropped a leg; compared in the next test
            }
            let ours = stacked(&sol.tau);
            let svd = svd_min_norm(&jac, set, &rhs, ankle);
            assert!(
                (ours - svd).norm() < 1e-6 * (1.0 + svd.norm()),
                "case {case} ankle {ankle}: {ours} vs {svd}"
            );
            checked += 1;
        }
    }
    assert!(checked > 300, "only {checked} cases kept every leg");
}

#[test]
fn pseudo_solve_agrees_with_inverse_when_full_rank() {
    let a = Matrix3::new(4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0);
    let b = Vector3::new(1.0, -2.0, 0.5);
    let x = pseudo_solve(&a, &b);
    assert!((a * x - b).norm() < 1e-12);
}

#[test]
fn active_set_never_leaves_a_pulling_leg() {
    let mut rng = SmallRng::seed_from_u64(5);
    let mut dropped = 0;
    for _ in 0..2000 {
        let psi: f64 = rng.random_range(1.2..1.9);
        let offsets = [0.6, 0.6, -0.6, -0.6];
        let mut jac = [Matrix3::zeros(); 4];
        for i in 0..4 {
            jac[i] = LegFrame::new(
                rng.random_range(-0.7..0.7),
                rng.random_range(0.8..1.5),
                psi.sin(),
                psi.cos(),
                offsets[i],
            )
            .jacobian();
        }
        // Large pitch and forward demands force some legs to pull.
        let rhs = Vector3::new(
            rng.random_range(-5e3..5e3),
            rng.random_range(-1e3..1e4),
            rng.random_range(-5e3..5e3),
        );
        let sol = distribute(&jac, [true; 4], &rhs, true);
        for i in 0..4 {
            if sol.active[i] {
                assert!(
                    sol.force[i][1] >= 0.0,
                    "active leg {i} pulls: {:?}",
                    sol.force[i]
                );
            } else {
                assert_eq!(sol.tau[i], [0.0; 3]);
                dropped += 1;
            }
        }
        // The wrench reported is the sum of the legs' contributions.
        let mut total = Vector3::zeros();
        for i in 0..4 {
            total += jac[i].tr_mul(&Vector3::from(sol.tau[i]));
        }
        assert!((total - Vector3::from(sol.wrench)).norm() < 1e-6 * (1.0 + total.norm()));
        // With at least one leg kept (3 actuators, full rank) the wrench is met exactly.
        if sol.active.iter().any(|&a| a) {
            assert!((total - rhs).norm() < 1e-6 * rhs.norm(), "{total} vs {rhs}");
        }
    }
    assert!(
        dropped > 100,
        "the test never exercised the active set ({dropped} drops)"
    );
}

/// The active set as docs/MODEL.md section 6 states it, solved by SVD: solve on the active legs, drop the
/// leg pulling hardest, repeat until none pulls. Returns the final set and efforts.
fn svd_active_set(
    jac: &[Matrix3<f64>; 4],
    rhs: &Vector3<f64>,
    ankle: bool,
) -> ([bool; 4], SVector<f64, 12>) {
    let mut set = [true; 4];
    loop {
        let tau = svd_min_norm(jac, set, rhs, ankle);
        let mut worst: Option<(usize, f64)> = None;
        for i in 0..4 {
            if set[i] {
                let t = Vector3::new(tau[3 * i], tau[3 * i + 1], tau[3 * i + 2]);
                let fy = jac[i].tr_mul(&t)[1];
                if fy < 0.0 && worst.is_none_or(|(_, f)| fy < f) {
                    worst = Some((i, fy));
                }
            }
        }
        match worst {
            Some((i, _)) => set[i] = false,
            None => return (set, tau),
        }
        if !set.iter().any(|&a| a) {
            return (set, SVector::zeros());
        }
    }
}

#[test]
fn the_active_set_drops_the_hardest_pulling_leg_first() {
    // Demands that make two or more legs pull: the leg pulling hardest goes first, and the
    // end result is the SVD solve on the legs that remain.
    let mut rng = SmallRng::seed_from_u64(11);
    let offsets = [0.6, 0.6, -0.6, -0.6];
    let mut several = 0;
    for _ in 0..2000 {
        let psi = std::f64::consts::FRAC_PI_2 + rng.random_range(-0.2..0.2);
        let mut jac = [Matrix3::zeros(); 4];
        for i in 0..4 {
            let th = rng.random_range(-0.6..0.6);
            let r = rng.random_range(0.9..1.4);
            jac[i] = LegFrame::new(th, r, psi.sin(), psi.cos(), offsets[i]).jacobian();
        }
        let rhs = Vector3::new(
            rng.random_range(-5e3..5e3),
            rng.random_range(0.0..1e4),
            rng.random_range(-8e3..8e3),
        );
        for ankle in [true, false] {
            let (set, tau) = svd_active_set(&jac, &rhs, ankle);
            let sol = distribute(&jac, [true; 4], &rhs, ankle);
            assert_eq!(sol.active, set, "rhs {rhs} ankle {ankle}");
            let ours = stacked(&sol.tau);
            assert!(
                (ours - tau).norm() < 1e-6 * (1.0 + tau.norm()),
                "{ours} vs {tau}"
            );
            several += usize::from(set.iter().filter(|&&a| !a).count() >= 2);
        }
    }
    assert!(
        several > 50,
        "only {several} cases dropped two legs or more"
    );
}

#[test]
fn a_rank_deficient_stance_gets_the_least_squares_minimum_norm_efforts() {
    // The bound's fore pair without ankle torque: two identical legs, two actuators each,
    // so J_s^T has rank 2 and the pitch moment cannot be met. The efforts are the SVD
    // pseudo-inverse's (least squares, minimum norm), split equally between the legs.
    let psi = std::f64::consts::FRAC_PI_2;
    let j = LegFrame::new(0.2, 1.2, psi.sin(), psi.cos(), 0.6).jacobian();
    let jac = [j, j, j, j];
    let set = [true, true, false, false];
    for rhs in [
        Vector3::new(200.0, 4905.0, 0.0),
        Vector3::new(-300.0, 4905.0, 150.0),
    ] {
        let sol = distribute(&jac, set, &rhs, false);
        assert_eq!(sol.active, set);
        let svd = svd_min_norm(&jac, set, &rhs, false);
        let ours = stacked(&sol.tau);
        assert!((ours - svd).norm() < 1e-9 * svd.norm(), "{ours} vs {svd}");
        assert_eq!(sol.tau[0], sol.tau[1]);
        assert_eq!(sol.tau[0][2], 0.0);
    }
}

#[test]
fn pseudo_solve_drops_directions_below_the_rank_tolerance_and_refuses_non_finite_input() {
    // Eigenvalues 1e6, 1e6 and 1e-7: the last is below 1e-10 of the largest, so that
    // direction is treated as unreachable rather than amplified by 1e7.
    let n = Matrix3::from_diagonal(&Vector3::new(1e6, 2e6, 1e-7));
    let y = pseudo_solve(&n, &Vector3::new(1.0, 1.0, 1.0));
    assert!((y - Vector3::new(1e-6, 5e-7, 0.0)).norm() < 1e-18, "{y}");
    // Just above the tolerance it is kept.
    let n = Matrix3::from_diagonal(&Vector3::new(1e6, 2e6, 1e-3));
    let y = pseudo_solve(&n, &Vector3::new(1.0, 1.0, 1.0));
    assert!((y[2] - 1e3).abs() < 1e-9, "{y}");
    // Non-finite input in either argument: no force.
    let good = Matrix3::identity();
    assert_eq!(
        pseudo_solve(&good, &Vector3::new(f64::NAN, 1.0, 1.0)),
        Vector3::zeros()
    );
    let mut bad = Matrix3::identity();
    bad[(1, 1)] = f64::INFINITY;
    assert_eq!(
        pseudo_solve(&bad, &Vector3::new(1.0, 1.0, 1.0)),
        Vector3::zeros()
    );
    assert_eq!(
        pseudo_solve(&Matrix3::zeros(), &Vector3::new(1.0, 1.0, 1.0)),
        Vector3::zeros()
    );
}
