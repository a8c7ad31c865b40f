//! Events through the simulator: contacts once per leg and stride, in alternation, a
//! halt's wording, the ladder's accessors and the limits of its validation.

use quadgait_core::{Event, Gait, GaitLadder, HaltReason, Params, Simulator, MAX_GAITS};

#[test]
fn each_leg_touches_down_and_lifts_off_once_per_stride_in_alternation() {
    // Steady gaits over 14 s: T = T_sw / (1 - beta) = 1.4, 0.7, 0.467 s, so 10, 20 and
    // 30 strides; the trot's steps change four contacts at once, the bound's two.
    let mut p = Params::default();
    p.switching.enabled = false;
    for (gait, beta, v) in [
        ("walk", 0.75, 1.0),
        ("trot", 0.5, 3.0),
        ("gallop", 0.25, 9.0),
    ] {
        let model = quadgait_core::Model::new(p.clone()).unwrap();
        let mut sim = Simulator::new(p.clone(), gait, v).unwrap();
        let mut contact = sim.data.plant.legs.map(|l| l.contact);
        let (mut downs, mut ups) = ([0usize; 4], [0usize; 4]);
        let mut most = 0;
        sim.run_for(
            14.0,
            |_| v,
            |d, r| {
                most = most.max(r.events.len());
                for e in &r.events {
                    match *e {
                        Event::TouchDown { leg, foot_x } => {
                            let i = leg as usize;
                            assert!(!contact[i], "{gait}: leg {i} touched down twice");
                            contact[i] = true;
                            downs[i] += 1;
                            // The foot is where the leg line meets the ground.
                            assert_eq!(foot_x, d.plant.legs[i].foot_x);
                            assert!(d.plant.foot(&model, i)[1].abs() < 1e-12);
                        }
                        Event::LiftOff { leg } => {
                            let i = leg as usize;
                            assert!(contact[i], "{gait}: leg {i} lifted off twice");
                            contact[i] = false;
                            ups[i] += 1;
                        }
                        _ => panic!("{gait}: unexpected {e:?}"),
                    }
                }
                assert_eq!(contact, d.plant.legs.map(|l| l.contact));
            },
        )
        .unwrap();
        let strides = 14.0 * (1.0 - beta) / p.cpg.swing_time;
        for i in 0..4 {
            for n in [downs[i], ups[i]] {
                assert!(
                    (n as f64 - strides).abs() <= 1.0,
                    "{gait} leg {i}: {n} for {strides}"
                );
            }
        }
        if gait == "trot" {
            assert_eq!(most, 4, "the trot swaps its diagonal pairs in one step");
        }
    }
}

#[test]
fn only_a_diverged_state_is_not_a_fall_and_halts_name_the_leg() {
    assert!(!HaltReason::NonFinite.is_fall());
    for h in [
        HaltReason::TrunkOnGround,
        HaltReason::HipOnGround(2),
        HaltReason::LegHorizontal(1),
    ] {
        assert!(h.is_fall(), "{h:?}");
        assert!(h.to_string().starts_with("fall: "), "{h}");
    }
    assert_eq!(
        HaltReason::HipOnGround(2).to_string(),
        "fall: the hip of leg LH reached the ground"
    );
    assert_eq!(
        HaltReason::LegHorizontal(1).to_string(),
        "fall: leg RF reached the horizontal"
    );
    assert!(HaltReason::NonFinite.to_string().contains("non-finite"));
}

#[test]
fn the_ladder_is_addressed_by_index_and_name() {
    let l = GaitLadder::default();
    assert_eq!(l.len(), 3);
    assert!(!l.is_empty());
    assert_eq!(
        l.get(1).map(|g| (g.name.as_str(), g.beta)),
        Some(("trot", 0.5))
    );
    assert!(l.get(3).is_none());
    assert_eq!(l.index_of("gallop"), Some(2));
    assert_eq!(l.names().collect::<Vec<_>>(), ["walk", "trot", "gallop"]);
    assert_eq!(l.index_of("canter"), None);
    let two = GaitLadder::from_gaits(&[Gait::new("amble", 0.6), Gait::new("pace", 0.4)]).unwrap();
    assert_eq!(two.len(), 2);
    assert_eq!(two.gaits()[1].name.as_str(), "pace");
    let too_many: Vec<Gait> = (0..=MAX_GAITS)
        .map(|i| Gait::new("g", 0.9 - 0.05 * i as f64))
        .collect();
    assert!(GaitLadder::from_gaits(&too_many).is_err());
}

#[test]
fn duty_factors_must_lie_strictly_inside_zero_and_one_and_fall() {
    let ladder = |betas: &[f64]| {
        let g: Vec<Gait> = betas.iter().map(|&b| Gait::new("g", b)).collect();
        GaitLadder::from_gaits(&g).and_then(|l| l.validate().map(|()| l))
    };
    assert!(ladder(&[0.9, 0.5, 0.1]).is_ok());
    for bad in [
        &[0.0][..],
        &[1.0],
        &[0.5, 0.5],
        &[0.4, 0.6],
        &[f64::NAN],
        &[],
    ] {
        assert!(ladder(bad).is_err(), "{bad:?} accepted");
    }
}
