#!/usr/bin/env bash
# How packlab grows with N (issue 13 item 7, issue 16): the peer workload shared/bench/peers/dense.data
# (16000 jammed bidisperse spheres) replicated k x k x k times at the same density, and at each size
#   - the engine: time per step and peak memory of `packlab run bench/scenes/dense.toml`
#     (--no-report, no packing written, as bench/peers.sh runs it), on 1 thread, and beside it
#     LAMMPS on the same file and steps (shared/bench/peers/lammps_bench.lmp, 1 rank, as peers.sh
#     runs it; --no-lammps to skip), with each engine's time per particle-step relative to its
#     own at the smallest size (1.00 everywhere is linear growth);
#   - each metric: time and peak memory of `packlab analyze PACKING --metric NAME` (its default
#     parameters, all cores, or each thread count of --threads, with whether its results.json and
#     CSVs are byte-identical to those of the first thread count).
# Prints one table per part, with bytes per particle; the per-step time should grow linearly.
# Usage: bench/scaling.sh [--sizes "1 2 4"] [--steps N] [--metrics "coordination ..."] [--threads "1 2"]
#                         [--no-lammps] [--build DIR]
#   --sizes    the replication factors k (N = 16000 k^3; default "1 2 4": 16000, 128000, 1024000)
#   --steps    engine steps per size (default 200)
#   --metrics  the metrics to time (default: every metric `packlab list` shows); "" for none
#   --threads  run each metric with OMP_NUM_THREADS = each of these (default: all cores, once)
#   --no-lammps  the engine table without the LAMMPS columns (they need lmp, Debian package lammps)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="$here/../build"
sizes="1 2 4"
steps=200
metrics="-"
threads=""
lammps=yes
while [[ $# -gt 0 ]]; do
    case "$1" in
        --sizes) sizes="$2"; shift 2 ;;
        --steps) steps="$2"; shift 2 ;;
        --metrics) metrics="$2"; shift 2 ;;
        --threads) threads="$2"; shift 2 ;;
        --no-lammps) lammps=no; shift ;;
        --build) build="$2"; shift 2 ;;
        -h|--help) sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) echo "scaling.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
    esac
done
packlab="$(cd "$build" && pwd)/headless/packlab"
data="$here/../../shared/bench/peers/dense.data"
[[ -x "$packlab" ]] || { echo "scaling.sh: no packlab at $packlab; build first" >&2; exit 2; }
[[ -f "$data" ]] || { echo "scaling.sh: the peer workload $data is absent" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "scaling.sh: /usr/bin/time is needed (Debian package time)" >&2; exit 2; }
deck="$here/../../shared/bench/peers/lammps_bench.lmp"
if [[ "$lammps" == yes ]]; then
    command -v lmp >/dev/null || { echo "scaling.sh: lmp is needed for the LAMMPS columns (Debian package lammps; or --no-lammps)" >&2; exit 2; }
    [[ -f "$deck" ]] || { echo "scaling.sh: the peer deck $deck is absent (or --no-lammps)" >&2; exit 2; }
fi
if [[ "$metrics" == "-" ]]; then
    metrics="$("$packlab" list 2>/dev/null | awk '/^[a-z]/ {in_m = ($1 == "metrics:"); next} in_m {print $1}' | tr '\n' ' ')"
fi
work="$(mktemp -d "${TMPDIR:-/tmp}/packlab_scaling.XXXXXX")"
trap 'rm -rf "$work"' EXIT

# replicate K -> a LAMMPS data file of dense.data's atoms copied K^3 times (ids renumbered).
replicate() { python3 "$here/replicate_peer.py" "$data" "$1" "$work/dense-x$1.data"; }

peak_mb() { awk -F: '/Maximum resident set size/ {gsub(/ /, "", $2); printf "%.1f", $2 / 1024}' "$1"; }
cpu_s() { awk -F: '/User time/ {u = $2} /System time/ {s = $2} END {printf "%.1f", u + s}' "$1"; }
wall_s() { awk '/Elapsed \(wall clock\)/ {n = split($NF, t, ":"); s = 0; for (k = 1; k <= n; ++k) s = s * 60 + t[k]; printf "%.1f", s}' "$1"; }

echo "packlab scaling on dense.data replicated: sizes k = $sizes (N = 16000 k^3), $(nproc) cores"
echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
declare -a files
for k in $sizes; do replicate "$k"; files+=("$work/dense-x$k.data"); done

echo
echo "engine: $steps steps of bench/scenes/dense.toml, 1 thread (relax stage's own timing; peak memory of the process)"
[[ "$lammps" == no ]] || echo "        beside LAMMPS: lammps_bench.lmp on the same file and steps, 1 rank (its loop time; peak memory of lmp)"
echo "growth: time per particle-step relative to the same engine's at the smallest size (1.00 = linear in N)"
if [[ "$lammps" == yes ]]; then
    printf '%-9s %12s %8s %10s %10s %10s %10s %12s %8s %10s %7s\n' N "p-steps/s" growth "us/step" \
        "peak_MB" "B/part" "B/p_incr" "lmp_p-st/s" "lmp_grw" "lmp_MB" ratio
else
    printf '%-9s %12s %8s %10s %10s %10s %10s\n' N "p-steps/s" growth "us/step" "peak_MB" "B/part" "B/p_incr"
