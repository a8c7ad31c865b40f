//! A speed step, as in the paper's Figs. 10-13, printed as a small report.
//!
//! `cargo run --release -p quadgait-core --example speed_step -- [GAIT FROM TO AT DURATION]`
//! (default: `walk 1 3 2 8`, the walk-to-trot step of Fig. 10).

use quadgait_core::{Event, Params, Simulator};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize, default: &str| args.get(i).cloned().unwrap_or_else(|| default.to_string());
    let gait = arg(0, "walk");
    let from: f64 = arg(1, "1").parse()?;
    let to: f64 = arg(2, "3").parse()?;
    let at: f64 = arg(3, "2").parse()?;
    let duration: f64 = arg(4, "8").parse()?;

    let mut sim = Simulator::new(Params::default(), &gait, from)?;
    let names: Vec<String> = sim.model.params().gaits.names().map(String::from).collect();
    println!("{gait} at {from} m/s, command {to} m/s from t = {at} s, {duration} s");
    let halt = sim.run_for(
        duration,
        |t| if t < at { from } else { to },
        |data, report| {
            for e in &report.events {
                if let Event::Switch(s) = e {
                    println!(
                        "  t = {:.3} s: {} -> {} at {:.4} m/s (E = {:.1} J/m, Theta = {:.2} deg)",
                        data.time,
                        names[s.from.index()],
                        names[s.to.index()],
                        s.speed,
                        s.energy,
                        s.amplitude.to_degrees()
                    );
                }
            }
        },
    )?;
    let d = &sim.data;
    let p = sim.model.params();
    println!(
        "  halted: {}",
        halt.map_or("no".to_string(), |h| h.to_string())
    );
    println!(
        "  final gait {}, speed {:.4} m/s",
        names[d.gait().index()],
        d.plant.velocity[0]
    );
    println!(
        "  per metre: model eq (1) {:.1} J, muscle (hip rate) {:.1} J, basal {:.1} J; mechanical CoT {:.3}",
        d.energy.model_per_distance(),
        d.energy.muscle_hip_per_distance(),
        d.energy.basal_per_distance(),
        d.energy.cost_of_transport(p.body.mass, p.body.gravity)
    );
    Ok(())
}
