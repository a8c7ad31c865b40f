//! The simulated data behind Figs. 9-13 and the footfall diagrams.
//!
//! Steady runs (Fig. 9) start from the locked steady state of one gait with switching
//! off; speed-step runs (Figs. 10-13) start likewise in the first gait with switching on
//! and the speed command stepping once. Every step is recorded: time, measured and
//! commanded forward speed, the gait, the four leg angles, and the stance intervals; the
//! gait switches with their time and speed.
//!
//! What each run is (its gait, speed command and duration) is read from the paper's
//! scenario files, `scenarios/*.toml`, embedded in
//! [`quadgait_scenario::PAPER_EXPERIMENTS`]; the model parameters are the caller's (the
//! files set none, so with the defaults each figure shows exactly its file's run).

use crate::FigureError;
use quadgait_core::{Params, Simulator, LEG_NAMES, NUM_LEGS};
use quadgait_scenario::{record_run, PaperExperiment, Scenario, SpeedProfile, PAPER_EXPERIMENTS};

/// A steady run of Fig. 9, read from its scenario file (`scenarios/steady-*.toml`): one
/// gait at one constant speed. The figures run it with switching off, so that each panel
/// shows its gait whatever the parameters (the file leaves the rule on; at the paper's
/// speeds, the gaits' v0, it does not fire).
#[derive(Clone, Debug, PartialEq)]
pub struct SteadySpec {
    /// The scenario's name, for example `steady-walk`.
    pub name: String,
    /// Gait name on the ladder.
    pub gait: String,
    /// Commanded forward speed, m/s.
    pub speed: f64,
    /// Forward speed at t = 0, m/s (the file's `initial.speed`, else the command).
    pub initial_speed: f64,
    /// Simulated time, s.
    pub duration: f64,
}

/// A speed-step run of Figs. 10-13, read from its scenario file: the speed command steps
/// once, with the switching rule as in the parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct StepSpec {
    /// The scenario's name, for example `walk-to-trot`.
    pub name: String,
    /// Paper figure number.
    pub figure: u32,
    /// Initial gait name.
    pub gait: String,
    /// The gait the rule is expected to reach (for titles and checks).
    pub expected: String,
    /// Speed before the step, m/s.
    pub from_speed: f64,
    /// Speed after the step, m/s.
    pub to_speed: f64,
    /// Time of the step, s.
    pub at: f64,
    /// Forward speed at t = 0, m/s (the file's `initial.speed`, else the command).
    pub initial_speed: f64,
    /// Simulated time, s.
    pub duration: f64,
}

impl SteadySpec {
    /// File name of the run's footfall diagram, for example `footfall_walk.svg`.
    pub fn footfall_file(&self) -> String {
        format!("footfall_{}.svg", self.gait)
    }
}

impl StepSpec {
    /// File name of the figure, for example `fig10_walk_to_trot.svg`.
    pub fn file(&self) -> String {
        format!("fig{:02}_{}.svg", self.figure, self.name.replace('-', "_"))
    }

    /// File name of the run's footfall diagram, for example `footfall_walk_to_trot.svg`.
    pub fn footfall_file(&self) -> String {
        format!("footfall_{}.svg", self.name.replace('-', "_"))
    }
}

/// The runs of Figs. 9-13: the steady runs and the speed steps, in figure order.
#[derive(Clone, Debug, PartialEq)]
pub struct PaperRuns {
    /// Fig. 9: walk, trot, gallop.
    pub steady: Vec<SteadySpec>,
    /// Figs. 10-13.
    pub steps: Vec<StepSpec>,
}

/// Why a paper scenario file cannot be drawn.
fn unusable(e: &PaperExperiment, message: impl Into<String>) -> FigureError {
    FigureError::Scenario {
        file: e.file(),
        message: message.into(),
    }
}

