#!/usr/bin/env bash
# What accuracy costs in time (issue 7): for each accuracy knob, the wall time on this machine and
# the error against a converged reference that this script also makes, written to docs/accuracy.md
# with one table and one chart per knob (charts drawn by `packlab render plot`, PNGs in
# docs/accuracy/). The knobs:
#   pore_size samples            Monte Carlo error of a and b on one fixed VEM packing (N_S = 1000)
#   voronoi bins / estimator     spread of k over packings made the same way
#   VEM steps_per_cycle          a, I_df, k, CN, max overlap: seed noise and protocol error
#   VEM blowup_relax             the same, for the blow-up relaxation criterion
#   [integrator] safety          energy error of an undamped run, and the VEM packing's DOH
#   [integrator] skin            time only; the packings must be byte-identical
#   threads 1 and 2              time only; the packings must be byte-identical
# Usage: bench/accuracy.sh [--quick] [--build DIR] [--work DIR] [--doc FILE]
#   --quick   a much smaller plan (a minute or two), for smoke tests; writes WORK/accuracy.md
#             unless --doc is given (the full run writes docs/accuracy.md)
#   --build   the build folder (default: bench/../build) with headless/packlab and
#             bench/packlab_accuracy_metric, bench/packlab_energy_drift
#   --work    scratch folder for the runs (default: out/accuracy or out/accuracy-quick)
# Any failed run stops the script with exit 1 and names the run and its log. The document and its
# PNGs are written to temporary names and moved into place only when everything succeeded.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
build="$root/build"
quick=0
work=""
doc=""
while [[ $# -gt 0 ]]; do
    case "$1" in
        --quick) quick=1; shift ;;
        --build) build="$(cd "$2" && pwd)"; shift 2 ;;
        --work) work="$2"; shift 2 ;;
        --doc) doc="$2"; shift 2 ;;
        -h|--help) sed -n '2,23p' "$0"; exit 0 ;;
        *) echo "accuracy.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
    esac
done
packlab="$build/headless/packlab"
metric_tool="$build/bench/packlab_accuracy_metric"
energy_tool="$build/bench/packlab_energy_drift"
for exe in "$packlab" "$metric_tool" "$energy_tool"; do
    [[ -x "$exe" ]] || { echo "accuracy.sh: $exe is missing: build first (cmake --build $build --target packlab packlab_accuracy_metric packlab_energy_drift)" >&2; exit 2; }
done
command -v python3 > /dev/null || { echo "accuracy.sh: python3 is needed (standard library only)" >&2; exit 2; }

# ---- The plan ---------------------------------------------------------------------------------
if (( quick )); then
    mode=quick
    p0_ns=250                         # the fixed packing of the pore_size knob (quick scene, N_V = N_S)
    ns=150                            # N_S (= N_V) of the many-seed VEM sweeps
    seeds="1 2 3"
    spc_list="500 1000"; spc_ref=2000; spc_base=1000
    blowup_bound=2000
    safety_list="0.4"                 # besides 0.2, which is the base run
    skin_list="0.1 0.4"
    samples_list="10000 100000 1000000"; sample_seeds="1 2 3"; samples_ref=3000000
    bins_list="10 30 100"
    energy_safety="0.1 0.2 0.4"; energy_time=100
    [[ -n "$work" ]] || work="$root/out/accuracy-quick"
    [[ -n "$doc" ]] || doc="$work/accuracy.md"
else
    mode=full
    p0_ns=1000
    ns=500
    seeds="1 2 3"
    spc_list="1000 2500 5000 10000 20000"; spc_ref=40000; spc_base=5000
    blowup_bound=20000
    safety_list="0.1 0.4 0.8"
    skin_list="0.05 0.1 0.4 0.8"
    samples_list="10000 30000 100000 300000 1000000 3000000 10000000"; sample_seeds="1 2 3 4 5"; samples_ref=100000000
    bins_list="6 10 15 30 60 120 250"
    energy_safety="0.05 0.1 0.2 0.4 0.8"; energy_time=400
    [[ -n "$work" ]] || work="$root/out/accuracy"
    [[ -n "$doc" ]] || doc="$root/docs/accuracy.md"
fi
scene="$root/scenes/quick.toml"
rm -rf "$work"
mkdir -p "$work"
t_start=$(date +%s)
load_start="$(cut -d' ' -f1-3 /proc/loadavg)"

