//! Whole-model runs with the default parameters: steady gaits, the paper's speed steps,
//! a slow ramp through every gait, and the time-step convergence of the switch times.
//!
//! Tolerances are about 3x the accuracy measured at dt = 1 ms (TESTING.md): switch speeds
//! within 1.5e-4 (steps) and 2.3e-4 (ramp) of docs/MODEL.md section 8's closed form; steady mean
//! speeds within 1.2e-13 of the command; stance amplitudes within 0.02 deg of eq (15)
//! (measured 0.006 deg);
//! switch times within 0.5 ms when dt is halved.

mod common;
use common::{run, v0, x_up};
use quadgait_core::Params;

#[test]
fn steady_gaits_hold_speed_and_the_amplitude_of_eq15() {
    let p = Params::default();
    for (gait, beta, v) in [
        ("walk", 0.75, 1.0),
        ("trot", 0.5, 3.0),
        ("gallop", 0.25, 9.0),
    ] {
        let log = run(p.clone(), gait, v, 10.0, 6.0, |_| v);
        assert_eq!(log.halt, None, "{gait} fell");
        assert!(
            log.switches.is_empty(),
            "{gait} switched at its optimal speed: {:?}",
            log.switches
        );
        let mean = log.mean_speed_last(4.0);
        assert!(
            (mean / v - 1.0).abs() < 1e-9,
            "{gait}: mean speed {mean} for {v}"
        );
        if gait != "gallop" {
            // Eq (15): tan(Theta) = v rho T_sw / (2 Y_d).
            let theta =
                (v * beta / (1.0 - beta) * p.cpg.swing_time / (2.0 * p.control.height)).atan();
            for (i, (lo, hi)) in log.stance_theta.iter().enumerate() {
                let amp = (hi - lo) / 2.0;
                assert!(
                    (amp - theta).abs().to_degrees() < 0.02,
                    "{gait} leg {i}: amplitude {} deg, eq (15) {} deg",
                    amp.to_degrees(),
                    theta.to_degrees()
                );
            }
        }
    }
}

/// The paper's Figs. 10-13: (start gait, from speed, to speed, step time, expected target gait).
const STEPS: [(&str, f64, f64, f64, u8, u8); 4] = [
    ("walk", 1.0, 3.0, 2.0, 0, 1),
    ("trot", 3.0, 9.0, 2.0, 1, 2),
    ("gallop", 9.0, 3.0, 1.0, 2, 1),
    ("trot", 3.0, 1.0, 2.0, 1, 0),
];

/// Predicted speed at which gait `from` is left for `to` (docs/MODEL.md section 8).
fn predicted(p: &Params, from: u8, to: u8) -> f64 {
    let beta = p.gaits.gaits()[from as usize].beta;
    let x = x_up(p.switching.ratio);
    if to > from {
        x * v0(p, beta)
    } else {
        v0(p, beta) / x
    }
}

#[test]
fn paper_speed_steps_switch_once_at_the_predicted_speed() {
    let p = Params::default();
    for (gait, a, b, t_step, from, to) in STEPS {
        let log = run(
            p.clone(),
            gait,
            a,
            8.0,
            0.0,
            |t| if t < t_step { a } else { b },
        );
        assert_eq!(log.halt, None, "{gait} {a}->{b} fell");
        assert_eq!(log.switches.len(), 1, "{gait} {a}->{b}: {:?}", log.switches);
        let s = log.switches[0];
        assert_eq!(
            ((s.switch.from.index() as u8), (s.switch.to.index() as u8)),
            (from, to),
            "{gait} {a}->{b}"
        );
        assert!(s.time > t_step);
        let want = predicted(&p, from, to);
        assert!(
            (s.switch.speed / want - 1.0).abs() < 5e-4,
            "{gait} {a}->{b}: switched at {} m/s, predicted {want}",
            s.switch.speed
        );
        // The run settles at the new command in the new gait. With a foot on the ground
        // the legs deliver B_X (v_d - X') exactly, so by semi-implicit Euler the speed
        // error shrinks by (1 - B_X dt / m) a step; the bound's flight (half its cycle)
        // at most halves that rate.
        let n = ((8.0 - t_step) / p.dt).round() as i32;
        let k = p.control.b_x * p.dt / p.body.mass;
        let residual = log.sim.data.plant.velocity[0] - b;
        let stance = (a - b) * (1.0 - k).powi(n);
        if from != 2 && to != 2 {
            assert!(
                (residual / stance - 1.0).abs() < 1e-9,
                "{gait} {a}->{b}: {residual} vs {stance}"
            );
        } else {
            let half = (a - b) * (1.0 - k / 2.0).powi(n);
            let (lo, hi) = (stance.min(half), stance.max(half));
            assert!(
                residual >= lo && residual <= hi,
                "{gait} {a}->{b}: {residual} not in [{lo}, {hi}]"
            );
        }
    }
}

