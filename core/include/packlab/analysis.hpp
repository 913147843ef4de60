// Running metrics on a packing: the shared path of `packlab analyze` and of a scene's [[metric]]s.
#pragma once
#include <string>
#include <vector>

#include "packlab/metric.hpp"
#include "packlab/registry.hpp"
#include "packlab/scene.hpp"

namespace packlab {

// Every metric of `requests` on `packing`, in order. Throws UserError / NumericalError naming
// the metric that failed, and `source` (the packing's file, when it came from one) first.
std::vector<Result> run_metrics(const Registry& registry, const Packing& packing,
                                const std::vector<Scene::MetricRequest>& requests, const std::string& source = {});

// Requests for the named metrics with default parameters; no names = every registered metric.
std::vector<Scene::MetricRequest> default_metric_requests(const Registry& registry,
                                                          const std::vector<std::string>& names);

}  // namespace packlab