# ---- Running, timing, failing loudly --------------------------------------------------------
progress() { printf '[accuracy %s %3ds] %s\n' "$mode" "$(( $(date +%s) - t_start ))" "$*"; }
fail() { echo "accuracy.sh: FAILED: $*" >&2; exit 1; }

# timed NAME CMD...: runs CMD with stdout+stderr in WORK/logs/NAME.log, appends
# "NAME wall user sys" to WORK/times.tsv (seconds; user+sys include child processes).
mkdir -p "$work/logs"
: > "$work/times.tsv"
timed() {
    local name="$1"; shift
    local log="$work/logs/$name.log" tfile="$work/logs/$name.time" rc=0
    local TIMEFORMAT='%R %U %S'
    { time "$@" > "$log" 2>&1 ; } 2> "$tfile" || rc=$?
    if (( rc != 0 )); then
        tail -n 5 "$log" >&2 || true
        fail "$name (exit $rc): $* -- see $log"
    fi
    printf '%s %s\n' "$name" "$(tail -n 1 "$tfile")" >> "$work/times.tsv"
}
seconds_of() { awk -v n="$1" '$1 == n { print $2 }' "$work/times.tsv"; }

# vem NAME SETTINGS...: one VEM run of the quick scene at N_S = N_V = $ns into WORK/vem/NAME.
mkdir -p "$work/vem"
vem() {
    local name="$1"; shift
    local sets=(--set protocol.n_structural=$ns --set protocol.n_void=$ns --set 'output.formats=["native"]')
    local kv
    for kv in "$@"; do sets+=(--set "$kv"); done
    timed "vem_$name" "$packlab" run "$scene" -o "$work/vem/$name" --force --threads 2 "${sets[@]}"
    progress "  vem $name: $(seconds_of "vem_$name") s"
}
# same FILE FILE WHAT: byte-identical packings, else a loud failure.
same() {
    cmp -s "$1" "$2" || { echo "accuracy.sh: ERROR: $3: $1 and $2 differ (they must be byte-identical)" >&2; exit 1; }
}

progress "plan: $mode; work in $work; document $doc; load average at start $load_start"

# ---- 1. The fixed packing (quick scene, N_S = $p0_ns), at 2 threads and at 1 -----------------
p0_sets=(--set protocol.n_structural=$p0_ns --set protocol.n_void=$p0_ns --set 'output.formats=["native"]')
progress "1/7 the fixed packing: quick scene, N_S = N_V = $p0_ns, 2 threads"
timed p0_t2 "$packlab" run "$scene" -o "$work/p0" --force --threads 2 "${p0_sets[@]}"
progress "  $(seconds_of p0_t2) s"
progress "2/7 the same run on 1 thread"
timed p0_t1 "$packlab" run "$scene" -o "$work/p0_t1" --force --threads 1 "${p0_sets[@]}"
same "$work/p0/packing.packing" "$work/p0_t1/packing.packing" "threads 1 and 2"
progress "  $(seconds_of p0_t1) s; packings byte-identical"

# ---- 2. pore_size samples on the fixed packing ------------------------------------------------
progress "3/7 pore_size samples: $samples_list x seeds {$sample_seeds}, reference $samples_ref"
{
    for s in $samples_list; do for seed in $sample_seeds; do echo "samples = $s, seed = $seed"; done; done
    echo "samples = $samples_ref, seed = 1000"
} > "$work/pore_params.txt"
timed pore_size "$metric_tool" "$work/p0/packing.packing" pore_size < "$work/pore_params.txt"
cp "$work/logs/pore_size.log" "$work/pore_size.jsonl"
progress "  $(seconds_of pore_size) s"

# ---- 3. VEM: steps_per_cycle, blow-up criterion, safety, skin (N_S = $ns) --------------------
progress "4/7 VEM steps_per_cycle {$spc_list}, reference $spc_ref, seeds {$seeds}, N_S = N_V = $ns"
: > "$work/vem.tsv"
for spc in $spc_list $spc_ref; do
    for seed in $seeds; do
        vem "spc${spc}_s$seed" protocol.seed=$seed protocol.steps_per_cycle=$spc protocol.blowup_relax_steps=$spc
        printf 'spc\t%s\t%s\tspc%s_s%s\n' "$spc" "$seed" "$spc" "$seed" >> "$work/vem.tsv"
    done
