// SI and reduced scenes give the same reduced trajectory; degenerate configurations stay finite.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <unistd.h>

#include "engine_fixture.hpp"
#include "packlab/error.hpp"
#include "packlab/packing.hpp"
#include "packlab/scene.hpp"
#include "packlab/simulation.hpp"

using namespace packlab;
using namespace packlab::testing;

namespace {
std::string write_scene(const std::string& name, double radius, double density, double stiffness) {
    const auto dir = std::filesystem::temp_directory_path() / ("packlab_units_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const auto path = (dir / name).string();
    std::ofstream(path) << "[scene]\nseed = 4\n[box]\nvolume_fraction = 0.3\n"
                        << "[[species]]\nname = \"s\"\nradius = " << fmt::format("{}", radius)
                        << "\ndensity = " << fmt::format("{}", density) << "\nnormal_stiffness = "
                        << fmt::format("{}", stiffness) << "\ncount = 300\n"
                        << "[[contact]]\nbetween = [\"s\", \"s\"]\n[damping]\nlocal = 0.7\n"
                        << "[start]\nradius_scale = 0.9\n";
    return path;
}

std::vector<double> reduced_trajectory(const Scene& scene) {
    State s = initial_state(scene);
    for (double& r : s.radius) r /= scene.radius_scale;
    Engine e(scene.engine, s);
    std::vector<double> out;
    for (int k = 0; k < 5; ++k) {
        e.run(200);
        for (std::size_t i = 0; i < e.state().size(); ++i) out.push_back(e.state().x[i]);
    }
    return out;
}
}  // namespace

// Reduced units make the trajectory independent of the SI scale: the paper's particle
// (r = 2.5e-7 m, rho = 3690 kg/m^3, k = 1e3 N/m, so m ~ 2.4e-16 kg and dt ~ 1e-10 s) and a scene
// already in reduced numbers (r = 1, m = 1, k = 1) are the same problem.
TEST(Units, SiAndScaledScenesGiveTheSameReducedTrajectory) {
    const Scene si = load_scene(write_scene("si.toml", 2.5e-7, 3690.0, 1e3));
    const Scene scaled = load_scene(write_scene("scaled.toml", 1.0, 3.0 / (4.0 * pi), 1.0));
    EXPECT_NEAR(si.units.mass(), 2.4150993524e-16, 1e-25);
    EXPECT_NEAR(scaled.units.mass(), 1.0, 1e-15);
    const auto a = reduced_trajectory(si);
    const auto b = reduced_trajectory(scaled);
    ASSERT_EQ(a.size(), b.size());
    // Reduced values are formed as ratios to the reference species, so both scenes reduce to the
    // same numbers exactly and the (chaotic) trajectories agree bit for bit.
    EXPECT_EQ(a, b);
}

TEST(HardCases, IdenticalCentresSeparateAlongTheDocumentedDirection) {
    EngineConfig c = one_species(20.0);
    c.local_damping = 0.7;
    State s;
    s.add(1, 0, 10.0, 10.0, 10.0, 1.0, 1.0);
    s.add(2, 0, 10.0, 10.0, 10.0, 1.0, 1.0);
    Engine e(c, s);
    e.run(2000);
    const State& st = e.state();
    const std::size_t one = st.id[0] == 1 ? 0 : 1, two = 1 - one;
    // Documented: the lower id is pushed towards +x.
    EXPECT_GT(st.x[one], st.x[two]);
    EXPECT_DOUBLE_EQ(st.y[one], 10.0);
    EXPECT_EQ(e.diagnostics().non_finite, 0);
    EXPECT_GE(std::fabs(st.x[one] - st.x[two]), 1.9);  // pushed (almost) apart
}

TEST(HardCases, FiftyPercentOverlapAndAFeatherweightNeighbourStayFinite) {
    EngineConfig c;
    c.box_edge = 12.0;
    c.species.push_back({"heavy", 1.0, 1.0, 1.0, 0.0});
    c.species.push_back({"light", 1.0, 1e-4, 1.0, 0.0});  // same size, 1e-4 of the mass
    c.laws.assign(4, PairLaw{true, 0.0, 0.0});
    c.local_damping = 0.0;
    c.sort_spatially = false;  // synchronised_energy needs a fixed particle order
    State s;
    s.add(1, 0, 5.0, 6.0, 6.0, 1.0, 1.0);
    s.add(2, 1, 6.0, 6.0, 6.0, 1.0, 1.0);   // 50 % of a radius overlap with particle 1
    s.add(3, 0, 7.6, 6.0, 6.0, 1.0, 1.0);   // and squeezed from the other side
    Engine e(c, s);
    // The automatic step follows the lightest pair: sqrt(m_eff / K) with m_eff ~ 1e-4 m.
    const double m_light = sphere_mass(1.0, 1e-4), m_heavy = sphere_mass(1.0, 1.0);
    EXPECT_NEAR(e.time_step(), 0.2 * std::sqrt((m_light * m_light / (2 * m_light)) / 0.5), 1e-12);
    e.run(20000);
    const Diagnostics d = e.diagnostics();
    EXPECT_EQ(d.non_finite, 0);
    EXPECT_TRUE(std::isfinite(d.kinetic_energy));
    // Undamped and elastic: the energy stored in the initial overlaps is conserved, neither lost
    // nor gained from an instability. E0 = sum of K_eff delta^2 / 2 over the two contacts, with
    // K_eff = 1 * 1 / (1 + 1) = 0.5 (springs in series) and overlaps delta = 1 and 0.4: 0.29, all
    // of it strain at rest. Leapfrog conserves a shadow energy; the synchronised energy
    // (engine_fixture.hpp) differs from it by at most (omega dt)^2 / 4 relative, and omega dt is at
    // most 0.2 here (the step is 0.2 of the stiffest, lightest pair's sqrt(m_eff / K)): 1 %.
    (void)m_heavy;
    const double e0 = 0.5 * 0.5 * 1.0 * 1.0 + 0.5 * 0.5 * 0.4 * 0.4;
    const double e1 = synchronised_energy(e);
    EXPECT_NEAR(e1, e0, 0.01 * e0) << "relative change " << (e1 - e0) / e0;
}

TEST(HardCases, FarOutsideTheBoxIsWrappedExactly) {
    const PeriodicBox box(7.3);
    for (double x : {1e6 * 7.3 + 0.3, -1e6 * 7.3 + 0.3, 7.3, 0.0, -1e-300, 3.0 * 7.3}) {
        const double w = box.wrap(x);
        EXPECT_GE(w, 0.0) << x;
        EXPECT_LT(w, 7.3) << x;
        // fmod is exact: the wrapped coordinate differs from x by a whole number of edges, to the
        // rounding of the one representable result.
        const double expected = std::fmod(x, 7.3) < 0 ? std::fmod(x, 7.3) + 7.3 : std::fmod(x, 7.3);
        if (expected < 7.3) {
            EXPECT_EQ(w, expected) << x;
        }
    }
    EngineConfig c = one_species(7.3);
    State s;
    s.add(1, 0, 1e6 * 7.3 + 0.3, -2e6 * 7.3 + 1.0, 7.3, 1.0, 1.0);
    Engine e(c, s);
    EXPECT_NEAR(e.state().x[0], 0.3, 1e-8);
    EXPECT_NEAR(e.state().y[0], 1.0, 1e-8);
    EXPECT_EQ(e.state().z[0], 0.0);  // exactly on the far face maps to the near one
}

// A scene with a start packing keeps only the file's box and species names, not its particles
// (56 B per particle held for the whole run otherwise): initial_state reads the file again. If the
// file's box changed since the scene was read, the scene's checks no longer hold: refused, naming
// the file.
TEST(StartPacking, TheSceneKeepsNoParticlesAndTheStateIsReadFromTheFile) {
    const auto dir = std::filesystem::temp_directory_path() / ("packlab_start_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const std::string packing_path = (dir / "start.packing").string();
    Packing file;
    file.box_edge = 10.0;
    file.species_names = {"s"};
    for (int k = 0; k < 5; ++k) file.particles.push_back({k + 1, 0, 1.0 + 2.0 * k, 2.0, 3.0, 0.5, 0.0});
    write_packing(packing_path, file);
    const std::string scene_path = (dir / "scene.toml").string();
    std::ofstream(scene_path) << "[scene]\nseed = 1\n[[species]]\nname = \"s\"\nradius = 0.5\ndensity = 1\n"
                              << "normal_stiffness = 1\n[[contact]]\nbetween = [\"s\", \"s\"]\n"
                              << "[start]\npacking = \"start.packing\"\n";
    const Scene scene = load_scene(scene_path);
    EXPECT_TRUE(scene.start.particles.empty());
    EXPECT_EQ(scene.start.box_edge, 10.0);
    const State s = initial_state(scene);
    ASSERT_EQ(s.size(), 5u);
    for (std::size_t i = 0; i < s.size(); ++i) {
        EXPECT_EQ(s.id[i], static_cast<std::int64_t>(i + 1));
        EXPECT_DOUBLE_EQ(s.x[i] * scene.units.length(), 1.0 + 2.0 * static_cast<double>(i));
    }
    file.box_edge = 12.0;
    write_packing(packing_path, file);
    try {
        (void)initial_state(scene);
        ADD_FAILURE() << "a start packing whose box changed was accepted";
    } catch (const UserError& e) {
        EXPECT_NE(std::string(e.what()).find(packing_path), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("the box changed"), std::string::npos) << e.what();
    }
    std::filesystem::remove_all(dir);
}
