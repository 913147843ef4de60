// Coordination number and overlaps of one species in a periodic packing: the VEM stop criterion
// and the `coordination` metric share this one implementation.
#pragma once
#include <cstdint>
#include <vector>

#include "packlab/box.hpp"
#include "packlab/state.hpp"

namespace packlab {

struct CoordinationResult {
    std::int64_t particles = 0;          // of the species
    std::int64_t contacts = 0;           // species-species pairs in contact (each once)
    double mean_cn = 0;                  // 2 contacts / particles
    std::vector<std::int64_t> per_particle;  // contact number of each particle of the species (state order)
    std::vector<std::int64_t> histogram;     // histogram[z] = particles with z contacts
    double mean_overlap = 0;             // over contacts, delta / reference diameter
    double max_overlap = 0;
    double strain_energy_factor = 0;     // sum over contacts of delta^2 / 2 (times K gives the energy)
};

// Pairs (i, j) of `species` with centre distance < r_i + r_j + tolerance count as contacts
// (tolerance in length units, >= 0; 0 = strict overlap). Overlaps delta = r_i + r_j - d of the
// contacts that really overlap, divided by `reference_diameter`. Other species are ignored, as
// if absent (METHOD.md s.3: structural contacts only).
CoordinationResult coordination(const State& state, const PeriodicBox& box, int species, double tolerance,
                                double reference_diameter);

}  // namespace packlab
