// The study's fits (see packlab/study_fits.hpp): closed-form weighted/unweighted lines, the
// exponential law of Fig. 6 through the core's nonlinear least squares, and Fig. 7's extremes.
#include "packlab/study_fits.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "packlab/error.hpp"
#include "packlab/least_squares.hpp"

namespace packlab {

namespace {

// Checks a point's numbers; `index` and `what` name it in the message.
void check_point(const StudyPoint& p, std::size_t index, const std::string& what) {
    if (!std::isfinite(p.x) || !std::isfinite(p.mean) || !std::isfinite(p.sd))
        throw NumericalError(fmt::format("{}: point {} is not finite (x = {}, mean = {}, sd = {})", what, index, p.x,
                                         p.mean, p.sd));
    if (p.sd < 0.0) throw NumericalError(fmt::format("{}: point {} has a negative sd ({})", what, index, p.sd));
    if (p.n == 0) throw NumericalError(fmt::format("{}: point {} has no seeds (n = 0)", what, index));
}

// The standard errors of the points' means when every point has one (sd > 0, n > 1), else empty
// (unweighted; see the top of study_fits.hpp).
std::vector<double> standard_errors(const std::vector<StudyPoint>& points) {
    std::vector<double> sigma;
    for (const StudyPoint& p : points) {
        if (!(p.sd > 0.0) || p.n < 2) return {};
        sigma.push_back(p.sd / std::sqrt(static_cast<double>(p.n)));
    }
    return sigma;
}

bool all_equal(const std::vector<double>& v) {
    return std::all_of(v.begin(), v.end(), [&](double e) { return e == v.front(); });
}

// Weighted (sigma non-empty: weights 1 / sigma^2) or unweighted straight line, closed form, on
// deviations from the weighted means (no cancellation in sums of squares for x like N_V ~ 1e4).
LineFit line(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& sigma,
             const std::string& what) {
    const std::size_t n = x.size();
    if (n < 2) throw NumericalError(fmt::format("{}: {} point(s) cannot determine a line (slope and intercept)", what, n));
    if (all_equal(x))
        throw NumericalError(fmt::format("{}: all {} points have the same x ({}), so the slope is undetermined", what,
                                         n, x.front()));
    if (all_equal(y))
        throw NumericalError(fmt::format("{}: all {} points have the same y ({}): no spread, so R^2 is undefined",
                                         what, n, y.front()));
    const bool weighted = !sigma.empty();
    std::vector<double> w(n, 1.0);
    if (weighted)
        for (std::size_t i = 0; i < n; ++i) w[i] = 1.0 / (sigma[i] * sigma[i]);
    double sw = 0, xm = 0, ym = 0;
    for (std::size_t i = 0; i < n; ++i) {
        sw += w[i];
        xm += w[i] * x[i];
        ym += w[i] * y[i];
    }
    xm /= sw;
    ym /= sw;
    double sxx = 0, sxy = 0, syy = 0;
    for (std::size_t i = 0; i < n; ++i) {
        sxx += w[i] * (x[i] - xm) * (x[i] - xm);
        sxy += w[i] * (x[i] - xm) * (y[i] - ym);
        syy += w[i] * (y[i] - ym) * (y[i] - ym);
    }
    if (!(sxx > 0.0) || !(syy > 0.0) || !std::isfinite(sxx) || !std::isfinite(syy))
        throw NumericalError(fmt::format("{}: the points' spread in x or y vanishes or overflows in double precision",
                                         what));
    LineFit out;
    out.points = n;
    out.weighted = weighted;
    out.slope = sxy / sxx;
    out.intercept = ym - out.slope * xm;
    double chi2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const double r = y[i] - out.at(x[i]);
        chi2 += w[i] * r * r;
    }
    out.chi2 = chi2;
    out.r2 = 1.0 - chi2 / syy;
    const std::size_t dof = n - 2;
    // Scale of the covariance (X^T W X)^-1, whose entries below are for the centred design.
    std::optional<double> scale;
    if (weighted)
        scale = dof > 0 ? std::max(1.0, chi2 / static_cast<double>(dof)) : 1.0;
    else if (dof > 0)
        scale = chi2 / static_cast<double>(dof);
    if (scale) {
        LineErrors e;
        e.slope = std::sqrt(*scale / sxx);
        e.intercept = std::sqrt(*scale * (1.0 / sw + xm * xm / sxx));
        e.covariance = -*scale * xm / sxx;
        out.errors = e;
    }
    if (!std::isfinite(out.slope) || !std::isfinite(out.intercept) || !std::isfinite(out.r2) ||
        (out.errors && (!std::isfinite(out.errors->slope) || !std::isfinite(out.errors->intercept) ||
                        !std::isfinite(out.errors->covariance))))
        throw NumericalError(fmt::format("{}: the line fit gave a non-finite result", what));
    return out;
}

// Variance of a line's value at x from its parameters' covariance.
double variance_at(const LineErrors& e, double x) {
    return x * x * e.slope * e.slope + e.intercept * e.intercept + 2.0 * x * e.covariance;
}

}  // namespace

