//! `quadgait animate`: one self-contained HTML file that plays a run (inline SVG and
//! JavaScript, no network): the side view of the trunk and the four legs (stance thick
//! with a filled foot, swing thin with an open one; left legs solid on the near side,
//! right legs dashed on the far side, in the leg colours of [`crate::palette`]), the ground
//! reaction force on each foot as an arrow scaled to body weight, the ground with a mark
//! every metre, the camera on the trunk; a scrolling footfall diagram; a timeline of the
//! commanded and measured speed with the gait bands (colours of [`crate::palette`]) and
//! the switches. Play and pause, playback speed 0.1x to 4x, scrubbing on the timeline and
//! keys (space, arrows, Home, End).
//!
//! The frames are rows of the trace, one per 1/fps s of model time (fewer for a long
//! run: at most [`MAX_FRAMES`]), with the hips, feet and trunk ends computed here
//! ([`crate::geometry`]) and stored as whole millimetres (forces as thousandths of the
//! body weight); the page interpolates between frames and draws. The drawn state is in
//! the page's DOM for tests: the `#scene` element's `data-time`, `data-frame`,
//! `data-row` (the trace row of the frame drawn, 0 = the start) and `data-frame-time`,
//! and each leg's `data-stance` (`line.leg[data-leg=LF]`).

use crate::geometry::{self, Pose};
use crate::palette;
use crate::run_folder::{self, Keep, RunData, RunFolderError};
use quadgait_core::{LEG_NAMES, NUM_LEGS};
use std::fmt::Write as _;
use std::path::Path;

/// Frames per second of model time unless asked otherwise.
pub const DEFAULT_FPS: f64 = 50.0;

/// Most frames a page holds (a longer run gets fewer per second), so that the file stays
/// under 2 MB whatever the run.
pub const MAX_FRAMES: usize = 8000;

/// Length of the arrow of a force of one body weight, m of the drawing.
pub const FORCE_SCALE: f64 = 0.5;

/// The page template.
const TEMPLATE: &str = include_str!("animate.html");

/// One frame: a trace row and the body drawn from it.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Index of the trace row (0 = the start).
    pub row: u64,
    /// Time, s.
    pub time: f64,
    /// Ladder index of the gait in force.
    pub gait: usize,
    /// Foot on the ground, LF, RF, LH, RH.
    pub contact: [bool; NUM_LEGS],
    /// Measured forward speed, m/s.
    pub speed: f64,
    /// Commanded forward speed, m/s (NaN in the first row, which has no step).
    pub command: f64,
    /// Trunk, hips and feet.
    pub pose: Pose,
    /// Ground reaction force on each foot `(F_X, F_Y)` in body weights (0 where the trace
    /// has none: the first row, a swing leg).
    pub force: [(f64, f64); NUM_LEGS],
}

/// What the page shows and how it was thinned.
#[derive(Clone, Debug, PartialEq)]
pub struct Animation {
    /// The HTML document.
    pub html: String,
    /// Frames in the page.
    pub frames: usize,
    /// Rows of the trace.
    pub trace_rows: u64,
    /// Frames per second of model time.
    pub fps: f64,
    /// Why the run stopped early, when it did (the page says so too).
    pub halted: Option<run_folder::Halt>,
}

/// The rows to keep for an animation of a run of `duration` s at `fps` frames per second
/// of model time, at most [`MAX_FRAMES`] frames.
pub fn keep_for(duration: f64, fps: f64) -> Keep {
    let spacing = (1.0 / fps).max(duration / (MAX_FRAMES as f64 - 2.0));
    Keep {
        spacing,
        windows: Vec::new(),
    }
}

/// The frames of the kept rows of `run`.
pub fn frames(run: &RunData) -> Vec<Frame> {
    let c = &run.columns;
    let info = &run.info;
    let weight = info.weight();
    run.rows
        .iter()
        .map(|r| {
            let v = |j: usize| r.values.get(j).copied().unwrap_or(f64::NAN);
            let legs = |cols: &[usize; NUM_LEGS]| -> [f64; NUM_LEGS] {
                core::array::from_fn(|i| v(cols[i]))
            };
            let pose = geometry::pose(
                v(c.x),
                v(c.y),
                v(c.psi),
                &info.hip_offset,
                &legs(&c.theta),
                &legs(&c.length),
            );
            let finite = |f: f64| if f.is_finite() { f } else { 0.0 };
            Frame {
                row: r.index,
                time: v(c.time),
                gait: v(c.gait) as usize,
                contact: core::array::from_fn(|i| v(c.contact[i]) == 1.0),
                speed: v(c.xdot),
                command: v(c.command),
                pose,
                force: core::array::from_fn(|i| {
                    (
                        finite(v(c.force_x[i]) / weight),
                        finite(v(c.force_y[i]) / weight),
                    )
                }),
            }
        })
        .collect()
}

