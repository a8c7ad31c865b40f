//! # quadgait-figures
//!
//! The figures of Ito, Yuasa & Ito (1996) redrawn from the quadgait model, as SVG files
//! (plotters with its SVG backend only: pure Rust, text as SVG `<text>`, no font files).
//!
//! | file | paper | content |
//! | --- | --- | --- |
//! | `fig03_energy_speed.svg` | Fig. 3 | eq (1) E(v) for walk, trot, gallop; minima v0; E_sw |
//! | `fig04_equal_energy.svg` | Fig. 4 | crossings of adjacent curves, switch speeds at E_sw, speed range of each gait with the simulated switches |
//! | `fig05_amplitude_speed.svg` | Fig. 5 | eq (15) Theta(v) per gait; Theta0 at every v0 |
//! | `fig06_energy_amplitude.svg` | Fig. 6 | eq (16) E(Theta), minimum at Theta0; eqs (1)+(15) points of each gait on it |
//! | `fig08_potential.svg` | Fig. 8 | the potential (17) along D1 and D2 for each duty factor |
//! | `fig09_hip_angles_steady.svg` | Fig. 9 | hip angles in steady walk 1 m/s, trot 3 m/s, gallop 9 m/s |
//! | `fig10_walk_to_trot.svg` ... `fig13_trot_to_walk.svg` | Figs. 10-13 | speed steps: speeds with the switch, hip angles |
//! | `footfall_walk.svg`, `footfall_trot.svg`, `footfall_gallop.svg` | (Hildebrand) | stance bars per leg in each steady gait |
//! | `footfall_walk_to_trot.svg` ... | (Hildebrand) | stance bars through each transition of Figs. 10-13 |
//!
//! [`run_plots`] draws any run folder `quadgait run` wrote (speed, hip angles, footfalls,
//! energies, each switch of a long run zoomed), and [`animate`] makes it a self-contained
//! HTML animation, its side view from [`geometry`].
//!
//! [`sweep_plots`] draws a sweep's results (`gait_map.svg`, `energy_speed.svg`) for the
//! front ends that write a sweep's files.
//!
//! The closed-form figures come from [`data`], the simulated ones from [`runs`]; both
//! return plain numbers so that the figures' content can be tested without SVG. Every
//! gait is drawn in its colour of [`palette::GAIT_COLORS`], the one gait palette of the
//! project (the Python plots read it too).
//!
//! ```no_run
//! let written = quadgait_figures::write_all(std::path::Path::new("figures")).unwrap();
//! assert!(written.len() >= 10);
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod animate;
pub mod data;
mod draw;
pub mod geometry;
pub mod palette;
pub mod run_folder;
pub mod run_plots;
pub mod runs;
pub mod svg_check;
pub mod sweep_plots;
pub mod validation;

pub use draw::{clip_polyline, AMPLITUDE, D1, D2, ENERGY, GAIT, HIP, LEG, POTENTIAL, SPEED, TIME};

use quadgait_core::{Model, Params};
use std::fmt;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Why drawing or writing the figures failed. `Display` is one line naming the run or
/// file and the cause.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum FigureError {
    /// The parameters do not validate.
    Params {
        /// Which run or figure needed them.
        run: String,
        /// The core's message, for example `body.mass must be > 0, got -3`.
        message: String,
    },
    /// The ladder lacks a gait a figure needs (walk, trot, gallop).
    MissingGait {
        /// Which run.
        run: String,
        /// The gait name looked for.
        gait: String,
    },
    /// The core refused a step.
    Step {
        /// Which run.
        run: String,
        /// The core's message.
        message: String,
    },
    /// A simulation fell or diverged.
    Halted {
        /// Which run.
        run: String,
        /// Simulated time of the halt, s.
        time: f64,
        /// The core's halt reason, for example `fall: the trunk reached the ground`.
        reason: String,
    },
    /// A paper scenario file (`scenarios/*.toml`, embedded) cannot be read or drawn.
    Scenario {
        /// The file, for example `scenarios/walk-to-trot.toml`.
        file: String,
        /// What is wrong with it.
        message: String,
    },
    /// plotters failed to draw a figure.
    Draw {
        /// File name of the figure.
        figure: String,
        /// plotters' message.
        message: String,
    },
    /// A file or the output directory could not be written.
    Io {
        /// The path concerned.
        path: PathBuf,
        /// What was being done, for example `create directory`.
        action: &'static str,
        /// The system's message.
        message: String,
    },
}

impl fmt::Display for FigureError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Params { run, message } => write!(f, "{run}: invalid parameters: {message}"),
            Self::MissingGait { run, gait } => write!(
                f,
                "{run}: the gait ladder has no gait named \"{gait}\" (the figures need walk, trot and gallop)"
            ),
            Self::Step { run, message } => write!(f, "{run}: step refused: {message}"),
            Self::Halted { run, time, reason } => {
                write!(f, "{run}: the simulation halted at t = {time:.3} s: {reason}")
            }
            Self::Scenario { file, message } => write!(f, "{file}: {message}"),
            Self::Draw { figure, message } => write!(f, "drawing {figure} failed: {message}"),
            Self::Io {
                path,
                action,
                message,
            } => write!(f, "cannot {action} {}: {message}", path.display()),
        }
    }
}

impl std::error::Error for FigureError {}

impl From<FigureError> for String {
    fn from(e: FigureError) -> Self {
        e.to_string()
    }
}

/// One rendered figure: its file name and its SVG text.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// File name, for example `fig03_energy_speed.svg`.
    pub file: String,
    /// The SVG document.
    pub svg: String,
}

