// Hard cases of the void expansion method (issue 7): near jamming, more voids than the method
// allows, a 1e5 stiffness contrast, tiny initial voids, SI against reduced units, and the packing's
// independence of the Verlet skin and the thread count. Each run is small (a few hundred particles,
// a few thousand steps) so that the whole label stays within the CI budget.
#include <gtest/gtest.h>

#include <omp.h>

#include <cmath>
#include <fmt/format.h>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "../common/vem_harness.hpp"
#include "packlab/box.hpp"
#include "packlab/units.hpp"

using namespace packlab;
using namespace packlab::testing;

namespace {

// A [protocol] table for VEM; `keys` are extra "key = value" lines.
std::string vem_scene(int n_s, int n_v, double phi, const std::string& keys, const std::string& sections = "") {
    return fmt::format("[protocol]\nname = \"vem\"\nn_structural = {}\nn_void = {}\nvolume_fraction = {}\n{}{}", n_s,
                       n_v, phi, keys, sections);
}

// Overlaps and CN of a structural packing, by brute force over all pairs with the minimum image
// (independent of the engine's and the coordination module's cell lists): delta = r_i + r_j - d
// for the pairs with d < r_i + r_j, as fractions of the diameter 2 r_S (METHOD.md s.3.5).
struct Overlaps {
    double cn = 0, mean = 0, max = 0;
    bool finite = true;
};
Overlaps brute_force_overlaps(const Packing& p, double r_s) {
    Overlaps o;
    const PeriodicBox box(p.box_edge);
    std::size_t contacts = 0;
    double sum = 0.0;
    for (const auto& a : p.particles)
        o.finite = o.finite && std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z) && std::isfinite(a.radius);
    for (std::size_t i = 0; i < p.particles.size(); ++i)
        for (std::size_t j = i + 1; j < p.particles.size(); ++j) {
            const auto &a = p.particles[i], &b = p.particles[j];
            const double dx = box.image(box.wrap(a.x) - box.wrap(b.x)), dy = box.image(box.wrap(a.y) - box.wrap(b.y)),
                         dz = box.image(box.wrap(a.z) - box.wrap(b.z));
            const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
            if (d >= a.radius + b.radius) continue;
            ++contacts;
            const double f = (a.radius + b.radius - d) / (2.0 * r_s);
            sum += f;
            o.max = std::max(o.max, f);
        }
    o.cn = 2.0 * static_cast<double>(contacts) / static_cast<double>(p.particles.size());
    if (contacts > 0) o.mean = sum / static_cast<double>(contacts);
    return o;
}

// The rows of history.csv as fields, header dropped.
std::vector<std::vector<std::string>> history_rows(const std::string& csv) {
    std::vector<std::vector<std::string>> rows;
    std::istringstream in(csv);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line.substr(0, 6), "stage,");
    while (std::getline(in, line)) {
        std::vector<std::string> f;
        std::stringstream ls(line);
        for (std::string cell; std::getline(ls, cell, ',');) f.push_back(cell);
        rows.push_back(f);
    }
    return rows;
}
constexpr int col_stage = 0, col_index = 1, col_void_r = 2, col_cn = 4, col_max_overlap = 6, col_steps = 9,
              col_time_step = 10;

// The automatic time step (METHOD.md s.2): safety x the smallest critical step sqrt(m_eff / K_n)
// over the pair types S-S, S-V and V-V, with the lightest particle of each species and the series
// stiffness K = k_i k_j / (k_i + k_j); with friction also sqrt(0.4 m_eff / K_s) (rotation about the
// contact). Reduced units: r_S = 1, m_S = 1 at full size (mass = r^3 x density ratio), k_n,S = 1.
double expected_time_step(double r_struct, double r_void, double density_ratio, double kn_ratio, double ks_s,
                          double ks_v, bool shear, double safety = 0.2) {
    const double m[2] = {r_struct * r_struct * r_struct, density_ratio * r_void * r_void * r_void};
    const double kn[2] = {1.0, kn_ratio}, ks[2] = {ks_s, ks_v};
    double critical = INFINITY;
    for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b) {
            const double m_eff = m[a] * m[b] / (m[a] + m[b]);
            critical = std::min(critical, std::sqrt(m_eff / (kn[a] * kn[b] / (kn[a] + kn[b]))));
            if (shear) critical = std::min(critical, std::sqrt(0.4 * m_eff / (ks[a] * ks[b] / (ks[a] + ks[b]))));
        }
    return safety * critical;
}

