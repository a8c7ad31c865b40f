//! The model beside animals (VALIDATION.md): published observations, typed in as the CSV
//! files of `docs/data/` (embedded here; the repository's `docs/data/` is a link to this
//! crate's `data/`), and the model's numbers they are set beside:
//! the Froude numbers of its four transitions and its duty factor, stride frequency and
//! swing time measured in steady runs. `quadgait figures --validation` draws them
//! ([`render`]).

use crate::runs;
use crate::FigureError;
use quadgait_core::{Event, Model, Params, Simulator, NUM_LEGS};

/// The data files, `(path in the repository, text)`, each with its citation in its `#`
/// header lines.
pub const DATA_FILES: [(&str, &str); 7] = [
    (
        "docs/data/griffin2004.csv",
        include_str!("../data/griffin2004.csv"),
    ),
    (
        "docs/data/alexander_jayes1983.csv",
        include_str!("../data/alexander_jayes1983.csv"),
    ),
    (
        "docs/data/iriarte_diaz2006.csv",
        include_str!("../data/iriarte_diaz2006.csv"),
    ),
    (
        "docs/data/horses_trot_df2006.csv",
        include_str!("../data/horses_trot_df2006.csv"),
    ),
    (
        "docs/data/wickler2000.csv",
        include_str!("../data/wickler2000.csv"),
    ),
    (
        "docs/data/wickler2002.csv",
        include_str!("../data/wickler2002.csv"),
    ),
    (
        "docs/data/standardbred1980.csv",
        include_str!("../data/standardbred1980.csv"),
    ),
];

/// The header every data file has, in this order.
pub const COLUMNS: [&str; 11] = [
    "quantity",
    "animal",
    "gait",
    "speed_m_s",
    "froude",
    "value",
    "low",
    "high",
    "unit",
    "status",
    "where",
];

/// How a number reached the file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Read in the source itself.
    Primary,
    /// Computed from primary numbers by a rule given in the row.
    Derived,
    /// Quoted by a third party; the source itself was not seen (drawn hollow).
    Unverified,
}

/// One published observation.
#[derive(Clone, Debug, PartialEq)]
pub struct Observation {
    /// `transition_froude`, `transition_speed`, `duty_factor`, `stride_frequency`,
    /// `swing_time` or `preferred_speed`.
    pub quantity: String,
    /// Which animals.
    pub animal: String,
    /// The gait, or the pair of gaits of a transition (`walk-trot`, `trot-gallop`).
    pub gait: String,
    /// Speed of the observation, m/s, when given.
    pub speed: Option<f64>,
    /// Froude number of the observation, when given.
    pub froude: Option<f64>,
    /// The value, in `unit`.
    pub value: Option<f64>,
    /// Lower end of a range (or mean - SD).
    pub low: Option<f64>,
    /// Upper end of a range (or mean + SD).
    pub high: Option<f64>,
    /// Unit of value, low and high.
    pub unit: String,
    /// How the number reached the file.
    pub status: Status,
    /// Where in the source.
    pub location: String,
    /// The data file.
    pub file: &'static str,
}

/// Parses one data file: `#` lines (the citation) first, then the header [`COLUMNS`] and
/// rows of plain cells (no quoting: a cell never holds a comma). Errors name the file and
/// the line.
pub fn parse(file: &'static str, text: &str) -> Result<Vec<Observation>, FigureError> {
    let err = |line: usize, message: String| FigureError::Scenario {
        file: format!("{file}:{line}"),
        message,
    };
    let mut rows = Vec::new();
    let mut header = false;
    for (k, line) in text.lines().enumerate() {
        let n = k + 1;
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = line.split(',').collect();
        if !header {
            if cells != COLUMNS {
                return Err(err(n, format!("the header must be {}", COLUMNS.join(","))));
            }
            header = true;
            continue;
        }
        if cells.len() != COLUMNS.len() {
            return Err(err(
                n,
                format!("{} cells, expected {}", cells.len(), COLUMNS.len()),
            ));
        }
        let num = |i: usize| -> Result<Option<f64>, FigureError> {
            let c = cells[i].trim();
            if c.is_empty() {
                return Ok(None);
            }
            c.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .map(Some)
                .ok_or_else(|| err(n, format!("{} = {c:?} is not a number", COLUMNS[i])))
        };
        let status = match cells[9] {
            "primary" => Status::Primary,
            "derived" => Status::Derived,
            "unverified" => Status::Unverified,
            other => {
                return Err(err(
                    n,
                    format!("status = {other:?}: expected primary, derived or unverified"),
                ))
            }
        };
        rows.push(Observation {
            quantity: cells[0].to_string(),
            animal: cells[1].to_string(),
            gait: cells[2].to_string(),
            speed: num(3)?,
            froude: num(4)?,
            value: num(5)?,
            low: num(6)?,
            high: num(7)?,
            unit: cells[8].to_string(),
            status,
            location: cells[10].to_string(),
            file,
        });
    }
    if !header {
        return Err(err(0, "no header line".into()));
    }
    Ok(rows)
}

