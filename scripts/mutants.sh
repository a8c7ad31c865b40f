#!/usr/bin/env bash
# Mutation testing of the Rust model crates with cargo-mutants (configured in
# .cargo/mutants.toml; see TESTING.md for the last recorded run and the equivalent
# mutants). Installs cargo-mutants from crates.io when it is missing.
#
#   scripts/mutants.sh                 # mutants in code changed since HEAD~1 (before a commit:
#                                      #   scripts/mutants.sh HEAD to test the working tree's diff)
#   scripts/mutants.sh REV             # mutants in code changed since REV
#   scripts/mutants.sh --all           # every mutant of quadgait-core and quadgait-scenario
#                                      #   (about 50 min per crate on 2 cores)
#
# Results go to target/mutants-out/<crate>/mutants.out (missed.txt lists the survivors).
# Exits non-zero when a mutant survives.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v cargo-mutants >/dev/null 2>&1; then
  echo "== cargo install cargo-mutants --locked"
  cargo install cargo-mutants --locked
fi
JOBS=${MUTANTS_JOBS:-1}
mkdir -p target/mutants-out
status=0
if [ "${1:-}" = "--all" ]; then
  for crate in quadgait-core quadgait-scenario; do
    echo "== cargo mutants -p $crate"
    cargo mutants -p "$crate" -j "$JOBS" -o "target/mutants-out/$crate" || status=$?
  done
  exit $status
fi
REV=${1:-HEAD~1}
DIFF=$(mktemp)
trap 'rm -f "$DIFF"' EXIT
git diff "$REV" -- crates/quadgait-core/src crates/quadgait-scenario/src > "$DIFF"
if [ ! -s "$DIFF" ]; then
  echo "no change to quadgait-core or quadgait-scenario sources since $REV: no mutants to test"
  exit 0
fi
for crate in quadgait-core quadgait-scenario; do
  echo "== cargo mutants -p $crate --in-diff (changes since $REV)"
  cargo mutants -p "$crate" -j "$JOBS" --in-diff "$DIFF" -o "target/mutants-out/$crate" || {
    rc=$?
    # 0: all caught; 2: survivors; 3: timeouts; 4: baseline failed. No mutant in this
    # crate's part of the diff is not an error.
    if grep -q "^+++ b/crates/$crate/" "$DIFF"; then status=$rc; fi
  }
done
exit $status
