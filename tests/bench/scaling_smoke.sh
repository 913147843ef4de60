#!/usr/bin/env bash
# bench/scaling.sh as bench/README.md tells a user to run it, at its smallest size and a few
# steps: the engine row carries packlab's rate and memory and, beside it, LAMMPS's rate on the
# same file and steps, each engine's growth (1.00 at the first size, by definition) and their
# ratio; a metric row follows; an unknown option is refused by name.
# Usage: scaling_smoke.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src="$1"; build="$2"
out="$(bash "$src/bench/scaling.sh" --build "$build" --sizes 1 --steps 10 --metrics coordination)"
echo "$out"
fail() { echo "scaling_smoke: $*" >&2; exit 1; }
# N, rate, growth, us/step, peak, B/part, B/p_incr, LAMMPS rate, LAMMPS growth, LAMMPS MB, ratio
echo "$out" | awk 'NF == 11 && $1 == 16000 && $2 > 0 && $3 == "1.00" && $7 == "-" && $8 > 0 && $9 == "1.00" && $10 > 0 && $11 > 0 {ok = 1} END {exit !ok}' ||
    fail "no engine row with both engines' rates, growths and their ratio"
echo "$out" | awk '$1 == "coordination" && $2 == 16000 {ok = 1} END {exit !ok}' || fail "no metric row"
err="$(mktemp)"; trap 'rm -f "$err"' EXIT
if bash "$src/bench/scaling.sh" --build "$build" --bogus 2> "$err"; then fail "an unknown option was accepted"; fi
grep -q "unknown option '--bogus'" "$err" || fail "the refusal does not name the option"
