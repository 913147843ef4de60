// Hard cases of the engine (issue 7): a 1e5 stiffness contrast with a shear/normal ratio of 1e-5,
// particles on the box faces and corners and far outside it, and an undamped run of 1e6 steps.
#include <gtest/gtest.h>

#include <omp.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include "../physics/engine_fixture.hpp"
#include "packlab/random.hpp"

using namespace packlab;
using namespace packlab::testing;

namespace {

// Index of the particle with stable id `id` (the engine may reorder particles).
std::size_t index_of(const State& s, std::int64_t id) {
    for (std::size_t i = 0; i < s.size(); ++i)
        if (s.id[i] == id) return i;
    ADD_FAILURE() << "no particle " << id;
    return 0;
}

// Small systems over many steps run on one thread: with ~100 particles a step is a few
// microseconds of work, less than the cost of waking a second thread twice per step, and the
// results are bit-identical for any thread count anyway (tested in physics/ and vem/).
struct OneThread {
    int before = omp_get_max_threads();
    OneThread() { omp_set_num_threads(1); }
    ~OneThread() { omp_set_num_threads(before); }
};

}  // namespace

// 3. Two species whose normal stiffnesses differ by 1e5, both with k_s / k_n = 1e-5 (the paper's
// 1e-2 / 1e3) and friction, so shear springs and rotations are built. The automatic step must be
// 0.2 sqrt(m_eff / K) of the stiffest pair (stiff-stiff, K = 1e5 / 2); with it, an undamped gas
// of both species stays finite, its energy cannot grow beyond the leapfrog error (friction only
// dissipates), and no contact stores more than the whole energy.
TEST(HardEngine, StiffnessContrast1e5TimeStepFollowsTheStiffestPair) {
    const OneThread one;
    double box = 0;
    State s = random_gas(200, 1.0, 0.3, 21, box);
    Random rng(22);
    for (std::size_t i = 0; i < s.size(); ++i) {
        s.species[i] = static_cast<int>(i % 2);  // half soft, half stiff; same radius and mass 1
        s.vx[i] = rng.uniform(-0.05, 0.05);
        s.vy[i] = rng.uniform(-0.05, 0.05);
        s.vz[i] = rng.uniform(-0.05, 0.05);
    }
    EngineConfig c;
    c.box_edge = box;
    const double density = 3.0 / (4.0 * pi);  // unit mass
    c.species.push_back({"soft", 1.0, density, 1.0, 1e-5});
    c.species.push_back({"stiff", 1.0, density, 1e5, 1e-5 * 1e5});
    c.laws.assign(4, PairLaw{true, 0.5, 0.0});
    c.local_damping = 0.0;
    Engine e(c, s);
    ASSERT_TRUE(e.has_shear());
    // Critical steps sqrt(m_eff / K): stiff-stiff sqrt(0.5 / 5e4) = 3.2e-3, soft-stiff ~0.7,
    // soft-soft 1; shear sqrt(0.4 m_eff / K_s) is larger for every pair (K_s <= 0.5).
    const double expected_dt = 0.2 * std::sqrt(0.5 / (1e5 * 1e5 / (2e5)));
    EXPECT_NEAR(e.time_step(), expected_dt, 1e-15);

    const Diagnostics d0 = e.diagnostics();
    const double e0 = d0.kinetic_energy + d0.strain_energy;
    const double kn[2] = {1.0, 1e5};
    // Leapfrog's energy error for a linear contact is at most (w dt)^2 / (4 - (w dt)^2) of the
    // colliding pair's energy, ~1 % for the stiff pairs (w dt = 0.2) and negligible for the others;
    // over this run (~2 collisions per particle by Enskog's rate at phi = 0.3) even errors of one
    // sign stay below 10 % of the total, while a step set by the soft pair (w dt ~ 60) would grow
    // the energy by orders of magnitude within a few collisions.
    double worst_growth = 0.0, worst_share = 0.0;
    for (int chunk = 0; chunk < 20; ++chunk) {
        e.run(1000);
        const Diagnostics d = e.diagnostics();
        ASSERT_EQ(d.non_finite, 0);
        const double et = d.kinetic_energy + d.strain_energy;
        ASSERT_TRUE(std::isfinite(et));
        worst_growth = std::max(worst_growth, et / e0 - 1.0);
        // No contact holds more elastic energy than the whole system: 1/2 K delta^2 <= E(t).
        const State& st = e.state();
        const PeriodicBox pb(box);
        for (std::size_t i = 0; i < st.size(); ++i)
            for (std::size_t j = i + 1; j < st.size(); ++j) {
                const double dx = pb.image(st.x[i] - st.x[j]), dy = pb.image(st.y[i] - st.y[j]),
                             dz = pb.image(st.z[i] - st.z[j]);
                const double delta = 2.0 - std::sqrt(dx * dx + dy * dy + dz * dz);
                if (delta <= 0) continue;
                const double k = kn[st.species[i]] * kn[st.species[j]] / (kn[st.species[i]] + kn[st.species[j]]);
                worst_share = std::max(worst_share, 0.5 * k * delta * delta / et);
            }
    }
    EXPECT_GT(e.rebuilds(), 1);  // the gas moved
    EXPECT_LT(worst_growth, 0.10);
    EXPECT_LE(worst_share, 1.0);
    std::printf("stiffness contrast 1e5: dt %.6g, largest energy growth %.3g of E0, largest contact share %.3g\n",
                e.time_step(), worst_growth, worst_share);
}

