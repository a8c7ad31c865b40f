//! `quadgait run --preset`, `quadgait presets` and a scenario's `preset` key, end to end.
//! Expected values come from the preset rule (docs/MODEL.md section 10) and the sources'
//! masses and leg lengths, never from the program.

mod common;
use common::{quadgait, summary, temp, text};

use std::fs;
use std::path::Path;

const SCENARIO: &str = "name = \"step\"\nduration = 4.0\n[initial]\ngait = \"walk\"\n[body]\nmass = 25.0\n[speed]\nprofile = \"steps\"\ninitial = 0.6455\nsteps = [{ time = 2.0, speed = 1.9365 }]\n";

#[test]
fn run_preset_with_a_scenario_puts_the_files_keys_on_top_and_writes_what_was_used() {
    let d = temp("file");
    fs::write(d.join("step.toml"), SCENARIO).unwrap();
    let o = quadgait(&d, &["run", "--preset", "dog", "step.toml", "-o", "out"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let s = summary(&d.join("out"));
    let sc = &s["scenario"];
    assert_eq!(sc["preset"], "dog");
    // The file's key wins; the rest is the dog's (Herr et al. 2002: Y_d = 0.50 m).
    assert_eq!(sc["body"]["mass"], 25.0);
    assert_eq!(sc["control"]["height"], 0.5);
    // K_Y = 5e4 M / L with the dog's own mass (the rule), not the file's.
    let (m, l) = (23.9 / 500.0, 0.5 / 1.2);
    let k_y = sc["control"]["k_y"].as_f64().unwrap();
    assert!((k_y / (5e4 * m / l) - 1.0).abs() < 1e-12, "{k_y}");
    // scenario.toml repeats the run: it names the preset and holds every value used.
    let written = fs::read_to_string(d.join("out/scenario.toml")).unwrap();
    assert!(written.contains("preset = \"dog\""), "{written}");
    let again = quadgait(&d, &["run", "out/scenario.toml", "-o", "again"]);
    assert!(again.status.success(), "{}", text(&again.stderr));
    assert_eq!(
        fs::read(d.join("out/trace.csv")).unwrap(),
        fs::read(d.join("again/trace.csv")).unwrap()
    );
    // The same preset in the file and on the command line is fine; another is an error
    // naming the key and its line.
    fs::write(
        d.join("pony.toml"),
        format!("preset = \"pony\"\n{SCENARIO}"),
    )
    .unwrap();
    let o = quadgait(&d, &["run", "--preset", "pony", "pony.toml", "-o", "p"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let o = quadgait(&d, &["run", "--preset", "dog", "pony.toml", "-o", "q"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        text(&o.stderr).trim(),
        "error: pony.toml:1:10: the scenario's preset \"pony\" differs from the preset asked for, \"dog\" (remove one)"
    );
    let _ = fs::remove_dir_all(&d);
}

#[test]
fn run_preset_without_a_file_runs_the_scaled_ramp_and_an_unknown_name_lists_the_known() {
    let d = temp("ramp");
    let o = quadgait(&d, &["run", "--preset", "chipmunk"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let s = summary(&d.join("out/default-ramp-chipmunk"));
    let to: Vec<&str> = s["switches"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["to_name"].as_str().unwrap())
        .collect();
    assert_eq!(to, ["trot", "gallop", "trot", "walk"]);
    assert_eq!(s["scenario"]["body"]["mass"], 0.115);

    let o = quadgait(&d, &["run", "--preset", "cat"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        text(&o.stderr).trim(),
        "error: --preset: unknown preset \"cat\"; known: chipmunk, dog, horse, pony"
    );
    fs::write(d.join("cat.toml"), format!("preset = \"cat\"\n{SCENARIO}")).unwrap();
    let o = quadgait(&d, &["check", "cat.toml"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        text(&o.stderr).trim(),
        "error: cat.toml:1:10: unknown preset \"cat\"; known: chipmunk, dog, horse, pony"
    );
    let _ = fs::remove_dir_all(&d);
}

#[test]
fn presets_lists_every_preset_with_its_source_values() {
    let o = quadgait(Path::new("."), &["presets"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    for (name, mass, height) in [
        ("horse", "500", "1.2"),
        ("pony", "134", "0.75"),
        ("dog", "23.9", "0.5"),
        ("chipmunk", "0.115", "0.048"),
    ] {
        let line = out
            .lines()
            .find(|l| l.starts_with(name))
            .unwrap_or_else(|| panic!("{name} in {out}"));
        let cols: Vec<&str> = line.split_whitespace().collect();
        assert_eq!((cols[1], cols[2]), (mass, height), "{line}");
        // v0 of the trot: 3 m/s x sqrt(L).
        let v0: f64 = cols[4].parse().unwrap();
        let want = 3.0 * (height.parse::<f64>().unwrap() / 1.2).sqrt();
        assert!((v0 - want).abs() < 1e-4, "{line}");
    }
}
