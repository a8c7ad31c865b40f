//! Sweeps: the same tables whoever runs the tasks, the transition map at the speeds docs/MODEL.md
//! section 8 predicts, and bad definitions rejected with the key named.

use quadgait_sweep::{run, run_task, Sweep, SweepResult, TaskResult};

const SMALL: &str = r#"
name = "small"
[grid]
"switching.ratio" = [1.2, 1.3]
[transition_map]
v_min = 0.5
v_max = 11.0
ramp_time = 25.0
hold = 2.0
[cost_table]
speeds = [1.0, 3.0, 9.0]
duration = 5.0
measure = 2.0
"#;

fn csv(r: &SweepResult) -> (String, String) {
    let (mut a, mut b) = (Vec::new(), Vec::new());
    r.transition_csv(&mut a).unwrap();
    r.cost_csv(&mut b).unwrap();
    (String::from_utf8(a).unwrap(), String::from_utf8(b).unwrap())
}

#[test]
fn serial_parallel_and_shipped_results_are_identical() {
    let sweep = Sweep::from_toml_str(SMALL).unwrap();
    assert_eq!(sweep.num_points(), 2);
    assert_eq!(sweep.tasks().len(), 2 * (1 + 3 * 3));
    let serial = run(&sweep, 1, || {}).unwrap();
    let parallel = run(&sweep, 2, || {}).unwrap();
    assert_eq!(csv(&serial), csv(&parallel));
    // As another process would: each task alone, shipped as JSON, assembled out of order.
    let mut shipped: Vec<TaskResult> = sweep
        .tasks()
        .into_iter()
        .rev()
        .map(|t| TaskResult::from_json_str(&run_task(&sweep, t).unwrap().to_json_string()).unwrap())
        .collect();
    shipped.rotate_left(3);
    let assembled = SweepResult::assemble(&sweep, shipped).unwrap();
    assert_eq!(csv(&assembled), csv(&serial));
}

/// Closed form of docs/MODEL.md section 8: x + 1/x = 2 ratio.
fn x_up(ratio: f64) -> f64 {
    ratio + (ratio * ratio - 1.0).sqrt()
}

#[test]
fn transition_map_matches_spec_section_8() {
    let sweep = Sweep::from_toml_str(SMALL).unwrap();
    let r = run(&sweep, 2, || {}).unwrap();
    assert_eq!(r.transitions.len(), 2);
    let v0 = [1.0, 3.0, 9.0]; // sqrt(K2/K1) / rho with the defaults
    for (point, t) in &r.transitions {
        let ratio = [1.2, 1.3][*point];
        let x = x_up(ratio);
        assert_eq!(t.halted, None);
        assert_eq!(t.rungs.len(), 2);
        for rung in &t.rungs {
            let i = rung.lower;
            let (up, down) = (x * v0[i], v0[i + 1] / x);
            // Measured worst 1.9e-4 (ratio 1.3, gallop -> trot); the bound is about 3x.
            assert!(
                (rung.up_speed / up - 1.0).abs() < 6e-4,
                "point {point} rung {i}: up {} vs {up}",
                rung.up_speed
            );
            assert!(
                (rung.down_speed / down - 1.0).abs() < 6e-4,
                "point {point} rung {i}: down {} vs {down}",
                rung.down_speed
            );
            assert!(rung.hysteresis > 0.0, "up above down");
        }
    }
    // A larger ratio widens the hysteresis.
    assert!(r.transitions[1].1.rungs[0].hysteresis > r.transitions[0].1.rungs[0].hysteresis);
}

