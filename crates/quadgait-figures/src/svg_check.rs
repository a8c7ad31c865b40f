//! Reading back the SVG this crate writes: the elements plotters emits (text, polylines,
//! circles, rectangles), so that a figure can be checked for what a reader would see (text
//! sizes, tick labels, text inside the canvas, a legend box over data) and so that the
//! renderer can put each legend where no data lies.
//!
//! Only the forms plotters' SVG backend writes are understood: one element per tag,
//! attributes in double quotes, text content on the line after its `<text>` tag.

/// One element of a plotters SVG, in document order.
#[derive(Clone, Debug, PartialEq)]
pub struct Element {
    /// Tag name: `text`, `polyline`, `circle`, `rect`, `line`, `path`, `polygon`.
    pub tag: String,
    /// Attributes, as written.
    pub attrs: Vec<(String, String)>,
    /// A text element's content (XML entities left as written).
    pub text: String,
}

impl Element {
    /// The value of attribute `name`.
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }

    /// Attribute `name` as a number.
    pub fn num(&self, name: &str) -> Option<f64> {
        self.attr(name).and_then(|v| v.trim().parse().ok())
    }

    /// The points of a polyline or polygon.
    pub fn points(&self) -> Vec<(f64, f64)> {
        self.attr("points")
            .unwrap_or("")
            .split_whitespace()
            .filter_map(|p| {
                let (x, y) = p.split_once(',')?;
                Some((x.parse().ok()?, y.parse().ok()?))
            })
            .collect()
    }

    /// Opacity (1 when not written).
    pub fn opacity(&self) -> f64 {
        self.num("opacity").unwrap_or(1.0)
    }
}

/// The elements of `svg`, in order (the `<svg>` element itself left out).
pub fn elements(svg: &str) -> Vec<Element> {
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(start) = rest.find('<') {
        rest = &rest[start + 1..];
        let Some(end) = rest.find('>') else { break };
        let tag_text = &rest[..end];
        rest = &rest[end + 1..];
        if tag_text.starts_with('/') || tag_text.starts_with('?') || tag_text.starts_with('!') {
            continue;
        }
        let mut parts = tag_text.splitn(2, char::is_whitespace);
        let tag = parts.next().unwrap_or("").trim_end_matches('/').to_string();
        if tag == "svg" || tag.is_empty() {
            continue;
        }
        let attrs = parse_attrs(parts.next().unwrap_or(""));
        let text = if tag == "text" {
            rest.split("</text>")
                .next()
                .unwrap_or("")
                .trim()
                .to_string()
        } else {
            String::new()
        };
        out.push(Element { tag, attrs, text });
    }
    out
}

fn parse_attrs(s: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut rest = s;
    while let Some(eq) = rest.find("=\"") {
        let key = rest[..eq].trim().to_string();
        let after = &rest[eq + 2..];
        let Some(close) = after.find('"') else { break };
        out.push((key, after[..close].to_string()));
        rest = &after[close + 1..];
    }
    out
}

/// The canvas size written on the `<svg>` element, px.
pub fn canvas(svg: &str) -> (f64, f64) {
    let head = svg.split('>').next().unwrap_or("");
    let attrs = parse_attrs(head.trim_start_matches("<svg"));
    let get = |k: &str| {
        attrs
            .iter()
            .find(|(n, _)| n == k)
            .and_then(|(_, v)| v.parse().ok())
            .unwrap_or(0.0)
    };
    (get("width"), get("height"))
}

/// An axis-aligned box, px: `(x0, y0, x1, y1)` with `x0 <= x1`, `y0 <= y1`.
pub type Box2 = (f64, f64, f64, f64);

/// The opacity plotters writes for the background of the legends this crate draws
/// inside a chart (`WHITE.mix(0.88)`): how a legend box is told from other rectangles.
pub const LEGEND_OPACITY: &str = "0.88";

/// The box of a `rect` element.
pub fn rect_box(e: &Element) -> Option<Box2> {
    let (x, y) = (e.num("x")?, e.num("y")?);
    let (w, h) = (e.num("width")?, e.num("height")?);
    Some((x, y, x + w, y + h))
}

/// Whether `e` is the background of a legend drawn inside a chart.
pub fn is_legend_box(e: &Element) -> bool {
    e.tag == "rect" && e.attr("opacity") == Some(LEGEND_OPACITY)
}

/// Width of an average character, em, for estimating a text's extent (DejaVu Sans
/// averages about 0.55 em over this crate's texts; 0.6 errs on the wide side).
pub const CHAR_EM: f64 = 0.6;

/// The estimated box of a text element, px: `CHAR_EM` em per character from its anchor
/// (`text-anchor` start, middle or end), one font size tall above the baseline (below
/// it for `dy="0.76em"`, plotters' top-aligned text; centred for `dy="0.5ex"`).
pub fn text_box(e: &Element) -> Option<Box2> {
    let (x, y, size) = (e.num("x")?, e.num("y")?, font_px(e)?);
    let chars = decoded_len(&e.text) as f64;
    let w = CHAR_EM * size * chars;
    let x0 = match e.attr("text-anchor") {
        Some("middle") => x - w / 2.0,
        Some("end") => x - w,
        _ => x,
    };
    let (y0, y1) = match e.attr("dy") {
        Some("0.76em") => (y, y + size),
        Some("0.5ex") => (y - size / 2.0, y + size / 2.0),
        Some("-0.5ex") => (y - size, y),
        _ => (y - size, y),
    };
    // An axis title turned upright (`transform="rotate(270, x, y)"`): the box turned about
    // the anchor.
    if e.attr("transform")
        .is_some_and(|t| t.starts_with("rotate(270") || t.starts_with("rotate(-90"))
    {
        let (a0, a1) = (x0 - x, x0 + w - x);
        return Some((x + (y0 - y), y - a1, x + (y1 - y), y - a0));
    }
    Some((x0, y0, x0 + w, y1))
}

