//! The one error type of this crate. Every message is one line and names the key (or file)
//! and the offending value.

use crate::load::KeyPath;
use std::fmt;
use std::path::PathBuf;

/// Where in a scenario text a problem sits, and what it is.
#[derive(Clone, Debug, PartialEq)]
pub struct Located {
    /// The file, when the text came from one.
    pub file: Option<PathBuf>,
    /// 1-based line of the offending key or value, when known.
    pub line: Option<usize>,
    /// 1-based column (in characters), when known.
    pub column: Option<usize>,
    /// Dotted key path, for example `body.mass` or `gaits[1].beta`; empty for the whole
    /// document.
    pub key: KeyPath,
    /// One-line description that names the key and the value, for example
    /// `body.mass must be > 0, got -3`.
    pub message: String,
    /// The value has the wrong type (a string for a number...), not a bad value of the
    /// right type: the Python package raises `TypeError` for it.
    pub wrong_type: bool,
}

impl fmt::Display for Located {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.file, self.line, self.column) {
            (Some(p), Some(l), Some(c)) => write!(f, "{}:{l}:{c}: ", p.display())?,
            (Some(p), Some(l), None) => write!(f, "{}:{l}: ", p.display())?,
            (Some(p), None, _) => write!(f, "{}: ", p.display())?,
            (None, Some(l), Some(c)) => write!(f, "line {l}, column {c}: ")?,
            (None, Some(l), None) => write!(f, "line {l}: ")?,
            (None, None, _) => {}
        }
        f.write_str(&self.message)
    }
}

/// Everything that can go wrong reading, checking, running or writing a scenario.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The scenario file cannot be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The text is not TOML (or JSON), or does not fit the schema: unknown key, wrong type,
    /// missing key.
    #[error("{0}")]
    Syntax(Located),
    /// A value is outside its valid range (negative mass, dt = 0, times out of order...).
    #[error("{0}")]
    Invalid(Located),
    /// An output file or folder cannot be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The simulator refused a step (cannot happen for a validated scenario; kept so that no
    /// failure is ever silent).
    #[error("step refused at t = {time} s: {source}")]
    Step {
        /// Simulated time, s.
        time: f64,
        /// The core's reason.
        #[source]
        source: quadgait_core::StepError,
    },
    /// The caller stopped the run (an interrupt: SIGINT, SIGTERM) before it finished; its
    /// folder was left as it was.
    #[error("interrupted at t = {time} s, after {steps} of {planned} steps; nothing written")]
    Interrupted {
        /// Simulated time when it stopped, s.
        time: f64,
        /// Steps taken.
        steps: u64,
        /// Steps planned.
        planned: u64,
    },
}

impl ScenarioError {
    /// Attaches the file name to a syntax or validation error (no effect on the others).
    pub fn in_file(mut self, path: impl Into<PathBuf>) -> Self {
        if let Self::Syntax(l) | Self::Invalid(l) = &mut self {
            l.file = Some(path.into());
        }
        self
    }

    /// The key path the error is about, if it is about one (`body.mass`).
    pub fn key(&self) -> Option<&str> {
        match self {
            Self::Syntax(l) | Self::Invalid(l) if !l.key.is_root() => Some(l.key.as_str()),
            _ => None,
        }
    }

    /// The 1-based line of the offending key, when known.
    pub fn line(&self) -> Option<usize> {
        match self {
            Self::Syntax(l) | Self::Invalid(l) => l.line,
            _ => None,
        }
    }

    pub(crate) fn invalid(key: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Invalid(Located {
            file: None,
            line: None,
            column: None,
            key: KeyPath::new(key),
            message: message.into(),
            wrong_type: false,
        })
    }
}

