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
