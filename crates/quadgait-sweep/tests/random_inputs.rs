//! Seeded random inputs for every entry point that reads outside data (issue 15 item 6):
//! scenario and sweep text, parameters plus stepping, controller observations, and
//! deserialized states. Each case runs under `catch_unwind`; a panic or a broken
//! invariant fails the test with the case's input. The invariants: text gives a value or
//! a short error, never a panic; an accepted model has finite constants; every step either
//! reports finite diagnostics, halts with a reason, or is refused; an accepted
//! observation gives finite commands. The same seeds give the same cases on every run.
//! The fuzz targets in `fuzz/` drive the same entry points from coverage-guided bytes.

use quadgait_core::{
    step, Controller, Data, Diagnostics, Distribution, Gait, GaitLadder, HaltReason, Model,
    Observation, Params, SpeedSource, StepError, MAX_SPEED, MAX_STEPS,
};
use quadgait_scenario::{Plan, Scenario};
use quadgait_sweep::Sweep;
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use serde_json::Value;
use std::fmt::Debug;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Longest error message accepted for inputs whose tokens are all short.
const MAX_MESSAGE: usize = 2000;

/// Steps run from each accepted start: enough for contacts to change and a bad
/// parameter set to diverge or fall, few enough for 10^5 cases in about 30 s.
const STEPS: usize = 150;

/// Numbers that broke the model or its messages before, and their neighbours.
const EXTREME: [f64; 24] = [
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

/// The same as text, with what only text can hold: integers past u64 and i64, TOML's
/// special floats, other types.
const EXTREME_TEXT: [&str; 30] = [
    "0",
    "-0",
    "-0.0",
    "5e-324",
    "1e-300",
    "1e-9",
    "-1",
    "-1.0",
    "0.5",
    "3",
    "1001",
    "1e6",
    "1000001",
    "1e300",
    "1.7976931348623157e308",
    "-1.7976931348623157e308",
    "1.8e308",
    "1e999",
    "inf",
    "-inf",
    "nan",
    "9007199254740993",
    "18446744073709551615",
    "18446744073709551616",
    "-9223372036854775809",
    "99999999999999999999999",
    "true",
    "\"x\"",
    "[]",
    "{}",
];

/// Names and keys that mean something somewhere in the schemas.
const WORDS: [&str; 16] = [
    "walk",
    "trot",
    "gallop",
    "horse",
    "dog",
    "unicorn",
    "",
    "steps",
    "ramps",
    "points",
    "constant",
    "measured",
    "commanded",
    "mass",
    "beta",
    "speed",
];

fn extreme(rng: &mut SmallRng) -> f64 {
    EXTREME[rng.random_range(0..EXTREME.len())]
}

/// A value near `typical` (three decades either way, sometimes negative) or an extreme.
fn number(rng: &mut SmallRng, typical: f64) -> f64 {
    if rng.random_bool(0.5) {
        extreme(rng)
    } else {
        let v = typical * 10f64.powf(rng.random_range(-3.0..3.0));
        if rng.random_bool(0.1) {
            -v
        } else {
            v
        }
    }
}

/// A commanded speed: mostly in [0, MAX_SPEED], sometimes extreme.
fn speed(rng: &mut SmallRng) -> f64 {
    match rng.random_range(0..10) {
        0..=5 => rng.random_range(0.0..12.0),
        6 => rng.random_range(0.0..MAX_SPEED),
        7 => MAX_SPEED,
        _ => extreme(rng),
    }
}

/// Runs one case, turning a panic into a failure that shows the input.
fn case(group: &str, index: usize, input: &dyn Debug, f: impl FnOnce()) {
    if let Err(p) = catch_unwind(AssertUnwindSafe(f)) {
        let msg = p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        panic!("{group} case {index} panicked: {msg}\ninput: {input:?}");
    }
}

fn longest_digit_run(s: &str) -> usize {
    s.split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0)
}

