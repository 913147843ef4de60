#include "packlab/render/particle_values.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>

#include "packlab/analysis.hpp"
#include "packlab/box.hpp"
#include "packlab/coordination.hpp"
#include "packlab/error.hpp"
#include "packlab/state.hpp"

namespace packlab::render {

const std::vector<std::string>& particle_quantity_names() {
    static const std::vector<std::string> names = {"species", "radius", "coordination", "voronoi"};
    return names;
}

std::string particle_quantity_label(const std::string& quantity) {
    if (quantity == "species") return "species";
    if (quantity == "radius") return "radius / r_S";
    if (quantity == "coordination") return "contacts";
    if (quantity == "voronoi") return "cell volume / mean";
    throw UserError(fmt::format("colour by '{}': colour by species, radius, coordination or voronoi",
                                quantity));
}

std::vector<double> contact_numbers(const Frame& frame) {
    // In units of r_S, as the coordination metric and the VEM stop criterion measure it.
    State state;
    const double r_s = frame.reference_radius;
    for (std::size_t i = 0; i < frame.size(); ++i)
        state.add(frame.id[i], frame.species[i], frame.x[i] / r_s, frame.y[i] / r_s, frame.z[i] / r_s,
                  frame.radius[i] / r_s, 1.0);
    const PeriodicBox box(frame.box_edge / r_s);
    std::vector<double> values(frame.size(), 0.0);
    int max_species = 0;
    for (int sp : frame.species) max_species = std::max(max_species, sp);
    for (int sp = 0; sp <= max_species; ++sp) {
        const CoordinationResult c = coordination(state, box, sp, 0.0, 2.0);
        std::size_t k = 0;
        for (std::size_t i = 0; i < frame.size(); ++i)
            if (frame.species[i] == sp) values[i] = static_cast<double>(c.per_particle[k++]);
    }
    return values;
}

std::vector<double> relative_cell_volumes(const Frame& frame, const Registry& registry) {
    const Result result =
        registry.make_metric("voronoi", default_metric_requests(registry, {"voronoi"}).front().params)->compute(frame);
    const ResultSeries* volumes = nullptr;
    for (const auto& series : result.series)
        if (series.name == "volumes") volumes = &series;
    if (!volumes || volumes->columns.size() < 2 || volumes->rows.empty())
        throw NumericalError("colour by voronoi: the voronoi metric gave no cell volumes");
    double sum = 0.0;
    for (const auto& row : volumes->rows) sum += row[1];
    const double mean = sum / static_cast<double>(volumes->rows.size());
    std::vector<double> values = per_particle_column(frame, *volumes, 1, "colour by voronoi");
    for (double& v : values) v /= mean;
    return values;
}

std::vector<double> per_particle_column(const Frame& frame, const ResultSeries& series, std::size_t column,
                                        const std::string& what) {
    std::map<std::int64_t, double> by_id;
    for (const auto& row : series.rows) by_id[static_cast<std::int64_t>(row.at(0))] = row.at(column);
    std::vector<double> values;
    values.reserve(frame.size());
    for (std::size_t i = 0; i < frame.size(); ++i) {
        const auto it = by_id.find(frame.id[i]);
        if (it == by_id.end()) throw NumericalError(fmt::format("{}: no row for particle id {}", what, frame.id[i]));
        values.push_back(it->second);
    }
    return values;
}

std::vector<double> particle_values(const Frame& frame, const std::string& quantity, const Registry* registry) {
    particle_quantity_label(quantity);  // refuses unknown names
    if (quantity == "radius") {
        std::vector<double> values;
        values.reserve(frame.size());
        for (double r : frame.radius) values.push_back(r / frame.reference_radius);
        return values;
    }
    if (quantity == "coordination") return contact_numbers(frame);
    if (quantity == "voronoi") {
        if (!registry) throw UserError("colour by voronoi: no plugins are loaded");
        return relative_cell_volumes(frame, *registry);
    }
    throw UserError(fmt::format("colour by '{}': species are categories, not values", quantity));
}

}  // namespace packlab::render
