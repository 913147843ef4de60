// The cell-list Verlet list against brute force, including small boxes and particles on faces.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <string>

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

// The engine keeps only the list in its force loop's layout (groups of 8 or 4 lanes, or width 1),
// built directly: it must hold exactly the brute-force rows, lane-interleaved, with zero padding,
// each group's longest row, and each slot's pair type, whether or not the particles are in cell
// order (the engine sorts them; then the build reads the State's columns instead of a copy).
TEST(NeighborList, GroupedBuildHoldsTheBruteForceRowsInEachWidth) {
    const PairTable pairs = two_species_only_self_pairs();
    const double skin = 0.25;
    const double box = 5.0 * 2.25;
    State unsorted = random_state(301, box, 5, true);
    State sorted = unsorted;
    // In the build's own cells (2 r_max + skin), as the engine sorts them.
    const double r_max = *std::max_element(unsorted.radius.begin(), unsorted.radius.end());
    sorted.permute(spatial_order(sorted, PeriodicBox(box), 2.0 * r_max + skin));
    for (const State* s : {&unsorted, &sorted}) {
        const NeighborList brute = brute_force_neighbor_list(*s, PeriodicBox(box), skin, pairs);
        for (int width : {1, 3, 4, 8, 16}) {
            GroupedNeighborList g;
            build_neighbor_list(*s, PeriodicBox(box), skin, pairs, width, true, g);
            const auto n = static_cast<std::int64_t>(s->size());
            const std::int64_t groups = (n + width - 1) / width;
            const std::string what = std::string(s == &sorted ? "cell order" : "random order") + ", width " +
                                     std::to_string(width);
            ASSERT_EQ(g.width, width) << what;
            ASSERT_EQ(g.particles, n) << what;
            ASSERT_EQ(g.groups(), groups) << what;
            ASSERT_EQ(g.count.size(), static_cast<std::size_t>(groups * width)) << what;
            ASSERT_EQ(g.pair.size(), g.neighbors.size()) << what;
            std::int64_t slots = 0;
            for (std::int64_t grp = 0; grp < groups; ++grp) {
                EXPECT_EQ(g.start[grp], slots) << what << ", group " << grp;
                std::int32_t longest = 0;
                for (std::int64_t l = 0; l < width; ++l) {
                    const std::int64_t i = grp * width + l;
                    const std::int32_t want = i < n ? brute.offsets[i + 1] - brute.offsets[i] : 0;
                    ASSERT_EQ(g.count[i], want) << what << ", particle " << i;
                    longest = std::max(longest, want);
                }
                ASSERT_EQ(g.rows[grp], longest) << what << ", group " << grp;
                for (std::int64_t l = 0; l < width; ++l) {
                    const std::int64_t i = grp * width + l;
                    for (std::int32_t m = 0; m < longest; ++m) {
                        const std::int64_t k = g.start[grp] + m * width + l;
                        ASSERT_EQ(g.slot(i, m), k);
                        if (m < g.count[i]) {
                            const std::int32_t j = brute.neighbors[brute.offsets[i] + m];
                            ASSERT_EQ(g.neighbors[k], j) << what << ", particle " << i << ", neighbour " << m;
                            ASSERT_EQ(g.pair[k], s->species[i] * 2 + s->species[j]) << what;
                        } else {
                            ASSERT_EQ(g.neighbors[k], 0) << what << ", padding of particle " << i;
                            ASSERT_EQ(g.pair[k], 0) << what << ", padding of particle " << i;
                        }
                    }
                }
                slots += static_cast<std::int64_t>(longest) * width;
            }
            EXPECT_EQ(static_cast<std::int64_t>(g.neighbors.size()), slots) << what;
        }
    }
}

// The grouped build splits the groups between threads; the list must not depend on the split.
TEST(NeighborList, GroupedBuildIsTheSameForAnyThreadCount) {
    const PairTable pairs = two_species_only_self_pairs();
    const double box = 6.0 * 2.25;
    const State s = random_state(1001, box, 19, true);
    GroupedNeighborList serial;
    build_neighbor_list(s, PeriodicBox(box), 0.25, pairs, 8, true, serial, false);
    ASSERT_GT(serial.neighbors.size(), 1000u);
    const int saved = omp_get_max_threads();
    for (int threads : {1, 2, 3, 7}) {
        omp_set_num_threads(threads);
        GroupedNeighborList list;
        build_neighbor_list(s, PeriodicBox(box), 0.25, pairs, 8, true, list, true);
        EXPECT_EQ(list.start, serial.start) << threads << " threads";
        EXPECT_EQ(list.rows, serial.rows) << threads << " threads";
        EXPECT_EQ(list.count, serial.count) << threads << " threads";
        EXPECT_EQ(list.neighbors, serial.neighbors) << threads << " threads";
        EXPECT_EQ(list.pair, serial.pair) << threads << " threads";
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
