#!/usr/bin/env bash
# packlab against LAMMPS on the same peer workload (shared/bench/peers: dense.data, loose.data),
# the same model (frictionless Hookean K = 1e4, gamma_n = 50, dt 2e-4, skin 0.2) and the same
# number of steps, 1 thread / 1 rank and 2 threads / 2 ranks, run alternately so that a busy
# machine slows both alike. Prints a table per workload and, as its last line,
#   ratio packlab/lammps dense: 1 thread X, 2 threads Y
# Usage: bench/peers.sh [--steps N] [--repeats R] [--build DIR]
#   --steps N    steps per run (default 5000)
#   --repeats R  runs of each configuration; medians are reported (default 3)
#   --build DIR  packlab build folder holding headless/packlab (default ../build from this script)
set -euo pipefail

script_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
steps=5000
repeats=3
build="$script_dir/../build"
while [[ $# -gt 0 ]]; do
    case "$1" in
        --steps) steps="${2:?--steps needs a value}"; shift 2 ;;
        --repeats) repeats="${2:?--repeats needs a value}"; shift 2 ;;
        --build) build="${2:?--build needs a value}"; shift 2 ;;
        -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) echo "peers.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
    esac
done
[[ "$steps" =~ ^[1-9][0-9]*$ ]] || { echo "peers.sh: --steps must be a positive integer" >&2; exit 2; }
[[ "$repeats" =~ ^[1-9][0-9]*$ ]] || { echo "peers.sh: --repeats must be a positive integer" >&2; exit 2; }

packlab="$(cd "$build" 2>/dev/null && pwd || echo "$build")/headless/packlab"
peers="$(cd "$script_dir/../../shared/bench/peers" 2>/dev/null && pwd || true)"
scenes="$script_dir/scenes"
[[ -x "$packlab" ]] || { echo "peers.sh: no packlab binary at $build/headless/packlab; build first" >&2; exit 2; }
[[ -n "$peers" && -f "$peers/lammps_bench.lmp" ]] || {
    echo "peers.sh: the peer workloads ($script_dir/../../shared/bench/peers) are absent" >&2; exit 2; }
command -v lmp >/dev/null || { echo "peers.sh: LAMMPS (lmp) is not installed (Debian package lammps)" >&2; exit 2; }
command -v mpirun >/dev/null || { echo "peers.sh: mpirun is not installed" >&2; exit 2; }

# Peak memory: GNU time's "Maximum resident set size"; for 2 MPI ranks the sum over the ranks
# (each rank is wrapped in its own /usr/bin/time).
timer=""
if [[ -x /usr/bin/time ]]; then timer=/usr/bin/time; fi

work="$(mktemp -d "${TMPDIR:-/tmp}/packlab_peers.XXXXXX")"
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

rss_kb() {  # sum of "Maximum resident set size" over the given GNU time -v reports; n/a if none
    local total=0 found=0 f v
    for f in "$@"; do
        [[ -f "$f" ]] || continue
        v="$(awk -F: '/Maximum resident set size/ {gsub(/ /, "", $2); print $2}' "$f")"
        [[ -n "$v" ]] && { total=$((total + v)); found=1; }
    done
    if [[ $found == 1 ]]; then echo "$total"; else echo "n/a"; fi
}

median() {  # median of the arguments (n/a if any is n/a)
    local v
    for v in "$@"; do [[ "$v" == n/a ]] && { echo n/a; return; }; done
    printf '%s\n' "$@" | sort -g | awk '{a[NR] = $1} END {
        if (NR % 2) print a[(NR + 1) / 2]; else printf "%.10g\n", (a[NR / 2] + a[NR / 2 + 1]) / 2 }'
}

