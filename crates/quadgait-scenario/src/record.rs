//! Recording a run: the one recorder of every front end. It reads the state a run starts
//! from and the state after each step of [`quadgait_core::run`], and keeps the sampled
//! [`Trace`] (columns: [`crate::columns`]), every event with its time, and what the
//! [`RunSummary`] needs; the CLI, `run_scenario`, Python's `Simulator.run`, the sweeps and
//! the figures all record through it, so their traces follow one rule: the first row is
//! the start, then a row every `every` steps, the last step and a halting step.

use crate::columns::{trace_columns, LEADING, LEG_GROUPS, TRACE_COLUMNS, TRAILING};
use quadgait_core::{
    Data, EnergyTotals, Event, HaltReason, Model, RunError, StepReport, LEG_NAMES,
};
use serde::Serialize;

/// Sampled time series in one row-major buffer: row `r` is
/// `values()[r * TRACE_COLUMNS..(r + 1) * TRACE_COLUMNS]`, in the order of
/// [`trace_columns`] (names, units and meanings: [`crate::COLUMNS`]). The one trace
/// layout of the project: the CLI writes it as trace.csv, Python hands the buffer to numpy
/// as an `(n, TRACE_COLUMNS)` array without a copy, and the figures read their series from
/// it. Traces compare by bits: a NaN (the first row's step columns) equals itself, and
/// `0.0` differs from `-0.0`, so `==` means the same bytes.
#[derive(Clone, Debug, Default)]
pub struct Trace {
    values: Vec<f64>,
}

impl PartialEq for Trace {
    fn eq(&self, other: &Self) -> bool {
        self.values.len() == other.values.len()
            && self
                .values
                .iter()
                .zip(&other.values)
                .all(|(a, b)| a.to_bits() == b.to_bits())
    }
}

impl Trace {
    /// An empty trace with room for `rows` rows.
    pub fn with_capacity(rows: usize) -> Self {
        Self {
            values: Vec::with_capacity(rows.saturating_mul(TRACE_COLUMNS)),
        }
    }

    /// Column names, see [`trace_columns`].
    pub fn columns(&self) -> Vec<String> {
        trace_columns()
    }

    /// Position of the column called `name`, if any.
    pub fn column_index(name: &str) -> Option<usize> {
        trace_columns().iter().position(|c| c == name)
    }