#[test]
fn cost_table_is_least_near_each_gaits_optimal_speed() {
    let sweep = Sweep::from_toml_str(SMALL).unwrap();
    let r = run(&sweep, 2, || {}).unwrap();
    let mut at_v0 = 0;
    for (_, c) in r.costs.iter().filter(|(p, _)| *p == 0) {
        // The model column is eq (1) at the measured mean speed: minimal, 2 sqrt(K1 K2) =
        // 1000 J/m, where the speed is the gait's v0.
        let v0 = 3.0 * (1.0 - c.beta) / c.beta;
        if (c.speed_command - v0).abs() < 1e-9 {
            assert!(!c.fell, "{} at its v0 fell", c.gait_name);
            assert!(
                // Measured within 2e-13 relative: a steady gait holds v0 exactly.
                (c.model_energy - 1000.0).abs() < 1e-9 * 1000.0,
                "{}: {}",
                c.gait_name,
                c.model_energy
            );
            assert!((c.mean_speed / v0 - 1.0).abs() < 1e-9);
            assert!(c.peak_force > 0.0 && c.friction_needed > 0.0);
            at_v0 += 1;
        }
    }
    assert_eq!(
        at_v0, 3,
        "walk at 1, trot at 3 and gallop at 9 m/s are in the table"
    );
}

#[test]
fn outputs_are_written() {
    let sweep = Sweep::from_toml_str(SMALL).unwrap();
    let r = run(&sweep, 2, || {}).unwrap();
    let dir = std::env::temp_dir().join(format!("quadgait-sweep-test-{}", std::process::id()));
    let files = r.write_to(&dir).unwrap();
    let names: Vec<String> = files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    // The tables and sweep.json; the plots are the figures crate's (sweep_plots).
    assert_eq!(
        names,
        ["transition_map.csv", "cost_table.csv", "sweep.json"]
    );
    for n in &names {
        let text = std::fs::read_to_string(dir.join(n)).unwrap();
        assert!(text.len() > 100, "{n} is nearly empty");
    }
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), names.len());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json")).unwrap()).unwrap();
    let back = Sweep::from_json_str(&json["sweep"].to_string()).unwrap();
    assert_eq!(back, sweep);
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(left.is_empty(), "temporary files left behind");
    std::fs::remove_dir_all(&dir).unwrap();
}

fn rejected(text: &str, key: &str, shown: &str) {
    let err = Sweep::from_toml_str(text).expect_err(key);
    let msg = err.to_string();
    assert_eq!(err.key(), Some(key), "{msg}");
    assert!(msg.contains(shown), "{msg:?} should contain {shown:?}");
    assert!(!msg.contains('\n'), "one line: {msg:?}");
}

#[test]
fn bad_sweeps_are_rejected_with_the_key_named() {
    rejected(
        "name = \"x\"\n[transition_map]\nv_mx = 3.0\n",
        "transition_map.v_mx",
        "unknown field `v_mx`",
    );
    rejected(
        "name = \"x\"\n[transition_map]\n[grid]\n\"body.mas\" = [1.0]\n",
        "grid.body.mas",
        "not a parameter",
    );
    rejected(
        "name = \"x\"\n[transition_map]\n[grid]\n\"body.mass\" = [500.0, -3.0]\n",
        "grid.body.mass",
        "body.mass must be > 0, got -3",
    );
    rejected(
        "name = \"x\"\n[transition_map]\n[grid]\n\"switching.ratio\" = [1.1]\n",
        "grid.switching.ratio",
        "must be > 1.155, got 1.1",
    );
    rejected(
        "name = \"x\"\n[transition_map]\n[grid]\n\"body\" = [1.0]\n",
        "grid.body",
        "names a section",
    );
    rejected(
        "name = \"x\"\n[cost_table]\nspeeds = []\n",
        "cost_table.speeds",
        "must not be empty",
    );
    rejected(
        "name = \"x\"\n[cost_table]\nspeeds = [1.0, -2.0]\n",
        "cost_table.speeds[1]",
        "got -2",
    );
    rejected(
        "name = \"x\"\n[cost_table]\ngaits = [\"canter\"]\n",
        "cost_table.gaits[0]",
        "\"canter\" is not a gait",
    );
    rejected(
        "name = \"x\"\n[transition_map]\nv_min = 5.0\nv_max = 2.0\n",
        "transition_map.v_max",
        "> v_min",
    );
    rejected(
        "name = \"x\"\n[transition_map]\n[base.body]\nmass = 0.0\n",
        "base.body.mass",
        "body.mass must be > 0",
    );
    let err = Sweep::from_toml_str("name = \"x\"\n").unwrap_err();
    assert!(err
        .to_string()
        .contains("needs [transition_map] or [cost_table]"));
    let err =
        Sweep::from_toml_str("name = \"x\"\n[transition_map]\nhold = \"long\"\n").unwrap_err();
    // The bad value is on line 3 of the text.
    assert!(
        err.to_string()
            .starts_with("3: transition_map.hold must be a number, got the string \"long\""),
        "{err}"
    );
}