# run_packlab WORKLOAD THREADS TAG [DATA] -> "rate wall contacts ke rss_kb"
run_packlab() {
    local w="$1" t="$2" tag="$3" data="${4:-$peers/$1.data}" out="$work/$3" mem="$work/$3.time"
    # No packing file is written (LAMMPS writes none either): its text would add ~200 B/particle
    # to the peak memory. No report either: rendering it (OSMesa, VTK) is not the engine's memory.
    local cmd=(env OMP_WAIT_POLICY=passive "$packlab" run "$scenes/$w.toml" -o "$out" --threads "$t" --no-report
               --set "relax.steps=$steps" --set "relax.log_every=$steps" --set "relax.check_every=$steps"
               --set "start.packing=\"$data\"" --set "output.formats=[]")
    if [[ -n "$timer" ]]; then cmd=("$timer" -v -o "$mem" "${cmd[@]}"); fi
    if ! "${cmd[@]}" > "$work/$tag.stdout" 2> "$work/$tag.stderr"; then
        echo "peers.sh: packlab failed on $w ($t threads):" >&2; cat "$work/$tag.stderr" >&2; exit 1
    fi
    awk -F, -v rss="$(rss_kb "$mem")" 'NR == 1 {for (k = 1; k <= NF; ++k) c[$k] = k; next}
        $1 == "relax" {print $c["particle_steps_per_s"], $c["wall_s"], $c["contacts"], $c["kinetic_energy_J"], rss}' \
        "$out/stages.csv"
}

# run_lammps WORKLOAD RANKS TAG [DATA] -> "rate wall contacts ke rss_kb"
run_lammps() {
    local w="$1" n="$2" tag="$3" data="${4:-$peers/$1.data}" log="$work/$3.log"
    local lmp_cmd=(lmp -in "$peers/lammps_bench.lmp" -screen none -var data "$data" -var nsteps "$steps"
                   -log "$log")
    local cmd
    if [[ $n == 1 ]]; then
        cmd=("${lmp_cmd[@]}")
        [[ -n "$timer" ]] && cmd=("$timer" -v -o "$work/$tag.time.0" "${cmd[@]}")
    elif [[ -n "$timer" ]]; then
        # One GNU time per rank, so the peak memory is the sum over the ranks.
        cmd=(mpirun -np "$n" --bind-to none bash -c \
             'exec "$0" -v -o "$1.$OMPI_COMM_WORLD_RANK" "${@:2}"' "$timer" "$work/$tag.time" "${lmp_cmd[@]}")
    else
        cmd=(mpirun -np "$n" --bind-to none "${lmp_cmd[@]}")
    fi
    # LAMMPS writes log.lammps-style files into the current folder: run it in the scratch folder.
    if ! (cd "$work" && OMP_NUM_THREADS=1 "${cmd[@]}" > "$work/$tag.stdout" 2> "$work/$tag.stderr"); then
        echo "peers.sh: LAMMPS failed on $w ($n ranks):" >&2; cat "$work/$tag.stderr" "$log" >&2 2>/dev/null; exit 1
    fi
    local files=("$work/$tag.time".*)
    awk -v rss="$(rss_kb "${files[@]}")" '
        /^Step / {thermo = 1; for (k = 1; k <= NF; ++k) c[$k] = k; next}
        thermo && $1 ~ /^[0-9]+$/ {ke = $c["KinEng"]; nc = $c["v_ncont"]}
        /^Loop time of/ {thermo = 0; wall = $4; m = $9; atoms = $12}
        END {if (wall > 0) printf "%.4g %s %s %s %s\n", atoms * m / wall, wall, nc, ke, rss}' "$log"
}

field() { echo "$1" | awk -v k="$2" '{print $k}'; }

# The first N_SMALL particles of WORKLOAD's file, same box, for the fixed part of the memory.
n_small=200
small_data() {
    awk -v n="$n_small" '/^[0-9]+ atoms/ {print n " atoms"; next}
        /^Velocities/ {exit} /^Atoms/ {atoms = 1; print; next}
        atoms && NF >= 7 {if (++k > n) exit} {print}' "$peers/$1.data" > "$work/$1.small.data"
    echo "$work/$1.small.data"
}

lammps_version="$(lmp -h 2>/dev/null | awk '/^Large-scale Atomic/ {print; exit}' || true)"
echo "packlab vs LAMMPS on the peer workloads: $steps steps, median of $repeats, $(nproc) cores"
echo "packlab: $packlab (OMP_WAIT_POLICY=passive); LAMMPS: $(command -v lmp) ${lammps_version:+($lammps_version)}"
echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
if [[ -z "$timer" ]]; then
    echo "memory: n/a (/usr/bin/time is not installed: Debian package 'time')"
fi

