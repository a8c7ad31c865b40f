//! Running tasks and assembling their results into tables, the same whatever ran them
//! (serially, on rayon threads, in Python processes, on a Dask cluster).

use crate::definition::{Sweep, Task};
use crate::error::SweepError;
use crate::experiments::{cost_run, transition_map, CostResult, TransitionResult};
use quadgait_scenario::write_atomic;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

/// What one task produced.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum TaskResult {
    /// A transition map.
    Transition {
        /// Grid point.
        point: usize,
        /// The result.
        result: TransitionResult,
    },
    /// A steady run.
    Cost {
        /// Grid point.
        point: usize,
        /// The result.
        result: CostResult,
    },
}

impl TaskResult {
    /// As JSON (exact floats, NaN written as null), for shipping between processes.
    pub fn to_json_string(&self) -> String {
        serde_json::to_string(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }

    /// From [`TaskResult::to_json_string`]. null floats read back as NaN.
    pub fn from_json_str(text: &str) -> Result<Self, SweepError> {
        let v: serde_json::Value =
            serde_json::from_str(text).map_err(|e| SweepError::invalid("result", e.to_string()))?;
        serde_json::from_value(nulls_to_nan(v))
            .map_err(|e| SweepError::invalid("result", e.to_string()))
    }
}

/// serde_json writes NaN as null; reading back, null where a float is expected means NaN.
/// (`halted` is the only field that is legitimately null, and it is an `Option`.)
fn nulls_to_nan(v: serde_json::Value) -> serde_json::Value {
    use serde_json::Value;
    match v {
        Value::Object(m) => Value::Object(
            m.into_iter()
                .map(|(k, x)| {
                    let x = if x.is_null() && k != "halted" {
                        Value::from(f64::NAN)
                    } else {
                        nulls_to_nan(x)
                    };
                    (k, x)
                })
                .collect(),
        ),
        Value::Array(a) => Value::Array(a.into_iter().map(nulls_to_nan).collect()),
        x => x,
    }
}

/// Runs one task of `sweep`.
pub fn run_task(sweep: &Sweep, task: Task) -> Result<TaskResult, SweepError> {
    match task {
        Task::Transition { point } => {
            let p = sweep.point(point)?;
            let map = sweep.transition_map.as_ref().ok_or_else(|| {
                SweepError::invalid("transition_map", "the sweep has no [transition_map]".into())
            })?;
            Ok(TaskResult::Transition {
                point,
                result: transition_map(&p.params, map, point)?,
            })
        }
        Task::Cost { point, gait, speed } => {
            let p = sweep.point(point)?;
            let table = sweep.cost_table.as_ref().ok_or_else(|| {
                SweepError::invalid("cost_table", "the sweep has no [cost_table]".into())
            })?;
            let v = *table.speeds.get(speed).ok_or_else(|| {
                SweepError::invalid("cost_table.speeds", format!("no speed index {speed}"))
            })?;
            if gait >= p.params.gaits.len() {
                return Err(SweepError::invalid(
                    "cost_table.gaits",
                    format!("no gait index {gait}"),
                ));
            }
            Ok(TaskResult::Cost {
                point,
                result: cost_run(&p.params, table, gait, v, point)?,
            })
        }
    }
}

/// Runs every task on a rayon pool of `jobs` threads (0: all cores), calling `progress`
/// after each. Results are in task order, so the tables do not depend on `jobs`.
pub fn run(
    sweep: &Sweep,
    jobs: usize,
    progress: impl Fn() + Sync,
) -> Result<SweepResult, SweepError> {
    use rayon::prelude::*;
    let tasks = sweep.tasks();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| SweepError::invalid("jobs", e.to_string()))?;
    let results: Result<Vec<TaskResult>, SweepError> = pool.install(|| {
        tasks
            .par_iter()
            .map(|&t| {
                let r = run_task(sweep, t);
                progress();
                r
            })
            .collect()
    });
    SweepResult::assemble(sweep, results?)
}

/// The sweep's tables.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepResult {
    /// The definition used.
    pub sweep: Sweep,
    /// Grid values of each point, `(key, value)` in key order.
    pub points: Vec<Vec<(String, serde_json::Value)>>,
    /// Transition maps, by point.
    pub transitions: Vec<(usize, TransitionResult)>,
    /// Steady runs, by point, gait, speed.
    pub costs: Vec<(usize, CostResult)>,
}

/// File names of a sweep's outputs.
pub const TRANSITION_FILE: &str = "transition_map.csv";
/// The cost table.
pub const COST_FILE: &str = "cost_table.csv";
/// The definition and the grid.
pub const SWEEP_FILE: &str = "sweep.json";