/// Characters of `s` with XML entities (`&gt;`, `&amp;`, ...) counted as one.
pub fn decoded_len(s: &str) -> usize {
    let mut n = 0;
    let mut in_entity = false;
    for c in s.chars() {
        match c {
            '&' => {
                in_entity = true;
                n += 1;
            }
            ';' if in_entity => in_entity = false,
            _ if in_entity => {}
            _ => n += 1,
        }
    }
    n
}

/// Sample points of the data an element draws, px: a polyline's points and its segments
/// every 2 px; a circle's centre; a filled rectangle of opacity at least 0.5 (a bar, not a
/// shaded band), its corners, centre and edges every 4 px; a text's estimated box
/// ([`text_box`]), its corners and centre; a slanted `line` (a stroke of a cross marker),
/// its ends and middle. Grid lines (upright or level `line`s) and shading give none.
pub fn data_points(e: &Element) -> Vec<(f64, f64)> {
    match e.tag.as_str() {
        "line" => match (e.num("x1"), e.num("y1"), e.num("x2"), e.num("y2")) {
            (Some(x1), Some(y1), Some(x2), Some(y2)) if x1 != x2 && y1 != y2 => {
                vec![(x1, y1), ((x1 + x2) / 2.0, (y1 + y2) / 2.0), (x2, y2)]
            }
            _ => Vec::new(),
        },
        "text" => match text_box(e) {
            Some((x0, y0, x1, y1)) => {
                let mut out = vec![((x0 + x1) / 2.0, (y0 + y1) / 2.0)];
                let n = ((x1 - x0) / 6.0).ceil().max(1.0) as usize;
                for k in 0..=n {
                    let x = x0 + (x1 - x0) * k as f64 / n as f64;
                    out.extend([(x, y0), (x, y1)]);
                }
                out
            }
            None => Vec::new(),
        },
        "polyline" => {
            let p = e.points();
            let mut out = Vec::new();
            for w in p.windows(2) {
                let (a, b) = (w[0], w[1]);
                let n = (((b.0 - a.0).hypot(b.1 - a.1)) / 2.0).ceil().max(1.0) as usize;
                for k in 0..n {
                    let t = k as f64 / n as f64;
                    out.push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
                }
            }
            out.extend(p.last().copied());
            out
        }
        "circle" => match (e.num("cx"), e.num("cy")) {
            (Some(x), Some(y)) => vec![(x, y)],
            _ => Vec::new(),
        },
        "rect" if e.opacity() >= 0.5 && e.attr("fill").is_some_and(|f| f != "none") => {
            let Some((x0, y0, x1, y1)) = rect_box(e) else {
                return Vec::new();
            };
            let mut out = vec![((x0 + x1) / 2.0, (y0 + y1) / 2.0)];
            let nx = ((x1 - x0) / 4.0).ceil().max(1.0) as usize;
            let ny = ((y1 - y0) / 4.0).ceil().max(1.0) as usize;
            for k in 0..=nx {
                let x = x0 + (x1 - x0) * k as f64 / nx as f64;
                out.extend([(x, y0), (x, y1)]);
            }
            for k in 0..=ny {
                let y = y0 + (y1 - y0) * k as f64 / ny as f64;
                out.extend([(x0, y), (x1, y)]);
            }
            out
        }
        _ => Vec::new(),
    }
}

/// Whether `p` lies inside `b` grown by `pad` px on every side.
pub fn inside(p: (f64, f64), b: Box2, pad: f64) -> bool {
    p.0 >= b.0 - pad && p.0 <= b.2 + pad && p.1 >= b.1 - pad && p.1 <= b.3 + pad
}

/// The data points drawn before element `upto` (exclusive) inside `area`, excluding the
/// white page background.
pub fn data_before(elems: &[Element], upto: usize, area: Box2) -> Vec<(f64, f64)> {
    elems[..upto.min(elems.len())]
        .iter()
        .filter(|e| !(e.tag == "rect" && e.attr("fill") == Some("#FFFFFF")))
        .flat_map(data_points)
        .filter(|&p| inside(p, area, -1.5))
        .collect()
}

/// Font size of a text element, px as written.
pub fn font_px(e: &Element) -> Option<f64> {
    e.num("font-size")
}

/// Every text of `svg` in order, joined by spaces: a legend entry wrapped over lines
/// (one text element each) reads as written.
pub fn words(svg: &str) -> String {
    elements(svg)
        .into_iter()
        .filter(|e| e.tag == "text")
        .map(|e| e.text)
        .collect::<Vec<_>>()
        .join(" ")
}
