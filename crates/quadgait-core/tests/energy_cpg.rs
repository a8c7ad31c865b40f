//! Closed forms of the energy model and the CPG: identities, fixed points, continuity,
//! phase locking.

use core::f64::consts::{PI, TAU};
use quadgait_core::cpg::{self, CpgState, GaitConstants, TargetConstants};
use quadgait_core::energy::{chatter_bound, switch_speed_ratios, EnergyModel};
use quadgait_core::{Gait, GaitLadder, Model, Params};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

fn default_energy() -> EnergyModel {
    let p = Params::default();
    EnergyModel::new(
        p.energy.viscosity,
        p.energy.basal,
        p.control.height,
        p.cpg.swing_time,
    )
}

#[test]
fn default_coefficients_and_optimal_speeds_are_the_papers() {
    let e = default_energy();
    // K1 = 4 b / Y_d^2 = 240 / 1.44; sqrt(K2/K1) = 3 m/s (docs/MODEL.md section 10).
    assert!((e.k1 - 240.0 / 1.44).abs() < 1e-12);
    for (beta, v0) in [(0.75, 1.0), (0.5, 3.0), (0.25, 9.0)] {
        assert!((e.optimal_speed(beta) - v0).abs() < 1e-12, "beta {beta}");
        // E is minimal at v0: a little either side costs more.
        let emin = e.energy(v0, beta);
        assert!((emin - 2.0 * (e.k1 * e.k2).sqrt()).abs() < 1e-9);
        assert!(e.energy(v0 * 1.01, beta) > emin && e.energy(v0 * 0.99, beta) > emin);
    }
}

#[test]
fn eq16_equals_eq1_through_eq15() {
    let e = default_energy();
    for beta in [0.2, 0.25, 0.4, 0.5, 0.6, 0.75, 0.8] {
        for k in 1..200 {
            let v = 0.1 * k as f64;
            let theta = e.amplitude(v, beta);
            let via16 = e.energy_from_amplitude(theta);
            let via1 = e.energy(v, beta);
            assert!(
                (via16 - via1).abs() < 1e-9 * via1,
                "beta {beta} v {v}: {via16} vs {via1}"
            );
            assert!((e.speed_from_amplitude(theta, beta) - v).abs() < 1e-12 * (1.0 + v));
        }
    }
}

#[test]
fn theta0_minimises_eq16_and_is_reached_at_v0_in_every_gait() {
    let e = default_energy();
    let t0 = e.optimal_amplitude();
    // Closed form: atan(T_sw / (2 Y_d) * 3) with T_sw = 0.35, Y_d = 1.2.
    assert!((t0 - (0.35f64 / 2.4 * 3.0).atan()).abs() < 1e-15);
    let h = 1e-5;
    let d = (e.energy_from_amplitude(t0 + h) - e.energy_from_amplitude(t0 - h)) / (2.0 * h);
    assert!(d.abs() < 1e-4, "dE/dTheta at Theta0 = {d}");
    for beta in [0.75, 0.5, 0.25] {
        assert!((e.amplitude(e.optimal_speed(beta), beta) - t0).abs() < 1e-12);
    }
}

#[test]
fn switch_ratios_solve_the_threshold_equation() {
    for ratio in [1.16, 1.2, 1.5, 2.0] {
        let (up, down) = switch_speed_ratios(ratio);
        assert!((up + 1.0 / up - 2.0 * ratio).abs() < 1e-12);
        assert!((up * down - 1.0).abs() < 1e-15 && up > 1.0);
    }
}

