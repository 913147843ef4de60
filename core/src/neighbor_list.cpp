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

// What the distance test reads, in cell order: each cell's candidates are one contiguous run,
// and so is a row of three cells along x.
struct Candidate { double x, y, z, r; };

// Buffers a build keeps for the next one on the same thread: allocating them afresh each time
// cost page faults comparable to the scan itself (measured with perf on dense.data: about a third
// of the build was first-touch faults and buffer growth).
struct BuildScratch {
    CellGrid grid;
    std::vector<Candidate> cand;
    std::vector<std::vector<std::int32_t>> rows;  // per thread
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

void build_neighbor_list(const State& state, const PeriodicBox& box, double skin, const PairTable& pairs,
                         NeighborList& list, bool parallel) {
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
    std::vector<Candidate>& cand = scratch.cand;
    cand.resize(N);
    for (std::size_t k = 0; k < N; ++k) {
        const std::int32_t p = grid.particles[k];
        cand[k] = Candidate{x[p], y[p], z[p], r[p]};
    }

    list.offsets.assign(N + 1, 0);
    const auto n_signed = static_cast<std::int64_t>(N);
    const int max_threads = parallel ? omp_get_max_threads() : 1;
    std::vector<std::vector<std::int32_t>>& rows = scratch.rows;
    rows.resize(static_cast<std::size_t>(max_threads));
    // One pass: each thread lists its contiguous share of the particles into its own buffer, then
    // copies it into place once the offsets are known. A row depends on i alone, so the list is
    // the same for any thread count. Thread 0's share comes first in the list, so its buffer is
    // the list itself: one thread keeps no second copy of the list (about 60 B per particle).
    list.neighbors.clear();
#pragma omp parallel num_threads(max_threads)
    {
        const std::int64_t t = omp_get_thread_num(), nt = omp_get_num_threads();
        const std::int64_t i_begin = n_signed * t / nt, i_end = n_signed * (t + 1) / nt;
        std::vector<std::int32_t>& mine = t == 0 ? list.neighbors : rows[static_cast<std::size_t>(t)];
        mine.clear();
        // Sorted by the neighbours' stable ids, carried with them (no indirect loads in the sort).
        std::vector<std::pair<std::int64_t, std::int32_t>> found;
        for (std::int64_t i = i_begin; i < i_end; ++i) {
            found.clear();
            const double xi = x[i], yi = y[i], zi = z[i], ri = r[i];
            const int si = sp[i];
            auto scan = [&](std::int32_t k_begin, std::int32_t k_end) {
                for (std::int32_t k = k_begin; k < k_end; ++k) {
                    const Candidate& c = cand[k];
                    const double dx = box.image(xi - c.x);
                    const double dy = box.image(yi - c.y);
                    const double dz = box.image(zi - c.z);
                    const double cut = ri + c.r + skin;
                    if (dx * dx + dy * dy + dz * dz >= cut * cut) continue;
                    const std::int32_t j = grid.particles[k];
                    if (j != i && pairs.has(si, sp[j])) found.emplace_back(id[j], j);
                }
            };
            const std::int32_t home = grid.cell_of[i];
            if (n < 3) {
                for (std::int32_t a = around_start[home]; a < around_start[home + 1]; ++a)
                    scan(grid.start[around_cells[a]], grid.start[around_cells[a] + 1]);
            } else {
                const int cx = home % n, cy = (home / n) % n, cz = home / (n * n);
                for (int dz = -1; dz <= 1; ++dz)
                    for (int dy = -1; dy <= 1; ++dy) {
                        const std::int32_t row = grid.cell_index(0, (cy + dy + n) % n, (cz + dz + n) % n);
                        if (cx >= 1 && cx <= n - 2) {
                            scan(grid.start[row + cx - 1], grid.start[row + cx + 2]);
                        } else {
                            for (int dx = -1; dx <= 1; ++dx) {
                                const std::int32_t c = row + (cx + dx + n) % n;
                                scan(grid.start[c], grid.start[c + 1]);
                            }
                        }
                    }
            }
            std::sort(found.begin(), found.end());
            for (const auto& f : found) mine.push_back(f.second);
            list.offsets[i + 1] = static_cast<std::int32_t>(found.size());
        }
#pragma omp barrier
#pragma omp single
        {
            for (std::size_t i = 0; i < N; ++i) list.offsets[i + 1] += list.offsets[i];
            list.neighbors.resize(static_cast<std::size_t>(list.offsets[N]));  // thread 0's rows stay
        }
        if (t != 0) std::copy(mine.begin(), mine.end(), list.neighbors.begin() + list.offsets[i_begin]);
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
