//! The walk-to-trot run of quadgait-core and its printout, shared by the Cortex-M firmware
//! (src/main.rs on a thumbv7 target) and the host reference (the same binary built for the
//! host): scripts/test-firmware.sh checks that QEMU's output equals the host's byte for
//! byte, so a soft-float f64 Cortex-M3, a hardware-double Cortex-M7 and x86-64 must agree
//! on every bit of the final state.
//!
//! Every float is printed as its IEEE 754 bit pattern (`{:016x}` of `to_bits`): exact,
//! and no float formatting code in the firmware.
#![no_std]

use core::fmt::{self, Write};
use quadgait_core::{
    step_into, Data, Event, GaitSwitch, Model, Params, StepError, StepReport, LEG_NAMES,
};

/// Steps walked at [`WALK_SPEED`] from the steady walk.
pub const WALK_STEPS: u32 = 2000;
/// Commanded speed of the first part, m/s.
pub const WALK_SPEED: f64 = 1.0;
/// Steps at [`TROT_SPEED`] after the walk: the energy rule switches to trot.
pub const TROT_STEPS: u32 = 1000;
/// Commanded speed of the second part, m/s.
pub const TROT_SPEED: f64 = 3.0;

/// Where the run is, for a caller that times its parts (the firmware reads a timer).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    /// Model and data are made; the first step comes next.
    Start,
    /// The last step at [`WALK_SPEED`] is done.
    WalkDone,
    /// The last step at [`TROT_SPEED`] is done.
    TrotDone,
}

/// What the run ends with.
pub struct Outcome {
    /// The model the run stepped.
    pub model: Model,
    /// The final state.
    pub data: Data,
    /// The first gait switch: the step count and time after it, and the switch.
    pub first_switch: Option<(u64, f64, GaitSwitch)>,
    /// Gait switches in all.
    pub switches: u32,
    /// A refused step, if any (the run stops there).
    pub error: Option<StepError>,
}

/// Runs the walk-to-trot step from the steady walk at 1 m/s with the default parameters,
/// calling `mark` at its three [`Mark`]s.
pub fn run(mut mark: impl FnMut(Mark)) -> Outcome {
    // No `expect`: its message would print the error's Debug text, which links the float
    // formatting code (about 20 KB) into the firmware.
    let Ok(model) = Model::new(Params::default()) else {
        panic!("the default parameters are invalid")
    };
    let Ok(mut data) = Data::new(&model, 0, WALK_SPEED) else {
        panic!("no steady walk at 1 m/s")
    };
    let mut report = StepReport::default();
    let mut first_switch = None;
    let mut switches = 0;
    let mut error = None;
    mark(Mark::Start);
    'run: for (steps, speed, end) in [
        (WALK_STEPS, WALK_SPEED, Mark::WalkDone),
        (TROT_STEPS, TROT_SPEED, Mark::TrotDone),
    ] {
        for _ in 0..steps {
            if let Err(e) = step_into(&model, &mut data, speed, &mut report) {
                error = Some(e);
                break 'run;
            }
            for e in &report.events {
                if let Event::Switch(s) = e {
                    switches += 1;
                    if first_switch.is_none() {
                        first_switch = Some((data.steps, data.time, *s));
                    }
                }
            }
        }
        mark(end);
    }
    Outcome {
        model,
        data,
        first_switch,
        switches,
        error,
    }
}

/// One f64 as ` 0x` and its 16 hex digits.
struct Bits(f64);

impl fmt::Display for Bits {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, " 0x{:016x}", self.0.to_bits())
    }
}

fn floats(out: &mut impl Write, name: &str, values: &[f64]) -> fmt::Result {
    out.write_str(name)?;
    for &v in values {
        write!(out, "{}", Bits(v))?;
    }
    out.write_char('\n')
}

fn gait_name(model: &Model, index: usize) -> &str {
    model
        .params()
        .gaits
        .get(index)
        .map_or("?", |g| g.name.as_str())
}

/// Prints `outcome`: the final state (time, trunk, legs, oscillator phases, energy
/// integrals) as f64 bit patterns, the gait, and the first switch.
pub fn print(out: &mut impl Write, o: &Outcome) -> fmt::Result {
    let d = &o.data;
    let p = &d.plant;
    writeln!(
        out,
        "quadgait walk-to-trot: {} steps at {} m/s, then {} at {} m/s",
        WALK_STEPS, WALK_SPEED as u32, TROT_STEPS, TROT_SPEED as u32
    )?;
    if o.error.is_some() {
        // Not the error's Debug text: that would link float formatting into the firmware.
        writeln!(out, "refused step after {} steps", d.steps)?;
    }
    writeln!(out, "steps {}", d.steps)?;
    floats(out, "time", &[d.time])?;
    floats(out, "position", &p.position)?;
    floats(out, "velocity", &p.velocity)?;
    for (leg, name) in p.legs.iter().zip(LEG_NAMES) {
        write!(
            out,
            "leg {name} contact {} theta length foot_x",
            u8::from(leg.contact)
        )?;
        floats(out, "", &[leg.theta, leg.length, leg.foot_x])?;
    }
    let cpg = d.controller.cpg();
    floats(out, "phase", &cpg.phase)?;
    floats(out, "targets d1 d2", &[cpg.d1, cpg.d2])?;
    let e = &d.energy;
    floats(
        out,
        "energy distance muscle_hip muscle_theta basal mechanical model",
        &[
            e.distance,
            e.muscle_hip,
            e.muscle_theta,
            e.basal,
            e.mechanical,
            e.model,
        ],
    )?;
    let g = d.gait().index();
    writeln!(out, "gait {} {}", g, gait_name(&o.model, g))?;
    match &o.first_switch {
        Some((steps, time, s)) => {
            write!(
                out,
                "switch {} -> {} after step {}, time",
                gait_name(&o.model, s.from.index()),
                gait_name(&o.model, s.to.index()),
                steps
            )?;
            floats(out, "", &[*time])?;
            floats(
                out,
                "switch speed energy amplitude",
                &[s.speed, s.energy, s.amplitude],
            )?;
        }
        None => writeln!(out, "switch none")?,
    }
    writeln!(out, "switches {}", o.switches)
}

/// [`run`] then [`print`]: the whole printout of the walk-to-trot step.
pub fn walk_to_trot(out: &mut impl Write, mark: impl FnMut(Mark)) -> fmt::Result {
    let outcome = run(mark);
    print(out, &outcome)
}
