// Running metrics on a packing: the shared path of `packlab analyze`, a scene's [[metric]]s and
// the GUI's Metrics tab. The metric boundary: whatever a plugin's metric throws or returns, the
// host gets one of packlab's errors naming the metric, its plugin and file, or a checked Result.
#pragma once
#include <string>
#include <vector>

#include "packlab/metric.hpp"
#include "packlab/registry.hpp"
#include "packlab/scene.hpp"

namespace packlab {

// Makes the registered metric `name` with `params` and computes it on `frame`, then checks the
// Result (check_result). Its UserError, NumericalError and IoError keep their kind, with
// "metric NAME: " before the message; any other exception (a std::runtime_error, a bad_alloc,
// `throw 42`) and a factory that makes no object become a PluginError naming the metric, its
// plugin id and version, and the plugin file. `where` (a packing's file, or empty) starts every
// message.
Result compute_metric(const Registry& registry, const std::string& name, const ParamSet& params, const Frame& frame,
                      const std::string& where = {});

// Every metric of `requests` on `packing`, in order, through compute_metric. `source` (the
// packing's file, when it came from one) starts every message.
std::vector<Result> run_metrics(const Registry& registry, const Packing& packing,
                                const std::vector<Scene::MetricRequest>& requests, const std::string& source = {});

// Requests for the named metrics (repeats run once, in first-named order; no names = every
// registered metric), each with its defaults and the `sets` that name it: "METRIC.KEY=VALUE",
// the value in TOML syntax, validated against the metric's schema the way a scene's --set is.
// UserError, one line naming the --set, for an unknown metric, a metric not among `names`, or
// a key or value the schema refuses.
std::vector<Scene::MetricRequest> metric_requests(const Registry& registry, const std::vector<std::string>& names,
                                                  const std::vector<std::string>& sets = {});
// metric_requests without --set values: each metric with its defaults.
std::vector<Scene::MetricRequest> default_metric_requests(const Registry& registry,
                                                          const std::vector<std::string>& names);

}  // namespace packlab
