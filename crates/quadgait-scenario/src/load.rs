//! Reading TOML and JSON documents into the project's serde types: the one loader of
//! scenarios, sweeps and the Python package. A problem comes back as a [`Located`]: the
//! [`KeyPath`] it is about, the line and column in the text when there is one, and a
//! one-line message.

use crate::error::{one_line, Located};
use serde::de::DeserializeOwned;
use std::fmt;
use std::path::Path;

/// A dotted key path into a document: `body.mass`, `gaits[1].beta`, `speed.steps[0].time`;
/// empty for the whole document. The one key-path type of scenarios, sweeps and Python.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct KeyPath(String);

/// One segment of a [`KeyPath`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Segment<'a> {
    /// A table key.
    Key(&'a str),
    /// An array element.
    Index(usize),
}

impl KeyPath {
    /// The path written as text (`gaits[1].beta`); `""` or `"."` is the whole document.
    pub fn new(path: impl Into<String>) -> Self {
        let s = path.into();
        if s == "." {
            Self(String::new())
        } else {
            Self(s)
        }
    }

    /// The path of a deserialization error.
    pub fn of(path: &serde_path_to_error::Path) -> Self {
        Self::new(path.to_string())
    }

    /// The path under `prefix` (`initial` + `speed` = `initial.speed`).
    pub fn under(&self, prefix: &str) -> Self {
        match (prefix.is_empty(), self.0.is_empty()) {
            (true, _) => self.clone(),
            (false, true) => Self(prefix.to_string()),
            (false, false) => Self(format!("{prefix}.{}", self.0)),
        }
    }

    /// The path as text.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// `true` for the whole document.
    pub fn is_root(&self) -> bool {
        self.0.is_empty()
    }

    /// The segments: `gaits[1].beta` is `gaits`, 1, `beta`.
    pub fn segments(&self) -> Vec<Segment<'_>> {
        let mut out = Vec::new();
        for part in self.parts() {
            push_segments(part, &mut out);
        }
        out
    }

    /// The dot-separated parts: `gaits[1].beta` is `gaits[1]`, `beta`.
    fn parts(&self) -> Vec<&str> {
        self.0.split('.').filter(|p| !p.is_empty()).collect()
    }

    /// The 1-based (line, column) of this key in TOML `text`, or of the nearest enclosing
    /// key that is present (when the value itself is a default); `None` if the text does
    /// not parse or holds no part of the path.
    ///
    /// A table may hold the rest of the path as one quoted key: a sweep's grid key
    /// `grid.body.mass` is the line `"body.mass" = [...]` of `[grid]`.
    pub fn locate_in_toml(&self, text: &str) -> Option<(usize, usize)> {
        let root = toml::de::DeTable::parse(text).ok()?;
        let root = toml::de::DeValue::Table(root.into_inner());
        let mut cur = &root;
        let mut span = None;
        let parts = self.parts();
        'parts: for (n, part) in parts.iter().enumerate() {
            if n + 1 < parts.len() || part.contains('[') {
                if let Some(v) = cur.get(parts[n..].join(".").as_str()) {
                    span = Some(v.span());
                    break;
                }
            }
            let mut segs = Vec::new();
            push_segments(part, &mut segs);
            for seg in segs {
                let next = match seg {
                    Segment::Key(k) => cur.get(k),
                    Segment::Index(i) => cur.get(i),
                };
                match next {
                    Some(v) => {
                        span = Some(v.span());
                        cur = v.get_ref();
                    }
                    None => break 'parts,
                }
            }
        }
        span.map(|s| line_col(text, s.start))
    }
}

/// Appends the segments of one dot-separated part (`gaits`, `hip_offset[2]`) to `out`.
fn push_segments<'a>(part: &'a str, out: &mut Vec<Segment<'a>>) {
    let Some(i) = part.find('[') else {
        out.push(Segment::Key(part));
        return;
    };
    out.push(Segment::Key(&part[..i]));
    let mut rest = &part[i..];
    while let Some(stripped) = rest.strip_prefix('[') {
        let Some(end) = stripped.find(']') else { break };
        if let Ok(n) = stripped[..end].parse() {
            out.push(Segment::Index(n));
        }
        rest = &stripped[end + 1..];
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl From<&str> for KeyPath {
    fn from(s: &str) -> Self {
        Self::new(s)
    }
}

impl From<String> for KeyPath {
    fn from(s: String) -> Self {
        Self::new(s)
    }
}

/// The format of a document, from its file name: JSON if it ends in `.json`, else TOML.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// TOML.
    Toml,
    /// JSON.
    Json,
}

impl Format {
    /// JSON for a `.json` file (any case), else TOML.
    pub fn of(path: &Path) -> Self {
        if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"))
        {
            Self::Json
        } else {
            Self::Toml
        }
    }
}

