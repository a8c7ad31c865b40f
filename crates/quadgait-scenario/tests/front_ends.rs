//! The Rust API and the scenario runner (what the CLI and Python call) give the same bits
//! for the same inputs: a speed step read at `data.time` lands on the same step as the
//! runner's `k dt`.

use quadgait_core::{Event, Params, Simulator};
use quadgait_scenario::{run, Scenario};

#[test]
fn simulator_run_for_equals_the_scenario_runner_bit_for_bit() {
    let text = r#"
name = "w2t"
duration = 8.0
[initial]
gait = "walk"
[speed]
profile = "steps"
initial = 1.0
steps = [{ time = 2.0, speed = 3.0 }]
[output]
every = 1
"#;
    let s = Scenario::from_toml_str(text).unwrap();
    let out = run(&s).unwrap();

    let mut sim = Simulator::new(Params::default(), "walk", 1.0).unwrap();
    let mut switch_times = Vec::new();
    sim.run_for(
        8.0,
        |t| s.speed.at(t),
        |d, r| {
            for e in &r.events {
                if matches!(e, Event::Switch(_)) {
                    switch_times.push(d.time);
                }
            }
        },
    )
    .unwrap();

    let last = |name: &str| *out.trace.column(name).unwrap().last().unwrap();
    let p = &sim.data.plant;
    assert_eq!(last("x").to_bits(), p.position[0].to_bits());
    assert_eq!(last("xdot").to_bits(), p.velocity[0].to_bits());
    assert_eq!(last("theta_RH").to_bits(), p.legs[3].theta.to_bits());
    assert_eq!(last("time").to_bits(), sim.data.time.to_bits());
    let runner: Vec<f64> = out.summary.run.switches.iter().map(|w| w.time).collect();
    assert_eq!(switch_times, runner);
    assert_eq!(runner.len(), 1);
}

/// The trace columns of the state `d`, named by hand, each with its quantity.
fn state_columns(d: &quadgait_core::Data) -> Vec<(String, f64)> {
    let (p, cpg) = (&d.plant, d.controller.cpg());
    let g = d.gait().index();
    let flag = |b: bool| if b { 1.0 } else { 0.0 };
    let mut want: Vec<(String, f64)> = vec![
        ("time".into(), d.time),
        ("x".into(), p.position[0]),
        ("y".into(), p.position[1]),
        ("psi".into(), p.position[2]),
        ("xdot".into(), p.velocity[0]),
        ("ydot".into(), p.velocity[1]),
        ("psidot".into(), p.velocity[2]),
        ("gait".into(), g as f64),
        ("beta".into(), [0.75, 0.5, 0.25][g]),
        ("d1".into(), cpg.d1),
        ("d2".into(), cpg.d2),
        (
            "muscle_hip_per_m".into(),
            d.energy.muscle_hip / d.energy.distance,
        ),
        (
            "muscle_theta_per_m".into(),
            d.energy.muscle_theta / d.energy.distance,
        ),
        ("basal_per_m".into(), d.energy.basal / d.energy.distance),
        (
            "cot".into(),
            d.energy.mechanical / (d.energy.distance * 500.0 * 9.81),
        ),
    ];
    for (i, leg) in ["LF", "RF", "LH", "RH"].iter().enumerate() {
        for (name, value) in [
            ("phase", cpg.phase[i]),
            ("theta", p.legs[i].theta),
            ("length", p.legs[i].length),
            ("contact", flag(p.legs[i].contact)),
        ] {
            want.push((format!("{name}_{leg}"), value));
        }
    }
    want
}

/// The trace columns of a step commanded `v` that reported `r` (`None`: no step, the
/// first row), named by hand.
fn step_columns(v: f64, r: Option<&quadgait_core::StepReport>) -> Vec<(String, f64)> {
    let nan = f64::NAN;
    let d = r.map(|r| &r.diagnostics);
    let mut want: Vec<(String, f64)> = vec![
        ("speed_command".into(), d.map_or(nan, |_| v)),
        ("energy_model".into(), d.map_or(nan, |d| d.energy)),
        ("amplitude".into(), d.map_or(nan, |d| d.amplitude)),
        ("shortfall_x".into(), d.map_or(nan, |d| d.shortfall[0])),
        ("shortfall_y".into(), d.map_or(nan, |d| d.shortfall[1])),
        ("shortfall_psi".into(), d.map_or(nan, |d| d.shortfall[2])),
    ];
    for (i, leg) in ["LF", "RF", "LH", "RH"].iter().enumerate() {
        let l = d.map(|d| d.legs[i]);
        for (name, value) in [
            (
                "active",
                l.map_or(0.0, |l| if l.active { 1.0 } else { 0.0 }),
            ),
            ("tau_hip", l.map_or(nan, |l| l.tau[0])),
            ("tau_knee", l.map_or(nan, |l| l.tau[1])),
            ("tau_ankle", l.map_or(nan, |l| l.tau[2])),
            ("force_x", l.map_or(nan, |l| l.force[0])),
            ("force_y", l.map_or(nan, |l| l.force[1])),
            ("friction", l.map_or(nan, |l| l.friction_ratio)),
            ("hip_target", l.map_or(nan, |l| l.hip_target)),
            ("constraints", l.map_or(0.0, |l| f64::from(l.constraints))),
        ] {
            want.push((format!("{name}_{leg}"), value));
        }
    }
    want
}

