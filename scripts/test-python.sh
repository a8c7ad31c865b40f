#!/usr/bin/env bash
# Tests the Python package as a user gets it: builds the wheel with maturin, installs it
# with its test extras into a fresh virtual environment (.venv-test, recreated on every
# run), and runs pytest on tests/ against the installed package, from a folder where the
# source tree (python/) is not importable. Exits non-zero on any failure.
#
#   scripts/test-python.sh               # the test suite (benchmarks deselected: they
#                                        # measure, they do not pass or fail)
#   scripts/test-python.sh --bench       # first time the benchmarks (pytest-benchmark,
#                                        # --benchmark-only), then the test suite
#   scripts/test-python.sh -k scenario   # extra arguments go to pytest
#
# Environment: PYTHON (interpreter, default python3), QUADGAIT_CLI (CLI binary for the
# bit-for-bit test; default target/release/quadgait, built here when the crate exists).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
PY=${PYTHON:-python3}

BENCH=0
ARGS=()
for a in "$@"; do
  if [ "$a" = "--bench" ]; then BENCH=1; else ARGS+=("$a"); fi
done

T0=$SECONDS
WHEELS=$ROOT/target/wheels-test
rm -rf "$WHEELS"
echo "== maturin build --release"
maturin build --release --interpreter "$PY" --out "$WHEELS"
WHEEL=$(ls "$WHEELS"/quadgait-*.whl)
T_WHEEL=$((SECONDS - T0))

T0=$SECONDS
if [ -z "${QUADGAIT_CLI:-}" ] && [ -d crates/quadgait-cli ]; then
  echo "== cargo build --release -p quadgait-cli (for the bit-for-bit test against trace.csv)"
  cargo build --release -p quadgait-cli
  export QUADGAIT_CLI=$ROOT/target/release/quadgait
fi
T_CLI=$((SECONDS - T0))

T0=$SECONDS
VENV=$ROOT/.venv-test
echo "== fresh virtual environment $VENV"
rm -rf "$VENV"
"$PY" -m venv "$VENV"
"$VENV/bin/python" -m pip install --quiet --disable-pip-version-check "$WHEEL[test]"
T_VENV=$((SECONDS - T0))

# Run from a scratch folder: neither the repository root nor python/ is on sys.path, so
# `import quadgait` can only find the installed wheel (tests/test_install.py checks it).
RUN=$(mktemp -d)
trap 'rm -rf "$RUN"' EXIT
cd "$RUN"
export MPLBACKEND=Agg
PYTEST=("$VENV/bin/python" -m pytest "$ROOT/tests" --import-mode=importlib -p no:cacheprovider -q)
if [ "$BENCH" = 1 ]; then
  echo "== pytest --benchmark-only"
  "${PYTEST[@]}" --benchmark-only --benchmark-json="$ROOT/target/python-benchmarks.json" \
    --benchmark-columns=min,median,mean,stddev,rounds "${ARGS[@]+"${ARGS[@]}"}"
fi
echo "== pytest"
T0=$SECONDS
# tests/conftest.py deselects the benchmarks from this run.
"${PYTEST[@]}" "${ARGS[@]+"${ARGS[@]}"}"
T_PYTEST=$((SECONDS - T0))
echo "== wall time: wheel ${T_WHEEL} s, CLI ${T_CLI} s, venv ${T_VENV} s, pytest ${T_PYTEST} s"
