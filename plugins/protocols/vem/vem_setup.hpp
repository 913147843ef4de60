// The VEM's parameters, its box stage (limits, reduced units, engine configuration) and its
// placement stage, shared by the run (vem.cpp) and the LAMMPS export (vem_lammps.cpp), and its
// result stage (vem_result.cpp), shared by the run and the LAMMPS import.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "packlab/coordination.hpp"
#include "packlab/engine.hpp"
#include "packlab/packing.hpp"
#include "packlab/protocol.hpp"
#include "packlab/state.hpp"
#include "packlab/units.hpp"

namespace packlab::protocols {

constexpr int structural = 0, void_species = 1;
// Densest packing of equal spheres (FCC): no structure can exceed it.
constexpr double max_volume_fraction = 0.7404804896930610;

struct VemParams {
    std::int64_t n_structural, n_void, blowup_steps, steps_per_cycle, max_cycles, seed;
    std::int64_t blowup_relax_steps, refine_bisections, check_every;
    double volume_fraction, radius, density_s, kn_s, ks_s, density_v, kn_v, ks_v, friction;
    double initial_void_radius, target_cn, cn_tolerance, contact_tolerance, blowup_relax_tol;
    std::string blowup_relax;
    std::string blowup_mass_scaling;  // "none" (the paper) or "voids" (during the blow-up only)
};

// The [protocol] keys as numbers; target_cn = 0 becomes default_target_cn(volume_fraction).
VemParams read_params(const ParamSet& p);

struct VemSetup {
    VemParams v;
    UnitSystem u;          // reduced units: r_S, m_S, k_n,S (METHOD.md s.2)
    EngineConfig config;   // species 0 structural, 1 void; the box edge
    std::vector<std::string> warnings;  // about the method's limits, already logged
};

// The box (METHOD.md s.2, s.3.1): the method's limits checked before anything is written or
// allocated (UserError naming the scene and keys), the reduced units and the engine's
// configuration. Warnings are logged to context.log as they arise and kept for run.json.
VemSetup box_stage(const ProtocolContext& context);

// The placement (s.3.1): structural particles at r_S/(m+1), then the voids at r_V0, by random
// sequential addition without overlaps, from the protocol's seed. Returns false when `stop`
// asked to stop first. UserError when the particles do not fit.
bool placement_stage(const VemSetup& setup, const Scene& scene, State& state, const std::function<bool()>& stop);

}  // namespace packlab::protocols

namespace packlab::protocols {

// How a finished structure was made, for run.json: the engine's own fields and its timings.
struct VemRecord {
    bool reached = false;       // the target CN was reached
    std::int64_t cycles = 0;
    double void_radius_rS = 0.0;
    double contact_tolerance = 0.0;  // of the final contact count, in r_S (twice the scene's, a surface gap)
    std::string provenance;     // run.json fields naming the engine, each "\"key\": value,\n  "
    std::string timings;        // run.json's "timings" object
};

struct VemResult {
    Packing packing;
    CoordinationResult cn;
    std::vector<std::string> written;   // the packing files
};

// The result (METHOD.md s.3.5): the voids are gone and the structural particles are the
// microstructure. Measures its contacts and overlaps (warnings beyond the method's limits are
// appended to `warnings`; NumericalError on non-finite values), writes the scene's packing
// files, run.json and scene.normalised.toml, and puts the packing in the context. Shared by the
// run and the import of another engine's run, so that both folders say the same things.
VemResult result_stage(ProtocolContext& context, const VemSetup& setup, const State& structure,
                       const VemRecord& record, std::vector<std::string>& warnings);

}  // namespace packlab::protocols
