//! A run that cannot hold the trunk stops with a reported event, never garbage.

use quadgait_core::{Event, HaltReason, Params, Simulator, StepError};

#[test]
fn a_weak_controller_falls_and_reports_it() {
    let mut p = Params::default();
    // Ten times too little vertical stiffness and damping: the bound sinks.
    p.control.k_y = 5.0e2;
    p.control.b_y = 7.0e1;
    p.switching.enabled = false;
    let mut sim = Simulator::new(p, "gallop", 9.0).unwrap();
    let mut halt = None;
    for _ in 0..20_000 {
        let r = sim.step(9.0).unwrap();
        for e in &r.events {
            if let Event::Halt(h) = e {
                halt = Some(*h);
            }
        }
        // Everything reported before the halt is finite.
        assert!(sim.data.plant.position.iter().all(|x| x.is_finite()));
        if halt.is_some() {
            break;
        }
    }
    let h = halt.expect("the weak bound should fall");
    assert!(h.is_fall(), "{h:?}");
    assert_eq!(sim.data.halted, Some(h));
    // Further steps are refused, and say why.
    assert_eq!(sim.step(9.0).unwrap_err(), StepError::Halted(h));
    assert!(matches!(
        h,
        HaltReason::TrunkOnGround | HaltReason::HipOnGround(_) | HaltReason::LegHorizontal(_)
    ));
}

#[test]
fn very_light_vertical_damping_makes_the_bound_fall_but_not_the_walk() {
    // B_Y at 5 % (damping ratio ~0.035): the bound's flight phases pump the trunk down.
    let mut p = Params::default();
    p.control.b_y *= 0.05;
    p.switching.enabled = false;
    let mut bound = Simulator::new(p.clone(), "gallop", 9.0).unwrap();
    let fell_bound = bound.run_for(10.0, |_| 9.0, |_, _| {}).unwrap();
    let mut walk = Simulator::new(p, "walk", 1.0).unwrap();
    let fell_walk = walk.run_for(10.0, |_| 1.0, |_, _| {}).unwrap();
    assert!(
        fell_bound.is_some_and(|h| h.is_fall()),
        "the lightly damped bound should fall"
    );
    assert_eq!(fell_walk, None);
}
