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
              f + ":5: unknown key 'label' in [study]; allowed: name, reference, scene, seeds");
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

// The study file's [[fit]]s evaluated over aggregated points: a line recovers a slope and an
// intercept built into synthetic means (y = 2 x + 1 at x = N_V, exact, so R^2 = 1); grouping
// by a swept key gives one entry per value; a fit on a scalar the runs lack is an {"error"}
// entry and a problem, and does not stop the other fits.
TEST(StudyFits, DeclaredFitsRunOverThePointsMeansAndReportWhatTheyCannotFit) {
    const Study s = study_from(head +
                               "[sweep]\n\"protocol.volume_fraction\" = [0.4, 0.5]\n\"protocol.n_void\" = [10, 20, 30]\n"
                               "[[fit]]\nname = \"y_vs_n\"\nmodel = \"line\"\nx = \"protocol.n_void\"\ny = \"m.y\"\n"
                               "by = \"protocol.volume_fraction\"\n"
                               "[[fit]]\nname = \"missing\"\nmodel = \"line\"\nx = \"protocol.n_void\"\ny = \"m.none\"\n");
    ASSERT_EQ(s.fits.size(), 2u);
    std::vector<packlab::PointSummary> points(s.points.size());
    for (std::size_t p = 0; p < points.size(); ++p) {
        points[p].point = p;
        points[p].runs = {"r"};
        const double phi = std::stod(s.points[p].values[0].second), n = std::stod(s.points[p].values[1].second);
        // y = 2 n + 1 at Phi = 0.4 and y = -n + 7 at Phi = 0.5, one seed each (unweighted).
        points[p].values["m.y"] = {phi < 0.45 ? 2 * n + 1 : -n + 7, 0.0, 1};
    }
    std::vector<std::string> problems;
    const std::string json = packlab::study_fits_json(s, points, &problems);
    EXPECT_NE(json.find("{\"volume_fraction\":0.4,\"x\":\"protocol.n_void\",\"y\":\"m.y\",\"slope\":2.0"),
              std::string::npos)
        << json;
    EXPECT_NE(json.find("\"volume_fraction\":0.5,\"x\":\"protocol.n_void\",\"y\":\"m.y\",\"slope\":-1.0"),
              std::string::npos)
        << json;
    EXPECT_NE(json.find("\"r2\":1.0"), std::string::npos) << json;
    EXPECT_NE(json.find("\"missing\":{\"error\":"), std::string::npos) << json;
    ASSERT_EQ(problems.size(), 1u);
    EXPECT_NE(problems[0].find("fit missing: point volume_fraction=0.4_n_void=10 has no scalar 'm.none'"),
              std::string::npos)
        << problems[0];
}

TEST(StudyFits, BadFitDeclarationsAreOneLineErrors) {
    const std::string f = (dir() / "s.toml").string();
    const std::string sweep = "[sweep]\n\"protocol.n_void\" = [1, 2]\n";
    EXPECT_EQ(error_of(head + sweep + "[[fit]]\nname = \"f\"\nmodel = \"cubic\"\nx = \"a.b\"\ny = \"c.d\"\n"),
              f + ":7: [[fit]] model 'cubic': allowed line, inverse_k_law, a_extremes");
    EXPECT_EQ(error_of(head + sweep + "[[fit]]\nname = \"f\"\nmodel = \"line\"\nx = \"a.b\"\n"),
              f + ":7: [[fit]] needs y = \"...\"");
    EXPECT_EQ(error_of(head + sweep + "[[fit]]\nname = \"f\"\nmodel = \"line\"\nx = \"a.b\"\ny = \"c.d\"\nby = \"x.y\"\n"),
              f + ":7: [[fit]] by = \"x.y\" is not a key of the sweep or the points");
    EXPECT_EQ(error_of(head + sweep + "[[fit]]\nname = \"f\"\nmodel = \"a_extremes\"\nx = \"a.b\"\ny = \"c.d\"\n"),
              f + ":7: [[fit]] a_extremes needs by = \"...\": the key whose values are the volume fractions (e.g. "
                  "\"protocol.volume_fraction\")");
}