/// Every observation of every data file, in file order.
pub fn observations() -> Result<Vec<Observation>, FigureError> {
    let mut all = Vec::new();
    for (file, text) in DATA_FILES {
        all.extend(parse(file, text)?);
    }
    Ok(all)
}

/// One of the model's transitions, simulated (the speed steps of Figs. 10-13) and
/// predicted (docs/MODEL.md section 8).
#[derive(Clone, Debug, PartialEq)]
pub struct Transition {
    /// Gait left.
    pub from: String,
    /// Gait entered.
    pub to: String,
    /// Measured speed at the simulated switch, m/s.
    pub speed: f64,
    /// The closed form's switch speed, m/s.
    pub predicted: f64,
    /// `speed^2 / (g Y_d)`: the Froude number with the hip height Y_d as the leg length.
    pub froude: f64,
    /// `predicted^2 / (g Y_d)`.
    pub froude_predicted: f64,
}

/// A gait's timing measured in a steady run (switching off).
#[derive(Clone, Debug, PartialEq)]
pub struct Timing {
    /// Ladder index of the gait.
    pub gait: usize,
    /// Commanded (and held) speed, m/s.
    pub speed: f64,
    /// Fraction of the window a leg spends on the ground, mean over the legs.
    pub duty_factor: f64,
    /// Touch-downs per second of one leg, Hz.
    pub stride_frequency: f64,
    /// `(1 - duty_factor) / stride_frequency`, s.
    pub swing_time: f64,
}

/// The model's side of the comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelSide {
    /// Hip height Y_d, m (the model's leg length for Froude numbers).
    pub hip_height: f64,
    /// g, m/s^2.
    pub gravity: f64,
    /// Walk -> trot, trot -> gallop, gallop -> trot, trot -> walk (Figs. 10-13).
    pub transitions: Vec<Transition>,
    /// Steady runs of each gait at [`TIMING_SPEEDS`].
    pub timing: Vec<Timing>,
}

/// Speeds of the steady timing runs per ladder gait, m/s: inside each gait's range
/// between its switch speeds with the defaults.
pub const TIMING_SPEEDS: [&[f64]; 3] = [&[0.6, 1.0, 1.5], &[2.0, 3.0, 4.0, 5.0], &[6.0, 9.0, 12.0]];

/// Seconds each timing run settles before its 4 s measuring window.
const SETTLE: f64 = 2.0;
const WINDOW: f64 = 4.0;

/// Measures the duty factor and stride frequency of ladder gait `gait` held at `speed`.
pub fn timing(params: &Params, gait: usize, speed: f64) -> Result<Timing, FigureError> {
    let label = format!("timing run of gait {gait} at {speed} m/s");
    let mut p = params.clone();
    p.switching.enabled = false;
    let name = p
        .gaits
        .gaits()
        .get(gait)
        .map(|g| g.name.to_string())
        .ok_or_else(|| FigureError::MissingGait {
            run: label.clone(),
            gait: format!("index {gait}"),
        })?;
    let mut sim = Simulator::new(p, &name, speed).map_err(|e| FigureError::Params {
        run: label.clone(),
        message: e.to_string(),
    })?;
    let dt = sim.model.params().dt;
    let (mut stance, mut steps) = (0u64, 0u64);
    let mut touch_downs: Vec<f64> = Vec::new();
    let halt = sim
        .run_for(
            SETTLE + WINDOW,
            |_| speed,
            |d, r| {
                if d.time <= SETTLE + 0.5 * dt {
                    return;
                }
                steps += 1;
                stance += r.diagnostics.legs.iter().filter(|l| l.contact).count() as u64;
                for e in &r.events {
                    if let Event::TouchDown { leg: 0, .. } = e {
                        touch_downs.push(d.time);
                    }
                }
            },
        )
        .map_err(|e| FigureError::Step {
            run: label.clone(),
            message: e.to_string(),
        })?;
    if let Some(h) = halt {
        return Err(FigureError::Halted {
            run: label,
            time: sim.data.time,
            reason: h.to_string(),
        });
    }
    let duty_factor = stance as f64 / (steps as f64 * NUM_LEGS as f64);
    let stride_frequency = match (touch_downs.first(), touch_downs.last()) {
        (Some(a), Some(b)) if touch_downs.len() >= 2 => (touch_downs.len() - 1) as f64 / (b - a),
        _ => f64::NAN,
    };
    Ok(Timing {
        gait,
        speed,
        duty_factor,
        stride_frequency,
        swing_time: (1.0 - duty_factor) / stride_frequency,
    })
}

