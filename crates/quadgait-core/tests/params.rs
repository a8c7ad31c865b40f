//! Invalid parameters are rejected with the field named; valid ones pass.

use quadgait_core::{Data, Gait, GaitLadder, Model, Params, Simulator};

fn expect_error(mutate: impl FnOnce(&mut Params), field: &str, shown: &str) {
    let mut p = Params::default();
    mutate(&mut p);
    let err = Model::new(p).expect_err(field);
    assert_eq!(err.field, field);
    let msg = err.to_string();
    assert!(
        msg.contains(shown),
        "message {msg:?} should contain {shown:?}"
    );
}

#[test]
fn defaults_are_valid() {
    Model::new(Params::default()).unwrap();
}

#[test]
fn a_table_of_invalid_values_is_rejected_by_field() {
    expect_error(
        |p| p.body.mass = -3.0,
        "body.mass",
        "body.mass must be > 0, got -3",
    );
    expect_error(
        |p| p.body.inertia = 0.0,
        "body.inertia",
        "body.inertia must be > 0, got 0",
    );
    expect_error(
        |p| p.body.gravity = f64::NAN,
        "body.gravity",
        "must be finite, got NaN",
    );
    expect_error(
        |p| p.body.hip_offset[2] = 0.0,
        "body.hip_offset",
        "body.hip_offset[2] must be non-zero",
    );
    expect_error(|p| p.control.height = -1.2, "control.height", "got -1.2");
    expect_error(
        |p| p.control.k_y = f64::INFINITY,
        "control.k_y",
        "must be finite, got inf",
    );
    expect_error(|p| p.control.b_psi = -1.0, "control.b_psi", "must be > 0");
    expect_error(
        |p| p.control.pitch = 4.0,
        "control.pitch",
        "must be in (0, 3.14",
    );
    expect_error(|p| p.cpg.swing_time = 0.0, "cpg.swing_time", "must be > 0");
    expect_error(|p| p.cpg.swing_lag = -0.01, "cpg.swing_lag", "must be > 0");
    expect_error(
        |p| p.cpg.coupling_gain = -5.0,
        "cpg.coupling_gain",
        "must be > 0",
    );
    expect_error(
        |p| p.cpg.beta0 = 0.6,
        "cpg.beta0",
        "must be in (0.25, 0.5), got 0.6",
    );
    expect_error(|p| p.cpg.beta0 = 0.5, "cpg.beta0", "got 0.5");
    expect_error(
        |p| p.energy.viscosity = 0.0,
        "energy.viscosity",
        "must be > 0",
    );
    expect_error(
        |p| p.switching.ratio = 1.1,
        "switching.ratio",
        "must be > 1.155, got 1.1",
    );
    expect_error(
        |p| p.switching.dwell_cycles = -1.0,
        "switching.dwell_cycles",
        "must be >= 0",
    );
    expect_error(|p| p.dt = 0.0, "dt", "dt must be > 0, got 0");
    expect_error(|p| p.dt = 0.1, "dt", "dt must be <= 0.01");
    expect_error(|p| p.dt = 1e-9, "dt", "dt must be >= 0.000001");
    expect_error(
        |p| {
            p.gaits =
                GaitLadder::from_gaits(&[Gait::new("walk", 0.75), Gait::new("odd", 1.2)]).unwrap()
        },
        "gaits.beta",
        "gaits[1].beta must be in [0.01, 0.99], got 1.2",
    );
    expect_error(
        |p| {
            p.gaits =
                GaitLadder::from_gaits(&[Gait::new("trot", 0.5), Gait::new("walk", 0.75)]).unwrap()
        },
        "gaits.beta",
        "gaits[1].beta must be < 0.5",
    );
    expect_error(
        |p| p.gaits = GaitLadder::from_gaits(&[]).unwrap(),
        "gaits",
        "gaits must hold 1 to 8 gaits, got 0",
    );
}

#[test]
fn too_many_gaits_is_an_error_not_a_panic() {
    let many: Vec<Gait> = (0..9)
        .map(|k| Gait::new("g", 0.9 - 0.05 * k as f64))
        .collect();
    let err = GaitLadder::from_gaits(&many).unwrap_err();
    assert_eq!(err.field, "gaits");
}

#[test]
fn bad_initial_conditions_are_errors() {
    let model = Model::new(Params::default()).unwrap();
    // The core names its own arguments; front ends add their prefix (`initial.`).
    assert_eq!(Data::new(&model, 3, 1.0).unwrap_err().field, "gait");
    assert_eq!(Data::new(&model, 0, f64::NAN).unwrap_err().field, "speed");
    assert_eq!(Data::new(&model, 0, -1.0).unwrap_err().field, "speed");
    let err = Simulator::new(Params::default(), "canter", 1.0).unwrap_err();
    assert_eq!(err.to_string(), "gait must name a gait of the ladder");
}