fi
first_n=""; first_mb=""; first_rate=""; first_lrate=""
for k in $sizes; do
    f="$work/dense-x$k.data"; n=$((16000 * k * k * k)); out="$work/run-x$k"
    /usr/bin/time -v -o "$work/run-x$k.time" env OMP_WAIT_POLICY=passive "$packlab" run "$here/scenes/dense.toml" \
        -o "$out" --threads 1 --no-report --set "relax.steps=$steps" --set "relax.log_every=$steps" \
        --set "relax.check_every=$steps" --set "start.packing=\"$f\"" --set "output.formats=[]" \
        > "$work/run-x$k.log" 2>&1 || { echo "scaling.sh: packlab run failed at N = $n:" >&2; tail -5 "$work/run-x$k.log" >&2; exit 1; }
    mb="$(peak_mb "$work/run-x$k.time")"
    rate="$(awk -F, 'NR == 1 {for (k = 1; k <= NF; ++k) c[$k] = k; next}
        $1 == "relax" {print $c["particle_steps_per_s"]}' "$out/stages.csv")"
    [[ -n "$first_n" ]] || { first_n="$n"; first_mb="$mb"; first_rate="$rate"; }
    incr="$(awk -v n="$n" -v mb="$mb" -v n0="$first_n" -v mb0="$first_mb" \
        'BEGIN {print (n > n0 ? sprintf("%.0f", (mb - mb0) * 1048576 / (n - n0)) : "-")}')"
    row="$(awk -v n="$n" -v mb="$mb" -v rate="$rate" -v r0="$first_rate" -v incr="$incr" \
        'BEGIN {printf "%-9d %12.4g %8.2f %10.1f %10s %10.0f %10s", n, rate, r0 / rate, 1e6 * n / rate, mb, mb * 1048576 / n, incr}')"
    if [[ "$lammps" == yes ]]; then
        # LAMMPS writes log.lammps into the current folder: run it in the scratch folder.
        (cd "$work" && OMP_NUM_THREADS=1 /usr/bin/time -v -o "$work/lmp-x$k.time" lmp -in "$deck" -screen none \
            -var data "$f" -var nsteps "$steps" -log "$work/lmp-x$k.log" > "$work/lmp-x$k.stdout" 2>&1) ||
            { echo "scaling.sh: LAMMPS failed at N = $n:" >&2; tail -5 "$work/lmp-x$k.log" >&2; exit 1; }
        lrate="$(awk '/^Loop time of/ {wall = $4; m = $9; atoms = $12} END {if (wall > 0) printf "%.6g", atoms * m / wall}' "$work/lmp-x$k.log")"
        [[ -n "$lrate" ]] || { echo "scaling.sh: no loop time in LAMMPS's log at N = $n ($work/lmp-x$k.log)" >&2; exit 1; }
        [[ -n "$first_lrate" ]] || first_lrate="$lrate"
        row+="$(awk -v l="$lrate" -v l0="$first_lrate" -v mb="$(peak_mb "$work/lmp-x$k.time")" -v rate="$rate" \
            'BEGIN {printf " %12.4g %8.2f %10s %7.2f", l, l0 / l, mb, rate / l}')"
    fi
    echo "$row"
done
echo "B/p_incr: (peak - peak at the smallest size) / extra particles, the memory that grows with N"
[[ "$lammps" == no ]] || echo "ratio: packlab's p-steps/s over LAMMPS's at that size"

[[ -n "${metrics// /}" ]] || exit 0
echo
echo "metrics: packlab analyze PACKING --metric NAME (default parameters, ${threads:-$(nproc)} threads); CPU = user + system"
echo "same: results.json and every CSV byte-identical to the run on the first thread count"
printf '%-22s %-9s %7s %10s %10s %10s %10s %5s\n' metric N threads wall_s CPU_s peak_MB B/part same
for m in $metrics; do
    for k in $sizes; do
        f="$work/dense-x$k.data"; n=$((16000 * k * k * k)); first=""
        for t in ${threads:-$(nproc)}; do
            out="$work/an-$m-x$k-t$t"
            if ! /usr/bin/time -v -o "$out.time" env OMP_NUM_THREADS="$t" "$packlab" analyze "$f" --metric "$m" \
                    -o "$out" > "$out.log" 2>&1; then
                printf '%-22s %-9d %7s %s\n' "$m" "$n" "$t" "failed: $(tail -1 "$out.log")"
                continue
            fi
            same="-"
            if [[ -z "$first" ]]; then first="$out"
            else
                same=yes
                for g in "$first"/*; do cmp -s "$g" "$out/$(basename "$g")" || same=NO; done
                [[ "$(ls "$first" | wc -l)" == "$(ls "$out" | wc -l)" ]] || same=NO
            fi
            mb="$(peak_mb "$out.time")"
            printf '%-22s %-9d %7s %10s %10s %10s %10.0f %5s\n' "$m" "$n" "$t" "$(wall_s "$out.time")" \
                "$(cpu_s "$out.time")" "$mb" "$(awk -v mb="$mb" -v n="$n" 'BEGIN {print mb * 1048576 / n}')" "$same"
        done
        # One size's outputs at a time: 1e6 particles' CSVs are tens of MB per run.
        [[ -z "$first" ]] || rm -rf "$work"/an-"$m"-x"$k"-t*
    done
done
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