// 5. Centres exactly on the faces (x = 0, x = L) and corners, and far outside the box (1e6 L,
// -3.5 L): the engine must wrap them exactly into [0, L) and the contact forces must be the
// minimum-image analytic ones, F = K delta along the line of centres, K = k/2 = 1/2. All
// coordinates are dyadic, so every wrapped position and difference is exact.
TEST(HardEngine, FacesCornersAndFarImagesGiveTheMinimumImageForces) {
    const double L = 16.0;
    struct P {
        std::int64_t id;
        double x, y, z;   // as given
        double wx, wy, wz;  // where they must land
    };
    const std::vector<P> given = {
        {1, 0.0, 8.0, 8.0, 0.0, 8.0, 8.0},                          // on the face x = 0
        {2, 1e6 * L + 14.5, -3.5 * L, 8.0, 14.5, 8.0, 8.0},         // 1e6 L and -3.5 L away
        {3, L, L, L, 0.0, 0.0, 0.0},                                // on the far corner
        {4, -0.625, 1e6 * L - 0.625, -3.0 * L - 0.625, 15.375, 15.375, 15.375},  // by the corner, outside
        {5, -3.5 * L, 8.0, 0.0, 8.0, 8.0, 0.0},                     // -3.5 L, on the face z = 0
        {6, 8.0 + 1e6 * L, 8.0, -1.25, 8.0, 8.0, 14.75},            // across the face z = 0 from 5
        {7, 0.0, L, 8.0, 0.0, 0.0, 8.0},                            // on an edge, touching nobody
    };
    // Expected forces. 1-2: image distance 1.5 along x (2 sits at -1.5 from 1), delta 0.5.
    // 3-4: 4 sits at (-0.625, -0.625, -0.625) from 3, d = 0.625 sqrt 3, along (1,1,1)/sqrt 3.
    // 5-6: 6 sits at z = -1.25 from 5, delta 0.75 along z.
    const double K = 0.5, d34 = 0.625 * std::sqrt(3.0), f34 = K * (2.0 - d34) / std::sqrt(3.0);
    std::map<std::int64_t, std::array<double, 3>> expected = {
        {1, {K * 0.5, 0, 0}}, {2, {-K * 0.5, 0, 0}}, {3, {f34, f34, f34}}, {4, {-f34, -f34, -f34}},
        {5, {0, 0, K * 0.75}}, {6, {0, 0, -K * 0.75}}, {7, {0, 0, 0}}};

    for (double shift : {0.0, 0.5 * L + 0.125}) {  // and the whole configuration moved across the faces
        State s;
        for (const P& p : given) s.add(p.id, 0, p.x + shift, p.y + shift, p.z - shift, 1.0, 1.0);
        Engine e(one_species(L), s);
        const State& st = e.state();
        const PeriodicBox box(L);
        for (const P& p : given) {
            const std::size_t i = index_of(st, p.id);
            EXPECT_EQ(st.x[i], box.wrap(p.wx + shift)) << p.id;
            EXPECT_EQ(st.y[i], box.wrap(p.wy + shift)) << p.id;
            EXPECT_EQ(st.z[i], box.wrap(p.wz - shift)) << p.id;
            for (double v : {st.x[i], st.y[i], st.z[i]}) {
                EXPECT_GE(v, 0.0) << p.id;
                EXPECT_LT(v, L) << p.id;
            }
        }
        // The forces of the first step are computed at these positions (velocities are zero).
        e.run(1);
        for (const P& p : given) {
            const std::size_t i = index_of(st, p.id);
            const auto& f = expected[p.id];
            EXPECT_NEAR(st.fx[i], f[0], 1e-15) << p.id << " shift " << shift;
            EXPECT_NEAR(st.fy[i], f[1], 1e-15) << p.id << " shift " << shift;
            EXPECT_NEAR(st.fz[i], f[2], 1e-15) << p.id << " shift " << shift;
        }
        // Newton's third law holds bit for bit across the boundary (the minimum image is antisymmetric).
        EXPECT_EQ(st.fx[index_of(st, 1)], -st.fx[index_of(st, 2)]);
        EXPECT_EQ(st.fy[index_of(st, 3)], -st.fy[index_of(st, 4)]);
        EXPECT_EQ(st.fz[index_of(st, 5)], -st.fz[index_of(st, 6)]);
        EXPECT_EQ(e.diagnostics().contacts, 3);
    }
}

