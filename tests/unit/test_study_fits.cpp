// The study's fits (packlab/study_fits.hpp, issue 12): each recovers parameters stated here from
// synthetic points made here, exactly without noise and within a stated number of its own
// standard errors with deterministic noise; one-seed points (sd 0, n 1) make a fit unweighted;
// degenerate input throws NumericalError naming the fit.
#include "packlab/error.hpp"
#include "packlab/least_squares.hpp"
#include "packlab/study_fits.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

using namespace packlab;

namespace {

// Deterministic "noise" in [-1, 1]: reproducible, and not a smooth function of x that a fit could
// absorb (the phases are incommensurate with the point index).
double wiggle(std::size_t i) { return std::sin(2.399963 * static_cast<double>(i) + 0.7); }

// Coverage allowance: the fitted value must lie within this many of its own standard errors of the
// truth. The noise is bounded and of the size the sds say, so 3 sigma is generous but still fails
// when a parameter or its error is wrong by a factor.
constexpr double kSigmas = 3.0;

// Runs `f`, expects NumericalError whose message names `name` (and `also`, when given).
void expect_numerical_error(const std::function<void()>& f, const std::string& name, const std::string& also = "") {
    try {
        f();
        ADD_FAILURE() << "no NumericalError (expected one naming " << name << ")";
    } catch (const NumericalError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(name), std::string::npos) << msg;
        if (!also.empty()) {
            EXPECT_NE(msg.find(also), std::string::npos) << msg;
        }
    }
}

// Weighted line by the textbook (uncentred) formulas of Numerical Recipes, 2nd ed., s.15.2
// (eqs. 15.2.4-15.2.10): S = sum w, Sx, Sy, Sxx, Sxy; Delta = S Sxx - Sx^2; slope = (S Sxy - Sx Sy)
// / Delta, intercept = (Sxx Sy - Sx Sxy) / Delta, var(slope) = S / Delta, var(intercept) =
// Sxx / Delta, cov = -Sx / Delta. An independent route to what fit_line computes on deviations.
struct Textbook {
    double slope, intercept, var_slope, var_intercept, cov, chi2;
};
Textbook textbook_line(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& w) {
    double s = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        s += w[i];
        sx += w[i] * x[i];
        sy += w[i] * y[i];
        sxx += w[i] * x[i] * x[i];
        sxy += w[i] * x[i] * y[i];
    }
    const double delta = s * sxx - sx * sx;
    Textbook t{(s * sxy - sx * sy) / delta, (sxx * sy - sx * sxy) / delta, s / delta, sxx / delta, -sx / delta, 0};
    for (std::size_t i = 0; i < x.size(); ++i) {
        const double r = y[i] - t.slope * x[i] - t.intercept;
        t.chi2 += w[i] * r * r;
    }
    return t;
}

// ---------------------------------------------------------------------------------------------
// fit_line

// y = 2.5 x - 1.25 at x = 0..5, one seed each.
std::vector<StudyPoint> exact_line_points() {
    std::vector<StudyPoint> p;
    for (int i = 0; i <= 5; ++i) p.push_back({double(i), 2.5 * i - 1.25, 0.0, 1});
    return p;
}

TEST(FitLine, RecoversAnExactLineUnweightedFromOneSeedPoints) {
    const LineFit f = fit_line(exact_line_points());
    EXPECT_FALSE(f.weighted);  // sd 0, n 1: no sigmas
    EXPECT_EQ(f.points, 6u);
    EXPECT_NEAR(f.slope, 2.5, 1e-12);
    EXPECT_NEAR(f.intercept, -1.25, 1e-12);
    EXPECT_NEAR(f.r2, 1.0, 1e-12);
    ASSERT_TRUE(f.errors.has_value());  // 4 residual degrees of freedom
    EXPECT_NEAR(f.errors->slope, 0.0, 1e-10);  // exact points: chi2 = 0, so the errors vanish
    EXPECT_NEAR(f.at(2.0), 3.75, 1e-12);
}

