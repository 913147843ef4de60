// core/render pipelines without a GL context: slab geometry, fit models, curves from results,
// results.json round trip, VEM history.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <set>
#include <unistd.h>

#include "packlab/error.hpp"
#include "packlab/render/chart.hpp"
#include "packlab/render/particle_values.hpp"
#include "packlab/render/results_reader.hpp"
#include "packlab/render/slice_view.hpp"
#include "packlab/render/style.hpp"
#include "packlab/render/vector_figure.hpp"
#include "packlab/render/study_charts.hpp"
#include "packlab/render/view3d.hpp"
#include "packlab/result_io.hpp"
#include "packlab/study.hpp"
#include "packlab/study_results.hpp"

namespace fs = std::filesystem;
using namespace packlab;
using namespace packlab::render;

namespace {

constexpr double um = 1e-6;

// L = 10 um, r = 0.5 um (d_S = 1 um). Slab z = 5 um, 3 d_S thick: members have |z - 5| < 1.5 + 0.5.
Frame hand_made() {
    Frame f;
    f.box_edge = 10 * um;
    f.reference_radius = 0.5 * um;
    auto add = [&](double x, double y, double z, int s = 0) {
        f.x.push_back(x * um), f.y.push_back(y * um), f.z.push_back(z * um);
        f.radius.push_back(0.5 * um);
        f.species.push_back(s);
        f.id.push_back(static_cast<std::int64_t>(f.id.size()));
    };
    add(5, 5, 5);          // 0: centre of the slab
    add(5, 2, 7.1);        // 1: just outside (|w| = 2.1 > 2)
    add(5, 8, 6.9);        // 2: cuts the slab (|w| = 1.9)
    add(0.2, 5, 5);        // 3: near u = 0: also drawn at u = 10.2
    add(9.9, 9.8, 4.5, 1); // 4: near a corner: four entries
    add(2, 2, 0.3);        // 5: far from the slab at z = 5
    f.species_names = {"S", "T"};
    return f;
}

std::multiset<std::size_t> indices(const std::vector<SlabParticle>& s) {
    std::multiset<std::size_t> out;
    for (const auto& p : s) out.insert(p.index);
    return out;
}

fs::path temp_dir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("packlab_render_test_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// The hints the pore_size and voronoi plugins give their headline series
// (plugins/metrics/pore_size/pore_size.cpp, plugins/metrics/voronoi/voronoi.cpp).
PlotHints pore_size_hints() {
    PlotHints h;
    h.x = "r_over_rS";
    h.y = {{"P", "", true, false, false, ""}};
    h.title = "Pore-size distribution";
    h.x_label = "r / r_S";
    h.y_label = "P(r_P > r)";
    h.headline = true;
    return h;
}

PlotHints voronoi_histogram_hints() {
    PlotHints h;
    h.x = "nu_center";
    h.y = {{"density", "", true, false, false, ""}};
    h.title = "Voronoi free volume";
    h.x_label = "nu = V_f / <V_f>";
    h.y_label = "P(nu)";
    h.headline = true;
    return h;
}

Result pore_size_result() {
    Result r;
    r.metric = "pore_size";
    r.scalars = {{"a", 0.4567, 0.012, "r_S", ""}, {"b", 1.234, 0.05, "r_S", ""}, {"samples", 1000, 0, "1", ""}};
    ResultSeries s;
    s.name = "exclusion_probability";
    s.columns = {"r_over_rS", "P", "P_error"};
    for (int k = 0; k <= 20; ++k) {
        const double x = 0.1 * k;
        s.rows.push_back({x, 1.0 - std::erf((x - 1.234) / (0.4567 * std::sqrt(2.0))), 0.01});
    }
    s.plot = pore_size_hints();
    r.series.push_back(s);
    ResultFit f;
    f.name = "erfc";
    f.series = "exclusion_probability";
    f.x_column = "r_over_rS";
    f.y_column = "P";
    f.model = "1 - erf((x - b) / (a sqrt 2))";
    f.parameter_names = {"a", "b"};
    f.parameters = {0.4567, 1.234};
    f.errors = {0.012, 0.05};
    f.r2 = 0.9987;
    for (const auto& row : s.rows) f.curve.push_back(row[1]);
    r.fits.push_back(f);
    r.warnings.push_back("a warning");
    return r;
}

Result voronoi_result() {
    Result r;
    r.metric = "voronoi";
    r.scalars = {{"k", 5.5, 0.2, "1", ""}};
    ResultSeries s;
    s.name = "histogram";
    s.columns = {"nu_center", "density", "count"};
    for (int k = 0; k < 10; ++k) s.rows.push_back({0.1 + 0.3 * k, 0.05 * k, double(k)});
    s.plot = voronoi_histogram_hints();
    r.series.push_back(s);
    ResultFit f;
    f.name = "k_gamma";
    f.series = "histogram";
    f.model = "k^k / Gamma(k) * nu^(k-1) * exp(-k * nu)";
    f.parameter_names = {"k"};
    f.parameters = {5.5};
    f.errors = {0.2};
    f.r2 = 0.95;
    r.fits.push_back(f);
    return r;
}

}  // namespace

TEST(SliceGeometry, SlabMembersAndPeriodicImages) {
    const Frame f = hand_made();
    SliceOptions o;  // z, at 0.5, 3 d_S
    const auto slab = particles_in_slab(f, o);
    const auto idx = indices(slab);
    EXPECT_EQ(slab.size(), 8u);
    EXPECT_EQ(idx.count(0), 1u);
    EXPECT_EQ(idx.count(1), 0u) << "a particle just outside the slab is absent";
    EXPECT_EQ(idx.count(2), 1u) << "a particle cutting the slab is drawn";
    EXPECT_EQ(idx.count(3), 2u) << "near an in-plane edge: the particle and its periodic image";
    EXPECT_EQ(idx.count(4), 4u) << "near a corner: four images";
    EXPECT_EQ(idx.count(5), 0u);
    std::set<double> us3;
    for (const auto& p : slab) {
        EXPECT_DOUBLE_EQ(p.radius, 0.5 * um);  // spheres: full radius
        if (p.index == 3) us3.insert(p.u);
        if (p.index == 0) {
            EXPECT_DOUBLE_EQ(p.u, 5 * um);
            EXPECT_DOUBLE_EQ(p.v, 5 * um);
            EXPECT_NEAR(p.w, 0.0, 1e-15);
        }
        if (p.index == 2) {
            EXPECT_NEAR(p.w, 1.9 * um, 1e-12);
        }
        // Every drawn disk reaches into the box face.
        EXPECT_GT(p.u + p.radius, 0.0);
        EXPECT_LT(p.u - p.radius, f.box_edge);
        EXPECT_GT(p.v + p.radius, 0.0);
        EXPECT_LT(p.v - p.radius, f.box_edge);
    }
    ASSERT_EQ(us3.size(), 2u);
    EXPECT_NEAR(*us3.begin(), 0.2 * um, 1e-15);
    EXPECT_NEAR(*us3.rbegin(), 10.2 * um, 1e-15);
}

TEST(SliceGeometry, DisksAreCrossSections) {
    const Frame f = hand_made();
    SliceOptions o;
    o.style = SliceOptions::Style::disks;
    const auto slab = particles_in_slab(f, o);
    EXPECT_EQ(slab.size(), 8u);
    for (const auto& p : slab) {
        if (p.index == 2) EXPECT_NEAR(p.radius, std::sqrt(0.25 - 0.16) * um, 1e-12);  // |w| - t/2 = 0.4 um
        else EXPECT_DOUBLE_EQ(p.radius, 0.5 * um);
    }
}

TEST(SliceGeometry, ThinSlabAxesAndPeriodicNormal) {
    const Frame f = hand_made();
    SliceOptions o;
    o.thickness = 0.2;  // |w| < 0.1 + 0.5 um
    EXPECT_EQ(indices(particles_in_slab(f, o)), (std::multiset<std::size_t>{0, 3, 3, 4, 4, 4, 4}));
    // Slab around z = 0.2 um: the periodic normal brings in z = 0.3 only (|w| = 0.1), and z = 9.9 would too.
    o.thickness = 1.0;
    o.at = 0.02;
    EXPECT_EQ(indices(particles_in_slab(f, o)), (std::multiset<std::size_t>{5}));
    Frame g = f;
    g.z[5] = 9.9 * um;  // w = 9.7 um - L = -0.3 um
    EXPECT_EQ(indices(particles_in_slab(g, o)), (std::multiset<std::size_t>{5}));
    // Normal x: u = y, v = z.
    o = SliceOptions{};
    o.axis = 0;
    o.at = 0.99;  // x = 9.9 um: particle 4 (and particle 3 at x = 0.2 across the periodic boundary)
    o.thickness = 1.0;
    const auto slab = particles_in_slab(f, o);
    EXPECT_EQ(indices(slab), (std::multiset<std::size_t>{3, 4, 4}));  // 4: u = y = 9.8 near the right edge
    for (const auto& p : slab)
        if (p.index == 3) {
            EXPECT_DOUBLE_EQ(p.u, 5 * um);
            EXPECT_DOUBLE_EQ(p.v, 5 * um);
        }
}

TEST(SliceGeometry, InvalidOptionsAreUserErrors) {
    const Frame f = hand_made();
    SliceOptions o;
    o.axis = 3;
    EXPECT_THROW(particles_in_slab(f, o), UserError);
    o = {};
    o.at = 1.5;
    EXPECT_THROW(particles_in_slab(f, o), UserError);
    o = {};
    o.thickness = 0;
    EXPECT_THROW(particles_in_slab(f, o), UserError);
    o = {};
    o.color_by = "voronoi_volume";
    o.values = {1, 2};
    EXPECT_THROW(particles_in_slab(f, o), UserError);
    o.values.assign(f.size(), 1.0);
    o.colormap = "rainbowish";
    EXPECT_THROW(particles_in_slab(f, o), UserError);
    o.colormap = "plasma";
    EXPECT_NO_THROW(particles_in_slab(f, o));
}

TEST(SliceGeometry, RectFramesTheBoxFaceAtTheAspect) {
    const Frame f = hand_made();
    SliceOptions o;
    for (double aspect : {1.0, 2.0, 0.5}) {
        const SliceRect r = slice_rect(f, o, aspect);
        EXPECT_LT(r.u_min, 0.0);
        EXPECT_GT(r.u_max, f.box_edge);
        EXPECT_LT(r.v_min, 0.0);
        EXPECT_GT(r.v_max, f.box_edge);
        EXPECT_NEAR((r.u_max - r.u_min) / (r.v_max - r.v_min), aspect, 1e-12);
    }
}

TEST(Style, LengthsColoursAndMaps) {
    EXPECT_EQ(format_length(2.5e-6), "2.5 um");
    EXPECT_EQ(format_length(1.2e-3), "1.2 mm");
    EXPECT_EQ(format_length(3.0), "3 m");
    EXPECT_EQ(format_length(5e-9), "5 nm");
    EXPECT_NE(palette_color(0), palette_color(1));
    EXPECT_EQ(palette_color(0), palette_color(10));
    for (const auto& m : colormap_names()) {
        const Rgb a = colormap_color(m, 0.0), b = colormap_color(m, 1.0);
        EXPECT_NE(a, b) << m;
        EXPECT_EQ(colormap_color(m, -3.0), a);
    }
    EXPECT_THROW(colormap_color("nope", 0.5), UserError);
}

TEST(Fits, EvaluateMatchesTheFormulas) {
    ResultFit e;
    e.name = "erfc";
    e.parameter_names = {"a", "b"};
    e.parameters = {0.3, 1.7};
    const std::vector<double> x = {0.0, 0.5, 1.7, 2.5, 4.0};
    const auto y = evaluate_fit(e, x);
    ASSERT_EQ(y.size(), x.size());
    for (std::size_t i = 0; i < x.size(); ++i)
        EXPECT_NEAR(y[i], 1.0 - std::erf((x[i] - 1.7) / (0.3 * std::sqrt(2.0))), 1e-14);
    EXPECT_NEAR(y[2], 1.0, 1e-15);

    ResultFit k;
    k.name = "k_gamma";
    k.parameter_names = {"k"};
    k.parameters = {4.5};
    const auto p = evaluate_fit(k, {-1.0, 0.0, 0.3, 1.0, 2.2});
    ASSERT_EQ(p.size(), 5u);
    EXPECT_EQ(p[0], 0.0);
    EXPECT_EQ(p[1], 0.0);
    for (double v : {0.3, 1.0, 2.2}) {
        const double direct = std::pow(4.5, 4.5) / std::tgamma(4.5) * std::pow(v, 3.5) * std::exp(-4.5 * v);
        const std::size_t i = v == 0.3 ? 2 : v == 1.0 ? 3 : 4;
        EXPECT_NEAR(p[i], direct, 1e-12 * direct);
    }
    // Recognised from the model text alone; unknown models give nothing.
    ResultFit m;
    m.name = "mine";
    m.model = "1 - erf((x - b) / (a sqrt 2))";
    m.parameter_names = {"a", "b"};
    m.parameters = {0.3, 1.7};
    EXPECT_EQ(evaluate_fit(m, x), y);
    m.model = "a exp(-x / b)";
    EXPECT_TRUE(evaluate_fit(m, x).empty());
    ResultFit missing;
    missing.name = "erfc";
    EXPECT_TRUE(evaluate_fit(missing, x).empty());
}

TEST(Curves, SeriesDataAndFitsWithParametersInTheLegend) {
    const Result r = pore_size_result();
    const auto curves = curves_for_series(r, "exclusion_probability", "VEM run", 2);
    ASSERT_EQ(curves.size(), 2u);
    EXPECT_EQ(curves[0].label, "VEM run");
    EXPECT_TRUE(curves[0].points);
    EXPECT_FALSE(curves[0].line);
    EXPECT_EQ(curves[0].x.size(), 21u);
    EXPECT_DOUBLE_EQ(curves[0].x[3], 0.3);
    EXPECT_DOUBLE_EQ(curves[0].y[3], r.series[0].rows[3][1]);
    const Curve& fit = curves[1];
    EXPECT_TRUE(fit.line);
    EXPECT_FALSE(fit.points);
    EXPECT_EQ(fit.color, 2);
    EXPECT_EQ(curves[0].color, 2);
    EXPECT_NE(fit.label.find("erfc"), std::string::npos) << fit.label;
    EXPECT_NE(fit.label.find("a = 0.4567 +- 0.012"), std::string::npos) << fit.label;
    EXPECT_NE(fit.label.find("b = 1.234 +- 0.05"), std::string::npos) << fit.label;
    EXPECT_NE(fit.label.find("R^2 = 0.9987"), std::string::npos) << fit.label;
    ASSERT_EQ(fit.x.size(), 200u);
    EXPECT_DOUBLE_EQ(fit.x.front(), 0.0);
    EXPECT_DOUBLE_EQ(fit.x.back(), 2.0);
    for (std::size_t i = 0; i < fit.x.size(); ++i)
        EXPECT_NEAR(fit.y[i], 1.0 - std::erf((fit.x[i] - 1.234) / (0.4567 * std::sqrt(2.0))), 1e-12);

    const ChartOptions o = chart_options_for_series(r, "exclusion_probability");
    EXPECT_EQ(o.x_label, "r / r_S");
    EXPECT_EQ(o.y_label, "P(r_P > r)");
    EXPECT_THROW(curves_for_series(r, "nope", ""), UserError);

    // Default label: the metric. Unknown fit model: the stored curve when it matches the rows.
    Result u = r;
    u.fits[0].name = "custom";
    u.fits[0].model = "something else";
    const auto cu = curves_for_series(u, "exclusion_probability");
    ASSERT_EQ(cu.size(), 2u);
    EXPECT_EQ(cu[0].label, "pore_size");
    EXPECT_EQ(cu[1].y, u.fits[0].curve);
    u.fits[0].curve.clear();
    EXPECT_EQ(curves_for_series(u, "exclusion_probability").size(), 1u) << "unknown model, no curve: data only";
}

TEST(Curves, KGammaAndGenericSeries) {
    const auto curves = curves_for_series(voronoi_result(), "histogram", "ref");
    ASSERT_EQ(curves.size(), 2u);
    EXPECT_EQ(curves[0].y[2], 0.1);
    EXPECT_NE(curves[1].label.find("k = 5.5 +- 0.2"), std::string::npos) << curves[1].label;

    Result g;
    g.metric = "mine";
    g.series.push_back({"s", {"t", "a", "a_error", "b"}, {{0, 1, 0.1, 2}, {1, 3, 0.1, 4}}, ""});
    const auto gc = curves_for_series(g, "s", "run");
    ASSERT_EQ(gc.size(), 2u);
    EXPECT_EQ(gc[0].label, "run a");
    EXPECT_EQ(gc[1].y, (std::vector<double>{2, 4}));
    EXPECT_EQ(chart_options_for_series(g, "s").x_label, "t");
}

// A y column with COLUMN_sd beside it (a study's seed-averaged series) gets error bars from it,
// in known and generic series alike; the _sd column is no curve of its own, and fits get none.
TEST(Curves, SdColumnsBecomeErrorBarsOfTheirColumn) {
    Result r = pore_size_result();
    r.series[0].columns.push_back("P_sd");
    for (std::size_t k = 0; k < r.series[0].rows.size(); ++k) r.series[0].rows[k].push_back(0.001 * double(k));
    const auto curves = curves_for_series(r, "exclusion_probability", "mean");
    ASSERT_EQ(curves.size(), 2u);
    ASSERT_EQ(curves[0].y_error.size(), 21u);
    EXPECT_DOUBLE_EQ(curves[0].y_error[7], 0.007);
    EXPECT_TRUE(curves[1].y_error.empty()) << "the fit line has no bars";

    Result g;
    g.metric = "mine";
    g.series.push_back({"s", {"t", "a", "a_sd", "b"}, {{0, 1, 0.1, 2}, {1, 3, 0.2, 4}}, ""});
    const auto gc = curves_for_series(g, "s", "run");
    ASSERT_EQ(gc.size(), 2u) << "a_sd is not a curve";
    EXPECT_EQ(gc[0].y_error, (std::vector<double>{0.1, 0.2}));
    EXPECT_TRUE(gc[1].y_error.empty());
}

// The series that stands for a metric (run report, GUI Compare): the one its hints mark as the
// headline, wherever it is; without a mark the first (the voronoi metric's per-particle volumes
// come first, its histogram is the headline).
TEST(Curves, HeadlineSeriesIsTheMarkedOneElseTheFirst) {
    Result r;
    r.metric = "voronoi";
    r.series.push_back({"volumes", {"id", "nu"}, {{1, 0.5}}, "", {}});
    r.series.push_back({"histogram", {"nu_center", "density"}, {{0.5, 1.0}}, "", {}});
    EXPECT_EQ(headline_series(r), "volumes");
    r.series[1].plot.headline = true;
    EXPECT_EQ(headline_series(r), "histogram");
    EXPECT_EQ(headline_series(Result{}), "");
}

TEST(Results, RoundTripThroughWriteResults) {
    const fs::path dir = temp_dir("roundtrip");
    Result d;  // a metric whose name is a prefix of another's: its CSVs must not mix
    d.metric = "density";
    d.scalars = {{"rho", 2.5, 0.0, "1", ""}};
    d.series.push_back({"x", {"q", "w"}, {{1, 2}}, ""});
    Result df;
    df.metric = "density_fluctuation";
    df.scalars = {{"I_df", 0.12, 0.01, "1", ""}};
    df.series.push_back({"fluctuations", {"n_c", "spacing_over_dS", "sigma_over_E", "poisson_sigma_over_E"},
                         {{2, 0.5, 0.3, 0.2}, {4, 0.25, 0.6, 0.4}}, "per grid"});
    PlotHints& h = df.series[0].plot;  // every hint field, to come back as it went
    h.x = "spacing_over_dS";
    h.y = {{"sigma_over_E", "", true, true, false, "n_c"}, {"poisson_sigma_over_E", "Poisson", false, true, true, ""}};
    h.log_x = h.log_y = true;
    h.title = "Density fluctuations";
    h.x_label = "grid spacing / d_S";
    h.y_label = "sigma / E";
    h.y2_label = "Poisson";
    h.headline = true;
    const std::vector<Result> in = {pore_size_result(), voronoi_result(), d, df};
    write_results(dir.string(), in, "{\"scene\": \"quick.toml\"}");

    const auto out = read_results((dir / "results.json").string());
    ASSERT_EQ(out.size(), in.size());
    for (std::size_t m = 0; m < in.size(); ++m) {
        SCOPED_TRACE(in[m].metric);
        EXPECT_EQ(out[m].metric, in[m].metric);
        ASSERT_EQ(out[m].scalars.size(), in[m].scalars.size());
        for (std::size_t s = 0; s < in[m].scalars.size(); ++s) {
            EXPECT_EQ(out[m].scalars[s].name, in[m].scalars[s].name);
            EXPECT_DOUBLE_EQ(out[m].scalars[s].value, in[m].scalars[s].value);
            EXPECT_DOUBLE_EQ(out[m].scalars[s].error, in[m].scalars[s].error);
            EXPECT_EQ(out[m].scalars[s].unit, in[m].scalars[s].unit);
        }
        ASSERT_EQ(out[m].series.size(), in[m].series.size());
        for (std::size_t s = 0; s < in[m].series.size(); ++s) {
            EXPECT_EQ(out[m].series[s].name, in[m].series[s].name);
            EXPECT_EQ(out[m].series[s].columns, in[m].series[s].columns);
            ASSERT_EQ(out[m].series[s].rows.size(), in[m].series[s].rows.size());
            for (std::size_t k = 0; k < in[m].series[s].rows.size(); ++k)
                for (std::size_t c = 0; c < in[m].series[s].columns.size(); ++c)
                    EXPECT_DOUBLE_EQ(out[m].series[s].rows[k][c], in[m].series[s].rows[k][c]);
            EXPECT_EQ(out[m].series[s].doc, in[m].series[s].doc);
            const PlotHints &ho = out[m].series[s].plot, &hi = in[m].series[s].plot;
            EXPECT_EQ(ho.x, hi.x);
            ASSERT_EQ(ho.y.size(), hi.y.size());
            for (std::size_t k = 0; k < hi.y.size(); ++k) {
                EXPECT_EQ(ho.y[k].column, hi.y[k].column);
                EXPECT_EQ(ho.y[k].label, hi.y[k].label);
                EXPECT_EQ(ho.y[k].points, hi.y[k].points);
                EXPECT_EQ(ho.y[k].line, hi.y[k].line);
                EXPECT_EQ(ho.y[k].right_axis, hi.y[k].right_axis);
                EXPECT_EQ(ho.y[k].error, hi.y[k].error);
            }
            EXPECT_EQ(ho.log_x, hi.log_x);
            EXPECT_EQ(ho.log_y, hi.log_y);
            EXPECT_EQ(ho.title, hi.title);
            EXPECT_EQ(ho.x_label, hi.x_label);
            EXPECT_EQ(ho.y_label, hi.y_label);
            EXPECT_EQ(ho.y2_label, hi.y2_label);
            EXPECT_EQ(ho.headline, hi.headline);
        }
        ASSERT_EQ(out[m].fits.size(), in[m].fits.size());
        for (std::size_t k = 0; k < in[m].fits.size(); ++k) {
            const auto &a = out[m].fits[k], &b = in[m].fits[k];
            EXPECT_EQ(a.name, b.name);
            EXPECT_EQ(a.model, b.model);
            EXPECT_EQ(a.series, b.series);
            EXPECT_EQ(a.parameter_names, b.parameter_names);
            EXPECT_EQ(a.parameters, b.parameters);
            EXPECT_EQ(a.errors, b.errors);
            EXPECT_DOUBLE_EQ(a.r2, b.r2);
            EXPECT_EQ(a.curve.size(), out[m].series[0].rows.size()) << "curve recomputed on the series' x";
        }
        EXPECT_EQ(out[m].warnings, in[m].warnings);
    }
    EXPECT_EQ(out[0].fits[0].x_column, "r_over_rS");
    EXPECT_EQ(out[0].fits[0].y_column, "P");
    for (std::size_t k = 0; k < out[0].fits[0].curve.size(); ++k)
        EXPECT_NEAR(out[0].fits[0].curve[k], in[0].fits[0].curve[k], 1e-12);
    EXPECT_EQ(read_provenance((dir / "results.json").string()), "{\"scene\":\"quick.toml\"}");
    // The curves of a read result carry the fit.
    EXPECT_EQ(curves_for_series(out[0], "exclusion_probability", "run").size(), 2u);
    fs::remove_all(dir);
}

TEST(Results, MissingOrCorruptFilesAreUserErrorsNamingTheFile) {
    const fs::path dir = temp_dir("corrupt");
    const std::string json = (dir / "results.json").string();
    try {
        read_results(json);
        FAIL() << "no error for a missing file";
    } catch (const UserError& e) {
        EXPECT_NE(std::string(e.what()).find(json), std::string::npos) << e.what();
    }
    std::ofstream(json) << "{\"pore_size\": {\"a\": {\"value\": 1, ";
    try {
        read_results(json);
        FAIL() << "no error for corrupt JSON";
    } catch (const UserError& e) {
        EXPECT_NE(std::string(e.what()).find(json), std::string::npos) << e.what();
    }
    std::ofstream(json, std::ios::trunc) << "{\"pore_size\": {\"a\": {\"value\": 1, \"error\": 0, \"unit\": \"r_S\"}}}";
    const std::string csv = (dir / "pore_size_exclusion_probability.csv").string();
    std::ofstream(csv) << "r_over_rS,P\n0,1\n0.5,oops\n";
    try {
        read_results(json);
        FAIL() << "no error for a corrupt CSV";
    } catch (const UserError& e) {
        EXPECT_NE(std::string(e.what()).find(csv + ":3"), std::string::npos) << e.what();
    }
    std::ofstream(csv, std::ios::trunc) << "r_over_rS,P\n0,1\n0.5,0.7\n";
    const auto r = read_results(json);
    ASSERT_EQ(r.size(), 1u);
    ASSERT_EQ(r[0].series.size(), 1u);
    EXPECT_EQ(r[0].series[0].rows.size(), 2u);
    std::ofstream(json, std::ios::trunc) << "[1, 2]";
    EXPECT_THROW(read_results(json), UserError);
    fs::remove_all(dir);
}

TEST(History, VemHistoryAsAResult) {
    const fs::path dir = temp_dir("history");
    const std::string path = (dir / "history.csv").string();
    std::ofstream(path) << "stage,index,void_radius_rS,void_radius_m,cn,mean_overlap,max_overlap,strain_energy_J,"
                           "kinetic_energy_J,steps,time_step_s,wall_s\n"
                           "blowup,0,0.5,1e-07,0,0,0,0,0,0,1e-9,0.001\n"
                           "cycle,0,0.6,1.2e-07,3.5,0.001,0.01,1e-12,1e-13,100,1e-9,0.2\n"
                           "cycle,1,0.7,1.4e-07,4.5,0.002,0.02,2e-12,1e-13,200,1e-9,0.4\n";
    const Result r = read_vem_history(path);
    EXPECT_EQ(r.metric, "vem");
    ASSERT_EQ(r.series.size(), 1u);
    const auto& s = r.series[0];
    EXPECT_EQ(s.name, "history");
    EXPECT_EQ(s.columns.front(), "cycle");
    EXPECT_EQ(s.columns.back(), "stage_code");
    ASSERT_EQ(s.rows.size(), 3u);
    EXPECT_EQ(s.rows[2][0], 2.0);
    EXPECT_EQ(s.rows[0].back(), 0.0);
    EXPECT_EQ(s.rows[2].back(), 1.0);  // the stage kinds' fixed codes: blowup 0, cycle 1, refine 2
    // The x axis counts stages: ticks name where each kind begins, with its own index.
    const auto ticks = vem_stage_ticks(r);
    ASSERT_GE(ticks.size(), 2u);
    EXPECT_EQ(ticks[0], (std::pair<double, std::string>{0.0, "blow-up 0"}));
    EXPECT_EQ(ticks[1], (std::pair<double, std::string>{1.0, "cycle 0"}));
    EXPECT_EQ(chart_options_for_series(r, "history").x_ticks, ticks);
    const auto curves = curves_for_series(r, "history", "run");
    ASSERT_EQ(curves.size(), 2u);
    EXPECT_EQ(curves[0].y, (std::vector<double>{0, 3.5, 4.5}));
    EXPECT_FALSE(curves[0].right_axis);
    EXPECT_EQ(curves[1].y, (std::vector<double>{0, 0.01, 0.02}));
    EXPECT_TRUE(curves[1].right_axis);
    EXPECT_EQ(chart_options_for_series(r, "history").y_label, "CN");

    EXPECT_THROW(read_vem_history((dir / "none.csv").string()), UserError);
    std::ofstream(path, std::ios::trunc) << "stage,index,cn\nexpand,0,x\n";
    EXPECT_THROW(read_vem_history(path), UserError);
    fs::remove_all(dir);
}

// Picking in the 3D view: the first sphere along the ray (analytic ray-sphere intersections).
TEST(Pick, FirstSphereAlongTheRay) {
    const Frame f = hand_made();
    // Down the z axis through (5, 5): particle 0 at z = 5 is the only one on that line.
    const double from_top[3] = {5 * um, 5 * um, 20 * um}, down[3] = {0, 0, -1};
    EXPECT_EQ(pick_particle(f, from_top, down), 0);
    // Along +x at y = 5, z = 5: particle 3 (x = 0.2) is hit before particle 0 (x = 5).
    const double from_left[3] = {-5 * um, 5 * um, 5 * um}, right[3] = {3, 0, 0};  // any length
    EXPECT_EQ(pick_particle(f, from_left, right), 3);
    // The same line from the other side hits particle 0 first.
    const double from_right[3] = {30 * um, 5 * um, 5 * um}, left[3] = {-1, 0, 0};
    EXPECT_EQ(pick_particle(f, from_right, left), 0);
    // 0.49 um off particle 2's centre still hits it (r = 0.5 um); 0.51 um misses everything.
    const double near2[3] = {5.49 * um, 8 * um, 20 * um}, far2[3] = {5.51 * um, 8 * um, 20 * um};
    EXPECT_EQ(pick_particle(f, near2, down), 2);
    EXPECT_EQ(pick_particle(f, far2, down), -1);
    // Pointing away: nothing behind the origin counts; a zero direction picks nothing.
    const double up[3] = {0, 0, 1}, zero[3] = {0, 0, 0};
    EXPECT_EQ(pick_particle(f, from_top, up), -1);
    EXPECT_EQ(pick_particle(f, from_top, zero), -1);
    // From inside particle 0: its own exit point is the nearest hit.
    const double inside[3] = {5 * um, 5 * um, 5.1 * um};
    EXPECT_EQ(pick_particle(f, inside, up), 0);
}

// A per-particle series may cover part of the packing (coordination's contacts: one species):
// it is offered and resolved like a whole one, particles without a row get NaN (no value: grey,
// outside the colour bar), and rows that cannot be this packing's are refused, naming the id.
TEST(ParticleValues, ASeriesOfPartOfThePackingLeavesTheRestWithoutAValue) {
    const Frame f = hand_made();  // ids 0..5; species 1 is particle 4 only
    Result r;
    r.metric = "count";
    ResultSeries s;
    s.name = "per";
    s.columns = {"id", "n"};
    s.rows = {{0, 3}, {2, 5}, {5, 1}};  // in any order, not every particle
    r.series = {s};
    const std::vector<Result> results = {r};
    EXPECT_TRUE(is_per_particle(s, f));
    ASSERT_EQ(resolve_particle_quantity("count", f, results), "count/per:n");
    const std::vector<double> v = particle_values(f, "count", results);
    ASSERT_EQ(v.size(), f.size());
    EXPECT_EQ(v[0], 3);
    EXPECT_EQ(v[2], 5);
    EXPECT_EQ(v[5], 1);
    for (std::size_t i : {1u, 3u, 4u}) EXPECT_TRUE(std::isnan(v[i])) << "particle " << i << " has no row";
    // More rows than particles, no rows, or no id column: not per-particle data.
    ResultSeries too_many = s;
    too_many.rows.assign(f.size() + 1, {0, 1});
    EXPECT_FALSE(is_per_particle(too_many, f));
    ResultSeries empty = s;
    empty.rows.clear();
    EXPECT_FALSE(is_per_particle(empty, f));
    // An id the packing does not have, a fractional one, or one id twice: another packing's rows.
    for (const std::vector<double>& bad : {std::vector<double>{17, 1}, std::vector<double>{2.5, 1}, std::vector<double>{2, 9}}) {
        ResultSeries wrong = s;
        wrong.rows.push_back(bad);
        try {
            (void)per_particle_column(f, wrong, 1, "colour by count");
            ADD_FAILURE() << "a row for id " << bad[0] << " accepted";
        } catch (const NumericalError& e) {
            EXPECT_NE(std::string(e.what()).find(bad[0] == 2 ? "two rows for particle id 2" : "which the packing does not have"),
                      std::string::npos) << e.what();
        }
    }
}

// Charts: 4 % margins beyond the data (points at the axis ends were cut in half), and the legend
// in the corner the data leaves empty (it hid the end of every VEM history).
TEST(Charts, PaddedRangeAndLegendCorner) {
    const auto [lo, hi] = padded_range(0.0, 10.0);
    EXPECT_DOUBLE_EQ(lo, -0.4);
    EXPECT_DOUBLE_EQ(hi, 10.4);
    const auto [one_lo, one_hi] = padded_range(4.0, 4.0);  // a single value: +- max(5 % of 4, 0.5)
    EXPECT_DOUBLE_EQ(one_lo, 3.5);
    EXPECT_DOUBLE_EQ(one_hi, 4.5);
    // A VEM history: flat, then rising at the end into the top right; the top left is empty.
    std::vector<std::pair<double, double>> history;
    for (int k = 0; k <= 16; ++k) history.emplace_back(k / 21.0, 0.02);
    for (int k = 17; k <= 21; ++k) history.emplace_back(k / 21.0, 0.8 + 0.01 * k);
    EXPECT_EQ(least_crowded_corner(history), LegendCorner::top_left);
    // P(r_P > r): falls from the top left to the bottom right; the top right is empty.
    std::vector<std::pair<double, double>> falling;
    for (int k = 0; k <= 20; ++k) falling.emplace_back(k / 20.0, std::exp(-5.0 * k / 20.0));
    EXPECT_EQ(least_crowded_corner(falling), LegendCorner::top_right);
    // Every corner crowded but the bottom left.
    EXPECT_EQ(least_crowded_corner({{0.9, 0.9}, {0.1, 0.9}, {0.9, 0.1}}), LegendCorner::bottom_left);
    EXPECT_EQ(least_crowded_corner({}), LegendCorner::top_right);  // ties: top right first
}

namespace {

// A study of 2 volume fractions x 4 N_V read from a real study file (the quick scene as its base;
// nothing runs), with the paper's Fig. 6 and Fig. 7 figures and a series figure (Fig. 2).
Study synthetic_study(const fs::path& dir) {
    std::ofstream(dir / "s.toml") << "[study]\nname = \"synthetic\"\nscene = \"" PACKLAB_SOURCE_DIR "/scenes/quick.toml\"\n"
        "seeds = [1, 2]\n[sweep]\n\"protocol.volume_fraction\" = [0.4, 0.5]\n\"protocol.n_void\" = [100, 200, 400, 800]\n"
        "[[fit]]\nname = \"k_law\"\nmodel = \"inverse_k_law\"\nx = \"protocol.n_void\"\ny = \"voronoi.k\"\n"
        "by = \"protocol.volume_fraction\"\n"
        "[[fit]]\nname = \"ext\"\nmodel = \"a_extremes\"\nx = \"protocol.n_void\"\ny = \"pore_size.a\"\n"
        "by = \"protocol.volume_fraction\"\n"
        "[[figure]]\nname = \"fig6\"\nx = \"protocol.n_void\"\ny = \"voronoi.k\"\ninverse_y = true\nnormalise = \"max\"\n"
        "by = \"protocol.volume_fraction\"\nfit = \"k_law\"\n"
        "[[figure]]\nname = \"fig7\"\nx = \"protocol.volume_fraction\"\ny = \"pore_size.a\"\nby = \"protocol.n_void\"\n"
        "fit = \"ext\"\n"
        "[[figure]]\nname = \"fig2\"\nseries = \"pore_size/exclusion_probability\"\n"
        "where = {\"protocol.volume_fraction\" = 0.4}\nwidth = 640\nheight = 480\n";
    return load_study((dir / "s.toml").string(), nullptr);
}

// Fig. 6's law 1/k = inv_k0 + A exp(beta N_V) exactly (inv_k0, A = 0.3, 0.2 at Phi_S 0.4 and 0.25,
// 0.3 at 0.5; beta = -0.002), sd(k) = 1 % of k over 2 seeds; a = a(100) - c log2(N_V / 100) with
// (a(100), c) = (0.6, 0.05) and (0.62, 0.03): a^max = a(100), a^min = a(800), whose lines
// (0.2 Phi + 0.52 and 0.8 Phi + 0.13) cross at (0.65, 0.65).
std::vector<PointSummary> synthetic_points(const Study& study) {
    std::vector<PointSummary> out;
    for (std::size_t p = 0; p < study.points.size(); ++p) {
        PointSummary s;
        s.point = p;
        const double phi = *swept_value(study.points[p], "protocol.volume_fraction");
        const double nv = *swept_value(study.points[p], "protocol.n_void");
        const bool low = phi < 0.45;
        const double k = 1.0 / ((low ? 0.3 : 0.25) + (low ? 0.2 : 0.3) * std::exp(-0.002 * nv));
        s.values["voronoi.k"] = {k, 0.01 * k, 2};
        s.values["pore_size.a"] = {(low ? 0.6 : 0.62) - (low ? 0.05 : 0.03) * std::log2(nv / 100), 0.004, 2};
        for (const auto seed : study.seeds) s.runs.push_back(fmt::format("runs/{}-s{}", study.points[p].label, seed));
        out.push_back(std::move(s));
    }
    return out;
}

const StudyFigureSpec& figure(const Study& s, const std::string& name) {
    for (const auto& f : s.figures)
        if (f.name == name) return f;
    throw std::runtime_error("no figure " + name);
}

}  // namespace

// Fig. 6: 1/k normalised by each curve's maximum, with the sd propagated (sd(k)/k^2, divided by
// the same maximum), and the fitted law drawn through the points: the data follow the law
// exactly, so the fitted curve is the analytic one.
TEST(StudyCharts, ScalarsWithInverseNormalisationErrorBarsAndTheFittedLaw) {
    const fs::path dir = fs::temp_directory_path() / fmt::format("packlab_study_charts_{}", ::getpid());
    fs::create_directories(dir);
    const Study study = synthetic_study(dir);
    ASSERT_EQ(study.figures.size(), 3u);
    EXPECT_EQ(study.figures[2].width, 640);
    const auto points = synthetic_points(study);
    const std::string fits = study_fits_json(study, points);
    const StudyChart c = study_chart(study, points, fits, figure(study, "fig6"), dir.string());
    EXPECT_TRUE(c.notes.empty()) << c.notes.front();
    ASSERT_EQ(c.curves.size(), 4u);  // per Phi_S: the points, the law
    for (int g = 0; g < 2; ++g) {
        const Curve& data = c.curves[2 * g];
        const Curve& law = c.curves[2 * g + 1];
        const double inv_k0 = g == 0 ? 0.3 : 0.25, A = g == 0 ? 0.2 : 0.3;
        const double inv_max = inv_k0 + A * std::exp(-0.002 * 100);  // the largest 1/k: N_V = 100
        EXPECT_EQ(data.label, g == 0 ? "volume_fraction = 0.4" : "volume_fraction = 0.5");
        EXPECT_TRUE(data.points && !data.line);
        ASSERT_EQ(data.x, (std::vector<double>{100, 200, 400, 800}));
        ASSERT_EQ(data.y_error.size(), 4u);
        for (std::size_t i = 0; i < 4; ++i) {
            const double inv_k = inv_k0 + A * std::exp(-0.002 * data.x[i]);
            EXPECT_NEAR(data.y[i], inv_k / inv_max, 1e-12);
            // sd(1/k) = sd(k) / k^2 = 0.01 k / k^2 = 0.01 / k
            EXPECT_NEAR(data.y_error[i], 0.01 * inv_k / inv_max, 1e-12);
        }
        EXPECT_DOUBLE_EQ(data.y[0], 1.0);
        EXPECT_TRUE(law.line && !law.points);
        EXPECT_EQ(law.color, data.color);
        ASSERT_EQ(law.x.size(), 200u);
        EXPECT_DOUBLE_EQ(law.x.front(), 100);
        EXPECT_DOUBLE_EQ(law.x.back(), 800);
        for (std::size_t i = 0; i < law.x.size(); i += 17)
            EXPECT_NEAR(law.y[i], (inv_k0 + A * std::exp(-0.002 * law.x[i])) / inv_max, 1e-6) << law.x[i];
        EXPECT_NE(law.label.find("k_law: inv_k0 = "), std::string::npos) << law.label;
        EXPECT_NE(law.label.find("R^2 = 1"), std::string::npos) << law.label;
    }
    EXPECT_EQ(c.options.x_label, "protocol.n_void");
    EXPECT_EQ(c.options.y_label, "1/voronoi.k / max");

    // A point without the scalar is left out and said; a fit the study does not have, too.
    auto fewer = points;
    fewer[7].values.erase("voronoi.k");
    const StudyChart d = study_chart(study, fewer, "{}", figure(study, "fig6"), dir.string());
    ASSERT_EQ(d.curves.size(), 2u);
    EXPECT_EQ(d.curves[1].x.size(), 3u);
    ASSERT_EQ(d.notes.size(), 2u);
    EXPECT_NE(d.notes[0].find("left out: point volume_fraction=0.5_n_void=800 has no scalar 'voronoi.k'"),
              std::string::npos) << d.notes[0];
    EXPECT_NE(d.notes[1].find("fit k_law: not in the study's fits"), std::string::npos) << d.notes[1];
    for (auto& p : fewer) p.values.clear();
    EXPECT_THROW(study_chart(study, fewer, "{}", figure(study, "fig6"), dir.string()), UserError);
    fs::remove_all(dir);
}

// Fig. 7: a against Phi_S, a curve per N_V, and the a^max and a^min lines drawn out to their
// intersection (0.65, 0.65), which is drawn as a point.
TEST(StudyCharts, TheAExtremesLinesMeetAtTheirIntersection) {
    const fs::path dir = fs::temp_directory_path() / fmt::format("packlab_study_charts_ext_{}", ::getpid());
    fs::create_directories(dir);
    const Study study = synthetic_study(dir);
    const auto points = synthetic_points(study);
    const StudyChart c = study_chart(study, points, study_fits_json(study, points), figure(study, "fig7"), dir.string());
    ASSERT_EQ(c.curves.size(), 4u + 3u);  // 4 N_V, a^max, a^min, the intersection
    EXPECT_EQ(c.curves[0].label, "n_void = 100");
    EXPECT_EQ(c.curves[0].x, (std::vector<double>{0.4, 0.5}));
    const Curve &a_max = c.curves[4], &a_min = c.curves[5], &cross = c.curves[6];
    EXPECT_NE(a_max.label.find("ext a_max: slope = 0.2"), std::string::npos) << a_max.label;
    EXPECT_NE(a_min.label.find("ext a_min: slope = 0.8"), std::string::npos) << a_min.label;
    EXPECT_DOUBLE_EQ(a_max.x.front(), 0.4);
    EXPECT_NEAR(a_max.x.back(), 0.65, 1e-9);
    EXPECT_NEAR(a_max.y.front(), 0.6, 1e-9);
    EXPECT_NEAR(a_min.y.front(), 0.45, 1e-9);
    EXPECT_NEAR(a_max.y.back(), 0.65, 1e-9);
    EXPECT_NEAR(a_min.y.back(), 0.65, 1e-9);
    ASSERT_EQ(cross.x.size(), 1u);
    EXPECT_NEAR(cross.x[0], 0.65, 1e-9);
    EXPECT_NEAR(cross.y[0], 0.65, 1e-9);
    EXPECT_TRUE(cross.points);
    fs::remove_all(dir);
}

// Fig. 2: a series per point averaged over its seeds (mean and sd per row, the erfc fit with the
// seeds' mean parameters); a point whose seeds have different x grids is drawn run by run, said.
TEST(StudyCharts, SeriesAveragedOverSeedsOrDrawnRunByRunOnDifferentGrids) {
    const fs::path dir = fs::temp_directory_path() / fmt::format("packlab_study_charts_series_{}", ::getpid());
    fs::create_directories(dir);
    const Study study = synthetic_study(dir);
    auto points = synthetic_points(study);
    auto erfc_run = [](double a, double b, int rows) {
        Result r;
        r.metric = "pore_size";
        ResultSeries s;
        s.name = "exclusion_probability";
        s.columns = {"r_over_rS", "P"};
        for (int k = 0; k < rows; ++k) {
            const double x = 2.0 * k / (rows - 1);
            s.rows.push_back({x, 1.0 - std::erf((x - b) / (a * std::sqrt(2.0)))});
        }
        s.plot = pore_size_hints();
        r.series.push_back(s);
        ResultFit f;
        f.name = "erfc";
        f.series = s.name;
        f.model = "1 - erf((x - b) / (a sqrt 2))";
        f.parameter_names = {"a", "b"};
        f.parameters = {a, b};
        f.errors = {0.01, 0.02};
        f.r2 = 0.99;
        r.fits.push_back(f);
        return r;
    };
    // Point 0 (n_void 100): the same grid; point 1 (n_void 200): 21 rows and 11; the rest no runs.
    for (std::size_t p = 0; p < 2; ++p)
        for (const auto& run : points[p].runs) fs::create_directories(dir / run);
    write_results((dir / points[0].runs[0]).string(), {erfc_run(0.5, 1.0, 21)});
    write_results((dir / points[0].runs[1]).string(), {erfc_run(0.7, 1.2, 21)});
    write_results((dir / points[1].runs[0]).string(), {erfc_run(0.5, 1.0, 21)});
    write_results((dir / points[1].runs[1]).string(), {erfc_run(0.5, 1.0, 11)});
    for (std::size_t p = 2; p < points.size(); ++p) points[p].runs.clear();
    const StudyChart c = study_chart(study, points, "{}", figure(study, "fig2"), dir.string());
    ASSERT_EQ(c.curves.size(), 2u + 4u);
    const Curve& mean = c.curves[0];
    EXPECT_EQ(mean.label, "n_void = 100 (n = 2)");
    ASSERT_EQ(mean.y.size(), 21u);
    ASSERT_EQ(mean.y_error.size(), 21u);
    for (std::size_t i = 0; i < 21; ++i) {
        const double x = 0.1 * static_cast<double>(i);
        const double p1 = 1.0 - std::erf((x - 1.0) / (0.5 * std::sqrt(2.0)));
        const double p2 = 1.0 - std::erf((x - 1.2) / (0.7 * std::sqrt(2.0)));
        EXPECT_NEAR(mean.y[i], 0.5 * (p1 + p2), 1e-12);
        EXPECT_NEAR(mean.y_error[i], std::abs(p1 - p2) / std::sqrt(2.0), 1e-12);  // sd of two values
    }
    const Curve& fit = c.curves[1];
    EXPECT_TRUE(fit.line);
    // The mean parameters (a 0.6, b 1.1), their sd over the seeds as the error (0.14, 0.14).
    EXPECT_NE(fit.label.find("a = 0.6 +- 0.14"), std::string::npos) << fit.label;
    EXPECT_NEAR(fit.y[100], 1.0 - std::erf((fit.x[100] - 1.1) / (0.6 * std::sqrt(2.0))), 1e-12);
    ASSERT_EQ(c.notes.size(), 1u);
    EXPECT_NE(c.notes[0].find("volume_fraction=0.4_n_void=200: the seeds' series have different x grids"),
              std::string::npos) << c.notes[0];
    // Run by run, in the point's colour; only the first run's curves are in the legend.
    EXPECT_EQ(c.curves[2].label, "n_void = 200, seed 1");
    EXPECT_EQ(c.curves[2].color, 1);
    EXPECT_EQ(c.curves[4].label, "");
    EXPECT_EQ(c.curves[4].color, 1);
    EXPECT_EQ(c.curves[4].x.size(), 11u);
    EXPECT_EQ(c.options.x_label, "r / r_S");  // the series' own axes
    fs::remove_all(dir);
}

// The vector writers (vector_figure.hpp): the format from the extension, text escaped for each
// format, and what PDF's standard fonts cannot show said in a warning, never silently.
TEST(VectorFigure, FormatFromTheExtensionAndTextEscapedPerFormat) {
    using packlab::render::VectorFormat;
    EXPECT_EQ(packlab::render::vector_format_of("a/b.SVG"), VectorFormat::svg);
    EXPECT_EQ(packlab::render::vector_format_of("b.pdf"), VectorFormat::pdf);
    EXPECT_FALSE(packlab::render::vector_format_of("b.png"));
    EXPECT_FALSE(packlab::render::vector_format_of("svg"));
    packlab::render::Figure f;
    f.width = 200, f.height = 100;
    f.text("a<b & (c) \\ 2.5 \xc2\xb5m", 10, 50, 12, 0, {0, 0, 0});
    const std::string svg = packlab::render::svg_bytes(f);
    EXPECT_NE(svg.find(">a&lt;b &amp; (c) \\ 2.5 \xc2\xb5m</text>"), std::string::npos) << svg;
    // y down in SVG: the text's middle at 100 - 50, its baseline 0.35 font sizes lower.
    EXPECT_NE(svg.find("y=\"54.2\""), std::string::npos) << svg;
    std::vector<std::string> warnings;
    const std::string pdf = packlab::render::pdf_bytes(f, &warnings);
    // PDF strings escape ( ) and \; the micro sign (two UTF-8 bytes) becomes one '?'.
    EXPECT_NE(pdf.find("(a<b & \\(c\\) \\\\ 2.5 ?m) Tj"), std::string::npos) << pdf;
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find("'?'"), std::string::npos);
    // Without such characters, no warning; 200 px at 96 per inch = 150 pt.
    f.elements.clear();
    f.text("plain", 10, 50, 12, 1, {0, 0, 0});
    warnings.clear();
    EXPECT_NE(packlab::render::pdf_bytes(f, &warnings).find("/MediaBox [0 0 150 75]"), std::string::npos);
    EXPECT_TRUE(warnings.empty());
}
