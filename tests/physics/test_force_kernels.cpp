// The vector force kernels (AVX2, AVX-512, picked at run time; AVX-512 also vectorises the update)
// against the scalar loop: the same pair forces summed in the same order with the same IEEE
// operations, so the trajectories must be bit-identical (core/src/simd_forces.hpp), not merely close.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "engine_fixture.hpp"
#include "packlab/error.hpp"
#include "packlab/force_kernel.hpp"

using namespace packlab;
using namespace packlab::testing;

namespace {

// PACKLAB_KERNEL set for one scope (the engine reads it when it is built).
class KernelOverride {
public:
    explicit KernelOverride(const char* value) {
        if (const char* old = std::getenv("PACKLAB_KERNEL")) m_old = old;
        setenv("PACKLAB_KERNEL", value, 1);
    }
    ~KernelOverride() {
        if (m_old) setenv("PACKLAB_KERNEL", m_old->c_str(), 1);
        else unsetenv("PACKLAB_KERNEL");
    }
    KernelOverride(const KernelOverride&) = delete;
    KernelOverride& operator=(const KernelOverride&) = delete;

private:
    std::optional<std::string> m_old;
};

bool cpu_runs(const char* kernel) {
    return std::string(kernel) == "avx512" ? __builtin_cpu_supports("avx512f") : __builtin_cpu_supports("avx2");
}

// 501 particles (no whole number of 4- or 8-particle groups) of two species placed at half size
// and blown up to a volume fraction of about 0.66: every particle is pressed into its neighbours.
// Particle 1 is moved onto particle 0's centre, so the coincident-centres branch runs too.
struct Scenario {
    EngineConfig config;
    State state;
};

Scenario compressed_two_species(bool same_law, double local_damping) {
    Scenario s;
    const double box = std::cbrt((301 * sphere_volume(1.0) + 200 * sphere_volume(0.7)) / 0.66);
    Random rng(11);
    place_random(s.state, PeriodicBox(box), {{0, 301, 0.5, 1.0}, {1, 200, 0.35, 1.0}}, rng);
    for (std::size_t i = 0; i < s.state.size(); ++i) s.state.radius[i] *= 2.0;
    s.state.x[1] = s.state.x[0]; s.state.y[1] = s.state.y[0]; s.state.z[1] = s.state.z[0];
    s.config.box_edge = box;
    s.config.species.push_back({"big", 1.0, 1.0, 2e4, 0.0});
    s.config.species.push_back({"small", 0.7, same_law ? 1.0 : 0.5, same_law ? 2e4 : 5e3, 0.0});
    s.config.laws.assign(4, PairLaw{true, 0.0, 50.0});
    if (!same_law) {
        s.config.law(0, 1).viscous_normal = s.config.law(1, 0).viscous_normal = 20.0;
        s.config.law(1, 1).viscous_normal = 5.0;
    }
    s.config.local_damping = local_damping;
    s.config.parallel_threshold = 0;
    return s;
}

// Positions, velocities and forces by particle id after `steps` steps with kernel `kernel`.
std::vector<double> trajectory_end(const Scenario& setup, const char* kernel, int steps, ForceKernel& used) {
    const KernelOverride k(kernel);
    Engine e(setup.config, setup.state);
    used = e.force_kernel();
    e.run(steps);
    const State& s = e.state();
    std::vector<double> out(9 * s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
        const auto at = 9 * static_cast<std::size_t>(s.id[i] - 1);
        const double v[9] = {s.x[i], s.y[i], s.z[i], s.vx[i], s.vy[i], s.vz[i], s.fx[i], s.fy[i], s.fz[i]};
        std::memcpy(&out[at], v, sizeof v);
    }
    return out;
}

void expect_bit_identical(const Scenario& setup, const char* kernel) {
    if (!cpu_runs(kernel)) GTEST_SKIP() << "this CPU has no " << kernel;
    ForceKernel scalar_used, vector_used;
    const std::vector<double> scalar = trajectory_end(setup, "scalar", 400, scalar_used);
    const std::vector<double> vec = trajectory_end(setup, kernel, 400, vector_used);
    ASSERT_EQ(scalar_used, ForceKernel::scalar);
    ASSERT_EQ(std::string(force_kernel_name(vector_used)), kernel);
    ASSERT_EQ(scalar.size(), vec.size());
    std::size_t differ = 0, first = scalar.size();
    for (std::size_t k = 0; k < scalar.size(); ++k)
        if (std::memcmp(&scalar[k], &vec[k], sizeof(double)) != 0) {
            ++differ;
            if (first == scalar.size()) first = k;
        }
    EXPECT_EQ(differ, 0u) << "first difference: particle id " << first / 9 + 1 << " column " << first % 9 << ": "
                          << scalar[first % scalar.size()] << " against " << vec[first % vec.size()];
}

}  // namespace

// Per-pair laws (stiffness and gamma_n differ by pair type: the lookup path) with local damping.
TEST(ForceKernels, Avx512PairLawsAreBitIdenticalToScalar) { expect_bit_identical(compressed_two_species(false, 0.3), "avx512"); }
TEST(ForceKernels, Avx2PairLawsAreBitIdenticalToScalar) { expect_bit_identical(compressed_two_species(false, 0.3), "avx2"); }
// One law for every pair (the broadcast path), viscous damping only: the peer benchmark's model.
TEST(ForceKernels, Avx512OneLawIsBitIdenticalToScalar) { expect_bit_identical(compressed_two_species(true, 0.0), "avx512"); }
TEST(ForceKernels, Avx2OneLawIsBitIdenticalToScalar) { expect_bit_identical(compressed_two_species(true, 0.0), "avx2"); }

// Without viscous normal damping the kernels take their other branch (1/d alone).
TEST(ForceKernels, Avx512WithoutViscousDampingIsBitIdenticalToScalar) {
    Scenario s = compressed_two_species(false, 0.7);
    for (auto& law : s.config.laws) law.viscous_normal = 0.0;
    expect_bit_identical(s, "avx512");
}

// Global viscous damping with local damping: every branch of the vector update at once.
TEST(ForceKernels, Avx512WithGlobalAndLocalDampingIsBitIdenticalToScalar) {
    Scenario s = compressed_two_species(false, 0.3);
    s.config.viscous_damping = 0.8;
    expect_bit_identical(s, "avx512");
}

TEST(ForceKernels, FrictionAlwaysRunsTheScalarLoop) {
    const KernelOverride k("auto");
    Scenario s = compressed_two_species(true, 0.3);
    s.config.species[0].shear_stiffness = s.config.species[1].shear_stiffness = 1e4;
    for (auto& law : s.config.laws) law.friction = 0.5;
    EXPECT_EQ(Engine(s.config, s.state).force_kernel(), ForceKernel::scalar);
}

TEST(ForceKernels, UnknownKernelNameIsRefusedNamingTheVariable) {
    const KernelOverride k("avx1024");
    try {
        selected_force_kernel();
        FAIL() << "PACKLAB_KERNEL=avx1024 was accepted";
    } catch (const UserError& e) {
        EXPECT_NE(std::string(e.what()).find("PACKLAB_KERNEL=avx1024"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("scalar"), std::string::npos) << e.what();
    }
}
