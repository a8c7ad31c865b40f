//! Rendering: each function draws one figure into an SVG string (plotters, SVG backend,
//! text as SVG `<text>`, so no font files are needed).

use crate::data::{self, GaitCurve};
use crate::runs::{SteadySpec, StepSpec, Trace};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use quadgait_core::{Model, LEG_NAMES, NUM_LEGS};
use std::ops::Range;

/// What a renderer returns: the SVG text, or plotters' error.
pub(crate) type DrawResult<T = ()> = Result<T, Box<dyn std::error::Error + Send + Sync>>;
pub(crate) type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
pub(crate) type Chart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Axis label: forward speed.
pub const SPEED: &str = "speed v (m/s)";
/// Axis label: energy per unit distance.
pub const ENERGY: &str = "energy per distance E (J/m)";
/// Axis label: stance amplitude of eq (15).
pub const AMPLITUDE: &str = "stance amplitude Θ (deg)";
/// Axis label: hip (leg) angle from the downward vertical.
pub const HIP: &str = "hip angle θ (deg)";
/// Axis label: time.
pub const TIME: &str = "time t (s)";
/// Axis label: the potential (17).
pub const POTENTIAL: &str = "potential P (dimensionless)";
/// Axis label: phase difference D1.
pub const D1: &str = "phase difference D1 (rad)";
/// Axis label: phase difference D2.
pub const D2: &str = "phase difference D2 (rad)";
/// Axis label: the legs of a footfall diagram.
pub const LEG: &str = "leg (bar = stance)";
/// Axis label: the gait rows of Fig. 4's lower panel.
pub const GAIT: &str = "gait";

const FONT: &str = "sans-serif";

/// plotters' SVG backend writes a font of size `s` as `font-size = s / 1.24`: sizes are
/// asked for times this, so that every size given here is the px an SVG viewer draws.
const PX: f64 = 1.24;

/// The smallest text of every figure, px as written in the SVG (ticks, legends, notes,
/// annotations).
pub(crate) const TEXT_PX: f64 = 13.0;

/// A font of `px` px as the SVG writes it.
fn font(px: f64) -> FontDesc<'static> {
    (FONT, px * PX).into_font()
}
const V_MAX: f64 = 12.0;
pub(crate) const GREY: RGBColor = RGBColor(110, 110, 110);
const BAR: RGBColor = RGBColor(40, 40, 40);

/// Colour of the gait switches ([`crate::palette::SWITCH_COLOR`]).
pub(crate) const SWITCH: RGBColor = {
    let [r, g, b] = crate::palette::SWITCH_COLOR;
    RGBColor(r, g, b)
};

/// Colour of ladder gait `i` ([`crate::palette::GAIT_COLORS`], cycling).
/// A palette colour for plotters.
pub(crate) fn rgb([r, g, b]: crate::palette::Rgb) -> RGBColor {
    RGBColor(r, g, b)
}

pub(crate) fn gait_color(i: usize) -> RGBColor {
    let [r, g, b] = crate::palette::gait_color(i);
    RGBColor(r, g, b)
}

/// Colour and dash of leg `i`: left legs solid, right legs dashed, so that legs moving
/// together (LF with RH in the trot, LF with RF in the bound) both stay visible.
fn leg_style(i: usize) -> (RGBColor, bool) {
    let [r, g, b] = crate::palette::LEG_COLORS[i % NUM_LEGS];
    (RGBColor(r, g, b), crate::palette::leg_dashed(i))
}

fn text_style(size: f64, color: RGBColor) -> TextStyle<'static> {
    TextStyle {
        color: color.to_backend_color(),
        ..TextStyle::from(font(size))
    }
}

pub(crate) fn anchored(size: f64, color: RGBColor, h: HPos, v: VPos) -> TextStyle<'static> {
    text_style(size, color).pos(Pos::new(h, v))
}

/// Renders into a `w` x `h` px SVG string.
///
/// Drawn twice when the figure has legends inside its charts ([`legend`]): the first
/// drawing says where the data lie, the second puts each legend where it covers none (the
/// first free position of the figure's preferred one, then the corners, the middles of
/// the edges and the centre), or, if every position covers some, the one covering least.
pub(crate) fn svg(
    size: (u32, u32),
    f: impl for<'a> Fn(&Area<'a>) -> DrawResult,
) -> DrawResult<String> {
    let render = |f: &dyn for<'a> Fn(&Area<'a>) -> DrawResult| -> DrawResult<String> {
        RAW.with(|r| r.borrow_mut().clear());
        let mut s = String::new();
        {
            let root = SVGBackend::with_string(&mut s, size).into_drawing_area();
            root.fill(&WHITE)?;
            f(&root)?;
            root.present()?;
        }
        Ok(substitute_raw(s))
    };
    LEGENDS.with(|l| *l.borrow_mut() = LegendPass::default());
    let first = render(&f);
    let charts = LEGENDS.with(|l| std::mem::take(&mut l.borrow_mut().charts));
    let first = first?;
    if charts.is_empty() {
        return Ok(first);
    }
    let chosen = place_legends(&first, &charts);
    LEGENDS.with(|l| {
        *l.borrow_mut() = LegendPass {
            chosen: Some(chosen),
            ..LegendPass::default()
        }
    });
    let second = render(&f);
    LEGENDS.with(|l| *l.borrow_mut() = LegendPass::default());
    second
}

/// A chart's legend as the first drawing saw it: the plotting area (root px) and the
/// position the figure asked for.
#[derive(Clone)]
struct LegendChart {
    area: (i32, i32, u32, u32),
    preferred: SeriesLabelPosition,
}

#[derive(Default)]
struct LegendPass {
    /// Charts with a legend, in drawing order (first drawing).
    charts: Vec<LegendChart>,
    /// Where each legend goes (second drawing), in the same order.
    chosen: Option<Vec<SeriesLabelPosition>>,
    /// Legends drawn so far in this drawing.
    next: usize,
}

thread_local! {
    static LEGENDS: std::cell::RefCell<LegendPass> = std::cell::RefCell::new(LegendPass::default());
}

/// plotters' placement of a `w` x `h` legend at `pos` in an area of `aw` x `ah` px.
fn legend_origin(pos: SeriesLabelPosition, (w, h): (i32, i32), (aw, ah): (i32, i32)) -> (i32, i32) {
    use SeriesLabelPosition::*;
    let x = match pos {
        UpperLeft | MiddleLeft | LowerLeft => 5,
        UpperMiddle | MiddleMiddle | LowerMiddle => (aw - w) / 2,
        UpperRight | MiddleRight | LowerRight => aw - w - 5,
        Coordinate(x, _) => x,
    };
    let y = match pos {
        UpperLeft | UpperMiddle | UpperRight => 5,
        MiddleLeft | MiddleMiddle | MiddleRight => (ah - h) / 2,
        LowerLeft | LowerMiddle | LowerRight => ah - h - 5,
        Coordinate(_, y) => y,
    };
    (x, y)
}

/// For each legend of the first drawing `svg` (found by its background,
/// [`crate::svg_check::LEGEND_OPACITY`]), the position covering the fewest data points
/// drawn before it in its chart.
fn place_legends(svg: &str, charts: &[LegendChart]) -> Vec<SeriesLabelPosition> {
    use crate::svg_check::{data_before, elements, inside, is_legend_box, rect_box};
    use SeriesLabelPosition::*;
    let elems = elements(svg);
    let boxes: Vec<(usize, (f64, f64, f64, f64))> = elems
        .iter()
        .enumerate()
        .filter(|(_, e)| is_legend_box(e))
        .filter_map(|(i, e)| rect_box(e).map(|b| (i, b)))
        .collect();
    charts
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let Some(&(at, b)) = boxes.get(k) else {
                return c.preferred.clone();
            };
            let (x0, y0, w, h) = c.area;
            let area = (
                x0 as f64,
                y0 as f64,
                (x0 + w as i32) as f64,
                (y0 + h as i32) as f64,
            );
            let data = data_before(&elems, at, area);
            let size = ((b.2 - b.0).round() as i32, (b.3 - b.1).round() as i32);
            let mut best = (usize::MAX, c.preferred.clone());
            for pos in [
                c.preferred.clone(),
                UpperRight,
                UpperLeft,
                LowerRight,
                LowerLeft,
                UpperMiddle,
                LowerMiddle,
                MiddleRight,
                MiddleLeft,
                MiddleMiddle,
            ] {
                let (lx, ly) = legend_origin(pos.clone(), size, (w as i32, h as i32));
                let bx = (
                    (x0 + lx) as f64,
                    (y0 + ly) as f64,
                    (x0 + lx + size.0) as f64,
                    (y0 + ly + size.1) as f64,
                );
                let hits = data.iter().filter(|&&p| inside(p, bx, 3.0)).count();
                if hits < best.0 {
                    best = (hits, pos);
                }
                if hits == 0 {
                    break;
                }
            }
            best.1
        })
        .collect()
}

/// Title at the top, a footnote at the bottom; returns the area between.
pub(crate) fn frame<'a>(root: &Area<'a>, title: &str, note: &str) -> DrawResult<Area<'a>> {
    let (w, h) = root.dim_in_pixel();
    root.draw(&Text::new(
        title.to_string(),
        (w as i32 / 2, 8),
        anchored(20.0, BLACK, HPos::Center, VPos::Top),
    ))?;
    let width = (w as f64 - 20.0) / (CHAR_EM * TEXT_PX);
    let lines: Vec<String> = note
        .lines()
        .filter(|l| !l.is_empty())
        .flat_map(|l| wrap(l, width as usize))
        .collect();
    for (k, l) in lines.iter().rev().enumerate() {
        root.draw(&Text::new(
            l.clone(),
            (10, h as i32 - 6 - 18 * k as i32),
            anchored(TEXT_PX, GREY, HPos::Left, VPos::Bottom),
        ))?;
    }
    Ok(root.margin(42, 6 + 18 * lines.len() as u32, 6, 14))
}

/// Width of an average character of the sans-serif font, in em (DejaVu Sans, the widest
/// common one: 0.55 em on average for this project's texts; 0.6 to be safe).
pub(crate) const CHAR_EM: f64 = 0.6;

