//! Writes every figure: `cargo run --release -p quadgait-figures --example figures [DIR]`
//! (default `figures`), printing the files and the wall time.
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "figures".into()));
    let start = Instant::now();
    match quadgait_figures::write_all(&dir) {
        Ok(paths) => {
            for p in &paths {
                println!("{}", p.display());
            }
            eprintln!(
                "{} figures in {:.3} s",
                paths.len(),
                start.elapsed().as_secs_f64()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
