//! The simulated data behind Figs. 9-13 and the footfall diagrams.
//!
//! Steady runs (Fig. 9) start from the locked steady state of one gait with switching
//! off; speed-step runs (Figs. 10-13) start likewise in the first gait with switching on
//! and the speed command stepping once. Every step is recorded: time, measured and
//! commanded forward speed, the gait, the four leg angles, and the stance intervals; the
//! gait switches with their time and speed.

use crate::FigureError;
use quadgait_core::{Params, Simulator, LEG_NAMES, NUM_LEGS};
use quadgait_scenario::record_run;

/// A steady run of the paper: one gait at one constant speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SteadySpec {
    /// Gait name on the ladder.
    pub gait: &'static str,
    /// Commanded (and initial) forward speed, m/s.
    pub speed: f64,
}

/// The steady runs of Fig. 9: walk 1 m/s, trot 3 m/s, gallop 9 m/s (the paper's speeds;
/// with the default parameters they are the gaits' speeds of least energy v0).
pub const STEADY: [SteadySpec; 3] = [
    SteadySpec {
        gait: "walk",
        speed: 1.0,
    },
    SteadySpec {
        gait: "trot",
        speed: 3.0,
    },
    SteadySpec {
        gait: "gallop",
        speed: 9.0,
    },
];

/// A speed-step run of the paper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepSpec {
    /// Paper figure number.
    pub figure: u32,
    /// Initial gait name.
    pub gait: &'static str,
    /// The gait the rule is expected to reach (for titles and checks).
    pub expected: &'static str,
    /// Speed before the step, m/s.
    pub from_speed: f64,
    /// Speed after the step, m/s.
    pub to_speed: f64,
    /// Time of the step, s.
    pub at: f64,
    /// File name of the figure.
    pub file: &'static str,
    /// File name of the run's footfall diagram.
    pub footfall_file: &'static str,
}

/// The speed steps of Figs. 10-13 (section 5.2): 1 -> 3 m/s at 2 s (walk to trot),
/// 3 -> 9 at 2 s (trot to gallop), 9 -> 3 at 1 s (gallop to trot), 3 -> 1 at 2 s (trot to
/// walk; the paper's Fig. 13 caption says "to gallop", a misprint, SPEC 11.5).
pub const STEPS: [StepSpec; 4] = [
    StepSpec {
        figure: 10,
        gait: "walk",
        expected: "trot",
        from_speed: 1.0,
        to_speed: 3.0,
        at: 2.0,
        file: "fig10_walk_to_trot.svg",
        footfall_file: "footfall_walk_to_trot.svg",
    },
    StepSpec {
        figure: 11,
        gait: "trot",
        expected: "gallop",
        from_speed: 3.0,
        to_speed: 9.0,
        at: 2.0,
        file: "fig11_trot_to_gallop.svg",
        footfall_file: "footfall_trot_to_gallop.svg",
    },
    StepSpec {
        figure: 12,
        gait: "gallop",
        expected: "trot",
        from_speed: 9.0,
        to_speed: 3.0,
        at: 1.0,
        file: "fig12_gallop_to_trot.svg",
        footfall_file: "footfall_gallop_to_trot.svg",
    },
    StepSpec {
        figure: 13,
        gait: "trot",
        expected: "walk",
        from_speed: 3.0,
        to_speed: 1.0,
        at: 2.0,
        file: "fig13_trot_to_walk.svg",
        footfall_file: "footfall_trot_to_walk.svg",
    },
];

/// Simulated duration of each speed-step run, s.
pub const STEP_DURATION: f64 = 8.0;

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
    // The figures' series, read from the one recorder's trace (a row after every step).
    let column = |name: &str| {
        let j = quadgait_scenario::Trace::column_index(name).expect("a trace column");
        rec.trace.column_at(j)
    };
    let time = column("time");
    let leg_columns = |prefix: &str| -> [Vec<f64>; NUM_LEGS] {
        core::array::from_fn(|i| column(&format!("{prefix}_{}", LEG_NAMES[i])))
    };
    let theta = leg_columns("theta");
    let contact = leg_columns("contact");
    let mut tr = Trace {
        speed: column("Xdot"),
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

/// A steady run with switching off: [`STEADY_SETTLE`] s to settle, then a window of
/// [`STEADY_CYCLES`] cycles of the gait.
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
            gait: spec.gait.to_string(),
        })?;
    let period = quadgait_core::cpg::period(beta, p.cpg.swing_time);
    let end = STEADY_SETTLE + STEADY_CYCLES * period;
    let v = spec.speed;
    record(
        &p,
        &label,
        spec.gait,
        v,
        end,
        move |_| v,
        (STEADY_SETTLE, end),
    )
}

/// A speed-step run with switching as in `params`, [`STEP_DURATION`] s long.
pub fn speed_step(params: &Params, spec: &StepSpec) -> Result<Trace, FigureError> {
    let label = step_label(spec);
    if params.gaits.index_of(spec.gait).is_none() {
        return Err(FigureError::MissingGait {
            run: label,
            gait: spec.gait.to_string(),
        });
    }
    let s = *spec;
    record(
        params,
        &label,
        spec.gait,
        spec.from_speed,
        STEP_DURATION,
        move |t| if t < s.at { s.from_speed } else { s.to_speed },
        (0.0, STEP_DURATION),
    )
}