/// `line` broken at spaces into lines of at most `width` characters (a longer word alone).
pub(crate) fn wrap(line: &str, width: usize) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    for word in line.split(' ') {
        if !cur.is_empty() && cur.chars().count() + 1 + word.chars().count() > width {
            out.push(std::mem::take(&mut cur));
        }
        if !cur.is_empty() {
            cur.push(' ');
        }
        cur.push_str(word);
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// How to build one chart.
pub(crate) struct Axes<'f> {
    pub(crate) x: Range<f64>,
    pub(crate) y: Range<f64>,
    pub(crate) x_desc: &'f str,
    pub(crate) y_desc: &'f str,
    pub(crate) caption: Option<&'f str>,
    pub(crate) x_fmt: Option<&'f dyn Fn(&f64) -> String>,
    pub(crate) y_fmt: Option<&'f dyn Fn(&f64) -> String>,
    pub(crate) x_labels: usize,
    pub(crate) y_labels: usize,
    pub(crate) y_area: u32,
    pub(crate) right: u32,
}

impl<'f> Axes<'f> {
    pub(crate) fn new(x: Range<f64>, y: Range<f64>, x_desc: &'f str, y_desc: &'f str) -> Self {
        Self {
            x,
            y,
            x_desc,
            y_desc,
            caption: None,
            x_fmt: None,
            y_fmt: None,
            x_labels: 13,
            y_labels: 8,
            y_area: 70,
            right: 18,
        }
    }
}

pub(crate) fn build<'a, 'b>(area: &'a Area<'b>, ax: &Axes) -> DrawResult<Chart<'a, 'b>> {
    let mut b = ChartBuilder::on(area);
    b.margin(8)
        .margin_right(ax.right)
        .x_label_area_size(48)
        .y_label_area_size(ax.y_area);
    if let Some(c) = ax.caption {
        b.caption(c, font(15.0));
    }
    let mut ch = b.build_cartesian_2d(ax.x.clone(), ax.y.clone())?;
    let default_fmt = |v: &f64| trim(*v);
    let mut mesh = ch.configure_mesh();
    mesh.x_desc(ax.x_desc)
        .y_desc(ax.y_desc)
        .x_labels(ax.x_labels)
        .y_labels(ax.y_labels)
        .label_style(font(TEXT_PX))
        .axis_desc_style(font(14.0))
        .max_light_lines(4)
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(RGBColor(215, 215, 215))
        .x_label_formatter(ax.x_fmt.unwrap_or(&default_fmt))
        .y_label_formatter(ax.y_fmt.unwrap_or(&default_fmt));
    mesh.draw()?;
    Ok(ch)
}

/// A tick number without float noise: `2`, `0.5`, `1500`.
pub(crate) fn trim(v: f64) -> String {
    let s = format!("{:.3}", v);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// `x` (in units of pi) as `0`, `π/2`, `π`, `3π/2`, `2π`.
fn pi_label(x: &f64) -> String {
    let q = (x * 4.0).round() as i64;
    if ((x * 4.0) - q as f64).abs() > 1e-6 {
        return format!("{}π", trim(*x));
    }
    match q {
        0 => "0".into(),
        2 => "π/2".into(),
        4 => "π".into(),
        6 => "3π/2".into(),
        8 => "2π".into(),
        _ => format!("{}π", trim(*x)),
    }
}

/// Splits a polyline into the pieces inside the box `x` x `y`, cutting segments at the
/// box's edges (Liang-Barsky); non-finite points break the line.
pub fn clip_polyline(
    points: &[(f64, f64)],
    x: &Range<f64>,
    y: &Range<f64>,
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let inside = |p: (f64, f64)| p.0 >= x.start && p.0 <= x.end && p.1 >= y.start && p.1 <= y.end;
    for w in points.windows(2) {
        let (p, q) = (w[0], w[1]);
        if !(p.0.is_finite() && p.1.is_finite() && q.0.is_finite() && q.1.is_finite()) {
            if cur.len() > 1 {
                out.push(std::mem::take(&mut cur));
            }
            cur.clear();
            continue;
        }
        let (dx, dy) = (q.0 - p.0, q.1 - p.1);
        let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
        let mut visible = true;
        for (pk, qk) in [
            (-dx, p.0 - x.start),
            (dx, x.end - p.0),
            (-dy, p.1 - y.start),
            (dy, y.end - p.1),
        ] {
            if pk == 0.0 {
                if qk < 0.0 {
                    visible = false;
                }
            } else {
                let r = qk / pk;
                if pk < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        if !visible || t0 > t1 {
            if cur.len() > 1 {
                out.push(std::mem::take(&mut cur));
            }
            cur.clear();
            continue;
        }
        let a = if t0 > 0.0 {
            (p.0 + t0 * dx, p.1 + t0 * dy)
        } else {
            p
        };
        let b = if t1 < 1.0 {
            (p.0 + t1 * dx, p.1 + t1 * dy)
        } else {
            q
        };
        if cur.is_empty() || !inside(p) || t0 > 0.0 {
            if cur.len() > 1 {
                out.push(std::mem::take(&mut cur));
            }
            cur.clear();
            cur.push(a);
        }
        cur.push(b);
        if t1 < 1.0 {
            out.push(std::mem::take(&mut cur));
        }
    }
    if cur.len() > 1 {
        out.push(cur);
    }
    out
}

/// A legend swatch: a 26 px line, dashed or solid (one dash as long as the swatch).
fn legend_line(
    style: ShapeStyle,
    dashed: bool,
) -> impl Fn((i32, i32)) -> DashedPathElement<std::vec::IntoIter<(i32, i32)>, i32> {
    let (dash, gap) = if dashed { (6, 4) } else { (26, 4) };
    move |(x, y)| DashedPathElement::new(vec![(x, y), (x + 26, y)], dash, gap, style)
}

/// The commanded (grey, dashed) and measured (black) speed of trace rows `idx`, with
/// their legend entries: the speed panel of the paper's speed-step figures and of
/// `quadgait plot`.
fn speed_curves<'a, 'b: 'a>(ch: &mut Chart<'a, 'b>, tr: &Trace, idx: &[usize]) -> DrawResult {
    let cmd: Vec<(f64, f64)> = idx.iter().map(|&k| (tr.time[k], tr.command[k])).collect();
    let meas: Vec<(f64, f64)> = idx.iter().map(|&k| (tr.time[k], tr.speed[k])).collect();
    line(
        ch,
        &cmd,
        RGBColor(90, 90, 90).stroke_width(2),
        true,
        Some("commanded Xdot_d".into()),
    )?;
    line(
        ch,
        &meas,
        BLACK.stroke_width(2),
        false,
        Some("measured Xdot".into()),
    )
}

/// Draws a polyline clipped to the chart, with an optional legend entry.
pub(crate) fn line<'a, 'b: 'a>(
    ch: &mut Chart<'a, 'b>,
    points: &[(f64, f64)],
    style: ShapeStyle,
    dashed: bool,
    label: Option<String>,
) -> DrawResult {
    let (xr, yr) = (ch.x_range(), ch.y_range());
    let pieces = clip_polyline(points, &xr, &yr);
    // Drawn at fractional pixels: plotters rounds every point to a whole pixel, which
    // makes a smooth curve a staircase at publication size. The chart's mapping, as
    // plotters sets it up: x from the area's left to its right - 1, y from its bottom - 1
    // up to its top.
    let (px, py) = ch.plotting_area().get_pixel_range();
    let (x0, x1) = (px.start as f64, (px.end - 1) as f64);
    let (y_bottom, y_top) = ((py.end - 1) as f64, py.start as f64);
    let to_px = |(x, y): (f64, f64)| {
        (
            x0 + (x - xr.start) / (xr.end - xr.start) * (x1 - x0),
            y_bottom - (y - yr.start) / (yr.end - yr.start) * (y_bottom - y_top),
        )
    };
    for piece in pieces {
        let pts: Vec<(f64, f64)> = piece.into_iter().map(to_px).collect();
        let at = raw_polyline(&pts, style, dashed);
        ch.plotting_area()
            .strip_coord_spec()
            .draw(&Text::new(at, (0, 0), font(TEXT_PX)))?;
    }
    if let Some(l) = label {
        ch.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            .label(l)
            .legend(legend_line(style, dashed));
    }
    Ok(())
}

thread_local! {
    /// The polylines of the drawing under way, drawn by [`line`] as placeholders that
    /// [`svg`] replaces with them.
    static RAW: std::cell::RefCell<Vec<String>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Placeholder text of raw polyline `k`.
fn raw_key(k: usize) -> String {
    format!("@@quadgait-polyline-{k}@@")
}

/// Registers a polyline of pixel points (two decimals) in plotters' SVG form, with
/// `stroke-dasharray` for a dashed one; returns its placeholder text.
fn raw_polyline(points: &[(f64, f64)], style: ShapeStyle, dashed: bool) -> String {
    use std::fmt::Write as _;
    let c = style.color;
    let mut e = format!(
        "<polyline fill=\"none\" opacity=\"{}\" stroke=\"#{:02X}{:02X}{:02X}\" stroke-width=\"{}\"",
        c.3, c.0, c.1, c.2, style.stroke_width
    );
    if dashed {
        e.push_str(" stroke-dasharray=\"6 4\"");
    }
    e.push_str(" points=\"");
    for &(x, y) in points {
        let _ = write!(e, "{x:.2},{y:.2} ");
    }
    e.push_str("\"/>");
    RAW.with(|r| {
        let mut r = r.borrow_mut();
        r.push(e);
        raw_key(r.len() - 1)
    })
}

/// `svg` with each placeholder text element of [`line`] replaced by its polyline.
fn substitute_raw(svg: String) -> String {
    let raw = RAW.with(|r| std::mem::take(&mut *r.borrow_mut()));
    if raw.is_empty() {
        return svg;
    }
    let mut out = String::with_capacity(svg.len() + raw.iter().map(String::len).sum::<usize>());
    let mut rest = svg.as_str();
    while let Some(at) = rest.find("@@quadgait-polyline-") {
        // The placeholder's element: from its `<text` to its `</text>`.
        let start = rest[..at].rfind("<text").unwrap_or(at);
        let key_end = rest[at + 2..].find("@@").map_or(at, |e| at + 2 + e + 2);
        let k: usize = rest[at + "@@quadgait-polyline-".len()..key_end - 2]
            .parse()
            .unwrap_or(usize::MAX);
        let end = rest[key_end..]
            .find("</text>")
            .map_or(key_end, |e| key_end + e + "</text>".len());
        out.push_str(&rest[..start]);
        if let Some(e) = raw.get(k) {
            out.push_str(e);
        }
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}

/// A marker with a text beside it (offset in px).
fn marker<'a, 'b: 'a>(
    ch: &mut Chart<'a, 'b>,
    at: (f64, f64),
    color: RGBColor,
    filled: bool,
    text: String,
    offset: (i32, i32),
    h: HPos,
) -> DrawResult {
    let style = if filled {
        color.filled()
    } else {
        color.stroke_width(2)
    };
    let e = EmptyElement::at(at)
        + Circle::new((0, 0), 5, style)
        + Text::new(text, offset, anchored(TEXT_PX, color, h, VPos::Center));
    ch.draw_series(std::iter::once(e))?;
    Ok(())
}

/// The chart's legend (its series' labels), inside the chart at `pos` unless that covers
/// data: then where it covers none ([`svg`] draws the figure twice to know).
fn legend<'a, 'b: 'a>(ch: &mut Chart<'a, 'b>, pos: SeriesLabelPosition) -> DrawResult {
    let (x0, y0) = ch.plotting_area().get_base_pixel();
    let (w, h) = ch.plotting_area().dim_in_pixel();
    let pos = LEGENDS.with(|l| {
        let mut l = l.borrow_mut();
        let k = l.next;
        l.next += 1;
        match &l.chosen {
            Some(chosen) => chosen.get(k).cloned().unwrap_or(pos),
            None => {
                l.charts.push(LegendChart {
                    area: (x0, y0, w, h),
                    preferred: pos.clone(),
                });
                pos
            }
        }
    });
    ch.configure_series_labels()
        .position(pos)
        .margin(10)
        .label_font(font(TEXT_PX))
        .background_style(WHITE.mix(0.88))
        .border_style(RGBColor(160, 160, 160))
        .draw()?;
    Ok(())
}

/// What a legend entry of [`side_legend`] shows beside its text.
#[derive(Clone, Copy)]
pub(crate) enum Swatch {
    /// A line: colour, width, dashed.
    Line(RGBColor, u32, bool),
    /// A round marker: colour, filled.
    Dot(RGBColor, bool),
    /// A diagonal cross (x).
    Cross(RGBColor),
    /// An upright cross (+).
    Plus(RGBColor),
    /// A filled square.
    Square(RGBColor),
    /// A shaded band, as the charts shade a range.
    Band(RGBColor),
}

/// Width, px, of a legend column beside a chart ([`side_legend`]).
pub(crate) const KEY_W: u32 = 300;

/// A legend drawn beside a chart instead of over it: one entry per line from `(x, y)` of
/// `area` down, each a 26 px swatch and its text, wrapped to the area's right edge.
/// Returns the y below the last entry.
pub(crate) fn side_legend(
    area: &Area,
    x: i32,
    y: i32,
    entries: &[(Swatch, String)],
) -> DrawResult<i32> {
    let (w, _) = area.dim_in_pixel();
    let chars = ((w as f64 - x as f64 - 40.0) / (CHAR_EM * TEXT_PX)).max(8.0) as usize;
    let mut y = y;
    for (swatch, text) in entries {
        match *swatch {
            Swatch::Line(c, width, dashed) => {
                area.draw(&legend_line(c.stroke_width(width), dashed)((x, y)))?;
            }
            Swatch::Dot(c, filled) => {
                let st = if filled {
                    c.filled()
                } else {
                    c.stroke_width(2)
                };
                area.draw(&Circle::new((x + 13, y), 5, st))?;
            }
            Swatch::Cross(c) => area.draw(&Cross::new((x + 13, y), 5, c.stroke_width(2)))?,
            Swatch::Square(c) => {
                area.draw(&Rectangle::new(
                    [(x + 8, y - 5), (x + 18, y + 5)],
                    c.filled(),
                ))?;
            }
            Swatch::Band(c) => {
                area.draw(&Rectangle::new(
                    [(x, y - 6), (x + 26, y + 6)],
                    c.mix(0.35).filled(),
                ))?;
            }
            Swatch::Plus(c) => {
                area.draw(&PathElement::new(
                    vec![(x + 7, y), (x + 19, y)],
                    c.stroke_width(2),
                ))?;
                area.draw(&PathElement::new(
                    vec![(x + 13, y - 6), (x + 13, y + 6)],
                    c.stroke_width(2),
                ))?;
            }
        }
        let lines = wrap(text, chars);
        let n = lines.len().max(1) as i32;
        for (k, l) in lines.into_iter().enumerate() {
            area.draw(&Text::new(
                l,
                (x + 32, y + 17 * k as i32),
                anchored(TEXT_PX, BLACK, HPos::Left, VPos::Center),
            ))?;
        }
        y += 17 * (n - 1) + 24;
    }
    Ok(y)
}

/// Right margin, px, that [`leg_key`] needs.
const OUTSIDE_LEGEND: u32 = 72;

/// The key of the four legs' line styles, in the right margin of `area` (plotters clips
/// series legends to the plot, so this one is drawn on the panel itself).
fn leg_key(area: &Area) -> DrawResult {
    let (w, _) = area.dim_in_pixel();
    let x = w as i32 - OUTSIDE_LEGEND as i32 + 12;
    for (leg, name) in LEG_NAMES.iter().enumerate() {
        let y = 60 + 22 * leg as i32;
        let (c, dashed) = leg_style(leg);
        area.draw(&legend_line(c.stroke_width(2), dashed)((x, y)))?;
        area.draw(&Text::new(
            *name,
            (x + 30, y),
            anchored(TEXT_PX, BLACK, HPos::Left, VPos::Center),
        ))?;
    }
    Ok(())
}

/// A y range covering `lo..hi` with a margin, in steps of 10, at least `-min_half..min_half`.
fn angle_range(lo: f64, hi: f64, min_half: f64) -> Range<f64> {
    let lo = if lo.is_finite() { lo } else { -min_half };
    let hi = if hi.is_finite() { hi } else { min_half };
    let lo = ((lo - 2.0) / 10.0).floor() * 10.0;
    let hi = ((hi + 2.0) / 10.0).ceil() * 10.0;
    lo.min(-min_half)..hi.max(min_half)
}

fn trace_angle_range(tr: &Trace, t0: f64, t1: f64) -> Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (k, th) in tr.theta_deg.iter().enumerate() {
        if tr.time[k] >= t0 && tr.time[k] <= t1 {
            for &a in th {
                lo = lo.min(a);
                hi = hi.max(a);
            }
        }
    }
    angle_range(lo, hi, 30.0)
}

