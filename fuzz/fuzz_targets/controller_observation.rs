//! An observation (each value kept from a real state, extreme, scaled or any bits), a
//! speed and a gait, under the paper's distribution or the contact-aware one: the
//! controller is refused, or its commands are finite; a refused update leaves it
//! untouched.
#![no_main]

use arbitrary::{Result, Unstructured};
use libfuzzer_sys::fuzz_target;
use quadgait_core::{Controller, Data, Distribution, Model, Params, MAX_SPEED};
use quadgait_fuzz::{check_message, value};
use std::sync::OnceLock;

/// The default model, or real feet under the contact-aware distribution.
fn model(feet: bool) -> &'static Model {
    static M: OnceLock<[Model; 2]> = OnceLock::new();
    let models = M.get_or_init(|| {
        let mut p = Params::default();
        p.control.distribution = Distribution::ContactQp;
        p.body.friction = Some(0.8);
        p.body.foot_length = Some(0.15);
        [
            Model::new(Params::default()).unwrap(),
            Model::new(p).unwrap(),
        ]
    });
    &models[usize::from(feet)]
}

fn run(u: &mut Unstructured) -> Result<()> {
    let model = model(u.arbitrary()?);
    let gait = u.int_in_range(0..=9usize)?;
    let base = u.int_in_range(0..=2usize)?;
    let mut obs = Data::new(model, base, value(u, 2.0)?.clamp(0.0, 10.0))
        .unwrap_or_else(|_| Data::new(model, base, 1.0).unwrap())
        .plant
        .observe();
    for i in 0..3 {
        obs.position[i] = value(u, obs.position[i])?;
        obs.velocity[i] = value(u, obs.velocity[i])?;
    }
    for l in &mut obs.legs {
        l.theta = value(u, l.theta)?;
        l.length = value(u, l.length)?;
        l.contact = u.arbitrary()?;
    }
    let v = value(u, 3.0)?;
    let mut c = match Controller::new(model, gait) {
        Ok(c) => c,
        Err(e) => {
            assert!(gait >= model.num_gaits() && e.field == "gait", "{e}");
            check_message(&e.to_string(), "");
            return Ok(());
        }
    };
    let before = c;
    let valid = obs.validate().is_ok() && (0.0..=MAX_SPEED).contains(&v);
    match c.update(model, &obs, v) {
        Ok(o) => {
            assert!(valid, "accepted an invalid input");
            let t = o.telemetry;
            let mut x = o.command.hip_target.to_vec();
            x.extend(o.command.tau.iter().flatten());
            x.extend([t.speed_read, t.amplitude]);
            x.extend(t.wrench);
            x.extend(t.force.iter().flatten());
            x.extend(t.joint_rate.iter().flatten());
            assert!(x.iter().all(|v| v.is_finite()), "output {o:?}");
            assert!(!t.energy.is_nan());
        }
        Err(e) => {
            assert!(!valid, "refused a valid input: {e}");
            assert_eq!(c, before, "a refused update changed the controller");
            check_message(&e.to_string(), "");
        }
    }
    Ok(())
}

fuzz_target!(|data: &[u8]| {
    let _ = run(&mut Unstructured::new(data));
});
