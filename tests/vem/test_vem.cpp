// The VEM protocol end to end on small systems: target CN, bounds, determinism, resume, bad input.
#include <gtest/gtest.h>

#include <omp.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>
#include <sstream>
#include <unistd.h>

#include "packlab/error.hpp"
#include "packlab/packing.hpp"
#include "packlab/plugin_loader.hpp"
#include "packlab/protocol.hpp"
#include "packlab/registry.hpp"
#include "packlab/scene.hpp"
#include "../common/vem_harness.hpp"

namespace fs = std::filesystem;
using namespace packlab;

namespace {

using namespace packlab::testing;
Registry& registry() { return vem_registry(); }
fs::path temp_dir(const std::string& name) { return fresh_dir("vem", name); }

// A small VEM scene: 150 structural and 150 void particles at Phi_S = 0.4.
std::string small_scene(const std::string& extra = "") {
    return "[protocol]\nname = \"vem\"\nn_structural = 150\nn_void = 150\nvolume_fraction = 0.4\n"
           "steps_per_cycle = 1500\nblowup_steps = 4\nblowup_relax_steps = 800\nseed = 3\n" + extra;
}

using Outcome = VemOutcome;

Outcome run_scene(const fs::path& dir, const std::string& text, bool resume = false, int stop_after_stage = -1,
                  const SnapshotHook& on_snapshot = {}) {
    return run_vem_scene(dir, text, resume, stop_after_stage, on_snapshot);
}

}  // namespace

TEST(Vem, SmallRunReachesTheTargetWithinTheOverlapBound) {
    const Outcome o = run_scene(temp_dir("small"), small_scene());
    ASSERT_FALSE(o.interrupted);
    ASSERT_EQ(o.packing.particles.size(), 150u);  // voids deleted
    // Box from N_S and Phi_S alone: L = r_S (4 pi N_S / (3 Phi_S))^(1/3) (METHOD.md s.2).
    EXPECT_NEAR(o.packing.box_edge, 2.5e-7 * std::cbrt(4.0 * 3.14159265358979 * 150 / (3 * 0.4)), 1e-15);
    const double cn = json_value(o.run_json, "cn");
    EXPECT_GE(cn, 4.7);  // the default target at Phi_S = 0.4
    EXPECT_NE(o.run_json.find("\"target_reached\": true"), std::string::npos);
    EXPECT_LT(json_value(o.run_json, "max_overlap"), 0.05);
    EXPECT_EQ(o.run_json.find("null"), std::string::npos);  // no NaN or Inf anywhere
    for (const auto& p : o.packing.particles) {
        EXPECT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
        EXPECT_DOUBLE_EQ(p.radius, 2.5e-7);  // fully blown up
    }
    // The history has every blow-up step and at least one cycle, CN last equal to the result.
    EXPECT_NE(o.history.find("blowup,4,"), std::string::npos);
    EXPECT_NE(o.history.find("cycle,1,"), std::string::npos);
}

TEST(Vem, SameSeedIsBitIdenticalAcrossRunsAndThreadCounts) {
    // 300 particles run on one thread by default (parallel_threshold): force every thread.
    const std::string text = small_scene("[integrator]\nparallel_threshold = 0\n");
    omp_set_num_threads(1);
    const Outcome a = run_scene(temp_dir("one"), text);
    omp_set_num_threads(2);
    const Outcome b = run_scene(temp_dir("two"), text);
    const Outcome c = run_scene(temp_dir("again"), small_scene());  // the default threshold
    ASSERT_EQ(a.packing.particles.size(), b.packing.particles.size());
    for (std::size_t i = 0; i < a.packing.particles.size(); ++i) {
        EXPECT_EQ(a.packing.particles[i].x, b.packing.particles[i].x);
        EXPECT_EQ(a.packing.particles[i].y, b.packing.particles[i].y);
        EXPECT_EQ(b.packing.particles[i].z, c.packing.particles[i].z);
    }
}

