//! `quadgait batch`: many scenarios on a rayon pool, every failure collected and reported.

use crate::ExitCode;
use crate::{panic_message, CliError};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use quadgait_scenario::write::{create_dir, write_atomic};
use quadgait_scenario::{
    Plan, ScenarioError, EVENTS_FILE, SCENARIO_FILE, SUMMARY_FILE, TRACE_FILE,
};
use rayon::prelude::*;
use std::collections::HashMap;
use std::io::{self, IsTerminal, Write};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::time::{Duration, Instant};

/// `K/N`: run the scenarios whose index in the sorted list is `K mod N`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Shard {
    /// This shard, 0-based, `< count`.
    pub index: usize,
    /// Number of shards, `>= 1`.
    pub count: usize,
}

impl FromStr for Shard {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("must be K/N with 0 <= K < N, for example 0/4; got \"{s}\"");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

/// One entry of the batch: a file and what became of it.
struct Entry {
    file: PathBuf,
    outcome: Outcome,
}

enum Outcome {
    Pending(Box<Plan>),
    Done(Done),
    /// `--resume` found its folder complete, from this very scenario.
    Complete(PathBuf),
    /// Not run, or stopped, because of an interrupt.
    Interrupted,
    Failed(String),
}

struct Done {
    name: String,
    dir: PathBuf,
    halted: bool,
    duration: f64,
    switches: usize,
    falls: u32,
    mean_speed: f64,
    wall: Duration,
}

fn is_scenario_file(p: &Path) -> bool {
    p.is_file()
        && p.extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("toml") || e.eq_ignore_ascii_case("json"))
}

/// Expands folders into their scenario files. Unreadable inputs become failed entries.
fn expand(inputs: &[PathBuf]) -> (Vec<PathBuf>, Vec<Entry>) {
    let mut files = Vec::new();
    let mut failed = Vec::new();
    for input in inputs {
        if input.is_dir() {
            match std::fs::read_dir(input) {
                Ok(rd) => {
                    let before = files.len();
                    for e in rd.flatten() {
                        let p = e.path();
                        if is_scenario_file(&p) {
                            files.push(p);
                        }
                    }
                    if files.len() == before {
                        failed.push(Entry {
                            file: input.clone(),
                            outcome: Outcome::Failed(format!(
                                "{}: no scenario files (*.toml, *.json) in this folder",
                                input.display()
                            )),
                        });
                    }
                }
                Err(e) => failed.push(Entry {
                    file: input.clone(),
                    outcome: Outcome::Failed(format!("cannot read {}: {e}", input.display())),
                }),
            }
        } else {
            // A missing or unreadable file fails when it is read, like any other.
            files.push(input.clone());
        }
    }
    files.sort();
    files.dedup();
    (files, failed)
}

fn message(file: &Path, e: &ScenarioError) -> String {
    match e {
        // These name the file already.
        ScenarioError::Read { .. } | ScenarioError::Syntax(_) | ScenarioError::Invalid(_) => {
            e.to_string()
        }
        _ => format!("{}: {e}", file.display()),
    }
}

/// Whether `dir` already holds this scenario's run, complete: its `summary.json` records
/// the same scenario (every parameter) and every file the scenario's `[output]` asks for
/// is there. A folder is only ever swapped in whole, so these files are one run. Without
/// `summary.json` there is no telling: not complete.
pub(crate) fn is_complete(dir: &Path, plan: &Plan) -> bool {
    let out = &plan.scenario().output;
    if !out.summary {
        return false;
    }
    let Ok(text) = std::fs::read(dir.join(SUMMARY_FILE)) else {
        return false;
    };
    let Ok(summary) = serde_json::from_slice::<serde_json::Value>(&text) else {
        return false;
    };
    let Ok(want) = serde_json::to_value(plan.scenario()) else {
        return false;
    };
    let files = [
        (out.trace, TRACE_FILE),
        (out.events, EVENTS_FILE),
        (out.scenario, SCENARIO_FILE),
    ];
    summary.get("scenario") == Some(&want)
        && files
            .iter()
            .all(|(asked, f)| !*asked || dir.join(f).is_file())
}

/// Runs one parsed scenario into `root/<name>/`, streamed to disk.
fn run_one(file: &Path, plan: &Plan, root: &Path) -> Outcome {
    let start = Instant::now();
    let dir = root.join(&plan.scenario().name);
    let work = || -> Result<Done, ScenarioError> {
        // The folder is taken (and checked writable) before the run, replaced whole after.
        let folder = quadgait_scenario::folder::RunFolder::begin(&dir)?;
        let stop = crate::interrupt::requested;
        let watch = quadgait_scenario::Watch {
            stop: Some(&stop),
            progress: None,
        };
        let sum = quadgait_scenario::run_to_folder(plan, folder, watch)?.summary;
        Ok(Done {
            name: sum.name.clone(),
            dir: dir.clone(),
            halted: sum.run.halted.is_some(),
            duration: sum.run.duration,
            switches: sum.run.switches.len(),
            falls: sum.run.falls,
            mean_speed: sum.run.mean_speed,
            wall: start.elapsed(),
        })
    };
    match catch_unwind(AssertUnwindSafe(work)) {
        Ok(Ok(d)) => Outcome::Done(d),
        Ok(Err(ScenarioError::Interrupted { .. })) => Outcome::Interrupted,
        Ok(Err(e)) => Outcome::Failed(message(file, &e)),
        Err(p) => Outcome::Failed(format!(
            "{}: internal error (a bug in quadgait): {}",
            file.display(),
            panic_message(p.as_ref())
        )),
    }
}

