// The cell-list Verlet list against brute force, including small boxes and particles on faces.
#include <gtest/gtest.h>
#include <omp.h>

#include "engine_fixture.hpp"
#include "packlab/neighbor_list.hpp"

using namespace packlab;
using namespace packlab::testing;

namespace {
PairTable two_species_only_self_pairs() {
    // Species 0-0 and 0-1 interact, 1-1 has no law.
    return PairTable{2, {1, 1, 1, 0}};
}

State random_state(std::size_t n, double box, std::uint64_t seed, bool on_faces) {
    State s;
    Random rng(seed);
    for (std::size_t i = 0; i < n; ++i) {
        double x = rng.uniform() * box, y = rng.uniform() * box, z = rng.uniform() * box;
        if (on_faces && i % 4 == 0) x = 0.0;                          // on a face
        if (on_faces && i % 7 == 0) { y = 0.0; z = 0.0; }             // on an edge / corner
        if (on_faces && i % 5 == 0) x = std::nextafter(box, 0.0);     // just inside the far face
        s.add(static_cast<std::int64_t>(i + 1), static_cast<int>(i % 2), x, y, z, rng.uniform(0.3, 1.0), 1.0);
    }
    return s;
}
}  // namespace

TEST(NeighborList, EqualsBruteForceOnRandomConfigurations) {
    const PairTable pairs = two_species_only_self_pairs();
    const double skin = 0.25;
    const double cutoff = 2.0 * 1.0 + skin;
    // Boxes of 2.1 to 8 cutoffs: 2 cells per edge (where +-1 neighbours coincide) up to 8.
    for (double cutoffs : {2.1, 2.6, 3.0, 3.4, 5.0, 8.0}) {
        for (bool faces : {false, true}) {
            const double box = cutoffs * cutoff;
            State s = random_state(300, box, static_cast<std::uint64_t>(cutoffs * 100) + faces, faces);
            NeighborList fast;
            build_neighbor_list(s, PeriodicBox(box), skin, pairs, fast);
            const NeighborList slow = brute_force_neighbor_list(s, PeriodicBox(box), skin, pairs);
            ASSERT_EQ(fast.offsets, slow.offsets) << cutoffs << " cutoffs, faces " << faces;
            ASSERT_EQ(fast.neighbors, slow.neighbors) << cutoffs << " cutoffs, faces " << faces;
            EXPECT_GT(fast.neighbors.size(), 0u);
            for (std::size_t i = 0; i < s.size(); ++i)
                for (auto k = fast.offsets[i]; k < fast.offsets[i + 1]; ++k)
                    EXPECT_FALSE(s.species[i] == 1 && s.species[fast.neighbors[k]] == 1) << "1-1 pair listed";
        }
    }
}

// Each thread lists its own share of the particles and copies it into place: the list must not
// depend on how many threads did it, or on whether the build ran in parallel at all.
TEST(NeighborList, IsTheSameForAnyThreadCount) {
    const PairTable pairs = two_species_only_self_pairs();
    const double box = 6.0 * 2.25;
    const State s = random_state(1001, box, 17, true);
    NeighborList serial;
    build_neighbor_list(s, PeriodicBox(box), 0.25, pairs, serial, false);
    ASSERT_GT(serial.neighbors.size(), 1000u);
    const int saved = omp_get_max_threads();
    for (int threads : {1, 2, 3, 7}) {
        omp_set_num_threads(threads);
        NeighborList list;
        build_neighbor_list(s, PeriodicBox(box), 0.25, pairs, list, true);
        EXPECT_EQ(list.offsets, serial.offsets) << threads << " threads";
        EXPECT_EQ(list.neighbors, serial.neighbors) << threads << " threads";
    }
    omp_set_num_threads(saved);
}

TEST(NeighborList, RejectsABoxTooSmallForTheMinimumImage) {
    State s = random_state(10, 4.0, 3, false);
    NeighborList list;
    EXPECT_THROW(build_neighbor_list(s, PeriodicBox(4.0), 0.2, PairTable{2, {1, 1, 1, 1}}, list), std::invalid_argument);
}

// Results must not depend on when the list is rebuilt: forces are summed over neighbours in id
// order, pairs outside contact contribute nothing, so any skin gives bit-identical positions. A
// rebuild criterion that let a pair slip into contact unseen would break this equality. Radii grow
// during the run, which the criterion must count too.
TEST(NeighborList, SkinDoesNotChangeTheTrajectoryEvenWithGrowingRadii) {
    double box = 0;
    const State start = random_gas(400, 0.5, 0.3, 21, box);
    std::vector<std::vector<double>> finals;
    for (double skin : {0.02, 0.2, 1.0}) {
        EngineConfig c = one_species(box);
        c.skin = skin;
        c.local_damping = 0.3;
        Engine e(c, start);
        for (int cycle = 0; cycle < 20; ++cycle) {
            for (double& r : e.state().radius) r *= 1.02;  // grows into contact
            e.radii_changed();
            e.run(100);
        }
        std::vector<double> by_id(3 * start.size());
        for (std::size_t i = 0; i < e.state().size(); ++i) {
            const auto k = static_cast<std::size_t>(e.state().id[i] - 1);
            by_id[3 * k] = e.state().x[i]; by_id[3 * k + 1] = e.state().y[i]; by_id[3 * k + 2] = e.state().z[i];
        }
        EXPECT_GT(e.diagnostics().contacts, 100);
        finals.push_back(by_id);
    }
    EXPECT_EQ(finals[0], finals[1]);
    EXPECT_EQ(finals[0], finals[2]);
}