TEST(Vem, ResumeAfterAnInterruptionGivesTheIdenticalResult) {
    const Outcome whole = run_scene(temp_dir("whole"), small_scene());
    const fs::path dir = temp_dir("cut");
    // Stop after the 6th stage: 4 blow-up steps and 2 cycles are checkpointed.
    const Outcome first = run_scene(dir, small_scene(), false, 6);
    ASSERT_TRUE(first.interrupted);
    EXPECT_FALSE(fs::exists(dir / "out" / "packing.packing"));  // no half result
    const Outcome rest = run_scene(dir, small_scene(), true);
    ASSERT_FALSE(rest.interrupted);
    ASSERT_EQ(whole.packing.particles.size(), rest.packing.particles.size());
    for (std::size_t i = 0; i < whole.packing.particles.size(); ++i) {
        EXPECT_EQ(whole.packing.particles[i].x, rest.packing.particles[i].x);
        EXPECT_EQ(whole.packing.particles[i].y, rest.packing.particles[i].y);
        EXPECT_EQ(whole.packing.particles[i].z, rest.packing.particles[i].z);
    }
    // The history of the resumed run equals the uninterrupted one except for wall times.
    auto strip_wall = [](const std::string& h) {
        std::string out;
        std::istringstream in(h);
        for (std::string line; std::getline(in, line);) out += line.substr(0, line.rfind(',')) + "\n";
        return out;
    };
    EXPECT_EQ(strip_wall(whole.history), strip_wall(rest.history));
}

// With the blow-up's mass scaling, a resume in the blow-up (after step 2 of 4) and one at the first
// cycle (after step 4) give the uninterrupted run's packing and history bit for bit: a resumed engine
// starts at the true void mass, so each blow-up step must set its own scaled mass, and the cycles
// must get the true mass back whether or not the blow-up ran in this process.
TEST(Vem, BlowupMassScalingResumesIdenticallyInAndAfterTheBlowup) {
    const std::string scene = small_scene("blowup_mass_scaling = \"voids\"\n");
    const Outcome whole = run_scene(temp_dir("scaled_whole"), scene);
    for (int stage : {2, 4}) {
        const fs::path dir = temp_dir("scaled_cut" + std::to_string(stage));
        ASSERT_TRUE(run_scene(dir, scene, false, stage).interrupted) << stage;
        const Outcome rest = run_scene(dir, scene, true);
        ASSERT_FALSE(rest.interrupted);
        ASSERT_EQ(whole.packing.particles.size(), rest.packing.particles.size());
        for (std::size_t i = 0; i < whole.packing.particles.size(); ++i) {
            EXPECT_EQ(whole.packing.particles[i].x, rest.packing.particles[i].x) << stage;
            EXPECT_EQ(whole.packing.particles[i].y, rest.packing.particles[i].y) << stage;
            EXPECT_EQ(whole.packing.particles[i].z, rest.packing.particles[i].z) << stage;
        }
        auto strip_wall = [](const std::string& h) {
            std::string out;
            std::istringstream in(h);
            for (std::string line; std::getline(in, line);) out += line.substr(0, line.rfind(',')) + "\n";
            return out;
        };
        EXPECT_EQ(strip_wall(whole.history), strip_wall(rest.history)) << stage;
    }
}

// A stop requested in the middle of a cycle (the GUI's cancel) is honoured within a second, not at
// the end of the cycle; the cycle in progress is discarded, so the checkpoint and the last snapshot
// are the last finished cycle, and resuming gives the same packing as the uninterrupted run.
TEST(Vem, StopDuringACycleEndsWithinASecondAndResumesIdentically) {
    // 20000 steps per cycle on 300 particles: a cycle takes several tenths of a second, so a stop
    // 50 ms into cycle 2 lands inside it.
    const std::string text = small_scene("max_cycles = 40\n").replace(
        small_scene().find("steps_per_cycle = 1500"), 22, "steps_per_cycle = 20000");
    ASSERT_NE(text.find("steps_per_cycle = 20000"), std::string::npos);
    const Outcome whole = run_scene(temp_dir("mid_whole"), text);
    ASSERT_FALSE(whole.interrupted);

    std::vector<std::string> seen;
    std::thread stopper;
    std::chrono::steady_clock::time_point requested;
    const fs::path dir = temp_dir("mid_cut");
    const Outcome first = run_scene(dir, text, false, -1, [&](const StageSnapshot& shot, std::atomic<bool>& stop) {
        seen.push_back(shot.what);
        EXPECT_GE(shot.fraction, 0.0);
        EXPECT_LE(shot.fraction, 1.0);
        EXPECT_EQ(shot.state.particles.size(), 300u);  // voids included while running
        if (shot.what == "cycle 1")
            stopper = std::thread([&] {
                std::this_thread::sleep_for(std::chrono::milliseconds(50));
                requested = std::chrono::steady_clock::now();
                stop = true;
            });
    });
    const auto returned = std::chrono::steady_clock::now();
    stopper.join();
    ASSERT_TRUE(first.interrupted);
    EXPECT_LT(std::chrono::duration<double>(returned - requested).count(), 1.0);
    ASSERT_FALSE(seen.empty());
    EXPECT_EQ(seen.front(), "placement");
    EXPECT_EQ(seen.back(), "cycle 1");  // cycle 2 was discarded
    EXPECT_NE(first.history.find("cycle,1,"), std::string::npos);
    EXPECT_EQ(first.history.find("cycle,2,"), std::string::npos);

    const Outcome rest = run_scene(dir, text, true);
    ASSERT_FALSE(rest.interrupted);
    ASSERT_EQ(whole.packing.particles.size(), rest.packing.particles.size());
    for (std::size_t i = 0; i < whole.packing.particles.size(); ++i) {
        EXPECT_EQ(whole.packing.particles[i].x, rest.packing.particles[i].x);
        EXPECT_EQ(whole.packing.particles[i].z, rest.packing.particles[i].z);
    }
}

