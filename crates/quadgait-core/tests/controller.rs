//! The controller on its own: observation in, commands out, as a robot stack runs it.

mod common;

use common::plant_bits;
use nalgebra::Vector3;
use quadgait_core::kinematics::LegFrame;
use quadgait_core::{
    step, Controller, Data, Events, LegObservation, Model, Observation, Params, Plant, StepError,
};

#[test]
fn controller_plus_plant_by_hand_equals_the_simulator() {
    let model = Model::new(Params::default()).unwrap();
    let mut sim = Data::new(&model, 0, 1.0).unwrap();
    // The same start, driven as a robot loop would: observe, control, actuate.
    let mut ctrl: Controller = sim.controller;
    let mut plant: Plant = sim.plant;
    for k in 0..5000 {
        let v = if k < 2000 { 1.0 } else { 3.0 };
        step(&model, &mut sim, v).unwrap();
        let obs = plant.observe();
        let out = ctrl.update(&model, &obs, v).unwrap();
        let mut events = Events::new();
        plant
            .advance(&model, &out.command, &out.telemetry.wrench, &mut events)
            .unwrap();
        assert_eq!(plant, sim.plant, "step {k}");
        assert_eq!(ctrl, sim.controller, "step {k}");
    }
    assert_eq!(ctrl.gait(), 1, "the hand-driven loop switched to trot too");
}

#[test]
fn commands_produce_the_pd_wrench_through_the_observed_stance_legs() {
    let p = Params::default();
    let model = Model::new(p.clone()).unwrap();
    let mut ctrl = Controller::new(&model, 1).unwrap();
    // A robot's observation: level trunk slightly low and slow, diagonal pair LF+RH down.
    let (y, vx) = (1.15, 2.5);
    let legs = [
        LegObservation {
            theta: -0.2,
            length: 1.15 / 0.2f64.cos(),
            contact: true,
        },
        LegObservation {
            theta: 0.3,
            length: 1.08,
            contact: false,
        },
        LegObservation {
            theta: 0.35,
            length: 1.08,
            contact: false,
        },
        LegObservation {
            theta: 0.1,
            length: 1.15 / 0.1f64.cos(),
            contact: true,
        },
    ];
    let obs = Observation {
        position: [0.0, y, p.control.pitch],
        velocity: [vx, 0.0, 0.0],
        legs,
    };
    let out = ctrl.update(&model, &obs, 3.0).unwrap();
    let (cmd, tel) = (out.command, out.telemetry);
    // Swing legs get no effort; stance legs push.
    assert_eq!(cmd.tau[1], [0.0; 3]);
    assert_eq!(cmd.tau[2], [0.0; 3]);
    assert!(tel.active[0] && tel.active[3]);
    // The legs together produce the PD wrench of (B.1)-(B.3) plus weight support.
    let want = Vector3::new(
        p.control.b_x * (3.0 - vx),
        p.control.k_y * (p.control.height - y) + p.body.mass * p.body.gravity,
        0.0,
    );
    let (s, c) = p.control.pitch.sin_cos();
    let mut got = Vector3::zeros();
    for i in [0, 3] {
        let j = LegFrame::new(legs[i].theta, legs[i].length, s, c, p.body.hip_offset[i]).jacobian();
        got += j.tr_mul(&Vector3::from(cmd.tau[i]));
    }
    assert!((got - want).norm() < 1e-6 * want.norm(), "{got} vs {want}");
    // The contact schedule comes from the phases, not from the observation.
    let g = model.gait(tel.gait);
    for i in 0..4 {
        assert_eq!(cmd.stance[i], g.in_stance(ctrl.cpg().phase[i]));
    }
}

