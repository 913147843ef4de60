// Random sequential addition on a cell grid, so each trial checks only nearby particles.
#include "packlab/placement.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "packlab/error.hpp"
#include "packlab/units.hpp"

namespace packlab {

void place_random(State& state, const PeriodicBox& box, const std::vector<PlacementRequest>& requests, Random& rng,
                  std::int64_t max_attempts) {
    double rmax = 0.0;
    for (double r : state.radius) rmax = std::max(rmax, r);
    std::int64_t total = 0;
    for (const auto& q : requests) {
        rmax = std::max(rmax, q.radius);
        total += q.count;
    }
    if (rmax <= 0.0 || total == 0) return;
    const double L = box.edge();
    const int n = std::max(1, std::min(static_cast<int>(L / (2.0 * rmax)), 512));
    const double inv_cell = n / L;
    std::vector<std::vector<std::int32_t>> cells(static_cast<std::size_t>(n) * n * n);
    auto cell_coord = [&](double v) { return std::clamp(static_cast<int>(v * inv_cell), 0, n - 1); };
    auto cell_of = [&](double px, double py, double pz) {
        return (static_cast<std::size_t>(cell_coord(pz)) * n + cell_coord(py)) * n + cell_coord(px);
    };
    for (std::size_t i = 0; i < state.size(); ++i)
        cells[cell_of(state.x[i], state.y[i], state.z[i])].push_back(static_cast<std::int32_t>(i));
    std::int64_t next_id = 1;
    for (auto v : state.id) next_id = std::max(next_id, v + 1);
    double occupied = 0.0;
    for (double r : state.radius) occupied += sphere_volume(r);

    // With n < 3 cells per edge the +-1 neighbourhood wraps onto itself: visit each cell once.
    const int reach = n < 3 ? 0 : 1;
    auto overlaps = [&](double px, double py, double pz, double pr) {
        const int cx = cell_coord(px), cy = cell_coord(py), cz = cell_coord(pz);
        auto test_cell = [&](std::size_t c) {
            for (std::int32_t j : cells[c]) {
                const double dx = box.image(px - state.x[j]), dy = box.image(py - state.y[j]), dz = box.image(pz - state.z[j]);
                const double touch = pr + state.radius[j];
                if (dx * dx + dy * dy + dz * dz < touch * touch) return true;
            }
            return false;
        };
        if (reach == 0) {
            for (std::size_t c = 0; c < cells.size(); ++c) if (test_cell(c)) return true;
            return false;
        }
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const std::size_t c = (static_cast<std::size_t>((cz + dz + n) % n) * n + (cy + dy + n) % n) * n + (cx + dx + n) % n;
                    if (test_cell(c)) return true;
                }
        return false;
    };

    std::int64_t placed = 0;
    for (const auto& q : requests) {
        for (std::int64_t k = 0; k < q.count; ++k) {
            bool done = false;
            for (std::int64_t attempt = 0; attempt < max_attempts && !done; ++attempt) {
                const double px = rng.uniform() * L, py = rng.uniform() * L, pz = rng.uniform() * L;
                if (overlaps(px, py, pz, q.radius)) continue;
                state.add(next_id++, q.species, px, py, pz, q.radius, q.mass);
                cells[cell_of(px, py, pz)].push_back(static_cast<std::int32_t>(state.size() - 1));
                occupied += sphere_volume(q.radius);
                done = true;
            }
            if (!done)
                throw UserError(fmt::format(
                    "random placement failed: placed {} of {} particles, then {} random positions in a row all "
                    "overlapped (volume fraction reached {:.4f}; random sequential addition jams near 0.38). "
                    "Place at a smaller radius ([start] radius_scale) or use a larger box.",
                    placed, total, max_attempts, occupied / box.volume()));
            ++placed;
        }
    }
}

}  // namespace packlab
