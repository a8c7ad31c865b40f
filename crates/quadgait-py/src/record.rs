//! Recording a run in Rust: one `Vec<f64>` per trace column, filled step by step without
//! touching Python, handed to numpy once at the end.
//!
//! The columns, their order and their meaning are those of `quadgait_scenario`'s trace
//! (the CLI's trace.csv; see `quadgait_scenario::trace_columns`): state columns are the
//! values at `time` (after the step), efforts and forces belong to the step that ends at
//! `time`, the per-metre energy columns integrate since the simulator's start (or its
//! last reset). A row is kept every `every` steps, after the last step and after a halt.
//! The scenario crate keeps its row builder private, so it is mirrored here; a test
//! checks `Simulator.run` against `run_scenario` bit for bit.

use quadgait_core::events::Event;
use quadgait_core::{Data, EnergyTotals, Model, StepReport, LEG_NAMES, NUM_LEGS};

/// Scalar columns before the per-leg groups.
const HEAD: [&str; 12] = [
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
/// Per-leg groups, each with four columns.
const LEG_GROUPS: [&str; 12] = [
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
/// Scalar columns after the per-leg groups.
const TAIL: [&str; 6] = [
    "E_model",
    "amplitude",
    "muscle_hip_per_m",
    "muscle_theta_per_m",
    "basal_per_m",
    "cot",
];

const NUM_GROUPS: usize = LEG_GROUPS.len();
/// Number of trace columns.
pub const NUM_COLUMNS: usize = HEAD.len() + NUM_GROUPS * NUM_LEGS + TAIL.len();

/// The trace column names, in order.
pub fn column_names() -> Vec<String> {
    let mut v: Vec<String> = HEAD.iter().map(|s| s.to_string()).collect();
    for g in &LEG_GROUPS {
        for leg in LEG_NAMES {
            v.push(format!("{g}_{leg}"));
        }
    }
    v.extend(TAIL.iter().map(|s| s.to_string()));
    v
}

/// One event with the time of the step that reported it (s, end of the step).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimedEvent {
    /// Time, s.
    pub time: f64,
    /// Speed command of that step, m/s.
    pub speed_command: f64,
    /// The event.
    pub event: Event,
}

/// The trace of a run, row-major (`rows` x [`NUM_COLUMNS`], one contiguous buffer: a
/// row is one 528-byte copy per kept step), and its events. numpy gets the buffer as an
/// `(n, NUM_COLUMNS)` array without a copy; columns and the per-leg `(n, 4)` groups are
/// views into it.
pub struct Recorder {
    /// Row-major values, `len() * NUM_COLUMNS` of them.
    pub rows: Vec<f64>,
    /// Every event, in order.
    pub events: Vec<TimedEvent>,
    every: u64,
    count: u64,
}

/// `b - a` for every integral.
pub fn energy_delta(b: &EnergyTotals, a: &EnergyTotals) -> EnergyTotals {
    EnergyTotals {
        distance: b.distance - a.distance,
        time: b.time - a.time,
        muscle_hip: b.muscle_hip - a.muscle_hip,
        muscle_theta: b.muscle_theta - a.muscle_theta,
        basal: b.basal - a.basal,
        mechanical: b.mechanical - a.mechanical,
        model: b.model - a.model,
    }
}

impl Recorder {
    /// A recorder keeping one row every `every` steps, with room for `rows` rows.
    pub fn new(every: u64, rows: usize) -> Self {
        Self {
            rows: Vec::with_capacity(rows.saturating_mul(NUM_COLUMNS)),
            events: Vec::new(),
            every: every.max(1),
            count: 0,
        }
    }

    /// Records the step just taken (`data` after it, `report` of it), which ended at
    /// `time` (s); `last` forces a row (the final step or a halt).
    #[inline]
    pub fn record(
        &mut self,
        model: &Model,
        data: &Data,
        report: &StepReport,
        time: f64,
        last: bool,
    ) {
        for e in &report.events {
            self.events.push(TimedEvent {
                time,
                speed_command: report.diagnostics.speed_command,
                event: *e,
            });
        }
        self.count += 1;
        if self.count % self.every != 0 && !last {
            return;
        }
        self.rows.extend_from_slice(&row(model, data, report, time));
    }

    /// Number of rows recorded.
    pub fn len(&self) -> usize {
        self.rows.len() / NUM_COLUMNS
    }

    /// `true` when no row was recorded.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Column `j` as a vector (tests).
    pub fn column(&self, j: usize) -> Vec<f64> {
        self.rows
            .iter()
            .skip(j)
            .step_by(NUM_COLUMNS)
            .copied()
            .collect()
    }
}

/// One trace row after a step that ended at `time` (s).
#[inline]
pub fn row(model: &Model, data: &Data, report: &StepReport, time: f64) -> [f64; NUM_COLUMNS] {
    let mut r = [0.0; NUM_COLUMNS];
    let d = &report.diagnostics;
    let p = &data.plant;
    let c = &data.controller;
    let g = d.gait as usize;
    let flag = |b: bool| if b { 1.0 } else { 0.0 };
    r[..HEAD.len()].copy_from_slice(&[
        time,
        p.position[0],
        p.position[1],
        p.position[2],
        p.velocity[0],
        p.velocity[1],
        p.velocity[2],
        d.speed_command,
        f64::from(d.gait),
        model.gait(g).beta,
        c.cpg.d1,
        c.cpg.d2,
    ]);
    let mut k = HEAD.len();
    for group in 0..NUM_GROUPS {
        for i in 0..NUM_LEGS {
            let leg = &d.legs[i];
            r[k] = match group {
                0 => c.cpg.phase[i],
                1 => p.legs[i].theta,
                2 => p.legs[i].length,
                3 => flag(p.legs[i].contact),
                4 => flag(leg.active),
                5 => leg.tau[0],
                6 => leg.tau[1],
                7 => leg.tau[2],
                8 => leg.force[0],
                9 => leg.force[1],
                10 => leg.friction_ratio,
                _ => leg.hip_target,
            };
            k += 1;
        }
    }
    let e = &data.energy;
    let b = &model.params().body;
    r[k..].copy_from_slice(&[
        d.energy,
        d.amplitude,
        e.muscle_hip_per_distance(),
        e.muscle_theta_per_distance(),
        e.basal_per_distance(),
        e.cost_of_transport(b.mass, b.gravity),
    ]);
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_the_scenario_crate_s() {
        assert_eq!(column_names(), quadgait_scenario::trace_columns());
    }

    #[test]
    fn names_match_the_contract_order_and_count() {
        let names = column_names();
        assert_eq!(names.len(), NUM_COLUMNS);
        assert_eq!(names.len(), 12 + 12 * 4 + 6);
        assert_eq!(&names[..3], ["time", "X", "Y"]);
        assert_eq!(names[12], "phase_LF");
        assert_eq!(names[15], "phase_RH");
        assert_eq!(names[names.len() - 7], "hip_target_RH");
        assert_eq!(names.last().unwrap(), "cot");
        let mut sorted = names.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len(), "column names are unique");
    }

    #[test]
    fn every_column_gets_one_value_per_kept_row() {
        let mut sim = quadgait_core::Simulator::new(Default::default(), "trot", 3.0).unwrap();
        let mut rec = Recorder::new(3, 10);
        for k in 0..10 {
            let r = sim.step(3.0).unwrap();
            rec.record(&sim.model, &sim.data, &r, (k + 1) as f64 * 0.001, k == 9);
        }
        // Steps 3, 6, 9 and the last one, 10.
        assert_eq!(rec.len(), 4);
        assert_eq!(rec.rows.len(), 4 * NUM_COLUMNS);
        assert_eq!(
            rec.column(0),
            [3.0 * 0.001, 6.0 * 0.001, 9.0 * 0.001, 10.0 * 0.001]
        );
    }
}
