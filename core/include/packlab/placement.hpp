// Random sequential addition: uniformly random positions, rejecting any overlap (METHOD.md s.3.1).
#pragma once
#include <cstdint>
#include <vector>

#include "packlab/box.hpp"
#include "packlab/random.hpp"
#include "packlab/state.hpp"

namespace packlab {

struct PlacementRequest {
    int species = 0;
    std::int64_t count = 0;
    double radius = 1.0;
    double mass = 1.0;
};

// Adds the requested particles to `state`, none overlapping another (existing ones included), in
// request order. Ids continue after the largest existing id. Throws UserError when a particle
// cannot be placed in `max_attempts` tries, saying how far it got and at what volume fraction.
void place_random(State& state, const PeriodicBox& box, const std::vector<PlacementRequest>& requests, Random& rng,
                  std::int64_t max_attempts = 100000);

}  // namespace packlab
