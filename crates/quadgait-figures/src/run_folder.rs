//! Reading a run folder written by `quadgait run` (`trace.csv`, `summary.json`; see
//! docs/COLUMNS.md) for the animation ([`crate::animate`]) and the plots of a run
//! ([`crate::run_plots`]).
//!
//! A trace may hold a million rows (0.8 GB of CSV): it is read once, line by line, and
//! only the rows a caller asks for are kept ([`Keep`]: one row per time step of the
//! caller's choosing, every row inside chosen windows, the first and the last), while the
//! stance intervals of every leg and the stretches of each gait come from every row.
//! Every problem is an error naming the file, the line or field, and what is wrong: a
//! folder that is not a run, a header without a column the readers need, a row cut short
//! (a trace whose last line was cut), a trace that stops before the run the summary
//! describes.

use crate::runs::SwitchMark;
use quadgait_core::{LEG_NAMES, NUM_LEGS};
use std::fmt;
use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

/// Why a run folder cannot be read. `Display` is one line naming the path and the cause.
#[derive(Clone, Debug, PartialEq)]
pub struct RunFolderError {
    /// The folder or file concerned (with `:LINE` for a line of trace.csv).
    pub path: String,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for RunFolderError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path, self.message)
    }
}

impl std::error::Error for RunFolderError {}

fn err(path: impl Into<String>, message: impl Into<String>) -> RunFolderError {
    RunFolderError {
        path: path.into(),
        message: message.into(),
    }
}

/// Why and when a run stopped early (summary.json's `halted`).
#[derive(Clone, Debug, PartialEq)]
pub struct Halt {
    /// Simulated time of the halt, s.
    pub time: f64,
    /// The reason in words, for example `fall: the trunk reached the ground`.
    pub reason: String,
    /// `true` for a fall, `false` for a slip or a diverged state.
    pub fall: bool,
}

/// What summary.json says of a run, as far as the drawings need it.
#[derive(Clone, Debug, PartialEq)]
pub struct RunInfo {
    /// The run folder.
    pub dir: PathBuf,
    /// The scenario's name.
    pub name: String,
    /// Simulated time of the run, s (shorter than planned if it halted).
    pub duration: f64,
    /// Step of the run, s.
    pub dt: f64,
    /// Hip offsets l_i of LF, RF, LH, RH along the trunk, m (`body.hip_offset`).
    pub hip_offset: [f64; NUM_LEGS],
    /// Trunk mass, kg.
    pub mass: f64,
    /// Gravity, m/s^2.
    pub gravity: f64,
    /// Names of the ladder's gaits, index order.
    pub gait_names: Vec<String>,
    /// The gait switches, in order.
    pub switches: Vec<SwitchMark>,
    /// The closed-form speed of each switch (docs/MODEL.md section 8), m/s.
    pub predicted: Vec<f64>,
    /// Why the run stopped early, if it did.
    pub halted: Option<Halt>,
    /// The least energy of eq (1), 2 sqrt(K1 K2), J/m.
    pub min_energy: f64,
    /// The switching threshold E_sw, J/m.
    pub switch_energy: f64,
}

impl RunInfo {
    /// Body weight m g, N.
    pub fn weight(&self) -> f64 {
        self.mass * self.gravity
    }
}

/// Which rows of the trace to keep: the first, the last, one row at or after every
/// multiple of `spacing` s, and every row whose time lies in one of `windows`.
#[derive(Clone, Debug, PartialEq)]
pub struct Keep {
    /// Time between kept rows, s (0 keeps every row).
    pub spacing: f64,
    /// Time windows `(start, end)`, s, where every row is kept.
    pub windows: Vec<(f64, f64)>,
}

/// The columns of trace.csv the drawings read, by index into a row.
#[derive(Clone, Debug, PartialEq)]
pub struct Columns {
    /// `time`.
    pub time: usize,
    /// `x`.
    pub x: usize,
    /// `y`.
    pub y: usize,
    /// `psi`.
    pub psi: usize,
    /// `xdot`.
    pub xdot: usize,
    /// `speed_command`.
    pub command: usize,
    /// `gait`.
    pub gait: usize,
    /// `theta_LF` ... `theta_RH`.
    pub theta: [usize; NUM_LEGS],
    /// `length_LF` ... `length_RH`.
    pub length: [usize; NUM_LEGS],
    /// `contact_LF` ... `contact_RH`.
    pub contact: [usize; NUM_LEGS],
    /// `force_x_LF` ... `force_x_RH`.
    pub force_x: [usize; NUM_LEGS],
    /// `force_y_LF` ... `force_y_RH`.
    pub force_y: [usize; NUM_LEGS],
    /// `energy_model`.
    pub energy_model: usize,
    /// `muscle_theta_per_m`.
    pub muscle_theta_per_m: usize,
    /// `basal_per_m`.
    pub basal_per_m: usize,
}

