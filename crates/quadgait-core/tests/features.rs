//! Each feature of the model exercised through the simulator and held to independent
//! truth: closed forms of the paper and of docs/MODEL.md, linear theory, finite differences of the
//! geometry. Tolerances are a few times the measured model accuracy; each says where it
//! comes from (TESTING.md lists them).

mod common;
use common::run;
use quadgait_core::{cpg, Data, Event, Params, Simulator, SpeedSource};
use std::f64::consts::PI;

/// Times (end of step, s) and (from, to) of the switches of a run.
fn switch_times(log: &common::RunLog) -> Vec<(f64, u8, u8)> {
    log.switches
        .iter()
        .map(|s| {
            (
                s.time,
                (s.switch.from.index() as u8),
                (s.switch.to.index() as u8),
            )
        })
        .collect()
}

/// Trot period T = T_sw / (1 - beta), s (docs/MODEL.md section 3), from the parameters.
fn period(p: &Params, beta: f64) -> f64 {
    p.cpg.swing_time / (1.0 - beta)
}

/// The speed command of the dwell tests: 1 m/s, then 12 m/s from t = 1 s.
fn one_to_twelve_at_1s(t: f64) -> f64 {
    if t < 1.0 {
        1.0
    } else {
        12.0
    }
}

#[test]
fn after_a_switch_the_next_waits_dwell_cycles_of_the_new_gait() {
    // Commanded speed 1 -> 12 m/s at 1 s: the walk is left at once (E far above E_sw),
    // the trot would be left at once too (12 m/s = 4 v0), but only after the dwell.
    for dwell in [0.0, 1.0, 2.0, 0.5] {
        let mut p = Params::default();
        p.switching.speed_source = SpeedSource::Commanded;
        p.switching.dwell_cycles = dwell;
        let dt = p.dt;
        let log = run(p.clone(), "walk", 1.0, 4.0, 0.0, one_to_twelve_at_1s);
        let sw = switch_times(&log);
        assert_eq!(sw.len(), 2, "dwell {dwell}: {sw:?}");
        assert_eq!((sw[0].1, sw[0].2, sw[1].1, sw[1].2), (0, 1, 1, 2));
        // The first step commanded 12 m/s starts at 1 s and ends at 1 s + dt.
        assert!((sw[0].0 - (1.0 + dt)).abs() < 1e-9, "{sw:?}");
        // The next switch is the first step allowed after the dwell (at least one step).
        let want = (dwell * period(&p, 0.5)).max(dt);
        let gap = sw[1].0 - sw[0].0;
        assert!(
            gap >= want - 1e-9 && gap <= want + dt + 1e-9,
            "dwell {dwell}: gap {gap} s, expected {want} s"
        );
    }
}

#[test]
fn with_the_measured_speed_the_dwell_delays_trot_to_gallop() {
    // Measured speed after a 1 -> 12 m/s step: v = 12 - 11 exp(-B_X t / m), so the trot
    // would be left 0.46 s after the walk (1.863 -> 5.590 m/s), sooner than one trot
    // period (0.7 s): the dwell decides when.
    let p = Params::default();
    let log = run(p.clone(), "walk", 1.0, 4.0, 0.0, one_to_twelve_at_1s);
    let sw = switch_times(&log);
    assert_eq!(sw.len(), 2, "{sw:?}");
    let gap = sw[1].0 - sw[0].0;
    let t_trot = period(&p, 0.5);
    assert!(
        gap >= t_trot - 1e-9 && gap <= t_trot + p.dt + 1e-9,
        "gap {gap}"
    );
    assert!(
        log.switches[1].switch.speed > 5.59 * 1.01,
        "the dwell held the trot past 5.59 m/s"
    );
}