#[test]
fn bad_speed_commands_are_refused_and_leave_the_state_alone() {
    let mut sim = Simulator::new(Params::default(), "walk", 1.0).unwrap();
    let before = sim.data;
    for v in [f64::NAN, f64::INFINITY, -0.5] {
        let err = sim.step(v).unwrap_err();
        assert!(
            err.to_string()
                .starts_with("speed must be in [0, 1000] m/s, got "),
            "{err}"
        );
    }
    assert_eq!(sim.data, before);
}

#[test]
fn a_state_with_a_gait_off_the_ladder_is_refused() {
    // A gallop state restored into a model whose ladder has two gaits.
    let gallop = Simulator::new(Params::default(), "gallop", 9.0).unwrap();
    let mut p = Params::default();
    p.gaits = quadgait_core::GaitLadder::from_gaits(&p.gaits.gaits()[1..]).unwrap();
    let mut sim = Simulator::new(p, "trot", 3.0).unwrap();
    sim.data = gallop.data;
    let err = sim.step(1.0).unwrap_err();
    assert!(matches!(err, quadgait_core::StepError::GaitOutOfRange(g) if g == 2));
    assert_eq!(
        err.to_string(),
        "controller.gait 2 is not on the model's ladder"
    );
    assert_eq!(sim.data, gallop.data);
    let e = sim.data.validate(&sim.model).unwrap_err();
    assert_eq!(
        e.to_string(),
        "controller.gait must be an index below 2, got 2"
    );
}

#[test]
fn boundaries_of_the_accepted_ranges() {
    use quadgait_core::params::{MAX_DT, MIN_DT};
    use std::f64::consts::PI;
    // The step bounds themselves are accepted; the pitch interval (0, pi) is open.
    for dt in [MIN_DT, MAX_DT] {
        let mut p = Params::default();
        p.dt = dt;
        assert!(Model::new(p).is_ok(), "dt = {dt}");
    }
    expect_error(|p| p.dt = MAX_DT * 1.0000001, "dt", "dt must be");
    expect_error(|p| p.dt = MIN_DT * 0.9999999, "dt", "dt must be");
    for pitch in [0.0, PI] {
        expect_error(
            |p| p.control.pitch = pitch,
            "control.pitch",
            "control.pitch",
        );
    }
    // With the trunk pitched nose-down by 0.1 rad from vertical-down (psi = 0.1), a fore
    // hip 1.3 m along the axis sits 1.3 cos 0.1 = 1.294 m below the centre: its nominal
    // height 1.2 - 1.294 is negative, which eqs (20)/(21) cannot take. The largest
    // offset allowed is Y_d / cos(psi_d) = 1.206 m; the hind hip is above the centre.
    expect_error(
        |p| {
            p.control.pitch = 0.1;
            p.body.hip_offset = [1.3, 0.6, -1.3, -0.6];
        },
        "body.hip_offset",
        "1.206",
    );
    let mut p = Params::default();
    p.control.pitch = 0.1;
    p.body.hip_offset = [1.2, 0.6, -1.3, -0.6];
    assert!(Model::new(p).is_ok(), "a hind hip above the centre is fine");
}

#[test]
fn predicted_switch_speeds_are_x_up_v0_and_v0_over_x_up() {
    // MODEL.md section 8 with ratio 1.3: x + 1/x = 2.6; v0 = sqrt(K2/K1) / rho = 3 / rho m/s.
    let mut p = Params::default();
    p.switching.ratio = 1.3;
    let model = Model::new(p).unwrap();
    let x: f64 = 1.3 + (1.3f64 * 1.3 - 1.0).sqrt();
    for (i, beta) in [0.75, 0.5, 0.25].into_iter().enumerate() {
        let v0 = 3.0 * (1.0 - beta) / beta;
        let g = model.gait_index(i).unwrap();
        let (up, down) = model.predicted_switch_speeds(g);
        assert!(
            (up - x * v0).abs() < 1e-12 * v0 && (down - v0 / x).abs() < 1e-12 * v0,
            "gait {i}"
        );
        assert!((model.optimal_speed(g) - v0).abs() < 1e-12 * v0);
    }
}

#[test]
fn beta0_lies_strictly_between_the_last_two_rungs_or_off_a_single_rung() {
    // Default ladder: (0.25, 0.5) is open.
    for (beta0, ok) in [
        (0.25, false),
        (0.5, false),
        (0.2500001, true),
        (0.4999999, true),
    ] {
        let mut p = Params::default();
        p.cpg.beta0 = beta0;
        assert_eq!(Model::new(p).is_ok(), ok, "beta0 = {beta0}");
    }
    // One rung: anything but the rung itself (where D1 has no preferred value).
    let one = GaitLadder::from_gaits(&[Gait::new("trot", 0.5)]).unwrap();
    for (beta0, ok) in [
        (0.5, false),
        (0.5 + 5e-10, false),
        (0.5 + 1e-8, true),
        (0.3, true),
        (0.7, true),
    ] {
        let mut p = Params::default();
        p.gaits = one.clone();
        p.cpg.beta0 = beta0;
        let r = Model::new(p);
        assert_eq!(r.is_ok(), ok, "one rung, beta0 = {beta0}: {r:?}");
        if let Err(e) = r {
            assert_eq!(e.field, "cpg.beta0");
        }
    }
}