TEST(FitLine, UnweightedNoisyLineMatchesTheTextbookAndCoversTheTruth) {
    // Truth slope -0.8, intercept 3.0 at x = 0.40, 0.45, ..., 0.75 (volume fractions), noise 0.02
    // of either sign.
    std::vector<StudyPoint> p;
    std::vector<double> x, y, w;
    for (std::size_t i = 0; i < 8; ++i) {
        const double xi = 0.40 + 0.05 * double(i);
        p.push_back({xi, -0.8 * xi + 3.0 + 0.02 * wiggle(i), 0.0, 1});
        x.push_back(xi);
        y.push_back(p.back().mean);
        w.push_back(1.0);
    }
    const LineFit f = fit_line(p);
    const Textbook t = textbook_line(x, y, w);
    // Unweighted: the textbook's unit-weight covariance times s^2 = chi2 / (n - 2).
    const double s2 = t.chi2 / 6.0;
    EXPECT_FALSE(f.weighted);
    EXPECT_NEAR(f.slope, t.slope, 1e-12);
    EXPECT_NEAR(f.intercept, t.intercept, 1e-12);
    ASSERT_TRUE(f.errors.has_value());
    EXPECT_NEAR(f.errors->slope, std::sqrt(t.var_slope * s2), 1e-12);
    EXPECT_NEAR(f.errors->intercept, std::sqrt(t.var_intercept * s2), 1e-12);
    EXPECT_NEAR(f.errors->covariance, t.cov * s2, 1e-12);
    EXPECT_LT(std::abs(f.slope + 0.8), kSigmas * f.errors->slope);
    EXPECT_LT(std::abs(f.intercept - 3.0), kSigmas * f.errors->intercept);
    EXPECT_GT(f.r2, 0.9);
    EXPECT_LT(f.r2, 1.0);
}

TEST(FitLine, WeightedByTheStandardErrorOfTheMean) {
    // y = 0.5 x + 1 at x = 1..6, 3 seeds each, sd growing with x; noise about one standard error
    // (sd / sqrt 3). The weight of a point is n / sd^2.
    std::vector<StudyPoint> p;
    std::vector<double> x, y, w;
    for (std::size_t i = 0; i < 6; ++i) {
        const double xi = 1.0 + double(i), sd = 0.05 * (1.0 + double(i)), sem = sd / std::sqrt(3.0);
        p.push_back({xi, 0.5 * xi + 1.0 + sem * wiggle(i), sd, 3});
        x.push_back(xi);
        y.push_back(p.back().mean);
        w.push_back(1.0 / (sem * sem));
    }
    const LineFit f = fit_line(p, "affine I_df(a)");
    const Textbook t = textbook_line(x, y, w);
    const double scale = std::max(1.0, t.chi2 / 4.0);  // the Birge ratio (study_fits.hpp)
    EXPECT_TRUE(f.weighted);
    EXPECT_NEAR(f.slope, t.slope, 1e-12);
    EXPECT_NEAR(f.intercept, t.intercept, 1e-12);
    EXPECT_NEAR(f.chi2, t.chi2, 1e-9);
    ASSERT_TRUE(f.errors.has_value());
    EXPECT_NEAR(f.errors->slope, std::sqrt(t.var_slope * scale), 1e-12);
    EXPECT_NEAR(f.errors->intercept, std::sqrt(t.var_intercept * scale), 1e-12);
    EXPECT_NEAR(f.errors->covariance, t.cov * scale, 1e-12);
    EXPECT_LT(std::abs(f.slope - 0.5), kSigmas * f.errors->slope);
    EXPECT_LT(std::abs(f.intercept - 1.0), kSigmas * f.errors->intercept);
    // error_at: var = x^2 var_s + var_i + 2 x cov.
    const double x0 = 2.5;
    EXPECT_NEAR(*f.error_at(x0), std::sqrt((x0 * x0 * t.var_slope + t.var_intercept + 2 * x0 * t.cov) * scale),
                1e-12);
}

TEST(FitLine, WeightsDiscountAnUncertainPoint) {
    // Three points on y = x with sd 0.01 and one far off (y = 10 at x = 3) with sd 100: weighted,
    // the line stays near y = x; the unweighted fit of the same means would not.
    std::vector<StudyPoint> p{{0, 0, 0.01, 2}, {1, 1, 0.01, 2}, {2, 2, 0.01, 2}, {3, 10, 100.0, 2}};
    const LineFit f = fit_line(p);
    EXPECT_TRUE(f.weighted);
    EXPECT_NEAR(f.slope, 1.0, 1e-6);
    p[3].sd = 0.0;  // now one point without a sigma: the whole fit is unweighted
    const LineFit u = fit_line(p);
    EXPECT_FALSE(u.weighted);
    // Unit weights: xm = 1.5, ym = 3.25, Sxy = 15.5, Sxx = 5, so the slope is 3.1.
    EXPECT_NEAR(u.slope, 3.1, 1e-12);
}