#[test]
fn a_parsed_toml_value_reads_as_the_text_does() {
    let text_sweep = Sweep::from_toml_str(SMALL).unwrap();
    let value: toml::Value = toml::from_str(SMALL).unwrap();
    assert_eq!(Sweep::from_toml_value(value).unwrap(), text_sweep);
    // Errors name the key, without a line (there is no text).
    let bad: toml::Value = toml::from_str("name = \"x\"\n[transition_map]\nv_mx = 3.0\n").unwrap();
    let err = Sweep::from_toml_value(bad).unwrap_err();
    assert_eq!(err.key(), Some("transition_map.v_mx"), "{err}");
    assert!(
        err.to_string()
            .starts_with("transition_map.v_mx: unknown field"),
        "{err}"
    );
    // NaN reaches the validation, which names the key.
    let mut nan: toml::Value = toml::from_str("name = \"x\"\n[transition_map]\n").unwrap();
    nan["transition_map"]
        .as_table_mut()
        .unwrap()
        .insert("ramp_time".into(), toml::Value::Float(f64::NAN));
    let err = Sweep::from_toml_value(nan).unwrap_err();
    assert_eq!(err.key(), Some("transition_map.ramp_time"), "{err}");
    let mut nan_grid: toml::Value = toml::from_str("name = \"x\"\n[transition_map]\n").unwrap();
    let mut grid = toml::Table::new();
    grid.insert(
        "body.mass".into(),
        toml::Value::Array(vec![500.0.into(), f64::INFINITY.into()]),
    );
    nan_grid
        .as_table_mut()
        .unwrap()
        .insert("grid".into(), grid.into());
    let err = Sweep::from_toml_value(nan_grid).unwrap_err();
    assert_eq!(err.key(), Some("grid.body.mass"), "{err}");
    assert!(
        err.to_string().contains("[1] must be finite, got inf"),
        "{err}"
    );
}

#[test]
fn non_finite_grid_values_in_toml_text_are_named() {
    rejected(
        "name = \"x\"\n[transition_map]\n[grid]\n\"body.mass\" = [500.0, nan]\n",
        "grid.body.mass",
        "[1] must be finite, got NaN",
    );
}

#[test]
fn grid_keys_can_address_array_elements() {
    let text = "name = \"x\"\n[transition_map]\n[grid]\n\"body.hip_offset[2]\" = [-0.5, -0.7]\n";
    let sweep = Sweep::from_toml_str(text).unwrap();
    assert_eq!(
        sweep.point(1).unwrap().params.body.hip_offset,
        [0.6, 0.6, -0.7, -0.6]
    );
    rejected(
        "name = \"x\"\n[transition_map]\n[grid]\n\"body.hip_offset[4]\" = [1.0]\n",
        "grid.body.hip_offset[4]",
        "has no element 4",
    );
    rejected(
        "name = \"x\"\n[transition_map]\n[grid]\n\"body.mass[0]\" = [1.0]\n",
        "grid.body.mass[0]",
        "has no element 0",
    );
    rejected(
        "name = \"x\"\n[transition_map]\n[grid]\n\"body.hip_offset[2]\" = [0.0]\n",
        "grid.body.hip_offset[2]",
        "body.hip_offset[2] must be non-zero",
    );
}

const VALIDITY: &str = r#"
name = "validity"
[transition_map]
v_min = 0.5
v_max = 4.0
ramp_time = 8.0
hold = 1.0
[cost_table]
speeds = [3.0, 7.0]
duration = 3.0
measure = 1.5
gaits = ["walk", "trot"]
"#;

fn cost<'a>(r: &'a SweepResult, gait: &str, speed: f64) -> &'a quadgait_sweep::CostResult {
    &r.costs
        .iter()
        .find(|c| c.1.gait_name == gait && c.1.speed_command == speed)
        .unwrap()
        .1
}