// The SI unit of time of a VEM scene: sqrt(m_S / k_n,S) (METHOD.md s.2).
double time_unit(double r_s = 2.5e-7, double rho_s = 3690.0, double kn_s = 1e3) {
    return std::sqrt(4.0 / 3.0 * pi * r_s * r_s * r_s * rho_s / kn_s);
}

bool has_warning(const std::string& run_json, const std::string& needle) {
    const auto at = run_json.find("\"warnings\": [");
    return at != std::string::npos && run_json.find(needle, at) != std::string::npos;
}

void expect_reported_overlaps_match(const VemOutcome& o) {
    // run.json's result must be the packing's own numbers, and the method's limits (mean 2 %,
    // max 5 % of d_S, METHOD.md s.3.5) must be flagged whenever they are passed.
    const Overlaps b = brute_force_overlaps(o.result, 2.5e-7);
    ASSERT_TRUE(b.finite);
    EXPECT_EQ(o.run_json.find("null"), std::string::npos) << "a NaN or Inf in run.json";
    EXPECT_NEAR(json_value(o.run_json, "cn"), b.cn, 1e-12);
    EXPECT_NEAR(json_value(o.run_json, "mean_overlap"), b.mean, 1e-9);
    EXPECT_NEAR(json_value(o.run_json, "max_overlap"), b.max, 1e-9);
    EXPECT_EQ(b.mean > 0.02, has_warning(o.run_json, "mean structural overlap")) << o.run_json;
    EXPECT_EQ(b.max > 0.05, has_warning(o.run_json, "maximum structural overlap")) << o.run_json;
}

}  // namespace

// 1. Phi_S = 0.60 with N_V = 500: next to jamming (random close packing 0.64). The run must end
// with finite numbers and report its overlaps truthfully, and, because the method's range of
// heterogeneity closes near Phi_S = 0.6 (METHOD.md s.4.4), say so in run.json.
TEST(HardVem, NearJammingAtPhi060IsFiniteReportsOverlapsAndWarns) {
    const VemOutcome o = run_vem_scene(
        fresh_dir("hard_vem", "jam"),
        vem_scene(500, 500, 0.60, "steps_per_cycle = 2000\nblowup_steps = 5\nblowup_relax_steps = 1000\n"
                                  "max_cycles = 40\nseed = 2\n"));
    ASSERT_EQ(o.result.particles.size(), 500u);
    expect_reported_overlaps_match(o);
    // Overlaps stay within what the method tolerates (METHOD.md s.3.5: a mean of about 2 % and a
    // maximum of 4-5 % of d_S), even next to jamming: the structure settles into contacts, it is
    // not crushed. This run (deterministic: seed 2, bit-identical for any thread count) measures a
    // mean of 0.92 % and a maximum of 3.3 %; a blown-up or under-relaxed run passes 5 %.
    EXPECT_LT(json_value(o.run_json, "max_overlap"), 0.05);
    EXPECT_LT(json_value(o.run_json, "mean_overlap"), 0.02);
    EXPECT_TRUE(has_warning(o.run_json, "near jamming")) << o.run_json;
    // Either the target (interpolated to 5.78 at 0.6, METHOD.md s.3.4) was reached or run.json says it was not.
    if (json_value(o.run_json, "cn") < 4.7 + 0.2 * 1.3 / 0.24) {
        EXPECT_TRUE(has_warning(o.run_json, "was not reached"));
    }
    std::cout << "Phi_S = 0.6: CN " << json_value(o.run_json, "cn") << ", mean overlap "
              << json_value(o.run_json, "mean_overlap") << ", max " << json_value(o.run_json, "max_overlap") << "\n";
}

