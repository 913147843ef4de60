// The pore_size metric: exact nearest-surface search, Poisson spheres against Torquato's closed
// form, the erfc fit, Monte Carlo errors against the spread over seeds, degenerate input, determinism.
#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <toml++/toml.h>
#include <vector>

#include "packlab/erfc_fit.hpp"
#include "packlab/nearest_surface.hpp"
#include "packlab/box.hpp"
#include "packlab/error.hpp"
#include "packlab/metric.hpp"
#include "packlab/placement.hpp"
#include "packlab/plugin_loader.hpp"
#include "packlab/random.hpp"
#include "packlab/registry.hpp"
#include "packlab/state.hpp"
#include "../common/plugin_registry.hpp"

using namespace packlab;
using packlab::NearestSurface;

namespace {

Registry& registry() {
    static Registry r = test::load_plugins({"pore_size"});
    return r;
}

// The metric through the loader, its parameters validated by its own schema from TOML text.
std::unique_ptr<Metric> make(const std::string& toml_text) {
    const ComponentInfo* info = registry().find(ComponentKind::metric, "pore_size");
    if (!info) throw std::runtime_error("pore_size not registered");
    const toml::table t = toml::parse(toml_text, std::string_view{"test.toml"});
    return registry().make_metric("pore_size", info->schema.validate(t, "test.toml", "[[metric]] pore_size"));
}

Frame frame_of(double edge, const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z,
               const std::vector<double>& r, double reference_radius) {
    Frame f;
    f.box_edge = edge;
    f.x = x;
    f.y = y;
    f.z = z;
    f.radius = r;
    f.species.assign(x.size(), 0);
    for (std::size_t i = 0; i < x.size(); ++i) f.id.push_back(static_cast<std::int64_t>(i) + 1);
    f.reference_radius = reference_radius;
    return f;
}

// Fully penetrable (Poisson) spheres: n centres uniform and independent in the box, radius R,
// overlaps allowed. Reduced density eta = n (4/3) pi R^3 / L^3 sets the box edge.
Frame poisson_frame(std::size_t n, double radius, double eta, std::uint64_t seed) {
    const double edge = std::cbrt(static_cast<double>(n) * 4.0 / 3.0 * M_PI * radius * radius * radius / eta);
    Random rng(seed);
    std::vector<double> x(n), y(n), z(n), r(n, radius);
    for (std::size_t i = 0; i < n; ++i) {
        x[i] = rng.uniform(0.0, edge);
        y[i] = rng.uniform(0.0, edge);
        z[i] = rng.uniform(0.0, edge);
    }
    return frame_of(edge, x, y, z, r, radius);
}

// Non-overlapping equal spheres of radius 1 by random sequential addition at volume fraction phi.
Frame random_packing(std::int64_t n, double phi, std::uint64_t seed) {
    const double edge = std::cbrt(static_cast<double>(n) * 4.0 / 3.0 * M_PI / phi);
    State state;
    Random rng(seed);
    place_random(state, PeriodicBox(edge), {{0, n, 1.0, 1.0}}, rng);
    return frame_of(edge, state.x, state.y, state.z, state.radius, 1.0);
}

double value(const Result& r, const std::string& name) {
    const ResultScalar* s = r.scalar(name);
    if (!s) throw std::runtime_error("no scalar " + name);
    return s->value;
}
double error(const Result& r, const std::string& name) { return r.scalar(name)->error; }

double mean_of(const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
}
double std_of(const std::vector<double>& v) {
    const double m = mean_of(v);
    double s = 0.0;
    for (double x : v) s += (x - m) * (x - m);
    return std::sqrt(s / static_cast<double>(v.size() - 1));
}

}  // namespace