TEST(FitLine, OneSeedPointAmongSeededOnesMakesItUnweighted) {
    std::vector<StudyPoint> p{{0, 1.0, 0.1, 3}, {1, 2.1, 0.1, 3}, {2, 2.9, 0.0, 1}, {3, 4.0, 0.1, 3}};
    const LineFit f = fit_line(p);
    EXPECT_FALSE(f.weighted);
    // Unit weights: the textbook slope of (0,1), (1,2.1), (2,2.9), (3,4) is 0.98.
    EXPECT_NEAR(f.slope, 0.98, 1e-12);
}

TEST(FitLine, TwoPointsUnweightedHaveNoErrorsAndWeightedHaveTheirSigmas) {
    // Through (0.4, 0.6) and (0.6, 0.2): slope -2, intercept 1.4, exactly.
    const LineFit u = fit_line({{0.4, 0.6, 0.0, 1}, {0.6, 0.2, 0.0, 1}});
    EXPECT_NEAR(u.slope, -2.0, 1e-12);
    EXPECT_NEAR(u.intercept, 1.4, 1e-12);
    EXPECT_FALSE(u.errors.has_value());  // no residual and no sigmas: undetermined, not zero
    EXPECT_FALSE(u.error_at(0.5).has_value());
    // With sd 0.03 and 0.04 over 4 seeds, sigma = 0.015 and 0.02; a line through two points has
    // var(slope) = (sigma_1^2 + sigma_2^2) / (x_2 - x_1)^2 (difference quotient), here
    // 0.000625 / 0.04, so the slope's error is 0.125.
    const LineFit w = fit_line({{0.4, 0.6, 0.03, 4}, {0.6, 0.2, 0.04, 4}});
    EXPECT_TRUE(w.weighted);
    ASSERT_TRUE(w.errors.has_value());
    EXPECT_NEAR(w.errors->slope, 0.125, 1e-12);
    // At x = 0.4 the line's value is the first point: its error is that point's sigma.
    EXPECT_NEAR(*w.error_at(0.4), 0.015, 1e-12);
}

TEST(FitLine, AgreesWithTheCoreNonlinearLeastSquaresOnALine) {
    // Two independent implementations of the same weighted fit: fit_line in closed form, and the
    // GSL solver (packlab/least_squares.hpp) on the model p0 + p1 x with sigma = sd / sqrt(n).
    // Both use the Birge-scaled covariance, so parameters and errors must agree to the solver's
    // tolerance; the unweighted pair likewise. Noise 0.03 scatters the points beyond their sigmas
    // (0.012 to 0.023: reduced chi^2 > 1, errors scaled up); noise 0.003 within them (reduced
    // chi^2 < 1: the floor of 1 applies), so both branches of the scaling are compared.
    for (const double noise : {0.03, 0.003}) {
        SCOPED_TRACE(noise);
        std::vector<StudyPoint> p;
        std::vector<double> x, y, sigma;
        for (std::size_t i = 0; i < 7; ++i) {
            const double sd = 0.02 + 0.01 * double(i % 3);
            p.push_back({0.1 * double(i), 1.0 - 0.7 * 0.1 * double(i) + noise * wiggle(i), sd, 3});
            x.push_back(p.back().x);
            y.push_back(p.back().mean);
            sigma.push_back(sd / std::sqrt(3.0));
        }
        const Model model = [](double xv, const std::vector<double>& q) { return q[0] + q[1] * xv; };
        const LineFit f = fit_line(p);
        const LeastSquaresFit g = fit_least_squares("line", model, x, y, sigma, {0.0, 0.0});
        ASSERT_TRUE(f.weighted && g.weighted && f.errors);
        if (noise < 0.01) {
            EXPECT_LT(f.chi2 / 5.0, 1.0);  // this data set exercises the floor
        } else {
            EXPECT_GT(f.chi2 / 5.0, 1.0);
        }
        EXPECT_NEAR(f.intercept, g.parameters[0], 1e-8);
        EXPECT_NEAR(f.slope, g.parameters[1], 1e-8);
        EXPECT_NEAR(f.errors->intercept, g.errors[0], 1e-6 * g.errors[0]);
        EXPECT_NEAR(f.errors->slope, g.errors[1], 1e-6 * g.errors[1]);
        EXPECT_NEAR(f.errors->covariance, g.covariance[1], 1e-6 * std::abs(g.covariance[1]));
        EXPECT_NEAR(f.r2, g.r2, 1e-9);
        for (StudyPoint& s : p) s.n = 1;
        const LineFit fu = fit_line(p);
        const LeastSquaresFit gu = fit_least_squares("line", model, x, y, {0.0, 0.0});
        ASSERT_TRUE(!fu.weighted && !gu.weighted && fu.errors);
        EXPECT_NEAR(fu.slope, gu.parameters[1], 1e-8);
        EXPECT_NEAR(fu.errors->slope, gu.errors[1], 1e-6 * gu.errors[1]);
        EXPECT_NEAR(fu.r2, gu.r2, 1e-9);
    }
}