impl SweepResult {
    /// Puts task results (in any order) into tables ordered by task.
    pub fn assemble(sweep: &Sweep, mut results: Vec<TaskResult>) -> Result<Self, SweepError> {
        let order = |r: &TaskResult| match r {
            TaskResult::Transition { point, .. } => (*point, 0usize, 0usize, 0.0f64),
            TaskResult::Cost { point, result } => (*point, 1, result.gait, result.speed_command),
        };
        results.sort_by(|a, b| {
            order(a)
                .partial_cmp(&order(b))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        let expected = sweep.tasks().len();
        if results.len() != expected {
            return Err(SweepError::invalid(
                "results",
                format!("{} task results for {expected} tasks", results.len()),
            ));
        }
        let points = (0..sweep.num_points())
            .map(|i| sweep.point(i).map(|p| p.values))
            .collect::<Result<_, _>>()?;
        let mut transitions = Vec::new();
        let mut costs = Vec::new();
        for r in results {
            match r {
                TaskResult::Transition { point, result } => transitions.push((point, result)),
                TaskResult::Cost { point, result } => costs.push((point, result)),
            }
        }
        Ok(Self {
            sweep: sweep.clone(),
            points,
            transitions,
            costs,
        })
    }

    fn grid_header(&self) -> String {
        let mut h = String::from("point");
        for k in self.sweep.grid.keys() {
            h.push(',');
            h.push_str(k);
        }
        h
    }

    fn grid_cells(&self, point: usize) -> String {
        let mut s = point.to_string();
        for (_, v) in &self.points[point] {
            s.push(',');
            match v {
                serde_json::Value::String(x) => s.push_str(x),
                x => s.push_str(&x.to_string()),
            }
        }
        s
    }

    /// `transition_map.csv`: one row per point and adjacent pair of rungs.
    pub fn transition_csv(&self, w: &mut impl Write) -> std::io::Result<()> {
        writeln!(w, "{},lower,upper,up_speed,down_speed,hysteresis,predicted_up,predicted_down,switches,halted", self.grid_header())?;
        for (p, t) in &self.transitions {
            for r in &t.rungs {
                writeln!(
                    w,
                    "{},{},{},{},{},{},{},{},{},{}",
                    self.grid_cells(*p),
                    r.lower_name,
                    r.upper_name,
                    r.up_speed,
                    r.down_speed,
                    r.hysteresis,
                    r.predicted_up,
                    r.predicted_down,
                    t.switches,
                    t.halted.as_deref().unwrap_or("")
                )?;
            }
        }
        Ok(())
    }

    /// `cost_table.csv`: one row per point, gait and speed.
    pub fn cost_csv(&self, w: &mut impl Write) -> std::io::Result<()> {
        writeln!(
            w,
            "{},gait,beta,speed_command,mean_speed,model_energy,muscle_hip_per_m,muscle_theta_per_m,basal_per_m,measured_per_m,cost_of_transport,peak_force,friction_needed,fell",
            self.grid_header()
        )?;
        for (p, c) in &self.costs {
            writeln!(
                w,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                self.grid_cells(*p),
                c.gait_name,
                c.beta,
                c.speed_command,
                c.mean_speed,
                c.model_energy,
                c.muscle_hip_per_m,
                c.muscle_theta_per_m,
                c.basal_per_m,
                c.measured_per_m,
                c.cost_of_transport,
                c.peak_force,
                c.friction_needed,
                c.fell as u8
            )?;
        }
        Ok(())
    }

    /// Writes the tables, `sweep.json` and the plots into `dir` (created if needed), each
    /// file atomically. Returns the paths written.
    pub fn write_to(&self, dir: &Path) -> Result<Vec<PathBuf>, SweepError> {
        quadgait_scenario::write::create_dir(dir)?;
        let mut written = Vec::new();
        if self.sweep.transition_map.is_some() {
            let p = dir.join(TRANSITION_FILE);
            write_atomic(&p, |w| self.transition_csv(w))?;
            written.push(p);
        }
        if self.sweep.cost_table.is_some() {
            let p = dir.join(COST_FILE);
            write_atomic(&p, |w| self.cost_csv(w))?;
            written.push(p);
        }
        let p = dir.join(SWEEP_FILE);
        let doc = serde_json::json!({
            "sweep": self.sweep,
            "points": self.points.iter().map(|vals| vals.iter().cloned().collect::<serde_json::Map<_, _>>()).collect::<Vec<_>>(),
            "tasks": self.sweep.tasks().len(),
        });
        write_atomic(&p, |w| {
            serde_json::to_writer_pretty(&mut *w, &doc).map_err(std::io::Error::other)?;
            writeln!(w)
        })?;
        written.push(p);
        written.extend(crate::plot::write_plots(self, dir)?);
        Ok(written)
    }
}
