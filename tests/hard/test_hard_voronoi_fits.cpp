// Hard cases of the tessellation and the fits (issue 7): cospherical lattices with centres on the
// box faces and corners, two centres 1e-12 r_S apart, and fits on degenerate data, which must be
// clear errors naming the metric and the reason, never a NaN.
#include <gtest/gtest.h>

#include <toml++/toml.h>

#include "../../plugins/metrics/voronoi/voronoi.hpp"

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
#include "../common/plugin_registry.hpp"

using namespace packlab;
using packlab::metrics::Tessellation;

namespace {

Registry& registry() {
    static Registry r = test::load_plugins({"voronoi", "pore_size"});
    return r;
}

// A metric through the loader with its schema's defaults plus `table`.
std::unique_ptr<Metric> make(const std::string& name, const toml::table& table = {}) {
    const ComponentInfo* info = registry().find(ComponentKind::metric, name);
    if (!info) throw std::runtime_error(name + " is not registered");
    return registry().make_metric(name, info->schema.validate(table, "test.toml", "[[metric]] " + name));
}

// Runs `metric` on `frame` expecting error E whose message contains every one of `needles`.
template <class E>
void expect_error(const Metric& metric, const Frame& frame, const std::vector<std::string>& needles) {
    try {
        const Result r = metric.compute(frame);
        ADD_FAILURE() << "no error; first scalar " << (r.scalars.empty() ? 0.0 : r.scalars[0].value);
    } catch (const E& e) {
        for (const auto& n : needles) EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what();
        std::printf("clear error: %s\n", e.what());
    }
}

// A cubic lattice (n^3 cells of edge a = L/n, the given basis) with a centre at the origin, given as
// a packing the way a file would hold it: the layer at x = 0 written as x = L (the far face), the
// y = 0 layer as y = 0 (the near face), so that corners are at (L, 0, z) and (L, 0, 0).
Packing lattice_packing(int n, const std::vector<std::array<double, 3>>& basis, double edge, double r) {
    Packing p;
    p.box_edge = edge;
    p.species_names = {"s"};
    const double a = edge / n;
    std::int64_t id = 0;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                for (const auto& b : basis) {
                    double x = (i + b[0]) * a;
                    if (x == 0.0) x = edge;
                    p.particles.push_back({++id, 0, x, (j + b[1]) * a, (k + b[2]) * a, r, 0.0});
                }
    return p;
}
const std::vector<std::array<double, 3>> sc{{0, 0, 0}};
const std::vector<std::array<double, 3>> fcc{{0, 0, 0}, {0, 0.5, 0.5}, {0.5, 0, 0.5}, {0.5, 0.5, 0}};

// Non-overlapping spheres of radius r_s by random sequential addition at volume fraction phi.
Frame rsa_frame(std::int64_t n, double r_s, double phi, std::uint64_t seed) {
    const double edge = std::cbrt(static_cast<double>(n) * 4.0 / 3.0 * std::numbers::pi * r_s * r_s * r_s / phi);
    State s;
    Random rng(seed);
    place_random(s, PeriodicBox(edge), {{0, n, r_s, 1.0}}, rng);
    Packing p;
    p.box_edge = edge;
    p.species_names = {"s"};
    for (std::size_t i = 0; i < s.size(); ++i) p.particles.push_back({s.id[i], 0, s.x[i], s.y[i], s.z[i], r_s, 0.0});
    return frame_from_packing(p);
}

double sum(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }

}  // namespace

// 7a. Simple cubic (8 cospherical points per cube) and FCC (6 per octahedron) with centres on the
// faces and corners: by symmetry every cell of a Bravais lattice is the same, so each is L^3/N
// exactly, for the Voronoi and the radical tessellation.
TEST(HardVoronoi, LatticesWithCentresOnFacesAndCornersHaveCellsOfExactlyLCubedOverN) {
    const double edge = 0.01;
    for (const auto& [name, basis, n] : {std::tuple{"sc", sc, 7}, std::tuple{"fcc", fcc, 5}}) {
        const Frame f = frame_from_packing(lattice_packing(n, basis, edge, 1e-4));
        for (double x : f.x) ASSERT_LT(x, edge);  // x = L wrapped to 0
        const double expected = std::pow(edge, 3) / static_cast<double>(f.size());
        for (Tessellation t : {Tessellation::voronoi, Tessellation::radical}) {
            const auto v = metrics::cell_volumes(f, t);
            for (std::size_t i = 0; i < v.size(); ++i) ASSERT_NEAR(v[i] / expected, 1.0, 1e-9) << name << " " << i;
            EXPECT_NEAR(sum(v) / std::pow(edge, 3), 1.0, 1e-12) << name;
        }
    }
}

// 7b. On a lattice every free volume is the same, so k = 1 / var(nu) is infinite: the metric must
// refuse with a NumericalError that names itself and the reason, not return Inf or NaN.
TEST(HardVoronoi, LatticeIsAClearNumericalErrorNamingTheMetric) {
    const auto metric = make("voronoi");
    for (const auto& [basis, n] : {std::pair{sc, 6}, std::pair{fcc, 4}})
        expect_error<NumericalError>(*metric, frame_from_packing(lattice_packing(n, basis, 0.01, 1e-4)),
                                     {"voronoi", "same free volume", "undefined"});
}

