#!/usr/bin/env bash
# The GUI's slice redraw rate on an 8000-particle packing (ms per slider move), under Xvfb, as a
# user dragging the slider sees it. Usage: bash bench/gui_slice.sh [BUILD_DIR]
set -euo pipefail
build="${1:-build}"
exec xvfb-run -a -s "-screen 0 1280x1024x24" env OMP_WAIT_POLICY=passive XDG_CONFIG_HOME="$build/tests/gui/config" \
  "$build/gui/test_gui" bench_slice_redraw_8000
