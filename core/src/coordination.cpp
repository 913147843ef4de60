// Coordination numbers by a cell list over the particles of one species.
#include "packlab/coordination.hpp"

#include <algorithm>
#include <cmath>

namespace packlab {

CoordinationResult coordination(const State& state, const PeriodicBox& box, int species, double tolerance,
                                double reference_diameter) {
    CoordinationResult out;
    std::vector<std::int32_t> members;
    double rmax = 0.0;
    for (std::size_t i = 0; i < state.size(); ++i)
        if (state.species[i] == species) {
            members.push_back(static_cast<std::int32_t>(i));
            rmax = std::max(rmax, state.radius[i]);
        }
    out.particles = static_cast<std::int64_t>(members.size());
    out.per_particle.assign(members.size(), 0);
    if (members.empty()) return out;
    const double L = box.edge();
    const double reach = 2.0 * rmax + tolerance;
    // Cells at least `reach` wide; with fewer than 3 per edge, scan all pairs of cells once.
    const int n = std::max(1, std::min(static_cast<int>(L / reach), 256));
    const double inv = n / L;
    auto coord = [&](double v) { return std::clamp(static_cast<int>(v * inv), 0, n - 1); };
    std::vector<std::vector<std::int32_t>> cells(static_cast<std::size_t>(n) * n * n);
    for (std::size_t k = 0; k < members.size(); ++k) {
        const auto i = static_cast<std::size_t>(members[k]);
        cells[(static_cast<std::size_t>(coord(state.z[i])) * n + coord(state.y[i])) * n + coord(state.x[i])].push_back(
            static_cast<std::int32_t>(k));
    }
    double overlap_sum = 0.0;
    std::int64_t overlapping = 0;
    auto visit_pair = [&](std::int32_t a, std::int32_t b) {
        const auto i = static_cast<std::size_t>(members[a]), j = static_cast<std::size_t>(members[b]);
        const double dx = box.image(state.x[i] - state.x[j]), dy = box.image(state.y[i] - state.y[j]),
                     dz = box.image(state.z[i] - state.z[j]);
        const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
        const double touch = state.radius[i] + state.radius[j];
        if (d >= touch + tolerance) return;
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
    };
    std::vector<std::size_t> around;
    for (int cz = 0; cz < n; ++cz)
        for (int cy = 0; cy < n; ++cy)
            for (int cx = 0; cx < n; ++cx) {
                const std::size_t c = (static_cast<std::size_t>(cz) * n + cy) * n + cx;
                around.clear();
                for (int dz = -1; dz <= 1; ++dz)
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dx = -1; dx <= 1; ++dx)
                            around.push_back((static_cast<std::size_t>((cz + dz + n) % n) * n + (cy + dy + n) % n) * n +
                                             (cx + dx + n) % n);
                std::sort(around.begin(), around.end());
                around.erase(std::unique(around.begin(), around.end()), around.end());
                for (std::size_t other : around) {
                    if (other < c) continue;  // each pair of cells once
                    for (std::int32_t a : cells[c])
                        for (std::int32_t b : cells[other])
                            if (other != c || a < b) visit_pair(a, b);
                }
            }
    out.mean_cn = 2.0 * static_cast<double>(out.contacts) / static_cast<double>(out.particles);
    if (overlapping > 0) out.mean_overlap = overlap_sum / static_cast<double>(overlapping);
    std::int64_t zmax = 0;
    for (auto z : out.per_particle) zmax = std::max(zmax, z);
    out.histogram.assign(static_cast<std::size_t>(zmax + 1), 0);
    for (auto z : out.per_particle) ++out.histogram[static_cast<std::size_t>(z)];
    return out;
}

}  // namespace packlab
