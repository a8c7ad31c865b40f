use quadgait_core::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let gait = &args[1];
    let v0: f64 = args[2].parse().unwrap();
    let v1: f64 = args[3].parse().unwrap();
    let t_step: f64 = args[4].parse().unwrap();
    let dur: f64 = args[5].parse().unwrap();
    let mut sim = Simulator::new(Params::default(), gait, v0).unwrap();
    let mut th_min = [9.0f64; 4];
    let mut th_max = [-9.0f64; 4];
    let mut ymin: f64 = 9.0;
    let mut ymax: f64 = 0.0;
    let mut pmin: f64 = 9.0;
    let mut pmax: f64 = -9.0;
    let mut x4 = None;
    let halt = sim
        .run_for(
            dur,
            |t| if t < t_step { v0 } else { v1 },
            |d, r| {
                for e in &r.events {
                    if let Event::Switch(s) = e {
                        println!(
                            "t={:.3} switch {}->{} v={:.4} E={:.1} th={:.2}deg",
                            d.time,
                            s.from,
                            s.to,
                            s.speed,
                            s.energy,
                            s.amplitude.to_degrees()
                        );
                    }
                }
                if d.time > dur - 4.0 {
                    if x4.is_none() {
                        x4 = Some((d.time, d.plant.position[0]));
                    }
                    for i in 0..4 {
                        if d.plant.legs[i].contact {
                            th_min[i] = th_min[i].min(d.plant.legs[i].theta);
                            th_max[i] = th_max[i].max(d.plant.legs[i].theta);
                        }
                    }
                    ymin = ymin.min(d.plant.position[1]);
                    ymax = ymax.max(d.plant.position[1]);
                    pmin = pmin.min(d.plant.position[2]);
                    pmax = pmax.max(d.plant.position[2]);
                }
                if (d.steps % 250) == 0 && args.len() > 6 {
                    println!(
                        "t={:.2} X={:.2} Y={:.3} psi={:.3} v={:.3} g={} ph={:?} act={:?}",
                        d.time,
                        d.plant.position[0],
                        d.plant.position[1],
                        d.plant.position[2],
                        d.plant.velocity[0],
                        d.gait(),
                        d.controller.cpg.phase.map(|p| (p * 100.0).round() / 100.0),
                        r.diagnostics.legs.map(|l| l.active)
                    );
                }
            },
        )
        .unwrap();
    let d = &sim.data;
    let (t4, xs) = x4.unwrap();
    println!(
        "halt={:?} t={:.3} gait={} mean v last4={:.4}",
        halt,
        d.time,
        d.gait(),
        (d.plant.position[0] - xs) / (d.time - t4)
    );
    println!(
        "amp deg={:?} model={:.3}",
        (0..4)
            .map(|i| ((th_max[i] - th_min[i]) / 2.0).to_degrees())
            .collect::<Vec<_>>(),
        sim.model
            .energy
            .amplitude(v1, sim.model.gait(d.gait()).beta)
            .to_degrees()
    );
    println!("Y {ymin:.3}..{ymax:.3} psi {pmin:.3}..{pmax:.3}");
    println!(
        "E muscle_hip/d={:.1} theta/d={:.1} basal/d={:.1} model/d={:.1} CoT={:.3}",
        d.energy.muscle_hip_per_distance(),
        d.energy.muscle_theta_per_distance(),
        d.energy.basal_per_distance(),
        d.energy.model_per_distance(),
        d.energy.cost_of_transport(500.0, 9.81)
    );
}
