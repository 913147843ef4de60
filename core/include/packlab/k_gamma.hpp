// For plugin authors and the charts: the k-gamma distribution of normalised free volumes (Aste and
// Di Matteo, Phys. Rev. E 77 (2008) 021309), its histogram, least-squares fit, and the bin-free
// moment and maximum-likelihood estimates of k; the one copy of the density (voronoi fits it, the
// charts draw it from a Result's fit parameters).
#pragma once
#include <cstddef>
#include <vector>

namespace packlab {

// f(nu; k) = k^k / Gamma(k) * nu^(k-1) * exp(-k nu), the gamma density of shape k and mean 1.
// 0 for nu <= 0. Evaluated in logs (k^k and Gamma(k) overflow separately for k ~ 10 - 100).
double k_gamma_density(double nu, double k);

// The density as ResultFit::model writes it.
inline constexpr const char* k_gamma_model_text = "k^k / Gamma(k) * nu^(k-1) * exp(-k * nu)";

// nu_i = V_f,i / mean(V_f). Every free volume must be positive (the caller leaves out, and counts,
// the others). Throws NumericalError for fewer than 3 values or for values without spread
// (relative standard deviation below 1e-9, e.g. a lattice, where every cell is the same and
// k is infinite).
std::vector<double> normalised_free_volumes(const std::vector<double>& free_volume);

// An estimate of k and its standard error.
struct KEstimate {
    double value = 0;
    double error = 0;  // one standard error
};

// k = mean^2 / variance (sample variance, n - 1); error from the asymptotic variance of the
// moment estimator of a gamma shape, Var = 2 k (k + 1) / n.
KEstimate k_moments(const std::vector<double>& nu);

// Maximum likelihood: ln k - psi(k) = ln mean(nu) - mean(ln nu) (= -mean(ln nu) for mean 1),
// solved by bisection in ln k on [1e-3, 1e8]; error from the Fisher information with the scale
// estimated too, Var = k / (n (k psi'(k) - 1)). NumericalError when the root is out of range.
KEstimate k_mle(const std::vector<double>& nu);

struct NuHistogram {
    std::vector<double> center;       // bin centres
    std::vector<double> density;      // count / (n_total * width): a density of all n_total values
    std::vector<std::size_t> count;
    double nu_max = 0;                // upper edge of the last bin (the lower edge of the first is 0)
    double width = 0;
    std::size_t n_total = 0;          // all values, the overflow included
    std::size_t overflow = 0;         // values above nu_max (not in any bin)
};

// `bins` equal bins on [0, nu_max]; nu_max = 0 picks the 99.9th percentile (nearest rank), so a few
// outlying cells do not stretch the range. Throws UserError for bins < 3 or nu_max < 0, and
// NumericalError when fewer than 3 bins are non-empty (no shape to fit).
NuHistogram nu_histogram(const std::vector<double>& nu, int bins, double nu_max);

struct KGammaFit {
    double k = 0;
    double error = 0;  // from the least-squares covariance (fit_least_squares), through k = exp(ln k)
    double r2 = 0;
    std::vector<double> curve;  // f(center; k)
};

// Least-squares fit of f(nu; k) to the histogram's density, over ln k (so k stays positive), from
// `k_initial`. NumericalError (via fit_least_squares) for degenerate histograms.
KGammaFit fit_k_gamma(const NuHistogram& histogram, double k_initial);

}  // namespace packlab