    /// The column called `name` (a copy: the trace is stored by row), if any.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = Self::column_index(name)?;
        Some(self.column_at(j))
    }

    /// Column `j` (a copy).
    pub fn column_at(&self, j: usize) -> Vec<f64> {
        self.rows().map(|r| r[j]).collect()
    }

    /// Row `r`, if there is one.
    pub fn row(&self, r: usize) -> Option<&[f64]> {
        self.values.get(r * TRACE_COLUMNS..(r + 1) * TRACE_COLUMNS)
    }

    /// The rows in order.
    pub fn rows(&self) -> impl ExactSizeIterator<Item = &[f64]> {
        self.values.chunks_exact(TRACE_COLUMNS)
    }

    /// Every value, row after row.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The row-major buffer, moved out (numpy takes it without a copy).
    pub fn into_values(self) -> Vec<f64> {
        self.values
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.values.len() / TRACE_COLUMNS
    }

    /// `true` without rows.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Appends one row.
    pub fn push(&mut self, row: &[f64; TRACE_COLUMNS]) {
        self.values.extend_from_slice(row);
    }

    /// Writes the trace as CSV: a header line, then one line per row; floats in Rust's
    /// shortest round-trip form (`{}`), so a reader recovers the exact bits. Formatting
    /// dominates the cost of writing, so long traces are formatted in row blocks on
    /// several threads (the bytes are the same whatever the thread count).
    pub fn write_csv(&self, w: &mut impl std::io::Write) -> std::io::Result<()> {
        Self::write_csv_header(w)?;
        self.write_csv_rows(w)
    }

    /// Writes the CSV header line of [`Trace::write_csv`].
    pub fn write_csv_header(w: &mut impl std::io::Write) -> std::io::Result<()> {
        w.write_all(trace_columns().join(",").as_bytes())?;
        w.write_all(b"\n")
    }

    /// Writes the rows of [`Trace::write_csv`] without the header: a trace written block by
    /// block (header once, then each block's rows) has the bytes of the whole trace
    /// written at once.
    pub fn write_csv_rows(&self, w: &mut impl std::io::Write) -> std::io::Result<()> {
        let rows = self.len();
        let threads = std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(8)
            .min(rows / 1000)
            .max(1);
        if threads == 1 {
            let mut buf = Vec::with_capacity(rows * TRACE_COLUMNS * 12);
            self.format_rows(0..rows, &mut buf);
            return w.write_all(&buf);
        }
        let per = rows.div_ceil(threads);
        let blocks: std::io::Result<Vec<Vec<u8>>> = std::thread::scope(|scope| {
            let handles: Vec<_> = (0..threads)
                .map(|k| {
                    let range = (k * per).min(rows)..((k + 1) * per).min(rows);
                    scope.spawn(move || {
                        let mut buf = Vec::with_capacity(range.len() * TRACE_COLUMNS * 12);
                        self.format_rows(range, &mut buf);
                        buf
                    })
                })
                .collect();
            handles
                .into_iter()
                .map(|h| {
                    h.join()
                        .map_err(|_| std::io::Error::other("a trace formatting thread failed"))
                })
                .collect()
        });
        for b in &blocks? {
            w.write_all(b)?;
        }
        Ok(())
    }

    /// Appends rows `range` as CSV lines to `buf`.
    fn format_rows(&self, range: std::ops::Range<usize>, buf: &mut Vec<u8>) {
        use std::io::Write as _;
        for r in range {
            let row = &self.values[r * TRACE_COLUMNS..(r + 1) * TRACE_COLUMNS];
            for (j, &v) in row.iter().enumerate() {
                if j > 0 {
                    buf.push(b',');
                }
                // 0 and 1 (flags, swing-leg efforts) are a third of the cells.
                if v == 0.0 && v.is_sign_positive() {
                    buf.push(b'0');
                } else if v == 1.0 {
                    buf.push(b'1');
                } else {
                    // Writing into a Vec cannot fail.
                    let _ = write!(buf, "{v}");
                }
            }
            buf.push(b'\n');
        }
    }
}

/// One event of a run with when it happened: the one event record of every front end
/// (events.csv, Python's `Event`, the summaries' switches and halts).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EventRecord {
    /// Time at the end of the step that produced it (`Data::time` after the step), s.
    pub time: f64,
    /// Steps taken when it happened (`Data::steps` after the step).
    pub step: u64,
    /// Speed command of that step, m/s.
    pub speed_command: f64,
    /// What happened.
    pub event: Event,
}

/// A gait switch in the summary.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SwitchRecord {
    /// Time, s.
    pub time: f64,
    /// Ladder index left.
    pub from: usize,
    /// Ladder index entered.
    pub to: usize,
    /// Name of the gait left.
    pub from_name: String,
    /// Name of the gait entered.
    pub to_name: String,
    /// Speed the rule read (measured by default), m/s.
    pub speed: f64,
    /// Commanded speed at that step, m/s.
    pub speed_command: f64,
    /// Eq (1) at that speed in the gait left, J/m.
    pub energy: f64,
    /// Eq (15) at that speed in the gait left, rad.
    pub amplitude: f64,
    /// The speed docs/MODEL.md section 8 predicts for this switch: `x_up v0` upward, `v0 / x_up`
    /// downward, m/s.
    pub predicted_speed: f64,
}

/// A predicted switch speed of the rule (docs/MODEL.md section 8).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PredictedSwitch {
    /// Ladder index left.
    pub from: usize,
    /// Ladder index entered.
    pub to: usize,
    /// Name of the gait left.
    pub from_name: String,
    /// Name of the gait entered.
    pub to_name: String,
    /// Speed, m/s.
    pub speed: f64,
}

/// One rung of the ladder with its closed-form constants.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GaitSummary {
    /// Name.
    pub name: String,
    /// Duty factor.
    pub beta: f64,
    /// Speed of least energy v0 (eq 2), m/s.
    pub optimal_speed: f64,
    /// Period T = T_sw / (1 - beta), s.
    pub period: f64,
}