#[test]
fn the_feet_of_the_plant_are_where_its_legs_end() {
    // Foot = hip + r (-sin theta, -cos theta) (docs/MODEL.md section 1): on the ground at the stored
    // foot in stance, anywhere in swing. A trunk held 0.15 rad nose-up with uneven hips,
    // so that the attitude's sine and cosine both matter.
    let mut p = Params::default();
    p.control.pitch = std::f64::consts::FRAC_PI_2 + 0.15;
    p.body.hip_offset = [0.7, 0.55, -0.45, -0.8];
    let model = Model::new(p.clone()).unwrap();
    let mut sim = Simulator::new(p, "trot", 3.0).unwrap();
    for _ in 0..700 {
        sim.step(3.0).unwrap();
        let d = &sim.data;
        for i in 0..4 {
            let l = &d.plant.legs[i];
            let h = d.plant.hip(&model, i);
            let want = [
                h[0] - l.length * l.theta.sin(),
                h[1] - l.length * l.theta.cos(),
            ];
            let got = d.plant.foot(&model, i);
            assert!((got[0] - want[0]).abs() < 1e-12 && (got[1] - want[1]).abs() < 1e-12);
            if l.contact {
                assert!(
                    (got[0] - l.foot_x).abs() < 1e-9 && got[1].abs() < 1e-9,
                    "leg {i}: {got:?}"
                );
            }
        }
    }
}

#[test]
fn data_validate_names_what_breaks_a_deserialized_state() {
    let model = Model::new(Params::default()).unwrap();
    let mut sim = Simulator::new(Params::default(), "trot", 3.0).unwrap();
    for _ in 0..777 {
        sim.step(3.0).unwrap();
    }
    assert_eq!(sim.data.validate(&model), Ok(()));
    // Off the one clock.
    let mut d = sim.data;
    d.time += 1e-9;
    let e = d.validate(&model).unwrap_err();
    assert_eq!(e.field, "time");
    assert!(
        e.to_string()
            .starts_with("time must be steps * dt (steps = 777)"),
        "{e}"
    );
    // A trunk below the ground, unless the state says it halted.
    let mut d = sim.data;
    d.plant.position[1] = -0.5;
    assert_eq!(d.validate(&model).unwrap_err().field, "plant");
    d.halted = Some(quadgait_core::HaltReason::TrunkOnGround);
    assert_eq!(d.validate(&model), Ok(()));
    // A stance leg of zero length.
    let mut d = sim.data;
    let i = (0..4).find(|&i| d.plant.legs[i].contact).unwrap();
    d.plant.legs[i].length = 0.0;
    let e = d.validate(&model).unwrap_err();
    assert_eq!(e.path().to_string(), format!("plant.legs[{i}].length"));
}

#[test]
fn a_run_error_shows_its_cause() {
    use quadgait_core::{RunError, StepError};
    let step: RunError<&str> = RunError::Step(StepError::InvalidSpeed(-1.0));
    assert_eq!(step.to_string(), "speed must be in [0, 1000] m/s, got -1");
    let speed: RunError<&str> = RunError::Speed("the profile raised");
    assert_eq!(speed.to_string(), "the profile raised");
}

#[test]
fn derived_bounds_are_shown_short_and_on_the_right_side_of_the_value() {
    use quadgait_core::error::ShownBound;
    let show = |bound: f64, value: f64| format!("{}", ShownBound { bound, value });
    let chatter = 2.0 / 3f64.sqrt(); // 1.15470053837925...
    assert_eq!(show(chatter, 1.1), "1.155");
    // Rounded to 4 digits the bound would read 1.155 > 1.1547: still the right side.
    assert_eq!(show(chatter, 1.1547), "1.155");
    // A value between the bound and its 4-digit rounding (an upper bound broken):
    // more digits until the bound reads below the value again.
    assert_eq!(show(chatter, 1.1549), "1.1547");
    // Short bounds stay as typed; a bound equal to the value is shown in full.
    assert_eq!(show(0.75, 0.8), "0.75");
    assert_eq!(show(1e12, 2e12), "1000000000000");
    assert_eq!(show(chatter, chatter), format!("{chatter}"));
    // Through a real message: the chatter bound of the default ladder.
    let mut p = Params::default();
    p.switching.ratio = 1.1;
    let msg = p.validate().unwrap_err().to_string();
    assert_eq!(msg, "switching.ratio must be > 1.155, got 1.1");
}