impl Columns {
    fn from_header(header: &[&str], path: &str) -> Result<Self, RunFolderError> {
        let find = |name: &str| {
            header.iter().position(|h| *h == name).ok_or_else(|| {
                err(
                    format!("{path}:1"),
                    format!(
                        "no column `{name}` in the header: not a quadgait trace (docs/COLUMNS.md lists its columns)"
                    ),
                )
            })
        };
        let legs = |prefix: &str| -> Result<[usize; NUM_LEGS], RunFolderError> {
            let mut out = [0; NUM_LEGS];
            for (i, leg) in LEG_NAMES.iter().enumerate() {
                out[i] = find(&format!("{prefix}_{leg}"))?;
            }
            Ok(out)
        };
        Ok(Self {
            time: find("time")?,
            x: find("x")?,
            y: find("y")?,
            psi: find("psi")?,
            xdot: find("xdot")?,
            command: find("speed_command")?,
            gait: find("gait")?,
            theta: legs("theta")?,
            length: legs("length")?,
            contact: legs("contact")?,
            force_x: legs("force_x")?,
            force_y: legs("force_y")?,
            energy_model: find("energy_model")?,
            muscle_theta_per_m: find("muscle_theta_per_m")?,
            basal_per_m: find("basal_per_m")?,
        })
    }
}

/// One kept row of the trace.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Index of the row among the trace's rows (0 = the start, the first after the header).
    pub index: u64,
    /// Every value of the row, in the header's order (NaN as NaN).
    pub values: Vec<f64>,
}

/// A run folder read: its summary, the kept rows, and what was gathered from every row.
#[derive(Clone, Debug, PartialEq)]
pub struct RunData {
    /// What summary.json says.
    pub info: RunInfo,
    /// Where the drawn quantities are in a row.
    pub columns: Columns,
    /// The kept rows, in order.
    pub rows: Vec<Row>,
    /// Number of rows in trace.csv (the header not counted).
    pub total_rows: u64,
    /// Per leg, its stance intervals `(touch-down, lift-off)`, s, from the contact flag of
    /// every row: an interval begins at the first row with the foot down and ends at the
    /// first row with it up; one still open at the end ends at the last row's time.
    pub stance: [Vec<(f64, f64)>; NUM_LEGS],
    /// Contiguous stretches of one gait, `(start, end, ladder index)`, s, from every row.
    pub gait_segments: Vec<(f64, f64, usize)>,
}

impl RunData {
    /// The value of column `j` in kept row `k`.
    pub fn value(&self, k: usize, j: usize) -> f64 {
        self.rows
            .get(k)
            .and_then(|r| r.values.get(j))
            .copied()
            .unwrap_or(f64::NAN)
    }
}

fn json_at<'a>(v: &'a serde_json::Value, key: &str) -> Option<&'a serde_json::Value> {
    key.split('.').try_fold(v, |v, k| v.get(k))
}