#[test]
fn the_kick_moves_d1_off_the_unstable_fixed_point_and_the_potential_takes_it_home() {
    // Trot -> gallop (Fig. 11): D1 = pi, stable in the trot (beta > beta0), is unstable in
    // the gallop; the kick moves it to pi + d_kick, then dD1/dt = kD sin((beta-beta0) pi)
    // sin(D1) carries it to 2 pi = 0: with w = D1 - pi, tan(w/2) = tan(w0/2) exp(|a| t).
    // D2 leaves pi for pi/2 along tan(z/2) = tan(z0/2) exp(-kD t), z = D2 - pi/2.
    for d_kick in [0.1, 0.25] {
        let mut p = Params::default();
        p.cpg.d_kick = d_kick;
        let mut sim = Simulator::new(p.clone(), "trot", 3.0).unwrap();
        let mut switch_at = None;
        let mut samples = Vec::new();
        sim.run_for(
            8.0,
            |t| if t < 1.0 { 3.0 } else { 9.0 },
            |d, r| {
                if r.events.iter().any(|e| matches!(e, Event::Switch(_))) {
                    switch_at = Some(d.time);
                    // At the switching step: exactly one kick (and one Euler step at the
                    // trot's gain, which is zero at the fixed point).
                    let w = d.controller.cpg().d1 - PI;
                    assert!((w - d_kick).abs() < 1e-12, "D1 = pi + {w} after the switch");
                }
                if let Some(t0) = switch_at {
                    samples.push((d.time - t0, d.controller.cpg().d1, d.controller.cpg().d2));
                }
            },
        )
        .unwrap();
        assert!(switch_at.is_some(), "no trot -> gallop switch");
        let a = p.cpg.k_d * ((0.25 - p.cpg.beta0) * PI).sin().abs();
        let mut worst = (0.0f64, 0.0f64);
        for &(t, d1, d2) in &samples {
            let w = 2.0 * ((d_kick / 2.0).tan() * (a * t).exp()).atan();
            let z = 2.0 * ((PI / 4.0).tan() * (-p.cpg.k_d * t).exp()).atan();
            let d1_want = cpg::wrap(PI + w);
            worst.0 = worst.0.max(cpg::wrap_signed(d1 - d1_want).abs());
            worst.1 = worst.1.max((d2 - (PI / 2.0 + z)).abs());
        }
        // Explicit Euler at dt = 1 ms: measured worst 1.3e-3 rad (D1) and 5.5e-4 rad (D2);
        // the bounds are 3x that.
        assert!(
            worst.0 < 4e-3 && worst.1 < 1.7e-3,
            "kick {d_kick}: {worst:?}"
        );
        // Most of the way home (7 s after the switch the closed form is 0.025 rad short).
        let end = samples.last().unwrap().1;
        assert!(cpg::wrap_signed(end).abs() < 0.05, "D1 ends at {end}");
    }
}

/// Phase errors against the locked pattern `c` of the current targets, with their mean
/// removed (the mean is conserved: the coupling is antisymmetric).
fn phase_deviation(d: &Data) -> [f64; 4] {
    let s = &d.controller.cpg();
    let c = cpg::offsets(s.d1, s.d2);
    let e: Vec<f64> = (0..4)
        .map(|i| cpg::wrap_signed(s.phase[i] - s.phase[0] - c[i]))
        .collect();
    let mean = e.iter().sum::<f64>() / 4.0;
    [e[0] - mean, e[1] - mean, e[2] - mean, e[3] - mean]
}

#[test]
fn phase_perturbations_decay_at_the_rates_of_the_coupling_graph() {
    // Linearised, the phase errors obey e' = -Kc L e with L the graph Laplacian. The
    // ladder LF-RF, LH-RH, LF-LH, RF-RH is a 4-cycle (eigenvalues 0, 2, 2, 4): a kick of
    // eps to RF leaves RF at eps (1/2 x^2 + 1/4 x^4) above the mean, LH (opposite on the
    // cycle) at eps (-1/2 x^2 + 1/4 x^4), LF and RH at -eps/4 x^4, with x^k = (1 - k Kc
    // dt)^n after n Euler steps. With the diagonals the graph is complete (0, 4, 4, 4):
    // every deviation decays as x^4.
    let eps = 0.01;
    for diagonal in [false, true] {
        let mut p = Params::default();
        p.cpg.diagonal_coupling = diagonal;
        p.switching.enabled = false;
        let kc = p.cpg.coupling_gain;
        let dt = p.dt;
        let mut sim = Simulator::new(p, "trot", 3.0).unwrap();
        let mut pushed = *sim.data.controller.cpg();
        pushed.phase[1] = cpg::wrap(pushed.phase[1] + eps);
        sim.data.controller.set_cpg(pushed).unwrap();
        let mut worst = 0.0f64;
        for n in 1..=600 {
            sim.step(3.0).unwrap();
            let x2 = (1.0 - 2.0 * kc * dt).powi(n);
            let x4 = (1.0 - 4.0 * kc * dt).powi(n);
            let want = if diagonal {
                [-0.25 * x4, 0.75 * x4, -0.25 * x4, -0.25 * x4]
            } else {
                [
                    -0.25 * x4,
                    0.5 * x2 + 0.25 * x4,
                    -0.5 * x2 + 0.25 * x4,
                    -0.25 * x4,
                ]
            }
            .map(|w| w * eps);
            let got = phase_deviation(&sim.data);
            for i in 0..4 {
                worst = worst.max((got[i] - want[i]).abs());
            }
        }
        // Linearisation error (sin x - x ~ x^3 / 6): measured worst 2.5e-8 rad; 3x.
        assert!(worst < 7.5e-8, "diagonals {diagonal}: worst {worst} rad");
    }
}