/// An error message is short and echoes numbers short (no digit run longer than the
/// input's own, or 30): serde's "invalid type: floating point `...`", which wrote 1.7e308
/// in 309 digits, is put in the project's words with the float shown short.
fn check_message(msg: &str, input: &str) {
    assert!(msg.len() < MAX_MESSAGE, "message of {} bytes", msg.len());
    assert!(!msg.contains("invalid type"), "serde's wording: {msg}");
    let allowed = longest_digit_run(input).max(30);
    assert!(
        longest_digit_run(msg) <= allowed,
        "a number echoed in full: {msg}"
    );
}

fn finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

fn assert_diagnostics_finite(d: &Diagnostics) {
    let mut v = vec![d.time, d.speed_command, d.speed_read, d.amplitude];
    for l in &d.legs {
        v.extend(l.tau);
        v.extend(l.force);
        v.extend([l.friction_ratio, l.hip_target, l.theta, l.length]);
    }
    assert!(finite(&v), "non-finite diagnostics without a halt: {d:?}");
    // Eq (1) is +infinity at a standstill by definition, never NaN.
    assert!(!d.energy.is_nan(), "eq (1) is NaN: {d:?}");
}

fn energy_totals(d: &Data) -> [f64; 6] {
    let e = &d.energy;
    [
        e.distance,
        e.muscle_hip,
        e.muscle_theta,
        e.basal,
        e.mechanical,
        e.model,
    ]
}

/// Steps a valid state `n` times at the commands of `speed`: every step reports finite
/// diagnostics and energy totals, halts (once, with a reason that formats), or is
/// refused leaving the state as it was.
fn check_steps(model: &Model, data: &mut Data, n: usize, mut speed: impl FnMut(f64) -> f64) {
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
                    assert!(finite(&energy_totals(data)), "energy totals: {data:?}");
                }
            },
            Err(e) => {
                let msg = e.to_string();
                check_message(&msg, "");
                assert_eq!(*data, before, "a refused step changed the state: {msg}");
                if !matches!(e, StepError::InvalidSpeed(_)) {
                    return;
                }
            }
        }
    }
}

/// Mutates `text` line by line: drops, duplicates and swaps lines, replaces numbers and
/// quoted words, inserts short garbage, truncates.
fn mutate_text(rng: &mut SmallRng, text: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    for _ in 0..rng.random_range(1..=4) {
        if lines.is_empty() {
            break;
        }
        let i = rng.random_range(0..lines.len());
        match rng.random_range(0..12) {
            0 => {
                lines.remove(i);
            }
            1 => {
                let l = lines[i].clone();
                lines.insert(i, l);
            }
            2 => {
                let j = rng.random_range(0..lines.len());
                lines.swap(i, j);
            }
            3 => {
                let w = WORDS[rng.random_range(0..WORDS.len())];
                lines[i] = replace_quoted(&lines[i], w);
            }
            4 => {
                let garbage = [
                    "[", "]", "{", "}", "=", "\"", ",", "#", "\\", "\u{e9}", "\0",
                ];
                let g = garbage[rng.random_range(0..garbage.len())];
                let at = char_boundary(&lines[i], rng.random_range(0..=lines[i].len()));
                lines[i].insert_str(at, g);
            }
            5 => {
                let at = char_boundary(&lines[i], rng.random_range(0..=lines[i].len()));
                lines[i].truncate(at);
                lines.truncate(i + 1);
            }
            _ => {
                // Numbers most often: each value of the schema meets the extremes.
                let mut spans = number_spans(&lines[i]);
                if spans.is_empty() {
                    // Try another line with a number.
                    let with: Vec<usize> = (0..lines.len())
                        .filter(|&j| !number_spans(&lines[j]).is_empty())
                        .collect();
                    if with.is_empty() {
                        continue;
                    }
                    let j = with[rng.random_range(0..with.len())];
                    spans = number_spans(&lines[j]);
                    let (a, b) = spans[rng.random_range(0..spans.len())];
                    let x = EXTREME_TEXT[rng.random_range(0..EXTREME_TEXT.len())];
                    lines[j].replace_range(a..b, x);
                } else {
                    let (a, b) = spans[rng.random_range(0..spans.len())];
                    let x = EXTREME_TEXT[rng.random_range(0..EXTREME_TEXT.len())];
                    lines[i].replace_range(a..b, x);
                }
            }
        }
    }
    lines.join("\n")
}

