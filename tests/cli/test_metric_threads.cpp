// The metrics give the same bytes on any number of threads: `packlab analyze` of one packing of
// 4000 spheres with OMP_NUM_THREADS=1 and 3 writes identical results.json and series CSVs, for
// every in-tree metric (coordination, density_fluctuation, pore_size, voronoi). The parallel ones
// must split their work into pieces fixed by the input, not by the thread count, and combine the
// pieces in a fixed order (docs/results.md). Through the real binary and plugins.
#include <gtest/gtest.h>

#include <set>

#include "../common/cli_harness.hpp"

namespace fs = std::filesystem;
using packlab::testing::fresh_dir;
using packlab::testing::run_packlab;
using packlab::testing::shell_quote;
using packlab::testing::slurp;

namespace {

// 3000 + 1000 spheres of two sizes, placed at half size and relaxed 100 steps: a few thousand
// spheres with contacts, pores and cells of every size, in a few seconds.
const char* scene_text = R"([scene]
name = "threads"
seed = 11

[box]
volume_fraction = 0.55

[[species]]
name = "big"
radius = 2.5e-7
density = 3690.0
normal_stiffness = 1e3
shear_stiffness = 1e-2
count = 3000

[[species]]
name = "small"
radius = 1.5e-7
density = 3690.0
normal_stiffness = 1e3
shear_stiffness = 1e-2
count = 1000

[[contact]]
between = ["big", "big"]

[[contact]]
between = ["big", "small"]

[[contact]]
between = ["small", "small"]

[start]
radius_scale = 0.5

[relax]
steps = 100
)";

std::set<std::string> files_in(const fs::path& dir) {
    std::set<std::string> names;
    for (const auto& f : fs::directory_iterator(dir))
        if (f.is_regular_file() && f.path().filename() != ".packlab.lock") names.insert(f.path().filename().string());
    return names;
}

}  // namespace

TEST(MetricThreads, AnalyzeWritesTheSameBytesOnOneAndThreeThreads) {
    const fs::path dir = fresh_dir("metric_threads", "analyze");
    const fs::path scene = dir / "scene.toml";
    std::ofstream(scene) << scene_text;
    ASSERT_EQ(run_packlab("run " + shell_quote(scene.string()) + " --no-report -o " + shell_quote((dir / "run").string()),
                          dir),
              0)
        << slurp(dir / "stderr.txt");
    const fs::path packing = dir / "run" / "packing.packing";
    // The default sample counts and grids, as a user runs them; every metric, named, so that a
    // metric missing from the build fails here instead of passing unnoticed.
    const std::string metrics = "--metric coordination --metric density_fluctuation --metric pore_size --metric voronoi";
    for (const char* threads : {"1", "3"}) {
        const fs::path out = dir / (std::string("threads") + threads);
        ASSERT_EQ(run_packlab("analyze " + shell_quote(packing.string()) + " " + metrics + " -o " +
                                  shell_quote(out.string()),
                              dir, std::string("OMP_NUM_THREADS=") + threads),
                  0)
            << slurp(dir / "stderr.txt");
    }
    const auto one = files_in(dir / "threads1"), three = files_in(dir / "threads3");
    EXPECT_EQ(one, three);
    // results.json and one CSV per series: coordination's distribution, density_fluctuation's
    // curve, pore_size's exclusion probability, voronoi's histogram and per-particle volumes.
    EXPECT_GE(one.size(), 6u);
    EXPECT_EQ(one.count("results.json"), 1u);
    for (const auto& name : one) {
        const std::string a = slurp(dir / "threads1" / name), b = slurp(dir / "threads3" / name);
        EXPECT_FALSE(a.empty()) << name;
        EXPECT_TRUE(a == b) << name << " differs between 1 and 3 threads";
    }
}
