#!/usr/bin/env bash
# The same VEM scene on packlab's engine and on the exported LAMMPS deck (issue 16): the paper's
# Phi_S = 0.40 scene (scenes/paper/base.toml, its material, 20000 steps per cycle, N_V = N_S / 8
# as in phi0.40-nv1000) at each N_S, without its metrics (a run's simulation only), run by
#   - `packlab run --threads T --no-report` for each T in --threads, and
#   - `packlab export lammps` then `mpirun -np R lmp -in in.vem` for each R in --ranks,
# one after the other on the same machine. Prints one row per run: wall and CPU seconds, peak
# memory, the stages run and the CN reached, and where the time went (packlab: blow-up, cycles,
# refinement from history.csv; LAMMPS: its own Pair/Neigh/Comm/Modify/Other breakdown summed
# over the deck's runs). packlab's "to last cycle" column is its wall time when the last cycle
# ended, before the refinement the deck does not do: the like-for-like figure.
# Usage: bench/engines.sh [--sizes "1000 8000"] [--threads "1 2"] [--ranks "1 2"]
#                         [--steps N] [--max-cycles N] [--build DIR] [--keep DIR]
#   --sizes       N_S values (default "1000 8000"; 64000 takes hours on the deck)
#   --threads     packlab thread counts ("" for none); --ranks  LAMMPS rank counts ("" for none)
#   --steps       steps per cycle and per blow-up step (default the scene's 20000); fewer steps
#                 make a large N affordable, at a different structure: compare engines, not runs
#   --max-cycles  cap the void cycles (the same cap on both engines), for a partial run at large N
#   --keep DIR    keep the run folders and decks in DIR (default: a temporary folder, removed)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="$here/../build"
sizes="1000 8000"
threads="1 2"
ranks="1 2"
max_cycles=""
steps=""
keep=""
while [[ $# -gt 0 ]]; do
    case "$1" in
        --sizes) sizes="$2"; shift 2 ;;
        --threads) threads="$2"; shift 2 ;;
        --ranks) ranks="$2"; shift 2 ;;
        --max-cycles) max_cycles="$2"; shift 2 ;;
        --steps) steps="$2"; shift 2 ;;
        --build) build="$2"; shift 2 ;;
        --keep) keep="$2"; shift 2 ;;
        -h|--help) sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) echo "engines.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
    esac
done
packlab="$(cd "$build" && pwd)/headless/packlab"
[[ -x "$packlab" ]] || { echo "engines.sh: no packlab at $packlab; build first" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "engines.sh: /usr/bin/time is needed (Debian package time)" >&2; exit 2; }
if [[ -n "$ranks" ]]; then
    command -v mpirun >/dev/null && command -v lmp >/dev/null ||
        { echo "engines.sh: mpirun and lmp are needed for --ranks (Debian packages openmpi-bin, lammps)" >&2; exit 2; }
fi
if [[ -n "$keep" ]]; then
    mkdir -p "$keep"; work="$(cd "$keep" && pwd)"
else
    work="$(mktemp -d "${TMPDIR:-/tmp}/packlab_engines.XXXXXX")"
    trap 'rm -rf "$work"' EXIT
fi
# Open MPI refuses to start as root without these (CI runs as root).
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

# The paper's scene without its [[metric]] tables, writing the native packing only.
scene="$work/scene.toml"
awk '/^\[\[metric\]\]/ {exit} {print}' "$here/../scenes/paper/base.toml" |
    sed 's/^formats = .*/formats = ["native"]/' > "$scene"

# summarise_packlab DIR -> "stages cn to_last_cycle_s blowup_s cycles_s refine_s" from history.csv,
# whose wall_s is cumulative.
summarise_packlab() {
    python3 - "$1/history.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
end = {}
for r in rows: end[r['stage']] = float(r['wall_s'])
b = end.get('blowup', 0.0); c = end.get('cycle', b); f = end.get('refine', c)
print(len(rows), f"{float(rows[-1]['cn']):.4g}", f"{c:.1f}", f"{b:.1f}", f"{c - b:.1f}", f"{f - c:.1f}")
PY
}

