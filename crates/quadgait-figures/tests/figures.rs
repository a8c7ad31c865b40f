//! Tests of the figures: the files, and the data behind them against the paper's closed
//! forms (computed here from the default parameter values, not from the crate's code).

use quadgait_core::{Model, Params, LEG_NAMES, NUM_LEGS};
use quadgait_figures::{data, runs, FigureError};
use std::path::PathBuf;

/// A fresh empty directory under the system temp dir.
fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "quadgait-figures-{tag}-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn model() -> Model {
    Model::new(Params::default()).unwrap()
}

// Independent truth from docs/MODEL.md section 10: b = 60, K2 = 1500, Y_d = 1.2, T_sw = 0.35,
// ratio 1.2, so K1 = 4 b / Y_d^2 = 166.67, sqrt(K2/K1) = 3 m/s, E_min = 1000 J/m.
const B: f64 = 60.0;
const K2: f64 = 1500.0;
const YD: f64 = 1.2;
const TSW: f64 = 0.35;
const RATIO: f64 = 1.2;
const BETAS: [f64; 3] = [0.75, 0.5, 0.25];

fn k1() -> f64 {
    4.0 * B / (YD * YD)
}
fn rho(beta: f64) -> f64 {
    beta / (1.0 - beta)
}
fn v0(beta: f64) -> f64 {
    (K2 / k1()).sqrt() / rho(beta)
}
/// x_h with x + 1/x = 2 ratio.
fn x_up() -> f64 {
    RATIO + (RATIO * RATIO - 1.0).sqrt()
}

/// Which axis labels each file must show.
fn expected_labels(file: &str) -> Vec<&'static str> {
    use quadgait_figures::*;
    match file {
        "fig03_energy_speed.svg" => vec![SPEED, ENERGY, "Fig. 3"],
        "fig04_equal_energy.svg" => vec![SPEED, ENERGY, GAIT, "Fig. 4"],
        "fig05_amplitude_speed.svg" => vec![SPEED, AMPLITUDE, "Fig. 5"],
        "fig06_energy_amplitude.svg" => vec![AMPLITUDE, ENERGY, "Fig. 6"],
        "fig08_potential.svg" => vec![D1, D2, POTENTIAL, "Fig. 8"],
        "fig09_hip_angles_steady.svg" => vec![TIME, HIP, "Fig. 9", "LF", "RH"],
        f if f.starts_with("fig1") => vec![TIME, SPEED, HIP, "Fig. 1"],
        f if f.starts_with("footfall_") => vec![TIME, LEG, "Footfall", "LF", "RH"],
        _ => panic!("unexpected file {file}"),
    }
}

#[test]
fn write_all_writes_every_figure_as_valid_svg() {
    let dir = temp_dir("all");
    let paths = quadgait_figures::write_all(&dir).unwrap();
    let names = quadgait_figures::file_names().unwrap();
    assert_eq!(paths.len(), names.len());
    assert_eq!(names.len(), 17);
    for fig in [3, 4, 5, 6, 8, 9, 10, 11, 12, 13] {
        assert!(
            names
                .iter()
                .any(|n| n.starts_with(&format!("fig{fig:02}_"))),
            "no file for Fig. {fig}"
        );
    }
    for g in ["walk", "trot", "gallop"] {
        assert!(names.contains(&format!("footfall_{g}.svg")));
    }
    for (p, n) in paths.iter().zip(&names) {
        assert_eq!(p, &dir.join(n));
        let s = std::fs::read_to_string(p).unwrap();
        assert!(s.len() > 1000, "{n} is nearly empty");
        let head = s.trim_start();
        assert!(head.starts_with("<svg") || head.starts_with("<?xml"), "{n}");
        assert!(s.trim_end().ends_with("</svg>"), "{n} is cut");
        assert_eq!(
            s.matches("<text").count(),
            s.matches("</text>").count(),
            "{n}: unbalanced text elements"
        );
        for label in expected_labels(n) {
            assert!(s.contains(label), "{n} lacks the text {label:?}");
        }
    }
    // No temporary file left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(leftovers.is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn output_is_deterministic() {
    let a = quadgait_figures::render_all(&Params::default()).unwrap();
    let b = quadgait_figures::render_all(&Params::default()).unwrap();
    assert_eq!(a, b);
}