fn gait_label(c: &GaitCurve) -> String {
    format!("{} (β = {})", c.name, trim(c.beta))
}

fn params_note(model: &Model) -> String {
    let e = &model.energy();
    format!(
        "Ito, Yuasa & Ito (1996); quadgait defaults: K1 = 4b/Y_d² = {:.1} J s/m², K2 = {} J/s, Y_d = {} m, T_sw = {} s, E_sw = {} × 2√(K1K2) = {:.0} J/m",
        e.k1,
        trim(e.k2),
        trim(e.height),
        trim(e.swing_time),
        trim(model.params().switching.ratio),
        model.switch_energy()
    )
}

/// Fig. 3: eq (1) against speed per gait, minima and E_sw.
pub fn fig03(model: &Model) -> DrawResult<String> {
    let d = data::energy_speed(model, V_MAX, 1200);
    let note = params_note(model);
    svg((960, 640), |root| {
        let area = frame(
            root,
            "Fig. 3  Energy per distance vs speed, eq (1): walk, trot, gallop",
            &note,
        )?;
        let y_max = 3.0 * d.min_energy;
        let mut ch = build(&area, &Axes::new(0.0..V_MAX, 0.0..y_max, SPEED, ENERGY))?;
        for (i, c) in d.curves.iter().enumerate() {
            line(
                &mut ch,
                &c.points,
                gait_color(i).stroke_width(3),
                false,
                Some(gait_label(c)),
            )?;
        }
        line(
            &mut ch,
            &[(0.0, d.switch_energy), (V_MAX, d.switch_energy)],
            BLACK.stroke_width(1),
            true,
            Some(format!(
                "switching threshold E_sw = {:.0} J/m",
                d.switch_energy
            )),
        )?;
        for (i, &(v0, e)) in d.minima.iter().enumerate() {
            marker(
                &mut ch,
                (v0, e),
                gait_color(i),
                true,
                format!("v0 = {} m/s", trim(v0)),
                (0, 22),
                HPos::Center,
            )?;
        }
        ch.draw_series(std::iter::once(Text::new(
            format!(
                "minimum 2√(K1K2) = {:.0} J/m in every gait, at v0 = √(K2/K1)(1-β)/β",
                d.min_energy
            ),
            (0.3, 0.12 * y_max),
            anchored(TEXT_PX, BLACK, HPos::Left, VPos::Center),
        )))?;
        legend(&mut ch, SeriesLabelPosition::UpperRight)
    })
}

