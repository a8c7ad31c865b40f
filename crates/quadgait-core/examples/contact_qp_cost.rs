//! Calls of the contact-aware distribution on four stance legs, for instruction counts:
//! `valgrind --tool=callgrind target/release/examples/contact_qp_cost N` for two N; the
//! difference over the difference in N is the cost of one call (BENCHMARKS.md).
//! `contact_qp_cost N GAIT SPEED` instead runs N closed-loop steps with
//! `distribution = "contact_qp"` (friction 0.8, a 0.15 m foot) from the steady gait.

use quadgait_core::contact_qp::distribute_qp;
use std::hint::black_box;

#[path = "../benches/support/four_legs.rs"]
mod four_legs;

fn main() {
    let n: u32 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1000);
    if let Some(gait) = std::env::args().nth(2) {
        let v: f64 = std::env::args()
            .nth(3)
            .and_then(|s| s.parse().ok())
            .unwrap_or(1.0);
        let mut p = quadgait_core::Params::default();
        p.control.distribution = quadgait_core::Distribution::ContactQp;
        p.body.friction = Some(0.8);
        p.body.foot_length = Some(0.15);
        let mut sim = quadgait_core::Simulator::new(p, &gait, v).unwrap();
        let mut qp_steps = 0u32;
        for _ in 0..n {
            let r = sim.step(black_box(v)).unwrap();
            qp_steps += u32::from(r.halt().is_some());
        }
        println!(
            "{n} steps of {gait} at {v} m/s, halts {qp_steps}, x = {}",
            sim.data.plant.position[0]
        );
        return;
    }
    let (jac, rhs, limits) = four_legs::binding_four_legs();
    let mut sink = 0.0;
    let mut iterations = 0;
    for _ in 0..n {
        let q = distribute_qp(black_box(&jac), [true; 4], black_box(&rhs), true, &limits);
        sink += q.efforts.wrench[0];
        iterations = q.iterations;
    }
    println!("{n} calls, {iterations} active-set iterations each, checksum {sink}");
}