// Invariant: the cell search must return exactly what scanning every sphere returns (the min of
// the same floating-point distances), for dense, sparse (shells wrap: full scan), polydisperse and
// "a few huge spheres" sets, including points near cell faces and box faces.
TEST(PoreSizeNearestSurface, CellSearchEqualsBruteForce) {
    struct Case {
        std::size_t n;
        double edge, r_lo, r_hi;
        std::size_t huge;  // this many extra spheres of radius 6
    };
    const std::vector<Case> cases = {{3000, 30.0, 1.0, 1.0, 0},   // equal spheres, overlapping
                                     {3000, 30.0, 0.2, 2.0, 0},   // polydisperse
                                     {3000, 30.0, 0.3, 0.6, 5},   // a few much larger spheres kept apart
                                     {40, 30.0, 0.5, 1.0, 0},     // big pores: many shells, then a full scan
                                     {1, 5.0, 1.0, 1.0, 0}};      // one sphere in a small box
    Random rng(7);
    for (const Case& c : cases) {
        std::vector<double> x, y, z, r;
        for (std::size_t i = 0; i < c.n + c.huge; ++i) {
            x.push_back(rng.uniform(0.0, c.edge));
            y.push_back(rng.uniform(0.0, c.edge));
            z.push_back(rng.uniform(0.0, c.edge));
            r.push_back(i < c.n ? rng.uniform(c.r_lo, c.r_hi) : 6.0);
        }
        const NearestSurface ns(c.edge, x, y, z, r);
        if (c.huge) {
            EXPECT_EQ(ns.large_spheres(), c.huge);
        }
        int pore = 0;
        for (int k = 0; k < 4000; ++k) {
            double px = rng.uniform(0.0, c.edge), py = rng.uniform(0.0, c.edge), pz = rng.uniform(0.0, c.edge);
            if (k % 4 == 1) px = 0.0;                               // on a box face
            if (k % 4 == 2) px = std::nextafter(c.edge, 0.0);       // just inside the far face
            const double exact = ns.distance_brute_force(px, py, pz);
            ASSERT_EQ(ns.distance(px, py, pz, false), exact) << "n " << c.n << " point " << px << " " << py << " " << pz;
            const double quick = ns.distance(px, py, pz, true);
            ASSERT_EQ(quick < 0.0, exact < 0.0);
            if (exact >= 0.0) {
                ASSERT_EQ(quick, exact);
                ++pore;
            }
        }
        EXPECT_GT(pore, 0) << "case n = " << c.n << " tested no pore points";
    }
}

// Torquato, Random Heterogeneous Materials (Springer 2002), s.5.2 (fully penetrable spheres): for
// Poisson centres of radius R at reduced density eta, a random point is in the pore space with
// probability exp(-eta), and the pore-size (nearest-surface) distribution of pore points is
// P(r_P > r) = exp(-eta ((1 + r/R)^3 - 1)) (no centre within R + r, given none within R); the
// mean pore radius is E[r_P] = R * int_0^inf P dx. The realisation's own fluctuations (variance
// ~ eta^2 exp(-2 eta) / N for the pore fraction) are kept well below the Monte Carlo error by
// taking N = 10 samples (ratio of std about 0.2), so the reported errors alone must cover the
// difference: within 4 sigma at every grid point and chi^2 per point below 3 (the points of a
// cumulative curve are correlated, so chi^2 / point scatters more widely than for independent ones).
TEST(PoreSizeMetric, PoissonSpheresMatchTorquato) {
    const double eta = 0.5, R = 1e-6;  // SI metres: the metric works in units of r_S = R
    const std::size_t n = 1000000;
    const Frame frame = poisson_frame(n, R, eta, 11);
    const Result res = make("samples = 100000\nseed = 5\n")->compute(frame);

    const double pf = value(res, "pore_fraction");
    EXPECT_NEAR(pf, std::exp(-eta), 4.0 * error(res, "pore_fraction"));

    ASSERT_EQ(res.series.size(), 1u);
    const ResultSeries& s = res.series[0];
    ASSERT_EQ(s.columns, (std::vector<std::string>{"r_over_rS", "P", "P_error"}));
    ASSERT_EQ(s.rows.size(), 50u);
    const double n_pore = value(res, "pore_samples");
    double chi2 = 0.0;
    int used = 0;
    for (const auto& row : s.rows) {
        const double x = row[0], p = row[1], err = row[2];
        const double exact = std::exp(-eta * (std::pow(1.0 + x, 3) - 1.0));
        if (err > 0.0) {
            EXPECT_NEAR(p, exact, 4.0 * err) << "r/R = " << x;
            chi2 += (p - exact) * (p - exact) / (err * err);
            ++used;
        } else {
            // P = 1 at r = 0 and 0 at the largest distance: the exact value must be within a few
            // counts of that.
            EXPECT_NEAR(p, exact, 5.0 / n_pore) << "r/R = " << x;
        }
    }
    ASSERT_GT(used, 40);
    EXPECT_LT(chi2 / used, 3.0) << "chi^2 = " << chi2 << " over " << used << " points";
    std::printf("[ info ] Poisson eta %.2f: pore fraction %.5f +- %.5f (exact %.5f), chi^2 / point %.3f over %d\n", eta,
                pf, error(res, "pore_fraction"), std::exp(-eta), chi2 / used, used);

    // E[r_P] / R = int_0^inf exp(-eta((1+x)^3 - 1)) dx, by the trapezoidal rule (integrand smooth
    // and negligible beyond x = 6 at eta = 0.5).
    double integral = 0.0;
    const int steps = 60000;
    const double h = 6.0 / steps;
    for (int k = 0; k <= steps; ++k) {
        const double w = (k == 0 || k == steps) ? 0.5 : 1.0;
        integral += w * h * std::exp(-eta * (std::pow(1.0 + k * h, 3) - 1.0));
    }
    EXPECT_NEAR(value(res, "mean_pore_radius"), integral, 4.0 * error(res, "mean_pore_radius"));
}