// 2. N_V = 2.5 N_S at Phi_S = 0.4, beyond the method's limit: the paper (and the LAMMPS trial of
// METHOD.md s.3) reach a maximum overlap of ~6 % of d_S already at N_V = 2 N_S, above the 4-5 %
// the method tolerates. The high overlap must be in run.json and in its warnings, not hidden.
TEST(HardVem, MoreVoidsThanTheMethodAllowsReportHighOverlap) {
    const VemOutcome o = run_vem_scene(
        fresh_dir("hard_vem", "many"),
        vem_scene(400, 1000, 0.40, "steps_per_cycle = 2000\nblowup_steps = 5\nblowup_relax_steps = 1000\n"
                                   "max_cycles = 40\nseed = 2\n"));
    expect_reported_overlaps_match(o);
    const double max_overlap = json_value(o.run_json, "max_overlap");
    EXPECT_GT(max_overlap, 0.04) << "beyond N_V = 2 N_S the overlap should pass the method's 4-5 % limit";
    EXPECT_TRUE(has_warning(o.run_json, "beyond the method's limit")) << o.run_json;
    EXPECT_NE(o.log.find("warning: maximum structural overlap"), std::string::npos) << o.log;
    std::cout << "N_V = 2.5 N_S: mean overlap " << json_value(o.run_json, "mean_overlap") << ", max " << max_overlap
              << " of d_S\n";
}

// 3. A stiffness contrast of 1e5 between the species (voids 1e8 N/m against 1e3 N/m) with the
// paper's shear/normal ratio of 1e-5 for both (k_s = 1e-2 and 1e3 N/m) and friction, so that shear
// springs and rotations are built: every stage's time step must follow the stiffest, lightest
// pair (the analytic formula, per history row as the radii change), and the run must stay finite
// and report what it could not do.
TEST(HardVem, StiffnessContrast1e5SetsTheTimeStepOfEveryStage) {
    const VemOutcome o = run_vem_scene(
        fresh_dir("hard_vem", "stiff"),
        vem_scene(150, 150, 0.40,
                  "normal_stiffness_void = 1e8\nshear_stiffness_void = 1e3\nshear_stiffness_structural = 1e-2\n"
                  "friction = 0.3\nsteps_per_cycle = 500\nblowup_steps = 4\nblowup_relax_steps = 800\n"
                  "max_cycles = 6\nseed = 3\n"));
    expect_reported_overlaps_match(o);
    const auto rows = history_rows(o.history);
    ASSERT_EQ(rows.size(), 4u + 6u);
    for (const auto& r : rows) {
        ASSERT_GE(r.size(), 11u);
        const bool blowup = r[col_stage] == "blowup";
        const double r_struct = blowup ? (std::stod(r[col_index]) + 1.0) / 5.0 : 1.0;
        const double expected = expected_time_step(r_struct, std::stod(r[col_void_r]), 369.0 / 3690.0, 1e8 / 1e3,
                                                   1e-2 / 1e3, 1e3 / 1e3, true) * time_unit();
        EXPECT_NEAR(std::stod(r[col_time_step]) / expected, 1.0, 1e-12) << r[col_stage] << " " << r[col_index];
        EXPECT_TRUE(std::isfinite(std::stod(r[col_cn])) && std::isfinite(std::stod(r[col_max_overlap])));
    }
    // The stiff voids make the step ~300x smaller than the structure's own, so 500 steps are far
    // from one structural contact: the run must say its structure is not relaxed.
    EXPECT_TRUE(has_warning(o.run_json, "no time to relax")) << o.run_json;
}