TEST(FitLine, DegenerateInputThrowsNamingTheFit) {
    expect_numerical_error([] { fit_line({}); }, "fit_line");
    expect_numerical_error([] { fit_line({{1, 2, 0, 1}}); }, "fit_line");
    expect_numerical_error([] { fit_line({{1, 2, 0, 1}, {1, 3, 0, 1}, {1, 4, 0, 1}}); }, "fit_line", "same x");
    expect_numerical_error([] { fit_line({{1, 2, 0, 1}, {2, 2, 0, 1}, {3, 2, 0, 1}}); }, "fit_line", "same y");
    expect_numerical_error([] { fit_line({{1, NAN, 0, 1}, {2, 2, 0, 1}, {3, 3, 0, 1}}); }, "fit_line", "not finite");
    expect_numerical_error([] { fit_line({{INFINITY, 1, 0, 1}, {2, 2, 0, 1}}); }, "fit_line", "not finite");
    expect_numerical_error([] { fit_line({{1, 1, NAN, 3}, {2, 2, 0.1, 3}}); }, "fit_line", "not finite");
    expect_numerical_error([] { fit_line({{1, 1, -0.1, 3}, {2, 2, 0.1, 3}}); }, "fit_line", "negative sd");
    expect_numerical_error([] { fit_line({{1, 1, 0, 0}, {2, 2, 0, 1}}); }, "fit_line", "no seeds");
    // The caller's name is the one in the message.
    expect_numerical_error([] { fit_line({{1, 2, 0, 1}}, "affine 1/k(a)"); }, "affine 1/k(a)");
}

// ---------------------------------------------------------------------------------------------
// fit_inverse_k_law: 1/k = inv_k0 + A exp(beta N_V), METHOD.md s.4.4.

// Truth for the Fig. 6 tests: a decay (beta < 0, A > 0) of 1/k from about 0.47 at N_V = 1000 to
// near its asymptote 0.25 at 16000, on Table 2's N_V (issue 12's study file); magnitudes like the
// paper's (k = 2.46 at N_V = 1000, i.e. 1/k = 0.41).
constexpr double kInvK0 = 0.25, kA = 0.28, kBeta = -2.5e-4;
const std::vector<double> kNVoid{1000, 2000, 4000, 8000, 11000, 13000, 16000};
double law(double n_void) { return kInvK0 + kA * std::exp(kBeta * n_void); }

TEST(FitInverseKLaw, RecoversExactParametersFromOneSeedPoints) {
    std::vector<StudyPoint> p;
    for (double nv : kNVoid) p.push_back({nv, law(nv), 0.0, 1});
    const InverseKLawFit f = fit_inverse_k_law(p);
    EXPECT_FALSE(f.weighted);
    EXPECT_EQ(f.points, 7u);
    EXPECT_NEAR(f.inv_k0, kInvK0, 1e-7);
    EXPECT_NEAR(f.a, kA, 1e-7);
    EXPECT_NEAR(f.beta, kBeta, 1e-10);
    EXPECT_NEAR(f.r2, 1.0, 1e-10);
    EXPECT_NEAR(f.at(5000), law(5000), 1e-8);
    EXPECT_NEAR(f.inv_k0_error * f.inv_k0_error, f.covariance[0], 1e-20);
}

TEST(FitInverseKLaw, NoisyUnweightedCoversTheTruth) {
    // Noise 0.004 (about 2 % of the decay's amplitude); the smallest point is then not the one
    // nearest the asymptote, which a guess from log(1/k - min) would trip over.
    std::vector<StudyPoint> p;
    for (std::size_t i = 0; i < kNVoid.size(); ++i) p.push_back({kNVoid[i], law(kNVoid[i]) + 0.004 * wiggle(i), 0, 1});
    const InverseKLawFit f = fit_inverse_k_law(p);
    EXPECT_FALSE(f.weighted);
    EXPECT_GT(f.inv_k0_error, 0.0);
    EXPECT_LT(std::abs(f.inv_k0 - kInvK0), kSigmas * f.inv_k0_error);
    EXPECT_LT(std::abs(f.a - kA), kSigmas * f.a_error);
    EXPECT_LT(std::abs(f.beta - kBeta), kSigmas * f.beta_error);
    EXPECT_LT(f.beta, 0.0);  // the decay METHOD.md describes: beta < 0 in its convention
    EXPECT_GT(f.r2, 0.98);
}

