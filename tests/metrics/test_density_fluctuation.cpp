// The density_fluctuation metric against exact results: Poisson centres, even lattices, one full cell.
#include <gtest/gtest.h>

#include <toml++/toml.h>

#include "../../plugins/metrics/density_fluctuation/density_fluctuation.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "packlab/error.hpp"
#include "packlab/metric.hpp"
#include "packlab/plugin_loader.hpp"
#include "packlab/random.hpp"
#include "packlab/registry.hpp"
#include "../common/plugin_registry.hpp"

using namespace packlab;
using packlab::metrics::count_grid;

namespace {

Registry& registry() {
    static Registry r = test::load_plugins({"density_fluctuation"});
    return r;
}

// The metric as the plugin builds it, from a hand-made ParamSet (no schema check on the way, so the
// constructor's own checks are exercised too).
std::unique_ptr<Metric> make(std::int64_t n_c_max, std::int64_t species) {
    ParamSet p;
    p.set("n_c_max", n_c_max, true);
    p.set("species", species, true);
    return registry().make_metric("density_fluctuation", p);
}

void add(Frame& f, double x, double y, double z, int species = 0) {
    f.x.push_back(x);
    f.y.push_back(y);
    f.z.push_back(z);
    f.radius.push_back(f.reference_radius);
    f.species.push_back(species);
    f.id.push_back(static_cast<std::int64_t>(f.x.size()));
}

Frame empty_frame(double edge, double r_s) {
    Frame f;
    f.box_edge = edge;
    f.reference_radius = r_s;
    f.species_names = {"s", "t"};
    return f;
}

// N independent uniform centres (an ideal gas: overlaps allowed), in SI-like units.
Frame poisson_frame(std::int64_t n, double edge, std::uint64_t seed) {
    Frame f = empty_frame(edge, 0.01 * edge);
    Random rng(seed);
    for (std::int64_t k = 0; k < n; ++k) {
        const double x = rng.uniform(0, edge), y = rng.uniform(0, edge), z = rng.uniform(0, edge);
        add(f, x, y, z);
    }
    return f;
}

// A simple-cubic lattice of n^3 centres at ((i + 1/2) a, (j + 1/2) a, (k + 1/2) a), a = L/n: shifted
// by half a spacing so that no centre lies on a boundary of any grid whose n_c divides n (a cell
// boundary at m L/n_c would need (2i + 1) n_c = 2 m n, impossible for n_c | n: odd = even).
void add_lattice(Frame& f, int n, int species) {
    const double a = f.box_edge / n;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) add(f, (i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a, species);
}

const ResultSeries& series(const Result& r, const std::string& name) {
    for (const auto& s : r.series)
        if (s.name == name) return s;
    throw std::runtime_error("no series " + name);
}

double value(const Result& r, const std::string& name) {
    const ResultScalar* s = r.scalar(name);
    if (!s) throw std::runtime_error("no scalar " + name);
    return s->value;
}

}  // namespace

// Poisson centres: counts are multinomial with p = 1/n_c^3, Var(c) = N p (1 - p), so with the
// population std E[(sigma/E)^2] = (n_c^3 - 1)/N exactly (METHOD.md s.4.1, last paragraph). Over an
// ensemble of 40 seeds the mean of (sigma/E)^2 must match it within 4 standard errors on every grid,
// and so must the mean of sigma/E itself against sqrt((n_c^3 - 1)/N), whose Jensen bias (relative
// ~1/(4 (n_c^3 - 1)), under 4 % at n_c = 2) is below one standard error here.
TEST(DensityFluctuation, PoissonEnsembleMatchesMultinomialExpectation) {
    const std::int64_t n = 1000;
    const int n_c_max = 33;
    const int seeds = 40;
    const auto metric = make(n_c_max, -1);
    std::vector<std::vector<double>> ratio(n_c_max + 1), squared(n_c_max + 1);
    std::vector<double> i_df;
    double i_df_poisson = 0;
    for (int s = 0; s < seeds; ++s) {
        const Result r = metric->compute(poisson_frame(n, 2.0, 1000 + s));
        for (const auto& row : series(r, "fluctuations").rows) {
            const int n_c = static_cast<int>(row[0]);
            ratio[n_c].push_back(row[2]);
            squared[n_c].push_back(row[2] * row[2]);
        }
        i_df.push_back(value(r, "I_df"));
        i_df_poisson = value(r, "I_df_poisson");
    }
    auto mean_se = [](const std::vector<double>& v) {
        const double m = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
        double ss = 0;
        for (double x : v) ss += (x - m) * (x - m);
        const double k = static_cast<double>(v.size());
        return std::pair{m, std::sqrt(ss / (k - 1) / k)};
    };
    double expected_sum = 0;
    for (int n_c = 2; n_c <= n_c_max; ++n_c) {
        const double cells = std::pow(n_c, 3);
        ASSERT_EQ(squared[n_c].size(), static_cast<std::size_t>(seeds));
        const auto [m2, se2] = mean_se(squared[n_c]);
        EXPECT_NEAR(m2, (cells - 1) / n, 4 * se2) << "n_c = " << n_c;
        const auto [m1, se1] = mean_se(ratio[n_c]);
        EXPECT_NEAR(m1, std::sqrt((cells - 1) / n), 4 * se1) << "n_c = " << n_c;
        expected_sum += std::sqrt((cells - 1) / n);
    }
    EXPECT_NEAR(i_df_poisson, expected_sum, 1e-9 * expected_sum);
    const auto [m, se] = mean_se(i_df);
    EXPECT_NEAR(m, i_df_poisson, 4 * se);
    EXPECT_GT(se, 0);
}

