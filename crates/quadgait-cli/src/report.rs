//! The short table `quadgait run` prints.

use quadgait_scenario::Summary;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// `x` with `digits` decimals, or `-` when it is not a number (for example a mean speed
/// over no distance).
fn num(x: f64, digits: usize) -> String {
    if x.is_finite() {
        format!("{x:.digits$}")
    } else {
        "-".to_string()
    }
}

/// `x` in scientific notation with 3 significant digits (`2.35e-1`), `0` for zero and
/// "-" when not finite: for quantities that span many decades.
fn sci(x: f64) -> String {
    if x == 0.0 {
        "0".to_string()
    } else if x.is_finite() {
        format!("{x:.2e}")
    } else {
        "-".to_string()
    }
}

/// Prints the run's switches (measured and predicted speed), mean speed, falls and
/// energies per distance, and where the files went.
pub(crate) fn print_run(
    out: &mut impl Write,
    s: &Summary,
    dir: &Path,
    files: &[PathBuf],
    wall: Duration,
) -> io::Result<()> {
    let sc = &s.scenario;
    writeln!(
        out,
        "scenario {}: {} s of model time ({} steps of {} ms), {:.3} s wall (simulated and written)",
        s.name,
        num(s.run.duration, 3),
        s.run.steps,
        sc.dt * 1e3,
        wall.as_secs_f64()
    )?;
    writeln!(out)?;
    if s.run.switches.is_empty() {
        writeln!(
            out,
            "gait switches: none (gait {} throughout)",
            s.run.final_gait
        )?;
    } else {
        writeln!(
            out,
            "  {:<18} {:>9} {:>14} {:>15} {:>8}",
            "gait switch", "time (s)", "measured (m/s)", "predicted (m/s)", "diff"
        )?;
        for w in &s.run.switches {
            let diff = 100.0 * (w.speed - w.predicted_speed) / w.predicted_speed;
            writeln!(
                out,
                "  {:<18} {:>9} {:>14} {:>15} {:>7}%",
                format!("{} -> {}", w.from_name, w.to_name),
                num(w.time, 3),
                num(w.speed, 4),
                num(w.predicted_speed, 4),
                format!("{diff:+.2}")
            )?;
        }
        writeln!(
            out,
            "  (predicted: docs/MODEL.md section 8, x_up v0 upward and v0 / x_up downward, x_up + 1/x_up = 2 x {})",
            sc.switching.ratio
        )?;
    }
    writeln!(out)?;
    writeln!(
        out,
        "  {:<22} {} m/s (last 25 %: {} m/s), {} m travelled",
        "mean speed",
        num(s.run.mean_speed, 3),
        num(s.run.mean_speed_last_quarter, 3),
        num(s.run.distance, 1)
    )?;
    match &s.run.halted {
        None => writeln!(out, "  {:<22} 0", "falls")?,
        Some(h) if h.fall => writeln!(
            out,
            "  {:<22} {} ({} at t = {} s)",
            "falls",
            s.run.falls,
            h.reason,
            num(h.time, 3)
        )?,
        Some(h) => writeln!(
            out,
            "  {:<22} at t = {} s: {}",
            "stopped",
            num(h.time, 3),
            h.reason
        )?,
    }
    writeln!(
        out,
        "  {:<22} {} (largest |F_X|/F_Y of a stance leg; above about 1 no ground holds the foot, docs/MODEL.md section 12)",
        "friction needed",
        num(s.run.peak_friction, 3)
    )?;
    writeln!(
        out,
        "  {:<22} {} (largest |wrench not produced| / body weight of a step with a foot down; about 1e-16 under the paper's law, what real feet could not deliver under contact_qp, docs/MODEL.md section 6)",
        "wrench shortfall",
        sci(s.run.peak_shortfall)
    )?;
    let e = &s.run.energy;
    writeln!(
        out,
        "  {:<22} model eq (1) {} J/m; measured {} J/m = muscle {} + basal {} (minimum {}, E_sw {})",
        "energy per distance",
        num(e.model_per_m, 1),
        num(e.measured_per_m, 1),
        num(e.muscle_theta_per_m, 1),
        num(e.basal_per_m, 1),
        num(e.min_per_m, 1),
        num(e.switch_per_m, 1)
    )?;
    writeln!(
        out,
        "  {:<22} {} (mechanical work / (m g distance))",
        "cost of transport",
        num(e.cost_of_transport, 3)
    )?;
    let names: Vec<String> = files
        .iter()
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    writeln!(
        out,
        "  {:<22} {} ({})",
        "outputs",
        dir.display(),
        if names.is_empty() {
            "none requested".to_string()
        } else {
            names.join(", ")
        }
    )?;
    Ok(())
}
