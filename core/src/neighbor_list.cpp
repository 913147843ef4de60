// Cell-list construction of the full Verlet list; deterministic for any thread count.
#include "packlab/neighbor_list.hpp"

#include "packlab/cell_grid.hpp"

#include <algorithm>
#include <omp.h>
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

// The engine's cells: at least the largest contact distance plus skin wide, and at most about 2
// per particle (tiny particles in a big box would give more cells than particles).
void assign_cells(CellGrid& grid, const State& state, const PeriodicBox& box, double min_cell_size) {
    const double cap = std::cbrt(2.0 * static_cast<double>(std::max<std::size_t>(state.size(), 1)));
    grid.assign(box, state.size(), state.x.data(), state.y.data(), state.z.data(), min_cell_size,
                static_cast<int>(std::ceil(cap)));
}

// Buffers a build keeps for the next one on the same thread: allocating them afresh each time
// cost page faults comparable to the scan itself (measured with perf on dense.data: about a third
// of the build was first-touch faults and buffer growth).
struct BuildScratch {
    CellGrid grid;
    // What the distance test reads, in cell order, so each cell's candidates are one contiguous
    // run and so is a row of three cells along x. Filled only when the particles are not in cell
    // order already: the engine sorts them by cell at every rebuild, and then the State's own
    // columns are that order (no copy, 32 B per particle less).
    std::vector<double> cx, cy, cz, cr;
    std::vector<std::vector<std::int32_t>> rows;  // per thread but the first
    std::vector<std::int64_t> thread_slots;       // per thread: slots listed, then where they go
};
BuildScratch& build_scratch() {
    thread_local BuildScratch scratch;
    return scratch;
}

}  // namespace

void release_neighbor_build_buffers() { build_scratch() = BuildScratch{}; }

std::vector<std::int32_t> spatial_order(const State& state, const PeriodicBox& box, double cell_size) {
    CellGrid grid;
    assign_cells(grid, state, box, cell_size);
    return grid.particles;
}