// A [[table]]: the points that pass `where`, sorted by the rows key, each column's mean and sd,
// an empty cell for a scalar a point lacks.
TEST(StudyTables, ATableShowsTheFilteredPointsSortedWithMeanAndSd) {
    const Study s = study_from(head +
                               "[sweep]\n\"protocol.volume_fraction\" = [0.4, 0.5]\n\"protocol.n_void\" = [30, 10, 20]\n"
                               "[[table]]\nname = \"t2\"\nrows = \"protocol.n_void\"\n"
                               "where = {\"protocol.volume_fraction\" = 0.40}\ncolumns = [\"m.y\", \"m.z\"]\n");
    ASSERT_EQ(s.tables.size(), 1u);
    std::vector<packlab::PointSummary> points(s.points.size());
    for (std::size_t p = 0; p < points.size(); ++p) {
        points[p].point = p;
        points[p].runs = {"r1", "r2"};
        const double n = std::stod(s.points[p].values[1].second);
        points[p].values["m.y"] = {n / 10, 0.5, 2};
        if (n != 20) points[p].values["m.z"] = {-n, 0.25, 2};
    }
    EXPECT_EQ(packlab::study_table_csv(s, points, s.tables[0]),
              "protocol.n_void,n,m.y,m.y_sd,m.z,m.z_sd\n10,2,1,0.5,-10,0.25\n20,2,2,0.5,,\n30,2,3,0.5,-30,0.25\n");
}

// The published values of a reference file beside ours: a table column with a published value at
// any row gains COLUMN_paper and COLUMN_vs_paper; a row without one leaves both empty; a column
// without any gains nothing. The verdict's z is (mean - published) / (sd sqrt(1 + 1/n)) (the
// published value read as one more realisation): at n = 2, sd = 0.5 and a gap of 0.5 that is
// 0.5 / (0.5 sqrt(1.5)) = 0.816..., within; a gap of 2 is 3.27, beyond.
TEST(StudyReference, PublishedValuesStandBesideOursWithTheSeedNoiseAsYardstick) {
    std::ofstream(dir() / "ref.toml") << "[reference]\nsource = \"a paper\"\n"
                                         "[[value]]\ntable = \"Table 2\"\n"
                                         "where = {\"protocol.volume_fraction\" = 0.40, \"protocol.n_void\" = 10}\n"
                                         "\"m.y\" = 0.5\n"
                                         "[[value]]\ntable = \"Table 2\"\n"
                                         "where = {\"protocol.volume_fraction\" = 0.4, \"protocol.n_void\" = 30}\n"
                                         "\"m.y\" = 1\n";
    const Study s = study_from("[study]\nname = \"t\"\nscene = \"base.toml\"\nseeds = [1, 2]\nreference = \"ref.toml\"\n"
                               "[sweep]\n\"protocol.volume_fraction\" = [0.4]\n\"protocol.n_void\" = [30, 10, 20]\n"
                               "[[table]]\nname = \"t2\"\nrows = \"protocol.n_void\"\ncolumns = [\"m.y\", \"m.z\"]\n");
    ASSERT_EQ(s.reference.values.size(), 2u);
    EXPECT_EQ(s.reference.source, "a paper");
    std::vector<packlab::PointSummary> points(s.points.size());
    for (std::size_t p = 0; p < points.size(); ++p) {
        points[p].point = p;
        points[p].runs = {"r1", "r2"};
        const double n = std::stod(s.points[p].values[1].second);
        points[p].values["m.y"] = {n / 10, 0.5, 2};
        points[p].values["m.z"] = {-n, 0.25, 2};
    }
    EXPECT_EQ(packlab::study_table_csv(s, points, s.tables[0]),
              "protocol.n_void,n,m.y,m.y_sd,m.y_paper,m.y_vs_paper,m.z,m.z_sd\n"
              "10,2,1,0.5,0.5,within seed noise (z = +0.8),-10,0.25\n"
              "20,2,2,0.5,,,-20,0.25\n"
              "30,2,3,0.5,1,beyond seed noise (z = +3.3),-30,0.25\n");
    const std::string json = packlab::study_json(s, points, "{}");
    EXPECT_NE(json.find("\"reference\": {\n        \"m.y\": {\n          \"value\": 0.5,\n          \"table\": \"Table 2\""),
              std::string::npos)
        << json;
    EXPECT_NE(json.find("\"verdict\": \"beyond seed noise (z = +3.3)\""), std::string::npos) << json;

    const auto one_seed = packlab::compare_with_reference(0.5, 1.0, 0.0, 1);
    EXPECT_FALSE(one_seed.z.has_value());
    EXPECT_EQ(one_seed.verdict, "seed noise unknown (one seed)");
    EXPECT_NEAR(*packlab::compare_with_reference(0.5, 1.0, 0.5, 2).z, 0.5 / (0.5 * std::sqrt(1.5)), 1e-12);
}

