// Cell list + full Verlet neighbour list with a skin, in reduced units.
#pragma once
#include <cstdint>
#include <vector>

#include "packlab/box.hpp"
#include "packlab/state.hpp"

namespace packlab {

// Full list in compressed rows: the neighbours of i are neighbors[offsets[i] .. offsets[i+1]),
// sorted by the neighbours' stable ids. A full list (each pair twice) lets every thread write only
// its own particles; sorting by id makes each particle's force sum independent of the particle
// order, the thread count and the skin, so results are bit-identical across all three.
struct NeighborList {
    std::vector<std::int32_t> offsets;
    std::vector<std::int32_t> neighbors;
    std::size_t pair_count() const { return neighbors.size() / 2; }
};

// The list in the layout of the force loops (core/src/simd_forces.hpp): `width` consecutive
// particles per group, their rows interleaved lane by lane. The m-th neighbour of particle
// g*width + l is neighbors[start[g] + m*width + l] for m < count[g*width + l]; rows[g] is the
// largest count in group g; count is padded with zeros to whole groups, and padding slots hold 0.
// With width 1 it is the compressed-row list: particle i's row is neighbors[start[i] ..
// start[i] + count[i]). pair (empty unless asked for) holds each slot's pair type
// species_i * n_species + species_j. The engine keeps only this form: built directly in the vector
// kernels' width, there is no second (compressed-row) copy of the list to hold.
// (Not named `slots`: this header reaches the GUI, where Qt defines `slots` as a macro.)
struct GroupedNeighborList {
    int width = 1;
    std::int64_t particles = 0;   // particles listed (count.size() is padded to whole groups)
    std::vector<std::int32_t> start, rows, count, neighbors, pair;
    std::int64_t groups() const { return static_cast<std::int64_t>(rows.size()); }
    // The slot of particle i's m-th neighbour.
    std::int64_t slot(std::int64_t i, std::int32_t m) const {
        return start[static_cast<std::size_t>(i / width)] + static_cast<std::int64_t>(m) * width + i % width;
    }
};

// Which species pairs have a contact law: listed[a * n_species + b]. Pairs without one are never
// listed, so they cost nothing in the force loop.
struct PairTable {
    int n_species = 0;
    std::vector<char> listed;
    bool has(int a, int b) const { return listed[a * n_species + b] != 0; }
};

// Order of the particles by cell (for cache locality); apply with State::permute.
std::vector<std::int32_t> spatial_order(const State& state, const PeriodicBox& box, double cell_size);

// Every pair (i, j) with a contact law and centre distance below r_i + r_j + skin, each row sorted
// by the neighbours' stable ids, in groups of `width` (1 to 16) particles; with `pair_types` also
// the slots' pair types. Throws std::invalid_argument if the box is smaller than twice the largest
// cutoff (minimum image would be ambiguous); the engine turns that into a user-facing message.
// `parallel` = false builds on the calling thread alone (the same list). Reuses `out`'s storage.
void build_neighbor_list(const State& state, const PeriodicBox& box, double skin, const PairTable& pairs, int width,
                         bool pair_types, GroupedNeighborList& out, bool parallel = true);
// The same list in compressed rows (the grouped build with width 1, renumbered).
void build_neighbor_list(const State& state, const PeriodicBox& box, double skin, const PairTable& pairs,
                         NeighborList& list, bool parallel = true);

// Frees the buffers build_neighbor_list keeps on the calling thread between builds (the cell grid,
// the candidates in cell order if the particles were not in cell order, the per-thread rows), e.g.
// once a run's engine is gone. The next build allocates them again.
void release_neighbor_build_buffers();

// Reference O(N^2) version for tests.
NeighborList brute_force_neighbor_list(const State& state, const PeriodicBox& box, double skin,
                                       const PairTable& pairs);

}  // namespace packlab