/// The line printed when an entry has finished (`None`: nothing to print).
fn line(e: &Entry) -> Option<String> {
    match &e.outcome {
        Outcome::Done(d) => Some(format!(
            "{}  {} -> {}  {} s, {} switch{}, {} fall{}, mean {} m/s, {:.3} s",
            if d.halted { "fell" } else { "ok  " },
            e.file.display(),
            d.dir.display(),
            d.duration,
            d.switches,
            if d.switches == 1 { "" } else { "es" },
            d.falls,
            if d.falls == 1 { "" } else { "s" },
            if d.mean_speed.is_finite() {
                format!("{:.3}", d.mean_speed)
            } else {
                "-".into()
            },
            d.wall.as_secs_f64()
        )),
        Outcome::Complete(dir) => Some(format!(
            "done  {} -> {}  complete already (--resume)",
            e.file.display(),
            dir.display()
        )),
        Outcome::Failed(m) => Some(format!("fail  {m}")),
        Outcome::Pending(_) | Outcome::Interrupted => None,
    }
}

/// What a sharded batch writes beside its scenario folders, so that `quadgait merge` can
/// tell every shard is there: `batch-shard-K-of-N.json`.
#[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct ShardManifest {
    /// This shard, 0-based.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
    /// The whole sorted list of scenario files the shards split.
    pub files: Vec<String>,
    /// The scenario folders this shard wrote (or found complete), by name.
    pub scenarios: Vec<String>,
    /// The files of this shard that failed, with why.
    pub failed: Vec<String>,
}

