// The DEM engine: periodic box, linear contacts, local damping, central differences, Verlet list,
// OpenMP. Everything here is in reduced units; it builds only the effects its config names.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "packlab/box.hpp"
#include "packlab/force_kernel.hpp"
#include "packlab/neighbor_list.hpp"
#include "packlab/state.hpp"

namespace packlab {

struct SpeciesParams {
    std::string name;
    double radius = 1.0;        // nominal radius (particles carry their own)
    double density = 1.0;
    double normal_stiffness = 1.0;  // k_n of one particle; a contact uses the series combination
    double shear_stiffness = 0.0;   // k_s, likewise
};

// The contact law of one species pair (METHOD.md s.2), reduced units.
struct PairLaw {
    bool present = false;
    double friction = 0.0;        // Coulomb coefficient mu
    double viscous_normal = 0.0;  // gamma_n: F = -gamma_n m_eff v_n (LAMMPS gran/hooke convention)
};

struct EngineConfig {
    double box_edge = 0.0;
    std::vector<SpeciesParams> species;
    std::vector<PairLaw> laws;       // n_species^2, symmetric
    double local_damping = 0.0;      // alpha in F -= alpha |F| sign(v), per component (PFC)
    double viscous_damping = 0.0;    // c in F -= c m v (global, mass-proportional), 0 = off
    double safety = 0.2;             // dt = safety * min over pairs of sqrt(m_eff / K)
    double fixed_time_step = 0.0;    // > 0 overrides the automatic step
    double skin = 0.2;               // Verlet skin
    bool sort_spatially = true;      // reorder particles by cell at every rebuild
    // Below this many particles the loops run on one thread: waking the others costs more than it
    // saves (measured: [integrator] parallel_threshold in scene.cpp). Results never depend on it.
    std::int64_t parallel_threshold = 2000;

    PairLaw& law(int a, int b) { return laws[static_cast<std::size_t>(a * static_cast<int>(species.size()) + b)]; }
    const PairLaw& law(int a, int b) const { return laws[static_cast<std::size_t>(a * static_cast<int>(species.size()) + b)]; }
};

struct Diagnostics {
    double kinetic_energy = 0;     // translational + rotational, velocities at the half step
    double strain_energy = 0;      // sum over contacts of 1/2 K delta^2 (+ shear spring energy)
    double momentum[3] = {0, 0, 0};
    std::int64_t contacts = 0;     // touching pairs
    double mean_overlap = 0;       // over touching pairs, as a fraction of the pair's mean diameter
    double max_overlap = 0;
    double mean_force = 0;         // mean |contact force| over touching pairs
    double mean_unbalanced = 0;    // mean |F_i| over particles (damping excluded)
    std::int64_t non_finite = 0;   // particles whose position or velocity is NaN or Inf
};

class Engine {
public:
    // Takes the particles (positions need not be wrapped). Throws std::invalid_argument for an
    // inconsistent config (unknown species index, non-positive mass, box too small).
    Engine(EngineConfig config, State state);

    // Advance `steps` central-difference steps. Throws NumericalError if a NaN/Inf appears.
    void run(std::int64_t steps);

    // Call after changing radii (and so masses) or species parameters: recomputes masses from
    // the species density, the automatic time step, and forces a neighbour-list check.
    void radii_changed();
    // Change one species' density (mass scaling, e.g. for a quasi-static stage), then as
    // radii_changed(): masses and the automatic time step follow. Velocities are kept.
    void set_species_density(int species, double density);

    Diagnostics diagnostics() const;
    double time_step() const { return m_dt; }
    double time() const { return m_time; }
    std::int64_t steps_done() const { return m_steps; }
    std::int64_t rebuilds() const { return m_rebuilds; }
    // Restore the clock of a checkpointed run (the state itself goes in through the constructor).
    void set_clock(double time, std::int64_t steps) { m_time = time; m_steps = steps; }
    const State& state() const { return m_state; }
    State& state() { return m_state; }          // call radii_changed() after editing radii
    const PeriodicBox& box() const { return m_box; }
    const EngineConfig& config() const { return m_config; }
    bool has_shear() const { return m_shear; }
    bool has_viscous_normal() const { return m_viscous_normal; }
    // The effects that were built, for the run log ("simulate only what the scene calls for").
    std::vector<std::string> effects() const;
    // The contact-force loop in use: a vector kernel (selected_force_kernel()) for frictionless
    // scenes, the scalar loop with friction (no vector kernel has shear springs).
    ForceKernel force_kernel() const { return m_kernel; }
    // Shear-force history slots (allocated only with friction): for tests.
    std::size_t history_slots() const { return m_shear_x.size(); }

private:
    // Up to max_steps steps, stopping after the first that needs a rebuild; returns the steps done.
    template <bool Viscous, bool Shear, bool Local, bool GlobalViscous>
    std::int64_t step_kernel(std::int64_t max_steps);
    void compute_pair_tables();
    void compute_time_step();
    void rebuild();
    bool needs_rebuild() const;
    // Whether a pair listed at the last rebuild may have closed in by the skin, with every
    // particle within `displacement` of where it was then.
    bool beyond_skin(double displacement) const;
    // Whether the loops run on every thread: at least parallel_threshold particles.
    bool runs_parallel() const { return static_cast<std::int64_t>(m_state.size()) >= m_config.parallel_threshold; }
    void check_finite() const;

    EngineConfig m_config;
    State m_state;
    PeriodicBox m_box;
    PairTable m_pairs;
    // The Verlet list, in the force loop's layout: groups of the vector kernel's width, or width 1
    // (compressed rows) for the scalar loop.
    GroupedNeighborList m_list;
    int m_ns = 0;
    std::vector<double> m_kn, m_ks, m_gamma, m_mu;   // per species pair, contact (series) values
    bool m_shear = false, m_viscous_normal = false;
    bool m_uniform_law = false;   // every listed pair has the same K_n and gamma_n
    ForceKernel m_kernel = ForceKernel::scalar;
    // Shear force on i from each listed neighbour (parallel to m_list.neighbors), with the
    // neighbour's stable id so the history survives rebuilds and reordering.
    std::vector<double> m_shear_x, m_shear_y, m_shear_z;
    std::vector<std::int64_t> m_list_ids;
    // Positions and radii at the last rebuild, for the displacement check.
    std::vector<double> m_x0, m_y0, m_z0, m_r0;
    // What the force loop reads of a neighbour, packed into one cache line per particle: with
    // ~10 neighbours, one line per neighbour beats eight scattered loads (PERFORMANCE.md).
    struct alignas(64) Body { double x, y, z, r, vx, vy, vz, m; };
    std::vector<Body> m_body;
    void refresh_bodies();
    double m_disp = 0.0;    // largest displacement since the rebuild
    double m_growth = 0.0;  // largest radius growth since the rebuild
    double m_dt = 0.0;
    double m_time = 0.0;
    std::int64_t m_steps = 0;
    std::int64_t m_rebuilds = 0;
};

// Mass of a sphere of radius r and density rho: 4/3 pi r^3 rho.
double sphere_mass(double radius, double density);

}  // namespace packlab