/// 1-based (line, column in characters) of byte `offset` in `text`.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// A problem at `key`: the message is prefixed with the key unless it is the whole
/// document.
/// TOML's "duplicate key" does not say which: the key is the text at the error's span
/// (`duration = ...` or a table header `[speed]`), named in quotes.
fn name_the_key(message: &str, text: &str, span: Option<std::ops::Range<usize>>) -> String {
    let one = one_line(message);
    if !one.starts_with("duplicate key") {
        return one;
    }
    let Some(span) = span else {
        return one;
    };
    let rest = text.get(span.start..).unwrap_or("");
    let key: String = rest
        .trim_start_matches(['[', ' '])
        .chars()
        .take_while(|c| c.is_alphanumeric() || matches!(c, '_' | '-' | '.' | '"'))
        .take(80)
        .collect();
    if key.is_empty() {
        one
    } else {
        format!(
            "duplicate key `{}`: each key may appear once",
            key.trim_matches('"')
        )
    }
}

fn located(key: KeyPath, message: &str, at: Option<(usize, usize)>) -> Located {
    let message = one_line(message);
    let message = crate::error::with_field_suggestion(&message).unwrap_or(message);
    let plain = crate::error::plain_type_words(&message);
    let wrong_type = plain.is_some();
    let message = match (plain, key.is_root()) {
        (Some(p), true) => format!("the document {p}"),
        (Some(p), false) => format!("{key} {p}"),
        (None, true) => message,
        (None, false) => format!("{key}: {message}"),
    };
    Located {
        file: None,
        line: at.map(|a| a.0),
        column: at.map(|a| a.1),
        key,
        message,
        wrong_type,
    }
}

/// Deserializes `T` from TOML `text`; errors name the key path, line and column.
pub fn from_toml_str<T: DeserializeOwned>(text: &str) -> Result<T, Located> {
    let at = |span: Option<std::ops::Range<usize>>| span.map(|s| line_col(text, s.start));
    let de = toml::de::Deserializer::parse(text).map_err(|e| {
        let message = name_the_key(e.message(), text, e.span());
        located(KeyPath::default(), &message, at(e.span()))
    })?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let inner = e.inner();
        located(KeyPath::of(e.path()), inner.message(), at(inner.span()))
    })
}

/// Deserializes `T` from JSON `text`; errors name the key path, line and column.
pub fn from_json_str<T: DeserializeOwned>(text: &str) -> Result<T, Located> {
    let mut de = serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let inner = e.inner();
        // serde_json appends " at line L column C" to its messages; the location goes in
        // front instead.
        let raw = inner.to_string();
        let raw = raw.rfind(" at line ").map_or(raw.as_str(), |i| &raw[..i]);
        let mut l = located(KeyPath::of(e.path()), raw, None);
        l.line = (inner.line() > 0).then_some(inner.line());
        l.column = (inner.column() > 0).then_some(inner.column());
        l
    })
}

/// Deserializes `T` from a parsed TOML value (the Python package's dicts arrive this way:
/// TOML floats carry NaN and infinities through to the validation); errors name the key
/// path under `prefix` and have no line.
pub fn from_toml_value<T: DeserializeOwned>(
    value: toml::Value,
    prefix: &str,
) -> Result<T, Located> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        located(
            KeyPath::of(e.path()).under(prefix),
            e.inner().message(),
            None,
        )
    })
}

