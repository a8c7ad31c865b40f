//! Running a scenario: its model and state through the one run loop and recorder, and the
//! summary with the scenario beside it.

use crate::error::ScenarioError;
use crate::plan::Plan;
use crate::record::{record_run, trace_rows, EventRecord, RunSummary, Trace};
use crate::scenario::{Scenario, MAX_TRACE_ROWS};
use serde::Serialize;

/// Every scalar result of a run and the scenario itself (with every parameter, once), so
/// that the run can be repeated from `summary.json` alone.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub name: String,
    /// The run's results (serialized in place: `duration`, `steps`, `switches`, ...).
    #[serde(flatten)]
    pub run: RunSummary,
    /// The scenario as read, parameters included.
    pub scenario: Scenario,
}

/// Everything a run produces.
#[derive(Clone, Debug)]
pub struct RunOutput {
    /// The start, then a row every `scenario.output.every` steps and the last step.
    pub trace: Trace,
    /// Every touch-down, lift-off, switch and halt, with its time.
    pub events: Vec<EventRecord>,
    /// Scalar results and the scenario.
    pub summary: Summary,
}

/// Runs `scenario` (validating it first). The same scenario always gives bit-identical
/// results. A fall is a result, not an error: it ends the run and shows in
/// `summary.run.halted` and `summary.run.falls`.
pub fn run(scenario: &Scenario) -> Result<RunOutput, ScenarioError> {
    run_plan(&Plan::new(scenario.clone())?)
}

/// Runs a validated plan, the whole trace kept in memory (at most [`MAX_TRACE_ROWS`] rows;
/// none with `output.trace = false`). [`crate::run_to_folder`] streams a run of any length
/// to disk instead.
pub fn run_plan(plan: &Plan) -> Result<RunOutput, ScenarioError> {
    let (scenario, model) = (plan.scenario(), plan.model());
    let mut data = *plan.initial_state();
    let out = &scenario.output;
    let rows = trace_rows(plan.steps(), out.every);
    if out.trace && rows > MAX_TRACE_ROWS {
        return Err(ScenarioError::invalid(
            "output.every",
            format!(
                "output.every = {} gives {rows} trace rows, more than the {MAX_TRACE_ROWS} a run \
                 keeps in memory: raise output.every to at least {}, set output.trace = false, \
                 or run it with `quadgait run`, which streams the trace to disk without a limit",
                out.every,
                plan.steps().div_ceil(MAX_TRACE_ROWS - 1)
            ),
        ));
    }
    let every = out.trace.then_some(out.every);
    let rec = record_run(model, &mut data, plan.steps(), every, |t| {
        Ok::<f64, core::convert::Infallible>(scenario.speed.at(t))
    })
    .map_err(|e| ScenarioError::Step {
        time: data.time,
        source: e.into(),
    })?;
    Ok(RunOutput {
        trace: rec.trace,
        events: rec.events,
        summary: Summary {
            name: scenario.name.clone(),
            run: rec.summary,
            scenario: scenario.clone(),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::columns::{trace_columns, TRACE_COLUMNS};
    use crate::profile::{SpeedPoint, SpeedProfile};
    use quadgait_core::{Event, HaltReason};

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

        // The start, then every 10th of 1500 steps.
        assert_eq!(a.trace.len(), 1 + 1500 / 10);
        assert_eq!(a.trace.values().len(), a.trace.len() * TRACE_COLUMNS);
        let mut csv = Vec::new();
        a.trace.write_csv(&mut csv).unwrap();
        let text = String::from_utf8(csv).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next().unwrap(), trace_columns().join(","));
        for (r, line) in lines.enumerate() {
            let row = a.trace.row(r).unwrap();
            for (j, cell) in line.split(',').enumerate() {
                let v: f64 = cell.parse().unwrap();
                assert_eq!(v.to_bits(), row[j].to_bits(), "row {r} col {j}");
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
        let mut want = trace_columns().join(",") + "\n";
        for row in t.rows() {
            let cells: Vec<String> = row.iter().map(|v| format!("{v}")).collect();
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
        assert!(out.summary.run.switches.is_empty());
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
        let got = (
            out.summary.run.mean_speed_last_quarter,
            out.summary.run.mean_speed,
        );
        assert!(
            (got.0 - want_quarter).abs() < 1e-12,
            "{got:?} vs {want_quarter}"
        );
        assert!((got.1 - want_mean).abs() < 1e-12, "{got:?} vs {want_mean}");
        assert!((out.summary.run.distance - x).abs() < 1e-12);
    }

    #[test]
    fn each_switch_carries_the_prediction_for_its_direction() {
        // MODEL.md section 8: up at x_up v0 of the gait left, down at v0 / x_up.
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
            assert_eq!(out.summary.run.switches.len(), 1, "{gait}");
            let sw = &out.summary.run.switches[0];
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
        assert_eq!(t.len(), 501);
        // Row 0 is the start, no step: no command. Row k ends step k, which was commanded
        // with the profile at (k - 1) dt.
        assert!(v[0].is_nan() && t[0] == 0.0);
        assert_eq!(v[250], 1.0);
        assert_eq!(v[251], 1.5);
        assert!((t[1] - 0.001).abs() < 1e-15 && (t[500] - 0.5).abs() < 1e-12);
        assert_eq!(out.summary.run.steps, 500);
        assert_eq!(out.summary.run.falls, 0);
        assert!(out.summary.run.halted.is_none());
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
        let h = out
            .summary
            .run
            .halted
            .as_ref()
            .expect("the run should fall");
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
        assert_eq!(out.summary.run.falls, 1);
        assert_eq!(out.summary.run.steps, (h.time / s.dt).round() as u64);
        assert!((out.summary.run.duration - h.time).abs() < 1e-12);
        // The last trace row is the halting step, even off the every-7 grid.
        let t = out.trace.column("time").unwrap();
        assert!((t[t.len() - 1] - h.time).abs() < 1e-12);
        // The start, rows at steps 7, 14, ... and the halting step.
        assert_eq!(t.len() as u64, 1 + out.summary.run.steps.div_ceil(7));
        let last = out.events.last().unwrap();
        assert!(matches!(last.event, Event::Halt(_)));
        assert_eq!(last.step, out.summary.run.steps);
        assert!(out.summary.run.mean_speed_last_quarter.is_nan());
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
                .run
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
        assert_eq!(out.summary.run.predicted_switch_speeds.len(), 4);
        // Per gait: beta, v0 = 3 (1 - beta) / beta, T = T_sw / (1 - beta).
        let gaits = &out.summary.run.gaits;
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
