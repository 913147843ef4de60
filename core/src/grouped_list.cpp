// Regrouping the compressed-row neighbour list for the vector force loops (GroupedNeighborList in
// packlab/neighbor_list.hpp).
#include <algorithm>

#include "packlab/neighbor_list.hpp"

namespace packlab {

void group_neighbor_list(const NeighborList& list, int width, const int* species, int n_species,
                         GroupedNeighborList& out) {
    const auto n = static_cast<std::int64_t>(list.offsets.size()) - 1;
    const std::int64_t w = width;
    const std::int64_t groups = (n + w - 1) / w;
    out.width = width;
    out.start.assign(static_cast<std::size_t>(groups), 0);
    out.rows.assign(static_cast<std::size_t>(groups), 0);
    out.count.assign(static_cast<std::size_t>(groups * w), 0);
    std::int64_t total = 0;
    for (std::int64_t g = 0; g < groups; ++g) {
        std::int32_t rows = 0;
        for (std::int64_t i = g * w; i < std::min(n, (g + 1) * w); ++i) {
            const std::int32_t c = list.offsets[i + 1] - list.offsets[i];
            out.count[i] = c;
            rows = std::max(rows, c);
        }
        out.start[g] = static_cast<std::int32_t>(total);
        out.rows[g] = rows;
        total += rows * w;
    }
    out.neighbors.assign(static_cast<std::size_t>(total), 0);
    if (species) out.pair.assign(static_cast<std::size_t>(total), 0);
    else out.pair.clear();
    for (std::int64_t i = 0; i < n; ++i) {
        std::int64_t slot = out.start[i / w] + i % w;
        for (std::int32_t k = list.offsets[i]; k < list.offsets[i + 1]; ++k, slot += w) {
            const std::int32_t j = list.neighbors[k];
            out.neighbors[slot] = j;
            if (species) out.pair[slot] = species[i] * n_species + species[j];
        }
    }
}

}  // namespace packlab
