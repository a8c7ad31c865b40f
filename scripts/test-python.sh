#!/usr/bin/env bash
# Tests the Python package as a user gets it: builds the wheel with maturin (pip-installed
# into a build venv, target/venv-build, so nothing but Python and Rust is needed), installs
# it with its test extras into a fresh virtual environment per interpreter tested
# (.venv-test-3.X, recreated on every run), and runs pytest on tests/ against the
# installed package, from a folder where the source tree (python/) is not importable.
# Exits non-zero on any failure.
#
# Interpreters: the oldest and the newest CPython >= 3.9 found (python3, python3.9 ...
# python3.14 on PATH, and pyenv's versions when pyenv is there); one when only one is
# found. An abi3 wheel (`*-abi3-*.whl`) is built once and tested on both; otherwise maturin
# builds one wheel per interpreter. The interpreters' venvs are made, and their pytest
# runs, side by side (one job per core on a two-core machine; each job's output is printed
# whole when it ends).
#
#   scripts/test-python.sh               # the test suite (benchmarks deselected: they
#                                        # measure, they do not pass or fail)
#   scripts/test-python.sh --bench       # first time the benchmarks (pytest-benchmark,
#                                        # --benchmark-only, on the newest), then the suite
#   scripts/test-python.sh -k scenario   # extra arguments go to pytest
#
# Environment: PYTHON (test this interpreter only), QUADGAIT_CLI (CLI binary for the
# bit-for-bit test; default target/tests/quadgait, built here when the crate exists).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD

BENCH=0
ARGS=()
for a in "$@"; do
  if [ "$a" = "--bench" ]; then BENCH=1; else ARGS+=("$a"); fi
done

# --- Interpreters: "version path" of each usable CPython >= 3.9 (with venv and pip).
probe() {  # prints "MAJOR.MINOR EXECUTABLE" when $1 is usable, nothing otherwise
  "$1" - <<'EOF' 2>/dev/null || true
import sys
if sys.implementation.name == "cpython" and sys.version_info >= (3, 9):
    import ensurepip, venv  # noqa: F401  (a venv with pip)
    print("%d.%d %s" % (sys.version_info[0], sys.version_info[1], sys.executable))
EOF
}
if [ -n "${PYTHON:-}" ]; then
  CANDIDATES=("$PYTHON")