#[test]
fn diagonal_coupling_trots_and_gallops_steadily() {
    let mut p = Params::default();
    p.cpg.diagonal_coupling = true;
    for (gait, v) in [("walk", 1.0), ("trot", 3.0), ("gallop", 9.0)] {
        let log = run(p.clone(), gait, v, 8.0, 4.0, |_| v);
        assert_eq!(log.halt, None, "{gait} fell with diagonal coupling");
        assert!(log.switches.is_empty(), "{gait}: {:?}", log.switches);
        let err = log.sim.data.controller.cpg().locking_error(true);
        assert!(err < 1e-9, "{gait}: locking error {err}");
        // Steady gaits hold the command: measured within 3.4e-13 relative.
        let m = log.mean_speed_last(4.0);
        assert!((m / v - 1.0).abs() < 1e-9, "{gait}: {m}");
    }
}

#[test]
fn the_rule_stops_at_the_ends_of_the_ladder() {
    // Commanded 30 m/s in the gallop (top rung, amplitude above Theta0) and 0.05 m/s in the
    // walk (bottom rung, amplitude below): E is far above E_sw, but there is no rung to go
    // to, so nothing switches.
    let mut p = Params::default();
    p.switching.speed_source = SpeedSource::Commanded;
    for (gait, start, cmd, index) in [("gallop", 9.0, 30.0, 2), ("walk", 1.0, 0.05, 0)] {
        let mut sim = Simulator::new(p.clone(), gait, start).unwrap();
        for _ in 0..50 {
            let r = sim.step(cmd).unwrap();
            assert!(r.diagnostics.energy > sim.model.switch_energy());
            assert!(
                !r.events.iter().any(|e| matches!(e, Event::Switch(_))),
                "{gait}"
            );
            assert_eq!(r.diagnostics.gait, index);
        }
    }
}

/// Joint coordinates `[theta + psi, r, theta]` of a leg with offset `l` whose foot is at
/// `(foot_x, 0)`, for the trunk pose `q` (docs/MODEL.md section 1, written out here).
fn joints(q: &[f64; 3], l: f64, foot_x: f64) -> [f64; 3] {
    let (hx, hy) = (q[0] + l * q[2].sin(), q[1] - l * q[2].cos());
    let (dx, dy) = (hx - foot_x, hy);
    let theta = dx.atan2(dy);
    [theta + q[2], (dx * dx + dy * dy).sqrt(), theta]
}