#[test]
fn rows_that_need_more_friction_than_the_threshold_are_marked_invalid() {
    let r = run(&Sweep::from_toml_str(VALIDITY).unwrap(), 2, || {}).unwrap();
    // A walk at 7 m/s stands (no fall) but asks the ground for a friction ratio far above
    // any real ground's: invalid. A trot at 3 m/s needs about 0.014: valid.
    let walk7 = cost(&r, "walk", 7.0);
    assert!(!walk7.fell && !walk7.slipped, "{walk7:?}");
    assert!(walk7.friction_needed > 100.0 && !walk7.valid, "{walk7:?}");
    let trot3 = cost(&r, "trot", 3.0);
    assert!(
        trot3.friction_needed > 0.0 && trot3.friction_needed < 0.1,
        "{trot3:?}"
    );
    assert!(trot3.valid);
    let t = &r.transitions[0].1;
    assert!(
        t.halted.is_none() && t.peak_friction > 0.0 && t.valid,
        "{t:?}"
    );

    let (tm, ct) = csv(&r);
    assert!(tm
        .lines()
        .next()
        .unwrap()
        .ends_with(",halted,peak_friction,valid"));
    assert!(tm
        .lines()
        .nth(1)
        .unwrap()
        .ends_with(&format!(",{},1", t.peak_friction)));
    assert!(ct
        .lines()
        .next()
        .unwrap()
        .ends_with(",friction_needed,fell,slipped,valid"));
    let walk_row = ct
        .lines()
        .find(|l| l.contains(",walk,") && l.contains(",7,"))
        .unwrap();
    assert!(walk_row.ends_with(",0,0,0"), "{walk_row}");

    // The threshold is the sweep's: below the trot's need, the trot row is invalid too.
    let strict = format!("friction_threshold = 0.001\n{VALIDITY}");
    let r = run(&Sweep::from_toml_str(&strict).unwrap(), 2, || {}).unwrap();
    assert!(!cost(&r, "trot", 3.0).valid);
    assert!(!r.transitions[0].1.valid);
    assert_eq!(cost(&r, "trot", 3.0).friction_needed, trot3.friction_needed);
}

#[test]
fn with_a_friction_coefficient_the_rows_that_exceed_it_slip() {
    let text = VALIDITY.replace(
        "[transition_map]",
        "[base.body]\nfriction = 0.5\n[transition_map]",
    );
    let r = run(&Sweep::from_toml_str(&text).unwrap(), 2, || {}).unwrap();
    let walk7 = cost(&r, "walk", 7.0);
    assert!(walk7.slipped && !walk7.fell && !walk7.valid, "{walk7:?}");
    assert!(
        walk7.friction_needed > 0.5,
        "the slipping step's ratio: {walk7:?}"
    );
    assert!(walk7.measured_per_m.is_nan() && walk7.mean_speed.is_nan());
    let trot3 = cost(&r, "trot", 3.0);
    assert!(!trot3.slipped && trot3.valid, "{trot3:?}");
    let (_, ct) = csv(&r);
    let walk_row = ct
        .lines()
        .find(|l| l.contains(",walk,") && l.contains(",7,"))
        .unwrap();
    assert!(walk_row.ends_with(",0,1,0"), "{walk_row}");
}

#[test]
fn a_friction_threshold_must_be_positive_and_finite() {
    for bad in ["0.0", "-1.0", "nan", "inf"] {
        let e =
            Sweep::from_toml_str(&format!("friction_threshold = {bad}\n{VALIDITY}")).unwrap_err();
        assert!(e.to_string().contains("friction_threshold"), "{bad}: {e}");
    }
}

