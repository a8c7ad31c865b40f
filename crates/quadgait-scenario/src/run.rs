//! Running a scenario: the step loop, the sampled trace, the event log and the summary.

use crate::error::ScenarioError;
use crate::scenario::{param_error, Scenario};
use quadgait_core::{
    step, Data, EnergyTotals, Event, HaltReason, Model, Params, StepReport, LEG_NAMES,
};
use serde::Serialize;

/// Columns of the trace before the per-leg groups.
const BASE: [&str; 12] = [
    "time",
    "X",
    "Y",
    "psi",
    "Xdot",
    "Ydot",
    "psidot",
    "speed_command",
    "gait",
    "beta",
    "D1",
    "D2",
];
/// Per-leg column groups, each suffixed `_LF _RF _LH _RH`.
const PER_LEG: [&str; 12] = [
    "phase",
    "theta",
    "r",
    "contact",
    "active",
    "tau_h",
    "tau_k",
    "tau_a",
    "FX",
    "FY",
    "friction",
    "hip_target",
];
/// Columns after the per-leg groups.
const TAIL: [&str; 6] = [
    "E_model",
    "amplitude",
    "muscle_hip_per_m",
    "muscle_theta_per_m",
    "basal_per_m",
    "cot",
];

/// Number of trace columns.
pub const TRACE_COLUMNS: usize = BASE.len() + 4 * PER_LEG.len() + TAIL.len();

/// Names of the trace columns, in order. Units: `time` s; `X`, `Y` m; `psi` rad (from the
/// downward vertical, pi/2 level); `Xdot`, `Ydot` m/s; `psidot` rad/s; `speed_command` m/s;
/// `gait` ladder index; `beta` duty factor; `D1`, `D2` rad (phase-difference targets);
/// per leg `phase` rad, `theta` rad (positive with the foot behind the hip), `r` m,
/// `contact` and `active` 0/1, `tau_h` N m, `tau_k` N, `tau_a` N m, `FX`, `FY` N (ground
/// reaction), `friction` |FX|/FY, `hip_target` rad; `E_model` J/m (eq 1 at the speed the
/// rule read), `amplitude` rad (eq 15), `muscle_hip_per_m`, `muscle_theta_per_m`,
/// `basal_per_m` J/m (measured since the start, per distance), `cot` (mechanical cost of
/// transport since the start).
///
/// State columns (pose, rates, phases, theta, r, contact) are the values at `time`;
/// `active`, torques, forces and the energy terms belong to the step that ends at `time`.
pub fn trace_columns() -> Vec<String> {
    let mut c: Vec<String> = BASE.iter().map(|s| s.to_string()).collect();
    for g in PER_LEG {
        for leg in LEG_NAMES {
            c.push(format!("{g}_{leg}"));
        }
    }
    c.extend(TAIL.iter().map(|s| s.to_string()));
    c
}

/// Sampled time series, stored by column.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    /// Column names, see [`trace_columns`].
    pub columns: Vec<String>,
    /// One `Vec` per column, all the same length.
    pub data: Vec<Vec<f64>>,
}

impl Trace {
    fn with_capacity(rows: usize) -> Self {
        let columns = trace_columns();
        let data = (0..columns.len())
            .map(|_| Vec::with_capacity(rows))
            .collect();
        Self { columns, data }
    }

