//! A run that cannot hold the trunk stops with a reported event, never garbage.

use quadgait_core::{Event, HaltReason, Params, Simulator, StepError};

#[test]
fn a_weak_controller_falls_and_reports_it() {
    let mut p = Params::default();
    // Ten times too little vertical stiffness and damping: the bound sinks.
    p.control.k_y = 5.0e2;
    p.control.b_y = 7.0e1;
    p.switching.enabled = false;
    let mut sim = Simulator::new(p, "gallop", 9.0).unwrap();
    let mut halt = None;
    for _ in 0..20_000 {
        let r = sim.step(9.0).unwrap();
        for e in &r.events {
            if let Event::Halt(h) = e {
                halt = Some(*h);
            }
        }
        // Everything reported before the halt is finite.
        assert!(sim.data.plant.position.iter().all(|x| x.is_finite()));
        if halt.is_some() {
            break;
        }
    }
    let h = halt.expect("the weak bound should fall");
    assert!(h.is_fall(), "{h:?}");
    assert_eq!(sim.data.halted, Some(h));
    // Further steps are refused, and say why.
    assert_eq!(sim.step(9.0).unwrap_err(), StepError::Halted(h));
    assert!(matches!(
        h,
        HaltReason::TrunkOnGround | HaltReason::HipOnGround(_) | HaltReason::LegHorizontal(_)
    ));
}

#[test]
fn very_light_vertical_damping_makes_the_bound_fall_but_not_the_walk() {
    // B_Y at 5 % (damping ratio ~0.035): the bound's flight phases pump the trunk down.
    let mut p = Params::default();
    p.control.b_y *= 0.05;
    p.switching.enabled = false;
    let mut bound = Simulator::new(p.clone(), "gallop", 9.0).unwrap();
    let fell_bound = bound.run_for(10.0, |_| 9.0, |_, _| {}).unwrap();
    let mut walk = Simulator::new(p, "walk", 1.0).unwrap();
    let fell_walk = walk.run_for(10.0, |_| 1.0, |_, _| {}).unwrap();
    assert!(
        fell_bound.is_some_and(|h| h.is_fall()),
        "the lightly damped bound should fall"
    );
    assert_eq!(fell_walk, None);
}

/// Largest sag of the trunk's vertical PD loop (a damped oscillator: the controller
/// compensates the weight and the stance legs deliver the wrench exactly) after a
/// downward kick of `v_down` m/s: `v/omega exp(-zeta phi / sqrt(1 - zeta^2))` with
/// `phi = atan(sqrt(1 - zeta^2) / zeta)`, omega = sqrt(K_Y/m), zeta = B_Y / (2 sqrt(K_Y m)).
fn largest_sag(p: &Params, v_down: f64) -> f64 {
    let (m, k, b) = (p.body.mass, p.control.k_y, p.control.b_y);
    let omega = (k / m).sqrt();
    let zeta = b / (2.0 * (k * m).sqrt());
    let wd = (1.0 - zeta * zeta).sqrt();
    v_down / omega * (-zeta / wd * (wd / zeta).atan()).exp()
}

