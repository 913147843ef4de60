// The host's check of a metric's Result before anyone writes or draws it: a plugin's mistake
// becomes one message naming the metric and its plugin, never a corrupt results.json or CSV.
#pragma once
#include "packlab/metric.hpp"
#include "packlab/registry.hpp"

namespace packlab {

// Checks `result`, computed by the registered metric `metric`; an empty Result::metric is set to
// the registered name. Throws
//   NumericalError for a non-finite scalar value or error, or fit parameter, error or r2
//     (results.json would hold null: docs/results.md promises exit 3 instead);
//   PluginError for a Result named after another metric, two scalars or series of one name, a
//     scalar named "fits", "warnings" or "series" (results.json's own keys), a series name that
//     is empty or has a '/', a series row whose length differs from its columns, plot hints that
//     name a column the series does not have, or a fit whose
//     parameter names and values differ in number.
// Every message starts with component_origin(metric).
void check_result(Result& result, const ComponentInfo& metric);

}  // namespace packlab