/// Why and when the run stopped early.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HaltRecord {
    /// Time, s.
    pub time: f64,
    /// The reason in words.
    pub reason: String,
    /// The reason as data.
    pub code: HaltReason,
    /// `true` for a fall, `false` for a diverged state or a slip.
    pub fall: bool,
}

/// Energies per unit distance over the whole run, J/m unless noted.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EnergySummary {
    /// Distance-weighted mean of eq (1) at the measured speed (the model's value).
    pub model_per_m: f64,
    /// Measured muscle viscosity at the hip joint rate theta + psi (eq 3).
    pub muscle_hip_per_m: f64,
    /// Measured muscle viscosity at the leg angle rate theta (eq 3 as the paper derives it).
    pub muscle_theta_per_m: f64,
    /// Measured basal term (eq 14).
    pub basal_per_m: f64,
    /// `muscle_theta_per_m + basal_per_m`: the measured counterpart of eq (1).
    pub measured_per_m: f64,
    /// Mechanical cost of transport, work / (m g distance), dimensionless.
    pub cost_of_transport: f64,
    /// The least energy of eq (1), `2 sqrt(K1 K2)`, the same in every gait.
    pub min_per_m: f64,
    /// The switching threshold E_sw.
    pub switch_per_m: f64,
    /// K1 = 4 b / Y_d^2, J s/m^2.
    pub k1: f64,
    /// K2, J/s.
    pub k2: f64,
    /// Theta0, the amplitude of least energy (eq 16), rad.
    pub optimal_amplitude: f64,
}

impl EnergySummary {
    /// The energies per metre of the integrals `e` (J/m, measured over `e.distance`) beside
    /// the closed forms of `model`. Used by the [`Recorder`]'s summary.
    pub fn new(model: &Model, e: &EnergyTotals) -> Self {
        let b = &model.params().body;
        Self {
            model_per_m: e.model_per_distance(),
            muscle_hip_per_m: e.muscle_hip_per_distance(),
            muscle_theta_per_m: e.muscle_theta_per_distance(),
            basal_per_m: e.basal_per_distance(),
            measured_per_m: e.muscle_theta_per_distance() + e.basal_per_distance(),
            cost_of_transport: e.cost_of_transport(b.mass, b.gravity),
            min_per_m: model.energy().min_energy(),
            switch_per_m: model.switch_energy(),
            k1: model.energy().k1,
            k2: model.energy().k2,
            optimal_amplitude: model.optimal_amplitude(),
        }
    }
}

/// The scalar results of one recorded run (a whole scenario, or one `Simulator.run` that
/// may continue an earlier one): the one run summary of every front end. Energies and
/// speeds cover this run only.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSummary {
    /// Simulated time of this run, s (shorter than asked if the run halted).
    pub duration: f64,
    /// Steps taken in this run.
    pub steps: u64,
    /// Simulator time when this run began, s (0 for a fresh start).
    pub start_time: f64,
    /// `null`, or why the run stopped early.
    pub halted: Option<HaltRecord>,
    /// Number of falls (0 or 1: a fall ends the run).
    pub falls: u32,
    /// Name of the gait at the start.
    pub initial_gait: String,
    /// Name of the gait at the end.
    pub final_gait: String,
    /// Every gait switch, in order.
    pub switches: Vec<SwitchRecord>,
    /// Mean forward speed over the run, m/s.
    pub mean_speed: f64,
    /// Mean forward speed over the last 25 % of the steps asked for, m/s (`null` if the run
    /// halted before that window began).
    pub mean_speed_last_quarter: f64,
    /// Forward distance travelled, m.
    pub distance: f64,
    /// Largest friction ratio |F_X| / F_Y any stance leg needed during this run, the
    /// coefficient of friction the run needs not to slip (0 if no leg pushed). Above about
    /// 1 no real ground holds the foot: the run is outside the model's validity
    /// (docs/MODEL.md section 12).
    pub peak_friction: f64,
    /// Largest shortfall of a step with a leg on the ground, over body weight: the norm of
    /// what the legs could not produce of the trunk controller's wrench, `(F_X, F_Y,
    /// M / l_max)` with `l_max` the largest |hip offset| (docs/MODEL.md section 6). About
    /// 1e-16 under the paper's law unless its active set drops legs; under "contact_qp"
    /// what real feet could not deliver.
    pub peak_shortfall: f64,
    /// Energies per distance over this run.
    pub energy: EnergySummary,
    /// The ladder with each gait's speed of least energy.
    pub gaits: Vec<GaitSummary>,
    /// The switch speeds the closed form predicts between adjacent rungs.
    pub predicted_switch_speeds: Vec<PredictedSwitch>,
    /// The software that produced the run.
    pub software: Software,
}