#[test]
fn chatter_bound_is_where_the_new_gait_would_exceed_the_threshold() {
    let ladder = GaitLadder::default();
    let bound = chatter_bound(&ladder);
    assert!((bound - 2.0 / 3f64.sqrt()).abs() < 1e-12);
    let e = default_energy();
    for (ratio, chatters) in [(bound - 0.01, true), (bound + 0.01, false)] {
        let esw = ratio * e.min_energy();
        let (up, _) = switch_speed_ratios(ratio);
        // Leave walk (v0 = 1) upward at `up`; is trot then above the threshold?
        let v = up * e.optimal_speed(0.75);
        assert_eq!(e.energy(v, 0.5) > esw, chatters, "ratio {ratio}");
    }
    // A validated model refuses a chattering ratio and names the field.
    let mut p = Params::default();
    p.switching.ratio = 1.15;
    let err = Model::new(p).unwrap_err();
    assert_eq!(err.field, "switching.ratio");

    // A ladder whose optimal speeds are not in ratio 3: walk and a bound at beta 0.258.
    // k = v0_bound / v0_walk from eq (2); the bound is (sqrt k + 1/sqrt k) / 2 = 1.64.
    let ladder =
        GaitLadder::from_gaits(&[Gait::new("walk", 0.75), Gait::new("bound", 0.258)]).unwrap();
    let k = e.optimal_speed(0.258) / e.optimal_speed(0.75);
    let want = 0.5 * (k.sqrt() + 1.0 / k.sqrt());
    assert!(
        (chatter_bound(&ladder) - want).abs() < 1e-12,
        "{} vs {want}",
        chatter_bound(&ladder)
    );
    let mut p = Params::default();
    p.gaits = ladder;
    for (ratio, ok) in [(want - 0.01, false), (want + 0.01, true)] {
        p.switching.ratio = ratio;
        assert_eq!(Model::new(p.clone()).is_ok(), ok, "ratio {ratio}");
    }
}

#[test]
fn totals_divide_by_what_they_say_and_are_nan_with_nothing_to_divide_by() {
    use quadgait_core::EnergyTotals;
    let t = EnergyTotals {
        distance: 8.0,
        steps: 2000,
        time: 2.0,
        muscle_hip: 40.0,
        muscle_theta: 24.0,
        basal: 16.0,
        mechanical: 9810.0 * 8.0 * 0.25,
        model: 80.0,
    };
    assert_eq!(t.muscle_hip_per_distance(), 5.0);
    assert_eq!(t.muscle_theta_per_distance(), 3.0);
    assert_eq!(t.basal_per_distance(), 2.0);
    assert_eq!(t.model_per_distance(), 10.0);
    assert_eq!(t.cost_of_transport(1000.0, 9.81), 0.25);
    assert_eq!(t.mean_speed(), 4.0);
    // Standing still: energy spent over no distance and no time has no per-metre value.
    let still = EnergyTotals {
        distance: 0.0,
        steps: 0,
        time: 0.0,
        basal: 5.0,
        ..t
    };
    assert!(still.basal_per_distance().is_nan() && still.muscle_hip_per_distance().is_nan());
    assert!(still.mean_speed().is_nan());
    let mut reset = t;
    reset.reset();
    assert_eq!(reset, EnergyTotals::default());
}

fn gait(beta: f64) -> GaitConstants {
    let p = Params::default();
    GaitConstants::new(beta, p.cpg.swing_time, p.cpg.k_d, p.cpg.beta0)
}

#[test]
fn hip_targets_are_continuous_at_lift_off_and_touch_down() {
    for beta in [0.75, 0.5, 0.25] {
        let g = gait(beta);
        for v in [0.5, 1.0, 3.0, 9.0, 12.0] {
            let t = TargetConstants::new(v, &g, 1.2);
            let eps = 1e-9;
            for edge in [g.lift_off, g.touch_down] {
                let a = cpg::hip_target(edge - eps, &g, &t);
                let b = cpg::hip_target(edge + eps, &g, &t);
                assert!(
                    (a - b).abs() < 1e-7,
                    "beta {beta} v {v} at {edge}: {a} vs {b}"
                );
            }
            // And over the wrap at 2 pi / 0 (mid-stance).
            let a = cpg::hip_target(TAU - eps, &g, &t);
            let b = cpg::hip_target(0.0, &g, &t);
            assert!((a - b).abs() < 1e-7);
            // Lift-off at +A, touch-down at -A with A = atan(v beta T / (2 h)).
            let amp = (v * beta * g.period / 2.4).atan();
            assert!((cpg::hip_target(g.lift_off, &g, &t) - amp).abs() < 1e-12);
            assert!((cpg::hip_target(g.touch_down, &g, &t) + amp).abs() < 1e-12);
        }
    }
}

/// The target dynamics (18), (19) as the CPG integrates them, one step from (d1, d2).
fn target_rate(d1: f64, d2: f64, g: &GaitConstants) -> (f64, f64) {
    let dt = 1e-7;
    let mut s = CpgState {
        phase: [0.0; 4],
        d1,
        d2,
    };
    cpg::advance(&mut s, g, 0.0, false, 3.0, dt);
    (
        cpg::wrap_signed(s.d1 - d1) / dt,
        cpg::wrap_signed(s.d2 - d2) / dt,
    )
}

