// A packing as VTK XML PolyData (.vtp), for ParaView and other VTK readers: one point per
// particle (a vertex cell each) with point arrays radius, species, id and every column of every
// per-particle metric series (first column "id", one row per particle), named
// METRIC/SERIES:COLUMN as the front ends' "colour by" choices. In packlab_render, so that packlab
// (through its rendering module) and packlab-gui write the same files by one implementation.
#pragma once
#include <string>

#include "packlab/packing.hpp"
#include "packlab/scene.hpp"

namespace packlab::render {

// Writes `packing` (positions and radii in its own length unit, centres wrapped into the box) to
// `vtp_path` with vtkXMLPolyDataWriter, through a temporary file renamed into place, so a failure
// leaves any existing file untouched. `results_json` ("" = none) adds the per-particle series of
// that results.json. UserError when a series misses a particle or the file cannot be written.
void write_vtp(const Packing& packing, const std::string& results_json, const std::string& vtp_path);

// A run's "vtk" output ([output] formats, scene.hpp's vtk_output_format): write_vtp of the run's
// final packing to vtk_output_path(scene, out_dir), with out_dir/results.json's per-particle
// series when the scene has [[metric]]s (call it once they are written). Returns the file
// written, or "" when the scene does not ask for "vtk". Throws as write_vtp. Every front end
// that completes a run calls it: packlab run, study and import (headless/vtk_output.hpp, through
// the rendering module) and packlab-gui's runs.
std::string write_run_vtp(const Scene& scene, const Packing& packing, const std::string& out_dir);

}  // namespace packlab::render
