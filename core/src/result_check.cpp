// The Result checks of the metric boundary (see result_check.hpp).
#include "packlab/result_check.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <set>

#include "packlab/error.hpp"

namespace packlab {

namespace {

std::string describe_number(double v) { return std::isnan(v) ? "NaN" : (v > 0 ? "+inf" : "-inf"); }

}  // namespace

void check_result(Result& result, const ComponentInfo& metric) {
    const std::string who = component_origin(metric);
    if (result.metric.empty()) result.metric = metric.name;
    if (result.metric != metric.name)
        throw PluginError(fmt::format("{}: returned a Result named '{}'; a metric's Result carries the name it was "
                                      "registered under", who, result.metric));
    std::set<std::string> names;
    for (const auto& s : result.scalars) {
        if (s.name == "fits" || s.name == "warnings" || s.name == "series")
            throw PluginError(fmt::format("{}: scalar name '{}' is results.json's own key; rename the scalar", who,
                                          s.name));
        if (!names.insert(s.name).second)
            throw PluginError(fmt::format("{}: two scalars named '{}'", who, s.name));
        if (!std::isfinite(s.value))
            throw NumericalError(fmt::format("{}: scalar '{}' is {}", who, s.name, describe_number(s.value)));
        if (!std::isfinite(s.error))
            throw NumericalError(fmt::format("{}: the error of scalar '{}' is {}", who, s.name, describe_number(s.error)));
    }
    std::set<std::string> series_names;
    for (const auto& s : result.series) {
        if (s.name.empty() || s.name.find('/') != std::string::npos)
            throw PluginError(fmt::format("{}: series name '{}' cannot name a file (empty, or with '/')", who, s.name));
        if (!series_names.insert(s.name).second)
            throw PluginError(fmt::format("{}: two series named '{}'", who, s.name));
        // A hint naming a column the series does not have would draw nothing, silently.
        const auto has_column = [&](const std::string& c) {
            return std::find(s.columns.begin(), s.columns.end(), c) != s.columns.end();
        };
        std::vector<std::string> hinted;  // x and error may be "" (the defaults); a y column may not
        if (!s.plot.x.empty()) hinted.push_back(s.plot.x);
        for (const auto& l : s.plot.y) {
            hinted.push_back(l.column);
            if (!l.error.empty()) hinted.push_back(l.error);
        }
        for (const auto& c : hinted)
            if (!has_column(c))
                throw PluginError(fmt::format("{}: series '{}' plot hint names column '{}', which the series does not "
                                              "have (columns: {})", who, s.name, c, fmt::join(s.columns, ", ")));
        for (std::size_t k = 0; k < s.rows.size(); ++k)
            if (s.rows[k].size() != s.columns.size())
                throw PluginError(fmt::format("{}: series '{}' row {} has {} values for its {} columns", who, s.name,
                                              k + 1, s.rows[k].size(), s.columns.size()));
    }
    for (const auto& f : result.fits) {
        if (f.parameters.size() != f.parameter_names.size() || f.errors.size() > f.parameters.size())
            throw PluginError(fmt::format("{}: fit '{}' has {} parameter names, {} values and {} errors", who, f.name,
                                          f.parameter_names.size(), f.parameters.size(), f.errors.size()));
        if (!std::isfinite(f.r2))
            throw NumericalError(fmt::format("{}: fit '{}' r2 is {}", who, f.name, describe_number(f.r2)));
        for (std::size_t p = 0; p < f.parameters.size(); ++p) {
            if (!std::isfinite(f.parameters[p]))
                throw NumericalError(fmt::format("{}: fit '{}' parameter '{}' is {}", who, f.name, f.parameter_names[p],
                                                 describe_number(f.parameters[p])));
            if (p < f.errors.size() && !std::isfinite(f.errors[p]))
                throw NumericalError(fmt::format("{}: fit '{}' error of parameter '{}' is {}", who, f.name,
                                                 f.parameter_names[p], describe_number(f.errors[p])));
        }
    }
}

}  // namespace packlab
