//! The `quadgait` binary: the command line of [`quadgait_cli::run`].

fn main() -> std::process::ExitCode {
    std::process::ExitCode::from(quadgait_cli::run(std::env::args_os()).0)
}
