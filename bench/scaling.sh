#!/usr/bin/env bash
# How packlab grows with N (issue 13 item 7, issue 16): the peer workload shared/bench/peers/dense.data
# (16000 jammed bidisperse spheres) replicated k x k x k times at the same density, and at each size
#   - the engine: time per step and peak memory of `packlab run bench/scenes/dense.toml`
#     (--no-report, no packing written, as bench/peers.sh runs it), on 1 thread;
#   - each metric: time and peak memory of `packlab analyze PACKING --metric NAME` (its default
#     parameters, all cores, or each thread count of --threads, with whether its results.json and
#     CSVs are byte-identical to those of the first thread count).
# Prints one table per part, with bytes per particle; the per-step time should grow linearly.
# Usage: bench/scaling.sh [--sizes "1 2 4"] [--steps N] [--metrics "coordination ..."] [--threads "1 2"] [--build DIR]
#   --sizes    the replication factors k (N = 16000 k^3; default "1 2 4": 16000, 128000, 1024000)
#   --steps    engine steps per size (default 200)
#   --metrics  the metrics to time (default: every metric `packlab list` shows); "" for none
#   --threads  run each metric with OMP_NUM_THREADS = each of these (default: all cores, once)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="$here/../build"
sizes="1 2 4"
steps=200
metrics="-"
threads=""
while [[ $# -gt 0 ]]; do
    case "$1" in
        --sizes) sizes="$2"; shift 2 ;;
        --steps) steps="$2"; shift 2 ;;
        --metrics) metrics="$2"; shift 2 ;;
        --threads) threads="$2"; shift 2 ;;
        --build) build="$2"; shift 2 ;;
        -h|--help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) echo "scaling.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
    esac
done
packlab="$(cd "$build" && pwd)/headless/packlab"
data="$here/../../shared/bench/peers/dense.data"
[[ -x "$packlab" ]] || { echo "scaling.sh: no packlab at $packlab; build first" >&2; exit 2; }
[[ -f "$data" ]] || { echo "scaling.sh: the peer workload $data is absent" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "scaling.sh: /usr/bin/time is needed (Debian package time)" >&2; exit 2; }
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
printf '%-9s %12s %12s %10s %10s %10s %10s\n' N "p-steps/s" "us/step" "peak_MB" "B/part" "B/p_incr" "wall_s"
first_n=""; first_mb=""
for k in $sizes; do
    f="$work/dense-x$k.data"; n=$((16000 * k * k * k)); out="$work/run-x$k"
    /usr/bin/time -v -o "$work/run-x$k.time" env OMP_WAIT_POLICY=passive "$packlab" run "$here/scenes/dense.toml" \
        -o "$out" --threads 1 --no-report --set "relax.steps=$steps" --set "relax.log_every=$steps" \
        --set "relax.check_every=$steps" --set "start.packing=\"$f\"" --set "output.formats=[]" \
        > "$work/run-x$k.log" 2>&1 || { echo "scaling.sh: packlab run failed at N = $n:" >&2; tail -5 "$work/run-x$k.log" >&2; exit 1; }
    mb="$(peak_mb "$work/run-x$k.time")"
    [[ -n "$first_n" ]] || { first_n="$n"; first_mb="$mb"; }
    awk -F, -v n="$n" -v mb="$mb" -v n0="$first_n" -v mb0="$first_mb" -v steps="$steps" \
        -v wall="$(wall_s "$work/run-x$k.time")" '
        NR == 1 {for (k = 1; k <= NF; ++k) c[$k] = k; next}
        $1 == "relax" {incr = n > n0 ? sprintf("%.0f", (mb - mb0) * 1048576 / (n - n0)) : "-"
                       printf "%-9d %12.4g %12.1f %10s %10.0f %10s %10s\n", n, $c["particle_steps_per_s"],
                       1e6 * $c["wall_s"] / steps, mb, mb * 1048576 / n, incr, wall}' "$out/stages.csv"
done
echo "B/p_incr: (peak - peak at the smallest size) / extra particles, the memory that grows with N"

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
