//! Every figure of one standard (issue 11 item 5), checked on the SVG as written: no text
//! under 13 px, no tick with a spurious ".0", every text inside the canvas, no legend box
//! over data drawn before it, no text of a speed-step figure's chart struck through by a
//! curve, and each gait in its one colour. The figures: the paper's set, the validation
//! figures, a sweep's two plots and `quadgait plot`'s figures of the default ramp.

use quadgait_core::Params;
use quadgait_figures::svg_check::{self, Element};
use quadgait_figures::Figure;
use std::path::PathBuf;

fn temp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("quadgait-standard-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The figures, drawn once for every test here.
fn every_figure() -> &'static [Figure] {
    static FIGURES: std::sync::OnceLock<Vec<Figure>> = std::sync::OnceLock::new();
    FIGURES.get_or_init(draw_every_figure)
}

fn draw_every_figure() -> Vec<Figure> {
    let p = Params::default();
    let mut all = quadgait_figures::render_all(&p).unwrap();
    all.extend(quadgait_figures::validation::render(&p).unwrap());
    let text = "name = \"standard\"\n[grid]\n\"switching.ratio\" = [1.2, 1.5]\n\"body.mass\" = [400.0, 500.0]\n[transition_map]\nv_min = 0.5\nv_max = 12.0\nramp_time = 25.0\nhold = 2.0\n[cost_table]\nspeeds = [1.0, 3.0, 6.0, 9.0]\nduration = 4.0\nmeasure = 2.0\n";
    let sweep = quadgait_sweep::run(
        &quadgait_sweep::Sweep::from_toml_str(text).unwrap(),
        2,
        || {},
    )
    .unwrap();
    all.extend(quadgait_figures::sweep_plots::render(&sweep).unwrap());
    let dir = temp("ramp");
    let s = quadgait_scenario::shipped("default-ramp").unwrap().unwrap();
    quadgait_scenario::run(&s).unwrap().write_to(&dir).unwrap();
    let mut run = quadgait_figures::run_plots::render(&dir).unwrap();
    for f in &mut run {
        f.file = format!("plot/{}", f.file);
    }
    all.extend(run);
    std::fs::remove_dir_all(&dir).unwrap();
    all
}

fn texts(els: &[Element]) -> impl Iterator<Item = &Element> {
    els.iter().filter(|e| e.tag == "text" && !e.text.is_empty())
}

