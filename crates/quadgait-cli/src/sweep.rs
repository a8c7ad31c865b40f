//! `quadgait sweep`: a parameter grid's transition maps and cost tables on all cores, or
//! one shard of it for a scheduler's job array.

use crate::batch::Shard;
use crate::CliError;
use crate::ExitCode;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use quadgait_scenario::write::{create_dir, write_atomic};
use quadgait_sweep::{ShardResults, Sweep, SweepError, SweepResult, TaskResult};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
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

/// The journal of a sweep (or shard) in progress, beside its outputs: a header line with
/// the sweep and the shard, then one line per finished task (`{"task": i, "result": ...}`,
/// `i` its position in the shard's task list). Removed once the outputs are written;
/// `--resume` reads it and runs only the tasks missing from it.
fn journal_file(shard: Option<Shard>) -> String {
    match shard {
        Some(sh) => format!("sweep-shard-{}-of-{}.progress.jsonl", sh.index, sh.count),
        None => "sweep-progress.jsonl".into(),
    }
}

fn journal_header(sweep: &Sweep, index: usize, count: usize) -> serde_json::Value {
    serde_json::json!({ "sweep": sweep, "index": index, "count": count })
}

/// The results a journal holds for this sweep and shard, by task position; empty if the
/// journal is missing or belongs to another sweep. A last line cut short by a kill is
/// ignored (its task runs again).
fn read_journal(path: &Path, header: &serde_json::Value, tasks: usize) -> Vec<Option<TaskResult>> {
    let mut done = vec![None; tasks];
    let Ok(text) = std::fs::read_to_string(path) else {
        return done;
    };
    let mut lines = text.lines();
    let same = lines
        .next()
        .and_then(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .is_some_and(|h| h == *header);
    if !same {
        return done;
    }
    for l in lines {
        let Ok(v) = serde_json::from_str::<serde_json::Value>(l) else {
            continue;
        };
        let (Some(i), Some(r)) = (v.get("task").and_then(|i| i.as_u64()), v.get("result")) else {
            continue;
        };
        if let (Some(slot), Ok(r)) = (
            done.get_mut(i as usize),
            TaskResult::from_json_str(&r.to_string()),
        ) {
            *slot = Some(r);
        }
    }
    done
}

/// Whether `file` (sweep.json or a shard file) records exactly this sweep (and shard).
fn records_sweep(file: &Path, sweep: &Sweep, shard: Option<Shard>) -> bool {
    let Ok(text) = std::fs::read(file) else {
        return false;
    };
    let Ok(v) = serde_json::from_slice::<serde_json::Value>(&text) else {
        return false;
    };
    let same_shard = shard.is_none_or(|sh| {
        v.get("index").and_then(|i| i.as_u64()) == Some(sh.index as u64)
            && v.get("count").and_then(|i| i.as_u64()) == Some(sh.count as u64)
    });
    same_shard && serde_json::to_value(sweep).ok().as_ref() == v.get("sweep")
}

pub(crate) fn cmd_sweep(
    file: &Path,
    jobs: Option<u32>,
    output: Option<PathBuf>,
    shard: Option<Shard>,
    resume: bool,
    out: &mut impl Write,
) -> Result<ExitCode, CliError> {
    // A bare name that is not a file names an example sweep.
    let sweep = match crate::shipped_name(file) {
        Some(name) => quadgait_sweep::example_sweep(&name).unwrap_or_else(|| {
            let names: Vec<&str> = quadgait_sweep::EXAMPLE_SWEEPS
                .iter()
                .map(|(n, _)| *n)
                .collect();
            Err(SweepError::Read {
                path: file.to_path_buf(),
                source: std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    format!("no such file, nor an example sweep ({})", names.join(", ")),
                ),
            })
        })?,
        None => Sweep::from_path(file)?,
    };
    let dir = output.unwrap_or_else(|| Path::new("out").join(&sweep.name));
    create_dir(&dir)?;
    let threads = jobs.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        |j| j as usize,
    );
    let all = sweep.tasks().len();
    let (index, count) = shard.map_or((0, 1), |sh| (sh.index, sh.count));
    let final_file = match shard {
        Some(sh) => dir.join(shard_file(sh.index, sh.count)),
        None => dir.join(quadgait_sweep::SWEEP_FILE),
    };
    let journal = dir.join(journal_file(shard));
    if resume && !journal.exists() && records_sweep(&final_file, &sweep, shard) {
        writeln!(
            out,
            "sweep {}: complete already in {} (--resume); nothing to run",
            sweep.name,
            final_file.display()
        )?;
        out.flush()?;
        return Ok(ExitCode::SUCCESS);
    }
    let tasks = ShardResults::tasks(&sweep, index, count);
    let header = journal_header(&sweep, index, count);
    let mut done = if resume {
        read_journal(&journal, &header, tasks.len())
    } else {
        vec![None; tasks.len()]
    };
    let resumed = done.iter().filter(|d| d.is_some()).count();
    // The journal is rewritten with what it held, then grows a line per finished task.
    let mut text = header.to_string() + "\n";
    for (i, r) in done.iter().enumerate() {
        if let Some(r) = r {
            text += &serde_json::json!({ "task": i, "result": r }).to_string();
            text.push('\n');
        }
    }
    write_atomic(&journal, |w| w.write_all(text.as_bytes()))?;
    let log = std::fs::OpenOptions::new()
        .append(true)
        .open(&journal)
        .map_err(|e| CliError::Msg(format!("cannot write {}: {e}", journal.display())))?;
    let log = std::sync::Mutex::new(log);
    let todo: Vec<usize> = (0..tasks.len()).filter(|&i| done[i].is_none()).collect();
    let todo_tasks: Vec<_> = todo.iter().map(|&i| tasks[i]).collect();
    let bar = progress_bar(todo.len());
    let start = Instant::now();
    let fresh = quadgait_sweep::run_tasks(
        &sweep,
        &todo_tasks,
        threads,
        |k, r| {
            let line = serde_json::json!({ "task": todo[k], "result": r }).to_string() + "\n";
            if let Ok(mut f) = log.lock() {
                // A journal that cannot grow only costs a rerun of the task on --resume.
                let _ = f.write_all(line.as_bytes());
            }
            bar.inc(1);
        },
        crate::interrupt::requested,
    )?;
    bar.finish_and_clear();
    let ran = fresh.iter().filter(|r| r.is_some()).count();
    for (k, r) in fresh.into_iter().enumerate() {
        if r.is_some() {
            done[todo[k]] = r;
        }
    }
    let finished = done.iter().filter(|d| d.is_some()).count();
    if finished < tasks.len() {
        let _ = writeln!(
            std::io::stderr(),
            "quadgait: stopped by {}: {finished} of {} runs done ({ran} now, {resumed} before), kept in {}; `quadgait sweep {} --resume` (same arguments) runs the rest",
            crate::interrupt::name(),
            tasks.len(),
            journal.display(),
            file.display()
        );
        return Ok(crate::interrupt::exit_code());
    }
    let results: Vec<TaskResult> = done.into_iter().flatten().collect();
    let secs = start.elapsed().as_secs_f64();
    let note = if resumed > 0 {
        format!(" ({resumed} of them from {} before)", journal.display())
    } else {
        String::new()
    };
    match shard {
        Some(sh) => {
            let part = ShardResults {
                sweep: sweep.clone(),
                index: sh.index,
                count: sh.count,
                results,
            };
            let text = part.to_json_string();
            write_atomic(&final_file, |w| w.write_all(text.as_bytes()))?;
            writeln!(
                out,
                "sweep {}: shard {}/{}: {} of {all} runs in {secs:.2} s{note} -> {}\njoin the shards with: quadgait merge {} -o {}",
                sweep.name,
                sh.index,
                sh.count,
                tasks.len(),
                final_file.display(),
                dir.display(),
                dir.display()
            )?;
        }
        None => {
            let result = ShardResults::merge(vec![ShardResults {
                sweep: sweep.clone(),
                index: 0,
                count: 1,
                results,
            }])?;
            let files = write_sweep(&result, &dir)?;
            print_summary(out, &result, all, secs, threads)?;
            if resumed > 0 {
                writeln!(out, "  {resumed} of {all} runs resumed{note}")?;
            }
            for f in files {
                writeln!(out, "  {}", f.display())?;
            }
        }
    }
    drop(log);
    let _ = std::fs::remove_file(&journal);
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