TEST(FitInverseKLaw, ErrorsEqualADirectFitInNVoid) {
    // fit_inverse_k_law fits in a rescaled N_V and transforms the covariance back. Linearised
    // errors transform with the Jacobian of the reparametrisation, so a direct GSL fit of
    // inv_k0 + A exp(beta N_V) in raw N_V, started at the truth, must give the same parameters and
    // errors (to the solvers' tolerance): an independent check of the back-transform.
    std::vector<StudyPoint> p;
    std::vector<double> x, y;
    for (std::size_t i = 0; i < kNVoid.size(); ++i) {
        p.push_back({kNVoid[i], law(kNVoid[i]) + 0.004 * wiggle(i), 0, 1});
        x.push_back(kNVoid[i]);
        y.push_back(p.back().mean);
    }
    const InverseKLawFit f = fit_inverse_k_law(p);
    const Model model = [](double nv, const std::vector<double>& q) { return q[0] + q[1] * std::exp(q[2] * nv); };
    const LeastSquaresFit g = fit_least_squares("direct", model, x, y, {kInvK0, kA, kBeta});
    EXPECT_NEAR(f.inv_k0, g.parameters[0], 1e-6);
    EXPECT_NEAR(f.a, g.parameters[1], 1e-6);
    EXPECT_NEAR(f.beta, g.parameters[2], 1e-9);
    EXPECT_NEAR(f.inv_k0_error, g.errors[0], 1e-3 * g.errors[0]);
    EXPECT_NEAR(f.a_error, g.errors[1], 1e-3 * g.errors[1]);
    EXPECT_NEAR(f.beta_error, g.errors[2], 1e-3 * g.errors[2]);
    EXPECT_NEAR(f.covariance[1 * 3 + 2], g.covariance[1 * 3 + 2], 1e-3 * std::abs(g.covariance[1 * 3 + 2]));
}

TEST(FitInverseKLaw, WeightedBySeedsCoversTheTruth) {
    // 3 seeds, sd 0.01 at every point (sigma = 0.0058); noise one sigma.
    std::vector<StudyPoint> p;
    const double sd = 0.01, sem = sd / std::sqrt(3.0);
    for (std::size_t i = 0; i < kNVoid.size(); ++i)
        p.push_back({kNVoid[i], law(kNVoid[i]) + sem * wiggle(i + 3), sd, 3});
    const InverseKLawFit f = fit_inverse_k_law(p);
    EXPECT_TRUE(f.weighted);
    EXPECT_LT(std::abs(f.inv_k0 - kInvK0), kSigmas * f.inv_k0_error);
    EXPECT_LT(std::abs(f.a - kA), kSigmas * f.a_error);
    EXPECT_LT(std::abs(f.beta - kBeta), kSigmas * f.beta_error);
    // One seed at one point: unweighted, the same points otherwise.
    p[2] = {p[2].x, p[2].mean, 0.0, 1};
    EXPECT_FALSE(fit_inverse_k_law(p).weighted);
}

TEST(FitInverseKLaw, NormalisedToTheMaximumScalesInvK0AndAOnly) {
    // Fig. 6 plots (1/k) / (1/k)^max: dividing y by c divides inv_k0 and A by c, beta unchanged
    // (study_fits.hpp).
    std::vector<StudyPoint> p, q;
    for (std::size_t i = 0; i < kNVoid.size(); ++i) p.push_back({kNVoid[i], law(kNVoid[i]) + 0.003 * wiggle(i), 0, 1});
    const double c = law(1000);
    for (const StudyPoint& s : p) q.push_back({s.x, s.mean / c, 0, 1});
    const InverseKLawFit f = fit_inverse_k_law(p), g = fit_inverse_k_law(q);
    EXPECT_NEAR(g.inv_k0, f.inv_k0 / c, 1e-6);
    EXPECT_NEAR(g.a, f.a / c, 1e-6);
    EXPECT_NEAR(g.beta, f.beta, 1e-9);
    EXPECT_NEAR(g.r2, f.r2, 1e-9);
}

