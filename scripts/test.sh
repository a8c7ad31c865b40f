#!/usr/bin/env bash
# Sets up and runs every test of quadgait: the Rust workspace, then the Python package
# (built as a wheel, installed into a fresh virtual environment, tested there).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace --release
if [ -f scripts/test-python.sh ]; then
  bash scripts/test-python.sh
fi
