//! Shared helpers of the simulation tests.
#![allow(dead_code)]

use quadgait_core::{Event, GaitSwitch, HaltReason, Params, Plant, Simulator};

/// Every float of a plant by its bits (NaN-safe, -0.0 differs from 0.0), then each leg's
/// contact: what "the same plant state, bit for bit" compares.
pub fn plant_bits(p: &Plant) -> Vec<u64> {
    let mut v: Vec<u64> = p
        .position
        .iter()
        .chain(&p.velocity)
        .map(|x| x.to_bits())
        .collect();
    for l in &p.legs {
        v.extend([l.theta.to_bits(), l.length.to_bits(), l.foot_x.to_bits()]);
        v.push(u64::from(l.contact));
    }
    v
}

/// A switch seen during a run: when, and what the rule read.
#[derive(Clone, Copy, Debug)]
pub struct SeenSwitch {
    pub time: f64,
    pub switch: GaitSwitch,
}

/// What a run produced.
pub struct RunLog {
    pub sim: Simulator,
    pub switches: Vec<SeenSwitch>,
    pub halt: Option<HaltReason>,
    /// (time, X) samples every step.
    pub x: Vec<(f64, f64)>,
    /// Per leg, (min, max) of theta over the stance phase after `stats_from` s: the angle
    /// after every step the leg was on the ground at its start or its end (touch-down
    /// placement to the angle at lift-off).
    pub stance_theta: [(f64, f64); 4],
}

/// Runs `duration` s from `gait` at `v_start`, commanding `speed(t)`.
pub fn run(
    params: Params,
    gait: &str,
    v_start: f64,
    duration: f64,
    stats_from: f64,
    speed: impl Fn(f64) -> f64,
) -> RunLog {
    let mut sim = Simulator::new(params, gait, v_start).expect("valid parameters");
    let mut switches = Vec::new();
    let mut x = Vec::new();
    let mut stance_theta = [(f64::INFINITY, f64::NEG_INFINITY); 4];
    let halt = sim
        .run_for(duration, speed, |d, r| {
            for e in &r.events {
                if let Event::Switch(s) = e {
                    switches.push(SeenSwitch {
                        time: d.time,
                        switch: *s,
                    });
                }
            }
            x.push((d.time, d.plant.position[0]));
            if d.time >= stats_from {
                for i in 0..4 {
                    let l = &d.plant.legs[i];
                    if l.contact || r.diagnostics.legs[i].contact {
                        stance_theta[i].0 = stance_theta[i].0.min(l.theta);
                        stance_theta[i].1 = stance_theta[i].1.max(l.theta);
                    }
                }
            }
        })
        .expect("commands are valid");
    RunLog {
        sim,
        switches,
        halt,
        x,
        stance_theta,
    }
}

impl RunLog {
    /// Mean forward speed over the last `window` s, from the distance travelled.
    pub fn mean_speed_last(&self, window: f64) -> f64 {
        let (t1, x1) = *self.x.last().unwrap();
        let (t0, x0) = *self
            .x
            .iter()
            .find(|(t, _)| *t >= t1 - window - 1e-9)
            .unwrap();
        (x1 - x0) / (t1 - t0)
    }
}

/// Closed-form switch speed ratio of docs/MODEL.md section 8: x + 1/x = 2 ratio, x > 1.
pub fn x_up(ratio: f64) -> f64 {
    ratio + (ratio * ratio - 1.0).sqrt()
}

/// Closed-form v0 = sqrt(K2/K1) / rho, with K1 = 4 b / Y_d^2 (docs/MODEL.md section 7).
pub fn v0(p: &Params, beta: f64) -> f64 {
    let k1 = 4.0 * p.energy.viscosity / (p.control.height * p.control.height);
    (p.energy.basal / k1).sqrt() * (1.0 - beta) / beta
}
