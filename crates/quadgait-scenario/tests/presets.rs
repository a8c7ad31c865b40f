//! The animal presets of `presets/`: each file is the dynamic-similarity rule applied to
//! its mass and leg length (recomputed here, independently of scripts/presets.py), the
//! horse is the defaults, and the consequence of exact similarity holds: the same
//! Froude numbers at every switch, in closed form and simulated.

use quadgait_core::{Model, Params, SpeedSource};
use quadgait_scenario::preset::{preset_names, preset_params, speed_scale, PRESETS};
use quadgait_scenario::{run, Scenario, SpeedPoint, SpeedProfile};
use std::path::Path;

fn presets_dir() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/presets"))
}

/// The rule of docs/MODEL.md section 10 ("Animal presets"), from the horse's values as
/// written in the docs (not read from the code).
fn rule(mass: f64, height: f64) -> Params {
    let l = height / 1.2;
    let m = mass / 500.0;
    let s = l.sqrt();
    let mut p = Params::default();
    p.dt = if s >= 0.5 { 0.001 } else { 0.001 * s };
    p.body.mass = mass;
    p.body.inertia = 130.0 * m * l * l;
    p.body.hip_offset = [0.6 * l, 0.6 * l, -0.6 * l, -0.6 * l];
    p.body.gravity = 9.81;
    p.body.friction = None;
    p.control.height = height;
    p.control.pitch = std::f64::consts::FRAC_PI_2;
    p.control.b_x = 500.0 * m / s;
    p.control.k_y = 5.0e4 * m / l;
    p.control.b_y = 7.0e3 * m / s;
    p.control.k_psi = 1.3e4 * m * l;
    p.control.b_psi = 1820.0 * m * l.powf(1.5);
    p.control.ankle_torque = true;
    p.cpg.swing_time = 0.35 * s;
    p.cpg.coupling_gain = 5.0 / s;
    p.cpg.diagonal_coupling = false;
    p.cpg.k_d = 3.0 / s;
    p.cpg.beta0 = 0.375;
    p.cpg.d_kick = 0.1;
    p.cpg.swing_lag = 0.01 * s;
    p.cpg.swing_length_ratio = 0.9;
    p.energy.viscosity = 60.0 * m * l.powf(1.5);
    p.energy.basal = 1500.0 * m * s;
    p.switching.enabled = true;
    p.switching.ratio = 1.2;
    p.switching.dwell_cycles = 1.0;
    p.switching.speed_source = SpeedSource::Measured;
    p
}

