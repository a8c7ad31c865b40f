#!/usr/bin/env bash
# Sets up and runs every test of quadgait: the Rust workspace, then the Python package
# (built as a wheel, installed into a fresh virtual environment, tested there).
set -euo pipefail
cd "$(dirname "$0")/.."

# What the README promises of the code itself: formatted, lint-free (workspace lints in
# Cargo.toml), documented without broken links. rustup adds the components when missing.
if command -v rustup >/dev/null 2>&1; then
  for c in rustfmt clippy; do
    rustup component list --installed | grep -q "^$c" || rustup component add "$c"
  done
fi
echo "== cargo fmt --check"
cargo fmt --all --check
echo "== cargo clippy -D warnings"
cargo clippy --workspace --all-targets --release -- -D warnings
echo "== cargo doc -D warnings"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --quiet

cargo test --workspace --release

# The core is no_std and allocation-free: it must build for a Cortex-M4F, with and without
# serde (the README's claim). rustup adds the target when it is missing.
if command -v rustup >/dev/null 2>&1; then
  rustup target list --installed | grep -qx thumbv7em-none-eabihf \
    || rustup target add thumbv7em-none-eabihf
fi
echo "== no_std build of quadgait-core for thumbv7em-none-eabihf"
cargo build --release -p quadgait-core --no-default-features --target thumbv7em-none-eabihf
cargo build --release -p quadgait-core --no-default-features --features serde --target thumbv7em-none-eabihf

# Every crate must package for crates.io (metadata complete, every file it embeds inside
# the crate, the packaged copy builds): quadgait-core for a Rust robotics stack, the CLI for
# `cargo install quadgait-cli`. Packaged together, in dependency order (core, scenario,
# sweep, figures, cli): cargo resolves the members not yet on crates.io through a local
# registry of the packages made so far (target/package/tmp-registry). quadgait-py is
# publish = false (a Python extension: it ships as the Python package, not as a crate).
echo "== cargo package --workspace --exclude quadgait-py"
cargo package --workspace --exclude quadgait-py --allow-dirty --quiet

# Mutation testing is not part of this run (about 50 min per model crate): run
# scripts/mutants.sh HEAD before committing a change to quadgait-core or
# quadgait-scenario; TESTING.md has the last full run.
if [ -f scripts/test-python.sh ]; then
  bash scripts/test-python.sh
fi
