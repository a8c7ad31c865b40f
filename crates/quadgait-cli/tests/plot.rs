//! `quadgait plot RUN_DIR`: the figures of any run, in the project's one palette; a long
//! run gets one zoomed figure per switch; a folder that is not a run is refused and
//! nothing is written.

mod common;
use common::{listing, quadgait, temp, text};

use std::fs;

/// A palette colour as plotters writes it into an SVG: `#RRGGBB`.
fn svg_color(c: quadgait_figures::palette::Rgb) -> String {
    quadgait_figures::palette::hex(c).to_uppercase()
}

#[test]
fn plot_draws_speed_hips_footfalls_energy_and_each_switch_of_a_long_run() {
    let cwd = temp("ramp");
    assert!(quadgait(&cwd, &["run"]).status.success());
    let out = quadgait(&cwd, &["plot", "out/default-ramp"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let dir = cwd.join("out/default-ramp-plots");
    assert_eq!(
        listing(&dir),
        [
            "energy.svg",
            "footfall.svg",
            "hip_angles.svg",
            "speed.svg",
            "switch_1_walk_to_trot.svg",
            "switch_2_trot_to_gallop.svg",
            "switch_3_gallop_to_trot.svg",
            "switch_4_trot_to_walk.svg",
        ]
    );
    assert!(
        text(&out.stdout).ends_with("8 figures of out/default-ramp in out/default-ramp-plots\n")
    );
    for f in listing(&dir) {
        let svg = fs::read_to_string(dir.join(&f)).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{f}"
        );
        // The three gaits of the ramp, each in its palette colour (the bands).
        if !f.starts_with("switch") {
            for c in &quadgait_figures::palette::GAIT_COLORS[..3] {
                let c = svg_color(*c);
                assert!(svg.contains(&c), "{f}: no {c}");
            }
        }
    }
    // Each switch in the speed figure, at the speeds summary.json records.
    let summary: serde_json::Value = serde_json::from_str(
        &fs::read_to_string(cwd.join("out/default-ramp/summary.json")).unwrap(),
    )
    .unwrap();
    let speed = fs::read_to_string(dir.join("speed.svg")).unwrap();
    for s in summary["switches"].as_array().unwrap() {
        let label = format!(
            "at t = {:.3} s, v = {:.3} m/s (predicted {:.3})",
            s["time"].as_f64().unwrap(),
            s["speed"].as_f64().unwrap(),
            s["predicted_speed"].as_f64().unwrap()
        );
        assert!(speed.contains(&label), "{label}");
    }
    // The four legs in their colours in the hip angles.
    let hips = fs::read_to_string(dir.join("hip_angles.svg")).unwrap();
    for c in quadgait_figures::palette::LEG_COLORS {
        let c = svg_color(c);
        assert!(hips.contains(&c), "{c}");
    }

    // A short run: no zoomed figures. A folder that is not a run: nothing written.
    fs::write(
        cwd.join("short.toml"),
        "name = \"short\"\nduration = 4.0\n[speed]\nprofile = \"steps\"\ninitial = 1.0\nsteps = [{ time = 1.0, speed = 3.0 }]\n",
    )
    .unwrap();
    assert!(quadgait(&cwd, &["run", "short.toml", "-o", "s"])
        .status
        .success());
    let out = quadgait(&cwd, &["plot", "s", "-o", "figs"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(
        listing(&cwd.join("figs")),
        ["energy.svg", "footfall.svg", "hip_angles.svg", "speed.svg"]
    );
    fs::create_dir_all(cwd.join("empty")).unwrap();
    let out = quadgait(&cwd, &["plot", "empty"]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.starts_with("error: empty: not a run folder: no summary.json")
            && err.lines().count() == 1,
        "{err}"
    );
    assert!(!cwd.join("empty-plots").exists());
    fs::remove_dir_all(&cwd).unwrap();
}
