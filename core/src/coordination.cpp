// Coordination numbers over the particles of one species, by the cell list (cell_grid.hpp).
#include "packlab/coordination.hpp"

#include <algorithm>
#include <cmath>

#include "packlab/cell_grid.hpp"

namespace packlab {

CoordinationResult coordination(const State& state, const PeriodicBox& box, int species, double tolerance,
                                double reference_diameter) {
    CoordinationResult out;
    std::vector<std::int32_t> members;
    for (std::size_t i = 0; i < state.size(); ++i)
        if (state.species[i] == species) members.push_back(static_cast<std::int32_t>(i));
    out.particles = static_cast<std::int64_t>(members.size());
    out.per_particle.assign(members.size(), 0);
    if (members.empty()) return out;
    // The members' spheres, in member order (k), binned for pairs within the tolerance.
    std::vector<double> xs, ys, zs, rs;
    for (const std::int32_t i : members) {
        xs.push_back(state.x[i]);
        ys.push_back(state.y[i]);
        zs.push_back(state.z[i]);
        rs.push_back(state.radius[i]);
    }
    const SphereGrid spheres(box, std::move(xs), std::move(ys), std::move(zs), std::move(rs), tolerance);
    double overlap_sum = 0.0;
    std::int64_t overlapping = 0;
    spheres.for_each_pair(tolerance, [&](std::int32_t a, std::int32_t b, double, double, double, double d) {
        const double touch = state.radius[members[a]] + state.radius[members[b]];
        ++out.contacts;
        ++out.per_particle[a];
        ++out.per_particle[b];
        if (d < touch) {
            const double delta = touch - d;
            ++overlapping;
            overlap_sum += delta / reference_diameter;
            out.max_overlap = std::max(out.max_overlap, delta / reference_diameter);
            out.strain_energy_factor += 0.5 * delta * delta;
        }
    });
    out.mean_cn = 2.0 * static_cast<double>(out.contacts) / static_cast<double>(out.particles);
    if (overlapping > 0) out.mean_overlap = overlap_sum / static_cast<double>(overlapping);
    std::int64_t zmax = 0;
    for (auto z : out.per_particle) zmax = std::max(zmax, z);
    out.histogram.assign(static_cast<std::size_t>(zmax + 1), 0);
    for (auto z : out.per_particle) ++out.histogram[static_cast<std::size_t>(z)];
    return out;
}

}  // namespace packlab