#[test]
fn a_garbage_observation_is_refused_and_an_accepted_one_gives_finite_efforts() {
    // Every combination of nasty values: refused with the field named (and the controller
    // untouched), or accepted, and then every effort and force is finite and no leg pulls.
    let model = Model::new(Params::default()).unwrap();
    let mut ctrl = Controller::new(&model, 0).unwrap();
    let nasty = [
        f64::NAN,
        f64::INFINITY,
        -f64::INFINITY,
        1e308,
        -1e308,
        5e-324,
        0.0,
        0.3,
        1.2,
    ];
    let (mut refused, mut accepted) = (0, 0);
    for &x in &nasty {
        for &y in &nasty {
            let leg = LegObservation {
                theta: x,
                length: y,
                contact: true,
            };
            let obs = Observation {
                position: [x, y, x],
                velocity: [y, x, y],
                legs: [leg; 4],
            };
            let before = ctrl;
            match ctrl.update(&model, &obs, 1.0) {
                Err(StepError::InvalidObservation(e)) => {
                    refused += 1;
                    assert_eq!(ctrl, before);
                    let bad = [obs.position[0], obs.position[1], obs.position[2]];
                    let named = ["position", "velocity", "legs.theta", "legs.length"];
                    assert!(named.contains(&e.field), "{e}");
                    assert!(
                        e.value.to_bits() == x.to_bits() || e.value.to_bits() == y.to_bits(),
                        "{e} for {bad:?}"
                    );
                }
                Err(e) => panic!("{x} {y}: {e}"),
                Ok(out) => {
                    accepted += 1;
                    let t = &out.telemetry;
                    for i in 0..4 {
                        assert!(out.command.tau[i].iter().all(|v| v.is_finite()), "{x} {y}");
                        assert!(t.force[i].iter().all(|v| v.is_finite()), "{x} {y}");
                        assert!(t.force[i][1] >= 0.0, "{x} {y}: {:?}", t.force[i]);
                    }
                }
            }
        }
    }
    // Only (x, y) both in {0, 0.3} or {0.3, 1.2}-like pairs pass every bound.
    assert!(
        accepted > 0 && refused > accepted,
        "{accepted} accepted, {refused} refused"
    );
    // A bad speed and a gait off the ladder are refused too.
    let obs = Data::new(&model, 0, 1.0).unwrap().plant.observe();
    for v in [f64::NAN, -1.0, f64::INFINITY] {
        assert!(matches!(
            ctrl.update(&model, &obs, v),
            Err(StepError::InvalidSpeed(_))
        ));
    }
    let two = Model::new(Params {
        gaits: quadgait_core::GaitLadder::from_gaits(&[
            quadgait_core::Gait::new("trot", 0.5),
            quadgait_core::Gait::new("gallop", 0.25),
        ])
        .unwrap(),
        ..Params::default()
    })
    .unwrap();
    let gallop = Controller::new(&model, 2).unwrap();
    let mut moved = gallop;
    assert!(matches!(
        moved.update(&two, &obs, 1.0),
        Err(StepError::GaitOutOfRange(g)) if g == 2
    ));
    assert!(matches!(
        moved.advance(&two, &obs, 1.0),
        Err(StepError::GaitOutOfRange(g)) if g == 2
    ));
    assert!(matches!(
        moved.advance(&model, &obs, f64::NAN),
        Err(StepError::InvalidSpeed(_))
    ));
    assert_eq!(moved, gallop);
    assert_eq!(Controller::new(&model, 3).unwrap_err().field, "gait");
}

/// Leg Jacobian of docs/MODEL.md section 2, rows (hip, knee, ankle), written out from the spec.
fn spec_jacobian(theta: f64, r: f64, psi: f64, l: f64) -> nalgebra::Matrix3<f64> {
    let (s, c) = theta.sin_cos();
    let (ss, cs) = (psi + theta).sin_cos();
    nalgebra::Matrix3::new(
        c / r,
        -s / r,
        l * cs / r + 1.0,
        s,
        c,
        l * ss,
        c / r,
        -s / r,
        l * cs / r,
    )
}

