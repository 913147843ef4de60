// The coordination metric against exact contact numbers (lattices, a dilute gas) and overlaps.
#include <gtest/gtest.h>

#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "../../plugins/metrics/coordination/coordination.hpp"
#include "packlab/box.hpp"
#include "packlab/coordination.hpp"
#include "packlab/error.hpp"
#include "packlab/metric.hpp"
#include "packlab/placement.hpp"
#include "packlab/plugin_loader.hpp"
#include "packlab/random.hpp"
#include "packlab/registry.hpp"
#include "../common/plugin_registry.hpp"

using namespace packlab;

namespace {

Registry& registry() {
    static Registry r = test::load_plugins({"coordination"});
    return r;
}

// The metric as the plugin builds it, from a hand-made ParamSet (the constructor's checks, not the
// schema's, stand between it and bad values).
std::unique_ptr<Metric> make(std::int64_t species, double tolerance_ds) {
    ParamSet p;
    p.set("species", species, true);
    p.set("tolerance", tolerance_ds, true);
    return registry().make_metric("coordination", p);
}

void add(Frame& f, double x, double y, double z, double r, int species = 0) {
    f.x.push_back(x);
    f.y.push_back(y);
    f.z.push_back(z);
    f.radius.push_back(r);
    f.species.push_back(species);
    f.id.push_back(static_cast<std::int64_t>(f.x.size()));
}

// Mean radius of species 0, as frame_from_packing defines r_S.
void set_reference_radius(Frame& f) {
    double sum = 0;
    int n = 0;
    for (std::size_t i = 0; i < f.size(); ++i)
        if (f.species[i] == 0) {
            sum += f.radius[i];
            ++n;
        }
    f.reference_radius = sum / n;
}

using Basis = std::vector<std::array<double, 3>>;
const Basis simple_cubic{{0, 0, 0}};
const Basis body_centred{{0, 0, 0}, {0.5, 0.5, 0.5}};
const Basis face_centred{{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};

// n^3 cubic cells of edge a, spheres of radius r, the whole lattice shifted by `shift` and wrapped.
Frame lattice(const Basis& basis, int n, double a, double r, std::array<double, 3> shift = {0, 0, 0}) {
    Frame f;
    f.box_edge = n * a;
    const PeriodicBox box(f.box_edge);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                for (const auto& b : basis)
                    add(f, box.wrap((i + b[0]) * a + shift[0]), box.wrap((j + b[1]) * a + shift[1]),
                        box.wrap((k + b[2]) * a + shift[2]), r);
    set_reference_radius(f);
    return f;
}

double value(const Result& r, const std::string& name) {
    const ResultScalar* s = r.scalar(name);
    if (!s) throw std::runtime_error("no scalar " + name);
    return s->value;
}

const ResultSeries& distribution(const Result& r) {
    for (const auto& s : r.series)
        if (s.name == "distribution") return s;
    throw std::runtime_error("no distribution series");
}

// Every particle has z contacts: cn = z exactly with error 0, the distribution one spike at z.
void expect_all(const Result& r, std::int64_t particles, int z) {
    EXPECT_EQ(value(r, "particles"), particles);
    EXPECT_EQ(value(r, "cn"), z);
    EXPECT_EQ(r.scalar("cn")->error, 0.0);
    EXPECT_EQ(value(r, "contacts"), particles * z / 2);
    const auto& rows = distribution(r).rows;
    ASSERT_EQ(rows.size(), static_cast<std::size_t>(z + 1));
    for (const auto& row : rows) {
        EXPECT_EQ(row[1], row[0] == z ? particles : 0) << "z = " << row[0];
        EXPECT_EQ(row[2], row[0] == z ? 1.0 : 0.0) << "z = " << row[0];
    }
    EXPECT_EQ(value(r, "isolated"), z == 0 ? particles : 0);
    EXPECT_EQ(value(r, "rattlers"), z < 4 ? particles : 0);
}

}  // namespace

// FCC with lattice constant a = 2 sqrt(2) r: the 12 nearest neighbours at a / sqrt(2) = 2r touch
// exactly, the next shell is at a = 2.83 r. With a tolerance of 1e-9 d_S (far above rounding,
// ~1e-16) every sphere has CN 12. Shrunk by a relative 1e-9 the spheres leave gaps of
// 2r * 1e-9 = 1e-9 d_S: tolerance 0 then finds no contact, 1.5e-9 d_S all 12, and 0.5e-9 d_S none
// (the tolerance is in d_S, not r_S: read as r_S, 1.5e-9 would miss the gap of 2e-9 r_S).
TEST(Coordination, FaceCentredCubicTouchingHasTwelve) {
    const double r = 1e-3;  // SI metres, as a Frame carries
    const double a = 2.0 * std::sqrt(2.0) * r;
    const Frame f = lattice(face_centred, 4, a, r);
    const Result touching = make(0, 1e-9)->compute(f);
    expect_all(touching, 256, 12);
    EXPECT_LT(value(touching, "max_overlap"), 1e-12);   // rounding only
    EXPECT_TRUE(touching.warnings.empty());

    const Frame shrunk = lattice(face_centred, 4, a, r * (1 - 1e-9));
    expect_all(make(0, 0.0)->compute(shrunk), 256, 0);
    expect_all(make(0, 1.5e-9)->compute(shrunk), 256, 12);
    expect_all(make(0, 0.5e-9)->compute(shrunk), 256, 0);
    EXPECT_EQ(value(make(0, 0.0)->compute(shrunk), "max_overlap"), 0.0);
}

// Contacts are a property of the periodic packing, not of where the box cuts it: the FCC lattice
// translated by an arbitrary vector (and wrapped) still has CN 12 everywhere.
TEST(Coordination, TranslationAcrossThePeriodicBoundary) {
    const double r = 0.5;
    const double a = 2.0 * std::sqrt(2.0) * r;
    expect_all(make(0, 1e-9)->compute(lattice(face_centred, 4, a, r, {0.37 * a, -1.91 * a, 3.3 * a})), 256, 12);
}

// Simple cubic at touching (a = 2r): the 6 face neighbours touch, the 12 edge neighbours are at
// 2 sqrt(2) r. Six contacts: every sphere is stable-looking (>= 4), no rattler.
TEST(Coordination, SimpleCubicTouchingHasSix) {
    const double r = 0.7;
    expect_all(make(0, 1e-9)->compute(lattice(simple_cubic, 5, 2 * r, r)), 125, 6);
    expect_all(make(0, 0.0)->compute(lattice(simple_cubic, 5, 2 * r, r * (1 - 1e-9))), 125, 0);
}

// BCC at touching: the 8 neighbours at a sqrt(3)/2 = 2r (a = 4r/sqrt(3)); the next 6 are at
// a = 2.31 r.
TEST(Coordination, BodyCentredCubicTouchingHasEight) {
    const double r = 1.0;
    const double a = 4.0 * r / std::sqrt(3.0);
    expect_all(make(0, 1e-9)->compute(lattice(body_centred, 4, a, r)), 128, 8);
    expect_all(make(0, 0.0)->compute(lattice(body_centred, 4, a, r * (1 - 1e-9))), 128, 0);
}

// A dilute random gas placed by random sequential addition (which rejects every overlap) at
// volume fraction 0.05: with tolerance 0 no pair is in contact, every particle is isolated.
TEST(Coordination, DiluteRandomGasHasNone) {
    const std::int64_t n = 500;
    const double L = std::cbrt(n * 4.0 / 3.0 * M_PI / 0.05);  // r = 1
    State s;
    const PeriodicBox box(L);
    Random rng(42);
    place_random(s, box, {{0, n, 1.0, 1.0}}, rng);
    Frame f;
    f.box_edge = L;
    for (std::size_t i = 0; i < s.size(); ++i) add(f, s.x[i], s.y[i], s.z[i], s.radius[i], s.species[i]);
    set_reference_radius(f);
    const Result r = make(0, 0.0)->compute(f);
    expect_all(r, n, 0);
    EXPECT_EQ(value(r, "mean_overlap"), 0.0);
    EXPECT_EQ(value(r, "max_overlap"), 0.0);
}

// Two spheres of radius R whose centres are 2R - delta apart (through the periodic boundary):
// one contact, CN 1 each, overlap delta / (2 R) = delta / d_S, mean = max.
TEST(Coordination, TwoOverlappingSpheres) {
    const double R = 2.0, delta = 0.3, L = 20.0;
    Frame f;
    f.box_edge = L;
    add(f, 0.5, 3.0, 4.0, R);
    add(f, 0.5 - (2 * R - delta) + L, 3.0, 4.0, R);  // minimum image: 2R - delta away
    set_reference_radius(f);
    const Result r = make(0, 0.0)->compute(f);
    EXPECT_EQ(value(r, "contacts"), 1);
    EXPECT_EQ(value(r, "cn"), 1.0);
    EXPECT_EQ(r.scalar("cn")->error, 0.0);
    EXPECT_NEAR(value(r, "mean_overlap"), delta / (2 * R), 1e-12);
    EXPECT_NEAR(value(r, "max_overlap"), delta / (2 * R), 1e-12);
    EXPECT_EQ(r.scalar("max_overlap")->unit, "d_S");
    EXPECT_EQ(value(r, "rattlers"), 2);
    EXPECT_EQ(value(r, "isolated"), 0);
}

// A chain A - B - C of unit spheres with overlaps 0.1 (A-B) and 0.3 (B-C), A and C apart:
// contact numbers 1, 2, 1, so cn = 4/3 and the sample variance is ((1/3)^2 + (2/3)^2 + (1/3)^2)/2
// = 1/3, giving a standard error sqrt(1/3 / 3) = 1/3. Overlaps over d_S = 2: mean (0.05 + 0.15)/2 =
// 0.1, max 0.15. The distribution is z = 1: 2 (2/3), z = 2: 1 (1/3); all three are rattlers (< 4).
TEST(Coordination, ChainStatisticsAndStandardError) {
    Frame f;
    f.box_edge = 30.0;
    add(f, 5.0, 5.0, 5.0, 1.0);
    add(f, 6.9, 5.0, 5.0, 1.0);
    add(f, 8.6, 5.0, 5.0, 1.0);
    set_reference_radius(f);
    const Result r = make(0, 0.0)->compute(f);
    EXPECT_EQ(value(r, "contacts"), 2);
    EXPECT_NEAR(value(r, "cn"), 4.0 / 3.0, 1e-15);
    EXPECT_NEAR(r.scalar("cn")->error, 1.0 / 3.0, 1e-15);
    EXPECT_NEAR(value(r, "mean_overlap"), 0.1, 1e-12);
    EXPECT_NEAR(value(r, "max_overlap"), 0.15, 1e-12);
    const auto& rows = distribution(r).rows;
    ASSERT_EQ(rows.size(), 3u);
    EXPECT_EQ(rows[0][1], 0);
    EXPECT_EQ(rows[1][1], 2);
    EXPECT_NEAR(rows[1][2], 2.0 / 3.0, 1e-15);
    EXPECT_EQ(rows[2][1], 1);
    EXPECT_EQ(value(r, "rattlers"), 3);
    EXPECT_EQ(value(r, "isolated"), 0);
}

// Two species: species 1 (radius 1) on a simple-cubic lattice compressed so that face neighbours
// overlap by delta = 0.02 (a = 2 - delta); species 0 (radius 0.9) at the cube centres, overlapping
// its 8 species-1 corners (0.9 + 1 > a sqrt(3)/2 = 1.71) but not its own kind (a > 1.8). Only
// same-species pairs count: species 1 has CN 6 with overlap delta / d_S where d_S = 2 r_S = 1.8
// (r_S is species 0's radius); species 0 has none. Without the filter species 0's 8 cross
// contacts would appear.
TEST(Coordination, SpeciesFilterCountsOnlyThatSpecies) {
    const double delta = 0.02, a = 2.0 - delta;
    const int n = 4;
    Frame f;
    f.box_edge = n * a;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                add(f, i * a, j * a, k * a, 1.0, 1);
                add(f, (i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a, 0.9, 0);
            }
    set_reference_radius(f);
    ASSERT_NEAR(f.reference_radius, 0.9, 1e-12);
    const Result s1 = make(1, 0.0)->compute(f);
    expect_all(s1, 64, 6);
    EXPECT_NEAR(value(s1, "max_overlap"), delta / 1.8, 1e-12);
    EXPECT_NEAR(value(s1, "mean_overlap"), delta / 1.8, 1e-12);
    const Result s0 = make(0, 0.0)->compute(f);
    expect_all(s0, 64, 0);
    EXPECT_THROW(make(2, 0.0)->compute(f), UserError);  // no particle of species 2
}

// Bad parameters and frames give one clear UserError, never NaN.
TEST(Coordination, BadInputsAreErrors) {
    EXPECT_THROW(make(-1, 0.0), UserError);
    EXPECT_THROW(make(0, -1e-3), UserError);
    EXPECT_THROW(make(0, std::nan("")), UserError);
    EXPECT_THROW(make(std::int64_t{1} << 32, 0.0), UserError);
    Frame f = lattice(simple_cubic, 3, 2.0, 1.0);
    Frame bad = f;
    bad.reference_radius = 0;
    EXPECT_THROW(make(0, 0.0)->compute(bad), UserError);
    bad = f;
    bad.radius[4] = -1;
    EXPECT_THROW(make(0, 0.0)->compute(bad), UserError);
    bad = f;
    bad.z[2] = INFINITY;
    EXPECT_THROW(make(0, 0.0)->compute(bad), UserError);
    // A box so small that contacts reach past half of it: computed, with a warning.
    const Frame tiny = lattice(simple_cubic, 2, 2.0, 1.0);
    const Result r = make(0, 1e-9)->compute(tiny);
    EXPECT_EQ(r.warnings.size(), 1u);
}

// Through the real plugin loader: schema defaults and ranges, the results.json names, and the
// numbers of a brute-force count over all pairs written here (not the core's coordination(),
// which the plugin wraps: comparing the two could not catch a bug they share).
TEST(Coordination, PluginLoadsAndMatchesABruteForcePairCount) {
    const ComponentInfo* info = registry().find(ComponentKind::metric, "coordination");
    ASSERT_NE(info, nullptr);
    EXPECT_EQ(info->plugin_id, "packlab.coordination");
    EXPECT_EQ(info->plugin_version, "1.0.0");
    const ParamSet defaults = info->schema.validate(toml::table{}, "test", "[[metric]]");
    EXPECT_EQ(defaults.integer("species"), 0);
    EXPECT_EQ(defaults.real("tolerance"), 0.0);
    EXPECT_THROW(info->schema.validate(toml::parse("tolerance = -0.1"), "test", "[[metric]]"), UserError);
    EXPECT_THROW(info->schema.validate(toml::parse("species = -1"), "test", "[[metric]]"), UserError);

    // A random gas with overlaps allowed (uniform centres), polydisperse: a mixed distribution.
    Frame f;
    f.box_edge = 12.0;
    Random rng(9);
    for (int k = 0; k < 400; ++k)
        add(f, rng.uniform(0, 12), rng.uniform(0, 12), rng.uniform(0, 12), rng.uniform(0.6, 1.0), k % 5 == 0);
    set_reference_radius(f);
    const ParamSet params = info->schema.validate(toml::parse("tolerance = 0.05"), "test", "[[metric]]");
    const Result r = registry().make_metric("coordination", params)->compute(f);
    EXPECT_EQ(r.metric, "coordination");
    for (const char* name : {"cn", "mean_overlap", "max_overlap", "contacts", "particles", "rattlers", "isolated"}) {
        const ResultScalar* s = r.scalar(name);
        ASSERT_NE(s, nullptr) << name;
        EXPECT_FALSE(s->doc.empty()) << name;
        EXPECT_TRUE(std::isfinite(s->value) && std::isfinite(s->error)) << name;
    }
    EXPECT_EQ(r.scalar("cn")->unit, "1");
    EXPECT_EQ(r.scalar("mean_overlap")->unit, "d_S");

    // An independent reference: every pair of species-0 particles (O(N^2), minimum image, in the
    // frame's own units), in contact when d < r_i + r_j + tolerance with tolerance = 0.05 d_S =
    // 0.1 r_S; overlaps (r_i + r_j - d) / d_S of the pairs that really overlap.
    struct Brute {
        std::int64_t particles = 0, contacts = 0, overlapping = 0;
        double overlap_sum = 0, max_overlap = 0;
        std::vector<std::int64_t> z;
    } c;
    {
        const double L = f.box_edge, rs = f.reference_radius, tol = 0.05 * 2.0 * rs;
        std::vector<std::size_t> members;
        for (std::size_t i = 0; i < f.size(); ++i)
            if (f.species[i] == 0) members.push_back(i);
        c.particles = static_cast<std::int64_t>(members.size());
        c.z.assign(members.size(), 0);
        auto image = [L](double d) { return d - L * std::round(d / L); };
        for (std::size_t a = 0; a < members.size(); ++a)
            for (std::size_t b = a + 1; b < members.size(); ++b) {
                const std::size_t i = members[a], j = members[b];
                const double dx = image(f.x[i] - f.x[j]), dy = image(f.y[i] - f.y[j]), dz = image(f.z[i] - f.z[j]);
                const double d = std::sqrt(dx * dx + dy * dy + dz * dz), touch = f.radius[i] + f.radius[j];
                if (d >= touch + tol) continue;
                ++c.contacts;
                ++c.z[a];
                ++c.z[b];
                if (d < touch) {
                    ++c.overlapping;
                    c.overlap_sum += (touch - d) / (2.0 * rs);
                    c.max_overlap = std::max(c.max_overlap, (touch - d) / (2.0 * rs));
                }
            }
    }
    std::vector<std::int64_t> histogram;
    for (auto z : c.z) {
        if (static_cast<std::size_t>(z) >= histogram.size()) histogram.resize(static_cast<std::size_t>(z) + 1, 0);
        ++histogram[static_cast<std::size_t>(z)];
    }
    EXPECT_EQ(value(r, "particles"), c.particles);
    EXPECT_EQ(value(r, "particles"), 320);
    EXPECT_EQ(value(r, "contacts"), c.contacts);
    EXPECT_GT(c.contacts, 50);
    ASSERT_GT(c.overlapping, 0);
    EXPECT_NEAR(value(r, "cn"), 2.0 * static_cast<double>(c.contacts) / 320.0, 1e-12);
    EXPECT_NEAR(value(r, "mean_overlap"), c.overlap_sum / static_cast<double>(c.overlapping), 1e-12);
    EXPECT_NEAR(value(r, "max_overlap"), c.max_overlap, 1e-12);
    EXPECT_GT(r.scalar("cn")->error, 0.0);

    const auto& dist = distribution(r);
    ASSERT_EQ(dist.columns, (std::vector<std::string>{"z", "count", "fraction"}));
    ASSERT_EQ(dist.rows.size(), histogram.size());
    double total = 0, zsum = 0;
    std::int64_t rattlers = 0;
    for (const auto& row : dist.rows) {
        EXPECT_EQ(row[1], histogram[static_cast<std::size_t>(row[0])]);
        total += row[2];
        zsum += row[0] * row[1];
        if (row[0] < 4) rattlers += static_cast<std::int64_t>(row[1]);
    }
    EXPECT_NEAR(total, 1.0, 1e-12);
    EXPECT_NEAR(zsum / 320, value(r, "cn"), 1e-12);  // the distribution's mean is cn
    EXPECT_EQ(value(r, "rattlers"), rattlers);
    EXPECT_EQ(value(r, "isolated"), dist.rows[0][1]);
}
