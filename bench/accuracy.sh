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
#   VEM blowup_mass_scaling      the voids' mass scaled during the blow-up, and fewer blow-up steps
# Every VEM knob except blowup_mass_scaling runs with blowup_mass_scaling = "none" (the paper's
# masses), so its reference is the paper-faithful protocol.
# Usage: bench/accuracy.sh [--quick] [--only KNOBS] [--build DIR] [--work DIR] [--doc FILE]
#   --quick   a much smaller plan (a minute or two), for smoke tests; writes WORK/accuracy.md
#             unless --doc is given (the full run writes docs/accuracy.md)
#   --only    re-measure these knobs only (comma-separated: samples, voronoi, steps_per_cycle,
#             blowup_relax, safety, skin, threads, blowup_mass_scaling), with the runs they need (the
#             VEM knobs: the reference and the base setting); their sections replace the same
#             sections of the existing document, the rest of it is kept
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
only=""
while [[ $# -gt 0 ]]; do
    case "$1" in
        --quick) quick=1; shift ;;
        --build) build="$(cd "$2" && pwd)"; shift 2 ;;
        --work) work="$2"; shift 2 ;;
        --doc) doc="$2"; shift 2 ;;
        --only) only="$2"; shift 2 ;;
        -h|--help) sed -n '2,31p' "$0"; exit 0 ;;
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
knobs="samples voronoi steps_per_cycle blowup_relax safety skin threads blowup_mass_scaling"
for k in ${only//,/ }; do
    [[ " $knobs " == *" $k "* ]] || { echo "accuracy.sh: --only $k: unknown knob (one of: $knobs)" >&2; exit 2; }
done
# want KNOB: whether this run measures KNOB (every knob without --only).
want() { [[ -z "$only" || ",$only," == *",$1,"* ]]; }
want_any() { local k; for k in "$@"; do want "$k" && return 0; done; return 1; }

# ---- The plan ---------------------------------------------------------------------------------
if (( quick )); then
    mode=quick
    p0_ns=250                         # the fixed packing of the pore_size knob (quick scene, N_V = N_S)
    ns=150                            # N_S (= N_V) of the many-seed VEM sweeps
    seeds="1 2 3"
    spc_list="500 1000"; spc_ref=2000; spc_base=1000
    blowup_bound=2000
    bms_relax_list="200 1000"         # blow-up relaxation steps of the mass-scaling knob (1000 = base)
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
    bms_relax_list="1000 5000"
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
    local kv scaling='protocol.blowup_mass_scaling="none"'
    for kv in "$@"; do
        sets+=(--set "$kv")
        [[ "$kv" == protocol.blowup_mass_scaling=* ]] && scaling=""
    done
    [[ -n "$scaling" ]] && sets+=(--set "$scaling")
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
if want_any samples threads; then
progress "1/7 the fixed packing: quick scene, N_S = N_V = $p0_ns, 2 threads"
timed p0_t2 "$packlab" run "$scene" -o "$work/p0" --force --threads 2 "${p0_sets[@]}"
progress "  $(seconds_of p0_t2) s"
progress "2/7 the same run on 1 thread"
timed p0_t1 "$packlab" run "$scene" -o "$work/p0_t1" --force --threads 1 "${p0_sets[@]}"
same "$work/p0/packing.packing" "$work/p0_t1/packing.packing" "threads 1 and 2"
progress "  $(seconds_of p0_t1) s; packings byte-identical"
fi

# ---- 2. pore_size samples on the fixed packing ------------------------------------------------
if want samples; then
progress "3/7 pore_size samples: $samples_list x seeds {$sample_seeds}, reference $samples_ref"
{
    for s in $samples_list; do for seed in $sample_seeds; do echo "samples = $s, seed = $seed"; done; done
    echo "samples = $samples_ref, seed = 1000"
} > "$work/pore_params.txt"
timed pore_size "$metric_tool" "$work/p0/packing.packing" pore_size < "$work/pore_params.txt"
cp "$work/logs/pore_size.log" "$work/pore_size.jsonl"
progress "  $(seconds_of pore_size) s"
fi

# ---- 3. VEM: steps_per_cycle, blow-up criterion, safety, skin (N_S = $ns) --------------------
: > "$work/vem.tsv"
# The VEM knobs compare with the reference and (all but steps_per_cycle) with the base setting.
spc_runs=""
if want steps_per_cycle; then spc_runs="$spc_list $spc_ref"
elif want_any voronoi blowup_relax safety skin blowup_mass_scaling; then spc_runs="$spc_base $spc_ref"; fi
[[ -n "$spc_runs" ]] && progress "4/7 VEM steps_per_cycle {$spc_runs}, seeds {$seeds}, N_S = N_V = $ns"
for spc in $spc_runs; do
    for seed in $seeds; do
        vem "spc${spc}_s$seed" protocol.seed=$seed protocol.steps_per_cycle=$spc protocol.blowup_relax_steps=$spc
        printf 'spc\t%s\t%s\tspc%s_s%s\n' "$spc" "$seed" "$spc" "$seed" >> "$work/vem.tsv"
    done
done
want_any blowup_relax safety &&
    progress "5/7 VEM blow-up relaxation criteria (bound $blowup_bound steps) and safety factors {$safety_list}"
want blowup_relax && for crit in kinetic_energy unbalanced_force; do
    for seed in $seeds; do
        vem "blowup_${crit}_s$seed" protocol.seed=$seed protocol.steps_per_cycle=$spc_base \
            protocol.blowup_relax=\"$crit\" protocol.blowup_relax_steps=$blowup_bound
        printf 'blowup\t%s\t%s\tblowup_%s_s%s\n' "$crit" "$seed" "$crit" "$seed" >> "$work/vem.tsv"
    done
done
want safety && for saf in $safety_list; do
    # The same simulated time per stage as the base run at safety 0.2: steps scale as 0.2 / safety.
    steps=$(python3 -c "print(round($spc_base * 0.2 / $saf))")
    for seed in $seeds; do
        vem "safety${saf}_s$seed" protocol.seed=$seed integrator.safety=$saf \
            protocol.steps_per_cycle=$steps protocol.blowup_relax_steps=$steps
        printf 'safety\t%s\t%s\tsafety%s_s%s\n' "$saf" "$seed" "$saf" "$seed" >> "$work/vem.tsv"
    done
done
first_seed="${seeds%% *}"
if want skin; then
progress "6/7 Verlet skin {$skin_list} (and 0.2, the base run), seed 1"
for skin in $skin_list; do
    vem "skin${skin}" protocol.seed=$first_seed integrator.skin=$skin \
        protocol.steps_per_cycle=$spc_base protocol.blowup_relax_steps=$spc_base
    same "$work/vem/spc${spc_base}_s$first_seed/packing.packing" "$work/vem/skin${skin}/packing.packing" "skin $skin against 0.2"
done
progress "  every skin gives the byte-identical packing"
fi
if want blowup_mass_scaling; then
    # The voids' mass scaled during the blow-up ("voids": the same simulated time in fewer steps), and
    # fewer blow-up relaxation steps, at the base steps per cycle; "none" at the base relaxation is the
    # base run. blowup_relax_steps counts steps at the true masses either way.
    progress "VEM blowup_mass_scaling {none voids} x blowup_relax_steps {$bms_relax_list}, $spc_base steps per cycle"
    for scaling in none voids; do
        for br in $bms_relax_list; do
            [[ "$scaling" == none && "$br" == "$spc_base" ]] && continue
            for seed in $seeds; do
                vem "bms_${scaling}_${br}_s$seed" protocol.seed=$seed protocol.steps_per_cycle=$spc_base \
                    protocol.blowup_relax_steps=$br protocol.blowup_mass_scaling=\"$scaling\"
                printf 'bms\t%s\t%s\tbms_%s_%s_s%s\n' "${scaling}_$br" "$seed" "$scaling" "$br" "$seed" >> "$work/vem.tsv"
            done
        done
    done
    # The knob's run (below parallel_threshold: one thread) again with every loop on 2 threads: the
    # packings must be byte-identical.
    timed "bms_voids_t2" "$packlab" run "$scene" -o "$work/vem/bms_voids_t2" --force --threads 2 \
        --set protocol.n_structural=$ns --set protocol.n_void=$ns --set 'output.formats=["native"]' \
        --set protocol.seed=$first_seed --set protocol.steps_per_cycle=$spc_base \
        --set protocol.blowup_relax_steps=$spc_base --set 'protocol.blowup_mass_scaling="voids"' \
        --set integrator.parallel_threshold=1
    same "$work/vem/bms_voids_${spc_base}_s$first_seed/packing.packing" "$work/vem/bms_voids_t2/packing.packing" \
        "blowup_mass_scaling voids, threads 2 against the knob's run"
    progress "  blowup_mass_scaling voids: byte-identical on 2 threads with every loop parallel"
fi

# ---- 4. voronoi bins and estimators on every VEM packing -------------------------------------
if want voronoi; then
progress "7/7 voronoi bins {$bins_list} on every VEM packing"
mkdir -p "$work/voronoi"
for b in $bins_list; do echo "bins = $b"; done > "$work/voronoi_params.txt"
while IFS=$'\t' read -r group setting seed name; do
    timed "voronoi_$name" "$metric_tool" "$work/vem/$name/packing.packing" voronoi < "$work/voronoi_params.txt"
    cp "$work/logs/voronoi_$name.log" "$work/voronoi/$name.jsonl"
done < "$work/vem.tsv"
fi

# ---- 5. the energy error of an undamped run against the safety factor ------------------------
: > "$work/energy.jsonl"
want safety && for saf in $energy_safety; do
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
 "energy_time": $energy_time, "bms_relax_list": "$bms_relax_list", "only": "$only", "load_start": "$load_start", "load_end": "$load_end",
 "total_s": $(( $(date +%s) - t_start )), "cpu": "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')",
 "cores": $(nproc), "date": "$(date -u +%Y-%m-%d)", "commit": "$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)",
 "command": "bench/accuracy.sh$( (( quick )) && echo ' --quick')$([[ -n "$only" ]] && echo " --only $only")"}
EOF
progress "writing $doc"
python3 "$here/accuracy_report.py" --work "$work" --doc "$doc" --packlab "$packlab" \
    || fail "the report (bench/accuracy_report.py); the runs are in $work"
progress "done in $(( $(date +%s) - t_start )) s: $doc"