// 7c. Two centres 1e-12 r_S apart in a random packing. The exact predicates triangulate them; the
// split of their common region must not disturb anything else. Invariant: as the second centre
// approaches the first, the two cells together tend to the first one's cell without the second,
// and every other cell is that of the packing without the second (to ~1e-12 relative, the
// separation); all volumes are finite and positive and sum to L^3.
TEST(HardVoronoi, NearlyCoincidentCentresGiveFiniteCellsThatTile) {
    const double r_s = 1e-3;
    const Frame base = rsa_frame(500, r_s, 0.3, 31);
    Frame f = base;
    const std::size_t a = 17;
    f.x.push_back(base.x[a] + 1e-12 * r_s);
    f.y.push_back(base.y[a]);
    f.z.push_back(base.z[a]);
    f.radius.push_back(r_s);
    f.species.push_back(0);
    f.id.push_back(100000);
    const double box = std::pow(base.box_edge, 3), mean = box / static_cast<double>(base.size());
    for (Tessellation t : {Tessellation::voronoi, Tessellation::radical}) {
        const auto without = metrics::cell_volumes(base, t);
        const auto with = metrics::cell_volumes(f, t);
        ASSERT_EQ(with.size(), base.size() + 1);
        for (double v : with) {
            ASSERT_TRUE(std::isfinite(v));
            EXPECT_GE(v, 0.0);
        }
        EXPECT_NEAR(sum(with) / box, 1.0, 1e-9) << metrics::to_string(t);
        EXPECT_NEAR((with[a] + with.back()) / without[a], 1.0, 1e-9) << metrics::to_string(t);
        double worst = 0.0;
        for (std::size_t i = 0; i < base.size(); ++i)
            if (i != a) worst = std::max(worst, std::abs(with[i] - without[i]) / mean);
        EXPECT_LT(worst, 1e-9) << metrics::to_string(t);
    }
    // Through the plugin: everything it reports is finite and the cells tile the box.
    const Result r = make("voronoi")->compute(f);
    for (const auto& s : r.scalars) EXPECT_TRUE(std::isfinite(s.value) && std::isfinite(s.error)) << s.name;
    EXPECT_LT(r.scalar("volume_sum_error")->value, 1e-9);
    for (const auto& series : r.series)
        for (const auto& row : series.rows)
            for (double v : row) ASSERT_TRUE(std::isfinite(v)) << series.name;
}

// 8a. pore_size on heavily overlapping (Poisson) spheres at reduced density eta = 40: the pore
// fraction is exp(-eta) = 4e-18 (Torquato; METHOD.md s.4.1), so no sample point can be in the
// pore space and there is no distribution to fit.
TEST(HardFits, PoreSizeWithoutPoreSpaceIsAClearNumericalError) {
    const std::size_t n = 400;
    const double r = 1e-6, eta = 40.0;
    Frame f;
    f.box_edge = std::cbrt(static_cast<double>(n) * 4.0 / 3.0 * std::numbers::pi * r * r * r / eta);
    f.reference_radius = r;
    Random rng(41);
    for (std::size_t i = 0; i < n; ++i) {
        f.x.push_back(rng.uniform(0, f.box_edge));
        f.y.push_back(rng.uniform(0, f.box_edge));
        f.z.push_back(rng.uniform(0, f.box_edge));
        f.radius.push_back(r);
        f.species.push_back(0);
        f.id.push_back(static_cast<std::int64_t>(i) + 1);
    }
    expect_error<NumericalError>(*make("pore_size", toml::table{{"samples", 20000}}), f, {"pore_size", "pore space"});
}

// 8b. A histogram needs bins: one bin (or two) cannot show a shape, and the schema's minimum is 3;
// the refusal must name the metric and the key.
TEST(HardFits, TooFewHistogramBinsAreRefusedByName) {
    for (int bins : {1, 2}) {
        try {
            make("voronoi", toml::table{{"bins", bins}});
            ADD_FAILURE() << "bins = " << bins << " accepted";
        } catch (const UserError& e) {
            EXPECT_NE(std::string(e.what()).find("voronoi"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("bins"), std::string::npos) << e.what();
        }
    }
}

// 8c. Nearly identical cells: a lattice whose centres are moved at random by up to 1e-2 or 1e-6 of
// the spacing. With 1e-2 the free volumes spread by a few per cent (k ~ 1e3), and the smallest
// allowed histogram (3 bins on [0, nu_max], each ~0.35 wide) holds every nu ~ 1 in one bin, so no
// shape can be fitted; with 1e-6 the spread (k ~ 1e11) is beyond what the estimators resolve
// (maximum likelihood is bracketed in [1e-3, 1e8]) for any bins. Either way the answer must be a
// NumericalError naming voronoi and the reason, never a NaN or an infinite k.
TEST(HardFits, NearlyIdenticalCellsInOneBinAreAClearNumericalError) {
    for (double jitter : {1e-2, 1e-6}) {
        Packing p = lattice_packing(6, sc, 0.01, 1e-4);
        Random rng(43);
        const double a = 0.01 / 6;
        for (auto& q : p.particles) {
            q.x += jitter * a * rng.uniform(-1, 1);
            q.y += jitter * a * rng.uniform(-1, 1);
            q.z += jitter * a * rng.uniform(-1, 1);
        }
        const Frame f = frame_from_packing(p);
        if (jitter > 1e-3) {
            expect_error<NumericalError>(*make("voronoi", toml::table{{"bins", 3}}), f,
                                         {"voronoi", "only 1 of the 3 histogram bins", "needs at least 3"});
            continue;
        }
        for (int bins : {3, 30}) {
            SCOPED_TRACE(::testing::Message() << "jitter " << jitter << ", bins " << bins);
            expect_error<NumericalError>(*make("voronoi", toml::table{{"bins", bins}}), f,
                                         {"voronoi", "nearly identical", "k_mle"});
        }
    }
}