// The convention by hand: 3 centres in one cell and 1 in another of the 2^3 grid. E = 4/8 = 1/2,
// population variance = (2.5^2 + 0.5^2 + 6 * 0.5^2)/8 = 1, so sigma/E = 2 exactly (the sample
// standard deviation, dividing by 7, would give 2 sqrt(8/7)).
TEST(DensityFluctuation, PopulationStandardDeviationByHand) {
    const double L = 3.0;
    const std::vector<double> x{0.1, 0.2, 1.4, 2.9}, y{0.1, 0.3, 0.2, 2.9}, z{0.4, 0.1, 1.3, 2.9};
    const auto g = count_grid(x, y, z, L, 2);
    EXPECT_DOUBLE_EQ(g.sigma_over_e, 2.0);
    EXPECT_EQ(g.cells, 8);
    EXPECT_EQ(g.particles, 4);
    EXPECT_EQ(g.max_count, 3);
}

// The grid origin is the box origin and cells are half-open: on the 2^3 grid, x = L/2 - eps and
// L/2 + eps fall in different cells (two singly occupied cells of 8: sigma/E = sqrt(8 * 2/4 - 1) =
// sqrt(3)); x = L/2 itself belongs to the upper cell; a centre outside [0, L) is wrapped first
// (-0.1 L is 0.9 L), so it joins a centre at 0.9 L (one cell holding both: sqrt(8 - 1)).
TEST(DensityFluctuation, GridOriginAndBoundaries) {
    const double L = 10.0;
    EXPECT_DOUBLE_EQ(count_grid({4.999999, 5.000001}, {1, 1}, {1, 1}, L, 2).sigma_over_e, std::sqrt(3.0));
    EXPECT_DOUBLE_EQ(count_grid({5.0, 9.0}, {1, 1}, {1, 1}, L, 2).sigma_over_e, std::sqrt(7.0));
    EXPECT_DOUBLE_EQ(count_grid({4.999999, 0.0}, {1, 1}, {1, 1}, L, 2).sigma_over_e, std::sqrt(7.0));
    EXPECT_DOUBLE_EQ(count_grid({-1.0, 9.0}, {1, 1}, {1, 1}, L, 2).sigma_over_e, std::sqrt(7.0));
    EXPECT_DOUBLE_EQ(count_grid({std::nextafter(L, 0.0), 9.0}, {1, 1}, {1, 1}, L, 2).sigma_over_e, std::sqrt(7.0));
}