#[test]
fn results_with_nan_ship_as_json_and_back() {
    // v_max = 4 m/s: the trot never switches to the gallop (up and down speeds NaN); with
    // friction 0.5 the walk at 7 m/s slips (its energies NaN). serde_json writes NaN as
    // null, and a task result or a shard read back must say NaN again.
    let text = VALIDITY.replace(
        "[transition_map]",
        "[base.body]\nfriction = 0.5\n[transition_map]",
    );
    let sweep = Sweep::from_toml_str(&text).unwrap();
    let serial = run(&sweep, 1, || {}).unwrap();
    assert!(serial.transitions[0].1.rungs[1].up_speed.is_nan());
    assert!(cost(&serial, "walk", 7.0).measured_per_m.is_nan());
    let shipped: Vec<TaskResult> = sweep
        .tasks()
        .into_iter()
        .map(|t| TaskResult::from_json_str(&run_task(&sweep, t).unwrap().to_json_string()).unwrap())
        .collect();
    assert_eq!(
        csv(&SweepResult::assemble(&sweep, shipped).unwrap()),
        csv(&serial)
    );
    let shard = quadgait_sweep::ShardResults::run(&sweep, 0, 1, 1, || {}).unwrap();
    let back = quadgait_sweep::ShardResults::from_json_str(&shard.to_json_string()).unwrap();
    assert_eq!(
        csv(&quadgait_sweep::ShardResults::merge(vec![back]).unwrap()),
        csv(&serial)
    );
}

#[test]
fn a_sweep_over_presets_switches_each_animal_at_the_horses_froude_numbers() {
    // The grid varies the animal; [base] keys go on top of each preset. Under dynamic
    // similarity the closed-form switch speeds scale with sqrt(Y_d), so every animal
    // switches walk -> trot at the horse's Froude number x_up^2 v0^2 / (g Y_d).
    let text = r#"
name = "animals"
[base.switching]
ratio = 1.3
[grid]
"preset" = ["horse", "dog", "pony"]
[transition_map]
v_min = 0.3
v_max = 4.0
ramp_time = 20.0
hold = 1.0
"#;
    let sweep = Sweep::from_toml_str(text).unwrap();
    assert_eq!(sweep.num_points(), 3);
    let r = run(&sweep, 2, || {}).unwrap();
    let x = x_up(1.3);
    for (point, t) in &r.transitions {
        let p = sweep.point(*point).unwrap();
        let name = p.values[0].1.as_str().unwrap().to_string();
        let preset = quadgait_scenario::preset_params(&name).unwrap();
        assert_eq!(p.params.switching.ratio, 1.3, "{name}: the base key on top");
        assert_eq!(
            p.params.body.mass, preset.body.mass,
            "{name}: the preset below"
        );
        let (h, g) = (preset.control.height, preset.body.gravity);
        let rung = &t.rungs[0];
        // Closed form: v0(walk) = sqrt(K2 / K1) / rho with K1 = 4 b / Y_d^2, rho = 3.
        let k1 = 4.0 * preset.energy.viscosity / (h * h);
        let v0 = (preset.energy.basal / k1).sqrt() / 3.0;
        assert!((rung.predicted_up / (x * v0) - 1.0).abs() < 1e-12, "{name}");
        let froude = |v: f64| v * v / (g * h);
        let horse_froude = (x * 1.0f64).powi(2) / (9.81 * 1.2);
        assert!(
            (froude(rung.predicted_up) / horse_froude - 1.0).abs() < 1e-9,
            "{name}"
        );
        assert!(
            (froude(rung.up_speed) / horse_froude - 1.0).abs() < 2e-3,
            "{name}: {rung:?}"
        );
    }
    let (tm, _) = csv(&r);
    assert!(
        tm.lines().nth(1).unwrap().starts_with("0,horse,walk,trot,"),
        "{tm}"
    );
    assert!(tm.contains("\n1,dog,walk,trot,"), "{tm}");

    // Shipped as JSON (to another process), the sweep and its points are the same.
    let back = Sweep::from_json_str(&sweep.to_json_string()).unwrap();
    assert_eq!(back, sweep);
    assert_eq!(
        back.point(1).unwrap().params,
        sweep.point(1).unwrap().params
    );
}