/// File name of the manifest of batch shard `k` of `n`.
pub(crate) fn manifest_file(k: usize, n: usize) -> String {
    format!("batch-shard-{k}-of-{n}.json")
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn cmd_batch(
    inputs: &[PathBuf],
    jobs: Option<u32>,
    root: &Path,
    shard: Option<Shard>,
    allow_fall: bool,
    resume: bool,
    out: &mut impl Write,
) -> Result<ExitCode, CliError> {
    let threads = match jobs {
        Some(j) => j as usize,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| CliError::Msg(format!("cannot start {threads} worker threads: {e}")))?;

    let (all_files, mut entries) = expand(inputs);
    let files: Vec<PathBuf> = match shard {
        Some(sh) => all_files
            .iter()
            .enumerate()
            .filter(|(i, _)| i % sh.count == sh.index)
            .map(|(_, f)| f.clone())
            .collect(),
        None => all_files.clone(),
    };
    let start = Instant::now();

    // Parse everything first (cheap), so that duplicate names are caught before any run.
    let parsed: Vec<Entry> = pool.install(|| {
        files
            .par_iter()
            .map(|f| Entry {
                file: f.clone(),
                outcome: match catch_unwind(AssertUnwindSafe(|| Plan::from_path(f))) {
                    Ok(Ok(s)) => Outcome::Pending(Box::new(s)),
                    Ok(Err(e)) => Outcome::Failed(message(f, &e)),
                    Err(p) => Outcome::Failed(format!(
                        "{}: internal error (a bug in quadgait): {}",
                        f.display(),
                        panic_message(p.as_ref())
                    )),
                },
            })
            .collect()
    });
    let mut parsed = parsed;
    let mut owner: HashMap<String, PathBuf> = HashMap::new();
    for e in &mut parsed {
        if let Outcome::Pending(s) = &e.outcome {
            let dir = root.join(&s.scenario().name);
            if let Some(first) = owner.get(&s.scenario().name) {
                e.outcome = Outcome::Failed(format!(
                    "{}: scenario name \"{}\" is also used by {} (both would write {})",
                    e.file.display(),
                    s.scenario().name,
                    first.display(),
                    dir.display()
                ));
                continue;
            }
            owner.insert(s.scenario().name.clone(), e.file.clone());
            if resume && is_complete(&dir, s) {
                e.outcome = Outcome::Complete(dir);
            }
        }
    }

    let pending = parsed
        .iter()
        .filter(|e| matches!(e.outcome, Outcome::Pending(_)))
        .count();
    let target = if io::stderr().is_terminal() {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    };
    let bar = ProgressBar::with_draw_target(Some(pending as u64), target);
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} scenarios, {elapsed} (eta {eta})")
    {
        bar.set_style(style);
    }
    // Each line is printed as its scenario finishes (cluster logs show progress): the
    // workers send them to this thread, which owns stdout.
    let mut write_error = None;
    let (tx, rx) = std::sync::mpsc::channel::<String>();
    for e in &parsed {
        if let (Outcome::Complete(_) | Outcome::Failed(_), Some(l)) = (&e.outcome, line(e)) {
            let _ = tx.send(l);
        }
    }
    std::thread::scope(|scope| {
        let work = &mut parsed;
        let bar = &bar;
        scope.spawn(move || {
            pool.install(|| {
                work.par_iter_mut().for_each_with(tx, |tx, e| {
                    if let Outcome::Pending(plan) = &e.outcome {
                        e.outcome = if crate::interrupt::requested() {
                            Outcome::Interrupted
                        } else {
                            run_one(&e.file, plan, root)
                        };
                        bar.inc(1);
                        if let Some(l) = line(e) {
                            let _ = tx.send(l);
                        }
                    }
                })
            })
        });
        for l in rx {
            if write_error.is_none() {
                if let Err(err) = bar.suspend(|| writeln!(out, "{l}").and_then(|_| out.flush())) {
                    write_error = Some(err);
                }
            }
        }
    });
    bar.finish_and_clear();
    if let Some(e) = write_error {
        return Err(e.into());
    }
    let wall = start.elapsed();

    if let Some(sh) = shard {
        let manifest = ShardManifest {
            index: sh.index,
            count: sh.count,
            files: all_files.iter().map(|f| f.display().to_string()).collect(),
            scenarios: parsed
                .iter()
                .filter_map(|e| match &e.outcome {
                    Outcome::Done(d) => Some(d.name.clone()),
                    Outcome::Complete(dir) => {
                        dir.file_name().map(|n| n.to_string_lossy().into_owned())
                    }
                    _ => None,
                })
                .collect(),
            failed: parsed
                .iter()
                .filter_map(|e| match &e.outcome {
                    Outcome::Failed(m) => Some(m.clone()),
                    _ => None,
                })
                .collect(),
        };
        let interrupted = parsed
            .iter()
            .any(|e| matches!(e.outcome, Outcome::Interrupted));
        // An interrupted shard is not whole: no manifest, so merge says it is missing.
        if !interrupted {
            create_dir(root)?;
            let text = serde_json::to_string_pretty(&manifest)
                .map_err(|e| CliError::Msg(format!("shard manifest: {e}")))?;
            let path = root.join(manifest_file(sh.index, sh.count));
            write_atomic(&path, |w| writeln!(w, "{text}"))?;
        }
    }

    entries.extend(parsed);
    let (mut ok, mut fell, mut complete, mut stopped) = (0usize, 0usize, 0usize, 0usize);
    let mut failures = Vec::new();
    for e in &entries {
        match &e.outcome {
            Outcome::Done(d) if d.halted => fell += 1,
            Outcome::Done(_) => ok += 1,
            Outcome::Complete(_) => complete += 1,
            Outcome::Interrupted => stopped += 1,
            Outcome::Failed(m) => failures.push(m.clone()),
            Outcome::Pending(_) => failures.push(format!("{}: was not run", e.file.display())),
        }
    }
    let total = entries.len();
    let secs = wall.as_secs_f64();
    let resumed = if resume {
        format!(", {complete} complete already")
    } else {
        String::new()
    };
    let cut = if stopped > 0 {
        format!(", {stopped} not finished ({})", crate::interrupt::name())
    } else {
        String::new()
    };
    writeln!(
        out,
        "batch: {total} scenario{}, {ok} ok, {fell} stopped early (fall, slip or divergence), {} failed{resumed}{cut}, {:.3} s on {threads} thread{} ({:.1} scenarios/s)",
        if total == 1 { "" } else { "s" },
        failures.len(),
        secs,
        if threads == 1 { "" } else { "s" },
        if secs > 0.0 { (ok + fell) as f64 / secs } else { 0.0 }
    )?;
    out.flush()?;
    let mut err = io::stderr().lock();
    for m in &failures {
        let _ = writeln!(err, "error: {m}");
    }
    if stopped > 0 {
        let _ = writeln!(
            err,
            "quadgait: stopped by {}: {} of {total} scenario{} finished and written whole, {stopped} left nothing; `batch --resume` with the same arguments runs the rest",
            crate::interrupt::name(),
            ok + fell + complete,
            if total == 1 { "" } else { "s" },
        );
        return Ok(crate::interrupt::exit_code());
    }
    if !failures.is_empty() {
        let _ = writeln!(
            err,
            "error: {} of {total} scenario{} failed",
            failures.len(),
            if total == 1 { "" } else { "s" }
        );
        return Ok(ExitCode::FAILURE);
    }
    if fell > 0 && !allow_fall {
        let _ = writeln!(
            err,
            "error: {fell} of {total} scenario{} stopped early; their files are written; --allow-fall exits 0",
            if total == 1 { "" } else { "s" }
        );
        return Ok(ExitCode::from(crate::EXIT_FELL));
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::Shard;

    #[test]
    fn shards_parse_and_reject_nonsense() {
        assert_eq!(
            "1/4".parse::<Shard>().unwrap(),
            Shard { index: 1, count: 4 }
        );
        for bad in ["4/4", "1/0", "x/2", "3", "-1/2"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }
}
