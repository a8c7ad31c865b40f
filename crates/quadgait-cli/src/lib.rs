//! `quadgait`: run, batch and check scenario files of the Ito-Yuasa-Ito (1996) quadruped
//! model, and draw the paper's figures.
//!
//! ```text
//! quadgait run [SCENARIO.toml] [-o DIR]        one scenario (default: the embedded ramp)
//! quadgait run --preset dog [SCENARIO.toml]    the same on an animal preset
//! quadgait presets                             the animal presets, with mass and Y_d
//! quadgait batch FILES...|DIR [-j N] [-o DIR]  many scenarios on all cores
//! quadgait check SCENARIO.toml                 validate without running
//! quadgait figures [-o DIR]                    the paper's figures as SVG
//! quadgait animate RUN_DIR [-o FILE.html]      a run as one offline HTML animation
//! quadgait plot RUN_DIR [-o DIR]               a run's speed, hip angles, footfalls, energies as SVG
//! quadgait sweep SWEEP.toml [-j N] [-o DIR]    gait maps and cost tables over a grid
//! quadgait merge DIRS... -o DIR                join the outputs of --shard runs
//! ```
//!
//! Errors are one line on stderr, `error: ...`, with a non-zero exit code; a closed pipe on
//! stdout (`quadgait run | head`) is not an error.

mod batch;
mod interrupt;
mod merge;
mod progress;
mod report;
mod sweep;

