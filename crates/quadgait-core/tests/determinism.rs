//! Same inputs, same bits: repeated runs and a cloned state stepped alongside.

mod common;

use quadgait_core::{step, Data, Model, Params};

fn ramp(t: f64) -> f64 {
    if t < 10.0 {
        0.5 + 1.15 * t
    } else {
        (12.0 - 1.15 * (t - 10.0)).max(0.5)
    }
}

fn run(model: &Model, n: usize) -> Data {
    let mut d = Data::new(model, 0, 0.5).unwrap();
    for _ in 0..n {
        let v = ramp(d.time);
        step(model, &mut d, v).unwrap();
    }
    d
}

fn bits(d: &Data) -> Vec<u64> {
    let mut v = common::plant_bits(&d.plant);
    v.extend(d.controller.cpg().phase.iter().map(|x| x.to_bits()));
    v.extend([
        d.controller.cpg().d1.to_bits(),
        d.controller.cpg().d2.to_bits(),
        d.controller.gait().index() as u64,
    ]);
    let e = &d.energy;
    v.extend(
        [
            e.distance,
            e.muscle_hip,
            e.muscle_theta,
            e.basal,
            e.mechanical,
            e.model,
        ]
        .map(f64::to_bits),
    );
    v
}

#[test]
fn two_runs_are_bit_identical() {
    let model = Model::new(Params::default()).unwrap();
    let a = run(&model, 9_000);
    let b = run(&model, 9_000);
    assert_eq!(a.controller.gait(), 2, "the ramp should reach the gallop");
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a, b);
}

#[test]
fn a_cloned_state_stepped_alongside_stays_identical() {
    let model = Model::new(Params::default()).unwrap();
    let mut a = run(&model, 3_000);
    let mut b = a; // Data is Copy: a full snapshot
    for _ in 0..15_000 {
        let v = ramp(a.time);
        let ra = step(&model, &mut a, v).unwrap();
        let rb = step(&model, &mut b, v).unwrap();
        assert_eq!(ra, rb);
        assert_eq!(bits(&a), bits(&b));
    }
    // Branching: a snapshot restored and stepped with a different command diverges.
    let snapshot = a;
    let mut c = snapshot;
    for _ in 0..500 {
        step(&model, &mut a, 3.0).unwrap();
        step(&model, &mut c, 6.0).unwrap();
    }
    assert_ne!(bits(&a), bits(&c));
}

/// A report with every field set to a value no step produces: what a buffer kept from
/// elsewhere may hold.
fn poisoned_report() -> quadgait_core::StepReport {
    use quadgait_core::{Diagnostics, Event, GaitIndex, LegDiagnostics, StepReport};
    let leg = LegDiagnostics {
        contact: true,
        active: true,
        tau: [777.0; 3],
        force: [777.0; 2],
        friction_ratio: 777.0,
        hip_target: 777.0,
        theta: 777.0,
        length: 777.0,
        constraints: 0xe0, // bits no limit has
    };
    let mut r = StepReport {
        diagnostics: Diagnostics {
            time: -1.0,
            speed_command: -2.0,
            speed_read: -3.0,
            energy: -4.0,
            amplitude: -5.0,
            gait: GaitIndex::new(3).unwrap(),
            shortfall: [777.0; 3],
            legs: [leg; 4],
        },
        ..StepReport::default()
    };
    for i in 0..4 {
        r.events.push(Event::LiftOff { leg: i }).unwrap();
    }
    r
}

/// `step_into` writes every field of a report it is handed: a report holding values no
/// step produces (and four events) comes out equal to the report `step` returns for the
/// same step, through a gallop, a switch to trot and the trot; `step_with_output_into`
/// likewise against `step_with_output`, with a stale output; a refused step leaves the
/// report as it was.
#[test]
fn step_into_overwrites_a_stale_report_and_output() {
    use quadgait_core::{step_into, step_with_output, step_with_output_into};
    let model = Model::new(Params::default()).unwrap();
    let stale = poisoned_report();
    let mut stale_out = quadgait_core::ControlOutput::default();
    stale_out.command.tau = [[777.0; 3]; 4];
    stale_out.command.hip_target = [777.0; 4];
    stale_out.command.stance = [true; 4];
    stale_out.telemetry.force = [[777.0; 2]; 4];
    stale_out.telemetry.joint_rate = [[777.0; 3]; 4];
    stale_out.telemetry.active = [true; 4];
    stale_out.telemetry.wrench = [777.0; 3];
    stale_out.telemetry.speed_read = 777.0;
    stale_out.telemetry.energy = 777.0;
    stale_out.telemetry.amplitude = 777.0;
    let mut a = Data::new(&model, 2, 9.0).unwrap();
    let mut switched = false;
    for k in 0..4500 {
        let v = if k < 1000 { 9.0 } else { 3.0 };
        let mut b = a;
        let fresh = step(&model, &mut a, v).unwrap();
        switched |= fresh
            .events
            .iter()
            .any(|e| matches!(e, quadgait_core::Event::Switch(_)));
        let mut kept = stale.clone();
        step_into(&model, &mut b, v, &mut kept).unwrap();
        assert_eq!(kept, fresh, "step {k}");
        assert_eq!(bits(&a), bits(&b));
        // The same step once more from b's state, through the two output forms.
        let mut c = b;
        let (r1, o1) = step_with_output(&model, &mut c.clone(), v).unwrap();
        let (mut r2, mut o2) = (stale.clone(), stale_out);
        step_with_output_into(&model, &mut c, v, &mut r2, &mut o2).unwrap();
        assert_eq!((r1, o1), (r2, o2), "step {k}");
    }
    assert!(switched, "the run should switch gallop -> trot");
    // A refused step (a bad speed) leaves the report untouched.
    let mut kept = stale.clone();
    assert!(step_into(&model, &mut a, f64::NAN, &mut kept).is_err());
    assert_eq!(kept, stale);
}