#[test]
fn four_stance_legs_with_distinct_hips_share_the_pd_wrench_by_minimum_norm() {
    // Every leg on the ground, each hip at its own offset (so a swapped offset or a leg
    // read with another's geometry shows), a pitched, moving trunk.
    let mut p = Params::default();
    p.body.hip_offset = [0.7, 0.55, -0.45, -0.8];
    let model = Model::new(p.clone()).unwrap();
    let mut ctrl = Controller::new(&model, 1).unwrap();
    let (y, psi) = (1.17, p.control.pitch + 0.03);
    let vel = [2.6, -0.1, 0.05];
    let thetas = [-0.25, 0.1, -0.05, 0.3];
    let mut legs = [LegObservation::default(); 4];
    for i in 0..4 {
        let hip_y = y - p.body.hip_offset[i] * psi.cos();
        legs[i] = LegObservation {
            theta: thetas[i],
            length: hip_y / thetas[i].cos(),
            contact: true,
        };
    }
    let obs = Observation {
        position: [0.0, y, psi],
        velocity: vel,
        legs,
    };
    let out = ctrl.update(&model, &obs, 3.0).unwrap();
    let (cmd, tel) = (out.command, out.telemetry);
    let c = &p.control;
    let want = [
        c.b_x * (3.0 - vel[0]),
        c.k_y * (c.height - y) - c.b_y * vel[1] + p.body.mass * p.body.gravity,
        c.k_psi * (c.pitch - psi) - c.b_psi * vel[2],
    ];
    // Free-body balance of each massless leg (docs/MODEL.md section 2): the force at the hip, and
    // the moment about the centre of mass of that force plus the hip torque.
    let mut total = [0.0; 3];
    let j0 = spec_jacobian(thetas[0], legs[0].length, psi, p.body.hip_offset[0]);
    let y_common = j0.try_inverse().unwrap() * Vector3::from(cmd.tau[0]);
    for i in 0..4 {
        assert!(tel.active[i], "leg {i} dropped: {:?}", tel.force);
        let (th, r, l) = (thetas[i], legs[i].length, p.body.hip_offset[i]);
        let [th_h, t_k, t_a] = cmd.tau[i];
        let fx = t_k * th.sin() + (th_h + t_a) * th.cos() / r;
        let fy = t_k * th.cos() - (th_h + t_a) * th.sin() / r;
        let m = l * (psi.sin() * fy + psi.cos() * fx) + th_h;
        assert!(fy >= 0.0, "leg {i} pulls: {fy}");
        for (got, want) in tel.force[i].iter().zip([fx, fy]) {
            assert!(
                (got - want).abs() <= 1e-9 * want.abs().max(1.0),
                "leg {i}: {got} vs {want}"
            );
        }
        total[0] += fx;
        total[1] += fy;
        total[2] += m;
        // Minimum norm: the stacked efforts lie in the range of J_s, tau_i = J_i y with one
        // y for all legs.
        let j = spec_jacobian(th, r, psi, l);
        let ti = j * y_common;
        for k in 0..3 {
            assert!(
                (ti[k] - cmd.tau[i][k]).abs() <= 1e-7 * ti.norm(),
                "leg {i}: tau {:?} is not J_i y ({ti})",
                cmd.tau[i]
            );
        }
        // Joint rates J_i qdot, reported for the energy integrals.
        let rate = j * Vector3::from(vel);
        for k in 0..3 {
            assert!(
                (rate[k] - tel.joint_rate[i][k]).abs() < 1e-12,
                "leg {i} rate {k}"
            );
        }
    }
    for k in 0..3 {
        assert!(
            (total[k] - want[k]).abs() <= 1e-9 * want[1],
            "component {k}: {total:?} vs {want:?}"
        );
        assert!(
            (tel.wrench[k] - want[k]).abs() <= 1e-9 * want[1],
            "wrench {k}: {:?}",
            tel.wrench
        );
    }
}

#[test]
fn hip_targets_follow_eqs_20_and_21_with_each_legs_own_hip_height() {
    // A pitched attitude target makes the nominal hip heights h_i = Y_d - l_i cos psi_d
    // differ leg by leg, so each leg's target must use its own.
    use std::f64::consts::PI;
    let mut p = Params::default();
    p.control.pitch = PI / 2.0 + 0.15;
    p.body.hip_offset = [0.7, 0.55, -0.45, -0.8];
    p.switching.enabled = false;
    let model = Model::new(p.clone()).unwrap();
    for (gait, beta) in [(0usize, 0.75), (1, 0.5), (2, 0.25)] {
        let data = Data::new(&model, gait, 2.0).unwrap();
        let mut ctrl = data.controller;
        let speed = 2.5;
        let mut stance_seen = 0;
        for _ in 0..400 {
            let cmd = ctrl
                .update(&model, &data.plant.observe(), speed)
                .unwrap()
                .command;
            let period = p.cpg.swing_time / (1.0 - beta);
            for i in 0..4 {
                let h = p.control.height - p.body.hip_offset[i] * p.control.pitch.cos();
                let phi = ctrl.cpg().phase[i];
                let stance = phi <= PI * beta || phi >= (2.0 - beta) * PI;
                let want = if stance {
                    let tilde = if phi <= PI * beta {
                        phi
                    } else {
                        phi - 2.0 * PI
                    };
                    (speed / h * period / (2.0 * PI) * tilde).atan()
                } else {
                    -(phi - PI) / ((1.0 - beta) * PI) * (speed / h * beta * period / 2.0).atan()
                };
                assert!(
                    (cmd.hip_target[i] - want).abs() < 1e-12,
                    "gait {gait} leg {i} phase {phi}: {} vs {want}",
                    cmd.hip_target[i]
                );
                assert_eq!(cmd.stance[i], stance);
                stance_seen += usize::from(stance);
            }
        }
        // Both branches ran: about beta of the leg-steps are in stance.
        let share = stance_seen as f64 / 1600.0;
        assert!(
            share > 0.1 && share < 0.9,
            "gait {gait}: stance share {share}"
        );
    }
}

