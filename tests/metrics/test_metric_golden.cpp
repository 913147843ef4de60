// The four in-tree metrics' results on one committed VEM packing, through the real binary and
// plugins (`packlab analyze`): the invariants and analytic values they must satisfy, and every
// scalar against the golden results.json recorded before a refactor.
//
// The golden values (tests/metrics/golden/vem1000/results.json) are a REGRESSION GUARD, recorded
// with packlab at commit 3661316, before the metrics moved to register_metric: they are what the
// code gave then, not an independent truth. That is honest for what the test is for, catching a
// refactor (the SDK port, a shared fit helper, a new cell list) that changes a number it should
// not; whether the numbers are right is the business of the analytic checks below, the per-metric
// tests (tests/metrics/test_*.cpp) and the accuracy study (docs/accuracy.md). A change that
// is meant to move a number re-records the file and says so, with the numbers before and after.
//
// The packing: `packlab run scenes/paper/base.toml --set protocol.n_structural=1000 --set
// protocol.n_void=125` (VEM, Phi_S = 0.40, seed 1): 1000 spheres of r_S = 2.5e-7 m.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>

#include "../common/cli_harness.hpp"
#include "packlab/study_results.hpp"
#include "packlab/units.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path golden_dir = fs::path(PACKLAB_SOURCE_DIR) / "tests" / "metrics" / "golden";

// Fewer pore-size samples than the default 1e6, recorded with the golden file: the same seed gives
// the same points, so the guard stays exact while the test stays quick.
const std::string analyze_args = " --set pore_size.samples=200000";

std::map<std::string, double> analyze_golden_packing(const std::string& name) {
    const fs::path dir = packlab::testing::fresh_dir("metric_golden", name);
    const int rc = packlab::testing::run_packlab(
        "analyze " + (golden_dir / "vem1000.packing").string() + analyze_args + " -o " + (dir / "out").string(), dir);
    EXPECT_EQ(rc, 0) << packlab::testing::slurp(dir / "stderr.txt");
    return packlab::run_scalars((dir / "out").string());
}

double at(const std::map<std::string, double>& m, const std::string& key) {
    const auto it = m.find(key);
    if (it == m.end()) ADD_FAILURE() << "no scalar " << key;
    return it == m.end() ? std::nan("") : it->second;
}

}  // namespace

// What the metrics must give for any packing, whatever the code: exact identities and values
// that follow from the packing file alone.
TEST(MetricGolden, InvariantsAndAnalyticValuesOfTheCommittedPacking) {
    const auto s = analyze_golden_packing("invariants");
    constexpr double n = 1000, r_s = 2.5e-7, box = 5.469524197239439e-06;  // the packing file's header
    // Coordination: each contact is counted at both ends, so cn = 2 contacts / particles exactly.
    EXPECT_EQ(at(s, "coordination.particles"), n);
    EXPECT_DOUBLE_EQ(at(s, "coordination.cn"), 2.0 * at(s, "coordination.contacts") / n);
    // Density fluctuations: the Poisson reference is sum_{n_c=2}^{33} sqrt((n_c^3 - 1) / N)
    // (METHOD.md s.4.1, multinomial counts), computed here independently of the plugin.
    double poisson = 0.0;
    for (int n_c = 2; n_c <= 33; ++n_c) poisson += std::sqrt((std::pow(n_c, 3) - 1.0) / n);
    EXPECT_NEAR(at(s, "density_fluctuation.I_df_poisson"), poisson, 1e-12 * poisson);
    // Pore size: the Monte Carlo pore fraction estimates 1 - Phi, Phi = N (4/3) pi r^3 / L^3 = 0.400
    // (the overlaps, below 0.5 % of d_S, change Phi by far less than the binomial error).
    const double phi = n * packlab::sphere_volume(r_s) / (box * box * box);
    EXPECT_NEAR(at(s, "pore_size.pore_fraction"), 1.0 - phi, 4.0 * std::sqrt(phi * (1.0 - phi) / 200000.0));
    EXPECT_DOUBLE_EQ(at(s, "pore_size.pore_fraction"), at(s, "pore_size.pore_samples") / at(s, "pore_size.samples"));
    // Voronoi: the cells tile the box, so their mean volume is L^3 / N.
    EXPECT_NEAR(at(s, "voronoi.mean_volume"), box * box * box / n, 1e-12 * box * box * box / n);
    EXPECT_LT(at(s, "voronoi.volume_sum_error"), 1e-12);
}

// Every scalar of every metric as recorded (see the file comment: a regression guard). 1e-12
// relative: far below any physical change, above the last-bit noise of a different compiler.
TEST(MetricGolden, EveryScalarAsRecordedBeforeTheRefactor) {
    const auto got = analyze_golden_packing("scalars");
    const auto want = packlab::run_scalars((golden_dir / "vem1000").string());
    ASSERT_GT(want.size(), 25u);
    for (const auto& [key, value] : want) {
        if (key == "voronoi.volume_sum_error") continue;  // a rounding residue (~1e-15): the invariant test
        EXPECT_NEAR(at(got, key), value, 1e-12 * std::abs(value)) << key;
    }
    for (const auto& [key, value] : got) EXPECT_TRUE(want.count(key)) << "new scalar " << key << " = " << value;
}