/// Which build of quadgait produced a result.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Software {
    /// Always `quadgait`.
    pub name: &'static str,
    /// The crates' version (Cargo.toml).
    pub version: &'static str,
    /// The git commit the build came from, or `unknown` outside a git checkout.
    pub commit: &'static str,
}

impl Software {
    /// This build.
    pub const THIS: Software = Software {
        name: "quadgait",
        version: env!("CARGO_PKG_VERSION"),
        commit: env!("QUADGAIT_COMMIT"),
    };
}

/// What a [`Recorder`] gathered.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    /// The start, then a row every `every` steps, the last step and a halting step.
    pub trace: Trace,
    /// Every touch-down, lift-off, switch and halt, with its time.
    pub events: Vec<EventRecord>,
    /// Scalar results of the run.
    pub summary: RunSummary,
}

/// Records a run of `steps` steps that starts from a given state: call
/// [`Recorder::record`] after every step (the `on_step` of [`quadgait_core::run`]), in as
/// many calls of the loop as the caller likes (Python releases the GIL in chunks), then
/// [`Recorder::finish`].
#[derive(Clone, Debug)]
pub struct Recorder {
    every: Option<u64>,
    planned: u64,
    start: Data,
    k_quarter: u64,
    x_quarter: Option<f64>,
    trace: Trace,
    events: Vec<EventRecord>,
    /// The switches and the halt, kept for the summary when `events` is drained.
    milestones: Vec<EventRecord>,
    halted: bool,
    peak_friction: f64,
    peak_shortfall: f64,
}

impl Recorder {
    /// A recorder for a run of `steps` steps of `model` from `data` (the state before the
    /// first step), keeping a trace row every `every` steps (>= 1; `None`: no trace,
    /// events only). The trace's first row is `data` itself ([`initial_row`]): every
    /// front end's trace starts with the state its run starts from.
    pub fn new(model: &Model, data: &Data, steps: u64, every: Option<u64>) -> Self {
        let every = every.map(|e| e.max(1));
        let rows = every.map_or(0, |e| trace_rows(steps, e));
        let k_quarter = steps - steps / 4;
        let mut trace =
            Trace::with_capacity(usize::try_from(rows).unwrap_or(usize::MAX).min(1 << 16));
        if every.is_some() {
            trace.push(&initial_row(model, data));
        }
        Self {
            every,
            planned: steps,
            start: *data,
            k_quarter,
            x_quarter: (k_quarter == 0).then_some(data.plant.position[0]),
            trace,
            events: Vec::new(),
            milestones: Vec::new(),
            halted: false,
            peak_friction: 0.0,
            peak_shortfall: 0.0,
        }
    }

    /// Records the step just taken: `data` after it, `report` what it returned.
    #[inline]
    pub fn record(&mut self, model: &Model, data: &Data, report: &StepReport) {
        for e in &report.events {
            let record = EventRecord {
                time: data.time,
                step: data.steps,
                speed_command: report.diagnostics.speed_command,
                event: *e,
            };
            if matches!(e, Event::Switch(_) | Event::Halt(_)) {
                self.halted |= matches!(e, Event::Halt(_));
                self.milestones.push(record);
            }
            self.events.push(record);
        }
        let d = &report.diagnostics;
        let mut standing = false;
        for l in &d.legs {
            self.peak_friction = self.peak_friction.max(l.friction_ratio);
            standing |= l.contact;
        }
        if standing {
            let b = &model.params().body;
            let s = d.shortfall;
            let m = s[2] / model.moment_scale();
            let norm = (s[0] * s[0] + s[1] * s[1] + m * m).sqrt() / (b.mass * b.gravity);
            self.peak_shortfall = self.peak_shortfall.max(norm);
        }
        let taken = data.steps - self.start.steps;
        if let Some(every) = self.every {
            if taken % every == 0 || taken == self.planned || self.halted {
                self.trace.push(&trace_row(model, data, report));
            }
        }
        if taken == self.k_quarter {
            self.x_quarter = Some(data.plant.position[0]);
        }
    }

