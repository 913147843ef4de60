#!/usr/bin/env bash
# bench/engines.sh as bench/README.md tells a user to run it, at a toy size: both engines run the
# same scene, and each prints its row with the stages it ran, the CN it reached and where its
# time went (packlab's stage split, LAMMPS's own timing breakdown). An unknown option is refused.
# Usage: engines_smoke.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src="$1"; build="$2"
out="$(bash "$src/bench/engines.sh" --build "$build" --sizes 400 --threads 1 --ranks 1 --steps 200 --max-cycles 3)"
echo "$out"
fail() { echo "engines_smoke: $*" >&2; exit 1; }
rows="$(echo "$out" | awk '$1 == "400"')"
[[ "$(echo "$rows" | wc -l)" == 2 ]] || fail "expected one packlab and one lammps row"
# 10 blow-up steps and the 3 capped cycles, on both engines (the deck counts no refinement).
echo "$rows" | awk '$2 == "packlab" && $3 == 1 && $7 >= 13 && $8 ~ /^[0-9.]+$/ && /to last cycle [0-9.]+: blow-up [0-9.]+, cycles [0-9.]+; refinement [0-9.]+$/ {ok = 1} END {exit !ok}' ||
    fail "no packlab row with its stages, CN and stage split"
echo "$rows" | awk '$2 == "lammps" && $3 == 1 && $7 == 13 && $8 ~ /^[0-9.]+$/ && /Pair [0-9.]+, Neigh [0-9.]+, Comm [0-9.]+, Modify [0-9.]+ \(fixes: nve\/sphere, damping addforce\), Other [0-9.]+$/ {ok = 1} END {exit !ok}' ||
    fail "no lammps row with 13 stages, its CN and LAMMPS's breakdown"
err="$(mktemp)"; trap 'rm -f "$err"' EXIT
if bash "$src/bench/engines.sh" --build "$build" --bogus 2> "$err"; then fail "an unknown option was accepted"; fi
grep -q "unknown option '--bogus'" "$err" || fail "the refusal does not name the option"