#[test]
fn target_fixed_points_and_their_stability_for_each_duty_factor() {
    let beta0 = Params::default().cpg.beta0;
    for beta in [0.75, 0.5, 0.25] {
        let g = gait(beta);
        let (d1s, d2s) = cpg::target_minimum(beta, beta0);
        let d1u = if d1s == 0.0 { PI } else { 0.0 };
        let d2u = cpg::wrap(d2s + PI);
        // Fixed points: zero rate at both minima and at the unstable points.
        for (d1, d2) in [(d1s, d2s), (d1u, d2s), (d1s, d2u)] {
            let (r1, r2) = target_rate(d1, d2, &g);
            assert!(
                r1.abs() < 1e-6 && r2.abs() < 1e-6,
                "beta {beta}: ({d1}, {d2}) rates {r1} {r2}"
            );
        }
        // Stability from the slope of the rate (finite differences).
        let h = 1e-4;
        let slope1 =
            |d1: f64| (target_rate(d1 + h, d2s, &g).0 - target_rate(d1 - h, d2s, &g).0) / (2.0 * h);
        let slope2 =
            |d2: f64| (target_rate(d1s, d2 + h, &g).1 - target_rate(d1s, d2 - h, &g).1) / (2.0 * h);
        assert!(
            slope1(d1s) < 0.0 && slope1(d1u) > 0.0,
            "beta {beta}: D1 slopes"
        );
        assert!(
            slope2(d2s) < 0.0 && slope2(cpg::wrap(d2s + PI)) > 0.0,
            "beta {beta}: D2 slopes"
        );
        // The potential is lowest at the stable point.
        let pmin = cpg::potential(d1s, d2s, beta, beta0);
        for k in 0..64 {
            let a = k as f64 * TAU / 64.0;
            assert!(cpg::potential(a, d2s, beta, beta0) >= pmin - 1e-12);
            assert!(cpg::potential(d1s, a, beta, beta0) >= pmin - 1e-12);
        }
    }
    // The paper's gaits: walk D1 = pi, D2 = 3 pi / 2; trot pi, pi; bound 0, pi / 2.
    assert_eq!(cpg::target_minimum(0.75, beta0), (PI, 1.5 * PI));
    assert_eq!(cpg::target_minimum(0.5, beta0), (PI, PI));
    assert_eq!(cpg::target_minimum(0.25, beta0), (0.0, 0.5 * PI));
}

#[test]
fn phases_lock_from_random_initial_phases_within_a_few_seconds() {
    let p = Params::default();
    let mut rng = SmallRng::seed_from_u64(2024);
    for beta in [0.75, 0.5, 0.25] {
        let g = gait(beta);
        let (d1, d2) = cpg::target_minimum(beta, p.cpg.beta0);
        for trial in 0..20 {
            let mut s = CpgState {
                phase: [0.0; 4],
                d1,
                d2,
            };
            for ph in s.phase.iter_mut() {
                *ph = rng.random_range(0.0..TAU);
            }
            let dt = p.dt;
            for _ in 0..3000 {
                cpg::advance(
                    &mut s,
                    &g,
                    p.cpg.coupling_gain,
                    p.cpg.diagonal_coupling,
                    p.cpg.k_d,
                    dt,
                );
            }
            let err = s.locking_error(false);
            assert!(
                err < 1e-3,
                "beta {beta} trial {trial}: locking error {err} rad after 3 s"
            );
            let (r1, r2) = s.realised_differences();
            assert!(
                cpg::wrap_signed(r1 - d1).abs() < 1e-3 && cpg::wrap_signed(r2 - d2).abs() < 1e-3
            );
        }
    }
}

#[test]
fn a_switch_kicks_a_target_off_a_fixed_point_that_became_unstable() {
    let p = Params::default();
    // Trot locked (D1 = pi), then gallop: pi is unstable for beta < beta0.
    let mut s = CpgState::locked(0.5, p.cpg.beta0, 0.0);
    let g = gait(0.25);
    cpg::kick_unstable(&mut s, &g, p.cpg.d_kick);
    assert!((s.d1 - (PI + p.cpg.d_kick)).abs() < 1e-12);
    for _ in 0..10_000 {
        cpg::advance(&mut s, &g, p.cpg.coupling_gain, false, p.cpg.k_d, p.dt);
    }
    assert!(cpg::wrap_signed(s.d1).abs() < 1e-3, "D1 = {}", s.d1);
    assert!((s.d2 - 0.5 * PI).abs() < 1e-3);
    // No kick for a stable target.
    let mut t = CpgState::locked(0.5, p.cpg.beta0, 0.0);
    cpg::kick_unstable(&mut t, &gait(0.75), p.cpg.d_kick);
    assert_eq!(t.d1, PI);
}