    /// Steps taken since the start.
    pub fn steps_taken(&self, data: &Data) -> u64 {
        data.steps - self.start.steps
    }

    /// Whether the run has halted (a fall, a slip, a diverged state).
    pub fn halted(&self) -> bool {
        self.halted
    }

    /// The trace rows recorded since the last call, moved out: a run written to disk as it
    /// goes takes them block by block, so memory does not grow with the run.
    pub fn take_trace(&mut self) -> Trace {
        std::mem::take(&mut self.trace)
    }

    /// The events recorded since the last call, moved out (the summary keeps its switches
    /// and halt either way).
    pub fn take_events(&mut self) -> Vec<EventRecord> {
        std::mem::take(&mut self.events)
    }

    /// The trace, events and summary, `data` being the state after the last step.
    pub fn finish(self, model: &Model, data: &Data) -> Recording {
        let names: Vec<String> = model.params().gaits.names().map(String::from).collect();
        let dt = model.params().dt;
        let mut switches = Vec::new();
        let mut halted = None;
        for r in &self.milestones {
            match r.event {
                Event::Switch(s) => {
                    let (from, to) = (s.from.index(), s.to.index());
                    let (up, down) = model.predicted_switch_speeds(s.from);
                    switches.push(SwitchRecord {
                        time: r.time,
                        from,
                        to,
                        from_name: names[from].clone(),
                        to_name: names[to].clone(),
                        speed: s.speed,
                        speed_command: r.speed_command,
                        energy: s.energy,
                        amplitude: s.amplitude,
                        predicted_speed: if to > from { up } else { down },
                    });
                }
                Event::Halt(h) => {
                    halted = Some(HaltRecord {
                        time: r.time,
                        reason: h.to_string(),
                        code: h,
                        fall: h.is_fall(),
                    })
                }
                _ => {}
            }
        }
        let taken = data.steps - self.start.steps;
        let e = data.energy.since(&self.start.energy, dt);
        let mean_speed_last_quarter = match self.x_quarter {
            Some(x0) if taken > self.k_quarter => {
                (data.plant.position[0] - x0) / ((taken - self.k_quarter) as f64 * dt)
            }
            _ => f64::NAN,
        };
        let (gaits, predicted) = ladder_summary(model, &names);
        let summary = RunSummary {
            duration: taken as f64 * dt,
            steps: taken,
            start_time: self.start.time,
            falls: u32::from(halted.as_ref().is_some_and(|h: &HaltRecord| h.fall)),
            halted,
            initial_gait: names[self.start.gait().index()].clone(),
            final_gait: names[data.gait().index()].clone(),
            switches,
            mean_speed: e.mean_speed(),
            mean_speed_last_quarter,
            distance: e.distance,
            peak_friction: self.peak_friction,
            peak_shortfall: self.peak_shortfall,
            energy: EnergySummary::new(model, &e),
            gaits,
            predicted_switch_speeds: predicted,
            software: Software::THIS,
        };
        Recording {
            trace: self.trace,
            events: self.events,
            summary,
        }
    }
}

/// Runs `steps` steps of `data` through [`quadgait_core::run`] with the speed command
/// `speed(t)` (m/s at time `t`, s) and records them (a trace row every `every` steps;
/// `None`: none). On a refused step or a failed speed command the error comes back with
/// `data` as it was before that step.
pub fn record_run<E>(
    model: &Model,
    data: &mut Data,
    steps: u64,
    every: Option<u64>,
    speed: impl FnMut(f64) -> Result<f64, E>,
) -> Result<Recording, RunError<E>> {
    let mut rec = Recorder::new(model, data, steps, every);
    quadgait_core::run(model, data, steps, speed, |d, r| rec.record(model, d, r))?;
    Ok(rec.finish(model, data))
}