declare -A ratio1 ratio2
for w in dense loose; do
    declare -A rows=()
    for ((r = 1; r <= repeats; ++r)); do
        rows[p1]+="$(run_packlab "$w" 1 "$w.p1.$r")"$'\n'
        rows[l1]+="$(run_lammps "$w" 1 "$w.l1.$r")"$'\n'
        rows[p2]+="$(run_packlab "$w" 2 "$w.p2.$r")"$'\n'
        rows[l2]+="$(run_lammps "$w" 2 "$w.l2.$r")"$'\n'
    done
    n="$(awk '/atoms/ {print $1; exit}' "$peers/$w.data")"
    declare -A small=()
    if [[ -n "$timer" ]]; then
        sd="$(small_data "$w")"
        small[p1]="$(steps=10 run_packlab "$w" 1 "$w.p1.small" "$sd")"
        small[l1]="$(steps=10 run_lammps "$w" 1 "$w.l1.small" "$sd")"
        small[p2]="$(steps=10 run_packlab "$w" 2 "$w.p2.small" "$sd")"
        small[l2]="$(steps=10 run_lammps "$w" 2 "$w.l2.small" "$sd")"
    fi
    echo
    echo "$w ($w.data, $n particles, $steps steps; median of $repeats; contacts and KE of the last run)"
    printf '%-18s %12s %8s %9s %9s %13s %9s %8s %8s\n' "" "p-steps/s" "spread" "wall_s" "contacts" "KE" \
        "peak_MB" "B/part" "B/p_incr"
    declare -A med=()
    for key in p1 l1 p2 l2; do
        case $key in
            p1) label="packlab 1 thread" ;; l1) label="LAMMPS 1 rank" ;;
            p2) label="packlab 2 threads" ;; l2) label="LAMMPS 2 ranks" ;;
        esac
        mapfile -t lines < <(printf '%s' "${rows[$key]}" | sed '/^$/d')
        rates=(); walls=(); mems=()
        for l in "${lines[@]}"; do
            rates+=("$(field "$l" 1)"); walls+=("$(field "$l" 2)"); mems+=("$(field "$l" 5)")
        done
        last="${lines[-1]}"
        rate="$(median "${rates[@]}")"; wall="$(median "${walls[@]}")"; mem="$(median "${mems[@]}")"
        med[$key]="$rate"
        # (max - min) / median of the repeats' rates: how noisy this configuration was.
        spread="$(printf '%s\n' "${rates[@]}" | sort -g | awk -v m="$rate" 'NR == 1 {lo = $1} {hi = $1}
            END {printf "%.0f%%", 100 * (hi - lo) / m}')"
        mb=n/a; bpp=n/a; incr=n/a
        if [[ "$mem" != n/a ]]; then
            mb="$(awk -v m="$mem" 'BEGIN {printf "%.1f", m / 1024}')"
            bpp="$(awk -v m="$mem" -v n="$n" 'BEGIN {printf "%.0f", m * 1024 / n}')"
            m0="$(field "${small[$key]:-n/a}" 5)"
            [[ -n "$m0" && "$m0" != n/a ]] && incr="$(awk -v m="$mem" -v m0="$m0" -v n="$n" -v n0="$n_small" \
                'BEGIN {printf "%.0f", (m - m0) * 1024 / (n - n0)}')"
        fi
        printf '%-18s %12.3e %8s %9.2f %9s %13.6g %9s %8s %8s\n' "$label" "$rate" "$spread" "$wall" \
            "$(field "$last" 3)" "$(field "$last" 4)" "$mb" "$bpp" "$incr"
    done
    ratio1[$w]="$(awk -v a="${med[p1]}" -v b="${med[l1]}" 'BEGIN {printf "%.2f", a / b}')"
    ratio2[$w]="$(awk -v a="${med[p2]}" -v b="${med[l2]}" 'BEGIN {printf "%.2f", a / b}')"
    echo "packlab/LAMMPS p-steps/s: 1 thread ${ratio1[$w]}, 2 threads ${ratio2[$w]}"
    unset rows med small
done
echo
echo "spread: (max - min) / median of the repeats' p-steps/s; wall_s: the timed loop (packlab: relax stage;"
echo "LAMMPS: Loop time), without reading the file and building the first neighbour list."
echo "peak_MB: peak resident memory of the whole run (2 ranks: summed over ranks), B/part: that over the"
echo "particle count; at 16000 particles it is dominated by the fixed cost of the binaries and libraries."
echo "B/p_incr: (peak - peak of a $n_small-particle run of the same file, box and model) / extra particles,"
echo "the memory that grows with the particle count."
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "ratio packlab/lammps dense: 1 thread ${ratio1[dense]}, 2 threads ${ratio2[dense]}"
