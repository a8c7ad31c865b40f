//! The validation figures: the data files hold cited observations, the model's side equals
//! the closed forms it is drawn beside, and the figures show both.

use quadgait_core::Params;
use quadgait_figures::validation::{self, Status, DATA_FILES, FILES, TIMING_SPEEDS};

#[test]
fn every_data_file_is_cited_and_every_row_has_a_value_and_a_source() {
    let all = validation::observations().unwrap();
    for (file, text) in DATA_FILES {
        // A citation: the header names a year and a journal volume, and the status rule.
        let header: Vec<&str> = text.lines().take_while(|l| l.starts_with('#')).collect();
        let h = header.join("\n");
        assert!(header.len() >= 3, "{file}: no citation header");
        assert!(h.contains("(19") || h.contains("(20"), "{file}: no year");
        assert!(
            h.contains("J ") || h.contains("Vet J"),
            "{file}: no journal"
        );
        let rows: Vec<_> = all.iter().filter(|o| o.file == file).collect();
        assert!(!rows.is_empty(), "{file}: no rows");
        for o in rows {
            assert!(
                o.value.is_some() || (o.low.is_some() && o.high.is_some()),
                "{o:?}"
            );
            assert!(!o.location.is_empty() && !o.animal.is_empty(), "{o:?}");
            if let (Some(lo), Some(hi)) = (o.low, o.high) {
                assert!(lo <= hi, "{o:?}");
                if let Some(v) = o.value {
                    assert!(lo <= v && v <= hi, "{o:?}");
                }
            }
            if o.status == Status::Unverified {
                assert!(
                    h.contains("UNVERIFIED"),
                    "{file}: an unverified row needs the header to say so"
                );
            }
        }
    }
    // The numbers the figures and VALIDATION.md are about.
    let value = |file: &str, quantity: &str| -> Vec<f64> {
        all.iter()
            .filter(|o| o.file.ends_with(file) && o.quantity == quantity)
            .filter_map(|o| o.value)
            .collect()
    };
    assert_eq!(value("griffin2004.csv", "transition_froude"), [0.35]);
    assert_eq!(
        value("horses_trot_df2006.csv", "duty_factor"),
        [0.47, 0.44, 0.39]
    );
    // Derived rows follow their rule: 1 / 455 ms; 100 / 455; 455 - 177 ms; 5.0 / 3.04.
    assert!((value("standardbred1980.csv", "stride_frequency")[0] - 1.0 / 0.455).abs() < 5e-4);
    let df = value("standardbred1980.csv", "duty_factor");
    assert!((df[0] - 0.100 / 0.455).abs() < 5e-4 && (df[1] - 0.177 / 0.455).abs() < 5e-4);
    let sw = value("standardbred1980.csv", "swing_time");
    assert!((sw[0] - 0.355).abs() < 1e-12 && (sw[1] - (0.455 - 0.177)).abs() < 1e-12);
    assert!((value("wickler2002.csv", "stride_frequency")[0] - 5.0 / 3.04).abs() < 5e-4);
    assert!((value("wickler2002.csv", "stride_frequency")[1] - 111.0 / 60.0).abs() < 5e-3);
}

/// x + 1/x = 2 ratio (docs/MODEL.md section 8).
fn x_up(ratio: f64) -> f64 {
    ratio + (ratio * ratio - 1.0).sqrt()
}

#[test]
fn the_models_froude_numbers_are_its_switch_speeds_squared_over_g_h() {
    let side = validation::model_side(&Params::default()).unwrap();
    let (g, h) = (9.81, 1.2);
    let x = x_up(1.2);
    // Figs. 10-13: walk -> trot, trot -> gallop, gallop -> trot, trot -> walk; v0 = 1, 3, 9.
    let predicted = [
        ("walk", "trot", x),
        ("trot", "gallop", 3.0 * x),
        ("gallop", "trot", 9.0 / x),
        ("trot", "walk", 3.0 / x),
    ];
    assert_eq!(side.transitions.len(), 4);
    for (t, (from, to, v)) in side.transitions.iter().zip(predicted) {
        assert_eq!((t.from.as_str(), t.to.as_str()), (from, to));
        assert!((t.predicted - v).abs() < 1e-12 * v, "{t:?}");
        assert!(
            (t.froude_predicted - v * v / (g * h)).abs() < 1e-12,
            "{t:?}"
        );
        assert_eq!(t.froude, t.speed * t.speed / (g * h));
        // The simulated switch lies within 5e-4 of the closed form (TESTING.md).
        assert!((t.speed / v - 1.0).abs() < 5e-4, "{t:?}");
    }
}

#[test]
fn the_measured_timing_is_the_schedules_duty_factor_and_constant_swing_time() {
    // Contacts follow the oscillator phase: duty factor beta, stride frequency
    // (1 - beta) / T_sw, swing time T_sw, whatever the speed (the bound's fore legs touch
    // down late: 0.234 against 0.25).
    let side = validation::model_side(&Params::default()).unwrap();
    let n: usize = TIMING_SPEEDS.iter().map(|s| s.len()).sum();
    assert_eq!(side.timing.len(), n);
    let t_sw = 0.35;
    for t in &side.timing {
        let beta = [0.75, 0.5, 0.25][t.gait];
        let f = (1.0 - beta) / t_sw;
        let tol = if t.gait == 2 { 0.015 } else { 2e-3 };
        assert!((t.duty_factor - beta).abs() < tol, "{t:?}");
        assert!((t.stride_frequency / f - 1.0).abs() < 2e-3, "{t:?}");
        assert!(
            (t.swing_time / t_sw - 1.0).abs() < if t.gait == 2 { 0.02 } else { 5e-3 },
            "{t:?}"
        );
    }
}

#[test]
fn the_figures_show_the_model_and_the_animals() {
    let figs = validation::render(&Params::default()).unwrap();
    let names: Vec<&str> = figs.iter().map(|f| f.file.as_str()).collect();
    assert_eq!(names, FILES);
    let side = validation::model_side(&Params::default()).unwrap();
    let froude = &figs[0].svg;
    for t in &side.transitions {
        let label = format!("{} → {}: {:.3}", t.from, t.to, t.froude);
        assert!(froude.contains(&label), "lacks {label:?}");
    }
    for text in ["horse (9 adults 90-720 kg): 0.35", "(unverified)", "degu"] {
        assert!(froude.contains(text), "froude lacks {text:?}");
    }
    for text in [
        "preferred trot (least cost)",
        "walk-trot transition",
        "model trot",
    ] {
        // Read as words: the legend beside the chart wraps long entries over lines.
        let words = quadgait_figures::svg_check::words(&figs[1].svg);
        assert!(words.contains(text), "energy lacks {text:?}");
    }
    for text in [
        "horses_trot_df2006",
        "standardbred1980 hind",
        "wickler2002",
        "swing time",
    ] {
        assert!(figs[2].svg.contains(text), "timing lacks {text:?}");
    }
    for f in &figs {
        assert!(f.svg.starts_with("<svg") && f.svg.trim_end().ends_with("</svg>"));
    }
}

#[test]
fn validation_md_quotes_the_numbers_the_code_computes() {
    let doc = include_str!("../../../VALIDATION.md");
    let side = validation::model_side(&Params::default()).unwrap();
    for t in &side.transitions {
        let f = format!("{:.3}", t.froude);
        assert!(
            doc.contains(&f),
            "VALIDATION.md lacks the {} -> {} Froude number {f}",
            t.from,
            t.to
        );
    }
    for (file, _) in DATA_FILES {
        assert!(doc.contains(file), "VALIDATION.md does not cite {file}");
    }
}