TEST(StudyReference, BadReferenceFilesAreOneLineErrors) {
    const std::string r = (dir() / "ref.toml").string();
    auto with_reference = [&](const std::string& text) {
        std::ofstream(dir() / "ref.toml") << text;
        return error_of("[study]\nname = \"t\"\nscene = \"base.toml\"\nseeds = [1]\nreference = \"ref.toml\"\n"
                        "[sweep]\n\"protocol.n_void\" = [1, 2]\n");
    };
    EXPECT_EQ(with_reference("[[value]]\nwhere = {\"protocol.n_void\" = 1}\n\"m.y\" = 1\n"),
              r + ":1: [[value]] needs table = \"...\": where in the source the values are (e.g. \"Table 2\")");
    EXPECT_EQ(with_reference("[[value]]\ntable = \"T\"\n\"m.y\" = 1\n"),
              r + ":1: [[value]] needs where = {\"section.key\" = value, ...}: the study point the values belong to");
    EXPECT_EQ(with_reference("[[value]]\ntable = \"T\"\nwhere = {\"protocol.n_void\" = 1}\n\"m.y\" = \"big\"\n"),
              r + ":4: [[value]] \"m.y\" must be a finite number");
    EXPECT_EQ(with_reference("[[value]]\ntable = \"T\"\nwhere = {\"protocol.n_void\" = 1}\n\"m.y\" = nan\n"),
              r + ":4: [[value]] \"m.y\" must be a finite number");
    EXPECT_EQ(with_reference("[[value]]\ntable = \"T\"\nwhere = {\"protocol.n_void\" = 1}\ny = 2\n"),
              r + ":4: [[value]] key 'y' must name a study scalar as \"METRIC.NAME\" (quoted), e.g. \"pore_size.a\"");
    EXPECT_EQ(with_reference("[[value]]\ntable = \"T\"\nwhere = {\"protocol.n_void\" = 1}\n\"m.y\" = 1\n"
                             "[[value]]\ntable = \"T\"\nwhere = {\"protocol.n_void\" = 1}\n\"m.y\" = 2\n"),
              r + ":8: [[value]] \"m.y\" is given twice for the same point");
    EXPECT_EQ(with_reference("[refs]\n"), r + ":1: unknown key 'refs' in the reference file; allowed: reference, value");
    fs::remove(dir() / "ref.toml");
    EXPECT_EQ(error_of("[study]\nname = \"t\"\nscene = \"base.toml\"\nseeds = [1]\nreference = \"ref.toml\"\n"
                       "[sweep]\n\"protocol.n_void\" = [1, 2]\n"),
              (dir() / "s.toml").string() + ":5: [study] reference: " + r + " is not a file");
}