std::optional<double> LineFit::error_at(double x) const {
    if (!errors) return std::nullopt;
    return std::sqrt(std::max(0.0, variance_at(*errors, x)));
}

LineFit fit_line(const std::vector<StudyPoint>& points, const std::string& what) {
    std::vector<double> x, y;
    for (std::size_t i = 0; i < points.size(); ++i) {
        check_point(points[i], i, what);
        x.push_back(points[i].x);
        y.push_back(points[i].mean);
    }
    return line(x, y, standard_errors(points), what);
}

double InverseKLawFit::at(double n_void) const { return inv_k0 + a * std::exp(beta * n_void); }

InverseKLawFit fit_inverse_k_law(const std::vector<StudyPoint>& points) {
    const std::string what = "fit_inverse_k_law";
    std::vector<double> x, y;
    for (std::size_t i = 0; i < points.size(); ++i) {
        check_point(points[i], i, what);
        x.push_back(points[i].x);
        y.push_back(points[i].mean);
    }
    const std::vector<double> sigma = standard_errors(points);
    const std::size_t needed = sigma.empty() ? 4 : 3;
    if (points.size() < needed)
        throw NumericalError(fmt::format("{}: {} points cannot determine 1/k_0, A and beta with their errors (need {}{})",
                                         what, points.size(), needed, sigma.empty() ? ", or 3 with seed spread" : ""));
    if (all_equal(x))
        throw NumericalError(fmt::format("{}: all {} points have the same N_V ({}): no dependence to fit", what,
                                         x.size(), x.front()));
    if (all_equal(y))
        throw NumericalError(fmt::format("{}: all {} points have the same 1/k ({}): no decay to fit", what, y.size(),
                                         y.front()));
    // Fit in u = (N_V - N_min) / (N_max - N_min) in [0, 1], as 1/k = c + A' exp(b u): the rate b is
    // dimensionless and of order one, and A' is the excess over the asymptote at N_min, so the
    // three parameters are of comparable scale (N_V ~ 1e4 with beta ~ -1e-4 would not be).
    // Back: beta = b / range, A = A' exp(-beta N_min).
    const double x_min = *std::min_element(x.begin(), x.end());
    const double range = *std::max_element(x.begin(), x.end()) - x_min;
    std::vector<double> u;
    for (double v : x) u.push_back((v - x_min) / range);

    // Initial guess, by variable projection: for a fixed b the model is linear in (c, A'), a
    // straight line in g = exp(b u), whose best (c, A') is closed-form. Scanning b over a grid
    // (|b| <= 40 in steps of 0.05, b = 0 left out: there g is constant and c, A' are one
    // parameter) gives the b of least residual with (c, A') exactly optimal for it. The solver
    // then starts within one grid step of the minimum of this profile along b, with the linear
    // parameters at their optimum: inside the basin of the least-squares minimum rather than at a
    // guess such as log(1/k - min(1/k)), which breaks for noisy data whose smallest point is not
    // the nearest to the asymptote. A best b at the edge of the grid means the change happens
    // within the first step of N_V (or grows beyond exp(40)): no exponential the points resolve.
    const double step = 0.05, limit = 40.0;
    double best_chi2 = std::numeric_limits<double>::infinity();
    std::vector<double> start;
    double best_b = 0;
    for (int i = -static_cast<int>(limit / step); i <= static_cast<int>(limit / step); ++i) {
        if (i == 0) continue;
        const double b = i * step;
        std::vector<double> g;
        for (double v : u) g.push_back(std::exp(b * v));
        LineFit l;
        try {
            l = line(g, y, sigma, what);
        } catch (const NumericalError&) {
            continue;  // g without spread in double precision (|b| tiny): not a candidate
        }
        if (l.chi2 < best_chi2) {
            best_chi2 = l.chi2;
            best_b = b;
            start = {l.intercept, l.slope, b};
        }
    }
    if (start.empty()) throw NumericalError(fmt::format("{}: no exponential rate gave a usable fit", what));
    if (std::abs(best_b) >= limit - 0.5 * step)
        throw NumericalError(fmt::format("{}: the points follow no exponential in N_V that their N_V resolve (the best "
                                         "rate is at the search limit, |beta| (N_max - N_min) = {})",
                                         what, limit));
    const Model model = [](double uv, const std::vector<double>& q) { return q[0] + q[1] * std::exp(q[2] * uv); };
    const LeastSquaresFit fit = sigma.empty() ? fit_least_squares(what, model, u, y, start)
                                              : fit_least_squares(what, model, u, y, sigma, start);
    const double c = fit.parameters[0], a1 = fit.parameters[1], b = fit.parameters[2];
    InverseKLawFit out;
    out.inv_k0 = c;
    out.beta = b / range;
    out.a = a1 * std::exp(-out.beta * x_min);
    // Covariance through the Jacobian of (inv_k0, A, beta) with respect to (c, A', b).
    const double d_a_d_a1 = std::exp(-out.beta * x_min);
    const double d_a_d_b = -out.a * x_min / range;
    const std::array<double, 9> jac{1, 0, 0, 0, d_a_d_a1, d_a_d_b, 0, 0, 1.0 / range};
    for (int r = 0; r < 3; ++r)
        for (int s = 0; s < 3; ++s) {
            double v = 0;
            for (int k = 0; k < 3; ++k)
                for (int l = 0; l < 3; ++l) v += jac[r * 3 + k] * fit.covariance[k * 3 + l] * jac[s * 3 + l];
            out.covariance[r * 3 + s] = v;
        }
    out.inv_k0_error = std::sqrt(out.covariance[0]);
    out.a_error = std::sqrt(out.covariance[4]);
    out.beta_error = std::sqrt(out.covariance[8]);
    out.r2 = fit.r2;
    out.chi2 = fit.chi2;
    out.points = points.size();
    out.weighted = fit.weighted;
    for (double v : out.covariance)
        if (!std::isfinite(v)) throw NumericalError(fmt::format("{}: the fit gave a non-finite covariance", what));
    if (!std::isfinite(out.a) || !std::isfinite(out.beta) || !std::isfinite(out.inv_k0))
        throw NumericalError(fmt::format("{}: the fit gave a non-finite parameter", what));
    return out;
}