/// Fig. 4: equal-energy speeds: crossings of adjacent curves, where each meets E_sw,
/// and (lower panel) the speed range each gait is kept in, with the simulated switches.
pub fn fig04(model: &Model, steps: &[(StepSpec, Trace)]) -> DrawResult<String> {
    let d = data::equal_energy(model, V_MAX, 1200);
    let note = params_note(model);
    let names: Vec<String> = d.curves.curves.iter().map(|c| c.name.clone()).collect();
    let n = names.len();
    svg((1240, 900), |root| {
        let area = frame(
            root,
            "Fig. 4  Speeds of equal energy: curve crossings and switch speeds (E = E_sw)",
            &note,
        )?;
        let (top, bottom) = area.split_vertically(530);
        // Each panel's legend beside it: inside, it would cover the curves (every corner
        // of panel (a) holds some).
        let (w, _) = top.dim_in_pixel();
        let (top, top_key) = top.split_horizontally(w - KEY_W);
        let (bottom, bottom_key) = bottom.split_horizontally(w - KEY_W);
        let mut key: Vec<(Swatch, String)> = d
            .curves
            .curves
            .iter()
            .enumerate()
            .map(|(i, c)| (Swatch::Line(gait_color(i), 3, false), gait_label(c)))
            .collect();
        let e_min = d.curves.min_energy;
        let e_sw = d.curves.switch_energy;
        let mut ax = Axes::new(0.0..V_MAX, 0.95 * e_min..1.5 * e_min, SPEED, ENERGY);
        ax.caption = Some("(a) E(v) near the minima; E_sw and the crossings");
        let mut ch = build(&top, &ax)?;
        for (i, c) in d.curves.curves.iter().enumerate() {
            line(
                &mut ch,
                &c.points,
                gait_color(i).stroke_width(3),
                false,
                None,
            )?;
        }
        line(
            &mut ch,
            &[(0.0, e_sw), (V_MAX, e_sw)],
            BLACK.stroke_width(1),
            true,
            None,
        )?;
        key.push((
            Swatch::Line(BLACK, 1, true),
            format!("E_sw = {:.0} J/m", e_sw),
        ));
        for c in &d.crossings {
            let e = EmptyElement::at((c.speed, c.energy))
                + Rectangle::new([(-5, -5), (5, 5)], BLACK.filled());
            ch.draw_series(std::iter::once(e))?;
            // The speed at the foot of the chart, below the crossing: the switch speeds'
            // drop lines pass beside the square, not there.
            ch.draw_series(std::iter::once(Text::new(
                format!("{:.3}", c.speed),
                (c.speed, 0.975 * e_min),
                anchored(TEXT_PX, BLACK, HPos::Center, VPos::Center),
            )))?;
        }
        key.push((
            Swatch::Square(BLACK),
            "adjacent curves cross: equal energy at v = √(v0_a v0_b)".into(),
        ));
        let gaits = model.params().gaits.gaits();
        for b in &d.bands {
            let col = gait_color(b.gait);
            if b.has_faster {
                let next = model.energy().energy(b.up_speed, gaits[b.gait + 1].beta);
                line(
                    &mut ch,
                    &[(b.up_speed, e_sw), (b.up_speed, next)],
                    gait_color(b.gait + 1).stroke_width(2),
                    true,
                    None,
                )?;
                marker(
                    &mut ch,
                    (b.up_speed, e_sw),
                    col,
                    true,
                    format!("{:.3}", b.up_speed),
                    (8, -14),
                    HPos::Left,
                )?;
            }
            if b.has_slower {
                let prev = model.energy().energy(b.down_speed, gaits[b.gait - 1].beta);
                line(
                    &mut ch,
                    &[(b.down_speed, e_sw), (b.down_speed, prev)],
                    gait_color(b.gait - 1).stroke_width(2),
                    true,
                    None,
                )?;
                marker(
                    &mut ch,
                    (b.down_speed, e_sw),
                    col,
                    false,
                    format!("{:.3}", b.down_speed),
                    (-8, -14),
                    HPos::Right,
                )?;
            }
        }
        key.push((
            Swatch::Dot(BLACK, true),
            "E = E_sw above v0 (Θ > Θ0): switch to the next faster gait".into(),
        ));
        key.push((
            Swatch::Dot(BLACK, false),
            "E = E_sw below v0 (Θ < Θ0): switch to the next slower gait".into(),
        ));
        key.push((
            Swatch::Line(GREY, 2, true),
            "drop to the new gait's energy at the switch speed".into(),
        ));
        side_legend(&top_key, 8, 40, &key)?;

        // (b): the speed range of each gait, rows top to bottom in ladder order.
        let row = |g: usize| (n - 1 - g) as f64;
        let names = &names;
        let fmt = move |y: &f64| {
            let r = y.round();
            if (y - r).abs() < 1e-6 && r >= 0.0 && (r as usize) < n {
                names[n - 1 - r as usize].clone()
            } else {
                String::new()
            }
        };
        let mut ax = Axes::new(0.0..V_MAX, -0.6..(n as f64 - 0.4), SPEED, GAIT);
        ax.caption =
            Some("(b) speeds each gait is kept at (E ≤ E_sw), predicted vs simulated switches");
        ax.y_fmt = Some(&fmt);
        ax.y_labels = n + 1;
        let mut ch = build(&bottom, &ax)?;
        for c in &d.crossings {
            line(
                &mut ch,
                &[(c.speed, -0.6), (c.speed, n as f64 - 0.4)],
                BLACK.stroke_width(1),
                true,
                None,
            )?;
        }
        for b in &d.bands {
            let lo = if b.has_slower { b.down_speed } else { 0.0 };
            let hi = if b.has_faster { b.up_speed } else { V_MAX };
            let y = row(b.gait);
            ch.draw_series(std::iter::once(Rectangle::new(
                [(lo, y - 0.28), (hi, y + 0.28)],
                gait_color(b.gait).mix(0.35).filled(),
            )))?;
            ch.draw_series(std::iter::once(
                EmptyElement::at((b.optimal_speed, y))
                    + PathElement::new(vec![(0, -14), (0, 14)], BLACK.stroke_width(3))
                    + Text::new(
                        format!("v0 = {}", trim(b.optimal_speed)),
                        (0, -20),
                        anchored(TEXT_PX, BLACK, HPos::Center, VPos::Center),
                    ),
            ))?;
            // Each end's speed under the bar, outside it (left of a lower end, right of an
            // upper one), clear of the equal-energy lines inside the hysteresis.
            if b.has_slower {
                ch.draw_series(std::iter::once(Text::new(
                    format!("{:.3}", b.down_speed),
                    (lo, y - 0.45),
                    anchored(TEXT_PX, BLACK, HPos::Right, VPos::Center),
                )))?;
            }
            if b.has_faster {
                ch.draw_series(std::iter::once(Text::new(
                    format!("{:.3}", b.up_speed),
                    (hi, y - 0.45),
                    anchored(TEXT_PX, BLACK, HPos::Left, VPos::Center),
                )))?;
            }
        }
        for (_, tr) in steps {
            for s in &tr.switches {
                let e = EmptyElement::at((s.speed, row(s.from)))
                    + Cross::new((0, 0), 7, BLACK.stroke_width(3));
                ch.draw_series(std::iter::once(e))?;
            }
        }
        let key = [
            (
                Swatch::Line(BLACK, 1, true),
                "equal-energy speeds (panel a, squares)".to_string(),
            ),
            (
                Swatch::Cross(BLACK),
                "simulated switch, measured speed (Figs. 10-13)".to_string(),
            ),
            (
                Swatch::Band(GREY),
                "kept: no switch while E ≤ E_sw (bars overlap = hysteresis)".to_string(),
            ),
        ];
        side_legend(&bottom_key, 8, 40, &key)?;
        Ok(())
    })
}

/// Fig. 5: eq (15) against speed per gait; Theta0 reached at every v0.
pub fn fig05(model: &Model) -> DrawResult<String> {
    let d = data::amplitude_speed(model, V_MAX, 600);
    let f = data::energy_amplitude(model, 60.0, 10, 2);
    let note = params_note(model);
    svg((960, 640), |root| {
        let area = frame(
            root,
            "Fig. 5  Stance amplitude needed for each speed, eq (15), per gait",
            &note,
        )?;
        let mut ch = build(&area, &Axes::new(0.0..V_MAX, 0.0..90.0, SPEED, AMPLITUDE))?;
        for (i, c) in d.curves.iter().enumerate() {
            line(
                &mut ch,
                &c.points,
                gait_color(i).stroke_width(3),
                false,
                Some(gait_label(c)),
            )?;
        }
        let t0 = d.optimal_amplitude_deg;
        line(
            &mut ch,
            &[(0.0, t0), (V_MAX, t0)],
            BLACK.stroke_width(1),
            true,
            Some(format!("Θ0 = {:.2}° (least energy, eq 16)", t0)),
        )?;
        let (lo, hi) = f.switch_amplitudes_deg;
        for (t, what) in [(lo, "lower"), (hi, "upper")] {
            line(
                &mut ch,
                &[(0.0, t), (V_MAX, t)],
                GREY.stroke_width(1),
                true,
                if what == "lower" {
                    Some(format!("Θ where E = E_sw: {:.2}° and {:.2}°", lo, hi))
                } else {
                    None
                },
            )?;
        }
        for (i, &(v0, t)) in d.optimal_points.iter().enumerate() {
            marker(
                &mut ch,
                (v0, t),
                gait_color(i),
                true,
                format!("v0 = {} m/s", trim(v0)),
                (6, 16),
                HPos::Left,
            )?;
        }
        legend(&mut ch, SeriesLabelPosition::LowerRight)
    })
}

/// Fig. 6: eq (16) against amplitude, minimum at Theta0; the gaits' (15)+(1) points.
pub fn fig06(model: &Model) -> DrawResult<String> {
    let d = data::energy_amplitude(model, 60.0, 1200, 20);
    let note = params_note(model);
    svg((960, 640), |root| {
        let area = frame(
            root,
            "Fig. 6  Energy per distance vs stance amplitude, eq (16): one curve for all β",
            &note,
        )?;
        let (t0, e0) = d.minimum;
        let y_max = 3.0 * e0;
        let mut ch = build(&area, &Axes::new(0.0..60.0, 0.0..y_max, AMPLITUDE, ENERGY))?;
        line(
            &mut ch,
            &d.curve,
            BLACK.stroke_width(3),
            false,
            Some("eq (16), independent of β".into()),
        )?;
        let (xr, yr) = (ch.x_range(), ch.y_range());
        for (i, g) in d.gait_points.iter().enumerate() {
            let pts: Vec<(f64, f64)> = g
                .points
                .iter()
                .copied()
                .filter(|&(x, y)| xr.contains(&x) && yr.contains(&y))
                .collect();
            let col = gait_color(i);
            let label = format!("{}: eq (1) vs eq (15) at the same speeds", gait_label(g));
            let st = col.stroke_width(2);
            match i % 3 {
                0 => {
                    ch.draw_series(pts.into_iter().map(|p| Circle::new(p, 6, st)))?
                        .label(label)
                        .legend(move |(x, y)| Circle::new((x + 13, y), 6, st));
                }
                1 => {
                    ch.draw_series(pts.into_iter().map(|p| TriangleMarker::new(p, 7, st)))?
                        .label(label)
                        .legend(move |(x, y)| TriangleMarker::new((x + 13, y), 7, st));
                }
                _ => {
                    ch.draw_series(pts.into_iter().map(|p| Cross::new(p, 5, st)))?
                        .label(label)
                        .legend(move |(x, y)| Cross::new((x + 13, y), 5, st));
                }
            }
        }
        let e_sw = d.switch_energy;
        line(
            &mut ch,
            &[(0.0, e_sw), (60.0, e_sw)],
            GREY.stroke_width(1),
            true,
            Some(format!("E_sw = {:.0} J/m", e_sw)),
        )?;
        let (lo, hi) = d.switch_amplitudes_deg;
        for (t, txt, h, dx, y) in [
            (
                lo,
                format!("← Θ < {:.1}°: to higher β (slower gait)", lo),
                HPos::Left,
                6,
                0.45,
            ),
            (
                hi,
                format!("Θ > {:.1}°: to lower β (faster gait) →", hi),
                HPos::Left,
                6,
                0.25,
            ),
        ] {
            line(
                &mut ch,
                &[(t, 0.0), (t, e_sw)],
                GREY.stroke_width(1),
                true,
                None,
            )?;
            ch.draw_series(std::iter::once(
                EmptyElement::at((t, y * e0))
                    + Text::new(txt, (dx, 0), anchored(TEXT_PX, BLACK, h, VPos::Center)),
            ))?;
        }
        marker(
            &mut ch,
            (t0, e0),
            BLACK,
            true,
            format!("Θ0 = {:.2}°, E = {:.0} J/m", t0, e0),
            (0, 22),
            HPos::Center,
        )?;
        legend(&mut ch, SeriesLabelPosition::UpperRight)
    })
}