#[test]
fn a_sweep_of_one_preset_puts_its_base_on_top_and_unknown_names_are_refused() {
    let text = "name = \"dog\"\npreset = \"dog\"\n[base.body]\nmass = 30.0\n[cost_table]\nspeeds = [1.0]\nduration = 2.0\nmeasure = 1.0\n";
    let s = Sweep::from_toml_str(text).unwrap();
    let dog = quadgait_scenario::preset_params("dog").unwrap();
    assert_eq!(s.base.body.mass, 30.0);
    assert_eq!(s.base.control.height, dog.control.height);
    assert_eq!(s.base.cpg, dog.cpg);
    let json = Sweep::from_json_str(&s.to_json_string()).unwrap();
    assert_eq!(json, s);

    let e = Sweep::from_toml_str(&text.replace("\"dog\"\n[base", "\"cat\"\n[base")).unwrap_err();
    assert!(
        e.to_string()
            .contains("unknown preset \"cat\"; known: chipmunk, dog, horse, pony"),
        "{e}"
    );
    let grid = "name = \"g\"\n[grid]\n\"preset\" = [\"dog\", \"cat\"]\n[cost_table]\nspeeds = [1.0]\nduration = 2.0\nmeasure = 1.0\n";
    let e = Sweep::from_toml_str(grid).unwrap_err();
    assert!(e.to_string().contains("unknown preset \"cat\""), "{e}");
    let e = Sweep::from_toml_str(&grid.replace("[\"dog\", \"cat\"]", "[1.0]")).unwrap_err();
    assert!(
        e.to_string().contains("grid.preset must list preset names"),
        "{e}"
    );
}

#[test]
fn a_preset_sweep_from_a_parsed_value_and_a_fallen_row_read_as_documented() {
    // Python's dicts arrive as parsed TOML values: the preset grid works there too.
    let text = "name = \"v\"\n[base.switching]\nratio = 1.3\n[grid]\n\"preset\" = [\"dog\"]\n[cost_table]\nspeeds = [1.0]\nduration = 2.0\nmeasure = 1.0\ngaits = [\"walk\"]\n";
    let value = toml::Value::Table(toml::from_str(text).unwrap());
    let s = Sweep::from_toml_value(value).unwrap();
    assert_eq!(s, Sweep::from_toml_str(text).unwrap());
    let p = s.point(0).unwrap().params;
    assert_eq!(
        p.body.mass,
        quadgait_scenario::preset_params("dog").unwrap().body.mass
    );
    assert_eq!(p.switching.ratio, 1.3);
    // A JSON sweep whose base_as_written is null reads its `base` as written: here the
    // full resolved horse base, every key of which goes on top of the dog.
    let mut doc: serde_json::Value = serde_json::from_str(&s.to_json_string()).unwrap();
    doc["base_as_written"] = serde_json::Value::Null;
    let back = Sweep::from_json_str(&doc.to_string()).unwrap();
    assert_eq!(back.point(0).unwrap().params.body.mass, 500.0);
    assert_eq!(back.point(0).unwrap().params.switching.ratio, 1.3);

    // Without ankle torque the bound cannot hold its pitch and falls: a fallen row reports
    // NaN for the friction it needed, as for every measured value.
    let fall = "name = \"f\"\n[base.control]\nankle_torque = false\n[cost_table]\nspeeds = [3.0]\nduration = 8.0\nmeasure = 1.0\ngaits = [\"gallop\"]\n";
    let r = run(&Sweep::from_toml_str(fall).unwrap(), 1, || {}).unwrap();
    let c = &r.costs[0].1;
    assert!(c.fell && !c.slipped && !c.valid, "{c:?}");
    assert!(
        c.friction_needed.is_nan() && c.measured_per_m.is_nan(),
        "{c:?}"
    );
}

/// The 1-based line of `text` that holds `needle` (once).
fn line_of(text: &str, needle: &str) -> usize {
    let found: Vec<usize> = text
        .lines()
        .enumerate()
        .filter(|(_, l)| l.contains(needle))
        .map(|(i, _)| i + 1)
        .collect();
    assert_eq!(found.len(), 1, "{needle:?} in {text}");
    found[0]
}