#[test]
fn every_trace_column_holds_the_quantity_it_is_named_for() {
    // A trot that switches to the gallop (so gait, beta and D1 change), recorded every
    // step; the same run stepped by hand gives each named value, row by row: row 0 the
    // state before the first step, row k the state after step k and that step's values.
    let text = r#"
name = "t2g"
duration = 2.5
[initial]
gait = "trot"
[speed]
profile = "steps"
initial = 3.0
steps = [{ time = 0.5, speed = 9.0 }]
[output]
every = 1
"#;
    let s = Scenario::from_toml_str(text).unwrap();
    let out = run(&s).unwrap();
    assert_eq!(out.summary.run.switches.len(), 1);
    assert_eq!(out.trace.len(), 2501);
    let col = |name: &str| {
        out.trace
            .column(name)
            .unwrap_or_else(|| panic!("no column {name}"))
    };
    // The hand-made split into state and step columns is the table's `of_step`, and
    // together they name every column once.
    let of_step: Vec<String> = quadgait_scenario::COLUMNS
        .iter()
        .filter(|c| c.of_step)
        .flat_map(|c| c.trace_names())
        .collect();
    let mut names: Vec<String> = step_columns(0.0, None).into_iter().map(|c| c.0).collect();
    let mut sorted = of_step.clone();
    sorted.sort();
    names.sort();
    assert_eq!(names, sorted);
    let mut sim = Simulator::new(Params::default(), "trot", 3.0).unwrap();
    names.extend(state_columns(&sim.data).into_iter().map(|c| c.0));
    names.sort();
    let mut header = quadgait_scenario::trace_columns();
    header.sort();
    assert_eq!(names, header);

    let mut checked = 0;
    let mut check = |k: usize, want: Vec<(String, f64)>| {
        assert_eq!(want.len(), 73);
        for (name, value) in &want {
            let got = col(name)[k];
            // Energies per metre are ratios the runner forms the same way; the rest are
            // the state's own bits (NaN where there is no value: the same NaN).
            let same = if name.ends_with("_per_m") || name == "cot" {
                (got - value).abs() <= 1e-12 * value.abs() || (got.is_nan() && value.is_nan())
            } else {
                got.to_bits() == value.to_bits()
            };
            assert!(same, "row {k} column {name}: {got} vs {value}");
            checked += 1;
        }
    };
    let mut first = state_columns(&sim.data);
    first.extend(step_columns(0.0, None));
    check(0, first);
    for k in 0..2500 {
        let v = s.speed.at(k as f64 * 0.001);
        let r = sim.step(v).unwrap();
        let mut want = state_columns(&sim.data);
        want.extend(step_columns(v, Some(&r)));
        check(k + 1, want);
    }
    assert_eq!(checked, 2501 * 73);
    // A fresh start has moved nowhere: its energies per metre have no value yet.
    assert!(col("cot")[0].is_nan() && col("cot")[2500] > 0.0);
}

