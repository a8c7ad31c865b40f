//! The paper's figures as SVG (skeleton; see the issue on the CLI).

use std::path::{Path, PathBuf};

/// Writes every figure into `dir` and returns the paths written.
pub fn write_all(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let _ = dir;
    Err("figures are not implemented yet".to_string())
}