/// Reads summary.json of `dir`.
pub fn read_info(dir: &Path) -> Result<RunInfo, RunFolderError> {
    if !dir.is_dir() {
        return Err(err(
            dir.display().to_string(),
            if dir.exists() {
                "not a folder (give the run's folder, for example out/default-ramp)"
            } else {
                "no such folder"
            },
        ));
    }
    let path = dir.join(quadgait_scenario::SUMMARY_FILE);
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(&path).map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            err(
                dir.display().to_string(),
                format!(
                    "not a run folder: no {} (`quadgait run` writes trace.csv, events.csv, summary.json and scenario.toml)",
                    quadgait_scenario::SUMMARY_FILE
                ),
            )
        } else {
            err(shown.clone(), format!("cannot read it: {e}"))
        }
    })?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| err(shown.clone(), format!("not valid JSON: {e}")))?;
    let missing = |key: &str, what: &str| err(shown.clone(), format!("field `{key}`: {what}"));
    let num = |key: &str| -> Result<f64, RunFolderError> {
        json_at(&v, key)
            .and_then(serde_json::Value::as_f64)
            .ok_or_else(|| missing(key, "missing or not a number"))
    };
    let string = |val: &serde_json::Value, key: &str| -> Result<String, RunFolderError> {
        json_at(val, key)
            .and_then(serde_json::Value::as_str)
            .map(String::from)
            .ok_or_else(|| missing(key, "missing or not a string"))
    };
    let name = string(&v, "name")?;
    let offsets = json_at(&v, "scenario.body.hip_offset")
        .and_then(serde_json::Value::as_array)
        .filter(|a| a.len() == NUM_LEGS)
        .ok_or_else(|| missing("scenario.body.hip_offset", "missing or not 4 numbers"))?;
    let mut hip_offset = [0.0; NUM_LEGS];
    for (i, o) in offsets.iter().enumerate() {
        hip_offset[i] = o
            .as_f64()
            .ok_or_else(|| missing("scenario.body.hip_offset", "not 4 numbers"))?;
    }
    let gaits = json_at(&v, "gaits")
        .and_then(serde_json::Value::as_array)
        .filter(|a| !a.is_empty())
        .ok_or_else(|| missing("gaits", "missing or empty"))?;
    let gait_names = gaits
        .iter()
        .map(|g| string(g, "name").map_err(|_| missing("gaits[].name", "missing")))
        .collect::<Result<Vec<_>, _>>()?;
    let mut switches = Vec::new();
    let mut predicted = Vec::new();
    for s in json_at(&v, "switches")
        .and_then(serde_json::Value::as_array)
        .ok_or_else(|| missing("switches", "missing or not a list"))?
    {
        let f = |key: &str| {
            s.get(key)
                .and_then(serde_json::Value::as_f64)
                .ok_or_else(|| missing(&format!("switches[].{key}"), "missing or not a number"))
        };
        let index = |key: &str| {
            s.get(key)
                .and_then(serde_json::Value::as_u64)
                .map(|g| g as usize)
                .filter(|&g| g < gait_names.len())
                .ok_or_else(|| missing(&format!("switches[].{key}"), "not a gait of `gaits`"))
        };
        switches.push(SwitchMark {
            time: f("time")?,
            from: index("from")?,
            to: index("to")?,
            speed: f("speed")?,
        });
        predicted.push(f("predicted_speed").unwrap_or(f64::NAN));
    }
    let halted = match json_at(&v, "halted") {
        None | Some(serde_json::Value::Null) => None,
        Some(h) => Some(Halt {
            time: h
                .get("time")
                .and_then(serde_json::Value::as_f64)
                .ok_or_else(|| missing("halted.time", "missing or not a number"))?,
            reason: string(h, "reason").map_err(|_| missing("halted.reason", "missing"))?,
            fall: h
                .get("fall")
                .and_then(serde_json::Value::as_bool)
                .unwrap_or(true),
        }),
    };
    let info = RunInfo {
        dir: dir.to_path_buf(),
        name,
        duration: num("duration")?,
        dt: num("scenario.dt")?,
        hip_offset,
        mass: num("scenario.body.mass")?,
        gravity: num("scenario.body.gravity")?,
        gait_names,
        switches,
        predicted,
        halted,
        min_energy: num("energy.min_per_m").unwrap_or(f64::NAN),
        switch_energy: num("energy.switch_per_m").unwrap_or(f64::NAN),
    };
    if !(info.dt > 0.0 && info.weight() > 0.0 && info.duration >= 0.0) {
        return Err(err(
            shown,
            "`scenario.dt`, `scenario.body.mass` and `scenario.body.gravity` must be > 0 and `duration` >= 0",
        ));
    }
    Ok(info)
}

