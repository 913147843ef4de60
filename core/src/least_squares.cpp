// GSL gsl_multifit_nlinear with a finite-difference Jacobian (see least_squares.hpp).
#include "packlab/least_squares.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <stdexcept>

#include "packlab/error.hpp"

namespace packlab {

namespace {
struct Data {
    const Model* model;
    const std::vector<double>* x;
    const std::vector<double>* y;
    std::size_t p;
};

int residuals(const gsl_vector* params, void* context, gsl_vector* f) {
    const auto* d = static_cast<const Data*>(context);
    std::vector<double> p(d->p);
    for (std::size_t k = 0; k < d->p; ++k) p[k] = gsl_vector_get(params, k);
    for (std::size_t i = 0; i < d->x->size(); ++i) gsl_vector_set(f, i, (*d->model)((*d->x)[i], p) - (*d->y)[i]);
    return GSL_SUCCESS;
}

// The common body: `sigma` empty = unweighted.
LeastSquaresFit fit(const std::string& what, const Model& model, const std::vector<double>& x,
                    const std::vector<double>& y, const std::vector<double>& sigma, std::vector<double> initial) {
    const std::size_t n = x.size(), p = initial.size();
    const bool weighted = !sigma.empty();
    if (y.size() != n) throw std::logic_error("fit_least_squares: x and y differ in length");
    if (weighted && sigma.size() != n) throw std::logic_error("fit_least_squares: sigma and y differ in length");
    // Unweighted, the error scale comes from the residuals and needs n - p >= 1; weighted, the
    // sigmas give it.
    const std::size_t needed = weighted ? p : p + 1;
    if (n < needed)
        throw NumericalError(fmt::format("{}: {} data points cannot determine {} parameters and their errors", what, n, p));
    for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
            throw NumericalError(fmt::format("{}: data point {} is not finite (x = {}, y = {})", what, i, x[i], y[i]));
        if (weighted && !(std::isfinite(sigma[i]) && sigma[i] > 0.0))
            throw NumericalError(fmt::format("{}: the standard error of point {} is {}, not positive and finite", what,
                                             i, sigma[i]));
    }
    std::vector<double> w(n, 1.0);
    if (weighted)
        for (std::size_t i = 0; i < n; ++i) w[i] = 1.0 / (sigma[i] * sigma[i]);
    double sw = 0.0, mean = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        sw += w[i];
        mean += w[i] * y[i];
    }
    mean /= sw;
    double ss_tot = 0.0;
    for (std::size_t i = 0; i < n; ++i) ss_tot += w[i] * (y[i] - mean) * (y[i] - mean);
    if (!(ss_tot > 0.0))
        throw NumericalError(fmt::format("{}: the data have no spread (all {} values are {}), so there is nothing to fit",
                                         what, n, mean));
    gsl_set_error_handler_off();
    Data data{&model, &x, &y, p};
    gsl_multifit_nlinear_fdf fdf;
    fdf.f = residuals;
    fdf.df = nullptr;  // finite differences
    fdf.fvv = nullptr;
    fdf.n = n;
    fdf.p = p;
    fdf.params = &data;
    gsl_multifit_nlinear_parameters params = gsl_multifit_nlinear_default_parameters();
    gsl_multifit_nlinear_workspace* ws = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &params, n, p);
    gsl_vector_view start = gsl_vector_view_array(initial.data(), p);
    if (weighted) {
        gsl_vector_view wv = gsl_vector_view_array(w.data(), n);
        gsl_multifit_nlinear_winit(&start.vector, &wv.vector, &fdf, ws);  // copies the weights
    } else {
        gsl_multifit_nlinear_init(&start.vector, &fdf, ws);
    }
    int info = 0;
    const int status = gsl_multifit_nlinear_driver(500, 1e-10, 1e-10, 1e-12, nullptr, nullptr, &info, ws);
    LeastSquaresFit out;
    out.weighted = weighted;
    out.iterations = gsl_multifit_nlinear_niter(ws);
    gsl_matrix* covar = gsl_matrix_alloc(p, p);
    // With weights, GSL's Jacobian and residual are already the weighted ones (sqrt(W) J, sqrt(W) f),
    // so this is (J^T W J)^-1 and chi2 below is the weighted sum.
    gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(ws), 0.0, covar);
    const gsl_vector* f = gsl_multifit_nlinear_residual(ws);
    double chi2 = 0.0;
    gsl_blas_ddot(f, f, &chi2);
    const double reduced = n > p ? chi2 / static_cast<double>(n - p) : 0.0;
    const double scale = weighted ? std::max(1.0, reduced) : reduced;
    out.covariance.resize(p * p);
    for (std::size_t k = 0; k < p; ++k) {
        out.parameters.push_back(gsl_vector_get(ws->x, k));
        for (std::size_t l = 0; l < p; ++l) out.covariance[k * p + l] = gsl_matrix_get(covar, k, l) * scale;
        out.errors.push_back(std::sqrt(out.covariance[k * p + k]));
    }
    gsl_matrix_free(covar);
    gsl_multifit_nlinear_free(ws);
    out.chi2 = chi2;
    out.r2 = 1.0 - chi2 / ss_tot;
    if (status != GSL_SUCCESS && status != GSL_EMAXITER)
        throw NumericalError(fmt::format("{}: the least-squares fit failed ({})", what, gsl_strerror(status)));
    for (std::size_t k = 0; k < p; ++k)
        if (!std::isfinite(out.parameters[k]) || !std::isfinite(out.errors[k]))
            throw NumericalError(fmt::format("{}: the fit gave a non-finite parameter or error (degenerate data)", what));
    for (double c : out.covariance)
        if (!std::isfinite(c))
            throw NumericalError(fmt::format("{}: the fit gave a non-finite covariance (degenerate data)", what));
    if (!std::isfinite(out.r2)) throw NumericalError(fmt::format("{}: R^2 is not finite", what));
    return out;
}
}  // namespace

LeastSquaresFit fit_least_squares(const std::string& what, const Model& model, const std::vector<double>& x,
                                  const std::vector<double>& y, std::vector<double> initial) {
    return fit(what, model, x, y, {}, std::move(initial));
}

LeastSquaresFit fit_least_squares(const std::string& what, const Model& model, const std::vector<double>& x,
                                  const std::vector<double>& y, const std::vector<double>& sigma,
                                  std::vector<double> initial) {
    return fit(what, model, x, y, sigma, std::move(initial));
}

}  // namespace packlab
