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
    let commit = (!packaged)
        .then(|| {
            std::process::Command::new("git")
                .args(["rev-parse", "HEAD"])
                .current_dir(dir)
                .output()
                .ok()
        })
        .flatten()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .filter(|c| !c.is_empty())
        .unwrap_or_else(|| "unknown".to_string());
    println!("cargo:rustc-env=QUADGAIT_COMMIT={commit}");
    // A commit or a checkout appends to the HEAD log; rebuild then.
    let git = dir.join("../../.git");
    for f in ["logs/HEAD", "HEAD"] {
        let p = git.join(f);
        if p.exists() {
            println!("cargo:rerun-if-changed={}", p.display());
        }
    }
    println!("cargo:rerun-if-changed=build.rs");
}
