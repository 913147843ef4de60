// The Voronoi-volume measure (METHOD.md s.4.3) as the plugin packlab.voronoi.
#include "voronoi.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "packlab/error.hpp"
#include "packlab/register_metric.hpp"

namespace packlab::metrics {

namespace {

int to_bins(std::int64_t value) {
    if (value < 3 || value > 1000000)
        throw UserError(fmt::format("voronoi: 'bins' = {} is out of range: allowed 3 <= bins <= 1000000", value));
    return static_cast<int>(value);
}

}  // namespace

void Voronoi::parameters(Schema& s) {
    s.add(integer_param("bins", 30, "histogram bins of nu on [0, nu_max] for the k-gamma fit", 3, 1000000));
    s.add(real_param("nu_max", 0.0, "1", "upper end of the nu histogram; 0 = automatic (the 99.9th percentile of nu)",
                     0.0));
    s.add(string_param("tessellation", std::string("auto"),
                       "auto: voronoi when every radius is equal (1e-12 relative), radical otherwise; voronoi: closest "
                       "centre; radical: smallest power distance |x - c|^2 - r^2",
                       {"auto", "voronoi", "radical"}));
}

Voronoi::Voronoi(int bins, double nu_max, Tessellation tessellation)
    : m_bins(bins), m_nu_max(nu_max), m_tessellation(tessellation) {
    if (bins < 3) throw UserError(fmt::format("voronoi: 'bins' = {} is out of range: allowed bins >= 3", bins));
    if (!(nu_max >= 0) || !std::isfinite(nu_max))
        throw UserError(fmt::format("voronoi: 'nu_max' = {} is out of range: allowed nu_max >= 0 (0 = automatic)", nu_max));
}

Voronoi::Voronoi(const ParamSet& params)
    : Voronoi(to_bins(params.integer("bins")), params.real("nu_max"),
              tessellation_from_name(params.string("tessellation"))) {}

Result Voronoi::compute(const Frame& frame) const {
    const std::size_t n = frame.size();
    const double box_volume = frame.box_edge * frame.box_edge * frame.box_edge;
    for (std::size_t i = 0; i < n; ++i)
        if (!(frame.radius[i] > 0) || !std::isfinite(frame.radius[i]))
            throw UserError(fmt::format("voronoi: particle {} has radius {} m; radii must be positive", i, frame.radius[i]));
    const CellVolumes cells = tessellate(frame, m_tessellation);

    Result r;
    r.metric = name;
    double sum = 0.0;
    for (double v : cells.volume) sum += v;
    const double sum_error = std::abs(sum - box_volume) / box_volume;
    if (!(sum_error < 1e-8))
        r.warnings.push_back(fmt::format("the cell volumes sum to L^3 only within {:.3g} (relative): the tessellation "
                                         "is suspect",
                                         sum_error));
    if (cells.used == Tessellation::voronoi && m_tessellation == Tessellation::voronoi &&
        resolve_tessellation(frame, Tessellation::automatic) == Tessellation::radical)
        r.warnings.push_back("the radii differ but tessellation = \"voronoi\" was asked for: cells are split at the "
                             "mid-planes between centres, ignoring the radii (\"radical\" respects them)");
    if (cells.hidden > 0)
        r.warnings.push_back(fmt::format("{} particle(s) have an empty radical cell (volume 0): overlapping spheres "
                                         "whose power cell is swallowed by larger neighbours",
                                         cells.hidden));

    // V_f = V - 1.325 * 4/3 pi r^3, METHOD.md s.4.3.
    std::vector<double> free_volume(n);
    std::vector<double> positive;
    positive.reserve(n);
    std::size_t nonpositive = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const double rad = frame.radius[i];
        free_volume[i] = cells.volume[i] - min_cell_over_sphere * (4.0 / 3.0) * std::numbers::pi * rad * rad * rad;
        if (free_volume[i] > 0) positive.push_back(free_volume[i]);
        else ++nonpositive;
    }
    if (nonpositive > 0)
        r.warnings.push_back(fmt::format(
            "{} of {} cells have free volume V - 1.325 V_sphere <= 0 (overlapping or very dense neighbours) and are "
            "left out of the nu statistics (scalar nonpositive_free_cells)",
            nonpositive, n));

    std::vector<double> nu;
    try {
        nu = normalised_free_volumes(positive);
    } catch (const NumericalError& e) {
        throw NumericalError(fmt::format("{} (the {} {} cells sum to L^3 within {:.3g} relative; use cell_volumes() "
                                         "for the volumes)",
                                         e.what(), n, to_string(cells.used), sum_error));
    }
    double mean_free = 0.0, mean_free_sq = 0.0;
    for (double v : positive) mean_free += v;
    mean_free /= static_cast<double>(positive.size());
    for (double v : positive) mean_free_sq += (v - mean_free) * (v - mean_free);
    const double mean_free_error =
        std::sqrt(mean_free_sq / static_cast<double>(positive.size() - 1) / static_cast<double>(positive.size()));