/// The gait ladder of `model` as the summary lists it: each gait (name, duty factor,
/// optimal speed v0 in m/s, period in s) and the switch speeds docs/MODEL.md section 8 predicts
/// (m/s) from each gait to its neighbours (per gait: up, then down). `names` are the
/// ladder's gait names, slowest first. Used by the [`Recorder`]'s summary.
pub fn ladder_summary(model: &Model, names: &[String]) -> (Vec<GaitSummary>, Vec<PredictedSwitch>) {
    let mut gaits = Vec::with_capacity(names.len());
    let mut predicted = Vec::with_capacity(2 * names.len().saturating_sub(1));
    for ((i, name), index) in names.iter().enumerate().zip(model.gait_indices()) {
        let g = model.gait(index);
        gaits.push(GaitSummary {
            name: name.clone(),
            beta: g.beta,
            optimal_speed: model.optimal_speed(index),
            period: g.period,
        });
        let (up, down) = model.predicted_switch_speeds(index);
        if i + 1 < names.len() {
            predicted.push(PredictedSwitch {
                from: i,
                to: i + 1,
                from_name: name.clone(),
                to_name: names[i + 1].clone(),
                speed: up,
            });
        }
        if i > 0 {
            predicted.push(PredictedSwitch {
                from: i,
                to: i - 1,
                from_name: name.clone(),
                to_name: names[i - 1].clone(),
                speed: down,
            });
        }
    }
    (gaits, predicted)
}

/// Rows a trace of a run of `steps` steps sampled every `every` (>= 1) steps holds when
/// the run does not halt: the first row (the start), one every `every` steps and the last
/// step.
pub fn trace_rows(steps: u64, every: u64) -> u64 {
    steps.div_ceil(every.max(1)).saturating_add(1)
}

/// One trace row, in the order of [`crate::COLUMNS`], after a step: `data` as it is after
/// the step (the row's time is `data.time`), `report` what the step returned. The row
/// builder of the one [`Recorder`].
#[inline]
pub fn trace_row(model: &Model, data: &Data, report: &StepReport) -> [f64; TRACE_COLUMNS] {
    row(model, data, Some(report))
}

/// The first trace row of a run starting from `data`: its state, and NaN in the columns
/// of a step ([`crate::Column::of_step`]; 0 in the flag `active`), since no step ends there.
pub fn initial_row(model: &Model, data: &Data) -> [f64; TRACE_COLUMNS] {
    row(model, data, None)
}