fn char_boundary(s: &str, mut i: usize) -> usize {
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Byte spans of the numbers in a line (a digit, or a sign before one, not inside a word).
fn number_spans(line: &str) -> Vec<(usize, usize)> {
    let b = line.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            || (matches!(b[i], b'-' | b'+') && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        let in_word = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if starts && !in_word {
            let mut j = i + 1;
            while j < b.len()
                && (b[j].is_ascii_alphanumeric() || matches!(b[j], b'.' | b'+' | b'-' | b'_'))
            {
                j += 1;
            }
            out.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

/// The line with its first quoted string (the value, after any `=`) replaced by `word`.
fn replace_quoted(line: &str, word: &str) -> String {
    let from = line.find('=').map_or(0, |i| i + 1);
    let Some(a) = line[from..].find('"').map(|i| i + from) else {
        return line.to_string();
    };
    let Some(b) = line[a + 1..].find('"').map(|i| i + a + 1) else {
        return line.to_string();
    };
    format!("{}\"{word}\"{}", &line[..a], &line[b + 1..])
}

fn scenario_seeds() -> Vec<String> {
    let files = [
        include_str!("../../../scenarios/walk-to-trot.toml"),
        include_str!("../../../scenarios/default-ramp.toml"),
        include_str!("../../../scenarios/steady-gallop.toml"),
        include_str!("../../../scenarios/trot-to-walk.toml"),
        // Every profile kind, a preset and a friction limit, in a few lines.
        "name = \"p\"\nduration = 0.2\npreset = \"dog\"\n[body]\nfriction = 0.8\n[initial]\ngait = \"trot\"\nspeed = 2.0\n[speed]\nprofile = \"points\"\npoints = [{ time = 0.0, speed = 2.0 }, { time = 0.1, speed = 4.0 }]\n[output]\nevery = 1\n",
        "name = \"r\"\nduration = 0.3\n[switching]\nratio = 2.0\n[[gaits]]\nname = \"walk\"\nbeta = 0.75\n[[gaits]]\nname = \"bound\"\nbeta = 0.25\n[speed]\nprofile = \"ramps\"\ninitial = 1.0\nramps = [{ start = 0.1, end = 0.2, speed = 3.0 }]\n",
        "name = \"c\"\nduration = 0.1\n[speed]\nprofile = \"constant\"\nvalue = 1.0\n",
    ];
    let mut out: Vec<String> = files.iter().map(|s| s.to_string()).collect();
    // The full form, every parameter written out, so that mutations reach each one.
    for s in files {
        out.push(Scenario::from_toml_str(s).unwrap().to_toml_string());
    }
    out
}

/// A plan from text: checked by a short run; an error: checked as a message.
fn check_plan(parsed: Result<Plan, quadgait_scenario::ScenarioError>, text: &str) -> bool {
    match parsed {
        Ok(plan) => {
            let mut data = *plan.initial_state();
            let profile = &plan.scenario().speed;
            let n = (plan.steps() as usize).min(STEPS);
            check_steps(plan.model(), &mut data, n, |t| profile.at(t));
            // What a run writes reads back as the same run.
            let again = Plan::from_toml_str(&plan.scenario().to_toml_string()).unwrap();
            assert_eq!(again.initial_state(), plan.initial_state());
            true
        }
        Err(e) => {
            check_message(&e.to_string(), text);
            false
        }
    }
}

#[test]
fn scenario_text_mutated_gives_a_plan_or_a_short_error() {
    let seeds = scenario_seeds();
    let json: Vec<String> = seeds
        .iter()
        .map(|s| Scenario::from_toml_str(s).unwrap().to_json_string())
        .collect();
    let mut rng = SmallRng::seed_from_u64(0x5ce0_a210);
    let (mut ok, n) = (0, 60_000);
    for i in 0..n {
        let (is_json, seed) = if i % 3 == 2 {
            (true, &json[rng.random_range(0..json.len())])
        } else {
            (false, &seeds[rng.random_range(0..seeds.len())])
        };
        let text = mutate_text(&mut rng, seed);
        case("scenario_text", i, &text, || {
            let parsed = if is_json {
                Plan::from_json_str(&text)
            } else {
                Plan::from_toml_str(&text)
            };
            ok += usize::from(check_plan(parsed, &text));
        });
    }
    // Both outcomes are exercised, so neither side of the invariant goes untested.
    assert!(ok > n / 20 && ok < n - n / 20, "{ok} of {n} accepted");
}

#[test]
fn sweep_text_mutated_gives_a_sweep_or_a_short_error() {
    let files = [
        include_str!("../sweeps/ratio-and-mass.toml"),
        include_str!("../sweeps/animals.toml"),
        "name = \"s\"\n[base.body]\nmass = 400.0\n[base.switching]\nratio = 1.5\n[grid]\n\"body.hip_offset[2]\" = [-0.5, -0.7]\n\"gaits[1].beta\" = [0.5, 0.45]\n[cost_table]\nspeeds = [1.0, 2.0]\nduration = 2.0\nmeasure = 1.0\ngaits = [\"walk\", \"trot\"]\n",
        "name = \"t\"\npreset = \"pony\"\nfriction_threshold = 0.7\n[transition_map]\nv_min = 0.5\nv_max = 6.0\nramp_time = 5.0\nhold = 1.0\n",
    ];
    let mut seeds: Vec<(bool, String)> = files.iter().map(|s| (false, s.to_string())).collect();
    for s in files {
        seeds.push((true, Sweep::from_toml_str(s).unwrap().to_json_string()));
    }
    let mut rng = SmallRng::seed_from_u64(0x5eeb_0001);
    let (mut ok, n) = (0, 30_000);
    for i in 0..n {
        let (is_json, seed) = &seeds[rng.random_range(0..seeds.len())];
        let text = mutate_text(&mut rng, seed);
        case("sweep_text", i, &text, || {
            let parsed = if *is_json {
                Sweep::from_json_str(&text)
            } else {
                Sweep::from_toml_str(&text)
            };
            match parsed {
                Ok(s) => {
                    ok += 1;
                    s.validate().unwrap();
                    let tasks = s.tasks();
                    assert!(tasks.len() >= s.num_points());
                    for p in 0..s.num_points().min(4) {
                        s.point(p).unwrap();
                    }
                    check_message(&s.point(s.num_points()).unwrap_err().to_string(), "");
                    // A shipped sweep reads back equal.
                    assert_eq!(Sweep::from_json_str(&s.to_json_string()).unwrap(), s);
                }
                Err(e) => check_message(&e.to_string(), &text),
            }
        });
    }
    assert!(ok > n / 20 && ok < n - n / 20, "{ok} of {n} accepted");
}

/// Parameters with each field, now and then, near its default or extreme; sometimes a
/// new ladder, a friction limit, other switches.
fn random_params(rng: &mut SmallRng) -> Params {
    let mut p = Params::default();
    let q = 0.04;
    macro_rules! maybe {
        ($($f:expr),* $(,)?) => {
            $( if rng.random_bool(q) { $f = number(rng, $f); } )*
        };
    }
    maybe!(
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
    if rng.random_bool(q) {
        p.body.friction = Some(number(rng, 0.8));
    }
    if rng.random_bool(q) {
        p.control.ankle_torque = false;
    }
    // The contact-aware distribution, with its feet and least force now and then.
    if rng.random_bool(0.2) {
        p.control.distribution = Distribution::ContactQp;
        if rng.random_bool(0.5) {
            p.body.friction = Some(number(rng, 0.8));
        }
        if rng.random_bool(0.5) {
            p.body.foot_length = Some(number(rng, 0.15));
        }
        if rng.random_bool(0.2) {
            p.control.min_vertical_force = number(rng, 100.0);
        }
    }
    if rng.random_bool(q) {
        p.cpg.diagonal_coupling = true;
    }
    if rng.random_bool(q) {
        p.switching.enabled = false;
    }
    if rng.random_bool(q) {
        p.switching.speed_source = SpeedSource::Commanded;
    }
    if rng.random_bool(2.0 * q) {
        let n = rng.random_range(1..=8);
        let mut betas: Vec<f64> = (0..n)
            .map(|_| {
                if rng.random_bool(0.2) {
                    extreme(rng)
                } else {
                    rng.random_range(0.01..=0.99)
                }
            })
            .collect();
        if rng.random_bool(0.8) {
            betas.sort_by(|a, b| b.total_cmp(a));
        }
        let gaits: Vec<Gait> = betas
            .iter()
            .enumerate()
            .map(|(i, &b)| Gait::new(&format!("g{i}"), b))
            .collect();
        p.gaits = GaitLadder::from_gaits(&gaits).unwrap();
        // beta0 between the last two rungs most of the time, as validation asks.
        if n >= 2 && rng.random_bool(0.8) {
            p.cpg.beta0 = (betas[n - 1] + betas[n - 2]) / 2.0;
        }
    }
    p
}

fn assert_model_finite(m: &Model) {
    let mut v = vec![
        m.switch_energy(),
        m.optimal_amplitude(),
        m.swing_length(),
        m.lag_decay(),
        m.energy().min_energy(),
    ];
    v.extend(m.hip_height());
    for g in m.gait_indices() {
        let (up, down) = m.predicted_switch_speeds(g);
        v.extend([m.optimal_speed(g), up, down]);
    }
    assert!(finite(&v), "derived constants {v:?} of {:?}", m.params());
}

#[test]
fn random_parameters_build_finite_models_whose_steps_stay_finite_or_halt() {
    let mut rng = SmallRng::seed_from_u64(0x9a4a_3507);
    let (mut ok, n) = (0, 100_000);
    for i in 0..n {
        let p = random_params(&mut rng);
        let gait = rng.random_range(0..4);
        let v0 = if rng.random_bool(0.8) {
            rng.random_range(0.0..10.0)
        } else {
            extreme(&mut rng)
        };
        // A command that changes now and then, sometimes to an extreme.
        let cmds: Vec<f64> = (0..4).map(|_| speed(&mut rng)).collect();
        case("params_step", i, &(&p, gait, v0, &cmds), || {
            let model = match Model::new(p.clone()) {
                Ok(m) => m,
                Err(e) => return check_message(&e.to_string(), ""),
            };
            assert_model_finite(&model);
            let mut data = match Data::new(&model, gait, v0) {
                Ok(d) => d,
                Err(e) => {
                    assert!(e.field == "gait" || e.field == "speed", "{e}");
                    return check_message(&e.to_string(), "");
                }
            };
            ok += 1;
            let dt = model.params().dt;
            check_steps(&model, &mut data, STEPS, |t| {
                cmds[((t / dt) as usize / 40).min(cmds.len() - 1)]
            });
        });
    }
    assert!(ok > n / 10 && ok < n - n / 10, "{ok} of {n} started");
}

/// The models a controller or a state is tried on: the default, a two-rung ladder,
/// the smallest animal, and real feet under the contact-aware distribution.
fn models() -> Vec<Model> {
    let mut two = Params::default();
    two.switching.ratio = 2.0;
    two.gaits =
        GaitLadder::from_gaits(&[Gait::new("walk", 0.75), Gait::new("bound", 0.25)]).unwrap();
    let chipmunk = quadgait_scenario::preset_params("chipmunk").unwrap();
    let mut feet = Params::default();
    feet.control.distribution = Distribution::ContactQp;
    feet.body.friction = Some(0.8);
    feet.body.foot_length = Some(0.15);
    [Params::default(), two, chipmunk, feet]
        .into_iter()
        .map(|p| Model::new(p).unwrap())
        .collect()
}

/// An observation of a real state with some values pushed around or made extreme.
fn random_observation(rng: &mut SmallRng, model: &Model) -> Observation {
    let g = rng.random_range(0..model.num_gaits());
    let mut obs = Data::new(model, g, rng.random_range(0.0..10.0))
        .unwrap()
        .plant
        .observe();
    let q = 0.08;
    let push = |rng: &mut SmallRng, v: &mut f64| {
        if rng.random_bool(q) {
            *v = match rng.random_range(0..3) {
                0 => extreme(rng),
                1 => *v * rng.random_range(-3.0..3.0),
                _ => *v + rng.random_range(-2.0..2.0),
            };
        }
    };
    for i in 0..3 {
        push(rng, &mut obs.position[i]);
        push(rng, &mut obs.velocity[i]);
    }
    for l in &mut obs.legs {
        push(rng, &mut l.theta);
        push(rng, &mut l.length);
        if rng.random_bool(q) {
            l.contact = !l.contact;
        }
    }
    obs
}

#[test]
fn random_observations_give_finite_commands_or_an_error() {
    let models = models();
    let mut rng = SmallRng::seed_from_u64(0x0b5e_77ed);
    let (mut ok, n) = (0, 300_000);
    for i in 0..n {
        let model = &models[rng.random_range(0..models.len())];
        let gait = rng.random_range(0..model.num_gaits() + 2);
        let obs = random_observation(&mut rng, model);
        let v = speed(&mut rng);
        let stages = rng.random_bool(0.3);
        case("controller_observation", i, &(gait, &obs, v), || {
            let mut c = match Controller::new(model, gait) {
                Ok(c) => c,
                Err(e) => {
                    assert!(gait >= model.num_gaits() && e.field == "gait", "{e}");
                    return check_message(&e.to_string(), "");
                }
            };
            let before = c;
            let valid = obs.validate().is_ok() && (0.0..=MAX_SPEED).contains(&v);
            let out = if stages {
                c.advance(model, &obs, v).map(|(command, _)| command)
            } else {
                c.update(model, &obs, v).map(|o| {
                    let t = o.telemetry;
                    let mut x = vec![t.speed_read, t.amplitude];
                    x.extend(t.wrench);
                    x.extend(t.force.iter().flatten());
                    x.extend(t.joint_rate.iter().flatten());
                    assert!(finite(&x), "telemetry {t:?}");
                    assert!(!t.energy.is_nan());
                    o.command
                })
            };
            match out {
                Ok(cmd) => {
                    assert!(valid, "accepted an invalid input");
                    ok += 1;
                    let mut x = cmd.hip_target.to_vec();
                    x.extend(cmd.tau.iter().flatten());
                    assert!(finite(&x), "command {cmd:?}");
                    assert!(c.validate(model).is_ok());
                }
                Err(e) => {
                    assert!(!valid, "refused a valid input: {e}");
                    assert_eq!(c, before, "a refused update changed the controller");
                    check_message(&e.to_string(), "");
                }
            }
        });
    }
    assert!(ok > n / 10 && ok < n - n / 10, "{ok} of {n} accepted");
}

/// The leaves of a JSON tree, as paths of keys and indices.
fn leaves(v: &Value, path: &mut Vec<Value>, out: &mut Vec<Vec<Value>>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                path.push(Value::String(k.clone()));
                leaves(x, path, out);
                path.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                path.push(Value::from(i));
                leaves(x, path, out);
                path.pop();
            }
        }
        _ => out.push(path.clone()),
    }
}

fn at<'a>(v: &'a mut Value, path: &[Value]) -> &'a mut Value {
    path.iter().fold(v, |v, k| match k {
        Value::String(s) => &mut v[s.as_str()],
        _ => &mut v[k.as_u64().unwrap() as usize],
    })
}

