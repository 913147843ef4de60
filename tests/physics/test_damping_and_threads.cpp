// Local damping brings a compressed packing to rest; results are bit-identical for any thread count.
#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>

#include "engine_fixture.hpp"

using namespace packlab;
using namespace packlab::testing;

namespace {
// Random non-overlapping spheres placed at half size at a full-size volume fraction of 0.70
// (above random close packing), then blown up: every particle is compressed into its neighbours.
Engine compressed_packing(double local_damping, double friction = 0.0, std::uint64_t seed = 3) {
    double box = 0;
    State s = random_gas(500, 0.5, 0.70 / 8.0, seed, box);
    for (double& r : s.radius) r = 1.0;
    EngineConfig c = one_species(box, 1.0, friction > 0 ? 0.5 : 0.0, friction);
    c.local_damping = local_damping;
    c.parallel_threshold = 0;  // 500 particles: on every thread anyway, so thread counts are compared
    return Engine(c, s);
}

std::vector<double> positions_by_id(const Engine& e) {
    const State& s = e.state();
    std::vector<double> out(4 * s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
        const auto k = static_cast<std::size_t>(s.id[i] - 1);
        out[4 * k] = s.x[i]; out[4 * k + 1] = s.y[i]; out[4 * k + 2] = s.z[i]; out[4 * k + 3] = s.vx[i];
    }
    return out;
}
}  // namespace

// PFC local damping removes a fraction alpha of the work of the out-of-balance force in every
// oscillation; in a packing where every particle is in contact nothing escapes it, so the kinetic
// energy decays geometrically. The criterion: a fall by 1e6 from its peak.
TEST(LocalDamping, DrivesACompressedRandomPackingToRest) {
    Engine e = compressed_packing(0.7);
    double peak = 0;
    for (int k = 0; k < 50; ++k) {
        e.run(20);
        peak = std::max(peak, e.diagnostics().kinetic_energy);
    }
    ASSERT_GT(peak, 0);
    double ke = peak;
    for (int k = 0; k < 100 && ke > 1e-6 * peak; ++k) {
        e.run(1000);
        ke = e.diagnostics().kinetic_energy;
    }
    EXPECT_LT(ke, 1e-6 * peak);
    EXPECT_GT(e.diagnostics().contacts, 1000);  // still a jammed packing, not a dispersed gas
}

TEST(LocalDamping, WithoutDampingTheSamePackingKeepsMoving) {
    // Control: the decay above is the damping's doing.
    Engine e = compressed_packing(0.0);
    e.run(200);
    const double early = e.diagnostics().kinetic_energy;
    e.run(1000);
    EXPECT_GT(e.diagnostics().kinetic_energy, 1e-2 * early);
}

TEST(Threads, ResultsAreBitIdenticalForAnyThreadCount) {
    for (double friction : {0.0, 0.4}) {
        std::vector<std::vector<double>> results;
        for (int threads : {1, 2, 3}) {
            omp_set_num_threads(threads);
            Engine e = compressed_packing(0.7, friction);
            e.run(3000);
            results.push_back(positions_by_id(e));
        }
        omp_set_num_threads(2);
        EXPECT_EQ(results[0], results[1]) << "friction " << friction;
        EXPECT_EQ(results[0], results[2]) << "friction " << friction;
    }
}
