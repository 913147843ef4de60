// Random sequential addition: uniformly random positions, rejecting any overlap (METHOD.md s.3.1).
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "packlab/box.hpp"
#include "packlab/random.hpp"
#include "packlab/state.hpp"

namespace packlab {

// The saturation (jamming) limit of random sequential addition of equal spheres in 3D: no RSA
// placement reaches a larger volume fraction, however long it tries (Torquato, Uche and
// Stillinger, Phys. Rev. E 74, 061308 (2006): 0.384130). Placements beyond it are refused up front.
constexpr double rsa_jamming_limit = 0.3841;

struct PlacementRequest {
    int species = 0;
    std::int64_t count = 0;
    double radius = 1.0;
    double mass = 1.0;
};

// Adds the requested particles to `state`, none overlapping another (existing ones included), in
// request order. Ids continue after the largest existing id. Throws UserError when a particle
// cannot be placed in `max_attempts` tries, saying how far it got and at what volume fraction
// (the caller adds the hint that applies to its own parameters). `stop`, if given, is asked
// every few thousand trials: when it returns true, placement ends early and returns false (the
// state then holds the particles placed so far). Returns true when every particle was placed.
bool place_random(State& state, const PeriodicBox& box, const std::vector<PlacementRequest>& requests, Random& rng,
                  std::int64_t max_attempts = 100000, const std::function<bool()>& stop = {});

// Memory a run of `particles` particles needs, estimated before anything is allocated, in bytes:
// `engine_copies` engines (state columns, the engine's per-particle records and a full Verlet list)
// plus the placement's cell grid. `rotation`: the state carries the rotational columns and the
// engine the shear springs (friction).
double estimated_memory_bytes(std::int64_t particles, int engine_copies, bool rotation);

// The machine's physical memory in bytes (sysconf), or 0 when unknown.
double physical_memory_bytes();

// Throws UserError "`what` need(s) about X of memory ..., more than this machine's Y" when the
// estimate exceeds the physical memory; `what` names the parameters, e.g. "FILE: [protocol]
// n_structural = 1000000000 and n_void = 1000".
void require_memory(std::int64_t particles, int engine_copies, bool rotation, const std::string& what);

// "1.9 TB", "450 MB": a byte count for messages.
std::string format_bytes(double bytes);

}  // namespace packlab