/// A leaf of a state's JSON made extreme, of another type, or removed; or one of the
/// tamperings that once panicked (a step count past 2^53, a halt naming leg 9, a gait
/// off the ladder, a huge energy total).
fn tamper(rng: &mut SmallRng, doc: &mut Value) {
    match rng.random_range(0..12) {
        0 => doc["steps"] = Value::from(u64::MAX),
        1 => {
            let leg = [4u64, 9, 255, 256][rng.random_range(0..4)];
            doc["halted"] = match rng.random_range(0..3) {
                0 => serde_json::json!({ "hip_on_ground": leg }),
                1 => serde_json::json!({ "leg_horizontal": leg }),
                _ => serde_json::json!({ "slip": { "leg": leg, "ratio": 2.0 } }),
            };
        }
        2 => doc["controller"]["gait"] = Value::from(rng.random_range(0..300u64)),
        3 => {
            let f = ["distance", "muscle_hip", "basal", "mechanical", "model"];
            doc["energy"][f[rng.random_range(0..f.len())]] = Value::from(f64::MAX);
        }
        4 => doc["halted"] = Value::from("non_finite"),
        _ => {
            let mut all = Vec::new();
            leaves(doc, &mut Vec::new(), &mut all);
            let path = &all[rng.random_range(0..all.len())];
            let leaf = at(doc, path);
            *leaf = match rng.random_range(0..8) {
                0 => Value::Null,
                1 => Value::from("x"),
                2 => Value::from(-1),
                3 => Value::from(u64::MAX),
                4 => Value::Bool(true),
                // NaN and infinities become null in JSON.
                _ => serde_json::Number::from_f64(extreme(rng)).map_or(Value::Null, Value::Number),
            };
        }
    }
}