// A simple-cubic lattice of 12^3 centres: every cell of a grid with n_c | 12 holds exactly
// (12/n_c)^3 centres, so sigma/E = 0 exactly; other grids are uneven (> 0). At n_c = 24 every cell
// holds at most one centre (1 in 8 occupied): sigma/E = sqrt(24^3/12^3 - 1) = sqrt(7). With d_S = 1
// the cell diagonal sqrt(3) 12/n_c is below d_S from n_c = 21 on (sqrt(3) 12 = 20.78): those grids
// give sqrt(n_c^3/N - 1) for any non-overlapping packing, and the metric warns about them.
TEST(DensityFluctuation, SimpleCubicLatticeIsEvenOnDividingGrids) {
    Frame f = empty_frame(12.0, 0.5);
    add_lattice(f, 12, 0);
    const Result r = make(24, -1)->compute(f);
    const auto& rows = series(r, "fluctuations").rows;
    ASSERT_EQ(rows.size(), 23u);
    double sum = 0;
    for (const auto& row : rows) {
        const int n_c = static_cast<int>(row[0]);
        EXPECT_DOUBLE_EQ(row[1], 12.0 / n_c / 1.0) << "spacing L/n_c in d_S = 1";
        if (12 % n_c == 0) EXPECT_EQ(row[2], 0.0) << "n_c = " << n_c;
        else EXPECT_GT(row[2], 0.01) << "n_c = " << n_c;
        sum += row[2];
    }
    EXPECT_DOUBLE_EQ(rows.back()[2], std::sqrt(7.0));
    EXPECT_NEAR(value(r, "I_df"), sum, 1e-12 * sum);
    EXPECT_EQ(value(r, "particles"), 1728);
    EXPECT_EQ(value(r, "n_c_max"), 24);
    ASSERT_EQ(r.warnings.size(), 1u);
    EXPECT_NE(r.warnings[0].find("n_c = 21 .. 24"), std::string::npos) << r.warnings[0];
    EXPECT_TRUE(make(20, -1)->compute(f).warnings.empty());
    // 26^3 = 17576 cells > 10 N = 17280: the shot-noise warning joins.
    EXPECT_EQ(make(26, -1)->compute(f).warnings.size(), 2u);
}

// All N centres in one cell of every grid (the corner cube [0, L/n_c_max)^3 lies in cell 0 of each
// grid): sum c^2 = N^2, so sigma/E = sqrt(n_c^3 - 1), the largest value N centres can give.
TEST(DensityFluctuation, OneFullCellGivesTheMaximum) {
    const int n_c_max = 20;
    Frame f = empty_frame(1.0, 0.01);
    Random rng(7);
    for (int k = 0; k < 900; ++k)
        add(f, rng.uniform(0, 1.0 / n_c_max), rng.uniform(0, 1.0 / n_c_max), rng.uniform(0, 1.0 / n_c_max));
    const Result r = make(n_c_max, -1)->compute(f);
    double expected = 0;
    for (const auto& row : series(r, "fluctuations").rows) {
        const double cells = std::pow(row[0], 3);
        EXPECT_NEAR(row[2], std::sqrt(cells - 1), 1e-12 * std::sqrt(cells)) << "n_c = " << row[0];
        expected += std::sqrt(cells - 1);
    }
    EXPECT_NEAR(value(r, "I_df"), expected, 1e-12 * expected);
    EXPECT_TRUE(r.warnings.empty());
}

// `species` counts only that species' centres: species 0 on an even 6^3 lattice (0 on grids with
// n_c | 6), species 1 in one corner cell (sqrt(n_c^3 - 1)); all together, neither.
TEST(DensityFluctuation, SpeciesFilter) {
    Frame f = empty_frame(6.0, 0.5);
    add_lattice(f, 6, 0);
    for (int k = 0; k < 10; ++k) add(f, 0.05 + 0.01 * k, 0.1, 0.2, 1);
    auto at = [](const Result& r, int n_c) { return series(r, "fluctuations").rows[n_c - 2][2]; };
    const Result s0 = make(6, 0)->compute(f);
    const Result s1 = make(6, 1)->compute(f);
    const Result all = make(6, -1)->compute(f);
    EXPECT_EQ(value(s0, "particles"), 216);
    EXPECT_EQ(value(s1, "particles"), 10);
    EXPECT_EQ(value(all, "particles"), 226);
    for (int n_c : {2, 3, 6}) {
        EXPECT_EQ(at(s0, n_c), 0.0);
        EXPECT_NEAR(at(s1, n_c), std::sqrt(std::pow(n_c, 3) - 1), 1e-12);
        EXPECT_GT(at(all, n_c), 0.05);
        EXPECT_LT(at(all, n_c), at(s1, n_c));
    }
}

