// The force kernel as users see it: `packlab --version` names it, run.json records it,
// PACKLAB_KERNEL=scalar forces the scalar loop with byte-identical outputs, and a bad value is
// refused before anything is written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "../common/cli_harness.hpp"

namespace fs = std::filesystem;
using packlab::testing::slurp;

namespace {
fs::path fresh(const std::string& name) { return packlab::testing::fresh_dir("kernel_cli", name); }

// A small VEM run (two species with different stiffness: the vector kernels' per-pair law path),
// above the parallel threshold so both threads run the kernel.
const char* scene = "[protocol]\nname = \"vem\"\nn_structural = 1200\nn_void = 1200\nvolume_fraction = 0.4\n"
                    "steps_per_cycle = 300\nblowup_steps = 3\nblowup_relax_steps = 200\nmax_cycles = 3\n"
                    "[damping]\nlocal = 0.7\n[output]\nformats = [\"native\"]\n";

int run_with_kernel(const std::string& kernel, const fs::path& dir, const std::string& out) {
    return packlab::testing::run_packlab(
        "run " + (dir / "scene.toml").string() + " --no-report --threads 2 -o " + (dir / out).string(), dir,
        kernel.empty() ? "" : "PACKLAB_KERNEL=" + kernel);
}

std::string best_kernel() {
    if (__builtin_cpu_supports("avx512f")) return "avx512";
    if (__builtin_cpu_supports("avx2")) return "avx2";
    return "scalar";
}
}  // namespace

TEST(KernelCli, VersionNamesTheForceKernelThisCpuRuns) {
    const fs::path dir = fresh("version");
    ASSERT_EQ(packlab::testing::run_packlab("--version", dir), 0) << slurp(dir / "stderr.txt");
    EXPECT_NE(slurp(dir / "stdout.txt").find("force kernel: " + best_kernel()), std::string::npos)
        << slurp(dir / "stdout.txt");
    ASSERT_EQ(packlab::testing::run_packlab("--version", dir, "PACKLAB_KERNEL=scalar"), 0);
    EXPECT_NE(slurp(dir / "stdout.txt").find("force kernel: scalar"), std::string::npos) << slurp(dir / "stdout.txt");
}

TEST(KernelCli, ScalarAndVectorRunsWriteByteIdenticalPackings) {
    const fs::path dir = fresh("identical");
    std::ofstream(dir / "scene.toml") << scene;
    ASSERT_EQ(run_with_kernel("scalar", dir, "scalar"), 0) << slurp(dir / "stderr.txt");
    ASSERT_EQ(run_with_kernel("", dir, "best"), 0) << slurp(dir / "stderr.txt");
    EXPECT_NE(slurp(dir / "scalar" / "run.json").find("\"force_kernel\": \"scalar\""), std::string::npos);
    EXPECT_NE(slurp(dir / "best" / "run.json").find("\"force_kernel\": \"" + best_kernel() + "\""), std::string::npos)
        << slurp(dir / "best" / "run.json");
    // The run log (stdout) names the kernel among the effects the engine built.
    EXPECT_NE(slurp(dir / "stdout.txt").find(best_kernel() + " force kernel"), std::string::npos)
        << slurp(dir / "stdout.txt");
    const std::string a = slurp(dir / "scalar" / "packing.packing"), b = slurp(dir / "best" / "packing.packing");
    ASSERT_GT(a.size(), 1000u);
    EXPECT_TRUE(a == b) << "the packings differ (scalar against " << best_kernel() << ")";
}

TEST(KernelCli, UnknownKernelIsRefusedAndNothingIsWritten) {
    const fs::path dir = fresh("bad");
    std::ofstream(dir / "scene.toml") << scene;
    EXPECT_EQ(run_with_kernel("avx9", dir, "out"), 2);
    EXPECT_NE(slurp(dir / "stderr.txt").find("PACKLAB_KERNEL=avx9"), std::string::npos) << slurp(dir / "stderr.txt");
    EXPECT_FALSE(fs::exists(dir / "out" / "packing.packing"));
}
