//! The plots of a sweep (SVG, plotters): the gait map and energy against speed. The sweep
//! crate computes the tables; the front ends that write a sweep's files (the CLI's
//! `sweep` and `merge`, Python's `SweepResult.write`) draw these beside them.

use crate::draw::{self, Axes, DrawResult, Swatch};
use crate::{Figure, FigureError};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};
use quadgait_sweep::{CostResult, SweepResult, TransitionResult};
use std::path::{Path, PathBuf};

/// File name of the gait map.
pub const GAIT_MAP_FILE: &str = "gait_map.svg";
/// File name of energy against speed.
pub const ENERGY_FILE: &str = "energy_speed.svg";

fn drawn(file: &str, r: DrawResult<String>) -> Result<Figure, FigureError> {
    r.map(|svg| Figure {
        file: file.to_string(),
        svg,
    })
    .map_err(|e| FigureError::Draw {
        figure: file.to_string(),
        message: e.to_string(),
    })
}

/// Renders the plots the result has data for, in memory: the gait map if the sweep has a
/// transition map, energy against speed if it has a cost table, in that order.
pub fn render(r: &SweepResult) -> Result<Vec<Figure>, FigureError> {
    let mut out = Vec::new();
    if !r.transitions.is_empty() {
        out.push(drawn(GAIT_MAP_FILE, gait_map(r))?);
    }
    if !r.costs.is_empty() {
        out.push(drawn(ENERGY_FILE, energy_speed(r))?);
    }
    Ok(out)
}

/// Draws the plots the result has data for ([`render`]) and writes them into `dir`
/// (created if missing), each file atomically. Returns the paths written.
pub fn write(r: &SweepResult, dir: &Path) -> Result<Vec<PathBuf>, FigureError> {
    crate::write_figures(dir, &render(r)?)
}

