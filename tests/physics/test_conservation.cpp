// Undamped many-body runs: energy and momentum conservation of the central-difference scheme.
#include <gtest/gtest.h>

#include <cmath>

#include "engine_fixture.hpp"

using namespace packlab;
using namespace packlab::testing;

// A 1000-particle elastic gas without damping. Leapfrog is symplectic: the energy error of
// E = KE(v(t)) + PE(x(t)) oscillates at O(dt^2) without secular drift, so over 1e5 steps the
// relative change stays far below 1e-4 (the bound the issue sets). Pair forces are exactly
// antisymmetric, so total momentum changes only by summation round-off.
TEST(Conservation, ElasticGasEnergyAndMomentumOver1e5Steps) {
    double box = 0;
    State s = random_gas(1000, 1.0, 0.15, 11, box);
    Random rng(5);
    double px = 0, py = 0, pz = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        s.vx[i] = rng.uniform(-0.02, 0.02); s.vy[i] = rng.uniform(-0.02, 0.02); s.vz[i] = rng.uniform(-0.02, 0.02);
        px += s.vx[i]; py += s.vy[i]; pz += s.vz[i];
    }
    for (std::size_t i = 0; i < s.size(); ++i) {  // zero total momentum (unit masses)
        s.vx[i] -= px / 1000.0; s.vy[i] -= py / 1000.0; s.vz[i] -= pz / 1000.0;
    }
    EngineConfig c = one_species(box);
    c.safety = 0.05;
    c.sort_spatially = false;
    Engine e(c, s);
    double momentum_scale = 0;
    for (std::size_t i = 0; i < s.size(); ++i) momentum_scale += std::fabs(e.state().vx[i]);
    const double e0 = synchronised_energy(e);
    // In chunks of 1000 steps, counting the contacts present at the end of each chunk: the gas must
    // really collide (contacts at some step), not only move (list rebuilds alone do not count).
    std::int64_t contacts_seen = 0, chunks_with_contacts = 0;
    for (int chunk = 0; chunk < 100; ++chunk) {
        e.run(1000);
        const std::int64_t k = e.diagnostics().contacts;
        contacts_seen += k;
        chunks_with_contacts += k > 0;
    }
    const double e1 = synchronised_energy(e);
    EXPECT_GT(contacts_seen, 0) << "no contact at any sampled step: the gas never collided";
    // At Phi = 0.15 a collision lasts ~pi sqrt(m_eff / K) = 2.2 time units, so some pairs are in
    // contact at almost any instant (measured: at all 100 sampled steps).
    EXPECT_GE(chunks_with_contacts, 90) << "contacts at only " << chunks_with_contacts << " of 100 sampled steps";
    EXPECT_GT(e.rebuilds(), 0);  // and it moved
    EXPECT_LT(std::fabs(e1 - e0) / e0, 1e-4) << "E0 " << e0 << " E1 " << e1;
    const Diagnostics d = e.diagnostics();
    for (double p : d.momentum) EXPECT_LT(std::fabs(p), 1e-12 * momentum_scale);
}