else
  CANDIDATES=(python3)
  for m in 9 10 11 12 13 14; do
    command -v "python3.$m" >/dev/null 2>&1 && CANDIDATES+=("python3.$m")
  done
  if command -v pyenv >/dev/null 2>&1; then
    for p in "$(pyenv root)"/versions/*/bin/python3; do [ -x "$p" ] && CANDIDATES+=("$p"); done
  fi
fi
FOUND=$(for c in "${CANDIDATES[@]}"; do probe "$c"; done | sort -t. -k1,1n -k2,2n -s)
# Sorted by version (stable); one interpreter per minor version, the first found.
FOUND=$(printf '%s\n' "$FOUND" | awk 'NF && !seen[$1]++')
if [ -z "$FOUND" ]; then
  echo "error: no CPython >= 3.9 with venv and pip found (tried: ${CANDIDATES[*]})" >&2
  exit 1
fi
OLDEST=$(printf '%s\n' "$FOUND" | head -n1)
NEWEST=$(printf '%s\n' "$FOUND" | tail -n1)
SELECTED=("$OLDEST")
[ "$NEWEST" != "$OLDEST" ] && SELECTED+=("$NEWEST")
echo "== Pythons found: $(printf '%s\n' "$FOUND" | awk '{print $1}' | paste -sd' ')"
echo "== testing on: $(printf '%s\n' "${SELECTED[@]}" | awk '{print $1 " (" $2 ")"}' | paste -sd' ')"

# --- maturin, from PyPI into a build venv (kept between runs; pip only checks the pin).
T0=$SECONDS
BUILD_VENV=$ROOT/target/venv-build
BUILD_PY=${NEWEST#* }
if [ ! -x "$BUILD_VENV/bin/python" ]; then
  echo "== build venv $BUILD_VENV (maturin from PyPI)"
  "$BUILD_PY" -m venv "$BUILD_VENV"
fi
"$BUILD_VENV/bin/python" -m pip install --quiet --disable-pip-version-check "maturin>=1.9.4,<2"
MATURIN=$BUILD_VENV/bin/maturin
T_MATURIN=$((SECONDS - T0))

# --- The wheel(s): one maturin run for every interpreter selected.
T0=$SECONDS
WHEELS=$ROOT/target/wheels-test
rm -rf "$WHEELS"
INTERPRETERS=()
for s in "${SELECTED[@]}"; do INTERPRETERS+=("${s#* }"); done
echo "== $("$MATURIN" --version) build --release --interpreter ${INTERPRETERS[*]}"
"$MATURIN" build --release --interpreter "${INTERPRETERS[@]}" --out "$WHEELS"
T_WHEEL=$((SECONDS - T0))
wheel_for() {  # the wheel for Python $1 (MAJOR.MINOR): the abi3 one if built, else cpXY's
  local abi3 tag
  abi3=$(ls "$WHEELS"/quadgait-*-abi3-*.whl 2>/dev/null | head -n1 || true)
  if [ -n "$abi3" ]; then echo "$abi3"; return; fi
  tag=cp${1/./}
  ls "$WHEELS"/quadgait-*-"$tag"-"$tag"-*.whl 2>/dev/null | head -n1 || true
}

T0=$SECONDS
if [ -z "${QUADGAIT_CLI:-}" ] && [ -d crates/quadgait-cli ]; then
  # The `tests` profile's binary, the one the CLI's own tests run: optimised without LTO,
  # while the wheel is the fat-LTO release build, so the bit-for-bit tests also check that
  # LTO changes no bits. Built by scripts/test.sh's own command with --no-run, so that
  # after it nothing is rebuilt (`cargo build -p quadgait-cli` resolves features for that
  # one package and compiled the model crates again: about a minute of CI).
  echo "== cargo test --workspace --profile tests --no-run (the CLI for the bit-for-bit test against trace.csv)"
  cargo test --workspace --profile tests --no-run -q
  export QUADGAIT_CLI=$ROOT/target/tests/quadgait
fi
T_CLI=$((SECONDS - T0))

# Run from a scratch folder: neither the repository root nor python/ is on sys.path, so
# `import quadgait` can only find the installed wheel (tests/test_install.py checks it).
RUN=$(mktemp -d)
trap 'rm -rf "$RUN"' EXIT
export MPLBACKEND=Agg
TIMES="maturin ${T_MATURIN} s, wheel ${T_WHEEL} s, CLI ${T_CLI} s"

# Each interpreter's venv is built, then tested, side by side with the other's: pip and
# pytest are mostly single-threaded, and the machine the README names has two cores. Each
# job writes its own log (target/python-venv-3.X.log, target/python-pytest-3.X.log),
# printed whole when the job ends, so the two outputs never interleave.
LOGS=$ROOT/target
venv_for() { echo "$ROOT/.venv-test-$1"; }
make_venv() {  # $1 version, $2 interpreter, $3 wheel: a fresh venv with the wheel[test]
  local venv t0=$SECONDS
  venv=$(venv_for "$1")
  echo "== Python $1: fresh virtual environment $venv, $(basename "$3")"
  rm -rf "$venv"
  "$2" -m venv "$venv"
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check "$3[test]"
  echo "== Python $1: venv $((SECONDS - t0)) s"
}
run_pytest() {  # $1 version, then pytest's arguments; from a scratch folder of its own
  local dir
  dir=$RUN/$1
  mkdir -p "$dir"
  echo "== Python $1: pytest ${*:2}"
  (cd "$dir" && "$(venv_for "$1")/bin/python" -m pytest "$ROOT/tests" --import-mode=importlib \
    -p no:cacheprovider -q "${@:2}")
}
# Runs "$@" for every selected interpreter at once ($1 the step's name, then a function
# called with the version and interpreter); waits for all; prints each log; FAILED gets
# the versions whose job failed.
side_by_side() {
  local step=$1 s ver i pids=() vers=()
  shift
  for s in "${SELECTED[@]}"; do
    ver=${s%% *}
    "$@" "$ver" "${s#* }" >"$LOGS/python-$step-$ver.log" 2>&1 &
    pids+=($!)
    vers+=("$ver")
  done
  for i in "${!pids[@]}"; do
    if ! wait "${pids[$i]}"; then FAILED+=("${vers[$i]} ($step)"); fi
    cat "$LOGS/python-$step-${vers[$i]}.log"
  done
}
venv_job() { make_venv "$1" "$2" "$(wheel_for "$1")"; }
pytest_job() { run_pytest "$1" "${ARGS[@]+"${ARGS[@]}"}"; }

FAILED=()
for s in "${SELECTED[@]}"; do
  if [ -z "$(wheel_for "${s%% *}")" ]; then
    echo "error: maturin built no wheel for Python ${s%% *}: $(ls "$WHEELS")" >&2
    exit 1
  fi
done
T0=$SECONDS
side_by_side venv venv_job
T_VENV=$((SECONDS - T0))
if [ ${#FAILED[@]} -gt 0 ]; then
  echo "== FAILED: ${FAILED[*]}" >&2
  exit 1
fi
if [ "$BENCH" = 1 ]; then
  # Alone on the machine: a benchmark beside another job measures the other job too.
  echo "== Python ${NEWEST%% *}: pytest --benchmark-only"
  run_pytest "${NEWEST%% *}" --benchmark-only \
    --benchmark-json="$ROOT/target/python-benchmarks.json" \
    --benchmark-columns=min,median,mean,stddev,rounds "${ARGS[@]+"${ARGS[@]}"}"
fi
# tests/conftest.py deselects the benchmarks from this run. A failure does not stop the
# other interpreter's run: every interpreter is tested, and the script fails at the end.
echo "== pytest on Python $(printf '%s\n' "${SELECTED[@]}" | awk '{print $1}' | paste -sd' '), side by side"
T0=$SECONDS
side_by_side pytest pytest_job
T_PYTEST=$((SECONDS - T0))
TIMES="$TIMES; venvs ${T_VENV} s, pytest ${T_PYTEST} s (side by side)"
echo "== tested on Python $(printf '%s\n' "${SELECTED[@]}" | awk '{print $1}' | paste -sd' ')"
echo "== wall time: $TIMES"
if [ ${#FAILED[@]} -gt 0 ]; then
  echo "== FAILED on Python ${FAILED[*]}" >&2
  exit 1
fi