/// Fig. 8: slices of the potential (17) through its minimum; rows per gait, left D1,
/// right D2.
pub fn fig08(model: &Model) -> DrawResult<String> {
    let d = data::potential_slices(model, 721);
    let beta0 = model.params().cpg.beta0;
    let rows = d.len();
    svg((960, 260 * rows as u32 + 80), |root| {
        let area = frame(
            root,
            "Fig. 8  Potential (17) of the phase-difference targets: left D1, right D2",
            &format!(
                "P = -sin((β-β0)π) sin(D1-π/2) - cos(D2-2πβ), β0 = {}; each panel a slice through the minimum (the other target at its minimum); dot = minimum",
                trim(beta0)
            ),
        )?;
        let cells = area.split_evenly((rows, 2));
        for (k, s) in d.iter().enumerate() {
            for (j, (pts, desc, min)) in [(&s.d1, D1, s.minimum.0), (&s.d2, D2, s.minimum.1)]
                .into_iter()
                .enumerate()
            {
                let cap = format!(
                    "β = {} ({}): {} minimum at {}",
                    trim(s.beta),
                    s.name,
                    if j == 0 { "D1" } else { "D2" },
                    pi_label(&(min / std::f64::consts::PI))
                );
                let mut ax = Axes::new(0.0..2.0, -2.2..1.2, desc, POTENTIAL);
                ax.caption = Some(&cap);
                ax.x_fmt = Some(&pi_label);
                ax.x_labels = 5;
                ax.y_labels = 5;
                ax.y_area = 60;
                let mut ch = build(&cells[2 * k + j], &ax)?;
                line(&mut ch, pts, gait_color(k).stroke_width(3), false, None)?;
                let x = min / std::f64::consts::PI;
                // 0 and 2 pi are the same phase difference: mark both ends.
                let xs = if x.abs() < 1e-9 {
                    vec![0.0, 2.0]
                } else {
                    vec![x]
                };
                ch.draw_series(
                    xs.into_iter()
                        .map(|x| Circle::new((x, s.minimum_value), 6, BLACK.filled())),
                )?;
            }
        }
        Ok(())
    })
}

/// Indices of `tr` within `[t0, t1]`, every `stride`-th.
fn window_indices(tr: &Trace, t0: f64, t1: f64, max_points: usize) -> Vec<usize> {
    let idx: Vec<usize> = (0..tr.time.len())
        .filter(|&k| tr.time[k] >= t0 - 1e-9 && tr.time[k] <= t1 + 1e-9)
        .collect();
    let stride = idx.len().div_ceil(max_points.max(1)).max(1);
    let mut out: Vec<usize> = idx.iter().copied().step_by(stride).collect();
    if let (Some(&last), Some(&l)) = (idx.last(), out.last()) {
        if last != l {
            out.push(last);
        }
    }
    out
}

fn hip_lines<'a, 'b: 'a>(ch: &mut Chart<'a, 'b>, tr: &Trace, t0: f64, t1: f64) -> DrawResult {
    let idx = window_indices(tr, t0, t1, 2500);
    for leg in 0..NUM_LEGS {
        let pts: Vec<(f64, f64)> = idx
            .iter()
            .map(|&k| (tr.time[k], tr.theta_deg[k][leg]))
            .collect();
        let (c, dashed) = leg_style(leg);
        line(ch, &pts, c.stroke_width(2), dashed, None)?;
    }
    Ok(())
}

fn gait_bands<'a, 'b: 'a>(
    ch: &mut Chart<'a, 'b>,
    tr: &Trace,
    y: &Range<f64>,
    names: bool,
) -> DrawResult {
    // Only the part of each stretch inside the chart (a zoomed window of a long run).
    let x = ch.x_range();
    for (a, b, g) in tr.gait_segments() {
        let (a, b) = (a.max(x.start), b.min(x.end));
        if b <= a {
            continue;
        }
        ch.draw_series(std::iter::once(Rectangle::new(
            [(a, y.start), (b, y.end)],
            gait_color(g).mix(0.10).filled(),
        )))?;
        if names {
            ch.draw_series(std::iter::once(
                EmptyElement::at((a, y.end))
                    + Text::new(
                        tr.gait_names[g].clone(),
                        (8, 12),
                        anchored(14.0, gait_color(g), HPos::Left, VPos::Center),
                    ),
            ))?;
        }
    }
    Ok(())
}

/// Largest difference, deg, between two legs' hip angles for the curves to be drawn on
/// top of each other (0.05 deg: under a pixel at every figure's scale).
pub(crate) const COINCIDE_DEG: f64 = 0.05;

/// The pairs of legs `(a, b)`, `a < b`, whose hip angles stay within [`COINCIDE_DEG`] of
/// each other over `[t0, t1]`: curves drawn on top of each other, which a figure says.
pub(crate) fn coinciding_legs(tr: &Trace, t0: f64, t1: f64) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    for a in 0..NUM_LEGS {
        for b in a + 1..NUM_LEGS {
            let mut any = false;
            let close = (0..tr.time.len())
                .filter(|&k| tr.time[k] >= t0 && tr.time[k] <= t1)
                .all(|k| {
                    any = true;
                    (tr.theta_deg[k][a] - tr.theta_deg[k][b]).abs() <= COINCIDE_DEG
                });
            if any && close {
                out.push((a, b));
            }
        }
    }
    out
}

/// `"; LF and RH coincide, RF and LH coincide"` for the pairs, or nothing.
fn coinciding_text(pairs: &[(usize, usize)]) -> String {
    if pairs.is_empty() {
        return String::new();
    }
    let said: Vec<String> = pairs
        .iter()
        .map(|&(a, b)| format!("{} and {}", LEG_NAMES[a], LEG_NAMES[b]))
        .collect();
    format!("; curves coincide: {}", said.join(", "))
}

/// Fig. 9: hip angles in the three steady gaits, one panel each.
pub fn fig09(steady: &[(SteadySpec, Trace)]) -> DrawResult<String> {
    let rows = steady.len().max(1);
    svg((1000, 300 * rows as u32 + 70), |root| {
        let area = frame(
            root,
            "Fig. 9  Hip angles of the four legs in steady walk, trot and gallop",
            "θ from the downward vertical, positive with the foot behind the hip (rises in stance); left legs solid, right legs dashed; switching off",
        )?;
        let panels = area.split_evenly((rows, 1));
        for (k, (spec, tr)) in steady.iter().enumerate() {
            let cap = format!(
                "({}) {} at {} m/s, {} cycles after {} s{}",
                (b'a' + k as u8) as char,
                spec.gait,
                trim(spec.speed),
                trim(crate::runs::STEADY_CYCLES),
                trim(tr.window_start),
                coinciding_text(&coinciding_legs(tr, tr.window_start, tr.window_end))
            );
            let yr = trace_angle_range(tr, tr.window_start, tr.window_end);
            let mut ax = Axes::new(tr.window_start..tr.window_end, yr, TIME, HIP);
            ax.caption = Some(&cap);
            ax.x_labels = 12;
            ax.right = OUTSIDE_LEGEND;
            let mut ch = build(&panels[k], &ax)?;
            hip_lines(&mut ch, tr, tr.window_start, tr.window_end)?;
            leg_key(&panels[k])?;
        }
        Ok(())
    })
}

fn switch_text(tr: &Trace, s: &crate::runs::SwitchMark) -> String {
    format!(
        "{} → {} at t = {:.3} s, v = {:.3} m/s",
        tr.gait_names[s.from], tr.gait_names[s.to], s.time, s.speed
    )
}