use clap::CommandFactory;
use clap::{Parser, Subcommand};
use quadgait_scenario::{write::create_dir, Plan, Scenario, ScenarioError};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Simulate the Ito, Yuasa & Ito (1996) quadruped: CPG, trunk control and energy-based
/// gait transitions (walk, trot, gallop).
#[derive(Debug, Parser)]
#[command(name = "quadgait", version)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run one scenario and print its gait switches, speeds, falls and energies.
    ///
    /// Without a file, runs the embedded default: the default body on a speed ramp
    /// 0.5 -> 12 -> 0.5 m/s (walk -> trot -> gallop -> trot -> walk).
    ///
    /// With --preset NAME (chipmunk, dog, horse, pony; `quadgait presets` lists them), the
    /// parameters start from that animal's file (presets/NAME.toml) and the scenario's own
    /// keys go on top; a scenario whose `preset` key names another animal is an error.
    /// Without a file, the ramp's speeds are scaled by sqrt(Y_d / 1.2 m) (the same Froude
    /// numbers, so the same four switches), in out/default-ramp-NAME.
    Run {
        /// Scenario file (TOML, or JSON if it ends in .json). Default: the embedded ramp.
        scenario: Option<PathBuf>,
        /// Animal preset the parameters start from: chipmunk, dog, horse (the defaults) or
        /// pony.
        #[arg(long, value_name = "NAME")]
        preset: Option<String>,
        /// Output folder; by default `out/<scenario name>`.
        #[arg(short, long, value_name = "DIR")]
        output: Option<PathBuf>,
        /// Exit 0 when the run stops early (a fall, a slip, a diverged state); without it
        /// such a run exits with status 3 (its files are written either way).
        #[arg(long)]
        allow_fall: bool,
        /// Also write the run's animation, as `quadgait animate` does, beside the output
        /// folder: DIR.html (out/<scenario name>.html by default).
        #[arg(long)]
        animate: bool,
    },
    /// Write one self-contained HTML file that plays a run: side view, footfalls, speed.
    ///
    /// RUN_DIR is a folder `quadgait run` wrote (trace.csv, summary.json). The page needs
    /// no network (inline SVG and JavaScript; open it in any browser): the trunk and the
    /// four legs (stance thick with a filled foot, swing thin; left legs solid, right legs
    /// dashed), the ground force on each foot as an arrow scaled to body weight, the
    /// ground marked every metre and the camera on the trunk; a scrolling footfall
    /// diagram; the commanded and measured speed over the whole run with the gait bands
    /// and switches. Keys: space plays and pauses, left and right arrows step 0.1 s (with
    /// shift 1 s), up and down change the playback speed (0.1x to 4x), Home and End; click
    /// or drag the timeline to jump. A run that stopped early (a fall) plays up to its
    /// end, and the page says so. Frames are the trace's rows at --fps per second of model
    /// time, at most 8000 in all (a long run gets fewer per second), so the file stays
    /// under 2 MB (about 0.7 MB for the default ramp).
    Animate {
        /// The run folder (for example out/default-ramp).
        run_dir: PathBuf,
        /// The HTML file to write [default: RUN_DIR.html, beside the folder: a run folder
        /// holds only a run's own files].
        #[arg(short, long, value_name = "FILE.html")]
        output: Option<PathBuf>,
        /// Frames per second of model time.
        #[arg(long, value_name = "N", default_value_t = 50.0)]
        fps: f64,
    },
    /// Draw SVG figures of a run: speed.svg (commanded and measured speed, gait bands,
    /// switches beside their predictions), hip_angles.svg, footfall.svg, energy.svg, and
    /// for a run longer than 20 s one switch_K_FROM_to_TO.svg per switch, zoomed to 2.5 s
    /// either side.
    Plot {
        /// The run folder (for example out/default-ramp).
        run_dir: PathBuf,
        /// Output folder [default: RUN_DIR-plots, beside the run folder].
        #[arg(short, long, value_name = "DIR")]
        output: Option<PathBuf>,
    },
    /// Run many scenarios in parallel; one failure never stops the others.
    Batch {
        /// Scenario files, or folders whose *.toml and *.json files are all run.
        #[arg(required = true, value_name = "FILES...|DIR")]
        inputs: Vec<PathBuf>,
        /// Parallel jobs [default: the number of CPUs].
        #[arg(short, long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=4096))]
        jobs: Option<u32>,
        /// Output folder; each scenario writes `DIR/<scenario name>/`.
        #[arg(short, long, value_name = "DIR", default_value = "out")]
        output: PathBuf,
        /// Run only every N-th scenario of the sorted list, starting at K (0-based), for
        /// job arrays: `--shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT`.
        #[arg(long, value_name = "K/N")]
        shard: Option<batch::Shard>,
        /// Exit 0 when runs stop early (falls, slips); without it the batch exits with
        /// status 3 if any did (1 if any failed).
        #[arg(long)]
        allow_fall: bool,
        /// Skip the scenarios whose output folder already holds their complete run (its
        /// summary.json records the same scenario): after an interrupt, run the rest.
        #[arg(long)]
        resume: bool,
    },
    /// List the animal presets (presets/*.toml): name, mass, leg length Y_d, swing time and
    /// the trot's speed of least energy.
    Presets,
    /// Validate a scenario or sweep file without running it.
    Check {
        /// Scenario or sweep file (TOML, or JSON if it ends in .json); a file with a grid,
        /// transition_map, cost_table or base section is checked as a sweep.
        scenario: PathBuf,
    },
    /// Draw the paper's figures (docs/MODEL.md section 13) and footfall diagrams as SVG,
    /// or with --validation the model beside animal data (VALIDATION.md).
    Figures {
        /// Output folder [default: out/figures, or out/validation with --validation].
        #[arg(short, long, value_name = "DIR")]
        output: Option<PathBuf>,
        /// Draw the validation figures (validation_froude.svg, validation_energy.svg,
        /// validation_timing.svg: transitions, energy and gait timing beside the published
        /// animal data of docs/data/) instead of the paper's.
        #[arg(long)]
        validation: bool,
    },
    /// Map the gait transitions up and down and the cost of each gait over a parameter
    /// grid (transition_map.csv, cost_table.csv, sweep.json, gait_map.svg,
    /// energy_speed.svg).
    Sweep {
        /// Sweep file (TOML, or JSON if it ends in .json); see sweeps/ for examples.
        sweep: PathBuf,
        /// Parallel jobs [default: the number of CPUs].
        #[arg(short, long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=4096))]
        jobs: Option<u32>,
        /// Output folder; by default `out/<sweep name>`.
        #[arg(short, long, value_name = "DIR")]
        output: Option<PathBuf>,
        /// Run only every N-th run of the sweep, starting at K (0-based), and write its
        /// results as DIR/sweep-shard-K-of-N.json for `quadgait merge`.
        #[arg(long, value_name = "K/N")]
        shard: Option<batch::Shard>,
        /// Continue an interrupted sweep: the runs its journal (DIR/sweep-progress.jsonl,
        /// or the shard's) holds are not run again; a sweep whose outputs are complete is
        /// not run at all. Without it a sweep starts afresh.
        #[arg(long)]
        resume: bool,
    },
    /// Join the outputs of sharded runs: sweep shards into the sweep's tables, batch
    /// shard folders into one folder with an index.csv.
    Merge {
        /// Shard folders (or sweep-shard-*.json files).
        #[arg(required = true, value_name = "DIRS...")]
        inputs: Vec<PathBuf>,
        /// Output folder.
        #[arg(short, long, value_name = "DIR")]
        output: PathBuf,
    },
}

