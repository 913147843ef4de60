// The erfc model of the exclusion probability (METHOD.md s.4.1) and its least-squares fit.
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "least_squares.hpp"
#include "packlab/error.hpp"

namespace packlab::metrics {

// P(r_P > r) = 1 - erf((x - b) / (a sqrt 2)), x = r / r_S (METHOD.md s.4.1, fitted to the
// exclusion probability of Torquato, Lu and Rubinstein, Phys. Rev. A 41 (1990) 2059): a is the
// width (larger = more heterogeneous), b the offset, both in units of r_S.
inline double erfc_exclusion_model(double x, double a, double b) {
    return 1.0 - std::erf((x - b) / (a * std::sqrt(2.0)));
}

inline const char* erfc_exclusion_formula() { return "1 - erf((x - b) / (a sqrt 2)), x = r / r_S"; }

struct ErfcFit {
    double a = 0, b = 0;
    // sqrt(diag(covariance) chi2/dof): treats the grid points as independent, which points of one
    // cumulative curve are not, so this is NOT the Monte Carlo error of a and b.
    double a_fit_error = 0, b_fit_error = 0;
    double r2 = 0;
};

// Least-squares fit of the model to (x, p) from (a0, b0) with fit_least_squares (GSL). Throws
// NumericalError, naming `what`, for too few points, p without spread, a failed fit, or a
// non-positive width (the model with a < 0 rises with x: no exclusion probability).
inline ErfcFit fit_erfc_exclusion(const std::vector<double>& x, const std::vector<double>& p, double a0, double b0,
                                  const std::string& what = "pore_size erfc fit") {
    const Model model = [](double xv, const std::vector<double>& q) { return erfc_exclusion_model(xv, q[0], q[1]); };
    const LeastSquaresFit fit = fit_least_squares(what, model, x, p, {a0, b0});
    if (!(fit.parameters[0] > 0.0))
        throw NumericalError(fmt::format("{}: the fitted width a = {} is not positive (the curve does not fall like "
                                         "an erfc)", what, fit.parameters[0]));
    ErfcFit out;
    out.a = fit.parameters[0];
    out.b = fit.parameters[1];
    out.a_fit_error = fit.errors[0];
    out.b_fit_error = fit.errors[1];
    out.r2 = fit.r2;
    return out;
}

}  // namespace packlab::metrics