#[test]
fn efforts_then_advance_equal_one_update_bit_for_bit() {
    // The split a robot uses (apply efforts, then advance the pattern generator) is the
    // same computation as one update, over a walk-to-trot switch.
    let model = Model::new(Params::default()).unwrap();
    let mut data = Data::new(&model, 0, 1.0).unwrap();
    let mut split = data.controller;
    for k in 0..4000 {
        let v = if k < 1000 { 1.0 } else { 3.0 };
        let obs = data.plant.observe();
        let e = quadgait_core::efforts(&model, &obs, v);
        let (cmd, tel) = split.advance(&model, &obs, v).unwrap();
        let report = step(&model, &mut data, v).unwrap();
        assert_eq!(split, data.controller, "step {k}");
        assert_eq!(
            cmd.tau, [[0.0; 3]; 4],
            "advance leaves the efforts to stage 1"
        );
        let d = &report.diagnostics;
        for i in 0..4 {
            assert_eq!(d.legs[i].tau, e.tau[i], "step {k}");
            assert_eq!(d.legs[i].force, e.force[i], "step {k}");
            assert_eq!(d.legs[i].hip_target, cmd.hip_target[i], "step {k}");
        }
        assert_eq!(
            (d.gait, d.energy.to_bits()),
            (tel.gait, tel.energy.to_bits())
        );
    }
    assert_eq!(split.gait(), 1);

    // Outputs: one update against the two stages from one state.
    let mut a = data.controller;
    let mut b = a;
    let obs = data.plant.observe();
    let out = a.update(&model, &obs, 3.0).unwrap();
    let e = quadgait_core::efforts(&model, &obs, 3.0);
    let (cmd, tel) = b.advance(&model, &obs, 3.0).unwrap();
    assert_eq!(a, b);
    assert_eq!(out.command.tau, e.tau);
    assert_eq!(out.command.hip_target, cmd.hip_target);
    assert_eq!(out.command.stance, cmd.stance);
    assert_eq!(out.telemetry.force, e.force);
    assert_eq!(out.telemetry.wrench, e.wrench);
    assert_eq!(out.telemetry.joint_rate, e.joint_rate);
    assert_eq!(out.telemetry.active, e.active);
    assert_eq!(out.telemetry.gait, tel.gait);
    assert_eq!(out.telemetry.energy.to_bits(), tel.energy.to_bits());
}

#[test]
fn each_observation_bound_is_where_it_is_written() {
    // One value at a time just inside and just outside its documented bound.
    use quadgait_core::controller::{MAX_LEG_LENGTH, MAX_OBSERVED, MIN_LEG_LENGTH};
    let model = Model::new(Params::default()).unwrap();
    let base = Data::new(&model, 1, 3.0).unwrap().plant.observe();
    assert_eq!(base.validate(), Ok(()));
    let half = std::f64::consts::FRAC_PI_2;
    let field = |o: &Observation| {
        o.validate()
            .err()
            .map(|e| (e.path().to_string(), e.to_string()))
    };
    for j in 0..3 {
        for sign in [1.0, -1.0] {
            let mut o = base;
            o.position[j] = sign * MAX_OBSERVED;
            o.velocity[j] = sign * MAX_OBSERVED;
            assert_eq!(o.validate(), Ok(()), "{j} {sign}");
            o.position[j] = sign * 2.0 * MAX_OBSERVED;
            let (path, msg) = field(&o).unwrap();
            assert_eq!(path, format!("position[{j}]"));
            assert!(msg.contains("must be in [-1000000, 1000000]"), "{msg}");
            let mut o = base;
            o.velocity[j] = sign * 2.0 * MAX_OBSERVED;
            assert_eq!(field(&o).unwrap().0, format!("velocity[{j}]"));
        }
    }
    for i in 0..4 {
        for (theta, ok) in [
            (half * 0.999, true),
            (half, false),
            (-half, false),
            (1.6, false),
        ] {
            let mut o = base;
            o.legs[i].theta = theta;
            match field(&o) {
                None => assert!(ok, "theta {theta} accepted"),
                Some((path, msg)) => {
                    assert!(!ok, "theta {theta} refused: {msg}");
                    assert_eq!(path, format!("legs[{i}].theta"));
                    // Bounds shown short (ShownBound), in full where one equals the value.
                    let inner = msg
                        .split("must be in (")
                        .nth(1)
                        .and_then(|r| r.split(')').next())
                        .unwrap_or_else(|| panic!("{msg}"));
                    let (lo, hi) = inner.split_once(", ").unwrap();
                    let (lo, hi): (f64, f64) = (lo.parse().unwrap(), hi.parse().unwrap());
                    assert!(
                        (lo + half).abs() < 1e-3 && (hi - half).abs() < 1e-3,
                        "{msg}"
                    );
                    if theta == half {
                        assert_eq!(hi, half, "{msg}");
                    }
                }
            }
        }
        for (length, ok) in [
            (MIN_LEG_LENGTH, true),
            (MAX_LEG_LENGTH, true),
            (MIN_LEG_LENGTH * 0.99, false),
            (MAX_LEG_LENGTH * 1.01, false),
        ] {
            let mut o = base;
            o.legs[i].length = length;
            assert_eq!(o.validate().is_ok(), ok, "length {length}");
        }
    }
}

