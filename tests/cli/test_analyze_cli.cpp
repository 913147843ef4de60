// `packlab analyze` on every packing format, the documented results.json names, and refusals.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include "../common/cli_harness.hpp"
#include "packlab/packing.hpp"
#include "packlab/placement.hpp"

#include <fmt/format.h>

namespace fs = std::filesystem;

namespace {
using packlab::testing::slurp;

fs::path fresh(const std::string& name) { return packlab::testing::fresh_dir("analyze", name); }
int run(const std::string& args, const fs::path& dir) { return packlab::testing::run_packlab("analyze " + args, dir); }

// 400 non-overlapping spheres of radius 1e-6 m at volume fraction 0.3.
packlab::Packing random_packing() {
    const double r = 1e-6, L = std::cbrt(400 * 4.18879020478639 * r * r * r / 0.3);
    packlab::State s;
    packlab::Random rng(9);
    packlab::place_random(s, packlab::PeriodicBox(L), {{0, 400, r, 1.0}}, rng);
    packlab::Packing p;
    p.box_edge = L;
    p.species_names = {"structural"};
    for (std::size_t i = 0; i < s.size(); ++i) p.particles.push_back({s.id[i], 0, s.x[i], s.y[i], s.z[i], r, 1000.0});
    return p;
}
}  // namespace

TEST(AnalyzeCli, EveryFormatGivesTheSameNumbersUnderTheDocumentedNames) {
    const fs::path dir = fresh("formats");
    const packlab::Packing p = random_packing();
    std::string reference;
    for (const char* ext : {".packing", ".data", ".xyz", ".xyzr"}) {
        const fs::path file = dir / (std::string("p") + ext);
        packlab::write_packing(file.string(), p);
        const std::string box = std::string(ext) == ".xyzr" ? fmt::format(" --box {}", p.box_edge) : "";
        const fs::path out = dir / (std::string("out") + ext);
        ASSERT_EQ(run(file.string() + box + " --metric pore_size --metric density_fluctuation --metric voronoi "
                      "--metric coordination -o " + out.string(), dir), 0) << slurp(dir / "stderr.txt");
        const std::string json = slurp(out / "results.json");
        // The names scripts depend on (issue 4, docs/results.md).
        for (const char* name : {"\"a\"", "\"b\"", "\"r2\"", "\"pore_fraction\"", "\"mean_pore_radius\"", "\"I_df\"",
                                 "\"k\"", "\"k_moments\"", "\"k_mle\"", "\"volume_sum_error\"",
                                 "\"nonpositive_free_cells\"", "\"cn\"", "\"mean_overlap\"", "\"max_overlap\""})
            EXPECT_NE(json.find(name), std::string::npos) << name << " in " << ext;
        EXPECT_EQ(json.find("null"), std::string::npos) << ext;
        EXPECT_TRUE(fs::exists(out / "pore_size_exclusion_probability.csv"));
        // The same packing in any format gives the same numbers (the provenance line names the file).
        const std::string numbers = json.substr(json.find("\"pore_size\""));
        if (reference.empty()) reference = numbers;
        EXPECT_EQ(numbers, reference) << ext;
    }
}

TEST(AnalyzeCli, BadInputIsOneLineExitTwoAndNothingWritten) {
    const fs::path dir = fresh("bad");
    EXPECT_EQ(run((dir / "missing.packing").string() + " -o " + (dir / "out").string(), dir), 2);
    EXPECT_NE(slurp(dir / "stderr.txt").find("missing.packing"), std::string::npos);
    packlab::write_packing((dir / "p.xyzr").string(), random_packing());
    EXPECT_EQ(run((dir / "p.xyzr").string() + " -o " + (dir / "out").string(), dir), 2);  // no --box
    EXPECT_NE(slurp(dir / "stderr.txt").find("--box"), std::string::npos);
    packlab::write_packing((dir / "p.packing").string(), random_packing());
    EXPECT_EQ(run((dir / "p.packing").string() + " --metric porosity -o " + (dir / "out").string(), dir), 2);
    EXPECT_NE(slurp(dir / "stderr.txt").find("unknown metric 'porosity'"), std::string::npos) << slurp(dir / "stderr.txt");
    EXPECT_FALSE(fs::exists(dir / "out"));
}
