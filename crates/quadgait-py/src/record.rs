//! Recording a run in Rust: the rows of the trace in one row-major buffer, filled step by
//! step without touching Python, handed to numpy once at the end.
//!
//! The columns, their order and their meaning are those of `quadgait_scenario`'s trace
//! (the CLI's trace.csv; see `quadgait_scenario::trace_columns`), and each row is built by
//! the scenario crate's own [`quadgait_scenario::trace_row`], so `Simulator.run` and
//! `run_scenario` (and the CLI) agree bit for bit: state columns are the values at `time`
//! (after the step), efforts and forces belong to the step that ends at `time`, the
//! per-metre energy columns integrate since the simulator's start (or its last reset). A
//! row is kept every `every` steps, after the last step and after a halt.

use quadgait_core::events::Event;
use quadgait_core::{Data, EnergyTotals, Model, StepReport};
use quadgait_scenario::trace_row;

/// Number of trace columns.
pub const NUM_COLUMNS: usize = quadgait_scenario::TRACE_COLUMNS;

/// The trace column names, in order.
pub fn column_names() -> Vec<String> {
    quadgait_scenario::trace_columns()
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
        steps: b.steps.saturating_sub(a.steps),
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
        self.rows
            .extend_from_slice(&trace_row(model, data, report, time));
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

#[cfg(test)]
mod tests {
    use super::*;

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
