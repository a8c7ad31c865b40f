//! The sweep's error type: one line that names the key (or file) and the value.

use std::path::PathBuf;

/// Everything that can go wrong reading, running or writing a sweep.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// The file cannot be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// Not TOML/JSON, or not the schema (unknown key, wrong type), or an invalid value.
    #[error("{}{}{message}", file.as_ref().map(|f| format!("{}:", f.display())).unwrap_or_default(), line.map(|l| format!("{l}: ")).unwrap_or_else(|| if file.is_some() { " ".into() } else { String::new() }))]
    Invalid {
        /// The file, when known.
        file: Option<PathBuf>,
        /// 1-based line, when known.
        line: Option<usize>,
        /// Dotted key path (`grid.body.mass`, `cost_table.speeds[2]`).
        key: String,
        /// What is wrong, naming the key and the value.
        message: String,
    },
    /// An output could not be written.
    #[error(transparent)]
    Output(#[from] quadgait_scenario::ScenarioError),
    /// The simulator refused a step (cannot happen for a validated sweep).
    #[error("grid point {point}: step refused: {source}")]
    Step {
        /// Grid point.
        point: usize,
        /// The core's reason.
        #[source]
        source: quadgait_core::StepError,
    },
}

impl SweepError {
    pub(crate) fn invalid(key: &str, message: String) -> Self {
        Self::Invalid {
            file: None,
            line: None,
            key: key.to_string(),
            message,
        }
    }

    /// Adds the line of the offending key in the TOML `text` the sweep was read from (or of
    /// the nearest enclosing key written there, when the value is a default or a preset's),
    /// as a scenario's errors have: the scenario crate's own lookup,
    /// [`KeyPath::locate_in_toml`](quadgait_scenario::KeyPath::locate_in_toml). An error that
    /// has a line already (from the loader) keeps it.
    pub(crate) fn with_toml_line(mut self, text: &str) -> Self {
        if let Self::Invalid {
            line: line @ None,
            key,
            ..
        } = &mut self
        {
            if !key.is_empty() {
                *line = quadgait_scenario::KeyPath::new(key.as_str())
                    .locate_in_toml(text)
                    .map(|(l, _)| l);
            }
        }
        self
    }

    /// Attaches the file name.
    pub fn in_file(mut self, path: &std::path::Path) -> Self {
        if let Self::Invalid { file, .. } = &mut self {
            *file = Some(path.to_path_buf());
        }
        self
    }

    /// The key path the error is about, if any.
    pub fn key(&self) -> Option<&str> {
        match self {
            Self::Invalid { key, .. } if !key.is_empty() => Some(key),
            _ => None,
        }
    }
}

impl From<quadgait_scenario::Located> for SweepError {
    /// A problem the one loader found (unknown key, wrong type, bad syntax), with its key
    /// path and line.
    fn from(l: quadgait_scenario::Located) -> Self {
        Self::Invalid {
            file: l.file,
            line: l.line,
            key: l.key.as_str().to_string(),
            message: l.message,
        }
    }
}