/// The run of one paper experiment: steady for a constant speed, a speed step for a
/// single step; anything else is an error naming the file.
fn paper_run(e: &PaperExperiment, s: &Scenario) -> Result<Run, FigureError> {
    let gait = s
        .initial
        .gait
        .clone()
        .ok_or_else(|| unusable(e, "initial.gait must name the starting gait"))?;
    let (initial_speed, duration) = (s.initial_speed(), s.duration);
    match (&s.speed, e.switches_to) {
        (SpeedProfile::Constant { value }, None) => Ok(Run::Steady(SteadySpec {
            name: s.name.clone(),
            gait,
            speed: *value,
            initial_speed,
            duration,
        })),
        (SpeedProfile::Steps { initial, steps }, Some(to)) if steps.len() == 1 => {
            Ok(Run::Step(StepSpec {
                name: s.name.clone(),
                figure: e.figure,
                gait,
                expected: to.to_string(),
                from_speed: *initial,
                to_speed: steps[0].speed,
                at: steps[0].time,
                initial_speed,
                duration,
            }))
        }
        (p, None) => Err(unusable(
            e,
            format!(
                "a steady run needs profile = \"constant\", got \"{}\"",
                p.kind()
            ),
        )),
        (p, Some(_)) => Err(unusable(
            e,
            format!(
                "a speed step needs profile = \"steps\" with one step, got \"{}\"",
                p.kind()
            ),
        )),
    }
}

enum Run {
    Steady(SteadySpec),
    Step(StepSpec),
}

/// The paper's runs, read from the embedded scenario files
/// ([`quadgait_scenario::PAPER_EXPERIMENTS`]): their gaits, speed commands and durations.
pub fn paper_runs() -> Result<PaperRuns, FigureError> {
    let mut runs = PaperRuns {
        steady: Vec::new(),
        steps: Vec::new(),
    };
    for e in &PAPER_EXPERIMENTS {
        let s = e.scenario().map_err(|err| FigureError::Scenario {
            file: e.file(),
            message: err.to_string(),
        })?;
        match paper_run(e, &s)? {
            Run::Steady(r) => runs.steady.push(r),
            Run::Step(r) => runs.steps.push(r),
        }
    }
    Ok(runs)
}

/// Time a steady run is simulated before its window starts, s.
pub const STEADY_SETTLE: f64 = 2.0;

/// Gait cycles shown by a steady run's window.
pub const STEADY_CYCLES: f64 = 3.0;

/// A gait switch seen in a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwitchMark {
    /// Time at the end of the step that switched, s.
    pub time: f64,
    /// Ladder index left.
    pub from: usize,
    /// Ladder index entered.
    pub to: usize,
    /// Speed the rule read, m/s.
    pub speed: f64,
}

/// A recorded run: one sample per step, at the end of the step.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    /// Time, s.
    pub time: Vec<f64>,
    /// Measured forward speed of the trunk Xdot, m/s.
    pub speed: Vec<f64>,
    /// Commanded forward speed Xdot_d, m/s.
    pub command: Vec<f64>,
    /// Ladder index of the gait in force.
    pub gait: Vec<usize>,
    /// Leg angles theta of LF, RF, LH, RH, degrees (positive with the foot behind the hip).
    pub theta_deg: Vec<[f64; NUM_LEGS]>,
    /// Per leg, the stance intervals `(touch-down, lift-off)`, s; an interval open at the
    /// start begins at 0 and one open at the end ends at the final time.
    pub stance: [Vec<(f64, f64)>; NUM_LEGS],
    /// The gait switches.
    pub switches: Vec<SwitchMark>,
    /// Ladder gait names, index order.
    pub gait_names: Vec<String>,
    /// Start of the window the figures show, s.
    pub window_start: f64,
    /// End of the window the figures show, s.
    pub window_end: f64,
}

impl Trace {
    /// Contiguous stretches of one gait: `(start, end, ladder index)`, s. The first starts
    /// at 0; each later one at the time of its switch (the end of the step that switched).
    pub fn gait_segments(&self) -> Vec<(f64, f64, usize)> {
        let mut out: Vec<(f64, f64, usize)> = Vec::new();
        let mut start = 0.0;
        for k in 0..self.time.len() {
            let g = self.gait[k];
            match self.gait.get(k + 1) {
                Some(&next) if next != g => {
                    out.push((start, self.time[k + 1], g));
                    start = self.time[k + 1];
                }
                None => out.push((start, self.time[k], g)),
                _ => {}
            }
        }
        out
    }