/// A whole number of thousandths of `v` (0 for NaN or an infinity).
fn milli(v: f64) -> i64 {
    if v.is_finite() {
        (v * 1000.0).round() as i64
    } else {
        0
    }
}

/// `values` as a JSON array of whole numbers.
fn int_array(out: &mut String, key: &str, values: impl Iterator<Item = i64>) {
    let _ = write!(out, "\"{key}\":[");
    for (k, v) in values.enumerate() {
        if k > 0 {
            out.push(',');
        }
        let _ = write!(out, "{v}");
    }
    out.push(']');
}

fn json_string(s: &str) -> String {
    serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into())
}

/// The page's data: the run's facts and the frames, every number a whole count of
/// thousandths (mm, ms, mm/s, thousandths of the body weight); x coordinates but the
/// trunk's relative to the trunk of their frame.
fn data_json(run: &RunData, frames: &[Frame], fps: f64) -> String {
    let info = &run.info;
    let mut o = String::with_capacity(64 * 1024 + frames.len() * 200);
    let _ = write!(o, "{{\"name\":{},", json_string(&info.name));
    let note = format!(
        "{} s of model time; {} trace rows drawn as {} frames ({} per second of model time), interpolated in between. Arrows: the ground's force on each foot, {} m of the drawing per body weight.",
        trim(info.duration),
        run.total_rows,
        frames.len(),
        trim((fps * 100.0).round() / 100.0),
        trim(FORCE_SCALE)
    );
    let _ = write!(o, "\"note\":{},", json_string(&note));
    let _ = write!(
        o,
        "\"legs\":{},",
        serde_json::to_string(&LEG_NAMES).unwrap_or_default()
    );
    let colors: Vec<String> = palette::LEG_COLORS
        .iter()
        .map(|c| palette::hex(*c))
        .collect();
    let dashed: Vec<bool> = (0..NUM_LEGS).map(palette::leg_dashed).collect();
    let _ = write!(
        o,
        "\"legColors\":{},\"legDashed\":{},\"switchColor\":\"{}\",",
        serde_json::to_string(&colors).unwrap_or_default(),
        serde_json::to_string(&dashed).unwrap_or_default(),
        palette::hex(palette::SWITCH_COLOR)
    );
    o.push_str("\"gaits\":[");
    for (g, name) in info.gait_names.iter().enumerate() {
        if g > 0 {
            o.push(',');
        }
        let _ = write!(
            o,
            "{{\"name\":{},\"color\":\"{}\"}}",
            json_string(name),
            palette::hex(palette::gait_color(g))
        );
    }
    o.push_str("],");
    let _ = write!(
        o,
        "\"weight\":{},\"forceScale\":{},",
        trim(info.weight()),
        FORCE_SCALE
    );
    match &info.halted {
        Some(h) => {
            let _ = write!(
                o,
                "\"halted\":{{\"time\":{},\"reason\":{}}},",
                h.time,
                json_string(&h.reason)
            );
        }
        None => o.push_str("\"halted\":null,"),
    }
    o.push_str("\"switches\":[");
    for (k, s) in info.switches.iter().enumerate() {
        if k > 0 {
            o.push(',');
        }
        let _ = write!(
            o,
            "{{\"t\":{},\"from\":{},\"to\":{},\"v\":{}}}",
            s.time,
            s.from,
            s.to,
            if s.speed.is_finite() { s.speed } else { 0.0 }
        );
    }
    o.push_str("],\"segments\":[");
    for (k, &(a, b, g)) in run.gait_segments.iter().enumerate() {
        if k > 0 {
            o.push(',');
        }
        let _ = write!(o, "[{},{},{g}]", milli(a), milli(b));
    }
    o.push_str("],\"stance\":[");
    for leg in 0..NUM_LEGS {
        if leg > 0 {
            o.push(',');
        }
        o.push('[');
        for (k, &(a, b)) in run.stance[leg].iter().enumerate() {
            if k > 0 {
                o.push(',');
            }
            let _ = write!(o, "{},{}", milli(a), milli(b));
        }
        o.push(']');
    }
    o.push_str("],\"frames\":{");
    let f = frames;
    int_array(&mut o, "t", f.iter().map(|f| milli(f.time)));
    o.push(',');
    int_array(&mut o, "row", f.iter().map(|f| f.row as i64));
    o.push(',');
    int_array(&mut o, "g", f.iter().map(|f| f.gait as i64));
    o.push(',');
    int_array(
        &mut o,
        "c",
        f.iter().map(|f| {
            (0..NUM_LEGS)
                .filter(|&i| f.contact[i])
                .map(|i| 1i64 << i)
                .sum()
        }),
    );
    o.push(',');
    int_array(&mut o, "v", f.iter().map(|f| milli(f.speed)));
    o.push(',');
    // The first row has no step and so no command: the measured speed stands in.
    int_array(
        &mut o,
        "cmd",
        f.iter().map(|f| {
            milli(if f.command.is_finite() {
                f.command
            } else {
                f.speed
            })
        }),
    );
    o.push(',');
    int_array(&mut o, "x", f.iter().map(|f| milli(f.pose.trunk.0)));
    o.push(',');
    int_array(&mut o, "y", f.iter().map(|f| milli(f.pose.trunk.1)));
    o.push(',');
    let rel = |f: &Frame, p: geometry::Point| [milli(p.0 - f.pose.trunk.0), milli(p.1)];
    int_array(
        &mut o,
        "ends",
        f.iter().flat_map(|f| {
            f.pose
                .ends
                .iter()
                .flat_map(|&p| rel(f, p))
                .collect::<Vec<_>>()
        }),
    );
    o.push(',');
    int_array(
        &mut o,
        "hip",
        f.iter().flat_map(|f| {
            f.pose
                .hips
                .iter()
                .flat_map(|&p| rel(f, p))
                .collect::<Vec<_>>()
        }),
    );
    o.push(',');
    int_array(
        &mut o,
        "foot",
        f.iter().flat_map(|f| {
            f.pose
                .feet
                .iter()
                .flat_map(|&p| rel(f, p))
                .collect::<Vec<_>>()
        }),
    );
    o.push(',');
    int_array(
        &mut o,
        "force",
        f.iter().flat_map(|f| {
            f.force
                .iter()
                .flat_map(|&(x, y)| [milli(x), milli(y)])
                .collect::<Vec<_>>()
        }),
    );
    o.push_str("}}");
    // Inside <script>: no "</" may close the element early.
    o.replace("</", "<\\/")
}