/// The error of a TOML sweep that should be refused, with its line.
fn refused(text: &str) -> (quadgait_sweep::SweepError, Option<usize>) {
    let e = Sweep::from_toml_str(text).unwrap_err();
    let line = match &e {
        quadgait_sweep::SweepError::Invalid { line, .. } => *line,
        other => panic!("not a validation error: {other:?}"),
    };
    (e, line)
}

#[test]
fn a_bad_value_or_key_of_a_sweep_file_is_reported_at_its_line() {
    // (text with the bad line, that line, the key the error names, words of the message)
    let cases = [
        (
            SMALL.replace("ramp_time = 25.0", "ramp_time = -1.0"),
            "ramp_time = -1.0",
            "transition_map.ramp_time",
            "-1",
        ),
        (
            SMALL.replace("hold = 2.0", "hold = 2.0\npeak = -1"),
            "peak = -1",
            "transition_map.peak",
            "peak",
        ),
        (
            SMALL.replace("[1.2, 1.3]", "\"high\""),
            "\"switching.ratio\" = \"high\"",
            "grid.switching.ratio",
            "high",
        ),
        (
            SMALL.replace("[1.2, 1.3]", "[1.2, -1.3]"),
            "\"switching.ratio\" = [1.2, -1.3]",
            "grid.switching.ratio",
            "-1.3",
        ),
        (
            format!("{SMALL}[base.body]\nmass = -3.0\n"),
            "mass = -3.0",
            "base.body.mass",
            "-3",
        ),
        (
            SMALL.replace(
                "measure = 2.0",
                "measure = 2.0\ngaits = [\"walk\", \"pace\"]",
            ),
            "gaits = [\"walk\", \"pace\"]",
            "cost_table.gaits[1]",
            "pace",
        ),
        (
            SMALL.replace("[1.0, 3.0, 9.0]", "[1.0, 3.0, -9.0]"),
            "speeds = [1.0, 3.0, -9.0]",
            "cost_table.speeds[2]",
            "-9",
        ),
        (
            SMALL.replace("name = \"small\"", "name = \"a/b\""),
            "name = \"a/b\"",
            "name",
            "a/b",
        ),
    ];
    for (text, bad, key, value) in &cases {
        let (e, line) = refused(text);
        let msg = e.to_string();
        assert_eq!(line, Some(line_of(text, bad)), "{bad}: {msg}");
        assert!(
            msg.starts_with(&format!("{}: ", line_of(text, bad))),
            "{msg}"
        );
        assert_eq!(e.key(), Some(*key), "{msg}");
        assert!(msg.contains(value), "{bad}: {msg} does not show {value}");
    }
}

#[test]
fn a_sweep_file_error_starts_with_the_file_and_the_line() {
    let dir = std::env::temp_dir().join(format!("quadgait-sweep-line-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    let text = format!("{SMALL}[base.body]\nmass = -3.0\n");
    std::fs::write(&path, &text).unwrap();
    let e = Sweep::from_path(&path).unwrap_err();
    std::fs::remove_dir_all(&dir).unwrap();
    let msg = e.to_string();
    let start = format!("{}:{}: ", path.display(), line_of(&text, "mass = -3.0"));
    assert!(msg.starts_with(&start), "{msg}");
    assert!(msg.contains("body.mass"), "{msg}");
}

#[test]
fn a_default_value_has_the_line_of_the_nearest_key_written_and_a_parsed_value_none() {
    // v_max is the default (12), below the v_min written: the line of [transition_map].
    let text = SMALL.replace("v_min = 0.5\nv_max = 11.0\n", "v_min = 20.0\n");
    let (e, line) = refused(&text);
    let msg = e.to_string();
    assert_eq!(e.key(), Some("transition_map.v_max"), "{msg}");
    assert_eq!(line, Some(line_of(&text, "[transition_map]")), "{msg}");
    assert!(msg.contains("20") && msg.contains("12"), "{msg}");
    // A parsed value (Python's dicts) has no text, so no line.
    let value = toml::from_str(&SMALL.replace("hold = 2.0", "hold = -2.0")).unwrap();
    let e = Sweep::from_toml_value(value).unwrap_err();
    assert!(
        matches!(e, quadgait_sweep::SweepError::Invalid { line: None, .. }),
        "{e}"
    );
}
