// Helpers for the physics tests: small engines built directly in reduced units.
#pragma once
#include <cmath>
#include <vector>

#include "packlab/engine.hpp"
#include "packlab/placement.hpp"
#include "packlab/units.hpp"

namespace packlab::testing {

// One species of radius 1 and mass 1 (density 3 / (4 pi)), normal stiffness k (contact K = k/2).
inline EngineConfig one_species(double box, double k = 1.0, double ks = 0.0, double friction = 0.0) {
    EngineConfig c;
    c.box_edge = box;
    c.species.push_back({"a", 1.0, 3.0 / (4.0 * pi), k, ks});
    c.laws.assign(1, PairLaw{true, friction, 0.0});
    c.local_damping = 0.0;
    return c;
}

// Random non-overlapping spheres of radius `r` at volume fraction `phi` (box from phi).
inline State random_gas(std::size_t n, double r, double phi, std::uint64_t seed, double& box_edge) {
    box_edge = std::cbrt(static_cast<double>(n) * sphere_volume(r) / phi);
    State s;
    Random rng(seed);
    place_random(s, PeriodicBox(box_edge), {{0, static_cast<std::int64_t>(n), r, 1.0}}, rng);
    return s;
}

// Total energy at a whole step t: kinetic energy with v(t) = (v(t - dt/2) + v(t + dt/2)) / 2 and
// strain energy at x(t). Advances the engine by one step to get v(t + dt/2). The engine must not
// reorder particles (config.sort_spatially = false), so index i is the same particle before and after.
inline double synchronised_energy(Engine& engine) {
    const double strain = engine.diagnostics().strain_energy;
    const State& s = engine.state();
    const std::vector<double> vx = s.vx, vy = s.vy, vz = s.vz;
    engine.run(1);
    double ke = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        const double ax = 0.5 * (vx[i] + s.vx[i]), ay = 0.5 * (vy[i] + s.vy[i]), az = 0.5 * (vz[i] + s.vz[i]);
        ke += 0.5 * s.mass[i] * (ax * ax + ay * ay + az * az);
    }
    return ke + strain;
}

}  // namespace packlab::testing
