//! Calls of the contact-aware distribution on four stance legs, for instruction counts:
//! `valgrind --tool=callgrind target/release/examples/contact_qp_cost N` for two N; the
//! difference over the difference in N is the cost of one call (BENCHMARKS.md).
//! `contact_qp_cost N GAIT SPEED` instead runs N closed-loop steps with
//! `distribution = "contact_qp"` (friction 0.8, a 0.15 m foot) from the steady gait.

use quadgait_core::contact_qp::{distribute_qp, ContactLimits};
use quadgait_core::kinematics::{attitude_sin_cos, LegFrame};
use std::hint::black_box;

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
    // Four feet down, a trunk pitched and pushed: friction and foot limits bind.
    let (s, c) = attitude_sin_cos(1.65);
    let offsets = [0.6, 0.6, -0.6, -0.6];
    let feet_dx = [0.3, -0.1, 0.25, -0.3];
    let jac = core::array::from_fn(|i| {
        let dy = 1.2 - offsets[i] * c;
        let dx: f64 = feet_dx[i];
        LegFrame::new(dx.atan2(dy), dx.hypot(dy), s, c, offsets[i]).jacobian()
    });
    let rhs = nalgebra::Vector3::new(2500.0, 5500.0, 1800.0);
    let limits = ContactLimits {
        min_vertical_force: 0.0,
        friction: Some(0.8),
        half_foot: Some(0.075),
        moment_scale: 0.6,
    };
    let mut sink = 0.0;
    let mut iterations = 0;
    for _ in 0..n {
        let q = distribute_qp(black_box(&jac), [true; 4], black_box(&rhs), true, &limits);
        sink += q.efforts.wrench[0];
        iterations = q.iterations;
    }
    println!("{n} calls, {iterations} active-set iterations each, checksum {sink}");
}
