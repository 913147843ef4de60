// Metrics on a packing, by name, through the registry.
#include "packlab/analysis.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include "packlab/error.hpp"

namespace packlab {

std::vector<Result> run_metrics(const Registry& registry, const Packing& packing,
                                const std::vector<Scene::MetricRequest>& requests, const std::string& source) {
    // "FILE: " before every message, when the packing came from a file: the metrics see only
    // the particles, so they cannot name it themselves.
    const std::string prefix = source.empty() ? std::string() : source + ": ";
    Frame frame;
    try {
        frame = frame_from_packing(packing);
    } catch (const UserError& e) {
        throw UserError(prefix + e.what());
    }
    std::vector<Result> results;
    for (const auto& r : requests) {
        auto metric = registry.make_metric(r.name, r.params);
        try {
            results.push_back(metric->compute(frame));
        } catch (const UserError& e) {
            throw UserError(fmt::format("{}metric {}: {}", prefix, r.name, e.what()));
        } catch (const NumericalError& e) {
            throw NumericalError(fmt::format("{}metric {}: {}", prefix, r.name, e.what()));
        }
        if (results.back().metric.empty()) results.back().metric = r.name;
    }
    return results;
}

std::vector<Scene::MetricRequest> default_metric_requests(const Registry& registry,
                                                          const std::vector<std::string>& names) {
    std::vector<Scene::MetricRequest> out;
    std::vector<std::string> wanted = names;
    if (wanted.empty())
        for (const auto* c : registry.components())
            if (c->kind == ComponentKind::metric) wanted.push_back(c->name);
    const toml::table empty;
    for (const auto& name : wanted) {
        const ComponentInfo& info = registry.require(ComponentKind::metric, name);
        out.push_back({name, info.schema.validate(empty, "--metric " + name, fmt::format("metric {}", name))});
    }
    return out;
}

}  // namespace packlab