# summarise_lammps DECK -> "stages cn pair neigh comm modify other" (seconds, rank average).
summarise_lammps() {
    python3 - "$1/log.lammps" "$1/vem_history.csv" <<'PY'
import csv, re, sys
log = open(sys.argv[1]).read()
secs = {}
for block in re.findall(r'MPI task timing breakdown:.*?\n-+\n(.*?)\n\n', log, re.S):
    for line in block.split('\n'):
        f = [x.strip() for x in line.split('|')]
        if len(f) >= 3:
            try: secs[f[0]] = secs.get(f[0], 0.0) + float(f[2])
            except ValueError: pass
rows = [r for r in csv.DictReader(open(sys.argv[2])) if r['stage'] != 'done']
print(len(rows), f"{float(rows[-1]['cn']):.4g}", *(f"{secs.get(k, 0.0):.1f}" for k in ('Pair', 'Neigh', 'Comm', 'Modify', 'Other')))
PY
}

sets() { # the scene's size (and steps, cycle cap) as --set arguments
    echo "--set protocol.n_structural=$1 --set protocol.n_void=$(($1 / 8))${max_cycles:+ --set protocol.max_cycles=$max_cycles}${steps:+ --set protocol.steps_per_cycle=$steps --set protocol.blowup_relax_steps=$steps}"
}

printf '%-7s %-8s %-4s %8s %8s %7s %6s %6s  %s\n' N_S engine T/R wall_s cpu_s peak_MB stages cn "where the time went (s)"
for n in $sizes; do
    for t in $threads; do
        out="$work/packlab-$n-t$t"
        # shellcheck disable=SC2046
        /usr/bin/time -o "$out.time" -f "%e %U %S %M" "$packlab" run "$scene" $(sets "$n") \
            --threads "$t" --no-report --force -o "$out" > "$out.log" 2>&1 ||
            { echo "engines.sh: packlab run failed, see $out.log" >&2; exit 1; }
        read -r wall user sys kb < "$out.time"
        read -r stages cn last b c f < <(summarise_packlab "$out")
        printf '%-7s %-8s %-4s %8.1f %8.1f %7.1f %6s %6s  to last cycle %s: blow-up %s, cycles %s; refinement %s\n' \
            "$n" packlab "$t" "$wall" "$(awk -v u="$user" -v s="$sys" 'BEGIN {print u + s}')" "$(awk -v k="$kb" 'BEGIN {print k / 1024}')" "$stages" "$cn" "$last" "$b" "$c" "$f"
    done
    if [[ -n "$ranks" ]]; then
        deck="$work/deck-$n"
        # shellcheck disable=SC2046
        "$packlab" export lammps "$scene" $(sets "$n") --force -o "$deck" > "$deck.log" 2>&1 ||
            { echo "engines.sh: packlab export lammps failed, see $deck.log" >&2; exit 1; }
    fi
    for r in $ranks; do
        run="$work/lammps-$n-np$r"
        rm -rf "$run"; cp -r "$deck" "$run"
        (cd "$run" && /usr/bin/time -o ../lammps-$n-np$r.time -f "%e %U %S %M" \
            mpirun -np "$r" lmp -in in.vem > lmp.out 2>&1 < /dev/null) ||
            { echo "engines.sh: mpirun -np $r lmp failed, see $run/lmp.out" >&2; exit 1; }
        read -r wall user sys kb < "$work/lammps-$n-np$r.time"
        read -r stages cn pair neigh comm modify other < <(summarise_lammps "$run")
        printf '%-7s %-8s %-4s %8.1f %8.1f %7.1f %6s %6s  Pair %s, Neigh %s, Comm %s, Modify %s (fixes: nve/sphere, damping addforce), Other %s\n' \
            "$n" lammps "$r" "$wall" "$(awk -v u="$user" -v s="$sys" 'BEGIN {print u + s}')" "$(awk -v k="$kb" 'BEGIN {print k / 1024}')" "$stages" "$cn" "$pair" "$neigh" "$comm" "$modify" "$other"
    done
done