#[test]
fn unwritable_directory_is_an_error_not_a_panic() {
    let dir = temp_dir("unwritable");
    let file = dir.join("a-file");
    std::fs::write(&file, b"x").unwrap();
    // A directory below a regular file cannot be created (even by root).
    let err = quadgait_figures::write_all(&file.join("figs")).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, FigureError::Io { .. }), "{msg}");
    assert!(msg.contains("a-file") && !msg.contains('\n'), "{msg}");
    // The String conversion the CLI may use.
    let s: String = err.into();
    assert!(s.starts_with("cannot create directory"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_falling_simulation_is_reported() {
    // Light vertical damping makes the trunk bounce to the ground (MODEL.md section 10).
    let mut p = Params::default();
    p.control.k_y = 2.0e3;
    p.control.b_y = 10.0;
    let dir = temp_dir("halt");
    let err = quadgait_figures::write_all_with(&dir.join("out"), &p).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, FigureError::Halted { .. }), "{msg}");
    assert!(msg.contains("halted") && msg.contains("fall"), "{msg}");
    // Nothing written when a figure fails.
    assert!(!dir.join("out").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn invalid_parameters_and_a_missing_gait_are_errors() {
    let mut p = Params::default();
    p.body.mass = -3.0;
    let msg = quadgait_figures::render_all(&p).unwrap_err().to_string();
    assert!(msg.contains("body.mass") && msg.contains("-3"), "{msg}");

    let p = Params {
        gaits: quadgait_core::GaitLadder::from_gaits(&[
            quadgait_core::Gait::new("walk", 0.75),
            quadgait_core::Gait::new("trot", 0.5),
            quadgait_core::Gait::new("bound", 0.25),
        ])
        .unwrap(),
        ..Params::default()
    };
    let msg = quadgait_figures::render_all(&p).unwrap_err().to_string();
    assert!(msg.contains("\"gallop\""), "{msg}");
}

#[test]
fn fig3_minima_at_v0_with_equal_least_energy() {
    let d = data::energy_speed(&model(), 12.0, 2400);
    let dv = 12.0 / 2400.0;
    let e_min = 2.0 * (k1() * K2).sqrt();
    assert!((e_min - 1000.0).abs() < 1e-9);
    for (k, beta) in BETAS.iter().enumerate() {
        let c = &d.curves[k];
        assert_eq!(c.beta, *beta);
        let (v_arg, e) = c
            .points
            .iter()
            .copied()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(
            (v_arg - v0(*beta)).abs() <= dv,
            "{}: argmin {v_arg}",
            c.name
        );
        assert!(e >= e_min - 1e-9 && e < e_min * 1.001);
        assert!((d.minima[k].0 - [1.0, 3.0, 9.0][k]).abs() < 1e-12);
        assert!((d.minima[k].1 - e_min).abs() < 1e-9);
        // Eq (1) at a few points, written out.
        for &(v, e) in c.points.iter().step_by(97) {
            let r = rho(*beta);
            let want = k1() * r * v + K2 / (r * v);
            assert!((e - want).abs() < 1e-9 * want);
        }
    }
    assert!((d.switch_energy - RATIO * e_min).abs() < 1e-9);
}

#[test]
fn fig4_crossings_and_switch_speeds() {
    let d = data::equal_energy(&model(), 12.0, 100);
    assert_eq!(d.crossings.len(), 2);
    for (c, (a, b)) in d.crossings.iter().zip([(0.75, 0.5), (0.5, 0.25)]) {
        // Closed form sqrt(v0_a v0_b), and both curves really are equal there.
        assert!((c.speed - (v0(a) * v0(b)).sqrt()).abs() < 1e-12);
        let e = |beta: f64| k1() * rho(beta) * c.speed + K2 / (rho(beta) * c.speed);
        assert!((e(a) - e(b)).abs() < 1e-9 && (c.energy - e(a)).abs() < 1e-9);
        // They cross below E_sw: the chatter bound 2/sqrt(3) < 1.2.
        assert!((c.energy / 1000.0 - 2.0 / 3f64.sqrt()).abs() < 1e-9);
    }
    assert!((d.crossings[0].speed - 3f64.sqrt()).abs() < 1e-12);
    let x = x_up();
    assert!((x - 1.863_324_958).abs() < 1e-8);
    for (k, b) in d.bands.iter().enumerate() {
        assert!((b.up_speed - x * v0(BETAS[k])).abs() < 1e-9);
        assert!((b.down_speed - v0(BETAS[k]) / x).abs() < 1e-9);
        // E(up) = E(down) = E_sw.
        let e = |v: f64| k1() * rho(BETAS[k]) * v + K2 / (rho(BETAS[k]) * v);
        assert!((e(b.up_speed) - 1200.0).abs() < 1e-6);
        assert!((e(b.down_speed) - 1200.0).abs() < 1e-6);
    }
    assert!(!d.bands[0].has_slower && d.bands[0].has_faster);
    assert!(d.bands[2].has_slower && !d.bands[2].has_faster);
}

#[test]
fn fig5_amplitude_curves_and_theta0_at_every_v0() {
    let d = data::amplitude_speed(&model(), 12.0, 601);
    let theta0 = (TSW / (2.0 * YD) * (K2 / k1()).sqrt()).atan().to_degrees();
    assert!((d.optimal_amplitude_deg - theta0).abs() < 1e-9);
    for (k, beta) in BETAS.iter().enumerate() {
        let (v, t) = d.optimal_points[k];
        assert!((v - v0(*beta)).abs() < 1e-12 && (t - theta0).abs() < 1e-9);
        let c = &d.curves[k];
        assert_eq!(c.points[0], (0.0, 0.0));
        for w in c.points.windows(2) {
            assert!(w[1].1 > w[0].1, "Theta rises with speed");
        }
        // Eq (15): v = (1 - beta)/beta 2 Y_d / T_sw tan(Theta).
        for &(v, t) in c.points.iter().skip(1).step_by(50) {
            let back = (1.0 - beta) / beta * 2.0 * YD / TSW * t.to_radians().tan();
            assert!((back - v).abs() < 1e-9 * v.max(1.0));
        }
    }
}

#[test]
fn fig6_minimum_at_theta0_and_gaits_on_one_curve() {
    let d = data::energy_amplitude(&model(), 60.0, 6000, 20);
    let theta0 = (TSW / (2.0 * YD) * 3.0).atan().to_degrees();
    let (t_arg, e) = d
        .curve
        .iter()
        .copied()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert!(
        (t_arg - theta0).abs() <= 60.0 / 6000.0,
        "argmin {t_arg} vs {theta0}"
    );
    assert!((e - 1000.0).abs() < 0.01);
    assert!((d.minimum.0 - theta0).abs() < 1e-9 && (d.minimum.1 - 1000.0).abs() < 1e-9);
    // Eq (16) = eq (1) with eq (15): every gait's point is on the beta-free curve.
    let e16 = |t: f64| {
        let s = 2.0 * YD * t.to_radians().tan() / TSW;
        k1() * s + K2 / s
    };
    for g in &d.gait_points {
        assert_eq!(g.points.len(), 20);
        for &(t, e) in &g.points {
            assert!((e - e16(t)).abs() < 1e-7 * e, "{} at {t} deg", g.name);
        }
    }
    // Switch amplitudes: E(Theta) = E_sw.
    let (lo, hi) = d.switch_amplitudes_deg;
    assert!((e16(lo) - 1200.0).abs() < 1e-6 && (e16(hi) - 1200.0).abs() < 1e-6);
    assert!(lo < theta0 && theta0 < hi);
}

#[test]
fn fig8_potential_minima() {
    let d = data::potential_slices(&model(), 721);
    let pi = std::f64::consts::PI;
    // D1 = pi for beta > beta0 = 0.375, 0 below; D2 = 2 pi beta.
    let want = [(1.0, 1.5), (1.0, 1.0), (0.0, 0.5)];
    for (s, (d1, d2)) in d.iter().zip(want) {
        let argmin = |pts: &[(f64, f64)]| {
            pts.iter()
                .copied()
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap()
                .0
        };
        let a1 = argmin(&s.d1);
        let a2 = argmin(&s.d2);
        // 0 and 2 (units of pi) are the same phase.
        let near = |a: f64, b: f64| ((a - b).abs()).min(2.0 - (a - b).abs()) < 2.0 / 720.0 + 1e-9;
        assert!(near(a1, d1), "{}: D1 argmin {a1} pi", s.name);
        assert!(near(a2, d2), "{}: D2 argmin {a2} pi", s.name);
        assert!((s.minimum.0 - d1 * pi).abs() < 1e-12 && (s.minimum.1 - d2 * pi).abs() < 1e-12);
        // The minimum value: -|sin((beta - beta0) pi)| - 1.
        let m = -((s.beta - 0.375) * pi).sin().abs() - 1.0;
        assert!((s.minimum_value - m).abs() < 1e-12);
    }
}

#[test]
fn fig9_steady_runs_hold_their_duty_factor_and_amplitude() {
    let p = Params::default();
    let theta0 = (TSW / (2.0 * YD) * 3.0).atan().to_degrees();
    let steady = runs::paper_runs().unwrap().steady;
    assert_eq!(steady.len(), BETAS.len());
    for (spec, beta) in steady.iter().zip(BETAS) {
        let tr = runs::steady(&p, spec).unwrap();
        let period = TSW / (1.0 - beta);
        assert!((tr.window_end - tr.window_start - 3.0 * period).abs() < 1e-9);
        assert!(tr.switches.is_empty());
        for leg in 0..NUM_LEGS {
            let f = tr.stance_fraction(leg, tr.window_start, tr.window_end);
            // The schedule gives the duty factor exactly (measured within 3e-16).
            assert!(
                (f - beta).abs() < 1e-9,
                "{} {}: stance {f}",
                spec.gait,
                LEG_NAMES[leg]
            );
            // Largest hip angle over the window: the stance amplitude at lift-off, near
            // Theta0 since the paper's speeds are the v0 (the bound sags in flight, so
            // its amplitude is looser).
            let max = tr
                .time
                .iter()
                .zip(&tr.theta_deg)
                .filter(|(t, _)| **t >= tr.window_start)
                .map(|(_, th)| th[leg])
                .fold(f64::NEG_INFINITY, f64::max);
            // Measured 5.2 % (walk) and 4.4 % (trot) above Theta0; the bound's pitching
            // and sagging trunk adds 33 % (fore) and 23 % (hind), a property of the model,
            // so the bound is held to its own symmetry below instead.
            let tol = if beta < 0.3 { 0.35 } else { 0.07 };
            assert!(
                (max - theta0).abs() < tol * theta0,
                "{} {}: max {max} vs {theta0}",
                spec.gait,
                LEG_NAMES[leg]
            );
        }
    }
}

#[test]
fn footfall_phase_relations() {
    let p = Params::default();
    // Trot: diagonal pairs LF-RH and RF-LH touch down together, half a cycle apart.
    let steady = runs::paper_runs().unwrap().steady;
    let tr = runs::steady(&p, &steady[1]).unwrap();
    let starts = |leg: usize| -> Vec<f64> {
        tr.stance[leg]
            .iter()
            .map(|s| s.0)
            .filter(|&t| t > 0.0)
            .collect()
    };
    let (lf, rf, lh, rh) = (starts(0), starts(1), starts(2), starts(3));
    assert!(
        !lf.is_empty() && lf.len() == rh.len() && rf.len() == lh.len(),
        "{lf:?} {rh:?}"
    );
    for (a, b) in lf.iter().zip(&rh) {
        assert!((a - b).abs() < 0.003);
    }
    for (a, b) in rf.iter().zip(&lh) {
        assert!((a - b).abs() < 0.003);
    }
    let t_half = 0.5 * TSW / 0.5;
    let dt = (rf[0] - lf[0]).rem_euclid(2.0 * t_half);
    assert!((dt - t_half).abs() < 0.003, "LF to RF {dt}");
    // Gallop (a bound with D1 = 0): the fore pair together, the hind pair together.
    let tr = runs::steady(&p, &steady[2]).unwrap();
    for (x, y) in [(0, 1), (2, 3)] {
        assert!(!tr.stance[x].is_empty() && tr.stance[x].len() == tr.stance[y].len());
        for (a, b) in tr.stance[x].iter().zip(&tr.stance[y]) {
            assert!((a.0 - b.0).abs() < 0.003 && (a.1 - b.1).abs() < 0.003);
        }
        // D1 = 0: left and right legs of a pair move identically.
        for th in &tr.theta_deg {
            assert_eq!(th[x], th[y]);
        }
    }
}

#[test]
fn speed_steps_switch_once_at_the_predicted_speed() {
    let p = Params::default();
    let x = x_up();
    let ladder = ["walk", "trot", "gallop"];
    let steps = runs::paper_runs().unwrap().steps;
    assert_eq!(steps.len(), 4);
    for spec in steps {
        let tr = runs::speed_step(&p, &spec).unwrap();
        assert_eq!(tr.switches.len(), 1, "{}", runs::step_label(&spec));
        let s = tr.switches[0];
        assert_eq!(ladder[s.from], spec.gait);
        assert_eq!(ladder[s.to], spec.expected);
        let v = v0(BETAS[s.from]);
        let want = if s.to > s.from { x * v } else { v / x };
        assert!(
            // Measured worst 1.5e-4 (core locomotion tests); 3x.
            (s.speed - want).abs() < 5e-4 * want,
            "Fig. {}: switch at {} m/s, predicted {want}",
            spec.figure,
            s.speed
        );
        assert!(s.time > spec.at && s.time < spec.duration);
        // The gait trace agrees with the switch, and the bands cover the run.
        let seg = tr.gait_segments();
        assert_eq!(seg.len(), 2);
        assert!((seg[0].1 - s.time).abs() < 1e-9 && seg[1].2 == s.to);
        // The command steps at the paper's time.
        let k = tr.time.iter().position(|&t| t > spec.at + 0.01).unwrap();
        assert_eq!(tr.command[0], spec.from_speed);
        assert_eq!(tr.command[k], spec.to_speed);
    }
}

#[test]
fn clipping_cuts_at_the_box() {
    let pts = [(0.0, 0.0), (2.0, 2.0), (4.0, 0.0), (6.0, 2.0)];
    let pieces = quadgait_figures::clip_polyline(&pts, &(0.0..10.0), &(0.0..1.0));
    assert_eq!(pieces.len(), 2);
    assert_eq!(pieces[0], vec![(0.0, 0.0), (1.0, 1.0)]);
    assert_eq!(pieces[1], vec![(3.0, 1.0), (4.0, 0.0), (5.0, 1.0)]);
    let none = quadgait_figures::clip_polyline(&[(0.0, 5.0), (1.0, 6.0)], &(0.0..1.0), &(0.0..1.0));
    assert!(none.is_empty());
}

/// The scenario file `scenarios/NAME.toml` as a plain TOML table, read here without the
/// scenario crate's schema: the text the scenario crate embeds (its own tests check that
/// the text is the file's), so that this test runs from the crates.io package too.
fn scenario_file(name: &str) -> toml::Table {
    let e = quadgait_scenario::PAPER_EXPERIMENTS
        .iter()
        .find(|e| e.name == name)
        .unwrap_or_else(|| panic!("no paper scenario {name}"));
    e.toml.parse().unwrap()
}

fn number(t: &toml::Table, dotted: &str) -> f64 {
    let mut v = toml::Value::Table(t.clone());
    for k in dotted.split('.') {
        v = v.get(k).unwrap_or_else(|| panic!("no {dotted}")).clone();
    }
    v.as_float()
        .or_else(|| v.as_integer().map(|i| i as f64))
        .unwrap()
}

fn text(t: &toml::Table, section: &str, key: &str) -> String {
    t[section][key].as_str().unwrap().to_string()
}

#[test]
fn the_steady_runs_are_the_steady_scenario_files() {
    let steady = runs::paper_runs().unwrap().steady;
    let names: Vec<&str> = steady.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["steady-walk", "steady-trot", "steady-gallop"]);
    for spec in &steady {
        let f = scenario_file(&spec.name);
        assert_eq!(text(&f, "speed", "profile"), "constant");
        assert_eq!(spec.gait, text(&f, "initial", "gait"));
        assert_eq!(spec.speed, number(&f, "speed.value"));
        assert!(f["initial"].get("speed").is_none());
        assert_eq!(spec.initial_speed, spec.speed);
        assert_eq!(spec.duration, number(&f, "duration"));
    }
    // The paper's speeds (section 5.1; with the defaults, the gaits' v0).
    let speeds: Vec<f64> = steady.iter().map(|s| s.speed).collect();
    assert_eq!(speeds, [1.0, 3.0, 9.0]);
}

#[test]
fn the_speed_steps_are_the_step_scenario_files() {
    let steps = runs::paper_runs().unwrap().steps;
    let expect = [
        ("walk-to-trot", 10, "walk", "trot"),
        ("trot-to-gallop", 11, "trot", "gallop"),
        ("gallop-to-trot", 12, "gallop", "trot"),
        ("trot-to-walk", 13, "trot", "walk"),
    ];
    assert_eq!(steps.len(), expect.len());
    for (spec, (name, figure, from, to)) in steps.iter().zip(expect) {
        assert_eq!(
            (
                spec.name.as_str(),
                spec.figure,
                spec.gait.as_str(),
                spec.expected.as_str()
            ),
            (name, figure, from, to)
        );
        let f = scenario_file(name);
        assert_eq!(text(&f, "speed", "profile"), "steps");
        assert_eq!(spec.gait, text(&f, "initial", "gait"));
        assert_eq!(spec.from_speed, number(&f, "speed.initial"));
        let step = f["speed"]["steps"].as_array().unwrap();
        assert_eq!(step.len(), 1);
        let step = step[0].as_table().unwrap();
        assert_eq!(spec.at, number(step, "time"));
        assert_eq!(spec.to_speed, number(step, "speed"));
        assert_eq!(spec.initial_speed, spec.from_speed);
        assert_eq!(spec.duration, number(&f, "duration"));
    }
}

#[test]
fn the_paper_files_set_no_parameters_so_the_default_figures_are_their_runs() {
    for e in quadgait_scenario::PAPER_EXPERIMENTS {
        let s = e.scenario().unwrap();
        assert_eq!(s.params(), Params::default(), "{}", e.name);
    }
}

#[test]
fn the_file_names_are_the_papers_figures_in_order() {
    assert_eq!(
        quadgait_figures::file_names().unwrap(),
        [
            "fig03_energy_speed.svg",
            "fig04_equal_energy.svg",
            "fig05_amplitude_speed.svg",
            "fig06_energy_amplitude.svg",
            "fig08_potential.svg",
            "fig09_hip_angles_steady.svg",
            "fig10_walk_to_trot.svg",
            "fig11_trot_to_gallop.svg",
            "fig12_gallop_to_trot.svg",
            "fig13_trot_to_walk.svg",
            "footfall_walk.svg",
            "footfall_trot.svg",
            "footfall_gallop.svg",
            "footfall_walk_to_trot.svg",
            "footfall_trot_to_gallop.svg",
            "footfall_gallop_to_trot.svg",
            "footfall_trot_to_walk.svg",
        ]
    );
}

#[test]
fn a_steady_run_shorter_than_its_window_is_an_error_naming_the_file() {
    let mut spec = runs::paper_runs().unwrap().steady[0].clone();
    // The walk's window ends at 2 s + 3 cycles of 1.4 s = 6.2 s.
    spec.duration = 6.0;
    let err = runs::steady(&Params::default(), &spec).unwrap_err();
    assert!(matches!(err, FigureError::Scenario { .. }), "{err:?}");
    let msg = err.to_string();
    assert!(
        msg.starts_with("scenarios/steady-walk.toml: duration = 6 s"),
        "{msg}"
    );
    spec.duration = 6.2 + 1e-9;
    assert!(runs::steady(&Params::default(), &spec).is_ok());
}

#[test]
fn fig3_draws_each_gait_in_its_palette_colour() {
    use quadgait_figures::palette::{hex, GAIT_COLORS};
    let figs = quadgait_figures::render_all(&Params::default()).unwrap();
    let fig3 = figs
        .iter()
        .find(|f| f.file == "fig03_energy_speed.svg")
        .unwrap();
    // walk, trot, gallop: one eq (1) curve each, in the gait's colour (plotters writes
    // upper-case hex).
    for c in &GAIT_COLORS[..3] {
        let stroke = format!("stroke=\"{}\"", hex(*c).to_uppercase());
        assert!(fig3.svg.contains(&stroke), "no {stroke}");
    }
    assert_eq!(hex(GAIT_COLORS[1]), "#1e9632", "trot is green");
}