/// The closest of `names` to `key` when it is a likely misspelling (edit distance at most
/// 2, or one name containing the other): the one suggestion rule of the project's
/// messages (`did you mean mass?`).
pub fn suggestion<'a>(key: &str, names: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    fn distance(a: &str, b: &str) -> usize {
        let b: Vec<char> = b.chars().collect();
        let mut row: Vec<usize> = (0..=b.len()).collect();
        for (i, ca) in a.chars().enumerate() {
            let mut prev = row[0];
            row[0] = i + 1;
            for (j, &cb) in b.iter().enumerate() {
                let cur = row[j + 1];
                row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(cur + 1);
                prev = cur;
            }
        }
        row[b.len()]
    }
    names
        .into_iter()
        .filter(|n| *n != key)
        .map(|n| (distance(key, n), n))
        .filter(|&(d, n)| d <= 2 || (key.len() >= 3 && (n.contains(key) || key.contains(n))))
        .min_by_key(|&(d, _)| d)
        .map(|(_, n)| n)
}

/// Serde's `unknown field `mas`, expected one of `mass`, `inertia`, ...` with a suggestion
/// appended (`; did you mean mass?`); `None` when there is none to make.
pub fn with_field_suggestion(message: &str) -> Option<String> {
    let rest = message.split_once("unknown field `")?.1;
    let (key, rest) = rest.split_once('`')?;
    let expected = rest.split_once("expected ")?.1;
    let names: Vec<&str> = expected.split('`').skip(1).step_by(2).collect();
    let best = suggestion(key, names.iter().copied())?;
    Some(format!("{message}; did you mean {best}?"))
}

/// Serde's wording of a value of the wrong type, `invalid type: string "heavy", expected
/// f64`, in the project's: `must be a number, got the string "heavy"`; `None` when
/// `message` is not one. Floats are echoed short (`1.7e308`, not 309 digits).
pub fn plain_type_words(message: &str) -> Option<String> {
    let rest = message.strip_prefix("invalid type: ")?;
    let (got, expected) = rest.rsplit_once(", expected ")?;
    let expected = match expected.trim() {
        "f64" | "f32" | "a number" => "a number".to_string(),
        "u8" | "u16" | "u32" | "u64" | "usize" => "a whole number >= 0".to_string(),
        "i8" | "i16" | "i32" | "i64" | "isize" => "a whole number".to_string(),
        "a boolean" => "true or false".to_string(),
        "a string" | "a borrowed string" => "a string".to_string(),
        "a sequence" => "a list".to_string(),
        e if e == "a map" || e.starts_with("struct ") => "a table".to_string(),
        other => other.to_string(),
    };
    let inner = |s: &str| {
        s.split_once('`')
            .and_then(|(_, r)| r.rsplit_once('`'))
            .map(|(v, _)| v.to_string())
    };
    let got = if let Some(v) = got.strip_prefix("string ") {
        format!("the string {v}")
    } else if got.starts_with("floating point") {
        let v = inner(got).unwrap_or_default();
        match v.parse::<f64>() {
            Ok(f) => format!("{}", quadgait_core::Shown(f)),
            Err(_) => v,
        }
    } else if got.starts_with("integer") || got.starts_with("boolean") {
        inner(got).unwrap_or_else(|| got.to_string())
    } else if got == "null" {
        // TOML has no null: through the JSON a preset is merged in, one is a non-finite
        // number (inf, nan).
        "null (or a non-finite number: inf and nan do not pass through a preset)".to_string()
    } else if got == "sequence" {
        "a list".to_string()
    } else if got == "map" {
        "a table".to_string()
    } else {
        got.to_string()
    };
    Some(format!("must be {expected}, got {got}"))
}

/// Flattens a message onto one line (parsers sometimes add context lines).
pub(crate) fn one_line(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for (i, part) in s
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .enumerate()
    {
        if i > 0 {
            out.push_str("; ");
        }
        out.push_str(part);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_line_joins_the_non_empty_lines_with_semicolons() {
        assert_eq!(one_line("a\n  b  \n\n c"), "a; b; c");
        assert_eq!(one_line("single"), "single");
        assert_eq!(one_line("\n\n"), "");
    }

    #[test]
    fn key_is_named_only_when_there_is_one() {
        assert_eq!(
            ScenarioError::invalid("body.mass", "bad").key(),
            Some("body.mass")
        );
        assert_eq!(ScenarioError::invalid("", "no key").key(), None);
    }
}
