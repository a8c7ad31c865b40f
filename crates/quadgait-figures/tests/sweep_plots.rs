//! The plots of a sweep: which files, as complete SVG, with the texts they must show.

use quadgait_figures::sweep_plots::{self, ENERGY_FILE, GAIT_MAP_FILE};
use quadgait_sweep::{run, Sweep};

fn sweep(experiments: &str) -> quadgait_sweep::SweepResult {
    let text = format!("name = \"small\"\n[grid]\n\"switching.ratio\" = [1.2, 1.3]\n{experiments}");
    run(&Sweep::from_toml_str(&text).unwrap(), 2, || {}).unwrap()
}

const MAP: &str = "[transition_map]\nv_min = 0.5\nv_max = 11.0\nramp_time = 25.0\nhold = 2.0\n";
const COSTS: &str = "[cost_table]\nspeeds = [1.0, 3.0, 9.0]\nduration = 5.0\nmeasure = 2.0\n";

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("quadgait-sweep-plots-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn both_plots_are_written_as_complete_svg() {
    let r = sweep(&format!("{MAP}{COSTS}"));
    let dir = temp_dir("both");
    let files = sweep_plots::write(&r, &dir).unwrap();
    assert_eq!(files, [dir.join(GAIT_MAP_FILE), dir.join(ENERGY_FILE)]);
    let expect = [
        (
            GAIT_MAP_FILE,
            [
                "Gait map",
                "switching.ratio = 1.3",
                "measured speed v (m/s)",
            ],
        ),
        (
            ENERGY_FILE,
            [
                "Energy per distance",
                "trot (β = 0.5): eq (1)",
                "E_sw = 1200 J/m",
            ],
        ),
    ];
    for (file, texts) in expect {
        let svg = std::fs::read_to_string(dir.join(file)).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{file}"
        );
        for t in texts {
            assert!(svg.contains(t), "{file} lacks {t:?}");
        }
    }
    // Only the two plots, no temporary file left.
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_sweep_draws_only_the_plots_it_has_data_for() {
    let names = |experiments: &str| -> Vec<String> {
        sweep_plots::render(&sweep(experiments))
            .unwrap()
            .into_iter()
            .map(|f| f.file)
            .collect()
    };
    assert_eq!(names(MAP), [GAIT_MAP_FILE]);
    assert_eq!(names(COSTS), [ENERGY_FILE]);
}