/// Deserializes `T` from `text` in `format`.
pub fn from_str<T: DeserializeOwned>(text: &str, format: Format) -> Result<T, Located> {
    match format {
        Format::Toml => from_toml_str(text),
        Format::Json => from_json_str(text),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_duplicate_key_is_named_with_its_line() {
        let e =
            from_toml_str::<toml::Value>("a = 1\nduration = 1.0\nduration = 2.0\n").unwrap_err();
        assert_eq!((e.line, e.column), (Some(3), Some(1)));
        assert_eq!(
            e.message,
            "duplicate key `duration`: each key may appear once"
        );
        let e = from_toml_str::<toml::Value>("[speed]\nv = 1\n[speed]\nv = 2\n").unwrap_err();
        assert_eq!(e.line, Some(3));
        assert!(
            e.message.starts_with("duplicate key `speed`"),
            "{}",
            e.message
        );
        // Other grammar errors keep their own words.
        let e = from_toml_str::<toml::Value>("a = \n").unwrap_err();
        assert!(!e.message.contains("duplicate"), "{}", e.message);
    }

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Doc {
        a: f64,
        list: Vec<Item>,
    }

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Item {
        x: f64,
    }

    #[test]
    fn paths_split_join_and_locate() {
        let k = KeyPath::new("gaits[1].beta");
        assert_eq!(
            k.segments(),
            [
                Segment::Key("gaits"),
                Segment::Index(1),
                Segment::Key("beta")
            ]
        );
        assert!(KeyPath::new(".").is_root());
        // Nested indices, and both conversions from text.
        assert_eq!(
            KeyPath::from("grid[2][10].x").segments(),
            [
                Segment::Key("grid"),
                Segment::Index(2),
                Segment::Index(10),
                Segment::Key("x")
            ]
        );
        assert_eq!(
            KeyPath::from(String::from("body.mass")).as_str(),
            "body.mass"
        );
        assert_eq!(
            KeyPath::from("speed.steps[1].time").to_string(),
            "speed.steps[1].time"
        );
        assert!(KeyPath::from(".").is_root());
        assert_eq!(
            KeyPath::new("speed").under("initial").as_str(),
            "initial.speed"
        );
        assert_eq!(KeyPath::default().under("initial").as_str(), "initial");
        let text = "a = 1.0\n\n[[list]]\nx = 2.0\n[[list]]\n  x = 3.0\n";
        // The value's place (line 6, column 7 of `  x = 3.0`).
        assert_eq!(KeyPath::new("list[1].x").locate_in_toml(text), Some((6, 7)));
        // A missing key is located at the nearest enclosing one that is present.
        assert_eq!(KeyPath::new("list[1].y").locate_in_toml(text), Some((5, 1)));
        assert_eq!(KeyPath::new("nothing").locate_in_toml(text), None);
        // A quoted key that holds the rest of the path (a sweep's grid keys); a dotted
        // key of TOML is nested tables, found part by part.
        let grid = "[grid]\n\"body.mass\" = [1.0]\n\"gaits[1].beta\" = [0.5]\nbody.inertia = 2\n";
        assert_eq!(
            KeyPath::new("grid.body.mass").locate_in_toml(grid),
            Some((2, 15))
        );
        assert_eq!(
            KeyPath::new("grid.gaits[1].beta").locate_in_toml(grid),
            Some((3, 19))
        );
        assert_eq!(
            KeyPath::new("grid.body.inertia").locate_in_toml(grid),
            Some((4, 16))
        );
        assert_eq!(
            KeyPath::new("grid.other").locate_in_toml(grid),
            Some((1, 1))
        );
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
    }

    #[test]
    fn a_misspelt_key_gets_the_closest_name_and_no_wild_guess() {
        let text = "[body]\nmas = 400.0\n";
        let e = from_toml_str::<quadgait_core::Params>(text).unwrap_err();
        assert_eq!((e.key.as_str(), e.line), ("body.mas", Some(2)));
        assert!(
            e.message.starts_with("body.mas: unknown field `mas`"),
            "{e}"
        );
        assert!(e.message.ends_with("; did you mean mass?"), "{e}");
        // Nothing close: serde's list alone.
        let e = from_toml_str::<quadgait_core::Params>("[body]\nzzzzzz = 1.0\n").unwrap_err();
        assert!(!e.message.contains("did you mean"), "{e}");
        assert_eq!(
            crate::error::suggestion("bdy", ["dt", "body", "control"]),
            Some("body")
        );
        assert_eq!(crate::error::suggestion("zzz", ["dt", "body"]), None);
    }

    #[test]
    fn toml_json_and_value_errors_name_the_key_and_place() {
        let e = from_toml_str::<Doc>("a = 1.0\nlist = [{ x = 1.0 }, { y = 2.0 }]\n").unwrap_err();
        assert_eq!(e.key.as_str(), "list[1].y");
        assert_eq!(e.line, Some(2));
        assert!(e.message.starts_with("list[1].y: unknown field `y`"), "{e}");
        let e = from_toml_str::<Doc>("a = \n").unwrap_err();
        assert!(e.key.is_root() && e.line == Some(1), "{e:?}");
        let e = from_json_str::<Doc>("{\"a\": 1.0,\n \"list\": [{\"x\": \"no\"}]}").unwrap_err();
        assert_eq!((e.key.as_str(), e.line), ("list[0].x", Some(2)));
        assert!(!e.message.contains(" at line "), "{e}");
        let v: toml::Value = toml::from_str("a = 1.0\nlist = [{ x = true }]\n").unwrap();
        let e = from_toml_value::<Doc>(v, "base").unwrap_err();
        assert_eq!((e.key.as_str(), e.line), ("base.list[0].x", None));
        assert_eq!(e.message, "base.list[0].x must be a number, got true");
        assert!(e.wrong_type);
        assert_eq!(Format::of(Path::new("a.JSON")), Format::Json);
        assert_eq!(Format::of(Path::new("a.toml")), Format::Toml);
    }
}