/// Reads the run in `dir`: summary.json, then trace.csv once, keeping the rows `keep`
/// asks for.
pub fn read(dir: &Path, keep: &Keep) -> Result<RunData, RunFolderError> {
    let info = read_info(dir)?;
    let path = dir.join(quadgait_scenario::TRACE_FILE);
    let shown = path.display().to_string();
    let file = File::open(&path).map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            err(
                dir.display().to_string(),
                format!("not a run folder: no {}", quadgait_scenario::TRACE_FILE),
            )
        } else {
            err(shown.clone(), format!("cannot read it: {e}"))
        }
    })?;
    let mut reader = BufReader::with_capacity(1 << 20, file);
    let mut line = String::new();
    let read_line = |reader: &mut BufReader<File>, line: &mut String, n: u64| {
        line.clear();
        reader
            .read_line(line)
            .map_err(|e| err(format!("{shown}:{n}"), format!("cannot read it: {e}")))
    };
    if read_line(&mut reader, &mut line, 1)? == 0 {
        return Err(err(shown.clone(), "empty file: no header"));
    }
    let header_line = line.trim_end_matches(['\n', '\r']).to_string();
    let header: Vec<&str> = header_line.split(',').collect();
    let columns = Columns::from_header(&header, &shown)?;
    let width = header.len();
    let parse = |cell: &str, j: usize, n: u64| -> Result<f64, RunFolderError> {
        cell.parse::<f64>().map_err(|_| {
            err(
                format!("{shown}:{n}"),
                format!("column `{}`: `{cell}` is not a number", header[j]),
            )
        })
    };

    let mut rows: Vec<Row> = Vec::new();
    let mut stance: [Vec<(f64, f64)>; NUM_LEGS] = Default::default();
    let mut open: [Option<f64>; NUM_LEGS] = [None; NUM_LEGS];
    let mut segments: Vec<(f64, f64, usize)> = Vec::new();
    let mut next_keep = f64::NEG_INFINITY;
    let mut index: u64 = 0;
    let mut last: Option<(u64, String)> = None;
    let mut last_kept = false;
    let mut last_time = f64::NAN;
    loop {
        let n = index + 2; // the line number of this row
        let got = read_line(&mut reader, &mut line, n)?;
        if got == 0 {
            break;
        }
        if !line.ends_with('\n') {
            return Err(err(
                format!("{shown}:{n}"),
                format!(
                    "the file ends inside a row ({} of {width} values, no final newline): the trace is cut short; run the scenario again",
                    line.split(',').count()
                ),
            ));
        }
        let text = line.trim_end_matches(['\n', '\r']);
        let cells: Vec<&str> = text.split(',').collect();
        if cells.len() != width {
            return Err(err(
                format!("{shown}:{n}"),
                format!(
                    "{} values, the header has {width}: the trace is damaged",
                    cells.len()
                ),
            ));
        }
        let t = parse(cells[columns.time], columns.time, n)?;
        if !t.is_finite() || (index > 0 && t <= last_time) {
            return Err(err(
                format!("{shown}:{n}"),
                format!("column `time`: {t} does not follow {last_time}"),
            ));
        }
        let g = parse(cells[columns.gait], columns.gait, n)?;
        if !(g >= 0.0 && (g as usize) < info.gait_names.len() && g.fract() == 0.0) {
            return Err(err(
                format!("{shown}:{n}"),
                format!(
                    "column `gait`: {g} is not a gait of summary.json's {} gaits",
                    info.gait_names.len()
                ),
            ));
        }
        let g = g as usize;
        match segments.last_mut() {
            Some(s) if s.2 == g => s.1 = t,
            Some(s) => {
                s.1 = t;
                segments.push((t, t, g));
            }
            None => segments.push((t, t, g)),
        }
        for leg in 0..NUM_LEGS {
            let j = columns.contact[leg];
            let down = parse(cells[j], j, n)? == 1.0;
            match (open[leg], down) {
                (None, true) => open[leg] = Some(t),
                (Some(t0), false) => {
                    stance[leg].push((t0, t));
                    open[leg] = None;
                }
                _ => {}
            }
        }
        let in_window = keep.windows.iter().any(|&(a, b)| t >= a && t <= b);
        // A row a rounding error before a multiple of the spacing counts as on it.
        let on_grid = t >= next_keep - 1e-6 * keep.spacing;
        let wanted = index == 0 || on_grid || in_window;
        if wanted {
            let values = cells
                .iter()
                .enumerate()
                .map(|(j, c)| parse(c, j, n))
                .collect::<Result<Vec<f64>, _>>()?;
            rows.push(Row { index, values });
            if on_grid && keep.spacing > 0.0 {
                next_keep = ((t / keep.spacing + 1e-6).floor() + 1.0) * keep.spacing;
                // A spacing below the float resolution of t keeps every row, never none.
                if next_keep <= t {
                    next_keep = t;
                }
            } else if keep.spacing <= 0.0 {
                next_keep = f64::NEG_INFINITY;
            }
            last_kept = true;
        } else {
            last_kept = false;
            // Kept aside as text: the last row is kept whatever its time.
            match &mut last {
                Some((i, s)) => {
                    *i = index;
                    s.clear();
                    s.push_str(text);
                }
                None => last = Some((index, text.to_string())),
            }
        }
        last_time = t;
        index += 1;
    }
    if index == 0 {
        return Err(err(
            shown,
            "no rows after the header (a run with output.trace = false records none; run it with a trace)",
        ));
    }
    if !last_kept {
        if let Some((i, s)) = last {
            let n = i + 2;
            let values = s
                .split(',')
                .enumerate()
                .map(|(j, c)| parse(c, j, n))
                .collect::<Result<Vec<f64>, _>>()?;
            rows.push(Row { index: i, values });
        }
    }
    for leg in 0..NUM_LEGS {
        if let Some(t0) = open[leg] {
            stance[leg].push((t0, last_time));
        }
    }
    // The last row is the run's last step (docs/COLUMNS.md): a trace ending earlier lost
    // its end (whole lines cut).
    let start = rows.first().map_or(0.0, |r| r.values[columns.time]);
    let end = start + info.duration;
    if (last_time - end).abs() > 0.5 * info.dt {
        return Err(err(
            shown,
            format!(
                "the last row is at t = {last_time} s but summary.json's run ends at t = {end} s: the trace is cut short; run the scenario again"
            ),
        ));
    }
    Ok(RunData {
        info,
        columns,
        rows,
        total_rows: index,
        stance,
        gait_segments: segments,
    })
}