// 4. Initial voids of 1e-3 r_S (void mass 0.1 x 1e-9 = 1e-10 of a structural particle): the time
// step starts ~1e-5 of the structure's and must grow with the voids as (r_V)^(3/2); r_V must advance
// by exactly r_V0 per cycle within the bounded number of steps, nothing may become non-finite, and
// run.json must say that the target was not reached and that the structure had no time to relax.
TEST(HardVem, TinyInitialVoidsAdaptTheStepAndProgressWithoutStalling) {
    const double r_v0 = 1e-3;
    const int cycles = 30, steps = 300, blowups = 4, relax = 800;
    const VemOutcome o = run_vem_scene(
        fresh_dir("hard_vem", "tiny"),
        vem_scene(150, 150, 0.40,
                  fmt::format("initial_void_radius = {}\nsteps_per_cycle = {}\nblowup_steps = {}\n"
                              "blowup_relax_steps = {}\nmax_cycles = {}\nseed = 3\n",
                              r_v0, steps, blowups, relax, cycles)));
    expect_reported_overlaps_match(o);
    const auto rows = history_rows(o.history);
    ASSERT_EQ(rows.size(), static_cast<std::size_t>(blowups + cycles));
    double previous_dt = 0.0;
    for (std::size_t k = 0; k < rows.size(); ++k) {
        const auto& r = rows[k];
        const bool blowup = r[col_stage] == "blowup";
        const double c = blowup ? 0.0 : std::stod(r[col_index]);
        const double r_void = std::stod(r[col_void_r]);
        EXPECT_NEAR(r_void, (c + 1.0) * r_v0, 1e-15) << k;  // r_V = (c + 1) r_V0 (METHOD.md s.3.3)
        const double r_struct = blowup ? (std::stod(r[col_index]) + 1.0) / (blowups + 1.0) : 1.0;
        const double expected =
            expected_time_step(r_struct, r_void, 0.1, 0.1, 1e-5, 1e-4, false) * time_unit();
        const double dt = std::stod(r[col_time_step]);
        EXPECT_NEAR(dt / expected, 1.0, 1e-12) << k;
        if (!blowup) {
            EXPECT_GT(dt, previous_dt) << k;  // grows with the voids
        }
        previous_dt = dt;
        // Bounded: exactly the steps the scene asks for, no more.
        EXPECT_EQ(std::stoll(r[col_steps]), blowup ? relax * (k + 1) : blowups * relax + steps * static_cast<long long>(c));
    }
    // The first step is set by the 1e-10 void: 0.2 sqrt(m_eff / K) with the V-V pair, ~6e-6 reduced.
    EXPECT_NEAR(std::stod(rows[0][col_time_step]) / time_unit(), 0.2 * std::sqrt(0.5e-10 / 0.05), 1e-12);
    EXPECT_TRUE(has_warning(o.run_json, "max_cycles = 30 was hit")) << o.run_json;
    EXPECT_TRUE(has_warning(o.run_json, "no time to relax")) << o.run_json;
}