#[test]
fn a_custom_ladder_is_data() {
    let mut p = Params::default();
    p.gaits = GaitLadder::from_gaits(&[Gait::new("amble", 0.7), Gait::new("trot", 0.5)]).unwrap();
    p.cpg.beta0 = 0.6;
    let m = Model::new(p).unwrap();
    assert_eq!(m.num_gaits(), 2);
    // v0 = 3 / rho for each rung.
    assert!((m.optimal_speed(m.gait_index(0).unwrap()) - 3.0 * 0.3 / 0.7).abs() < 1e-12);
}

#[test]
fn the_targets_descend_the_gradient_of_the_potential_17() {
    // dD/dt = -kD grad P: the rates of `advance` against central differences of
    // `potential`, over the whole (D1, D2) torus and every duty factor of interest.
    let p = Params::default();
    let mut rng = SmallRng::seed_from_u64(17);
    for beta in [0.25, 0.3, 0.45, 0.5, 0.75] {
        let g = gait(beta);
        for _ in 0..200 {
            let (d1, d2) = (rng.random_range(0.0..TAU), rng.random_range(0.0..TAU));
            let h = 1e-6;
            let pot = |a: f64, b: f64| cpg::potential(a, b, beta, p.cpg.beta0);
            let g1 = (pot(d1 + h, d2) - pot(d1 - h, d2)) / (2.0 * h);
            let g2 = (pot(d1, d2 + h) - pot(d1, d2 - h)) / (2.0 * h);
            let (r1, r2) = target_rate(d1, d2, &g);
            assert!(
                (r1 + 3.0 * g1).abs() < 1e-5,
                "beta {beta} at ({d1}, {d2}): {r1} vs {}",
                -3.0 * g1
            );
            assert!(
                (r2 + 3.0 * g2).abs() < 1e-5,
                "beta {beta} at ({d1}, {d2}): {r2} vs {}",
                -3.0 * g2
            );
        }
        // Its least value, -|sin((beta - beta0) pi)| - 1, sits at target_minimum.
        let (m1, m2) = cpg::target_minimum(beta, p.cpg.beta0);
        let least = -((beta - p.cpg.beta0) * PI).sin().abs() - 1.0;
        assert!(
            (cpg::potential(m1, m2, beta, p.cpg.beta0) - least).abs() < 1e-12,
            "beta {beta}"
        );
    }
}

#[test]
fn locking_error_is_the_largest_edge_deviation() {
    let p = Params::default();
    for diagonals in [false, true] {
        let mut s = CpgState::locked(0.5, p.cpg.beta0, 1.0);
        assert!(s.locking_error(diagonals) < 1e-12);
        // RH moved by 0.2: its two ladder edges (LH-RH, RF-RH) and, with the diagonals,
        // LF-RH, each deviate by exactly 0.2.
        s.phase[3] = cpg::wrap(s.phase[3] + 0.2);
        assert!((s.locking_error(diagonals) - 0.2).abs() < 1e-12);
        // Then LF by -0.5: LF-RH deviates by 0.7 only through the diagonal; otherwise
        // LF-RF and LF-LH by 0.5.
        s.phase[0] = cpg::wrap(s.phase[0] - 0.5);
        let want = if diagonals { 0.7 } else { 0.5 };
        assert!(
            (s.locking_error(diagonals) - want).abs() < 1e-12,
            "diagonals {diagonals}"
        );
    }
}

#[test]
fn eq1_is_its_viscous_plus_its_basal_term() {
    // E = K1 rho v + K2 / (rho v) (eqs 1, 12, 14), with K1 = 4 b / Y_d^2 from the
    // parameters.
    let p = Params::default();
    let e = default_energy();
    let k1 = 4.0 * p.energy.viscosity / (p.control.height * p.control.height);
    for beta in [0.25, 0.5, 0.75] {
        let rho = beta / (1.0 - beta);
        for v in [0.3, 1.0, 4.0, 12.0] {
            let (visc, basal) = (e.viscous_term(v, beta), e.basal_term(v, beta));
            assert!((visc - k1 * rho * v).abs() < 1e-12 * visc);
            assert!((basal - p.energy.basal / (rho * v)).abs() < 1e-12 * basal);
            assert!((visc + basal - e.energy(v, beta)).abs() < 1e-12 * e.energy(v, beta));
        }
    }
}
