// GSL gsl_multifit_nlinear with a finite-difference Jacobian.
#include "least_squares.hpp"

#include <cmath>
#include <fmt/format.h>
#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit_nlinear.h>

#include "packlab/error.hpp"

namespace packlab::metrics {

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
}  // namespace

LeastSquaresFit fit_least_squares(const std::string& what, const Model& model, const std::vector<double>& x,
                                  const std::vector<double>& y, std::vector<double> initial) {
    const std::size_t n = x.size(), p = initial.size();
    if (y.size() != n) throw std::logic_error("fit_least_squares: x and y differ in length");
    if (n < p + 1)
        throw NumericalError(fmt::format("{}: {} data points cannot determine {} parameters and their errors", what, n, p));
    double mean = 0.0;
    for (double v : y) mean += v;
    mean /= static_cast<double>(n);
    double ss_tot = 0.0;
    for (double v : y) ss_tot += (v - mean) * (v - mean);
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
    gsl_multifit_nlinear_workspace* w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &params, n, p);
    gsl_vector_view start = gsl_vector_view_array(initial.data(), p);
    gsl_multifit_nlinear_init(&start.vector, &fdf, w);
    int info = 0;
    const int status = gsl_multifit_nlinear_driver(500, 1e-10, 1e-10, 1e-12, nullptr, nullptr, &info, w);
    LeastSquaresFit out;
    out.iterations = gsl_multifit_nlinear_niter(w);
    gsl_matrix* covar = gsl_matrix_alloc(p, p);
    gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(w), 0.0, covar);
    const gsl_vector* f = gsl_multifit_nlinear_residual(w);
    double chi2 = 0.0;
    gsl_blas_ddot(f, f, &chi2);
    const double scale = n > p ? chi2 / static_cast<double>(n - p) : 0.0;
    for (std::size_t k = 0; k < p; ++k) {
        out.parameters.push_back(gsl_vector_get(w->x, k));
        out.errors.push_back(std::sqrt(gsl_matrix_get(covar, k, k) * scale));
    }
    gsl_matrix_free(covar);
    gsl_multifit_nlinear_free(w);
    out.chi2 = chi2;
    out.r2 = 1.0 - chi2 / ss_tot;
    if (status != GSL_SUCCESS && status != GSL_EMAXITER)
        throw NumericalError(fmt::format("{}: the least-squares fit failed ({})", what, gsl_strerror(status)));
    for (std::size_t k = 0; k < p; ++k)
        if (!std::isfinite(out.parameters[k]) || !std::isfinite(out.errors[k]))
            throw NumericalError(fmt::format("{}: the fit gave a non-finite parameter or error (degenerate data)", what));
    if (!std::isfinite(out.r2)) throw NumericalError(fmt::format("{}: R^2 is not finite", what));
    return out;
}

}  // namespace packlab::metrics
