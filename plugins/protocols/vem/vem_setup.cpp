// The VEM's box and placement stages and its parameters: shared by the run (vem.cpp) and the
// export to LAMMPS (vem_lammps.cpp), so that both check the same limits and place the same particles.
#include "vem_setup.hpp"
#include "vem.hpp"

#include <fmt/format.h>

#include <cmath>

#include "packlab/error.hpp"
#include "packlab/placement.hpp"
#include "packlab/random.hpp"
#include "packlab/simulation.hpp"

namespace packlab::protocols {

namespace {

constexpr const char* placement_hint =
        "use fewer voids (n_void), a smaller initial_void_radius, or more blowup_steps (the structural particles "
        "are placed at r_S/(blowup_steps+1))";

}  // namespace

VemParams read_params(const ParamSet& p) {
    VemParams v{};
    v.n_structural = p.integer("n_structural");
    v.n_void = p.integer("n_void");
    v.volume_fraction = p.real("volume_fraction");
    v.radius = p.real("radius_structural");
    v.density_s = p.real("density_structural");
    v.kn_s = p.real("normal_stiffness_structural");
    v.ks_s = p.real("shear_stiffness_structural");
    v.density_v = p.real("density_void");
    v.kn_v = p.real("normal_stiffness_void");
    v.ks_v = p.real("shear_stiffness_void");
    v.friction = p.real("friction");
    v.initial_void_radius = p.real("initial_void_radius");
    v.blowup_steps = p.integer("blowup_steps");
    v.blowup_relax = p.string("blowup_relax");
    v.blowup_relax_steps = p.integer("blowup_relax_steps");
    v.blowup_relax_tol = p.real("blowup_relax_tol");
    v.blowup_mass_scaling = p.string("blowup_mass_scaling");
    v.steps_per_cycle = p.integer("steps_per_cycle");
    v.max_cycles = p.integer("max_cycles");
    v.target_cn = p.real("target_cn");
    v.cn_tolerance = p.real("cn_tolerance");
    v.refine_bisections = p.integer("refine_bisections");
    v.contact_tolerance = p.real("contact_tolerance");
    v.seed = p.integer("seed");
    v.check_every = p.integer("check_every");
    if (v.target_cn == 0.0) v.target_cn = default_target_cn(v.volume_fraction);
    return v;
}

// The box (METHOD.md s.2, s.3.1): the method's limits checked before anything is written or
// allocated, the reduced units and the engine's configuration. Warnings are logged as they arise
// and kept for run.json. Shared by the run and the export to another engine.
VemSetup box_stage(const ProtocolContext& ctx) {
    const Scene& scene = *ctx.scene;
    VemSetup setup{read_params(*ctx.params), {}, {}, {}};
    const VemParams& v = setup.v;
    std::ostream& log = *ctx.log;
    // Checks of the method's own limits, before anything is written or allocated. (n_void >= 1 is
    // the schema's.)
    // The placement is random sequential addition of the structural particles at r_S/(m+1) and the
    // voids at r_V0. With L^3 = 4 pi N_S / (3 Phi_S) (the box below), their volume fraction is
    // Phi_S / (m+1)^3 + Phi_S (N_V / N_S) r_V0^3; beyond the RSA limit no number of trials places them.
    const double placed_fraction =
        v.volume_fraction / std::pow(static_cast<double>(v.blowup_steps + 1), 3) +
        v.volume_fraction * (static_cast<double>(v.n_void) / static_cast<double>(v.n_structural)) *
            std::pow(v.initial_void_radius, 3);
    if (placed_fraction > rsa_jamming_limit)
        throw UserError(fmt::format("{}: [protocol] n_void = {} at initial_void_radius = {} (and n_structural = {} at "
                                    "r_S/{}) would fill {:.3g} of the box at placement, beyond the {} that random "
                                    "sequential addition can reach; {}",
                                    scene.path, v.n_void, v.initial_void_radius, v.n_structural, v.blowup_steps + 1,
                                    placed_fraction, rsa_jamming_limit, placement_hint));
    // The run holds the engine, its copy from before each cycle, the refinement's trial and best
    // engines, and the checkpoint's copy of the state: five copies at most.
    require_memory(v.n_structural + v.n_void, 5, v.friction > 0,
                   fmt::format("{}: [protocol] n_structural = {} and n_void = {}", scene.path, v.n_structural,
                               v.n_void));
    // The reduced quantities the engine computes with (METHOD.md s.2). It multiplies two of them
    // (series stiffness k_i k_j / (k_i + k_j), effective mass m_i m_j / (m_i + m_j)), so each must stay
    // within 1e-100..1e100 for the products to be normal doubles: normal_stiffness_structural = 1e300
    // makes the void stiffness 1e-298 and the void-void contact stiffness underflow to 0.
    auto require_reduced = [&](const std::string& keys, const std::string& what, double value) {
        constexpr double lo = 1e-100, hi = 1e100;
        if (!(std::isfinite(value) && value >= lo && value <= hi))
            throw UserError(fmt::format("{}: [protocol] {} gives {} = {:.3g} in reduced units, outside the {:g} to {:g} "
                                        "the engine computes with; bring these values closer together",
                                        scene.path, keys, what, value, lo, hi));
    };
    require_reduced("normal_stiffness_void / normal_stiffness_structural", "the void stiffness",
                    v.kn_v / v.kn_s);
    require_reduced("density_void / density_structural", "the void density", v.density_v / v.density_s);
    require_reduced("density_void / density_structural and initial_void_radius", "the initial void mass",
                    v.density_v / v.density_s * std::pow(v.initial_void_radius, 3));
    if (v.friction > 0) {  // shear stiffness is inert without friction
        if (v.ks_s > 0)
            require_reduced("shear_stiffness_structural / normal_stiffness_structural", "the structural shear stiffness",
                            v.ks_s / v.kn_s);
        if (v.ks_v > 0)
            require_reduced("shear_stiffness_void / normal_stiffness_structural", "the void shear stiffness",
                            v.ks_v / v.kn_s);
    }
    require_reduced("n_structural and volume_fraction", "the box edge",
                    std::cbrt(4.0 * pi * static_cast<double>(v.n_structural) / (3.0 * v.volume_fraction)));
    // The SI scale: the unit mass and time must be normal doubles too, or every conversion is 0 or inf.
    const double unit_mass = sphere_mass(v.radius, v.density_s), unit_time = std::sqrt(unit_mass / v.kn_s);
    if (!std::isnormal(unit_mass) || !std::isnormal(unit_time) || !std::isnormal(unit_time * unit_time))
        throw UserError(fmt::format("{}: [protocol] radius_structural = {} m, density_structural = {} kg/m^3 and "
                                    "normal_stiffness_structural = {} N/m give a unit mass of {:.3g} kg and a unit time "
                                    "of {:.3g} s, which a double cannot hold; use values nearer the physical scale",
                                    scene.path, v.radius, v.density_s, v.kn_s, unit_mass, unit_time));
    if (const double dt = scene.integrator.real("time_step"); dt > 0)
        if (const double reduced = dt / unit_time; !(std::isfinite(reduced) && reduced >= 1e-100 && reduced <= 1e100))
            throw UserError(fmt::format("{}: [integrator] time_step = {} s is {:.3g} unit times of {:.3g} s, outside "
                                        "the 1e-100 to 1e100 the engine computes with", scene.path, dt, reduced,
                                        unit_time));
    // Warnings about the method's limits go to the log as they arise and to run.json at the end.
    auto warn = [&](std::string w) {
        log << "warning: " << w << "\n";
        setup.warnings.push_back(std::move(w));
    };
    if (v.volume_fraction > 0.64)
        warn(fmt::format("volume_fraction {} is above random close packing (0.64): the method is untested there and "
                         "the target CN may not be reachable", v.volume_fraction));
    else if (v.volume_fraction >= 0.60)
        warn(fmt::format("volume_fraction {} is near jamming: the range of heterogeneity that N_V can dial closes "
                         "near Phi_S = 0.6 (METHOD.md s.4.4), and the structural particles alone come close to random "
                         "close packing (0.64), so the voids shape the structure little", v.volume_fraction));

    // Reduced units from the structural species (METHOD.md s.2).
    setup.u = UnitSystem(v.radius, sphere_mass(v.radius, v.density_s), v.kn_s);
    const UnitSystem& u = setup.u;
    EngineConfig& config = setup.config;
    const double unit_density = 3.0 / (4.0 * pi);
    config.species.push_back({"structural", 1.0, unit_density, 1.0, v.ks_s / v.kn_s});
    config.species.push_back({"void", v.initial_void_radius, (v.density_v / v.density_s) * unit_density,
                              v.kn_v / v.kn_s, v.ks_v / v.kn_s});
    config.laws.assign(4, PairLaw{true, v.friction, 0.0});
    config.local_damping = scene.damping.real("local");
    config.viscous_damping = scene.damping.real("viscous") / u.rate();
    config.safety = scene.integrator.real("safety");
    config.fixed_time_step = scene.integrator.real("time_step") / u.time();
    config.skin = scene.integrator.real("skin");
    config.sort_spatially = scene.integrator.boolean("sort");
    config.parallel_threshold = scene.integrator.integer("parallel_threshold");
    // Box edge from the structural particles alone: L = r_S (4 pi N_S / (3 Phi_S))^(1/3).
    config.box_edge = std::cbrt(4.0 * pi * static_cast<double>(v.n_structural) / (3.0 * v.volume_fraction));
    if (config.fixed_time_step > 0)
        warn("[integrator] time_step is fixed, but VEM changes masses by orders of magnitude; the automatic step "
             "(time_step = 0) is recommended");

    return setup;
}

bool placement_stage(const VemSetup& setup, const Scene& scene, State& state, const std::function<bool()>& stop) {
    const VemParams& v = setup.v;
    Random rng(static_cast<std::uint64_t>(v.seed));
    const PeriodicBox box(setup.config.box_edge);
    const double r0 = 1.0 / static_cast<double>(v.blowup_steps + 1);
    try {
        return place_random(state, box,
                            {{structural, v.n_structural, r0, sphere_mass(r0, setup.config.species[0].density)},
                             {void_species, v.n_void, v.initial_void_radius,
                              sphere_mass(v.initial_void_radius, setup.config.species[1].density)}},
                            rng, 100000, stop);
    } catch (const UserError& e) {
        throw UserError(fmt::format("{}: VEM placement: {}; {}", scene.path, e.what(), placement_hint));
    }
}

}  // namespace packlab::protocols
