// Nonlinear least squares for the metrics' fits (GSL's trust-region solver), with parameter
// standard errors and R^2.
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace packlab::metrics {

struct LeastSquaresFit {
    std::vector<double> parameters;
    std::vector<double> errors;   // sqrt(diag(covariance) * chi2 / dof) (unweighted residuals)
    double r2 = 0;                // 1 - SS_res / SS_tot
    double chi2 = 0;              // sum of squared residuals
    std::size_t iterations = 0;
};

using Model = std::function<double(double x, const std::vector<double>& parameters)>;

// Fits `model` to (x, y) from `initial`. Throws NumericalError, naming `what`, for fewer points
// than parameters, y without spread (R^2 undefined), a solver failure or non-finite results.
LeastSquaresFit fit_least_squares(const std::string& what, const Model& model, const std::vector<double>& x,
                                  const std::vector<double>& y, std::vector<double> initial);

}  // namespace packlab::metrics
