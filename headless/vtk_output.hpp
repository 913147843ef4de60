// A run's "vtk" output ([output] formats, scene.hpp's vtk_output_format): NAME.vtp beside the
// packing files, written through the rendering module (VTK) once the run's metrics are in
// results.json, so that it carries their per-particle series. Every command that completes a run
// folder calls it: run (also each run of a study) and import (also run --engine).
#pragma once
#include <string>

#include "packlab/packing.hpp"
#include "packlab/scene.hpp"

namespace packlab::headless {

// Writes vtk_output_path(scene, out_dir) from `packing` (the run's final packing, SI) and
// out_dir/results.json (when the scene has [[metric]]s), or does nothing when the scene does not
// ask for "vtk". Returns 0, or, when the .vtp cannot be written (no rendering module, a full disk),
// prints one line on stderr naming the file and why and returns the exit code (4 for an I/O error);
// the run's other outputs stay as they are, and no partial .vtp is left.
int write_vtk_output(const Scene& scene, const Packing& packing, const std::string& out_dir);

}  // namespace packlab::headless
