#!/usr/bin/env bash
# The GUI's cancel latency: Cancel clicked at varied points of a real run's blow-up and cycles,
# the time until the Run tab's status says "Cancelled" (ms), under Xvfb, with the machine's load
# before and after (a loaded machine stretches it). Usage:
#   bash bench/gui_cancel.sh [BUILD_DIR [SCENE [TRIALS]]]   (default build, scenes/quick.toml, 6)
set -euo pipefail
build="${1:-build}"
here="$(cd "$(dirname "$0")/.." && pwd)"
scene="${2:-$here/scenes/quick.toml}"
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
xvfb-run -a -s "-screen 0 1280x1024x24" env OMP_WAIT_POLICY=passive XDG_CONFIG_HOME="$build/tests/gui/config" \
  PACKLAB_GUI_BENCH_CANCEL_SCENE="$scene" PACKLAB_GUI_BENCH_CANCEL_TRIALS="${3:-6}" \
  "$build/gui/test_gui" bench_cancel_latency 2>&1 | grep -E "trial|latency|FAIL|Loc"
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
