// Nonlinear least squares (GSL's trust-region solver, gsl_multifit_nlinear) with parameter
// standard errors, their covariance and R^2: the one implementation behind the SDK's fits
// (erfc_fit.hpp, k_gamma.hpp), any plugin's own models and the study's fits (study_fits.hpp).
#pragma once
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace packlab {

struct LeastSquaresFit {
    std::vector<double> parameters;
    // Standard errors: sqrt of the diagonal of `covariance`.
    std::vector<double> errors;
    // p x p, row-major. Unweighted: (J^T J)^-1 chi2 / dof (the residual scatter sets the scale).
    // Weighted: (J^T W J)^-1 max(1, chi2 / dof), see the weighted overload.
    std::vector<double> covariance;
    double r2 = 0;                // 1 - SS_res / SS_tot (both weighted in a weighted fit)
    double chi2 = 0;              // sum of (weighted) squared residuals
    std::size_t iterations = 0;
    bool weighted = false;
};

using Model = std::function<double(double x, const std::vector<double>& parameters)>;

// Fits `model` to (x, y) from `initial`, all residuals of equal weight. Throws NumericalError,
// naming `what`, for fewer points than parameters + 1 (the errors need a residual degree of
// freedom), non-finite input, y without spread (R^2 undefined), a solver failure or non-finite
// results.
LeastSquaresFit fit_least_squares(const std::string& what, const Model& model, const std::vector<double>& x,
                                  const std::vector<double>& y, std::vector<double> initial);

// As above, with residual i weighted by 1 / sigma_i^2 (sigma_i > 0 and finite: the standard
// error of y_i). The covariance is (J^T W J)^-1, scaled up by the reduced chi^2 when the points
// scatter more than their sigmas say (max(1, chi2 / dof), the Birge ratio; never scaled down, so
// small seed samples that happen to agree do not shrink the errors below what their sigmas
// give). As the sigmas fix the scale, as many points as parameters suffice (dof = 0: scale 1).
LeastSquaresFit fit_least_squares(const std::string& what, const Model& model, const std::vector<double>& x,
                                  const std::vector<double>& y, const std::vector<double>& sigma,
                                  std::vector<double> initial);

}  // namespace packlab