void build_neighbor_list(const State& state, const PeriodicBox& box, double skin, const PairTable& pairs, int width,
                         bool pair_types, GroupedNeighborList& out, bool parallel) {
    constexpr int max_width = 16;
    if (width < 1 || width > max_width) throw std::invalid_argument("neighbour-list width must be 1 to 16");
    const std::size_t N = state.size();
    const double cutoff_max = 2.0 * largest_radius(state) + skin;
    if (N > 0 && box.edge() <= 2.0 * cutoff_max)
        throw std::invalid_argument("box edge " + std::to_string(box.edge()) +
                                    " is not larger than twice the largest contact distance plus skin (" +
                                    std::to_string(2.0 * cutoff_max) + ", reduced units)");
    BuildScratch& scratch = build_scratch();
    assign_cells(scratch.grid, state, box, cutoff_max);
    const CellGrid& grid = scratch.grid;
    const int n = grid.n;
    const std::int32_t ncell = n * n * n;
    // With fewer than 3 cells per edge the neighbouring cells' images coincide: the distinct cells
    // around each cell, one by one, in a flat table.
    std::vector<std::int32_t> around_start, around_cells;
    if (n < 3) {
        around_start.assign(static_cast<std::size_t>(ncell) + 1, 0);
        for (std::int32_t c = 0; c < ncell; ++c) {
            const auto cells = grid.around(c);
            around_cells.insert(around_cells.end(), cells.begin(), cells.end());
            around_start[c + 1] = static_cast<std::int32_t>(around_cells.size());
        }
    }

    const double* x = state.x.data();
    const double* y = state.y.data();
    const double* z = state.z.data();
    const double* r = state.radius.data();
    const int* sp = state.species.data();
    const std::int64_t* id = state.id.data();
    bool in_cell_order = true;
    for (std::size_t k = 0; k < N && in_cell_order; ++k) in_cell_order = grid.particles[k] == static_cast<std::int32_t>(k);
    const double *cx = x, *cy = y, *cz = z, *cr = r;
    if (!in_cell_order) {
        for (auto* c : {&scratch.cx, &scratch.cy, &scratch.cz, &scratch.cr}) c->resize(N);
        for (std::size_t k = 0; k < N; ++k) {
            const std::int32_t p = grid.particles[k];
            scratch.cx[k] = x[p]; scratch.cy[k] = y[p]; scratch.cz[k] = z[p]; scratch.cr[k] = r[p];
        }
        cx = scratch.cx.data(); cy = scratch.cy.data(); cz = scratch.cz.data(); cr = scratch.cr.data();
    } else {
        for (auto* c : {&scratch.cx, &scratch.cy, &scratch.cz, &scratch.cr}) *c = std::vector<double>();
    }

    const std::int64_t w = width;
    const auto n_signed = static_cast<std::int64_t>(N);
    const std::int64_t groups = (n_signed + w - 1) / w;
    out.width = width;
    out.particles = n_signed;
    out.start.resize(static_cast<std::size_t>(groups));
    out.rows.resize(static_cast<std::size_t>(groups));
    out.count.resize(static_cast<std::size_t>(groups * w));
    const int max_threads = parallel ? omp_get_max_threads() : 1;
    std::vector<std::vector<std::int32_t>>& rows = scratch.rows;
    rows.resize(static_cast<std::size_t>(max_threads));
    scratch.thread_slots.assign(static_cast<std::size_t>(max_threads) + 1, 0);
    std::int64_t* thread_slots = scratch.thread_slots.data();
    // One pass: each thread lists its contiguous share of the groups into its own buffer, then
    // copies it into place once every thread's size is known. A row depends on i alone, so the
    // list is the same for any thread count. Thread 0's share comes first in the list, so its
    // buffer is the list itself: one thread keeps no second copy of the list.
    out.neighbors.clear();
#pragma omp parallel num_threads(max_threads)
    {
        const std::int64_t t = omp_get_thread_num(), nt = omp_get_num_threads();
        const std::int64_t g_begin = groups * t / nt, g_end = groups * (t + 1) / nt;
        std::vector<std::int32_t>& mine = t == 0 ? out.neighbors : rows[static_cast<std::size_t>(t)];
        mine.clear();
        // Each lane's row, sorted by the neighbours' stable ids, carried with them (no indirect
        // loads in the sort).
        std::vector<std::pair<std::int64_t, std::int32_t>> found[max_width];
        for (std::int64_t g = g_begin; g < g_end; ++g) {
            std::size_t longest = 0;
            for (std::int64_t l = 0; l < w; ++l) {
                const std::int64_t i = g * w + l;
                std::vector<std::pair<std::int64_t, std::int32_t>>& row = found[l];
                row.clear();
                if (i < n_signed) {
                    const double xi = x[i], yi = y[i], zi = z[i], ri = r[i];
                    const int si = sp[i];
                    auto scan = [&](std::int32_t k_begin, std::int32_t k_end) {
                        for (std::int32_t k = k_begin; k < k_end; ++k) {
                            const double dx = box.image(xi - cx[k]);
                            const double dy = box.image(yi - cy[k]);
                            const double dz = box.image(zi - cz[k]);
                            const double cut = ri + cr[k] + skin;
                            if (dx * dx + dy * dy + dz * dz >= cut * cut) continue;
                            const std::int32_t j = grid.particles[k];
                            if (j != i && pairs.has(si, sp[j])) row.emplace_back(id[j], j);
                        }
                    };
                    const std::int32_t home = grid.cell_of[i];
                    if (n < 3) {
                        for (std::int32_t a = around_start[home]; a < around_start[home + 1]; ++a)
                            scan(grid.start[around_cells[a]], grid.start[around_cells[a] + 1]);
                    } else {
                        const int hx = home % n, hy = (home / n) % n, hz = home / (n * n);
                        for (int dz = -1; dz <= 1; ++dz)
                            for (int dy = -1; dy <= 1; ++dy) {
                                const std::int32_t line = grid.cell_index(0, (hy + dy + n) % n, (hz + dz + n) % n);
                                if (hx >= 1 && hx <= n - 2) {
                                    scan(grid.start[line + hx - 1], grid.start[line + hx + 2]);
                                } else {
                                    for (int dx = -1; dx <= 1; ++dx) {
                                        const std::int32_t c = line + (hx + dx + n) % n;
                                        scan(grid.start[c], grid.start[c + 1]);
                                    }
                                }
                            }
                    }
                    std::sort(row.begin(), row.end());
                }
                out.count[static_cast<std::size_t>(g * w + l)] = static_cast<std::int32_t>(row.size());
                longest = std::max(longest, row.size());
            }
            // Interleave the group's rows lane by lane; slots past a lane's count stay 0.
            const std::size_t base = mine.size();
            out.start[static_cast<std::size_t>(g)] = static_cast<std::int32_t>(base);  // made absolute below
            out.rows[static_cast<std::size_t>(g)] = static_cast<std::int32_t>(longest);
            mine.resize(base + longest * static_cast<std::size_t>(w), 0);
            for (std::int64_t l = 0; l < w; ++l)
                for (std::size_t m = 0; m < found[l].size(); ++m)
                    mine[base + m * static_cast<std::size_t>(w) + static_cast<std::size_t>(l)] = found[l][m].second;
        }
        thread_slots[t + 1] = static_cast<std::int64_t>(mine.size());
#pragma omp barrier
#pragma omp single
        {
            for (std::int64_t k = 0; k < nt; ++k) thread_slots[k + 1] += thread_slots[k];
            out.neighbors.resize(static_cast<std::size_t>(thread_slots[nt]));  // thread 0's rows stay
            if (pair_types) out.pair.resize(out.neighbors.size());
            else out.pair.clear();
        }
        const std::int64_t first = thread_slots[t];
        for (std::int64_t g = g_begin; g < g_end; ++g) out.start[static_cast<std::size_t>(g)] += static_cast<std::int32_t>(first);
        if (t != 0) std::copy(mine.begin(), mine.end(), out.neighbors.begin() + first);
        if (pair_types) {
            // Each slot's pair type, for the vector kernels' law lookup (padding: 0).
            for (std::int64_t g = g_begin; g < g_end; ++g)
                for (std::int64_t l = 0; l < w; ++l) {
                    const std::int64_t i = g * w + l;
                    const std::int32_t listed = out.count[static_cast<std::size_t>(i)];
                    const int row_type = i < n_signed ? sp[i] * pairs.n_species : 0;
                    for (std::int32_t m = 0; m < out.rows[static_cast<std::size_t>(g)]; ++m) {
                        const auto k = static_cast<std::size_t>(out.start[static_cast<std::size_t>(g)] + m * w + l);
                        out.pair[k] = m < listed ? row_type + sp[out.neighbors[k]] : 0;
                    }
                }
        }
    }
}

void build_neighbor_list(const State& state, const PeriodicBox& box, double skin, const PairTable& pairs,
                         NeighborList& list, bool parallel) {
    GroupedNeighborList rows;
    build_neighbor_list(state, box, skin, pairs, 1, false, rows, parallel);
    list.offsets.assign(rows.start.begin(), rows.start.end());
    list.offsets.push_back(static_cast<std::int32_t>(rows.neighbors.size()));
    list.neighbors = std::move(rows.neighbors);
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
