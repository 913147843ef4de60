// k-gamma statistics of normalised free volumes (packlab/k_gamma.hpp): GSL's lngamma, psi and psi_1,
// and fit_least_squares.
#include "packlab/k_gamma.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_sf_gamma.h>
#include <gsl/gsl_sf_psi.h>

#include "packlab/error.hpp"
#include "packlab/least_squares.hpp"

namespace packlab {

double k_gamma_density(double nu, double k) {
    if (!(nu > 0)) return 0.0;
    // In logs: k^k and Gamma(k) overflow separately for the k of dense packings (k ~ 10 - 100).
    return std::exp(k * std::log(k) - gsl_sf_lngamma(k) + (k - 1.0) * std::log(nu) - k * nu);
}

std::vector<double> normalised_free_volumes(const std::vector<double>& free_volume) {
    const std::size_t n = free_volume.size();
    if (n < 3)
        throw NumericalError(fmt::format("voronoi: {} cells with positive free volume are too few for the nu statistics", n));
    double mean = 0.0;
    for (double v : free_volume) {
        if (!(v > 0) || !std::isfinite(v))
            throw std::logic_error("normalised_free_volumes: free volumes must be positive and finite");
        mean += v;
    }
    mean /= static_cast<double>(n);
    std::vector<double> nu(n);
    double var = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        nu[i] = free_volume[i] / mean;
        var += (nu[i] - 1.0) * (nu[i] - 1.0);
    }
    var /= static_cast<double>(n - 1);
    // Rounding leaves a lattice's cells different by ~1e-15 relative; 1e-9 separates that from any
    // physical spread (k = 1/var would exceed 1e18).
    if (!(std::sqrt(var) > 1e-9))
        throw NumericalError(fmt::format(
            "voronoi: all {} cells have the same free volume (relative spread {:.3g}), so k is undefined (infinite)", n,
            std::sqrt(var)));
    return nu;
}

KEstimate k_moments(const std::vector<double>& nu) {
    const std::size_t n = nu.size();
    if (n < 2) throw NumericalError("k_moments: fewer than 2 values");
    double mean = 0.0;
    for (double v : nu) mean += v;
    mean /= static_cast<double>(n);
    double var = 0.0;
    for (double v : nu) var += (v - mean) * (v - mean);
    var /= static_cast<double>(n - 1);
    if (!(var > 0)) throw NumericalError("k_moments: the values have no spread, so k = mean^2 / variance is infinite");
    KEstimate e;
    e.value = mean * mean / var;
    e.error = std::sqrt(2.0 * e.value * (e.value + 1.0) / static_cast<double>(n));
    return e;
}

KEstimate k_mle(const std::vector<double>& nu) {
    const std::size_t n = nu.size();
    if (n < 2) throw NumericalError("k_mle: fewer than 2 values");
    double mean = 0.0, mean_log = 0.0;
    for (double v : nu) {
        if (!(v > 0)) throw NumericalError("k_mle: a value is not positive (ln nu undefined)");
        mean += v;
        mean_log += std::log(v);
    }
    mean /= static_cast<double>(n);
    mean_log /= static_cast<double>(n);
    // s >= 0 by Jensen's inequality; ln(mean) rather than 0 keeps it exact when mean(nu) is 1 only
    // up to rounding.
    const double s = std::log(mean) - mean_log;
    gsl_set_error_handler_off();
    const auto g = [](double k) { return std::log(k) - gsl_sf_psi(k); };  // decreasing, ~1/(2k) for large k
    double lo = std::log(1e-3), hi = std::log(1e8);
    if (!(s < g(std::exp(lo))) || !(s > g(std::exp(hi))))
        throw NumericalError(fmt::format(
            "k_mle: ln mean(nu) - mean(ln nu) = {:.6g} puts the maximum-likelihood k outside [1e-3, 1e8]", s));
    for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (g(std::exp(mid)) > s) lo = mid;
        else hi = mid;
    }
    KEstimate e;
    e.value = std::exp(0.5 * (lo + hi));
    const double info = e.value * gsl_sf_psi_1(e.value) - 1.0;
    if (!(info > 0)) throw NumericalError("k_mle: the Fisher information is not positive");
    e.error = std::sqrt(e.value / (static_cast<double>(n) * info));
    return e;
}

NuHistogram nu_histogram(const std::vector<double>& nu, int bins, double nu_max) {
    if (bins < 3) throw UserError(fmt::format("voronoi: bins = {} is too few for a fit; allowed: bins >= 3", bins));
    if (!(nu_max >= 0) || !std::isfinite(nu_max))
        throw UserError(fmt::format("voronoi: nu_max = {} must be >= 0 (0 = automatic)", nu_max));
    if (nu.empty()) throw NumericalError("voronoi: no values to histogram");
    NuHistogram h;
    h.n_total = nu.size();
    if (nu_max == 0.0) {
        std::vector<double> sorted = nu;
        std::sort(sorted.begin(), sorted.end());
        const auto rank = static_cast<std::size_t>(std::ceil(0.999 * static_cast<double>(sorted.size())));
        nu_max = sorted[std::max<std::size_t>(rank, 1) - 1];
        if (!(nu_max > 0)) throw NumericalError("voronoi: the 99.9th percentile of nu is not positive");
    }
    h.nu_max = nu_max;
    h.width = nu_max / bins;
    h.count.assign(static_cast<std::size_t>(bins), 0);
    for (double v : nu) {
        if (v > nu_max) {
            ++h.overflow;
            continue;
        }
        const auto b = std::min(static_cast<std::size_t>(std::max(v, 0.0) / h.width), h.count.size() - 1);
        ++h.count[b];
    }
    std::size_t nonempty = 0;
    for (std::size_t b = 0; b < h.count.size(); ++b) {
        h.center.push_back((static_cast<double>(b) + 0.5) * h.width);
        h.density.push_back(static_cast<double>(h.count[b]) / (static_cast<double>(h.n_total) * h.width));
        if (h.count[b] > 0) ++nonempty;
    }
    if (nonempty < 3)
        throw NumericalError(fmt::format(
            "voronoi: only {} of the {} histogram bins on [0, {:.4g}] hold cells; the k-gamma fit needs at least 3",
            nonempty, bins, nu_max));
    return h;
}

KGammaFit fit_k_gamma(const NuHistogram& histogram, double k_initial) {
    if (!(k_initial > 0) || !std::isfinite(k_initial)) k_initial = 1.0;
    const Model model = [](double x, const std::vector<double>& p) { return k_gamma_density(x, std::exp(p[0])); };
    const LeastSquaresFit fit =
        fit_least_squares("voronoi k-gamma fit", model, histogram.center, histogram.density, {std::log(k_initial)});
    KGammaFit out;
    out.k = std::exp(fit.parameters[0]);
    out.error = out.k * fit.errors[0];  // d k = k d(ln k)
    out.r2 = fit.r2;
    if (!std::isfinite(out.k) || !std::isfinite(out.error))
        throw NumericalError("voronoi k-gamma fit: k is not finite");
    for (double x : histogram.center) out.curve.push_back(k_gamma_density(x, out.k));
    return out;
}

}  // namespace packlab
