//! The `quadgait` command of the Python package: `pip install quadgait` puts a `quadgait`
//! script on the path (python/quadgait/_cli.py) that calls this, the Rust CLI itself
//! (`quadgait_cli::run`), so both have the same subcommands and give the same bytes.

use pyo3::prelude::*;

/// Runs the command line `argv` (the program name first) with the GIL released and
/// returns its exit status. For the `quadgait` script: it installs SIGINT and SIGTERM
/// handlers for the rest of the process.
#[pyfunction]
pub fn _cli_main(py: Python<'_>, argv: Vec<String>) -> u8 {
    py.detach(|| quadgait_cli::run(argv).0)
}
