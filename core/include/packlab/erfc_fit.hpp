// For plugin authors and the charts: the erfc model of the exclusion probability (METHOD.md
// s.4.1) and its least-squares fit, the one copy of the formula (pore_size fits it, the charts
// draw it from a Result's fit parameters).
#pragma once
#include <string>
#include <vector>

namespace packlab {

// P(r_P > r) = 1 - erf((x - b) / (a sqrt 2)), x = r / r_S (METHOD.md s.4.1, fitted to the
// exclusion probability of Torquato, Lu and Rubinstein, Phys. Rev. A 41 (1990) 2059): a is the
// width (larger = more heterogeneous), b the offset, both in units of r_S.
double erfc_exclusion_model(double x, double a, double b);

// The model as ResultFit::model writes it, and with the meaning of x spelled out for docs.
inline constexpr const char* erfc_exclusion_model_text = "1 - erf((x - b) / (a sqrt 2))";
inline constexpr const char* erfc_exclusion_formula = "1 - erf((x - b) / (a sqrt 2)), x = r / r_S";

struct ErfcFit {
    double a = 0, b = 0;
    // sqrt(diag(covariance) chi2/dof): treats the grid points as independent, which points of one
    // cumulative curve are not, so this is NOT the Monte Carlo error of a and b.
    double a_fit_error = 0, b_fit_error = 0;
    double r2 = 0;
};

// Least-squares fit of the model to (x, p) from (a0, b0) with fit_least_squares
// (packlab/least_squares.hpp). Throws NumericalError, naming `what`, for too few points, p without
// spread, a failed fit, or a non-positive width (the model with a < 0 rises with x: no exclusion
// probability).
ErfcFit fit_erfc_exclusion(const std::vector<double>& x, const std::vector<double>& p, double a0, double b0,
                           const std::string& what = "erfc fit");

}  // namespace packlab
