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
        serde_json::from_str(text).map_err(|e| SweepError::invalid("result", e.to_string()))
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
                result: transition_map(&p.params, map, sweep.friction_threshold, point)?,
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
                result: cost_run(&p.params, table, sweep.friction_threshold, gait, v, point)?,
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
    ShardResults::merge(vec![ShardResults::run(sweep, 0, 1, jobs, progress)?])
}

/// Runs `tasks` of `sweep` on a rayon pool of `jobs` threads (0: all cores). Each result
/// goes to `on_result` with the task's position in `tasks` as soon as it is done (on the
/// worker's thread: a caller can keep a journal, so an interrupted sweep resumes); once
/// `stop()` is true no further task starts. Returns the results in the order of `tasks`,
/// `None` for a task that did not run.
pub fn run_tasks(
    sweep: &Sweep,
    tasks: &[Task],
    jobs: usize,
    on_result: impl Fn(usize, &TaskResult) + Sync,
    stop: impl Fn() -> bool + Sync,
) -> Result<Vec<Option<TaskResult>>, SweepError> {
    use rayon::prelude::*;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| SweepError::invalid("jobs", e.to_string()))?;
    pool.install(|| {
        tasks
            .par_iter()
            .enumerate()
            .map(|(i, &t)| {
                if stop() {
                    return Ok(None);
                }
                let r = run_task(sweep, t)?;
                on_result(i, &r);
                Ok(Some(r))
            })
            .collect()
    })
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

/// A text cell of a CSV row: quoted (RFC 4180) when it holds a comma, a quote or a line
/// break, as it is otherwise.
fn csv_text(s: &str) -> std::borrow::Cow<'_, str> {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\"")).into()
    } else {
        s.into()
    }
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
        // Exactly one result per task, whoever ran them.
        let key = |r: &TaskResult| {
            let (p, k, g, v) = order(r);
            (p, k, g, v.to_bits())
        };
        let got: Vec<_> = results.iter().map(key).collect();
        let speeds = sweep
            .cost_table
            .as_ref()
            .map(|c| c.speeds.clone())
            .unwrap_or_default();
        let mut want: Vec<_> = sweep
            .tasks()
            .into_iter()
            .map(|t| match t {
                Task::Transition { point } => (point, 0usize, 0usize, 0.0f64),
                Task::Cost { point, gait, speed } => (point, 1, gait, speeds[speed]),
            })
            .collect();
        want.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
        let want: Vec<_> = want
            .into_iter()
            .map(|(p, k, g, v)| (p, k, g, v.to_bits()))
            .collect();
        if got != want {
            return Err(SweepError::invalid(
                "results",
                format!(
                    "the {} task results do not match the sweep's {} tasks one for one",
                    got.len(),
                    want.len()
                ),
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
        writeln!(w, "{},lower,upper,up_speed,down_speed,hysteresis,predicted_up,predicted_down,switches,halted,peak_friction,valid", self.grid_header())?;
        for (p, t) in &self.transitions {
            for r in &t.rungs {
                writeln!(
                    w,
                    "{},{},{},{},{},{},{},{},{},{},{},{}",
                    self.grid_cells(*p),
                    r.lower_name,
                    r.upper_name,
                    r.up_speed,
                    r.down_speed,
                    r.hysteresis,
                    r.predicted_up,
                    r.predicted_down,
                    t.switches,
                    csv_text(t.halted.as_deref().unwrap_or("")),
                    t.peak_friction,
                    t.valid as u8
                )?;
            }
        }
        Ok(())
    }

    /// `cost_table.csv`: one row per point, gait and speed.
    pub fn cost_csv(&self, w: &mut impl Write) -> std::io::Result<()> {
        writeln!(
            w,
            "{},gait,beta,speed_command,mean_speed,model_energy,muscle_hip_per_m,muscle_theta_per_m,basal_per_m,measured_per_m,cost_of_transport,peak_force,friction_needed,fell,slipped,valid",
            self.grid_header()
        )?;
        for (p, c) in &self.costs {
            writeln!(
                w,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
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
                c.fell as u8,
                c.slipped as u8,
                c.valid as u8
            )?;
        }
        Ok(())
    }

    /// Writes the tables and `sweep.json` into `dir` (created if needed), each file
    /// atomically. Returns the paths written. (The plots, `gait_map.svg` and
    /// `energy_speed.svg`, are drawn by the figures crate, `quadgait_figures::sweep_plots`.)
    pub fn write_to(&self, dir: &Path) -> Result<Vec<PathBuf>, SweepError> {
        quadgait_scenario::write::create_dir(dir)?;
        quadgait_scenario::write::remove_stale_temp_files(dir);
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
        Ok(written)
    }
}

/// The results of one shard of a sweep (every `count`-th task from `index`), as written by
/// `quadgait sweep --shard K/N` and joined by `quadgait merge`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardResults {
    /// The sweep definition (every shard must carry the same one).
    pub sweep: Sweep,
    /// This shard, 0-based.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
    /// The results of this shard's tasks.
    pub results: Vec<TaskResult>,
}