/// Why a command stopped.
#[derive(Debug)]
pub(crate) enum CliError {
    /// A one-line message for `error: ...`.
    Msg(String),
    /// Stdout was closed by its reader: stop quietly, successfully.
    Pipe,
}

impl From<io::Error> for CliError {
    fn from(e: io::Error) -> Self {
        if e.kind() == io::ErrorKind::BrokenPipe {
            Self::Pipe
        } else {
            Self::Msg(format!("cannot write to stdout: {e}"))
        }
    }
}

impl From<ScenarioError> for CliError {
    fn from(e: ScenarioError) -> Self {
        Self::Msg(e.to_string())
    }
}

/// A command's exit status: 0 done, 1 an error, 2 a usage error, 3 a run that stopped
/// early, 130 / 143 stopped by SIGINT / SIGTERM, 101 a bug.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ExitCode(pub u8);

impl ExitCode {
    /// Done.
    pub const SUCCESS: Self = Self(0);
    /// An error (bad input, unwritable output, a failed batch member).
    pub const FAILURE: Self = Self(1);
}

impl From<u8> for ExitCode {
    fn from(code: u8) -> Self {
        Self(code)
    }
}

/// Runs the command line `args` (the program name first, as `std::env::args_os` gives
/// it) and returns its exit status: the `quadgait` binary, and the `quadgait` command a
/// `pip install` puts on the path (through the Python extension), are this function.
/// Output goes to this process's stdout and stderr. It installs SIGINT and SIGTERM
/// handlers for the rest of the process (a second signal ends the process).
pub fn run<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let args: Vec<std::ffi::OsString> = args.into_iter().map(Into::into).collect();
    // A bug must still end in one line, not a backtrace; the caller's hook comes back after.
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(|info| {
        let msg = panic_message(info.payload());
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        let _ = writeln!(
            io::stderr(),
            "error: internal error (a bug in quadgait, please report it): {msg}{at}"
        );
    }));
    let code = run_args(&args);
    std::panic::set_hook(previous);
    code
}

fn run_args(args: &[std::ffi::OsString]) -> ExitCode {
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => return usage_error(e, args),
    };
    if let Err(e) = interrupt::install() {
        let _ = writeln!(
            io::stderr(),
            "warning: cannot catch SIGINT/SIGTERM ({e}): an interrupt kills the command at once"
        );
    }
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| dispatch(cli)));
    match result {
        Ok(Ok(code)) => code,
        Ok(Err(CliError::Pipe)) => ExitCode::SUCCESS,
        Ok(Err(CliError::Msg(m))) => {
            let _ = writeln!(io::stderr(), "error: {m}");
            ExitCode::FAILURE
        }
        // The hook has printed the one-line message.
        Err(_) => ExitCode::from(101),
    }
}

/// The text of a panic payload.
pub(crate) fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

