//! The Rust API and the scenario runner (what the CLI and Python call) give the same bits
//! for the same inputs: a speed step read at `data.time` lands on the same step as the
//! runner's `k dt`.

use quadgait_core::{Event, Params, Simulator};
use quadgait_scenario::{run, Scenario};

#[test]
fn simulator_run_for_equals_the_scenario_runner_bit_for_bit() {
    let text = r#"
name = "w2t"
duration = 8.0
[initial]
gait = "walk"
[speed]
profile = "steps"
initial = 1.0
steps = [{ time = 2.0, speed = 3.0 }]
[output]
every = 1
"#;
    let s = Scenario::from_toml_str(text).unwrap();
    let out = run(&s).unwrap();

    let mut sim = Simulator::new(Params::default(), "walk", 1.0).unwrap();
    let mut switch_times = Vec::new();
    sim.run_for(
        8.0,
        |t| s.speed.at(t),
        |d, r| {
            for e in &r.events {
                if matches!(e, Event::Switch(_)) {
                    switch_times.push(d.time);
                }
            }
        },
    )
    .unwrap();

    let last = |name: &str| *out.trace.column(name).unwrap().last().unwrap();
    let p = &sim.data.plant;
    assert_eq!(last("X").to_bits(), p.position[0].to_bits());
    assert_eq!(last("Xdot").to_bits(), p.velocity[0].to_bits());
    assert_eq!(last("theta_RH").to_bits(), p.legs[3].theta.to_bits());
    assert_eq!(last("time").to_bits(), sim.data.time.to_bits());
    let runner: Vec<f64> = out.summary.switches.iter().map(|w| w.time).collect();
    assert_eq!(switch_times, runner);
    assert_eq!(runner.len(), 1);
}
