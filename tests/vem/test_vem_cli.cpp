// `packlab run` with the VEM protocol: overrides, resume from the folder, and refusals.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {
const std::string packlab = std::string(PACKLAB_BINARY_DIR) + "/headless/packlab";

fs::path fresh(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("packlab_vem_cli_" + std::to_string(::getpid())) / name;
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

int run(const std::string& args, const fs::path& dir) {
    const std::string cmd = packlab + " run " + args + " > " + (dir / "stdout.txt").string() + " 2> " +
                            (dir / "stderr.txt").string();
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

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