// 9. The paper's SI scale (r_S = 2.5e-7 m, m_S = 2.4e-16 kg, k_n = 1e3 N/m, steps ~1e-11 to 1e-10 s)
// and the same scene in reduced numbers (r_S = 1 m, rho_S = 1, k_n = 1; voids 0.1 of each) are
// one problem: VEM computes in reduced units formed as ratios to the structural species (369/3690
// and 0.1/1 round to the same double, as do 1e2/1e3 and 0.1/1), so the reduced trajectories are
// the same bits and the SI packing is the reduced one times r_S, the multiplication the protocol
// itself does when it writes SI.
TEST(HardVem, SiAndReducedUnitsGiveTheBitIdenticalPacking) {
    const std::string common = "steps_per_cycle = 1000\nblowup_steps = 3\nblowup_relax_steps = 600\nseed = 5\n";
    const VemOutcome si = run_vem_scene(
        fresh_dir("hard_vem", "si"),
        vem_scene(150, 150, 0.40, common + "radius_structural = 2.5e-7\ndensity_structural = 3690.0\n"
                                  "normal_stiffness_structural = 1e3\ndensity_void = 369.0\nnormal_stiffness_void = 1e2\n"));
    const VemOutcome reduced = run_vem_scene(
        fresh_dir("hard_vem", "reduced"),
        vem_scene(150, 150, 0.40, common + "radius_structural = 1.0\ndensity_structural = 1.0\n"
                                  "normal_stiffness_structural = 1.0\ndensity_void = 0.1\nnormal_stiffness_void = 0.1\n"));
    // The SI run's steps are near the paper's (1e-11 .. 1e-10 s), its mass near 1e-16 kg.
    EXPECT_NEAR(4.0 / 3.0 * pi * std::pow(2.5e-7, 3) * 3690.0, 2.415e-16, 1e-19);
    for (const auto& r : history_rows(si.history)) {
        EXPECT_GT(std::stod(r[col_time_step]), 1e-12);
        EXPECT_LT(std::stod(r[col_time_step]), 1e-9);
    }
    ASSERT_EQ(si.result.particles.size(), reduced.result.particles.size());
    ASSERT_EQ(si.result.particles.size(), 150u);
    for (std::size_t i = 0; i < si.result.particles.size(); ++i) {
        const auto &a = si.result.particles[i], &b = reduced.result.particles[i];
        ASSERT_EQ(a.id, b.id);
        EXPECT_EQ(a.x, b.x * 2.5e-7) << i;
        EXPECT_EQ(a.y, b.y * 2.5e-7) << i;
        EXPECT_EQ(a.z, b.z * 2.5e-7) << i;
        EXPECT_EQ(a.radius, 2.5e-7);
        EXPECT_EQ(b.radius, 1.0);
    }
    EXPECT_EQ(json_value(si.run_json, "cn"), json_value(reduced.run_json, "cn"));
    EXPECT_EQ(json_value(si.run_json, "max_overlap"), json_value(reduced.run_json, "max_overlap"));
    EXPECT_EQ(json_value(si.run_json, "steps"), json_value(reduced.run_json, "steps"));
}

// 10. The Verlet skin only decides which pairs are checked, never which interact (a pair out of
// contact contributes nothing, and each particle sums its neighbours in id order), and the force
// loop is the same for any thread count: the final packing is bit-identical for skins 0.1, 0.3 and
// 0.8 and for 1 and 2 threads.
TEST(HardVem, PackingIsBitIdenticalForAnySkinAndThreadCount) {
    const std::string keys = "steps_per_cycle = 1500\nblowup_steps = 4\nblowup_relax_steps = 800\nseed = 3\n";
    struct Run {
        double skin;
        int threads;
    };
    std::vector<Packing> packings;
    std::vector<std::string> names;
    for (const Run& run : {Run{0.3, 1}, Run{0.3, 2}, Run{0.1, 2}, Run{0.8, 1}, Run{0.8, 2}}) {
        omp_set_num_threads(run.threads);
        const std::string name = fmt::format("skin{}_threads{}", run.skin, run.threads);
        const VemOutcome o = run_vem_scene(fresh_dir("hard_vem", name),
                                           vem_scene(150, 150, 0.40, keys, fmt::format("[integrator]\nskin = {}\nparallel_threshold = 0\n", run.skin)));
        packings.push_back(o.result);
        names.push_back(name);
    }
    omp_set_num_threads(2);
    ASSERT_EQ(packings[0].particles.size(), 150u);
    for (std::size_t k = 1; k < packings.size(); ++k) {
        ASSERT_EQ(packings[k].particles.size(), packings[0].particles.size()) << names[k];
        std::size_t differ = 0;
        for (std::size_t i = 0; i < packings[0].particles.size(); ++i) {
            const auto &a = packings[0].particles[i], &b = packings[k].particles[i];
            if (a.id != b.id || a.x != b.x || a.y != b.y || a.z != b.z) ++differ;
        }
        EXPECT_EQ(differ, 0u) << names[k] << " differs from " << names[0];
    }
}
