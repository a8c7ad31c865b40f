//! Checks shared by the fuzz targets: the invariants of issue 15 (no panic, finite
//! outputs or a halt or an error, short messages), and values drawn from fuzz bytes
//! near the defaults or at the extremes that broke the model before.

use arbitrary::{Result, Unstructured};
use quadgait_core::{step, Data, Diagnostics, Model, StepError};

/// Numbers that broke the model or its messages before, and their neighbours.
pub const EXTREME: [f64; 24] = [
    0.0,
    -0.0,
    5e-324,
    1e-300,
    1e-9,
    1e-3,
    -1.0,
    0.5,
    1.0,
    1000.0,
    1000.0001,
    1e6,
    1.000001e6,
    1e12,
    1e15,
    1e300,
    1.7e308,
    f64::MAX,
    -f64::MAX,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::NAN,
    9007199254740993.0,
    1.8446744073709552e19,
];

/// A value for a field whose default is `typical`: kept, an extreme, scaled by up to
/// six decades, or any bit pattern.
pub fn value(u: &mut Unstructured, typical: f64) -> Result<f64> {
    Ok(match u.int_in_range(0u8..=7)? {
        0..=2 => typical,
        3 | 4 => EXTREME[u.choose_index(EXTREME.len())?],
        5 | 6 => {
            let decades = f64::from(u.int_in_range(-600i16..=600)?) / 100.0;
            typical * 10f64.powf(decades)
        }
        _ => f64::from_bits(u.arbitrary()?),
    })
}

fn longest_digit_run(s: &str) -> usize {
    s.split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0)
}

/// An error message stays short: at most 2,000 bytes beyond what it may quote of the
/// input, and numbers echoed short (serde's own "floating point `...`" aside, which
/// writes a float in full).
pub fn check_message(msg: &str, input: &str) {
    assert!(
        msg.len() <= 2000 + input.len(),
        "message of {} bytes",
        msg.len()
    );
    if !msg.contains("floating point `") {
        let allowed = longest_digit_run(input).max(30);
        assert!(
            longest_digit_run(msg) <= allowed,
            "number echoed in full: {msg}"
        );
    }
}

fn finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

/// Every value a step reports is finite; eq (1) may be +infinity at a standstill.
pub fn assert_diagnostics_finite(d: &Diagnostics) {
    let mut v = vec![d.time, d.speed_command, d.speed_read, d.amplitude];
    for l in &d.legs {
        v.extend(l.tau);
        v.extend(l.force);
        v.extend([l.friction_ratio, l.hip_target, l.theta, l.length]);
    }
    assert!(finite(&v), "non-finite diagnostics without a halt: {d:?}");
    assert!(!d.energy.is_nan(), "eq (1) is NaN: {d:?}");
}

/// Steps a validated state up to `n` times: each step reports finite diagnostics and
/// energy totals, halts once with a reason that formats, or is refused leaving the state
/// as it was.
pub fn check_steps(model: &Model, data: &mut Data, n: usize, mut speed: impl FnMut(f64) -> f64) {
    for _ in 0..n {
        let v = speed(data.time);
        let before = *data;
        match step(model, data, v) {
            Ok(r) => match r.halt() {
                Some(h) => {
                    assert_eq!(data.halted, Some(h));
                    assert!(!h.to_string().is_empty());
                    assert!(matches!(step(model, data, 1.0), Err(StepError::Halted(_))));
                    return;
                }
                None => {
                    assert_diagnostics_finite(&r.diagnostics);
                    let e = &data.energy;
                    let totals = [
                        e.distance,
                        e.muscle_hip,
                        e.muscle_theta,
                        e.basal,
                        e.mechanical,
                        e.model,
                    ];
                    assert!(finite(&totals), "energy totals {e:?}");
                }
            },
            Err(e) => {
                check_message(&e.to_string(), "");
                assert_eq!(*data, before, "a refused step changed the state");
                if !matches!(e, StepError::InvalidSpeed(_)) {
                    return;
                }
            }
        }
    }
}
