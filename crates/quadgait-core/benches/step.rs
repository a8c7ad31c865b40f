//! Cost of one closed-loop step in each gait, and of a 10 s scenario (walk -> trot).
//!
//! `step/*` is the step as the run loop takes it (`step_into`, the report filled in
//! place); `step_by_value/*` is `step`, returning a fresh report.

use criterion::{criterion_group, criterion_main, Criterion};
use quadgait_core::{step, step_into, Data, Model, Params, StepReport};
use std::hint::black_box;

#[path = "support/four_legs.rs"]
mod four_legs;

/// The three gaits at their speeds of least energy: (name, ladder index, m/s).
const GAITS: [(&str, usize, f64); 3] = [("walk", 0, 1.0), ("trot", 1, 3.0), ("gallop", 2, 9.0)];

/// A settled state: 2 s of steady locomotion in `gait` at `v`.
fn settled(model: &Model, gait: usize, v: f64) -> Data {
    let mut d = Data::new(model, gait, v).unwrap();
    for _ in 0..2000 {
        step(model, &mut d, v).unwrap();
    }
    d
}

/// `step_into` from the settled state of each of `gaits` under `model`, as group `name`.
fn bench_steps(c: &mut Criterion, name: &str, model: &Model, gaits: &[(&str, usize, f64)]) {
    let mut group = c.benchmark_group(name);
    for &(gait, index, v) in gaits {
        let start = settled(model, index, v);
        let mut data = start;
        let mut report = StepReport::default();
        let mut n = 0u32;
        group.bench_function(gait, |b| {
            b.iter(|| {
                // Re-settle periodically so the bench never walks into a halted state.
                n += 1;
                if n == 100_000 {
                    data = start;
                    n = 0;
                }
                step_into(model, black_box(&mut data), black_box(v), &mut report).unwrap();
                black_box(&report);
            })
        });
    }
    group.finish();
}

fn one_step(c: &mut Criterion) {
    let model = Model::new(Params::default()).unwrap();
    bench_steps(c, "step", &model, &GAITS);
    let mut group = c.benchmark_group("step_by_value");
    for (gait, index, v) in GAITS {
        let start = settled(&model, index, v);
        let mut data = start;
        let mut n = 0u32;
        group.bench_function(gait, |b| {
            b.iter(|| {
                n += 1;
                if n == 100_000 {
                    data = start;
                    n = 0;
                }
                black_box(step(&model, black_box(&mut data), black_box(v)).unwrap());
            })
        });
    }
    group.finish();
}

/// The contact-aware distribution: the closed-loop step with `contact_qp` (friction 0.8,
/// a 0.15 m foot) in each gait, and the distribution alone on four stance legs.
fn contact_qp(c: &mut Criterion) {
    use quadgait_core::contact_qp::distribute_qp;
    let mut p = Params::default();
    p.control.distribution = quadgait_core::Distribution::ContactQp;
    p.body.friction = Some(0.8);
    p.body.foot_length = Some(0.15);
    let model = Model::new(p).unwrap();
    // Not the gallop: on these feet it falls within two seconds (VALIDATION.md).
    bench_steps(c, "step_contact_qp", &model, &GAITS[..2]);
    let (jac, rhs, limits) = four_legs::binding_four_legs();
    c.bench_function("distribute_qp_four_legs", |b| {
        b.iter(|| {
            black_box(distribute_qp(
                black_box(&jac),
                [true; 4],
                black_box(&rhs),
                true,
                &limits,
            ))
        })
    });
}

fn scenario(c: &mut Criterion) {
    let model = Model::new(Params::default()).unwrap();
    c.bench_function("scenario_10s_walk_to_trot", |b| {
        b.iter(|| {
            let mut d = Data::new(&model, 0, 1.0).unwrap();
            let mut report = StepReport::default();
            for k in 0..10_000 {
                let v = if k < 2000 { 1.0 } else { 3.0 };
                step_into(&model, &mut d, v, &mut report).unwrap();
                black_box(&report);
            }
            assert_eq!(d.controller.gait(), 1);
            d
        })
    });
}

criterion_group!(benches, one_step, contact_qp, scenario);
criterion_main!(benches);
