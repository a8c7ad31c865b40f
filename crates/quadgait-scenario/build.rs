//! Records the commit the crate is built from (`git rev-parse HEAD`, or "unknown" outside
//! a git checkout, as in a crates.io package or a Python sdist) for the run summaries.
//!
//! A packaged copy (it has the `Cargo.toml.orig` that `cargo package` writes) says
//! "unknown" even when it sits inside some git checkout: `cargo package` verifies it under
//! this repository's target/package/, and a user may vendor it into their own repository,
//! whose HEAD is not the commit of this code.
fn main() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let packaged = dir.join("Cargo.toml.orig").exists();
    let git = |args: &[&str]| (!packaged).then(|| git_output(dir, args)).flatten();
    let commit = git(&["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".to_string());
    println!("cargo:rustc-env=QUADGAIT_COMMIT={commit}");
    // A commit or a checkout appends to the HEAD log; rebuild then. The git folder is
    // git's answer, not ../../.git: in a `git worktree` checkout .git is a file, and the
    // worktree's HEAD and log are under the main repository's .git/worktrees/.
    if let Some(git_dir) = git(&["rev-parse", "--absolute-git-dir"]) {
        for f in ["logs/HEAD", "HEAD"] {
            let p = std::path::Path::new(&git_dir).join(f);
            if p.exists() {
                println!("cargo:rerun-if-changed={}", p.display());
            }
        }
    }
    println!("cargo:rerun-if-changed=build.rs");
}

/// The trimmed output of `git ARGS` run in `dir`, if git ran, succeeded and said something.
fn git_output(dir: &std::path::Path, args: &[&str]) -> Option<String> {
    let o = std::process::Command::new("git")
        .args(args)
        .current_dir(dir)
        .output()
        .ok()
        .filter(|o| o.status.success())?;
    let out = String::from_utf8_lossy(&o.stdout).trim().to_string();
    (!out.is_empty()).then_some(out)
}
