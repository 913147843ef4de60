// Cell-list construction of the full Verlet list; deterministic for any thread count.
#include "packlab/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace packlab {

namespace {

double largest_radius(const State& state) {
    double r = 0.0;
    for (double v : state.radius) r = std::max(r, v);
    return r;
}

struct CellGrid {
    int n = 1;            // cells per edge
    double inv_size = 0;  // cells per unit length
    std::vector<std::int32_t> start;     // n^3 + 1
    std::vector<std::int32_t> particles; // particle indices in cell order
    std::vector<std::int32_t> cell_of;   // per particle

    CellGrid(const State& state, const PeriodicBox& box, double min_cell_size) {
        const double L = box.edge();
        n = std::max(1, static_cast<int>(std::floor(L / min_cell_size)));
        // Tiny particles in a big box would give more cells than particles: cap at ~2 per particle.
        const double cap = std::cbrt(2.0 * static_cast<double>(std::max<std::size_t>(state.size(), 1)));
        n = std::max(1, std::min(n, static_cast<int>(std::ceil(cap))));
        inv_size = n / L;
        const std::size_t N = state.size();
        const std::size_t ncell = static_cast<std::size_t>(n) * n * n;
        cell_of.resize(N);
        start.assign(ncell + 1, 0);
        for (std::size_t i = 0; i < N; ++i) {
            const std::int32_t c = cell_index(coord(state.x[i]), coord(state.y[i]), coord(state.z[i]));
            cell_of[i] = c;
            ++start[c + 1];
        }
        for (std::size_t c = 0; c < ncell; ++c) start[c + 1] += start[c];
        particles.resize(N);
        std::vector<std::int32_t> fill(start.begin(), start.end() - 1);
        for (std::size_t i = 0; i < N; ++i) particles[fill[cell_of[i]]++] = static_cast<std::int32_t>(i);
    }

    int coord(double v) const {
        int c = static_cast<int>(v * inv_size);
        return std::clamp(c, 0, n - 1);
    }
    std::int32_t cell_index(int cx, int cy, int cz) const { return (cz * n + cy) * n + cx; }

    // The distinct cells within one cell of c (27, fewer when n < 3 makes images coincide).
    std::vector<std::int32_t> around(std::int32_t c) const {
        const int cx = c % n, cy = (c / n) % n, cz = c / (n * n);
        std::vector<std::int32_t> out;
        out.reserve(27);
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                    out.push_back(cell_index((cx + dx + n) % n, (cy + dy + n) % n, (cz + dz + n) % n));
        std::sort(out.begin(), out.end());
        out.erase(std::unique(out.begin(), out.end()), out.end());
        return out;
    }
};

}  // namespace

std::vector<std::int32_t> spatial_order(const State& state, const PeriodicBox& box, double cell_size) {
    CellGrid grid(state, box, cell_size);
    return grid.particles;
}

void build_neighbor_list(const State& state, const PeriodicBox& box, double skin, const PairTable& pairs,
                         NeighborList& list, bool parallel) {
    const std::size_t N = state.size();
    const double cutoff_max = 2.0 * largest_radius(state) + skin;
    if (N > 0 && box.edge() <= 2.0 * cutoff_max)
        throw std::invalid_argument("box edge " + std::to_string(box.edge()) +
                                    " is not larger than twice the largest contact distance plus skin (" +
                                    std::to_string(2.0 * cutoff_max) + ", reduced units)");
    const CellGrid grid(state, box, cutoff_max);
    const std::int32_t ncell = grid.n * grid.n * grid.n;
    // The cells around each cell in one flat table (27 per cell, fewer when n < 3).
    std::vector<std::int32_t> around_start(static_cast<std::size_t>(ncell) + 1, 0), around_cells;
    around_cells.reserve(static_cast<std::size_t>(ncell) * 27);
    for (std::int32_t c = 0; c < ncell; ++c) {
        const auto cells = grid.around(c);
        around_cells.insert(around_cells.end(), cells.begin(), cells.end());
        around_start[c + 1] = static_cast<std::int32_t>(around_cells.size());
    }

    const double* x = state.x.data();
    const double* y = state.y.data();
    const double* z = state.z.data();
    const double* r = state.radius.data();
    const int* sp = state.species.data();
    const std::int64_t* id = state.id.data();

    // Calls visit(j) for every listed neighbour j of i.
    auto for_each_neighbor = [&](std::int32_t i, auto&& visit) {
        const int si = sp[i];
        const std::int32_t home = grid.cell_of[i];
        for (std::int32_t a = around_start[home]; a < around_start[home + 1]; ++a) {
            const std::int32_t c = around_cells[a];
            for (std::int32_t k = grid.start[c]; k < grid.start[c + 1]; ++k) {
                const std::int32_t j = grid.particles[k];
                if (j == i || !pairs.has(si, sp[j])) continue;
                const double dx = box.image(x[i] - x[j]);
                const double dy = box.image(y[i] - y[j]);
                const double dz = box.image(z[i] - z[j]);
                const double cut = r[i] + r[j] + skin;
                if (dx * dx + dy * dy + dz * dz < cut * cut) visit(j);
            }
        }
    };

    list.offsets.assign(N + 1, 0);
    const auto n_signed = static_cast<std::int64_t>(N);
#pragma omp parallel for schedule(static) if (parallel)
    for (std::int64_t i = 0; i < n_signed; ++i) {
        std::int32_t count = 0;
        for_each_neighbor(static_cast<std::int32_t>(i), [&](std::int32_t) { ++count; });
        list.offsets[i + 1] = count;
    }
    for (std::size_t i = 0; i < N; ++i) list.offsets[i + 1] += list.offsets[i];
    list.neighbors.resize(static_cast<std::size_t>(list.offsets[N]));
#pragma omp parallel for schedule(static) if (parallel)
    for (std::int64_t i = 0; i < n_signed; ++i) {
        // Sort by the neighbours' stable ids, carried with them (no indirect loads in the sort).
        thread_local std::vector<std::pair<std::int64_t, std::int32_t>> found;
        found.clear();
        for_each_neighbor(static_cast<std::int32_t>(i), [&](std::int32_t j) { found.emplace_back(id[j], j); });
        std::sort(found.begin(), found.end());
        std::int32_t* out = list.neighbors.data() + list.offsets[i];
        for (const auto& f : found) *out++ = f.second;
    }
}

NeighborList brute_force_neighbor_list(const State& state, const PeriodicBox& box, double skin,
                                       const PairTable& pairs) {
    const std::size_t N = state.size();
    NeighborList list;
    list.offsets.assign(N + 1, 0);
    for (std::size_t i = 0; i < N; ++i) {
        std::vector<std::int32_t> mine;
        for (std::size_t j = 0; j < N; ++j) {
            if (i == j || !pairs.has(state.species[i], state.species[j])) continue;
            const double dx = box.image(state.x[i] - state.x[j]);
            const double dy = box.image(state.y[i] - state.y[j]);
            const double dz = box.image(state.z[i] - state.z[j]);
            const double cut = state.radius[i] + state.radius[j] + skin;
            if (dx * dx + dy * dy + dz * dz < cut * cut) mine.push_back(static_cast<std::int32_t>(j));
        }
        std::sort(mine.begin(), mine.end(), [&](std::int32_t a, std::int32_t b) { return state.id[a] < state.id[b]; });
        list.neighbors.insert(list.neighbors.end(), mine.begin(), mine.end());
        list.offsets[i + 1] = static_cast<std::int32_t>(list.neighbors.size());
    }
    return list;
}

}  // namespace packlab