#[test]
fn an_unwritable_folder_is_an_error_naming_it() {
    let dir = temp_dir("unwritable");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, b"x").unwrap();
    let err = sweep_plots::write(&sweep(MAP), &file.join("plots")).unwrap_err();
    assert!(err.to_string().contains("a-file"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `stroke="#RRGGBB"` as plotters writes a colour.
fn stroke(c: quadgait_figures::palette::Rgb) -> String {
    format!(
        "stroke=\"{}\"",
        quadgait_figures::palette::hex(c).to_uppercase()
    )
}

#[test]
fn energy_is_drawn_in_the_gait_colours_and_the_map_in_the_point_colours() {
    use quadgait_figures::palette::{GAIT_COLORS, POINT_COLORS};
    let figs = sweep_plots::render(&sweep(&format!("{MAP}{COSTS}"))).unwrap();
    let (map, energy) = (&figs[0].svg, &figs[1].svg);
    // The same colours as the paper's figures: walk blue, trot green, gallop red.
    for c in &GAIT_COLORS[..3] {
        assert!(energy.contains(&stroke(*c)), "energy lacks {}", stroke(*c));
    }
    for c in &POINT_COLORS[..2] {
        assert!(map.contains(&stroke(*c)), "map lacks {}", stroke(*c));
    }
    assert!(
        !map.contains(&stroke(POINT_COLORS[2])),
        "two points, two colours"
    );
}

#[test]
fn rows_outside_the_models_validity_are_drawn_hollow_or_grey_with_a_legend() {
    use quadgait_figures::palette::{gait_color, INVALID_COLOR, POINT_COLORS};
    // Walk at 7 m/s stands but needs a friction ratio above 100: a hollow walk marker.
    // The default threshold; then one below what every run needs, so the map's point is
    // invalid too and drawn grey with the reason.
    let costs =
        "[cost_table]\nspeeds = [1.0, 7.0]\nduration = 3.0\nmeasure = 1.5\ngaits = [\"walk\"]\n";
    let map = "[transition_map]\nv_min = 0.5\nv_max = 4.0\nramp_time = 8.0\nhold = 1.0\n";
    let text = format!("name = \"v\"\n{map}{costs}");
    let r = run(&Sweep::from_toml_str(&text).unwrap(), 2, || {}).unwrap();
    let walk7 = r.costs.iter().find(|c| c.1.speed_command == 7.0).unwrap();
    assert!(!walk7.1.valid && !walk7.1.fell, "{walk7:?}");
    let figs = sweep_plots::render(&r).unwrap();
    let (gait_map, energy) = (&figs[0].svg, &figs[1].svg);
    let hollow = format!("fill=\"none\" {}", stroke(gait_color(0)));
    let valid_walk = format!(
        "fill=\"{}\"",
        quadgait_figures::palette::hex(gait_color(0)).to_uppercase()
    );
    let walk1_valid = r.costs.iter().find(|c| c.1.speed_command == 1.0).unwrap();
    assert!(walk1_valid.1.valid);
    // Inside the plot's range (up to 4.4 times the least energy, 1000 J/m by default).
    assert!(walk7.1.measured_per_m < 4000.0, "{walk7:?}");
    assert!(energy.contains(&hollow), "no hollow walk marker");
    assert!(energy.contains(&valid_walk), "no filled walk marker");
    for t in [
        "walk: measured",
        "invalid: friction ratio &gt; 1",
        "fell or slipped",
    ] {
        assert!(energy.contains(t), "energy lacks {t:?}");
    }
    assert!(gait_map.contains(&stroke(POINT_COLORS[0])));
    assert!(!gait_map.contains("invalid"));

    let strict = format!("friction_threshold = 0.001\n{text}");
    let r = run(&Sweep::from_toml_str(&strict).unwrap(), 2, || {}).unwrap();
    let figs = sweep_plots::render(&r).unwrap();
    let (gait_map, energy) = (&figs[0].svg, &figs[1].svg);
    assert!(
        gait_map.contains(&stroke(INVALID_COLOR)),
        "the invalid point is grey"
    );
    assert!(!gait_map.contains(&stroke(POINT_COLORS[0])));
    assert!(
        gait_map.contains("(invalid: friction "),
        "the legend says why"
    );
    assert!(
        !energy.contains(&valid_walk),
        "no walk row is valid at 0.001"
    );
}

#[test]
fn points_whose_curves_coincide_are_drawn_once_and_named_by_their_values() {
    use quadgait_figures::palette::{hex, POINT_COLORS};
    // The mass enters only the controller, not eq (1) nor the rule: the map of mass 400 and
    // 500 at one ratio switch at the same speeds (checked here on the data, to well under
    // a pixel), so the two are one line, named by both values; another ratio is another.
    let text = format!(
        "name = \"m\"\n[grid]\n\"switching.ratio\" = [1.2, 1.5]\n\"body.mass\" = [400.0, 500.0]\n{MAP}"
    );
    let r = run(&Sweep::from_toml_str(&text).unwrap(), 2, || {}).unwrap();
    let speeds = |k: usize| -> Vec<f64> {
        r.transitions[k]
            .1
            .rungs
            .iter()
            .flat_map(|g| [g.up_speed, g.down_speed])
            .collect()
    };
    let label = |k: usize| format!("{:?}", r.points[r.transitions[k].0]);
    for a in 0..4 {
        for b in a + 1..4 {
            let same_ratio = r.points[r.transitions[a].0][1] == r.points[r.transitions[b].0][1];
            let close = speeds(a)
                .iter()
                .zip(speeds(b))
                .all(|(x, y)| (x - y).abs() < 1e-3);
            assert_eq!(same_ratio, close, "{} vs {}", label(a), label(b));
        }
    }
    let figs = sweep_plots::render(&r).unwrap();
    let map = &figs[0].svg;
    // The legend wraps long entries over lines (one text element each): read it as words.
    let words = quadgait_figures::svg_check::words(map);
    for t in [
        "body.mass = 400, 500; switching.ratio = 1.2 (2 points, same curves)",
        "body.mass = 400, 500; switching.ratio = 1.5 (2 points, same curves)",
        "predicted up-switch",
        "predicted down-switch",
    ] {
        assert!(words.contains(t), "the map lacks {t:?}: {words}");
    }
    assert!(
        !map.contains("400.0") && !map.contains("=400"),
        "values as written by a reader"
    );
    let stroke = |k: usize| format!("stroke=\"{}\"", hex(POINT_COLORS[k]).to_uppercase());
    assert!(map.contains(&stroke(0)) && map.contains(&stroke(1)));
    assert!(!map.contains(&stroke(2)), "two lines, two colours");
}

#[test]
fn the_predicted_switch_speeds_are_marked_where_the_closed_form_puts_them() {
    // The map's x axis maps v_min..v_max onto the chart; each predicted speed of the
    // closed form (x_up v0, v0 / x_up with x_up + 1/x_up = 2 ratio; v0 = 1, 3, 9 m/s) has a
    // marker (two crossing strokes, as plotters draws a cross) at its pixel, found in the
    // SVG: the pixel computed from the axis' own tick labels.
    let r = sweep(MAP);
    let map = &sweep_plots::render(&r).unwrap()[0].svg;
    let els = quadgait_figures::svg_check::elements(map);
    // Two ticks of the x axis: their labels' x positions give the axis scale.
    let tick = |v: &str| -> f64 {
        els.iter()
            .filter(|e| e.tag == "text" && e.text == v && e.attr("text-anchor") == Some("middle"))
            .map(|e| e.num("x").unwrap())
            .next()
            .unwrap_or_else(|| panic!("no tick {v}"))
    };
    let (x2, x10) = (tick("2"), tick("10"));
    let px = |v: f64| x2 + (v - 2.0) / 8.0 * (x10 - x2);
    // An x marker is two diagonal strokes (`line` elements) crossing at its pixel; a +
    // marker a 12 px horizontal stroke (a two-point polyline) centred on it.
    let crosses = |v: f64| {
        els.iter()
            .filter(|e| e.tag == "line")
            .filter(|e| {
                let (x1, y1, x2, y2) = (
                    e.num("x1").unwrap(),
                    e.num("y1").unwrap(),
                    e.num("x2").unwrap(),
                    e.num("y2").unwrap(),
                );
                (x2 - x1).abs() > 0.0
                    && ((x2 - x1).abs() - (y2 - y1).abs()).abs() < 0.5
                    && ((x1 + x2) / 2.0 - px(v)).abs() <= 1.5
            })
            .count()
    };
    let pluses = |v: f64| {
        els.iter()
            .filter(|e| e.tag == "polyline")
            .filter(|e| {
                let p = e.points();
                p.len() == 2
                    && p[0].1 == p[1].1
                    && (p[1].0 - p[0].0).abs() == 12.0
                    && ((p[0].0 + p[1].0) / 2.0 - px(v)).abs() <= 1.5
            })
            .count()
    };
    for ratio in [1.2_f64, 1.3] {
        let x_up = ratio + (ratio * ratio - 1.0).sqrt();
        for v0 in [1.0, 3.0] {
            let up = x_up * v0;
            assert!(
                crosses(up) >= 2,
                "no x at the predicted up-switch {up:.3} m/s (ratio {ratio})"
            );
        }
        for v0 in [3.0, 9.0] {
            let down = v0 / x_up;
            assert!(
                pluses(down) >= 1,
                "no + at the predicted down-switch {down:.3} m/s (ratio {ratio})"
            );
        }
    }
    // Nowhere else: no x where nothing is predicted.
    assert_eq!(crosses(8.0), 0);
}