    // The estimators' own errors do not all name the metric; nearly identical cells (a perturbed
    // lattice) put k = ~1/spread^2 beyond what they resolve, so say which metric and how wide nu is.
    auto named = [&](const NumericalError& e) {
        const std::string what = e.what();
        if (what.rfind("voronoi", 0) == 0) return NumericalError(what);
        double var = 0.0;
        for (double v : nu) var += (v - 1.0) * (v - 1.0);
        const double spread = std::sqrt(var / static_cast<double>(nu.size() - 1));
        return NumericalError(fmt::format(
            "voronoi: {} (the {} free volumes are {}: nu has a relative spread of {:.3g}, so k ~ 1/spread^2 = {:.3g} is "
            "beyond what the estimators resolve)",
            what, nu.size(), spread < 1.0 ? "nearly identical" : "extremely spread", spread, 1.0 / (spread * spread)));
    };
    KEstimate moments, mle;
    NuHistogram hist;
    KGammaFit fit;
    try {
        moments = k_moments(nu);
        mle = k_mle(nu);
        hist = nu_histogram(nu, m_bins, m_nu_max);
        fit = fit_k_gamma(hist, mle.value);
    } catch (const NumericalError& e) {
        throw named(e);
    }

    const std::string tess = to_string(cells.used);
    r.scalars.push_back({"k", fit.k, fit.error, "1",
                         fmt::format("k-gamma shape from the least-squares fit of f(nu; k) to the histogram density "
                                     "({} bins on [0, {:.4g}]); error: the fit's standard error (unweighted residuals), which "
                                     "understates the sample-to-sample spread about 1.4x (see README)",
                                     m_bins, hist.nu_max)});
    r.scalars.push_back({"r2", fit.r2, 0.0, "1", "R^2 of the k-gamma fit to the histogram density; error not estimated"});
    r.scalars.push_back({"k_moments", moments.value, moments.error, "1",
                         "k = mean(nu)^2 / var(nu) (sample variance, n - 1), bin-free; error: asymptotic standard "
                         "error of the gamma moment estimator, sqrt(2 k (k + 1) / n)"});
    r.scalars.push_back({"k_mle", mle.value, mle.error, "1",
                         "maximum-likelihood gamma shape with mean 1: ln k - psi(k) = -mean(ln nu), bin-free; error: "
                         "asymptotic (Fisher information, scale estimated), sqrt(k / (n (k psi'(k) - 1)))"});
    r.scalars.push_back({"volume_sum_error", sum_error, 0.0, "1",
                         fmt::format("|sum of the {} cell volumes - L^3| / L^3: the cells must tile the box (rounding "
                                     "only, ~1e-13); exact", tess)});
    r.scalars.push_back({"nonpositive_free_cells", static_cast<double>(nonpositive), 0.0, "1",
                         "cells with V - 1.325 V_sphere <= 0, left out of nu, the histogram and the k estimates; exact"});
    r.scalars.push_back({"mean_volume", sum / static_cast<double>(n), 0.0, "m^3",
                         fmt::format("mean {} cell volume over all {} particles (= L^3 / N up to volume_sum_error); "
                                     "exact for this packing",
                                     tess, n)});
    r.scalars.push_back({"mean_free_volume", mean_free, mean_free_error, "m^3",
                         "mean of V_f = V - 1.325 V_sphere over the cells with V_f > 0 (the normalisation of nu); "
                         "error: standard error of the mean, cells taken as independent"});

    ResultSeries volumes;
    volumes.name = "volumes";
    volumes.columns = {"id", "volume_m3", "free_volume_m3", "nu"};
    volumes.doc = fmt::format("per particle, in frame order: {} cell volume V, free volume V - 1.325 V_sphere, and "
                              "nu = V_f / mean_free_volume (nu <= 0 marks a cell left out of the statistics)",
                              tess);
    for (std::size_t i = 0; i < n; ++i)
        volumes.rows.push_back({frame.id.size() == n ? static_cast<double>(frame.id[i]) : static_cast<double>(i),
                                cells.volume[i], free_volume[i], free_volume[i] / mean_free});
    r.series.push_back(std::move(volumes));

    ResultSeries histogram;
    histogram.name = "histogram";
    histogram.columns = {"nu_center", "density", "count"};
    histogram.doc = fmt::format("histogram of nu: {} equal bins on [0, {:.6g}] ({}), density = count / (n * width) with "
                                "n = {} cells with V_f > 0, of which {} lie above nu_max",
                                m_bins, hist.nu_max, m_nu_max > 0 ? "nu_max as given" : "nu_max = 99.9th percentile",
                                hist.n_total, hist.overflow);
    for (std::size_t b = 0; b < hist.center.size(); ++b)
        histogram.rows.push_back({hist.center[b], hist.density[b], static_cast<double>(hist.count[b])});
    histogram.plot.x = "nu_center";
    histogram.plot.y = {{"density", "", /*points*/ true, /*line*/ false, /*right_axis*/ false, ""}};
    histogram.plot.title = "Voronoi free volume";
    histogram.plot.x_label = "nu = V_f / <V_f>";
    histogram.plot.y_label = "P(nu)";
    histogram.plot.headline = true;  // the per-particle volumes are for colouring, not a chart
    r.series.push_back(std::move(histogram));

    ResultFit kg;
    kg.name = "k_gamma";
    kg.series = "histogram";
    kg.x_column = "nu_center";
    kg.y_column = "density";
    kg.model = k_gamma_model_text;
    kg.parameter_names = {"k"};
    kg.parameters = {fit.k};
    kg.errors = {fit.error};
    kg.r2 = fit.r2;
    kg.curve = fit.curve;
    r.fits.push_back(std::move(kg));
    return r;
}

}  // namespace packlab::metrics

PACKLAB_METRIC_PLUGIN(packlab::metrics::Voronoi, "packlab.voronoi", "1.0.0",
                      "Voronoi / radical cell volumes (CGAL, periodic) and the k-gamma distribution of free volumes")