    /// The column called `name`, if any.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        let i = self.columns.iter().position(|c| c == name)?;
        Some(&self.data[i])
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.data.first().map_or(0, Vec::len)
    }

    /// `true` without rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn push(&mut self, row: &[f64; TRACE_COLUMNS]) {
        for (col, &v) in self.data.iter_mut().zip(row) {
            col.push(v);
        }
    }

    /// Writes the trace as CSV: a header line, then one line per row; floats in Rust's
    /// shortest round-trip form (`{}`), so a reader recovers the exact bits. Formatting
    /// dominates the cost of writing, so long traces are formatted in row blocks on
    /// several threads (the bytes are the same whatever the thread count).
    pub fn write_csv(&self, w: &mut impl std::io::Write) -> std::io::Result<()> {
        w.write_all(self.columns.join(",").as_bytes())?;
        w.write_all(b"\n")?;
        let rows = self.len();
        let threads = std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(8)
            .min(rows / 1000)
            .max(1);
        if threads == 1 {
            let mut buf = Vec::with_capacity(rows * self.columns.len() * 12);
            self.format_rows(0..rows, &mut buf);
            return w.write_all(&buf);
        }
        let per = rows.div_ceil(threads);
        let blocks: std::io::Result<Vec<Vec<u8>>> = std::thread::scope(|scope| {
            let handles: Vec<_> = (0..threads)
                .map(|k| {
                    let range = (k * per).min(rows)..((k + 1) * per).min(rows);
                    scope.spawn(move || {
                        let mut buf = Vec::with_capacity(range.len() * self.columns.len() * 12);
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
            for (j, col) in self.data.iter().enumerate() {
                if j > 0 {
                    buf.push(b',');
                }
                let v = col[r];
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

/// One event of the run with the time it happened.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EventRecord {
    /// Time at the end of the step that produced it, s.
    pub time: f64,
    /// Steps taken when it happened.
    pub step: u64,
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
    /// The speed SPEC section 8 predicts for this switch: `x_up v0` upward, `v0 / x_up`
    /// downward, m/s.
    pub predicted_speed: f64,
}

/// A predicted switch speed of the rule (SPEC section 8).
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
    /// `true` for a fall, `false` for a diverged state.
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
    /// the closed forms of `model`. Shared by [`run`]'s summary and the Python binding's.
    pub fn new(model: &Model, e: &EnergyTotals) -> Self {
        let b = &model.params().body;
        Self {
            model_per_m: e.model_per_distance(),
            muscle_hip_per_m: e.muscle_hip_per_distance(),
            muscle_theta_per_m: e.muscle_theta_per_distance(),
            basal_per_m: e.basal_per_distance(),
            measured_per_m: e.muscle_theta_per_distance() + e.basal_per_distance(),
            cost_of_transport: e.cost_of_transport(b.mass, b.gravity),
            min_per_m: model.energy.min_energy(),
            switch_per_m: model.switch_energy,
            k1: model.energy.k1,
            k2: model.energy.k2,
            optimal_amplitude: model.optimal_amplitude,
        }
    }
}

/// Every scalar result of a run, the full parameter set and the scenario itself, so that
/// the run can be repeated from `summary.json` alone.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub name: String,
    /// Simulated time, s (shorter than the scenario's duration if the run halted).
    pub duration: f64,
    /// Steps taken.
    pub steps: u64,
    /// `null`, or why the run stopped early.
    pub halted: Option<HaltRecord>,
    /// Number of falls (0 or 1: a fall ends the run).
    pub falls: u32,
    /// Name of the gait at the end.
    pub final_gait: String,
    /// Every gait switch, in order.
    pub switches: Vec<SwitchRecord>,
    /// Mean forward speed over the run, m/s.
    pub mean_speed: f64,
    /// Mean forward speed over the last 25 % of the scenario's duration, m/s (`null` if the
    /// run halted before that window began).
    pub mean_speed_last_quarter: f64,
    /// Forward distance travelled, m.
    pub distance: f64,
    /// Energies per distance.
    pub energy: EnergySummary,
    /// The ladder with each gait's speed of least energy.
    pub gaits: Vec<GaitSummary>,
    /// The switch speeds SPEC section 8 predicts between adjacent rungs.
    pub predicted_switch_speeds: Vec<PredictedSwitch>,
    /// The full parameter set used.
    pub params: Params,
    /// The scenario as read.
    pub scenario: Scenario,
}

/// Everything a run produces.
#[derive(Clone, Debug)]
pub struct RunOutput {
    /// Sampled every `scenario.output.every` steps, plus the last step.
    pub trace: Trace,
    /// Every touch-down, lift-off, switch and halt, with its time.
    pub events: Vec<EventRecord>,
    /// Scalar results, parameters and scenario.
    pub summary: Summary,
}

/// Runs `scenario` (validating it first). The same scenario always gives bit-identical
/// results. A fall is a result, not an error: it ends the run and shows in
/// `summary.halted` and `summary.falls`.
pub fn run(scenario: &Scenario) -> Result<RunOutput, ScenarioError> {
    scenario.validate()?;
    let model = Model::new(scenario.params()).map_err(param_error)?;
    let mut data = Data::new(&model, scenario.initial_gait(), scenario.initial_speed())
        .map_err(param_error)?;
    let dt = scenario.dt;
    let n = scenario.steps();
    let every = scenario.output.every;
    let rows = (n / every + 1) as usize;
    let mut trace = Trace::with_capacity(rows);
    let mut events = Vec::new();
    let mut switches = Vec::new();
    // Steps done when the last quarter of the duration begins.
    let k_quarter = n - n / 4;
    let mut x_quarter = (k_quarter == 0).then_some(0.0);
    let mut halted = None;
    let names: Vec<String> = model.params().gaits.names().map(String::from).collect();

    for k in 0..n {
        // Times as multiples of dt, so profile steps land exactly on their step.
        let t = k as f64 * dt;
        let v = scenario.speed.at(t);
        let report =
            step(&model, &mut data, v).map_err(|source| ScenarioError::Step { time: t, source })?;
        let done = k + 1;
        let t_end = done as f64 * dt;
        for e in &report.events {
            events.push(EventRecord {
                time: t_end,
                step: done,
                event: *e,
            });
            match e {
                Event::Switch(s) => {
                    let (from, to) = (s.from as usize, s.to as usize);
                    let (up, down) = model.predicted_switch_speeds(from);
                    switches.push(SwitchRecord {
                        time: t_end,
                        from,
                        to,
                        from_name: names[from].clone(),
                        to_name: names[to].clone(),
                        speed: s.speed,
                        speed_command: v,
                        energy: s.energy,
                        amplitude: s.amplitude,
                        predicted_speed: if to > from { up } else { down },
                    });
                }
                Event::Halt(h) => {
                    halted = Some(HaltRecord {
                        time: t_end,
                        reason: h.to_string(),
                        code: *h,
                        fall: h.is_fall(),
                    })
                }
                _ => {}
            }
        }
        let stop = halted.is_some();
        if done % every == 0 || done == n || stop {
            trace.push(&trace_row(&model, &data, &report, t_end));
        }
        if done == k_quarter {
            x_quarter = Some(data.plant.position[0]);
        }
        if stop {
            break;
        }
    }

    let steps = data.steps;
    let duration = steps as f64 * dt;
    let e = &data.energy;
    let mean_speed_last_quarter = match x_quarter {
        Some(x0) if steps > k_quarter => {
            (data.plant.position[0] - x0) / ((steps - k_quarter) as f64 * dt)
        }
        _ => f64::NAN,
    };
    let (gaits, predicted) = ladder_summary(&model, &names);
    let summary = Summary {
        name: scenario.name.clone(),
        duration,
        steps,
        falls: u32::from(halted.as_ref().is_some_and(|h| h.fall)),
        halted,
        final_gait: names[data.gait()].clone(),
        switches,
        mean_speed: e.mean_speed(),
        mean_speed_last_quarter,
        distance: e.distance,
        energy: EnergySummary::new(&model, e),
        gaits,
        predicted_switch_speeds: predicted,
        params: model.params().clone(),
        scenario: scenario.clone(),
    };
    Ok(RunOutput {
        trace,
        events,
        summary,
    })
}

/// The gait ladder of `model` as the summary lists it: each gait (name, duty factor,
/// optimal speed v0 in m/s, period in s) and the switch speeds SPEC section 8 predicts
/// (m/s) from each gait to its neighbours (per gait: up, then down). `names` are the
/// ladder's gait names, slowest first. Shared by [`run`]'s summary and the Python binding's run summaries.
pub fn ladder_summary(model: &Model, names: &[String]) -> (Vec<GaitSummary>, Vec<PredictedSwitch>) {
    let mut gaits = Vec::with_capacity(names.len());
    let mut predicted = Vec::with_capacity(2 * names.len().saturating_sub(1));
    for (i, name) in names.iter().enumerate() {
        let g = model.gait(i);
        gaits.push(GaitSummary {
            name: name.clone(),
            beta: g.beta,
            optimal_speed: model.optimal_speed(i),
            period: g.period,
        });
        let (up, down) = model.predicted_switch_speeds(i);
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

/// One trace row, in the order of [`trace_columns`], after the step that ended at `time`
/// (s): `data` as it is after the step, `report` what the step returned. The one row
/// builder of the project: [`run`] and the Python binding's `Simulator.run` both record
/// with it, so their traces agree bit for bit.
#[inline]
pub fn trace_row(
    model: &Model,
    data: &Data,
    report: &StepReport,
    time: f64,
) -> [f64; TRACE_COLUMNS] {
    let mut r = [0.0; TRACE_COLUMNS];
    let d = &report.diagnostics;
    let p = &data.plant;
    let cpg = &data.controller.cpg;
    let gait = d.gait as usize;
    let base = [
        time,
        p.position[0],
        p.position[1],
        p.position[2],
        p.velocity[0],
        p.velocity[1],
        p.velocity[2],
        d.speed_command,
        gait as f64,
        model.gait(gait).beta,
        cpg.d1,
        cpg.d2,
    ];
    r[..BASE.len()].copy_from_slice(&base);
    let mut j = BASE.len();
    let b = |x: bool| if x { 1.0 } else { 0.0 };
    for group in 0..PER_LEG.len() {
        for i in 0..LEG_NAMES.len() {
            let leg = &d.legs[i];
            r[j] = match group {
                0 => cpg.phase[i],
                1 => p.legs[i].theta,
                2 => p.legs[i].length,
                3 => b(p.legs[i].contact),
                4 => b(leg.active),
                5 => leg.tau[0],
                6 => leg.tau[1],
                7 => leg.tau[2],
                8 => leg.force[0],
                9 => leg.force[1],
                10 => leg.friction_ratio,
                _ => leg.hip_target,
            };
            j += 1;
        }
    }
    let e = &data.energy;
    let body = &model.params().body;
    let tail = [
        d.energy,
        d.amplitude,
        e.muscle_hip_per_distance(),
        e.muscle_theta_per_distance(),
        e.basal_per_distance(),
        e.cost_of_transport(body.mass, body.gravity),
    ];
    r[j..].copy_from_slice(&tail);
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::{SpeedPoint, SpeedProfile};

    /// `x` wrapped to [-pi, pi).
    fn wrap_pi(x: f64) -> f64 {
        let tau = 2.0 * std::f64::consts::PI;
        x - tau * ((x + std::f64::consts::PI) / tau).floor()
    }

    fn short(profile: SpeedProfile, gait: &str, duration: f64) -> Scenario {
        let mut s = Scenario::new("t", duration, profile);
        s.initial.gait = Some(gait.into());
        s
    }

    #[test]
    fn columns_follow_the_contract() {
        let c = trace_columns();
        assert_eq!(c.len(), TRACE_COLUMNS);
        assert_eq!(TRACE_COLUMNS, 66);
        assert_eq!(&c[..3], &["time", "X", "Y"]);
        assert_eq!(
            &c[12..16],
            &["phase_LF", "phase_RF", "phase_LH", "phase_RH"]
        );
        assert_eq!(c[TRACE_COLUMNS - 1], "cot");
        let mut u = c.clone();
        u.sort();
        u.dedup();
        assert_eq!(u.len(), c.len(), "duplicate column names");
    }

    #[test]
    fn runs_are_bit_identical_and_csv_keeps_the_bits() {
        let s = short(
            SpeedProfile::Steps {
                initial: 1.0,
                steps: vec![SpeedPoint {
                    time: 0.5,
                    speed: 2.5,
                }],
            },
            "walk",
            1.5,
        );
        let a = run(&s).unwrap();
        let b = run(&s).unwrap();
        assert_eq!(a.trace, b.trace);
        let ja = serde_json::to_string(&a.summary).unwrap();
        assert_eq!(ja, serde_json::to_string(&b.summary).unwrap());

        assert_eq!(a.trace.len(), 1500 / 10);
        assert!(a.trace.data.iter().all(|c| c.len() == a.trace.len()));
        let mut csv = Vec::new();
        a.trace.write_csv(&mut csv).unwrap();
        let text = String::from_utf8(csv).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next().unwrap(), a.trace.columns.join(","));
        for (r, line) in lines.enumerate() {
            for (j, cell) in line.split(',').enumerate() {
                let v: f64 = cell.parse().unwrap();
                assert_eq!(v.to_bits(), a.trace.data[j][r].to_bits(), "row {r} col {j}");
            }
        }
    }

    #[test]
    fn block_formatting_matches_plain_display() {
        // Enough rows for several formatting threads, with the special cases of the fast
        // path (0, -0, 1) and values Display writes without an exponent.
        let mut t = Trace::with_capacity(5003);
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        for r in 0..5003 {
            let mut row = [0.0; TRACE_COLUMNS];
            for (j, v) in row.iter_mut().enumerate() {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                *v = match (r + j) % 7 {
                    0 => 0.0,
                    1 => -0.0,
                    2 => 1.0,
                    3 => f64::from_bits(x),
                    4 => (x >> 11) as f64 * 1e-20,
                    5 => -((x >> 40) as f64),
                    _ => 1.0 + f64::EPSILON,
                };
            }
            t.push(&row);
        }
        let mut got = Vec::new();
        t.write_csv(&mut got).unwrap();
        let mut want = t.columns.join(",") + "\n";
        for r in 0..t.len() {
            let cells: Vec<String> = t.data.iter().map(|c| format!("{}", c[r])).collect();
            want += &cells.join(",");
            want.push('\n');
        }
        assert!(String::from_utf8(got).unwrap() == want);
    }

    #[test]
    fn every_row_is_written_once_on_both_formatting_paths() {
        // Below 2000 rows one thread formats; above, blocks of rows on several. Around
        // the boundaries no row may be lost or doubled: count the lines and check each.
        for rows in [0usize, 1, 2, 999, 1000, 1999, 2000, 2001, 3001, 8003] {
            let mut t = Trace::with_capacity(rows);
            for r in 0..rows {
                let mut row = [0.0; TRACE_COLUMNS];
                for (j, v) in row.iter_mut().enumerate() {
                    *v = (r * TRACE_COLUMNS + j) as f64 + 0.5;
                }
                t.push(&row);
            }
            let mut csv = Vec::new();
            t.write_csv(&mut csv).unwrap();
            let text = String::from_utf8(csv).unwrap();
            assert!(text.ends_with('\n'));
            let lines: Vec<&str> = text.lines().collect();
            assert_eq!(lines.len(), rows + 1, "{rows} rows");
            assert_eq!((t.len(), t.is_empty()), (rows, rows == 0));
            for (r, line) in lines[1..].iter().enumerate() {
                let first: f64 = line.split(',').next().unwrap().parse().unwrap();
                assert_eq!(
                    first,
                    (r * TRACE_COLUMNS) as f64 + 0.5,
                    "{rows} rows: line {r}"
                );
                assert_eq!(line.split(',').count(), TRACE_COLUMNS);
            }
        }
    }

    #[test]
    fn the_last_quarter_mean_speed_follows_the_speed_loop() {
        // A steady 1 m/s walk commanded 1.5 m/s from t = 1 s (no switch: E stays below
        // E_sw). The legs deliver B_X (v_d - X') exactly, so each step X' moves by
        // k (v_d - X'), k = B_X dt / m, and X by dt X'. Over 8000 steps the last quarter
        // is steps 6001..8000 (2 s).
        let s = short(
            SpeedProfile::Steps {
                initial: 1.0,
                steps: vec![SpeedPoint {
                    time: 1.0,
                    speed: 1.5,
                }],
            },
            "walk",
            8.0,
        );
        let out = run(&s).unwrap();
        assert!(out.summary.switches.is_empty());
        let k = s.control.b_x * s.dt / s.body.mass;
        let (mut x, mut x_q, mut v) = (0.0, 0.0, 1.0);
        for j in 1..=8000 {
            let command = if j <= 1000 { 1.0 } else { 1.5 };
            v += k * (command - v);
            x += s.dt * v;
            if j == 6000 {
                x_q = x;
            }
        }
        let want_quarter = (x - x_q) / 2.0;
        let want_mean = x / 8.0;
        let got = (out.summary.mean_speed_last_quarter, out.summary.mean_speed);
        assert!(
            (got.0 - want_quarter).abs() < 1e-12,
            "{got:?} vs {want_quarter}"
        );
        assert!((got.1 - want_mean).abs() < 1e-12, "{got:?} vs {want_mean}");
        assert!((out.summary.distance - x).abs() < 1e-12);
    }

    #[test]
    fn each_switch_carries_the_prediction_for_its_direction() {
        // SPEC 8: up at x_up v0 of the gait left, down at v0 / x_up.
        let r: f64 = 1.2;
        let x = r + (r * r - 1.0).sqrt();
        for (gait, a, b, want) in [("walk", 1.0, 3.0, x), ("trot", 3.0, 1.0, 3.0 / x)] {
            let s = short(
                SpeedProfile::Steps {
                    initial: a,
                    steps: vec![SpeedPoint {
                        time: 0.5,
                        speed: b,
                    }],
                },
                gait,
                4.0,
            );
            let out = run(&s).unwrap();
            assert_eq!(out.summary.switches.len(), 1, "{gait}");
            let sw = &out.summary.switches[0];
            assert!(
                (sw.predicted_speed - want).abs() < 1e-12,
                "{gait}: {}",
                sw.predicted_speed
            );
            assert_eq!(sw.speed_command, b);
        }
    }

    #[test]
    fn the_step_lands_on_its_time_and_rows_are_every_n_steps() {
        let mut s = short(
            SpeedProfile::Steps {
                initial: 1.0,
                steps: vec![SpeedPoint {
                    time: 0.25,
                    speed: 1.5,
                }],
            },
            "walk",
            0.5,
        );
        s.output.every = 1;
        let out = run(&s).unwrap();
        let t = out.trace.column("time").unwrap();
        let v = out.trace.column("speed_command").unwrap();
        assert_eq!(t.len(), 500);
        // Row k ends step k + 1, which was commanded with the profile at k dt.
        assert_eq!(v[249], 1.0);
        assert_eq!(v[250], 1.5);
        assert!((t[0] - 0.001).abs() < 1e-15 && (t[499] - 0.5).abs() < 1e-12);
        assert_eq!(out.summary.steps, 500);
        assert_eq!(out.summary.falls, 0);
        assert!(out.summary.halted.is_none());
    }

    #[test]
    fn a_fall_ends_the_run_and_is_reported() {
        // No vertical feedback (K_Y, B_Y ~ 0): the controller still carries the weight in
        // stance, but nothing makes up for the bound's flight, half of each cycle (beta =
        // 1/4, fore pair in stance for LF phases [-pi/4, pi/4], hind pair a quarter cycle
        // later). So the trunk falls freely in flight and coasts in stance; integrated
        // here from that schedule alone, it reaches the ground at 0.777 s.
        let mut s = short(SpeedProfile::Constant { value: 9.0 }, "gallop", 30.0);
        s.control.k_y = 1e-9;
        s.control.b_y = 1e-9;
        s.switching.enabled = false;
        s.output.every = 7;
        let out = run(&s).unwrap();
        let h = out.summary.halted.as_ref().expect("the run should fall");
        let omega = 2.0 * std::f64::consts::PI * 0.75 / s.cpg.swing_time;
        let quarter = std::f64::consts::FRAC_PI_4;
        let in_stance = |phi: f64| wrap_pi(phi).abs() <= quarter;
        let (mut y, mut v, mut t) = (s.control.height, 0.0, 0.0);
        while y > 0.0 {
            let phi = omega * t;
            if !(in_stance(phi) || in_stance(phi - 2.0 * quarter)) {
                v -= s.body.gravity * s.dt;
            }
            y += v * s.dt;
            t += s.dt;
        }
        assert!(h.fall && h.code == HaltReason::TrunkOnGround, "{h:?}");
        assert!(
            (h.time - t).abs() <= 2.5e-3,
            "fell at {} s, the schedule says {t} s",
            h.time
        );
        assert_eq!(out.summary.falls, 1);
        assert_eq!(out.summary.steps, (h.time / s.dt).round() as u64);
        assert!((out.summary.duration - h.time).abs() < 1e-12);
        // The last trace row is the halting step, even off the every-7 grid.
        let t = out.trace.column("time").unwrap();
        assert!((t[t.len() - 1] - h.time).abs() < 1e-12);
        // Rows at steps 7, 14, ... and the halting step.
        assert_eq!(t.len() as u64, out.summary.steps.div_ceil(7));
        let last = out.events.last().unwrap();
        assert!(matches!(last.event, Event::Halt(_)));
        assert_eq!(last.step, out.summary.steps);
        assert!(out.summary.mean_speed_last_quarter.is_nan());
    }

    #[test]
    fn predicted_switch_speeds_follow_the_closed_form() {
        let s = short(SpeedProfile::Constant { value: 1.0 }, "walk", 0.01);
        let out = run(&s).unwrap();
        let r: f64 = 1.2;
        let x = r + (r * r - 1.0).sqrt();
        let want = [(0, 1, x), (1, 2, 3.0 * x), (1, 0, 3.0 / x), (2, 1, 9.0 / x)];
        for (from, to, v) in want {
            let p = out
                .summary
                .predicted_switch_speeds
                .iter()
                .find(|p| p.from == from && p.to == to)
                .unwrap();
            assert!(
                (p.speed - v).abs() < 1e-9,
                "{from}->{to}: {} vs {v}",
                p.speed
            );
            let names = ["walk", "trot", "gallop"];
            assert_eq!(
                (p.from_name.as_str(), p.to_name.as_str()),
                (names[from], names[to])
            );
        }
        assert_eq!(out.summary.predicted_switch_speeds.len(), 4);
        // Per gait: beta, v0 = 3 (1 - beta) / beta, T = T_sw / (1 - beta).
        let gaits = &out.summary.gaits;
        assert_eq!(gaits.len(), 3);
        for (g, (name, beta)) in gaits
            .iter()
            .zip([("walk", 0.75), ("trot", 0.5), ("gallop", 0.25)])
        {
            assert_eq!((g.name.as_str(), g.beta), (name, beta));
            assert!((g.optimal_speed - 3.0 * (1.0 - beta) / beta).abs() < 1e-12);
            assert!((g.period - 0.35 / (1.0 - beta)).abs() < 1e-12);
        }
    }
}
