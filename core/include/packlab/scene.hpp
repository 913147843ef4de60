// A scene file (TOML, SI units): parsed, validated against each component's schema, and turned
// into an engine configuration in reduced units.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "packlab/engine.hpp"
#include "packlab/packing.hpp"
#include "packlab/schema.hpp"
#include "packlab/units.hpp"

namespace packlab { class Registry; }

namespace packlab {

struct SceneSpecies {
    std::string name;
    double radius = 0, density = 0, normal_stiffness = 0, shear_stiffness = 0;  // SI
    std::int64_t count = 0;  // particles to place at random
};

struct Scene {
    std::string path;               // the file it came from
    std::string name;
    std::uint64_t seed = 1;
    int threads = 0;                // 0 = OpenMP's default
    std::vector<SceneSpecies> species;
    UnitSystem units;               // from the first species

    // Box: given, from a volume fraction of the particles to place, or from the start packing.
    double box_edge = 0;            // SI; 0 until resolved
    double volume_fraction = 0;

    // Start: a packing file, or random placement at radius_scale x the species radius.
    std::string start_packing;      // resolved relative to the scene file; empty = random placement
    double start_box_edge = 0;      // SI, for plain x y z r columns
    double length_unit = 1.0;       // metres per length unit of the start file
    double radius_scale = 1.0;
    // The start packing's box and species names as read (file units), if any. Its particles are
    // not kept: initial_state reads the file again, so a run does not hold the file's copy of
    // every particle beside the engine's (56 B per particle, bench/README.md).
    Packing start;

    // The relaxation stage.
    std::int64_t relax_steps = 0;
    double kinetic_energy_tol = 0;  // stop when mean KE per particle < tol * k_n,S r_S^2
    double unbalanced_force_tol = 0;// stop when mean |F_i| / mean contact force < tol
    std::int64_t check_every = 100;
    std::int64_t log_every = 1000;

    std::vector<std::string> output_formats;  // packing formats, and vtk_output_format
    std::string output_name;

    // A [protocol] scene: the protocol's name and its validated table; the plain job's fields
    // (species, box, start, relax, engine) are then unused: the protocol builds its own.
    std::string protocol_name;      // empty = the plain job (placement or start packing + relax)
    ParamSet protocol;
    ParamSet damping, integrator;   // validated [damping] and [integrator], SI, for protocols

    // [[metric]] tables: computed on the final packing, in order.
    struct MetricRequest {
        std::string name;
        ParamSet params;
    };
    std::vector<MetricRequest> metrics;

    EngineConfig engine;            // reduced units; box edge filled in when known
    std::string normalised;         // the validated scene with defaults, as TOML
};

// The [output] formats value that is not a packing format: VTK XML PolyData, NAME.vtp, for
// ParaView. Core writes no VTK: the front end writes it through VTK after the run's metrics (it
// carries their per-particle series), as it draws the report; write_output_packings skips it.
inline constexpr const char* vtk_output_format = "vtk";
// OUT_DIR/NAME.vtp when the scene's [output] formats ask for "vtk", else "".
std::string vtk_output_path(const Scene& scene, const std::string& out_dir);
// What every front end says when that file could not be written (the run itself is kept).
std::string vtk_output_not_written(const std::string& vtp, const std::string& why, const std::string& out_dir);

// Parse and validate. `overrides` are "dotted.key=value" strings (value in TOML syntax) applied
// before validation, e.g. "relax.steps=500". Throws UserError naming the file and line.
// `registry` resolves [protocol] name and validates its table; null = no protocols known.
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides = {},
                 const Registry* registry = nullptr);

// One --set "dotted.key=VALUE" (VALUE in TOML syntax, e.g. relax.steps=500 or
// pore_size.samples=100000): returns the key's parts and puts the value into `into` under the
// last part, ready for Schema::validate. UserError, one line naming the --set, for no '=', an
// empty key, or a value that is not TOML. Used by scene overrides and `analyze --set`.
std::vector<std::string> parse_assignment(const std::string& assignment, toml::table& into);

// Every scene component's schema, for `packlab describe` and the docs.
const std::vector<Schema>& scene_schemas();

}  // namespace packlab
