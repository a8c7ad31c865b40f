//! Cost of one closed-loop step in each gait, and of a 10 s scenario (walk -> trot).
//!
//! `step/*` is the step as the run loop takes it (`step_into`, the report filled in
//! place); `step_by_value/*` is `step`, returning a fresh report.

use criterion::{criterion_group, criterion_main, Criterion};
use quadgait_core::{step, step_into, Data, Model, Params, StepReport};
use std::hint::black_box;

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

fn one_step(c: &mut Criterion) {
    let model = Model::new(Params::default()).unwrap();
    let mut group = c.benchmark_group("step");
    for (gait, index, v) in GAITS {
        let start = settled(&model, index, v);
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
                step_into(&model, black_box(&mut data), black_box(v), &mut report).unwrap();
                black_box(&report);
            })
        });
    }
    group.finish();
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

criterion_group!(benches, one_step, scenario);
criterion_main!(benches);