// 6. An undamped run of 1e6 steps: 108 spheres in a compressed FCC crystal (nearest neighbours
// overlapping by 1 % of d), vibrating with random velocities far too small to open a contact, so
// the force is smooth and the motion nearly harmonic. For a harmonic mode of frequency w, leapfrog
// conserves a modified energy exactly, and the energy E = KE(v sync) + PE(x) oscillates about it
// without drift: |E(t) - E(0)| <= (w dt)^2 / (4 - (w dt)^2) E_vib (E_vib: the energy above the
// static lattice). Gershgorin's theorem on the dynamical matrix bounds w_max: a sphere's diagonal
// block is sum K n n^T = 4 K I over FCC's 12 bond directions, and its 12 off-diagonal blocks have
// norm K each, plus the prestress terms F/d = K delta/d (1 %), so w_max^2 <= 16 K (1 + delta/d) / m
// and w_max dt <= 0.57 with dt = 0.2: |E(t) - E(0)| <= 0.088 E_vib. The assertion allows twice that
// for the anharmonic terms. Any secular drift over 1e6 steps (a non-symplectic update, a lost
// contact, forces that are not antisymmetric) would pass it.
TEST(HardEngine, UndampedMillionStepsEnergyDriftIsBoundedByTheLeapfrogError) {
    const OneThread one;
    const int n = 3;
    const double d0 = 1.98, a = d0 * std::sqrt(2.0), L = n * a;  // nearest-neighbour distance a / sqrt 2
    const double basis[4][3] = {{0, 0, 0}, {0, 0.5, 0.5}, {0.5, 0, 0.5}, {0.5, 0.5, 0}};
    State s;
    std::int64_t id = 0;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                for (const auto& b : basis) s.add(++id, 0, (i + b[0] + 0.25) * a, (j + b[1] + 0.25) * a, (k + b[2] + 0.25) * a, 1.0, 1.0);
    Random rng(7);
    double p[3] = {0, 0, 0};
    for (std::size_t i = 0; i < s.size(); ++i) {
        s.vx[i] = rng.uniform(-1e-3, 1e-3); s.vy[i] = rng.uniform(-1e-3, 1e-3); s.vz[i] = rng.uniform(-1e-3, 1e-3);
        p[0] += s.vx[i]; p[1] += s.vy[i]; p[2] += s.vz[i];
    }
    const double count = static_cast<double>(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {  // no drift of the whole crystal
        s.vx[i] -= p[0] / count; s.vy[i] -= p[1] / count; s.vz[i] -= p[2] / count;
    }
    EngineConfig c = one_species(L);
    c.sort_spatially = false;  // synchronised_energy needs a fixed particle order
    Engine e(c, s);
    // The static lattice: 6 bonds per sphere, each 1/2 K delta^2 with K = 1/2, delta = 2 - d0.
    const double e_static = 108 * 6 * 0.5 * 0.5 * (2.0 - d0) * (2.0 - d0);
    EXPECT_NEAR(e.diagnostics().strain_energy / e_static, 1.0, 1e-12);
    EXPECT_EQ(e.diagnostics().contacts, 108 * 6);
    EXPECT_NEAR(e.time_step(), 0.2, 1e-15);  // 0.2 sqrt(m_eff / K) = 0.2 sqrt(0.5 / 0.5)

    const double e0 = synchronised_energy(e);
    const double e_vib = e0 - e_static;
    ASSERT_GT(e_vib, 0.0);
    const double delta = 2.0 - d0, K = 0.5;
    const double wdt = e.time_step() * std::sqrt(16.0 * K * (1.0 + delta / d0) / 1.0);
    const double bound = 2.0 * wdt * wdt / (4.0 - wdt * wdt) * e_vib;
    double worst = 0.0, last = 0.0;
    for (int chunk = 1; chunk <= 10; ++chunk) {
        e.run(100000 - 1);  // synchronised_energy advances one more step
        const double et = synchronised_energy(e);
        ASSERT_TRUE(std::isfinite(et));
        worst = std::max(worst, std::fabs(et - e0));
        last = et - e0;
        EXPECT_EQ(e.diagnostics().contacts, 108 * 6) << "a contact opened: the bound no longer applies";
    }
    EXPECT_EQ(e.steps_done(), 1000001);
    std::printf("undamped 1e6 steps: relative energy drift (E(1e6) - E0) / E0 = %.3g, / E_vib = %.3g; largest "
                "|E(t) - E0| / E_vib = %.3g (bound %.3g)\n",
                last / e0, last / e_vib, worst / e_vib, bound / e_vib);
    EXPECT_LE(worst, bound);
    EXPECT_EQ(e.diagnostics().non_finite, 0);
}
