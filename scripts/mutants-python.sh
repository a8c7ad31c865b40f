#!/usr/bin/env bash
# Mutation testing of the pure-Python package (python/quadgait/*.py; plot.py excepted) with
# mutmut: each mutant is a small change of the source (an operator, a constant, a removed
# call...) and the Python tests must fail on it. Prints mutmut's counts and the score.
#
#   scripts/mutants-python.sh                 # reuse target/wheels-test's wheel (built by
#                                             # scripts/test-python.sh), else build one
#   scripts/mutants-python.sh --rebuild       # build the wheel afresh first
#   scripts/mutants-python.sh --jobs 1        # mutants in parallel (default 2)
#   scripts/mutants-python.sh -- 'quadgait._sweep.*'   # only these mutants (mutmut names)
#
# The tests import the compiled extension quadgait._core, which mutmut cannot build: the
# script lays the package out in target/mutants-python/src/quadgait (mutmut names modules
# from paths under src/) as the pure-Python sources of python/quadgait plus the _core of the
# wheel, with tests/, scenarios/ and pyproject.toml (whose [tool.mutmut] section is the
# configuration), and runs mutmut there. mutmut and the test dependencies (the wheel's
# [test] extra, quadgait itself uninstalled) live in .venv-mutmut, created once.
#
# Environment: PYTHON (interpreter, default python3), QUADGAIT_CLI (CLI binary for the
# bit-for-bit tests; default target/release/quadgait, built here with cargo).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
PY=${PYTHON:-python3}
MUTMUT_VERSION=3.10.0

REBUILD=0
JOBS=2
NAMES=()
while [ $# -gt 0 ]; do
  case "$1" in
    --rebuild) REBUILD=1 ;;
    --jobs) JOBS=$2; shift ;;
    --) shift; NAMES=("$@"); break ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done

T0=$SECONDS
# target/wheels-test holds a wheel per Python tested (or one abi3 wheel): take $PY's.
TAG=$("$PY" -c 'import sys; print("cp%d%d" % sys.version_info[:2])')
WHEEL=$(ls target/wheels-test/quadgait-*-abi3-*.whl target/wheels-test/quadgait-*-"$TAG"-"$TAG"-*.whl \
  2>/dev/null | head -n 1 || true)
if [ "$REBUILD" = 1 ] || [ -z "$WHEEL" ]; then
  echo "== maturin build --release"
  rm -rf target/wheels-mutants
  maturin build --release --interpreter "$PY" --out target/wheels-mutants
  WHEEL=$(ls target/wheels-mutants/quadgait-*.whl)
fi
echo "== wheel $WHEEL"

if [ -z "${QUADGAIT_CLI:-}" ]; then
  echo "== cargo build --release -p quadgait-cli"
  cargo build --release -p quadgait-cli
  export QUADGAIT_CLI=$ROOT/target/release/quadgait
fi

VENV=$ROOT/.venv-mutmut
if [ ! -x "$VENV/bin/mutmut" ] || [ "$("$VENV/bin/mutmut" --version 2>/dev/null)" != "mutmut, version $MUTMUT_VERSION" ]; then
  echo "== virtual environment $VENV (mutmut $MUTMUT_VERSION and the [test] extra)"
  rm -rf "$VENV"
  "$PY" -m venv "$VENV"
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check \
    "mutmut==$MUTMUT_VERSION" "$WHEEL[test]"
  # The tests must import the mutated sources, never an installed copy.
  "$VENV/bin/python" -m pip uninstall --quiet --yes quadgait
fi

WORK=$ROOT/target/mutants-python
echo "== workspace $WORK"
rm -rf "$WORK"
mkdir -p "$WORK/src" "$WORK/wheel"
cp -r python/quadgait "$WORK/src/quadgait"
find "$WORK/src" -name __pycache__ -prune -exec rm -rf {} +
"$VENV/bin/python" - "$WHEEL" "$WORK/src/quadgait" <<'EOF'
import sys, zipfile
from pathlib import Path

wheel, dest = sys.argv[1], Path(sys.argv[2])
with zipfile.ZipFile(wheel) as z:
    cores = [n for n in z.namelist() if n.startswith("quadgait/_core.") and n.endswith((".so", ".pyd"))]
    assert len(cores) == 1, cores
    (dest / Path(cores[0]).name).write_bytes(z.read(cores[0]))
EOF
# -L: scenarios/ is a link to crates/quadgait-scenario/scenarios (copy the files, not the link).
cp -rL tests scenarios pyproject.toml Cargo.toml "$WORK/"
cd "$WORK"
export MPLBACKEND=Agg
T_SETUP=$((SECONDS - T0))

T0=$SECONDS
echo "== mutmut run (max $JOBS children)"
"$VENV/bin/mutmut" run --max-children "$JOBS" "${NAMES[@]+"${NAMES[@]}"}"
T_RUN=$((SECONDS - T0))

echo "== survivors and the rest (mutmut results)"
"$VENV/bin/mutmut" results --all true > results.txt || true
grep -v ": killed$" results.txt || true
"$VENV/bin/python" - "$T_SETUP" "$T_RUN" <<'EOF'
import collections, sys
counts = collections.Counter(line.rsplit(": ", 1)[1].strip()
                             for line in open("results.txt") if ": " in line)
total = sum(counts.values())
# Viable: every mutant that was tested (not skipped, nor left unchecked). Caught: the tests
# failed on it, or it hung them (timeout) or crashed them (segfault). "no tests" (no test
# calls the mutated function) and "suspicious" count as not caught, like survivors.
viable = total - counts["skipped"] - counts["not checked"]
caught = counts["killed"] + counts["timeout"] + counts["segfault"]
print(f"== mutants: {total} total, " + ", ".join(f"{n} {k}" for k, n in sorted(counts.items())))
if viable:
    print(f"== score: {caught} / {viable} viable mutants caught ({100.0 * caught / viable:.1f} %)")
print(f"== wall time: setup {sys.argv[1]} s, mutmut {sys.argv[2]} s")
EOF