/// Figs. 10-13: a speed step; upper panel speeds and the switch, lower panel hip angles.
pub fn fig_step(model: &Model, spec: &StepSpec, tr: &Trace) -> DrawResult<String> {
    let title = format!(
        "Fig. {}  Speed step {} → {} m/s at {} s: {} → {}",
        spec.figure,
        trim(spec.from_speed),
        trim(spec.to_speed),
        trim(spec.at),
        spec.gait,
        spec.expected
    );
    let mut note = String::from(
        "Shaded: gait in force (switching rule on, measured speed). Lower: θ from the downward vertical; left legs solid, right legs dashed.",
    );
    if spec.figure == 13 {
        note.push_str("\nThe paper's caption of Fig. 13 says \"trot to gallop\"; its text (and the physics) say trot to walk: a misprint (docs/MODEL.md section 11, item 6).");
    }
    svg((1220, 820), |root| {
        let area = frame(root, &title, &note)?;
        // The keys beside the charts: inside, a key would cover a curve or a gait's name.
        let (w, _) = area.dim_in_pixel();
        let (area, key_area) = area.split_horizontally(w - KEY_W);
        let (top, bottom) = area.split_vertically(340);
        let (top_key, bottom_key) = key_area.split_vertically(340);
        let mut key = vec![
            (
                Swatch::Line(RGBColor(90, 90, 90), 2, true),
                "commanded Xdot_d".to_string(),
            ),
            (Swatch::Line(BLACK, 2, false), "measured Xdot".to_string()),
        ];
        let (t0, t1) = (tr.window_start, tr.window_end);
        let v_top = 1.25 * spec.from_speed.max(spec.to_speed);
        let yr = 0.0..v_top;
        // The switch is said in the caption, above the chart, where no curve can cross
        // it; in the chart only its line and dot.
        let said: Vec<String> = tr.switches.iter().map(|s| switch_text(tr, s)).collect();
        let caption = if said.is_empty() {
            "speed: measured Xdot and commanded Xdot_d".to_string()
        } else {
            format!("speed; switch (line and dot): {}", said.join("; "))
        };
        let mut ax = Axes::new(t0..t1, yr.clone(), TIME, SPEED);
        ax.caption = Some(&caption);
        let mut ch = build(&top, &ax)?;
        gait_bands(&mut ch, tr, &yr, true)?;
        let idx = window_indices(tr, t0, t1, 2500);
        speed_curves(&mut ch, tr, &idx)?;
        for s in &tr.switches {
            let (up, down) = model
                .gait_index(s.from)
                .map_or((f64::NAN, f64::NAN), |g| model.predicted_switch_speeds(g));
            let predicted = if s.to > s.from { up } else { down };
            line(
                &mut ch,
                &[(t0, predicted), (t1, predicted)],
                gait_color(s.to).stroke_width(1),
                true,
                None,
            )?;
            key.push((
                Swatch::Line(gait_color(s.to), 1, true),
                format!(
                    "predicted switch speed {:.3} m/s (MODEL.md section 8)",
                    predicted
                ),
            ));
            line(
                &mut ch,
                &[(s.time, 0.0), (s.time, v_top)],
                SWITCH.stroke_width(2),
                false,
                None,
            )?;
            ch.draw_series(std::iter::once(Circle::new(
                (s.time, s.speed),
                5,
                SWITCH.filled(),
            )))?;
        }
        key.push((
            Swatch::Line(SWITCH, 2, false),
            "the switch (and a dot at its speed)".to_string(),
        ));
        side_legend(&top_key, 8, 60, &key)?;

        let yr = trace_angle_range(tr, t0, t1);
        let mut ax = Axes::new(t0..t1, yr.clone(), TIME, HIP);
        ax.caption = Some("hip angles θ of the four legs");
        let mut ch = build(&bottom, &ax)?;
        gait_bands(&mut ch, tr, &yr, false)?;
        hip_lines(&mut ch, tr, t0, t1)?;
        for s in &tr.switches {
            line(
                &mut ch,
                &[(s.time, yr.start), (s.time, yr.end)],
                SWITCH.stroke_width(2),
                false,
                None,
            )?;
        }
        let legs: Vec<(Swatch, String)> = LEG_NAMES
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let (c, dashed) = leg_style(i);
                (Swatch::Line(c, 2, dashed), name.to_string())
            })
            .collect();
        side_legend(&bottom_key, 8, 60, &legs)?;
        Ok(())
    })
}

/// A footfall (Hildebrand) diagram of `tr` over `[t0, t1]` s: one row per leg (LF top),
/// stance as filled bars; switches as grey lines; gait bands shaded.
pub fn footfall(
    title: &str,
    tr: &Trace,
    t0: f64,
    t1: f64,
    with_fractions: bool,
) -> DrawResult<String> {
    let names = LEG_NAMES;
    let fmt = move |y: &f64| {
        let r = y.round();
        if (y - r).abs() < 1e-6 && (0.0..NUM_LEGS as f64).contains(&r) {
            names[NUM_LEGS - 1 - r as usize].to_string()
        } else {
            String::new()
        }
    };
    let note = if with_fractions {
        "Bars: stance (foot on the ground); caption: measured stance fraction of each leg over the window (the duty factor β)."
    } else {
        "Bars: stance (foot on the ground); shaded: gait in force; grey line: the switch."
    };
    let fractions = with_fractions.then(|| {
        let parts: Vec<String> = (0..NUM_LEGS)
            .map(|l| format!("{} {:.3}", LEG_NAMES[l], tr.stance_fraction(l, t0, t1)))
            .collect();
        format!("stance fraction: {}", parts.join(", "))
    });
    svg((1000, 360), |root| {
        let area = frame(root, title, note)?;
        let top = if with_fractions { 0.4 } else { 0.0 };
        let yr = -0.6..(NUM_LEGS as f64 - 0.4 + (0.4 - top));
        let mut ax = Axes::new(t0..t1, yr.clone(), TIME, LEG);
        ax.y_fmt = Some(&fmt);
        ax.y_labels = NUM_LEGS + 1;
        ax.x_labels = 16;
        ax.caption = fractions.as_deref();
        let mut ch = build(&area, &ax)?;
        if !with_fractions {
            gait_bands(&mut ch, tr, &yr, true)?;
        }
        for leg in 0..NUM_LEGS {
            let y = (NUM_LEGS - 1 - leg) as f64;
            let bars: Vec<(f64, f64)> = tr.stance[leg]
                .iter()
                .map(|&(a, b)| (a.max(t0), b.min(t1)))
                .filter(|&(a, b)| b > a)
                .collect();
            ch.draw_series(
                bars.into_iter()
                    .map(|(a, b)| Rectangle::new([(a, y - 0.3), (b, y + 0.3)], BAR.filled())),
            )?;
        }
        for s in &tr.switches {
            if s.time >= t0 && s.time <= t1 {
                line(
                    &mut ch,
                    &[(s.time, yr.start), (s.time, yr.end)],
                    SWITCH.stroke_width(2),
                    false,
                    None,
                )?;
            }
        }
        Ok(())
    })
}

/// A published observation's marker: a filled circle if read in the source or derived
/// from it, hollow if only quoted by a third party, with a bar over its range if it has
/// one (`range` in chart coordinates, horizontal or vertical).
fn observation_marker<'a, 'b: 'a>(
    ch: &mut Chart<'a, 'b>,
    at: (f64, f64),
    range: Option<((f64, f64), (f64, f64))>,
    color: RGBColor,
    verified: bool,
) -> DrawResult {
    if let Some((a, b)) = range {
        ch.draw_series(LineSeries::new(vec![a, b], color.stroke_width(2)))?;
    }
    let style = if verified {
        color.filled()
    } else {
        color.stroke_width(2)
    };
    ch.draw_series(std::iter::once(Circle::new(at, 6, style)))?;
    Ok(())
}

/// A legend entry without points: `shape` drawn in the legend only.
fn legend_entry<'a, 'b: 'a, E>(
    ch: &mut Chart<'a, 'b>,
    label: String,
    shape: impl Fn((i32, i32)) -> E + 'a,
) -> DrawResult
where
    E: plotters::element::Drawable<SVGBackend<'b>> + 'a,
    for<'c> &'c E: plotters::element::PointCollection<'c, (i32, i32)>,
{
    ch.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
        .label(label)
        .legend(shape);
    Ok(())
}

const OBSERVED: RGBColor = RGBColor(20, 20, 20);

/// Validation (a): the Froude numbers v^2 / (g h) of the model's four transitions
/// (simulated and predicted) beside the animals', on a log axis.
pub fn validation_froude(
    side: &crate::validation::ModelSide,
    data: &[crate::validation::Observation],
) -> DrawResult<String> {
    use crate::validation::Status;
    let note = format!(
        "Model: Froude number v²/(g Y_d), Y_d = {} m, g = {} m/s²; simulated switches of Figs. 10-13 (measured speed) and docs/MODEL.md section 8.\nAnimals: docs/data/*.csv (filled: read in the source; hollow: quoted by a third party, unverified). Leg length or hip height as each source defines it.",
        trim(side.hip_height),
        trim(side.gravity)
    );
    let rows = ["walk ↔ trot", "trot ↔ gallop"];
    let row_of = |pair: &str| match pair {
        "walk-trot" => Some(1.0),
        "trot-gallop" => Some(0.0),
        _ => None,
    };
    svg((960, 600), |root| {
        let area = frame(
            root,
            "Validation (a)  Froude numbers of the gait transitions: model and animals",
            &note,
        )?;
        let fmt_y = move |y: &f64| {
            let r = y.round();
            if (y - r).abs() < 1e-6 && (0.0..=1.0).contains(&r) {
                rows[1 - r as usize].to_string()
            } else {
                String::new()
            }
        };
        let mut ax = Axes::new(
            0.0..3.6,
            -0.65..1.55,
            "Froude number v²/(g h)",
            "transition",
        );
        ax.y_fmt = Some(&fmt_y);
        ax.y_labels = 3;
        ax.y_area = 110;
        let mut ch = build(&area, &ax)?;
        // Within a row: the model rising, falling, then one line per observation.
        for t in &side.transitions {
            let up = t.from == "walk" || t.to == "gallop";
            let row = if t.from == "walk" || t.to == "walk" {
                1.0
            } else {
                0.0
            };
            let y = row + if up { 0.4 } else { 0.25 };
            let col = if up { gait_color(2) } else { gait_color(0) };
            // The label on the side of the marker with room for it (the axis ends at 3.6).
            let right = t.froude > 1.8;
            let e = EmptyElement::at((t.froude, y))
                + TriangleMarker::new((0, 0), 8, col.filled())
                + Text::new(
                    format!(
                        "{} → {}: {:.3} (closed form {:.3})",
                        t.from, t.to, t.froude, t.froude_predicted
                    ),
                    (if right { -14 } else { 14 }, 0),
                    anchored(
                        TEXT_PX,
                        col,
                        if right { HPos::Right } else { HPos::Left },
                        VPos::Center,
                    ),
                );
            ch.draw_series(std::iter::once(e))?;
            ch.draw_series(std::iter::once(
                EmptyElement::at((t.froude_predicted, y))
                    + Cross::new((0, 0), 6, BLACK.stroke_width(2)),
            ))?;
        }
        let mut slot = [0usize; 2];
        for o in data.iter().filter(|o| o.quantity == "transition_froude") {
            let (Some(row), Some(v)) = (row_of(&o.gait), o.value) else {
                continue;
            };
            let k = &mut slot[row as usize];
            let y = row + 0.05 - 0.18 * *k as f64;
            *k += 1;
            let range = match (o.low, o.high) {
                (Some(a), Some(b)) => Some(((a, y), (b, y))),
                _ => None,
            };
            let verified = o.status != Status::Unverified;
            observation_marker(&mut ch, (v, y), range, OBSERVED, verified)?;
            // Labels to the right of the marker, or to the left of it near the right edge.
            let right = v > 1.8;
            let (x_text, dx, pos) = if right {
                (o.low.unwrap_or(v).min(v), -14, HPos::Right)
            } else {
                (o.high.unwrap_or(v).max(v), 14, HPos::Left)
            };
            ch.draw_series(std::iter::once(
                EmptyElement::at((x_text, y))
                    + Text::new(
                        format!(
                            "{}: {}{}",
                            o.animal,
                            trim(v),
                            if verified { "" } else { " (unverified)" }
                        ),
                        (dx, 0),
                        anchored(TEXT_PX, OBSERVED, pos, VPos::Center),
                    ),
            ))?;
        }
        let (up, down) = (gait_color(2), gait_color(0));
        legend_entry(
            &mut ch,
            "model, speed rising (simulated)".into(),
            move |(x, y)| TriangleMarker::new((x + 13, y), 7, up.filled()),
        )?;
        legend_entry(
            &mut ch,
            "model, speed falling (simulated)".into(),
            move |(x, y)| TriangleMarker::new((x + 13, y), 7, down.filled()),
        )?;
        legend_entry(
            &mut ch,
            "model, closed form (section 8)".into(),
            |(x, y)| Cross::new((x + 13, y), 6, BLACK.stroke_width(2)),
        )?;
        legend_entry(&mut ch, "animals, from the source".into(), |(x, y)| {
            Circle::new((x + 13, y), 6, OBSERVED.filled())
        })?;
        legend_entry(&mut ch, "animals, quoted (unverified)".into(), |(x, y)| {
            Circle::new((x + 13, y), 6, OBSERVED.stroke_width(2))
        })?;
        legend(&mut ch, SeriesLabelPosition::UpperRight)
    })
}

