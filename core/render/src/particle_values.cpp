#include "packlab/render/particle_values.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "packlab/error.hpp"

namespace packlab::render {

namespace {

struct QuantityName {
    std::string metric, series, column;  // "" where the name leaves them out
};

// "METRIC", "METRIC/SERIES" or "METRIC/SERIES:COLUMN".
QuantityName split(const std::string& quantity) {
    QuantityName q;
    const auto slash = quantity.find('/');
    q.metric = quantity.substr(0, slash);
    if (slash == std::string::npos) return q;
    const auto colon = quantity.find(':', slash);
    q.series = quantity.substr(slash + 1, colon == std::string::npos ? std::string::npos : colon - slash - 1);
    if (colon != std::string::npos) q.column = quantity.substr(colon + 1);
    return q;
}

std::string choices(const Frame& frame, const std::vector<Result>& results) {
    std::vector<std::string> names;
    for (const auto& q : particle_quantities(frame, results)) names.push_back(q.name);
    return fmt::format("{}", fmt::join(names, ", "));
}

}  // namespace

std::string particle_quantity_label(const std::string& quantity) {
    if (quantity == "species") return "species";
    if (quantity == "radius") return "radius / r_S";
    const QuantityName q = split(quantity);
    return q.column.empty() ? quantity : q.column + " (" + q.metric + ")";
}

bool is_per_particle(const ResultSeries& series, const Frame& frame) {
    return series.columns.size() >= 2 && series.columns.front() == "id" && !series.rows.empty() &&
           series.rows.size() <= frame.size();
}

namespace {

// The columns a per-particle series offers, with their labels: the y columns its plot hints name
// (the series says what is worth drawing; label: the line's label, else the hints' y_label, else
// "COLUMN (METRIC)"), or without hints every column but id.
std::vector<ParticleQuantity> offered_columns(const Result& r, const ResultSeries& s) {
    std::vector<ParticleQuantity> out;
    const std::string stem = r.metric + "/" + s.name + ":";
    if (s.plot.y.empty()) {
        for (std::size_t c = 1; c < s.columns.size(); ++c)
            out.push_back({stem + s.columns[c], particle_quantity_label(stem + s.columns[c])});
        return out;
    }
    for (const PlotLine& line : s.plot.y) {
        if (line.column == "id") continue;
        const std::string label = !line.label.empty()     ? line.label
                                  : !s.plot.y_label.empty() ? s.plot.y_label
                                                            : particle_quantity_label(stem + line.column);
        out.push_back({stem + line.column, label});
    }
    return out;
}

}  // namespace

std::vector<ParticleQuantity> particle_quantities(const Frame& frame, const std::vector<Result>& results) {
    std::vector<ParticleQuantity> out = {{"species", "species"}, {"radius", "radius / r_S"}};
    for (const Result& r : results)
        for (const ResultSeries& s : r.series)
            if (is_per_particle(s, frame))
                for (auto& q : offered_columns(r, s)) out.push_back(std::move(q));
    return out;
}

std::string particle_quantity_label(const std::string& quantity, const Frame& frame,
                                    const std::vector<Result>& results) {
    for (const auto& q : particle_quantities(frame, results))
        if (q.name == quantity) return q.label;
    return particle_quantity_label(quantity);
}

std::string resolve_particle_quantity(const std::string& quantity, const Frame& frame,
                                      const std::vector<Result>& results) {
    if (quantity == "species" || quantity == "radius") return quantity;
    const QuantityName q = split(quantity);
    for (const Result& r : results) {
        if (r.metric != q.metric) continue;
        for (const ResultSeries& s : r.series) {
            if (!is_per_particle(s, frame) || (!q.series.empty() && s.name != q.series)) continue;
            if (q.column.empty()) {
                const auto offered = offered_columns(r, s);
                if (!offered.empty()) return offered.front().name;
                continue;
            }
            if (std::find(s.columns.begin() + 1, s.columns.end(), q.column) != s.columns.end()) return quantity;
            throw UserError(fmt::format("colour by {}: the series {}/{} has no column '{}' (it has: {})", quantity,
                                        r.metric, s.name, q.column,
                                        fmt::join(std::vector<std::string>(s.columns.begin() + 1, s.columns.end()), ", ")));
        }
        throw UserError(fmt::format("colour by {}: the metric {} has no per-particle series{} (a series whose first "
                                    "column is id, one row per particle); colour by one of: {}",
                                    quantity, r.metric, q.series.empty() ? "" : " '" + q.series + "'",
                                    choices(frame, results)));
    }
    throw UserError(fmt::format("colour by '{}': colour by one of: {}", quantity, choices(frame, results)));
}

std::vector<double> per_particle_column(const Frame& frame, const ResultSeries& series, std::size_t column,
                                        const std::string& what) {
    std::map<std::int64_t, std::size_t> index_of_id;
    for (std::size_t i = 0; i < frame.size(); ++i) index_of_id[frame.id[i]] = i;
    // No row, no value: NaN, which the views draw grey and value_range and the colour bar skip.
    std::vector<double> values(frame.size(), std::numeric_limits<double>::quiet_NaN());
    std::vector<char> seen(frame.size(), 0);
    for (const auto& row : series.rows) {
        const double id = row.at(0);
        const bool whole = std::isfinite(id) && id == std::round(id) && std::abs(id) < 9.0e18;  // castable
        const auto it = whole ? index_of_id.find(static_cast<std::int64_t>(id)) : index_of_id.end();
        if (it == index_of_id.end())
            throw NumericalError(fmt::format("{}: a row for particle id {}, which the packing does not have", what, id));
        if (seen[it->second]++)
            throw NumericalError(fmt::format("{}: two rows for particle id {}", what, frame.id[it->second]));
        values[it->second] = row.at(column);
    }
    return values;
}

std::vector<double> particle_values(const Frame& frame, const std::string& quantity,
                                    const std::vector<Result>& results) {
    const std::string name = resolve_particle_quantity(quantity, frame, results);
    if (name == "species") throw UserError("colour by species: species are categories, not values");
    if (name == "radius") {
        std::vector<double> values;
        values.reserve(frame.size());
        for (double r : frame.radius) values.push_back(r / frame.reference_radius);
        return values;
    }
    const QuantityName q = split(name);
    for (const Result& r : results)
        if (r.metric == q.metric)
            for (const ResultSeries& s : r.series)
                if (s.name == q.series && is_per_particle(s, frame)) {
                    const auto c = static_cast<std::size_t>(std::find(s.columns.begin(), s.columns.end(), q.column) -
                                                            s.columns.begin());
                    return per_particle_column(frame, s, c, "colour by " + name);
                }
    throw UserError(fmt::format("colour by '{}': colour by one of: {}", quantity, choices(frame, results)));  // unreachable
}

}  // namespace packlab::render