/// A number without float noise, for the page's text: `74`, `0.8`, `4905`.
fn trim(v: f64) -> String {
    let s = format!("{v:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The animation page of the run in `dir`, at `fps` frames per second of model time
/// (fewer when the run would need more than [`MAX_FRAMES`]).
pub fn render(dir: &Path, fps: f64) -> Result<Animation, RunFolderError> {
    if !(fps.is_finite() && fps > 0.0) {
        return Err(RunFolderError {
            path: "--fps".into(),
            message: format!("must be a number > 0, got {fps}"),
        });
    }
    let info = run_folder::read_info(dir)?;
    let keep = keep_for(info.duration, fps);
    let run = run_folder::read(dir, &keep)?;
    let frames = frames(&run);
    let fps_used = if run.info.duration > 0.0 {
        (frames.len().saturating_sub(1) as f64 / run.info.duration).min(fps)
    } else {
        fps
    };
    let data = data_json(&run, &frames, fps_used);
    let (head, tail) = TEMPLATE.split_once("__DATA__").unwrap_or((TEMPLATE, ""));
    let html = format!(
        "{}{data}{tail}",
        head.replacen("__TITLE__", &html_escape(&run.info.name), 1)
    );
    Ok(Animation {
        html,
        frames: frames.len(),
        trace_rows: run.total_rows,
        fps: fps_used,
        halted: run.info.halted.clone(),
    })
}