/// File names of every figure [`write_all`] writes, in order. Fails only if a paper
/// scenario file cannot be read ([`runs::paper_runs`]).
pub fn file_names() -> Result<Vec<String>, FigureError> {
    let runs = runs::paper_runs()?;
    let mut v: Vec<String> = [
        "fig03_energy_speed.svg",
        "fig04_equal_energy.svg",
        "fig05_amplitude_speed.svg",
        "fig06_energy_amplitude.svg",
        "fig08_potential.svg",
        "fig09_hip_angles_steady.svg",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    v.extend(runs.steps.iter().map(|s| s.file()));
    v.extend(runs.steady.iter().map(|s| s.footfall_file()));
    v.extend(runs.steps.iter().map(|s| s.footfall_file()));
    Ok(v)
}

fn drawn(file: &str, r: draw::DrawResult<String>) -> Result<Figure, FigureError> {
    r.map(|svg| Figure {
        file: file.to_string(),
        svg,
    })
    .map_err(|e| FigureError::Draw {
        figure: file.to_string(),
        message: e.to_string(),
    })
}

/// Runs the simulations and renders every figure in memory with `params`, in the order of
/// [`file_names`]. The runs are the paper's scenario files ([`runs::paper_runs`]); the
/// ladder must have gaits named walk, trot and gallop.
pub fn render_all(params: &Params) -> Result<Vec<Figure>, FigureError> {
    let model = Model::new(params.clone()).map_err(|e| FigureError::Params {
        run: "figures".into(),
        message: e.to_string(),
    })?;
    let paper = runs::paper_runs()?;
    let steady = paper
        .steady
        .into_iter()
        .map(|s| runs::steady(params, &s).map(|t| (s, t)))
        .collect::<Result<Vec<_>, _>>()?;
    let steps = paper
        .steps
        .into_iter()
        .map(|s| runs::speed_step(params, &s).map(|t| (s, t)))
        .collect::<Result<Vec<_>, _>>()?;

    let mut out = vec![
        drawn("fig03_energy_speed.svg", draw::fig03(&model))?,
        drawn("fig04_equal_energy.svg", draw::fig04(&model, &steps))?,
        drawn("fig05_amplitude_speed.svg", draw::fig05(&model))?,
        drawn("fig06_energy_amplitude.svg", draw::fig06(&model))?,
        drawn("fig08_potential.svg", draw::fig08(&model))?,
        drawn("fig09_hip_angles_steady.svg", draw::fig09(&steady))?,
    ];
    for (spec, tr) in &steps {
        out.push(drawn(&spec.file(), draw::fig_step(&model, spec, tr))?);
    }
    for (spec, tr) in &steady {
        let file = spec.footfall_file();
        let beta = model
            .params()
            .gaits
            .get(model.params().gaits.index_of(&spec.gait).unwrap_or(0))
            .map(|g| g.beta)
            .unwrap_or(f64::NAN);
        let (d1, d2) = quadgait_core::cpg::target_minimum(beta, model.params().cpg.beta0);
        let pi = std::f64::consts::PI;
        let title = format!(
            "Footfall diagram: steady {} at {} m/s (β = {}, D1 = {:.2}π, D2 = {:.2}π)",
            spec.gait,
            spec.speed,
            beta,
            d1 / pi,
            d2 / pi
        );
        out.push(drawn(
            &file,
            draw::footfall(&title, tr, tr.window_start, tr.window_end, true),
        )?);
    }
    for (spec, tr) in &steps {
        let title = format!(
            "Footfall diagram: {} → {}, speed step {} → {} m/s at {} s (Fig. {})",
            spec.gait, spec.expected, spec.from_speed, spec.to_speed, spec.at, spec.figure
        );
        out.push(drawn(
            &spec.footfall_file(),
            draw::footfall(&title, tr, tr.window_start, tr.window_end, false),
        )?);
    }
    Ok(out)
}

/// Writes `bytes` to `path` atomically with the project's one writer
/// ([`quadgait_scenario::write_atomic`]: a temporary file in the same directory, synced,
/// then renamed), so an interrupted write never leaves a half file under the final name.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FigureError> {
    quadgait_scenario::write_atomic(path, |w| w.write_all(bytes)).map_err(|e| match e {
        quadgait_scenario::ScenarioError::Write { path, source } => FigureError::Io {
            path,
            action: "write",
            message: source.to_string(),
        },
        other => FigureError::Io {
            path: path.to_path_buf(),
            action: "write",
            message: other.to_string(),
        },
    })
}

/// Renders every figure with `params` ([`render_all`]) and writes them into `dir`
/// (created if missing), atomically. Nothing is written unless every figure rendered.
/// Returns the paths written, in the order of [`file_names`].
pub fn write_all_with(dir: &Path, params: &Params) -> Result<Vec<PathBuf>, FigureError> {
    write_figures(dir, &render_all(params)?)
}

/// Writes rendered `figures` into `dir` (created if missing), each file atomically;
/// returns the paths written, in order. The one writer of the paper's figures and the
/// sweep plots.
pub(crate) fn write_figures(dir: &Path, figures: &[Figure]) -> Result<Vec<PathBuf>, FigureError> {
    fs::create_dir_all(dir).map_err(|e| FigureError::Io {
        path: dir.to_path_buf(),
        action: "create directory",
        message: e.to_string(),
    })?;
    let mut written = Vec::with_capacity(figures.len());
    for f in figures {
        let path = dir.join(&f.file);
        write_atomic(&path, f.svg.as_bytes())?;
        written.push(path);
    }
    Ok(written)
}

/// Writes every figure, drawn with the default parameters ([`Params::default`]), into
/// `dir` (created if missing) and returns the paths written.
pub fn write_all(dir: &Path) -> Result<Vec<PathBuf>, FigureError> {
    write_all_with(dir, &Params::default())
}