AExtremesFit a_extremes(const std::vector<ASeries>& series_in) {
    const std::string what = "a_extremes";
    if (series_in.size() < 2)
        throw NumericalError(fmt::format("{}: {} volume fraction(s); the lines of a^max and a^min need two or more",
                                         what, series_in.size()));
    std::vector<ASeries> series = series_in;
    std::sort(series.begin(), series.end(),
              [](const ASeries& l, const ASeries& r) { return l.volume_fraction < r.volume_fraction; });
    AExtremesFit out;
    for (std::size_t s = 0; s < series.size(); ++s) {
        const ASeries& se = series[s];
        if (!std::isfinite(se.volume_fraction))
            throw NumericalError(fmt::format("{}: a volume fraction is not finite ({})", what, se.volume_fraction));
        if (s > 0 && se.volume_fraction == series[s - 1].volume_fraction)
            throw NumericalError(fmt::format("{}: volume fraction {} appears in two series", what, se.volume_fraction));
        if (se.points.empty())
            throw NumericalError(fmt::format("{}: the series at volume fraction {} has no points", what,
                                             se.volume_fraction));
        const std::string name = fmt::format("{} (volume fraction {})", what, se.volume_fraction);
        for (std::size_t i = 0; i < se.points.size(); ++i) check_point(se.points[i], i, name);
        const auto by_mean = [](const StudyPoint& l, const StudyPoint& r) { return l.mean < r.mean; };
        out.maxima.push_back({se.volume_fraction, *std::max_element(se.points.begin(), se.points.end(), by_mean)});
        out.minima.push_back({se.volume_fraction, *std::min_element(se.points.begin(), se.points.end(), by_mean)});
    }
    std::vector<StudyPoint> maxima, minima;
    for (const AExtreme& e : out.maxima) maxima.push_back({e.volume_fraction, e.point.mean, e.point.sd, e.point.n});
    for (const AExtreme& e : out.minima) minima.push_back({e.volume_fraction, e.point.mean, e.point.sd, e.point.n});
    out.a_max = fit_line(maxima, what + " (a^max line)");
    out.a_min = fit_line(minima, what + " (a^min line)");

    // Intersection: s1 P + i1 = s2 P + i2, P = (i2 - i1) / (s1 - s2), a_0 = s1 P + i1. First-order
    // propagation with the lines independent: with D = s1 - s2 and V_j = var of line j's value at
    // P, var P = (V_1 + V_2) / D^2, var a_0 = (s2^2 V_1 + s1^2 V_2) / D^2 and
    // cov = (s2 V_1 + s1 V_2) / D^2 (the gradients of P and a_0 in (s_j, i_j)).
    const double s1 = out.a_max.slope, s2 = out.a_min.slope;
    const double d = s1 - s2;
    const double slope_scale = std::max(std::abs(s1), std::abs(s2));
    if (!(std::abs(d) > 1e-12 * slope_scale))  // also d == 0 with both slopes 0
        throw NumericalError(fmt::format("{}: the a^max and a^min lines are parallel (slopes {} and {}), so they do not "
                                         "intersect",
                                         what, s1, s2));
    out.volume_fraction_0 = (out.a_min.intercept - out.a_max.intercept) / d;
    out.a_0 = out.a_max.at(out.volume_fraction_0);
    if (out.a_max.errors && out.a_min.errors) {
        const double v1 = variance_at(*out.a_max.errors, out.volume_fraction_0);
        const double v2 = variance_at(*out.a_min.errors, out.volume_fraction_0);
        IntersectionErrors e;
        e.volume_fraction = std::sqrt(std::max(0.0, (v1 + v2) / (d * d)));
        e.a = std::sqrt(std::max(0.0, (s2 * s2 * v1 + s1 * s1 * v2) / (d * d)));
        e.covariance = (s2 * v1 + s1 * v2) / (d * d);
        out.intersection_errors = e;
    }
    if (!std::isfinite(out.volume_fraction_0) || !std::isfinite(out.a_0) ||
        (out.intersection_errors &&
         (!std::isfinite(out.intersection_errors->volume_fraction) || !std::isfinite(out.intersection_errors->a) ||
          !std::isfinite(out.intersection_errors->covariance))))
        throw NumericalError(fmt::format("{}: the intersection of the a^max and a^min lines is not finite (nearly "
                                         "parallel lines)",
                                         what));
    // Delta a, after the parallel check (parallel lines give a constant Delta a, which the line fit
    // would refuse with a less telling message). Its sigma combines the standard errors of the two
    // points; weighted only when both are known at every Phi_S (as in fit_line).
    std::vector<double> phi, delta;
    for (std::size_t s = 0; s < series.size(); ++s) {
        phi.push_back(series[s].volume_fraction);
        delta.push_back(out.maxima[s].point.mean - out.minima[s].point.mean);
    }
    const std::vector<double> sig_max = standard_errors(maxima), sig_min = standard_errors(minima);
    std::vector<double> sig_delta;
    if (!sig_max.empty() && !sig_min.empty())
        for (std::size_t s = 0; s < series.size(); ++s)
            sig_delta.push_back(std::hypot(sig_max[s], sig_min[s]));
    out.delta_a = line(phi, delta, sig_delta, what + " (Delta a line)");
    return out;
}

}  // namespace packlab