/// The model's transitions and timing with `params` (the ladder must hold walk, trot and
/// gallop, as for the paper's figures).
pub fn model_side(params: &Params) -> Result<ModelSide, FigureError> {
    let model = Model::new(params.clone()).map_err(|e| FigureError::Params {
        run: "validation".into(),
        message: e.to_string(),
    })?;
    let (h, g) = (params.control.height, params.body.gravity);
    let froude = |v: f64| v * v / (g * h);
    let mut transitions = Vec::new();
    for spec in runs::paper_runs()?.steps {
        let tr = runs::speed_step(params, &spec)?;
        let Some(s) = tr.switches.first() else {
            return Err(FigureError::Step {
                run: runs::step_label(&spec),
                message: "no switch".into(),
            });
        };
        let from = model.gait_index(s.from).map_err(|e| FigureError::Params {
            run: runs::step_label(&spec),
            message: e.to_string(),
        })?;
        let (up, down) = model.predicted_switch_speeds(from);
        let predicted = if s.to > s.from { up } else { down };
        transitions.push(Transition {
            from: tr.gait_names[s.from].clone(),
            to: tr.gait_names[s.to].clone(),
            speed: s.speed,
            predicted,
            froude: froude(s.speed),
            froude_predicted: froude(predicted),
        });
    }
    let mut timing_runs = Vec::new();
    for (gait, speeds) in TIMING_SPEEDS.iter().enumerate() {
        for &v in *speeds {
            timing_runs.push(timing(params, gait, v)?);
        }
    }
    Ok(ModelSide {
        hip_height: h,
        gravity: g,
        transitions,
        timing: timing_runs,
    })
}

/// File names [`render`] returns, in order.
pub const FILES: [&str; 3] = [
    "validation_froude.svg",
    "validation_energy.svg",
    "validation_timing.svg",
];

/// Renders the validation figures with `params`: the Froude numbers of the transitions,
/// energy per distance against speed beside the horses' speeds, and duty factor, stride
/// frequency and swing time against speed.
pub fn render(params: &Params) -> Result<Vec<crate::Figure>, FigureError> {
    let model = Model::new(params.clone()).map_err(|e| FigureError::Params {
        run: "validation".into(),
        message: e.to_string(),
    })?;
    let side = model_side(params)?;
    let data = observations()?;
    Ok(vec![
        crate::drawn(FILES[0], crate::draw::validation_froude(&side, &data))?,
        crate::drawn(
            FILES[1],
            crate::draw::validation_energy(&model, &side, &data),
        )?,
        crate::drawn(FILES[2], crate::draw::validation_timing(&side, &data))?,
    ])
}

/// Renders ([`render`]) with the default parameters and writes the figures into `dir`
/// (created if missing), each atomically; returns the paths written.
pub fn write(dir: &std::path::Path) -> Result<Vec<std::path::PathBuf>, FigureError> {
    crate::write_figures(dir, &render(&Params::default())?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_malformed_data_file_is_refused_with_its_line() {
        let head = COLUMNS.join(",");
        let e = parse(
            "x.csv",
            &format!("# c\n{head}\nq,a,g,,,abc,,,-,primary,w\n"),
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "x.csv:3: value = \"abc\" is not a number");
        let e = parse("x.csv", &format!("{head}\nq,a,g,,,1,,,-,maybe,w\n")).unwrap_err();
        assert!(e.to_string().contains("status = \"maybe\""), "{e}");
        let e = parse("x.csv", &format!("{head}\nq,a,g,,,1,,,-,primary,w,extra\n")).unwrap_err();
        assert!(e.to_string().starts_with("x.csv:2: 12 cells"), "{e}");
        let e = parse("x.csv", "# only a comment\n").unwrap_err();
        assert!(e.to_string().contains("no header"), "{e}");
        let e = parse("x.csv", "a,b\n").unwrap_err();
        assert!(e.to_string().contains("the header must be"), "{e}");
    }
}