/// Every number of `p` with its key, from its serialized form (so no field is missed).
fn numbers(p: &Params) -> Vec<(String, f64)> {
    fn walk(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, f64)>) {
        match v {
            serde_json::Value::Number(n) => out.push((prefix.into(), n.as_f64().unwrap())),
            serde_json::Value::Object(o) => {
                for (k, v) in o {
                    walk(&format!("{prefix}.{k}"), v, out)
                }
            }
            serde_json::Value::Array(a) => {
                for (i, v) in a.iter().enumerate() {
                    walk(&format!("{prefix}[{i}]"), v, out)
                }
            }
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk("", &serde_json::to_value(p).unwrap(), &mut out);
    out
}

/// The data of the brief: Herr, Huang & McMahon (2002), Table 1, and the horse defaults.
const SOURCES: [(&str, f64, f64); 4] = [
    ("horse", 500.0, 1.2),
    ("pony", 134.0, 0.75),
    ("dog", 23.9, 0.50),
    ("chipmunk", 0.115, 0.048),
];

#[test]
fn every_file_of_presets_is_embedded_once_and_parses() {
    let mut on_disk: Vec<String> = std::fs::read_dir(presets_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    on_disk.sort();
    assert_eq!(preset_names(), on_disk);
    for (name, text) in PRESETS {
        let file = std::fs::read_to_string(presets_dir().join(format!("{name}.toml"))).unwrap();
        assert_eq!(text, file, "{name}");
        preset_params(name).unwrap();
    }
}

#[test]
fn the_horse_is_exactly_the_defaults() {
    assert_eq!(preset_params("horse").unwrap(), Params::default());
}

#[test]
fn every_preset_is_the_rule_applied_to_its_mass_and_leg_length() {
    for (name, mass, height) in SOURCES {
        let p = preset_params(name).unwrap();
        assert_eq!(p.body.mass, mass, "{name}: body.mass is the source's");
        assert_eq!(
            p.control.height, height,
            "{name}: control.height is the source's"
        );
        let want = rule(mass, height);
        // Everything that is not a number is exactly the rule's (the defaults').
        assert_eq!(p.gaits, want.gaits, "{name}");
        assert_eq!(p.body.friction, want.body.friction, "{name}");
        assert_eq!(p.control.ankle_torque, want.control.ankle_torque);
        assert_eq!(p.cpg.diagonal_coupling, want.cpg.diagonal_coupling);
        assert_eq!(p.switching.enabled, want.switching.enabled);
        assert_eq!(p.switching.speed_source, want.switching.speed_source);
        let (got, want) = (numbers(&p), numbers(&want));
        assert_eq!(got.len(), want.len(), "{name}");
        for ((k, a), (k2, b)) in got.iter().zip(&want) {
            assert_eq!(k, k2);
            // (A zero, such as control.min_vertical_force, scales to zero.)
            let rel = if a == b { 0.0 } else { ((a - b) / b).abs() };
            assert!(
                rel <= 1e-12,
                "{name}: {k} = {a}, the rule gives {b} (rel {rel:e})"
            );
        }
    }
}

#[test]
fn closed_form_switch_speeds_are_the_horses_at_the_same_froude_number() {
    let froude_speeds = |p: &Params| -> Vec<f64> {
        let m = Model::new(p.clone()).unwrap();
        let scale = (p.body.gravity * p.control.height).sqrt();
        m.gait_indices()
            .flat_map(|g| {
                let (up, down) = m.predicted_switch_speeds(g);
                [m.optimal_speed(g) / scale, up / scale, down / scale]
            })
            .collect()
    };
    let horse = froude_speeds(&Params::default());
    // The horse's own, from the closed forms of docs/MODEL.md section 8: v0 = 1, 3, 9 m/s
    // and x_up = r + sqrt(r^2 - 1) at r = 1.2.
    let x_up = 1.2 + (1.2f64 * 1.2 - 1.0).sqrt();
    let gh = (9.81f64 * 1.2).sqrt();
    for (i, v0) in [1.0, 3.0, 9.0].into_iter().enumerate() {
        let want = [v0 / gh, x_up * v0 / gh, v0 / x_up / gh];
        for (a, b) in horse[3 * i..3 * i + 3].iter().zip(want) {
            assert!(((a - b) / b).abs() < 1e-12, "{a} vs {b}");
        }
    }
    for (name, _, _) in SOURCES {
        let got = froude_speeds(&preset_params(name).unwrap());
        for (a, b) in got.iter().zip(&horse) {
            assert!(
                ((a - b) / b).abs() < 1e-12,
                "{name}: {a} vs the horse's {b}"
            );
        }
    }
}

fn first_switch_froude(preset: &str) -> (f64, String, String) {
    let p = preset_params(preset).unwrap();
    let k = speed_scale(&p);
    let mut s = Scenario::with_preset(
        &format!("{preset}-w2t"),
        5.0,
        SpeedProfile::Steps {
            initial: k,
            steps: vec![SpeedPoint {
                time: 2.0,
                speed: 3.0 * k,
            }],
        },
        preset,
    )
    .unwrap();
    s.initial.gait = Some("walk".into());
    let out = run(&s).unwrap();
    assert!(
        out.summary.run.halted.is_none(),
        "{preset}: {:?}",
        out.summary.run.halted
    );
    let w = &out.summary.run.switches[0];
    let fr = w.speed * w.speed / (p.body.gravity * p.control.height);
    (fr, w.from_name.clone(), w.to_name.clone())
}

#[test]
fn a_speed_step_switches_walk_to_trot_at_the_horses_froude_number() {
    let (horse, from, to) = first_switch_froude("horse");
    assert_eq!((from.as_str(), to.as_str()), ("walk", "trot"));
    // Closed form: v = x_up v0(walk) = x_up * 1 m/s on the horse.
    let x_up = 1.2 + (1.2f64 * 1.2 - 1.0).sqrt();
    let closed = x_up * x_up / (9.81 * 1.2);
    assert!(
        ((horse - closed) / closed).abs() < 1e-3,
        "{horse} vs {closed}"
    );
    for name in ["pony", "dog", "chipmunk"] {
        let (fr, from, to) = first_switch_froude(name);
        assert_eq!((from.as_str(), to.as_str()), ("walk", "trot"), "{name}");
        let rel = ((fr - horse) / horse).abs();
        assert!(
            rel < 1e-3,
            "{name}: Froude {fr} vs the horse's {horse} (rel {rel:e})"
        );
    }
}

#[test]
fn every_preset_runs_steady_in_every_gait_at_its_v0_without_a_fall() {
    for (name, _, _) in SOURCES {
        let p = preset_params(name).unwrap();
        let k = speed_scale(&p);
        for (gait, v0) in [("walk", 1.0), ("trot", 3.0), ("gallop", 9.0)] {
            // v0 by the rule: the horse's 1, 3, 9 m/s times sqrt(L).
            let v = v0 * k;
            let mut s = Scenario::with_preset(
                &format!("{name}-{gait}"),
                10.0,
                SpeedProfile::Constant { value: v },
                name,
            )
            .unwrap();
            s.initial.gait = Some(gait.into());
            let out = run(&s).unwrap();
            let r = &out.summary.run;
            assert!(r.halted.is_none(), "{name} {gait}: {:?}", r.halted);
            assert_eq!(r.falls, 0, "{name} {gait}");
            assert!(r.switches.is_empty(), "{name} {gait}: {:?}", r.switches);
            assert!(
                ((r.mean_speed_last_quarter - v) / v).abs() < 1e-3,
                "{name} {gait}: {} vs {v}",
                r.mean_speed_last_quarter
            );
        }
    }
}

#[test]
fn every_presets_default_ramp_goes_through_the_four_switches() {
    for (name, _, _) in SOURCES {
        let s = Scenario::default_ramp_preset(name).unwrap();
        assert_eq!(s.name, format!("default-ramp-{name}"));
        let out = run(&s).unwrap();
        let r = &out.summary.run;
        assert!(r.halted.is_none(), "{name}: {:?}", r.halted);
        let path: Vec<&str> = r.switches.iter().map(|w| w.to_name.as_str()).collect();
        assert_eq!(path, ["trot", "gallop", "trot", "walk"], "{name}");
    }
}

const HEAD: &str =
    "name = \"t\"\npreset = \"dog\"\nduration = 1.0\n[speed]\nprofile = \"constant\"\nvalue = 1.0\n";

#[test]
fn a_scenarios_preset_is_under_its_own_keys() {
    let dog = preset_params("dog").unwrap();
    let s = Scenario::from_toml_str(HEAD).unwrap();
    assert_eq!(s.params(), dog);
    assert_eq!(s.preset.as_deref(), Some("dog"));

    // Explicit keys win, section by section; the rest of the section stays the dog's.
    let s =
        Scenario::from_toml_str(&format!("{HEAD}[body]\nmass = 30.0\n[cpg]\nk_d = 2.0\n")).unwrap();
    let mut want = dog.clone();
    want.body.mass = 30.0;
    want.cpg.k_d = 2.0;
    assert_eq!(s.params(), want);
    // Arrays are replaced whole.
    let s = Scenario::from_toml_str(&format!(
        "{HEAD}[[gaits]]\nname = \"walk\"\nbeta = 0.75\n[[gaits]]\nname = \"trot\"\nbeta = 0.5\n[cpg]\nbeta0 = 0.6\n"
    ))
    .unwrap();
    assert_eq!(s.params().gaits.len(), 2);
    assert_eq!(s.params().body, dog.body);

    // What a run writes shows the values used and the preset, and reads back equal.
    let text = s.to_toml_string();
    assert!(text.contains("preset = \"dog\""), "{text}");
    assert!(text.contains("mass = 23.9"), "{text}");
    assert_eq!(Scenario::from_toml_str(&text).unwrap(), s);
    let json = s.to_json_string();
    assert_eq!(Scenario::from_json_str(&json).unwrap(), s);
    // A JSON scenario names a preset the same way.
    let j = Scenario::from_json_str(
        r#"{"name": "t", "preset": "chipmunk", "duration": 1, "body": {"mass": 0.2},
            "speed": {"profile": "constant", "value": 0.2}}"#,
    )
    .unwrap();
    let mut want = preset_params("chipmunk").unwrap();
    want.body.mass = 0.2;
    assert_eq!(j.params(), want);
}

#[test]
fn preset_errors_name_the_key_and_the_line() {
    let e = Scenario::from_toml_str(&HEAD.replace("dog", "cat")).unwrap_err();
    assert_eq!(e.key(), Some("preset"));
    assert_eq!(e.line(), Some(2));
    assert_eq!(
        e.to_string(),
        "line 2, column 10: unknown preset \"cat\"; known: chipmunk, dog, horse, pony"
    );
    // A wrong type is still reported at its line, before the preset is merged.
    let e = Scenario::from_toml_str(&format!("{HEAD}[body]\nmass = \"x\"\n")).unwrap_err();
    assert_eq!((e.key(), e.line()), (Some("body.mass"), Some(8)));
    // So is an invalid value on top of the preset, and an unknown key.
    let e = Scenario::from_toml_str(&format!("{HEAD}[body]\nmass = -3\n")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "line 8, column 8: body.mass must be > 0, got -3"
    );
    let e = Scenario::from_toml_str(&format!("{HEAD}[body]\nmas = 3\n")).unwrap_err();
    assert_eq!((e.key(), e.line()), (Some("body.mas"), Some(8)));
    let e = Scenario::from_toml_str(&HEAD.replace("\"dog\"", "3")).unwrap_err();
    assert_eq!((e.key(), e.line()), (Some("preset"), Some(2)));
    // In a file, the file's name comes first.
    let e = Scenario::from_json_str(
        r#"{"name": "t", "preset": "cat", "duration": 1, "speed": {"profile": "constant", "value": 1}}"#,
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "unknown preset \"cat\"; known: chipmunk, dog, horse, pony"
    );
}

/// Measurement, not a check (`cargo test --release -p quadgait-scenario --test presets --
/// --ignored --nocapture`): the walk -> trot Froude number of each preset against the
/// horse's, at dt = 1 ms and at dt scaled with the time scale, 1 ms x sqrt(L).
#[test]
#[ignore]
fn measure_switch_froude_against_dt() {
    for (name, _, _) in SOURCES {
        let p = preset_params(name).unwrap();
        let k = speed_scale(&p);
        for dt in [1e-3, 1e-3 * k] {
            let mut s = Scenario::with_preset(
                "m",
                5.0,
                SpeedProfile::Steps {
                    initial: k,
                    steps: vec![SpeedPoint {
                        time: 2.0,
                        speed: 3.0 * k,
                    }],
                },
                name,
            )
            .unwrap();
            s.dt = dt;
            s.initial.gait = Some("walk".into());
            let out = run(&s).unwrap();
            let w = &out.summary.run.switches[0];
            let fr = w.speed * w.speed / (p.body.gravity * p.control.height);
            println!(
                "{name:9} dt = {dt:.6} s: switch at t = {:.4} s, v = {:.6} m/s, Froude {fr:.8}",
                w.time, w.speed
            );
        }
    }
}
