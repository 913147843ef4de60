// `packlab run` with the VEM protocol: overrides, resume from the folder, and refusals.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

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