done
progress "5/7 VEM blow-up relaxation criteria (bound $blowup_bound steps) and safety factors {$safety_list}"
for crit in kinetic_energy unbalanced_force; do
    for seed in $seeds; do
        vem "blowup_${crit}_s$seed" protocol.seed=$seed protocol.steps_per_cycle=$spc_base \
            protocol.blowup_relax=\"$crit\" protocol.blowup_relax_steps=$blowup_bound
        printf 'blowup\t%s\t%s\tblowup_%s_s%s\n' "$crit" "$seed" "$crit" "$seed" >> "$work/vem.tsv"
    done
done
for saf in $safety_list; do
    # The same simulated time per stage as the base run at safety 0.2: steps scale as 0.2 / safety.
    steps=$(python3 -c "print(round($spc_base * 0.2 / $saf))")
    for seed in $seeds; do
        vem "safety${saf}_s$seed" protocol.seed=$seed integrator.safety=$saf \
            protocol.steps_per_cycle=$steps protocol.blowup_relax_steps=$steps
        printf 'safety\t%s\t%s\tsafety%s_s%s\n' "$saf" "$seed" "$saf" "$seed" >> "$work/vem.tsv"
    done
done
progress "6/7 Verlet skin {$skin_list} (and 0.2, the base run), seed 1"
first_seed="${seeds%% *}"
for skin in $skin_list; do
    vem "skin${skin}" protocol.seed=$first_seed integrator.skin=$skin \
        protocol.steps_per_cycle=$spc_base protocol.blowup_relax_steps=$spc_base
    same "$work/vem/spc${spc_base}_s$first_seed/packing.packing" "$work/vem/skin${skin}/packing.packing" "skin $skin against 0.2"
done
progress "  every skin gives the byte-identical packing"

# ---- 4. voronoi bins and estimators on every VEM packing -------------------------------------
progress "7/7 voronoi bins {$bins_list} on every VEM packing; energy test of the safety factor"
mkdir -p "$work/voronoi"
for b in $bins_list; do echo "bins = $b"; done > "$work/voronoi_params.txt"
while IFS=$'\t' read -r group setting seed name; do
    timed "voronoi_$name" "$metric_tool" "$work/vem/$name/packing.packing" voronoi < "$work/voronoi_params.txt"
    cp "$work/logs/voronoi_$name.log" "$work/voronoi/$name.jsonl"
done < "$work/vem.tsv"

# ---- 5. the energy error of an undamped run against the safety factor ------------------------
: > "$work/energy.jsonl"
for saf in $energy_safety; do
    timed "energy_$saf" "$energy_tool" "$here/scenes/undamped.toml" --time $energy_time --set integrator.safety=$saf
    cat "$work/logs/energy_$saf.log" >> "$work/energy.jsonl"
    progress "  undamped, safety $saf: $(seconds_of "energy_$saf") s"
done

# ---- 6. the document -------------------------------------------------------------------------
load_end="$(cut -d' ' -f1-3 /proc/loadavg)"
cat > "$work/plan.json" <<EOF
{"mode": "$mode", "p0_ns": $p0_ns, "ns": $ns, "seeds": "$seeds", "spc_list": "$spc_list",
 "spc_ref": $spc_ref, "spc_base": $spc_base, "blowup_bound": $blowup_bound, "safety_list": "$safety_list",
 "skin_list": "$skin_list", "samples_list": "$samples_list", "sample_seeds": "$sample_seeds",
 "samples_ref": $samples_ref, "bins_list": "$bins_list", "energy_safety": "$energy_safety",
 "energy_time": $energy_time, "load_start": "$load_start", "load_end": "$load_end",
 "total_s": $(( $(date +%s) - t_start )), "cpu": "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')",
 "cores": $(nproc), "date": "$(date -u +%Y-%m-%d)", "commit": "$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)",
 "command": "bench/accuracy.sh$( (( quick )) && echo ' --quick')"}
EOF
progress "writing $doc"
python3 "$here/accuracy_report.py" --work "$work" --doc "$doc" --packlab "$packlab" \
    || fail "the report (bench/accuracy_report.py); the runs are in $work"
progress "done in $(( $(date +%s) - t_start )) s: $doc"