#[test]
fn a_recorded_run_continued_in_pieces_equals_one_run_bit_for_bit() {
    // The one recorder keyed on the state's own step count: three pieces (0.7 s, 1.3 s in
    // two chunks as Python releases the GIL, then the rest) give the rows, events and
    // state of one recorded run, and every row's time is steps * dt.
    use quadgait_core::{run as run_loop, Data, Model};
    use quadgait_scenario::{record_run, Recorder, SpeedPoint, SpeedProfile};
    let prof = SpeedProfile::Steps {
        initial: 1.0,
        steps: vec![SpeedPoint {
            time: 1279.0 * 0.001,
            speed: 3.0,
        }],
    };
    let speed = |t: f64| Ok::<f64, core::convert::Infallible>(prof.at(t));
    let model = Model::new(Params::default()).unwrap();
    let mut one = Data::new(&model, 0, 1.0).unwrap();
    let whole = record_run(&model, &mut one, 3000, Some(1), speed).unwrap();

    let mut data = Data::new(&model, 0, 1.0).unwrap();
    let first = record_run(&model, &mut data, 700, Some(1), speed).unwrap();
    let mut rec = Recorder::new(&model, &data, 2300, Some(1));
    for chunk in [1000, 1300] {
        run_loop(&model, &mut data, chunk, speed, |d, r| {
            rec.record(&model, d, r)
        })
        .unwrap();
    }
    let rest = rec.finish(&model, &data);
    assert_eq!(data, one);
    // Each piece starts with the state it continues from: the first piece's last row,
    // without the values of that row's step (NaN; `active` and `constraints` 0).
    let (joint, start) = (first.trace.row(700).unwrap(), rest.trace.row(0).unwrap());
    for (j, c) in quadgait_scenario::trace_columns().iter().enumerate() {
        let col = quadgait_scenario::column_of(c).unwrap();
        let want = match (col.of_step, col.kind) {
            (false, _) => joint[j],
            (true, quadgait_scenario::ColumnKind::Float) => f64::NAN,
            (true, _) => 0.0,
        };
        assert_eq!(start[j].to_bits(), want.to_bits(), "{c}");
    }
    let mut values = first.trace.values().to_vec();
    values.extend_from_slice(&rest.trace.values()[quadgait_scenario::TRACE_COLUMNS..]);
    assert!(values
        .iter()
        .zip(whole.trace.values())
        .all(|(a, b)| a.to_bits() == b.to_bits()));
    assert_eq!(values.len(), whole.trace.values().len());
    let mut events = first.events.clone();
    events.extend_from_slice(&rest.events);
    assert_eq!(events, whole.events);
    for (k, row) in rest.trace.rows().enumerate() {
        assert_eq!(row[0].to_bits(), ((700 + k) as f64 * 0.001).to_bits());
    }
    // The step commanded at 1279 dt is the 1280th: its row (after the start's) has the
    // new speed.
    let command = whole.trace.column("speed_command").unwrap();
    assert_eq!((command[1279], command[1280]), (1.0, 3.0));
    assert_eq!(rest.summary.start_time, 700.0 * 0.001);
    assert_eq!(rest.summary.steps, 2300);
    assert_eq!(rest.summary.switches.len(), 1);
}

#[test]
fn the_summary_reports_the_peak_friction_and_a_slip_halt() {
    // Unlimited friction: peak_friction is the largest friction cell of a trace recorded
    // every step (the walk -> trot step run of the first test).
    let text = r#"
name = "w2t"
duration = 6.0
[initial]
gait = "walk"
[speed]
profile = "steps"
initial = 1.0
steps = [{ time = 2.0, speed = 3.0 }]
[output]
every = 1
"#;
    let s = Scenario::from_toml_str(text).unwrap();
    let out = run(&s).unwrap();
    let mut peak = 0.0f64;
    for leg in ["LF", "RF", "LH", "RH"] {
        for v in out.trace.column(&format!("friction_{leg}")).unwrap() {
            peak = peak.max(v);
        }
    }
    assert!(peak > 0.01);
    assert_eq!(out.summary.run.peak_friction, peak);
    assert!(out.summary.run.halted.is_none());

    // Below that peak, the run stops with a slip: neither a fall nor counted as one, and
    // its reason and code in the summary name the leg.
    let limited = text.replace(
        "[initial]",
        &format!("[body]\nfriction = {}\n[initial]", 0.5 * peak),
    );
    let out = run(&Scenario::from_toml_str(&limited).unwrap()).unwrap();
    let h = out.summary.run.halted.as_ref().expect("a slip");
    assert!(!h.fall && out.summary.run.falls == 0, "{h:?}");
    assert!(h.reason.starts_with("slip: leg "), "{}", h.reason);
    let quadgait_core::HaltReason::Slip { ratio, .. } = h.code else {
        panic!("{h:?}")
    };
    assert!(ratio > 0.5 * peak);
    assert_eq!(out.summary.run.peak_friction, ratio);
    let json = serde_json::to_value(&out.summary).unwrap();
    assert!(json["halted"]["code"]["slip"]["leg"].is_u64(), "{json}");
}

#[test]
fn the_summary_records_the_version_and_the_commit_it_was_built_from() {
    let s = Scenario::new(
        "v",
        0.01,
        quadgait_scenario::SpeedProfile::Constant { value: 1.0 },
    );
    let out = run(&s).unwrap();
    let json = serde_json::to_value(&out.summary).unwrap();
    let sw = &json["software"];
    assert_eq!(sw["name"], "quadgait");
    assert_eq!(sw["version"], env!("CARGO_PKG_VERSION"));
    let commit = sw["commit"].as_str().unwrap();
    // The checkout's HEAD, when there is one (a packaged crate, with the Cargo.toml.orig
    // that `cargo package` writes, says "unknown" wherever it sits: build.rs).
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let packaged = dir.join("Cargo.toml.orig").exists();
    let head = std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .filter(|_| !packaged);
    match head {
        Some(h) => assert_eq!(commit, h),
        None => assert_eq!(commit, "unknown"),
    }
}