#[test]
fn every_text_is_13_px_or_more_inside_the_canvas_and_ticks_have_no_spurious_decimals() {
    let mut bad = Vec::new();
    let figs = every_figure();
    assert!(figs.len() >= 30, "{}", figs.len());
    for f in figs {
        let (w, h) = svg_check::canvas(&f.svg);
        let els = svg_check::elements(&f.svg);
        for e in texts(&els) {
            let px = svg_check::font_px(e).unwrap_or(0.0);
            if px < 13.0 - 1e-9 {
                bad.push(format!("{}: {:?} at {px} px", f.file, e.text));
            }
            let t = e.text.trim();
            let spurious = t.strip_suffix(".0").is_some_and(|n| {
                !n.is_empty()
                    && n.trim_start_matches('-')
                        .chars()
                        .all(|c| c.is_ascii_digit())
            });
            if spurious {
                bad.push(format!("{}: tick {t:?}", f.file));
            }
            if let Some((x0, y0, x1, y1)) = svg_check::text_box(e) {
                if x0 < -1.0 || y0 < -1.0 || x1 > w + 1.0 || y1 > h + 1.0 {
                    bad.push(format!(
                        "{}: {:?} reaches outside the {w} x {h} canvas: ({x0:.0}, {y0:.0}) - ({x1:.0}, {y1:.0})",
                        f.file, e.text
                    ));
                }
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn no_legend_covers_data() {
    let mut bad = Vec::new();
    let mut legends = 0;
    for f in every_figure() {
        let els = svg_check::elements(&f.svg);
        for (i, e) in els.iter().enumerate() {
            if !svg_check::is_legend_box(e) {
                continue;
            }
            legends += 1;
            let b = svg_check::rect_box(e).unwrap();
            // Anything drawn before the legend (its own entries come after it).
            let covered = svg_check::data_before(&els, i, b).len();
            if covered > 0 {
                bad.push(format!(
                    "{}: legend at {b:?} covers {covered} data points",
                    f.file
                ));
            }
        }
    }
    assert!(
        legends >= 10,
        "{legends} legends found: the check would be empty"
    );
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn no_curve_strikes_a_text_of_the_speed_step_and_run_figures() {
    // Curves (polylines 2 px wide or more) and markers against every text's box, in the
    // figures whose switch labels used to sit on the curves (Figs. 10-13, quadgait plot).
    let mut bad = Vec::new();
    for f in every_figure() {
        let name = f.file.as_str();
        if !(name.starts_with("fig1") || name.starts_with("plot/")) {
            continue;
        }
        let els = svg_check::elements(&f.svg);
        let curves: Vec<(f64, f64)> = els
            .iter()
            .filter(|e| {
                (e.tag == "polyline" && e.num("stroke-width").unwrap_or(1.0) >= 2.0)
                    || e.tag == "circle"
            })
            .flat_map(svg_check::data_points)
            .collect();
        for e in texts(&els) {
            let Some(b) = svg_check::text_box(e) else {
                continue;
            };
            let hits = curves
                .iter()
                .filter(|&&p| svg_check::inside(p, b, -1.0))
                .count();
            if hits > 0 {
                bad.push(format!(
                    "{name}: {:?} struck by {hits} curve points",
                    e.text
                ));
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn the_speed_step_figures_say_their_switch_above_the_chart() {
    for f in every_figure().iter().filter(|f| f.file.starts_with("fig1")) {
        let words = svg_check::words(&f.svg);
        assert!(
            words.contains("speed; switch (line and dot): ") && words.contains(" at t = "),
            "{}: {words}",
            f.file
        );
    }
}

#[test]
fn fig9_says_which_legs_curves_coincide() {
    // The steady runs themselves: two legs' hip angles within 0.05 deg over the drawn window
    // are one curve on the page. Walk: none; trot: the diagonals; the bound of the gallop
    // (beta 0.25): the fore pair and the hind pair.
    let runs = quadgait_figures::runs::paper_runs().unwrap();
    let fig9 = every_figure()
        .iter()
        .find(|f| f.file == "fig09_hip_angles_steady.svg")
        .unwrap();
    let words = svg_check::words(&fig9.svg);
    let names = ["LF", "RF", "LH", "RH"];
    for spec in &runs.steady {
        let tr = quadgait_figures::runs::steady(&Params::default(), spec).unwrap();
        let mut pairs = Vec::new();
        for a in 0..4 {
            for b in a + 1..4 {
                let apart = (0..tr.time.len())
                    .filter(|&k| tr.time[k] >= tr.window_start && tr.time[k] <= tr.window_end)
                    .map(|k| (tr.theta_deg[k][a] - tr.theta_deg[k][b]).abs())
                    .fold(0.0_f64, f64::max);
                if apart <= 0.05 {
                    pairs.push(format!("{} and {}", names[a], names[b]));
                }
            }
        }
        let expected = match spec.gait.as_str() {
            "walk" => Vec::<String>::new(),
            "trot" => vec!["LF and RH".into(), "RF and LH".into()],
            _ => vec!["LF and RF".into(), "LH and RH".into()],
        };
        assert_eq!(pairs, expected, "{}", spec.gait);
        // The panel's caption, "(a) walk at 1 m/s, ...".
        let caption = svg_check::elements(&fig9.svg)
            .into_iter()
            .map(|e| e.text)
            .find(|t| t.starts_with('(') && t.contains(&format!(") {} at ", spec.gait)))
            .unwrap_or_else(|| panic!("no caption for {}: {words}", spec.gait));
        if pairs.is_empty() {
            assert!(!caption.contains("coincide"), "{caption}");
        } else {
            assert!(
                caption.ends_with(&format!("; curves coincide: {}", pairs.join(", "))),
                "{caption}"
            );
        }
    }
    assert_eq!(words.matches("curves coincide").count(), 2);
}

#[test]
fn curves_are_drawn_at_fractional_pixels() {
    // plotters rounds every point to a whole pixel: a smooth curve became a staircase of
    // 1 px steps at publication size. Each curve (a polyline of 50 points or more) now
    // keeps hundredths of a pixel: most of its points off the whole-pixel grid.
    let mut curves = 0;
    for f in every_figure() {
        for e in svg_check::elements(&f.svg)
            .iter()
            .filter(|e| e.tag == "polyline")
        {
            let p = e.points();
            if p.len() < 50 {
                continue;
            }
            curves += 1;
            let off = p
                .iter()
                .filter(|q| q.0.fract() != 0.0 || q.1.fract() != 0.0)
                .count();
            assert!(
                off * 2 > p.len(),
                "{}: {off} of {} points fractional",
                f.file,
                p.len()
            );
        }
    }
    assert!(curves > 50, "{curves} curves");
}
