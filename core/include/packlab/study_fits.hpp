// The heterogeneity study's fits (issue 12; METHOD.md s.4.4 and the figures of s.5): straight
// lines (Fig. 5's affine relations, Fig. 7's a^max and a^min), the exponential law of 1/k against
// N_V (Fig. 6) and the intersection of Fig. 7's lines. Pure functions on points aggregated over
// seeds; each throws NumericalError naming the fit for degenerate input and never returns NaN.
//
// Weighting, for every fit here: each y is a mean over n seeds with sample standard deviation sd,
// so its standard error is sigma = sd / sqrt(n), and a point weighs 1 / sigma^2 = n / sd^2 (the
// same relative weights as 1 / sd^2 when every point has the same seed count). A fit is weighted
// only when every point has sd > 0 and n > 1; one point without a seed spread (a single seed, or
// seeds that agree exactly) makes the whole fit unweighted, as its sigma is unknown, not zero.
// Errors: unweighted, from the residual scatter (chi2 / dof); weighted, from the sigmas, scaled up
// (never down) by the reduced chi^2 when the points scatter more than their sigmas say (the Birge
// ratio; see packlab/least_squares.hpp). The x values are taken as exact.
//
// Fig. 5 (I_df against a, 1/k against a: "close to affine in a", METHOD.md s.4.4) is fit_line
// itself, with x = the mean a of each point; no wrapper, as it would add a name and no meaning. Its
// x carries seed spread too, which fit_line ignores (x taken as exact): the errors of those two
// lines are the y-only errors.
#pragma once
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace packlab {

// One point of a study curve: x (N_V, Phi_S, a, ...) and y aggregated over seeds.
struct StudyPoint {
    double x = 0;
    double mean = 0;     // mean of y over the seeds
    double sd = 0;       // sample standard deviation of y over the seeds (0 with one seed)
    std::size_t n = 1;   // number of seeds (>= 1)
};

// Standard errors of a line's parameters and their covariance.
struct LineErrors {
    double slope = 0;
    double intercept = 0;
    double covariance = 0;  // cov(slope, intercept)
};

// y = slope x + intercept.
struct LineFit {
    double slope = 0;
    double intercept = 0;
    // Absent only when they are undetermined: an unweighted line through exactly two points
    // (no residual degree of freedom and no sigmas to give the scale).
    std::optional<LineErrors> errors;
    double r2 = 0;            // 1 - SS_res / SS_tot (both weighted in a weighted fit)
    double chi2 = 0;          // sum of (weighted) squared residuals
    std::size_t points = 0;   // points used
    bool weighted = false;    // weighted by n / sd^2 (see the top of this file)

    double at(double x) const { return slope * x + intercept; }
    // Standard error of the line's value at x (from the parameters' covariance), when known.
    std::optional<double> error_at(double x) const;
};

// Least-squares straight line through `points` (y = mean). Weighted as described at the top.
// NumericalError, naming `what`, for fewer than two points, all x equal, all y equal (R^2
// undefined), non-finite x, mean or sd, a negative sd or a point with no seeds (n = 0).
LineFit fit_line(const std::vector<StudyPoint>& points, const std::string& what = "fit_line");

// The Fig. 6 law (METHOD.md s.4.4: "(1/k - 1/k_0) decays like exp(beta * N_V)"):
//     1/k = inv_k0 + a * exp(beta * N_V).
// Sign convention as in METHOD.md: beta multiplies +N_V, so the decay the paper reports is
// beta < 0 (with a > 0); the fit does not impose a sign. inv_k0 is the asymptote, the most
// homogeneous structure the method reaches. Fitting (1/k) / (1/k)^max instead (Fig. 6's axis)
// divides inv_k0, a and their errors by (1/k)^max and leaves beta unchanged.
struct InverseKLawFit {
    double inv_k0 = 0, a = 0, beta = 0;
    double inv_k0_error = 0, a_error = 0, beta_error = 0;
    // 3 x 3, row-major, in the order (inv_k0, a, beta).
    std::array<double, 9> covariance{};
    double r2 = 0;
    double chi2 = 0;
    std::size_t points = 0;
    bool weighted = false;

    double at(double n_void) const;
};

// Fits the law to points with x = N_V and y = 1/k (mean over seeds). NumericalError naming
// fit_inverse_k_law for fewer than 4 points (3 when weighted: the sigmas give the error scale),
// all N_V equal, all 1/k equal, non-finite input, or data no exponential in N_V resolves.
InverseKLawFit fit_inverse_k_law(const std::vector<StudyPoint>& points);

// Fig. 7: a against Phi_S. One series per Phi_S: its points have x = N_V and y = a.
struct ASeries {
    double volume_fraction = 0;
    std::vector<StudyPoint> points;
};

// The point of a series that gave a^max or a^min.
struct AExtreme {
    double volume_fraction = 0;
    StudyPoint point;  // x = N_V, mean/sd/n of a there
};

struct IntersectionErrors {
    double volume_fraction = 0;
    double a = 0;
    double covariance = 0;  // cov(Phi_0, a_0)
};

struct AExtremesFit {
    std::vector<AExtreme> maxima, minima;  // per Phi_S, in increasing Phi_S
    LineFit a_max;                          // a^max(Phi_S)
    LineFit a_min;                          // a^min(Phi_S)
    LineFit delta_a;                        // Delta a(Phi_S) = a^max - a^min, fitted as a line
    // (Phi_0, a_0), where the a^max and a^min lines cross: the volume fraction where N_V can no
    // longer change a (METHOD.md s.4.4: "closes near Phi_S = 0.6").
    double volume_fraction_0 = 0;
    double a_0 = 0;
    // Propagated from the two lines' covariances (taken as independent fits); absent when either
    // line has no errors.
    std::optional<IntersectionErrors> intersection_errors;
};

// a^max(Phi_S) and a^min(Phi_S) are the largest and smallest mean a over the N_V of that Phi_S:
// METHOD.md s.4.4 speaks of "the range of a that N_V can reach", i.e. the extremes of a, not the
// a at fixed ends of the N_V sweep. As a falls with N_V (s.4.4: fewer voids, more heterogeneous)
// these are normally the a at the smallest and at the largest N_V; taking the extremes keeps the
// range right where seed noise makes a not quite monotone. Delta a's sigma at a Phi_S combines the
// standard errors of the two points (independent runs). NumericalError naming a_extremes for
// fewer than two Phi_S, a repeated Phi_S, an empty series, non-finite input, or a^max and a^min
// lines that are parallel (no intersection; e.g. one N_V per Phi_S, where they coincide).
AExtremesFit a_extremes(const std::vector<ASeries>& series);

}  // namespace packlab
