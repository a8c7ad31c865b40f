//! A gait chosen by a policy (`GaitChoice::Policy`) in place of the energy rule: the same
//! kick and dwell as the rule, checked against the rule's own runs.

use quadgait_core::{
    step_choosing_into, step_into, Data, Event, Gait, GaitChoice, GaitLadder, Model, Params,
    StepError, StepReport,
};

/// Every value of a state, to the bit (Debug prints the shortest round-trip form of each
/// float, -0.0 apart from 0.0).
fn bits(d: &Data) -> String {
    format!("{d:?}")
}

fn ramp(t: f64) -> f64 {
    if t < 10.0 {
        0.5 + 1.15 * t
    } else {
        (12.0 - 1.15 * (t - 10.0)).max(0.5)
    }
}

#[test]
fn a_policy_that_asks_for_the_rules_gait_at_each_step_is_the_rule_bit_for_bit() {
    // The rule's run up and down the ladder, and a run whose policy asks, at each step,
    // for the gait the rule ended that step in: same switches, same kicks, same dwells,
    // so the same states at every step.
    let model = Model::new(Params::default()).unwrap();
    let mut rule = Data::new(&model, 0, 0.5).unwrap();
    let mut policy = rule;
    let (mut r, mut p) = (StepReport::default(), StepReport::default());
    let mut switches = 0;
    for _ in 0..25_000 {
        let v = ramp(rule.time);
        step_into(&model, &mut rule, v, &mut r).unwrap();
        let choice = GaitChoice::Policy(rule.gait());
        step_choosing_into(&model, &mut policy, v, choice, &mut p).unwrap();
        assert_eq!(bits(&rule), bits(&policy), "at t = {}", rule.time);
        assert_eq!(r, p);
        switches += r
            .events
            .iter()
            .filter(|e| matches!(e, Event::Switch(_)))
            .count();
    }
    assert!(switches >= 4, "the ramp switched {switches} times");
}

#[test]
fn a_policy_holding_its_gait_never_switches_where_the_rule_would() {
    let model = Model::new(Params::default()).unwrap();
    let mut d = Data::new(&model, 0, 0.5).unwrap();
    let walk = d.gait();
    let mut rep = StepReport::default();
    // The ramp to 12 m/s: the rule leaves the walk near 2 m/s.
    for _ in 0..8_000 {
        let v = ramp(d.time);
        step_choosing_into(&model, &mut d, v, GaitChoice::Policy(walk), &mut rep).unwrap();
        assert_eq!(d.gait(), walk);
        assert!(rep.events.iter().all(|e| !matches!(e, Event::Switch(_))));
        if rep.halt().is_some() {
            break;
        }
    }
    // The energy the rule would have judged by is still reported: above E_sw at 5 m/s.
    assert!(rep.diagnostics.time > 4.0);
    assert!(rep.diagnostics.energy > model.switch_energy());
}

#[test]
fn a_policys_switch_waits_for_the_dwell_and_then_comes_at_once() {
    let model = Model::new(Params::default()).unwrap();
    let dt = model.params().dt;
    let mut d = Data::new(&model, 1, 3.0).unwrap();
    let (trot, gallop) = (d.gait(), model.gait_index(2).unwrap());
    let mut rep = StepReport::default();
    step_choosing_into(&model, &mut d, 3.0, GaitChoice::Policy(gallop), &mut rep).unwrap();
    let sw = rep.events.iter().find_map(|e| match e {
        Event::Switch(s) => Some(*s),
        _ => None,
    });
    let sw = sw.expect("switched in the first step");
    assert_eq!((sw.from, sw.to), (trot, gallop));
    assert_eq!(d.gait(), gallop);
    // The dwell of the rule: dwell_cycles periods of the new gait.
    let dwell =
        (model.params().switching.dwell_cycles * model.gait(gallop).period / dt).round() as u64;
    assert_eq!(d.controller.dwell_steps(), dwell);
    assert!(dwell > 10);
    // Asking for the trot at once: held off for the dwell, then switched in the step
    // whose dwell count reaches zero.
    let mut waited = 0;
    loop {
        step_choosing_into(&model, &mut d, 3.0, GaitChoice::Policy(trot), &mut rep).unwrap();
        if d.gait() == trot {
            break;
        }
        waited += 1;
        assert!(waited <= dwell, "no switch after {waited} steps");
    }
    assert_eq!(waited + 1, dwell);
}

#[test]
fn a_two_rung_jump_switches_at_once_with_its_target_gaits_dwell() {
    // Walk to gallop in one step, as a policy may ask (the rule goes one rung at a time).
    let model = Model::new(Params::default()).unwrap();
    let mut d = Data::new(&model, 0, 1.0).unwrap();
    let (walk, gallop) = (d.gait(), model.gait_index(2).unwrap());
    let mut rep = StepReport::default();
    step_choosing_into(&model, &mut d, 1.0, GaitChoice::Policy(gallop), &mut rep).unwrap();
    assert_eq!(d.gait(), gallop);
    assert!(rep
        .events
        .iter()
        .any(|e| matches!(e, Event::Switch(s) if s.from == walk && s.to == gallop)));
    let p = model.params();
    let dwell = (p.switching.dwell_cycles * model.gait(gallop).period / p.dt).round() as u64;
    assert_eq!(d.controller.dwell_steps(), dwell);
}

#[test]
fn a_gait_off_the_ladder_is_refused_and_changes_nothing() {
    // A gallop index is off a two-gait ladder.
    let off = Model::new(Params::default())
        .unwrap()
        .gait_index(2)
        .unwrap();
    let mut params = Params::default();
    params.gaits =
        GaitLadder::from_gaits(&[Gait::new("walk", 0.75), Gait::new("bound", 0.258)]).unwrap();
    params.switching.ratio = 1.8; // the chatter bound of this ladder is 1.64
    let model = Model::new(params).unwrap();
    let mut d = Data::new(&model, 0, 1.0).unwrap();
    let before = bits(&d);
    let mut rep = StepReport::default();
    rep.diagnostics.time = 123.0;
    let err = step_choosing_into(&model, &mut d, 1.0, GaitChoice::Policy(off), &mut rep);
    assert!(matches!(err, Err(StepError::GaitOutOfRange(g)) if g == off));
    assert_eq!(bits(&d), before);
    assert_eq!(rep.diagnostics.time, 123.0);
}