#[test]
fn tampered_states_are_refused_or_step_finitely() {
    let models = models();
    // States of every gait, fresh and some way into a run.
    let mut states = Vec::new();
    for (m, model) in models.iter().enumerate() {
        for g in 0..model.num_gaits() {
            let mut d = Data::new(model, g, 1.0 + 3.0 * g as f64).unwrap();
            states.push((m, d));
            for _ in 0..700 {
                step(model, &mut d, 1.0 + 3.0 * g as f64).unwrap();
            }
            states.push((m, d));
        }
    }
    let mut rng = SmallRng::seed_from_u64(0xda7a_5eed);
    let (mut ok, n) = (0, 60_000);
    for i in 0..n {
        let (m, state) = states[rng.random_range(0..states.len())];
        let model = &models[m];
        let mut doc = serde_json::to_value(state).unwrap();
        for _ in 0..rng.random_range(1..=3) {
            tamper(&mut rng, &mut doc);
        }
        let text = doc.to_string();
        let v = speed(&mut rng);
        case("state_json", i, &text, || {
            let Ok(mut d) = serde_json::from_str::<Data>(&text) else {
                return;
            };
            // Formatting a state or its halt never panics.
            let _ = format!("{d:?}");
            if let Some(h) = d.halted {
                assert!(!h.to_string().is_empty());
            }
            match d.validate(model) {
                Ok(()) => {
                    ok += 1;
                    assert!(d.steps <= MAX_STEPS);
                    assert!(d.halted.and_then(|h| h.leg()).is_none_or(|l| l < 4));
                    check_steps(model, &mut d, 40, |_| v);
                }
                Err(e) => {
                    check_message(&e.to_string(), "");
                    if d.steps > MAX_STEPS {
                        assert_eq!(e.field, "steps");
                    }
                    // Stepping a refused state must not panic either (no checks on what
                    // it reports: the state is not one the model promises anything for).
                    for _ in 0..5 {
                        if let Err(e) = step(model, &mut d, v) {
                            let _ = e.to_string();
                            break;
                        }
                    }
                }
            }
        });
    }
    assert!(ok > n / 20 && ok < n - n / 20, "{ok} of {n} valid");
}

