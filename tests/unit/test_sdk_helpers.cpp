// The SDK's fit and unit helpers (packlab/erfc_fit.hpp, packlab/k_gamma.hpp,
// packlab/least_squares.hpp, packlab/frame_units.hpp) against analytic cases: exact data made with
// known parameters must give those parameters back, and the densities must have the moments their
// formulas promise.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "packlab/erfc_fit.hpp"
#include "packlab/error.hpp"
#include "packlab/frame_units.hpp"
#include "packlab/k_gamma.hpp"
#include "packlab/least_squares.hpp"

using namespace packlab;

// Exact (noise-free) P(x) = 1 - erf((x - b) / (a sqrt 2)) with a = 0.45, b = -0.12 on 40 points of
// [0, 2], fitted from a rough start (0.3, 0): the minimum of the residuals is the truth itself, so
// the fit must land on it to the solver's tolerance, with R^2 = 1.
TEST(SdkErfcFit, ExactDataGivesBackTheParameters) {
    const double a = 0.45, b = -0.12;
    std::vector<double> x, p;
    for (int k = 0; k < 40; ++k) {
        x.push_back(2.0 * k / 39.0);
        p.push_back(1.0 - std::erf((x.back() - b) / (a * std::sqrt(2.0))));  // the formula, written out
    }
    const ErfcFit f = fit_erfc_exclusion(x, p, 0.3, 0.0);
    EXPECT_NEAR(f.a, a, 1e-8);
    EXPECT_NEAR(f.b, b, 1e-8);
    EXPECT_NEAR(f.r2, 1.0, 1e-12);
    // The model is the formula: 1 at x = b - large, 1 - erf(0) = 1 at x = b, -> 0 far above b.
    EXPECT_DOUBLE_EQ(erfc_exclusion_model(b, a, b), 1.0);
    EXPECT_NEAR(erfc_exclusion_model(b + a * std::sqrt(2.0), a, b), 1.0 - std::erf(1.0), 1e-15);
    EXPECT_NEAR(erfc_exclusion_model(b + 10 * a, a, b), 0.0, 1e-15);
}

// f(nu; k) = k^k / Gamma(k) nu^(k-1) exp(-k nu) is a probability density of mean 1 and variance
// 1/k (a gamma distribution of shape k and scale 1/k): its integral, mean and variance by a fine
// midpoint sum on [0, 30] (the tail beyond is below 1e-20 for these k).
TEST(SdkKGamma, DensityHasUnitMassMeanOneAndVarianceOneOverK) {
    for (double k : {1.0, 2.4, 7.0, 40.0}) {
        const int n = 300000;
        const double h = 30.0 / n;
        double mass = 0, mean = 0, second = 0;
        for (int i = 0; i < n; ++i) {
            const double nu = (i + 0.5) * h, f = k_gamma_density(nu, k) * h;
            mass += f;
            mean += nu * f;
            second += nu * nu * f;
        }
        EXPECT_NEAR(mass, 1.0, 1e-6) << k;
        EXPECT_NEAR(mean, 1.0, 1e-6) << k;
        EXPECT_NEAR(second - mean * mean, 1.0 / k, 1e-6) << k;
    }
    EXPECT_EQ(k_gamma_density(0.0, 2.0), 0.0);
    EXPECT_EQ(k_gamma_density(-1.0, 2.0), 0.0);
}

// A histogram whose densities are exactly f(centre; k = 2.4), fitted from k = 1, gives k = 2.4
// back, and its curve is the density at the centres.
TEST(SdkKGamma, ExactHistogramGivesBackK) {
    const double k = 2.4;
    NuHistogram h;
    h.width = 0.1;
    for (int i = 0; i < 40; ++i) {
        h.center.push_back((i + 0.5) * h.width);
        h.density.push_back(std::pow(k, k) / std::tgamma(k) * std::pow(h.center.back(), k - 1) *
                            std::exp(-k * h.center.back()));  // the formula, written out
    }
    const KGammaFit f = fit_k_gamma(h, 1.0);
    EXPECT_NEAR(f.k, k, 1e-8);
    EXPECT_NEAR(f.r2, 1.0, 1e-12);
    ASSERT_EQ(f.curve.size(), h.center.size());
    for (std::size_t i = 0; i < h.center.size(); ++i) EXPECT_NEAR(f.curve[i], h.density[i], 1e-12);
}

// The moment and maximum-likelihood estimators on values whose mean and log-mean are known:
// {1/2, 3/2} has mean 1 and sample variance 1/2, so k_moments = 1 / (1/2) = 2; and
// ln k - psi(k) = ln mean - mean ln = -ln(3/4)/2 has its root where the MLE reports it.
TEST(SdkKGamma, EstimatorsSolveTheirDefiningEquations) {
    const std::vector<double> nu = {0.5, 1.5};
    EXPECT_NEAR(k_moments(nu).value, 2.0, 1e-12);
    const double k = k_mle(nu).value, s = -0.5 * std::log(0.75);
    // psi(k) by its asymptotic series is enough at k ~ 3.7 to 1e-9.
    const double psi = std::log(k) - 1 / (2 * k) - 1 / (12 * k * k) + 1 / (120 * std::pow(k, 4)) - 1 / (252 * std::pow(k, 6));
    EXPECT_GT(k, 1.0);
    EXPECT_NEAR(std::log(k) - psi, s, 1e-6);
}

// The shared least squares on an exact exponential y = 3 exp(-x / 0.7).
TEST(SdkLeastSquares, ExactExponentialGivesBackItsParameters) {
    std::vector<double> x, y;
    for (int i = 0; i < 20; ++i) {
        x.push_back(0.2 * i);
        y.push_back(3.0 * std::exp(-x.back() / 0.7));
    }
    const Model model = [](double v, const std::vector<double>& q) { return q[0] * std::exp(-v / q[1]); };
    const LeastSquaresFit f = fit_least_squares("test", model, x, y, {1.0, 1.0});
    EXPECT_NEAR(f.parameters[0], 3.0, 1e-8);
    EXPECT_NEAR(f.parameters[1], 0.7, 1e-8);
}

// SI <-> r_S and d_S = 2 r_S, both ways, and the refusal of a reference radius that is no length.
TEST(SdkFrameUnits, ConvertsBothWaysAndRefusesABadReferenceRadius) {
    Frame frame;
    frame.reference_radius = 2.5e-7;
    const FrameUnits u(frame, "my_metric");
    EXPECT_DOUBLE_EQ(u.r_s(), 2.5e-7);
    EXPECT_DOUBLE_EQ(u.d_s(), 5e-7);
    EXPECT_DOUBLE_EQ(u.to_r_s(5e-7), 2.0);
    EXPECT_DOUBLE_EQ(u.to_d_s(5e-7), 1.0);
    EXPECT_DOUBLE_EQ(u.from_r_s(3.0), 7.5e-7);
    EXPECT_DOUBLE_EQ(u.from_d_s(0.01), 5e-9);
    EXPECT_DOUBLE_EQ(u.to_r_s(u.from_r_s(1.234)), 1.234);
    for (double bad : std::vector<double>{0.0, -1e-7, std::nan(""), INFINITY}) {
        frame.reference_radius = bad;
        try {
            FrameUnits v(frame, "my_metric");
            ADD_FAILURE() << "accepted r_S = " << bad;
        } catch (const UserError& e) {
            EXPECT_NE(std::string(e.what()).find("my_metric: the reference radius r_S"), std::string::npos) << e.what();
        }
    }
}