// Synthetic data: P = 1 - erf((x - b)/(a sqrt 2)) plus independent Gaussian noise of std 0.003 on
// 50 points. For independent noise the least-squares covariance error is the right one, so over
// 200 noise realisations the fitted a and b must scatter around the truth by their reported errors
// (mean within 4 standard errors of the mean, std / mean error within 0.8 .. 1.25) and each single
// fit must recover the truth within 5 of its errors.
TEST(PoreSizeErfcFit, RecoversSyntheticParameters) {
    const double a_true = 0.45, b_true = -0.12, noise = 0.003;
    std::vector<double> x;
    for (int k = 0; k < 50; ++k) x.push_back(2.0 * k / 49.0);
    Random rng(3);
    std::vector<double> as, bs, aerr, berr;
    for (int rep = 0; rep < 200; ++rep) {
        std::vector<double> p;
        for (double xv : x) {
            // Box-Muller: one standard normal from two uniforms.
            const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
            const double g = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
            p.push_back(packlab::erfc_exclusion_model(xv, a_true, b_true) + noise * g);
        }
        const packlab::ErfcFit f = packlab::fit_erfc_exclusion(x, p, 0.3, 0.0);
        ASSERT_NEAR(f.a, a_true, 5.0 * f.a_fit_error);
        ASSERT_NEAR(f.b, b_true, 5.0 * f.b_fit_error);
        EXPECT_GT(f.r2, 0.99);
        as.push_back(f.a);
        bs.push_back(f.b);
        aerr.push_back(f.a_fit_error);
        berr.push_back(f.b_fit_error);
    }
    EXPECT_NEAR(mean_of(as), a_true, 4.0 * std_of(as) / std::sqrt(200.0));
    EXPECT_NEAR(mean_of(bs), b_true, 4.0 * std_of(bs) / std::sqrt(200.0));
    EXPECT_GT(std_of(as) / mean_of(aerr), 0.8);
    EXPECT_LT(std_of(as) / mean_of(aerr), 1.25);
    EXPECT_GT(std_of(bs) / mean_of(berr), 0.8);
    EXPECT_LT(std_of(bs) / mean_of(berr), 1.25);
}

// Degenerate fits: fewer points than parameters + 1, or a flat curve, are NumericalErrors.
TEST(PoreSizeErfcFit, DegenerateDataIsANumericalError) {
    EXPECT_THROW(packlab::fit_erfc_exclusion({0.0, 1.0}, {1.0, 0.5}, 0.3, 0.0), NumericalError);
    EXPECT_THROW(packlab::fit_erfc_exclusion({0.0, 1.0, 2.0, 3.0}, {1.0, 1.0, 1.0, 1.0}, 0.3, 0.0), NumericalError);
}