#[test]
fn a_halt_naming_leg_9_formats_and_is_refused() {
    // The case the issue names, exactly, besides the random ones above.
    let model = Model::new(Params::default()).unwrap();
    let mut d = Data::new(&model, 1, 3.0).unwrap();
    d.halted = Some(HaltReason::HipOnGround(9));
    assert!(d.halted.unwrap().to_string().contains('?'));
    assert_eq!(d.validate(&model).unwrap_err().field, "halted");
    assert!(matches!(
        step(&model, &mut d, 3.0),
        Err(StepError::Halted(_))
    ));
}

#[test]
fn the_two_findings_of_this_test_stay_fixed() {
    // A speed of 1e300 was echoed in 301 digits.
    let text = "name = \"x\"\nduration = 1.0\n[speed]\nprofile = \"constant\"\nvalue = 1e300\n";
    let e = Plan::from_toml_str(text).unwrap_err().to_string();
    assert!(e.ends_with("got 1e300"), "{e}");
    // An integer beyond i64 dropped the preset: the sweep ran on the horse's defaults.
    let text = "name = \"t\"\npreset = \"pony\"\n[transition_map]\nhold = 18446744073709551615\n";
    assert!(Sweep::from_toml_str(text).is_err());
    let text = "name = \"t\"\npreset = \"pony\"\n[transition_map]\nhold = 1.0\n";
    let pony = quadgait_scenario::preset_params("pony").unwrap();
    assert_eq!(Sweep::from_toml_str(text).unwrap().base, pony);
}
