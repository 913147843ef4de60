// `packlab run` with the VEM protocol: overrides, resume from the folder, and refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include "../common/cli_harness.hpp"

namespace fs = std::filesystem;

namespace {
using packlab::testing::slurp;

fs::path fresh(const std::string& name) { return packlab::testing::fresh_dir("vem_cli", name); }
int run(const std::string& args, const fs::path& dir) { return packlab::testing::run_packlab("run " + args, dir); }

const char* tiny = "[protocol]\nname = \"vem\"\nn_structural = 60\nn_void = 60\nvolume_fraction = 0.4\n"
                   "steps_per_cycle = 600\nblowup_steps = 3\nblowup_relax_steps = 300\nmax_cycles = 40\n";
}  // namespace

TEST(VemCli, SetOverridesAProtocolKeyAndIsRecorded) {
    const fs::path dir = fresh("set");
    std::ofstream(dir / "scene.toml") << tiny;
    ASSERT_EQ(run((dir / "scene.toml").string() + " --set protocol.n_void=90 -o " + (dir / "out").string(), dir), 0)
        << slurp(dir / "stderr.txt");
    const std::string json = slurp(dir / "out" / "run.json");
    EXPECT_NE(json.find("n_void = 90"), std::string::npos);  // in the normalised scene
    EXPECT_EQ(slurp(dir / "out" / "overrides.txt"), "protocol.n_void=90\n");
}