// The reported Monte Carlo error of a (batch means) must be the real scatter of a between
// independent seeds on one packing: the mean reported error over 40 seeds against the std of a
// over those seeds. The std of 40 values is known to about 1/sqrt(2 * 39) = 11 %, the mean of 40
// batch-means errors (20 batches each) to about 2.5 %, so the ratio must lie within 1/1.5 .. 1.5
// (about 3.5 sigma; with 20 seeds a ratio of 1.7 turned up once by chance). Also for b. And the
// error must fall as 1/sqrt(samples): 4x the samples, half the error (mean over 10 seeds, known
// to ~5 %, against the 40: ratio within 0.38 .. 0.66, about 4 sigma).
TEST(PoreSizeMetric, MonteCarloErrorMatchesSpreadOverSeeds) {
    const Frame frame = random_packing(1000, 0.3, 21);
    std::vector<double> a, b, a_err, b_err;
    for (int seed = 1; seed <= 40; ++seed) {
        const Result r = make("samples = 30000\nseed = " + std::to_string(seed) + "\n")->compute(frame);
        a.push_back(value(r, "a"));
        b.push_back(value(r, "b"));
        a_err.push_back(error(r, "a"));
        b_err.push_back(error(r, "b"));
    }
    const double ratio_a = mean_of(a_err) / std_of(a), ratio_b = mean_of(b_err) / std_of(b);
    EXPECT_GT(ratio_a, 1.0 / 1.5) << "reported " << mean_of(a_err) << ", spread " << std_of(a);
    EXPECT_LT(ratio_a, 1.5) << "reported " << mean_of(a_err) << ", spread " << std_of(a);
    EXPECT_GT(ratio_b, 1.0 / 1.5) << "reported " << mean_of(b_err) << ", spread " << std_of(b);
    EXPECT_LT(ratio_b, 1.5) << "reported " << mean_of(b_err) << ", spread " << std_of(b);

    std::vector<double> a_err4;
    for (int seed = 101; seed <= 110; ++seed)
        a_err4.push_back(error(make("samples = 120000\nseed = " + std::to_string(seed) + "\n")->compute(frame), "a"));
    const double scaling = mean_of(a_err4) / mean_of(a_err);
    EXPECT_GT(scaling, 0.38);
    EXPECT_LT(scaling, 0.66);
    std::printf("[ info ] a: mean MC error %.3g, spread over seeds %.3g (ratio %.3f); b ratio %.3f; error at 4x samples "
                "/ error = %.3f\n",
                mean_of(a_err), std_of(a), ratio_a, ratio_b, scaling);
}

// Simple cubic lattice of spacing s: every point of space lies within s sqrt(3)/2 of a lattice
// point (the covering radius), so spheres of radius 0.9 s leave no pore space at all.
TEST(PoreSizeMetric, NoPoreSpaceIsANumericalError) {
    const int m = 6;
    const double s = 2.0;
    std::vector<double> x, y, z, r;
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j)
            for (int k = 0; k < m; ++k) {
                x.push_back(i * s);
                y.push_back(j * s);
                z.push_back(k * s);
                r.push_back(0.9 * s);
            }
    const Frame frame = frame_of(m * s, x, y, z, r, 0.9 * s);
    try {
        make("samples = 20000\n")->compute(frame);
        FAIL() << "expected a NumericalError";
    } catch (const NumericalError& e) {
        EXPECT_NE(std::string(e.what()).find("pore space"), std::string::npos) << e.what();
    }
}

// Too few pore points for 20 batch fits (50 each): 400 samples at pore fraction ~0.7 give ~280.
TEST(PoreSizeMetric, TooFewPoreSamplesIsANumericalError) {
    const Frame frame = random_packing(200, 0.3, 4);
    try {
        make("samples = 400\n")->compute(frame);
        FAIL() << "expected a NumericalError";
    } catch (const NumericalError& e) {
        EXPECT_NE(std::string(e.what()).find("per batch"), std::string::npos) << e.what();
    }
    // The same with fewer batches (2 x 50 needed) works.
    EXPECT_NO_THROW(make("samples = 400\nbatches = 2\n")->compute(frame));
}

// Reproducibility: the same seed gives the identical Result, and so do 1 and 2 OpenMP threads
// (each block of samples has its own stream seeded from (seed, block), gathered in block order);
// another seed gives other numbers (the seed is used).
TEST(PoreSizeMetric, DeterministicForSeedAndThreadCount) {
    const Frame frame = random_packing(1000, 0.3, 8);
    auto metric = make("samples = 60000\nseed = 9\n");
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
    const Result one = metric->compute(frame);
    omp_set_num_threads(2);
    const Result two = metric->compute(frame);
    const Result again = make("samples = 60000\nseed = 9\n")->compute(frame);
    omp_set_num_threads(threads);
    for (const Result* r : {&two, &again}) {
        ASSERT_EQ(r->scalars.size(), one.scalars.size());
        for (std::size_t k = 0; k < one.scalars.size(); ++k) {
            EXPECT_EQ(r->scalars[k].value, one.scalars[k].value) << one.scalars[k].name;
            EXPECT_EQ(r->scalars[k].error, one.scalars[k].error) << one.scalars[k].name;
        }
        EXPECT_EQ(r->series[0].rows, one.series[0].rows);
        EXPECT_EQ(r->fits[0].curve, one.fits[0].curve);
    }
    const Result other = make("samples = 60000\nseed = 10\n")->compute(frame);
    EXPECT_NE(value(other, "a"), value(one, "a"));
}