#[test]
fn a_trunk_thrown_down_faster_than_the_legs_can_stop_it_falls() {
    // Walk at 1 m/s, switching off; at 1 s the trunk is given a downward velocity. The
    // vertical loop stops it after the sag of the closed form, so it reaches the ground
    // (hip at Y = 0, the trunk level) exactly when that sag exceeds Y_d: v_crit = 26.1 m/s
    // with the defaults.
    let mut p = Params::default();
    p.switching.enabled = false;
    let v_crit = p.control.height / largest_sag(&p, 1.0);
    assert!((v_crit - 26.1).abs() < 0.1, "{v_crit}");
    for (factor, falls) in [(0.5, false), (0.8, false), (1.1, true)] {
        let mut sim = Simulator::new(p.clone(), "walk", 1.0).unwrap();
        sim.run_for(1.0, |_| 1.0, |_, _| {}).unwrap();
        let y0 = sim.data.plant.position[1];
        sim.data.plant.velocity[1] = -factor * v_crit;
        let mut lowest = f64::INFINITY;
        let halt = sim
            .run_for(
                2.0,
                |_| 1.0,
                |d, r| {
                    lowest = lowest.min(d.plant.position[1]);
                    // Every step before the halt reports finite values.
                    assert!(r
                        .diagnostics
                        .legs
                        .iter()
                        .all(|l| l.tau.iter().all(|t| t.is_finite())));
                },
            )
            .unwrap();
        if falls {
            let h = halt.expect("the thrown trunk should fall");
            assert!(h.is_fall(), "{h:?}");
            assert!(
                matches!(h, HaltReason::HipOnGround(_) | HaltReason::TrunkOnGround),
                "{h:?}"
            );
            assert_eq!(sim.data.halted, Some(h));
            // It lands on the step at which the oscillator's recurrence reaches Y = 0.
            let (m, c) = (p.body.mass, &p.control);
            let (mut x, mut v, mut n) = (y0 - c.height, -factor * v_crit, 0);
            while c.height + x > 0.0 {
                v += p.dt * (c.k_y * -x - c.b_y * v) / m;
                x += p.dt * v;
                n += 1;
            }
            let t_land = 1.0 + n as f64 * p.dt;
            assert!(
                (sim.data.time - t_land).abs() < 1e-9,
                "{h:?} at {} s, recurrence {t_land} s",
                sim.data.time
            );
            assert_eq!(sim.step(1.0).unwrap_err(), StepError::Halted(h));
        } else {
            assert_eq!(halt, None, "factor {factor}");
            // The step integrates that oscillator by semi-implicit Euler; iterated here from
            // the PD law, its lowest point is the simulated one.
            let (m, c) = (p.body.mass, &p.control);
            let (mut x, mut v, mut low) = (y0 - c.height, -factor * v_crit, f64::INFINITY);
            for _ in 0..2000 {
                v += p.dt * (c.k_y * -x - c.b_y * v) / m;
                x += p.dt * v;
                low = low.min(c.height + x);
            }
            assert!(
                (lowest - low).abs() < 1e-12,
                "factor {factor}: lowest {lowest}, recurrence {low}"
            );
            // And within the discretisation error (1.25 % at omega dt = 0.01) of the
            // continuous closed form.
            let sag = (y0 - lowest) / largest_sag(&p, factor * v_crit);
            assert!(
                (sag - 1.0).abs() < 0.015,
                "factor {factor}: sag ratio {sag}"
            );
        }
    }
}

#[test]
fn a_pitch_kick_decays_as_the_pitch_pd_loop_predicts() {
    // psi'' = (K_psi (psi_d - psi) - B_psi psi') / I while the stance legs deliver the
    // wrench (they do in the walk, with ankle torque): kicked at 0.5 rad/s, the attitude
    // follows the semi-implicit Euler recurrence of that loop step for step.
    let mut p = Params::default();
    p.switching.enabled = false;
    let mut sim = Simulator::new(p.clone(), "walk", 1.0).unwrap();
    sim.run_for(1.0, |_| 1.0, |_, _| {}).unwrap();
    let c = &p.control;
    let (mut psi, mut rate) = (sim.data.plant.position[2], 0.5);
    sim.data.plant.velocity[2] = rate;
    let mut worst = 0.0f64;
    for _ in 0..1500 {
        sim.step(1.0).unwrap();
        rate += p.dt * (c.k_psi * (c.pitch - psi) - c.b_psi * rate) / p.body.inertia;
        psi += p.dt * rate;
        worst = worst.max((sim.data.plant.position[2] - psi).abs());
    }
    // Measured 1e-16 rad; the kick itself moves psi by about 0.023 rad.
    assert!(worst < 1e-12, "pitch off the PD recurrence by {worst} rad");
}

#[test]
fn any_non_finite_value_in_the_state_halts_as_diverged() {
    // A swing leg's angle, length or stored foot is not used by the trunk's dynamics, so a
    // NaN there would stay hidden: the check looks at every value.
    let mut p = Params::default();
    p.switching.enabled = false;
    let base = Simulator::new(p, "gallop", 9.0).unwrap();
    let swing = (0..4)
        .find(|&i| !base.data.plant.legs[i].contact)
        .expect("a leg in swing");
    for field in 0..4 {
        let mut sim = base.clone();
        let leg = &mut sim.data.plant.legs[swing];
        match field {
            0 => leg.theta = f64::NAN,
            1 => leg.length = f64::INFINITY,
            2 => leg.foot_x = f64::NAN,
            _ => sim.data.plant.velocity[1] = f64::NAN,
        }
        let r = sim.step(9.0).unwrap();
        assert_eq!(r.halt(), Some(HaltReason::NonFinite), "field {field}");
        assert!(!HaltReason::NonFinite.is_fall());
    }
}
