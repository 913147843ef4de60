// Study files: the product of the sweep with its exceptions and explicit points, the runs and
// their overrides, one-line errors naming the line; the aggregates over seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "../common/cli_harness.hpp"
#include "packlab/error.hpp"
#include "packlab/study.hpp"
#include "packlab/study_results.hpp"

namespace fs = std::filesystem;
using packlab::Study;
using packlab::UserError;

namespace {

fs::path dir() {
    static const fs::path d = packlab::testing::fresh_dir("study", "files");
    return d;
}

// Writes a study file beside a (structurally checked only, registry-less) scene.
Study study_from(const std::string& text) {
    std::ofstream(dir() / "base.toml") << "[scene]\nname = \"base\"\n";
    std::ofstream(dir() / "s.toml") << text;
    return packlab::load_study((dir() / "s.toml").string(), nullptr);
}

std::string error_of(const std::string& text) {
    try {
        study_from(text);
    } catch (const UserError& e) {
        return e.what();
    }
    return "(no error)";
}

const std::string head = "[study]\nname = \"t\"\nscene = \"base.toml\"\nseeds = [1, 2]\n";

}  // namespace

// The product of two keys, the first varying slowest; one exception removes exactly its point;
// an explicit point is added; seeds multiply the runs; folder labels carry the varying keys only.
TEST(Study, TheSweepIsTheProductLessItsExceptionsPlusItsPoints) {
    const Study s = study_from(head +
                               "[sweep]\n\"protocol.n_void\" = [1000, 2000]\n\"protocol.volume_fraction\" = [0.4, 0.45]\n"
                               "\"protocol.seed_unused\" = [7]\n"
                               "[[sweep.except]]\n\"protocol.n_void\" = 2000\n\"protocol.volume_fraction\" = 0.45\n"
                               "[[points]]\n\"protocol.n_void\" = 500\n\"protocol.volume_fraction\" = 0.6\n"
                               "\"protocol.seed_unused\" = 7\n");
    ASSERT_EQ(s.points.size(), 4u);  // 2 x 2 - 1 + 1
    EXPECT_EQ(s.points[0].label, "n_void=1000_volume_fraction=0.4");
    EXPECT_EQ(s.points[1].label, "n_void=1000_volume_fraction=0.45");
    EXPECT_EQ(s.points[2].label, "n_void=2000_volume_fraction=0.4");
    EXPECT_EQ(s.points[3].label, "n_void=500_volume_fraction=0.6");
    EXPECT_EQ(s.name, "t");
    EXPECT_EQ(s.scene_path, (dir() / "base.toml").lexically_normal().string());
    const auto runs = s.runs();
    ASSERT_EQ(runs.size(), 8u);
    EXPECT_EQ(runs[1].folder, "runs/n_void=1000_volume_fraction=0.4-s2");
    EXPECT_EQ(runs[1].overrides, (std::vector<std::string>{"protocol.n_void=1000", "protocol.volume_fraction=0.4",
                                                           "protocol.seed_unused=7", "scene.seed=2"}));
}

TEST(Study, BadStudyFilesAreOneLineErrorsNamingTheLine) {
    const std::string f = (dir() / "s.toml").string();
    EXPECT_EQ(error_of("[study]\nname = \"t\"\nscene = \"base.toml\"\nseeds = [1]\nlabel = 3\n[sweep]\n\"a.b\" = [1]\n"),
              f + ":5: unknown key 'label' in [study]; allowed: name, scene, seeds");
    EXPECT_EQ(error_of(head + "[sweep]\nn_void = [1, 2]\n"),
              f + ":6: [sweep] key 'n_void' must name a scene value as \"section.key\", e.g. \"protocol.n_void\" (quoted)");
    EXPECT_EQ(error_of(head + "[sweep]\n\"protocol.n_void\" = []\n"),
              f + ":6: [sweep] \"protocol.n_void\" must be a non-empty list of values");
    EXPECT_EQ(error_of(head + "[sweep]\n\"protocol.n_void\" = [1, 1]\n"), f + ":6: [sweep] \"protocol.n_void\" lists 1 twice");
    EXPECT_EQ(error_of("[study]\nscene = \"base.toml\"\nseeds = [1, 1]\n[sweep]\n\"a.b\" = [1]\n"),
              f + ":3: [study] seed 1 appears twice");
    EXPECT_EQ(error_of("[study]\nscene = \"nowhere.toml\"\nseeds = [1]\n[sweep]\n\"a.b\" = [1]\n"),
              f + ":2: [study] scene: " + (dir() / "nowhere.toml").string() + " is not a file");
    EXPECT_EQ(error_of(head + "[sweep]\n\"protocol.n_void\" = [1]\n[[sweep.except]]\n\"protocol.other\" = 2\n"),
              f + ":8: [[sweep.except]] key 'protocol.other' is not swept");
    EXPECT_NE(error_of(head + "[sweep]\n\"protocol.n_void\" = [1]\n[[sweep.except]]\n\"protocol.n_void\" = 1\n")
                  .find("the study has no points"),
              std::string::npos);
    EXPECT_EQ(error_of(head), f + ": the study has no points: give a [sweep] of \"section.key\" = [values] or [[points]] "
                                  "tables (every point of the product may have been skipped by [[sweep.except]])");
    EXPECT_NE(error_of("[study\n").find("s.toml:1:"), std::string::npos);
}

// mean and sample standard deviation against values worked by hand; one seed has sd 0.
TEST(StudyAggregate, MeanAndSampleStandardDeviation) {
    // 1, 2, 6: mean 3, squared deviations 4 + 1 + 9 = 14, sd = sqrt(14 / 2) = sqrt(7).
    const auto a = packlab::aggregate({1, 2, 6});
    EXPECT_DOUBLE_EQ(a.mean, 3.0);
    EXPECT_DOUBLE_EQ(a.sd, std::sqrt(7.0));
    EXPECT_EQ(a.n, 3u);
    const auto one = packlab::aggregate({0.605});
    EXPECT_DOUBLE_EQ(one.mean, 0.605);
    EXPECT_EQ(one.sd, 0.0);
    EXPECT_EQ(one.n, 1u);
    // Large offsets: a one-pass formula loses the spread (1e9 + {0, 1, 2}: sd exactly 1).
    EXPECT_DOUBLE_EQ(packlab::aggregate({1e9, 1e9 + 1, 1e9 + 2}).sd, 1.0);
    EXPECT_THROW(packlab::aggregate({1.0, std::nan("")}), packlab::NumericalError);
}

// run_scalars reads a run folder's metrics and the protocol's result by their stable names.
TEST(StudyAggregate, RunScalarsUseStableNames) {
    const fs::path run = packlab::testing::fresh_dir("study", "run");
    std::ofstream(run / "results.json") << R"({"provenance": {"x": 1}, "pore_size": {"a": {"value": 0.61, "error": 0.01,
        "unit": "r_S"}, "fits": {}, "warnings": []}, "voronoi": {"k": {"value": null, "error": 0, "unit": "1"}}})";
    std::ofstream(run / "run.json") << R"({"protocol": "vem", "result": {"cn": 4.71, "target_reached": true},
        "timings": {"wall_s": 12.5}, "state": "finished"})";
    const auto s = packlab::run_scalars(run.string());
    EXPECT_EQ(s.size(), 3u);  // a null value and a boolean are no numbers
    EXPECT_DOUBLE_EQ(s.at("pore_size.a"), 0.61);
    EXPECT_DOUBLE_EQ(s.at("vem.cn"), 4.71);
    EXPECT_DOUBLE_EQ(s.at("vem.wall_s"), 12.5);
}