// The Result's contract: the scalar names scripts depend on, their units, the series and the fit;
// P(0) = 1 exactly, P non-increasing, 0 at the largest distance; the fit's curve is its model.
// Scaling every length by 1e-6 (SI vs reduced units) changes nothing but rounding.
TEST(PoreSizeMetric, ResultContractAndUnits) {
    const Frame frame = random_packing(500, 0.3, 2);
    const Result res = make("samples = 30000\n")->compute(frame);
    EXPECT_EQ(res.metric, "pore_size");
    for (const auto& [name, unit] : std::vector<std::pair<std::string, std::string>>{
             {"a", "r_S"}, {"b", "r_S"}, {"r2", "1"}, {"pore_fraction", "1"}, {"mean_pore_radius", "r_S"},
             {"samples", "1"}, {"pore_samples", "1"}}) {
        const ResultScalar* s = res.scalar(name);
        ASSERT_NE(s, nullptr) << name;
        EXPECT_EQ(s->unit, unit) << name;
        EXPECT_TRUE(std::isfinite(s->value) && std::isfinite(s->error)) << name;
        EXPECT_FALSE(s->doc.empty()) << name;
    }
    EXPECT_GT(error(res, "a"), 0.0);
    EXPECT_GT(error(res, "b"), 0.0);
    EXPECT_EQ(value(res, "samples"), 30000.0);
    EXPECT_NE(res.scalar("a")->doc.find("Gelb"), std::string::npos);  // says which pore size it is
    const auto& rows = res.series[0].rows;
    EXPECT_EQ(rows.front()[0], 0.0);
    EXPECT_EQ(rows.front()[1], 1.0);
    EXPECT_EQ(rows.back()[1], 0.0);
    for (std::size_t k = 1; k < rows.size(); ++k) EXPECT_LE(rows[k][1], rows[k - 1][1]);
    ASSERT_EQ(res.fits.size(), 1u);
    const ResultFit& f = res.fits[0];
    EXPECT_EQ(f.name, "erfc");
    EXPECT_EQ(f.series, "exclusion_probability");
    EXPECT_EQ(f.parameter_names, (std::vector<std::string>{"a", "b"}));
    EXPECT_EQ(f.parameters[0], value(res, "a"));
    EXPECT_EQ(f.errors[0], error(res, "a"));
    ASSERT_EQ(f.curve.size(), rows.size());
    for (std::size_t k = 0; k < rows.size(); ++k)
        EXPECT_DOUBLE_EQ(f.curve[k], packlab::erfc_exclusion_model(rows[k][0], f.parameters[0], f.parameters[1]));

    Frame scaled = frame;
    const double c = 1e-6;
    scaled.box_edge *= c;
    scaled.reference_radius *= c;
    for (auto* v : {&scaled.x, &scaled.y, &scaled.z, &scaled.radius})
        for (double& q : *v) q *= c;
    const Result res2 = make("samples = 30000\n")->compute(scaled);
    EXPECT_EQ(value(res2, "pore_samples"), value(res, "pore_samples"));
    EXPECT_NEAR(value(res2, "a"), value(res, "a"), 1e-9);
    EXPECT_NEAR(value(res2, "mean_pore_radius"), value(res, "mean_pore_radius"), 1e-9);

    // A fixed grid end: the grid stops there, and a warning says the tail was cut.
    const Result fixed = make("samples = 30000\ngrid_max = 1.0\ngrid_points = 21\n")->compute(frame);
    EXPECT_EQ(fixed.series[0].rows.size(), 21u);
    EXPECT_DOUBLE_EQ(fixed.series[0].rows.back()[0], 1.0);
    EXPECT_FALSE(fixed.warnings.empty());
}

// The schema: the documented defaults, and out-of-range values rejected as UserErrors.
TEST(PoreSizeMetric, SchemaDefaultsAndBadParameters) {
    const ComponentInfo* info = registry().find(ComponentKind::metric, "pore_size");
    ASSERT_NE(info, nullptr);
    EXPECT_EQ(info->plugin_id, "packlab.pore_size");
    EXPECT_EQ(info->plugin_version, "1.0.0");
    const ParamSet d = info->schema.validate(toml::table{}, "test.toml", "[[metric]] pore_size");
    EXPECT_EQ(d.integer("samples"), 1000000);
    EXPECT_EQ(d.integer("seed"), 1);
    EXPECT_EQ(d.integer("grid_points"), 50);
    EXPECT_EQ(d.real("grid_max"), 0.0);
    EXPECT_EQ(d.integer("batches"), 20);
    for (const char* bad : {"samples = 0\n", "grid_points = 2\n", "batches = 1\n", "grid_max = -1.0\n", "seed = -3\n",
                            "sample = 10\n"})
        EXPECT_THROW(make(bad), UserError) << bad;
}