#[test]
fn measured_energies_agree_with_finite_differences_and_the_closed_forms() {
    // For each steady gait: the muscle integrals against sum b (d theta / dt)^2 dt from the
    // recorded angles, the mechanical work against sum |tau . dq/dt| dt with dq from the
    // foot geometry, the basal term against K2 / (rho v) (eq 14) and the viscous one
    // against K1 rho v (eq 12), the model integral against eq (1) at the mean speed.
    //
    // Measured (dt = 1 ms): the muscle integrals, which read the rates at the start of each
    // step, differ from the finite differences by 1.9e-4 / 1.1e-3 / 4.5e-3 (walk / trot /
    // gallop), the mechanical work by 3.1e-5 / 4.9e-5 / 1.8e-4; basal and model agree to
    // 2e-13. The bounds are 3x the measured values. Eq (12) idealises stance and swing as
    // uniform sweeps of the amplitude: the simulated viscosity is 11.3 % below it in the
    // walk and trot (the stance angle is the atan of a uniform sweep) and 12.9 % above it
    // in the bound (flight and pitching); the last bound states that accuracy.
    let cases = [
        ("walk", 0.75, 1.0, 6e-4),
        ("trot", 0.5, 3.0, 3.4e-3),
        ("gallop", 0.25, 9.0, 1.4e-2),
    ];
    for (gait, beta, v, muscle_tol) in cases {
        let mut p = Params::default();
        p.switching.enabled = false;
        let b = p.energy.viscosity;
        let dt = p.dt;
        let offsets = p.body.hip_offset;
        let mut sim = Simulator::new(p.clone(), gait, v).unwrap();
        sim.run_for(2.0, |_| v, |_, _| {}).unwrap();
        sim.data.energy.reset();
        let (mut hip, mut theta, mut mech) = (0.0, 0.0, 0.0);
        for _ in 0..6000 {
            let before = sim.data;
            let r = sim.step(v).unwrap();
            let after = &sim.data;
            let psi_rate = (after.plant.position[2] - before.plant.position[2]) / dt;
            for i in 0..4 {
                let th_rate = (after.plant.legs[i].theta - before.plant.legs[i].theta) / dt;
                theta += b * th_rate * th_rate * dt;
                hip += b * (th_rate + psi_rate) * (th_rate + psi_rate) * dt;
                let d = &r.diagnostics.legs[i];
                assert_eq!(d.contact, before.plant.legs[i].contact);
                if d.active {
                    let foot = before.plant.legs[i].foot_x;
                    let q0 = joints(&before.plant.position, offsets[i], foot);
                    let q1 = joints(&after.plant.position, offsets[i], foot);
                    for k in 0..3 {
                        mech += (d.tau[k] * (q1[k] - q0[k]) / dt).abs() * dt;
                    }
                }
            }
        }
        let e = sim.data.energy;
        let em = &sim.model.energy();
        let vm = e.distance / e.time;
        let rel = |a: f64, b: f64| (a / b - 1.0).abs();
        assert!(
            (e.time - 6.0).abs() < 1e-9 && rel(vm, v) < 1e-9,
            "{gait}: {vm}"
        );
        let fd = [
            rel(e.muscle_theta, theta),
            rel(e.muscle_hip, hip),
            rel(e.mechanical, mech),
        ];
        let basal = rel(
            e.basal_per_distance(),
            p.energy.basal * (1.0 - beta) / (beta * vm),
        );
        let model = rel(e.model_per_distance(), em.energy(vm, beta));
        let viscous = rel(e.muscle_theta_per_distance(), em.viscous_term(vm, beta));
        // K1 = 4 b / Y_d^2 (eq 11) from the parameters, not from the model's constants.
        let k1 = 4.0 * b / (p.control.height * p.control.height);
        assert!(rel(em.viscous_term(vm, beta), k1 * beta / (1.0 - beta) * vm) < 1e-12);
        let cot = rel(
            e.cost_of_transport(p.body.mass, p.body.gravity),
            mech / (e.distance * p.body.mass * p.body.gravity),
        );
        let all = (fd, basal, model, viscous, cot);
        assert!(fd[0] < muscle_tol && fd[1] < muscle_tol, "{gait}: {all:?}");
        assert!(fd[2] < 6e-4 && cot < 6e-4, "{gait}: {all:?}");
        assert!(basal < 1e-9 && model < 1e-9, "{gait}: {all:?}");
        // The paper's approximation, not a regression bound (the finite differences above
        // carry the precision).
        assert!(viscous < 0.15, "{gait}: {all:?}");
    }
}

#[test]
fn the_kick_also_frees_d2_when_a_switch_lands_it_near_the_unstable_maximum() {
    // A two-rung ladder, walk (beta 0.75) and a bound at beta 0.258: the walk's D2 = 3 pi/2
    // lies 2 pi (0.258 - 0.25) = 0.050 rad from the new gait's unstable D2 = 2 pi beta + pi,
    // closer than d_kick, so the switch moves it by +d_kick; then z = D2 - 2 pi beta obeys
    // tan(z/2) = tan(z0/2) exp(-kD t) (eq 17). Without the kick it would start 0.05 rad
    // from the maximum and move away from it far more slowly.
    use quadgait_core::{Gait, GaitLadder};
    let mut p = Params::default();
    p.gaits =
        GaitLadder::from_gaits(&[Gait::new("walk", 0.75), Gait::new("bound", 0.258)]).unwrap();
    p.switching.ratio = 1.8; // the chatter bound of this ladder is 1.64
    p.switching.speed_source = SpeedSource::Commanded;
    let mut sim = Simulator::new(p.clone(), "walk", 1.0).unwrap();
    let d2_before = sim.data.controller.cpg().d2;
    assert!((d2_before - 1.5 * PI).abs() < 1e-12);
    let r = sim.step(5.0).unwrap();
    assert!(
        r.events.iter().any(|e| matches!(e, Event::Switch(_))),
        "walk -> bound at 5 m/s"
    );
    let target = 2.0 * PI * 0.258;
    let z0 = d2_before + p.cpg.d_kick - target;
    assert!(
        (sim.data.controller.cpg().d2 - (target + z0)).abs() < 1e-12,
        "kicked once"
    );
    let mut worst = 0.0f64;
    for n in 1..=300 {
        sim.step(5.0).unwrap();
        let t = n as f64 * p.dt;
        let z = 2.0 * ((z0 / 2.0).tan() * (-p.cpg.k_d * t).exp()).atan();
        worst = worst.max(cpg::wrap_signed(sim.data.controller.cpg().d2 - (target + z)).abs());
    }
    // Explicit Euler against the exact flow over 0.3 s: measured 1.6e-4 rad; 3x.
    assert!(worst < 5e-4, "D2 off the closed form by {worst} rad");
}

