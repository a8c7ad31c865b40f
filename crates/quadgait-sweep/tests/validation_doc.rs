//! VALIDATION.md's table of the animal presets' transitions and walking friction is the
//! sweep `sweeps/animals.toml` run here. Both files are the repository's, outside this
//! crate: the file is left out of the crates.io package (`exclude` in Cargo.toml).

use quadgait_sweep::{run, Sweep};

#[test]
fn validation_md_reports_the_animals_sweep_and_their_walking_friction() {
    let doc = include_str!("../../../VALIDATION.md");
    let sweep = Sweep::from_toml_str(include_str!("../sweeps/animals.toml")).unwrap();
    let r = run(&sweep, 2, || {}).unwrap();
    for (point, t) in &r.transitions {
        let name = sweep.point(*point).unwrap().values[0]
            .1
            .as_str()
            .unwrap()
            .to_string();
        let row = doc
            .lines()
            .find(|l| l.starts_with(&format!("| {name}, ")))
            .unwrap_or_else(|| panic!("VALIDATION.md has no row for {name}"));
        for rung in &t.rungs {
            for v in [rung.up_speed, rung.down_speed, rung.predicted_up] {
                assert!(
                    row.contains(&format!("{v:.3}")),
                    "{name}: {v:.3} not in {row}"
                );
            }
        }
        // Valid for the two horses; the small animals need friction above 1.
        assert_eq!(t.valid, name == "horse" || name == "pony", "{name}: {t:?}");
    }
    // Steady walk at each animal's own v0, 20 s, switching off: the friction it needs.
    for (name, shown) in [
        ("horse", "0.082"),
        ("pony", "0.60"),
        ("dog", "1.48"),
        ("chipmunk", "8.8"),
    ] {
        let mut p = quadgait_scenario::preset_params(name).unwrap();
        p.switching.enabled = false;
        let v0 = quadgait_core::Model::new(p.clone())
            .unwrap()
            .optimal_speed(quadgait_core::GaitIndex::new(0).unwrap());
        let mut sim = quadgait_core::Simulator::new(p, "walk", v0).unwrap();
        let mut peak = 0.0f64;
        let halt = sim
            .run_for(
                20.0,
                |_| v0,
                |_, r| {
                    for l in &r.diagnostics.legs {
                        peak = peak.max(l.friction_ratio);
                    }
                },
            )
            .unwrap();
        assert!(halt.is_none(), "{name}");
        let digits = shown.len() - shown.find('.').unwrap() - 1;
        assert_eq!(format!("{peak:.digits$}"), shown, "{name}: {peak}");
        assert!(doc.contains(shown), "VALIDATION.md lacks {shown}");
    }
}