/// Validation (b): eq (1) per gait normalised by its minimum 2 sqrt(K1 K2), against speed,
/// with the crossings and the simulated switches, beside the horses' observed speeds.
pub fn validation_energy(
    model: &Model,
    side: &crate::validation::ModelSide,
    data: &[crate::validation::Observation],
) -> DrawResult<String> {
    let d = data::equal_energy(model, V_MAX, 1200);
    let e_min = d.curves.min_energy;
    let note = format!(
        "{}\nHorses (docs/data/): walk-trot 1.6-2.3 m/s (griffin2004), preferred trot 3.29 ± 0.24 m/s at the least cost (wickler2000), trot-canter 5.0 m/s (wickler2002).",
        params_note(model)
    );
    svg((1240, 620), |root| {
        let area = frame(
            root,
            "Validation (b)  Energy per distance against speed: model and horses",
            &note,
        )?;
        let ax = Axes::new(
            0.0..V_MAX,
            0.9..2.0,
            SPEED,
            "energy per distance / its minimum",
        );
        // The legend beside the chart: inside, it would cover the curves.
        let (w, _) = area.dim_in_pixel();
        let (area, key_area) = area.split_horizontally(w - KEY_W);
        let mut ch = build(&area, &ax)?;
        let mut key: Vec<(Swatch, String)> = Vec::new();
        let mut band = |ch: &mut Chart, lo: f64, hi: f64, col: RGBColor, label: String| {
            key.push((Swatch::Band(col), label));
            ch.draw_series(std::iter::once(Rectangle::new(
                [(lo, 0.9), (hi, 2.0)],
                col.mix(0.18).filled(),
            )))
            .map(|_| ())
        };
        for o in data {
            let (lo, hi) = match (o.low, o.high, o.value) {
                (Some(a), Some(b), _) => (a, b),
                (None, None, Some(v)) => (v - 0.03, v + 0.03),
                _ => continue,
            };
            match o.quantity.as_str() {
                "transition_speed" if o.gait == "walk-trot" => band(
                    &mut ch,
                    lo,
                    hi,
                    gait_color(0),
                    format!("{}: walk-trot transition", o.animal),
                )?,
                "transition_speed" if o.gait == "trot-gallop" => band(
                    &mut ch,
                    lo,
                    hi,
                    gait_color(2),
                    format!("{}: trot-canter transition", o.animal),
                )?,
                "preferred_speed" => band(
                    &mut ch,
                    lo,
                    hi,
                    gait_color(1),
                    format!("{}: preferred trot (least cost)", o.animal),
                )?,
                _ => {}
            }
        }
        for (i, c) in d.curves.curves.iter().enumerate() {
            let pts: Vec<(f64, f64)> = c.points.iter().map(|&(v, e)| (v, e / e_min)).collect();
            line(&mut ch, &pts, gait_color(i).stroke_width(3), false, None)?;
            key.push((
                Swatch::Line(gait_color(i), 3, false),
                format!("model {} (β = {})", c.name, c.beta),
            ));
        }
        for c in &d.crossings {
            ch.draw_series(std::iter::once(
                EmptyElement::at((c.speed, c.energy / e_min))
                    + Rectangle::new([(-5, -5), (5, 5)], BLACK.filled())
                    + Text::new(
                        format!("{:.2}", c.speed),
                        (0, 16),
                        anchored(TEXT_PX, BLACK, HPos::Center, VPos::Center),
                    ),
            ))?;
        }
        let e_sw = d.curves.switch_energy / e_min;
        for t in &side.transitions {
            ch.draw_series(std::iter::once(
                EmptyElement::at((t.speed, e_sw)) + Cross::new((0, 0), 6, BLACK.stroke_width(2)),
            ))?;
        }
        key.push((
            Swatch::Square(BLACK),
            "equal energy of adjacent gaits (crossing)".into(),
        ));
        key.push((
            Swatch::Cross(BLACK),
            "model switch, simulated (at E_sw)".into(),
        ));
        side_legend(&key_area, 8, 30, &key)?;
        Ok(())
    })
}

/// Validation (c, d): duty factor, stride frequency and swing time against speed, measured
/// in steady runs of the model, beside horses.
pub fn validation_timing(
    side: &crate::validation::ModelSide,
    data: &[crate::validation::Observation],
) -> DrawResult<String> {
    use crate::validation::Status;
    let h = side.hip_height;
    let g = side.gravity;
    let note = format!(
        "Model: steady runs (switching off), contacts over 4 s after 2 s. Horses: horses_trot_df2006.csv (duty factor at Froude 0.5, 0.75, 1.0, placed at v = √(Fr g Y_d), Y_d = {} m),\nwickler2002.csv (Arabians, 5.0-6.5 m/s) and standardbred1980.csv (racing trot, 12 m/s; fore and hind). Filled: from the source or derived from it.",
        trim(h)
    );
    let panels: [(&str, &str, Range<f64>); 3] = [
        ("duty_factor", "duty factor", 0.0..1.0),
        ("stride_frequency", "stride frequency (Hz)", 0.0..3.0),
        ("swing_time", "swing time (s)", 0.0..0.6),
    ];
    svg((960, 1000), |root| {
        let area = frame(
            root,
            "Validation (c, d)  Duty factor, stride frequency, swing time: model and horses",
            &note,
        )?;
        let parts = area.split_evenly((3, 1));
        for (k, (quantity, desc, yr)) in panels.iter().enumerate() {
            let mut ax = Axes::new(0.0..V_MAX + 0.5, yr.clone(), SPEED, desc);
            let caption = format!("({}) {}", ["c1", "c2", "d"][k], desc);
            ax.caption = Some(&caption);
            let mut ch = build(&parts[k], &ax)?;
            for gait in 0..3 {
                let pts: Vec<(f64, f64)> = side
                    .timing
                    .iter()
                    .filter(|t| t.gait == gait)
                    .map(|t| {
                        let y = match *quantity {
                            "duty_factor" => t.duty_factor,
                            "stride_frequency" => t.stride_frequency,
                            _ => t.swing_time,
                        };
                        (t.speed, y)
                    })
                    .collect();
                let col = gait_color(gait);
                ch.draw_series(LineSeries::new(pts.clone(), col.stroke_width(2)))?;
                let a = ch.draw_series(pts.iter().map(|&p| {
                    EmptyElement::at(p) + Rectangle::new([(-4, -4), (4, 4)], col.filled())
                }))?;
                if k == 0 {
                    let name = ["walk", "trot", "gallop"][gait];
                    a.label(format!("model {name}")).legend(move |(x, y)| {
                        Rectangle::new([(x + 9, y - 4), (x + 17, y + 4)], col.filled())
                    });
                }
            }
            let mut labelled: Vec<String> = Vec::new();
            for o in data.iter().filter(|o| o.quantity == *quantity) {
                let Some(v) = o.value else { continue };
                let x = match (o.speed, o.froude) {
                    (Some(s), _) => s,
                    (None, Some(fr)) => (fr * g * h).sqrt(),
                    _ => continue,
                };
                let col = match o.gait.as_str() {
                    "walk" => gait_color(0),
                    "trot" => gait_color(1),
                    _ => gait_color(2),
                };
                observation_marker(&mut ch, (x, v), None, col, o.status != Status::Unverified)?;
                // One label per data file (and limb) and panel: the file's name.
                let stem = o
                    .file
                    .trim_start_matches("docs/data/")
                    .trim_end_matches(".csv");
                let limb = ["fore", "hind"]
                    .into_iter()
                    .find(|l| o.animal.ends_with(l))
                    .map_or(String::new(), |l| format!(" {l}"));
                let label = format!("{stem}{limb}");
                if !labelled.contains(&label) {
                    ch.draw_series(std::iter::once(
                        EmptyElement::at((x, v))
                            + Text::new(
                                label.clone(),
                                (-10, 0),
                                anchored(TEXT_PX, OBSERVED, HPos::Right, VPos::Center),
                            ),
                    ))?;
                    labelled.push(label);
                }
            }
            if k == 0 {
                legend_entry(&mut ch, "horses (gait colour)".into(), |(x, y)| {
                    Circle::new((x + 13, y), 6, OBSERVED.filled())
                })?;
                legend(&mut ch, SeriesLabelPosition::UpperRight)?;
            }
        }
        Ok(())
    })
}

/// The series of a run's energy figure: time (s), eq (1) at the speed the rule read, and
/// the measured energy per distance since the start (muscle at theta + basal), J/m.
pub(crate) struct EnergySeries<'a> {
    pub time: &'a [f64],
    pub model: &'a [f64],
    pub measured: &'a [f64],
    pub min_energy: f64,
    pub switch_energy: f64,
}

