// The erfc exclusion-probability model and its fit (packlab/erfc_fit.hpp).
#include "packlab/erfc_fit.hpp"

#include <fmt/format.h>

#include <cmath>

#include "packlab/error.hpp"
#include "packlab/least_squares.hpp"

namespace packlab {

double erfc_exclusion_model(double x, double a, double b) { return 1.0 - std::erf((x - b) / (a * std::sqrt(2.0))); }

ErfcFit fit_erfc_exclusion(const std::vector<double>& x, const std::vector<double>& p, double a0, double b0,
                           const std::string& what) {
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

}  // namespace packlab
