#!/usr/bin/env bash
# The method's main trend (METHOD.md s.4.4): at Phi_S = 0.40, fewer voids give a more
# heterogeneous structure, so a and I_df rise and k falls as N_V drops from 2 N_S to N_S / 8.
# Runs scenes/quick.toml (N_S = 1000) for each N_V and prints one row per run.
# Usage: bench/doh_trend.sh [--build DIR] [--out DIR] [--steps N]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="$here/../build"
out="$here/../out/trend"
steps=5000
while [[ $# -gt 0 ]]; do
    case "$1" in
        --build) build="$2"; shift 2 ;;
        --out) out="$2"; shift 2 ;;
        --steps) steps="$2"; shift 2 ;;
        *) echo "doh_trend.sh: unknown option $1" >&2; exit 2 ;;
    esac
done
packlab="$build/headless/packlab"
mkdir -p "$out"
[[ -x "$packlab" ]] || { echo "doh_trend.sh: build first (no $packlab)" >&2; exit 2; }

# value METRIC SCALAR FILE: the "value" of one scalar in results.json.
value() {
    awk -v metric="\"$1\":" -v key="\"$2\":" '
        $1 == metric { inside = 1; next }
        inside && $1 == key { sub(/.*"value": /, ""); sub(/,.*/, ""); print; exit }
        inside && /^  }/ { inside = 0 }' "$3"
}

printf '%-8s %-10s %-10s %-10s %-10s %-8s %-10s\n' N_V a a_err I_df k CN max_overlap
for nv in 2000 1000 500 250 125; do
    dir="$out/nv$nv"
    "$packlab" run "$here/../scenes/quick.toml" --set protocol.n_void=$nv --set protocol.steps_per_cycle=$steps \
        -o "$dir" --force > "$dir.log" 2>&1 || { echo "N_V = $nv failed: see $dir.log" >&2; continue; }
    r="$dir/results.json"
    printf '%-8s %-10.4f %-10.5f %-10.3f %-10s %-8.3f %-10.4f\n' "$nv" "$(value pore_size a "$r")" \
        "$(awk -v key='"a":' '$1 == key { sub(/.*"error": /, ""); sub(/,.*/, ""); print; exit }' "$r")" \
        "$(value density_fluctuation I_df "$r")" "$(printf "%.3f" "$(value voronoi k "$r")" 2>/dev/null || echo n/a)" \
        "$(value coordination cn "$r")" "$(value coordination max_overlap "$r")"
done