// Counting does not depend on the order of the particles.
TEST(DensityFluctuation, IndependentOfParticleOrder) {
    const Frame f = poisson_frame(500, 1.0, 11);
    Frame g = empty_frame(f.box_edge, f.reference_radius);
    for (std::size_t k = f.size(); k-- > 0;) add(g, f.x[k], f.y[k], f.z[k]);
    const auto metric = make(33, -1);
    EXPECT_EQ(value(metric->compute(f), "I_df"), value(metric->compute(g), "I_df"));
}

// Degenerate inputs give one clear UserError, never NaN.
TEST(DensityFluctuation, DegenerateInputsAreErrors) {
    Frame one = empty_frame(1.0, 0.1);
    add(one, 0.5, 0.5, 0.5);
    EXPECT_THROW(make(10, -1)->compute(one), UserError);   // one particle
    add(one, 0.2, 0.5, 0.5);
    EXPECT_NO_THROW(make(10, -1)->compute(one));         // two are enough
    EXPECT_THROW(make(10, 1)->compute(one), UserError);    // no particle of species 1
    EXPECT_THROW(make(1, -1), UserError);                  // n_c_max < 2, past the schema
    EXPECT_THROW(make(10, -2), UserError);
    EXPECT_THROW(make(std::int64_t{1} << 32, -1), UserError);  // not narrowed to 0
    Frame bad = one;
    bad.x[0] = std::nan("");
    EXPECT_THROW(make(10, -1)->compute(bad), UserError);
    bad = one;
    bad.reference_radius = 0;
    EXPECT_THROW(make(10, -1)->compute(bad), UserError);
    bad = one;
    bad.box_edge = -1;
    EXPECT_THROW(make(10, -1)->compute(bad), UserError);
}

// Through the real plugin loader: schema defaults and ranges, the results.json names, the series.
TEST(DensityFluctuation, PluginLoadsAndReportsTheDocumentedNames) {
    const ComponentInfo* info = registry().find(ComponentKind::metric, "density_fluctuation");
    ASSERT_NE(info, nullptr);
    EXPECT_EQ(info->plugin_id, "packlab.density_fluctuation");
    EXPECT_EQ(info->plugin_version, "1.0.0");
    const ParamSet defaults = info->schema.validate(toml::table{}, "test", "[[metric]]");
    EXPECT_EQ(defaults.integer("n_c_max"), 33);
    EXPECT_EQ(defaults.integer("species"), -1);
    EXPECT_THROW(info->schema.validate(toml::parse("n_c_max = 1"), "test", "[[metric]]"), UserError);
    EXPECT_THROW(info->schema.validate(toml::parse("species = -2"), "test", "[[metric]]"), UserError);

    const ParamSet params = info->schema.validate(toml::parse("n_c_max = 16"), "test", "[[metric]]");
    const auto metric = registry().make_metric("density_fluctuation", params);
    const Frame f = poisson_frame(2000, 3.0, 5);
    const Result r = metric->compute(f);
    EXPECT_EQ(r.metric, "density_fluctuation");
    for (const char* name : {"I_df", "I_df_poisson", "n_c_max", "particles"}) {
        const ResultScalar* s = r.scalar(name);
        ASSERT_NE(s, nullptr) << name;
        EXPECT_EQ(s->unit, "1") << name;
        EXPECT_FALSE(s->doc.empty()) << name;
        EXPECT_TRUE(std::isfinite(s->value)) << name;
    }
    EXPECT_EQ(value(r, "n_c_max"), 16);
    const ResultSeries& s = series(r, "fluctuations");
    ASSERT_GE(s.columns.size(), 3u);
    EXPECT_EQ(s.columns[0], "n_c");
    EXPECT_EQ(s.columns[1], "spacing_over_dS");
    EXPECT_EQ(s.columns[2], "sigma_over_E");
    ASSERT_EQ(s.rows.size(), 15u);
    double sum = 0;
    for (const auto& row : s.rows) {
        EXPECT_EQ(row.size(), s.columns.size());
        EXPECT_DOUBLE_EQ(row[1], 3.0 / row[0] / (2 * f.reference_radius));
        sum += row[2];
    }
    EXPECT_NEAR(value(r, "I_df"), sum, 1e-12 * sum);
    // The defaults need no parameters at all.
    EXPECT_EQ(value(registry().make_metric("density_fluctuation", defaults)->compute(f), "n_c_max"), 33);
}