impl ShardResults {
    /// Runs shard `index` of `count` of `sweep` on a rayon pool of `jobs` threads.
    pub fn run(
        sweep: &Sweep,
        index: usize,
        count: usize,
        jobs: usize,
        progress: impl Fn() + Sync,
    ) -> Result<Self, SweepError> {
        if count == 0 || index >= count {
            return Err(SweepError::invalid(
                "shard",
                format!("shard must be K/N with 0 <= K < N, got {index}/{count}"),
            ));
        }
        let tasks = Self::tasks(sweep, index, count);
        let results = run_tasks(sweep, &tasks, jobs, |_, _| progress(), || false)?;
        Ok(Self {
            sweep: sweep.clone(),
            index,
            count,
            results: results.into_iter().flatten().collect(),
        })
    }

    /// The tasks of shard `index` of `count`: every `count`-th task of the sweep from
    /// `index`, in order.
    pub fn tasks(sweep: &Sweep, index: usize, count: usize) -> Vec<Task> {
        sweep
            .tasks()
            .into_iter()
            .skip(index)
            .step_by(count.max(1))
            .collect()
    }

    /// As JSON (exact floats; NaN as null).
    pub fn to_json_string(&self) -> String {
        serde_json::to_string(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }

    /// From [`ShardResults::to_json_string`].
    pub fn from_json_str(text: &str) -> Result<Self, SweepError> {
        serde_json::from_str(text).map_err(|e| SweepError::invalid("shard", e.to_string()))
    }

    /// Joins shards into the sweep's tables; every shard of one sweep must be present once.
    pub fn merge(shards: Vec<ShardResults>) -> Result<SweepResult, SweepError> {
        let Some(first) = shards.first() else {
            return Err(SweepError::invalid("shard", "no shard to merge".into()));
        };
        let (sweep, count) = (first.sweep.clone(), first.count);
        let mut seen = vec![false; count];
        let mut all = Vec::new();
        for s in shards {
            if s.sweep != sweep || s.count != count {
                return Err(SweepError::invalid(
                    "shard",
                    format!(
                        "shard {}/{} belongs to another sweep or split",
                        s.index, s.count
                    ),
                ));
            }
            if s.index >= count || std::mem::replace(&mut seen[s.index], true) {
                return Err(SweepError::invalid(
                    "shard",
                    format!("shard {}/{count} given twice or out of range", s.index),
                ));
            }
            all.extend(s.results);
        }
        if let Some(missing) = seen.iter().position(|&s| !s) {
            return Err(SweepError::invalid(
                "shard",
                format!("shard {missing}/{count} is missing"),
            ));
        }
        SweepResult::assemble(&sweep, all)
    }
}
