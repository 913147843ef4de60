// Writing metric results: results.json (every scalar with its error and unit, every fit) and one
// CSV per series, all atomically.
#pragma once
#include <string>
#include <vector>

#include "packlab/metric.hpp"

namespace packlab {

// The JSON object {"<metric>": {"<scalar>": {"value", "error", "unit"}, ..., "fits": {...},
// "warnings": [...]}, ...}. NaN and infinities (never expected) are written as null.
std::string results_json(const std::vector<Result>& results, const std::string& provenance_json = "");

// DIR/results.json and DIR/<metric>_<series>.csv; returns the files written.
std::vector<std::string> write_results(const std::string& dir, const std::vector<Result>& results,
                                       const std::string& provenance_json = "");

}  // namespace packlab
