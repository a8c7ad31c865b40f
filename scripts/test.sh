#!/usr/bin/env bash
# Sets up and runs every test of quadgait: the Rust workspace, then the Python package
# (built as a wheel, installed into a fresh virtual environment, tested there).
set -euo pipefail
cd "$(dirname "$0")/.."

# Prerequisites, all checked before anything runs, so that one line names everything a
# fresh machine lacks: the Rust toolchain (rustup adds rustfmt, clippy and the thumbv7em
# target below; without rustup they must be there already) and a CPython >= 3.9 with venv
# and pip (scripts/test-python.sh installs maturin and the test packages from PyPI).
MISSING=()
for t in cargo rustc; do
  command -v "$t" >/dev/null 2>&1 || MISSING+=("$t (the Rust toolchain: https://rustup.rs)")
done
if command -v cargo >/dev/null 2>&1 && ! command -v rustup >/dev/null 2>&1; then
  cargo fmt --version >/dev/null 2>&1 || MISSING+=("rustfmt (or rustup to add it)")
  cargo clippy --version >/dev/null 2>&1 || MISSING+=("clippy (or rustup to add it)")
  [ -d "$(rustc --print target-libdir --target thumbv7em-none-eabihf 2>/dev/null)" ] \
    || MISSING+=("the thumbv7em-none-eabihf target (or rustup to add it)")
fi
PY=${PYTHON:-python3}
PYV=$("$PY" -c 'import sys; print("%d.%d" % sys.version_info[:2])' 2>/dev/null || true)
if [ -z "$PYV" ]; then
  MISSING+=("$PY (CPython >= 3.9)")
elif ! "$PY" -c 'import sys; sys.exit(sys.version_info < (3, 9))'; then
  MISSING+=("CPython >= 3.9 ($PY is $PYV)")
elif ! "$PY" -c 'import venv, ensurepip' >/dev/null 2>&1; then
  MISSING+=("venv and pip for $PY (Debian, Ubuntu: apt install python3-venv)")
fi
# The browser test of `quadgait animate`'s page (tests/test_animate.py) drives headless
# Chromium through chromedriver: Debian's chromium and chromium-driver, installed here
# with apt-get when missing (as root, or through sudo), after one apt-get update.
if ! command -v chromium >/dev/null 2>&1 || ! command -v chromedriver >/dev/null 2>&1; then
  SUDO=()
  [ "$(id -u)" -ne 0 ] && command -v sudo >/dev/null 2>&1 && SUDO=(sudo)
  if command -v apt-get >/dev/null 2>&1 && { [ "$(id -u)" -eq 0 ] || [ ${#SUDO[@]} -gt 0 ]; }; then
    echo "== apt-get install chromium chromium-driver (the browser test of quadgait animate)"
    "${SUDO[@]}" apt-get update -qq
    "${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver >/dev/null
  fi
  command -v chromium >/dev/null 2>&1 && command -v chromedriver >/dev/null 2>&1 \
    || MISSING+=("chromium and chromedriver (Debian: apt-get install chromium chromium-driver)")
fi
if [ ${#MISSING[@]} -gt 0 ]; then
  printf 'scripts/test.sh: missing: %s\n' "$(IFS=';'; echo "${MISSING[*]}" | sed 's/;/; /g')" >&2
  exit 1
fi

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

cargo test --workspace --profile tests

# The core is no_std and allocation-free: it must build for a Cortex-M4F, with and without
# serde (the README's claim). rustup adds the target when it is missing.
if command -v rustup >/dev/null 2>&1; then
  rustup target list --installed | grep -qx thumbv7em-none-eabihf \
    || rustup target add thumbv7em-none-eabihf
fi
echo "== no_std build of quadgait-core for thumbv7em-none-eabihf"
cargo build --release -p quadgait-core --no-default-features --target thumbv7em-none-eabihf
cargo build --release -p quadgait-core --no-default-features --features serde --target thumbv7em-none-eabihf

# And it runs there: the example firmware (firmware/cortex-m, a workspace of its own) on
# QEMU's Cortex-M3, M4F and M7 boards must print the host's walk-to-trot run bit for bit.
# The script adds the thumbv7m target and installs qemu-system-arm (apt-get) when missing.
bash scripts/test-firmware.sh

# Every crate must package for crates.io (metadata complete, every file it embeds inside
# the crate, the packaged copy builds): quadgait-core for a Rust robotics stack, the CLI for
# `cargo install quadgait-cli`. Packaged together, in dependency order (core, scenario,
# sweep, figures, cli): cargo resolves the members not yet on crates.io through a local
# registry of the packages made so far (target/package/tmp-registry). quadgait-py is
# publish = false (a Python extension: it ships as the Python package, not as a crate).
echo "== cargo package --workspace --exclude quadgait-py"
# Package from scratch. Cargo treats a registry crate of a given version as immutable: it
# reuses an earlier run's extraction of the local registry's crates ($CARGO_HOME/registry/
# src/) and their compiled artifacts (target/debug, where verification builds), so a run
# verified the CLI against the previous commit's quadgait-scenario. Only quadgait's own
# crates are removed; third-party dependencies stay compiled.
rm -rf target/package target/debug/.fingerprint/quadgait-* target/debug/build/quadgait-* \
  target/debug/deps/*quadgait*
rm -rf "${CARGO_HOME:-$HOME/.cargo}"/registry/src/*/quadgait-*-0.* \
  "${CARGO_HOME:-$HOME/.cargo}"/registry/cache/*/quadgait-*-0.*.crate
cargo package --workspace --exclude quadgait-py --allow-dirty --quiet

# Mutation testing is not part of this run (about 50 min per model crate): run
# scripts/mutants.sh HEAD before committing a change to quadgait-core or
# quadgait-scenario; TESTING.md has the last full run.
if [ -f scripts/test-python.sh ]; then
  bash scripts/test-python.sh
fi