TEST(VemCli, BadOverridesAreRefusedAgainstSetAndWriteNothing) {
    const fs::path dir = fresh("badset");
    std::ofstream(dir / "scene.toml") << tiny;
    EXPECT_EQ(run((dir / "scene.toml").string() + " --set protocol.n_voids=90 -o " + (dir / "out").string(), dir), 2);
    EXPECT_NE(slurp(dir / "stderr.txt").find("--set protocol.n_voids"), std::string::npos) << slurp(dir / "stderr.txt");
    EXPECT_NE(slurp(dir / "stderr.txt").find("unknown key 'n_voids'"), std::string::npos);
    EXPECT_EQ(run((dir / "scene.toml").string() + " --set protocol.volume_fraction=0.8 -o " + (dir / "out").string(), dir), 2);
    EXPECT_NE(slurp(dir / "stderr.txt").find("out of range"), std::string::npos) << slurp(dir / "stderr.txt");
    EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(VemCli, ProtocolScenesRefuseThePlainJobSections) {
    const fs::path dir = fresh("mixed");
    std::ofstream(dir / "scene.toml") << tiny << "[relax]\nsteps = 3\n";
    EXPECT_EQ(run((dir / "scene.toml").string() + " -o " + (dir / "out").string(), dir), 2);
    EXPECT_NE(slurp(dir / "stderr.txt").find("scene.toml:10: [relax] is not used"), std::string::npos)
        << slurp(dir / "stderr.txt");
    EXPECT_FALSE(fs::exists(dir / "out"));
}

namespace {
// The rows of history.csv whose stage is `stage`, split at the commas.
std::vector<std::vector<std::string>> history_rows(const fs::path& file, const std::string& stage) {
    std::vector<std::vector<std::string>> rows;
    std::istringstream in(slurp(file));
    std::string line;
    while (std::getline(in, line)) {
        std::vector<std::string> f;
        std::stringstream fields(line);
        for (std::string x; std::getline(fields, x, ',');) f.push_back(x);
        if (!f.empty() && f[0] == stage) rows.push_back(f);
    }
    return rows;
}
constexpr int steps_column = 9, time_step_column = 10;
}  // namespace

TEST(VemCli, BlowupMassScalingRefusesAnUnknownValue) {
    const fs::path dir = fresh("mass_scaling_bad");
    std::ofstream(dir / "scene.toml") << tiny;
    EXPECT_EQ(run((dir / "scene.toml").string() + " --set protocol.blowup_mass_scaling='\"structure\"' -o " +
                      (dir / "out").string(), dir), 2);
    const std::string err = slurp(dir / "stderr.txt");
    EXPECT_NE(err.find("blowup_mass_scaling"), std::string::npos) << err;
    EXPECT_NE(err.find("voids"), std::string::npos) << err;  // names what is allowed
    EXPECT_FALSE(fs::exists(dir / "out"));
}

// blowup_mass_scaling = "voids": during the blow-up the structure sets the time step and each blow-up
// step runs the same simulated time in fewer steps; the cycles run at the voids' true mass. Expected
// values from the time step rule (METHOD.md s.2, dt = safety sqrt(m_eff / K), series springs), in
// reduced units (r_S, m_S, k_n,S): true masses, the void pair sets it, m_V = (369/3690) 0.1^3 = 1e-4,
// m_eff = m_V/2, K = 0.1/2, so dt = 0.2 sqrt(1e-3); scaled, the structural pair at radius r sets it,
// m_eff = r^3/2, K = 1/2, so dt = 0.2 r^1.5; blowup_relax_steps x (true dt / scaled dt) steps, rounded up.
TEST(VemCli, BlowupMassScalingLetsTheStructureSetTheBlowupTimeStep) {
    const fs::path dir = fresh("mass_scaling");
    std::ofstream(dir / "scene.toml") << tiny;
    const std::string scene = (dir / "scene.toml").string();
    ASSERT_EQ(run(scene + " --set protocol.blowup_mass_scaling='\"voids\"' -o " + (dir / "voids").string(), dir), 0)
        << slurp(dir / "stderr.txt");
    ASSERT_EQ(run(scene + " --set protocol.blowup_mass_scaling='\"none\"' -o " + (dir / "none").string(), dir), 0)
        << slurp(dir / "stderr.txt");
    const double unit_mass = 4.0 / 3.0 * M_PI * std::pow(2.5e-7, 3) * 3690.0;
    const double unit_time = std::sqrt(unit_mass / 1e3);
    const double true_dt = 0.2 * std::sqrt(1e-3);
    const auto scaled = history_rows(dir / "voids" / "history.csv", "blowup");
    const auto paper = history_rows(dir / "none" / "history.csv", "blowup");
    ASSERT_EQ(scaled.size(), 3u);
    ASSERT_EQ(paper.size(), 3u);
    std::int64_t steps_before = 0;
    for (int k = 1; k <= 3; ++k) {
        const double r = (k + 1) / 4.0;  // blowup_steps = 3: structural radius (k+1)/(m+1)
        const double dt = 0.2 * std::pow(r, 1.5);
        EXPECT_NEAR(std::stod(scaled[k - 1][time_step_column]) / unit_time, dt, 1e-9 * dt) << "blow-up step " << k;
        EXPECT_NEAR(std::stod(paper[k - 1][time_step_column]) / unit_time, true_dt, 1e-9 * true_dt) << "step " << k;
        const std::int64_t steps = std::stoll(scaled[k - 1][steps_column]);
        EXPECT_EQ(steps - steps_before, static_cast<std::int64_t>(std::ceil(300.0 * true_dt / dt))) << "step " << k;
        steps_before = steps;
        EXPECT_EQ(std::stoll(paper[k - 1][steps_column]), 300 * k);
    }
    // No mass scaling leaks into the cycles: their first step is the paper setting's to every digit.
    const auto scaled_cycles = history_rows(dir / "voids" / "history.csv", "cycle");
    const auto paper_cycles = history_rows(dir / "none" / "history.csv", "cycle");
    ASSERT_FALSE(scaled_cycles.empty());
    ASSERT_FALSE(paper_cycles.empty());
    EXPECT_EQ(scaled_cycles[0][time_step_column], paper_cycles[0][time_step_column]);
    // Deterministic across thread counts: every loop on 2 threads gives the same bits as 1 thread.
    ASSERT_EQ(run(scene + " --set protocol.blowup_mass_scaling='\"voids\"' --set integrator.parallel_threshold=1 "
                          "--threads 2 -o " + (dir / "voids_t2").string(), dir), 0)
        << slurp(dir / "stderr.txt");
    ASSERT_EQ(run(scene + " --set protocol.blowup_mass_scaling='\"voids\"' --set integrator.parallel_threshold=1 "
                          "--threads 1 -o " + (dir / "voids_t1").string(), dir), 0)
        << slurp(dir / "stderr.txt");
    EXPECT_EQ(slurp(dir / "voids_t1" / "packing.packing"), slurp(dir / "voids_t2" / "packing.packing"));
}

// The per-stage progress lines (blow-up, cycle with its CN and ETA) reach stderr through the
// context's progress_log, as before that channel existed, and stay out of the run log (stdout).
TEST(VemCli, ProgressLinesGoToStderrNotTheLog) {
    const fs::path dir = fresh("progress_lines");
    std::ofstream(dir / "scene.toml") << tiny;
    ASSERT_EQ(run((dir / "scene.toml").string() + " -o " + (dir / "out").string(), dir), 0) << slurp(dir / "stderr.txt");
    const std::string err = slurp(dir / "stderr.txt"), out = slurp(dir / "stdout.txt");
    EXPECT_NE(err.find("VEM blow-up 1/3"), std::string::npos) << err;
    const auto cycle = err.find("VEM cycle 1 ");
    ASSERT_NE(cycle, std::string::npos) << err;
    const std::string line = err.substr(cycle, err.find('\n', cycle) - cycle);
    EXPECT_NE(line.find("CN "), std::string::npos) << line;
    EXPECT_NE(line.find("ETA"), std::string::npos) << line;
    EXPECT_EQ(out.find("VEM cycle"), std::string::npos) << out;
}