#[test]
fn in_flight_the_muscle_terms_are_the_swing_rates_with_and_without_the_pitch_rate() {
    // With every foot off the ground (the bound's flight), each leg's angle rate is its
    // swing lag, and the hip joint turns at that rate plus the trunk's pitch rate: per step
    // d(muscle_theta) = b sum theta'^2 dt and d(muscle_hip) = b sum (theta' + psi')^2 dt.
    // A pitch kick makes psi' large enough to tell the two apart.
    let mut p = Params::default();
    p.switching.enabled = false;
    let (b, dt) = (p.energy.viscosity, p.dt);
    let mut sim = Simulator::new(p, "gallop", 9.0).unwrap();
    sim.run_for(1.0, |_| 9.0, |_, _| {}).unwrap();
    sim.data.plant.velocity[2] += 0.3;
    let mut flights = 0;
    for _ in 0..1000 {
        let before = sim.data;
        sim.step(9.0).unwrap();
        let after = &sim.data;
        if before.plant.legs.iter().any(|l| l.contact) {
            continue;
        }
        let psi_rate = before.plant.velocity[2];
        let (mut hip, mut theta) = (0.0, 0.0);
        for i in 0..4 {
            let rate = (after.plant.legs[i].theta - before.plant.legs[i].theta) / dt;
            theta += b * rate * rate * dt;
            hip += b * (rate + psi_rate) * (rate + psi_rate) * dt;
        }
        let d_theta = after.energy.muscle_theta - before.energy.muscle_theta;
        let d_hip = after.energy.muscle_hip - before.energy.muscle_hip;
        assert!(
            (d_theta - theta).abs() <= 1e-9 * theta,
            "{d_theta} vs {theta}"
        );
        assert!(
            (d_hip - hip).abs() <= 1e-9 * hip,
            "{d_hip} vs {hip} (psi' = {psi_rate})"
        );
        assert!(psi_rate.abs() > 1e-3);
        flights += 1;
    }
    assert!(flights > 100, "only {flights} flight steps");
}

#[test]
fn the_friction_ratio_is_what_a_pushing_foot_needs_and_zero_otherwise() {
    // |F_X| / F_Y for a leg kept by the active set, 0 for a swing leg (no force).
    let mut p = Params::default();
    p.switching.enabled = false;
    let mut sim = Simulator::new(p, "gallop", 9.0).unwrap();
    let (mut pushing, mut idle) = (0, 0);
    for _ in 0..2000 {
        let r = sim.step(9.0).unwrap();
        for l in &r.diagnostics.legs {
            if l.active {
                assert!(l.force[1] > 0.0, "{l:?}");
                assert_eq!(l.friction_ratio, l.force[0].abs() / l.force[1]);
                pushing += 1;
            } else {
                assert_eq!(
                    (l.friction_ratio, l.force, l.tau),
                    (0.0, [0.0; 2], [0.0; 3])
                );
                idle += 1;
            }
        }
    }
    assert!(pushing > 1000 && idle > 1000, "{pushing} {idle}");
}

#[test]
fn the_dwell_is_counted_in_steps_however_long_the_run() {
    // 100 s of walk before the 1 -> 12 m/s step: a clock summed from dt would have drifted
    // by then; the dwell is round(dwell_cycles T / dt) = 700 steps of the trot exactly.
    let mut p = Params::default();
    p.switching.speed_source = SpeedSource::Commanded;
    let mut sim = Simulator::new(p, "walk", 1.0).unwrap();
    let mut at = Vec::new();
    for k in 0..102_000u64 {
        let v = if k < 100_000 { 1.0 } else { 12.0 };
        let r = sim.step(v).unwrap();
        if r.events.iter().any(|e| matches!(e, Event::Switch(_))) {
            at.push(sim.data.steps);
        }
        assert_eq!(sim.data.time, sim.data.steps as f64 * 1e-3, "one clock");
        assert_eq!(
            (sim.data.energy.steps, sim.data.energy.time),
            (sim.data.steps, sim.data.time)
        );
    }
    assert_eq!(at, vec![100_001, 100_701]);
    assert_eq!(sim.data.controller.dwell_steps(), 0);
}