    /// Fraction of `[t0, t1]` (s) that leg `leg` spends in stance, dimensionless.
    pub fn stance_fraction(&self, leg: usize, t0: f64, t1: f64) -> f64 {
        let total: f64 = self.stance[leg]
            .iter()
            .map(|&(a, b)| (b.min(t1) - a.max(t0)).max(0.0))
            .sum();
        total / (t1 - t0)
    }
}

/// Simulates `duration` seconds from the steady state of `gait` at `initial_speed`, with
/// the speed command `speed(t)`; the window shown is `window`.
fn record(
    params: &Params,
    label: &str,
    gait: &str,
    initial_speed: f64,
    duration: f64,
    speed: impl Fn(f64) -> f64,
    window: (f64, f64),
) -> Result<Trace, FigureError> {
    let sim =
        Simulator::new(params.clone(), gait, initial_speed).map_err(|e| FigureError::Params {
            run: label.to_string(),
            message: e.to_string(),
        })?;
    let start = sim.data;
    let (model, mut data) = (sim.model, sim.data);
    let n = (duration / params.dt).round() as u64;
    let rec = record_run(&model, &mut data, n, Some(1), |t| {
        Ok::<f64, core::convert::Infallible>(speed(t))
    })
    .map_err(|e| FigureError::Step {
        run: label.to_string(),
        message: e.to_string(),
    })?;
    if let Some(h) = &rec.summary.halted {
        return Err(FigureError::Halted {
            run: label.to_string(),
            time: h.time,
            reason: h.reason.clone(),
        });
    }
    // The figures' series, read from the one recorder's trace: a row after every step,
    // after the first row (the start, which has no step: its command is NaN; the stance
    // intervals below begin from the start state itself).
    let column = |name: &str| {
        let j = quadgait_scenario::Trace::column_index(name).expect("a trace column");
        rec.trace.rows().skip(1).map(|r| r[j]).collect::<Vec<f64>>()
    };
    let time = column("time");
    let leg_columns = |prefix: &str| -> [Vec<f64>; NUM_LEGS] {
        core::array::from_fn(|i| column(&format!("{prefix}_{}", LEG_NAMES[i])))
    };
    let theta = leg_columns("theta");
    let contact = leg_columns("contact");
    let mut tr = Trace {
        speed: column("xdot"),
        command: column("speed_command"),
        gait: column("gait").iter().map(|&g| g as usize).collect(),
        theta_deg: (0..time.len())
            .map(|k| core::array::from_fn(|i| theta[i][k].to_degrees()))
            .collect(),
        stance: Default::default(),
        switches: rec
            .summary
            .switches
            .iter()
            .map(|s| SwitchMark {
                time: s.time,
                from: s.from,
                to: s.to,
                speed: s.speed,
            })
            .collect(),
        gait_names: params.gaits.names().map(String::from).collect(),
        window_start: window.0,
        window_end: window.1,
        time,
    };
    // Stance intervals from the contact flags: one open at the start begins at 0, one open
    // at the end ends at the final time.
    for i in 0..NUM_LEGS {
        let mut open = start.plant.legs[i].contact.then_some(0.0);
        for (k, &c) in contact[i].iter().enumerate() {
            let t = tr.time[k];
            match (open, c == 1.0) {
                (None, true) => open = Some(t),
                (Some(t0), false) => {
                    tr.stance[i].push((t0, t));
                    open = None;
                }
                _ => {}
            }
        }
        if let Some(t0) = open {
            tr.stance[i].push((t0, data.time));
        }
    }
    Ok(tr)
}

/// Label of a steady run, for example `"steady walk at 1 m/s"`.
pub fn steady_label(spec: &SteadySpec) -> String {
    format!("steady {} at {} m/s", spec.gait, spec.speed)
}

/// Label of a speed-step run, for example `"Fig. 10 (walk, 1 -> 3 m/s at 2 s)"`.
pub fn step_label(spec: &StepSpec) -> String {
    format!(
        "Fig. {} ({}, {} -> {} m/s at {} s)",
        spec.figure, spec.gait, spec.from_speed, spec.to_speed, spec.at
    )
}