#[test]
fn the_dwell_after_a_switch_is_dwell_cycles_of_the_new_period_in_steps() {
    let p = Params::default();
    let model = Model::new(p.clone()).unwrap();
    let mut data = Data::new(&model, 0, 1.0).unwrap();
    let mut seen = false;
    for _ in 0..5000 {
        let r = step(&model, &mut data, 3.0).unwrap();
        if let Some(quadgait_core::Event::Switch(s)) = r
            .events
            .iter()
            .find(|e| matches!(e, quadgait_core::Event::Switch(_)))
        {
            let period = p.cpg.swing_time / (1.0 - p.gaits.gaits()[s.to.index()].beta);
            let want = (p.switching.dwell_cycles * period / p.dt).round() as u64;
            assert_eq!(data.controller.dwell_steps(), want);
            seen = true;
            break;
        }
    }
    assert!(seen, "no switch");
    step(&model, &mut data, 3.0).unwrap();
    let period = p.cpg.swing_time / (1.0 - p.gaits.gaits()[1].beta);
    let want = (p.switching.dwell_cycles * period / p.dt).round() as u64 - 1;
    assert_eq!(data.controller.dwell_steps(), want);
}

#[test]
fn a_plant_alone_replaying_the_commands_of_a_run_goes_through_its_states_bit_for_bit() {
    // With and without ankle torque (the plant then ignores T_a, as the controller's
    // solve does), across a walk -> trot switch.
    for ankle in [true, false] {
        let mut p = Params::default();
        p.control.ankle_torque = ankle;
        let model = Model::new(p).unwrap();
        let mut sim = Data::new(&model, 0, 1.0).unwrap();
        let mut plant: Plant = sim.plant;
        let mut switched = false;
        for k in 0..4000 {
            let v = if k < 1500 { 1.0 } else { 3.0 };
            let (report, out) = quadgait_core::step_with_output(&model, &mut sim, v).unwrap();
            switched |= out.telemetry.switch.is_some();
            let (wrench, _) = plant.efforts_wrench(&model, &out.command.tau);
            assert_eq!(
                wrench.map(f64::to_bits),
                out.telemetry.wrench.map(f64::to_bits),
                "ankle {ankle}, step {k}: the plant's wrench is the controller's"
            );
            let mut events = Events::new();
            quadgait_core::step_plant(&model, &mut plant, &out.command, &mut events).unwrap();
            assert_eq!(
                plant_bits(&plant),
                plant_bits(&sim.plant),
                "ankle {ankle}, step {k}"
            );
            let touch: Vec<_> = report
                .events
                .iter()
                .filter(|e| !matches!(e, quadgait_core::Event::Switch(_)))
                .collect();
            assert_eq!(touch, events.iter().collect::<Vec<_>>(), "step {k}");
        }
        assert!(switched, "ankle {ankle}: the run switched gait");
    }
}

#[test]
fn a_plant_alone_slips_where_the_simulator_does() {
    let mut p = Params::default();
    p.body.friction = Some(0.05);
    let model = Model::new(p).unwrap();
    let mut sim = Data::new(&model, 0, 1.0).unwrap();
    let mut plant: Plant = sim.plant;
    for k in 0..4000 {
        let (report, out) = quadgait_core::step_with_output(&model, &mut sim, 3.0).unwrap();
        let mut events = Events::new();
        let got = quadgait_core::step_plant(&model, &mut plant, &out.command, &mut events);
        match report.halt() {
            Some(h) => {
                assert_eq!(got, Err(h), "step {k}");
                return;
            }
            None => assert_eq!(got, Ok(()), "step {k}"),
        }
    }
    panic!("no slip at friction 0.05");
}
