#!/usr/bin/env bash
# The GUI on large packings (issue 15): the peer workload shared/bench/peers/dense.data (16000
# spheres) replicated k^3 times at the same density (bench/replicate_peer.py), opened in
# packlab-gui's window under Xvfb, and per size: the load time (open + first 3D frame), the peak
# memory, the 3D frame while dragging and after, the slice's first frame, slider move and zoom.
# Wall and CPU seconds per frame; the CPU time is the process's (llvmpipe's threads included),
# the number to quote on a loaded machine. Usage: bash bench/gui_large.sh [--sizes "2 4"] [BUILD_DIR]
#   --sizes  the replication factors k (N = 16000 k^3; default "2 4": 128000 and 1024000)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
sizes="2 4"
build="$here/../build"
while [[ $# -gt 0 ]]; do
    case "$1" in
        --sizes) sizes="$2"; shift 2 ;;
        -h|--help) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        -*) echo "gui_large.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
        *) build="$1"; shift ;;
    esac
done
build="$(cd "$build" && pwd)"
data="$here/../../shared/bench/peers/dense.data"
[[ -x "$build/gui/test_gui" ]] || { echo "gui_large.sh: no $build/gui/test_gui; build first" >&2; exit 2; }
[[ -f "$data" ]] || { echo "gui_large.sh: the peer workload $data is absent" >&2; exit 2; }
work="$(mktemp -d "${TMPDIR:-/tmp}/packlab_gui_large.XXXXXX")"
trap 'rm -rf "$work"' EXIT
echo "packlab-gui on dense.data replicated k = $sizes; $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
for k in $sizes; do
    python3 "$here/replicate_peer.py" "$data" "$k" "$work/dense-x$k.data"
    PACKLAB_GUI_LARGE_PACKING="$work/dense-x$k.data" \
      xvfb-run -a -s "-screen 0 1280x1024x24" env OMP_WAIT_POLICY=passive XDG_CONFIG_HOME="$build/tests/gui/config" \
      "$build/gui/test_gui" bench_large_packing 2>&1 | grep -E "^QINFO|FAIL|SKIP" | sed 's/^QINFO *: *GuiTest::bench_large_packing() //'
    rm -f "$work/dense-x$k.data"
done