/// The row builder: the state columns from `data`, the step's from `report` (`None`: the
/// first row, no step). Positional for speed (it runs after every step): the array
/// lengths tie it to the table's shape at compile time, and
/// `tests/front_ends.rs::every_trace_column_holds_the_quantity_it_is_named_for` each
/// named column to its quantity.
#[inline]
fn row(model: &Model, data: &Data, report: Option<&StepReport>) -> [f64; TRACE_COLUMNS] {
    let mut r = [0.0; TRACE_COLUMNS];
    let p = &data.plant;
    let cpg = data.controller.cpg();
    let gait = report.map_or(data.gait(), |s| s.diagnostics.gait);
    let step = |f: fn(&StepReport) -> f64| report.map_or(f64::NAN, f);
    let leading: [f64; LEADING] = [
        data.time,                             // time
        p.position[0],                         // x
        p.position[1],                         // y
        p.position[2],                         // psi
        p.velocity[0],                         // xdot
        p.velocity[1],                         // ydot
        p.velocity[2],                         // psidot
        step(|s| s.diagnostics.speed_command), // speed_command
        gait.index() as f64,                   // gait
        model.gait(gait).beta,                 // beta
        cpg.d1,                                // d1
        cpg.d2,                                // d2
    ];
    r[..LEADING].copy_from_slice(&leading);
    let mut j = LEADING;
    let b = |x: bool| if x { 1.0 } else { 0.0 };
    // The match below has one arm per group.
    const _: () = assert!(LEG_GROUPS == 13);
    for group in 0..LEG_GROUPS {
        for i in 0..LEG_NAMES.len() {
            let leg = report.map(|s| &s.diagnostics.legs[i]);
            let of_step = |f: fn(&quadgait_core::LegDiagnostics) -> f64| leg.map_or(f64::NAN, f);
            r[j] = match group {
                0 => cpg.phase[i],                                  // phase
                1 => p.legs[i].theta,                               // theta
                2 => p.legs[i].length,                              // length
                3 => b(p.legs[i].contact),                          // contact
                4 => leg.map_or(0.0, |l| b(l.active)),              // active
                5 => of_step(|l| l.tau[0]),                         // tau_hip
                6 => of_step(|l| l.tau[1]),                         // tau_knee
                7 => of_step(|l| l.tau[2]),                         // tau_ankle
                8 => of_step(|l| l.force[0]),                       // force_x
                9 => of_step(|l| l.force[1]),                       // force_y
                10 => of_step(|l| l.friction_ratio),                // friction
                11 => of_step(|l| l.hip_target),                    // hip_target
                _ => leg.map_or(0.0, |l| f64::from(l.constraints)), // constraints
            };
            j += 1;
        }
    }
    let e = &data.energy;
    let body = &model.params().body;
    let trailing: [f64; TRAILING] = [
        step(|s| s.diagnostics.energy),               // energy_model
        step(|s| s.diagnostics.amplitude),            // amplitude
        step(|s| s.diagnostics.shortfall[0]),         // shortfall_x
        step(|s| s.diagnostics.shortfall[1]),         // shortfall_y
        step(|s| s.diagnostics.shortfall[2]),         // shortfall_psi
        e.muscle_hip_per_distance(),                  // muscle_hip_per_m
        e.muscle_theta_per_distance(),                // muscle_theta_per_m
        e.basal_per_distance(),                       // basal_per_m
        e.cost_of_transport(body.mass, body.gravity), // cot
    ];
    r[j..].copy_from_slice(&trailing);
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadgait_core::Params;

    #[test]
    fn traces_compare_by_bits() {
        let mut row = [0.0; TRACE_COLUMNS];
        row[1] = f64::NAN;
        let mut a = Trace::default();
        a.push(&row);
        assert_eq!(a, a.clone(), "a NaN equals itself");
        let mut b = Trace::default();
        row[2] = -0.0;
        b.push(&row);
        assert_ne!(a, b, "-0 is not 0");
        assert_ne!(a, Trace::default());
    }

    #[test]
    fn a_trace_has_the_start_then_every_every_th_step_and_the_last() {
        let model = Model::new(Params::default()).unwrap();
        for steps in [0u64, 1, 7, 10, 37] {
            for every in [1u64, 3, 10] {
                let mut data = Data::new(&model, 0, 1.0).unwrap();
                let start = data;
                let rec = record_run(&model, &mut data, steps, Some(every), |_| {
                    Ok::<f64, core::convert::Infallible>(1.0)
                })
                .unwrap();
                let t = &rec.trace;
                assert_eq!(
                    t.len() as u64,
                    trace_rows(steps, every),
                    "{steps} / {every}"
                );
                let mut first = Trace::default();
                first.push(&initial_row(&model, &start));
                assert_eq!(t.row(0).unwrap().len(), TRACE_COLUMNS);
                assert!(t
                    .row(0)
                    .unwrap()
                    .iter()
                    .zip(first.values())
                    .all(|(a, b)| a.to_bits() == b.to_bits()));
                let time = t.column("time").unwrap();
                let mut want: Vec<u64> = (0..=steps).filter(|k| k % every == 0).collect();
                if steps % every != 0 {
                    want.push(steps);
                }
                let want: Vec<f64> = want.iter().map(|&k| k as f64 * 0.001).collect();
                assert_eq!(time, want, "{steps} / {every}");
                // Without a trace, no row at all.
                let mut data = start;
                let none = record_run(&model, &mut data, steps, None, |_| {
                    Ok::<f64, core::convert::Infallible>(1.0)
                })
                .unwrap();
                assert!(none.trace.is_empty());
            }
        }
    }
}
