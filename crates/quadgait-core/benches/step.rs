//! Cost of one closed-loop step in each gait, and of a 10 s scenario (walk -> trot).

use criterion::{criterion_group, criterion_main, Criterion};
use quadgait_core::{step, Data, Model, Params};
use std::hint::black_box;

fn one_step(c: &mut Criterion) {
    let model = Model::new(Params::default()).unwrap();
    let mut group = c.benchmark_group("step");
    for (gait, index, v) in [("walk", 0, 1.0), ("trot", 1, 3.0), ("gallop", 2, 9.0)] {
        // Start from a settled state: 2 s of steady locomotion.
        let mut settled = Data::new(&model, index, v).unwrap();
        for _ in 0..2000 {
            step(&model, &mut settled, v).unwrap();
        }
        let mut data = settled;
        let mut n = 0u32;
        group.bench_function(gait, |b| {
            b.iter(|| {
                // Re-settle periodically so the bench never walks into a halted state.
                n += 1;
                if n == 100_000 {
                    data = settled;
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
            for k in 0..10_000 {
                let v = if k < 2000 { 1.0 } else { 3.0 };
                black_box(step(&model, &mut d, v).unwrap());
            }
            assert_eq!(d.controller.gait(), 1);
            d
        })
    });
}

criterion_group!(benches, one_step, scenario);
criterion_main!(benches);