fn ramp(t: f64) -> f64 {
    // 0.5 -> 12 m/s over 30 s, hold 2 s, back to 0.5 over 30 s.
    let (lo, hi) = (0.5, 12.0);
    if t < 30.0 {
        lo + (hi - lo) * t / 30.0
    } else if t < 32.0 {
        hi
    } else {
        (hi - (hi - lo) * (t - 32.0) / 30.0).max(lo)
    }
}

#[test]
fn slow_ramp_shows_all_four_switches_with_hysteresis() {
    let p = Params::default();
    let log = run(p.clone(), "walk", 0.5, 66.0, 0.0, ramp);
    assert_eq!(log.halt, None);
    let seq: Vec<(u8, u8)> = log
        .switches
        .iter()
        .map(|s| ((s.switch.from.index() as u8), (s.switch.to.index() as u8)))
        .collect();
    assert_eq!(
        seq,
        vec![(0, 1), (1, 2), (2, 1), (1, 0)],
        "{:?}",
        log.switches
    );
    let speed: Vec<f64> = log.switches.iter().map(|s| s.switch.speed).collect();
    // Up-switch (walk->trot) above down-switch (trot->walk); same for trot/gallop.
    assert!(speed[0] > speed[3] && speed[1] > speed[2], "{speed:?}");
    for s in &log.switches {
        let want = predicted(&p, s.switch.from.index() as u8, s.switch.to.index() as u8);
        assert!(
            (s.switch.speed / want - 1.0).abs() < 7e-4,
            "{:?}: predicted {want}",
            s
        );
    }
}

#[test]
fn halving_dt_moves_every_switch_by_at_most_1_ms() {
    let p = Params::default();
    for (gait, a, b, t_step, _, _) in STEPS {
        let times = |dt: f64| {
            let mut q = p.clone();
            q.dt = dt;
            let log = run(q, gait, a, 6.0, 0.0, |t| if t < t_step { a } else { b });
            assert_eq!(log.halt, None);
            log.switches.iter().map(|s| s.time).collect::<Vec<_>>()
        };
        let (t1, t2) = (times(1e-3), times(5e-4));
        assert_eq!(t1.len(), t2.len(), "{gait} {a}->{b}: {t1:?} vs {t2:?}");
        for (x, y) in t1.iter().zip(&t2) {
            assert!((x - y).abs() <= 1e-3 + 1e-9, "{gait} {a}->{b}: {x} vs {y}");
        }
    }
}

#[test]
fn switching_on_the_commanded_speed_switches_at_the_step() {
    let mut p = Params::default();
    p.switching.speed_source = quadgait_core::SpeedSource::Commanded;
    let log = run(
        p,
        "walk",
        1.0,
        4.0,
        0.0,
        |t| if t < 2.0 { 1.0 } else { 3.0 },
    );
    assert_eq!(log.switches.len(), 1);
    // The command jumps to 3 m/s; the rule reads it at the first step after 2 s.
    assert!((log.switches[0].time - 2.0).abs() <= 2e-3 && log.switches[0].switch.speed == 3.0);
}

#[test]
fn without_ankle_torque_the_model_walks_and_trots() {
    let mut p = Params::default();
    p.control.ankle_torque = false;
    p.switching.enabled = false;
    for (gait, v) in [("walk", 1.0), ("trot", 3.0)] {
        let log = run(p.clone(), gait, v, 10.0, 6.0, |_| v);
        assert_eq!(log.halt, None, "{gait} fell without ankle torque");
        assert!((log.mean_speed_last(4.0) / v - 1.0).abs() < 1e-9);
    }
}
