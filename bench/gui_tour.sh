#!/usr/bin/env bash
# Opens a run folder in packlab-gui under Xvfb, goes through every tab and exports each as PNG:
# a look at the GUI on a real run. Usage: bash bench/gui_tour.sh RUN_DIR OUT_DIR [BUILD_DIR]
set -euo pipefail
run="${1:?usage: gui_tour.sh RUN_DIR OUT_DIR [BUILD_DIR]}"
out="${2:?usage: gui_tour.sh RUN_DIR OUT_DIR [BUILD_DIR]}"
build="${3:-build}"
PACKLAB_GUI_TOUR_RUN="$(realpath "$run")" PACKLAB_GUI_TOUR_OUT="$(realpath -m "$out")" \
  exec xvfb-run -a -s "-screen 0 1280x1024x24" env OMP_WAIT_POLICY=passive XDG_CONFIG_HOME="$build/tests/gui/config" \
  "$build/gui/test_gui" tour_of_a_run_folder
