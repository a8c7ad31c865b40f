//! `quadgait sweep`: a parameter grid's transition maps and cost tables on all cores, or
//! one shard of it for a scheduler's job array.

use crate::batch::Shard;
use crate::CliError;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use quadgait_scenario::write::{create_dir, write_atomic};
use quadgait_sweep::{ShardResults, Sweep, SweepError, SweepResult};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

impl From<SweepError> for CliError {
    fn from(e: SweepError) -> Self {
        Self::Msg(e.to_string())
    }
}

impl From<quadgait_figures::FigureError> for CliError {
    fn from(e: quadgait_figures::FigureError) -> Self {
        Self::Msg(e.to_string())
    }
}

/// Writes a sweep's files into `dir`: the tables and `sweep.json` (the sweep crate), then
/// its plots (`gait_map.svg`, `energy_speed.svg`: the figures crate). Returns the paths.
pub(crate) fn write_sweep(result: &SweepResult, dir: &Path) -> Result<Vec<PathBuf>, CliError> {
    let mut files = result.write_to(dir)?;
    files.extend(quadgait_figures::sweep_plots::write(result, dir)?);
    Ok(files)
}

/// File name of shard `k` of `n` in a sweep's output folder.
pub(crate) fn shard_file(k: usize, n: usize) -> String {
    format!("sweep-shard-{k}-of-{n}.json")
}

fn progress_bar(len: usize) -> ProgressBar {
    let target = if std::io::stderr().is_terminal() {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    };
    let bar = ProgressBar::with_draw_target(Some(len as u64), target);
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} (eta {eta})")
    {
        bar.set_style(style);
    }
    bar
}

pub(crate) fn cmd_sweep(
    file: &Path,
    jobs: Option<u32>,
    output: Option<PathBuf>,
    shard: Option<Shard>,
    out: &mut impl Write,
) -> Result<ExitCode, CliError> {
    let sweep = Sweep::from_path(file)?;
    let dir = output.unwrap_or_else(|| Path::new("out").join(&sweep.name));
    create_dir(&dir)?;
    let threads = jobs.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        |j| j as usize,
    );
    let tasks = sweep.tasks().len();
    let start = Instant::now();
    match shard {
        Some(sh) => {
            let mine = (sh.index..tasks).step_by(sh.count).count();
            let bar = progress_bar(mine);
            let part = ShardResults::run(&sweep, sh.index, sh.count, threads, || bar.inc(1))?;
            bar.finish_and_clear();
            let path = dir.join(shard_file(sh.index, sh.count));
            let text = part.to_json_string();
            write_atomic(&path, |w| w.write_all(text.as_bytes()))?;
            writeln!(
                out,
                "sweep {}: shard {}/{}: {mine} of {tasks} runs in {:.2} s -> {}\njoin the shards with: quadgait merge {} -o {}",
                sweep.name,
                sh.index,
                sh.count,
                start.elapsed().as_secs_f64(),
                path.display(),
                dir.display(),
                dir.display()
            )?;
        }
        None => {
            let bar = progress_bar(tasks);
            let result = quadgait_sweep::run(&sweep, threads, || bar.inc(1))?;
            bar.finish_and_clear();
            let secs = start.elapsed().as_secs_f64();
            let files = write_sweep(&result, &dir)?;
            print_summary(out, &result, tasks, secs, threads)?;
            for f in files {
                writeln!(out, "  {}", f.display())?;
            }
        }
    }
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}

/// The transition map in a few lines: per grid point and rung, up and down speeds beside
/// docs/MODEL.md section 8's prediction.
pub(crate) fn print_summary(
    out: &mut impl Write,
    r: &SweepResult,
    tasks: usize,
    secs: f64,
    threads: usize,
) -> std::io::Result<()> {
    writeln!(
        out,
        "sweep {}: {} grid point{}, {tasks} runs in {secs:.2} s on {threads} thread{} ({:.1} points/s)",
        r.sweep.name,
        r.points.len(),
        if r.points.len() == 1 { "" } else { "s" },
        if threads == 1 { "" } else { "s" },
        if secs > 0.0 { r.points.len() as f64 / secs } else { 0.0 }
    )?;
    for (p, t) in &r.transitions {
        let label: Vec<String> = r.points[*p]
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect();
        writeln!(
            out,
            "  point {p}{}{}",
            if label.is_empty() { "" } else { ": " },
            label.join(", ")
        )?;
        for rung in &t.rungs {
            writeln!(
                out,
                "    {:>7} <-> {:<7} up {:.3} m/s (predicted {:.3}), down {:.3} m/s (predicted {:.3}), hysteresis {:.3} m/s",
                rung.lower_name, rung.upper_name, rung.up_speed, rung.predicted_up, rung.down_speed, rung.predicted_down, rung.hysteresis
            )?;
        }
        if let Some(h) = &t.halted {
            writeln!(out, "    halted: {h}")?;
        }
    }
    let falls = r.costs.iter().filter(|(_, c)| c.fell).count();
    if !r.costs.is_empty() {
        writeln!(
            out,
            "  cost table: {} steady runs, {falls} fell",
            r.costs.len()
        )?;
    }
    Ok(())
}