/// A steady run with switching off, `spec.duration` s long; the window shown starts
/// after [`STEADY_SETTLE`] s and lasts [`STEADY_CYCLES`] cycles of the gait, and must end
/// within the run.
pub fn steady(params: &Params, spec: &SteadySpec) -> Result<Trace, FigureError> {
    let label = steady_label(spec);
    let mut p = params.clone();
    p.switching.enabled = false;
    let beta = p
        .gaits
        .gaits()
        .iter()
        .find(|g| g.name.as_str() == spec.gait)
        .map(|g| g.beta)
        .ok_or_else(|| FigureError::MissingGait {
            run: label.clone(),
            gait: spec.gait.clone(),
        })?;
    let period = quadgait_core::cpg::period(beta, p.cpg.swing_time);
    let window_end = STEADY_SETTLE + STEADY_CYCLES * period;
    if window_end > spec.duration {
        return Err(FigureError::Scenario {
            file: format!("scenarios/{}.toml", spec.name),
            message: format!(
                "duration = {} s ends before the figure's window ({STEADY_SETTLE} s and {STEADY_CYCLES} cycles of {period} s: {window_end} s)",
                spec.duration
            ),
        });
    }
    let v = spec.speed;
    record(
        &p,
        &label,
        &spec.gait,
        spec.initial_speed,
        spec.duration,
        move |_| v,
        (STEADY_SETTLE, window_end),
    )
}

/// A speed-step run with switching as in `params`, `spec.duration` s long, all of it shown.
pub fn speed_step(params: &Params, spec: &StepSpec) -> Result<Trace, FigureError> {
    let label = step_label(spec);
    if params.gaits.index_of(&spec.gait).is_none() {
        return Err(FigureError::MissingGait {
            run: label,
            gait: spec.gait.clone(),
        });
    }
    let (at, from, to) = (spec.at, spec.from_speed, spec.to_speed);
    record(
        params,
        &label,
        &spec.gait,
        spec.initial_speed,
        spec.duration,
        // The file's profile: a step takes effect at its own time (SpeedProfile::at).
        move |t| if t < at { from } else { to },
        (0.0, spec.duration),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn attempt(toml: &'static str, switches_to: Option<&'static str>) -> String {
        let e = PaperExperiment {
            name: "odd",
            figure: 10,
            switches_to,
            toml,
        };
        match paper_run(&e, &e.scenario().unwrap()) {
            Ok(_) => String::new(),
            Err(err) => err.to_string(),
        }
    }

    #[test]
    fn a_file_that_is_neither_a_steady_run_nor_one_speed_step_is_refused_by_name() {
        let ramp = "name = \"odd\"\nduration = 8.0\n[initial]\ngait = \"walk\"\n[speed]\nprofile = \"ramps\"\ninitial = 1.0\nramps = [{ start = 1.0, end = 2.0, speed = 3.0 }]\n";
        assert_eq!(
            attempt(ramp, None),
            "scenarios/odd.toml: a steady run needs profile = \"constant\", got \"ramps\""
        );
        let two = "name = \"odd\"\nduration = 8.0\n[initial]\ngait = \"walk\"\n[speed]\nprofile = \"steps\"\ninitial = 1.0\nsteps = [{ time = 1.0, speed = 3.0 }, { time = 2.0, speed = 1.0 }]\n";
        assert_eq!(
            attempt(two, Some("trot")),
            "scenarios/odd.toml: a speed step needs profile = \"steps\" with one step, got \"steps\""
        );
        let no_gait =
            "name = \"odd\"\nduration = 8.0\n[speed]\nprofile = \"constant\"\nvalue = 1.0\n";
        assert_eq!(
            attempt(no_gait, None),
            "scenarios/odd.toml: initial.gait must name the starting gait"
        );
        let one = "name = \"odd\"\nduration = 8.0\n[initial]\ngait = \"walk\"\n[speed]\nprofile = \"steps\"\ninitial = 1.0\nsteps = [{ time = 2.0, speed = 3.0 }]\n";
        assert_eq!(attempt(one, Some("trot")), "");
    }
}