/// Help and version go to stdout with success; a usage error is one line on stderr.
fn usage_error(e: clap::Error, args: &[std::ffi::OsString]) -> ExitCode {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            let _ = e.print();
            ExitCode::SUCCESS
        }
        // `quadgait` alone: the help, on stderr, as a usage error.
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            let _ = e.print();
            ExitCode::from(2)
        }
        kind => {
            use clap::error::{ContextKind, ContextValue};
            // Point to the help of the subcommand the user typed, if any.
            let sub = args
                .iter()
                .skip(1)
                .map(|a| a.to_string_lossy())
                .find(|a| !a.starts_with('-'))
                .map(|a| a.into_owned());
            let help = match sub {
                Some(s) if Cli::command().find_subcommand(&s).is_some() => {
                    format!("quadgait {s} --help")
                }
                _ => "quadgait --help".to_string(),
            };
            let line = if kind == ErrorKind::MissingRequiredArgument {
                // clap lists the missing arguments on the lines after its first.
                let missing = match e.get(ContextKind::InvalidArg) {
                    Some(ContextValue::Strings(v)) => v.join(", "),
                    Some(ContextValue::String(v)) => v.clone(),
                    _ => String::new(),
                };
                let s = if missing.contains(", ") { "s" } else { "" };
                format!("missing required argument{s} {missing}")
            } else {
                let text = e.render().to_string();
                let first = text
                    .lines()
                    .map(str::trim)
                    .find(|l| !l.is_empty())
                    .unwrap_or("invalid arguments")
                    .to_string();
                first.strip_prefix("error: ").unwrap_or(&first).to_string()
            };
            let _ = writeln!(io::stderr(), "error: {line} (see `{help}`)");
            ExitCode::from(2)
        }
    }
}

