// Reading what packlab::write_results wrote: DIR/results.json and DIR/<metric>_<series>.csv.
#pragma once
#include <string>
#include <vector>

#include "packlab/metric.hpp"

namespace packlab::render {

// One Result per metric object in results.json ("provenance" is skipped), in file order: scalars
// (value, error, unit; null read as NaN), fits (name, model, series, parameters with errors, r2;
// x_column / y_column: the series' known defaults or its first two columns; curve: evaluate_fit
// on the series' x, empty for unknown models), warnings, and every series found as a CSV beside
// the file (DIR/<metric>_<name>.csv, sorted by name). UserError naming the file when the JSON or a
// CSV is missing, unreadable or malformed.
std::vector<Result> read_results(const std::string& results_json);

// The "provenance" object of results.json as JSON text, "" when absent. UserError as above.
std::string read_provenance(const std::string& results_json);

}  // namespace packlab::render
