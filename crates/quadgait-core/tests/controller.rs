//! The controller on its own: observation in, commands out, as a robot stack runs it.

use nalgebra::Vector3;
use quadgait_core::kinematics::LegFrame;
use quadgait_core::{
    step, Controller, Data, Events, LegObservation, Model, Observation, Params, Plant,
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
        let cmd = ctrl.update(&model, &obs, v);
        let mut events = Events::new();
        plant.advance(&model, &cmd, &mut events).unwrap();
        assert_eq!(plant, sim.plant, "step {k}");
        assert_eq!(ctrl, sim.controller, "step {k}");
    }
    assert_eq!(ctrl.gait, 1, "the hand-driven loop switched to trot too");
}

#[test]
fn commands_produce_the_pd_wrench_through_the_observed_stance_legs() {
    let p = Params::default();
    let model = Model::new(p.clone()).unwrap();
    let mut ctrl = Controller::new(&model, 1);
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
    let cmd = ctrl.update(&model, &obs, 3.0);
    // Swing legs get no effort; stance legs push.
    assert_eq!(cmd.tau[1], [0.0; 3]);
    assert_eq!(cmd.tau[2], [0.0; 3]);
    assert!(cmd.active[0] && cmd.active[3]);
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
    let g = model.gait(cmd.gait as usize);
    for i in 0..4 {
        assert_eq!(cmd.stance[i], g.in_stance(ctrl.cpg.phase[i]));
    }
}

#[test]
fn a_garbage_observation_never_hangs_or_panics() {
    let model = Model::new(Params::default()).unwrap();
    let mut ctrl = Controller::new(&model, 0);
    let nasty = [
        f64::NAN,
        f64::INFINITY,
        -f64::INFINITY,
        1e308,
        -1e308,
        5e-324,
        0.0,
    ];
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
            let cmd = ctrl.update(&model, &obs, 1.0);
            // Whatever came out, no leg pulls on the ground.
            for i in 0..4 {
                assert!(!(cmd.force[i][1] < 0.0), "{x} {y}: {:?}", cmd.force[i]);
            }
        }
    }
}
