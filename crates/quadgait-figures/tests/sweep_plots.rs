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
            ["Gait map", "switching.ratio=1.3", "forward speed (m/s)"],
        ),
        (
            ENERGY_FILE,
            ["Energy per distance", "trot (beta 0.5)", "E_sw"],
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
