// A packing as VTK XML PolyData (.vtp), for ParaView and other VTK readers: one point per
// particle (a vertex cell each) with point arrays radius, species, id and every column of every
// per-particle metric series (first column "id", one row per particle), named
// METRIC/SERIES:COLUMN as the front ends' "colour by" choices. Part of the rendering module.
#pragma once
#include <string>

#include "packlab/packing.hpp"

namespace packlab::headless {

// Writes `packing` (positions and radii in its own length unit, centres wrapped into the box) to
// `vtp_path` with vtkXMLPolyDataWriter, through a temporary file renamed into place, so a failure
// leaves any existing file untouched. `results_json` ("" = none) adds the per-particle series of
// that results.json. UserError when a series misses a particle or the file cannot be written.
void write_vtp(const Packing& packing, const std::string& results_json, const std::string& vtp_path);

}  // namespace packlab::headless
