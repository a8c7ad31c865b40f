//! Parameters drawn field by field (kept, extreme, scaled or any bits), a start and
//! speed commands: the model is refused naming a field, or has finite constants and
//! every step is finite, halts with a reason, or is refused.
#![no_main]

use arbitrary::{Result, Unstructured};
use libfuzzer_sys::fuzz_target;
use quadgait_core::{Data, Distribution, Gait, GaitLadder, Model, Params, SpeedSource};
use quadgait_fuzz::{check_message, check_steps, value};

fn params(u: &mut Unstructured) -> Result<Params> {
    let mut p = Params::default();
    macro_rules! draw {
        ($($f:expr),* $(,)?) => {
            $( $f = value(u, $f)?; )*
        };
    }
    draw!(
        p.dt,
        p.body.mass,
        p.body.inertia,
        p.body.gravity,
        p.body.hip_offset[0],
        p.body.hip_offset[1],
        p.body.hip_offset[2],
        p.body.hip_offset[3],
        p.control.height,
        p.control.pitch,
        p.control.b_x,
        p.control.k_y,
        p.control.b_y,
        p.control.k_psi,
        p.control.b_psi,
        p.cpg.swing_time,
        p.cpg.coupling_gain,
        p.cpg.k_d,
        p.cpg.beta0,
        p.cpg.d_kick,
        p.cpg.swing_lag,
        p.cpg.swing_length_ratio,
        p.energy.viscosity,
        p.energy.basal,
        p.switching.ratio,
        p.switching.dwell_cycles,
    );
    if u.arbitrary()? {
        p.body.friction = Some(value(u, 0.8)?);
    }
    p.control.ankle_torque = u.arbitrary()?;
    if u.arbitrary()? {
        // The contact-aware distribution, with its feet and least force.
        p.control.distribution = Distribution::ContactQp;
        if u.arbitrary()? {
            p.body.foot_length = Some(value(u, 0.15)?);
        }
        p.control.min_vertical_force = value(u, 0.0)?;
    }
    p.cpg.diagonal_coupling = u.arbitrary()?;
    p.switching.enabled = u.arbitrary()?;
    if u.arbitrary()? {
        p.switching.speed_source = SpeedSource::Commanded;
    }
    if u.arbitrary()? {
        let n = u.int_in_range(0..=9usize)?;
        let gaits = (0..n)
            .map(|i| Ok(Gait::new(&format!("g{i}"), value(u, 0.9 - 0.1 * i as f64)?)))
            .collect::<Result<Vec<_>>>()?;
        if let Ok(l) = GaitLadder::from_gaits(&gaits) {
            p.gaits = l;
        }
    }
    Ok(p)
}

fn run(u: &mut Unstructured) -> Result<()> {
    let p = params(u)?;
    let gait = u.int_in_range(0..=9usize)?;
    let v0 = value(u, 2.0)?;
    let cmds = (0..4).map(|_| value(u, 3.0)).collect::<Result<Vec<_>>>()?;
    let model = match Model::new(p) {
        Ok(m) => m,
        Err(e) => {
            check_message(&e.to_string(), "");
            return Ok(());
        }
    };
    let mut v = vec![
        model.switch_energy(),
        model.optimal_amplitude(),
        model.swing_length(),
        model.lag_decay(),
        model.energy().min_energy(),
    ];
    v.extend(model.hip_height());
    for g in model.gait_indices() {
        let (up, down) = model.predicted_switch_speeds(g);
        v.extend([model.optimal_speed(g), up, down]);
    }
    assert!(v.iter().all(|x| x.is_finite()), "derived constants {v:?}");
    let mut data = match Data::new(&model, gait, v0) {
        Ok(d) => d,
        Err(e) => {
            assert!(e.field == "gait" || e.field == "speed", "{e}");
            check_message(&e.to_string(), "");
            return Ok(());
        }
    };
    let dt = model.params().dt;
    check_steps(&model, &mut data, 400, |t| {
        cmds[((t / dt) as usize / 100).min(cmds.len() - 1)]
    });
    Ok(())
}

fuzz_target!(|data: &[u8]| {
    let _ = run(&mut Unstructured::new(data));
});
