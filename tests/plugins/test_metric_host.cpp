// The metric boundary through the real `packlab` binary and real plugins: a metric that throws
// anything, a factory that makes nothing, and malformed Results are each one message naming the
// metric, its plugin and file, with the documented exit code, and nothing written; `analyze
// --set METRIC.KEY=VALUE` reaches the metric after the schema's checks; results.json records
// what computed it (tests/plugins/fixtures/metrics.cpp).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#define XXH_INLINE_ALL
#include <xxhash.h>

#include "../common/cli_harness.hpp"

namespace fs = std::filesystem;

namespace {

using packlab::testing::shell_quote;
using packlab::testing::slurp;

const std::string root = PACKLAB_TEST_PLUGIN_ROOT;
const std::string metrics_plugin = root + "/metrics/metrics.packlab.so";

bool contains(const std::string& text, const std::string& needle) { return text.find(needle) != std::string::npos; }

class MetricHost : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = packlab::testing::fresh_dir("metric_host", ::testing::UnitTest::GetInstance()->current_test_info()->name());
        // 8 particles of radius 0.1 on a lattice in a box of edge 2 (plain columns, --box 2).
        std::ofstream out(dir_ / "p.xyzr");
        for (int i = 0; i < 8; ++i) out << 0.5 + (i & 1) << " " << 0.5 + ((i >> 1) & 1) << " " << 0.5 + (i >> 2) << " 0.1\n";
    }
    // `packlab analyze p.xyzr --box 2 --plugin metrics ARGS -o OUT`; the exit code.
    int analyze(const std::string& args, const std::string& out = "out") {
        return packlab::testing::run_packlab("--plugin " + shell_quote(metrics_plugin) + " analyze " +
                                                 shell_quote((dir_ / "p.xyzr").string()) + " --box 2 " + args + " -o " +
                                                 shell_quote((dir_ / out).string()),
                                             dir_);
    }
    std::string err() const { return slurp(dir_ / "stderr.txt"); }
    fs::path dir_;
};

// Each broken metric: its exit code and what only that fault's message says. Every message is
// one line and names the metric, the plugin id and version, and the plugin file.
struct Fault {
    const char* metric;
    int exit_code;
    const char* says;
};

TEST_F(MetricHost, EachBrokenMetricIsOneLineNamingItsPluginWithTheDocumentedExitCode) {
    const Fault faults[] = {
        {"test_throws_int", 5, "threw something that is not a std::exception"},
        {"test_runtime", 5, "failed: boom"},
        {"test_null", 5, "its factory made no object"},
        {"test_impostor", 5, "returned a Result named 'test_count'"},
        {"test_ragged", 5, "series 'radii' row 8 has 1 values for its 2 columns"},
        {"test_nan", 3, "scalar 'ratio' is NaN"},
        {"test_bad_hint", 5, "series 'radii' plot hint names column 'radius', which the series does not have"},
    };
    for (const Fault& f : faults) {
        EXPECT_EQ(analyze(std::string("--metric ") + f.metric), f.exit_code) << f.metric << ": " << err();
        const std::string e = err();
        EXPECT_TRUE(contains(e, f.says)) << f.metric << ": " << e;
        EXPECT_TRUE(contains(e, std::string("metric '") + f.metric + "' (plugin test.metrics 0.4.0, " + metrics_plugin + ")"))
            << e;
        EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 1) << e;
        EXPECT_FALSE(fs::exists(dir_ / "out")) << f.metric;
    }
}

TEST_F(MetricHost, ABrokenMetricLeavesTheResultsAlreadyInTheFolder) {
    ASSERT_EQ(analyze("--metric test_count"), 0) << err();
    const std::string before = slurp(dir_ / "out" / "results.json");
    // With a good metric first: nothing is written unless every metric succeeds.
    EXPECT_EQ(analyze("--metric test_count --metric test_ragged --force"), 5) << err();
    EXPECT_EQ(slurp(dir_ / "out" / "results.json"), before);
    EXPECT_FALSE(fs::exists(dir_ / "out" / "test_ragged_radii.csv"));
}

// `packlab run` of a tiny plain scene (20 spheres, 10 relaxation steps) with one [[metric]] table.
int MetricHostRun(const fs::path& dir, const std::string& metric_table, bool report = false) {
    std::ofstream(dir / "scene.toml") << "[scene]\nname = \"tiny\"\nseed = 3\n\n[box]\nvolume_fraction = 0.05\n\n"
                                         "[[species]]\nname = \"a\"\nradius = 1e-6\ndensity = 1000.0\n"
                                         "normal_stiffness = 1e3\ncount = 20\n\n[[contact]]\nbetween = [\"a\", \"a\"]\n\n"
                                         "[relax]\nsteps = 10\n\n[[metric]]\n"
                                      << metric_table;
    return packlab::testing::run_packlab("--plugin " + shell_quote(metrics_plugin) + " run " +
                                             shell_quote((dir / "scene.toml").string()) + " -o " +
                                             shell_quote((dir / "run").string()) + (report ? "" : " --no-report"),
                                         dir);
}