/// A grid value as a reader writes it: numbers in their shortest form (`400`, `1.2`),
/// strings without quotes.
fn value_text(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Number(n) => {
            n.as_f64().map_or_else(|| n.to_string(), |f| format!("{f}"))
        }
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// The grid values of `point`: `switching.ratio = 1.2, body.mass = 400`, or `base`.
pub fn point_label(r: &SweepResult, point: usize) -> String {
    let vals = &r.points[point];
    if vals.is_empty() {
        "base".to_string()
    } else {
        vals.iter()
            .map(|(k, v)| format!("{k} = {}", value_text(v)))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The label of points drawn as one (their curves coincide): each key with the values it
/// takes among them (`body.mass = 400, 500; switching.ratio = 1.2`) when the points are
/// every combination of those values, else the points' labels one after the other.
fn group_label(r: &SweepResult, group: &[usize]) -> String {
    if group.len() == 1 {
        return point_label(r, group[0]);
    }
    let keys: Vec<&String> = r.points[group[0]].iter().map(|(k, _)| k).collect();
    let mut per_key: Vec<Vec<String>> = vec![Vec::new(); keys.len()];
    for &p in group {
        for (j, (_, v)) in r.points[p].iter().enumerate() {
            let t = value_text(v);
            if let Some(list) = per_key.get_mut(j) {
                if !list.contains(&t) {
                    list.push(t);
                }
            }
        }
    }
    let product: usize = per_key.iter().map(Vec::len).product();
    if product == group.len() {
        keys.iter()
            .zip(&per_key)
            .map(|(k, vs)| format!("{k} = {}", vs.join(", ")))
            .collect::<Vec<_>>()
            .join("; ")
    } else {
        group
            .iter()
            .map(|&p| point_label(r, p))
            .collect::<Vec<_>>()
            .join(" | ")
    }
}

/// Two points' transition maps are drawn as one when their switch speeds differ by at most
/// this, m/s (a third of a pixel of a 12 m/s axis 900 px wide).
pub const SAME_CURVE: f64 = 0.005;

fn same_curves(a: &TransitionResult, b: &TransitionResult) -> bool {
    let close = |x: f64, y: f64| (x.is_nan() && y.is_nan()) || (x - y).abs() <= SAME_CURVE;
    a.valid == b.valid
        && a.rungs.len() == b.rungs.len()
        && a.rungs.iter().zip(&b.rungs).all(|(p, q)| {
            p.lower == q.lower && close(p.up_speed, q.up_speed) && close(p.down_speed, q.down_speed)
        })
}

/// Indices into `r.transitions` grouped by coinciding curves ([`SAME_CURVE`]), in order.
fn groups(r: &SweepResult) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = Vec::new();
    for (k, (_, t)) in r.transitions.iter().enumerate() {
        match out
            .iter_mut()
            .find(|g| same_curves(&r.transitions[g[0]].1, t))
        {
            Some(g) => g.push(k),
            None => out.push(vec![k]),
        }
    }
    out
}

/// Width, px, of the legend column beside a sweep plot's chart.
const LEGEND_W: u32 = 330;

/// Gait against speed: the up branch (solid, drawn a little above the gait's row) and the
/// down branch (dashed, a little below) of every point, one colour per point
/// ([`crate::palette::POINT_COLORS`]), the predicted switch speeds of docs/MODEL.md section 8
/// (x up, + down, between the rows); points whose curves coincide drawn once and named
/// together; points outside the model's validity in grey with the reason; the legend
/// beside the chart.
fn gait_map(r: &SweepResult) -> DrawResult<String> {
    let names: Vec<String> = r.sweep.base.gaits.names().map(String::from).collect();
    let n = names.len();
    let map = r.sweep.transition_map.clone().unwrap_or_default();
    let title = format!(
        "Gait map of sweep \"{}\": gait against measured speed",
        r.sweep.name
    );
    let note = format!(
        "Ramp of the speed command from {} to {} m/s over {} s and back, held {} s at each end. A line per grid point (points whose switch speeds agree within {} m/s share one); markers: docs/MODEL.md section 8's switch speeds x_up v0 and v0 / x_up, x_up + 1/x_up = 2 ratio.",
        draw::trim(map.v_min),
        draw::trim(map.v_max),
        draw::trim(map.ramp_time),
        draw::trim(map.hold),
        SAME_CURVE
    );
    let groups = groups(r);
    draw::svg((1100, 600), |root| {
        let area = draw::frame(root, &title, &note)?;
        let (w, _) = area.dim_in_pixel();
        let (left, right) = area.split_horizontally(w - LEGEND_W);
        let fmt = |y: &f64| {
            let i = y.round();
            if (y - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < n {
                names[i as usize].clone()
            } else {
                String::new()
            }
        };
        let mut ax = Axes::new(
            map.v_min..map.v_max,
            -0.5..n as f64 - 0.5,
            "measured speed v (m/s)",
            "gait",
        );
        ax.y_fmt = Some(&fmt);
        ax.y_labels = n;
        ax.caption = Some("solid: ramp up; dashed: ramp down");
        let mut ch = draw::build(&left, &ax)?;
        let mut entries: Vec<(Swatch, String)> = Vec::new();
        for (j, g) in groups.iter().enumerate() {
            let t = &r.transitions[g[0]].1;
            let c = if t.valid {
                draw::rgb(crate::palette::point_color(j))
            } else {
                draw::rgb(crate::palette::INVALID_COLOR)
            };
            let points: Vec<usize> = g.iter().map(|&k| r.transitions[k].0).collect();
            let mut label = group_label(r, &points);
            if g.len() > 1 {
                label.push_str(&format!(" ({} points, same curves)", g.len()));
            }
            if !t.valid {
                label = format!(
                    "{label} (invalid: {})",
                    t.halted.clone().unwrap_or_else(|| format!(
                        "friction {:.2} > {}",
                        t.peak_friction,
                        draw::trim(r.sweep.friction_threshold)
                    ))
                );
            }
            let mut up = vec![(map.v_min, 0.0)];
            let mut down = vec![(map.v_min, 0.0)];
            for rung in &t.rungs {
                let (lo, hi) = (rung.lower as f64, rung.lower as f64 + 1.0);
                if rung.up_speed.is_finite() {
                    up.extend([(rung.up_speed, lo), (rung.up_speed, hi)]);
                }
                if rung.down_speed.is_finite() {
                    down.extend([(rung.down_speed, lo), (rung.down_speed, hi)]);
                }
            }
            let top_up = up.last().map_or(0.0, |p| p.1);
            let top_down = down.last().map_or(0.0, |p| p.1);
            up.push((map.v_max, top_up));
            down.push((map.v_max, top_down));
            let shift = |pts: Vec<(f64, f64)>, dy: f64| -> Vec<(f64, f64)> {
                pts.into_iter().map(|(x, y)| (x, y + dy)).collect()
            };
            draw::line(&mut ch, &shift(up, 0.04), c.stroke_width(2), false, None)?;
            draw::line(&mut ch, &shift(down, -0.04), c.stroke_width(2), true, None)?;
            for rung in &t.rungs {
                let y = rung.lower as f64 + 0.5;
                if rung.predicted_up.is_finite() {
                    ch.draw_series(std::iter::once(Cross::new(
                        (rung.predicted_up, y),
                        5,
                        c.stroke_width(2),
                    )))?;
                }
                if rung.predicted_down.is_finite() {
                    ch.draw_series(std::iter::once(
                        EmptyElement::at((rung.predicted_down, y))
                            + PathElement::new(vec![(-6, 0), (6, 0)], c.stroke_width(2))
                            + PathElement::new(vec![(0, -6), (0, 6)], c.stroke_width(2)),
                    ))?;
                }
            }
            entries.push((Swatch::Line(c, 2, false), label));
        }
        let black = BLACK;
        entries.push((
            Swatch::Line(black, 2, false),
            "ramp up (speed rising)".into(),
        ));
        entries.push((
            Swatch::Line(black, 2, true),
            "ramp down (speed falling)".into(),
        ));
        entries.push((Swatch::Cross(black), "predicted up-switch, x_up v0".into()));
        entries.push((
            Swatch::Plus(black),
            "predicted down-switch, v0 / x_up".into(),
        ));
        right.draw(&Text::new(
            "grid points",
            (10, 40),
            draw::anchored(14.0, BLACK, HPos::Left, VPos::Center),
        ))?;
        draw::side_legend(&right, 10, 66, &entries)?;
        Ok(())
    })
}

/// Energy per distance against speed for the first grid point: eq (1) of the point's
/// parameters (lines) beside the measured runs (markers), one colour per gait
/// ([`crate::palette::GAIT_COLORS`]): filled markers valid rows, hollow ones rows that
/// needed more friction than the sweep's threshold, crosses on the axis runs that fell or
/// slipped; E_sw dashed with the predicted switch speeds on it; the legend beside.
fn energy_speed(r: &SweepResult) -> DrawResult<String> {
    let first = r.costs.first().map_or(0, |c| c.0);
    let rows: Vec<&CostResult> = r
        .costs
        .iter()
        .filter(|c| c.0 == first)
        .map(|c| &c.1)
        .collect();
    let params = &r.sweep.point(first).map_err(|e| e.to_string())?.params;
    let model = quadgait_core::Model::new(params.clone()).map_err(|e| e.to_string())?;
    let vmax = rows.iter().map(|c| c.speed_command).fold(1.0f64, f64::max) * 1.05;
    // Up to four times the least energy: eq (1) grows without bound at both ends.
    let emax = rows
        .iter()
        .filter(|c| c.valid)
        .map(|c| c.measured_per_m.max(c.model_energy))
        .fold(model.switch_energy(), f64::max)
        .min(4.0 * model.energy().min_energy())
        * 1.1;
    let title = format!(
        "Energy per distance against speed, sweep \"{}\"",
        r.sweep.name
    );
    let caption = format!("grid point {first}: {}", point_label(r, first));
    let threshold = draw::trim(r.sweep.friction_threshold);
    let note = format!(
        "Lines: eq (1), E = K1 ρ v + K2 / (ρ v) with ρ = β / (1 - β) (the energy the switching rule reads). Markers: the steady runs' measured muscle (eq (3)) plus basal energy per metre, at their mean speed. Hollow: the run needed a friction ratio |F_X| / F_Y above {threshold} (outside the model's validity)."
    );
    draw::svg((1100, 640), |root| {
        let area = draw::frame(root, &title, &note)?;
        let (w, _) = area.dim_in_pixel();
        let (left, right) = area.split_horizontally(w - LEGEND_W);
        let mut ax = Axes::new(0.0..vmax, 0.0..emax, draw::SPEED, draw::ENERGY);
        ax.caption = Some(&caption);
        let mut ch = draw::build(&left, &ax)?;
        let mut entries: Vec<(Swatch, String)> = Vec::new();
        let mut gaits: Vec<usize> = rows.iter().map(|c| c.gait).collect();
        gaits.dedup();
        let ladder = params.gaits.gaits();
        for &g in &gaits {
            let c = draw::gait_color(g);
            let beta = ladder[g].beta;
            let name = ladder[g].name.to_string();
            let curve: Vec<(f64, f64)> = (1..=1200)
                .map(|k| {
                    let v = vmax * k as f64 / 1200.0;
                    (v, model.energy().energy(v, beta))
                })
                .collect();
            draw::line(&mut ch, &curve, c.stroke_width(3), false, None)?;
            entries.push((
                Swatch::Line(c, 3, false),
                format!("{name} (β = {}): eq (1)", draw::trim(beta)),
            ));
            let shown =
                |r: &&&CostResult| r.gait == g && !r.fell && !r.slipped && r.measured_per_m <= emax;
            let valid: Vec<(f64, f64)> = rows
                .iter()
                .filter(shown)
                .filter(|r| r.valid)
                .map(|r| (r.mean_speed, r.measured_per_m))
                .collect();
            if !valid.is_empty() {
                entries.push((Swatch::Dot(c, true), format!("{name}: measured")));
            }
            ch.draw_series(valid.into_iter().map(|p| Circle::new(p, 5, c.filled())))?;
            let beyond = rows
                .iter()
                .filter(shown)
                .filter(|r| !r.valid)
                .map(|r| (r.mean_speed, r.measured_per_m));
            ch.draw_series(beyond.map(|p| Circle::new(p, 5, c.stroke_width(2))))?;
            let stopped = rows
                .iter()
                .filter(|r| r.gait == g && (r.fell || r.slipped))
                .map(|r| (r.speed_command, emax * 0.02));
            ch.draw_series(stopped.map(|p| Cross::new(p, 6, c.stroke_width(2))))?;
        }
        let esw = model.switch_energy();
        draw::line(
            &mut ch,
            &[(0.0, esw), (vmax, esw)],
            BLACK.stroke_width(1),
            true,
            None,
        )?;
        // The predicted switch speeds lie on E_sw: x up, + down (docs/MODEL.md section 8).
        let mut marks = false;
        for lower in 0..ladder.len().saturating_sub(1) {
            let (Ok(a), Ok(b)) = (model.gait_index(lower), model.gait_index(lower + 1)) else {
                continue;
            };
            let up = model.predicted_switch_speeds(a).0;
            let down = model.predicted_switch_speeds(b).1;
            if up < vmax {
                ch.draw_series(std::iter::once(Cross::new(
                    (up, esw),
                    6,
                    BLACK.stroke_width(2),
                )))?;
                marks = true;
            }
            if down < vmax {
                ch.draw_series(std::iter::once(
                    EmptyElement::at((down, esw))
                        + PathElement::new(vec![(-7, 0), (7, 0)], BLACK.stroke_width(2))
                        + PathElement::new(vec![(0, -7), (0, 7)], BLACK.stroke_width(2)),
                ))?;
            }
        }
        let grey = draw::rgb(crate::palette::INVALID_COLOR);
        entries.push((
            Swatch::Dot(grey, false),
            format!("invalid: friction ratio > {threshold}"),
        ));
        entries.push((
            Swatch::Cross(grey),
            "fell or slipped (at the commanded speed)".into(),
        ));
        entries.push((
            Swatch::Line(BLACK, 1, true),
            format!("E_sw = {:.0} J/m", esw),
        ));
        if marks {
            entries.push((Swatch::Cross(BLACK), "predicted up-switch on E_sw".into()));
            entries.push((Swatch::Plus(BLACK), "predicted down-switch on E_sw".into()));
        }
        draw::side_legend(&right, 10, 40, &entries)?;
        Ok(())
    })
}