fn dispatch(cli: Cli) -> Result<ExitCode, CliError> {
    let stdout = io::stdout();
    let mut out = stdout.lock();
    match cli.command {
        Command::Run {
            scenario,
            preset,
            output,
            allow_fall,
            animate,
        } => cmd_run(
            scenario.as_deref(),
            preset.as_deref(),
            output,
            allow_fall,
            animate,
            &mut out,
        ),
        Command::Animate {
            run_dir,
            output,
            fps,
        } => {
            let file = output.unwrap_or_else(|| beside(&run_dir, ".html"));
            cmd_animate(&run_dir, &file, fps, &mut out)
        }
        Command::Plot { run_dir, output } => {
            let dir = output.unwrap_or_else(|| beside(&run_dir, "-plots"));
            let paths = quadgait_figures::run_plots::write(&run_dir, &dir)
                .map_err(|e| CliError::Msg(e.to_string()))?;
            for p in &paths {
                writeln!(out, "{}", p.display())?;
            }
            writeln!(
                out,
                "{} figures of {} in {}",
                paths.len(),
                run_dir.display(),
                dir.display()
            )?;
            out.flush()?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Presets => cmd_presets(&mut out),
        Command::Batch {
            inputs,
            jobs,
            output,
            shard,
            allow_fall,
            resume,
        } => batch::cmd_batch(&inputs, jobs, &output, shard, allow_fall, resume, &mut out),
        Command::Check { scenario } => cmd_check(&scenario, &mut out),
        Command::Figures { output, validation } => {
            let default = if validation {
                "out/validation"
            } else {
                "out/figures"
            };
            let dir = output.unwrap_or_else(|| PathBuf::from(default));
            cmd_figures(&dir, validation, &mut out)
        }
        Command::Sweep {
            sweep,
            jobs,
            output,
            shard,
            resume,
        } => sweep::cmd_sweep(&sweep, jobs, output, shard, resume, &mut out),
        Command::Merge { inputs, output } => merge::cmd_merge(&inputs, &output, &mut out),
    }
}

/// Exit status of a run or batch that stopped early (a fall, a slip, a diverged state)
/// without `--allow-fall`: distinct from a usage error (2) and a failure (1).
pub(crate) const EXIT_FELL: u8 = 3;

fn cmd_run(
    file: Option<&Path>,
    preset: Option<&str>,
    output: Option<PathBuf>,
    allow_fall: bool,
    animate: bool,
    out: &mut impl Write,
) -> Result<ExitCode, CliError> {
    // Parsed and validated once, into the plan the run steps from.
    let plan = match (file, preset) {
        // A bare name that is not a file names a shipped scenario.
        (Some(p), None) if shipped_name(p).is_some() => {
            let name = shipped_name(p).unwrap_or_default();
            match quadgait_scenario::shipped(&name) {
                Some(s) => Plan::new(s?)?,
                None => {
                    return Err(CliError::Msg(format!(
                        "{name}: no such file, nor a shipped scenario ({})",
                        quadgait_scenario::shipped_names().join(", ")
                    )))
                }
            }
        }
        (Some(p), preset) => Plan::from_path_with_preset(p, preset)?,
        (None, None) => Plan::new(Scenario::default_ramp())?,
        (None, Some(name)) => Plan::new(
            Scenario::default_ramp_preset(name)
                .map_err(|e| CliError::Msg(format!("--preset: {e}")))?,
        )?,
    };
    let dir = output.unwrap_or_else(|| Path::new("out").join(&plan.scenario().name));
    // Fail before simulating if the folder cannot be written or another run holds it;
    // the run goes in whole or not at all, streamed to disk as it goes.
    let folder = quadgait_scenario::folder::RunFolder::begin(&dir)?;
    let start = Instant::now();
    let bar = progress::RunProgress::new(plan.scenario().dt);
    let stop = interrupt::requested;
    let mut on_block = |taken, planned| bar.update(taken, planned);
    let watch = quadgait_scenario::Watch {
        stop: Some(&stop),
        progress: Some(&mut on_block),
    };
    let written = match quadgait_scenario::run_to_folder(&plan, folder, watch) {
        Ok(w) => w,
        Err(ScenarioError::Interrupted {
            time,
            steps,
            planned,
        }) => {
            bar.finish();
            let _ = writeln!(
                io::stderr(),
                "quadgait: stopped by {} at t = {time} s ({steps} of {planned} steps); nothing written, {} left as it was",
                interrupt::name(),
                dir.display()
            );
            return Ok(interrupt::exit_code());
        }
        Err(e) => return Err(e.into()),
    };
    bar.finish();
    let total = start.elapsed();
    report::print_run(out, &written.summary, &dir, &written.files, total)?;
    out.flush()?;
    if animate {
        cmd_animate(&dir, &beside(&dir, ".html"), animate::DEFAULT_FPS, out)?;
    }
    if let (Some(h), false) = (&written.summary.run.halted, allow_fall) {
        let _ = writeln!(
            io::stderr(),
            "error: the run stopped at t = {} s ({}); its files are written; --allow-fall exits 0",
            h.time,
            h.reason
        );
        return Ok(ExitCode::from(EXIT_FELL));
    }
    Ok(ExitCode::SUCCESS)
}

use quadgait_figures::animate;

/// The path beside folder `dir` named after it with `suffix`: `out/run` -> `out/run.html`.
pub(crate) fn beside(dir: &Path, suffix: &str) -> PathBuf {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .filter(|n| n != "." && n != "..")
        .unwrap_or_else(|| "run".into());
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() && dir.file_name().is_some() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    parent.join(format!("{name}{suffix}"))
}

/// Writes the animation of the run in `dir` to `file` (complete or not at all: a
/// temporary file renamed into place).
fn cmd_animate(
    dir: &Path,
    file: &Path,
    fps: f64,
    out: &mut impl Write,
) -> Result<ExitCode, CliError> {
    let a = animate::render(dir, fps).map_err(|e| CliError::Msg(e.to_string()))?;
    if let Some(parent) = file.parent().filter(|p| !p.as_os_str().is_empty()) {
        create_dir(parent)?;
    }
    quadgait_figures::write_atomic(file, a.html.as_bytes())
        .map_err(|e| CliError::Msg(e.to_string()))?;
    writeln!(
        out,
        "animation: {} ({:.2} MB: {} frames of {} trace rows, {} per second of model time)",
        file.display(),
        a.html.len() as f64 / 1e6,
        a.frames,
        a.trace_rows,
        (a.fps * 100.0).round() / 100.0
    )?;
    if let Some(h) = &a.halted {
        writeln!(
            out,
            "  the run stopped early at t = {} s ({}): the animation ends there, and says so",
            h.time, h.reason
        )?;
    }
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}

/// `p` as a bare name (no folder, no extension) when no such file exists: the name of a
/// shipped scenario or example sweep.
pub(crate) fn shipped_name(p: &Path) -> Option<String> {
    (!p.exists() && p.components().count() == 1 && p.extension().is_none())
        .then(|| p.to_string_lossy().into_owned())
}

fn cmd_presets(out: &mut impl Write) -> Result<ExitCode, CliError> {
    writeln!(
        out,
        "{:<10} {:>9} {:>8} {:>9} {:>13} {:>9} {:>9} {:>9} {:>9}  file",
        "preset", "mass kg", "Y_d m", "T_sw s", "v0 trot m/s", "w->t", "t->g", "g->t", "t->w"
    )?;
    for (name, _) in quadgait_scenario::PRESETS {
        let p = quadgait_scenario::preset_params(name)?;
        let model =
            quadgait_core::Model::new(p.clone()).map_err(|e| CliError::Msg(e.to_string()))?;
        let gait = |n: &str| p.gaits.index_of(n).and_then(quadgait_core::GaitIndex::new);
        let v0 = gait("trot").map_or(f64::NAN, |g| model.optimal_speed(g));
        // The switch speeds of docs/MODEL.md section 8, m/s.
        let up = |n: &str| gait(n).map_or(f64::NAN, |g| model.predicted_switch_speeds(g).0);
        let down = |n: &str| gait(n).map_or(f64::NAN, |g| model.predicted_switch_speeds(g).1);
        writeln!(
            out,
            "{name:<10} {:>9} {:>8} {:>9.4} {:>13.4} {:>9.4} {:>9.4} {:>9.4} {:>9.4}  presets/{name}.toml",
            p.body.mass,
            p.control.height,
            p.cpg.swing_time,
            v0,
            up("walk"),
            up("trot"),
            down("gallop"),
            down("trot")
        )?;
    }
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}

/// Whether `file` holds a sweep rather than a scenario: it has one of the sweep's own
/// sections (`grid`, `transition_map`, `cost_table`) or a `base`.
fn is_sweep_file(file: &Path) -> bool {
    let Ok(text) = std::fs::read_to_string(file) else {
        return false;
    };
    let keys: Vec<String> =
        if quadgait_scenario::Format::of(file) == quadgait_scenario::Format::Json {
            serde_json::from_str::<serde_json::Map<String, serde_json::Value>>(&text)
                .map(|m| m.keys().cloned().collect())
                .unwrap_or_default()
        } else {
            toml::from_str::<toml::Table>(&text)
                .map(|t| t.keys().cloned().collect())
                .unwrap_or_default()
        };
    keys.iter().any(|k| {
        matches!(
            k.as_str(),
            "grid" | "transition_map" | "cost_table" | "base"
        )
    })
}

fn cmd_check(file: &Path, out: &mut impl Write) -> Result<ExitCode, CliError> {
    if is_sweep_file(file) {
        let s = quadgait_sweep::Sweep::from_path(file)?;
        let mut experiments = Vec::new();
        if s.transition_map.is_some() {
            experiments.push("transition map");
        }
        if s.cost_table.is_some() {
            experiments.push("cost table");
        }
        writeln!(
            out,
            "ok: {}: sweep \"{}\", {} grid point{} ({}), {} task{}",
            file.display(),
            s.name,
            s.num_points(),
            if s.num_points() == 1 { "" } else { "s" },
            experiments.join(" and "),
            s.tasks().len(),
            if s.tasks().len() == 1 { "" } else { "s" }
        )?;
        out.flush()?;
        return Ok(ExitCode::SUCCESS);
    }
    let s = Scenario::from_path(file)?;
    let gait = s
        .gaits
        .get(s.initial_gait())
        .map_or("?", |g| g.name.as_str());
    writeln!(
        out,
        "ok: {}: scenario \"{}\", {} s in {} steps of {} s, speed profile {} (up to {} m/s), starting in {} at {} m/s",
        file.display(),
        s.name,
        s.duration,
        s.steps(),
        s.dt,
        s.speed.kind(),
        s.speed.max_speed(),
        gait,
        s.initial_speed()
    )?;
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}

fn cmd_figures(dir: &Path, validation: bool, out: &mut impl Write) -> Result<ExitCode, CliError> {
    create_dir(dir)?;
    let paths = if validation {
        quadgait_figures::validation::write(dir)
    } else {
        quadgait_figures::write_all(dir)
    }
    .map_err(|e| CliError::Msg(e.to_string()))?;
    for p in &paths {
        writeln!(out, "{}", p.display())?;
    }
    writeln!(out, "{} figures in {}", paths.len(), dir.display())?;
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}