// Whole r_V0 steps overshoot the target (the CN jumps within a cycle); bisecting the last
// cycle's void radius from the state before it must land closer, and never below the target.
TEST(Vem, RefinementBisectsTheLastCycleTowardsTheTarget) {
    const Outcome plain = run_scene(temp_dir("plain"), small_scene());
    const double overshoot = json_value(plain.run_json, "cn");
    ASSERT_GT(overshoot - 4.7, 0.02) << "this seed no longer overshoots; pick one that does";
    const Outcome o = run_scene(temp_dir("refine"), small_scene("cn_tolerance = 0.02\nrefine_bisections = 8\n"));
    EXPECT_NE(o.history.find("refine,1,"), std::string::npos);
    const double cn = json_value(o.run_json, "cn");
    EXPECT_GE(cn, 4.7);
    EXPECT_LT(cn, overshoot);
    // Either within the tolerance, or the run says it could not get there.
    if (cn - 4.7 > 0.02) {
        EXPECT_NE(o.run_json.find("refinement ended"), std::string::npos) << o.history;
    }
}

// Loads and runs `text` as a scene, expecting a UserError containing `needle` and no output.
void expect_refused(const fs::path& dir, const std::string& text, const std::string& needle) {
    std::ofstream(dir / "scene.toml") << text;
    try {
        const Scene scene = load_scene((dir / "scene.toml").string(), {}, &registry());
        auto protocol = registry().make_protocol(scene.protocol_name);
        std::ostringstream log;
        ProtocolContext ctx;
        ctx.scene = &scene;
        ctx.params = &scene.protocol;
        ctx.out_dir = (dir / "out").string();
        ctx.log = &log;
        protocol->run(ctx);
        ADD_FAILURE() << "accepted, expected an error about " << needle;
    } catch (const UserError& e) {
        EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir / "out")) << needle;
}

TEST(Vem, BadParametersAreClearErrorsAndUnreachableTargetsAWarning) {
    const fs::path dir = temp_dir("bad");
    expect_refused(dir, small_scene("radius_structural = -1e-7\n"), "radius_structural");
    expect_refused(dir, small_scene("initial_void_radius = 0.0\n"), "initial_void_radius");
    expect_refused(dir, small_scene("colour = 3\n"), "unknown key 'colour'");
    // Phi_S >= 0.74 and N_V = 0 replace keys of the base scene (a repeated key is a TOML error).
    auto replace = [](std::string s, const std::string& from, const std::string& to) {
        s.replace(s.find(from), from.size(), to);
        return s;
    };
    expect_refused(dir, replace(small_scene(), "volume_fraction = 0.4", "volume_fraction = 0.75"), "volume_fraction");
    expect_refused(dir, replace(small_scene(), "n_void = 150", "n_void = 0"),
                   "'n_void' = 0 is out of range: allowed n_void >= 1");
    // A target the structure cannot reach in the cycles allowed: a warning in run.json, no hang.
    const Outcome o = run_scene(temp_dir("unreachable"), small_scene("target_cn = 11.5\nmax_cycles = 3\n"));
    EXPECT_NE(o.run_json.find("\"target_reached\": false"), std::string::npos);
    EXPECT_NE(o.run_json.find("max_cycles = 3 was hit"), std::string::npos);
}
