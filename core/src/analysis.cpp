// Metrics on a packing, by name, through the registry: the metric boundary.
#include "packlab/analysis.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <map>
#include <toml++/toml.h>

#include "packlab/error.hpp"
#include "packlab/result_check.hpp"

namespace packlab {

Result compute_metric(const Registry& registry, const std::string& name, const ParamSet& params, const Frame& frame,
                      const std::string& where) {
    const ComponentInfo& info = registry.require(ComponentKind::metric, name);
    const std::string prefix = where.empty() ? std::string() : where + ": ";
    Result result;
    // Everything a plugin can throw stops here: packlab's own errors keep their kind (and exit
    // code); anything else is the plugin's fault and says whose. The factory's errors count too.
    try {
        result = registry.make_metric(name, params)->compute(frame);
    } catch (const UserError& e) {
        throw UserError(fmt::format("{}metric {}: {}", prefix, name, e.what()));
    } catch (const NumericalError& e) {
        throw NumericalError(fmt::format("{}metric {}: {}", prefix, name, e.what()));
    } catch (const IoError& e) {
        throw IoError(fmt::format("{}metric {}: {}", prefix, name, e.what()));
    } catch (const PluginError& e) {
        throw PluginError(prefix + e.what());  // from make_metric: names the plugin already
    } catch (const std::exception& e) {
        throw PluginError(fmt::format("{}{}: failed: {}", prefix, component_origin(info), e.what()));
    } catch (...) {
        throw PluginError(fmt::format("{}{}: threw something that is not a std::exception", prefix,
                                      component_origin(info)));
    }
    try {
        check_result(result, info);
    } catch (const NumericalError& e) {
        throw NumericalError(prefix + e.what());
    } catch (const PluginError& e) {
        throw PluginError(prefix + e.what());
    }
    return result;
}

std::vector<Result> run_metrics(const Registry& registry, const Packing& packing,
                                const std::vector<Scene::MetricRequest>& requests, const std::string& source) {
    // The metrics see only the particles, so they cannot name the packing's file themselves.
    Frame frame;
    try {
        frame = frame_from_packing(packing);
    } catch (const UserError& e) {
        throw UserError(source.empty() ? std::string(e.what()) : source + ": " + e.what());
    }
    std::vector<Result> results;
    for (const auto& r : requests) results.push_back(compute_metric(registry, r.name, r.params, frame, source));
    return results;
}

std::vector<Scene::MetricRequest> metric_requests(const Registry& registry, const std::vector<std::string>& names,
                                                  const std::vector<std::string>& sets) {
    std::vector<std::string> wanted;
    for (const auto& n : names)
        if (std::find(wanted.begin(), wanted.end(), n) == wanted.end()) wanted.push_back(n);
    if (wanted.empty())
        for (const auto* c : registry.components())
            if (c->kind == ComponentKind::metric) wanted.push_back(c->name);
    for (const auto& name : wanted) registry.require(ComponentKind::metric, name);

    // Each --set checked on its own first, so a mistake is reported against that --set; then each
    // metric's table of them with the defaults, as a scene's [[metric]] table would be.
    std::map<std::string, toml::table> tables;
    for (const auto& assignment : sets) {
        toml::table single;
        const std::vector<std::string> path = parse_assignment(assignment, single);
        const std::string where = fmt::format("--set {}", fmt::join(path, "."));
        if (path.size() != 2)
            throw UserError(fmt::format("{}: expected METRIC.KEY=VALUE, e.g. pore_size.samples=100000", where));
        const std::string& metric = path.front();
        const ComponentInfo* info = registry.find(ComponentKind::metric, metric);
        if (!info) {
            try {
                registry.require(ComponentKind::metric, metric);
            } catch (const UserError& e) {
                throw UserError(fmt::format("{}: {}", where, e.what()));
            }
        }
        if (std::find(wanted.begin(), wanted.end(), metric) == wanted.end())
            throw UserError(fmt::format("{}: metric '{}' is not computed here (--metric {}); add --metric {}", where,
                                        metric, fmt::join(wanted, " --metric "), metric));
        info->schema.validate(single, where, fmt::format("metric {}", metric));
        tables[metric].insert_or_assign(path[1], *single.get(path[1]));
    }
    std::vector<Scene::MetricRequest> out;
    for (const auto& name : wanted) {
        const ComponentInfo& info = registry.require(ComponentKind::metric, name);
        out.push_back({name, info.schema.validate(tables[name], "--metric " + name, fmt::format("metric {}", name))});
    }
    return out;
}

std::vector<Scene::MetricRequest> default_metric_requests(const Registry& registry,
                                                          const std::vector<std::string>& names) {
    return metric_requests(registry, names);
}

}  // namespace packlab
