// The voronoi metric against exact results: cells tile the box, lattices have equal cells, translation
// invariance, radical = Voronoi for equal radii, an analytic radical lattice, and synthetic gamma samples.
#include <gtest/gtest.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <toml++/toml.h>

#include "../../plugins/metrics/voronoi/voronoi.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <numeric>
#include <string>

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
using packlab::metrics::cell_volumes;
using packlab::metrics::Tessellation;

namespace {

Registry& registry() {
    static Registry r = test::load_plugins({"voronoi"});
    return r;
}

// The metric as the plugin builds it from its schema's defaults plus `table` (the [[metric]] table).
std::unique_ptr<Metric> make(const toml::table& table = {}) {
    const ComponentInfo* info = registry().find(ComponentKind::metric, "voronoi");
    if (!info) throw std::runtime_error("voronoi is not registered");
    return registry().make_metric("voronoi", info->schema.validate(table, "test", "[[metric]] voronoi"));
}

void add(Frame& f, double x, double y, double z, double r) {
    f.x.push_back(x);
    f.y.push_back(y);
    f.z.push_back(z);
    f.radius.push_back(r);
    f.species.push_back(0);
    f.id.push_back(static_cast<std::int64_t>(f.x.size()));
}

Frame empty_frame(double edge, double r_s) {
    Frame f;
    f.box_edge = edge;
    f.reference_radius = r_s;
    f.species_names = {"s"};
    return f;
}

// N independent uniform centres (overlaps allowed); radii uniform in [r_lo, r_hi].
Frame poisson_frame(std::size_t n, double edge, double r_lo, double r_hi, std::uint64_t seed) {
    Frame f = empty_frame(edge, 0.5 * (r_lo + r_hi));
    Random rng(seed);
    for (std::size_t k = 0; k < n; ++k) {
        const double x = rng.uniform(0, edge), y = rng.uniform(0, edge), z = rng.uniform(0, edge);
        add(f, x, y, z, rng.uniform(r_lo, r_hi));
    }
    return f;
}

// A random packing without overlaps (random sequential addition), in SI units: N spheres of radius
// r (and a second species of radius r2 when n2 > 0) at volume fraction phi.
Frame rsa_frame(std::int64_t n, double phi, std::uint64_t seed, std::int64_t n2 = 0, double r2_over_r = 1.0) {
    const double r = 1e-3;
    const double v = 4.0 / 3.0 * std::numbers::pi * r * r * r *
                     (static_cast<double>(n) + static_cast<double>(n2) * r2_over_r * r2_over_r * r2_over_r);
    const double edge = std::cbrt(v / phi);
    State s;
    Random rng(seed);
    std::vector<PlacementRequest> req{{0, n, r, 1.0}};
    if (n2 > 0) req.push_back({1, n2, r * r2_over_r, 1.0});
    place_random(s, PeriodicBox(edge), req, rng);
    Frame f = empty_frame(edge, r);
    for (std::size_t i = 0; i < s.size(); ++i) add(f, s.x[i], s.y[i], s.z[i], s.radius[i]);
    return f;
}

// Lattice of n^3 unit cells of edge a = L/n with the given basis (fractions of a), all shifted by
// (shift, shift, shift) a. With shift = 0 a centre sits at the origin, on one of the dummy points
// CGAL's large-point-set start inserts and removes again (a coincidence it must handle).
Frame lattice_frame(int n, const std::vector<std::array<double, 3>>& basis, double edge, double r, double shift = 0.25) {
    Frame f = empty_frame(edge, r);
    const double a = edge / n;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                for (const auto& b : basis) add(f, (i + b[0] + shift) * a, (j + b[1] + shift) * a, (k + b[2] + shift) * a, r);
    return f;
}
const std::vector<std::array<double, 3>> sc_basis{{0, 0, 0}};
const std::vector<std::array<double, 3>> bcc_basis{{0, 0, 0}, {0.5, 0.5, 0.5}};
const std::vector<std::array<double, 3>> fcc_basis{{0, 0, 0}, {0, 0.5, 0.5}, {0.5, 0, 0.5}, {0.5, 0.5, 0}};

double sum(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }

double max_relative_deviation(const std::vector<double>& v, double expected) {
    double worst = 0.0;
    for (double x : v) worst = std::max(worst, std::abs(x - expected) / expected);
    return worst;
}

const ResultSeries& series(const Result& r, const std::string& name) {
    for (const auto& s : r.series)
        if (s.name == name) return s;
    throw std::runtime_error("no series " + name);
}

const ResultScalar& scalar(const Result& r, const std::string& name) {
    const ResultScalar* s = r.scalar(name);
    if (!s) throw std::runtime_error("no scalar " + name);
    return *s;
}

// Gamma samples of shape k and mean `mean` (GSL's gamma sampler, seeded).
std::vector<double> gamma_samples(double k, double mean, std::size_t n, unsigned long seed) {
    gsl_rng* rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, seed);
    std::vector<double> out(n);
    for (double& v : out) v = gsl_ran_gamma(rng, k, mean / k);
    gsl_rng_free(rng);
    return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Tiling: the cells of a periodic tessellation partition the box, so sum V = L^3 (exactly, up to
// rounding), whatever the points (METHOD.md s.4.3; issue 4).

TEST(VoronoiCells, PoissonVolumesSumToBox) {
    const Frame f = poisson_frame(3000, 0.02, 1e-4, 1e-4, 11);
    const auto v = cell_volumes(f, Tessellation::voronoi);
    EXPECT_NEAR(sum(v) / std::pow(f.box_edge, 3), 1.0, 1e-9);
    for (double x : v) EXPECT_GT(x, 0.0);  // every Voronoi site owns a cell of positive volume
}

TEST(VoronoiCells, PolydispersePoissonRadicalSumsToBox) {
    // Overlapping spheres of radii spread by a factor 3: some power cells may be empty (hidden
    // points, volume 0), and sites may lie outside their own cell; the tiling still holds.
    const Frame f = poisson_frame(3000, 0.02, 0.5e-3, 1.5e-3, 12);
    const auto cells = packlab::metrics::tessellate(f, Tessellation::automatic);
    EXPECT_EQ(cells.used, Tessellation::radical);
    EXPECT_NEAR(sum(cells.volume) / std::pow(f.box_edge, 3), 1.0, 1e-9);
    for (double x : cells.volume) EXPECT_GE(x, -1e-12 * std::pow(f.box_edge, 3));
}

TEST(VoronoiCells, PolydisperseRsaRadicalSumsToBox) {
    const Frame f = rsa_frame(1500, 0.25, 13, 500, 1.6);
    const auto cells = packlab::metrics::tessellate(f, Tessellation::automatic);
    EXPECT_EQ(cells.used, Tessellation::radical);
    EXPECT_EQ(cells.hidden, 0u);  // non-overlapping spheres: each centre is inside its own power cell
    EXPECT_NEAR(sum(cells.volume) / std::pow(f.box_edge, 3), 1.0, 1e-9);
    // Without overlaps a sphere lies inside its power cell, so V > V_sphere for every particle.
    for (std::size_t i = 0; i < f.size(); ++i)
        EXPECT_GT(cells.volume[i], 4.0 / 3.0 * std::numbers::pi * std::pow(f.radius[i], 3));
}

TEST(VoronoiCells, FewPointsUseThe27SheetedCoveringAndStillTile) {
    // Seven points leave CGAL in its 27-sheeted covering: the shares of the 27 copies are folded back.
    const Frame f = poisson_frame(7, 0.02, 1e-4, 1e-4, 14);
    const auto cells = packlab::metrics::tessellate(f, Tessellation::voronoi);
    EXPECT_FALSE(cells.one_sheeted);
    EXPECT_NEAR(sum(cells.volume) / std::pow(f.box_edge, 3), 1.0, 1e-9);
    const Frame g = poisson_frame(7, 0.02, 1e-4, 3e-4, 15);
    const auto radical = packlab::metrics::tessellate(g, Tessellation::radical);
    EXPECT_NEAR(sum(radical.volume) / std::pow(g.box_edge, 3), 1.0, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Lattices: by symmetry every cell of a Bravais lattice is the same, so each is L^3/N. The points
// are cospherical (8 per cube for simple cubic, 6 per octahedron for FCC): only exact predicates
// give a valid triangulation.

TEST(VoronoiCells, SimpleCubicBccFccCellsAreEqual) {
    const double edge = 0.01;
    struct Case {
        const char* name;
        int n;
        const std::vector<std::array<double, 3>>* basis;
        double shift = 0.25;
    };
    for (const Case& c : {Case{"sc", 8, &sc_basis}, Case{"bcc", 6, &bcc_basis}, Case{"fcc", 5, &fcc_basis},
                          Case{"fcc through the origin", 5, &fcc_basis, 0.0},
                          Case{"sc small (27-sheeted)", 2, &sc_basis}}) {
        const Frame f = lattice_frame(c.n, *c.basis, edge, 1e-4, c.shift);
        const double expected = std::pow(edge, 3) / static_cast<double>(f.size());
        for (Tessellation t : {Tessellation::voronoi, Tessellation::radical}) {
            const auto v = cell_volumes(f, t);
            EXPECT_LT(max_relative_deviation(v, expected), 1e-9) << c.name << " " << metrics::to_string(t);
        }
    }
}

TEST(VoronoiCells, RadicalCellsOfATwoRadiusLatticeMatchTheAnalyticPlanes) {
    // A at (i, j, k) a and B at (i + 1/2, j, k) a, radii r_A, r_B: the radical plane between A and B
    // (distance d = a/2) lies at x = (d^2 + r_A^2 - r_B^2) / (2 d) from A, so A's cell is the box
    // a^2 (a/2 + 2 (r_A^2 - r_B^2) / a) and B's a^2 (a/2 - 2 (r_A^2 - r_B^2) / a). The planes to the
    // diagonal neighbours pass exactly through the box corners (a degenerate power diagram).
    const double edge = 0.016;
    const int n = 8;
    const double a = edge / n, ra = 0.3 * a, rb = 0.2 * a;
    Frame f = empty_frame(edge, ra);
    std::vector<char> is_a;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                add(f, i * a, j * a, k * a, ra);  // one A at the origin, on a CGAL dummy point
                is_a.push_back(1);
                add(f, (i + 0.5) * a, j * a, k * a, rb);
                is_a.push_back(0);
            }
    const double delta = 2.0 * (ra * ra - rb * rb) / a;
    const double va = a * a * (a / 2 + delta), vb = a * a * (a / 2 - delta);
    const auto v = cell_volumes(f, Tessellation::automatic);
    for (std::size_t i = 0; i < v.size(); ++i) EXPECT_NEAR(v[i] / (is_a[i] ? va : vb), 1.0, 1e-9) << i;
    // The Voronoi tessellation ignores the radii: every cell is a^3 / 2.
    for (double x : cell_volumes(f, Tessellation::voronoi)) EXPECT_NEAR(x / (a * a * a / 2), 1.0, 1e-9);
}

TEST(VoronoiCells, CellsMatchAMonteCarloNearestSiteCount) {
    // Definition check, independent of the triangulation: a uniform random point of the box belongs
    // to the cell of the site with the smallest (minimum-image) distance |x - c_i|^2 (Voronoi) or power
    // |x - c_i|^2 - r_i^2 (radical). The count of M points in cell i is binomial with p = V_i / L^3,
    // so V_i = L^3 count_i / M within sqrt(p (1 - p) / M) L^3. Radii are comparable to the spacing, so
    // the two tessellations differ by many of those errors and the test tells them apart.
    const double edge = 1.0;
    const Frame f = poisson_frame(150, edge, 0.03, 0.1, 25);
    const auto vor = cell_volumes(f, Tessellation::voronoi), rad = cell_volumes(f, Tessellation::radical);
    const PeriodicBox box(edge);
    const std::size_t m = 200000;
    std::vector<double> count_vor(f.size(), 0.0), count_rad(f.size(), 0.0);
    Random rng(26);
    for (std::size_t s = 0; s < m; ++s) {
        const double x = rng.uniform(0, edge), y = rng.uniform(0, edge), z = rng.uniform(0, edge);
        double best_d = 1e300, best_p = 1e300;
        std::size_t iv = 0, ir = 0;
        for (std::size_t i = 0; i < f.size(); ++i) {
            const double dx = box.image(x - f.x[i]), dy = box.image(y - f.y[i]), dz = box.image(z - f.z[i]);
            const double d2 = dx * dx + dy * dy + dz * dz, p = d2 - f.radius[i] * f.radius[i];
            if (d2 < best_d) best_d = d2, iv = i;
            if (p < best_p) best_p = p, ir = i;
        }
        count_vor[iv] += 1.0;
        count_rad[ir] += 1.0;
    }
    double largest_difference = 0.0;
    for (std::size_t i = 0; i < f.size(); ++i) {
        const double pv = vor[i] / std::pow(edge, 3), pr = rad[i] / std::pow(edge, 3);
        const double sv = std::sqrt(pv * (1 - pv) / m), sr = std::sqrt(std::max(pr * (1 - pr), 1.0 / m) / m);
        EXPECT_NEAR(count_vor[i] / m, pv, 5 * sv) << "voronoi cell " << i;
        EXPECT_NEAR(count_rad[i] / m, pr, 5 * sr) << "radical cell " << i;
        largest_difference = std::max(largest_difference, std::abs(pv - pr) / sv);
    }
    EXPECT_GT(largest_difference, 20.0);
}

// ---------------------------------------------------------------------------------------------
// Invariances.

TEST(VoronoiCells, TranslationAcrossTheBoundaryKeepsEveryCell) {
    // The periodic tessellation of x + s is that of x moved by s: each particle's cell volume is
    // unchanged when the whole packing is shifted (and wrapped back into the box).
    for (Tessellation t : {Tessellation::voronoi, Tessellation::radical}) {
        const Frame f = rsa_frame(800, 0.22, 21, 200, 1.5);
        Frame g = f;
        const PeriodicBox box(f.box_edge);
        for (std::size_t i = 0; i < g.size(); ++i) {
            g.x[i] = box.wrap(g.x[i] + 0.37 * f.box_edge);
            g.y[i] = box.wrap(g.y[i] + 0.71 * f.box_edge);
            g.z[i] = box.wrap(g.z[i] - 0.13 * f.box_edge);
        }
        const auto v = cell_volumes(f, t), w = cell_volumes(g, t);
        const double mean = std::pow(f.box_edge, 3) / static_cast<double>(f.size());
        ASSERT_EQ(v.size(), w.size());
        double worst = 0.0;
        for (std::size_t i = 0; i < v.size(); ++i) worst = std::max(worst, std::abs(v[i] - w[i]) / mean);
        EXPECT_LT(worst, 1e-9) << metrics::to_string(t);
    }
}

TEST(VoronoiCells, RadicalWithEqualRadiiIsVoronoi) {
    // Equal weights: every power distance is the squared distance minus one constant, so the
    // power diagram is the Voronoi diagram.
    const Frame f = rsa_frame(1500, 0.3, 22);
    const auto v = cell_volumes(f, Tessellation::voronoi), w = cell_volumes(f, Tessellation::radical);
    const double mean = std::pow(f.box_edge, 3) / static_cast<double>(f.size());
    for (std::size_t i = 0; i < v.size(); ++i) EXPECT_NEAR(v[i] / mean, w[i] / mean, 1e-9) << i;
}

TEST(VoronoiCells, CoincidentCentresAndOversizedWeightsAreClearErrors) {
    Frame f = poisson_frame(100, 0.02, 1e-4, 1e-4, 23);
    add(f, f.x[5], f.y[5], f.z[5], 1e-4);
    EXPECT_THROW(cell_volumes(f, Tessellation::voronoi), NumericalError);
    // CGAL's periodic regular triangulation needs r_max^2 - r_min^2 < L^2/64: r = L/7 breaks it.
    Frame g = poisson_frame(100, 0.02, 1e-4, 1e-4, 24);
    g.radius[3] = 0.02 / 7;
    EXPECT_THROW(cell_volumes(g, Tessellation::radical), UserError);
    EXPECT_NO_THROW(cell_volumes(g, Tessellation::voronoi));
}

// ---------------------------------------------------------------------------------------------
// k-gamma statistics on synthetic gamma samples of known shape: every estimate must recover k within
// a few of its own standard errors, and the reported errors must match the spread over seeds.

TEST(KGamma, SyntheticSamplesRecoverK) {
    for (double k : {5.0, 12.0}) {
        // An arbitrary scale: nu normalises it away (V_f in m^3 of a millimetre grain).
        const auto vf = gamma_samples(k, 3.7e-10, 20000, 31 + static_cast<unsigned long>(k));
        const auto nu = packlab::normalised_free_volumes(vf);
        const auto mom = packlab::k_moments(nu);
        const auto mle = packlab::k_mle(nu);
        const auto hist = packlab::nu_histogram(nu, 30, 0.0);
        const auto fit = packlab::fit_k_gamma(hist, mle.value);
        EXPECT_NEAR(mom.value, k, 4 * mom.error) << k;
        EXPECT_NEAR(mle.value, k, 4 * mle.error) << k;
        EXPECT_NEAR(fit.k, k, 4 * fit.error) << k;
        EXPECT_GT(fit.r2, 0.99) << k;
        // The estimators' errors are a few percent here, not trivially wide.
        EXPECT_LT(mle.error / k, 0.03);
        EXPECT_LT(fit.error / k, 0.05);
        // The histogram is a density of all samples: sum density * width = 1 - overflow / n.
        const double area = sum(hist.density) * hist.width;
        EXPECT_NEAR(area, 1.0 - static_cast<double>(hist.overflow) / static_cast<double>(hist.n_total), 1e-12);
    }
}

TEST(KGamma, ReportedErrorsMatchTheSpreadOverSeeds) {
    // 300 independent samples: the standard deviation of each estimate over seeds should equal its
    // reported standard error times a known factor. The sample standard deviation of 300 values
    // has a relative standard error of 1 / sqrt(2 * 299) = 4.1 %, so each bound below is the
    // expected factor +- 3 of those (12 %), rounded outwards.
    const double k = 8.0;
    const int seeds = 300;
    std::vector<double> mom, mle, fit, mom_err, mle_err, fit_err;
    for (int s = 0; s < seeds; ++s) {
        const auto nu = packlab::normalised_free_volumes(gamma_samples(k, 1.0, 5000, 100 + s));
        const auto a = packlab::k_moments(nu), b = packlab::k_mle(nu);
        const auto c = packlab::fit_k_gamma(packlab::nu_histogram(nu, 30, 0.0), b.value);
        mom.push_back(a.value);
        mom_err.push_back(a.error);
        mle.push_back(b.value);
        mle_err.push_back(b.error);
        fit.push_back(c.k);
        fit_err.push_back(c.error);
    }
    auto sd = [](const std::vector<double>& v) {
        const double m = sum(v) / static_cast<double>(v.size());
        double s2 = 0.0;
        for (double x : v) s2 += (x - m) * (x - m);
        return std::sqrt(s2 / static_cast<double>(v.size() - 1));
    };
    auto mean = [](const std::vector<double>& v) { return sum(v) / static_cast<double>(v.size()); };
    // The moment and maximum-likelihood errors are the asymptotic standard deviations, exact to
    // O(1/N) at N = 5000: factor 1.
    EXPECT_NEAR(sd(mom) / mean(mom_err), 1.0, 0.13);
    EXPECT_NEAR(sd(mle) / mean(mle_err), 1.0, 0.13);
    // The histogram fit's error (unweighted residuals, bins set by the sample's own 99.9th
    // percentile) understates its spread: 1.34 - 1.40 over 300 seeds for k = 5, 8, 12 (measured;
    // no closed form). Bounds 1.37 +- 12 %: a change in the fit or in its error shows up here.
    EXPECT_GT(sd(fit) / mean(fit_err), 1.20);
    EXPECT_LT(sd(fit) / mean(fit_err), 1.55);
    // The MLE is the efficient estimator: never noisier than the moments (asymptotic variances
    // k / (k psi'(k) - 1) < 2 k (k + 1)).
    EXPECT_LT(mean(mle_err), mean(mom_err));
}

TEST(KGamma, DegenerateInputsAreClearErrors) {
    // Equal free volumes (a lattice): k = 1 / var(nu) is infinite.
    EXPECT_THROW(packlab::normalised_free_volumes(std::vector<double>(100, 2.5e-9)), NumericalError);
    EXPECT_THROW(packlab::normalised_free_volumes({1.0, 2.0}), NumericalError);  // too few cells
    EXPECT_THROW(packlab::k_moments(std::vector<double>(10, 1.0)), NumericalError);
    EXPECT_THROW(packlab::k_mle(std::vector<double>(10, 1.0)), NumericalError);
    // Two distinct values: only 2 non-empty bins, no shape to fit.
    std::vector<double> two(50, 0.5);
    two.insert(two.end(), 50, 1.5);
    EXPECT_THROW(packlab::nu_histogram(two, 30, 0.0), NumericalError);
    EXPECT_THROW(packlab::nu_histogram(two, 1, 2.0), UserError);  // a single bin
    EXPECT_THROW(packlab::nu_histogram(two, 30, -1.0), UserError);
    // Everything above nu_max: no non-empty bin.
    EXPECT_THROW(packlab::nu_histogram(gamma_samples(5, 1, 1000, 7), 30, 1e-6), NumericalError);
}

TEST(KGamma, DensityIsTheGammaDensityOfMeanOne) {
    // f(nu; k) = k^k / Gamma(k) nu^(k-1) exp(-k nu) = GSL's gamma pdf with shape k, scale 1/k.
    for (double k : {0.7, 1.0, 5.0, 12.0, 80.0})
        for (double nu : {0.05, 0.5, 1.0, 1.7, 3.0})
            EXPECT_NEAR(packlab::k_gamma_density(nu, k), gsl_ran_gamma_pdf(nu, k, 1.0 / k),
                        1e-11 * std::max(1.0, gsl_ran_gamma_pdf(nu, k, 1.0 / k)));
}

// ---------------------------------------------------------------------------------------------
// Through the plugin loader.

TEST(VoronoiPlugin, LoadsAndReportsTheDocumentedResult) {
    const Frame f = rsa_frame(2000, 0.3, 41);
    const Result r = make()->compute(f);
    EXPECT_EQ(r.metric, "voronoi");
    for (const char* name : {"k", "r2", "k_moments", "k_mle", "volume_sum_error", "nonpositive_free_cells",
                             "mean_volume", "mean_free_volume"})
        EXPECT_NE(r.scalar(name), nullptr) << name;
    // Invariants: the cells tile the box; mean cell = L^3 / N; mean free volume = mean cell - 1.325
    // V_sphere when no cell is left out (RSA at phi = 0.3: every cell is far above 1.325 V_sphere).
    EXPECT_LT(scalar(r, "volume_sum_error").value, 1e-9);
    EXPECT_EQ(scalar(r, "nonpositive_free_cells").value, 0.0);
    const double v_cell = std::pow(f.box_edge, 3) / 2000.0;
    const double v_sphere = 4.0 / 3.0 * std::numbers::pi * std::pow(f.radius[0], 3);
    EXPECT_NEAR(scalar(r, "mean_volume").value / v_cell, 1.0, 1e-9);
    EXPECT_NEAR(scalar(r, "mean_free_volume").value / (v_cell - 1.325 * v_sphere), 1.0, 1e-9);
    EXPECT_EQ(scalar(r, "mean_volume").unit, "m^3");
    // The three k estimates of one packing agree within a few errors, and R^2 is sensible.
    const double k = scalar(r, "k_mle").value, err = scalar(r, "k_mle").error;
    EXPECT_GT(k, 1.0);
    EXPECT_GT(err, 0.0);
    EXPECT_NEAR(scalar(r, "k").value, k, 5 * (err + scalar(r, "k").error));
    EXPECT_NEAR(scalar(r, "k_moments").value, k, 5 * (err + scalar(r, "k_moments").error));
    EXPECT_GT(scalar(r, "r2").value, 0.9);
    // Series and fit.
    const ResultSeries& vol = series(r, "volumes");
    EXPECT_EQ(vol.columns, (std::vector<std::string>{"id", "volume_m3", "free_volume_m3", "nu"}));
    ASSERT_EQ(vol.rows.size(), f.size());
    double nu_sum = 0.0;
    for (const auto& row : vol.rows) nu_sum += row[3];
    EXPECT_NEAR(nu_sum / static_cast<double>(f.size()), 1.0, 1e-12);  // nu = V_f / mean(V_f)
    const ResultSeries& hist = series(r, "histogram");
    EXPECT_EQ(hist.columns, (std::vector<std::string>{"nu_center", "density", "count"}));
    EXPECT_EQ(hist.rows.size(), 30u);
    ASSERT_EQ(r.fits.size(), 1u);
    EXPECT_EQ(r.fits[0].name, "k_gamma");
    EXPECT_EQ(r.fits[0].series, "histogram");
    EXPECT_EQ(r.fits[0].curve.size(), 30u);
    EXPECT_DOUBLE_EQ(r.fits[0].parameters[0], scalar(r, "k").value);
    // Deterministic: the same frame gives the same bits.
    const Result again = make()->compute(f);
    EXPECT_EQ(scalar(again, "k").value, scalar(r, "k").value);
    EXPECT_EQ(scalar(again, "volume_sum_error").value, scalar(r, "volume_sum_error").value);
}

TEST(VoronoiPlugin, ParametersAreValidated) {
    toml::table bins{{"bins", 50}, {"nu_max", 3.0}, {"tessellation", "radical"}};
    const Frame f = rsa_frame(1000, 0.3, 42);
    const Result r = make(bins)->compute(f);
    EXPECT_EQ(series(r, "histogram").rows.size(), 50u);
    EXPECT_NEAR(series(r, "histogram").rows.back()[0], 3.0 - 3.0 / 100, 1e-12);  // last bin centre
    EXPECT_THROW(make(toml::table{{"bins", 2}}), UserError);
    EXPECT_THROW(make(toml::table{{"tessellation", "delaunay"}}), UserError);
    EXPECT_THROW(make(toml::table{{"nu_max", -1.0}}), UserError);
}

TEST(VoronoiPlugin, LatticeIsAClearNumericalError) {
    // Every FCC cell is L^3/N, so every free volume is equal and k is infinite: compute() refuses
    // with the reason (and the tiling check), rather than returning an infinite or NaN k.
    const Frame f = lattice_frame(4, fcc_basis, 0.01, 1e-4);
    try {
        make()->compute(f);
        FAIL() << "expected NumericalError";
    } catch (const NumericalError& e) {
        EXPECT_NE(std::string(e.what()).find("same free volume"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("undefined"), std::string::npos) << e.what();
    }
}

TEST(VoronoiPlugin, NonpositiveFreeCellsAreCountedNotDropped) {
    // Overlapping (Poisson) spheres of radius 0.8 of the mean cell's equivalent radius: many cells are
    // smaller than 1.325 V_sphere. The count must equal the one computed from the raw volumes, the
    // histogram must hold only the other cells, and a warning must say so.
    const double edge = 0.02;
    const std::size_t n = 2000;
    const double r_cell = std::cbrt(3.0 * std::pow(edge, 3) / (4.0 * std::numbers::pi * n));
    const Frame f = poisson_frame(n, edge, 0.8 * r_cell, 0.8 * r_cell, 43);
    const auto v = cell_volumes(f, Tessellation::voronoi);
    std::size_t expected = 0;
    for (std::size_t i = 0; i < n; ++i)
        if (v[i] - 1.325 * 4.0 / 3.0 * std::numbers::pi * std::pow(f.radius[i], 3) <= 0) ++expected;
    ASSERT_GT(expected, 10u);
    ASSERT_LT(expected, n / 2);
    const Result r = make()->compute(f);
    EXPECT_EQ(scalar(r, "nonpositive_free_cells").value, static_cast<double>(expected));
    EXPECT_FALSE(r.warnings.empty());
    double counted = 0.0;
    for (const auto& row : series(r, "histogram").rows) counted += row[2];
    EXPECT_LE(counted, static_cast<double>(n - expected));
    EXPECT_GE(counted, 0.99 * static_cast<double>(n - expected));  // all but the 0.1 % above nu_max
    std::size_t marked = 0;
    for (const auto& row : series(r, "volumes").rows)
        if (row[3] <= 0) ++marked;
    EXPECT_EQ(marked, expected);
}