TEST_F(MetricHost, ABrokenMetricInASceneRunFailsTheRunNamingThePlugin) {
    EXPECT_EQ(MetricHostRun(dir_, "name = \"test_throws_int\"\n"), 5) << err();
    EXPECT_TRUE(contains(err(), "metric 'test_throws_int' (plugin test.metrics 0.4.0")) << err();
    EXPECT_TRUE(contains(slurp(dir_ / "run" / "run.json"), "\"failed\"")) << slurp(dir_ / "run" / "run.json");
    EXPECT_FALSE(fs::exists(dir_ / "run" / "results.json"));
}

TEST_F(MetricHost, ASceneRunsResultsJsonAndReportRecordThePluginAndTheParameters) {
    ASSERT_EQ(MetricHostRun(dir_, "name = \"test_count\"\nscale = 0.5\n", true), 0) << err();
    const auto j = nlohmann::json::parse(slurp(dir_ / "run" / "results.json"));
    EXPECT_EQ(j["test_count"]["count"]["value"].get<double>(), 10.0);  // 20 particles x 0.5
    const auto& p = j["provenance"];
    EXPECT_FALSE(p["packlab_version"].get<std::string>().empty());
    EXPECT_EQ(p["metrics"]["test_count"]["plugin"], "test.metrics");
    EXPECT_EQ(p["metrics"]["test_count"]["parameters"]["scale"].get<double>(), 0.5);
#ifdef PACKLAB_HAVE_RENDER
    // The run report shows them under the metric's table.
    const std::string html = slurp(dir_ / "run" / "index.html");
    EXPECT_TRUE(contains(html, "computed by plugin <b>test.metrics 0.4.0</b> (" + metrics_plugin + ", " +
                                   p["metrics"]["test_count"]["plugin_file_hash"].get<std::string>() +
                                   "); parameters: scale = 0.5"))
        << html;
#endif
}

TEST_F(MetricHost, SetReachesTheMetricAndResultsJsonRecordsPluginAndParameters) {
    ASSERT_EQ(analyze("--metric test_count --set test_count.scale=2.5"), 0) << err();
    const auto j = nlohmann::json::parse(slurp(dir_ / "out" / "results.json"));
    // 8 particles times scale 2.5 (the fixture's count scalar).
    EXPECT_EQ(j["test_count"]["count"]["value"].get<double>(), 20.0);
    const auto& p = j["provenance"];
    EXPECT_FALSE(p["packlab_version"].get<std::string>().empty());
    const auto& m = p["metrics"]["test_count"];
    EXPECT_EQ(m["plugin"], "test.metrics");
    EXPECT_EQ(m["plugin_version"], "0.4.0");
    EXPECT_EQ(m["plugin_file"], metrics_plugin);
    EXPECT_EQ(m["parameters"]["scale"].get<double>(), 2.5);
    // The hash of the plugin file's bytes, computed here independently.
    const std::string bytes = slurp(metrics_plugin);
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(XXH3_64bits(bytes.data(), bytes.size())));
    EXPECT_EQ(m["plugin_file_hash"], std::string("xxh3-64:") + hex);
    // Without --set, the default.
    ASSERT_EQ(analyze("--metric test_count", "defaults"), 0) << err();
    const auto d = nlohmann::json::parse(slurp(dir_ / "defaults" / "results.json"));
    EXPECT_EQ(d["test_count"]["count"]["value"].get<double>(), 8.0);
    EXPECT_EQ(d["provenance"]["metrics"]["test_count"]["parameters"]["scale"].get<double>(), 1.0);
}

TEST_F(MetricHost, AMetricNamedTwiceIsComputedOnce) {
    ASSERT_EQ(analyze("--metric test_count --metric test_count"), 0) << err();
    const std::string json = slurp(dir_ / "out" / "results.json");
    // Once among the results, once in the provenance (two would be duplicate JSON keys).
    std::size_t n = 0;
    for (auto at = json.find("\"test_count\": {"); at != std::string::npos; at = json.find("\"test_count\": {", at + 1)) ++n;
    EXPECT_EQ(n, 2u) << json;
}

TEST_F(MetricHost, BadSetIsOneLineExitTwoNamingTheSetAndNothingWritten) {
    struct Bad {
        const char* args;
        const char* says;
    };
    const Bad bad[] = {
        {"--metric test_count --set test_count.scal=2", "--set test_count.scal: metric test_count unknown key 'scal'"},
        {"--metric test_count --set test_count.scale=-1", "is out of range"},
        {"--metric test_count --set test_count.scale='\"big\"'", "'scale' must be a real number"},
        {"--metric test_count --set test_nan.scale=2", "metric 'test_nan' is not computed here"},
        {"--metric test_count --set nosuch.scale=2", "--set nosuch.scale: unknown metric 'nosuch'"},
        {"--metric test_count --set scale=2", "expected METRIC.KEY=VALUE"},
        {"--metric test_count --set test_count.scale", "expected KEY=VALUE"},
    };
    for (const Bad& b : bad) {
        EXPECT_EQ(analyze(b.args), 2) << b.args << ": " << err();
        const std::string e = err();
        EXPECT_TRUE(contains(e, b.says)) << b.args << ": " << e;
        EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 1) << e;
        EXPECT_FALSE(fs::exists(dir_ / "out")) << b.args;
    }
}

}  // namespace