TEST(FitInverseKLaw, ImposesNoSign) {
    // A rise towards an asymptote from below (A < 0) and a growth (beta > 0) are recovered too.
    std::vector<StudyPoint> rise, grow;
    for (double nv : kNVoid) {
        rise.push_back({nv, 0.5 - 0.2 * std::exp(-3e-4 * nv), 0, 1});
        grow.push_back({nv, 0.1 + 0.05 * std::exp(1e-4 * nv), 0, 1});
    }
    const InverseKLawFit r = fit_inverse_k_law(rise), g = fit_inverse_k_law(grow);
    EXPECT_NEAR(r.inv_k0, 0.5, 1e-7);
    EXPECT_NEAR(r.a, -0.2, 1e-7);
    EXPECT_NEAR(r.beta, -3e-4, 1e-10);
    EXPECT_NEAR(g.inv_k0, 0.1, 1e-6);
    EXPECT_NEAR(g.a, 0.05, 1e-6);
    EXPECT_NEAR(g.beta, 1e-4, 1e-9);
}

TEST(FitInverseKLaw, DegenerateInputThrowsNamingTheFit) {
    const std::string name = "fit_inverse_k_law";
    // 3 points and no seed spread: three parameters, no degree of freedom for their errors.
    expect_numerical_error([] { fit_inverse_k_law({{1000, law(1000), 0, 1}, {2000, law(2000), 0, 1}, {4000, law(4000), 0, 1}}); },
                           name, "3 points");
    expect_numerical_error([] { fit_inverse_k_law({{1000, 0.4, 0.01, 3}, {2000, 0.3, 0.01, 3}}); }, name);
    expect_numerical_error(
        [] { fit_inverse_k_law({{1000, 0.4, 0, 1}, {1000, 0.3, 0, 1}, {1000, 0.3, 0, 1}, {1000, 0.2, 0, 1}}); }, name,
        "same N_V");
    expect_numerical_error(
        [] { fit_inverse_k_law({{1000, 0.3, 0, 1}, {2000, 0.3, 0, 1}, {4000, 0.3, 0, 1}, {8000, 0.3, 0, 1}}); }, name,
        "same 1/k");
    expect_numerical_error(
        [] { fit_inverse_k_law({{1000, NAN, 0, 1}, {2000, 0.3, 0, 1}, {4000, 0.2, 0, 1}, {8000, 0.1, 0, 1}}); }, name,
        "not finite");
    // A step within the first interval of N_V: no exponential these points resolve.
    expect_numerical_error(
        [] {
            fit_inverse_k_law(
                {{1000, 1.0, 0, 1}, {2000, 0.2, 0, 1}, {4000, 0.2, 0, 1}, {8000, 0.2 + 1e-9, 0, 1}, {16000, 0.2, 0, 1}});
        },
        name);
    // With seed spread 3 points suffice (the sigmas give the error scale): exact interpolation.
    const InverseKLawFit f =
        fit_inverse_k_law({{1000, law(1000), 0.01, 3}, {4000, law(4000), 0.01, 3}, {16000, law(16000), 0.01, 3}});
    EXPECT_TRUE(f.weighted);
    EXPECT_NEAR(f.beta, kBeta, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// a_extremes: Fig. 7.

// Truth: a^max(Phi) = -1.5 Phi + 1.2 and a^min(Phi) = -0.5 Phi + 0.6 cross where
// -1.5 P + 1.2 = -0.5 P + 0.6, i.e. Phi_0 = 0.6, a_0 = 0.3 (METHOD.md s.4.4: the range closes near
// 0.6). Delta a = a^max - a^min = -1.0 Phi + 0.6. Within a Phi_S, a falls with N_V from a^max at
// N_V = 1000 to a^min at 8000 through the fractions 1, 0.6, 0.2, 0 of the range.
double a_max_true(double phi) { return -1.5 * phi + 1.2; }
double a_min_true(double phi) { return -0.5 * phi + 0.6; }
const std::vector<double> kPhi{0.40, 0.45, 0.50, 0.55};
const std::vector<double> kNv{1000, 2000, 4000, 8000};
const std::vector<double> kFraction{1.0, 0.6, 0.2, 0.0};

std::vector<ASeries> a_series(double noise, double sd, std::size_t n) {
    std::vector<ASeries> s;
    std::size_t k = 0;
    for (double phi : kPhi) {
        ASeries se{phi, {}};
        for (std::size_t i = 0; i < kNv.size(); ++i) {
            const double a = a_min_true(phi) + (a_max_true(phi) - a_min_true(phi)) * kFraction[i];
            se.points.push_back({kNv[i], a + noise * wiggle(k++), sd, n});
        }
        s.push_back(se);
    }
    return s;
}

TEST(AExtremes, RecoversExactLinesAndTheirIntersection) {
    std::vector<ASeries> s = a_series(0.0, 0.0, 1);
    std::swap(s[0], s[2]);  // given in any order; results in increasing Phi_S
    const AExtremesFit f = a_extremes(s);
    ASSERT_EQ(f.maxima.size(), 4u);
    EXPECT_DOUBLE_EQ(f.maxima[0].volume_fraction, 0.40);
    EXPECT_DOUBLE_EQ(f.maxima[0].point.x, 1000);  // a falls with N_V: its max at the smallest N_V
    EXPECT_DOUBLE_EQ(f.minima[0].point.x, 8000);
    EXPECT_NEAR(f.a_max.slope, -1.5, 1e-12);
    EXPECT_NEAR(f.a_max.intercept, 1.2, 1e-12);
    EXPECT_NEAR(f.a_min.slope, -0.5, 1e-12);
    EXPECT_NEAR(f.a_min.intercept, 0.6, 1e-12);
    EXPECT_NEAR(f.delta_a.slope, -1.0, 1e-12);
    EXPECT_NEAR(f.delta_a.intercept, 0.6, 1e-12);
    EXPECT_NEAR(f.volume_fraction_0, 0.6, 1e-12);
    EXPECT_NEAR(f.a_0, 0.3, 1e-12);
    EXPECT_FALSE(f.a_max.weighted);  // one seed
    ASSERT_TRUE(f.intersection_errors.has_value());  // 4 Phi_S: 2 degrees of freedom per line
    EXPECT_NEAR(f.intersection_errors->volume_fraction, 0.0, 1e-9);  // exact lines: no scatter
}

TEST(AExtremes, TakesTheExtremesOfANotTheEndsOfTheSweep) {
    std::vector<ASeries> s = a_series(0.0, 0.0, 1);
    // At Phi_S = 0.45 make N_V = 2000 the largest a and N_V = 4000 the smallest (seed noise).
    s[1].points[1].mean = a_max_true(0.45) + 0.01;
    s[1].points[2].mean = a_min_true(0.45) - 0.01;
    const AExtremesFit f = a_extremes(s);
    EXPECT_DOUBLE_EQ(f.maxima[1].point.x, 2000);
    EXPECT_DOUBLE_EQ(f.maxima[1].point.mean, a_max_true(0.45) + 0.01);
    EXPECT_DOUBLE_EQ(f.minima[1].point.x, 4000);
}

TEST(AExtremes, NoisyWithSeedsCoversTheTruth) {
    // 3 seeds, sd 0.015 (sigma 0.0087), noise about one sigma.
    const double sd = 0.015;
    const AExtremesFit f = a_extremes(a_series(sd / std::sqrt(3.0), sd, 3));
    EXPECT_TRUE(f.a_max.weighted);
    EXPECT_TRUE(f.delta_a.weighted);
    ASSERT_TRUE(f.a_max.errors && f.a_min.errors && f.delta_a.errors && f.intersection_errors);
    EXPECT_LT(std::abs(f.a_max.slope + 1.5), kSigmas * f.a_max.errors->slope);
    EXPECT_LT(std::abs(f.a_min.slope + 0.5), kSigmas * f.a_min.errors->slope);
    EXPECT_LT(std::abs(f.delta_a.slope + 1.0), kSigmas * f.delta_a.errors->slope);
    EXPECT_LT(std::abs(f.delta_a.intercept - 0.6), kSigmas * f.delta_a.errors->intercept);
    EXPECT_GT(f.intersection_errors->volume_fraction, 0.0);
    EXPECT_LT(std::abs(f.volume_fraction_0 - 0.6), kSigmas * f.intersection_errors->volume_fraction);
    EXPECT_LT(std::abs(f.a_0 - 0.3), kSigmas * f.intersection_errors->a);
}

TEST(AExtremes, IntersectionErrorsMatchFirstOrderPropagationOfThePoints) {
    // Two Phi_S with seeds: each line goes through its two extreme points exactly, so (Phi_0, a_0)
    // is a function of the four extreme means a_j, each with sigma_j = sd_j / sqrt(n). First-order
    // propagation var = sum (d/da_j)^2 sigma_j^2 (cov likewise), with the derivatives taken here by
    // central differences of a_extremes' own point estimates: independent of its error algebra.
    // The a^max points have sd 0.02, the a^min points 0.05, so the two lines' contributions differ
    // (with equal sds they would be equal and a swap of the lines' roles would go unseen).
    const double sd_max = 0.02, sd_min = 0.05;
    const std::array<double, 4> sigma{sd_max / std::sqrt(2.0), sd_min / std::sqrt(2.0), sd_max / std::sqrt(2.0),
                                      sd_min / std::sqrt(2.0)};
    auto make = [&](const std::array<double, 4>& a) {
        // a = {a^max(0.4), a^min(0.4), a^max(0.5), a^min(0.5)}; the middle N_V lies between.
        std::vector<ASeries> s{
            {0.4, {{1000, a[0], sd_max, 2}, {4000, 0.5 * (a[0] + a[1]), 0.03, 2}, {8000, a[1], sd_min, 2}}},
            {0.5, {{1000, a[2], sd_max, 2}, {4000, 0.5 * (a[2] + a[3]), 0.03, 2}, {8000, a[3], sd_min, 2}}}};
        return a_extremes(s);
    };
    const std::array<double, 4> a0{a_max_true(0.4), a_min_true(0.4), a_max_true(0.5), a_min_true(0.5)};
    const AExtremesFit f = make(a0);
    ASSERT_TRUE(f.intersection_errors.has_value());
    EXPECT_NEAR(f.volume_fraction_0, 0.6, 1e-12);
    double var_phi = 0, var_a = 0, cov = 0;
    const double h = 1e-6;
    for (int j = 0; j < 4; ++j) {
        std::array<double, 4> up = a0, down = a0;
        up[j] += h;
        down[j] -= h;
        const AExtremesFit fu = make(up), fd = make(down);
        const double dphi = (fu.volume_fraction_0 - fd.volume_fraction_0) / (2 * h);
        const double da = (fu.a_0 - fd.a_0) / (2 * h);
        var_phi += dphi * dphi * sigma[j] * sigma[j];
        var_a += da * da * sigma[j] * sigma[j];
        cov += dphi * da * sigma[j] * sigma[j];
    }
    EXPECT_NEAR(f.intersection_errors->volume_fraction, std::sqrt(var_phi), 1e-6 * std::sqrt(var_phi));
    EXPECT_NEAR(f.intersection_errors->a, std::sqrt(var_a), 1e-6 * std::sqrt(var_a));
    EXPECT_NEAR(f.intersection_errors->covariance, cov, 1e-6 * std::abs(cov));
    // Delta a's sigma at each Phi_S is hypot(sigma_max, sigma_min); its two-point slope error is
    // sqrt(2 (sigma_max^2 + sigma_min^2)) / 0.1.
    ASSERT_TRUE(f.delta_a.errors.has_value());
    EXPECT_NEAR(f.delta_a.errors->slope, std::sqrt(2.0 * (sigma[0] * sigma[0] + sigma[1] * sigma[1])) / 0.1, 1e-9);
}

TEST(AExtremes, TwoVolumeFractionsWithOneSeedGiveTheLinesWithoutErrors) {
    std::vector<ASeries> s = a_series(0.0, 0.0, 1);
    s.resize(2);  // Phi_S = 0.40 and 0.45
    const AExtremesFit f = a_extremes(s);
    EXPECT_NEAR(f.volume_fraction_0, 0.6, 1e-12);
    EXPECT_NEAR(f.a_0, 0.3, 1e-12);
    EXPECT_FALSE(f.a_max.errors.has_value());
    EXPECT_FALSE(f.intersection_errors.has_value());  // undetermined, not reported as zero
}

TEST(AExtremes, DegenerateInputThrowsNamingTheFit) {
    const std::string name = "a_extremes";
    std::vector<ASeries> s = a_series(0.0, 0.0, 1);
    expect_numerical_error([&] { a_extremes({s[0]}); }, name, "two or more");
    expect_numerical_error([&] { a_extremes({}); }, name);
    expect_numerical_error([&] { a_extremes({s[0], s[0]}); }, name, "appears in two series");
    expect_numerical_error([&] { a_extremes({s[0], ASeries{0.5, {}}}); }, name, "no points");
    {
        std::vector<ASeries> t = s;
        t[1].points[0].mean = NAN;
        expect_numerical_error([&] { a_extremes(t); }, name, "not finite");
    }
    {
        // One N_V per Phi_S: a^max = a^min, the lines coincide.
        std::vector<ASeries> t;
        for (double phi : kPhi) t.push_back({phi, {{1000, a_max_true(phi), 0, 1}}});
        expect_numerical_error([&] { a_extremes(t); }, name, "parallel (slopes");
    }
    {
        // Range of a the same at every Phi_S: parallel lines 0.2 apart never meet.
        std::vector<ASeries> t;
        for (double phi : kPhi) t.push_back({phi, {{1000, a_max_true(phi), 0, 1}, {8000, a_max_true(phi) - 0.2, 0, 1}}});
        expect_numerical_error([&] { a_extremes(t); }, name, "parallel (slopes");
    }
}

}  // namespace
