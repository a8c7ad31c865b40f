//! `quadgait plot`: SVG figures of any run folder, drawn with the same code, axes and
//! palette as the paper's figures ([`crate::palette`]: gaits walk blue, trot green, gallop
//! red; legs LF, RF, LH, RH in their colours, right legs dashed).
//!
//! | file | content |
//! | --- | --- |
//! | `speed.svg` | commanded and measured speed, gait bands, each switch with its closed-form prediction |
//! | `hip_angles.svg` | the four legs' angles theta |
//! | `footfall.svg` | stance bars of each leg (a Hildebrand diagram) |
//! | `energy.svg` | eq (1) at the speed the rule read and the measured energy per distance, with the least energy and E_sw |
//! | `switch_K_FROM_to_TO.svg` | a run longer than [`LONG_RUN`] s: each switch zoomed to [`ZOOM`] s either side (speed, hip angles, footfalls) |
//!
//! The trace is read once ([`crate::run_folder`]): at most about [`POINTS`] rows over the
//! whole run, and every row within the zoom windows; the stance bars come from every row.

use crate::draw::{self, EnergySeries};
use crate::run_folder::{self, Keep, RunData};
use crate::runs::Trace;
use crate::{Figure, FigureError};
use std::path::{Path, PathBuf};

/// A run longer than this (s) gets a zoomed figure of each switch.
pub const LONG_RUN: f64 = 20.0;

/// Half-width of a switch's zoom window, s.
pub const ZOOM: f64 = 2.5;

/// Rows kept over the whole run (beside the zoom windows), about.
pub const POINTS: f64 = 6000.0;

/// The figures' trace of a run read from its folder.
fn trace_of(run: &RunData) -> Trace {
    let c = &run.columns;
    let n = run.rows.len();
    let col = |j: usize| (0..n).map(|k| run.value(k, j)).collect::<Vec<f64>>();
    let time = col(c.time);
    Trace {
        speed: col(c.xdot),
        command: col(c.command),
        gait: (0..n).map(|k| run.value(k, c.gait) as usize).collect(),
        theta_deg: (0..n)
            .map(|k| core::array::from_fn(|i| run.value(k, c.theta[i]).to_degrees()))
            .collect(),
        stance: run.stance.clone(),
        switches: run.info.switches.clone(),
        gait_names: run.info.gait_names.clone(),
        window_start: time.first().copied().unwrap_or(0.0),
        window_end: time.last().copied().unwrap_or(0.0),
        time,
    }
}

fn drawn(
    file: String,
    r: Result<String, Box<dyn std::error::Error + Send + Sync>>,
) -> Result<Figure, FigureError> {
    r.map(|svg| Figure {
        file: file.clone(),
        svg,
    })
    .map_err(|e| FigureError::Draw {
        figure: file,
        message: e.to_string(),
    })
}

/// Why a run folder cannot be plotted, as a [`FigureError`].
fn unreadable(e: run_folder::RunFolderError) -> FigureError {
    FigureError::Scenario {
        file: e.path,
        message: e.message,
    }
}

/// Renders the figures of the run in `dir`, in the order of the table above.
pub fn render(dir: &Path) -> Result<Vec<Figure>, FigureError> {
    let info = run_folder::read_info(dir).map_err(unreadable)?;
    let long = info.duration > LONG_RUN;
    let windows: Vec<(f64, f64)> = if long {
        info.switches
            .iter()
            .map(|s| (s.time - ZOOM, s.time + ZOOM))
            .collect()
    } else {
        Vec::new()
    };
    let keep = Keep {
        spacing: info.duration / POINTS,
        windows: windows.clone(),
    };
    let run = run_folder::read(dir, &keep).map_err(unreadable)?;
    let tr = trace_of(&run);
    let info = &run.info;
    let halted = info.halted.as_ref().map_or(String::new(), |h| {
        format!("; stopped early at t = {} s: {}", h.time, h.reason)
    });
    let name = &info.name;
    let mut out = vec![
        drawn(
            "speed.svg".into(),
            draw::run_speed(
                &format!("{name}: speed and gait{halted}"),
                &tr,
                &info.predicted,
            ),
        )?,
        drawn(
            "hip_angles.svg".into(),
            draw::run_hips(&format!("{name}: hip angles{halted}"), &tr),
        )?,
        drawn(
            "footfall.svg".into(),
            draw::run_footfall(&format!("{name}: footfall diagram{halted}"), &tr),
        )?,
    ];
    let c = &run.columns;
    let n = run.rows.len();
    let model: Vec<f64> = (0..n).map(|k| run.value(k, c.energy_model)).collect();
    let measured: Vec<f64> = (0..n)
        .map(|k| run.value(k, c.muscle_theta_per_m) + run.value(k, c.basal_per_m))
        .collect();
    out.push(drawn(
        "energy.svg".into(),
        draw::run_energy(
            &format!("{name}: energy per distance{halted}"),
            &tr,
            &EnergySeries {
                time: &tr.time,
                model: &model,
                measured: &measured,
                min_energy: info.min_energy,
                switch_energy: info.switch_energy,
            },
        ),
    )?);
    for (k, s) in info.switches.iter().enumerate() {
        if !long {
            break;
        }
        let (from, to) = (&info.gait_names[s.from], &info.gait_names[s.to]);
        let t0 = (s.time - ZOOM).max(tr.window_start);
        let t1 = (s.time + ZOOM).min(tr.window_end);
        out.push(drawn(
            format!("switch_{}_{from}_to_{to}.svg", k + 1),
            draw::run_switch(
                &format!(
                    "{name}: switch {} of {}, {from} → {to} at t = {:.3} s",
                    k + 1,
                    info.switches.len(),
                    s.time
                ),
                &tr,
                &info.predicted,
                t0,
                t1,
            ),
        )?);
    }
    Ok(out)
}

/// Renders the figures of the run in `dir` and writes them into `out_dir` (created if
/// missing), each file atomically, nothing unless all rendered. Returns the paths.
pub fn write(dir: &Path, out_dir: &Path) -> Result<Vec<PathBuf>, FigureError> {
    crate::write_figures(out_dir, &render(dir)?)
}