/// The speed panel of a run: gait bands with names, commanded and measured speed, each
/// switch marked (a grey line, a dot at the speed the rule read, its number; the words in
/// the figure's note, [`run_note`]).
fn run_speed_panel(area: &Area, tr: &Trace, t0: f64, t1: f64, caption: &str) -> DrawResult {
    let idx = window_indices(tr, t0, t1, 3000);
    let v_top = idx
        .iter()
        .flat_map(|&k| [tr.speed[k], tr.command[k]])
        .filter(|v| v.is_finite())
        .fold(1.0_f64, f64::max)
        * 1.2;
    let yr = 0.0..v_top;
    let mut ax = Axes::new(t0..t1, yr.clone(), TIME, SPEED);
    ax.caption = Some(caption);
    ax.right = OUTSIDE_LEGEND;
    let mut ch = build(area, &ax)?;
    gait_bands(&mut ch, tr, &yr, true)?;
    speed_curves(&mut ch, tr, &idx)?;
    for (k, s) in tr.switches.iter().enumerate() {
        if s.time < t0 || s.time > t1 {
            continue;
        }
        line(
            &mut ch,
            &[(s.time, 0.0), (s.time, v_top)],
            SWITCH.stroke_width(2),
            false,
            None,
        )?;
        // The dot, and the switch's number at the foot of its line (where the speed, above
        // 1.5 m/s at every switch of the ladder, leaves room); the words are in the note.
        let e = EmptyElement::at((s.time, s.speed)) + Circle::new((0, 0), 5, SWITCH.filled());
        ch.draw_series(std::iter::once(e))?;
        let e = EmptyElement::at((s.time, 0.0))
            + Text::new(
                format!("{}", k + 1),
                (-5, -11),
                anchored(TEXT_PX, SWITCH, HPos::Right, VPos::Center),
            );
        ch.draw_series(std::iter::once(e))?;
    }
    legend(&mut ch, SeriesLabelPosition::LowerMiddle)
}

/// The hip-angle panel of a run, switches as grey lines.
fn run_hip_panel(area: &Area, tr: &Trace, t0: f64, t1: f64, caption: &str) -> DrawResult {
    let yr = trace_angle_range(tr, t0, t1);
    let mut ax = Axes::new(t0..t1, yr.clone(), TIME, HIP);
    ax.caption = Some(caption);
    ax.right = OUTSIDE_LEGEND;
    let mut ch = build(area, &ax)?;
    gait_bands(&mut ch, tr, &yr, false)?;
    hip_lines(&mut ch, tr, t0, t1)?;
    for s in tr.switches.iter().filter(|s| s.time >= t0 && s.time <= t1) {
        line(
            &mut ch,
            &[(s.time, yr.start), (s.time, yr.end)],
            SWITCH.stroke_width(2),
            false,
            None,
        )?;
    }
    leg_key(area)
}

/// The footfall panel of a run: stance bars per leg (LF top), gait bands, switches.
fn run_footfall_panel(area: &Area, tr: &Trace, t0: f64, t1: f64, caption: &str) -> DrawResult {
    let names = LEG_NAMES;
    let fmt = move |y: &f64| {
        let r = y.round();
        if (y - r).abs() < 1e-6 && (0.0..NUM_LEGS as f64).contains(&r) {
            names[NUM_LEGS - 1 - r as usize].to_string()
        } else {
            String::new()
        }
    };
    let yr = -0.6..(NUM_LEGS as f64 - 0.4);
    let mut ax = Axes::new(t0..t1, yr.clone(), TIME, LEG);
    ax.y_fmt = Some(&fmt);
    ax.y_labels = NUM_LEGS + 1;
    ax.caption = Some(caption);
    ax.right = OUTSIDE_LEGEND;
    let mut ch = build(area, &ax)?;
    gait_bands(&mut ch, tr, &yr, false)?;
    for leg in 0..NUM_LEGS {
        let y = (NUM_LEGS - 1 - leg) as f64;
        let bars: Vec<(f64, f64)> = tr.stance[leg]
            .iter()
            .map(|&(a, b)| (a.max(t0), b.min(t1)))
            .filter(|&(a, b)| b > a)
            .collect();
        ch.draw_series(
            bars.into_iter()
                .map(|(a, b)| Rectangle::new([(a, y - 0.3), (b, y + 0.3)], BAR.filled())),
        )?;
    }
    for s in tr.switches.iter().filter(|s| s.time >= t0 && s.time <= t1) {
        line(
            &mut ch,
            &[(s.time, yr.start), (s.time, yr.end)],
            SWITCH.stroke_width(2),
            false,
            None,
        )?;
    }
    Ok(())
}

const RUN_NOTE: &str = "Shaded: gait in force. Grey line and dot: a gait switch (the speed the rule read). θ from the downward vertical, positive with the foot behind the hip; left legs solid, right legs dashed.";

/// The note of a run's figure with its switches in `[t0, t1]` listed by number: `1:
/// walk → trot at t = 6.547 s, v = 1.863 m/s (predicted 1.863); ...`.
fn run_note(tr: &Trace, predicted: &[f64], t0: f64, t1: f64) -> String {
    let listed: Vec<String> = tr
        .switches
        .iter()
        .enumerate()
        .filter(|(_, s)| s.time >= t0 && s.time <= t1)
        .map(|(k, s)| {
            let p = predicted.get(k).copied().unwrap_or(f64::NAN);
            if p.is_finite() {
                format!("{}: {} (predicted {p:.3})", k + 1, switch_text(tr, s))
            } else {
                format!("{}: {}", k + 1, switch_text(tr, s))
            }
        })
        .collect();
    if listed.is_empty() {
        RUN_NOTE.to_string()
    } else {
        format!(
            "Switches (numbered at the foot of their lines): {}.\n{RUN_NOTE}",
            listed.join("; ")
        )
    }
}

/// A run's speed: commanded and measured, gait bands, switches with their predictions.
pub(crate) fn run_speed(title: &str, tr: &Trace, predicted: &[f64]) -> DrawResult<String> {
    let note = run_note(tr, predicted, tr.window_start, tr.window_end);
    svg((1000, 500), |root| {
        let area = frame(root, title, &note)?;
        run_speed_panel(
            &area,
            tr,
            tr.window_start,
            tr.window_end,
            "speed: measured Xdot and commanded Xdot_d",
        )
    })
}

/// A run's hip angles, all four legs.
pub(crate) fn run_hips(title: &str, tr: &Trace) -> DrawResult<String> {
    svg((1000, 460), |root| {
        let area = frame(root, title, RUN_NOTE)?;
        run_hip_panel(
            &area,
            tr,
            tr.window_start,
            tr.window_end,
            "hip angles θ of the four legs",
        )
    })
}

/// A run's footfall diagram.
pub(crate) fn run_footfall(title: &str, tr: &Trace) -> DrawResult<String> {
    svg((1000, 360), |root| {
        let area = frame(root, title, RUN_NOTE)?;
        run_footfall_panel(
            &area,
            tr,
            tr.window_start,
            tr.window_end,
            "stance (foot on the ground) of each leg",
        )
    })
}

/// A run's energies per distance: eq (1) at the speed the rule read, and the measured
/// energy since the start; the least energy and the threshold E_sw.
pub(crate) fn run_energy(title: &str, tr: &Trace, e: &EnergySeries) -> DrawResult<String> {
    let note = "Eq (1): the model's energy per distance at the speed the switching rule read, in the gait in force; it crosses E_sw where the rule switches.\nMeasured: muscle energy at the leg angle rate θ plus the basal term (eq 14) since t = 0, per distance travelled.";
    svg((1000, 500), |root| {
        let area = frame(root, title, note)?;
        let lo = if e.min_energy.is_finite() {
            0.8 * e.min_energy
        } else {
            0.0
        };
        let top = e
            .measured
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(e.switch_energy.max(lo), f64::max);
        let hi = if top.is_finite() && top > lo {
            (1.25 * top).min(3.0 * lo.max(1.0))
        } else {
            lo + 1.0
        };
        let yr = lo..hi;
        let mut ax = Axes::new(tr.window_start..tr.window_end, yr.clone(), TIME, ENERGY);
        ax.caption = Some("energy per distance");
        let mut ch = build(&area, &ax)?;
        gait_bands(&mut ch, tr, &yr, true)?;
        let stride = e.time.len().div_ceil(3000).max(1);
        let pts = |v: &[f64]| -> Vec<(f64, f64)> {
            e.time
                .iter()
                .zip(v)
                .step_by(stride)
                .map(|(&t, &y)| (t, y))
                .collect()
        };
        line(
            &mut ch,
            &pts(e.model),
            RGBColor(90, 90, 90).stroke_width(2),
            false,
            Some("eq (1) at the speed the rule read".into()),
        )?;
        line(
            &mut ch,
            &pts(e.measured),
            BLACK.stroke_width(2),
            false,
            Some("measured since t = 0 (muscle θ + basal)".into()),
        )?;
        for (v, what) in [
            (e.min_energy, "least energy 2√(K1K2)"),
            (e.switch_energy, "threshold E_sw"),
        ] {
            if v.is_finite() {
                line(
                    &mut ch,
                    &[(tr.window_start, v), (tr.window_end, v)],
                    BLACK.stroke_width(1),
                    true,
                    Some(format!("{what} = {v:.0} J/m")),
                )?;
            }
        }
        for s in &tr.switches {
            line(
                &mut ch,
                &[(s.time, lo), (s.time, hi)],
                SWITCH.stroke_width(2),
                false,
                None,
            )?;
        }
        legend(&mut ch, SeriesLabelPosition::UpperRight)
    })
}

/// One switch of a long run, zoomed to `[t0, t1]`: speed, hip angles, footfalls.
pub(crate) fn run_switch(
    title: &str,
    tr: &Trace,
    predicted: &[f64],
    t0: f64,
    t1: f64,
) -> DrawResult<String> {
    let note = run_note(tr, predicted, t0, t1);
    svg((1000, 1000), |root| {
        let area = frame(root, title, &note)?;
        let (top, rest) = area.split_vertically(360);
        let (mid, bottom) = rest.split_vertically(340);
        run_speed_panel(&top, tr, t0, t1, "speed")?;
        run_hip_panel(&mid, tr, t0, t1, "hip angles θ")?;
        run_footfall_panel(&bottom, tr, t0, t1, "stance of each leg")
    })
}
