// Two-sphere collisions against the analytic linear-spring solution, and the shear spring.
#include <gtest/gtest.h>

#include <cmath>

#include "engine_fixture.hpp"

using namespace packlab;
using namespace packlab::testing;

namespace {
Engine head_on(double v, double safety) {
    EngineConfig c = one_species(20.0);
    c.safety = safety;
    c.sort_spatially = false;
    State s;
    s.add(1, 0, 8.0, 10.0, 10.0, 1.0, 1.0);
    s.add(2, 0, 11.0, 10.0, 10.0, 1.0, 1.0);
    s.vx = {v, -v};
    return Engine(c, s);
}

struct Collision { double t_in = -1, t_out = -1; };

// Steps until the pair has touched and separated again.
Collision collide(Engine& e, int max_steps) {
    Collision c;
    for (int step = 0; step < max_steps && c.t_out < 0; ++step) {
        e.run(1);
        const bool touching = e.diagnostics().contacts > 0;
        if (touching && c.t_in < 0) c.t_in = e.time();
        if (!touching && c.t_in >= 0) c.t_out = e.time();
    }
    return c;
}
}  // namespace

// A linear spring K between masses m_i, m_j is a harmonic oscillator of reduced mass
// m_eff = m_i m_j / (m_i + m_j): the contact lasts half a period, pi sqrt(m_eff / K), and, with no
// damping, the spheres separate with the speed they came in (coefficient of restitution 1).
TEST(TwoSpheres, HeadOnContactDurationAndRestitution) {
    const double v = 0.01;
    Engine e = head_on(v, 0.01);
    const double dt = e.time_step();
    const double m_eff = 0.5, K = 0.5;  // unit masses; k = 1 per particle in series
    const double expected = pi * std::sqrt(m_eff / K);
    const Collision col = collide(e, 100000);
    ASSERT_GT(col.t_in, 0);
    ASSERT_GT(col.t_out, 0);
    // Contact start and end are each resolved to one step.
    EXPECT_NEAR(col.t_out - col.t_in, expected, 2.0 * dt);
    // Speeds after separation: restitution 1 to O(dt) (the force switches on/off within a step).
    const auto& s = e.state();
    const double rel = s.id[0] == 1 ? s.vx[1] - s.vx[0] : s.vx[0] - s.vx[1];
    EXPECT_NEAR(rel / (2.0 * v), 1.0, 5e-3);
    EXPECT_NEAR(s.vx[0] + s.vx[1], 0.0, 1e-15);  // momentum
}

TEST(TwoSpheres, SmallerStepConvergesOnTheAnalyticDuration) {
    // The error of the measured duration must shrink with the step: a wrong stiffness would not.
    for (double safety : {0.05, 0.005}) {
        Engine e = head_on(0.01, safety);
        const Collision col = collide(e, 200000);
        EXPECT_NEAR(col.t_out - col.t_in, pi, 2.0 * e.time_step()) << "safety " << safety;
    }
}

// Viscous normal damping F = -gamma_n m_eff v_n: a damped oscillator; the rebound speed ratio
// is exp(-gamma_n t_c / 2) with t_c = pi / sqrt(K/m_eff - gamma_n^2/4) (e.g. Schwager and Poschel).
TEST(TwoSpheres, ViscousNormalDampingGivesTheAnalyticRestitution) {
    EngineConfig c = one_species(20.0);
    const double gamma = 0.2;
    c.laws[0].viscous_normal = gamma;
    c.safety = 0.002;
    c.sort_spatially = false;
    State s;
    s.add(1, 0, 8.0, 10.0, 10.0, 1.0, 1.0);
    s.add(2, 0, 11.0, 10.0, 10.0, 1.0, 1.0);
    s.vx = {0.01, -0.01};
    Engine e(c, s);
    ASSERT_GT(collide(e, 400000).t_out, 0);
    const double omega0sq = 0.5 / 0.5;
    const double tc = pi / std::sqrt(omega0sq - gamma * gamma / 4.0);
    const double expected = std::exp(-gamma * tc / 2.0);
    const double rel = std::fabs(e.state().vx[0] - e.state().vx[1]) / 0.02;
    EXPECT_NEAR(rel, expected, 5e-3);
}

// The shear spring: with a relative tangential speed u, the shear force grows as K_s u t until it
// reaches the Coulomb limit mu F_n, and stays there while sliding.
TEST(ShearSpring, GrowsElasticallyThenSlidesAtTheCoulombLimit) {
    const double ks = 0.5, mu = 0.3;
    EngineConfig c = one_species(20.0, 1.0, ks, mu);
    c.safety = 0.01;
    c.sort_spatially = false;
    State s;
    // Overlap 0.01 along x; particle 1 moves +z, particle 2 -z.
    s.add(1, 0, 9.0, 10.0, 10.0, 1.0, 1.0);
    s.add(2, 0, 10.99, 10.0, 10.0, 1.0, 1.0);
    s.vz = {0.001, -0.001};
    Engine e(c, s);
    ASSERT_TRUE(e.has_shear());
    ASSERT_TRUE(e.state().has_rotation());
    const double dt = e.time_step();
    e.run(1);
    // After one step: F_s = -K_s (series: ks/2) * (2u) * dt on particle 1, along z.
    const double Ks = ks / 2.0;
    const std::size_t one = e.state().id[0] == 1 ? 0 : 1;
    EXPECT_NEAR(e.state().fz[one], -Ks * 0.002 * dt, 1e-12 * Ks * 0.002 * dt + 1e-18);
    // Keep pushing: the tangential force never exceeds mu |F_n| and ends on it.
    double worst = 0.0;
    for (int k = 0; k < 3000 && e.diagnostics().contacts > 0; ++k) {
        e.run(1);
        const auto& st = e.state();
        const double fn = std::fabs(st.fx[one]);
        const double ft = std::hypot(st.fy[one], st.fz[one]);
        if (fn > 0) worst = std::max(worst, ft / (mu * fn));
    }
    EXPECT_LE(worst, 1.0 + 1e-6);
    EXPECT_GT(worst, 0.99);  // it did reach sliding
}

TEST(ShearSpring, FrictionlessSceneAllocatesNoHistoryOrRotation) {
    EngineConfig c = one_species(20.0, 1.0, 0.5, 0.0);  // shear stiffness but mu = 0
    State s;
    s.add(1, 0, 9.0, 10.0, 10.0, 1.0, 1.0);
    s.add(2, 0, 10.9, 10.0, 10.0, 1.0, 1.0);
    Engine e(c, s);
    EXPECT_FALSE(e.has_shear());
    EXPECT_FALSE(e.state().has_rotation());
    EXPECT_TRUE(e.state().wx.empty());
    EXPECT_EQ(e.history_slots(), 0u);
    c.laws[0].friction = 0.5;
    Engine f(c, s);
    EXPECT_TRUE(f.has_shear());
    EXPECT_GT(f.history_slots(), 0u);
}
